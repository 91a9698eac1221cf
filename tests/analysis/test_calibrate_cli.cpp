// microplast-calibrate as a user runs it (session 32, items of a user audit). Each test states the
// answer it expects:
//  - every command line CLI11 cannot parse exits 2 (the project's input-error code) with CLI11's
//    message; --help exits 0 (until session 32 CLI11's own codes: 105 for a missing file).
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace fs = std::filesystem;

namespace {

// A folder of this test alone (ctest runs the tests as parallel processes).
fs::path scratch(const std::string& tag) {
  const fs::path dir = fs::temp_directory_path() /
                       ("mp_calcli_" + tag + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

// Runs microplast-calibrate with `args`; stdout and stderr in *output; the exit code.
int calibrate(const std::string& args, const fs::path& dir, std::string* output) {
  const fs::path log = dir / "log.txt";
  const std::string cmd = std::string("'") + MICROPLAST_CALIBRATE + "' " + args + " > '" + log.string() + "' 2>&1";
  const int st = std::system(cmd.c_str());
  std::ifstream in(log);
  std::stringstream s;
  s << in.rdbuf();
  if (output) *output = s.str();
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

}  // namespace

TEST(CalibrateCli, CommandLineParseErrorsExitTwoWithTheMessageOfCli11) {
  const fs::path dir = scratch("parse");
  std::string log;
  EXPECT_EQ(calibrate("fabric '" + (dir / "nonexistent.contacts.csv").string() + "' --out '" + (dir / "f").string() + "'", dir, &log), 2)
      << log;
  EXPECT_NE(log.find("nonexistent.contacts.csv"), std::string::npos) << log;
  EXPECT_EQ(calibrate("synthetic --out '" + (dir / "s").string() + "' --disks abc", dir, &log), 2) << log;
  EXPECT_NE(log.find("abc"), std::string::npos) << log;
  EXPECT_EQ(calibrate("synthetic --out '" + (dir / "s").string() + "' --disks 5", dir, &log), 2) << log;  // CLI::Range
  EXPECT_EQ(calibrate("validate", dir, &log), 2) << log;  // the file is required
  EXPECT_EQ(calibrate("", dir, &log), 2) << log;          // a subcommand is required
  EXPECT_FALSE(fs::exists(dir / "f"));
  EXPECT_FALSE(fs::exists(dir / "s"));
  EXPECT_EQ(calibrate("--help", dir, &log), 0) << log;
  EXPECT_EQ(calibrate("pairs --help", dir, &log), 0) << log;
  fs::remove_all(dir);
}
