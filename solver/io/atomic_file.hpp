#pragma once
/// Atomic replacement of files (HDF5 images of checkpoints, meshes and fields; XDMF indices;
/// CSV surfaces).
///
/// The content is written to "<target>.tmp-<pid>" in the target's directory, flushed to
/// disk (fsync), then renamed over the target (rename(2) is atomic within a file system)
/// and the directory is fsync'ed. A reader therefore sees either the old or the new file,
/// never a partial one. On any failure the temporary file is removed and the error is
/// rethrown; the target is left untouched.
#include <cstddef>
#include <filesystem>
#include <functional>
#include <span>
#include <string_view>

namespace io {

/// Temporary name used for `target`: "<target>.tmp-<pid>".
std::filesystem::path temporary_path(const std::filesystem::path& target);

/// Calls `writer(tmp)` which must create and close the file `tmp`; then fsync + rename.
/// Throws std::runtime_error naming the target on I/O errors (writer exceptions propagate).
void write_atomic(const std::filesystem::path& target,
                  const std::function<void(const std::filesystem::path& tmp)>& writer);

/// Atomically replace `target` with `text`.
void write_text_atomic(const std::filesystem::path& target, std::string_view text);

/// Atomically replace `target` with `bytes`; `verify(tmp)`, when given, runs on the complete,
/// closed temporary file before the fsync and the rename (its exceptions propagate; the target
/// is then untouched). The bytes are written with write(2), short writes and EINTR retried; a
/// failure throws std::runtime_error "TMP: write failed after N of M bytes: REASON" (ENOSPC,
/// EFBIG, EIO, ...), "TMP: cannot create: REASON" or "TMP: close failed: REASON", where TMP
/// is temporary_path(target).
void write_bytes_atomic(const std::filesystem::path& target, std::span<const std::byte> bytes,
                        const std::function<void(const std::filesystem::path& tmp)>& verify = {});

}  // namespace io
