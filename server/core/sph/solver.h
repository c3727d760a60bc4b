// The narrow interface every pressure solver implements (cf. SPlisHSPlasH's TimeStep). The
// simulation sorts the particles into grid order before each step; the solver then computes
// density, forces and integrates, using the grid for neighbours.
//
// Position-based solvers (PBF) need their neighbours on the positions they predict, not on the
// positions before the step: with substeps(params) > 0 the simulation splits a step into that
// many substeps of time_step / substeps and runs predict(), the sort (which permutes
// sorted_arrays() along with the state) and step() for each.
#pragma once

#include <memory>
#include <span>
#include <string_view>
#include <vector>

#include "sph/checkpoint.h"
#include "sph/neighbor_grid.h"
#include "sph/params.h"
#include "sph/particles.h"
#include "sph/vec3.h"

namespace sph {

class BoundaryModel;

struct SolverContext {
  const Params& params;
  const Box& domain;
  const NeighborGrid& grid;  // built over the current positions; arrays already in slot order
  int threads;               // OpenMP threads to use (>= 1)
  // Static boundary particles of the domain walls and obstacles (sph/boundary_akinci2012.h), built
  // by the simulation for solvers whose uses_boundary() is true; nullptr otherwise.
  const BoundaryModel* boundary = nullptr;
};

struct SolverStepInfo {
  double dt = 0;             // time step taken [s]
  double avg_neighbors = 0;  // neighbours within h per particle, self excluded
  // Adaptive solvers: mean of max(rho/rho0 - 1, 0) over the fluid at the start of the step
  // (the compression the previous step left), and the pressure-solver iterations it took.
  double avg_compression = 0;
  int density_iterations = 0;     // DFSPH constant-density solve
  int divergence_iterations = 0;  // DFSPH divergence-free solve
  double density_residual = 0;    // DFSPH predicted average density error at exit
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
  // What the solver carries from one step to the next, for checkpoints (none by default);
  // load_state, called after resize(), takes back exactly what save_state gave, or refuses.
  virtual SolverState save_state() const { return {}; }
  virtual Status load_state(const SolverState& state) {
    if (state.arrays.empty() && state.scalars.empty()) return Ok{};
    return Error{ErrorCode::kFileError, "this solver keeps no state between steps", "solver"};
  }
  // True when the solver wants SolverContext::boundary (boundary particles instead of the
  // wall clamp).
  virtual bool uses_boundary() const { return false; }

  // Substeps per step for solvers that predict positions before the neighbour search; 0 (the
  // default) means the plain path: sort, then one step() of the solver's own dt.
  virtual int substeps(const Params&) const { return 0; }
  // Moves the state to the positions predicted for a substep of dt, keeping what step() needs
  // of the start (in sorted_arrays()). Called before the sort, so it sees no grid.
  virtual void predict(const Params&, const Box& /*domain*/, ParticleState&, double /*dt*/,
                       int /*threads*/) {}
  // Per-particle arrays (of the state's size) that the sort must permute along with the state.
  virtual std::span<std::vector<float>* const> sorted_arrays() { return {}; }

  // Plain path (substeps() == 0): called before each step; true when the particles must be
  // sorted into grid order first, which is the default (every step). A solver that keeps its
  // neighbour lists from step to step (Müller's Verlet lists) says no while they hold; its
  // step() then uses neither the grid nor the slot order of a sort.
  virtual bool needs_sort(const Params&, size_t /*particles*/) { return true; }
  // The neighbour radius the grid's cells must cover [m]: h, or h plus a list's skin.
  virtual double search_radius(const Params& params) const { return params.smoothing_length(); }
  // The particles were added, removed or replaced outside step(), with the count unchanged
  // (resize() covers a new count): lists kept across steps no longer hold.
  virtual void particles_changed() {}
};

std::unique_ptr<Solver> make_solver(SolverKind kind);

}  // namespace sph
