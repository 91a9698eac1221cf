#include <chrono>
#include <cstdio>
#include <vector>
#include <cstddef>
[[gnu::always_inline]] inline double cell_coordinate(double moved, double c, double s, double lo, double hi, double l) {
  const double v = c + (moved - c) * s;
  return v < lo ? v + l : (v >= hi ? v - l : v);
}
__attribute__((noinline)) void map_kernel(std::size_t n, double* __restrict X, double* __restrict Y, double xc, double yc,
                                              double sx, double sy, double xlo, double xhi, double ylo, double yhi,
                                              double lx, double ly) {
#pragma omp simd
  for (std::size_t i = 0; i < n; ++i) {
    X[i] = cell_coordinate(X[i], xc, sx, xlo, xhi, lx);
    Y[i] = cell_coordinate(Y[i], yc, sy, ylo, yhi, ly);
  }
}
int main(int argc, char**) {
  volatile double one = 1.0 + 1e-9 * (argc - 1), c0 = 0.25, c1 = 0.15;
  std::size_t n = 2800;
  std::vector<double> x(n), y(n);
  for (std::size_t i = 0; i < n; ++i) { x[i] = 0.5 * i / n; y[i] = 0.3 * i / n; }
  auto t0 = std::chrono::steady_clock::now();
  int R = 100000;
  for (int r = 0; r < R; ++r) map_kernel(n, x.data(), y.data(), c0, c1, one, one, 0, 0.5, 0, 0.3, 0.5, 0.3);
  double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("%.3f us per call, %.3f ns per disk (%g)\n", s / R * 1e6, s / R / n * 1e9, x[7]);
}
