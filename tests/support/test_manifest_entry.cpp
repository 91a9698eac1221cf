// microplast::manifest_entry_series, the one rule for the series file a calibration
// manifest entry names (the calibration pipeline's load_series and fe_demo's
// --dem-manifest chart both use it). Expected: a string entry is the name; an object's
// "series" member is the name; an object without "series", a non-string or empty name
// is an InputError naming the manifest and exactly the offending field.
#include <gtest/gtest.h>

#include <string>

#include <nlohmann/json.hpp>

#include "microplast/support/manifest_entry.hpp"

using microplast::InputError;
using microplast::manifest_entry_series;
using nlohmann::json;

namespace {
// the field of the InputError the entry raises ("" if none)
std::string rejected_field(const json& entry) {
  try {
    manifest_entry_series(entry, "m.json", "shear[1]");
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "m.json");
    return e.field();
  }
  return "";
}
}  // namespace

TEST(ManifestEntry, StringAndObjectEntriesNameTheirSeries) {
  EXPECT_EQ(manifest_entry_series(json("runs/a.csv"), "m.json", "shear[0]"), "runs/a.csv");
  EXPECT_EQ(manifest_entry_series(json{{"series", "runs/b.csv"}, {"snapshots", json::array()}}, "m.json", "shear[0]"),
            "runs/b.csv");
}

TEST(ManifestEntry, BadEntriesAreRefusedWithTheirField) {
  EXPECT_EQ(rejected_field(json{{"snapshots", json::array()}}), "shear[1].series");  // object without series
  EXPECT_EQ(rejected_field(json{{"series", 3}}), "shear[1].series");               // not a string
  EXPECT_EQ(rejected_field(json{{"series", ""}}), "shear[1].series");              // empty
  EXPECT_EQ(rejected_field(json(42)), "shear[1]");
  EXPECT_EQ(rejected_field(json("")), "shear[1]");
  EXPECT_EQ(rejected_field(json::array()), "shear[1]");
}
