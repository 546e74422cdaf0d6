#include "server/pose_source.hpp"

#include <algorithm>
#include <utility>

#include <spdlog/spdlog.h>

#include "cache/store.hpp"
#include "models/core/error.hpp"
#include "models/registry.hpp"

namespace pageturn::server {

std::shared_ptr<const CacheStore> cache_store(const std::filesystem::path& cache_dir) {
  if (cache_dir.empty()) return nullptr;
  return CacheStore::shared(cache_dir, [](const std::string& line) {
    if (line.find("refusing") != std::string::npos)
      spdlog::error("{}", line);
    else
      spdlog::info("{}", line);
  });
}

LivePoseSource::LivePoseSource(std::string_view model, const ModelOptions& options, bool expensive)
    : model_(make_model(model, options)), expensive_(expensive) {}

CachePoseSource::Opened CachePoseSource::open(const std::filesystem::path& cache_dir,
                                              std::string_view model, const ModelOptions& options) {
  const auto store = cache_store(cache_dir);
  if (store) {
    if (auto cached = store->make_model(model, options))
      return {std::unique_ptr<CachePoseSource>(
                  new CachePoseSource(std::string(model), std::move(cached))),
              std::nullopt};
  }
  // The client hears what to do, not where the server keeps its files: the
  // command names the directory as DIR, and the log has it in full.
  std::string why = "model '" + std::string(model) + "' is served from the turn cache, and ";
  if (!store) {
    why += "this server has no --cache-dir";
  } else {
    std::string command = store->precompute_command(model, options);
    spdlog::info("not cached: {} (fill it with: {})", model, command);
    if (const auto at = command.find(cache_dir.string()); at != std::string::npos)
      command.replace(at, cache_dir.string().size(), "DIR");
    why += "this server has no table for these settings; an operator fills it with: " + command;
  }
  return {nullptr, protocol::make_error(protocol::ErrorCode::not_cached, why)};
}

std::optional<protocol::ScaledFrom> CachePoseSource::scaled_from() const {
  const auto* cached = dynamic_cast<const CachedModel*>(cached_.get());
  if (cached == nullptr || cached->scale() == 1) return std::nullopt;
  const cache::CacheKey& key = cached->table().key();
  return protocol::ScaledFrom{key.sheet, key.paper, cached->scale()};
}

OpenedSource open_pose_source(std::string_view model, const ModelOptions& options,
                              const std::filesystem::path& cache_dir,
                              std::size_t inline_max_vertices) {
  using protocol::ErrorCode;
  const ModelInfo* info = find_model(model);
  if (info == nullptr)
    return {nullptr, protocol::make_error(ErrorCode::unknown_model,
                                          "unknown model '" + std::string(model) + "'")};
  if (info->live()) {
    try {
      const bool expensive =
          static_cast<std::size_t>(options.grid.vertex_count()) > inline_max_vertices;
      return {std::make_shared<LivePoseSource>(model, options, expensive), std::nullopt};
    } catch (const InvalidInput& e) {
      return {nullptr, protocol::make_error(ErrorCode::out_of_range, e.what())};
    }
  }
  auto opened = CachePoseSource::open(cache_dir, model, options);
  if (opened.error) return {nullptr, std::move(opened.error)};
  return {std::move(opened.source), std::nullopt};
}

std::vector<std::string> served_models(const std::filesystem::path& cache_dir, bool on_demand) {
  std::vector<std::string> out;
  for (const ModelInfo& m : model_registry())
    if (m.live() || (on_demand && !cache_dir.empty())) out.emplace_back(m.name);
  if (const auto store = cache_store(cache_dir))
    for (const auto& name : store->models())
      if (std::find(out.begin(), out.end(), name) == out.end()) out.push_back(name);
  return out;
}

}  // namespace pageturn::server
