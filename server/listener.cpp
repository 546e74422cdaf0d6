#include "server/listener.hpp"

#include <chrono>
#include <string>

#include <spdlog/spdlog.h>

#include "models/core/error.hpp"
#include "server/http_session.hpp"

namespace pageturn::server {

void fail(beast::error_code ec, const char* what) {
  if (ec == net::error::operation_aborted || ec == websocket::error::closed ||
      ec == http::error::end_of_stream || ec == net::error::eof)
    return;
  spdlog::debug("{}: {}", what, ec.message());
}

listener::listener(std::vector<net::io_context*> contexts, const tcp::endpoint& endpoint,
                   std::shared_ptr<SharedState> state)
    : contexts_(std::move(contexts)),
      acceptor_(contexts_.at(0)->get_executor()),
      state_(std::move(state)),
      retry_(contexts_.at(0)->get_executor()) {
  beast::error_code ec;
  const auto check = [&](const char* what) {
    if (ec)
      fail_input(std::string("cannot ") + what + " " + endpoint.address().to_string() + ":" +
                 std::to_string(endpoint.port()) + ": " + ec.message());
  };
  acceptor_.open(endpoint.protocol(), ec);
  check("open");
  acceptor_.set_option(net::socket_base::reuse_address(true), ec);
  check("configure");
  acceptor_.bind(endpoint, ec);
  check("bind");
  acceptor_.listen(net::socket_base::max_listen_connections, ec);
  check("listen on");
  port_ = acceptor_.local_endpoint(ec).port();
}

void listener::run() { do_accept(); }

void listener::stop() {
  net::post(acceptor_.get_executor(), [self = shared_from_this()] {
    beast::error_code ec;
    self->retry_.cancel();
    self->acceptor_.close(ec);
  });
}

void listener::do_accept() {
  // The next context in turn owns the connection for its whole life.
  net::io_context& owner = *contexts_[next_];
  next_ = (next_ + 1) % contexts_.size();
  acceptor_.async_accept(owner,
                         beast::bind_front_handler(&listener::on_accept, shared_from_this()));
}

void listener::on_accept(beast::error_code ec, socket_type socket) {
  if (ec == net::error::operation_aborted || !acceptor_.is_open()) return;
  if (ec) {
    // Out of file descriptors (or a transient error): wait instead of spinning,
    // and say so once every 10 s, not every 50 ms.
    const auto now = std::chrono::steady_clock::now();
    if (now - warned_ >= std::chrono::seconds(10)) {
      if (unlogged_errors_ > 0)
        spdlog::warn("accept: {} ({} more accept errors since the last report)", ec.message(),
                     unlogged_errors_);
      else
        spdlog::warn("accept: {}", ec.message());
      warned_ = now;
      unlogged_errors_ = 0;
    } else {
      ++unlogged_errors_;
    }
    retry_.expires_after(std::chrono::milliseconds(50));
    retry_.async_wait([self = shared_from_this()](beast::error_code e) {
      if (!e) self->do_accept();
    });
    return;
  }
  if (!state_->http_open()) {
    // --max-http-connections plain HTTP connections are open: this one is
    // closed at once (a WebSocket session holds no such slot once upgraded).
    state_->metrics().http_refused();
    beast::error_code ignored;
    socket.close(ignored);
  } else {
    std::make_shared<http_session>(std::move(socket), state_)->run();
  }
  do_accept();
}

}  // namespace pageturn::server
