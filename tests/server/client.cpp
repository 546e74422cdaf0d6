#include "tests/server/client.hpp"

#include "protocol/messages.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <sys/wait.h>
#include <unistd.h>
#include <zlib.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <stdexcept>
#include <thread>

#include "server/beast.hpp"

namespace pageturn::test {

using namespace pageturn::server;  // the Beast aliases

struct WsClient::Impl {
  net::io_context ioc;
  websocket::stream<beast::tcp_stream> ws{ioc};
  beast::flat_buffer buffer;
  int close_code = -1;
  bool timed_out = false;
  bool open = false;

  /// Runs until @p done or the timeout; on timeout cancels and drains.
  template <class Done>
  void run(Done done, std::chrono::milliseconds timeout) {
    ioc.restart();
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (!done() && std::chrono::steady_clock::now() < deadline)
      ioc.run_one_for(std::chrono::milliseconds(20));
    if (!done()) {
      timed_out = true;
      beast::get_lowest_layer(ws).cancel();
      ioc.restart();
      while (!done()) ioc.run_one_for(std::chrono::milliseconds(20));
    }
  }
};

WsClient::WsClient() : impl_(std::make_unique<Impl>()) {}
WsClient::~WsClient() = default;

void WsClient::connect(unsigned short port, const std::string& target, int receive_buffer,
                       const std::string& origin) {
  auto& s = beast::get_lowest_layer(impl_->ws);
  s.socket().open(tcp::v4());
  if (receive_buffer > 0)
    s.socket().set_option(net::socket_base::receive_buffer_size(receive_buffer));
  s.expires_after(std::chrono::seconds(10));
  s.connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), port));
  s.expires_never();
  impl_->ws.read_message_max(64 * 1024 * 1024);
  if (!origin.empty())
    impl_->ws.set_option(websocket::stream_base::decorator(
        [origin](websocket::request_type& req) { req.set(http::field::origin, origin); }));
  impl_->ws.handshake("127.0.0.1:" + std::to_string(port), target);
  impl_->open = true;
}

void WsClient::send_text(std::string_view text) {
  impl_->ws.text(true);
  impl_->ws.write(net::buffer(text.data(), text.size()));
}

void WsClient::send_binary(std::span<const std::uint8_t> bytes) {
  impl_->ws.binary(true);
  impl_->ws.write(net::buffer(bytes.data(), bytes.size()));
}

std::optional<Message> WsClient::read(std::chrono::milliseconds timeout) {
  if (!impl_->open) return std::nullopt;
  bool done = false;
  beast::error_code result;
  impl_->buffer.clear();
  impl_->timed_out = false;
  impl_->ws.async_read(impl_->buffer, [&](beast::error_code ec, std::size_t) {
    result = ec;
    done = true;
  });
  impl_->run([&] { return done; }, timeout);
  if (result) {
    impl_->open = false;
    // The server's close frame may have arrived even when replying to it failed
    // (the server already gone): the reason is what it sent.
    if (impl_->ws.reason().code != websocket::close_code::none)
      impl_->close_code = impl_->ws.reason().code;
    return std::nullopt;
  }
  Message m;
  m.binary = impl_->ws.got_binary();
  m.data = beast::buffers_to_string(impl_->buffer.data());
  return m;
}

int WsClient::close_code() const { return impl_->close_code; }
bool WsClient::timed_out() const { return impl_->timed_out; }

void WsClient::close() {
  if (!impl_->open) return;
  beast::error_code ec;
  impl_->ws.close(websocket::close_code::normal, ec);
  impl_->open = false;
}

HttpReply http_raw(unsigned short port, const std::string& raw) {
  net::io_context ioc;
  tcp::socket sock(ioc);
  sock.connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), port));
  // A server that keeps the connection open (an upgrade it should have refused)
  // ends the read after 10 s instead of hanging the test.
  const timeval limit{10, 0};
  setsockopt(sock.native_handle(), SOL_SOCKET, SO_RCVTIMEO, &limit, sizeof limit);
  net::write(sock, net::buffer(raw));
  std::string all;
  beast::error_code ec;
  char buf[4096];
  for (;;) {
    const auto n = sock.read_some(net::buffer(buf), ec);
    all.append(buf, n);
    if (ec) break;
  }
  HttpReply reply;
  const auto end = all.find("\r\n\r\n");
  reply.head = all.substr(0, end);
  if (end != std::string::npos) reply.body = all.substr(end + 4);
  if (all.size() > 12 && all.compare(0, 5, "HTTP/") == 0) reply.status = std::atoi(all.c_str() + 9);
  return reply;
}

HttpReply http_get(unsigned short port, const std::string& target, const std::string& method) {
  return http_raw(
      port, method + " " + target + " HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n");
}

std::string source_dir() {
  const char* s = std::getenv("PAGETURN_SOURCE_DIR");
  return s ? s : PAGETURN_TEST_SOURCE_DIR;
}
std::string binary_dir() {
  const char* s = std::getenv("PAGETURN_BINARY_DIR");
  return s ? s : PAGETURN_TEST_BINARY_DIR;
}

std::string run_command(const std::string& command) {
  FILE* p = popen(command.c_str(), "r");
  if (!p) throw std::runtime_error("cannot run " + command);
  std::string out;
  char buf[65536];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  const int status = pclose(p);
  if (status != 0)
    throw std::runtime_error(command + " failed with status " + std::to_string(status));
  return out;
}

ServeProcess::ServeProcess(const std::vector<std::string>& args) {
  int fds[2];
  if (pipe(fds) != 0) throw std::runtime_error("pipe");
  const std::string binary = binary_dir() + "/pageturn";
  std::vector<std::string> argv{binary, "serve", "--port", "0"};
  argv.insert(argv.end(), args.begin(), args.end());
  pid_ = fork();
  if (pid_ < 0) throw std::runtime_error("fork");
  if (pid_ == 0) {
    dup2(fds[1], STDOUT_FILENO);
    close(fds[0]);
    close(fds[1]);
    std::vector<char*> cargv;
    for (auto& a : argv) cargv.push_back(a.data());
    cargv.push_back(nullptr);
    execv(binary.c_str(), cargv.data());
    _exit(127);
  }
  close(fds[1]);
  // Read the first line: "pageturn serve: listening on http://127.0.0.1:PORT/ ...".
  std::string line;
  char c;
  while (read(fds[0], &c, 1) == 1 && c != '\n') line += c;
  out_fd_ = fds[0];  // kept open: a later write to stdout must not raise SIGPIPE
  const auto at = line.find("http://");
  const auto colon = at == std::string::npos ? at : line.find(':', at + 7);
  if (colon == std::string::npos) {
    kill(pid_, SIGKILL);
    waitpid(pid_, nullptr, 0);
    pid_ = -1;
    close(fds[0]);
    throw std::runtime_error("pageturn serve did not start: '" + line + "'");
  }
  port_ = static_cast<unsigned short>(std::atoi(line.c_str() + colon + 1));
}

ServeProcess::~ServeProcess() {
  if (out_fd_ >= 0) close(out_fd_);
  if (pid_ > 0) {
    kill(pid_, SIGKILL);
    waitpid(pid_, nullptr, 0);
  }
}

long ServeProcess::rss_kb() const {
  std::ifstream in("/proc/" + std::to_string(pid_) + "/status");
  std::string key;
  while (in >> key) {
    if (key == "VmRSS:") {
      long kb = 0;
      in >> kb;
      return kb;
    }
    std::getline(in, key);
  }
  return -1;
}

int ServeProcess::signal_and_wait(int signal, std::chrono::milliseconds limit,
                                  std::chrono::milliseconds* took) {
  const auto t0 = std::chrono::steady_clock::now();
  kill(pid_, signal);
  for (;;) {
    int status = 0;
    const pid_t r = waitpid(pid_, &status, WNOHANG);
    const auto now = std::chrono::steady_clock::now();
    if (took) *took = std::chrono::duration_cast<std::chrono::milliseconds>(now - t0);
    if (r == pid_) {
      pid_ = -1;
      return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    }
    if (now - t0 > limit) return -1;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
}

std::string gunzip(std::string_view gzip) {
  z_stream zs{};
  if (inflateInit2(&zs, 15 + 16) != Z_OK) throw std::runtime_error("inflateInit2");
  zs.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(gzip.data()));
  zs.avail_in = static_cast<uInt>(gzip.size());
  std::string out;
  char buf[65536];
  int status = Z_OK;
  while (status == Z_OK) {
    zs.next_out = reinterpret_cast<Bytef*>(buf);
    zs.avail_out = sizeof buf;
    status = inflate(&zs, Z_NO_FLUSH);
    out.append(buf, sizeof buf - zs.avail_out);
  }
  const bool whole = status == Z_STREAM_END && zs.avail_in == 0;
  inflateEnd(&zs);
  if (!whole) throw std::runtime_error("not one whole gzip stream");
  return out;
}

std::string grab(std::uint32_t seq, double x, double y, const char* corner) {
  protocol::Grab g;
  g.seq = seq;
  g.x = x;
  g.y = y;
  g.corner = std::string_view(corner) == "top" ? Corner::top : Corner::bottom;
  return protocol::to_json(g);
}

}  // namespace pageturn::test
