// LAMMPS/LIGGGHTS dump import (calibration/analysis/lammps_dump).
//
// tests/analysis/data/small.{local,atoms}.dump: 7 disks (r = 0.05) in a
// periodic unit box, 4 contacts at timestep 1000 written as LAMMPS
// `compute property/local patom1 patom2` + `compute pair/local fx fy fz`
// (force on the first atom), an extra frame at timestep 0 that has no particle
// frame. Expected, exactly (1e-9): the frame of timestep 1000 is taken; ids
// shifted by 1; pairs ordered so that alpha in [0,180): 0, 90, 0 (across the
// periodic x boundary) and 30 deg; f_n = 100, 50, 80, 60; f_t = 10, -5, 0, 6;
// the force is detected as acting on the first particle; the contact stress
// (Love-Weber, area 1) equals the hand sum of f (x) l; with the force taken on
// the wrong particle the same four pairs have f_n = 0 (attraction, clipped); a
// missing column is an InputError naming it, and fx given by its 1-based column
// index gives the snapshot of the named column exactly; a header integer that is not one
// (a negative count, a word for the timestep) is an InputError naming its item.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <numbers>
#include <string>

#include <unistd.h>

#include "microplast/analysis/lammps_dump.hpp"
#include "microplast/support/error.hpp"

using namespace microplast::analysis;

TEST(LammpsImport, SmallPeriodicDumpGivesTheHandComputedContacts) {
  const std::string dir = MICROPLAST_ANALYSIS_TEST_DATA;
  const LammpsImport r = import_lammps(dir + "/small.local.dump", dir + "/small.atoms.dump", LammpsImportOptions{});
  EXPECT_EQ(r.force_on, "first");
  ASSERT_EQ(r.contacts.contacts.size(), 4u);
  ASSERT_EQ(r.particles.size(), 7u);
  const double alpha[] = {0, 90, 0, 30}, fn[] = {100, 50, 80, 60}, ft[] = {10, -5, 0, 6};
  const std::int64_t ii[] = {0, 0, 4, 5}, jj[] = {1, 2, 3, 6};
  for (int k = 0; k < 4; ++k) {
    const auto& c = r.contacts.contacts[k];
    EXPECT_NEAR(c.alpha_deg, alpha[k], 1e-9) << k;
    EXPECT_NEAR(c.f_n, fn[k], 1e-9) << k;
    EXPECT_NEAR(c.f_t, ft[k], 1e-9) << k;
    EXPECT_EQ(c.id_i, ii[k]) << k;
    EXPECT_EQ(c.id_j, jj[k]) << k;
    EXPECT_NEAR(c.branch_length, k == 2 ? 0.07 : 0.09, 1e-12) << k;
  }
  EXPECT_EQ(r.contacts.meta.at("step"), "1000");
  EXPECT_EQ(r.contacts.meta.at("boundary"), "periodic");
  EXPECT_EQ(r.contacts.n_particles(), 7u);
  // Love-Weber: sigma_ab = sum f_a l_b (f on j, l = branch i->j), symmetrised, area 1.
  const double c30 = std::cos(std::numbers::pi / 6), s30 = std::sin(std::numbers::pi / 6);
  const double f[4][2] = {{100, 10}, {5, 50}, {80, 0}, {60 * c30 - 6 * s30, 60 * s30 + 6 * c30}};
  const double l[4][2] = {{0.09, 0}, {0, 0.09}, {0.07, 0}, {0.09 * c30, 0.09 * s30}};
  double sxx = 0, syy = 0, sxy = 0;
  for (int k = 0; k < 4; ++k) {
    sxx += f[k][0] * l[k][0];
    syy += f[k][1] * l[k][1];
    sxy += 0.5 * (f[k][0] * l[k][1] + f[k][1] * l[k][0]);
  }
  const double m = 0.5 * (sxx + syy), rad = std::hypot(0.5 * (sxx - syy), sxy);
  EXPECT_NEAR(r.contacts.number("sigma_1_contact"), m + rad, 1e-9);
  EXPECT_NEAR(r.contacts.number("sigma_3_contact"), m - rad, 1e-9);
  EXPECT_NEAR(r.contacts.number("sigma_xy_contact"), sxy, 1e-9);
  // sigma_1 / sigma_3 as the DEM's snapshots (walls' counterpart): the axis components, axial y
  EXPECT_NEAR(r.contacts.number("sigma_1"), syy, 1e-9);
  EXPECT_NEAR(r.contacts.number("sigma_3"), sxx, 1e-9);
  ASSERT_GT(std::abs(sxy), 1.0) << "premise: the hand case has a shear component, so axis and principal values differ";
}

TEST(LammpsImport, ForcesTakenOnTheWrongParticleFlipToAttractionAndAreClippedToZero) {
  const std::string dir = MICROPLAST_ANALYSIS_TEST_DATA;
  LammpsImportOptions o;
  o.force_on = "second";  // wrong on purpose: every normal force flips to attraction, clipped at 0
  const LammpsImport r = import_lammps(dir + "/small.local.dump", dir + "/small.atoms.dump", o);
  EXPECT_EQ(r.force_on, "second");
  ASSERT_EQ(r.contacts.contacts.size(), 4u);  // the same four pairs, in the same order
  const std::int64_t ii[] = {0, 0, 4, 5}, jj[] = {1, 2, 3, 6};
  for (int k = 0; k < 4; ++k) {
    const auto& c = r.contacts.contacts[k];
    EXPECT_EQ(c.f_n, 0.0) << k;
    EXPECT_EQ(c.id_i, ii[k]) << k;
    EXPECT_EQ(c.id_j, jj[k]) << k;
  }
}

TEST(LammpsImport, MissingColumnIsNamed) {
  const std::string dir = MICROPLAST_ANALYSIS_TEST_DATA;
  LammpsImportOptions o;
  o.fx = "c_force[1]";
  try {
    import_lammps(dir + "/small.local.dump", dir + "/small.atoms.dump", o);
    FAIL();
  } catch (const microplast::InputError& e) {
    EXPECT_EQ(e.field(), "c_force[1]");
  }
  // by 1-based index: the column of c_cf[1], so the same snapshot exactly
  const LammpsImport by_name = import_lammps(dir + "/small.local.dump", dir + "/small.atoms.dump", LammpsImportOptions{});
  LammpsImportOptions by_column;
  by_column.fx = std::to_string(3);  // (a literal here trips GCC 12's false -Wrestrict on string assignment)
  const LammpsImport by_index = import_lammps(dir + "/small.local.dump", dir + "/small.atoms.dump", by_column);
  ASSERT_EQ(by_index.contacts.contacts.size(), by_name.contacts.contacts.size());
  for (std::size_t k = 0; k < by_name.contacts.contacts.size(); ++k) {
    EXPECT_EQ(by_index.contacts.contacts[k].f_n, by_name.contacts.contacts[k].f_n) << k;
    EXPECT_EQ(by_index.contacts.contacts[k].f_t, by_name.contacts.contacts[k].f_t) << k;
    EXPECT_EQ(by_index.contacts.contacts[k].alpha_deg, by_name.contacts.contacts[k].alpha_deg) << k;
  }
}

TEST(LammpsImport, MalformedHeaderIntegerIsAnInputErrorNamingTheItem) {
  // A negative count and a non-number timestep: each an InputError naming its item and line
  // (before session 24: std::stoll's bare "stoll", or a count wrapped to a huge size).
  const std::string dir = MICROPLAST_ANALYSIS_TEST_DATA;
  const std::string local = ::testing::TempDir() + "/lammps_bad_" + std::to_string(::getpid()) + ".local.dump";
  const std::pair<const char*, const char*> cases[] = {
      {"ITEM: TIMESTEP\n1000\nITEM: NUMBER OF ENTRIES\n-4\n", "NUMBER"},
      {"ITEM: TIMESTEP\nlate\nITEM: NUMBER OF ENTRIES\n4\n", "TIMESTEP"}};
  for (const auto& [text, field] : cases) {
    std::ofstream(local) << text;
    try {
      import_lammps(local, dir + "/small.atoms.dump", LammpsImportOptions{});
      ADD_FAILURE() << "accepted: " << text;
    } catch (const microplast::InputError& e) {
      EXPECT_EQ(e.field(), field) << e.what();
      EXPECT_NE(std::string(e.what()).find("line "), std::string::npos) << e.what();
    }
  }
  std::remove(local.c_str());
}

TEST(LammpsImport, DisksWhoseAreaIsNotBelowTheBoxesAreRefusedNamingTheRadiusColumn) {
  // Since session 38 (a fuzz of the two dumps' numbers): the disks' area must be finite and below the box's, so
  // that the snapshot's void ratio e = (box - disks)/disks is a positive number. A radius of 1e300 gave e = nan,
  // refused only when the snapshot was written (exit 1); a diameter column read as the radius (here every
  // radius 0.25 in the unit box: 7 pi 0.0625 = 1.37 > 1) wrote e = -0.27. Expected: both an InputError of the
  // particle dump naming the radius column; the unchanged dump imports with e = (1 - 7 pi 0.05^2)/(7 pi 0.05^2)
  // to 1e-12.
  const std::string dir = MICROPLAST_ANALYSIS_TEST_DATA;
  std::ifstream in(dir + "/small.atoms.dump");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string atoms = ::testing::TempDir() + "/lammps_radius_" + std::to_string(::getpid()) + ".atoms.dump";
  for (const char* radius : {"1e300", "0.25"}) {
    std::string t = text;
    for (std::size_t at = t.find(" 0.05\n"); at != std::string::npos; at = t.find(" 0.05\n", at + 1))
      t.replace(at, 6, std::string(" ") + radius + "\n");
    std::ofstream(atoms) << t;
    try {
      import_lammps(dir + "/small.local.dump", atoms, LammpsImportOptions{});
      ADD_FAILURE() << "accepted radius " << radius;
    } catch (const microplast::InputError& e) {
      EXPECT_EQ(e.file(), atoms);
      EXPECT_EQ(e.field(), "radius");
      EXPECT_NE(std::string(e.what()).find("is not below the box's 1 m^2"), std::string::npos) << e.what();
    }
  }
  std::remove(atoms.c_str());
  const LammpsImport ok = import_lammps(dir + "/small.local.dump", dir + "/small.atoms.dump", LammpsImportOptions{});
  const double solid = 7 * std::numbers::pi * 0.05 * 0.05;
  EXPECT_NEAR(std::stod(ok.contacts.meta.at("e")), (1 - solid) / solid, 1e-12);
}

TEST(LammpsImport, APairTheLocalDumpListsTwiceIsRefusedNamingBothEntries) {
  // Since session 39: the local dump's frame with a fifth entry "2 1 100 10 0", the first entry's pair {1, 2} with
  // the ids swapped. Two disks touch at one point; the pair counted twice in N(alpha), Z and the contact stress.
  // Expected: an InputError of the local dump naming the two id columns and exactly "entries 1 and 5 both hold the
  // pair {1, 2}" (the dump's ids, before id_offset).
  const std::string dir = MICROPLAST_ANALYSIS_TEST_DATA;
  std::ifstream in(dir + "/small.local.dump");
  std::string t((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string four = "ENTRIES\n4\n", last = "6 7 -48.9615242270663 -35.1961524227066 0";
  ASSERT_NE(t.find(four), std::string::npos);
  ASSERT_NE(t.find(last), std::string::npos);
  t.replace(t.find(four), four.size(), "ENTRIES\n5\n");
  t.replace(t.find(last), last.size(), last + "\n2 1 100 10 0");
  const std::string local = ::testing::TempDir() + "/lammps_pair_" + std::to_string(::getpid()) + ".local.dump";
  std::ofstream(local) << t;
  try {
    import_lammps(local, dir + "/small.atoms.dump", LammpsImportOptions{});
    ADD_FAILURE() << "a pair listed twice was imported";
  } catch (const microplast::InputError& e) {
    EXPECT_EQ(e.file(), local);
    EXPECT_EQ(e.field(), "c_cp[1],c_cp[2]");
    EXPECT_NE(std::string(e.what()).find("entries 1 and 5 both hold the pair {1, 2}"), std::string::npos) << e.what();
  }
  std::remove(local.c_str());
}

TEST(LammpsImport, AnIdThatIsNotAnIntegerIsRefusedNamingItsColumnAndEntry) {
  // Since session 39 (the dump fuzz): ids were rounded with llround, so the local dump's id 2.5 in its frame's
  // first entry became 3 without a word, and llround of 1e300 is not defined. Expected: an InputError naming the
  // dump, the id column and exactly "entry 1: the id 2.5 is not an integer below 2^53" (the local dump's second
  // id) or "entry 3: the id 1e+300 ..." (the particle dump's third atom).
  const std::string dir = MICROPLAST_ANALYSIS_TEST_DATA;
  const auto text = [](const std::string& f) {
    std::ifstream in(f);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  };
  const auto replaced = [](std::string t, const std::string& from, const std::string& to) {
    const auto at = t.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    return at == std::string::npos ? t : t.replace(at, from.size(), to);
  };
  const std::string tmp = ::testing::TempDir() + "/lammps_id_" + std::to_string(::getpid());
  const std::string local = tmp + ".local.dump", atoms = tmp + ".atoms.dump";
  std::ofstream(local) << replaced(text(dir + "/small.local.dump"), "1 2 -100", "1 2.5 -100");
  std::ofstream(atoms) << replaced(text(dir + "/small.atoms.dump"), "\n3 1 0.5 0.59", "\n1e300 1 0.5 0.59");
  const struct { std::string local, atoms, file, field, message; } cases[] = {
      {local, dir + "/small.atoms.dump", local, "c_cp[2]", "entry 1: the id 2.5 is not an integer below 2^53"},
      {dir + "/small.local.dump", atoms, atoms, "id", "entry 3: the id 1e+300 is not an integer below 2^53"}};
  for (const auto& c : cases) {
    try {
      import_lammps(c.local, c.atoms, LammpsImportOptions{});
      ADD_FAILURE() << "accepted: " << c.message;
    } catch (const microplast::InputError& e) {
      EXPECT_EQ(e.file(), c.file);
      EXPECT_EQ(e.field(), c.field);
      EXPECT_NE(std::string(e.what()).find(c.message), std::string::npos) << e.what();
    }
  }
  std::remove(local.c_str());
  std::remove(atoms.c_str());
}
