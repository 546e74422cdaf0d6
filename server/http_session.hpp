#pragma once
/// @file One HTTP connection (Beast's chat-multi `http_session`): static files of
/// the web root (GET and HEAD, ETag and If-None-Match, gzip for text, CORS and
/// preflights for the origins of --allow-origin), /healthz, /metrics, and the
/// upgrade of /ws to a websocket_session, refused with 403 for an Origin not
/// allowed. One request at a time, keep-alive.

#include <chrono>
#include <filesystem>
#include <memory>
#include <optional>

#include "server/beast.hpp"
#include "server/shared_state.hpp"

namespace pageturn::server {

class http_session : public std::enable_shared_from_this<http_session> {
 public:
  /// A connection counted in by SharedState::http_open(); counted out when
  /// this ends (closed, or its socket upgraded to a WebSocket).
  http_session(socket_type&& socket, std::shared_ptr<SharedState> state);
  ~http_session();
  http_session(const http_session&) = delete;
  http_session& operator=(const http_session&) = delete;
  void run();

 private:
  void do_read();
  void on_read(beast::error_code ec, std::size_t bytes);
  void on_write(bool close, beast::error_code ec, std::size_t bytes);
  /// Writes @p response; @p hold is kept alive until the write ends (the bytes a
  /// span_body points to).
  template <class Body>
  void send(http::response<Body>&& response, std::shared_ptr<const void> hold = {});
  void handle(http::request<http::string_body>&& request);
  void refuse(const http::request<http::string_body>& request, const Resolved& resolved);
  void preflight(const http::request<http::string_body>& request);
  void serve_file(const http::request<http::string_body>& request,
                  const std::filesystem::path& file);
  /// Access-Control-Allow-Origin for an allowed Origin ("*" for --allow-origin *).
  template <class Message>
  void allow_origin(Message& response, const http::request<http::string_body>& request) const;

  http_stream stream_;
  beast::flat_buffer buffer_;
  std::shared_ptr<SharedState> state_;
  std::optional<http::request_parser<http::string_body>> parser_;
  std::shared_ptr<void> response_;  ///< keeps the response alive during the write
  std::shared_ptr<const void> hold_;
  std::chrono::steady_clock::time_point opened_ = std::chrono::steady_clock::now();
};

}  // namespace pageturn::server
