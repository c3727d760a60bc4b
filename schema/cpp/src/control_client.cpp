#include "sph/client/control_client.h"

#include "sph/protocol/reply_codec.h"

namespace sph::client {

ControlClient::ControlClient(zmq::context_t& context, std::string endpoint,
                             std::chrono::milliseconds timeout, std::optional<ClientKeys> curve)
    : context_(context),
      endpoint_(std::move(endpoint)),
      timeout_(timeout),
      curve_(std::move(curve)) {
  open();
}

void ControlClient::open() {
  socket_ = zmq::socket_t(context_, zmq::socket_type::req);
  socket_.set(zmq::sockopt::linger, 0);
  // A reply to an earlier, abandoned request is discarded rather than taken for this one.
  socket_.set(zmq::sockopt::req_correlate, 1);
  socket_.set(zmq::sockopt::req_relaxed, 1);
  if (curve_) apply_client_keys(socket_, *curve_);
  socket_.connect(endpoint_);
}

Reply ControlClient::request(const protocol::Bytes& request) {
  Reply reply;
  try {
    socket_.send(zmq::buffer(request), zmq::send_flags::dontwait);
  } catch (const zmq::error_t&) {
    open();  // EAGAIN: not connected yet and the pipe is full; treat as a timeout
    return reply;
  }
  if (!receive(socket_, reply.bytes, timeout_)) {
    // Lazy Pirate: the socket may hold a half-done exchange; start over with a fresh one.
    open();
    reply.status = Reply::Status::kTimeout;
    return reply;
  }
  reply.status =
      protocol::verify_reply(reply.bytes) ? Reply::Status::kOk : Reply::Status::kBadReply;
  return reply;
}

zmq::socket_t make_subscriber(zmq::context_t& context, const std::string& endpoint, bool conflate,
                              int receive_hwm, const ClientKeys* curve) {
  zmq::socket_t s(context, zmq::socket_type::sub);
  s.set(zmq::sockopt::linger, 0);
  s.set(zmq::sockopt::rcvhwm, receive_hwm);
  if (conflate) s.set(zmq::sockopt::conflate, 1);
  s.set(zmq::sockopt::subscribe, "");
  if (curve) apply_client_keys(s, *curve);
  s.connect(endpoint);
  return s;
}

bool receive(zmq::socket_t& socket, protocol::Bytes& out, std::chrono::milliseconds timeout) {
  zmq::pollitem_t item{socket.handle(), 0, ZMQ_POLLIN, 0};
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        deadline - std::chrono::steady_clock::now());
    try {
      if (zmq::poll(&item, 1, std::max(left, std::chrono::milliseconds(0))) > 0) {
        zmq::message_t msg;
        if (socket.recv(msg, zmq::recv_flags::dontwait)) {
          const auto* p = static_cast<const uint8_t*>(msg.data());
          out.assign(p, p + msg.size());
          return true;
        }
      }
    } catch (const zmq::error_t& e) {
      if (e.num() != EINTR) return false;
    }
    if (std::chrono::steady_clock::now() >= deadline) return false;
  }
}

}  // namespace sph::client
