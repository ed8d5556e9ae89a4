#pragma once
// Test helpers for writes that fail part-way (a full disk, simulated with RLIMIT_FSIZE).
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>

#include <cstdlib>
#include <filesystem>
#include <functional>
#include <system_error>

namespace io_test {

/// While alive, write(2) past `bytes` in any file fails with EFBIG, as on a full disk: lowers
/// RLIMIT_FSIZE and ignores SIGXFSZ (which would otherwise kill the process). Restores both.
class FileSizeLimit {
 public:
  explicit FileSizeLimit(rlim_t bytes) {
    m_ok = ::getrlimit(RLIMIT_FSIZE, &m_saved) == 0;
    m_old_handler = ::signal(SIGXFSZ, SIG_IGN);
    struct rlimit lim = m_saved;
    lim.rlim_cur = bytes;
    m_ok = m_ok && ::setrlimit(RLIMIT_FSIZE, &lim) == 0;
  }
  ~FileSizeLimit() {
    ::setrlimit(RLIMIT_FSIZE, &m_saved);
    ::signal(SIGXFSZ, m_old_handler);
  }
  FileSizeLimit(const FileSizeLimit&) = delete;
  FileSizeLimit& operator=(const FileSizeLimit&) = delete;
  /// False when the limit could not be set (the test should then fail, not pass vacuously).
  bool ok() const { return m_ok; }

 private:
  struct rlimit m_saved {};
  void (*m_old_handler)(int) = SIG_DFL;
  bool m_ok = false;
};

/// Runs `body` (which checks with EXPECT_*/ASSERT_*) in a child process that then leaves
/// through exit(3), so that every atexit handler runs, libhdf5's library shutdown among them
/// (a half-closed HDF5 file makes it crash there). Expects the child to exit with code 0: no
/// crash and no failed check. `dir` (the test's scratch directory) is removed by the child,
/// whose own destructors do not run.
inline void expect_clean_exit(const std::filesystem::path& dir, const std::function<void()>& body) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_EXIT(
      {
        body();
        std::error_code ec;
        std::filesystem::remove_all(dir, ec);
        std::exit(::testing::Test::HasFailure() ? 1 : 0);
      },
      ::testing::ExitedWithCode(0), "");
}

}  // namespace io_test
