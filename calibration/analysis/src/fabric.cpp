#include "microplast/analysis/fabric.hpp"

#include <cmath>
#include <numbers>
#include <unordered_map>

#include "microplast/analysis/nlfit.hpp"
#include "microplast/support/error.hpp"

namespace microplast::analysis {

namespace {
constexpr double kDeg = std::numbers::pi / 180.0;
// Mean of cos 2(alpha - alpha0) over a 10-degree bin relative to its centre value.
const double kBinSmoothing = std::sin(kRoseBinDeg * kDeg) / (kRoseBinDeg * kDeg);
}  // namespace

// Rose outline (fabric.hpp): each 10-degree bin as an arc from its lower to its upper edge
// (gnuplot's polar mode has no 'steps' style); bin centres in `centre_deg`; closed by the first
// row again at +360 degrees.
CsvTable rose_table(const std::vector<std::string>& names, const std::vector<std::array<double, kRoseBins>>& n) {
  std::vector<std::string> cols = {"angle_deg", "centre_deg"};
  cols.insert(cols.end(), names.begin(), names.end());
  CsvTable t(cols);
  for (int k = 0; k < kRoseBins; ++k)
    for (int e = 0; e <= 4; ++e) {
      std::vector<double> row = {rose_bin_centre_deg(k) - 5.0 + 2.5 * e, rose_bin_centre_deg(k)};
      for (const auto& a : n) row.push_back(a[k]);
      t.add_row(row);
    }
  std::vector<double> closing = t.row(0);
  closing[0] += 360.0;
  t.add_row(closing);
  return t;
}

int rose_bin(double angle_deg) {
  double a = std::fmod(angle_deg + 0.5 * kRoseBinDeg, 360.0);
  if (a < 0) a += 360.0;
  int k = static_cast<int>(std::floor(a / kRoseBinDeg));
  return k >= kRoseBins ? k - kRoseBins : k;
}

std::array<double, kRoseBins> rose_counts_of(const std::vector<double>& alpha_deg) {
  std::array<double, kRoseBins> n{};
  for (double a : alpha_deg) {
    n[rose_bin(a)] += 1;
    n[rose_bin(a + 180.0)] += 1;
  }
  return n;
}

std::array<double, kRoseBins> rose_counts(const std::vector<Contact>& contacts) {
  std::vector<double> a;
  a.reserve(contacts.size());
  for (const auto& c : contacts) a.push_back(c.alpha_deg);
  return rose_counts_of(a);
}

double FourierFabric::evaluate(double alpha_deg) const {
  return N0 * (1.0 + a * std::cos(2.0 * (alpha_deg - alpha0_deg) * kDeg));
}

FourierFabric fit_fabric_angles(const std::vector<double>& alpha_deg) {
  FourierFabric f;
  const std::size_t n = alpha_deg.size();
  f.contacts = n;
  if (n < kMinFabricContacts)
    throw std::invalid_argument("fit_fabric: need at least " + std::to_string(kMinFabricContacts) + " contacts, got " +
                                std::to_string(n));
  double C = 0, S = 0;
  for (double a : alpha_deg) {
    C += std::cos(2 * a * kDeg);
    S += std::sin(2 * a * kDeg);
  }
  C /= n;
  S /= n;
  double vC = 0, vS = 0, cCS = 0;
  for (double a : alpha_deg) {
    const double dc = std::cos(2 * a * kDeg) - C, ds = std::sin(2 * a * kDeg) - S;
    vC += dc * dc;
    vS += ds * ds;
    cCS += dc * ds;
  }
  const double nn = static_cast<double>(n);
  vC /= (nn - 1) * nn;  // variance of the means
  vS /= (nn - 1) * nn;
  cCS /= (nn - 1) * nn;
  const double R = std::hypot(C, S);
  f.a = 2 * R;
  f.alpha0_deg = direction_deg(0.5 * std::atan2(S, C) / kDeg);
  if (R > 0) {
    f.a_se = 2 * std::sqrt(std::max(0.0, (C * C * vC + S * S * vS + 2 * C * S * cCS)) / (R * R));
    const double dC = -0.5 * S / (R * R), dS = 0.5 * C / (R * R);
    f.alpha0_se_deg = std::sqrt(std::max(0.0, dC * dC * vC + dS * dS * vS + 2 * dC * dS * cCS)) / kDeg;
  }
  f.F11 = 0.5 * (1 + C);
  f.F22 = 0.5 * (1 - C);
  f.F12 = 0.5 * S;
  f.N0 = 2.0 * nn / kRoseBins;
  f.N0_se = f.N0 / std::sqrt(nn);

  // Second path: weighted least squares of the 18 independent bin counts
  // (the 360-degree rose repeats them), Poisson weights.
  const auto rose = rose_counts_of(alpha_deg);
  std::vector<double> x, y, s;
  for (int k = 0; k < kRoseBins / 2; ++k) {
    x.push_back(rose_bin_centre_deg(k));
    y.push_back(rose[k]);
    s.push_back(std::sqrt(std::max(1.0, rose[k])));
  }
  const double mean = f.N0;
  double chi_circle = 0;
  for (std::size_t k = 0; k < y.size(); ++k) chi_circle += (y[k] - mean) * (y[k] - mean) / std::max(1.0, mean);
  f.circle_chi2_dof = chi_circle / (y.size() - 1);
  const ModelFunction model = [](double alpha, const std::vector<double>& p) {
    return p[0] * (1 + p[1] * kBinSmoothing * std::cos(2 * (alpha - p[2]) * kDeg));
  };
  FitResult r = fit_curve(x, y, s, model, {"N0", "a", "alpha0"}, {f.N0, std::max(f.a, 0.01), f.alpha0_deg});
  double a_ls = r.value[1], a0 = r.value[2];
  if (a_ls < 0) {  // same curve, principal direction turned by 90 degrees
    a_ls = -a_ls;
    a0 += 90.0;
  }
  f.ls_N0 = r.value[0];
  f.ls_a = a_ls;
  f.ls_alpha0_deg = direction_deg(a0);
  f.ls_N0_ci = r.ci95_half[0];
  f.ls_a_ci = r.ci95_half[1];
  f.ls_alpha0_ci_deg = r.ci95_half[2];
  f.ls_r2 = r.r2;
  f.fourier_chi2_dof = r.chi2_dof;
  return f;
}

void require_fabric_contacts(const ContactSnapshot& s) {
  if (s.contacts.size() < kMinFabricContacts)
    throw InputError(s.source.empty() ? "(snapshot)" : s.source, "(contacts)",
                     "has " + std::to_string(s.contacts.size()) + " contacts; the fits of N(alpha) need at least " +
                         std::to_string(kMinFabricContacts));
}

FourierFabric fit_fabric(const std::vector<Contact>& contacts) {
  std::vector<double> a;
  a.reserve(contacts.size());
  for (const auto& c : contacts) a.push_back(c.alpha_deg);
  return fit_fabric_angles(a);
}

PairChange classify_contacts(const ContactSnapshot& a, const ContactSnapshot& b) {
  // (snapshots read from files hold each pair once, read_contact_snapshot; these checks are for snapshots built in
  // memory)
  using PairIndex = std::unordered_map<ContactPair, const Contact*, ContactPairHash>;
  const auto index = [](const ContactSnapshot& s, const char* unnamed) {
    PairIndex in;
    for (const auto& c : s.contacts)
      if (!in.emplace(pair_of(c), &c).second)
        throw InputError(s.source.empty() ? unnamed : s.source, "id_i,id_j",
                         "pair {" + std::to_string(c.id_i) + ", " + std::to_string(c.id_j) + "} appears twice");
    return in;
  };
  const PairIndex in_a = index(a, "(state A)"), in_b = index(b, "(state B)");
  PairChange out;
  for (const auto& c : a.contacts) {
    auto it = in_b.find(pair_of(c));
    if (it == in_b.end()) {
      out.disappearing.push_back(&c);
      out.disappearing_alpha.push_back(c.alpha_deg);
    } else {
      out.steady.emplace_back(&c, it->second);
      out.steady_alpha_before.push_back(c.alpha_deg);
      out.steady_alpha_after.push_back(it->second->alpha_deg);
    }
  }
  for (const auto& c : b.contacts)
    if (!in_a.count(pair_of(c))) {
      out.appearing.push_back(&c);
      out.appearing_alpha.push_back(c.alpha_deg);
    }
  return out;
}

double steady_angle_change_deg(double before_deg, double after_deg) {
  return line_difference_deg(after_deg, before_deg);
}

double tangent_plane_stress_ratio(double s1, double s3, double alpha_deg) {
  // Eq. (1): the tangent plane at alpha is inclined at alpha + 90 degrees.
  const double w = 2 * (alpha_deg + 90.0) * kDeg;
  return (s1 - s3) * std::sin(w) / ((s1 + s3) + (s1 - s3) * std::cos(w));
}

AngleChangeRose angle_change_rose(const PairChange& change, double s1, double s3) {
  AngleChangeRose r;
  std::array<double, kRoseBins> sum{}, sum2{};
  for (std::size_t k = 0; k < change.steady_alpha_before.size(); ++k) {
    const double a = change.steady_alpha_before[k];
    const double d = steady_angle_change_deg(a, change.steady_alpha_after[k]);
    for (int b : {rose_bin(a), rose_bin(a + 180.0)}) {
      sum[b] += d;
      sum2[b] += d * d;
      r.count[b] += 1;
    }
  }
  std::vector<double> x, y;
  for (int b = 0; b < kRoseBins; ++b) {
    r.tau_over_sigma[b] = tangent_plane_stress_ratio(s1, s3, rose_bin_centre_deg(b));
    if (r.count[b] > 0) {
      const double m = sum[b] / r.count[b];
      r.mean_delta_alpha_deg[b] = m;
      r.se_delta_alpha_deg[b] =
          r.count[b] > 1 ? std::sqrt(std::max(0.0, (sum2[b] / r.count[b] - m * m) / (r.count[b] - 1))) : 0;
      if (b < kRoseBins / 2) {  // the other half repeats these bins
        x.push_back(r.tau_over_sigma[b]);
        y.push_back(m);
      }
    }
  }
  if (x.size() >= 3) {
    const FitResult f = fit_proportional(x, y);
    r.slope_deg = f.value[0];
    r.slope_se_deg = f.std_error[0];
    r.correlation = pearson(x, y);
  }
  return r;
}

}  // namespace microplast::analysis
