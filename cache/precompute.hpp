#pragma once
/// @file The precompute that fills the turn cache (docs/architecture.md, "Turn
/// cache"; the command's flags are cli/precompute.hpp).
///
/// The lattice (cache/format.hpp, lens coordinates) has B lines across the
/// turn, each of A pointer positions from the corner at rest (φ = 0) to the turned
/// corner (φ = π). Each line is swept in order by its own fresh model instance, so
/// every pose warm-starts from its converged neighbour on the line, and a line's
/// poses depend on nothing but the key and the line: lines run in parallel on all
/// cores and the file is the same whatever the thread count or interruptions.
///
/// Finished lines are appended, fsync'd, to "<file>.partial" (the header, then the
/// blocks in completion order, each with its checksum); a run that finds that file
/// keeps its valid blocks and computes only the missing lines, so a precompute
/// killed at any moment resumes without redoing finished work. The final file is
/// written to "<file>.tmp", fsync'd and renamed, so that a crash never leaves a
/// half-written file under the final name.

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <iosfwd>
#include <string>
#include <string_view>
#include <vector>

#include "cache/format.hpp"
#include "cache/lattice.hpp"
#include "models/core/error.hpp"
#include "models/core/model.hpp"

namespace pageturn {

/// The key of a cache for @p model: builds the model once to read its solver and
/// tolerance. @throws InvalidInput for an unknown model or bad options.
cache::CacheKey precompute_key(std::string_view model, const ModelOptions& options,
                               const cache::Lattice& lattice);

/// Poses lattice line @p b with a fresh model: a = 0..A−1 in order, each pose
/// warm-starting from the previous one. Returns the A poses (bottom corner).
/// @p on_pose is called after each pose (progress). A step the solver cannot
/// take (SolveError) is retried from the previous point in 4, then 16 sub-steps
/// of φ (not after two consecutive points of the line failed: the line then
/// runs along the tearing limit; each point is still tried once); if it still
/// fails, the sweep throws, or with @p keep_going the point
/// gets the previous point's pose, marked not converged (CachedPose::converged,
/// stored in the file), @p failed is incremented and @p report is told where
/// and why.
/// @throws InvalidInput when the model fails or gives a non-finite pose.
std::vector<cache::CachedPose> sweep_line(
    const cache::CacheKey& key, int b, const std::function<void()>& on_pose = {},
    bool keep_going = false, int* failed = nullptr,
    const std::function<void(const std::string&)>& report = {});

/// Replaces each stand-in pose (not converged: the previous pose of its line) by
/// the nearest converged pose at the same φ on another line, looking toward the
/// bottom-edge line first, where the models converge (the lens' outer arcs are
/// the tearing limit, which a lifted elastic sheet cannot reach); the pose stays
/// marked not converged and the block is resealed. Depends only on the blocks,
/// so an interrupted and resumed precompute writes the same file.
void fill_stand_ins(const cache::CacheKey& key, std::vector<std::vector<std::uint8_t>>& blocks);

/// The whole file for @p key, computed in memory with @p threads threads (tests
/// and benchmarks; the command writes through precompute()).
std::vector<std::uint8_t> compute_cache_file(const cache::CacheKey& key, int threads,
                                             bool keep_going = false);

struct PrecomputeRequest {
  std::string model;
  ModelOptions options;
  cache::Lattice lattice = kDefaultLattice;  ///< with its band (with_default_band)
  int threads = 0;                           ///< 0: every core
  std::filesystem::path cache_dir;
  int pose_delay_ms = 0;  ///< testing aid: sleep after each pose (to interrupt a run)
  /// A lattice point the model cannot reach gets its neighbour's pose (counted
  /// and reported) instead of failing the run.
  bool keep_going = false;
  /// Called with the lattice points done and their total as the run goes
  /// (from the thread that runs the precompute; the server's on-demand tables).
  std::function<void(int done, int total)> on_progress;
  /// When set and it turns true, the run stops after the pose under way and
  /// throws InvalidInput ("stopped"); its finished lines stay in the partial file.
  const std::atomic<bool>* cancel = nullptr;
};

/// Thrown by precompute() when another run (this process or another, sharing
/// the directory) holds the key's partial file: it is computing that table now.
class PrecomputeBusy : public InvalidInput {
 public:
  using InvalidInput::InvalidInput;
};

struct PrecomputeResult {
  std::filesystem::path path;   ///< the final file
  bool already_cached = false;  ///< a valid file was there: nothing done
  int resumed_lines = 0;        ///< lines taken from the partial file
  int computed_lines = 0;       ///< lines computed by this run
  int unconverged = 0;          ///< stand-in poses in the file (--keep-going)
  double seconds = 0;
};

/// Runs a precompute, writing progress to @p progress: a bar with the time left
/// when @p tty, plain lines otherwise. @throws InvalidInput for bad input, a
/// model failure or an I/O error (finished lines stay in the partial file).
PrecomputeResult precompute(const PrecomputeRequest& request, std::ostream& progress, bool tty);

}  // namespace pageturn
