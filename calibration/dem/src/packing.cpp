#include "microplast/dem/packing.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <numbers>
#include <random>
#include <sstream>
#include <vector>

#include "microplast/support/atomic_file.hpp"
#include "microplast/support/error.hpp"

namespace microplast::dem {

Packing read_packing(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path.string(), "packing", "cannot open the file");
  Packing p;
  std::string line;
  bool periodic_word = false;
  std::size_t lineno = 0;
  std::vector<std::size_t> disk_line;  // the file line of each disk, for the checks below
  while (std::getline(in, line)) {
    ++lineno;
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos) continue;
    if (line[first] == '#') {
      std::string h = line.substr(first + 1);
      p.header.push_back(h);
      std::istringstream hs(h);
      std::string key;
      hs >> key;
      if (key == "box" || key == "box:") {
        std::string rest;
        std::getline(hs, rest);
        for (auto& c : rest) if (c == '=' || c == ',') c = ' ';
        std::istringstream rs(rest);
        Box b;
        if (!(rs >> b.xlo >> b.xhi >> b.ylo >> b.yhi) || !(b.xhi > b.xlo) || !(b.yhi > b.ylo))
          throw InputError(path.string(), "box (line " + std::to_string(lineno) + ")",
                           "expected '# box xlo xhi ylo yhi' with xhi > xlo, yhi > ylo");
        p.box = b;
        p.has_box = true;
      } else if (key == "boundary" || key == "boundary:") {
        std::string v;
        hs >> v;
        if (v == "walls") p.boundary = Boundary::walls;
        else if (v == "periodic") p.boundary = Boundary::periodic;
        else throw InputError(path.string(), "boundary (line " + std::to_string(lineno) + ")",
                              "expected 'walls' or 'periodic', got '" + v + "'");
        p.has_boundary = true;
      } else if (h.find("periodic") != std::string::npos) {
        periodic_word = true;
      }
      continue;
    }
    for (auto& c : line) if (c == ',') c = ' ';
    std::istringstream ls(line);
    double x, y, r;
    if (!(ls >> x >> y >> r) || !std::isfinite(x) || !std::isfinite(y) || !(r > 0) || !std::isfinite(r))
      throw InputError(path.string(), "line " + std::to_string(lineno),
                       "expected 'x y r' (metres, r > 0), got '" + line + "'");
    p.x.push_back(x);
    p.y.push_back(y);
    p.r.push_back(r);
    disk_line.push_back(lineno);
  }
  if (p.x.empty()) throw InputError(path.string(), "packing", "no disks in the file");
  // Two disks at the same centre have no contact normal (the force law divides by the distance):
  // refused here, naming both lines, rather than as NaN at the first output.
  {
    std::vector<std::size_t> order(p.x.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
      return p.x[a] != p.x[b] ? p.x[a] < p.x[b] : p.y[a] < p.y[b];
    });
    for (std::size_t k = 1; k < order.size(); ++k) {
      const std::size_t a = order[k - 1], b = order[k];
      if (p.x[a] == p.x[b] && p.y[a] == p.y[b])
        throw InputError(path.string(), "line " + std::to_string(std::max(disk_line[a], disk_line[b])),
                         "a disk at the same centre as line " +
                             std::to_string(std::min(disk_line[a], disk_line[b])));
    }
  }
  // Between walls (the header says so) every centre must lie inside the box: a disk outside it
  // would sit across a wall and widen the neighbour grid to its position.
  if (p.has_box && p.has_boundary && p.boundary == Boundary::walls)
    for (std::size_t i = 0; i < p.x.size(); ++i)
      if (!(p.x[i] >= p.box.xlo && p.x[i] <= p.box.xhi && p.y[i] >= p.box.ylo && p.y[i] <= p.box.yhi))
        throw InputError(path.string(), "line " + std::to_string(disk_line[i]),
                         "the centre lies outside the '# box' of a walls packing");
  if (!p.has_boundary && periodic_word) {
    p.boundary = Boundary::periodic;
    p.has_boundary = true;
  }
  if (!p.has_box) {  // bounding box of the disks
    Box b{1e300, -1e300, 1e300, -1e300};
    for (std::size_t i = 0; i < p.x.size(); ++i) {
      b.xlo = std::min(b.xlo, p.x[i] - p.r[i]); b.xhi = std::max(b.xhi, p.x[i] + p.r[i]);
      b.ylo = std::min(b.ylo, p.y[i] - p.r[i]); b.yhi = std::max(b.yhi, p.y[i] + p.r[i]);
    }
    p.box = b;
  }
  return p;
}

void write_packing(const std::filesystem::path& path, const Simulation& sim,
                   const std::vector<std::string>& extra_header) {
  const auto parts = sim.particles();
  write_file_atomically(path, [&](std::ostream& o) {
    o << "# microplast-dem packing, " << parts.size() << " disks, " << version_string() << "\n";
    for (const auto& h : extra_header) o << "# " << h << "\n";
    o << std::setprecision(17);
    const Box& b = sim.box();
    o << "# box " << b.xlo << " " << b.xhi << " " << b.ylo << " " << b.yhi << "\n";
    o << "# boundary " << to_string(sim.boundary()) << "\n";
    o << "# e " << sim.void_ratio() << "\n";
    o << "# columns: x_m y_m radius_m\n";
    for (const auto& p : parts) o << p.x << " " << p.y << " " << p.r << "\n";
  });
}

namespace {
struct Uniform {
  std::mt19937_64 g;
  explicit Uniform(std::uint64_t s) : g(s) {}
  double operator()() { return static_cast<double>(g() >> 11) * 0x1p-53; }
};
}  // namespace

Packing generate_specimen(const GenerationOptions& o) {
  if (o.n_particles < 1) throw InputError("specimen", "n_particles", "must be >= 1");
  const double ratio = o.small_to_large_area * (o.d_large * o.d_large) / (o.d_small * o.d_small);
  const auto n_large = static_cast<std::int64_t>(std::llround(static_cast<double>(o.n_particles) / (1.0 + ratio)));
  const std::int64_t n_small = o.n_particles - n_large;
  const double rs = 0.5 * o.d_small, rl = 0.5 * o.d_large;
  const double solid = std::numbers::pi * (static_cast<double>(n_small) * rs * rs + static_cast<double>(n_large) * rl * rl);
  const double area = solid / o.solid_fraction;
  const double aspect = o.width / o.height;
  const double ly = std::sqrt(area / aspect), lx = aspect * ly;
  Packing p;
  p.box = {0.0, lx, 0.0, ly};
  p.has_box = true;
  p.boundary = Boundary::walls;
  const double cs = o.d_large;
  const int ncx = std::max(1, static_cast<int>(lx / cs)), ncy = std::max(1, static_cast<int>(ly / cs));
  std::vector<std::vector<std::int32_t>> cells(static_cast<std::size_t>(ncx * ncy));
  Uniform u(o.seed);
  auto place = [&](double r, std::int64_t count) {
    for (std::int64_t k = 0; k < count; ++k) {
      bool ok = false;
      for (int attempt = 0; attempt < 200000 && !ok; ++attempt) {
        const double x = r + (lx - 2 * r) * u(), y = r + (ly - 2 * r) * u();
        const int cx = std::min(ncx - 1, static_cast<int>(x / (lx / ncx)));
        const int cy = std::min(ncy - 1, static_cast<int>(y / (ly / ncy)));
        ok = true;
        for (int oy = std::max(0, cy - 1); oy <= std::min(ncy - 1, cy + 1) && ok; ++oy)
          for (int ox = std::max(0, cx - 1); ox <= std::min(ncx - 1, cx + 1) && ok; ++ox)
            for (auto j : cells[static_cast<std::size_t>(oy * ncx + ox)]) {
              const double dx = p.x[static_cast<std::size_t>(j)] - x, dy = p.y[static_cast<std::size_t>(j)] - y;
              const double rr = p.r[static_cast<std::size_t>(j)] + r;
              if (dx * dx + dy * dy < rr * rr) { ok = false; break; }
            }
        if (ok) {
          cells[static_cast<std::size_t>(cy * ncx + cx)].push_back(static_cast<std::int32_t>(p.x.size()));
          p.x.push_back(x);
          p.y.push_back(y);
          p.r.push_back(r);
        }
      }
      if (!ok)
        throw InputError("specimen", "solid_fraction",
                         "random placement failed; use a generation solid_fraction below 0.5");
    }
  };
  place(rl, n_large);
  place(rs, n_small);
  // shuffle the order (ids) so that large and small disks are mixed in id order
  for (std::size_t i = p.x.size(); i > 1; --i) {
    const auto j = static_cast<std::size_t>(u() * static_cast<double>(i));
    std::swap(p.x[i - 1], p.x[std::min(j, i - 1)]);
    std::swap(p.y[i - 1], p.y[std::min(j, i - 1)]);
    std::swap(p.r[i - 1], p.r[std::min(j, i - 1)]);
  }
  return p;
}

}  // namespace microplast::dem
