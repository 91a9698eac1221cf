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

/// An empty argument (`--seed ''`, or `--seed "$SEED"` in a script where SEED is unset) is refused: CLI11 takes
/// it as the option's default without a word (until session 38 `microplast-dem --seed ''` ran the preset's seed and
/// `--threads ''` one thread). Throws `ValidationError(option, message)` (CLI::ValidationError) naming the option
/// before it, so that command_line_exit_code prints it as CLI11's own errors and exits 2. Call it inside the try
/// around app.parse:
///   try { refuse_empty_arguments<CLI::ValidationError>(argc, argv); app.parse(argc, argv); } catch ...
template <class ValidationError>
void refuse_empty_arguments(int argc, const char* const* argv) {
  for (int i = 1; i < argc; ++i)
    if (argv[i][0] == '\0') {
      const std::string before = argv[i - 1];
      throw ValidationError(i > 1 && before.size() > 1 && before[0] == '-' ? before : "argument " + std::to_string(i),
                            "an empty value; give a value or leave the option out");
    }
}

/// Version of this build, e.g. "0.1.0+abc123" (`git describe --always --dirty` when the
/// library was built, "+unknown" outside a git checkout), for provenance. Defined in a
/// source generated at every build (cmake/write_version.cmake).
const char* version_string();

}  // namespace microplast
