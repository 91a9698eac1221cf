// render_png turns a CSV into a PNG through gnuplot: the file must exist, start
// with the 8-byte PNG signature, and the kept .gp script must name the final
// PNG (so a user can re-run it). A missing column must make gnuplot fail and
// leave no PNG behind.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "microplast/support/csv.hpp"
#include "microplast/support/plot.hpp"

namespace fs = std::filesystem;

TEST(RenderPng, WritesValidPngAndScript) {
  if (!microplast::gnuplot_available()) GTEST_SKIP() << "gnuplot with pngcairo not installed";
  const fs::path dir = fs::temp_directory_path() / "microplast_plot_test";
  fs::create_directories(dir);
  microplast::CsvTable t({"eps_1", "stress_ratio"});
  for (int i = 0; i <= 10; ++i) t.add_row({0.01 * i, 1.0 + 0.1 * i});
  t.write(dir / "data.csv");
  microplast::Figure fig;
  fig.title = "test";
  auto& panel = fig.panels.emplace_back();
  panel.xlabel = "eps_1 [%]";
  panel.series.push_back({dir / "data.csv", "(100*column('eps_1'))", "stress_ratio", "ratio", "lines", "", false});
  std::string msg;
  ASSERT_TRUE(microplast::render_png(fig, dir / "fig.png", &msg)) << msg;
  std::ifstream in(dir / "fig.png", std::ios::binary);
  unsigned char sig[8] = {};
  in.read(reinterpret_cast<char*>(sig), 8);
  const unsigned char png[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  for (int i = 0; i < 8; ++i) EXPECT_EQ(sig[i], png[i]);
  std::ifstream gp(dir / "fig.gp");
  std::string script((std::istreambuf_iterator<char>(gp)), {});
  EXPECT_NE(script.find("set output 'fig.png'"), std::string::npos);
}

TEST(RenderPng, MissingColumnFailsWithoutPng) {
  if (!microplast::gnuplot_available()) GTEST_SKIP() << "gnuplot with pngcairo not installed";
  const fs::path dir = fs::temp_directory_path() / "microplast_plot_test_bad";
  fs::create_directories(dir);
  fs::remove(dir / "bad.png");
  microplast::CsvTable t({"a", "b"});
  t.add_row({0, 1});
  t.add_row({1, 2});
  t.write(dir / "data.csv");
  microplast::Figure fig;
  fig.panels.emplace_back().series.push_back({dir / "data.csv", "a", "no_such_column", "", "lines", "", false});
  std::string msg;
  EXPECT_FALSE(microplast::render_png(fig, dir / "bad.png", &msg));
  EXPECT_FALSE(fs::exists(dir / "bad.png"));
}
