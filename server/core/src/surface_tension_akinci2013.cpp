#include "sph/surface_tension_akinci2013.h"

#include <cmath>
#include <numbers>

#include "fluid_pass.h"

namespace sph {

size_t SurfaceTensionAkinci2013::memory_bytes() const {
  return (nx_.capacity() + ny_.capacity() + nz_.capacity()) * sizeof(float);
}

void SurfaceTensionAkinci2013::add_acceleration(const SolverContext& ctx, const CubicKernel& k,
                                                ParticleState& s, const float* vol,
                                                detail::PassScratch& ps) {
  const float gamma = static_cast<float>(ctx.params.surface_tension);
  if (gamma <= 0.0f) return;
  const size_t n = s.size();
  nx_.resize(n);
  ny_.resize(n);
  nz_.resize(n);
  const float h = k.h, h2 = k.h2;

  // eq. (4): n_i = h sum_j (m_j / rho_j) grad W_ij.
  detail::for_each_fluid(
      ctx, n, ps, {s.x.data(), s.y.data(), s.z.data(), vol}, [&](long i, const Neighborhood& nb) {
        const detail::Gradient g = detail::hood_gradient(k, nb, 3, s.x[i], s.y[i], s.z[i]);
        nx_[i] = h * g.x;
        ny_[i] = h * g.y;
        nz_[i] = h * g.z;
      });

  // eq. (2): C(r) = 32/(pi h^9) { (h-r)^3 r^3 for 2r > h; 2 (h-r)^3 r^3 - h^6/64 for 0 < 2r <= h }.
  const float c_norm = static_cast<float>(32.0 / (std::numbers::pi * std::pow(double(h), 9)));
  const float h6_64 = static_cast<float>(std::pow(double(h), 6) / 64.0);
  const float mass = static_cast<float>(ctx.params.particle_mass());
  const float two_rho0 = static_cast<float>(2.0 * ctx.params.rest_density);
  detail::for_each_fluid(
      ctx, n, ps,
      {s.x.data(), s.y.data(), s.z.data(), s.density.data(), nx_.data(), ny_.data(), nz_.data()},
      [&](long i, const Neighborhood& nb) {
        const float* x = nb.field(0);
        const float* y = nb.field(1);
        const float* z = nb.field(2);
        const float* rho = nb.field(3);
        const float* nxj = nb.field(4);
        const float* nyj = nb.field(5);
        const float* nzj = nb.field(6);
        const size_t m = nb.padded();
        const float xi = s.x[i], yi = s.y[i], zi = s.z[i], rhoi = s.density[i];
        const float nxi = nx_[i], nyi = ny_[i], nzi = nz_[i];
        float ax = 0, ay = 0, az = 0;
#pragma omp simd reduction(+ : ax, ay, az)
        for (size_t j = 0; j < m; ++j) {
          const float dx = xi - x[j], dy = yi - y[j], dz = zi - z[j];
          const float r2 = dx * dx + dy * dy + dz * dz;
          const bool near = r2 < h2 && r2 > 0.0f;
          const float r = std::sqrt(near ? r2 : h2);
          const float t = h - r;
          const float c3 = t * t * t * r * r * r;
          // Both arms computed before the select: a capture read in one arm only is a
          // conditional load, which GCC 12 does not vectorise (see fluid_pass.h).
          const float c_inner = 2.0f * c3 - h6_64;
          const float c = c_norm * (2.0f * r > h ? c3 : c_inner);
          // eq. (5): K_ij = 2 rho0 / (rho_i + rho_j); eqs. (1), (3) divided by m_i.
          const float kij = two_rho0 / (rhoi + rho[j]);
          const float coh = mass * c / r;
          const float cx = -gamma * kij * (coh * dx + (nxi - nxj[j]));
          const float cy = -gamma * kij * (coh * dy + (nyi - nyj[j]));
          const float cz = -gamma * kij * (coh * dz + (nzi - nzj[j]));
          ax += near ? cx : 0.0f;
          ay += near ? cy : 0.0f;
          az += near ? cz : 0.0f;
        }
        s.ax[i] += ax;
        s.ay[i] += ay;
        s.az[i] += az;
      });
}

}  // namespace sph
