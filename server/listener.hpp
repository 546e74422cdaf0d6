#pragma once
/// @file Accepts TCP connections on the server's one port and hands each to an
/// http_session on its own strand (Beast's chat-multi `listener`).

#include <memory>

#include "server/beast.hpp"
#include "server/shared_state.hpp"

namespace pageturn::server {

class listener : public std::enable_shared_from_this<listener> {
 public:
  /// Opens, binds and listens. @throws InvalidInput when the address cannot be bound.
  listener(net::io_context& ioc, const tcp::endpoint& endpoint, std::shared_ptr<SharedState> state);

  void run();
  /// Stops accepting (thread-safe: posted to the acceptor's strand).
  void stop();
  unsigned short port() const { return port_; }

 private:
  void do_accept();
  void on_accept(beast::error_code ec, tcp::socket socket);

  net::io_context& ioc_;
  net::strand<net::io_context::executor_type> strand_;
  tcp::acceptor acceptor_;
  std::shared_ptr<SharedState> state_;
  net::steady_timer retry_;
  unsigned short port_ = 0;
};

}  // namespace pageturn::server
