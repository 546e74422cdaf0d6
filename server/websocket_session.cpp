#include "server/websocket_session.hpp"

#include <time.h>
#include <algorithm>

#include <chrono>
#include <exception>
#include <type_traits>
#include <utility>
#include <variant>

#include <spdlog/spdlog.h>

#include "models/core/error.hpp"
#include "protocol/frame.hpp"

namespace pageturn::server {

using protocol::ErrorCode;

websocket_session::websocket_session(socket_type&& socket, std::shared_ptr<SharedState> state)
    : ws_(std::move(socket)),
      state_(std::move(state)),
      job_(std::make_unique<Job>()),
      idle_timer_(ws_.get_executor()),
      hello_timer_(ws_.get_executor()),
      write_timer_(ws_.get_executor()) {
  beast::error_code ec;
  ws_.next_layer().set_option(tcp::no_delay(true), ec);
}

websocket_session::~websocket_session() {
  if (joined_) state_->leave(this);
}

// By value, as Beast hands the upgrade request over: the session owns it until
// the handshake that reads it completes.
// NOLINTNEXTLINE(performance-unnecessary-value-param)
void websocket_session::run(http::request<http::string_body> request) {
  // Beast's handshake timeouts (opening and closing), but not its idle timeout:
  // arm_idle_check() keeps that.
  auto timeouts = websocket::stream_base::timeout::suggested(beast::role_type::server);
  timeouts.idle_timeout = websocket::stream_base::none();
  timeouts.keep_alive_pings = false;
  ws_.set_option(timeouts);
  ws_.control_callback([this](websocket::frame_type, beast::string_view) { ++control_frames_; });
  websocket::permessage_deflate no_deflate;  // geometry is not compressible enough to pay for it
  no_deflate.server_enable = false;
  no_deflate.client_enable = false;
  ws_.set_option(no_deflate);
  ws_.set_option(websocket::stream_base::decorator([](websocket::response_type& res) {
    res.set(http::field::server, "pageturn");
    res.set("X-Content-Type-Options", "nosniff");
  }));
  ws_.read_message_max(kReadMessageMax);
  ws_.auto_fragment(false);  // one geometry frame = one WebSocket frame
  ws_.async_accept(request,
                   beast::bind_front_handler(&websocket_session::on_accept, shared_from_this()));
}

void websocket_session::shutdown() {
  net::post(ws_.get_executor(), [self = shared_from_this()] {
    if (!self->accepted_) {
      beast::error_code ec;
      self->ws_.next_layer().close(ec);
      return;
    }
    // Drop what is queued: the server is going away.
    self->texts_.clear();
    self->ready_frame_.clear();
    self->pending_.reset();
    self->close(websocket::close_code::going_away);
  });
}

void websocket_session::on_accept(beast::error_code ec) {
  if (ec) return fail(ec, "websocket accept");
  accepted_ = true;
  if (!state_->join(shared_from_this())) {
    state_->metrics().session_refused();
    refuse(protocol::make_error(ErrorCode::overloaded,
                                "the server is at its session limit (" +
                                    std::to_string(state_->config().max_sessions) +
                                    "); try again later"));
    close(websocket::close_code::try_again_later);
    do_read();  // to see the peer's close reply
    return;
  }
  joined_ = true;
  activity_at_check_ = reads_;
  arm_idle_check();
  arm_hello_deadline();
  do_read();
}

void websocket_session::arm_idle_check() {
  const auto half = std::chrono::duration<double>(0.5 * state_->config().idle_timeout_seconds);
  idle_timer_.expires_after(std::chrono::duration_cast<std::chrono::steady_clock::duration>(half));
  // A weak reference: the timer does not keep a finished session alive.
  idle_timer_.async_wait([weak = weak_from_this()](beast::error_code ec) {
    if (auto self = weak.lock()) self->on_idle_check(ec);
  });
}

void websocket_session::on_idle_check(beast::error_code ec) {
  if (ec || close_sent_) return;
  // Messages only: a peer that answers pings but says nothing is idle.
  const std::uint64_t activity = reads_;
  if (activity != activity_at_check_) {
    activity_at_check_ = activity;
    pinged_ = false;
  } else if (!pinged_) {
    pinged_ = true;
    ping_due_ = true;
    do_write();
  } else {
    spdlog::debug("session {}: idle timeout, closed", static_cast<const void*>(this));
    beast::error_code ignored;
    ws_.next_layer().shutdown(tcp::socket::shutdown_both, ignored);
    ws_.next_layer().close(ignored);
    return;
  }
  arm_idle_check();
}

void websocket_session::arm_hello_deadline() {
  const auto limit = std::chrono::duration<double>(state_->config().hello_timeout_seconds);
  hello_timer_.expires_after(
      std::chrono::duration_cast<std::chrono::steady_clock::duration>(limit));
  hello_timer_.async_wait([weak = weak_from_this()](beast::error_code ec) {
    auto self = weak.lock();
    if (ec || !self || self->settings_ || self->close_) return;
    spdlog::debug("session {}: no hello in time, closed", static_cast<const void*>(self.get()));
    self->refuse(protocol::make_error(ErrorCode::not_ready, "no hello within the time allowed"));
    self->close(websocket::close_code::policy_error);
  });
}

void websocket_session::do_read() {
  ws_.async_read(buffer_,
                 beast::bind_front_handler(&websocket_session::on_read, shared_from_this()));
}

void websocket_session::on_read(beast::error_code ec, std::size_t) {
  if (ec) return fail(ec, "websocket read");
  ++reads_;
  if (close_) {  // closing: ignore everything but the peer's close
    buffer_.consume(buffer_.size());
    return do_read();
  }
  if (!ws_.got_text()) {
    refuse(protocol::make_error(ErrorCode::binary_not_expected,
                                "binary messages are not part of the protocol; send JSON text"),
           true);
  } else {
    const auto data = buffer_.data();
    handle_text(std::string_view(static_cast<const char*>(data.data()), data.size()));
  }
  buffer_.consume(buffer_.size());
  if (buffer_.capacity() > 2 * protocol::kMaxControlMessageBytes) buffer_.shrink_to_fit();
  do_read();
  // A read that can complete at once (the next message is already here) has
  // queued its handler by now, ahead of this check.
  if (pending_ && job_ && !idle_check_posted_) post_idle_check();
}

void websocket_session::post_idle_check() {
  idle_check_posted_ = true;
  net::post(ws_.get_executor(),
            [self = shared_from_this(), reads = reads_] { self->compute_when_idle(reads); });
}

void websocket_session::compute_when_idle(std::uint64_t reads) {
  idle_check_posted_ = false;
  if (reads == reads_ || coalesced_ >= kMaxCoalesced) return maybe_compute();
  // More grabs were read meanwhile: one check again, after those queued now.
  if (pending_ && job_) post_idle_check();
}

void websocket_session::handle_text(std::string_view text) {
  auto message = protocol::parse_client_message(text);
  // Refusals in a row (PROTOCOL.md §8): a message answered without one ends
  // the run, any refused one (malformed, before hello, not_cached, …) adds to it.
  const int refusals_before = errors_in_a_row_;
  std::visit(
      [&](auto& m) {
        using T = std::decay_t<decltype(m)>;
        if constexpr (std::is_same_v<T, protocol::ProtocolError>) {
          refuse(m, m.code == ErrorCode::too_large);
          return;
        } else {
          if constexpr (std::is_same_v<T, protocol::Hello>) {
            handle_settings(m);
          } else if constexpr (std::is_same_v<T, protocol::ModelSwitch>) {
            if (!settings_)
              return refuse(
                  protocol::make_error(ErrorCode::not_ready, "send hello before switching models"));
            handle_settings(m.apply(*settings_));
          } else if constexpr (std::is_same_v<T, protocol::Grab>) {
            handle_grab(m);
          } else if constexpr (std::is_same_v<T, protocol::Release>) {
            if (!settings_)
              return refuse(protocol::make_error(ErrorCode::not_ready, "send hello first", m.seq));
            // Nothing to forget: the live models hold no per-drag state.
          }
        }
      },
      message);
  if (errors_in_a_row_ == refusals_before) errors_in_a_row_ = 0;
}

bool websocket_session::take_settings_token() {
  const auto now = std::chrono::steady_clock::now();
  settings_tokens_ = std::min(
      static_cast<double>(kSettingsBurst),
      settings_tokens_ +
          kSettingsPerSecond * std::chrono::duration<double>(now - settings_tokens_at_).count());
  settings_tokens_at_ = now;
  if (settings_tokens_ < 1) return false;
  settings_tokens_ -= 1;
  return true;
}

void websocket_session::handle_settings(const protocol::Hello& requested, bool from_client) {
  if (from_client && !take_settings_token())
    return refuse(protocol::make_error(ErrorCode::too_fast,
                                       "hellos and model switches faster than " +
                                           std::to_string(static_cast<int>(kSettingsPerSecond)) +
                                           " a second; the settings in force stay"));
  const ServerConfig& config = state_->config();
  protocol::Hello settings = requested;
  settings.grid.nx = std::min(settings.grid.nx, config.max_grid);
  settings.grid.ny = std::min(settings.grid.ny, config.max_grid);

  ModelOptions options;
  options.sheet = settings.page;
  options.grid = settings.grid;
  options.paper = settings.paper;
  auto opened =
      open_pose_source(settings.model, options, config.cache_dir, config.inline_max_vertices);
  std::optional<TablePreparer::Status> preparing;
  if (opened.error && opened.error->code == ErrorCode::not_cached && state_->preparer()) {
    // No table for these settings: one is computed on demand, and a live
    // stand-in serves meanwhile (server/on_demand.hpp).
    try {
      const std::uint64_t generation = generation_ + 1;  // these settings' once applied
      auto status = state_->preparer()->request(
          settings.model, options, this,
          [weak = weak_from_this(), generation](const TablePreparer::Status& s) {
            if (auto self = weak.lock()) {
              auto executor = self->ws_.get_executor();
              net::post(executor,
                        [self = std::move(self), generation, s] { self->on_table(generation, s); });
            }
          });
      if (status.state == TablePreparer::Status::State::failed)
        return refuse(protocol::make_error(
            ErrorCode::model_failed,
            "the turn-cache table for these settings could not be computed: " + status.message));
      opened = open_pose_source(kStandIn, options, config.cache_dir, config.inline_max_vertices);
      preparing = status;
    } catch (const PreparerFull& e) {
      return refuse(protocol::make_error(ErrorCode::not_cached, e.what()));
    } catch (const InvalidInput& e) {
      return refuse(protocol::make_error(ErrorCode::out_of_range, e.what()));
    }
  }
  if (opened.error) return refuse(*opened.error);  // the previous settings stay in force

  settings_ = settings;
  source_ = std::move(opened.source);
  model_index_ = Metrics::model_index(source_->model());
  ++generation_;
  pending_.reset();
  pose_mean_ = 0;
  last_frame_.clear();
  ready_frame_.clear();

  protocol::Ready ready;
  ready.model = settings.model;
  ready.page = settings.page;
  ready.grid = settings.grid;
  if (settings.grid.nx != requested.grid.nx || settings.grid.ny != requested.grid.ny)
    ready.requested_grid = requested.grid;
  ready.paper = settings.paper;
  ready.encoding = settings.encoding;
  ready.source = source_->source();
  ready.scaled_from = source_->scaled_from();
  ready.models = state_->models();
  ready.limits.max_grid = Grid{config.max_grid, config.max_grid};
  ready.limits.max_message_bytes = protocol::kMaxControlMessageBytes;
  ready.limits.max_sessions = config.max_sessions;
  if (preparing) {
    ready.stand_in = std::string(kStandIn);
    ready.preparing = std::pair{preparing->done, preparing->total};
  }
  send_text(protocol::to_json(ready));
}

void websocket_session::on_table(std::uint64_t generation, const TablePreparer::Status& status) {
  if (generation != generation_ || close_ || !settings_) return;  // settings changed since
  using State = TablePreparer::Status::State;
  switch (status.state) {
    case State::queued:
    case State::running:
      send_text(protocol::to_json(protocol::Progress{settings_->model, status.done, status.total}));
      break;
    case State::ready:
      // The store serves the table now: the same settings again, from it.
      handle_settings(*settings_, false);
      break;
    case State::failed:
      refuse(protocol::make_error(
          ErrorCode::model_failed,
          "the turn-cache table for these settings could not be computed (the stand-in " +
              std::string(kStandIn) + " goes on): " + status.message));
      break;
  }
}

void websocket_session::handle_grab(const protocol::Grab& grab) {
  if (!settings_)
    return refuse(protocol::make_error(ErrorCode::not_ready, "send hello before grab", grab.seq));
  state_->metrics().grab_received();
  if (pending_) {  // latest wins
    state_->metrics().grab_stale();
    ++coalesced_;
  }
  pending_ = grab;  // computed by compute_when_idle once no newer grab is waiting
}

void websocket_session::compute(Job& job) {
  // The pose is scratch: only its encoded frame outlives this call. One per
  // thread (I/O or worker) instead of one per session keeps the vertices of a
  // thousand sessions' poses from cycling through the caches.
  thread_local Pose pose;
  const auto t0 = std::chrono::steady_clock::now();
  job.error.reset();
  try {
    job.source->pose(job.grab.pointer(), pose);
  } catch (const InvalidInput& e) {
    job.error = protocol::make_error(ErrorCode::model_failed, e.what(), job.grab.seq);
  } catch (const std::exception& e) {
    job.error = protocol::make_error(ErrorCode::internal, e.what(), job.grab.seq);
  }
  job.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!job.error) {
    try {
      if (auto err = protocol::encode_frame(pose, job.grab.seq, job.encoding, job.frame)) {
        job.error = std::move(*err);
        job.error->seq = job.grab.seq;
      }
    } catch (const std::exception& e) {  // bad_alloc on a worker thread: this grab only
      job.frame.clear();
      job.error = protocol::make_error(ErrorCode::internal, e.what(), job.grab.seq);
    }
  }
}

void websocket_session::maybe_compute() {
  if (!job_ || !pending_ || !ready_frame_.empty() || close_) return;
  std::unique_ptr<Job> job = std::move(job_);
  job->source = source_;
  job->generation = generation_;
  job->grab = *pending_;
  job->encoding = settings_->encoding;
  pending_.reset();
  coalesced_ = 0;
  if (!job->source->expensive() && pose_mean_ <= kInlinePoseSeconds) {
    compute(*job);
    return on_computed(std::move(job));
  }
  net::post(state_->workers(), [self = shared_from_this(), job = std::move(job)]() mutable {
    compute(*job);
    auto executor = self->ws_.get_executor();
    net::post(executor, [self = std::move(self), job = std::move(job)]() mutable {
      self->on_computed(std::move(job));
    });
  });
}

void websocket_session::on_computed(std::unique_ptr<Job> job) {
  state_->metrics().pose_time(model_index_, job->seconds);
  // A pose preempted on a busy machine looks slow without being slow: one sample
  // moves the mean by at most 0.2 * kMaxPoseSample, below the inline threshold.
  const double sample = std::min(job->seconds, kMaxPoseSample);
  pose_mean_ = pose_mean_ == 0 ? sample : 0.8 * pose_mean_ + 0.2 * sample;
  const bool current = job->generation == generation_ && !close_;
  if (current) {
    if (job->error) {
      refuse(*job->error);
    } else if (protocol::same_geometry(job->frame, last_frame_)) {
      state_->metrics().frame_unchanged();
    } else {
      last_frame_.assign(job->frame.begin(), job->frame.end());
      std::swap(ready_frame_, job->frame);
      do_write();
    }
  }
  job->source.reset();
  job_ = std::move(job);
  maybe_compute();
}

void websocket_session::refuse(const protocol::ProtocolError& error, bool strike) {
  const auto code = protocol::to_string(error.code);
  state_->metrics().error(code);
  spdlog::debug("session {}: refused ({}): {}", static_cast<const void*>(this), code,
                error.message);
  if (close_) return;
  send_text(protocol::to_json(error));
  if (strike) ++strikes_;
  if (++errors_in_a_row_ > kMaxErrorsInARow || strikes_ >= kMaxStrikes) {
    spdlog::debug("session {}: closed as abusive", static_cast<const void*>(this));
    close(websocket::close_code::policy_error);
  }
}

void websocket_session::send_text(std::string text) {
  if (close_) return;
  if (texts_.size() >= kMaxQueuedTexts) {
    // The peer sends but does not read its answers: do not queue without bound.
    spdlog::debug("session {}: closed, control queue full", static_cast<const void*>(this));
    texts_.clear();
    return close(websocket::close_code::policy_error);
  }
  texts_.push_back(std::move(text));
  do_write();
}

void websocket_session::close(websocket::close_code code) {
  if (close_) return;
  close_ = code;
  pending_.reset();
  ready_frame_.clear();
  do_write();  // sends what is queued, then the close
}

void websocket_session::arm_write_deadline() {
  const std::uint64_t serial = ++writes_started_;
  const auto limit = std::chrono::duration<double>(state_->config().write_timeout_seconds);
  write_timer_.expires_after(
      std::chrono::duration_cast<std::chrono::steady_clock::duration>(limit));
  write_timer_.async_wait([weak = weak_from_this(), serial](beast::error_code ec) {
    auto self = weak.lock();
    if (ec || !self || !self->writing_ || self->writes_started_ != serial) return;
    // The peer has not taken this write for the whole deadline: it does not read.
    spdlog::debug("session {}: write deadline passed, closed",
                  static_cast<const void*>(self.get()));
    self->state_->metrics().error("write_timeout");
    beast::error_code ignored;
    self->ws_.next_layer().shutdown(tcp::socket::shutdown_both, ignored);
    self->ws_.next_layer().close(ignored);
  });
}

void websocket_session::do_write() {
  if (writing_ || close_sent_ || !accepted_) return;
  do_write_next();
  if (writing_) arm_write_deadline();
}

void websocket_session::do_write_next() {
  if (ping_due_ && !close_) {
    ping_due_ = false;
    writing_ = true;
    return ws_.async_ping({}, [self = shared_from_this()](beast::error_code ec) {
      self->writing_ = false;
      if (ec) return fail(ec, "websocket ping");
      self->do_write();
    });
  }
  if (!texts_.empty()) {
    writing_text_ = std::move(texts_.front());
    texts_.pop_front();
    writing_ = true;
    ws_.text(true);
    return ws_.async_write(
        net::buffer(writing_text_),
        beast::bind_front_handler(&websocket_session::on_write, shared_from_this(), false));
  }
  if (!ready_frame_.empty()) {
    std::swap(writing_frame_, ready_frame_);
    ready_frame_.clear();
    writing_ = true;
    ws_.binary(true);
    ws_.async_write(
        net::buffer(writing_frame_),
        beast::bind_front_handler(&websocket_session::on_write, shared_from_this(), true));
    return maybe_compute();  // the waiting slot is free again
  }
  if (close_) {
    close_sent_ = true;
    writing_ = true;
    idle_timer_.cancel();
    hello_timer_.cancel();
    write_timer_.cancel();
    ws_.async_close(*close_, [self = shared_from_this()](beast::error_code ec) {
      self->writing_ = false;
      if (ec) fail(ec, "websocket close");
    });
  }
}

void websocket_session::on_write(bool binary, beast::error_code ec, std::size_t bytes) {
  writing_ = false;
  if (ec) return fail(ec, "websocket write");
  if (binary) {
    state_->metrics().frame_sent(bytes);
  } else {
    state_->metrics().text_sent(bytes);
    writing_text_.clear();
  }
  do_write();
}

}  // namespace pageturn::server
