#pragma once
// A scratch directory for the io tests, removed (with its permissions restored) at scope exit.
#include <unistd.h>

#include <filesystem>
#include <string>
#include <system_error>

namespace io_test {

struct TempDir {
  std::filesystem::path path;
  /// /tmp/bleedfoil_<prefix>_<pid>_<name>, emptied first.
  TempDir(const std::string& prefix, const std::string& name)
      : path(std::filesystem::temp_directory_path() /
             ("bleedfoil_" + prefix + "_" + std::to_string(::getpid()) + "_" + name)) {
    std::filesystem::remove_all(path);
    std::filesystem::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::permissions(path, std::filesystem::perms::owner_all,
                                 std::filesystem::perm_options::add, ec);
    std::filesystem::remove_all(path, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
};

}  // namespace io_test
