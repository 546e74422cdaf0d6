#pragma once
/// @file Test helpers for the server's integration tests, Beast kept inside
/// client.cpp: a WebSocket client over loopback, a raw HTTP request, and the real
/// `pageturn serve` as a child process.

#include <sys/types.h>

#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace pageturn::test {

struct Message {
  bool binary = false;
  std::string data;
  std::span<const std::uint8_t> bytes() const {
    return {reinterpret_cast<const std::uint8_t*>(data.data()), data.size()};
  }
};

/// A Beast WebSocket client. Every call fails the test's expectations through
/// exceptions (std::runtime_error), never hangs: reads have a timeout.
class WsClient {
 public:
  WsClient();
  ~WsClient();
  WsClient(const WsClient&) = delete;
  WsClient& operator=(const WsClient&) = delete;

  /// Connects to 127.0.0.1:port and upgrades @p target. @p receive_buffer > 0
  /// shrinks the socket's receive buffer (for the reader that never reads); a
  /// non-empty @p origin is sent as the Origin header, as a browser does. Throws
  /// when the upgrade is refused.
  void connect(unsigned short port, const std::string& target = "/ws", int receive_buffer = 0,
               const std::string& origin = "");
  void send_text(std::string_view text);
  void send_binary(std::span<const std::uint8_t> bytes);
  /// The next message, or nullopt when the server closed the connection (then
  /// close_code() tells the code) or nothing came within @p timeout.
  std::optional<Message> read(std::chrono::milliseconds timeout = std::chrono::seconds(10));
  /// The code of the server's close frame, or -1 before one arrived.
  int close_code() const;
  bool timed_out() const;
  void close();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

struct HttpReply {
  int status = 0;
  std::string head;  ///< status line and headers
  std::string body;
};
/// Sends @p raw (a complete HTTP/1.1 request) to 127.0.0.1:port and reads the
/// reply until the server closes (send "Connection: close"), at most 10 s
/// without a byte.
HttpReply http_raw(unsigned short port, const std::string& raw);
/// GET (or another method) of @p target with Connection: close.
HttpReply http_get(unsigned short port, const std::string& target,
                   const std::string& method = "GET");

/// `pageturn serve` as a child process on a free port.
class ServeProcess {
 public:
  /// Starts build/release/pageturn serve --port 0 @p args and waits for its
  /// "listening on" line.
  explicit ServeProcess(const std::vector<std::string>& args);
  ~ServeProcess();
  unsigned short port() const { return port_; }
  pid_t pid() const { return pid_; }
  /// Resident set size of the server in kB, from /proc/PID/status.
  long rss_kb() const;
  /// Sends @p signal and waits up to @p limit for the exit; returns the exit
  /// status (or -1 when it did not exit in time, then kills it), and in @p took
  /// the time it took.
  int signal_and_wait(int signal, std::chrono::milliseconds limit, std::chrono::milliseconds* took);

 private:
  pid_t pid_ = -1;
  unsigned short port_ = 0;
  int out_fd_ = -1;
};

/// Paths of the source and build trees (PAGETURN_SOURCE_DIR, PAGETURN_BINARY_DIR).
std::string source_dir();
std::string binary_dir();
/// Runs a command and returns its standard output (throws when it fails).
std::string run_command(const std::string& command);

/// The bytes of a gzip stream, decompressed with zlib (throws when it is not one).
std::string gunzip(std::string_view gzip);

/// The text of a grab message, as a client sends it; corner "bottom" or "top".
std::string grab(std::uint32_t seq, double x, double y, const char* corner = "bottom");

}  // namespace pageturn::test
