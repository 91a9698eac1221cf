#pragma once
// Contact-fabric statistics of one snapshot and between two snapshots.
//
// N(alpha): counts in 10-degree bins over 360 degrees. Each contact is a line
// (alpha in [0,180)), so the 360-degree rose counts it at alpha and alpha+180;
// bin k is centred on 10k degrees ([10k-5, 10k+5)), so the sigma_1 (90 deg) and
// sigma_3 (0 deg) directions have bins of their own. Fitted shapes:
//   circle:          N(alpha) = N0                              (isotropic)
//   Fourier (2nd):   N(alpha) = N0 (1 + a cos 2(alpha - alpha0))
// a and alpha0 come from the fabric tensor F = <n (x) n> (Satake):
//   <cos 2 alpha> = (a/2) cos 2 alpha0,  <sin 2 alpha> = (a/2) sin 2 alpha0,
// so a = 2 (F1 - F2), alpha0 = major principal direction, with standard errors
// from the sample variances (delta method); and, independently, from a GSL
// weighted least-squares fit of the bin counts (Poisson weights).
#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include "microplast/analysis/contacts.hpp"
#include "microplast/support/csv.hpp"

namespace microplast::analysis {

constexpr int kRoseBins = 36;         ///< 10-degree bins over 360 degrees
constexpr double kRoseBinDeg = 10.0;

/// Bin index (0..35) of a 360-degree direction; bins centred on 10k degrees.
int rose_bin(double angle_deg);
/// Centre (degrees) of rose bin k.
inline double rose_bin_centre_deg(int k) { return kRoseBinDeg * k; }

/// N(alpha) over 360 degrees (each contact counted at alpha and alpha+180).
std::array<double, kRoseBins> rose_counts(const std::vector<Contact>& contacts);
/// Same for a list of directions in [0,180).
std::array<double, kRoseBins> rose_counts_of(const std::vector<double>& alpha_deg);

/// The outline of 10-degree roses for gnuplot's polar mode, drawn with "lines" (the pipeline's
/// fig06, fig07 and microplast-calibrate's `fabric` roses). gnuplot 5.4 refuses the 'steps' style in
/// polar mode ("This plot style is not available in polar mode"): each bin is an arc from its lower
/// to its upper edge (five rows, 2.5 degrees apart, angle_deg = 10k - 5 ... 10k + 5), consecutive
/// bins meet in a radial step at their common edge, and a last row repeats the first (bin 0 at its
/// lower edge, -5 deg) one turn later, at 355 deg, so that the outline is closed: the step from
/// bin 35 to bin 0 is drawn (before session 32 it was missing, a gap at 355 deg in every rose; an
/// item of session 31's audit).
/// Columns angle_deg, centre_deg (the row's bin centre), then one column per name with that rose's
/// count of the bin; kRoseBins * 5 + 1 rows.
CsvTable rose_table(const std::vector<std::string>& names, const std::vector<std::array<double, kRoseBins>>& n);

struct FourierFabric {
  std::size_t contacts = 0;
  double N0 = 0;                 ///< circle radius: mean count per 10-degree bin (= 2 N_c / 36)
  double N0_se = 0;
  double a = 0, a_se = 0;        ///< anisotropy, from the fabric tensor
  double alpha0_deg = 0, alpha0_se_deg = 0;  ///< principal direction in [0,180)
  double F11 = 0, F22 = 0, F12 = 0;          ///< fabric tensor (1 = x horizontal, 2 = y vertical)
  // Least-squares fit of the 36 bin counts (GSL), the independent second path:
  double ls_N0 = 0, ls_a = 0, ls_alpha0_deg = 0;
  double ls_N0_ci = 0, ls_a_ci = 0, ls_alpha0_ci_deg = 0;  ///< 95% half-widths
  double ls_r2 = 0;
  double circle_chi2_dof = 0;    ///< chi^2/dof of the circle (Poisson): ~1 if isotropic
  double fourier_chi2_dof = 0;   ///< chi^2/dof of the Fourier fit
  /// N0 (1 + a cos 2(alpha - alpha0)) with the tensor estimates.
  double evaluate(double alpha_deg) const;
};

/// The fewest contacts the Fourier fit of N(alpha) takes (fit_fabric throws std::invalid_argument below).
inline constexpr std::size_t kMinFabricContacts = 10;

/// An InputError naming the snapshot's file, field '(contacts)', when it has fewer contacts than
/// the fits of N(alpha) take (kMinFabricContacts); for a snapshot read from a file, before any fit
/// (until session 34 such a file ended in "fit_fabric: need at least 10 contacts, got 0", exit 1).
void require_fabric_contacts(const ContactSnapshot& s);

/// Fabric-tensor and least-squares estimates of one contact set.
FourierFabric fit_fabric(const std::vector<Contact>& contacts);
FourierFabric fit_fabric_angles(const std::vector<double>& alpha_deg);

// ---- two states: steady, appearing, disappearing contacts (Fig. 7) ---------

struct PairChange {
  std::vector<double> steady_alpha_before, steady_alpha_after;  ///< same order
  std::vector<double> appearing_alpha;     ///< in B, not in A
  std::vector<double> disappearing_alpha;  ///< in A, not in B (angle in A)
  std::vector<const Contact*> appearing, disappearing;  ///< into the snapshots
  std::vector<std::pair<const Contact*, const Contact*>> steady;  ///< (in A, in B)
};

/// Classifies contacts by the unordered pair {id_i, id_j}. Duplicate pairs in
/// one snapshot are an input error (InputError naming the file).
PairChange classify_contacts(const ContactSnapshot& a, const ContactSnapshot& b);

/// Change of contact angle of a steady contact, degrees, counterclockwise
/// positive, in [-90, 90).
double steady_angle_change_deg(double before_deg, double after_deg);

/// Eq. (1): tau/sigma_N on the tangent plane at contact angle alpha.
double tangent_plane_stress_ratio(double sigma_1, double sigma_3, double alpha_deg);

struct AngleChangeRose {
  std::array<double, kRoseBins> mean_delta_alpha_deg{};  ///< per 10-deg bin of alpha in A
  std::array<double, kRoseBins> se_delta_alpha_deg{};
  std::array<double, kRoseBins> count{};
  std::array<double, kRoseBins> tau_over_sigma{};         ///< eq. (1) at the bin centre
  double slope_deg = 0, slope_se_deg = 0;  ///< least squares Delta alpha = c * tau/sigma_N
  double correlation = 0;                  ///< Pearson r over the bins
};

/// Fig. 8: mean Delta alpha of steady contacts per bin of their initial angle,
/// against eq. (1) evaluated with the final state's stresses (the peak).
AngleChangeRose angle_change_rose(const PairChange& change, double sigma_1, double sigma_3);

}  // namespace microplast::analysis
