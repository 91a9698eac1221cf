// render_png turns a CSV into a PNG through gnuplot: the file must exist, start
// with the 8-byte PNG signature, and the kept .gp script must name the final
// PNG (so a user can re-run it). A missing column must make gnuplot fail and
// leave no PNG behind. The kept .gp, written for a figure whose paths were
// given relative to the caller's cwd, must redraw the PNG when gnuplot runs it
// from inside the figure folder, from the caller's cwd and from an unrelated
// folder (paths relative to the script's folder + cd from ARG0).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "microplast/support/csv.hpp"
#include "microplast/support/plot.hpp"

namespace fs = std::filesystem;

TEST(RenderPng, WritesValidPngAndScript) {
  if (!microplast::gnuplot_available()) GTEST_SKIP() << "gnuplot with pngcairo not installed";
  const fs::path dir = fs::temp_directory_path() / ("microplast_plot_test_" + std::to_string(::getpid()));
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
  const fs::path dir = fs::temp_directory_path() / ("microplast_plot_test_bad_" + std::to_string(::getpid()));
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

namespace {
bool is_png(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  unsigned char sig[8] = {};
  in.read(reinterpret_cast<char*>(sig), 8);
  const unsigned char png[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  for (int i = 0; i < 8; ++i)
    if (sig[i] != png[i]) return false;
  return true;
}
}  // namespace

TEST(RenderPng, KeptScriptRedrawsFromAnyWorkingDirectoryWhenCalledWithRelativePaths) {
  if (!microplast::gnuplot_available()) GTEST_SKIP() << "gnuplot with pngcairo not installed";
  const fs::path base = fs::temp_directory_path() / ("microplast_plot_rel_" + std::to_string(::getpid()));
  fs::remove_all(base);
  fs::create_directories(base / "run" / "data");
  fs::create_directories(base / "run" / "figs");
  fs::create_directories(base / "elsewhere");
  const fs::path cwd = fs::current_path();
  fs::current_path(base / "run");  // the program's cwd; every path below is relative to it
  microplast::CsvTable t({"eps_1", "stress_ratio"});
  for (int i = 0; i <= 10; ++i) t.add_row({0.01 * i, 1.0 + 0.1 * i});
  t.write("data/curve.csv");
  microplast::Figure fig;
  fig.panels.emplace_back().series.push_back({"data/curve.csv", "eps_1", "stress_ratio", "", "lines", "", false});
  std::string msg;
  const bool ok = microplast::render_png(fig, "figs/fig.png", &msg);
  fs::current_path(cwd);
  ASSERT_TRUE(ok) << msg;
  const fs::path png = base / "run" / "figs" / "fig.png";
  ASSERT_TRUE(is_png(png));
  std::ifstream gp(base / "run" / "figs" / "fig.gp");
  const std::string script((std::istreambuf_iterator<char>(gp)), {});
  EXPECT_NE(script.find("'../data/curve.csv'"), std::string::npos) << "data path relative to the script's folder";
  EXPECT_EQ(script.find(base.string()), std::string::npos) << "no absolute path in the kept script";
  const std::string q = "'";
  for (const auto& [from, script_arg] : {std::pair<fs::path, std::string>{base / "run" / "figs", "fig.gp"},
                                         {base / "run", "figs/fig.gp"},
                                         {base / "elsewhere", (base / "run" / "figs" / "fig.gp").string()},
                                         {base / "elsewhere", "../run/figs/fig.gp"}}) {
    fs::remove(png);
    const std::string cmd = "cd " + q + from.string() + q + " && gnuplot " + q + script_arg + q + " 2>/dev/null";
    EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
    EXPECT_TRUE(is_png(png)) << cmd;
  }
  EXPECT_FALSE(fs::exists(base / "elsewhere" / "fig.png"));
  fs::remove_all(base);
}

// Expected: a figure whose file name holds a quote (fig's.png) is drawn (PNG signature) to that
// name, and no temporary (.tmp.png, .gp.run) is left beside it: the name is quoted in the
// script gnuplot runs (gnuplot's '' escape) and the shell command (session 25 removed the
// accuracy charts' re-render, which wrote the final PNG directly for such names).
TEST(RenderPng, ANameWithAQuoteIsDrawnAndLeavesNoTemporary) {
  if (!microplast::gnuplot_available()) GTEST_SKIP() << "gnuplot with pngcairo not installed";
  const fs::path dir = fs::temp_directory_path() / ("microplast_plot_quote_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  microplast::CsvTable t({"x", "y"});
  for (int i = 0; i <= 4; ++i) t.add_row({double(i), double(i * i)});
  t.write(dir / "it's data.csv");
  microplast::Figure fig;
  fig.title = "a 'quoted' title";
  auto& panel = fig.panels.emplace_back();
  panel.series.push_back({dir / "it's data.csv", "x", "y", "y's", "lines", "", false});
  std::string msg;
  ASSERT_TRUE(microplast::render_png(fig, dir / "fig's.png", &msg)) << msg;
  std::ifstream in(dir / "fig's.png", std::ios::binary);
  char sig[4] = {};
  in.read(sig, 4);
  EXPECT_EQ(std::string(sig + 1, 3), "PNG");
  std::size_t files = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    ++files;
    EXPECT_EQ(e.path().string().find(".tmp"), std::string::npos) << e.path();
    EXPECT_NE(e.path().extension(), ".run") << e.path();
  }
  EXPECT_EQ(files, 3u);  // the data, the PNG and its kept script
  fs::remove_all(dir);
}
