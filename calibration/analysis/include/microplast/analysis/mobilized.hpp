#pragma once
// The mobilized plane (paper section 3, Figs. 9 and 10).
//
// sin phi_mo = (sigma_1 - sigma_3)/(sigma_1 + sigma_3). The potential
// mobilized planes are inclined at +-(45 deg + phi_mo/2) to the major principal
// stress plane (horizontal, sigma_1 vertical). theta is the contact angle
// measured from the normal of a mobilized plane, in [-90, 90), positive
// towards sigma_1: for the plane whose normal lies at 45 - phi_mo/2 degrees,
// theta = alpha - (45 - phi_mo/2); the conjugate plane (normal at
// 135 + phi_mo/2) is its mirror image, theta = (135 + phi_mo/2) - alpha. Both
// planes are used (each contact once per plane), which doubles the sample and
// cancels any asymmetry of the specimen. Contacts along sigma_1 have theta > 0
// (the directions that resist shear along the plane), those along sigma_3
// theta < 0, as in the paper's Fig. 9.
//
//   theta_bar : mean theta of all contacts (fabric)
//   phi_c_bar : mean inclination of the contact forces to the plane normal,
//               weighted by the force magnitude (eq. 2)
//   delta     = phi_c_bar - theta_bar (eq. 6)
#include <array>
#include <vector>

#include "microplast/analysis/contacts.hpp"

namespace microplast::analysis {

constexpr int kThetaBins = 18;  ///< 10-degree bins over [-90, 90)

/// phi_mo (degrees) from sin phi_mo = (s1 - s3)/(s1 + s3); 0 if s1 <= s3.
double mobilized_friction_deg(double sigma_1, double sigma_3);
/// Eq. (4): tau/sigma_N on the mobilized plane (= tan phi_mo).
double mobilized_stress_ratio(double sigma_1, double sigma_3);
/// theta on the first / second mobilized plane, degrees in [-90, 90).
double theta_plane1_deg(double alpha_deg, double phi_mo_deg);
double theta_plane2_deg(double alpha_deg, double phi_mo_deg);

struct MobilizedPlaneStats {
  double phi_mo_deg = 0;
  double theta_bar_deg = 0, theta_bar_se_deg = 0;
  double phi_c_bar_deg = 0;
  double delta_deg = 0;  ///< eq. (6): phi_c_bar - theta_bar
  double stress_ratio = 0;  ///< eq. (4) tau/sigma_N on the plane
};

/// Statistics of one snapshot with its stresses (sigma_1, sigma_3: wall values
/// unless `use_contact_stress`).
MobilizedPlaneStats mobilized_plane_stats(const std::vector<Contact>& contacts,
                                          double sigma_1, double sigma_3);

/// Fig. 9: counts of contacts per 10-degree theta bin (both planes, each
/// contact once per plane, so the sum is 2 * size).
std::array<double, kThetaBins> theta_histogram(const std::vector<double>& alpha_deg,
                                               double phi_mo_deg);

/// Eq. (5): strain increments on the mobilized plane; returns -d eps_N / d gamma.
/// d_eps_1, d_eps_3 compression positive.
double mobilized_dilatancy(double d_eps_1, double d_eps_3, double phi_mo_deg);

}  // namespace microplast::analysis
