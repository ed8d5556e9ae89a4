#pragma once
/// Geometry of the bleed channel: a smooth passage through the airfoil from an inlet on the lower
/// surface near the leading edge to an outlet on the upper surface.
///
/// The centreline is a cubic Hermite curve c(s), s in [0, 1], from the lower-surface point at
/// chord station `inlet_x` to the upper-surface point at `outlet_x`, with end tangents along the
/// inward surface normal at the inlet and the outward normal at the outlet (so the channel meets
/// the surface normally), of length `tangent_scale` * |c(1) - c(0)|. The walls are the offsets
/// c(s) +/- (w/2) n(s) (n the unit normal of the centreline), cut where they cross the airfoil.
/// The channel splits the section into a nose piece (leading-edge side, wall "channel_fore") and
/// the main body (wall "channel_aft"). Units: chords.
#include <memory>
#include <string>
#include <vector>

#include "mesh/mesh2d.hpp"
#include "mesh/naca.hpp"

namespace mesh {

/// Channel parameters (the [mesh.channel] table).
struct ChannelParams {
  bool enabled = true;
  double inlet_x = 0.01;       ///< chord station of the inlet centre on the lower surface
  double outlet_x = 0.15;      ///< chord station of the outlet centre on the upper surface
  double width = 0.01;         ///< channel width w0 (chords)
  double tangent_scale = 1.0;  ///< Hermite end-tangent length / inlet-outlet distance
  double constriction = 0.5;   ///< centreline station s of the constriction (ALE plunge centre)
  /// Block the channel with a solid plug (the motion-only reference of docs/plant.md): the
  /// channel grid columns whose centres lie within half a channel width (along the channel) of
  /// the fraction `plug_station` of the channel length are left out, and the faces that bound
  /// the gap get the wall tag "channel_plug". The walls keep their shape and motion.
  bool plug = false;
  double plug_station = 0.15;  ///< fraction of the channel length from the inlet mouth
};

/// The channel as built on one airfoil. Everything the ALE module needs is exposed.
class ChannelGeometry {
 public:
  /// Validates and builds. Throws std::invalid_argument naming the mesh.channel key for: a body
  /// that is not an airfoil, stations outside (0, 1), a channel wider than the local thickness
  /// (a wall leaves the airfoil), a channel that would cut the trailing or leading edge, or a
  /// centreline curved so tightly that the walls fold (curvature radius below w/2).
  ChannelGeometry(std::shared_ptr<const Body> body, const ChannelParams& p);

  const ChannelParams& params() const { return m_p; }
  /// Centreline point, unit tangent (inlet -> outlet) and unit normal towards the fore wall.
  Vec2 centre(double s) const;
  Vec2 tangent(double s) const;
  Vec2 fore_normal(double s) const;
  Vec2 fore_wall(double s) const { return centre(s) + 0.5 * m_p.width * fore_normal(s); }
  Vec2 aft_wall(double s) const { return centre(s) - 0.5 * m_p.width * fore_normal(s); }

  /// Centreline stations where the fore and aft walls cross the airfoil surface (inlet, outlet).
  double fore_s0() const { return m_fs0; }
  double fore_s1() const { return m_fs1; }
  double aft_s0() const { return m_as0; }
  double aft_s1() const { return m_as1; }
  /// Airfoil parameters (piece 0 of the body) of the four mouth corners.
  double t_fore_in() const { return m_tfi; }
  double t_aft_in() const { return m_tai; }
  double t_fore_out() const { return m_tfo; }
  double t_aft_out() const { return m_tao; }

  // --- for the ALE module ------------------------------------------------------------------------
  /// Constriction point c(s_c), the local channel direction, the two wall points and the width w0.
  Vec2 constriction_point() const { return centre(m_p.constriction); }
  Vec2 constriction_direction() const { return tangent(m_p.constriction); }
  Vec2 constriction_fore() const { return fore_wall(m_p.constriction); }
  Vec2 constriction_aft() const { return aft_wall(m_p.constriction); }
  double width() const { return m_p.width; }
  /// Length of the centreline between its surface points (chords).
  double centreline_length() const;

 private:
  Vec2 hermite(double s) const;
  Vec2 hermite_d(double s) const;
  double crossing(bool fore, bool towards_outlet) const;

  std::shared_ptr<const Body> m_body;
  ChannelParams m_p;
  Vec2 m_p0, m_p1, m_m0, m_m1;
  double m_sign = 1.0;
  double m_fs0 = 0, m_fs1 = 1, m_as0 = 0, m_as1 = 1;
  double m_tfi = 0, m_tai = 0, m_tfo = 0, m_tao = 0;
};

}  // namespace mesh
