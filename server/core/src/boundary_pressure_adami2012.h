// Wall pressure of Adami, Hu & Adams 2012, "A generalized wall boundary condition for smoothed
// particle hydrodynamics" (J. Comput. Phys. 231), eq. (27), for static walls (a_w = 0):
//   p_b = (sum_f p_f W_bf + g . sum_f rho_f (x_b - x_f) W_bf) / sum_f W_bf,
// the fluid's pressure around boundary particle b, Shepard-interpolated, plus the hydrostatic
// head between b and its fluid neighbours. With it the boundary pushes on fluid particle i as a
// fluid neighbour of that pressure would: -psi_b (p_i / rho_i^2 + p_b / rho0^2) grad W_ib
// (Akinci 2012 eq. 10 gives the first term alone, which half-balances the fluid's push at a
// wall, so the layer of fluid next to it squeezed in at 1.47 times the hydrostatic pressure).
// Internal to the core's solvers (not installed).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "fluid_pass.h"
#include "sph/neighborhood.h"
#include "sph/particles.h"
#include "sph/solver.h"

namespace sph::detail {

class WallPressure {
 public:
  // Once per step, after the fluid grid was built: finds the boundary particles with fluid
  // within reach and orders them by fluid cell, so that extrapolate() gathers each cell's
  // fluid once (the boundary grid's cells do not line up with the fluid's).
  // Given scratch (its hoods are left invalidated), for solvers that extrapolate many times a
  // step as DFSPH's iterations do, it also keeps each boundary particle's fluid neighbours
  // with their weights and its hydrostatic head for update_with_weights(), and each
  // fluid particle's boundary neighbours with grad W for wall_gradient(); the positions and
  // densities must not change before the next prepare().
  void prepare(const SolverContext& ctx, const ParticleState& s, PassScratch* scratch = nullptr);

  // For every boundary particle b (in the boundary grid's slot order):
  //   q_b = scale V_b max(0, (sum_f v_f W_bf + hydro g . sum_f rho_f (x_b - x_f) W_bf) /
  //                          sum_f W_bf),
  // and 0 where no fluid particle lies within the kernel support. v is a fluid field in slot
  // order (a pressure, or DFSPH's stiffness); hydro converts the hydrostatic head to its units.
  // The clamp at 0: walls push, never pull. hoods: one per thread (a PassScratch's fluid
  // hoods), left invalidated. For a solver that extrapolates once a step (WCSPH): keeping the
  // weights and gradients instead cost 15-20% of its step at 101k particles (measured).
  void extrapolate(const SolverContext& ctx, const ParticleState& s, const float* v, float hydro,
                   float scale, std::vector<Neighborhood>& hoods, std::vector<float>& q) const;

  // The same from the kept weights (scale 1), as an iterative solver needs it: the clamp makes
  // q non-linear in v, so each update is applied as its change since the last. For every
  // boundary particle near fluid: q_b = V_b max(0, sum_f W_bf v_f / sum_f W_bf + hydro head_b),
  // change_b = q_b - applied_b, then applied_b = q_b. applied and change are by boundary slot,
  // both zero (and sized) before a solve's first update; only the particles near fluid are
  // written, the only ones wall_gradient() reads.
  void update_with_weights(const SolverContext& ctx, const float* v, float hydro,
                           std::vector<float>& applied, std::vector<float>& change) const;

  // sum_b q_b grad W_ib for fluid slot i, from the gradients kept by prepare(scratch).
  Gradient wall_gradient(size_t i, const float* q) const {
    Gradient out;
    for (uint32_t e = grad_start_[i]; e < grad_start_[i + 1]; ++e) {
      const GradPair& g = grads_[e];
      out.x += q[g.slot] * g.x;
      out.y += q[g.slot] * g.y;
      out.z += q[g.slot] * g.z;
    }
    return out;
  }

  size_t memory_bytes() const;

 private:
  void keep_weights(const SolverContext& ctx, const ParticleState& s,
                    std::vector<Neighborhood>& hoods);
  void keep_gradients(const SolverContext& ctx, const ParticleState& s,
                      std::vector<Neighborhood>& hoods);

  std::vector<uint8_t> fluid_cells_;  // boundary-grid cells that hold fluid
  std::vector<uint8_t> reach_;        // boundary particles around those
  std::vector<uint32_t> cell_;        // fluid cell of each boundary particle, UINT32_MAX if idle
  std::vector<uint32_t> start_;       // counting-sort offsets by fluid cell
  std::vector<uint32_t> active_;      // boundary slots near fluid, by fluid cell
  // With weights, per active particle a: its pairs [pair_start_[a], pair_start_[a + 1]) of
  // fluid slot and W_bf / sum_f W_bf, and head_[a] = g . sum_f rho_f (x_b - x_f) W_bf /
  // sum_f W_bf.
  struct Pair {
    uint32_t slot;
    float w;
  };
  std::vector<uint32_t> pair_start_;
  std::vector<Pair> pairs_;
  std::vector<float> head_;
  std::vector<std::vector<Pair>> thread_pairs_;
  std::vector<std::vector<float>> thread_w_;
  // With weights, per fluid slot i: its boundary neighbours [grad_start_[i], grad_start_[i + 1])
  // with grad W_ib.
  struct GradPair {
    uint32_t slot;
    float x, y, z;
  };
  std::vector<uint32_t> grad_start_;
  std::vector<GradPair> grads_;
  std::vector<std::vector<GradPair>> thread_grads_;
};

}  // namespace sph::detail
