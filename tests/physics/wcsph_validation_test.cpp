// Validation of the boundary particles (Akinci 2012 terms, Adami 2012 wall particles and wall
// pressure) and the Becker & Teschner 2007 WCSPH solver (issue #5). Small scenes so the suite
// stays within a few minutes on two cores in Release.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

#include "sph/simulation.h"
#include "test_scenes.h"

namespace {

// A box block in a domain from the origin to domain_max.
std::unique_ptr<sph::Simulation> make(const std::string& domain_max, const std::string& block_min,
                                      const std::string& block_max, const std::string& params,
                                      int threads = 2, const std::string& extra = "") {
  return sph::test::simulation(
      sph::test::box_scene("0, 0, 0", domain_max, block_min, block_max, params, extra), threads);
}

constexpr const char* kWcsph = R"("solver": "wcsph_becker2007", "particle_spacing": 0.02)";

// The wall particles continue the fluid's seeding lattice, so a block that fills the domain
// starts at rest density everywhere: next to flat walls, along edges and in the corners.
TEST(Boundary, SeededLatticeStartsAtRestDensityAtWallsEdgesAndCorners) {
  auto sim = make("0.24, 0.3, 0.24", "0, 0, 0", "0.24, 0.3, 0.24",
                  std::string(kWcsph) + R"(, "gravity": [0, 0, 0], "time_step": 1e-6)");
  sim->step();
  const auto& p = sim->particles();
  ASSERT_EQ(p.size(), 12u * 15u * 12u);
  float lo = 2000, hi = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    lo = std::min(lo, p.density[i]);
    hi = std::max(hi, p.density[i]);
  }
  std::printf("[boundary] seeded densities %.3f .. %.3f\n", lo, hi);
  EXPECT_GT(lo, 999.0f);
  EXPECT_LT(hi, 1001.0f);
}

// The samples fill ceil(h / spacing) = 2 layers behind every wall and inside obstacles, their
// volumes adding up to the solid they stand for: the domain's shell, a box obstacle's outer
// cells (those inside the domain), a sphere's shells, and an overlap once.
TEST(Boundary, SampleVolumesAddUpToTheSolid) {
  const auto total = [](const sph::BoundaryModel& bm) {
    double v = 0;
    for (size_t b = 0; b < bm.size(); ++b) v += bm.volume()[b];
    return v;
  };
  const double s = 0.02, l = 2 * s;
  auto walls = make("0.5, 0.4, 0.2", "0, 0, 0", "0.1, 0.1, 0.1", kWcsph);
  walls->step();
  const double shell = (0.5 + 2 * l) * (0.4 + 2 * l) * (0.2 + 2 * l) - 0.5 * 0.4 * 0.2;
  EXPECT_NEAR(total(walls->boundary()), shell, 1e-6 * shell);

  // A 0.16 m cube (8 cells a side, 2-cell shell) with one face on the floor, and a sphere of
  // radius 0.05 (shells 0.05-0.03 and 0.03-0.01).
  auto solids =
      make("0.5, 0.4, 0.2", "0, 0, 0", "0.1, 0.1, 0.1", kWcsph, 2,
           R"(, "obstacles": [{"shape": "box", "min": [0.3, 0, 0], "max": [0.46, 0.16, 0.16]},
                           {"shape": "sphere", "center": [0.15, 0.25, 0.1], "radius": 0.05}])");
  solids->step();
  const double cube = std::pow(0.16, 3) - std::pow(0.16 - 2 * l, 3);
  const double sphere = 4.0 / 3.0 * std::numbers::pi * (std::pow(0.05, 3) - std::pow(0.01, 3));
  EXPECT_NEAR(total(solids->boundary()) - shell, cube + sphere, 1e-5 * (cube + sphere));

  // Overlaps count once: the same cube listed twice adds its volume once.
  auto twice =
      make("0.5, 0.4, 0.2", "0, 0, 0", "0.1, 0.1, 0.1", kWcsph, 2,
           R"(, "obstacles": [{"shape": "box", "min": [0.3, 0, 0], "max": [0.46, 0.16, 0.16]},
                          {"shape": "box", "min": [0.3, 0, 0], "max": [0.46, 0.16, 0.16]}])");
  twice->step();
  EXPECT_NEAR(total(twice->boundary()) - shell, cube, 1e-5 * cube);
}

TEST(Boundary, ObstaclesAreParsedAndKeepFluidOut) {
  const std::string obstacles =
      R"(, "obstacles": [{"shape": "box", "min": [0.2, 0, 0], "max": [0.26, 0.1, 0.12]},
                         {"shape": "sphere", "center": [0.08, 0.05, 0.06], "radius": 0.04}])";
  auto sim = make("0.5, 0.4, 0.12", "0, 0, 0", "0.16, 0.3, 0.12",
                  std::string(kWcsph) + R"(, "expected_max_speed": 2.5)", 2, obstacles);
  const auto inside = [&](const sph::ParticleState& p) {
    int count = 0;
    for (size_t i = 0; i < p.size(); ++i) {
      const double dx = p.x[i] - 0.08, dy = p.y[i] - 0.05, dz = p.z[i] - 0.06;
      if (dx * dx + dy * dy + dz * dz < 0.04 * 0.04 * 0.999) ++count;
      if (p.x[i] > 0.2 && p.x[i] < 0.26 && p.y[i] < 0.1) ++count;
    }
    return count;
  };
  EXPECT_EQ(inside(sim->particles()), 0);
  while (sim->time() < 0.5) {
    const auto& st = sim->step();
    ASSERT_FALSE(st.blew_up()) << "t " << sim->time();
  }
  EXPECT_EQ(inside(sim->particles()), 0);
  auto bad = sph::parse_scene(
      R"({"domain": {"min": [0,0,0], "max": [1,1,1]}, "blocks": [{"min": [0,0,0], "max": [0.2,0.2,0.2]}],
          "obstacles": [{"shape": "sphere", "center": [0.5,0.5,0.5]}]})",
      "bad");
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().field, "obstacles[0].radius");
}

TEST(Wcsph, SwitchingSolverKeepsTheParticleState) {
  auto sim = make("0.5, 0.4, 0.16", "0, 0, 0", "0.16, 0.24, 0.16",
                  R"("particle_spacing": 0.02, "stiffness": 900, "viscosity": 10)");
  for (int i = 0; i < 50; ++i) sim->step();
  const uint64_t before = sim->state_hash();
  const std::vector<sph::ParamUpdate> to_wcsph = {{"solver", std::string("wcsph_becker2007")}};
  auto r = sim->set_params(to_wcsph);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_FALSE(r.value().reset);
  EXPECT_EQ(sim->state_hash(), before);
  for (int i = 0; i < 50; ++i) ASSERT_FALSE(sim->step().blew_up());
  EXPECT_EQ(sim->params().solver, sph::SolverKind::kWcsphBecker2007);
}

// A small dam break: the average compression stays below 1%, and over 5 s no particle leaves.
TEST(Wcsph, DamBreakDensityErrorAndNoLeaks) {
  auto sim = make("0.5, 0.3, 0.08", "0, 0, 0", "0.12, 0.24, 0.08",
                  std::string(kWcsph) + R"(, "expected_max_speed": 2.5, "viscosity": 1)");
  double sum = 0, worst = 0;
  long steps = 0;
  while (sim->time() < 5.0) {
    const auto& st = sim->step();
    ASSERT_EQ(st.outside_count, 0u) << "t " << sim->time();
    ASSERT_EQ(st.nonfinite_count, 0u) << "t " << sim->time();
    const double c = sim->last_solver_info().avg_compression;
    sum += c, worst = std::max(worst, c), ++steps;
  }
  std::printf("[dam break wcsph] %ld steps, mean avg compression %.4f%%, worst step %.4f%%\n",
              steps, 100 * sum / steps, 100 * worst);
  EXPECT_LT(sum / steps, 0.01);
  EXPECT_LT(worst, 0.01);
  const auto& p = sim->particles();
  for (size_t i = 0; i < p.size(); ++i) {
    ASSERT_TRUE(p.x[i] >= 0 && p.x[i] <= 0.5 && p.y[i] >= 0 && p.y[i] <= 0.3 && p.z[i] >= 0 &&
                p.z[i] <= 0.08);
  }
}

// Surface tension on, no gravity: a cube of fluid relaxes toward a sphere. Aspect ratio =
// max |x - c|_2 / max |x - c|_inf: sqrt(3) for a cube, 1 for a sphere.
double aspect(const sph::ParticleState& p) {
  double c[3] = {0, 0, 0};
  for (size_t i = 0; i < p.size(); ++i) c[0] += p.x[i], c[1] += p.y[i], c[2] += p.z[i];
  for (double& v : c) v /= static_cast<double>(p.size());
  double r2 = 0, rinf = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    const double d[3] = {p.x[i] - c[0], p.y[i] - c[1], p.z[i] - c[2]};
    r2 = std::max(r2, d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    rinf = std::max({rinf, std::abs(d[0]), std::abs(d[1]), std::abs(d[2])});
  }
  return std::sqrt(r2) / rinf;
}

TEST(SurfaceTension, ZeroGravityCubeRelaxesTowardASphere) {
  const auto run = [](double gamma) {
    auto sim = make("0.6, 0.6, 0.6", "0.2, 0.2, 0.2", "0.4, 0.4, 0.4",
                    std::string(kWcsph) +
                        R"(, "gravity": [0, 0, 0], "expected_max_speed": 1, "viscosity": 2,
                            "surface_tension": )" +
                        std::to_string(gamma));
    const double start = aspect(sim->particles());
    while (sim->time() < 1.0) EXPECT_FALSE(sim->step().blew_up());
    return std::pair{start, aspect(sim->particles())};
  };
  const auto [start, with] = run(0.5);
  const auto [start0, without] = run(0.0);
  std::printf("[surface tension] aspect %.3f -> %.3f with gamma 0.5, -> %.3f without\n", start,
              with, without);
  EXPECT_NEAR(start, std::sqrt(3.0), 0.05);
  EXPECT_LT(with, start - 0.2);
  EXPECT_LT(with, without - 0.1);
}

// 1 vs 2 threads bitwise equal (enough particles that the simulation really uses two).
TEST(Wcsph, OneAndTwoThreadsHashEqual) {
  const auto hash = [](int threads) {
    auto sim = make("0.8, 0.5, 0.4", "0, 0, 0", "0.4, 0.3, 0.4",
                    std::string(kWcsph) + R"(, "surface_tension": 0.1, "xsph": 0.05)", threads);
    for (int i = 0; i < 40; ++i) sim->step();
    return std::pair{sim->state_hash(), sim->last_solver_info().avg_compression};
  };
  const auto one = hash(1), two = hash(2);
  EXPECT_EQ(one.first, two.first);
  EXPECT_EQ(one.second, two.second);
}

}  // namespace
