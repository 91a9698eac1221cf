// microplast-accuracy: regenerates every chart of issue 7 from scratch.
//
//   microplast-accuracy material-point [--out DIR] [--quick]   work-precision, iso-error, failure, eq. (10)
//   microplast-accuracy all [--out DIR] [--quick]
//
// Parameters: material/data/paper_calibration.json (both models, plane_2d
// invariants; hand-written from the paper's numbers), or another calibration
// file with --parameters; the reference rate equations (rate_model.hpp) get
// the same values (paper_models.hpp).
#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <filesystem>
#include <iostream>
#include <memory>
#include <set>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <tuple>
#include <vector>

#include "microplast/accuracy/charts.hpp"
#include "microplast/accuracy/experiments.hpp"
#include "microplast/accuracy/paper_models.hpp"
#include "microplast/accuracy/rate_model.hpp"
#include "microplast/model.hpp"
#include "microplast/support/atomic_file.hpp"
#include "microplast/support/error.hpp"
#include "microplast/support/plot.hpp"

using namespace microplast;
using namespace microplast::accuracy;
namespace fs = std::filesystem;

namespace {

struct Clock {
  std::chrono::steady_clock::time_point t0 = std::chrono::steady_clock::now();
  double seconds() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
};

void progress(const Clock& c, int done, int total, const std::string& what) {
  const double s = c.seconds();
  const double eta = done > 0 ? s / done * (total - done) : 0.0;
  std::cerr << "[" << done << "/" << total << "] " << what << "  (" << static_cast<int>(s) << " s elapsed, ETA "
            << static_cast<int>(eta) << " s)\n";
}

struct Selection {
  std::string model;                ///< "" both
  std::vector<std::string> paths;   ///< empty: all four
  std::string only;                 ///< "", "wp", "maps", "eq10"
  fs::path parameters;              ///< calibration file
  std::string tag;                  ///< appended to the file names ("" none)
  int map_normal = 0, map_tangent = 0;  ///< map grid (0: the size's default)
  long map_reference_steps = 0;     ///< GSL step budget per map point (0: default)
  bool map_reference = true;        ///< false: outcomes only (failure maps), no iso-error
  int max_replays = 0;              ///< error_integrator replays per run (0: default)
  std::string map_tag;              ///< appended to the map file names
};

LoadPath path_by_name(const std::string& name);

int run_material_point(const fs::path& out, bool quick, const Selection& sel) {
  fs::create_directories(out);
  std::vector<PaperModel> models;
  for (const std::string name : {"microstructural", "mcc"})
    if (sel.model.empty() || sel.model == name) models.push_back(paper_model(name, -1, sel.parameters));
  if (models.empty()) throw InputError("command line", "--model", "'" + sel.model + "' is not one of microstructural, mcc");
  std::vector<LoadPath> paths;
  for (const std::string& name : sel.paths.empty() ? std::vector<std::string>{"isotropic", "constant_p", "constant_sigma3", "cyclic"} : sel.paths)
    paths.push_back(path_by_name(name));
  const bool do_wp = sel.only.empty() || sel.only == "wp";
  const bool do_maps = sel.only.empty() || sel.only == "maps";
  const bool do_eq10 = sel.only.empty() || sel.only == "eq10";
  if (!(do_wp || do_maps || do_eq10)) throw InputError("command line", "--only", "'" + sel.only + "' is not one of wp, maps, eq10");
  std::cerr << "parameters: " << sel.parameters.string() << "\n";
  // Sizes chosen for a 2-core machine shared with others: about ten CPU
  // minutes for the whole set (docs/accuracy.md).
  WorkPrecisionOptions wp;
  wp.steps = {5, 20, 100, 500};
  wp.explicit_steps = {10};
  wp.step_error_tolerances = {1e-2, 1e-3, 1e-4, 1e-5};  // implicit with the step error control (session 28)
  wp.reference_per_segment = 500;
  wp.min_seconds = 0.01;
  wp.max_replays = 200;
  MapOptions mo;
  mo.n_normal = 11;
  mo.n_tangent = 21;
  mo.max_substeps = 20000;
  mo.reference.max_steps = 200000;
  mo.integrators = {{IntegratorKind::implicit_backward_euler, 0.0},
                    {IntegratorKind::explicit_substepping, 1e-2},
                    {IntegratorKind::explicit_substepping, 1e-5},
                    {IntegratorKind::forward_euler, 0.0}};
  if (sel.max_replays > 0) wp.max_replays = sel.max_replays;
  if (quick) {
    wp.steps = {5, 20, 100};
    wp.stols = {1e-2, 1e-4, 1e-6};
    wp.explicit_steps = {10};
    wp.step_error_tolerances = {1e-2, 1e-4};
    wp.reference_per_segment = 100;
    wp.repeats = 1;
    wp.min_seconds = 0.002;
    mo.n_normal = 6;
    mo.n_tangent = 11;
  }
  if (sel.map_normal > 0) mo.n_normal = sel.map_normal;
  if (sel.map_tangent > 0) mo.n_tangent = sel.map_tangent;
  if (sel.map_reference_steps > 0) mo.reference.max_steps = sel.map_reference_steps;
  mo.with_reference = sel.map_reference;
  const double map_px = 100e3;
  Clock clock;
  const int total = static_cast<int>(models.size() * ((do_wp ? paths.size() : 0) + (do_maps ? 4 : 0))) + (do_eq10 ? 1 : 0);
  int done = 0;

  if (do_eq10) {
    write_naive_chart(naive_versus_smooth(0.813, 0.6, {0.0, 0.2, 0.4}, quick ? 60 : 600),
                      out / "eq10_naive_vs_smooth.csv");
    progress(clock, ++done, total, "eq. (10) as written vs smooth");
  }

  CsvTable map_summary({"model", "start", "p", "q", "integrator", "stol", "max_error_pct", "median_error_pct",
                        "points", "ok", "failed_safely", "unsafe_failure", "silent_nan", "silent_negative_p",
                        "silent_drift", "flagged_unreliable", "max_iterations", "reference_points"});
  map_summary.set_comment("max_error_pct", "max and median over the reference_points points whose GSL reference finished and whose integration succeeded (outcome 0 or 6; 0 if none)");
  map_summary.set_comment("model", "0 microstructural, 1 modified Cam-clay (index in this run)");
  map_summary.set_comment("start", "0 tip, 1 critical_state, 2 dry_side, 3 low_p");
  for (std::size_t mi = 0; mi < models.size(); ++mi) {
    auto& m = models[mi];
    for (const auto& path : paths) {
      if (!do_wp) break;
      wp.on_run = [&](const std::string& line) {
        std::cerr << "  " << m.name << " " << path.name << ": " << line << " (" << static_cast<int>(clock.seconds())
                  << " s elapsed)\n";
      };
      CsvTable t = work_precision(*m.model, *m.rates, path, wp);
      t.set_comment("parameters", sel.parameters.string());
      write_work_precision_chart(t, out / ("wp_" + m.name + "_" + path.name + sel.tag + ".csv"),
                                 "work-precision, " + m.name + ", " + path.name + sel.tag);
      progress(clock, ++done, total, "work-precision " + m.name + " " + path.name);
    }
    const auto starts = standard_start_points(*m.rates, map_px);
    for (std::size_t si = 0; si < starts.size() && do_maps; ++si) {
      const StartPoint& sp = starts[si];
      CsvTable t = iso_error_map(*m.model, *m.rates, sp, mo);
      t.set_comment("parameters", sel.parameters.string());
      std::vector<std::pair<int, double>> ints;
      std::vector<std::string> labels;
      for (const auto& s : mo.integrators) {
        ints.emplace_back(s.code(), s.stol_column());
        labels.push_back(s.label());
      }
      write_map_charts(t, out / ("map_" + m.name + "_" + sp.name + sel.map_tag),
                       m.name + ", " + sp.name + std::string(" (p/p_x = ") + std::to_string(sp.p / map_px).substr(0, 5) + ")",
                       ints, labels);
      for (std::size_t k = 0; k < ints.size(); ++k) {
        const CsvTable one = select_rows(select_rows(t, "integrator", ints[k].first), "stol", ints[k].second);
        // Error statistics over the points whose GSL reference finished.
        std::vector<double> sorted;
        for (std::size_t i = 0; i < one.n_rows(); ++i)
          if (one.at(i, "reference_ok") > 0 && (one.at(i, "outcome") == 0 || one.at(i, "outcome") == 6))
            sorted.push_back(one.at(i, "error_pct"));
        std::sort(sorted.begin(), sorted.end());
        const double reference_points = static_cast<double>(sorted.size());
        if (sorted.empty()) sorted.push_back(0.0);
        double counts[7] = {0, 0, 0, 0, 0, 0, 0}, max_it = 0;
        for (std::size_t i = 0; i < one.n_rows(); ++i) {
          counts[static_cast<int>(one.at(i, "outcome"))] += 1;
          max_it = std::max(max_it, one.at(i, "iterations"));
        }
        map_summary.add_row({static_cast<double>(mi), static_cast<double>(si), sp.p, sp.q,
                             static_cast<double>(ints[k].first), ints[k].second, sorted.back(),
                             sorted[sorted.size() / 2], static_cast<double>(one.n_rows()), counts[0], counts[1],
                             counts[2], counts[3], counts[4], counts[5], counts[6], max_it, reference_points});
      }
      progress(clock, ++done, total, "maps " + m.name + " " + sp.name);
    }
  }
  map_summary.set_comment("parameters", sel.parameters.string());
  map_summary.set_comment("build", std::string("microplast ") + version_string() + " (git describe at configure time)");
  if (do_maps)
    map_summary.write(out / ((sel.model.empty() ? std::string("map_summary") : "map_summary_" + sel.model) + sel.map_tag + ".csv"));
  std::cerr << "material-point charts written to " << out.string() << " in " << clock.seconds() << " s\n";
  return 0;
}

LoadPath path_by_name(const std::string& name) {
  const double p0 = 50e3;
  if (name == "isotropic") return isotropic_path(p0, 10.0);
  if (name == "constant_p") return constant_p_path(p0, 0.05);
  if (name == "constant_sigma3") return constant_sigma3_path(p0, 0.05);
  if (name == "cyclic") return cyclic_path(p0, 0.01);
  if (name == "strain") {  // all strain controlled: eps_22 = -a, eps_11 = +0.3 a
    LoadPath p = strain_increment_path(stress_from_components(p0, p0, p0), 1.0, Vector6::Zero());
    p.name = "strain";
    p.segment_targets[0][1] = -0.05;
    p.segment_targets[0][0] = 0.015;
    return p;
  }
  throw InputError("command line", "--path", "'" + name + "' is not one of isotropic, constant_p, constant_sigma3, cyclic");
}

// One model, one path, one integrator: the run's record against the reference.
int run_probe(const std::string& model_name, const std::string& path_name, int integrator, double stol, int steps,
              const fs::path& csv, int flow_rule) {
  PaperModel pm = paper_model(model_name, flow_rule);
  PaperModel* m = &pm;
  if (integrator < 0 || integrator > 2) throw InputError("command line", "--integrator", "must be 0, 1 or 2");
  const LoadPath path = start_from_model(*m->model, *m->rates, path_by_name(path_name));
  DriveOptions o;
  o.integration.integrator = integrator == 0   ? IntegratorKind::implicit_backward_euler
                             : integrator == 1 ? IntegratorKind::explicit_substepping
                                               : IntegratorKind::forward_euler;
  o.integration.substep_tolerance = stol;
  o.steps_per_segment = steps;
  const DriveResult run = drive(*m->model, path, o);
  const ReferenceSolution ref = solve_reference(*m->rates, path, uniform_times(path, steps));
  std::cout << "model " << m->name << ", path " << path.name << ", integrator " << integrator << ", stol " << stol
            << ", steps " << steps << ": completed " << run.completed << " " << run.message << "\n"
            << "  integrate calls " << run.integrate_calls << ", iterations " << run.integrator_iterations
            << ", host iterations " << run.host_iterations << ", cuts " << run.step_cuts << ", unreliable "
            << run.unreliable << "\n  reference: ok " << ref.ok << " " << ref.message << ", steps " << ref.steps
            << ", switches " << ref.switches << ", max drift " << ref.max_yield_drift << "\n";
  CsvTable t({"t", "eps_1", "eps_3", "sigma_1", "sigma_3", "sigma_1_ref", "sigma_3_ref", "eps_3_ref", "p", "q",
              "p_ref", "q_ref", "p_x_ref", "yield"});
  for (std::size_t k = 0; k < run.records.size() && k < ref.points.size(); ++k) {
    const auto& r = run.records[k];
    const auto& q = ref.points[k];
    t.add_row({q.t, -r.strain[1], -r.strain[0], -r.stress[1], -r.stress[0], -q.stress[1], -q.stress[0],
               -q.strain[0], m->rates->mean_stress(r.stress), m->rates->deviator(r.stress),
               m->rates->mean_stress(q.stress), m->rates->deviator(q.stress), q.p_x,
               m->model->yield_value(r.stress, r.state)});
  }
  t.write(csv);
  std::cout << "  written " << csv.string() << "\n";
  return 0;
}

// The two GSL references on every point of the maps: rk8pd within a step
// budget and the stiff msbdf; CSV per start point, one PNG per model, a
// summary CSV and lines on stdout.
int run_reference_check(const fs::path& out, const std::string& model_name, const fs::path& parameters,
                        int n_normal, int n_tangent, long rk8pd_budget, long msbdf_budget) {
  fs::create_directories(out);
  const PaperModel m = paper_model(model_name, -1, parameters);
  MapOptions mo;
  mo.n_normal = n_normal;
  mo.n_tangent = n_tangent;
  mo.reference.max_steps = msbdf_budget;
  const auto starts = standard_start_points(*m.rates, 100e3);
  Figure fig;
  fig.title = "GSL references on the map increments, " + m.name + ": rk8pd (budget " + std::to_string(rk8pd_budget) +
              " steps) against msbdf";
  fig.rows = 2;
  fig.cols = static_cast<int>(starts.size());
  fig.width_px = 420 * fig.cols;
  fig.height_px = 900;
  std::vector<PlotPanel> top, bottom;
  CsvTable summary({"start", "points", "rk8pd_finished", "msbdf_finished", "both", "max_difference",
                    "median_difference", "rk8pd_cpu_s", "msbdf_cpu_s", "msbdf_max_steps"});
  summary.set_comment("start", "0 tip, 1 critical_state, 2 dry_side, 3 low_p");
  summary.set_comment("parameters", parameters.string());
  summary.set_comment("build", std::string("microplast ") + version_string() + " (git describe at configure time)");
  summary.set_comment("difference", "relative difference of the final stresses where both finished");
  Clock clock;
  for (std::size_t si = 0; si < starts.size(); ++si) {
    CsvTable t = reference_stepper_check(*m.model, *m.rates, starts[si], mo, rk8pd_budget);
    t.set_comment("parameters", parameters.string());
    const fs::path csv = out / ("reference_steppers_" + m.name + "_" + starts[si].name + ".csv");
    t.write(csv);
    std::vector<double> d;
    double ca = 0, cb = 0, fa = 0, fb = 0, smax = 0;
    for (std::size_t i = 0; i < t.n_rows(); ++i) {
      fa += t.at(i, "rk8pd_ok");
      fb += t.at(i, "msbdf_ok");
      ca += t.at(i, "rk8pd_cpu_s");
      cb += t.at(i, "msbdf_cpu_s");
      smax = std::max(smax, t.at(i, "msbdf_steps"));
      if (t.at(i, "difference") >= 0) d.push_back(t.at(i, "difference"));
    }
    std::sort(d.begin(), d.end());
    const double dmax = d.empty() ? 0.0 : d.back(), dmed = d.empty() ? 0.0 : d[d.size() / 2];
    summary.add_row({static_cast<double>(si), static_cast<double>(t.n_rows()), fa, fb, static_cast<double>(d.size()),
                     dmax, dmed, ca, cb, smax});
    std::cout << m.name << " " << starts[si].name << ": " << t.n_rows() << " points, rk8pd finished " << fa
              << ", msbdf finished " << fb << ", both " << d.size() << ", difference max " << dmax << " median "
              << dmed << ", CPU rk8pd " << ca << " s, msbdf " << cb << " s, msbdf max steps " << smax << "\n";
    PlotPanel a;
    std::string label = starts[si].name;  // gnuplot's enhanced text reads '_' as a subscript
    std::replace(label.begin(), label.end(), '_', ' ');
    a.title = label + ": log10 |rk8pd - msbdf| / |msbdf|";
    a.xlabel = "alpha: normal strain / (p/K_v)";
    a.ylabel = "beta: tangential strain / (p/K_v)";
    a.commands = {"set cbrange [-14:-6]", "set palette rgbformulae 33,13,10", "set key off", "set size ratio -1"};
    a.series.push_back({csv, "alpha",
                        "(column('beta')):(column('difference') >= 0 ? log10(column('difference') < 1e-16 ? 1e-16 : column('difference')) : 1/0)",
                        "", "image", ""});
    top.push_back(a);
    PlotPanel b = a;
    b.title = label + ": msbdf steps (o: rk8pd did not finish; blank: limit point)";
    b.commands = {"set palette rgbformulae 30,31,32", "set logscale cb", "set cbrange [1:*]", "set key off",
                  "set size ratio -1"};
    b.series = {{csv, "alpha", "(column('beta')):(column('msbdf_ok') > 0 ? (column('msbdf_steps') < 1 ? 1 : column('msbdf_steps')) : 1/0)", "", "image", ""},
                {csv, "alpha", "(column('rk8pd_ok') > 0 || column('msbdf_ok') < 1 ? 1/0 : column('beta'))", "", "points", "pt 6 ps 0.6 lc rgb 'white'"}};
    bottom.push_back(b);
    progress(clock, static_cast<int>(si) + 1, static_cast<int>(starts.size()), "reference check " + m.name + " " + starts[si].name);
  }
  for (auto& p : top) fig.panels.push_back(p);
  for (auto& p : bottom) fig.panels.push_back(p);
  summary.write(out / ("reference_steppers_" + m.name + "_summary.csv"));
  render_or_warn(fig, out / ("reference_steppers_" + m.name + ".png"));
  return 0;
}

// Cost at the vertex against eta_fade: strain increments from the normally
// consolidated isotropic state (the tip, where every FE Gauss point starts
// shearing) with a small deviatoric part, integrated by each integrator and
// by the two references, for eta_fade from 1e-6 to 1e-2; plus the
// constant-p path (explicit at 10 steps, implicit at 100 steps).
int run_fade_cost(const fs::path& out, const fs::path& parameters, const std::vector<double>& fades) {
  fs::create_directories(out);
  const PaperModel base = paper_model("microstructural", -1, parameters);
  struct Case {
    std::string name;
    double deps_v, deps_q;  // in-plane volumetric (compression +) and eps_1 - eps_3 parts
  };
  const std::vector<Case> cases = {{"iso_1e-3", 1e-3, 0.0}, {"iso_1e-3_dev_1e-5", 1e-3, 1e-5},
                                   {"iso_1e-4_dev_1e-7", 1e-4, 1e-7}, {"iso_1e-3_dev_1e-3", 1e-3, 1e-3}};
  CsvTable t({"eta_fade", "case", "deps_v", "deps_q", "integrator", "stol", "status", "iterations", "cpu_us",
              "error_pct", "q_over_p_end", "ref_rk8pd_ok", "ref_rk8pd_steps", "ref_msbdf_steps"});
  t.set_comment("case", "0 iso_1e-3 (pure isotropic), 1 iso_1e-3_dev_1e-5, 2 iso_1e-4_dev_1e-7, 3 iso_1e-3_dev_1e-3; from the NC isotropic state at p = 50 kPa");
  t.set_comment("integrator", "0 implicit, 1 explicit (stol), 2 forward Euler; iterations = Newton iterations or substeps");
  t.set_comment("error_pct", "|sigma - sigma_ref| / |sigma_ref| in %, reference: msbdf at 1e-11 (the same eta_fade)");
  t.set_comment("ref_rk8pd_steps", "rk8pd steps within a budget of 200000 (ref_rk8pd_ok = 0: not finished)");
  t.set_comment("parameters", parameters.string());
  t.set_comment("build", std::string("microplast ") + version_string() + " (git describe at configure time)");
  CsvTable path_table({"eta_fade", "integrator", "stol", "steps", "completed", "error", "iterations",
                       "host_iterations", "step_cuts", "cpu_s", "ratio_end"});
  path_table.set_comment("path", "constant_p: p = 50 kPa, eps_1 to 5 %, from the NC isotropic state; reference automatic (rk8pd, msbdf where it stalls)");
  path_table.set_comment("ratio_end", "sigma_1/sigma_3 at the end of the path");
  path_table.set_comment("build", std::string("microplast ") + version_string() + " (git describe at configure time)");
  Clock clock;
  int done = 0;
  std::vector<std::vector<double>> rows;  // sorted by case, integrator, stol, eta_fade: one run of rows per curve
  for (double fade : fades) {
    ParameterSet ps = base.model->parameters();
    for (const auto& [k, v] : base.spec.parameters) ps[k] = v;
    ps["eta_fade"] = fade;
    const auto model = make_model("microstructural", ps);
    MicrostructuralParameters mp = microstructural_rate_parameters(ps);
    const auto rates = make_microstructural_rates(mp);
    InitialConditions ic;
    ic.stress = stress_from_components(50e3, 50e3, 50e3);
    const StateVector st0 = model->initial_state(ic);
    for (std::size_t ci = 0; ci < cases.size(); ++ci) {
      const Case& c = cases[ci];
      Vector6 de = Vector6::Zero();
      de[0] = -0.5 * c.deps_v + 0.5 * c.deps_q;  // lateral (eps_3) less compressed
      de[1] = -0.5 * c.deps_v - 0.5 * c.deps_q;  // axial (eps_1)
      LoadPath path = strain_increment_path(ic.stress, 1.0, de);
      path.initial_internal = rates->internal_from_state(model->state_table(), st0);
      ReferenceOptions ro;
      ro.stepper = ReferenceStepper::msbdf;
      const ReferenceSolution ref = solve_reference(*rates, path, {1.0}, ro);
      ro.stepper = ReferenceStepper::rk8pd;
      ro.max_steps = 200000;
      const ReferenceSolution rk = solve_reference(*rates, path, {1.0}, ro);
      const std::vector<IntegratorSetting> settings = {{IntegratorKind::implicit_backward_euler, 0.0},
                                                       {IntegratorKind::explicit_substepping, 1e-4},
                                                       {IntegratorKind::explicit_substepping, 1e-6},
                                                       {IntegratorKind::forward_euler, 0.0}};
      for (const auto& s : settings) {
        IntegrationOptions io;
        io.integrator = s.kind;
        io.substep_tolerance = s.substep_tolerance;
        io.max_substeps = 1000000;
        const Result r = model->integrate(ic.stress, st0, de, io);
        int runs = 0;
        const double t0 = thread_cpu_seconds();
        double t1 = t0;
        do {
          (void)model->integrate(ic.stress, st0, de, io);
          ++runs;
          t1 = thread_cpu_seconds();
        } while (t1 - t0 < 0.005 && runs < 10000);
        double err = -1.0;
        if (ref.ok && is_success(r.status) && r.stress.allFinite()) {
          const Vector6& sr = ref.points.back().stress;
          err = 100.0 * (r.stress - sr).norm() / sr.norm();
        }
        const double eta = r.stress.allFinite() ? rates->deviator(r.stress) / rates->mean_stress(r.stress) : -1.0;
        rows.push_back({fade, static_cast<double>(ci), c.deps_v, c.deps_q, static_cast<double>(s.code()),
                   s.kind == IntegratorKind::explicit_substepping ? s.substep_tolerance : 0.0,
                   static_cast<double>(static_cast<int>(r.status)), static_cast<double>(r.iterations),
                   1e6 * (t1 - t0) / runs, err, eta, rk.ok ? 1.0 : 0.0, static_cast<double>(rk.steps),
                   static_cast<double>(ref.steps)});
      }
    }
    // The standard constant-p path with this eta_fade.
    const LoadPath cp = start_from_model(*model, *rates, constant_p_path(50e3, 0.05));
    const ReferenceSolution ref = solve_reference(*rates, cp, uniform_times(cp, 100));
    for (const auto& [s, steps] : std::vector<std::pair<IntegratorSetting, int>>{
             {{IntegratorKind::implicit_backward_euler, 0.0}, 100},
             {{IntegratorKind::explicit_substepping, 1e-4}, 10},
             {{IntegratorKind::explicit_substepping, 1e-6}, 10}}) {
      DriveOptions o;
      o.integration.integrator = s.kind;
      o.integration.substep_tolerance = s.substep_tolerance;
      o.steps_per_segment = steps;
      if (s.kind == IntegratorKind::explicit_substepping) o.newton_tolerance = std::max(1e-10, s.substep_tolerance);
      const double t0 = thread_cpu_seconds();
      const DriveResult run = drive(*model, cp, o);
      const double cpu = thread_cpu_seconds() - t0;
      const double err = run.completed && ref.ok ? max_relative_error(run, ref, 100, steps) : -1.0;
      const auto& last = run.records.back().stress;
      path_table.add_row({fade, static_cast<double>(s.code()),
                          s.kind == IntegratorKind::explicit_substepping ? s.substep_tolerance : 0.0,
                          static_cast<double>(steps), run.completed ? 1.0 : 0.0, err,
                          static_cast<double>(run.integrator_iterations), static_cast<double>(run.host_iterations),
                          static_cast<double>(run.step_cuts), cpu, last[1] / last[0]});
    }
    progress(clock, ++done, static_cast<int>(fades.size()), "eta_fade " + std::to_string(fade));
  }
  std::stable_sort(rows.begin(), rows.end(), [](const auto& x, const auto& y) {
    return std::tie(x[1], x[4], x[5], x[0]) < std::tie(y[1], y[4], y[5], y[0]);
  });
  for (const auto& r : rows) t.add_row(r);
  const fs::path csv = out / "fade_vertex_cost.csv";
  t.write(csv);
  const fs::path pcsv = out / "fade_constant_p.csv";
  path_table.write(pcsv);
  Figure fig = two_log_panel_figure(
      "cost at the vertex q = 0 against the tip fade {/Symbol h}_{fade} (NC isotropic state, p = 50 kPa)", 1400, 780,
      {"explicit substeps per increment", "{/Symbol h}_{fade}", "substeps (implicit: Newton iterations)"},
      {"reference steps per increment (GSL at 1e-11)", "{/Symbol h}_{fade}", "accepted steps"},
      // legend under each panel (inside the panel it hid the STOL 1e-6 curve of the large deviator)
      {"set key at graph 0.5, graph -0.16 center top box opaque font ',9' maxrows 5", "set bmargin 10",
       "set format x '10^{%L}'", "set format y '10^{%L}'"});
  PlotPanel& a = fig.panels[0];
  PlotPanel& b = fig.panels[1];
  for (std::size_t ci = 0; ci < cases.size(); ++ci) {
    std::string name = cases[ci].name;
    std::replace(name.begin(), name.end(), '_', ' ');
    const std::string sel = "column('case') == " + std::to_string(ci);
    a.series.push_back({csv, "eta_fade", "(" + sel + " && column('integrator') == 1 && column('stol') < 5e-4 && column('stol') > 5e-5 ? column('iterations') : 1/0)",
                        "explicit STOL 1e-4, " + name, "linespoints", ""});
    a.series.push_back({csv, "eta_fade", "(" + sel + " && column('integrator') == 1 && column('stol') < 5e-6 ? column('iterations') : 1/0)",
                        "explicit STOL 1e-6, " + name, "linespoints", "dt 2"});
    if (ci == 1)
      a.series.push_back({csv, "eta_fade", "(" + sel + " && column('integrator') == 0 ? column('iterations') : 1/0)",
                          "implicit, " + name, "linespoints", "dt 3"});
    b.series.push_back({csv, "eta_fade", "(" + sel + " && column('integrator') == 0 && column('ref_rk8pd_ok') > 0 ? column('ref_rk8pd_steps') : 1/0)",
                        "rk8pd, " + name, "linespoints", ""});
    b.series.push_back({csv, "eta_fade", "(" + sel + " && column('integrator') == 0 ? column('ref_msbdf_steps') : 1/0)",
                        "msbdf, " + name, "linespoints", "dt 2"});
  }
  render_or_warn(fig, out / "fade_vertex_cost.png");
  return 0;
}

// Fade cost of several builds side by side: fade_vertex_cost.csv of each run
// (a folder written by `fade-cost`, or the CSV itself), given as LABEL=PATH;
// runs with the same label are repeats (the CPU column is their median, the
// substep counts must agree). Writes <name>.csv and <name>.png: substeps and
// CPU per call of explicit substepping at STOL 1e-4 (top) and 1e-6 (bottom)
// against eta_fade, one curve per case and build.
int run_fade_compare(const fs::path& out, const std::vector<std::string>& runs, const std::string& name) {
  struct Build {
    std::string label;
    std::vector<CsvTable> tables;
    std::vector<std::string> sources;
  };
  std::vector<Build> builds;
  for (const std::string& r : runs) {
    const auto eq = r.rfind('=');  // the last one: a label may hold "="
    if (eq == std::string::npos || eq == 0 || eq + 1 == r.size())
      throw InputError("command line", "--run", "'" + r + "' is not LABEL=PATH");
    const std::string label = r.substr(0, eq);
    fs::path path = r.substr(eq + 1);
    if (fs::is_directory(path)) path /= "fade_vertex_cost.csv";
    if (!fs::exists(path)) throw InputError(path.string(), "--run", "no such file (a fade-cost folder or its fade_vertex_cost.csv)");
    auto it = std::find_if(builds.begin(), builds.end(), [&](const Build& b) { return b.label == label; });
    if (it == builds.end()) it = builds.insert(builds.end(), Build{label, {}, {}});
    it->tables.push_back(CsvTable::read(path));
    for (const char* col : {"eta_fade", "case", "integrator", "stol", "iterations", "cpu_us", "error_pct", "q_over_p_end"})
      if (!it->tables.back().has_column(col)) throw InputError(path.string(), col, "missing column (not a fade_vertex_cost.csv)");
    std::string source = path.string();
    for (const char* key : {"made_with", "build"})
      if (it->tables.back().comments().count(key)) source += std::string("; ") + key + ": " + it->tables.back().comments().at(key);
    it->sources.push_back(source);
  }
  if (builds.empty()) throw InputError("command line", "--run", "at least one LABEL=PATH is required");
  CsvTable t({"build", "eta_fade", "case", "integrator", "stol", "iterations", "cpu_us", "cpu_us_min", "cpu_us_max",
              "repeats", "error_pct", "q_over_p_end"});
  t.set_comment("build", "index of the build (0, 1, ...), labels below");
  t.set_comment("case", "0 iso_1e-3 (pure isotropic), 1 iso_1e-3_dev_1e-5, 2 iso_1e-4_dev_1e-7, 3 iso_1e-3_dev_1e-3 (fade-cost)");
  t.set_comment("integrator", "0 implicit, 1 explicit (stol), 2 forward Euler; iterations = Newton iterations or substeps");
  t.set_comment("cpu_us", "thread CPU per call (consistent tangent), median over the repeats of the build");
  t.set_comment("error_pct", "against msbdf at 1e-11 (first repeat)");
  for (std::size_t b = 0; b < builds.size(); ++b) {
    t.set_comment("build_" + std::to_string(b), builds[b].label);
    for (std::size_t k = 0; k < builds[b].sources.size(); ++k)
      t.set_comment("build_" + std::to_string(b) + "_run_" + std::to_string(k), builds[b].sources[k]);
  }
  for (std::size_t b = 0; b < builds.size(); ++b) {
    const CsvTable& first = builds[b].tables.front();
    for (std::size_t i = 0; i < first.n_rows(); ++i) {
      const auto key = [&](const CsvTable& x, std::size_t r) {
        return std::make_tuple(x.at(r, "eta_fade"), x.at(r, "case"), x.at(r, "integrator"), x.at(r, "stol"));
      };
      std::vector<double> cpu;
      for (std::size_t k = 0; k < builds[b].tables.size(); ++k) {
        const CsvTable& x = builds[b].tables[k];
        bool found = false;
        for (std::size_t r = 0; r < x.n_rows() && !found; ++r)
          if (key(x, r) == key(first, i)) {
            found = true;
            if (x.at(r, "iterations") != first.at(i, "iterations"))
              std::cerr << "warning: " << builds[b].label << " repeat " << k << ": " << x.at(r, "iterations")
                        << " iterations against " << first.at(i, "iterations") << " (eta_fade " << first.at(i, "eta_fade")
                        << ", case " << first.at(i, "case") << ")\n";
            cpu.push_back(x.at(r, "cpu_us"));
          }
      }
      std::vector<double> sorted = cpu;
      std::sort(sorted.begin(), sorted.end());
      const std::size_t n = sorted.size();
      const double med = n % 2 ? sorted[n / 2] : 0.5 * (sorted[n / 2 - 1] + sorted[n / 2]);
      t.add_row({static_cast<double>(b), first.at(i, "eta_fade"), first.at(i, "case"), first.at(i, "integrator"),
                 first.at(i, "stol"), first.at(i, "iterations"), med, sorted.front(), sorted.back(),
                 static_cast<double>(n), first.at(i, "error_pct"), first.at(i, "q_over_p_end")});
    }
  }
  fs::create_directories(out);
  const fs::path csv = out / (name + ".csv");
  t.write(csv);
  Figure fig;
  fig.title = "explicit substepping at the vertex q = 0 against {/Symbol h}_{fade}, by build (NC isotropic state, p = 50 kPa)";
  fig.rows = 2;
  fig.cols = 2;
  fig.width_px = 1500;
  fig.height_px = 1300;
  const char* case_names[] = {"iso 1e-3", "iso 1e-3 dev 1e-5", "iso 1e-4 dev 1e-7", "iso 1e-3 dev 1e-3"};
  const char* colours[] = {"#1f77b4", "#2ca02c", "#9467bd", "#d62728"};
  for (const auto& [stol, stol_name] : std::vector<std::pair<double, std::string>>{{1e-4, "1e-4"}, {1e-6, "1e-6"}}) {
    for (const bool cpu_panel : {false, true}) {
      PlotPanel p;
      p.title = "STOL " + stol_name + (cpu_panel ? ": CPU per call (consistent tangent; curves as on the left)" : ": substeps per call");
      p.xlabel = "{/Symbol h}_{fade}";
      p.ylabel = cpu_panel ? "CPU per call [{/Symbol m}s]" : "substeps";
      p.logx = p.logy = true;
      // colour = case, dash and symbol = build; the legend under the left panels only
      // (one column per build), at a fixed graph position inside a fixed bottom margin
      p.commands = {"set format x '10^{%L}'", "set format y '10^{%L}'", "set bmargin 9",
                    cpu_panel ? "set key off"
                              : "set key at graph 0.5, graph -0.17 center top box opaque font ',9' maxrows 4"};
      const std::string stol_sel = "column('integrator') == 1 && abs(column('stol') / " + stol_name + " - 1) < 0.01";
      const auto style = [](std::size_t b) {
        return "dt " + std::to_string(1 + b % 4) + " pt " + std::to_string(4 + 2 * static_cast<int>(b % 4));
      };
      for (std::size_t b = 0; b < builds.size(); ++b)
        for (int c = 0; c < 4; ++c) {
          const std::string sel = "column('build') == " + std::to_string(b) + " && column('case') == " + std::to_string(c) +
                                  " && " + stol_sel;
          p.series.push_back({csv, "eta_fade", "(" + sel + " ? column('" + (cpu_panel ? "cpu_us" : "iterations") + "') : 1/0)",
                              "", "linespoints", std::string("lc rgb '") + colours[c] + "' " + style(b)});
        }
      // legend: one entry per case (colour) and one per build (dash and symbol), drawn from no points
      for (int c = 0; c < 4; ++c)
        p.series.push_back({csv, "eta_fade", "(1/0)", std::string("case ") + case_names[c], "lines",
                            std::string("lw 2 lc rgb '") + colours[c] + "'"});
      for (std::size_t b = 0; b < builds.size(); ++b)
        p.series.push_back({csv, "eta_fade", "(1/0)", builds[b].label, "linespoints", "lc rgb 'black' " + style(b)});
      fig.panels.push_back(p);
    }
  }
  render_or_warn(fig, out / (name + ".png"));
  return 0;
}

// FE scenes (fe_demo, microplast-fe-biaxial: the element scene or the meshed
// specimen) against load-step size per integrator; the error of the final
// curve against a converged reference run (implicit, many steps).
struct FeStudy {
  std::string program = "build/fe/fe_demo/microplast-fe-biaxial";
  fs::path prm;                         ///< parameter file (default fe_demo/parameters.prm)
  std::string scene = "element";        ///< element | specimen
  std::vector<int> steps = {10, 20, 50, 100};
  std::vector<double> stols = {1e-4};   ///< explicit substepping tolerances
  /// implicit runs with the step error control (PROPS(P+7) = each tolerance; integrator code 3 in
  /// the CSV, the tolerance in its stol column, as in the work-precision charts): fe_demo's load
  /// stepping then cuts and grows its increments on the UMAT's PNEWDT
  std::vector<double> step_error_tolerances;
  bool forward_euler = true;
  int reference_steps = 400;
  int timeout_s = 300;                  ///< per run (forward Euler can stall)
  double eta_fade = 0.0;                ///< > 0: override the calibration's eta_fade
  std::string umat;                     ///< UMAT library to load (default: the one fe_demo was built with)
  std::string mesh;                     ///< "NXxNY": cells of the specimen (default: the prm's)
  bool explicit_residual_stol = true;   ///< explicit runs: fe_demo's Newton/Residual tolerance = STOL
  bool explicit_runs = true;
  /// "Section/Entry=value" overrides passed to fe_demo as --set only in the
  /// explicit-substepping and forward-Euler runs (never in the implicit runs
  /// or the implicit reference), e.g. "Newton/Tangent=perturbation".
  std::vector<std::string> explicit_sets;
  /// "Section/Entry=value" overrides passed to every run, the reference included, after the study's
  /// own settings and before explicit_sets (e.g. "Newton/Line search steps=8": the meshed specimen with
  /// the step error control needs the line search, docs/accuracy.md)
  std::vector<std::string> sets;
};

// Checks one --explicit-set or --set argument: "Section/Entry=value" with a
// non-empty entry path and no single quote (the fe_demo command line quotes
// each --set in single quotes).
void check_set_argument(const std::string& option, const std::string& s) {
  const auto eq = s.find('=');
  if (eq == std::string::npos || eq == 0)
    throw InputError("command line", option,
                     "'" + s + "' is not \"Section/Entry=value\" (e.g. \"Newton/Tangent=perturbation\")");
  if (s.find('\'') != std::string::npos)
    throw InputError("command line", option, "'" + s + "' contains a single quote, which fe_demo's command line cannot carry");
}

// FE study integrator codes with a tolerance of their own in the CSV's `stol` column: 1 explicit
// substepping (STOL), 3 implicit with the step error control (its tolerance); 0 and 2 have none.
bool fe_code_has_tolerance(int code) { return code == 1 || code == 3; }

// A tolerance as the FE study prints it in run folders and legend labels (one digit, "1e-03"); two
// tolerances of one list must print differently (checked on the command line).
std::string fe_tolerance_tag(double tol) {
  char b[32];
  std::snprintf(b, sizeof b, "%.0e", tol);
  return b;
}

// "a; b; c"
std::string joined(const std::vector<std::string>& items) {
  std::string s;
  for (const auto& i : items) s += (s.empty() ? "" : "; ") + i;
  return s;
}

// The fe_<scene>_steps chart from its CSV: Newton iterations, cuts, wall time and the error from
// the start of shearing against the number of shear steps, one series per (integrator, stol) in
// the order of the rows. Used by `fe` and by `replot` (which reads reference_steps from the CSV's
// '# reference:' comment).
void plot_fe_steps_chart(const CsvTable& t, const fs::path& csv, const std::string& scene, int reference_steps,
                         const fs::path& png) {
  // the settings in the order of the rows (the stol column is 0 for codes without a tolerance), and
  // whether any run of each completed
  std::vector<std::pair<int, double>> settings;
  std::vector<bool> any_completed;
  for (std::size_t i = 0; i < t.n_rows(); ++i) {
    const std::pair<int, double> key{static_cast<int>(t.at(i, "integrator")), t.at(i, "stol")};
    auto at = std::find(settings.begin(), settings.end(), key);
    if (at == settings.end()) {
      settings.push_back(key);
      any_completed.push_back(false);
      at = settings.end() - 1;
    }
    if (t.at(i, "completed") == 1) any_completed[at - settings.begin()] = true;
  }
  Figure fig;
  // no '_' in titles: gnuplot's enhanced text reads it as a subscript (fe_demo -> fe_{d}emo)
  fig.title = "FE " + scene + " scene (microplast-fe-biaxial): cost and error against the number of shear steps";
  fig.rows = 2;
  fig.cols = 2;
  fig.width_px = 1300;
  fig.height_px = 900;
  // (the error panel's axis label is shorter than its title: the whole title did not fit the
  // panel's height and was cut at the left edge)
  for (const auto& [col, label, axis, logy] : std::vector<std::tuple<std::string, std::string, std::string, bool>>{
           {"newton_iterations", "global Newton iterations (total)", "global Newton iterations (total)", true},
           {"step_cuts", "step cuts (total)", "step cuts (total)", false},
           {"seconds", "wall time of the steps [s]", "wall time of the steps [s]", true},
           {"error_max_shear", "max error of sigma_1/sigma_3 vs the reference (from the start of shearing)",
            "max error of sigma_1/sigma_3", true}}) {
    PlotPanel p;
    p.title = label;
    p.xlabel = "shear steps to the final axial strain";
    p.ylabel = axis;
    p.logx = true;
    p.logy = logy;
    // The legend (one line per series) in the top right, above the data. Its box takes about
    // 0.05 of the plot's height per line (font 9 in a 900-pixel figure of 2 x 2 panels), so the
    // y range is extended until that top fraction f is free of data: on a log axis by
    // f / (1 - f) of the decades the data span from the decade below their smallest value (where
    // gnuplot's autoscale puts the bottom), on a linear one by f / (1 - f) of the span from 0.
    // Until session 32 the top was 30 x / 2.2 x the largest value, and on the meshed specimen the
    // legend hid explicit STOL 1e-6's wall times (40-300 s) in the wall-time panel.
    double ymax = 0, ymin = std::numeric_limits<double>::infinity();
    const bool error_panel = col.rfind("error", 0) == 0;
    for (std::size_t i = 0; i < t.n_rows(); ++i)
      if (t.at(i, "completed") == 1 &&
          !(error_panel && t.at(i, "integrator") == 0 && t.at(i, "steps") == reference_steps)) {  // (not drawn)
        const double v = error_panel ? std::max(t.at(i, col), 1e-12) : t.at(i, col);
        ymax = std::max(ymax, v);
        if (v > 0) ymin = std::min(ymin, v);
      }
    if (ymax > 0) {
      const double f = std::min(0.6, 0.05 * static_cast<double>(settings.size()) + 0.04), grow = f / (1 - f);
      const double top = logy ? ymax * std::pow(10.0, grow * (std::log10(ymax) - std::floor(std::log10(ymin))))
                              : ymax * (1 + grow);
      char range[96];
      std::snprintf(range, sizeof range, "set yrange [*:%g]", top);
      p.commands = {range, "set key top right font ',9'"};
    }
    for (std::size_t k = 0; k < settings.size(); ++k) {
      const auto [integrator, stol] = settings[k];
      char sel[200];
      std::snprintf(sel, sizeof sel, "column('integrator') == %d && abs(column('stol') - %g) <= 1e-3 * %g && column('completed') == 1",
                    integrator, stol, stol);
      const std::string lab = integrator == 0   ? std::string("implicit")
                              : integrator == 1 ? "explicit STOL " + fe_tolerance_tag(stol)
                              : integrator == 3 ? "implicit, step error tol " + fe_tolerance_tag(stol)
                                                : std::string("forward Euler + drift correction");
      const std::string label = any_completed[k] ? lab : lab + " (no run completed)";
      // error panel: the reference run itself (implicit at the reference's step count) has
      // error 0 by construction; leave it out instead of drawing it at the 1e-12 floor
      std::string cond = sel;
      if (col.rfind("error", 0) == 0 && integrator == 0)
        cond += " && column('steps') != " + std::to_string(reference_steps);
      p.series.push_back({csv, "steps",
                          "(" + cond + " ? (column('" + col + "') < 1e-12 ? 1e-12 : column('" + col + "')) : 1/0)",
                          label, "linespoints", ""});
    }
    fig.panels.push_back(p);
  }
  render_or_warn(fig, png);
}

int run_fe(const FeStudy& st, const fs::path& out) {
  fs::create_directories(out);
  const fs::path prm = st.prm.empty() ? fs::path(MICROPLAST_SOURCE_DIR) / "fe_demo" / "parameters.prm" : st.prm;
  // PROPS: the paper calibration (material/data/paper_calibration.json) in
  // the model's parameter-table order, then integrator, yield tolerance,
  // STOL, max iterations, OCR, e0.
  const PaperModel pm = paper_model("microstructural");
  // Every parameter of the model's table (the file's value, else the table
  // default, e.g. eta_fade), so PROPS match the UMAT of the same tree.
  ParameterSet values = pm.model->parameters();
  for (const auto& [key, v] : pm.spec.parameters) values[key] = v;
  if (st.eta_fade > 0) values["eta_fade"] = st.eta_fade;
  std::string props;
  for (const auto& v : pm.model->parameter_table()) {
    char b[64];
    std::snprintf(b, sizeof b, "%s%.17g", props.empty() ? "" : ", ", values.at(std::string(v.name)));
    props += b;
  }
  const std::string stem = "fe_" + st.scene + "_steps";
  std::string mesh_args;
  if (!st.mesh.empty()) {
    const auto x = st.mesh.find('x');
    if (x == std::string::npos) throw InputError("command line", "--mesh", "'" + st.mesh + "' is not NXxNY (e.g. 8x12)");
    mesh_args = " --set 'Geometry/Cells in x=" + st.mesh.substr(0, x) + "' --set 'Geometry/Cells in y=" +
                st.mesh.substr(x + 1) + "'";
  }
  // integrator: PROPS code 0/1/2, or 3 = implicit (code 0) with PROPS(P+7) = step_error_tolerance
  auto run = [&](int integrator, double stol, int steps, const fs::path& dir) {
    char tail[160];
    if (integrator == 3)
      std::snprintf(tail, sizeof tail, ", 0, 1e-10, 1e-4, 50, 1, 0.2685, %.17g", stol);
    else
      std::snprintf(tail, sizeof tail, ", %d, 1e-10, %g, 50, 1, 0.2685", integrator, stol);
    // Explicit substepping: its stress is not a smooth function of the
    // increment (the substep count jumps), so the global residual cannot
    // fall below ~STOL (relative to p0 W); fe_demo's default 1e-10 makes
    // Newton fail and cut without end. As at the material point
    // (work_precision: host tolerance STOL), the FE tolerance is STOL.
    char newton[96] = "";
    if (integrator == 1 && st.explicit_residual_stol)
      std::snprintf(newton, sizeof newton, " --set 'Newton/Residual tolerance=%g'", std::min(std::max(stol, 1e-10), 5e-3));
    // The user's overrides come last, every run's then the explicit-only ones, so they win over
    // the study's own settings above (fe_demo applies --set in order).
    std::string explicit_sets;
    for (const auto& s : st.sets) explicit_sets += " --set '" + s + "'";
    if (integrator == 1 || integrator == 2)
      for (const auto& s : st.explicit_sets) explicit_sets += " --set '" + s + "'";
    const std::string cmd = "timeout " + std::to_string(st.timeout_s) + " stdbuf -oL '" + st.program + "' '" + prm.string() +
                            "' --set 'Scene/Scene=" + st.scene + "' --set 'Output/PNG=false'" +
                            " --set 'Output/VTU every=0' --set 'Refinement/Cycles=0'" +
                            // full Newton steps, as the committed fe_*_steps charts were made (parameters.prm
                            // takes a line search since session 28: docs/fe_demo.md, "Line search")
                            " --set 'Newton/Line search steps=0' --set 'Loading/Shear steps=" +
                            std::to_string(steps) + "' --set 'Scene/Output directory=" + dir.string() +
                            "'" + (st.umat.empty() ? std::string() : " --set 'Material/UMAT library=" + st.umat + "'") +
                            mesh_args + newton + " --set 'Material/Properties=" + props + tail + "' --set 'Material/State variables=" +
                            std::to_string(pm.model->state_table().size() + 3) + "'" + explicit_sets + " > '" + (dir.string() + ".log") + "' 2>&1";
    fs::create_directories(dir);
    return std::system(cmd.c_str()) == 0;
  };
  // eps_1 at the start of shearing: the last row before the first stage-2 row.
  auto shear_start = [](const CsvTable& c) {
    for (std::size_t i = 1; i < c.n_rows(); ++i)
      if (c.at(i, "stage") == 2) return c.at(i - 1, "eps_1");
    return c.n_rows() ? c.at(0, "eps_1") : 0.0;
  };
  auto ratio_at = [](const CsvTable& c, double eps) {
    double best = c.at(c.n_rows() - 1, "stress_ratio");
    for (std::size_t i = 1; i < c.n_rows(); ++i) {
      const double e0 = c.at(i - 1, "eps_1"), e1 = c.at(i, "eps_1");
      if (c.at(i, "stage") == 2 && e0 <= eps && eps <= e1 && e1 > e0) {
        const double s = (eps - e0) / (e1 - e0);
        best = (1 - s) * c.at(i - 1, "stress_ratio") + s * c.at(i, "stress_ratio");
      }
    }
    return best;
  };
  Clock clock;
  const fs::path ref_dir = out / "fe_runs" / (st.scene + "_reference_implicit_" + std::to_string(st.reference_steps));
  if (!run(0, 1e-6, st.reference_steps, ref_dir))
    throw std::runtime_error("FE reference run failed: see " + ref_dir.string() + ".log");
  const CsvTable ref = CsvTable::read(ref_dir / "curve.csv");
  std::cerr << "reference (" << st.reference_steps << " implicit steps) done in " << static_cast<int>(clock.seconds()) << " s\n";
  const double ref_shear_start = shear_start(ref);
  CsvTable t({"integrator", "stol", "steps", "completed", "newton_iterations", "step_cuts", "seconds", "final_ratio",
              "error_final", "error_max", "error_final_shear", "error_max_shear"});
  t.set_comment("error_max_shear", "as error_max / error_final, with eps_1 counted from the start of shearing in the run and in the reference (an isotropic stage that ends at another eps_1 would otherwise read as an error of d(ratio)/d eps_1 times that offset)");
  t.set_comment("scene", "fe_demo " + st.scene + " scene (" + prm.string() + (st.mesh.empty() ? "" : ", mesh " + st.mesh) +
                             "), constant p, microstructural, material/data/paper_calibration.json, eta_fade " +
                             std::to_string(values.at("eta_fade")));
  t.set_comment("newton", st.explicit_residual_stol ? "explicit runs: Newton/Residual tolerance = STOL (the explicit stress is not smooth in the increment); implicit and forward Euler: the parameter file's"
                                                    : "the parameter file's residual tolerance for every run");
  if (!st.explicit_sets.empty()) t.set_comment("explicit_set", "explicit and forward Euler runs only: " + joined(st.explicit_sets));
  if (!st.sets.empty()) t.set_comment("set", "every run, the reference included: " + joined(st.sets));
  t.set_comment("programs", st.program + (st.umat.empty() ? std::string(" (its own UMAT)") : ", UMAT " + st.umat));
  t.set_comment("integrator", "PROPS integrator code: 0 implicit, 1 explicit substepping (stol = STOL), 2 forward Euler, "
                              "3 = implicit with the step error control (PROPS(P+7) = stol), fe_demo cutting on its PNEWDT");
  t.set_comment("reference", "implicit, " + std::to_string(st.reference_steps) +
                                 " shear steps; error = |ratio - ratio_ref| / ratio_ref of sigma_1/sigma_3");
  t.set_comment("build", std::string("microplast ") + version_string() + " (git describe at configure time), fe_demo: see its logs in fe_runs/");
  t.set_comment("seconds", "sum of the per-step wall times of fe_demo's timing.csv (machine shared, noisy)");
  std::vector<std::pair<int, double>> settings = {{0, 0.0}};
  if (st.explicit_runs)
    for (double s : st.stols) settings.emplace_back(1, s);
  if (st.forward_euler) settings.emplace_back(2, 0.0);
  for (double tol : st.step_error_tolerances) settings.emplace_back(3, tol);
  const int total = static_cast<int>(settings.size() * st.steps.size());
  int done = 0;
  for (const auto& [integrator, stol_] : settings) {
    const double stol = fe_code_has_tolerance(integrator) ? stol_ : 1e-4;  // codes 0 and 2: PROPS STOL 1e-4
    for (int steps : st.steps) {
      char name[96];
      std::snprintf(name, sizeof name, "%s_int%d_stol%s_steps%d", st.scene.c_str(), integrator,
                    fe_tolerance_tag(stol).c_str(), steps);
      const fs::path dir = out / "fe_runs" / name;
      const bool ok = run(integrator, stol, steps, dir) && fs::exists(dir / "curve.csv");
      double its = 0, cuts = 0, secs = 0, fin = 0, emax = 1, efin = 1, emax_s = 1, efin_s = 1;
      if (ok) {
        const CsvTable c = CsvTable::read(dir / "curve.csv");
        for (std::size_t i = 0; i < c.n_rows(); ++i) {
          its += c.at(i, "newton_iterations");
          cuts += c.at(i, "step_cuts");
        }
        const CsvTable tm = CsvTable::read(dir / "timing.csv");
        for (std::size_t i = 0; i < tm.n_rows(); ++i) secs += tm.at(i, "step_seconds");
        fin = c.at(c.n_rows() - 1, "stress_ratio");
        const double r_end = ratio_at(ref, c.at(c.n_rows() - 1, "eps_1"));
        efin = std::abs(fin - r_end) / r_end;
        emax = 0;
        emax_s = 0;
        const double shift = ref_shear_start - shear_start(c);
        const double r_end_s = ratio_at(ref, c.at(c.n_rows() - 1, "eps_1") + shift);
        efin_s = std::abs(fin - r_end_s) / r_end_s;
        for (std::size_t i = 0; i < c.n_rows(); ++i)
          if (c.at(i, "stage") == 2) {
            const double r = ratio_at(ref, c.at(i, "eps_1"));
            emax = std::max(emax, std::abs(c.at(i, "stress_ratio") - r) / r);
            const double rs = ratio_at(ref, c.at(i, "eps_1") + shift);
            emax_s = std::max(emax_s, std::abs(c.at(i, "stress_ratio") - rs) / rs);
          }
      }
      t.add_row({static_cast<double>(integrator), fe_code_has_tolerance(integrator) ? stol : 0.0, static_cast<double>(steps),
                 ok ? 1.0 : 0.0, its, cuts, secs, fin, efin, emax, efin_s, emax_s});
      progress(clock, ++done, total, std::string("FE ") + name + (ok ? "" : " (did not complete)"));
    }
  }
  const fs::path csv = out / (stem + ".csv");
  t.write(csv);
  plot_fe_steps_chart(t, csv, st.scene, st.reference_steps, out / (stem + ".png"));
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"microplast-accuracy: work-precision diagrams, iso-error and failure maps (issue 7)"};
  std::string out = "docs/accuracy";
  bool quick = false;
  app.add_option("--out", out, "output folder for CSV + PNG")->check(microplast::output_folder_problem);
  app.add_flag("--quick", quick, "small grids and few step sizes (tests, run.sh)");
  app.require_subcommand(1);
  app.fallthrough();
  auto* mp = app.add_subcommand("material-point", "work-precision, iso-error and failure maps, eq. (10) chart");
  auto* all = app.add_subcommand("all", "every chart this build can make");
  Selection sel;
  sel.parameters = paper_calibration_file();
  mp->add_option("--model", sel.model, "only this model (microstructural or mcc)");
  mp->add_option("--paths", sel.paths, "work-precision paths (isotropic constant_p constant_sigma3 cyclic)");
  mp->add_option("--only", sel.only, "only one part: wp (work-precision), maps (iso-error/failure), eq10");
  mp->add_option("--parameters", sel.parameters, "calibration file (default material/data/paper_calibration.json)");
  mp->add_option("--tag", sel.tag, "suffix of the work-precision file names (e.g. _dem)");
  mp->add_option("--map-tag", sel.map_tag, "suffix of the map file names");
  mp->add_option("--map-normal", sel.map_normal, "map grid points along the normal (default 11, quick 6)");
  mp->add_option("--map-tangent", sel.map_tangent, "map grid points along the tangent (default 21, quick 11)");
  mp->add_option("--map-reference-steps", sel.map_reference_steps, "GSL step budget per map point (default 200000); a point beyond it has no reference (reference_ok = 0)");
  mp->add_flag("!--no-map-reference", sel.map_reference, "failure maps only: outcomes, status, iterations; no GSL reference, no iso-error");
  mp->add_option("--max-replays", sel.max_replays, "error_integrator: replayed sub-increments per run (default 200)");
  auto* probe = app.add_subcommand("probe", "one model, path, integrator and step count against the reference");
  std::string probe_model = "microstructural", probe_path = "constant_p", probe_csv = "probe.csv";
  int probe_integrator = 0, probe_steps = 100;
  double probe_stol = 1e-6;
  probe->add_option("--model", probe_model, "microstructural or mcc");
  probe->add_option("--path", probe_path, "isotropic, constant_p, constant_sigma3, cyclic");
  probe->add_option("--integrator", probe_integrator, "0 implicit, 1 explicit substepping, 2 forward Euler");
  probe->add_option("--stol", probe_stol, "STOL of the explicit integrator");
  probe->add_option("--steps", probe_steps, "load steps per segment");
  probe->add_option("--csv", probe_csv, "record of the run against the reference")
      ->check(microplast::output_file_problem);
  int probe_flow = -1;
  probe->add_option("--flow-rule", probe_flow, "microstructural flow rule: 0 associated, 1 stress-dilatancy (default: the file's)");
  auto* replot = app.add_subcommand("replot", "redraw the PNG of work-precision CSVs (wp_<model>_<path>[tag].csv) and FE charts (fe_<scene>_steps.csv)");
  std::vector<std::string> replot_files;
  replot->add_option("files", replot_files, "work-precision CSV files (wp_*.csv) and FE charts (fe_<scene>_steps.csv)")->required();
  auto* fe = app.add_subcommand("fe", "FE scene (element or meshed specimen): Newton iterations, cuts, time and error vs load steps");
  FeStudy fe_study;
  fe->add_option("--program", fe_study.program, "microplast-fe-biaxial to run");
  fe->add_option("--prm", fe_study.prm, "fe_demo parameter file (default fe_demo/parameters.prm)");
  fe->add_option("--scene", fe_study.scene, "element or specimen");
  fe->add_option("--steps", fe_study.steps, "shear step counts");
  fe->add_option("--stols", fe_study.stols, "STOLs of the explicit runs");
  fe->add_option("--step-error-tolerances", fe_study.step_error_tolerances,
                 "implicit runs with the step error control at these tolerances (PROPS(P+7), (0, 1]; CSV integrator 3)");
  fe->add_option("--reference-steps", fe_study.reference_steps, "shear steps of the implicit reference run");
  fe->add_option("--timeout", fe_study.timeout_s, "seconds per run (a stalled run counts as not completed)");
  fe->add_option("--eta-fade", fe_study.eta_fade, "override eta_fade of the microstructural calibration (PROPS)");
  fe->add_option("--umat", fe_study.umat, "UMAT library for fe_demo (Material/UMAT library; default: fe_demo's own)");
  fe->add_option("--mesh", fe_study.mesh, "specimen cells NXxNY (default: the parameter file's)");
  bool fe_strict = false, fe_no_explicit = false;
  fe->add_flag("--no-explicit", fe_no_explicit, "skip explicit substepping");
  fe->add_flag("--explicit-strict-residual", fe_strict, "explicit runs keep the parameter file's residual tolerance (default: STOL)");
  bool fe_no_forward = false;
  fe->add_flag("--no-forward-euler", fe_no_forward, "skip forward Euler");
  fe->add_option("--explicit-set", fe_study.explicit_sets,
                 "\"Section/Entry=value\" passed to fe_demo as --set in the explicit and forward-Euler runs only "
                 "(not the implicit runs or the reference), after the study's own settings; repeatable, "
                 "e.g. --explicit-set \"Newton/Tangent=perturbation\"")
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  fe->add_option("--set", fe_study.sets,
                 "\"Section/Entry=value\" passed to fe_demo as --set in every run, the reference included, after the "
                 "study's own settings and before --explicit-set; repeatable, e.g. --set \"Newton/Line search steps=8\"")
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  auto* refcheck = app.add_subcommand("reference-check", "rk8pd against the stiff msbdf reference on every map increment");
  std::string rc_model = "microstructural";
  fs::path rc_parameters = paper_calibration_file();
  int rc_normal = 11, rc_tangent = 21;
  long rc_rk8pd = 20000, rc_msbdf = 200000;
  refcheck->add_option("--model", rc_model, "microstructural or mcc");
  refcheck->add_option("--parameters", rc_parameters, "calibration file");
  refcheck->add_option("--map-normal", rc_normal, "grid points along the normal");
  refcheck->add_option("--map-tangent", rc_tangent, "grid points along the tangent");
  refcheck->add_option("--rk8pd-steps", rc_rk8pd, "rk8pd step budget per point");
  refcheck->add_option("--msbdf-steps", rc_msbdf, "msbdf step budget per point");
  auto* fade = app.add_subcommand("fade-cost", "explicit and reference cost at the q = 0 vertex against eta_fade");
  std::vector<double> fade_values = {1e-6, 3e-6, 1e-5, 3e-5, 1e-4, 3e-4, 1e-3, 3e-3, 1e-2};
  fs::path fade_parameters = paper_calibration_file();
  fade->add_option("--eta-fade", fade_values, "eta_fade values");
  fade->add_option("--parameters", fade_parameters, "calibration file");
  auto* fade_cmp = app.add_subcommand("fade-compare", "fade-cost CSVs of several builds side by side (substeps and CPU per call)");
  std::vector<std::string> fade_runs;
  std::string fade_cmp_name = "fade_cost_builds";
  fade_cmp->add_option("--run", fade_runs, "LABEL=PATH (split at the last =): a fade-cost folder or its fade_vertex_cost.csv; the same label again is a repeat (CPU median)")
      ->required()
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  fade_cmp->add_option("--name", fade_cmp_name, "file stem of the chart (default fade_cost_builds)");
  try {
    refuse_empty_arguments<CLI::ValidationError>(argc, argv);
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return command_line_exit_code(app, e);
  }
  try {
    if (fade->parsed()) return run_fade_cost(out, fade_parameters, fade_values);
    if (fade_cmp->parsed()) return run_fade_compare(out, fade_runs, fade_cmp_name);
    if (refcheck->parsed())
      return run_reference_check(out, rc_model, rc_parameters, rc_normal, rc_tangent, rc_rk8pd, rc_msbdf);
    if (probe->parsed())
      return run_probe(probe_model, probe_path, probe_integrator, probe_stol, probe_steps, probe_csv, probe_flow);
    if (replot->parsed()) {
      for (const auto& f : replot_files) {
        const fs::path csv(f);
        std::string stem = csv.stem().string();  // wp_<model>_<path>, or fe_<scene>_steps
        const std::string fe_suffix = "_steps";
        if (stem.rfind("fe_", 0) == 0 && stem.size() > 3 + fe_suffix.size() &&
            stem.compare(stem.size() - fe_suffix.size(), fe_suffix.size(), fe_suffix) == 0) {
          const CsvTable t = CsvTable::read(csv);
          const auto ref = t.comments().find("reference");
          const std::string prefix = "implicit, ";
          if (ref == t.comments().end() || ref->second.rfind(prefix, 0) != 0)
            throw InputError(csv.string(), "# reference", "missing, or not \"implicit, N shear steps; ...\"");
          char* end = nullptr;
          const long reference_steps = std::strtol(ref->second.c_str() + prefix.size(), &end, 10);
          if (end == ref->second.c_str() + prefix.size() || reference_steps < 1)
            throw InputError(csv.string(), "# reference", "'" + ref->second + "' does not start with \"implicit, N\"");
          plot_fe_steps_chart(t, csv, stem.substr(3, stem.size() - 3 - fe_suffix.size()), static_cast<int>(reference_steps),
                              fs::path(csv).replace_extension(".png"));
          continue;
        }
        if (stem.rfind("wp_", 0) == 0) stem = stem.substr(3);
        const auto cut = stem.find('_');
        const std::string title = cut == std::string::npos
                                      ? "work-precision, " + stem
                                      : "work-precision, " + stem.substr(0, cut) + ", " + stem.substr(cut + 1);
        plot_work_precision_chart(CsvTable::read(csv), csv, title);
      }
      return 0;
    }
    if (fe->parsed()) {
      fe_study.forward_euler = !fe_no_forward;
      fe_study.explicit_residual_stol = !fe_strict;
      fe_study.explicit_runs = !fe_no_explicit;
      for (const auto& s : fe_study.explicit_sets) check_set_argument("--explicit-set", s);
      for (const auto& s : fe_study.sets) check_set_argument("--set", s);
      if (fe_study.scene != "element" && fe_study.scene != "specimen")
        throw InputError("command line", "--scene", "'" + fe_study.scene + "' is not one of element, specimen");
      for (double tol : fe_study.step_error_tolerances)
        if (!(tol > 0 && tol <= 1)) {
          char b[64];
          std::snprintf(b, sizeof b, "%g", tol);
          throw InputError("command line", "--step-error-tolerances", std::string(b) + " is outside (0, 1]");
        }
      // the runs' folders and legend labels print a tolerance with one digit (%.0e): two that print
      // alike would share a folder (one run's files overwritten) and a label
      for (const auto* list : {&fe_study.stols, &fe_study.step_error_tolerances}) {
        std::set<std::string> printed;
        for (double tol : *list)
          if (!printed.insert(fe_tolerance_tag(tol)).second)
            throw InputError("command line", list == &fe_study.stols ? "--stols" : "--step-error-tolerances",
                             "two values print as " + fe_tolerance_tag(tol) + " (one digit): give distinct ones");
      }
      return run_fe(fe_study, out);
    }
    if (mp->parsed() || all->parsed()) return run_material_point(out, quick, sel);
  } catch (const InputError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
