#pragma once
// Tables of doubles with named columns: the one CSV format of the project.
// The DEM time series, the material-point driver and the FE demo all write
// through this class, with the column names of docs/csv_schema.md, so that
// calibration compares like with like.
#include <cstddef>
#include <filesystem>
#include <initializer_list>
#include <map>
#include <string>
#include <vector>

namespace microplast {

/// A path as recorded in provenance comments: an absolute path inside the
/// repository this library was built from becomes repository-relative
/// ("calibration/data/x.csv"), any other absolute path its file name
/// ("curve.csv", e.g. for /tmp/run/curve.csv); a relative path is kept.
std::string provenance_path(const std::filesystem::path& path);

class CsvTable {
 public:
  CsvTable() = default;
  explicit CsvTable(std::vector<std::string> columns);

  const std::vector<std::string>& columns() const { return columns_; }
  std::size_t n_rows() const { return rows_.size(); }
  std::size_t n_columns() const { return columns_.size(); }

  /// Appends a row; throws std::invalid_argument if its size differs from the
  /// number of columns.
  void add_row(std::vector<double> row);
  void add_row(std::initializer_list<double> row) { add_row(std::vector<double>(row)); }

  const std::vector<double>& row(std::size_t i) const { return rows_.at(i); }
  double at(std::size_t row, const std::string& column) const;
  /// Index of a column; throws std::out_of_range naming the column if absent.
  std::size_t column_index(const std::string& name) const;
  bool has_column(const std::string& name) const;
  /// Copy of one column.
  std::vector<double> column(const std::string& name) const;

  /// Free-form "# key: value" lines written before the header (provenance).
  /// A value that is an absolute path is written through provenance_path():
  /// relative to the repository if it lies inside it, else its file name, so
  /// committed CSVs never record temporary folders (/tmp/...).
  void set_comment(const std::string& key, const std::string& value) { comments_[key] = value; }
  const std::map<std::string, std::string>& comments() const { return comments_; }

  /// Writes atomically (temporary file + rename) with 17 significant digits.
  /// Throws std::runtime_error naming the column and row if any value is not
  /// finite: the project never writes NaN.
  void write(const std::filesystem::path& path) const;

  /// Reads a file written by write() (or any comma-separated file with one
  /// header line; lines starting with '#' before it are kept as comments).
  /// Throws microplast::InputError naming the file and the bad line/column.
  static CsvTable read(const std::filesystem::path& path);

 private:
  std::vector<std::string> columns_;
  std::vector<std::vector<double>> rows_;
  std::map<std::string, std::string> comments_;
};

/// The first token of a comment value that prints a non-finite double ("nan", "-nan", "inf",
/// "-inf", "nan(0x8000)"), "" if none. The delimiters are those of the project's comments
/// ("a=1 b=2", "[0.1, 0.2]", "x: 3; y: 4"); capitalised words ("silent NaN" in a legend) are
/// prose, not printed numbers. CsvTable::write refuses a comment that has one.
std::string non_finite_token(const std::string& value);

/// The stage names of a DEM time series: its "# stages: 0=prep 1=iso_5kPa ..." comment
/// (docs/csv_schema.md) as name -> the `stage` column's value; empty when the comment is
/// absent. Throws microplast::InputError(file, "stages", ...) naming a token that is not
/// <integer >= 0>=<name>, or a name given twice.
std::map<std::string, int> stage_names(const CsvTable& table, const std::string& file);

}  // namespace microplast
