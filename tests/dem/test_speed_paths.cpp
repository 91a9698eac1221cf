// The speed paths of the DEM compute the same physics as the reference:
//  - linear_contact_force_select() (branch-free, for the vectorised loop) returns the same
//    forces and history as linear_contact_force() for sticking, sliding (both signs),
//    capped-dashpot, separating and grazing contacts: expected bit-identical (same
//    operations in the same order), asserted with EXPECT_EQ on every double.
//  - The vectorised force pass (compact structure-of-arrays contact list) and the scalar
//    pass give the same forces, torques, contact histories and positions on a dense
//    150-disk specimen sheared so that contacts slide (friction lowered to 0.1: sliding
//    fraction > 2 % is asserted), for walls/periodic, implicit absolute dashpots (the
//    paper's) and explicit mass-proportional ones (the benchmark's), 1 and 2 threads.
//    Expected bit-identical; asserted to 1e-12 relative (of the mean contact force, of the
//    mean |torque|, of the disk radius) after 200 steps (walls; 30 periodic), where any
//    difference in rounding would have grown by many orders.
//  - Runtime instruction-set dispatch (KernelIsa): every kernel copy this CPU runs
//    (x86-64-v3 = AVX2, x86-64-v4 = AVX-512), with the scalar and the vectorised pass,
//    gives the same state as the generic SSE2 scalar pass on the same thread count, bit for
//    bit (EXPECT_EQ on every position, velocity, force, torque, spring, sliding flag and
//    Love-Weber component): the copies are compiled with -ffp-contract=off (no FMA) and the
//    vector loops have no floating-point sum reduction (the integration's max reduction is
//    exact), so no rounding may differ. Same sheared specimens as above, walls/periodic,
//    both dashpot schemes, 1 and 2 threads.
//  - MICROPLAST_DEM_ISA=generic forces the generic path; an unknown value is refused with
//    an InputError naming the variable.
//  - Threads (session 5: the DEM's own thread team, column stripes, wall forces per thread):
//    2 and 3 threads against 1 with a rebuild every few steps, 1e-12 relative on forces,
//    springs, positions, Love-Weber and wall stresses (not `==`: the threads' partial sums
//    are added in another order than one thread's); the profiling schedules (threads' shares
//    one at a time, or all on one thread) against the concurrent step, `==` (same
//    arithmetic, same order); a copied 2-thread Simulation (its own team) against the
//    original, `==`.
//  - Session 6: the buffers' runs cover every foreign partner and little else; pinning the
//    team to CPUs and the spin length change no number (`==`), bad values are refused.
//  - Session 7 (force shares claimed at run time): with the same number of shares S, 1, 2
//    and 3 threads give the same state to the last bit (`==`, state_differences == 0): the
//    results depend on S only, never on which thread ran a share; each share is computed
//    exactly once per force pass (share counts: S shares and n disks per pass, summed over
//    the threads); a checkpoint of a 16-share run resumes bit-identically with its S. Against
//    the single-range 1-thread pass (S = 1) the shares reorder sums (buffers added after the
//    own contacts, Love-Weber and wall sums per share): 1e-12 relative, in
//    TwoThreadsWithFrequentRebuildsEqualOneThread.
//  - Session 13: the simulation's arrays (LineVector) start on a 64-byte line and keep
//    CacheLineAllocator::kGuardBytes (4096) unused bytes on both sides, so that two arrays'
//    elements are at least 2 x 4096 bytes apart (a prefetcher streaming off the end of one
//    array, on the other thread's core, does not reach the next array's first lines);
//    asserted on the addresses of two live allocations, and the guard bytes are written
//    (AddressSanitizer reports it if they are not part of the allocation). On 2 threads the
//    force arrays also keep a 4 KiB gap between the two threads' home ranges, and thread 0
//    integrates its range from the top, each share from its last disk down: layout and
//    order only, so SharesGiveTheSameStateOnOneTwoAndThreeThreadsBitForBit (2 threads with
//    the gap against 1 and 3 without) and CheckpointOfASharedRunResumesBitIdentically (a
//    2-thread checkpoint, whose disk forces are saved in disk order and re-laid on load)
//    hold it to the bit.
//  - Session 18 (the two-range partition, the default on 2 threads): two contiguous ranges
//    of disks, the border contacts computed by both sides, no buffers. 2 threads give the
//    1-thread single-range trajectory to the bit (`==` on every position, velocity, force,
//    torque, spring, sliding flag and wall stress; the Love-Weber sums, folded over chunks of
//    rows, to 1e-12 relative); no number, the sums included, depends on the border (`==`
//    for three borders, on 1 and 2 threads, and a border moved during the run); a checkpoint
//    resumes bit-identically; a held worker leaves its range to the other thread. The tests
//    that are about the share machinery ask for 16 shares on 2 threads.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <sched.h>
#include <unistd.h>

#include "microplast/dem/contact_law.hpp"
#include "microplast/dem/scenario.hpp"
#include "microplast/dem/simulation.hpp"
#include "microplast/support/error.hpp"

using namespace microplast;
using namespace microplast::dem;
using nlohmann::json;
namespace fs = std::filesystem;

TEST(DemSpeedPaths, SelectKernelEqualsBranchyKernelBitForBit) {
  const ContactParams p;  // k_n 9e9, k_s 3e8, tan 16 deg
  const double dt = 4.9e-7, eta_n = 7.9e4, eta_s = 1.4e4;
  int slid = 0, stuck = 0, capped = 0, cases = 0;
  for (const double overlap : {-1e-6, 0.0, 1e-9, 1e-7, 3e-6})
    for (const double closing : {-0.2, -1e-3, 0.0, 1e-3, 0.2})
      for (const double vt : {-0.5, -1e-3, 0.0, 2e-4, 0.5})
        for (const double s0 : {-300.0, -1.0, 0.0, 5.0, 300.0}) {
          ContactHistory h1{s0, 7u, 0u}, h2{s0, 7u, 0u};
          const ContactForce a = linear_contact_force(overlap, closing, vt, eta_n, eta_s, p, dt, h1);
          const ContactForce b = linear_contact_force_select(overlap, closing, vt, eta_n, eta_s, p, dt, h2);
          EXPECT_EQ(a.f_n, b.f_n);
          EXPECT_EQ(a.f_t, b.f_t);
          EXPECT_EQ(h1.tangential_spring, h2.tangential_spring);
          EXPECT_EQ(h1.sliding, h2.sliding);
          EXPECT_EQ(h1.touching, h2.touching);
          slid += h1.sliding;
          stuck += a.f_n > 0 && !h1.sliding;
          capped += a.f_n > 0 && !h1.sliding && std::fabs(a.f_t) == p.friction * a.f_n;
          ++cases;
        }
  // the grid covers every branch of the law
  EXPECT_GT(slid, 50);
  EXPECT_GT(stuck, 50);
  EXPECT_GT(capped, 0);
  EXPECT_EQ(cases, 625);
}

namespace {
// 150 disks held at 20 kPa by the servo (as the scenario tests), once.
struct Held {
  std::vector<double> x, y, r;
  Box box;
};
const Held& held() {
  static Held h;
  if (h.x.empty()) {
    // unique per process: ctest runs tests in parallel, the sanitizer and Release suites too
    const fs::path out = fs::temp_directory_path() / ("microplast_dem_test_speed_paths_" + std::to_string(::getpid()));
    fs::remove_all(out);
    fs::create_directories(out);
    json j;
    j["name"] = "t";
    j["specimen"] = {{"n_particles", 150}, {"seed", 4}};
    j["output"] = {{"directory", out.string()}, {"vtu", false}, {"figures", false}, {"progress", false}};
    j["numerics"] = {{"checkpoint_interval", 20000}};
    j["stages"] = json::array();
    j["stages"].push_back({{"type", "isotropic"}, {"name", "prep"}, {"p", 20e3}, {"max_inertial_number", 2e-2},
                           {"unbalanced_tolerance", 1e-3}, {"stress_tolerance", 0.005}, {"output_interval", 1000}});
    Runner run(parse_scenario(j, "speed_paths.json"));
    EXPECT_TRUE(run.run(false));
    for (const auto& q : run.simulation().particles()) {
      h.x.push_back(q.x);
      h.y.push_back(q.y);
      h.r.push_back(q.r);
    }
    h.box = run.simulation().box();
    fs::remove_all(out);
  }
  return h;
}

// The material of the sheared specimens: the paper's implicit absolute dashpots, or the
// benchmark's explicit mass-proportional ones at 0.3 x Table 1; friction lowered to 0.1 (more
// sliding contacts).
Material sheared_material(bool paper_dashpots) {
  Material mat;
  if (!paper_dashpots) {
    mat.scheme = DampingScheme::explicit_;
    mat.reference = DampingReference::mass_proportional;
    mat.damping_scale = 0.3;
  }
  mat.contact.friction = 0.1;
  return mat;
}

Simulation sheared(ForceKernel kernel, Boundary boundary, bool paper_dashpots, int threads, int steps,
                   double skin = 0.00075, KernelIsa isa = KernelIsa::generic,
                   Simulation::ShareSchedule schedule = Simulation::ShareSchedule::concurrent, int shares = 0,
                   Simulation::ShareAssignment assignment = Simulation::ShareAssignment::claimed) {
  const Held& h = held();
  const Material mat = sheared_material(paper_dashpots);
  Simulation sim;
  sim.set_force_shares(shares);
  // the level from the start (init() computes the first forces with default_kernel_isa())
  const char* old = std::getenv("MICROPLAST_DEM_ISA");
  const std::string saved = old ? old : "";
  setenv("MICROPLAST_DEM_ISA", to_string(isa), 1);
  sim.init(h.x, h.y, h.r, h.box, boundary, mat, 0.1 * critical_time_step(mat, 0.0025), skin, threads);
  if (old) setenv("MICROPLAST_DEM_ISA", saved.c_str(), 1);
  else unsetenv("MICROPLAST_DEM_ISA");
  EXPECT_EQ(sim.kernel_isa(), isa);
  sim.set_force_kernel(kernel);
  sim.set_box_rates(0.5 * h.box.lx(), -0.5 * h.box.ly());  // fast biaxial shear: sliding
  sim.set_share_assignment(assignment);
  if (schedule != Simulation::ShareSchedule::concurrent) {  // the profiling-only schedules
    sim.set_profiling(true);
    sim.set_share_schedule(schedule);
  }
  sim.step(steps, true);
  return sim;
}
}  // namespace

TEST(DemSpeedPaths, VectorisedForcePassEqualsScalarPass) {
  for (const Boundary b : {Boundary::walls, Boundary::periodic})
    for (const bool paper : {true, false})
      for (const int threads : {1, 2}) {
        const int steps = b == Boundary::walls ? 200 : 30;
        const Simulation ref = sheared(ForceKernel::scalar, b, paper, 1, steps);
        const Simulation vec = sheared(ForceKernel::vectorised, b, paper, threads, steps);
        SCOPED_TRACE(std::string(to_string(b)) + (paper ? " implicit absolute" : " explicit mass-proportional") +
                     ", vectorised on " + std::to_string(threads) + " thread(s)");
        ASSERT_GT(ref.measures().contacts, 100);
        EXPECT_GT(ref.measures().sliding, ref.measures().contacts / 50);  // > 2 % sliding
        EXPECT_EQ(ref.measures().contacts, vec.measures().contacts);
        EXPECT_EQ(ref.measures().sliding, vec.measures().sliding);
        const auto f1 = ref.particle_forces(), f2 = vec.particle_forces();
        const auto p1 = ref.particles(), p2 = vec.particles();
        const auto h1 = ref.pair_histories(), h2 = vec.pair_histories();
        ASSERT_EQ(f1.size(), f2.size());
        ASSERT_EQ(h1.size(), h2.size());
        const double fmean = ref.measures().mean_contact_force;
        double tmean = 0;
        for (const auto& f : f1) tmean += std::fabs(f.torque) / static_cast<double>(f1.size());
        ASSERT_GT(fmean, 0);
        ASSERT_GT(tmean, 0);
        double df = 0, dtq = 0, dx = 0, ds = 0;
        for (std::size_t k = 0; k < f1.size(); ++k) {
          df = std::max({df, std::fabs(f1[k].fx - f2[k].fx), std::fabs(f1[k].fy - f2[k].fy)});
          dtq = std::max(dtq, std::fabs(f1[k].torque - f2[k].torque));
          dx = std::max({dx, std::fabs(p1[k].x - p2[k].x), std::fabs(p1[k].y - p2[k].y)});
        }
        int sliding_pairs = 0;
        for (std::size_t k = 0; k < h1.size(); ++k) {
          ASSERT_EQ(h1[k].id_i, h2[k].id_i);
          ASSERT_EQ(h1[k].id_j, h2[k].id_j);
          EXPECT_EQ(h1[k].h.sliding, h2[k].h.sliding);
          ds = std::max(ds, std::fabs(h1[k].h.tangential_spring - h2[k].h.tangential_spring));
          sliding_pairs += h1[k].h.sliding;
        }
        std::cout << to_string(b) << (paper ? " implicit" : " explicit") << " threads " << threads << ": contacts "
                  << h1.size() << " (" << sliding_pairs << " sliding), max |dF|/f " << df / fmean << ", |dT|/T "
                  << dtq / tmean << ", |dS|/f " << ds / fmean << ", |dx|/r " << dx / 0.0025 << "\n";
        EXPECT_GT(sliding_pairs, 0);
        EXPECT_LE(df, 1e-12 * fmean);
        EXPECT_LE(dtq, 1e-12 * tmean);
        EXPECT_LE(ds, 1e-12 * fmean);
        EXPECT_LE(dx, 1e-12 * 0.0025);
        const double p = std::fabs(ref.measures().lw_xx) + std::fabs(ref.measures().lw_yy);
        EXPECT_NEAR(vec.measures().lw_xx, ref.measures().lw_xx, 1e-12 * p);
        EXPECT_NEAR(vec.measures().lw_yy, ref.measures().lw_yy, 1e-12 * p);
      }
}

// The neighbour list rebuilt inside the thread team's step on 2 and 3 threads (a skin of
// 2e-7 m makes a rebuild due every few steps: 32 in 200 steps with walls): the same forces,
// springs, positions, Love-Weber and wall stresses as one thread to 1e-12 relative
// (expected: rounding of the shares' summation order only - the 16 default shares own
// stripes of cells in another cell order, column by column once the sheared box is wider
// than tall, their buffers are added after the own contacts, and in walls mode each share
// adds the wall forces of its own disks). Also 1 thread with 16 shares (`threads` 1 below):
// the same reordering without any concurrency.
TEST(DemSpeedPaths, TwoThreadsWithFrequentRebuildsEqualOneThread) {
  for (const Boundary b : {Boundary::walls, Boundary::periodic})
    for (const int threads : {1, 2, 3}) {
      const int steps = b == Boundary::walls ? 200 : 30;
      const Simulation one = sheared(ForceKernel::scalar, b, true, 1, steps, 2e-7);
      // (the share partition: on 2 threads asked for, the default there being two ranges)
      const Simulation two = sheared(ForceKernel::scalar, b, true, threads, steps, 2e-7, KernelIsa::generic,
                                     Simulation::ShareSchedule::concurrent, threads == 3 ? 0 : kDefaultForceShares);
      ASSERT_EQ(one.force_shares(), 1);
      ASSERT_EQ(two.force_shares(), kDefaultForceShares);
      SCOPED_TRACE(std::string(to_string(b)) + ", " + std::to_string(threads) + " threads");
      EXPECT_GT(one.rebuilds(), 2);  // measured 32 (walls, 200 steps) and 3 (periodic, 30 steps)
      EXPECT_EQ(one.rebuilds(), two.rebuilds());
      EXPECT_FALSE(one.column_stripes());
      if (b == Boundary::walls) {
        EXPECT_TRUE(two.column_stripes());  // the box is wider than tall by then
      }
      const auto f1 = one.particle_forces(), f2 = two.particle_forces();
      const auto p1 = one.particles(), p2 = two.particles();
      const auto h1 = one.pair_histories(), h2 = two.pair_histories();
      ASSERT_EQ(h1.size(), h2.size());
      const double fmean = one.measures().mean_contact_force;
      ASSERT_GT(fmean, 0);
      double df = 0, dx = 0, ds = 0;
      for (std::size_t k = 0; k < f1.size(); ++k) {
        df = std::max({df, std::fabs(f1[k].fx - f2[k].fx), std::fabs(f1[k].fy - f2[k].fy)});
        dx = std::max({dx, std::fabs(p1[k].x - p2[k].x), std::fabs(p1[k].y - p2[k].y)});
      }
      for (std::size_t k = 0; k < h1.size(); ++k) {
        ASSERT_EQ(h1[k].id_i, h2[k].id_i);
        ASSERT_EQ(h1[k].id_j, h2[k].id_j);
        ds = std::max(ds, std::fabs(h1[k].h.tangential_spring - h2[k].h.tangential_spring));
      }
      const Measures& m1 = one.measures();
      const Measures& m2 = two.measures();
      const double p = std::fabs(m1.lw_xx) + std::fabs(m1.lw_yy);
      const double dlw = std::max({std::fabs(m1.lw_xx - m2.lw_xx), std::fabs(m1.lw_yy - m2.lw_yy),
                                   std::fabs(m1.lw_xy - m2.lw_xy)});
      const double dwall = std::max(std::fabs(m1.wall_sigma_xx - m2.wall_sigma_xx),
                                    std::fabs(m1.wall_sigma_yy - m2.wall_sigma_yy));
      std::cout << to_string(b) << " " << threads << " threads: rebuilds " << one.rebuilds() << ", max |dF|/f "
                << df / fmean << ", |dS|/f " << ds / fmean << ", |dx|/r " << dx / 0.0025 << ", |dLW|/p " << dlw / p
                << ", |d wall|/p " << dwall / p << "\n";
      EXPECT_LE(df, 1e-12 * fmean);
      EXPECT_LE(ds, 1e-12 * fmean);
      EXPECT_LE(dx, 1e-12 * 0.0025);
      EXPECT_LE(dlw, 1e-12 * p);
      EXPECT_LE(dwall, 1e-12 * p);
      EXPECT_EQ(m1.contacts, m2.contacts);
      if (b == Boundary::walls) {
        ASSERT_GT(m1.wall_sigma_xx, 0);
        for (int w = 0; w < 4; ++w) EXPECT_EQ(m1.wall_contacts[w], m2.wall_contacts[w]);
      }
    }
}

namespace {
// Number of doubles/flags of the trajectory that differ (positions, velocities, spins,
// forces, torques, springs, sliding flags; the wall stresses): state_differences without
// the Love-Weber and diagnostic sums.
std::size_t trajectory_differences(const Simulation& a, const Simulation& b) {
  std::size_t diff = 0;
  auto cmp = [&](double u, double v) { diff += u == v ? 0u : 1u; };
  const auto pa = a.particles(), pb = b.particles();
  const auto fa = a.particle_forces(), fb = b.particle_forces();
  const auto ha = a.pair_histories(), hb = b.pair_histories();
  if (pa.size() != pb.size() || ha.size() != hb.size()) return 1u << 30;
  for (std::size_t k = 0; k < pa.size(); ++k) {
    cmp(pa[k].x, pb[k].x); cmp(pa[k].y, pb[k].y);
    cmp(pa[k].vx, pb[k].vx); cmp(pa[k].vy, pb[k].vy); cmp(pa[k].omega, pb[k].omega);
    cmp(fa[k].fx, fb[k].fx); cmp(fa[k].fy, fb[k].fy); cmp(fa[k].torque, fb[k].torque);
  }
  for (std::size_t k = 0; k < ha.size(); ++k) {
    diff += (ha[k].id_i == hb[k].id_i && ha[k].id_j == hb[k].id_j) ? 0u : 1u;
    cmp(ha[k].h.tangential_spring, hb[k].h.tangential_spring);
    diff += ha[k].h.sliding == hb[k].h.sliding ? 0u : 1u;
  }
  cmp(a.measures().wall_sigma_xx, b.measures().wall_sigma_xx);
  cmp(a.measures().wall_sigma_yy, b.measures().wall_sigma_yy);
  for (int w = 0; w < 4; ++w) diff += a.measures().wall_contacts[w] == b.measures().wall_contacts[w] ? 0u : 1u;
  diff += a.measures().contacts == b.measures().contacts ? 0u : 1u;
  diff += a.measures().sliding == b.measures().sliding ? 0u : 1u;
  return diff;
}

// Number of doubles/flags that differ between two states (0 = bit-identical up to the sign
// of zero, which EXPECT_EQ-style == comparison does not distinguish and physics ignores):
// the trajectory and the Love-Weber, contact-force and energy sums.
std::size_t state_differences(const Simulation& a, const Simulation& b) {
  std::size_t diff = trajectory_differences(a, b);
  if (diff >= (1u << 30)) return diff;
  auto cmp = [&](double u, double v) { diff += u == v ? 0u : 1u; };
  const Measures& ma = a.measures();
  const Measures& mb = b.measures();
  cmp(ma.lw_xx, mb.lw_xx); cmp(ma.lw_yy, mb.lw_yy); cmp(ma.lw_xy, mb.lw_xy);
  cmp(ma.mean_contact_force, mb.mean_contact_force); cmp(ma.elastic_energy, mb.elastic_energy);
  cmp(ma.kinetic_energy, mb.kinetic_energy);
  return diff;
}
}  // namespace

TEST(DemSpeedPaths, EveryDispatchedKernelCopyEqualsGenericScalarBitForBit) {
  std::vector<KernelIsa> levels;
  for (const KernelIsa isa : {KernelIsa::x86_64_v3, KernelIsa::x86_64_v4})
    if (kernel_isa_supported(isa)) levels.push_back(isa);
  if (levels.empty()) GTEST_SKIP() << "this CPU or build has no kernel copy besides generic";
  int compared = 0;
  for (const Boundary b : {Boundary::walls, Boundary::periodic})
    for (const bool paper : {true, false})
      for (const int threads : {1, 2}) {
        const int steps = b == Boundary::walls ? 200 : 30;
        const Simulation ref = sheared(ForceKernel::scalar, b, paper, threads, steps, 0.00075, KernelIsa::generic);
        ASSERT_EQ(ref.kernel_isa(), KernelIsa::generic);
        ASSERT_GT(ref.measures().contacts, 100);
        EXPECT_GT(ref.measures().sliding, ref.measures().contacts / 50);  // > 2 % sliding
        for (const KernelIsa isa : levels)
          for (const ForceKernel kernel : {ForceKernel::scalar, ForceKernel::vectorised}) {
            const Simulation got = sheared(kernel, b, paper, threads, steps, 0.00075, isa);
            ASSERT_EQ(got.kernel_isa(), isa);
            SCOPED_TRACE(std::string(to_string(b)) + (paper ? " implicit absolute" : " explicit mass-proportional") +
                         ", " + to_string(isa) + (kernel == ForceKernel::vectorised ? " vectorised" : " scalar") +
                         " on " + std::to_string(threads) + " thread(s)");
            EXPECT_EQ(state_differences(ref, got), 0u);
            ++compared;
          }
      }
  EXPECT_EQ(compared, 8 * 2 * static_cast<int>(levels.size()));
}

TEST(DemSpeedPaths, EnvironmentVariableSelectsTheKernelLevel) {
  const char* old = std::getenv("MICROPLAST_DEM_ISA");
  const std::string saved = old ? old : "";
  setenv("MICROPLAST_DEM_ISA", "generic", 1);
  EXPECT_EQ(default_kernel_isa(), KernelIsa::generic);
  const Simulation forced = sheared(ForceKernel::scalar, Boundary::periodic, true, 1, 1);
  EXPECT_EQ(forced.kernel_isa(), KernelIsa::generic);
  setenv("MICROPLAST_DEM_ISA", "auto", 1);
  EXPECT_EQ(default_kernel_isa(), best_kernel_isa());
  setenv("MICROPLAST_DEM_ISA", "avx9", 1);
  try {
    (void)default_kernel_isa();
    ADD_FAILURE() << "MICROPLAST_DEM_ISA=avx9 was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "MICROPLAST_DEM_ISA");
    EXPECT_NE(std::string(e.what()).find("generic, x86-64-v3, x86-64-v4"), std::string::npos) << e.what();
  }
  if (old) setenv("MICROPLAST_DEM_ISA", saved.c_str(), 1);
  else unsetenv("MICROPLAST_DEM_ISA");
}

// The profiling schedules of microplast-dem-bench --schedule (docs/dem_speed.md) run the same
// arithmetic as the threads' concurrent step: the threads' shares one at a time in the
// region (alternating) or all on the calling thread (one_thread), with the same partition,
// buffers and order of additions. Expected bit-identical: state_differences == 0 with `==`
// on every position, velocity, force, torque, spring, flag and stress, on 2 and 3 threads
// (3: the team's barrier with more than one waiter), walls and periodic, both dashpot
// schemes, a frequent-rebuild skin included (rebuilds inside the step).
TEST(DemSpeedPaths, ProfilingSchedulesEqualTheConcurrentStepBitForBit) {
  int compared = 0;
  for (const Boundary b : {Boundary::walls, Boundary::periodic})
    for (const bool paper : {true, false})
      for (const int threads : {2, 3})
        for (const double skin : {0.00075, 2e-7}) {
          const int steps = b == Boundary::walls ? 120 : 30;
          const Simulation ref = sheared(ForceKernel::automatic, b, paper, threads, steps, skin, best_kernel_isa(),
                                         Simulation::ShareSchedule::concurrent, kDefaultForceShares);
          ASSERT_GT(ref.measures().contacts, 100);
          for (const auto schedule : {Simulation::ShareSchedule::alternating, Simulation::ShareSchedule::one_thread}) {
            const Simulation got = sheared(ForceKernel::automatic, b, paper, threads, steps, skin, best_kernel_isa(),
                                           schedule, kDefaultForceShares);
            SCOPED_TRACE(std::string(to_string(b)) + (paper ? " implicit" : " explicit") + ", " +
                         std::to_string(threads) + " threads, skin " + std::to_string(skin) +
                         (schedule == Simulation::ShareSchedule::one_thread ? ", one_thread" : ", alternating"));
            EXPECT_EQ(got.rebuilds(), ref.rebuilds());
            EXPECT_EQ(state_differences(ref, got), 0u);
            ++compared;
          }
        }
  EXPECT_EQ(compared, 32);
}

// A copy of a Simulation on 2 threads starts its own thread team: the copy and the
// original, stepped on, stay the same to the last bit (state_differences == 0), and
// destroying either leaves the other working.
TEST(DemSpeedPaths, CopiedTwoThreadSimulationRunsItsOwnTeam) {
  Simulation a = sheared(ForceKernel::automatic, Boundary::periodic, false, 2, 10, 0.00075, best_kernel_isa());
  Simulation b = a;
  a.step(20, true);
  b.step(20, true);
  EXPECT_EQ(state_differences(a, b), 0u);
  {
    Simulation c = b;
    c.step(5);
  }
  b.step(5, true);
  a.step(5, true);
  EXPECT_EQ(state_differences(a, b), 0u);
  EXPECT_EQ(a.steps_done(), 35);  // 10 + 20 + 5
}

// Session 6: the owners add only the runs of the other threads' buffers that hold their
// contacts' partners (fill_scratch_ranges). Before, each buffer had two spans (min..max
// below and above the thread's own disks); with column stripes the span below covered the
// first cell column (periodic wrap) and the lower cells of the column cut by the split, so
// the owner read and cleared almost its whole share every step (bench packing: 2724 disks
// for 57 partners; now 113). Specimen: a periodic box twice as wide as tall (column
// stripes), 60 x 30 touching disks on a jittered square lattice, 2 and 3 threads.
// Expected: buffer_span >= foreign_disks (every partner covered; the 2- and 3-thread tests
// above fail if one is not: forces would be lost) and buffer_span <= 3 x foreign_disks
// (runs closer than 8 disks merged); with the old spans the last share's buffer covered
// most of share 0 (> 10 x its partners), which the second bound rejects.
namespace {
// nx x ny touching disks (radius r0 +-1 %) on a square lattice of spacing a, positions
// jittered by +-2.5 % of a (a deterministic linear congruential sequence from `seed`), in
// the periodic box [0, nx a] x [0, ny a]
struct Lattice {
  std::vector<double> x, y, r;
  Box box;
};
Lattice jittered_lattice(int nx, int ny, double a, double r0, std::uint32_t seed) {
  Lattice l;
  auto jitter = [&] {  // deterministic, +-0.5
    seed = seed * 1664525u + 1013904223u;
    return static_cast<double>(seed >> 8) / static_cast<double>(1u << 24) - 0.5;
  };
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < ny; ++j) {
      l.x.push_back((i + 0.5) * a + 0.05 * a * jitter());
      l.y.push_back((j + 0.5) * a + 0.05 * a * jitter());
      l.r.push_back(r0 * (1.0 + 0.02 * jitter()));
    }
  l.box = Box{0, nx * a, 0, ny * a};
  return l;
}
}  // namespace

// Session 14: the force pass runs over the list entries block by block
// (Simulation::kContactBlockEntries at a time, the compact contact list in one block per
// thread). Expected: the first force pass of a jittered lattice at rest - every contact a
// linear spring k_n * overlap along the line of centres, no dashpot (no velocity) and no
// tangential force (no history) - equals a pairwise sum over all disk pairs (minimum image)
// with the same number of contacts and none sliding, on 1 thread (one range of 32 blocks)
// and with 16 shares of 2 blocks each (simulations set up for 2 and 3 threads). This is
// init()'s force pass, which runs on the calling thread in thread 0's block (and on the
// diagnostic path); the threads' own blocks in concurrent steps are covered by the
// bit-identity tests on 2 and 3 threads (SharesGiveTheSameStateOnOneTwoAndThreeThreadsBitForBit)
// and ThreadSanitizer. Tolerance 1e-11 of the mean contact
// force: the order of the additions differs, and the overlap r_i + r_j - d is a difference
// of branch lengths taken from coordinates ~50 times larger (measured 1.7e-12). The
// Love-Weber stress (sum of branch x force over the cell area, summed on across the
// blocks) to 1e-12 of its size.
TEST(DemSpeedPaths, ForcePassOverManyBlocksEqualsAPairwiseSum) {
  const double r0 = 0.00098;
  const Lattice l = jittered_lattice(90, 45, 0.0019, r0, 777);  // (spacing below 2 r0: most neighbours touch)
  const auto& [x, y, r, box] = l;
  const std::size_t n = x.size();
  Material mat;
  const double lx = box.lx(), ly = box.ly();
  std::vector<double> fx(n, 0.0), fy(n, 0.0);
  std::int64_t pairs = 0;
  double fsum = 0, sxx = 0, syy = 0, sxy = 0;
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j) {
      double dx = x[j] - x[i], dy = y[j] - y[i];
      dx -= lx * std::round(dx / lx);
      dy -= ly * std::round(dy / ly);
      const double d = std::sqrt(dx * dx + dy * dy), overlap = r[i] + r[j] - d;
      if (overlap <= 0) continue;
      const double f = mat.contact.k_n * overlap, ux = dx / d, uy = dy / d;
      fx[i] -= f * ux;
      fy[i] -= f * uy;
      fx[j] += f * ux;
      fy[j] += f * uy;
      sxx += dx * f * ux;
      syy += dy * f * uy;
      sxy += 0.5 * (dx * f * uy + dy * f * ux);
      ++pairs;
      fsum += f;
    }
  ASSERT_GT(pairs, 7000);
  const double fmean = fsum / static_cast<double>(pairs);
  for (const int threads : {1, 2, 3}) {
    SCOPED_TRACE(std::to_string(threads) + " thread(s)");
    Simulation sim;
    sim.init(x, y, r, box, Boundary::periodic, mat, 0.1 * critical_time_step(mat, 0.9 * r0), 0.15 * r0, threads);
    // more than one block per range: one range on 1 thread, 16 shares on 2 and 3
    const std::size_t ranges = threads == 1 ? 1 : static_cast<std::size_t>(sim.force_shares());
    EXPECT_GT(sim.neighbour_entries() / ranges, Simulation::kContactBlockEntries);
    EXPECT_EQ(sim.measures().contacts, pairs);
    EXPECT_EQ(sim.measures().sliding, 0);
    const auto f = sim.particle_forces();  // (id order = packing order)
    ASSERT_EQ(f.size(), n);
    double df = 0;
    for (std::size_t i = 0; i < n; ++i) df = std::max({df, std::fabs(f[i].fx - fx[i]), std::fabs(f[i].fy - fy[i])});
    std::cout << threads << " thread(s): " << sim.neighbour_entries() << " list entries in " << ranges
              << " range(s), " << pairs << " contacts, max |dF| / mean contact force " << df / fmean << "\n";
    EXPECT_LE(df, 1e-11 * fmean);
    const double area = lx * ly, size = (std::fabs(sxx) + std::fabs(syy)) / area;
    EXPECT_NEAR(sim.measures().lw_xx, sxx / area, 1e-12 * size);
    EXPECT_NEAR(sim.measures().lw_yy, syy / area, 1e-12 * size);
    EXPECT_NEAR(sim.measures().lw_xy, sxy / area, 1e-12 * size);
  }
}

TEST(DemSpeedPaths, BufferRunsCoverTheForeignPartnersAndLittleElse) {
  const double r0 = 0.00098;
  const Lattice l = jittered_lattice(60, 30, 0.002, r0, 12345);
  const auto& [x, y, r, box] = l;
  Material mat;
  for (const int threads : {2, 3}) {
    Simulation sim;
    sim.set_force_shares(kDefaultForceShares);  // (2 threads: the share partition asked for)
    sim.init(x, y, r, box, Boundary::periodic, mat, 0.1 * critical_time_step(mat, 0.9 * r0), 0.15 * r0, threads);
    sim.step(2);
    SCOPED_TRACE(std::to_string(threads) + " threads");
    EXPECT_TRUE(sim.column_stripes());
    const auto shares = sim.thread_shares();
    ASSERT_EQ(shares.size(), static_cast<std::size_t>(sim.force_shares()));
    std::size_t foreign = 0;
    for (const auto& sh : shares) {
      std::cout << threads << " threads, " << sim.force_shares() << " shares: share at " << sh.first_disk << ", " << sh.disks << " disks, foreign "
                << sh.foreign_disks << ", buffer span " << sh.buffer_span << "\n";
      EXPECT_GE(sh.buffer_span, sh.foreign_disks);
      EXPECT_LE(sh.buffer_span, 3 * sh.foreign_disks);
      foreign += sh.foreign_disks;
    }
    EXPECT_GT(foreign, 0u);
  }
}

namespace {
// sets an environment variable for the lifetime of the object, then restores it
struct ScopedEnv {
  std::string name, saved;
  bool had;
  ScopedEnv(const char* n, const char* value) : name(n), had(std::getenv(n) != nullptr) {
    if (had) saved = std::getenv(n);
    setenv(n, value, 1);
  }
  ~ScopedEnv() {
    if (had) setenv(name.c_str(), saved.c_str(), 1);
    else unsetenv(name.c_str());
  }
};
std::size_t cpus_in_mask() {
  cpu_set_t m;
  CPU_ZERO(&m);
  if (sched_getaffinity(0, sizeof m, &m) != 0) return 0;
  return static_cast<std::size_t>(CPU_COUNT(&m));
}
}  // namespace

// Session 6 team options (environment, read when a team starts): MICROPLAST_DEM_PIN=1 pins
// thread t to the t-th CPU of the affinity mask when the mask has >= threads CPUs (else the
// team runs unpinned), MICROPLAST_DEM_SPIN sets the pause rounds before a waiter sleeps.
// Neither may change a number: expected state_differences == 0 against the default team
// (periodic, explicit dashpots, 2 threads, 40 steps incl. rebuilds). The calling thread's
// affinity mask is restored when the last pinned team on it ends, in whatever order the
// teams of copied Simulations end (expected: 1 CPU while one lives, the count before after).
// With MICROPLAST_DEM_SPIN=0 every wait that is not already over sleeps at once: expected
// sleeps > 0 - at the latest when the idle worker waits for a step that does not come, so
// the count is polled for up to 5 s after the steps. (Since session 10 a worker the
// scheduler keeps off the CPU leaves its tasks to the calling thread, so on a loaded machine
// the 40 steps themselves may pass without any wait; until session 11 the initial force
// pass, a team task that the calling thread always waited for, hid this. Fresh-clone
// ./test.sh, 04:37: 0 sleeps right after the steps.) Bad values are refused with an
// InputError naming the variable.
TEST(DemSpeedPaths, PinnedAndSpinOptionsChangeNoNumber) {
  const std::size_t mask_before = cpus_in_mask();
  const Simulation ref = sheared(ForceKernel::automatic, Boundary::periodic, false, 2, 40, 2e-7, best_kernel_isa());
  EXPECT_FALSE(ref.threads_pinned());
  EXPECT_EQ(ref.team_spin_rounds(), 4096);  // 2 threads fit the machine (CI: 2 cores)
  {
    ScopedEnv pin("MICROPLAST_DEM_PIN", "1");
    const Simulation got = sheared(ForceKernel::automatic, Boundary::periodic, false, 2, 40, 2e-7, best_kernel_isa());
    EXPECT_EQ(got.threads_pinned(), mask_before >= 2);
    EXPECT_EQ(state_differences(ref, got), 0u);
    // a copy runs its own pinned team; the teams may end in any order, the last restores
    auto a = std::make_unique<Simulation>(got);
    a->step(2);
    auto b = std::make_unique<Simulation>(*a);
    b->step(2);
    if (mask_before >= 2) {
      EXPECT_EQ(cpus_in_mask(), 1u);  // the calling thread runs thread 0, pinned
    }
    a.reset();
    if (mask_before >= 2) {
      EXPECT_EQ(cpus_in_mask(), 1u);
    }
    b.reset();
  }
  EXPECT_EQ(cpus_in_mask(), mask_before);  // the pinned team restored the caller's mask
  {
    ScopedEnv spin("MICROPLAST_DEM_SPIN", "0");
    const Simulation got = sheared(ForceKernel::automatic, Boundary::periodic, false, 2, 40, 2e-7, best_kernel_isa());
    EXPECT_EQ(got.team_spin_rounds(), 0);
    for (int k = 0; k < 5000 && got.team_sleeps() == 0; ++k) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    EXPECT_GT(got.team_sleeps(), 0);
    EXPECT_EQ(state_differences(ref, got), 0u);
  }
  // (sheared() sets MICROPLAST_DEM_ISA around init() and cannot restore it when init throws)
  const ScopedEnv keep_isa("MICROPLAST_DEM_ISA", std::getenv("MICROPLAST_DEM_ISA") ? std::getenv("MICROPLAST_DEM_ISA") : "auto");
  for (const auto& [name, value] : {std::pair{"MICROPLAST_DEM_PIN", "yes"}, std::pair{"MICROPLAST_DEM_SPIN", "-1"},
                                    std::pair{"MICROPLAST_DEM_SPIN", "12x"}}) {
    ScopedEnv bad(name, value);
    try {
      (void)sheared(ForceKernel::automatic, Boundary::periodic, false, 2, 1, 2e-7, best_kernel_isa());
      ADD_FAILURE() << name << "=" << value << " was accepted";
    } catch (const InputError& e) {
      EXPECT_EQ(e.field(), name);
    }
  }
}

// Session 7: the threads claim the force shares at run time, so which thread computes a
// share changes from step to step and run to run; the results must not. Expected: with the
// same number of shares S (16 = the default on several threads, and 5), 1, 2 and 3 threads give the same state to the last bit
// (state_differences == 0 with `==` on every position, velocity, force, torque, spring,
// flag and stress), walls and periodic, both dashpot schemes, with a frequent-rebuild skin
// (rebuilds inside the step: the partition changes under the claims). Each share is
// computed exactly once per force pass: over the threads the share counts add up to S
// shares and n disks per pass (a share run twice would double its forces; one skipped
// would lose them - both also break the equality above).
TEST(DemSpeedPaths, SharesGiveTheSameStateOnOneTwoAndThreeThreadsBitForBit) {
  int compared = 0;
  for (const Boundary b : {Boundary::walls, Boundary::periodic})
    for (const bool paper : {true, false})
      for (const int shares : {kDefaultForceShares, 5}) {
        const int steps = b == Boundary::walls ? 120 : 30;
        const Simulation ref = sheared(ForceKernel::automatic, b, paper, 1, steps, 2e-7, best_kernel_isa(),
                                       Simulation::ShareSchedule::concurrent, shares);
        ASSERT_EQ(ref.force_shares(), shares);
        ASSERT_GT(ref.measures().contacts, 100);
        EXPECT_GT(ref.rebuilds(), 2);
        for (const int threads : {2, 3}) {
          const Simulation got = sheared(ForceKernel::automatic, b, paper, threads, steps, 2e-7, best_kernel_isa(),
                                         Simulation::ShareSchedule::concurrent, shares);
          SCOPED_TRACE(std::string(to_string(b)) + (paper ? " implicit" : " explicit") + ", " +
                       std::to_string(shares) + " shares, " + std::to_string(threads) + " threads");
          EXPECT_EQ(got.rebuilds(), ref.rebuilds());
          EXPECT_EQ(state_differences(ref, got), 0u);
          const auto& c = got.share_counts();
          ASSERT_EQ(c.shares.size(), static_cast<std::size_t>(threads));
          std::int64_t total_shares = 0, total_disks = 0;
          for (std::size_t t = 0; t < c.shares.size(); ++t) {
            total_shares += c.shares[t];
            total_disks += c.disks[t];
          }
          EXPECT_EQ(c.passes, steps + 1);  // init's force pass and one per step
          EXPECT_EQ(total_shares, static_cast<std::int64_t>(shares) * c.passes);
          EXPECT_EQ(total_disks, static_cast<std::int64_t>(got.size()) * c.passes);
          ++compared;
        }
      }
  EXPECT_EQ(compared, 16);
}

// Session 8: the diagnostic fixed assignments (Simulation::ShareAssignment static_blocks: share
// q on thread q * T / S; static_interleaved: q % T) compute the same shares as the claims, so
// the same state to the last bit as 1 thread with the same 16 shares (state_differences ==
// 0), walls and periodic, 2 and 3 threads, a frequent-rebuild skin. Then 10 more steps: each
// thread computes exactly the shares of the pattern every pass (its share count grows by 10 x
// the number of q with owner(q) == t), and the moved-share counter, which counts the shares
// whose thread changed between two passes, does not grow (a counter of claims or passes
// would); with claims it may.
TEST(DemSpeedPaths, FixedShareAssignmentsGiveTheSameStateAndMoveNoShare) {
  int compared = 0;
  for (const Boundary b : {Boundary::walls, Boundary::periodic}) {
    const int steps = b == Boundary::walls ? 60 : 30;
    const Simulation ref = sheared(ForceKernel::automatic, b, true, 1, steps, 2e-7, best_kernel_isa(),
                                   Simulation::ShareSchedule::concurrent, kDefaultForceShares);
    ASSERT_GT(ref.rebuilds(), 2);
    for (const int threads : {2, 3})
      for (const auto a : {Simulation::ShareAssignment::static_blocks, Simulation::ShareAssignment::static_interleaved}) {
        const bool blocks = a == Simulation::ShareAssignment::static_blocks;
        Simulation got = sheared(ForceKernel::automatic, b, true, threads, steps, 2e-7, best_kernel_isa(),
                                 Simulation::ShareSchedule::concurrent, kDefaultForceShares, a);
        SCOPED_TRACE(std::string(to_string(b)) + ", " + std::to_string(threads) + " threads, " +
                     (blocks ? "static_blocks" : "static_interleaved"));
        EXPECT_EQ(got.rebuilds(), ref.rebuilds());
        EXPECT_EQ(state_differences(ref, got), 0u);
        const Simulation::ShareCounts before = got.share_counts();
        got.step(10);
        const Simulation::ShareCounts& after = got.share_counts();
        EXPECT_EQ(after.moved, before.moved);
        for (int t = 0; t < threads; ++t) {
          std::int64_t mine = 0;
          for (int q = 0; q < kDefaultForceShares; ++q)
            mine += (blocks ? q * threads / kDefaultForceShares : q % threads) == t ? 1 : 0;
          const std::size_t ut = static_cast<std::size_t>(t);
          EXPECT_EQ(after.shares[ut] - before.shares[ut], 10 * mine) << "thread " << t;
        }
        ++compared;
      }
  }
  EXPECT_EQ(compared, 8);
}

// A checkpoint keeps the number of shares: a 2-thread 16-share run saved after 25 steps and
// loaded into a fresh Simulation (no set_force_shares) continues with 16 shares, and after
// 25 more steps both are the same to the last bit (state_differences == 0); walls (wall
// forces per share) with the paper's implicit dashpots and a frequent-rebuild skin.
TEST(DemSpeedPaths, CheckpointOfASharedRunResumesBitIdentically) {
  Simulation a = sheared(ForceKernel::automatic, Boundary::walls, true, 2, 25, 2e-7, best_kernel_isa(),
                         Simulation::ShareSchedule::concurrent, kDefaultForceShares);
  ASSERT_EQ(a.force_shares(), kDefaultForceShares);
  std::stringstream buf;
  a.save(buf);
  Simulation b;
  b.load(buf);
  EXPECT_EQ(b.force_shares(), kDefaultForceShares);
  a.step(25, true);
  b.step(25, true);
  EXPECT_EQ(state_differences(a, b), 0u);
  EXPECT_EQ(b.steps_done(), 50);
}

// Session 9: a run with shares keeps its compact force buffers in the tails of the force
// arrays (fx_, fy_, tq_, pr_ and pd_'s sections grow by one entry per buffer slot), but a
// checkpoint keeps the format of every session - the disks' entries only. Expected: the
// checkpoint of a 16-share run on 2 threads is longer than that of the same specimen with one
// share by exactly the 15 more entries of the share partition split_ (15 x 8 bytes), and by
// nothing else: every other vector has the same length (n disks, 3 n dashpot sums, the same
// neighbour pairs - asserted). Writing the buffer slots would add 7 x 8 bytes per slot (here
// hundreds of slots), so the test fails then.
TEST(DemSpeedPaths, CheckpointOfASharedRunHoldsTheDisksOnly) {
  const Simulation one = sheared(ForceKernel::automatic, Boundary::periodic, true, 1, 25, 0.00075, best_kernel_isa(),
                                 Simulation::ShareSchedule::concurrent, 1);
  const Simulation shared = sheared(ForceKernel::automatic, Boundary::periodic, true, 2, 25, 0.00075, best_kernel_isa(),
                                    Simulation::ShareSchedule::concurrent, 16);
  ASSERT_EQ(one.force_shares(), 1);
  ASSERT_EQ(shared.force_shares(), 16);
  ASSERT_EQ(one.size(), shared.size());
  ASSERT_EQ(one.neighbour_entries(), shared.neighbour_entries());
  std::size_t slots = 0;
  for (const auto& s : shared.thread_shares()) slots += s.buffer_span;
  EXPECT_GT(slots, 16u);  // there are buffer slots that a wrong save would write
  std::stringstream a, b;
  one.save(a);
  shared.save(b);
  EXPECT_EQ(b.str().size(), a.str().size() + 15 * sizeof(std::size_t));
}

// set_force_shares refuses counts outside 0..1024, MICROPLAST_DEM_SHARES sets the default
// (a 1-thread run with it set gets that many shares), and a bad value of the variable is an
// InputError naming it.
TEST(DemSpeedPaths, ShareCountOptionAndEnvironmentVariable) {
  Simulation s;
  EXPECT_THROW(s.set_force_shares(-1), std::invalid_argument);
  EXPECT_THROW(s.set_force_shares(1025), std::invalid_argument);
  {
    ScopedEnv env("MICROPLAST_DEM_SHARES", "7");
    const Simulation got = sheared(ForceKernel::automatic, Boundary::periodic, false, 1, 2, 0.00075, best_kernel_isa());
    EXPECT_EQ(got.force_shares(), 7);
  }
  const ScopedEnv keep_isa("MICROPLAST_DEM_ISA", std::getenv("MICROPLAST_DEM_ISA") ? std::getenv("MICROPLAST_DEM_ISA") : "auto");
  for (const char* bad : {"0", "x", "2000"}) {
    ScopedEnv env("MICROPLAST_DEM_SHARES", bad);
    try {
      (void)sheared(ForceKernel::automatic, Boundary::periodic, false, 1, 1, 0.00075, best_kernel_isa());
      ADD_FAILURE() << "MICROPLAST_DEM_SHARES=" << bad << " was accepted";
    } catch (const InputError& e) {
      EXPECT_EQ(e.field(), "MICROPLAST_DEM_SHARES");
    }
  }
}

// Session 10: a step no longer waits for a team thread that has not joined it (a thread
// another process keeps off the CPU): its tasks (the integration and the force pass of its
// shares) are left to the threads that are there. Simulated deterministically with
// hold_team_workers(true): the worker of a 2-thread 16-share run takes no part in 40 of the
// steps. Expected: (1) the run finishes - with the lock-step team of sessions 5-9 (mid-step
// barrier, join of every thread) a held worker stalls the first held step forever and the
// test times out; (2) during the hold the calling thread computes all 16 shares of every
// force pass (thread 1's share count does not grow, thread 0's grows by 16 x 40); (3) the
// state after all steps equals the 1-thread run with the same 16 shares to the last bit
// (state_differences == 0: which thread ran a share changes no number), walls and
// periodic, both dashpot schemes, a frequent-rebuild skin (rebuilds inside the hold
// asserted); (4) a copy destroyed while its workers are held ends (no hang at the join).
TEST(DemSpeedPaths, WorkerHeldBackForManyStepsLeavesItsTasksToTheOtherThreadBitForBit) {
  int compared = 0;
  for (const Boundary b : {Boundary::walls, Boundary::periodic})
    for (const bool paper : {true, false}) {
      constexpr int kBefore = 20, kHeld = 40, kAfter = 20;
      const Simulation ref = sheared(ForceKernel::automatic, b, paper, 1, kBefore + kHeld + kAfter, 2e-7,
                                     best_kernel_isa(), Simulation::ShareSchedule::concurrent, kDefaultForceShares);
      Simulation got = sheared(ForceKernel::automatic, b, paper, 2, kBefore, 2e-7, best_kernel_isa(),
                               Simulation::ShareSchedule::concurrent, kDefaultForceShares);
      SCOPED_TRACE(std::string(to_string(b)) + (paper ? " implicit" : " explicit"));
      got.hold_team_workers(true);
      const Simulation::ShareCounts before = got.share_counts();
      const std::int64_t rebuilds_before = got.rebuilds();
      got.step(kHeld);
      const Simulation::ShareCounts held = got.share_counts();
      EXPECT_GT(got.rebuilds(), rebuilds_before);
      EXPECT_EQ(held.shares[1], before.shares[1]);
      EXPECT_EQ(held.shares[0] - before.shares[0], static_cast<std::int64_t>(kDefaultForceShares) * kHeld);
      got.hold_team_workers(false);
      got.step(kAfter, true);
      EXPECT_EQ(got.steps_done(), ref.steps_done());
      EXPECT_EQ(got.rebuilds(), ref.rebuilds());
      EXPECT_EQ(state_differences(ref, got), 0u);
      {  // a Simulation destroyed while its workers are held ends (its team releases them)
        Simulation held_copy = got;
        held_copy.hold_team_workers(true);
        held_copy.step(2);
        EXPECT_EQ(held_copy.steps_done(), got.steps_done() + 2);
        // (time for the worker to see a held step and wait on the hold: without the release
        // in the team's destructor the join below then never returns)
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
      }
      ++compared;
    }
  EXPECT_EQ(compared, 4);
}

// Session 12 (microplast-dem-bench --profile's per-share lines): the profile's per-share
// counts conserve the step's tasks. Every share is integrated once and its force pass is
// computed once per step, by one thread or the other: expected, for every share q,
// sum over the threads of runs[t][q] == steps exactly, for both phases. The per-share times
// lie inside the per-thread task times (sum over q of thread t's share seconds <= its
// thread_forces / thread_integrate, which time whole tasks around them). With the worker
// held back (a thread that never arrives) the calling thread runs every share of both
// phases, steps times each - the hold-off before an integration steal (session 12) waits
// only for a thread that has claimed a task of its range in the step.
TEST(DemSpeedPaths, ShareProfileCountsEveryShareOncePerPhaseAndStep) {
  const double r0 = 0.00098;
  const Lattice l = jittered_lattice(60, 30, 0.002, r0, 4711);
  const auto& [x, y, r, box] = l;
  Material mat;
  for (const bool held : {false, true}) {
    SCOPED_TRACE(held ? "worker held back" : "both threads");
    constexpr int kSteps = 60;
    Simulation sim;
    sim.set_force_shares(kDefaultForceShares);  // (the share partition: two ranges are the default on 2 threads)
    sim.init(x, y, r, box, Boundary::periodic, mat, 0.1 * critical_time_step(mat, 0.9 * r0), 0.15 * r0, 2);
    sim.hold_team_workers(held);
    sim.set_profiling(true);
    sim.step(kSteps);
    sim.set_profiling(false);
    sim.hold_team_workers(false);
    const Simulation::PhaseTimes& ph = sim.phase_times();
    const std::size_t S = static_cast<std::size_t>(sim.force_shares());
    ASSERT_EQ(ph.share_forces.size(), 2u);
    ASSERT_EQ(ph.share_integrate_runs.size(), 2u);
    for (std::size_t t = 0; t < 2; ++t) {
      ASSERT_EQ(ph.share_forces[t].size(), S);
      double forces = 0, integrate = 0;
      for (std::size_t q = 0; q < S; ++q) {
        EXPECT_GE(ph.share_forces[t][q], 0.0);
        EXPECT_GE(ph.share_integrate[t][q], 0.0);
        forces += ph.share_forces[t][q];
        integrate += ph.share_integrate[t][q];
      }
      EXPECT_LE(forces, ph.thread_forces[t]);
      EXPECT_LE(integrate, ph.thread_integrate[t]);
    }
    for (std::size_t q = 0; q < S; ++q) {
      SCOPED_TRACE("share " + std::to_string(q));
      EXPECT_EQ(ph.share_force_runs[0][q] + ph.share_force_runs[1][q], kSteps);
      EXPECT_EQ(ph.share_integrate_runs[0][q] + ph.share_integrate_runs[1][q], kSteps);
      if (held) {
        EXPECT_EQ(ph.share_force_runs[1][q], 0);
        EXPECT_EQ(ph.share_integrate_runs[1][q], 0);
      }
    }
  }
}

TEST(DemSpeedPaths, LineVectorsStartOnALineWithAGuardPageOnEitherSide) {
  // expected: data() % 64 == 0; the elements of two live vectors at least 2 x kGuardBytes
  // apart (each has kGuardBytes of its own block before and after its elements); writing
  // the guard bytes stays inside the allocation (checked by the sanitizer build)
  constexpr std::size_t guard = CacheLineAllocator<double>::kGuardBytes;
  static_assert(guard == 4096, "one 4 KiB page: hardware prefetchers stop at a page boundary");
  for (const std::size_t n : {std::size_t{1}, std::size_t{7}, std::size_t{5651}, std::size_t{40000}}) {
    LineVector<double> a(n, 1.0), b(n, 2.0);
    LineVector<std::int32_t> c(n, 3);
    for (const auto* p : {static_cast<const void*>(a.data()), static_cast<const void*>(b.data()), static_cast<const void*>(c.data())})
      EXPECT_EQ(reinterpret_cast<std::uintptr_t>(p) % 64, 0u) << "n = " << n;
    auto gap = [](std::uintptr_t b0, std::uintptr_t e0, std::uintptr_t b1, std::uintptr_t e1) {
      return b1 >= e0 ? b1 - e0 : b0 - e1;  // the blocks do not overlap
    };
    const auto ab = reinterpret_cast<std::uintptr_t>(a.data()), ae = reinterpret_cast<std::uintptr_t>(a.data() + n);
    const auto bb = reinterpret_cast<std::uintptr_t>(b.data()), be = reinterpret_cast<std::uintptr_t>(b.data() + n);
    const auto cb = reinterpret_cast<std::uintptr_t>(c.data()), ce = reinterpret_cast<std::uintptr_t>(c.data() + n);
    EXPECT_GE(gap(ab, ae, bb, be), 2 * guard) << "n = " << n;
    EXPECT_GE(gap(ab, ae, cb, ce), 2 * guard) << "n = " << n;
    EXPECT_GE(gap(bb, be, cb, ce), 2 * guard) << "n = " << n;
    auto* bytes = reinterpret_cast<unsigned char*>(a.data());
    for (std::size_t k = 1; k <= guard; ++k) bytes[-static_cast<std::ptrdiff_t>(k)] = 0xAB;
    for (std::size_t k = 0; k < guard; ++k) bytes[n * sizeof(double) + k] = 0xAB;
    EXPECT_EQ(a.front(), 1.0);
    EXPECT_EQ(a.back(), 1.0);
  }
}

TEST(DemSpeedPaths, ColouredLineVectorsStartTheirColourInLinesAfterAPageAndKeepItWhenCopiedMovedOrSwapped) {
  // expected: data() % 4096 == 64 * colour for colours 0, 5 and 63 (and 64 wraps to 0); the
  // guard of the previous test on both sides; a copy, a move assignment and a swap carry the
  // colour with the storage (the allocator propagates), and a vector reallocated by growth keeps
  // it; uncoloured vectors get colours 7 lines apart in allocation order (not all at one offset)
  constexpr std::size_t page = CacheLineAllocator<double>::kPageBytes, line = CacheLineAllocator<double>::kLineBytes;
  static_assert(page == 4096 && line == 64 && CacheLineAllocator<double>::kColours == 64);
  auto offset = [&](const auto& v) { return reinterpret_cast<std::uintptr_t>(v.data()) % page; };
  for (const std::uint32_t c : {0u, 5u, 63u, 64u}) {
    LineVector<double> a{CacheLineAllocator<double>(c)};
    a.assign(5651, 1.0);
    EXPECT_EQ(offset(a), (c % 64) * line) << "colour " << c;
    auto* bytes = reinterpret_cast<unsigned char*>(a.data());
    for (std::size_t k = 1; k <= CacheLineAllocator<double>::kGuardBytes; ++k) bytes[-static_cast<std::ptrdiff_t>(k)] = 0xAB;
    for (std::size_t k = 0; k < CacheLineAllocator<double>::kGuardBytes; ++k) bytes[a.size() * sizeof(double) + k] = 0xAB;
    EXPECT_EQ(a.front(), 1.0);
    a.resize(40000, 2.0);  // (growth: a new block from the same allocator)
    EXPECT_EQ(offset(a), (c % 64) * line) << "colour " << c << " after growth";
  }
  LineVector<double> a{CacheLineAllocator<double>(9)}, b{CacheLineAllocator<double>(33)};
  a.assign(100, 1.0);
  b.assign(200, 2.0);
  const LineVector<double> copy = a;
  EXPECT_EQ(offset(copy), 9 * line);
  EXPECT_EQ(copy, a);
  a.swap(b);
  EXPECT_EQ(offset(a), 33 * line);
  EXPECT_EQ(a.size(), 200u);
  EXPECT_EQ(offset(b), 9 * line);
  LineVector<double> c{CacheLineAllocator<double>(1)};
  c = std::move(a);
  EXPECT_EQ(offset(c), 33 * line);
  EXPECT_EQ(c.get_allocator().colour, 33u);
  EXPECT_FALSE(CacheLineAllocator<double>(9) == CacheLineAllocator<double>(33));
  LineVector<double> u1(8, 0.0), u2(8, 0.0);
  EXPECT_EQ((u2.get_allocator().colour + 64 - u1.get_allocator().colour) % 64, 7u);
}

// ---- session 18: the two-range partition (ForcePartition::two_ranges) ------------------
namespace {
Simulation sheared_two_range(Boundary boundary, bool paper_dashpots, int threads, int steps, double fraction,
                             ForceKernel kernel = ForceKernel::automatic) {
  // as sheared(), with the two-range partition and range 0's fraction of the work fixed
  const Held& h = held();
  const Material mat = sheared_material(paper_dashpots);
  Simulation sim;
  sim.set_force_partition(ForcePartition::two_ranges);
  sim.set_two_range_fraction(fraction);
  sim.init(h.x, h.y, h.r, h.box, boundary, mat, 0.1 * critical_time_step(mat, 0.0025), 2e-7, threads);
  sim.set_force_kernel(kernel);
  sim.set_box_rates(0.5 * h.box.lx(), -0.5 * h.box.ly());
  sim.step(steps, true);
  return sim;
}
}  // namespace

// The two-range step is the default on 2 threads. Each range adds the forces on its disks
// in the 1-thread list order (border contacts computed by both sides, fill_two_range), and
// the wall forces are summed in disk order, so the 2-thread run is the 1-thread
// single-range run (S = 1) to the last bit: expected trajectory_differences == 0 (`==` on
// every position, velocity, spin, force, torque, spring, sliding flag, wall stress and
// count). On a diagnostic step (the last one here) the sums are the 1-thread sums too
// (range 1's terms added after range 0's, record_two_range_terms): state_differences == 0,
// Love-Weber, mean contact force and energies included. On other steps the Love-Weber sums
// are folded over chunks of 32 rows: after one plain step more, 1e-12 relative of
// |lw_xx| + |lw_yy| (the last bits). Walls and periodic (fixed box rates, no servo),
// both dashpot schemes, the scalar and the dispatched kernel, a frequent-rebuild skin
// (rebuilds asserted). The border entries are asserted to exist (the test would pass
// vacuously with one range empty): walls - range 1 only (the half list's partners lie
// above the row); periodic - both (the wrap-around entries, on a cell large enough for
// the cell list).
TEST(DemSpeedPaths, TwoRangeStepOnTwoThreadsEqualsTheOneThreadStepBitForBit) {
  int compared = 0;
  for (const Boundary b : {Boundary::walls, Boundary::periodic})
    for (const bool paper : {true, false})
      for (const ForceKernel kernel : {ForceKernel::scalar, ForceKernel::automatic}) {
        const int steps = b == Boundary::walls ? 200 : 30;
        SCOPED_TRACE(std::string(to_string(b)) + (paper ? " implicit" : " explicit") + ", kernel " + to_string(kernel));
        const Simulation one = sheared(kernel, b, paper, 1, steps, 2e-7, best_kernel_isa());
        const Simulation two = sheared(kernel, b, paper, 2, steps, 2e-7, best_kernel_isa());
        ASSERT_EQ(one.force_partition(), ForcePartition::shares);
        ASSERT_EQ(one.force_shares(), 1);
        ASSERT_EQ(two.force_partition(), ForcePartition::two_ranges);
        EXPECT_GT(one.rebuilds(), 2);
        EXPECT_EQ(one.rebuilds(), two.rebuilds());
        const auto [e0, e1] = two.two_range_border_entries();
        EXPECT_GT(e1, 0u);
        if (b == Boundary::walls) {
          EXPECT_EQ(e0, 0u);  // (periodic: the cell is too small for cells, a j > i list)
        }
        EXPECT_GT(two.two_range_border(), 0u);
        EXPECT_LT(two.two_range_border(), two.size());
        EXPECT_EQ(trajectory_differences(one, two), 0u);
        EXPECT_EQ(state_differences(one, two), 0u);
        Simulation one_more = one, two_more = two;
        one_more.step(1);  // (a step without diagnostics: the chunked sums)
        two_more.step(1);
        EXPECT_EQ(trajectory_differences(one_more, two_more), 0u);
        const Measures& m1 = one_more.measures();
        const Measures& m2 = two_more.measures();
        const double p = std::fabs(m1.lw_xx) + std::fabs(m1.lw_yy);
        ASSERT_GT(p, 0);
        EXPECT_LE(std::fabs(m1.lw_xx - m2.lw_xx), 1e-12 * p);
        EXPECT_LE(std::fabs(m1.lw_yy - m2.lw_yy), 1e-12 * p);
        EXPECT_LE(std::fabs(m1.lw_xy - m2.lw_xy), 1e-12 * p);
        ++compared;
      }
  EXPECT_EQ(compared, 8);
  // a periodic cell large enough for the cell list (60 x 30 disks): wrap-around entries,
  // border entries on both sides; sheared at fixed box rates for 40 steps
  const double r0 = 0.00098;
  const Lattice l = jittered_lattice(60, 30, 0.0019, r0, 4242);
  Material mat;
  mat.contact.friction = 0.1;
  Simulation one, two;
  for (Simulation* s : {&one, &two}) {
    s->init(l.x, l.y, l.r, l.box, Boundary::periodic, mat, 0.1 * critical_time_step(mat, 0.9 * r0), 0.15 * r0,
            s == &one ? 1 : 2);
    s->set_box_rates(0.2 * l.box.lx(), -0.2 * l.box.ly());
    s->step(40, true);
  }
  ASSERT_EQ(two.force_partition(), ForcePartition::two_ranges);
  EXPECT_GT(two.two_range_border_entries().first, 0u);
  EXPECT_GT(two.two_range_border_entries().second, 0u);
  {  // each range reads the other's disks of the border entries: at least one line, at most one per entry
    const auto [e0, e1] = two.two_range_border_entries();
    const auto [l0, l1] = two.two_range_foreign_lines();
    EXPECT_GT(l0, 0u);
    EXPECT_GT(l1, 0u);
    EXPECT_LE(l0, e0 + e1);
    EXPECT_LE(l1, e0 + e1);
  }
  {  // the 2-thread integration writes exactly the lines the other range reads with streaming
     // stores (1800 disks: every line whole), in a step whose lists the transition kept
     // (a rebuild refills them after the integration); the 1-thread step streams none
    Simulation probe = two;
    for (int s = 0; s < 10; ++s) {
      const std::int64_t before = probe.rebuilds();
      probe.step(1);
      if (probe.rebuilds() == before) break;
    }
    const auto [l0, l1] = probe.two_range_foreign_lines();
    const auto [s0, s1] = probe.two_range_streamed_lines();
    EXPECT_EQ(s0, static_cast<std::int64_t>(l1));
    EXPECT_EQ(s1, static_cast<std::int64_t>(l0));
    EXPECT_EQ(one.two_range_streamed_lines(), (std::pair<std::int64_t, std::int64_t>{0, 0}));
  }
  EXPECT_GT(one.measures().contacts, 2000);
  EXPECT_EQ(trajectory_differences(one, two), 0u);
}

// No number depends on where the border between the two ranges lies: range 0's fraction of
// the work 0.3, 0.5 and 0.7 (borders asserted distinct), on 1 thread (the two ranges one
// after the other) and on 2, and a border moved twice during the run, give the same state
// to the last bit - the Love-Weber and diagnostic sums included (state_differences == 0:
// the chunk sums are folded in a fixed order, folded_sums). This is what lets the border
// follow the threads' measured speeds (rebalance_two_range) without making a run depend on
// timing. Walls and periodic, both dashpot schemes.
TEST(DemSpeedPaths, TwoRangeResultsDoNotDependOnTheBorder) {
  const ScopedEnv even("MICROPLAST_DEM_BALANCE", "0");  // (the borders asserted below stay where they were set)
  for (const Boundary b : {Boundary::walls, Boundary::periodic})
    for (const bool paper : {true, false}) {
      const int steps = b == Boundary::walls ? 120 : 30;
      SCOPED_TRACE(std::string(to_string(b)) + (paper ? " implicit" : " explicit"));
      const Simulation ref = sheared_two_range(b, paper, 1, steps, 0.5);
      for (const double f : {0.15, 0.85})
        for (const int threads : {1, 2}) {
          const Simulation got = sheared_two_range(b, paper, threads, steps, f);
          SCOPED_TRACE("fraction " + std::to_string(f) + ", " + std::to_string(threads) + " thread(s)");
          EXPECT_NE(got.two_range_border(), ref.two_range_border());
          EXPECT_EQ(state_differences(ref, got), 0u);
        }
      // the border moved during the run (as the balance moves it), on 2 threads
      const Held& h = held();
      const Material mat = sheared_material(paper);
      Simulation moved;
      moved.set_force_partition(ForcePartition::two_ranges);
      moved.init(h.x, h.y, h.r, h.box, b, mat, 0.1 * critical_time_step(mat, 0.0025), 2e-7, 2);
      moved.set_box_rates(0.5 * h.box.lx(), -0.5 * h.box.ly());
      moved.step(steps / 3);
      moved.set_two_range_fraction(0.25);
      const std::size_t border = moved.two_range_border();
      moved.step(steps / 3);
      moved.set_two_range_fraction(0.8);
      EXPECT_GT(moved.two_range_border(), border);
      moved.step(steps - 2 * (steps / 3), true);
      EXPECT_EQ(state_differences(ref, moved), 0u);
    }
  // outside [0.1, 0.9]: refused, the range and the value as given (std::to_string printed 0.050000)
  Simulation s;
  for (const auto& [f, got] : {std::pair{0.05, "got 0.05"}, std::pair{0.95, "got 0.95"}, std::pair{0.0999, "got 0.0999"}}) {
    try {
      s.set_two_range_fraction(f);
      ADD_FAILURE() << f << " accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(std::string("fraction must lie in [0.1, 0.9], ") + got), std::string::npos)
          << e.what();
    }
  }
}

// A checkpoint of a 2-thread two-range run (walls, implicit dashpots, frequent rebuilds)
// resumes on the two-range partition with the same border and ends the same to the last
// bit (state_differences == 0) as the run that went on; a checkpoint of the 1-thread
// single-range run loads as the share partition. MICROPLAST_DEM_BALANCE=0 keeps the even
// split (no rebalance), a bad value is refused naming the variable; two ranges on 3 threads
// are refused by init().
TEST(DemSpeedPaths, CheckpointOfATwoRangeRunResumesBitIdentically) {
  Simulation a = sheared(ForceKernel::automatic, Boundary::walls, true, 2, 25, 2e-7, best_kernel_isa());
  ASSERT_EQ(a.force_partition(), ForcePartition::two_ranges);
  std::stringstream buf;
  a.save(buf);
  Simulation b;
  b.load(buf);
  EXPECT_EQ(b.force_partition(), ForcePartition::two_ranges);
  EXPECT_EQ(b.two_range_border(), a.two_range_border());
  EXPECT_EQ(b.two_range_border_entries(), a.two_range_border_entries());
  EXPECT_EQ(b.two_range_foreign_lines(), a.two_range_foreign_lines());
  a.step(25, true);
  b.step(25, true);
  EXPECT_EQ(state_differences(a, b), 0u);
  EXPECT_EQ(b.steps_done(), 50);
  const Simulation one = sheared(ForceKernel::automatic, Boundary::walls, true, 1, 5, 2e-7, best_kernel_isa());
  std::stringstream buf1;
  one.save(buf1);
  Simulation c;
  c.load(buf1);
  EXPECT_EQ(c.force_partition(), ForcePartition::shares);
  {
    ScopedEnv env("MICROPLAST_DEM_BALANCE", "0");
    const Simulation even = sheared(ForceKernel::automatic, Boundary::periodic, false, 2, 600, 0.00075, best_kernel_isa());
    EXPECT_FALSE(even.two_range_balancing());
    EXPECT_EQ(even.two_range_rebalances(), 0);
  }
  {
    ScopedEnv env("MICROPLAST_DEM_BALANCE", "maybe");
    try {
      (void)sheared(ForceKernel::automatic, Boundary::periodic, false, 2, 1, 0.00075, best_kernel_isa());
      ADD_FAILURE() << "MICROPLAST_DEM_BALANCE=maybe was accepted";
    } catch (const InputError& e) {
      EXPECT_EQ(e.field(), "MICROPLAST_DEM_BALANCE");
    }
  }
  const Held& h = held();
  Simulation three;
  three.set_force_partition(ForcePartition::two_ranges);
  EXPECT_THROW(three.init(h.x, h.y, h.r, h.box, Boundary::walls, Material{}, 1e-7, 2e-7, 3), std::invalid_argument);
}

// A two-range step does not wait for a worker that has not joined it: with the worker held
// (hold_team_workers, as a thread another process keeps off its CPU) for 40 of 80 steps,
// the calling thread computes both ranges; expected the same state to the last bit as the
// run without the hold (which thread runs a range changes no number), walls and periodic.
TEST(DemSpeedPaths, TwoRangeWorkerHeldBackLeavesItsRangeToTheOtherThreadBitForBit) {
  for (const Boundary b : {Boundary::walls, Boundary::periodic}) {
    SCOPED_TRACE(to_string(b));
    const Simulation ref = sheared(ForceKernel::automatic, b, true, 2, 80, 2e-7, best_kernel_isa());
    Simulation got = sheared(ForceKernel::automatic, b, true, 2, 20, 2e-7, best_kernel_isa());
    got.hold_team_workers(true);
    const std::int64_t before = got.rebuilds();
    got.step(40);
    got.hold_team_workers(false);
    EXPECT_GT(got.rebuilds(), before);
    got.step(20, true);
    EXPECT_EQ(state_differences(ref, got), 0u);
  }
}

// ---- session 22: the two-range step that integrates ahead (NextCall::step) ---------------
namespace {
// A servo-controlled run of `steps` single steps, as the scenario's and the bench's loops: the
// box rates set from the wall stresses before every step (walls), each step called with
// NextCall::step but the last; then one diagnostic step.
Simulation servo_run(Boundary boundary, bool paper_dashpots, int threads, int steps, bool hold = false,
                     double fraction = 0.5) {
  const Held& h = held();
  const Material mat = sheared_material(paper_dashpots);
  Simulation sim;
  sim.set_two_range_fraction(fraction);
  sim.init(h.x, h.y, h.r, h.box, boundary, mat, 0.1 * critical_time_step(mat, 0.0025), 2e-7, threads);
  if (hold) sim.hold_team_workers(true);
  for (int s = 0; s < steps; ++s) {
    // lateral stress held at 20 kPa, axial compression at a fixed rate (a periodic cell: fixed
    // rates, its stress is the Love-Weber sum, whose last bits differ from 1 thread's)
    const double rate = boundary == Boundary::walls ? 2e-3 * (sim.sigma_xx() - 20e3) / 20e3 : 1e-3;
    sim.set_box_rates(rate * sim.box().lx(), -0.3 * sim.box().ly());
    sim.step(1, false, s + 1 < steps ? NextCall::step : NextCall::any);
  }
  if (hold) sim.hold_team_workers(false);
  sim.step(1, true);
  return sim;
}
}  // namespace

// Between walls the 2-thread step integrates the next step's disks at the end of a step
// whose caller promises another step (NextCall::step): each range right after its force
// pass, its border disks once the other range has read them, the worker's part while the
// caller sets the next rates. Every disk gets the same operations, and the rebuild decision
// is taken from the same maxima, so the run is the 1-thread run to the last bit: expected
// trajectory_differences == 0 and state_differences == 0 after 300 servo-controlled steps
// with rebuilds (asserted), both dashpot schemes; also with range 0's fraction of the work
// 0.85 and 0.15 (one thread ends its force pass long before the other, so its border disks
// must wait for the other's pass: without that wait these runs differ from 1 thread, and
// ThreadSanitizer, test.sh, reports the race) and with the worker held (the calling thread
// takes both ranges, their heads before the tails). Expected steps_integrated_ahead()
// = 299 (every step but the first and the diagnostic one), and 0 in a periodic cell (its
// integration maps the disks with the next step's box rates, so it never integrates ahead),
// on 1 thread and with MICROPLAST_DEM_AHEAD=0 - which give the same state all the same.
TEST(DemSpeedPaths, IntegratingAheadBetweenStepCallsGivesTheOneThreadRunBitForBit) {
  const int steps = 300;
  for (const bool paper : {true, false}) {
    SCOPED_TRACE(paper ? "implicit" : "explicit");
    const Simulation one = servo_run(Boundary::walls, paper, 1, steps);
    const Simulation two = servo_run(Boundary::walls, paper, 2, steps);
    const Simulation two_held = servo_run(Boundary::walls, paper, 2, steps, true);
    for (const double fraction : {0.85, 0.15}) {
      const ScopedEnv kept("MICROPLAST_DEM_BALANCE", "0");  // (the border stays where it is set)
      const Simulation lopsided = servo_run(Boundary::walls, paper, 2, steps, false, fraction);
      EXPECT_EQ(lopsided.steps_integrated_ahead(), steps - 1);
      EXPECT_EQ(state_differences(one, lopsided), 0u) << "fraction " << fraction;
    }
    ASSERT_EQ(two.force_partition(), ForcePartition::two_ranges);
    ASSERT_TRUE(two.integrates_ahead());
    EXPECT_EQ(two.steps_integrated_ahead(), steps - 1);
    EXPECT_EQ(two_held.steps_integrated_ahead(), steps - 1);
    EXPECT_EQ(one.steps_integrated_ahead(), 0);
    EXPECT_GT(one.rebuilds(), 2);
    EXPECT_EQ(one.rebuilds(), two.rebuilds());
    EXPECT_EQ(trajectory_differences(one, two), 0u);
    EXPECT_EQ(state_differences(one, two), 0u);
    EXPECT_EQ(state_differences(one, two_held), 0u);
  }
  {
    const Simulation one = servo_run(Boundary::periodic, true, 1, 40);
    const Simulation two = servo_run(Boundary::periodic, true, 2, 40);
    EXPECT_EQ(two.steps_integrated_ahead(), 0);
    EXPECT_EQ(trajectory_differences(one, two), 0u);
  }
  {
    Simulation off;
    {
      const ScopedEnv no("MICROPLAST_DEM_AHEAD", "0");
      off = servo_run(Boundary::walls, true, 2, 100);
    }
    const Simulation on = servo_run(Boundary::walls, true, 2, 100);
    EXPECT_FALSE(off.integrates_ahead());
    EXPECT_EQ(off.steps_integrated_ahead(), 0);
    EXPECT_EQ(on.steps_integrated_ahead(), 99);
    EXPECT_EQ(state_differences(off, on), 0u);
    const ScopedEnv bad_value("MICROPLAST_DEM_AHEAD", "sometimes");
    Simulation bad;
    const Held& h = held();
    EXPECT_THROW(bad.init(h.x, h.y, h.r, h.box, Boundary::walls, Material{}, 1e-7, 2e-7, 2), InputError);
  }
}

// A move of a Simulation whose worker may still be integrating into its arrays cannot be
// refused with an exception (moves are noexcept): it ends the program with a message.
TEST(DemSpeedPaths, MovingAStateIntegratedAheadEndsTheProgramWithAMessage) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_DEATH(
      {
        Simulation sim = sheared(ForceKernel::automatic, Boundary::walls, true, 2, 5, 2e-7, best_kernel_isa());
        sim.step(1, false, NextCall::step);
        if (!sim.integrated_ahead()) std::abort();  // (then the message below is missing)
        Simulation moved = std::move(sim);
        moved.step(1);
      },
      "moved while its disks were integrated for the next step");
}

// After step(..., NextCall::step) on 2 threads between walls the disks are those of the next
// step (the worker may still be writing them): every method that reads or changes them (16
// here) throws std::logic_error naming itself, and so do a copy and a copy assignment from or
// to it (the assigned Simulation unchanged); the stresses and the box stay readable and the
// box rates settable, and the next step() settles the state (then a copy equals it). On 1 thread NextCall::step
// changes nothing. Expected: integrated_ahead() true, then false after the next plain step.
TEST(DemSpeedPaths, MethodsThatTouchTheDisksRefuseAStateIntegratedAhead) {
  Simulation sim = sheared(ForceKernel::automatic, Boundary::walls, true, 2, 5, 2e-7, best_kernel_isa());
  ASSERT_FALSE(sim.integrated_ahead());
  sim.step(1, false, NextCall::step);
  ASSERT_TRUE(sim.integrated_ahead());
  // (the message names the method, "Simulation::name", or for a copy "Simulation: copied")
  auto refuses = [](auto&& call, const std::string& name, const std::string& prefix = "Simulation::") {
    try {
      call();
      ADD_FAILURE() << name << " did not throw";
    } catch (const std::logic_error& e) {
      EXPECT_NE(std::string(e.what()).find(prefix + name), std::string::npos) << e.what();
    }
  };
  refuses([&] { (void)sim.particles(); }, "particles");
  refuses([&] { (void)sim.particle_forces(); }, "particle_forces");
  refuses([&] { (void)sim.pair_histories(); }, "pair_histories");
  refuses([&] { (void)sim.contacts(); }, "contacts");
  refuses([&] { (void)sim.contact_segments(); }, "contact_segments");
  refuses([&] { std::ostringstream o; sim.save(o); }, "save");
  refuses([&] { sim.set_velocity(0, 0.0, 0.0, 0.0); }, "set_velocity");
  refuses([&] { sim.add_affine_velocity(1.0, -1.0); }, "add_affine_velocity");
  refuses([&] { sim.set_gravity(0.0, -9.81); }, "set_gravity");
  refuses([&] { sim.set_rotation_locked(true); }, "set_rotation_locked");
  refuses([&] { sim.set_two_range_fraction(0.3); }, "set_two_range_fraction");
  refuses([&] { sim.set_kernel_isa(KernelIsa::generic); }, "set_kernel_isa");
  refuses([&] { sim.hold_team_workers(true); }, "hold_team_workers");
  refuses([&] { (void)sim.two_range_streamed_lines(); }, "two_range_streamed_lines");
  refuses([&] { std::istringstream in; sim.load(in); }, "load");
  refuses([&] {
    const Held& h = held();
    sim.init(h.x, h.y, h.r, h.box, Boundary::walls, Material{}, 1e-7, 2e-7, 2);
  }, "init");
  // a copy, and an assignment from or to the state, throw before any member is copied: a copy
  // would step on a new team that never integrated the disks
  refuses([&] { Simulation copy = sim; }, "copied", "Simulation: ");
  Simulation other = sheared(ForceKernel::automatic, Boundary::walls, true, 1, 5, 2e-7, best_kernel_isa());
  refuses([&] { other = sim; }, "copied", "Simulation: ");
  refuses([&] { sim = other; }, "assigned to", "Simulation: ");
  EXPECT_EQ(other.steps_done(), 5);  // (the refused assignment left it as it was)
  EXPECT_TRUE(sim.integrated_ahead());
  EXPECT_GT(sim.sigma_yy(), 0.0);  // (allowed: the stresses, the box, the rates)
  EXPECT_GT(sim.box().lx(), 0.0);
  sim.set_box_rates(0.0, 0.0);
  sim.step(1);
  EXPECT_FALSE(sim.integrated_ahead());
  EXPECT_EQ(sim.particles().size(), sim.size());
  Simulation copy = sim;  // (settled: copies as before)
  EXPECT_EQ(state_differences(copy, sim), 0u);
  Simulation one = sheared(ForceKernel::automatic, Boundary::walls, true, 1, 5, 2e-7, best_kernel_isa());
  one.step(1, false, NextCall::step);
  EXPECT_FALSE(one.integrated_ahead());
  EXPECT_EQ(one.particles().size(), one.size());
}
