#include "microplast/dem/packing.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <numbers>
#include <random>
#include <sstream>
#include <vector>

#include "microplast/support/atomic_file.hpp"
#include "microplast/support/error.hpp"
#include "microplast/support/format.hpp"

namespace microplast::dem {

void check_disk_overlaps(const Packing& p, bool periodic, const std::string& file) {
  // Each disk is tested against the disks before it in the file that lie in its own or the 8
  // neighbouring cells of a grid whose cells are at least r_max wide (a pair closer than
  // (r_i + r_j)/2 <= r_max is in neighbouring cells), inserting it after its test: O(n) for any
  // packing whose disks are not much larger than its mean spacing. The first disk in file order
  // that fails is reported, with the earlier disk of the deepest overlap (smallest distance over
  // r_i + r_j; ties: the earlier line). Periodic: minimum-image distances in p.box, the centres
  // wrapped into it for the grid.
  const std::size_t n = p.x.size();
  if (n < 2) return;
  auto where = [&](std::size_t i) {
    return i < p.line.size() ? "line " + std::to_string(p.line[i]) : "disk " + std::to_string(i);
  };
  double rmax = 0;
  for (double r : p.r) rmax = std::max(rmax, r);
  const double bx = p.box.lx(), by = p.box.ly();
  periodic = periodic && bx > 0 && by > 0 && std::isfinite(bx) && std::isfinite(by);
  // grid extent: the box (periodic) or the bounding box of the centres
  double xlo = p.box.xlo, ylo = p.box.ylo, lx = bx, ly = by;
  std::vector<double> gx(p.x), gy(p.y);
  if (periodic) {
    for (std::size_t i = 0; i < n; ++i) {
      gx[i] -= bx * std::floor((gx[i] - xlo) / bx);
      gy[i] -= by * std::floor((gy[i] - ylo) / by);
    }
  } else {
    const auto [x0, x1] = std::minmax_element(p.x.begin(), p.x.end());
    const auto [y0, y1] = std::minmax_element(p.y.begin(), p.y.end());
    xlo = *x0;
    ylo = *y0;
    lx = *x1 - *x0;
    ly = *y1 - *y0;
  }
  // cells at least r_max wide, at most max(2 n, 2^20) of them (a far outlier widens the cells
  // instead of allocating the empty space between)
  const double max_cells = std::max(2.0 * static_cast<double>(n), 1048576.0);
  double fx = std::clamp(std::floor(lx / rmax), 1.0, max_cells), fy = std::clamp(std::floor(ly / rmax), 1.0, max_cells);
  if (fx * fy > max_cells) {
    const double f = std::sqrt(max_cells / (fx * fy));
    fx = std::max(1.0, std::floor(fx * f));
    fy = std::max(1.0, std::floor(fy * f));
  }
  const auto nx = static_cast<std::int64_t>(fx), ny = static_cast<std::int64_t>(fy);
  const double cwx = lx / static_cast<double>(nx), cwy = ly / static_cast<double>(ny);
  auto cell_of = [](double v, double lo, double w, std::int64_t m) {
    const double c = w > 0 ? std::floor((v - lo) / w) : 0.0;
    return static_cast<std::int64_t>(std::clamp(c, 0.0, static_cast<double>(m - 1)));
  };
  std::vector<std::int64_t> head(static_cast<std::size_t>(nx * ny), -1), next(n, -1);
  for (std::size_t i = 0; i < n; ++i) {
    const std::int64_t cx = cell_of(gx[i], xlo, cwx, nx), cy = cell_of(gy[i], ylo, cwy, ny);
    std::int64_t best = -1;
    double best_ratio = 0, best_d = 0;
    bool best_image = false;
    for (std::int64_t oy = -1; oy <= 1; ++oy)
      for (std::int64_t ox = -1; ox <= 1; ++ox) {
        std::int64_t qx = cx + ox, qy = cy + oy;
        if (periodic) {
          qx = (qx % nx + nx) % nx;
          qy = (qy % ny + ny) % ny;
          // (fewer than 3 cells along an axis: a neighbour cell repeats; the test below is idempotent)
        } else if (qx < 0 || qx >= nx || qy < 0 || qy >= ny) {
          continue;
        }
        for (std::int64_t j = head[static_cast<std::size_t>(qy * nx + qx)]; j >= 0; j = next[static_cast<std::size_t>(j)]) {
          const auto k = static_cast<std::size_t>(j);
          double dx = p.x[i] - p.x[k], dy = p.y[i] - p.y[k];
          bool image = false;
          if (periodic) {
            const double sx = bx * std::round(dx / bx), sy = by * std::round(dy / by);
            image = sx != 0 || sy != 0;
            dx -= sx;
            dy -= sy;
          }
          const double d = std::sqrt(dx * dx + dy * dy), rr = p.r[i] + p.r[k];
          if (!(d < 0.5 * rr)) continue;
          const double ratio = d / rr;
          if (best < 0 || ratio < best_ratio || (ratio == best_ratio && j < best)) {
            best = j;
            best_ratio = ratio;
            best_d = d;
            best_image = image;
          }
        }
      }
    if (best >= 0) {
      const auto k = static_cast<std::size_t>(best);
      if (best_d == 0)
        throw InputError(file, where(i), "a disk at the same centre as " + where(k) +
                                             (best_image ? " (across the periodic boundary)" : ""));
      throw InputError(file, where(i),
                       "the disk overlaps the disk of " + where(k) + (best_image ? " (across the periodic boundary)" : "") +
                           " by more than half: centre distance " + format_g(best_d) + " m < (r_i + r_j)/2 = " +
                           format_g(0.5 * (p.r[i] + p.r[k])) + " m (r " + format_g(p.r[i]) + ", " + format_g(p.r[k]) +
                           " m); the overlaps of a packing are below 1 % of a diameter");
    }
    const auto c = static_cast<std::size_t>(cy * nx + cx);
    next[i] = head[c];
    head[c] = static_cast<std::int64_t>(i);
  }
}

Packing read_packing(const std::filesystem::path& path, const PackingRun& run) {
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
        const std::string field = "box (line " + std::to_string(lineno) + ")";
        if (!(rs >> b.xlo >> b.xhi >> b.ylo >> b.yhi) || !(b.xhi > b.xlo) || !(b.yhi > b.ylo))
          throw InputError(path.string(), field, "expected '# box xlo xhi ylo yhi' with xhi > xlo, yhi > ylo");
        // (since session 38) a box whose area is not a finite number: a run between such walls blew up at its
        // first time-series row (e = inf); a fifth number: dropped before, as a disk line's fourth value was
        // until session 26 (text after the numbers, the bench packing's "(xlo xhi ylo yhi, m)", is a comment)
        if (!std::isfinite((b.xhi - b.xlo) * (b.yhi - b.ylo)))
          throw InputError(path.string(), field,
                           "the box's area (xhi - xlo)(yhi - ylo) is not a finite number (m^2): '" + rest + "'");
        double extra = 0;
        if (rs >> extra)
          throw InputError(path.string(), field,
                           "a value after yhi ('" + format_g(extra) + "'); a box line holds exactly four numbers");
        p.box = b;
        p.has_box = true;
      } else if (key == "boundary" || key == "boundary:") {
        std::string v, more;
        hs >> v;
        // one word (since session 38: "# boundary walls periodic" read as walls); a comment in parentheses may follow
        if (hs >> more && more.front() != '(')
          throw InputError(path.string(), "boundary (line " + std::to_string(lineno) + ")",
                           "expected 'walls' or 'periodic', got '" + v + " " + more + "'");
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
    // commas separate like blanks ("x,y,r"); exactly three numbers: a fourth value (an "x y z r" or
    // "id x y r" file, or a stray column) is refused, not dropped (until session 26 it was dropped)
    std::string numbers = line;
    for (auto& c : numbers) if (c == ',') c = ' ';
    std::istringstream ls(numbers);
    double x, y, r;
    std::string extra;
    if (!(ls >> x >> y >> r) || !std::isfinite(x) || !std::isfinite(y) || !(r > 0) || !std::isfinite(r))
      throw InputError(path.string(), "line " + std::to_string(lineno),
                       "expected 'x y r' (metres, r > 0), got '" + line + "'");
    // (a trailing '# ...' is a comment, as on the header lines)
    if (ls >> extra && extra[0] != '#')
      throw InputError(path.string(), "line " + std::to_string(lineno),
                       "expected 'x y r' (metres, r > 0), got '" + line + "': a value after r ('" + extra +
                           "'); a packing line holds exactly three numbers");
    p.x.push_back(x);
    p.y.push_back(y);
    p.r.push_back(r);
    disk_line.push_back(lineno);
  }
  if (p.x.empty()) throw InputError(path.string(), "packing", "no disks in the file");
  if (!p.has_boundary && periodic_word) {
    p.boundary = Boundary::periodic;
    p.has_boundary = true;
  }
  const Boundary file_boundary = p.boundary;
  p.boundary = run.forced ? *run.forced : (p.has_boundary ? file_boundary : run.fallback);
  // Between walls every centre must lie inside the box: a disk outside it would sit across a wall
  // and widen the neighbour grid to its position. (A periodic cell wraps its centres into the box.)
  if (p.has_box && p.boundary == Boundary::walls)
    for (std::size_t i = 0; i < p.x.size(); ++i)
      if (!(p.x[i] >= p.box.xlo && p.x[i] <= p.box.xhi && p.y[i] >= p.box.ylo && p.y[i] <= p.box.yhi))
        throw InputError(path.string(), "line " + std::to_string(disk_line[i]),
                         std::string("the centre lies outside the '# box' of a packing run between walls") +
                             (p.has_boundary && file_boundary == Boundary::periodic ? " (the file says periodic)" : ""));
  // Between walls a disk may not overlap a wall by more than the disk-disk limit of
  // check_disk_overlaps: its centre at least half its radius inside (an overlap of half the radius
  // throws it off the wall at once; until session 31 a disk 96 % of its radius through a wall was
  // accepted, and the first row of a 50 kPa hold read 5.6 MPa).
  if (p.has_box && p.boundary == Boundary::walls)
    for (std::size_t i = 0; i < p.x.size(); ++i) {
      const double gaps[4] = {p.x[i] - p.box.xlo, p.box.xhi - p.x[i], p.y[i] - p.box.ylo, p.box.yhi - p.y[i]};
      static const char* const walls[4] = {"left (xlo)", "right (xhi)", "bottom (ylo)", "top (yhi)"};
      std::size_t w = 0;
      for (std::size_t q = 1; q < 4; ++q)
        if (gaps[q] < gaps[w]) w = q;
      if (gaps[w] < 0.5 * p.r[i])
        throw InputError(path.string(), "line " + std::to_string(disk_line[i]),
                         std::string("the disk overlaps the ") + walls[w] + " wall of the '# box' by more than half its radius: centre " +
                             format_g(gaps[w]) + " m from the wall < r/2 = " + format_g(0.5 * p.r[i]) +
                             " m (r " + format_g(p.r[i]) + " m); the overlaps of a packing are below 1 % of a diameter");
    }
  if (!p.has_box) {  // bounding box of the disks
    Box b{1e300, -1e300, 1e300, -1e300};
    for (std::size_t i = 0; i < p.x.size(); ++i) {
      b.xlo = std::min(b.xlo, p.x[i] - p.r[i]); b.xhi = std::max(b.xhi, p.x[i] + p.r[i]);
      b.ylo = std::min(b.ylo, p.y[i] - p.r[i]); b.yhi = std::max(b.yhi, p.y[i] + p.r[i]);
    }
    p.box = b;
  }
  p.line = std::move(disk_line);
  // Coincident and almost coincident centres (the force law divides by the distance, and an
  // overlap of half the radii throws the disks apart at once), with the images of the run's cell.
  check_disk_overlaps(p, p.boundary == Boundary::periodic, path.string());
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

Packing generate_specimen(const GenerationOptions& o, const std::string& file) {
  if (o.n_particles < kMinParticles || o.n_particles > kMaxParticles)
    throw InputError(file, "specimen.n_particles",
                     "value " + std::to_string(o.n_particles) + " outside the allowed range [" + std::to_string(kMinParticles) +
                         ", " + std::to_string(kMaxParticles) + "]");
  const double ratio = o.small_to_large_area * (o.d_large * o.d_large) / (o.d_small * o.d_small);
  const auto n_large = static_cast<std::int64_t>(std::llround(static_cast<double>(o.n_particles) / (1.0 + ratio)));
  const std::int64_t n_small = o.n_particles - n_large;
  const double rs = 0.5 * o.d_small, rl = 0.5 * o.d_large;
  const double solid = std::numbers::pi * (static_cast<double>(n_small) * rs * rs + static_cast<double>(n_large) * rl * rl);
  const double area = solid / o.solid_fraction;
  const double aspect = o.width / o.height;
  const double ly = std::sqrt(area / aspect), lx = aspect * ly;
  // a box narrower than its largest disk puts that disk across the walls (x = r + (lx - 2r) u < r)
  const double d_max = n_large > 0 ? o.d_large : o.d_small;
  if (!(std::min(lx, ly) >= d_max))
    throw InputError(file, lx < ly ? "specimen.width" : "specimen.height",
                     "the generated box is " + format_g(lx) + " m x " + format_g(ly) + " m (specimen.width : specimen.height = " +
                         format_g(o.width) + " : " + format_g(o.height) + " at " + std::to_string(o.n_particles) +
                         " disks), narrower than its largest disk (" + format_g(d_max) +
                         " m); use a less extreme aspect ratio or more disks");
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
        throw InputError(file, "specimen.generation_solid_fraction",
                         "random placement of disk " + std::to_string(p.x.size() + 1) + " of " +
                             std::to_string(o.n_particles) + " failed after 200000 attempts at solid fraction " +
                             format_g(o.solid_fraction) + "; use a lower specimen.generation_solid_fraction");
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
