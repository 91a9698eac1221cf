#include "microplast/support/atomic_file.hpp"

#include <unistd.h>

#include <fstream>
#include <stdexcept>
#include <system_error>

namespace microplast {

std::string output_folder_problem(const std::string& dir_name) {
  namespace fs = std::filesystem;
  const fs::path dir(dir_name);
  if (dir.empty()) return "must be a directory path, not empty ('.' for the working directory)";
  std::error_code ec;
  for (fs::path q = dir; !q.empty(); q = q.parent_path()) {
    if (fs::exists(q, ec)) {
      if (!fs::is_directory(q, ec)) {
        // (appended piece by piece: g++ 12's -Wrestrict misreads "'" + std::string here)
        std::string why = "'";
        why.append(dir.string()).append("' cannot be made a directory: ");
        if (q == dir)
          why.append("it is");
        else
          why.append("'").append(q.string()).append("' is");
        return why.append(" an existing file");
      }
      break;
    }
    if (q == q.parent_path()) break;
  }
  return "";
}

std::string output_file_problem(const std::string& file_name) {
  namespace fs = std::filesystem;
  const fs::path file(file_name);
  if (file.empty()) return "must be a file path, not empty";
  const fs::path name = file.filename();
  std::error_code ec;
  if (name.empty() || name == "." || name == ".." || fs::is_directory(file, ec)) {
    std::string why = "'";
    return why.append(file.string()).append("' names a directory, not a file");
  }
  const std::string folder = file.has_parent_path() ? output_folder_problem(file.parent_path().string()) : "";
  if (folder.empty()) return folder;
  std::string why = "'";
  return why.append(file.string()).append("': ").append(folder);
}

void write_file_atomically(const std::filesystem::path& path,
                           const std::function<void(std::ostream&)>& write, bool binary) {
  namespace fs = std::filesystem;
  if (path.has_parent_path()) fs::create_directories(path.parent_path());
  fs::path tmp = path;
  tmp += ".tmp." + std::to_string(::getpid());
  try {
    {
      std::ofstream out(tmp, binary ? std::ios::binary | std::ios::trunc : std::ios::trunc);
      if (!out) throw std::runtime_error("cannot open '" + tmp.string() + "' for writing");
      write(out);
      out.flush();
      if (!out) throw std::runtime_error("write to '" + tmp.string() + "' failed");
    }
    fs::rename(tmp, path);
  } catch (...) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw;
  }
}

void write_text_atomically(const std::filesystem::path& path, const std::string& content) {
  write_file_atomically(path, [&](std::ostream& out) { out << content; });
}

}  // namespace microplast
