// Fits added in the second session (calibration/analysis: network.hpp, laws.hpp).
//
// Expected answers and tolerances:
//  - Affine contact-network moduli of any contact set: K_2d = sum l^2 k_n / (4A)
//    and G = sum l^2 (k_n cos^2 2a + k_t sin^2 2a) / (4A) (closed forms of the
//    affine strain field), to 1e-10 relative.
//  - Hexagonal lattice of equal disks (every interior disk has 6 neighbours:
//    each is a centre of inversion and the tangential torques cancel), so the
//    affine field is the equilibrium: relaxed K_2d and G = affine to 1e-8; and
//    for the full lattice K_2d = (sqrt 3 / 2) k_n, G = (sqrt 3 / 4)(k_n + k_t)
//    up to the missing neighbours at the box edges (checked through the sums).
//  - A disordered (randomly diluted) lattice: relaxed G < affine G (Voigt bound)
//    and relaxed K_2d <= affine K_2d.
//  - nu from K_2d and G: K_2d = 1.2, G = 0.6 (K = 1) gives nu = 0.25 exactly.
//  - Hardening from the contraction in shear: a noise-free constant-p series
//    built from the model's own consistency condition, q/p = kappa (exp(s eps_v^p) - 1)^n,
//    contracting to eps_v = 1.5e-3 at eps_1 = 1 % and then dilating, gives the
//    slope s = d ln p_x / d eps_v^p to 1e-6 relative, and the reversal point
//    exactly; the Cam-clay form the same with p_c/p = 1 + (q/(M p))^2.
//  - Eq. (7) and the shape of N(p): for N = N_ref (p/p_ref)^beta (beta = 0.5),
//    the exponent of a x^n fitted to (1 + x)^beta - 1 tends to 1 for small x
//    (x <= 0.01: within 0.01) and falls towards beta for large x (x up to 1e6:
//    within 0.05 of beta); for a jamming law N = N_c + c (p/p_ref)^gamma the
//    per-start a grows with the starting p and a fit of one (a, n) to every
//    start over its whole range gives an n below every per-start n (the
//    mechanism behind "n depends on the starting p").
//  - Jamming-law fit on noisy data (sd 0.003 on N, 10 holds 5 kPa - 1 MPa,
//    200 seeds): the 95 % interval of gamma covers the truth in 88-99 %.
//  - phi_mo at zero dilatancy (summarize_shear) is read from the running means of sigma_1, sigma_3 over
//    +-0.25 % of eps_1 (the window of R_peak), not from the raw row: a constant-p series with sigma_1 = 100 kPa,
//    sigma_3 = 50 kPa and one row of sigma_1 = 300 kPa exactly at the largest contraction gives
//    R = (4 x 100 + 300)/5 / 50 = 2.8, phi = asin(1.8/3.8) = 28.275 deg (1e-9), not the raw row's 45.58 deg.
//  - The contact-stress peak (ShearSummary::R_peak_contact): series_from_table reads sigma_1_contact,
//    sigma_3_contact, and summarize_shear takes the same +-0.25 % running-mean peak of them. A series with
//    a wall spike (sigma_1 300 kPa at eps_1 = 4 %, else 100 kPa; sigma_3 50 kPa) and a contact sigma_1 of
//    90 kPa with one row of 100 kPa at 7 % (sigma_3_contact 50 kPa) gives R_peak = 2.8 at 4 % and
//    R_peak_contact = (4 x 90 + 100)/5 / 50 = 1.84 at 7 % (1e-12; located at 3.8 % and 6.8 %, the first row
//    whose window holds the spike); without the contact columns 0.
//  - A NaN or inf in a column series_from_table reads (sigma_1, coordination, sigma_3_contact) is an
//    InputError naming the file, the column and the row; one in a column it does not read is not.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>

#include "microplast/analysis/laws.hpp"
#include "microplast/analysis/network.hpp"
#include "microplast/support/csv.hpp"
#include "microplast/support/error.hpp"

using namespace microplast::analysis;

namespace {
constexpr double kN = 9.0e9, kT = 3.0e8;

// Hexagonal lattice of disks of diameter d in a box (walls just outside).
struct Lattice {
  ContactSnapshot snap;
  std::vector<Particle> particles;
};
Lattice hex_lattice(int nx, int ny, double d, double keep_fraction = 1.0, unsigned seed = 1) {
  Lattice L;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  const double h = d * std::sqrt(3.0) / 2;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      Particle p;
      p.id = j * nx + i;
      p.x = d * (i + 0.5 * (j % 2)) + d;
      p.y = h * j + d;
      p.r = d / 2;
      L.particles.push_back(p);
    }
  for (std::size_t a = 0; a < L.particles.size(); ++a)
    for (std::size_t b = a + 1; b < L.particles.size(); ++b) {
      const double dx = L.particles[b].x - L.particles[a].x, dy = L.particles[b].y - L.particles[a].y;
      const double l = std::hypot(dx, dy);
      if (std::fabs(l - d) > 1e-9 * d) continue;
      if (u(rng) > keep_fraction) continue;
      Contact c;
      double al = std::atan2(dy, dx) * 180 / std::numbers::pi;
      c.id_i = L.particles[a].id;
      c.id_j = L.particles[b].id;
      if (al < 0) { al += 180; std::swap(c.id_i, c.id_j); }
      if (al >= 180) al -= 180;
      c.alpha_deg = al;
      c.branch_length = l;
      c.f_n = 1;
      L.snap.contacts.push_back(c);
    }
  double x0 = 1e9, x1 = -1e9, y0 = 1e9, y1 = -1e9;
  for (const auto& p : L.particles) {
    x0 = std::min(x0, p.x - p.r);
    x1 = std::max(x1, p.x + p.r);
    y0 = std::min(y0, p.y - p.r);
    y1 = std::max(y1, p.y + p.r);
  }
  char box[200];
  std::snprintf(box, sizeof box, "%.17g %.17g %.17g %.17g", x0, x1, y0, y1);
  L.snap.meta["box"] = box;
  L.snap.meta["n_particles"] = std::to_string(L.particles.size());
  return L;
}

double area_of(const ContactSnapshot& s) {
  const auto b = snapshot_box(s);
  return (b[1] - b[0]) * (b[3] - b[2]);
}
}  // namespace

TEST(NetworkModuli, AffineModuliEqualTheClosedFormSumsForAnyContactSet) {
  Lattice L = hex_lattice(20, 16, 5e-3, 0.7, 3);
  // move the particles (any fabric) and take the branch vectors from the new positions
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  for (auto& p : L.particles) { p.x += 4e-4 * u(rng); p.y += 4e-4 * u(rng); }
  for (auto& c : L.snap.contacts) {
    const auto& a = L.particles[c.id_i];
    const auto& b = L.particles[c.id_j];
    c.branch_length = std::hypot(b.x - a.x, b.y - a.y);
    c.alpha_deg = std::atan2(b.y - a.y, b.x - a.x) * 180 / std::numbers::pi;  // in (0, 180): j is above or right of i
    if (c.alpha_deg < 0) { c.alpha_deg += 180; std::swap(c.id_i, c.id_j); }
    c.sliding = u(rng) > 0.8;
  }
  const NetworkModuli m = network_moduli(L.snap, L.particles);
  double sK = 0, sG = 0;
  for (const auto& c : L.snap.contacts) {
    const double a = 2 * c.alpha_deg * std::numbers::pi / 180, l2 = c.branch_length * c.branch_length;
    sK += l2 * kN;
    sG += l2 * (kN * std::cos(a) * std::cos(a) + kT * std::sin(a) * std::sin(a));  // affine: every contact sticks
  }
  const double A = area_of(L.snap);
  EXPECT_NEAR(m.K2d_affine, sK / (4 * A), 1e-10 * m.K2d_affine);
  EXPECT_NEAR(m.G_affine, sG / (4 * A), 1e-10 * m.G_affine);
  EXPECT_NEAR(m.area, A, 1e-15);
}

TEST(NetworkModuli, HexagonalLatticeRelaxesToTheAffineField) {
  const Lattice L = hex_lattice(24, 20, 5e-3);
  NetworkOptions o;
  o.boundary_layer = 1.5 * 5e-3;  // the disks along the box edges (missing neighbours) follow the strain
  const NetworkModuli m = network_moduli(L.snap, L.particles, o);
  EXPECT_GT(m.free_particles, 200u);
  EXPECT_NEAR(m.K2d, m.K2d_affine, 1e-8 * m.K2d_affine);
  EXPECT_NEAR(m.G, m.G_affine, 1e-8 * m.G_affine);
  // full lattice: K_2d = sqrt(3)/2 k_n, G = sqrt(3)/4 (k_n + k_t) per contact density;
  // here scaled by the actual contact count per area (missing neighbours at the edges)
  const double A = area_of(L.snap), d = 5e-3;
  // = 2 sqrt(3) for the infinite lattice (3 contacts per disk, sqrt(3)/2 d^2 of area per disk),
  // which gives K_2d = density k_n / 4 = (sqrt(3)/2) k_n; smaller here by the edges' missing contacts
  const double density = L.snap.contacts.size() * d * d / A;
  EXPECT_GT(density, 0.9 * 2 * std::sqrt(3.0));
  EXPECT_LT(density, 2 * std::sqrt(3.0));
  EXPECT_NEAR(m.K2d_affine, density * kN / 4, 1e-10 * m.K2d_affine);
  EXPECT_NEAR(m.G_affine, density * (kN + kT) / 8, 0.02 * m.G_affine);  // 3 directions: isotropic 4th moment up to edge counts
}

TEST(NetworkModuli, DisorderedNetworkIsSofterThanTheAffineBound) {
  const Lattice L = hex_lattice(24, 20, 5e-3, 0.75, 11);
  const NetworkModuli m = network_moduli(L.snap, L.particles);
  EXPECT_LT(m.G, 0.9 * m.G_affine);
  EXPECT_LE(m.K2d, m.K2d_affine * (1 + 1e-9));
  EXPECT_GT(m.G, 0.0);
}

TEST(NetworkModuli, PoissonRatioFromPlaneStrainBulkAndShearModuli) {
  EXPECT_NEAR(poisson_from_k2d_g(1.2, 0.6), 0.25, 1e-14);
  EXPECT_NEAR(poisson_from_k2d_g(1.0 + 1.0 / 3.0 * 0.0, 0.0), 0.5, 1e-14);  // G = 0: incompressible limit
}

TEST(NetworkModuli, MissingParticleOrBoxIsNamed) {
  Lattice L = hex_lattice(4, 4, 5e-3);
  L.particles.pop_back();
  EXPECT_THROW(network_moduli(L.snap, L.particles), microplast::InputError);
  Lattice M = hex_lattice(4, 4, 5e-3);
  M.snap.meta.erase("box");
  EXPECT_THROW(network_moduli(M.snap, M.particles), microplast::InputError);
}

namespace {
// Constant-p series from the consistency condition of eq. (10) (or MCC).
Series synthetic_shear(const std::function<double(double)>& q_over_p_of_evp) {
  Series s;
  s.file = "synthetic";
  const double p = 50e3;
  for (int i = 0; i <= 400; ++i) {
    const double e1 = 1e-4 * i;
    // contraction to 1.5e-3 at eps_1 = 1 %, then dilation
    const double ev = e1 <= 0.01 ? 1.5e-3 * (1 - std::pow(1 - e1 / 0.01, 2)) : 1.5e-3 - 0.3 * (e1 - 0.01);
    const double qp = e1 <= 0.01 ? q_over_p_of_evp(ev) : q_over_p_of_evp(1.5e-3);
    const double q = qp * p;
    s.t.push_back(e1);
    s.eps_1.push_back(e1);
    s.eps_3.push_back(ev - e1);
    s.eps_v.push_back(ev);
    s.sigma_1.push_back(p + q / 2);
    s.sigma_3.push_back(p - q / 2);
    s.p.push_back(p);
    s.q.push_back(q);
    s.e.push_back(0.25);
    s.Z.push_back(3);
    s.eps_v_e.push_back(ev);
  }
  return s;
}
}  // namespace

TEST(ShearHardening, ConsistencyConditionOfEq10RecoversTheSlope) {
  const double kappa = 0.8, n = 0.6, slope = 150.0;
  const Series s = synthetic_shear([&](double evp) { return kappa * std::pow(std::exp(slope * evp) - 1, n); });
  const ShearHardening h = fit_shear_hardening_eq10(s, kappa, n, 0.0);
  EXPECT_NEAR(h.slope, slope, 1e-6 * slope);
  EXPECT_NEAR(h.eps_v_max, 1.5e-3, 1e-15);
  EXPECT_NEAR(h.eps_1_at_max, 0.01, 1e-12);
  EXPECT_NEAR(h.line.value[0], 0.0, 1e-9);
  // a wrong kappa gives a different slope (the fit sees the model's kappa)
  EXPECT_GT(std::fabs(fit_shear_hardening_eq10(s, 1.2 * kappa, n, 0.0).slope - slope), 0.05 * slope);
}

TEST(ShearHardening, CamClayFormRecoversTheSlope) {
  const double M = 0.7, slope = 90.0;
  const Series s = synthetic_shear([&](double evp) { return M * std::sqrt(std::exp(slope * evp) - 1); });
  const ShearHardening h = fit_shear_hardening_mcc(s, M, 0.0);
  EXPECT_NEAR(h.slope, slope, 1e-6 * slope);
}

TEST(ShearHardening, NoContractionIsAnInputError) {
  Series s = synthetic_shear([](double) { return 0.5; });
  for (auto& v : s.eps_v) v = -std::fabs(v);
  EXPECT_THROW(fit_shear_hardening_eq10(s, 0.8, 0.6, 0.0), microplast::InputError);
}

TEST(Eq7Shape, ExponentOfAPowerLawDependsOnTheRangeOfX) {
  const double beta = 0.5;
  const auto N = [&](double p) { return 3.0 * std::pow(p / 50e3, beta); };
  std::vector<double> small, large;
  for (int i = 1; i <= 30; ++i) small.push_back(0.01 * i / 30);
  for (int i = 0; i <= 60; ++i) large.push_back(std::pow(10.0, 6.0 * i / 60));
  EXPECT_NEAR(eq7_implied(N, 50e3, small).n, 1.0, 0.01);
  EXPECT_NEAR(eq7_implied(N, 50e3, large).n, beta, 0.05);
  // any starting p gives the same (a, n) for a pure power law over the same x
  std::vector<double> mid = {0.5, 1, 2, 3, 4};
  EXPECT_NEAR(eq7_implied(N, 5e3, mid).n, eq7_implied(N, 200e3, mid).n, 1e-9);
}

TEST(Eq7Shape, JammingLawMakesAGrowWithTheStartAndBiasesThePooledN) {
  const double Nc = 2.70, c = 0.04, gamma = 0.5, p_ref = 50e3;
  Series iso;
  iso.file = "synthetic";
  const std::vector<double> holds = {5e3, 10e3, 20e3, 50e3, 100e3, 200e3, 400e3, 700e3, 1000e3};
  for (double p : holds) {
    iso.t.push_back(p);
    iso.eps_1.push_back(0);
    iso.eps_3.push_back(0);
    iso.eps_v.push_back(0);
    iso.sigma_1.push_back(p);
    iso.sigma_3.push_back(p);
    iso.p.push_back(p);
    iso.q.push_back(0);
    iso.e.push_back(0.23);
    iso.Z.push_back(Nc + c * std::pow(p / p_ref, gamma));
    iso.eps_v_e.push_back(0);
  }
  const auto pts = eq7_points(iso, {5e3, 20e3, 50e3, 100e3});
  const Eq7Fit f = fit_eq7(pts, {0.3, 0.6, 1.0}, 4);
  ASSERT_EQ(f.starts.size(), 4u);
  for (std::size_t i = 1; i < f.starts.size(); ++i) EXPECT_GT(f.per_start[i].value[0], f.per_start[i - 1].value[0]) << f.starts[i];
  for (const auto& g : f.per_start) EXPECT_LT(f.pooled["n"], g.value[1]);
}

TEST(Eq7Shape, JammingLawIntervalsCoverTheExponent) {
  const double Nc = 2.70, c = 0.05, gamma = 0.5, p_ref = 50e3, sd = 0.003;
  const std::vector<double> p = {5e3, 10e3, 20e3, 50e3, 100e3, 200e3, 400e3, 700e3, 1000e3, 1500e3};
  int cover = 0;
  const int seeds = 200;
  for (int s = 0; s < seeds; ++s) {
    std::mt19937_64 rng(100 + s);
    std::normal_distribution<double> g(0, sd);
    std::vector<double> N;
    for (double x : p) N.push_back(Nc + c * std::pow(x / p_ref, gamma) + g(rng));
    const FitResult f = fit_jamming_law(p, N, p_ref);
    if (f.converged && f.ci_low(2) <= gamma && gamma <= f.ci_high(2)) ++cover;
  }
  EXPECT_GE(cover, 0.88 * seeds);
  EXPECT_LE(cover, 0.99 * seeds);
}

TEST(ShearSummary, FrictionAtZeroDilatancyComesFromTheRunningMeanNotTheRawRow) {
  Series s;
  s.file = "synthetic_spike.csv";
  const int n = 101, imax = 40;  // rows every 0.1 % of eps_1 to 10 %; largest contraction at 4 %
  for (int i = 0; i < n; ++i) {
    const double e1 = 0.001 * i;
    s.t.push_back(i);
    s.eps_1.push_back(e1);
    s.eps_3.push_back(-e1);
    s.eps_v.push_back(i <= imax ? 1e-3 * e1 / 0.04 : 1e-3 - 2e-3 * (e1 - 0.04) / 0.06);  // contracts, then dilates
    s.sigma_1.push_back(i == imax ? 300e3 : 100e3);
    s.sigma_3.push_back(50e3);
    s.p.push_back(0.5 * (s.sigma_1.back() + s.sigma_3.back()));
    s.q.push_back(s.sigma_1.back() - s.sigma_3.back());
    s.e.push_back(0.22);
    s.Z.push_back(2.8);
  }
  const ShearSummary m = summarize_shear(s, 0.0025);
  ASSERT_TRUE(m.dilates);
  const double R = (4 * 100e3 + 300e3) / 5 / 50e3;  // rows 38-42 lie within +-0.25 % of row 40
  const double expected = std::asin((R - 1) / (R + 1)) * 180.0 / std::numbers::pi;  // 28.275 deg
  EXPECT_NEAR(m.phi_zero_dilatancy_deg, expected, 1e-9);
  const double raw = std::asin((6.0 - 1) / (6.0 + 1)) * 180.0 / std::numbers::pi;  // 45.58 deg: the old rule
  EXPECT_GT(std::fabs(m.phi_zero_dilatancy_deg - raw), 10.0);
}

TEST(ShearSummary, ContactStressPeakIsTheSameRunningMeanOfTheLoveWeberColumns) {
  const int n = 101;  // rows every 0.1 % of eps_1 to 10 %
  auto table = [&](bool contact) {
    std::vector<std::string> cols = {"t", "eps_1", "eps_3", "eps_v", "sigma_1", "sigma_3", "p", "q", "e", "coordination"};
    if (contact) cols.insert(cols.end(), {"sigma_1_contact", "sigma_3_contact"});
    microplast::CsvTable t(cols);
    for (int i = 0; i < n; ++i) {
      const double e1 = 0.001 * i, s1 = i == 40 ? 300e3 : 100e3, s3 = 50e3;
      std::vector<double> row = {double(i), e1, -e1, 1e-3 * e1, s1, s3, 0.5 * (s1 + s3), s1 - s3, 0.22, 2.8};
      if (contact) row.insert(row.end(), {i == 70 ? 100e3 : 90e3, 50e3});
      t.add_row(row);
    }
    return t;
  };
  const ShearSummary m = summarize_shear(series_from_table(table(true), "synthetic_contact.csv"), 0.0025);
  EXPECT_NEAR(m.R_peak, (4 * 100e3 + 300e3) / 5 / 50e3, 1e-12);
  // (rows 38-42 all hold the spike in their window, with the same mean: the first of them is the peak)
  EXPECT_NEAR(m.eps_1_peak, 0.038, 1e-12);
  EXPECT_NEAR(m.R_peak_contact, (4 * 90e3 + 100e3) / 5 / 50e3, 1e-12);
  EXPECT_NEAR(m.eps_1_peak_contact, 0.068, 1e-12);
  const ShearSummary w = summarize_shear(series_from_table(table(false), "synthetic_walls.csv"), 0.0025);
  EXPECT_EQ(w.R_peak_contact, 0.0);
  EXPECT_NEAR(w.R_peak, m.R_peak, 1e-12);
}

TEST(ShearSummary, NonFiniteValueInAColumnTheFitsUseIsAnInputErrorNamingColumnAndRow) {
  // CsvTable::read accepts 'nan' and 'inf'. Expected: series_from_table refuses them in a column it
  // reads (field = the column, message = the 1-based row), contact columns included; a NaN in a
  // column it does not read (stress_ratio) is no error.
  auto table = [](const std::string& bad_column, std::size_t bad_row, double bad) {
    const std::vector<std::string> cols = {"t", "eps_1", "eps_3", "eps_v", "sigma_1", "sigma_3", "p", "q",
                                           "e", "coordination", "stress_ratio", "sigma_1_contact", "sigma_3_contact"};
    microplast::CsvTable t(cols);
    for (std::size_t i = 0; i < 20; ++i) {
      const double e1 = 0.001 * double(i);
      std::vector<double> row = {double(i), e1, -e1, 0.0, 100e3, 50e3, 75e3, 50e3, 0.22, 2.8, 2.0, 90e3, 50e3};
      if (i == bad_row) row[t.column_index(bad_column)] = bad;
      t.add_row(row);
    }
    return t;
  };
  for (const auto& [column, value] : std::vector<std::pair<std::string, double>>{
           {"sigma_1", std::nan("")}, {"coordination", INFINITY}, {"sigma_3_contact", -INFINITY}}) {
    try {
      (void)series_from_table(table(column, 7, value), "bad.csv");
      ADD_FAILURE() << column << " = " << value << " was accepted";
    } catch (const microplast::InputError& e) {
      EXPECT_EQ(e.field(), column) << e.what();
      EXPECT_NE(std::string(e.what()).find("row 8"), std::string::npos) << e.what();
      EXPECT_EQ(e.file(), "bad.csv");
    }
  }
  EXPECT_NO_THROW((void)series_from_table(table("stress_ratio", 7, std::nan("")), "unread_column.csv"));
}
