// Boundary particles of Akinci, Ihmsen, Akinci, Solenthaler & Teschner 2012, "Versatile
// Rigid-Fluid Coupling for Incompressible SPH" (ACM TOG 31(4)): one layer of static particles
// sampled on the domain walls and on the scene's obstacles, each with a volume
// V_b = 1 / sum_k W_bk (eq. 4, summed over boundary neighbours k, itself included), so that
// psi_b = rho0 V_b (eq. 5) weights its contribution to fluid density (eq. 6) and pressure
// force (eq. 10). The particles live apart from the fluid's ParticleState, with their own
// neighbour grid built once; frames and statistics stay fluid-only.
#pragma once

#include <cstddef>
#include <span>
#include <vector>

#include "sph/neighbor_grid.h"
#include "sph/particles.h"
#include "sph/scene.h"
#include "sph/vec3.h"

namespace sph {

class BoundaryModel {
 public:
  // Samples walls and obstacles at the given spacing and computes the volumes for kernel
  // support h. Does nothing when the inputs equal those of the last build (the common case:
  // called before every step). Returns true when it rebuilt.
  bool update(const Box& domain, std::span<const Obstacle> obstacles, double spacing, double h,
              int threads);

  size_t size() const { return x_.size(); }
  // Arrays in the boundary grid's slot order.
  const float* x() const { return x_.data(); }
  const float* y() const { return y_.data(); }
  const float* z() const { return z_.data(); }
  const float* volume() const { return volume_.data(); }  // V_b [m^3]; psi_b = rho0 V_b
  const NeighborGrid& grid() const { return grid_; }
  size_t memory_bytes() const;

  // Last resort behind the boundary forces: clamps every fluid particle into the domain
  // (apply_box_walls) and pushes any that entered an obstacle back onto its surface, keeping
  // a fraction restitution of the normal speed. No particle ever ends a step outside.
  void enforce(double restitution, ParticleState& state, int threads) const;

 private:
  void sample_box_surface(const Box& b, double spacing);
  void sample_sphere_surface(const Vec3& c, double r, double spacing);

  Box domain_;
  std::vector<Obstacle> obstacles_;
  double spacing_ = 0, h_ = 0;
  bool built_ = false;
  std::vector<float> x_, y_, z_, volume_;
  NeighborGrid grid_;
};

}  // namespace sph
