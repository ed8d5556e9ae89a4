#pragma once
/// Point probes: the pressure sensor of the closed loop, and any number of named sample points.
///
/// Location. `CellLocator` finds the cell that contains a point: an AABB tree over the cells
/// (median split of the centroids along the longer axis of their box, leaves of at most 4 cells)
/// answers a query in O(log N) typical time after an O(N log N) build; `refit()` recomputes the
/// boxes from the current node positions in O(N) after the mesh moved (the tree topology is kept).
/// Containment is closed with a relative tolerance: p is in cell c when its signed distance to the
/// line of every edge of c (triangles; quadrilaterals are split along a diagonal that gives two
/// positive triangles, so non-convex quads are handled) is >= -1e-12 h_c, h_c the longest edge of
/// c. A point on an edge or a node shared by several cells belongs to the lowest cell index among
/// them, so the answer is deterministic and the same from every search path. `walk()` moves from a
/// start cell to the neighbour beyond the edge the point lies furthest outside of, for small mesh
/// motions; it falls back to the tree when it meets a boundary, exceeds its step limit, or ends
/// near an edge (where the lowest-index rule needs the full search).
///
/// Mesh following. A probe keeps its reference position X0 (the position given for the mesh as
/// built). With follow_mesh = true, `ProbeSet::move(displaced)` puts it at x = displaced(X0),
/// where `displaced` is the same displacement field that moved the nodes (for ale::BlendedPlunge:
/// x = X0 + h b(|X0 - c|) d), and re-locates it by walking from its previous cell. With
/// follow_mesh = false the probe stays at X0 and is only re-located in the moved mesh.
///
/// Sampling. The primitive variables W = (rho, u, v, p[, nu_tilde]) at the probe are the linear
/// reconstruction from the cell c that contains it,
///     W_p = W_c + grad W_c . (x_p - x_c),
/// with the cell gradients computed exactly as FiniteVolume computes its reconstruction
/// gradients: its LeastSquaresGradient (FiniteVolume::gradient) over the primitive cell
/// values, boundary faces contributing the boundary-condition state at the face centroid (the
/// average of interior and ghost state for ghost conditions). No limiter is applied. When the
/// reconstructed rho or p is not positive the cell value is used (as in the residual). The
/// reconstruction is exact for linear primitive fields wherever the boundary values of the
/// stencil are exact (all interior cells, and cells of exact "dirichlet" boundaries).
/// Moving meshes: FiniteVolume does not expose its face grid speeds, so the boundary states of
/// the gradient stencil are evaluated with zero grid velocity. This changes only the velocity
/// boundary value of moving no-slip walls (walls copy rho and p from the interior), so pressure,
/// density and Cp samples are unaffected; u, v, Mach in a cell next to a moving wall differ by
/// the wall-velocity term of its gradient.
///
/// Units (solver/physics/gas.hpp): rho_inf = |u_inf| = 1, p_inf = 1/(gamma M^2);
/// Cp = (p - p_inf)/(rho_inf |u_inf|^2 / 2); Mach = |u|/c with c = sqrt(gamma p/rho).
#include <Eigen/Core>
#include <functional>
#include <string>
#include <vector>

#include "mesh/generator.hpp"
#include "mesh/mesh2d.hpp"
#include "solver/core/config.hpp"
#include "solver/numerics/finite_volume.hpp"
#include "solver/numerics/gradient.hpp"

namespace flow {

// ---------------------------------------------------------------------------------------------
// Point location

/// Finds the cell containing a point (see the file comment for the containment rule).
class CellLocator {
 public:
  /// Builds the tree over the current geometry of `mesh` (which must outlive the locator and keep
  /// its topology; its nodes may move, then call refit()).
  explicit CellLocator(const mesh::Mesh2D& mesh);

  /// Recomputes every box from the current node positions (after mesh motion), O(N).
  void refit();
  /// Lowest-index cell that contains `p`, or -1 when no cell does (outside the mesh). Uses the
  /// boxes as of the last build/refit.
  int find(const mesh::Vec2& p) const;
  /// Walks from `start` towards `p` through at most `max_steps` neighbours and returns the
  /// containing cell; falls back to find() (refitting first when `refit_on_fallback`) when the
  /// walk fails or `p` lies within the tolerance of an edge. -1 when p is outside the mesh.
  int walk(int start, const mesh::Vec2& p, int max_steps = 64, bool refit_on_fallback = true);

  /// Whether cell `c` contains `p` (closed, with the relative tolerance).
  bool contains(int c, const mesh::Vec2& p) const;
  /// Smallest signed distance from `p` to the lines of the edges of cell c, divided by the
  /// longest edge of c (positive inside a convex cell; <= 1e-12 means on/outside an edge).
  double relative_clearance(int c, const mesh::Vec2& p) const;
  /// Brute-force search over all cells (lowest index containing p, -1 if none): the reference
  /// of the tests, O(N).
  int find_brute_force(const mesh::Vec2& p) const;

  /// Fallback searches done by walk() since construction (diagnostics).
  int fallbacks() const { return m_fallbacks; }

 private:
  struct Node {
    mesh::Vec2 lo{0.0, 0.0}, hi{0.0, 0.0};
    int left = -1, right = -1;  ///< children, -1 for a leaf
    int begin = 0, end = 0;     ///< range in m_order for a leaf
  };
  int build_node(int begin, int end, std::vector<mesh::Vec2>& centroid);
  void cell_box(int c, mesh::Vec2& lo, mesh::Vec2& hi) const;

  const mesh::Mesh2D& m_mesh;
  std::vector<int> m_order;
  std::vector<Node> m_nodes;
  int m_fallbacks = 0;
};

// ---------------------------------------------------------------------------------------------
// Reconstruction of the primitive variables

/// Primitive cell values and least-squares cell gradients of a state U, computed as FiniteVolume
/// computes them for its reconstruction (file comment), evaluated on demand per cell.
class PrimitiveReconstruction {
 public:
  /// Copies U, converts it to primitive variables and builds the gradient coefficients on the
  /// current geometry of fv.mesh(). `fv` must outlive the next calls. O(N).
  void prepare(const FiniteVolume& fv, const Eigen::VectorXd& U);
  /// Number of variables per cell (4 or 5).
  int n_var() const { return m_nv; }
  /// Primitive values of cell c (n_var entries).
  const double* cell_value(int c) const { return m_W.data() + static_cast<std::size_t>(c) * m_nv; }
  /// Gradients of the primitive variables in cell c into g[0..n_var).
  void gradient(int c, mesh::Vec2* g) const;
  /// W(x) = W_c + grad W_c . (x - x_c) into W[0..n_var); falls back to the cell value when the
  /// reconstructed rho or p is not positive.
  void value(int c, const mesh::Vec2& x, double* W) const;

 private:
  void boundary_value(int f, double* q) const;

  const FiniteVolume* m_fv = nullptr;
  Eigen::VectorXd m_U;  ///< copy of the state (conservative)
  int m_nv = 0;
  Eigen::VectorXd m_W;
};

// ---------------------------------------------------------------------------------------------
// Probes

/// Sampled quantity (config words "pressure", "density", "u", "v", "cp", "mach").
enum class ProbeQuantity { pressure, density, u, v, cp, mach };
/// Config word of a quantity.
std::string probe_quantity_name(ProbeQuantity q);
/// All quantity words, in enum order.
std::vector<std::string> probe_quantity_names();
/// Quantity of a config word; throws std::invalid_argument listing the allowed words.
ProbeQuantity parse_probe_quantity(const std::string& word);
/// The quantity from a primitive state W (rho, u, v, p[, nu_tilde]) (file comment for units).
double probe_quantity(const double* W, ProbeQuantity q, const Freestream& fs);

/// One probe: a name (history column stem; letters, digits, '_', '-', '.') and its position in
/// the mesh as built (chords).
struct ProbeSpec {
  std::string name;
  mesh::Vec2 position{0.0, 0.0};
};

/// The [probes] section.
struct ProbeConfig {
  /// Probes given in the input; empty: the runner uses the default sensor
  /// (default_sensor_position).
  std::vector<ProbeSpec> probes;
  bool follow_mesh = true;  ///< probes move with the mesh (ProbeSet::move)
  /// Position of probes.x in the input (or of the section), for errors found after meshing.
  core::SourcePos where;
  std::string key_path = "probes.x";

  /// Parses [probes]: `names` (array of strings, optional, default "probe0", "probe1", ...),
  /// `x`, `y` (arrays of floats of equal length, default empty = the default sensor),
  /// `follow_mesh` (boolean, default true). Works on an absent section (all defaults). When
  /// `mesh` is given, every probe must lie inside it. Calls the section's unknown-key check.
  /// Throws core::ConfigError (FILE:LINE:COL: probes.<key>: problem naming the probe; allowed:
  /// ...) for unequal lengths, bad or duplicate names, non-finite coordinates, unknown keys and
  /// points outside the mesh.
  static ProbeConfig parse(core::Section s, const mesh::Mesh2D* mesh = nullptr);
};

/// Default sensor station as a fraction of the channel outlet station: x_s/c = 0.10 for the
/// default outlet x/c = 0.15 (mesh.channel.outlet_x), scaled with the outlet when it moves.
inline constexpr double kSensorOutletFraction = 0.10 / 0.15;
/// Sensor station x/c on bodies without a channel.
inline constexpr double kSensorStationNoChannel = 0.10;

/// The default sensor: the point of the upper surface ("wall" faces of the mesh) at
/// x/c = kSensorOutletFraction * channel outlet_x (kSensorStationNoChannel without a channel),
/// moved into the fluid along the wall face's normal by half the height of the wall cell there
/// (cell area / face length), so that it lies inside the first cell layer. Throws
/// std::invalid_argument when the mesh has no airfoil body or no "wall" face on the upper
/// surface at that station.
mesh::Vec2 default_sensor_position(const mesh::BuiltMesh& built);

/// A set of located probes on one mesh.
class ProbeSet {
 public:
  /// Locates every probe. `mesh` must outlive the set and keep its topology. Throws
  /// std::invalid_argument naming the probe (name and position) when a point is outside the mesh,
  /// and for empty or duplicate names.
  ProbeSet(const mesh::Mesh2D& mesh, std::vector<ProbeSpec> specs, bool follow_mesh = true);

  int size() const { return static_cast<int>(m_specs.size()); }
  bool follow_mesh() const { return m_follow; }
  /// Name and reference position X0 of probe i.
  const ProbeSpec& spec(int i) const { return m_specs[i]; }
  /// Current position of probe i (X0, or displaced(X0) after move()).
  const mesh::Vec2& position(int i) const { return m_pos[i]; }
  /// Cell containing probe i.
  int cell(int i) const { return m_cell[i]; }

  /// Full search of every probe at its current position (after the mesh moved with
  /// follow_mesh = false, or to reset). Refits the tree. Throws like the constructor.
  void locate();
  /// After the nodes moved with the displacement field `displaced` (reference position ->
  /// current position): with follow_mesh, probe i moves to displaced(X0_i); then every probe is
  /// re-located by walking from its previous cell (full search as fallback). Throws
  /// std::runtime_error naming the probe when it left the mesh.
  void move(const std::function<mesh::Vec2(mesh::Vec2)>& displaced);

  /// Primitive state W (n_var entries) at every probe (file comment: reconstruction).
  std::vector<Eigen::VectorXd> sample_primitive(const FiniteVolume& fv, const Eigen::VectorXd& U);
  /// One quantity at every probe.
  std::vector<double> sample(const FiniteVolume& fv, const Eigen::VectorXd& U, ProbeQuantity q);

  const CellLocator& locator() const { return m_locator; }

 private:
  [[noreturn]] void outside(int i) const;

  const mesh::Mesh2D& m_mesh;
  std::vector<ProbeSpec> m_specs;
  bool m_follow = true;
  std::vector<mesh::Vec2> m_pos;
  std::vector<int> m_cell;
  CellLocator m_locator;
  PrimitiveReconstruction m_rec;
};

/// The runner's probes: cfg.probes, or the default sensor named "sensor" when none are given,
/// with cfg.follow_mesh. Throws core::ConfigError at cfg.where naming the probe when a point
/// lies outside the mesh.
ProbeSet make_probe_set(const mesh::BuiltMesh& built, const ProbeConfig& cfg);

}  // namespace flow
