#pragma once
// CSV + PNG of every chart of issue 7 (PNG through microplast::render_png).
#include <filesystem>
#include <string>
#include <vector>

#include "microplast/support/csv.hpp"
#include "microplast/support/plot.hpp"

namespace microplast::accuracy {

/// Contour segments of a scalar on a regular grid (marching squares), for
/// levels `levels`: columns x1, y1, x2, y2, level. `table` holds one value per
/// grid point, ordered with y fastest (as iso_error_map writes them).
CsvTable contour_segments(const CsvTable& table, const std::string& x, const std::string& y,
                          const std::string& value, const std::vector<double>& levels);

/// Rows of `table` whose column `column` equals `value`.
CsvTable select_rows(const CsvTable& table, const std::string& column, double value);

/// Work-precision chart (error vs CPU time, log-log) from work_precision().
void write_work_precision_chart(const CsvTable& table, const std::filesystem::path& csv,
                                const std::string& title);
/// The PNG (and .gp) of a work-precision CSV already written (replot).
void plot_work_precision_chart(const CsvTable& table, const std::filesystem::path& csv,
                               const std::string& title);

/// Iso-error map (log10 error %, with 1/5/10/50 % contours) and failure map
/// (outcome classes and iteration counts) of iso_error_map() output; writes
/// <stem>_<integrator>.csv, <stem>_<integrator>_contours.csv,
/// <stem>_iso_error.png and <stem>_failure.png.
void write_map_charts(const CsvTable& table, const std::filesystem::path& stem,
                      const std::string& title, const std::vector<std::pair<int, double>>& integrators,
                      const std::vector<std::string>& labels);

/// Eq. (10) as written against the smooth form (naive_versus_smooth()).
void write_naive_chart(const CsvTable& table, const std::filesystem::path& csv);

/// Title and axis labels of one panel.
struct PanelAxes {
  std::string title, xlabel, ylabel;
};

/// One row of two log-log panels under one title (the work-precision and the
/// fade-cost charts): both axes logarithmic, `commands` (key, tic format) in
/// each panel; the caller adds the series to panels[0] and panels[1].
Figure two_log_panel_figure(const std::string& title, int width_px, int height_px, const PanelAxes& left,
                            const PanelAxes& right, const std::vector<std::string>& commands);

/// Renders and reports (stderr) a failure of gnuplot without aborting.
void render_or_warn(const Figure& figure, const std::filesystem::path& png);

}  // namespace microplast::accuracy
