#include "server/server.hpp"

#include <atomic>
#include <chrono>
#include <memory>
#include <thread>
#include <vector>

#include <spdlog/spdlog.h>

#include "models/core/error.hpp"
#include "server/beast.hpp"
#include "server/listener.hpp"
#include "server/shared_state.hpp"

namespace pageturn::server {

struct Server::Impl {
  explicit Impl(ServerConfig config) : pool(static_cast<std::size_t>(config.workers)) {
    beast::error_code ec;
    const auto address = net::ip::make_address(config.address, ec);
    if (ec) fail_input("--address: '" + config.address + "' is not an IP address");
    const tcp::endpoint endpoint{address, config.port};
    // One context per I/O thread (concurrency hint 1: each is run by one thread).
    std::vector<net::io_context*> raw;
    for (int k = 0; k < config.threads; ++k) {
      contexts.push_back(std::make_unique<net::io_context>(1));
      work.push_back(net::make_work_guard(*contexts.back()));
      raw.push_back(contexts.back().get());
    }
    state = std::make_shared<SharedState>(std::move(config), pool);
    accept = std::make_shared<listener>(std::move(raw), endpoint, state);
  }

  ~Impl() {
    stop(700);
    pool.join();
  }

  void start() {
    if (started.exchange(true)) return;
    accept->run();
    for (auto& ioc : contexts)
      threads.emplace_back([ctx = ioc.get(), st = state] { run_io(*ctx, *st); });
  }

  /// Runs an I/O context until it stops. A handler that throws (bad_alloc, a
  /// bug) ends only its own session, whose handler held it: the exception is
  /// logged and counted and the thread goes on serving everyone else, instead
  /// of terminating the process.
  static void run_io(net::io_context& ctx, SharedState& st) {
    for (;;) {
      try {
        ctx.run();
        return;
      } catch (const std::exception& e) {
        st.metrics().handler_exception();
        spdlog::error("an I/O handler threw, its session is dropped: {}", e.what());
      } catch (...) {
        st.metrics().handler_exception();
        spdlog::error("an I/O handler threw a non-standard exception, its session is dropped");
      }
    }
  }

  void stop(int grace_ms) {
    if (!started.load() || stopped.exchange(true)) {
      if (!started.load()) stop_contexts();
      join();
      return;
    }
    accept->stop();
    state->close_all();
    // Wait for the sessions' close handshakes, but not longer than the grace period:
    // a peer that does not read cannot hold the shutdown.
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(grace_ms);
    while (state->session_count() > 0 && std::chrono::steady_clock::now() < deadline)
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    work.clear();
    stop_contexts();
    join();
    pool.stop();
  }

  void stop_contexts() {
    for (auto& ioc : contexts) ioc->stop();
  }

  void join() {
    for (auto& t : threads)
      if (t.joinable()) t.join();
    threads.clear();
  }

  std::vector<std::unique_ptr<net::io_context>> contexts;
  net::thread_pool pool;
  std::vector<net::executor_work_guard<net::io_context::executor_type>> work;
  std::shared_ptr<SharedState> state;
  std::shared_ptr<listener> accept;
  std::vector<std::thread> threads;
  std::atomic<bool> started{false}, stopped{false};
};

Server::Server(ServerConfig config) : impl_(std::make_unique<Impl>(std::move(config))) {}
Server::~Server() = default;

unsigned short Server::port() const { return impl_->accept->port(); }
Metrics& Server::metrics() { return impl_->state->metrics(); }
void Server::start() { impl_->start(); }
void Server::stop(int grace_ms) { impl_->stop(grace_ms); }

void Server::run_until_signal() {
  net::io_context signals_ctx;
  net::signal_set signals(signals_ctx, SIGINT, SIGTERM);
  int received = 0;
  signals.async_wait([&](beast::error_code ec, int signal) {
    if (!ec) received = signal;
  });
  start();
  signals_ctx.run();
  spdlog::info("signal {}: shutting down", received);
  stop();
}

}  // namespace pageturn::server
