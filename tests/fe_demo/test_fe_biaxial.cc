// Tests of the FE host microplast-fe-biaxial, run as the program a user runs
// (the real executable, its CSV output), with UMAT fixtures whose answers
// are known and, when they are built, the project's UMAT library and
// material-point driver.
//
// Expected answers and tolerances:
//  * Elastic fixture (E = 100 MPa, nu = 0.25), homogeneous specimen
//    (one cell, and 3 x 4 Q2 cells without imperfection):
//    stage 1 (isotropic, p from 5 to 50 kPa):
//      eps_1 = eps_3 = (p - p_i)(1 + nu)(1 - 2 nu)/E, sigma_2 = p_i + 2 nu (p - p_i);
//    stage 2, constant sigma_3: dsigma_1 = E/(1 - nu^2) deps_1, deps_3 = -nu/(1 - nu) deps_1,
//      dsigma_2 = nu dsigma_1;
//    stage 2, constant p: dsigma_1 = -dsigma_3 = 2 G deps_1, deps_3 = -deps_1, dsigma_2 = 0.
//    All to 1e-9 relative (Newton tolerance 1e-12, exact for a linear problem).
//    STATEV(1) of the fixture sums DSTRAN volumetric parts over the calls the host
//    keeps, so it equals -eps_v (tension-positive trace) only if the host carries
//    the history of converged increments: 1e-12 absolute.
//  * Restart strategy: the last pass on the refined mesh alone is written, and it is the
//    analytic answer again (1e-9).
//  * PNEWDT: the fixture refuses increments larger than a limit; the host must cut
//    them (log "abandoned: UMAT returned PNEWDT") and still give the analytic answer.
//  * Constant p path: (sigma_1 + sigma_3)/2 = p0 at every shear step to 1e-8 relative
//    (it is an equation of the bordered Newton system).
//  * Quadratic convergence: with the J2 fixture (consistent tangent) on the meshed
//    specimen, r_{k+1}/r_k^2 < 1e3 for the last iterations of every plastic step
//    (r_k < 1e-3, r_{k+1} > 1e-12 above the round-off floor; measured <= 10); a tangent that is wrong by a few percent gives linear convergence,
//    r_{k+1}/r_k ~ 1e-2, i.e. r_{k+1}/r_k^2 ~ 1e-2/r_k > 1e4 once r_k < 1e-6.
//  * Host perturbation tangent (Newton/Tangent = perturbation), J2 fixture returning
//    the continuum tangent (PROPS(6) = 1, as explicit integrators do: not the
//    derivative of its update), 4 x 6 meshed specimen, 10 shear steps: with the
//    UMAT's DDSDDE the Newton rate is linear (at least 1.5x the shear iterations of
//    the consistent-tangent run: measured 850 against 32) and with the perturbation
//    tangent it is quadratic again (r_{k+1}/r_k^2 < 1e3, measured 10.6; 33
//    iterations, within the consistent run's + 10 %), and the curve is that of the
//    consistent run to 1e-6 relative (measured 3e-12; all converge to 1e-12).
//  * Debug/UMAT call log + microplast-fe-umat-replay: the replayed calls give the
//    recorded stresses exactly (0 differing), and the replay's central-difference
//    check of DDSDDE reports <= 1e-5 for the consistent tangent and >= 0.05 for
//    the continuum one (the plastic points of the first shear increment).
//  * Serial vs 2 MPI ranks: the same curve to 1e-8 relative (solver tolerance).
//  * Element test vs microplast-point (project's UMAT, both models): 1e-8 relative.
//  * A malformed parameter file: exit code 2 and the entry named in the message.
//  * Energy balance (homogeneous element, J2 fixture with 3d invariants, constant sigma_3):
//    the work of the boundary tractions W_ext (external_work column) equals the change
//    of the elastic energy, V/(2E) [s1^2 + s2^2 + s3^2 - 2 nu (s1 s2 + s2 s3 + s3 s1)]
//    from the initial isotropic stress to the end, plus the plastic dissipation
//    accumulated by the host from the STATEV (plastic_work column), to 2e-3 of W_ext
//    (trapezoidal/midpoint quadrature over 40 steps; measured below 1e-4). A host that
//    dropped the dissipation would miss it by the whole D (here about 80 % of W_ext).
//  * DEM chart: a synthetic DEM time series (stage column, shearing in the last stage,
//    alternating +-10 % noise on sigma_1) is cut to its shearing stage and its running
//    mean over 1 % of eps_1 removes the noise: the chart CSV gives the noise-free ratio
//    2 to 1e-2, while the raw column keeps the +-10 %; strains count from the start of
//    shearing.
//  * VTU output (elastic fixture, 3 x 4 cells, 2 + 2 steps, VTU every step): exactly
//    biaxial_0003, _0004 and _9999999 (end), each one .pvtu and one .<rank>.vtu piece per
//    rank (deal.II's write_vtu_with_pvtu_record names, kept), every piece a complete VTU,
//    the record naming exactly the pieces of its step, and no temporary (*.tmp*) left.
//    A STATEV of 1e39 (finite in double, infinite in the VTU's single precision): no
//    biaxial_* file at all, the log names the step and the field, exit code 1, and
//    curve.csv (double) is still written with the value. A piece that cannot be renamed on
//    one of 2 ranks (a directory in its place): both ranks stop with exit code 1, no
//    record, no temporary.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <unistd.h>
#include <filesystem>
#include <iostream>
#include <map>
#include <utility>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "microplast/support/csv.hpp"
#include "microplast_test/text_files.hpp"

namespace {
namespace fs = std::filesystem;
using microplast::CsvTable;

struct Run {
  int exit_code = -1;
  std::string output;
};

std::string quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

Run run_command(const std::string& command) {
  Run r;
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  if (!pipe) return r;
  std::array<char, 4096> buffer{};
  while (fgets(buffer.data(), buffer.size(), pipe)) r.output += buffer.data();
  const int status = pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

// A copy of fe_demo/parameters.prm at `copy` with one more "Section/Entry=value" set at its end (a later
// `set` of an entry overrides the earlier one): a value that comes from the file, not from --set.
void write_prm_copy_with(const fs::path& copy, const std::string& setting) {
  std::ifstream in(std::string(FE_SOURCE_DIR) + "/fe_demo/parameters.prm");
  std::stringstream text;
  text << in.rdbuf();
  const std::size_t slash = setting.find('/'), eq = setting.find('=');
  std::ofstream(copy) << text.str() << "\nsubsection " << setting.substr(0, slash) << "\n  set "
                      << setting.substr(slash + 1, eq - slash - 1) << " = " << setting.substr(eq + 1) << "\nend\n";
}

// Runs the demo with the default parameter file and --set overrides (fresh: in an empty
// output directory; prefix: e.g. "timeout 120 ").
Run run_fe(const fs::path& out, const std::vector<std::string>& sets, int ranks = 1, bool fresh = true,
           const std::string& prefix = "", const std::string& prm = "fe_demo/parameters.prm") {
  if (fresh) fs::remove_all(out);
  std::string cmd = prefix;
  if (ranks > 1)
    cmd = std::string("OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 ") + prefix + FE_MPIEXEC +
          " --oversubscribe --mca mpi_yield_when_idle 1 -np " + std::to_string(ranks) + " ";
  cmd += quote(FE_PROGRAM) + " " + quote(std::string(FE_SOURCE_DIR) + "/" + prm);
  std::vector<std::string> all = {"Scene/Output directory=" + out.string(), "Output/PNG=false",
                                  "Output/VTU every=0", "Newton/Residual tolerance=1e-12"};
  all.insert(all.end(), sets.begin(), sets.end());
  for (const auto& s : all) cmd += " --set " + quote(s);
  return run_command(cmd);
}

const double E = 1e8, nu = 0.25, G = E / (2 * (1 + nu)), p_i = 5e3, p0 = 50e3;

std::vector<std::string> elastic(const std::string& scene, const std::string& path, double strain,
                                 const std::string& max_increment = "0") {
  return {"Material/UMAT library=" + std::string(FE_ELASTIC_UMAT),
          "Material/Model=ELASTIC",
          "Material/Properties=1e8, 0.25, " + max_increment,
          "Material/State variables=1",
          "Material/State variable names=trace_strain:1",
          "Scene/Scene=" + scene,
          "Scene/Path=" + path,
          "Geometry/Cells in x=3",
          "Geometry/Cells in y=4",
          "Geometry/Imperfection amplitude=0",
          "Refinement/Cycles=0",
          "Loading/Isotropic steps=5",
          "Loading/Shear steps=5",
          // equal steps: parameters.prm's floor (5e-4 since session 31) is for the microstructural
          // tip, and the analytic checks read the step ends at equal fractions of the strain
          "Loading/First shear increment=0",
          "Loading/Axial strain=" + std::to_string(strain)};
}

void expect_elastic_answer(const CsvTable& c, bool constant_p) {
  ASSERT_GT(c.n_rows(), 10u);
  const double iso = (p0 - p_i) * (1 + nu) * (1 - 2 * nu) / E;
  std::size_t end_of_stage1 = 0;
  for (std::size_t i = 0; i < c.n_rows(); ++i) {
    const double stage = c.at(i, "stage");
    const double s1 = c.at(i, "sigma_1"), s3 = c.at(i, "sigma_3"), s2 = c.at(i, "sigma_2");
    const double e1 = c.at(i, "eps_1"), e3 = c.at(i, "eps_3");
    EXPECT_NEAR(c.at(i, "trace_strain"), -(e1 + e3), 1e-12) << "row " << i;
    if (stage == 1) {
      const double p = s1;
      EXPECT_NEAR(s3, p, 1e-9 * p0) << "row " << i;
      EXPECT_NEAR(e1, (p - p_i) * (1 + nu) * (1 - 2 * nu) / E, 1e-9 * iso) << "row " << i;
      EXPECT_NEAR(e3, e1, 1e-9 * iso) << "row " << i;
      EXPECT_NEAR(s2, p_i + 2 * nu * (p - p_i), 1e-9 * p0) << "row " << i;
      end_of_stage1 = i;
      continue;
    }
    const double de1 = e1 - c.at(end_of_stage1, "eps_1");
    ASSERT_GT(de1, 0.0);
    if (constant_p) {
      EXPECT_NEAR(s1 - p0, 2 * G * de1, 1e-9 * 2 * G * de1) << "row " << i;
      EXPECT_NEAR(s3 - p0, -2 * G * de1, 1e-9 * 2 * G * de1) << "row " << i;
      EXPECT_NEAR(e3 - iso, -de1, 1e-9 * de1) << "row " << i;
      EXPECT_NEAR(s2, p_i + 2 * nu * (p0 - p_i), 1e-9 * p0) << "row " << i;
    } else {
      const double ds1 = E / (1 - nu * nu) * de1;
      EXPECT_NEAR(s1 - p0, ds1, 1e-9 * ds1) << "row " << i;
      EXPECT_NEAR(s3, p0, 1e-9 * p0) << "row " << i;
      EXPECT_NEAR(e3 - iso, -nu / (1 - nu) * de1, 1e-9 * de1) << "row " << i;
      EXPECT_NEAR(s2, p_i + 2 * nu * (p0 - p_i) + nu * ds1, 1e-9 * p0) << "row " << i;
    }
  }
}

const fs::path work = fs::current_path() / "fe_demo_test_output";

TEST(FeBiaxialElastic, OneElementMatchesAnalyticHomogeneousAnswerConstantSigma3) {
  const auto r = run_fe(work / "e1", elastic("element", "constant sigma3", 1e-3));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  expect_elastic_answer(CsvTable::read(work / "e1/curve.csv"), false);
}

TEST(FeBiaxialElastic, OneElementMatchesAnalyticHomogeneousAnswerConstantP) {
  const auto r = run_fe(work / "e2", elastic("element", "constant p", 1e-3));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  expect_elastic_answer(CsvTable::read(work / "e2/curve.csv"), true);
}

TEST(FeBiaxialElastic, MeshedPerfectSpecimenStaysHomogeneousAndAnalytic) {
  const auto r = run_fe(work / "e3", elastic("specimen", "constant p", 1e-3));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  expect_elastic_answer(CsvTable::read(work / "e3/curve.csv"), true);
}

TEST(FeBiaxialElastic, RestartOnRefinedMeshStartsAfreshAndKeepsTheAnalyticAnswer) {
  // Strategy restart: pass 0 on 3 x 4 cells, then refined, pass 1 from the start; the curve
  // written is the last pass's and must still be the analytic homogeneous one (1e-9), with
  // exactly one set of rows (a pass that did not reset the tables would double them).
  auto sets = elastic("specimen", "constant p", 1e-3);
  sets.push_back("Refinement/Strategy=restart");
  sets.push_back("Refinement/Cycles=1");
  sets.push_back("Refinement/Fraction=0.3");
  const auto r = run_fe(work / "e5", sets);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto passes = CsvTable::read(work / "e5/passes.csv");
  ASSERT_EQ(passes.n_rows(), 2u);
  EXPECT_GT(passes.at(1, "cells"), passes.at(0, "cells"));
  const auto c = CsvTable::read(work / "e5/curve.csv");
  EXPECT_EQ(c.n_rows(), 11u);  // initial row + 5 isotropic + 5 shear steps
  EXPECT_EQ(c.at(c.n_rows() - 1, "n_dofs"), passes.at(1, "dofs"));
  expect_elastic_answer(c, true);
}

TEST(FeBiaxialElastic, PnewdtBelowOneCutsTheIncrementAndKeepsTheAnswer) {
  // Shear increments are 2e-4 in eps_1; the fixture accepts at most 6e-5 per call.
  const auto r = run_fe(work / "e4", elastic("element", "constant sigma3", 1e-3, "6e-5"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("abandoned: UMAT returned PNEWDT"), std::string::npos) << r.output;
  const auto c = CsvTable::read(work / "e4/curve.csv");
  double cuts = 0;
  for (std::size_t i = 0; i < c.n_rows(); ++i) cuts += c.at(i, "step_cuts");
  EXPECT_GE(cuts, 5.0);  // at least one cut in each of the 5 shear steps
  expect_elastic_answer(c, false);
}

// Step growth after a cut (Loading/Step growth after = 2, factor 1.5, the Abaqus/Standard
// rule): 5 shear load steps of 2e-3 in eps_1 (element, constant sigma_3); the fixture limits
// |DSTRAN| to 6e-5 only for increments that start at the start of shearing (TIME < 1 + 1e-9:
// a cut forced once). The PNEWDT clamps give 1 -> 0.1 -> 0.015 of the first step (PNEWDT 0.1,
// then 0.5 * 6e-5 / 2e-4 = 0.15). With growth the fractions are then 0.015, 0.015, 0.0225,
// 0.0225, 0.03375, ... (x 1.5 after every 2 converged increments, at most the rest of the
// step): exactly the converged increments this rule gives (15 in the first step, computed
// below, the largest 0.171 of the step, > 10 x the cut one), then one per step. Without growth
// (Step growth after = 0, sessions 1-5) the first step needs ceil(1/0.015) = 67. Both runs give
// the analytic elastic answer (1e-9).
TEST(FeBiaxialStepControl, AfterAForcedCutTheIncrementGrowsBackByTheAbaqusRule) {
  auto increments = [](const fs::path& dir) {
    const auto n = CsvTable::read(dir / "newton.csv");
    std::vector<double> t;
    for (std::size_t i = 0; i < n.n_rows(); ++i)
      if (n.at(i, "stage") == 2 && n.at(i, "converged") == 1) t.push_back(n.at(i, "t"));
    return t;
  };
  auto settings = [](const std::string& after) {
    auto s = elastic("element", "constant sigma3", 1e-2, "6e-5, 1.000000001");
    s.push_back("Loading/Step growth after=" + after);
    return s;
  };
  // the rule, from the fraction the cuts leave (0.015 of the first step); pseudo-time 1 + k/5
  std::vector<double> expected;
  double largest = 0;
  {
    double t = 0, f = 0.015;
    int since = 0;
    while (t < 1 - 1e-12) {
      const double dt = std::min(f, 1 - t);
      largest = std::max(largest, dt);
      t += dt;
      expected.push_back(1 + t / 5);
      if (++since >= 2) {
        f = std::min(1.0, 1.5 * f);
        since = 0;
      }
    }
    for (int k = 2; k <= 5; ++k) expected.push_back(1 + k / 5.0);
  }
  ASSERT_GT(largest, 10 * 0.015);
  const fs::path dir = work / ("step_growth_" + std::to_string(getpid()));
  const auto r = run_fe(dir / "g1", settings("2"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("abandoned: UMAT returned PNEWDT"), std::string::npos) << r.output;
  const auto t = increments(dir / "g1");
  ASSERT_EQ(t.size(), expected.size()) << r.output;
  for (std::size_t i = 0; i < t.size(); ++i) EXPECT_NEAR(t[i], expected[i], 1e-12) << "increment " << i;
  expect_elastic_answer(CsvTable::read(dir / "g1/curve.csv"), false);
  const auto r0 = run_fe(dir / "g0", settings("0"));
  ASSERT_EQ(r0.exit_code, 0) << r0.output;
  EXPECT_EQ(increments(dir / "g0").size(), 67u + 4u);
  expect_elastic_answer(CsvTable::read(dir / "g0/curve.csv"), false);
  std::cout << "first shear load step after a forced cut to 0.015: " << t.size() - 4 << " increments with growth, "
            << increments(dir / "g0").size() - 4 << " without\n";
  fs::remove_all(dir);
}

// Loading/Minimum increment: the same forced cut as above leaves 0.1, then 0.015 of the first
// shear load step. With a floor of 0.02 the second cut falls below it: the run stops (exit 1)
// and the message names the entry and the fraction (0.015); with 0.01 both cuts are allowed and
// the run completes with the analytic elastic answer (1e-9).
TEST(FeBiaxialStepControl, ACutBelowTheMinimumIncrementStopsTheRunNamingTheEntry) {
  auto settings = [](const std::string& floor) {
    auto s = elastic("element", "constant sigma3", 1e-2, "6e-5, 1.000000001");
    s.push_back("Loading/Minimum increment=" + floor);
    return s;
  };
  const fs::path dir = work / ("min_increment_" + std::to_string(getpid()));
  const auto stopped = run_fe(dir / "m02", settings("0.02"));
  EXPECT_EQ(stopped.exit_code, 1) << stopped.output;
  EXPECT_NE(stopped.output.find("would be cut to 0.015 of the load step, below Loading/Minimum increment = 0.02"),
            std::string::npos)
      << stopped.output;
  const auto completed = run_fe(dir / "m01", settings("0.01"));
  ASSERT_EQ(completed.exit_code, 0) << completed.output;
  EXPECT_NE(completed.output.find("abandoned: UMAT returned PNEWDT"), std::string::npos) << completed.output;
  expect_elastic_answer(CsvTable::read(dir / "m01/curve.csv"), false);
  fs::remove_all(dir);
}

// Since session 39: a linear solve that fails (here every tangent is zero: the elastic UMAT with E = 0, which
// KLU's factorization refuses as numerically singular, Amesos error -22) is a failed Newton iteration that cuts
// the increment, as a UMAT's PNEWDT < 1 does; the run gives up after Loading/Maximum step cuts (10) naming the
// cause and exits 1. Before, the deal.II exception ended the run at the first solve with a stack trace (found by
// docs/fe_studies/prm_fuzz_s39/prm_fuzz.py: Geometry/Width = 1e9 on the one-element scene). Expected: exit 1,
// exactly 10 "abandoned: linear solver failed" increments, then "step 1: giving up after 10 cuts (linear solver
// failed (An error with error number -22", no stack trace; the same on two ranks (no rank left waiting).
TEST(FeBiaxialNewton, ASingularTangentIsAFailedIterationThatCutsTheIncrementNotACrash) {
  auto settings = elastic("element", "constant sigma3", 1e-2);
  for (auto& s : settings)
    if (s.rfind("Material/Properties=", 0) == 0) s = "Material/Properties=0, 0.25, 0";
  const fs::path dir = work / ("singular_" + std::to_string(getpid()));
  const auto count = [](const std::string& text, const std::string& what) {
    std::size_t n = 0;
    for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
    return n;
  };
  const std::string gave_up =
      "step 1: giving up after 10 cuts (linear solver failed (An error with error number -22";
  const auto serial = run_fe(dir / "serial", settings);
  EXPECT_EQ(serial.exit_code, 1) << serial.output;
  EXPECT_EQ(count(serial.output, "abandoned: linear solver failed (An error with error number -22"), 10u)
      << serial.output;
  EXPECT_NE(serial.output.find(gave_up), std::string::npos) << serial.output;
  EXPECT_EQ(serial.output.find("Stacktrace"), std::string::npos) << serial.output;
  if (!std::string(FE_MPIEXEC).empty()) {
    auto meshed = settings;
    for (auto& s : meshed)
      if (s == "Scene/Scene=element") s = "Scene/Scene=specimen";
    meshed.push_back("Refinement/Cycles=0");
    const auto two = run_fe(dir / "two", meshed, 2, true, "timeout 120 ");
    EXPECT_EQ(two.exit_code, 1) << two.output;  // (mpirun passes on the ranks' exit code; 124: timeout)
    EXPECT_NE(two.output.find(gave_up), std::string::npos) << two.output;
    EXPECT_EQ(two.output.find("Stacktrace"), std::string::npos) << two.output;
  }
  fs::remove_all(dir);
}

// Newton/Linear solver = gmres-amg, the choice for large meshes, on the elastic 3 x 4 specimen:
// the analytic homogeneous answer to 1e-9 (linear tolerance 1e-12, as the Newton one) with exit 0,
// on 1 and on 2 ranks; and with E = 0 (a zero tangent) each of the 10 attempts of the first
// increment abandoned with GMRES's residual and iteration count on one line, exit 1. Until session
// 40 the ML preconditioner was a function-local static destroyed after MPI_Finalize: every
// gmres-amg run, complete or not, ended in an MPI abort ("MPI_Comm_free() ... after MPI_FINALIZE")
// with exit 1, and a failed solve logged deal.II's paragraph of advice.
TEST(FeBiaxialNewton, GmresAmgGivesTheAnalyticAnswerAndExitsCleanlyAndAZeroTangentCutsTheIncrement) {
  auto settings = elastic("specimen", "constant p", 1e-3);
  settings.push_back("Newton/Linear solver=gmres-amg");
  settings.push_back("Newton/Linear tolerance=1e-12");
  const fs::path dir = work / ("gmres_" + std::to_string(getpid()));
  const auto serial = run_fe(dir / "serial", settings);
  ASSERT_EQ(serial.exit_code, 0) << serial.output;
  EXPECT_EQ(serial.output.find("MPI_FINALIZE"), std::string::npos) << serial.output;
  expect_elastic_answer(CsvTable::read(dir / "serial/curve.csv"), true);
  if (!std::string(FE_MPIEXEC).empty()) {
    const auto two = run_fe(dir / "two", settings, 2, true, "timeout 120 ");
    ASSERT_EQ(two.exit_code, 0) << two.output;
    EXPECT_EQ(two.output.find("MPI_FINALIZE"), std::string::npos) << two.output;
    expect_elastic_answer(CsvTable::read(dir / "two/curve.csv"), true);
  }
  for (auto& s : settings)
    if (s.rfind("Material/Properties=", 0) == 0) s = "Material/Properties=0, 0.25, 0";
  const auto zero = run_fe(dir / "zero", settings);
  EXPECT_EQ(zero.exit_code, 1) << zero.output;
  std::size_t abandoned = 0;
  const std::string what = "abandoned: linear solver failed (GMRES did not reach its tolerance: residual ";
  for (auto at = zero.output.find(what); at != std::string::npos; at = zero.output.find(what, at + 1)) {
    const auto end = zero.output.find('\n', at);
    EXPECT_NE(zero.output.substr(at, end - at).find(" iteration(s)); retrying"), std::string::npos)
        << zero.output.substr(at, end - at);
    ++abandoned;
  }
  EXPECT_EQ(abandoned, 10u) << zero.output;
  EXPECT_NE(zero.output.find("step 1: giving up after 10 cuts (linear solver failed (GMRES"), std::string::npos)
      << zero.output;
  EXPECT_EQ(zero.output.find("Stacktrace"), std::string::npos) << zero.output;
  EXPECT_EQ(zero.output.find("MPI_FINALIZE"), std::string::npos) << zero.output;
  fs::remove_all(dir);
}

// GMRES is preconditioned from the right, so that `Newton/Linear tolerance` bounds what its
// documentation names, the true residual |b - K x| <= tol |b|. Until session 41 deal.II's default,
// left preconditioning, stopped on the preconditioned residual |P^-1 (b - K x)| (displacement units,
// ~|b| / stiffness) against that force-unit bound, a far looser solve: on the shear-band specimen's
// 12 610 dofs the elastic steps took 3 Newton iterations against KLU's 2, and the peak differed from
// KLU's by 1e-11 (with right preconditioning: equal to 15 digits).
// Expected: the shear-band specimen on 16 x 24 Q2 cells (3234 dofs: large enough that the old solve
// left KLU's path; on the J2 fixture's 4 x 6 cells it did not, the AMG being as good as an exact
// inverse there), 20 constant-p shear steps to eps_1 = 0.3 %: the
// gmres-amg run takes KLU's Newton iteration count at every step (the old code took 3 at 3 of
// them), and its curve agrees with KLU's to 1e-9 (stresses relative to p0, strains relative to the
// 0.3 %).
TEST(FeBiaxialNewton, GmresAmgMeetsItsToleranceOnTheTrueResidualAndTakesTheDirectSolversNewtonPath) {
  // (the scene's own Newton tolerance, 1e-10, not run_fe's 1e-12: 100 times the linear solve's 1e-12, so that an
  // exact count does not hang on a residual at the edge of the tolerance; the old code still took 3 iterations at
  // 3 of the 20 steps with it)
  const std::vector<std::string> band = {"Geometry/Cells in x=16",  "Geometry/Cells in y=24",
                                         "Refinement/Cycles=0",     "Loading/Shear steps=20",
                                         "Loading/Axial strain=0.003", "Newton/Residual tolerance=1e-10"};
  std::map<std::string, CsvTable> timing, curve;
  for (const std::string solver : {"direct", "gmres-amg"}) {
    auto sets = band;
    sets.push_back("Newton/Linear solver=" + solver);
    const fs::path dir = work / ("true_residual_" + solver);
    const auto r = run_fe(dir, sets, 1, true, "", "fe_demo/shear_band.prm");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    timing.emplace(solver, CsvTable::read(dir / "timing.csv"));
    curve.emplace(solver, CsvTable::read(dir / "curve.csv"));
  }
  const auto &kt = timing.at("direct"), &gt = timing.at("gmres-amg");
  ASSERT_EQ(kt.n_rows(), 21u);  // the isotropic step and the 20 shear steps
  ASSERT_EQ(gt.n_rows(), kt.n_rows());
  for (std::size_t i = 0; i < kt.n_rows(); ++i)
    EXPECT_EQ(gt.at(i, "newton_iterations"), kt.at(i, "newton_iterations")) << "step " << kt.at(i, "step");
  const auto &kc = curve.at("direct"), &gc = curve.at("gmres-amg");
  ASSERT_EQ(gc.n_rows(), kc.n_rows());
  for (std::size_t i = 0; i < kc.n_rows(); ++i) {
    for (const char* column : {"sigma_1", "sigma_3", "p", "q"})
      EXPECT_NEAR(gc.at(i, column), kc.at(i, column), 1e-9 * p0) << column << ", row " << i;
    for (const char* column : {"eps_1", "eps_3", "eps_v"})
      EXPECT_NEAR(gc.at(i, column), kc.at(i, column), 1e-9 * 0.003) << column << ", row " << i;
  }
}

std::vector<std::string> j2(const std::string& path, unsigned steps, unsigned cycles) {
  return {"Material/UMAT library=" + std::string(FE_ELASTIC_UMAT),
          "Material/Model=J2",
          "Material/Properties=1e8, 0.25, 0, 1e5, 1e6",
          "Material/State variables=2",
          "Material/State variable names=eps_p_eq:2",
          "Scene/Scene=specimen",
          "Scene/Path=" + path,
          "Geometry/Cells in x=4",
          "Geometry/Cells in y=6",
          "Refinement/Strategy=during shearing",  // history transfer (also across ranks)
          "Refinement/Cycles=" + std::to_string(cycles),
          "Refinement/From axial strain=0.002",
          "Refinement/Every=4",
          "Loading/Isotropic steps=4",
          "Loading/Shear steps=" + std::to_string(steps),
          "Loading/Axial strain=0.01"};
}

TEST(FeBiaxialNewton, ConsistentTangentGivesQuadraticConvergenceOnMeshedSpecimen) {
  const auto r = run_fe(work / "n1", j2("constant p", 10, 1));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto n = CsvTable::read(work / "n1/newton.csv");
  const auto c = CsvTable::read(work / "n1/curve.csv");
  // plasticity must have happened, or this test proves nothing
  ASSERT_GT(c.at(c.n_rows() - 1, "eps_p_eq"), 1e-3);
  unsigned checked = 0;
  double worst = 0;
  for (std::size_t i = 1; i < n.n_rows(); ++i) {
    if (n.at(i, "stage") != 2 || n.at(i, "iteration") == 0 || n.at(i, "step") != n.at(i - 1, "step") ||
        n.at(i, "t") != n.at(i - 1, "t"))
      continue;
    const double rk = n.at(i - 1, "residual"), rk1 = n.at(i, "residual");
    if (rk < 1e-3 && rk1 > 1e-12) {  // r_{k+1} above the round-off floor (~1e-14)
      worst = std::max(worst, rk1 / (rk * rk));
      ++checked;
    }
  }
  EXPECT_GE(checked, 5u);
  EXPECT_LT(worst, 1e3) << "r_{k+1}/r_k^2 too large: the Newton rate is not quadratic";
  // The constant-p constraint holds at every shear step.
  for (std::size_t i = 0; i < c.n_rows(); ++i)
    if (c.at(i, "stage") == 2) {
      EXPECT_NEAR(c.at(i, "p"), p0, 1e-8 * p0) << "row " << i;
    }
}

// Sum of Newton iterations of the shearing stage, and the worst r_{k+1}/r_k^2
// of its plastic iterations (as in the quadratic-rate test above).
std::pair<double, double> shear_newton(const fs::path& dir) {
  const auto n = CsvTable::read(dir / "newton.csv");
  double iterations = 0, worst = 0;
  for (std::size_t i = 0; i < n.n_rows(); ++i) {
    if (n.at(i, "stage") != 2) continue;
    if (n.at(i, "iteration") > 0) iterations += 1;
    if (i == 0 || n.at(i, "iteration") == 0 || n.at(i, "t") != n.at(i - 1, "t")) continue;
    const double rk = n.at(i - 1, "residual"), rk1 = n.at(i, "residual");
    if (rk < 1e-3 && rk1 > 1e-12) worst = std::max(worst, rk1 / (rk * rk));
  }
  return {iterations, worst};
}

TEST(FeBiaxialNewton, PerturbationTangentRestoresQuadraticRateOfAContinuumTangentUmat) {
  auto consistent = j2("constant p", 10, 0), continuum = consistent;
  for (auto* v : {&consistent, &continuum})
    for (auto& s : *v)
      if (s.rfind("Material/Properties=", 0) == 0) s += v == &continuum ? ", 1" : ", 0";
  auto perturbed = continuum;
  perturbed.push_back("Newton/Tangent=perturbation");
  const auto a = run_fe(work / "pt_consistent", consistent);
  const auto b = run_fe(work / "pt_continuum", continuum);
  const auto c = run_fe(work / "pt_perturbed", perturbed);
  ASSERT_EQ(a.exit_code, 0) << a.output;
  ASSERT_EQ(b.exit_code, 0) << b.output;
  ASSERT_EQ(c.exit_code, 0) << c.output;
  const auto [it_a, worst_a] = shear_newton(work / "pt_consistent");
  const auto [it_b, worst_b] = shear_newton(work / "pt_continuum");
  const auto [it_c, worst_c] = shear_newton(work / "pt_perturbed");
  EXPECT_GT(it_b, 1.5 * it_a) << "the continuum tangent should cost Newton iterations, or this test proves nothing";
  EXPECT_LT(worst_a, 1e3);
  EXPECT_LT(worst_c, 1e3) << "perturbation tangent: Newton rate not quadratic";
  EXPECT_LE(it_c, 1.1 * it_a);
  const auto ca = CsvTable::read(work / "pt_consistent/curve.csv"), cc = CsvTable::read(work / "pt_perturbed/curve.csv");
  ASSERT_EQ(ca.n_rows(), cc.n_rows());
  ASSERT_GT(ca.at(ca.n_rows() - 1, "eps_p_eq"), 1e-3);
  for (std::size_t i = 0; i < ca.n_rows(); ++i)
    EXPECT_NEAR(cc.at(i, "stress_ratio"), ca.at(i, "stress_ratio"), 1e-6 * std::abs(ca.at(i, "stress_ratio"))) << "row " << i;
  std::cout << "shear iterations: consistent " << it_a << ", continuum " << it_b << ", perturbation " << it_c
            << "; worst r_{k+1}/r_k^2: " << worst_a << ", " << worst_c << "\n";
}

TEST(FeBiaxialDebug, RecordedUmatCallsReplayExactlyAndTheTangentCheckTellsConsistentFromContinuum) {
  for (const std::string mode : {"0", "1"}) {
    auto sets = j2("constant p", 10, 0);
    for (auto& s : sets)
      if (s.rfind("Material/Properties=", 0) == 0) s += ", " + mode;
    sets.push_back("Debug/UMAT call log=calls.csv");
    sets.push_back("Debug/Attempts=2");
    const fs::path dir = work / ("replay_" + mode);
    const auto r = run_fe(dir, sets);
    ASSERT_EQ(r.exit_code, 0) << r.output;
    ASSERT_TRUE(fs::exists(dir / "calls.csv")) << r.output;
    ASSERT_TRUE(fs::exists(dir / "calls_newton.csv")) << r.output;
    const auto replay = run_command(quote(FE_REPLAY_PROGRAM) + " --library " + quote(FE_ELASTIC_UMAT) + " --calls " +
                                    quote((dir / "calls.csv").string()) + " --fd 1e-8 --out " +
                                    quote((dir / "replay.csv").string()));
    ASSERT_EQ(replay.exit_code, 0) << replay.output;
    const auto t = CsvTable::read(dir / "replay.csv");
    ASSERT_GT(t.n_rows(), 100u);
    double worst = 0, differ = 0;
    for (std::size_t i = 0; i < t.n_rows(); ++i) {
      worst = std::max(worst, t.at(i, "fd_tangent_error"));
      differ += t.at(i, "max_stress_difference") > 0 ? 1 : 0;
    }
    EXPECT_EQ(differ, 0) << replay.output;
    if (mode == "0")
      EXPECT_LT(worst, 1e-5) << replay.output;
    else
      EXPECT_GT(worst, 0.05) << replay.output;
  }
}

// microplast-fe-umat-replay's command line (session 31, 02d5faf: through command_line_exit_code, as
// the project's other programs). Expected: an unknown option, a value that does not convert and a
// missing required --calls each exit 2 (the project's input-error code; CLI11's own codes were
// 109 / 104 / 106, measured) with CLI11's message naming the option; --help exits 0 and prints the usage.
TEST(FeBiaxialDebug, ReplayCommandLineErrorsExitTwoNamingTheOptionAndHelpExitsZero) {
  const std::string replay = quote(FE_REPLAY_PROGRAM);
  const struct { std::string arguments, named; } cases[] = {
      {" --calls x.csv --no-such-option 1", "--no-such-option"},
      {" --calls x.csv --fd ten", "--fd"},
      {" --fd 1e-8", "--calls"},
      // (since session 40: an --out that names a directory, checked before any call is replayed)
      {" --calls x.csv --out " + quote(fs::temp_directory_path().string()),
       "--out: '" + fs::temp_directory_path().string() + "' names a directory, not a file"},
  };
  for (const auto& c : cases) {
    const auto r = run_command(replay + c.arguments);
    EXPECT_EQ(r.exit_code, 2) << c.arguments << "\n" << r.output;
    EXPECT_NE(r.output.find(c.named), std::string::npos) << c.arguments << "\n" << r.output;
  }
  const auto help = run_command(replay + " --help");
  EXPECT_EQ(help.exit_code, 0) << help.output;
  EXPECT_NE(help.output.find("--calls"), std::string::npos) << help.output;
}

TEST(FeBiaxialParallel, TwoRanksGiveTheSerialCurve) {
  if (std::string(FE_MPIEXEC).empty()) GTEST_SKIP() << "no mpirun found at configure time";
  const auto r1 = run_fe(work / "s1", j2("constant p", 8, 1), 1);
  ASSERT_EQ(r1.exit_code, 0) << r1.output;
  const auto r2 = run_fe(work / "s2", j2("constant p", 8, 1), 2);
  ASSERT_EQ(r2.exit_code, 0) << r2.output;
  EXPECT_NE(r2.output.find("2 rank(s)"), std::string::npos) << r2.output;
  const auto a = CsvTable::read(work / "s1/curve.csv"), b = CsvTable::read(work / "s2/curve.csv");
  ASSERT_EQ(a.n_rows(), b.n_rows());
  for (const char* col : {"eps_1", "eps_3", "sigma_1", "sigma_3", "sigma_2", "eps_p_eq", "n_dofs"})
    for (std::size_t i = 0; i < a.n_rows(); ++i) {
      const double x = a.at(i, col), y = b.at(i, col);
      EXPECT_NEAR(x, y, 1e-8 * std::max(std::abs(x), col[0] == 's' ? p0 : 1e-6)) << col << " row " << i;
    }
}

// The VTU scene: the elastic specimen, 2 isotropic + 2 shear steps, VTU at every shear step
// (steps 3 and 4) and at the end (9999999).
std::vector<std::string> vtu_every_step() {
  auto sets = elastic("specimen", "constant p", 1e-3);
  sets.insert(sets.end(), {"Loading/Isotropic steps=2", "Loading/Shear steps=2", "Output/VTU every=1"});
  return sets;
}

std::vector<std::string> files_in(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

using microplast_test::read_text;

// The Piece Source="..." entries of a .pvtu record.
std::vector<std::string> pvtu_pieces(const fs::path& pvtu) {
  const std::string text = read_text(pvtu), key = "<Piece Source=\"";
  std::vector<std::string> pieces;
  for (std::size_t at = text.find(key); at != std::string::npos; at = text.find(key, at)) {
    at += key.size();
    pieces.push_back(text.substr(at, text.find('"', at) - at));
  }
  return pieces;
}

void expect_vtu_records_of_every_step(const fs::path& dir, unsigned int ranks) {
  std::vector<std::string> expected, vtu_files;
  for (const char* step : {"0003", "0004", "9999999"}) {
    const std::string stem = std::string("biaxial_") + step;
    std::vector<std::string> pieces;
    for (unsigned int r = 0; r < ranks; ++r) pieces.push_back(stem + "." + std::to_string(r) + ".vtu");
    EXPECT_EQ(pvtu_pieces(dir / (stem + ".pvtu")), pieces) << stem << ".pvtu";
    for (const auto& piece : pieces) {
      const std::string text = read_text(dir / piece);
      EXPECT_NE(text.find("</VTKFile>"), std::string::npos) << piece << " is not a complete VTU";
      expected.push_back(piece);
    }
    expected.push_back(stem + ".pvtu");
  }
  std::sort(expected.begin(), expected.end());
  for (const auto& name : files_in(dir)) {
    EXPECT_EQ(name.find(".tmp"), std::string::npos) << "temporary left: " << name;
    if (name.rfind("biaxial_", 0) == 0) vtu_files.push_back(name);
  }
  EXPECT_EQ(vtu_files, expected);
}

TEST(FeBiaxialVtu, EveryStepGivesOnePieceAndARecordOfExactlyItWithNoTemporaryLeft) {
  // The output directory holds an earlier run's VTU files (a step this run does not write, and a
  // piece of a 4-rank run): they are removed, and files of other names stay (session 25).
  const fs::path out = work / "v1";
  fs::remove_all(out);
  fs::create_directories(out);
  for (const char* stale : {"biaxial_0042.0.vtu", "biaxial_0042.pvtu", "biaxial_0003.3.vtu"})
    std::ofstream(out / stale) << "<VTKFile/>\n";
  for (const char* other : {"notes.txt", "mesh.vtu"}) std::ofstream(out / other) << "kept\n";
  const auto r = run_fe(out, vtu_every_step(), 1, false);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("removed 3 VTU file(s) of an earlier run"), std::string::npos) << r.output;
  expect_vtu_records_of_every_step(out, 1);
  for (const char* other : {"notes.txt", "mesh.vtu"}) EXPECT_TRUE(fs::exists(out / other)) << other;
}

TEST(FeBiaxialVtu, TwoRanksWriteTwoPiecesPerStepAndTheRecordNamesBoth) {
  if (std::string(FE_MPIEXEC).empty()) GTEST_SKIP() << "no mpirun found at configure time";
  const auto r = run_fe(work / "v2", vtu_every_step(), 2);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  expect_vtu_records_of_every_step(work / "v2", 2);
}

TEST(FeBiaxialVtu, StateBeyondSinglePrecisionWritesNoVtuAndTheRunFailsNamingStepAndField) {
  // STATEV(1) = 1e39 + the volumetric strain: finite in double (curve.csv), +inf as the
  // float a VTU stores.
  auto sets = vtu_every_step();
  sets.push_back("Material/Initial state=1e39");
  const auto r = run_fe(work / "v3", sets);
  EXPECT_EQ(r.exit_code, 1) << r.output;
  for (const char* step : {"step 3: biaxial_0003.pvtu", "step 4: biaxial_0004.pvtu",
                           "step 9999999 (end of the run): biaxial_9999999.pvtu"})
    EXPECT_NE(r.output.find(std::string(step) + " not written: field 'trace_strain' at 108 of 108 output points"),
              std::string::npos)
        << step << ":\n" << r.output;
  EXPECT_NE(r.output.find("error: 3 VTU output(s) not written, the first at step 3"), std::string::npos) << r.output;
  for (const auto& name : files_in(work / "v3")) {
    EXPECT_NE(name.rfind("biaxial_", 0), 0u) << "VTU written: " << name;
    EXPECT_EQ(name.find(".tmp"), std::string::npos) << "temporary left: " << name;
  }
  const auto c = CsvTable::read(work / "v3/curve.csv");
  ASSERT_EQ(c.n_rows(), 5u);
  EXPECT_NEAR(c.at(4, "trace_strain"), 1e39, 1e24);
}

TEST(FeBiaxialVtu, APieceThatCannotBeRenamedStopsBothRanksWithNoRecordAndNoTemporary) {
  // A directory (not empty) where rank 1's piece of step 3 goes: its rename fails on rank 1
  // only; both ranks must stop there (no rank waits for the other), the record of step 3
  // must not be written, rank 0's piece and the temporary must be gone, and the directory (not
  // a regular file) is not taken for an earlier run's VTU. (timeout: a hang fails the test.)
  if (std::string(FE_MPIEXEC).empty()) GTEST_SKIP() << "no mpirun found at configure time";
  const fs::path out = work / "v4";
  fs::remove_all(out);
  fs::create_directories(out / "biaxial_0003.1.vtu" / "occupied");
  const auto r = run_fe(out, vtu_every_step(), 2, false, "timeout 120 ");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("step 3: biaxial_0003.1.vtu not written: "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("step 3: biaxial_0003 VTU not written: writing failed on another rank"), std::string::npos)
      << r.output;
  // rank 0's piece of step 3 is removed again: no piece stays without its record (session 25)
  EXPECT_EQ(files_in(out), (std::vector<std::string>{"biaxial_0003.1.vtu"}));
  EXPECT_TRUE(fs::is_directory(out / "biaxial_0003.1.vtu"));
}

void expect_rejected(const std::string& prm_text, const std::string& entry) {
  const fs::path prm = work / "bad.prm";
  fs::create_directories(work);
  std::ofstream(prm) << prm_text;
  const auto r = run_command(quote(FE_PROGRAM) + " " + quote(prm.string()));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find(entry), std::string::npos) << "message does not name '" << entry << "':\n" << r.output;
}

TEST(FeBiaxialParameters, MalformedFileIsRejectedWithTheEntryNamed) {
  expect_rejected("subsection Geometry\n  set Width = -0.3\nend\n", "Width");
  expect_rejected("subsection Loading\n  set Shear steps = many\nend\n", "Shear steps");
  expect_rejected("subsection Scene\n  set Path = constant q\nend\n", "Path");
  expect_rejected("subsection Loading\n  set Initial pressure = 60e3\nend\n", "Loading/Confining pressure");
  expect_rejected("subsection Geometry\n  set Widht = 0.3\nend\n", "Widht");
  expect_rejected("subsection Material\n  set UMAT library = /nonexistent/libnone.so\n"
                  "  set Properties = 1\nend\n",
                  "Material/UMAT library");
  // a model name the project's UMAT does not know (before session 24 the .prm's comment offered
  // "cam_clay", and the error named the calibration file)
  expect_rejected("subsection Material\n  set Model = cam_clay\nend\n", "Material/Model");
  // the UMAT's step error control is appended to the calibration file's PROPS; with explicit
  // Properties it belongs in them (session 28)
  expect_rejected("subsection Material\n  set Properties = 1e8, 0.25\n  set Step error tolerance = 1e-3\nend\n",
                  "Material/Step error tolerance");
  expect_rejected("subsection Material\n  set Step error tolerance = 2\nend\n", "Step error tolerance");
}

// Since session 39: a UMAT that refuses the initial state (PNEWDT < 1 for a zero strain increment at the initial
// stress and STATEV) is an input error before the run: no cut can mend it. Before, the run cut its first increment
// 10 times and stopped with exit 1 (docs/fe_studies/prm_fuzz_s39). Expected, with the project's UMAT on the
// one-element scene: exit 2, "field 'Material': the UMAT (PROPS from <source>) refuses the initial state" and the
// UMAT's own message (a one-number Material/Properties: "NPROPS = 1 for model 'microstructural'"; an OCR of 1e9:
// "PROPS(19) (initial_ocr) must be"), the output folder not made, no increment tried.
TEST(FeBiaxialParameters, AUmatThatRefusesTheInitialStateIsAnInputErrorBeforeTheRun) {
  if (std::string(FE_PROJECT_UMAT).empty()) GTEST_SKIP() << "microplast_umat is not part of this build";
  const fs::path dir = work / ("initial_state_" + std::to_string(getpid()));
  const struct { std::string setting, source, umat_message; } cases[] = {
      {"Material/Properties=-1", "parameter file", "NPROPS = 1 for model 'microstructural'"},
      {"Material/Overconsolidation ratio at p0=1e9", "", "PROPS(19) (initial_ocr) must be"}};
  for (const auto& c : cases) {
    const auto r = run_fe(dir / "out", {"Scene/Scene=element", c.setting});
    EXPECT_EQ(r.exit_code, 2) << c.setting << "\n" << r.output;
    EXPECT_NE(r.output.find("field 'Material': the UMAT (PROPS from " + c.source), std::string::npos) << r.output;
    EXPECT_NE(r.output.find(") refuses the initial state (a zero strain increment at Loading/Initial pressure = "),
              std::string::npos)
        << r.output;
    EXPECT_NE(r.output.find(c.umat_message), std::string::npos) << r.output;
    EXPECT_EQ(r.output.find("abandoned"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(dir / "out")) << c.setting;
  }
  fs::remove_all(dir);
}

// Since session 40: where the outputs go is checked before the run. Expected: exit 2, the field and the reason
// named exactly, no increment run, nothing written (the file in the way unchanged, no call log outside the output
// directory). Before, an output directory that was a file (or under one) ran the whole load path and then ended
// with "filesystem error: cannot create directories", exit 1, no CSV; an empty one wrote into the working
// directory; an absolute or '..' call log was written outside the output directory. The same check from the .prm
// file names the file.
TEST(FeBiaxialParameters, AnOutputDirectoryOrCallLogThatCannotHoldTheOutputsIsRefusedBeforeTheRun) {
  const fs::path dir = work / ("output_dir_" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir / "out");
  const fs::path file = dir / "a_file";
  std::ofstream(file) << "keep\n";
  std::ofstream(dir / "out" / "log_parent") << "keep\n";
  const fs::path outside = dir / "outside.csv";
  const std::string cmd_field = "error: command line: field '";
  const struct { std::string setting, message; } cases[] = {
      {"Scene/Output directory=" + file.string(),
       "Scene/Output directory': '" + file.string() + "' cannot be made a directory: it is an existing file"},
      {"Scene/Output directory=" + (file / "sub").string(),
       "Scene/Output directory': '" + (file / "sub").string() + "' cannot be made a directory: '" + file.string() +
           "' is an existing file"},
      {"Scene/Output directory=",
       "Scene/Output directory': must be a directory path, not empty ('.' for the working directory)"},
      {"Debug/UMAT call log=" + outside.string(),
       "Debug/UMAT call log': '" + outside.string() +
           "' must be a file name inside Scene/Output directory (relative, no '..')"},
      {"Debug/UMAT call log=../outside.csv",
       "Debug/UMAT call log': '../outside.csv' must be a file name inside Scene/Output directory (relative, no '..')"},
      {"Debug/UMAT call log=log_parent/calls.csv",
       "Debug/UMAT call log': '" + (dir / "out" / "log_parent").string() +
           "' cannot be made a directory: it is an existing file"}};
  for (const auto& c : cases) {
    const auto r = run_fe(dir / "out", {"Scene/Scene=element", c.setting}, 1, false);
    EXPECT_EQ(r.exit_code, 2) << c.setting << "\n" << r.output;
    EXPECT_NE(r.output.find(cmd_field + c.message + "\n"), std::string::npos) << c.setting << "\n" << r.output;
    EXPECT_EQ(r.output.find("step 1"), std::string::npos) << c.setting << "\n" << r.output;
  }
  EXPECT_EQ(microplast_test::read_text(file), "keep\n");
  EXPECT_EQ(microplast_test::read_text(dir / "out" / "log_parent"), "keep\n");
  EXPECT_FALSE(fs::exists(outside));
  std::size_t in_out = 0;
  for (const auto& e : fs::directory_iterator(dir / "out")) in_out += e.path().filename() == "log_parent" ? 0 : 1;
  EXPECT_EQ(in_out, 0u) << "the refused runs wrote into " << (dir / "out");
  // from the .prm file: the file is named
  const fs::path prm = dir / "in_the_way.prm";
  write_prm_copy_with(prm, "Scene/Output directory=" + file.string());
  const auto r = run_command(quote(FE_PROGRAM) + " " + quote(prm.string()));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("error: " + prm.string() + ": field 'Scene/Output directory': '" + file.string() +
                          "' cannot be made a directory: it is an existing file"),
            std::string::npos)
      << r.output;
  fs::remove_all(dir);
}

// A value given with --set is reported as the command line's, one from the .prm file as the file's:
// the same entry, the same check, two sources. Until session 34 both named the .prm file (the
// model name, the calibration file, the UMAT library and every parse() check); deal.II's own
// pattern errors already named the command line.
TEST(FeBiaxialParameters, AValueGivenWithSetIsReportedAsTheCommandLinesNotTheFiles) {
  const std::string prm = std::string(FE_SOURCE_DIR) + "/fe_demo/parameters.prm";
  struct Case {
    std::string set, in_file_message;
  };
  const std::vector<Case> cases = {
      {"Material/Model=cam_clay", "field 'Material/Model': 'cam_clay' is not a model of"},
      {"Material/UMAT library=/nonexistent/libnone.so", "field 'Material/UMAT library': cannot be loaded"},
      {"Material/Calibration file=/nonexistent/calibration.json",
       "field 'Material/Calibration file': '/nonexistent/calibration.json' does not exist"},
      {"Loading/Confining pressure=1000", "field 'Loading/Confining pressure': must be >= Loading/Initial pressure (5000 Pa)"}};
  for (const auto& c : cases) {
    const auto r = run_fe(work / "set_source", {c.set});
    EXPECT_EQ(r.exit_code, 2) << c.set << "\n" << r.output;
    EXPECT_NE(r.output.find("error: command line: " + c.in_file_message), std::string::npos) << c.set << "\n" << r.output;
    // the same value written into a copy of the file: the file is named
    const fs::path copy = work / "set_source.prm";
    write_prm_copy_with(copy, c.set);
    const auto f = run_command(quote(FE_PROGRAM) + " " + quote(copy.string()) + " --set " +
                               quote("Scene/Output directory=" + (work / "set_source").string()));
    EXPECT_EQ(f.exit_code, 2) << c.set << "\n" << f.output;
    EXPECT_NE(f.output.find("error: " + copy.string() + ": " + c.in_file_message), std::string::npos)
        << c.set << "\n" << f.output;
  }
}

// A check that compares two entries names the checked entry's source and says which of the other
// entries --set gave. Expected: an initial pressure of 1e5 Pa set on the command line against the
// file's confining pressure (50 kPa) names the .prm file, the confining pressure and "Loading/Initial
// pressure was set on the command line"; the same two values both in the file say nothing of the
// command line; a first shear increment from the file against an axial strain and shear steps from
// the command line names both of them.
TEST(FeBiaxialParameters, ACheckOfTwoEntriesSaysWhichOfThemTheCommandLineGave) {
  const std::string prm = std::string(FE_SOURCE_DIR) + "/fe_demo/parameters.prm";
  const auto r = run_fe(work / "two_entries", {"Loading/Initial pressure=1e5"});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("error: " + prm + ": field 'Loading/Confining pressure': must be >= Loading/Initial pressure "
                          "(100000 Pa); Loading/Initial pressure was set on the command line\n"),
            std::string::npos)
      << r.output;
  const auto both = run_fe(work / "two_entries", {"Loading/Initial pressure=1e5", "Loading/Confining pressure=2e4"});
  EXPECT_EQ(both.exit_code, 2) << both.output;
  EXPECT_NE(both.output.find("error: command line: field 'Loading/Confining pressure': must be >= Loading/Initial "
                             "pressure (100000 Pa); Loading/Initial pressure was set on the command line\n"),
            std::string::npos)
      << both.output;
  // the file holds First shear increment = 5e-4: an axial strain of 4e-4 in 2 steps is below it
  const auto shear = run_fe(work / "two_entries", {"Loading/Axial strain=4e-4", "Loading/Shear steps=2"});
  EXPECT_EQ(shear.exit_code, 2) << shear.output;
  EXPECT_NE(shear.output.find("error: " + prm + ": field 'Loading/First shear increment': must be smaller than "
                              "Loading/Axial strain; Loading/Axial strain and Loading/Shear steps were set on the "
                              "command line\n"),
            std::string::npos)
      << shear.output;
  // both values in a copy of the file: no command line in the message
  const fs::path copy = work / "two_entries.prm";
  write_prm_copy_with(copy, "Loading/Initial pressure=1e5");
  const auto f = run_command(quote(FE_PROGRAM) + " " + quote(copy.string()) + " --set " +
                             quote("Scene/Output directory=" + (work / "two_entries").string()));
  EXPECT_EQ(f.exit_code, 2) << f.output;
  EXPECT_NE(f.output.find("error: " + copy.string() + ": field 'Loading/Confining pressure': must be >= "
                          "Loading/Initial pressure (100000 Pa)\n"),
            std::string::npos)
      << f.output;
}

// A relative Material/Calibration file written in a .prm file is looked for beside that file when it
// is not found from the working directory (fe_demo/shear_band.prm names mcc_overconsolidated.json so);
// one given with --set is the command line's and is looked for from the working directory only.
// Expected: the same name runs (exit 0) from a copy of parameters.prm that holds it beside the json,
// and is refused (exit 2, "command line", "does not exist") when --set gives it, although the file
// lies beside the default parameters.prm (until session 35 that --set ran on it).
TEST(FeBiaxialParameters, ARelativeCalibrationFileIsLookedForBesideThePrmFileOnlyWhenTheFileGaveIt) {
  const std::vector<std::string> element = {"Scene/Scene=element", "Material/Model=modified_cam_clay",
                                            "Loading/Isotropic steps=2", "Loading/Shear steps=4",
                                            "Loading/Axial strain=0.002"};
  std::vector<std::string> sets = element;
  sets.push_back("Material/Calibration file=mcc_overconsolidated.json");  // beside fe_demo/parameters.prm
  const auto r = run_fe(work / "relative_set", sets);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("error: command line: field 'Material/Calibration file': 'mcc_overconsolidated.json' does "
                          "not exist"),
            std::string::npos)
      << r.output;
  // the same name written in a .prm file beside the json: found there
  const fs::path folder = work / "relative_file";
  fs::remove_all(folder);
  fs::create_directories(folder);
  fs::copy_file(fs::path(FE_SOURCE_DIR) / "fe_demo/mcc_overconsolidated.json", folder / "mcc_overconsolidated.json");
  write_prm_copy_with(folder / "parameters.prm", "Material/Calibration file=mcc_overconsolidated.json");
  std::string cmd = quote(FE_PROGRAM) + " " + quote((folder / "parameters.prm").string());
  std::vector<std::string> all = {"Scene/Output directory=" + (folder / "out").string(), "Output/PNG=false",
                                  "Output/VTU every=0"};
  all.insert(all.end(), element.begin(), element.end());
  for (const auto& s : all) cmd += " --set " + quote(s);
  const auto f = run_command(cmd);
  EXPECT_EQ(f.exit_code, 0) << f.output;
  EXPECT_NE(f.output.find("mcc_overconsolidated.json"), std::string::npos) << f.output;
}

// The element test of the issue: one element through the project's UMAT
// against microplast-point (which integrates the model directly, without the
// UMAT adapter) on the same constant-p and constant-sigma_3 paths from p0,
// at every one of 100 steps: 1e-8 relative (stresses relative to p0, strains
// relative to max(|eps|, 1e-3)).
// The hand-written paper calibration (material/data), not the DEM default,
// which changes as the DEM work goes on: the comparison checks the FE host
// and the UMAT adapter, not a calibration.
std::string calibration_file() { return (fs::path(FE_SOURCE_DIR) / "material/data/paper_calibration.json").string(); }

void compare_with_point_driver(const std::string& model, const std::string& path) {
  if (std::string(FE_POINT_DRIVER).empty() || std::string(FE_PROJECT_UMAT).empty())
    GTEST_SKIP() << "microplast-point or microplast_umat is not part of this build";
  const std::string tag = model + (path == "constant p" ? "_p" : "_s3");
  const fs::path out = work / ("pt_" + tag);
  fs::remove_all(out);
  fs::create_directories(out);
  const std::string calib = calibration_file();
  const auto d = run_command(quote(FE_POINT_DRIVER) + " preset " + (path == "constant p" ? "constant_p" : "constant_sigma3") +
                             " -f " + quote(calib) + " -m " + model +
                             " --p0 50e3 --eps-max 0.1 -n 100 --no-png -q -o " + quote((out / "point.csv").string()));
  ASSERT_EQ(d.exit_code, 0) << d.output;
  const auto r = run_fe(out / "fe", {"Scene/Scene=element", "Scene/Path=" + path, "Material/Model=" + model,
                                     "Material/Calibration file=" + calib, "Loading/Initial pressure=50e3",
                                     "Loading/Isotropic steps=1", "Loading/Shear steps=100",
                                     "Loading/Axial strain=0.1", "Newton/Residual tolerance=1e-13"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto a = CsvTable::read(out / "point.csv");
  const auto fe = CsvTable::read(out / "fe/curve.csv");
  // FE rows of the shearing stage, after the start row
  std::vector<std::size_t> rows;
  for (std::size_t i = 0; i < fe.n_rows(); ++i)
    if (fe.at(i, "stage") == 2) rows.push_back(i);
  ASSERT_EQ(rows.size() + 1, a.n_rows());
  double worst = 0;
  for (std::size_t k = 0; k < rows.size(); ++k) {
    for (const char* col : {"eps_1", "eps_3", "eps_v", "sigma_1", "sigma_3", "sigma_2"}) {
      const double x = a.at(k + 1, col), y = fe.at(rows[k], col);
      const double scale = col[0] == 's' ? 50e3 : std::max(std::abs(x), 1e-3);
      worst = std::max(worst, std::abs(x - y) / scale);
      EXPECT_NEAR(y, x, 1e-8 * scale) << model << " " << col << " step " << k + 1;
    }
    for (const char* col : {"N", "p_x", "eps_v_p", "eps_q_p"})
      if (a.has_column(col) && fe.has_column(col)) {
        const double x = a.at(k + 1, col), y = fe.at(rows[k], col);
        EXPECT_NEAR(y, x, 1e-8 * std::max(std::abs(x), col[0] == 'p' ? 50e3 : 1e-3)) << model << " " << col << " step " << k + 1;
      }
  }
  // the path must have left the elastic range, or the comparison is weak
  ASSERT_TRUE(fe.has_column("eps_q_p"));
  EXPECT_GT(fe.at(rows.back(), "eps_q_p"), 1e-3) << model;
  std::cout << model << " " << path << ": largest relative difference FE element vs microplast-point " << worst << "\n";
}

TEST(FeBiaxialElementTest, MicrostructuralConstantPMatchesPointDriver) { compare_with_point_driver("microstructural", "constant p"); }
TEST(FeBiaxialElementTest, CamClayConstantPMatchesPointDriver) { compare_with_point_driver("modified_cam_clay", "constant p"); }
TEST(FeBiaxialElementTest, MicrostructuralConstantSigma3MatchesPointDriver) {
  compare_with_point_driver("microstructural", "constant sigma3");
}

// The documented first command: fe_demo/parameters.prm as it stands, the meshed specimen with the
// embedded calibration (or the paper's where the tree has none). Until session 28 it stopped at the
// first shear increment (full Newton steps overshoot at the tip of the yield surface); with the file's
// line search it completes its 100 shear steps (measured: 0 step cuts, 6 halvings, 430 Newton
// iterations on 168 cells).
TEST(FeBiaxialDefaults, TheParameterFileAsShippedCompletesTheMeshedSpecimen) {
  if (std::string(FE_PROJECT_UMAT).empty()) GTEST_SKIP() << "microplast_umat is not part of this build";
  // run_fe tightens the residual tolerance to 1e-12 for the analytic tests; the file's own is 1e-10
  // (at 1e-12 the round-off floor stops Newton late in shearing)
  const auto r = run_fe(work / "default_specimen", {"Newton/Residual tolerance=1e-10"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto c = CsvTable::read(work / "default_specimen" / "curve.csv");
  double start = 0, last = 0;
  std::size_t shear_rows = 0;
  for (std::size_t i = 0; i < c.n_rows(); ++i) {
    if (c.at(i, "stage") != 2) {
      start = c.at(i, "eps_1");
      continue;
    }
    ++shear_rows;
    last = c.at(i, "eps_1");
  }
  EXPECT_EQ(shear_rows, 100u);
  EXPECT_NEAR(last - start, 0.1, 1e-9) << "the axial strain of parameters.prm's shearing stage";
}

// The same file with the step error control switched on (Material/Step error tolerance = 1e-3): the
// file ships Loading/First shear increment = 5e-4 since session 31, so the first 5e-4 of axial strain
// from the tip is one increment without the control and the run gets past shear step 1 (with 0 it
// stops there: FeBiaxialMeshedTip below). Shortened to 5 shear steps to eps_1 = 0.5 %, no refinement
// (the tip is at the start; 96 cells). Expected, against 200 uniform implicit steps of the same file
// (its first step is the 5e-4 floor, then 199 of 2.26e-5; itself 0.011 % off 800 steps):
//  * the controlled run completes, its log names the held increment and the control cuts after it;
//    the shearing ends at eps_1 = 0.5 % after its start (1e-9);
//  * its sigma_1/sigma_3 at the 5 step ends is within 0.2 % of the 200-step run (measured 0.020 %,
//    42 cuts), where the 5 uniform steps without the control are more than 0.3 % off (measured
//    0.63 %: the premise).
TEST(FeBiaxialDefaults, TheParameterFileAsShippedCompletesTheMeshedSpecimenWithTheStepErrorControl) {
  if (std::string(FE_PROJECT_UMAT).empty()) GTEST_SKIP() << "microplast_umat is not part of this build";
  auto run = [&](const std::string& tag, int steps, const std::string& tol) {
    const auto r = run_fe(work / ("shipped_" + tag),
                          {"Newton/Residual tolerance=1e-10", "Refinement/Cycles=0", "Loading/Axial strain=0.005",
                           "Loading/Shear steps=" + std::to_string(steps), "Material/Step error tolerance=" + tol});
    EXPECT_EQ(r.exit_code, 0) << r.output;
    return std::pair{CsvTable::read(work / ("shipped_" + tag) / "curve.csv"), r.output};
  };
  const auto [fine, fine_log] = run("fine", 200, "0");
  const auto [plain, plain_log] = run("plain", 5, "0");
  const auto [controlled, log] = run("controlled", 5, "1e-3");
  const auto held_line = log.find("first shear increment: axial strain 0.0005 without the step error control");
  ASSERT_NE(held_line, std::string::npos) << log;
  EXPECT_NE(log.find("above step_error_tolerance", held_line), std::string::npos) << "no control cut after the hold\n" << log;
  auto shear = [](const CsvTable& c) {
    std::vector<std::pair<double, double>> rows; // (eps_1, sigma_1/sigma_3) at the shear step ends
    for (std::size_t i = 0; i < c.n_rows(); ++i)
      if (c.at(i, "stage") == 2) rows.emplace_back(c.at(i, "eps_1"), c.at(i, "stress_ratio"));
    return rows;
  };
  const auto f = shear(fine), p = shear(plain), on = shear(controlled);
  ASSERT_EQ(f.size(), 200u);
  ASSERT_EQ(p.size(), 5u);
  ASSERT_EQ(on.size(), 5u) << log;
  auto fine_at = [&](double eps) { // linear between the fine run's step ends (all scenes share eps_1 at the start)
    for (std::size_t k = 1; k < f.size(); ++k)
      if (eps <= f[k].first + 1e-15) {
        const double w = (eps - f[k - 1].first) / (f[k].first - f[k - 1].first);
        return (1 - w) * f[k - 1].second + w * f[k].second;
      }
    ADD_FAILURE() << "eps_1 = " << eps << " beyond the fine run";
    return 1.0;
  };
  auto worst = [&](const std::vector<std::pair<double, double>>& rows) {
    double w = 0;
    for (const auto& [eps, ratio] : rows) w = std::max(w, std::abs(ratio / fine_at(eps) - 1));
    return w;
  };
  const double e_off = worst(p), e_on = worst(on);
  std::cout << "parameters.prm with the step error control 1e-3, 5 shear steps to 0.5 %: sigma_1/sigma_3 within " << e_on
            << " of 200 implicit steps, " << e_off << " without the control\n";
  EXPECT_GT(e_off, 3e-3);
  EXPECT_LT(e_on, 2e-3);
  const double start = fine.at(fine.n_rows() - f.size() - 1, "eps_1");
  EXPECT_NEAR(on.back().first - start, 0.005, 1e-9);
}

// Material/Step error tolerance (the UMAT's PROPS(P+7), session 28) in the FE host: one element,
// paper calibration, constant p from 50 kPa to eps_1 = 10 % in 10 shear steps. Without it the
// stress ratio at the 10 step ends is up to 6.6 % off a 1000-step run (asserted > 3 %, the
// premise); with 1e-3 the UMAT's PNEWDT cuts the steps where the local error estimate exceeds the
// tolerance (measured 22 cuts, 32 growths) and the ratio is within 0.18 % (asserted < 0.5 %).
TEST(FeBiaxialElementTest, StepErrorToleranceCutsTheShearStepsAndBringsTheCurveToTheFineRun) {
  if (std::string(FE_PROJECT_UMAT).empty()) GTEST_SKIP() << "microplast_umat is not part of this build";
  auto run = [&](const std::string& tag, int steps, const std::string& tol) {
    const auto r = run_fe(work / ("step_error_" + tag),
                          {"Scene/Scene=element", "Scene/Path=constant p", "Material/Calibration file=" + calibration_file(),
                           "Loading/Initial pressure=50e3", "Loading/Isotropic steps=1", "Loading/Axial strain=0.1",
                           "Loading/Shear steps=" + std::to_string(steps), "Material/Step error tolerance=" + tol,
                           // equal steps and the control from the tip, as measured (the element has no
                           // Newton trouble there; parameters.prm ships a 5e-4 floor since session 31)
                           "Loading/First shear increment=0"});
    EXPECT_EQ(r.exit_code, 0) << r.output;
    const auto c = CsvTable::read(work / ("step_error_" + tag) / "curve.csv");
    std::vector<std::size_t> rows;
    for (std::size_t i = 0; i < c.n_rows(); ++i)
      if (c.at(i, "stage") == 2) rows.push_back(i);
    return std::pair{c, rows};
  };
  const auto [ref, ref_rows] = run("ref", 1000, "0");
  ASSERT_EQ(ref_rows.size(), 1000u);
  auto worst_ratio_error = [&](const CsvTable& c, const std::vector<std::size_t>& rows) {
    if (rows.size() != 10u) {
      ADD_FAILURE() << rows.size() << " shear rows, expected 10";
      return 1.0;
    }
    double worst = 0;
    for (std::size_t k = 0; k < rows.size(); ++k) {
      const std::size_t j = ref_rows[(k + 1) * 100 - 1];
      EXPECT_NEAR(c.at(rows[k], "eps_1"), ref.at(j, "eps_1"), 1e-12) << "the step ends align";
      worst = std::max(worst, std::abs(c.at(rows[k], "stress_ratio") / ref.at(j, "stress_ratio") - 1));
    }
    return worst;
  };
  const auto [plain, plain_rows] = run("off", 10, "0");
  const auto [controlled, controlled_rows] = run("on", 10, "1e-3");
  const double e_plain = worst_ratio_error(plain, plain_rows), e_on = worst_ratio_error(controlled, controlled_rows);
  double cuts = 0, plain_cuts = 0;
  for (std::size_t i : controlled_rows) cuts += controlled.at(i, "step_cuts");
  for (std::size_t i : plain_rows) plain_cuts += plain.at(i, "step_cuts");
  std::cout << "step error tolerance in fe_demo: stress ratio error " << e_plain << " without, " << e_on
            << " with 1e-3 (" << cuts << " step cuts)\n";
  EXPECT_GT(e_plain, 0.03);
  EXPECT_LT(e_on, 5e-3);
  EXPECT_EQ(plain_cuts, 0) << "the plain run needs no cut: the cuts below are the control's";
  EXPECT_GT(cuts, 0);
  // a model file that selects explicit substepping: refused up front, naming the entry (the UMAT
  // would refuse PROPS(P+7) at every call, which the load stepping would take for a convergence failure)
  fs::create_directories(work);
  const fs::path file = work / "mcc_explicit.json";
  microplast_test::copy_with_integrator(fs::path(FE_SOURCE_DIR) / "material/data/mcc_example.json", file,
                                        "explicit_substepping");
  const auto r = run_fe(work / "step_error_explicit",
                        {"Scene/Scene=element", "Material/Model=modified_cam_clay", "Material/Calibration file=" + file.string(),
                         "Material/Step error tolerance=1e-3"});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("Material/Step error tolerance"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("implicit integrator only"), std::string::npos) << r.output;
}


// Newton/Tangent = automatic switches to the perturbation tangent after an increment fails with the
// UMAT's DDSDDE. Since session 30 an increment abandoned on a PNEWDT < 1 whose calls all kept a
// usable result (the project's STATEV umat_status = 1: here the step error control) is no such
// failure. Expected:
//  * the element scene of the step error test below (paper calibration, constant p, 10 shear steps,
//    Step error tolerance 1e-3; 23 cuts, all the control's) with automatic: no switch in the log, and
//    the curve of the Tangent = umat run to 1e-12 (the same iterations: without a switch automatic is
//    umat); before the change it switched at the first cut (shear step 1, after 4 iterations);
//  * the J2 fixture returning its continuum tangent (no umat_status STATEV) on the meshed specimen
//    with at most 6 Newton iterations per increment: an increment fails to converge and automatic
//    switches (the log says so), as before.
TEST(FeBiaxialNewton, AutomaticTangentSwitchesOnAFailureButNotOnAStepSizeRequest) {
  if (std::string(FE_PROJECT_UMAT).empty()) GTEST_SKIP() << "microplast_umat is not part of this build";
  const std::string switched = "Newton/Tangent = automatic: the increment failed after";
  auto element = [&](const std::string& tag, const std::string& tangent) {
    const auto r = run_fe(work / ("auto_" + tag),
                          {"Scene/Scene=element", "Scene/Path=constant p", "Material/Calibration file=" + calibration_file(),
                           "Loading/Initial pressure=50e3", "Loading/Isotropic steps=1", "Loading/Axial strain=0.1",
                           "Loading/Shear steps=10", "Material/Step error tolerance=1e-3", "Newton/Tangent=" + tangent});
    EXPECT_EQ(r.exit_code, 0) << r.output;
    return r.output;
  };
  const std::string umat_log = element("umat", "umat"), auto_log = element("automatic", "automatic");
  EXPECT_NE(auto_log.find("above step_error_tolerance"), std::string::npos) << "the control must cut here\n" << auto_log;
  EXPECT_EQ(auto_log.find(switched), std::string::npos) << auto_log;
  const auto a = CsvTable::read(work / "auto_umat/curve.csv"), b = CsvTable::read(work / "auto_automatic/curve.csv");
  ASSERT_EQ(a.n_rows(), b.n_rows());
  for (std::size_t i = 0; i < a.n_rows(); ++i) {
    EXPECT_NEAR(b.at(i, "stress_ratio"), a.at(i, "stress_ratio"), 1e-12 * a.at(i, "stress_ratio")) << "row " << i;
    EXPECT_EQ(b.at(i, "newton_iterations"), a.at(i, "newton_iterations")) << "row " << i;
  }
  auto continuum = j2("constant p", 10, 0);
  for (auto& s : continuum)
    if (s.rfind("Material/Properties=", 0) == 0) s += ", 1";
  continuum.push_back("Newton/Tangent=automatic");
  continuum.push_back("Newton/Maximum iterations=6");
  const auto c = run_fe(work / "auto_continuum", continuum);
  EXPECT_EQ(c.exit_code, 0) << c.output;
  EXPECT_NE(c.output.find(switched), std::string::npos) << c.output;
}

TEST(FeBiaxialEnergy, ExternalWorkEqualsElasticEnergyPlusPlasticDissipation) {
  const auto r = run_fe(work / "w1", {"Material/UMAT library=" + std::string(FE_ELASTIC_UMAT), "Material/Model=J2",
                                      "Material/Properties=1e8, 0.25, 0, 1e5, 1e6", "Material/State variables=3",
                                      "Material/State variable names=eps_q_p:2, eps_v_p:3",
                                      "Material/Plastic work invariants=3d", "Scene/Scene=element",
                                      "Scene/Path=constant sigma3", "Loading/Isotropic steps=4",
                                      "Loading/Shear steps=40", "Loading/Axial strain=0.01"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto c = CsvTable::read(work / "w1/curve.csv");
  ASSERT_TRUE(c.has_column("plastic_work")) << "no plastic_work column";
  const std::size_t last = c.n_rows() - 1;
  const double V = 0.36 * 0.53;
  auto elastic_energy = [&](double s1, double s2, double s3) {
    return V / (2 * E) * (s1 * s1 + s2 * s2 + s3 * s3 - 2 * nu * (s1 * s2 + s2 * s3 + s3 * s1));
  };
  const double w_ext = c.at(last, "external_work"), d = c.at(last, "plastic_work");
  const double dw_el = elastic_energy(c.at(last, "sigma_1"), c.at(last, "sigma_2"), c.at(last, "sigma_3")) -
                       elastic_energy(p_i, p_i, p_i);
  ASSERT_GT(d, 0.5 * w_ext) << "the test needs plastic flow to dominate";
  EXPECT_NEAR(w_ext, dw_el + d, 2e-3 * w_ext) << "W_ext " << w_ext << " dW_el " << dw_el << " D " << d;
  std::cout << "energy balance: W_ext " << w_ext << " J/m, dW_el " << dw_el << ", D " << d << ", relative imbalance "
            << (w_ext - dw_el - d) / w_ext << "\n";
}

TEST(FeBiaxialChart, DemSeriesIsCutToShearingAndRunningMeanRemovesNoise) {
  const fs::path dir = work / "chart_dem", dem = dir / "dem" / "shear_p50_test";
  fs::remove_all(dir);
  fs::create_directories(dem);
  {
    CsvTable t({"t", "eps_1", "eps_3", "eps_v", "sigma_1", "sigma_3", "p", "q", "stress_ratio", "stage"});
    // stage 3: isotropic (must be cut), stage 4: shearing at constant p = 50 kPa, ratio 2 with noise
    for (int i = 0; i < 20; ++i) t.add_row({double(i), 1e-4 * i, 1e-4 * i, 2e-4 * i, 50e3, 50e3, 50e3, 0, 1, 3});
    for (int i = 0; i <= 400; ++i) {
      const double noise = (i % 2 == 0 ? 1.1 : 0.9);
      const double s3 = 50e3 / 1.5, s1 = 2 * s3 * noise;
      t.add_row({20.0 + i, 2e-3 + 1e-4 * i, 2e-3 - 1e-4 * i, 4e-3, s1, s3, 0.5 * (s1 + s3), s1 - s3, s1 / s3, 4});
    }
    t.write(dem / "shear_p50.timeseries.csv");
  }
  const auto r = run_command(quote(FE_PROGRAM) + " chart --out " + quote((dir / "out").string()) + " --p 50e3 --dem-dir " +
                             quote((dir / "dem").string()) + " --dem-window 0.01");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto c = CsvTable::read(dir / "out" / "chart_DEM_shear_p50_test.csv");
  // only the shearing stage (401 rows), less the rows within a quarter window
  // (0.25 % of eps_1 = 25 rows) of either end, where the mean is not formed
  ASSERT_GE(c.n_rows(), 349u);
  ASSERT_LE(c.n_rows(), 353u);
  EXPECT_NEAR(c.at(0, "eps_1"), 0.0025, 1.5e-4) << "strains from the start of shearing";
  EXPECT_NEAR(c.at(0, "eps_v"), 0.0, 1e-15);
  for (std::size_t i = 40; i < 300; ++i) {
    EXPECT_NEAR(c.at(i, "stress_ratio"), 2.0, 1e-2) << "row " << i;
    EXPECT_NEAR(std::abs(c.at(i, "stress_ratio_raw") - 2.0), 0.2, 1e-9) << "row " << i;
  }
}

// A DEM time series of one shearing stage at mean stress p: 401 rows, eps_1 to 4 %, sigma_1/sigma_3 = 2 exactly.
void write_ratio_two_series(const fs::path &file, double p) {
  CsvTable t({"t", "eps_1", "eps_3", "eps_v", "sigma_1", "sigma_3", "p", "q", "stress_ratio", "stage"});
  for (int i = 0; i <= 400; ++i) {
    const double s3 = p / 1.5, s1 = 2 * s3;  // ratio 2, no noise
    t.add_row({double(i), 1e-4 * i, -1e-4 * i, 0, s1, s3, 0.5 * (s1 + s3), s1 - s3, s1 / s3, 1});
  }
  t.write(file);
}

// --dem LABEL=file (what ./run.sh passes: the calibration's own shearing run)
// draws that file under that label, with the same running mean as the
// directory scan; a named file that is not a shearing test at --p is an input
// error naming the file and --dem (exit 2, no chart), where the directory scan
// would only skip it.
TEST(FeBiaxialChart, NamedDemSeriesIsDrawnUnderItsLabelAndOneAtAnotherPIsRefused) {
  const fs::path dir = work / "chart_named";
  fs::remove_all(dir);
  fs::create_directories(dir);
  write_ratio_two_series(dir / "at50.timeseries.csv", 50e3);
  write_ratio_two_series(dir / "at100.timeseries.csv", 100e3);
  const std::string chart = quote(FE_PROGRAM) + " chart --p 50e3 --dem-window 0.01 --out ";
  const auto ok = run_command(chart + quote((dir / "out").string()) + " --dem " +
                              quote("DEM own run=" + (dir / "at50.timeseries.csv").string()));
  ASSERT_EQ(ok.exit_code, 0) << ok.output;
  const auto c = CsvTable::read(dir / "out" / "chart_DEM_own_run.csv");
  ASSERT_GE(c.n_rows(), 349u);  // 401 rows less 25 at either end (as the directory scan)
  for (std::size_t i = 0; i < c.n_rows(); ++i) ASSERT_NEAR(c.at(i, "stress_ratio"), 2.0, 1e-12) << "row " << i;
  const auto bad = run_command(chart + quote((dir / "out_bad").string()) + " --dem " +
                               quote("DEM wrong p=" + (dir / "at100.timeseries.csv").string()));
  EXPECT_EQ(bad.exit_code, 2) << bad.output;  // input errors exit 2 (main)
  EXPECT_NE(bad.output.find("at100.timeseries.csv"), std::string::npos) << bad.output;
  EXPECT_NE(bad.output.find("--dem"), std::string::npos) << bad.output;
  EXPECT_NE(bad.output.find("not a shearing test at p"), std::string::npos) << bad.output;
  EXPECT_FALSE(fs::exists(dir / "out_bad" / "chart.png")) << "no chart after a refused --dem";
}

// --dem-manifest FILE (what ./run.sh passes: the embedded calibration's
// manifest) draws the manifest's "shear" series that are shearing tests at --p,
// each labelled "DEM <its folder> (calibration)", and leaves out those at
// another p (a manifest lists every p of the calibration). Expected: of runs at
// 50 and 100 kPa, with --p 50e3, exactly the 50 kPa one is drawn (its ratio 2 to
// 1e-12); an entry naming a missing file is an input error (exit 2) naming the
// manifest and "shear[1].series", and no chart is written.
TEST(FeBiaxialChart, ManifestShearRunsAtThePAreDrawnAndAMissingOneIsRefusedNamingTheEntry) {
  const fs::path dir = work / "chart_manifest";
  fs::remove_all(dir);
  fs::create_directories(dir / "runs" / "shear_p50_x");
  fs::create_directories(dir / "runs" / "shear_p100_x");
  write_ratio_two_series(dir / "runs" / "shear_p50_x" / "shear_p50.timeseries.csv", 50e3);
  write_ratio_two_series(dir / "runs" / "shear_p100_x" / "shear_p100.timeseries.csv", 100e3);
  auto write_manifest = [&](const fs::path &file, const std::vector<std::string> &series) {
    std::ofstream out(file);
    out << "{\"source\": \"dem\", \"shear\": [";
    for (std::size_t k = 0; k < series.size(); ++k)
      out << (k ? ", " : "") << "{\"series\": \"" << series[k] << "\", \"stages\": [\"shear\"]}";
    out << "]}\n";
  };
  write_manifest(dir / "manifest.json", {"runs/shear_p50_x/shear_p50.timeseries.csv", "runs/shear_p100_x/shear_p100.timeseries.csv"});
  const std::string chart = quote(FE_PROGRAM) + " chart --p 50e3 --dem-window 0.01 --out ";
  const auto ok = run_command(chart + quote((dir / "out").string()) + " --dem-manifest " + quote((dir / "manifest.json").string()));
  ASSERT_EQ(ok.exit_code, 0) << ok.output;
  const fs::path drawn = dir / "out" / "chart_DEM_shear_p50_x__calibration_.csv";
  ASSERT_TRUE(fs::exists(drawn)) << ok.output;
  EXPECT_FALSE(fs::exists(dir / "out" / "chart_DEM_shear_p100_x__calibration_.csv")) << ok.output;
  const auto c = CsvTable::read(drawn);
  ASSERT_GE(c.n_rows(), 349u);
  for (std::size_t i = 0; i < c.n_rows(); ++i) ASSERT_NEAR(c.at(i, "stress_ratio"), 2.0, 1e-12) << "row " << i;
  write_manifest(dir / "bad.json", {"runs/shear_p50_x/shear_p50.timeseries.csv", "runs/none/shear_p50.timeseries.csv"});
  const auto bad = run_command(chart + quote((dir / "out_bad").string()) + " --dem-manifest " + quote((dir / "bad.json").string()));
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
  EXPECT_NE(bad.output.find("bad.json"), std::string::npos) << bad.output;
  EXPECT_NE(bad.output.find("shear[1].series"), std::string::npos) << bad.output;
  EXPECT_FALSE(fs::exists(dir / "out_bad" / "chart.png")) << "no chart after a refused manifest";
}

}  // namespace

// The meshed scene of the speed-vs-accuracy study (material/accuracy/fe_scenes/
// meshed_biaxial.prm: 4 x 6 Q2, indentation, isotropic 5 -> 50 kPa, then
// constant p) with the project's UMAT, paper calibration, eta_fade 1e-3.
// Shearing starts at the tip of the yield surface (q/p ~ 1e-15, p = p_x).
// Until session 5, explicit substepping stopped at the first shear increment
// (10 cuts; docs/accuracy/fe_meshed.md): the tip fade of the flow made its
// rate equations stiff there (explicit STOL 1e-4 took ~2e4 substeps per
// isotropic call and its first shear update was far from linear). With the
// linearly implicit deviatoric relaxation (return_mapping.hpp, plastic_rate)
// it must pass. Expected, 100 shear steps to eps_1 = 5 % (first
// increment 5e-4 of axial strain, where the tip kink lies):
//  * explicit STOL 1e-4 completes with at most 2 step cuts (measured 0);
//  * its sigma_1/sigma_3 agrees with the implicit run of the same steps at every
//    shear step to 1e-2 relative (measured 5.4e-3, largest just after the start
//    of shearing: each is within ~0.3 % of the implicit 200-step reference there,
//    implicit 0.28 %, explicit 0.26 % counted from the start of shearing, with
//    opposite signs; docs/accuracy/fe_meshed.md), and at the end to 1e-3
//    (measured 8e-5: 4.3e-5 and 3.7e-5 off the reference).
namespace {
// One run of the meshed scene (meshed_biaxial.prm) with the project's UMAT, paper calibration,
// eta_fade 1e-3; integrator 0 implicit, 1 explicit STOL 1e-4. Returns curve.csv; exit code checked.
// must_complete = false: the run is expected to stop (non-zero exit), its log goes to *log.
// step_error_tolerance non-empty: appended to the PROPS as PROPS(P+7) (the UMAT's step error control).
CsvTable run_meshed_scene(const fs::path& out, const std::string& integrator, const std::string& tolerance,
                          const std::vector<std::string>& extra, bool must_complete = true,
                          std::string* log = nullptr, const std::string& step_error_tolerance = "") {
  const std::string props = "0.813, 0.6, 3.6, 50000, 0.0135, 2.14, 31700000, 0.5, 0.2, 7.1, 1, 1, 0, 0.001";
  fs::remove_all(out);
  std::string cmd = quote(FE_PROGRAM) + " " +
                    quote(std::string(FE_SOURCE_DIR) + "/material/accuracy/fe_scenes/meshed_biaxial.prm");
  std::vector<std::string> sets = {"Scene/Output directory=" + out.string(), "Output/PNG=false", "Output/VTU every=0",
                                   "Material/UMAT library=" + std::string(FE_PROJECT_UMAT), "Material/State variables=8",
                                   "Material/Properties=" + props + ", " + integrator + ", 1e-10, 1e-4, 50, 1, 0.2685" +
                                       (step_error_tolerance.empty() ? "" : ", " + step_error_tolerance),
                                   "Newton/Residual tolerance=" + tolerance};
  sets.insert(sets.end(), extra.begin(), extra.end());
  for (const std::string& s : sets) cmd += " --set " + quote(s);
  const auto r = run_command(cmd);
  if (must_complete) {
    EXPECT_EQ(r.exit_code, 0) << r.output;
  } else {
    EXPECT_NE(r.exit_code, 0) << r.output;
  }
  if (log) *log = r.output;
  return CsvTable::read(out / "curve.csv");
}

// Implicit and explicit curves of the same steps: step cuts of the explicit run and the largest
// relative sigma_1/sigma_3 difference over the shear rows.
std::pair<double, double> cuts_and_largest_difference(const CsvTable& implicit, const CsvTable& explicit_,
                                                      double per_step_tolerance) {
  double cuts = 0, worst = 0;
  for (std::size_t i = 0; i < explicit_.n_rows(); ++i) {
    cuts += explicit_.at(i, "step_cuts");
    if (explicit_.at(i, "stage") != 2) continue;
    const double a = implicit.at(i, "stress_ratio"), b = explicit_.at(i, "stress_ratio");
    worst = std::max(worst, std::abs(b - a) / a);
    EXPECT_NEAR(b, a, per_step_tolerance * a) << "row " << i;
  }
  return {cuts, worst};
}
// Since session 39: the chart subcommands write into a staging folder and move the files into --out only when
// all are written, and their command line is checked as the CLI11 programs' is. Expected: a chart whose named DEM
// series is drawable but whose --fe file is missing exits 2 naming that file and leaves an existing --out holding
// exactly what it held (before: the DEM curve's CSV was written there first), and a --out it would have made is
// not made; the same chart without the bad --fe writes its CSV and no staging folder is left; each command-line
// error exits 2 with exactly its message.
TEST(FeBiaxialChart, ARefusedInputLeavesOutAsItWasAndEachCommandLineErrorNamesItsOption) {
  const fs::path dir = work / "chart_refused", out = dir / "out";
  fs::remove_all(dir);
  fs::create_directories(out);
  std::ofstream(out / "keep.txt") << "kept\n";
  write_ratio_two_series(dir / "at50.timeseries.csv", 50e3);
  const std::string program = quote(FE_PROGRAM);
  const std::string dem = " --dem " + quote("DEM own=" + (dir / "at50.timeseries.csv").string());
  const std::string missing = (dir / "missing.csv").string();
  const auto listing = [](const fs::path &d) {
    std::vector<std::string> names;
    for (const auto &e : fs::directory_iterator(d)) names.push_back(e.path().filename().string());
    std::sort(names.begin(), names.end());
    return names;
  };
  const auto refused = run_command(program + " chart --p 50e3 --out " + quote(out.string()) + dem + " --fe " +
                                   quote("FE=" + missing));
  EXPECT_EQ(refused.exit_code, 2) << refused.output;
  EXPECT_NE(refused.output.find(missing + ": field '(file)': cannot open for reading"), std::string::npos)
      << refused.output;
  EXPECT_EQ(listing(out), std::vector<std::string>{"keep.txt"});
  const auto unmade = run_command(program + " chart --p 50e3 --out " + quote((dir / "new" / "deeper").string()) +
                                  dem + " --fe " + quote("FE=" + missing));
  EXPECT_EQ(unmade.exit_code, 2) << unmade.output;
  EXPECT_FALSE(fs::exists(dir / "new")) << unmade.output;
  const auto ok = run_command(program + " chart --p 50e3 --out " + quote(out.string()) + dem);
  ASSERT_EQ(ok.exit_code, 0) << ok.output;
  const auto after = listing(out);
  EXPECT_TRUE(std::find(after.begin(), after.end(), "chart_DEM_own.csv") != after.end()) << ok.output;
  for (const auto &name : after) EXPECT_EQ(name.find(".chart-partial"), std::string::npos) << name;
  EXPECT_EQ(CsvTable::read(out / "chart_DEM_own.csv").at(100, "stress_ratio"), 2.0);

  const struct { std::string arguments, message; } cases[] = {
      {" chart --out " + quote(out.string()) + dem + " --p ''",
       "command line: field '--p': an empty value; give a value or leave the option out"},
      {" chart --out " + quote(out.string()) + dem + " --p 5e", "command line: field '--p': '5e' is not a finite number"},
      {" chart --out " + quote((out / "keep.txt").string()) + dem,
       "command line: field '--out': '" + (out / "keep.txt").string() +
           "' cannot be made a directory: it is an existing file"},
      {" newton-chart --out " + quote((out / "keep.txt" / "sub").string()) + " --run a=b.csv",
       "command line: field '--out': '" + (out / "keep.txt" / "sub").string() + "' cannot be made a directory: '" +
           (out / "keep.txt").string() + "' is an existing file"},
      {" newton-chart --out " + quote(out.string()) + " --run a=b.csv --steps 2.5",
       "command line: field '--steps': must be an integer in [1, 20]"},
      {" --set", "command line: field '--set': needs a value: --set 'Section/Entry=value'"},
      {" ''", "command line: field 'argument 1': an empty value; give a value or leave the option out"},
  };
  for (const auto &c : cases) {
    const auto r = run_command(program + c.arguments);
    EXPECT_EQ(r.exit_code, 2) << c.arguments << "\n" << r.output;
    EXPECT_NE(r.output.find("error: " + c.message + "\n"), std::string::npos) << c.arguments << "\n" << r.output;
  }
}

}  // namespace

TEST(FeBiaxialMeshedTip, ExplicitSubsteppingPassesTheFirstShearIncrementsAndFollowsImplicit) {
  if (std::string(FE_PROJECT_UMAT).empty()) GTEST_SKIP() << "microplast_umat is not part of this build";
  const fs::path dir = work / ("meshed_tip_" + std::to_string(getpid()));
  const auto implicit = run_meshed_scene(dir / "implicit", "0", "1e-10", {"Loading/Shear steps=100"});
  const auto explicit_ = run_meshed_scene(dir / "explicit", "1", "1e-4", {"Loading/Shear steps=100"});
  ASSERT_EQ(explicit_.n_rows(), implicit.n_rows());
  const auto [cuts, worst] = cuts_and_largest_difference(implicit, explicit_, 1e-2);
  EXPECT_NEAR(explicit_.at(explicit_.n_rows() - 1, "stress_ratio"), implicit.at(implicit.n_rows() - 1, "stress_ratio"),
              1e-3 * implicit.at(implicit.n_rows() - 1, "stress_ratio"));
  EXPECT_GT(implicit.at(implicit.n_rows() - 1, "stress_ratio"), 1.5) << "the run must have sheared";
  EXPECT_LE(cuts, 2);
  std::cout << "explicit STOL 1e-4 on the meshed scene: " << cuts << " step cuts, largest sigma_1/sigma_3 difference to implicit "
            << worst << "\n";
  fs::remove_all(dir);
}

// Session 6: at the 200-step size (2.5e-4 of axial strain per shear step) explicit STOL 1e-4
// stalled at the first shear increment (54 cuts in 150 s at session 5's end): Newton reached
// |R| 1.6e-4 with every point plastic, then the next iterate flipped 14 points to the elastic
// side of the tip kink and cutting made it worse (docs/accuracy/fe_meshed.md). The scene's
// Loading/First shear increment = 5e-4 (the first increment that passes at 100 steps) carries
// every point onto the plastic branch. Expected, 20 shear steps to eps_1 = 0.5 % (5e-4, then
// 19 x 2.37e-4), Maximum step cuts = 4:
//  * explicit completes with at most 2 step cuts (measured 0);
//  * it follows the implicit run of the same steps to 1e-2 at every shear step (measured
//    3.2e-3, 3.1e-3 at the end: mostly the isotropic stage's end, which explicit reaches at an
//    eps_1 6.7e-5 lower, read where sigma_1/sigma_3 still rises steeply at eps_1 = 0.5 %; at
//    eps_1 = 5 % the 100-step test above finds 8e-5).
// Without the floor (First shear increment = 0; measured once, 12:40 UTC) the explicit run
// creeps through the first shear steps with 76 cuts, 184 step growths and 2841 Newton
// iterations (145 s): the cut count fails this test.
TEST(FeBiaxialMeshedTip, ExplicitSubsteppingAtTheTwoHundredStepSizePassesWithTheFirstIncrementFloor) {
  if (std::string(FE_PROJECT_UMAT).empty()) GTEST_SKIP() << "microplast_umat is not part of this build";
  const fs::path dir = work / ("meshed_tip_floor_" + std::to_string(getpid()));
  const std::vector<std::string> steps = {"Loading/Shear steps=20", "Loading/Axial strain=0.005",
                                          "Loading/Maximum step cuts=4"};
  const auto implicit = run_meshed_scene(dir / "implicit", "0", "1e-10", steps);
  const auto explicit_ = run_meshed_scene(dir / "explicit", "1", "1e-4", steps);
  ASSERT_EQ(explicit_.n_rows(), implicit.n_rows());
  const auto [cuts, worst] = cuts_and_largest_difference(implicit, explicit_, 1e-2);
  EXPECT_GT(implicit.at(implicit.n_rows() - 1, "stress_ratio"), 1.3) << "the run must have sheared";
  EXPECT_LE(cuts, 2);
  std::cout << "explicit STOL 1e-4, 2.37e-4 steps after a 5e-4 first increment: " << cuts
            << " step cuts, largest sigma_1/sigma_3 difference to implicit " << worst << ", at the end "
            << std::abs(explicit_.at(explicit_.n_rows() - 1, "stress_ratio") / implicit.at(implicit.n_rows() - 1, "stress_ratio") - 1)
            << "\n";
  fs::remove_all(dir);
}

// Session 7: forward Euler is "forward Euler + drift correction" (return_mapping.hpp: after its
// one step, the consistent correction back to the updated surface; a step whose own drift
// before it, as a relative stress distance, or whose tip-fade W-step change exceeds 1e-2 p is
// flagged, PNEWDT < 1). Sessions 1-6 (no correction, |f| <= 1e-6 at the end) gave up in
// the isotropic stage: every call of a step ended at |f| 1.05e-2 and the check ratcheted
// (with these settings and a UMAT of session 6's material code, built 13:48: gave up at
// isotropic step 8 after 4 cuts, so this test fails there).
// Expected, meshed scene, 10 isotropic steps 5 -> 50 kPa, then 10 shear steps, at most 4 cuts:
//  * the isotropic stage completes: 11 rows (start + 10 steps), p = 50 kPa at its end, with at
//    most 15 step cuts in all (measured 11: flagged steps of 1.5e-2 drift at PNEWDT 0.73);
//  * its volumetric strain follows the implicit run of the same steps to 2e-2 at every
//    isotropic step (measured 1.2e-2 at step 1, 6.2e-3 at the end: two first-order methods
//    of opposite sign, docs/accuracy/fe_meshed.md);
//  * the first shear step from the tip fails safely: non-zero exit after "giving up" (a
//    5e-4 step from the tip: q/p 0 against 0.24 of explicit STOL 1e-8, flagged; cut
//    increments end at the tip kink) -- forward Euler's known failure case in this scene.
TEST(FeBiaxialMeshedTip, DriftCorrectedForwardEulerPassesTheIsotropicStageAndStopsSafelyAtTheTip) {
  if (std::string(FE_PROJECT_UMAT).empty()) GTEST_SKIP() << "microplast_umat is not part of this build";
  const fs::path dir = work / ("meshed_forward_euler_" + std::to_string(getpid()));
  const std::vector<std::string> steps = {"Loading/Shear steps=10", "Loading/Maximum step cuts=4",
                                          "Refinement/Cycles=0"};
  const auto implicit = run_meshed_scene(dir / "implicit", "0", "1e-10", steps);
  std::string log;
  const auto euler = run_meshed_scene(dir / "forward_euler", "2", "1e-10", steps, false, &log);
  EXPECT_NE(log.find("giving up"), std::string::npos) << log;
  ASSERT_EQ(euler.n_rows(), 11u) << log;
  double cuts = 0, worst = 0;
  for (std::size_t i = 0; i < euler.n_rows(); ++i) {
    EXPECT_EQ(euler.at(i, "stage"), 1.0) << "row " << i;
    EXPECT_NEAR(euler.at(i, "t"), implicit.at(i, "t"), 1e-12) << "row " << i;
    cuts += euler.at(i, "step_cuts");
    const double a = implicit.at(i, "eps_v"), b = euler.at(i, "eps_v");
    ASSERT_TRUE(std::isfinite(b)) << "row " << i;
    if (i == 0) continue;
    worst = std::max(worst, std::abs(b - a) / std::abs(a));
    EXPECT_NEAR(b, a, 2e-2 * std::abs(a)) << "row " << i;
  }
  EXPECT_NEAR(euler.at(10, "p"), 50e3, 1e-6 * 50e3);
  EXPECT_LE(cuts, 15);
  std::cout << "forward Euler + drift correction, isotropic stage: " << cuts << " step cuts, largest eps_v difference to implicit "
            << worst << "\n";
  fs::remove_all(dir);
}

// Session 30: the UMAT's step error control (PROPS(P+7), session 28) on the meshed scene. Every
// point starts shearing at the tip of the surface, where the one-step error hardly falls with the
// increment; until session 29 the control cut the first shear increment below the scene's
// 5e-4 floor, where the global Newton stalls on points flipping between the elastic and the
// plastic branch, and every run stopped at the first shear step. fe_demo now takes the first
// Loading/First shear increment of axial strain as one increment without the control (PROPS(P+7)
// passed as 0), then applies it. Expected, 10 shear steps to eps_1 = 5 %, PROPS(P+7) = 1e-3:
//  * the run completes, its log names the held increment, and after that line the control cuts
//    ("above step_error_tolerance"); the shearing ends at eps_1 = 5 % after its start (1e-9: the
//    top displacement of step 1 is split between the two pieces);
//  * at the 10 step ends its sigma_1/sigma_3 is within 0.5 % of the implicit 400-step run
//    (measured 0.13 %, 29 step cuts; the 400-step run is itself ~0.1 % off a 2000-step one,
//    docs/accuracy.md), where the same 10 steps without the control are more than 2 % off
//    (measured 3.9 %: the premise);
//  * with Loading/First shear increment = 0 (no held increment) the run stops safely, as before
//    ("stopping shearing at step 1", non-zero exit), after a note that names the entry: the hold is
//    what lets it through;
//  * the held increment's calls, recorded (Debug/UMAT call log, From time 1, 1 attempt) and
//    replayed by microplast-fe-umat-replay, give the recorded stresses exactly and the recorded
//    PNEWDT: the log's props_held column and '# props_held:' PROPS are what the calls got.
TEST(FeBiaxialMeshedTip, StepErrorControlCompletesTheMeshedScenePastTheHeldFirstShearIncrement) {
  if (std::string(FE_PROJECT_UMAT).empty()) GTEST_SKIP() << "microplast_umat is not part of this build";
  const fs::path dir = work / ("meshed_step_error_" + std::to_string(getpid()));
  const std::vector<std::string> ten = {"Loading/Shear steps=10"};
  const auto reference = run_meshed_scene(dir / "reference", "0", "1e-10", {"Loading/Shear steps=400"});
  const auto plain = run_meshed_scene(dir / "plain", "0", "1e-10", ten);
  std::string log;
  const auto controlled = run_meshed_scene(dir / "controlled", "0", "1e-10",
                                           {"Loading/Shear steps=10", "Debug/UMAT call log=calls.csv", "Debug/From time=1",
                                            "Debug/Attempts=1"},
                                           true, &log, "1e-3");
  const auto held_line = log.find("first shear increment: axial strain 0.0005 without the step error control");
  ASSERT_NE(held_line, std::string::npos) << log;
  EXPECT_NE(log.find("above step_error_tolerance", held_line), std::string::npos) << "no control cut after the hold\n" << log;
  auto shear_rows = [](const CsvTable& c) {
    std::vector<std::size_t> rows;
    for (std::size_t i = 0; i < c.n_rows(); ++i)
      if (c.at(i, "stage") == 2) rows.push_back(i);
    return rows;
  };
  const auto ref_rows = shear_rows(reference), plain_rows = shear_rows(plain), on_rows = shear_rows(controlled);
  ASSERT_EQ(ref_rows.size(), 400u);
  ASSERT_EQ(plain_rows.size(), 10u);
  ASSERT_EQ(on_rows.size(), 10u) << log;
  // the reference's stress ratio at a pseudo-time of the shearing stage (linear in the axial
  // strain), linearly between its rows: its first step is the 5e-4 floor, then 399 of 1.24e-4
  auto reference_at = [&](double t) {
    for (std::size_t k = 1; k < ref_rows.size(); ++k) {
      const double t0 = reference.at(ref_rows[k - 1], "t"), t1 = reference.at(ref_rows[k], "t");
      if (t <= t1 + 1e-12) {
        const double w = (t - t0) / (t1 - t0);
        return (1 - w) * reference.at(ref_rows[k - 1], "stress_ratio") + w * reference.at(ref_rows[k], "stress_ratio");
      }
    }
    ADD_FAILURE() << "t = " << t << " beyond the reference";
    return 1.0;
  };
  auto worst = [&](const CsvTable& c, const std::vector<std::size_t>& rows) {
    double w = 0;
    for (std::size_t i : rows) w = std::max(w, std::abs(c.at(i, "stress_ratio") / reference_at(c.at(i, "t")) - 1));
    return w;
  };
  const double e_off = worst(plain, plain_rows), e_on = worst(controlled, on_rows);
  double cuts = 0;
  for (std::size_t i : on_rows) cuts += controlled.at(i, "step_cuts");
  std::cout << "step error control 1e-3 on the meshed scene, 10 shear steps: sigma_1/sigma_3 within " << e_on
            << " of 400 implicit steps (" << cuts << " step cuts), " << e_off << " without the control\n";
  EXPECT_GT(e_off, 2e-2);
  EXPECT_LT(e_on, 5e-3);
  EXPECT_GT(cuts, 0) << "the control must have acted after the held increment";
  {
    double start = 0;
    for (std::size_t i = 0; i < controlled.n_rows(); ++i)
      if (controlled.at(i, "stage") != 2) start = controlled.at(i, "eps_1");
    EXPECT_NEAR(controlled.at(controlled.n_rows() - 1, "eps_1") - start, 0.05, 1e-9);
  }
  // the recorded held increment, replayed with the PROPS its calls got
  const fs::path calls = dir / "controlled" / "calls.csv";
  ASSERT_TRUE(fs::exists(calls)) << log;
  const auto recorded = CsvTable::read(calls);
  ASSERT_TRUE(recorded.has_column("props_held"));
  ASSERT_GT(recorded.n_rows(), 100u);
  double held_calls = 0, recorded_cut = 0;
  for (std::size_t i = 0; i < recorded.n_rows(); ++i) {
    held_calls += recorded.at(i, "props_held");
    recorded_cut += recorded.at(i, "pnewdt") < 1 ? 1 : 0;
  }
  EXPECT_EQ(held_calls, double(recorded.n_rows())) << "the first recorded attempt is the held increment";
  const auto replay = run_command(quote(FE_REPLAY_PROGRAM) + " --library " + quote(FE_PROJECT_UMAT) + " --calls " +
                                  quote(calls.string()) + " --out " + quote((dir / "replay.csv").string()));
  ASSERT_EQ(replay.exit_code, 0) << replay.output;
  const auto t = CsvTable::read(dir / "replay.csv");
  ASSERT_EQ(t.n_rows(), recorded.n_rows());
  double differ = 0, replay_cut = 0;
  for (std::size_t i = 0; i < t.n_rows(); ++i) {
    differ += t.at(i, "max_stress_difference") > 0 ? 1 : 0;
    replay_cut += t.at(i, "pnewdt") < 1 ? 1 : 0;
  }
  EXPECT_EQ(differ, 0) << replay.output;
  EXPECT_EQ(replay_cut, recorded_cut) << replay.output;
  std::string stopped_log;
  run_meshed_scene(dir / "no_floor", "0", "1e-10", {"Loading/Shear steps=10", "Loading/First shear increment=0"}, false,
                   &stopped_log, "1e-3");
  EXPECT_NE(stopped_log.find("stopping shearing at step 1"), std::string::npos) << stopped_log;
  EXPECT_NE(stopped_log.find("note: the step error control applies from the tip of the surface (Loading/First shear "
                             "increment = 0)"),
            std::string::npos)
      << stopped_log;
  fs::remove_all(dir);
}
