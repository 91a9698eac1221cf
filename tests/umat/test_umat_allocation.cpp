// No heap allocation per umat_ call after the first one for a material:
// operator new is counted over 2000 calls (elastic and plastic increments,
// NTENS = 4 and 6, two models). Expected count: exactly 0.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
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

// Expected: an explicit-substepping call (integrator 1) with more than 4096 substep decisions (one
// shear increment of 15 % on the stiff DEM-like hardening, NTENS = 6, 3d invariants) allocates
// the decisions past the 4096th in its thread's buffer the first time (count > 0; the premise, more
// than 1366 substeps, is read from STATEV's umat_iterations), and the same call again allocates
// nothing (count 0):
// the buffer is reused (since session 27; before, such a call's DDSDDE was differenced without its
// decisions). DDSDDE finite, PNEWDT not lowered.
TEST(UmatAllocation, AnExplicitCallPastTheInPlaceDecisionRecordAllocatesOnlyTheFirstTime) {
  using umat_test::Call;
  const microplast::ParameterSet dem_like = {
      {"kappa", 1.2430181262472009}, {"n", 0.29483815326118606}, {"N_ref", 2.6826246032235184},
      {"p_ref", 50e3},               {"beta", 0.02272226882487719}, {"h_N", 1899.8455414297382},
      {"K_ref", 2455173778.267715},  {"m_K", 0.026531802114130712}, {"nu", 0.2},
      {"phi_cs_deg", 10.11619191817939}, {"flow_rule", 1.0},      {"invariants", 1.0}, {"p_min", 1.0}};
  Call c;
  c.cmname = "MICROSTRUCTURAL";
  c.resize(6);
  c.props = umat_test::props_for("microstructural", dem_like, {1, 0, 0, 0, 1, 0});
  umat_test::start_isotropic(c, 50e3, "microstructural");
  c.dstran = {-1e-5, -1e-5, -1e-5, 0, 0, 0};
  c.run();  // the model is built and cached, STATEV initialised
  ASSERT_GE(c.pnewdt, 1.0);
  const std::vector<double> stress = c.stress, statev = c.statev;
  c.dstran = {0.06, -0.15, 0, 0.06, 0, 0};
  long first = 0, again = 0;
  allocations = 0;
  counting = true;
  c.run();
  first = allocations.exchange(0);
  const double substeps = c.statev.back();  // the adapter's umat_iterations slot
  c.stress = stress;
  c.statev = statev;
  c.run();
  again = allocations.load();
  counting = false;
  EXPECT_GT(substeps, 1366) << "premise: more than 4096 decisions (at least 3 per substep pass)";
  EXPECT_GT(first, 0) << "the first such call fills the thread's buffer";
  EXPECT_EQ(again, 0);
  EXPECT_GE(c.pnewdt, 1.0);
  for (const double d : c.ddsdde) EXPECT_TRUE(std::isfinite(d));
}
