#include "sph/solver_pbf_macklin2013.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstring>
#include <numbers>
#include <type_traits>

#include <immintrin.h>

#include "fluid_pass.h"
#include "neighbor_lists.h"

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

// The list passes' group loop. As in fluid_pass.h (see SPH_SLOT_LOOP there): fn is copied and
// flattened in, so the constants it captures become registers and broadcasts, and no load is
// sunk into a branch the vectoriser cannot mask.
constexpr long kGroupChunk = detail::kSlotChunk / detail::NeighborLists::kLanes;
template <class Fn>
[[gnu::flatten, gnu::optimize("no-tree-sink")]] void group_slots(detail::ChunkQueue& queue,
                                                                 size_t groups, const Fn& shared) {
  const Fn fn = shared;
  detail::take_chunks(queue, [&](long c) {
    const size_t begin = static_cast<size_t>(c) * kGroupChunk;
    const size_t end = std::min(groups, begin + kGroupChunk);
    for (size_t g = begin; g < end; ++g) fn(g);
  });
}

// Calls fn(g) for every group of NeighborLists::kLanes slots, in chunks of kSlotChunk slots
// from each thread's share first (ChunkQueue, loop_schedule.h).
template <class Fn>
void for_each_group(int threads, size_t groups, const Fn& fn) {
  static_assert(std::is_trivially_copyable_v<Fn>, "fn is copied per thread");
  detail::ChunkQueue queue;
  queue.reset(static_cast<long>((groups + kGroupChunk - 1) / kGroupChunk), threads);
#pragma omp parallel num_threads(threads)
  group_slots(queue, groups, fn);
}

// One lane per slot of a NeighborLists group, as GCC vector extensions: the compiler maps
// them onto one zmm register (AVX-512) or two ymm (AVX2). The auto-vectoriser did not
// vectorise these loops across a group's slots (GCC 12: "data ref analysis failed" on the
// indexed loads), and across one slot's ~30 pairs its omp-simd lane reductions cost more
// than the pairs.
constexpr size_t kLanes = detail::NeighborLists::kLanes;
typedef float vf __attribute__((vector_size(kLanes * sizeof(float))));
typedef int32_t vi __attribute__((vector_size(kLanes * sizeof(int32_t))));

inline vf splat(float v) {
  return vf{} + v;
}
inline vf load(const float* p) {
  vf v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
inline vi load_index(const int32_t* p) {
  vi v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
inline vi load_counts(const uint32_t* p) {
  vi v;
  std::memcpy(&v, p, sizeof v);  // counts < 2^31
  return v;
}
inline vf select(vi mask, vf a, vf b) {
  return mask ? a : b;
}
inline vf clamp(vf v, float lo, float hi) {
  v = select(v < lo, splat(lo), v);
  return select(v > hi, splat(hi), v);
}
// A group's lanes of a slot-ordered array (the last group may be partial: its extra lanes
// repeat slot n - 1 and are never stored).
inline vf load_lanes(const float* a, size_t i0, size_t n) {
  if (i0 + kLanes <= n) return load(a + i0);
  vf v;
  for (size_t l = 0; l < kLanes; ++l) v[l] = a[std::min(i0 + l, n - 1)];
  return v;
}
inline void store_lanes(float* a, size_t i0, size_t n, vf v) {
  if (i0 + kLanes <= n) {
    std::memcpy(a + i0, &v, sizeof v);
    return;
  }
  for (size_t l = 0; i0 + l < n; ++l) a[i0 + l] = v[l];
}
inline vf gather(const float* base, vi j) {
#if defined(__AVX512F__)
  // The masked form: GCC 12's unmasked one warns of an uninitialised source.
  return reinterpret_cast<vf>(
      _mm512_mask_i32gather_ps(_mm512_setzero_ps(), 0xFFFF, reinterpret_cast<__m512i>(j), base, 4));
#elif defined(__AVX2__)
  // Two halves of 8; the types are 64 bytes either way.
  const __m256i* h = reinterpret_cast<const __m256i*>(&j);
  const __m256 lo = _mm256_i32gather_ps(base, _mm256_loadu_si256(h), 4);
  const __m256 hi = _mm256_i32gather_ps(base, _mm256_loadu_si256(h + 1), 4);
  vf v;
  std::memcpy(&v, &lo, sizeof lo);
  std::memcpy(reinterpret_cast<char*>(&v) + sizeof lo, &hi, sizeof hi);
  return v;
#else
  vf v;
  for (size_t l = 0; l < kLanes; ++l) v[l] = base[j[l]];
  return v;
#endif
}
inline vf vsqrt(vf v) {
#if defined(__AVX512F__)
  return reinterpret_cast<vf>(
      _mm512_mask_sqrt_ps(_mm512_setzero_ps(), 0xFFFF, reinterpret_cast<__m512>(v)));
#else
  for (size_t l = 0; l < kLanes; ++l) v[l] = std::sqrt(v[l]);  // vectorised (no errno)
  return v;
#endif
}
// Records (a, b, c, d) of 4 floats at p4 + 4 j, one per lane, split into 4 vectors. Gathers
// cost ~17 ns each on the Zen 5 this was measured on (AVX-512 vgatherdps, 16 lanes), 16 loads
// of 16 bytes and the transposing shuffles ~5 ns for all four fields (a scratch loop of
// random rows in L2): the passes load a neighbour's x, y, z (and lambda or nothing) this way.
inline void load_records(const float* p4, vi j, vf& a, vf& b, vf& c, vf& d) {
#if defined(__AVX512F__)
  int32_t jj[kLanes];
  std::memcpy(jj, &j, sizeof j);
  // The all-lanes masked forms: GCC 12's unmasked ones warn of an uninitialised source.
  constexpr __mmask16 kAll = 0xFFFF;
  // r_m holds the records of lanes m, m + 4, m + 8, m + 12 in its 4 quarters.
  __m512 r[4];
  for (int m = 0; m < 4; ++m) {
    __m512 v = _mm512_maskz_broadcast_f32x4(kAll, _mm_loadu_ps(p4 + 4 * jj[m]));
    v = _mm512_maskz_insertf32x4(kAll, v, _mm_loadu_ps(p4 + 4 * jj[m + 4]), 1);
    v = _mm512_maskz_insertf32x4(kAll, v, _mm_loadu_ps(p4 + 4 * jj[m + 8]), 2);
    r[m] = _mm512_maskz_insertf32x4(kAll, v, _mm_loadu_ps(p4 + 4 * jj[m + 12]), 3);
  }
  // A 4 x 4 transpose in each quarter: quarter k of the results holds lanes 4k .. 4k + 3.
  const __m512d t0 = _mm512_castps_pd(_mm512_maskz_unpacklo_ps(kAll, r[0], r[1]));
  const __m512d t1 = _mm512_castps_pd(_mm512_maskz_unpackhi_ps(kAll, r[0], r[1]));
  const __m512d t2 = _mm512_castps_pd(_mm512_maskz_unpacklo_ps(kAll, r[2], r[3]));
  const __m512d t3 = _mm512_castps_pd(_mm512_maskz_unpackhi_ps(kAll, r[2], r[3]));
  a = reinterpret_cast<vf>(_mm512_castpd_ps(_mm512_maskz_unpacklo_pd(0xFF, t0, t2)));
  b = reinterpret_cast<vf>(_mm512_castpd_ps(_mm512_maskz_unpackhi_pd(0xFF, t0, t2)));
  c = reinterpret_cast<vf>(_mm512_castpd_ps(_mm512_maskz_unpacklo_pd(0xFF, t1, t3)));
  d = reinterpret_cast<vf>(_mm512_castpd_ps(_mm512_maskz_unpackhi_pd(0xFF, t1, t3)));
#else
  for (size_t l = 0; l < kLanes; ++l) {
    const float* q = p4 + 4 * static_cast<size_t>(j[l]);
    a[l] = q[0], b[l] = q[1], c[l] = q[2], d[l] = q[3];
  }
#endif
}
// Writes the group's lanes of (a, b, c, d) as records of 4 floats at p4 + 4 i.
inline void store_records(float* p4, size_t i0, size_t n, vf a, vf b, vf c, vf d) {
  const size_t lanes = std::min<size_t>(kLanes, n - i0);
  for (size_t l = 0; l < lanes; ++l) {
    float* q = p4 + 4 * (i0 + l);
    q[0] = a[l], q[1] = b[l], q[2] = c[l], q[3] = d[l];
  }
}

inline vf pow_whole(vf q, int n) {
  const vf q2 = q * q, q4 = q2 * q2;
  vf r = (n & 1) ? q : splat(1.0f);
  if (n & 2) r *= q2;
  if (n & 4) r *= q4;
  if (n & 8) r *= q4 * q4;
  return r;
}

// PbfKernels on a group's lanes, with the same float operations lane by lane.
struct VKernels {
  float h, h2, poly6, spiky;
  explicit VKernels(const PbfKernels& k) : h(k.h), h2(k.h2), poly6(k.poly6), spiky(k.spiky) {}
  vf w(vf r2) const {
    const vf t = h2 - r2;
    return select(r2 < h2, poly6 * t * t * t, vf{});
  }
  // grad W_spiky's factor where near, 0 elsewhere (r taken safe off-support).
  vf grad(vf r2, vi near) const {
    const vf r = vsqrt(select(near, r2, splat(0.25f * h2)));
    const vf t = h - r;
    return select(near, spiky * t * t / r, vf{});
  }
};

}  // namespace

SolverPbfMacklin2013::SolverPbfMacklin2013()
    : scratch_(new detail::PassScratch), lists_(new detail::NeighborLists) {}
SolverPbfMacklin2013::~SolverPbfMacklin2013() = default;

void SolverPbfMacklin2013::resize(size_t n) {
  for (auto* a : {&x0_, &y0_, &z0_, &lambda_, &gbx_, &gby_, &gbz_, &dx_, &dy_, &dz_, &wx_, &wy_,
                  &wz_, &wmag_, &err_, &nbr_}) {
    a->resize(n);
  }
  for (auto* a : {&pos4_, &q4_, &vel4_}) a->resize(4 * n);
}

size_t SolverPbfMacklin2013::memory_bytes() const {
  size_t b = scratch_->memory_bytes() + lists_->memory_bytes();
  for (auto* a : {&x0_, &y0_, &z0_, &lambda_, &gbx_, &gby_, &gbz_, &dx_, &dy_, &dz_, &wx_, &wy_,
                  &wz_, &wmag_, &err_, &nbr_, &pos4_, &q4_, &vel4_}) {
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
  detail::for_each_slot_chunk(threads, n, [&](size_t begin, size_t end) {
#pragma omp simd
    for (size_t i = begin; i < end; ++i) {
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
  });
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
  const float negative_scale = static_cast<float>(p.negative_pressure_scale);

  // Algorithm 1, lines 5-7: the neighbours at x*, kept through the iterations. The passes
  // recompute r from the current positions; a pair that enters h during the iterations is
  // missed, as in the paper (its weight near r = h is ~0).
  detail::NeighborLists& nl = *lists_;
  nl.build(ctx, s, ps, h2);
  // The neighbours' positions as records (load_records).
  detail::for_each_slot_chunk(ctx.threads, n, [&](size_t begin, size_t end) {
#pragma omp simd
    for (size_t i = begin; i < end; ++i) {
      pos4_[4 * i] = s.x[i];
      pos4_[4 * i + 1] = s.y[i];
      pos4_[4 * i + 2] = s.z[i];
      pos4_[4 * i + 3] = 0.0f;
    }
  });
  const float w0 = k.w(0.0f);  // the self term of the density, not in the lists
  const float to_pressure = -rho0 / (dt * dt);
  const VKernels vk(k);

  for (int it = 0; it < iterations; ++it) {
    const bool last = it + 1 == iterations;
    // eqs. (2), (8), (9), (11): density with the boundary's share (Akinci 2012 eq. 6), the
    // constraint's gradients and lambda_i. One lane per slot of the group.
    // The positions and lambda go to q4_ as records for the next pass.
    for_each_group(
        ctx.threads, nl.groups(),
        [&, x = s.x.data(), y = s.y.data(), z = s.z.data(), p4 = pos4_.data()](size_t g) {
          const size_t i0 = g * kLanes;
          const vi cnt = load_counts(nl.fluid_sizes(g));
          const vf xi = load_lanes(x, i0, n), yi = load_lanes(y, i0, n), zi = load_lanes(z, i0, n);
          vf sum = splat(w0), gx = {}, gy = {}, gz = {}, g2 = {};
          const int32_t* nj = nl.fluid(g);
          for (int q = 0, depth = static_cast<int>(nl.fluid_depth(g)); q < depth;
               ++q, nj += kLanes) {
            vf xj, yj, zj, unused;
            load_records(p4, load_index(nj), xj, yj, zj, unused);
            const vf dx = xi - xj, dy = yi - yj, dz = zi - zj;
            const vf r2 = dx * dx + dy * dy + dz * dz;
            const vi real = cnt > q;  // padding repeats a slot of the group
            const vi near = real & (r2 < vk.h2) & (r2 > 0.0f);
            const vf gr = vk.grad(r2, near);
            sum += select(real, vk.w(r2), vf{});
            gx += gr * dx;
            gy += gr * dy;
            gz += gr * dz;
            // eq. (9), k = j: |grad_j C_i|^2 = (m/rho0)^2 g^2 r^2 (the factor applied below)
            g2 += gr * gr * r2;
          }
          vf bsum = {}, bgx = {}, bgy = {}, bgz = {};
          const float* b = nl.boundary(g);
          for (uint32_t q = 0, depth = nl.boundary_depth(g); q < depth; ++q, b += 4 * kLanes) {
            const vf dx = xi - load(b), dy = yi - load(b + kLanes), dz = zi - load(b + 2 * kLanes);
            const vf bv = load(b + 3 * kLanes);
            const vf r2 = dx * dx + dy * dy + dz * dz;
            const vf gr = bv * vk.grad(r2, (r2 < vk.h2) & (r2 > 0.0f));
            bsum += bv * vk.w(r2);
            bgx += gr * dx;
            bgy += gr * dy;
            bgz += gr * dz;
          }
          const vf rho = mass * sum + rho0 * bsum;
          // eq. (1): C_i = rho_i / rho0 - 1; eq. (8), k = i: grad_i C_i, the boundary's share
          // included (the boundary is kinematic, not projected, so it adds no k = b term).
          const vf c0 = rho * inv_rho0 - 1.0f;
          const vf c = select(c0 < 0.0f, negative_scale * c0, c0);
          const vf cx = vol * gx + bgx, cy = vol * gy + bgy, cz = vol * gz + bgz;
          const vf denom = cx * cx + cy * cy + cz * cz + vol * vol * g2 + eps;
          const vf lam = -c / denom;  // eq. (11)
          store_lanes(s.density.data(), i0, n, rho);
          store_lanes(lambda_.data(), i0, n, lam);
          store_records(q4_.data(), i0, n, xi, yi, zi, lam);
          // The pressure whose acceleration over dt^2 is the last correction (for display).
          if (last) store_lanes(s.pressure.data(), i0, n, to_pressure * lam);
          store_lanes(gbx_.data(), i0, n, bgx);
          store_lanes(gby_.data(), i0, n, bgy);
          store_lanes(gbz_.data(), i0, n, bgz);
        });

    // eq. (14): dp_i = (m/rho0) sum_j (lambda_i + lambda_j + s_corr) grad W_ij, plus the
    // boundary's lambda_i sum_b V_b grad W_ib (lambda_b = 0, see the header). Algorithm 1,
    // lines 17-19: x* + dp_i kept in the box, written apart (Jacobi: all corrections from the
    // same positions) and swapped in after the pass.
    for_each_group(
        ctx.threads, nl.groups(),
        [&, x = s.x.data(), y = s.y.data(), z = s.z.data(), lam = lambda_.data(), ox = dx_.data(),
         oy = dy_.data(), oz = dz_.data(), q4 = q4_.data(), p4 = pos4_.data()](size_t g) {
          const size_t i0 = g * kLanes;
          const vi cnt = load_counts(nl.fluid_sizes(g));
          const vf xi = load_lanes(x, i0, n), yi = load_lanes(y, i0, n), zi = load_lanes(z, i0, n),
                   li = load_lanes(lam, i0, n);
          vf px = {}, py = {}, pz = {};
          const int32_t* nj = nl.fluid(g);
          for (int q = 0, depth = static_cast<int>(nl.fluid_depth(g)); q < depth;
               ++q, nj += kLanes) {
            vf xj, yj, zj, lj;
            load_records(q4, load_index(nj), xj, yj, zj, lj);
            const vf dx = xi - xj, dy = yi - yj, dz = zi - zj;
            const vf r2 = dx * dx + dy * dy + dz * dz;
            const vi near = (cnt > q) & (r2 < vk.h2) & (r2 > 0.0f);
            const vf gr = vk.grad(r2, near);
            const vf scorr = -scorr_k * pow_whole(vk.w(r2) * inv_w_dq, scorr_n);
            const vf f = (li + lj + scorr) * gr;
            px += f * dx;
            py += f * dy;
            pz += f * dz;
          }
          const vf gbx = load_lanes(gbx_.data(), i0, n), gby = load_lanes(gby_.data(), i0, n),
                   gbz = load_lanes(gbz_.data(), i0, n);
          const vf nx = clamp(xi + (vol * px + li * gbx), lo[0], hi[0]);
          const vf ny = clamp(yi + (vol * py + li * gby), lo[1], hi[1]);
          const vf nz = clamp(zi + (vol * pz + li * gbz), lo[2], hi[2]);
          store_lanes(ox, i0, n, nx);
          store_lanes(oy, i0, n, ny);
          store_lanes(oz, i0, n, nz);
          // This pass reads q4_, not pos4_, so the new positions can go there at once.
          store_records(p4, i0, n, nx, ny, nz, vf{});
        });
    s.x.swap(dx_);
    s.y.swap(dy_);
    s.z.swap(dz_);
  }

  // Obstacles and walls: the last resort, then line 21: v = (x* - x) / dt. ax..az start as
  // what the constraints added to the predicted velocity (v holds v + dt g here), plus g.
  detail::keep_inside(ctx, s, dt);
  const float inv_dt = 1.0f / dt;
  const float gx = static_cast<float>(p.gravity.x), gy = static_cast<float>(p.gravity.y),
              gz = static_cast<float>(p.gravity.z);
  detail::for_each_slot_chunk(ctx.threads, n, [&](size_t begin, size_t end) {
#pragma omp simd
    for (size_t i = begin; i < end; ++i) {
      const float vx = (s.x[i] - x0_[i]) * inv_dt;
      const float vy = (s.y[i] - y0_[i]) * inv_dt;
      const float vz = (s.z[i] - z0_[i]) * inv_dt;
      s.ax[i] = (vx - s.vx[i]) * inv_dt + gx;
      s.ay[i] = (vy - s.vy[i]) * inv_dt + gy;
      s.az[i] = (vz - s.vz[i]) * inv_dt + gz;
      s.vx[i] = vx;
      s.vy[i] = vy;
      s.vz[i] = vz;
      // The final passes' records: positions after the walls' clamp, and velocities.
      pos4_[4 * i] = s.x[i];
      pos4_[4 * i + 1] = s.y[i];
      pos4_[4 * i + 2] = s.z[i];
      vel4_[4 * i] = vx;
      vel4_[4 * i + 1] = vy;
      vel4_[4 * i + 2] = vz;
      vel4_[4 * i + 3] = 0.0f;
    }
  });

  // At the corrected positions: the density (what the iterations left), eq. (15) vorticity
  // omega_i = sum_j (m/rho0) grad_i W_ij x (v_j - v_i) (only with confinement on), and eq.
  // (17) XSPH c sum_j (m/rho0) (v_j - v_i) W_ij. Without confinement XSPH is applied here:
  // the new velocity goes to dx_..dz_ (v_j must stay as it was, Jacobi) and is swapped in.
  const auto final_pass = [&]<bool kVort>() {
    for_each_group(
        ctx.threads, nl.groups(),
        [&, x = s.x.data(), y = s.y.data(), z = s.z.data(), vx = s.vx.data(), vy = s.vy.data(),
         vz = s.vz.data(), ox = dx_.data(), oy = dy_.data(), oz = dz_.data(), p4 = pos4_.data(),
         v4 = vel4_.data()](size_t g) {
          const size_t i0 = g * kLanes;
          const vi cnt = load_counts(nl.fluid_sizes(g));
          const vf xi = load_lanes(x, i0, n), yi = load_lanes(y, i0, n), zi = load_lanes(z, i0, n);
          const vf vxi = load_lanes(vx, i0, n), vyi = load_lanes(vy, i0, n),
                   vzi = load_lanes(vz, i0, n);
          vf sum = splat(w0), wox = {}, woy = {}, woz = {}, ux = {}, uy = {}, uz = {};
          vi near_count = {};
          const int32_t* nj = nl.fluid(g);
          for (int q = 0, depth = static_cast<int>(nl.fluid_depth(g)); q < depth;
               ++q, nj += kLanes) {
            const vi j = load_index(nj);
            vf xj, yj, zj, vxj, vyj, vzj, unused;
            load_records(p4, j, xj, yj, zj, unused);
            load_records(v4, j, vxj, vyj, vzj, unused);
            const vf dx = xi - xj, dy = yi - yj, dz = zi - zj;
            const vf r2 = dx * dx + dy * dy + dz * dz;
            const vi real = cnt > q;
            const vf w = select(real, vk.w(r2), vf{});
            const vf wx = vxj - vxi, wy = vyj - vyi, wz = vzj - vzi;
            sum += w;
            near_count -= real & (r2 < vk.h2);  // true is -1
            if constexpr (kVort) {
              const vf gr = vk.grad(r2, real & (r2 < vk.h2) & (r2 > 0.0f));
              // grad W = g (dx, dy, dz); its cross product with v_j - v_i
              wox += gr * (dy * wz - dz * wy);
              woy += gr * (dz * wx - dx * wz);
              woz += gr * (dx * wy - dy * wx);
            }
            ux += w * wx;
            uy += w * wy;
            uz += w * wz;
          }
          vf bsum = {};
          const float* b = nl.boundary(g);
          for (uint32_t q = 0, depth = nl.boundary_depth(g); q < depth; ++q, b += 4 * kLanes) {
            const vf dx = xi - load(b), dy = yi - load(b + kLanes), dz = zi - load(b + 2 * kLanes);
            bsum += load(b + 3 * kLanes) * vk.w(dx * dx + dy * dy + dz * dz);
          }
          const vf rho = mass * sum + rho0 * bsum;
          store_lanes(s.density.data(), i0, n, rho);
          const vf err = rho * inv_rho0 - 1.0f;
          store_lanes(err_.data(), i0, n, select(err > 0.0f, err, vf{}));
          store_lanes(nbr_.data(), i0, n, __builtin_convertvector(near_count, vf));
          const vf cx = xsph * vol * ux, cy = xsph * vol * uy, cz = xsph * vol * uz;
          if constexpr (kVort) {
            const vf ax = vol * wox, ay = vol * woy, az = vol * woz;
            store_lanes(wx_.data(), i0, n, ax);
            store_lanes(wy_.data(), i0, n, ay);
            store_lanes(wz_.data(), i0, n, az);
            store_lanes(wmag_.data(), i0, n, vsqrt(ax * ax + ay * ay + az * az));
            store_lanes(ox, i0, n, cx);
            store_lanes(oy, i0, n, cy);
            store_lanes(oz, i0, n, cz);
          } else {
            // Line 22: v += XSPH, added to the substep's acceleration.
            store_lanes(ox, i0, n, vxi + cx);
            store_lanes(oy, i0, n, vyi + cy);
            store_lanes(oz, i0, n, vzi + cz);
            store_lanes(s.ax.data(), i0, n, load_lanes(s.ax.data(), i0, n) + cx * inv_dt);
            store_lanes(s.ay.data(), i0, n, load_lanes(s.ay.data(), i0, n) + cy * inv_dt);
            store_lanes(s.az.data(), i0, n, load_lanes(s.az.data(), i0, n) + cz * inv_dt);
          }
        });
  };

  if (vort > 0.0f) {
    final_pass.template operator()<true>();
    // eq. (16): f_i = epsilon (N x omega_i), N = eta / |eta|, eta = grad |omega| at i (SPH
    // difference form sum_j (m/rho0) (|omega_j| - |omega_i|) grad W_ij), as an acceleration
    // (into gbx_, free after the iterations).
    for_each_group(ctx.threads, nl.groups(),
                   [&, x = s.x.data(), y = s.y.data(), z = s.z.data(), om = wmag_.data(),
                    p4 = pos4_.data()](size_t g) {
                     const size_t i0 = g * kLanes;
                     const vi cnt = load_counts(nl.fluid_sizes(g));
                     const vf xi = load_lanes(x, i0, n), yi = load_lanes(y, i0, n),
                              zi = load_lanes(z, i0, n);
                     const vf omi = load_lanes(om, i0, n);
                     vf ex = {}, ey = {}, ez = {};
                     const int32_t* nj = nl.fluid(g);
                     for (int q = 0, depth = static_cast<int>(nl.fluid_depth(g)); q < depth;
                          ++q, nj += kLanes) {
                       const vi j = load_index(nj);
                       vf xj, yj, zj, unused;
                       load_records(p4, j, xj, yj, zj, unused);
                       const vf dx = xi - xj, dy = yi - yj, dz = zi - zj;
                       const vf r2 = dx * dx + dy * dy + dz * dz;
                       const vf gr = (gather(om, j) - omi) *
                                     vk.grad(r2, (cnt > q) & (r2 < vk.h2) & (r2 > 0.0f));
                       ex += gr * dx;
                       ey += gr * dy;
                       ez += gr * dz;
                     }
                     const size_t lanes = std::min<size_t>(kLanes, n - i0);
                     for (size_t l = 0; l < lanes; ++l) {
                       const size_t i = i0 + l;
                       const float len = std::sqrt(ex[l] * ex[l] + ey[l] * ey[l] + ez[l] * ez[l]);
                       const float inv = len > 0.0f ? vort / len : 0.0f;
                       const float nx = ex[l] * inv, ny = ey[l] * inv, nz = ez[l] * inv;
                       gbx_[i] = ny * wz_[i] - nz * wy_[i];
                       gby_[i] = nz * wx_[i] - nx * wz_[i];
                       gbz_[i] = nx * wy_[i] - ny * wx_[i];
                     }
                   });
    // Line 22: v += dt f_vorticity + XSPH, both added to the substep's acceleration.
    detail::for_each_slot_chunk(ctx.threads, n, [&](size_t begin, size_t end) {
#pragma omp simd
      for (size_t i = begin; i < end; ++i) {
        s.vx[i] += dt * gbx_[i] + dx_[i];
        s.vy[i] += dt * gby_[i] + dy_[i];
        s.vz[i] += dt * gbz_[i] + dz_[i];
        s.ax[i] += gbx_[i] + dx_[i] * inv_dt;
        s.ay[i] += gby_[i] + dy_[i] * inv_dt;
        s.az[i] += gbz_[i] + dz_[i] * inv_dt;
      }
    });
  } else {
    final_pass.template operator()<false>();
    s.vx.swap(dx_);
    s.vy.swap(dy_);
    s.vz.swap(dz_);
  }

  // XSPH against the walls and obstacles relative to their velocity (fluid_pass.h), after the
  // fluid's: boundary_friction times c, with the same poly6 kernel.
  const float xsph_b = static_cast<float>(p.boundary_friction) * xsph;
  if (xsph_b > 0.0f && ctx.boundary != nullptr && ctx.boundary->size() > 0) {
    detail::for_each_boundary(ctx, s, ps, true, [&](long i, size_t bn, const Neighborhood& bb) {
      const detail::Gradient d =
          detail::boundary_xsph([&k](float r2) { return k.w(r2); }, bb, bn, 4, s.x[i], s.y[i],
                                s.z[i], s.vx[i], s.vy[i], s.vz[i], xsph_b);
      s.vx[i] += d.x;
      s.vy[i] += d.y;
      s.vz[i] += d.z;
      s.ax[i] += d.x * inv_dt;
      s.ay[i] += d.y * inv_dt;
      s.az[i] += d.z * inv_dt;
    });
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
