// Hydrostatic tank (issue #5) for WCSPH and DFSPH: a column 0.4 m deep in a 0.2 m square tank
// (2000 particles, 20 layers), settled with a linear drag (velocity_damping 5/s) for 3 s, then
// left alone until every particle has stayed below issue #5's bound, 1e-3 sqrt(g H) =
// 2e-3 m/s, for 5 s (at most 40 s of simulated time). The pressure is averaged over those 5 s.
//
// The reference for "rho g d" is the weight of the fluid above each particle per unit area of
// the tank (its own half included): that is rho g d with the fluid's real density, and needs
// no estimate of where the free surface is. Checked in the interior, at least 2h from the
// bottom and from the top particle and h from the side walls: the pressure of two-layer bins
// against their load (the issue's "within 2% of rho g d"), the slope of p against that load
// (the pressure gradient against rho g), the wall layer's p/load (particles within one spacing
// of a side wall). The speeds are printed.
//
// Why it takes ~15 s to come to rest: the seeded lattice re-packs. The top layer starts at 85%
// of rest density and sinks into the one below; the bottom layers re-stack under the load; and
// now and then a particle of the top two layers next to a wall sinks by half a spacing while
// its neighbours close the gap (each such burst lifts the fastest particle to ~1e-2 m/s for
// about a second). Measured (Release, 2 threads), this tank: the last burst ends at 14.9 s
// (WCSPH) and 14.4 s (DFSPH, settings below) here, and at 15-17.5 s in other runs of WCSPH
// (an AVX2 build, 6 s of drag); it then stays still (followed to 22-25 s: rms 3e-5 to 7e-5 m/s,
// fastest 1.2e-3 m/s at most). Drag does not speed it up: it slows the escape from the unstable
// arrangements as much as it damps what they release (6 or 12 s of drag, or 1/s instead of
// 5/s, end no earlier). Other tanks are not as quiet: a 0.18 m one (WCSPH) is still from 13.5 s,
// but a 0.22 m one (WCSPH) and a 0.18 m one (DFSPH) are still for 4-6 s and then burst again
// (to 3-5e-3 m/s) up to 29 s, at rms 1-2e-4 m/s. Stopping after 3 s of free run, as this test
// did before, caught the bursts: the rms met the bound but single particles moved at 5-6e-3 m/s.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <string>
#include <vector>

#include "sph/simulation.h"
#include "test_scenes.h"

namespace {

struct TankResult {
  double gradient_error = 0;   // slope of p against the load, minus 1, over the interior
  double worst_bin_error = 0;  // max |p / load - 1| over the bins
  double wall_layer = 0;       // p / load of the particles within a spacing of a side wall
  double settled_at = -1;      // when the quiet window began [s]; -1: no whole window in time
  int interior = 0;
};

constexpr double kH = 0.4, kG = 9.81, kRho0 = 1000;
constexpr double kW = 0.2, kS = 0.02;  // [m] tank width, particle spacing
// Issue #5's bound on the speeds at rest, 1e-3 sqrt(g H) = 2e-3 m/s.
const double kRestBound = 1e-3 * std::sqrt(kG * kH);
constexpr double kQuietWindow = 5.0;  // [s] every particle below the bound for this long
constexpr double kTimeLimit = 40.0;   // [s] of simulated time to get there

// The tank: damped for 3 s, then left alone until every particle has stayed below kRestBound
// for kQuietWindow (the pressure is averaged over that window), or until kTimeLimit.
TankResult settled_tank(const std::string& solver, const std::string& params) {
  const std::string w = std::to_string(kW);
  auto sim = sph::test::simulation(sph::test::box_scene(
      "0, 0, 0", w + ", 0.52, " + w, "0, 0, 0", w + ", " + std::to_string(kH) + ", " + w,
      R"("solver": ")" + solver + R"(", "particle_spacing": )" + std::to_string(kS) +
          R"(, "expected_max_speed": 2.5, )" + params));
  const double h = sim->params().smoothing_length(), mass = sim->params().particle_mass();

  const std::vector<sph::ParamUpdate> damp = {{"velocity_damping", 5.0}};
  const std::vector<sph::ParamUpdate> release = {{"velocity_damping", 0.0}};
  const TankResult failed{.gradient_error = 1, .worst_bin_error = 1};
  const auto blew_up = [&] {
    if (!sim->step().blew_up()) return false;
    ADD_FAILURE() << solver << " blew up at t " << sim->time();
    return true;
  };
  EXPECT_TRUE(sim->set_params(damp).ok());
  while (sim->time() < 3.0) {
    if (blew_up()) return failed;
  }
  EXPECT_TRUE(sim->set_params(release).ok());
  const size_t n = sim->particles().size();
  std::vector<double> p_sum(n, 0.0);  // by particle id, over the quiet window so far
  long samples = 0;
  double quiet_since = sim->time(), window_max = 0;
  while (sim->time() < kTimeLimit && sim->time() - quiet_since < kQuietWindow) {
    if (blew_up()) return failed;
    const double v_max = sim->last_stats().max_speed;
    if (v_max >= kRestBound) {  // not at rest yet: the window starts again
      quiet_since = sim->time();
      std::fill(p_sum.begin(), p_sum.end(), 0.0);
      samples = 0;
      window_max = 0;
      continue;
    }
    window_max = std::max(window_max, v_max);
    const auto& p = sim->particles();
    for (size_t i = 0; i < n; ++i) p_sum[p.id[i]] += p.pressure[i];
    ++samples;
  }
  if (sim->time() - quiet_since < kQuietWindow) {
    ADD_FAILURE() << solver << " not at rest by t " << sim->time() << " s: the last "
                  << sim->time() - quiet_since << " s below " << kRestBound << " m/s";
    return failed;
  }

  const auto& p = sim->particles();
  TankResult r;
  r.settled_at = quiet_since;
  double v2 = 0, v_end = 0;
  float y_max = 0;
  for (size_t i = 0; i < n; ++i) {
    const double s2 = p.vx[i] * p.vx[i] + p.vy[i] * p.vy[i] + p.vz[i] * p.vz[i];
    v2 += s2;
    v_end = std::max(v_end, std::sqrt(s2));
    y_max = std::max(y_max, p.y[i]);
  }
  const double rms_end = std::sqrt(v2 / static_cast<double>(n));

  // load[i]: weight per unit area of the particles above slot i, plus half its own.
  std::vector<size_t> by_height(n);
  std::iota(by_height.begin(), by_height.end(), size_t{0});
  std::sort(by_height.begin(), by_height.end(), [&](size_t a, size_t b) {
    return p.y[a] != p.y[b] ? p.y[a] > p.y[b] : p.id[a] < p.id[b];
  });
  std::vector<double> load(n);
  for (size_t rank = 0; rank < n; ++rank)
    load[by_height[rank]] = (static_cast<double>(rank) + 0.5) * mass * kG / (kW * kW);

  double sl = 0, sp = 0, sll = 0, slp = 0;
  double wall_p = 0, wall_l = 0, inner_p = 0, inner_l = 0;
  std::vector<double> bin_p(64, 0), bin_l(64, 0);
  std::vector<int> bin_n(64, 0);
  for (size_t i = 0; i < n; ++i) {
    const double y = p.y[i], pr = p_sum[p.id[i]] / static_cast<double>(samples);
    if (y < 2 * h || y_max - y < 2 * h) continue;
    const double px = p.x[i], pz = p.z[i];
    const double wall = std::min({px, kW - px, pz, kW - pz});
    if (wall < kS) wall_p += pr, wall_l += load[i];
    if (wall >= 2 * h) inner_p += pr, inner_l += load[i];
    if (wall < h) continue;
    sl += load[i], sp += pr, sll += load[i] * load[i], slp += load[i] * pr, ++r.interior;
    const int b = std::min(63, static_cast<int>(y / (2 * kS)));
    bin_p[b] += pr, bin_l[b] += load[i], ++bin_n[b];
  }
  const double m = r.interior;
  const double slope = (m * slp - sl * sp) / (m * sll - sl * sl);
  r.gradient_error = slope - 1.0;
  r.wall_layer = wall_p / wall_l;
  std::printf(
      "[hydrostatic %s] at rest from t %.2f s (every speed below 1e-3 sqrt(g H) = %.2e m/s "
      "for %.0f s: fastest %.2e m/s); at t %.2f s speed rms %.2e, max %.2e m/s\n"
      "[hydrostatic %s] gradient error %+.2f%% (slope of p against the load), p/load: wall "
      "layer %.3f, 2h from the walls %.3f\n",
      solver.c_str(), r.settled_at, kRestBound, kQuietWindow, window_max, sim->time(), rms_end,
      v_end, solver.c_str(), 100 * r.gradient_error, r.wall_layer, inner_p / inner_l);
  for (size_t b = 0; b < bin_n.size(); ++b) {
    if (bin_n[b] < 10) continue;
    const double pm = bin_p[b] / bin_n[b], lm = bin_l[b] / bin_n[b];
    const double depth = lm / (kRho0 * kG), err = pm / lm - 1;
    std::printf("[hydrostatic %s] depth %.3f m (%.1fh): p %.1f Pa, load %.1f Pa (%+.2f%%)\n",
                solver.c_str(), depth, depth / h, pm, lm, 100 * err);
    r.worst_bin_error = std::max(r.worst_bin_error, std::abs(err));
  }
  return r;
}

// Issue #5's checks: pressures within 2% of rho g d, the wall layer within 3% of its load,
// and at rest: every particle below the bound for a whole window, within the time limit.
void expect_settled_tank(const TankResult& r) {
  EXPECT_GT(r.interior, 300);
  EXPECT_LT(r.worst_bin_error, 0.02);
  EXPECT_LT(std::abs(r.gradient_error), 0.02);
  EXPECT_LT(std::abs(r.wall_layer - 1.0), 0.03);
  // The window ends the run, so the speeds in it and at the end are below the bound by
  // construction (they are printed); what is checked is that the tank gets there in time.
  EXPECT_GE(r.settled_at, 0.0);
}

// Viscosity 1 Pa s, as for DFSPH below. Measured: at rest from 14.9 s; at 19.9 s rms 2.8e-5 and
// max 1.9e-4 m/s; bins -1.4..+0.3%, gradient +0.1%, wall layer 1.002.
TEST(Hydrostatic, WcsphSettledTank) {
  const TankResult r = settled_tank("wcsph_becker2007", R"("viscosity": 1)");
  expect_settled_tank(r);
}

// DFSPH (cold start, 0.1% density target) with a 5 ms step cap, pressure_relaxation 0.5 and
// divergence_error_target 1e-5 (the lowest allowed). With the default relaxation (1) the
// Jacobi updates overshoot: every step solves the hydrostatic pressure again, and the tank
// never comes to rest (rms ~1e-3 m/s and 3-5e-3 at single particles, unchanged from 6 to
// 20 s). With 0.5 it re-packs as WCSPH does, and the divergence target sets the motion left:
// with the default 1e-3 it is at rest only from ~24 s and keeps 3e-4 m/s rms; with 1e-4 it
// bursts again at 21.5-25 s, and 0.18 and 0.22 m tanks keep 2e-4 m/s rms and burst up to
// 26.5 s; with 1e-5 the last burst ends at 14.3 s (0.22 m: 16.5 s), and the tank is still to
// 30 s (at 30 s rms 4e-6 and max 4e-5 m/s; 0.22 m: 7e-5 and 9e-5). The defaults stay: 0.5
// doubles the iterations in the 100k dam break of bench/solvers, and 1e-4 alone costs 3.7x
// there. Measured: at rest from 14.4 s; at 19.4 s rms 2.0e-5 and max 3.1e-4 m/s; bins
// +0.1..+0.7%, gradient +0.3%, wall layer 1.005.
TEST(Hydrostatic, DfsphSettledTank) {
  const TankResult r = settled_tank(
      "dfsph_bender2015", R"("viscosity": 1, "time_step": 5e-3, "divergence_error_target": 1e-5, )"
                          R"("pressure_relaxation": 0.5)");
  expect_settled_tank(r);
}

}  // namespace
