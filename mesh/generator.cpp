/// Body-fitted hybrid mesh generation and the mesh factory map.
///
/// Levels: with f = 2^(1 - level) every spacing is multiplied by f (first-cell height, surface,
/// channel, field and far-field spacings), growth ratios become r^f (sqrt(r) per level) and layer
/// counts 1/f, so the layer thickness stays fixed while every cell halves per level.
/// Surface spacing: h_s(p) = min(h_max, min_k (h_k + (r - 1) |p - q_k|)) over the features q_k
/// (leading edge, trailing-edge corners, channel-mouth corners with h_k = h_1), the linear form of
/// a geometric growth by r per cell. Triangle size field (Lipschitz in the distance):
/// h(p) = min(h_far, min_e (|e| + g |p - m_e|)) over the edges e of the layer's outer edge
/// (midpoints m_e), g = field_growth f, so triangles start at the layer edge spacing and grow
/// linearly. Conformity: the outer layer loop is inserted as constrained edges and the CGAL
/// mesher never splits them (cgal_mesher.hpp), so every layer edge is a triangle edge; the Steiner
/// points are then smoothed under a quality guard (smooth.hpp).
#include "mesh/generator.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <map>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "mesh/aabb.hpp"
#include "mesh/boundary_layer.hpp"
#include "mesh/cgal_mesher.hpp"
#include "mesh/gmsh_io.hpp"
#include "mesh/renumber.hpp"
#include "mesh/smooth.hpp"
#include "mesh/split.hpp"
#include "mesh/structured.hpp"

namespace mesh {

namespace {

constexpr double kPi = std::numbers::pi;

double cross(const Vec2& a, const Vec2& b) {
  return a.x() * b.y() - a.y() * b.x();
}

/// Level-scaled parameters.
struct Scaled {
  double f = 1.0;
  double h1 = 1e-4, r = 1.15;
  int layers = 30;
  double h_max = 0.008, h_le = 0.0015, h_te = 0.0015;
  double field_growth = 0.12, h_far = 10.0;
};

Scaled scale(const MeshConfig& c) {
  Scaled s;
  s.f = std::pow(2.0, 1 - c.level);
  s.h1 = c.first_cell_height * s.f;
  s.r = std::pow(c.growth_ratio, s.f);
  if (c.layers > 0) {
    s.layers = std::max(1, static_cast<int>(std::lround(c.layers / s.f)));
  } else {
    s.layers = std::max(
        1, static_cast<int>(
               std::ceil(std::log(1.0 + c.layer_thickness * (s.r - 1.0) / s.h1) / std::log(s.r))));
  }
  s.h_max = c.surface_spacing * s.f;
  s.h_le = c.leading_edge_spacing * s.f;
  s.h_te = c.trailing_edge_spacing * s.f;
  s.field_growth = c.field_growth * s.f;
  s.h_far = c.farfield_spacing * s.f;
  return s;
}

/// Gathers nodes, cells and tagged edges.
struct Assembly {
  MeshInput in;
  int add_node(const Vec2& p) {
    in.nodes.push_back(p);
    return static_cast<int>(in.nodes.size()) - 1;
  }
};

BuiltMesh body_fitted(const MeshConfig& cfg, std::shared_ptr<const Body> body) {
  const Scaled sc = scale(cfg);
  BuiltMesh out;
  out.body = body;
  if (cfg.channel.enabled) out.channel.emplace(body, cfg.channel);
  const ChannelGeometry* ch = out.channel ? &*out.channel : nullptr;

  // Far-field geometry is checked before any meshing.
  const bool circle = cfg.farfield == "circle";
  const Vec2 fc(cfg.farfield_centre[0], cfg.farfield_centre[1]);
  for (const Vec2& q : body->polygon()) {
    const bool ok = circle
                        ? (q - fc).norm() < 0.5 * cfg.farfield_radius
                        : q.x() > cfg.rectangle_x[0] + 1.0 && q.x() < cfg.rectangle_x[1] - 1.0 &&
                              q.y() > cfg.rectangle_y[0] + 1.0 && q.y() < cfg.rectangle_y[1] - 1.0;
    if (!ok) {
      throw std::invalid_argument(circle ? "mesh.farfield_radius: the far-field circle must be "
                                           "at least twice as far as the body extends"
                                         : "mesh.rectangle_x / rectangle_y: the rectangle must "
                                           "clear the body by at least 1 chord");
    }
  }

  // --- channel grid (structured, clustered to both walls and both mouths) -----------------------
  std::vector<double> eta, xi;
  if (ch) {
    const double w = ch->width();
    eta = two_sided_distribution(w, sc.h1, sc.h1, sc.r, w / 8.0 * sc.f);
    xi = two_sided_distribution(ch->centreline_length(), 2.0 * sc.h1, 2.0 * sc.h1, sc.r,
                                std::min(sc.h_max, 0.25 * w * sc.f));
  }
  const int J = static_cast<int>(eta.size()) - 1, I = static_cast<int>(xi.size()) - 1;
  auto grid_point = [&](int i, int j) {
    const Vec2 F = ch->fore_wall(ch->fore_s0() + xi[i] * (ch->fore_s1() - ch->fore_s0()));
    const Vec2 A = ch->aft_wall(ch->aft_s0() + xi[i] * (ch->aft_s1() - ch->aft_s0()));
    return Vec2((1.0 - eta[j]) * F + eta[j] * A);
  };

  // --- wall loop
  // ----------------------------------------------------------------------------------
  std::vector<Vec2> feat_pts;
  std::vector<double> feat_h;
  if (body->is_airfoil()) {
    feat_pts = {body->features()[0], body->point(0, 0.0), body->point(0, 1.0)};
    feat_h = {sc.h_le, sc.h_te, sc.h_te};
  }
  if (ch) {
    for (const Vec2& q : {grid_point(0, 0), grid_point(0, J), grid_point(I, 0), grid_point(I, J)}) {
      feat_pts.push_back(q);
      feat_h.push_back(sc.h1);
    }
  }
  const double g_s = sc.r - 1.0;
  auto surface_size = [&](const Vec2& p) {
    double h = sc.h_max;
    for (std::size_t k = 0; k < feat_pts.size(); ++k) {
      h = std::min(h, feat_h[k] + g_s * (p - feat_pts[k]).norm());
    }
    return h;
  };
  std::vector<Vec2> loop;
  std::vector<char> mouth_edge;  // edge i -> i+1 lies across a channel mouth
  auto add_curve = [&](int piece, double t0, double t1) {
    const auto ts = curve_parameters([&](double t) { return body->point(piece, t); }, t0, t1,
                                     surface_size, piece == 0 ? 4 : 2);
    for (std::size_t k = 0; k + 1 < ts.size(); ++k) {
      loop.push_back(body->point(piece, ts[k]));
      mouth_edge.push_back(0);
    }
  };
  std::vector<int> in_row(J + 1, -1), out_row(J + 1, -1);  // loop index of mouth nodes
  if (!ch) {
    for (int k = 0; k < body->n_pieces(); ++k) add_curve(k, 0.0, 1.0);
  } else {
    const std::size_t a = loop.size();
    add_curve(0, ch->t_aft_in(), 1.0);
    loop[a] = grid_point(0, J);
    in_row[J] = static_cast<int>(a);
    for (int k = 1; k < body->n_pieces(); ++k) add_curve(k, 0.0, 1.0);
    add_curve(0, 0.0, ch->t_aft_out());
    for (int j = J; j >= 1; --j) {
      out_row[j] = static_cast<int>(loop.size());
      loop.push_back(grid_point(I, j));
      mouth_edge.push_back(1);
    }
    const std::size_t b = loop.size();
    add_curve(0, ch->t_fore_out(), ch->t_fore_in());
    loop[b] = grid_point(I, 0);
    out_row[0] = static_cast<int>(b);
    for (int j = 0; j < J; ++j) {
      in_row[j] = static_cast<int>(loop.size());
      loop.push_back(grid_point(0, j));
      mouth_edge.push_back(1);
    }
  }
  const int nloop = static_cast<int>(loop.size());

  // --- layers
  // -------------------------------------------------------------------------------------
  LayerParams lp;
  lp.first_height = sc.h1;
  lp.growth = sc.r;
  lp.layers = sc.layers;
  lp.fan_angle_deg = cfg.fan_angle_deg;
  const LayerMesh lm = extrude_layers(loop, lp);

  Assembly as;
  as.in.nodes = lm.nodes;
  for (const auto& c : lm.cells) {
    if (c[3] < 0) {
      as.in.add_cell({c[0], c[1], c[2]});
    } else {
      as.in.add_cell({c[0], c[1], c[2], c[3]});
    }
  }
  const int t_wall = as.in.tag_index("wall");
  for (int i = 0; i < nloop; ++i) {
    if (!mouth_edge[i]) as.in.add_boundary_edge(i, (i + 1) % nloop, t_wall);
  }

  // --- channel cells
  // ------------------------------------------------------------------------------
  if (ch) {
    // The plug (ChannelParams::plug): columns [p0, p1) are left out, never a mouth column.
    int p0 = 0, p1 = 0;
    if (ch->params().plug) {
      const double half = 0.5 * ch->width() / ch->centreline_length();
      const double at = ch->params().plug_station;
      p0 = I;
      for (int i = 0; i < I; ++i) {
        const double mid = 0.5 * (xi[i] + xi[i + 1]);
        if (std::abs(mid - at) <= half || (xi[i] <= at && at < xi[i + 1])) {
          p0 = std::min(p0, i);
          p1 = i + 1;
        }
      }
      if (p0 < 1 || p1 > I - 1) {
        std::ostringstream o;
        o << "mesh.channel.plug_station = " << at
          << ": the plug (the columns within half a width) would "
          << "reach a channel mouth; allowed: a station whose plug leaves at least one grid "
          << "column at each end (" << I << " columns at this level)";
        throw std::invalid_argument(o.str());
      }
    }
    std::vector<int> id((I + 1) * (J + 1), -1);
    for (int i = 0; i <= I; ++i) {
      if (i > p0 && i < p1) continue;  // nodes inside the plug
      for (int j = 0; j <= J; ++j) {
        id[i * (J + 1) + j] = i == 0   ? in_row[j]
                              : i == I ? out_row[j]
                                       : as.add_node(grid_point(i, j));
      }
    }
    const int t_fore = as.in.tag_index("channel_fore"), t_aft = as.in.tag_index("channel_aft");
    if (p1 > p0) {
      const int t_plug = as.in.tag_index("channel_plug");
      for (int j = 0; j < J; ++j) {
        as.in.add_boundary_edge(id[p0 * (J + 1) + j], id[p0 * (J + 1) + j + 1], t_plug);
        as.in.add_boundary_edge(id[p1 * (J + 1) + j], id[p1 * (J + 1) + j + 1], t_plug);
      }
    }
    double sign = 0.0;
    for (int i = 0; i < I; ++i) {
      if (i >= p0 && i < p1) continue;  // columns of the plug
      for (int j = 0; j < J; ++j) {
        const int q[4] = {id[i * (J + 1) + j], id[(i + 1) * (J + 1) + j],
                          id[(i + 1) * (J + 1) + j + 1], id[i * (J + 1) + j + 1]};
        for (int k = 0; k < 4; ++k) {  // every corner turns the same way: convex, not inverted
          const Vec2& u = as.in.nodes[q[k]];
          const Vec2& v = as.in.nodes[q[(k + 1) % 4]];
          const Vec2& w = as.in.nodes[q[(k + 2) % 4]];
          const double c = cross(v - u, w - v);
          if (sign == 0.0) sign = c > 0 ? 1.0 : -1.0;
          if (!(c * sign > 0.0)) {
            std::ostringstream o;
            o << "mesh.channel: the channel grid folds at (" << u.x() << ", " << u.y()
              << "); smooth the centreline (tangent_scale) or reduce width";
            throw std::runtime_error(o.str());
          }
        }
        as.in.add_cell({q[0], q[1], q[2], q[3]});
      }
      as.in.add_boundary_edge(id[i * (J + 1)], id[(i + 1) * (J + 1)], t_fore);
      as.in.add_boundary_edge(id[i * (J + 1) + J], id[(i + 1) * (J + 1) + J], t_aft);
    }
    out.stats.channel_cells = (I - (p1 - p0)) * J;
    out.stats.plug_columns = p1 - p0;
  }

  // --- size field of the triangles -------------------------------------------------------------
  CdtInput ci;
  const int no = static_cast<int>(lm.outer.size());
  std::vector<double> e_len(no);
  std::vector<Vec2> e_mid(no);
  for (int k = 0; k < no; ++k) {
    const Vec2& a = lm.nodes[lm.outer[k]];
    const Vec2& b = lm.nodes[lm.outer[(k + 1) % no]];
    e_len[k] = (b - a).norm();
    e_mid[k] = 0.5 * (a + b);
    ci.points.push_back(a);
    ci.ids.push_back(lm.outer[k]);
    ci.segments.push_back({k, (k + 1) % no});
  }
  const double g = sc.field_growth, h_far = sc.h_far;
  ci.size = [&e_len, &e_mid, g, h_far](const Vec2& p) {
    double h = h_far;
    for (std::size_t k = 0; k < e_len.size(); ++k) {
      h = std::min(h, e_len[k] + g * (p - e_mid[k]).norm());
    }
    return h;
  };

  // Far-field edges at 3/4 of the local size: the mesher never splits constrained edges, so they
  // must not be the reason for a bad triangle there.
  auto far_size = [&ci](const Vec2& p) { return 0.75 * ci.size(p); };

  // --- far field
  // ------------------------------------------------------------------------------------
  std::vector<int> far;
  std::vector<int> far_tag;
  if (circle) {
    const int t = as.in.tag_index("farfield");
    auto circ = [&](double u) {
      return Vec2(fc + cfg.farfield_radius * Vec2(std::cos(2 * kPi * u), std::sin(2 * kPi * u)));
    };
    const auto us = curve_parameters(circ, 0.0, 1.0, far_size, 16);
    for (std::size_t k = 0; k + 1 < us.size(); ++k) {
      far.push_back(as.add_node(circ(us[k])));
      far_tag.push_back(t);
    }
  } else {
    const double x0 = cfg.rectangle_x[0], x1 = cfg.rectangle_x[1];
    const double y0 = cfg.rectangle_y[0], y1 = cfg.rectangle_y[1];
    const Vec2 c[4] = {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
    const char* names[4] = {"bottom", "outlet", "top", "inlet"};
    for (int side = 0; side < 4; ++side) {
      const Vec2 a = c[side], b = c[(side + 1) % 4];
      const int t = as.in.tag_index(names[side]);
      auto line = [&](double u) { return Vec2(a + u * (b - a)); };
      const auto us = curve_parameters(line, 0.0, 1.0, far_size, 2);
      for (std::size_t k = 0; k + 1 < us.size(); ++k) {
        far.push_back(as.add_node(line(us[k])));
        far_tag.push_back(t);
      }
    }
  }
  for (std::size_t k = 0; k < far.size(); ++k) {
    as.in.add_boundary_edge(far[k], far[(k + 1) % far.size()], far_tag[k]);
  }

  // --- triangles
  // ----------------------------------------------------------------------------------
  const int nf = static_cast<int>(far.size());
  for (int k = 0; k < nf; ++k) {
    ci.points.push_back(as.in.nodes[far[k]]);
    ci.ids.push_back(far[k]);
    ci.segments.push_back({no + k, no + (k + 1) % nf});
  }
  {  // a point inside the body: off the longest wall edge, on its inner side
    int best = 0;
    double bl = -1.0;
    for (int i = 0; i < nloop; ++i) {
      const double l = (loop[(i + 1) % nloop] - loop[i]).norm();
      if (!mouth_edge[i] && l > bl) {
        bl = l;
        best = i;
      }
    }
    const Vec2 d = loop[(best + 1) % nloop] - loop[best];
    ci.holes.push_back(0.5 * (loop[best] + loop[(best + 1) % nloop]) + 1e-3 * Vec2(-d.y(), d.x()));
  }
  const CdtOutput co = triangulate_region(ci, static_cast<int>(as.in.nodes.size()));
  const int first_free = static_cast<int>(as.in.nodes.size());
  for (const Vec2& p : co.new_points) as.in.nodes.push_back(p);
  for (const auto& t : co.triangles) as.in.add_cell({t[0], t[1], t[2]});
  // The mesher may not split the layer edge, so triangles next to it can stay below its angle
  // bound and the sizes of neighbours can differ more than the field says: the Steiner points
  // are smoothed under a guard that never lowers the local worst value (mesh/smooth.hpp).
  smooth_free_nodes(as.in, first_free);

  out.stats.surface_points = nloop;
  out.stats.layers = sc.layers;
  out.stats.first_height = sc.h1;
  out.stats.growth = sc.r;
  out.stats.layer_cells = static_cast<int>(lm.cells.size());
  out.stats.triangles = static_cast<int>(co.triangles.size());
  out.stats.fans = lm.n_fans;
  out.mesh = Mesh2D::build(std::move(as.in));
  out.wall_tags = {"wall"};
  if (ch) {
    out.wall_tags.push_back("channel_fore");
    out.wall_tags.push_back("channel_aft");
    if (ch->params().plug) out.wall_tags.push_back("channel_plug");
  }
  return out;
}

CellPattern pattern_of(const StructuredConfig& s) {
  if (s.variant == "tri") return CellPattern::triangles;
  if (s.variant == "mixed") return CellPattern::mixed;
  return CellPattern::quads;
}

/// Splits an imported mesh 2^n-fold along each edge (split.hpp). With a known body the new wall
/// nodes are moved onto it, d_w = project(x_w) - x_w (0 at the coarse wall nodes), and every
/// interior node x within D of the split wall follows its foot point:
///   d(x) = w(r) d_wall(foot(x)),  r = dist(x, wall) / D,  w(r) = 1 - 3 r^2 + 2 r^3 (r < 1),
/// with d_wall linear along each wall face between its end nodes and D = kDecay max |d_w|. Nodes of
/// one wall-normal column share their foot point and move together, so a wall cell keeps its
/// shape however thin it is (on the split TMR grids the sagitta is 35 to 300 first-cell heights);
/// the wall-normal gradient |dd/dn| <= 1.5 max |d_w| / D = 3% bounds the change of every cell
/// height. Non-wall boundary nodes stay. The coarse wall nodes must lie on the body to within
/// kMisfit max |d_w| (the faceting error the projection removes); otherwise the body is not the
/// grid's and std::invalid_argument names mesh.import_body.
Mesh2D split_onto_body(const Mesh2D& base, int n, const Body* body,
                       const std::vector<std::string>& wall_tags, const std::string& body_name) {
  Mesh2D m = split(base, 1 << n);
  if (!body) return m;
  constexpr double kDecay = 50.0, kMisfit = 0.05;
  const int nn = m.n_nodes();
  std::vector<Vec2> disp(nn, Vec2::Zero());
  std::vector<char> fixed(nn, 0);  // boundary nodes: wall ones get their own displacement
  for (int f = m.n_interior_faces; f < m.n_faces(); ++f)
    fixed[m.faces[f].n0] = fixed[m.faces[f].n1] = 1;
  std::vector<std::array<Vec2, 2>> segs;
  std::vector<std::array<int, 2>> seg_nodes;
  double d_max = 0.0, misfit = 0.0;
  Vec2 misfit_at = Vec2::Zero();
  for (const std::string& w : wall_tags) {
    const int t = m.find_tag(w);
    for (int f = m.faces_begin(t); f < m.faces_end(t); ++f) {
      const int a = m.faces[f].n0, z = m.faces[f].n1;
      segs.push_back({m.nodes[a], m.nodes[z]});
      seg_nodes.push_back({a, z});
      for (const int v : {a, z}) {
        const Vec2 d = body->project(m.nodes[v]) - m.nodes[v];
        if (v >= base.n_nodes()) {
          disp[v] = d;
          d_max = std::max(d_max, d.norm());
        } else if (d.norm() > misfit) {
          misfit = d.norm();
          misfit_at = m.nodes[v];
        }
      }
    }
  }
  if (misfit > kMisfit * d_max) {
    std::ostringstream o;
    o << "mesh.import_body = \"" << body_name << "\": the wall nodes of the imported mesh lie up "
      << "to " << misfit << " from that body (at (" << misfit_at.x() << ", " << misfit_at.y()
      << ")), more than " << kMisfit << " x the largest wall sagitta " << d_max
      << ", so it is not the body of this grid (check mesh.naca and mesh.trailing_edge: the TMR "
         "NACA 4412 grids need trailing_edge = \"sharp\"); allowed: \"none\" (new wall nodes on "
         "the straight faces), \"naca\", \"naca0012_tmr\", \"circle\"";
    throw std::invalid_argument(o.str());
  }
  if (d_max > 0.0) {
    const double decay = kDecay * d_max;
    const SegmentTree tree(segs);
    const std::vector<Vec2> wall_disp = disp;
    for (int v = 0; v < nn; ++v) {
      if (fixed[v]) continue;
      const SegmentTree::Hit h = tree.nearest(m.nodes[v]);
      if (!(h.distance < decay)) continue;
      const Vec2& a = segs[h.segment][0];
      const Vec2 e = segs[h.segment][1] - a;
      const double u = std::clamp((h.point - a).dot(e) / e.squaredNorm(), 0.0, 1.0);
      const Vec2 dw =
          (1.0 - u) * wall_disp[seg_nodes[h.segment][0]] + u * wall_disp[seg_nodes[h.segment][1]];
      const double r = h.distance / decay;
      disp[v] = (1.0 - r * r * (3.0 - 2.0 * r)) * dw;
    }
  }
  MeshInput in;
  in.nodes = m.nodes;
  for (int v = 0; v < nn; ++v) in.nodes[v] += disp[v];
  for (int c = 0; c < m.n_cells(); ++c) {  // Mesh2D::build would silently re-orient a flipped cell
    const int b = m.cell_offsets[c], k = m.cell_size(c);
    double a2 = 0.0;
    for (int i = 0; i < k; ++i) {
      a2 += cross(in.nodes[m.cell_nodes[b + i]] - in.nodes[m.cell_nodes[b]],
                  in.nodes[m.cell_nodes[b + (i + 1) % k]] - in.nodes[m.cell_nodes[b]]);
    }
    if (!(a2 > 0.0)) {
      std::ostringstream o;
      o << "mesh.split: projecting the new wall nodes onto mesh.import_body = \"" << body_name
        << "\" inverts the cell at (" << m.cell_centroid[c].x() << ", " << m.cell_centroid[c].y()
        << "); use import_body = \"none\"";
      throw std::runtime_error(o.str());
    }
  }
  in.tags = m.tags;
  in.cell_nodes = m.cell_nodes;
  in.cell_offsets = m.cell_offsets;
  for (int f = m.n_interior_faces; f < m.n_faces(); ++f) {
    in.add_boundary_edge(m.faces[f].n0, m.faces[f].n1, m.faces[f].tag);
  }
  try {
    return Mesh2D::build(std::move(in));
  } catch (const BuildError& e) {
    throw std::runtime_error(
        "mesh.split: projecting the new wall nodes onto mesh.import_body = \"" + body_name +
        "\" broke the mesh (" + e.what() + "); use import_body = \"none\"");
  }
}

using Factory = std::function<BuiltMesh(const MeshConfig&)>;

const std::map<std::string, Factory>& factories() {
  static const std::map<std::string, Factory> map = {
      {"naca", [](const MeshConfig& c) { return body_fitted(c, make_body(c)); }},
      {"naca0012_tmr", [](const MeshConfig& c) { return body_fitted(c, make_body(c)); }},
      {"circle", [](const MeshConfig& c) { return body_fitted(c, make_body(c)); }},
      {"points", [](const MeshConfig& c) { return body_fitted(c, make_body(c)); }},
      {"file",
       [](const MeshConfig& c) {
         BuiltMesh b;
         b.mesh = read_gmsh(c.file);
         b.body = make_body(c);
         for (const std::string& t : b.mesh.tags) {
           if (t.find("wall") != std::string::npos || t == "airfoil" ||
               t.rfind("channel_", 0) == 0) {
             b.wall_tags.push_back(t);
           }
         }
         if (c.split > 0) {
           b.mesh = split_onto_body(b.mesh, c.split, b.body.get(), b.wall_tags, c.import_body);
         }
         return b;
       }},
      {"rectangle",
       [](const MeshConfig& c) {
         RectangleSpec r;
         r.x0 = c.structured.x_range[0];
         r.x1 = c.structured.x_range[1];
         r.y0 = c.structured.y_range[0];
         r.y1 = c.structured.y_range[1];
         r.nx = level_count(c.structured.nx, c.level);
         r.ny = level_count(c.structured.ny, c.level);
         r.pattern = pattern_of(c.structured);
         r.perturbation = c.structured.variant == "perturbed" ? c.structured.perturbation : 0.0;
         BuiltMesh b;
         b.mesh = rectangle(r);
         return b;
       }},
      {"box",
       [](const MeshConfig& c) {
         BuiltMesh b;
         b.mesh = box(c.structured.half_width, level_count(c.structured.nx, c.level),
                      pattern_of(c.structured),
                      c.structured.variant == "perturbed" ? c.structured.perturbation : 0.0);
         return b;
       }},
      {"flat_plate",
       [](const MeshConfig& c) {
         FlatPlateSpec f;
         f.nx_upstream = level_count(c.structured.upstream_cells, c.level);
         f.nx_plate = level_count(c.structured.nx, c.level);
         f.ny = level_count(c.structured.ny, c.level);
         f.y_growth = std::pow(c.structured.wall_growth, std::pow(2.0, 1 - c.level));
         BuiltMesh b;
         b.mesh = flat_plate(f);
         b.wall_tags = {"wall"};
         return b;
       }},
  };
  return map;
}

}  // namespace

std::shared_ptr<const Body> make_body(const MeshConfig& c) {
  const std::string& b = c.body == "file" ? c.import_body : c.body;
  if (b == "naca") return make_naca4(Naca4::from_code(c.naca, c.trailing_edge == "sharp"));
  if (b == "naca0012_tmr") return make_naca0012_tmr();
  if (b == "circle") return make_circle(c.circle_radius, Vec2::Zero());
  if (b == "points") return make_points_body(c.points_file);
  return nullptr;
}

std::optional<ChannelGeometry> channel_geometry(const MeshConfig& c) {
  if (!c.channel.enabled) return std::nullopt;
  auto body = make_body(c);
  if (!body) throw std::invalid_argument("mesh.channel.enabled: the body has no known shape");
  return ChannelGeometry(body, c.channel);
}

BuiltMesh generate_mesh(const MeshConfig& cfg) {
  const auto& map = factories();
  const auto it = map.find(cfg.body);
  if (it == map.end()) {
    std::string names;
    for (const auto& [k, v] : map) names += (names.empty() ? "" : ", ") + k;
    throw std::invalid_argument("mesh.body = \"" + cfg.body + "\": unknown; allowed: " + names);
  }
  BuiltMesh built = it->second(cfg);
  if (cfg.renumber == "rcm")
    built.mesh = renumber_cells(built.mesh, reverse_cuthill_mckee(built.mesh));
  return built;
}

Mesh2D build_mesh(const MeshConfig& cfg) {
  return generate_mesh(cfg).mesh;
}

std::vector<std::string> mesh_factories() {
  std::vector<std::string> names;
  for (const auto& [k, v] : factories()) names.push_back(k);
  return names;
}

}  // namespace mesh
