// The UMAT called from Fortran (call_umat.f90: an external SUBROUTINE UMAT
// with CHARACTER*80 CMNAME, compiled by gfortran, which appends the hidden
// string length) must give what the C++ API gives.
//
// Expected answers and tolerances:
//  * linear elasticity (E = 2e8 Pa, nu = 0.25): engineering gamma_12 = 1e-4 ->
//    sigma_12 = G gamma_12 = 8000 Pa, to 1e-12 relative;
//  * modified Cam-clay plastic step (NTENS = 6 and 4): STRESS, DDSDDE and
//    STATEV equal Model::integrate() after the Voigt<->Mandel map, to 1e-12
//    relative (the same arithmetic).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include <microplast/model.hpp>
#include <microplast/umat.h>
#include <microplast/umat_adapter.hpp>

#include "umat_test_support.hpp"

extern "C" void fortran_call_umat(const char* cmname, int ntens, int nstatv, int nprops,
                                  double* stress, double* statev, double* ddsdde,
                                  const double* stran, const double* dstran, const double* props,
                                  double* pnewdt);

using namespace microplast;

namespace {
void call_fortran(umat_test::Call& c) {
  char name[80];
  std::memset(name, ' ', sizeof name);
  std::memcpy(name, c.cmname.data(), std::min<std::size_t>(c.cmname.size(), 80));
  c.pnewdt = 1e30;
  fortran_call_umat(name, c.ntens, int(c.statev.size()), int(c.props.size()), c.stress.data(),
                    c.statev.data(), c.ddsdde.data(), c.stran.data(), c.dstran.data(),
                    c.props.data(), &c.pnewdt);
}
}  // namespace

TEST(UmatFortran, LinearElasticPureShearThroughTheFortranAbi) {
  const double E = 2e8, nu = 0.25, G = E / (2 * (1 + nu)), gamma = 1e-4;
  umat_test::Call c;
  c.cmname = "LINEAR_ELASTIC";
  c.resize(6);
  c.props = umat_test::props_for("linear_elastic", {{"E", E}, {"nu", nu}});
  umat_test::start_isotropic(c, 0.0, "linear_elastic");
  c.dstran[3] = gamma;
  call_fortran(c);
  EXPECT_GT(c.pnewdt, 1.0);
  EXPECT_NEAR(c.stress[3], G * gamma, 1e-12 * G * gamma);
  EXPECT_NEAR(c.D(3, 3), G, 1e-12 * G);
  for (int i : {0, 1, 2, 4, 5}) EXPECT_NEAR(c.stress[std::size_t(i)], 0.0, 1e-12 * G * gamma);
}

TEST(UmatFortran, ModifiedCamClayStepEqualsCxxIntegrate) {
  const auto model = make_model("modified_cam_clay", umat_test::mcc_parameters());
  for (int ntens : {6, 4}) {
    umat_test::Call c;
    c.cmname = "MODIFIED_CAM_CLAY";
    c.resize(ntens);
    c.props = umat_test::props_for("modified_cam_clay", umat_test::mcc_parameters());
    umat_test::start_isotropic(c, 100e3, "modified_cam_clay");
    const double d6[6] = {-2e-3, 5e-4, ntens == 4 ? 0.0 : 3e-4, 8e-4,
                          ntens == 4 ? 0.0 : -4e-4, ntens == 4 ? 0.0 : 2e-4};
    for (int i = 0; i < ntens; ++i) c.dstran[std::size_t(i)] = d6[i];
    call_fortran(c);
    ASSERT_GT(c.pnewdt, 1.0);

    InitialConditions ic;
    ic.stress << -100e3, -100e3, -100e3, 0, 0, 0;
    const StateVector s0 = model->initial_state(ic);
    const Result r = model->integrate(ic.stress, s0, umat::strain_to_mandel(d6, 6),
                                      IntegrationOptions{});
    ASSERT_TRUE(is_success(r.status));
    ASSERT_TRUE(r.plastic);
    const double s[6] = {1, 1, 1, std::sqrt(2.0), std::sqrt(2.0), std::sqrt(2.0)};
    const double dscale = r.tangent.cwiseAbs().maxCoeff();
    for (int i = 0; i < ntens; ++i) {
      EXPECT_NEAR(c.stress[std::size_t(i)], r.stress[i] / s[i], 1e-12 * 100e3) << i;
      for (int j = 0; j < ntens; ++j)
        EXPECT_NEAR(c.D(i, j), r.tangent(i, j) / (s[i] * s[j]), 1e-12 * dscale) << i << "," << j;
    }
    for (std::size_t k = 0; k < model->state_table().size(); ++k)
      EXPECT_DOUBLE_EQ(c.statev[k], r.state[k]);

    // The C call of the same increment is bit-identical to the Fortran call.
    umat_test::Call cc = c;
    umat_test::start_isotropic(cc, 100e3, "modified_cam_clay");
    cc.run();
    EXPECT_EQ(cc.stress, c.stress);
    EXPECT_EQ(cc.ddsdde, c.ddsdde);
  }
}
