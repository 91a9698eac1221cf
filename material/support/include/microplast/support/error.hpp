#pragma once
// Input errors that say where: the file, the field and the allowed range.
// Programs catch InputError at main(), print what() and exit non-zero.
#include <stdexcept>
#include <string>

namespace microplast {

class InputError : public std::runtime_error {
 public:
  /// `file`: the input file (or "command line"); `field`: the offending entry;
  /// `message`: what is wrong, including the allowed range.
  InputError(const std::string& file, const std::string& field, const std::string& message)
      : std::runtime_error(file + ": field '" + field + "': " + message),
        file_(file), field_(field) {}
  const std::string& file() const { return file_; }
  const std::string& field() const { return field_; }

 private:
  std::string file_, field_;
};

/// Version of this build, e.g. "0.1.0+abc123" (`git describe --always --dirty` when the
/// library was built, "+unknown" outside a git checkout), for provenance. Defined in a
/// source generated at every build (cmake/write_version.cmake).
const char* version_string();

}  // namespace microplast
