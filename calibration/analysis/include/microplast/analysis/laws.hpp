#pragma once
// The laws fitted from DEM time series and snapshots (paper section 4 and the
// rest of the model). Every function takes plain data so tests can feed
// synthetic series with known parameters.
#include <functional>
#include <string>
#include <vector>

#include "microplast/analysis/fabric.hpp"
#include "microplast/analysis/nlfit.hpp"
#include "microplast/support/csv.hpp"

namespace microplast::analysis {

/// The columns of a DEM time series the fits use (docs/csv_schema.md).
struct Series {
  std::string file;
  std::vector<double> t, eps_1, eps_3, eps_v, sigma_1, sigma_3, p, q, e, Z;
  /// Volumetric strain of the skeleton from the void ratio, (e_0 - e)/(1 + e_0)
  /// with e_0 the first row: immune to strain resets between DEM stages; used
  /// by the isotropic analyses (elasticity, plastic strain).
  std::vector<double> eps_v_e;
  /// The DEM `stage` column (docs/csv_schema.md) when the table has one, else empty:
  /// unload_branches starts a branch at the last row of a stage.
  std::vector<double> stage;
  /// sigma_1_contact, sigma_3_contact (the Love-Weber stress of the contact forces, DEM
  /// columns of docs/csv_schema.md) when the table has both, else empty.
  std::vector<double> sigma_1_contact, sigma_3_contact;
  std::size_t dropped = 0;  ///< rows with p <= 0 (loose gas before jamming) left out
  std::size_t size() const { return t.size(); }
};
/// Extracts and checks the columns (t, eps_1, eps_3, eps_v, sigma_1, sigma_3,
/// p, q, e, coordination; stage if present); throws InputError naming the file and the column.
/// Rows with p <= 0 (an unjammed specimen during preparation) are dropped.
Series series_from_table(const CsvTable& table, const std::string& file);

/// Indices of the virgin loading branch: p at or above its running maximum.
std::vector<std::size_t> loading_branch(const std::vector<double>& p);

// ---- eq. (7): Delta N_p / N = a ((p_x - p)/p)^n -----------------------------
struct Eq7Point {
  double p_start = 0;  ///< p of the start state, the origin of x (the measured hold, or the nominal p interpolated)
  double p_x = 0, x = 0;
  double y = 0;     ///< (N_x - N_start)/N_start with N_start the start state's N
  double N_x = 0;   ///< N at p_x
  int group = 0;    ///< one group per (run, starting p)
  double p_nominal = 0;  ///< the requested starting p (manifest p_starts): selects and labels the start
};
/// Servo accuracy of a DEM hold: a hold ends within this fraction of its target.
/// The session-6 set (fixed servo, calibration/data/dem/*_5651_s6) ends its holds
/// 0.5-1.4 % below target (49.32, 98.93, 198.45 kPa ...), session 2's 0.02-1.4 %
/// above (docs/dem_studies/eq7_s6/README.md, table N1): 2 % covers both.
inline constexpr double kEq7StartTolerance = 0.02;
/// The points of eq. (7) from one isotropic run. The loading branch is the
/// states at or above the running maximum of p, with strictly increasing p.
/// For each requested starting p (p_nominal): the start is the first loading
/// state within +- start_tolerance of p_nominal (the measured hold; its p is
/// the origin of x and it is the group's x = 0 point); if no state is that
/// close, the start is p_nominal itself with N interpolated in ln p. Then every
/// later loading state gives x = (p_x - p_start)/p_start, y = N_x/N_start - 1.
/// Groups are numbered first_group + (index of the start): in a pooled fit,
/// give each run the number of groups of the runs before it (their starts
/// may differ in number), so that no two runs share a group.
std::vector<Eq7Point> eq7_points(const Series& iso, const std::vector<double>& p_starts, std::size_t first_group = 0,
                                 double start_tolerance = kEq7StartTolerance, double max_ratio = 1e9);
/// The fit treats N at the start of each group as a free parameter,
///   N_x = N_start,g (1 + a ((p_x - p)/p)^n),
/// so that the noise of the single measured N at the start is not passed on,
/// correlated, to every point of its group (which would make the intervals
/// far too narrow).
struct Eq7Fit {
  FitResult pooled;                    ///< a, n (then N_start of each group) over all starting p
  std::vector<double> y;               ///< Delta N_p / N per point with the fitted N_start of its group
  std::vector<double> starts;          ///< nominal starting p of each per-start fit
  std::vector<FitResult> per_start;    ///< a, n for each nominal starting p (every run's group of it, pooled)
  std::vector<std::vector<double>> n_starts;  ///< starting guesses tried
};
Eq7Fit fit_eq7(const std::vector<Eq7Point>& points,
               const std::vector<double>& n_guesses = {0.3, 0.6, 1.0}, std::size_t min_group_points = 5);

/// The points with x <= x_max (a common window of (p_x - p)/p for every start).
std::vector<Eq7Point> eq7_window(const std::vector<Eq7Point>& points, double x_max);
/// The points whose nominal starting p is one of `p_starts` (relative tolerance 1e-6).
std::vector<Eq7Point> eq7_select_starts(const std::vector<Eq7Point>& points, const std::vector<double>& p_starts);
/// The largest x reached from every starting p: min over groups of the group's largest x.
double eq7_common_x_max(const std::vector<Eq7Point>& points);
/// What the x range alone does to n: the exponent of a x^n fitted (least
/// squares) to y = N_law(p_start (1 + x)) / N_law(p_start) - 1 at the given x,
/// for an isotropic law N_law(p) without noise. For a power law N ~ p^beta,
/// y = (1 + x)^beta - 1 has the local exponent beta x (1+x)^(beta-1) / y,
/// falling from 1 at x -> 0 to beta at large x: a start at low p (large x)
/// gives a smaller n than one at high p even when the law is the same.
struct Eq7Implied { double a = 0, n = 0; };
Eq7Implied eq7_implied(const std::function<double(double)>& N_law, double p_start, const std::vector<double>& x);

/// Jamming-type isotropic law N = N_c + c (p/p_ref)^gamma (harmonic disks:
/// Z - Z_c ~ p^(1/2) near jamming, O'Hern et al. 2003): the relative change
/// Delta N/N from a start p then grows with p, which a power law cannot show.
FitResult fit_jamming_law(const std::vector<double>& p, const std::vector<double>& N, double p_ref);

// ---- eq. (8): Delta N_q / N = b q/p ------------------------------------------
struct Eq8Point {
  double p = 0, q_over_p = 0;
  double dNq_bins = 0;     ///< [N(90)+N(270)]/2 - ref  +  ref - [N(0)+N(180)]/2 (bin counts)
  double dNq_fourier = 0;  ///< same from the fitted N0 (1 + a cos 2(alpha - alpha0))
  double N_bin = 0;        ///< reference circle radius N0 (count per 10-degree bin)
  double N_total = 0;      ///< reference total of the 360-degree rose (= 36 N0 = 2 N_c)
  double a = 0, a_se = 0;  ///< anisotropy of this state
};
Eq8Point eq8_point(const std::vector<Contact>& reference, const std::vector<Contact>& current,
                   double sigma_1, double sigma_3);
struct Eq8Fit {
  FitResult per_bin;        ///< y = dNq_fourier / N_bin
  FitResult total;          ///< y = dNq_fourier / N_total
  FitResult per_bin_counts; ///< y = dNq_bins / N_bin (raw bins, noisier)
};
Eq8Fit fit_eq8(const std::vector<Eq8Point>& points);

/// kappa = a / b with a first-order 95 % interval (independent errors).
struct Ratio { double value = 0, ci_low = 0, ci_high = 0; };
Ratio ratio_ci(double a, double a_se, double b, double b_se);

// ---- isotropic law, elasticity, hardening, Cam-clay ---------------------------
/// N_iso(p) = N_ref (p/p_ref)^beta on the loading branch (p_ref fixed).
FitResult fit_isotropic_law(const std::vector<double>& p, const std::vector<double>& N, double p_ref);

struct UnloadBranch {
  std::size_t begin = 0, end = 0;  ///< indices [begin, end] from the reversal to the next minimum
  double p_max = 0, p_min = 0, p_mean = 0;
  double K_2d = 0;        ///< dp/d eps_v (2D bulk modulus, plane strain) = p_mean / (d eps_v/d ln p); 0 if not unloading
  double kappa_e = 0;     ///< -de/d ln p (Cam-clay kappa)
  double N_max = 0, eps_v_max = 0, e_max = 0;
  std::vector<double> tangent_p, tangent_K;  ///< dp/d eps_v by central differences inside the branch
  /// Rows the branch's fits used: begin..end (>= 4), or 2 for a branch measured between its hold ends
  /// (from_hold_ends).
  std::size_t points = 0;
  /// The unloading took too few output rows to be walked (fewer than 3 after the hold end, e.g. 1500 disks,
  /// whose stages are shorter): K_2d and kappa_e are the log-secants between the hold end it leaves and the
  /// last row of its own stage (both at rest under the servo), no tangents.
  bool from_hold_ends = false;
};
/// Unloading branches. A branch begins at the last row of a stage (with no
/// `stage` column: any row) whose next row has a lower p: the hold end the
/// unloading leaves, not a running maximum (a loading step's overshoot row
/// is the running maximum but not where the unloading starts). It runs while
/// p stays within 5 % of its running minimum and below the start, and ends at
/// that minimum, where the reload begins; kept if p dropped by at least
/// `min_drop` (relative) over at least 3 rows. With a `stage` column, an unloading whose walk has fewer
/// rows is measured between its two rest states instead, the hold end and the last row of the unloading's
/// stage, if p dropped by `min_drop` between them (UnloadBranch::from_hold_ends; since session 35: before,
/// such a branch was left out, and a 1500-disk isotropic preset gave none of its three).
std::vector<UnloadBranch> unload_branches(const Series& s, double min_drop = 0.2);

struct Elasticity {
  FitResult K2d_law;      ///< K_2d(p) = K2d_ref (p/p_ref)^m_K from the unloading branches
  double G = 0;           ///< shear modulus from the start of shearing (plane strain: dq = 2G d(e1-e3))
  double G_p = 0;         ///< mean stress where G was measured
  double nu = 0;          ///< from K_3d and G
  double K3d_ref = 0;     ///< 3D bulk modulus at p_ref: K_3d = K_2d - G/3
  double m_K = 0;
  bool nu_measured = false;
};
/// G from the first points of a constant-p shear series (q/p below `q_over_p_max`, at least 4 rows).
double initial_shear_modulus(const Series& shear, double q_over_p_max = 0.1);

/// Plastic volumetric strain along a series: eps_v - integral of dp / K_2d(p).
std::vector<double> plastic_volumetric_strain(const Series& s, double K2d_ref, double m_K, double p_ref);

struct Ncl { FitResult line; double lambda = 0, e_N = 0; };
/// e = e_N - lambda ln(p / 1 kPa) on the loading branch with p >= p_min.
Ncl fit_ncl(const Series& iso, double p_min);

struct ShearSummary {
  std::string file;
  double p = 0;
  double R_peak = 0, phi_peak_deg = 0, eps_1_peak = 0, q_over_p_peak = 0;
  double R_end = 0, phi_end_deg = 0, q_over_p_end = 0;  ///< mean over the last 10 % of eps_1
  double phi_zero_dilatancy_deg = 0;  ///< phi_mo where d eps_v / d eps_1 changes sign (0 if never)
  /// The peak of the same running mean of the contact (Love-Weber) stresses, and its eps_1 from
  /// the start of the series; 0 when the series has no contact columns. The wall peak (R_peak)
  /// is the paper's macroscopic figure; with the wall sigma_3 mirroring sigma_1's stick-slip
  /// (held p) it reads higher than the contact stress (docs/dem.md, session 10).
  double R_peak_contact = 0, eps_1_peak_contact = 0;
  bool dilates = false;
  double eps_v_min = 0;
};
/// Peak and end values from a running mean of sigma_1 and sigma_3 over
/// +- `half_window` of eps_1 (the instantaneous wall stresses of a DEM
/// specimen fluctuate by 10-20 %); half_window = 0: instantaneous values.
ShearSummary summarize_shear(const Series& s, double half_window = 0.0025);

/// Running mean of y over +- half_window of x (x sorted ascending).
std::vector<double> running_mean(const std::vector<double>& x, const std::vector<double>& y, double half_window);

// ---- hardening from the contraction in shear -----------------------------------
/// Along a constant-p shear series, the model's consistency condition gives
/// p_x at every state on the yield surface of eq. (10):
///   p_x = p (1 + (q/(kappa p))^(1/n)),
/// and with N as the hardening variable, p_x = p_ref (N/N_ref)^(1/beta) and
/// dN/N = h_N d eps_v^p, so ln p_x = c + (h_N/beta) eps_v^p. At constant p the
/// elastic volumetric strain does not change, eps_v^p = eps_v - eps_v(0). The
/// slope is fitted over the contracting branch (from the start of shearing to
/// the largest contraction, where the plastic volume change reverses), q/p
/// from a running mean over +- half_window of eps_1.
/// Modified Cam-clay, the same with its ellipse: p_c = p + q^2/(M^2 p),
/// d ln p_c = (1 + e)/(lambda - kappa) d eps_v^p.
struct ShearHardening {
  FitResult line;               ///< ln(p_x/p) = c0 + slope eps_v^p
  double slope = 0, slope_se = 0;
  double eps_v_max = 0, eps_1_at_max = 0, q_over_p_at_max = 0;
  std::vector<double> eps_1, eps_v_p, ln_px_over_p;  ///< the fitted points
};
ShearHardening fit_shear_hardening_eq10(const Series& s, double kappa, double n, double half_window = 0.0025);
ShearHardening fit_shear_hardening_mcc(const Series& s, double M, double half_window = 0.0025);

/// Derivative d(y)/d(x) at index i by a least-squares line over a window of
/// +- `half_width` in x.
double local_slope(const std::vector<double>& x, const std::vector<double>& y, std::size_t i,
                   double half_width);

}  // namespace microplast::analysis
