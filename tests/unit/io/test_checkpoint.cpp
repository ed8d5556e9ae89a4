// Tests of solver/io/checkpoint: bit-exact round trip, atomic replacement, and every
// validation error path of the reader.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <functional>
#include <limits>

#include "mesh/structured.hpp"
#include "solver/io/checkpoint.hpp"
#include "tests/unit/io/failing_writes.hpp"
#include "tests/unit/io/temp_dir.hpp"

namespace fs = std::filesystem;
using io::Checkpoint;
using io::CheckpointDataset;
using io::CheckpointExpectations;

namespace {

/// The io tests' scratch directory (tests/unit/io/temp_dir.hpp) with this file's prefix.
struct TempDir : io_test::TempDir {
  explicit TempDir(const std::string& name) : io_test::TempDir("ckpt", name) {}
};

template <class Fn>
std::string error_of(Fn&& fn) {
  try {
    fn();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "<no exception>";
}

bool has_tmp_file(const fs::path& dir) {
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().filename().string().find(".tmp-") != std::string::npos) return true;
  return false;
}

/// Values chosen to catch any conversion: signed zero, subnormals, extremes, non-round decimals.
double tricky(std::size_t i) {
  static const double special[] = {-0.0,
                                   std::numeric_limits<double>::denorm_min(),
                                   -std::numeric_limits<double>::min(),
                                   std::numeric_limits<double>::max(),
                                   -std::numeric_limits<double>::lowest() / 3.0,
                                   0.1,
                                   1.0 / 3.0,
                                   std::nextafter(1.0, 2.0)};
  if (i % 3 == 0) return special[(i / 3) % 8];
  return std::sin(0.37 * static_cast<double>(i)) * std::pow(10.0, static_cast<double>(i % 7) - 3);
}

/// The test mesh: a small mixed rectangle; its sizes and hash are the expectations.
const mesh::Mesh2D& test_mesh() {
  static const mesh::Mesh2D m = [] {
    mesh::RectangleSpec s;
    s.nx = 5;
    s.ny = 4;
    s.pattern = mesh::CellPattern::mixed;
    return mesh::rectangle(s);
  }();
  return m;
}

constexpr int n_var = 5;

CheckpointExpectations expectations() {
  const mesh::Mesh2D& m = test_mesh();
  CheckpointExpectations e;
  e.n_cells = m.n_cells();
  e.n_nodes = m.n_nodes();
  e.n_faces = m.n_faces();
  e.n_var = n_var;
  e.mesh_hash = m.hash();
  e.case_hash = 0x0123456789abcdefull;
  e.preconditioner_values = 40;
  return e;
}

/// A complete, valid checkpoint with every field set to a distinctive value.
Checkpoint full_checkpoint(bool has_previous = true, bool has_controller = true) {
  const mesh::Mesh2D& m = test_mesh();
  Checkpoint ck;
  ck.code_version = "v0.1-42-gdeadbee-dirty";
  ck.config_toml = "[case]\nname = \"t\"\nmode = \"unsteady\"\n\n[time]\ndt = 0.03\n";
  ck.mesh_hash = m.hash();
  ck.case_hash = 0x0123456789abcdefull;
  ck.step = 1234;
  ck.time = 37.020000000000003;
  auto& lv = ck.levels;
  lv.step = ck.step;
  lv.time = ck.time;
  const std::size_t nu = static_cast<std::size_t>(m.n_cells()) * n_var;
  lv.U.resize(static_cast<Eigen::Index>(nu));
  for (std::size_t i = 0; i < nu; ++i) lv.U[static_cast<Eigen::Index>(i)] = tricky(i);
  lv.x = m.nodes;
  lv.x[3].x() += 1e-13;
  lv.swept_previous.resize(m.n_faces());
  for (int f = 0; f < m.n_faces(); ++f) lv.swept_previous[f] = tricky(f + 7) * 1e-6;
  if (has_previous) {
    lv.has_previous = true;
    lv.dt_previous = 0.03;
    lv.U_previous.resize(static_cast<Eigen::Index>(nu));
    for (std::size_t i = 0; i < nu; ++i)
      lv.U_previous[static_cast<Eigen::Index>(i)] = tricky(i + 1);
    lv.x_previous = m.nodes;
    lv.x_previous[5].y() -= 3e-9;
    lv.area_previous = m.cell_area;
  }
  if (has_controller) {
    ck.has_controller = true;
    ck.controller_config_hash = 0xfedcba9876543210ull;  // top bit set: tests the int64 mapping
    for (int i = 0; i < 17; ++i) ck.controller_reals.push_back(tricky(i + 100));
    ck.controller_ints = {-1, 0, 1, std::numeric_limits<std::int64_t>::min(),
                          std::numeric_limits<std::int64_t>::max()};
    ck.u_current = 0.123456789012345678;
    ck.u_next = 0.25;
    ck.next_sample_time = 37.08;
    ck.sample_index = 617;
  }
  ck.extra_reals = {1.5, -0.0};
  ck.extra_ints = {7};
  ck.policy_reals = {1e12, 0.5};
  ck.policy_ints = {3, 4, 5};
  for (int i = 0; i < 40; ++i) ck.preconditioner.push_back(tricky(i + 200));
  return ck;
}

bool same_bits(const double* a, const double* b, std::size_t n) {
  return n == 0 || std::memcmp(a, b, n * sizeof(double)) == 0;
}
void expect_same_bits(const std::vector<double>& a, const std::vector<double>& b,
                      const char* what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  EXPECT_TRUE(same_bits(a.data(), b.data(), a.size())) << what;
}
void expect_same_bits(const Eigen::VectorXd& a, const Eigen::VectorXd& b, const char* what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  EXPECT_TRUE(same_bits(a.data(), b.data(), static_cast<std::size_t>(a.size()))) << what;
}
void expect_same_bits(const std::vector<mesh::Vec2>& a, const std::vector<mesh::Vec2>& b,
                      const char* what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  for (std::size_t i = 0; i < a.size(); ++i)
    EXPECT_TRUE(same_bits(a[i].data(), b[i].data(), 2)) << what << " node " << i;
}
void expect_same_bits(double a, double b, const char* what) {
  EXPECT_TRUE(same_bits(&a, &b, 1)) << what << ": " << a << " vs " << b;
}

void expect_identical(const Checkpoint& a, const Checkpoint& b) {
  EXPECT_EQ(a.format_version, b.format_version);
  EXPECT_EQ(a.code_version, b.code_version);
  EXPECT_EQ(a.config_toml, b.config_toml);
  EXPECT_EQ(a.mesh_hash, b.mesh_hash);
  EXPECT_EQ(a.case_hash, b.case_hash);
  EXPECT_EQ(a.step, b.step);
  expect_same_bits(a.time, b.time, "time");
  EXPECT_EQ(a.levels.step, b.levels.step);
  expect_same_bits(a.levels.time, b.levels.time, "levels.time");
  EXPECT_EQ(a.levels.has_previous, b.levels.has_previous);
  expect_same_bits(a.levels.dt_previous, b.levels.dt_previous, "dt_previous");
  expect_same_bits(a.levels.U, b.levels.U, "U");
  expect_same_bits(a.levels.U_previous, b.levels.U_previous, "U_previous");
  expect_same_bits(a.levels.x, b.levels.x, "x");
  expect_same_bits(a.levels.x_previous, b.levels.x_previous, "x_previous");
  expect_same_bits(a.levels.area_previous, b.levels.area_previous, "area_previous");
  expect_same_bits(a.levels.swept_previous, b.levels.swept_previous, "swept_previous");
  EXPECT_EQ(a.has_controller, b.has_controller);
  EXPECT_EQ(a.controller_config_hash, b.controller_config_hash);
  expect_same_bits(a.controller_reals, b.controller_reals, "controller_reals");
  EXPECT_EQ(a.controller_ints, b.controller_ints);
  expect_same_bits(a.u_current, b.u_current, "u_current");
  expect_same_bits(a.u_next, b.u_next, "u_next");
  expect_same_bits(a.next_sample_time, b.next_sample_time, "next_sample_time");
  EXPECT_EQ(a.sample_index, b.sample_index);
  expect_same_bits(a.extra_reals, b.extra_reals, "extra_reals");
  EXPECT_EQ(a.extra_ints, b.extra_ints);
  expect_same_bits(a.policy_reals, b.policy_reals, "policy_reals");
  EXPECT_EQ(a.policy_ints, b.policy_ints);
  expect_same_bits(a.preconditioner, b.preconditioner, "preconditioner");
}

CheckpointDataset& find(std::vector<CheckpointDataset>& d, const std::string& path) {
  for (auto& x : d)
    if (x.path == path) return x;
  throw std::runtime_error("no dataset " + path + " in the encoding");
}

// --- round trip ------------------------------------------------------------------------------

TEST(Checkpoint, RoundTripIsBitExact) {
  TempDir dir("roundtrip");
  for (bool prev : {true, false})
    for (bool ctl : {true, false}) {
      SCOPED_TRACE(std::string("has_previous ") + (prev ? "1" : "0") + ", controller " +
                   (ctl ? "1" : "0"));
      const Checkpoint ck = full_checkpoint(prev, ctl);
      const fs::path p = dir.path / "checkpoint.h5";
      io::write_checkpoint(p, ck);
      expect_identical(io::read_checkpoint(p, expectations()), ck);
      expect_identical(io::load_checkpoint(p), ck);
      EXPECT_FALSE(has_tmp_file(dir.path));
    }
}

TEST(Checkpoint, RoundTripOfFreshIntegratorLevels) {
  // What BdfIntegrator::initialize leaves: no previous level, swept areas zero, dt_previous 0.
  TempDir dir("fresh");
  Checkpoint ck = full_checkpoint(false, false);
  ck.step = ck.levels.step = 0;
  ck.time = ck.levels.time = 0.0;
  ck.levels.swept_previous.assign(test_mesh().n_faces(), 0.0);
  ck.extra_reals.clear();
  ck.policy_ints.clear();
  ck.code_version.clear();
  io::write_checkpoint(dir.path / "c.h5", ck);
  expect_identical(io::read_checkpoint(dir.path / "c.h5", expectations()), ck);
}

TEST(Checkpoint, PreviousLevelsMayBeKeptWithoutHasPrevious) {
  TempDir dir("keep");
  Checkpoint ck = full_checkpoint(true, false);
  ck.levels.has_previous = false;
  io::write_checkpoint(dir.path / "c.h5", ck);
  expect_identical(io::read_checkpoint(dir.path / "c.h5", expectations()), ck);
}

// --- atomicity -------------------------------------------------------------------------------

TEST(Checkpoint, WriteFailingMidwayLeavesThePreviousFile) {
  TempDir dir("midway");
  const fs::path p = dir.path / "checkpoint.h5";
  const Checkpoint old_ck = full_checkpoint();
  io::write_checkpoint(p, old_ck);
  const auto old_size = fs::file_size(p);

  // A much larger checkpoint, written under a file-size limit that the old one fits in but
  // the new one does not: write(2) fails with EFBIG part-way through the HDF5 file.
  Checkpoint big = full_checkpoint();
  const Eigen::Index n = 400000;
  big.extra_reals.assign(static_cast<std::size_t>(n), 1.0);
  struct rlimit saved {};
  ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &saved), 0);
  struct rlimit lim = saved;
  lim.rlim_cur = std::max<rlim_t>(4 * old_size, 256 * 1024);
  ASSERT_LT(lim.rlim_cur, static_cast<rlim_t>(n) * 8);
  auto* old_handler = ::signal(SIGXFSZ, SIG_IGN);
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &lim), 0);
  const std::string err = error_of([&] { io::write_checkpoint(p, big); });
  ::setrlimit(RLIMIT_FSIZE, &saved);
  ::signal(SIGXFSZ, old_handler);

  EXPECT_NE(err.find(p.string() + ": checkpoint not written"), std::string::npos) << err;
  EXPECT_FALSE(has_tmp_file(dir.path));
  EXPECT_EQ(fs::file_size(p), old_size);
  expect_identical(io::read_checkpoint(p, expectations()), old_ck);
}

TEST(Checkpoint, WriteFailingMidwayThenExitDoesNotCrash) {
  // The failure above in a child process that then leaves through exit(3), i.e. through
  // libhdf5's shutdown, which crashed on the half-closed file when HDF5 wrote the file itself.
  // A second write, with room again, must succeed in the same process.
  TempDir dir("midway_exit");
  io_test::expect_clean_exit(dir.path, [&] {
    const fs::path p = dir.path / "checkpoint.h5";
    const Checkpoint old_ck = full_checkpoint();
    io::write_checkpoint(p, old_ck);
    Checkpoint big = full_checkpoint();
    big.extra_reals.assign(400000, 1.0);
    std::string err;
    {
      io_test::FileSizeLimit full(256 * 1024);
      ASSERT_TRUE(full.ok());
      err = error_of([&] { io::write_checkpoint(p, big); });
    }
    EXPECT_NE(err.find(p.string() + ": checkpoint not written"), std::string::npos) << err;
    EXPECT_NE(err.find("File too large"), std::string::npos) << err;  // strerror(EFBIG)
    EXPECT_FALSE(has_tmp_file(dir.path));
    expect_identical(io::read_checkpoint(p, expectations()), old_ck);
    io::write_checkpoint(p, big);
    expect_identical(io::load_checkpoint(p), big);
    EXPECT_FALSE(has_tmp_file(dir.path));
  });
}

TEST(Checkpoint, UnwritablePathIsAnErrorNamingTheFile) {
  TempDir dir("unwritable");
  const fs::path p = dir.path / "no_such_dir" / "checkpoint.h5";
  const std::string err = error_of([&] { io::write_checkpoint(p, full_checkpoint()); });
  EXPECT_NE(err.find(p.string() + ": checkpoint not written"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(p));
}

TEST(Checkpoint, ReadOnlyDirectoryKeepsThePreviousFile) {
  TempDir dir("readonly");
  const fs::path p = dir.path / "checkpoint.h5";
  const Checkpoint old_ck = full_checkpoint(false, false);
  io::write_checkpoint(p, old_ck);
  fs::permissions(dir.path, fs::perms::owner_read | fs::perms::owner_exec);
  if (::access(dir.path.c_str(), W_OK) == 0) {
    fs::permissions(dir.path, fs::perms::owner_all);
    GTEST_SKIP() << "running with permission to write into read-only directories (root); the "
                    "midway-failure test covers atomicity";
  }
  const std::string err = error_of([&] { io::write_checkpoint(p, full_checkpoint()); });
  fs::permissions(dir.path, fs::perms::owner_all);
  EXPECT_NE(err.find("checkpoint not written"), std::string::npos) << err;
  expect_identical(io::read_checkpoint(p, expectations()), old_ck);
}

TEST(Checkpoint, InvalidCheckpointIsNotWrittenAndOldOneKept) {
  TempDir dir("invalid_write");
  const fs::path p = dir.path / "checkpoint.h5";
  const Checkpoint old_ck = full_checkpoint();
  io::write_checkpoint(p, old_ck);
  Checkpoint bad = full_checkpoint();
  bad.levels.U[3] = std::numeric_limits<double>::quiet_NaN();
  const std::string err = error_of([&] { io::write_checkpoint(p, bad); });
  EXPECT_NE(err.find("checkpoint not written: " + p.string() +
                     ": dataset /levels/U: non-finite value nan at [3]"),
            std::string::npos)
      << err;
  expect_identical(io::read_checkpoint(p, expectations()), old_ck);
}

// --- validation of files ---------------------------------------------------------------------

struct BadFile {
  const char* name;
  std::function<void(std::vector<CheckpointDataset>&)> mutate;
  std::string words;  ///< expected after "FILE: "
};

std::vector<BadFile> bad_files() {
  const CheckpointExpectations e = expectations();
  const std::string nu = std::to_string(e.n_cells * e.n_var);
  const std::string nn = std::to_string(e.n_nodes);
  const auto set_real = [](const char* path, std::size_t i, double v) {
    return [=](std::vector<CheckpointDataset>& d) { find(d, path).reals.at(i) = v; };
  };
  const auto set_int = [](const char* path, std::int64_t v) {
    return [=](std::vector<CheckpointDataset>& d) { find(d, path).ints.at(0) = v; };
  };
  const auto set_byte = [](const char* path, std::uint8_t v) {
    return [=](std::vector<CheckpointDataset>& d) { find(d, path).bytes.at(0) = v; };
  };
  const auto drop = [](const char* path) {
    return [=](std::vector<CheckpointDataset>& d) {
      d.erase(std::remove_if(d.begin(), d.end(), [&](auto& x) { return x.path == path; }), d.end());
    };
  };
  const auto shrink = [](const char* path, std::size_t by_rows) {
    return [=](std::vector<CheckpointDataset>& d) {
      auto& x = find(d, path);
      const std::size_t cols = x.shape.size() == 2 ? x.shape[1] : 1;
      x.shape[0] -= by_rows;
      x.reals.resize(x.reals.size() - by_rows * cols);
    };
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<BadFile> c;
  c.push_back({"U too short", shrink("/levels/U", 1),
               "dataset /levels/U: shape [" + std::to_string(e.n_cells * e.n_var - 1) +
                   "], expected [" + nu + "]"});
  c.push_back({"U_previous too short", shrink("/levels/U_previous", 5),
               "dataset /levels/U_previous: shape [" + std::to_string(e.n_cells * e.n_var - 5) +
                   "], expected [" + nu + "] or [0]"});
  c.push_back({"x one node short", shrink("/levels/x", 1),
               "dataset /levels/x: shape [" + std::to_string(e.n_nodes - 1) + ", 2], expected [" +
                   nn + ", 2]"});
  c.push_back({"x with three columns",
               [](auto& d) {
                 auto& x = find(d, "/levels/x");
                 const std::size_t rows = x.shape[0];
                 x.shape = {rows, 3};
                 x.reals.resize(rows * 3);
               },
               "dataset /levels/x: shape [" + nn + ", 3], expected [" + nn + ", 2]"});
  c.push_back({"U of rank 2",
               [e](auto& d) {
                 auto& x = find(d, "/levels/U");
                 x.shape = {static_cast<std::size_t>(e.n_cells), static_cast<std::size_t>(n_var)};
               },
               "dataset /levels/U: rank 2"});
  c.push_back({"U as integers",
               [](auto& d) {
                 auto& x = find(d, "/levels/U");
                 x.type = CheckpointDataset::Type::int64;
                 x.ints.assign(x.reals.size(), 1);
               },
               "dataset /levels/U: element type is integer (8 bytes), expected float64"});
  c.push_back({"area_previous one cell short", shrink("/levels/area_previous", 1),
               "dataset /levels/area_previous: shape [" + std::to_string(e.n_cells - 1) +
                   "], expected [" + std::to_string(e.n_cells) + "] or [0]"});
  c.push_back({"swept_previous one face short", shrink("/levels/swept_previous", 1),
               "dataset /levels/swept_previous: shape [" + std::to_string(e.n_faces - 1) +
                   "], expected [" + std::to_string(e.n_faces) + "]"});
  c.push_back({"time of two values",
               [](auto& d) {
                 auto& x = find(d, "/state/time");
                 x.shape = {2};
                 x.reals.push_back(1.0);
               },
               "dataset /state/time: shape [2], expected [1]"});
  c.push_back({"NaN in U", set_real("/levels/U", 7, nan),
               "dataset /levels/U: non-finite value nan at [7]"});
  c.push_back({"Inf in x_previous", set_real("/levels/x_previous", 9, -inf),
               "dataset /levels/x_previous: non-finite value -inf at [4, 1]"});
  c.push_back({"NaN in controller state", set_real("/controller/reals", 2, nan),
               "dataset /controller/reals: non-finite value nan at [2]"});
  c.push_back({"NaN time", set_real("/state/time", 0, nan),
               "dataset /state/time: non-finite value nan at [0]"});
  c.push_back({"Inf u_next", set_real("/loop/u_next", 0, inf),
               "dataset /loop/u_next: non-finite value inf at [0]"});
  c.push_back({"missing swept_previous", drop("/levels/swept_previous"),
               "dataset /levels/swept_previous: missing"});
  c.push_back({"missing version", drop("/format_version"), "dataset /format_version: missing"});
  c.push_back({"missing policy state", drop("/policy/ints"), "dataset /policy/ints: missing"});
  c.push_back({"other mesh", [](auto& d) { find(d, "/meta/mesh_hash").ints[0] ^= 0x10; },
               "dataset /meta/mesh_hash: written for another mesh (hash " +
                   fmt::format("{:016x}", e.mesh_hash ^ 0x10) + ", this case has " +
                   fmt::format("{:016x}", e.mesh_hash) + ")"});
  c.push_back({"other case", set_int("/meta/case_hash", 5),
               "dataset /meta/case_hash: written for another case (hash 0000000000000005, this "
               "case has 0123456789abcdef)"});
  c.push_back({"newer version", set_int("/format_version", 2),
               "dataset /format_version: format version 2 is not supported: this build reads "
               "format version 1 only (the file was written by a newer bleedfoil)"});
  c.push_back({"invalid version", set_int("/format_version", 0),
               "dataset /format_version: format version 0 is not a valid version"});
  c.push_back({"negative time", set_real("/state/time", 0, -0.5),
               "dataset /state/time: time -0.5 is negative (must be >= 0)"});
  c.push_back({"negative step", set_int("/state/step", -1),
               "dataset /state/step: step -1 is negative (must be >= 0)"});
  c.push_back({"zero dt_previous", set_real("/levels/dt_previous", 0, 0.0),
               "dataset /levels/dt_previous: dt_previous = 0 with has_previous = 1 (must be > 0)"});
  c.push_back({"negative area", set_real("/levels/area_previous", 4, -1e-3),
               "dataset /levels/area_previous: value -0.001 at [4] is not positive"});
  c.push_back({"zero area", set_real("/levels/area_previous", 0, 0.0),
               "dataset /levels/area_previous: value 0 at [0] is not positive"});
  c.push_back({"flag not boolean", set_byte("/levels/has_previous", 2),
               "dataset /levels/has_previous: value 2, expected 0 or 1"});
  c.push_back({"BDF2 without area_previous",
               [](auto& d) {
                 auto& x = find(d, "/levels/area_previous");
                 x.shape = {0};
                 x.reals.clear();
               },
               "dataset /levels/area_previous: empty with has_previous = 1"});
  c.push_back({"BDF2 without U_previous",
               [](auto& d) {
                 auto& x = find(d, "/levels/U_previous");
                 x.shape = {0};
                 x.reals.clear();
               },
               "dataset /levels/U_previous: 0 values with has_previous = 1, expected " + nu});
  c.push_back({"controller state without controller", set_byte("/controller/present", 0),
               "dataset /controller/config_hash: hash fedcba9876543210 with /controller/present "
               "= 0 (expected 0)"});
  c.push_back({"negative sample index", set_int("/loop/sample_index", -3),
               "dataset /loop/sample_index: sample index -3 is negative"});
  c.push_back({"negative next sample time", set_real("/loop/next_sample_time", 0, -1.0),
               "dataset /loop/next_sample_time: time -1 is negative"});
  c.push_back({"NUL in the configuration",
               [](auto& d) { find(d, "/meta/config_toml").bytes.at(3) = 0; },
               "dataset /meta/config_toml: NUL byte at offset 3"});
  c.push_back({"code version too long",
               [](auto& d) {
                 auto& x = find(d, "/meta/code_version");
                 x.bytes.assign(300, 'a');
                 x.shape = {300};
               },
               "dataset /meta/code_version: shape [300]: more than the limit of 256 values"});
  c.push_back({"preconditioner of another size",
               [](auto& d) {
                 auto& x = find(d, "/policy/preconditioner");
                 x.reals.resize(39);
                 x.shape = {39};
               },
               "dataset /policy/preconditioner: shape [39], expected [40] or [0]"});
  c.push_back({"non-finite preconditioner value", set_real("/policy/preconditioner", 11, NAN),
               "dataset /policy/preconditioner: non-finite value nan at [11]"});
  c.push_back({"free vector over the limit",
               [](auto& d) {
                 auto& x = find(d, "/loop/extra_ints");
                 x.ints.assign(io::checkpoint_max_free_elements + 1, 0);
                 x.shape = {x.ints.size()};
               },
               "dataset /loop/extra_ints: shape [" +
                   std::to_string(io::checkpoint_max_free_elements + 1) +
                   "]: more than the limit of " + std::to_string(io::checkpoint_max_free_elements) +
                   " values"});
  return c;
}

TEST(Checkpoint, EveryValidationErrorNamesFileDatasetAndProblem) {
  TempDir dir("bad");
  const CheckpointExpectations e = expectations();
  for (const BadFile& b : bad_files()) {
    SCOPED_TRACE(b.name);
    auto d = io::encode_checkpoint(full_checkpoint());
    b.mutate(d);
    const fs::path p = dir.path / "checkpoint.h5";
    io::write_checkpoint_datasets(p, d);
    const std::string err = error_of([&] { io::read_checkpoint(p, e); });
    EXPECT_EQ(err.rfind(p.string() + ": " + b.words, 0), 0u) << err;
    EXPECT_THROW(io::read_checkpoint(p, e), io::CheckpointError);
  }
}

TEST(Checkpoint, UnmutatedEncodingReads) {
  // The control experiment of the table above: the same path without a mutation reads.
  TempDir dir("control");
  io::write_checkpoint_datasets(dir.path / "c.h5", io::encode_checkpoint(full_checkpoint()));
  expect_identical(io::read_checkpoint(dir.path / "c.h5", expectations()), full_checkpoint());
}

TEST(Checkpoint, MeshHashIsCheckedBeforeExtents) {
  // A checkpoint of another (larger) mesh: the message says so instead of naming an extent.
  TempDir dir("othermesh");
  CheckpointExpectations e = expectations();
  e.n_cells += 10;
  e.mesh_hash ^= 1;
  io::write_checkpoint(dir.path / "c.h5", full_checkpoint());
  const std::string err = error_of([&] { io::read_checkpoint(dir.path / "c.h5", e); });
  EXPECT_NE(err.find("/meta/mesh_hash: written for another mesh"), std::string::npos) << err;
}

TEST(Checkpoint, CaseHashIsOptional) {
  TempDir dir("nocase");
  CheckpointExpectations e = expectations();
  e.case_hash.reset();
  Checkpoint ck = full_checkpoint();
  ck.case_hash = 99;
  io::write_checkpoint(dir.path / "c.h5", ck);
  expect_identical(io::read_checkpoint(dir.path / "c.h5", e), ck);
}

TEST(Checkpoint, PreconditionerIsOptional) {
  // Files of earlier builds have no /policy/preconditioner: they read with none (the restart
  // then refactors at its first step); an empty one reads the same way.
  TempDir dir("noprec");
  auto d = io::encode_checkpoint(full_checkpoint());
  d.erase(std::remove_if(d.begin(), d.end(),
                         [](auto& x) { return x.path == "/policy/preconditioner"; }),
          d.end());
  io::write_checkpoint_datasets(dir.path / "old.h5", d);
  Checkpoint want = full_checkpoint();
  want.preconditioner.clear();
  expect_identical(io::read_checkpoint(dir.path / "old.h5", expectations()), want);
  io::write_checkpoint(dir.path / "empty.h5", want);
  expect_identical(io::read_checkpoint(dir.path / "empty.h5", expectations()), want);
}

TEST(Checkpoint, InMemoryChecks) {
  const CheckpointExpectations e = expectations();
  const auto err = [&](const Checkpoint& ck) {
    return error_of([&] { io::validate_checkpoint(ck, e, "mem.h5"); });
  };
  Checkpoint ck = full_checkpoint();
  EXPECT_EQ(err(ck), "<no exception>");
  ck.levels.time = std::nextafter(ck.time, 1e9);
  EXPECT_NE(err(ck).find("mem.h5: dataset /state/time: levels.time = "), std::string::npos);
  ck = full_checkpoint();
  ck.levels.step = ck.step + 1;
  EXPECT_NE(err(ck).find("mem.h5: dataset /state/step: levels.step = 1235 differs"),
            std::string::npos);
  ck = full_checkpoint();
  ck.format_version = 3;
  EXPECT_NE(err(ck).find("mem.h5: dataset /format_version: format version 3 is not supported"),
            std::string::npos);
  ck = full_checkpoint();
  ck.levels.U.resize(ck.levels.U.size() + 5);
  EXPECT_NE(err(ck).find("mem.h5: dataset /levels/U: " + std::to_string(ck.levels.U.size()) +
                         " values, expected n_cells * n_var"),
            std::string::npos)
      << err(ck);
  ck = full_checkpoint();
  ck.levels.x_previous.pop_back();
  EXPECT_NE(err(ck).find("mem.h5: dataset /levels/x_previous: " + std::to_string(e.n_nodes - 1) +
                         " values, expected n_nodes = " + std::to_string(e.n_nodes)),
            std::string::npos)
      << err(ck);
  ck = full_checkpoint(false, false);
  ck.controller_ints = {1};
  EXPECT_NE(err(ck).find("mem.h5: dataset /controller/ints: 1 values with /controller/present = 0"),
            std::string::npos)
      << err(ck);
  // Without expectations the same previous-level rules hold.
  ck = full_checkpoint();
  ck.levels.x_previous.pop_back();
  EXPECT_NE(error_of([&] { io::validate_checkpoint_values(ck, "mem.h5"); })
                .find("mem.h5: dataset /levels/x_previous: " + std::to_string(e.n_nodes - 1) +
                      " nodes with has_previous = 1, expected " + std::to_string(e.n_nodes)),
            std::string::npos);
}

// --- files that are not checkpoints ------------------------------------------------------------

void write_bytes(const fs::path& p, const std::string& bytes) {
  std::ofstream f(p, std::ios::binary);
  f.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

std::string read_bytes(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), {});
}

TEST(Checkpoint, TruncatedFileGivesAClearError) {
  TempDir dir("truncated");
  const fs::path good = dir.path / "good.h5";
  io::write_checkpoint(good, full_checkpoint());
  const std::string bytes = read_bytes(good);
  ASSERT_GT(bytes.size(), 4000u);
  for (std::size_t keep :
       {bytes.size() / 2, bytes.size() - 1, std::size_t{2048}, std::size_t{100}}) {
    SCOPED_TRACE(keep);
    const fs::path p = dir.path / "checkpoint.h5";
    write_bytes(p, bytes.substr(0, keep));
    const std::string err = error_of([&] { io::read_checkpoint(p, expectations()); });
    EXPECT_EQ(err.rfind(p.string() + ": ", 0), 0u) << err;
    EXPECT_THROW(io::read_checkpoint(p, expectations()), io::CheckpointError);
  }
}

TEST(Checkpoint, GarbageAndMissingFilesGiveClearErrors) {
  TempDir dir("garbage");
  const fs::path p = dir.path / "checkpoint.h5";
  write_bytes(p, "this is not an HDF5 file at all\n");
  EXPECT_EQ(error_of([&] { io::read_checkpoint(p, expectations()); }),
            p.string() + ": not an HDF5 file (cannot read it as a checkpoint)");
  write_bytes(p, "");
  EXPECT_EQ(error_of([&] { io::read_checkpoint(p, expectations()); }),
            p.string() + ": not an HDF5 file (cannot read it as a checkpoint)");
  const fs::path missing = dir.path / "none.h5";
  EXPECT_EQ(error_of([&] { io::read_checkpoint(missing, expectations()); }),
            missing.string() +
                ": file does not exist or is not a regular file (cannot read it as a checkpoint)");
  // An HDF5 file that is not a checkpoint (a mesh.h5, say).
  io::write_checkpoint_datasets(
      p, {CheckpointDataset{
             "/geometry/xy", CheckpointDataset::Type::float64, {1, 2}, {0.0, 1.0}, {}, {}}});
  EXPECT_EQ(error_of([&] { io::read_checkpoint(p, expectations()); }),
            p.string() + ": dataset /format_version: missing");
}

// --- timing -------------------------------------------------------------------------------------

TEST(Checkpoint, WriteTimeOf50kCells) {
  // Prints the time of writing (and reading) a BDF2 checkpoint of a 50 000-cell mesh; no timed
  // assertion (machines differ), but the file must read back bit for bit.
  mesh::RectangleSpec s;
  s.nx = 250;
  s.ny = 200;
  const mesh::Mesh2D m = mesh::rectangle(s);
  ASSERT_EQ(m.n_cells(), 50000);
  Checkpoint ck;
  ck.code_version = "bench";
  ck.config_toml = "[case]\nname = \"bench\"\n";
  ck.mesh_hash = m.hash();
  ck.step = ck.levels.step = 10;
  ck.time = ck.levels.time = 0.3;
  auto& lv = ck.levels;
  const auto nu = static_cast<Eigen::Index>(m.n_cells()) * n_var;
  lv.U.resize(nu);
  lv.U_previous.resize(nu);
  for (Eigen::Index i = 0; i < nu; ++i) {
    lv.U[i] = tricky(static_cast<std::size_t>(i));
    lv.U_previous[i] = tricky(static_cast<std::size_t>(i) + 1);
  }
  lv.has_previous = true;
  lv.dt_previous = 0.03;
  lv.x = m.nodes;
  lv.x_previous = m.nodes;
  lv.area_previous = m.cell_area;
  lv.swept_previous.assign(static_cast<std::size_t>(m.n_faces()), 1e-7);
  TempDir dir("timing");
  const fs::path p = dir.path / "checkpoint.h5";
  constexpr int repeats = 7;
  std::vector<double> write_ms, read_ms;
  for (int r = 0; r < repeats; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    io::write_checkpoint(p, ck);
    const auto t1 = std::chrono::steady_clock::now();
    const Checkpoint back = io::load_checkpoint(p);
    const auto t2 = std::chrono::steady_clock::now();
    write_ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
    read_ms.push_back(std::chrono::duration<double, std::milli>(t2 - t1).count());
    if (r == 0) expect_identical(back, ck);
  }
  std::sort(write_ms.begin(), write_ms.end());
  std::sort(read_ms.begin(), read_ms.end());
  std::printf(
      "[ timing   ] checkpoint of %d cells (%ju bytes): write median %.1f ms (min %.1f, max "
      "%.1f), read median %.1f ms, %d repeats\n",
      m.n_cells(), static_cast<std::uintmax_t>(fs::file_size(p)), write_ms[repeats / 2],
      write_ms.front(), write_ms.back(), read_ms[repeats / 2], repeats);
  EXPECT_FALSE(has_tmp_file(dir.path));
}

// --- case hash ----------------------------------------------------------------------------------

TEST(Checkpoint, ConfigSectionsHash) {
  const auto parse = [](const char* s) { return toml::parse(s); };
  const toml::table a = parse("[mesh]\nlevel = 1\n[flow]\nmach = 0.2\n[output]\nfields = true\n");
  const toml::table same =
      parse("[output]\nfields = true\n[flow]\nmach = 0.2\n[mesh]\nlevel = 1\n");
  const toml::table other_output = parse("[mesh]\nlevel = 1\n[flow]\nmach = 0.2\n[output]\n");
  const toml::table other_flow = parse("[mesh]\nlevel = 1\n[flow]\nmach = 0.21\n[output]\n");
  const toml::table no_flow = parse("[mesh]\nlevel = 1\n");
  const std::vector<std::string> s{"mesh", "flow"};
  const auto h = io::config_sections_hash(a, s);
  EXPECT_EQ(h, io::config_sections_hash(same, s));
  EXPECT_EQ(h, io::config_sections_hash(other_output, s));
  EXPECT_NE(h, io::config_sections_hash(other_flow, s));
  EXPECT_NE(h, io::config_sections_hash(no_flow, s));
  EXPECT_NE(h, io::config_sections_hash(a, {"flow", "mesh"}));
  // A value moved between sections changes the hash.
  EXPECT_NE(io::config_sections_hash(parse("[mesh]\na = 1\n[flow]\n"), s),
            io::config_sections_hash(parse("[mesh]\n[flow]\na = 1\n"), s));
}

}  // namespace
