#include "neighbor_lists.h"

#include "loop_schedule.h"

#include <omp.h>

#include <immintrin.h>

#include <algorithm>

#include "sph/boundary_akinci2012.h"

namespace sph::detail {

namespace {
// Grows a buffer to at least `need` elements; geometric growth, so only warm-up allocates.
template <class T>
T* room(std::vector<T>& v, size_t need) {
  if (v.size() < need) v.resize(std::max(need, v.size() + v.size() / 2));
  return v.data();
}

// The slots of hood entries within the radius, self excluded, in hood order; returns their
// count. With AVX-512 16 entries at a time by compress (the register form: the memory form is
// microcoded on Zen 4); otherwise branch-free, ~30 of ~216 candidates passing unpredictably.
uint32_t compact_fluid(const Neighborhood& nb, const int32_t* slots, float xi, float yi, float zi,
                       int32_t self, float radius2, float* r2, int32_t* out) {
  const float* x = nb.field(0);
  const float* y = nb.field(1);
  const float* z = nb.field(2);
  const size_t m = nb.padded();
  uint32_t count = 0;
#if defined(__AVX512F__)
  (void)r2;
  const __m512 vx = _mm512_set1_ps(xi), vy = _mm512_set1_ps(yi), vz = _mm512_set1_ps(zi);
  const __m512 rr = _mm512_set1_ps(radius2);
  const __m512i vs = _mm512_set1_epi32(self);
  for (size_t j = 0; j < m; j += 16) {
    const __m512 dx = _mm512_sub_ps(vx, _mm512_load_ps(x + j));
    const __m512 dy = _mm512_sub_ps(vy, _mm512_load_ps(y + j));
    const __m512 dz = _mm512_sub_ps(vz, _mm512_load_ps(z + j));
    const __m512 d2 = _mm512_add_ps(_mm512_add_ps(_mm512_mul_ps(dx, dx), _mm512_mul_ps(dy, dy)),
                                    _mm512_mul_ps(dz, dz));
    const __m512i sl = _mm512_loadu_si512(slots + j);
    const __mmask16 keep =
        _mm512_cmp_ps_mask(d2, rr, _CMP_LT_OQ) & _mm512_cmpneq_epi32_mask(sl, vs);
    _mm512_storeu_si512(out + count, _mm512_maskz_compress_epi32(keep, sl));
    count += static_cast<uint32_t>(__builtin_popcount(keep));
  }
#else
#pragma omp simd
  for (size_t j = 0; j < m; ++j) {
    const float dx = xi - x[j], dy = yi - y[j], dz = zi - z[j];
    r2[j] = dx * dx + dy * dy + dz * dz;
  }
  for (size_t j = 0; j < m; ++j) {
    out[count] = slots[j];
    count += (r2[j] < radius2) & (slots[j] != self);
  }
#endif
  return count;
}

// The boundary entries within the radius as 4 rows of `stride` floats (x, y, z, V_b).
uint32_t compact_boundary(const Neighborhood& bb, float xi, float yi, float zi, float radius2,
                          float* out, size_t stride) {
  const float* x = bb.field(0);
  const float* y = bb.field(1);
  const float* z = bb.field(2);
  const float* v = bb.field(3);
  const size_t m = bb.size() > 0 ? bb.padded() : 0;
  uint32_t count = 0;
#if defined(__AVX512F__)
  const __m512 vx = _mm512_set1_ps(xi), vy = _mm512_set1_ps(yi), vz = _mm512_set1_ps(zi);
  const __m512 rr = _mm512_set1_ps(radius2);
  for (size_t j = 0; j < m; j += 16) {
    const __m512 bx = _mm512_load_ps(x + j), by = _mm512_load_ps(y + j), bz = _mm512_load_ps(z + j);
    const __m512 dx = _mm512_sub_ps(vx, bx), dy = _mm512_sub_ps(vy, by), dz = _mm512_sub_ps(vz, bz);
    const __m512 d2 = _mm512_add_ps(_mm512_add_ps(_mm512_mul_ps(dx, dx), _mm512_mul_ps(dy, dy)),
                                    _mm512_mul_ps(dz, dz));
    const __mmask16 keep = _mm512_cmp_ps_mask(d2, rr, _CMP_LT_OQ);
    if (keep == 0) continue;
    _mm512_storeu_ps(out + count, _mm512_maskz_compress_ps(keep, bx));
    _mm512_storeu_ps(out + stride + count, _mm512_maskz_compress_ps(keep, by));
    _mm512_storeu_ps(out + 2 * stride + count, _mm512_maskz_compress_ps(keep, bz));
    _mm512_storeu_ps(out + 3 * stride + count,
                     _mm512_maskz_compress_ps(keep, _mm512_load_ps(v + j)));
    count += static_cast<uint32_t>(__builtin_popcount(keep));
  }
#else
  for (size_t j = 0; j < m; ++j) {
    const float dx = xi - x[j], dy = yi - y[j], dz = zi - z[j];
    if (!(dx * dx + dy * dy + dz * dz < radius2)) continue;
    out[count] = x[j];
    out[stride + count] = y[j];
    out[2 * stride + count] = z[j];
    out[3 * stride + count] = v[j];
    ++count;
  }
#endif
  return count;
}

// One row of a group's transposed lists: lane l gets src[base[l] + k] where k < size[l], and
// pad[l] elsewhere (padding reads nothing).
inline void transpose_row(const int32_t* src, const int32_t* base, const uint32_t* size,
                          const int32_t* pad, uint32_t k, int32_t* out) {
#if defined(__AVX512F__)
  const __m512i vk = _mm512_set1_epi32(static_cast<int>(k));
  const __mmask16 real = _mm512_cmpgt_epi32_mask(_mm512_loadu_si512(size), vk);  // sizes < 2^31
  const __m512i idx = _mm512_add_epi32(_mm512_loadu_si512(base), vk);
  _mm512_storeu_si512(out, _mm512_mask_i32gather_epi32(_mm512_loadu_si512(pad), real, idx, src, 4));
#else
  for (uint32_t l = 0; l < NeighborLists::kLanes; ++l)
    out[l] = k < size[l] ? src[base[l] + k] : pad[l];
#endif
}
inline void transpose_row(const float* src, const int32_t* base, const uint32_t* size, float pad,
                          uint32_t k, float* out) {
#if defined(__AVX512F__)
  const __m512i vk = _mm512_set1_epi32(static_cast<int>(k));
  const __mmask16 real = _mm512_cmpgt_epi32_mask(_mm512_loadu_si512(size), vk);
  const __m512i idx = _mm512_add_epi32(_mm512_loadu_si512(base), vk);
  _mm512_storeu_ps(out, _mm512_mask_i32gather_ps(_mm512_set1_ps(pad), real, idx, src, 4));
#else
  for (uint32_t l = 0; l < NeighborLists::kLanes; ++l)
    out[l] = k < size[l] ? src[base[l] + k] : pad;
#endif
}
}  // namespace

void NeighborLists::build(const SolverContext& ctx, const ParticleState& s, PassScratch& ps,
                          float radius2) {
  const size_t n = s.size();
  groups_ = (n + kLanes - 1) / kLanes;
  const auto chunks = static_cast<size_t>(chunk_count(n));
  if (chunks_.size() < chunks) chunks_.resize(chunks);
  fluid_start_.resize(groups_);
  fluid_depth_.resize(groups_);
  boundary_start_.resize(groups_);
  boundary_depth_.resize(groups_);
  fluid_size_.assign(groups_ * kLanes, 0u);
  ps.prepare(ctx.threads);
  lanes_.resize(static_cast<size_t>(ctx.threads));
  for (Neighborhood& nb : ps.fluid) nb.invalidate();
  for (Neighborhood& nb : ps.boundary) nb.invalidate();
  const BoundaryModel* bm =
      ctx.boundary != nullptr && ctx.boundary->size() > 0 ? ctx.boundary : nullptr;
  const float* sx = s.x.data();
  const float* sy = s.y.data();
  const float* sz = s.z.data();
  ChunkQueue queue;
  queue.reset(static_cast<long>(chunks), ctx.threads);
#pragma omp parallel num_threads(ctx.threads)
  {
    const size_t t = static_cast<size_t>(omp_get_thread_num());
    Neighborhood& nb = ps.fluid[t];
    Neighborhood& bb = ps.boundary[t];
    Lanes& ln = lanes_[t];
    // One chunk at a time, each thread's share first (ChunkQueue): its lists go to its own
    // buffer, whichever thread takes it.
    for (long c; (c = queue.next(static_cast<int>(t))) >= 0;) {
      Chunk& ch = chunks_[static_cast<size_t>(c)];
      size_t fluid_used = 0, boundary_used = 0;
      const size_t g_end = std::min(groups_, (static_cast<size_t>(c) + 1) * kGroupsPerChunk);
      for (size_t g = static_cast<size_t>(c) * kGroupsPerChunk; g < g_end; ++g) {
        const size_t i0 = g * kLanes;
        const size_t lanes = std::min<size_t>(kLanes, n - i0);
        uint32_t depth = 0, bdepth = 0;
        // Lane l's lists lie one after another in ln.fluid / ln.boundary, from these offsets;
        // a boundary list is 4 rows (x, y, z, V_b) of bstride[l] floats.
        int32_t fbase[kLanes] = {}, bbase[kLanes] = {}, bstride[kLanes] = {}, pad[kLanes];
        uint32_t bsize[kLanes] = {};
        size_t fused = 0, bused = 0;
        for (size_t l = 0; l < lanes; ++l) {
          const size_t i = i0 + l;
          const uint32_t cell = ctx.grid.cell_of_slot(i);
          if (cell != nb.cell()) {
            nb.gather(ctx.grid, cell, {sx, sy, sz});
            // Hood entry j is the j-th slot of the cell's rows, the order gather() copies;
            // padded like the hood (the padding's distance test fails).
            NeighborGrid::Range rows[NeighborGrid::kMaxRows];
            const int row_count = ctx.grid.neighbor_rows(cell, rows);
            ln.slots.resize(nb.padded());
            int32_t* sl = ln.slots.data();
            size_t k = 0;
            for (int r = 0; r < row_count; ++r) {
              // Signed counters, so that GCC vectorises the fill (it did not with uint32_t).
              const int32_t b = static_cast<int32_t>(rows[r].begin);
              const int32_t len = static_cast<int32_t>(rows[r].end - rows[r].begin);
              int32_t* to = sl + k;
              for (int32_t f = 0; f < len; ++f) to[f] = b + f;
              k += static_cast<size_t>(len);
            }
            std::fill(sl + k, sl + nb.padded(), -1);
            if (ln.r2.size() < nb.padded()) ln.r2.resize(nb.padded());
          }
          const float xi = sx[i], yi = sy[i], zi = sz[i];
          const int32_t self = static_cast<int32_t>(i);
          int32_t* out = room(ln.fluid, fused + nb.padded() + kLanes) + fused;
          const uint32_t count =
              compact_fluid(nb, ln.slots.data(), xi, yi, zi, self, radius2, ln.r2.data(), out);
          fluid_size_[i] = count;
          fbase[l] = static_cast<int32_t>(fused);
          fused += count;
          depth = std::max(depth, count);

          if (bm != nullptr) {
            const uint32_t bc = bm->grid().cell_of(xi, yi, zi);
            if (bc != bb.cell()) {
              bb.gather(bm->grid(), bc, {bm->x(), bm->y(), bm->z(), bm->volume()});
            }
            const size_t stride = bb.padded() + kLanes;
            float* b = room(ln.boundary, bused + 4 * stride) + bused;
            bsize[l] = compact_boundary(bb, xi, yi, zi, radius2, b, stride);
            bbase[l] = static_cast<int32_t>(bused);
            bstride[l] = static_cast<int32_t>(stride);
            bused += 3 * stride + bsize[l];  // only row 3's tail is free
            bdepth = std::max(bdepth, bsize[l]);
          }
        }
        // Fluid padding repeats the lane's own slot (the last one's past the end).
        for (size_t l = 0; l < kLanes; ++l)
          pad[l] = static_cast<int32_t>(i0 + std::min(l, lanes - 1));
        // Transpose into the chunk's buffer: entry k of lane l at k * kLanes + l.
        int32_t* f = room(ch.fluid, fluid_used + depth * kLanes) + fluid_used;
        const uint32_t* sizes = fluid_size_.data() + i0;
        for (uint32_t k = 0; k < depth; ++k) {
          transpose_row(ln.fluid.data(), fbase, sizes, pad, k, f + k * kLanes);
        }
        fluid_start_[g] = static_cast<uint32_t>(fluid_used);
        fluid_depth_[g] = depth;
        fluid_used += depth * kLanes;
        float* b = room(ch.boundary, boundary_used + bdepth * 4 * kLanes) + boundary_used;
        int32_t row_base[kLanes];
        for (size_t q = 0; q < 4; ++q) {
          for (size_t l = 0; l < kLanes; ++l)
            row_base[l] = bbase[l] + static_cast<int32_t>(q) * bstride[l];
          for (uint32_t k = 0; k < bdepth; ++k) {
            transpose_row(ln.boundary.data(), row_base, bsize, q < 3 ? kFar : 0.0f, k,
                          b + (k * 4 + q) * kLanes);
          }
        }
        boundary_start_[g] = static_cast<uint32_t>(boundary_used);
        boundary_depth_[g] = bdepth;
        boundary_used += bdepth * 4 * kLanes;
      }
    }
  }
}

size_t NeighborLists::memory_bytes() const {
  size_t b = (fluid_start_.capacity() + fluid_depth_.capacity() + boundary_start_.capacity() +
              boundary_depth_.capacity() + fluid_size_.capacity()) *
             sizeof(uint32_t);
  for (const Chunk& ch : chunks_) {
    b += ch.fluid.capacity() * sizeof(int32_t) + ch.boundary.capacity() * sizeof(float);
  }
  for (const Lanes& ln : lanes_) {
    b += ln.r2.capacity() * sizeof(float) + ln.slots.capacity() * sizeof(int32_t);
    b += ln.fluid.capacity() * sizeof(int32_t) + ln.boundary.capacity() * sizeof(float);
  }
  return b;
}

}  // namespace sph::detail
