#include "server/pose_source.hpp"

#include <algorithm>
#include <utility>

#include "models/error.hpp"

namespace pageturn::server {

LivePoseSource::LivePoseSource(std::string_view model, const ModelOptions& options, bool expensive)
    : model_(make_model(model, options)), expensive_(expensive) {}

CachePoseSource::Opened CachePoseSource::open(const std::filesystem::path& cache_dir,
                                              std::string_view model, const ModelOptions&) {
  // The seam for the cache store: find and map the file for this key here.
  std::string why = "model '" + std::string(model) + "' is served from the turn cache, and ";
  why += cache_dir.empty() ? std::string("this server has no --cache-dir")
                           : "no cache file for these settings is in '" + cache_dir.string() + "'";
  return {nullptr, protocol::make_error(protocol::ErrorCode::not_cached, why)};
}

void CachePoseSource::pose(const Pointer&, Pose&) {
  fail_input("the turn cache for '" + model_ + "' is not available");
}

OpenedSource open_pose_source(std::string_view model, const ModelOptions& options,
                              const std::filesystem::path& cache_dir,
                              std::size_t inline_max_vertices) {
  using protocol::ErrorCode;
  const auto all = model_names();
  if (std::find(all.begin(), all.end(), model) == all.end())
    return {nullptr, protocol::make_error(ErrorCode::unknown_model,
                                          "unknown model '" + std::string(model) + "'")};
  const auto live = available_model_names();
  if (is_live_model(model) && std::find(live.begin(), live.end(), model) != live.end()) {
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

std::vector<std::string> served_models(const std::filesystem::path&) {
  std::vector<std::string> out;
  for (auto name : available_model_names())
    if (is_live_model(name)) out.emplace_back(name);
  return out;
}

}  // namespace pageturn::server
