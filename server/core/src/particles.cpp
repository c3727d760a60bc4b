#include "sph/particles.h"

namespace sph {

void ParticleState::resize(size_t n) {
  for (auto* a : {&x, &y, &z, &vx, &vy, &vz, &ax, &ay, &az, &density, &pressure}) a->resize(n);
  id.resize(n);
}

void ParticleState::push_back(float px, float py, float pz, float pvx, float pvy, float pvz) {
  const auto next = static_cast<uint32_t>(size());
  x.push_back(px);
  y.push_back(py);
  z.push_back(pz);
  vx.push_back(pvx);
  vy.push_back(pvy);
  vz.push_back(pvz);
  for (auto* a : {&ax, &ay, &az, &density, &pressure}) a->push_back(0.0f);
  id.push_back(next);
}

}  // namespace sph
