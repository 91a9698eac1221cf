// No heap allocation per umat_ call after the first one for a material:
// operator new is counted over 2000 calls (elastic and plastic increments,
// NTENS = 4 and 6, two models). Expected count: exactly 0.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "umat_test_support.hpp"

namespace {
std::atomic<long> allocations{0};
std::atomic<bool> counting{false};
}  // namespace

// The replacements pair operator new with malloc and operator delete with free, as the
// standard allows. Once GCC inlines them into a caller (at -O1 and above) it sees free() on a
// pointer from operator new and warns (-Wmismatched-new-delete); the pairing is deliberate here.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(std::size_t n) {
  if (counting.load()) allocations.fetch_add(1);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
#pragma GCC diagnostic pop

TEST(UmatAllocation, NoHeapAllocationPerCallAfterTheFirst) {
  using umat_test::Call;
  std::vector<Call> calls;
  for (int ntens : {4, 6}) {
    Call m;
    m.cmname = "MCC";
    m.resize(ntens);
    m.props = umat_test::props_for("modified_cam_clay", umat_test::mcc_parameters());
    umat_test::start_isotropic(m, 100e3, "modified_cam_clay");
    calls.push_back(m);
    Call s;
    s.cmname = "MICROSTRUCTURAL";
    s.resize(ntens);
    s.props = umat_test::props_for("microstructural", umat_test::microstructural_parameters());
    umat_test::start_isotropic(s, 50e3, "microstructural");
    calls.push_back(s);
  }
  for (auto& c : calls) c.run();  // first calls: models are built and cached
  allocations = 0;
  counting = true;
  for (int k = 0; k < 500; ++k)
    for (auto& c : calls) {
      const double sign = (k % 7 == 3) ? 1.0 : -1.0;  // mostly loading, sometimes unloading
      c.dstran[0] = sign * 1e-5;
      c.dstran[1] = 2e-6;
      c.dstran[3] = 3e-6;
      c.run();
    }
  counting = false;
  EXPECT_EQ(allocations.load(), 0);
  for (const auto& c : calls) EXPECT_GT(c.pnewdt, 0.0);
}
