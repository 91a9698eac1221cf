#include "microplast/dem/output.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <ostream>
#include <sstream>

#include "microplast/support/atomic_file.hpp"
#include "microplast/support/csv.hpp"
#include "microplast/support/error.hpp"
#include "microplast/support/plot.hpp"

namespace microplast::dem {

namespace fs = std::filesystem;

static fs::path with_suffix(const fs::path& base, const std::string& s) {
  fs::path p = base;
  p += s;
  return p;
}

void write_contact_snapshot(const fs::path& base, const Simulation& sim,
                            const std::map<std::string, std::string>& comments) {
  CsvTable c({"id_i", "id_j", "alpha_deg", "branch_length", "f_n", "f_t", "sliding"});
  for (const auto& k : sim.contacts())
    c.add_row({static_cast<double>(k.id_i), static_cast<double>(k.id_j), k.alpha_deg, k.branch_length,
               k.f_n, k.f_t, static_cast<double>(k.sliding)});
  for (const auto& [key, v] : comments) c.set_comment(key, v);
  c.write(with_suffix(base, ".contacts.csv"));
  CsvTable p({"id", "x", "y", "r", "vx", "vy", "omega"});
  const auto parts = sim.particles();
  for (std::size_t i = 0; i < parts.size(); ++i) {
    const auto& q = parts[i];
    p.add_row({static_cast<double>(i), q.x, q.y, q.r, q.vx, q.vy, q.omega});
  }
  for (const auto& [key, v] : comments) p.set_comment(key, v);
  p.write(with_suffix(base, ".particles.csv"));
}

void write_vtu(const fs::path& base, const Simulation& sim) {
  const auto parts = sim.particles();
  write_file_atomically(with_suffix(base, ".particles.vtu"), [&](std::ostream& o) {
    o << std::setprecision(10);
    o << "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
      << "<UnstructuredGrid>\n<Piece NumberOfPoints=\"" << parts.size() << "\" NumberOfCells=\"" << parts.size() << "\">\n";
    o << "<PointData Scalars=\"radius\" Vectors=\"velocity\">\n<DataArray type=\"Float64\" Name=\"radius\" format=\"ascii\">\n";
    for (const auto& q : parts) o << q.r << "\n";
    o << "</DataArray>\n<DataArray type=\"Float64\" Name=\"velocity\" NumberOfComponents=\"3\" format=\"ascii\">\n";
    for (const auto& q : parts) o << q.vx << " " << q.vy << " 0\n";
    o << "</DataArray>\n<DataArray type=\"Float64\" Name=\"omega\" format=\"ascii\">\n";
    for (const auto& q : parts) o << q.omega << "\n";
    o << "</DataArray>\n<DataArray type=\"Int32\" Name=\"id\" format=\"ascii\">\n";
    for (std::size_t i = 0; i < parts.size(); ++i) o << i << "\n";
    o << "</DataArray>\n</PointData>\n<Points>\n<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n";
    for (const auto& q : parts) o << q.x << " " << q.y << " 0\n";
    o << "</DataArray>\n</Points>\n<Cells>\n<DataArray type=\"Int32\" Name=\"connectivity\" format=\"ascii\">\n";
    for (std::size_t i = 0; i < parts.size(); ++i) o << i << "\n";
    o << "</DataArray>\n<DataArray type=\"Int32\" Name=\"offsets\" format=\"ascii\">\n";
    for (std::size_t i = 0; i < parts.size(); ++i) o << i + 1 << "\n";
    o << "</DataArray>\n<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n";
    for (std::size_t i = 0; i < parts.size(); ++i) o << "1\n";
    o << "</DataArray>\n</Cells>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n";
  });
  const auto seg = sim.contact_segments();
  write_file_atomically(with_suffix(base, ".contacts.vtu"), [&](std::ostream& o) {
    o << std::setprecision(10);
    o << "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
      << "<UnstructuredGrid>\n<Piece NumberOfPoints=\"" << 2 * seg.size() << "\" NumberOfCells=\"" << seg.size() << "\">\n";
    o << "<CellData Scalars=\"f_n\">\n<DataArray type=\"Float64\" Name=\"f_n\" format=\"ascii\">\n";
    for (const auto& s : seg) o << s.f_n << "\n";
    o << "</DataArray>\n<DataArray type=\"Float64\" Name=\"f_t\" format=\"ascii\">\n";
    for (const auto& s : seg) o << s.f_t << "\n";
    o << "</DataArray>\n</CellData>\n<Points>\n<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n";
    for (const auto& s : seg) o << s.x0 << " " << s.y0 << " 0\n" << s.x1 << " " << s.y1 << " 0\n";
    o << "</DataArray>\n</Points>\n<Cells>\n<DataArray type=\"Int32\" Name=\"connectivity\" format=\"ascii\">\n";
    for (std::size_t i = 0; i < seg.size(); ++i) o << 2 * i << " " << 2 * i + 1 << "\n";
    o << "</DataArray>\n<DataArray type=\"Int32\" Name=\"offsets\" format=\"ascii\">\n";
    for (std::size_t i = 0; i < seg.size(); ++i) o << 2 * i + 2 << "\n";
    o << "</DataArray>\n<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n";
    for (std::size_t i = 0; i < seg.size(); ++i) o << "3\n";
    o << "</DataArray>\n</Cells>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n";
  });
}

void write_force_chain_csv(const fs::path& base, const Simulation& sim, const std::string& title) {
  const auto seg = sim.contact_segments();
  double fmean = 0;
  for (const auto& s : seg) fmean += s.f_n;
  fmean = seg.empty() ? 1.0 : std::max(fmean / static_cast<double>(seg.size()), 1e-30);
  CsvTable t({"x0", "y0", "dx", "dy", "f_n", "width"});
  for (const auto& s : seg) {
    if (s.f_n <= 0) continue;
    t.add_row({s.x0, s.y0, s.x1 - s.x0, s.y1 - s.y0, s.f_n, std::min(6.0, 0.8 * s.f_n / fmean)});
  }
  t.set_comment("meaning", "contact force chains: segment centre-to-centre (or to the wall), width = 0.8 f_n / mean f_n (max 6)");
  t.set_comment("title", title);
  t.write(with_suffix(base, ".forcechain.csv"));
}

bool render_force_chain(const fs::path& base, const Box& b) {
  const fs::path csv = with_suffix(base, ".forcechain.csv");
  if (!fs::exists(csv)) return false;
  std::string title = gnuplot_literal(base.filename().string());  // (a CSV without '# title:')
  try {
    const CsvTable t = CsvTable::read(csv);
    if (t.comments().count("title")) title = t.comments().at("title");
  } catch (const std::exception&) {
    return false;
  }
  Figure fig;
  fig.title = title;
  fig.width_px = 1100;
  fig.height_px = static_cast<int>(std::clamp(1100.0 * b.ly() / b.lx(), 300.0, 1600.0)) + 60;
  auto& panel = fig.panels.emplace_back();
  panel.title = title;
  panel.xlabel = "x [m]";
  panel.ylabel = "y [m]";
  std::ostringstream range;
  range << std::setprecision(10) << "set xrange [" << b.xlo << ":" << b.xhi << "]\nset yrange [" << b.ylo << ":" << b.yhi << "]";
  panel.commands = {range.str(), "set size ratio -1", "unset grid", "set key off",
                    "set palette defined (0 '#e8e8e8', 1 '#909090', 2.5 '#000000', 6 '#aa0000')",
                    "set cbrange [0:4]", "set cblabel 'f_n / mean f_n'"};
  panel.series.push_back({csv, "x0", "(column('y0')):(column('dx')):(column('dy')):(column('f_n')/column('f_n')*column('width')/0.8)", "",
                          "vectors nohead", "lw 1.6 lc palette"});
  return render_png(fig, with_suffix(base, ".forcechain.png"));
}

Box snapshot_box(const fs::path& contacts_csv) {
  const std::string file = contacts_csv.string();
  const auto c = CsvTable::read(contacts_csv);
  if (!c.comments().count("box")) {
    std::string base = file;
    const std::string tag = ".contacts.csv";
    if (base.size() >= tag.size() && base.compare(base.size() - tag.size(), tag.size(), tag) == 0)
      base.resize(base.size() - tag.size());
    throw InputError(file, "box",
                     "no '# box: xlo xhi ylo yhi' comment: the force chain of " + base +
                         ".forcechain.csv cannot be drawn without it");
  }
  const std::string value = c.comments().at("box");
  std::istringstream in(value);
  Box b;
  std::string rest;
  const bool read = static_cast<bool>(in >> b.xlo >> b.xhi >> b.ylo >> b.yhi) && !(in >> rest);
  if (read && std::isfinite(b.xlo) && std::isfinite(b.xhi) && std::isfinite(b.ylo) && std::isfinite(b.yhi) &&
      b.xhi > b.xlo && b.yhi > b.ylo)
    return b;
  // the comment's line: the last "# box:" line before the header, the one CsvTable keeps (the file
  // is read again for it only when the box is refused)
  std::size_t line_no = 0, at = 0;
  std::ifstream text(contacts_csv);
  for (std::string line; std::getline(text, line);) {
    ++line_no;
    if (line.empty()) continue;
    if (line[0] != '#') break;  // the header: CsvTable keeps the comments before it
    const auto colon = line.find(':');
    if (colon == std::string::npos) continue;
    std::string key = line.substr(1, colon - 1);
    key.erase(0, key.find_first_not_of(" \t"));
    key.erase(key.find_last_not_of(" \t") + 1);
    if (key == "box") at = line_no;
  }
  throw InputError(file, "box (line " + std::to_string(at) + ")",
                   "expected '# box: xlo xhi ylo yhi' (four finite numbers, xhi > xlo, yhi > ylo), got '" + value + "'");
}

}  // namespace microplast::dem
