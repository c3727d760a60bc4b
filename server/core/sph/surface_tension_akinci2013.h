// Surface tension of Akinci, Akinci & Teschner 2013, "Versatile Surface Tension and Adhesion
// for SPH Fluids" (ACM TOG 32(6)): a cohesion force with the spline C(r) (eqs. 1, 2) and a
// curvature force from the difference of the surface normals n_i = h sum_j m_j/rho_j grad W_ij
// (eqs. 3, 4), both weighted by K_ij = 2 rho0 / (rho_i + rho_j) (eq. 5). Gamma is the
// `surface_tension` parameter; 0 skips both passes. Adhesion to the boundary is not modelled.
#pragma once

#include <vector>

#include "sph/kernel_cubic_monaghan1992.h"
#include "sph/particles.h"
#include "sph/solver.h"

namespace sph {

namespace detail {
struct PassScratch;
}

class SurfaceTensionAkinci2013 {
 public:
  // Adds the surface-tension acceleration to state.ax/ay/az. state.density must hold the
  // densities of this step and vol[j] = m / rho_j.
  void add_acceleration(const SolverContext& ctx, const CubicKernel& kernel, ParticleState& state,
                        const float* vol, detail::PassScratch& scratch);
  size_t memory_bytes() const;

 private:
  std::vector<float> nx_, ny_, nz_;  // eq. (4) normals
};

}  // namespace sph
