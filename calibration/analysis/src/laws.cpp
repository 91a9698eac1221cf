#include "microplast/analysis/laws.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "microplast/analysis/mobilized.hpp"
#include "microplast/support/error.hpp"

namespace microplast::analysis {

Series series_from_table(const CsvTable& t, const std::string& file) {
  Series s;
  s.file = file;
  const std::pair<const char*, std::vector<double>*> cols[] = {
      {"t", &s.t},           {"eps_1", &s.eps_1},     {"eps_3", &s.eps_3}, {"eps_v", &s.eps_v},
      {"sigma_1", &s.sigma_1}, {"sigma_3", &s.sigma_3}, {"p", &s.p},         {"q", &s.q},
      {"e", &s.e},           {"coordination", &s.Z}};
  for (const auto& [name, dst] : cols)
    if (!t.has_column(name))
      throw InputError(file, name, "column is missing (docs/csv_schema.md core + DEM columns)");
  std::vector<std::size_t> idx;
  for (const auto& [name, dst] : cols) (void)dst, idx.push_back(t.column_index(name));
  const bool has_stage = t.has_column("stage");
  const std::size_t i_stage = has_stage ? t.column_index("stage") : 0;
  const bool has_contact = t.has_column("sigma_1_contact") && t.has_column("sigma_3_contact");
  const std::size_t i_c1 = has_contact ? t.column_index("sigma_1_contact") : 0,
                    i_c3 = has_contact ? t.column_index("sigma_3_contact") : 0;
  for (std::size_t r = 0; r < t.n_rows(); ++r) {
    const auto& row = t.row(r);
    // CsvTable::read accepts 'nan' and 'inf'; a column the fits use must be finite in every row,
    // or the fits would carry it to an output file that refuses it (naming that file, not this one)
    for (std::size_t k = 0; k < idx.size(); ++k)
      if (!std::isfinite(row[idx[k]]))
        throw InputError(file, cols[k].first, "row " + std::to_string(r + 1) + " is not a finite number");
    if (has_contact && !(std::isfinite(row[i_c1]) && std::isfinite(row[i_c3])))
      throw InputError(file, std::isfinite(row[i_c1]) ? "sigma_3_contact" : "sigma_1_contact",
                       "row " + std::to_string(r + 1) + " is not a finite number");
    if (!(row[idx[6]] > 0)) { ++s.dropped; continue; }
    for (std::size_t k = 0; k < idx.size(); ++k) cols[k].second->push_back(row[idx[k]]);
    if (has_stage) s.stage.push_back(row[i_stage]);
    if (has_contact) {
      s.sigma_1_contact.push_back(row[i_c1]);
      s.sigma_3_contact.push_back(row[i_c3]);
    }
  }
  if (s.size() < 3)
    throw InputError(file, "p", "need at least 3 rows with p > 0 (compression positive), got " + std::to_string(s.size()));
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (!(s.e[i] > 0)) throw InputError(file, "e", "row " + std::to_string(i + 1) + ": void ratio must be > 0");
    s.eps_v_e.push_back((s.e[0] - s.e[i]) / (1 + s.e[0]));
  }
  return s;
}

std::vector<std::size_t> loading_branch(const std::vector<double>& p) {
  std::vector<std::size_t> idx;
  double pmax = -1;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (p[i] >= pmax) {
      idx.push_back(i);
      pmax = p[i];
    }
  return idx;
}

namespace {
constexpr double kStride = 1e7;  // eq. (7): x of group g is encoded as g * kStride + x (x < 1e7)

// Linear interpolation of y at x0 in ln x over (x, y) sorted by x.
double interp_log(const std::vector<double>& x, const std::vector<double>& y, double x0) {
  if (x0 <= x.front()) return y.front();
  if (x0 >= x.back()) return y.back();
  const auto it = std::upper_bound(x.begin(), x.end(), x0);
  const std::size_t j = static_cast<std::size_t>(it - x.begin()), i = j - 1;
  const double w = (std::log(x0) - std::log(x[i])) / (std::log(x[j]) - std::log(x[i]));
  return y[i] + w * (y[j] - y[i]);
}
}  // namespace

std::vector<Eq7Point> eq7_points(const Series& iso, const std::vector<double>& p_starts, std::size_t first_group,
                                 double start_tolerance, double max_ratio) {
  const auto idx = loading_branch(iso.p);
  std::vector<double> p, N;
  for (auto i : idx)
    if (p.empty() || iso.p[i] > p.back()) {
      p.push_back(iso.p[i]);
      N.push_back(iso.Z[i]);
    }
  std::vector<Eq7Point> out;
  if (p.size() < 2) return out;
  for (std::size_t s = 0; s < p_starts.size(); ++s) {
    const double p_nominal = p_starts[s];
    // The start is the measured hold within the servo's accuracy of the nominal
    // p, above or below it: its own state is the x = 0 point of the group. (A
    // nominal start with the hold ending below it would drop that hold, and the
    // group's free N_start would then trade off against a: eq7_s6/README.md.)
    double p0 = p_nominal, N0 = 0;
    std::size_t first = p.size();
    for (std::size_t k = 0; k < p.size(); ++k)
      if (std::fabs(p[k] - p_nominal) <= start_tolerance * p_nominal) {
        first = k;
        break;
      }
    if (first < p.size()) {
      p0 = p[first];
      N0 = N[first];
    } else {
      // no hold there: N at the nominal p, interpolated in ln p
      if (p0 < p.front() || p0 >= p.back()) continue;
      N0 = interp_log(p, N, p0);
      first = static_cast<std::size_t>(std::lower_bound(p.begin(), p.end(), p0) - p.begin());
    }
    if (p0 >= p.back() || !(N0 > 0)) continue;
    const int g = static_cast<int>(first_group + s);
    for (std::size_t k = first; k < p.size(); ++k) {
      const double x = std::max(0.0, (p[k] - p0) / p0);
      if (x > max_ratio) break;
      out.push_back({p0, p[k], x, (N[k] - N0) / N0, N[k], g, p_nominal});
    }
  }
  return out;
}

Eq7Fit fit_eq7(const std::vector<Eq7Point>& pts, const std::vector<double>& n_guesses, std::size_t min_group_points) {
  Eq7Fit f;
  if (pts.size() < 4) throw std::invalid_argument("fit_eq7: need at least 4 points, got " + std::to_string(pts.size()));
  auto fit_set = [&](const std::vector<Eq7Point>& set, std::vector<int>& groups) {
    groups.clear();
    for (const auto& p : set)
      if (std::find(groups.begin(), groups.end(), p.group) == groups.end()) groups.push_back(p.group);
    std::vector<double> x, y;
    std::vector<double> N_start(groups.size(), 0.0);
    for (const auto& p : set) {
      const std::size_t g = static_cast<std::size_t>(std::find(groups.begin(), groups.end(), p.group) - groups.begin());
      x.push_back(g * kStride + p.x);
      y.push_back(p.N_x);
      if (N_start[g] == 0) N_start[g] = p.N_x / (1 + p.y);  // the interpolated start value
    }
    const ModelFunction model = [](double xe, const std::vector<double>& q) {
      const double g = std::floor(xe / kStride), xx = xe - g * kStride;
      return q[2 + static_cast<std::size_t>(g)] * (1 + q[0] * std::pow(xx, q[1]));
    };
    std::vector<std::string> names = {"a", "n"};
    for (std::size_t g = 0; g < groups.size(); ++g) names.push_back("N_start_" + std::to_string(g));
    std::vector<std::vector<double>> starts;
    for (double n : n_guesses) {
      double s = 0;
      int c = 0;
      for (const auto& p : set)
        if (p.x > 0) { s += p.y / std::pow(p.x, n); ++c; }
      std::vector<double> st = {c ? s / c : 0.01, n};
      st.insert(st.end(), N_start.begin(), N_start.end());
      starts.push_back(st);
    }
    f.n_starts = starts;
    return fit_curve_multistart(x, y, {}, model, names, starts);
  };
  std::vector<int> groups;
  f.pooled = fit_set(pts, groups);
  for (const auto& p : pts) {
    const std::size_t g = static_cast<std::size_t>(std::find(groups.begin(), groups.end(), p.group) - groups.begin());
    f.y.push_back(p.N_x / f.pooled.value[2 + g] - 1.0);
  }
  // per nominal start (every run's group of it together, each with its N_start)
  std::vector<double> nominal;
  for (const auto& p : pts)
    if (std::find(nominal.begin(), nominal.end(), p.p_nominal) == nominal.end()) nominal.push_back(p.p_nominal);
  for (double s : nominal) {
    std::vector<Eq7Point> sub;
    for (const auto& p : pts)
      if (p.p_nominal == s) sub.push_back(p);
    std::vector<int> gg;
    for (const auto& p : sub)
      if (std::find(gg.begin(), gg.end(), p.group) == gg.end()) gg.push_back(p.group);
    if (sub.size() >= std::max<std::size_t>(min_group_points, 4) + (gg.size() - 1)) {
      f.starts.push_back(s);
      f.per_start.push_back(fit_set(sub, gg));
    }
  }
  return f;
}

std::vector<Eq7Point> eq7_window(const std::vector<Eq7Point>& pts, double x_max) {
  std::vector<Eq7Point> out;
  for (const auto& p : pts)
    if (p.x <= x_max * (1 + 1e-9)) out.push_back(p);
  return out;
}

std::vector<Eq7Point> eq7_select_starts(const std::vector<Eq7Point>& pts, const std::vector<double>& starts) {
  std::vector<Eq7Point> out;
  for (const auto& p : pts)
    for (double s : starts)
      if (std::fabs(p.p_nominal - s) <= 1e-6 * s) { out.push_back(p); break; }
  return out;
}

double eq7_common_x_max(const std::vector<Eq7Point>& pts) {
  std::vector<std::pair<int, double>> gmax;
  for (const auto& p : pts) {
    auto it = std::find_if(gmax.begin(), gmax.end(), [&](const auto& g) { return g.first == p.group; });
    if (it == gmax.end()) gmax.push_back({p.group, p.x});
    else it->second = std::max(it->second, p.x);
  }
  double m = 1e300;
  for (const auto& g : gmax) m = std::min(m, g.second);
  return gmax.empty() ? 0.0 : m;
}

Eq7Implied eq7_implied(const std::function<double(double)>& N_law, double p_start, const std::vector<double>& x) {
  std::vector<double> xs, ys;
  for (double v : x)
    if (v > 0) { xs.push_back(v); ys.push_back(N_law(p_start * (1 + v)) / N_law(p_start) - 1); }
  Eq7Implied r;
  if (xs.size() < 3) return r;
  const ModelFunction model = [](double xx, const std::vector<double>& q) { return q[0] * std::pow(xx, q[1]); };
  std::vector<std::vector<double>> starts;
  for (double n : {0.2, 0.5, 0.9}) {
    double s = 0;
    for (std::size_t i = 0; i < xs.size(); ++i) s += ys[i] / std::pow(xs[i], n);
    starts.push_back({s / xs.size(), n});
  }
  const FitResult f = fit_curve_multistart(xs, ys, {}, model, {"a", "n"}, starts);
  r.a = f.value[0];
  r.n = f.value[1];
  return r;
}

FitResult fit_jamming_law(const std::vector<double>& p, const std::vector<double>& N, double p_ref) {
  const ModelFunction model = [p_ref](double x, const std::vector<double>& q) {
    return q[0] + q[1] * std::pow(x / p_ref, q[2]);
  };
  const double nmin = *std::min_element(N.begin(), N.end()), nmax = *std::max_element(N.begin(), N.end());
  std::vector<std::vector<double>> starts;
  for (double g : {0.3, 0.5, 1.0}) starts.push_back({nmin - 0.01, std::max(1e-3, (nmax - nmin) / 4), g});
  return fit_curve_multistart(p, N, {}, model, {"N_c", "c", "gamma"}, starts);
}

Eq8Point eq8_point(const std::vector<Contact>& reference, const std::vector<Contact>& current,
                   double s1, double s3) {
  Eq8Point e;
  e.p = 0.5 * (s1 + s3);
  e.q_over_p = (s1 - s3) / e.p;
  const auto r0 = rose_counts(reference), r1 = rose_counts(current);
  const int b90 = rose_bin(90), b270 = rose_bin(270), b0 = rose_bin(0), b180 = rose_bin(180);
  const double n1_ref = 0.5 * (r0[b90] + r0[b270]), n3_ref = 0.5 * (r0[b0] + r0[b180]);
  const double n1 = 0.5 * (r1[b90] + r1[b270]), n3 = 0.5 * (r1[b0] + r1[b180]);
  e.dNq_bins = (n1 - n1_ref) + (n3_ref - n3);
  const FourierFabric f0 = fit_fabric(reference), f1 = fit_fabric(current);
  e.dNq_fourier = (f1.evaluate(90) - f0.evaluate(90)) + (f0.evaluate(0) - f1.evaluate(0));
  e.N_bin = f0.N0;
  double total = 0;
  for (double v : r0) total += v;
  e.N_total = total;
  e.a = f1.a;
  e.a_se = f1.a_se;
  return e;
}

Eq8Fit fit_eq8(const std::vector<Eq8Point>& pts) {
  std::vector<double> x, yb, yt, yc;
  for (const auto& p : pts) {
    x.push_back(p.q_over_p);
    yb.push_back(p.dNq_fourier / p.N_bin);
    yt.push_back(p.dNq_fourier / p.N_total);
    yc.push_back(p.dNq_bins / p.N_bin);
  }
  Eq8Fit f;
  f.per_bin = fit_proportional(x, yb);
  f.total = fit_proportional(x, yt);
  f.per_bin_counts = fit_proportional(x, yc);
  return f;
}

Ratio ratio_ci(double a, double a_se, double b, double b_se) {
  Ratio r;
  r.value = a / b;
  const double rel = std::sqrt((a_se / a) * (a_se / a) + (b_se / b) * (b_se / b));
  r.ci_low = r.value * (1 - 1.96 * rel);
  r.ci_high = r.value * (1 + 1.96 * rel);
  return r;
}

FitResult fit_isotropic_law(const std::vector<double>& p, const std::vector<double>& N, double p_ref) {
  // Start from the log-log line, refine in linear space.
  std::vector<double> lx, ly;
  for (std::size_t i = 0; i < p.size(); ++i) { lx.push_back(std::log(p[i] / p_ref)); ly.push_back(std::log(N[i])); }
  const FitResult l = fit_line(lx, ly);
  const ModelFunction model = [p_ref](double x, const std::vector<double>& q) { return q[0] * std::pow(x / p_ref, q[1]); };
  return fit_curve(p, N, {}, model, {"N_ref", "beta"}, {std::exp(l.value[0]), l.value[1]});
}

std::vector<UnloadBranch> unload_branches(const Series& s, double min_drop) {
  std::vector<UnloadBranch> out;
  const std::size_t n = s.size();
  const bool staged = s.stage.size() == n;
  std::size_t i = 0;
  while (i + 1 < n) {
    // the hold end the unloading leaves: the last row of a stage (any row
    // without stages) followed by a lower p; not the running maximum, which
    // after a loading step's overshoot is a row inside the hold
    const bool stage_end = !staged || s.stage[i + 1] != s.stage[i];
    if (stage_end && s.p[i + 1] < s.p[i]) {
      // the next minimum: walk on while p stays within 5 % of its running
      // minimum (servo-controlled DEM unloading is not monotone row by row)
      std::size_t j = i + 1, jmin = i + 1;
      while (j + 1 < n && s.p[j + 1] <= 1.05 * s.p[jmin] && s.p[j + 1] <= s.p[i]) {
        ++j;
        if (s.p[j] < s.p[jmin]) jmin = j;
      }
      j = jmin;
      // too few rows to walk: the two rest states, the hold end and the last row of the next stage
      std::size_t stage_last = i + 1;
      if (staged)
        while (stage_last + 1 < n && s.stage[stage_last + 1] == s.stage[i + 1]) ++stage_last;
      // what both kinds of branch record of their ends
      auto branch = [&](std::size_t end) {
        UnloadBranch b;
        b.begin = i;
        b.end = end;
        b.p_max = s.p[i];
        b.p_min = s.p[end];
        b.p_mean = std::sqrt(b.p_max * b.p_min);
        b.N_max = s.Z[i];
        b.eps_v_max = s.eps_v_e[i];
        b.e_max = s.e[i];
        return b;
      };
      if (!(s.p[j] <= s.p[i] * (1 - min_drop) && j - i >= 3) && staged && s.p[stage_last] <= s.p[i] * (1 - min_drop) &&
          s.p[stage_last] > 0) {
        UnloadBranch b = branch(stage_last);
        const double dlnp = std::log(b.p_min / b.p_max);
        const double slope = (s.eps_v_e[stage_last] - s.eps_v_e[i]) / dlnp;
        b.K_2d = slope > 0 ? b.p_mean / slope : 0.0;
        b.kappa_e = -(s.e[stage_last] - s.e[i]) / dlnp;
        b.points = 2;
        b.from_hold_ends = true;
        out.push_back(b);
        i = stage_last;
        continue;
      }
      if (s.p[j] <= s.p[i] * (1 - min_drop) && j - i >= 3) {
        UnloadBranch b = branch(j);
        std::vector<double> ev, p, lnp, e;
        for (std::size_t k = i; k <= j; ++k) {
          ev.push_back(s.eps_v_e[k]);
          p.push_back(s.p[k]);
          lnp.push_back(std::log(s.p[k]));
          e.push_back(s.e[k]);
        }
        // K_2d = dp/d eps_v = p / (d eps_v / d ln p): the slope of eps_v against
        // ln p over the branch, at the branch's geometric-mean p (exact for K ~ p)
        const double slope = fit_line(lnp, ev).value[1];
        b.K_2d = slope > 0 ? b.p_mean / slope : 0.0;
        for (std::size_t q = 1; q + 1 < p.size(); ++q)
          if (ev[q + 1] != ev[q - 1]) {
            b.tangent_p.push_back(p[q]);
            b.tangent_K.push_back((p[q + 1] - p[q - 1]) / (ev[q + 1] - ev[q - 1]));
          }
        b.kappa_e = -fit_line(lnp, e).value[1];
        b.points = j - i + 1;
        out.push_back(b);
      }
      i = j;
    } else {
      ++i;
    }
  }
  return out;
}

double local_slope(const std::vector<double>& x, const std::vector<double>& y, std::size_t i, double hw) {
  std::vector<double> xs, ys;
  for (std::size_t k = 0; k < x.size(); ++k)
    if (std::fabs(x[k] - x[i]) <= hw) { xs.push_back(x[k]); ys.push_back(y[k]); }
  if (xs.size() < 3) {
    const std::size_t a = i > 0 ? i - 1 : i, b = i + 1 < x.size() ? i + 1 : i;
    return (x[b] != x[a]) ? (y[b] - y[a]) / (x[b] - x[a]) : 0.0;
  }
  double mx = 0, my = 0;
  for (std::size_t k = 0; k < xs.size(); ++k) { mx += xs[k]; my += ys[k]; }
  mx /= xs.size();
  my /= xs.size();
  double sxx = 0, sxy = 0;
  for (std::size_t k = 0; k < xs.size(); ++k) { sxx += (xs[k] - mx) * (xs[k] - mx); sxy += (xs[k] - mx) * (ys[k] - my); }
  return sxx > 0 ? sxy / sxx : 0.0;
}

double initial_shear_modulus(const Series& s, double q_over_p_max) {
  std::vector<double> x, y;
  for (std::size_t i = 0; i < s.size(); ++i) {
    // the first rows up to q/p = q_over_p_max, but at least 4 (DEM output is coarse)
    if (s.q[i] / s.p[i] > q_over_p_max && x.size() >= 4) break;
    x.push_back(s.eps_1[i] - s.eps_3[i]);
    y.push_back(s.q[i]);
  }
  if (x.size() < 3) return 0.0;
  return 0.5 * fit_line(x, y).value[1];
}

std::vector<double> plastic_volumetric_strain(const Series& s, double K2d_ref, double m_K, double p_ref) {
  // eps_v^e(p) - eps_v^e(p_0) = integral dp / K(p), K = K2d_ref (p/p_ref)^m_K, in closed form.
  auto elastic = [&](double p) {
    if (std::fabs(1 - m_K) < 1e-12) return p_ref / K2d_ref * std::log(p / p_ref);
    return p_ref / (K2d_ref * (1 - m_K)) * (std::pow(p / p_ref, 1 - m_K) - 1.0);
  };
  std::vector<double> out;
  const double e0 = elastic(s.p[0]);
  for (std::size_t i = 0; i < s.size(); ++i) out.push_back(s.eps_v_e[i] - (elastic(s.p[i]) - e0));
  return out;
}

Ncl fit_ncl(const Series& iso, double p_min) {
  std::vector<double> x, y;
  for (auto i : loading_branch(iso.p))
    if (iso.p[i] >= p_min) { x.push_back(std::log(iso.p[i] / 1e3)); y.push_back(iso.e[i]); }
  Ncl n;
  if (x.size() < 3) throw InputError(iso.file, "p", "fewer than 3 loading points above p = " + std::to_string(p_min) + " Pa for the NCL");
  n.line = fit_line(x, y);
  n.lambda = -n.line.value[1];
  n.e_N = n.line.value[0];
  return n;
}

std::vector<double> running_mean(const std::vector<double>& x, const std::vector<double>& y, double hw) {
  std::vector<double> out(y.size());
  std::size_t lo = 0, hi = 0;
  double sum = 0;
  for (std::size_t i = 0; i < y.size(); ++i) {
    while (hi < y.size() && x[hi] <= x[i] + hw) sum += y[hi++];
    while (lo < hi && x[lo] < x[i] - hw) sum -= y[lo++];
    out[i] = hi > lo ? sum / static_cast<double>(hi - lo) : y[i];
  }
  return out;
}

namespace {
// sigma_1, sigma_3 as running means over +-hw of eps_1 (hw 0: the rows themselves), and the
// first row of their largest ratio among those with sigma_3 > 0: the peak of summarize_shear,
// of the wall and of the contact stresses alike
struct RatioPeak {
  std::vector<double> s1, s3;
  std::size_t i = 0;
};
RatioPeak ratio_peak(const std::vector<double>& eps_1, const std::vector<double>& sigma_1,
                     const std::vector<double>& sigma_3, double hw) {
  RatioPeak r{hw > 0 ? running_mean(eps_1, sigma_1, hw) : sigma_1, hw > 0 ? running_mean(eps_1, sigma_3, hw) : sigma_3};
  for (std::size_t i = 0; i < r.s1.size(); ++i)
    if (r.s3[i] > 0 && (r.s3[r.i] <= 0 || r.s1[i] / r.s3[i] > r.s1[r.i] / r.s3[r.i])) r.i = i;
  return r;
}
}  // namespace

ShearSummary summarize_shear(const Series& s, double hw) {
  ShearSummary m;
  m.file = s.file;
  double psum = 0;
  for (std::size_t i = 0; i < s.size(); ++i) psum += s.p[i];
  m.p = psum / s.size();
  const RatioPeak walls = ratio_peak(s.eps_1, s.sigma_1, s.sigma_3, hw);
  const std::vector<double>& s1 = walls.s1;
  const std::vector<double>& s3 = walls.s3;
  const std::size_t ipk = walls.i;
  m.R_peak = s1[ipk] / s3[ipk];
  m.phi_peak_deg = mobilized_friction_deg(s1[ipk], s3[ipk]);
  m.eps_1_peak = s.eps_1[ipk] - s.eps_1.front();  // from the start of the series (of shearing)
  m.q_over_p_peak = 2 * (s1[ipk] - s3[ipk]) / (s1[ipk] + s3[ipk]);
  if (s.sigma_1_contact.size() == s.size() && s.sigma_3_contact.size() == s.size()) {
    // the same peak of the same running mean, of the contact (Love-Weber) stresses
    const RatioPeak c = ratio_peak(s.eps_1, s.sigma_1_contact, s.sigma_3_contact, hw);
    if (c.s3[c.i] > 0) {
      m.R_peak_contact = c.s1[c.i] / c.s3[c.i];
      m.eps_1_peak_contact = s.eps_1[c.i] - s.eps_1.front();
    }
  }
  const double e1_0 = s.eps_1.front(), e1_end = s.eps_1.back() - e1_0;
  double R = 0, qp = 0;
  std::size_t k = 0;
  for (std::size_t i = 0; i < s.size(); ++i)
    if (s.eps_1[i] - e1_0 >= 0.9 * e1_end && s.sigma_3[i] > 0) { R += s.sigma_1[i] / s.sigma_3[i]; qp += s.q[i] / s.p[i]; ++k; }
  if (k == 0) throw InputError(s.file, "sigma_3", "no positive sigma_3 in the last 10 % of the test");
  m.R_end = R / k;
  m.q_over_p_end = qp / k;
  m.phi_end_deg = std::asin((m.R_end - 1) / (m.R_end + 1)) * 180.0 / std::numbers::pi;
  // Zero dilatancy: the minimum of eps_v (compression positive: its maximum).
  std::size_t imax = 0;
  for (std::size_t i = 0; i < s.size(); ++i)
    if (s.eps_v[i] > s.eps_v[imax]) imax = i;
  m.eps_v_min = s.eps_v[imax];
  m.dilates = imax + 1 < s.size() && s.eps_v.back() < s.eps_v[imax] - 1e-5;
  // phi_mo there from the running means of sigma_1, sigma_3 (the window of R_peak), not the raw row: the
  // 1000-step rows of the walls swing by +-20 % (stick-slip), more since the ramped start of shearing
  if (m.dilates && imax > 0) m.phi_zero_dilatancy_deg = mobilized_friction_deg(s1[imax], s3[imax]);
  return m;
}

namespace {
ShearHardening shear_hardening(const Series& s, double hw, const std::function<double(double)>& ln_px_over_p) {
  ShearHardening h;
  const std::vector<double> q = running_mean(s.eps_1, s.q, hw), p = running_mean(s.eps_1, s.p, hw);
  std::size_t imax = 0;
  for (std::size_t i = 0; i < s.size(); ++i)
    if (s.eps_v[i] > s.eps_v[imax]) imax = i;
  h.eps_v_max = s.eps_v[imax] - s.eps_v.front();
  h.eps_1_at_max = s.eps_1[imax] - s.eps_1.front();
  h.q_over_p_at_max = q[imax] / p[imax];
  for (std::size_t i = 0; i <= imax; ++i) {
    const double qp = q[i] / p[i];
    if (!(qp > 0) || !(p[i] > 0)) continue;
    h.eps_1.push_back(s.eps_1[i] - s.eps_1.front());
    h.eps_v_p.push_back(s.eps_v[i] - s.eps_v.front());
    h.ln_px_over_p.push_back(ln_px_over_p(qp));
  }
  if (h.eps_v_p.size() < 4 || !(h.eps_v_max > 0))
    throw InputError(s.file, "eps_v", "no contracting branch at the start of shearing (need >= 4 rows before the largest contraction)");
  h.line = fit_line(h.eps_v_p, h.ln_px_over_p);
  h.slope = h.line.value[1];
  h.slope_se = h.line.std_error[1];
  return h;
}
}  // namespace

ShearHardening fit_shear_hardening_eq10(const Series& s, double kappa, double n, double hw) {
  return shear_hardening(s, hw, [=](double qp) { return std::log1p(std::pow(qp / kappa, 1.0 / n)); });
}

ShearHardening fit_shear_hardening_mcc(const Series& s, double M, double hw) {
  return shear_hardening(s, hw, [=](double qp) { return std::log1p(qp * qp / (M * M)); });
}

}  // namespace microplast::analysis
