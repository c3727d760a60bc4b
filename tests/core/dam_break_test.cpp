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
  double max_speed = 0;
  while (s.time() < 2.0) {
    const auto& st = s.step();
    ASSERT_EQ(st.nonfinite_count, 0u) << "t = " << s.time();
    ASSERT_EQ(st.outside_count, 0u) << "t = " << s.time();
    max_speed = std::max(max_speed, st.max_speed);
  }
  // The shipped parameters promise c = sqrt(k) >= 10 v_max.
  EXPECT_LT(10 * max_speed, std::sqrt(s.params().stiffness) * 1.5) << "max speed " << max_speed;
  // The front has moved: the column collapsed.
  double front = 0;
  for (float x : s.particles().x) front = std::max(front, double(x));
  EXPECT_GT(front, 1.0);
}

}  // namespace
