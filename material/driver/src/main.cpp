// microplast-point: material-point driver (docs/driver.md).
//
//   microplast-point preset drained_triaxial --parameters material/data/mcc_example.json --out mcc.csv
//   microplast-point run --path my_path.json --parameters calib.json --model microstructural --out a.csv
//   microplast-point compare --calibration calib.json --dem shear_p50.csv --out-dir results/compare
//   microplast-point list
#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <algorithm>
#include <iostream>
#include <map>
#include <optional>
#include <sstream>
#include <string_view>
#include <utility>
#include <vector>

#include <microplast/driver/point_driver.hpp>
#include <microplast/flow/critical_state_warning.hpp>
#include <microplast/io/parameter_file.hpp>
#include <microplast/models/tables.hpp>
#include <microplast/support/atomic_file.hpp>
#include <microplast/support/csv.hpp>
#include <microplast/support/error.hpp>
#include <microplast/support/format.hpp>
#include <microplast/support/plot.hpp>

namespace fs = std::filesystem;
using namespace microplast;
using namespace microplast::driver;

namespace {

// The overrides are optional: "not given" is no value (until session 31 it was 0, so that
// `--p0 0`, `--e0 0`, `--tolerance 0` or `--max-iterations 0` were silently the file's values).
struct Common {
  std::string parameters, model, integrator, out = "microplast_point.csv";
  std::optional<double> tolerance, yield_tolerance, step_error_tolerance, p0, ocr, e0;
  std::optional<int> max_iterations;
  bool no_png = false, quiet = false;
};

// compare runs the models of its --models list, so it has no --model (with_model = false).
void add_common(CLI::App* app, Common& c, bool with_out = true, bool with_model = true) {
  app->add_option("--parameters,-f", c.parameters,
                  "calibration or model file (docs/parameter_files.md)")
      ->required()
      ->check(CLI::ExistingFile);
  if (with_model)
    app->add_option("--model,-m", c.model,
                    "microstructural | modified_cam_clay | original_cam_clay | linear_elastic "
                    "(default: the model file's model; microstructural for a calibration file)");
  app->add_option("--integrator", c.integrator,
                  "implicit | explicit | forward_euler (default: the file's integration.integrator, "
                  "implicit if it has none)");
  app->add_option("--tolerance", c.tolerance, "explicit substepping STOL, (0, 0.1) (default: file or 1e-4, IntegrationOptions)");
  app->add_option("--yield-tolerance", c.yield_tolerance, "|f| at convergence, (0, 0.01) (default 1e-10)");
  app->add_option("--step-error-tolerance", c.step_error_tolerance,
                  "implicit only: local error estimate per increment above which it is cut and retried "
                  "(default 0: off; docs/models/integrators.md, 'Step error control')");
  app->add_option("--max-iterations", c.max_iterations, "local Newton iterations, [1, 1000] (default 50)");
  app->add_option("--p0", c.p0, "initial isotropic mean stress, " + io::initial_mean_stress_range() +
                                    " and above the model's p_min (overrides the file's p0; the same range)");
  app->add_option("--ocr", c.ocr, "initial overconsolidation ratio p_x/p, [1, 1e6] (overrides the file)");
  app->add_option("--e0", c.e0, "initial void ratio, (0, 10] (overrides the file)");
  if (with_out)
    app->add_option("--out,-o", c.out, "CSV output (the PNG goes beside it)")
        ->capture_default_str()
        ->check(microplast::output_file_problem);
  app->add_flag("--no-png", c.no_png, "do not draw the PNG");
  app->add_flag("--quiet,-q", c.quiet, "no progress output");
}

// A command-line option outside its range: an InputError naming it (exit 2).
void require_option(bool ok, const char* option, const std::string& range) {
  if (!ok) throw InputError("command line", option, range);
}


/// A given option's value: finite and in its range, else exit 2 naming the option, the range and
/// the value (NaN fails every comparison, so each check is written as "ok" and negated).
void require_value(double v, bool in_range, const char* option, const std::string& range) {
  require_option(std::isfinite(v) && in_range, option, range + ", got " + format_exact(v));
}

/// --e0 and --ocr: the bounds of the file's reference_state / initial_state fields (one table,
/// models::reference_state_specs(), which both file readers use).
void require_reference_state(double v, std::string_view row, const char* option) {
  for (const models::ParameterSpec& s : models::reference_state_specs())
    if (s.info.name == row) {
      require_value(v, v >= s.info.lower && v <= s.info.upper, option,
                    "allowed range " + models::format_bounds(s) +
                        (s.info.unit == "1" ? std::string() : " " + std::string(s.info.unit)) +
                        " (as the file's " + std::string(row) + ")");
      return;
    }
  throw std::logic_error("models::reference_state_specs() has no row " + std::string(row));
}

/// Largest p0 the driver takes from the command line or a DEM median [Pa]: the files' bound,
/// io::max_initial_mean_stress (10 GPa; the one constant, which material/io's reader applies to a
/// file's p0). Until this bound was shared the files allowed (0, inf) and the driver's rank tests
/// judged rows of mixed scale: with mcc_example.json drained_triaxial stopped at p0 = 1e12
/// ("singular constraint Jacobian") and 1e13 and above were refused as "the six constraints are not
/// independent". The rank tests are scale-free now (point_driver.cpp, rows_independent): that file's
/// drained_triaxial and constant_p complete up to p0 = 1e100; the bound is set by the models (the
/// microstructural model of default_calibration.json fails its isotropic preset from p0 = 1e11;
/// parameter_file.hpp).
constexpr double kMaxP0 = io::max_initial_mean_stress;
const std::string kP0Range = "allowed range " + io::initial_mean_stress_range();

/// Every override the command line gives, checked before any file is read or written.
void check_overrides(const Common& c) {
  if (c.p0) require_value(*c.p0, *c.p0 > 0 && *c.p0 <= kMaxP0, "--p0", kP0Range + " (as the file's p0)");
  if (c.ocr) require_reference_state(*c.ocr, "ocr", "--ocr");
  if (c.e0) require_reference_state(*c.e0, "e0", "--e0");
  if (c.tolerance)
    require_value(*c.tolerance, *c.tolerance > 0 && *c.tolerance < 0.1, "--tolerance", "allowed range (0, 0.1)");
  if (c.yield_tolerance)
    require_value(*c.yield_tolerance, *c.yield_tolerance > 0 && *c.yield_tolerance < 1e-2, "--yield-tolerance",
                  "allowed range (0, 0.01)");
  if (c.step_error_tolerance)  // 0 = off, the default (the help says so)
    require_value(*c.step_error_tolerance, *c.step_error_tolerance >= 0 && *c.step_error_tolerance <= 1,
                  "--step-error-tolerance", "allowed range (0, 1], or 0 for off");
  if (c.max_iterations)
    require_option(*c.max_iterations >= 1 && *c.max_iterations <= 1000, "--max-iterations",
                   "allowed range [1, 1000] (as the file's max_iterations), got " + std::to_string(*c.max_iterations));
}
// --increments of preset and compare: the range of a path file's steps[].increments
void check_increments(int n) { require_option(n >= 1 && n <= 10000000, "--increments", "allowed range [1, 1e7]"); }

struct Material {
  io::MaterialSpec spec;
  std::unique_ptr<Model> model;
  DriverOptions options;
};

/// A warning (not an error: the docs state no bound) for a microstructural model with the
/// stress_dilatancy flow rule whose phi_cs is at or above the critical-state limit: sheared, it
/// contracts without end, and a constant-p path stops ("global Newton did not converge"). The text:
/// flow::critical_state_warning, shared with microplast-calibrate.
void warn_phi_cs_without_critical_state(const io::MaterialSpec& spec) {
  if (spec.model != "microstructural" || !spec.parameters.count("phi_cs_deg")) return;
  double flow_rule = 1.0;  // the table's default: stress_dilatancy
  for (const models::ParameterSpec& s : models::parameter_specs("microstructural"))
    if (s.info.name == "flow_rule") flow_rule = s.default_value;
  if (spec.parameters.count("flow_rule")) flow_rule = spec.parameters.at("flow_rule");
  if (flow_rule != io::option_code("flow_rule", "stress_dilatancy", spec.file, "flow_rule")) return;
  const std::string field = std::string(spec.kind == io::FileKind::calibration ? "microstructural" : "parameters") +
                            ".phi_cs_deg";
  const std::string w = flow::critical_state_warning(spec.file, field, spec.parameters.at("phi_cs_deg"));
  if (!w.empty()) std::fprintf(stderr, "warning: %s\n", w.c_str());
}

/// Where an overriding p0 came from, for the message when it is at or below the model's floor.
struct P0Source {
  std::string source = "command line", field = "--p0";
};

Material load(const Common& c, const std::string& model_override = {}, const P0Source& p0_source = {}) {
  check_overrides(c);
  Material m;
  m.spec = io::load_material(c.parameters, model_override.empty() ? c.model : model_override);
  warn_phi_cs_without_critical_state(m.spec);
  if (c.p0) {
    io::require_initial_mean_stress_above_floor(m.spec, *c.p0, p0_source.source, p0_source.field);
    m.spec.initial_mean_stress = *c.p0;
    m.spec.initial.stress << -*c.p0, -*c.p0, -*c.p0, 0, 0, 0;
  }
  if (!(m.spec.initial_mean_stress > 0))
    throw InputError(c.parameters, "initial_state.p0",
                     "missing: give the initial mean stress in the file or with --p0 (Pa, > 0)");
  if (c.ocr) m.spec.initial.overconsolidation_ratio = *c.ocr;
  if (c.e0) m.spec.initial.void_ratio = *c.e0;
  m.model = io::build_model(m.spec);
  m.options.integration = m.spec.integration;
  if (!c.integrator.empty())
    m.options.integration.integrator =
        io::integrator_from_string(c.integrator, "command line", "--integrator");
  if (c.tolerance) m.options.integration.substep_tolerance = *c.tolerance;
  if (c.yield_tolerance) m.options.integration.yield_tolerance = *c.yield_tolerance;
  if (c.step_error_tolerance && *c.step_error_tolerance > 0) {
    if (m.options.integration.integrator != IntegratorKind::implicit_backward_euler)
      throw InputError("command line", "--step-error-tolerance",
                       "applies to --integrator implicit only (explicit substepping controls its error by --tolerance)");
    m.options.integration.step_error_tolerance = *c.step_error_tolerance;
    m.options.retry_step_error = true;  // what a host honouring PNEWDT does
  }
  if (c.max_iterations) m.options.integration.max_iterations = *c.max_iterations;
  // Explicit substepping's stress is accurate to about STOL and not a smooth function of the
  // increment below that (the substep count jumps), so the global Newton cannot be asked for more:
  // its stress rows are judged relative to STOL, as in the accuracy host (material/accuracy,
  // host tolerance STOL). With 1e-11 an explicit constant-p path of the DEM calibration stopped
  // at increment 112 (session 31), once the tangent was the update's derivative.
  if (m.options.integration.integrator == IntegratorKind::explicit_substepping)
    m.options.stress_tolerance =
        std::max(m.options.stress_tolerance, 0.1 * m.options.integration.substep_tolerance);
  return m;
}

/// The preset options and the PresetOptions field each sets (--increments: every preset reads it).
constexpr std::pair<const char*, std::string_view> kPresetOptionFields[] = {
    {"--eps-max", "eps_max"}, {"--p-max", "p_max"},   {"--p-end", "p_end"},
    {"--amplitude", "amplitude"}, {"--cycles", "cycles"}, {"--triaxial", "cyclic_geometry"}};

std::string join_names(const std::vector<std::string>& names, const char* separator) {
  std::string out;
  for (const std::string& n : names) out += (out.empty() ? "" : separator) + n;
  return out;
}

/// "isotropic: " for --p-max's help.
std::string read_by(std::string_view field) { return join_names(presets_reading(field), ", ") + ": "; }

/// A preset option given for a preset that does not read it is refused (exit 2): make_preset would
/// ignore it. Until session 35 `preset constant_p --p-max 2e6` ran the constant-p path, exited 0 and
/// said nothing. An unknown preset name is left to make_preset's message.
void refuse_options_the_preset_ignores(const CLI::App& preset_command, const std::string& preset) {
  const auto& names = preset_names();
  if (std::find(names.begin(), names.end(), preset) == names.end()) return;
  for (const auto& [option, field] : kPresetOptionFields)
    if (preset_command.count(option) > 0 && !preset_reads(preset, field)) {
      const std::vector<std::string> readers = presets_reading(field);
      throw InputError("command line", option,
                       "the " + preset + " preset does not read it (it would be ignored); it applies to the " +
                           join_names(readers, ", ") + (readers.size() == 1 ? " preset" : " presets"));
    }
}

/// gnuplot's enhanced text reads '_' as a subscript: spaces in titles.
std::string plot_text(std::string s) {
  std::replace(s.begin(), s.end(), '_', ' ');
  return s;
}

std::function<void(double)> progress_printer(bool quiet, const std::string& label) {
  if (quiet) return {};
  auto start = std::make_shared<std::chrono::steady_clock::time_point>(std::chrono::steady_clock::now());
  auto next = std::make_shared<double>(0.1);
  return [=](double f) {
    if (f + 1e-12 < *next) return;
    *next += 0.1;
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - *start).count();
    if (s < 0.5) return;  // quick runs stay quiet
    std::fprintf(stderr, "%s: %3.0f %% (%.2f s, ETA %.2f s)\n", label.c_str(), 100 * f, s,
                 f > 0 ? s * (1 - f) / f : 0.0);
  };
}

int write_run(const RunResult& run, const Material& m, const Common& c, const std::string& label) {
  RunResult r = run;
  r.table.set_comment("parameters_file", m.spec.file);
  r.table.set_comment("parameters_source", m.spec.source.empty() ? "unspecified" : m.spec.source);
  r.table.write(c.out);
  // with --step-error-tolerance the bisections count the control's retries too: say how many (both
  // over the completed increments, the CSV's rows)
  const std::string retries = m.options.retry_step_error
                                  ? ", " + std::to_string(run.step_error_retries) + " of them step error retries"
                                  : std::string();
  std::printf("wrote %s (%zu rows, %d increments, %d bisections%s)\n", c.out.c_str(), r.table.n_rows(),
              run.increments, run.bisections, retries.c_str());
  if (!c.no_png) {
    const fs::path png = fs::path(c.out).replace_extension(".png");
    std::string msg;
    if (plot_run(c.out, png, plot_text(label + " (" + std::string(m.model->name()) + ")"), &msg))
      std::printf("wrote %s\n", png.string().c_str());
    else
      std::fprintf(stderr, "warning: no PNG: %s\n", msg.c_str());
  }
  if (!run.completed) {
    std::fprintf(stderr, "error: the path stopped early: %s\n", run.message.c_str());
    return 1;
  }
  return 0;
}

/// Rows of one stage of a DEM time series ("stage" column, "# stages: 0=a 1=b"
/// comment): `wanted` is a stage name or index; "" = the stage named "shear"
/// if there is one, else the last stage. Files without a stage column are
/// used whole.
CsvTable select_dem_stage(const CsvTable& dem, const std::string& file, const std::string& wanted) {
  if (!dem.has_column("stage")) return dem;
  const std::map<std::string, int> by_name = stage_names(dem, file);
  const auto stages = dem.column("stage");
  int stage = -1;
  if (!wanted.empty()) {
    if (by_name.count(wanted)) stage = by_name.at(wanted);
    else if (std::all_of(wanted.begin(), wanted.end(), ::isdigit)) stage = std::atoi(wanted.c_str());
    else throw InputError("command line", "--dem-stage", "no stage '" + wanted + "' in " + file);
  } else if (by_name.count("shear")) {
    stage = by_name.at("shear");
  } else {
    stage = int(*std::max_element(stages.begin(), stages.end()));
  }
  CsvTable out(dem.columns());
  for (std::size_t i = 0; i < dem.n_rows(); ++i)
    if (int(stages[i]) == stage) out.add_row(dem.row(i));
  if (out.n_rows() < 2) throw InputError(file, "stage", "stage " + std::to_string(stage) + " has fewer than two rows");
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"microplast-point: material-point driver (strain, stress or mixed control)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", version_string());

  // run
  Common run_c;
  std::string path_file;
  auto* run = app.add_subcommand("run", "run a path file (docs/driver.md)");
  run->add_option("--path,-p", path_file, "path file (JSON)")->required()->check(CLI::ExistingFile);
  add_common(run, run_c);

  // preset
  Common pre_c;
  std::string preset;
  PresetOptions po;
  bool triaxial_cycles = false;
  auto* pre = app.add_subcommand("preset", "run a preset path");
  pre->add_option("name", preset,
                  "isotropic | constant_p | constant_sigma3 | drained_triaxial | "
                  "undrained_triaxial | cyclic")
      ->required();
  add_common(pre, pre_c);
  // each help text starts with the presets that read the option (driver::presets_reading)
  pre->add_option("--eps-max", po.eps_max, read_by("eps_max") + "axial strain at the end of shearing")
      ->capture_default_str();
  pre->add_option("--increments,-n", po.increments, "increments per stage")->capture_default_str();
  pre->add_option("--p-max", po.p_max, read_by("p_max") + "loading target [Pa]")->capture_default_str();
  pre->add_option("--p-end", po.p_end, read_by("p_end") + "unloading target [Pa] (default p0)");
  pre->add_option("--amplitude", po.amplitude, read_by("amplitude") + "axial strain amplitude")->capture_default_str();
  pre->add_option("--cycles", po.cycles, read_by("cycles") + "number of cycles")->capture_default_str();
  pre->add_flag("--triaxial", triaxial_cycles,
                read_by("cyclic_geometry") + "triaxial (sigma_2 = sigma_3) instead of plane strain");

  // compare
  Common cmp_c;
  std::string dem_file, dem_stage, out_dir = "compare";
  int cmp_increments = 400;
  std::vector<std::string> cmp_models = {"microstructural", "modified_cam_clay"};
  auto* cmp = app.add_subcommand(
      "compare", "constant-p biaxial path of several models against a DEM time series; RMS errors");
  cmp->add_option("--dem", dem_file, "DEM time series CSV (docs/csv_schema.md core columns)")
      ->required()
      ->check(CLI::ExistingFile);
  cmp->add_option("--dem-stage", dem_stage,
                  "stage of the DEM time series to compare (name or index; default: 'shear' or the last)");
  cmp->add_option("--out-dir,-d", out_dir, "output folder")
      ->capture_default_str()
      ->check(microplast::output_folder_problem);
  cmp->add_option("--increments,-n", cmp_increments, "increments of the model runs")->capture_default_str();
  // space- or comma-separated (the help shows the default with commas)
  cmp->add_option("--models", cmp_models, "models to compare")->delimiter(',')->capture_default_str();
  add_common(cmp, cmp_c, false, false);

  auto* list = app.add_subcommand("list", "list presets, models and path quantities");

  // every command-line error exits 2, the project's input-error code, with CLI11's message
  // (--help and --version: 0)
  try {
    refuse_empty_arguments<CLI::ValidationError>(argc, argv);
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return command_line_exit_code(app, e);
  }
  try {
    if (list->parsed()) {
      std::printf("presets:");
      for (const auto& n : preset_names()) std::printf(" %s", n.c_str());
      std::printf("\nmodels:");
      for (const auto& n : io::known_models()) std::printf(" %s", n.c_str());
      std::printf("\nquantities:");
      for (const auto& n : quantity_names()) std::printf(" %s", n.c_str());
      std::printf(" p_2d p_3d p_triaxial q_2d sigma_2_minus_sigma_3 eps_vol eps_v_2d\n");
      return 0;
    }
    if (run->parsed()) {
      Material m = load(run_c);
      const Path path = load_path(path_file);
      m.options.progress = progress_printer(run_c.quiet, path.name);
      const RunResult r = [&] {
        try {
          return run_path(*m.model, m.spec.initial, path, m.options);
        } catch (const PathStepError& e) {
          // a step of the file that cannot be run (its constraints not independent): the file's field
          // (until session 38: "step 2: ...", exit 1)
          throw InputError(path_file, "steps[" + std::to_string(e.step) + "].impose", e.reason);
        }
      }();
      return write_run(r, m, run_c, path.name);
    }
    if (pre->parsed()) {
      refuse_options_the_preset_ignores(*pre, preset);
      Material m = load(pre_c);
      po.p0 = m.spec.initial_mean_stress;
      po.cyclic_geometry = triaxial_cycles ? Geometry::triaxial : Geometry::biaxial;
      // the ranges of a path file's fields (path_file.cpp) and what the presets can run
      check_increments(po.increments);
      require_option(std::isfinite(po.eps_max) && po.eps_max != 0 && std::fabs(po.eps_max) <= 1, "--eps-max",
                     "allowed range [-1, 1] without 0");
      require_option(std::isfinite(po.p_max) && po.p_max > 0, "--p-max",
                     "allowed range (0, inf) Pa (compression positive)");
      require_option(std::isfinite(po.p_end) && po.p_end >= 0, "--p-end", "allowed range (0, inf) Pa, or 0 for p0");
      require_option(std::isfinite(po.amplitude) && po.amplitude > 0 && po.amplitude <= 0.5, "--amplitude",
                     "allowed range (0, 0.5]");
      require_option(po.cycles >= 1 && po.cycles <= 1000, "--cycles", "allowed range [1, 1000]");
      if (preset == "isotropic") {
        // The preset loads from p0 to --p-max and unloads to --p-end. Until session 34 a --p-max at or
        // below p0 (the default 1 MPa with --p0 2e6, say) ran a silent unloading and reloading instead.
        require_option(po.p_max > po.p0, "--p-max",
                       "the isotropic preset loads from p0 = " + format_exact(po.p0) +
                           " Pa to --p-max: allowed range (p0, inf) Pa, got " + format_exact(po.p_max) +
                           (pre->count("--p-max") ? "" : " (the default)"));
        require_option(po.p_end <= po.p_max, "--p-end",
                       "the isotropic preset unloads from --p-max = " + format_exact(po.p_max) +
                           " Pa to --p-end: allowed range (0, --p-max] Pa, or 0 for p0, got " + format_exact(po.p_end));
      }
      Path path;
      try {
        path = make_preset(preset, po);
      } catch (const std::invalid_argument& e) {
        throw InputError("command line", "name", e.what());
      }
      m.options.progress = progress_printer(pre_c.quiet, preset);
      const RunResult r = run_path(*m.model, m.spec.initial, path, m.options);
      return write_run(r, m, pre_c, preset);
    }
    if (cmp->parsed()) {
      // Everything is checked and every model loaded before anything is written or printed
      // (until session 31 a bad --models entry was found after compare_dem_input.csv was written).
      check_increments(cmp_increments);
      check_overrides(cmp_c);
      const CsvTable dem = select_dem_stage(CsvTable::read(dem_file), dem_file, dem_stage);
      for (const char* col : {"eps_1", "eps_v", "stress_ratio", "p"})
        if (!dem.has_column(col))
          throw InputError(dem_file, col, "missing column (docs/csv_schema.md core columns)");
      if (dem.n_rows() < 2) throw InputError(dem_file, "(rows)", "needs at least two rows");
      // every value the comparison reads finite (since session 38: a nan or inf in eps_1, eps_v or
      // stress_ratio ran the models and was refused only when compare_dem_input.csv or compare_rms.csv was
      // written, exit 1; a nan p passed the median)
      for (const char* col : {"eps_1", "eps_v", "stress_ratio", "p"}) {
        const auto v = dem.column(col);
        for (std::size_t i = 0; i < v.size(); ++i)
          if (!std::isfinite(v[i]))
            throw InputError(dem_file, col, "row " + std::to_string(i + 1) + " of the stage compared: " +
                                                format_exact(v[i]) + " is not a finite number");
      }
      const auto e1 = dem.column("eps_1"), ev = dem.column("eps_v"), sr = dem.column("stress_ratio");
      double eps_max = 0;
      for (double x : e1) eps_max = std::max(eps_max, x - e1.front());
      if (!(eps_max > 0)) throw InputError(dem_file, "eps_1", "does not increase: not a shearing test");
      // the models follow the stage's axial strain: the range of --eps-max (a DEM eps_1 of 1e300 ran the
      // models to it and stopped them at their first increment, exit 1, until session 38)
      if (eps_max > 1)
        throw InputError(dem_file, "eps_1", "rises by " + format_exact(eps_max) +
                                                " over the stage compared: allowed at most 1 (the range of --eps-max)");
      // (a sigma_1/sigma_3 of 1e300 overflowed the RMS, refused when compare_rms.csv was written)
      constexpr double kMaxStressRatio = 1e6;
      for (std::size_t i = 0; i < sr.size(); ++i)
        if (std::fabs(sr[i]) > kMaxStressRatio)
          throw InputError(dem_file, "stress_ratio", "row " + std::to_string(i + 1) + " of the stage compared: " +
                                                         format_exact(sr[i]) + ", beyond the allowed |sigma_1/sigma_3| <= 1e6");
      for (std::size_t i = 0; i < ev.size(); ++i)
        if (std::fabs(ev[i] - ev.front()) > 1)
          throw InputError(dem_file, "eps_v", "row " + std::to_string(i + 1) + " of the stage compared: changes by " +
                                                  format_exact(ev[i] - ev.front()) + ", beyond a volumetric strain of 1");
      // p0 of the constant-p path: the median of the stage's p (robust to the
      // wall-servo transient of the first DEM rows).
      std::vector<double> dem_p = dem.column("p");
      std::nth_element(dem_p.begin(), dem_p.begin() + long(dem_p.size() / 2), dem_p.end());
      const double dem_p0 = dem_p[dem_p.size() / 2];
      if (!(dem_p0 > 0 && dem_p0 <= kMaxP0))
        throw InputError(dem_file, "p", "median of the stage is " + format_exact(dem_p0) + ", outside the " + kP0Range);
      std::vector<Material> materials;
      for (const std::string& name : cmp_models) {
        Common c = cmp_c;
        const bool from_dem = !c.p0;
        if (from_dem) c.p0 = dem_p0;
        materials.push_back(from_dem ? load(c, name, {dem_file, "p (the stage's median)"}) : load(c, name));
      }
      std::printf("DEM: %zu rows, p0 = median p = %.6g Pa, eps_1 range %.4g\n", dem.n_rows(), dem_p0, eps_max);
      fs::create_directories(out_dir);
      // DEM curve relative to the start of shearing (the model starts there).
      CsvTable dem_rel({"eps_1", "eps_v", "stress_ratio"});
      for (std::size_t i = 0; i < e1.size(); ++i)
        dem_rel.add_row({e1[i] - e1.front(), ev[i] - ev.front(), sr[i]});
      const fs::path dem_rel_csv = fs::path(out_dir) / "compare_dem_input.csv";
      dem_rel.set_comment("source", dem_file);
      dem_rel.write(dem_rel_csv);

      CsvTable rms({"model_id", "rms_stress_ratio", "rms_eps_v", "points"});
      Figure fig;
      fig.title = plot_text("constant-p biaxial shearing: models against DEM (" +
                            fs::path(dem_file).filename().string() + ")");
      fig.cols = 2;
      fig.width_px = 1400;
      fig.height_px = 600;
      fig.panels.resize(2);  // references below stay valid
      auto& p1 = fig.panels[0];
      p1.xlabel = "eps_1 [%]";
      p1.ylabel = "sigma_1/sigma_3 [-]";
      auto& p2 = fig.panels[1];
      p2.xlabel = "eps_1 [%]";
      p2.ylabel = "eps_v [%] (compression +)";
      p1.series.push_back({dem_rel_csv, "(100*column('eps_1'))", "stress_ratio", "DEM", "points", "pt 7 ps 0.5 lc rgb '#555555'"});
      p2.series.push_back({dem_rel_csv, "(100*column('eps_1'))", "(100*column('eps_v'))", "DEM", "points", "pt 7 ps 0.5 lc rgb '#555555'"});
      int status = 0;
      std::printf("%-20s %18s %12s %8s\n", "model", "rms(sigma1/sigma3)", "rms(eps_v)", "points");
      for (std::size_t k = 0; k < cmp_models.size(); ++k) {
        Material& m = materials[k];
        PresetOptions o;
        o.p0 = m.spec.initial_mean_stress;
        o.eps_max = eps_max;
        o.increments = cmp_increments;
        m.options.progress = progress_printer(cmp_c.quiet, cmp_models[k]);
        const RunResult r = run_path(*m.model, m.spec.initial, make_preset("constant_p", o), m.options);
        const fs::path csv = fs::path(out_dir) / ("compare_" + cmp_models[k] + ".csv");
        RunResult copy = r;
        copy.table.set_comment("parameters_file", m.spec.file);
        copy.table.set_comment("dem_file", dem_file);
        copy.table.write(csv);
        if (!r.completed) {
          std::fprintf(stderr, "warning: %s stopped early: %s\n", cmp_models[k].c_str(), r.message.c_str());
          status = 1;
        }
        const Comparison cm = compare_with_dem(r.table, dem);
        rms.add_row({double(k), cm.rms_stress_ratio, cm.rms_eps_v, double(cm.points)});
        rms.set_comment("model_" + std::to_string(k), cmp_models[k]);
        std::printf("%-20s %18.6g %12.6g %8d\n", cmp_models[k].c_str(), cm.rms_stress_ratio,
                    cm.rms_eps_v, cm.points);
        p1.series.push_back({csv, "(100*column('eps_1'))", "stress_ratio", plot_text(cmp_models[k]), "lines", "lw 2"});
        p2.series.push_back({csv, "(100*column('eps_1'))", "(100*column('eps_v'))", plot_text(cmp_models[k]), "lines", "lw 2"});
      }
      rms.set_comment("dem_file", dem_file);
      rms.set_comment("parameters_file", cmp_c.parameters);
      rms.set_comment("definition", "RMS over the DEM rows of (model - DEM), model interpolated at the DEM's eps_1; strains relative to the DEM's first row");
      const fs::path rms_csv = fs::path(out_dir) / "compare_rms.csv";
      rms.write(rms_csv);
      std::printf("wrote %s\n", rms_csv.string().c_str());
      if (!cmp_c.no_png) {
        std::string msg;
        const fs::path png = fs::path(out_dir) / "compare_dem.png";
        if (render_png(fig, png, &msg)) std::printf("wrote %s\n", png.string().c_str());
        else std::fprintf(stderr, "warning: no PNG: %s\n", msg.c_str());
      }
      return status;
    }
  } catch (const InputError& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
  return 0;
}
