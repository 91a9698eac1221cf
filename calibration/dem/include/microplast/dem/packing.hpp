#pragma once
// Packings as text files (one disk per line "x y r", metres; '#' header lines
// may carry "# box xlo xhi ylo yhi" and "# boundary walls|periodic"), and the
// seeded random generation of the paper's specimen.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "microplast/dem/simulation.hpp"

namespace microplast::dem {

struct Packing {
  std::vector<double> x, y, r;
  Box box;
  bool has_box = false;
  Boundary boundary = Boundary::walls;
  bool has_boundary = false;
  std::vector<std::string> header;  ///< the '#' lines, without '#'
};

/// Reads a packing. Accepts "# box xlo xhi ylo yhi" and "# box = xlo xhi ylo yhi ..."
/// (the format of /work/shared/bench/packing_5651.txt); a header without a
/// "# boundary" line but mentioning "periodic" is read as periodic.
/// Throws InputError naming the file and line.
Packing read_packing(const std::filesystem::path& path);

/// Writes the packing in id order (atomically), with box and boundary header lines.
void write_packing(const std::filesystem::path& path, const Simulation& sim,
                   const std::vector<std::string>& extra_header = {});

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
/// (own uniform generator on std::mt19937_64, platform independent).
Packing generate_specimen(const GenerationOptions& opt);

}  // namespace microplast::dem
