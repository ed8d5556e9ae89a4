#include "solver/io/atomic_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <string>

namespace io {

namespace {

[[noreturn]] void sys_fail(const std::filesystem::path& p, const std::string& what) {
  throw std::runtime_error(p.string() + ": " + what + ": " + std::strerror(errno));
}

void fsync_path(const std::filesystem::path& p, bool directory) {
  const int fd = ::open(p.c_str(), directory ? (O_RDONLY | O_DIRECTORY) : O_RDONLY);
  if (fd < 0) sys_fail(p, "cannot open for fsync");
  const int rc = ::fsync(fd);
  ::close(fd);
  if (rc != 0) sys_fail(p, "fsync failed");
}

/// Create (or truncate) `path` and write all of `bytes`; no fsync (write_atomic does it).
void write_file_bytes(const std::filesystem::path& path, std::span<const std::byte> bytes) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) sys_fail(path, "cannot create");
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      const int err = errno;
      ::close(fd);
      const std::string what = "write failed after " + std::to_string(done) + " of " +
                               std::to_string(bytes.size()) + " bytes";
      errno = err;
      sys_fail(path, what);
    }
    done += static_cast<std::size_t>(n);
  }
  if (::close(fd) != 0) sys_fail(path, "close failed");
}

}  // namespace

std::filesystem::path temporary_path(const std::filesystem::path& target) {
  std::filesystem::path tmp = target;
  tmp += ".tmp-" + std::to_string(::getpid());
  return tmp;
}

void write_atomic(const std::filesystem::path& target,
                  const std::function<void(const std::filesystem::path& tmp)>& writer) {
  const std::filesystem::path tmp = temporary_path(target);
  try {
    writer(tmp);
    fsync_path(tmp, false);
    if (::rename(tmp.c_str(), target.c_str()) != 0) sys_fail(target, "rename from " + tmp.string());
  } catch (...) {
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
    throw;
  }
  const std::filesystem::path dir =
      target.has_parent_path() ? target.parent_path() : std::filesystem::path(".");
  fsync_path(dir, true);
}

void write_text_atomic(const std::filesystem::path& target, std::string_view text) {
  write_bytes_atomic(target, std::as_bytes(std::span(text.data(), text.size())));
}

void write_bytes_atomic(const std::filesystem::path& target, std::span<const std::byte> bytes,
                        const std::function<void(const std::filesystem::path& tmp)>& verify) {
  write_atomic(target, [&](const std::filesystem::path& tmp) {
    write_file_bytes(tmp, bytes);
    if (verify) verify(tmp);
  });
}

}  // namespace io
