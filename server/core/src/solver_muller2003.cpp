#include "sph/solver_muller2003.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include <omp.h>

#if defined(__AVX2__) || defined(__AVX512F__)
#include <immintrin.h>
#endif

#include "loop_schedule.h"
#include "sph/kernels.h"
#include "sph/muller2003_terms.h"

namespace sph {

using muller2003::box_wall;
using ::sph::detail::kSlotChunk;

namespace {

constexpr uint32_t kBlock = 16;  // Verlet list entries a mask word covers
inline uint32_t blocks(uint32_t n) {
  return (n + kBlock - 1) / kBlock;
}
constexpr int kPasses = 3;  // rebuild or fill, density, force and integration

}  // namespace

SolverMuller2003::SolverMuller2003() : queues_(new detail::ChunkQueue[kPasses]) {}
SolverMuller2003::~SolverMuller2003() = default;

void SolverMuller2003::resize(size_t particles) {
  records_.resize(8 * particles);
  positions_.resize(4 * particles);
  skin_start_.resize(particles);
  mask_start_.resize(particles);
  skin_size_.resize(particles);
  skin_lists_.resize(static_cast<size_t>(detail::chunk_count(particles)));
  pair_masks_.resize(skin_lists_.size());
  particles_changed();
}

void SolverMuller2003::particles_changed() {
  lists_valid_ = false;
  positions_fresh_ = false;
}

double SolverMuller2003::search_radius(const Params& params) const {
  return params.smoothing_length() * (1.0 + static_cast<double>(next_skin_));
}

bool SolverMuller2003::needs_sort(const Params& params, size_t particles) {
  const float h = static_cast<float>(params.smoothing_length());
  const double skin = static_cast<double>(skin_) * h;
  // NaN bounds (a blown-up state) rebuild too. Lists without a skin hold for a fluid at rest.
  rebuild_ = !lists_valid_ || particles != skin_size_.size() || h != lists_h_ ||
             !(moved_bound_ <= kRebuildAt * skin);
  // A skin pays for its longer lists only if they outlast a step: where the last step's
  // largest move alone would use it up (a splash, a jet), search within h alone.
  if (rebuild_)
    next_skin_ = kKeptSteps * last_move_ <= kRebuildAt * kSkinRatio * h ? kSkinRatio : 0;
  return rebuild_;
}

size_t SolverMuller2003::memory_bytes() const {
  size_t bytes = (records_.capacity() + positions_.capacity()) * sizeof(float);
  for (const Neighborhood& nb : hoods_) bytes += nb.memory_bytes();
  bytes +=
      (skin_start_.capacity() + skin_size_.capacity() + mask_start_.capacity()) * sizeof(uint32_t);
  for (const auto& l : skin_lists_) bytes += l.capacity() * sizeof(int32_t);
  for (const auto& m : pair_masks_) bytes += m.capacity() * sizeof(uint16_t);
  for (const auto& l : hood_slots_) bytes += l.capacity() * sizeof(int32_t);
  for (const auto& l : expanded_) bytes += l.capacity() * sizeof(int32_t);
  return bytes;
}

// The lists as they are, so that a restored run keeps them and its steps are those of the run
// that wrote the checkpoint, bit for bit: arrays {entries (int32 bit patterns), sizes},
// scalars {valid, h, moved bound, skin ratio, last step's largest move}. Without valid lists
// {0, last move}.
SolverState SolverMuller2003::save_state() const {
  if (!lists_valid_) return {{}, {0.0, last_move_}};
  std::vector<float> sizes(skin_size_.size());
  size_t total = 0;
  for (uint32_t n : skin_size_) total += n;
  std::vector<float> entries(total);
  size_t at = 0;
  for (size_t i = 0; i < skin_size_.size(); ++i) {
    const int32_t* list = skin_lists_[i / kSlotChunk].data() + skin_start_[i];
    if (skin_size_[i] > 0) std::memcpy(entries.data() + at, list, skin_size_[i] * sizeof(int32_t));
    std::memcpy(&sizes[i], &skin_size_[i], sizeof(uint32_t));
    at += skin_size_[i];
  }
  return {
      {std::move(entries), std::move(sizes)},
      {1.0, static_cast<double>(lists_h_), moved_bound_, static_cast<double>(skin_), last_move_}};
}

Status SolverMuller2003::load_state(const SolverState& state) {
  const Error bad{ErrorCode::kFileError, "Müller neighbour lists do not match the particles",
                  "solver"};
  particles_changed();
  if (state.arrays.empty() && state.scalars.empty()) return Ok{};
  if (state.arrays.empty() && state.scalars.size() == 2 && state.scalars[0] == 0.0) {
    if (!(state.scalars[1] >= 0)) return bad;
    last_move_ = state.scalars[1];
    return Ok{};
  }
  if (state.arrays.size() != 2 || state.scalars.size() != 5 || state.scalars[0] != 1.0) return bad;
  const size_t n = skin_size_.size();
  const std::vector<float>& entries = state.arrays[0];
  const std::vector<float>& sizes = state.arrays[1];
  if (sizes.size() != n) return bad;
  std::vector<uint32_t> size(n);
  size_t total = 0;
  for (size_t i = 0; i < n; ++i) {
    std::memcpy(&size[i], &sizes[i], sizeof(uint32_t));
    if (size[i] > entries.size()) return bad;
    total += size[i];
  }
  if (total != entries.size()) return bad;
  size_t at = 0;
  for (size_t c = 0; c < skin_lists_.size(); ++c) {
    const size_t begin = detail::chunk_begin(static_cast<long>(c));
    const size_t end = detail::chunk_end(static_cast<long>(c), n);
    size_t used = 0, words = 0;
    for (size_t i = begin; i < end; ++i) used += size[i];
    std::vector<int32_t>& buffer = skin_lists_[c];
    buffer.assign(used + kBlock, static_cast<int32_t>(begin));
    used = 0;
    for (size_t i = begin; i < end; ++i) {
      int32_t* list = buffer.data() + used;
      if (size[i] > 0) std::memcpy(list, entries.data() + at, size[i] * sizeof(int32_t));
      for (uint32_t e = 0; e < size[i]; ++e) {
        if (list[e] < 0 || static_cast<size_t>(list[e]) >= n) return bad;
      }
      skin_start_[i] = static_cast<uint32_t>(used);
      mask_start_[i] = static_cast<uint32_t>(words);
      skin_size_[i] = size[i];
      used += size[i];
      words += blocks(size[i]);
      at += size[i];
    }
    pair_masks_[c].assign(words + 1, 0);
  }
  const double h = state.scalars[1], bound = state.scalars[2];
  const double skin = state.scalars[3], move = state.scalars[4];
  if (!(h > 0) || !(bound >= 0) || (skin != 0.0 && skin != static_cast<double>(kSkinRatio)) ||
      !(move >= 0)) {
    return bad;
  }
  lists_h_ = static_cast<float>(h);
  moved_bound_ = bound;
  skin_ = next_skin_ = static_cast<float>(skin);
  last_move_ = move;
  lists_valid_ = true;
  return Ok{};
}

namespace {

// Where the passes read and write each slot's Verlet list (see the solver's members).
struct VerletLists {
  std::vector<std::vector<int32_t>>& lists;
  std::vector<std::vector<uint16_t>>& masks;
  uint32_t* start;
  uint32_t* size;
  uint32_t* mask_start;
  float* records;
  float* positions;  // x, y, z, 0 of each slot: what the density pass reads of a neighbour
};

// One pass of the step for one thread of its team: the pass's chunks (kSlotChunk slots each)
// come from queue (see ChunkQueue), and the pass ends with the team's barrier, since the next
// one reads every slot's result.
struct TeamPass {
  ::sph::detail::ChunkQueue& queue;
  int thread;
  long next() const { return queue.next(thread); }
};

// The slot of every entry of a gathered hood, in gather() order, into out (room for padded
// + 16). The padding entries hold anything: their distance test fails.
void hood_slots(const Neighborhood& nb, int32_t* out) {
  const NeighborGrid::Range* rows = nb.rows();
  const int row_count = nb.row_count();
  size_t at = 0;
  for (int r = 0; r < row_count; ++r) {
    const uint32_t len = rows[r].end - rows[r].begin;
#if defined(__AVX512F__)
    // 16 at a time; the last store runs past the row into the next row or the padding.
    const __m512i iota = _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
    for (uint32_t o = 0; o < len; o += 16) {
      const __m512i base = _mm512_set1_epi32(static_cast<int>(rows[r].begin + o));
      _mm512_storeu_si512(out + at + o, _mm512_add_epi32(base, iota));
    }
#else
    for (uint32_t o = 0; o < len; ++o) out[at + o] = static_cast<int32_t>(rows[r].begin + o);
#endif
    at += len;
  }
}

#if defined(__AVX512F__) && defined(__AVX512DQ__)
#define SPH_MULLER_AVX512 1
// Sum of the 16 lanes in a fixed order: halves, quarters, pairs. (GCC 12's
// _mm512_reduce_add_ps and 512-bit shuffles warn -Wmaybe-uninitialized from its own header.)
inline float lane_sum(__m512 v) {
  const __m256 h = _mm256_add_ps(_mm512_extractf32x8_ps(v, 0), _mm512_extractf32x8_ps(v, 1));
  __m128 q = _mm_add_ps(_mm256_castps256_ps128(h), _mm256_extractf128_ps(h, 1));
  q = _mm_add_ps(q, _mm_movehl_ps(q, q));
  q = _mm_add_ss(q, _mm_shuffle_ps(q, q, 1));
  return _mm_cvtss_f32(q);
}

// The hood entries within r2max of (xi, yi, zi), into list in hood order (room for padded()
// + 16: the last store runs past the list); returns their count. 16 candidates at a time, the
// slots of those within by vpcompressd in a register (the memory form is microcoded on Zen 4),
// and no branch on the lanes: in a disordered fluid, which vectors hold a neighbour is a coin
// toss, and its mispredictions cost more than the stores they would skip.
inline uint32_t skin_scan_avx512(const Neighborhood& nb, const int32_t* slots, float xi, float yi,
                                 float zi, float r2max, int32_t* list) {
  const float* x = nb.field(0);
  const float* y = nb.field(1);
  const float* z = nb.field(2);
  const size_t m = nb.padded();
  const __m512 vxi = _mm512_set1_ps(xi), vyi = _mm512_set1_ps(yi), vzi = _mm512_set1_ps(zi);
  const __m512 vr2 = _mm512_set1_ps(r2max);
  uint32_t l = 0;
  for (size_t j = 0; j < m; j += 16) {
    const __m512 dx = _mm512_sub_ps(vxi, _mm512_load_ps(x + j));
    const __m512 dy = _mm512_sub_ps(vyi, _mm512_load_ps(y + j));
    const __m512 dz = _mm512_sub_ps(vzi, _mm512_load_ps(z + j));
    const __m512 r2 = _mm512_fmadd_ps(dz, dz, _mm512_fmadd_ps(dy, dy, _mm512_mul_ps(dx, dx)));
    const __mmask16 in = _mm512_cmp_ps_mask(r2, vr2, _CMP_LT_OQ);
    _mm512_storeu_si512(list + l, _mm512_maskz_compress_epi32(in, _mm512_loadu_si512(slots + j)));
    l += static_cast<uint32_t>(__builtin_popcount(in));
  }
  return l;
}

// Lanes 4L + k of x, y, z: the positions of slots s[4L + k], from four 16-byte loads per
// vector and a 4x4 transpose in each 128-bit lane. (The masked forms with every lane set:
// GCC 12's plain 512-bit broadcast and unpack start from an undefined vector and warn
// -Wmaybe-uninitialized from its own header.)
inline __m512 four_positions(const float* pos, const int32_t* s) {
  __m512 v = _mm512_zextps128_ps512(_mm_load_ps(pos + 4 * static_cast<size_t>(s[0])));
  v = _mm512_insertf32x4(v, _mm_load_ps(pos + 4 * static_cast<size_t>(s[4])), 1);
  v = _mm512_insertf32x4(v, _mm_load_ps(pos + 4 * static_cast<size_t>(s[8])), 2);
  return _mm512_insertf32x4(v, _mm_load_ps(pos + 4 * static_cast<size_t>(s[12])), 3);
}

// sum_j (h^2 - r^2)^3 over the listed slots within h (self included) and their count; each
// block's word of masks gets the bits of the pairs, 0 < r^2 < h^2.
inline float poly6_sum_list_avx512(const float* pos, const int32_t* list, uint32_t n, float xi,
                                   float yi, float zi, float h2, uint16_t* masks, int& count) {
  const __m512 vxi = _mm512_set1_ps(xi), vyi = _mm512_set1_ps(yi), vzi = _mm512_set1_ps(zi);
  const __m512 vh2 = _mm512_set1_ps(h2);
  const __m512 zero = _mm512_setzero_ps();
  __m512 sum = zero;
  int c = 0;
  for (uint32_t b = 0; b * kBlock < n; ++b) {
    const int32_t* s = list + b * kBlock;
    const __m512 a0 = four_positions(pos, s), a1 = four_positions(pos, s + 1);
    const __m512 a2 = four_positions(pos, s + 2), a3 = four_positions(pos, s + 3);
    const __m512 t0 = _mm512_mask_unpacklo_ps(a0, 0xFFFF, a0, a1);
    const __m512 t1 = _mm512_mask_unpackhi_ps(a0, 0xFFFF, a0, a1);
    const __m512 t2 = _mm512_mask_unpacklo_ps(a2, 0xFFFF, a2, a3);
    const __m512 t3 = _mm512_mask_unpackhi_ps(a2, 0xFFFF, a2, a3);
    const __m512 dx = _mm512_sub_ps(vxi, _mm512_shuffle_ps(t0, t2, 0x44));
    const __m512 dy = _mm512_sub_ps(vyi, _mm512_shuffle_ps(t0, t2, 0xEE));
    const __m512 dz = _mm512_sub_ps(vzi, _mm512_shuffle_ps(t1, t3, 0x44));
    const __m512 r2 = _mm512_fmadd_ps(dz, dz, _mm512_fmadd_ps(dy, dy, _mm512_mul_ps(dx, dx)));
    // The padding lanes behind the list hold the slot itself.
    const uint32_t left = n - b * kBlock;
    const auto live = static_cast<__mmask16>(left >= kBlock ? 0xFFFFu : (1u << left) - 1u);
    const __mmask16 in = _mm512_mask_cmp_ps_mask(live, r2, vh2, _CMP_LT_OQ);
    const __m512 t = _mm512_sub_ps(vh2, r2);
    sum = _mm512_mask_add_ps(sum, in, sum, _mm512_mul_ps(_mm512_mul_ps(t, t), t));
    c += __builtin_popcount(in);
    // r2 == 0 is the particle itself (or an exact duplicate): no direction, no force.
    masks[b] = static_cast<uint16_t>(_mm512_mask_cmp_ps_mask(in, r2, zero, _CMP_GT_OQ));
  }
  count = c;
  return lane_sum(sum);
}
#endif

// Each slot's record for the force loop, 32 bytes: what the pair terms read of a neighbour.
constexpr size_t kRecord = 8;
enum RecordField { kX, kY, kZ, kVx, kVy, kVz, kP, kMassOverRho };

struct PairForce {
  float x, y, z;
};

#if defined(__AVX2__) && defined(__FMA__)
#define SPH_MULLER_AVX2 1
// The force loop over the list, 8 neighbours at a time. AVX-512 gathers were slower than the
// hood loop they replaced (+30%: on Zen 4 a 16-lane gather costs about as much as 16
// loads), so the 8 neighbours' records are loaded whole (one 32-byte load each) and
// transposed into 8 field vectors by 24 shuffles. 1/r from rsqrt and one Newton step instead
// of a square root and a division (rsqrt14 with AVX-512: within 2 ulp of 1/sqrt). Lanes are
// summed in a fixed order, so every slot's result is independent of the thread split.

inline float lane_sum8(__m256 v) {
  __m128 q = _mm_add_ps(_mm256_castps256_ps128(v), _mm256_extractf128_ps(v, 1));
  q = _mm_add_ps(q, _mm_movehl_ps(q, q));
  q = _mm_add_ss(q, _mm_shuffle_ps(q, q, 1));
  return _mm_cvtss_f32(q);
}

// Records r[0..8) (rows) into their 8 fields (columns): f[k] lane l = r[l][k].
inline void transpose8(const __m256 r[8], __m256 f[8]) {
  const __m256 t0 = _mm256_unpacklo_ps(r[0], r[1]), t1 = _mm256_unpackhi_ps(r[0], r[1]);
  const __m256 t2 = _mm256_unpacklo_ps(r[2], r[3]), t3 = _mm256_unpackhi_ps(r[2], r[3]);
  const __m256 t4 = _mm256_unpacklo_ps(r[4], r[5]), t5 = _mm256_unpackhi_ps(r[4], r[5]);
  const __m256 t6 = _mm256_unpacklo_ps(r[6], r[7]), t7 = _mm256_unpackhi_ps(r[6], r[7]);
  const __m256 s0 = _mm256_shuffle_ps(t0, t2, 0x44), s1 = _mm256_shuffle_ps(t0, t2, 0xEE);
  const __m256 s2 = _mm256_shuffle_ps(t1, t3, 0x44), s3 = _mm256_shuffle_ps(t1, t3, 0xEE);
  const __m256 s4 = _mm256_shuffle_ps(t4, t6, 0x44), s5 = _mm256_shuffle_ps(t4, t6, 0xEE);
  const __m256 s6 = _mm256_shuffle_ps(t5, t7, 0x44), s7 = _mm256_shuffle_ps(t5, t7, 0xEE);
  f[0] = _mm256_permute2f128_ps(s0, s4, 0x20);
  f[1] = _mm256_permute2f128_ps(s1, s5, 0x20);
  f[2] = _mm256_permute2f128_ps(s2, s6, 0x20);
  f[3] = _mm256_permute2f128_ps(s3, s7, 0x20);
  f[4] = _mm256_permute2f128_ps(s0, s4, 0x31);
  f[5] = _mm256_permute2f128_ps(s1, s5, 0x31);
  f[6] = _mm256_permute2f128_ps(s2, s6, 0x31);
  f[7] = _mm256_permute2f128_ps(s3, s7, 0x31);
}

inline __m256 rsqrt8(__m256 q) {
#if defined(__AVX512VL__)
  return _mm256_rsqrt14_ps(q);
#else
  return _mm256_rsqrt_ps(q);
#endif
}

// Eq. (10) and (14) summed over the listed neighbours (see the scalar loop). The list holds
// count entries and at least 7 valid slots behind them (the tail lanes are masked off).
[[gnu::always_inline]] inline PairForce force_sum_avx2(const float* rec, const int32_t* list,
                                                       uint32_t count, const float* ri, float h,
                                                       float h2, float press_c, float visc_c) {
  const __m256 pxi = _mm256_set1_ps(ri[kX]), pyi = _mm256_set1_ps(ri[kY]),
               pzi = _mm256_set1_ps(ri[kZ]);
  const __m256 uxi = _mm256_set1_ps(ri[kVx]), uyi = _mm256_set1_ps(ri[kVy]),
               uzi = _mm256_set1_ps(ri[kVz]);
  const __m256 vpi = _mm256_set1_ps(ri[kP]);
  const __m256 vh = _mm256_set1_ps(h), vh2 = _mm256_set1_ps(h2);
  const __m256 vpc = _mm256_set1_ps(0.5f * press_c), vvc = _mm256_set1_ps(visc_c);
  const __m256 half = _mm256_set1_ps(0.5f), three = _mm256_set1_ps(3.0f);
  const __m256i iota = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  __m256 fx = _mm256_setzero_ps(), fy = fx, fz = fx;
  for (uint32_t e = 0; e < count; e += 8) {
    __m256 r[8], f[8];
    for (int l = 0; l < 8; ++l) r[l] = _mm256_load_ps(rec + kRecord * list[e + l]);
    transpose8(r, f);
    // Lanes past the list's end: q = h2 and their sums masked off.
    const __m256 live = _mm256_castsi256_ps(
        _mm256_cmpgt_epi32(_mm256_set1_epi32(static_cast<int>(count - e)), iota));
    const __m256 dx = _mm256_sub_ps(pxi, f[kX]);
    const __m256 dy = _mm256_sub_ps(pyi, f[kY]);
    const __m256 dz = _mm256_sub_ps(pzi, f[kZ]);
    const __m256 r2 = _mm256_fmadd_ps(dz, dz, _mm256_fmadd_ps(dy, dy, _mm256_mul_ps(dx, dx)));
    // Every listed pair has 0 < r2 < h2.
    const __m256 q = _mm256_blendv_ps(vh2, r2, live);
    // 1/r: rsqrt, then y (3 - q y^2) / 2.
    __m256 inv = rsqrt8(q);
    inv = _mm256_mul_ps(_mm256_mul_ps(half, inv),
                        _mm256_fnmadd_ps(_mm256_mul_ps(q, inv), inv, three));
    const __m256 t = _mm256_sub_ps(vh, _mm256_mul_ps(q, inv));
    const __m256 mrj = f[kMassOverRho];
    const __m256 press =
        _mm256_mul_ps(_mm256_mul_ps(_mm256_mul_ps(vpc, _mm256_add_ps(vpi, f[kP])), mrj),
                      _mm256_mul_ps(_mm256_mul_ps(t, t), inv));
    const __m256 visc = _mm256_mul_ps(_mm256_mul_ps(vvc, mrj), t);
    const __m256 cx = _mm256_fmadd_ps(press, dx, _mm256_mul_ps(visc, _mm256_sub_ps(f[kVx], uxi)));
    const __m256 cy = _mm256_fmadd_ps(press, dy, _mm256_mul_ps(visc, _mm256_sub_ps(f[kVy], uyi)));
    const __m256 cz = _mm256_fmadd_ps(press, dz, _mm256_mul_ps(visc, _mm256_sub_ps(f[kVz], uzi)));
    fx = _mm256_add_ps(fx, _mm256_and_ps(live, cx));
    fy = _mm256_add_ps(fy, _mm256_and_ps(live, cy));
    fz = _mm256_add_ps(fz, _mm256_and_ps(live, cz));
  }
  return {lane_sum8(fx), lane_sum8(fy), lane_sum8(fz)};
}
#endif

// Slot i's position as the density pass reads it: x, y, z, 0.
inline void store_position(const ParticleState& s, size_t i, float* positions) {
  float* q = positions + 4 * i;
  q[0] = s.x[i];
  q[1] = s.y[i];
  q[2] = s.z[i];
  q[3] = 0.0f;
}

// Grows a chunk's list buffer to at least need entries, by a sixteenth: only rebuilds in denser
// states grow it, and its capacity is most of the solver's bytes per particle. (reserve, since
// resize alone would double the capacity.)
int32_t* list_room(std::vector<int32_t>& v, size_t need) {
  if (v.size() < need) {
    v.reserve(need + need / 16);
    v.resize(v.capacity());
  }
  return v.data();
}

// Rebuild: each slot's Verlet list (the slots within h + skin, from the grid's 27 cells, which
// are at least that wide) and the positions the density pass reads. Called by every thread
// of the step's team; a chunk's lists depend on its slots only, whichever thread takes it.
void build_verlet_lists(TeamPass pass, const SolverContext& ctx, float r2max,
                        const ParticleState& s, Neighborhood& nb, std::vector<int32_t>& slots,
                        const VerletLists& out) {
  const size_t n = s.size();
  nb.invalidate();
  for (long c; (c = pass.next()) >= 0;) {
    std::vector<int32_t>& buffer = out.lists[static_cast<size_t>(c)];
    size_t used = 0, words = 0;
    const size_t end = detail::chunk_end(c, n);
    for (size_t i = detail::chunk_begin(c); i < end; ++i) {
      const uint32_t cell = ctx.grid.cell_of_slot(i);
      if (cell != nb.cell()) {
        nb.gather(ctx.grid, cell, {s.x.data(), s.y.data(), s.z.data()});
        if (slots.size() < nb.padded() + 16) slots.resize(nb.padded() + 16);
        hood_slots(nb, slots.data());
      }
      // Room for the compress's overshoot, the padding, and the force loop's reads past it.
      int32_t* list = list_room(buffer, used + nb.padded() + 2 * kBlock) + used;
      const float xi = s.x[i], yi = s.y[i], zi = s.z[i];
#if defined(SPH_MULLER_AVX512)
      const uint32_t listed = skin_scan_avx512(nb, slots.data(), xi, yi, zi, r2max, list);
#else
      const float* x = nb.field(0);
      const float* y = nb.field(1);
      const float* z = nb.field(2);
      uint32_t listed = 0;
      for (size_t j = 0; j < nb.padded(); ++j) {
        const float dx = xi - x[j], dy = yi - y[j], dz = zi - z[j];
        list[listed] = slots[j];
        listed += dx * dx + dy * dy + dz * dz < r2max ? 1 : 0;
      }
#endif
      out.start[i] = static_cast<uint32_t>(used);
      out.mask_start[i] = static_cast<uint32_t>(words);
      out.size[i] = listed;
      used += listed;
      words += blocks(listed);
      store_position(s, i, out.positions);
    }
    // The loops read whole blocks of 16: behind the last list, valid slots (the lists run on
    // into each other, and the lanes past a list's end are masked).
    std::fill(buffer.data() + used, buffer.data() + used + kBlock, static_cast<int32_t>(end - 1));
    std::vector<uint16_t>& masks = out.masks[static_cast<size_t>(c)];
    if (masks.size() < words + 1) masks.resize(words + 1 + words / 16);
  }
#pragma omp barrier
}

// The positions from the state, where no integration of this solver wrote them (a restore).
void fill_positions(TeamPass pass, const ParticleState& s, float* positions) {
  for (long c; (c = pass.next()) >= 0;) {
    const size_t end = detail::chunk_end(c, s.size());
    for (size_t i = detail::chunk_begin(c); i < end; ++i) store_position(s, i, positions);
  }
#pragma omp barrier
}

// Density (eq. 3 with the poly6 kernel, eq. 20) and pressure (eq. 12, negative values scaled
// by negative_pressure_scale) of every slot over its Verlet list, the list's pair bits, and
// each slot's record for the force pass; returns this thread's neighbour count (self
// excluded). The neighbours' positions come from positions, which no thread writes here: with
// them in the records that the pass writes, the two threads' caches traded lines.
uint64_t compute_density_pressure(TeamPass pass, const SolverContext& ctx, const MullerKernels& k,
                                  ParticleState& s, const VerletLists& in) {
  const float mass = static_cast<float>(ctx.params.particle_mass());
  const float rho0 = static_cast<float>(ctx.params.rest_density);
  const float stiffness = static_cast<float>(ctx.params.stiffness);
  const float negative_scale = static_cast<float>(ctx.params.negative_pressure_scale);
  const float h2 = k.h2;
  const size_t n = s.size();
  const float* pos = in.positions;
  uint64_t neighbors = 0;
  for (long c; (c = pass.next()) >= 0;) {
    const int32_t* lists = in.lists[static_cast<size_t>(c)].data();
    uint16_t* masks = in.masks[static_cast<size_t>(c)].data();
    const size_t end = detail::chunk_end(c, n);
    for (size_t i = detail::chunk_begin(c); i < end; ++i) {
      const int32_t* list = lists + in.start[i];
      uint16_t* words = masks + in.mask_start[i];
      const uint32_t listed = in.size[i];
      // The slot's own position as its neighbours see it (the state's, unless something
      // changed it after the last integration: that change takes effect with the next one).
      const float xi = pos[4 * i], yi = pos[4 * i + 1], zi = pos[4 * i + 2];
      int count = 0;
#if defined(SPH_MULLER_AVX512)
      const float sum = poly6_sum_list_avx512(pos, list, listed, xi, yi, zi, h2, words, count);
#else
      float sum = 0.0f;
      for (uint32_t b = 0; b * kBlock < listed; ++b) {
        uint32_t word = 0;
        for (uint32_t e = b * kBlock; e < std::min(listed, (b + 1) * kBlock); ++e) {
          const float* qj = pos + 4 * static_cast<size_t>(list[e]);
          const float dx = xi - qj[0], dy = yi - qj[1], dz = zi - qj[2];
          const float r2 = dx * dx + dy * dy + dz * dz;
          if (!(r2 < h2)) continue;
          const float t = h2 - r2;
          sum += t * t * t;
          ++count;
          if (r2 > 0.0f) word |= 1u << (e - b * kBlock);
        }
        words[b] = static_cast<uint16_t>(word);
      }
#endif
      const float rho = mass * k.poly6 * sum;
      const float p = muller2003::pressure(rho, rho0, stiffness, negative_scale);
      s.density[i] = rho;
      s.pressure[i] = p;
      float* r = in.records + kRecord * i;
      r[kX] = xi;
      r[kY] = yi;
      r[kZ] = zi;
      r[kVx] = s.vx[i];
      r[kVy] = s.vy[i];
      r[kVz] = s.vz[i];
      r[kP] = p;
      r[kMassOverRho] = mass / rho;
      neighbors += static_cast<uint64_t>(count > 0 ? count - 1 : 0);
    }
  }
#pragma omp barrier
  return neighbors;
}

// Slot i's pairs (the Verlet list's entries whose bit is set), in list order, into out, and 8
// valid slots behind them for the 8-wide loop; returns their count.
inline uint32_t expand_pairs(const int32_t* list, const uint16_t* words, uint32_t listed, int32_t i,
                             int32_t* out) {
  uint32_t c = 0;
  for (uint32_t b = 0; b * kBlock < listed; ++b) {
#if defined(SPH_MULLER_AVX512)
    const __m512i v = _mm512_loadu_si512(list + b * kBlock);
    _mm512_storeu_si512(out + c, _mm512_maskz_compress_epi32(words[b], v));
    c += static_cast<uint32_t>(__builtin_popcount(words[b]));
#else
    for (uint32_t e = 0; e < kBlock; ++e) {
      out[c] = list[b * kBlock + e];
      c += (words[b] >> e) & 1u;
    }
#endif
  }
  for (int e = 0; e < 8; ++e) out[c + e] = i;
  return c;
}

// Symplectic Euler (v += a dt, then x += v dt with the new velocity) and the box walls of
// slots [begin, end), in one loop: each slot's arithmetic is that of the two loops apart, in
// the same order. The new positions go to positions too; returns the largest squared move
// from the step's start (positions held it: the last integration, the rebuild or the fill),
// measured rather than taken from v dt, since the walls reflect v after the move.
float integrate_and_walls(const Box& domain, float e, float dt, ParticleState& s, float* positions,
                          size_t begin, size_t end) {
  const float lx = static_cast<float>(domain.min.x), hx = static_cast<float>(domain.max.x);
  const float ly = static_cast<float>(domain.min.y), hy = static_cast<float>(domain.max.y);
  const float lz = static_cast<float>(domain.min.z), hz = static_cast<float>(domain.max.z);
  float farthest = 0.0f;
#pragma omp simd
  for (size_t i = begin; i < end; ++i) {
    s.vx[i] += s.ax[i] * dt;
    s.vy[i] += s.ay[i] * dt;
    s.vz[i] += s.az[i] * dt;
    s.x[i] += s.vx[i] * dt;
    s.y[i] += s.vy[i] * dt;
    s.z[i] += s.vz[i] * dt;
    box_wall(e, s.x[i], s.vx[i], lx, hx);
    box_wall(e, s.y[i], s.vy[i], ly, hy);
    box_wall(e, s.z[i], s.vz[i], lz, hz);
  }
  // Apart: vectorised, the strided stores became scatters.
  for (size_t i = begin; i < end; ++i) {
    const float* q = positions + 4 * i;
    const float dx = s.x[i] - q[0], dy = s.y[i] - q[1], dz = s.z[i] - q[2];
    const float d2 = dx * dx + dy * dy + dz * dz;
    // A NaN move (a blown-up particle) counts as infinite: the lists are rebuilt.
    farthest = d2 <= farthest ? farthest : (d2 == d2 ? d2 : INFINITY);
    store_position(s, i, positions);
  }
  return farthest;
}

// Pressure force (eq. 10, symmetrised, spiky gradient eq. 21) and viscosity force (eq. 14,
// viscosity Laplacian eq. 22) over each slot's pairs; a_i = f_i / rho_i + g (eq. 8); then each
// chunk integrates at once (the other chunks' forces read the records, not the state), one
// barrier fewer. Returns this thread's largest squared move.
float accelerate_and_integrate(TeamPass pass, const SolverContext& ctx, const MullerKernels& k,
                               ParticleState& s, const VerletLists& in,
                               std::vector<int32_t>& pairs) {
  const float h = k.h, h2 = k.h2;
  // -grad W_spiky = +45/(pi h^6) (h - r)^2 r_hat points from j to i: repulsive for p > 0.
  const float press_c = -k.spiky_grad;
  const float visc_c = static_cast<float>(ctx.params.viscosity) * k.visc_lapl;
  const float gx = static_cast<float>(ctx.params.gravity.x);
  const float gy = static_cast<float>(ctx.params.gravity.y);
  const float gz = static_cast<float>(ctx.params.gravity.z);
  const size_t n = s.size();
  const float* rec = in.records;
  const float dt = static_cast<float>(ctx.params.time_step);
  const float e = static_cast<float>(ctx.params.wall_restitution);
  float farthest = 0.0f;
  uint32_t at[kSlotChunk + 1];
  for (long c; (c = pass.next()) >= 0;) {
    const size_t begin = detail::chunk_begin(c), end = detail::chunk_end(c, n);
    // The chunk's pairs first, all of them: a force loop right behind the compress's vector
    // stores read them back before the stores retired (a forwarding stall per load).
    const int32_t* lists = in.lists[static_cast<size_t>(c)].data();
    const uint16_t* masks = in.masks[static_cast<size_t>(c)].data();
    size_t used = 0;
    for (size_t i = begin; i < end; ++i) {
      const uint32_t listed = in.size[i];
      if (pairs.size() < used + listed + kBlock + 8)
        pairs.resize(used + listed + kBlock + 8 + used / 4);
      at[i - begin] = static_cast<uint32_t>(used);
      used += expand_pairs(lists + in.start[i], masks + in.mask_start[i], listed,
                           static_cast<int32_t>(i), pairs.data() + used);
    }
    at[end - begin] = static_cast<uint32_t>(used);
    for (size_t i = begin; i < end; ++i) {
      const int32_t* list = pairs.data() + at[i - begin];
      const uint32_t count = at[i - begin + 1] - at[i - begin];
      const float* ri = rec + kRecord * static_cast<size_t>(i);
#if defined(SPH_MULLER_AVX2)
      const PairForce f = force_sum_avx2(rec, list, count, ri, h, h2, press_c, visc_c);
      const float fx = f.x, fy = f.y, fz = f.z;
#else
      (void)h2;
      const float xi = ri[kX], yi = ri[kY], zi = ri[kZ];
      const float vxi = ri[kVx], vyi = ri[kVy], vzi = ri[kVz], pi = ri[kP];
      float fx = 0, fy = 0, fz = 0;
      for (uint32_t e = 0; e < count; ++e) {
        const float* rj = rec + kRecord * static_cast<size_t>(list[e]);
        const float dx = xi - rj[kX], dy = yi - rj[kY], dz = zi - rj[kZ];
        // Every pair has 0 < r2 < h2.
        const float rr = std::sqrt(dx * dx + dy * dy + dz * dz);
        const float t = h - rr;
        const float press = 0.5f * (pi + rj[kP]) * rj[kMassOverRho] * press_c * t * t / rr;
        const float visc = visc_c * rj[kMassOverRho] * t;
        fx += press * dx + visc * (rj[kVx] - vxi);
        fy += press * dy + visc * (rj[kVy] - vyi);
        fz += press * dz + visc * (rj[kVz] - vzi);
      }
#endif
      const float inv_rho = 1.0f / s.density[i];
      s.ax[i] = fx * inv_rho + gx;
      s.ay[i] = fy * inv_rho + gy;
      s.az[i] = fz * inv_rho + gz;
    }
    farthest =
        std::max(farthest, integrate_and_walls(ctx.domain, e, dt, s, in.positions, begin, end));
  }
  return farthest;
}

}  // namespace

void apply_box_walls(const Box& domain, double restitution, ParticleState& s, int threads) {
  const float e = static_cast<float>(restitution);
  const float lx = static_cast<float>(domain.min.x), hx = static_cast<float>(domain.max.x);
  const float ly = static_cast<float>(domain.min.y), hy = static_cast<float>(domain.max.y);
  const float lz = static_cast<float>(domain.min.z), hz = static_cast<float>(domain.max.z);
  const long n = static_cast<long>(s.size());
#pragma omp parallel for simd num_threads(threads) schedule(dynamic, ::sph::detail::kSlotChunk)
  for (long i = 0; i < n; ++i) {
    box_wall(e, s.x[i], s.vx[i], lx, hx);
    box_wall(e, s.y[i], s.vy[i], ly, hy);
    box_wall(e, s.z[i], s.vz[i], lz, hz);
  }
}

SolverStepInfo SolverMuller2003::step(const SolverContext& ctx, ParticleState& state) {
  if (skin_size_.size() != state.size()) resize(state.size());
  const MullerKernels kernels(ctx.params.smoothing_length());
  // Never below the kernel's h^2 (rounding), so a list without a skin holds every pair.
  const float radius = static_cast<float>(search_radius(ctx.params));
  const float r2max = std::max(radius * radius, kernels.h2);
  hoods_.resize(static_cast<size_t>(ctx.threads));
  hood_slots_.resize(static_cast<size_t>(ctx.threads));
  expanded_.resize(static_cast<size_t>(ctx.threads));
  const VerletLists lists{skin_lists_,       pair_masks_,        skin_start_.data(),
                          skin_size_.data(), mask_start_.data(), records_.data(),
                          positions_.data()};
  const bool rebuild = rebuild_ || !lists_valid_;
  const bool fill = !rebuild && !positions_fresh_;
  uint64_t neighbors = 0;
  float farthest = 0.0f;  // squared
  const long chunks = detail::chunk_count(state.size());
  for (int p = 0; p < kPasses; ++p) queues_[p].reset(chunks, ctx.threads);
    // One team for the whole step: waking a team cost about as much as a barrier.
#pragma omp parallel num_threads(ctx.threads) reduction(+ : neighbors) reduction(max : farthest)
  {
    const int t = omp_get_thread_num();
    const auto k = static_cast<size_t>(t);
    if (rebuild) {
      build_verlet_lists({queues_[0], t}, ctx, r2max, state, hoods_[k], hood_slots_[k], lists);
    } else if (fill) {
      fill_positions({queues_[0], t}, state, positions_.data());
    }
    neighbors = compute_density_pressure({queues_[1], t}, ctx, kernels, state, lists);
    farthest = accelerate_and_integrate({queues_[2], t}, ctx, kernels, state, lists, expanded_[k]);
  }
  if (rebuild) {
    lists_valid_ = true;
    lists_h_ = kernels.h;
    skin_ = next_skin_;
    moved_bound_ = 0;
  }
  positions_fresh_ = true;
  last_move_ = std::sqrt(static_cast<double>(farthest));
  moved_bound_ += last_move_;
  rebuild_ = false;
  SolverStepInfo info;
  info.dt = ctx.params.time_step;
  info.avg_neighbors = state.size() ? static_cast<double>(neighbors) / state.size() : 0.0;
  return info;
}

}  // namespace sph
