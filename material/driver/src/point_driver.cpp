// Material-point driver: mixed-control global Newton along a load path
// (see point_driver.hpp for the equations).
#include "microplast/driver/point_driver.hpp"

#include "microplast/tensor/row_scaled_rank.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>

#include <microplast/support/error.hpp>
#include <microplast/support/format.hpp>
#include <microplast/support/plot.hpp>

namespace microplast::driver {
namespace {

constexpr double sqrt2 = 1.41421356237309504880;

struct Quantity {
  const char* name;
  bool stress;
  int mandel;
  double coefficient;  // soil value = coefficient * mandel component
};
// Soil 1 -> x1, 3 -> x2, 2 -> x3; compression positive; shears are tensor
// components (Mandel component / sqrt2).
constexpr Quantity quantities[] = {
    {"sigma_1", true, 0, -1.0},          {"sigma_3", true, 1, -1.0},
    {"sigma_2", true, 2, -1.0},          {"sigma_13", true, 3, -1.0 / sqrt2},
    {"sigma_12", true, 4, -1.0 / sqrt2}, {"sigma_23", true, 5, -1.0 / sqrt2},
    {"eps_1", false, 0, -1.0},           {"eps_3", false, 1, -1.0},
    {"eps_2", false, 2, -1.0},           {"eps_13", false, 3, -1.0 / sqrt2},
    {"eps_12", false, 4, -1.0 / sqrt2},  {"eps_23", false, 5, -1.0 / sqrt2},
};

double soil(const Vector6& m, int k) { return -m[k]; }

struct Columns {
  std::vector<std::string> names;
  int state_N = -1, state_px = -1, state_e = -1, state_evp = -1, state_eqp = -1;
  std::vector<std::pair<int, std::string>> other_states;
};

int find_state(std::span<const VariableInfo> table, std::initializer_list<std::string_view> names) {
  for (std::size_t i = 0; i < table.size(); ++i)
    for (auto n : names)
      if (table[i].name == n) return int(i);
  return -1;
}

Columns make_columns(const Model& model) {
  Columns c;
  const auto table = model.state_table();
  c.state_N = find_state(table, {"N"});
  c.state_px = find_state(table, {"p_x", "p_c", "pc", "preconsolidation_pressure"});
  c.state_e = find_state(table, {"e", "void_ratio"});
  c.state_evp = find_state(table, {"eps_v_p"});
  c.state_eqp = find_state(table, {"eps_q_p"});
  c.names = {"t", "eps_1", "eps_3", "eps_v", "sigma_1", "sigma_3", "p", "q", "stress_ratio", "e",
             "sigma_2"};
  if (c.state_N >= 0) c.names.push_back("N");
  if (c.state_px >= 0) c.names.push_back("p_x");
  for (const char* n : {"eps_v_p", "eps_q_p", "status", "iterations", "eps_2", "eps_vol",
                        "newton_iterations", "bisections"})
    c.names.push_back(n);
  for (std::size_t i = 0; i < table.size(); ++i) {
    const int k = int(i);
    if (k == c.state_N || k == c.state_px || k == c.state_e || k == c.state_evp ||
        k == c.state_eqp)
      continue;
    c.other_states.emplace_back(k, "state_" + std::string(table[i].name));
    c.names.push_back("state_" + std::string(table[i].name));
  }
  return c;
}

double finite_or(double v, double fallback) { return std::isfinite(v) ? v : fallback; }

struct Tracker {
  double e0 = 0;
  bool e_defined = true;  // false: the model has no void ratio and none was given (e = 0)
  double eps_v_p = 0, eps_q_p = 0;  // driver's own accumulation when the model has none
};

std::vector<double> make_row(const Columns& c, Geometry g, const PointState& s, const Tracker& tr,
                             int status, int iterations, int newton, int bisections) {
  const double e1 = soil(s.strain, 0), e3 = soil(s.strain, 1), e2 = soil(s.strain, 2);
  const double s1 = soil(s.stress, 0), s3 = soil(s.stress, 1), s2 = soil(s.stress, 2);
  const bool tri = g == Geometry::triaxial;
  const double eps_v = tri ? e1 + 2 * e3 : e1 + e3;
  const double p = tri ? (s1 + 2 * s3) / 3 : (s1 + s3) / 2;
  const double ratio = s3 > 0 ? s1 / s3 : 0.0;
  const double eps_vol = e1 + e2 + e3;
  const double e = c.state_e >= 0 ? s.state[std::size_t(c.state_e)]
                   : tr.e_defined   ? tr.e0 - (1 + tr.e0) * eps_vol
                                    : 0.0;
  std::vector<double> row = {s.time, e1, e3, eps_v, s1, s3, p, s1 - s3, ratio, finite_or(e, 0.0), s2};
  if (c.state_N >= 0) row.push_back(s.state[std::size_t(c.state_N)]);
  if (c.state_px >= 0) row.push_back(s.state[std::size_t(c.state_px)]);
  row.push_back(c.state_evp >= 0 ? s.state[std::size_t(c.state_evp)] : tr.eps_v_p);
  row.push_back(c.state_eqp >= 0 ? s.state[std::size_t(c.state_eqp)] : tr.eps_q_p);
  for (double v : {double(status), double(iterations), e2, eps_vol, double(newton),
                   double(bisections)})
    row.push_back(v);
  for (const auto& [k, name] : c.other_states) row.push_back(s.state[std::size_t(k)]);
  for (double& v : row) v = finite_or(v, 0.0);
  return row;
}

struct StepSystem {
  Matrix6 A = Matrix6::Zero(), B = Matrix6::Zero();
  Vector6 start = Vector6::Zero(), end = Vector6::Zero();
  std::array<bool, 6> stress_row{};
};

struct IncrementOutcome {
  bool ok = false;
  Result result;
  Vector6 dstrain = Vector6::Zero();
  int newton = 0;
  Status status = Status::max_iterations;  ///< model status behind a failure
  double ratio = 0.5;                 ///< suggested cut for a failure
  std::string message;
};

// rows_independent(J) (microplast/tensor/row_scaled_rank.hpp): the six rows of J = A C + B judged on
// rows of one scale (measured when it replaced the test on J: every preset of the three shipped files
// with each integrator, compare, and microplast-accuracy material-point --quick bit-identical).

/// The global Newton's LU of J: regular is rows_independent(J); the solve uses every nonzero pivot of
/// J's own LU (threshold 0), so that a stiff J judged regular is solved in full. Where J's own rank
/// test also gave 6 (every run that converged before this test) the solve is the same, bit for bit.
struct JacobianLu {
  Eigen::FullPivLU<Matrix6> lu;
  bool regular = false;
  JacobianLu() { lu.setThreshold(0.0); }
  void compute(const Matrix6& J) {
    regular = rows_independent(J);
    lu.compute(J);
  }
  Vector6 solve(const Vector6& r) const { return lu.solve(r); }
};

/// Solves A sigma(eps_n + d) + B (eps_n + d) = c for d by Newton.
IncrementOutcome solve_increment(const Model& model, const PointState& n, const StepSystem& sys,
                                 const Vector6& c, const Matrix6& predictor_tangent,
                                 const DriverOptions& opt, RunStatistics& stats) {
  IncrementOutcome out;
  const Vector6 r0 = sys.A * n.stress + sys.B * n.strain - c;
  Matrix6 J = sys.A * predictor_tangent + sys.B;
  JacobianLu lu;
  lu.compute(J);
  if (!lu.regular) lu.compute(sys.A * model.elastic_tangent(n.stress, n.state) + sys.B);
  if (!lu.regular) {
    out.message = "singular constraint Jacobian at the predictor";
    return out;
  }
  Vector6 d = -lu.solve(r0);
  const double stress_scale = n.stress.norm() + 1e3;
  // With a singular consistent tangent (e.g. a model with no deviatoric
  // stiffness at the tip of its yield surface) the iteration falls back to the
  // elastic stiffness (a quasi-Newton step, linear convergence: larger budget).
  bool elastic_jacobian = false;
  int budget = opt.max_newton_iterations;
  for (int it = 0; it <= budget; ++it) {
    if (!d.allFinite()) {
      out.message = "non-finite strain increment in the global Newton";
      return out;
    }
    out.result = model.integrate(n.stress, n.state, d, opt.integration);
    ++stats.integrate_calls;
    stats.integrator_iterations += out.result.iterations;
    if (!is_success(out.result.status)) {
      out.status = out.result.status;
      out.ratio = out.result.suggested_step_ratio;
      out.message = std::string("integration failed: ") + to_string(out.result.status);
      return out;
    }
    if (!out.result.stress.allFinite()) {
      ++stats.silent_failures;
      out.status = Status::non_finite_input;
      out.message = std::string("the model returned a non-finite stress with status ") +
                    to_string(out.result.status);
      return out;
    }
    const Vector6 r = sys.A * out.result.stress + sys.B * (n.strain + d) - c;
    bool converged = true;
    for (int i = 0; i < 6; ++i) {
      const double tol =
          !sys.stress_row[std::size_t(i)]     ? opt.strain_tolerance
          : opt.absolute_stress_tolerance > 0 ? opt.absolute_stress_tolerance
                                              : opt.stress_tolerance * (stress_scale + out.result.stress.norm());
      converged = converged && std::abs(r[i]) <= tol;
    }
    out.newton = it;
    if (converged) {
      out.ok = true;
      out.dstrain = d;
      return out;
    }
    const Matrix6 tangent = out.result.tangent.allFinite()
                                ? Matrix6(out.result.tangent)
                                : model.elastic_tangent(out.result.stress, out.result.state);
    J = sys.A * tangent + sys.B;
    if (!elastic_jacobian) lu.compute(J);  // (once on the elastic fallback, J is not used again)
    if (elastic_jacobian || !lu.regular) {
      if (!elastic_jacobian) budget = std::max(budget, 10 * opt.max_newton_iterations);
      elastic_jacobian = true;
      lu.compute(sys.A * model.elastic_tangent(out.result.stress, out.result.state) + sys.B);
      if (!lu.regular) {
        out.message = "singular constraint Jacobian (the path asks for a stress the model cannot carry)";
        return out;
      }
    }
    d -= lu.solve(r);
    ++stats.newton_iterations;
  }
  out.status = Status::max_iterations;
  out.message = "global Newton did not converge in " + std::to_string(budget) + " iterations";
  return out;
}

}  // namespace

const std::vector<std::string>& quantity_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> v;
    for (const auto& q : quantities) v.emplace_back(q.name);
    return v;
  }();
  return names;
}

Vector6 quantity_coefficients(const std::string& name, bool* is_stress) {
  for (const auto& q : quantities) {
    if (name != q.name) continue;
    Vector6 a = Vector6::Zero();
    a[q.mandel] = q.coefficient;
    if (is_stress) *is_stress = q.stress;
    return a;
  }
  std::string allowed;
  for (const auto& n : quantity_names()) allowed += (allowed.empty() ? "" : ", ") + n;
  throw std::invalid_argument("unknown quantity '" + name + "'; allowed: " + allowed);
}

RunResult run_path(const Model& model, const InitialConditions& initial, const Path& path,
                   const DriverOptions& opt) {
  RunResult run;
  const Columns cols = make_columns(model);
  run.table = CsvTable(cols.names);
  run.table.set_comment("model", std::string(model.name()));
  run.table.set_comment("path", path.name);
  run.table.set_comment("integrator", to_string(opt.integration.integrator));
  run.table.set_comment("signs", "compression positive, SI units (Pa)");
  run.table.set_comment("software_version", version_string());
  RunStatistics& stats = run.statistics;

  PointState s;
  s.stress = initial.stress;
  s.state = model.initial_state(initial);
  Tracker tr;
  tr.e0 = std::isfinite(initial.void_ratio) ? initial.void_ratio
          : cols.state_e >= 0                ? s.state[std::size_t(cols.state_e)]
                                             : 0.0;
  tr.e_defined = std::isfinite(initial.void_ratio) || cols.state_e >= 0;
  if (!tr.e_defined)
    run.table.set_comment("e", "not defined: the model has no void ratio and none was given (column = 0)");
  if (opt.record_table) run.table.add_row(make_row(cols, path.geometry, s, tr, 0, 0, 0, 0));

  long total = 0, done = 0;
  for (const auto& st : path.steps) total += st.increments;
  Matrix6 tangent = model.elastic_tangent(s.stress, s.state);
  auto stop = [&](const std::string& message, Status status) {
    run.completed = false;
    run.message = message;
    stats.failure = status;
    run.final_state = s;
    run.table.set_comment("stopped", run.message);
    return run;
  };

  StepSystem previous;
  for (std::size_t k = 0; k < path.steps.size(); ++k) {
    const Step& step = path.steps[k];
    if (step.constraints.size() != 6 || step.increments < 1 || !(step.duration > 0))
      throw PathStepError(k, "needs six constraints, increments >= 1, duration > 0");
    StepSystem sys;
    for (int i = 0; i < 6; ++i) {
      const Constraint& con = step.constraints[std::size_t(i)];
      sys.stress_row[std::size_t(i)] = con.stress;
      (con.stress ? sys.A : sys.B).row(i) = con.coefficients.transpose();
      // A row the previous step also controlled starts from its nominal end
      // value, so the Newton tolerance does not accumulate over the steps.
      const bool same_row = k > 0 && previous.stress_row[std::size_t(i)] == con.stress &&
                            previous.A.row(i) == sys.A.row(i) && previous.B.row(i) == sys.B.row(i);
      const double now = same_row ? previous.end[i] : con.coefficients.dot(con.stress ? s.stress : s.strain);
      sys.start[i] = now;
      sys.end[i] = con.mode == Constraint::Mode::target   ? con.value
                   : con.mode == Constraint::Mode::change ? now + con.value
                                                          : now;
    }
    // judged with the elastic stiffness, on rows of one scale (rows_independent)
    if (!rows_independent(sys.A * model.elastic_tangent(s.stress, s.state) + sys.B))
      throw PathStepError(k, "the six constraints are not independent (each strain or stress component must be "
                             "controlled exactly once)");
    previous = sys;
    const double t0 = s.time;
    for (int inc = 1; inc <= step.increments; ++inc) {
      // Cuts: sub-targets between the last converged point and this increment.
      const double f_end = double(inc) / step.increments;
      const double f_begin = double(inc - 1) / step.increments;
      double f_done = f_begin;
      double h = f_end - f_done;
      int cuts = 0, error_cuts = 0, newton_total = 0;  // error_cuts: the step error control's retries
      bool last_cut_failure = false;                    // the latest cut of this increment was a failure's
      IncrementOutcome last;
      // the prefix of a stop message: where on the path the sub-increment ending at fraction f lies
      auto location = [&](double f) {
        return "step " + std::to_string(k + 1) + ", increment " + std::to_string(inc) +
               " (t = " + format_g(t0 + f * step.duration) + "): ";  // (std::to_string printed 1.7e-6 as 0.000002)
      };
      while (f_done < f_end - 1e-15) {
        const double f = std::min(f_done + h, f_end);
        const Vector6 c = sys.start + f * (sys.end - sys.start);
        IncrementOutcome o = solve_increment(model, s, sys, c, tangent, opt, stats);
        if (!o.ok) {
          const std::string where = location(f);
          if (cuts - error_cuts >= opt.max_bisections)
            return stop(where + o.message + " after " + std::to_string(cuts - error_cuts) + " bisections" +
                            (error_cuts > 0 ? " (and " + std::to_string(error_cuts) + " step error retries)" : std::string()),
                        o.status);
          h *= opt.cut_rule == CutRule::halve ? 0.5 : std::clamp(o.ratio, 0.1, 0.5);
          ++cuts;
          ++stats.cuts;
          last_cut_failure = true;
          if (opt.min_increment_fraction > 0 && h < opt.min_increment_fraction * (f_end - f_begin))
            return stop(where + o.message + "; sub-increment below the minimum after " +
                            std::to_string(cuts) + " cuts",
                        o.status);
          continue;
        }
        const double tol = opt.integration.step_error_tolerance;
        if (opt.retry_step_error && tol > 0 && o.result.status == Status::converged_unreliable &&
            o.result.local_error_estimate > tol && std::isfinite(o.result.local_error_estimate)) {
          // retried like a failure, with the result's own ratio, outside the failures' budget
          h *= std::clamp(o.result.suggested_step_ratio, 0.1, 0.9);
          ++stats.cuts;
          ++stats.step_error_cuts;
          ++cuts;
          ++error_cuts;
          last_cut_failure = false;
          const double floor = std::max(opt.min_increment_fraction, 1e-6);
          if (h < floor * (f_end - f_begin)) {
            // (format_exact: std::to_string's %f printed a tolerance of 1e-7 as "0.000000")
            return stop(location(f) + "local error estimate " + format_exact(o.result.local_error_estimate) +
                            " above step_error_tolerance " + format_exact(tol) + " at a sub-increment below " +
                            format_exact(floor) + " of the increment",
                        o.result.status);
          }
          continue;
        }
        if (o.result.status == Status::converged_unreliable) ++stats.unreliable;
        if (opt.on_substep) opt.on_substep(s, o.dstrain, o.result);
        // Accept: track plastic strain where the model keeps none.
        const Vector6 dsig = o.result.stress - s.stress;
        const Matrix6 ce = model.elastic_tangent(o.result.stress, o.result.state);
        if (opt.record_table) {
          Eigen::FullPivLU<Matrix6> celu(ce);
          if (celu.rank() == 6) {
            const Vector6 dep = o.dstrain - celu.solve(dsig);
            const double dv = -(dep[0] + dep[1] + dep[2]);
            Vector6 dev = dep;
            for (int i = 0; i < 3; ++i) dev[i] += dv / 3;
            tr.eps_v_p += dv;
            tr.eps_q_p += std::sqrt(2.0 / 3.0) * dev.norm();
          }
        }
        s.stress = o.result.stress;
        s.state = o.result.state;
        s.strain += o.dstrain;
        tangent = o.result.tangent.allFinite() ? o.result.tangent : ce;
        newton_total += o.newton;
        last = o;
        f_done = f;
        // Grow back. After a failure's cut as before: x2 with the halving rule, the cut size kept with
        // the step-ratio rule. After the step error control's retries by what the accepted step's own
        // estimate allows, 0.9 tol / E in [1, 2] (first order, as the control's ratio): an accepted
        // step near the tolerance keeps its size instead of doubling into a rejected one.
        // (cuts > 0 with the last cut a retry implies error_cuts > 0)
        if (cuts > 0 && last_cut_failure) {
          if (opt.cut_rule == CutRule::halve) h = std::min(2 * h, f_end - f_done);
        } else if (error_cuts > 0) {
          const double e = o.result.local_error_estimate, tol = opt.integration.step_error_tolerance;
          const double grow = e > 0 && std::isfinite(e) ? std::clamp(0.9 * tol / e, 1.0, 2.0) : 2.0;
          h = std::min(grow * h, f_end - f_done);
        }
      }
      s.time = t0 + f_end * step.duration;
      run.bisections += cuts;
      run.step_error_retries += error_cuts;
      ++run.increments;
      if (opt.record_table)
        run.table.add_row(make_row(cols, path.geometry, s, tr, int(last.result.status),
                                   last.result.iterations, newton_total, cuts));
      if (opt.on_increment)
        opt.on_increment({k, inc, &s, last.result.status, last.result.iterations, newton_total, cuts});
      ++done;
      if (opt.progress) opt.progress(double(done) / double(total));
    }
  }
  run.final_state = s;
  return run;
}

bool plot_run(const std::filesystem::path& csv, const std::filesystem::path& png,
              const std::string& title, std::string* message) {
  Figure fig;
  fig.title = title;
  fig.rows = 2;
  fig.cols = 2;
  fig.width_px = 1200;
  fig.height_px = 900;
  auto add = [&](const std::string& xl, const std::string& yl, const std::string& x,
                 const std::string& y, bool logx) {
    auto& panel = fig.panels.emplace_back();
    panel.xlabel = xl;
    panel.ylabel = yl;
    panel.logx = logx;
    panel.series.push_back({csv, x, y, "", "lines", "lw 2"});
  };
  add("eps_1 [%]", "sigma_1/sigma_3 [-]", "(100*column('eps_1'))", "stress_ratio", false);
  add("eps_1 [%]", "eps_v [%] (compression +)", "(100*column('eps_1'))", "(100*column('eps_v'))",
      false);
  add("p [kPa]", "q [kPa]", "(column('p')/1000)", "(column('q')/1000)", false);
  add("p [kPa]", "e [-]", "(column('p')/1000)", "e", true);
  return render_png(fig, png, message);
}

Comparison compare_with_dem(const CsvTable& model_run, const CsvTable& dem) {
  for (const char* c : {"eps_1", "eps_v", "stress_ratio"}) {
    if (!dem.has_column(c)) throw std::invalid_argument(std::string("DEM table lacks column ") + c);
  }
  const auto me1 = model_run.column("eps_1"), mr = model_run.column("stress_ratio"),
             mv = model_run.column("eps_v");
  const auto de1 = dem.column("eps_1"), dr = dem.column("stress_ratio"), dv = dem.column("eps_v");
  Comparison out;
  if (de1.empty() || me1.size() < 2) return out;
  const double e1_0 = de1.front(), ev_0 = dv.front();
  double sr = 0, sv = 0;
  std::size_t j = 0;
  for (std::size_t i = 0; i < de1.size(); ++i) {
    const double x = de1[i] - e1_0;
    if (x < me1.front() || x > me1.back()) continue;
    while (j + 1 < me1.size() && me1[j + 1] < x) ++j;
    if (j + 1 >= me1.size()) break;
    // The model's eps_1 increases monotonically along the constant-p path.
    const double w = me1[j + 1] > me1[j] ? (x - me1[j]) / (me1[j + 1] - me1[j]) : 0.0;
    const double r = mr[j] + w * (mr[j + 1] - mr[j]);
    const double v = mv[j] + w * (mv[j + 1] - mv[j]);
    sr += (r - dr[i]) * (r - dr[i]);
    sv += (v - (dv[i] - ev_0)) * (v - (dv[i] - ev_0));
    ++out.points;
  }
  if (out.points > 0) {
    out.rms_stress_ratio = std::sqrt(sr / out.points);
    out.rms_eps_v = std::sqrt(sv / out.points);
  }
  return out;
}

}  // namespace microplast::driver
