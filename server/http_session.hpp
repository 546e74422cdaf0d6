#pragma once
/// @file One HTTP connection (Beast's chat-multi `http_session`): static files of
/// the web root (GET and HEAD), /healthz, /metrics, and the upgrade of /ws to a
/// websocket_session. One request at a time, keep-alive.

#include <memory>
#include <optional>

#include "server/beast.hpp"
#include "server/shared_state.hpp"

namespace pageturn::server {

class http_session : public std::enable_shared_from_this<http_session> {
 public:
  http_session(socket_type&& socket, std::shared_ptr<SharedState> state);
  void run();

 private:
  void do_read();
  void on_read(beast::error_code ec, std::size_t bytes);
  void on_write(bool close, beast::error_code ec, std::size_t bytes);
  template <class Body>
  void send(http::response<Body>&& response);
  void handle(http::request<http::string_body>&& request);

  http_stream stream_;
  beast::flat_buffer buffer_;
  std::shared_ptr<SharedState> state_;
  std::optional<http::request_parser<http::string_body>> parser_;
  std::shared_ptr<void> response_;  ///< keeps the response alive during the write
};

}  // namespace pageturn::server
