// Helpers shared by the DEM test files.
#pragma once

#include <filesystem>
#include <string>

namespace microplast::dem::test {

/// An empty folder <tmp>/microplast_dem_<suite>_<name> (removed first if it exists).
inline std::filesystem::path fresh_tmpdir(const std::string& suite, const std::string& name) {
  const std::filesystem::path p = std::filesystem::temp_directory_path() / ("microplast_dem_" + suite + "_" + name);
  std::filesystem::remove_all(p);
  std::filesystem::create_directories(p);
  return p;
}

}  // namespace microplast::dem::test
