// Trace of explicit substepping (STOL 1e-4) along microplast-point's constant_p preset on the embedded DEM
// calibration (docs/accuracy.md, "Low mean stress"): built by trace.sh against a copy of material/include with
// trace.patch applied (a line per 5000th substep of every call, and the first four, on stderr when TRACE is
// set). Arguments: p0 [Pa] (30), increments (300), trace interval in substeps (5000). Not part of the build.
#include <cstdio>
#include <cstdlib>
#include <microplast/driver/point_driver.hpp>
#include <microplast/integrators/return_mapping.hpp>
#include <microplast/io/parameter_file.hpp>
using namespace microplast;
using namespace microplast::driver;
int main(int argc, char** argv) {
  const double p0 = argc > 1 ? std::atof(argv[1]) : 30.0;
  const int n_inc = argc > 2 ? std::atoi(argv[2]) : 300;
  integrators::g_trace_every = argc > 3 ? std::atoi(argv[3]) : 5000;
  io::MaterialSpec spec = io::load_material(MICROPLAST_SOURCE_DIR "/calibration/data/default_calibration.json", "");
  spec.initial_mean_stress = p0;
  spec.initial.stress << -p0, -p0, -p0, 0, 0, 0;
  auto model = io::build_model(spec);
  DriverOptions o;
  o.integration = spec.integration;
  o.integration.integrator = IntegratorKind::explicit_substepping;
  o.integration.substep_tolerance = 1e-4;
  o.stress_tolerance = std::max(o.stress_tolerance, 0.1 * o.integration.substep_tolerance);
  PresetOptions po;
  po.p0 = p0;
  po.increments = n_inc;
  Path path = make_preset("constant_p", po);
  path.steps[0].increments = n_inc;
  if (std::getenv("TRACE")) integrators::g_trace = true;
  const RunResult r = run_path(*model, spec.initial, path, o);
  std::printf("completed=%d increments=%d bisections=%d msg=%s\n", int(r.completed), r.increments, r.bisections, r.message.c_str());
}
