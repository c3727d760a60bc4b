// Müller, Charypar & Gross 2003, "Particle-Based Fluid Simulation for Interactive
// Applications" (SCA 2003): poly6 density (eq. 3 with eq. 20), ideal-gas state equation
// p = k (rho - rho0) (eq. 12), symmetrised spiky pressure force (eq. 10 with eq. 21),
// viscosity-kernel viscosity (eq. 14 with eq. 22), gravity, symplectic Euler, box walls that
// clamp and reflect.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "sph/neighborhood.h"
#include "sph/solver.h"

namespace sph::detail {
class ChunkQueue;
}

namespace sph {

class SolverMuller2003 final : public Solver {
 public:
  SolverMuller2003();
  ~SolverMuller2003() override;
  std::string_view name() const override { return solver_name(SolverKind::kMuller2003); }
  SolverStepInfo step(const SolverContext& ctx, ParticleState& state) override;
  void resize(size_t particles) override;
  size_t memory_bytes() const override;
  SolverState save_state() const override;
  Status load_state(const SolverState& state) override;
  bool needs_sort(const Params& params, size_t particles) override;
  double search_radius(const Params& params) const override;
  void particles_changed() override;

  // Verlet lists (Verlet 1967; for SPH, Dominguez et al. 2011, "Neighbour lists in smoothed
  // particle hydrodynamics", IJNMF 67): each slot lists the slots within h + skin, and the lists
  // (and the slot order) are kept until some particle may have moved skin / 2, so that no pair
  // within h is missed; only then are the particles sorted and the lists rebuilt.
  static constexpr float kSkinRatio = 0.1f;  // skin / h
  // Lists get the skin only if they would outlast this many steps of the last step's largest
  // move: measured on the 101k dam break, lists that last 1.6 steps on average still beat a
  // search within h every step (6.8 against 7.2 ms), lists used up within one do not (8.6
  // against 7.3 ms in the splash at t = 0.5 s).
  static constexpr double kKeptSteps = 1;
  // Rebuild a little before skin / 2: the distances are rounded in float.
  static constexpr double kRebuildAt = 0.45;  // of the skin

 private:
  // Per slot, 32 bytes: x, y, z, vx, vy, vz, p, m / rho, what the force loop reads of a
  // neighbour in one load; and 16: x, y, z, 0, what the density loop reads.
  std::vector<float, CacheLineAllocator<float>> records_;
  std::vector<float, CacheLineAllocator<float>> positions_;
  std::vector<Neighborhood> hoods_;               // per thread: the rebuild's gather buffer
  std::vector<std::vector<int32_t>> hood_slots_;  // per thread: the slot of each hood entry
  std::vector<std::vector<int32_t>> expanded_;    // per thread: the force loop's pairs
  // The chunks of the step's passes (rebuild or fill, density, force, integration).
  std::unique_ptr<detail::ChunkQueue[]> queues_;
  // Slot i's Verlet list: the slots within h + skin when it was built (itself included, in
  // hood order), skin_size_[i] entries at skin_start_[i] of its chunk's buffer (kSlotChunk
  // slots a chunk, what the loops hand out), one list behind the other. pair_masks_ holds a bit
  // per entry, a 16-bit word for each 16 from mask_start_[i] on: 0 < r^2 < h^2 in this step.
  std::vector<std::vector<int32_t>> skin_lists_;
  std::vector<std::vector<uint16_t>> pair_masks_;
  std::vector<uint32_t> skin_start_, skin_size_, mask_start_;
  bool lists_valid_ = false;      // the lists hold for the particles as they are
  bool positions_fresh_ = false;  // positions_ hold the last integration's positions
  bool rebuild_ = true;           // this step sorts and rebuilds (set by needs_sort())
  float lists_h_ = 0;             // h the lists were built for
  float skin_ = kSkinRatio;       // skin / h of the lists
  float next_skin_ = kSkinRatio;  // skin / h of the next rebuild (set by needs_sort())
  double last_move_ = 0;          // the last step's largest move of a particle [m]
  // Bound on any particle's displacement since the lists were built: the sum over the steps
  // of the largest move any particle made in the step (measured, walls and clamps included).
  double moved_bound_ = 0;
};

// The box wall of the seed solvers: clamp each coordinate into the domain and reflect the
// normal velocity, keeping a fraction `restitution` of it.
void apply_box_walls(const Box& domain, double restitution, ParticleState& state, int threads);

}  // namespace sph
