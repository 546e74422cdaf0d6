#include "server/http_session.hpp"

#include <chrono>
#include <string>
#include <string_view>

#include <spdlog/spdlog.h>

#include "server/websocket_session.hpp"

namespace pageturn::server {

namespace {

constexpr std::uint64_t kBodyLimit = 8 * 1024;  ///< GET and HEAD carry no body
constexpr auto kTimeout = std::chrono::seconds(30);
constexpr std::string_view kServerName = "pageturn";

/// Beast 1.74 takes boost::string_view.
beast::string_view bsv(std::string_view s) { return {s.data(), s.size()}; }

http::response<http::string_body> text_response(
    const http::request<http::string_body>& req, http::status status, std::string body,
    std::string_view type = "text/plain; charset=utf-8") {
  http::response<http::string_body> res{status, req.version()};
  res.set(http::field::server, bsv(kServerName));
  res.set(http::field::content_type, bsv(type));
  res.keep_alive(req.keep_alive());
  if (req.method() == http::verb::head) {
    res.content_length(body.size());
  } else {
    res.body() = std::move(body);
    res.prepare_payload();
  }
  return res;
}

}  // namespace

http_session::http_session(socket_type&& socket, std::shared_ptr<SharedState> state)
    : stream_(std::move(socket)), state_(std::move(state)) {}

void http_session::run() { do_read(); }

void http_session::do_read() {
  parser_.emplace();
  parser_->body_limit(kBodyLimit);
  stream_.expires_after(kTimeout);
  http::async_read(stream_, buffer_, *parser_,
                   beast::bind_front_handler(&http_session::on_read, shared_from_this()));
}

void http_session::on_read(beast::error_code ec, std::size_t) {
  if (ec == http::error::end_of_stream) {
    stream_.socket().shutdown(tcp::socket::shutdown_send, ec);
    return;
  }
  if (ec) {
    if (ec == http::error::body_limit || ec == http::error::header_limit) {
      // Answer, then close: the rest of the request cannot be trusted.
      http::response<http::string_body> res{http::status::payload_too_large, 11};
      res.set(http::field::server, bsv(kServerName));
      res.keep_alive(false);
      res.body() = "request too large\n";
      res.prepare_payload();
      return send(std::move(res));
    }
    return fail(ec, "http read");
  }
  if (websocket::is_upgrade(parser_->get())) {
    auto& req = parser_->get();
    const std::string_view target(req.target().data(), req.target().size());
    if (target == "/ws" || target.substr(0, 4) == "/ws?") {
      stream_.expires_never();
      std::make_shared<websocket_session>(stream_.release_socket(), state_)
          ->run(parser_->release());
      return;
    }
    return send(text_response(req, http::status::not_found, "WebSocket is at /ws\n"));
  }
  handle(parser_->release());
}

template <class Body>
void http_session::send(http::response<Body>&& response) {
  auto sp = std::make_shared<http::response<Body>>(std::move(response));
  response_ = sp;
  state_->metrics().http_request();
  http::async_write(
      stream_, *sp,
      beast::bind_front_handler(&http_session::on_write, shared_from_this(), sp->need_eof()));
}

void http_session::on_write(bool close, beast::error_code ec, std::size_t) {
  response_.reset();
  if (ec) return fail(ec, "http write");
  if (close) {
    stream_.socket().shutdown(tcp::socket::shutdown_send, ec);
    return;
  }
  do_read();
}

void http_session::handle(http::request<http::string_body>&& req) {
  const std::string_view target(req.target().data(), req.target().size());
  if (req.method() != http::verb::get && req.method() != http::verb::head) {
    auto res = text_response(req, http::status::method_not_allowed, "only GET and HEAD\n");
    res.set(http::field::allow, "GET, HEAD");
    return send(std::move(res));
  }
  const std::string_view path = target.substr(0, target.find_first_of("?#"));
  if (path == "/healthz") return send(text_response(req, http::status::ok, "ok\n"));
  if (path == "/metrics")
    return send(text_response(req, http::status::ok, state_->metrics().prometheus(),
                              "text/plain; version=0.0.4; charset=utf-8"));

  const Resolved resolved = state_->web_root().resolve(target);
  switch (resolved.status) {
    case Resolved::Status::ok: break;
    case Resolved::Status::bad_request:
      spdlog::debug("http: refused '{}': {}", target, resolved.reason);
      return send(text_response(req, http::status::bad_request, resolved.reason + "\n"));
    case Resolved::Status::forbidden:
      spdlog::debug("http: refused '{}': {}", target, resolved.reason);
      return send(text_response(req, http::status::forbidden, resolved.reason + "\n"));
    case Resolved::Status::not_found:
      return send(text_response(req, http::status::not_found, "not found\n"));
  }

  http::file_body::value_type body;
  beast::error_code ec;
  body.open(resolved.file.c_str(), beast::file_mode::scan, ec);
  if (ec) return send(text_response(req, http::status::not_found, "not found\n"));
  const auto size = body.size();
  const auto type = mime_type(resolved.file.string());
  if (req.method() == http::verb::head) {
    http::response<http::empty_body> res{http::status::ok, req.version()};
    res.set(http::field::server, bsv(kServerName));
    res.set(http::field::content_type, bsv(type));
    res.set(http::field::cache_control, "no-cache");
    res.content_length(size);
    res.keep_alive(req.keep_alive());
    return send(std::move(res));
  }
  http::response<http::file_body> res{std::piecewise_construct, std::make_tuple(std::move(body)),
                                      std::make_tuple(http::status::ok, req.version())};
  res.set(http::field::server, bsv(kServerName));
  res.set(http::field::content_type, bsv(type));
  res.set(http::field::cache_control, "no-cache");
  res.content_length(size);
  res.keep_alive(req.keep_alive());
  send(std::move(res));
}

}  // namespace pageturn::server
