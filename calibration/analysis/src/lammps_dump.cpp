#include "microplast/analysis/lammps_dump.hpp"

#include <Eigen/Dense>

#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>
#include <unordered_map>

#include "microplast/support/error.hpp"
#include "microplast/support/format.hpp"
#include "microplast/support/numbers.hpp"

namespace microplast::analysis {

namespace {
// An atom id as the dump holds it, minus id_offset. (since session 39) It must be an integer below 2^53 (every
// such double is one exactly): ids were rounded with llround, so an id 2.5 became 3 without a word (and, as the
// pair {1, 3} the dump already had, counted twice), and llround of 1e300 is not defined.
std::int64_t dump_id(double v, std::int64_t id_offset, const std::string& file, const std::string& column,
                     std::size_t entry) {
  if (!is_whole_number(v, -(kExactIntegerLimit - 1), kExactIntegerLimit - 1))
    throw InputError(file, column,
                     "entry " + std::to_string(entry) + ": the id " + format_g(v) + " is not an integer below 2^53");
  return static_cast<std::int64_t>(v) - id_offset;
}
}  // namespace

std::size_t DumpFrame::column(const std::string& name_or_index, const std::string& file) const {
  for (std::size_t i = 0; i < columns.size(); ++i)
    if (columns[i] == name_or_index) return i;
  char* end = nullptr;
  const long k = std::strtol(name_or_index.c_str(), &end, 10);
  if (end != name_or_index.c_str() && *end == '\0' && k >= 1 &&
      static_cast<std::size_t>(k) <= columns.size())
    return static_cast<std::size_t>(k - 1);
  std::string have;
  for (const auto& c : columns) have += (have.empty() ? "" : " ") + c;
  throw InputError(file, name_or_index,
                   "no such column (by name or 1-based index); the dump has: " + have);
}

std::vector<DumpFrame> read_lammps_dump(const std::filesystem::path& path) {
  const std::string file = path.string();
  std::ifstream in(path);
  if (!in) throw InputError(file, "(file)", "cannot open for reading");
  std::vector<DumpFrame> frames;
  std::string line;
  std::size_t line_no = 0;
  auto next = [&](const char* what) {
    if (!std::getline(in, line))
      throw InputError(file, what, "unexpected end of file after line " + std::to_string(line_no));
    ++line_no;
    return line;
  };
  // an integer field of its own line ("ITEM: TIMESTEP", "ITEM: NUMBER OF ..."), at least `min`
  auto integer = [&](const char* what, long long min) {
    const std::string text = next(what);
    std::size_t used = 0;
    long long v = 0;
    try {
      v = std::stoll(text, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || text.find_first_not_of(" \t\r", used) != std::string::npos || v < min)
      throw InputError(file, what,
                       "line " + std::to_string(line_no) + ": expected an integer >= " + std::to_string(min) +
                           ", got '" + text + "'");
    return v;
  };
  while (std::getline(in, line)) {
    ++line_no;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    if (line.rfind("ITEM: TIMESTEP", 0) != 0)
      throw InputError(file, "ITEM: TIMESTEP",
                       "line " + std::to_string(line_no) + ": expected a new frame, got '" + line + "'");
    DumpFrame f;
    f.timestep = integer("TIMESTEP", 0);
    std::size_t count = 0;
    bool have_count = false;
    while (true) {
      next("ITEM");
      if (line.rfind("ITEM: NUMBER OF", 0) == 0) {
        count = static_cast<std::size_t>(integer("NUMBER", 0));
        have_count = true;
      } else if (line.rfind("ITEM: BOX BOUNDS", 0) == 0) {
        f.box_flags = line.substr(16);
        f.box_flags.erase(0, f.box_flags.find_first_not_of(' '));
        if (f.box_flags.find("xy") != std::string::npos)
          throw InputError(file, "BOX BOUNDS", "triclinic boxes are not supported");
        for (int d = 0; d < 3; ++d) {
          std::istringstream ss(next("BOX BOUNDS"));
          if (!(ss >> f.box[d][0] >> f.box[d][1]))
            throw InputError(file, "BOX BOUNDS", "line " + std::to_string(line_no) + ": expected 'lo hi'");
        }
      } else if (line.rfind("ITEM: ENTRIES", 0) == 0 || line.rfind("ITEM: ATOMS", 0) == 0) {
        std::istringstream ss(line.substr(line.rfind("ITEM: ATOMS", 0) == 0 ? 11 : 13));
        std::string c;
        while (ss >> c) f.columns.push_back(c);
        break;
      } else {
        throw InputError(file, "ITEM", "line " + std::to_string(line_no) + ": unknown item '" + line + "'");
      }
    }
    if (!have_count) throw InputError(file, "NUMBER OF ENTRIES", "missing before the data");
    f.rows.reserve(count);
    for (std::size_t r = 0; r < count; ++r) {
      std::istringstream ss(next("data row"));
      std::vector<double> row;
      row.reserve(f.columns.size());
      double v;
      while (ss >> v) row.push_back(v);
      if (row.size() != f.columns.size())
        throw InputError(file, "(row)", "line " + std::to_string(line_no) + " has " +
                                            std::to_string(row.size()) + " values for " +
                                            std::to_string(f.columns.size()) + " columns");
      f.rows.push_back(std::move(row));
    }
    frames.push_back(std::move(f));
  }
  if (frames.empty()) throw InputError(file, "(file)", "no frames found");
  return frames;
}

LammpsImport import_lammps(const std::filesystem::path& local_dump,
                           const std::filesystem::path& particle_dump,
                           const LammpsImportOptions& o) {
  const std::string lfile = local_dump.string(), pfile = particle_dump.string();
  const auto lframes = read_lammps_dump(local_dump);
  const auto pframes = read_lammps_dump(particle_dump);
  const DumpFrame* lf = nullptr;
  const DumpFrame* pf = nullptr;
  for (auto it = lframes.rbegin(); it != lframes.rend() && !lf; ++it) {
    if (o.timestep >= 0 && it->timestep != o.timestep) continue;
    for (const auto& p : pframes)
      if (p.timestep == it->timestep) { lf = &*it; pf = &p; break; }
  }
  if (!lf)
    throw InputError(lfile, "timestep",
                     o.timestep >= 0 ? "timestep " + std::to_string(o.timestep) + " is not in both dumps"
                                     : "the two dumps have no timestep in common");
  if (!(o.thickness > 0)) throw InputError("command line", "thickness", "must be > 0");

  LammpsImport out;
  const std::size_t cid = pf->column(o.id, pfile), cx = pf->column(o.x, pfile),
                    cy = pf->column(o.y, pfile), cr = pf->column(o.radius, pfile);
  std::unordered_map<long long, std::size_t> index;
  double solid = 0;
  for (std::size_t r = 0; r < pf->rows.size(); ++r) {
    const auto& row = pf->rows[r];
    Particle p;
    p.id = dump_id(row[cid], o.id_offset, pfile, o.id, r + 1);
    if (p.id < 0) throw InputError(pfile, o.id, "id below id_offset " + std::to_string(o.id_offset));
    p.x = row[cx];
    p.y = row[cy];
    p.r = row[cr];
    if (!(p.r > 0)) throw InputError(pfile, o.radius, "radius must be > 0");
    for (const auto& [name, field] : {std::pair{"vx", &p.vx}, {"vy", &p.vy}, {"omegaz", &p.omega}})
      for (std::size_t k = 0; k < pf->columns.size(); ++k)
        if (pf->columns[k] == name) *field = row[k];
    if (!index.emplace(p.id, out.particles.size()).second)
      throw InputError(pfile, o.id, "duplicate particle id " + std::to_string(p.id + o.id_offset));
    solid += std::numbers::pi * p.r * p.r;
    out.particles.push_back(p);
  }
  const double Lx = pf->box[0][1] - pf->box[0][0], Ly = pf->box[1][1] - pf->box[1][0];
  // (since session 38) the disks' area finite and below the box's, so that the snapshot's e = (box - disks)/disks
  // is a positive number: a radius of 1e300 gave e = nan, refused only when the snapshot was written (exit 1),
  // and a diameter column read as the radius gives 4 x the area (e < 0, written)
  if (!std::isfinite(solid) || !(solid < Lx * Ly))
    throw InputError(pfile, o.radius,
                     "the disks' area " + format_g(solid) + " m^2 is not below the box's " + format_g(Lx * Ly) +
                         " m^2 (the void ratio (box - disks)/disks must be > 0): is the column a diameter?");
  const std::string flags = pf->box_flags.empty() ? lf->box_flags : pf->box_flags;
  const bool px = flags.rfind("pp", 0) == 0;
  const bool py = flags.size() >= 5 && flags.substr(3, 2) == "pp";

  const std::size_t c1 = lf->column(o.id1, lfile), c2 = lf->column(o.id2, lfile),
                    cfx = lf->column(o.fx, lfile), cfy = lf->column(o.fy, lfile);
  struct Raw { std::int64_t i, j; Eigen::Vector2d d, f; std::size_t entry; };
  std::vector<Raw> raw;
  raw.reserve(lf->rows.size());
  long positive = 0, negative = 0;
  for (std::size_t r = 0; r < lf->rows.size(); ++r) {
    const auto& row = lf->rows[r];
    Raw c;
    c.entry = r + 1;
    c.i = dump_id(row[c1], o.id_offset, lfile, o.id1, r + 1);
    c.j = dump_id(row[c2], o.id_offset, lfile, o.id2, r + 1);
    auto ii = index.find(c.i), jj = index.find(c.j);
    if (ii == index.end() || jj == index.end())
      throw InputError(lfile, ii == index.end() ? o.id1 : o.id2,
                       "entry " + std::to_string(r + 1) + ": particle id not in " + pfile);
    if (c.i == c.j) continue;  // self-interaction rows (walls in some computes)
    const auto& pi = out.particles[ii->second];
    const auto& pj = out.particles[jj->second];
    c.d = {pj.x - pi.x, pj.y - pi.y};
    if (px) c.d.x() -= Lx * std::round(c.d.x() / Lx);
    if (py) c.d.y() -= Ly * std::round(c.d.y() / Ly);
    c.f = Eigen::Vector2d(row[cfx], row[cfy]) / o.thickness;
    if (c.d.norm() <= 0) throw InputError(pfile, o.x, "two particles at the same position");
    const double s = c.f.dot(c.d);
    if (s > 0) ++positive;
    if (s < 0) ++negative;
    raw.push_back(c);
  }
  std::string on = o.force_on;
  if (on == "auto") on = positive >= negative ? "second" : "first";
  if (on != "first" && on != "second")
    throw InputError("command line", "force_on", "must be auto, first or second");
  out.force_on = on;

  Eigen::Matrix2d sigma = Eigen::Matrix2d::Zero();
  for (const auto& c : raw) {
    const Eigen::Vector2d f_on_j = on == "second" ? c.f : Eigen::Vector2d(-c.f);
    Contact k;
    k.id_i = c.i;
    k.id_j = c.j;
    double a = std::atan2(c.d.y(), c.d.x()) * 180.0 / std::numbers::pi;
    Eigen::Vector2d d = c.d;
    if (a < 0 || a >= 180.0) {  // reorder the pair so that alpha is in [0, 180)
      std::swap(k.id_i, k.id_j);
      d = -d;
      a = direction_deg(a);
    }
    const double len = d.norm();
    const Eigen::Vector2d n = d / len, t(-n.y(), n.x());
    // f_n, f_t are invariant under the swap (force on the new j and n, t all flip).
    const Eigen::Vector2d f = (k.id_i == c.i) ? f_on_j : Eigen::Vector2d(-f_on_j);
    k.alpha_deg = a;
    k.branch_length = len;
    k.f_n = std::max(0.0, f.dot(n));
    k.f_t = f.dot(t);
    sigma += f * d.transpose();  // Love-Weber, compression positive (force on j, branch i->j)
    out.contacts.contacts.push_back(k);
  }
  // (since session 39) each pair once, as read_contact_snapshot requires of the file this becomes: a pair the
  // local dump lists twice counted twice in N(alpha), Z and the contact stress
  if (const auto rep = repeated_contact_pair(out.contacts.contacts)) {
    const Raw& a = raw[rep->first];
    throw InputError(lfile, o.id1 + "," + o.id2,
                     "entries " + std::to_string(a.entry) + " and " + std::to_string(raw[rep->second].entry) +
                         " both hold the pair {" + std::to_string(a.i + o.id_offset) + ", " +
                         std::to_string(a.j + o.id_offset) +
                         "} (two disks touch at one point: the local dump must list each pair once)");
  }
  const double area = Lx * Ly;
  if (!(area > 0)) throw InputError(pfile, "BOX BOUNDS", "box area must be > 0");
  sigma /= area;
  sigma = 0.5 * (sigma + sigma.transpose()).eval();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(sigma);
  const double s_major = eig.eigenvalues()(1), s_minor = eig.eigenvalues()(0);
  auto num = [](double v) { std::ostringstream s; s.precision(17); s << v; return s.str(); };
  auto& m = out.contacts.meta;
  m["step"] = std::to_string(lf->timestep);
  m["t"] = "0";
  m["stage"] = "imported";
  m["source"] = "LAMMPS/LIGGGHTS dump " + local_dump.filename().string() + " + " +
                particle_dump.filename().string() + ", force on " + on + " particle";
  m["sigma_1_contact"] = num(s_major);
  m["sigma_3_contact"] = num(s_minor);
  m["sigma_xy_contact"] = num(sigma(0, 1));
  // sigma_1 / sigma_3 are the counterpart of the DEM snapshots' wall stresses: the axis components
  // sigma_yy (axial, y) and sigma_xx of the contact stress (since session 27; the principal values
  // before). Between rigid walls the contact stress carries sigma_xy/p up to ~0.07 in a hold, so
  // the principal values of a hydrostatic hold differ by several % of p and the calibration's
  // hydrostatic check (2 %) refused them; the axis components agree with the walls (docs/dem.md).
  m["sigma_1"] = num(sigma(1, 1));
  m["sigma_3"] = num(sigma(0, 0));
  m["eps_1"] = "0";
  m["eps_3"] = "0";
  m["e"] = num((area - solid) / solid);
  m["n_particles"] = std::to_string(out.particles.size());
  m["boundary"] = (px && py) ? "periodic" : "walls";
  m["box"] = num(pf->box[0][0]) + " " + num(pf->box[0][1]) + " " + num(pf->box[1][0]) + " " +
             num(pf->box[1][1]);
  m["seed"] = "0";
  out.contacts.source = lfile;
  return out;
}

}  // namespace microplast::analysis
