#include "server/shared_state.hpp"

#include <utility>

#include "server/on_demand.hpp"
#include "server/pose_source.hpp"
#include "server/websocket_session.hpp"

namespace pageturn::server {

SharedState::SharedState(ServerConfig config, boost::asio::thread_pool& workers)
    : config_(std::move(config)),
      web_root_(config_.web_root),
      workers_(workers),
      models_(served_models(config_.cache_dir, config_.precompute_workers > 0)) {
  loopback_only_ = loopback_address(config_.address);
  if (config_.precompute_workers > 0 && !config_.cache_dir.empty())
    preparer_ = std::make_unique<TablePreparer>(config_.cache_dir, cache_store(config_.cache_dir),
                                                config_.precompute_workers);
}

SharedState::~SharedState() = default;

bool SharedState::join(const std::shared_ptr<websocket_session>& session) {
  const std::lock_guard lock(mutex_);
  if (stopping_ || sessions_.size() >= config_.max_sessions) return false;
  sessions_.emplace(session.get(), session);
  metrics_.session_opened();
  return true;
}

void SharedState::leave(const websocket_session* session) {
  const std::lock_guard lock(mutex_);
  if (sessions_.erase(session) != 0) metrics_.session_closed();
}

void SharedState::close_all() {
  std::vector<std::weak_ptr<websocket_session>> all;
  {
    const std::lock_guard lock(mutex_);
    stopping_ = true;
    all.reserve(sessions_.size());
    for (const auto& [_, weak] : sessions_) all.push_back(weak);
  }
  for (const auto& weak : all)
    if (auto session = weak.lock()) session->shutdown();
}

std::size_t SharedState::session_count() const {
  const std::lock_guard lock(mutex_);
  return sessions_.size();
}

}  // namespace pageturn::server
