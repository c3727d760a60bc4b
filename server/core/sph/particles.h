// Particle state as structure of arrays: the hot loops read x[], y[], z[] contiguously and the
// compiler vectorises them. Arrays are kept in grid-cell order (see neighbor_grid.h); id[] maps
// each slot back to the particle's seeding index.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace sph {

struct ParticleState {
  std::vector<float> x, y, z;     // position [m]
  std::vector<float> vx, vy, vz;  // velocity [m/s]
  std::vector<float> ax, ay, az;  // acceleration of the last step [m/s^2]
  std::vector<float> density;     // [kg/m^3]
  std::vector<float> pressure;    // [Pa]
  std::vector<uint32_t> id;       // seeding index of the particle in this slot

  size_t size() const { return x.size(); }
  void resize(size_t n);
  void push_back(float px, float py, float pz, float pvx, float pvy, float pvz);
};

}  // namespace sph
