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

// (gnuplot_literal, for names in titles: microplast/support/plot.hpp, found here through the
// enclosing namespace microplast)

}  // namespace microplast::analysis
