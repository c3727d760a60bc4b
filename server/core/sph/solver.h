// The narrow interface every pressure solver implements (cf. SPlisHSPlasH's TimeStep). The
// simulation sorts the particles into grid order before each step; the solver then computes
// density, forces and integrates, using the grid for neighbours.
#pragma once

#include <memory>
#include <string_view>

#include "sph/neighbor_grid.h"
#include "sph/params.h"
#include "sph/particles.h"
#include "sph/vec3.h"

namespace sph {

struct SolverContext {
  const Params& params;
  const Box& domain;
  const NeighborGrid& grid;  // built over the current positions; arrays already in slot order
  int threads;               // OpenMP threads to use (>= 1)
};

struct SolverStepInfo {
  double dt = 0;             // time step taken [s]
  double avg_neighbors = 0;  // neighbours within h per particle, self excluded
};

class Solver {
 public:
  virtual ~Solver() = default;
  virtual std::string_view name() const = 0;
  // Advances the state by one time step. Must be deterministic: same inputs and thread count
  // give bitwise-identical results; results must not depend on the thread count.
  virtual SolverStepInfo step(const SolverContext& ctx, ParticleState& state) = 0;
  // Called when the particle count changes (scene loaded or reset), before the next step.
  virtual void resize(size_t particles) = 0;
  // Bytes of per-particle scratch the solver holds.
  virtual size_t memory_bytes() const = 0;
};

std::unique_ptr<Solver> make_solver(SolverKind kind);

}  // namespace sph
