// The shipped dam_break runs 2 s of simulated time with every value finite and every particle
// inside the box. Long: labelled "slow" so the sanitizer run skips it.
#include <gtest/gtest.h>

#include <cmath>

#include "sph/simulation.h"
#include "test_scenes.h"

namespace {

TEST(DamBreak, TwoSecondsStayFiniteAndInside) {
  auto sim = sph::Simulation::create(sph::test::shipped_scene("dam_break"), 0);
  ASSERT_TRUE(sim.ok());
  auto& s = *sim.value();
  double max_rms = 0;
  while (s.time() < 2.0) {
    const auto& st = s.step();
    ASSERT_EQ(st.nonfinite_count, 0u) << "t = " << s.time();
    ASSERT_EQ(st.outside_count, 0u) << "t = " << s.time();
    const double rms =
        std::sqrt(2 * st.kinetic_energy / (st.particles * s.params().particle_mass()));
    max_rms = std::max(max_rms, rms);
  }
  // The scene chose k for c = sqrt(k) >= 10 v with v ~ sqrt(2 g H): the bulk flow keeps that
  // margin (single splash particles at the far wall reach about twice the front speed).
  EXPECT_LT(10 * max_rms, std::sqrt(s.params().stiffness)) << "rms speed " << max_rms;
  // The front has moved: the column collapsed.
  double front = 0;
  for (float x : s.particles().x) front = std::max(front, double(x));
  EXPECT_GT(front, 1.0);
}

}  // namespace
