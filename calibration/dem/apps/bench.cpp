// microplast-dem-bench <packing.txt> <steps> [--threads N] [--mode biaxial|static]
//                      [--skin-factor 0.15] [--damping-factor 0.3] [--warmup 2000] [--profile]
//                      [--kernel auto|scalar|vectorised] [--isa auto|generic|x86-64-v3|x86-64-v4]
//                      [--schedule concurrent|alternating|one_thread] [--step-times] [--shares S]
//                      [--partition auto|shares|two_ranges] [--independent K [--lockstep]]
//                      [--assignment claimed|static_blocks|static_interleaved]
// --partition (Simulation::set_force_partition; default auto: two ranges on 2 threads
// unless --shares is given, shares otherwise): two_ranges on 1 thread runs both ranges of
// the 2-thread step in turn on the calling thread - the two-range arithmetic (border
// entries, dropped partner forces, chunked sums) without a second thread, so that the
// 2-thread step's cost splits into its arithmetic and its concurrency (session 19).
// --assignment (threads >= 2, diagnostics, Simulation::set_share_assignment): the force
// shares claimed at run time (default), in fixed contiguous blocks, or interleaved (share q
// on thread q % T: every share border is a border between threads). Same results.
// --independent K (session 8, a diagnosis of the 2-thread step): K copies of the specimen in
// one process, each stepped by its own std::thread on 1 thread (with --shares S: each copy
// runs the S-share split on its thread, i.e. the arithmetic of the S-share K-thread step)
// and built in that thread (first touch); the copies share no written data and do not
// synchronise except one start barrier after the warm-up. Prints per copy its wall time per
// particle-step, and as the last line the throughput of the K copies in the units of one
// run: ns_per_particle_step = 1 / sum_k (1 / t_k). Equal to K independent processes: the
// threads of one process cost nothing by themselves; equal to the K-thread step: the loss
// of the K-thread step is not its shared data (docs/dem_speed.md, session 8).
// --lockstep (session 17, with --independent): the copies also meet at a spinning barrier
// after every step, as the threads of one step must; they still share no data. K copies
// in lockstep with --shares S are a K-thread step with the S-share arithmetic, one meeting
// per step, equal work per thread and nothing crossing between the cores: what the real
// step would reach without its borders and its in-step waits (docs/dem_speed.md, session 17).
// --shares: number of force shares (Simulation::set_force_shares; default 0: the environment
// variable MICROPLAST_DEM_SHARES if set, else 1 on one thread, the two-range partition on 2
// (session 18: no shares; partition= line: its border, border entries, the lines of the other
// range's disks each range reads (foreign_lines, per disk array; session 19), the rows whose
// pass drops a partner's force (drop_rows, session 21), rebalances and the steps since init()
// whose disks were integrated at the end of the step before (integrated_ahead_steps, session
// 22: the step called with NextCall::step; MICROPLAST_DEM_AHEAD=0 turns it off);
// MICROPLAST_DEM_BALANCE=0 keeps the even split) and 16 shares on 3 or more). The bench
// prints, per thread, the shares it took per force pass and its fraction of the disks over
// the timed steps (share_counts), and state_checksum= (a hash of every disk's position,
// velocity and spin bits after the run: equal checksums = the same trajectory to the bit).
// --kernel: force-pass implementation (default auto: vectorised on x86-64-v4, else scalar).
// --isa: instruction-set level of the force and integration kernels (default auto: the
// environment variable MICROPLAST_DEM_ISA if set, else the highest level the CPU runs;
// generic = the SSE2 code any x86-64 runs). The level used is printed as isa=<name>.
// --profile: wall time per phase of the step (integration, neighbour rebuild, forces) and
// the CPU time of the process (on a loaded machine the CPU time per particle-step is the
// steadier figure for one thread; the wall time is what the ratio to LAMMPS uses).
// --schedule (with --profile and --threads >= 2): how the threads' shares of a step run -
// concurrent (the real run), alternating (one thread at a time in the same region: the data
// still moves between the cores, nothing runs concurrently) or one_thread (the calling
// thread runs every share in turn: same partition, no data moving between cores); the
// per-thread busy times of the three separate concurrency from partition costs.
// --step-times: wall time of every timed step (biaxial mode); prints its median, mean,
// percentiles and the stall excess (time of the steps above 2x the median, beyond the
// median): a uniform slowdown raises the median, a descheduled vCPU shows as a stall.
// Environment MICROPLAST_DEM_PIN=1 pins the team's threads to CPUs, MICROPLAST_DEM_SPIN
// sets the pause rounds before a waiting thread sleeps (threads > 1; printed as team=).
// Steps the dense periodic packing with the settings of the LAMMPS reference
// (/work/shared/bench/lammps/bench.in): gran/hooke/history-equivalent contact law
// (k_n = 9e9, k_t = 3e8, tan 16 deg), dashpots 0.3 x Table 1 referenced to a
// small-small pair (mass-proportional, explicit, as LAMMPS), dt = 0.1 * 2 sqrt(m_s/k_n),
// skin 0.15 d_small; mode biaxial: y shortened at 0.01 /s, sigma_xx held at 100 kPa by a
// Berendsen-type servo (tau 1 ms, modulus 1 GPa, as fix press/berendsen).
// The last line printed is ns_per_particle_step=<value>.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <ctime>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <map>
#include <memory>
#include <numbers>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>

#include "microplast/dem/packing.hpp"
#include "microplast/dem/simulation.hpp"
#include "microplast/support/error.hpp"

using namespace microplast;
using namespace microplast::dem;

namespace {
// an option that takes one of the names of `values` (the message lists them) into `target`
template <class T>
CLI::Option* add_choice(CLI::App& app, const std::string& name, T& target, const std::map<std::string, T>& values,
                        const std::string& help) {
  std::vector<std::string> names;
  for (const auto& [k, v] : values) names.push_back(k);
  return app
      .add_option_function<std::string>(name, [&target, values](const std::string& v) { target = values.at(v); }, help)
      ->check(CLI::IsMember(names));
}

void stats(const char* tag, Simulation& sim) {
  const auto& m = sim.measures();
  std::printf("%s contacts=%lld list_entries=%zu z=%.4f e=%.5f sigma_xx=%.6g sigma_yy=%.6g rebuilds=%lld\n", tag,
              static_cast<long long>(m.contacts), sim.neighbour_entries(), 2.0 * static_cast<double>(m.contacts) / static_cast<double>(sim.size()),
              sim.void_ratio(), m.lw_xx, m.lw_yy, static_cast<long long>(sim.rebuilds()));
}
// FNV-1a over the bits of every disk's x, y, vx, vy, omega: equal checksums = the same
// trajectory to the bit
std::uint64_t state_checksum(const Simulation& sim) {
  std::uint64_t h = 1469598103934665603ull;
  for (const auto& row : sim.particles())
    for (double v : {row.x, row.y, row.vx, row.vy, row.omega}) {
      std::uint64_t bits = 0;
      std::memcpy(&bits, &v, sizeof bits);
      for (int b = 0; b < 8; ++b) h = (h ^ ((bits >> (8 * b)) & 0xffu)) * 1099511628211ull;
    }
  return h;
}
// Per-share times of the claimed 2+-thread step (--profile; session 12, docs/dem_speed.md):
// for every share, the mean microseconds per run of its integration and force pass on each
// thread, and how often that thread ran it. Then per thread the "border excess": its time
// on all shares minus runs x its typical share time (the lower quartile of the mean times of
// the shares it ran in at least half the steps), per step - what the shares next to the
// other thread's (and the shares it took over) cost beyond an interior share. The lower
// quartile, not the median: up to half a thread's shares can sit at a border when it has few.
void print_share_profile(const Simulation::PhaseTimes& ph, double steps) {
  const std::size_t T = ph.share_forces.size();
  if (T == 0 || steps <= 0) return;
  const std::size_t S = ph.share_forces[0].size();
  auto mean_us = [](double sec, std::int64_t runs) { return runs > 0 ? sec / static_cast<double>(runs) * 1e6 : 0.0; };
  for (std::size_t q = 0; q < S; ++q) {
    std::printf("profile_share %zu", q);
    for (std::size_t t = 0; t < T; ++t)
      std::printf(" t%zu integrate_us=%.3f runs=%lld forces_us=%.3f runs=%lld", t,
                  mean_us(ph.share_integrate[t][q], ph.share_integrate_runs[t][q]),
                  static_cast<long long>(ph.share_integrate_runs[t][q]), mean_us(ph.share_forces[t][q], ph.share_force_runs[t][q]),
                  static_cast<long long>(ph.share_force_runs[t][q]));
    std::printf("\n");
  }
  auto excess = [&](const std::vector<double>& sec, const std::vector<std::int64_t>& runs, double& typical) {
    std::vector<double> means;
    double total = 0;
    for (std::size_t q = 0; q < S; ++q) {
      total += sec[q];
      if (static_cast<double>(runs[q]) >= 0.5 * steps) means.push_back(sec[q] / static_cast<double>(runs[q]));
    }
    if (means.empty()) { typical = 0; return 0.0; }
    std::sort(means.begin(), means.end());
    typical = means[means.size() / 4];
    double ex = total;
    for (std::size_t q = 0; q < S; ++q) ex -= static_cast<double>(runs[q]) * typical;
    return ex / steps * 1e6;
  };
  for (std::size_t t = 0; t < T; ++t) {
    double ti = 0, tf = 0;
    const double ei = excess(ph.share_integrate[t], ph.share_integrate_runs[t], ti);
    const double ef = excess(ph.share_forces[t], ph.share_force_runs[t], tf);
    std::printf("profile_border_excess thread %zu integrate_us_per_step=%.3f forces_us_per_step=%.3f "
                "(typical share: integrate %.3f us, forces %.3f us)\n", t, ei, ef, ti * 1e6, tf * 1e6);
  }
}

}  // namespace

int main(int argc, char** argv) {
  try {
    // the command line (CLI11, as microplast-dem): a bad value names its option and what is
    // allowed, the program exits non-zero
    CLI::App app{"microplast-dem-bench: ns per particle-step of the DEM step on a packing (docs/performance.md)"};
    std::string file;
    long long steps = 0;
    int threads = 1, shares = 0, independent = 0;
    bool lockstep = false;
    std::string mode = "biaxial";
    double skinf = 0.15, dampf = 0.3;
    long long warmup = 2000;
    bool profile = false, step_times = false;
    ForceKernel kernel = ForceKernel::automatic;
    std::string isa_name = "auto";
    Simulation::ShareSchedule schedule = Simulation::ShareSchedule::concurrent;
    Simulation::ShareAssignment assignment = Simulation::ShareAssignment::claimed;
    ForcePartition partition = ForcePartition::automatic;
    using Schedule = Simulation::ShareSchedule;
    using Assignment = Simulation::ShareAssignment;
    app.add_option("packing", file, "packing file (x y r per line)")->required()->check(CLI::ExistingFile);
    app.add_option("steps", steps, "timed steps")->required()->check(CLI::Range(1LL, 1000000000LL));
    app.add_option("--threads", threads, "threads of the step")->check(CLI::Range(1, 64));
    app.add_option("--mode", mode, "biaxial (y shortened, sigma_xx servo) or static")
        ->check(CLI::IsMember({"biaxial", "static"}));
    app.add_option("--skin-factor", skinf, "neighbour-list skin in small-disk diameters")->check(CLI::Range(0.01, 2.0));
    app.add_option("--damping-factor", dampf, "dashpots as a fraction of Table 1")->check(CLI::Range(0.0, 10.0));
    app.add_option("--warmup", warmup, "untimed re-settling steps")->check(CLI::Range(0LL, 1000000000LL));
    app.add_flag("--profile", profile, "wall time per phase and CPU time");
    add_choice(app, "--kernel", kernel, std::map<std::string, ForceKernel>{{"auto", ForceKernel::automatic},
                                                                              {"scalar", ForceKernel::scalar},
                                                                              {"vectorised", ForceKernel::vectorised}}, "force-pass implementation");
    app.add_option("--isa", isa_name, "kernel instruction-set level: auto, generic, x86-64-v3 or x86-64-v4");
    add_choice(app, "--schedule", schedule, std::map<std::string, Schedule>{{"concurrent", Schedule::concurrent},
                                                                           {"alternating", Schedule::alternating},
                                                                           {"one_thread", Schedule::one_thread}}, "profiling schedule of the threads' shares (with --profile)");
    app.add_flag("--step-times", step_times, "wall time of every timed step");
    app.add_option("--shares", shares, "force shares (0: the default)")->check(CLI::Range(0, 1024));
    add_choice(app, "--partition", partition, std::map<std::string, ForcePartition>{
            {"auto", ForcePartition::automatic}, {"shares", ForcePartition::shares},
            {"two_ranges", ForcePartition::two_ranges}}, "force partition");
    app.add_option("--independent", independent, "K copies, one thread each (0: off)")->check(CLI::Range(0, 64));
    app.add_flag("--lockstep", lockstep, "with --independent: the copies meet after every step");
    add_choice(app, "--assignment", assignment, std::map<std::string, Assignment>{
            {"claimed", Assignment::claimed}, {"static_blocks", Assignment::static_blocks},
            {"static_interleaved", Assignment::static_interleaved}}, "share assignment (threads >= 2, diagnostics)");
    // a command line CLI11 cannot parse (unknown option, missing or malformed value, a value its
    // check refuses) exits with 2, the input-error code, and CLI11's message (until session 31 with
    // CLI11's own codes 105-109 and 104 for a value that is not a number); --help exits 0
    try {
      refuse_empty_arguments<CLI::ValidationError>(argc, argv);
      app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
      return command_line_exit_code(app, e);
    }
    // (the level's names are parse_kernel_isa's; checked here, before the packing is read)
    std::optional<KernelIsa> isa;
    if (isa_name != "auto") {
      isa = parse_kernel_isa(isa_name, "command line", "--isa");
      if (!kernel_isa_supported(*isa))
        throw InputError("command line", "--isa",
                         isa_name + " is not supported by this CPU or build (highest: " + to_string(best_kernel_isa()) + ")");
    }
    if (lockstep && independent < 2) throw InputError("command line", "--lockstep", "needs --independent K with K >= 2");
    if (independent > 0 && (mode != "biaxial" || profile || step_times || threads != 1))
      throw InputError("command line", "--independent", "biaxial mode only, without --profile, --step-times and --threads");
    Packing p = read_packing(file, {std::nullopt, Boundary::periodic});  // a packing that names no boundary runs periodic
    double rmin = 1e300;
    for (double r : p.r) rmin = std::min(rmin, r);
    Material mat;
    mat.damping_scale = dampf;
    mat.reference = DampingReference::mass_proportional;
    mat.scheme = DampingScheme::explicit_;
    mat.wall_friction = mat.contact.friction;
    const double dt = 0.1 * critical_time_step(mat, rmin);
    const auto lim = stability_limit(mat, rmin, rmin * 1.8, 3);
    if (dt > lim.dt_max)
      std::printf("note: dt=%.4g above the z=3 explicit limit %.4g (%s)\n", dt, lim.dt_max, lim.governing.c_str());
    // a specimen at the start of the timed steps: built, kernel set, re-settled under the
    // stress servo (also what every copy of --independent does in its own thread)
    const double target = 1.0e5, tau = 1e-3, modulus = 1e9;
    auto servo = [&](Simulation& sim, bool both) {
      const double sx = sim.sigma_xx(), sy = sim.sigma_yy();
      auto rate = [&](double s, double l) {
        return l * (std::cbrt(1.0 - dt / tau * (target - s) / modulus) - 1.0) / dt;
      };
      sim.set_box_rates(rate(sx, sim.box().lx()), both ? rate(sy, sim.box().ly()) : -0.01 * sim.box().ly());
    };
    // what follows step s of n: another step (NextCall::step: in between only the servo, which
    // reads the stresses and the box and sets the box rates) unless it is the last
    auto after = [](long long s, long long n) { return s + 1 < n ? NextCall::step : NextCall::any; };
    auto prepare = [&](Simulation& sim, int sim_threads) {
      sim.set_force_shares(shares);
      sim.set_force_partition(partition);
      sim.init(p.x, p.y, p.r, p.box, p.boundary, mat, dt, skinf * 2 * rmin,
               sim_threads);
      sim.set_force_kernel(kernel);
      if (isa) sim.set_kernel_isa(*isa);
      // untimed re-settling under the stress servo (the packing file carries no
      // tangential springs, see bench/README.md)
      for (long long s = 0; s < warmup; ++s) {
        servo(sim, true);
        sim.step(1, s == warmup - 1, after(s, warmup));
      }
    };
    if (independent > 0) {
      // K copies, one std::thread each (1 thread per copy), built and warmed up in their
      // thread, timed from one start barrier; biaxial mode
      const int K = independent;
      std::vector<double> wall(static_cast<std::size_t>(K), 0.0);
      std::vector<std::string> sums(static_cast<std::size_t>(K));
      std::vector<std::string> errors(static_cast<std::size_t>(K));
      std::atomic<int> ready{0};
      // --lockstep: a spinning barrier after every step (sense by the step count)
      alignas(64) std::atomic<long long> arrived{0};
      std::atomic<bool> failed{false};  // (a copy that threw releases the others' barrier)
      auto meet = [&](long long s) {
        arrived.fetch_add(1, std::memory_order_acq_rel);
        const long long goal = (s + 1) * K;
        while (arrived.load(std::memory_order_acquire) < goal && !failed.load(std::memory_order_relaxed)) {
#if defined(__x86_64__) || defined(__i386__)
          __builtin_ia32_pause();
#endif
        }
      };
      auto copy = [&](int c) {
        const std::size_t uc = static_cast<std::size_t>(c);
        try {
          auto sim = std::make_unique<Simulation>();
          prepare(*sim, 1);
          ready.fetch_add(1);
          while (ready.load() < K) std::this_thread::yield();
          const auto a = std::chrono::steady_clock::now();
          for (long long s = 0; s < steps; ++s) {
            servo(*sim, false);
            sim->step(1, false, after(s, steps));
            if (lockstep) meet(s);
          }
          wall[uc] = std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - a).count();
          sim->step(1, true);  // the untimed diagnostic step of a single run, so the checksums compare
          char buf[48];
          std::snprintf(buf, sizeof buf, "%016llx/%d", static_cast<unsigned long long>(state_checksum(*sim)),
                        sim->force_shares());
          sums[uc] = buf;
        } catch (const std::exception& e) {
          errors[uc] = e.what();
          failed.store(true);
          ready.fetch_add(K);  // release the others
        }
      };
      std::vector<std::thread> pool;
      for (int c = 0; c < K; ++c) pool.emplace_back(copy, c);
      for (auto& t : pool) t.join();
      for (const auto& e : errors)
        if (!e.empty()) throw std::runtime_error(e);
      const double ps = static_cast<double>(steps) * static_cast<double>(p.x.size());
      double rate = 0;
      std::printf("independent copies=%d lockstep=%d steps=%lld particles=%zu", K, lockstep ? 1 : 0, steps, p.x.size());
      for (int c = 0; c < K; ++c) {
        const double t = wall[static_cast<std::size_t>(c)] / ps;
        rate += 1.0 / t;
        std::printf(" copy%d_ns=%.4f copy%d_checksum/shares=%s", c, t, c, sums[static_cast<std::size_t>(c)].c_str());
      }
      std::printf("\n");
      std::printf("ns_per_particle_step=%.4f\n", 1.0 / rate);
      return 0;
    }
    Simulation sim;
    prepare(sim, threads);
    stats("STATS_BEFORE", sim);
    sim.set_profiling(profile);
    sim.set_share_schedule(schedule);
    sim.set_share_assignment(assignment);
    auto cpu_now = [] {
      timespec ts{};
      clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
      return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
    };
    const Simulation::ShareCounts counts_before = sim.share_counts();
    const double c0 = cpu_now();
    const auto t0 = std::chrono::steady_clock::now();
    std::vector<double> step_ns;
    if (mode == "biaxial" && step_times) {
      step_ns.reserve(static_cast<std::size_t>(steps));
      auto ts = std::chrono::steady_clock::now();
      for (long long s = 0; s < steps; ++s) {
        servo(sim, false);
        sim.step(1, false, after(s, steps));
        const auto te = std::chrono::steady_clock::now();
        step_ns.push_back(std::chrono::duration<double, std::nano>(te - ts).count());
        ts = te;
      }
    } else if (mode == "biaxial") {
      for (long long s = 0; s < steps; ++s) {
        servo(sim, false);
        sim.step(1, false, after(s, steps));
      }
    } else {
      sim.set_box_rates(0, 0);
      sim.step(steps);
    }
    const auto t1 = std::chrono::steady_clock::now();
    const double c1 = cpu_now();
    const Simulation::ShareCounts counts_after = sim.share_counts();
    sim.set_profiling(false);
    sim.step(1, true);
    stats("STATS_AFTER", sim);
    const double ns = std::chrono::duration<double, std::nano>(t1 - t0).count();
    const double ps = static_cast<double>(steps) * static_cast<double>(sim.size());
    if (threads > 1)
      std::printf("team pinned=%d spin_rounds=%d sleeps=%lld\n", sim.threads_pinned() ? 1 : 0, sim.team_spin_rounds(),
                  static_cast<long long>(sim.team_sleeps()));
    if (!step_ns.empty()) {
      std::vector<double> v = step_ns;
      std::sort(v.begin(), v.end());
      auto pct = [&](double q) { return v[std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())))]; };
      double sum = 0, excess = 0;
      std::size_t stalls = 0;
      const double med = pct(0.5);
      for (double x : v) {
        sum += x;
        if (x > 2 * med) { excess += x - med; ++stalls; }
      }
      const double n_disks = static_cast<double>(sim.size());
      std::printf("step_times_us median=%.2f mean=%.2f p90=%.2f p99=%.2f p999=%.2f max=%.1f\n", med * 1e-3,
                  sum / static_cast<double>(v.size()) * 1e-3, pct(0.9) * 1e-3, pct(0.99) * 1e-3, pct(0.999) * 1e-3,
                  v.back() * 1e-3);
      std::printf("step_times median_ns_per_particle_step=%.4f stalls(>2x median)=%zu stall_excess_fraction=%.4f "
                  "ns_per_particle_step_without_stall_excess=%.4f\n",
                  med / n_disks, stalls, excess / sum, (sum - excess) / (static_cast<double>(v.size()) * n_disks));
    }
    {
      const double passes = static_cast<double>(counts_after.passes - counts_before.passes);
      std::printf("shares=%d", sim.force_shares());
      for (std::size_t t = 0; t < counts_after.shares.size(); ++t)
        std::printf(" thread%zu_shares_per_pass=%.3f thread%zu_disk_fraction=%.4f", t,
                    static_cast<double>(counts_after.shares[t] - counts_before.shares[t]) / std::max(1.0, passes), t,
                    static_cast<double>(counts_after.disks[t] - counts_before.disks[t]) /
                        std::max(1.0, passes * static_cast<double>(sim.size())));
      std::printf(" moved_shares_per_pass=%.4f (share_counts over %.0f force passes)\n",
                  static_cast<double>(counts_after.moved - counts_before.moved) / std::max(1.0, passes), passes);
      std::printf("partition=%s", to_string(sim.force_partition()));
      if (sim.force_partition() == ForcePartition::two_ranges) {
        const auto [e0, e1] = sim.two_range_border_entries();
        const auto [l0, l1] = sim.two_range_foreign_lines();
        const auto [d0, d1] = sim.two_range_drop_rows();
        std::printf(" border_disk=%zu border_fraction=%.4f border_entries=%zu/%zu foreign_lines=%zu/%zu drop_rows=%zu/%zu"
                    " balancing=%d rebalances=%lld integrated_ahead_steps=%lld",
                    sim.two_range_border(), static_cast<double>(sim.two_range_border()) / static_cast<double>(sim.size()),
                    e0, e1, l0, l1, d0, d1, sim.two_range_balancing() ? 1 : 0, static_cast<long long>(sim.two_range_rebalances()),
                    static_cast<long long>(sim.steps_integrated_ahead()));
      }
      std::printf("\n");
      std::printf("state_checksum=%016llx\n", static_cast<unsigned long long>(state_checksum(sim)));
    }
    std::printf("kernel=%s isa=%s\n", to_string(sim.effective_force_kernel()), to_string(sim.kernel_isa()));
    std::printf("threads=%d steps=%lld particles=%zu wall_s=%.4f cpu_s=%.4f\n", threads, steps, sim.size(), ns * 1e-9, c1 - c0);
    std::printf("cpu_ns_per_particle_step=%.4f\n", (c1 - c0) * 1e9 / ps);
    if (profile) {
      const auto& ph = sim.phase_times();
      if (threads == 1) {
        std::printf("profile_ns_per_particle_step integrate=%.3f rebuild=%.3f forces=%.3f (rebuilds %lld)\n",
                    ph.integrate * 1e9 / ps, ph.rebuild * 1e9 / ps, ph.forces * 1e9 / ps,
                    static_cast<long long>(sim.rebuilds()));
      } else {
        // per thread: busy = integrate + forces; the rest of the region is waiting at the
        // barrier / join (imbalance) and the fork/join cost
        double busy_max = 0;
        std::printf("profile_ns_per_particle_step region=%.3f serial=%.3f rebuild=%.3f (rebuilds %lld)\n",
                    ph.region * 1e9 / ps, ph.serial * 1e9 / ps, ph.rebuild * 1e9 / ps,
                    static_cast<long long>(sim.rebuilds()));
        for (std::size_t t = 0; t < ph.thread_integrate.size(); ++t) {
          const double busy = ph.thread_integrate[t] + ph.thread_forces[t];
          busy_max = std::max(busy_max, busy);
          const double wait = t < ph.thread_wait.size() ? ph.thread_wait[t] : 0.0;
          std::printf("profile_thread %zu integrate=%.3f forces=%.3f busy=%.3f mid_barrier_wait=%.3f\n", t,
                      ph.thread_integrate[t] * 1e9 / ps, ph.thread_forces[t] * 1e9 / ps, busy * 1e9 / ps,
                      wait * 1e9 / ps);
        }
        for (const auto& sh : sim.thread_shares())
          std::printf("partition first_disk=%zu disks=%zu entries=%zu foreign_disks=%zu foreign_entries=%zu buffer_span=%zu\n",
                      sh.first_disk, sh.disks, sh.entries, sh.foreign_disks, sh.foreign_entries, sh.buffer_span);
        std::printf("profile_region_overhead=%.3f (region minus the busiest thread: waits, fork/join, rebuilds)\n",
                    (ph.region - busy_max) * 1e9 / ps);
        print_share_profile(ph, static_cast<double>(steps));
      }
    }
    std::printf("ns_per_particle_step=%.4f\n", ns / (static_cast<double>(steps) * static_cast<double>(sim.size())));
    return 0;
  } catch (const InputError& e) {
    // (as microplast-dem: a bad packing file or option is an input error, exit code 2)
    std::cerr << "microplast-dem-bench: input error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "microplast-dem-bench: error: " << e.what() << "\n";
    return 1;
  }
}
