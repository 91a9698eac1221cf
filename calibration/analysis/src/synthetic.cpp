#include "microplast/analysis/synthetic.hpp"

#include <cmath>
#include <numbers>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "microplast/analysis/fabric.hpp"
#include "microplast/support/atomic_file.hpp"
#include "microplast/support/csv.hpp"

namespace microplast::analysis {

namespace {
constexpr double kDeg = std::numbers::pi / 180.0;

std::string num(double v) {
  std::ostringstream s;
  s.precision(17);
  s << v;
  return s.str();
}

const std::vector<std::string> kSeriesColumns = {
    "t", "eps_1", "eps_3", "eps_v", "sigma_1", "sigma_3", "p", "q", "stress_ratio", "e",
    "sigma_1_contact", "sigma_3_contact", "p_contact", "q_contact", "coordination",
    "coordination_nonrattler", "contacts", "sliding_fraction", "unbalanced_force_ratio", "inertial_number"};

void add_row(CsvTable& t, double time, double e1, double e3, double s1, double s3, double e, double Z,
             std::size_t np) {
  const double p = 0.5 * (s1 + s3), q = s1 - s3;
  t.add_row({time, e1, e3, e1 + e3, s1, s3, p, q, s1 / s3, e, s1, s3, p, q, Z, Z * 1.05,
             std::round(0.5 * Z * np), 0.05, 1e-4, 1e-4});
}
}  // namespace

std::vector<double> sample_fourier_angles(std::size_t n, double a, double alpha0_deg, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<double> out;
  out.reserve(n);
  const double top = 1.0 + std::fabs(a);
  while (out.size() < n) {
    const double alpha = 180.0 * u(rng);
    if (u(rng) * top <= 1.0 + a * std::cos(2 * (alpha - alpha0_deg) * kDeg)) out.push_back(alpha);
  }
  return out;
}

ContactSnapshot synthetic_snapshot(const std::vector<double>& alpha_deg, std::size_t np, double f0,
                                   double a_n, double a_t, std::mt19937_64& rng) {
  ContactSnapshot s;
  std::uniform_int_distribution<std::int64_t> id(0, static_cast<std::int64_t>(np) - 1);
  std::set<std::pair<std::int64_t, std::int64_t>> used;
  for (double a : alpha_deg) {
    std::int64_t i, j;
    do {
      i = id(rng);
      j = id(rng);
    } while (i == j || used.count({std::min(i, j), std::max(i, j)}));
    used.insert({std::min(i, j), std::max(i, j)});
    Contact c;
    c.id_i = i;
    c.id_j = j;
    c.alpha_deg = a;
    c.branch_length = 0.007;
    c.f_n = f0 * (1 + a_n * std::cos(2 * (a - 90) * kDeg));
    c.f_t = f0 * a_t * std::sin(2 * (a - 90) * kDeg);
    s.contacts.push_back(c);
  }
  s.meta["n_particles"] = std::to_string(np);
  return s;
}

void write_synthetic_campaign(const SyntheticCampaign& c, const std::filesystem::path& dir,
                              unsigned long long seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  nlohmann::json manifest;
  manifest["source"] = "synthetic";
  manifest["scenario"] = "synthetic campaign (known parameters, not DEM)";
  manifest["seed"] = seed;
  manifest["disks"] = c.n_particles;
  manifest["p_ref"] = c.p_ref;
  manifest["ncl_p_min"] = 50e3;
  // the synthetic campaign is Cam-clay-like: its isotropic branch carries the hardening
  manifest["hardening_source"] = "isotropic";
  manifest["truth"] = {{"a7", c.a7}, {"n7", c.n7}, {"b_bin", c.b_bin}, {"b_total", c.b_bin / kRoseBins},
                       {"beta", c.beta}, {"N_ref", c.N_ref}, {"lambda", c.lambda}, {"kappa", c.kappa},
                       {"e_N", c.e_N}};
  auto N_iso = [&](double p) { return c.N_ref * std::pow(p / c.p_ref, c.beta); };
  auto e_ncl = [&](double p) { return c.e_N - c.lambda * std::log(p / 1e3); };
  const double e_start = e_ncl(5e3);

  // Isotropic runs from several starting p: Z follows eq. (7) from each start.
  for (double p0 : c.iso_starts) {
    CsvTable t(kSeriesColumns);
    const double N0 = N_iso(p0);
    const int n = 60;
    for (int k = 0; k <= n; ++k) {
      const double p = p0 * std::pow(1e6 / p0, static_cast<double>(k) / n);
      const double Z = N0 * (1 + c.a7 * std::pow((p - p0) / p0, c.n7)) + c.noise_N * gauss(rng);
      const double e = e_ncl(p);
      const double ev = (e_ncl(p0) - e) / (1 + e_ncl(p0));
      add_row(t, k * 0.01, 0.5 * ev, 0.5 * ev, p, p, e, Z, c.n_particles);
    }
    t.set_comment("scenario", "synthetic isotropic compression from p = " + num(p0) + " Pa");
    const std::string name = "iso_from_" + std::to_string(static_cast<long>(p0 / 1e3)) + "kPa.csv";
    t.write(dir / name);
    manifest["isotropic"].push_back({{"series", name}});
  }
  // One loading run with unload-reload cycles: NCL, kappa, elasticity, hardening.
  {
    CsvTable t(kSeriesColumns);
    double time = 0, p = 5e3, pmax = 5e3, Zmax = N_iso(5e3);
    auto emit = [&](double pp, bool virgin) {
      double e, Z;
      if (virgin) {
        pmax = pp;
        Zmax = N_iso(pp);
        e = e_ncl(pp);
        Z = Zmax;
      } else {
        e = e_ncl(pmax) + c.kappa * std::log(pmax / pp);
        Z = Zmax * std::pow(pp / pmax, c.beta_unload);
      }
      const double ev = (e_start - e) / (1 + e_start);
      add_row(t, time, 0.5 * ev, 0.5 * ev, pp, pp, e, Z + c.noise_N * gauss(rng), c.n_particles);
      time += 0.01;
    };
    emit(p, true);
    for (double peak : c.cycle_peaks) {
      for (int k = 1; k <= 12; ++k) emit(p * std::pow(peak / p, k / 12.0), true);
      p = peak;
      for (int k = 1; k <= 10; ++k) emit(peak * std::pow(c.cycle_floor / peak, k / 10.0), false);
      for (int k = 1; k <= 10; ++k) emit(c.cycle_floor * std::pow(peak / c.cycle_floor, k / 10.0), false);
    }
    for (int k = 1; k <= 6; ++k) emit(p * std::pow(1e6 / p, k / 6.0), true);
    t.set_comment("scenario", "synthetic isotropic compression with unload-reload cycles");
    t.write(dir / "iso_cycles.csv");
    manifest["cycles"] = "iso_cycles.csv";
  }
  // Constant-p shearing with contact snapshots.
  const std::size_t n_contacts_ref = static_cast<std::size_t>(0.5 * c.N_ref * c.n_particles);
  for (double p : c.shear_p) {
    const std::string base = "shear_p" + std::to_string(static_cast<long>(p / 1e3));
    CsvTable t(kSeriesColumns);
    const int n = 100;
    const double e_sh = e_ncl(p);
    auto qp_of = [&](double x) {  // x = eps_1
      return c.qp_cs * (1 - std::exp(-x / 0.004)) + (c.qp_peak - c.qp_cs) * (x / 0.03) * std::exp(1 - x / 0.03);
    };
    std::vector<double> eps1(n + 1), eps3(n + 1);
    for (int k = 0; k <= n; ++k) {
      const double x = 0.15 * std::pow(static_cast<double>(k) / n, 2.0);  // finer at the start
      const double ev = c.shear_contraction * x / 0.15 * 4 * (1 - x / 0.06);  // contraction, then dilation
      const double qp = qp_of(x);
      const double s1 = p * (1 + qp / 2), s3 = p * (1 - qp / 2);
      eps1[k] = x;
      eps3[k] = ev - x;
      add_row(t, k * 0.01, x, ev - x, s1, s3, e_sh - (1 + e_sh) * ev, N_iso(p), c.n_particles);
    }
    t.set_comment("scenario", "synthetic constant-p shear at p = " + num(p) + " Pa");
    t.write(dir / (base + ".csv"));
    // Snapshots: hydrostatic reference, then states with a = b_bin/2 q/p.
    nlohmann::json snaps = nlohmann::json::array();
    const auto ref_angles = sample_fourier_angles(n_contacts_ref, 0.0, 90.0, rng);
    ContactSnapshot ref = synthetic_snapshot(ref_angles, c.n_particles, 2.0 * p * 0.007, 0.0, 0.0, rng);
    std::vector<int> at = {0, 5, 10, 20, 30, 50, 75, 100};
    for (int k : at) {
      const double x = eps1[k];
      const double qp = qp_of(x);
      const double s1 = p * (1 + qp / 2), s3 = p * (1 - qp / 2);
      ContactSnapshot s;
      if (k == 0) {
        s = ref;
      } else {
        // Disappear with probability d (1 - cos 2(alpha - 90)), appear with
        // density (1 + cos 2(alpha - 90)): the result is N0 (1 + 2d cos 2(alpha - 90)).
        // The rotation of the steady contacts, Delta alpha = c tau/sigma_N with
        // tau/sigma_N ~ -(q/2p) sin 2 alpha, moves contacts towards sigma_3 and
        // lowers a by c q/p (radians, first order); pre-compensate so that the
        // state has a = b_bin q/p / 2 and eq. (8) holds with b = b_bin.
        const double a_target = 0.5 * c.b_bin * qp;
        const double d = 0.5 * (a_target + c.delta_alpha_slope_deg * kDeg * qp);
        std::uniform_real_distribution<double> u(0, 1);
        std::set<std::pair<std::int64_t, std::int64_t>> used;
        for (const auto& r : ref.contacts) {
          used.insert({std::min(r.id_i, r.id_j), std::max(r.id_i, r.id_j)});
          if (u(rng) < d * (1 - std::cos(2 * (r.alpha_deg - 90) * kDeg))) continue;
          Contact m = r;
          const double da = c.delta_alpha_slope_deg * tangent_plane_stress_ratio(s1, s3, r.alpha_deg);
          double na = r.alpha_deg + da;
          if (na < 0 || na >= 180) {  // reorder the pair so that alpha stays in [0, 180)
            na = direction_deg(na);
            std::swap(m.id_i, m.id_j);
          }
          m.alpha_deg = na;
          s.contacts.push_back(m);
        }
        const std::size_t n_new = n_contacts_ref - s.contacts.size();
        const auto new_angles = sample_fourier_angles(n_new, 1.0, 90.0, rng);
        ContactSnapshot fresh = synthetic_snapshot(new_angles, c.n_particles, 1, 0, 0, rng);
        for (auto& f : fresh.contacts) {
          if (used.count({std::min(f.id_i, f.id_j), std::max(f.id_i, f.id_j)})) continue;
          s.contacts.push_back(f);
        }
        const double f0 = 2.0 * p * 0.007;
        for (auto& m : s.contacts) {
          m.f_n = f0 * (1 + 0.5 * qp * std::cos(2 * (m.alpha_deg - 90) * kDeg));
          m.f_t = f0 * c.f_at * qp * std::sin(2 * (m.alpha_deg - 90) * kDeg);
        }
      }
      s.meta["step"] = std::to_string(k * 1000);
      s.meta["t"] = num(k * 0.01);
      s.meta["stage"] = k == 0 ? "hydrostatic" : "shear";
      s.meta["sigma_1"] = num(s1);
      s.meta["sigma_3"] = num(s3);
      s.meta["sigma_1_contact"] = num(s1);
      s.meta["sigma_3_contact"] = num(s3);
      s.meta["sigma_xy_contact"] = "0";
      s.meta["eps_1"] = num(eps1[k]);
      s.meta["eps_3"] = num(eps3[k]);
      s.meta["e"] = num(e_sh);
      s.meta["n_particles"] = std::to_string(c.n_particles);
      s.meta["boundary"] = "walls";
      s.meta["box"] = "0 0.53 0 0.36";
      s.meta["seed"] = std::to_string(seed);
      const std::string name = base + "_" + std::to_string(k) + ".contacts.csv";
      write_contact_snapshot(s, dir / name);
      snaps.push_back(name);
    }
    manifest["shear"].push_back({{"series", base + ".csv"}, {"snapshots", snaps}});
  }
  write_text_atomically(dir / "manifest.json", manifest.dump(2) + "\n");
}

}  // namespace microplast::analysis
