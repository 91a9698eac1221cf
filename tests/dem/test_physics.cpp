// Physics of the DEM kernels and integrator on tiny systems.
//  - Two-disk normal impact (linear spring-dashpot, no tension): restitution and
//    contact duration against the closed form, tolerance 0.5 % (dt = 0.002 dt_c).
//  - Stability limit: a disk between two walls (z = 2) stays bounded at 0.97 x the
//    computed explicit limit (kick damped below 1e-6 m/s) and keeps a growing period-2
//    oscillation (> 1e-2 m/s, bounded by contact opening) at 1.2 x; implicit: stable at 1.2 x.
//  - Stick/slip of a disk (rotation locked) on a wall: below tan(phi_mu) it stops
//    (|v| < 1e-6 m/s), above it slides with a = g (tan(beta) - mu) (1 % of the difference).
//  - Energy without damping and friction: drift of E = K + U below 0.2 % over 200k steps.
//  - Packings: read back what was written (bit-exact x y r), generation reproducible by seed;
//    two disks closer than (r_i + r_j)/2 refused naming both lines (periodic: minimum image),
//    0.51 (r_i + r_j) accepted; generation errors name the given file and the scenario field.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <numbers>
#include <random>
#include <sstream>
#include <string>

#include "microplast/dem/packing.hpp"
#include "microplast/dem/simulation.hpp"
#include "dem_test_support.hpp"
#include "microplast/support/error.hpp"

using namespace microplast::dem;
using microplast::InputError;

namespace {
constexpr double kPi = std::numbers::pi;

Material frictionless(double damping_scale, DampingScheme scheme) {
  Material m;
  m.damping_scale = damping_scale;
  m.scheme = scheme;
  m.contact.friction = 0.0;
  m.wall_friction = 0.0;
  return m;
}

// Closed form for m_eff x'' = -k x - c x' with f = k x + c x' >= 0 (contact ends when f = 0):
// x = v0/wd e^{-zeta w t} sin(wd t); f = 0 at tan(wd t) = -2 zeta sqrt(1-zeta^2)/(1-2 zeta^2).
struct Impact { double duration, restitution; };
Impact closed_form(double k, double c, double meff, double v0) {
  const double w = std::sqrt(k / meff), zeta = c / (2 * std::sqrt(k * meff));
  const double wd = w * std::sqrt(1 - zeta * zeta);
  double phase = std::atan2(2 * zeta * std::sqrt(1 - zeta * zeta), 1 - 2 * zeta * zeta);
  const double tc = (kPi - phase) / wd;
  const double xdot = v0 / wd * std::exp(-zeta * w * tc) * (wd * std::cos(wd * tc) - zeta * w * std::sin(wd * tc));
  const double x = v0 / wd * std::exp(-zeta * w * tc) * std::sin(wd * tc);
  // the disks still overlap by x when the force vanishes and separate freely at -xdot:
  // overlap lasts tc + x / (-xdot)
  return {tc + x / (-xdot), -xdot / v0};
}

Impact simulate_impact(DampingScheme scheme, double zeta, double dt_factor) {
  const double r = 0.0025, v0 = 0.5;
  Material mat = frictionless(1.0, scheme);
  const double m = mat.density * kPi * r * r, meff = 0.5 * m;
  const double c = zeta * 2 * std::sqrt(mat.contact.k_n * meff);
  mat.eta_n = c;
  mat.eta_s = 0.0;
  const double dt = dt_factor * critical_time_step(mat, r);
  Simulation sim;
  sim.init({0.0, 2 * r + 1e-5}, {0.0, 0.0}, {r, r}, Box{-1, 1, -1, 1}, Boundary::walls, mat, dt, 0.2 * r, 1);
  sim.set_velocity(0, v0 / 2, 0, 0);
  sim.set_velocity(1, -v0 / 2, 0, 0);
  std::int64_t contact_steps = 0;  // steps with overlap (the force may be cut to 0 before it ends)
  bool started = false;
  for (int s = 0; s < 2000000; ++s) {
    sim.step(1);
    const bool touching = sim.measures().contacts > 0;
    if (touching) { started = true; ++contact_steps; }
    if (started && !touching) break;
  }
  const auto p = sim.particles();
  return {static_cast<double>(contact_steps) * dt, (p[1].vx - p[0].vx) / v0};
}
}  // namespace

TEST(DemContact, TwoDiskImpactRestitutionAndDurationMatchClosedForm) {
  const double zeta = 0.3, r = 0.0025;
  Material mat;
  const double meff = 0.5 * mat.density * kPi * r * r;
  const Impact ref = closed_form(mat.contact.k_n, zeta * 2 * std::sqrt(mat.contact.k_n * meff), meff, 0.5);
  for (auto scheme : {DampingScheme::explicit_, DampingScheme::implicit}) {
    const Impact got = simulate_impact(scheme, zeta, 0.002);
    EXPECT_NEAR(got.restitution, ref.restitution, 0.005 * ref.restitution) << "scheme " << static_cast<int>(scheme);
    EXPECT_NEAR(got.duration, ref.duration, 0.005 * ref.duration) << "scheme " << static_cast<int>(scheme);
  }
  // the textbook value without the no-tension cut: e = exp(-zeta pi / sqrt(1 - zeta^2)) is smaller
  EXPECT_GT(ref.restitution, std::exp(-zeta * kPi / std::sqrt(1 - zeta * zeta)));
}

TEST(DemContact, UndampedImpactIsElasticWithHalfPeriodDuration) {
  const Impact got = simulate_impact(DampingScheme::explicit_, 0.0, 0.002);
  Material mat;
  const double r = 0.0025, meff = 0.5 * mat.density * kPi * r * r;
  EXPECT_NEAR(got.restitution, 1.0, 1e-3);
  EXPECT_NEAR(got.duration, kPi * std::sqrt(meff / mat.contact.k_n), 0.005 * kPi * std::sqrt(meff / mat.contact.k_n));
}

TEST(DemContact, CriticalStepFormulaLimits) {
  EXPECT_DOUBLE_EQ(critical_omega_dt(0, 0), 2.0);                       // undamped central differences
  EXPECT_NEAR(critical_omega_dt(1.0, 0), 2 * (std::sqrt(2.0) - 1), 1e-12);  // explicit dashpot
  EXPECT_GT(critical_omega_dt(2.56, 2.56), 2.0);                        // implicit dashpot: never below undamped
}

namespace {
// disk between a left and a right wall, both at rest, initial overlap on both: z = 2 star.
double max_speed_between_walls(const Material& mat, double dt, int steps) {
  const double r = 0.0025;
  Simulation sim;
  sim.init({0.0}, {0.0}, {r}, Box{-r + 1e-6, r - 1e-6, -1, 1}, Boundary::walls, mat, dt, 0.1 * r, 1);
  sim.set_velocity(0, 0.01, 0, 0);
  // speed after `steps`: a stable scheme has damped the 0.01 m/s kick out; an unstable one
  // grows a period-2 oscillation, bounded only by the contacts opening (no tension)
  double vmax = 0;
  for (int s = 0; s < steps; ++s) sim.step(1);
  for (int s = 0; s < 10; ++s) {
    sim.step(1);
    vmax = std::max(vmax, std::fabs(sim.particles()[0].vx));
  }
  return vmax;
}
}  // namespace

TEST(DemContact, ExplicitDashpotStabilityLimitIsSharp) {
  // Table 1 dashpots, explicit: the z = 2 star (k = 2 k_n, c = 2 eta_n on a 5 mm disk)
  Material mat;
  mat.scheme = DampingScheme::explicit_;
  const double r = 0.0025, m = mat.density * kPi * r * r;
  const double w = std::sqrt(2 * mat.contact.k_n / m), zeta = 2 * mat.eta_n / (2 * m * w);
  const double dt_lim = critical_omega_dt(zeta, 0) / w;
  EXPECT_LT(max_speed_between_walls(mat, 0.97 * dt_lim, 50000), 1e-6);
  EXPECT_GT(max_speed_between_walls(mat, 1.2 * dt_lim, 50000), 1e-2);
  // the same dt is stable with the implicit dashpot
  mat.scheme = DampingScheme::implicit;
  EXPECT_LT(max_speed_between_walls(mat, 1.2 * dt_lim, 50000), 1e-6);
  // and the program's own limit for Table 1 (z = 4) is below 0.1 dt_c with explicit dashpots, above with implicit
  Material ex;
  ex.scheme = DampingScheme::explicit_;
  const double dt01 = 0.1 * critical_time_step(ex, r);
  EXPECT_LT(stability_limit(ex, r, 0.0045, 4).dt_max, dt01);
  Material im;
  EXPECT_GT(stability_limit(im, r, 0.0045, 4).dt_max, dt01);
}

namespace {
// disk resting on the bottom wall, rotation locked, body force at angle beta from the wall normal
double sliding_acceleration(double tan_beta, double mu, double* final_speed) {
  const double r = 0.0025, g = 9.81;
  Material mat;
  mat.wall_friction = mu;
  mat.contact.friction = mu;
  Simulation sim;
  const double dt = 0.1 * critical_time_step(mat, r);
  const double m = mat.density * kPi * r * r;
  const double overlap = m * g / mat.contact.k_n;
  sim.init({0.0}, {r - overlap}, {r}, Box{-1, 1, 0, 1}, Boundary::walls, mat, dt, 0.1 * r, 1);
  sim.set_rotation_locked(true);
  sim.set_gravity(g * tan_beta, -g);  // normal load m g, tangential m g tan(beta)
  sim.step(20000);
  const double v1 = sim.particles()[0].vx;
  sim.step(20000);
  const double v2 = sim.particles()[0].vx;
  *final_speed = std::fabs(v2);
  return (v2 - v1) / (20000 * dt);
}
}  // namespace

TEST(DemContact, StickSlipThresholdOnWallAtTanPhiMu) {
  const double mu = std::tan(16.0 * kPi / 180.0), g = 9.81;
  double v = 0;
  const double a_stick = sliding_acceleration(0.98 * mu, mu, &v);
  EXPECT_LT(v, 1e-6);
  EXPECT_NEAR(a_stick, 0.0, 1e-4);
  const double a_slide = sliding_acceleration(1.05 * mu, mu, &v);
  EXPECT_NEAR(a_slide, g * (1.05 * mu - mu), 0.01 * g * 0.05 * mu);
}

TEST(DemEnergy, ConservedWithoutDampingAndFriction) {
  // 80 disks (5 and 9 mm) in a periodic cell at solid fraction 0.45, random velocities 1 m/s
  GenerationOptions o;
  o.n_particles = 80;
  o.solid_fraction = 0.45;
  o.seed = 3;
  Packing p = generate_specimen(o);
  Material mat = frictionless(0.0, DampingScheme::explicit_);
  const double dt = 0.05 * critical_time_step(mat, 0.0025);
  Simulation sim;
  sim.init(p.x, p.y, p.r, p.box, Boundary::periodic, mat, dt, 0.0005, 1);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  for (std::int32_t i = 0; i < 80; ++i) sim.set_velocity(i, u(rng), u(rng), 0.0);
  sim.step(2000, true);
  auto energy = [&] { return sim.measures().kinetic_energy + sim.measures().elastic_energy; };
  // average over a window to remove the O(dt^2) leapfrog oscillation
  auto window = [&] {
    double e = 0;
    for (int k = 0; k < 50; ++k) { sim.step(20, true); e += energy(); }
    return e / 50;
  };
  const double e0 = window();
  sim.step(200000);
  const double e1 = window();
  EXPECT_GT(sim.rebuilds(), 10);
  EXPECT_NEAR(e1, e0, 2e-3 * e0);
}

TEST(DemPacking, WriteReadRoundTripAndSeededGeneration) {
  GenerationOptions o;
  o.n_particles = 300;
  o.seed = 11;
  const Packing a = generate_specimen(o), b = generate_specimen(o);
  ASSERT_EQ(a.x.size(), 300u);
  EXPECT_EQ(a.x, b.x);
  EXPECT_EQ(a.r, b.r);
  o.seed = 12;
  const Packing c = generate_specimen(o);
  EXPECT_NE(a.x, c.x);
  // 3:2 by area of 5 and 9 mm disks: n_large = round(n / (1 + 1.5 * 81/25))
  const auto n_large = std::count(a.r.begin(), a.r.end(), 0.0045);
  EXPECT_EQ(n_large, std::lround(300.0 / (1 + 1.5 * 81.0 / 25.0)));
  Simulation sim;
  sim.init(a.x, a.y, a.r, a.box, Boundary::walls, Material{}, 1e-7, 0.0005, 1);
  // unique per test process: ctest may run two suites (or builds) at once
  const auto path = test::fresh_tmpdir("DemPacking", "roundtrip") / "packing.txt";
  write_packing(path, sim);
  const Packing back = read_packing(path);
  EXPECT_EQ(back.x, a.x);
  EXPECT_EQ(back.y, a.y);
  EXPECT_EQ(back.r, a.r);
  EXPECT_EQ(back.boundary, Boundary::walls);
  EXPECT_DOUBLE_EQ(back.box.xhi, a.box.xhi);
  std::filesystem::remove_all(path.parent_path());
}

TEST(DemPacking, DisksCloserThanHalfTheirRadiiAreRefusedNamingBothLinesAndJustFartherPass) {
  // check_disk_overlaps (read_packing): a pair whose centre distance is below (r_i + r_j)/2 is an
  // InputError naming the file, the later line as the field and the earlier line and the distance
  // in the message; at 0.51 (r_i + r_j) the packing passes (its overlap, 49 % of the radii sum, is
  // absurd for a DEM packing but not a degenerate contact). Periodic packings are checked with
  // minimum images, walls packings without. A 40 000-disk lattice whose neighbours overlap by
  // 0.1 % passes (only acceptance is asserted here, not the grid's speed: 2e6 disks took 0.64 s
  // by hand in session 25).
  const auto dir = test::fresh_tmpdir("DemPacking", "overlaps");
  auto write = [&](const std::string& name, const std::string& text) {
    const auto p = dir / name;
    std::ofstream(p) << text;
    return p;
  };
  const auto deep = write("deep.txt", "# box 0 1 0 1\n# boundary walls\n0.5 0.5 0.0045\n0.3 0.3 0.0025\n0.5 0.5034 0.0025\n");
  try {
    read_packing(deep);
    FAIL() << "0.49 (r_i + r_j) was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), deep.string());
    EXPECT_EQ(e.field(), "line 5");
    EXPECT_NE(std::string(e.what()).find("overlaps the disk of line 3 by more than half: centre distance 0.0034 m < "
                                         "(r_i + r_j)/2 = 0.0035 m"), std::string::npos) << e.what();
  }
  EXPECT_NO_THROW(read_packing(write("ok.txt", "# box 0 1 0 1\n# boundary walls\n0.5 0.5 0.0045\n0.5 0.50357 0.0025\n")));
  // 0.49 (r_i + r_j) through the periodic edge: refused when periodic; between walls (since
  // session 31) refused too, by the wall check: the disk of line 3 is 0.48 of its radius from the
  // left wall (any pair closer than (r_i + r_j)/2 through an edge has a disk closer than r/2 to its
  // wall; until session 31 accepted between walls)
  const std::string pair = "# box 0 1 0 1\n0.0012 0.5 0.0025\n0.5 0.5 0.0025\n0.99875 0.5 0.0025\n";
  auto wall_refusal = [](const std::filesystem::path& f, const PackingRun& run) {
    try {
      read_packing(f, run);
    } catch (const InputError& e) {
      return std::string(e.field()) + ": " + e.what();
    }
    return std::string("accepted");
  };
  const auto edge_walls = write("edge_walls.txt", "# boundary walls\n" + pair);
  EXPECT_NE(wall_refusal(edge_walls, {}).find("line 3: "), std::string::npos) << wall_refusal(edge_walls, {});
  EXPECT_NE(wall_refusal(edge_walls, {}).find("overlaps the left (xlo) wall"), std::string::npos);
  EXPECT_THROW(read_packing(write("edge_periodic.txt", "# boundary periodic\n" + pair)), InputError);
  // a file without '# boundary' takes the run's: walls for microplast-dem, periodic for the bench;
  // the run's own boundary (specimen.boundary) wins over the file's
  const auto edge_unknown = write("edge_unknown.txt", pair);
  EXPECT_NE(wall_refusal(edge_unknown, {}).find("left (xlo) wall"), std::string::npos);
  EXPECT_NE(wall_refusal(edge_unknown, {std::nullopt, Boundary::periodic}).find("across the periodic boundary"), std::string::npos);
  EXPECT_NE(wall_refusal(edge_walls, {Boundary::periodic}).find("across the periodic boundary"), std::string::npos);
  EXPECT_NE(wall_refusal(dir / "edge_periodic.txt", {Boundary::walls}).find("left (xlo) wall"), std::string::npos);
  const std::string apart = "# box 0 1 0 1\n0.2 0.5 0.0025\n0.5 0.5 0.0025\n";
  EXPECT_EQ(read_packing(write("apart_unknown.txt", apart)).boundary, Boundary::walls);
  EXPECT_EQ(read_packing(dir / "apart_unknown.txt", {std::nullopt, Boundary::periodic}).boundary, Boundary::periodic);
  EXPECT_EQ(read_packing(write("apart_periodic.txt", "# boundary periodic\n" + apart), {Boundary::walls}).boundary,
            Boundary::walls);
  // a centre outside the box: refused between walls whatever the file says, accepted periodic
  const auto outside = write("outside.txt", "# box 0 1 0 1\n# boundary periodic\n0.5 0.5 0.0025\n1.2 0.5 0.0025\n");
  EXPECT_NO_THROW(read_packing(outside));
  try {
    read_packing(outside, {Boundary::walls});
    FAIL() << "a centre at x = 1.2 in a box [0, 1] was accepted between walls";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), outside.string());
    EXPECT_EQ(e.field(), "line 4");
    EXPECT_NE(std::string(e.what()).find("outside the '# box' of a packing run between walls (the file says periodic)"),
              std::string::npos) << e.what();
  }
  std::ostringstream lattice;
  lattice << "# box 0 1 0 1\n# boundary periodic\n" << std::setprecision(17);
  for (int i = 0; i < 200; ++i)
    for (int k = 0; k < 200; ++k) lattice << (i + 0.5) * 0.005 << " " << (k + 0.5) * 0.005 << " 0.0025025\n";
  const Packing big = read_packing(write("lattice.txt", lattice.str()));
  EXPECT_EQ(big.x.size(), 40000u);
  EXPECT_EQ(big.line.front(), 3u);
  std::filesystem::remove_all(dir);
}

TEST(DemPacking, ADiskMoreThanHalfItsRadiusThroughAWallIsRefusedBetweenWallsNamingTheLine) {
  // Between walls a disk's centre must lie at least r/2 inside every wall of the '# box' (the
  // disk-disk limit of check_disk_overlaps, centre distance >= (r_i + r_j)/2, with the wall as the
  // other disk). Expected: r = 2.5 mm at 0.1 mm from the left wall (96 % of its radius through it,
  // the audit's packing: its 50 kPa hold's first row read 5.6 MPa), and at 1.2 mm from the top wall
  // (0.48 r), refused naming the file, the line and the wall; at 1.3 mm (0.52 r) accepted; the first
  // file run periodic (no walls) accepted. Until session 31 only the centre had to lie in the box.
  const auto dir = test::fresh_tmpdir("DemPacking", "wall_overlap");
  const auto left = dir / "left.txt", top = dir / "top.txt", ok = dir / "ok.txt";
  std::ofstream(left) << "# box 0 1 0 1\n# boundary walls\n0.5 0.5 0.0025\n0.0001 0.3 0.0025\n";
  std::ofstream(top) << "# box 0 1 0 1\n# boundary walls\n0.5 0.5 0.0025\n0.5 0.2 0.0025\n0.4 0.9988 0.0025\n";
  std::ofstream(ok) << "# box 0 1 0 1\n# boundary walls\n0.5 0.5 0.0025\n0.0013 0.3 0.0025\n0.4 0.9987 0.0025\n";
  try {
    read_packing(left);
    ADD_FAILURE() << "a disk 96 % of its radius through the left wall was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), left.string());
    EXPECT_EQ(e.field(), "line 4");
    EXPECT_NE(std::string(e.what()).find("overlaps the left (xlo) wall of the '# box' by more than half its radius: "
                                         "centre 0.0001 m from the wall < r/2 = 0.00125 m"), std::string::npos) << e.what();
  }
  try {
    read_packing(top);
    ADD_FAILURE() << "a disk 0.48 r from the top wall was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "line 5");
    EXPECT_NE(std::string(e.what()).find("top (yhi) wall"), std::string::npos) << e.what();
  }
  EXPECT_NO_THROW(read_packing(ok));
  EXPECT_NO_THROW(read_packing(left, {Boundary::periodic}));
  std::filesystem::remove_all(dir);
}

TEST(DemPacking, BoxAndBoundaryHeadersHoldExactlyTheirValues) {
  // Since session 38 (a fuzz of the packing file's lines): a '# box' whose area is not a finite number (the
  // walls 1e300 m apart: accepted, the run blew up at its first time-series row with e = inf), a fifth number on
  // the box line (dropped) and a second word on the boundary line ('walls periodic' read as walls) are refused
  // naming the header's line. Text after the numbers (the bench packing's "(xlo xhi ylo yhi, m)") and a
  // parenthesized comment after the boundary word still read.
  const auto dir = test::fresh_tmpdir("DemPacking", "headers");
  const std::string disks = "0.5 0.5 0.0025\n0.4 0.4 0.0025\n";
  const auto refused = [&](const std::string& name, const std::string& header, const std::string& field,
                           const std::string& part) {
    const auto f = dir / name;
    std::ofstream(f) << header << disks;
    try {
      read_packing(f);
      ADD_FAILURE() << "accepted: " << header;
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), f.string());
      EXPECT_EQ(e.field(), field);
      EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
    }
  };
  refused("huge.txt", "# box 0 1e300 0 1e300\n", "box (line 1)", "the box's area (xhi - xlo)(yhi - ylo) is not a finite number");
  refused("fifth.txt", "# box 0 1 0 1 7\n", "box (line 1)", "a value after yhi ('7'); a box line holds exactly four numbers");
  refused("two_words.txt", "# box 0 1 0 1\n# boundary walls periodic\n", "boundary (line 2)",
          "expected 'walls' or 'periodic', got 'walls periodic'");
  const auto ok = dir / "ok.txt";
  std::ofstream(ok) << "# box = 0 1 0 1  (xlo xhi ylo yhi, m)\n# boundary periodic (as LAMMPS wrote it)\n" << disks;
  const Packing p = read_packing(ok);
  EXPECT_EQ(p.box.xhi, 1.0);
  EXPECT_EQ(p.boundary, Boundary::periodic);
  std::filesystem::remove_all(dir);
}

TEST(DemPacking, GenerationErrorsNameTheGivenFileAndTheScenarioField) {
  // Expected: generate_specimen's InputErrors carry the file it is given (the scenario file) and
  // the scenario's field names (before: file "specimen", fields "n_particles", "solid_fraction").
  GenerationOptions o;
  // The allowed range is the scenario's, [2, 2000000] (kMinParticles, kMaxParticles; before
  // session 26 the generator said "[1, inf)").
  for (const std::int64_t n : {std::int64_t{0}, std::int64_t{1}, kMaxParticles + 1}) {
    o.n_particles = n;
    try {
      generate_specimen(o, "my.json");
      FAIL() << n;
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), "my.json");
      EXPECT_EQ(e.field(), "specimen.n_particles");
      EXPECT_NE(std::string(e.what()).find("outside the allowed range [2, 2000000]"), std::string::npos) << e.what();
    }
  }
  o.n_particles = 4;
  o.d_large = o.d_small;
  o.solid_fraction = 0.5;
  o.seed = 2;
  try {
    generate_specimen(o, "my.json");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "my.json");
    EXPECT_EQ(e.field(), "specimen.generation_solid_fraction");
  }
  // a box narrower than its largest disk (session 25: that disk was placed across the walls):
  // 100 disks at 1 m : 1e-4 m give a box about 4e-4 m high, below d_large = 0.009 m
  GenerationOptions thin;
  thin.n_particles = 100;
  thin.width = 1.0;
  thin.height = 1e-4;
  try {
    generate_specimen(thin, "my.json");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "my.json");
    EXPECT_EQ(e.field(), "specimen.height");
    EXPECT_NE(std::string(e.what()).find("narrower than its largest disk"), std::string::npos) << e.what();
  }
  thin.width = 1e-4;
  thin.height = 1.0;
  try {
    generate_specimen(thin, "my.json");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "specimen.width");
  }
  // the presets' box (0.53 : 0.36) passes down to the smallest specimen, 2 (small) disks
  GenerationOptions small;
  small.n_particles = 2;
  EXPECT_EQ(generate_specimen(small, "my.json").x.size(), 2u);
}
