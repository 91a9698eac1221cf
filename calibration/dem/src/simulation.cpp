#include "microplast/dem/simulation.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <istream>
#include <numbers>
#include <optional>
#include <ostream>
#include <stdexcept>
#include <string>
#include <thread>
#include <type_traits>
#include <utility>

#include "microplast/support/error.hpp"
#include "microplast/support/format.hpp"

#if defined(__linux__)
#include <pthread.h>
#include <sched.h>
#endif

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#endif

namespace microplast::dem {

// ---------------------------------------------------------------------------
// thread team: persistent workers, released and joined through flags
// ---------------------------------------------------------------------------

namespace {
// An integer environment variable of the DEM team (MICROPLAST_DEM_SPIN, _SHARES):
// nullopt when unset or empty, the value when it lies in lo..hi, else an input error
// naming the variable, what it sets and the range.
std::optional<long> integer_from_environment(const char* name, long lo, long hi, const char* what) {
  const char* env = std::getenv(name);
  if (env == nullptr || *env == '\0') return std::nullopt;
  char* end = nullptr;
  const long v = std::strtol(env, &end, 10);
  if (end == env || *end != '\0' || v < lo || v > hi)
    throw InputError("environment", name,
                     std::string(what) + ", " + std::to_string(lo) + ".." + std::to_string(hi) + " (got '" + env + "')");
  return v;
}

// A switch in the environment: 0/off, 1/on, unset or empty = on; anything else is an input
// error naming the variable.
bool switch_from_environment(const char* name) {
  const char* env = std::getenv(name);
  if (env == nullptr || *env == '\0') return true;
  const std::string v = env;
  if (v == "1" || v == "on") return true;
  if (v == "0" || v == "off") return false;
  throw InputError("environment", name, "0, off, 1 or on (got '" + v + "')");
}
// MICROPLAST_DEM_BALANCE: whether the two-range step moves its border towards the faster
// thread (Simulation::rebalance_two_range).
bool balance_from_environment() { return switch_from_environment("MICROPLAST_DEM_BALANCE"); }
// MICROPLAST_DEM_AHEAD: whether the 2-thread two-range step between walls integrates the next
// step's disks at the end of a step (NextCall::step; session 22).
bool ahead_from_environment() { return switch_from_environment("MICROPLAST_DEM_AHEAD"); }

inline void cpu_relax() {
#if defined(__x86_64__) || defined(__i386__)
  _mm_pause();
#endif
}
// A counter that threads wait on: spin for a while, then sleep in std::atomic::wait (a
// futex), so that a team on a busy or oversubscribed machine does not take the core the
// awaited thread needs. `sleepers` lets the publisher skip the wake-up call when nobody
// sleeps (seq_cst on both sides: either the waiter sees the new value before it sleeps or
// the publisher sees the sleeper).
struct alignas(64) WaitFlag {
  std::atomic<std::uint32_t> value{0};
  alignas(64) std::atomic<int> sleepers{0};
  // how often a waiter went to sleep (relaxed, only on the slow path; diagnostics)
  alignas(64) std::atomic<std::int64_t> sleeps{0};
  template <class Pred>
  std::uint32_t await(Pred done, int spins) {
    std::uint32_t v = value.load(std::memory_order_acquire);
    for (int k = 0; !done(v) && k < spins; ++k) {
      cpu_relax();
      v = value.load(std::memory_order_acquire);
    }
    if (done(v)) return v;
    sleeps.fetch_add(1, std::memory_order_relaxed);
    sleepers.fetch_add(1, std::memory_order_seq_cst);
    v = value.load(std::memory_order_seq_cst);
    while (!done(v)) {
      value.wait(v, std::memory_order_seq_cst);
      v = value.load(std::memory_order_seq_cst);
    }
    sleepers.fetch_sub(1, std::memory_order_seq_cst);
    return v;
  }
  void wake() {
    if (sleepers.load(std::memory_order_seq_cst) > 0) value.notify_all();
  }
};
}  // namespace

/// Threads 1..T-1 wait for a task between steps. run_step() runs one step of the DEM as
/// claimable tasks (below); run() hands every thread one function and returns when all are
/// done, with barrier() a sense-reversing barrier over the T threads inside run() - used
/// only by the profiling schedules (Simulation::step_shares_scheduled). Every flag sits on
/// its own cache line. What the flags cost on this VM: docs/dem_speed.md.
class ThreadTeam {
 public:
  explicit ThreadTeam(int threads)
      : size_(threads), options_(team_options_from_environment()),
        // more threads than cores: spin briefly, the awaited thread needs the core
        spins_(options_.spins >= 0 ? options_.spins
               : static_cast<unsigned>(threads) <= std::max(1u, std::thread::hardware_concurrency()) ? 4096 : 64) {
    if (options_.pin) pin_master();
    for (int t = 1; t < size_; ++t) workers_.emplace_back([this, t] { work(t); });
  }
  ~ThreadTeam() {
    stop_.store(true, std::memory_order_relaxed);
    hold_workers(false);  // (a held worker sleeps on held_, not on the epoch)
    epoch_.value.fetch_add(1, std::memory_order_seq_cst);
    epoch_.value.notify_all();
    for (auto& w : workers_) w.join();
    unpin_master();
  }
  ThreadTeam(const ThreadTeam&) = delete;
  ThreadTeam& operator=(const ThreadTeam&) = delete;
  int size() const { return size_; }
  bool pinned() const { return pinned_; }
  int spins() const { return spins_; }
  std::int64_t sleeps() const {
    return epoch_.sleeps.load(std::memory_order_relaxed) + done_.sleeps.load(std::memory_order_relaxed) +
           gen_.sleeps.load(std::memory_order_relaxed) + phase_.sleeps.load(std::memory_order_relaxed) +
           head_[0].sleeps.load(std::memory_order_relaxed) + head_[1].sleeps.load(std::memory_order_relaxed) +
           ahead_[0].sleeps.load(std::memory_order_relaxed) + ahead_[1].sleeps.load(std::memory_order_relaxed);
  }
  template <class F>
  void run(F& body) {
    fn_ = [](void* f, int t) { (*static_cast<F*>(f))(t); };
    ctx_ = &body;
    done_.value.store(0, std::memory_order_relaxed);
    task_.store(std::uint64_t{epoch_.value.load(std::memory_order_relaxed) + 1} << 8, std::memory_order_relaxed);
    epoch_.value.fetch_add(1, std::memory_order_seq_cst);
    epoch_.wake();
    body(0);
    const std::uint32_t all = static_cast<std::uint32_t>(size_ - 1);
    done_.await([all](std::uint32_t v) { return v == all; }, spins_);
  }
  void barrier() {
    const std::uint32_t gen = gen_.value.load(std::memory_order_acquire);
    if (arrived_.fetch_add(1, std::memory_order_acq_rel) == size_ - 1) {
      arrived_.store(0, std::memory_order_relaxed);
      gen_.value.store(gen + 1, std::memory_order_seq_cst);
      gen_.wake();
      return;
    }
    gen_.await([gen](std::uint32_t v) { return v != gen; }, spins_);
  }
  // ---- session 10: the step as claimable tasks (Simulation::step_one_region) ----------
  // A step has two phases of `total` tasks each (integrate share q; force pass of share q),
  // taken through tickets by whichever team thread is there, and one transition between them
  // (the rebuild decision and the rebuild), run by the thread that completes the last
  // integration. No thread waits for another that holds no task: a worker that has not
  // joined the step yet (descheduled, asleep) leaves its part to the others - the calling
  // thread alone does the whole step if it must - and joins where it arrives. The only waits
  // are for a task in progress (the transition needs every integration; the end of the step
  // every force pass). Which thread runs a task changes no number (the shares' arithmetic
  // and its order of additions are fixed by the partition), so the results stay those of
  // the 16-share step on any number of threads.
  // The ticket words hold the step's serial (the epoch), the number of tasks and the tickets
  // taken from the bottom (lo) and from the top (hi): a claim is a compare-exchange that
  // fails once the step is over, so a late thread never takes a task of a later step for
  // one of its own, and it touches the step's data (ctx) only while it holds a task - the
  // step cannot end before that task is done.
  // Session 22 (2 threads, the two-range step that integrates ahead, Simulation::step_two_range):
  // a step whose disks were integrated at the end of the step before has no integration
  // phase (skip_integration: the force tickets open at once); with `ahead` a force task is
  // kForcesHead (the range's force pass), kIntegrateInterior (the integration of its disks that
  // the other range does not read) and, once the other range's head is done, kIntegrateTail
  // (the rest; claim_ahead).
  enum StepKind : int { kIntegrate = 0, kTransition = 1, kForces = 2, kIntegrateFixed = 3, kForcesFixed = 4, kIntegrateDown = 5,
                        kForcesHead = 6, kIntegrateInterior = 7, kIntegrateTail = 8 };
  using StepFn = int (*)(void* ctx, int t, int kind, int first, int count);
  struct StepFlags { bool fixed = false, profiling = false, skip_integration = false, ahead = false; };
  struct alignas(64) Word { std::atomic<std::uint64_t> v{0}; };  // a ticket word on its own line
  // Runs one step (calling thread = thread 0): returns when every force pass is done (with
  // flags.ahead also thread 0's integration of the next step; the worker's may still run, until
  // await_ahead). On 2 threads, `split` = the shares thread 0 computed in the last force pass
  // ([0, split); thread 1 had [split, total)): each thread first takes the tasks of its own range, one at a time,
  // from a ticket word of its own (a compare-exchange on a line that stays in its core while
  // the other thread is busy with its range), then those left in the other's range from the
  // end its owner reaches last (claim_phase); the ranges follow the faster core. A share is
  // integrated and computed where it was computed the step before, except after thread 0
  // took j force tasks from thread 1's range: it takes them from the top, but its next range
  // is [0, split) - a count - so the j shares above its old border move to it and the j it
  // took move back to thread 1 (docs/dem_speed.md, session 14, Left).
  void run_step(StepFn fn, void* ctx, int total, int split, StepFlags flags) {
    step_fn_ = fn;
    step_ctx_ = ctx;
    const std::uint32_t s = epoch_.value.load(std::memory_order_relaxed) + 1;
    idone_.store(0, std::memory_order_relaxed);
    fdone_.store(0, std::memory_order_relaxed);
    phase_.value.store(phase_value(s, 0), std::memory_order_relaxed);
    const unsigned n = static_cast<unsigned>(total), k = static_cast<unsigned>(std::clamp(split, 0, total));
    total_ = total;
    split_ = k;
    if (size_ == 2) {
      // (skip_integration: the force tickets open; nobody claims an integration ticket)
      const bool open = flags.skip_integration;
      itk_[0].v.store(pack(s, k, 0, 0), std::memory_order_relaxed);
      itk_[1].v.store(pack(s, n, k, 0), std::memory_order_relaxed);
      ftk_[0].v.store(pack(s, k, open ? 0 : kClosed, 0), std::memory_order_relaxed);
      ftk_[1].v.store(pack(s, n, open ? k : kClosed, 0), std::memory_order_relaxed);
      if (open) phase_.value.store(phase_value(s, 1), std::memory_order_relaxed);
    } else {
      itk_[0].v.store(pack(s, n, 0, 0), std::memory_order_relaxed);
      ftk_[0].v.store(pack(s, n, kClosed, 0), std::memory_order_relaxed);
    }
    task_.store((std::uint64_t{s} << 8) | 1u | (flags.fixed ? 2u : 0u) | (flags.profiling ? 4u : 0u) |
                    (flags.skip_integration ? 8u : 0u) | (flags.ahead ? 16u : 0u),
                std::memory_order_relaxed);
    epoch_.value.fetch_add(1, std::memory_order_seq_cst);  // publishes all of the above
    epoch_.wake();
    participate(0, s, flags);
    const std::uint32_t end = phase_value(s, 2);
    phase_.await([end](std::uint32_t v) { return v == end; }, spins_);
  }
  // Diagnostics and tests (Simulation::hold_team_workers): while on, the workers take no
  // part in steps - as threads that another process keeps off the CPU - and the calling
  // thread does every task; run() tasks are not held (they need every thread).
  void hold_workers(bool on) {
    held_.value.store(on ? 1u : 0u, std::memory_order_seq_cst);
    held_.wake();
  }
  // seconds thread t waited for the transition since the last call (profiling)
  double take_wait(int t) { return wait_s_[static_cast<std::size_t>(t)].v.exchange(0.0, std::memory_order_relaxed); }
  std::int64_t step_sleeps() const { return phase_.sleeps.load(std::memory_order_relaxed); }

 private:
  void work(int t) {
#if defined(__linux__)
    if (!pin_cpus_.empty()) pin_calling_thread(pin_cpus_[static_cast<std::size_t>(t)]);
#endif
    std::uint32_t seen = 0;
    for (;;) {
      seen = epoch_.await([seen](std::uint32_t v) { return v != seen; }, spins_);
      if (stop_.load(std::memory_order_relaxed)) return;
      // what the epoch is (written before it): a task every thread must run (run()), or a
      // step (run_step); a step that is already over is skipped (its tag is older)
      const std::uint64_t task = task_.load(std::memory_order_acquire);
      if (static_cast<std::uint32_t>(task >> 8) != seen) continue;
      if (task & 1u) {
        if ((task & 2u) == 0 && held_.value.load(std::memory_order_relaxed) != 0)  // (fixed: never held)
          held_.await([](std::uint32_t v) { return v == 0; }, 0);
        participate(t, seen, StepFlags{(task & 2u) != 0, (task & 4u) != 0, (task & 8u) != 0, (task & 16u) != 0});
        continue;
      }
      fn_(ctx_, t);
      done_.value.fetch_add(1, std::memory_order_seq_cst);
      done_.wake();
    }
  }
  // ticket words: serial (31 bits) | total (11) | lo (11) | hi (11); lo = kClosed: the force
  // tickets before the transition
  static constexpr unsigned kClosed = 0x7ff;
  static constexpr std::uint64_t pack(std::uint32_t s, unsigned total, unsigned lo, unsigned hi) {
    return (std::uint64_t{s & 0x7fffffffu} << 33) | (std::uint64_t{total} << 22) | (std::uint64_t{lo} << 11) | hi;
  }
  // the fields of a ticket word; `open`: it belongs to step s and has tasks left to take
  struct Tickets {
    bool open;
    unsigned total, lo, hi;
  };
  static constexpr Tickets unpack(std::uint64_t w, std::uint32_t s) {
    const unsigned total = static_cast<unsigned>(w >> 22) & 0x7ffu, lo = static_cast<unsigned>(w >> 11) & 0x7ffu,
                   hi = static_cast<unsigned>(w) & 0x7ffu;
    return {(w >> 33) == (s & 0x7fffffffu) && lo != kClosed && lo + hi < total, total, lo, hi};
  }
  static constexpr std::uint32_t phase_value(std::uint32_t s, std::uint32_t phase) { return s * 4u + phase; }
  // Claims from ticket word w of step s, from the top or the bottom of its interval
  // [lo, total - hi): `chunk` tasks, or (chunk 0) a quarter of what is left per thread, at
  // least one. {first task, count}; count 0: none left, the word is closed, or the step is
  // over.
  struct Claim { int first = 0, count = 0; };
  Claim claim_tasks(std::atomic<std::uint64_t>& w, std::uint32_t s, bool top, unsigned chunk) {
    std::uint64_t cur = w.load(std::memory_order_acquire);
    for (;;) {
      const auto [open, total, lo, hi] = unpack(cur, s);
      if (!open) return {};  // another step's word, closed, or nothing left
      const unsigned left = total - lo - hi;
      const unsigned got = std::min(left, chunk > 0 ? chunk : std::max(1u, left / (2u * static_cast<unsigned>(size_))));
      const std::uint64_t next = top ? pack(s, total, lo, hi + got) : pack(s, total, lo + got, hi);
      if (w.compare_exchange_weak(cur, next, std::memory_order_acq_rel, std::memory_order_acquire))
        return {static_cast<int>(top ? total - hi - got : lo), static_cast<int>(got)};
    }
  }
  // Session 12: before thread t takes an integration task of the other thread's range (2
  // threads), it lets the other finish its own range while that thread is at work in it.
  // A stolen integration moves the share's disk data (~15 arrays, ~700 lines of a 366-disk
  // share) to the stealing core and, for the force pass that follows on its owner, back:
  // per-share times (microplast-dem-bench --profile) showed thread 0 integrating thread 1's
  // last share in 82 % of the steps, at 3.5-4 us against 0.7-1.3 us for that share's
  // owner, and the owner's force pass of it 3.5 us slower. Waiting here costs at most the
  // rest of one integration task (0.7-5 us). "At work": the other has claimed a task of its
  // range in this step; a thread that has not (descheduled, asleep) is not waited for, and
  // one that makes no claim for kIntegrationHoldRounds pause rounds (~10 us on this VM,
  // twice the longest integration task) is given up on - so a thread the scheduler takes
  // off its core mid-range still leaves its tasks to the other (session 10's rule); false
  // then, and the caller takes the rest without holding again in this phase (else each of
  // up to S/2 steals would wait its own hold). Which thread integrates a share changes no
  // number.
  static constexpr int kIntegrationHoldRounds = 512;
  bool hold_off_integration(const std::atomic<std::uint64_t>& other, std::uint32_t s) const {
    // (not arrived: the other has claimed nothing from the top of its range, where each
    // thread's integration starts, claim_phase)
    std::uint64_t seen = other.load(std::memory_order_acquire);
    for (int idle = 0; idle < kIntegrationHoldRounds;) {
      const Tickets k = unpack(seen, s);
      const bool arrived = k.hi != 0;
      if (!k.open || !arrived) return true;  // step over / nothing left, or not arrived
      cpu_relax();
      const std::uint64_t now = other.load(std::memory_order_acquire);
      if (now != seen) {
        seen = now;
        idle = 0;
      } else {
        ++idle;
      }
    }
    return false;
  }
  // The tasks of one phase thread t takes (kind: kIntegrate or kForces); how many. 2 threads:
  // its own range one at a time, then the other's (run_step); more threads: one word,
  // ascending, chunks shrinking as the tasks run out.
  template <class Done>
  int claim_phase(Word* w, int t, std::uint32_t s, int kind, Done&& done) {
    int mine = 0;
    if (size_ == 2) {
      // Session 14: both threads go the same way, half the shares apart. Each integrates its
      // own range from the top down (each share from its last disk down, kIntegrateDown) and
      // then computes its forces from the bottom up, starting with the share it integrated
      // last; the other's range it takes from the end its owner reaches last (the
      // integration: from the bottom, ascending; the force pass: from the top). So the two
      // threads are never at work on neighbouring shares at the same time, except in a
      // stolen task: a share's force pass reads the first disks of the next share (its
      // buffer's partners) and the integration of those disks reads that buffer, and both
      // now happen long after the other thread last wrote them. Until session 13 thread 0's
      // force pass went up and thread 1's down, so both ended at the border between their
      // ranges at the same time, and thread 1's last share took 12.6-15.6 us against 9.5-10.5
      // for its others (docs/dem_speed.md, session 14: 0.972 and 0.984 of the time).
      const bool integrating = kind != kForces;
      bool given_up = false;  // (once the other thread made no claim within the hold, it is not waited for again)
      for (int r = 0; r < 2; ++r)
        for (;;) {
          const bool top = (r == 0) == integrating;  // own range: integration from the top, forces from the bottom
          if (integrating && r == 1 && !given_up) given_up = !hold_off_integration(w[1 - t].v, s);
          const Claim c = claim_tasks(w[r == 0 ? t : 1 - t].v, s, top, 1);
          if (c.count == 0) break;
          step_fn_(step_ctx_, t, integrating && r == 0 ? kIntegrateDown : kind, c.first, c.count);
          mine += c.count;
          done(c.count);
        }
      return mine;
    }
    for (;;) {
      const Claim c = claim_tasks(w[0].v, s, false, 0);
      if (c.count == 0) return mine;
      step_fn_(step_ctx_, t, kind, c.first, c.count);
      mine += c.count;
      done(c.count);
    }
  }
  // Session 22: the force phase of a step that integrates ahead (2 threads; flags.ahead). Thread
  // t takes its own range and then, if it is still untaken, the other's, as claim_phase. A
  // taken range q runs kForcesHead (its force pass; head_[q] = s then says that it has read the
  // other range's disks) and counts as done: the step ends when both force passes are done, so
  // thread 0 goes on to the serial end while the integration continues. Then each taken range
  // integrates its disks for the next step: kIntegrateInterior (those the other range does not
  // read), and, once the other range's head is done, kIntegrateTail (those it reads); ahead_[q]
  // = s says that range q is integrated (await_ahead, before anything of the next step touches
  // the disks). Thread 0 integrates its range before its run_step returns, thread 1 meanwhile
  // (its integration overlaps thread 0's serial end). The waits cannot deadlock: a thread waits
  // only for a head another thread has taken (the ticket it failed to get), and no head waits.
  // Profiling: a range counts as done after its integration (the profile of the step reads the
  // threads' times when it ends). Called once the force tickets are open (participate).
  template <class Done>
  void claim_ahead(int t, std::uint32_t s, bool profiling, Done&& done) {
    int taken[2];
    int nt = 0;
    for (int r = 0; r < 2; ++r) {
      const Claim c = claim_tasks(ftk_[r == 0 ? t : 1 - t].v, s, r == 1, 1);
      if (c.count == 0) continue;
      step_fn_(step_ctx_, t, kForcesHead, c.first, 1);
      head_[c.first].value.store(s, std::memory_order_seq_cst);
      head_[c.first].wake();
      if (!profiling) done(1);
      taken[nt++] = c.first;
    }
    for (int k = 0; k < nt; ++k) {
      const int q = taken[k];
      step_fn_(step_ctx_, t, kIntegrateInterior, q, 1);
      head_[1 - q].await([s](std::uint32_t v) { return v == s; }, spins_);
      step_fn_(step_ctx_, t, kIntegrateTail, q, 1);
      ahead_[q].value.store(s, std::memory_order_seq_cst);
      ahead_[q].wake();
      if (profiling) done(1);
    }
  }

 public:
  // (calling thread, after a step that integrated ahead, before anything touches the disks)
  // waits until both ranges of the last step are integrated (claim_ahead)
  void await_ahead() {
    const std::uint32_t s = epoch_.value.load(std::memory_order_relaxed);
    for (int q = 0; q < 2; ++q) ahead_[q].await([s](std::uint32_t v) { return v == s; }, spins_);
  }

 private:
  // thread t's part of step s (see run_step). The tasks done are counted right after each
  // claim's tasks (counting them once per thread when no ticket is left put a failed claim,
  // a cache miss, between the last task and the end of the phase: measured slower); the
  // last count of the integration runs the transition and opens the force tickets, the last
  // of the force passes ends the step.
  void participate(int t, std::uint32_t s, StepFlags flags) {
    using clock = std::chrono::steady_clock;
    auto integrated = [&](int count) {
      const int total = total_;  // (read while this thread's tasks keep the step open: before the addition)
      if (idone_.fetch_add(count, std::memory_order_acq_rel) + count != total) return;
      step_fn_(step_ctx_, t, kTransition, 0, 0);  // the last one: the transition
      const unsigned n = static_cast<unsigned>(total), k = split_;
      if (size_ == 2) {
        ftk_[0].v.store(pack(s, k, 0, 0), std::memory_order_release);
        ftk_[1].v.store(pack(s, n, k, 0), std::memory_order_release);
      } else {
        ftk_[0].v.store(pack(s, n, 0, 0), std::memory_order_release);
      }
      phase_.value.store(phase_value(s, 1), std::memory_order_seq_cst);
      phase_.wake();
    };
    auto forced = [&](int count) {
      const int total = total_;  // (before the addition: after it the step may be over and the next one set up)
      if (fdone_.fetch_add(count, std::memory_order_acq_rel) + count != total) return;
      phase_.value.store(phase_value(s, 2), std::memory_order_seq_cst);
      phase_.wake();
    };
    // diagnostics (fixed share assignments): every thread does its own shares, so the step
    // waits for all of them, as before session 10; it cannot end without this thread
    if (flags.skip_integration) {
      // (the disks are integrated already, the force tickets open)
    } else if (flags.fixed) {
      const int ni = step_fn_(step_ctx_, t, kIntegrateFixed, 0, 0);
      if (ni > 0) integrated(ni);
    } else {
      claim_phase(itk_, t, s, kIntegrate, integrated);
    }
    // the force tickets open with the transition
    const std::uint32_t open = phase_value(s, 0);
    if (phase_.value.load(std::memory_order_acquire) == open) {
      const clock::time_point w0 = flags.profiling ? clock::now() : clock::time_point{};
      phase_.await([open](std::uint32_t v) { return v != open; }, spins_);
      if (flags.profiling)
        wait_s_[static_cast<std::size_t>(t)].v.fetch_add(std::chrono::duration<double>(clock::now() - w0).count(),
                                                         std::memory_order_relaxed);
    }
    if (flags.ahead) {
      claim_ahead(t, s, flags.profiling, forced);
    } else if (flags.fixed) {
      const int nf = step_fn_(step_ctx_, t, kForcesFixed, 0, 0);
      if (nf > 0) forced(nf);
    } else {
      claim_phase(ftk_, t, s, kForces, forced);
    }
  }
  struct Options {
    int spins = -1;    // -1: the default below
    bool pin = false;  // pin thread t to the t-th CPU of the process's affinity mask
  };
  // MICROPLAST_DEM_PIN (0/off, 1/on) and MICROPLAST_DEM_SPIN (pause rounds before a waiter
  // sleeps, 0..100000000): read once per team; a bad value is an input error naming the
  // variable (docs/dem_speed.md, session 6)
  static Options team_options_from_environment() {
    Options o;
    if (const char* pin = std::getenv("MICROPLAST_DEM_PIN"); pin != nullptr && *pin != '\0') {
      const std::string v = pin;
      if (v == "1" || v == "on") o.pin = true;
      else if (v == "0" || v == "off") o.pin = false;
      else throw InputError("environment", "MICROPLAST_DEM_PIN", "0, off, 1 or on (got '" + v + "')");
    }
    if (const auto v = integer_from_environment("MICROPLAST_DEM_SPIN", 0, 100000000,
                                                "pause rounds before a waiting thread sleeps"))
      o.spins = static_cast<int>(*v);
    return o;
  }
#if defined(__linux__)
  // The calling (master) thread's affinity mask before the first pinned team on it, and how
  // many pinned teams it runs now: the last one to end restores the mask (teams of copied
  // Simulations may end in any order).
  struct MasterPin {
    cpu_set_t saved{};
    int depth = 0;
  };
  static MasterPin& master_pin() {
    thread_local MasterPin p;
    return p;
  }
  static bool pin_calling_thread(int cpu) {
    cpu_set_t one;
    CPU_ZERO(&one);
    CPU_SET(cpu, &one);
    return pthread_setaffinity_np(pthread_self(), sizeof one, &one) == 0;
  }
#endif
  // thread t on the t-th CPU of the caller's affinity mask (the mask before any pinned
  // team); no pinning when the mask has fewer CPUs than threads
  void pin_master() {
#if defined(__linux__)
    MasterPin& mp = master_pin();
    cpu_set_t base;
    if (mp.depth > 0) base = mp.saved;
    else if (pthread_getaffinity_np(pthread_self(), sizeof base, &base) != 0) return;
    std::vector<int> cpus;
    for (int c = 0; c < CPU_SETSIZE && static_cast<int>(cpus.size()) < size_; ++c)
      if (CPU_ISSET(c, &base)) cpus.push_back(c);
    if (static_cast<int>(cpus.size()) < size_) return;
    if (!pin_calling_thread(cpus[0])) return;
    if (mp.depth == 0) mp.saved = base;
    ++mp.depth;
    pin_cpus_ = std::move(cpus);
    pinned_ = true;
    master_id_ = std::this_thread::get_id();
#endif
  }
  void unpin_master() {
#if defined(__linux__)
    // (a team destroyed on another thread than its master leaves the master's mask)
    if (!pinned_ || master_id_ != std::this_thread::get_id()) return;
    MasterPin& mp = master_pin();
    if (--mp.depth == 0) pthread_setaffinity_np(pthread_self(), sizeof mp.saved, &mp.saved);
#endif
  }
  const int size_;
  const Options options_;
  const int spins_;  // pause rounds before a waiter sleeps (4096: tens of microseconds, docs/dem_speed.md)
  std::vector<int> pin_cpus_;  // CPU of thread t (empty: not pinned)
  std::thread::id master_id_;
  bool pinned_ = false;
  std::vector<std::thread> workers_;
  void (*fn_)(void*, int) = nullptr;
  void* ctx_ = nullptr;
  // (atomic since session 10: a worker may read it after a step that ended without it while
  // the team is destroyed; found by ThreadSanitizer)
  std::atomic<bool> stop_{false};
  WaitFlag epoch_, done_, gen_;
  alignas(64) std::atomic<int> arrived_{0};
  // run_step: the task kind of the epoch, the two ticket words, the completed tasks of each
  // phase, the phase (serial * 4 + 0 integrating, 1 force passes, 2 done), the step's code
  alignas(64) std::atomic<std::uint64_t> task_{0};
  Word itk_[2], ftk_[2];  // 2 threads: one per thread's range; more: [0]
  int total_ = 0;         // tasks per phase of the current step
  unsigned split_ = 0;    // 2 threads: thread 0's range [0, split_)
  alignas(64) std::atomic<int> idone_{0};
  alignas(64) std::atomic<int> fdone_{0};
  WaitFlag phase_;
  WaitFlag head_[2];   // claim_ahead: the step whose kForcesHead of range q is done
  WaitFlag ahead_[2];  // claim_ahead: the step that integrated range q for the next one
  WaitFlag held_;  // hold_workers
  StepFn step_fn_ = nullptr;
  void* step_ctx_ = nullptr;
  struct alignas(64) WaitSeconds { std::atomic<double> v{0.0}; };
  std::vector<WaitSeconds> wait_s_ = std::vector<WaitSeconds>(static_cast<std::size_t>(size_));
};

ThreadTeamHandle::ThreadTeamHandle() = default;
ThreadTeamHandle::ThreadTeamHandle(const ThreadTeamHandle&) {}
ThreadTeamHandle::ThreadTeamHandle(ThreadTeamHandle&&) noexcept = default;
ThreadTeamHandle& ThreadTeamHandle::operator=(const ThreadTeamHandle&) {
  team.reset();
  return *this;
}
ThreadTeamHandle& ThreadTeamHandle::operator=(ThreadTeamHandle&&) noexcept = default;
ThreadTeamHandle::~ThreadTeamHandle() = default;

ThreadTeam& Simulation::team() {
  if (!team_.team || team_.team->size() != threads_) {
    team_.team.reset();
    team_.team = std::make_unique<ThreadTeam>(threads_);
  }
  return *team_.team;
}

bool Simulation::threads_pinned() const { return team_.team && team_.team->pinned(); }
int Simulation::team_spin_rounds() const { return team_.team ? team_.team->spins() : 0; }
std::int64_t Simulation::team_sleeps() const { return team_.team ? team_.team->sleeps() : 0; }
void Simulation::hold_team_workers(bool on) {
  require_settled("hold_team_workers");
  if (threads_ > 1) team().hold_workers(on);
}

const char* to_string(Boundary b) { return b == Boundary::walls ? "walls" : "periodic"; }

const char* to_string(ForcePartition p) {
  switch (p) {
    case ForcePartition::shares: return "shares";
    case ForcePartition::two_ranges: return "two_ranges";
    default: return "automatic";
  }
}

const char* to_string(ForceKernel kernel) {
  switch (kernel) {
    case ForceKernel::scalar: return "scalar";
    case ForceKernel::vectorised: return "vectorised";
    default: return "auto";
  }
}

// ---------------------------------------------------------------------------
// instruction-set levels of the kernels (runtime dispatch)
// ---------------------------------------------------------------------------

const char* to_string(KernelIsa isa) {
  switch (isa) {
    case KernelIsa::x86_64_v3: return "x86-64-v3";
    case KernelIsa::x86_64_v4: return "x86-64-v4";
    default: return "generic";
  }
}

KernelIsa parse_kernel_isa(const std::string& name, const std::string& source, const std::string& field) {
  if (name == "generic") return KernelIsa::generic;
  if (name == "x86-64-v3") return KernelIsa::x86_64_v3;
  if (name == "x86-64-v4") return KernelIsa::x86_64_v4;
  throw InputError(source, field, "'" + name + "' is not one of auto, generic, x86-64-v3, x86-64-v4");
}

bool kernel_isa_supported(KernelIsa isa) {
  if (isa == KernelIsa::generic) return true;
#if MICROPLAST_DEM_ISA_DISPATCH
  __builtin_cpu_init();
  if (isa == KernelIsa::x86_64_v3) return __builtin_cpu_supports("x86-64-v3");
  if (isa == KernelIsa::x86_64_v4) return __builtin_cpu_supports("x86-64-v4");
#endif
  return false;
}

KernelIsa best_kernel_isa() {
  if (kernel_isa_supported(KernelIsa::x86_64_v4)) return KernelIsa::x86_64_v4;
  if (kernel_isa_supported(KernelIsa::x86_64_v3)) return KernelIsa::x86_64_v3;
  return KernelIsa::generic;
}

KernelIsa default_kernel_isa() {
  const char* env = std::getenv("MICROPLAST_DEM_ISA");
  if (env == nullptr || *env == '\0' || std::string(env) == "auto") return best_kernel_isa();
  const KernelIsa isa = parse_kernel_isa(env, "environment", "MICROPLAST_DEM_ISA");
  if (!kernel_isa_supported(isa))
    throw InputError("environment", "MICROPLAST_DEM_ISA",
                     std::string(to_string(isa)) + " is not supported by this CPU or build (highest: " +
                         to_string(best_kernel_isa()) + "; allowed: auto, generic, x86-64-v3, x86-64-v4)");
  return isa;
}

void Simulation::set_kernel_isa(KernelIsa isa) {
  require_settled("set_kernel_isa");
  if (!kernel_isa_supported(isa))
    throw std::invalid_argument(std::string("Simulation::set_kernel_isa: ") + to_string(isa) +
                                " is not supported by this CPU or build (highest: " + to_string(best_kernel_isa()) + ")");
  isa_ = isa;
}

namespace {
constexpr double kPi = std::numbers::pi;
double disk_mass(double r, double rho) { return rho * kPi * r * r; }
}  // namespace

double critical_time_step(const Material& mat, double r_min) {
  return 2.0 * std::sqrt(disk_mass(r_min, mat.density) / mat.contact.k_n);
}

StabilityLimit stability_limit(const Material& mat, double r_min, double r_max, int z) {
  const bool implicit = mat.scheme == DampingScheme::implicit;
  const double m_small = disk_mass(r_min, mat.density);
  const double m_ref = mat.m_eff_ref > 0 ? mat.m_eff_ref : 0.5 * m_small;
  auto eta = [&](double e, double meff) {
    return mat.damping_scale * (mat.reference == DampingReference::absolute ? e : e * meff / m_ref);
  };
  StabilityLimit best{1e300, ""};
  auto consider = [&](double omega, double zeta, double zeta_p, const std::string& what) {
    const double dt = critical_omega_dt(zeta, zeta_p) / omega;
    if (dt < best.dt_max) best = {dt, what};
  };
  const double radii[2] = {r_min, r_max};
  const char* names[2] = {"small", "large"};
  for (int a = 0; a < 2; ++a) {
    for (int b = a; b < 2; ++b) {
      const double mi = disk_mass(radii[a], mat.density), mj = disk_mass(radii[b], mat.density);
      const double meff = mi * mj / (mi + mj);
      const std::string pair = std::string(names[a]) + "-" + names[b];
      {  // normal oscillator of the pair
        const double en = eta(mat.eta_n, meff), es = eta(mat.eta_s, meff);
        const double w = std::sqrt(mat.contact.k_n / meff);
        const double zeta = en / (2 * meff * w);
        const double p = implicit ? std::max(en, 2 * es) : 0.0;
        consider(w, zeta, p / (2 * std::max(mi, mj) * w), pair + " normal contact");
      }
      {  // tangential oscillator (rolling disks: m_eff/3); dashpot taken as explicit
        const double mt = meff / 3.0;
        const double es = eta(mat.eta_s, meff);
        const double w = std::sqrt(mat.contact.k_s / mt);
        consider(w, es / (2 * mt * w), 0.0, pair + " tangential contact");
      }
    }
  }
  {  // a small disk held by z contacts
    const double meff = 0.5 * m_small;
    const double en = eta(mat.eta_n, meff), es = eta(mat.eta_s, meff);
    const double k = z * mat.contact.k_n, c = z * en;
    const double p = implicit ? z * std::max(en, 2 * es) : 0.0;
    const double w = std::sqrt(k / m_small);
    consider(w, c / (2 * m_small * w), p / (2 * m_small * w),
             "small disk with " + std::to_string(z) + " contacts");
  }
  return best;
}

void Simulation::require_settled(const char* what) const {
  if (ahead_.on)
    throw std::logic_error(std::string("Simulation::") + what +
                           ": called after step(..., NextCall::step) and before the next step (the disks are "
                           "integrated for the next step already)");
}

namespace {
[[noreturn]] void refuse_copy_ahead(const char* what) {
  throw std::logic_error(std::string("Simulation: ") + what +
                         " while the disks are integrated for the next step (after step(..., NextCall::step)); "
                         "call step() first");
}
// (moves are noexcept: the program ends, with the message the death test reads)
[[noreturn]] void abort_move_ahead(const char* what) {
  std::fprintf(stderr,
               "microplast: a Simulation was %s while its disks were integrated for the next step "
               "(after step(..., NextCall::step)); that is not allowed (NextCall)\n",
               what);
  std::abort();
}
}  // namespace

Simulation::AheadFlag::AheadFlag(const AheadFlag& o) : on(o.on) {
  if (on) refuse_copy_ahead("copied");
}
Simulation::AheadFlag& Simulation::AheadFlag::operator=(const AheadFlag& o) {
  if (on || o.on) refuse_copy_ahead(on ? "assigned to" : "copied");
  return *this;
}
Simulation::AheadFlag::AheadFlag(AheadFlag&& o) noexcept : on(o.on) {
  if (on) abort_move_ahead("moved");
}
Simulation::AheadFlag& Simulation::AheadFlag::operator=(AheadFlag&& o) noexcept {
  if (on || o.on) abort_move_ahead(on ? "move-assigned to" : "moved");
  return *this;
}

void Simulation::set_velocity(std::int32_t id, double vx, double vy, double omega) {
  require_settled("set_velocity");
  const std::size_t k = static_cast<std::size_t>(pos_of_id_.at(static_cast<std::size_t>(id)));
  vx_[k] = vx;
  vy_[k] = vy;
  w_[k] = omega;
}

void Simulation::add_affine_velocity(double exx_dot, double eyy_dot) {
  require_settled("add_affine_velocity");
  if (boundary_ != Boundary::walls) return;
  const double xc = 0.5 * (box_.xlo + box_.xhi), yc = 0.5 * (box_.ylo + box_.yhi);
  for (std::size_t k = 0; k < x_.size(); ++k) {
    vx_[k] += exx_dot * (x_[k] - xc);
    vy_[k] += eyy_dot * (y_[k] - yc);
  }
}

void Simulation::set_force_shares(int shares) {
  if (shares < 0 || shares > 1024)
    throw std::invalid_argument("Simulation::set_force_shares: shares must be 0 (default) .. 1024, got " +
                                std::to_string(shares));
  shares_request_ = shares;
}

namespace {
// The number of force shares init() uses (Simulation::set_force_shares).
int resolve_force_shares(int request, int threads) {
  if (request > 0) return request;
  if (const auto v = integer_from_environment("MICROPLAST_DEM_SHARES", 1, 1024, "number of force shares"))
    return static_cast<int>(*v);
  return threads > 1 ? std::max(kDefaultForceShares, threads) : 1;
}
}  // namespace

void Simulation::size_share_buffers() {
  // one buffer of 7 arrays per share (shares_ > 1); the integration follows the last force
  // pass's assignment (share_owner_), initially share s on thread s * T / S
  const std::size_t S = static_cast<std::size_t>(shares_);
  share_owner_.resize(S);
  for (std::size_t q = 0; q < S; ++q) share_owner_[q] = static_cast<int>(q * static_cast<std::size_t>(threads_) / S);
  thread_share_counts_.assign(static_cast<std::size_t>(threads_), ThreadShareCount{});
  share_passes_ = 0;
  part_.assign(S, ThreadMeasures{});
}

Simulation::ShareCounts Simulation::share_counts() const {
  ShareCounts c;
  c.passes = share_passes_;
  for (const ThreadShareCount& t : thread_share_counts_) {
    c.shares.push_back(t.shares);
    c.disks.push_back(t.disks);
    c.moved += t.moved;
  }
  return c;
}

void Simulation::count_share_run(int t, std::size_t q) {
  // thread t computed share q in this force pass; share_owner_[q] is written only when it
  // changes (one line, read by both threads), the counters are thread t's own line
  ThreadShareCount& c = thread_share_counts_[static_cast<std::size_t>(t)];
  if (share_owner_[q] != t) {
    share_owner_[q] = t;
    ++c.moved;
  }
  ++c.shares;
  c.disks += static_cast<std::int64_t>(split_[q + 1] - split_[q]);
}

double Simulation::pair_eta(double mi, double mj, double eta) const {
  if (material_.reference == DampingReference::absolute) return eta * material_.damping_scale;
  const double meff = mi * mj / (mi + mj);
  return eta * material_.damping_scale * meff / m_eff_ref_;
}

void Simulation::init(std::vector<double> x, std::vector<double> y, std::vector<double> r,
                      const Box& box, Boundary boundary, const Material& material, double dt,
                      double skin, int threads) {
  require_settled("init");  // (the worker may still be integrating the disks of the last step)
  const std::size_t n = x.size();
  if (y.size() != n || r.size() != n || n == 0)
    throw std::invalid_argument("Simulation::init: x, y, r must have the same non-zero size");
  x_.assign(x.begin(), x.end());
  y_.assign(y.begin(), y.end());
  r_.assign(r.begin(), r.end());
  box_ = box;
  boundary_ = boundary;
  material_ = material;
  dt_ = dt;
  skin_ = skin;
  threads_ = std::max(1, threads);
  isa_ = default_kernel_isa();
  vx_.assign(n, 0.0);
  vy_.assign(n, 0.0);
  w_.assign(n, 0.0);
  fx_.assign(n, 0.0);
  fy_.assign(n, 0.0);
  tq_.assign(n, 0.0);
  pd_.assign(3 * n, 0.0);
  pr_.assign(n, 0.0);
  force_stride_ = n;  // (fill_scratch_ranges adds the buffer slots)
  set_force_layout_plain();
  mass_.resize(n);
  inertia_.resize(n);
  m_inv_.resize(n);
  i_inv_.resize(n);
  id_.resize(n);
  ncontact_.assign(n, 0);
  wall_hist_.assign(4 * n, ContactHistory{});
  wall_fn_.assign(4 * n, 0.0);
  wall_ft_.assign(4 * n, 0.0);
  solid_area_ = 0;
  r_max_ = 0;
  double r_min = 1e300, dsum = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!(r_[i] > 0)) throw std::invalid_argument("Simulation::init: radius must be > 0");
    mass_[i] = disk_mass(r_[i], material_.density);
    inertia_[i] = 0.5 * mass_[i] * r_[i] * r_[i];
    m_inv_[i] = 1.0 / mass_[i];
    i_inv_[i] = 1.0 / inertia_[i];
    id_[i] = static_cast<std::int32_t>(i);
    solid_area_ += kPi * r_[i] * r_[i];
    r_max_ = std::max(r_max_, r_[i]);
    r_min = std::min(r_min, r_[i]);
    dsum += 2 * r_[i];
  }
  mean_diameter_ = dsum / static_cast<double>(n);
  m_eff_ref_ = material_.m_eff_ref > 0 ? material_.m_eff_ref : 0.5 * disk_mass(r_min, material_.density);
  if (boundary_ == Boundary::periodic) {
    for (std::size_t i = 0; i < n; ++i) {
      x_[i] = box_.xlo + std::fmod(std::fmod(x_[i] - box_.xlo, box_.lx()) + box_.lx(), box_.lx());
      y_[i] = box_.ylo + std::fmod(std::fmod(y_[i] - box_.ylo, box_.ly()) + box_.ly(), box_.ly());
    }
  }
  shares_ = resolve_force_shares(shares_request_, threads_);
  // the two-range partition: asked for, or on 2 threads when no share count is
  // (ForcePartition, set_force_partition; MICROPLAST_DEM_SHARES counts as asking for shares)
  const bool shares_asked = shares_request_ > 0 || std::getenv("MICROPLAST_DEM_SHARES") != nullptr;
  two_range_ = partition_ == ForcePartition::two_ranges ||
               (partition_ == ForcePartition::automatic && threads_ == 2 && !shares_asked);
  if (two_range_) {
    if (threads_ > 2)
      throw std::invalid_argument("Simulation::init: the two-range force partition runs on 1 or 2 threads, got " +
                                  std::to_string(threads_));
    shares_ = 1;
    two_frac_ = two_frac_set_;
    two_busy_[0].v = two_busy_[1].v = 0;
    two_steps_ = 0;
    two_rebalances_ = 0;
    two_balance_ = threads_ == 2 && balance_from_environment();
  }
  size_share_buffers();
  ahead_.on = false;
  ahead_steps_ = 0;
  ahead_enabled_ = ahead_from_environment();
  step_count_ = 0;
  time_ = 0;
  rebuilds_ = 0;
  rebuild();
  // Forces of the initial state (no history yet), without advancing time.
  if (material_.scheme == DampingScheme::implicit) compute_forces<true, true>();
  else compute_forces<true, false>();
}

// ---------------------------------------------------------------------------
// neighbour list
// ---------------------------------------------------------------------------

void Simulation::permute(const std::vector<std::int32_t>& order) {
  reduce_scratch();
  const std::size_t n = order.size();
  auto perm = [&](auto& v) {
    auto tmp = v;
    for (std::size_t k = 0; k < n; ++k) v[k] = tmp[static_cast<std::size_t>(order[k])];
  };
  perm(x_); perm(y_); perm(vx_); perm(vy_); perm(w_); perm(r_); perm(m_inv_); perm(i_inv_);
  perm(mass_); perm(inertia_); perm(id_);
  auto perm_forces = [&](auto& v) {  // (the entries of the disks, in the current layout)
    auto tmp = v;
    for (std::size_t k = 0; k < n; ++k) v[force_index(k)] = tmp[force_index(static_cast<std::size_t>(order[k]))];
  };
  perm_forces(fx_); perm_forces(fy_); perm_forces(tq_); perm_forces(pr_);  // pd_ (3n) is zero at a rebuild
  auto perm4 = [&](auto& v) {
    auto tmp = v;
    for (std::size_t k = 0; k < n; ++k)
      for (int w = 0; w < 4; ++w) v[4 * k + w] = tmp[4 * static_cast<std::size_t>(order[k]) + w];
  };
  perm4(wall_hist_); perm4(wall_fn_); perm4(wall_ft_);
}

void Simulation::rebuild() {
  const std::size_t n = x_.size();
  // 1. keep the history of touching pairs, by old index
  struct Old { std::int32_t i, j; ContactHistory h; };
  std::vector<Old> old;
  if (!row_.empty()) {
    for (std::size_t i = 0; i < n; ++i)
      for (std::int32_t k = row_[i]; k < row_[i + 1]; ++k)
        if (hist_[static_cast<std::size_t>(k)].touching)
          old.push_back({static_cast<std::int32_t>(i), col_[static_cast<std::size_t>(k)],
                         hist_[static_cast<std::size_t>(k)]});
  }
  // 2. cell grid and counting sort of the particles by cell
  const double cut = 2 * r_max_ + skin_;
  const bool per = boundary_ == Boundary::periodic;
  double gx0 = box_.xlo, gy0 = box_.ylo, glx = box_.lx(), gly = box_.ly();
  if (!per) {  // walls: cover every particle (some may sit slightly outside)
    double xmin = 1e300, xmax = -1e300, ymin = 1e300, ymax = -1e300;
    for (std::size_t i = 0; i < n; ++i) {
      xmin = std::min(xmin, x_[i]); xmax = std::max(xmax, x_[i]);
      ymin = std::min(ymin, y_[i]); ymax = std::max(ymax, y_[i]);
    }
    gx0 = xmin - 1e-9; gy0 = ymin - 1e-9;
    glx = xmax - xmin + 2e-9; gly = ymax - ymin + 2e-9;
  }
  const int ncx = std::max(1, static_cast<int>(glx / cut));
  const int ncy = std::max(1, static_cast<int>(gly / cut));
  const bool brute = per && (ncx < 3 || ncy < 3);
  const double csx = glx / ncx, csy = gly / ncy;
  // Cell order. One share: row-major (cy * ncx + cx). Several shares own contiguous
  // index ranges, i.e. stripes of cells, and every disk near a stripe edge is read by two
  // shares (cache lines moving between the cores, docs/dem_speed.md): so the stripes are
  // cut across the longer side of the box (column-major order when the box is wider than
  // tall), which makes the edges as short as the shorter side.
  // (the two-range partition keeps the 1-thread order: its results are the 1-thread step's)
  const bool column_major = shares_ > 1 && gly < glx;
  column_major_ = column_major;
  auto cell_of = [&](int cx, int cy) { return column_major ? cx * ncy + cy : cy * ncx + cx; };
  auto cell_coords = [&](std::size_t i) {
    const int cx = static_cast<int>((x_[i] - gx0) / csx), cy = static_cast<int>((y_[i] - gy0) / csy);
    return std::pair<int, int>{std::clamp(cx, 0, ncx - 1), std::clamp(cy, 0, ncy - 1)};
  };
  std::vector<std::int32_t> cell(n);
  for (std::size_t i = 0; i < n; ++i) {
    const auto [cx, cy] = cell_coords(i);
    cell[i] = cell_of(cx, cy);
  }
  const std::size_t ncell = static_cast<std::size_t>(ncx) * static_cast<std::size_t>(ncy);
  std::vector<std::int32_t> cstart(ncell + 1, 0);
  for (std::size_t i = 0; i < n; ++i) cstart[static_cast<std::size_t>(cell[i]) + 1]++;
  for (std::size_t c = 0; c < ncell; ++c) cstart[c + 1] += cstart[c];
  std::vector<std::int32_t> order(n), fill(cstart.begin(), cstart.end() - 1);
  for (std::size_t i = 0; i < n; ++i)
    order[static_cast<std::size_t>(fill[static_cast<std::size_t>(cell[i])]++)] = static_cast<std::int32_t>(i);
  std::vector<std::int32_t> inv(n);
  for (std::size_t k = 0; k < n; ++k) inv[static_cast<std::size_t>(order[k])] = static_cast<std::int32_t>(k);
  permute(order);
  // 3. half list: same cell (j > i) and four forward neighbour cells
  const double hx = 0.5 * box_.lx(), hy = 0.5 * box_.ly(), lx = box_.lx(), ly = box_.ly();
  auto within = [&](std::size_t i, std::size_t j) {
    double dx = x_[j] - x_[i], dy = y_[j] - y_[i];
    if (per) {
      if (dx > hx) dx -= lx; else if (dx < -hx) dx += lx;
      if (dy > hy) dy -= ly; else if (dy < -hy) dy += ly;
    }
    const double c = r_[i] + r_[j] + skin_;
    return dx * dx + dy * dy < c * c;
  };
  row_.assign(n + 1, 0);
  col_.clear();
  col_.reserve(4 * n);
  if (brute) {
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t j = i + 1; j < n; ++j)
        if (within(i, j)) col_.push_back(static_cast<std::int32_t>(j));
      row_[i + 1] = static_cast<std::int32_t>(col_.size());
    }
  } else {
    // the forward half of the 8 neighbour cells, in the cell order (the partners of a
    // cell lie in it and in the next cell row - or column - only)
    const int row_stencil[4][2] = {{1, 0}, {-1, 1}, {0, 1}, {1, 1}};
    const int column_stencil[4][2] = {{0, 1}, {1, -1}, {1, 0}, {1, 1}};
    const int (*stencil)[2] = column_major ? column_stencil : row_stencil;
    for (std::size_t i = 0; i < n; ++i) {
      const auto [cx, cy] = cell_coords(i);
      const int c = cell_of(cx, cy);
      for (std::int32_t j = static_cast<std::int32_t>(i) + 1; j < cstart[static_cast<std::size_t>(c) + 1]; ++j)
        if (within(i, static_cast<std::size_t>(j))) col_.push_back(j);
      for (int q = 0; q < 4; ++q) {
        const int* s = stencil[q];
        int ox = cx + s[0], oy = cy + s[1];
        if (per) {
          ox = (ox + ncx) % ncx;
          oy = (oy + ncy) % ncy;
        } else if (ox < 0 || ox >= ncx || oy < 0 || oy >= ncy) {
          continue;
        }
        if (ncx == 1 && s[0] != 0 && !per) continue;
        const std::size_t oc = static_cast<std::size_t>(cell_of(ox, oy));
        for (std::int32_t j = cstart[oc]; j < cstart[oc + 1]; ++j)
          if (within(i, static_cast<std::size_t>(j))) col_.push_back(j);
      }
      row_[i + 1] = static_cast<std::int32_t>(col_.size());
    }
  }
  hist_.assign(col_.size(), ContactHistory{});
  size_compact_list();
  fill_pair_meff();
  pair_fn_.assign(col_.size(), 0.0);
  pair_ft_.assign(col_.size(), 0.0);
  // 4. carry the history over
  for (const auto& o : old) {
    const std::int32_t a = inv[static_cast<std::size_t>(o.i)], b = inv[static_cast<std::size_t>(o.j)];
    bool found = false;
    for (std::int32_t k = row_[static_cast<std::size_t>(a)]; k < row_[static_cast<std::size_t>(a) + 1] && !found; ++k)
      if (col_[static_cast<std::size_t>(k)] == b) { hist_[static_cast<std::size_t>(k)] = o.h; found = true; }
    for (std::int32_t k = row_[static_cast<std::size_t>(b)]; k < row_[static_cast<std::size_t>(b) + 1] && !found; ++k)
      if (col_[static_cast<std::size_t>(k)] == a) { hist_[static_cast<std::size_t>(k)] = o.h; found = true; }
  }
  x0_ = x_;
  y0_ = y_;
  ux_.assign(n, 0.0);
  uy_.assign(n, 0.0);
  max_disp2_ = 0;
  box0_ = box_;
  // rows split so that each share gets about the same number of list entries
  split_.assign(static_cast<std::size_t>(shares_) + 1, n);
  split_[0] = 0;
  {
    const double total = static_cast<double>(col_.size());
    std::size_t t = 1;
    for (std::size_t i = 0; i < n && t < static_cast<std::size_t>(shares_); ++i)
      if (static_cast<double>(row_[i]) >= total * static_cast<double>(t) / shares_) split_[t++] = i;
  }
  fill_scratch_ranges();
  if (two_range_) fill_two_range();
  pos_of_id_.resize(n);
  for (std::size_t k = 0; k < n; ++k) pos_of_id_[static_cast<std::size_t>(id_[k])] = static_cast<std::int32_t>(k);
  ++rebuilds_;
}

void Simulation::fill_two_range(std::size_t border) {
  // The two-range partition (ForcePartition::two_ranges; the step: step_two_range). Range 0
  // is rows [0, b), range 1 rows [b, n). Each range computes the list entries of its rows;
  // the force on a partner in the other range is dropped there (kPassDrop) and computed
  // again by the partner's range (its border entries mir_k_[q], kPassMirror, with its own
  // copy of their histories, mir_hist_). Range 1's border entries come from rows below its
  // own, range 0's (periodic cells only: the list's wrap-around entries, partner below the
  // row) from rows above; range 1 runs them before its rows and range 0 after its rows, so
  // every disk gets the additions of one thread's single-range pass in the same order: the
  // forces, torques and histories of the 1-thread step to the last bit, whatever b is.
  // b (border = npos): range 0 gets the fraction two_frac_ of the work (its entries and its
  // border entries; 1/2 until rebalance_two_range measures the threads).
  const std::size_t n = x_.size();
  const double total = static_cast<double>(col_.size());
  auto cut = [&](double target) {  // the first row whose entries start at or after target
    std::size_t i = 0;
    while (i < n && static_cast<double>(row_[i]) < target) ++i;
    return i;
  };
  auto fill = [&](std::size_t at) {
    for (auto& m : mir_k_) m.clear();
    for (std::size_t i = 0; i < n; ++i)
      for (std::int32_t k = row_[i]; k < row_[i + 1]; ++k) {
        const bool row_in_0 = i < at, col_in_0 = static_cast<std::size_t>(col_[static_cast<std::size_t>(k)]) < at;
        if (row_in_0 != col_in_0) mir_k_[row_in_0 ? 1 : 0].push_back(k);
      }
  };
  std::size_t b = border;
  if (b == kNoBorder) {
    const double f0 = two_frac_;
    b = cut(f0 * total);
    fill(b);  // (the border entries of a first guess, then the cut with them counted)
    b = cut(f0 * (total + static_cast<double>(mir_k_[0].size() + mir_k_[1].size())) -
            static_cast<double>(mir_k_[0].size()));
  }
  // (a multiple of the chunk of the Love-Weber sums, or n: folded_sums)
  b = std::min(n, (b + kTwoRangeChunkRows / 2) / kTwoRangeChunkRows * kTwoRangeChunkRows);
  fill(b);
  two_border_ = b;
  const std::size_t nchunks = (n + kTwoRangeChunkRows - 1) / kTwoRangeChunkRows;
  for (int w = 0; w < 2; ++w) {
    lw_chunk_[w].assign(nchunks, Partial{});
    lw_super_[w].assign((nchunks + kTwoRangeSuperChunk - 1) / kTwoRangeSuperChunk, Partial{});
  }
  mir_hist_.assign(col_.size(), ContactHistory{});
  for (const auto& m : mir_k_)
    for (const std::int32_t k : m) mir_hist_[static_cast<std::size_t>(k)] = hist_[static_cast<std::size_t>(k)];
  // the disks of the other range each range reads (the rows of its border entries, the
  // partners its rows drop), as cache lines of the disk arrays: prefetched at the start of
  // its force pass (two_range_forces)
  for (int q = 0; q < 2; ++q) {
    std::vector<std::int32_t> lines;
    for (const std::int32_t k : mir_k_[q]) lines.push_back(row_of_[static_cast<std::size_t>(k)] / 8);
    for (const std::int32_t k : mir_k_[1 - q]) lines.push_back(col_[static_cast<std::size_t>(k)] / 8);
    std::sort(lines.begin(), lines.end());
    lines.erase(std::unique(lines.begin(), lines.end()), lines.end());
    two_foreign_[q].assign(lines.begin(), lines.end());
  }
  // the chunks of range q's rows that hold an entry whose partner lies in the other range (its
  // drop entries are the other range's border entries): only those need kPassDrop's select
  // (session 21: with the select on every row the two-range pass took 1.044-1.051 of the
  // single-range pass on 1 thread, with it on these chunks only 1.009-1.040, docs/dem_speed.md)
  // (one flag per chunk for both ranges: b is a chunk multiple, so no chunk holds rows of both)
  const std::size_t C = kTwoRangeChunkRows;
  std::vector<char> drops((n + C - 1) / C, 0);
  for (const auto& border_entries : mir_k_)
    for (const std::int32_t k : border_entries) drops[static_cast<std::size_t>(row_of_[static_cast<std::size_t>(k)]) / C] = 1;
  for (std::size_t q = 0; q < 2; ++q) {
    const auto [lo, hi] = two_range_rows(q);
    auto& runs = two_drop_runs_[q];
    runs.clear();
    for (std::size_t c = lo / C; c * C < hi; ++c) {
      if (!drops[c]) continue;
      const std::size_t begin = c * C, end = std::min(hi, (c + 1) * C);
      if (!runs.empty() && runs.back() == begin) runs.back() = end;
      else runs.insert(runs.end(), {begin, end});
    }
  }
  // the force arrays with the gap of the claimed 2-thread step between the ranges (disk b
  // at entry b + kForceGapEntries); the dropped forces go to entries of the gap
  resize_force_arrays((n + kForceGapEntries + 7) / 8 * 8 - n, b, kForceGapEntries);
  for (auto& r : wall_rec_) r.reserve(n);
}

std::pair<std::size_t, std::size_t> Simulation::two_range_rows(std::size_t q) const {
  return q == 0 ? std::pair<std::size_t, std::size_t>{0, two_border_} : std::pair<std::size_t, std::size_t>{two_border_, x_.size()};
}

std::pair<std::size_t, std::size_t> Simulation::two_range_drop_rows() const {
  std::size_t rows[2] = {0, 0};
  for (int q = 0; q < 2; ++q)
    for (std::size_t r = 0; r < two_drop_runs_[q].size(); r += 2) rows[q] += two_drop_runs_[q][r + 1] - two_drop_runs_[q][r];
  return {rows[0], rows[1]};
}

void Simulation::set_two_range_fraction(double f) {
  require_settled("set_two_range_fraction");
  if (!(f >= kTwoRangeMinFraction && f <= 1.0 - kTwoRangeMinFraction))
    throw std::invalid_argument("Simulation::set_two_range_fraction: fraction must lie in [" +
                                format_exact(kTwoRangeMinFraction) + ", " + format_exact(1.0 - kTwoRangeMinFraction) +
                                "], got " + format_exact(f));
  two_frac_set_ = f;
  two_frac_ = f;
  if (two_range_ && !row_.empty()) fill_two_range();
}

void Simulation::rebalance_two_range() {
  // The threads' speeds (work per busy second of each range over the last
  // kTwoRangeBalanceSteps steps) give the fraction of the work that would have taken both
  // the same time; the border moves half way there (the times are noisy) when that moves it
  // by at least kTwoRangeBalanceMinMove of the disks (and one chunk of the sums). No number
  // depends on b: not the forces (fill_two_range), not the sums (folded_sums).
  const double t0 = two_busy_[0].v, t1 = two_busy_[1].v;
  two_busy_[0].v = two_busy_[1].v = 0;
  two_steps_ = 0;
  if (!(t0 > 0 && t1 > 0)) return;
  const double total = static_cast<double>(col_.size());
  const double e0 = static_cast<double>(row_[two_border_]);
  const double w0 = e0 + static_cast<double>(mir_k_[0].size());
  const double w1 = total - e0 + static_cast<double>(mir_k_[1].size());
  if (!(w0 > 0 && w1 > 0)) return;
  const double s0 = w0 / t0, s1 = w1 / t1;
  const double next = std::clamp(two_frac_ + 0.5 * (s0 / (s0 + s1) - two_frac_), kTwoRangeMinFraction, 1.0 - kTwoRangeMinFraction);
  if (std::fabs(next - two_frac_) * static_cast<double>(x_.size()) <
      std::max(static_cast<double>(kTwoRangeChunkRows), kTwoRangeBalanceMinMove * static_cast<double>(x_.size())))
    return;
  two_frac_ = next;
  fill_two_range();
  ++two_rebalances_;
}

void Simulation::size_compact_list() {
  // slots of the compact contact list: one block of kContactBlockStride per thread (the
  // force pass of a share uses the block of the thread that runs it, compute_pair_range_impl)
  // (every slot is written by pass 1 before it is read, so the blocks need no clearing: a
  // rebuild with the same thread count and damping scheme keeps them)
  const std::size_t ne = static_cast<std::size_t>(std::max(threads_, two_range_ ? 2 : 1)) * kContactBlockStride;
  const bool implicit = material_.scheme == DampingScheme::implicit;
  if (act_.size() == ne && act_pxx_.size() == (implicit ? ne : 0)) return;
  act_.assign(ne, 0);
  act_i_.assign(ne, 0);
  act_j_.assign(ne, 0);
  act_dx_.assign(ne, 0.0);
  act_dy_.assign(ne, 0.0);
  act_s_.assign(ne, 0.0);
  act_rs_.assign(ne, 0.0);
  act_dvx_.assign(ne, 0.0);
  act_dvy_.assign(ne, 0.0);
  act_wi_.assign(ne, 0.0);
  act_wj_.assign(ne, 0.0);
  act_meff_.assign(ne, 0.0);
  act_sl_.assign(ne, 0.0);
  act_fx_.assign(ne, 0.0);
  act_fy_.assign(ne, 0.0);
  act_ft_.assign(ne, 0.0);
  act_fn_.assign(ne, 0.0);
  act_pxx_.assign(implicit ? ne : 0, 0.0);
  act_pyy_.assign(implicit ? ne : 0, 0.0);
  act_pxy_.assign(implicit ? ne : 0, 0.0);
  act_ps_.assign(implicit ? ne : 0, 0.0);
}

void Simulation::fill_scratch_ranges() {
  // Share s owns the disks of its rows [lo, hi) = [split_[s], split_[s+1]): it adds the
  // forces of its contacts straight into the shared arrays for its own disks, and into its
  // own buffer for partners owned by another share.
  // Session 8: the buffer is compact - one slot per distinct foreign partner of the share
  // (slot_disk_[slot_off_[s] + c] = the disk of slot c, ascending), 7 arrays (fx, fy, tq,
  // pxx, pyy, pxy, pr), and entry_slot_[k] the slot of list entry k's partner when it is
  // foreign. Session 9: the 7 arrays are the tails of fx_, fy_, tq_, pd_'s sections, pr_
  // (below), cleared by the share's own force pass. Sessions 6-7 indexed the buffer by disk (7 x n
  // doubles per share) and added runs of it: the lines a share's buffer touches - written by
  // one thread, read and cleared by the owner of the partners, every step, and at a border
  // between the threads moving between the cores twice per step - were the partners' disk
  // span (100-121 disks per share on the bench packing) instead of the partners (53-66).
  // For every share q the slots of the other shares whose disks fall into q, source
  // ascending (incoming_, contiguous slot ranges since the slots are sorted by disk): the
  // integration of share q adds exactly those, in share order - per disk the same additions
  // in the same order as the disk-indexed buffers, so the same results to the bit.
  const std::size_t T = static_cast<std::size_t>(shares_);
  slot_disk_.clear();
  slot_off_.assign(T + 1, 0);
  incoming_.clear();
  incoming_off_.assign(T + 1, 0);
  if (T < 2) {
    entry_slot_.clear();
    force_col_.clear();
    buffer_off_.assign(T + 1, 0);
    resize_force_arrays(0, ~std::size_t{0}, 0);
    return;
  }
  entry_slot_.assign(col_.size(), -1);
  // (the partners of each share sorted, not a scan over all disks per share: the cost per
  // rebuild stays O(list entries) whatever S)
  std::vector<std::int32_t> partners;
  for (std::size_t t = 0; t < T; ++t) {
    const std::size_t lo = split_[t], hi = split_[t + 1];
    partners.clear();
    for (std::size_t i = lo; i < hi; ++i)
      for (std::int32_t k = row_[i]; k < row_[i + 1]; ++k) {
        const std::int32_t j = col_[static_cast<std::size_t>(k)];
        if (static_cast<std::size_t>(j) < lo || static_cast<std::size_t>(j) >= hi) partners.push_back(j);
      }
    std::sort(partners.begin(), partners.end());
    partners.erase(std::unique(partners.begin(), partners.end()), partners.end());
    for (std::size_t i = lo; i < hi; ++i)
      for (std::int32_t k = row_[i]; k < row_[i + 1]; ++k) {
        const std::size_t uk = static_cast<std::size_t>(k);
        const std::int32_t j = col_[uk];
        if (static_cast<std::size_t>(j) >= lo && static_cast<std::size_t>(j) < hi) continue;
        entry_slot_[uk] = static_cast<std::int32_t>(std::lower_bound(partners.begin(), partners.end(), j) - partners.begin());
      }
    slot_disk_.insert(slot_disk_.end(), partners.begin(), partners.end());
    slot_off_[t + 1] = slot_disk_.size();
  }
  // the buffers in the tails of the force arrays (session 9): share s's slot c is entry
  // n + buffer_off_[s] + c of fx_, fy_, tq_, pr_ and of the three sections of pd_; each
  // share's run starts a cache line (multiples of 8 slots). force_col_[k]: where list entry
  // k adds the force on its partner - the partner itself (own share) or its slot - so the
  // force pass adds through one index, without the test and branch per contact of
  // sessions 7-8 (same additions in the same order into the same zero-started slots: the
  // same results).
  // (session 12: the first run starts at the first line boundary after the n disks, and the
  // arrays start on a line (LineVector): until then the tail of one array - share S-1's last
  // slots - and the first disks of share 0 in the next could share a line, and a run's first
  // line could hold the last disks of share S-1; no number depends on where a slot lives)
  // (session 13: on 2 threads the gap of kForceGapEntries between the home ranges, before
  // share T/2's disks; the slots start after it)
  const bool gap = threads_ == 2;
  const std::size_t gap_at = gap ? split_[T / 2] : ~std::size_t{0}, gap_entries = gap ? kForceGapEntries : 0;
  buffer_off_.assign(T + 1, 0);
  buffer_off_[0] = (x_.size() + gap_entries + 7) / 8 * 8 - x_.size();
  for (std::size_t t = 0; t < T; ++t)
    buffer_off_[t + 1] = buffer_off_[t] + (slot_off_[t + 1] - slot_off_[t] + 7) / 8 * 8;
  resize_force_arrays(buffer_off_[T], gap_at, gap_entries);
  const std::size_t n = x_.size();
  force_col_.assign(col_.begin(), col_.end());
  for (std::size_t q = 0; q < T; ++q) {
    // relative to the share's own disks' base (force_index(split_[q]) - split_[q] entries on)
    const std::size_t shift = force_index(split_[q]) - split_[q];
    for (std::size_t i = split_[q]; i < split_[q + 1]; ++i)
      for (std::int32_t k = row_[i]; k < row_[i + 1]; ++k) {
        const std::size_t uk = static_cast<std::size_t>(k);
        if (entry_slot_[uk] >= 0)
          force_col_[uk] = static_cast<std::int32_t>(n + buffer_off_[q] + static_cast<std::size_t>(entry_slot_[uk]) - shift);
      }
  }
  for (std::size_t q = 0; q < T; ++q) {
    const std::int32_t lo = static_cast<std::int32_t>(split_[q]), hi = static_cast<std::int32_t>(split_[q + 1]);
    for (std::size_t src = 0; src < T; ++src) {
      const auto first = slot_disk_.begin() + static_cast<std::ptrdiff_t>(slot_off_[src]);
      const auto last = slot_disk_.begin() + static_cast<std::ptrdiff_t>(slot_off_[src + 1]);
      const auto a = std::lower_bound(first, last, lo), b = std::lower_bound(first, last, hi);
      if (a < b)
        incoming_.push_back({src, static_cast<std::size_t>(a - first), static_cast<std::size_t>(b - first)});
    }
    incoming_off_[q + 1] = incoming_.size();
  }
}

void Simulation::resize_force_arrays(std::size_t slots, std::size_t gap_at, std::size_t gap) {
  // fx_, fy_, tq_, pr_: the n disks (from gap_at on, gap entries further on), then the
  // buffer slots, `slots` entries from n on (zero); pd_: three sections of that stride. The
  // disks' values are kept, moved from the current layout to the new one (a checkpoint's
  // pending dashpot sums; zero at a rebuild).
  const std::size_t n = x_.size(), stride = n + slots, old = force_stride_;
  auto to = [&](std::size_t i) { return gapped_index(i, gap_at, gap); };
  for (auto* v : {&fx_, &fy_, &tq_, &pr_}) {
    LineVector<double> w(stride, 0.0, v->get_allocator());  // (its colour)
    for (std::size_t i = 0; i < n; ++i) w[to(i)] = (*v)[force_index(i)];
    v->swap(w);
  }
  LineVector<double> pd(3 * stride, 0.0, pd_.get_allocator());
  for (std::size_t a = 0; a < 3; ++a)
    for (std::size_t i = 0; i < n; ++i) pd[a * stride + to(i)] = pd_[a * old + force_index(i)];
  pd_.swap(pd);
  force_stride_ = stride;
  force_gap_at_ = gap_at;
  force_gap_ = gap;
}

std::vector<Simulation::ThreadShare> Simulation::thread_shares() const {
  std::vector<ThreadShare> out;
  if (shares_ < 2) return out;
  std::vector<char> seen(x_.size(), 0);
  for (std::size_t t = 0; t + 1 < split_.size(); ++t) {
    const std::size_t lo = split_[t], hi = split_[t + 1];
    ThreadShare s{lo, hi - lo, static_cast<std::size_t>(row_[hi] - row_[lo]), 0, 0, 0};
    s.buffer_span = slot_off_[t + 1] - slot_off_[t];
    std::fill(seen.begin(), seen.end(), 0);
    for (std::size_t i = lo; i < hi; ++i)
      for (std::int32_t k = row_[i]; k < row_[i + 1]; ++k) {
        const std::size_t j = static_cast<std::size_t>(col_[static_cast<std::size_t>(k)]);
        if (j >= lo && j < hi) continue;
        ++s.foreign_entries;
        if (!seen[j]) { seen[j] = 1; ++s.foreign_disks; }
      }
    out.push_back(s);
  }
  return out;
}

void Simulation::fill_pair_meff() {
  // row (first disk) of every list entry, and the effective masses of the entries
  // (mass-proportional dashpots only): taken out
  // of the force loop, where the division cost as much as the contact law
  row_of_.resize(col_.size());
  for (std::size_t i = 0; i + 1 < row_.size(); ++i)
    for (std::int32_t k = row_[i]; k < row_[i + 1]; ++k) row_of_[static_cast<std::size_t>(k)] = static_cast<std::int32_t>(i);
  // absolute dashpots: 1 (the vectorised pass multiplies eta by it, exact)
  pair_meff_.assign(col_.size(), 1.0);
  // the pair's dashpot coefficients (the scalar pass reads them instead of a branch and
  // two products per contact and step; same values: same products)
  const double eta_n_abs = material_.eta_n * material_.damping_scale;
  const double eta_s_abs = material_.eta_s * material_.damping_scale;
  pair_eta_n_.assign(col_.size(), eta_n_abs);
  pair_eta_s_.assign(col_.size(), eta_s_abs);
  if (material_.reference != DampingReference::mass_proportional) return;
  const double eta_n_rel = material_.eta_n * material_.damping_scale / m_eff_ref_;
  const double eta_s_rel = material_.eta_s * material_.damping_scale / m_eff_ref_;
  for (std::size_t i = 0; i + 1 < row_.size(); ++i)
    for (std::int32_t k = row_[i]; k < row_[i + 1]; ++k) {
      const std::size_t kk = static_cast<std::size_t>(k);
      const std::size_t j = static_cast<std::size_t>(col_[kk]);
      const double meff = mass_[i] * mass_[j] / (mass_[i] + mass_[j]);
      pair_meff_[kk] = meff;
      pair_eta_n_[kk] = eta_n_rel * meff;
      pair_eta_s_[kk] = eta_s_rel * meff;
    }
}

double Simulation::rebuild_strain_margin() const {
  // the affine part of a periodic cell's displacement since the last build, bounded
  // through the strain of the cell since the build
  double strain = 0;
  if (boundary_ == Boundary::periodic)
    strain = std::fabs(box_.lx() / box0_.lx() - 1) + std::fabs(box_.ly() / box0_.ly() - 1);
  return (2 * r_max_ + skin_) * strain;
}

void Simulation::maybe_rebuild() {
  // displacement since the last build (without the affine part, see above)
  if (2 * std::sqrt(max_disp2_) + rebuild_strain_margin() > skin_) rebuild();
}

// ---------------------------------------------------------------------------
// forces
// ---------------------------------------------------------------------------

template <bool Diag, bool Implicit>
void Simulation::compute_pair_range(std::size_t row_begin, std::size_t row_end, int mode, std::size_t block,
                                    Measures& acc) {
  // mode: what the pass does with the force on an entry's partner (kPassPlain ..
  // kPassMirror, see the declaration). block: the first slot of the calling thread's block
  // of the compact list. kPassMirror ignores the rows: it runs over mir_k_.
  const bool per = boundary_ == Boundary::periodic;
  auto run = [&](auto vec, auto periodic, auto md) {
    constexpr bool P = decltype(periodic)::value, V = decltype(vec)::value;
    constexpr int M = decltype(md)::value;
    switch (isa_) {
#if MICROPLAST_DEM_ISA_DISPATCH
      case KernelIsa::x86_64_v4: pair_range_v4<Diag, Implicit, P, V, M>(row_begin, row_end, block, acc); return;
      case KernelIsa::x86_64_v3: pair_range_v3<Diag, Implicit, P, V, M>(row_begin, row_end, block, acc); return;
#endif
      default: pair_range_generic<Diag, Implicit, P, V, M>(row_begin, row_end, block, acc);
    }
  };
  using T = std::true_type;
  using F = std::false_type;
  using Plain = std::integral_constant<int, kPassPlain>;
  using SplitM = std::integral_constant<int, kPassSplit>;
  using Drop = std::integral_constant<int, kPassDrop>;
  using Mirror = std::integral_constant<int, kPassMirror>;
  using Rows = std::integral_constant<int, kPassRows>;
  auto by_mode = [&](auto vec, auto periodic) {
    if (mode == kPassSplit) run(vec, periodic, SplitM{});
    else if (mode == kPassPlain) run(vec, periodic, Plain{});
    else {  // (the two-range step)
      // kPassRows: its own instances on an ordinary step only; a diagnostic step runs such rows
      // as kPassDrop, which gives them the same forces (none of their partners is dropped)
      if (mode == kPassRows) {
        if constexpr (Diag) run(vec, periodic, Drop{});
        else run(vec, periodic, Rows{});
      } else if (mode == kPassDrop) {
        run(vec, periodic, Drop{});
      } else {
        run(vec, periodic, Mirror{});
      }
    }
  };
  const bool vec = effective_force_kernel() == ForceKernel::vectorised;
  if (vec) { if (per) by_mode(T{}, T{}); else by_mode(T{}, F{}); }
  else { if (per) by_mode(F{}, T{}); else by_mode(F{}, F{}); }
}

// The copies of the force pass per instruction-set level: the same source (the body and
// the passes it calls are always inlined), compiled for SSE2, AVX2 and AVX-512.
template <bool Diag, bool Implicit, bool Periodic, bool Vectorised, int Mode>
void Simulation::pair_range_generic(std::size_t row_begin, std::size_t row_end, std::size_t block, Measures& acc) {
  compute_pair_range_impl<Diag, Implicit, Periodic, Vectorised, Mode>(row_begin, row_end, block, acc);
}
template <bool Diag, bool Implicit, bool Periodic, bool Vectorised, int Mode>
MICROPLAST_DEM_TARGET_V3 void Simulation::pair_range_v3(std::size_t row_begin, std::size_t row_end, std::size_t block,
                                                        Measures& acc) {
  compute_pair_range_impl<Diag, Implicit, Periodic, Vectorised, Mode>(row_begin, row_end, block, acc);
}
template <bool Diag, bool Implicit, bool Periodic, bool Vectorised, int Mode>
MICROPLAST_DEM_TARGET_V4 void Simulation::pair_range_v4(std::size_t row_begin, std::size_t row_end, std::size_t block,
                                                        Measures& acc) {
  compute_pair_range_impl<Diag, Implicit, Periodic, Vectorised, Mode>(row_begin, row_end, block, acc);
}

template <bool Diag, bool Implicit, bool Periodic, bool Vectorised, int Mode>
[[gnu::always_inline]] inline void Simulation::compute_pair_range_impl(std::size_t row_begin, std::size_t row_end,
                                                                      std::size_t block, Measures& acc) {
  // The list entries of the rows of this range, kContactBlockEntries at a time (session 14:
  // the compact list of a block stays in the core's first-level cache between the passes;
  // with the carry below, one thread takes 0.94-0.97 of the time of one slice per share,
  // session 15). Pass 1 over the block's entries: distance test only;
  // the touching entries are appended to the compact list in the calling thread's block of
  // the act_* arrays (branch-free: every entry is written at slot m, m advances only when
  // the pair touches), a pair that has just separated loses its history. The separation
  // test of a dense packing is a coin toss (about 60 % of the entries touch), so doing it
  // in a loop of its own removes a mispredicted branch from the contact-law loop. Then the
  // contact law on the compact list and the scatter (contact_pass_*). Every contact gets
  // the same operations, the forces are added in list order and the Love-Weber sums run
  // on across the blocks (one ContactPassSums), so the results do not depend on the block
  // size.
  constexpr bool per = Periodic;
  const double lx = box_.lx(), ly = box_.ly(), hx = 0.5 * lx, hy = 0.5 * ly;
  const std::int32_t* __restrict ROW = row_.data();
  const double* __restrict X = x_.data();
  const double* __restrict Y = y_.data();
  const double* __restrict R = r_.data();
  const std::int32_t* __restrict col = col_.data();
  // (kPassMirror: the range's copy of its border entries' histories, same entry index)
  constexpr bool mirror = Mode == kPassMirror;
  ContactHistory* __restrict H = mirror ? mir_hist_.data() : hist_.data();
  // (kPassMirror: the border entries of the range, 1 when its disks lie after the force gap)
  const LineVector<std::int32_t>& mirrors = mir_k_[force_index(row_begin) != row_begin ? 1 : 0];
  const std::int32_t* __restrict MK = mirrors.data();
  const std::size_t base = block;
  std::int32_t* __restrict AK = act_.data() + base;
  std::int32_t* __restrict AI = act_i_.data() + base;
  std::int32_t* __restrict AJ = act_j_.data() + base;
  double* __restrict ADX = act_dx_.data() + base;
  double* __restrict ADY = act_dy_.data() + base;
  double* __restrict AS = act_s_.data() + base;
  double* __restrict ARS = act_rs_.data() + base;
  double* __restrict ADVX = act_dvx_.data() + base;
  double* __restrict ADVY = act_dvy_.data() + base;
  double* __restrict AWI = act_wi_.data() + base;
  double* __restrict AWJ = act_wj_.data() + base;
  double* __restrict AM = act_meff_.data() + base;
  const double* __restrict VX = vx_.data();
  const double* __restrict VY = vy_.data();
  const double* __restrict W = w_.data();
  const double* __restrict PM = pair_meff_.data();
  const double exx = per ? lx_dot_ / lx : 0.0, eyy = per ? ly_dot_ / ly : 0.0;
  const std::int32_t* __restrict ROWOF = row_of_.data();
  const std::size_t shift = force_index(row_begin) - row_begin;  // (the share's disks: one side of the gap)
  ContactPassSums sums;
  std::size_t contacts = 0;
  // (two-range partition: the sums per chunk of rows; a diagnostic step sums as one thread
  // does, record_two_range_terms)
  if constexpr ((Mode == kPassDrop || Mode == kPassRows) && !Diag) start_range_chunks(sums, 0, row_begin, row_end);
  // (kPassMirror: positions in mir_k_, the entry k = mir_k_[position])
  const std::int32_t first = mirror ? 0 : ROW[row_begin], last = mirror ? static_cast<std::int32_t>(mirrors.size()) : ROW[row_end];
  constexpr auto B = static_cast<std::int32_t>(kContactBlockEntries);
  // Vectorised: passes 2-3 of a block take whole vectors of kLawVector slots only; the
  // touching entries left over (fewer than kLawVector) move to the front of the compact list
  // and go first in the next block's passes 2-3, so only the range's last block has a
  // vector loop epilogue (session 15: with one per block, 1 thread took 1.03 x session 13's
  // time on the fast vCPU; with the carry 0.94-0.97 x the session-14 step on 1 thread and
  // 0.976-0.989 x on 2, docs/dem_speed.md). The same contacts in the same order: the same
  // additions, the same results.
  constexpr std::size_t kLawVector = 8;  // doubles per AVX-512 register (a multiple of the AVX2 and SSE2 widths)
  static_assert(kContactBlockStride >= kContactBlockEntries + kLawVector - 1, "a block's slots hold the carry too");
  std::size_t m = 0;                     // (Vectorised: the entries carried over from the last block)
  for (std::int32_t kbeg = first; kbeg < last; kbeg += B) {
    const std::int32_t kend = std::min(last, kbeg + B);
    for (std::int32_t q = kbeg; q < kend; ++q) {
      const std::int32_t k = mirror ? MK[q] : q;
      const std::int32_t i = ROWOF[k], j = col[k];
      double dx = X[j] - X[i], dy = Y[j] - Y[i];
      if constexpr (per) {
        dx = dx > hx ? dx - lx : (dx < -hx ? dx + lx : dx);
        dy = dy > hy ? dy - ly : (dy < -hy ? dy + ly : dy);
      }
      const double rs = R[i] + R[j];
      const bool touch = dx * dx + dy * dy < rs * rs;
      AK[m] = k;
      ADX[m] = dx;  // branch vectors kept for pass 2 (no second gather / minimum image)
      ADY[m] = dy;
      if constexpr (Vectorised) {  // everything the vectorised law loop reads, so that it reads unit-stride only
        AI[m] = i;
        AJ[m] = j;
        AS[m] = H[k].tangential_spring;
        ARS[m] = rs;
        ADVX[m] = VX[j] - VX[i] + exx * dx;
        ADVY[m] = VY[j] - VY[i] + eyy * dy;
        AWI[m] = W[i] * R[i];
        AWJ[m] = W[j] * R[j];
        AM[m] = PM[k];
      }
      m += touch ? 1u : 0u;
      // just separated (rare): one well-predicted test on an integer (written as `!touch &&
      // H[k].touching`, the AVX2 copy branched on the touching flag first - a coin toss in a
      // dense packing)
      const std::uint32_t separated = static_cast<std::uint32_t>(!touch) & H[k].touching;
      if (separated != 0) H[k] = ContactHistory{};
      if constexpr (Diag && !mirror) {
        pair_fn_[static_cast<std::size_t>(k)] = 0;
        pair_ft_[static_cast<std::size_t>(k)] = 0;
      }
    }
    if constexpr (Vectorised) {
      const std::size_t full = kend == last ? m : m / kLawVector * kLawVector, rest = m - full;
      contact_pass_vectorised<Diag, Implicit, Periodic, Mode>(full, sums, base, shift);
      contacts += full;
      for (std::size_t c = 0; c < rest; ++c) {  // (what pass 1 wrote for the law loop, see above)
        const std::size_t f = full + c;
        AK[c] = AK[f]; AI[c] = AI[f]; AJ[c] = AJ[f]; ADX[c] = ADX[f]; ADY[c] = ADY[f]; AS[c] = AS[f];
        ARS[c] = ARS[f]; ADVX[c] = ADVX[f]; ADVY[c] = ADVY[f]; AWI[c] = AWI[f]; AWJ[c] = AWJ[f]; AM[c] = AM[f];
      }
      m = rest;
    } else {
      contact_pass_scalar<Diag, Implicit, Periodic, Mode>(m, sums, base, shift);
      contacts += m;
      m = 0;
    }
  }
  if constexpr ((Mode == kPassDrop || Mode == kPassRows) && !Diag) {
    if (row_end > row_begin) sums.flush(row_end);  // (the doubles now sit in the chunks; add_to adds the counts)
  }
  if constexpr (!mirror) sums.add_to(acc, contacts);
  else (void)acc;
}

namespace {
// The arrays a contact adds to: fx_, fy_, tq_, the three sections of pd_, pr_ - for disk j
// at index j when j belongs to this share (always with one share), otherwise at its slot of
// this share's compact buffer in the arrays' tails (force_col_[k]; see
// Simulation::fill_scratch_ranges()).
struct ForceTargets {
  double *fx, *fy, *tq, *pxx, *pyy, *pxy, *pr;
};
}  // namespace

void Simulation::prefetch_disk_lines(const LineVector<std::int32_t>& lines) const {
  // (two-range partition) the lines `lines` (of 8 disks) of the arrays a force pass reads of a
  // partner - x, y, vx, vy, w (a range's force pass, the other range's lines it reads)
  for (const std::int32_t l : lines) {
    const std::size_t o = static_cast<std::size_t>(l) * 8;
    for (const double* a : {x_.data(), y_.data(), vx_.data(), vy_.data(), w_.data()}) __builtin_prefetch(a + o);
  }
}

Simulation::TwoRangeTargets Simulation::two_range_targets(std::size_t shift) const {
  // (two-range partition) the range of a force pass whose disks sit `shift` entries on in the
  // force arrays: range 1 when they lie after the force gap; its disks [lo, lo + span); the
  // entry, relative to the range's base, where its dropped forces go - one of the gap, which
  // nothing reads: range 0 the gap's first entry, range 1 its last line
  const bool second = shift != 0;
  return {second, second ? two_border_ : 0, second ? x_.size() - two_border_ : two_border_,
          (second ? two_border_ + force_gap_ - 8 : two_border_) - shift};
}

void Simulation::start_range_chunks(ContactPassSums& sums, int which, std::size_t first, std::size_t last) {
  // (two-range partition) the chunks of rows [first, last) start at zero, empty ones stay so
  // (an empty range clears nothing: its chunk is the other range's), and the sums go to them
  const std::size_t C = kTwoRangeChunkRows;
  if (last > first)
    for (std::size_t c = first / C; c < (last + C - 1) / C; ++c) lw_chunk_[which][c] = Partial{};
  sums.start_chunks(first, lw_chunk_[which].data());
}

void Simulation::ContactPassSums::start_chunks(std::size_t row, Partial* p) {
  partials = p;
  chunk = row / kTwoRangeChunkRows;
  chunk_end = (chunk + 1) * kTwoRangeChunkRows;
}

void Simulation::ContactPassSums::flush(std::size_t row) {
  // the sums so far belong to the current chunk (one pass per chunk: stored, not added)
  Partial& sums = *this;
  partials[chunk] = sums;
  sums = Partial{};
  chunk = row / kTwoRangeChunkRows;
  chunk_end = (chunk + 1) * kTwoRangeChunkRows;
}

bool Simulation::superchunk_within(std::size_t g, std::size_t first_row, std::size_t last_row) const {
  // whether superchunk g's chunks all lie in rows [first_row, last_row) (chunk multiples, or n)
  const std::size_t C = kTwoRangeChunkRows, G = kTwoRangeSuperChunk, nchunks = lw_chunk_[0].size();
  const std::size_t c0 = first_row / C, c1 = last_row >= x_.size() ? nchunks : last_row / C;
  return g * G >= c0 && std::min(nchunks, (g + 1) * G) <= c1;
}

void Simulation::fold_superchunks(std::size_t first_row, std::size_t last_row) {
  // the superchunks that lie in rows [first_row, last_row) entirely: the left fold of
  // their chunks (one across the border: folded_sums)
  const std::size_t G = kTwoRangeSuperChunk, nchunks = lw_chunk_[0].size();
  for (std::size_t g = 0; g < lw_super_[0].size(); ++g)
    if (superchunk_within(g, first_row, last_row))
      for (int w = 0; w < 2; ++w) {
        Partial p;
        for (std::size_t c = g * G; c < std::min(nchunks, (g + 1) * G); ++c) p.add(lw_chunk_[w][c]);
        lw_super_[w][g] = p;
      }
}

Simulation::Partial Simulation::folded_sums(int which) const {
  // the superchunks in order; one that neither range holds entirely (the border's) from
  // its chunks, the same left fold fold_superchunks makes
  const std::size_t G = kTwoRangeSuperChunk, nchunks = lw_chunk_[0].size(), n = x_.size();
  Partial total;
  for (std::size_t g = 0; g < lw_super_[0].size(); ++g) {
    if (superchunk_within(g, 0, two_border_) || superchunk_within(g, two_border_, n)) {
      total.add(lw_super_[which][g]);
      continue;
    }
    Partial p;
    for (std::size_t c = g * G; c < std::min(nchunks, (g + 1) * G); ++c) p.add(lw_chunk_[which][c]);
    total.add(p);
  }
  return total;
}

void Simulation::record_two_range_terms(ContactPassSums& sums, const ContactPassSums& one) {
  // one contact's terms of the sums (each a single addition to zero: the term itself), kept
  // in list order for the serial end (forces_finish) to add after range 0's running sums
  two_rec_.push_back(static_cast<const Partial&>(one));
  sums.sliding += one.sliding;
}

void Simulation::ContactPassSums::add_to(Measures& acc, std::size_t contacts) const {
  acc.lw_xx += sxx;
  acc.lw_yy += syy;
  acc.lw_xy += sxy;
  acc.stiff_xx += kxx;
  acc.stiff_yy += kyy;
  acc.contacts += static_cast<std::int64_t>(contacts);
  acc.sliding += sliding;
  acc.mean_contact_force += fsum;
  acc.elastic_energy += epot;
}

void Simulation::diagnose_contact(ContactPassSums& sums, const DiagnosticContact& c) {
  // diagnostic steps only (both force passes): the contact's forces for snapshots, the
  // mean contact force, the affine stiffness estimate, the elastic energy and the contact
  // counts per disk (another thread may count the same disk: atomic, not in the hot loop)
  const ContactParams& cp = material_.contact;
  pair_fn_[c.k] = c.f_n;
  pair_ft_[c.k] = c.f_t;
  sums.fsum += std::sqrt(c.f_n * c.f_n + c.f_t * c.f_t);
  sums.kxx += cp.k_n * c.dx * c.dx * c.nx * c.nx;
  sums.kyy += cp.k_n * c.dy * c.dy * c.ny * c.ny;
  sums.epot += 0.5 * cp.k_n * c.overlap * c.overlap + 0.5 * c.spring * c.spring / cp.k_s;
  std::int32_t* nc = ncontact_.data();
  std::atomic_ref<std::int32_t>(nc[c.i]).fetch_add(1, std::memory_order_relaxed);
  std::atomic_ref<std::int32_t>(nc[c.j]).fetch_add(1, std::memory_order_relaxed);
}

template <bool Diag, bool Implicit, bool Periodic, int Mode>
[[gnu::always_inline]] inline void Simulation::contact_pass_scalar(std::size_t m, ContactPassSums& sums,
                                                                   std::size_t base, std::size_t shift) {
  // Default pass: one scalar loop, linear_contact_force() per touching pair, forces
  // scattered to both disks as they are computed (disk i is always this thread's, j
  // maybe not: targets_of).
  const std::size_t np = force_stride_;  // (the sections of pd_; = disks with one share)
  // (shift: where this share's disks' entries are, force_index; disk i at own.fx[i])
  const ForceTargets own{fx_.data() + shift, fy_.data() + shift, tq_.data() + shift, pd_.data() + shift,
                         pd_.data() + np + shift, pd_.data() + 2 * np + shift, pr_.data() + shift};
  // not restrict: J.* below may be these same arrays (disk j of this thread)
  double* fx = own.fx;
  double* fy = own.fy;
  double* tq = own.tq;
  double* pd = own.pxx;
  double* py = own.pyy;
  double* pxyv = own.pxy;
  double* pr = own.pr;
  // Split: where entry k adds the force on its partner (the partner or its buffer slot)
  const std::int32_t* __restrict FCOL = force_col_.data();
  constexpr bool Split = Mode == kPassSplit, mirror = Mode == kPassMirror, drop = Mode == kPassDrop;
  constexpr bool chunked = drop || Mode == kPassRows;  // (a range's rows: the sums per chunk)
  const auto [second, lo, span, trash] = two_range_targets(shift);  // (kPassDrop, kPassMirror)
  const double lx = box_.lx(), ly = box_.ly();
  const double exx = Periodic ? lx_dot_ / lx : 0.0, eyy = Periodic ? ly_dot_ / ly : 0.0;
  const ContactParams cp = material_.contact;
  const double dt = dt_;
  const double* __restrict VX = vx_.data();
  const double* __restrict VY = vy_.data();
  const double* __restrict W = w_.data();
  const double* __restrict R = r_.data();
  const double* __restrict PEN = pair_eta_n_.data();
  const double* __restrict PES = pair_eta_s_.data();
  const std::int32_t* __restrict col = col_.data();
  const std::int32_t* __restrict ROWOF = row_of_.data();
  ContactHistory* __restrict H = mirror ? mir_hist_.data() : hist_.data();
  const std::int32_t* __restrict AK = act_.data() + base;
  const double* __restrict ADX = act_dx_.data() + base;
  const double* __restrict ADY = act_dy_.data() + base;
  for (std::size_t c = 0; c < m; ++c) {
    const std::int32_t k = AK[c];
    const std::size_t i = static_cast<std::size_t>(ROWOF[k]);
    const std::size_t j = static_cast<std::size_t>(col[k]);
    const double dx = ADX[c], dy = ADY[c];
    const double ri = R[i], rj = R[j];
    const double rs = ri + rj;
    const double d = std::sqrt(dx * dx + dy * dy);
    const double inv = 1.0 / d;
    const double nx = dx * inv, ny = dy * inv;
    const double tx = -ny, ty = nx;
    const double dvx = VX[j] - VX[i] + exx * dx, dvy = VY[j] - VY[i] + eyy * dy;
    const double closing = -(dvx * nx + dvy * ny);
    const double vt = dvx * tx + dvy * ty - W[i] * ri - W[j] * rj;
    const double en = PEN[k], es = PES[k];
    ContactHistory& h = H[k];
    const ContactForce f = linear_contact_force(rs - d, closing, vt, en, es, cp, dt, h);
    const double Fx = f.f_n * nx + f.f_t * tx, Fy = f.f_n * ny + f.f_t * ty;
    const std::size_t ii = mirror ? trash : i;
    fx[ii] -= Fx;
    fy[ii] -= Fy;
    tq[ii] -= ri * f.f_t;
    // P = eta_n n n^T + 2 eta_s t t^T (tangential part only while the dashpot acts)
    const double ps = Implicit ? (h.sliding ? 0.0 : 2 * es) : 0.0;
    const double pxx = en * nx * nx + ps * tx * tx, pyy = en * ny * ny + ps * ty * ty;
    const double pxy = (en - ps) * nx * ny;
    if constexpr (Implicit) {
      pd[ii] += pxx;
      py[ii] += pyy;
      pxyv[ii] += pxy;
      pr[ii] += ps * ri * ri;
    }
    // disk j: the same additions into the shared arrays or, for a partner of another share,
    // into this share's buffer slot (Split: index force_col_[k], no branch)
    auto add_j = [&](const ForceTargets& J, std::size_t q) {
      J.fx[q] += Fx;
      J.fy[q] += Fy;
      J.tq[q] -= rj * f.f_t;
      if constexpr (Implicit) {
        J.pxx[q] += pxx;
        J.pyy[q] += pyy;
        J.pxy[q] += pxy;
        J.pr[q] += ps * rj * rj;
      }
    };
    add_j(own, Split ? static_cast<std::size_t>(FCOL[k]) : drop ? (j - lo < span ? j : trash) : j);
    if constexpr (chunked && !Diag) {
      if (i >= sums.chunk_end) sums.flush(i);
    }
    // (two-range partition, diagnostic step: range 1 records each contact's terms, which the
    // serial end adds after range 0's sums - the 1-thread order, record_two_range_terms)
    ContactPassSums one;
    ContactPassSums& into = drop && Diag && second ? one : sums;
    if constexpr (!mirror) into.add_love_weber(dx, dy, Fx, Fy, h.sliding);
    if constexpr (Diag && !mirror)
      diagnose_contact(into, DiagnosticContact{static_cast<std::size_t>(k), i, j, f.f_n, f.f_t, dx, dy, nx, ny,
                                               rs - d, h.tangential_spring});
    if constexpr (drop && Diag) {
      if (second) record_two_range_terms(sums, one);
    }
  }
}

namespace {
// Pass 2 of the vectorised force pass: the contact law on every slot c of the compact
// contact list (inputs gathered by pass 1: branch vector dx, dy; rs = r_i + r_j; relative
// velocity dvx, dvy = v_j - v_i (+ affine velocity of a periodic cell); wi = w_i r_i,
// wj = w_j r_j; meff = m_eff (mass-proportional dashpots) or 1; spring in/out; outputs for
// the scatter pass: sliding 0/1, force on j, f_t, f_n, implicit dashpot terms).
// Unit-stride loads and stores only and no branch (linear_contact_force_select), so the
// loop vectorises (check: -fopt-info-vec-optimized reports this loop); the same
// operations in the same order as Simulation::contact_pass_scalar(). A free function with
// restrict-qualified parameters: with the same loop over local restrict pointers (in the
// member function, or copied from a struct) GCC 12 did not vectorise it.
template <bool Implicit>
[[gnu::always_inline]] inline void contact_law_on_compact_list(std::size_t m, const double* __restrict DX, const double* __restrict DY,
                                 const double* __restrict RS, const double* __restrict DVX,
                                 const double* __restrict DVY, const double* __restrict WI,
                                 const double* __restrict WJ,
                                 const double* __restrict ME, double* __restrict S, double* __restrict SL,
                                 double* __restrict FX, double* __restrict FY, double* __restrict FT,
                                 double* __restrict FN, double* __restrict PXX, double* __restrict PYY,
                                 double* __restrict PXY, double* __restrict PS, double eta_n_coef,
                                 double eta_s_coef, const ContactParams cp, double dt) {
  for (std::size_t c = 0; c < m; ++c) {
    const double dx = DX[c], dy = DY[c];
    const double d = std::sqrt(dx * dx + dy * dy);
    const double inv = 1.0 / d;
    const double nx = dx * inv, ny = dy * inv;
    const double tx = -ny, ty = nx;
    const double dvx = DVX[c], dvy = DVY[c];
    const double closing = -(dvx * nx + dvy * ny);
    const double vt = dvx * tx + dvy * ty - WI[c] - WJ[c];
    const double en = eta_n_coef * ME[c], es = eta_s_coef * ME[c];
    ContactHistory h{S[c], 0u, 1u};
    const ContactForce f = linear_contact_force_select(RS[c] - d, closing, vt, en, es, cp, dt, h);
    S[c] = h.tangential_spring;
    SL[c] = h.sliding ? 1.0 : 0.0;
    FX[c] = f.f_n * nx + f.f_t * tx;
    FY[c] = f.f_n * ny + f.f_t * ty;
    FT[c] = f.f_t;
    FN[c] = f.f_n;
    if constexpr (Implicit) {
      const double p = h.sliding ? 0.0 : 2 * es;  // as the scalar pass
      PXX[c] = en * nx * nx + p * tx * tx;
      PYY[c] = en * ny * ny + p * ty * ty;
      PXY[c] = (en - p) * nx * ny;
      PS[c] = p;
    }
  }
}
}  // namespace

template <bool Diag, bool Implicit, bool Periodic, int Mode>
[[gnu::always_inline]] inline void Simulation::contact_pass_vectorised(std::size_t m, ContactPassSums& sums,
                                                                       std::size_t base, std::size_t shift) {
  // Pass 2: the contact law on the compact list, one branch-free loop over contact slots
  // (velocities gathered by index, everything else unit-stride), results kept per slot.
  // Pass 3: scatter of the slot results to the disks (scalar: two slots can share a disk)
  // and the histories written back to the list entries.
  // The arithmetic is that of contact_pass_scalar() operation for operation, so the
  // forces, torques and histories are the same to the last bit; only the stress sums
  // are added in another order (vector lanes).
  const std::size_t np = force_stride_;  // (the sections of pd_; = disks with one share)
  // (shift: where this share's disks' entries are, force_index; disk i at own.fx[i])
  const ForceTargets own{fx_.data() + shift, fy_.data() + shift, tq_.data() + shift, pd_.data() + shift,
                         pd_.data() + np + shift, pd_.data() + 2 * np + shift, pr_.data() + shift};
  // not restrict: J.* below may be these same arrays (disk j of this thread)
  double* fx = own.fx;
  double* fy = own.fy;
  double* tq = own.tq;
  double* pd = own.pxx;
  double* py = own.pyy;
  double* pxyv = own.pxy;
  double* pr = own.pr;
  const std::int32_t* __restrict FCOL = force_col_.data();  // (Split) partner or its buffer slot
  constexpr bool Split = Mode == kPassSplit, mirror = Mode == kPassMirror, drop = Mode == kPassDrop;
  constexpr bool chunked = drop || Mode == kPassRows;  // (a range's rows: the sums per chunk)
  const auto [second, lo, span, trash] = two_range_targets(shift);  // (kPassDrop, kPassMirror)
  const ContactParams cp = material_.contact;
  const double dt = dt_;
  const double* __restrict R = r_.data();
  const std::int32_t* __restrict AK = act_.data() + base;
  const std::int32_t* __restrict AI = act_i_.data() + base;
  const std::int32_t* __restrict AJ = act_j_.data() + base;
  const double* __restrict ADX = act_dx_.data() + base;
  const double* __restrict ADY = act_dy_.data() + base;
  double* __restrict AS = act_s_.data() + base;
  double* __restrict ASL = act_sl_.data() + base;  // 0/1 as double: one vector type in the loop
  double* __restrict AFX = act_fx_.data() + base;
  double* __restrict AFY = act_fy_.data() + base;
  double* __restrict AFT = act_ft_.data() + base;
  double* __restrict AFN = act_fn_.data() + base;
  double* __restrict APXX = act_pxx_.data() + base;
  double* __restrict APYY = act_pyy_.data() + base;
  double* __restrict APXY = act_pxy_.data() + base;
  double* __restrict APS = act_ps_.data() + base;
  // the pair's dashpots: eta * (m_eff / m_eff_ref) or, absolute, eta * 1 (pair_meff_ = 1)
  const bool absolute = material_.reference == DampingReference::absolute;
  const double eta_n_coef = material_.eta_n * material_.damping_scale / (absolute ? 1.0 : m_eff_ref_);
  const double eta_s_coef = material_.eta_s * material_.damping_scale / (absolute ? 1.0 : m_eff_ref_);
  const double* __restrict ARS = act_rs_.data() + base;
  const double* __restrict ADVX = act_dvx_.data() + base;
  const double* __restrict ADVY = act_dvy_.data() + base;
  const double* __restrict AWI = act_wi_.data() + base;
  const double* __restrict AWJ = act_wj_.data() + base;
  const double* __restrict AM = act_meff_.data() + base;
  contact_law_on_compact_list<Implicit>(m, ADX, ADY, ARS, ADVX, ADVY, AWI, AWJ, AM, AS, ASL, AFX, AFY, AFT, AFN, APXX,
                                        APYY, APXY, APS, eta_n_coef, eta_s_coef, cp, dt);
  // ---- pass 3: scatter
  ContactHistory* __restrict H = mirror ? mir_hist_.data() : hist_.data();
  for (std::size_t c = 0; c < m; ++c) {
    const std::size_t i = static_cast<std::size_t>(AI[c]), j = static_cast<std::size_t>(AJ[c]);
    const double Fx = AFX[c], Fy = AFY[c], ft = AFT[c];
    const std::size_t ii = mirror ? trash : i;
    fx[ii] -= Fx;
    fy[ii] -= Fy;
    const double ri = R[i], rj = R[j];
    tq[ii] -= ri * ft;
    if constexpr (Implicit) {
      pd[ii] += APXX[c];
      py[ii] += APYY[c];
      pxyv[ii] += APXY[c];
      pr[ii] += APS[c] * ri * ri;
    }
    // disk j: shared arrays or this share's buffer slot (as contact_pass_scalar)
    const std::size_t k = static_cast<std::size_t>(AK[c]);
    auto add_j = [&](const ForceTargets& J, std::size_t q) {
      J.fx[q] += Fx;
      J.fy[q] += Fy;
      J.tq[q] -= rj * ft;
      if constexpr (Implicit) {
        J.pxx[q] += APXX[c];
        J.pyy[q] += APYY[c];
        J.pxy[q] += APXY[c];
        J.pr[q] += APS[c] * rj * rj;
      }
    };
    add_j(own, Split ? static_cast<std::size_t>(FCOL[k]) : drop ? (j - lo < span ? j : trash) : j);
    const std::uint32_t sliding = ASL[c] != 0.0 ? 1u : 0u;
    H[k] = ContactHistory{AS[c], sliding, 1u};
    const double dx = ADX[c], dy = ADY[c];
    if constexpr (chunked && !Diag) {
      if (i >= sums.chunk_end) sums.flush(i);
    }
    ContactPassSums one;  // (as contact_pass_scalar)
    ContactPassSums& into = drop && Diag && second ? one : sums;
    if constexpr (!mirror) into.add_love_weber(dx, dy, Fx, Fy, sliding);  // in contact order, as the scalar pass
    if constexpr (Diag && !mirror) {
      const double d = std::sqrt(dx * dx + dy * dy);
      const double inv = 1.0 / d;
      diagnose_contact(into, DiagnosticContact{k, i, j, AFN[c], ft, dx, dy, dx * inv, dy * inv, ri + rj - d, AS[c]});
    }
    if constexpr (drop && Diag) {
      if (second) record_two_range_terms(sums, one);
    }
  }
}

template <bool Diag, bool Implicit, bool TwoRange>
void Simulation::compute_wall_forces(Measures& acc, std::size_t first, std::size_t last, bool record) {
  // disks [first, last): all of them on one thread; a thread's own rows on several (its
  // disks' forces are its own to write; another thread may count their contacts at the
  // same time on a diagnostic step, hence the atomic count there)
  const bool shared_counts = shares_ > 1 || two_range_;
  ContactParams cp = material_.contact;
  cp.friction = material_.wall_friction;
  const double xc = 0.5 * (box_.xlo + box_.xhi), yc = 0.5 * (box_.ylo + box_.yhi);
  const double lx = box_.lx(), ly = box_.ly();
  const double wall_pos[4] = {box_.xlo, box_.xhi, box_.ylo, box_.yhi};
  const double nxw[4] = {1, -1, 0, 0}, nyw[4] = {0, 0, 1, -1};
  const double vwall_n[4] = {-0.5 * lx_dot_, 0.5 * lx_dot_, -0.5 * ly_dot_, 0.5 * ly_dot_};
  const ContactHistory* hist = wall_hist_.data();
  // (two-range partition: the Love-Weber and energy sums per chunk, lw_chunk_[1]; range 1
  // records its wall forces, forces_finish adds them after range 0's in disk order)
  ContactPassSums ws;
  if constexpr (TwoRange && !Diag) start_range_chunks(ws, 1, first, last);
  for (std::size_t i = first; i < last; ++i) {
    const double ri = r_[i];
    const double dist[4] = {x_[i] - wall_pos[0], wall_pos[1] - x_[i], y_[i] - wall_pos[2], wall_pos[3] - y_[i]};
    if constexpr (!Diag) {
      // most disks are away from all four walls and have no wall history: then the loop
      // below would only `continue` four times (no state change), so skip it. The same
      // comparisons; on diagnostic steps the full loop runs (it clears wall_fn_/wall_ft_).
      // Cachegrind, 1500 disks: this loop was 89 instructions per disk and step.
      const bool near = (dist[0] < ri) | (dist[1] < ri) | (dist[2] < ri) | (dist[3] < ri);
      const std::uint32_t touched = hist[4 * i].touching | hist[4 * i + 1].touching | hist[4 * i + 2].touching |
                                    hist[4 * i + 3].touching;
      if (!near & (touched == 0)) continue;
    }
    for (int w = 0; w < 4; ++w) {
      ContactHistory& h = wall_hist_[4 * i + static_cast<std::size_t>(w)];
      if (dist[w] >= ri) {
        if (h.touching) h = ContactHistory{};
        if constexpr (Diag) { wall_fn_[4 * i + static_cast<std::size_t>(w)] = 0; wall_ft_[4 * i + static_cast<std::size_t>(w)] = 0; }
        continue;
      }
      const double nx = nxw[w], ny = nyw[w], tx = -ny, ty = nx;
      // wall surface velocity: normal motion plus the stretch of the box
      double uwx = 0, uwy = 0;
      if (w < 2) { uwx = (w == 0 ? -1 : 1) * 0.5 * lx_dot_; uwy = (y_[i] - yc) / ly * ly_dot_; }
      else { uwy = (w == 2 ? -1 : 1) * 0.5 * ly_dot_; uwx = (x_[i] - xc) / lx * lx_dot_; }
      (void)vwall_n;
      const double dvx = vx_[i] - uwx, dvy = vy_[i] - uwy;
      const double closing = -(dvx * nx + dvy * ny);
      const double vt = dvx * tx + dvy * ty - w_[i] * ri;
      double en, es;
      if (material_.reference == DampingReference::absolute) {
        en = material_.eta_n * material_.damping_scale;
        es = material_.eta_s * material_.damping_scale;
      } else {
        en = material_.eta_n * material_.damping_scale * mass_[i] / m_eff_ref_;
        es = material_.eta_s * material_.damping_scale * mass_[i] / m_eff_ref_;
      }
      const ContactForce f = linear_contact_force(ri - dist[w], closing, vt, en, es, cp, dt_, h);
      const double Fx = f.f_n * nx + f.f_t * tx, Fy = f.f_n * ny + f.f_t * ty;
      const std::size_t fi = force_index(i);
      fx_[fi] += Fx;
      fy_[fi] += Fy;
      tq_[fi] -= ri * f.f_t;
      if constexpr (Implicit) {
        const double ps = h.sliding ? 0.0 : 2 * es;
        pd_[fi] += en * nx * nx + ps * tx * tx;
        pd_[force_stride_ + fi] += en * ny * ny + ps * ty * ty;
        pd_[2 * force_stride_ + fi] += (en - ps) * nx * ny;
        pr_[fi] += ps * ri * ri;
      }
      // Love-Weber: (contact point -> centre) = dist * n_w
      if constexpr (TwoRange && Diag) {
        // (diagnostic step: each wall contact's terms, added at the serial end after all the
        // contacts' in disk order, as one thread; the energy term below)
        two_wall_rec_[record ? 1 : 0].push_back(Partial{dist[w] * nx * Fx, dist[w] * ny * Fy,
                                                         0.5 * dist[w] * (nx * Fy + ny * Fx), 0, 0, 0, 0});
      } else if constexpr (TwoRange) {
        if (i >= ws.chunk_end) ws.flush(i);
        ws.sxx += dist[w] * nx * Fx;
        ws.syy += dist[w] * ny * Fy;
        ws.sxy += 0.5 * dist[w] * (nx * Fy + ny * Fx);
      } else {
        acc.lw_xx += dist[w] * nx * Fx;
        acc.lw_yy += dist[w] * ny * Fy;
        acc.lw_xy += 0.5 * dist[w] * (nx * Fy + ny * Fx);
      }
      if (TwoRange && record) wall_rec_[w].push_back(f.f_n);
      else acc.wall_force[w] += f.f_n;
      acc.wall_contacts[w]++;
      if constexpr (Diag) {
        wall_fn_[4 * i + static_cast<std::size_t>(w)] = f.f_n;
        wall_ft_[4 * i + static_cast<std::size_t>(w)] = f.f_t;
        const double e = 0.5 * cp.k_n * (ri - dist[w]) * (ri - dist[w]) +
                         0.5 * h.tangential_spring * h.tangential_spring / cp.k_s;
        if constexpr (TwoRange) two_wall_rec_[record ? 1 : 0].back().epot = e;
        else acc.elastic_energy += e;
        if (shared_counts) std::atomic_ref<std::int32_t>(ncontact_[i]).fetch_add(1, std::memory_order_relaxed);
        else ncontact_[i]++;
      }
    }
  }
  if constexpr (TwoRange && !Diag) {
    if (last > first) ws.flush(last);
  }
}

template <bool Diag>
void Simulation::forces_start() {
  // fx_, fy_, tq_, pd_, pr_ are zero here (integrate() clears them while it reads them);
  // each share's buffer is cleared by its own force pass (force_share, session 9)
  if constexpr (Diag) std::fill(ncontact_.begin(), ncontact_.end(), 0);
  // (part_[s] is cleared by the thread that computes share s, force_share: session 8, the
  // calling thread clearing all S entries here moved the other thread's lines to it and back)
  if (part_.size() != static_cast<std::size_t>(shares_)) part_.assign(static_cast<std::size_t>(shares_), ThreadMeasures{});
  ++share_passes_;
}

template <bool Diag, bool Implicit>
void Simulation::force_share(std::size_t s, int t) {
  // share s: its contacts (own disks straight into the shared arrays, partners of other
  // shares into its buffer) and, walls mode, the wall forces of its own disks; its sums
  // into part_[s]. One share: the whole list, the walls after the contacts (forces_finish).
  part_[s] = ThreadMeasures{};
  const std::size_t block = static_cast<std::size_t>(t) * kContactBlockStride;
  if (shares_ == 1) compute_pair_range<Diag, Implicit>(0, x_.size(), kPassPlain, block, part_[0]);
  else {
    // the buffer's slots are cleared here, by the thread that fills them, not by the
    // integration that reads them (session 9): at a border between the threads each of its
    // lines then crosses the cores once per step with its data (read by the partners' owner:
    // the line becomes shared) and comes back as an invalidation only, instead of twice with
    // its data (read and cleared: owned by the partners' owner; then written again here).
    // The same zeros before the same additions: the same results.
    const std::size_t first = x_.size() + buffer_off_[s], slots = slot_off_[s + 1] - slot_off_[s];
    for (auto* v : {&fx_, &fy_, &tq_}) std::fill_n(v->data() + first, slots, 0.0);
    if constexpr (Implicit) {
      for (std::size_t a = 0; a < 3; ++a) std::fill_n(pd_.data() + a * force_stride_ + first, slots, 0.0);
      std::fill_n(pr_.data() + first, slots, 0.0);
    }
    compute_pair_range<Diag, Implicit>(split_[s], split_[s + 1], kPassSplit, block, part_[s]);
    if (boundary_ == Boundary::walls) compute_wall_forces<Diag, Implicit>(part_[s], split_[s], split_[s + 1]);
  }
}

template <bool Diag, bool Implicit>
void Simulation::compute_forces() {
  // The force pass outside a step: the 1-thread step, and the forces of the initial state
  // (init) on any thread count. The shares in order on the calling thread (one share: the
  // single-range pass); a share's arithmetic does not depend on the thread that runs it, so
  // this gives the multi-thread step's numbers too. (Until session 11 the initial pass of a
  // multi-thread run was claimed by the team through a second claim protocol of its own,
  // force_claimed, kept only for this one pass.)
  forces_start<Diag>();
  if (two_range_) {
    two_range_forces<Diag, Implicit>(0, 0);
    two_range_forces<Diag, Implicit>(1, 0);
  } else {
    for (std::size_t q = 0; q < static_cast<std::size_t>(shares_); ++q) {
      force_share<Diag, Implicit>(q, 0);
      count_share_run(0, q);
    }
  }
  forces_finish<Diag, Implicit>();
}

template <bool Diag, bool Implicit>
void Simulation::two_range_forces(std::size_t q, int t) {
  // range q's force pass (fill_two_range) on thread t (whose compact-list block it uses),
  // its sums into two_part_[q]: range 1 its border entries, its rows, its walls; range 0
  // its rows, its border entries (periodic wrap-around), its walls
  prefetch_disk_lines(two_foreign_[q]);  // (the other range's disks it reads, fill_two_range)
  ThreadMeasures& acc = two_part_[q];
  acc = ThreadMeasures{};
  const std::size_t block = static_cast<std::size_t>(t) * kContactBlockStride;
  const auto [lo, hi] = two_range_rows(q);
  if (q == 1) compute_pair_range<Diag, Implicit>(lo, hi, kPassMirror, block, acc);
  if constexpr (Diag) {
    // (one pass: a diagnostic step's sums run through the pass, split they would be added in
    // another order)
    compute_pair_range<Diag, Implicit>(lo, hi, kPassDrop, block, acc);
  } else {
    // the rows with a partner in the other range with the select (kPassDrop), the others
    // without (kPassRows); the runs are whole chunks, so the sums are the chunks' all the same
    std::size_t at = lo;
    const auto& runs = two_drop_runs_[q];
    for (std::size_t r = 0; r < runs.size(); r += 2) {
      if (runs[r] > at) compute_pair_range<Diag, Implicit>(at, runs[r], kPassRows, block, acc);
      compute_pair_range<Diag, Implicit>(runs[r], runs[r + 1], kPassDrop, block, acc);
      at = runs[r + 1];
    }
    if (hi > at) compute_pair_range<Diag, Implicit>(at, hi, kPassRows, block, acc);
  }
  if (q == 0) compute_pair_range<Diag, Implicit>(lo, hi, kPassMirror, block, acc);
  if (boundary_ == Boundary::walls) compute_wall_forces<Diag, Implicit, true>(acc, lo, hi, q == 1);
  fold_superchunks(lo, hi);
}

template <bool Diag, bool Implicit>
void Simulation::forces_finish() {
  const std::size_t n = x_.size();
  Measures acc;
  if (two_range_) {
    // the counts of both ranges; the Love-Weber and diagnostic sums over the chunks
    // (folded_sums: the same wherever the border lies), contacts then walls; the wall
    // forces in disk order, range 0's sums then range 1's records (as one thread's pass)
    acc = two_part_[0];
    const Measures& p = two_part_[1];
    acc.contacts += p.contacts;
    acc.sliding += p.sliding;
    if constexpr (Diag) {
      // a diagnostic step: range 0's running sums, then range 1's contacts' terms, then the
      // walls' terms of both ranges in disk order - the 1-thread sums to the last bit (the
      // scenario's servo reads the stiffness and its stages the unbalanced force ratio)
      for (const Partial& t : two_rec_) {
        acc.lw_xx += t.sxx; acc.lw_yy += t.syy; acc.lw_xy += t.sxy;
        acc.stiff_xx += t.kxx; acc.stiff_yy += t.kyy;
        acc.mean_contact_force += t.fsum;
        acc.elastic_energy += t.epot;
      }
      two_rec_.clear();
      for (auto& rec : two_wall_rec_) {
        for (const Partial& t : rec) {
          acc.lw_xx += t.sxx; acc.lw_yy += t.syy; acc.lw_xy += t.sxy;
          acc.elastic_energy += t.epot;
        }
        rec.clear();
      }
    } else {
      const Partial pc = folded_sums(0);
      acc.lw_xx = pc.sxx; acc.lw_yy = pc.syy; acc.lw_xy = pc.sxy;
      acc.stiff_xx = pc.kxx; acc.stiff_yy = pc.kyy;
      acc.mean_contact_force = pc.fsum;
      acc.elastic_energy = pc.epot;
      if (boundary_ == Boundary::walls) {
        const Partial pw = folded_sums(1);
        acc.lw_xx += pw.sxx; acc.lw_yy += pw.syy; acc.lw_xy += pw.sxy;
        acc.elastic_energy += pw.epot;
      }
    }
    for (int w = 0; w < 4; ++w) {
      for (const double f : wall_rec_[w]) acc.wall_force[w] += f;
      wall_rec_[w].clear();
      acc.wall_contacts[w] += p.wall_contacts[w];
    }
  } else if (shares_ == 1) {
    acc = part_[0];
  } else {
    scratch_pending_ = true;
    if constexpr (Diag) reduce_scratch();
    for (const auto& p : part_) {
      acc.lw_xx += p.lw_xx; acc.lw_yy += p.lw_yy; acc.lw_xy += p.lw_xy;
      acc.stiff_xx += p.stiff_xx; acc.stiff_yy += p.stiff_yy;
      acc.contacts += p.contacts; acc.sliding += p.sliding;
      acc.mean_contact_force += p.mean_contact_force;
      acc.elastic_energy += p.elastic_energy;
      for (int w = 0; w < 4; ++w) {
        acc.wall_force[w] += p.wall_force[w];
        acc.wall_contacts[w] += p.wall_contacts[w];
      }
    }
  }
  // one share: the walls here, after the contacts (several shares: each in its force
  // pass, over its own disks, force_share; their sums added above in share order)
  if (boundary_ == Boundary::walls && shares_ == 1 && !two_range_) compute_wall_forces<Diag, Implicit>(acc, 0, n);
  const double area = box_.lx() * box_.ly();
  Measures out;
  out.lw_xx = acc.lw_xx / area;
  out.lw_yy = acc.lw_yy / area;
  out.lw_xy = acc.lw_xy / area;
  out.stiff_xx = Diag ? acc.stiff_xx / area : m_.stiff_xx;
  out.stiff_yy = Diag ? acc.stiff_yy / area : m_.stiff_yy;
  out.contacts = acc.contacts;
  out.sliding = acc.sliding;
  for (int w = 0; w < 4; ++w) {
    out.wall_contacts[w] = acc.wall_contacts[w];
    out.wall_force[w] = acc.wall_force[w];
  }
  out.wall_sigma_xx = 0.5 * (acc.wall_force[0] + acc.wall_force[1]) / box_.ly();
  out.wall_sigma_yy = 0.5 * (acc.wall_force[2] + acc.wall_force[3]) / box_.lx();
  if constexpr (Diag) {
    out.mean_contact_force = acc.contacts > 0 ? acc.mean_contact_force / static_cast<double>(acc.contacts) : 0.0;
    double fnet = 0, ke = 0;
    std::int64_t nr = 0, nrc = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t fi = force_index(i);
      fnet += std::sqrt(fx_[fi] * fx_[fi] + fy_[fi] * fy_[fi]);
      ke += 0.5 * mass_[i] * (vx_[i] * vx_[i] + vy_[i] * vy_[i]) + 0.5 * inertia_[i] * w_[i] * w_[i];
      if (ncontact_[i] >= 2) { ++nr; nrc += ncontact_[i]; }
    }
    out.mean_net_force = fnet / static_cast<double>(n);
    out.kinetic_energy = ke;
    out.elastic_energy = acc.elastic_energy;
    out.nonrattlers = nr;
    out.nonrattler_contacts2 = nrc;
  } else {
    out.mean_contact_force = m_.mean_contact_force;
    out.mean_net_force = m_.mean_net_force;
    out.kinetic_energy = m_.kinetic_energy;
    out.elastic_energy = m_.elastic_energy;
    out.nonrattlers = m_.nonrattlers;
    out.nonrattler_contacts2 = m_.nonrattler_contacts2;
  }
  m_ = out;
}

// ---------------------------------------------------------------------------
// integration: central differences (leapfrog), forces at x_n with v_{n-1/2}
// ---------------------------------------------------------------------------

void Simulation::reduce_scratch() {
  // the additions integrate_range() would make, in the same order for every disk
  if (!scratch_pending_) return;
  const std::size_t n = x_.size(), N = force_stride_;
  for (std::size_t t = 0; t < static_cast<std::size_t>(shares_); ++t) {
    const std::int32_t* disk = slot_disk_.data() + slot_off_[t];
    for (std::size_t c = 0; c < slot_off_[t + 1] - slot_off_[t]; ++c) {
      const std::size_t i = force_index(static_cast<std::size_t>(disk[c])), z = n + buffer_off_[t] + c;
      fx_[i] += fx_[z]; fy_[i] += fy_[z]; tq_[i] += tq_[z];
      pd_[i] += pd_[z]; pd_[N + i] += pd_[N + z]; pd_[2 * N + i] += pd_[2 * N + z];
      pr_[i] += pr_[z];  // (the slots are not cleared here: the next force pass clears them first, force_share)
    }
  }
  scratch_pending_ = false;
}

namespace {
// One line (8 doubles, 64-byte aligned) written with streaming stores, which do not wait for
// another core to give up its copy (the line leaves this core's caches too), and the fence
// that orders them before what follows; plain copies where there are none.
inline void stream_line(double* dst, const double* src) {
#if defined(__x86_64__)
  for (int c = 0; c < 8; c += 2) _mm_stream_pd(dst + c, _mm_load_pd(src + c));
#else
  std::memcpy(dst, src, 8 * sizeof(double));
#endif
}
inline void stream_fence() {
#if defined(__x86_64__)
  _mm_sfence();
#endif
}
// The update of disks [0, n) of the given arrays (central differences, the implicit
// dashpot block or the explicit update, the periodic cell's affine map and wrap), clearing
// the force accumulators; returns the largest squared displacement since the last
// rebuild. A free function with restrict-qualified parameters and branch-free selects, so
// that GCC vectorises it (2 disks per SSE2 register; -fopt-info-vec-optimized reports it).
// Down: the disks from n - 1 to 0 (sessions 13-14: on 2 threads each thread integrates its
// home range from the top down, ThreadTeam::claim_phase; each disk gets the same operations,
// and max is exact).
template <bool Implicit, bool Periodic, bool Down>
[[gnu::always_inline]] inline double integrate_kernel(std::size_t n, double* __restrict VX, double* __restrict VY, double* __restrict W,
                        double* __restrict X, double* __restrict Y, double* __restrict FX, double* __restrict FY,
                        double* __restrict TQ, double* __restrict PXX, double* __restrict PYY, double* __restrict PXY,
                        double* __restrict PR, double* __restrict UX, double* __restrict UY,
                        const double* __restrict MASS, const double* __restrict INER, const double* __restrict MINV,
                        const double* __restrict IINV, double dt, double gx, double gy, double tq_on, double xc,
                        double yc, double sx, double sy, double xlo, double xhi, double ylo, double yhi, double lx,
                        double ly) {
  double dmax2 = 0;
  // omp simd: GCC does not vectorise the max reduction by itself (it keeps the scalar
  // loop, "unsupported use in stmt"); max is exact, so the result is unchanged
#pragma omp simd reduction(max : dmax2)
  for (std::size_t r = 0; r < n; ++r) {
    const std::size_t i = Down ? n - 1 - r : r;
    const double fx = FX[i] + MASS[i] * gx, fy = FY[i] + MASS[i] * gy, tq = TQ[i] * tq_on;
    if constexpr (Implicit) {
      // (m I + dt P) dv = dt F, P the 2x2 dashpot matrix of the disk's contacts
      const double a11 = MASS[i] + dt * PXX[i], a22 = MASS[i] + dt * PYY[i], a12 = dt * PXY[i];
      const double inv_det = dt / (a11 * a22 - a12 * a12);
      VX[i] += inv_det * (a22 * fx - a12 * fy);
      VY[i] += inv_det * (a11 * fy - a12 * fx);
      W[i] += dt / (INER[i] + dt * PR[i]) * tq;
      PXX[i] = 0; PYY[i] = 0; PXY[i] = 0; PR[i] = 0;
    } else {
      VX[i] += dt * MINV[i] * fx;
      VY[i] += dt * MINV[i] * fy;
      W[i] += dt * IINV[i] * tq;
    }
    const double ddx = dt * VX[i], ddy = dt * VY[i];
    if constexpr (Periodic) {
      // move, then the affine map of the deforming cell and the wrap into the new cell
      double xi = xc + (X[i] + ddx - xc) * sx, yi = yc + (Y[i] + ddy - yc) * sy;
      xi = xi < xlo ? xi + lx : (xi >= xhi ? xi - lx : xi);
      yi = yi < ylo ? yi + ly : (yi >= yhi ? yi - ly : yi);
      X[i] = xi;
      Y[i] = yi;
    } else {
      X[i] += ddx;
      Y[i] += ddy;
    }
    const double ux = UX[i] + ddx, uy = UY[i] + ddy;
    UX[i] = ux;
    UY[i] = uy;
    FX[i] = 0; FY[i] = 0; TQ[i] = 0;
    const double d2 = ux * ux + uy * uy;
    dmax2 = d2 > dmax2 ? d2 : dmax2;
  }
  return dmax2;
}
}  // namespace

template <bool Implicit, bool Pending, bool Periodic>
double Simulation::integrate_range_generic(std::size_t begin, std::size_t end, std::size_t share, const CellMap& cm, bool down,
                                           const LineVector<std::int32_t>* streamed, int part) {
  return integrate_range<Implicit, Pending, Periodic>(begin, end, share, cm, down, streamed, part);
}
template <bool Implicit, bool Pending, bool Periodic>
MICROPLAST_DEM_TARGET_V3 double Simulation::integrate_range_v3(std::size_t begin, std::size_t end, std::size_t share,
                                                               const CellMap& cm, bool down,
                                                               const LineVector<std::int32_t>* streamed, int part) {
  return integrate_range<Implicit, Pending, Periodic>(begin, end, share, cm, down, streamed, part);
}
template <bool Implicit, bool Pending, bool Periodic>
MICROPLAST_DEM_TARGET_V4 double Simulation::integrate_range_v4(std::size_t begin, std::size_t end, std::size_t share,
                                                               const CellMap& cm, bool down,
                                                               const LineVector<std::int32_t>* streamed, int part) {
  return integrate_range<Implicit, Pending, Periodic>(begin, end, share, cm, down, streamed, part);
}
template <bool Implicit, bool Pending, bool Periodic>
double Simulation::integrate_range_isa(std::size_t begin, std::size_t end, std::size_t share, const CellMap& cm, bool down,
                                       const LineVector<std::int32_t>* streamed, int part) {
  switch (isa_) {
#if MICROPLAST_DEM_ISA_DISPATCH
    case KernelIsa::x86_64_v4: return integrate_range_v4<Implicit, Pending, Periodic>(begin, end, share, cm, down, streamed, part);
    case KernelIsa::x86_64_v3: return integrate_range_v3<Implicit, Pending, Periodic>(begin, end, share, cm, down, streamed, part);
#endif
    default: return integrate_range_generic<Implicit, Pending, Periodic>(begin, end, share, cm, down, streamed, part);
  }
}

template <bool Implicit, bool Pending, bool Periodic>
[[gnu::always_inline]] inline double Simulation::integrate_range(std::size_t begin, std::size_t end, std::size_t share,
                                                                 const CellMap& cm, bool down,
                                                                 const LineVector<std::int32_t>* streamed, int part) {
  // One flat loop per variant (no per-particle branches, no calls): adds the other
  // threads' partial sums (Pending), solves the implicit dashpot block or the explicit
  // update, moves the disk, clears the accumulators; returns the largest squared
  // displacement since the last rebuild.
  const std::size_t n = x_.size();
  const double dt = dt_;
  double* __restrict VX = vx_.data();
  double* __restrict VY = vy_.data();
  double* __restrict W = w_.data();
  double* __restrict X = x_.data();
  double* __restrict Y = y_.data();
  double* __restrict FX = fx_.data();
  double* __restrict FY = fy_.data();
  double* __restrict TQ = tq_.data();
  const std::size_t N = force_stride_;  // sections of pd_ (disks, then the buffer slots)
  double* __restrict PXX = pd_.data();
  double* __restrict PYY = pd_.data() + N;
  double* __restrict PXY = pd_.data() + 2 * N;
  double* __restrict PR = pr_.data();
  double* __restrict UX = ux_.data();
  double* __restrict UY = uy_.data();
  const double* __restrict MASS = mass_.data();
  const double* __restrict INER = inertia_.data();
  const double* __restrict MINV = m_inv_.data();
  const double* __restrict IINV = i_inv_.data();
  const double gx = gx_, gy = gy_;
  const double tq_on = rotation_locked_ ? 0.0 : 1.0;
  // this share's disks' force entries: fb + (i - begin) (they lie on one side of the force gap)
  const std::size_t fb = force_index(begin), fsh = fb - begin;
  if constexpr (Pending) {
    // the other shares' contributions to these disks (share `share`): the slots of their
    // buffers whose disks are in it (fill_scratch_ranges), source share ascending, as
    // reduce_scratch()
    for (std::size_t z = incoming_off_[share]; z < incoming_off_[share + 1]; ++z) {
      const IncomingRun& run = incoming_[z];
      const std::size_t b = n + buffer_off_[run.source];  // slot c of share run.source: entry b + c
      const std::int32_t* __restrict disk = slot_disk_.data() + slot_off_[run.source];
      for (std::size_t c = run.begin; c < run.end; ++c) {
        const std::size_t i = static_cast<std::size_t>(disk[c]) + fsh;
        FX[i] += FX[b + c]; FY[i] += FY[b + c]; TQ[i] += TQ[b + c];
        if constexpr (Implicit) {
          PXX[i] += PXX[b + c]; PYY[i] += PYY[b + c]; PXY[i] += PXY[b + c]; PR[i] += PR[b + c];
        }
        // (read only: the force pass that fills the slots clears them first, force_share)
      }
    }
  }
  // (calls, or lambdas always inlined into this function: GCC does not give a lambda's body the
  // ISA copy's target attribute, so the kernel inlined there could be compiled for the generic
  // level)
  if (down) return integrate_kernel<Implicit, Periodic, true>(end - begin, VX + begin, VY + begin, W + begin, X + begin, Y + begin,
                                              FX + fb, FY + fb, TQ + fb, PXX + fb, PYY + fb, PXY + fb,
                                              PR + fb, UX + begin, UY + begin, MASS + begin, INER + begin,
                                              MINV + begin, IINV + begin, dt, gx, gy, tq_on, cm.xc, cm.yc, cm.sx, cm.sy,
                                              cm.xlo, cm.xhi, cm.ylo, cm.yhi, cm.lx, cm.ly);
  // Ascending: the disks in place, except the lines in `streamed` (session 20, two-range step:
  // the lines the other range's force pass read, its border partners), which are integrated
  // in a copy on the stack and written back with streaming stores. A plain store to a line the
  // other core holds waits for that core to give its copy up, and 200 such waits hardly
  // overlap: 9-25 ns per line in the VM's "far" vCPU placement against 4.4-8.2 streamed (in the
  // "near" one 3.0-3.4 against 4.0-4.6; docs/dem_studies/speed_s20/line_transfer.cpp,
  // docs/dem_speed.md "Session 20"). Without `streamed`: one run, [begin, end).
  // `part` (session 22, the step that integrates ahead, step_two_range): kIntegrateInterior
  // integrates only the disks outside the streamed lines (while the other range's force pass
  // may still read those lines), kIntegrateBorder only the lines (once it has read them; a
  // line not whole in [begin, end) in place). Each disk gets the same operations of the same
  // kernel in any of these runs, so the numbers do not change.
  double dmax2 = 0;
  std::size_t at = begin, streamed_lines = 0;
  // (always_inline: the kernel must be compiled inside this ISA copy, see above)
  auto in_place = [&](std::size_t a, std::size_t e) __attribute__((always_inline)) {  // the disks [a, e)
    const std::size_t f = a + fsh;
    const double d = integrate_kernel<Implicit, Periodic, false>(
        e - a, VX + a, VY + a, W + a, X + a, Y + a, FX + f, FY + f, TQ + f, PXX + f, PYY + f, PXY + f, PR + f,
        UX + a, UY + a, MASS + a, INER + a, MINV + a, IINV + a, dt, gx, gy, tq_on, cm.xc, cm.yc, cm.sx, cm.sy,
        cm.xlo, cm.xhi, cm.ylo, cm.yhi, cm.lx, cm.ly);
    dmax2 = d > dmax2 ? d : dmax2;
  };
  auto streamed_line = [&](std::size_t a) __attribute__((always_inline)) {
    // the line [a, a + 8): x, y, vx, vy, w in the copy (the accumulators and the rest in place)
    alignas(64) double line[5][8];
    double* const state[5] = {X + a, Y + a, VX + a, VY + a, W + a};
    for (int c = 0; c < 5; ++c) std::memcpy(line[c], state[c], sizeof line[c]);
    const std::size_t f = a + fsh;
    const double d = integrate_kernel<Implicit, Periodic, false>(
        8, line[2], line[3], line[4], line[0], line[1], FX + f, FY + f, TQ + f, PXX + f, PYY + f, PXY + f, PR + f,
        UX + a, UY + a, MASS + a, INER + a, MINV + a, IINV + a, dt, gx, gy, tq_on, cm.xc, cm.yc, cm.sx, cm.sy, cm.xlo,
        cm.xhi, cm.ylo, cm.yhi, cm.lx, cm.ly);
    dmax2 = d > dmax2 ? d : dmax2;
    for (int c = 0; c < 5; ++c) stream_line(state[c], line[c]);
    ++streamed_lines;
  };
  const std::size_t nl = streamed != nullptr ? streamed->size() : 0;
  for (std::size_t z = 0; z <= nl; ++z) {
    std::size_t a = end, e = end;  // (z == nl: the run after the last line)
    if (z < nl) {
      a = static_cast<std::size_t>((*streamed)[z]) * 8;
      if (a < at || a >= end) continue;
      e = std::min(a + 8, end);
      if (part == kIntegrateAll && e - a < 8) continue;  // (a line not whole in the range: in the run)
    }
    if (part != kIntegrateBorder && a > at) in_place(at, a);
    if (z == nl) break;
    if (part != kIntegrateInterior) {
      if (e - a == 8) streamed_line(a);
      else in_place(a, e);
    }
    at = e;
  }
  if (streamed != nullptr && part != kIntegrateInterior) {
    // (streaming stores are weakly ordered, also against the release store with which the team
    // ends the phase: the fence makes them visible before it, so the other range's force pass,
    // which starts after it, reads the new values)
    if (streamed_lines > 0) stream_fence();
    two_streamed_[begin < two_border_ ? 0 : 1].v = static_cast<std::int64_t>(streamed_lines);
  }
  return dmax2;
}

Simulation::CellMap Simulation::integrate_plan() const {
  // the box after this step: walls move symmetrically, a periodic cell deforms affinely
  const double dt = dt_;
  const double lx1 = box_.lx() + lx_dot_ * dt, ly1 = box_.ly() + ly_dot_ * dt;
  const double xc = 0.5 * (box_.xlo + box_.xhi), yc = 0.5 * (box_.ylo + box_.yhi);
  return CellMap{xc, yc, lx1 / box_.lx(), ly1 / box_.ly(), xc - 0.5 * lx1, xc + 0.5 * lx1, yc - 0.5 * ly1,
                 yc + 0.5 * ly1, lx1, ly1};
}

double Simulation::integrate_share(std::size_t q, const CellMap& cm, bool down) {
  // the disks of share q (the force pass's split; one share: all disks): the thread that
  // computed its forces reads them cache-locally and adds the few the other shares left
  // in their buffers
  const bool implicit = material_.scheme == DampingScheme::implicit;
  const bool pending = scratch_pending_ && shares_ > 1;
  const bool per = boundary_ == Boundary::periodic;
  if (two_range_) {  // (the two ranges lie on the two sides of the force gap)
    const std::size_t mb = two_border_, n = x_.size();
    auto both = [&](auto impl, auto periodic) {
      constexpr bool I = decltype(impl)::value, P = decltype(periodic)::value;
      return std::max(integrate_range_isa<I, false, P>(0, mb, 0, cm, down), integrate_range_isa<I, false, P>(mb, n, 0, cm, down));
    };
    using T = std::true_type;
    using F = std::false_type;
    if (per) return implicit ? both(T{}, T{}) : both(F{}, T{});
    return implicit ? both(T{}, F{}) : both(F{}, F{});
  }
  const std::size_t b = shares_ == 1 ? 0 : split_[q], e = shares_ == 1 ? x_.size() : split_[q + 1];
  if (per) {
    if (implicit) return pending ? integrate_range_isa<true, true, true>(b, e, q, cm, down) : integrate_range_isa<true, false, true>(b, e, q, cm, down);
    return pending ? integrate_range_isa<false, true, true>(b, e, q, cm, down) : integrate_range_isa<false, false, true>(b, e, q, cm, down);
  }
  if (implicit) return pending ? integrate_range_isa<true, true, false>(b, e, q, cm, down) : integrate_range_isa<true, false, false>(b, e, q, cm, down);
  return pending ? integrate_range_isa<false, true, false>(b, e, q, cm, down) : integrate_range_isa<false, false, false>(b, e, q, cm, down);
}

double Simulation::integrate_owned(int t, const CellMap& cm) {
  // the shares thread t computed in the last force pass (share_owner_): the integration is
  // split as the force pass was, so the faster core integrates more disks too, without a
  // claim; the largest squared displacement of its disks
  double d2 = 0;
  for (std::size_t q = 0; q < static_cast<std::size_t>(shares_); ++q)
    if (share_owner_[q] == t) d2 = std::max(d2, integrate_share(q, cm));
  return d2;
}

void Simulation::size_thread_maxima() {
  // every thread writes its own entry before any is read (session 8: no longer cleared by
  // the calling thread each step, which moved the other thread's line to it and back)
  if (dmax_part_.size() != static_cast<std::size_t>(threads_))
    dmax_part_.assign(static_cast<std::size_t>(threads_), ThreadDouble{});
}

void Simulation::integrate_finish(const CellMap& cm, double dmax2) {
  const double dt = dt_;
  scratch_pending_ = false;
  max_disp2_ = dmax2;
  if (boundary_ == Boundary::periodic) {
    box_.xlo = cm.xlo; box_.xhi = cm.xhi;
    box_.ylo = cm.ylo; box_.yhi = cm.yhi;
  } else {
    box_.xlo -= 0.5 * lx_dot_ * dt; box_.xhi += 0.5 * lx_dot_ * dt;
    box_.ylo -= 0.5 * ly_dot_ * dt; box_.yhi += 0.5 * ly_dot_ * dt;
  }
}

void Simulation::integrate() {
  // The integration of the 1-thread step (step(); more threads integrate inside
  // step_one_region or, profiling, step_shares_scheduled): the shares in order.
  const CellMap cm = integrate_plan();
  double dmax2 = 0;
  for (std::size_t q = 0; q < static_cast<std::size_t>(shares_); ++q) dmax2 = std::max(dmax2, integrate_share(q, cm));
  integrate_finish(cm, dmax2);
}

std::chrono::steady_clock::time_point Simulation::profile_step_begin() {
  // a profiled team step (step_one_region, step_two_range): the per-thread rows, the start
  const std::size_t T = static_cast<std::size_t>(threads_);
  phase_times_.thread_integrate.resize(T, 0.0);
  phase_times_.thread_forces.resize(T, 0.0);
  phase_times_.thread_wait.resize(T, 0.0);
  prof_thread_.assign(T, ProfileSeconds{});
  return std::chrono::steady_clock::now();
}

void Simulation::profile_step_end(ThreadTeam& tm, std::chrono::steady_clock::time_point t_region) {
  // the region's time and each thread's waits and busy times of the step
  phase_times_.region += std::chrono::duration<double>(std::chrono::steady_clock::now() - t_region).count();
  for (std::size_t t = 0; t < static_cast<std::size_t>(threads_); ++t) {
    phase_times_.thread_wait[t] += tm.take_wait(static_cast<int>(t));
    phase_times_.thread_integrate[t] += prof_thread_[t].integrate;
    phase_times_.thread_forces[t] += prof_thread_[t].forces;
  }
}

template <bool Diag, bool Implicit>
void Simulation::step_one_region() {
  // One step on threads_ > 1 threads, as one step of the thread team (persistent workers
  // released through a flag: no fork and join of a parallel region per step, which cost
  // about 1.2 ns per particle-step of the 5651-disk benchmark, docs/dem_speed.md). Session
  // 10: the step is 2 S tasks taken by whichever thread is there (ThreadTeam::run_step):
  // the integration of every share (claimed from the same home ranges as the force shares,
  // so a share is mostly integrated where its forces were computed; on 2 threads each range
  // from the top down, the force passes from the bottom up, ThreadTeam::claim_phase) | the transition, run by the thread that integrated last: the rebuild
  // decision from the shares' maxima and, when due, the rebuild | the force passes of the
  // shares (force_share; walls mode: and the wall forces of their disks) | then the serial
  // end here (sums of the shares' measures in share order). Until session 9 both threads
  // met at a barrier after their integration and the step waited for each of them, so a
  // thread descheduled by another process on the machine stalled every step (the 2-thread
  // step ran at 42-72 ns beside a busy process, slower than 1 thread); now a thread that has
  // not arrived leaves its tasks to the other. The box after the step is known before the
  // integration (integrate_plan), so it is updated before the step and the force pass sees
  // it. The partition into shares is fixed between rebuilds (split_), each share's buffer is
  // its own; which thread runs a task changes no number.
  const CellMap cm = integrate_plan();
  const bool pending = scratch_pending_;
  integrate_finish(cm, 0.0);  // box of the new step; max_disp2_ set below
  scratch_pending_ = pending;  // read by integrate_share; cleared after the integration
  forces_start<Diag>();
  const std::size_t S = static_cast<std::size_t>(shares_);
  if (dmax_share_.size() != S) dmax_share_.assign(S, 0.0);
  // computed before the step: rebuild() changes box0_
  step_cm_ = cm;
  step_margin_ = rebuild_strain_margin();
  step_dmax2_ = 0;
  const std::int64_t rebuilds_before = rebuilds_;
  using clock = std::chrono::steady_clock;
  const bool prof = profiling_;
  const clock::time_point t_region = prof ? profile_step_begin() : clock::time_point{};
  if (prof) {
    // (per thread, one heap block each, written only by that thread; the per-share times
    // are taken per share inside step_task)
    auto size_rows = [&](auto& rows) {
      rows.resize(static_cast<std::size_t>(threads_));
      for (auto& r : rows) r.resize(S, 0);
    };
    size_rows(phase_times_.share_integrate);
    size_rows(phase_times_.share_forces);
    size_rows(phase_times_.share_integrate_runs);
    size_rows(phase_times_.share_force_runs);
  }
  ThreadTeam& tm = team();
  ThreadTeam::StepFn fn = +[](void* sim, int t, int kind, int first, int count) {
    return static_cast<Simulation*>(sim)->step_task<Diag, Implicit>(t, kind, first, count);
  };
  int split = 0;  // thread 0's shares of the last force pass (2 threads: [0, split), ThreadTeam::run_step)
  for (const int o : share_owner_) split += o == 0 ? 1 : 0;
  // (fixed assignments need every thread to have shares, S >= T; else the claims)
  const bool fixed = assignment_ != ShareAssignment::claimed && shares_ >= threads_;
  tm.run_step(fn, this, shares_, split, ThreadTeam::StepFlags{fixed, prof});
  if (prof) profile_step_end(tm, t_region);
  if (rebuilds_ == rebuilds_before) max_disp2_ = step_dmax2_;  // (a rebuild set it to 0)
  forces_finish<Diag, Implicit>();  // sets scratch_pending_ for the next integration
}

template <bool Diag, bool Implicit>
int Simulation::step_task(int t, int kind, int first, int count) {
  // One task of step_one_region on thread t (ThreadTeam::run_step; called only while the
  // step cannot end without it): shares [first, first + count) of a phase, the transition,
  // or (fixed share assignments, diagnostics) all of thread t's shares of a phase - then it
  // returns how many.
  using clock = std::chrono::steady_clock;
  const bool prof = profiling_;
  const std::size_t ut = static_cast<std::size_t>(t);
  const clock::time_point t0 = prof ? clock::now() : clock::time_point{};
  int done = count;
  const int S = shares_;
  // profiling: the time of each share of the task, on thread t's own row
  auto share_done = [&](std::size_t q, bool forces, clock::time_point since) {
    const double sec = std::chrono::duration<double>(clock::now() - since).count();
    (forces ? phase_times_.share_forces : phase_times_.share_integrate)[ut][q] += sec;
    ++(forces ? phase_times_.share_force_runs : phase_times_.share_integrate_runs)[ut][q];
  };
  switch (kind) {
    case ThreadTeam::kIntegrate:
    case ThreadTeam::kIntegrateDown:
      for (int q = first; q < first + count; ++q) {
        const std::size_t uq = static_cast<std::size_t>(q);
        const clock::time_point a = prof ? clock::now() : clock::time_point{};
        dmax_share_[uq] = integrate_share(uq, step_cm_, kind == ThreadTeam::kIntegrateDown);
        if (prof) share_done(uq, false, a);
      }
      break;
    case ThreadTeam::kIntegrateFixed:
      // (by the fixed pattern, like the force pass below - not by share_owner_, which the other
      // threads' force passes may already be writing when this thread has nothing to integrate)
      done = 0;
      for (int q = 0; q < S; ++q)
        if (fixed_share_owner(q) == t) {
          const std::size_t uq = static_cast<std::size_t>(q);
          dmax_share_[uq] = integrate_share(uq, step_cm_);
          ++done;
        }
      break;
    case ThreadTeam::kTransition: {
      // every share is integrated: the same decision as maybe_rebuild() (max is exact: the
      // same whoever integrated what)
      double d2 = 0;
      for (const double d : dmax_share_) d2 = std::max(d2, d);
      step_dmax2_ = d2;
      if (2 * std::sqrt(d2) + step_margin_ > skin_) {
        scratch_pending_ = false;  // the integration added the buffers
        max_disp2_ = d2;
        rebuild();
        if (prof) phase_times_.rebuild += std::chrono::duration<double>(clock::now() - t0).count();
      }
      return 0;
    }
    case ThreadTeam::kForces:
      for (int q = first; q < first + count; ++q) {
        const std::size_t uq = static_cast<std::size_t>(q);
        const clock::time_point a = prof ? clock::now() : clock::time_point{};
        force_share<Diag, Implicit>(uq, t);
        if (prof) share_done(uq, true, a);
        count_share_run(t, uq);
      }
      break;
    case ThreadTeam::kForcesFixed:
      done = 0;
      for (int q = 0; q < S; ++q)
        if (fixed_share_owner(q) == t) {
          force_share<Diag, Implicit>(static_cast<std::size_t>(q), t);
          count_share_run(t, static_cast<std::size_t>(q));
          ++done;
        }
      break;
    default: break;
  }
  if (prof) {  // (on thread t's own line: the chunks of both threads would share the vectors' line)
    const double sec = std::chrono::duration<double>(clock::now() - t0).count();
    ProfileSeconds& p = prof_thread_[ut];
    (kind == ThreadTeam::kForces || kind == ThreadTeam::kForcesFixed ? p.forces : p.integrate) += sec;
  }
  return done;
}

template <bool Diag, bool Implicit>
void Simulation::step_shares_scheduled() {
  // Profiling only (ShareSchedule alternating / one_thread): the work of step_one_region(),
  // thread by thread. Same partition, buffers and order of additions, so the same results.
  const CellMap cm = integrate_plan();
  const bool pending = scratch_pending_;
  integrate_finish(cm, 0.0);
  scratch_pending_ = pending;
  size_thread_maxima();
  forces_start<Diag>();
  const double margin = rebuild_strain_margin(), skin = skin_;
  const std::int64_t rebuilds_before = rebuilds_;
  using clock = std::chrono::steady_clock;
  const std::size_t T = static_cast<std::size_t>(threads_);
  phase_times_.thread_integrate.resize(T, 0.0);
  phase_times_.thread_forces.resize(T, 0.0);
  phase_times_.thread_wait.resize(T, 0.0);
  auto seconds = [](clock::time_point a) { return std::chrono::duration<double>(clock::now() - a).count(); };
  auto decide = [&] {  // as in step_one_region (called by one thread)
    double d2 = 0;
    for (const ThreadDouble& d : dmax_part_) d2 = std::max(d2, d.v);
    if (2 * std::sqrt(d2) + margin > skin) {
      const clock::time_point tr = clock::now();
      scratch_pending_ = false;
      max_disp2_ = d2;
      rebuild();
      phase_times_.rebuild += seconds(tr);
    }
    return d2;
  };
  double dmax2 = 0;
  // the force shares of thread t here: the static blocks q * T / S == t (any assignment
  // gives the same numbers)
  const std::size_t S = static_cast<std::size_t>(shares_);
  auto static_forces = [&](std::size_t t) {
    for (std::size_t q = 0; q < S; ++q)
      if (q * T / S == t) {
        force_share<Diag, Implicit>(q, static_cast<int>(t));
        count_share_run(static_cast<int>(t), q);
      }
  };
  const clock::time_point t_region = clock::now();
  if (schedule_ == ShareSchedule::one_thread) {
    for (std::size_t t = 0; t < T; ++t) {
      const clock::time_point t0 = clock::now();
      dmax_part_[t].v = integrate_owned(static_cast<int>(t), cm);
      phase_times_.thread_integrate[t] += seconds(t0);
    }
    dmax2 = decide();
    for (std::size_t t = 0; t < T; ++t) {
      const clock::time_point t0 = clock::now();
      static_forces(t);
      phase_times_.thread_forces[t] += seconds(t0);
    }
  } else {
    ThreadTeam& tm = team();
    auto run = [&](int t) {
      const std::size_t ut = static_cast<std::size_t>(t);
      for (int s = 0; s < threads_; ++s) {
        if (s == t) {
          const clock::time_point t0 = clock::now();
          dmax_part_[ut].v = integrate_owned(t, cm);
          phase_times_.thread_integrate[ut] += seconds(t0);
        }
        tm.barrier();
      }
      if (t == 0) dmax2 = decide();
      tm.barrier();
      for (int s = 0; s < threads_; ++s) {
        if (s == t) {
          const clock::time_point t0 = clock::now();
          static_forces(ut);
          phase_times_.thread_forces[ut] += seconds(t0);
        }
        tm.barrier();
      }
    };
    tm.run(run);
  }
  phase_times_.region += seconds(t_region);
  if (rebuilds_ == rebuilds_before) max_disp2_ = dmax2;
  forces_finish<Diag, Implicit>();
}

template <bool Diag, bool Implicit>
void Simulation::step_two_range(bool ahead) {
  // One step of the two-range partition on 2 threads (fill_two_range), as the thread
  // team's step of two tasks per phase (ThreadTeam::run_step: task q = range q; thread 0
  // takes range 0 and thread 1 range 1, and a thread that has not arrived leaves its range
  // to the other): the integration of each range's disks | the transition (the rebuild
  // decision from both ranges' maxima, the rebuild) | each range's force pass. A range's
  // forces are complete when its own pass ends (no partial sums of the other range to add),
  // so the next integration needs no reduction; the serial end here adds the two ranges'
  // sums (forces_finish). Which thread runs a range changes no number.
  // Session 22, `ahead` (the caller's next call is a step, no diagnostics, walls): each range
  // integrates its disks for the next step right after its force pass - between walls the
  // integration does not depend on the box, which the rates set before the next step move -
  // its border disks once the other range's pass has read them (ThreadTeam::claim_ahead).
  // The step ends with the force passes: thread 1's integration runs while thread 0 adds the
  // sums and the caller sets the rates. The next step then waits for it, takes the rebuild
  // decision here, on thread 0, and starts with the force passes: the threads meet once per
  // step instead of twice, and thread 1 does not wait through the serial end. Every number
  // is unchanged.
  const bool pre = ahead_.on;  // this step's integration was done at the end of the last one
  const CellMap cm = integrate_plan();
  integrate_finish(cm, 0.0);  // box of the new step; max_disp2_ set below
  forces_start<Diag>();
  ThreadTeam& tm = team();
  // (before anything below touches what the integration reads or writes, step_cm_ included:
  // thread 1 may still be at it)
  if (pre) tm.await_ahead();
  step_cm_ = cm;  // (computed before the step: rebuild() changes box0_)
  step_margin_ = rebuild_strain_margin();
  step_dmax2_ = 0;
  if (two_balance_ && two_steps_ >= kTwoRangeBalanceSteps) rebalance_two_range();
  ++two_steps_;
  const std::int64_t rebuilds_before = rebuilds_;
  const bool prof = profiling_;
  using clock = std::chrono::steady_clock;
  const clock::time_point t_region = prof ? profile_step_begin() : clock::time_point{};
  if (pre) {
    two_range_transition();  // (the step's transition before the team's step)
    ++ahead_steps_;
  }
  ThreadTeam::StepFn fn = +[](void* sim, int t, int kind, int first, int count) {
    return static_cast<Simulation*>(sim)->two_range_task<Diag, Implicit>(t, kind, first, count);
  };
  tm.run_step(fn, this, 2, 1, ThreadTeam::StepFlags{false, prof, pre, ahead});
  ahead_.on = ahead;
  if (prof) profile_step_end(tm, t_region);
  if (rebuilds_ == rebuilds_before) max_disp2_ = step_dmax2_;  // (a rebuild set it to 0)
  forces_finish<Diag, Implicit>();
}

void Simulation::two_range_transition() {
  // both ranges integrated: the decision of maybe_rebuild() from the two maxima (max is exact;
  // the team's kTransition, or step_two_range after an integration ahead)
  const double d2 = std::max(two_dmax_[0].v, two_dmax_[1].v);
  step_dmax2_ = d2;
  if (2 * std::sqrt(d2) + step_margin_ > skin_) {
    max_disp2_ = d2;
    using clock = std::chrono::steady_clock;
    const clock::time_point t0 = profiling_ ? clock::now() : clock::time_point{};
    rebuild();
    if (profiling_) phase_times_.rebuild += std::chrono::duration<double>(clock::now() - t0).count();
  }
}

template <bool Diag, bool Implicit>
int Simulation::two_range_task(int t, int kind, int first, int count) {
  // One task of step_two_range on thread t (ThreadTeam::run_step): ranges [first, first +
  // count) of a phase, or the transition. The busy time of each range feeds the balance
  // (rebalance_two_range), the thread's time the profile.
  using clock = std::chrono::steady_clock;
  const bool timed = two_balance_ || profiling_;
  const clock::time_point t0 = timed ? clock::now() : clock::time_point{};
  const bool per = boundary_ == Boundary::periodic;
  switch (kind) {
    case ThreadTeam::kIntegrate:
    case ThreadTeam::kIntegrateDown:
      for (int q = first; q < first + count; ++q) {
        const std::size_t uq = static_cast<std::size_t>(q);
        const auto [lo, hi] = two_range_rows(uq);
        // Session 19: ascending, not from the top down as the share step (whose reason - two
        // threads never on neighbouring shares - a range does not have): a range's integration
        // took 0.98-1.16 against 1.19-1.31 ns per particle-step (bench packing, 3 pairs). The
        // range's own lines that the other range read in the last force pass (its border disks:
        // two_foreign_ of the other) are written with streaming stores (session 20; session 19
        // asked for them in the exclusive state first, PREFETCHW: 0.98 of the step time, the
        // streaming stores 0.98 of that, docs/dem_speed.md).
        const LineVector<std::int32_t>* streamed = &two_foreign_[1 - uq];
        two_dmax_[uq].v = per ? integrate_range_isa<Implicit, false, true>(lo, hi, 0, step_cm_, false, streamed)
                              : integrate_range_isa<Implicit, false, false>(lo, hi, 0, step_cm_, false, streamed);
      }
      break;
    case ThreadTeam::kTransition:
      two_range_transition();
      return 0;
    case ThreadTeam::kForces:
      for (int q = first; q < first + count; ++q) two_range_forces<Diag, Implicit>(static_cast<std::size_t>(q), t);
      break;
    case ThreadTeam::kForcesHead:
      two_range_forces<Diag, Implicit>(static_cast<std::size_t>(first), t);
      break;
    case ThreadTeam::kIntegrateInterior:
    case ThreadTeam::kIntegrateTail: {
      // (step_two_range, ahead: never periodic, never a diagnostic step) range q's disks the
      // other range does not read | those it reads (claim_ahead)
      const std::size_t uq = static_cast<std::size_t>(first);
      const auto [lo, hi] = two_range_rows(uq);
      const bool tail = kind == ThreadTeam::kIntegrateTail;
      const double d = integrate_range_isa<Implicit, false, false>(lo, hi, 0, step_cm_, false, &two_foreign_[1 - uq],
                                                                   tail ? kIntegrateBorder : kIntegrateInterior);
      two_dmax_[uq].v = tail ? std::max(two_dmax_[uq].v, d) : d;
      break;
    }
    default: break;
  }
  if (timed) {
    const double sec = std::chrono::duration<double>(clock::now() - t0).count();
    // (one task is one range: count 1; the busy time of range `first`, whoever ran it)
    if (two_balance_ && count == 1) two_busy_[static_cast<std::size_t>(first)].v += sec;
    if (profiling_) {
      ProfileSeconds& p = prof_thread_[static_cast<std::size_t>(t)];
      (kind == ThreadTeam::kForces || kind == ThreadTeam::kForcesHead ? p.forces : p.integrate) += sec;
    }
  }
  return count;
}

void Simulation::step(std::int64_t nsteps, bool diagnose, NextCall next) {
  const bool implicit = material_.scheme == DampingScheme::implicit;
  using clock = std::chrono::steady_clock;
  // (integrated ahead only by the 2-thread two-range step, which every later step takes until
  // init() or load())
  if (ahead_.on && !(two_range_ && threads_ == 2)) throw std::logic_error("Simulation::step: integrated ahead off the two-range step");
  // A periodic cell with the implicit dashpots: each step's momentum is restored (below). The
  // implicit block solves each disk's dashpots with its own new velocity and its partners' old
  // ones, (m_i I + dt P_i) dv_i = dt F_i, so the pair's damping impulses are not equal and
  // opposite and the cell's momentum changes by -dt sum_i P_i dv_i per step: nothing (no wall)
  // takes it up, and it random-walked into a drift of the whole cell (200 disks, the demo preset
  // periodic: mean velocity (0.180, 0.159) m/s after 4M steps, spread 0.001 m/s; until session
  // 31). Pairwise forces conserve it, so the change that is not dt M g (gravity) is removed from
  // every disk's velocity. Between walls (the walls take up momentum) and with the explicit
  // scheme (conservative to rounding) nothing changes. The momentum at the start of a step is
  // summed here for the first step of the call and, for the others, in the previous step's
  // correction pass over the same velocities in the same order (session 32; until then a pass of
  // its own at the start of every step): the same sums to the last bit.
  const bool restore_momentum = implicit && boundary_ == Boundary::periodic;
  double px0 = 0, py0 = 0;
  if (restore_momentum)
    for (std::size_t k = 0; k < x_.size(); ++k) {
      px0 += mass_[k] * vx_[k];
      py0 += mass_[k] * vy_[k];
    }
  for (std::int64_t s = 0; s < nsteps; ++s) {
    const bool diag = diagnose && s == nsteps - 1;
    // the next step's integration at the end of this one (step_two_range): not on a diagnostic
    // step (forces_finish reads the forces and velocities of the step), not in a periodic cell
    // (its integration maps the disks with the next step's box rates)
    const bool ahead = ahead_enabled_ && !diag && boundary_ == Boundary::walls && (s + 1 < nsteps || next == NextCall::step);
    auto forces = [&] {
      if (implicit) {
        if (diag) compute_forces<true, true>(); else compute_forces<false, true>();
      } else {
        if (diag) compute_forces<true, false>(); else compute_forces<false, false>();
      }
    };
    if (two_range_ && threads_ == 2) {
      if (implicit) {
        if (diag) step_two_range<true, true>(false); else step_two_range<false, true>(ahead);
      } else {
        if (diag) step_two_range<true, false>(false); else step_two_range<false, false>(ahead);
      }
      if (profiling_) ++phase_times_.steps;
    } else if (profiling_ && threads_ > 1) {
      const auto t0 = clock::now();
      const double region_before = phase_times_.region;
      if (schedule_ != ShareSchedule::concurrent) {
        if (implicit) {
          if (diag) step_shares_scheduled<true, true>(); else step_shares_scheduled<false, true>();
        } else {
          if (diag) step_shares_scheduled<true, false>(); else step_shares_scheduled<false, false>();
        }
      } else if (implicit) {
        if (diag) step_one_region<true, true>(); else step_one_region<false, true>();
      } else {
        if (diag) step_one_region<true, false>(); else step_one_region<false, false>();
      }
      phase_times_.serial +=
          std::chrono::duration<double>(clock::now() - t0).count() - (phase_times_.region - region_before);
      ++phase_times_.steps;
    } else if (profiling_) {
      const auto t0 = clock::now();
      integrate();
      const auto t1 = clock::now();
      maybe_rebuild();
      const auto t2 = clock::now();
      forces();
      const auto t3 = clock::now();
      phase_times_.integrate += std::chrono::duration<double>(t1 - t0).count();
      phase_times_.rebuild += std::chrono::duration<double>(t2 - t1).count();
      phase_times_.forces += std::chrono::duration<double>(t3 - t2).count();
      ++phase_times_.steps;
    } else if (threads_ > 1) {
      if (implicit) {
        if (diag) step_one_region<true, true>(); else step_one_region<false, true>();
      } else {
        if (diag) step_one_region<true, false>(); else step_one_region<false, false>();
      }
    } else {
      integrate();
      maybe_rebuild();
      forces();
    }
    if (restore_momentum) {
      const std::size_t n = x_.size();
      double px = 0, py = 0, mt = 0;
      for (std::size_t k = 0; k < n; ++k) {
        px += mass_[k] * vx_[k];
        py += mass_[k] * vy_[k];
        mt += mass_[k];
      }
      const double ux = (px - px0) / mt - dt_ * gx_, uy = (py - py0) / mt - dt_ * gy_;
      px0 = 0;
      py0 = 0;
      for (std::size_t k = 0; k < n; ++k) {
        vx_[k] -= ux;
        vy_[k] -= uy;
        px0 += mass_[k] * vx_[k];  // (the next step's start: nothing changes the velocities in between)
        py0 += mass_[k] * vy_[k];
      }
    }
    ++step_count_;
    time_ += dt_;
    avg_.wall_xx += m_.wall_sigma_xx;
    avg_.wall_yy += m_.wall_sigma_yy;
    avg_.lw_xx += m_.lw_xx;
    avg_.lw_yy += m_.lw_yy;
    avg_.lw_xy += m_.lw_xy;
    ++avg_.samples;
  }
}

Simulation::MeanStress Simulation::mean_stress() const {
  if (avg_.samples == 0) return {m_.wall_sigma_xx, m_.wall_sigma_yy, m_.lw_xx, m_.lw_yy, m_.lw_xy, 0};
  const double inv = 1.0 / static_cast<double>(avg_.samples);
  return {avg_.wall_xx * inv, avg_.wall_yy * inv, avg_.lw_xx * inv, avg_.lw_yy * inv, avg_.lw_xy * inv, avg_.samples};
}

// ---------------------------------------------------------------------------
// output helpers
// ---------------------------------------------------------------------------

std::vector<Simulation::ParticleRow> Simulation::particles() const {
  require_settled("particles");
  std::vector<ParticleRow> out(x_.size());
  for (std::size_t k = 0; k < x_.size(); ++k)
    out[static_cast<std::size_t>(id_[k])] = {x_[k], y_[k], r_[k], vx_[k], vy_[k], w_[k]};
  return out;
}

std::vector<Simulation::ParticleForce> Simulation::particle_forces() const {
  require_settled("particle_forces");
  const_cast<Simulation*>(this)->reduce_scratch();  // same additions integrate() would do
  std::vector<ParticleForce> out(x_.size());
  for (std::size_t k = 0; k < x_.size(); ++k) {
    const std::size_t f = force_index(k);
    out[static_cast<std::size_t>(id_[k])] = {fx_[f], fy_[f], tq_[f]};
  }
  return out;
}

std::vector<Simulation::PairHistory> Simulation::pair_histories() const {
  require_settled("pair_histories");
  std::vector<PairHistory> out;
  for (std::size_t i = 0; i < x_.size(); ++i)
    for (std::int32_t k = row_[i]; k < row_[i + 1]; ++k) {
      const std::size_t kk = static_cast<std::size_t>(k);
      if (!hist_[kk].touching) continue;
      const std::int32_t a = id_[i], b = id_[static_cast<std::size_t>(col_[kk])];
      out.push_back({std::min(a, b), std::max(a, b), hist_[kk]});
    }
  std::sort(out.begin(), out.end(), [](const PairHistory& a, const PairHistory& b) {
    return a.id_i != b.id_i ? a.id_i < b.id_i : a.id_j < b.id_j;
  });
  return out;
}

std::vector<ContactRecord> Simulation::contacts() const {
  require_settled("contacts");
  std::vector<ContactRecord> out;
  const bool per = boundary_ == Boundary::periodic;
  const double lx = box_.lx(), ly = box_.ly();
  for (std::size_t i = 0; i < x_.size(); ++i) {
    for (std::int32_t k = row_[i]; k < row_[i + 1]; ++k) {
      const std::size_t kk = static_cast<std::size_t>(k);
      if (!hist_[kk].touching) continue;
      const std::size_t j = static_cast<std::size_t>(col_[kk]);
      double dx = x_[j] - x_[i], dy = y_[j] - y_[i];
      if (per) {
        dx -= lx * std::nearbyint(dx / lx);
        dy -= ly * std::nearbyint(dy / ly);
      }
      const double d = std::hypot(dx, dy);
      double a = std::atan2(dy, dx) * 180.0 / kPi;
      ContactRecord c{id_[i], id_[j], a, d, pair_fn_[kk], pair_ft_[kk], static_cast<int>(hist_[kk].sliding)};
      // order so that alpha is in [0, 180): swapping i and j turns n and t by 180
      // degrees; the force on the new j is the negated force on the old j (f_t
      // along the new t keeps its sign: -F . -t = F . t).
      if (a < 0 || a >= 180.0) {
        a = a < 0 ? a + 180.0 : a - 180.0;
        if (a >= 180.0) a -= 180.0;
        std::swap(c.id_i, c.id_j);
      }
      c.alpha_deg = a;
      out.push_back(c);
    }
  }
  std::sort(out.begin(), out.end(), [](const ContactRecord& a, const ContactRecord& b) {
    return a.id_i != b.id_i ? a.id_i < b.id_i : a.id_j < b.id_j;
  });
  return out;
}

std::vector<Simulation::Segment> Simulation::contact_segments() const {
  require_settled("contact_segments");
  std::vector<Segment> out;
  const bool per = boundary_ == Boundary::periodic;
  const double lx = box_.lx(), ly = box_.ly();
  for (std::size_t i = 0; i < x_.size(); ++i) {
    for (std::int32_t k = row_[i]; k < row_[i + 1]; ++k) {
      const std::size_t kk = static_cast<std::size_t>(k);
      if (!hist_[kk].touching) continue;
      const std::size_t j = static_cast<std::size_t>(col_[kk]);
      double dx = x_[j] - x_[i], dy = y_[j] - y_[i];
      if (per) {
        dx -= lx * std::nearbyint(dx / lx);
        dy -= ly * std::nearbyint(dy / ly);
      }
      out.push_back({x_[i], y_[i], x_[i] + dx, y_[i] + dy, pair_fn_[kk], pair_ft_[kk]});
    }
    if (boundary_ == Boundary::walls) {
      const double nxw[4] = {1, -1, 0, 0}, nyw[4] = {0, 0, 1, -1};
      for (int w = 0; w < 4; ++w) {
        const std::size_t q = 4 * i + static_cast<std::size_t>(w);
        if (!wall_hist_[q].touching) continue;
        out.push_back({x_[i], y_[i], x_[i] - r_[i] * nxw[w], y_[i] - r_[i] * nyw[w], wall_fn_[q], wall_ft_[q]});
      }
    }
  }
  return out;
}

// ---------------------------------------------------------------------------
// checkpoint (binary, exact)
// ---------------------------------------------------------------------------

namespace {
template <class T>
void put(std::ostream& o, const T& v) { o.write(reinterpret_cast<const char*>(&v), sizeof(T)); }
template <class T>
void get(std::istream& in, T& v) {
  in.read(reinterpret_cast<char*>(&v), sizeof(T));
  if (!in) throw std::runtime_error("checkpoint: truncated file");
}
// the first n entries of v: their count, then the entries
template <class T, class A>
void put_prefix(std::ostream& o, const std::vector<T, A>& v, std::size_t n) {
  put(o, static_cast<std::uint64_t>(n));
  o.write(reinterpret_cast<const char*>(v.data()), static_cast<std::streamsize>(n * sizeof(T)));
}
template <class T, class A>
void put_vec(std::ostream& o, const std::vector<T, A>& v) {
  put_prefix(o, v, v.size());
}
template <class T, class A>
void get_vec(std::istream& in, std::vector<T, A>& v) {
  std::uint64_t n = 0;
  get(in, n);
  if (n > (1ull << 32)) throw std::runtime_error("checkpoint: corrupt vector size");
  v.resize(n);
  in.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(n * sizeof(T)));
  if (!in) throw std::runtime_error("checkpoint: truncated file");
}
constexpr std::uint64_t kMagic = 0x4d504c44454d3033ull;    // "MPLDEM03": 02 and the force partition (session 18)
constexpr std::uint64_t kMagic02 = 0x4d504c44454d3032ull;  // "MPLDEM02" (read: the share partition of split_)
}  // namespace

void Simulation::save(std::ostream& o) const {
  require_settled("save");
  // fold pending thread partial forces into the main arrays first: the same
  // additions integrate() would do, in the same order (bit-identical resume)
  const_cast<Simulation*>(this)->reduce_scratch();
  put(o, kMagic);
  put_vec(o, x_); put_vec(o, y_); put_vec(o, vx_); put_vec(o, vy_); put_vec(o, w_); put_vec(o, r_);
  put_vec(o, m_inv_); put_vec(o, i_inv_); put_vec(o, mass_); put_vec(o, inertia_);
  // the disks' entries only, not the buffer slots (the format of every session: pd_ as 3 n)
  const std::size_t n = x_.size();
  std::vector<double> pd(3 * n);
  for (std::size_t a = 0; a < 3; ++a)
    for (std::size_t i = 0; i < n; ++i) pd[a * n + i] = pd_[a * force_stride_ + force_index(i)];
  auto disks_of = [&](const LineVector<double>& v) {  // (the disks' entries in disk order, force_index)
    std::vector<double> d(n);
    for (std::size_t i = 0; i < n; ++i) d[i] = v[force_index(i)];
    return d;
  };
  put_vec(o, disks_of(fx_)); put_vec(o, disks_of(fy_)); put_vec(o, disks_of(tq_)); put_vec(o, pd); put_vec(o, disks_of(pr_));
  put_vec(o, id_); put_vec(o, ncontact_); put_vec(o, wall_hist_); put_vec(o, wall_fn_); put_vec(o, wall_ft_);
  put_vec(o, row_); put_vec(o, col_); put_vec(o, hist_); put_vec(o, pair_fn_); put_vec(o, pair_ft_);
  put_vec(o, x0_); put_vec(o, y0_);
  put(o, box0_); put(o, box_); put(o, boundary_); put(o, material_);
  put(o, dt_); put(o, skin_); put(o, r_max_); put(o, solid_area_); put(o, mean_diameter_);
  put(o, lx_dot_); put(o, ly_dot_); put(o, m_eff_ref_); put(o, threads_);
  put(o, step_count_); put(o, rebuilds_); put(o, time_); put(o, m_);
  put(o, gx_); put(o, gy_); put(o, rotation_locked_); put_vec(o, pos_of_id_);
  put_vec(o, ux_); put_vec(o, uy_); put(o, max_disp2_); put_vec(o, split_);
  put(o, avg_);
  // the partition: two ranges or shares, the border and the balance's fraction (MPLDEM03)
  put(o, static_cast<std::uint64_t>(two_range_ ? 1 : 0));
  put(o, static_cast<std::uint64_t>(two_border_));
  put(o, two_frac_);
}

void Simulation::load(std::istream& in) {
  require_settled("load");  // (the worker may still be integrating the disks of the last step)
  std::uint64_t magic = 0;
  get(in, magic);
  if (magic != kMagic && magic != kMagic02) throw std::runtime_error("checkpoint: not a microplast-dem checkpoint");
  get_vec(in, x_); get_vec(in, y_); get_vec(in, vx_); get_vec(in, vy_); get_vec(in, w_); get_vec(in, r_);
  get_vec(in, m_inv_); get_vec(in, i_inv_); get_vec(in, mass_); get_vec(in, inertia_);
  get_vec(in, fx_); get_vec(in, fy_); get_vec(in, tq_); get_vec(in, pd_); get_vec(in, pr_);
  get_vec(in, id_); get_vec(in, ncontact_); get_vec(in, wall_hist_); get_vec(in, wall_fn_); get_vec(in, wall_ft_);
  get_vec(in, row_); get_vec(in, col_); get_vec(in, hist_); get_vec(in, pair_fn_); get_vec(in, pair_ft_);
  get_vec(in, x0_); get_vec(in, y0_);
  get(in, box0_); get(in, box_); get(in, boundary_); get(in, material_);
  get(in, dt_); get(in, skin_); get(in, r_max_); get(in, solid_area_); get(in, mean_diameter_);
  get(in, lx_dot_); get(in, ly_dot_); get(in, m_eff_ref_); get(in, threads_);
  get(in, step_count_); get(in, rebuilds_); get(in, time_); get(in, m_);
  get(in, gx_); get(in, gy_); get(in, rotation_locked_); get_vec(in, pos_of_id_);
  get_vec(in, ux_); get_vec(in, uy_); get(in, max_disp2_); get_vec(in, split_);
  get(in, avg_);
  ahead_.on = false;  // (save() refuses an integrated-ahead state)
  ahead_steps_ = 0;
  ahead_enabled_ = ahead_from_environment();
  std::uint64_t two = 0, border = 0;
  double frac = 0.5;
  if (magic == kMagic) {
    get(in, two);
    get(in, border);
    get(in, frac);
    if (two > 1 || border > x_.size() || !(frac >= kTwoRangeMinFraction && frac <= 1.0 - kTwoRangeMinFraction))
      throw std::runtime_error("checkpoint: corrupt force partition");
  }
  two_range_ = two == 1;
  force_stride_ = x_.size();  // pd_ as saved: 3 sections of n (fill_scratch_ranges re-lays it)
  set_force_layout_plain();   // (the disks in order, as saved)
  if (fx_.size() != x_.size() || pd_.size() != 3 * x_.size()) throw std::runtime_error("checkpoint: corrupt force arrays");
  isa_ = default_kernel_isa();
  size_compact_list();
  fill_pair_meff();
  // the shares of the run that wrote the checkpoint (its split; a checkpoint of a
  // session-6 binary on T threads: T shares, the partition it ran with)
  if (split_.size() < 2) throw std::runtime_error("checkpoint: corrupt share partition");
  shares_ = static_cast<int>(split_.size() - 1);
  if (two_range_ && (shares_ != 1 || threads_ > 2)) throw std::runtime_error("checkpoint: corrupt force partition");
  size_share_buffers();
  fill_scratch_ranges();  // (after size_share_buffers: it sizes the S compact buffers)
  if (two_range_) {
    // the border of the run that wrote it (no number of the trajectory depends on it); the
    // balance starts again from its fraction
    two_frac_ = frac;
    two_busy_[0].v = two_busy_[1].v = 0;
    two_steps_ = 0;
    two_balance_ = threads_ == 2 && balance_from_environment();
    fill_two_range(static_cast<std::size_t>(border));
  }
}

}  // namespace microplast::dem
