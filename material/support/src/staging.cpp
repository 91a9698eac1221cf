#include "microplast/support/staging.hpp"

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

namespace microplast {

namespace fs = std::filesystem;

StagingFolder::StagingFolder(const fs::path& out, const std::string& prefix) {
  fs::path o = fs::absolute(out).lexically_normal();
  if (o.filename().empty()) o = o.parent_path();
  out_ = o;
  std::error_code ec;
  // OUT and the ancestors this run creates, removed again if it fails (innermost first)
  for (fs::path a = out_; !a.empty() && !fs::exists(a, ec); a = a.parent_path()) {
    created_.push_back(a);
    if (a == a.parent_path()) break;
  }
  fs::create_directories(out_);
  dir_ = unique_dir(prefix);
}

StagingFolder::~StagingFolder() {
  std::error_code ec;
  fs::remove_all(dir_, ec);
  if (!committed_)
    for (const auto& a : created_) fs::remove(a, ec);  // (only if empty; innermost first)
}

fs::path StagingFolder::unique_dir(const std::string& prefix) const {
  std::string t = (out_ / (prefix + "XXXXXX")).string();
  if (!::mkdtemp(t.data()))
    throw std::runtime_error("cannot create a staging folder in '" + out_.string() + "': " + std::strerror(errno));
  return t;
}

void StagingFolder::commit() {
  std::vector<fs::path> files, moved;  // relative paths
  try {
    for (const auto& e : fs::recursive_directory_iterator(dir_)) {
      const fs::path rel = fs::relative(e.path(), dir_);
      if (e.is_directory()) fs::create_directories(out_ / rel);
      else files.push_back(rel);
    }
    for (const auto& rel : files) {
      fs::rename(dir_ / rel, out_ / rel);
      moved.push_back(rel);
    }
  } catch (...) {
    std::error_code ec;
    for (const auto& rel : moved) fs::rename(out_ / rel, dir_ / rel, ec);
    throw;
  }
  committed_ = true;
}

}  // namespace microplast
