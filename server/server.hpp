#pragma once
/// @file The whole server behind one small class, Beast kept out of this header:
/// `pageturn serve` runs it until a signal, the tests run it in-process on an
/// ephemeral port.

#include <memory>

#include "server/config.hpp"

namespace pageturn::server {

class Metrics;

class Server {
 public:
  /// Binds and listens (port 0: a free port). @throws InvalidInput for a bad web
  /// root or an address that cannot be bound.
  explicit Server(ServerConfig config);
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  unsigned short port() const;
  Metrics& metrics();

  /// Starts the I/O threads and the pose workers and returns.
  void start();
  /// Runs until SIGINT or SIGTERM, then shuts down gracefully (as stop()).
  void run_until_signal();
  /// Graceful shutdown: stops accepting, closes every session with going_away,
  /// waits for them up to @p grace_ms, then stops the I/O threads. Returns within
  /// about grace_ms + 100 ms. Idempotent.
  void stop(int grace_ms = 700);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace pageturn::server
