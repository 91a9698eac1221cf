// Contact-fabric statistics (calibration/analysis/fabric, mobilized).
//
// Expected answers and tolerances:
//  - Rose: 36 bins centred on 10k degrees; each contact counted at alpha and
//    alpha + 180, so the bins sum to exactly 2 N_c and bin k equals bin k + 18.
//  - rose_table, the outline of the polar roses: 5 rows per bin and a closing row equal to the
//    first at its angle + 360 deg (181 rows), every value exact.
//  - Contacts sampled from N0 (1 + a cos 2(alpha - alpha0)), a = 0.3,
//    alpha0 = 70 deg, 4000 contacts, 200 seeds: the 95 % intervals from the
//    fabric tensor (delta method) cover the truth in 90-99 % of the seeds
//    (binomial 95 % band for 200 trials is about +-3 %), the pulls have mean
//    0 +- 0.2 and standard deviation 1 +- 0.15; the least-squares fit of the
//    bin counts agrees with the tensor estimate within 1 of its standard errors for a and
//    alpha0 on every seed (measured at most 0.67 and 0.53), and its mean error over the
//    seeds is within 3 standard errors of the mean (measured 0.6).
//  - Isotropic contacts: circle chi^2/dof = 1 (17 dof, sd 0.34 per set; mean of 200 seeds: 1 +- 0.08, 3.3 sd).
//  - Hand-made pair of states: steady/appearing/disappearing classified exactly,
//    including a pair stored in the opposite order and a pair whose alpha wraps
//    across 0/180; Delta alpha exact to 1e-12.
//  - Eq. (1): the maximum of tau/sigma_N over all tangent planes equals
//    tan(phi_mo) (Mohr) to 1e-6, reached at the mobilized plane; eq. (4) = tan(phi_mo) to 1e-12.
//  - Synthetic rotation Delta alpha = c tau/sigma_N (c = 3 deg): the fitted slope
//    recovers c within 1e-9 and the correlation is 1 to 1e-9.
//  - theta: a contact along sigma_1 has theta = 45 + phi_mo/2 on both planes.
//  - Eq. (5): the plane of zero normal strain increment gives zero dilatancy;
//    isochoric straining gives -d eps_N/d gamma = tan(phi_mo)/2 (Mohr), to 1e-12.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include <unistd.h>

#include "microplast/analysis/contacts.hpp"
#include "microplast/analysis/fabric.hpp"
#include "microplast/analysis/mobilized.hpp"
#include "microplast/analysis/synthetic.hpp"
#include "microplast/support/error.hpp"

using namespace microplast::analysis;
constexpr double kDeg = std::numbers::pi / 180.0;

TEST(Rose, BinsAreCentredAndEachContactIsCountedTwice) {
  EXPECT_EQ(rose_bin(0.0), 0);
  EXPECT_EQ(rose_bin(4.999), 0);
  EXPECT_EQ(rose_bin(5.0), 1);
  EXPECT_EQ(rose_bin(-4.0), 0);
  EXPECT_EQ(rose_bin(355.0), 0);
  EXPECT_EQ(rose_bin(90.0), 9);
  EXPECT_EQ(rose_bin(354.9), 35);
  std::mt19937_64 rng(1);
  const auto a = sample_fourier_angles(1000, 0.4, 30.0, rng);
  const auto n = rose_counts_of(a);
  double sum = 0;
  for (double v : n) sum += v;
  EXPECT_EQ(sum, 2000.0);
  for (int k = 0; k < 18; ++k) EXPECT_EQ(n[k], n[k + 18]);
}

// rose_table (public in fabric.hpp since session 32): the outline of gnuplot's polar figures.
// Expected, exactly (the angles are sums of multiples of 2.5): counts n_k = k + 1 give 36 * 5 + 1 =
// 181 rows; row 5k + e is (10k - 5 + 2.5 e, 10k, n_k); the last row repeats the first, (-5, 0, n_0),
// at angle -5 + 360 = 355 deg, so the outline is closed: the radial step from bin 35 (n = 36) back to
// bin 0 (n = 1) at 355 deg is drawn. Before the fix 180 rows ended at (355, 350, 36): the gap.
// With two named roses every column of the closing row equals the first row's.
TEST(Rose, OutlineTableIsClosedByItsFirstRowAgainOneTurnLater) {
  std::array<double, kRoseBins> n{}, m{};
  for (int k = 0; k < kRoseBins; ++k) {
    n[k] = k + 1;
    m[k] = 100 - k;
  }
  const microplast::CsvTable t = rose_table({"N", "M"}, {n, m});
  ASSERT_EQ(t.columns(), (std::vector<std::string>{"angle_deg", "centre_deg", "N", "M"}));
  ASSERT_EQ(t.n_rows(), std::size_t(kRoseBins * 5 + 1));
  for (int k = 0; k < kRoseBins; ++k)
    for (int e = 0; e <= 4; ++e) {
      const std::size_t r = 5 * k + e;
      EXPECT_EQ(t.at(r, "angle_deg"), 10.0 * k - 5.0 + 2.5 * e) << r;
      EXPECT_EQ(t.at(r, "centre_deg"), 10.0 * k) << r;
      EXPECT_EQ(t.at(r, "N"), k + 1.0) << r;
      EXPECT_EQ(t.at(r, "M"), 100.0 - k) << r;
    }
  const std::size_t last = t.n_rows() - 1;
  EXPECT_EQ(t.at(last - 1, "angle_deg"), 355.0);  // bin 35's upper edge, N = 36
  EXPECT_EQ(t.at(last - 1, "N"), 36.0);
  EXPECT_EQ(t.at(last, "angle_deg"), t.at(0, "angle_deg") + 360.0);
  EXPECT_EQ(t.at(last, "angle_deg"), 355.0);
  EXPECT_EQ(t.at(last, "centre_deg"), 0.0);
  EXPECT_EQ(t.at(last, "N"), 1.0);
  EXPECT_EQ(t.at(last, "M"), 100.0);
}

TEST(Fabric, FourierFitRecoversAnisotropyWithinItsStatisticalError) {
  const double a_true = 0.3, alpha0_true = 70.0;
  const int seeds = 200;
  int cover_a = 0, cover_alpha = 0;
  double pull_sum = 0, pull_sum2 = 0;
  double ls_sum = 0, ls_sum2 = 0, ls_gap_max = 0, ls_alpha_gap_max = 0;
  for (int s = 0; s < seeds; ++s) {
    std::mt19937_64 rng(1000 + s);
    const auto alpha = sample_fourier_angles(4000, a_true, alpha0_true, rng);
    const FourierFabric f = fit_fabric_angles(alpha);
    const double pull = (f.a - a_true) / f.a_se;
    pull_sum += pull;
    pull_sum2 += pull * pull;
    if (std::fabs(f.a - a_true) <= 1.96 * f.a_se) ++cover_a;
    if (std::fabs(line_difference_deg(f.alpha0_deg, alpha0_true)) <= 1.96 * f.alpha0_se_deg) ++cover_alpha;
    // Second, independent path: least squares on the bin counts.
    // (the two estimates come from the same sample: measured at most 0.67 / 0.53 standard errors
    // apart over these 200 seeds, so held to 1)
    EXPECT_NEAR(f.ls_a, f.a, 1.0 * f.a_se);
    ls_sum += f.ls_a - a_true;
    ls_sum2 += (f.ls_a - a_true) * (f.ls_a - a_true);
    ls_gap_max = std::max(ls_gap_max, std::fabs(f.ls_a - f.a) / f.a_se);
    ls_alpha_gap_max = std::max(ls_alpha_gap_max, std::fabs(line_difference_deg(f.ls_alpha0_deg, f.alpha0_deg)) / f.alpha0_se_deg);
    EXPECT_NEAR(line_difference_deg(f.ls_alpha0_deg, f.alpha0_deg), 0.0, 1.0 * f.alpha0_se_deg);
    EXPECT_NEAR(f.N0, 2.0 * 4000 / 36, 1e-9);
  }
  const double mean = pull_sum / seeds, sd = std::sqrt(pull_sum2 / seeds - mean * mean);
  EXPECT_GE(cover_a, 0.90 * seeds);
  EXPECT_LE(cover_a, 0.99 * seeds);
  EXPECT_GE(cover_alpha, 0.90 * seeds);
  EXPECT_LE(cover_alpha, 0.99 * seeds);
  EXPECT_NEAR(mean, 0.0, 0.2);
  EXPECT_NEAR(sd, 1.0, 0.15);
  const double ls_mean = ls_sum / seeds, ls_sd = std::sqrt(ls_sum2 / seeds - ls_mean * ls_mean);
  // the least-squares path is unbiased on its own: its mean error over the seeds within 3 of its
  // standard errors (measured 0.00088 against 0.0015)
  EXPECT_NEAR(ls_mean, 0.0, 3.0 * ls_sd / std::sqrt(double(seeds)));
  RecordProperty("ls_a_bias", std::to_string(ls_mean));
  RecordProperty("ls_a_sd", std::to_string(ls_sd));
  RecordProperty("ls_gap_max_in_se", std::to_string(ls_gap_max));
  RecordProperty("ls_alpha_gap_max_in_se", std::to_string(ls_alpha_gap_max));
}

TEST(Fabric, FabricTensorOfAKnownSetIsExact) {
  // As many contacts at 0 as at 90 deg: F = diag(1/2, 1/2), a = 0; all at 90: a = 2 (F22 - F11) = 2.
  std::vector<double> a(20, 90.0);
  const FourierFabric f = fit_fabric_angles(a);
  EXPECT_NEAR(f.F22, 1.0, 1e-12);
  EXPECT_NEAR(f.F11, 0.0, 1e-12);
  EXPECT_NEAR(f.a, 2.0, 1e-12);
  EXPECT_NEAR(f.alpha0_deg, 90.0, 1e-9);
  std::vector<double> cross(10, 0.0);  // ten at 0 deg and ten at 90 deg (the fit needs >= 10 contacts)
  cross.insert(cross.end(), 10, 90.0);
  const FourierFabric g = fit_fabric_angles(cross);
  EXPECT_NEAR(g.F11, 0.5, 1e-12);
  EXPECT_NEAR(g.F22, 0.5, 1e-12);
  EXPECT_NEAR(g.a, 0.0, 1e-12);
}

TEST(Fabric, IsotropicContactsFitACircle) {
  double chi = 0;
  for (int s = 0; s < 200; ++s) {
    std::mt19937_64 rng(50 + s);
    chi += fit_fabric_angles(sample_fourier_angles(3000, 0.0, 0.0, rng)).circle_chi2_dof / 200;
  }
  EXPECT_NEAR(chi, 1.0, 0.08);
}

namespace {
Contact C(std::int64_t i, std::int64_t j, double alpha) {
  Contact c;
  c.id_i = i;
  c.id_j = j;
  c.alpha_deg = alpha;
  c.branch_length = 0.007;
  c.f_n = 1;
  return c;
}
}  // namespace

TEST(Pairs, HandMadeStatesAreClassifiedExactly) {
  ContactSnapshot A, B;
  A.contacts = {C(0, 1, 10), C(1, 2, 50), C(2, 3, 100), C(4, 5, 179.5), C(6, 7, 0.5)};
  //   {0,1}: steady, stored reversed in B;  {1,2}: disappears;  {2,3}: steady, rotates +5
  //   {4,5}: steady, wraps 179.5 -> 1.0 (rotation +1.5);  {6,7}: disappears
  B.contacts = {C(1, 0, 12), C(2, 3, 105), C(5, 4, 1.0), C(8, 9, 80), C(3, 10, 95)};
  const PairChange pc = classify_contacts(A, B);
  ASSERT_EQ(pc.steady.size(), 3u);
  ASSERT_EQ(pc.appearing.size(), 2u);
  ASSERT_EQ(pc.disappearing.size(), 2u);
  EXPECT_EQ(pc.disappearing_alpha[0], 50.0);
  EXPECT_EQ(pc.disappearing_alpha[1], 0.5);
  EXPECT_EQ(pc.appearing_alpha[0], 80.0);
  EXPECT_EQ(pc.appearing_alpha[1], 95.0);
  EXPECT_NEAR(steady_angle_change_deg(pc.steady_alpha_before[0], pc.steady_alpha_after[0]), 2.0, 1e-12);
  EXPECT_NEAR(steady_angle_change_deg(pc.steady_alpha_before[1], pc.steady_alpha_after[1]), 5.0, 1e-12);
  EXPECT_NEAR(steady_angle_change_deg(pc.steady_alpha_before[2], pc.steady_alpha_after[2]), 1.5, 1e-12);
  EXPECT_NEAR(steady_angle_change_deg(1.0, 179.0), -2.0, 1e-12);
}

TEST(Pairs, DuplicatePairIsAnInputErrorNamingTheFile) {
  ContactSnapshot A, B;
  A.source = "a.contacts.csv";
  A.contacts = {C(0, 1, 10), C(1, 0, 12)};
  B.contacts = {C(0, 1, 10)};
  try {
    classify_contacts(A, B);
    FAIL() << "expected InputError";
  } catch (const microplast::InputError& e) {
    EXPECT_EQ(e.file(), "a.contacts.csv");
  }
}

// A snapshot file of this process in the temporary folder: mp_<tag>_<pid>.contacts.csv.
std::filesystem::path temporary_snapshot_path(const std::string& tag) {
  return std::filesystem::temp_directory_path() / ("mp_" + tag + "_" + std::to_string(::getpid()) + ".contacts.csv");
}

// A contact angle outside [0, 180) is an input error naming the file, the column, the row and the
// value as read: -1e-07, not std::to_string's "-0.000000" (until session 34), which looked in range.
TEST(ContactSnapshotReader, AnAngleJustBelowZeroIsRefusedWithItsValueAsRead) {
  const std::filesystem::path f = temporary_snapshot_path("alpha");
  {
    std::ofstream o(f);
    o << "# n_particles: 3\n"
      << "id_i,id_j,alpha_deg,branch_length,f_n,f_t,sliding\n"
      << "0,1,30,0.007,1.5,0.1,0\n"
      << "1,2,-1e-07,0.007,1.5,0.1,0\n";
  }
  try {
    (void)read_contact_snapshot(f);
    FAIL() << "an angle of -1e-07 deg was accepted";
  } catch (const microplast::InputError& e) {
    EXPECT_EQ(e.file(), f.string());
    EXPECT_EQ(e.field(), "alpha_deg");
    EXPECT_NE(std::string(e.what()).find("row 2: -1e-07 is outside [0, 180)"), std::string::npos) << e.what();
  }
  std::filesystem::remove(f);
}

// Since session 39: a pair listed twice in a snapshot file (here rows 1 and 3, the second with the ids swapped) is
// an input error naming the file, the id columns and both rows; before, `fabric` counted it twice in N(alpha) and
// Z and only `pairs` refused it, naming no row. Expected: exactly "row 3: the pair {1, 0} is already the contact of
// row 1"; the same file without row 3 reads its 2 contacts.
TEST(ContactSnapshotReader, APairListedTwiceIsRefusedNamingBothRows) {
  const std::filesystem::path f = temporary_snapshot_path("pair");
  const std::string head = "# n_particles: 3\nid_i,id_j,alpha_deg,branch_length,f_n,f_t,sliding\n"
                           "0,1,30,0.007,1.5,0.1,0\n1,2,60,0.007,1.5,0.1,0\n";
  std::ofstream(f) << head << "1,0,30,0.007,1.5,0.1,0\n";
  try {
    (void)read_contact_snapshot(f);
    ADD_FAILURE() << "a pair listed twice was accepted";
  } catch (const microplast::InputError& e) {
    EXPECT_EQ(e.file(), f.string());
    EXPECT_EQ(e.field(), "id_i,id_j");
    EXPECT_NE(std::string(e.what()).find("row 3: the pair {1, 0} is already the contact of row 1"), std::string::npos)
        << e.what();
  }
  std::ofstream(f) << head;
  EXPECT_EQ(read_contact_snapshot(f).contacts.size(), 2u);
  std::filesystem::remove(f);
}

// Since session 40: a particle id must be an integer a double holds exactly, [0, 2^53), in a contact snapshot and in
// a particles file. Before, any integral double passed and was converted to int64_t: 1e300 and 1e19 (undefined
// behaviour) became some particle's id and `fabric` counted the contact. Expected: the file, the column and
// "row 2: must be an integer in [0, 2^53)" for 1e300 and for 2^53 = 9007199254740992; 2^53 - 1 is read exactly.
TEST(ContactSnapshotReader, AnIdBeyondTheIntegersADoubleHoldsIsRefusedNamingItsRow) {
  const std::filesystem::path f = temporary_snapshot_path("big_id");
  const std::string head = "# n_particles: 3\nid_i,id_j,alpha_deg,branch_length,f_n,f_t,sliding\n0,1,30,0.007,1.5,0.1,0\n";
  const struct { std::string row, field; } refused[] = {{"1e300,2,60,0.007,1.5,0.1,0\n", "id_i"},
                                                        {"1,9007199254740992,60,0.007,1.5,0.1,0\n", "id_j"}};
  for (const auto& c : refused) {
    std::ofstream(f) << head << c.row;
    try {
      (void)read_contact_snapshot(f);
      ADD_FAILURE() << "accepted: " << c.row;
    } catch (const microplast::InputError& e) {
      EXPECT_EQ(e.file(), f.string());
      EXPECT_EQ(e.field(), c.field);
      EXPECT_NE(std::string(e.what()).find("row 2: must be an integer in [0, 2^53)"), std::string::npos) << e.what();
    }
  }
  std::ofstream(f) << head << "9007199254740991,2,60,0.007,1.5,0.1,0\n";
  const auto s = read_contact_snapshot(f);
  ASSERT_EQ(s.contacts.size(), 2u);
  EXPECT_EQ(s.contacts[1].id_i, std::int64_t{9007199254740991});
  std::filesystem::remove(f);
  const std::filesystem::path p = std::filesystem::temp_directory_path() /
                                  ("mp_big_id_" + std::to_string(::getpid()) + ".particles.csv");
  std::ofstream(p) << "id,x,y,r\n0,0,0,0.0025\n1e19,0.01,0,0.0025\n";
  try {
    (void)read_particles(p);
    ADD_FAILURE() << "a particle id of 1e19 was accepted";
  } catch (const microplast::InputError& e) {
    EXPECT_EQ(e.file(), p.string());
    EXPECT_EQ(e.field(), "id");
    EXPECT_NE(std::string(e.what()).find("row 2: must be an integer in [0, 2^53)"), std::string::npos) << e.what();
  }
  std::filesystem::remove(p);
}

TEST(StressRatio, TangentPlaneMaximumIsTheMobilizedFriction) {
  const double s1 = 110e3, s3 = 50e3;
  const double phi = mobilized_friction_deg(s1, s3);
  double best = 0, best_alpha = 0;
  for (int k = 0; k < 180000; ++k) {
    const double a = k * 0.001;
    const double r = std::fabs(tangent_plane_stress_ratio(s1, s3, a));
    if (r > best) { best = r; best_alpha = a; }
  }
  EXPECT_NEAR(best, std::tan(phi * kDeg), 1e-6);
  // The tangent plane is the mobilized plane: the contact normal is the plane normal, at 45 -+ phi/2.
  const double d1 = std::fabs(line_difference_deg(best_alpha, 45.0 - phi / 2)),
               d2 = std::fabs(line_difference_deg(best_alpha, 135.0 + phi / 2));
  EXPECT_LT(std::min(d1, d2), 0.01);
  EXPECT_NEAR(mobilized_stress_ratio(s1, s3), std::tan(phi * kDeg), 1e-12);
  EXPECT_NEAR(tangent_plane_stress_ratio(s1, s1, 33.0), 0.0, 1e-15);
}

TEST(StressRatio, DeltaAlphaSlopeIsRecoveredFromAKnownRotation) {
  const double s1 = 70e3, s3 = 30e3, c = 3.0;
  std::mt19937_64 rng(7);
  const auto alpha = sample_fourier_angles(20000, 0.0, 0.0, rng);
  ContactSnapshot A = synthetic_snapshot(alpha, 10000, 1, 0, 0, rng), B = A;
  for (auto& k : B.contacts) {
    // every contact of a bin turns by c * tau/sigma_N at the bin centre
    const double centre = rose_bin_centre_deg(rose_bin(k.alpha_deg));
    double na = k.alpha_deg + c * tangent_plane_stress_ratio(s1, s3, centre);
    if (na < 0 || na >= 180) { na = direction_deg(na); std::swap(k.id_i, k.id_j); }
    k.alpha_deg = na;
  }
  const AngleChangeRose r = angle_change_rose(classify_contacts(A, B), s1, s3);
  EXPECT_NEAR(r.slope_deg, c, 1e-9);
  EXPECT_NEAR(r.correlation, 1.0, 1e-9);
}

TEST(MobilizedPlane, ContactAlongSigma1HasPositiveTheta) {
  const double phi = 20.0;
  EXPECT_NEAR(theta_plane1_deg(90.0, phi), 45.0 + phi / 2, 1e-12);
  EXPECT_NEAR(theta_plane2_deg(90.0, phi), 45.0 + phi / 2, 1e-12);
  EXPECT_NEAR(theta_plane1_deg(0.0, phi), -45.0 + phi / 2, 1e-12);
  EXPECT_NEAR(theta_plane2_deg(0.0, phi), -45.0 + phi / 2, 1e-12);
  // Mirror symmetry about the vertical: the two planes see mirrored contacts alike.
  EXPECT_NEAR(theta_plane1_deg(30.0, phi), theta_plane2_deg(150.0, phi), 1e-12);
  // Isotropic fabric, radial forces: theta_bar = phi_c_bar = delta = 0 (to sampling error).
  std::mt19937_64 rng(3);
  const auto s = synthetic_snapshot(sample_fourier_angles(40000, 0.0, 0.0, rng), 20000, 1, 0, 0, rng);
  const auto m = mobilized_plane_stats(s.contacts, 80e3, 40e3);
  EXPECT_NEAR(m.theta_bar_deg, 0.0, 4 * m.theta_bar_se_deg);
  EXPECT_NEAR(m.delta_deg, 0.0, 1e-9);
}

TEST(MobilizedPlane, DilatancyOfEq5FollowsMohrsCircleOfStrainIncrements) {
  const double phi = 25.0, sp = std::sin(phi * kDeg);
  EXPECT_NEAR(mobilized_dilatancy(1.0, -1.0, phi), std::tan(phi * kDeg) / 2, 1e-12);
  const double d3 = (sp - 1) / (1 + sp);  // zero normal strain increment on the plane
  EXPECT_NEAR(mobilized_dilatancy(1.0, d3, phi), 0.0, 1e-12);
  EXPECT_GT(mobilized_dilatancy(1.0, -2.0, phi), mobilized_dilatancy(1.0, -1.0, phi));  // dilation is positive
}
