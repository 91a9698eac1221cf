#pragma once
// Files are never left half-written: content goes to "<name>.tmp.<pid>" in
// the same directory, is flushed, then renamed over the target (rename(2) is
// atomic on POSIX file systems).
#include <filesystem>
#include <functional>
#include <iosfwd>
#include <string>

namespace microplast {

/// Calls `write(stream)` on a temporary file next to `path`, then renames it
/// to `path`. Creates missing parent directories. Throws std::runtime_error
/// (and removes the temporary) if writing fails or `write` throws.
void write_file_atomically(const std::filesystem::path& path,
                           const std::function<void(std::ostream&)>& write,
                           bool binary = false);

/// Convenience: writes `content` atomically.
void write_text_atomically(const std::filesystem::path& path, const std::string& content);

/// Why `dir` cannot be (or be made) the directory a program writes its outputs into, or "" if it can: it is
/// empty, or it or its nearest existing ancestor is a file ("cannot be made a directory: 'a' is an existing
/// file"). Nothing is made; callers put it in an InputError naming their own field, or in a CLI11 option:
/// `->check(microplast::output_folder_problem)` (a ValidationError, "--out: <reason>", exit 2).
std::string output_folder_problem(const std::string& dir);

/// The same for an output file: it is empty, names no file ("'out/' names a directory, not a file"), is an
/// existing directory, or its folder cannot be made ("'a/x.csv': 'a' cannot be made a directory: it is an
/// existing file"). A file of that name is not a problem (it is replaced).
std::string output_file_problem(const std::string& file);

}  // namespace microplast
