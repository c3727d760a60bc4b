// Validation of the Bender & Koschier 2015/2017 DFSPH solver (issue #5): density error and
// leaks in a dam break, time step against WCSPH, determinism (the settled tank is in
// hydrostatic_tank_test.cpp). The same scene runs with either solver: it is parsed with WCSPH
// and switched to DFSPH in code, with DFSPH's larger step cap. Small scenes; Release.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "sph/simulation.h"
#include "test_scenes.h"

namespace {

std::unique_ptr<sph::Simulation> make(const std::string& domain_max, const std::string& block_max,
                                      const std::string& params, bool dfsph, int threads = 2,
                                      double density_error_target = 0.001) {
  sph::Scene sc = sph::test::box_scene("0, 0, 0", domain_max, "0, 0, 0", block_max,
                                       R"("solver": "wcsph_becker2007", )" + params);
  if (dfsph) {
    sc.params.solver = sph::SolverKind::kDfsphBender2015;
    sc.params.time_step = 5e-3;  // the largest step; CFL and force limits decide
    sc.params.density_error_target = density_error_target;
    sc.params.divergence_error_target = density_error_target;
  }
  return sph::test::simulation(sc, threads);
}

constexpr const char* kBase = R"("particle_spacing": 0.02, "expected_max_speed": 2.5)";

struct DamBreak {
  long steps = 0;
  double dt_sum = 0, err_sum = 0, err_max = 0, iters = 0;
};

DamBreak dam_break(bool dfsph, double until, const std::string& extra = "") {
  auto sim = make("0.5, 0.3, 0.08", "0.12, 0.24, 0.08",
                  std::string(kBase) + R"(, "viscosity": 1)" + extra, dfsph);
  DamBreak r;
  while (sim->time() < until) {
    const auto& st = sim->step();
    EXPECT_EQ(st.outside_count, 0u) << "t " << sim->time();
    EXPECT_EQ(st.nonfinite_count, 0u) << "t " << sim->time();
    if (st.outside_count != 0 || st.nonfinite_count != 0) break;
    const auto& si = sim->last_solver_info();
    r.err_sum += si.avg_compression, r.err_max = std::max(r.err_max, si.avg_compression);
    r.dt_sum += si.dt, r.iters += si.density_iterations + si.divergence_iterations, ++r.steps;
  }
  const auto& p = sim->particles();
  for (size_t i = 0; i < p.size(); ++i) {
    EXPECT_TRUE(p.x[i] >= 0 && p.x[i] <= 0.5 && p.y[i] >= 0 && p.y[i] <= 0.3 && p.z[i] >= 0 &&
                p.z[i] <= 0.08);
  }
  return r;
}

// Dam break over 5 s: no particle leaves, and the steps are at least 5x those WCSPH takes on
// the same scene (measured: about 16x), and the mean density error over the 5 s is below the
// 0.1% of issue #5: measured 0.059% (worst step 0.20%) with the default cold start; guarded at
// 0.105%, since the measured error (after the positions moved) runs a little above the
// solver's predicted one, and another vector width sums this chaotic flow in another order.
TEST(Dfsph, DamBreakNoLeaksLargeStepsDensityError) {
  const DamBreak d = dam_break(true, 5.0);
  const DamBreak w = dam_break(false, 0.5);
  const double ddt = d.dt_sum / d.steps, wdt = w.dt_sum / w.steps;
  std::printf(
      "[dam break dfsph] %ld steps, avg dt %.3g s (WCSPH %.3g s, x%.1f), mean avg density "
      "error %.4f%% (WCSPH %.4f%%), worst step %.4f%%, avg iterations/step %.2f\n",
      d.steps, ddt, wdt, ddt / wdt, 100 * d.err_sum / d.steps, 100 * w.err_sum / w.steps,
      100 * d.err_max, d.iters / d.steps);
  EXPECT_LT(d.err_sum / d.steps, 0.00105);
  EXPECT_LT(d.err_max, 0.005);
  EXPECT_GT(ddt, 5 * wdt);
}

// warm_start 0.5 (the last step's pressure, halved, as the first guess) saves iterations in
// the same dam break and stays as accurate (measured over its first 2 s: 2.8 against 4.0
// iterations per step, mean density error 0.102% against 0.122%).
TEST(Dfsph, WarmStartSavesIterations) {
  const DamBreak cold = dam_break(true, 2.0);
  const DamBreak warm = dam_break(true, 2.0, R"(, "warm_start": 0.5)");
  std::printf(
      "[dam break dfsph] iterations/step cold %.2f, warm %.2f; density error %.4f%%, %.4f%%\n",
      cold.iters / cold.steps, warm.iters / warm.steps, 100 * cold.err_sum / cold.steps,
      100 * warm.err_sum / warm.steps);
  EXPECT_LT(warm.iters / warm.steps, 0.85 * cold.iters / cold.steps);
  EXPECT_LT(warm.err_sum / warm.steps, 0.0015);
}

// pressure_relaxation 0.5 (what the settled tank of hydrostatic_tank_test.cpp needs to come
// to rest) keeps the dam break as accurate, at more iterations a step (measured over its
// first 2 s: see the printed line).
TEST(Dfsph, RelaxedPressureStaysAccurateAtMoreIterations) {
  const DamBreak plain = dam_break(true, 2.0);
  const DamBreak relaxed = dam_break(true, 2.0, R"(, "pressure_relaxation": 0.5)");
  std::printf(
      "[dam break dfsph] iterations/step omega 1: %.2f, 0.5: %.2f; density error %.4f%%, "
      "%.4f%%\n",
      plain.iters / plain.steps, relaxed.iters / relaxed.steps, 100 * plain.err_sum / plain.steps,
      100 * relaxed.err_sum / relaxed.steps);
  EXPECT_LT(relaxed.err_sum / relaxed.steps, 0.0015);
  EXPECT_GT(relaxed.iters / relaxed.steps, plain.iters / plain.steps);
  EXPECT_LT(relaxed.iters / relaxed.steps, 3 * plain.iters / plain.steps);
}

// 1 vs 2 threads bitwise equal, with enough particles (9600) that two threads are used.
TEST(Dfsph, OneAndTwoThreadsHashEqual) {
  const auto hash = [](int threads) {
    auto sim =
        make("0.8, 0.5, 0.6", "0.4, 0.32, 0.6",
             std::string(kBase) + R"(, "surface_tension": 0.1, "xsph": 0.05)", true, threads);
    EXPECT_GE(sim->particles().size(), 9000u);
    for (int i = 0; i < 15; ++i) sim->step();
    return std::pair{sim->state_hash(), sim->last_solver_info().avg_compression};
  };
  const auto one = hash(1), two = hash(2);
  EXPECT_EQ(one.first, two.first);
  EXPECT_EQ(one.second, two.second);
}

}  // namespace
