// How the core's OpenMP loops share their iterations among a team (internal, not installed).
#pragma once

namespace sph::detail {

// Slot loops hand out chunks of kSlotChunk slots on demand (schedule(dynamic)) instead of one
// fixed share per thread. When another process holds a core (a viewer, a build, a browser),
// the thread that shares it runs at half speed; with fixed shares the whole team waited for
// it, and 2 threads were no faster than 1. Each slot's result is computed alone, in a fixed
// order, so which thread takes a chunk changes no bit of it. 512 slots are ~64 grid cells:
// the per-thread neighbourhood copy is reused as with fixed shares, and a chunk costs one
// atomic increment.
inline constexpr int kSlotChunk = 512;

}  // namespace sph::detail
