#pragma once
/// @file The settings of `pageturn serve`, validated by run_serve() (serve.cpp).

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "server/origins.hpp"

namespace pageturn::server {

struct ServerConfig {
  std::string address = "127.0.0.1";
  unsigned short port = 8080;  ///< 0 picks a free port (Server::port() tells which)
  std::filesystem::path web_root = "web";
  std::filesystem::path cache_dir;  ///< empty: no turn cache
  int threads = 1;                  ///< I/O threads, one io_context each (listener.hpp)
  int workers = 1;                  ///< pose worker threads for expensive poses
  /// Threads that compute turn-cache tables on demand, for a physical model on
  /// a page no table covers (server/on_demand.hpp); 0: none (such a hello is
  /// refused with not_cached). Needs cache_dir.
  int precompute_workers = 0;
  std::size_t max_sessions = 10000;
  /// Plain HTTP connections open at once (static files, /metrics, a request
  /// not yet upgraded); past it a new connection is closed at accept
  /// (--max-http-connections).
  std::size_t max_http_connections = 1024;
  /// A keep-alive HTTP connection answers requests for at most this long,
  /// then closes after its next response: a client that sends a request just
  /// before each idle timeout cannot hold a descriptor forever.
  double http_connection_max_seconds = 300;
  int max_grid = 128;  ///< largest grid side served; larger requests are capped
  /// A session without a message or control frame from its peer for half this
  /// long is pinged; without one for the whole of it, it is closed (Beast's
  /// suggested 300 s, kept by the session itself: websocket_session.hpp).
  double idle_timeout_seconds = 300;
  /// A session must send its hello within this long of the upgrade, or it is
  /// closed (a browser sends it at once; a script that holds sessions open
  /// without one would hold --max-sessions slots).
  double hello_timeout_seconds = 10;
  /// A write (frame, control message, ping, close) the peer has not taken
  /// within this long closes the connection: a peer that never reads.
  double write_timeout_seconds = 30;
  /// Poses of grids with more vertices than this go to the worker pool; smaller
  /// ones are computed on the session's strand (cheaper than two thread hops).
  std::size_t inline_max_vertices = 1024;
  /// Browser origins allowed CORS on static files and the /ws upgrade
  /// (--allow-origin; the default: the server's own origin and loopback).
  OriginPolicy allow_origins;
  /// Host names (without a port, lower case) a server bound to loopback
  /// answers besides loopback's own (--allow-host: a reverse proxy on the same
  /// machine that passes the public name on); "*" turns the check off.
  std::vector<std::string> allow_hosts;
};

}  // namespace pageturn::server
