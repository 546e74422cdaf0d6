#include "server/on_demand.hpp"

#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <chrono>
#include <sstream>
#include <utility>

#include <spdlog/spdlog.h>

#include "cache/format.hpp"
#include "cache/lattice.hpp"
#include "cache/precompute.hpp"
#include "models/core/error.hpp"

namespace pageturn::server {

namespace fs = std::filesystem;

namespace {

/// How long a server waits for another server's table of the same key before
/// it gives up (a crashed peer's lock is released by the kernel, and the wait
/// then computes the table itself).
constexpr auto kPeerWait = std::chrono::minutes(30);
constexpr auto kPeerPoll = std::chrono::milliseconds(250);
/// Progress is told at most this often.
constexpr auto kProgressEvery = std::chrono::seconds(1);

/// This thread (and the sweep threads it starts, which inherit it) below the
/// server's own: poses for readers keep the CPU.
void lower_priority() {
  const auto tid = static_cast<id_t>(::syscall(SYS_gettid));
  if (::setpriority(PRIO_PROCESS, tid, 10) != 0)
    spdlog::debug("on-demand precompute: cannot lower its priority");
}

}  // namespace

ModelOptions on_demand_options(const ModelOptions& options) {
  ModelOptions o = options;
  o.grid = kOnDemandGrid;
  o.physics_grid.reset();
  return o;
}

TablePreparer::TablePreparer(fs::path dir, std::shared_ptr<const CacheStore> store, int workers)
    : dir_(std::move(dir)), store_(std::move(store)) {
  for (int k = 0; k < std::max(1, workers); ++k) threads_.emplace_back([this] { run(); });
}

TablePreparer::~TablePreparer() {
  {
    const std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  cancel_ = true;
  cv_.notify_all();
  for (auto& t : threads_) t.join();
}

TablePreparer::Status TablePreparer::request(const std::string& model, const ModelOptions& options,
                                             const void* who, Listener listener) {
  const ModelOptions o = on_demand_options(options);
  const cache::Lattice lattice = with_default_band(model, kDefaultLattice);
  const cache::CacheKey key = precompute_key(model, o, lattice);  // throws for bad settings
  const std::string name = cache::file_name(key);
  const std::lock_guard lock(mutex_);
  auto& job = jobs_[name];
  if (job && job->status.state == Status::State::failed) {
    // Failed before: say so at once, and do not run it again for every hello.
    return job->status;
  }
  if (!job) {
    if (queue_.size() >= kMaxQueued) {
      jobs_.erase(name);
      throw PreparerFull("the server is preparing " + std::to_string(queue_.size()) +
                         " tables already; try again later");
    }
    job = std::make_shared<Job>();
    job->name = name;
    job->model = model;
    job->options = o;
    job->status.total = lattice.point_count();
    queue_.push_back(job);
    cv_.notify_one();
    spdlog::info("on-demand precompute: queued {} ({} in the queue)", name, queue_.size());
  }
  job->listeners[who] = std::move(listener);
  return job->status;
}

long TablePreparer::computed() const {
  const std::lock_guard lock(mutex_);
  return computed_;
}

long TablePreparer::adopted() const {
  const std::lock_guard lock(mutex_);
  return adopted_;
}

long TablePreparer::failed() const {
  const std::lock_guard lock(mutex_);
  return failed_;
}

void TablePreparer::run() {
  lower_priority();
  for (;;) {
    std::shared_ptr<Job> job;
    {
      std::unique_lock lock(mutex_);
      cv_.wait(lock, [&] { return stopping_ || !queue_.empty(); });
      if (stopping_) return;
      job = queue_.front();
      queue_.pop_front();
      job->status.state = Status::State::running;
    }
    prepare(*job);
  }
}

void TablePreparer::tell(Job& job, const Status& status, bool computed) {
  std::vector<Listener> listeners;
  {
    const std::lock_guard lock(mutex_);
    job.status = status;
    for (const auto& [who, l] : job.listeners) listeners.push_back(l);
    if (status.state == Status::State::ready || status.state == Status::State::failed) {
      job.listeners.clear();
      if (status.state == Status::State::ready) {
        ++(computed ? computed_ : adopted_);
        jobs_.erase(job.name);  // the store serves it now
      } else {
        ++failed_;
        failed_names_.push_back(job.name);
        if (failed_names_.size() > kMaxFailed) {
          jobs_.erase(failed_names_.front());
          failed_names_.pop_front();
        }
      }
    }
  }
  for (const auto& l : listeners) l(status);
}

void TablePreparer::prepare(Job& job) {
  const auto t0 = std::chrono::steady_clock::now();
  Status status;
  status.state = Status::State::running;
  status.total = job.status.total;
  PrecomputeRequest req;
  req.model = job.model;
  req.options = job.options;
  req.lattice = with_default_band(job.model, kDefaultLattice);
  req.threads = 1;
  req.cache_dir = dir_;
  req.keep_going = true;  // a table with a few stand-ins serves; none does not
  req.cancel = &cancel_;
  auto last = std::chrono::steady_clock::now();
  req.on_progress = [&](int done, int total) {
    const auto now = std::chrono::steady_clock::now();
    if (now - last < kProgressEvery) return;
    last = now;
    Status s = status;
    s.done = done;
    s.total = total;
    tell(job, s);
  };
  const fs::path path = dir_ / job.name;
  bool computed = false;
  try {
    for (auto deadline = t0 + kPeerWait;;) {
      try {
        std::ostringstream log;
        const PrecomputeResult r = precompute(req, log, false);
        computed = r.computed_lines > 0;
        // Its last line: what it wrote (or that the file was there already).
        std::string said = log.str();
        while (!said.empty() && said.back() == '\n') said.pop_back();
        spdlog::info("on-demand precompute: {}", said.substr(said.find_last_of('\n') + 1));
        if (r.unconverged > 0)
          spdlog::warn(
              "on-demand precompute: {} of {} lattice points of {} hold a neighbour's pose",
              r.unconverged, status.total, job.name);
        break;
      } catch (const PrecomputeBusy&) {
        // Another server computes it: its file will appear.
        std::error_code ec;
        if (fs::exists(path, ec)) break;
        if (cancel_ || std::chrono::steady_clock::now() > deadline) throw;
        std::this_thread::sleep_for(kPeerPoll);
      }
    }
    store_->add(path);
    status.state = Status::State::ready;
    status.done = status.total;
    spdlog::info("on-demand precompute: serving {} after {:.1f} s", job.name,
                 std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  } catch (const std::exception& e) {
    if (cancel_) return;  // stopping: nobody to tell
    status.state = Status::State::failed;
    status.message = e.what();
    spdlog::error("on-demand precompute: {} failed: {}", job.name, e.what());
  }
  tell(job, status, computed);
}

}  // namespace pageturn::server
