#pragma once
// Scenario files (JSON) and the stage runner: specimen (generated or read),
// material (Table 1 defaults), numerics, outputs, and a list of loading stages
// (isotropic compression/holds, constant-p and constant-sigma3 shearing) with
// servo-controlled walls or periodic cell. Field reference: docs/dem.md.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "microplast/dem/packing.hpp"
#include "microplast/dem/simulation.hpp"

namespace microplast::dem {

/// Allowed ranges of specimen.n_particles (kMinParticles, kMaxParticles: packing.hpp, which
/// generate_specimen checks too) and specimen.seed, shared by the scenario file and the
/// command-line overrides --n-particles and --seed (apps/main.cpp).
inline constexpr std::int64_t kMaxSeed = std::int64_t{1} << 62;
/// The most steps any stage may take: the ceiling of stages[i].max_steps and min_steps, and the
/// length a shear stage (which ends at its axial strain, not at a step count) may need at its
/// strain rate and time step; a longer one is refused before anything is run.
inline constexpr std::int64_t kMaxStageSteps = std::int64_t{1} << 40;

struct StageSpec {
  std::string type = "isotropic";   ///< "isotropic" | "shear"
  std::string name;                 ///< label used in file names (default: type + index)
  // isotropic: servo both axes to p, then hold until equilibrium
  double p = 5.0e3;                 ///< Pa
  double max_inertial_number = 1e-3;///< caps the servo strain rate
  // compaction of a loose specimen (a stage that starts without a contact network, Z < 1):
  // size-independent wall-speed caps (m/s, each wall; docs/dem.md "Preparation: wall law")
  double wall_speed = 0;            ///< cap while e > approach_void_ratio, the gas (0: 0.5 sqrt(p / rho))
  double approach_wall_speed = 0;   ///< cap from the first e <= approach_void_ratio to the end of the stage (0: 3 max_inertial_number sqrt(p / rho))
  double approach_void_ratio = 0.35;  ///< e at which the approach begins (the gas jams near 0.23-0.25)
  double max_wall_speed = 0;        ///< cap (m/s, each wall) for the whole stage, any state, with the approach's no-windup rule (0: none)
  double stress_tolerance = 0.01;   ///< relative |sigma - target| / target to end a hold
  double unbalanced_tolerance = 5e-3; ///< unbalanced-force ratio to end a hold
  std::int64_t min_steps = 2000;    ///< parse_scenario: default min(2000, max_steps); min_steps <= max_steps
  std::int64_t max_steps = 4000000;
  bool snapshot = false;            ///< contact snapshot at the end of the hold
  // shear
  std::string control = "constant_p"; ///< "constant_p" | "constant_sigma3"
  double sigma_3 = 0;               ///< constant_sigma3 target (0: the current sigma_3)
  double axial_strain = 0.10;       ///< strain of the stage (compression positive)
  double inertial_number = 1e-3;    ///< sets the axial strain rate ...
  double strain_rate = 0;           ///< ... unless given (1/s, > 0)
  double snapshot_interval = 0.01;  ///< axial strain between snapshots (0: none)
  std::vector<double> snapshot_strains;       ///< explicit eps1 list (replaces the interval if given)
  std::vector<double> snapshot_stress_ratios; ///< q/p levels (filtered wall stresses), first crossing
  bool snapshot_start = true, snapshot_peak = true;
  double peak_window = 0.005;       ///< eps1 width of the trailing mean behind the peak criterion (0: row ratio)
  // both
  std::optional<double> friction_angle_deg;  ///< sets tan(phi_mu) from this stage on
  std::optional<double> wall_friction_angle_deg;
  std::optional<double> servo_gain;           ///< overrides numerics.servo_gain in this stage
  bool reset_strain = false;        ///< strains measured from the start of this stage
  std::int64_t output_interval = 1000;  ///< steps between time-series rows
};

struct Scenario {
  std::string file = "preset";      ///< where it came from (error messages)
  std::string name = "dem";
  // specimen
  std::string packing;              ///< packing file ("" = generate)
  /// where packing was set, for the refusal of a file that cannot be opened (an empty file: the
  /// scenario's `file`): specimen.packing of the scenario, or "command line" / "--packing"
  std::string packing_file, packing_field = "specimen.packing";
  GenerationOptions generation;
  Boundary boundary = Boundary::walls;
  bool boundary_given = false;
  // material (Table 1)
  Material material;
  double friction_angle_deg = 16.0;
  double wall_friction_angle_deg = 0.0;
  // numerics
  double dt_factor = 0.1;           ///< dt = dt_factor * 2 sqrt(m_small / k_n)
  double dt = 0;                    ///< explicit dt (s) instead of dt_factor
  double skin_factor = 0.15;        ///< neighbour skin / small diameter
  int threads = 1;
  double servo_gain = 1.0;          ///< servo time = wave crossing time / servo_gain
  bool servo_feedforward = true;    ///< constant p: isochoric feed-forward + affine start velocities
  double shear_start_ramp = 10;     ///< shear: axial rate ramped from 0 over this many crossing times (0: full rate at once)
  double servo_max_strain = 3e-5;   ///< shear: servo time <= this / strain rate (0: no cap)
  int stability_contacts = 4;       ///< z of the multi-contact stability check
  std::int64_t checkpoint_interval = 200000;  ///< steps (0: no checkpoints)
  // outputs
  std::string output_directory = "dem_out";
  /// where output_directory was set, for the refusal of a directory that cannot be made (an empty
  /// file: the scenario's `file`): output.directory of the scenario, or "command line" / "--output"
  std::string output_directory_file, output_directory_field = "output.directory";
  bool vtu = true, figures = true, progress = true;
  std::vector<StageSpec> stages;
};

/// Parses a scenario; every bad field throws InputError(file, "stages[2].p", "... allowed range").
Scenario parse_scenario(const nlohmann::json& j, const std::string& file);
Scenario read_scenario(const std::filesystem::path& path);
/// Presets: "isotropic" (5 kPa -> 1 MPa with holds, snapshots, unload-reload cycles; Fig. 2),
/// "shear_p50" (preparation, holds, then constant p = 50 kPa to eps1 = 10 %; Fig. 3), any
/// "shear_p<kPa>" (e.g. shear_p100, shear_p200), "shear_sigma3" (constant sigma3 = 50 kPa),
/// "demo" (300 disks, quick). The paper = "isotropic" + "shear_p50" (two runs on the same
/// seed). Throws InputError for an unknown name.
nlohmann::json preset_json(const std::string& name);
std::vector<std::string> preset_names();

/// Runs the stages, writing outputs under scenario.output_directory:
///   <name>.timeseries.csv, <name>.elgp.csv (isotropic hold points),
///   <name>_<stage>_<label>.contacts.csv / .particles.csv / .vtu, figures (*.png + *.csv),
///   <name>.final_packing.txt and <name>.checkpoint.
class Runner {
 public:
  explicit Runner(Scenario sc);
  /// A non-finite number in a time-series row or in the state (positions, velocities, spins,
  /// forces, box, servo) stops the run with a std::runtime_error naming the step and the number,
  /// before anything of that state is written: the last good checkpoint and time series stay.
  /// `resume`: continue from <name>.checkpoint if present. `stop_after_steps` > 0:
  /// stop (after writing a checkpoint) once that many steps are done in total
  /// (tests of checkpoint/resume). `start_from` (if not empty and there is nothing to resume):
  /// begin from another scenario's checkpoint file whose specimen, numerics, material and stages up
  /// to the checkpoint's stage are this scenario's (e.g. shear_p100 from the shear_p50 run's
  /// checkpoint in the 20 kPa hold: the common preparation is run once); the run then ends exactly
  /// as one started from the gas. Returns true if all stages finished.
  bool run(bool resume, std::int64_t stop_after_steps = 0, const std::filesystem::path& start_from = {});
  const Simulation& simulation() const { return sim_; }
  const Scenario& scenario() const { return sc_; }
  std::filesystem::path path(const std::string& suffix) const;

 private:
  void setup_specimen();
  // an output directory that cannot be made (empty, or itself or a parent an existing file):
  // InputError naming output.directory (or --output) and the path, before anything is run
  void check_output_directory() const;
  void begin_stage();
  // a shear stage that would need more than kMaxStageSteps steps at `strain_rate` (from p_ref,
  // the stage's mean stress for its inertial number) and the run's time step: InputError naming
  // the field that makes it so (the stage's inertial_number / strain_rate if it needs too many
  // steps at the default time step 0.1 dt_c, else numerics.dt_factor / dt) and the smallest value
  // allowed
  void check_shear_stage_length(std::size_t k, double strain_rate, double p_ref) const;
  bool advance_stage();  // one control interval; returns true when the stage is done
  void record_row();
  void write_timeseries() const;
  std::string specimen_origin() const;  // "# seed:" header value: the seed, or "packing:<file>"
  void write_snapshot(const std::string& label);
  void write_checkpoint();
  // the time series and then the checkpoint, after require_finite(full state): a blown-up state
  // is never checkpointed (the previous checkpoint stays)
  void write_checkpoint_and_timeseries();
  // the first non-finite number of the state ("" if none): box, box rates, time, dt, every disk's
  // position, velocity and spin, with `forces` the net forces and torques, and the runner's
  // servo and strain state (not with `runner` false: a loaded checkpoint's disks, box and rows
  // are checked at load, its runner numbers by the run's next require_finite)
  std::string non_finite_state(bool forces, bool runner = true) const;
  // throws std::runtime_error naming the step, the stage and what is not finite, before `what` is
  // written: the last time-series row (every row), and with `full` non_finite_state(forces)
  void require_finite(const std::string& what, bool full, bool forces) const;
  bool load_checkpoint(const std::filesystem::path& from);  // empty: own checkpoint
  bool read_checkpoint(const std::filesystem::path& file, bool foreign);  // load_checkpoint's reading
  void write_figures() const;
  void progress(bool force);
  void control_step(std::int64_t interval_step);  // interval_step: step within the current output interval
  // whether control_step(interval_step) may add velocities to the disks (a shear stage's start
  // ramp; conservative): the step before it must not integrate ahead (NextCall, advance_stage)
  bool control_may_move_disks(std::int64_t interval_step) const;
  bool start_ramp_moves_disks(double t_stage, double t_c) const;  // control_step adds the ramp's affine velocities at t_stage
  double crossing_time() const;            // wave crossing time of the box (the servo filter's time constant)
  double start_ramp(double t_stage, double t_c) const;  // factor [0, 1] of the shear stage's strain rate at stage time t_stage (t_c: crossing_time())
  std::string due_snapshot();  // label of a shear snapshot due at this step ("" if none)
  double peak_window_ratio(double window) const;  // sigma_1/sigma_3 of the trailing eps1 window

  Scenario sc_;
  Simulation sim_;
  double dt_ = 0;
  // runner state (checkpointed)
  struct State {
    std::int32_t stage = 0;
    std::int64_t stage_steps = 0;
    std::int32_t stage_started = 0;
    double h_ref = 0, w_ref = 0;          // strain reference
    double h_stage = 0, w_stage = 0;      // stage start
    double strain_rate = 0;               // shear stage
    double sigma3_target = 0;
    double next_snapshot = 0;
    double best_ratio = 0, last_peak_check = 0;
    double last_t = 0, last_e1 = 0, last_e3 = 0;
    std::int64_t hold_ok = 0;
    double sxx_f = 0, syy_f = 0;          // filtered stresses of the servo
    double ix = 0, iy = 0;                // integral terms of the servo (strain rates)
    std::int32_t next_strain_idx = 0;     // into snapshot_strains
    std::int32_t next_qp_idx = 0;         // into snapshot_stress_ratios
    std::int32_t compaction = 0;          // isotropic stage: 0 gas, 1 approach (e reached approach_void_ratio), 2 network at stage start
    std::int32_t crossed = 0;             // isotropic stage on a network: bit 0 / 1 = x / y stress has reached its target
  } st_;
  std::vector<std::vector<double>> rows_, elgp_;
  std::vector<std::string> stage_names_;
  std::int64_t last_checkpoint_step_ = -1;  // step of the checkpoint this run wrote or resumed from (-1: none)
  // progress (not checkpointed)
  double wall_start_ = 0, last_print_ = 0;
  std::int64_t steps_at_start_ = 0;
};

/// Column names of the time series (core + DEM columns of docs/csv_schema.md, then extras).
const std::vector<std::string>& timeseries_columns();

}  // namespace microplast::dem
