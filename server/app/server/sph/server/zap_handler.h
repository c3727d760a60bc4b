// ZeroMQ's authentication handler (ZAP, RFC 27) for CURVE: a REP socket on
// inproc://zeromq.zap.01 in the server's context, on its own thread, answering every handshake
// of the three CURVE sockets: 200 for a client key on the allow-list, 400 for any other.
// libzmq asks it before a connection carries a single message, so a refused client gets
// neither frames nor replies. The IoLoop owns it and destroys it before the context.
#pragma once

#include <atomic>
#include <set>
#include <string>
#include <thread>

#include <zmq.hpp>

#include "sph/client/curve_keys.h"
#include "sph/server/logger.h"

namespace sph::server {

class ZapHandler {
 public:
  static constexpr const char* kDomain = "sph";

  // Binds the handler's socket now (before any CURVE socket binds) and starts its thread.
  ZapHandler(zmq::context_t& context, const std::vector<client::AllowedKey>& allowed, Logger& log);
  ~ZapHandler();
  ZapHandler(const ZapHandler&) = delete;
  ZapHandler& operator=(const ZapHandler&) = delete;

 private:
  void run();
  void answer(std::vector<zmq::message_t>& request);

  Logger& log_;
  std::set<std::string> allowed_;  // 32-byte binary public keys
  std::set<std::string> refused_logged_;
  zmq::socket_t socket_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace sph::server
