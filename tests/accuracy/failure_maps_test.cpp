// The known failure cases of the maps, kept true at small size (item 7 of
// docs/accuracy.md's tests). In an executable of its own with the ctest
// label `nosanitize`: the ASan/UBSan stage of test.sh excludes that label
// (ctest -LE 'heavy|nosanitize|package'; 226 s there against ~5 s in
// Release), the Release stage runs it.
#include <gtest/gtest.h>

#include <string>

#include "microplast/accuracy/experiments.hpp"
#include "microplast/accuracy/paper_models.hpp"

using namespace microplast;
using namespace microplast::accuracy;

// 7. The known failure cases of the maps (docs/accuracy.md, "Iso-error and
//    failure maps") still fail safely, at small size: on a 5 x 9 grid of
//    strain increments (up to 10 elastic strains) around the four start
//    points, for both paper models, every integrator's outcome is ok (0),
//    failed safely (1: status, stress_n, ratio < 1) or flagged unreliable
//    (6: converged_unreliable with ratio < 1) -- never an unsafe failure, a
//    silent NaN, a silent p < 0 or a silent drift (2-5). Forward Euler's
//    known failure must show up as flagged or failed on most of the grid at
//    every start point: at least 30 of the 45 increments (measured 42-44
//    microstructural, 40-44 MCC at 3a40b5e, where forward Euler corrects its
//    drift after the step and flags a step whose own drift exceeds 1e-2 of p;
//    before, it ended off the surface and was flagged for that), and MCC's
//    implicit tension trial (p_tr < p_min) without a regular return in one
//    step as flagged (converged_unreliable: since session 27 the result of the
//    internal cuts where one returns regularly, else the apex; measured 1 of
//    180 implicit points since session 26, when a trial in tension first takes
//    the regular return; 73 before, when every trial with p_tr < p_min went to
//    the apex; microstructural 56).
namespace {
/// The small maps of these tests: 5 x 9 strain increments around a start point, no reference.
MapOptions small_map_options() {
  MapOptions mo;
  mo.n_normal = 5;
  mo.n_tangent = 9;
  mo.with_reference = false;
  return mo;
}
}  // namespace

TEST(AccuracyConclusions, KnownFailureCasesOnTheMapsFailSafely) {
  for (const std::string name : {"microstructural", "mcc"}) {
    const PaperModel m = paper_model(name);
    MapOptions mo = small_map_options();
    mo.max_substeps = 20000;
    mo.integrators = {{IntegratorKind::implicit_backward_euler, 0.0},
                      {IntegratorKind::explicit_substepping, 1e-4},
                      {IntegratorKind::forward_euler, 0.0}};
    long implicit_flagged = 0;
    for (const StartPoint& sp : standard_start_points(*m.rates, 100e3)) {
      const CsvTable t = iso_error_map(*m.model, *m.rates, sp, mo);
      ASSERT_EQ(t.n_rows(), 5u * 9u * 3u);
      long fe_caught = 0;
      for (std::size_t i = 0; i < t.n_rows(); ++i) {
        const int outcome = static_cast<int>(t.at(i, "outcome"));
        const int integrator = static_cast<int>(t.at(i, "integrator"));
        EXPECT_TRUE(outcome == 0 || outcome == 1 || outcome == 6)
            << name << " " << sp.name << " integrator " << integrator << " alpha " << t.at(i, "alpha")
            << " beta " << t.at(i, "beta") << ": outcome " << outcome;
        if (integrator == 2 && outcome != 0) ++fe_caught;
        if (integrator == 0 && outcome == 6) ++implicit_flagged;
      }
      EXPECT_GE(fe_caught, 30) << name << " " << sp.name << ": forward Euler no longer flagged where it fails?";
    }
    RecordProperty(name + "_implicit_flagged", static_cast<int>(implicit_flagged));
    if (name == "mcc") {
      EXPECT_GT(implicit_flagged, 0) << "MCC tension trials without a one-step return no longer flagged";
    }
  }
}


// 7b. Implicit with the step error control on the same small maps (session 28): every outcome is
//     safe (0, 1 or 6), the control flags every point that plain implicit flags and more (the maps'
//     increments reach 10 elastic strains: most are far above a 1e-3 local error; measured 176 and
//     172 of 180 points against plain implicit's 56 and 1, microstructural and MCC), and a point it
//     leaves ok is ok for plain implicit too.
TEST(AccuracyConclusions, StepErrorControlOnTheMapsFlagsLargeIncrementsAndChangesNoResult) {
  for (const std::string name : {"microstructural", "mcc"}) {
    const PaperModel m = paper_model(name);
    MapOptions mo = small_map_options();
    IntegratorSetting controlled{IntegratorKind::implicit_backward_euler, 0.0};
    controlled.step_error_tolerance = 1e-3;
    mo.integrators = {{IntegratorKind::implicit_backward_euler, 0.0}, controlled};
    long plain_flagged = 0, control_flagged = 0, points = 0;
    for (const StartPoint& sp : standard_start_points(*m.rates, 100e3)) {
      const CsvTable t = iso_error_map(*m.model, *m.rates, sp, mo);
      ASSERT_EQ(t.n_rows(), 5u * 9u * 2u);
      for (std::size_t i = 0; i + 1 < t.n_rows(); i += 2) {  // rows: per point, the settings in order
        ASSERT_EQ(t.at(i, "integrator"), 0.0);
        ASSERT_EQ(t.at(i + 1, "integrator"), 3.0);
        ASSERT_EQ(t.at(i + 1, "stol"), 1e-3);
        const int a = static_cast<int>(t.at(i, "outcome")), b = static_cast<int>(t.at(i + 1, "outcome"));
        EXPECT_TRUE(b == 0 || b == 1 || b == 6) << name << " " << sp.name << " row " << i << ": outcome " << b;
        if (a == 6) {
          EXPECT_EQ(b, 6) << name << " " << sp.name << " row " << i;
        }
        if (b == 0) {
          EXPECT_EQ(a, 0) << name << " " << sp.name << " row " << i;
        }
        plain_flagged += a == 6;
        control_flagged += b == 6;
        ++points;
      }
    }
    std::printf("%s: %ld of %ld map points flagged by the control (plain implicit %ld)\n", name.c_str(), control_flagged,
                points, plain_flagged);
    EXPECT_GT(control_flagged, plain_flagged);
    EXPECT_GT(control_flagged, points / 4);
  }
}
