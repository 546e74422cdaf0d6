#pragma once
/// @file The server's turn-cache store (docs/architecture.md, "Turn cache"): every
/// valid cache file of a directory, read into memory once at start-up and shared by
/// all sessions and threads (immutable after construction: no locks). A grab on a
/// cached model is answered by interpolating, bilinearly in the lattice's lens
/// coordinates (cache/format.hpp), the four lattice poses around the pointer's
/// target; the top corner is the bottom table mirrored (PageModel::pose does that).
/// A damaged, truncated, stale or foreign file is refused with a log line naming it
/// and never served; the rest is served as usual.

#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <shared_mutex>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "cache/format.hpp"
#include "models/core/lengths.hpp"
#include "models/core/model.hpp"
#include "models/core/pose_check.hpp"
#include "models/core/resample.hpp"
#include "models/registry.hpp"

namespace pageturn::server {

/// One validated cache file, read into memory at open.
class CacheTable {
 public:
  /// Maps and validates @p path; with @p expected, also refuses another key.
  /// @throws cache::CacheFileError (the reason) or InvalidInput (I/O).
  static std::shared_ptr<const CacheTable> open(const std::filesystem::path& path,
                                                const cache::CacheKey* expected = nullptr);
  ~CacheTable();
  CacheTable(const CacheTable&) = delete;
  CacheTable& operator=(const CacheTable&) = delete;

  const cache::CacheKey& key() const { return file_->key(); }
  const std::filesystem::path& path() const { return path_; }
  std::size_t bytes() const { return bytes_.size(); }
  /// The validated file (its lattice poses).
  const cache::CacheFile& file() const { return *file_; }

  /// The interpolated vertices (bottom-corner frame, grid order) for a target in
  /// the lens: bilinear in the lattice coordinates of @p planar, and the model's
  /// target interpolated the same way into @p target when given; with
  /// @p nearest, the lattice pose of the largest bilinear weight. Thread-safe.
  void interpolate(Vec2 planar, std::vector<Vec3>& out, Vec3* target = nullptr,
                   bool nearest = false) const;
  /// The lengths of @p constraints' edges and diagonals blended with the same
  /// weights as interpolate()'s vertices, into @p out (@p scratch: one pose's
  /// vertices). Thread-safe.
  void interpolate_lengths(Vec2 planar, const GridLengths& constraints, std::vector<Vec3>& scratch,
                           std::vector<double>& out) const;

 private:
  /// The lattice cell around a target: its four poses (a0 b0, a1 b0, a0 b1,
  /// a1 b1) and their bilinear weights.
  struct Cell {
    std::array<cache::CacheFile::PoseView, 4> pose;
    std::array<double, 4> weight;
  };
  Cell cell(Vec2 planar) const;
  CacheTable() = default;
  std::filesystem::path path_;
  std::vector<std::uint8_t> bytes_;  ///< the file, read at open (not mapped: SIGBUS)
  std::unique_ptr<cache::CacheFile> file_;
};

/// The bounds a frame served from a table of @p key keeps: its model's, judged
/// at the table's spacing (what the table resolves), as the model judged the
/// table's own poses.
PoseBounds served_bounds(const cache::CacheKey& key);

/// Relative tolerances within which a table serves a similar page: its
/// aspect ratio H/W equal to rounding; its gravity number γ = q·W³/D and its
/// membrane ratio E·t·W²/D (stretching against bending) within
/// kSimilarNumbers. The membrane ratio is in the key because the physical
/// models are not in paper's inextensible limit: four times it moves a
/// spring-dihedral pose by up to 6% of W (bench/similarity).
inline constexpr double kSimilarAspect = 1e-9, kSimilarNumbers = 1e-3;

/// The membrane ratio E·t·W²/D = 12(1 − ν²)(W/t)² of a page.
double membrane_ratio(const Sheet& sheet, const PaperStock& stock);

/// The gravity number γ = q·W³/D of a page: its weight per area q = grammage·g
/// against its bending stiffness D, at its width W (issue "Physics for every
/// book"; docs/decisions/similar-pages-share-a-table.md).
double gravity_number(const Sheet& sheet, const PaperStock& stock);

/// When the table of @p key serves @p options' page up to scale (the same
/// model settings but page and paper; H/W, γ, the membrane ratio, ν and K
/// equal within the tolerances above; the static solver): options' width over
/// the table's. Else 0.
double similar_scale(const cache::CacheKey& key, std::string_view model,
                     const ModelOptions& options);

/// A PageModel answering from a table: the same target (target_for), mirroring
/// and progress as the live model, with the vertices interpolated. One per
/// session (cheap: it holds only the shared table).
class CachedModel final : public PageModel {
 public:
  /// Serves @p table at @p grid (the table's own grid when {0, 0} or equal; any
  /// other grid is the table's surface resampled in material coordinates by the
  /// C¹ cubic of models/core/resample.hpp: the physical model's resolution is the
  /// table's).
  explicit CachedModel(const std::shared_ptr<const CacheTable>& table, Grid grid = {0, 0});
  /// Serves @p table for a similar page (similar_scale()): @p served's sheet
  /// and paper, the table's pose for the pointer shrunk by @p scale, grown by
  /// @p scale.
  CachedModel(std::shared_ptr<const CacheTable> table, const ModelOptions& served, double scale);
  /// The served page's width over the table's (1: the table's own page).
  double scale() const { return scale_; }
  std::string_view name() const override { return table_->key().model; }
  PoseKind kind() const override { return PoseKind::grid; }
  std::string solver() const override { return table_->key().solver; }
  double tolerance() const override { return table_->key().tolerance; }
  const CacheTable& table() const { return *table_; }
  /// How a blend that breaks the strain bound is mended before the nearest
  /// lattice pose stands in for it: given back its lattice poses' lengths
  /// (models/core/lengths.hpp; the default), or not at all.
  enum class Mend { lengths, none };
  void set_mend(Mend mend) { mend_ = mend; }
  /// Frames whose blend was given back its lengths and then kept the bound;
  /// served as the nearest lattice pose (the blend broke the strain bound even
  /// so); and resampled linearly (the cubic did), since construction.
  long mended_frames() const { return mended_frames_; }
  long nearest_frames() const { return nearest_frames_; }
  long linear_frames() const { return linear_frames_; }

 protected:
  void pose_bottom(const Target& target, Pose& out) override;

 private:
  /// The table's pose for a target in the table's own page.
  void pose_table(const Target& target, Pose& out);

  std::shared_ptr<const CacheTable> table_;
  double scale_ = 1;
  /// What every served frame keeps (models/core/pose_check.hpp: the table's
  /// model's strain bounds at the table's spacing).
  PoseBounds bounds_;
  double stretch_limit_;  ///< of a resampled frame: bounds_ at this grid
  Mend mend_ = Mend::lengths;
  long mended_frames_ = 0, nearest_frames_ = 0, linear_frames_ = 0;
  std::vector<Vec3> scratch_;  // the table's grid, before resampling
  /// Onto another grid (its taps made once per session, not per pose: a
  /// division per vertex of every pose would cost about a sixth of the
  /// server's CPU under load).
  GridResampler resampler_;
  GridResampler linear_;     ///< the fallback where the cubic overshoots
  GridLengths constraints_;  ///< the table's grid's
  std::vector<double> lengths_;
  std::vector<int> fixed_;     ///< the spine's column and the held corner
  std::vector<Vec3> lattice_;  ///< one lattice pose, decoded
};

/// Every cache file (*.ptcache) of a directory.
class CacheStore {
 public:
  using Log = std::function<void(const std::string&)>;
  struct Refused {
    std::filesystem::path path;
    std::string reason;
  };

  /// Opens every *.ptcache file of @p dir (none when empty or missing). A file is
  /// served when it is valid and its key is the one this build would make: the
  /// model is available, the stock's constants, the model's solver and tolerance
  /// and @p version are the current ones. Each refused file is logged with its
  /// path and reason through @p log.
  explicit CacheStore(std::filesystem::path dir, const Log& log = {},
                      std::string_view version = {});

  const std::filesystem::path& dir() const { return dir_; }
  /// The table for (model, options), the densest lattice when several; or null.
  std::shared_ptr<const CacheTable> find(std::string_view model, const ModelOptions& options) const;
  /// The table for (model, options) at its grid if there is one, else for the
  /// same settings at another grid (the largest), or null.
  std::shared_ptr<const CacheTable> find_any_grid(std::string_view model,
                                                  const ModelOptions& options) const;
  /// A table of another page similar to options' (similar_scale()) for the
  /// same settings, any grid (the same grid first, then the largest), and the
  /// scale of options' page to the table's; or null.
  std::pair<std::shared_ptr<const CacheTable>, double> find_similar(
      std::string_view model, const ModelOptions& options) const;
  /// A CachedModel for (model, options) at options.grid (from find_any_grid: a
  /// table of another grid is resampled; else a similar page's table, scaled),
  /// or null when not cached.
  std::unique_ptr<PageModel> make_model(std::string_view model, const ModelOptions& options) const;
  /// The precompute command that would fill the cache for (model, options).
  std::string precompute_command(std::string_view model, const ModelOptions& options) const;
  /// Models with at least one table.
  std::vector<std::string> models() const;
  /// The tables served now (a copy: tables are added while the server runs).
  std::vector<std::shared_ptr<const CacheTable>> tables() const;
  const std::vector<Refused>& refused() const { return refused_; }

  /// Opens the cache file @p path (written after start-up: an on-demand
  /// precompute, or another server sharing the directory) and serves it from
  /// now on, as the constructor would have; a file already served is kept.
  /// Thread-safe. @throws cache::CacheFileError or InvalidInput when the file
  /// is refused (and logs it). Const: the store is shared as const by the
  /// sessions, which only read it; it only grows.
  void add(const std::filesystem::path& path) const;

  /// The store of @p dir shared by the whole process: opened (and its refusals
  /// logged through @p log) at the first call for that directory.
  static std::shared_ptr<const CacheStore> shared(const std::filesystem::path& dir,
                                                  const Log& log = {});

 private:
  /// Opens, validates against this build's key and logs one file.
  std::shared_ptr<const CacheTable> open_checked(const std::filesystem::path& path) const;
  std::filesystem::path dir_;
  std::string version_;
  Log log_;
  mutable std::shared_mutex mutex_;  ///< tables_ grows while sessions read it
  mutable std::vector<std::shared_ptr<const CacheTable>> tables_;
  std::vector<Refused> refused_;
};

}  // namespace pageturn::server
