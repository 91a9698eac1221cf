#pragma once
// A staging folder for a program's outputs: they are written into STAGE, a folder made exclusively
// (mkdtemp) inside OUT, and moved into OUT only by commit(), so that a run refused or failed half-way
// leaves OUT as it was. STAGE lies inside OUT (through a symlinked OUT too), so every move is a rename
// within one file system, and a folder a killed run left behind is never taken for this run's.
// Used by `microplast-calibrate run` (which also moves an earlier run's outputs aside around commit())
// and by `microplast-fe-biaxial chart` / `newton-chart`.
#include <filesystem>
#include <string>
#include <vector>

namespace microplast {

class StagingFolder {
 public:
  /// Makes OUT (and the ancestors it lacks) and STAGE = OUT/<prefix>XXXXXX. OUT must be a folder or absent
  /// (the caller refuses a file, naming its own option).
  StagingFolder(const std::filesystem::path& out, const std::string& prefix);
  StagingFolder(const StagingFolder&) = delete;
  StagingFolder& operator=(const StagingFolder&) = delete;
  /// Removes STAGE, and unless committed the folders the constructor made (only if empty; innermost first).
  ~StagingFolder();
  const std::filesystem::path& dir() const { return dir_; }  ///< STAGE
  const std::filesystem::path& out() const { return out_; }  ///< OUT, absolute
  /// Another folder made exclusively inside OUT (`prefix` + XXXXXX).
  std::filesystem::path unique_dir(const std::string& prefix) const;
  /// Moves every file of STAGE to the same relative path in OUT (subfolders made; a file of the same name
  /// replaced); if a move fails, the files moved so far go back into STAGE and the error is rethrown.
  void commit();

 private:
  std::filesystem::path out_, dir_;
  std::vector<std::filesystem::path> created_;
  bool committed_ = false;
};

}  // namespace microplast
