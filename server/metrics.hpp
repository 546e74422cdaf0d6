#pragma once
/// @file The server's counters and the pose-time histogram, written as the
/// Prometheus text exposition format for GET /metrics. Lock-free on the hot path
/// (one relaxed atomic per event); only the error table takes a mutex, and
/// errors are rare by construction.

#include <array>
#include <atomic>
#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <string_view>

namespace pageturn::server {

class Metrics {
 public:
  /// Upper bounds of the pose-time histogram's buckets, in seconds (+Inf implied).
  static constexpr std::array<double, 16> kPoseBuckets{1e-6, 2.5e-6, 5e-6, 1e-5, 2.5e-5, 5e-5,
                                                       1e-4, 2.5e-4, 5e-4, 1e-3, 2.5e-3, 5e-3,
                                                       1e-2, 0.1,    1.0,  10.0};
  /// Models the histogram is kept for: the eight of models/registry.cpp.
  static constexpr std::size_t kModels = 8;

  Metrics();

  void session_opened() {
    sessions_.fetch_add(1, std::memory_order_relaxed);
    opened_.fetch_add(1, std::memory_order_relaxed);
  }
  void session_closed() { sessions_.fetch_sub(1, std::memory_order_relaxed); }
  void session_refused() { refused_.fetch_add(1, std::memory_order_relaxed); }
  void frame_sent(std::size_t bytes) {
    frames_.fetch_add(1, std::memory_order_relaxed);
    frame_bytes_.fetch_add(bytes, std::memory_order_relaxed);
  }
  void text_sent(std::size_t bytes) { text_bytes_.fetch_add(bytes, std::memory_order_relaxed); }
  void grab_received() { grabs_.fetch_add(1, std::memory_order_relaxed); }
  /// A grab replaced by a newer one before it was computed (latest wins).
  void grab_stale() { stale_.fetch_add(1, std::memory_order_relaxed); }
  /// A grab whose pose equals the last one sent: no frame.
  void frame_unchanged() { unchanged_.fetch_add(1, std::memory_order_relaxed); }
  void http_request() { http_.fetch_add(1, std::memory_order_relaxed); }
  /// A /ws upgrade refused with 403: its Origin is not allowed (--allow-origin).
  void websocket_origin_refused() { ws_origin_refused_.fetch_add(1, std::memory_order_relaxed); }
  /// A request refused with 421: the server is bound to loopback and its Host
  /// is not a loopback name (DNS rebinding).
  void host_refused() { host_refused_.fetch_add(1, std::memory_order_relaxed); }
  /// A connection closed at accept: --max-http-connections were open.
  void http_refused() { http_refused_.fetch_add(1, std::memory_order_relaxed); }
  /// An exception out of an I/O handler, caught by its thread's loop.
  void handler_exception() { handler_exceptions_.fetch_add(1, std::memory_order_relaxed); }
  /// A CORS preflight refused with 403 for the same reason.
  void preflight_refused() { preflight_refused_.fetch_add(1, std::memory_order_relaxed); }
  /// An error reply with this code (protocol::to_string of the code).
  void error(std::string_view code);
  /// The histogram slot of a model name, -1 for a name not among them.
  static int model_index(std::string_view model);
  /// One pose computed by the model of slot @p model (model_index()) in
  /// @p seconds; slot -1 is ignored. One relaxed increment per bucket touched.
  void pose_time(int model, double seconds);

  std::int64_t sessions() const { return sessions_.load(std::memory_order_relaxed); }
  std::uint64_t frames_sent() const { return frames_.load(std::memory_order_relaxed); }
  std::uint64_t grabs_stale() const { return stale_.load(std::memory_order_relaxed); }
  std::uint64_t errors(std::string_view code) const;

  /// The Prometheus text format (version 0.0.4) of everything above.
  std::string prometheus() const;

 private:
  struct Histogram {
    /// Counts per bucket, not cumulative (prometheus() sums them, so that the
    /// +Inf bucket always equals the count): one increment a pose. The last is +Inf.
    std::array<std::atomic<std::uint64_t>, kPoseBuckets.size() + 1> buckets{};
    std::atomic<std::uint64_t> sum_ns{0};
  };

  std::atomic<std::int64_t> sessions_{0};
  std::atomic<std::uint64_t> opened_{0}, refused_{0}, frames_{0}, frame_bytes_{0}, text_bytes_{0},
      grabs_{0}, stale_{0}, unchanged_{0}, http_{0}, ws_origin_refused_{0}, preflight_refused_{0},
      host_refused_{0}, handler_exceptions_{0}, http_refused_{0};
  std::array<Histogram, kModels> pose_{};
  mutable std::mutex errors_mutex_;
  std::map<std::string, std::uint64_t, std::less<>> errors_;
};

}  // namespace pageturn::server
