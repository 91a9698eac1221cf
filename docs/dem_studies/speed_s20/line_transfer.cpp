// Study tool (session 20, docs/dem_speed.md "Session 20"): what a cache line costs when two
// cores take turns on it, as the two-range step's border lines do. Each round:
//   1. thread A updates L lines (adds 1 to the 8 doubles of each: its range's integration
//      writing the x, y, vx, vy, w of its border disks),
//   2. thread B reads one double of each line (the other range's force pass, its partners),
//   3. thread A reads one double of each line (its own force pass reading its disks).
// The medians over 20000 rounds of the three times per line are printed. Protocols for 1:
//   plain      load, add, store
//   prefetchw  PREFETCHW for all L lines first, then as plain (session 19's step)
//   stream     load, add, streaming store of the whole line, SFENCE (session 20's step)
//   flush      as plain, and B flushes the lines after reading them (CLFLUSHOPT)
//   alone      as plain, B does not read: the lines stay in A's cache (the 1-thread case)
// Build: g++ -O2 -march=native -pthread -Wall -Wextra line_transfer.cpp -o line_transfer
// Run:   ./line_transfer 200 plain     (the threads are not pinned; on a 2-vCPU VM they run
//                                       on the two vCPUs)
#include <immintrin.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

int main(int argc, char** argv) {
  const std::string mode = argc > 2 ? argv[2] : "";
  const int L = argc > 1 ? std::atoi(argv[1]) : 0;
  if (L < 1 || L > 100000 ||
      (mode != "plain" && mode != "prefetchw" && mode != "stream" && mode != "flush" && mode != "alone")) {
    std::fprintf(stderr, "usage: line_transfer L plain|prefetchw|stream|flush|alone   (L: lines, 1..100000)\n");
    return 2;
  }
  constexpr int rounds = 20000;
  double* buf = static_cast<double*>(std::aligned_alloc(4096, static_cast<std::size_t>(L) * 64));
  for (int i = 0; i < 8 * L; ++i) buf[i] = i;
  std::atomic<int> turn{0};
  std::vector<double> t_write(rounds), t_read(rounds), t_reread(rounds);
  using clock = std::chrono::steady_clock;
  auto seconds = [](clock::time_point t0) { return std::chrono::duration<double>(clock::now() - t0).count(); };
  std::atomic<double> sink{0};
  std::thread b([&] {
    for (int r = 0; r < rounds; ++r) {
      while (turn.load(std::memory_order_acquire) != 2 * r + 1) _mm_pause();
      const auto t0 = clock::now();
      double s = 0;
      if (mode != "alone")
        for (int l = 0; l < L; ++l) s += buf[8 * l];
      if (mode == "flush")
        for (int l = 0; l < L; ++l) _mm_clflushopt(&buf[8 * l]);
      t_read[r] = seconds(t0);
      sink.store(s, std::memory_order_relaxed);
      turn.store(2 * r + 2, std::memory_order_release);
    }
  });
  for (int r = 0; r < rounds; ++r) {
    while (turn.load(std::memory_order_acquire) != 2 * r) _mm_pause();
    if (r > 0) {  // 3. of the last round
      const auto t0 = clock::now();
      double s = 0;
      for (int l = 0; l < L; ++l) s += buf[8 * l];
      t_reread[r - 1] = seconds(t0);
      sink.store(s, std::memory_order_relaxed);
    }
    const auto t0 = clock::now();  // 1.
    if (mode == "prefetchw")
      for (int l = 0; l < L; ++l) asm volatile("prefetchw %0" : : "m"(buf[8 * l]));
    if (mode == "stream") {
      const __m128d one = _mm_set1_pd(1.0);
      for (int l = 0; l < L; ++l)
        for (int c = 0; c < 8; c += 2) _mm_stream_pd(&buf[8 * l + c], _mm_add_pd(_mm_load_pd(&buf[8 * l + c]), one));
      _mm_sfence();
    } else {
      for (int i = 0; i < 8 * L; ++i) buf[i] += 1.0;
    }
    t_write[r] = seconds(t0);
    turn.store(2 * r + 1, std::memory_order_release);
  }
  b.join();
  t_reread[rounds - 1] = t_reread[rounds - 2];
  auto median_ns_per_line = [L](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2] * 1e9 / L;
  };
  std::printf("lines=%d protocol=%s write_ns_per_line=%.2f other_read_ns_per_line=%.2f own_reread_ns_per_line=%.2f\n", L,
              mode.c_str(), median_ns_per_line(t_write), median_ns_per_line(t_read), median_ns_per_line(t_reread));
  std::free(buf);
  return sink.load() == -1.0 ? 1 : 0;
}
