// What one step reports: timings, the fluid's state in a few numbers, and the blow-up guard.
#pragma once

#include <cstdint>
#include <vector>

#include "sph/obstacle_load.h"

namespace sph {

struct StepStats {
  double step_ms = 0;  // wall time of the step
  double dt = 0;       // time step taken [s]
  uint32_t particles = 0;
  double avg_density_error = 0;  // mean of rho/rho0 - 1
  double max_density_error = 0;  // max of |rho/rho0 - 1|
  double max_speed = 0;          // [m/s]
  double kinetic_energy = 0;     // [J]
  double avg_neighbors = 0;      // neighbours within h per particle, self excluded
  // The particles were sorted and their neighbours searched in this step; false when the
  // solver's lists from an earlier step still held (Müller's Verlet lists).
  bool neighbor_search = true;
  // Blow-up guard: particles with a non-finite position or velocity, and particles outside the
  // domain. first_* is the particle's seeding id, or UINT32_MAX when the count is zero.
  uint32_t nonfinite_count = 0;
  uint32_t first_nonfinite = UINT32_MAX;
  uint32_t outside_count = 0;
  uint32_t first_outside = UINT32_MAX;
  // Emitters and sinks (sph/emitter.h): particles added and removed at the end of this step,
  // the totals since the scene was seeded, and the emitters that had a layer due but were at
  // their capacity (max_particles, or kMaxSceneParticles) and dropped it; first_capped is the
  // first such emitter's index in the scene, or UINT32_MAX when none.
  uint32_t emitted = 0;
  uint32_t removed = 0;
  uint64_t emitted_total = 0;
  uint64_t removed_total = 0;
  uint32_t capped_emitters = 0;
  uint32_t first_capped = UINT32_MAX;

  // One per scene obstacle, in scene order, for the solvers that use boundary particles (empty
  // otherwise): where it is and the fluid's pressure loads on it (src/obstacle_loads.h).
  std::vector<ObstacleLoad> obstacle_loads;

  bool blew_up() const { return nonfinite_count > 0 || outside_count > 0; }
};

}  // namespace sph
