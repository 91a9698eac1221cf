// version_string() is the provenance every output and calibration file carries. It is
// written at build time (cmake/write_version.cmake), so it must name the tree the binary
// was built from, not the one CMake last configured. Expected: exactly
// "<project version>+<git describe --always --dirty>" of the source tree, as git reports it
// now (test.sh builds right before it tests); skipped only where the source tree has no .git. (A build
// directory configured at an older commit fails it with the configure-time string of
// sessions 1-12; a fresh configure passed with either.)
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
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
  // Skipped only outside a checkout (a source tarball): in a checkout, git missing or refusing
  // the repository (safe.directory) would leave the version '+unknown', a failure, not a skip.
  std::error_code ec;
  if (!std::filesystem::exists(std::filesystem::path(MICROPLAST_TEST_SOURCE_DIR) / ".git", ec))
    GTEST_SKIP() << "not a git checkout: the version is '+unknown'";
  ASSERT_FALSE(describe.empty()) << "a git checkout, but '" << cmd << "' printed nothing (git missing or the "
                                 << "repository refused, e.g. git config safe.directory)";
  EXPECT_EQ(std::string(microplast::version_string()), std::string(MICROPLAST_TEST_PROJECT_VERSION) + "+" + describe);
}
