#include "calibration_manifest.hpp"

#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "microplast/support/error.hpp"
#include "microplast/support/manifest_entry.hpp"

namespace microplast::fe
{
  std::vector<ManifestSeries> manifest_shear_series(const std::filesystem::path &manifest)
  {
    const std::string mf = manifest.string();
    std::ifstream     in(manifest);
    if (!in)
      throw InputError(mf, "--dem-manifest", "cannot be read");
    nlohmann::json m;
    try
      {
        m = nlohmann::json::parse(in);
      }
    catch (const nlohmann::json::exception &e)
      {
        throw InputError(mf, "--dem-manifest", std::string("not valid JSON: ") + e.what());
      }
    if (!m.is_object() || !m.contains("shear") || !m["shear"].is_array())
      throw InputError(mf, "shear", "must be the list of shearing runs (docs/calibration.md)");
    std::vector<ManifestSeries> out;
    for (std::size_t k = 0; k < m["shear"].size(); ++k)
      {
        const std::string           entry  = "shear[" + std::to_string(k) + "]";
        const std::string           field  = entry + ".series";
        const std::filesystem::path series = manifest.parent_path() / manifest_entry_series(m["shear"][k], mf, entry);
        if (!std::filesystem::is_regular_file(series))
          throw InputError(mf, field, "no such file: " + series.string());
        out.push_back({field, series});
      }
    return out;
  }
} // namespace microplast::fe
