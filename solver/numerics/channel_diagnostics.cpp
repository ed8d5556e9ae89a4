#include "solver/numerics/channel_diagnostics.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <queue>
#include <stdexcept>
#include <utility>

namespace flow {

namespace {

using mesh::Vec2;

/// The two end nodes of the open polyline formed by the faces of `tag`, after checking that
/// those faces are one open chain.
std::array<int, 2> polyline_ends(const mesh::Mesh2D& m, const std::string& tag_name) {
  const int t = m.find_tag(tag_name);
  if (t < 0)
    throw std::invalid_argument(
        fmt::format("channel diagnostics: the mesh has no boundary tag '{}' (tags: {})", tag_name,
                    fmt::join(m.tags, ", ")));
  std::map<int, std::vector<int>> node_faces;
  for (int f = m.faces_begin(t); f < m.faces_end(t); ++f) {
    node_faces[m.faces[f].n0].push_back(f);
    node_faces[m.faces[f].n1].push_back(f);
  }
  std::vector<int> ends;
  for (const auto& [n, fs] : node_faces) {
    if (fs.size() > 2)
      throw std::invalid_argument(fmt::format(
          "channel diagnostics: tag '{}' branches at node {} ({} faces meet there); expected one "
          "open polyline",
          tag_name, n, fs.size()));
    if (fs.size() == 1) ends.push_back(n);
  }
  if (ends.size() != 2)
    throw std::invalid_argument(
        fmt::format("channel diagnostics: tag '{}' has {} polyline ends; expected one open "
                    "polyline (2 ends)",
                    tag_name, ends.size()));
  // Walk from one end: every face of the tag must be reached (no separate closed loops).
  int node = ends[0], prev_face = -1, visited = 0;
  while (true) {
    const auto& fs = node_faces[node];
    int next = -1;
    for (int f : fs)
      if (f != prev_face) next = f;
    if (next < 0) break;
    ++visited;
    node = m.faces[next].n0 == node ? m.faces[next].n1 : m.faces[next].n0;
    prev_face = next;
  }
  if (visited != m.faces_end(t) - m.faces_begin(t))
    throw std::invalid_argument(fmt::format(
        "channel diagnostics: tag '{}' is not one connected polyline ({} of {} faces reached "
        "from an end)",
        tag_name, visited, m.faces_end(t) - m.faces_begin(t)));
  return {ends[0], ends[1]};
}

/// Node of the faces of `tag_name` nearest to p (lowest index on ties).
int nearest_tag_node(const mesh::Mesh2D& m, const std::string& tag_name, const Vec2& p) {
  const int t = m.find_tag(tag_name);
  int best = -1;
  double d = std::numeric_limits<double>::infinity();
  for (int f = m.faces_begin(t); f < m.faces_end(t); ++f)
    for (int n : {m.faces[f].n0, m.faces[f].n1}) {
      const double dn = (m.nodes[n] - p).norm();
      if (dn < d || (dn == d && n < best)) {
        d = dn;
        best = n;
      }
    }
  return best;
}

}  // namespace

ChannelStations ChannelStations::from_geometry(const mesh::ChannelGeometry& g) {
  ChannelStations s;
  s.inlet_fore = g.fore_wall(g.fore_s0());
  s.inlet_aft = g.aft_wall(g.aft_s0());
  s.outlet_fore = g.fore_wall(g.fore_s1());
  s.outlet_aft = g.aft_wall(g.aft_s1());
  s.section_fore = g.constriction_fore();
  s.section_aft = g.constriction_aft();
  s.inlet_direction = g.tangent(std::clamp(0.5 * (g.fore_s0() + g.aft_s0()), 0.0, 1.0));
  s.section_direction = g.constriction_direction();
  s.outlet_direction = g.tangent(std::clamp(0.5 * (g.fore_s1() + g.aft_s1()), 0.0, 1.0));
  return s;
}

ChannelDiagnostics::ChannelDiagnostics(const mesh::Mesh2D& mesh,
                                       const mesh::ChannelGeometry& channel,
                                       const ForceReference& forces)
    : ChannelDiagnostics(mesh, ChannelStations::from_geometry(channel), forces) {}

ChannelDiagnostics::ChannelDiagnostics(const mesh::Mesh2D& mesh, const ChannelStations& st,
                                       const ForceReference& forces)
    : m_mesh(mesh), m_fore_tag(st.fore_tag), m_aft_tag(st.aft_tag), m_force_ref(forces) {
  // Node graph of the interior faces (CSR).
  const int nn = mesh.n_nodes();
  m_adj_offsets.assign(nn + 1, 0);
  for (int f = 0; f < mesh.n_interior_faces; ++f) {
    ++m_adj_offsets[mesh.faces[f].n0 + 1];
    ++m_adj_offsets[mesh.faces[f].n1 + 1];
  }
  for (int n = 0; n < nn; ++n) m_adj_offsets[n + 1] += m_adj_offsets[n];
  m_adj_node.resize(m_adj_offsets[nn]);
  m_adj_face.resize(m_adj_offsets[nn]);
  std::vector<int> fill(m_adj_offsets.begin(), m_adj_offsets.end() - 1);
  for (int f = 0; f < mesh.n_interior_faces; ++f) {
    const int a = mesh.faces[f].n0, b = mesh.faces[f].n1;
    m_adj_node[fill[a]] = b;
    m_adj_face[fill[a]++] = f;
    m_adj_node[fill[b]] = a;
    m_adj_face[fill[b]++] = f;
  }

  const auto fore = polyline_ends(mesh, st.fore_tag);
  const auto aft = polyline_ends(mesh, st.aft_tag);
  auto pick = [&](const std::array<int, 2>& e, const Vec2& near) {
    return (mesh.nodes[e[0]] - near).norm() <= (mesh.nodes[e[1]] - near).norm() ? e[0] : e[1];
  };
  const int fi = pick(fore, st.inlet_fore), fo = fi == fore[0] ? fore[1] : fore[0];
  const int ai = pick(aft, st.inlet_aft), ao = ai == aft[0] ? aft[1] : aft[0];
  m_inlet = section_between(fi, ai, st.inlet_direction);
  m_outlet = section_between(fo, ao, st.outlet_direction);
  m_constriction =
      section_between(nearest_tag_node(mesh, st.fore_tag, st.section_fore),
                      nearest_tag_node(mesh, st.aft_tag, st.section_aft), st.section_direction);
  find_channel_cells();
}

ChannelSection ChannelDiagnostics::section_between(int a, int b, const Vec2& direction) const {
  const int nn = m_mesh.n_nodes();
  std::vector<double> dist(nn, std::numeric_limits<double>::infinity());
  std::vector<int> pred_node(nn, -1), pred_face(nn, -1);
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> q;
  dist[a] = 0.0;
  q.push({0.0, a});
  while (!q.empty()) {
    const auto [d, n] = q.top();
    q.pop();
    if (d > dist[n]) continue;
    if (n == b) break;
    for (int k = m_adj_offsets[n]; k < m_adj_offsets[n + 1]; ++k) {
      const int m = m_adj_node[k];
      const double dm = d + m_mesh.face_length[m_adj_face[k]];
      if (dm < dist[m]) {
        dist[m] = dm;
        pred_node[m] = n;
        pred_face[m] = m_adj_face[k];
        q.push({dm, m});
      }
    }
  }
  if (!std::isfinite(dist[b]))
    throw std::invalid_argument(fmt::format(
        "channel diagnostics: no path of interior faces between wall nodes {} and {} at ({:.6g}, "
        "{:.6g})",
        a, b, m_mesh.nodes[a][0], m_mesh.nodes[a][1]));
  ChannelSection s;
  s.fore_node = a;
  s.aft_node = b;
  std::vector<int> walk_from;  // the node each face is entered from, walking a -> b
  for (int n = b; n != a; n = pred_node[n]) {
    s.faces.push_back(pred_face[n]);
    walk_from.push_back(pred_node[n]);
  }
  std::reverse(s.faces.begin(), s.faces.end());
  std::reverse(walk_from.begin(), walk_from.end());
  // Right of the walk a -> b; a face's normal points to the right of its n0 -> n1.
  const Vec2 e = m_mesh.nodes[b] - m_mesh.nodes[a];
  const double side = Vec2(e[1], -e[0]).dot(direction);
  if (!(std::abs(side) > 1e-12 * e.norm() * direction.norm()))
    throw std::invalid_argument(
        "channel diagnostics: the channel direction is parallel to the section between nodes " +
        std::to_string(a) + " and " + std::to_string(b));
  const int s0 = side > 0.0 ? 1 : -1;
  for (std::size_t i = 0; i < s.faces.size(); ++i)
    s.sign.push_back((m_mesh.faces[s.faces[i]].n0 == walk_from[i] ? 1 : -1) * s0);
  return s;
}

void ChannelDiagnostics::find_channel_cells() {
  const int nc = m_mesh.n_cells();
  std::vector<char> blocked(m_mesh.n_faces(), 0), in(nc, 0);
  for (const ChannelSection* s : {&m_inlet, &m_outlet})
    for (int f : s->faces) blocked[f] = 1;
  std::vector<int> stack;
  for (std::size_t i = 0; i < m_inlet.faces.size(); ++i) {
    const mesh::Face& f = m_mesh.faces[m_inlet.faces[i]];
    const int c = m_inlet.sign[i] > 0 ? f.neighbour : f.owner;  // downstream side
    if (!in[c]) {
      in[c] = 1;
      stack.push_back(c);
    }
  }
  while (!stack.empty()) {
    const int c = stack.back();
    stack.pop_back();
    for (int k = m_mesh.cell_offsets[c]; k < m_mesh.cell_offsets[c + 1]; ++k) {
      const int f = m_mesh.cell_faces[k];
      const mesh::Face& fc = m_mesh.faces[f];
      if (fc.neighbour < 0 || blocked[f]) continue;
      const int o = fc.owner == c ? fc.neighbour : fc.owner;
      if (!in[o]) {
        in[o] = 1;
        stack.push_back(o);
      }
    }
  }
  auto outside_cell = [&](const ChannelSection& s, std::size_t i, bool upstream) {
    const mesh::Face& f = m_mesh.faces[s.faces[i]];
    return (s.sign[i] > 0) == upstream ? f.owner : f.neighbour;
  };
  for (std::size_t i = 0; i < m_inlet.faces.size(); ++i)
    if (in[outside_cell(m_inlet, i, true)])
      throw std::invalid_argument(
          "channel diagnostics: the inlet and outlet mouths do not cut the channel off from the "
          "rest of the mesh (the cells upstream of the inlet mouth are reachable)");
  for (std::size_t i = 0; i < m_outlet.faces.size(); ++i)
    if (in[outside_cell(m_outlet, i, false)] || !in[outside_cell(m_outlet, i, true)])
      throw std::invalid_argument(
          "channel diagnostics: the outlet mouth does not bound the channel cells found from the "
          "inlet mouth");
  for (int f : m_constriction.faces)
    if (!in[m_mesh.faces[f].owner] || !in[m_mesh.faces[f].neighbour])
      throw std::invalid_argument(
          "channel diagnostics: the constriction section leaves the channel (face " +
          std::to_string(f) + ")");
  m_cells.clear();
  for (int c = 0; c < nc; ++c)
    if (in[c]) m_cells.push_back(c);
}

void ChannelDiagnostics::find_wall_pieces(const std::vector<std::string>& wall_tags) {
  m_have_pieces = false;  // until this call succeeds: a throw leaves the pieces to be redone
  m_pieces_defined = false;
  m_piece_of_face.assign(m_mesh.n_faces(), -1);
  m_piece_faces[0].clear();
  m_piece_faces[1].clear();
  for (const std::string* t : {&m_fore_tag, &m_aft_tag})
    if (std::find(wall_tags.begin(), wall_tags.end(), *t) == wall_tags.end()) {
      m_piece_wall_tags = wall_tags;
      m_have_pieces = true;
      return;
    }
  // Connected components of the wall faces through shared nodes (union-find).
  std::vector<int> parent(m_mesh.n_nodes());
  for (int n = 0; n < m_mesh.n_nodes(); ++n) parent[n] = n;
  auto root = [&](int n) {
    while (parent[n] != n) n = parent[n] = parent[parent[n]];
    return n;
  };
  std::vector<int> wall_tag_index;
  for (int t = 0; t < m_mesh.n_tags(); ++t)
    if (std::find(wall_tags.begin(), wall_tags.end(), m_mesh.tags[t]) != wall_tags.end())
      wall_tag_index.push_back(t);
  for (int t : wall_tag_index)
    for (int f = m_mesh.faces_begin(t); f < m_mesh.faces_end(t); ++f) {
      const int a = root(m_mesh.faces[f].n0), b = root(m_mesh.faces[f].n1);
      if (a != b) parent[std::max(a, b)] = std::min(a, b);
    }
  // Both tags exist and have faces (checked by polyline_ends in the constructor).
  const int r_fore = root(m_mesh.faces[m_mesh.faces_begin(m_mesh.find_tag(m_fore_tag))].n0);
  const int r_aft = root(m_mesh.faces[m_mesh.faces_begin(m_mesh.find_tag(m_aft_tag))].n0);
  if (r_fore == r_aft)
    throw std::invalid_argument(fmt::format(
        "channel diagnostics: the walls '{}' and '{}' belong to one connected wall piece (the "
        "faces of the wall tags {} meet through shared nodes), so the channel does not separate "
        "two pieces",
        m_fore_tag, m_aft_tag, fmt::join(wall_tags, ", ")));
  for (int t : wall_tag_index)
    for (int f = m_mesh.faces_begin(t); f < m_mesh.faces_end(t); ++f) {
      const int r = root(m_mesh.faces[f].n0);
      const int k = r == r_fore ? 0 : r == r_aft ? 1 : -1;
      m_piece_of_face[f] = k;
      if (k >= 0) m_piece_faces[k].push_back(f);
    }
  m_piece_wall_tags = wall_tags;
  m_have_pieces = true;
  m_pieces_defined = true;
}

double ChannelDiagnostics::mass_flow(const ChannelSection& s, const std::vector<double>& face_flux,
                                     int n_var) {
  double m = 0.0;
  for (std::size_t i = 0; i < s.faces.size(); ++i)
    m += s.sign[i] * face_flux[static_cast<std::size_t>(s.faces[i]) * n_var];
  return m;
}

double ChannelDiagnostics::width(const ChannelSection& s) const {
  double w = 0.0;
  for (int f : s.faces) w += m_mesh.face_length[f];
  return w;
}

void ChannelDiagnostics::averages(const ChannelSection& s, double& rho, double& p) const {
  std::array<double, 5> wl{}, wr{};
  double len = 0.0;
  rho = p = 0.0;
  for (int f : s.faces) {
    const mesh::Face& fc = m_mesh.faces[f];
    const Vec2& x = m_mesh.face_centroid[f];
    m_rec.value(fc.owner, x, wl.data());
    m_rec.value(fc.neighbour, x, wr.data());
    const double l = m_mesh.face_length[f];
    rho += 0.5 * (wl[0] + wr[0]) * l;
    p += 0.5 * (wl[3] + wr[3]) * l;
    len += l;
  }
  rho /= len;
  p /= len;
}

ChannelFlow ChannelDiagnostics::evaluate(FiniteVolume& fv, const Eigen::VectorXd& U) {
  if (&fv.mesh() != &m_mesh)
    throw std::invalid_argument(
        "ChannelDiagnostics::evaluate: the FiniteVolume is on another mesh");
  fv.residual(U, m_R);
  const int nv = fv.n_var();
  const std::vector<double>& F = fv.face_flux();
  ChannelFlow out;
  out.mdot_inlet = mass_flow(m_inlet, F, nv);
  out.mdot_constriction = mass_flow(m_constriction, F, nv);
  out.mdot_outlet = mass_flow(m_outlet, F, nv);
  out.mdot = out.mdot_outlet;
  for (int c : m_cells) out.channel_mass_residual += m_R[static_cast<Eigen::Index>(c) * nv];
  m_rec.prepare(fv, U);
  double rho_in = 0.0;
  averages(m_inlet, rho_in, out.p_inlet);
  averages(m_outlet, out.outlet_density, out.p_outlet);
  out.dp = out.p_inlet - out.p_outlet;
  out.outlet_width = width(m_outlet);
  out.v_jet = out.mdot / (out.outlet_density * out.outlet_width);
  const Freestream& fs = fv.flow_config().freestream;
  const double q_inf = 0.5 * fs.rho * (fs.u * fs.u + fs.v * fs.v);
  out.c_mu = out.mdot * out.v_jet / (q_inf * m_force_ref.chord);

  const std::vector<std::string> wall_tags = fv.wall_tags();
  if (!m_have_pieces || wall_tags != m_piece_wall_tags) find_wall_pieces(wall_tags);
  if (!m_pieces_defined) {
    constexpr double nan = std::numeric_limits<double>::quiet_NaN();
    for (ForceCoefficients* k : {&out.fore_piece, &out.aft_piece})
      *k = {nan, nan, nan, nan, nan, nan, nan, nan, nan};
    return out;
  }
  const WallOutputs w = fv.wall_outputs(U);
  WallOutputs piece[2];
  for (std::size_t i = 0; i < w.face.size(); ++i) {
    const int k = m_piece_of_face[w.face[i]];
    if (k < 0) continue;
    WallOutputs& p = piece[k];
    p.face.push_back(w.face[i]);
    p.tag.push_back(w.tag[i]);
    p.pressure.push_back(w.pressure[i]);
    p.cp.push_back(w.cp[i]);
    p.cf.push_back(w.cf[i]);
    p.y_plus.push_back(w.y_plus[i]);
    p.tau_n.push_back(w.tau_n[i]);
  }
  out.fore_piece = integrate_forces(m_mesh, piece[0], fs, m_force_ref).total;
  out.aft_piece = integrate_forces(m_mesh, piece[1], fs, m_force_ref).total;
  return out;
}

}  // namespace flow
