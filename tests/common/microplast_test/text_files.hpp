// Helpers shared by the test suites that edit a shipped input file: read it, change one entry,
// write the copy. Header-only; every suite registered with microplast_add_gtest() sees
// tests/common on its include path.
#pragma once

#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

namespace microplast_test {

/// The whole text of a file; throws (the test then fails naming the file) if it cannot be read.
inline std::string read_text(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error("cannot read " + file.string());
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

/// `text` with its only occurrence of `from` replaced by `to`; throws if `from` does not occur
/// exactly once (an edit that silently did nothing would make the test vacuous).
inline std::string replace_once(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  if (at == std::string::npos || text.find(from, at + 1) != std::string::npos)
    throw std::runtime_error("'" + from + "' does not occur exactly once");
  return text.replace(at, from.size(), to);
}

/// Writes a copy of the model file `source` at `copy` with its integrator set to `integrator`
/// (the shipped file must name "implicit_backward_euler" exactly once).
inline void copy_with_integrator(const std::filesystem::path& source, const std::filesystem::path& copy,
                                 const std::string& integrator) {
  std::ofstream(copy) << replace_once(read_text(source), "\"implicit_backward_euler\"", "\"" + integrator + "\"");
}

}  // namespace microplast_test
