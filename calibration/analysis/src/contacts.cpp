#include "microplast/analysis/contacts.hpp"

#include <cmath>
#include <cstdlib>
#include <unordered_map>

#include "microplast/support/csv.hpp"
#include "microplast/support/error.hpp"
#include "microplast/support/format.hpp"
#include "microplast/support/numbers.hpp"

namespace microplast::analysis {

namespace {
const std::vector<std::string> kContactColumns = {"id_i", "id_j", "alpha_deg", "branch_length",
                                                  "f_n",  "f_t",  "sliding"};
const std::vector<std::string> kParticleColumns = {"id", "x", "y", "r", "vx", "vy", "omega"};

std::string where(std::size_t row) { return "row " + std::to_string(row + 1); }

// An id: an integer in [0, 2^53) (since session 40; until then any integral double passed, and an id of 1e300
// was converted to int64_t, which is undefined, and read as a contact of some particle)
bool is_id(double v) { return is_whole_number(v, 0, kExactIntegerLimit - 1); }
}  // namespace

double ContactSnapshot::number(const std::string& key) const {
  auto it = meta.find(key);
  if (it == meta.end())
    throw InputError(source.empty() ? "(snapshot)" : source, key,
                     "header comment '# " + key + ": <number>' is missing");
  char* end = nullptr;
  const double v = std::strtod(it->second.c_str(), &end);
  if (end == it->second.c_str() || !std::isfinite(v))
    throw InputError(source.empty() ? "(snapshot)" : source, key,
                     "'" + it->second + "' is not a finite number");
  return v;
}

double ContactSnapshot::number_or(const std::string& key, double fallback) const {
  return meta.count(key) ? number(key) : fallback;
}

std::size_t ContactSnapshot::n_particles() const {
  // (at most 1e9, the manifest's bound of disks: until session 38 '# n_particles: 1e300' passed, its conversion
  // to an integer is undefined, and `fabric` ended in a not-finite Z refused when its summary was written)
  constexpr double kMaxParticles = 1e9;
  const double n = number("n_particles");
  if (!is_whole_number(n, 1, kMaxParticles))
    throw InputError(source.empty() ? "(snapshot)" : source, "n_particles",
                     "must be a positive integer, at most 1e9 (got " + format_g(n) + ")");
  return static_cast<std::size_t>(n);
}

double ContactSnapshot::coordination() const {
  return 2.0 * static_cast<double>(contacts.size()) / static_cast<double>(n_particles());
}

std::optional<std::pair<std::size_t, std::size_t>> repeated_contact_pair(const std::vector<Contact>& contacts) {
  std::unordered_map<ContactPair, std::size_t, ContactPairHash> first;
  first.reserve(contacts.size());
  for (std::size_t k = 0; k < contacts.size(); ++k) {
    const auto [it, fresh] = first.emplace(pair_of(contacts[k]), k);
    if (!fresh) return std::pair{it->second, k};
  }
  return std::nullopt;
}

double direction_deg(double angle_deg) {
  double a = std::fmod(angle_deg, 180.0);
  if (a < 0) a += 180.0;
  if (a >= 180.0) a -= 180.0;
  return a;
}

double line_difference_deg(double a_deg, double b_deg) {
  double d = std::fmod(a_deg - b_deg + 90.0, 180.0);
  if (d < 0) d += 180.0;
  d -= 90.0;
  if (d >= 90.0) d -= 180.0;
  return d;
}

ContactSnapshot read_contact_snapshot(const std::filesystem::path& path) {
  const CsvTable t = CsvTable::read(path);
  const std::string file = path.string();
  for (const auto& c : kContactColumns)
    if (!t.has_column(c))
      throw InputError(file, c, "column is missing (expected id_i,id_j,alpha_deg,branch_length,f_n,f_t,sliding)");
  ContactSnapshot s;
  s.source = file;
  s.meta = t.comments();
  std::size_t idx[7];
  for (int k = 0; k < 7; ++k) idx[k] = t.column_index(kContactColumns[k]);
  s.contacts.reserve(t.n_rows());
  for (std::size_t r = 0; r < t.n_rows(); ++r) {
    const auto& row = t.row(r);
    Contact c;
    const double id_i = row[idx[0]], id_j = row[idx[1]];
    if (!is_id(id_i)) throw InputError(file, "id_i", where(r) + ": must be an integer in [0, 2^53)");
    if (!is_id(id_j)) throw InputError(file, "id_j", where(r) + ": must be an integer in [0, 2^53)");
    if (id_i == id_j) throw InputError(file, "id_j", where(r) + ": a particle cannot touch itself");
    c.id_i = static_cast<std::int64_t>(id_i);
    c.id_j = static_cast<std::int64_t>(id_j);
    c.alpha_deg = row[idx[2]];
    if (!(c.alpha_deg >= 0.0 && c.alpha_deg < 180.0))
      throw InputError(file, "alpha_deg", where(r) + ": " + format_exact(c.alpha_deg) +
                                              " is outside [0, 180)");  // %f printed -1e-07 as -0.000000
    c.branch_length = row[idx[3]];
    if (!(c.branch_length > 0) || !std::isfinite(c.branch_length))
      throw InputError(file, "branch_length", where(r) + ": must be > 0");
    c.f_n = row[idx[4]];
    if (!(c.f_n >= 0) || !std::isfinite(c.f_n))
      throw InputError(file, "f_n", where(r) + ": must be finite and >= 0");
    c.f_t = row[idx[5]];
    if (!std::isfinite(c.f_t)) throw InputError(file, "f_t", where(r) + ": must be finite");
    const double sl = row[idx[6]];
    if (sl != 0.0 && sl != 1.0) throw InputError(file, "sliding", where(r) + ": must be 0 or 1");
    c.sliding = sl == 1.0;
    s.contacts.push_back(c);
  }
  // (since session 39) each pair once: a pair listed twice was counted twice by `fabric` (N(alpha), Z) and
  // refused only by `pairs`, naming no row
  if (const auto rep = repeated_contact_pair(s.contacts)) {
    const Contact& c = s.contacts[rep->second];
    throw InputError(file, "id_i,id_j",
                     where(rep->second) + ": the pair {" + std::to_string(c.id_i) + ", " + std::to_string(c.id_j) +
                         "} is already the contact of " + where(rep->first) +
                         " (two disks touch at one point: each pair is listed once)");
  }
  return s;
}

void write_contact_snapshot(const ContactSnapshot& snapshot, const std::filesystem::path& path) {
  CsvTable t(kContactColumns);
  for (const auto& [k, v] : snapshot.meta) t.set_comment(k, v);
  for (const auto& c : snapshot.contacts)
    t.add_row({static_cast<double>(c.id_i), static_cast<double>(c.id_j), c.alpha_deg,
               c.branch_length, c.f_n, c.f_t, c.sliding ? 1.0 : 0.0});
  t.write(path);
}

std::vector<Particle> read_particles(const std::filesystem::path& path) {
  const CsvTable t = CsvTable::read(path);
  const std::string file = path.string();
  for (const auto& c : {"id", "x", "y", "r"})
    if (!t.has_column(c)) throw InputError(file, c, "column is missing (expected id,x,y,r,vx,vy,omega)");
  std::vector<Particle> out;
  out.reserve(t.n_rows());
  const auto get = [&](std::size_t r, const char* c) { return t.has_column(c) ? t.at(r, c) : 0.0; };
  for (std::size_t r = 0; r < t.n_rows(); ++r) {
    Particle p;
    const double id = t.at(r, "id");
    if (!is_id(id)) throw InputError(file, "id", where(r) + ": must be an integer in [0, 2^53)");
    p.id = static_cast<std::int64_t>(id);
    p.x = t.at(r, "x");
    p.y = t.at(r, "y");
    p.r = t.at(r, "r");
    if (!(p.r > 0)) throw InputError(file, "r", where(r) + ": radius must be > 0");
    p.vx = get(r, "vx");
    p.vy = get(r, "vy");
    p.omega = get(r, "omega");
    out.push_back(p);
  }
  return out;
}

void write_particles(const std::vector<Particle>& particles,
                     const std::map<std::string, std::string>& meta,
                     const std::filesystem::path& path) {
  CsvTable t(kParticleColumns);
  for (const auto& [k, v] : meta) t.set_comment(k, v);
  for (const auto& p : particles)
    t.add_row({static_cast<double>(p.id), p.x, p.y, p.r, p.vx, p.vy, p.omega});
  t.write(path);
}

}  // namespace microplast::analysis
