// CSV tables and atomic files: what is written is read back bit for bit
// (17 significant digits round-trip every double exactly), non-finite values
// are refused, and bad input names the file and the column.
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
