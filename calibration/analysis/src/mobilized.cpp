#include "microplast/analysis/mobilized.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace microplast::analysis {

namespace {
constexpr double kDeg = std::numbers::pi / 180.0;
}

double mobilized_friction_deg(double s1, double s3) {
  if (!(s1 + s3 > 0) || s1 <= s3) return 0.0;
  return std::asin((s1 - s3) / (s1 + s3)) / kDeg;
}

double mobilized_stress_ratio(double s1, double s3) {
  // Eq. (4) with beta = 45 + phi_mo/2; equals tan(phi_mo).
  const double phi = mobilized_friction_deg(s1, s3);
  const double w = 2 * (45.0 + 0.5 * phi) * kDeg;
  return (s1 - s3) * std::sin(w) / ((s1 + s3) + (s1 - s3) * std::cos(w));
}

double theta_plane1_deg(double alpha_deg, double phi_mo_deg) {
  return line_difference_deg(alpha_deg, 45.0 - 0.5 * phi_mo_deg);
}

double theta_plane2_deg(double alpha_deg, double phi_mo_deg) {
  return line_difference_deg(135.0 + 0.5 * phi_mo_deg, alpha_deg);
}

MobilizedPlaneStats mobilized_plane_stats(const std::vector<Contact>& contacts, double s1, double s3) {
  MobilizedPlaneStats m;
  m.phi_mo_deg = mobilized_friction_deg(s1, s3);
  m.stress_ratio = mobilized_stress_ratio(s1, s3);
  double st = 0, st2 = 0, sw = 0, swp = 0;
  std::size_t n = 0;
  for (const auto& c : contacts) {
    const double force_dir = c.alpha_deg + std::atan2(c.f_t, c.f_n) / kDeg;  // force on j
    const double w = std::hypot(c.f_n, c.f_t);
    for (int plane = 0; plane < 2; ++plane) {
      const double th = plane == 0 ? theta_plane1_deg(c.alpha_deg, m.phi_mo_deg)
                                   : theta_plane2_deg(c.alpha_deg, m.phi_mo_deg);
      const double pc = plane == 0 ? theta_plane1_deg(force_dir, m.phi_mo_deg)
                                   : theta_plane2_deg(force_dir, m.phi_mo_deg);
      st += th;
      st2 += th * th;
      sw += w;
      swp += w * pc;
      ++n;
    }
  }
  if (n == 0) return m;
  m.theta_bar_deg = st / n;
  // Each contact enters twice (two planes): the effective sample is n/2.
  const double var = std::max(0.0, st2 / n - m.theta_bar_deg * m.theta_bar_deg);
  m.theta_bar_se_deg = std::sqrt(var / std::max<std::size_t>(1, n / 2));
  m.phi_c_bar_deg = sw > 0 ? swp / sw : m.theta_bar_deg;
  m.delta_deg = m.phi_c_bar_deg - m.theta_bar_deg;
  return m;
}

std::array<double, kThetaBins> theta_histogram(const std::vector<double>& alpha_deg, double phi_mo_deg) {
  std::array<double, kThetaBins> h{};
  for (double a : alpha_deg)
    for (double th : {theta_plane1_deg(a, phi_mo_deg), theta_plane2_deg(a, phi_mo_deg)}) {
      int k = static_cast<int>(std::floor((th + 90.0) / 10.0));
      k = std::clamp(k, 0, kThetaBins - 1);
      h[k] += 1;
    }
  return h;
}

double mobilized_dilatancy(double d1, double d3, double phi_mo_deg) {
  // Eq. (5) written with Mohr's circle of strain increments (compression
  // positive): the plane's normal is at beta = 45 + phi_mo/2 from sigma_1, so
  // d eps_N = (d1 + d3)/2 + (d1 - d3)/2 cos 2 beta, d gamma = (d1 - d3) sin 2 beta.
  // (The paper prints the first two terms of d eps_N swapped; the Mohr form is
  // the one consistent with its eq. (4).)
  const double w = 2 * (45.0 + 0.5 * phi_mo_deg) * kDeg;
  const double d_eps_n = 0.5 * (d1 + d3) + 0.5 * (d1 - d3) * std::cos(w);
  const double d_gamma = (d1 - d3) * std::sin(w);
  if (d_gamma == 0) return 0.0;
  return -d_eps_n / d_gamma;
}

}  // namespace microplast::analysis
