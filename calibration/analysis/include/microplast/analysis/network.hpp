#pragma once
// Small-strain elastic moduli of a DEM packing from its contact network
// (contact-stiffness theory for disks), as a measurement of G and nu that the
// DEM time series cannot give (the elastic range of a granular specimen,
// gamma ~ 1e-5, is below the output spacing of the shear runs).
//
// Every contact is a pair of linear springs, k_n along the branch direction n
// and k_t along t = (-n_y, n_x), acting at the contact point. For the elastic
// (reversal) moduli every contact sticks, as on unloading; a second relaxed
// set puts k_t = 0 at the contacts at the Coulomb limit (continued loading). For a homogeneous
// strain increment d eps (tension positive, plane):
//   * affine (Voigt) estimate: every particle moves with the strain,
//     C_ijkl = (1/A) sum_c l_c^2 [k_n n_i n_j n_k n_l + k_t t_i n_j t_k n_l]
//     (an upper bound); for an isotropic fabric K_2d = N_c l^2 k_n/(4A),
//     G = N_c l^2 (k_n + k_t)/(8A);
//   * relaxed: the particles more than `boundary_layer` from the box edges
//     move and rotate freely to equilibrium (minimum of the spring energy,
//     sparse Cholesky), the layer along the walls follows the strain (the
//     rigid walls of the DEM impose it); the stress increment is the Love-
//     Weber sum of the spring forces. The non-affine relaxation is what makes
//     a granular G far smaller than the affine one.
// K_2d = dp/d eps_v with p = (s1+s3)/2, eps_v = eps_1 + eps_3 (plane strain,
// = K + G/3 of the isotropic continuum); G = dq/(2 d(eps_1 - eps_3)), q = s1 - s3;
// nu = (3K - 2G)/(2(3K + G)).
#include <vector>

#include "microplast/analysis/contacts.hpp"

namespace microplast::analysis {

struct NetworkModuli {
  double K2d_affine = 0, G_affine = 0, nu_affine = 0;
  double K2d = 0, G = 0, nu = 0;   ///< relaxed, every contact sticking (elastic reversal: the unloading stiffness)
  double K2d_sliding_free = 0, G_sliding_free = 0, nu_sliding_free = 0;  ///< relaxed, k_t = 0 at sliding contacts
  double area = 0;                 ///< box area used (m^2, per unit thickness)
  std::size_t contacts = 0, sliding = 0, free_particles = 0, boundary_particles = 0;
};

struct NetworkOptions {
  double k_n = 9.0e9, k_t = 3.0e8;  ///< Table 1 (N/m per m of thickness)
  double boundary_layer = 0;        ///< 0: one largest diameter
  double regularisation = 1e-9;     ///< relative spring tying every dof to the affine field (rattlers)
};

/// Box [x0, x1] x [y0, y1] from the snapshot's `box` comment.
std::array<double, 4> snapshot_box(const ContactSnapshot& snapshot);

/// Throws InputError if a contact names a particle that is not in `particles`.
NetworkModuli network_moduli(const ContactSnapshot& snapshot, const std::vector<Particle>& particles,
                             const NetworkOptions& options = {});

/// Poisson's ratio of an isotropic continuum from the plane-strain K_2d and G.
double poisson_from_k2d_g(double K2d, double G);

}  // namespace microplast::analysis
