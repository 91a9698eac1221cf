#include "microplast/accuracy/charts.hpp"

#include <algorithm>
#include <cstdio>
#include <cmath>
#include <tuple>
#include <limits>
#include <cstdlib>
#include <iostream>
#include <map>
#include <set>

#include "microplast/support/plot.hpp"

namespace microplast::accuracy {

Figure two_log_panel_figure(const std::string& title, int width_px, int height_px, const PanelAxes& left,
                            const PanelAxes& right, const std::vector<std::string>& commands) {
  Figure fig;
  fig.title = title;
  fig.rows = 1;
  fig.cols = 2;
  fig.width_px = width_px;
  fig.height_px = height_px;
  for (const PanelAxes& axes : {left, right}) {
    PlotPanel panel;
    panel.title = axes.title;
    panel.xlabel = axes.xlabel;
    panel.ylabel = axes.ylabel;
    panel.logx = panel.logy = true;
    panel.commands = commands;
    fig.panels.push_back(panel);
  }
  return fig;
}

void render_or_warn(const Figure& figure, const std::filesystem::path& png) {
  std::string message;
  if (render_png(figure, png, &message)) return;
  std::cerr << "warning: " << png.string() << " not drawn: " << message << "\n";
}

CsvTable select_rows(const CsvTable& table, const std::string& column, double value) {
  CsvTable out(table.columns());
  for (const auto& [k, v] : table.comments()) out.set_comment(k, v);
  const std::size_t c = table.column_index(column);
  for (std::size_t i = 0; i < table.n_rows(); ++i)
    if (table.row(i)[c] == value) out.add_row(table.row(i));
  return out;
}

CsvTable contour_segments(const CsvTable& table, const std::string& xc, const std::string& yc,
                          const std::string& vc, const std::vector<double>& levels) {
  CsvTable out({"x1", "y1", "x2", "y2", "level"});
  const auto xs = table.column(xc), ys = table.column(yc), vs = table.column(vc);
  std::vector<double> ux(xs), uy(ys);
  std::sort(ux.begin(), ux.end());
  ux.erase(std::unique(ux.begin(), ux.end()), ux.end());
  std::sort(uy.begin(), uy.end());
  uy.erase(std::unique(uy.begin(), uy.end()), uy.end());
  const std::size_t nx = ux.size(), ny = uy.size();
  if (nx < 2 || ny < 2 || nx * ny != vs.size()) return out;
  auto v = [&](std::size_t i, std::size_t j) { return vs[i * ny + j]; };  // y fastest
  for (double level : levels) {
    for (std::size_t i = 0; i + 1 < nx; ++i) {
      for (std::size_t j = 0; j + 1 < ny; ++j) {
        // corners: 0 (i,j), 1 (i+1,j), 2 (i+1,j+1), 3 (i,j+1)
        const double cx[4] = {ux[i], ux[i + 1], ux[i + 1], ux[i]};
        const double cy[4] = {uy[j], uy[j], uy[j + 1], uy[j + 1]};
        const double cv[4] = {v(i, j), v(i + 1, j), v(i + 1, j + 1), v(i, j + 1)};
        if (!std::isfinite(cv[0] + cv[1] + cv[2] + cv[3])) continue;  // a corner without a value
        std::vector<std::pair<double, double>> pts;
        for (int e = 0; e < 4; ++e) {
          const int a = e, b = (e + 1) % 4;
          if ((cv[a] < level) != (cv[b] < level)) {
            const double s = (level - cv[a]) / (cv[b] - cv[a]);
            pts.emplace_back(cx[a] + s * (cx[b] - cx[a]), cy[a] + s * (cy[b] - cy[a]));
          }
        }
        for (std::size_t k = 0; k + 1 < pts.size(); k += 2)
          out.add_row({pts[k].first, pts[k].second, pts[k + 1].first, pts[k + 1].second, level});
      }
    }
  }
  return out;
}

void write_work_precision_chart(const CsvTable& table, const std::filesystem::path& csv,
                                const std::string& title) {
  table.write(csv);
  plot_work_precision_chart(table, csv, title);
}

void plot_work_precision_chart(const CsvTable& table, const std::filesystem::path& csv,
                               const std::string& title) {
  // Legends from the data: the step counts and tolerances the table holds.
  double s_min = 1e300, s_max = 0, tol_min = 1e300, tol_max = 0, etol_min = 1e300, etol_max = 0, etol_steps = 0;
  for (std::size_t i = 0; i < table.n_rows(); ++i) {
    if (table.at(i, "integrator") == 3) {  // implicit with the step error control: its tolerance in `stol`
      etol_min = std::min(etol_min, table.at(i, "stol"));
      etol_max = std::max(etol_max, table.at(i, "stol"));
      etol_steps = table.at(i, "steps");
    } else if (table.at(i, "integrator") != 1) {
      s_min = std::min(s_min, table.at(i, "steps"));
      s_max = std::max(s_max, table.at(i, "steps"));
    } else {
      tol_min = std::min(tol_min, table.at(i, "stol"));
      tol_max = std::max(tol_max, table.at(i, "stol"));
    }
  }
  char steps_label[64], tol_label[64];
  std::snprintf(steps_label, sizeof steps_label, "steps %.0f..%.0f", s_min, s_max);
  std::snprintf(tol_label, sizeof tol_label, "STOL %.0e..%.0e", tol_max, tol_min);
  Figure fig = two_log_panel_figure(
      title, 1500, 900,
      {"error against the continuum reference (what the user gets)", "CPU time per path [s] (solid: consistent tangent, dotted: continuum)",
       "max relative error along the path"},
      {"largest local error of one load step (integrator only)", "CPU time per path [s]",
       "max local relative stress error of a step"},
      // The legend in one column under each panel, below its x-axis label ('set key below'
      // drew the box over the label): at a fixed graph position inside a fixed bottom margin.
      {"set key at graph 0.5, graph -0.14 center top box opaque font ',9' maxcols 1", "set bmargin 12",
       "set format y '10^{%T}'", "set format x '10^{%T}'"});
  std::replace(fig.title.begin(), fig.title.end(), '_', ' ');  // '_' is a gnuplot subscript
  std::set<double> explicit_steps;
  for (std::size_t i = 0; i < table.n_rows(); ++i)
    if (table.at(i, "integrator") == 1) explicit_steps.insert(table.at(i, "steps"));
  const char* colors[] = {"#2ca02c", "#9467bd", "#8c564b"};
  for (const std::string column : {"error", "error_integrator"}) {
    PlotPanel& panel = fig.panels[column == "error" ? 0 : 1];
    const std::string err = "(column('" + column + "') < 1e-16 ? 1e-16 : column('" + column + "'))";
    auto filt = [&](const std::string& cond) {
      return "((" + cond + ") && column('completed') == 1 ? " + err + " : 1/0)";
    };
    panel.series.push_back({csv, "cpu_s", filt("column('integrator') == 0"), std::string("implicit (backward Euler), ") + steps_label,
                            "linespoints", "pt 7 lc rgb '#1f77b4'"});
    panel.series.push_back({csv, "cpu_s", filt("column('integrator') == 2"), std::string("forward Euler + drift correction, ") + steps_label,
                            "linespoints", "pt 5 lc rgb '#d62728'"});
    if (column == "error" && table.has_column("error_stress")) {
      // Stress alone (dashed): without the strain part of `error`, which at the
      // first load step from the tip is relative to a tiny strain.
      const std::string es = "(column('error_stress') < 1e-16 ? 1e-16 : column('error_stress'))";
      for (const auto& [code, colour, name] : std::vector<std::tuple<int, std::string, std::string>>{
               {0, "#1f77b4", "implicit"}, {2, "#d62728", "forward Euler + drift correction"}})
        panel.series.push_back({csv, "cpu_s",
                                "((column('integrator') == " + std::to_string(code) + ") && column('completed') == 1 ? " + es + " : 1/0)",
                                name + ", stress error only", "linespoints", "dt 2 pt 6 lc rgb '" + colour + "'"});
    }
    if (etol_steps > 0) {
      char label[128];
      std::snprintf(label, sizeof label, "implicit + step error control, tol %.0e..%.0e, %.0f load steps", etol_max,
                    etol_min, etol_steps);
      panel.series.push_back({csv, "cpu_s", filt("column('integrator') == 3"), label, "linespoints",
                              "pt 13 ps 1.3 lc rgb '#ff7f0e'"});
    }
    int c = 0;
    for (double s : explicit_steps) {
      const std::string n = std::to_string(static_cast<int>(s));
      panel.series.push_back({csv, "cpu_s", filt("column('integrator') == 1 && column('steps') == " + n),
                              "explicit substepping, " + std::string(tol_label) + ", " + n + " load steps", "linespoints",
                              std::string("pt 9 lc rgb '") + colors[c++ % 3] + "'"});
    }
    if (column == "error" && table.has_column("cpu_s_continuum")) {
      // The same runs with the continuum tangent D_ep (hollow symbols, dotted):
      // the cost of a host that may use a quasi-Newton; the solid curves are
      // the consistent tangent's, what the UMAT returns and an FE host pays.
      const std::string ec = "(column('error_continuum') < 1e-16 ? 1e-16 : column('error_continuum'))";
      auto filt_c = [&](const std::string& cond) {
        return "((" + cond + ") && column('completed_continuum') == 1 ? " + ec + " : 1/0)";
      };
      panel.series.push_back({csv, "cpu_s_continuum", filt_c("column('integrator') == 2"),
                              "forward Euler + drift correction, continuum tangent", "linespoints", "dt 3 pt 4 lc rgb '#d62728'"});
      c = 0;
      for (double s : explicit_steps) {
        const std::string n = std::to_string(static_cast<int>(s));
        panel.series.push_back({csv, "cpu_s_continuum", filt_c("column('integrator') == 1 && column('steps') == " + n),
                                "explicit, " + n + " load steps, continuum tangent", "linespoints",
                                std::string("dt 3 pt 8 lc rgb '") + colors[c++ % 3] + "'"});
      }
    }
  }
  std::filesystem::path png = csv;
  png.replace_extension(".png");
  render_or_warn(fig, png);
}

void write_map_charts(const CsvTable& table, const std::filesystem::path& stem, const std::string& title,
                      const std::vector<std::pair<int, double>>& integrators,
                      const std::vector<std::string>& labels) {
  const std::filesystem::path dir = stem.parent_path();
  const std::string base = stem.filename().string();
  Figure iso, fail;
  std::string plain = title;
  std::replace(plain.begin(), plain.end(), '_', ' ');
  iso.title = plain + ": stress error of one increment [%] (log10 colour, contours 1, 5, 10, 50 %; blank: no reference or the integrator failed)";
  fail.title = plain + ": outcome (0 ok, 1 failed safely, 2 unsafe, 3 NaN, 4 p<0, 5 silent drift, 6 flagged) and iterations";
  const int n = static_cast<int>(integrators.size());
  iso.rows = (n + 1) / 2;
  iso.cols = n > 1 ? 2 : 1;
  iso.width_px = 1200;
  iso.height_px = 520 * iso.rows;
  fail.rows = 2;
  fail.cols = n;
  fail.width_px = 420 * n;
  fail.height_px = 900;
  std::vector<PlotPanel> outcome_panels, iteration_panels;
  for (int k = 0; k < n; ++k) {
    CsvTable one = select_rows(select_rows(table, "integrator", integrators[k].first), "stol",
                               integrators[k].second);
    // log10 of the error for the colour map (floor 1e-8 %).
    const std::filesystem::path csv = dir / (base + "_" + labels[k] + ".csv");
    one.write(csv);
    CsvTable logerr({"alpha", "beta", "log10_error_pct"});
    // No value (NaN, used only for the contours) where the reference did not
    // finish or the integrator failed: its error_pct 0 is not a measurement.
    for (std::size_t i = 0; i < one.n_rows(); ++i) {
      const double outcome = one.at(i, "outcome");
      const bool measured = one.at(i, "reference_ok") > 0 && (outcome == 0 || outcome == 6);
      logerr.add_row({one.at(i, "alpha"), one.at(i, "beta"),
                      measured ? std::log10(std::max(one.at(i, "error_pct"), 1e-8))
                               : std::numeric_limits<double>::quiet_NaN()});
    }
    const CsvTable contours = contour_segments(logerr, "alpha", "beta", "log10_error_pct",
                                               {0.0, std::log10(5.0), 1.0, std::log10(50.0)});
    const std::filesystem::path ccsv = dir / (base + "_" + labels[k] + "_contours.csv");
    contours.write(ccsv);

    // gnuplot's enhanced text reads '_' as a subscript: titles use spaces.
    std::string title_k = labels[k];
    std::replace(title_k.begin(), title_k.end(), '_', ' ');
    PlotPanel p;
    p.title = title_k;
    p.xlabel = "alpha: normal strain / (p/K_v)";
    p.ylabel = "beta: tangential strain / (p/K_v)";
    p.commands = {"set cbrange [-4:2]", "set palette rgbformulae 33,13,10", "set cblabel 'log10 error [%]'",
                  "set key off", "set size ratio -1"};
    // Points without a reference (reference_ok = 0: limit point or not
    // finished) or where the integrator failed (outcome 1-5) are left blank.
    p.series.push_back({csv, "alpha", "(column('beta')):(column('reference_ok') > 0 && (column('outcome') == 0 || column('outcome') == 6) ? log10(column('error_pct') < 1e-8 ? 1e-8 : column('error_pct')) : 1/0)",
                        "", "image", ""});
    if (contours.n_rows() > 0)
      p.series.push_back({ccsv, "x1", "(column('y1')):(column('x2')-column('x1')):(column('y2')-column('y1'))",
                          "", "vectors nohead", "lc rgb 'black' lw 1"});
    iso.panels.push_back(p);

    PlotPanel o;
    o.title = title_k + ": outcome";
    o.xlabel = p.xlabel;
    o.ylabel = p.ylabel;
    o.commands = {"set cbrange [-0.5:6.5]", "set cbtics 0,1,6",
                  "set palette maxcolors 7 defined (0 '#2ca02c', 1 '#1f77b4', 2 '#ff7f0e', 3 '#000000', 4 '#9467bd', 5 '#d62728', 6 '#17becf')",
                  "set key off", "set size ratio -1"};
    o.series.push_back({csv, "alpha", "(column('beta')):(column('outcome'))", "", "image", ""});
    outcome_panels.push_back(o);
    PlotPanel it;
    it.title = title_k + ": iterations / substeps";
    it.xlabel = p.xlabel;
    it.ylabel = p.ylabel;
    it.commands = {"set palette rgbformulae 30,31,32", "set logscale cb", "set cbrange [1:*]", "set key off",
                   "set size ratio -1"};
    it.series.push_back({csv, "alpha", "(column('beta')):(column('iterations') < 1 ? 1 : column('iterations'))",
                         "", "image", ""});
    iteration_panels.push_back(it);
  }
  for (auto& p : outcome_panels) fail.panels.push_back(p);
  for (auto& p : iteration_panels) fail.panels.push_back(p);
  bool any_reference = false;
  for (std::size_t i = 0; i < table.n_rows(); ++i) any_reference = any_reference || table.at(i, "reference_ok") > 0;
  if (any_reference) render_or_warn(iso, dir / (base + "_iso_error.png"));
  render_or_warn(fail, dir / (base + "_failure.png"));
}

void write_naive_chart(const CsvTable& table, const std::filesystem::path& csv) {
  table.write(csv);
  Figure fig;
  fig.title = "eq. (10) as written vs the smooth form (p_x = 1)";
  fig.rows = 1;
  fig.cols = 2;
  fig.width_px = 1300;
  fig.height_px = 560;
  std::set<double> qs;
  for (std::size_t i = 0; i < table.n_rows(); ++i) qs.insert(table.at(i, "q_over_px"));
  PlotPanel a, b;
  a.title = "yield value";
  a.xlabel = "p / p_x";
  a.ylabel = "f";
  a.commands = {"set yrange [-2:2]", "set key bottom right"};
  b.title = "|df/dp| (log): eq. (10) blows up at p -> p_x and is undefined beyond";
  b.xlabel = "p / p_x";
  b.ylabel = "|df/dp| (per p_x)";
  b.logy = true;
  b.commands = {"set key top left"};
  for (double q : qs) {
    char qs_[32];
    std::snprintf(qs_, sizeof qs_, "%.2f", q);
    const std::string sel = "column('q_over_px') == " + std::string(qs_) + " && ";
    a.series.push_back({csv, "p_over_px",
                        "(" + sel + "column('naive_defined') > 0 ? column('f_naive') : 1/0)",
                        std::string("eq. (10) as written, q/p_x = ") + qs_, "lines", ""});
    a.series.push_back({csv, "p_over_px", "(" + sel + "1 ? column('g_smooth') : 1/0)",
                        std::string("smooth g/p_x, q/p_x = ") + qs_, "lines", "dt 2"});
    b.series.push_back({csv, "p_over_px",
                        "(" + sel + "column('naive_defined') > 0 ? abs(column('dfdp_naive')) : 1/0)",
                        std::string("eq. (10), q/p_x = ") + qs_, "lines", ""});
    b.series.push_back({csv, "p_over_px", "(" + sel + "1 ? abs(column('dgdp_smooth')) : 1/0)",
                        std::string("smooth, q/p_x = ") + qs_, "lines", "dt 2"});
  }
  fig.panels = {a, b};
  std::filesystem::path png = csv;
  png.replace_extension(".png");
  render_or_warn(fig, png);
}

}  // namespace microplast::accuracy
