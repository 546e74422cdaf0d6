#pragma once
/// @file Turn-cache tables the server computes itself when a reader asks for a
/// physical model on a page no table covers (docs/architecture.md, "Tables on
/// demand").
///
/// A hello for a cached model whose settings have no table queues that table
/// here instead of being refused: `--precompute-workers` threads (a fraction of
/// the cores by default; 0: none, the hello is refused with not_cached as
/// before) run one precompute each, single-threaded and at a lower CPU priority
/// than the poses the server answers (nice +10), into the cache directory,
/// resumable from its partial file as `pageturn precompute` is. Meanwhile the
/// session is served a live stand-in; when the table is written the store
/// serves it (CacheStore::add) and every session that waits for it is told.
///
/// Several servers sharing one cache directory compute a key once: the
/// precompute holds the key's partial file locked (flock: released if the
/// process dies), and a server that finds it held waits for the other's file
/// to appear instead, then serves that file.

#include <condition_variable>
#include <deque>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "cache/store.hpp"
#include "models/core/error.hpp"
#include "models/core/model.hpp"

namespace pageturn::server {

/// The grid an on-demand table is computed on: the demo's (scripts/precompute-demo),
/// served to every session's grid by resampling (CachedModel).
inline constexpr Grid kOnDemandGrid{9, 13};

/// The settings of the table that serves (model, options) when it is made on
/// demand: options at kOnDemandGrid, the default lattice and band.
ModelOptions on_demand_options(const ModelOptions& options);

/// TablePreparer::request's refusal when kMaxQueued tables wait already.
class PreparerFull : public InvalidInput {
 public:
  using InvalidInput::InvalidInput;
};

class TablePreparer {
 public:
  struct Status {
    enum class State { queued, running, ready, failed };
    State state = State::queued;
    int done = 0;         ///< lattice points computed (running)
    int total = 0;        ///< lattice points of the table
    std::string message;  ///< failed: why
  };
  /// Hears a table's progress (about once a second) and its end (ready or
  /// failed), on one of the preparer's threads: post to your own executor.
  using Listener = std::function<void(const Status&)>;

  /// @p store serves what is written to @p dir; @p workers threads (≥ 1).
  TablePreparer(std::filesystem::path dir, std::shared_ptr<const CacheStore> store, int workers);
  /// Stops: a running precompute is interrupted (its finished lines stay in
  /// the partial file, so the next start resumes it).
  ~TablePreparer();
  TablePreparer(const TablePreparer&) = delete;
  TablePreparer& operator=(const TablePreparer&) = delete;

  /// Queues the table that serves (@p model, @p options) unless it is queued
  /// or running already; @p listener (keyed by @p who: one per listener,
  /// replaced by a later request from the same @p who) hears it. Returns its
  /// status now. @throws InvalidInput for settings no table can have, and
  /// PreparerFull when kMaxQueued tables wait already (a script asking for one
  /// page size after another must not queue work without bound).
  static constexpr std::size_t kMaxQueued = 32;
  /// Failed keys remembered (so that a hello for one is answered at once,
  /// not computed again); the oldest is forgotten beyond this.
  static constexpr std::size_t kMaxFailed = 1024;
  Status request(const std::string& model, const ModelOptions& options, const void* who,
                 Listener listener);

  /// Tables served since start-up: computed here, or written by another
  /// server sharing the directory (adopted); and the requests that failed.
  long computed() const;
  long adopted() const;
  long failed() const;

 private:
  struct Job {
    std::string name;  ///< the final file's name: the key's identity
    std::string model;
    ModelOptions options;
    Status status;
    std::map<const void*, Listener> listeners;
  };
  void run();
  void prepare(Job& job);
  void tell(Job& job, const Status& status, bool computed = false);

  std::filesystem::path dir_;
  std::shared_ptr<const CacheStore> store_;
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  bool stopping_ = false;
  std::atomic<bool> cancel_{false};
  std::map<std::string, std::shared_ptr<Job>> jobs_;  ///< queued, running or failed
  std::deque<std::shared_ptr<Job>> queue_;
  std::deque<std::string> failed_names_;  ///< oldest first
  long computed_ = 0, adopted_ = 0, failed_ = 0;
  std::vector<std::thread> threads_;
};

}  // namespace pageturn::server
