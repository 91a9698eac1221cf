#pragma once
// PNG figures from CSV files through gnuplot (Debian package gnuplot-nox,
// pngcairo terminal). Every figure is data first: the CSV is written by the
// caller, this module writes the gnuplot script beside the PNG (<name>.gp,
// kept so a user can restyle the figure) and runs it.
//
//   microplast::Figure fig;
//   auto& panel = fig.panels.emplace_back();
//   panel.xlabel = "eps_1 [%]"; panel.ylabel = "sigma_1/sigma_3";
//   panel.series.push_back({"dem.csv", "(100*column('eps_1'))", "stress_ratio", "DEM",
//                           "lines", "lw 2", false});
//   microplast::render_png(fig, "results/fig3.png");
#include <filesystem>
#include <string>
#include <vector>

namespace microplast {

struct PlotSeries {
  std::filesystem::path data;  ///< CSV with a header line (CsvTable format)
  /// Column name, or a gnuplot expression in parentheses, e.g. "(100*column('eps_1'))".
  std::string x;
  std::string y;
  std::string title;           ///< legend entry ("" = none)
  std::string style = "lines"; ///< gnuplot 'with' style: lines, points, linespoints, ...
  std::string extra;           ///< appended to the plot clause, e.g. "lw 2 dt 2 lc rgb '#cc0000'"
  bool y2 = false;             ///< plot against the right-hand axis
};

struct PlotPanel {
  std::string title, xlabel, ylabel, y2label;
  bool logx = false, logy = false;
  /// Raw gnuplot commands issued before this panel's plot (ranges, polar mode,
  /// arrows, labels...), e.g. "set xrange [0:10]".
  std::vector<std::string> commands;
  std::vector<PlotSeries> series;
};

struct Figure {
  std::string title;             ///< figure title (multiplot title if several panels)
  int rows = 1, cols = 1;        ///< multiplot layout of `panels`
  int width_px = 1000, height_px = 700;
  std::vector<PlotPanel> panels;
};

/// True if a gnuplot with the pngcairo terminal is on PATH (checked once).
bool gnuplot_available();

/// Writes `png` (atomically) and `png` with extension ".gp". Returns false and
/// fills `message` if gnuplot is missing or fails; the CSV data are unaffected.
bool render_png(const Figure& figure, const std::filesystem::path& png,
                std::string* message = nullptr);

/// `text` (a file name, a stage name, a label a user gave) as it must be written into a title or
/// legend of render_png, whose terminal is 'enhanced' and whose strings are single-quoted: every
/// markup character of gnuplot's enhanced text (^ _ @ & ~ { } and the escape \ itself) gets a
/// backslash, so that it prints literally ("shear_peak" printed "shear" with a subscript "p" before
/// session 32, an item of session 31's audit). For names only: the project's own labels use the
/// markup on purpose (N_s, p_x, sigma_1). (calibration/analysis until session 32; here so that the
/// DEM's figures use it too.)
inline std::string gnuplot_literal(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    if (c == '\\' || c == '^' || c == '_' || c == '@' || c == '&' || c == '~' || c == '{' || c == '}') out += '\\';
    out += c;
  }
  return out;
}

}  // namespace microplast
