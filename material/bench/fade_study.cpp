// microplast-fade-study: the choice of the stress-dilatancy tip fade eta_fade
// (flow/stress_dilatancy.hpp, m_q = eta/sqrt(eta^2 + eta_fade^2); written up
// in docs/models/stress_dilatancy.md, "Choice of eta_fade").
//
// For every calibration file and every eta_fade of the list it measures
//  1. the change of the standard curves against eta_fade = 1e-6 (the fade of
//     sessions 1-2): constant-p and constant-sigma_3 plane-strain shearing
//     (microplast-point's presets, implicit, 300 increments to eps_1 = 15 %),
//     max |d(sigma_1/sigma_3)| (absolute and relative to the reference
//     value) and max |d eps_v| over the path, the fade's curve interpolated
//     at the reference's eps_1;
//  2. a near-isotropic increment from the normally consolidated tip
//     (d eps_11 = d eps_22 = -1e-4, deviatoric part d eps_11 - d eps_22 =
//     -1e-7, plane strain): explicit substeps and CPU at STOL 1e-4 (the
//     default) and 1e-6; implicit iterations and CPU;
//  3. the implicit shear tangent at q = 0 after an isotropic increment
//     d eps_11 = d eps_22 = -1e-4 from the tip: DDSDDE(12,12)/(2G), with its
//     closed form 1/(1 + G_q dlambda/(eta_fade p)).
// Writes <out>/fade_study.csv (one row per calibration and fade), its PNG,
// and prints the table. CPU: median of 5 timings of >= 20 ms each.
//
//   microplast-fade-study [--out DIR] [--calibration FILE ...] [--fades 1e-6,1e-4,...]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include <microplast/driver/point_driver.hpp>
#include <microplast/io/parameter_file.hpp>
#include <microplast/support/csv.hpp>
#include <microplast/support/error.hpp>
#include <microplast/support/plot.hpp>

namespace fs = std::filesystem;
using namespace microplast;

namespace {

struct Curve {
  std::vector<double> eps_1, ratio, eps_v;
  bool completed = false;
};

Curve run_curve(const Model& model, const io::MaterialSpec& spec, const std::string& preset) {
  driver::PresetOptions po;
  po.p0 = spec.initial_mean_stress;
  const driver::Path path = driver::make_preset(preset, po);
  driver::DriverOptions o;
  o.integration.integrator = IntegratorKind::implicit_backward_euler;
  const driver::RunResult r = driver::run_path(model, spec.initial, path, o);
  Curve c;
  c.completed = r.completed;
  c.eps_1 = r.table.column("eps_1");
  c.ratio = r.table.column("stress_ratio");
  c.eps_v = r.table.column("eps_v");
  return c;
}

double interpolate(const std::vector<double>& x, const std::vector<double>& y, double at) {
  if (x.empty()) return std::nan("");
  if (at <= x.front()) return y.front();
  if (at >= x.back()) return y.back();
  const auto it = std::upper_bound(x.begin(), x.end(), at);
  const std::size_t i = std::size_t(it - x.begin());
  const double t = (at - x[i - 1]) / (x[i] - x[i - 1]);
  return y[i - 1] + t * (y[i] - y[i - 1]);
}

struct Change {
  double ratio_abs = 0, ratio_rel = 0, eps_v_abs = 0;
  double eps_1_at_ratio_max = 0;  ///< where the largest relative change of sigma_1/sigma_3 is
};
Change compare(const Curve& ref, const Curve& c) {
  Change d;
  for (std::size_t i = 0; i < ref.eps_1.size(); ++i) {
    const double r = interpolate(c.eps_1, c.ratio, ref.eps_1[i]);
    const double v = interpolate(c.eps_1, c.eps_v, ref.eps_1[i]);
    d.ratio_abs = std::max(d.ratio_abs, std::abs(r - ref.ratio[i]));
    if (std::abs(r - ref.ratio[i]) / std::abs(ref.ratio[i]) > d.ratio_rel) {
      d.ratio_rel = std::abs(r - ref.ratio[i]) / std::abs(ref.ratio[i]);
      d.eps_1_at_ratio_max = ref.eps_1[i];
    }
    d.eps_v_abs = std::max(d.eps_v_abs, std::abs(v - ref.eps_v[i]));
  }
  return d;
}

/// Median over 5 repetitions of the CPU time of one call of f [microseconds].
template <class F>
double time_call_us(F&& f) {
  using clock = std::chrono::steady_clock;
  int n = 1;
  for (;;) {  // calls per timing so that one timing takes >= 20 ms
    const auto t0 = clock::now();
    for (int i = 0; i < n; ++i) f();
    if (std::chrono::duration<double>(clock::now() - t0).count() >= 0.02 || n >= (1 << 24)) break;
    n *= 2;
  }
  std::vector<double> t;
  for (int k = 0; k < 5; ++k) {
    const auto t0 = clock::now();
    for (int i = 0; i < n; ++i) f();
    t.push_back(std::chrono::duration<double, std::micro>(clock::now() - t0).count() / n);
  }
  std::sort(t.begin(), t.end());
  return t[2];
}

struct TipResult {
  double explicit_substeps_stol4 = 0, explicit_us_stol4 = 0, explicit_substeps_stol6 = 0, explicit_us_stol6 = 0;
  double explicit_status = 0;
  double implicit_iterations = 0, implicit_us = 0;
  double shear_over_2G = 0, shear_closed_form = 0;
};

TipResult tip_measurements(const Model& model, const io::MaterialSpec& spec) {
  TipResult t;
  InitialConditions ic = spec.initial;
  ic.overconsolidation_ratio = 1.0;
  const Vector6 s0 = ic.stress;
  const StateVector st0 = model.initial_state(ic);
  Vector6 de;
  de << -1e-4 - 0.5e-7, -1e-4 + 0.5e-7, 0, 0, 0, 0;
  for (double stol : {1e-4, 1e-6}) {
    IntegrationOptions o;
    o.integrator = IntegratorKind::explicit_substepping;
    o.substep_tolerance = stol;
    o.max_substeps = 10000000;
    const Result r = model.integrate(s0, st0, de, o);
    const double us = time_call_us([&] {
      volatile double sink = model.integrate(s0, st0, de, o).stress(0);
      (void)sink;
    });
    if (stol == 1e-4) {
      t.explicit_substeps_stol4 = r.iterations;
      t.explicit_us_stol4 = us;
      t.explicit_status = double(int(r.status));
    } else {
      t.explicit_substeps_stol6 = r.iterations;
      t.explicit_us_stol6 = us;
      t.explicit_status = std::max(t.explicit_status, double(int(r.status)));
    }
  }
  IntegrationOptions o;
  const Result ri = model.integrate(s0, st0, de, o);
  t.implicit_iterations = ri.iterations;
  t.implicit_us = time_call_us([&] {
    volatile double sink = model.integrate(s0, st0, de, o).stress(0);
    (void)sink;
  });
  // shear tangent after a purely isotropic increment
  Vector6 di;
  di << -1e-4, -1e-4, 0, 0, 0, 0;
  const Result r = model.integrate(s0, st0, di, o);
  const double two_G = model.elastic_tangent(s0, st0)(3, 3);
  t.shear_over_2G = r.tangent(3, 3) / two_G;
  // closed form 1/(1 + G_q dlambda/(eta_fade p)), plane_2d: G_q = 2 (2G), dlambda m_p = d eps_v^p, m_q = 0
  const ParameterSet P = model.parameters();
  const double fade = P.at("eta_fade"), phi_cs = P.at("phi_cs_deg") * 3.14159265358979323846 / 180;
  const double m_p = 2 * (0.0 - 2 * std::tan(-phi_cs));  // 2 D(0), D(0) = -2 tan(-phi_cs)
  const double dlambda = (r.state[3] - st0[3]) / m_p;
  const double p = -0.5 * (r.stress(0) + r.stress(1));
  t.shear_closed_form = 1 / (1 + 2 * two_G * dlambda / (fade * p));
  return t;
}

std::vector<double> parse_list(const std::string& s) {
  std::vector<double> v;
  std::stringstream in(s);
  std::string item;
  while (std::getline(in, item, ',')) v.push_back(std::stod(item));
  return v;
}

}  // namespace

int main(int argc, char** argv) {
  fs::path out = "results/fade_study";
  std::vector<fs::path> files;
  std::vector<double> fades = {1e-6, 1e-4, 1e-3, 1e-2, 3e-2};
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "microplast-fade-study: %s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--out") out = next();
    else if (a == "--calibration") files.emplace_back(next());
    else if (a == "--fades") fades = parse_list(next());
    else if (a == "--help" || a == "-h") {
      std::printf("microplast-fade-study [--out DIR] [--calibration FILE ...] [--fades 1e-6,1e-4,...]\n"
                  "Curve change, tip stiffness and tangent at q = 0 against eta_fade (the first fade is the reference).\n");
      return 0;
    } else {
      std::fprintf(stderr, "microplast-fade-study: unknown argument '%s' (see --help)\n", a.c_str());
      return 2;
    }
  }
  if (files.empty()) {
    files = {fs::path(MICROPLAST_SOURCE_DIR) / "material/data/paper_calibration.json",
             fs::path(MICROPLAST_SOURCE_DIR) / "calibration/data/default_calibration.json"};
  }
  try {
    fs::create_directories(out);
    CsvTable table({"calibration", "eta_fade", "constant_p_max_d_ratio", "constant_p_max_d_ratio_rel",
                    "constant_p_max_d_eps_v", "constant_p_eps_1_at_max_d_ratio", "constant_sigma3_max_d_ratio", "constant_sigma3_max_d_ratio_rel",
                    "constant_sigma3_max_d_eps_v", "constant_sigma3_eps_1_at_max_d_ratio", "explicit_substeps_stol_1e-4", "explicit_us_stol_1e-4",
                    "explicit_substeps_stol_1e-6", "explicit_us_stol_1e-6", "explicit_worst_status",
                    "implicit_iterations", "implicit_us", "shear_tangent_over_2G",
                    "shear_tangent_closed_form_over_2G"});
    std::printf("%-4s %-8s %-11s %-7s %-11s %-11s %-7s %-11s %-9s %-10s %-9s %-10s %-5s %-9s %-11s\n", "cal",
                "eta_fade", "cp_dR/R", "at_e1", "cp_deps_v", "cs3_dR/R", "at_e1", "cs3_deps_v", "sub_1e-4", "us_1e-4", "sub_1e-6", "us_1e-6",
                "impl", "impl_us", "G_t/G");
    for (std::size_t c = 0; c < files.size(); ++c) {
      io::MaterialSpec spec = io::load_material(files[c], "microstructural");
      table.set_comment("calibration_" + std::to_string(c), files[c].string());
      Curve ref_p, ref_s;
      for (std::size_t k = 0; k < fades.size(); ++k) {
        spec.parameters["eta_fade"] = fades[k];
        const auto model = io::build_model(spec);
        const Curve cp = run_curve(*model, spec, "constant_p"), cs = run_curve(*model, spec, "constant_sigma3");
        if (!cp.completed || !cs.completed)
          std::fprintf(stderr, "warning: %s eta_fade %g: a path did not complete\n", files[c].c_str(), fades[k]);
        if (k == 0) {
          ref_p = cp;
          ref_s = cs;
        }
        const Change dp = compare(ref_p, cp), ds = compare(ref_s, cs);
        const TipResult t = tip_measurements(*model, spec);
        table.add_row({double(c), fades[k], dp.ratio_abs, dp.ratio_rel, dp.eps_v_abs, dp.eps_1_at_ratio_max,
                       ds.ratio_abs, ds.ratio_rel, ds.eps_v_abs, ds.eps_1_at_ratio_max, t.explicit_substeps_stol4, t.explicit_us_stol4, t.explicit_substeps_stol6,
                       t.explicit_us_stol6, t.explicit_status, t.implicit_iterations, t.implicit_us,
                       t.shear_over_2G, t.shear_closed_form});
        std::printf("%-4zu %-8.0e %-11.3e %-7.4f %-11.3e %-11.3e %-7.4f %-11.3e %-9.0f %-10.1f %-9.0f %-10.1f %-5.0f "
                    "%-9.3f %-11.3e\n",
                    c, fades[k], dp.ratio_rel, dp.eps_1_at_ratio_max, dp.eps_v_abs, ds.ratio_rel,
                    ds.eps_1_at_ratio_max, ds.eps_v_abs, t.explicit_substeps_stol4,
                    t.explicit_us_stol4, t.explicit_substeps_stol6, t.explicit_us_stol6, t.implicit_iterations,
                    t.implicit_us, t.shear_over_2G);
        std::fflush(stdout);
      }
    }
    table.set_comment("command", "microplast-fade-study --out " + out.string());
    table.set_comment("version", version_string());
    const fs::path csv = out / "fade_study.csv";
    table.write(csv);
    // Figure: one CSV, calibration selected by a gnuplot expression
    char ref_fade[32];
    std::snprintf(ref_fade, sizeof ref_fade, "%g", fades.front());
    Figure fig;
    fig.title = std::string("Tip fade eta-fade of the stress-dilatancy flow (changes against eta-fade = ") + ref_fade + ")";
    fig.rows = 2;
    fig.cols = 2;
    fig.width_px = 1200;
    fig.height_px = 900;
    const char* names[] = {"paper", "embedded DEM"};
    // change panels leave out the reference row (change 0 on a log axis)
    auto sel = [&](std::size_t c, const std::string& col, bool change) {
      const std::string v = "column('" + col + "')";
      std::string cond = "column('calibration') == " + std::to_string(c);
      if (change) cond += std::string(" && column('eta_fade') > 1.0001 * ") + ref_fade;
      return "(" + cond + " ? " + v + " : 1/0)";
    };
    auto panel = [&](const std::string& title, const std::string& ylabel,
                     std::vector<std::pair<std::string, std::string>> cols, bool change) {
      PlotPanel p;
      p.title = title;
      p.xlabel = "tip fade eta-fade [-]";
      p.ylabel = ylabel;
      p.logx = p.logy = true;
      p.commands = {"set format x '10^{%L}'", "set format y '10^{%L}'", "set key left top"};
      for (std::size_t c = 0; c < files.size() && c < 2; ++c)
        for (const auto& [col, label] : cols)
          p.series.push_back({csv, "eta_fade", sel(c, col, change), std::string(names[c]) + ", " + label,
                              "linespoints", c == 0 ? "lw 2" : "lw 2 dt 2"});
      fig.panels.push_back(p);
    };
    panel("change of sigma_1/sigma_3 along the path (max relative)", "max |d(s_1/s_3)|/(s_1/s_3) [-]",
          {{"constant_p_max_d_ratio_rel", "constant p"}, {"constant_sigma3_max_d_ratio_rel", "constant s3"}}, true);
    panel("change of eps_v along the path (max absolute)", "max |d eps_v| [-]",
          {{"constant_p_max_d_eps_v", "constant p"}, {"constant_sigma3_max_d_eps_v", "constant s3"}}, true);
    panel("explicit substeps, near-isotropic increment from the tip", "substeps",
          {{"explicit_substeps_stol_1e-4", "STOL 1e-4"}, {"explicit_substeps_stol_1e-6", "STOL 1e-6"}}, false);
    panel("implicit shear tangent at q = 0", "DDSDDE(12,12)/(2G) [-]", {{"shear_tangent_over_2G", "implicit"}}, false);
    std::string message;
    if (!render_png(fig, out / "fade_study.png", &message))
      std::fprintf(stderr, "warning: no PNG: %s\n", message.c_str());
    std::printf("wrote %s and %s\n", csv.c_str(), (out / "fade_study.png").c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "microplast-fade-study: %s\n", e.what());
    return 1;
  }
  return 0;
}
