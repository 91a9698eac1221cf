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

/// The exit code of a command-line error that CLI11 found: `app.exit(e)` prints CLI11's message;
/// --help and --version (CLI11's 0) exit 0, every other error is an input error and exits 2, as an
/// InputError does (CLI11's own codes 104-114 until session 31). A template so that this header
/// needs no CLI11:
///   try { app.parse(argc, argv); } catch (const CLI::ParseError& e) { return command_line_exit_code(app, e); }
template <class App, class ParseError>
int command_line_exit_code(App& app, const ParseError& e) {
  return app.exit(e) == 0 ? 0 : 2;
}

/// Version of this build, e.g. "0.1.0+abc123" (`git describe --always --dirty` when the
/// library was built, "+unknown" outside a git checkout), for provenance. Defined in a
/// source generated at every build (cmake/write_version.cmake).
const char* version_string();

}  // namespace microplast
