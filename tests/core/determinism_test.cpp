// Same scene, same parameters, same thread count -> bitwise-identical state; and the gather
// form makes 1 and 2 threads identical too.
#include <gtest/gtest.h>

#include <string>

#include "sph/simulation.h"
#include "test_scenes.h"

namespace {

uint64_t run_hash(const sph::Scene& scene, int threads, int steps) {
  auto sim = sph::Simulation::create(scene, threads);
  if (!sim) throw std::runtime_error(sim.error().message);
  for (int i = 0; i < steps; ++i) sim.value()->step();
  return sim.value()->state_hash();
}

TEST(Determinism, TwoRunsHashEqual) {
  const auto scene = sph::test::shipped_scene("tiny");
  EXPECT_EQ(run_hash(scene, 2, 300), run_hash(scene, 2, 300));
}

// dam_break has enough particles (31k) for the simulation to use every thread it is given.
TEST(Determinism, OneAndTwoThreadsHashEqual) {
  const auto scene = sph::test::shipped_scene("dam_break");
  const uint64_t one = run_hash(scene, 1, 40);
  EXPECT_EQ(one, run_hash(scene, 2, 40));
  EXPECT_EQ(one, run_hash(scene, 3, 40));
}

// Position Based Fluids sorts once per substep on predicted positions (Solver::predict): the
// same guarantees, at its 1/60 s step.
sph::Scene pbf(const std::string& name) {
  sph::Scene scene = sph::test::shipped_scene(name);
  scene.params.solver = sph::SolverKind::kPbfMacklin2013;
  scene.params.time_step = 1.0 / 60.0;
  return scene;
}

TEST(Determinism, PbfTwoRunsHashEqual) {
  const auto scene = pbf("tiny");
  EXPECT_EQ(run_hash(scene, 2, 60), run_hash(scene, 2, 60));
}

TEST(Determinism, PbfOneAndTwoThreadsHashEqual) {
  const auto scene = pbf("dam_break");
  EXPECT_EQ(run_hash(scene, 1, 4), run_hash(scene, 2, 4));
}

TEST(Determinism, TwoSimulationsInOneProcessDoNotInteract) {
  const auto scene = sph::test::shipped_scene("tiny");
  auto a = sph::Simulation::create(scene, 2);
  auto b = sph::Simulation::create(scene, 1);
  ASSERT_TRUE(a.ok() && b.ok());
  const std::vector<sph::ParamUpdate> other = {{"viscosity", 3.0}};
  auto c = sph::Simulation::create(scene, 2);
  ASSERT_TRUE(c.value()->set_params(other).ok());
  for (int i = 0; i < 200; ++i) {
    a.value()->step();
    c.value()->step();  // interleaved, different parameters
    b.value()->step();
  }
  EXPECT_EQ(a.value()->state_hash(), b.value()->state_hash());
  EXPECT_NE(a.value()->state_hash(), c.value()->state_hash());
  // Stats are deterministic too.
  EXPECT_EQ(a.value()->last_stats().avg_density_error, b.value()->last_stats().avg_density_error);
  EXPECT_EQ(a.value()->last_stats().kinetic_energy, b.value()->last_stats().kinetic_energy);
}

}  // namespace
