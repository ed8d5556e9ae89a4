#include "solver/io/hdf5.hpp"

#include <unistd.h>

#include <atomic>
#include <cmath>
#include <mutex>
#include <sstream>

#include "solver/io/atomic_file.hpp"

namespace io {

namespace {

template <class T>
struct TypeInfo;
template <>
struct TypeInfo<double> {
  static hid_t native() { return H5T_NATIVE_DOUBLE; }
  static constexpr H5T_class_t cls = H5T_FLOAT;
  static constexpr const char* name = "float64";
};
template <>
struct TypeInfo<std::int64_t> {
  static hid_t native() { return H5T_NATIVE_INT64; }
  static constexpr H5T_class_t cls = H5T_INTEGER;
  static constexpr const char* name = "int64";
};
template <>
struct TypeInfo<std::int32_t> {
  static hid_t native() { return H5T_NATIVE_INT32; }
  static constexpr H5T_class_t cls = H5T_INTEGER;
  static constexpr const char* name = "int32";
};
template <>
struct TypeInfo<std::uint8_t> {
  static hid_t native() { return H5T_NATIVE_UINT8; }
  static constexpr H5T_class_t cls = H5T_INTEGER;
  static constexpr const char* name = "uint8";
};

/// Innermost message of the current HDF5 error stack (then cleared), or "".
std::string hdf5_detail() {
  std::string msg;
  H5Ewalk2(
      H5E_DEFAULT, H5E_WALK_UPWARD,
      [](unsigned n, const H5E_error2_t* err, void* data) -> herr_t {
        auto* out = static_cast<std::string*>(data);
        if (n == 0 && err && err->desc) *out = err->desc;
        return 0;
      },
      &msg);
  H5Eclear2(H5E_DEFAULT);
  return msg;
}

std::string class_name(H5T_class_t c) {
  switch (c) {
    case H5T_INTEGER:
      return "integer";
    case H5T_FLOAT:
      return "float";
    case H5T_STRING:
      return "string";
    case H5T_COMPOUND:
      return "compound";
    case H5T_ENUM:
      return "enum";
    case H5T_ARRAY:
      return "array";
    default:
      return "class " + std::to_string(static_cast<int>(c));
  }
}

std::string shape_str(const std::vector<std::size_t>& s) {
  std::string out = "[";
  for (std::size_t i = 0; i < s.size(); ++i) out += (i ? ", " : "") + std::to_string(s[i]);
  return out + "]";
}

std::string expected_str(const std::vector<long>& s) {
  std::string out = "[";
  for (std::size_t i = 0; i < s.size(); ++i)
    out += (i ? ", " : "") + (s[i] < 0 ? std::string("any") : std::to_string(s[i]));
  return out + "]";
}

/// Largest dataset a reader accepts (elements): protects against absurd extents.
constexpr std::size_t max_elements = std::size_t{1} << 31;

/// Growth step of an in-memory file's buffer (bytes).
constexpr std::size_t in_memory_increment = std::size_t{1} << 20;

}  // namespace

void silence_hdf5_errors() {
  static std::once_flag once;
  std::call_once(once, [] { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); });
}

Handle& Handle::operator=(Handle&& o) noexcept {
  if (this != &o) {
    reset();
    m_id = o.m_id;
    m_close = o.m_close;
    o.m_id = H5I_INVALID_HID;
  }
  return *this;
}

void Handle::reset() {
  if (m_id >= 0 && m_close) m_close(m_id);
  m_id = H5I_INVALID_HID;
}

File::File(const std::filesystem::path& path, Mode) : m_name(path.string()) {
  silence_hdf5_errors();
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw Hdf5Error(m_name + ": file does not exist or is not a regular file");
  if (H5Fis_hdf5(m_name.c_str()) <= 0) {
    H5Eclear2(H5E_DEFAULT);
    throw Hdf5Error(m_name + ": not an HDF5 file");
  }
  const hid_t id = H5Fopen(m_name.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (id < 0) throw Hdf5Error(m_name + ": cannot open HDF5 file (" + hdf5_detail() + ")");
  m_file = Handle(id, H5Fclose);
}

File File::in_memory(const std::string& name) {
  silence_hdf5_errors();
  // libhdf5 identifies open core-driver files by name and first tries to open an existing file
  // of that name: give it one that is unique in the process and names no file on disk.
  static std::atomic<unsigned long> serial{0};
  const std::string internal =
      name + ".in-memory-" + std::to_string(::getpid()) + "-" + std::to_string(serial++);
  Handle fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
  if (!fapl.valid() || H5Pset_fapl_core(fapl.id(), in_memory_increment, 0) < 0)
    throw Hdf5Error(name + ": cannot set up an in-memory HDF5 file (" + hdf5_detail() + ")");
  const hid_t id = H5Fcreate(internal.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl.id());
  if (id < 0)
    throw Hdf5Error(name + ": cannot create an in-memory HDF5 file (" + hdf5_detail() + ")");
  return File(name, id);
}

FileImage File::image() {
  if (H5Fflush(m_file.id(), H5F_SCOPE_LOCAL) < 0)
    fail("file image", "cannot flush libhdf5's caches into it");
  const ssize_t size = H5Fget_file_image(m_file.id(), nullptr, 0);
  if (size < 0) fail("file image", "cannot get its size");
  FileImage img;
  img.size = static_cast<std::size_t>(size);
  img.data = std::make_unique_for_overwrite<std::byte[]>(img.size);
  if (H5Fget_file_image(m_file.id(), img.data.get(), img.size) != size)
    fail("file image", "cannot copy it");
  return img;
}

void write_hdf5_atomic(const std::filesystem::path& target, const std::function<void(File&)>& fill,
                       const std::function<void(const std::filesystem::path& tmp)>& verify) {
  FileImage img;
  {
    File f = File::in_memory(target.string());
    fill(f);
    img = f.image();
  }  // closed (its memory freed) before the write
  write_bytes_atomic(target, img.bytes(), verify);
}

File::~File() = default;

void File::fail(const std::string& path, const std::string& what) const {
  const std::string detail = hdf5_detail();
  throw Hdf5Error(m_name + ": " + path + ": " + what + (detail.empty() ? "" : " (" + detail + ")"));
}

bool File::exists(const std::string& path) const {
  if (path.empty() || path[0] != '/') return false;
  if (path == "/") return true;
  std::size_t pos = 1;
  while (true) {
    const std::size_t next = path.find('/', pos);
    const std::string prefix = path.substr(0, next);
    const htri_t e = H5Lexists(m_file.id(), prefix.c_str(), H5P_DEFAULT);
    if (e <= 0) {
      H5Eclear2(H5E_DEFAULT);
      return false;
    }
    if (next == std::string::npos) break;
    pos = next + 1;
  }
  const htri_t o = H5Oexists_by_name(m_file.id(), path.c_str(), H5P_DEFAULT);
  if (o <= 0) H5Eclear2(H5E_DEFAULT);
  return o > 0;
}

void File::create_group(const std::string& path) {
  if (path.empty() || path[0] != '/') fail("group " + path, "path must be absolute");
  if (exists(path)) return;
  Handle lcpl(H5Pcreate(H5P_LINK_CREATE), H5Pclose);
  H5Pset_create_intermediate_group(lcpl.id(), 1);
  Group g(H5Gcreate2(m_file.id(), path.c_str(), lcpl.id(), H5P_DEFAULT, H5P_DEFAULT), H5Gclose);
  if (!g.valid()) fail("group " + path, "cannot create group");
}

template <class T>
void File::write(const std::string& path, const std::vector<T>& data,
                 const std::vector<std::size_t>& shape) {
  const std::string where = "dataset " + path;
  if (path.empty() || path[0] != '/') fail(where, "path must be absolute");
  if (shape.empty() || shape.size() > 2) fail(where, "rank must be 1 or 2");
  std::size_t count = 1;
  for (auto s : shape) count *= s;
  if (count != data.size())
    fail(where, "data has " + std::to_string(data.size()) + " values, shape " + shape_str(shape) +
                    " needs " + std::to_string(count));
  if (exists(path)) fail(where, "already exists");
  std::vector<hsize_t> dims(shape.begin(), shape.end());
  Dataspace space(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), H5Sclose);
  if (!space.valid()) fail(where, "cannot create dataspace");
  Handle lcpl(H5Pcreate(H5P_LINK_CREATE), H5Pclose);
  H5Pset_create_intermediate_group(lcpl.id(), 1);
  Dataset ds(H5Dcreate2(m_file.id(), path.c_str(), TypeInfo<T>::native(), space.id(), lcpl.id(),
                        H5P_DEFAULT, H5P_DEFAULT),
             H5Dclose);
  if (!ds.valid()) fail(where, "cannot create dataset");
  if (count > 0 &&
      H5Dwrite(ds.id(), TypeInfo<T>::native(), H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()) < 0)
    fail(where, "write failed");
}

template <class T>
Array<T> File::read(const std::string& path, const std::vector<long>& shape,
                    bool require_finite) const {
  const std::string where = "dataset " + path;
  if (!exists(path)) fail(where, "missing");
  Dataset ds(H5Dopen2(m_file.id(), path.c_str(), H5P_DEFAULT), H5Dclose);
  if (!ds.valid()) fail(where, "is not a dataset");
  Handle type(H5Dget_type(ds.id()), H5Tclose);
  if (!type.valid()) fail(where, "cannot read the element type");
  const H5T_class_t cls = H5Tget_class(type.id());
  const std::size_t size = H5Tget_size(type.id());
  if (cls != TypeInfo<T>::cls)
    fail(where, "element type is " + class_name(cls) + " (" + std::to_string(size) +
                    " bytes), expected " + TypeInfo<T>::name);
  if constexpr (TypeInfo<T>::cls == H5T_INTEGER) {
    // Only conversions that cannot overflow: narrower or equal width, compatible sign.
    const bool is_signed = H5Tget_sign(type.id()) == H5T_SGN_2;
    const bool target_signed = std::is_signed_v<T>;
    const bool ok = target_signed ? (is_signed ? size <= sizeof(T) : size < sizeof(T))
                                  : (!is_signed && size <= sizeof(T));
    if (!ok)
      fail(where, std::string("element type is ") + (is_signed ? "signed" : "unsigned") + " " +
                      std::to_string(8 * size) + "-bit integer, which does not fit " +
                      TypeInfo<T>::name);
  }
  Dataspace space(H5Dget_space(ds.id()), H5Sclose);
  if (!space.valid()) fail(where, "cannot read the dataspace");
  if (H5Sget_simple_extent_type(space.id()) != H5S_SIMPLE)
    fail(where, "is scalar or empty-typed, expected an array");
  const int rank = H5Sget_simple_extent_ndims(space.id());
  if (rank < 1 || rank > 2) fail(where, "rank " + std::to_string(rank) + ", expected 1 or 2");
  hsize_t dims[2] = {0, 0};
  H5Sget_simple_extent_dims(space.id(), dims, nullptr);
  Array<T> out;
  out.shape.assign(dims, dims + rank);
  if (static_cast<std::size_t>(rank) != shape.size())
    fail(where, "rank " + std::to_string(rank) + " " + shape_str(out.shape) + ", expected rank " +
                    std::to_string(shape.size()) + " " + expected_str(shape));
  for (int a = 0; a < rank; ++a)
    if (shape[a] >= 0 && out.shape[a] != static_cast<std::size_t>(shape[a]))
      fail(where, "shape " + shape_str(out.shape) + ", expected " + expected_str(shape));
  std::size_t count = 1;
  for (auto s : out.shape) {
    if (s > max_elements || count * s > max_elements)
      fail(where, "shape " + shape_str(out.shape) + " exceeds the reader limit of " +
                      std::to_string(max_elements) + " elements");
    count *= s;
  }
  out.data.resize(count);
  if (count > 0 &&
      H5Dread(ds.id(), TypeInfo<T>::native(), H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data.data()) < 0)
    fail(where, "read failed");
  if constexpr (std::is_floating_point_v<T>) {
    if (require_finite)
      for (std::size_t i = 0; i < count; ++i)
        if (!std::isfinite(out.data[i])) {
          std::string idx(1, '[');
          idx += std::to_string(rank == 2 ? i / out.shape[1] : i);
          if (rank == 2) idx += ", " + std::to_string(i % out.shape[1]);
          idx += ']';
          std::ostringstream v;
          v << out.data[i];
          fail(where, "non-finite value " + v.str() + " at " + idx);
        }
  }
  return out;
}

void File::write_attribute(const std::string& object_path, const std::string& name,
                           const std::string& value) {
  const std::string where = "attribute " + object_path + "@" + name;
  if (!exists(object_path)) fail(where, "object missing");
  if (H5Aexists_by_name(m_file.id(), object_path.c_str(), name.c_str(), H5P_DEFAULT) > 0)
    H5Adelete_by_name(m_file.id(), object_path.c_str(), name.c_str(), H5P_DEFAULT);
  Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(type.id(), std::max<std::size_t>(value.size(), 1));
  H5Tset_strpad(type.id(), H5T_STR_NULLPAD);
  Dataspace space(H5Screate(H5S_SCALAR), H5Sclose);
  Handle attr(H5Acreate_by_name(m_file.id(), object_path.c_str(), name.c_str(), type.id(),
                                space.id(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
              H5Aclose);
  if (!attr.valid()) fail(where, "cannot create attribute");
  std::string buf = value.empty() ? std::string(1, '\0') : value;
  if (H5Awrite(attr.id(), type.id(), buf.data()) < 0) fail(where, "write failed");
}

std::string File::read_attribute(const std::string& object_path, const std::string& name) const {
  const std::string where = "attribute " + object_path + "@" + name;
  if (!exists(object_path)) fail(where, "object missing");
  if (H5Aexists_by_name(m_file.id(), object_path.c_str(), name.c_str(), H5P_DEFAULT) <= 0)
    fail(where, "missing");
  Handle attr(
      H5Aopen_by_name(m_file.id(), object_path.c_str(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT),
      H5Aclose);
  if (!attr.valid()) fail(where, "cannot open");
  Handle type(H5Aget_type(attr.id()), H5Tclose);
  if (H5Tget_class(type.id()) != H5T_STRING)
    fail(where, "type is " + class_name(H5Tget_class(type.id())) + ", expected string");
  Dataspace space(H5Aget_space(attr.id()), H5Sclose);
  if (H5Sget_simple_extent_npoints(space.id()) != 1) fail(where, "expected a single string");
  if (H5Tis_variable_str(type.id()) > 0) {
    Handle mem(H5Tcopy(H5T_C_S1), H5Tclose);
    H5Tset_size(mem.id(), H5T_VARIABLE);
    char* s = nullptr;
    if (H5Aread(attr.id(), mem.id(), &s) < 0) fail(where, "read failed");
    std::string out = s ? s : "";
    H5free_memory(s);
    return out;
  }
  const std::size_t size = H5Tget_size(type.id());
  if (size > (std::size_t{1} << 24)) fail(where, "string longer than 16 MiB");
  std::string buf(size, '\0');
  if (H5Aread(attr.id(), type.id(), buf.data()) < 0) fail(where, "read failed");
  buf.resize(buf.find('\0') == std::string::npos ? size : buf.find('\0'));
  return buf;
}

#define BF_IO_INSTANTIATE(T)                                              \
  template void File::write<T>(const std::string&, const std::vector<T>&, \
                               const std::vector<std::size_t>&);          \
  template Array<T> File::read<T>(const std::string&, const std::vector<long>&, bool) const;
BF_IO_INSTANTIATE(double)
BF_IO_INSTANTIATE(std::int64_t)
BF_IO_INSTANTIATE(std::int32_t)
BF_IO_INSTANTIATE(std::uint8_t)
#undef BF_IO_INSTANTIATE

}  // namespace io
