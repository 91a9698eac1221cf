// CSV tables and atomic files: what is written is read back bit for bit
// (17 significant digits round-trip every double exactly), non-finite values
// are refused (in the rows and as printed numbers in the '# key: value'
// comments), and bad input names the file and the column. stage_names reads
// the DEM's '# stages:' comment and names a malformed token.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>

#include "microplast/support/csv.hpp"
#include "microplast/support/error.hpp"

namespace fs = std::filesystem;
using microplast::CsvTable;

TEST(CsvTable, RoundTripIsBitExact) {
  // Expected: every value identical (==), comments preserved.
  CsvTable t({"t", "eps_1", "q"});
  t.set_comment("scenario", "unit test");
  t.add_row({0.0, 1.0 / 3.0, 5.0e4});
  t.add_row({1e-300, -2.0 / 7.0, std::nextafter(1.0, 2.0)});
  const fs::path p = fs::temp_directory_path() / ("microplast_csv_roundtrip_" + std::to_string(::getpid()) + ".csv");
  t.write(p);
  const CsvTable r = CsvTable::read(p);
  ASSERT_EQ(r.n_rows(), 2u);
  ASSERT_EQ(r.columns(), t.columns());
  for (std::size_t i = 0; i < 2; ++i)
    for (const auto& c : t.columns()) EXPECT_EQ(r.at(i, c), t.at(i, c)) << c;
  EXPECT_EQ(r.comments().at("scenario"), "unit test");
}

TEST(CsvTable, RefusesNonFiniteAndLeavesNoFile) {
  CsvTable t({"p"});
  t.add_row({std::numeric_limits<double>::quiet_NaN()});
  const fs::path p = fs::temp_directory_path() / ("microplast_csv_nan_" + std::to_string(::getpid()) + ".csv");
  fs::remove(p);
  EXPECT_THROW(t.write(p), std::runtime_error);
  EXPECT_FALSE(fs::exists(p));
}

TEST(CsvTable, BadNumberNamesFileAndColumn) {
  const fs::path p = fs::temp_directory_path() / ("microplast_csv_bad_" + std::to_string(::getpid()) + ".csv");
  {
    std::ofstream out(p);
    out << "t,p\n0,1\n1,abc\n";
  }
  try {
    (void)CsvTable::read(p);
    FAIL() << "expected InputError";
  } catch (const microplast::InputError& e) {
    EXPECT_EQ(e.field(), "p");
    EXPECT_NE(std::string(e.what()).find("microplast_csv_bad_"), std::string::npos);
  }
}

// Expected: provenance comments never record temporary folders. An absolute
// path outside the repository is written as its file name, one inside the
// repository relative to it (exact strings); other values are unchanged.
TEST(CsvTable, AbsolutePathCommentsAreRepositoryRelativeOrFileNames) {
  const fs::path repo = MICROPLAST_TEST_SOURCE_DIR;
  EXPECT_EQ(microplast::provenance_path("/tmp/ana_run/out/fits/dem_shear_0.timeseries.csv"), "dem_shear_0.timeseries.csv");
  EXPECT_EQ(microplast::provenance_path(repo / "calibration" / "data" / "default_calibration.json"),
            "calibration/data/default_calibration.json");
  EXPECT_EQ(microplast::provenance_path("results/driver/x.csv"), "results/driver/x.csv");
  CsvTable t({"t"});
  t.add_row({0.0});
  t.set_comment("source", "/tmp/fe/stage30e/fe_demo/element/curve.csv");
  t.set_comment("parameters_file", (repo / "material" / "data" / "paper_calibration.json").string());
  t.set_comment("scenario", "constant p / 50 kPa");
  const fs::path p = fs::temp_directory_path() / ("microplast_csv_provenance_" + std::to_string(::getpid()) + ".csv");
  t.write(p);
  const CsvTable r = CsvTable::read(p);
  EXPECT_EQ(r.comments().at("source"), "curve.csv");
  EXPECT_EQ(r.comments().at("parameters_file"), "material/data/paper_calibration.json");
  EXPECT_EQ(r.comments().at("scenario"), "constant p / 50 kPa");
  fs::remove(p);
}

// Expected: a comment holding a printed non-finite number ("nan", "-nan", "inf",
// "nan(0x8000)" as a token of "a=1 b=nan", "[0.1, inf]", "(-inf)") or a line break is
// refused and no file is left; prose with a capitalised "NaN" (a legend) is written.
TEST(CsvTable, RefusesANonFiniteNumberOrALineBreakInACommentAndLeavesNoFile) {
  const fs::path p = fs::temp_directory_path() / ("microplast_csv_comment_" + std::to_string(::getpid()) + ".csv");
  for (const std::string v : {"nan", "-nan", "a=1 b=nan", "[0.1, inf]", "(-inf)", "x: +inf; y: 2", "nan(0x8000)",
                              "one\ntwo", "one\r"}) {
    CsvTable t({"p"});
    t.add_row({1.0});
    t.set_comment("value", v);
    fs::remove(p);
    try {
      t.write(p);
      ADD_FAILURE() << "comment '" << v << "' was written";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("comment 'value'"), std::string::npos) << e.what();
    }
    EXPECT_FALSE(fs::exists(p)) << v;
  }
  CsvTable t({"p"});
  t.add_row({1.0});
  t.set_comment("outcome", "0 ok, 3 silent NaN, 4 infinite loop guard, nano, info");
  t.write(p);
  EXPECT_EQ(CsvTable::read(p).comments().at("outcome"), "0 ok, 3 silent NaN, 4 infinite loop guard, nano, info");
  fs::remove(p);
}

// Expected: "0=prep 1=iso_5kPa 12=shear" gives {prep: 0, iso_5kPa: 1, shear: 12}; no comment
// gives an empty map; a token without '=', with a non-integer or negative number, with
// no name, or a name given twice is an InputError with field "stages" naming the file.
TEST(StageNames, ReadsTheDemCommentAndNamesAMalformedToken) {
  CsvTable t({"stage"});
  EXPECT_TRUE(microplast::stage_names(t, "run.csv").empty());
  t.set_comment("stages", "0=prep 1=iso_5kPa 12=shear");
  const auto n = microplast::stage_names(t, "run.csv");
  ASSERT_EQ(n.size(), 3u);
  EXPECT_EQ(n.at("prep"), 0);
  EXPECT_EQ(n.at("iso_5kPa"), 1);
  EXPECT_EQ(n.at("shear"), 12);
  for (const std::string bad : {"0=prep shear", "x=prep", "1.5=prep", "-1=prep", "0=", "=prep", "0=a 1=a"}) {
    t.set_comment("stages", bad);
    try {
      (void)microplast::stage_names(t, "run.csv");
      ADD_FAILURE() << "'" << bad << "' was accepted";
    } catch (const microplast::InputError& e) {
      EXPECT_EQ(e.field(), "stages") << bad;
      EXPECT_NE(std::string(e.what()).find("run.csv"), std::string::npos) << e.what();
    }
  }
}
