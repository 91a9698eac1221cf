#include "microplast/support/csv.hpp"

#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "microplast/support/atomic_file.hpp"
#include "microplast/support/error.hpp"

namespace microplast {

CsvTable::CsvTable(std::vector<std::string> columns) : columns_(std::move(columns)) {
  for (const auto& c : columns_)
    if (c.empty() || c.find_first_of(",\n\"") != std::string::npos)
      throw std::invalid_argument("CsvTable: bad column name '" + c + "'");
}

void CsvTable::add_row(std::vector<double> row) {
  if (row.size() != columns_.size())
    throw std::invalid_argument("CsvTable::add_row: row has " + std::to_string(row.size()) +
                                " values for " + std::to_string(columns_.size()) + " columns");
  rows_.push_back(std::move(row));
}

std::size_t CsvTable::column_index(const std::string& name) const {
  for (std::size_t i = 0; i < columns_.size(); ++i)
    if (columns_[i] == name) return i;
  throw std::out_of_range("CsvTable: no column '" + name + "'");
}

bool CsvTable::has_column(const std::string& name) const {
  for (const auto& c : columns_)
    if (c == name) return true;
  return false;
}

double CsvTable::at(std::size_t r, const std::string& column) const {
  return rows_.at(r)[column_index(column)];
}

std::vector<double> CsvTable::column(const std::string& name) const {
  const std::size_t j = column_index(name);
  std::vector<double> out;
  out.reserve(rows_.size());
  for (const auto& r : rows_) out.push_back(r[j]);
  return out;
}

std::string provenance_path(const std::filesystem::path& path) {
  namespace fs = std::filesystem;
  if (!path.is_absolute()) return path.string();
  std::error_code ec;
  const fs::path p = fs::weakly_canonical(path, ec).lexically_normal();
  const fs::path root = fs::weakly_canonical(fs::path(MICROPLAST_SOURCE_DIR), ec).lexically_normal();
  const fs::path rel = (ec ? path : p).lexically_relative(root);
  if (!ec && !rel.empty() && *rel.begin() != "..") return rel.string();
  return path.filename().string();
}

std::string non_finite_token(const std::string& value) {
  const std::string delimiters = " \t,;=:()[]{}";
  std::size_t i = 0;
  while (i < value.size()) {
    const std::size_t a = value.find_first_not_of(delimiters, i);
    if (a == std::string::npos) break;
    std::size_t b = value.find_first_of(" \t,;=:[]{}", a);
    if (b == std::string::npos) b = value.size();
    std::string t = value.substr(a, b - a);
    std::string u = t;
    if (!u.empty() && (u.front() == '-' || u.front() == '+')) u.erase(0, 1);
    if (u.size() > 4 && u.starts_with("nan(") && u.back() == ')') u = "nan";
    while (!u.empty() && u.back() == ')') u.pop_back();
    if (u == "nan" || u == "inf" || u == "infinity") return t;
    i = b;
  }
  return {};
}

void CsvTable::write(const std::filesystem::path& path) const {
  for (const auto& [k, v] : comments_) {
    if (k.empty() || k.find_first_of(":\n\r") != std::string::npos || v.find_first_of("\n\r") != std::string::npos)
      throw std::runtime_error("refusing to write '" + path.string() + "': comment '" + k +
                               "' has an empty key, a ':' in its key or a line break (one '# key: value' line each)");
    const std::string t = non_finite_token(v);
    if (!t.empty())
      throw std::runtime_error("refusing to write '" + path.string() + "': comment '" + k + "' holds the non-finite number '" +
                               t + "' (" + v + ")");
  }
  for (std::size_t r = 0; r < rows_.size(); ++r)
    for (std::size_t j = 0; j < columns_.size(); ++j)
      if (!std::isfinite(rows_[r][j]))
        throw std::runtime_error("refusing to write '" + path.string() + "': column '" +
                                 columns_[j] + "' row " + std::to_string(r) + " is not finite");
  write_file_atomically(path, [&](std::ostream& out) {
    for (const auto& [k, v] : comments_)
      out << "# " << k << ": " << (!v.empty() && v.front() == '/' ? provenance_path(v) : v) << '\n';
    for (std::size_t j = 0; j < columns_.size(); ++j) out << (j ? "," : "") << columns_[j];
    out << '\n';
    char buf[32];
    for (const auto& r : rows_) {
      for (std::size_t j = 0; j < r.size(); ++j) {
        std::snprintf(buf, sizeof buf, "%.17g", r[j]);
        if (j) out << ',';
        out << buf;
      }
      out << '\n';
    }
  });
}

CsvTable CsvTable::read(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path.string(), "(file)", "cannot open for reading");
  std::string line;
  std::map<std::string, std::string> comments;
  std::vector<std::string> header;
  std::size_t line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty()) continue;
    if (line[0] == '#') {
      const auto colon = line.find(':');
      if (colon != std::string::npos && line.size() > 2) {
        std::string key = line.substr(1, colon - 1), value = line.substr(colon + 1);
        auto trim = [](std::string& s) {
          s.erase(0, s.find_first_not_of(" \t"));
          s.erase(s.find_last_not_of(" \t\r") + 1);
        };
        trim(key);
        trim(value);
        comments[key] = value;
      }
      continue;
    }
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) {
      cell.erase(0, cell.find_first_not_of(" \t"));
      cell.erase(cell.find_last_not_of(" \t\r") + 1);
      header.push_back(cell);
    }
    break;
  }
  if (header.empty()) throw InputError(path.string(), "(header)", "no header line found");
  CsvTable table(header);
  table.comments_ = std::move(comments);
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty() || line[0] == '#') continue;
    std::vector<double> row;
    row.reserve(header.size());
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) {
      char* end = nullptr;
      const double v = std::strtod(cell.c_str(), &end);
      if (end == cell.c_str())
        throw InputError(path.string(),
                         row.size() < header.size() ? header[row.size()] : std::string("?"),
                         "line " + std::to_string(line_no) + ": '" + cell + "' is not a number");
      row.push_back(v);
    }
    if (row.size() != header.size())
      throw InputError(path.string(), "(row)",
                       "line " + std::to_string(line_no) + " has " + std::to_string(row.size()) +
                           " values, header has " + std::to_string(header.size()));
    table.rows_.push_back(std::move(row));
  }
  return table;
}

std::map<std::string, int> stage_names(const CsvTable& table, const std::string& file) {
  std::map<std::string, int> names;
  const auto it = table.comments().find("stages");
  if (it == table.comments().end()) return names;
  std::istringstream in(it->second);
  std::string token;
  while (in >> token) {
    const auto eq = token.find('=');
    const std::string number = eq == std::string::npos ? token : token.substr(0, eq);
    const std::string name = eq == std::string::npos ? std::string() : token.substr(eq + 1);
    char* end = nullptr;
    const long v = std::strtol(number.c_str(), &end, 10);
    if (eq == std::string::npos || number.empty() || *end != '\0' || v < 0 || v > 1000000 || name.empty())
      throw InputError(file, "stages", "comment token '" + token + "' is not <stage number>=<name> (e.g. '# stages: 0=prep 1=shear')");
    if (!names.emplace(name, static_cast<int>(v)).second)
      throw InputError(file, "stages", "comment names stage '" + name + "' twice");
  }
  return names;
}

}  // namespace microplast
