#include "sph/neighborhood.h"

#include <algorithm>
#include <cstring>

namespace sph {

void Neighborhood::gather(const NeighborGrid& grid, uint32_t cell,
                          std::initializer_list<const float*> fields) {
  NeighborGrid::Range rows[NeighborGrid::kMaxRows];
  const int row_count = grid.neighbor_rows(cell, rows);
  size_t count = 0;
  for (int r = 0; r < row_count; ++r) count += rows[r].end - rows[r].begin;
  const size_t padded = (count + kPad - 1) / kPad * kPad + (count == 0 ? kPad : 0);
  // Grows only when a neighbourhood is larger than any seen before.
  stride_ = std::max(padded, stride_);
  if (data_.size() < fields.size() * stride_) data_.resize(fields.size() * stride_);
  size_t k = 0;
  for (const float* src : fields) {
    float* dst = data_.data() + k * stride_;
    size_t at = 0;
    for (int r = 0; r < row_count; ++r) {
      const size_t len = rows[r].end - rows[r].begin;
      std::memcpy(dst + at, src + rows[r].begin, len * sizeof(float));
      at += len;
    }
    std::fill(dst + count, dst + padded, k < 3 ? kFar : 0.0f);
    ++k;
  }
  count_ = count;
  padded_ = padded;
  cell_ = cell;
}

}  // namespace sph
