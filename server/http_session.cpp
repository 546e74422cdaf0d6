#include "server/http_session.hpp"

#include <chrono>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include <spdlog/spdlog.h>

#include "server/websocket_session.hpp"

namespace pageturn::server {

namespace {

constexpr std::uint64_t kBodyLimit = 8 * 1024;  ///< GET and HEAD carry no body
constexpr auto kTimeout = std::chrono::seconds(30);
constexpr std::string_view kServerName = "pageturn";
/// web/ has no versioned paths that could be cached for long: every static file
/// is revalidated on each use, cheaply, by its ETag.
constexpr std::string_view kCacheControl = "no-cache";
/// A content-named file (static_files.hpp, content_named): its name changes
/// with its bytes, so it is kept a year and never revalidated.
constexpr std::string_view kImmutable = "public, max-age=31536000, immutable";
/// What a preflight may ask to send: validators only, nothing that changes what
/// is served.
constexpr std::string_view kPreflightHeaders = "If-None-Match, If-Modified-Since, Cache-Control";
constexpr std::string_view kPreflightMaxAge = "3600";

/// Beast 1.74 takes and gives boost::string_view.
beast::string_view bsv(std::string_view s) { return {s.data(), s.size()}; }
std::string_view sv(beast::string_view s) { return {s.data(), s.size()}; }

/// The headers of every response.
template <class Message>
void common_headers(Message& res) {
  res.set(http::field::server, bsv(kServerName));
  res.set("X-Content-Type-Options", "nosniff");
}

http::response<http::string_body> text_response(
    const http::request<http::string_body>& req, http::status status, std::string body,
    std::string_view type = "text/plain; charset=utf-8") {
  http::response<http::string_body> res{status, req.version()};
  common_headers(res);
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

/// The Origin header's value; nullopt when there is none (not a browser's
/// cross-origin request, or not a browser).
std::optional<std::string_view> origin_of(const http::request<http::string_body>& req) {
  const auto it = req.find(http::field::origin);
  if (it == req.end()) return std::nullopt;
  return sv(it->value());
}

}  // namespace

http_session::http_session(socket_type&& socket, std::shared_ptr<SharedState> state)
    : stream_(std::move(socket)), state_(std::move(state)) {}

http_session::~http_session() { state_->http_close(); }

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
      common_headers(res);
      res.keep_alive(false);
      res.body() = "request too large\n";
      res.prepare_payload();
      return send(std::move(res));
    }
    return fail(ec, "http read");
  }
  if (state_->loopback_only() &&
      !host_allowed(sv(parser_->get()[http::field::host]), state_->config().allow_hosts)) {
    // Bound to loopback: only this machine's own names (DNS rebinding).
    state_->metrics().host_refused();
    auto res = text_response(parser_->get(), http::status::misdirected_request,
                             "this server is bound to loopback and answers only a loopback "
                             "Host (localhost, 127.0.0.1, [::1]) or one of --allow-host\n");
    res.keep_alive(false);
    return send(std::move(res));
  }
  if (websocket::is_upgrade(parser_->get())) {
    auto& req = parser_->get();
    const std::string_view target(req.target().data(), req.target().size());
    if (target == "/ws" || target.substr(0, 4) == "/ws?") {
      // A browser always sends Origin with an upgrade; other clients need not.
      const auto origin = origin_of(req);
      if (origin && !state_->origins().allowed(*origin, sv(req[http::field::host]))) {
        state_->metrics().websocket_origin_refused();
        spdlog::debug("ws: refused the origin '{}'", *origin);
        auto res = text_response(req, http::status::forbidden,
                                 "this origin may not open the WebSocket (--allow-origin)\n");
        res.keep_alive(false);
        return send(std::move(res));
      }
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
void http_session::send(http::response<Body>&& response, std::shared_ptr<const void> hold) {
  auto sp = std::make_shared<http::response<Body>>(std::move(response));
  // Past its age a keep-alive connection closes after this response.
  if (std::chrono::duration<double>(std::chrono::steady_clock::now() - opened_).count() >
      state_->config().http_connection_max_seconds)
    sp->keep_alive(false);
  response_ = sp;
  hold_ = std::move(hold);
  state_->metrics().http_request();
  http::async_write(
      stream_, *sp,
      beast::bind_front_handler(&http_session::on_write, shared_from_this(), sp->need_eof()));
}

void http_session::on_write(bool close, beast::error_code ec, std::size_t) {
  response_.reset();
  hold_.reset();
  if (ec) return fail(ec, "http write");
  if (close) {
    stream_.socket().shutdown(tcp::socket::shutdown_send, ec);
    return;
  }
  do_read();
}

void http_session::handle(http::request<http::string_body>&& req) {
  const std::string_view target = sv(req.target());
  const std::string_view path = target.substr(0, target.find_first_of("?#"));
  const bool endpoint = path == "/healthz" || path == "/metrics";
  if (req.method() == http::verb::options && !endpoint && origin_of(req) &&
      req.find(http::field::access_control_request_method) != req.end())
    return preflight(req);
  if (req.method() != http::verb::get && req.method() != http::verb::head) {
    auto res = text_response(req, http::status::method_not_allowed, "only GET and HEAD\n");
    res.set(http::field::allow, "GET, HEAD");
    return send(std::move(res));
  }
  if (path == "/healthz") return send(text_response(req, http::status::ok, "ok\n"));
  if (path == "/metrics")
    return send(text_response(req, http::status::ok, state_->metrics().prometheus(),
                              "text/plain; version=0.0.4; charset=utf-8"));
  const Resolved resolved = state_->web_root().resolve(target);
  if (resolved.status != Resolved::Status::ok) return refuse(req, resolved);
  serve_file(req, resolved.file);
}

void http_session::refuse(const http::request<http::string_body>& req, const Resolved& resolved) {
  switch (resolved.status) {
    case Resolved::Status::bad_request:
      spdlog::debug("http: refused '{}': {}", sv(req.target()), resolved.reason);
      return send(text_response(req, http::status::bad_request, resolved.reason + "\n"));
    case Resolved::Status::forbidden:
      spdlog::debug("http: refused '{}': {}", sv(req.target()), resolved.reason);
      return send(text_response(req, http::status::forbidden, resolved.reason + "\n"));
    case Resolved::Status::ok:
    case Resolved::Status::not_found: break;
  }
  send(text_response(req, http::status::not_found, "not found\n"));
}

template <class Message>
void http_session::allow_origin(Message& res, const http::request<http::string_body>& req) const {
  const OriginPolicy& origins = state_->origins();
  if (origins.any()) {
    res.set(http::field::access_control_allow_origin, "*");
    return;
  }
  const auto origin = origin_of(req);
  if (origin && origins.allowed(*origin, sv(req[http::field::host])))
    res.set(http::field::access_control_allow_origin, bsv(*origin));
}

void http_session::preflight(const http::request<http::string_body>& req) {
  const std::string_view origin = *origin_of(req);
  if (!state_->origins().allowed(origin, sv(req[http::field::host]))) {
    state_->metrics().preflight_refused();
    spdlog::debug("http: refused a preflight from the origin '{}'", origin);
    auto res = text_response(req, http::status::forbidden, "this origin is not allowed\n");
    res.set(http::field::vary, "Origin");
    return send(std::move(res));
  }
  const Resolved resolved = state_->web_root().resolve(sv(req.target()));
  if (resolved.status != Resolved::Status::ok) return refuse(req, resolved);
  http::response<http::empty_body> res{http::status::no_content, req.version()};
  common_headers(res);
  allow_origin(res, req);
  res.set(http::field::access_control_allow_methods, "GET, HEAD");
  res.set(http::field::access_control_allow_headers, bsv(kPreflightHeaders));
  res.set(http::field::access_control_max_age, bsv(kPreflightMaxAge));
  res.set(http::field::vary, "Origin");
  res.keep_alive(req.keep_alive());
  send(std::move(res));
}

void http_session::serve_file(const http::request<http::string_body>& req,
                              const std::filesystem::path& file) {
  const auto version = file_version(file);
  if (!version) return send(text_response(req, http::status::not_found, "not found\n"));
  const std::string name = file.string();
  const bool text = compressible(name);
  std::shared_ptr<const std::string> gzip;
  if (text && accepts_gzip(sv(req[http::field::accept_encoding])))
    gzip = state_->gzip().get(file, *version);
  const std::string etag = make_etag(*version, gzip != nullptr);
  const auto type = mime_type(name);
  const auto headers = [&](auto& res) {
    common_headers(res);
    res.set(http::field::cache_control, bsv(content_named(name) ? kImmutable : kCacheControl));
    res.set(http::field::etag, etag);
    res.set(http::field::vary, text ? "Origin, Accept-Encoding" : "Origin");
    allow_origin(res, req);
    // A page of the server may be framed only by the pages that may use it
    // (clickjacking: another site framing the viewer under its own controls).
    if (type.substr(0, 9) == "text/html")
      res.set("Content-Security-Policy",
              bsv("frame-ancestors " + state_->origins().frame_ancestors()));
    res.keep_alive(req.keep_alive());
  };

  if (const auto inm = req.find(http::field::if_none_match);
      inm != req.end() && etag_matches(sv(inm->value()), etag)) {
    http::response<http::empty_body> res{http::status::not_modified, req.version()};
    headers(res);
    return send(std::move(res));
  }
  const bool head = req.method() == http::verb::head;
  if (gzip) {
    const auto with_gzip = [&](auto& res) {
      headers(res);
      res.set(http::field::content_type, bsv(type));
      res.set(http::field::content_encoding, "gzip");
      res.content_length(gzip->size());
    };
    if (head) {
      http::response<http::empty_body> res{http::status::ok, req.version()};
      with_gzip(res);
      return send(std::move(res));
    }
    http::response<http::span_body<const char>> res{http::status::ok, req.version()};
    res.body() = {gzip->data(), gzip->size()};
    with_gzip(res);
    return send(std::move(res), gzip);  // the cache may drop it meanwhile
  }

  http::file_body::value_type body;
  beast::error_code ec;
  body.open(name.c_str(), beast::file_mode::scan, ec);
  if (ec) return send(text_response(req, http::status::not_found, "not found\n"));
  const auto size = body.size();
  if (head) {
    http::response<http::empty_body> res{http::status::ok, req.version()};
    headers(res);
    res.set(http::field::content_type, bsv(type));
    res.content_length(size);
    return send(std::move(res));
  }
  http::response<http::file_body> res{std::piecewise_construct, std::make_tuple(std::move(body)),
                                      std::make_tuple(http::status::ok, req.version())};
  headers(res);
  res.set(http::field::content_type, bsv(type));
  res.content_length(size);
  send(std::move(res));
}

}  // namespace pageturn::server
