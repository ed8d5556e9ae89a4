#pragma once
/// Bleed-channel diagnostics: mass flow, jet velocity, momentum coefficient, pressure drop and
/// the forces on the two wall pieces the channel separates (history columns of the case runner).
///
/// Cross-sections. A section is a chain of interior mesh faces from a node of the fore channel
/// wall (tag channel_fore) to a node of the aft wall (tag channel_aft): the shortest path in the
/// graph of interior faces (Dijkstra, face lengths of the mesh as built) between the two wall
/// nodes. Any such chain cuts the channel in two, so by the divergence theorem the sum of the
/// face fluxes over it is the flux through the channel. Three sections are built once, from the
/// reference geometry (the face chains are topological and stay valid when the mesh moves):
///  - inlet mouth: between the ends of the two wall tags on the inlet (lower-surface) side; the
///    mouths are where the tags channel_fore / channel_aft end (their polyline end nodes);
///  - constriction: between the wall nodes nearest to ChannelGeometry::constriction_fore() and
///    constriction_aft() (a staircase when those nodes are not on one grid line);
///  - outlet mouth: between the tag ends on the outlet (upper-surface) side.
/// On the generated NACA 4412 bleed meshes (mesh/generator.cpp) the channel is a structured
/// I x J quad block whose rows j = 0 and j = J are the boundary faces of channel_fore and
/// channel_aft; the mouths are its first and last grid lines i = 0 and i = I, straight lines of
/// J interior faces between the block and the surface layer cells, i.e. exactly the faces through
/// which the channel cells exchange mass with the outer flow. The mass flows are therefore taken
/// from the face fluxes of those actual mouth faces (there are no boundary faces across a mouth).
/// Sign convention: positive from the inlet towards the outlet (the face sign is +1 when its
/// normal points downstream, taken from the walking direction of the chain, not from the
/// individual face normals).
///
/// Definitions (units of gas.hpp: chord c = 1, rho_inf = |u_inf| = 1, per unit span):
///  - mass flow through section S:  mdot_S = sum_{f in S} sign_f F_rho,f |f|, with F_rho |f| the
///    mass component of FiniteVolume::face_flux() (the numerical flux of the residual). The bleed
///    mass flow is mdot = mdot_outlet.
///    Conservation: mdot_outlet - mdot_inlet = sum over the channel cells (between the mouths)
///    of the mass residual R_rho, exactly (walls carry no mass flux), so in a converged steady
///    state the sections agree to the residual level; `channel_mass_residual` reports that sum.
///  - moving mesh: the face fluxes are relative to the moving faces, F_rho = rho (u.n - v_g.n),
///    with the face grid speeds the FiniteVolume holds (set_face_grid_speed, which
///    BdfIntegrator::step sets to the GCL grid flux of the step it last took). So on an ALE mesh
///    mdot_S is the rate at which mass crosses the moving section S, and the identity above reads
///    mdot_outlet - mdot_inlet = -d/dt (mass of the moving channel cells) in the discrete BDF
///    sense. Evaluate after the step, before the FiniteVolume's grid speeds change.
///  - face states: W_f = (W_L(x_f) + W_R(x_f)) / 2, the average of the two one-sided linear
///    reconstructions (probe.hpp PrimitiveReconstruction; exact for linear fields);
///  - section averages: <q>_S = sum q_f |f| / sum |f| (length-weighted), width_S = sum |f|;
///  - mean jet velocity: V_jet = mdot / (<rho>_outlet width_outlet) (relative to the moving
///    outlet faces on an ALE mesh);
///  - momentum coefficient: C_mu = mdot V_jet / (q_inf c), q_inf = rho_inf |u_inf|^2 / 2 (= 0.5),
///    c the reference chord of the force coefficients (ForceReference::chord, default 1);
///  - pressure drop: dp = <p>_inlet - <p>_outlet (units of rho_inf u_inf^2).
///
/// Wall pieces. The channel cuts the airfoil into two solid pieces: the pieces are the connected
/// components (through shared nodes) of the faces of the wall tags (the tags whose boundary
/// condition is a wall, FiniteVolume::wall_tags()); the fore piece is the one containing the
/// channel_fore faces (the nose piece of the generated meshes: its outer "wall" faces plus
/// channel_fore), the aft piece the one containing channel_aft (the main body). On the generated
/// meshes each piece is a closed contour and every wall face belongs to one of the two, so
/// fore_piece + aft_piece = the total force. Coefficients as in forces.hpp (integrate_forces).
#include <Eigen/Core>
#include <string>
#include <vector>

#include "mesh/channel.hpp"
#include "mesh/mesh2d.hpp"
#include "solver/numerics/finite_volume.hpp"
#include "solver/numerics/forces.hpp"
#include "solver/numerics/probe.hpp"

namespace flow {

/// Where the three sections are (geometry input of ChannelDiagnostics).
struct ChannelStations {
  std::string fore_tag = "channel_fore";
  std::string aft_tag = "channel_aft";
  /// Points near the mouth corners: the end of each wall tag nearest to them is that mouth's end.
  mesh::Vec2 inlet_fore{0.0, 0.0}, inlet_aft{0.0, 0.0};
  mesh::Vec2 outlet_fore{0.0, 0.0}, outlet_aft{0.0, 0.0};
  /// Wall points of the middle section (the constriction): the nearest wall nodes are used.
  mesh::Vec2 section_fore{0.0, 0.0}, section_aft{0.0, 0.0};
  /// Channel direction (inlet -> outlet) at the three sections; only its side matters.
  mesh::Vec2 inlet_direction{1.0, 0.0}, section_direction{1.0, 0.0}, outlet_direction{1.0, 0.0};

  /// The stations of a generated channel: mouth corners fore_wall(fore_s0), aft_wall(aft_s0),
  /// fore_wall(fore_s1), aft_wall(aft_s1); the constriction wall points; centreline tangents.
  static ChannelStations from_geometry(const mesh::ChannelGeometry& g);
};

/// One cross-section: a chain of interior faces from the fore wall to the aft wall.
struct ChannelSection {
  std::vector<int> faces;  ///< in walking order from the fore node to the aft node
  std::vector<int> sign;   ///< +1 when the face normal points downstream, else -1
  int fore_node = -1, aft_node = -1;
};

/// Values of one evaluation (file comment for the definitions). Mass flows in rho_inf |u_inf| c
/// per unit span, positive from the inlet towards the outlet, relative to moving faces;
/// velocities in |u_inf|, pressures in rho_inf |u_inf|^2, widths in c.
struct ChannelFlow {
  double mdot_inlet = 0.0;               ///< through the inlet mouth
  double mdot_constriction = 0.0;        ///< through the constriction section
  double mdot_outlet = 0.0;              ///< through the outlet mouth
  double mdot = 0.0;                     ///< the bleed mass flow, = mdot_outlet
  double channel_mass_residual = 0.0;    ///< sum of R_rho over the channel cells
  double outlet_width = 0.0;             ///< length of the outlet section
  double outlet_density = 0.0;           ///< <rho> over the outlet section
  double v_jet = 0.0;                    ///< mean jet velocity at the outlet
  double c_mu = 0.0;                     ///< momentum coefficient
  double p_inlet = 0.0, p_outlet = 0.0;  ///< <p> over the mouths
  double dp = 0.0;                       ///< p_inlet - p_outlet
  /// Forces on the wall piece containing channel_fore / channel_aft (quiet NaN when the
  /// channel walls have no wall condition, see find_wall_pieces).
  ForceCoefficients fore_piece;
  ForceCoefficients aft_piece;
};

class ChannelDiagnostics {
 public:
  /// Finds the sections on `mesh` (as built; it must outlive this object and keep its topology)
  /// and the channel cells between the mouths. `forces`: chord and moment centre of the piece
  /// coefficients (the runner's [forces] reference). Throws std::invalid_argument naming the tag
  /// when a wall tag is missing or is not one open polyline, and when the sections do not
  /// enclose a part of the mesh (no interior-face path between the walls, or the mouths do not
  /// cut the channel off from the rest of the mesh).
  ChannelDiagnostics(const mesh::Mesh2D& mesh, const ChannelStations& stations,
                     const ForceReference& forces = {});
  /// Same with ChannelStations::from_geometry(channel).
  ChannelDiagnostics(const mesh::Mesh2D& mesh, const mesh::ChannelGeometry& channel,
                     const ForceReference& forces = {});

  const ChannelSection& inlet() const { return m_inlet; }
  const ChannelSection& constriction() const { return m_constriction; }
  const ChannelSection& outlet() const { return m_outlet; }
  /// Cells between the inlet and the outlet mouth, ascending.
  const std::vector<int>& channel_cells() const { return m_cells; }

  /// Signed mass flow through `s` from a face-flux array laid out like
  /// FiniteVolume::face_flux() (n_faces * n_var).
  static double mass_flow(const ChannelSection& s, const std::vector<double>& face_flux, int n_var);
  /// Length of a section on the current geometry.
  double width(const ChannelSection& s) const;

  /// Splits the faces of `wall_tags` into the fore and aft wall pieces (file comment); evaluate()
  /// calls it with fv.wall_tags() when those differ from the last call. When channel_fore or
  /// channel_aft is not among the wall tags (a channel without wall conditions, e.g. the
  /// dirichlet boundaries of manufactured solutions) the pieces are undefined: empty, and the
  /// piece coefficients of evaluate() are quiet NaN. Throws std::invalid_argument naming both
  /// tags when they lie in one connected piece (the channel does not separate the walls).
  void find_wall_pieces(const std::vector<std::string>& wall_tags);
  /// Whether the last find_wall_pieces found the two pieces.
  bool wall_pieces_defined() const { return m_pieces_defined; }
  /// Boundary faces of the fore / aft wall piece, ascending (empty when undefined).
  const std::vector<int>& fore_piece() const { return m_piece_faces[0]; }
  const std::vector<int>& aft_piece() const { return m_piece_faces[1]; }

  /// The runner's per-step call. Evaluates every quantity for the conservative state U on the
  /// current geometry and grid motion of `fv` (built on the same mesh): calls fv.residual(U, .)
  /// (which refreshes fv.face_flux() for this U, relative to the face grid speeds fv holds),
  /// reconstructs the face states and integrates fv.wall_outputs(U) over the two wall pieces.
  /// Cost: one residual, one gradient reconstruction and one wall-output evaluation.
  ChannelFlow evaluate(FiniteVolume& fv, const Eigen::VectorXd& U);

 private:
  ChannelSection section_between(int fore_node, int aft_node, const mesh::Vec2& direction) const;
  void find_channel_cells();
  /// Length-weighted averages of rho and p over s into rho, p.
  void averages(const ChannelSection& s, double& rho, double& p) const;

  const mesh::Mesh2D& m_mesh;
  std::string m_fore_tag, m_aft_tag;
  ForceReference m_force_ref;
  std::vector<std::string> m_piece_wall_tags;  ///< wall tags of the last find_wall_pieces
  bool m_have_pieces = false;                  ///< find_wall_pieces has run
  bool m_pieces_defined = false;               ///< both channel tags are walls
  std::vector<int> m_piece_faces[2];           ///< fore, aft
  std::vector<int> m_piece_of_face;            ///< per face: 0 fore, 1 aft, -1 neither
  std::vector<int> m_adj_offsets, m_adj_node, m_adj_face;  ///< node graph of interior faces
  ChannelSection m_inlet, m_constriction, m_outlet;
  std::vector<int> m_cells;
  PrimitiveReconstruction m_rec;
  Eigen::VectorXd m_R;
};

}  // namespace flow
