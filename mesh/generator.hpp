#pragma once
/// Mesh generation entry point: `build_mesh(MeshConfig)` dispatches by body name through a
/// name-to-factory map (body-fitted hybrid meshes, Gmsh import + split, structured meshes).
///
/// Body-fitted meshes: the wall outline (with the bleed channel cut out when enabled) is
/// discretised, quadrilateral layers are extruded from it (and a structured quad grid fills the
/// channel), and CGAL fills the rest up to the far field with a graded constrained Delaunay
/// triangulation that conforms exactly to the layer edge. Tags: "wall" (outer surface of the nose
/// piece and the main body), "channel_fore" / "channel_aft" (the channel walls), "farfield"
/// (circle) or "inlet" / "outlet" / "top" / "bottom" (rectangle).
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "mesh/channel.hpp"
#include "mesh/mesh2d.hpp"
#include "mesh/mesh_config.hpp"
#include "mesh/naca.hpp"

namespace mesh {

/// Figures of a generated mesh (for logs and docs).
struct GenerationStats {
  int surface_points = 0;                   ///< points on the wall loop (channel mouths included)
  int layers = 0;                           ///< layer cells per column
  double first_height = 0.0, growth = 0.0;  ///< level-scaled layer parameters
  int layer_cells = 0, channel_cells = 0, triangles = 0;
  int fans = 0;          ///< convex corners with a fan
  int plug_columns = 0;  ///< channel grid columns left out for the plug (mesh.channel.plug)
};

/// A mesh and what the other modules need to know about it.
struct BuiltMesh {
  Mesh2D mesh;
  std::vector<std::string> wall_tags;      ///< no-slip wall tags present in the mesh
  std::shared_ptr<const Body> body;        ///< true body shape (null when unknown)
  std::optional<ChannelGeometry> channel;  ///< the bleed channel, when enabled
  GenerationStats stats;
};

/// Build the mesh described by `cfg` (throws std::invalid_argument / std::runtime_error with a
/// message naming the mesh.* key or the location for bad geometry, before any meshing).
BuiltMesh generate_mesh(const MeshConfig& cfg);
/// The mesh only.
Mesh2D build_mesh(const MeshConfig& cfg);
/// The body of a configuration (null for file/structured meshes without a known body).
std::shared_ptr<const Body> make_body(const MeshConfig& cfg);
/// The channel geometry of a configuration without meshing (nullopt when disabled).
std::optional<ChannelGeometry> channel_geometry(const MeshConfig& cfg);
/// Names accepted by mesh.body (the keys of the factory map).
std::vector<std::string> mesh_factories();

}  // namespace mesh
