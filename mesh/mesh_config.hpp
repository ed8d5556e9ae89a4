#pragma once
/// The [mesh] configuration table as a typed struct.
#include <array>
#include <filesystem>
#include <string>

#include "mesh/channel.hpp"
#include "solver/core/config.hpp"

namespace mesh {

/// Structured verification meshes ([mesh.structured]).
struct StructuredConfig {
  int nx = 32, ny = 32;
  std::string variant = "quad";  ///< quad | tri | mixed | perturbed
  double perturbation = 0.1;     ///< fraction of the local spacing (variant = perturbed)
  std::array<double, 2> x_range{0.0, 1.0}, y_range{0.0, 1.0};  ///< rectangle extents
  double half_width = 1.0;                                     ///< box
  int upstream_cells = 8;    ///< flat plate: cells ahead of the leading edge
  double wall_growth = 1.2;  ///< flat plate: wall-normal growth ratio
};

/// Every [mesh] key; spacings are the level-1 values (see `level`).
struct MeshConfig {
  int level = 1;  ///< 0 quick, 1 default, 2 fine, 3 finer: each level halves every spacing
  std::string body = "naca";  ///< naca | naca0012_tmr | circle | points | file | rectangle | ...
  std::string naca = "4412";
  std::string trailing_edge = "open";  ///< open | sharp
  double circle_radius = 0.5;
  std::filesystem::path points_file;
  std::string farfield = "circle";  ///< circle | rectangle
  double farfield_radius = 100.0;
  std::array<double, 2> farfield_centre{0.5, 0.0};
  std::array<double, 2> rectangle_x{-20.0, 40.0}, rectangle_y{-20.0, 20.0};
  double first_cell_height = 1e-4;
  double growth_ratio = 1.15;
  int layers = 0;  ///< 0: derived from layer_thickness
  double layer_thickness = 0.04;
  double fan_angle_deg = 179.0;  ///< convex wall corners turning more than this get a ray fan
  double surface_spacing = 0.008;
  double leading_edge_spacing = 0.0015;
  double trailing_edge_spacing = 0.0015;
  double field_growth = 0.12;
  double farfield_spacing = 10.0;
  ChannelParams channel;
  std::filesystem::path file;        ///< Gmsh mesh to import (body = file)
  int split = 0;                     ///< refinement splits of an imported mesh
  std::string import_body = "none";  ///< none | naca | naca0012_tmr | circle: projection target
  std::string renumber = "rcm";      ///< rcm | none: cell order of the built mesh (renumber.hpp)
  StructuredConfig structured;
};

/// Parse the [mesh] section (calls finish(): unknown keys are errors). Throws core::ConfigError
/// naming the key, the allowed range and the position in the file.
MeshConfig parse_mesh_config(core::Section s);

/// Cells along one direction of a structured mesh at `level`: round(n * 2^(level - 1)), >= 1.
int level_count(int n, int level);

/// Cells (triangles counted one by one) of the structured mesh that `cfg` describes at its level
/// (body = rectangle, box or flat_plate); 0 for other bodies.
long structured_cells(const MeshConfig& cfg);

/// Largest structured mesh parse_mesh_config accepts (cells at the chosen level): every count,
/// index and offset of the mesh stays far inside int.
inline constexpr long max_structured_cells = 1L << 24;

}  // namespace mesh
