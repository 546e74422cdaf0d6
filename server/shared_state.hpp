#pragma once
/// @file What every session of one server shares (Beast's chat-multi
/// `shared_state`): the configuration, the web root and its gzip cache, the
/// metrics, the pose worker pool and the registry of live WebSocket sessions with
/// its cap.

#include <atomic>
#include <cstddef>
#include <memory>
#include <mutex>
#include <string>
#include <unordered_map>
#include <vector>

#include "server/config.hpp"
#include "server/metrics.hpp"
#include "server/static_files.hpp"

namespace boost::asio {
class thread_pool;
}

namespace pageturn::server {

class websocket_session;
class TablePreparer;

class SharedState {
 public:
  /// @throws InvalidInput when the web root is not a directory.
  SharedState(ServerConfig config, boost::asio::thread_pool& workers);
  ~SharedState();

  const ServerConfig& config() const { return config_; }
  const WebRoot& web_root() const { return web_root_; }
  const OriginPolicy& origins() const { return config_.allow_origins; }
  /// Bound to a loopback address: requests must name a loopback Host.
  bool loopback_only() const { return loopback_only_; }
  GzipCache& gzip() { return gzip_; }
  Metrics& metrics() { return metrics_; }
  boost::asio::thread_pool& workers() { return workers_; }
  /// The "models" list of ready.
  const std::vector<std::string>& models() const { return models_; }
  /// The on-demand tables (null: config precompute_workers 0, or no cache_dir).
  TablePreparer* preparer() const { return preparer_.get(); }

  /// Registers a session unless the cap is reached or the server is stopping.
  /// Thread-safe. @return false when refused.
  bool join(const std::shared_ptr<websocket_session>& session);
  /// Thread-safe; a session that never joined is ignored.
  void leave(const websocket_session* session);
  /// Stops admitting sessions and closes every registered one with going_away
  /// (each on its own strand). Thread-safe.
  void close_all();
  std::size_t session_count() const;

  /// Counts a plain HTTP connection in unless --max-http-connections are
  /// open. Thread-safe. @return false when refused (the caller closes it).
  bool http_open() {
    if (http_connections_.fetch_add(1, std::memory_order_relaxed) >= config_.max_http_connections) {
      http_connections_.fetch_sub(1, std::memory_order_relaxed);
      return false;
    }
    return true;
  }
  /// Counts a plain HTTP connection out (closed, or upgraded to a WebSocket).
  void http_close() { http_connections_.fetch_sub(1, std::memory_order_relaxed); }
  std::size_t http_connections() const { return http_connections_.load(); }

 private:
  ServerConfig config_;
  bool loopback_only_ = false;
  std::atomic<std::size_t> http_connections_{0};
  WebRoot web_root_;
  GzipCache gzip_;
  Metrics metrics_;
  boost::asio::thread_pool& workers_;
  std::vector<std::string> models_;
  std::unique_ptr<TablePreparer> preparer_;
  mutable std::mutex mutex_;
  bool stopping_ = false;
  std::unordered_map<const websocket_session*, std::weak_ptr<websocket_session>> sessions_;
};

}  // namespace pageturn::server
