#include "mesh/mesh_config.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace mesh {

namespace {

std::array<double, 2> pair(core::Section& s, const char* key, std::array<double, 2> def,
                           const char* doc, bool increasing) {
  const std::vector<double> v =
      s.numbers(key, std::vector<double>{def[0], def[1]}, core::Range::any(), doc, 2);
  if (increasing && !(v[0] < v[1])) s.fail(key, "the first value must be below the second");
  return {v[0], v[1]};
}

}  // namespace

MeshConfig parse_mesh_config(core::Section s) {
  MeshConfig c;
  c.level = static_cast<int>(s.integer("level", 1, core::Range::closed(0, 3),
                                       "refinement level: 0 quick (~13k cells), 1 default "
                                       "(~55k), 2 fine (4x), 3 finer; each halves all spacings"));
  c.body = s.choice(
      "body",
      {"naca", "naca0012_tmr", "circle", "points", "file", "rectangle", "flat_plate", "box"},
      "naca",
      "what to mesh: a body in a far field, an imported file or a "
      "structured verification mesh");
  c.naca = s.string("naca", "4412", "NACA 4-digit code of body = naca (chord 1, at 0 degrees)");
  try {
    (void)Naca4::from_code(c.naca, false);
  } catch (const std::invalid_argument& e) {
    s.fail("naca", e.what(), "four digits, e.g. \"4412\"");
  }
  c.trailing_edge = s.choice("trailing_edge", {"open", "sharp"}, "open",
                             "NACA trailing edge: open (x^4 coefficient 0.1015) or sharp (0.1036)");
  c.circle_radius = s.number("circle_radius", 0.5, core::Range::positive(),
                             "radius of body = circle (chords), centred at the origin");
  if (c.body == "points") {
    c.points_file = s.file("points_file", std::nullopt, true,
                           "closed outline of body = points: one \"x y\" pair per line");
  }
  c.farfield = s.choice("farfield", {"circle", "rectangle"}, "circle",
                        "outer boundary: circle (tag farfield) or rectangle (tags inlet, outlet, "
                        "top, bottom)");
  c.farfield_radius = s.number("farfield_radius", 100.0, core::Range::positive(),
                               "far-field circle radius (chords)");
  c.farfield_centre =
      pair(s, "farfield_centre", {0.5, 0.0}, "far-field circle centre (chords)", false);
  c.rectangle_x =
      pair(s, "rectangle_x", {-20.0, 40.0}, "rectangle far field: x extent (chords)", true);
  c.rectangle_y =
      pair(s, "rectangle_y", {-20.0, 20.0}, "rectangle far field: y extent (chords)", true);
  c.first_cell_height = s.number("first_cell_height", 1e-4, core::Range::open(0.0, 0.1),
                                 "wall-normal height of the first layer cell at level 1 (chords)");
  c.growth_ratio = s.number("growth_ratio", 1.15, core::Range::open(1.0, 2.0),
                            "layer growth ratio at level 1 (level L uses r^(2^(1-L)))");
  c.layers = static_cast<int>(s.integer("layers", 0, core::Range::closed(0, 400),
                                        "layer cells at level 1 (doubled per level); 0 = derive "
                                        "from layer_thickness"));
  // layer_thickness only means something with layers = 0, and is only read (and resolved) then,
  // so that the resolved configuration of either choice is itself a valid one.
  if (c.layers > 0 && s.has("layer_thickness")) {
    s.fail("layer_thickness", "give either layers > 0 or layer_thickness, not both",
           "layer_thickness with layers = 0 (or absent)");
  }
  if (c.layers == 0) {
    c.layer_thickness = s.number("layer_thickness", 0.04, core::Range::open(0.0, 1.0),
                                 "total layer thickness (chords) when layers = 0");
  }
  c.fan_angle_deg = s.number(
      "fan_angle", 179.0, core::Range::open(0.0, 180.0),
      "wall corners whose direction turns by more than this (degrees; a sharp trailing edge of "
      "wedge angle w turns by 180 - w) get a fan of layer rays (triangles at the corner, quads "
      "above) instead of one bisector ray");
  c.surface_spacing = s.number("surface_spacing", 0.008, core::Range::open(0.0, 0.5),
                               "largest surface point spacing at level 1 (chords)");
  c.leading_edge_spacing = s.number("leading_edge_spacing", 0.0015, core::Range::open(0.0, 0.5),
                                    "surface spacing at the leading edge at level 1 (chords)");
  c.trailing_edge_spacing = s.number("trailing_edge_spacing", 0.0015, core::Range::open(0.0, 0.5),
                                     "surface spacing at the trailing edge at level 1 (chords)");
  c.field_growth = s.number("field_growth", 0.12, core::Range::open(0.0, 1.0),
                            "growth of the triangle size with distance from the layers at "
                            "level 1 (size per distance, dimensionless)");
  c.farfield_spacing = s.number("farfield_spacing", 10.0, core::Range::positive(),
                                "largest triangle edge and far-field spacing at level 1 (chords)");
  if (c.layers == 0 && c.first_cell_height >= c.layer_thickness) {
    s.fail("first_cell_height", "the first cell is thicker than layer_thickness");
  }

  core::Section ch = s.sub("channel", "bleed channel through the airfoil");
  c.channel.enabled =
      ch.boolean("enabled", c.body == "naca",
                 "cut the bleed channel (default: true for body = naca, else false)");
  c.channel.inlet_x = ch.number("inlet_x", 0.01, core::Range::open(0.0, 1.0),
                                "chord station of the inlet centre on the lower surface");
  c.channel.outlet_x = ch.number("outlet_x", 0.15, core::Range::open(0.0, 1.0),
                                 "chord station of the outlet centre on the upper surface");
  c.channel.width = ch.number("width", 0.01, core::Range::open(0.0, 0.2),
                              "channel width w0 normal to the centreline (chords)");
  c.channel.tangent_scale = ch.number("tangent_scale", 1.0, core::Range::closed(0.1, 3.0),
                                      "Hermite end-tangent length / inlet-outlet distance");
  c.channel.constriction = ch.number("constriction", 0.5, core::Range::open(0.0, 1.0),
                                     "centreline station s of the constriction (ALE plunge)");
  c.channel.plug = ch.boolean("plug", false,
                              "close the channel with a solid plug one width long (wall tag "
                              "channel_plug): the same wall motion without bleed");
  c.channel.plug_station = ch.number("plug_station", 0.15, core::Range::open(0.0, 1.0),
                                     "where the plug sits: fraction of the channel length from "
                                     "the inlet mouth");
  ch.finish();

  if (c.body == "file") {
    c.file = s.file("file", std::nullopt, true, "Gmsh 2.2/4.1 mesh to import (body = file)");
  }
  c.split = static_cast<int>(s.integer("split", 0, core::Range::closed(0, 4),
                                       "times an imported mesh is split (each 4x the cells)"));
  c.import_body = s.choice("import_body", {"none", "naca", "naca0012_tmr", "circle"}, "none",
                           "true body of an imported mesh: new wall nodes of split are projected "
                           "onto it (naca uses naca and trailing_edge)");
  c.renumber = s.choice("renumber", {"rcm", "none"}, "rcm",
                        "cell order: rcm = reverse Cuthill-McKee (memory locality, faster on 2 "
                        "threads), none = the order the mesher or the file gives");

  core::Section st = s.sub("structured", "structured verification meshes");
  auto& g = c.structured;
  g.nx = static_cast<int>(st.integer("nx", 32, core::Range::closed(1, 100000), "cells along x"));
  g.ny = static_cast<int>(st.integer("ny", 32, core::Range::closed(1, 100000), "cells along y"));
  g.variant = st.choice("variant", {"quad", "tri", "mixed", "perturbed"}, "quad",
                        "cells: quads, triangles, a quad/triangle checkerboard or perturbed quads");
  g.perturbation = st.number("perturbation", 0.1, core::Range::closed(0.0, 0.3),
                             "node perturbation / local spacing (variant = perturbed)");
  g.x_range = pair(st, "x_range", {0.0, 1.0}, "rectangle x extent", true);
  g.y_range = pair(st, "y_range", {0.0, 1.0}, "rectangle y extent", true);
  g.half_width = st.number("half_width", 1.0, core::Range::positive(), "box half width");
  g.upstream_cells =
      static_cast<int>(st.integer("upstream_cells", 8, core::Range::closed(1, 100000),
                                  "flat plate: cells ahead of the leading edge"));
  g.wall_growth = st.number("wall_growth", 1.2, core::Range::open(1.0, 2.0),
                            "flat plate: wall-normal growth ratio");
  const long cells = structured_cells(c);
  if (cells > max_structured_cells) {
    const std::string counts =
        c.body == "box" ? fmt::format("nx = {} in both directions", g.nx)
        : c.body == "flat_plate"
            ? fmt::format("upstream_cells = {}, nx = {}, ny = {}", g.upstream_cells, g.nx, g.ny)
            : fmt::format("nx = {}, ny = {}", g.nx, g.ny);
    st.fail("nx",
            fmt::format("body = {} at level {} has {} cells ({}, variant = {}), more than the "
                        "limit of {}",
                        c.body, c.level, cells, counts, g.variant, max_structured_cells),
            fmt::format("at most {} cells at the chosen level", max_structured_cells));
  }
  st.finish();
  s.finish();
  return c;
}

int level_count(int n, int level) {
  return std::max(1, static_cast<int>(std::lround(n * std::pow(2.0, level - 1))));
}

long structured_cells(const MeshConfig& cfg) {
  const StructuredConfig& g = cfg.structured;
  const auto cells = [&](long nx, long ny) {
    const long quads = nx * ny;
    if (g.variant == "tri") return 2 * quads;
    // mixed: the cells with even i + j are split in two triangles.
    if (g.variant == "mixed") return quads + (quads + (nx % 2) * (ny % 2)) / 2;
    return quads;
  };
  if (cfg.body == "rectangle")
    return cells(level_count(g.nx, cfg.level), level_count(g.ny, cfg.level));
  if (cfg.body == "box") return cells(level_count(g.nx, cfg.level), level_count(g.nx, cfg.level));
  if (cfg.body == "flat_plate")
    return (static_cast<long>(level_count(g.upstream_cells, cfg.level)) +
            level_count(g.nx, cfg.level)) *
           level_count(g.ny, cfg.level);
  return 0;
}

}  // namespace mesh
