#pragma once
// The DEM system: disks (structure of arrays, sorted by cell at every
// neighbour-list rebuild), a half Verlet list with skin built from cell lists,
// four rigid walls or a periodic cell, and the central-difference integrator.
// Loading control (servo, strain rates) is set from outside through
// set_box_rates(); see scenario.hpp for the stages.
#include <array>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <iosfwd>
#include <memory>
#include <new>
#include <string>
#include <type_traits>
#include <vector>

#include "microplast/dem/contact_law.hpp"

// Target attributes of the kernel copies (KernelIsa); empty where the build has only the
// generic path.
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define MICROPLAST_DEM_ISA_DISPATCH 1
#define MICROPLAST_DEM_TARGET_V3 __attribute__((target("arch=x86-64-v3")))
#define MICROPLAST_DEM_TARGET_V4 __attribute__((target("arch=x86-64-v4")))
#else
#define MICROPLAST_DEM_ISA_DISPATCH 0
#define MICROPLAST_DEM_TARGET_V3
#define MICROPLAST_DEM_TARGET_V4
#endif

namespace microplast::dem {

/// Storage that starts on a 64-byte cache line, so that index multiples of 8 doubles are
/// line boundaries (Simulation's force arrays: a share's buffer run never shares a line with
/// another share's run or with another array; session 12, docs/dem_speed.md), with a guard of
/// kGuardBytes unused bytes before and after the elements (session 13). The guard is for the
/// hardware prefetchers: a core that streams to the end of one array (the last share of the
/// other thread's range) runs on by some lines, and when the next allocation begins there -
/// share 0's first disks or list entries of another array - it pulls those lines to itself
/// every step, so that the owner of share 0 fetches them back from the other core in its
/// force pass. Measured on the bench packing: share 0's force pass 13-17 us against 9-11 us
/// for share 1 without guards, the same as share 1 with them (docs/dem_speed.md, session 13).
/// Prefetchers do not cross a 4 KiB page, so one page of guard on each side suffices.
///
/// Session 19: the colour. The elements start `colour` cache lines after a 4 KiB page
/// boundary (kColours = 64 colours, one per line of a page), so that the arrays one loop
/// streams at the same index (the integration's 16, the compact contact list's 18) can be
/// given offsets far apart within the page (Simulation's member initialisers). Left to the
/// heap, their offsets were whatever the allocation history gave: arrays whose elements sit at
/// the same page offset alias in the first-level cache's sets and in the core's store-to-load
/// address check (4 KiB aliasing), and the border moves of the two-range step reallocate the
/// force arrays, so a run drew a new layout every few hundred steps. Measured on the bench
/// packing: the integration of one range on 2 threads took 1.0-1.5 ns per particle-step in
/// most runs and 0.50-0.68 in others; 1 thread with every array at the same page offset
/// (glibc MALLOC_MMAP_THRESHOLD_=4096) 2.18 against 1.37 (docs/dem_speed.md, session 19).
/// The default colour is drawn from a counter, so that arrays nobody coloured spread too.
/// The allocator carries its colour (it propagates on copy, move and swap; two allocators
/// are equal when their colours are).
template <class T>
struct CacheLineAllocator {
  using value_type = T;
  using propagate_on_container_copy_assignment = std::true_type;
  using propagate_on_container_move_assignment = std::true_type;
  using propagate_on_container_swap = std::true_type;
  using is_always_equal = std::false_type;
  static constexpr std::size_t kPageBytes = 4096, kLineBytes = 64, kColours = kPageBytes / kLineBytes;
  static constexpr std::align_val_t alignment{kPageBytes};
  static constexpr std::size_t kGuardBytes = kPageBytes;
  std::uint32_t colour;
  CacheLineAllocator() noexcept : colour(next_colour()) {}
  explicit CacheLineAllocator(std::uint32_t c) noexcept : colour(static_cast<std::uint32_t>(c % kColours)) {}
  template <class U>
  CacheLineAllocator(const CacheLineAllocator<U>& o) noexcept : colour(o.colour) {}
  std::size_t lead_bytes() const noexcept { return kGuardBytes + colour * kLineBytes; }
  T* allocate(std::size_t n) {
    auto* p = static_cast<unsigned char*>(::operator new(lead_bytes() + n * sizeof(T) + kGuardBytes, alignment));
    return reinterpret_cast<T*>(p + lead_bytes());
  }
  void deallocate(T* p, std::size_t) noexcept {
    ::operator delete(reinterpret_cast<unsigned char*>(p) - lead_bytes(), alignment);
  }
  template <class U>
  bool operator==(const CacheLineAllocator<U>& o) const noexcept { return colour == o.colour; }

 private:
  // (the uncoloured arrays: 7 lines apart in allocation order, 7 prime to 64)
  static std::uint32_t next_colour() noexcept {
    static std::atomic<std::uint32_t> counter{0};
    return static_cast<std::uint32_t>((counter.fetch_add(1, std::memory_order_relaxed) * 7u) % kColours);
  }
};
template <class T>
using LineVector = std::vector<T, CacheLineAllocator<T>>;


enum class Boundary { walls, periodic };
const char* to_string(Boundary b);

/// How the pair's dashpot coefficient is obtained.
///  absolute          : eta_n, eta_s of Table 1 on every contact (the paper's reading)
///  mass_proportional : eta * m_eff / m_eff_ref (what LAMMPS gran/hooke/history does with
///                      one gamma = eta / m_eff_ref; used by the benchmark to match LAMMPS)
enum class DampingReference { absolute, mass_proportional };

/// Which implementation of the particle-particle force pass step() uses. Same law, same
/// forces, torques and histories to the last bit (tests/dem/test_speed_paths.cpp); the
/// Love-Weber sums are added in the same order too.
///  automatic  : (default) `vectorised` where the kernels run as x86-64-v4 (AVX-512: 8 contacts
///               per register), `scalar` otherwise - the faster of the two on each level
///               (docs/dem_speed.md)
///  scalar     : one scalar loop over the touching pairs calling linear_contact_force() and
///               scattering the forces as it goes
///  vectorised : the touching pairs' inputs gathered into a compact structure-of-arrays
///               list, the contact law in a branch-free loop the compiler vectorises
///               (linear_contact_force_select), the forces scattered in a third loop.
///               Slower than `scalar` in the generic SSE2 copy (no gather, 2 lanes: the
///               extra stores and loads of the compact list cost more than the vector
///               arithmetic saves), faster in the AVX-512 copy.
enum class ForceKernel { automatic, scalar, vectorised };
const char* to_string(ForceKernel kernel);

/// Instruction set the hot kernels (force pass, integration) run with. The library is built
/// for generic x86-64 (SSE2) and carries, on x86-64 with GCC or Clang, copies of the kernels
/// compiled for the x86-64-v3 (AVX2, FMA, BMI2) and x86-64-v4 (AVX-512 F/BW/CD/DQ/VL) levels;
/// Simulation::init() picks the highest level the CPU supports (default_kernel_isa()). Every
/// copy is compiled with -ffp-contract=off (no fused multiply-add) and the vector loops have no
/// floating-point sum reduction, so all levels give the same results to the last bit
/// (tests/dem/test_speed_paths.cpp).
///  generic   : SSE2 only (what the library is compiled for; runs on any x86-64)
///  x86_64_v3 : AVX2 copies
///  x86_64_v4 : AVX-512 copies
enum class KernelIsa { generic, x86_64_v3, x86_64_v4 };
/// "generic", "x86-64-v3", "x86-64-v4".
const char* to_string(KernelIsa isa);
/// Parses the names of to_string() ("auto" is the callers' business: it means
/// best_kernel_isa()); throws InputError(source, field, allowed values) otherwise.
KernelIsa parse_kernel_isa(const std::string& name, const std::string& source, const std::string& field);
/// Whether this build carries the level and this CPU can run it (generic: always).
bool kernel_isa_supported(KernelIsa isa);
/// The highest supported level.
KernelIsa best_kernel_isa();
/// The level Simulation::init() and load() select: the environment variable
/// MICROPLAST_DEM_ISA (auto | generic | x86-64-v3 | x86-64-v4; unset or auto: best_kernel_isa())
/// - so that any program, e.g. microplast-dem, can be forced onto the generic path. Throws
/// InputError for another value or a level this CPU cannot run.
KernelIsa default_kernel_isa();

struct Material {
  ContactParams contact;                  ///< k_n, k_s, tan(phi_mu)
  double eta_n = 7.9e4;                   ///< normal dashpot, N s/m (Table 1)
  double eta_s = 1.4e4;                   ///< tangential dashpot, N s/m (Table 1)
  double damping_scale = 1.0;             ///< multiplies both dashpots
  DampingScheme scheme = DampingScheme::implicit;
  DampingReference reference = DampingReference::absolute;
  double m_eff_ref = 0.0;                 ///< for mass_proportional (0: small-small pair)
  double density = 2700.0;                ///< kg/m^3 (Table 1); 2D disks, 1 m thick
  double wall_friction = 0.0;             ///< tan of wall friction angle (smooth platens)
};

struct Box {
  double xlo = 0, xhi = 1, ylo = 0, yhi = 1;
  double lx() const { return xhi - xlo; }
  double ly() const { return yhi - ylo; }
};

/// Stresses and counters of the current state (compression positive, Pa).
struct Measures {
  double wall_sigma_xx = 0, wall_sigma_yy = 0;  ///< walls: force / wall length
  double lw_xx = 0, lw_yy = 0, lw_xy = 0;       ///< Love-Weber average (1/A) sum l (x) f
  double stiff_xx = 0, stiff_yy = 0;            ///< affine stiffness estimate (1/A) sum k_n l^2 n^4
  std::int64_t contacts = 0;                    ///< particle-particle contacts
  std::int64_t sliding = 0;                     ///< of which at the Coulomb limit
  std::int64_t wall_contacts[4] = {0, 0, 0, 0}; ///< left, right, bottom, top
  double wall_force[4] = {0, 0, 0, 0};          ///< normal force on each wall, N/m
  // filled only by a diagnostic step:
  double mean_contact_force = 0;                ///< mean |f| over particle-particle contacts
  double mean_net_force = 0;                    ///< mean |net force| over particles
  std::int64_t nonrattlers = 0;                 ///< particles with >= 2 contacts (walls count)
  std::int64_t nonrattler_contacts2 = 0;        ///< sum of contacts over those particles
  double kinetic_energy = 0;
  double elastic_energy = 0;                    ///< sum 1/2 k_n d^2 + 1/2 S^2/k_s (walls included)
};

/// Running sums of the stresses over the steps since the last reset (time average
/// over an output interval: one sample per step, after its force computation).
struct StressAverage {
  double wall_xx = 0, wall_yy = 0;          ///< sums of the wall stresses
  double lw_xx = 0, lw_yy = 0, lw_xy = 0;   ///< sums of the Love-Weber components
  std::int64_t samples = 0;
};

/// One particle-particle contact as reported in snapshots.
struct ContactRecord {
  std::int32_t id_i, id_j;   ///< stable ids, ordered so the branch angle is in [0, 180)
  double alpha_deg;          ///< branch angle from the horizontal, counterclockwise
  double branch_length;      ///< m
  double f_n, f_t;           ///< N/m; f_t on j along t = (-sin a, cos a)
  int sliding;
};

/// The worker threads of a Simulation that runs on threads > 1 (simulation.cpp): kept
/// between steps, released and joined through cache-line flags instead of a fork/join
/// of an OpenMP parallel region per step. A copy of a Simulation starts its own team.
class ThreadTeam;
struct ThreadTeamHandle {
  std::unique_ptr<ThreadTeam> team;
  ThreadTeamHandle();
  ThreadTeamHandle(const ThreadTeamHandle&);
  ThreadTeamHandle(ThreadTeamHandle&&) noexcept;
  ThreadTeamHandle& operator=(const ThreadTeamHandle&);
  ThreadTeamHandle& operator=(ThreadTeamHandle&&) noexcept;
  ~ThreadTeamHandle();
};

/// Default number of force shares of a run on threads > 1 (Simulation::set_force_shares;
/// chosen by measurement, docs/dem_speed.md, session 7).
inline constexpr int kDefaultForceShares = 16;

/// How the force pass is split between threads (Simulation::set_force_partition).
///  - shares: S force shares with buffers, claimed by the threads (set_force_shares); the
///    results depend on S only.
///  - two_ranges (1 or 2 threads, session 18): two contiguous ranges of disks, the border
///    contacts computed by both sides, no buffers; the forces of the 1-thread single-range
///    step to the last bit (between walls its whole trajectory), the Love-Weber sums folded
///    over chunks of rows (the last bits differ from one running sum; a periodic cell's
///    stress servo reads them). No number depends on where the border lies.
///  - automatic: two_ranges on 2 threads unless a share count is asked for (set_force_shares
///    or MICROPLAST_DEM_SHARES), else shares.
enum class ForcePartition { automatic, shares, two_ranges };

/// What the caller does after a call of Simulation::step() (its `next` argument).
///  - any (the default): anything; the state is that of the end of the last step.
///  - step: it calls step() again, and in between it does not copy or move the Simulation (a
///    copy throws std::logic_error, a move ends the program) and calls none of its methods
///    but the const ones that do not read the disks (measures(), box(),
///    sigma_xx() ..., mean_stress(), void_ratio()), set_box_rates(), set_friction(),
///    set_wall_friction(), reset_stress_average() and set_force_kernel(). The 2-thread
///    two-range step between walls may then integrate the disks of the next step at the
///    end of this one, each thread right after its own force pass (the integration does not
///    depend on the box, which moves with the rates set in between; session 22): the worker
///    thread's integration runs on while the caller works, and the threads meet once per
///    step instead of twice; every number is the same. Until the next step() the methods
///    that read or change the disks throw std::logic_error (integrated_ahead()).
enum class NextCall { any, step };
const char* to_string(ForcePartition p);

class Simulation {
 public:
  Simulation() = default;
  /// List entries the force pass takes at a time (passes 1-3 per block; session 14).
  static constexpr std::size_t kContactBlockEntries = 256;
  /// Number of force shares S (call before init(); 0 = the default). The disks are split
  /// into S shares of about equal numbers of list entries (contiguous stripes of cells);
  /// each share has its own force buffer for partners in other shares, and the shares'
  /// buffers are added into the disks in share order. The threads claim shares at run time
  /// (2 threads: each from a home range that follows the faster core, then what is left of
  /// the other's; more threads: in ascending order), so a faster core does more of them,
  /// but which thread runs a share changes no number: the results depend on S only - 1, 2,
  /// 3 ... threads with the same S give the same results to the last bit
  /// (tests/dem/test_speed_paths.cpp).
  /// S = 1: the single-range pass of one thread (no buffers; the order of every sum as
  /// before session 7). Default: the environment variable MICROPLAST_DEM_SHARES (1..1024)
  /// if set, else 1 on one thread and max(kDefaultForceShares, threads) on 3 or more; on 2
  /// threads the two-range partition unless S is asked for (set_force_partition).
  /// A checkpoint keeps S (load() restores it).
  void set_force_shares(int shares);
  int force_shares() const { return shares_; }
  /// Force partition (call before init(); automatic by default; ForcePartition). On 2
  /// threads the two-range step moves the border between the ranges towards the faster
  /// thread every kTwoRangeBalanceSteps steps from the measured busy times of the ranges
  /// (environment MICROPLAST_DEM_BALANCE=0 keeps the even split); no number of the
  /// trajectory depends on the border. init() throws std::invalid_argument for two_ranges
  /// on more than 2 threads.
  void set_force_partition(ForcePartition p) { partition_ = p; }
  /// The partition init() or load() chose (shares or two_ranges).
  ForcePartition force_partition() const { return two_range_ ? ForcePartition::two_ranges : ForcePartition::shares; }
  /// Two-range partition: the first disk of range 1, the border entries each range
  /// computes again (range 0, range 1), and how often the border moved since init().
  std::size_t two_range_border() const { return two_border_; }
  std::pair<std::size_t, std::size_t> two_range_border_entries() const { return {mir_k_[0].size(), mir_k_[1].size()}; }
  std::int64_t two_range_rebalances() const { return two_rebalances_; }
  /// Two-range partition: the cache lines of disk data (8 disks each) of the other range that
  /// range 0 and range 1 read in their force passes (per array; the lines prefetched there,
  /// and the ones the owner writes with streaming stores in its integration).
  std::pair<std::size_t, std::size_t> two_range_foreign_lines() const { return {two_foreign_[0].size(), two_foreign_[1].size()}; }
  /// Two-range partition: the rows of range 0 / range 1 whose force pass drops a partner's
  /// force (kPassDrop: whole chunks of the sums that hold such a row; the others run without
  /// the select, kPassRows).
  std::pair<std::size_t, std::size_t> two_range_drop_rows() const;
  /// Two-range partition on 2 threads: the lines of its own disks range 0 / range 1 wrote
  /// with streaming stores in the last step's integration (those the other range read,
  /// whole in the range; per array).
  std::pair<std::int64_t, std::int64_t> two_range_streamed_lines() const {
    require_settled("two_range_streamed_lines");
    return {two_streamed_[0].v, two_streamed_[1].v};
  }
  /// Two-range partition: range 0's fraction of the work (list entries, border ones
  /// included), kTwoRangeMinFraction .. 1 - kTwoRangeMinFraction; the border moves to it
  /// now (after init()) or at init(). For tests and diagnostics: no number of the
  /// trajectory or of the sums depends on it. Throws std::invalid_argument out of range.
  void set_two_range_fraction(double f);
  bool two_range_balancing() const { return two_balance_; }
  /// Steps between two balance decisions of the two-range step, the least fraction of the
  /// work either range keeps, and the least move of the border (fraction of the disks).
  static constexpr int kTwoRangeBalanceSteps = 256;
  static constexpr double kTwoRangeMinFraction = 0.1;
  static constexpr double kTwoRangeBalanceMinMove = 0.0025;
  /// Particles in packing order (their index is their stable id).
  void init(std::vector<double> x, std::vector<double> y, std::vector<double> r,
            const Box& box, Boundary boundary, const Material& material, double dt,
            double skin, int threads);

  // ---- time step --------------------------------------------------------
  /// Stability limit of the time step for this material and scheme (see
  /// stability_limit()).
  double dt() const { return dt_; }
  /// Box edge rates (m/s) applied from the next step: walls move symmetrically
  /// (each wall at half the rate), a periodic cell deforms affinely.
  void set_box_rates(double lx_dot, double ly_dot) { lx_dot_ = lx_dot; ly_dot_ = ly_dot; }
  double lx_dot() const { return lx_dot_; }
  double ly_dot() const { return ly_dot_; }
  void set_friction(double mu) { material_.contact.friction = mu; }
  void set_wall_friction(double mu) { material_.wall_friction = mu; }
  /// Body force per unit mass (m/s^2), e.g. gravity; zero by default (the paper has none).
  void set_gravity(double gx, double gy) {
    require_settled("set_gravity");
    gx_ = gx;
    gy_ = gy;
  }
  /// Force-pass implementation (not part of a checkpoint; automatic by default).
  void set_force_kernel(ForceKernel k) { kernel_ = k; }
  ForceKernel force_kernel() const { return kernel_; }
  /// The pass step() runs: scalar or vectorised (automatic resolved for kernel_isa()).
  ForceKernel effective_force_kernel() const {
    if (kernel_ != ForceKernel::automatic) return kernel_;
    return isa_ == KernelIsa::x86_64_v4 ? ForceKernel::vectorised : ForceKernel::scalar;
  }
  /// Instruction-set level of the kernels (not part of a checkpoint; init() and load() set
  /// default_kernel_isa(), call this after them to override). Throws std::invalid_argument
  /// for a level kernel_isa_supported() refuses.
  void set_kernel_isa(KernelIsa isa);
  KernelIsa kernel_isa() const { return isa_; }
  /// Lock rotations (tests of sliding without rolling).
  void set_rotation_locked(bool locked) {
    require_settled("set_rotation_locked");
    rotation_locked_ = locked;
  }
  /// Sets the velocity of the disk with stable id `id`.
  void set_velocity(std::int32_t id, double vx, double vy, double omega);
  /// Adds the affine velocity field of the box strain rates (exx_dot, eyy_dot, 1/s) about the
  /// box centre to every disk (walls mode; a periodic cell's velocities are fluctuations):
  /// starting a strain-controlled stage with the disks already moving with the walls avoids
  /// the velocity jump at the platens (dashpot and inertia shock).
  void add_affine_velocity(double exx_dot, double eyy_dot);
  double friction() const { return material_.contact.friction; }
  /// Advances `n` steps. With `diagnose` the last step also fills the
  /// per-step diagnostics of measures(). `next`: what the caller does after this call
  /// (NextCall; the steps of one call always run as with NextCall::step between them).
  void step(std::int64_t n = 1, bool diagnose = false, NextCall next = NextCall::any);
  /// Whether the disks are already integrated for the next step (a step(..., NextCall::step)
  /// of the 2-thread two-range step between walls; the next step() goes on from there).
  bool integrated_ahead() const { return ahead_.on; }
  /// Steps since init() whose disks were integrated at the end of the step before, and whether
  /// this run may do so (environment MICROPLAST_DEM_AHEAD=0 turns it off; diagnostics).
  std::int64_t steps_integrated_ahead() const { return ahead_steps_; }
  bool integrates_ahead() const { return ahead_enabled_; }

  // ---- state ------------------------------------------------------------
  std::size_t size() const { return x_.size(); }
  const Box& box() const { return box_; }
  Boundary boundary() const { return boundary_; }
  const Material& material() const { return material_; }
  std::int64_t steps_done() const { return step_count_; }
  double time() const { return time_; }
  const Measures& measures() const { return m_; }
  double solid_area() const { return solid_area_; }
  double void_ratio() const { return box_.lx() * box_.ly() / solid_area_ - 1.0; }
  double mean_diameter() const { return mean_diameter_; }
  std::int64_t rebuilds() const { return rebuilds_; }
  /// Entries of the half neighbour list (pairs within r_i + r_j + skin at the last rebuild).
  std::size_t neighbour_entries() const { return col_.size(); }

  /// Stress of the specimen, compression positive: walls mode = wall stresses,
  /// periodic = Love-Weber average.
  double sigma_xx() const { return boundary_ == Boundary::walls ? m_.wall_sigma_xx : m_.lw_xx; }
  double sigma_yy() const { return boundary_ == Boundary::walls ? m_.wall_sigma_yy : m_.lw_yy; }

  /// Time average of the stresses since the last reset_stress_average() (one sample
  /// per step). With no sample yet it is the current state.
  struct MeanStress { double wall_xx, wall_yy, lw_xx, lw_yy, lw_xy; std::int64_t samples; };
  MeanStress mean_stress() const;
  void reset_stress_average() { avg_ = StressAverage{}; }

  /// Particles in packing order (id order).
  struct ParticleRow { double x, y, r, vx, vy, omega; };
  std::vector<ParticleRow> particles() const;
  /// Net force and torque on every disk from the last force computation, in id order
  /// (contacts, walls and gravity not included; N/m and N m/m).
  struct ParticleForce { double fx, fy, torque; };
  std::vector<ParticleForce> particle_forces() const;
  /// Contact history of every touching particle-particle pair, with the pair's stable ids
  /// (lower id first), sorted by ids.
  struct PairHistory { std::int32_t id_i, id_j; ContactHistory h; };
  std::vector<PairHistory> pair_histories() const;
  /// Particle-particle contacts of the current state (forces of the last step).
  std::vector<ContactRecord> contacts() const;
  /// Contact forces including walls, for VTU/pictures: segment ends and f_n.
  struct Segment { double x0, y0, x1, y1, f_n, f_t; };
  std::vector<Segment> contact_segments() const;

  /// Wall-clock seconds per phase of step() when profiling is on (microplast-dem-bench --profile).
  /// One thread: integrate, rebuild, forces (the whole step). Several threads (the step's
  /// one parallel region as without profiling): per thread the time it spent integrating
  /// its rows and in its force pass (thread_integrate[t], thread_forces[t]); region = wall
  /// time of the regions (fork to join, including the barrier waits), serial = the rest of
  /// the steps (box update, sums of the threads' measures, walls); rebuild = rebuilds.
  /// thread_wait[t]: time thread t waited at the barrier between its integration and its
  /// force pass.
  struct PhaseTimes {
    double integrate = 0, rebuild = 0, forces = 0;
    double region = 0, serial = 0;
    std::vector<double> thread_integrate, thread_forces, thread_wait;
    /// [thread][share] (threads > 1, the claimed step): seconds thread t spent integrating /
    /// computing the forces of share q, and how many times it did (session 12: what a share
    /// at a border between the threads costs against the thread's other shares)
    std::vector<std::vector<double>> share_integrate, share_forces;
    std::vector<std::vector<std::int64_t>> share_integrate_runs, share_force_runs;
    std::int64_t steps = 0;
  };
  /// Force shares (set_force_shares) each thread has computed since init() or load(), and
  /// their disks, summed over the force passes; with S > 1 the integration of the next step
  /// follows the same assignment. Always counted (one addition per claimed share).
  /// moved: shares whose thread changed from one force pass to the next, summed over the
  /// passes (each such share's disks and list entries move to another core's cache).
  struct ShareCounts {
    std::vector<std::int64_t> shares, disks;
    std::int64_t passes = 0;
    std::int64_t moved = 0;
  };
  ShareCounts share_counts() const;
  void set_profiling(bool on) { profiling_ = on; }
  /// Profiling only (threads > 1, set_profiling(true)): how the threads' shares of a step
  /// run, to separate what concurrency costs from what the partition costs
  /// (microplast-dem-bench --schedule; docs/dem_speed.md). Same arithmetic in every schedule.
  ///  concurrent  : the threads run their shares at the same time (what step() does)
  ///  alternating : one parallel region, one thread at a time, the others wait at a barrier:
  ///                the same data moves between the cores, but nothing runs concurrently
  ///  one_thread  : the calling thread runs every thread's share in turn (no region): the
  ///                same partition and buffers, no data moving between cores
  enum class ShareSchedule { concurrent, alternating, one_thread };
  void set_share_schedule(ShareSchedule s) { schedule_ = s; }
  /// Diagnostics (threads > 1, S > 1; microplast-dem-bench --assignment; docs/dem_speed.md,
  /// session 8): which thread computes which force share in step().
  ///  claimed            : (default) claimed at run time from both ends (ThreadTeam::run_step)
  ///  static_blocks      : share q on thread q * T / S, no claims (contiguous blocks: on 2
  ///                       threads one or, periodic, two borders between the threads)
  ///  static_interleaved : share q on thread q % T, no claims (every share border is a
  ///                       border between threads: the cost of the data the threads share
  ///                       at a border, multiplied)
  /// Which thread runs a share changes no number (the results depend on S only).
  enum class ShareAssignment { claimed, static_blocks, static_interleaved };
  void set_share_assignment(ShareAssignment a) { assignment_ = a; }
  /// The share partition of the current neighbour list (force_shares() > 1; diagnostics
  /// for microplast-dem-bench --profile): per share its disks, its list entries, the
  /// distinct disks of other shares its entries reach and the list entries that reach them.
  /// buffer_span: slots of this share's buffer that the owners add every step (session 8:
  /// one per foreign disk, = foreign_disks; sessions 6-7: the disk-index runs, gaps included).
  struct ThreadShare {
    std::size_t first_disk, disks, entries, foreign_disks, foreign_entries, buffer_span;
  };
  std::vector<ThreadShare> thread_shares() const;
  /// Whether the last rebuild ordered the cells column by column (force_shares() > 1 and a
  /// box wider than tall: the shares' stripes are cut across the longer side) instead of
  /// row by row (always with one share).
  bool column_stripes() const { return column_major_; }
  const PhaseTimes& phase_times() const { return phase_times_; }
  /// The thread team (threads > 1, after the first step; false / 0 before): whether its
  /// threads are pinned to CPUs (environment MICROPLAST_DEM_PIN=1 and an affinity mask with
  /// at least `threads` CPUs; else not pinned), the pause rounds a waiting thread spins
  /// before it sleeps on a futex (MICROPLAST_DEM_SPIN, default 4096 when the threads fit
  /// the cores, 64 when not), and how often a waiting thread went to sleep.
  bool threads_pinned() const;
  int team_spin_rounds() const;
  std::int64_t team_sleeps() const;
  /// Diagnostics and tests (threads > 1; session 10): while on, the team's worker threads take
  /// no part in the steps - as threads another process keeps off the CPU - and the calling
  /// thread does all of every step; off: they join again from the next step (or task) they
  /// see. Changes no number (which thread runs a share never does); without it a step only
  /// waits for a thread that holds a task in progress, never for one that has not arrived.
  void hold_team_workers(bool on);

  void save(std::ostream& out) const;
  void load(std::istream& in);

 private:
  template <bool Diag, bool Implicit>
  void compute_forces();
  template <bool Diag>
  void forces_start();
  template <bool Diag, bool Implicit>
  void force_share(std::size_t s, int t);  // (t: the thread that runs it, whose compact-list block it uses)
  template <bool Diag, bool Implicit>
  void forces_finish();
  template <bool Diag, bool Implicit>
  void step_one_region();
  template <bool Diag, bool Implicit>
  int step_task(int t, int kind, int first, int count);
  template <bool Diag, bool Implicit>
  void step_shares_scheduled();
  // What a force pass over a range of rows does with the force on an entry's partner j
  // (compute_pair_range): kPassPlain, into disk j; kPassSplit, into j or this share's buffer
  // slot (force_col_, shares_ > 1); kPassDrop (two-range partition, a range's rows), into j
  // when j lies in the range, else into an unused entry of the force gap - the partner's
  // range computes that entry again (kPassMirror: its border entries mir_k_, with its own
  // copy of the history mir_hist_, adding to its own disk only and to no sum); kPassRows
  // (session 21), a range's rows none of whose partners lies in the other range: into j, as
  // kPassPlain, with kPassDrop's sums per chunk (two_drop_runs_). fill_two_range.
  static constexpr int kPassPlain = 0, kPassSplit = 1, kPassDrop = 2, kPassMirror = 3, kPassRows = 4;
  template <bool Diag, bool Implicit>
  void compute_pair_range(std::size_t row_begin, std::size_t row_end, int mode, std::size_t block, Measures& acc);
  template <bool Diag, bool Implicit>
  void step_two_range(bool ahead);
  std::chrono::steady_clock::time_point profile_step_begin();
  void profile_step_end(ThreadTeam& tm, std::chrono::steady_clock::time_point t_region);
  template <bool Diag, bool Implicit>
  int two_range_task(int t, int kind, int first, int count);
  void two_range_transition();
  std::pair<std::size_t, std::size_t> two_range_rows(std::size_t q) const;  // range q's disks [lo, hi)
  template <bool Diag, bool Implicit>
  void two_range_forces(std::size_t q, int t);
  static constexpr std::size_t kNoBorder = ~std::size_t{0};
  void fill_two_range(std::size_t border = kNoBorder);
  template <bool Diag, bool Implicit, bool Periodic, bool Vectorised, int Mode>
  void compute_pair_range_impl(std::size_t row_begin, std::size_t row_end, std::size_t block, Measures& acc);
  // copies of compute_pair_range_impl per instruction-set level (kernel_isa())
  template <bool Diag, bool Implicit, bool Periodic, bool Vectorised, int Mode>
  void pair_range_generic(std::size_t row_begin, std::size_t row_end, std::size_t block, Measures& acc);
  template <bool Diag, bool Implicit, bool Periodic, bool Vectorised, int Mode>
  MICROPLAST_DEM_TARGET_V3 void pair_range_v3(std::size_t row_begin, std::size_t row_end, std::size_t block,
                                              Measures& acc);
  template <bool Diag, bool Implicit, bool Periodic, bool Vectorised, int Mode>
  MICROPLAST_DEM_TARGET_V4 void pair_range_v4(std::size_t row_begin, std::size_t row_end, std::size_t block,
                                              Measures& acc);
  // TwoRange: the Love-Weber and energy sums into the chunks (lw_chunk_[1]); record: the
  // normal force on each wall appended to wall_rec_[w] instead of summed (range 1 of the
  // two-range partition: forces_finish adds them after range 0's sums, in disk order)
  template <bool Diag, bool Implicit, bool TwoRange = false>
  void compute_wall_forces(Measures& acc, std::size_t first, std::size_t last, bool record = false);
  void integrate();
  struct CellMap { double xc, yc, sx, sy, xlo, xhi, ylo, yhi, lx, ly; };  // periodic cell after the step
  CellMap integrate_plan() const;
  // down: the disks from the last to the first (same numbers: the update is per disk)
  double integrate_share(std::size_t s, const CellMap& cm, bool down = false);
  double integrate_owned(int t, const CellMap& cm);
  void integrate_finish(const CellMap& cm, double dmax2);
  void size_thread_maxima();
  void count_share_run(int t, std::size_t q);
  // thread of share q under a fixed assignment (static_blocks: q T / S; static_interleaved:
  // q mod T), for the diagnostics' lock-step paths
  int fixed_share_owner(int q) const {
    return assignment_ == ShareAssignment::static_blocks ? q * threads_ / shares_ : q % threads_;
  }
  // (streamed: lines of 8 disks in [begin, end), ascending, whose x, y, vx, vy, w are written
  // with streaming stores - the two-range step's border lines, two_range_task; not with down.
  // part: all disks in order; only those outside the streamed lines (kIntegrateInterior); only
  // the streamed lines (kIntegrateBorder) - the step that integrates ahead, step_two_range)
  static constexpr int kIntegrateAll = 0, kIntegrateInterior = 1, kIntegrateBorder = 2;
  template <bool Implicit, bool Pending, bool Periodic>
  double integrate_range(std::size_t begin, std::size_t end, std::size_t share, const CellMap& cm, bool down,
                         const LineVector<std::int32_t>* streamed, int part);
  template <bool Implicit, bool Pending, bool Periodic>
  double integrate_range_isa(std::size_t begin, std::size_t end, std::size_t share, const CellMap& cm, bool down,
                             const LineVector<std::int32_t>* streamed = nullptr, int part = kIntegrateAll);
  template <bool Implicit, bool Pending, bool Periodic>
  double integrate_range_generic(std::size_t begin, std::size_t end, std::size_t share, const CellMap& cm, bool down,
                                 const LineVector<std::int32_t>* streamed, int part);
  template <bool Implicit, bool Pending, bool Periodic>
  MICROPLAST_DEM_TARGET_V3 double integrate_range_v3(std::size_t begin, std::size_t end, std::size_t share,
                                                     const CellMap& cm, bool down,
                                                     const LineVector<std::int32_t>* streamed, int part);
  template <bool Implicit, bool Pending, bool Periodic>
  MICROPLAST_DEM_TARGET_V4 double integrate_range_v4(std::size_t begin, std::size_t end, std::size_t share,
                                                     const CellMap& cm, bool down,
                                                     const LineVector<std::int32_t>* streamed, int part);
  void reduce_scratch();
  void maybe_rebuild();
  double rebuild_strain_margin() const;
  void fill_pair_meff();
  void fill_scratch_ranges();
  void size_share_buffers();
  void resize_force_arrays(std::size_t slots, std::size_t gap_at, std::size_t gap);
  void rebuild();
  void size_compact_list();
  // The two-range partition's Love-Weber and diagnostic sums, per chunk of
  // kTwoRangeChunkRows rows (contact pass and walls apart), folded per superchunk of
  // kTwoRangeSuperChunk chunks and then over the superchunks in order: the same sums
  // wherever the border lies (a chunk multiple), so that moving the border changes no number.
  struct Partial {
    double sxx = 0, syy = 0, sxy = 0, kxx = 0, kyy = 0, fsum = 0, epot = 0;
    void add(const Partial& p) { sxx += p.sxx; syy += p.syy; sxy += p.sxy; kxx += p.kxx; kyy += p.kyy; fsum += p.fsum; epot += p.epot; }
  };
  // Sums of one force pass over a thread's rows, added to its Measures at the end
  // (the same for both passes: Love-Weber sums in contact order, diagnostic extras).
  struct ContactPassSums : Partial {  // (the 7 running sums are the Partial's)
    std::int64_t sliding = 0;
    // (two-range partition: the sums of rows [chunk C, (chunk + 1) C) go to partials[chunk],
    // C = kTwoRangeChunkRows; flush() when the pass reaches a row at or after chunk_end)
    std::size_t chunk = 0, chunk_end = ~std::size_t{0};
    Partial* partials = nullptr;
    void start_chunks(std::size_t row, Partial* p);
    void flush(std::size_t row);
    // (inline: it is called per contact in the hot loop of every kernel copy)
    [[gnu::always_inline]] inline void add_love_weber(double dx, double dy, double Fx, double Fy,
                                                      std::uint32_t slides) {
      sxx += dx * Fx;
      syy += dy * Fy;
      sxy += 0.5 * (dx * Fy + dy * Fx);
      sliding += slides;
    }
    void add_to(Measures& acc, std::size_t contacts) const;
  };
  // Whether the disks are integrated for the next step (NextCall::step, step_two_range). A
  // copy of that state would step on a new team that never integrated it (a deadlock), and a
  // move would leave the worker writing into the moved-from arrays, so both are refused (the
  // header of NextCall forbids them): a copy or copy assignment throws std::logic_error, a
  // move ends the program with a message (moves are noexcept). The first data member, so that
  // the refusal comes before any other member is copied or assigned.
  struct AheadFlag {
    bool on = false;
    AheadFlag() = default;
    AheadFlag(const AheadFlag& o);
    AheadFlag(AheadFlag&& o) noexcept;
    AheadFlag& operator=(const AheadFlag& o);
    AheadFlag& operator=(AheadFlag&& o) noexcept;
  };
  AheadFlag ahead_;
  static constexpr std::size_t kTwoRangeChunkRows = 32, kTwoRangeSuperChunk = 8;
  std::vector<Partial> lw_chunk_[2], lw_super_[2];  // [0] contact passes, [1] walls
  bool superchunk_within(std::size_t g, std::size_t first_row, std::size_t last_row) const;
  void fold_superchunks(std::size_t first_row, std::size_t last_row);  // a range's complete superchunks
  Partial folded_sums(int which) const;             // over all superchunks (forces_finish)
  // diagnostic steps: range 1's contacts' terms and both ranges' wall terms, in order
  std::vector<Partial> two_rec_, two_wall_rec_[2];
  void record_two_range_terms(ContactPassSums& sums, const ContactPassSums& one);
  void start_range_chunks(ContactPassSums& sums, int which, std::size_t first, std::size_t last);
  struct TwoRangeTargets { bool second; std::size_t lo, span, trash; };
  TwoRangeTargets two_range_targets(std::size_t shift) const;
  /// One contact on a diagnostic step: list entry k, disks i and j, forces, branch vector,
  /// normal, overlap and tangential spring after the law.
  struct DiagnosticContact {
    std::size_t k, i, j;
    double f_n, f_t, dx, dy, nx, ny, overlap, spring;
  };
  void diagnose_contact(ContactPassSums& sums, const DiagnosticContact& c);
  template <bool Diag, bool Implicit, bool Periodic, int Mode>
  void contact_pass_scalar(std::size_t m, ContactPassSums& sums, std::size_t base, std::size_t shift);
  template <bool Diag, bool Implicit, bool Periodic, int Mode>
  void contact_pass_vectorised(std::size_t m, ContactPassSums& sums, std::size_t base, std::size_t shift);
  void permute(const std::vector<std::int32_t>& order);
  // an empty array whose elements start `colour` lines after a page boundary (CacheLineAllocator)
  template <class T>
  static LineVector<T> coloured(std::uint32_t colour) { return LineVector<T>(CacheLineAllocator<T>(colour)); }
  double pair_eta(double mi, double mj, double eta) const;

  // particles (SoA, cell order)
  // (the colours, CacheLineAllocator: the 16 arrays of the integration 4 lines apart, the
  // compact list's 18 in the lines between; coloured() below)
  LineVector<double> x_ = coloured<double>(0), y_ = coloured<double>(4), vx_ = coloured<double>(8),
                     vy_ = coloured<double>(12), w_ = coloured<double>(16), r_ = coloured<double>(2),
                     m_inv_ = coloured<double>(56), i_inv_ = coloured<double>(60), mass_ = coloured<double>(48),
                     inertia_ = coloured<double>(52);
  // force, torque, implicit damping sums: fx_, fy_, tq_, pr_ of force_stride_ entries and pd_
  // of three sections of it (pxx, pyy, pxy): the disks, then (shares_ > 1) the compact
  // buffer slots of the shares (fill_scratch_ranges)
  LineVector<double> fx_ = coloured<double>(20), fy_ = coloured<double>(24), tq_ = coloured<double>(28),
                     pd_ = coloured<double>(32), pr_ = coloured<double>(36);
  std::size_t force_stride_ = 0;
  // Session 13: on 2 threads the force entries of the disks from force_gap_at_ on (the first
  // disk of thread 1's home range, share S/2) sit force_gap_ = kForceGapEntries entries
  // further on, 4 KiB of unused entries between the two home ranges in fx_, fy_, tq_, pr_
  // and each section of pd_ (the buffer slots after them move likewise): thread 0's streams
  // over share S/2 - 1 then end in the gap, not in the first lines of share S/2 (its
  // prefetcher pulled them to its core every step; docs/dem_speed.md, session 13). No
  // number depends on where an entry lives. force_index(i): the entry of disk i.
  static constexpr std::size_t kForceGapEntries = CacheLineAllocator<double>::kGuardBytes / sizeof(double);
  std::size_t force_gap_at_ = ~std::size_t{0}, force_gap_ = 0;
  static constexpr std::size_t gapped_index(std::size_t i, std::size_t gap_at, std::size_t gap) {
    return i >= gap_at ? i + gap : i;
  }
  std::size_t force_index(std::size_t i) const { return gapped_index(i, force_gap_at_, force_gap_); }
  void set_force_layout_plain() { force_gap_at_ = ~std::size_t{0}; force_gap_ = 0; }
  LineVector<std::int32_t> id_;
  LineVector<std::int32_t> ncontact_;          // diagnostics only
  LineVector<ContactHistory> wall_hist_;       // 4 per particle
  LineVector<double> wall_fn_, wall_ft_;       // 4 per particle, last forces (for output)
  // half neighbour list (CSR over particles)
  LineVector<std::int32_t> row_, col_;
  LineVector<ContactHistory> hist_;
  LineVector<double> pair_fn_, pair_ft_;       // last forces per list entry
  LineVector<double> pair_meff_;               // effective mass per entry (mass_proportional; 1 if absolute)
  LineVector<double> pair_eta_n_, pair_eta_s_;  // dashpot coefficients per entry
  // The compact contact list (session 14): the force pass runs passes 1-3 block by block,
  // kContactBlockEntries list entries at a time, and keeps the touching ones of a block in
  // the calling thread's block of these arrays (thread t: slots from t * kContactBlockStride;
  // up to kContactBlockEntries + 7 slots are used - the touching entries carried over from
  // the previous block first, session 15 - and the rest of the stride is a gap, so that one
  // thread's streams do not run into the next block). Until session 13 every share had a
  // slice as long as its list entries: the arrays (17 x 8 bytes per entry, 1.7 MB for the
  // 5651-disk specimen) were written and read back once per step, and on one thread they
  // did not stay in the core's cache.
  static constexpr std::size_t kContactBlockStride =
      kContactBlockEntries + CacheLineAllocator<double>::kGuardBytes / sizeof(double);
  LineVector<std::int32_t> act_;               // touching entries of the block
  LineVector<double> act_dx_ = coloured<double>(1), act_dy_ = coloured<double>(5);  // their branch vectors (pass 1 -> pass 2)
  // compact contact list of the vectorised pass (structure of arrays, slot c = c-th touching
  // entry of the block)
  LineVector<std::int32_t> act_i_, act_j_;     // the two disks
  LineVector<double> act_s_ = coloured<double>(9);  // tangential spring in (pass 1) and out (pass 2)
  LineVector<double> act_rs_ = coloured<double>(13), act_dvx_ = coloured<double>(17), act_dvy_ = coloured<double>(21),
                     act_wi_ = coloured<double>(25), act_wj_ = coloured<double>(29),
                     act_meff_ = coloured<double>(33);  // r_i + r_j,
                                                // relative velocity, w_i r_i, w_j r_j, m_eff (gathered by pass 1)
  LineVector<double> act_sl_ = coloured<double>(37);  // sliding flag out (0 or 1)
  LineVector<double> act_fx_ = coloured<double>(41), act_fy_ = coloured<double>(45), act_ft_ = coloured<double>(49),
                     act_fn_ = coloured<double>(53);  // force on j, f_t, f_n
  LineVector<double> act_pxx_ = coloured<double>(57), act_pyy_ = coloured<double>(61), act_pxy_ = coloured<double>(3),
                     act_ps_ = coloured<double>(7);  // implicit dashpot terms
  ForceKernel kernel_ = ForceKernel::automatic;
  KernelIsa isa_ = KernelIsa::generic;
  LineVector<std::int32_t> row_of_;            // first disk (row) of every entry
  LineVector<double> x0_, y0_;                 // positions at last rebuild
  Box box0_;                                    // box at last rebuild

  Box box_;
  Boundary boundary_ = Boundary::walls;
  Material material_;
  double dt_ = 0, skin_ = 0, r_max_ = 0, solid_area_ = 0, mean_diameter_ = 0;
  double lx_dot_ = 0, ly_dot_ = 0;
  double gx_ = 0, gy_ = 0;
  bool rotation_locked_ = false;
  LineVector<std::int32_t> pos_of_id_;
  LineVector<double> ux_ = coloured<double>(40), uy_ = coloured<double>(44);  // displacement since the last rebuild
  double max_disp2_ = 0;
  std::vector<std::size_t> split_;              // share row ranges (shares_ + 1 entries)
  // compact share buffers (fill_scratch_ranges): share s's slots c = 0 .. slot_off_[s+1] -
  // slot_off_[s] hold the forces on disk slot_disk_[slot_off_[s] + c] (ascending); entry_slot_[k]:
  // the slot of entry k's foreign partner
  LineVector<std::int32_t> slot_disk_;
  std::vector<std::size_t> slot_off_;
  LineVector<std::int32_t> entry_slot_;
  // session 9: the buffers live in the tails of the force arrays - share s's slot c is entry
  // disks + buffer_off_[s] + c (runs padded to 8 slots); force_col_[k] = where entry k adds
  // the force on its partner: col_[k] (own share) or its slot
  std::vector<std::size_t> buffer_off_;
  LineVector<std::int32_t> force_col_;
  // the runs of the other shares' buffers that fall into share s's disks, source share
  // ascending: incoming_[incoming_off_[s] .. incoming_off_[s+1]) (fill_scratch_ranges)
  struct IncomingRun { std::size_t source, begin, end; };  // slots [begin, end) of share source's buffer
  std::vector<IncomingRun> incoming_;
  std::vector<std::size_t> incoming_off_;
  std::vector<int> share_owner_;                // thread that ran share s in the last force pass
  // per-thread counters of share_counts() on cache lines of their own (each thread adds to
  // its entry every force pass; session 8: the two entries of a plain vector shared a line)
  struct alignas(64) ThreadShareCount { std::int64_t shares = 0, disks = 0, moved = 0; };
  std::vector<ThreadShareCount> thread_share_counts_;
  std::int64_t share_passes_ = 0;
  int shares_ = 1, shares_request_ = 0;
  // per-thread values on cache lines of their own (each thread writes its entry every step)
  struct alignas(64) ThreadDouble { double v = 0; };
  struct alignas(64) ThreadCount { std::int64_t v = 0; };
  struct alignas(64) ThreadMeasures : Measures {};
  std::vector<ThreadDouble> dmax_part_;         // per thread: largest squared displacement of the step
  std::vector<ThreadMeasures> part_;
  // the step of step_one_region (session 10): per share the largest squared displacement of
  // its integration (whichever thread ran it), the box map and strain margin of the step,
  // the maximum the transition found
  std::vector<double> dmax_share_;
  CellMap step_cm_{};
  double step_margin_ = 0, step_dmax2_ = 0;
  struct alignas(64) ProfileSeconds { double integrate = 0, forces = 0; };  // per thread, one step (profiling)
  std::vector<ProfileSeconds> prof_thread_;
  bool scratch_pending_ = false;
  double m_eff_ref_ = 1;
  int threads_ = 1;
  std::int64_t step_count_ = 0, rebuilds_ = 0;
  double time_ = 0;
  Measures m_;
  StressAverage avg_;
  bool profiling_ = false;
  bool column_major_ = false;  // cell order of the last rebuild (column_stripes())
  // the two-range partition (fill_two_range): range 0 rows [0, two_border_), range 1 the rest
  ForcePartition partition_ = ForcePartition::automatic;
  bool two_range_ = false, two_balance_ = false;
  std::size_t two_border_ = 0;
  LineVector<std::int32_t> mir_k_[2];          // range q's border entries: the other range's rows, partner in q
  LineVector<ContactHistory> mir_hist_;        // the ranges' copies of their histories (indexed by entry)
  std::vector<double> wall_rec_[4];
  ThreadMeasures two_part_[2];
  ThreadDouble two_busy_[2];                   // busy seconds of each range since the last balance
  ThreadDouble two_dmax_[2];                   // largest squared displacement of each range's integration
  LineVector<std::int32_t> two_foreign_[2];    // lines of the other range's disks a range reads
  // the rows of range q that drop a partner's force (kPassDrop), as [begin, end) pairs of whole
  // chunks of the sums, ascending; its other rows run as kPassRows (two_range_forces)
  std::vector<std::size_t> two_drop_runs_[2];
  ThreadCount two_streamed_[2];                // lines range q wrote with streaming stores in its last integration
  bool ahead_enabled_ = true;  // (the integration ahead: ahead_, above)
  std::int64_t ahead_steps_ = 0;
  // throws std::logic_error naming `what` while ahead_ (the disks are those of the next step)
  void require_settled(const char* what) const;
  void prefetch_disk_lines(const LineVector<std::int32_t>& lines) const;
  int two_steps_ = 0;
  std::int64_t two_rebalances_ = 0;
  double two_frac_ = 0.5;                      // range 0's fraction of the work
  double two_frac_set_ = 0.5;                  // (set_two_range_fraction: the start of init())
  void rebalance_two_range();
  ThreadTeamHandle team_;
  ThreadTeam& team();
  ShareSchedule schedule_ = ShareSchedule::concurrent;
  ShareAssignment assignment_ = ShareAssignment::claimed;
  PhaseTimes phase_times_;
};

/// Largest stable time step of the scheme for this material and disk-size set
/// (radii given), from critical_omega_dt():
///  - per contact pair type (small-small, small-large, large-large), normal
///    (m_eff) and tangential (m_eff/3, rolling disks) oscillators with their dashpots;
///  - a disk of the smallest mass held by `z` contacts (stiffness z k_n, dashpot
///    z eta_n), the multi-contact limit that makes explicit dashpots unstable.
struct StabilityLimit {
  double dt_max;
  std::string governing;  ///< which oscillator sets it
};
StabilityLimit stability_limit(const Material& mat, double r_min, double r_max, int z = 4);

/// Delta t_c = 2 sqrt(m/k_n) of the smallest disk (paper, Table 1 footnote).
double critical_time_step(const Material& mat, double r_min);

}  // namespace microplast::dem
