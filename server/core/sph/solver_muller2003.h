// Müller, Charypar & Gross 2003, "Particle-Based Fluid Simulation for Interactive
// Applications" (SCA 2003): poly6 density (eq. 3 with eq. 20), ideal-gas state equation
// p = k (rho - rho0) (eq. 12), symmetrised spiky pressure force (eq. 10 with eq. 21),
// viscosity-kernel viscosity (eq. 14 with eq. 22), gravity, symplectic Euler, box walls that
// clamp and reflect.
#pragma once

#include <vector>

#include "sph/neighborhood.h"
#include "sph/solver.h"

namespace sph {

class SolverMuller2003 final : public Solver {
 public:
  std::string_view name() const override { return solver_name(SolverKind::kMuller2003); }
  SolverStepInfo step(const SolverContext& ctx, ParticleState& state) override;
  void resize(size_t particles) override;
  size_t memory_bytes() const override;

 private:
  std::vector<float> mass_over_rho_;  // m / rho_j, shared by the pressure and viscosity sums
  std::vector<Neighborhood> hoods_;   // one gather buffer per thread
};

// The box wall of the seed solvers: clamp each coordinate into the domain and reflect the
// normal velocity, keeping a fraction `restitution` of it.
void apply_box_walls(const Box& domain, double restitution, ParticleState& state, int threads);

}  // namespace sph
