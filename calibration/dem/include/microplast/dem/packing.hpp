#pragma once
// Packings as text files (one disk per line "x y r", metres; '#' header lines
// may carry "# box xlo xhi ylo yhi" and "# boundary walls|periodic"), and the
// seeded random generation of the paper's specimen.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "microplast/dem/simulation.hpp"

namespace microplast::dem {

struct Packing {
  std::vector<double> x, y, r;
  Box box;
  bool has_box = false;
  Boundary boundary = Boundary::walls;  ///< the run's (read_packing: see PackingRun)
  bool has_boundary = false;            ///< the file has a '# boundary' line (or says periodic)
  std::vector<std::string> header;  ///< the '#' lines, without '#'
  std::vector<std::size_t> line;    ///< file line of each disk (read_packing; empty if generated)
};

/// How the run that reads a packing treats its boundary. `forced` (the scenario's
/// specimen.boundary, `--boundary`) wins over the file's "# boundary" line, which wins over
/// `fallback` (walls for microplast-dem, periodic for microplast-dem-bench).
struct PackingRun {
  std::optional<Boundary> forced;
  Boundary fallback = Boundary::walls;
};

/// Reads a packing. Accepts "# box xlo xhi ylo yhi" and "# box = xlo xhi ylo yhi ..."
/// (the format of /work/shared/bench/packing_5651.txt); a header without a
/// "# boundary" line but mentioning "periodic" says periodic. The returned `boundary` is the one
/// the run uses (`run`); `has_boundary` says whether the file named one.
/// Throws InputError naming the file and line: a malformed line or header, a centre outside the
/// '# box' of a packing run between walls, and two disks closer than half the sum of their radii
/// (check_disk_overlaps; across the periodic boundary too if the run is periodic).
Packing read_packing(const std::filesystem::path& path, const PackingRun& run = {});

/// Refuses (InputError naming `file`, the later disk's line as the field, and the earlier line and
/// the distance in the message) two disks whose centres are closer than (r_i + r_j)/2: coincident
/// centres have no contact normal, and an overlap that deep throws the disks apart at once (the
/// overlaps of a DEM packing are below 1 % of a diameter). `periodic`: minimum-image distances in
/// p.box. O(n) cell grid (cells >= the largest radius).
void check_disk_overlaps(const Packing& p, bool periodic, const std::string& file);

/// Writes the packing in id order (atomically), with box and boundary header lines.
void write_packing(const std::filesystem::path& path, const Simulation& sim,
                   const std::vector<std::string>& extra_header = {});

/// The disk counts a specimen may have (specimen.n_particles, --n-particles, generate_specimen).
inline constexpr std::int64_t kMinParticles = 2, kMaxParticles = 2000000;

struct GenerationOptions {
  std::int64_t n_particles = 5651;
  double d_small = 0.005, d_large = 0.009;
  double small_to_large_area = 1.5;    ///< 3:2 by area
  double width = 0.53, height = 0.36;  ///< aspect of the box (scaled to the solid fraction)
  double solid_fraction = 0.45;        ///< of the generated (loose, non-overlapping) gas
  std::uint64_t seed = 1;
};

/// Random sequential placement of non-overlapping disks (large ones first) in a
/// box of the requested aspect whose area gives `solid_fraction`. The number of
/// large disks is round(n / (1 + ratio d_l^2/d_s^2)). Reproducible for a seed
/// (own uniform generator on std::mt19937_64, platform independent). Throws InputError naming
/// `file` (the scenario file) and the scenario field (specimen.n_particles,
/// specimen.generation_solid_fraction).
Packing generate_specimen(const GenerationOptions& opt, const std::string& file = "specimen generation");

}  // namespace microplast::dem
