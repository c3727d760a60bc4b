// Müller's Verlet lists (server/core/src/solver_muller2003.cpp): lists and slot order are kept
// while no particle can have moved half the skin. No pair within h is missed (counted by brute
// force from the positions each kept step starts from), a run that keeps them agrees with one
// that searches every step, a still fluid keeps them for long, and a checkpoint whose lists
// do not fit its particles is refused.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <unordered_map>

#include "test_scenes.h"

namespace {

// A small dam break at a large time step: the particles reach about 1 m/s, so the lists are
// rebuilt every few steps and kept steps run close to the bound. In the narrow tank the front
// hits the far wall within ~250 steps, where the walls clamp and reflect.
sph::Scene fast_dam_break(const char* width = "0.4") {
  return sph::test::box_scene(
      "0,0,0", std::string(width) + ",0.3,0.12", "0,0,0", "0.12,0.2,0.12",
      R"("particle_spacing": 0.01, "solver": "muller2003", "stiffness": 900, "time_step": 4e-4)");
}

// Pairs 0 < r^2 < h^2 among the particles, both ways, with the solver's float arithmetic.
uint64_t brute_force_pairs(const sph::ParticleState& p, float h2) {
  uint64_t pairs = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    for (size_t j = i + 1; j < p.size(); ++j) {
      const float dx = p.x[i] - p.x[j], dy = p.y[i] - p.y[j], dz = p.z[i] - p.z[j];
      const float r2 = std::fma(dz, dz, std::fma(dy, dy, dx * dx));
      if (r2 < h2 && r2 > 0.0f) pairs += 2;
    }
  }
  return pairs;
}

TEST(VerletLists, KeptListsMissNoPairWithinH) {
  auto sim = sph::test::simulation(fast_dam_break("0.2"));
  const auto h = static_cast<float>(sim->params().smoothing_length());
  int kept = 0, searched = 0;
  for (int k = 0; k < 400; ++k) {
    const sph::ParticleState before = sim->particles();
    const sph::StepStats& st = sim->step();
    ASSERT_FALSE(st.blew_up());
    if (st.neighbor_search) {
      ++searched;
      continue;
    }
    ++kept;
    const double listed = st.avg_neighbors * static_cast<double>(before.size());
    const auto exact = static_cast<double>(brute_force_pairs(before, h * h));
    // A missed pair lowers the count; rounding at r = h may move a pair or two either way.
    EXPECT_NEAR(listed, exact, 4.0) << "step " << k;
  }
  EXPECT_GE(kept, 30);
  EXPECT_GE(searched, 5);
  EXPECT_GT(sim->last_stats().max_speed, 0.5);
}

TEST(VerletLists, KeptListsAgreeWithASearchEveryStep) {
  auto kept = sph::test::simulation(fast_dam_break());
  auto fresh = sph::test::simulation(fast_dam_break());
  const double viscosity = fresh->params().viscosity;
  for (int k = 0; k < 100; ++k) {
    kept->step();
    // A parameter batch restarts what a solver keeps between steps: the lists too.
    ASSERT_TRUE(fresh->set_params(std::vector<sph::ParamUpdate>{{"viscosity", viscosity}}).ok());
    ASSERT_TRUE(fresh->step().neighbor_search);
  }
  // The same pairs, summed in another order: the runs differ by rounding only.
  std::unordered_map<uint32_t, size_t> slot_of;
  const sph::ParticleState& b = fresh->particles();
  for (size_t i = 0; i < b.size(); ++i) slot_of[b.id[i]] = i;
  const sph::ParticleState& a = kept->particles();
  ASSERT_EQ(a.size(), b.size());
  double worst = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    const size_t j = slot_of.at(a.id[i]);
    worst = std::max({worst, std::abs(double(a.x[i]) - b.x[j]), std::abs(double(a.y[i]) - b.y[j]),
                      std::abs(double(a.z[i]) - b.z[j])});
  }
  EXPECT_LT(worst, 1e-4);
  EXPECT_GT(kept->last_stats().max_speed, 0.3);
}

TEST(VerletLists, AStillFluidKeepsItsLists) {
  // The benchmark's lattice (bench/bench_scenes.cpp) at 8,000 particles.
  const sph::Scene scene = sph::test::box_scene(
      "0,0,0", "0.2,0.2,0.2", "0,0,0", "0.2,0.2,0.2",
      R"("particle_spacing": 0.01, "gravity": [0,0,0], "stiffness": 1000, "time_step": 2e-4)");
  auto sim = sph::test::simulation(scene);
  int kept = 0;
  for (int k = 0; k < 60; ++k) kept += sim->step().neighbor_search ? 0 : 1;
  EXPECT_GE(kept, 50);
}

TEST(VerletLists, ACheckpointWhoseListsDoNotFitIsRefused) {
  auto sim = sph::test::simulation(fast_dam_break());
  for (int k = 0; k < 3; ++k) sim->step();
  const sph::Checkpoint good = sim->checkpoint();
  ASSERT_EQ(good.solver.arrays.size(), 2u);
  ASSERT_TRUE(sph::Simulation::restore(good, 2).ok());

  sph::Checkpoint bad_slot = good;
  const auto beyond = static_cast<int32_t>(good.particles.size() + 7);
  std::memcpy(bad_slot.solver.arrays[0].data(), &beyond, sizeof beyond);
  auto r = sph::Simulation::restore(bad_slot, 2);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, sph::ErrorCode::kFileError);

  sph::Checkpoint bad_sizes = good;
  bad_sizes.solver.arrays[1].pop_back();
  EXPECT_FALSE(sph::Simulation::restore(bad_sizes, 2).ok());

  sph::Checkpoint bad_count = good;
  bad_count.solver.arrays[0].push_back(0.0f);
  EXPECT_FALSE(sph::Simulation::restore(bad_count, 2).ok());
}

}  // namespace
