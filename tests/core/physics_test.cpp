// Physical invariants of the Müller 2003 solver.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "sph/simulation.h"
#include "test_scenes.h"

namespace {

using sph::test::simulation;

// Interior particles of a resting lattice at the scene spacing have density ~rho0, because the
// mass is rho0 * spacing^3.
TEST(Physics, RestingLatticeInteriorDensityIsRestDensity) {
  auto scene = sph::test::box_scene("-1,-1,-1", "1,1,1", "0,0,0", "0.32,0.32,0.32",
                                    R"("particle_spacing": 0.02, "gravity": [0,0,0])");
  auto sim = simulation(scene);
  sim->step();
  const auto& p = sim->particles();
  const double h = sim->params().smoothing_length();
  int interior = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    const bool inside = p.x[i] > h && p.x[i] < 0.32 - h && p.y[i] > h && p.y[i] < 0.32 - h &&
                        p.z[i] > h && p.z[i] < 0.32 - h;
    if (!inside) continue;
    ++interior;
    EXPECT_NEAR(p.density[i] / 1000.0, 1.0, 0.02) << "slot " << i;
  }
  EXPECT_GT(interior, 500);
  // Neighbours within h at spacing h/2: about 4/3 pi 2^3 - 1 = 32 inside the block.
  EXPECT_GT(sim->last_stats().avg_neighbors, 15.0);
}

// Pair forces are antisymmetric, so with gravity off and no wall contact total momentum is
// conserved to rounding.
TEST(Physics, RandomBlobConservesMomentum) {
  auto scene = sph::test::box_scene("-10,-10,-10", "10,10,10", "0,0,0", "0.3,0.3,0.3",
                                    R"("particle_spacing": 0.02, "gravity": [0,0,0],
                                       "viscosity": 2.0, "time_step": 0.0002)");
  auto sim = simulation(scene);
  // Perturb the lattice and give random velocities, so pressure and viscosity both act.
  {
    auto& p = const_cast<sph::ParticleState&>(sim->particles());
    std::mt19937 rng(1);
    std::uniform_real_distribution<float> u(-1, 1);
    for (size_t i = 0; i < p.size(); ++i) {
      p.x[i] += 0.004f * u(rng);
      p.y[i] += 0.004f * u(rng);
      p.z[i] += 0.004f * u(rng);
      p.vx[i] = u(rng);
      p.vy[i] = u(rng);
      p.vz[i] = u(rng);
    }
  }
  const auto momentum = [&] {
    double m[3] = {0, 0, 0}, scale = 0;
    const auto& p = sim->particles();
    for (size_t i = 0; i < p.size(); ++i) {
      m[0] += p.vx[i];
      m[1] += p.vy[i];
      m[2] += p.vz[i];
      scale += std::abs(p.vx[i]) + std::abs(p.vy[i]) + std::abs(p.vz[i]);
    }
    return std::array<double, 4>{m[0], m[1], m[2], scale};
  };
  const auto before = momentum();
  double accel_scale = 0;
  for (int s = 0; s < 20; ++s) {
    sim->step();
    const auto& p = sim->particles();
    for (size_t i = 0; i < p.size(); ++i) accel_scale += std::abs(p.ax[i]) * 2e-4;
  }
  const auto after = momentum();
  // The forces are large (accel_scale, the summed |dv|); the net change is rounding.
  ASSERT_GT(accel_scale, 10.0);
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(after[a], before[a], 1e-5 * accel_scale) << "axis " << a;
  }
}

// A lone particle has no neighbours: symplectic Euler gives v_n = v0 + n g dt and
// y_n = y0 + n v0 dt + g dt^2 n (n + 1) / 2.
TEST(Physics, FreeFallFollowsSymplecticEuler) {
  auto scene = sph::test::box_scene("-100,-100,-100", "100,100,100", "0,0,0", "0.02,0.02,0.02",
                                    R"("particle_spacing": 0.02, "time_step": 0.001)");
  auto sim = simulation(scene, 1);
  ASSERT_EQ(sim->particles().size(), 1u);
  const double y0 = sim->particles().y[0], g = -9.81, dt = 0.001;
  const int n = 1000;
  for (int i = 0; i < n; ++i) sim->step();
  const double y = y0 + g * dt * dt * n * (n + 1) / 2.0;
  EXPECT_NEAR(sim->particles().vy[0], g * dt * n, 1e-4);
  EXPECT_NEAR(sim->particles().y[0], y, 1e-4 * std::abs(y - y0));
  EXPECT_DOUBLE_EQ(sim->time(), n * dt);
}

// velocity_damping zeta: a lone falling particle follows v_n = f v_{n-1} + f g dt with
// f = exp(-zeta dt) (the drag applies after each step), so it reaches the terminal speed
// f g dt / (1 - f) ~ g / zeta; with zeta = 0 it is the plain free fall above.
TEST(Physics, VelocityDampingDecaysTowardTerminalSpeed) {
  auto scene = sph::test::box_scene("-100,-100,-100", "100,100,100", "0,0,0", "0.02,0.02,0.02",
                                    R"("particle_spacing": 0.02, "time_step": 0.001,
                                       "velocity_damping": 10)");
  auto sim = simulation(scene, 1);
  const double g = -9.81, dt = 0.001, f = std::exp(-10.0 * dt);
  double v = 0;
  for (int i = 0; i < 2000; ++i) {
    sim->step();
    v = f * (v + g * dt);
  }
  EXPECT_NEAR(sim->particles().vy[0], v, 1e-4 * std::abs(v));
  // After 2 s = 20 / zeta the particle falls at the terminal speed.
  EXPECT_NEAR(sim->particles().vy[0], f * g * dt / (1 - f), 1e-4);
  const std::vector<sph::ParamUpdate> bad = {{"velocity_damping", -1.0}};
  EXPECT_FALSE(sim->set_params(bad).ok());
}

// A settled column: pressure grows linearly with depth. Müller's symmetrised pressure force
// (eq. 10), -sum m (p_i + p_j) / (2 rho_j) grad W, is -grad(p) / 2 in the continuum limit (the
// p_i term vanishes, the difference term carries the 1/2), so equilibrium holds p / 2 = rho g d:
// the state-equation pressure is twice the hydrostatic one, and the force balances gravity.
TEST(Physics, HydrostaticColumnPressureGrowsWithDepth) {
  // Wide enough (16 spacings) that the wall-clamp layers do not dominate the interior.
  auto scene = sph::test::box_scene("0,0,0", "0.32,0.6,0.32", "0,0,0", "0.32,0.4,0.32",
                                    R"("particle_spacing": 0.02, "stiffness": 900,
                                       "viscosity": 20.0, "time_step": 0.0004,
                                       "wall_restitution": 0.0)");
  auto sim = simulation(scene);
  for (int i = 0; i < 5000; ++i) {
    const auto& st = sim->step();
    ASSERT_FALSE(st.blew_up()) << "step " << i;
  }
  const auto& p = sim->particles();
  const double h = sim->params().smoothing_length();
  const double spacing = sim->params().particle_spacing;
  double top = 0;
  for (size_t i = 0; i < p.size(); ++i) top = std::max(top, double(p.y[i]));
  // Mean pressure per layer of one spacing, and the layer's mass density (particle mass per
  // volume), away from the walls. The wall clamp packs particles in layers, where the poly6
  // estimate reads a few percent below the true mass density.
  const int layers = static_cast<int>(top / spacing) + 1;
  std::vector<double> psum(layers, 0);
  std::vector<int> count(layers, 0);
  for (size_t i = 0; i < p.size(); ++i) {
    if (p.x[i] < h || p.x[i] > 0.32 - h || p.z[i] < h || p.z[i] > 0.32 - h) continue;
    const int l = static_cast<int>(p.y[i] / spacing);
    psum[l] += p.pressure[i];
    ++count[l];
  }
  // Least-squares line through the layers between 2h above the floor and 2h below the surface.
  double sy = 0, sp = 0, syy = 0, syp = 0, spp = 0, rho = 0;
  int n = 0;
  for (int l = 0; l < layers; ++l) {
    const double y = (l + 0.5) * spacing;
    if (count[l] == 0 || y < 2 * h || y > top - 2 * h) continue;
    const double pl = psum[l] / count[l];
    sy += y;
    sp += pl;
    syy += y * y;
    syp += y * pl;
    spp += pl * pl;
    const double interior_area = (0.32 - 2 * h) * (0.32 - 2 * h);
    rho += count[l] * sim->params().particle_mass() / (interior_area * spacing);
    ++n;
  }
  ASSERT_GE(n, 5);
  rho /= n;
  const double cov = syp - sy * sp / n, var_y = syy - sy * sy / n, var_p = spp - sp * sp / n;
  const double slope = cov / var_y;
  const double r2 = cov * cov / (var_y * var_p);
  EXPECT_NEAR(-slope / 2, rho * 9.81, 0.10 * rho * 9.81) << "d(p/2)/dy vs rho g";
  EXPECT_GT(r2, 0.9) << "pressure is linear in depth";
  // Settled: the rms speed is small against the free-fall speed over the column height.
  const double v_rms =
      std::sqrt(2 * sim->last_stats().kinetic_energy / (p.size() * sim->params().particle_mass()));
  EXPECT_LT(v_rms, 0.05 * std::sqrt(9.81 * 0.4));
}

TEST(Physics, BadParameterBatchChangesNothing) {
  auto sim = simulation(sph::test::shipped_scene("tiny"));
  for (int i = 0; i < 10; ++i) sim->step();
  const uint64_t hash = sim->state_hash();
  const sph::Params before = sim->params();
  const std::vector<sph::ParamUpdate> bad = {{"viscosity", 1.0}, {"stiffness", -5.0}};
  auto r = sim->set_params(bad);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, sph::ErrorCode::kOutOfRange);
  EXPECT_EQ(sim->params(), before);
  EXPECT_EQ(sim->state_hash(), hash);
  EXPECT_EQ(sim->step_count(), 10u);
}

TEST(Physics, UnseedableSpacingIsRefusedAndChangesNothing) {
  // dam_break at 2 mm would be 16 million particles: refused before anything changes.
  auto sim = simulation(sph::test::shipped_scene("dam_break"));
  sim->step();
  const uint64_t hash = sim->state_hash();
  const sph::Params before = sim->params();
  const std::vector<sph::ParamUpdate> dense = {{"particle_spacing", 0.002}};
  auto d = sim->set_params(dense);
  ASSERT_FALSE(d.ok());
  EXPECT_EQ(d.error().code, sph::ErrorCode::kSceneError);
  EXPECT_EQ(d.error().field, "particle_spacing");
  EXPECT_EQ(sim->params(), before);
  EXPECT_EQ(sim->state_hash(), hash);
  EXPECT_EQ(sim->step_count(), 1u);
}

TEST(Physics, SpacingChangeReseedsAndLiveChangeDoesNot) {
  auto sim = simulation(sph::test::shipped_scene("tiny"));
  for (int i = 0; i < 10; ++i) sim->step();
  const size_t n = sim->particles().size();
  const std::vector<sph::ParamUpdate> live = {{"viscosity", 1.0}};
  auto a = sim->set_params(live);
  ASSERT_TRUE(a.ok());
  EXPECT_FALSE(a.value().reset);
  EXPECT_EQ(sim->step_count(), 10u);
  const std::vector<sph::ParamUpdate> spacing = {{"particle_spacing", 0.04}};
  auto b = sim->set_params(spacing);
  ASSERT_TRUE(b.ok());
  EXPECT_TRUE(b.value().reset);
  EXPECT_EQ(sim->step_count(), 0u);
  EXPECT_LT(sim->particles().size(), n);
  EXPECT_DOUBLE_EQ(sim->params().particle_mass(), 1000 * 0.04 * 0.04 * 0.04);
}

TEST(Physics, ResetRestoresTheInitialState) {
  auto sim = simulation(sph::test::shipped_scene("tiny"));
  auto fresh = simulation(sph::test::shipped_scene("tiny"));
  for (int i = 0; i < 50; ++i) sim->step();
  ASSERT_NE(sim->state_hash(), fresh->state_hash());
  ASSERT_TRUE(sim->reset().ok());
  EXPECT_EQ(sim->state_hash(), fresh->state_hash());
  EXPECT_EQ(sim->step_count(), 0u);
  EXPECT_EQ(sim->time(), 0.0);
}

TEST(Physics, BlowUpIsDetectedAndReported) {
  auto sim = simulation(sph::test::shipped_scene("tiny"));
  sim->step();
  EXPECT_FALSE(sim->last_stats().blew_up());
  // A non-finite position in one particle: the step reports it (count and seeding id), the
  // NaN does not spread to its neighbours, and nothing aborts.
  auto& p = const_cast<sph::ParticleState&>(sim->particles());
  const size_t slot = p.size() / 2;
  const uint32_t id = p.id[slot];
  p.y[slot] = std::numeric_limits<float>::quiet_NaN();
  const auto& st = sim->step();
  EXPECT_TRUE(st.blew_up());
  EXPECT_EQ(st.nonfinite_count, 1u);
  EXPECT_EQ(st.first_nonfinite, id);
  EXPECT_EQ(st.outside_count, 0u);
}

// A constant per particle, not one that grows with the scene: the state (48 bytes), the sort's
// buffers, and the Müller solver's Verlet lists (4 bytes a slot within h + 0.1 h, about 1.6
// times those within h, and a bit for each) with a 32-byte record and a 16-byte position of
// each slot for the pair loops, ~273 bytes on the dam break.
TEST(Physics, MemoryPerParticleIsBounded) {
  auto sim = simulation(sph::test::shipped_scene("dam_break"));
  sim->step();
  EXPECT_LE(sim->memory_bytes_per_particle(), 290.0);
}

}  // namespace
