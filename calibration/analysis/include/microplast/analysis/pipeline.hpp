#pragma once
// From a folder of DEM output to the calibration file and the figures.
//
// The folder holds a manifest.json (see docs/calibration.md):
//   { "source": "dem", "scenario": "...", "seed": 1, "disks": 5651,
//     "p_ref": 50e3, "ncl_p_min": 100e3,
//     "isotropic": [ {"series": "iso.csv", "p_starts": [5e3, 20e3, 50e3, 100e3, 200e3]}, ... ],
//     "cycles": "iso_cycles.csv",
//     "shear": [ {"series": "shear_p50.csv", "snapshots": ["s0.contacts.csv", "s1.contacts.csv", ...]}, ... ] }
// Paths are relative to the manifest. The first snapshot of a shear run is its
// hydrostatic reference. run_calibration() writes <out>/calibration.json,
// <out>/fits/*.csv (every number behind every figure) and <out>/figures/*.png.
// draw_figures() redraws the PNGs from a fits folder alone (seconds).
#include <filesystem>
#include <string>
#include <vector>

#include "microplast/analysis/calibration_file.hpp"

namespace microplast::analysis {

struct PipelineOptions {
  std::filesystem::path manifest;
  std::filesystem::path out;
  bool figures = true;
  double pair_analysis_p = 50e3;  ///< shear run (closest p) used for Figs. 6-9
  bool verbose = true;
};

struct PipelineResult {
  Calibration calibration;
  std::vector<std::string> written;   ///< files written (relative to out)
  std::vector<std::string> warnings;  ///< what could not be measured and what was done instead
};

PipelineResult run_calibration(const PipelineOptions& options);

/// Renders every figure whose CSV exists in `fits_dir` into `figure_dir`.
/// Returns the PNGs written; messages of failed renders go to `warnings`.
std::vector<std::string> draw_figures(const std::filesystem::path& fits_dir,
                                      const std::filesystem::path& figure_dir,
                                      std::vector<std::string>* warnings);

}  // namespace microplast::analysis
