// What most integration tests need: a server on wildcard ports, a control client and
// subscribers, and waits that always have a deadline.
#pragma once

#include <gtest/gtest.h>

#include <chrono>
#include <functional>
#include <memory>
#include <thread>

#include "server_process.h"
#include "sph/client/control_client.h"
#include "sph/protocol/reply_codec.h"
#include "sph/protocol/request_codec.h"
#include "sph/protocol/verify.h"
#include "sph/protocol/version.h"

namespace sph::test {

using namespace std::chrono_literals;
using protocol::Bytes;
using protocol::choice_value;
using protocol::number_value;
using protocol::ParamValue;
using protocol::vector_value;

inline std::vector<std::string> tiny_args(std::vector<std::string> extra = {}) {
  // One solver thread: the suite runs on small shared machines.
  std::vector<std::string> a{"--scene", "tiny", "--threads", "1", "--log-level", "warn"};
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}

class Session {
 public:
  explicit Session(const ServerEndpoints& ep, std::chrono::milliseconds timeout = 5000ms)
      : endpoints(ep), control(context, ep.control, timeout) {}

  client::Reply request(const std::function<Bytes(uint64_t)>& make) {
    return control.request(make(control.next_id()));
  }
  // A reply that must come back verified; the test fails otherwise.
  const wire::ControlReply* must(client::Reply& r) {
    EXPECT_EQ(r.status, client::Reply::Status::kOk) << "no valid reply";
    return r.status == client::Reply::Status::kOk ? r.get() : nullptr;
  }
  wire::ErrorCode code_of(const std::function<Bytes(uint64_t)>& make) {
    last = request(make);
    return last.status == client::Reply::Status::kOk ? last.get()->code() : wire::ErrorCode_MAX;
  }
  // Status (its reply kept alive in `last`).
  const wire::StatusReply* status() {
    last = request(protocol::encode_get_status);
    if (last.status != client::Reply::Status::kOk) return nullptr;
    return last.get()->body_as_StatusReply();
  }
  zmq::socket_t subscribe_frames(bool conflate = false, int hwm = 1000) {
    return client::make_subscriber(context, endpoints.frames, conflate, hwm);
  }
  zmq::socket_t subscribe_events() { return client::make_subscriber(context, endpoints.events); }

  zmq::context_t context{1};
  ServerEndpoints endpoints;
  client::ControlClient control;
  client::Reply last;
};

// Receives into out until accept(out) gives a non-null pointer or the timeout passes.
template <class Accept>
auto next_accepted(zmq::socket_t& sub, Bytes& out, std::chrono::milliseconds timeout, Accept accept)
    -> decltype(accept(out)) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        deadline - std::chrono::steady_clock::now());
    if (!client::receive(sub, out, left)) return nullptr;
    if (const auto* m = accept(out)) return m;
  }
  return nullptr;
}

// Next valid frame within timeout (bytes kept in out).
inline const wire::Frame* next_frame(zmq::socket_t& sub, Bytes& out,
                                     std::chrono::milliseconds timeout = 5000ms) {
  return next_accepted(sub, out, timeout, [](const Bytes& b) { return protocol::verify_frame(b); });
}

// Next event of the given type within timeout.
inline const wire::Event* next_event(zmq::socket_t& sub, Bytes& out, wire::EventBody type,
                                     std::chrono::milliseconds timeout = 5000ms) {
  return next_accepted(sub, out, timeout, [type](const Bytes& b) -> const wire::Event* {
    const wire::Event* e = protocol::verify_event(b);
    return e && e->body_type() == type ? e : nullptr;
  });
}

// Polls cond every 10 ms until true or the timeout passes.
inline bool eventually(const std::function<bool()>& cond, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    if (cond()) return true;
    std::this_thread::sleep_for(10ms);
  }
  return cond();
}

}  // namespace sph::test
