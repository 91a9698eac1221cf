// GSL fits and the paper's laws (calibration/analysis/nlfit, laws).
//
// Expected answers and tolerances:
//  - Eq. (7) y = a x^n, a = 0.009755, n = 0.6, Gaussian noise sd 2e-4 on y,
//    40 points, 300 seeds: the 95 % intervals (covariance scaled by chi^2/dof,
//    Student t) cover the truth in 92-98 % of the seeds for each of a and n
//    (binomial 95 % band for 300 trials: +-2.5 %); pulls sd = 1 +- 0.12.
//  - The same with a starting guess n = 3 converges to the same optimum
//    (multistart) within 1e-6; eq. (7) with N_start free recovers n = 0.6 and N_start = 3.9 within their 95 % intervals.
//  - Line and proportional fits: closed-form intervals cover in 92-98 %.
//  - Eq. (8) from independent contact sets with a = (b/2) q/p, b = 0.432:
//    the per-bin b is recovered within its 95 % interval; b_total = b/36 to 1e-12 relative.
//  - Isotropic law N = N_ref (p/p_ref)^beta and the NCL of a synthetic series are
//    recovered to 1e-6 (noise-free); unload-reload branches give kappa to 1e-9,
//    m_K = 1 within 0.01 (K = (1+e0) p / kappa), and the hardening slope
//    h_N = beta (1 + e_start)/(lambda - kappa) within 1.5 % (Cam-clay consistency; K from central differences is 2 % stiff).
//  - Too few points for the parameters: std::invalid_argument.
//  - Unloading branches start at the hold end of the stage the unloading leaves: a
//    staged series (virgin e = e_N - lambda ln p, exactly elastic e = e(p_c) + kappa ln(p_c/p)
//    below the largest p so far) with cycles 100 -> 50, 400 -> 200 kPa (its loading step
//    overshoots to 424 kPa, dips to 376 and ends its hold at 400) and 1000 -> 500 kPa,
//    each unloading undershooting to 0.45 of its hold: 3 of 3 branches, with and without
//    the stage column, p_max = the hold end, kappa_e = kappa and K_2d = p_mean (1+e0)/kappa
//    to 1e-9 relative. The old rule (start only at the running maximum) found 2 of 3: its
//    walk from the 424 kPa overshoot row ends at the 376 kPa dip (drop 11 % < 20 %), and the
//    unloading from 400 kPa never starts at the running maximum (s6's 1000 -> 500 kPa cycle).
//  - Eq. (7) start = the measured hold (laws.hpp kEq7StartTolerance = 2 %): three
//    runs from 50, 100, 200 kPa with holds at 50 ... 1000 kPa that all end 1 % below
//    (and, second case, 1 % above) their targets, Z = N_start (1 + a x^n) from the
//    measured start, a = 0.0127, n = 0.7 (the s6 values), windowed as the pipeline does:
//    noise-free, a and n recovered to 1e-9 relative (10 points in the window x <= 4);
//    with the DEM hold-end row noise (sd 0.0025 on Z, docs/dem_studies/eq7_s6/noise.txt),
//    seed 3: n 0.633 +- 0.083 covers 0.7, half-width < 0.2 asserted (over seeds 1-200:
//    covered in 191, half-width < 0.2 in 200). The old rule (nominal start, the hold
//    below it dropped: 7 points; here = start_tolerance 0, since its first-hold snap
//    does not apply to holds below target) gives n 0.7014 noise-free (bias 1.4e-3,
//    > 1e-4 asserted) and, seed 3, n 1.07 +- 0.80 (> 0.5 asserted; > 0.5 in 157 of
//    seeds 1-200): undetermined, as on the s6 set (n +- 2.37). Checked on the old code:
//    these series through 1341c9c's eq7_points give the same 7 points, n 0.701398 and
//    1.0662 +- 0.8031, so both tests fail there (the 1 % above case passes there too).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <random>

#include <unistd.h>

#include "microplast/analysis/laws.hpp"
#include "microplast/analysis/nlfit.hpp"
#include "microplast/analysis/synthetic.hpp"
#include "microplast/support/csv.hpp"

using namespace microplast::analysis;

TEST(NonlinearFit, Eq7IntervalsCoverTheTrueParameters) {
  const double a = 0.009755, n = 0.6, sd = 2e-4;
  const ModelFunction model = [](double x, const std::vector<double>& q) { return q[0] * std::pow(x, q[1]); };
  int cover_a = 0, cover_n = 0;
  const int seeds = 300;
  double s2 = 0;
  for (int s = 0; s < seeds; ++s) {
    std::mt19937_64 rng(s + 17);
    std::normal_distribution<double> g(0, sd);
    std::vector<double> x, y;
    for (int i = 1; i <= 40; ++i) {
      x.push_back(0.5 * i);
      y.push_back(a * std::pow(0.5 * i, n) + g(rng));
    }
    const FitResult f = fit_curve(x, y, {}, model, {"a", "n"}, {0.02, 0.4});
    ASSERT_TRUE(f.converged) << f.status;
    if (f.ci_low(0) <= a && a <= f.ci_high(0)) ++cover_a;
    if (f.ci_low(1) <= n && n <= f.ci_high(1)) ++cover_n;
    const double pull = (f.value[1] - n) / f.std_error[1];
    s2 += pull * pull / seeds;
  }
  EXPECT_GE(cover_a, 0.92 * seeds);
  EXPECT_LE(cover_a, 0.98 * seeds);
  EXPECT_GE(cover_n, 0.92 * seeds);
  EXPECT_LE(cover_n, 0.98 * seeds);
  EXPECT_NEAR(std::sqrt(s2), 1.0, 0.12);
}

TEST(NonlinearFit, MultistartFindsTheSameOptimumFromAFarGuess) {
  std::vector<double> x, y;
  std::mt19937_64 rng(5);
  std::normal_distribution<double> g(0, 1e-4);
  for (int i = 1; i <= 30; ++i) { x.push_back(0.3 * i); y.push_back(0.01 * std::pow(0.3 * i, 0.6) + g(rng)); }
  const ModelFunction model = [](double xx, const std::vector<double>& q) { return q[0] * std::pow(xx, q[1]); };
  const FitResult near = fit_curve(x, y, {}, model, {"a", "n"}, {0.01, 0.6});
  const FitResult multi = fit_curve_multistart(x, y, {}, model, {"a", "n"}, {{1.0, 3.0}, {0.001, 0.1}, {0.02, 1.0}});
  EXPECT_NEAR(multi.value[0], near.value[0], 1e-6);
  EXPECT_NEAR(multi.value[1], near.value[1], 1e-6);
  // The same data as N = 3.9 (1 + y): eq. (7) with N_start free recovers n and N_start.
  Eq7Fit e = fit_eq7([&] {
    std::vector<Eq7Point> p;
    p.push_back({5e3, 5e3, 0.0, 0.0, 3.9, 0, 5e3});
    for (std::size_t i = 0; i < x.size(); ++i) p.push_back({5e3, 5e3 * (1 + x[i]), x[i], y[i], 3.9 * (1 + y[i]), 0, 5e3});
    return p;
  }());
  EXPECT_NEAR(e.pooled["n"], 0.6, e.pooled.ci95_half[1]);
  EXPECT_NEAR(e.pooled.value[2], 3.9, e.pooled.ci95_half[2]);
}

TEST(LinearFit, ClosedFormIntervalsCover) {
  int cover_line = 0, cover_prop = 0;
  const int seeds = 300;
  for (int s = 0; s < seeds; ++s) {
    std::mt19937_64 rng(900 + s);
    std::normal_distribution<double> g(0, 0.05);
    std::vector<double> x, y, yp;
    for (int i = 0; i < 20; ++i) {
      x.push_back(0.1 * i);
      y.push_back(1.0 + 2.0 * 0.1 * i + g(rng));
      yp.push_back(0.012 * 0.1 * i + 0.001 * g(rng));
    }
    const FitResult l = fit_line(x, y);
    if (l.ci_low(1) <= 2.0 && 2.0 <= l.ci_high(1)) ++cover_line;
    const FitResult p = fit_proportional(x, yp);
    if (p.ci_low(0) <= 0.012 && 0.012 <= p.ci_high(0)) ++cover_prop;
  }
  EXPECT_GE(cover_line, 0.92 * seeds);
  EXPECT_LE(cover_line, 0.98 * seeds);
  EXPECT_GE(cover_prop, 0.92 * seeds);
  EXPECT_LE(cover_prop, 0.98 * seeds);
}

TEST(NonlinearFit, TooFewPointsIsRejected) {
  const ModelFunction model = [](double x, const std::vector<double>& q) { return q[0] * x + q[1]; };
  EXPECT_THROW(fit_curve({1, 2}, {1, 2}, {}, model, {"a", "b"}, {1, 0}), std::invalid_argument);
}

TEST(Eq8, SlopeIsRecoveredFromIndependentContactSets) {
  const double b = 0.432;
  std::mt19937_64 rng(11);
  const auto ref = synthetic_snapshot(sample_fourier_angles(11000, 0.0, 90.0, rng), 5651, 1, 0, 0, rng);
  std::vector<Eq8Point> pts;
  for (int k = 1; k <= 12; ++k) {
    const double qp = 0.06 * k, p = 50e3;
    const auto cur = synthetic_snapshot(sample_fourier_angles(11000, 0.5 * b * qp, 90.0, rng), 5651, 1, 0, 0, rng);
    pts.push_back(eq8_point(ref.contacts, cur.contacts, p * (1 + qp / 2), p * (1 - qp / 2)));
  }
  const Eq8Fit f = fit_eq8(pts);
  EXPECT_LE(f.per_bin.ci_low(0), b);
  EXPECT_GE(f.per_bin.ci_high(0), b);
  EXPECT_NEAR(f.total.value[0] / f.per_bin.value[0], 1.0 / 36.0, 1e-12);
  EXPECT_NEAR(pts[0].N_total, 36.0 * pts[0].N_bin, 1e-9);
}

TEST(Laws, IsotropicCyclesGiveNclElasticityAndConsistentHardening) {
  SyntheticCampaign c;
  c.noise_N = 0.0;
  c.n_particles = 500;
  c.shear_p = {50e3};
  c.iso_starts = {5e3};
  const auto dir = std::filesystem::temp_directory_path() / ("mp_laws_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  write_synthetic_campaign(c, dir, 1);
  const Series s = series_from_table(microplast::CsvTable::read(dir / "iso_cycles.csv"), "iso_cycles.csv");
  std::vector<double> p, N;
  for (auto i : loading_branch(s.p))
    if (p.empty() || s.p[i] > p.back()) { p.push_back(s.p[i]); N.push_back(s.Z[i]); }
  const FitResult law = fit_isotropic_law(p, N, c.p_ref);
  EXPECT_NEAR(law["N_ref"], c.N_ref, 1e-6);
  EXPECT_NEAR(law["beta"], c.beta, 1e-6);
  const Ncl ncl = fit_ncl(s, 50e3);
  EXPECT_NEAR(ncl.lambda, c.lambda, 1e-9);
  EXPECT_NEAR(ncl.e_N, c.e_N, 1e-9);
  const auto br = unload_branches(s);
  ASSERT_EQ(br.size(), c.cycle_peaks.size());
  std::vector<double> tp, tK;
  for (const auto& b : br) {
    EXPECT_NEAR(b.kappa_e, c.kappa, 1e-9);
    tp.insert(tp.end(), b.tangent_p.begin(), b.tangent_p.end());
    tK.insert(tK.end(), b.tangent_K.begin(), b.tangent_K.end());
  }
  const FitResult K = fit_isotropic_law(tp, tK, c.p_ref);
  EXPECT_NEAR(K.value[1], 1.0, 0.01);
  const double e_start = c.e_N - c.lambda * std::log(5.0);
  EXPECT_NEAR(K.value[0], (1 + e_start) * c.p_ref / c.kappa, 0.03 * K.value[0]);  // central-difference bias ~2 %
  const auto epvp = plastic_volumetric_strain(s, K.value[0], K.value[1], c.p_ref);
  std::vector<double> hx, hy;
  for (auto i : loading_branch(s.p)) { hx.push_back(epvp[i]); hy.push_back(std::log(s.Z[i])); }
  const FitResult h = fit_line(hx, hy);
  const double h_expected = c.beta * (1 + e_start) / (c.lambda - c.kappa);
  EXPECT_NEAR(h.value[1], h_expected, 0.015 * h_expected);  // K from central differences: <= 2 % on the elastic part
  std::filesystem::remove_all(dir);
}

// An unloading that the output resolves in fewer than 4 rows (a 1500-disk isotropic preset: the servo
// undershoots to 0.87 of the target within one row interval, then recovers) is measured between its two
// rest states, the hold end it leaves and the last row of its own stage; one with enough rows is walked
// as before. Expected, on a staged series whose rest rows follow eps_v = c + ln(p)/A and
// e = e0 - kappa ln p exactly and whose transient rows do not: two branches; the short one from its hold
// ends (2 points), K_2d = sqrt(p_max p_min) A and kappa_e = kappa to 1e-12 relative; the long one walked
// (4 rows), its K_2d that of the same law to 1e-12 (its rows lie on it). Before session 35 the short
// branch was left out.
TEST(Laws, AnUnloadingTooShortToWalkIsMeasuredBetweenItsHoldEnds) {
  const double A = 2.0e4, kappa = 1.0e-4, c = 0.003, e0 = 0.23;
  Series s;
  s.file = "synthetic";
  auto row = [&](double stage, double p, bool at_rest, double eps_off = 0.0) {
    const double ev = c + std::log(p / 1e5) / A + (at_rest ? 0.0 : eps_off);
    s.t.push_back(double(s.t.size()));
    s.p.push_back(p);
    s.sigma_1.push_back(p);
    s.sigma_3.push_back(p);
    s.q.push_back(0.0);
    s.eps_1.push_back(ev / 2);
    s.eps_3.push_back(ev / 2);
    s.eps_v.push_back(ev);
    s.eps_v_e.push_back(ev);
    s.e.push_back(e0 - kappa * std::log(p / 1e5) + (at_rest ? 0.0 : 3e-5));
    s.Z.push_back(2.8);
    s.stage.push_back(stage);
  };
  // hold at 100 kPa; unloading to 50 kPa in 5 rows whose walk stops after 2 (57, 43.6, then 54.5 > 1.05 x 43.6)
  for (double p : {95e3, 100e3, 100e3}) row(0, p, true);
  for (double p : {57e3, 43.6e3, 54.5e3, 52.7e3}) row(1, p, false, 2e-5);
  row(1, 50e3, true);
  for (double p : {80e3, 100e3, 150e3, 200e3}) row(2, p, true);
  // a hold end at 200 kPa and an unloading walked over 4 rows (140, 84, 75 kPa, then 95 > 1.05 x 75), all on the law
  for (double p : {140e3, 84e3, 75e3, 95e3, 110e3, 101e3}) row(3, p, true);
  row(4, 150e3, true);
  const auto br = unload_branches(s);
  ASSERT_EQ(br.size(), 2u);
  EXPECT_TRUE(br[0].from_hold_ends);
  EXPECT_EQ(br[0].points, 2u);
  EXPECT_EQ(br[0].begin, 2u);
  EXPECT_EQ(br[0].end, 7u);
  EXPECT_DOUBLE_EQ(br[0].p_max, 100e3);
  EXPECT_DOUBLE_EQ(br[0].p_min, 50e3);
  EXPECT_NEAR(br[0].K_2d / (std::sqrt(100e3 * 50e3) * A), 1.0, 1e-12);
  EXPECT_NEAR(br[0].kappa_e / kappa, 1.0, 1e-12);
  EXPECT_TRUE(br[0].tangent_p.empty());
  EXPECT_FALSE(br[1].from_hold_ends);
  EXPECT_EQ(br[1].points, 4u);
  EXPECT_DOUBLE_EQ(br[1].p_max, 200e3);
  EXPECT_DOUBLE_EQ(br[1].p_min, 75e3);
  EXPECT_NEAR(br[1].K_2d / (std::sqrt(200e3 * 75e3) * A), 1.0, 1e-12);
}

namespace {
// The hold-end states of isotropic runs from 50, 100 and 200 kPa (one run each,
// holds at 50 ... 1000 kPa at or above the start), each hold ending at `end_ratio`
// times its target, Z following eq. (7) from the run's measured start.
std::vector<Series> eq7_runs(double a, double n, double end_ratio, double sd, std::mt19937_64& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<Series> runs;
  for (double start : {50e3, 100e3, 200e3}) {
    Series s;
    s.file = "synthetic";
    const double p0 = end_ratio * start, N0 = 2.8 * std::pow(start / 50e3, 0.05);
    for (double target : {50e3, 100e3, 200e3, 400e3, 700e3, 1000e3}) {
      if (target < start) continue;
      const double p = end_ratio * target;
      s.t.push_back(static_cast<double>(s.t.size()));
      for (auto* v : {&s.eps_1, &s.eps_3, &s.eps_v, &s.q, &s.eps_v_e}) v->push_back(0.0);
      for (auto* v : {&s.sigma_1, &s.sigma_3, &s.p}) v->push_back(p);
      s.e.push_back(0.23);
      s.Z.push_back(N0 * (1 + a * std::pow((p - p0) / p0, n)) + (sd > 0 ? sd * g(rng) : 0.0));
    }
    runs.push_back(std::move(s));
  }
  return runs;
}
// The adopted eq. (7) fit of the pipeline: every run's groups, common window of x.
Eq7Fit eq7_adopted(const std::vector<Series>& runs, double start_tolerance) {
  std::vector<Eq7Point> pts;
  for (std::size_t r = 0; r < runs.size(); ++r) {
    const double start = runs[r].p.front() > 150e3 ? 200e3 : runs[r].p.front() > 75e3 ? 100e3 : 50e3;
    const auto q = eq7_points(runs[r], {start}, r, start_tolerance);  // one start per run: first group r
    pts.insert(pts.end(), q.begin(), q.end());
  }
  return fit_eq7(eq7_window(pts, eq7_common_x_max(pts)), {0.3, 0.6, 1.0}, 4);
}
}  // namespace

TEST(Eq7Start, MeasuredHoldWithinServoAccuracyIsTheStartAboveOrBelowTarget) {
  const double a = 0.0127, n = 0.7;
  std::mt19937_64 rng(7);
  for (double end_ratio : {0.99, 1.01}) {
    const auto runs = eq7_runs(a, n, end_ratio, 0.0, rng);
    const auto pts = eq7_points(runs[0], {50e3}, 0);
    ASSERT_FALSE(pts.empty());
    EXPECT_DOUBLE_EQ(pts.front().p_start, end_ratio * 50e3);  // the hold, not the nominal 50 kPa
    EXPECT_EQ(pts.front().x, 0.0);
    EXPECT_EQ(pts.front().p_nominal, 50e3);
    const Eq7Fit f = eq7_adopted(runs, kEq7StartTolerance);
    EXPECT_EQ(f.pooled.n, 10u) << "3 + 3 + 4 points in the window x <= 4";
    EXPECT_NEAR(f.pooled["a"], a, 1e-9 * a) << end_ratio;
    EXPECT_NEAR(f.pooled["n"], n, 1e-9 * n) << end_ratio;
  }
  // The old rule on the holds below target: the start hold is dropped and the fit biased.
  const auto low = eq7_runs(a, n, 0.99, 0.0, rng);
  const Eq7Fit old = eq7_adopted(low, 0.0);
  EXPECT_EQ(old.pooled.n, 7u);
  EXPECT_GT(std::fabs(old.pooled["n"] - n), 1e-4);
}

TEST(Eq7Start, MeasuredHoldDeterminesNAtTheDemHoldNoise) {
  const double a = 0.0127, n = 0.7, sd = 0.0025;
  std::mt19937_64 rng(3);
  const auto runs = eq7_runs(a, n, 0.99, sd, rng);
  const Eq7Fit f = eq7_adopted(runs, kEq7StartTolerance);
  EXPECT_LE(f.pooled.ci_low(1), n);
  EXPECT_GE(f.pooled.ci_high(1), n);
  EXPECT_LT(f.pooled.ci95_half[1], 0.2);
  const Eq7Fit old = eq7_adopted(runs, 0.0);
  EXPECT_GT(old.pooled.ci95_half[1], 0.5) << "old rule n " << old.pooled["n"];
}

namespace {
// An isotropic DEM-like series with stages: virgin e = e_N - lambda ln(p/1 kPa),
// elastic e = e(p_c) + kappa ln(p_c/p) below the largest p reached so far (p_c),
// so every unloading branch below p_c is exactly elastic.
struct StagedIsotropic {
  double e_N = 0.30, lambda = 0.008, kappa = 0.002;
  double p_c = 0;
  Series s;
  double stage = 0;
  void row(double p) {
    p_c = std::max(p_c, p);
    const double e = e_N - lambda * std::log(p_c / 1e3) + kappa * std::log(p_c / p);
    s.t.push_back(static_cast<double>(s.t.size()));
    for (auto* v : {&s.eps_1, &s.eps_3, &s.eps_v, &s.q}) v->push_back(0.0);
    for (auto* v : {&s.sigma_1, &s.sigma_3, &s.p}) v->push_back(p);
    s.e.push_back(e);
    s.Z.push_back(3.0);
    s.eps_v_e.push_back((s.e.front() - e) / (1 + s.e.front()));
    s.stage.push_back(stage);
  }
  // one stage: the rows p_target * f for f in `shape`
  void step(double target, std::initializer_list<double> shape) {
    for (double f : shape) row(target * f);
    stage += 1;
  }
};
}  // namespace

TEST(UnloadBranches, StartAtTheHoldEndOfTheStageTheUnloadingLeavesEvenAfterAnOvershoot) {
  StagedIsotropic d;
  const std::initializer_list<double> load = {0.6, 0.9, 1.0, 1.0}, overshoot = {0.7, 1.06, 0.94, 0.97, 1.0, 1.0},
                                      unload = {0.75, 0.55, 0.45, 0.47, 0.49, 0.5};  // undershoot below the hold
  d.step(20e3, load);
  d.step(50e3, load);
  d.step(100e3, load);
  d.step(100e3, unload);  // unload 100 -> 50 kPa
  d.step(100e3, load);    // reload
  d.step(200e3, load);
  d.step(400e3, overshoot);  // the loading step's overshoot row (1.06) is the running maximum
  d.step(400e3, unload);     // unload 400 -> 200 kPa from the hold end
  d.step(400e3, load);
  d.step(1000e3, load);
  d.step(1000e3, unload);  // unload 1000 -> 500 kPa
  d.step(1000e3, load);
  const double e0 = d.s.e.front();
  const std::vector<double> p_max = {100e3, 400e3, 1000e3}, p_min = {45e3, 180e3, 450e3};
  Series rows = d.s;  // the same series without the stage column: any row followed by a drop may begin
  rows.stage.clear();
  for (const Series* s : {&d.s, &rows}) {
    const auto br = unload_branches(*s);
    ASSERT_EQ(br.size(), 3u) << (s->stage.empty() ? "no stage column" : "stages");
    for (std::size_t k = 0; k < br.size(); ++k) {
      EXPECT_DOUBLE_EQ(br[k].p_max, p_max[k]);
      EXPECT_NEAR(br[k].p_min, p_min[k], 1e-9 * p_min[k]);
      EXPECT_NEAR(br[k].kappa_e, d.kappa, 1e-9 * d.kappa);
      const double K = std::sqrt(p_max[k] * p_min[k]) * (1 + e0) / d.kappa;  // dp/d eps_v at the geometric-mean p
      EXPECT_NEAR(br[k].K_2d, K, 1e-9 * K);
    }
  }
}
