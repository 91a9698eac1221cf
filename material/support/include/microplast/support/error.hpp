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

/// Version of this build, e.g. "0.1.0+abc123" (git describe), for provenance.
inline const char* version_string() { return MICROPLAST_VERSION_STRING; }

}  // namespace microplast
