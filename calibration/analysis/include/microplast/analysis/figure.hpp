#pragma once
// Figures of the analysis are drawn with microplast::render_png (support
// library); this header adds the one series builder both the pipeline and
// microplast-calibrate use.
#include <filesystem>
#include <string>
#include <utility>

#include "microplast/support/plot.hpp"

namespace microplast::analysis {

/// A plotted series: CSV file, x and y columns (or gnuplot expressions),
/// legend title, gnuplot style, extra clause, right-hand axis.
inline microplast::PlotSeries S(std::filesystem::path data, std::string x, std::string y, std::string title,
                                std::string style, std::string extra = "", bool y2 = false) {
  microplast::PlotSeries s;
  s.data = std::move(data);
  s.x = std::move(x);
  s.y = std::move(y);
  s.title = std::move(title);
  s.style = std::move(style);
  s.extra = std::move(extra);
  s.y2 = y2;
  return s;
}

/// `text` (a file name, a label a user gave) as it must be written into a title or legend of
/// render_png, whose terminal is 'enhanced' and whose strings are single-quoted: every markup
/// character of gnuplot's enhanced text (^ _ @ & ~ { } and the escape \ itself) gets a backslash,
/// so that it prints literally ("shear_peak" printed "shear" with a subscript "p" before session 32,
/// an item of session 31's audit). For names only: the project's own labels use the markup on
/// purpose (N_s, p_x).
inline std::string gnuplot_literal(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    if (c == '\\' || c == '^' || c == '_' || c == '@' || c == '&' || c == '~' || c == '{' || c == '}') out += '\\';
    out += c;
  }
  return out;
}

}  // namespace microplast::analysis
