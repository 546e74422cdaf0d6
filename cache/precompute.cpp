#include "cache/precompute.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <iostream>
#include <mutex>
#include <numbers>
#include <optional>
#include <thread>
#include <utility>

#include "cache/lattice.hpp"
#include "models/core/error.hpp"
#include "models/registry.hpp"

namespace pageturn {

namespace {

using Clock = std::chrono::steady_clock;
namespace fs = std::filesystem;

[[noreturn]] void fail_io(const std::string& what, const fs::path& path) {
  fail_input(what + " '" + path.string() + "': " + std::strerror(errno));
}

/// An owned file descriptor.
class Fd {
 public:
  Fd() = default;
  explicit Fd(int fd) : fd_(fd) {}
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
  Fd(Fd&& o) noexcept : fd_(std::exchange(o.fd_, -1)) {}
  Fd& operator=(Fd&& o) noexcept {
    reset();
    fd_ = std::exchange(o.fd_, -1);
    return *this;
  }
  ~Fd() { reset(); }
  void reset() {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }
  int get() const { return fd_; }

 private:
  int fd_ = -1;
};

void write_all(int fd, std::span<const std::uint8_t> bytes, const fs::path& path) {
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      fail_io("cannot write", path);
    }
    done += static_cast<std::size_t>(n);
  }
}

void sync(int fd, const fs::path& path) {
  if (::fsync(fd) != 0) fail_io("cannot fsync", path);
}

std::vector<std::uint8_t> read_file(const fs::path& path) {
  Fd fd(::open(path.c_str(), O_RDONLY | O_CLOEXEC));
  if (fd.get() < 0) fail_io("cannot open", path);
  std::vector<std::uint8_t> out;
  std::uint8_t buf[1 << 16];
  for (;;) {
    const ssize_t n = ::read(fd.get(), buf, sizeof buf);
    if (n < 0) {
      if (errno == EINTR) continue;
      fail_io("cannot read", path);
    }
    if (n == 0) break;
    out.insert(out.end(), buf, buf + n);
  }
  return out;
}

std::string clock_text(double seconds) {
  const long s = std::lround(std::max(seconds, 0.0));
  char buf[32];
  if (s >= 3600)
    std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", s / 3600, s / 60 % 60, s % 60);
  else
    std::snprintf(buf, sizeof buf, "%ld:%02ld", s / 60, s % 60);
  return buf;
}

}  // namespace

namespace {

/// The progress display: a bar with the time left on a terminal, a line every
/// 10 % (or 10 s) otherwise.
class Progress {
 public:
  Progress(std::ostream& out, bool tty, std::string label, int total, int done)
      : out_(out),
        tty_(tty),
        label_(std::move(label)),
        total_(total),
        start_done_(done),
        start_(Clock::now()),
        last_(start_) {}

  void show(int done, bool final) {
    const auto now = Clock::now();
    const double elapsed = std::chrono::duration<double>(now - start_).count();
    const int fresh = done - start_done_;
    const double eta = fresh > 0 ? elapsed / fresh * (total_ - done) : -1;
    const double frac = total_ > 0 ? static_cast<double>(done) / total_ : 1.0;
    const std::string eta_text = eta >= 0 ? clock_text(eta) : "--:--";
    if (tty_) {
      constexpr int kWidth = 30;
      const int fill = static_cast<int>(frac * kWidth);
      std::string bar(fill, '#');
      bar.resize(kWidth, '-');
      char buf[256];
      std::snprintf(buf, sizeof buf, "\r%s [%s] %3d%% %d/%d poses  %s elapsed  ETA %s ",
                    label_.c_str(), bar.c_str(), static_cast<int>(frac * 100), done, total_,
                    clock_text(elapsed).c_str(), eta_text.c_str());
      out_ << buf;
      if (final) out_ << '\n';
      out_.flush();
      return;
    }
    const int step = static_cast<int>(frac * 10);
    if (final ? done == last_done_
              : step <= last_step_ && std::chrono::duration<double>(now - last_).count() < 10.0)
      return;
    last_step_ = step;
    last_done_ = done;
    last_ = now;
    char buf[256];
    std::snprintf(buf, sizeof buf, "%s: %d/%d poses (%d%%), %.1f s elapsed, ETA %s\n",
                  label_.c_str(), done, total_, static_cast<int>(frac * 100), elapsed,
                  eta_text.c_str());
    out_ << buf;
    out_.flush();
  }

 private:
  std::ostream& out_;
  bool tty_;
  std::string label_;
  int total_, start_done_;
  Clock::time_point start_, last_;
  int last_step_ = -1;
  int last_done_ = -1;
};

/// Runs @p lines with @p threads workers; @p done_line(b, block) is called (from
/// a worker, serialised) when line b is finished; @p tick() from the calling
/// thread every 200 ms and at the end. Rethrows the first worker failure.
void run_lines(const cache::CacheKey& key, const std::vector<int>& lines, int threads,
               int pose_delay_ms, bool keep_going, std::atomic<int>& failures,
               std::atomic<int>& poses_done,
               const std::function<void(int, std::vector<std::uint8_t>)>& done_line,
               const std::function<void()>& tick,
               const std::function<void(const std::string&)>& report = {},
               const std::atomic<bool>* cancel = nullptr) {
  std::atomic<std::size_t> next{0};
  std::atomic<bool> stop{false};
  std::mutex mutex;
  std::condition_variable cv;
  std::exception_ptr failure;
  int running = 0;
  auto worker = [&] {
    try {
      for (;;) {
        const std::size_t k = next.fetch_add(1);
        if (k >= lines.size() || stop) break;
        const int b = lines[k];
        int failed = 0;
        auto poses = sweep_line(
            key, b,
            [&] {
              if (pose_delay_ms > 0)
                std::this_thread::sleep_for(std::chrono::milliseconds(pose_delay_ms));
              poses_done.fetch_add(1);
              if (cancel && *cancel) stop = true;
              if (stop) throw std::runtime_error("stopped");
            },
            keep_going, &failed,
            [&](const std::string& what) {
              std::lock_guard lock(mutex);
              if (report) report(what);
            });
        failures.fetch_add(failed);
        auto block = cache::encode_block(key, static_cast<std::uint32_t>(b), poses);
        std::lock_guard lock(mutex);
        done_line(b, std::move(block));
      }
    } catch (...) {
      std::lock_guard lock(mutex);
      if (!failure && !stop) failure = std::current_exception();
      stop = true;
    }
    std::lock_guard lock(mutex);
    --running;
    cv.notify_all();
  };
  const int n = std::max(1, std::min<int>(threads, static_cast<int>(lines.size())));
  std::vector<std::thread> pool;
  pool.reserve(static_cast<std::size_t>(n));
  running = n;
  for (int t = 0; t < n; ++t) pool.emplace_back(worker);
  {
    std::unique_lock lock(mutex);
    while (running > 0) {
      cv.wait_for(lock, std::chrono::milliseconds(200));
      lock.unlock();
      if (tick) tick();
      lock.lock();
    }
  }
  for (auto& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);
}

int resolve_threads(int threads) {
  if (threads > 0) return threads;
  const unsigned hw = std::thread::hardware_concurrency();
  return hw > 0 ? static_cast<int>(hw) : 1;
}

/// True when @p path holds a valid cache file for @p key.
bool valid_cache(const fs::path& path, const cache::CacheKey& key) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) return false;
  try {
    const auto bytes = read_file(path);
    cache::CacheFile file(bytes, key);
    return true;
  } catch (const InvalidInput&) {
    return false;
  }
}

}  // namespace

void fill_stand_ins(const cache::CacheKey& key, std::vector<std::vector<std::uint8_t>>& blocks) {
  const cache::FileLayout f = cache::layout(key);
  const int A = key.lattice.along, B = key.lattice.across, edge = cache::edge_line(key.lattice);
  if (static_cast<int>(blocks.size()) != B) return;
  auto status_at = [&](int a, int b) -> std::uint8_t* {
    return blocks[b].data() + 8 + static_cast<std::size_t>(a) * f.pose_bytes + 36;
  };
  auto converged = [&](int a, int b) {
    return blocks[b].size() == f.block_bytes && (status_at(a, b)[0] & 1) == 0;
  };
  std::vector<bool> touched(B, false);
  for (int b = 0; b < B; ++b) {
    if (blocks[b].size() != f.block_bytes) continue;
    for (int a = 0; a < A; ++a) {
      if (converged(a, b)) continue;
      // The nearest converged pose at the same φ, looking toward the bottom-edge
      // line first (the interior of the lens, where the models converge).
      int from = -1;
      for (int d = 1; d < B && from < 0; ++d) {
        const int toward = b < edge ? b + d : b - d, away = b < edge ? b - d : b + d;
        for (int c : {toward, away})
          if (from < 0 && c >= 0 && c < B && converged(a, c)) from = c;
      }
      if (from < 0) continue;  // no converged pose at this φ: keep the one along the line
      std::uint8_t* dst = status_at(a, b) - 36;
      const std::uint8_t* src = status_at(a, from) - 36;
      std::copy(src, src + 36, dst);                      // box and target
      std::copy(src + 40, src + f.pose_bytes, dst + 40);  // vertices
      touched[b] = true;                                  // status stays 1
    }
  }
  for (int b = 0; b < B; ++b) {
    if (!touched[b]) continue;
    auto& block = blocks[b];
    const std::uint64_t h =
        cache::fnv1a64(std::span<const std::uint8_t>(block.data(), f.block_bytes - 8));
    for (int i = 0; i < 8; ++i)
      block[f.block_bytes - 8 + i] = static_cast<std::uint8_t>(h >> (8 * i));
  }
}

cache::CacheKey precompute_key(std::string_view model, const ModelOptions& options,
                               const cache::Lattice& lattice) {
  cache::validate(lattice);
  const auto instance = make_model(model, options);
  return cache::make_key(instance->name(), options, lattice, instance->solver(),
                         instance->tolerance(), pageturn_version());
}

std::vector<cache::CachedPose> sweep_line(const cache::CacheKey& key, int b,
                                          const std::function<void()>& on_pose, bool keep_going,
                                          int* failed,
                                          const std::function<void(const std::string&)>& report) {
  const auto model = make_model(key.model, cache::model_options(key));
  std::vector<cache::CachedPose> poses(key.lattice.along);
  Pose pose;
  const double v = static_cast<double>(b) / (key.lattice.across - 1);
  auto pose_at = [&](double phi) {
    const Vec2 p = cache::lens_point(key.sheet, key.lattice, phi, v);
    model->pose(Pointer{p.x, p.y, Corner::bottom}, pose);
  };
  // Consecutive points of this line that did not converge even in sub-steps:
  // past kGiveUp of them (the line runs along the lens' outer arc, the tearing
  // limit, which the physical models cannot reach) the sub-step retries, which
  // cost 20 times a pose, are not tried any more; every such point is still
  // tried once, and reported and marked when it fails.
  constexpr int kGiveUp = 2;
  int failed_in_a_row = 0;
  for (int a = 0; a < key.lattice.along; ++a) {
    const Vec2 p = cache::lattice_point(key.sheet, key.lattice, a, b);
    try {
      try {
        model->pose(Pointer{p.x, p.y, Corner::bottom}, pose);
        failed_in_a_row = 0;
      } catch (const SolveError&) {
        // The model kept its last converged pose (lattice point a − 1): approach
        // point a from it in smaller steps of φ along the line, 4 then 16.
        if (a == 0 || failed_in_a_row >= kGiveUp) throw;
        const double phi0 = std::numbers::pi * (a - 1) / (key.lattice.along - 1);
        const double phi1 = std::numbers::pi * a / (key.lattice.along - 1);
        bool done = false;
        for (int steps : {4, 16}) {
          try {
            for (int k = 1; k < steps; ++k) pose_at(phi0 + (phi1 - phi0) * k / steps);
            model->pose(Pointer{p.x, p.y, Corner::bottom}, pose);
            done = true;
            failed_in_a_row = 0;
            break;
          } catch (const SolveError&) {
            if (steps == 16) throw;
          }
        }
        if (!done) throw;
      }
    } catch (const InvalidInput& e) {
      fail_input("model " + key.model + " failed at lattice point (" + std::to_string(a) + ", " +
                 std::to_string(b) + "): " + e.what());
    } catch (const SolveError& e) {
      if (!keep_going || a == 0)
        fail_input("model " + key.model + " did not converge at lattice point (" +
                   std::to_string(a) + ", " + std::to_string(b) +
                   "), even in 16 sub-steps: " + e.what());
      // Never a silent wrong pose: the stand-in is marked in the file (the server
      // logs how many a file has) and the point is reported here.
      poses[a] = poses[a - 1];
      poses[a].converged = false;
      ++failed_in_a_row;
      if (failed) ++*failed;
      if (report) {
        char where[96];
        std::snprintf(where, sizeof where, "(%d, %d), pointer (%.4f, %.4f)", a, b, p.x, p.y);
        report(std::string(where) + ": " + e.what());
      }
      if (on_pose) on_pose();
      continue;
    }
    if (pose.kind != PoseKind::grid || !finite(pose) ||
        pose.vertices.size() != static_cast<std::size_t>(key.grid.vertex_count()))
      fail_input("model " + key.model + " gave no finite grid pose at lattice point (" +
                 std::to_string(a) + ", " + std::to_string(b) + ")");
    poses[a] = {pose.vertices, pose.target.position};
    if (on_pose) on_pose();
  }
  return poses;
}

std::vector<std::uint8_t> compute_cache_file(const cache::CacheKey& key, int threads,
                                             bool keep_going) {
  std::vector<int> lines(key.lattice.across);
  for (int b = 0; b < key.lattice.across; ++b) lines[b] = b;
  const int edge = cache::edge_line(key.lattice);
  std::stable_sort(lines.begin(), lines.end(),
                   [&](int a, int b) { return std::abs(a - edge) > std::abs(b - edge); });
  std::vector<std::vector<std::uint8_t>> blocks(key.lattice.across);
  std::atomic<int> poses{0}, failures{0};
  run_lines(key, lines, resolve_threads(threads), 0, keep_going, failures, poses,
            [&](int b, std::vector<std::uint8_t> block) { blocks[b] = std::move(block); }, {});
  fill_stand_ins(key, blocks);
  std::vector<std::uint8_t> out = cache::encode_header(key);
  for (const auto& block : blocks) out.insert(out.end(), block.begin(), block.end());
  return out;
}

PrecomputeResult precompute(const PrecomputeRequest& req, std::ostream& log, bool tty) {
  const auto t0 = Clock::now();
  if (req.cache_dir.empty()) fail_input("precompute needs --cache-dir DIR");
  const cache::CacheKey key = precompute_key(req.model, req.options, req.lattice);
  const cache::FileLayout sizes = cache::layout(key);
  std::error_code ec;
  fs::create_directories(req.cache_dir, ec);
  if (ec)
    fail_input("--cache-dir: cannot create '" + req.cache_dir.string() + "': " + ec.message());

  PrecomputeResult result;
  result.path = req.cache_dir / cache::file_name(key);
  const fs::path partial_path = result.path.string() + ".partial";
  const fs::path tmp_path = result.path.string() + ".tmp";
  const std::string label = "precompute " + key.model + " " + std::to_string(key.grid.nx) + "x" +
                            std::to_string(key.grid.ny) + " lattice " +
                            std::to_string(key.lattice.along) + "x" +
                            std::to_string(key.lattice.across);

  // The partial file, locked so that two runs for one key never interleave.
  Fd partial(::open(partial_path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644));
  if (partial.get() < 0) fail_io("cannot open", partial_path);
  if (::flock(partial.get(), LOCK_EX | LOCK_NB) != 0)
    throw PrecomputeBusy("another precompute for this key is running (it holds '" +
                         partial_path.string() + "')");

  if (valid_cache(result.path, key)) {
    ::unlink(partial_path.c_str());
    result.already_cached = true;
    log << label << ": already cached in " << result.path.string() << '\n';
    return result;
  }

  // Keep the valid blocks of an earlier run; drop a torn last block.
  const std::vector<std::uint8_t> header = cache::encode_header(key);
  std::vector<std::vector<std::uint8_t>> blocks(key.lattice.across);
  {
    const auto old = read_file(partial_path);
    std::size_t keep = 0;
    if (old.size() >= header.size() && std::equal(header.begin(), header.end(), old.begin())) {
      keep = header.size();
      while (keep + sizes.block_bytes <= old.size()) {
        const std::span<const std::uint8_t> block(old.data() + keep, sizes.block_bytes);
        try {
          const std::uint32_t b = cache::check_block(key, block);
          if (!blocks[b].empty()) break;
          blocks[b].assign(block.begin(), block.end());
        } catch (const InvalidInput&) {
          break;
        }
        keep += sizes.block_bytes;
      }
    } else if (!old.empty()) {
      log << label << ": discarding " << partial_path.string() << " (another key or damaged)\n";
    }
    if (::ftruncate(partial.get(), static_cast<off_t>(keep)) != 0)
      fail_io("cannot truncate", partial_path);
    if (::lseek(partial.get(), static_cast<off_t>(keep), SEEK_SET) < 0)
      fail_io("cannot seek", partial_path);
    if (keep == 0) write_all(partial.get(), header, partial_path);
    sync(partial.get(), partial_path);
  }
  std::vector<int> missing;
  for (int b = 0; b < key.lattice.across; ++b)
    if (blocks[b].empty()) missing.push_back(b);
  // The outer lines first: they take longest (their points fail, after retries),
  // and the short inner lines then fill the other cores at the end.
  const int edge = cache::edge_line(key.lattice);
  std::stable_sort(missing.begin(), missing.end(),
                   [&](int a, int b) { return std::abs(a - edge) > std::abs(b - edge); });
  result.resumed_lines = key.lattice.across - static_cast<int>(missing.size());
  if (result.resumed_lines > 0)
    log << label << ": resuming, " << result.resumed_lines << " of " << key.lattice.across
        << " lines already done\n";

  const int total = key.lattice.point_count();
  std::atomic<int> done{result.resumed_lines * key.lattice.along};
  Progress progress(log, tty, label, total, done.load());
  const int threads = resolve_threads(req.threads);
  std::atomic<int> failures{0};
  run_lines(
      key, missing, threads, req.pose_delay_ms, req.keep_going, failures, done,
      [&](int b, std::vector<std::uint8_t> block) {
        write_all(partial.get(), block, partial_path);
        sync(partial.get(), partial_path);
        blocks[b] = std::move(block);
        ++result.computed_lines;
      },
      [&] {
        progress.show(done.load(), false);
        if (req.on_progress) req.on_progress(done.load(), total);
      },
      [&](const std::string& what) {
        if (tty) log << '\n';
        log << label << ": did not converge at lattice point " << what << "\n";
      },
      req.cancel);
  if (req.cancel && *req.cancel) fail_input(label + ": stopped");
  progress.show(done.load(), true);
  // Lines taken from a partial file count too: the file is what is reported.
  int stand_ins = 0;
  for (const auto& block : blocks) stand_ins += cache::unconverged_in_block(key, block);
  result.unconverged = stand_ins;
  if (stand_ins > 0)
    log << label << ": warning: " << stand_ins << " of " << total
        << " lattice points did not converge; each holds its converged neighbour's pose and is"
           " marked as such in the file\n";

  // Assemble the final file: temporary file, fsync, rename, fsync the directory.
  fill_stand_ins(key, blocks);
  {
    Fd tmp(::open(tmp_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644));
    if (tmp.get() < 0) fail_io("cannot create", tmp_path);
    write_all(tmp.get(), header, tmp_path);
    for (const auto& block : blocks) write_all(tmp.get(), block, tmp_path);
    sync(tmp.get(), tmp_path);
  }
  if (::rename(tmp_path.c_str(), result.path.c_str()) != 0) fail_io("cannot rename", tmp_path);
  {
    Fd dir(::open(req.cache_dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC));
    if (dir.get() >= 0) ::fsync(dir.get());
  }
  ::unlink(partial_path.c_str());
  result.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.1f s", result.seconds);
  log << label << ": wrote " << result.path.string() << " (" << sizes.file_bytes << " bytes, "
      << result.computed_lines << " lines computed, " << result.resumed_lines << " resumed, " << buf
      << ", " << threads << " threads)\n";
  return result;
}

}  // namespace pageturn
