#pragma once
// A scratch directory removed with its contents when it goes out of scope,
// shared by the server-side tests that write cache files.

#include <unistd.h>

#include <filesystem>
#include <string>

namespace pageturn::test {

class TempDir {
 public:
  /// A fresh directory <tmp>/<prefix>-<pid>-<n>.
  explicit TempDir(const std::string& prefix) {
    path_ = std::filesystem::temp_directory_path() /
            (prefix + "-" + std::to_string(::getpid()) + "-" + std::to_string(next_++));
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
  static inline int next_ = 0;
};

}  // namespace pageturn::test
