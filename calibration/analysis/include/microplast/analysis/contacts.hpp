#pragma once
// Contact snapshots: one row per particle-particle contact, the binding format
// written by the DEM (<name>.contacts.csv) and by the LAMMPS/LIGGGHTS importer.
//
// Columns: id_i,id_j,alpha_deg,branch_length,f_n,f_t,sliding. The pair is
// ordered so that the branch vector i->j has angle alpha in [0, 180) degrees
// from the horizontal, counterclockwise; f_n >= 0 (N/m, 2D); f_t is the signed
// tangential force on j along t = (-sin alpha, cos alpha). Header comments
// (`# key: value`): step, t, stage, sigma_1, sigma_3 (Pa, compression
// positive), sigma_1_contact, sigma_3_contact, sigma_xy_contact, eps_1, eps_3,
// e, n_particles, boundary, box, seed.
#include <algorithm>
#include <cstdint>
#include <functional>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace microplast::analysis {

struct Contact {
  std::int64_t id_i = 0, id_j = 0;  ///< 0-based particle ids, stable over a run
  double alpha_deg = 0;             ///< branch direction i->j, [0, 180)
  double branch_length = 0;         ///< |x_j - x_i| (m)
  double f_n = 0;                   ///< normal force (N/m), >= 0
  double f_t = 0;                   ///< tangential force on j along (-sin a, cos a) (N/m)
  bool sliding = false;             ///< at the Coulomb limit
};

/// The unordered pair {id_i, id_j} of a contact, the key under which two snapshots' contacts are matched.
struct ContactPair {
  std::int64_t lo = 0, hi = 0;
  bool operator==(const ContactPair&) const = default;
};
struct ContactPairHash {
  std::size_t operator()(const ContactPair& k) const { return std::hash<std::int64_t>()(k.lo * 1000003 + k.hi); }
};
inline ContactPair pair_of(const Contact& c) { return {std::min(c.id_i, c.id_j), std::max(c.id_i, c.id_j)}; }

/// The first contact whose pair an earlier contact already has, as the indices (earlier, repeat) into
/// `contacts`, or nullopt. Two disks touch at one point, so a pair listed twice is an error of the input: it
/// would count twice in N(alpha), Z and the contact stress.
std::optional<std::pair<std::size_t, std::size_t>> repeated_contact_pair(const std::vector<Contact>& contacts);

struct ContactSnapshot {
  std::string source;               ///< file it was read from ("" if built in memory)
  std::map<std::string, std::string> meta;  ///< the `# key: value` comments
  std::vector<Contact> contacts;

  /// Numeric header field; throws InputError naming the file and key if it is
  /// absent or not a number.
  double number(const std::string& key) const;
  /// Numeric header field or `fallback` if absent.
  double number_or(const std::string& key, double fallback) const;
  std::size_t n_particles() const;  ///< from `n_particles` (throws if absent)
  /// Mean coordination number Z = 2 N_c / N_p.
  double coordination() const;
};

/// Reads `<name>.contacts.csv`; validates the columns, alpha in [0,180),
/// f_n >= 0, ids >= 0 and distinct, each pair once, sliding in {0,1}; throws
/// InputError naming the file, row(s) and column otherwise. (Ids are not held
/// below n_particles: an imported packing's ids need not run from 0.)
ContactSnapshot read_contact_snapshot(const std::filesystem::path& path);
/// Writes the binding format atomically.
void write_contact_snapshot(const ContactSnapshot& snapshot, const std::filesystem::path& path);

struct Particle {
  std::int64_t id = 0;
  double x = 0, y = 0, r = 0, vx = 0, vy = 0, omega = 0;
};

/// Reads `<name>.particles.csv` (id,x,y,r,vx,vy,omega).
std::vector<Particle> read_particles(const std::filesystem::path& path);
void write_particles(const std::vector<Particle>& particles,
                     const std::map<std::string, std::string>& meta,
                     const std::filesystem::path& path);

/// Normalises an angle in degrees to [0, 180) (a contact direction is a line).
double direction_deg(double angle_deg);
/// Wraps an angle difference (degrees) of two lines to [-90, 90).
double line_difference_deg(double a_deg, double b_deg);

}  // namespace microplast::analysis
