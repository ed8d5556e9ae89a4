#pragma once
/// RAII wrappers over the HDF5 C API and validated dataset readers.
///
/// Every handle closes itself in its destructor. HDF5's automatic error printing is turned
/// off (once, on first use) and every failure becomes an io::Hdf5Error whose message reads
/// "FILE: dataset /path: what is wrong" (plus the innermost HDF5 error description when the
/// library reported one). Files are untrusted input: readers check presence, type class,
/// element size, rank, extents and (for floating point) finiteness before returning data.
///
/// Supported element types: double, std::int64_t, std::int32_t, std::uint8_t.
/// Datasets are 1-D or 2-D, row-major (C order), contiguous.
///
/// Writing: every HDF5 file is built in memory (File::in_memory: the core driver without a
/// backing store) and its image written by our own write(2) + fsync + rename path
/// (write_hdf5_atomic). libhdf5 thus never does file I/O that can fail part-way: a full disk is
/// an ordinary exception from the byte write, the in-memory file still closes cleanly, and the
/// previous file under the target name stays valid. (When libhdf5 wrote the file itself, a
/// failed write(2) left a half-closed file in its ID table, on which the library's shutdown at
/// exit crashed.) Reading opens the file on disk, read-only.
#include <hdf5.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace io {

class Hdf5Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Owning HDF5 identifier with a type-specific close function.
class Handle {
 public:
  using Closer = herr_t (*)(hid_t);
  Handle() = default;
  Handle(hid_t id, Closer close) : m_id(id), m_close(close) {}
  ~Handle() { reset(); }
  Handle(Handle&& o) noexcept : m_id(o.m_id), m_close(o.m_close) { o.m_id = H5I_INVALID_HID; }
  Handle& operator=(Handle&& o) noexcept;
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  hid_t id() const { return m_id; }
  bool valid() const { return m_id >= 0; }
  void reset();

 private:
  hid_t m_id = H5I_INVALID_HID;
  Closer m_close = nullptr;
};

/// The handle kinds; distinct types only to document intent.
struct Group : Handle {
  using Handle::Handle;
};
struct Dataset : Handle {
  using Handle::Handle;
};
struct Dataspace : Handle {
  using Handle::Handle;
};

/// A dataset read back from a file: values in row-major order and the extents.
template <class T>
struct Array {
  std::vector<T> data;
  std::vector<std::size_t> shape;  ///< rank 1 or 2
  std::size_t rows() const { return shape.empty() ? 0 : shape[0]; }
  std::size_t cols() const { return shape.size() < 2 ? 1 : shape[1]; }
};

/// The bytes of a complete HDF5 file, as File::image returns them.
struct FileImage {
  std::unique_ptr<std::byte[]> data;  ///< `size` bytes (not zero-filled before the copy)
  std::size_t size = 0;
  std::span<const std::byte> bytes() const { return {data.get(), size}; }
};

/// Expected extent along one axis: `any` or an exact value.
inline constexpr long any_extent = -1;

class File {
 public:
  enum class Mode { read };
  /// Open an existing file on disk read-only. Throws Hdf5Error naming the file when it does
  /// not exist, is not an HDF5 file or cannot be opened.
  File(const std::filesystem::path& path, Mode mode);
  /// A new, empty file in memory (core driver, no backing store: nothing is ever written to
  /// disk by libhdf5). `name` appears in error messages only: normally the path the image will
  /// be written to. Throws Hdf5Error naming it when libhdf5 cannot create the file.
  static File in_memory(const std::string& name);
  File(File&&) noexcept = default;
  File& operator=(File&&) noexcept = default;
  ~File();

  const std::string& name() const { return m_name; }
  hid_t id() const { return m_file.id(); }

  /// Create a group (intermediate groups included); no-op when it exists.
  void create_group(const std::string& path);
  /// True when an object (group or dataset) exists at the absolute path.
  bool exists(const std::string& path) const;

  /// Write a dataset of rank shape.size() (1 or 2); data.size() must equal the product of
  /// the extents. Intermediate groups are created. Overwriting an existing path throws.
  template <class T>
  void write(const std::string& path, const std::vector<T>& data,
             const std::vector<std::size_t>& shape);
  /// 1-D convenience.
  template <class T>
  void write(const std::string& path, const std::vector<T>& data) {
    write(path, data, {data.size()});
  }

  /// Read a dataset of element type T. `shape` gives the expected rank and extents
  /// (any_extent for free axes); every check failure throws Hdf5Error with
  /// "FILE: dataset /path: ...". For double, non-finite values are rejected when
  /// `require_finite` (the first offending index is named).
  template <class T>
  Array<T> read(const std::string& path, const std::vector<long>& shape,
                bool require_finite = true) const;

  /// String attribute on the object at `object_path` ("/" for the file root). Overwrites.
  void write_attribute(const std::string& object_path, const std::string& name,
                       const std::string& value);
  /// Read a string attribute; throws Hdf5Error when missing or not a string.
  std::string read_attribute(const std::string& object_path, const std::string& name) const;

  /// The bytes of the complete file as it would be on disk (flushes libhdf5's caches into the
  /// file first). Throws Hdf5Error naming the file when libhdf5 cannot produce the image.
  FileImage image();

 private:
  File(std::string name, hid_t id) : m_name(std::move(name)), m_file(id, H5Fclose) {}
  [[noreturn]] void fail(const std::string& path, const std::string& what) const;
  std::string m_name;
  Handle m_file;
};

/// Write an HDF5 file to `target` atomically: `fill` builds it in a File::in_memory named
/// `target`, then its image is written with write_bytes_atomic (temporary file in the target's
/// directory, fsync, rename); `verify(tmp)`, when given, runs on the complete temporary file
/// before the rename. Exceptions from `fill` (Hdf5Error "TARGET: dataset /path: ...") and
/// `verify` propagate; a failed write throws std::runtime_error "TARGET.tmp-PID: write failed
/// after N of M bytes: REASON". On every failure `target` is untouched and no temporary remains.
void write_hdf5_atomic(const std::filesystem::path& target, const std::function<void(File&)>& fill,
                       const std::function<void(const std::filesystem::path& tmp)>& verify = {});

/// Turn off HDF5's automatic error printing (idempotent; called by File).
void silence_hdf5_errors();

}  // namespace io
