// `pageturn precompute` as a real subprocess: a run killed with SIGKILL mid-way
// resumes without redoing finished lines and writes the same bytes as an
// uninterrupted run; bad input is refused.

#include "cache/precompute.hpp"
#include "cli/precompute.hpp"

#include <gtest/gtest.h>

#include "tests/temp_dir.hpp"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <sstream>
#include <thread>

extern char** environ;

namespace pageturn {
namespace {

namespace fs = std::filesystem;

fs::path binary() {
  const char* dir = std::getenv("PAGETURN_BINARY_DIR");
  return fs::path(dir ? dir : PAGETURN_TEST_BINARY_DIR) / "pageturn";
}

/// A scratch directory for one test (tests/temp_dir.hpp).
struct TempDir : test::TempDir {
  TempDir() : test::TempDir("pageturn-precompute") {}
};

/// Starts the binary with @p args, stderr and stdout into @p log; returns the pid.
pid_t start(const std::vector<std::string>& args, const fs::path& log) {
  std::vector<std::string> all{binary().string(), "precompute"};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) return -1;
  return pid;
}

int wait_exit(pid_t pid) {
  int status = 0;
  if (::waitpid(pid, &status, 0) != pid) return -1000;
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  if (WIFSIGNALED(status)) return -WTERMSIG(status);
  return -999;
}

int run(const std::vector<std::string>& args, const fs::path& log) {
  const pid_t pid = start(args, log);
  return pid < 0 ? -1 : wait_exit(pid);
}

std::string read_text(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), {}};
}

std::uintmax_t size_or_zero(const fs::path& p) {
  std::error_code ec;
  const auto s = fs::file_size(p, ec);
  return ec ? 0 : s;
}

const std::vector<std::string> kKey = {"--model", "peel3d", "--grid", "9x11", "--lattice", "20x12"};

std::vector<std::string> with(std::vector<std::string> args, const std::vector<std::string>& more) {
  args.insert(args.end(), more.begin(), more.end());
  return args;
}

TEST(Precompute, KilledMidRunResumesToTheSameBytes) {
  ASSERT_TRUE(fs::exists(binary())) << binary();
  TempDir dir;
  ModelOptions o;
  o.grid = {9, 11};
  const cache::CacheKey key = precompute_key("peel3d", o, {20, 12});
  const cache::FileLayout sizes = cache::layout(key);
  const fs::path name = cache::file_name(key);

  // Uninterrupted, one thread.
  const fs::path ref = dir.path() / "ref";
  ASSERT_EQ(
      run(with(kKey, {"--threads", "1", "--cache-dir", ref.string()}), dir.path() / "ref.log"), 0)
      << read_text(dir.path() / "ref.log");
  const std::string reference = read_text(ref / name);
  ASSERT_EQ(reference.size(), sizes.file_bytes);

  // Slowed down (40 ms per pose, 2 threads) and killed once 3 lines are done.
  const fs::path cut = dir.path() / "cut";
  const fs::path partial = cut / (name.string() + ".partial");
  const pid_t pid =
      start(with(kKey, {"--threads", "2", "--pose-delay-ms", "40", "--cache-dir", cut.string()}),
            dir.path() / "cut.log");
  ASSERT_GT(pid, 0);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (size_or_zero(partial) < sizes.header_bytes + 3 * sizes.block_bytes &&
         std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  ::kill(pid, SIGKILL);
  EXPECT_EQ(wait_exit(pid), -SIGKILL);
  EXPECT_FALSE(fs::exists(cut / name)) << "the final file exists after a kill";
  const std::uintmax_t kept = size_or_zero(partial);
  ASSERT_GE(kept, sizes.header_bytes + 3 * sizes.block_bytes);
  const int done = static_cast<int>((kept - sizes.header_bytes) / sizes.block_bytes);
  ASSERT_LT(done, key.lattice.across) << "the run finished before it was killed";

  // A torn last block (as if killed mid-write) must be dropped, not trusted.
  {
    std::ofstream f(partial, std::ios::binary | std::ios::app);
    f << std::string(sizes.block_bytes / 3, 'X');
  }

  // Resumed: only the missing lines are computed.
  const fs::path resume_log = dir.path() / "resume.log";
  ASSERT_EQ(run(with(kKey, {"--threads", "2", "--cache-dir", cut.string()}), resume_log), 0)
      << read_text(resume_log);
  const std::string text = read_text(resume_log);
  EXPECT_NE(text.find("resuming, " + std::to_string(done) + " of 12 lines already done"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find(std::to_string(12 - done) + " lines computed, " + std::to_string(done) +
                      " resumed"),
            std::string::npos)
      << text;
  EXPECT_FALSE(fs::exists(partial));
  EXPECT_FALSE(fs::exists(cut / (name.string() + ".tmp")));
  EXPECT_TRUE(read_text(cut / name) == reference) << "resumed file differs from the reference";

  // And a third run finds it cached.
  const fs::path again_log = dir.path() / "again.log";
  ASSERT_EQ(run(with(kKey, {"--cache-dir", cut.string()}), again_log), 0);
  EXPECT_NE(read_text(again_log).find("already cached"), std::string::npos);
}

TEST(Precompute, SameBytesInProcessAndWhateverTheThreadCount) {
  ModelOptions o;
  o.grid = {6, 7};
  const auto key = precompute_key("cone", o, {9, 5});
  const auto one = compute_cache_file(key, 1);
  EXPECT_EQ(one, compute_cache_file(key, 2));
  EXPECT_EQ(one, compute_cache_file(key, 5));
  EXPECT_NO_THROW(cache::CacheFile(one, key));
}

TEST(Precompute, StandInsTakeTheNearestConvergedPoseTowardTheEdgeAndStayMarked) {
  ModelOptions o;
  o.grid = {3, 3};
  const cache::CacheKey key = precompute_key("cone", o, {4, 5});  // edge line b0 = 1
  ASSERT_EQ(cache::edge_line(key.lattice), 1);
  // Pose (a, b): every vertex at (a, b, 0); (2, 0) and (2, 4), (3, 4) not converged.
  std::vector<std::vector<std::uint8_t>> blocks;
  auto bad = [](int a, int b) { return (a == 2 && (b == 0 || b == 4)) || (a == 3 && b == 4); };
  for (int b = 0; b < 5; ++b) {
    std::vector<cache::CachedPose> poses(4);
    for (int a = 0; a < 4; ++a) {
      poses[a].vertices.assign(9, Vec3{double(a), double(b), 0});
      poses[a].target = {double(a), double(b), 0};
      poses[a].converged = !bad(a, b);
    }
    blocks.push_back(cache::encode_block(key, static_cast<std::uint32_t>(b), poses));
  }
  fill_stand_ins(key, blocks);
  std::vector<std::uint8_t> bytes = cache::encode_header(key);
  for (const auto& b : blocks) bytes.insert(bytes.end(), b.begin(), b.end());
  const cache::CacheFile file(bytes, key);  // resealed: valid
  EXPECT_EQ(file.unconverged_count(), 3);
  for (int b = 0; b < 5; ++b)
    for (int a = 0; a < 4; ++a) {
      const Vec3 v = file.vertices(a, b)[4];
      // Line 0 looks toward line 1; line 4 toward line 3.
      const int from = !bad(a, b) ? b : b == 0 ? 1 : 3;
      EXPECT_NEAR(v.x, a, 1e-4) << a << " " << b;
      EXPECT_NEAR(v.y, from, 1e-4) << a << " " << b;
      EXPECT_EQ(file.pose(a, b).converged, !bad(a, b));
    }
}

TEST(Precompute, ADamagedFinalFileIsRecomputed) {
  TempDir dir;
  const auto args = with(kKey, {"--cache-dir", dir.path().string()});
  ASSERT_EQ(run(args, dir.path() / "1.log"), 0);
  ModelOptions o;
  o.grid = {9, 11};
  const fs::path file = dir.path() / cache::file_name(precompute_key("peel3d", o, {20, 12}));
  const std::string good = read_text(file);
  {
    std::fstream f(file, std::ios::binary | std::ios::in | std::ios::out);
    f.seekp(static_cast<std::streamoff>(good.size() / 2));
    f.put('!');
  }
  ASSERT_EQ(run(args, dir.path() / "2.log"), 0);
  EXPECT_EQ(read_text(dir.path() / "2.log").find("already cached"), std::string::npos);
  EXPECT_TRUE(read_text(file) == good);
}

TEST(Precompute, RefusesBadInput) {
  TempDir dir;
  const fs::path log = dir.path() / "bad.log";
  const std::string d = dir.path().string();
  EXPECT_EQ(run({"--model", "nosuch", "--cache-dir", d}, log), 2);
  EXPECT_EQ(run({"--model", "cone"}, log), 2);  // no --cache-dir
  EXPECT_EQ(run({"--model", "cone", "--lattice", "1x8", "--cache-dir", d}, log), 2);
  EXPECT_EQ(run({"--model", "cone", "--lattice", "32", "--cache-dir", d}, log), 2);
  EXPECT_EQ(run({"--model", "cone", "--threads", "0", "--cache-dir", d}, log), 2);
  EXPECT_EQ(run({"--model", "cone", "--grid", "1x1", "--cache-dir", d}, log), 2);
  for (const char* band : {"0,0.5", "0.1,1.5", "0.1", "a,b", "0.1,nan", "-1,0.5"})
    EXPECT_EQ(run({"--model", "cone", "--band", band, "--cache-dir", d}, log), 2) << band;
  const std::string text = read_text(log);
  EXPECT_NE(text.find("unknown model"), std::string::npos) << text;
  EXPECT_NE(text.find("--cache-dir"), std::string::npos) << text;
  EXPECT_NE(text.find("lattice"), std::string::npos) << text;
  EXPECT_NE(text.find("--band"), std::string::npos) << text;
}

TEST(Precompute, PhysicalModelsTakeTheirBandUnlessTold) {
  const cache::Lattice physical = with_default_band("fem-shell", {16, 4});
  EXPECT_EQ(physical.below, cache::kPhysicalBandBelow);
  EXPECT_EQ(physical.above, cache::kPhysicalBandAbove);
  EXPECT_TRUE(with_default_band("cone", {16, 4}).whole_lens());
  EXPECT_EQ(with_band({16, 4}, "0.2,0.75").above, 0.75);
  ModelOptions o;
  // The default band is not spelled out; another one is.
  EXPECT_EQ(precompute_command("fem-shell", o, physical, "c").find("--band"), std::string::npos);
  EXPECT_NE(precompute_command("fem-shell", o, with_band(physical, "0.2,0.75"), "c")
                .find(" --band 0.2,0.75 "),
            std::string::npos);
  EXPECT_NE(precompute_command("cone", o, physical, "c").find(" --band 0.1,0.5 "),
            std::string::npos);
}

}  // namespace
}  // namespace pageturn
