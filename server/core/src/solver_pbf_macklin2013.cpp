#include "sph/solver_pbf_macklin2013.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <numbers>

#include "fluid_pass.h"

namespace sph {

namespace {

// Poly6 and spiky (Müller et al. 2003, eqs. 20, 21) as the paper uses them, branch-free so the
// padded hood loops vectorise: far padding (r2 = 1e60) and r >= h give exactly 0.
struct PbfKernels {
  float h, h2;
  float poly6;  // 315 / (64 pi h^9)
  float spiky;  // -45 / (pi h^6)

  explicit PbfKernels(double hd)
      : h(static_cast<float>(hd)),
        h2(static_cast<float>(hd * hd)),
        poly6(static_cast<float>(315.0 / (64.0 * std::numbers::pi * std::pow(hd, 9)))),
        spiky(static_cast<float>(-45.0 / (std::numbers::pi * std::pow(hd, 6)))) {}

  // W_poly6 from r^2.
  float w(float r2) const {
    const float t = h2 - r2;
    return r2 < h2 ? poly6 * t * t * t : 0.0f;
  }
  // grad W_spiky = g(r) (x_i - x_j); r must be > 0 (callers substitute a safe r off-support).
  float grad(float r) const {
    const float t = h - r;
    return r < h ? spiky * t * t / r : 0.0f;
  }
};

// q^n for a whole n in 1..8 without a loop or pow in the vector loop: the binary digits of n.
inline float pow_whole(float q, int n) {
  const float q2 = q * q, q4 = q2 * q2;
  float r = (n & 1) ? q : 1.0f;
  r *= (n & 2) ? q2 : 1.0f;
  r *= (n & 4) ? q4 : 1.0f;
  r *= (n & 8) ? q4 * q4 : 1.0f;
  return r;
}

}  // namespace

SolverPbfMacklin2013::SolverPbfMacklin2013() : scratch_(new detail::PassScratch) {}
SolverPbfMacklin2013::~SolverPbfMacklin2013() = default;

void SolverPbfMacklin2013::resize(size_t n) {
  for (auto* a : {&x0_, &y0_, &z0_, &lambda_, &gbx_, &gby_, &gbz_, &dx_, &dy_, &dz_, &wx_, &wy_,
                  &wz_, &wmag_, &err_, &nbr_}) {
    a->resize(n);
  }
}

size_t SolverPbfMacklin2013::memory_bytes() const {
  size_t b = scratch_->memory_bytes();
  for (auto* a : {&x0_, &y0_, &z0_, &lambda_, &gbx_, &gby_, &gbz_, &dx_, &dy_, &dz_, &wx_, &wy_,
                  &wz_, &wmag_, &err_, &nbr_}) {
    b += a->capacity() * sizeof(float);
  }
  return b;
}

int SolverPbfMacklin2013::substeps(const Params& p) const {
  return std::max(1, static_cast<int>(p.pbf_substeps));
}

void SolverPbfMacklin2013::predict(const Params& p, const Box& domain, ParticleState& s, double dt,
                                   int threads) {
  const size_t n = s.size();
  if (x0_.size() != n) resize(n);
  const float t = static_cast<float>(dt);
  const float gx = static_cast<float>(p.gravity.x), gy = static_cast<float>(p.gravity.y),
              gz = static_cast<float>(p.gravity.z);
  const float lo[3] = {static_cast<float>(domain.min.x), static_cast<float>(domain.min.y),
                       static_cast<float>(domain.min.z)};
  const float hi[3] = {static_cast<float>(domain.max.x), static_cast<float>(domain.max.y),
                       static_cast<float>(domain.max.z)};
  // Algorithm 1, lines 2-3: v += dt g, x* = x + dt v; x* kept inside the box (line 8's
  // collision response for the walls; the boundary particles and the final clamp do the rest).
  const long count = static_cast<long>(n);
#pragma omp parallel for simd num_threads(threads) schedule(dynamic, ::sph::detail::kSlotChunk)
  for (long i = 0; i < count; ++i) {
    x0_[i] = s.x[i];
    y0_[i] = s.y[i];
    z0_[i] = s.z[i];
    s.vx[i] += t * gx;
    s.vy[i] += t * gy;
    s.vz[i] += t * gz;
    s.x[i] = std::clamp(s.x[i] + t * s.vx[i], lo[0], hi[0]);
    s.y[i] = std::clamp(s.y[i] + t * s.vy[i], lo[1], hi[1]);
    s.z[i] = std::clamp(s.z[i] + t * s.vz[i], lo[2], hi[2]);
  }
}

SolverStepInfo SolverPbfMacklin2013::step(const SolverContext& ctx, ParticleState& s) {
  const size_t n = s.size();
  assert(x0_.size() == n);
  detail::PassScratch& ps = *scratch_;
  ps.prepare(ctx.threads);
  const Params& p = ctx.params;
  const double hd = p.smoothing_length();
  const PbfKernels k(hd);
  const float h2 = k.h2;
  const int substeps = std::max(1, static_cast<int>(p.pbf_substeps));
  const double dt_d = p.time_step / substeps;
  const float dt = static_cast<float>(dt_d);
  const float mass = static_cast<float>(p.particle_mass());
  const float rho0 = static_cast<float>(p.rest_density);
  const float inv_rho0 = 1.0f / rho0;
  const float vol = mass * inv_rho0;  // m / rho0
  const float eps = static_cast<float>(p.pbf_relaxation / (hd * hd));
  // eq. (13): s_corr = -k (W(r) / W(dq))^n, k in units of h^2 (lambda is in m^2).
  const float scorr_k = static_cast<float>(p.pbf_scorr_k * hd * hd);
  const int scorr_n = std::clamp(static_cast<int>(p.pbf_scorr_n), 1, 8);
  const float dq = static_cast<float>(p.pbf_scorr_dq * hd);
  const float inv_w_dq = 1.0f / k.w(dq * dq);
  const float xsph = static_cast<float>(p.pbf_xsph);
  const float vort = static_cast<float>(p.pbf_vorticity);
  const int iterations = std::max(1, static_cast<int>(p.pbf_iterations));
  const Box& d = ctx.domain;
  const float lo[3] = {static_cast<float>(d.min.x), static_cast<float>(d.min.y),
                       static_cast<float>(d.min.z)};
  const float hi[3] = {static_cast<float>(d.max.x), static_cast<float>(d.max.y),
                       static_cast<float>(d.max.z)};
  const long count = static_cast<long>(n);
  const float negative_scale = static_cast<float>(p.negative_pressure_scale);

  for (int it = 0; it < iterations; ++it) {
    // eqs. (2), (8), (9), (11): density with the boundary's share (Akinci 2012 eq. 6), the
    // constraint's gradients and lambda_i.
    detail::for_each_fluid_and_boundary(
        ctx, s, ps, {s.x.data(), s.y.data(), s.z.data()},
        [&](long i, const Neighborhood& nb, size_t bn, const Neighborhood& bb) {
          const float* x = nb.field(0);
          const float* y = nb.field(1);
          const float* z = nb.field(2);
          const size_t m = nb.padded();
          const float xi = s.x[i], yi = s.y[i], zi = s.z[i];
          float sum = 0.0f, gx = 0.0f, gy = 0.0f, gz = 0.0f, g2 = 0.0f;
#pragma omp simd reduction(+ : sum, gx, gy, gz, g2)
          for (size_t j = 0; j < m; ++j) {
            const float dx = xi - x[j], dy = yi - y[j], dz = zi - z[j];
            const float r2 = dx * dx + dy * dy + dz * dz;
            const bool near = r2 < h2 && r2 > 0.0f;
            const float r = std::sqrt(near ? r2 : 0.25f * h2);
            const float g = near ? k.grad(r) : 0.0f;
            sum += k.w(r2);
            gx += g * dx;
            gy += g * dy;
            gz += g * dz;
            // eq. (9), k = j: |grad_j C_i|^2 = (m/rho0)^2 g^2 r^2 (the factor applied below)
            g2 += near ? g * g * r2 : 0.0f;  // padding: r2 = inf
          }
          float bsum = 0.0f, bgx = 0.0f, bgy = 0.0f, bgz = 0.0f;
          if (bn > 0) {
            const float* bx = bb.field(0);
            const float* by = bb.field(1);
            const float* bz = bb.field(2);
            const float* bv = bb.field(3);
            const size_t bm = bb.padded();
#pragma omp simd reduction(+ : bsum, bgx, bgy, bgz)
            for (size_t j = 0; j < bm; ++j) {
              const float dx = xi - bx[j], dy = yi - by[j], dz = zi - bz[j];
              const float r2 = dx * dx + dy * dy + dz * dz;
              const bool near = r2 < h2 && r2 > 0.0f;
              const float r = std::sqrt(near ? r2 : 0.25f * h2);
              const float g = near ? bv[j] * k.grad(r) : 0.0f;
              bsum += bv[j] * k.w(r2);
              bgx += g * dx;
              bgy += g * dy;
              bgz += g * dz;
            }
          }
          const float rho = mass * sum + rho0 * bsum;
          s.density[i] = rho;
          // eq. (1): C_i = rho_i / rho0 - 1; eq. (8), k = i: grad_i C_i, the boundary's share
          // included (the boundary does not move, so it adds no k = b term).
          const float c0 = rho * inv_rho0 - 1.0f;
          const float c = c0 < 0.0f ? negative_scale * c0 : c0;
          const float cx = vol * gx + bgx, cy = vol * gy + bgy, cz = vol * gz + bgz;
          const float denom = cx * cx + cy * cy + cz * cz + vol * vol * g2 + eps;
          lambda_[i] = -c / denom;  // eq. (11)
          gbx_[i] = bgx;
          gby_[i] = bgy;
          gbz_[i] = bgz;
        });

    // eq. (14): dp_i = (m/rho0) sum_j (lambda_i + lambda_j + s_corr) grad W_ij, plus the
    // boundary's lambda_i sum_b V_b grad W_ib (lambda_b = 0, see the header).
    detail::for_each_fluid(ctx, n, ps, {s.x.data(), s.y.data(), s.z.data(), lambda_.data()},
                           [&](long i, const Neighborhood& nb) {
                             const float* x = nb.field(0);
                             const float* y = nb.field(1);
                             const float* z = nb.field(2);
                             const float* lam = nb.field(3);
                             const size_t m = nb.padded();
                             const float xi = s.x[i], yi = s.y[i], zi = s.z[i];
                             const float li = lambda_[i];
                             float px = 0.0f, py = 0.0f, pz = 0.0f;
#pragma omp simd reduction(+ : px, py, pz)
                             for (size_t j = 0; j < m; ++j) {
                               const float dx = xi - x[j], dy = yi - y[j], dz = zi - z[j];
                               const float r2 = dx * dx + dy * dy + dz * dz;
                               const bool near = r2 < h2 && r2 > 0.0f;
                               const float r = std::sqrt(near ? r2 : 0.25f * h2);
                               const float g = near ? k.grad(r) : 0.0f;
                               const float scorr =
                                   -scorr_k * pow_whole(k.w(r2) * inv_w_dq, scorr_n);
                               const float f = (li + lam[j] + scorr) * g;
                               px += f * dx;
                               py += f * dy;
                               pz += f * dz;
                             }
                             dx_[i] = vol * px + li * gbx_[i];
                             dy_[i] = vol * py + li * gby_[i];
                             dz_[i] = vol * pz + li * gbz_[i];
                           });

    // Algorithm 1, lines 17-19 (Jacobi: all corrections from the same positions), the box's
    // collision response on x*.
#pragma omp parallel for simd num_threads(ctx.threads) schedule(dynamic, ::sph::detail::kSlotChunk)
    for (long i = 0; i < count; ++i) {
      s.x[i] = std::clamp(s.x[i] + dx_[i], lo[0], hi[0]);
      s.y[i] = std::clamp(s.y[i] + dy_[i], lo[1], hi[1]);
      s.z[i] = std::clamp(s.z[i] + dz_[i], lo[2], hi[2]);
    }
  }
  // The pressure whose acceleration over dt^2 is the last correction (for display).
  const float to_pressure = -rho0 / (dt * dt);
#pragma omp parallel for simd num_threads(ctx.threads) schedule(dynamic, ::sph::detail::kSlotChunk)
  for (long i = 0; i < count; ++i) s.pressure[i] = to_pressure * lambda_[i];

  // Obstacles and walls: the last resort, then line 21: v = (x* - x) / dt. ax..az start as
  // what the constraints added to the predicted velocity (v holds v + dt g here), plus g.
  detail::keep_inside(ctx, s);
  const float inv_dt = 1.0f / dt;
  const float gx = static_cast<float>(p.gravity.x), gy = static_cast<float>(p.gravity.y),
              gz = static_cast<float>(p.gravity.z);
#pragma omp parallel for simd num_threads(ctx.threads) schedule(dynamic, ::sph::detail::kSlotChunk)
  for (long i = 0; i < count; ++i) {
    const float vx = (s.x[i] - x0_[i]) * inv_dt;
    const float vy = (s.y[i] - y0_[i]) * inv_dt;
    const float vz = (s.z[i] - z0_[i]) * inv_dt;
    s.ax[i] = (vx - s.vx[i]) * inv_dt + gx;
    s.ay[i] = (vy - s.vy[i]) * inv_dt + gy;
    s.az[i] = (vz - s.vz[i]) * inv_dt + gz;
    s.vx[i] = vx;
    s.vy[i] = vy;
    s.vz[i] = vz;
  }

  // At the corrected positions: the density (what the iterations left), eq. (15) vorticity
  // omega_i = sum_j (m/rho0) grad_i W_ij x (v_j - v_i), and eq. (17) XSPH
  // c sum_j (m/rho0) (v_j - v_i) W_ij (into dx_).
  detail::for_each_fluid_and_boundary(
      ctx, s, ps, {s.x.data(), s.y.data(), s.z.data(), s.vx.data(), s.vy.data(), s.vz.data()},
      [&](long i, const Neighborhood& nb, size_t bn, const Neighborhood& bb) {
        const float* x = nb.field(0);
        const float* y = nb.field(1);
        const float* z = nb.field(2);
        const float* vx = nb.field(3);
        const float* vy = nb.field(4);
        const float* vz = nb.field(5);
        const size_t m = nb.padded();
        const float xi = s.x[i], yi = s.y[i], zi = s.z[i];
        const float vxi = s.vx[i], vyi = s.vy[i], vzi = s.vz[i];
        float sum = 0.0f, ox = 0.0f, oy = 0.0f, oz = 0.0f, ux = 0.0f, uy = 0.0f, uz = 0.0f;
        int cnt = 0;
#pragma omp simd reduction(+ : sum, ox, oy, oz, ux, uy, uz, cnt)
        for (size_t j = 0; j < m; ++j) {
          const float dx = xi - x[j], dy = yi - y[j], dz = zi - z[j];
          const float r2 = dx * dx + dy * dy + dz * dz;
          const bool near = r2 < h2 && r2 > 0.0f;
          const float r = std::sqrt(near ? r2 : 0.25f * h2);
          const float g = near ? k.grad(r) : 0.0f;
          const float w = k.w(r2);
          const float wx = vx[j] - vxi, wy = vy[j] - vyi, wz = vz[j] - vzi;
          sum += w;
          cnt += r2 < h2 ? 1 : 0;
          // grad W = g (dx, dy, dz); its cross product with v_j - v_i
          ox += g * (dy * wz - dz * wy);
          oy += g * (dz * wx - dx * wz);
          oz += g * (dx * wy - dy * wx);
          ux += w * wx;
          uy += w * wy;
          uz += w * wz;
        }
        float bsum = 0.0f;
        if (bn > 0) {
          const float* bx = bb.field(0);
          const float* by = bb.field(1);
          const float* bz = bb.field(2);
          const float* bv = bb.field(3);
          const size_t bm = bb.padded();
#pragma omp simd reduction(+ : bsum)
          for (size_t j = 0; j < bm; ++j) {
            const float dx = xi - bx[j], dy = yi - by[j], dz = zi - bz[j];
            bsum += bv[j] * k.w(dx * dx + dy * dy + dz * dz);
          }
        }
        const float rho = mass * sum + rho0 * bsum;
        s.density[i] = rho;
        err_[i] = std::max(rho * inv_rho0 - 1.0f, 0.0f);
        nbr_[i] = static_cast<float>(cnt - 1);
        wx_[i] = vol * ox;
        wy_[i] = vol * oy;
        wz_[i] = vol * oz;
        wmag_[i] = std::sqrt(wx_[i] * wx_[i] + wy_[i] * wy_[i] + wz_[i] * wz_[i]);
        dx_[i] = xsph * vol * ux;
        dy_[i] = xsph * vol * uy;
        dz_[i] = xsph * vol * uz;
      });

  // eq. (16): f_i = epsilon (N x omega_i), N = eta / |eta|, eta = grad |omega| at i (SPH
  // difference form sum_j (m/rho0) (|omega_j| - |omega_i|) grad W_ij), as an acceleration
  // (into gbx_, free after the iterations).
  if (vort > 0.0f) {
    detail::for_each_fluid(ctx, n, ps, {s.x.data(), s.y.data(), s.z.data(), wmag_.data()},
                           [&](long i, const Neighborhood& nb) {
                             const float* x = nb.field(0);
                             const float* y = nb.field(1);
                             const float* z = nb.field(2);
                             const float* om = nb.field(3);
                             const size_t m = nb.padded();
                             const float xi = s.x[i], yi = s.y[i], zi = s.z[i];
                             const float omi = wmag_[i];
                             float ex = 0.0f, ey = 0.0f, ez = 0.0f;
#pragma omp simd reduction(+ : ex, ey, ez)
                             for (size_t j = 0; j < m; ++j) {
                               const float dx = xi - x[j], dy = yi - y[j], dz = zi - z[j];
                               const float r2 = dx * dx + dy * dy + dz * dz;
                               const bool near = r2 < h2 && r2 > 0.0f;
                               const float r = std::sqrt(near ? r2 : 0.25f * h2);
                               const float g = near ? (om[j] - omi) * k.grad(r) : 0.0f;
                               ex += g * dx;
                               ey += g * dy;
                               ez += g * dz;
                             }
                             const float len = std::sqrt(ex * ex + ey * ey + ez * ez);
                             const float inv = len > 0.0f ? vort / len : 0.0f;
                             const float nx = ex * inv, ny = ey * inv, nz = ez * inv;
                             gbx_[i] = ny * wz_[i] - nz * wy_[i];
                             gby_[i] = nz * wx_[i] - nx * wz_[i];
                             gbz_[i] = nx * wy_[i] - ny * wx_[i];
                           });
  } else {
    std::fill(gbx_.begin(), gbx_.end(), 0.0f);
    std::fill(gby_.begin(), gby_.end(), 0.0f);
    std::fill(gbz_.begin(), gbz_.end(), 0.0f);
  }

  // Line 22: v += dt f_vorticity + XSPH, both added to the substep's acceleration.
#pragma omp parallel for simd num_threads(ctx.threads) schedule(dynamic, ::sph::detail::kSlotChunk)
  for (long i = 0; i < count; ++i) {
    s.vx[i] += dt * gbx_[i] + dx_[i];
    s.vy[i] += dt * gby_[i] + dy_[i];
    s.vz[i] += dt * gbz_[i] + dz_[i];
    s.ax[i] += gbx_[i] + dx_[i] * inv_dt;
    s.ay[i] += gby_[i] + dy_[i] * inv_dt;
    s.az[i] += gbz_[i] + dz_[i] * inv_dt;
  }

  SolverStepInfo info;
  info.dt = dt_d;
  const double nn = static_cast<double>(std::max<size_t>(n, 1));
  info.avg_neighbors = detail::fixed_block_sum(nbr_.data(), n, ctx.threads, ps.partial) / nn;
  info.avg_compression = detail::fixed_block_sum(err_.data(), n, ctx.threads, ps.partial) / nn;
  info.density_residual = info.avg_compression;
  info.density_iterations = iterations;
  return info;
}

}  // namespace sph
