#include "server/metrics.hpp"

#include <cmath>
#include <cstdio>

#include "models/core/model.hpp"
#include "models/registry.hpp"
#include "protocol/messages.hpp"

namespace pageturn::server {

namespace {

void header(std::string& out, const char* name, const char* type, const char* help) {
  out += "# HELP ";
  out += name;
  out += ' ';
  out += help;
  out += "\n# TYPE ";
  out += name;
  out += ' ';
  out += type;
  out += '\n';
}

void sample(std::string& out, const char* name, std::uint64_t value) {
  out += name;
  out += ' ';
  out += std::to_string(value);
  out += '\n';
}

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

}  // namespace

Metrics::Metrics() {
  // Every known code is listed from the start, so that a dashboard sees zeros
  // rather than missing series.
  for (auto code : protocol::all_error_codes())
    errors_.emplace(std::string(protocol::to_string(code)), 0);
}

void Metrics::error(std::string_view code) {
  const std::lock_guard lock(errors_mutex_);
  auto it = errors_.find(code);
  if (it == errors_.end()) it = errors_.emplace(std::string(code), 0).first;
  ++it->second;
}

std::uint64_t Metrics::errors(std::string_view code) const {
  const std::lock_guard lock(errors_mutex_);
  const auto it = errors_.find(code);
  return it == errors_.end() ? 0 : it->second;
}

int Metrics::model_index(std::string_view model) {
  const auto names = model_names();
  for (std::size_t m = 0; m < names.size() && m < kModels; ++m)
    if (names[m] == model) return static_cast<int>(m);
  return -1;
}

void Metrics::pose_time(int model, double seconds) {
  if (model < 0 || model >= static_cast<int>(kModels)) return;
  Histogram& h = pose_[static_cast<std::size_t>(model)];
  std::size_t b = 0;  // the first bucket whose bound holds the time; the last is +Inf
  while (b < kPoseBuckets.size() && !(seconds <= kPoseBuckets[b])) ++b;
  h.buckets[b].fetch_add(1, std::memory_order_relaxed);
  if (std::isfinite(seconds) && seconds > 0)
    h.sum_ns.fetch_add(static_cast<std::uint64_t>(seconds * 1e9), std::memory_order_relaxed);
}

std::string Metrics::prometheus() const {
  std::string out;
  out.reserve(8192);
  header(out, "pageturn_sessions", "gauge", "Open WebSocket sessions.");
  out += "pageturn_sessions " + std::to_string(sessions()) + '\n';
  header(out, "pageturn_sessions_opened_total", "counter", "WebSocket sessions accepted.");
  sample(out, "pageturn_sessions_opened_total", opened_.load());
  header(out, "pageturn_sessions_refused_total", "counter",
         "WebSocket sessions refused with overloaded (session cap).");
  sample(out, "pageturn_sessions_refused_total", refused_.load());
  header(out, "pageturn_frames_sent_total", "counter", "Binary geometry frames sent.");
  sample(out, "pageturn_frames_sent_total", frames_.load());
  header(out, "pageturn_bytes_sent_total", "counter", "Bytes of WebSocket messages sent.");
  out +=
      "pageturn_bytes_sent_total{kind=\"geometry\"} " + std::to_string(frame_bytes_.load()) + '\n';
  out += "pageturn_bytes_sent_total{kind=\"control\"} " + std::to_string(text_bytes_.load()) + '\n';
  header(out, "pageturn_grabs_total", "counter", "Grab messages received.");
  sample(out, "pageturn_grabs_total", grabs_.load());
  header(out, "pageturn_grabs_stale_total", "counter",
         "Grabs dropped because a newer grab of the same session arrived first.");
  sample(out, "pageturn_grabs_stale_total", stale_.load());
  header(out, "pageturn_frames_unchanged_total", "counter",
         "Grabs not answered because the pose equals the last frame sent.");
  sample(out, "pageturn_frames_unchanged_total", unchanged_.load());
  header(out, "pageturn_http_requests_total", "counter", "HTTP requests answered.");
  sample(out, "pageturn_http_requests_total", http_.load());
  header(out, "pageturn_origin_refused_total", "counter",
         "Browser requests refused with 403 because --allow-origin does not allow their Origin.");
  out += "pageturn_origin_refused_total{kind=\"websocket\"} " +
         std::to_string(ws_origin_refused_.load()) + '\n';
  out += "pageturn_origin_refused_total{kind=\"preflight\"} " +
         std::to_string(preflight_refused_.load()) + '\n';
  header(out, "pageturn_host_refused_total", "counter",
         "Requests refused with 421: bound to loopback, and their Host is not a loopback name.");
  sample(out, "pageturn_host_refused_total", host_refused_.load());
  header(out, "pageturn_http_refused_total", "counter",
         "Connections closed at accept because --max-http-connections were open.");
  sample(out, "pageturn_http_refused_total", http_refused_.load());
  header(out, "pageturn_handler_exceptions_total", "counter",
         "Exceptions out of I/O handlers: each dropped its session, the server went on.");
  sample(out, "pageturn_handler_exceptions_total", handler_exceptions_.load());
  header(out, "pageturn_errors_total", "counter", "Error replies sent, by code.");
  {
    const std::lock_guard lock(errors_mutex_);
    for (const auto& [code, n] : errors_)
      out += "pageturn_errors_total{code=\"" + code + "\"} " + std::to_string(n) + '\n';
  }
  header(out, "pageturn_pose_seconds", "histogram", "Time to compute one pose, by model.");
  const auto names = model_names();
  for (std::size_t m = 0; m < names.size() && m < kModels; ++m) {
    const Histogram& h = pose_[m];
    const std::string label = "model=\"" + std::string(names[m]) + "\"";
    std::uint64_t count = 0;  // cumulative, as Prometheus wants it
    for (std::size_t b = 0; b < kPoseBuckets.size(); ++b) {
      count += h.buckets[b].load(std::memory_order_relaxed);
      out += "pageturn_pose_seconds_bucket{" + label + ",le=\"" + number(kPoseBuckets[b]) + "\"} " +
             std::to_string(count) + '\n';
    }
    count += h.buckets[kPoseBuckets.size()].load(std::memory_order_relaxed);
    out +=
        "pageturn_pose_seconds_bucket{" + label + ",le=\"+Inf\"} " + std::to_string(count) + '\n';
    out += "pageturn_pose_seconds_sum{" + label + "} " + number(h.sum_ns.load() * 1e-9) + '\n';
    out += "pageturn_pose_seconds_count{" + label + "} " + std::to_string(count) + '\n';
  }
  return out;
}

}  // namespace pageturn::server
