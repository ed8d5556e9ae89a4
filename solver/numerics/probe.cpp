#include "solver/numerics/probe.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <set>
#include <stdexcept>

#include "mesh/aabb.hpp"

namespace flow {

namespace {

using mesh::Vec2;

/// Containment tolerance relative to the longest edge of a cell (file comment of probe.hpp).
constexpr double kContainTol = 1e-12;
/// Clearance (relative) above which a point found by walking cannot belong to another cell.
constexpr double kWalkClearance = 1e-8;
/// Relative inflation of the tree boxes, so that the tolerance zone of every cell is inside them.
constexpr double kBoxInflation = 1e-10;

double cross(const Vec2& a, const Vec2& b) {
  return a[0] * b[1] - a[1] * b[0];
}

/// Closed test of p in the counter-clockwise triangle (a, b, c) with absolute tolerance tol on
/// the signed distance to each edge line.
bool in_triangle(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& p, double tol) {
  const Vec2* v[3] = {&a, &b, &c};
  for (int k = 0; k < 3; ++k) {
    const Vec2& u = *v[k];
    const Vec2& w = *v[(k + 1) % 3];
    const Vec2 e = w - u;
    const double len = e.norm();
    if (cross(e, p - u) < -tol * len) return false;
  }
  return true;
}

std::string fmt_point(const Vec2& p) {
  return fmt::format("({:.9g}, {:.9g})", p[0], p[1]);
}

bool valid_probe_name(const std::string& n) {
  if (n.empty()) return false;
  for (char ch : n) {
    const bool ok = (ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') ||
                    (ch >= '0' && ch <= '9') || ch == '_' || ch == '-' || ch == '.';
    if (!ok) return false;
  }
  return true;
}

constexpr const char* kNameChars = "non-empty names of letters, digits, '_', '-', '.'";

template <int NV>
void boundary_primitive(const BoundaryCondition& bc, const BoundaryFace& bf, const double* Ucell,
                        const Gas& gas, double* q) {
  State<double, NV> Ui, Ub;
  for (int k = 0; k < NV; ++k) Ui[k] = Ucell[k];
  bc.state(bf, Ui, Ub);
  State<double, NV> w = to_primitive<double, NV>(Ub, gas);
  if (bc.ghost()) {
    const State<double, NV> wi = to_primitive<double, NV>(Ui, gas);
    for (int k = 0; k < NV; ++k) w[k] = 0.5 * (w[k] + wi[k]);
  }
  for (int k = 0; k < NV; ++k) q[k] = w[k];
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// CellLocator

CellLocator::CellLocator(const mesh::Mesh2D& mesh) : m_mesh(mesh) {
  const int nc = mesh.n_cells();
  m_order.resize(nc);
  std::vector<Vec2> centroid(nc);
  for (int c = 0; c < nc; ++c) {
    m_order[c] = c;
    Vec2 s = Vec2::Zero();
    for (int k = mesh.cell_offsets[c]; k < mesh.cell_offsets[c + 1]; ++k)
      s += mesh.nodes[mesh.cell_nodes[k]];
    centroid[c] = s / mesh.cell_size(c);
  }
  m_nodes.reserve(nc > 0 ? 2 * (nc / 2 + 1) : 1);
  if (nc > 0) build_node(0, nc, centroid);
  refit();
}

int CellLocator::build_node(int begin, int end, std::vector<Vec2>& centroid) {
  const int id = static_cast<int>(m_nodes.size());
  m_nodes.push_back(Node{});
  m_nodes[id].begin = begin;
  m_nodes[id].end = end;
  if (end - begin <= 4) return id;
  Vec2 lo = centroid[m_order[begin]], hi = lo;
  for (int i = begin; i < end; ++i) {
    lo = lo.cwiseMin(centroid[m_order[i]]);
    hi = hi.cwiseMax(centroid[m_order[i]]);
  }
  const int axis = (hi - lo)[0] >= (hi - lo)[1] ? 0 : 1;
  const int mid = begin + (end - begin) / 2;
  std::nth_element(m_order.begin() + begin, m_order.begin() + mid, m_order.begin() + end,
                   [&](int a, int b) {
                     const double ca = centroid[a][axis], cb = centroid[b][axis];
                     return ca < cb || (ca == cb && a < b);
                   });
  const int l = build_node(begin, mid, centroid);
  const int r = build_node(mid, end, centroid);
  m_nodes[id].left = l;
  m_nodes[id].right = r;
  return id;
}

void CellLocator::cell_box(int c, Vec2& lo, Vec2& hi) const {
  const int o = m_mesh.cell_offsets[c];
  lo = hi = m_mesh.nodes[m_mesh.cell_nodes[o]];
  for (int k = o + 1; k < m_mesh.cell_offsets[c + 1]; ++k) {
    lo = lo.cwiseMin(m_mesh.nodes[m_mesh.cell_nodes[k]]);
    hi = hi.cwiseMax(m_mesh.nodes[m_mesh.cell_nodes[k]]);
  }
}

void CellLocator::refit() {
  // Children are created after their parent, so a reverse sweep sees children first.
  for (int id = static_cast<int>(m_nodes.size()) - 1; id >= 0; --id) {
    Node& n = m_nodes[id];
    if (n.left < 0) {
      cell_box(m_order[n.begin], n.lo, n.hi);
      for (int i = n.begin + 1; i < n.end; ++i) {
        Vec2 lo, hi;
        cell_box(m_order[i], lo, hi);
        n.lo = n.lo.cwiseMin(lo);
        n.hi = n.hi.cwiseMax(hi);
      }
    } else {
      n.lo = m_nodes[n.left].lo.cwiseMin(m_nodes[n.right].lo);
      n.hi = m_nodes[n.left].hi.cwiseMax(m_nodes[n.right].hi);
    }
    const double pad = kBoxInflation * (n.hi - n.lo).norm();
    n.lo.array() -= pad;
    n.hi.array() += pad;
  }
}

bool CellLocator::contains(int c, const Vec2& p) const {
  const int o = m_mesh.cell_offsets[c];
  const int nn = m_mesh.cell_size(c);
  const Vec2* v[4];
  double h = 0.0;
  for (int k = 0; k < nn; ++k) v[k] = &m_mesh.nodes[m_mesh.cell_nodes[o + k]];
  for (int k = 0; k < nn; ++k) h = std::max(h, (*v[(k + 1) % nn] - *v[k]).norm());
  const double tol = kContainTol * h;
  if (nn == 3) return in_triangle(*v[0], *v[1], *v[2], p, tol);
  // Quadrilateral: split along the diagonal that gives two positive triangles (always exists
  // for a simple counter-clockwise quad; it is the one through a reflex corner if any).
  const Vec2 &a = *v[0], &b = *v[1], &c2 = *v[2], &d = *v[3];
  if (cross(b - a, c2 - a) > 0.0 && cross(c2 - a, d - a) > 0.0)
    return in_triangle(a, b, c2, p, tol) || in_triangle(a, c2, d, p, tol);
  return in_triangle(b, c2, d, p, tol) || in_triangle(b, d, a, p, tol);
}

double CellLocator::relative_clearance(int c, const Vec2& p) const {
  const int o = m_mesh.cell_offsets[c];
  const int nn = m_mesh.cell_size(c);
  double h = 0.0, dmin = std::numeric_limits<double>::infinity();
  for (int k = 0; k < nn; ++k) {
    const Vec2& a = m_mesh.nodes[m_mesh.cell_nodes[o + k]];
    const Vec2& b = m_mesh.nodes[m_mesh.cell_nodes[o + (k + 1) % nn]];
    const Vec2 e = b - a;
    const double len = e.norm();
    h = std::max(h, len);
    dmin = std::min(dmin, cross(e, p - a) / len);
  }
  return dmin / h;
}

int CellLocator::find(const Vec2& p) const {
  if (m_nodes.empty() || !p.allFinite()) return -1;
  int best = -1;
  int stack[128];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& n = m_nodes[stack[--top]];
    if (p[0] < n.lo[0] || p[0] > n.hi[0] || p[1] < n.lo[1] || p[1] > n.hi[1]) continue;
    if (n.left < 0) {
      for (int i = n.begin; i < n.end; ++i) {
        const int c = m_order[i];
        if ((best < 0 || c < best) && contains(c, p)) best = c;
      }
    } else {
      stack[top++] = n.left;
      stack[top++] = n.right;
    }
  }
  return best;
}

int CellLocator::find_brute_force(const Vec2& p) const {
  for (int c = 0; c < m_mesh.n_cells(); ++c)
    if (contains(c, p)) return c;
  return -1;
}

int CellLocator::walk(int start, const Vec2& p, int max_steps, bool refit_on_fallback) {
  int c = start;
  if (c >= 0 && c < m_mesh.n_cells() && p.allFinite()) {
    for (int step = 0; step <= max_steps; ++step) {
      if (contains(c, p)) {
        if (relative_clearance(c, p) > kWalkClearance) return c;
        break;  // near an edge: the lowest-index rule needs the full search
      }
      // Cross the edge that p lies furthest outside of.
      const int o = m_mesh.cell_offsets[c];
      const int nn = m_mesh.cell_size(c);
      int exit_slot = -1;
      double worst = std::numeric_limits<double>::infinity();
      for (int k = 0; k < nn; ++k) {
        const Vec2& a = m_mesh.nodes[m_mesh.cell_nodes[o + k]];
        const Vec2& b = m_mesh.nodes[m_mesh.cell_nodes[o + (k + 1) % nn]];
        const Vec2 e = b - a;
        const double d = cross(e, p - a) / e.norm();
        if (d < worst) {
          worst = d;
          exit_slot = o + k;
        }
      }
      const mesh::Face& f = m_mesh.faces[m_mesh.cell_faces[exit_slot]];
      if (f.neighbour < 0) break;
      c = f.owner == c ? f.neighbour : f.owner;
    }
  }
  ++m_fallbacks;
  if (refit_on_fallback) refit();
  return find(p);
}

// ---------------------------------------------------------------------------------------------
// PrimitiveReconstruction

void PrimitiveReconstruction::prepare(const FiniteVolume& fv, const Eigen::VectorXd& U) {
  if (U.size() != fv.n_unknowns())
    throw std::invalid_argument(fmt::format(
        "PrimitiveReconstruction: U has {} entries, expected {}", U.size(), fv.n_unknowns()));
  m_fv = &fv;
  m_U = U;
  m_nv = fv.n_var();
  fv.to_primitive_field(U, m_W);
}

void PrimitiveReconstruction::boundary_value(int f, double* q) const {
  const mesh::Mesh2D& m = m_fv->mesh();
  const mesh::Face& fc = m.faces[f];
  BoundaryFace bf;
  bf.x = m.face_centroid[f];
  bf.n = m.face_normal[f];
  const double* Ui = m_U.data() + static_cast<std::size_t>(fc.owner) * m_nv;
  const BoundaryCondition& bc = m_fv->boundary_condition(fc.tag);
  const Gas& gas = m_fv->flow_config().freestream.gas;
  if (m_nv == 5)
    boundary_primitive<5>(bc, bf, Ui, gas, q);
  else
    boundary_primitive<4>(bc, bf, Ui, gas, q);
}

void PrimitiveReconstruction::gradient(int c, Vec2* g) const {
  if (!m_fv) throw std::logic_error("PrimitiveReconstruction::gradient before prepare()");
  std::array<double, 5> qb{};
  m_fv->gradient().cell_gradient(
      m_fv->mesh(), c, m_nv, cell_value(c), [&](int j) { return cell_value(j); },
      [&](int f) {
        boundary_value(f, qb.data());
        return static_cast<const double*>(qb.data());
      },
      g);
}

void PrimitiveReconstruction::value(int c, const Vec2& x, double* W) const {
  std::array<Vec2, 5> g;
  gradient(c, g.data());
  const double* wc = cell_value(c);
  const Vec2 d = x - m_fv->mesh().cell_centroid[c];
  for (int k = 0; k < m_nv; ++k) W[k] = wc[k] + g[k].dot(d);
  if (!(W[0] > 0.0) || !(W[3] > 0.0))
    for (int k = 0; k < m_nv; ++k) W[k] = wc[k];
}

// ---------------------------------------------------------------------------------------------
// Quantities

std::string probe_quantity_name(ProbeQuantity q) {
  switch (q) {
    case ProbeQuantity::pressure:
      return "pressure";
    case ProbeQuantity::density:
      return "density";
    case ProbeQuantity::u:
      return "u";
    case ProbeQuantity::v:
      return "v";
    case ProbeQuantity::cp:
      return "cp";
    case ProbeQuantity::mach:
      return "mach";
  }
  return "?";
}

std::vector<std::string> probe_quantity_names() {
  return {"pressure", "density", "u", "v", "cp", "mach"};
}

ProbeQuantity parse_probe_quantity(const std::string& word) {
  const auto names = probe_quantity_names();
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i] == word) return static_cast<ProbeQuantity>(i);
  throw std::invalid_argument(
      fmt::format("unknown probe quantity '{}'; allowed: {}", word, fmt::join(names, ", ")));
}

double probe_quantity(const double* W, ProbeQuantity q, const Freestream& fs) {
  switch (q) {
    case ProbeQuantity::pressure:
      return W[3];
    case ProbeQuantity::density:
      return W[0];
    case ProbeQuantity::u:
      return W[1];
    case ProbeQuantity::v:
      return W[2];
    case ProbeQuantity::cp:
      return (W[3] - fs.p) / (0.5 * fs.rho * (fs.u * fs.u + fs.v * fs.v));
    case ProbeQuantity::mach:
      return std::hypot(W[1], W[2]) / sound_speed(W[0], W[3], fs.gas);
  }
  return 0.0;
}

// ---------------------------------------------------------------------------------------------
// [probes]

ProbeConfig ProbeConfig::parse(core::Section s, const mesh::Mesh2D* mesh) {
  ProbeConfig pc;
  const std::vector<double> xs =
      s.numbers("x", std::vector<double>{}, core::Range::any(),
                "Probe abscissae in the mesh as built, chords (empty: the default sensor on the "
                "upper surface upstream of the channel outlet)");
  const std::vector<double> ys =
      s.numbers("y", std::vector<double>{}, core::Range::any(),
                "Probe ordinates in the mesh as built, chords (as many as probes.x)");
  pc.follow_mesh = s.boolean("follow_mesh", true,
                             "Probes move with the mesh motion (false: fixed points in space)");
  pc.where = s.pos("x");
  pc.key_path = s.path().empty() ? "x" : s.path() + ".x";

  // `names` is an array of strings, which the Section reader has no query for: read and
  // document it here, and do the unknown-key check of Section::finish with it counted as known.
  const std::string names_doc =
      "Probe names, the stems of the history columns (default probe0, probe1, ...)";
  core::KeyRegistry::global().record({s.doc_path().empty() ? "names" : s.doc_path() + ".names",
                                      "array of string", "[]", kNameChars, names_doc});
  std::vector<std::string> names;
  const bool have_names = s.has("names");
  if (have_names) {
    const toml::array* a = s.raw()->get("names")->as_array();
    if (!a) s.fail("names", "expected an array of strings", kNameChars);
    for (std::size_t i = 0; i < a->size(); ++i) {
      const toml::node& e = *a->get(i);
      if (!e.is_string()) s.fail("names", fmt::format("element {} is not a string", i), kNameChars);
      names.push_back(e.as_string()->get());
    }
  }
  if (const toml::table* t = s.raw()) {
    const std::vector<std::string> known{"follow_mesh", "names", "x", "y"};
    for (auto& [k, node] : *t) {
      const std::string key(k.str());
      if (std::find(known.begin(), known.end(), key) != known.end()) continue;
      const std::string near = core::nearest(key, known);
      throw core::ConfigError(
          s.pos(key), s.path().empty() ? key : s.path() + "." + key,
          "unknown key" + (near.empty() ? std::string() : " (did you mean '" + near + "'?)"),
          fmt::format("{}", fmt::join(known, ", ")));
    }
  }

  const std::size_t n = std::max(xs.size(), ys.size());
  auto name_of = [&](std::size_t i) {
    return have_names && i < names.size() ? names[i] : fmt::format("probe{}", i);
  };
  if (xs.size() != ys.size()) {
    const std::size_t i = std::min(xs.size(), ys.size());
    s.fail(
        xs.size() < ys.size() ? "x" : "y",
        fmt::format("has {} elements but probes.{} has {}: probe '{}' has no {}",
                    std::min(xs.size(), ys.size()), xs.size() < ys.size() ? "y" : "x",
                    std::max(xs.size(), ys.size()), name_of(i), xs.size() < ys.size() ? "x" : "y"),
        "as many numbers in probes.x as in probes.y");
  }
  if (have_names && names.size() != n)
    s.fail("names", fmt::format("has {} names for {} probes (probes.x, probes.y)", names.size(), n),
           "one name per probe");
  for (std::size_t i = 0; i < n; ++i) {
    const std::string nm = name_of(i);
    if (!valid_probe_name(nm))
      s.fail("names", fmt::format("name '{}' of probe {} is not allowed", nm, i), kNameChars);
    for (std::size_t j = 0; j < i; ++j)
      if (name_of(j) == nm)
        s.fail("names", fmt::format("name '{}' is used by probes {} and {}", nm, j, i),
               "distinct names");
    pc.probes.push_back({nm, Vec2(xs[i], ys[i])});
  }
  if (mesh && !pc.probes.empty()) {
    const CellLocator loc(*mesh);
    for (const ProbeSpec& p : pc.probes)
      if (loc.find(p.position) < 0)
        s.fail("x",
               fmt::format("probe '{}' at {} lies outside the mesh", p.name, fmt_point(p.position)),
               "points inside the fluid domain of the mesh");
  }
  return pc;
}

// ---------------------------------------------------------------------------------------------
// Default sensor

mesh::Vec2 default_sensor_position(const mesh::BuiltMesh& built) {
  if (!built.body || !built.body->is_airfoil())
    throw std::invalid_argument(
        "the default sensor needs an airfoil body (mesh.body = naca ...); this mesh has none: "
        "give probes.x and probes.y");
  const double xs = built.channel ? kSensorOutletFraction * built.channel->params().outlet_x
                                  : kSensorStationNoChannel;
  const mesh::Mesh2D& m = built.mesh;
  const int tag = m.find_tag("wall");
  if (tag < 0)
    throw std::invalid_argument("the default sensor needs the \"wall\" tag; the mesh has none");
  const Vec2 P = built.body->point(0, built.body->airfoil_t_at_x(xs, true));
  int best = -1;
  double dbest = std::numeric_limits<double>::infinity();
  for (int f = m.faces_begin(tag); f < m.faces_end(tag); ++f) {
    const double d =
        mesh::point_segment_distance(P, m.nodes[m.faces[f].n0], m.nodes[m.faces[f].n1]);
    if (d < dbest) {
      dbest = d;
      best = f;
    }
  }
  if (best < 0 || !(dbest <= m.face_length[best]))
    throw std::invalid_argument(fmt::format(
        "the default sensor at x/c = {:.6g} on the upper surface {} has no \"wall\" face near it "
        "(nearest at distance {:.3g}); give probes.x and probes.y",
        xs, fmt_point(P), dbest));
  const Vec2 Q =
      mesh::closest_point_on_segment(P, m.nodes[m.faces[best].n0], m.nodes[m.faces[best].n1]);
  const int owner = m.faces[best].owner;
  const double height = m.cell_area[owner] / m.face_length[best];
  return Q - 0.5 * height * m.face_normal[best];  // the normal points out of the fluid
}

// ---------------------------------------------------------------------------------------------
// ProbeSet

ProbeSet::ProbeSet(const mesh::Mesh2D& mesh, std::vector<ProbeSpec> specs, bool follow_mesh)
    : m_mesh(mesh), m_specs(std::move(specs)), m_follow(follow_mesh), m_locator(mesh) {
  std::set<std::string> seen;
  for (const ProbeSpec& p : m_specs) {
    if (!valid_probe_name(p.name))
      throw std::invalid_argument(
          fmt::format("probe name '{}' is not allowed; allowed: {}", p.name, kNameChars));
    if (!seen.insert(p.name).second)
      throw std::invalid_argument(fmt::format("probe name '{}' is used twice", p.name));
  }
  m_pos.resize(m_specs.size());
  m_cell.assign(m_specs.size(), -1);
  for (std::size_t i = 0; i < m_specs.size(); ++i) m_pos[i] = m_specs[i].position;
  locate();
}

void ProbeSet::outside(int i) const {
  throw std::invalid_argument(
      fmt::format("probe '{}' at {} lies outside the mesh", m_specs[i].name, fmt_point(m_pos[i])));
}

void ProbeSet::locate() {
  m_locator.refit();
  for (int i = 0; i < size(); ++i) {
    m_cell[i] = m_locator.find(m_pos[i]);
    if (m_cell[i] < 0) outside(i);
  }
}

void ProbeSet::move(const std::function<mesh::Vec2(mesh::Vec2)>& displaced) {
  for (int i = 0; i < size(); ++i) {
    if (m_follow) m_pos[i] = displaced(m_specs[i].position);
    const int c = m_locator.walk(m_cell[i], m_pos[i]);
    if (c < 0)
      throw std::runtime_error(fmt::format("probe '{}' at {} left the mesh after the mesh motion",
                                           m_specs[i].name, fmt_point(m_pos[i])));
    m_cell[i] = c;
  }
}

std::vector<Eigen::VectorXd> ProbeSet::sample_primitive(const FiniteVolume& fv,
                                                        const Eigen::VectorXd& U) {
  if (&fv.mesh() != &m_mesh)
    throw std::invalid_argument("ProbeSet::sample: the FiniteVolume is on another mesh");
  m_rec.prepare(fv, U);
  std::vector<Eigen::VectorXd> out(m_specs.size(), Eigen::VectorXd(fv.n_var()));
  for (int i = 0; i < size(); ++i) m_rec.value(m_cell[i], m_pos[i], out[i].data());
  return out;
}

std::vector<double> ProbeSet::sample(const FiniteVolume& fv, const Eigen::VectorXd& U,
                                     ProbeQuantity q) {
  const auto W = sample_primitive(fv, U);
  std::vector<double> v(W.size());
  for (std::size_t i = 0; i < W.size(); ++i)
    v[i] = probe_quantity(W[i].data(), q, fv.flow_config().freestream);
  return v;
}

ProbeSet make_probe_set(const mesh::BuiltMesh& built, const ProbeConfig& cfg) {
  std::vector<ProbeSpec> specs = cfg.probes;
  if (specs.empty()) {
    try {
      specs.push_back({"sensor", default_sensor_position(built)});
    } catch (const std::invalid_argument& e) {
      throw core::ConfigError(cfg.where, cfg.key_path, e.what(),
                              "probes.x and probes.y on meshes without an airfoil body");
    }
  }
  try {
    return ProbeSet(built.mesh, std::move(specs), cfg.follow_mesh);
  } catch (const std::invalid_argument& e) {
    throw core::ConfigError(cfg.where, cfg.key_path, e.what(),
                            "points inside the fluid domain of the mesh");
  }
}

}  // namespace flow
