#pragma once
/// Checkpoint / restart files of an unsteady run (checkpoint.h5).
///
/// A checkpoint carries everything a run needs to continue bit-identically: the time levels of
/// the BDF integrator, the controller's state in a control-free form (io does not depend on
/// control/: the runner copies control::ControllerState in and out), the sampling loop of the
/// runner and the solver policy state, plus what identifies the run it belongs to: the
/// effective configuration, a hash of the mesh and of the case sections, and the code version.
///
/// Layout (format version 1). Scalars are 1-element 1-D datasets; every string is a uint8
/// dataset of its bytes (no terminator, no size limit of HDF5 attributes); a std::uint64_t
/// hash is stored as the int64 with the same bit pattern. Extents: nc cells, nn nodes, nf
/// faces, nv variables per cell; "0|n" means empty or n.
///   /format_version            int64   [1]        = checkpoint_format_version
///   /meta/code_version         uint8   [len]      git describe of the writer
///   /meta/config_toml          uint8   [len]      effective (resolved) configuration, TOML
///   /meta/mesh_hash            int64   [1]        mesh::Mesh2D::hash() of the reference mesh
///   /meta/case_hash            int64   [1]        config_sections_hash() of the case sections
///   /state/step                int64   [1]        completed steps (= levels.step)
///   /state/time                float64 [1]        t^n (= levels.time)
///   /levels/has_previous       uint8   [1]        0 or 1
///   /levels/dt_previous        float64 [1]        dt_{n-1}
///   /levels/U                  float64 [nc*nv]    U^n, conservative, cell-major
///   /levels/U_previous         float64 [0|nc*nv]  U^{n-1}
///   /levels/x                  float64 [nn, 2]    node positions at t^n
///   /levels/x_previous         float64 [0|nn, 2]  node positions at t^{n-1}
///   /levels/area_previous      float64 [0|nc]     A^{n-1}
///   /levels/swept_previous     float64 [nf]       face swept areas n-1 -> n
///   /controller/present        uint8   [1]        0 or 1
///   /controller/config_hash    int64   [1]        control::config_hash of its configuration
///   /controller/reals          float64 [any]      control::ControllerState::reals
///   /controller/ints           int64   [any]      control::ControllerState::ints
///   /loop/u_current            float64 [1]
///   /loop/u_next               float64 [1]
///   /loop/next_sample_time     float64 [1]
///   /loop/sample_index         int64   [1]
///   /loop/extra_reals          float64 [any]
///   /loop/extra_ints           int64   [any]
///   /policy/reals              float64 [any]
///   /policy/ints               int64   [any]
///   /policy/preconditioner     float64 [0|np]     optional (absent = empty): the matrix the
///                                                 kept preconditioner factorization was
///                                                 computed from (np values, see
///                                                 CheckpointExpectations::preconditioner_values)
/// "any" extents are limited to checkpoint_max_free_elements. Files are written atomically
/// (io::write_atomic: temporary file in the same directory, fsync, rename) and read back
/// before the rename, so a checkpoint under its final name is always complete.
///
/// Reading treats the file as untrusted input: read_checkpoint checks every dataset (present,
/// element type, rank, extents, finiteness) and then every value (validate_checkpoint) before
/// returning. Every failure is a CheckpointError "FILE: dataset /path: what is wrong".
/// Physical admissibility of U (positive density and pressure) needs the gas model: the
/// runner checks it with flow::FiniteVolume::admissible after reading.
#include <toml++/toml.h>

#include <cstdint>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "solver/time/bdf.hpp"

namespace io {

/// The only format version this build writes and reads.
inline constexpr int checkpoint_format_version = 1;
/// Largest accepted length of a free-length vector (controller, loop, policy state).
inline constexpr std::size_t checkpoint_max_free_elements = std::size_t{1} << 20;
/// Largest accepted /meta/config_toml (bytes) and /meta/code_version.
inline constexpr std::size_t checkpoint_max_config_bytes = std::size_t{1} << 24;
inline constexpr std::size_t checkpoint_max_version_bytes = 256;

/// Every problem with a checkpoint (HDF5-level ones included, message unchanged):
/// "FILE: dataset /path: what is wrong".
class CheckpointError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The complete restart state of an unsteady run.
struct Checkpoint {
  int format_version = checkpoint_format_version;
  std::string code_version;     ///< git describe of the writer (bleedfoil::git_describe)
  std::string config_toml;      ///< effective resolved configuration (TOML text, no NUL bytes)
  std::uint64_t mesh_hash = 0;  ///< mesh::Mesh2D::hash() of the reference (undeformed) mesh
  std::uint64_t case_hash = 0;  ///< config_sections_hash(resolved, case_hash_sections)
  long step = 0;                ///< completed time steps; must equal levels.step
  double time = 0.0;            ///< t^n; must equal levels.time (bit for bit)
  /// U, U_previous, x, x_previous, area_previous, swept_previous, has_previous, dt_previous.
  flow::BdfLevels levels;

  // --- controller, control-free (the runner converts control::ControllerState) ---------------
  bool has_controller = false;
  std::uint64_t controller_config_hash = 0;   ///< 0 without a controller
  std::vector<double> controller_reals;       ///< empty without a controller
  std::vector<std::int64_t> controller_ints;  ///< empty without a controller

  // --- the runner's sampling loop (0 when there is no controller) ------------------------------
  double u_current = 0.0;         ///< actuator command being ramped from (channel input u)
  double u_next = 0.0;            ///< command the actuator ramps to by the next sample
  double next_sample_time = 0.0;  ///< time of the next controller sample (>= 0)
  long sample_index = 0;          ///< samples taken so far (>= 0)
  /// Free slots for runner state that has no field of its own (e.g. probe filters, the ramp
  /// start time); their meaning is defined by solver/app, which must keep it stable for a
  /// format version. Finite values only.
  std::vector<double> extra_reals;
  std::vector<std::int64_t> extra_ints;

  // --- the solver policy state (e.g. adaptive time-step or CFL memory; defined by the owner) --
  std::vector<double> policy_reals;
  std::vector<std::int64_t> policy_ints;
  /// The matrix of the kept preconditioner factorization (flow::NewtonKrylovSolver::
  /// factorized_matrix), empty when none is kept. Finite values only.
  std::vector<double> preconditioner;
};

/// What the case being restarted requires of a checkpoint.
struct CheckpointExpectations {
  long n_cells = 0;
  long n_nodes = 0;
  long n_faces = 0;
  long n_var = 0;
  std::uint64_t mesh_hash = 0;  ///< mesh::Mesh2D::hash() of this case's reference mesh
  /// When set, /meta/case_hash must equal it (a restart with changed physics is refused).
  std::optional<std::uint64_t> case_hash;
  /// Values of a preconditioner matrix of this case (pattern blocks x n_var^2): when set,
  /// /policy/preconditioner must be empty or have exactly this many values.
  std::optional<std::size_t> preconditioner_values;
};

/// Write `ck` to `path` atomically. Checks `ck` first (validate_checkpoint_values: a checkpoint
/// that could not be read back is never written) and reads the temporary file back before
/// renaming it. Throws CheckpointError naming `path`; the previous file at `path` is then
/// untouched.
void write_checkpoint(const std::filesystem::path& path, const Checkpoint& ck);

/// Read and validate a checkpoint written for the case described by `expected`.
/// Throws CheckpointError ("FILE: dataset /path: what is wrong").
Checkpoint read_checkpoint(const std::filesystem::path& path,
                           const CheckpointExpectations& expected);

/// Read a checkpoint with the structural checks only (format version, every dataset present
/// with its element type, rank, a consistent extent and finite values) and no comparison with a
/// case; read_checkpoint = load_checkpoint + validate_checkpoint.
Checkpoint load_checkpoint(const std::filesystem::path& path);

/// Checks of a checkpoint in memory against a case: extents of every level (U has
/// n_cells * n_var values, x has n_nodes, ...), mesh and case hashes, then
/// validate_checkpoint_values. `file` names the checkpoint in messages.
void validate_checkpoint(const Checkpoint& ck, const CheckpointExpectations& expected,
                         const std::string& file);

/// The checks that need no case: known format version, time >= 0 and finite, step >= 0,
/// levels.time/step equal time/step, every float finite, dt_previous > 0 when has_previous
/// (>= 0 otherwise), area_previous > 0, previous levels empty or as large as the current ones
/// (and present when has_previous), controller fields empty without a controller, sizes of
/// free vectors and strings within their limits, no NUL byte in the strings.
void validate_checkpoint_values(const Checkpoint& ck, const std::string& file);

/// One dataset of the layout above, in memory: what the writer puts in the file.
struct CheckpointDataset {
  enum class Type { float64, int64, uint8 };
  std::string path;
  Type type = Type::float64;
  std::vector<std::size_t> shape;   ///< rank 1 or 2; product = number of values
  std::vector<double> reals;        ///< values when type = float64
  std::vector<std::int64_t> ints;   ///< values when type = int64
  std::vector<std::uint8_t> bytes;  ///< values when type = uint8
};

/// The datasets of `ck` in file order (no validation).
std::vector<CheckpointDataset> encode_checkpoint(const Checkpoint& ck);

/// Write `datasets` as they are to `path`, atomically, without any validation (tests and fuzz
/// harnesses use it to produce malformed checkpoints). Throws CheckpointError naming `path`.
void write_checkpoint_datasets(const std::filesystem::path& path,
                               const std::vector<CheckpointDataset>& datasets);

/// The configuration sections that define the physics and the mesh of a case: a restart with
/// any of them changed is refused. [time] (dt may change on restart: BDF2 is variable-step),
/// [control] (its state carries its own config hash), [output] and [case] are not included.
inline const std::vector<std::string> case_hash_sections{"mesh", "flow", "numerics", "bc",
                                                         "motion"};

/// FNV-1a over the section names and the TOML text of each listed top-level section of
/// `resolved` (absent sections hash as absent), in the order given.
std::uint64_t config_sections_hash(const toml::table& resolved,
                                   const std::vector<std::string>& sections);

}  // namespace io
