// Fuzz harness: checkpoint validation (issue 7).
//
// Starts from a valid small checkpoint (a 3 x 2 mixed rectangle mesh, 5 variables, BDF2 levels,
// a controller, a 10-value preconditioner matrix), encoded by io::encode_checkpoint into its
// datasets. The input is decoded as a list of mutations of those datasets (at most 16; each is
// an opcode byte and its operands):
//   0 set one value (raw 8 bytes)       1 set one value to a special (NaN, inf, -0, ...)
//   2 new rank and extents              3 new element type: float64, int64, uint8 or int32
//   4 drop the dataset                  5 move it to another dataset's path or a new path
//   6 swap the contents of two          7 fill with one value
//   8 replace it by an empty group
// The mutated datasets are written with io::File (the HDF5 layer of the checkpoint writer) into
// a valid HDF5 file in /dev/shm (or the temp directory) and read back with io::read_checkpoint
// and with io::load_checkpoint.
//
// Contract checked: the only exception is io::CheckpointError; read_checkpoint and
// load_checkpoint + validate_checkpoint give the same verdict and the same checkpoint; a
// checkpoint that reads passes io::validate_checkpoint and survives write_checkpoint +
// read_checkpoint unchanged (bit for bit). Anything else aborts, which libFuzzer records as a
// crash.
#include "solver/io/checkpoint.hpp"

#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <limits>
#include <optional>
#include <string>

#include "mesh/structured.hpp"
#include "solver/io/hdf5.hpp"

namespace fs = std::filesystem;
using io::CheckpointDataset;
using Type = CheckpointDataset::Type;

namespace {

[[noreturn]] void contract_violation(const std::string& what, const std::string& detail) {
  std::fprintf(stderr, "fuzz_checkpoint: %s: %s\n", what.c_str(), detail.c_str());
  std::abort();
}

/// The files of this process, removed at exit (outlives the handler: constructed before main).
fs::path g_files[2];

struct Base {
  io::CheckpointExpectations expected;
  std::vector<CheckpointDataset> datasets;
  fs::path file, file2;
};

const Base& base() {
  static const Base b = [] {
    mesh::RectangleSpec spec;
    spec.nx = 3;
    spec.ny = 2;
    spec.pattern = mesh::CellPattern::mixed;
    const mesh::Mesh2D m = mesh::rectangle(spec);
    constexpr int nv = 5;
    io::Checkpoint ck;
    ck.code_version = "fuzz";
    ck.config_toml = "[case]\nname = \"fuzz\"\nmode = \"unsteady\"\n";
    ck.mesh_hash = m.hash();
    ck.case_hash = 42;
    ck.step = ck.levels.step = 10;
    ck.time = ck.levels.time = 0.3;
    auto& lv = ck.levels;
    lv.U = Eigen::VectorXd::LinSpaced(m.n_cells() * nv, 0.5, 2.5);
    lv.U_previous = lv.U * 0.99;
    lv.x = lv.x_previous = m.nodes;
    lv.area_previous = m.cell_area;
    lv.swept_previous.assign(m.n_faces(), 1e-4);
    lv.has_previous = true;
    lv.dt_previous = 0.03;
    ck.has_controller = true;
    ck.controller_config_hash = 0x8000000000000001ull;
    ck.controller_reals = {1.0, -2.0, 3.5};
    ck.controller_ints = {4, 5};
    ck.u_current = 0.1;
    ck.u_next = 0.2;
    ck.next_sample_time = 0.36;
    ck.sample_index = 5;
    ck.extra_reals = {0.5};
    ck.extra_ints = {1};
    ck.policy_reals = {2.0};
    ck.policy_ints = {3};
    ck.preconditioner = {1.0, 0.5, -0.25, 2.0, 4.0, 1e-3, 7.0, 0.0, -1.0, 3.0};
    Base out;
    out.expected.n_cells = m.n_cells();
    out.expected.n_nodes = m.n_nodes();
    out.expected.n_faces = m.n_faces();
    out.expected.n_var = nv;
    out.expected.mesh_hash = m.hash();
    out.expected.case_hash = ck.case_hash;
    out.expected.preconditioner_values = ck.preconditioner.size();
    io::validate_checkpoint(ck, out.expected, "base");
    out.datasets = io::encode_checkpoint(ck);
    std::error_code ec;
    const fs::path dir = fs::is_directory("/dev/shm", ec) && ::access("/dev/shm", W_OK) == 0
                             ? fs::path("/dev/shm")
                             : fs::temp_directory_path();
    const std::string stem = "bleedfoil_fuzz_checkpoint_" + std::to_string(::getpid());
    out.file = dir / (stem + ".h5");
    out.file2 = dir / (stem + "_rewrite.h5");
    g_files[0] = out.file;
    g_files[1] = out.file2;
    std::atexit([] {
      std::error_code ignored;
      for (const fs::path& f : g_files) fs::remove(f, ignored);
    });
    return out;
  }();
  return b;
}

/// One object of the mutated file: a dataset as io::CheckpointDataset holds it, stored with its
/// type, as int32 (the int64 values, narrowed modulo 2^32) or replaced by an empty group.
struct Object {
  enum class Store { typed, int32, group };
  CheckpointDataset d;
  Store store = Store::typed;
};

/// Writes `objects` to a new HDF5 file `path`. Throws io::Hdf5Error for a layout HDF5 cannot hold
/// (e.g. a dataset below a dataset).
void write_objects(const fs::path& path, const std::vector<Object>& objects) {
  io::write_hdf5_atomic(path, [&](io::File& f) {
    for (const Object& o : objects) {
      const CheckpointDataset& d = o.d;
      if (o.store == Object::Store::group) {
        f.create_group(d.path);
      } else if (o.store == Object::Store::int32) {
        f.write(d.path, std::vector<std::int32_t>(d.ints.begin(), d.ints.end()), d.shape);
      } else if (d.type == Type::float64) {
        f.write(d.path, d.reals, d.shape);
      } else if (d.type == Type::int64) {
        f.write(d.path, d.ints, d.shape);
      } else {
        f.write(d.path, d.bytes, d.shape);
      }
    }
  });
}

/// Consumes the fuzz input; reads past the end give zeros.
struct Input {
  const std::uint8_t* p;
  std::size_t n;
  bool done() const { return n == 0; }
  std::uint8_t byte() {
    if (n == 0) return 0;
    --n;
    return *p++;
  }
  std::uint64_t u64() {
    std::uint64_t v = 0;
    for (int i = 0; i < 8; ++i) v = (v << 8) | byte();
    return v;
  }
  std::size_t index(std::size_t size) {
    const std::size_t v = (std::size_t{byte()} << 8) | byte();
    return size == 0 ? 0 : v % size;
  }
};

std::size_t count(const CheckpointDataset& d) {
  switch (d.type) {
    case Type::float64:
      return d.reals.size();
    case Type::int64:
      return d.ints.size();
    case Type::uint8:
      return d.bytes.size();
  }
  return 0;
}

/// Value at i as a double / an int64 (conversions that are always defined).
double as_real(const CheckpointDataset& d, std::size_t i) {
  switch (d.type) {
    case Type::float64:
      return d.reals[i];
    case Type::int64:
      return static_cast<double>(d.ints[i]);
    case Type::uint8:
      return d.bytes[i];
  }
  return 0.0;
}
std::int64_t to_int(double v) {
  return std::isfinite(v) && std::abs(v) < 9.2e18 ? static_cast<std::int64_t>(v) : 0;
}

void set_value(CheckpointDataset& d, std::size_t i, double real, std::int64_t integer) {
  switch (d.type) {
    case Type::float64:
      d.reals[i] = real;
      break;
    case Type::int64:
      d.ints[i] = integer;
      break;
    case Type::uint8:
      d.bytes[i] = static_cast<std::uint8_t>(integer);
      break;
  }
}

void resize(CheckpointDataset& d, std::size_t n, double fill) {
  d.reals.resize(d.type == Type::float64 ? n : 0, fill);
  d.ints.resize(d.type == Type::int64 ? n : 0, to_int(fill));
  d.bytes.resize(d.type == Type::uint8 ? n : 0, static_cast<std::uint8_t>(to_int(fill)));
}

void retype(CheckpointDataset& d, Type t) {
  const std::size_t n = count(d);
  std::vector<double> v(n);
  for (std::size_t i = 0; i < n; ++i) v[i] = as_real(d, i);
  d.type = t;
  resize(d, 0, 0.0);
  resize(d, n, 0.0);
  for (std::size_t i = 0; i < n; ++i) set_value(d, i, v[i], to_int(v[i]));
}

void mutate(std::vector<Object>& ds, Input& in) {
  static const double specials[] = {std::numeric_limits<double>::quiet_NaN(),
                                    std::numeric_limits<double>::infinity(),
                                    -std::numeric_limits<double>::infinity(),
                                    -0.0,
                                    std::numeric_limits<double>::denorm_min(),
                                    -1.0,
                                    0.0,
                                    1e308,
                                    2.0,
                                    255.0};
  static const std::int64_t int_specials[] = {std::numeric_limits<std::int64_t>::min(),
                                              std::numeric_limits<std::int64_t>::max(),
                                              -1,
                                              0,
                                              1,
                                              2,
                                              255,
                                              256};
  const std::uint8_t op = in.byte() % 9;
  if (ds.empty()) return;
  Object& obj = ds[in.byte() % ds.size()];
  CheckpointDataset& d = obj.d;
  switch (op) {
    case 0: {
      const std::size_t i = in.index(count(d));
      const std::uint64_t raw = in.u64();
      double real;
      std::memcpy(&real, &raw, sizeof real);
      if (count(d) > 0) set_value(d, i, real, static_cast<std::int64_t>(raw));
      break;
    }
    case 1: {
      const std::size_t i = in.index(count(d));
      const std::uint8_t k = in.byte();
      if (count(d) > 0) set_value(d, i, specials[k % 10], int_specials[k % 8]);
      break;
    }
    case 2: {
      const int rank = 1 + (in.byte() & 1);
      std::vector<std::size_t> shape;
      std::size_t total = 1;
      for (int a = 0; a < rank; ++a) {
        // Small absolute extents or the current extent moved by -128..127.
        const std::uint8_t mode = in.byte();
        const long cur =
            d.shape.size() > static_cast<std::size_t>(a) ? static_cast<long>(d.shape[a]) : 1;
        const long e = (mode & 1) ? static_cast<long>(in.byte() % 8)
                                  : std::max(0L, cur + static_cast<std::int8_t>(in.byte()));
        shape.push_back(static_cast<std::size_t>(e));
        total *= static_cast<std::size_t>(e);
      }
      d.shape = shape;
      resize(d, total, 1.0);
      break;
    }
    case 3: {
      const std::uint8_t t = in.byte() % 4;
      retype(d, t == 3 ? Type::int64 : static_cast<Type>(t));
      obj.store = t == 3 ? Object::Store::int32 : Object::Store::typed;
      break;
    }
    case 4:
      ds.erase(ds.begin() + (&obj - ds.data()));
      break;
    case 5: {
      const std::uint8_t k = in.byte();
      static const char* fresh[] = {"/extra", "/levels/extra", "/levels", "/levels/U/inner"};
      const std::string to = (k & 0x80) ? fresh[k % 4] : ds[k % ds.size()].d.path;
      const std::string from = d.path;
      if (to == from) break;
      for (std::size_t i = 0; i < ds.size(); ++i)
        if (ds[i].d.path == to) {
          ds.erase(ds.begin() + static_cast<long>(i));
          break;
        }
      for (auto& x : ds)
        if (x.d.path == from) {
          x.d.path = to;
          break;
        }
      break;
    }
    case 6: {
      Object& other = ds[in.byte() % ds.size()];
      CheckpointDataset& o = other.d;
      std::swap(obj.store, other.store);
      std::swap(d.type, o.type);
      std::swap(d.shape, o.shape);
      std::swap(d.reals, o.reals);
      std::swap(d.ints, o.ints);
      std::swap(d.bytes, o.bytes);
      break;
    }
    case 7: {
      const double v = specials[in.byte() % 10];
      for (std::size_t i = 0; i < count(d); ++i) set_value(d, i, v, to_int(v));
      break;
    }
    case 8:
      obj.store = Object::Store::group;
      break;
  }
}

bool same_datasets(const std::vector<CheckpointDataset>& a,
                   const std::vector<CheckpointDataset>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const auto& x = a[i];
    const auto& y = b[i];
    if (x.path != y.path || x.type != y.type || x.shape != y.shape || x.ints != y.ints ||
        x.bytes != y.bytes || x.reals.size() != y.reals.size())
      return false;
    if (!x.reals.empty() &&
        std::memcmp(x.reals.data(), y.reals.data(), x.reals.size() * sizeof(double)) != 0)
      return false;
  }
  return true;
}

/// Runs `read` and returns its checkpoint, or nothing with the CheckpointError's message in
/// `refused`; any other exception is a contract violation.
template <class Read>
std::optional<io::Checkpoint> attempt(const char* what, Read&& read, std::string& refused) {
  try {
    return read();
  } catch (const io::CheckpointError& e) {
    refused = e.what();
  } catch (const std::exception& e) {
    contract_violation(std::string(what) + ": exception other than io::CheckpointError", e.what());
  }
  return std::nullopt;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const Base& b = base();
  std::vector<Object> objects;
  for (const CheckpointDataset& d : b.datasets) objects.push_back({d});
  Input in{data, size};
  for (int k = 0; k < 16 && !in.done(); ++k) mutate(objects, in);
  try {
    write_objects(b.file, objects);
  } catch (const io::Hdf5Error&) {
    return 0;  // a layout HDF5 cannot hold (e.g. a dataset below a dataset)
  }
  // read_checkpoint (extents checked against the case before allocation) and load_checkpoint
  // (structure only) + validate_checkpoint must agree: same verdict, same checkpoint.
  std::string refused, refused_loose;
  const std::optional<io::Checkpoint> ck = attempt(
      "read_checkpoint", [&] { return io::read_checkpoint(b.file, b.expected); }, refused);
  const std::optional<io::Checkpoint> loose = attempt(
      "load_checkpoint + validate_checkpoint",
      [&] {
        io::Checkpoint c = io::load_checkpoint(b.file);
        io::validate_checkpoint(c, b.expected, b.file.string());
        return c;
      },
      refused_loose);
  if (ck.has_value() != loose.has_value())
    contract_violation(
        "read_checkpoint and load_checkpoint + validate_checkpoint disagree",
        "read_checkpoint: " + (ck ? std::string("accepted") : refused) +
            "; load + validate: " + (loose ? std::string("accepted") : refused_loose));
  if (!ck) return 0;
  if (!same_datasets(io::encode_checkpoint(*ck), io::encode_checkpoint(*loose)))
    contract_violation("read_checkpoint and load_checkpoint give different checkpoints",
                       b.file.string());
  try {
    io::validate_checkpoint(*ck, b.expected, "read back");
    io::write_checkpoint(b.file2, *ck);
    const io::Checkpoint again = io::read_checkpoint(b.file2, b.expected);
    if (!same_datasets(io::encode_checkpoint(*ck), io::encode_checkpoint(again)))
      contract_violation("write + read changed an accepted checkpoint", b.file2.string());
  } catch (const std::exception& e) {
    contract_violation("an accepted checkpoint does not survive validation/rewrite", e.what());
  }
  return 0;
}
