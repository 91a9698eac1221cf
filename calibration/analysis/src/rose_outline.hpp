#pragma once
// The outline of a 10-degree rose for gnuplot's polar mode, shared by the pipeline's figures
// (fig06, fig07) and microplast-calibrate's `fabric` roses (private to calibration/analysis: src/
// and tools/; defined in fabric.cpp). gnuplot 5.4 refuses the 'steps' style in polar mode ("This
// plot style is not available in polar mode"): each bin is drawn as an arc from its lower to its
// upper edge (five rows, 2.5 degrees apart) with 'lines', and consecutive bins meet in a radial
// step at their common edge.
#include <array>
#include <string>
#include <vector>

#include "microplast/analysis/fabric.hpp"
#include "microplast/support/csv.hpp"

namespace microplast::analysis {

/// Columns angle_deg (the arc's angle), centre_deg (its bin's centre), then one column per name
/// with that rose's count of the bin; 5 rows per bin, kRoseBins bins. Draw with "lines".
CsvTable rose_table(const std::vector<std::string>& names, const std::vector<std::array<double, kRoseBins>>& n);

}  // namespace microplast::analysis
