// version_string() is the provenance every output and calibration file carries. It is
// written at build time (cmake/write_version.cmake), so it must name the tree the binary
// was built from, not the one CMake last configured. Expected: exactly
// "<project version>+<git describe --always --dirty>" of the source tree, as git reports it
// now (test.sh builds right before it tests); skipped outside a git checkout. (A build
// directory configured at an older commit fails it with the configure-time string of
// sessions 1-12; a fresh configure passed with either.)
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <memory>
#include <string>

#include "microplast/support/error.hpp"

TEST(Version, NamesTheCommitTheTreeIsAtNotTheOneCMakeConfigured) {
  const std::string cmd = std::string("git -C '") + MICROPLAST_TEST_SOURCE_DIR + "' describe --always --dirty 2>/dev/null";
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(popen(cmd.c_str(), "r"), pclose);
  ASSERT_NE(pipe, nullptr);
  std::string describe;
  std::array<char, 256> buf{};
  while (std::fgets(buf.data(), buf.size(), pipe.get()) != nullptr) describe += buf.data();
  while (!describe.empty() && (describe.back() == '\n' || describe.back() == '\r')) describe.pop_back();
  if (describe.empty()) GTEST_SKIP() << "not a git checkout: the version is '+unknown'";
  EXPECT_EQ(std::string(microplast::version_string()), std::string(MICROPLAST_TEST_PROJECT_VERSION) + "+" + describe);
}
