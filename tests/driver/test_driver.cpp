// Material-point driver: the mixed-control solver against analytic answers.
//
// Expected answers and tolerances (stated per test):
//  * linear elasticity, uniaxial stress by mixed control (eps_1 driven,
//    sigma_2 = sigma_3 = 0): sigma_1 = E eps_1, eps_2 = eps_3 = -nu eps_1,
//    to 1e-9 relative (a linear problem: Newton is exact after one iteration);
//  * modified Cam-clay, isotropic compression on the NCL: de/d ln p = -lambda
//    (rate equations: d eps_v = lambda dp/((1+e)p), de = -(1+e) d eps_v); the
//    integrated slope differs from lambda by a first-order error in the step,
//    checked to 1e-3 relative with 400 increments over ln(4), and halving the
//    steps halves it (ratio of the errors at 200 and 400 increments in [1.9, 2.1]);
//  * undrained triaxial: eps_vol = 0 to 1e-12 at every row; modified
//    Cam-clay from the NCL reaches the closed-form critical state
//    p_f = p0 2^(-(lambda-kappa)/lambda), q_f = M p_f, to 0.5 %;
//  * stress-controlled targets: sigma_3 held at 100 kPa to 1e-10 relative (the
//    global Newton's tolerance is 1e-11 relative); isotropic p reaches
//    p_max = 400 kPa to 1e-10 relative; drained compression approaches
//    q/p = M = 1 from below (> 0.9 M at eps_1 = 10 %);
//  * constant-p biaxial (the DEM's path): (sigma_1+sigma_3)/2 = p0 to 1e-10 relative,
//    eps_2 = 0 to 1e-14;
//  * DEM comparison of a run with itself: RMS < 1e-12; against another model > 1e-3;
//    against a copy with known errors (ratio + 0.05, eps_v + 0.02 x): RMS 0.05 and
//    0.02 sqrt(mean x^2) to 1e-9 relative;
//  * every preset on the microstructural model: the constraints that define it at
//    every row (stresses to 1e-9 p0, eps_2 = 0 to 1e-14, eps_vol = 0 to 1e-12) and its
//    end (p_max then p0; +a then 0; eps_1 = eps_max to 1e-12);
//  * scale invariance: a path at p0 and at 1e8 p0 with every stress-like parameter scaled alike
//    gives stress ratios and sigma_1/(1e8 sigma_1) equal to 1e-11 relative, strains to 1e-11;
//  * dependent constraints refused and uniaxial stress solved (sigma_1 = E eps_1 to 1e-9) at
//    E = 1e8 and 1e16 Pa.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include <microplast/accuracy/paper_models.hpp>
#include <microplast/driver/point_driver.hpp>
#include <microplast/model.hpp>
#include <microplast/support/error.hpp>

using namespace microplast;
using namespace microplast::driver;

namespace {

ParameterSet mcc3d() {
  return {{"lambda", 0.1}, {"kappa", 0.02}, {"M", 1.0}, {"nu", 0.3}, {"e_N", 1.2}, {"invariants", 1}};
}

InitialConditions isotropic(double p, double ocr = 1.0) {
  InitialConditions ic;
  ic.stress << -p, -p, -p, 0, 0, 0;
  ic.overconsolidation_ratio = ocr;
  return ic;
}

Constraint make(const char* q, Constraint::Mode mode, double value = 0) {
  bool stress = false;
  Constraint c;
  c.coefficients = quantity_coefficients(q, &stress);
  c.stress = stress;
  c.mode = mode;
  c.value = value;
  c.label = q;
  return c;
}

Step with_shear_holds(Step s) {
  for (const char* q : {"eps_13", "eps_12", "eps_23"}) s.constraints.push_back(make(q, Constraint::Mode::hold));
  return s;
}

}  // namespace

TEST(DriverLinearElastic, UniaxialStressFromMixedControl) {
  const double E = 1e8, nu = 0.3, eps = 1e-3;
  const auto model = make_model("linear_elastic", {{"E", E}, {"nu", nu}});
  Path path;
  Step s;
  s.increments = 10;
  s.constraints = {make("eps_1", Constraint::Mode::target, eps),
                   make("sigma_2", Constraint::Mode::target, 0.0),
                   make("sigma_3", Constraint::Mode::target, 0.0)};
  path.steps.push_back(with_shear_holds(s));
  const RunResult r = run_path(*model, InitialConditions{}, path, DriverOptions{});
  ASSERT_TRUE(r.completed) << r.message;
  const auto& t = r.table;
  const std::size_t last = t.n_rows() - 1;
  EXPECT_NEAR(t.at(last, "sigma_1"), E * eps, 1e-9 * E * eps);
  EXPECT_NEAR(t.at(last, "eps_3"), -nu * eps, 1e-9 * eps);
  EXPECT_NEAR(t.at(last, "eps_2"), -nu * eps, 1e-9 * eps);
  EXPECT_NEAR(t.at(last, "sigma_3"), 0.0, 1e-9 * E * eps);
  EXPECT_NEAR(t.at(last, "sigma_2"), 0.0, 1e-9 * E * eps);
}

namespace {
double ncl_slope(int increments) {
  const auto model = make_model("modified_cam_clay", mcc3d());
  Path path;
  path.geometry = Geometry::triaxial;
  Step s;
  s.increments = increments;
  s.constraints = {make("sigma_1", Constraint::Mode::target, 400e3),
                   make("sigma_2", Constraint::Mode::target, 400e3),
                   make("sigma_3", Constraint::Mode::target, 400e3)};
  path.steps.push_back(with_shear_holds(s));
  const RunResult r = run_path(*model, isotropic(100e3), path, DriverOptions{});
  EXPECT_TRUE(r.completed) << r.message;
  const auto& t = r.table;
  const std::size_t last = t.n_rows() - 1;
  EXPECT_NEAR(t.at(last, "p"), 400e3, 1e-10 * 400e3);  // stress target reached
  return (t.at(0, "e") - t.at(last, "e")) / std::log(t.at(last, "p") / t.at(0, "p"));
}
}  // namespace

TEST(DriverModifiedCamClay, IsotropicCompressionFollowsTheNclWithSlopeLambda) {
  const double lambda = 0.1;
  const double s400 = ncl_slope(400), s200 = ncl_slope(200);
  EXPECT_NEAR(s400, lambda, 1e-3 * lambda);
  // First-order convergence: halving the step halves the error (ratio 2; measured 2.0038, held to [1.9, 2.1]).
  const double ratio = (s200 - lambda) / (s400 - lambda);
  EXPECT_GT(ratio, 1.9) << "slope error " << s200 - lambda << " at 200 and " << s400 - lambda << " at 400 steps";
  EXPECT_LT(ratio, 2.1) << "slope error " << s200 - lambda << " at 200 and " << s400 - lambda << " at 400 steps";
  RecordProperty("error_ratio_200_over_400", std::to_string(ratio));
}

TEST(DriverModifiedCamClay, UndrainedTriaxialKeepsVolumeAndReachesClosedFormCriticalState) {
  const double lambda = 0.1, kappa = 0.02, M = 1.0, p0 = 100e3;
  const auto model = make_model("modified_cam_clay", mcc3d());
  PresetOptions o;
  o.p0 = p0;
  o.eps_max = 0.3;
  o.increments = 600;
  const RunResult r = run_path(*model, isotropic(p0), make_preset("undrained_triaxial", o), DriverOptions{});
  ASSERT_TRUE(r.completed) << r.message;
  const auto& t = r.table;
  for (std::size_t i = 0; i < t.n_rows(); ++i) {
    ASSERT_NEAR(t.at(i, "eps_vol"), 0.0, 1e-12) << "row " << i;
    ASSERT_NEAR(t.at(i, "sigma_2"), t.at(i, "sigma_3"), 1e-6) << "row " << i;
  }
  const std::size_t last = t.n_rows() - 1;
  const double pf = p0 * std::pow(2.0, -(lambda - kappa) / lambda);
  EXPECT_NEAR(t.at(last, "p"), pf, 5e-3 * pf);
  EXPECT_NEAR(t.at(last, "q"), M * pf, 5e-3 * M * pf);
}

TEST(DriverStressControl, DrainedTriaxialHoldsSigma3AndConstantPHoldsP) {
  const auto model = make_model("modified_cam_clay", mcc3d());
  PresetOptions o;
  o.p0 = 100e3;
  o.eps_max = 0.1;
  o.increments = 200;
  {
    const RunResult r = run_path(*model, isotropic(100e3, 2.0), make_preset("drained_triaxial", o),
                                 DriverOptions{});
    ASSERT_TRUE(r.completed) << r.message;
    for (std::size_t i = 0; i < r.table.n_rows(); ++i) {
      ASSERT_NEAR(r.table.at(i, "sigma_3"), 100e3, 1e-10 * 100e3);
      ASSERT_NEAR(r.table.at(i, "sigma_2"), 100e3, 1e-10 * 100e3);
      // Drained compression approaches the critical state q/p = M = 1 from below.
      ASSERT_LT(r.table.at(i, "q") / r.table.at(i, "p"), 1.0);
    }
    const std::size_t last = r.table.n_rows() - 1;
    EXPECT_GT(r.table.at(last, "q") / r.table.at(last, "p"), 0.9);
  }
  {
    const RunResult r = run_path(*model, isotropic(100e3), make_preset("constant_p", o), DriverOptions{});
    ASSERT_TRUE(r.completed) << r.message;
    for (std::size_t i = 0; i < r.table.n_rows(); ++i) {
      ASSERT_NEAR(r.table.at(i, "p"), 100e3, 1e-10 * 100e3);
      ASSERT_NEAR(r.table.at(i, "eps_2"), 0.0, 1e-14);
    }
    EXPECT_GT(r.table.at(r.table.n_rows() - 1, "stress_ratio"), 1.5);
  }
}

TEST(DriverPresets, EveryPresetRunsOnTheMicrostructuralModel) {
  // The paper calibration (material/data/paper_calibration.json), the fixture
  // shared with tests/accuracy and microplast-accuracy (paper_models.hpp).
  const accuracy::PaperModel paper = accuracy::paper_model("microstructural");
  const Model* model = paper.model.get();
  PresetOptions o;
  o.p0 = 50e3;
  o.eps_max = 0.05;
  o.increments = 100;
  o.p_max = 200e3;
  o.cycles = 1;
  o.amplitude = 0.005;
  const double p0 = 50e3, tol = 1e-9 * p0;  // stress rows: the global Newton's 1e-11 relative, with margin
  for (const auto& name : preset_names()) {
    const RunResult r = run_path(*model, isotropic(p0), make_preset(name, o), DriverOptions{});
    EXPECT_TRUE(r.completed) << name << ": " << r.message;
    EXPECT_TRUE(r.table.has_column("N"));
    EXPECT_TRUE(r.table.has_column("p_x"));
    const auto& t = r.table;
    ASSERT_GT(t.n_rows(), 2u) << name;
    for (std::size_t i = 0; i < t.n_rows(); ++i)
      for (double v : t.row(i)) ASSERT_TRUE(std::isfinite(v)) << name;
    // What defines each preset (docs/driver.md, "Presets"), at every row, and where it ends.
    const std::size_t last = t.n_rows() - 1;
    double p_peak = 0, eps1_max = 0;
    for (std::size_t i = 0; i < t.n_rows(); ++i) {
      const double s1 = t.at(i, "sigma_1"), s2 = t.at(i, "sigma_2"), s3 = t.at(i, "sigma_3");
      p_peak = std::max(p_peak, t.at(i, "p"));
      eps1_max = std::max(eps1_max, t.at(i, "eps_1"));
      if (name == "isotropic") {
        ASSERT_NEAR(s1, s3, tol) << name << " row " << i;
        ASSERT_NEAR(s2, s3, tol) << name << " row " << i;
      } else if (name == "constant_p") {
        ASSERT_NEAR(0.5 * (s1 + s3), p0, tol) << name << " row " << i;
        ASSERT_NEAR(t.at(i, "eps_2"), 0.0, 1e-14) << name << " row " << i;
      } else if (name == "constant_sigma3" || name == "cyclic") {
        ASSERT_NEAR(s3, p0, tol) << name << " row " << i;
        ASSERT_NEAR(t.at(i, "eps_2"), 0.0, 1e-14) << name << " row " << i;  // cyclic: biaxial by default
      } else if (name == "drained_triaxial") {
        ASSERT_NEAR(s3, p0, tol) << name << " row " << i;
        ASSERT_NEAR(s2, p0, tol) << name << " row " << i;
      } else if (name == "undrained_triaxial") {
        ASSERT_NEAR(t.at(i, "eps_vol"), 0.0, 1e-12) << name << " row " << i;
        ASSERT_NEAR(s2, s3, tol) << name << " row " << i;
      } else {
        ADD_FAILURE() << "preset " << name << " has no check here";
      }
    }
    if (name == "isotropic") {
      EXPECT_NEAR(p_peak, o.p_max, 1e-10 * o.p_max);  // loaded to p_max ...
      EXPECT_NEAR(t.at(last, "p"), p0, 1e-10 * p0);   // ... and unloaded to p_end = p0
    } else if (name == "cyclic") {
      EXPECT_NEAR(eps1_max, o.amplitude, 1e-12);      // +a reached
      EXPECT_NEAR(t.at(last, "eps_1"), 0.0, 1e-12);   // and back to 0
    } else {
      EXPECT_NEAR(t.at(last, "eps_1"), o.eps_max, 1e-12) << name;
    }
  }
}

// The isotropic preset loads from p0 to p_max and unloads to p_end: p_max <= p0 or p_end > p_max is
// refused by make_preset itself (std::invalid_argument with the three numbers), not only by the
// command line; the bounds themselves are taken (p_end = p_max: an unloading of zero length).
TEST(DriverPresets, IsotropicPresetRefusesAPMaxAtOrBelowP0AndAPEndAbovePMax) {
  PresetOptions o;
  o.p0 = 50e3;
  for (const auto& [p_max, p_end] : {std::pair{50e3, 0.0}, std::pair{40e3, 0.0}, std::pair{200e3, 300e3}}) {
    o.p_max = p_max;
    o.p_end = p_end;
    try {
      (void)make_preset("isotropic", o);
      ADD_FAILURE() << "p_max " << p_max << ", p_end " << p_end << " accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("needs p0 < p_max and p_end <= p_max, got p0 = 50000"), std::string::npos)
          << e.what();
    }
  }
  o.p_max = 200e3;
  o.p_end = 200e3;
  const Path path = make_preset("isotropic", o);
  ASSERT_EQ(path.steps.size(), 2u);
}

// preset_reads is make_preset's list of the options each preset reads, written down once (the
// command line refuses the others). Expected: changing one option changes the path of exactly the
// presets preset_reads names for it (paths compared field by field, exactly), every preset reads
// increments, and an unknown preset or field is std::invalid_argument.
TEST(DriverPresets, EachPresetReadsExactlyTheOptionsItsTableNames) {
  auto same = [](const Path& a, const Path& b) {
    if (a.geometry != b.geometry || a.steps.size() != b.steps.size()) return false;
    for (std::size_t k = 0; k < a.steps.size(); ++k) {
      const Step &s = a.steps[k], &t = b.steps[k];
      if (s.duration != t.duration || s.increments != t.increments || s.constraints.size() != t.constraints.size())
        return false;
      for (std::size_t j = 0; j < s.constraints.size(); ++j) {
        const Constraint &c = s.constraints[j], &d = t.constraints[j];
        if (c.stress != d.stress || c.coefficients != d.coefficients || c.mode != d.mode || c.value != d.value ||
            c.label != d.label)
          return false;
      }
    }
    return true;
  };
  PresetOptions base;
  base.p0 = 50e3;
  using Change = std::function<void(PresetOptions&)>;
  const std::vector<std::pair<std::string, Change>> changes = {
      {"eps_max", [](PresetOptions& o) { o.eps_max = 0.1; }},
      {"increments", [](PresetOptions& o) { o.increments = 200; }},
      {"p_max", [](PresetOptions& o) { o.p_max = 2e6; }},
      {"p_end", [](PresetOptions& o) { o.p_end = 3e5; }},
      {"amplitude", [](PresetOptions& o) { o.amplitude = 0.02; }},
      {"cycles", [](PresetOptions& o) { o.cycles = 2; }},
      {"cyclic_geometry", [](PresetOptions& o) { o.cyclic_geometry = Geometry::triaxial; }}};
  for (const auto& [field, change] : changes) {
    PresetOptions changed = base;
    change(changed);
    std::vector<std::string> changed_presets;
    for (const std::string& name : preset_names()) {
      const bool differs = !same(make_preset(name, base), make_preset(name, changed));
      EXPECT_EQ(differs, preset_reads(name, field)) << name << ", " << field;
      if (differs) changed_presets.push_back(name);
    }
    EXPECT_EQ(presets_reading(field), changed_presets) << field;
  }
  EXPECT_EQ(presets_reading("increments"), preset_names());
  EXPECT_THROW((void)preset_reads("triaxial", "eps_max"), std::invalid_argument);
  EXPECT_THROW((void)preset_reads("cyclic", "p0"), std::invalid_argument);
}

TEST(DriverPaths, MalformedPathFilesAreRejectedNamingTheField) {
  auto expect_error = [](const std::string& text, const std::string& field) {
    try {
      (void)parse_path(text, "test_path.json");
      ADD_FAILURE() << "accepted: " << text;
    } catch (const InputError& e) {
      EXPECT_EQ(e.field(), field) << e.what();
      EXPECT_EQ(e.file(), "test_path.json");
    }
  };
  expect_error("{\"steps\": [", "(syntax)");
  expect_error(R"({"steps": []})", "steps");
  expect_error(R"({"steps": [{"impose": {"eps_7": 0.1}}]})", "steps[0].impose.eps_7");
  expect_error(R"({"steps": [{"impose": {"eps_1": 0.1, "sigma_3": "hold"}}]})", "steps[0].impose");
  expect_error(R"({"steps": [{"increments": 0, "impose": {}}]})", "steps[0].increments");
  expect_error(R"({"geometry": "round", "steps": [{"impose": {}}]})", "geometry");
  expect_error(R"({"steps": [{"impose": {"eps_1": {"rate": 1}}}]})", "steps[0].impose.eps_1.rate");
  // A valid file with a combination.
  const Path p = parse_path(R"({"name": "p const", "steps": [{"increments": 5, "impose": [
      {"quantity": "eps_1", "change": 0.01}, {"quantity": "eps_2", "hold": true},
      {"combination": {"sigma_1": 0.5, "sigma_3": 0.5}, "hold": true}]}]})",
                            "ok.json");
  ASSERT_EQ(p.steps.size(), 1u);
  EXPECT_EQ(p.steps[0].constraints.size(), 6u);
}

TEST(DriverPaths, DependentConstraintsAreRejected) {
  const auto model = make_model("linear_elastic", {{"E", 1e8}, {"nu", 0.3}});
  const Path p = parse_path(R"({"steps": [{"impose": {"sigma_1": 0, "p_2d": 0, "q_2d": 0}}]})", "dep.json");
  EXPECT_THROW((void)run_path(*model, InitialConditions{}, p, DriverOptions{}), std::invalid_argument);
}

TEST(DriverComparison, RunAgainstItselfHasZeroRmsAndAgainstAnotherModelNot) {
  const auto mcc = make_model("modified_cam_clay", {{"lambda", 0.01}, {"kappa", 0.002}, {"M", 0.856},
                                                    {"nu", 0.2}, {"e_N", 0.3076}, {"invariants", 0}});
  const auto le = make_model("linear_elastic", {{"E", 5e7}, {"nu", 0.2}});
  PresetOptions o;
  o.p0 = 50e3;
  o.eps_max = 0.1;
  o.increments = 100;
  const RunResult a = run_path(*mcc, isotropic(50e3), make_preset("constant_p", o), DriverOptions{});
  ASSERT_TRUE(a.completed) << a.message;
  const Comparison self = compare_with_dem(a.table, a.table);
  EXPECT_EQ(self.points, int(a.table.n_rows()));
  EXPECT_LT(self.rms_stress_ratio, 1e-12);
  EXPECT_LT(self.rms_eps_v, 1e-12);
  o.eps_max = 0.002;  // stays inside linear elasticity's sensible range
  const RunResult b = run_path(*le, isotropic(50e3), make_preset("constant_p", o), DriverOptions{});
  ASSERT_TRUE(b.completed);
  const Comparison other = compare_with_dem(b.table, a.table);
  EXPECT_GT(other.points, 0);
  EXPECT_GT(other.rms_stress_ratio, 1e-3);
  // A "DEM" series made from the run with known errors: every stress ratio + 0.05, eps_v +
  // c (eps_1 - eps_1,0), and both strains offset by constants (the comparison re-zeroes the DEM's
  // strains at its first row). Expected: RMS of the ratio 0.05 and of eps_v c sqrt(mean x^2), x the
  // re-zeroed eps_1, to 1e-9 relative (the interpolation at the same eps_1 is exact but for rounding).
  const double d_ratio = 0.05, c = 0.02, e1_offset = 0.01, ev_offset = 0.003;
  CsvTable dem(a.table.columns());
  const std::size_t i1 = a.table.column_index("eps_1"), iv = a.table.column_index("eps_v"),
                    ir = a.table.column_index("stress_ratio");
  double sum_x2 = 0;
  for (std::size_t i = 0; i < a.table.n_rows(); ++i) {
    std::vector<double> row = a.table.row(i);
    const double x = row[i1] - a.table.row(0)[i1];
    sum_x2 += x * x;
    row[ir] += d_ratio;
    row[iv] += c * x + ev_offset;
    row[i1] += e1_offset;
    dem.add_row(row);
  }
  const Comparison shifted = compare_with_dem(a.table, dem);
  EXPECT_EQ(shifted.points, int(a.table.n_rows()));
  EXPECT_NEAR(shifted.rms_stress_ratio / d_ratio, 1.0, 1e-9);
  EXPECT_NEAR(shifted.rms_eps_v / (c * std::sqrt(sum_x2 / a.table.n_rows())), 1.0, 1e-9);
}

TEST(DriverIntegrators, ImplicitConvergesToExplicitAtFirstOrderAlongDrainedTriaxial) {
  // Two independent integrators of the same rate equations (explicit
  // substepping at STOL = 1e-8 as the reference): the implicit backward-Euler
  // path has a first-order error in the increment size (moduli frozen over
  // each increment), so its end-of-path eps_v differs by < 2e-3 relative with
  // 300 increments over eps_1 = 10 %, and the difference halves (ratio > 1.6)
  // when the increments are doubled.
  const auto model = make_model("modified_cam_clay", mcc3d());
  PresetOptions o;
  o.p0 = 100e3;
  o.eps_max = 0.1;
  auto end_of = [&](IntegratorKind kind, int increments, const char* column) {
    o.increments = increments;
    DriverOptions opt;
    opt.integration.integrator = kind;
    opt.integration.substep_tolerance = 1e-8;
    const RunResult r = run_path(*model, isotropic(100e3), make_preset("drained_triaxial", o), opt);
    EXPECT_TRUE(r.completed) << r.message;
    EXPECT_EQ(r.table.comments().at("integrator"), to_string(kind));
    return r.table.at(r.table.n_rows() - 1, column);
  };
  const double ref = end_of(IntegratorKind::explicit_substepping, 300, "eps_v");
  const double e300 = std::abs(end_of(IntegratorKind::implicit_backward_euler, 300, "eps_v") - ref);
  const double e600 = std::abs(end_of(IntegratorKind::implicit_backward_euler, 600, "eps_v") - ref);
  EXPECT_LT(e300, 2e-3 * ref);
  EXPECT_GT(e300 / e600, 1.6);
  const double s_ref = end_of(IntegratorKind::explicit_substepping, 300, "sigma_1");
  EXPECT_NEAR(end_of(IntegratorKind::implicit_backward_euler, 300, "sigma_1"), s_ref, 1e-3 * s_ref);
}

TEST(DriverIntegrators, StepErrorToleranceBoundsTheConstantPPathErrorWhereTenIncrementsAreSixteenPercentOff) {
  // The implicit step error control (IntegrationOptions::step_error_tolerance, the driver retrying a
  // increment it flags with its ratio: retry_step_error) on the paper calibration's
  // constant-p path to eps_1 = 15 %, 10 increments, against 3000 plain increments (their own error is
  // ~1/300 of 10 increments' at first order). The largest relative error of q over the 10 increment
  // ends falls with the tolerance (measured: 16.3 % without, 2.67 / 0.607 / 0.119 % at 1e-2 / 1e-3 /
  // 1e-4, 4 / 6 / 10 retried sub-increments; the tolerance bounds each sub-increment's local error and
  // the path sums them: 2.7 / 6.1 / 11.9 tol): asserted below 20 tol, and each step of the tolerance
  // (off, 1e-2, 1e-3, 1e-4) at least 4x more accurate (measured 6.1, 4.4, 5.1). Without
  // retry_step_error the flags change no number.
  const microplast::accuracy::PaperModel pm = microplast::accuracy::paper_model("microstructural");
  PresetOptions o;
  o.p0 = pm.spec.initial_mean_stress;
  o.eps_max = 0.15;
  auto run = [&](int increments, double tol, bool cut) {
    o.increments = increments;
    DriverOptions opt;
    opt.integration.step_error_tolerance = tol;
    opt.retry_step_error = cut;
    const RunResult r = run_path(*pm.model, pm.spec.initial, make_preset("constant_p", o), opt);
    EXPECT_TRUE(r.completed) << r.message;
    return r;
  };
  const RunResult ref = run(3000, 0, false);
  auto q_error = [&](const RunResult& r) {
    double e = 0;
    const std::size_t n = r.table.n_rows() - 1, stride = (ref.table.n_rows() - 1) / n;
    for (std::size_t i = 1; i <= n; ++i) {
      const double q_ref = ref.table.at(i * stride, "q");
      e = std::max(e, std::abs(r.table.at(i, "q") - q_ref) / std::abs(q_ref));
    }
    return e;
  };
  const RunResult plain = run(10, 0, false);
  const double e_plain = q_error(plain);
  EXPECT_GT(e_plain, 0.1) << "the premise: 10 plain increments are far off";
  // the flags alone (no retry) change no number, in any row
  const RunResult flagged = run(10, 1e-3, false);
  ASSERT_EQ(flagged.table.n_rows(), plain.table.n_rows());
  for (std::size_t i = 0; i < plain.table.n_rows(); ++i)
    for (const char* col : {"sigma_1", "sigma_3", "eps_1", "eps_3", "eps_v", "q", "p_x"})
      EXPECT_EQ(flagged.table.at(i, col), plain.table.at(i, col)) << col << " row " << i;
  double previous = e_plain;
  for (double tol : {1e-2, 1e-3, 1e-4}) {
    const RunResult r = run(10, tol, true);
    const double e = q_error(r);
    std::printf("step_error_tolerance %g: q error %.3g, %ld retried sub-increments\n", tol, e, r.statistics.step_error_cuts);
    EXPECT_LT(e, 20 * tol);
    EXPECT_LT(e, previous / 4);
    EXPECT_GT(r.statistics.step_error_cuts, 0);
    // a completed run: the per-increment count (RunResult, the CLI's summary) is the statistics' count
    EXPECT_EQ(r.step_error_retries, r.statistics.step_error_cuts);
    EXPECT_LE(r.step_error_retries, r.bisections);
    previous = e;
  }
}

TEST(DriverIntegrators, StepErrorRetriesLeaveTheTensionApexAndTheInternalCutsToTheModel) {
  // A strain-controlled isotropic extension of 1 % from 100 kPa (paper calibration, microstructural,
  // K ~ p^0.5) reaches p_min after ~0.45 % and then stays at the tension apex (converged_unreliable,
  // ratio 0.5, no error estimate): a smaller increment meets it again. With the step error control
  // and its retries the path still completes, as without them, and ends at the same apex state
  // (measured: 63 retries before the apex, the 13 apex increments accepted as without the control;
  // before session 28's review mend the driver retried the apex as well and stopped at 1e-6 of an
  // increment).
  const microplast::accuracy::PaperModel pm = microplast::accuracy::paper_model("microstructural");
  Path path;
  Step s;
  s.increments = 20;
  s.constraints = {make("eps_1", Constraint::Mode::change, -0.01 / 3), make("eps_2", Constraint::Mode::change, -0.01 / 3),
                   make("eps_3", Constraint::Mode::change, -0.01 / 3)};
  path.geometry = Geometry::triaxial;
  path.steps.push_back(with_shear_holds(s));
  auto run = [&](double tol) {
    DriverOptions opt;
    opt.integration.step_error_tolerance = tol;
    opt.retry_step_error = tol > 0;
    return run_path(*pm.model, isotropic(100e3), path, opt);
  };
  const RunResult plain = run(0), controlled = run(1e-3);
  ASSERT_TRUE(plain.completed) << plain.message;
  ASSERT_TRUE(controlled.completed) << controlled.message;
  const std::size_t last = plain.table.n_rows() - 1;
  const double p_min = pm.model->parameters().at("p_min");
  EXPECT_LE(plain.table.at(last, "p"), 1.001 * p_min) << "the premise: the path ends at the apex";
  EXPECT_NEAR(controlled.table.at(last, "p"), plain.table.at(last, "p"), 1e-9 * p_min);
  EXPECT_GT(plain.statistics.unreliable, 0) << "the apex results are accepted as unreliable";
  EXPECT_EQ(controlled.statistics.unreliable, plain.statistics.unreliable) << "the same apex increments, accepted";
  EXPECT_GT(controlled.statistics.step_error_cuts, 0) << "the control did retry before the apex";
  std::printf("apex path: %ld step error retries, %ld unreliable accepted (plain: %ld)\n",
              controlled.statistics.step_error_cuts, controlled.statistics.unreliable, plain.statistics.unreliable);
}

// The driver is scale-free: its constraint system's rank test and the global Newton's singularity
// test judge rows of one scale (point_driver.cpp, rows_independent). Both models are homogeneous of
// degree 1 in stress when every stress-like parameter is scaled with the initial stress (modified
// Cam-clay: K = (1 + e) max(p, p_min)/kappa, the other parameters dimensionless, e_N only enters the
// default e0, which is given here; microstructural: K = K_ref (p/p_ref)^m_K, p_x = p_ref
// (N/N_ref)^(1/beta), p_min; material/include/microplast/elasticity/elasticity.hpp, tables.cpp), so
// a path run at p0 and at s p0 with s = 1e8 gives the same strains and stress ratios, and stresses
// s times as large. Expected, at every row: stress_ratio and sigma_1 / (s sigma_1) equal to 1e-11
// relative (the global Newton's stress tolerance), eps_v and eps_3 to 1e-11 absolute (measured: at
// most 1.5e-14 relative and 1.3e-16: the two Newton sequences are the same but for rounding).
// Before rows_independent the scaled runs (K ~ 1e15 .. 1e17 Pa) were refused: "step 1: the six
// constraints are not independent".
namespace {
RunResult run_or_fail(const Model& model, const InitialConditions& ic, const Path& path) {
  try {
    return run_path(model, ic, path, DriverOptions{});
  } catch (const std::exception& e) {
    ADD_FAILURE() << path.name << ": refused: " << e.what();
    RunResult r;
    r.completed = false;
    return r;
  }
}

void expect_scaled_alike(const RunResult& base, const RunResult& scaled, double s, const std::string& label) {
  ASSERT_TRUE(base.completed) << label << ": " << base.message;
  ASSERT_TRUE(scaled.completed) << label << " (scaled): " << scaled.message;
  ASSERT_EQ(base.table.n_rows(), scaled.table.n_rows()) << label;
  double worst_ratio = 0, worst_stress = 0, worst_strain = 0;
  for (std::size_t i = 1; i < base.table.n_rows(); ++i) {
    const double r0 = base.table.at(i, "stress_ratio"), r1 = scaled.table.at(i, "stress_ratio");
    worst_ratio = std::max(worst_ratio, std::abs(r1 - r0) / std::abs(r0));
    const double s0 = s * base.table.at(i, "sigma_1"), s1 = scaled.table.at(i, "sigma_1");
    worst_stress = std::max(worst_stress, std::abs(s1 - s0) / std::abs(s0));
    for (const char* col : {"eps_v", "eps_3"})
      worst_strain = std::max(worst_strain, std::abs(scaled.table.at(i, col) - base.table.at(i, col)));
  }
  EXPECT_LE(worst_ratio, 1e-11) << label;
  EXPECT_LE(worst_stress, 1e-11) << label;
  EXPECT_LE(worst_strain, 1e-11) << label;
  std::printf("%s: largest differences ratio %.3g, sigma_1 %.3g (relative), strains %.3g\n", label.c_str(),
              worst_ratio, worst_stress, worst_strain);
  // the premise: the path is plastic and reaches a different stress ratio than it started with
  EXPECT_GT(base.table.at(base.table.n_rows() - 1, "stress_ratio"), 1.3) << label;
}
}  // namespace

TEST(DriverScaleInvariance, StressRatiosAreTheSameToOneE11WhenP0AndTheStressLikeParametersAreScaledByOneE8) {
  const double s = 1e8;
  // modified Cam-clay: the numbers of material/data/mcc_example.json (p0 = 200 kPa -> 2e13 Pa)
  ParameterSet mcc = {{"lambda", 0.077}, {"kappa", 0.0066}, {"M", 1.2}, {"nu", 0.3},
                      {"e_N", 1.19597},  {"p_min", 1.0},    {"invariants", 1}};
  ParameterSet mcc_scaled = mcc;
  mcc_scaled["p_min"] *= s;
  const auto a = make_model("modified_cam_clay", mcc), b = make_model("modified_cam_clay", mcc_scaled);
  PresetOptions o;
  o.eps_max = 0.1;
  o.increments = 100;
  for (const char* preset : {"drained_triaxial", "constant_p"}) {
    for (double ocr : {1.0, 2.0}) {
      InitialConditions ic = isotropic(200e3, ocr), ics = isotropic(200e3 * s, ocr);
      ic.void_ratio = ics.void_ratio = 0.788;
      o.p0 = 200e3;
      const RunResult base = run_or_fail(*a, ic, make_preset(preset, o));
      o.p0 = 200e3 * s;
      const RunResult scaled = run_or_fail(*b, ics, make_preset(preset, o));
      expect_scaled_alike(base, scaled, s, std::string("modified_cam_clay ") + preset + " OCR " + std::to_string(int(ocr)));
    }
  }
  // microstructural: the paper calibration (p0 = 50 kPa -> 5e12 Pa), p_ref, K_ref and p_min scaled
  const accuracy::PaperModel pm = accuracy::paper_model("microstructural");
  ParameterSet micro_scaled = pm.model->parameters();
  for (const char* k : {"p_ref", "K_ref", "p_min"}) micro_scaled[k] *= s;
  const auto m = make_model("microstructural", micro_scaled);
  InitialConditions ics = pm.spec.initial;
  ics.stress *= s;
  for (const char* preset : {"constant_p", "drained_triaxial"}) {
    o.p0 = pm.spec.initial_mean_stress;
    const RunResult base = run_or_fail(*pm.model, pm.spec.initial, make_preset(preset, o));
    o.p0 = pm.spec.initial_mean_stress * s;
    const RunResult scaled = run_or_fail(*m, ics, make_preset(preset, o));
    expect_scaled_alike(base, scaled, s, std::string("microstructural ") + preset);
  }
}

// The scale-free rank test still refuses what is dependent at any scale, and solves what is not.
// Linear elasticity with E = 1e8 and 1e16 Pa (the second is beyond the old test on J, where the
// strain rows' pivots 1 fell below 6 eps of the stress rows' 1.35e16). Expected: three dependent
// sets refused with std::invalid_argument ("not independent") at both E: sigma_1 twice (with
// sigma_3: sigma_2 controlled by nothing), sigma_1 with p_2d and q_2d (sigma_1 = p_2d + q_2d/2),
// and p_3d with eps_vol and q_2d (the volume twice: p = K eps_vol, a stress row and a strain row);
// and uniaxial stress by mixed control solved at both: sigma_1 = E eps_1, eps_2 = eps_3 = -nu eps_1
// to 1e-9 relative. (A test that counted every nonzero pivot of J, Eigen's threshold 0, accepts the
// second and third sets at E = 1e8 and the second at 1e16: measured.)
TEST(DriverPaths, DependentConstraintsAreRefusedAndIndependentOnesSolvedAtEveryStiffnessScale) {
  const double nu = 0.3, eps = 1e-3;
  const char* dependent[] = {
      R"({"steps": [{"impose": [{"quantity": "sigma_1", "target": 0}, {"quantity": "sigma_1", "target": 0},
                                {"quantity": "sigma_3", "target": 0}]}]})",
      R"({"steps": [{"impose": {"sigma_1": 0, "p_2d": 0, "q_2d": 0}}]})",
      R"({"steps": [{"impose": {"p_3d": 0, "eps_vol": 0, "q_2d": 0}}]})"};
  for (double E : {1e8, 1e16}) {
    const auto model = make_model("linear_elastic", {{"E", E}, {"nu", nu}});
    for (const char* text : dependent) {
      const Path p = parse_path(text, "dep.json");
      ASSERT_EQ(p.steps.at(0).constraints.size(), 6u) << text;
      try {
        (void)run_path(*model, InitialConditions{}, p, DriverOptions{});
        ADD_FAILURE() << "E = " << E << ": accepted " << text;
      } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find("not independent"), std::string::npos) << e.what();
      }
    }
    Path path;
    Step s;
    s.increments = 10;
    s.constraints = {make("eps_1", Constraint::Mode::target, eps), make("sigma_2", Constraint::Mode::target, 0.0),
                     make("sigma_3", Constraint::Mode::target, 0.0)};
    path.steps.push_back(with_shear_holds(s));
    const RunResult r = run_or_fail(*model, InitialConditions{}, path);
    ASSERT_TRUE(r.completed) << "E = " << E << ": " << r.message;
    const std::size_t last = r.table.n_rows() - 1;
    EXPECT_NEAR(r.table.at(last, "sigma_1"), E * eps, 1e-9 * E * eps) << "E = " << E;
    EXPECT_NEAR(r.table.at(last, "eps_3"), -nu * eps, 1e-9 * nu * eps) << "E = " << E;
    EXPECT_NEAR(r.table.at(last, "eps_2"), -nu * eps, 1e-9 * nu * eps) << "E = " << E;
  }
}

// Low mean stress: the critical state does not depend on p. Sheared at constant p to eps_1 = 15 %
// (300 increments, implicit), a path ends on the critical state, whose stress ratio is fixed by the
// flow rule (microstructural: phi_cs; modified Cam-clay: M) whatever p0 is, even where the elastic
// range K/p is 3e5 times that at p_ref (the paper calibration's K_ref at p = 3 Pa, its p_min 1 Pa).
// Expected: the final sigma_1/sigma_3 of p0 = 3, 10, 100, 1e3, 5e4 and 1e6 Pa equal to 1e-7
// relative for the paper calibration and modified Cam-clay (mcc_example.json's numbers, e0 0.788 at
// every p0); measured 3e-11 and 1.5e-9 (the default DEM calibration: 1.4e-9). p0 = 3 Pa = 3 p_min:
// below 2-3 p_min some presets stop where their p reaches the floor (cyclic on every shipped file;
// docs/driver.md). And the premise: the ratio has left 1 (paper 1.664, Cam-clay 5.383).
TEST(DriverLowMeanStress, ConstantPShearEndsAtTheSameCriticalStateRatioFromThreePaToOneMPa) {
  const accuracy::PaperModel pm = accuracy::paper_model("microstructural");
  ParameterSet mcc = {{"lambda", 0.077}, {"kappa", 0.0066}, {"M", 1.2}, {"nu", 0.3},
                      {"e_N", 1.19597},  {"p_min", 1.0},    {"invariants", 1}};
  const auto cam_clay = make_model("modified_cam_clay", mcc);
  struct Case {
    const Model* model;
    InitialConditions base;
    double premise;
    const char* name;
  };
  InitialConditions mcc_ic;
  mcc_ic.void_ratio = 0.788;
  const Case cases[] = {{pm.model.get(), pm.spec.initial, 1.6, "microstructural (paper calibration)"},
                        {cam_clay.get(), mcc_ic, 5.0, "modified_cam_clay"}};
  for (const Case& c : cases) {
    double first = NAN, worst = 0;
    for (double p0 : {3.0, 10.0, 100.0, 1e3, 5e4, 1e6}) {
      InitialConditions ic = c.base;
      ic.stress << -p0, -p0, -p0, 0, 0, 0;
      PresetOptions o;
      o.p0 = p0;
      const RunResult r = run_or_fail(*c.model, ic, make_preset("constant_p", o));
      ASSERT_TRUE(r.completed) << c.name << ", p0 = " << p0 << ": " << r.message;
      const double ratio = r.table.at(r.table.n_rows() - 1, "stress_ratio");
      if (std::isnan(first)) first = ratio;
      worst = std::max(worst, std::abs(ratio / first - 1));
      EXPECT_GT(ratio, c.premise) << c.name << ", p0 = " << p0;
    }
    EXPECT_LE(worst, 1e-7) << c.name;
    std::printf("%s: final sigma_1/sigma_3 %.12g, largest relative difference over p0 %.3g\n", c.name, first, worst);
  }
}
