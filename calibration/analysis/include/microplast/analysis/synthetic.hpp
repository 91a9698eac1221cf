#pragma once
// Synthetic contact sets and DEM-like time series with known parameters, for
// tests and for exercising the whole calibration before DEM data exist. A
// calibration made from them says so (provenance.source = "synthetic").
#include <filesystem>
#include <random>
#include <vector>

#include "microplast/analysis/contacts.hpp"

namespace microplast::analysis {

/// n directions in [0,180) drawn from N0 (1 + a cos 2(alpha - alpha0)), |a| <= 1.
std::vector<double> sample_fourier_angles(std::size_t n, double a, double alpha0_deg, std::mt19937_64& rng);

/// A snapshot whose contacts have the given directions, distinct random pairs
/// of ids in [0, n_particles), forces f_n = f0 (1 + a_n cos 2(alpha - 90)),
/// f_t = f0 a_t sin 2(alpha - 90) (so that forces lean towards sigma_1).
ContactSnapshot synthetic_snapshot(const std::vector<double>& alpha_deg, std::size_t n_particles,
                                   double f0, double a_n, double a_t, std::mt19937_64& rng);

struct SyntheticCampaign {
  std::size_t n_particles = 5651;
  // eq. (7) and the isotropic law
  double a7 = 0.009755, n7 = 0.6;
  double N_ref = 3.9, p_ref = 50e3, beta = 0.05;
  double noise_N = 2e-4;        ///< absolute noise on Z
  std::vector<double> iso_starts = {5e3, 20e3, 50e3, 100e3, 200e3};
  // Cam-clay-like compression: e = e_N - lambda ln(p/1 kPa), unloading kappa
  double e_N = 0.30, lambda = 0.008, kappa = 0.002, beta_unload = 0.015;
  std::vector<double> cycle_peaks = {50e3, 100e3, 200e3, 400e3, 800e3};
  double cycle_floor = 20e3;
  // eq. (8): Delta N_q / N0 = b_bin q/p  (N0 per 10-degree bin)
  double b_bin = 0.432;
  std::vector<double> shear_p = {25e3, 50e3, 100e3};
  double qp_peak = 0.75, qp_cs = 0.6, G = 3e7;
  /// eps_v = shear_contraction (eps_1 / 0.15) 4 (1 - eps_1 / 0.06): contraction to 0.4 x shear_contraction at
  /// eps_1 = 3 %, then dilation; 0: no volume change (no contracting branch to fit the hardening from)
  double shear_contraction = 0.004;
  double delta_alpha_slope_deg = 2.0;  ///< Delta alpha = c tau/sigma_N of steady contacts
  double f_at = 0.15;
};

/// Writes the campaign (time series, snapshots, manifest.json) into `dir`.
void write_synthetic_campaign(const SyntheticCampaign& spec, const std::filesystem::path& dir,
                              unsigned long long seed);

}  // namespace microplast::analysis
