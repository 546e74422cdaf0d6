#pragma once
/// @file Accepts TCP connections on the server's one port and hands each to an
/// http_session (Beast's chat-multi `listener`). The connections are dealt round
/// robin over the I/O contexts, one thread each, so a connection needs no strand.

#include <chrono>
#include <cstddef>
#include <memory>
#include <vector>

#include "server/beast.hpp"
#include "server/shared_state.hpp"

namespace pageturn::server {

class listener : public std::enable_shared_from_this<listener> {
 public:
  /// Opens, binds and listens. @throws InvalidInput when the address cannot be bound.
  /// The acceptor runs on @p contexts[0]; connections go to each context in turn.
  listener(std::vector<net::io_context*> contexts, const tcp::endpoint& endpoint,
           std::shared_ptr<SharedState> state);

  void run();
  /// Stops accepting (thread-safe: posted to the acceptor's strand).
  void stop();
  unsigned short port() const { return port_; }

 private:
  void do_accept();
  void on_accept(beast::error_code ec, socket_type socket);

  std::vector<net::io_context*> contexts_;
  std::size_t next_ = 0;
  net::basic_socket_acceptor<tcp, executor_type> acceptor_;
  std::shared_ptr<SharedState> state_;
  net::basic_waitable_timer<std::chrono::steady_clock, net::wait_traits<std::chrono::steady_clock>,
                            executor_type>
      retry_;
  unsigned short port_ = 0;
  /// Accept errors (out of descriptors) are logged at most once every few
  /// seconds, with how many were not: the acceptor retries every 50 ms.
  std::chrono::steady_clock::time_point warned_{};
  long unlogged_errors_ = 0;
};

}  // namespace pageturn::server
