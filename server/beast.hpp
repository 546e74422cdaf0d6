#pragma once
/// @file The Boost.Beast / Asio includes and aliases of the server's own .cpp
/// files (keep them out of every other header: a TU with Beast takes ~30 s).

#include <utility>  // before Asio: Boost 1.74's awaitable.hpp needs std::exchange under C++20

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>

namespace pageturn::server {
namespace beast = boost::beast;
namespace http = boost::beast::http;
namespace websocket = boost::beast::websocket;
namespace net = boost::asio;
using tcp = boost::asio::ip::tcp;

/// The server runs one io_context per I/O thread, each run by exactly one thread,
/// and a connection lives on one context for its whole life: its handlers never
/// run concurrently without a strand, and its I/O objects carry the concrete
/// executor type instead of the polymorphic any_io_executor (whose copies cost
/// allocations and atomic reference counts on every operation).
using executor_type = net::io_context::executor_type;
using socket_type = net::basic_stream_socket<tcp, executor_type>;
/// HTTP before the upgrade: Beast's stream with timeouts.
using http_stream = beast::basic_stream<tcp, executor_type>;
/// The WebSocket after the upgrade: Beast's own timeouts (stream_base::timeout)
/// on the bare socket.
using ws_stream = websocket::stream<socket_type>;

/// Logs a failed operation at debug level; quiet about the ordinary ends of a
/// connection (operation_aborted, closed, eof). Handlers return on error with
/// `if (ec) return fail(ec, "read");`.
void fail(beast::error_code ec, const char* what);
}  // namespace pageturn::server
