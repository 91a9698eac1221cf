#pragma once
// Calibrate from other codes: LAMMPS / LIGGGHTS text dumps.
//
// A pair-contact `dump local` (e.g. LAMMPS
//   compute cp all property/local patom1 patom2
//   compute cf all pair/local fx fy fz
//   dump dl all local 1000 contacts.dump c_cp[1] c_cp[2] c_cf[1] c_cf[2] c_cf[3]
// or LIGGGHTS `compute pair/gran/local id force`), plus a particle dump
// (`dump custom ... id x y radius` with optional vx vy omegaz) of the same
// timestep, becomes a ContactSnapshot of the project's format. The branch
// direction comes from the particle positions (minimum image in periodic
// directions of the box), the force components are split into f_n and f_t.
// Whether the dumped force acts on the first or the second particle of the
// pair differs between codes and computes: it is detected from the sign of
// the normal component (contacts are repulsive) unless given.
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "microplast/analysis/contacts.hpp"

namespace microplast::analysis {

struct DumpFrame {
  long long timestep = 0;
  std::vector<std::string> columns;     ///< names after "ITEM: ENTRIES" / "ITEM: ATOMS"
  std::vector<std::vector<double>> rows;
  double box[3][2] = {{0, 0}, {0, 0}, {0, 0}};
  std::string box_flags;                ///< e.g. "pp pp pp" or "ff ff pp"
  /// Index of a column by name or by 1-based number ("3"); throws InputError.
  std::size_t column(const std::string& name_or_index, const std::string& file) const;
};

/// Reads every frame of a LAMMPS text dump (local or atom style).
std::vector<DumpFrame> read_lammps_dump(const std::filesystem::path& path);

struct LammpsImportOptions {
  /// Columns of the local dump: by name (as in its ITEM line) or 1-based index.
  std::string id1 = "c_cp[1]", id2 = "c_cp[2]", fx = "c_cf[1]", fy = "c_cf[2]";
  /// Columns of the particle dump.
  std::string id = "id", x = "x", y = "y", radius = "radius";
  /// "auto" (from the sign of the normal component), "first" or "second":
  /// the particle the dumped force acts on.
  std::string force_on = "auto";
  /// Ids in LAMMPS start at 1; the project's at 0. Subtracted on import.
  long long id_offset = 1;
  /// Out-of-plane thickness (m) the 3D code used for its disks/cylinders:
  /// forces are divided by it to get N/m. 1 = forces already per unit length.
  double thickness = 1.0;
  /// Timestep to take (-1 = the last frame common to both files).
  long long timestep = -1;
};

struct LammpsImport {
  ContactSnapshot contacts;
  std::vector<Particle> particles;
  std::string force_on;  ///< what was used ("first"/"second")
};

/// Builds the project's snapshot from a local dump and a particle dump.
/// Stresses are not in the dumps: sigma_1/sigma_3 are computed from the
/// contacts (Love-Weber average over the box area) and written as
/// sigma_1_contact/sigma_3_contact and, for want of wall data, as sigma_1/sigma_3.
LammpsImport import_lammps(const std::filesystem::path& local_dump,
                           const std::filesystem::path& particle_dump,
                           const LammpsImportOptions& options);

}  // namespace microplast::analysis
