#pragma once
/// @file Where a session's poses come from: the seam between the live geometric
/// models and the turn cache of the physical models (docs/architecture.md, "Turn
/// cache").
/// One instance per session; not thread-safe, the session runs at most one pose
/// at a time.

#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "models/core/model.hpp"
#include "models/core/pose.hpp"
#include "protocol/messages.hpp"

namespace pageturn::server {

class PoseSource {
 public:
  virtual ~PoseSource() = default;
  virtual protocol::Source source() const = 0;
  virtual std::string_view model() const = 0;
  /// True when a pose may take long enough that it belongs on the worker pool,
  /// not on the session's I/O strand.
  virtual bool expensive() const = 0;
  /// Poses the sheet for @p pointer into @p out (buffers reused).
  /// @throws InvalidInput when the source refuses the pointer.
  virtual void pose(const Pointer& pointer, Pose& out) = 0;
  /// Set when a similar page's table serves the session's, scaled.
  virtual std::optional<protocol::ScaledFrom> scaled_from() const { return std::nullopt; }
};

/// A live geometric model (peel2d, peel3d, cylinder, cone), one instance per session.
class LivePoseSource final : public PoseSource {
 public:
  /// @throws InvalidInput for an unknown model or invalid options.
  LivePoseSource(std::string_view model, const ModelOptions& options, bool expensive);
  protocol::Source source() const override { return protocol::Source::live; }
  std::string_view model() const override { return model_->name(); }
  bool expensive() const override { return expensive_; }
  void pose(const Pointer& pointer, Pose& out) override { model_->pose(pointer, out); }

 private:
  std::unique_ptr<PageModel> model_;
  bool expensive_;
};

/// A physical model served from the turn cache (cache/store.hpp): the
/// directory's store is opened once per process and shared by every session;
/// open() answers not_cached, with the precompute command, for a missing key.
class CachePoseSource final : public PoseSource {
 public:
  struct Opened {
    std::unique_ptr<CachePoseSource> source;
    std::optional<protocol::ProtocolError> error;
  };
  /// Opens the cache file for (model, options) under @p cache_dir.
  static Opened open(const std::filesystem::path& cache_dir, std::string_view model,
                     const ModelOptions& options);

  protocol::Source source() const override { return protocol::Source::cache; }
  std::string_view model() const override { return model_; }
  bool expensive() const override { return false; }
  void pose(const Pointer& pointer, Pose& out) override { cached_->pose(pointer, out); }
  std::optional<protocol::ScaledFrom> scaled_from() const override;

 private:
  CachePoseSource(std::string model, std::unique_ptr<PageModel> cached)
      : model_(std::move(model)), cached_(std::move(cached)) {}
  std::string model_;
  std::unique_ptr<PageModel> cached_;  ///< a CachedModel over the shared mapped table
};

/// The source for a session's settings: live for the geometric models, the
/// cache otherwise; an error (unknown_model, not_cached, out_of_range) when
/// neither can serve them.
struct OpenedSource {
  std::shared_ptr<PoseSource> source;
  std::optional<protocol::ProtocolError> error;
};
OpenedSource open_pose_source(std::string_view model, const ModelOptions& options,
                              const std::filesystem::path& cache_dir,
                              std::size_t inline_max_vertices);

/// Names of the models this server can serve now (the "models" of ready): the
/// live ones and those with a table; with @p on_demand (tables computed on
/// demand into @p cache_dir), every model.
std::vector<std::string> served_models(const std::filesystem::path& cache_dir,
                                       bool on_demand = false);

class CacheStore;
/// The process-wide turn-cache store of @p cache_dir (null without one), opened
/// at the first call -- SharedState's served_models() at start-up -- which logs
/// every file served or refused.
std::shared_ptr<const CacheStore> cache_store(const std::filesystem::path& cache_dir);

}  // namespace pageturn::server
