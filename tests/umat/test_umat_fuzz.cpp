// UMAT-level fuzzing: random strain increments (huge, tiny, NaN, inf,
// tension), start states near the yield-surface tip (on the NCL, OCR = 1)
// and near p = 0 (1 mPa .. 10 Pa, and tensile stresses), chained increments,
// for every model, NTENS = 4 and 6. The starts near p = 0 and in tension are
// reached from a state initialised at 10 kPa (since session 26 a first call
// with p <= p_min is a configuration error, tests/umat/test_umat.cpp
// UmatInitialStress.*; the stress then drops as in unloading).
// Expected, for every one of the ~24 000 calls: no crash; STRESS, DDSDDE and
// STATEV finite; umat_status in 0..5; status >= 2 (failure) -> PNEWDT < 1
// and STRESS bit-identical to the input; status 1 -> PNEWDT < 1;
// status 0 -> PNEWDT untouched.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "umat_test_support.hpp"

namespace {

struct Material {
  const char* cmname;
  const char* model;
  microplast::ParameterSet parameters;
};

double random_increment_component(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0, 1);
  const double r = u(rng);
  if (r < 0.01) return std::numeric_limits<double>::quiet_NaN();
  if (r < 0.02) return (u(rng) < 0.5 ? -1 : 1) * std::numeric_limits<double>::infinity();
  if (r < 0.05) return 0.0;
  const double magnitude = std::pow(10.0, -20.0 + 23.0 * u(rng));  // 1e-20 .. 1e3
  return (u(rng) < 0.5 ? -1 : 1) * magnitude;
}

}  // namespace

TEST(UmatFuzz, RandomIncrementsNeverGiveNanAndFailuresCutTheStep) {
  const std::vector<Material> materials = {
      {"MCC", "modified_cam_clay", umat_test::mcc_parameters(1.0)},
      {"MCC", "modified_cam_clay", umat_test::mcc_parameters(0.0)},
      {"OCC", "original_cam_clay", umat_test::mcc_parameters(1.0)},
      {"MICROSTRUCTURAL", "microstructural", umat_test::microstructural_parameters(1.0, 0.0)},
      {"MICROSTRUCTURAL", "microstructural", umat_test::microstructural_parameters(0.0, 1.0)},
      {"ELASTIC", "linear_elastic", {{"E", 1e8}, {"nu", 0.3}}},
  };
  std::mt19937_64 rng(20261213);
  std::uniform_real_distribution<double> u(0, 1);
  long calls = 0, failures = 0, successes = 0;
  for (const auto& m : materials) {
    for (int ntens : {4, 6}) {
      for (int start = 0; start < 40; ++start) {
        umat_test::Call c;
        c.cmname = m.cmname;
        c.resize(ntens);
        const double ocr = start % 3 == 0 ? 1.0 : 1.0 + 10 * u(rng);
        c.props = umat_test::props_for(m.model, m.parameters, {0, 0, 0, 0, ocr, 0});
        // Start: near the tip (isotropic on the NCL), near p = 0, or in tension.
        double p = 100e3 * u(rng) + 1e3;
        if (start % 5 == 1) p = std::pow(10.0, -3 + 4 * u(rng));
        umat_test::start_isotropic(c, p, m.model);
        if (start % 5 == 1 || start % 5 == 2) {
          // build the state at 10 kPa (zero increment), then start from the low or tensile stress
          umat_test::Call init = c;
          umat_test::start_isotropic(init, 10e3, m.model);
          init.run();
          ASSERT_EQ(init.pnewdt, 1e30) << m.model;
          c.statev = init.statev;
        }
        if (start % 5 == 2) {
          for (int i = 0; i < 3; ++i) c.stress[std::size_t(i)] = 1e3 * u(rng);  // tension
        }
        if (start % 5 == 3) c.stress[3] = 0.3 * p;  // sheared start
        for (int step = 0; step < 50; ++step) {
          for (int i = 0; i < ntens; ++i) c.dstran[std::size_t(i)] = random_increment_component(rng);
          if (ntens == 4) c.dstran[2] = 0.0;
          const auto stress0 = c.stress;
          c.run();
          ++calls;
          const int ns = int(c.statev.size()) - 3;
          const int status = int(c.statev[std::size_t(ns + 1)]);
          bool finite = true;
          for (double v : c.stress) finite = finite && std::isfinite(v);
          for (double v : c.ddsdde) finite = finite && std::isfinite(v);
          for (double v : c.statev) finite = finite && std::isfinite(v);
          bool input_finite = true;
          for (double v : stress0) input_finite = input_finite && std::isfinite(v);
          ASSERT_TRUE(finite || !input_finite)
              << m.model << " NTENS=" << ntens << " start " << start << " step " << step;
          ASSERT_GE(status, 0);
          ASSERT_LE(status, 5);
          if (status >= 2) {
            ++failures;
            ASSERT_LT(c.pnewdt, 1.0) << m.model << " status " << status;
            ASSERT_EQ(c.stress, stress0) << m.model << " status " << status;
          } else if (status == 1) {
            ++successes;
            ASSERT_LT(c.pnewdt, 1.0);
          } else {
            ++successes;
            ASSERT_EQ(c.pnewdt, 1e30);
          }
        }
      }
    }
  }
  RecordProperty("calls", std::to_string(calls));
  std::printf("fuzz: %ld calls, %ld successes, %ld failures answered with PNEWDT < 1\n", calls,
              successes, failures);
  EXPECT_GT(failures, 0);   // the NaN/inf/huge inputs must have been rejected
  EXPECT_GT(successes, 0);
}
