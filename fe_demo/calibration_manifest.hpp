// The shearing runs listed in a calibration manifest (docs/calibration.md), for the
// chart's --dem-manifest: kept out of biaxial.cc so that the JSON reader is compiled
// apart from deal.II.
#pragma once

#include <filesystem>
#include <vector>

namespace microplast::fe
{
  struct ManifestSeries
  {
    std::string           field;  // "shear[k].series": the entry, for messages
    std::filesystem::path series; // resolved against the manifest's folder; exists
  };

  // The "series" of every "shear" entry of `manifest` (an entry is a file name or
  // an object with "series"), in the manifest's order. InputError naming the
  // manifest and the field if it cannot be read, is not JSON, has no "shear"
  // list, or an entry names no file or a missing one.
  std::vector<ManifestSeries> manifest_shear_series(const std::filesystem::path &manifest);
} // namespace microplast::fe
