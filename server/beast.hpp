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

/// Logs a failed operation at debug level; quiet about the ordinary ends of a
/// connection (operation_aborted, closed, eof). STYLE.md item 8.
void fail(beast::error_code ec, const char* what);
}  // namespace pageturn::server
