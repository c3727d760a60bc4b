// A control-channel client for sphctl, the tests and the benchmarks: REQ with a receive
// timeout, and on timeout the socket is closed and reopened (the ZeroMQ guide's Lazy Pirate),
// so a lost reply never wedges the client.
#pragma once

#include <chrono>
#include <cstdint>
#include <optional>
#include <string>

#include <zmq.hpp>

#include "sph/client/curve_keys.h"
#include "sph/protocol/request_codec.h"
#include "sph/wire/control_reply_generated.h"

namespace sph::client {

struct Reply {
  enum class Status {
    kOk,        // a verified ControlReply (its code may still be an error)
    kTimeout,   // no reply within the timeout; the socket was reopened
    kBadReply,  // something came back that is not a ControlReply
  } status = Status::kTimeout;
  protocol::Bytes bytes;
  const wire::ControlReply* get() const { return wire::GetControlReply(bytes.data()); }
  bool ok() const { return status == Status::kOk && get()->code() == wire::ErrorCode_OK; }
};

class ControlClient {
 public:
  // curve: the server's public key and ours (nullopt: no CURVE, as on the loopback).
  ControlClient(zmq::context_t& context, std::string endpoint,
                std::chrono::milliseconds timeout = std::chrono::milliseconds(3000),
                std::optional<ClientKeys> curve = std::nullopt);

  // Request ids are the caller's to choose; next_id() hands out increasing ones.
  uint64_t next_id() { return ++last_id_; }
  Reply request(const protocol::Bytes& request);
  void set_timeout(std::chrono::milliseconds timeout) { timeout_ = timeout; }
  const std::string& endpoint() const { return endpoint_; }

 private:
  void open();

  zmq::context_t& context_;
  std::string endpoint_;
  std::chrono::milliseconds timeout_;
  std::optional<ClientKeys> curve_;
  zmq::socket_t socket_;
  uint64_t last_id_ = 0;
};

// A SUB socket on endpoint subscribed to everything. conflate keeps only the newest message
// (what a viewer wants); tests that count messages leave it off. curve: as for ControlClient.
zmq::socket_t make_subscriber(zmq::context_t& context, const std::string& endpoint,
                              bool conflate = false, int receive_hwm = 1000,
                              const ClientKeys* curve = nullptr);

// Receives one message within timeout into out; false on timeout.
bool receive(zmq::socket_t& socket, protocol::Bytes& out, std::chrono::milliseconds timeout);

}  // namespace sph::client
