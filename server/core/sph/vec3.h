// Minimal double-precision 3-vector for parameters, boxes and statistics. Particle data itself
// is stored as structure of arrays of float (see particles.h).
#pragma once

namespace sph {

struct Vec3 {
  double x = 0, y = 0, z = 0;
  friend bool operator==(const Vec3&, const Vec3&) = default;
};

struct Box {
  Vec3 min, max;
  Vec3 size() const { return {max.x - min.x, max.y - min.y, max.z - min.z}; }
  bool contains(double x, double y, double z) const {
    return x >= min.x && x <= max.x && y >= min.y && y <= max.y && z >= min.z && z <= max.z;
  }
  friend bool operator==(const Box&, const Box&) = default;
};

}  // namespace sph
