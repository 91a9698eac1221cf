// The series file that one entry of a calibration manifest names (docs/calibration.md).
// One rule for the calibration pipeline (calibration/analysis, load_series) and for
// fe_demo's chart (--dem-manifest): until session 13 each had its own copy of it.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "microplast/support/error.hpp"

namespace microplast {

/// The file name an entry names: the entry itself when it is a string, else its "series"
/// member (an object {"series": file, ...}). `field` is the entry's place in the manifest
/// (e.g. "shear[1]"), used in the messages. Throws InputError naming `manifest_file` and
/// the field when an object has no "series", or the name is not a non-empty string. The
/// name is returned as written; it is resolved against the manifest's folder by the caller.
inline std::string manifest_entry_series(const nlohmann::json& entry, const std::string& manifest_file,
                                         const std::string& field) {
  const bool object = entry.is_object();
  if (object && !entry.contains("series")) throw InputError(manifest_file, field + ".series", "is required");
  const nlohmann::json& name = object ? entry["series"] : entry;
  if (!name.is_string() || name.get<std::string>().empty())
    throw InputError(manifest_file, object ? field + ".series" : field, "must be the file name of a DEM time series");
  return name.get<std::string>();
}

}  // namespace microplast
