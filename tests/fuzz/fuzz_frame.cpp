// libFuzzer target: a Frame as subscribers check and read it: check_frame and then every
// array the viewer's renderer uploads (as long as particle_count says), and verify_frame
// (sphctl, the tests) with the fields sphctl prints.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <vector>

#include "sph/protocol/messages.h"
#include "sph/protocol/verify.h"

namespace {

size_t sink = 0;
std::vector<uint8_t> gpu;  // stands in for the viewer's vertex buffers

void upload(const void* data, size_t bytes) {
  gpu.resize(bytes);
  if (bytes > 0) std::memcpy(gpu.data(), data, bytes);
  sink += bytes > 0 ? gpu[bytes - 1] : 0;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  namespace protocol = sph::protocol;
  namespace wire = sph::wire;
  if (protocol::check_frame(data, size) == protocol::FrameCheck::kOk) {
    // What the viewer's ParticleRenderer::upload reads of a frame that passed check_frame().
    const wire::Frame* f = wire::GetFrame(data);
    const size_t n = f->particle_count();
    if (n > 0) {
      if (f->positions() && f->positions()->size() >= 3 * n) {
        upload(f->positions()->data(), 12 * n);
      } else {
        upload(f->positions_q()->data(), 6 * n);
        if (const wire::Vec3f* s = f->quant_scale()) sink += s->x() > 0;
        if (const wire::Vec3f* o = f->quant_offset()) sink += o->x() > 0;
      }
      if (f->color()) {
        upload(f->color()->data(), 4 * n);
      } else if (f->color_q()) {
        upload(f->color_q()->data(), 2 * n);
      }
    }
    sink += f->particle_radius() > 0 ? 1 : 0;
    sink += f->color_max() - f->color_min() > 0 ? 1 : 0;
  }
  if (const wire::Frame* f = protocol::verify_frame(std::span<const uint8_t>(data, size))) {
    sink += f->sequence() + f->step() + f->particle_count();
    if (const wire::Stats* st = f->stats()) {
      sink += st->steps_per_second() > 0;
      sink += wire::EnumNameRunState(st->run_state())[0] != 0;
    }
  }
  return 0;
}
