#pragma once
/// Point distributions along curves and anisotropic quadrilateral layers extruded from a closed
/// wall loop.
#include <array>
#include <functional>
#include <vector>

#include "mesh/mesh2d.hpp"

namespace mesh {

/// Arc-length positions (0 and L included) of points along a curve with local target spacing:
/// `s` and `h` sample the arc length (increasing, s[0] = 0) and the spacing there. The count is
/// n = max(min_cells, round(I)), I = int_0^L ds / h, and point k sits where the integral reaches
/// k I / n (trapezoidal rule on the samples).
std::vector<double> distribute_by_size(const std::vector<double>& s, const std::vector<double>& h,
                                       int min_cells);

/// Parameters t (t0 and t1 included, monotone) of points on `curve` between t0 and t1 spaced by
/// `size(point)` (chords), using 2000 samples of the curve.
std::vector<double> curve_parameters(const std::function<Vec2(double)>& curve, double t0, double t1,
                                     const std::function<double(const Vec2&)>& size,
                                     int min_cells = 1);

/// Normalised positions in [0, 1] of a two-sided geometric distribution on a segment of length
/// `length`: spacing `h0` at 0 and `h1` at 1, growing by at most `growth` per cell, at most `hmax`.
std::vector<double> two_sided_distribution(double length, double h0, double h1, double growth,
                                           double hmax);

/// Parameters of the extruded layers.
struct LayerParams {
  double first_height = 1e-4;  ///< height of the first cell (chords)
  double growth = 1.15;        ///< maximum growth ratio of cell heights
  int layers = 30;             ///< number of cells across the layer
  /// The last cell height of each column is capped at outer_ratio x the local tangential spacing
  /// of the layer's outer edge (the growth of that column is reduced), so the layer ends in
  /// near-isotropic cells that match the triangles beyond (layers thin out where the surface
  /// spacing is fine: channel mouths, corners).
  double outer_ratio = 0.5;
  /// Convex corners turning by more than this (degrees) get a fan of rays (triangles at the
  /// corner in the first layer, quads above); milder corners get one bisector ray.
  double fan_angle_deg = 179.0;
  double fan_step_deg = 25.0;  ///< maximum angle between two fan rays (degrees)
  /// Largest angle (degrees) between the layer-edge directions of neighbouring columns: sharper
  /// turns (corners, the trailing edge) are spread over several columns. Near the wall the
  /// columns follow the local bisector normals; the direction blends to the spread one with
  /// weight (H_k / H_N)^2.
  double max_turn_deg = 8.0;
  /// Largest change of the layer thickness per unit length along the wall (dimensionless).
  double thickness_slope = 0.5;
  /// Taubin smoothing passes (lambda = 0.5, mu = -0.53) of the layer-edge points; the columns
  /// bend towards the smoothed tops away from the wall.
  int edge_smoothing = 20;
};

/// The extruded layers. Node indices 0 .. n-1 are the loop points; cells are node quadruples
/// (counter-clockwise; the 4th entry is -1 for the triangles of the fans).
struct LayerMesh {
  std::vector<Vec2> nodes;
  std::vector<std::array<int, 4>> cells;
  std::vector<int> outer;  ///< outer edge of the layers, closed loop, same orientation as input
  std::vector<double> outer_height;  ///< height of the last cell of each column (along `outer`)
  int n_fans = 0;                    ///< corners that received a fan
};

/// Extrude layers outward (to the right of the direction of travel) from the closed
/// counter-clockwise loop `loop` (no repeated end point). Rays follow smoothed bisector normals,
/// lengthened by 1 / cos(half turning angle) so that both adjacent edges get the nominal height.
/// Throws std::runtime_error naming the loop node when a cell would be inverted, degenerate or
/// non-convex (e.g. layers too thick for a concave region).
LayerMesh extrude_layers(const std::vector<Vec2>& loop, const LayerParams& p);

}  // namespace mesh
