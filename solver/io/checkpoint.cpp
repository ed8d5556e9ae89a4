#include "solver/io/checkpoint.hpp"

#include <fmt/format.h>

#include <bit>
#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <sstream>

#include "solver/io/hdf5.hpp"

namespace io {

namespace fs = std::filesystem;

static_assert(sizeof(long) == sizeof(std::int64_t), "step counters are stored as int64");

namespace {

// --- dataset paths -------------------------------------------------------------------------
constexpr const char* p_version = "/format_version";
constexpr const char* p_code_version = "/meta/code_version";
constexpr const char* p_config = "/meta/config_toml";
constexpr const char* p_mesh_hash = "/meta/mesh_hash";
constexpr const char* p_case_hash = "/meta/case_hash";
constexpr const char* p_step = "/state/step";
constexpr const char* p_time = "/state/time";
constexpr const char* p_has_previous = "/levels/has_previous";
constexpr const char* p_dt_previous = "/levels/dt_previous";
constexpr const char* p_U = "/levels/U";
constexpr const char* p_U_previous = "/levels/U_previous";
constexpr const char* p_x = "/levels/x";
constexpr const char* p_x_previous = "/levels/x_previous";
constexpr const char* p_area_previous = "/levels/area_previous";
constexpr const char* p_swept_previous = "/levels/swept_previous";
constexpr const char* p_ctl_present = "/controller/present";
constexpr const char* p_ctl_hash = "/controller/config_hash";
constexpr const char* p_ctl_reals = "/controller/reals";
constexpr const char* p_ctl_ints = "/controller/ints";
constexpr const char* p_u_current = "/loop/u_current";
constexpr const char* p_u_next = "/loop/u_next";
constexpr const char* p_next_sample = "/loop/next_sample_time";
constexpr const char* p_sample_index = "/loop/sample_index";
constexpr const char* p_extra_reals = "/loop/extra_reals";
constexpr const char* p_extra_ints = "/loop/extra_ints";
constexpr const char* p_policy_reals = "/policy/reals";
constexpr const char* p_policy_ints = "/policy/ints";
constexpr const char* p_preconditioner = "/policy/preconditioner";

std::string hex(std::uint64_t h) {
  return fmt::format("{:016x}", h);
}

std::string num(double v) {
  std::ostringstream s;
  s.precision(17);
  s << v;
  return s.str();
}

/// Builds "FILE: dataset /path: what" errors.
struct Reporter {
  std::string file;
  [[noreturn]] void fail(const std::string& path, const std::string& what) const {
    throw CheckpointError(file + ": dataset " + path + ": " + what);
  }
};

// --- encoding ------------------------------------------------------------------------------

CheckpointDataset f64(const char* path, std::vector<double> v, std::vector<std::size_t> shape) {
  CheckpointDataset d;
  d.path = path;
  d.type = CheckpointDataset::Type::float64;
  d.shape = std::move(shape);
  d.reals = std::move(v);
  return d;
}
CheckpointDataset f64(const char* path, std::vector<double> v) {
  const std::size_t n = v.size();
  return f64(path, std::move(v), {n});
}
CheckpointDataset i64(const char* path, std::vector<std::int64_t> v) {
  CheckpointDataset d;
  d.path = path;
  d.type = CheckpointDataset::Type::int64;
  d.shape = {v.size()};
  d.ints = std::move(v);
  return d;
}
CheckpointDataset u8(const char* path, std::vector<std::uint8_t> v) {
  CheckpointDataset d;
  d.path = path;
  d.type = CheckpointDataset::Type::uint8;
  d.shape = {v.size()};
  d.bytes = std::move(v);
  return d;
}
CheckpointDataset text(const char* path, const std::string& s) {
  return u8(path, std::vector<std::uint8_t>(s.begin(), s.end()));
}
std::vector<double> xy(const std::vector<mesh::Vec2>& p) {
  std::vector<double> out;
  out.reserve(2 * p.size());
  for (const auto& q : p) {
    out.push_back(q.x());
    out.push_back(q.y());
  }
  return out;
}

// --- decoding ------------------------------------------------------------------------------

/// Allowed first extent of a dataset: exactly `n` (or also `alt`), or at most `max`.
struct Extent {
  long n = -1;    ///< exact extent; -1 = free
  long alt = -1;  ///< a second accepted exact extent (0 for "empty or n"); -1 = none
  std::size_t max = std::numeric_limits<std::size_t>::max();
  static Extent exactly(long n) { return {n, -1, 0}; }
  static Extent empty_or(long n) { return {n, 0, 0}; }
  static Extent at_most(std::size_t m) { return {-1, -1, m}; }
  static Extent free() { return {}; }
};

/// Runs `fn`, turning an Hdf5Error into a CheckpointError with the same message.
template <class Fn>
auto wrap(Fn&& fn) {
  try {
    return fn();
  } catch (const Hdf5Error& e) {
    throw CheckpointError(e.what());
  }
}

class Reader {
 public:
  Reader(const fs::path& path) : m_rep{path.string()}, m_file(open(path)) {}

  const Reporter& rep() const { return m_rep; }
  bool exists(const std::string& path) const { return m_file.exists(path); }

  /// Checks the first extent of a simple rank-`rank` dataset against `e` before anything is
  /// allocated; other problems (missing, type, rank) are left to File::read.
  void precheck(const std::string& path, int rank, const Extent& e) const {
    if (!m_file.exists(path)) return;
    Handle ds(H5Dopen2(m_file.id(), path.c_str(), H5P_DEFAULT), H5Dclose);
    if (!ds.valid()) {
      H5Eclear2(H5E_DEFAULT);
      return;
    }
    Handle space(H5Dget_space(ds.id()), H5Sclose);
    if (!space.valid() || H5Sget_simple_extent_type(space.id()) != H5S_SIMPLE ||
        H5Sget_simple_extent_ndims(space.id()) != rank) {
      H5Eclear2(H5E_DEFAULT);
      return;
    }
    hsize_t dims[2] = {0, 0};
    H5Sget_simple_extent_dims(space.id(), dims, nullptr);
    const hsize_t d = dims[0];
    std::string shape = "[" + std::to_string(d) + (rank == 2 ? ", " + std::to_string(dims[1]) : "");
    shape += "]";
    const std::string tail = rank == 2 ? ", 2]" : "]";
    if (e.n >= 0) {
      if (d == static_cast<hsize_t>(e.n) || (e.alt >= 0 && d == static_cast<hsize_t>(e.alt)))
        return;
      m_rep.fail(path, "shape " + shape + ", expected [" + std::to_string(e.n) + tail +
                           (e.alt >= 0 ? " or [" + std::to_string(e.alt) + tail : ""));
    }
    if (d > e.max)
      m_rep.fail(
          path, "shape " + shape + ": more than the limit of " + std::to_string(e.max) + " values");
  }

  std::vector<double> reals(const std::string& path, const Extent& e = Extent::free()) const {
    precheck(path, 1, e);
    return wrap([&] { return m_file.read<double>(path, {e.n >= 0 && e.alt < 0 ? e.n : -1}).data; });
  }
  std::vector<std::int64_t> ints(const std::string& path, const Extent& e = Extent::free()) const {
    precheck(path, 1, e);
    return wrap(
        [&] { return m_file.read<std::int64_t>(path, {e.n >= 0 && e.alt < 0 ? e.n : -1}).data; });
  }
  std::vector<mesh::Vec2> points(const std::string& path, const Extent& e) const {
    precheck(path, 2, e);
    const auto a = wrap([&] {
      return m_file.read<double>(path, {e.n >= 0 && e.alt < 0 ? e.n : -1, 2});
    });
    std::vector<mesh::Vec2> out(a.rows());
    for (std::size_t i = 0; i < a.rows(); ++i)
      out[i] = mesh::Vec2(a.data[2 * i], a.data[2 * i + 1]);
    return out;
  }
  std::string string(const std::string& path, std::size_t max) const {
    precheck(path, 1, Extent::at_most(max));
    const auto b = wrap([&] { return m_file.read<std::uint8_t>(path, {-1}).data; });
    return std::string(b.begin(), b.end());
  }
  double real(const std::string& path) const { return reals(path, Extent::exactly(1))[0]; }
  std::int64_t integer(const std::string& path) const { return ints(path, Extent::exactly(1))[0]; }
  bool flag(const std::string& path) const {
    precheck(path, 1, Extent::exactly(1));
    const auto b = wrap([&] { return m_file.read<std::uint8_t>(path, {1}).data; });
    if (b[0] > 1) m_rep.fail(path, "value " + std::to_string(b[0]) + ", expected 0 or 1");
    return b[0] == 1;
  }
  std::uint64_t hash(const std::string& path) const {
    return std::bit_cast<std::uint64_t>(integer(path));
  }

 private:
  static File open(const fs::path& path) {
    try {
      return File(path, File::Mode::read);
    } catch (const Hdf5Error& e) {
      throw CheckpointError(std::string(e.what()) + " (cannot read it as a checkpoint)");
    }
  }
  Reporter m_rep;
  File m_file;
};

void check_format_version(const Reporter& r, std::int64_t v) {
  if (v == checkpoint_format_version) return;
  const std::string reads =
      "this build reads format version " + std::to_string(checkpoint_format_version) + " only";
  if (v > checkpoint_format_version)
    r.fail(p_version, "format version " + std::to_string(v) + " is not supported: " + reads +
                          " (the file was written by a newer bleedfoil)");
  if (v >= 1)
    r.fail(p_version, "format version " + std::to_string(v) + " is not supported: " + reads +
                          " (an older format that is no longer read)");
  r.fail(p_version,
         "format version " + std::to_string(v) + " is not a valid version (" + reads + ")");
}

void check_mesh_hash(const Reporter& r, std::uint64_t have, std::uint64_t want) {
  if (have != want)
    r.fail(p_mesh_hash,
           "written for another mesh (hash " + hex(have) + ", this case has " + hex(want) + ")");
}

void check_case_hash(const Reporter& r, std::uint64_t have, const std::optional<std::uint64_t>& w) {
  if (w && have != *w)
    r.fail(p_case_hash, "written for another case (hash " + hex(have) + ", this case has " +
                            hex(*w) + "): a section that defines the physics or the mesh differs");
}

/// Reads every dataset; with `exp`, the hashes are compared first and every extent is checked
/// against the case before it is allocated.
Checkpoint load(const fs::path& path, const CheckpointExpectations* exp) {
  const Reader in(path);
  const Reporter& r = in.rep();
  Checkpoint ck;
  const std::int64_t version = in.integer(p_version);
  check_format_version(r, version);
  ck.format_version = static_cast<int>(version);
  ck.code_version = in.string(p_code_version, checkpoint_max_version_bytes);
  ck.config_toml = in.string(p_config, checkpoint_max_config_bytes);
  ck.mesh_hash = in.hash(p_mesh_hash);
  ck.case_hash = in.hash(p_case_hash);
  if (exp) {
    check_mesh_hash(r, ck.mesh_hash, exp->mesh_hash);
    check_case_hash(r, ck.case_hash, exp->case_hash);
  }
  ck.step = in.integer(p_step);
  ck.time = in.real(p_time);

  const Extent any = Extent::free();
  const Extent cells_var = exp ? Extent::exactly(exp->n_cells * exp->n_var) : any;
  const Extent nodes = exp ? Extent::exactly(exp->n_nodes) : any;
  flow::BdfLevels& lv = ck.levels;
  lv.time = ck.time;
  lv.step = ck.step;
  lv.has_previous = in.flag(p_has_previous);
  lv.dt_previous = in.real(p_dt_previous);
  const std::vector<double> U = in.reals(p_U, cells_var);
  lv.U = Eigen::Map<const Eigen::VectorXd>(U.data(), static_cast<Eigen::Index>(U.size()));
  const std::vector<double> Up =
      in.reals(p_U_previous, exp ? Extent::empty_or(exp->n_cells * exp->n_var) : any);
  lv.U_previous =
      Eigen::Map<const Eigen::VectorXd>(Up.data(), static_cast<Eigen::Index>(Up.size()));
  lv.x = in.points(p_x, nodes);
  lv.x_previous = in.points(p_x_previous, exp ? Extent::empty_or(exp->n_nodes) : any);
  lv.area_previous = in.reals(p_area_previous, exp ? Extent::empty_or(exp->n_cells) : any);
  lv.swept_previous = in.reals(p_swept_previous, exp ? Extent::exactly(exp->n_faces) : any);

  const Extent small = Extent::at_most(checkpoint_max_free_elements);
  ck.has_controller = in.flag(p_ctl_present);
  ck.controller_config_hash = in.hash(p_ctl_hash);
  ck.controller_reals = in.reals(p_ctl_reals, small);
  ck.controller_ints = in.ints(p_ctl_ints, small);
  ck.u_current = in.real(p_u_current);
  ck.u_next = in.real(p_u_next);
  ck.next_sample_time = in.real(p_next_sample);
  ck.sample_index = in.integer(p_sample_index);
  ck.extra_reals = in.reals(p_extra_reals, small);
  ck.extra_ints = in.ints(p_extra_ints, small);
  ck.policy_reals = in.reals(p_policy_reals, small);
  ck.policy_ints = in.ints(p_policy_ints, small);
  // Optional: checkpoints of earlier builds have no preconditioner.
  if (in.exists(p_preconditioner))
    ck.preconditioner = in.reals(
        p_preconditioner, !exp ? any
                          : exp->preconditioner_values
                              ? Extent::empty_or(static_cast<long>(*exp->preconditioner_values))
                              : small);
  return ck;
}

// --- value checks --------------------------------------------------------------------------

void check_finite(const Reporter& r, const std::string& path, const double* v, std::size_t n,
                  int cols = 1) {
  for (std::size_t i = 0; i < n; ++i)
    if (!std::isfinite(v[i])) {
      const std::string at =
          cols == 1 ? "[" + std::to_string(i) + "]"
                    : "[" + std::to_string(i / cols) + ", " + std::to_string(i % cols) + "]";
      r.fail(path, "non-finite value " + num(v[i]) + " at " + at);
    }
}
void check_finite(const Reporter& r, const std::string& path, const std::vector<double>& v) {
  check_finite(r, path, v.data(), v.size());
}
void check_finite(const Reporter& r, const std::string& path, const Eigen::VectorXd& v) {
  check_finite(r, path, v.data(), static_cast<std::size_t>(v.size()));
}
void check_finite(const Reporter& r, const std::string& path, const std::vector<mesh::Vec2>& p) {
  const std::vector<double> v = xy(p);
  check_finite(r, path, v.data(), v.size(), 2);
}
void check_finite(const Reporter& r, const std::string& path, double v) {
  if (!std::isfinite(v)) r.fail(path, "non-finite value " + num(v));
}
void check_limit(const Reporter& r, const std::string& path, std::size_t n, std::size_t limit) {
  if (n > limit)
    r.fail(path, std::to_string(n) + " values, more than the limit of " + std::to_string(limit));
}
void check_text(const Reporter& r, const std::string& path, const std::string& s,
                std::size_t limit) {
  check_limit(r, path, s.size(), limit);
  const std::size_t nul = s.find('\0');
  if (nul != std::string::npos)
    r.fail(path, "NUL byte at offset " + std::to_string(nul) + " (expected text)");
}

std::string size_problem(std::size_t have, const std::string& want, bool or_empty) {
  return std::to_string(have) + " values, expected " + want + (or_empty ? " (or none)" : "");
}

bool same_bits(const double* a, const double* b, std::size_t n) {
  return n == 0 || std::memcmp(a, b, n * sizeof(double)) == 0;
}

/// Bit-for-bit equality (the read-back check of the writer).
bool identical(const Checkpoint& a, const Checkpoint& b) {
  const auto eq = [](const std::vector<double>& x, const std::vector<double>& y) {
    return x.size() == y.size() && same_bits(x.data(), y.data(), x.size());
  };
  const auto eqv = [](const Eigen::VectorXd& x, const Eigen::VectorXd& y) {
    return x.size() == y.size() &&
           same_bits(x.data(), y.data(), static_cast<std::size_t>(x.size()));
  };
  const auto eqd = [](double x, double y) { return same_bits(&x, &y, 1); };
  const auto& la = a.levels;
  const auto& lb = b.levels;
  return a.format_version == b.format_version && a.code_version == b.code_version &&
         a.config_toml == b.config_toml && a.mesh_hash == b.mesh_hash &&
         a.case_hash == b.case_hash && a.step == b.step && eqd(a.time, b.time) &&
         la.step == lb.step && eqd(la.time, lb.time) && la.has_previous == lb.has_previous &&
         eqd(la.dt_previous, lb.dt_previous) && eqv(la.U, lb.U) &&
         eqv(la.U_previous, lb.U_previous) && eq(xy(la.x), xy(lb.x)) &&
         eq(xy(la.x_previous), xy(lb.x_previous)) && eq(la.area_previous, lb.area_previous) &&
         eq(la.swept_previous, lb.swept_previous) && a.has_controller == b.has_controller &&
         a.controller_config_hash == b.controller_config_hash &&
         eq(a.controller_reals, b.controller_reals) && a.controller_ints == b.controller_ints &&
         eqd(a.u_current, b.u_current) && eqd(a.u_next, b.u_next) &&
         eqd(a.next_sample_time, b.next_sample_time) && a.sample_index == b.sample_index &&
         eq(a.extra_reals, b.extra_reals) && a.extra_ints == b.extra_ints &&
         eq(a.policy_reals, b.policy_reals) && a.policy_ints == b.policy_ints &&
         eq(a.preconditioner, b.preconditioner);
}

/// write_hdf5_atomic (built in memory, then written, read back by `verify` and renamed) with
/// HDF5/system errors turned into CheckpointError naming `path`.
void write_datasets(const fs::path& path, const std::vector<CheckpointDataset>& datasets,
                    const std::function<void(const fs::path&)>& verify) {
  try {
    write_hdf5_atomic(
        path,
        [&](File& f) {
          for (const CheckpointDataset& d : datasets) {
            switch (d.type) {
              case CheckpointDataset::Type::float64:
                f.write(d.path, d.reals, d.shape);
                break;
              case CheckpointDataset::Type::int64:
                f.write(d.path, d.ints, d.shape);
                break;
              case CheckpointDataset::Type::uint8:
                f.write(d.path, d.bytes, d.shape);
                break;
            }
          }
        },
        verify);
  } catch (const CheckpointError& e) {
    throw CheckpointError(path.string() +
                          ": checkpoint not written (the previous one, if any, is "
                          "unchanged): read-back failed: " +
                          e.what());
  } catch (const std::exception& e) {
    throw CheckpointError(
        path.string() +
        ": checkpoint not written (the previous one, if any, is unchanged): " + e.what());
  }
}

}  // namespace

// --- public API ----------------------------------------------------------------------------

std::vector<CheckpointDataset> encode_checkpoint(const Checkpoint& ck) {
  const flow::BdfLevels& lv = ck.levels;
  const auto as_i64 = [](std::uint64_t h) {
    return std::vector<std::int64_t>{std::bit_cast<std::int64_t>(h)};
  };
  std::vector<CheckpointDataset> d;
  d.push_back(i64(p_version, {ck.format_version}));
  d.push_back(text(p_code_version, ck.code_version));
  d.push_back(text(p_config, ck.config_toml));
  d.push_back(i64(p_mesh_hash, as_i64(ck.mesh_hash)));
  d.push_back(i64(p_case_hash, as_i64(ck.case_hash)));
  d.push_back(i64(p_step, {ck.step}));
  d.push_back(f64(p_time, {ck.time}));
  d.push_back(u8(p_has_previous, {static_cast<std::uint8_t>(lv.has_previous ? 1 : 0)}));
  d.push_back(f64(p_dt_previous, {lv.dt_previous}));
  d.push_back(f64(p_U, std::vector<double>(lv.U.data(), lv.U.data() + lv.U.size())));
  d.push_back(f64(p_U_previous, std::vector<double>(lv.U_previous.data(),
                                                    lv.U_previous.data() + lv.U_previous.size())));
  d.push_back(f64(p_x, xy(lv.x), {lv.x.size(), 2}));
  d.push_back(f64(p_x_previous, xy(lv.x_previous), {lv.x_previous.size(), 2}));
  d.push_back(f64(p_area_previous, lv.area_previous));
  d.push_back(f64(p_swept_previous, lv.swept_previous));
  d.push_back(u8(p_ctl_present, {static_cast<std::uint8_t>(ck.has_controller ? 1 : 0)}));
  d.push_back(i64(p_ctl_hash, as_i64(ck.controller_config_hash)));
  d.push_back(f64(p_ctl_reals, ck.controller_reals));
  d.push_back(i64(p_ctl_ints, ck.controller_ints));
  d.push_back(f64(p_u_current, {ck.u_current}));
  d.push_back(f64(p_u_next, {ck.u_next}));
  d.push_back(f64(p_next_sample, {ck.next_sample_time}));
  d.push_back(i64(p_sample_index, {ck.sample_index}));
  d.push_back(f64(p_extra_reals, ck.extra_reals));
  d.push_back(i64(p_extra_ints, ck.extra_ints));
  d.push_back(f64(p_policy_reals, ck.policy_reals));
  d.push_back(i64(p_policy_ints, ck.policy_ints));
  d.push_back(f64(p_preconditioner, ck.preconditioner));
  return d;
}

void write_checkpoint_datasets(const fs::path& path,
                               const std::vector<CheckpointDataset>& datasets) {
  write_datasets(path, datasets, nullptr);
}

void write_checkpoint(const fs::path& path, const Checkpoint& ck) {
  try {
    validate_checkpoint_values(ck, path.string());
  } catch (const CheckpointError& e) {
    throw CheckpointError(std::string("checkpoint not written: ") + e.what());
  }
  write_datasets(path, encode_checkpoint(ck), [&](const fs::path& tmp) {
    if (!identical(load(tmp, nullptr), ck))
      throw CheckpointError(tmp.string() + ": the file read back differs from what was written");
  });
}

Checkpoint load_checkpoint(const fs::path& path) {
  return load(path, nullptr);
}

Checkpoint read_checkpoint(const fs::path& path, const CheckpointExpectations& expected) {
  Checkpoint ck = load(path, &expected);
  validate_checkpoint(ck, expected, path.string());
  return ck;
}

void validate_checkpoint(const Checkpoint& ck, const CheckpointExpectations& e,
                         const std::string& file) {
  const Reporter r{file};
  check_format_version(r, ck.format_version);
  check_mesh_hash(r, ck.mesh_hash, e.mesh_hash);
  check_case_hash(r, ck.case_hash, e.case_hash);
  const flow::BdfLevels& lv = ck.levels;
  const std::size_t nc = static_cast<std::size_t>(std::max(0L, e.n_cells));
  const std::size_t nuv = nc * static_cast<std::size_t>(std::max(0L, e.n_var));
  const std::size_t nn = static_cast<std::size_t>(std::max(0L, e.n_nodes));
  const std::size_t nf = static_cast<std::size_t>(std::max(0L, e.n_faces));
  const std::string cells_var = "n_cells * n_var = " + std::to_string(e.n_cells) + " * " +
                                std::to_string(e.n_var) + " = " + std::to_string(nuv);
  const auto U_size = static_cast<std::size_t>(lv.U.size());
  const auto Up_size = static_cast<std::size_t>(lv.U_previous.size());
  if (U_size != nuv) r.fail(p_U, size_problem(U_size, cells_var, false));
  if (Up_size != nuv && Up_size != 0) r.fail(p_U_previous, size_problem(Up_size, cells_var, true));
  const std::string nodes = "n_nodes = " + std::to_string(e.n_nodes) + " rows of [x, y]";
  if (lv.x.size() != nn) r.fail(p_x, size_problem(lv.x.size(), nodes, false));
  if (lv.x_previous.size() != nn && !lv.x_previous.empty())
    r.fail(p_x_previous, size_problem(lv.x_previous.size(), nodes, true));
  const std::string cells = "n_cells = " + std::to_string(e.n_cells);
  if (lv.area_previous.size() != nc && !lv.area_previous.empty())
    r.fail(p_area_previous, size_problem(lv.area_previous.size(), cells, true));
  if (lv.swept_previous.size() != nf)
    r.fail(p_swept_previous,
           size_problem(lv.swept_previous.size(), "n_faces = " + std::to_string(e.n_faces), false));
  if (e.preconditioner_values && !ck.preconditioner.empty() &&
      ck.preconditioner.size() != *e.preconditioner_values)
    r.fail(p_preconditioner,
           size_problem(ck.preconditioner.size(),
                        std::to_string(*e.preconditioner_values) +
                            " (the preconditioner matrix of this case: pattern blocks x n_var^2)",
                        true));
  if (!e.preconditioner_values)
    check_limit(r, p_preconditioner, ck.preconditioner.size(), checkpoint_max_free_elements);
  validate_checkpoint_values(ck, file);
}

void validate_checkpoint_values(const Checkpoint& ck, const std::string& file) {
  const Reporter r{file};
  check_format_version(r, ck.format_version);
  check_text(r, p_code_version, ck.code_version, checkpoint_max_version_bytes);
  check_text(r, p_config, ck.config_toml, checkpoint_max_config_bytes);
  if (ck.step < 0)
    r.fail(p_step, "step " + std::to_string(ck.step) + " is negative (must be >= 0)");
  check_finite(r, p_time, ck.time);
  if (ck.time < 0.0) r.fail(p_time, "time " + num(ck.time) + " is negative (must be >= 0)");

  const flow::BdfLevels& lv = ck.levels;
  if (lv.step != ck.step)
    r.fail(p_step, "levels.step = " + std::to_string(lv.step) +
                       " differs from step = " + std::to_string(ck.step));
  if (!same_bits(&lv.time, &ck.time, 1))
    r.fail(p_time, "levels.time = " + num(lv.time) + " differs from time = " + num(ck.time));
  check_finite(r, p_dt_previous, lv.dt_previous);
  if (lv.has_previous && !(lv.dt_previous > 0.0))
    r.fail(p_dt_previous,
           "dt_previous = " + num(lv.dt_previous) + " with has_previous = 1 (must be > 0)");
  if (!lv.has_previous && lv.dt_previous < 0.0)
    r.fail(p_dt_previous, "dt_previous = " + num(lv.dt_previous) + " is negative");

  if (lv.U.size() == 0) r.fail(p_U, "empty (a checkpoint carries the state U^n)");
  if (lv.x.empty()) r.fail(p_x, "empty (a checkpoint carries the node positions x^n)");
  const auto U_size = static_cast<std::size_t>(lv.U.size());
  const auto Up_size = static_cast<std::size_t>(lv.U_previous.size());
  const std::string prev = lv.has_previous ? " with has_previous = 1" : "";
  if (Up_size != U_size && (Up_size != 0 || lv.has_previous))
    r.fail(p_U_previous, std::to_string(Up_size) + " values" + prev + ", expected " +
                             std::to_string(U_size) + " (as /levels/U)" +
                             (lv.has_previous ? "" : " or none"));
  if (lv.x_previous.size() != lv.x.size() && (!lv.x_previous.empty() || lv.has_previous))
    r.fail(p_x_previous, std::to_string(lv.x_previous.size()) + " nodes" + prev + ", expected " +
                             std::to_string(lv.x.size()) + " (as /levels/x)" +
                             (lv.has_previous ? "" : " or none"));
  if (lv.has_previous && lv.area_previous.empty())
    r.fail(p_area_previous, "empty with has_previous = 1 (A^{n-1} is needed by BDF2)");
  if (!lv.area_previous.empty() && U_size % lv.area_previous.size() != 0)
    r.fail(p_area_previous, std::to_string(lv.area_previous.size()) +
                                " values, which do not divide the " + std::to_string(U_size) +
                                " values of /levels/U (one area per cell)");
  if (lv.swept_previous.empty()) r.fail(p_swept_previous, "empty (one swept area per face)");
  check_finite(r, p_U, lv.U);
  check_finite(r, p_U_previous, lv.U_previous);
  check_finite(r, p_x, lv.x);
  check_finite(r, p_x_previous, lv.x_previous);
  check_finite(r, p_area_previous, lv.area_previous);
  for (std::size_t i = 0; i < lv.area_previous.size(); ++i)
    if (!(lv.area_previous[i] > 0.0))
      r.fail(p_area_previous, "value " + num(lv.area_previous[i]) + " at [" + std::to_string(i) +
                                  "] is not positive (cell areas are > 0)");
  check_finite(r, p_swept_previous, lv.swept_previous);

  if (!ck.has_controller) {
    if (ck.controller_config_hash != 0)
      r.fail(p_ctl_hash, "hash " + hex(ck.controller_config_hash) +
                             " with /controller/present = 0 (expected 0)");
    if (!ck.controller_reals.empty())
      r.fail(p_ctl_reals, std::to_string(ck.controller_reals.size()) +
                              " values with /controller/present = 0 (expected none)");
    if (!ck.controller_ints.empty())
      r.fail(p_ctl_ints, std::to_string(ck.controller_ints.size()) +
                             " values with /controller/present = 0 (expected none)");
  }
  const std::size_t lim = checkpoint_max_free_elements;
  check_limit(r, p_ctl_reals, ck.controller_reals.size(), lim);
  check_limit(r, p_ctl_ints, ck.controller_ints.size(), lim);
  check_limit(r, p_extra_reals, ck.extra_reals.size(), lim);
  check_limit(r, p_extra_ints, ck.extra_ints.size(), lim);
  check_limit(r, p_policy_reals, ck.policy_reals.size(), lim);
  check_limit(r, p_policy_ints, ck.policy_ints.size(), lim);
  check_finite(r, p_ctl_reals, ck.controller_reals);
  check_finite(r, p_u_current, ck.u_current);
  check_finite(r, p_u_next, ck.u_next);
  check_finite(r, p_next_sample, ck.next_sample_time);
  if (ck.next_sample_time < 0.0)
    r.fail(p_next_sample, "time " + num(ck.next_sample_time) + " is negative (must be >= 0)");
  if (ck.sample_index < 0)
    r.fail(p_sample_index,
           "sample index " + std::to_string(ck.sample_index) + " is negative (must be >= 0)");
  check_finite(r, p_extra_reals, ck.extra_reals);
  check_finite(r, p_policy_reals, ck.policy_reals);
  check_finite(r, p_preconditioner, ck.preconditioner);
}

std::uint64_t config_sections_hash(const toml::table& resolved,
                                   const std::vector<std::string>& sections) {
  std::uint64_t h = 14695981039346656037ull;  // FNV-1a, 64 bit
  const auto bytes = [&](const std::string& s) {
    const std::uint64_t n = s.size();
    const auto* len = reinterpret_cast<const unsigned char*>(&n);
    for (std::size_t i = 0; i < sizeof n; ++i) h = (h ^ len[i]) * 1099511628211ull;
    for (unsigned char c : s) h = (h ^ c) * 1099511628211ull;
  };
  for (const std::string& name : sections) {
    bytes(name);
    const toml::node* n = resolved.get(name);
    if (!n) {
      bytes("<absent>");
      continue;
    }
    toml::table one;
    n->visit([&](const auto& v) { one.insert(name, v); });
    std::ostringstream s;
    s << toml::toml_formatter{one};
    bytes(s.str());
  }
  return h;
}

}  // namespace io
