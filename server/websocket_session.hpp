#pragma once
/// @file One WebSocket reader (Beast's chat-multi `websocket_session`): hello ->
/// ready, grab -> one binary geometry frame, model switch, release. Everything
/// runs on the connection's strand; poses of expensive grids run on the worker
/// pool and come back to the strand. One writer: control messages first, then the
/// geometry frame.
///
/// Latest wins (docs/architecture.md, "Latest wins"): the session holds at most one
/// grab not yet computed (a newer grab replaces it: counted as stale), computes one
/// pose at a time, and holds at most one encoded frame waiting besides the one
/// being written. A slow reader skips frames; nothing grows with the grab rate.

#include <chrono>
#include <cstdint>
#include <deque>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "models/core/pose.hpp"
#include "protocol/messages.hpp"
#include "server/beast.hpp"
#include "server/on_demand.hpp"
#include "server/pose_source.hpp"
#include "server/shared_state.hpp"

namespace pageturn::server {

class websocket_session : public std::enable_shared_from_this<websocket_session> {
 public:
  websocket_session(socket_type&& socket, std::shared_ptr<SharedState> state);
  ~websocket_session();

  /// Accepts the upgrade request.
  void run(http::request<http::string_body> request);
  /// Closes with going_away. Thread-safe (posted to the strand).
  void shutdown();

  /// Most control messages queued unsent before the peer counts as abusive.
  static constexpr std::size_t kMaxQueuedTexts = 16;
  /// Hard read limit: larger messages are closed by Beast with too_big (1009).
  /// Between the protocol's control cap and this, the message is answered with
  /// too_large and counted as a strike.
  static constexpr std::size_t kReadMessageMax = 4 * protocol::kMaxControlMessageBytes;
  /// Strikes (oversized or binary messages) before closing with policy_error.
  static constexpr int kMaxStrikes = 3;
  /// Refused messages in a row (without a valid one between) before closing with
  /// policy_error.
  static constexpr int kMaxErrorsInARow = 64;
  /// Grabs coalesced (replaced unread-through) before a pose is computed anyway,
  /// so that a peer sending without pause still gets frames.
  static constexpr int kMaxCoalesced = 32;
  /// Poses slower than this (running mean of their wall time, each sample capped
  /// at kMaxPoseSample) go to the worker pool even for small grids, so that one
  /// slow model does not hold the session's I/O thread.
  static constexpr double kInlinePoseSeconds = 50e-6;
  static constexpr double kMaxPoseSample = 2 * kInlinePoseSeconds;
  /// The live model served while a physical model's table is computed on
  /// demand: it takes the same reachable target as the physical models
  /// (models/core/pointer.hpp), so the held corner is where theirs will be.
  static constexpr std::string_view kStandIn = "peel3d";
  /// Hellos and model switches: each builds a model on the session's strand,
  /// so a session may make kSettingsBurst at once and kSettingsPerSecond a
  /// second after that (a reader changes model or window size now and then);
  /// beyond, too_fast.
  static constexpr int kSettingsBurst = 16;
  static constexpr double kSettingsPerSecond = 4;

 private:
  /// A pose job: handed to the worker pool and back, reused (no allocation once warm).
  struct Job {
    std::shared_ptr<PoseSource> source;
    std::uint64_t generation = 0;
    protocol::Grab grab;
    protocol::Encoding encoding = protocol::Encoding::q16;
    std::vector<std::uint8_t> frame;
    std::optional<protocol::ProtocolError> error;
    double seconds = 0;  ///< wall time of the pose
  };
  static void compute(Job& job);

  void on_accept(beast::error_code ec);
  void do_read();
  void on_read(beast::error_code ec, std::size_t bytes);
  void handle_text(std::string_view text);
  /// @p from_client: a hello or model message (rate-limited), not the
  /// session's own re-application when its table lands.
  void handle_settings(const protocol::Hello& settings, bool from_client = true);
  /// A token of the hello/model rate (kSettingsBurst, kSettingsPerSecond).
  bool take_settings_token();
  void handle_grab(const protocol::Grab& grab);
  /// A table this session waits for made progress, landed or failed (posted
  /// by the TablePreparer); @p generation: the settings it was asked for.
  void on_table(std::uint64_t generation, const TablePreparer::Status& status);
  void maybe_compute();
  /// Computes the pending grab unless another message was read since @p reads
  /// (then that message's own check decides): grabs already waiting in the
  /// socket are read and coalesced first, so a busy server computes only the
  /// newest one instead of working through a backlog.
  void compute_when_idle(std::uint64_t reads);
  /// Posts compute_when_idle() for the current read count; at most one is queued.
  void post_idle_check();
  void on_computed(std::unique_ptr<Job> job);
  void refuse(const protocol::ProtocolError& error, bool strike = false);
  void send_text(std::string text);
  void do_write();
  void do_write_next();
  /// The write just started must complete within config write_timeout_seconds,
  /// or the TCP connection is closed (a peer that never reads).
  void arm_write_deadline();
  void on_write(bool binary, beast::error_code ec, std::size_t bytes);
  void close(websocket::close_code code);
  /// The idle check (config idle_timeout_seconds): every half of it, a session
  /// whose peer sent nothing since the last check is pinged, and closed at the
  /// next check if still nothing came. Beast's own idle timeout does the same but
  /// re-arms its timer on every message read (a cancel and a new wait each time);
  /// this timer fires twice per timeout, whatever the message rate.
  void arm_idle_check();
  void on_idle_check(beast::error_code ec);
  /// A session that sends no hello within config hello_timeout_seconds of its
  /// upgrade is refused (not_ready) and closed (policy_error): it holds a slot
  /// of --max-sessions and serves no reader.
  void arm_hello_deadline();

  ws_stream ws_;
  beast::flat_buffer buffer_;
  std::shared_ptr<SharedState> state_;
  bool accepted_ = false;
  bool joined_ = false;

  std::optional<protocol::Hello> settings_;  ///< after a successful hello
  std::shared_ptr<PoseSource> source_;
  std::uint64_t generation_ = 0;           ///< bumped by every model switch
  std::optional<protocol::Grab> pending_;  ///< newest grab not yet computed
  std::unique_ptr<Job> job_;               ///< null while a pose is computing
  int strikes_ = 0;
  int errors_in_a_row_ = 0;
  std::uint64_t reads_ = 0;  ///< messages read so far
  int coalesced_ = 0;        ///< grabs replaced since the last pose started
  bool idle_check_posted_ = false;
  double pose_mean_ = 0;  ///< running mean of this session's pose time, seconds
  int model_index_ = -1;  ///< the model's slot in the metrics' histograms

  // The one writer.
  std::deque<std::string> texts_;
  std::string writing_text_;
  std::vector<std::uint8_t> ready_frame_;  ///< the one frame waiting (empty: none)
  std::vector<std::uint8_t> writing_frame_;
  std::vector<std::uint8_t> last_frame_;  ///< last frame queued, for "unchanged"
  bool writing_ = false;
  std::optional<websocket::close_code> close_;
  bool close_sent_ = false;

  net::basic_waitable_timer<std::chrono::steady_clock, net::wait_traits<std::chrono::steady_clock>,
                            executor_type>
      idle_timer_, hello_timer_, write_timer_;
  std::uint64_t writes_started_ = 0;
  double settings_tokens_ = kSettingsBurst;
  std::chrono::steady_clock::time_point settings_tokens_at_ = std::chrono::steady_clock::now();
  std::uint64_t control_frames_ = 0;  ///< pings, pongs and closes from the peer
  std::uint64_t activity_at_check_ = 0;
  bool pinged_ = false;    ///< a ping went out at the last check, unanswered so far
  bool ping_due_ = false;  ///< the writer sends a ping next
};

}  // namespace pageturn::server
