// microplast-dem: the 2D DEM biaxial test of the paper (issue 3).
//   microplast-dem --preset isotropic|shear_p50|shear_p<kPa>|shear_sigma3|demo|<any but demo>_dense [options]
//   microplast-dem --scenario my.json [options]
//   microplast-dem --print-preset shear_p50 > my.json
// Options override the scenario: --output DIR, --n-particles N, --seed S, --threads N,
// --packing FILE, --boundary walls|periodic, --resume, --no-progress, --no-vtu,
// --stop-after-steps N (testing checkpoint/resume), --start-from CHECKPOINT (another scenario's).
#include <cmath>
#include <fstream>
#include <iostream>
#include <optional>
#include <utility>
#include <vector>

#include <CLI/CLI.hpp>

#include <filesystem>
#include <sstream>

#include "microplast/dem/output.hpp"
#include "microplast/dem/scenario.hpp"
#include "microplast/support/csv.hpp"
#include "microplast/support/error.hpp"

using namespace microplast;
using namespace microplast::dem;


int main(int argc, char** argv) {
  CLI::App app{"microplast-dem: 2D DEM of disks (biaxial tests of the paper, Table 1)"};
  std::string scenario_file, preset, print_preset, output, packing, boundary;
  std::optional<std::int64_t> n_particles, seed, stop_after;
  std::optional<int> threads;
  bool resume = false, no_progress = false, no_vtu = false, no_figures = false;
  std::string redraw, start_from;
  app.add_option("--redraw", redraw, "redraw the force-chain PNGs of every *.forcechain.csv in this directory and exit");
  app.add_option("--scenario", scenario_file, "scenario JSON file (fields: docs/dem.md)");
  app.add_option("--preset", preset, "built-in scenario: isotropic, shear_p50, shear_p<kPa>, shear_sigma3, demo, or any of these + _dense (frictionless preparation)");
  app.add_option("--print-preset", print_preset, "print a preset as JSON and exit");
  app.add_option("--output", output, "output directory (overrides output.directory)");
  app.add_option("--n-particles", n_particles, "number of disks of the generated specimen (ignored with a packing)");
  app.add_option("--seed", seed, "seed of the generated specimen");
  app.add_option("--threads", threads, "threads of the DEM thread team (1: the single-range pass; 2: two ranges with the border contacts computed on both sides - the 1-thread trajectory to the last bit between walls, contact (Love-Weber) stresses to the last bits - their border following the faster core, env MICROPLAST_DEM_BALANCE=0 keeps it even; between walls each range integrates the next step right after its force pass, env MICROPLAST_DEM_AHEAD=0 turns that off; 3 or more, or env MICROPLAST_DEM_SHARES set: force shares claimed at run time, results set by the share count alone - default max(16, threads) - within 1e-12 relative of 1 thread)");
  app.add_option("--packing", packing, "start from this packing file (x y r per line)");
  app.add_option("--boundary", boundary, "walls or periodic");
  app.add_option("--stop-after-steps", stop_after,
                 "stop (with a checkpoint) at the end of the first time-series row (output_interval steps) at or "
                 "after this many steps in total: --stop-after-steps 10 with 1000-step rows stops at step 1000");
  app.add_flag("--resume", resume, "continue from <output>/<name>.checkpoint if it exists");
  app.add_option("--start-from", start_from,
                 "begin from another scenario's checkpoint (same specimen, numerics and stages up to the checkpoint's; "
                 "e.g. shear_p100 from a shear_p50 checkpoint in the 20 kPa hold); --resume takes precedence");
  app.add_flag("--no-progress", no_progress, "no progress line");
  app.add_flag("--no-vtu", no_vtu, "no VTU files");
  app.add_flag("--no-figures", no_figures, "no PNG figures");
  // a command line CLI11 cannot parse (unknown option, missing or malformed value, a value its
  // check refuses) exits with 2, the input-error code, and CLI11's message (until session 31 with
  // CLI11's own codes 105-109 and 104 for a value that is not a number); --help exits 0
  try {
    refuse_empty_arguments<CLI::ValidationError>(argc, argv);
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return command_line_exit_code(app, e);
  }
  try {
    if (!redraw.empty()) {
      if (!std::filesystem::is_directory(redraw))
        throw InputError("command line", "--redraw", "'" + redraw + "' is not a directory");
      // every snapshot's box is read first: a bad one is an input error before any picture is redrawn
      std::vector<std::pair<std::string, Box>> jobs;
      for (const auto& f : std::filesystem::directory_iterator(redraw)) {
        const std::string s = f.path().string();
        const std::string tag = ".forcechain.csv";
        if (s.size() < tag.size() || s.compare(s.size() - tag.size(), tag.size(), tag) != 0) continue;
        const std::string base = s.substr(0, s.size() - tag.size());
        jobs.emplace_back(base, snapshot_box(base + ".contacts.csv"));
      }
      int n = 0;
      for (const auto& [base, box] : jobs) n += render_force_chain(base, box) ? 1 : 0;
      std::cout << "microplast-dem: drew " << n << " force-chain pictures in " << redraw << "\n";
      return 0;
    }
    if (!print_preset.empty()) {
      std::cout << preset_json(print_preset).dump(2) << "\n";
      return 0;
    }
    if (scenario_file.empty() == preset.empty())
      throw InputError("command line", "--scenario/--preset", "give exactly one of --scenario FILE or --preset NAME");
    Scenario sc;
    if (!scenario_file.empty()) {
      sc = read_scenario(scenario_file);
    } else {
      sc = parse_scenario(preset_json(preset), "preset " + preset);
    }
    if (app.count("--output")) {
      if (output.empty()) throw InputError("command line", "--output", "must be a directory path, not empty");
      sc.output_directory = output;
      sc.output_directory_file = "command line";
      sc.output_directory_field = "--output";
    }
    // The ranges of the scenario file's specimen.n_particles and specimen.seed (kMinParticles ...
    // in packing.hpp / scenario.hpp): these options are applied after the scenario was read or the
    // preset built, for --scenario and --preset alike, so a bad value names the command line
    // (until session 26 a preset took them into its JSON, and the refusal named 'preset <name>:
    // field specimen.n_particles').
    if (n_particles) {
      if (*n_particles < kMinParticles || *n_particles > kMaxParticles)
        throw InputError("command line", "--n-particles",
                         "allowed range [" + std::to_string(kMinParticles) + ", " + std::to_string(kMaxParticles) + "]");
      sc.generation.n_particles = *n_particles;
    }
    if (seed) {
      if (*seed < 0 || *seed > kMaxSeed)
        throw InputError("command line", "--seed", "allowed range [0, 2^62]");
      sc.generation.seed = static_cast<std::uint64_t>(*seed);
    }
    if (stop_after && *stop_after < 1)
      throw InputError("command line", "--stop-after-steps", "allowed range [1, inf) (omit it to run to the end)");
    if (threads) {
      if (*threads < 1 || *threads > 64) throw InputError("command line", "--threads", "allowed range 1..64");
      sc.threads = *threads;
    }
    if (app.count("--packing")) {
      if (packing.empty()) throw InputError("command line", "--packing", "must be a packing file, not empty");
      sc.packing = packing;
      sc.packing_file = "command line";
      sc.packing_field = "--packing";
    }
    // a specimen read from a packing has the packing's disks: --n-particles and --seed (which only
    // generate a specimen) are ignored, and said to be
    if (!sc.packing.empty() && (n_particles || seed))
      std::cerr << "microplast-dem: note: " << (n_particles ? "--n-particles" : "--seed")
                << (n_particles && seed ? " and --seed" : "") << " ignored: the specimen is read from " << sc.packing
                << " (its own disks)\n";
    if (!boundary.empty()) {
      if (boundary != "walls" && boundary != "periodic")
        throw InputError("command line", "--boundary", "walls or periodic");
      sc.boundary = boundary == "walls" ? Boundary::walls : Boundary::periodic;
      sc.boundary_given = true;
    }
    if (no_progress) sc.progress = false;
    if (no_vtu) sc.vtu = false;
    if (no_figures) sc.figures = false;
    Runner runner(sc);
    const bool finished = runner.run(resume, stop_after.value_or(0), start_from);
    std::cout << "microplast-dem: " << (finished ? "finished" : "stopped") << " after "
              << runner.simulation().steps_done() << " steps; outputs in " << sc.output_directory << "\n";
    return 0;
  } catch (const InputError& e) {
    std::cerr << "microplast-dem: input error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "microplast-dem: error: " << e.what() << "\n";
    return 1;
  }
}
