// Frames: they arrive, decode, and describe the scene; several and late subscribers all see
// the stream.
#include <cmath>

#include "test_session.h"

namespace sph::test {
namespace {

TEST(Frames, ArriveDecodeAndStayInsideTheDomain) {
  ServerProcess server(tiny_args());
  ASSERT_TRUE(server.ok()) << server.output();
  Session s(server.endpoints());
  auto hello = s.request([](uint64_t id) { return protocol::encode_hello(id, "test"); });
  ASSERT_TRUE(hello.ok());
  const uint32_t count = hello.get()->body_as_HelloReply()->particle_count();
  ASSERT_GT(count, 0u);

  auto sub = s.subscribe_frames();
  Bytes bytes;
  for (int i = 0; i < 5; ++i) {
    const wire::Frame* f = next_frame(sub, bytes);
    ASSERT_NE(f, nullptr) << "no frame within 5 s";
    EXPECT_EQ(f->protocol_major(), protocol::kProtocolMajor);
    EXPECT_EQ(f->particle_count(), count);
    ASSERT_NE(f->positions(), nullptr);
    ASSERT_EQ(f->positions()->size(), 3u * count);
    ASSERT_NE(f->color(), nullptr);
    EXPECT_EQ(f->color()->size(), count);
    ASSERT_NE(f->stats(), nullptr);
    const auto* lo = f->domain_min();
    const auto* hi = f->domain_max();
    const float eps = 1e-5f;
    for (uint32_t p = 0; p < count; ++p) {
      const float x = f->positions()->Get(3 * p), y = f->positions()->Get(3 * p + 1),
                  z = f->positions()->Get(3 * p + 2);
      ASSERT_TRUE(std::isfinite(x) && std::isfinite(y) && std::isfinite(z)) << "particle " << p;
      ASSERT_TRUE(x >= lo->x() - eps && x <= hi->x() + eps && y >= lo->y() - eps &&
                  y <= hi->y() + eps && z >= lo->z() - eps && z <= hi->z() + eps)
          << "particle " << p << " at " << x << "," << y << "," << z;
    }
  }
}

TEST(Frames, QuantizedFramesDecodeCloseToTheDomain) {
  ServerProcess server(tiny_args({"--quantize", "--paused"}));
  ASSERT_TRUE(server.ok()) << server.output();
  Session s(server.endpoints());
  auto sub = s.subscribe_frames();
  Bytes bytes;
  const wire::Frame* f = next_frame(sub, bytes);
  ASSERT_NE(f, nullptr);
  ASSERT_NE(f->positions_q(), nullptr);
  EXPECT_EQ(f->positions(), nullptr);
  EXPECT_EQ(f->positions_q()->size(), 3u * f->particle_count());
  const float y0 = f->quant_offset()->y() + f->positions_q()->Get(1) * f->quant_scale()->y();
  EXPECT_GE(y0, f->domain_min()->y());
  EXPECT_LE(y0, f->domain_max()->y());
}

TEST(Frames, TwoSubscribersAndALateJoinerAllReceive) {
  ServerProcess server(tiny_args({"--publish-hz", "30"}));
  ASSERT_TRUE(server.ok()) << server.output();
  Session s(server.endpoints());
  auto a = s.subscribe_frames();
  auto b = s.subscribe_frames();
  Bytes ba, bb;
  const wire::Frame* fa = next_frame(a, ba);
  const wire::Frame* fb = next_frame(b, bb);
  ASSERT_NE(fa, nullptr);
  ASSERT_NE(fb, nullptr);
  // Both see the same stream: later frames have higher sequence numbers on both.
  const uint64_t seq_a = fa->sequence();
  fa = next_frame(a, ba);
  ASSERT_NE(fa, nullptr);
  EXPECT_GT(fa->sequence(), seq_a);

  // A late joiner needs nothing but the next frame: complete keyframes only.
  std::this_thread::sleep_for(300ms);
  const auto t0 = std::chrono::steady_clock::now();
  auto late = s.subscribe_frames(/*conflate=*/true);
  Bytes bl;
  const wire::Frame* fl = next_frame(late, bl);
  const double waited =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_NE(fl, nullptr);
  EXPECT_EQ(fl->positions()->size(), 3u * fl->particle_count());
  // One frame period (33 ms) plus connection set-up on a loaded machine.
  EXPECT_LT(waited, 1.0 / 30 + 0.25) << "late joiner waited " << waited << " s";
  RecordProperty("late_joiner_first_frame_ms", static_cast<int>(waited * 1000));
}

}  // namespace
}  // namespace sph::test
