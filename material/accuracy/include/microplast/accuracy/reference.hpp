#pragma once
// Reference solution of the continuum rate equations (rate_model.hpp) along
// a mixed-control load path (load_path.hpp), integrated with GSL's
// Runge-Kutta Prince-Dormand 8(9) (gsl_odeiv2_step_rk8pd) at a tight
// tolerance. Elastic-plastic switches are located by bisection to
// round-off (the rates jump there), segment ends are hard breakpoints, and the
// drift off the yield surface of the plastic part is reported (no projection:
// the drift measures the reference's own accuracy).
#include <string>
#include <vector>

#include "microplast/accuracy/load_path.hpp"
#include "microplast/accuracy/rate_model.hpp"

namespace microplast::accuracy {

struct ReferenceOptions {
  double tolerance = 1e-11;           ///< GSL epsabs = epsrel on scaled variables
  double surface_tolerance = 1e-9;    ///< |f| below which a segment starts on the surface
  long max_steps = 2'000'000;
};

struct ReferencePoint {
  double t = 0.0;
  Vector6 stress = Vector6::Zero();
  Vector6 strain = Vector6::Zero();
  VectorX internal;
  double p_x = 0.0;
  bool plastic = false;
};

struct ReferenceSolution {
  std::vector<ReferencePoint> points;  ///< at the requested output times
  double max_yield_drift = 0.0;        ///< max |f| over accepted plastic steps
  long steps = 0;                      ///< accepted GSL steps
  int switches = 0;                    ///< elastic <-> plastic transitions located
  bool ok = true;
  std::string message;
};

/// Integrates `rates` along `path`, reporting the state at `output_times`
/// (sorted, within [0, path.n_segments()]).
ReferenceSolution solve_reference(const RateModel& rates, const LoadPath& path,
                                  const std::vector<double>& output_times,
                                  const ReferenceOptions& options = {});

/// Output times k / per_segment for k = 0 .. n_segments * per_segment.
std::vector<double> uniform_times(const LoadPath& path, int per_segment);

}  // namespace microplast::accuracy
