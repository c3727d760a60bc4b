// Becker & Teschner 2007, "Weakly compressible SPH for free surface flows" (SCA 2007): Tait
// equation p = B ((rho/rho0)^7 - 1), B = rho0 c^2 / 7 (eq. 7), the symmetric pressure force
// a_i = -sum_j m_j (p_i/rho_i^2 + p_j/rho_j^2) grad W_ij (eq. 6), and the adaptive time step
// of sec. 3.3: dt <= lambda h/(c + v_max) (CFL), dt <= 0.25 sqrt(h / a_max) (forces) and
// dt <= 0.125 h^2 / nu (viscosity), capped by the time_step parameter. h there is Monaghan's
// smoothing length, half of our kernel support. c = 10 * expected_max_speed.
//
// Kernel: cubic spline (Monaghan 1992). Negative pressures are scaled by
// negative_pressure_scale (default 0: clamped, the free-surface treatment of sec. 3).
// Boundaries: Akinci et al. 2012 boundary particles (density eq. 6, pressure eq. 10) with the
// wall pressure of Adami et al. 2012 (eq. 27), behind a last-resort clamp. Viscosity: the Laplacian
// form of Morris et al. 1997 with nu = mu / rho0
// (`viscosity`) and XSPH velocity smoothing (Monaghan 1989, `xsph`). Surface tension: Akinci
// et al. 2013 (`surface_tension`). Symplectic Euler.
#pragma once

#include <memory>
#include <vector>

#include "sph/neighborhood.h"
#include "sph/solver.h"
#include "sph/surface_tension_akinci2013.h"

namespace sph {

namespace detail {
struct PassScratch;
class WallPressure;
}  // namespace detail

class SolverWcsphBecker2007 final : public Solver {
 public:
  SolverWcsphBecker2007();
  ~SolverWcsphBecker2007() override;
  std::string_view name() const override { return solver_name(SolverKind::kWcsphBecker2007); }
  SolverStepInfo step(const SolverContext& ctx, ParticleState& state) override;
  void resize(size_t particles) override;
  size_t memory_bytes() const override;
  bool uses_boundary() const override { return true; }

 private:
  std::vector<float> pr2_;              // p / rho^2
  std::vector<float> vol_;              // m / rho
  std::vector<float> err_;              // max(rho/rho0 - 1, 0)
  std::vector<float> nbr_;              // neighbours within h, self excluded
  std::vector<float> gbx_, gby_, gbz_;  // sum_b V_b grad W_ib (boundary gradient)
  std::vector<float> dvx_, dvy_, dvz_;  // XSPH velocity increments
  std::vector<float> wall_q_;           // V_b p_b / rho0 by boundary slot (wall pressure)
  std::unique_ptr<detail::PassScratch> scratch_;
  std::unique_ptr<detail::WallPressure> wall_pressure_;
  SurfaceTensionAkinci2013 surface_tension_;
};

}  // namespace sph
