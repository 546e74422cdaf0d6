#include "cli/serve.hpp"

#include <sys/resource.h>

#include <filesystem>
#include <iostream>
#include <thread>

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include "cli/args.hpp"
#include "models/core/error.hpp"
#include "models/core/sheet.hpp"
#include "server/server.hpp"

namespace pageturn {

namespace server {

ServerConfig parse_serve_args(const std::vector<std::string>& argv) {
  const cli::Args args(argv, {},
                       {"port", "address", "web-root", "cache-dir", "threads", "workers",
                        "max-sessions", "max-grid", "idle-timeout", "log-level", "allow-origin",
                        "allow-host", "precompute-workers", "max-http-connections"});
  ServerConfig c;
  if (auto v = args.get("port"))
    c.port = static_cast<unsigned short>(cli::parse_int("--port", *v, 0, 65535));
  if (auto v = args.get("address")) c.address = *v;
  if (auto v = args.get("web-root")) c.web_root = *v;
  if (auto v = args.get("cache-dir")) {
    c.cache_dir = *v;
    std::error_code ec;
    if (!std::filesystem::is_directory(c.cache_dir, ec))
      fail_input("--cache-dir: '" + *v + "' is not a directory");
  }
  const int cores = std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  // One I/O thread per core (each runs its own io_context, listener.hpp), and as
  // many pose workers for the expensive grids.
  c.threads = cores;
  c.workers = cores;
  if (auto v = args.get("threads")) c.threads = cli::parse_int("--threads", *v, 1, 256);
  if (auto v = args.get("workers")) c.workers = cli::parse_int("--workers", *v, 1, 256);
  // Tables on demand: half the cores (at least one), at a lower priority than
  // the poses; only with a cache directory to write them to.
  c.precompute_workers = c.cache_dir.empty() ? 0 : std::max(1, cores / 2);
  if (auto v = args.get("precompute-workers")) {
    c.precompute_workers = cli::parse_int("--precompute-workers", *v, 0, 64);
    if (c.precompute_workers > 0 && c.cache_dir.empty())
      fail_input("--precompute-workers: the tables need a --cache-dir to be written to");
  }
  if (auto v = args.get("max-sessions"))
    c.max_sessions = static_cast<std::size_t>(cli::parse_int("--max-sessions", *v, 1, 1000000));
  if (auto v = args.get("max-http-connections"))
    c.max_http_connections =
        static_cast<std::size_t>(cli::parse_int("--max-http-connections", *v, 1, 1000000));
  if (auto v = args.get("max-grid"))
    c.max_grid = cli::parse_int("--max-grid", *v, kMinGridSide, kMaxGridSide);
  if (auto v = args.get("idle-timeout"))
    c.idle_timeout_seconds = cli::parse_int("--idle-timeout", *v, 1, 86400);
  if (auto v = args.get("allow-origin")) c.allow_origins = OriginPolicy::parse(*v);
  if (auto v = args.get("allow-host")) c.allow_hosts = parse_allow_hosts(*v);
  const std::string level = args.get("log-level").value_or("info");
  const auto parsed = spdlog::level::from_str(level);
  if (level != "trace" && level != "debug" && level != "info" && level != "warn" &&
      level != "error")
    fail_input("--log-level: expected trace, debug, info, warn or error, got '" + level + "'");
  spdlog::set_level(parsed);
  return c;
}

}  // namespace server

namespace {

/// Raises the soft limit of open files to the hard one: one descriptor per reader.
rlim_t raise_file_limit() {
  rlimit lim{};
  if (getrlimit(RLIMIT_NOFILE, &lim) != 0) return 0;
  if (lim.rlim_cur < lim.rlim_max) {
    lim.rlim_cur = lim.rlim_max;
    setrlimit(RLIMIT_NOFILE, &lim);
    getrlimit(RLIMIT_NOFILE, &lim);
  }
  return lim.rlim_cur;
}

}  // namespace

int run_serve(const std::vector<std::string>& args) {
  spdlog::set_default_logger(spdlog::stderr_color_mt("pageturn"));
  const server::ServerConfig config = server::parse_serve_args(args);
  const auto files = raise_file_limit();
  if (files < config.max_sessions + 64)
    spdlog::warn("open-file limit {} is below --max-sessions {}", files, config.max_sessions);
  server::Server srv(config);
  std::cout << "pageturn serve: listening on http://" << config.address << ':' << srv.port()
            << "/ (web root " << config.web_root.string() << ", " << config.threads
            << " I/O thread(s), " << config.workers << " pose worker(s), "
            << config.precompute_workers << " on-demand precompute worker(s))" << std::endl;
  spdlog::info("allowed origins: {}", config.allow_origins.describe());
  srv.run_until_signal();
  spdlog::info("stopped");
  return 0;
}

}  // namespace pageturn
