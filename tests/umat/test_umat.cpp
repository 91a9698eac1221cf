// UMAT adapter tests (C calls of umat_; the Fortran-ABI call is in
// test_umat_fortran.cpp).
//
// Expected answers and tolerances:
//  * pure shear on linear elasticity (E = 2e8 Pa, nu = 0.25, G = E/(2(1+nu)) = 8e7 Pa):
//    engineering gamma_12 = 1e-4 -> sigma_12 = G gamma_12 = 8000 Pa, DDSDDE(4,4) = G,
//    to 1e-12 relative (exact arithmetic up to rounding);
//  * NTENS = 4 equals the 11-22-33-12 block of NTENS = 6 with eps_33 = eps_13 = eps_23 = 0,
//    to 1e-12 relative (same computation);
//  * UMAT stress and DDSDDE equal the C++ integrate() after the Voigt<->Mandel map
//    DDSDDE(i,j) = C(i,j)/(s_i s_j), s = (1,1,1,sqrt2,sqrt2,sqrt2), to 1e-12 relative;
//  * DDSDDE against central finite differences through umat_ (h = 1e-7 x |DSTRAN|):
//    error <= 1e-5 x max|DDSDDE| (truncation ~ h^2, rounding ~ 1e-16/h; the local
//    Newton converges quadratically far below its 1e-10 tolerance);
//  * failures: STRESS and STATEV(1..S) bit-identical to the input, PNEWDT < 1.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>
#include <sstream>
#include <thread>

#include <microplast/io/parameter_file.hpp>
#include <microplast/model.hpp>
#include <microplast/models/tables.hpp>
#include <microplast/umat.h>
#include <microplast/umat_adapter.hpp>

#include "umat_test_support.hpp"

using namespace microplast;
using umat_test::Call;

namespace {

const std::string source_dir = MICROPLAST_SOURCE_DIR;

double rel_diff(double a, double b, double scale) { return std::abs(a - b) / scale; }

std::string last_error() {
  char buf[512];
  microplast_umat_last_error(buf, sizeof buf);
  return buf;
}

/// An MCC call started on the NCL at p = 100 kPa (3D invariants), with a
/// plastic compression + shear increment.
Call mcc_plastic_call(int ntens) {
  Call c;
  c.cmname = "MODIFIED_CAM_CLAY";
  c.resize(ntens);
  c.props = umat_test::props_for("modified_cam_clay", umat_test::mcc_parameters());
  umat_test::start_isotropic(c, 100e3, "modified_cam_clay");
  const double d[6] = {-2e-3, 5e-4, 3e-4, 8e-4, -4e-4, 2e-4};
  for (int i = 0; i < ntens; ++i) c.dstran[std::size_t(i)] = d[i];
  if (ntens == 4) c.dstran[2] = 0.0;
  return c;
}

}  // namespace

TEST(UmatConventions, VoigtMandelRoundTripAndShearScaling) {
  // Expected: stress shear x sqrt2 into Mandel, strain shear (engineering) / sqrt2.
  const double v[6] = {1, 2, 3, 4, 5, 6};
  const Vector6 ms = umat::stress_to_mandel(v, 6), me = umat::strain_to_mandel(v, 6);
  for (int k = 3; k < 6; ++k) {
    EXPECT_DOUBLE_EQ(ms[k], v[k] * std::sqrt(2.0));
    EXPECT_DOUBLE_EQ(me[k], v[k] / std::sqrt(2.0));
  }
  double back[6];
  umat::mandel_to_stress(ms, back, 6);
  for (int k = 0; k < 6; ++k) EXPECT_NEAR(back[k], v[k], 1e-15 * 6);
  umat::mandel_to_strain(me, back, 6);
  for (int k = 0; k < 6; ++k) EXPECT_NEAR(back[k], v[k], 1e-15 * 6);
  // Work is invariant: sigma_V . eps_V (engineering) = sigma_M . eps_M.
  const double work_v = 1 * 1 + 2 * 2 + 3 * 3 + 4 * 4 + 5 * 5 + 6 * 6;
  EXPECT_NEAR(ms.dot(me), work_v, 1e-12);
}

TEST(UmatLinearElastic, PureShearGivesSigma12EqualGGamma12) {
  const double E = 2e8, nu = 0.25, G = E / (2 * (1 + nu)), gamma = 1e-4;
  for (int ntens : {4, 6}) {
    for (int k = 3; k < ntens; ++k) {
      Call c;
      c.cmname = "LINEAR_ELASTIC";
      c.resize(ntens);
      c.props = umat_test::props_for("linear_elastic", {{"E", E}, {"nu", nu}});
      umat_test::start_isotropic(c, 0.0, "linear_elastic");
      c.dstran[std::size_t(k)] = gamma;
      c.run();
      EXPECT_GT(c.pnewdt, 1.0) << last_error();
      for (int i = 0; i < ntens; ++i) {
        const double expected = i == k ? G * gamma : 0.0;
        EXPECT_NEAR(c.stress[std::size_t(i)], expected, 1e-12 * G * gamma) << "component " << i;
      }
      EXPECT_NEAR(c.D(k, k), G, 1e-12 * G);
      // Normal block: lambda + 2G on the diagonal.
      const double lam = E * nu / ((1 + nu) * (1 - 2 * nu));
      EXPECT_NEAR(c.D(0, 0), lam + 2 * G, 1e-12 * E);
      EXPECT_NEAR(c.D(0, 1), lam, 1e-12 * E);
    }
  }
}

TEST(UmatPlaneStrain, Ntens4EqualsNtens6WithZeroEps33) {
  Call c4 = mcc_plastic_call(4);
  Call c6 = mcc_plastic_call(6);
  c6.dstran[2] = c6.dstran[4] = c6.dstran[5] = 0.0;
  c4.run();
  c6.run();
  ASSERT_GT(c4.pnewdt, 1.0) << last_error();
  ASSERT_GT(c6.pnewdt, 1.0) << last_error();
  const double s_scale = 100e3, d_scale = std::abs(c6.D(0, 0));
  for (int i = 0; i < 4; ++i) {
    EXPECT_LE(rel_diff(c4.stress[std::size_t(i)], c6.stress[std::size_t(i)], s_scale), 1e-12);
    for (int j = 0; j < 4; ++j) EXPECT_LE(rel_diff(c4.D(i, j), c6.D(i, j), d_scale), 1e-12);
  }
  EXPECT_NE(c4.stress[2], -100e3);  // sigma_33 is returned (it changed)
  for (std::size_t k = 0; k < c4.statev.size(); ++k)
    EXPECT_NEAR(c4.statev[k], c6.statev[k], 1e-12 * (1 + std::abs(c6.statev[k])));
}

TEST(UmatAgainstCxx, StressAndTangentEqualIntegrateAfterVoigtMandelMap) {
  for (int ntens : {4, 6}) {
    Call c = mcc_plastic_call(ntens);
    c.run();
    ASSERT_GT(c.pnewdt, 1.0) << last_error();
    const auto model = make_model("modified_cam_clay", umat_test::mcc_parameters());
    InitialConditions ic;
    ic.stress << -100e3, -100e3, -100e3, 0, 0, 0;
    const StateVector s0 = model->initial_state(ic);
    const double d[6] = {-2e-3, 5e-4, ntens == 4 ? 0.0 : 3e-4, 8e-4,
                         ntens == 4 ? 0.0 : -4e-4, ntens == 4 ? 0.0 : 2e-4};
    const Vector6 de = umat::strain_to_mandel(d, 6);
    const Result r = model->integrate(ic.stress, s0, de, IntegrationOptions{});
    ASSERT_TRUE(is_success(r.status));
    ASSERT_TRUE(r.plastic) << "the reference step must be plastic";
    const double s[6] = {1, 1, 1, std::sqrt(2.0), std::sqrt(2.0), std::sqrt(2.0)};
    const double d_scale = r.tangent.cwiseAbs().maxCoeff();
    for (int i = 0; i < ntens; ++i) {
      EXPECT_LE(rel_diff(c.stress[std::size_t(i)], r.stress[i] / s[i], 100e3), 1e-12);
      for (int j = 0; j < ntens; ++j)
        EXPECT_LE(rel_diff(c.D(i, j), r.tangent(i, j) / (s[i] * s[j]), d_scale), 1e-12)
            << i << "," << j;
    }
    const int ns = int(model->state_table().size());
    for (int k = 0; k < ns; ++k)
      EXPECT_DOUBLE_EQ(c.statev[std::size_t(k)], r.state[std::size_t(k)]);
    EXPECT_EQ(c.statev[std::size_t(ns)], 1.0);      // initialised
    EXPECT_EQ(c.statev[std::size_t(ns + 1)], 0.0);  // converged
  }
}

namespace {

/// Central differences of STRESS through umat_ with step h against DDSDDE of the call at `start`
/// (its STATEV as given): the largest |FD - DDSDDE| relative to max |DDSDDE|, where it is, and
/// whether every perturbed call converged (PNEWDT > 1); `base` gets the call itself.
struct FdTangentError {
  double relative = 0;  ///< max |FD - D| / max |D|
  int i = 0, j = 0;     ///< where
  double d = 0, fd = 0;
  bool converged = true;
};
FdTangentError fd_tangent_error(const Call& start, double h, Call* base_out = nullptr) {
  Call base = start;
  base.run();
  if (base_out) *base_out = base;
  FdTangentError e;
  e.converged = base.pnewdt > 1.0;
  const int n = start.ntens;
  double scale = 0, worst = -1;
  for (double v : base.ddsdde) scale = std::max(scale, std::abs(v));
  for (int j = 0; j < n; ++j) {
    Call plus = start, minus = start;
    plus.dstran[std::size_t(j)] += h;
    minus.dstran[std::size_t(j)] -= h;
    plus.run();
    minus.run();
    e.converged = e.converged && plus.pnewdt > 1.0 && minus.pnewdt > 1.0;
    for (int i = 0; i < n; ++i) {
      const double fd = (plus.stress[std::size_t(i)] - minus.stress[std::size_t(i)]) / (2 * h);
      if (std::abs(fd - base.D(i, j)) > worst) {
        worst = std::abs(fd - base.D(i, j));
        e.i = i, e.j = j, e.d = base.D(i, j), e.fd = fd;
      }
    }
  }
  e.relative = worst / scale;
  return e;
}

/// Central finite-difference DDSDDE through umat_ from an initialised start (step 1e-7 of the
/// largest strain increment component), within tolerance * max |DDSDDE|.
void check_fd_tangent(Call start, double tolerance) {
  // Initialise STATEV with a zero increment (elastic, changes nothing).
  Call init = start;
  std::fill(init.dstran.begin(), init.dstran.end(), 0.0);
  init.run();
  ASSERT_GT(init.pnewdt, 1.0) << last_error();
  start.statev = init.statev;
  double dmax = 0;
  for (double v : start.dstran) dmax = std::max(dmax, std::abs(v));
  const FdTangentError e = fd_tangent_error(start, 1e-7 * dmax);
  ASSERT_TRUE(e.converged) << last_error();
  EXPECT_LE(e.relative, tolerance) << start.cmname << " NTENS=" << start.ntens << " D(" << e.i << "," << e.j
                                   << ") = " << e.d << ", finite difference " << e.fd;
}

}  // namespace

TEST(UmatTangent, ModifiedCamClayDdsddeMatchesFiniteDifferences) {
  check_fd_tangent(mcc_plastic_call(6), 1e-5);
  check_fd_tangent(mcc_plastic_call(4), 1e-5);
  Call plane = mcc_plastic_call(4);  // the paper's 2D invariants
  plane.props = umat_test::props_for("modified_cam_clay", umat_test::mcc_parameters(0.0));
  check_fd_tangent(plane, 1e-5);
}

TEST(UmatTangent, MicrostructuralStressDilatancyTangentIsNonSymmetricAndMatchesFd) {
  for (int ntens : {4, 6}) {
    Call c;
    c.cmname = "MICROSTRUCTURAL";
    c.resize(ntens);
    c.props = umat_test::props_for("microstructural", umat_test::microstructural_parameters(1.0));
    umat_test::start_isotropic(c, 50e3, "microstructural");
    const double d[6] = {-1e-3, 4e-4, 0.0, 3e-4, 0.0, 0.0};
    for (int i = 0; i < ntens; ++i) c.dstran[std::size_t(i)] = d[i];
    check_fd_tangent(c, 1e-5);
    Call r = c;
    r.statev.assign(r.statev.size(), 0.0);
    r.run();
    ASSERT_GT(r.pnewdt, 1.0) << last_error();
    double asym = 0, scale = 0;
    for (int i = 0; i < ntens; ++i)
      for (int j = 0; j < ntens; ++j) {
        asym = std::max(asym, std::abs(r.D(i, j) - r.D(j, i)));
        scale = std::max(scale, std::abs(r.D(i, j)));
      }
    EXPECT_GT(asym, 1e-3 * scale) << "non-associated flow must give a non-symmetric DDSDDE";
  }
}

namespace {
/// max |FD - DDSDDE| / max |DDSDDE| of one umat_ call (fd_tangent_error above); `out` gets the call.
double explicit_fd_error(const Call& start, double h, Call* out = nullptr) { return fd_tangent_error(start, h, out).relative; }

Call default_calibration_explicit_call(double flow_rule, double stol) {
  Call c;
  c.cmname = "MICROSTRUCTURAL";
  c.resize(4);
  double props[64];
  int nprops = 0;
  char msg[512];
  const std::string file = source_dir + "/calibration/data/default_calibration.json";
  EXPECT_EQ(microplast_umat_props_from_file(file.c_str(), "microstructural", props, 64, &nprops, msg, sizeof msg), 0) << msg;
  c.props.assign(props, props + nprops);
  c.props[11] = flow_rule;                    // PROPS(12) flow_rule
  c.props[std::size_t(nprops) - 6] = 1.0;     // PROPS(P+1) integrator: explicit substepping
  c.props[std::size_t(nprops) - 4] = stol;    // PROPS(P+3) STOL
  umat_test::start_isotropic(c, 50e3, "microstructural");
  return c;
}
}  // namespace

// The UMAT audit's path (session 31): default calibration (K/p ~ 4e4, so the dilatancy makes a stiff
// mode of relaxation strain ~ p/K ~ 1.5e-5), explicit substepping, NTENS = 4, p0 = 50 kPa, then
// eight isochoric shear increments DSTRAN = (-2e-4, 2e-4, 0, 0). From increment 2 the stress sits
// at the critical state, an equilibrium of that mode: the run accepts substeps of half the
// increment (7-15 substeps) while 1e-7 of volumetric strain excites the mode (52 substeps). The
// run's decisions replayed on the perturbed increments then gave a DDSDDE 1.0-1.1 of max|D| off
// the central differences of STRESS through umat_ (both flow rules, STOL 1e-4 and 1e-6).
// Expected: max |FD - DDSDDE| / max |DDSDDE| <= 5e-3 at STOL 1e-4 and <= 1e-4 at STOL 1e-6 on every
// increment (FD step 1e-7; measured <= 1.3e-3 and <= 1.1e-5: at STOL 1e-4 the update itself is
// rough at this level, differences of step 1e-6 and 1e-8 differ from those of 1e-7 by 4e-4 and 7e-2
// for the associated flow), and no call reports a rough tangent.
TEST(UmatTangent, ExplicitDdsddeOnTheDefaultCalibrationAtTheCriticalStateMatchesFiniteDifferences) {
  for (double flow_rule : {1.0, 0.0})
    for (double stol : {1e-4, 1e-6}) {
      const double tolerance = stol == 1e-4 ? 5e-3 : 1e-4;
      Call c = default_calibration_explicit_call(flow_rule, stol);
      c.run();  // initialise with a zero increment
      ASSERT_GT(c.pnewdt, 1.0) << last_error();
      c.dstran = {-2e-4, 2e-4, 0.0, 0.0};
      for (int k = 1; k <= 8; ++k) {
        Call done;
        const double e = explicit_fd_error(c, 1e-7, &done);
        ASSERT_GT(done.pnewdt, 1.0) << last_error();
        EXPECT_LE(e, tolerance) << "flow_rule " << flow_rule << " STOL " << stol << " increment " << k << " ("
                                << done.statev[7] << " substeps)";
        c.stress = done.stress;
        c.statev = done.statev;
        c.run();  // (the same call again, for its message: the FD calls above overwrote it)
        EXPECT_EQ(last_error(), "") << "increment " << k;
      }
    }
}

// An elastic increment of explicit substepping (moduli following p: K ~ p^m_K) has as DDSDDE the
// derivative of its update, like a plastic one (before session 31: D at the end state, 3.6e-3 off
// the differences at 1e-5 of strain for the default calibration's K(p), D(4,1) = 0 where the
// differences give -2.8e5). Expected: max |FD - DDSDDE| / max |DDSDDE| <= 1e-6 (measured 2.4e-8;
// FD step 1e-7 of the increment), the increment elastic (plastic strains unchanged), for the
// microstructural model and MCC (K = (1 + e) p / kappa).
TEST(UmatTangent, ExplicitElasticIncrementDdsddeIsTheDerivativeOfTheUpdate) {
  Call micro = default_calibration_explicit_call(1.0, 1e-4);
  micro.run();
  ASSERT_GT(micro.pnewdt, 1.0) << last_error();
  micro.dstran = {1e-5, 5e-6, 2e-6, 7e-6};  // extension from the isotropic normally consolidated state: unloading
  Call mcc = mcc_plastic_call(4);
  mcc.props[mcc.props.size() - 6] = 1.0;
  std::fill(mcc.dstran.begin(), mcc.dstran.end(), 0.0);
  mcc.run();
  ASSERT_GT(mcc.pnewdt, 1.0) << last_error();
  mcc.dstran = {1e-5, 5e-6, 2e-6, 7e-6};
  for (Call* c : {&micro, &mcc}) {
    const int ns = c == &micro ? 5 : 4, evp = c == &micro ? 3 : 2;
    Call done;
    const double e = explicit_fd_error(*c, 1e-12, &done);
    ASSERT_GT(done.pnewdt, 1.0) << last_error();
    EXPECT_EQ(done.statev[std::size_t(evp)], c->statev[std::size_t(evp)]) << c->cmname << ": not elastic";
    EXPECT_EQ(done.statev[std::size_t(evp + 1)], c->statev[std::size_t(evp + 1)]) << c->cmname << ": not elastic";
    EXPECT_LE(e, 1e-6) << c->cmname;
    (void)ns;
  }
}

// PROPS of session 2 (13 microstructural parameters, before eta_fade was
// appended as PROPS 14; with and without the six tail entries) still define
// the model, with eta_fade at its default: the same stress and DDSDDE
// bit for bit as the full layout with PROPS(14) = default. A different
// PROPS(14) reaches the model: at an isotropic plastic state the shear
// modulus is 2G/(1 + G_q dlambda/(eta_fade p)), so it grows with eta_fade
// (checked: DDSDDE(12,12) at eta_fade = 1e-2 larger than at the default).
TEST(UmatProps, LayoutWithoutTheAppendedEtaFadeGivesTheDefaultAndPropsFourteenReachesTheModel) {
  const auto run_with = [](std::vector<double> props) {
    Call c;
    c.cmname = "MICROSTRUCTURAL";
    c.resize(4);
    c.props = std::move(props);
    umat_test::start_isotropic(c, 50e3, "microstructural");
    const double d[4] = {-1e-4, -1e-4, 0.0, 0.0};  // isotropic compression from the NC tip: plastic, q = 0
    for (int i = 0; i < 4; ++i) c.dstran[std::size_t(i)] = d[i];
    c.run();
    return c;
  };
  const std::vector<double> full = umat_test::props_for("microstructural", umat_test::microstructural_parameters());
  ASSERT_EQ(int(full.size()), 20);  // 14 parameters + 6
  std::vector<double> legacy(full.begin(), full.begin() + 13);
  legacy.insert(legacy.end(), full.end() - 6, full.end());
  const std::vector<double> legacy_short(full.begin(), full.begin() + 13);
  const Call ref = run_with(full);
  ASSERT_GT(ref.pnewdt, 1.0) << last_error();
  for (const auto& props : {legacy, legacy_short}) {
    const Call c = run_with(props);
    ASSERT_GT(c.pnewdt, 1.0) << "NPROPS " << props.size() << ": " << last_error();
    EXPECT_EQ(c.stress, ref.stress) << "NPROPS " << props.size();
    EXPECT_EQ(c.ddsdde, ref.ddsdde) << "NPROPS " << props.size();
  }
  std::vector<double> stiff = full;
  stiff[13] = 1e-2;
  const Call s = run_with(stiff);
  ASSERT_GT(s.pnewdt, 1.0) << last_error();
  EXPECT_GT(s.D(3, 3), 1.5 * ref.D(3, 3)) << "PROPS(14) eta_fade does not reach the model";
  std::vector<double> wrong(full.begin(), full.begin() + 12);  // neither layout
  const Call w = run_with(wrong);
  EXPECT_LT(w.pnewdt, 1.0);
  EXPECT_NE(last_error().find("NPROPS"), std::string::npos) << last_error();
}

// D4 (session 26): the state is built from the incoming STRESS on the first call; a STRESS with
// p <= p_min (zero: Abaqus's default without *INITIAL CONDITIONS, TYPE=STRESS; tension; p = p_min)
// or not finite is a configuration error for every model with a p_min: PNEWDT = 0.25 exactly,
// DDSDDE zero, STRESS and STATEV(1..S) unchanged, umat_initialised still 0, umat_status 4
// (3 for a non-finite STRESS), and a message naming the element, the point, the p found, p_min
// and what to set. Before, microstructural built p_x = p_min silently (status 0, D11 ~ 142 Pa)
// and Cam-clay returned status 1 with PNEWDT 0.5 on every call. Linear elasticity needs no
// initial stress: a zero STRESS is fine there.
TEST(UmatInitialStress, PAtOrBelowPminOrNonFiniteIsAConfigurationErrorNamingThePoint) {
  struct Material {
    const char* cmname;
    const char* model;
    microplast::ParameterSet parameters;
  };
  const std::vector<Material> materials = {
      {"MICROSTRUCTURAL", "microstructural", umat_test::microstructural_parameters()},
      {"MCC", "modified_cam_clay", umat_test::mcc_parameters()},
      {"OCC", "original_cam_clay", umat_test::mcc_parameters(0.0)},
  };
  struct Start {
    const char* what;
    double s11, s22, s33;  // tension positive; p_min = 1 Pa in all three materials
    const char* p_text;
  };
  const std::vector<Start> starts = {{"zero", 0, 0, 0, "p = 0 Pa"},
                                     {"tension", 1e3, 1e3, 1e3, "p = -1000 Pa"},
                                     {"p = p_min", -1, -1, -1, "p = 1 Pa"},
                                     {"below p_min", -0.5, -0.5, -0.5, "p = 0.5 Pa"}};
  for (const auto& m : materials)
    for (int ntens : {4, 6})
      for (const auto& st : starts) {
        Call c;
        c.cmname = m.cmname;
        c.resize(ntens);
        c.props = umat_test::props_for(m.model, m.parameters);
        umat_test::start_isotropic(c, 0.0, m.model);
        c.stress[0] = st.s11, c.stress[1] = st.s22, c.stress[2] = st.s33;
        c.dstran[0] = c.dstran[1] = -1e-4;
        c.noel = 17, c.npt = 3;
        std::fill(c.ddsdde.begin(), c.ddsdde.end(), 123.0);
        const auto stress0 = c.stress;
        c.run();
        const std::string where = std::string(m.model) + " NTENS=" + std::to_string(ntens) + " " + st.what;
        const std::string msg = last_error();
        EXPECT_EQ(c.pnewdt, 0.25) << where << ": " << msg;
        EXPECT_EQ(c.stress, stress0) << where;
        for (double v : c.ddsdde) EXPECT_EQ(v, 0.0) << where;
        const int ns = int(c.statev.size()) - 3;
        for (int k = 0; k < ns; ++k) EXPECT_EQ(c.statev[std::size_t(k)], 0.0) << where;
        EXPECT_EQ(c.statev[std::size_t(ns)], 0.0) << where << ": umat_initialised must stay 0";
        EXPECT_EQ(c.statev[std::size_t(ns + 1)], double(int(Status::inadmissible_state))) << where;
        for (const char* part : {"initial STRESS at element 17, point 3", st.p_text, "<= p_min = 1 Pa",
                                 "*INITIAL CONDITIONS, TYPE=STRESS", "umat_initialised = 1", m.model})
          EXPECT_NE(msg.find(part), std::string::npos) << where << ": '" << part << "' not in '" << msg << "'";
        // Once the host sets an initial stress the same STATEV (flag still 0) initialises normally.
        umat_test::start_isotropic(c, 50e3, m.model);
        c.run();
        EXPECT_EQ(c.pnewdt, 1e30) << where << ": " << last_error();
        EXPECT_EQ(c.statev[std::size_t(ns)], 1.0) << where;
      }
  // Just above p_min the state is built (the check is p > p_min, nothing more).
  {
    Call c;
    c.cmname = "MCC";
    c.props = umat_test::props_for("modified_cam_clay", umat_test::mcc_parameters());
    umat_test::start_isotropic(c, 2.0, "modified_cam_clay");
    c.run();
    EXPECT_EQ(last_error().find("initial STRESS"), std::string::npos) << last_error();
    EXPECT_EQ(c.statev[std::size_t(microplast_umat_nstatv("MCC") - 3)], 1.0);
  }
  // A non-finite initial STRESS: status 3, the component named.
  {
    Call c;
    c.cmname = "MICROSTRUCTURAL";
    c.props = umat_test::props_for("microstructural", umat_test::microstructural_parameters());
    umat_test::start_isotropic(c, 50e3, "microstructural");
    c.stress[1] = std::nan("");
    c.noel = 5, c.npt = 2;
    c.run();
    EXPECT_EQ(c.pnewdt, 0.25);
    EXPECT_TRUE(std::isnan(c.stress[1]));
    EXPECT_EQ(c.stress[0], -50e3);
    for (double v : c.ddsdde) EXPECT_EQ(v, 0.0);
    const int ns = int(c.statev.size()) - 3;
    EXPECT_EQ(c.statev[std::size_t(ns)], 0.0);
    EXPECT_EQ(c.statev[std::size_t(ns + 1)], double(int(Status::non_finite_input)));
    EXPECT_NE(last_error().find("initial STRESS(2) = nan at element 5, point 2 is not finite"), std::string::npos)
        << last_error();
  }
  // Linear elasticity: a zero initial STRESS is its natural start.
  {
    Call c;
    c.cmname = "ELASTIC";
    c.props = umat_test::props_for("linear_elastic", {{"E", 2e8}, {"nu", 0.25}});
    umat_test::start_isotropic(c, 0.0, "linear_elastic");
    c.dstran[0] = -1e-4;
    c.run();
    EXPECT_EQ(c.pnewdt, 1e30) << last_error();
    EXPECT_EQ(last_error(), "");
    EXPECT_LT(c.stress[0], 0.0);
  }
  // An initialised point whose stress has come down to zero (unloading) is not an initial state:
  // no configuration error (the integrator answers it, as before).
  {
    Call c;
    c.cmname = "MCC";
    c.props = umat_test::props_for("modified_cam_clay", umat_test::mcc_parameters());
    umat_test::start_isotropic(c, 100e3, "modified_cam_clay");
    c.run();
    ASSERT_EQ(c.statev[std::size_t(microplast_umat_nstatv("MCC") - 3)], 1.0);
    std::fill(c.stress.begin(), c.stress.end(), 0.0);
    c.run();
    EXPECT_EQ(last_error().find("initial STRESS"), std::string::npos) << last_error();
  }
}

// D5 (session 26): a microstructural PROPS list one entry short (NPROPS = 19) is read as the
// session-2 layout without eta_fade; every error then says so (the old message said only
// "PROPS(14) (integrator) must be 0, 1 or 2, got 0.001000", eta_fade read as the integrator).
TEST(UmatProps, ErrorsOfTheLayoutWithoutEtaFadeSayHowNpropsWasRead) {
  const std::vector<double> full =
      umat_test::props_for("microstructural", umat_test::microstructural_parameters());
  ASSERT_EQ(full.size(), 20u);
  Call c;
  c.cmname = "MICROSTRUCTURAL";
  c.props.assign(full.begin(), full.end() - 1);  // initial_void_ratio dropped: 19
  umat_test::start_isotropic(c, 50e3, "microstructural");
  c.run();
  EXPECT_EQ(c.pnewdt, 0.25);
  std::string msg = last_error();
  for (const char* part : {"PROPS(14) (integrator)", "got 0.001 ",
                           "NPROPS = 19 is read as the layout without 'eta_fade'",
                           "PROPS(14..19) the six integrator/initial-state entries",
                           "the full layout has 20 (or 14), PROPS(14) = 'eta_fade'"})
    EXPECT_NE(msg.find(part), std::string::npos) << "'" << part << "' not in '" << msg << "'";
  // 13 entries with one parameter missing (kappa): the shifted n = 3.6 is out of bounds
  c.props.assign(full.begin() + 1, full.begin() + 14);
  umat_test::start_isotropic(c, 50e3, "microstructural");
  c.run();
  EXPECT_EQ(c.pnewdt, 0.25);
  msg = last_error();
  for (const char* part : {"parameter 'n'", "NPROPS = 13 is read as the layout without 'eta_fade'",
                           "the full layout has 20 (or 14)"})
    EXPECT_NE(msg.find(part), std::string::npos) << "'" << part << "' not in '" << msg << "'";
  EXPECT_EQ(msg.find("integrator/initial-state"), std::string::npos) << msg;
  // the full layout's errors carry no such note
  c.props = full;
  c.props[14] = 3.0;  // integrator
  c.run();
  EXPECT_EQ(c.pnewdt, 0.25);
  EXPECT_NE(last_error().find("PROPS(15) (integrator)"), std::string::npos) << last_error();
  EXPECT_EQ(last_error().find("read as the layout"), std::string::npos) << last_error();
}

// D6 (session 26): a non-finite incoming STRESS or STATEV(1..S) of an initialised point is left
// as received (the adapter invents no stress), DDSDDE zero, PNEWDT = 0.25, umat_status 3, and
// the message names the component. Before: PNEWDT 0.5 and DDSDDE zero without a message naming it.
TEST(UmatFailure, NonFiniteIncomingStressOrStatevIsLeftAsReceivedWithZeroDdsddeAndPnewdtQuarter) {
  for (int which : {0, 1}) {
    Call c = mcc_plastic_call(6);
    Call init = c;
    std::fill(init.dstran.begin(), init.dstran.end(), 0.0);
    init.run();
    ASSERT_EQ(init.pnewdt, 1e30) << last_error();
    c.statev = init.statev;
    if (which == 0) c.stress[1] = HUGE_VAL;
    else c.statev[0] = std::nan("");  // p_x
    c.noel = 9, c.npt = 4;
    const auto stress0 = c.stress;
    const auto statev0 = c.statev;
    c.run();
    EXPECT_EQ(c.pnewdt, 0.25);
    for (double v : c.ddsdde) EXPECT_EQ(v, 0.0);
    const int ns = int(c.statev.size()) - 3;
    for (std::size_t i = 0; i < stress0.size(); ++i) EXPECT_EQ(c.stress[i], stress0[i]);
    for (int k = 1; k < ns; ++k) EXPECT_EQ(c.statev[std::size_t(k)], statev0[std::size_t(k)]);
    EXPECT_EQ(c.statev[std::size_t(ns + 1)], double(int(Status::non_finite_input)));
    const std::string part = which == 0 ? "incoming STRESS(2) = inf at element 9, point 4 is not finite"
                                        : "incoming STATEV(1) (p_x) = nan at element 9, point 4 is not finite";
    EXPECT_NE(last_error().find(part), std::string::npos) << last_error();
  }
}

// D6 (session 26): microplast_umat_last_error belongs to the last call on the thread: cleared at
// the entry of every umat_ call, set by integration failures ("integration failed: <status>
// (element, point)") and converged_unreliable results as well as by configuration errors. Before,
// it was never cleared: a converged call after a failure still returned the failure's message.
TEST(UmatLastError, ClearedAtEveryCallSetByIntegrationFailuresAndPerThread) {
  Call c = mcc_plastic_call(6);
  c.dstran[0] = std::nan("");
  c.noel = 11, c.npt = 2;
  c.run();
  ASSERT_LT(c.pnewdt, 1.0);
  EXPECT_EQ(last_error(), "integration failed: non_finite_input (element 11, point 2)");
  char buf[8];
  EXPECT_EQ(microplast_umat_last_error(buf, sizeof buf),
            int(std::strlen("integration failed: non_finite_input (element 11, point 2)")));
  Call ok = mcc_plastic_call(6);
  ok.run();
  ASSERT_EQ(ok.pnewdt, 1e30);
  EXPECT_EQ(last_error(), "");
  EXPECT_EQ(microplast_umat_last_error(buf, sizeof buf), 0);
  // converged_unreliable: a huge tensile increment ends at the apex (status 1, PNEWDT < 1)
  Call t = mcc_plastic_call(6);
  std::fill(t.dstran.begin(), t.dstran.end(), 0.0);
  t.dstran[0] = t.dstran[1] = t.dstran[2] = 0.5;
  t.run();
  const int ns = int(t.statev.size()) - 3;
  EXPECT_EQ(t.statev[std::size_t(ns + 1)], double(int(Status::converged_unreliable)));
  EXPECT_LT(t.pnewdt, 1.0);
  EXPECT_NE(last_error().find("integration converged_unreliable (element 1, point 1)"), std::string::npos)
      << last_error();
  // another thread's calls do not touch this thread's message
  Call bad = mcc_plastic_call(6);
  bad.cmname = "DRUCKER_PRAGER";
  bad.run();
  const std::string here = last_error();
  ASSERT_NE(here.find("CMNAME"), std::string::npos);
  std::string there = "unset";
  std::thread([&] {
    Call other = mcc_plastic_call(6);
    other.run();
    there = last_error();
  }).join();
  EXPECT_EQ(there, "");
  EXPECT_EQ(last_error(), here);
}

TEST(UmatFailure, NanIncrementKeepsStressAndStateAndCutsTheStep) {
  Call c = mcc_plastic_call(6);
  Call init = c;
  std::fill(init.dstran.begin(), init.dstran.end(), 0.0);
  init.run();
  c.statev = init.statev;
  c.dstran[1] = std::nan("");
  const auto stress0 = c.stress;
  const auto statev0 = c.statev;
  c.run();
  EXPECT_LT(c.pnewdt, 1.0);
  EXPECT_GT(c.pnewdt, 0.0);
  const int ns = microplast_umat_nstatv("modified_cam_clay") - 3;
  for (std::size_t i = 0; i < stress0.size(); ++i) EXPECT_EQ(c.stress[i], stress0[i]);
  for (int k = 0; k < ns; ++k) EXPECT_EQ(c.statev[std::size_t(k)], statev0[std::size_t(k)]);
  EXPECT_EQ(c.statev[std::size_t(ns + 1)], double(int(Status::non_finite_input)));
  for (double v : c.ddsdde) EXPECT_TRUE(std::isfinite(v));
}

TEST(UmatFailure, ConfigurationErrorsAreReportedWithPnewdtBelowOne) {
  struct Case {
    const char* what;
    std::function<void(Call&)> spoil;
    const char* message_part;
  };
  const std::vector<Case> cases = {
      {"unknown CMNAME", [](Call& c) { c.cmname = "DRUCKER_PRAGER"; }, "CMNAME"},
      {"alias followed by letters", [](Call& c) { c.cmname = "MCCX"; }, "CMNAME"},
      {"NSTATV too small", [](Call& c) { c.statev.resize(2); }, "NSTATV"},
      {"NPROPS wrong", [](Call& c) { c.props.resize(5); }, "NPROPS"},
      // a parameter the model refuses is named with its PROPS index (session 36; the name alone before)
      {"lambda out of range", [](Call& c) { c.props[0] = 2.0; }, "PROPS(1) (lambda): "},
      {"kappa above lambda", [](Call& c) { c.props[1] = 0.5; }, "PROPS(2) (kappa): "},
      {"integrator code", [](Call& c) { c.props[7] = 7.0; }, "integrator"},
      // the PROPS tail (session 25): not finite, or a max_iterations that is not a whole number
      // below 1e6, is an error (it used to take the default silently); <= 0 still takes it
      {"yield_tolerance NaN", [](Call& c) { c.props[c.props.size() - 5] = std::nan(""); }, "yield_tolerance"},
      {"substep_tolerance inf", [](Call& c) { c.props[c.props.size() - 4] = HUGE_VAL; }, "substep_tolerance"},
      {"max_iterations 0.5", [](Call& c) { c.props[c.props.size() - 3] = 0.5; }, "max_iterations"},
      {"max_iterations 20.5", [](Call& c) { c.props[c.props.size() - 3] = 20.5; }, "max_iterations"},
      {"max_iterations 1e6", [](Call& c) { c.props[c.props.size() - 3] = 1e6; }, "max_iterations"},
      {"initial_void_ratio -inf", [](Call& c) { c.props[c.props.size() - 1] = -HUGE_VAL; }, "initial_void_ratio"},
      // session 31: the bounds of the driver's --ocr [1, 1e6] and --e0 (0, 10] and of the files
      {"initial_ocr 1e9", [](Call& c) { c.props[c.props.size() - 2] = 1e9; }, "initial_ocr"},
      {"initial_ocr just above 1e6", [](Call& c) { c.props[c.props.size() - 2] = 1.000001e6; }, "initial_ocr"},
      {"initial_ocr 0.5", [](Call& c) { c.props[c.props.size() - 2] = 0.5; }, "initial_ocr"},
      {"initial_void_ratio 50", [](Call& c) { c.props[c.props.size() - 1] = 50.0; }, "initial_void_ratio"},
      {"initial_void_ratio 10.5", [](Call& c) { c.props[c.props.size() - 1] = 10.5; }, "initial_void_ratio"},
  };
  for (const auto& k : cases) {
    Call c = mcc_plastic_call(6);
    k.spoil(c);
    const auto stress0 = c.stress;
    c.run();
    EXPECT_LT(c.pnewdt, 1.0) << k.what;
    EXPECT_NE(last_error().find(k.message_part), std::string::npos)
        << k.what << ": message '" << last_error() << "'";
    EXPECT_EQ(c.stress, stress0) << k.what;
  }
  // <= 0 in the tail takes the defaults: the same step as the zeros of mcc_plastic_call
  {
    Call ref = mcc_plastic_call(6), neg = mcc_plastic_call(6);
    for (std::size_t k : {5u, 4u, 3u, 1u}) neg.props[neg.props.size() - k] = -1.0;
    ref.run();
    neg.run();
    EXPECT_GT(neg.pnewdt, 1.0) << last_error();
    EXPECT_EQ(neg.stress, ref.stress);
  }
  // Plane stress (NDI = 2, NTENS = 3) is not supported.
  Call c = mcc_plastic_call(4);
  c.resize(3);
  double pnewdt = 1e30;
  {
    char name[80];
    std::memset(name, ' ', 80);
    std::memcpy(name, "MCC", 3);
    double z[64] = {}, dd[9] = {};
    int ndi = 2, nshr = 1, ntens = 3, nstatv = 8, nprops = int(c.props.size()), i1 = 1, kinc = 1;
    double stress[3] = {-1e5, -1e5, 0};
    umat_(stress, z, dd, z, z, z, z, z, z, z, z, z, z, z, z, z, z, z, name, &ndi, &nshr, &ntens,
          &nstatv, c.props.data(), &nprops, z, z, &pnewdt, z, z, z, &i1, &i1, &i1, &i1, &i1, &kinc,
          80);
    EXPECT_EQ(stress[0], -1e5);
  }
  EXPECT_LT(pnewdt, 1.0);
  EXPECT_NE(last_error().find("NDI"), std::string::npos) << last_error();
}

TEST(UmatCmname, AliasesSuffixesAndCaseSelectTheSameModel) {
  Call ref = mcc_plastic_call(6);
  ref.run();
  for (const char* name : {"MCC", "mcc", "MCC-CLAY", "MODIFIED_CAM_CLAY_SAND", "ABAQUSMCC",
                           "ABAQUS_MCC", "ABAQUS-MCC", "abaqus.mcc", "ABAQUS MCC", "modified_cam_clay"}) {
    Call c = mcc_plastic_call(6);
    c.cmname = name;
    c.run();
    EXPECT_GT(c.pnewdt, 1.0) << name << ": " << last_error();
    EXPECT_EQ(c.stress, ref.stress) << name;
  }
  // rejected: a leading blank, two separators after ABAQUS, letters after the alias
  for (const char* name : {" MCC", "ABAQUS__MCC", "ABAQUS-_MCC", "MCCX"}) {
    Call c = mcc_plastic_call(6);
    c.cmname = name;
    c.run();
    EXPECT_LT(c.pnewdt, 1.0) << name;
    EXPECT_NE(last_error().find("CMNAME"), std::string::npos) << name << ": " << last_error();
  }
}

TEST(UmatHelpers, NstatvNpropsAndNamesFollowTheModelTables) {
  for (const char* m : {"microstructural", "modified_cam_clay", "original_cam_clay", "linear_elastic"}) {
    const int ns = int(models::state_infos(m).size()), np = int(models::parameter_infos(m).size());
    EXPECT_EQ(microplast_umat_nstatv(m), ns + 3) << m;
    EXPECT_EQ(microplast_umat_nprops(m), np + 6) << m;
    char name[64];
    for (int i = 0; i < np; ++i) {
      ASSERT_EQ(microplast_umat_prop_name(m, i, name, sizeof name), 0);
      EXPECT_EQ(std::string(name), std::string(models::parameter_infos(m)[std::size_t(i)].name));
    }
    ASSERT_EQ(microplast_umat_prop_name(m, np + 4, name, sizeof name), 0);
    EXPECT_STREQ(name, "initial_ocr");
    ASSERT_EQ(microplast_umat_prop_name(m, np + 6, name, sizeof name), 0);  // the optional seventh entry
    EXPECT_STREQ(name, "step_error_tolerance");
    EXPECT_EQ(microplast_umat_prop_name(m, np + 7, name, sizeof name), -1);
    ASSERT_EQ(microplast_umat_statev_name(m, ns, name, sizeof name), 0);
    EXPECT_STREQ(name, "umat_initialised");
  }
  EXPECT_EQ(microplast_umat_nstatv("no_such_model"), -1);
}

TEST(UmatHelpers, PropsFromModelFileReproduceTheCxxModel) {
  const std::string file = source_dir + "/material/data/mcc_example.json";
  double props[64];
  int nprops = 0;
  char msg[512];
  ASSERT_EQ(microplast_umat_props_from_file(file.c_str(), "", props, 64, &nprops, msg, sizeof msg), 0)
      << msg;
  ASSERT_EQ(nprops, microplast_umat_nprops("modified_cam_clay"));
  EXPECT_DOUBLE_EQ(props[0], 0.077);                 // lambda
  EXPECT_NEAR(props[nprops - 1], 0.788, 1e-12);      // e0 = v0 - 1
  EXPECT_DOUBLE_EQ(props[nprops - 2], 1.0);          // OCR = p_c0/p0
  double p0 = 0;
  ASSERT_EQ(microplast_umat_initial_mean_stress(file.c_str(), &p0, msg, sizeof msg), 0) << msg;
  EXPECT_DOUBLE_EQ(p0, 200e3);

  const io::MaterialSpec spec = io::load_material(file);
  const auto model = io::build_model(spec);
  const StateVector s0 = model->initial_state(spec.initial);
  Vector6 de;
  de << -1e-3, 2e-4, 2e-4, 1e-4, 0, 0;
  const Result r = model->integrate(spec.initial.stress, s0, de, spec.integration);
  ASSERT_TRUE(is_success(r.status));

  Call c;
  c.cmname = "MCC";
  c.props.assign(props, props + nprops);
  umat_test::start_isotropic(c, p0, "modified_cam_clay");
  double dv[6];
  umat::mandel_to_strain(de, dv, 6);
  c.dstran.assign(dv, dv + 6);
  c.run();
  ASSERT_GT(c.pnewdt, 1.0) << last_error();
  double sv[6];
  umat::mandel_to_stress(r.stress, sv, 6);
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(c.stress[std::size_t(i)], sv[i], 1e-9 * p0);
}

TEST(UmatHelpers, PropsFromCalibrationFileForBothModelsAndErrorsNameTheField) {
  const std::string file = source_dir + "/material/data/paper_calibration.json";
  double props[64];
  int nprops = 0;
  char msg[512];
  for (const char* m : {"microstructural", "modified_cam_clay"}) {
    ASSERT_EQ(microplast_umat_props_from_file(file.c_str(), m, props, 64, &nprops, msg, sizeof msg), 0)
        << msg;
    EXPECT_EQ(nprops, microplast_umat_nprops(m));
  }
  EXPECT_DOUBLE_EQ(props[2], 0.856);  // M of the modified Cam-clay section
  // Too small a buffer.
  EXPECT_NE(microplast_umat_props_from_file(file.c_str(), "microstructural", props, 4, &nprops, msg,
                                            sizeof msg),
            0);
  // A broken file: the message names the file and the field.
  const std::string bad = ::testing::TempDir() + "/bad_lambda.json";
  std::ofstream(bad) << R"({"model": "modified_cam_clay", "parameters": {"lambda": 1.5, "kappa": 0.01,
      "M": 1, "nu": 0.3, "e_N": 1}})";
  EXPECT_NE(microplast_umat_props_from_file(bad.c_str(), "", props, 64, &nprops, msg, sizeof msg), 0);
  EXPECT_NE(std::string(msg).find("parameters.lambda"), std::string::npos) << msg;
  EXPECT_NE(std::string(msg).find("bad_lambda.json"), std::string::npos) << msg;
}

TEST(UmatDocs, PropsAndStatevTablesInDocsMatchTheCode) {
  // docs/umat.md holds one PROPS and one STATEV table per model; each must
  // equal the table generated here from the library (printed on failure).
  std::ifstream in(source_dir + "/docs/umat.md");
  ASSERT_TRUE(in) << "docs/umat.md missing";
  std::stringstream text;
  text << in.rdbuf();
  const std::string doc = text.str();
  // original Cam-clay shares the Cam-clay section's tables (the same parameters and state), so
  // its generated tables must be found there too
  for (const char* m : {"microstructural", "modified_cam_clay", "original_cam_clay", "linear_elastic"}) {
    // the defaults the PROPS table states are those of IntegrationOptions
    EXPECT_EQ(IntegrationOptions{}.substep_tolerance, 1e-4);
    EXPECT_EQ(IntegrationOptions{}.yield_tolerance, 1e-10);
    EXPECT_EQ(IntegrationOptions{}.max_iterations, 50);
    std::ostringstream props, statev;
    props << "| PROPS | name | unit | bounds | meaning |\n|---|---|---|---|---|\n";
    int k = 1;
    for (const auto& s : models::parameter_specs(m))
      props << "| " << k++ << " | `" << s.info.name << "` | " << s.info.unit << " | "
            << models::format_bounds(s) << " | " << s.info.description << " |\n";
    const int p = k - 1;
    for (int t = 0; t < umat::n_props_tail; ++t)
      props << "| " << p + t + 1 << " | `" << umat::props_tail[t].name << "` | - | - | " << umat::props_tail[t].description << " |\n";
    statev << "| STATEV | name | unit | meaning |\n|---|---|---|---|\n";
    k = 1;
    for (const auto& s : models::state_infos(m))
      statev << "| " << k++ << " | `" << s.name << "` | " << s.unit << " | " << s.description << " |\n";
    statev << "| " << k++ << " | `umat_initialised` | - | 1 once the state was built from STRESS and PROPS |\n";
    statev << "| " << k++ << " | `umat_status` | - | status of the last call (0 converged, 1 unreliable, 2 max iterations, 3 non-finite input, 4 inadmissible state, 5 inadmissible parameters) |\n";
    statev << "| " << k++ << " | `umat_iterations` | - | local iterations or substeps of the last call |\n";
    EXPECT_NE(doc.find(props.str()), std::string::npos)
        << "docs/umat.md lacks the PROPS table of " << m << ":\n" << props.str();
    EXPECT_NE(doc.find(statev.str()), std::string::npos)
        << "docs/umat.md lacks the STATEV table of " << m << ":\n" << statev.str();
  }
}

// Energies: SSE + SPD = the trapezoidal work sum (s_n + s)/2 : d eps (exact
// identity, 1e-12 relative); linear elasticity: SSE = s : eps / 2 after any
// number of proportional increments (trapezoid exact for linear, 1e-12),
// SPD = 0 (1e-12 of SSE); modified Cam-clay loaded plastically: SPD > 0 and
// growing on every plastic increment; SCD left as received.
TEST(UmatEnergies, ElasticEnergyIsHalfStressStrainAndPlasticDissipationIsPositive) {
  {
    Call c;
    c.cmname = "LINEAR_ELASTIC";
    c.props = umat_test::props_for("linear_elastic", {{"E", 2e8}, {"nu", 0.25}});
    umat_test::start_isotropic(c, 0.0, "linear_elastic");
    c.scd = 7.0;
    const double d[6] = {-1e-4, 0.3e-4, 0.2e-4, 0.5e-4, 0, -0.1e-4};
    std::vector<double> eps(6, 0.0);
    for (int k = 0; k < 5; ++k) {
      for (int i = 0; i < 6; ++i) c.dstran[std::size_t(i)] = d[i];
      c.run();
      for (int i = 0; i < 6; ++i) eps[std::size_t(i)] += d[i];
    }
    double half_work = 0;  // Voigt with engineering shear: s . gamma
    for (int i = 0; i < 6; ++i) half_work += 0.5 * c.stress[std::size_t(i)] * eps[std::size_t(i)];
    EXPECT_NEAR(c.sse / half_work, 1.0, 1e-12);
    EXPECT_NEAR(c.spd, 0.0, 1e-12 * c.sse);
    EXPECT_EQ(c.scd, 7.0);
  }
  {
    Call c;
    c.cmname = "MODIFIED_CAM_CLAY";
    c.props = umat_test::props_for("modified_cam_clay", umat_test::mcc_parameters());
    umat_test::start_isotropic(c, 100e3, "modified_cam_clay");
    double work = 0, spd_prev = 0;
    for (int k = 0; k < 20; ++k) {
      const std::vector<double> s_n = c.stress;
      const double d[6] = {-2e-4, 0.5e-4, 0.5e-4, 0, 0, 0};
      for (int i = 0; i < 6; ++i) c.dstran[std::size_t(i)] = d[i];
      c.run();
      ASSERT_GT(c.pnewdt, 1.0) << last_error();
      for (int i = 0; i < 6; ++i) work += 0.5 * (s_n[std::size_t(i)] + c.stress[std::size_t(i)]) * d[i];
      EXPECT_GT(c.spd, spd_prev) << "increment " << k;
      spd_prev = c.spd;
    }
    EXPECT_NEAR((c.sse + c.spd) / work, 1.0, 1e-12);
    EXPECT_GT(c.spd, 0.1 * work);
  }
}

// The optional seventh tail entry, step_error_tolerance (NPROPS = P + 7, implicit only):
//  * 0 gives the P + 6 call bit for bit (stress, DDSDDE, STATEV; PNEWDT untouched);
//  * one drained shear increment of 1 % from the normally consolidated state (paper calibration,
//    NTENS = 4, plane strain, the 2D invariants) has a local error estimate far above 1e-3: PNEWDT < 1,
//    umat_status 1, the message names the estimate and the tolerance, the result is kept;
//  * a host that cuts the increment by PNEWDT until a call leaves it alone is accepted within 8
//    attempts (measured 3: two cuts to 0.1, the ratio's floor), and the accepted increment's stress
//    is within 2e-3 of the same increment taken in 1000 calls without the option (measured 5.4e-4
//    of |sigma|);
//  * a tolerance above 1, or with explicit substepping, is a configuration error naming
//    PROPS(P + 7).
TEST(UmatStepError, ToleranceCutsAnIncrementWhoseEstimateExceedsItAndZeroChangesNothing) {
  constexpr double tol = 1e-3;
  auto start = [](std::vector<double> props) {
    Call c;
    c.cmname = "MICROSTRUCTURAL";
    c.resize(4);
    c.props = std::move(props);
    umat_test::start_isotropic(c, 100e3, "microstructural");
    Call init = c;  // initialise STATEV with a zero increment
    init.run();
    c.statev = init.statev;
    c.stress = init.stress;
    return c;
  };
  const std::vector<double> standard = umat_test::props_for("microstructural", umat_test::microstructural_parameters());
  std::vector<double> off = standard, on = standard;
  off.push_back(0.0);
  on.push_back(tol);
  const double de[4] = {-1e-2, 0.5e-2, 0, 0};  // axial compression with lateral extension (tension positive)
  auto with_increment = [&](Call c, double h) {
    for (int i = 0; i < 4; ++i) c.dstran[std::size_t(i)] = h * de[i];
    return c;
  };
  // 0 = off: the standard layout's call bit for bit
  Call a = with_increment(start(standard), 1), b = with_increment(start(off), 1);
  a.run();
  b.run();
  EXPECT_EQ(a.stress, b.stress);
  EXPECT_EQ(a.ddsdde, b.ddsdde);
  EXPECT_EQ(a.statev, b.statev);
  EXPECT_GT(b.pnewdt, 1.0) << last_error();
  // on: the whole increment is cut, the result kept and the reason named
  const int ns = microplast_umat_nstatv("microstructural") - 3;
  Call big = with_increment(start(on), 1);
  big.run();
  ASSERT_LT(big.pnewdt, 1.0);
  EXPECT_EQ(big.statev[std::size_t(ns + 1)], 1.0) << "umat_status";
  EXPECT_EQ(big.stress, a.stress) << "the result is kept";
  EXPECT_NE(last_error().find("local error estimate"), std::string::npos) << last_error();
  EXPECT_NE(last_error().find("step_error_tolerance 0.001"), std::string::npos) << last_error();
  // a host's cutback
  double h = 1;
  int attempts = 1;
  Call step = big;
  while (step.pnewdt < 1.0 && attempts < 12) {
    h *= step.pnewdt;
    step = with_increment(start(on), h);
    step.run();
    ++attempts;
  }
  ASSERT_GE(step.pnewdt, 1.0) << "not accepted after " << attempts << " attempts: " << last_error();
  EXPECT_LE(attempts, 8);
  // the accepted increment against 1000 calls without the option
  Call fine = start(off);
  for (int k = 0; k < 1000; ++k) {
    fine = with_increment(fine, h / 1000);
    fine.run();
    ASSERT_GT(fine.pnewdt, 1.0) << last_error();
  }
  double diff = 0, norm = 0;
  for (int i = 0; i < 4; ++i) {
    const double w = i == 3 ? 2 : 1;  // the shear component twice (tensor norm)
    diff += w * std::pow(step.stress[std::size_t(i)] - fine.stress[std::size_t(i)], 2);
    norm += w * std::pow(fine.stress[std::size_t(i)], 2);
  }
  const double error = std::sqrt(diff / norm);
  std::printf("accepted fraction %.4g after %d attempts, stress error %.3g (tolerance %g)\n", h, attempts, error, tol);
  EXPECT_LT(error, 2 * tol);
  // configuration errors name PROPS(P + 7)
  std::vector<double> too_large = standard, explicit_on = standard;
  too_large.push_back(2.0);
  explicit_on[standard.size() - 6] = 1.0;  // integrator = explicit substepping
  explicit_on.push_back(tol);
  const std::string entry = "PROPS(" + std::to_string(standard.size() + 1) + ") (step_error_tolerance)";
  for (const auto& [props, words] : {std::pair{too_large, std::string("in (0, 1]")},
                                     std::pair{explicit_on, std::string("implicit integrator only")}}) {
    Call c = with_increment(start(standard), 1);
    c.props = props;
    c.run();
    EXPECT_LE(c.pnewdt, 0.25);
    EXPECT_NE(last_error().find(entry), std::string::npos) << last_error();
    EXPECT_NE(last_error().find(words), std::string::npos) << last_error();
  }
}
