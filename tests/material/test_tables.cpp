// The docs tables (docs/models/*.md) are the code's tables: each model page
// must contain, verbatim, the parameter and state tables rendered from
// parameter_specs()/state_infos(), and the names agree with
// docs/calibration_schema.md. To print the tables for the docs (a tool, not a test; it
// asserts nothing and is registered disabled):
//   test_material_tables --gtest_also_run_disabled_tests --gtest_filter=Tables.DISABLED_Print
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include "microplast/model.hpp"
#include "microplast/models/tables.hpp"

using namespace microplast;

namespace {

std::string read(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

// (ostringstream rather than chained string +: GCC 12 -O3 reports a false -Wrestrict on those)
std::string parameter_table(std::string_view model) {
  std::ostringstream t;
  t << "| name | unit | bounds | default | description |\n|---|---|---|---|---|\n";
  for (const auto& s : models::parameter_specs(model))
    t << "| `" << s.info.name << "` | " << s.info.unit << " | " << models::format_bounds(s) << " | "
      << (std::isnan(s.default_value) ? std::string("required") : number(s.default_value)) << " | "
      << s.info.description << " |\n";
  return t.str();
}

std::string state_table(std::string_view model) {
  std::ostringstream t;
  t << "| STATEV | name | unit | description |\n|---|---|---|---|\n";
  int i = 1;
  for (const auto& s : models::state_infos(model))
    t << "| " << i++ << " | `" << s.name << "` | " << s.unit << " | " << s.description << " |\n";
  return t.str();
}

std::string quoted(std::string_view name) {
  std::ostringstream t;
  t << '`' << name << '`';
  return t.str();
}

const char* docs = MICROPLAST_DOCS_MODELS_DIR;

}  // namespace

TEST(Tables, ModelPagesContainTheCodesParameterAndStateTables) {
  for (auto [model, page] : {std::pair{"microstructural", "microstructural.md"},
                             std::pair{"modified_cam_clay", "modified_cam_clay.md"},
                             std::pair{"original_cam_clay", "original_cam_clay.md"},
                             std::pair{"linear_elastic", "integrators.md"}}) {
    const std::string text = read((std::ostringstream() << docs << "/" << page).str());
    ASSERT_FALSE(text.empty()) << page;
    EXPECT_NE(text.find(parameter_table(model)), std::string::npos)
        << page << " lacks the parameter table of " << model << ":\n" << parameter_table(model);
    if (!models::state_infos(model).empty()) {
      EXPECT_NE(text.find(state_table(model)), std::string::npos)
          << page << " lacks the state table of " << model << ":\n" << state_table(model);
    }
  }
}

TEST(Tables, CalibrationSchemaNamesEveryParameter) {
  const std::string schema = read((std::ostringstream() << docs << "/../calibration_schema.md").str());
  ASSERT_FALSE(schema.empty());
  for (const char* model : {"microstructural", "modified_cam_clay"})
    for (const auto& s : models::parameter_specs(model))
      EXPECT_NE(schema.find(quoted(s.info.name)), std::string::npos) << s.info.name;
}

TEST(Tables, ModelTablesMatchTheFactory) {
  for (std::string_view name : models::model_names()) {
    ParameterSet p;
    for (const auto& s : models::parameter_specs(name)) {
      double v = std::isnan(s.default_value) ? 0.5 * (s.info.lower + std::min(s.info.upper, 2 * s.info.lower + 1))
                                             : s.default_value;
      if (s.info.name == "kappa" && name != "microstructural") v = 0.01;  // < lambda
      p[std::string(s.info.name)] = v;
    }
    const auto m = make_model(name, p);
    ASSERT_EQ(m->parameter_table().size(), models::parameter_specs(name).size());
    EXPECT_EQ(m->state_table().size(), models::state_infos(name).size());
    EXPECT_LE(m->state_table().size(), static_cast<std::size_t>(max_state_variables));
  }
}

TEST(Tables, DISABLED_Print) {
  for (const char* model : {"microstructural", "modified_cam_clay", "original_cam_clay", "linear_elastic"})
    std::printf("## %s\n\n%s\n%s\n", model, parameter_table(model).c_str(), state_table(model).c_str());
}
