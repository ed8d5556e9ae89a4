#include "solver/numerics/finite_volume.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "solver/physics/inviscid.hpp"
#include "solver/physics/sa_model.hpp"
#include "solver/physics/viscous.hpp"

namespace flow {

namespace {

constexpr double kNoWall = 1e100;

template <int NV>
State<double, NV> load(const double* p) {
  State<double, NV> s;
  for (int k = 0; k < NV; ++k) s[k] = p[k];
  return s;
}

/// Face-average gradients (2 x 4) of (u, v, T, nu_tilde) from the gradient field array
/// (fields rho, u, v, p, [nt], T at offsets 0..ng-1).
inline Gradients gradient_block(const Vec2* g, int nv) {
  Gradients G;
  G.col(0) = g[1];
  G.col(1) = g[2];
  G.col(2) = g[nv];
  G.col(3) = nv == 5 ? g[4] : Vec2::Zero();
  return G;
}

/// Everything the face kernels need besides the states.
struct FaceCtx {
  const Gas* gas;
  const ViscosityLaw* visc;
  const SaConstants* sa;
  InviscidScheme scheme;
  RoeOptions roe;
  bool viscous;
};

/// Boundary-face flux times length (see bc.hpp), templated for the Jacobian.
/// `face_grad` (optional): the gradient at the face itself (quadratic boundary gradient), used
/// as it is instead of `avg` corrected by the two-point difference along d.
template <class S, int NV, class Avg = Gradients>
State<S, NV> boundary_flux(const BoundaryCondition& bc, const BoundaryFace& bf,
                           const State<S, NV>& Uin, const State<S, NV>& Uc, bool same,
                           const Avg& avg, const Vec2& d, double len, const FaceCtx& c,
                           const Avg* face_grad = nullptr) {
  State<S, NV> Ub;
  bc.state(bf, Uin, Ub);
  const FaceMotion fm{bf.n, bf.vgn};
  State<S, NV> F;
  if (bc.flux_kind() == BoundaryFlux::riemann)
    F = c.scheme == InviscidScheme::roe ? roe_flux_t<S, NV>(Uin, Ub, fm, *c.gas, c.roe)
                                        : hllc_flux_t<S, NV>(Uin, Ub, fm, *c.gas);
  else
    F = physical_flux_t<S, NV>(Ub, fm, *c.gas);
  if (c.viscous && bc.has_viscous_flux()) {
    State<S, NV> Ubv;
    if (same)
      Ubv = Ub;
    else
      bc.state(bf, Uc, Ubv);
    const State<S, NV> Wc = to_primitive<S, NV>(Uc, *c.gas);
    const State<S, NV> Wb = to_primitive<S, NV>(Ubv, *c.gas);
    std::array<std::array<S, 2>, 4> gq;
    if (face_grad) {
      for (int j = 0; j < 4; ++j) gq[j] = {S((*face_grad)(0, j)), S((*face_grad)(1, j))};
    } else {
      gq = face_gradient_t<S, Avg>(avg, gradient_variables_t<S, NV>(Wc, *c.gas),
                                   gradient_variables_t<S, NV>(Wb, *c.gas), d);
    }
    State<S, NV> Fv = viscous_flux_t<S, NV>(Wb, gq, bf.n, *c.gas, *c.visc, *c.sa);
    if (bc.adiabatic()) Fv[3] = Wb[1] * Fv[1] + Wb[2] * Fv[2];
    for (int k = 0; k < NV; ++k) F[k] = F[k] - Fv[k];
  }
  for (int k = 0; k < NV; ++k) F[k] = F[k] * len;
  return F;
}

/// Reconstructed primitive state at x_f; falls back to the cell value when rho or p <= 0.
template <int NV>
State<double, NV> reconstruct(const double* W, const Vec2* g, const double* phi, const Vec2& r,
                              bool sa_first) {
  State<double, NV> w;
  for (int k = 0; k < NV; ++k) w[k] = W[k] + phi[k] * g[k].dot(r);
  if constexpr (NV == 5)
    if (sa_first) w[4] = W[4];
  if (!(w[0] > 0.0) || !(w[3] > 0.0))
    for (int k = 0; k < NV; ++k) w[k] = W[k];
  return w;
}

/// r = net flux out of cell c: the face values F (n_faces x NV, owner -> neighbour) summed
/// with the sign of the cell's side, in its cell_faces order (deterministic).
template <int NV>
void net_face_flux(const mesh::Mesh2D& m, int c, const double* F, double* r) {
  for (int k = 0; k < NV; ++k) r[k] = 0.0;
  for (int s = m.cell_offsets[c]; s < m.cell_offsets[c + 1]; ++s) {
    const int f = m.cell_faces[s];
    const double* Ff = F + static_cast<std::size_t>(f) * NV;
    if (m.faces[f].owner == c)
      for (int k = 0; k < NV; ++k) r[k] += Ff[k];
    else
      for (int k = 0; k < NV; ++k) r[k] -= Ff[k];
  }
}

using D1 = Dual<1>;

inline D1 dual1(double v, double d) {
  D1 r(v);
  r.d[0] = d;
  return r;
}

/// Face-average gradients of (u, v, T, nu_tilde) with their directional derivatives.
inline DualGradients<D1> dual_gradient_block(const Vec2* gL, const Vec2* dgL, const Vec2* gR,
                                             const Vec2* dgR, int nv) {
  DualGradients<D1> G;
  const int idx[4] = {1, 2, nv, 4};
  for (int j = 0; j < 4; ++j) {
    if (j == 3 && nv != 5) break;
    const int k = idx[j];
    for (int i = 0; i < 2; ++i)
      G(i, j) = gR ? dual1(0.5 * (gL[k][i] + gR[k][i]), 0.5 * (dgL[k][i] + dgR[k][i]))
                   : dual1(gL[k][i], dgL[k][i]);
  }
  return G;
}

/// reconstruct() with the directional derivative: W, dW cell values, g, dg their gradients.
template <int NV>
State<D1, NV> reconstruct_dual(const double* W, const double* dW, const Vec2* g, const Vec2* dg,
                               const Vec2& r, bool sa_first) {
  State<D1, NV> w;
  for (int k = 0; k < NV; ++k) w[k] = dual1(W[k] + g[k].dot(r), dW[k] + dg[k].dot(r));
  if constexpr (NV == 5)
    if (sa_first) w[4] = dual1(W[4], dW[4]);
  if (!(w[0].v > 0.0) || !(w[3].v > 0.0))
    for (int k = 0; k < NV; ++k) w[k] = dual1(W[k], dW[k]);
  return w;
}

}  // namespace

FiniteVolume::FiniteVolume(const mesh::Mesh2D& mesh, FlowConfig flow, NumericsConfig numerics,
                           std::vector<std::unique_ptr<BoundaryCondition>> bcs)
    : m_mesh(mesh),
      m_flow(std::move(flow)),
      m_num(numerics),
      m_bcs(std::move(bcs)),
      m_nv(m_flow.n_var()),
      m_ng(m_nv + 1),
      m_gas(m_flow.freestream.gas),
      m_visc(m_flow.viscosity_law()) {
  if (static_cast<int>(m_bcs.size()) != m_mesh.n_tags())
    throw std::invalid_argument("FiniteVolume: " + std::to_string(m_bcs.size()) +
                                " boundary conditions for " + std::to_string(m_mesh.n_tags()) +
                                " mesh tags");
  for (int t = 0; t < m_mesh.n_tags(); ++t)
    if (!m_bcs[t])
      throw std::invalid_argument("FiniteVolume: no boundary condition for mesh tag '" +
                                  m_mesh.tags[t] + "'");
  const int nc = m_mesh.n_cells(), nf = m_mesh.n_faces();
  const int nb = nf - m_mesh.n_interior_faces;
  std::vector<std::array<int, 2>> edges;
  edges.reserve(m_mesh.n_interior_faces);
  for (int f = 0; f < m_mesh.n_interior_faces; ++f)
    edges.push_back({m_mesh.faces[f].owner, m_mesh.faces[f].neighbour});
  m_pattern = linalg::BlockSparseMatrix::from_edges(nc, m_nv, edges);
  m_offdiag_slot.assign(m_mesh.cell_faces.size(), -1);
  for (int c = 0; c < nc; ++c)
    for (int s = m_mesh.cell_offsets[c]; s < m_mesh.cell_offsets[c + 1]; ++s) {
      const mesh::Face& fc = m_mesh.faces[m_mesh.cell_faces[s]];
      if (fc.neighbour >= 0)
        m_offdiag_slot[s] = m_pattern.slot(c, fc.owner == c ? fc.neighbour : fc.owner);
    }
  m_face_speed.assign(nf, 0.0);
  m_face_velocity.assign(nf, Vec2::Zero());
  m_W.resize(static_cast<std::size_t>(nc) * m_nv);
  m_qc.resize(static_cast<std::size_t>(nc) * m_ng);
  m_qb.resize(static_cast<std::size_t>(nb) * m_ng);
  m_grad.resize(static_cast<std::size_t>(nc) * m_ng);
  m_phi.assign(static_cast<std::size_t>(nc) * m_nv, 1.0);
  m_flux.resize(static_cast<std::size_t>(nf) * m_nv);
  m_face_lambda.resize(nf);
  m_source_integral.assign(static_cast<std::size_t>(nc) * m_nv, 0.0);
  m_lsq.build(m_mesh, m_num.gradient, m_num.gradient_stencil);  // stencil and coefficients
  m_quadratic_bgrad = m_num.boundary_gradient == BoundaryGradient::quadratic;
  if (m_quadratic_bgrad) {
    std::vector<std::uint32_t> data(m_mesh.n_tags());
    for (int t = 0; t < m_mesh.n_tags(); ++t) data[t] = m_bcs[t]->data_fields(m_nv);
    m_bfg.build(m_mesh, m_ng, data);
    m_bgrad.resize(static_cast<std::size_t>(nb) * m_ng);
  }
  update_geometry();
}

std::vector<std::string> FiniteVolume::wall_tags() const {
  std::vector<std::string> v;
  for (int t = 0; t < m_mesh.n_tags(); ++t)
    if (m_bcs[t]->is_wall()) v.push_back(m_mesh.tags[t]);
  return v;
}

void FiniteVolume::update_geometry() {
  m_lsq.update_geometry(m_mesh);
  if (m_quadratic_bgrad) m_bfg.update_geometry(m_mesh);
  const int nc = m_mesh.n_cells();
  m_wall_distance.assign(nc, kNoWall);
  if (m_nv == 5 && !wall_tags().empty()) {
    if (static_cast<int>(m_mesh.wall_distance.size()) != nc)
      throw std::invalid_argument(
          "FiniteVolume: physics = rans_sa with wall boundaries needs the wall distance; call "
          "mesh.compute_wall_distance(wall tags) before building the discretisation");
    m_wall_distance = m_mesh.wall_distance;
  }
  integrate_source();
}

void FiniteVolume::set_face_grid_speed(const std::vector<double>& swept_rate) {
  if (static_cast<int>(swept_rate.size()) != m_mesh.n_faces())
    throw std::invalid_argument("set_face_grid_speed: expected " +
                                std::to_string(m_mesh.n_faces()) + " face values, got " +
                                std::to_string(swept_rate.size()));
  m_face_speed = swept_rate;
}

void FiniteVolume::set_face_grid_velocity(const std::vector<Vec2>& velocity) {
  if (static_cast<int>(velocity.size()) != m_mesh.n_faces())
    throw std::invalid_argument("set_face_grid_velocity: expected " +
                                std::to_string(m_mesh.n_faces()) + " face vectors, got " +
                                std::to_string(velocity.size()));
  m_face_velocity = velocity;
  m_has_face_velocity = true;
}

void FiniteVolume::set_source(SourceFunction source) {
  m_source = std::move(source);
  integrate_source();
}

void FiniteVolume::set_exact_state(const ExactState& w) {
  for (auto& bc : m_bcs) bc->set_exact_state(w);
}

void FiniteVolume::set_lift_coefficient(double cl) {
  for (auto& bc : m_bcs) bc->set_lift_coefficient(cl);
}

bool FiniteVolume::uses_lift_coefficient() const {
  for (const auto& bc : m_bcs)
    if (bc->uses_lift_coefficient()) return true;
  return false;
}

void FiniteVolume::integrate_source() {
  std::fill(m_source_integral.begin(), m_source_integral.end(), 0.0);
  if (!m_source) return;
  std::vector<double> s(m_nv);
  const auto tri = [&](const Vec2& a, const Vec2& b, const Vec2& c, double* out) {
    const double area = 0.5 * ((b - a)[0] * (c - a)[1] - (b - a)[1] * (c - a)[0]);
    const Vec2 mids[3] = {0.5 * (a + b), 0.5 * (b + c), 0.5 * (c + a)};
    for (const Vec2& x : mids) {
      m_source(x[0], x[1], s.data());
      for (int k = 0; k < m_nv; ++k) out[k] += area / 3.0 * s[k];
    }
  };
  for (int c = 0; c < m_mesh.n_cells(); ++c) {
    const int o = m_mesh.cell_offsets[c];
    const int nn = m_mesh.cell_size(c);
    const Vec2& p0 = m_mesh.nodes[m_mesh.cell_nodes[o]];
    double* out = m_source_integral.data() + static_cast<std::size_t>(c) * m_nv;
    for (int t = 1; t + 1 < nn; ++t)
      tri(p0, m_mesh.nodes[m_mesh.cell_nodes[o + t]], m_mesh.nodes[m_mesh.cell_nodes[o + t + 1]],
          out);
  }
}

BoundaryFace FiniteVolume::boundary_face(int f) const {
  BoundaryFace bf;
  bf.x = m_mesh.face_centroid[f];
  bf.n = m_mesh.face_normal[f];
  bf.vgn = m_face_speed[f] / m_mesh.face_length[f];
  bf.wall_velocity = m_has_face_velocity ? m_face_velocity[f] : Vec2(bf.vgn * bf.n);
  return bf;
}

void FiniteVolume::check_ready() const {
  for (int t = 0; t < m_mesh.n_tags(); ++t)
    if (!m_bcs[t]->ready())
      throw std::logic_error("bc." + m_mesh.tags[t] + ": type '" + m_bcs[t]->type() +
                             "' needs an exact state (FiniteVolume::set_exact_state)");
}

template <int NV>
void FiniteVolume::prepare_gradients(const double* Ug) {
  constexpr int NG = NV + 1;
  const int nc = m_mesh.n_cells(), nf = m_mesh.n_faces(), nif = m_mesh.n_interior_faces;
#pragma omp parallel for schedule(static)
  for (int c = 0; c < nc; ++c) {
    const State<double, NV> w =
        to_primitive<double, NV>(load<NV>(Ug + static_cast<std::size_t>(c) * NV), m_gas);
    double* q = m_qc.data() + static_cast<std::size_t>(c) * NG;
    for (int k = 0; k < NV; ++k) q[k] = w[k];
    q[NV] = temperature(w[0], w[3], m_gas);
  }
#pragma omp parallel for schedule(static)
  for (int f = nif; f < nf; ++f) {
    const mesh::Face& fc = m_mesh.faces[f];
    const State<double, NV> Ui = load<NV>(Ug + static_cast<std::size_t>(fc.owner) * NV);
    State<double, NV> Ub;
    m_bcs[fc.tag]->state(boundary_face(f), Ui, Ub);
    State<double, NV> w = to_primitive<double, NV>(Ub, m_gas);
    if (m_bcs[fc.tag]->ghost()) {
      const State<double, NV> wi = to_primitive<double, NV>(Ui, m_gas);
      for (int k = 0; k < NV; ++k) w[k] = 0.5 * (w[k] + wi[k]);
    }
    double* q = m_qb.data() + static_cast<std::size_t>(f - nif) * NG;
    for (int k = 0; k < NV; ++k) q[k] = w[k];
    q[NV] = temperature(w[0], w[3], m_gas);
  }
  m_lsq.compute(m_mesh, NG, m_qc.data(), m_qb.data(), m_grad.data());
  if (m_quadratic_bgrad) {
    m_bfg.compute(m_mesh, NG, m_qc.data(), m_qb.data(), m_bgrad.data());
    m_bfg.owner_gradients(m_mesh, NG, m_qc.data(), m_qb.data(), m_grad.data());
  }
}

template <int NV>
void FiniteVolume::limiter() {
  constexpr int NG = NV + 1;
  const int nc = m_mesh.n_cells(), nif = m_mesh.n_interior_faces;
  const double K = m_num.venkatakrishnan_k;
#pragma omp parallel for schedule(static)
  for (int c = 0; c < nc; ++c) {
    const double* q0 = m_qc.data() + static_cast<std::size_t>(c) * NG;
    const Vec2* g = m_grad.data() + static_cast<std::size_t>(c) * NG;
    double* phi = m_phi.data() + static_cast<std::size_t>(c) * NV;
    double qmax[NV], qmin[NV];
    for (int k = 0; k < NV; ++k) qmax[k] = qmin[k] = q0[k];
    for (int s = m_mesh.cell_offsets[c]; s < m_mesh.cell_offsets[c + 1]; ++s) {
      const int f = m_mesh.cell_faces[s];
      const mesh::Face& fc = m_mesh.faces[f];
      const double* qn =
          fc.neighbour < 0
              ? m_qb.data() + static_cast<std::size_t>(f - nif) * NG
              : m_qc.data() +
                    static_cast<std::size_t>(fc.owner == c ? fc.neighbour : fc.owner) * NG;
      for (int k = 0; k < NV; ++k) {
        qmax[k] = std::max(qmax[k], qn[k]);
        qmin[k] = std::min(qmin[k], qn[k]);
      }
    }
    const double h = std::sqrt(m_mesh.cell_area[c]);
    const double eps2 = std::pow(K * h, 3);
    for (int k = 0; k < NV; ++k) phi[k] = 1.0;
    for (int s = m_mesh.cell_offsets[c]; s < m_mesh.cell_offsets[c + 1]; ++s) {
      const int f = m_mesh.cell_faces[s];
      const Vec2 r = m_mesh.face_centroid[f] - m_mesh.cell_centroid[c];
      for (int k = 0; k < NV; ++k) {
        const double d2 = g[k].dot(r);
        if (std::abs(d2) <= 1e-300) continue;
        const double d1 = d2 > 0.0 ? qmax[k] - q0[k] : qmin[k] - q0[k];
        const double num = (d1 * d1 + eps2) * d2 + 2.0 * d2 * d2 * d1;
        const double den = d2 * (d1 * d1 + 2.0 * d2 * d2 + d1 * d2 + eps2);
        phi[k] = std::min(phi[k], num / den);
      }
    }
  }
}

template <int NV>
void FiniteVolume::assemble(const double* U, double* R, bool second_order, const double* Ug) {
  constexpr int NG = NV + 1;
  check_ready();
  const int nc = m_mesh.n_cells(), nf = m_mesh.n_faces();
  prepare_gradients<NV>(Ug);
  const bool limit = second_order && m_num.limiter == Limiter::venkatakrishnan;
  if (limit) limiter<NV>();
  const bool sa_first = m_num.sa_convection == SaConvection::first;
  const FaceCtx ctx{&m_gas, &m_visc, &m_flow.sa, m_num.flux, m_num.roe, m_flow.viscous()};
  static const std::array<double, 5> ones{1, 1, 1, 1, 1};

#pragma omp parallel for schedule(static)
  for (int c = 0; c < nc; ++c) {
    const State<double, NV> w =
        to_primitive<double, NV>(load<NV>(U + static_cast<std::size_t>(c) * NV), m_gas);
    for (int k = 0; k < NV; ++k) m_W[static_cast<std::size_t>(c) * NV + k] = w[k];
  }

#pragma omp parallel for schedule(static)
  for (int f = 0; f < nf; ++f) {
    const mesh::Face& fc = m_mesh.faces[f];
    const int L = fc.owner;
    const Vec2& xf = m_mesh.face_centroid[f];
    const Vec2& n = m_mesh.face_normal[f];
    const double len = m_mesh.face_length[f];
    const double* WLc = m_W.data() + static_cast<std::size_t>(L) * NV;
    const Vec2* gL = m_grad.data() + static_cast<std::size_t>(L) * NG;
    const double* phiL = limit ? m_phi.data() + static_cast<std::size_t>(L) * NV : ones.data();
    const State<double, NV> ULc = load<NV>(U + static_cast<std::size_t>(L) * NV);
    double* out = m_flux.data() + static_cast<std::size_t>(f) * NV;
    if (fc.neighbour >= 0) {
      const int Rc = fc.neighbour;
      const double* WRc = m_W.data() + static_cast<std::size_t>(Rc) * NV;
      const Vec2* gR = m_grad.data() + static_cast<std::size_t>(Rc) * NG;
      const double* phiR = limit ? m_phi.data() + static_cast<std::size_t>(Rc) * NV : ones.data();
      State<double, NV> UL, UR;
      if (second_order) {
        UL = to_conservative<double, NV>(
            reconstruct<NV>(WLc, gL, phiL, xf - m_mesh.cell_centroid[L], sa_first), m_gas);
        UR = to_conservative<double, NV>(
            reconstruct<NV>(WRc, gR, phiR, xf - m_mesh.cell_centroid[Rc], sa_first), m_gas);
      } else {
        UL = ULc;
        UR = load<NV>(U + static_cast<std::size_t>(Rc) * NV);
      }
      const FaceMotion fm{n, m_face_speed[f] / len};
      State<double, NV> F = m_num.flux == InviscidScheme::roe
                                ? roe_flux_t<double, NV>(UL, UR, fm, m_gas, m_num.roe)
                                : hllc_flux_t<double, NV>(UL, UR, fm, m_gas);
      if (ctx.viscous) {
        const Gradients avg = 0.5 * (gradient_block(gL, NV) + gradient_block(gR, NV));
        State<double, NV> wf;
        for (int k = 0; k < NV; ++k) wf[k] = 0.5 * (WLc[k] + WRc[k]);
        const auto gq =
            face_gradient_t<double>(avg, gradient_variables_t<double, NV>(load<NV>(WLc), m_gas),
                                    gradient_variables_t<double, NV>(load<NV>(WRc), m_gas),
                                    m_mesh.cell_centroid[Rc] - m_mesh.cell_centroid[L]);
        const State<double, NV> Fv =
            viscous_flux_t<double, NV>(wf, gq, n, m_gas, m_visc, m_flow.sa);
        for (int k = 0; k < NV; ++k) F[k] -= Fv[k];
      }
      for (int k = 0; k < NV; ++k) out[k] = F[k] * len;
    } else {
      const BoundaryFace bf = boundary_face(f);
      const Vec2 d = xf - m_mesh.cell_centroid[L];
      const State<double, NV> Uin =
          second_order
              ? to_conservative<double, NV>(reconstruct<NV>(WLc, gL, phiL, d, sa_first), m_gas)
              : ULc;
      const int b = f - m_mesh.n_interior_faces;
      Gradients gfb;
      const bool quad = m_quadratic_bgrad && m_bfg.available(b);
      if (quad) gfb = gradient_block(m_bgrad.data() + static_cast<std::size_t>(b) * NG, NV);
      const State<double, NV> F =
          boundary_flux<double, NV>(*m_bcs[fc.tag], bf, Uin, ULc, !second_order,
                                    gradient_block(gL, NV), d, len, ctx, quad ? &gfb : nullptr);
      for (int k = 0; k < NV; ++k) out[k] = F[k];
    }
  }

  const bool sa = NV == 5;
  const auto sa_variant = m_flow.sa_variant;
#pragma omp parallel for schedule(static)
  for (int c = 0; c < nc; ++c) {
    double* r = R + static_cast<std::size_t>(c) * NV;
    net_face_flux<NV>(m_mesh, c, m_flux.data(), r);
    if (sa) {
      const Vec2* g = m_grad.data() + static_cast<std::size_t>(c) * NG;
      SaSourceInputs in;
      in.vorticity = std::abs(g[2][0] - g[1][1]);
      in.wall_distance = m_wall_distance[c];
      in.grad_rho_dot_grad_nt = g[0].dot(g[NV - 1]);
      in.grad_nt_sq = g[NV - 1].squaredNorm();
      const double* w = m_W.data() + static_cast<std::size_t>(c) * NV;
      const double mu = m_visc.mu(temperature(w[0], w[3], m_gas));
      const double q = sa_source_value(w[0], w[NV - 1], mu, in, m_flow.sa, sa_variant);
      r[NV - 1] -= q * m_mesh.cell_area[c];
    }
    const double* src = m_source_integral.data() + static_cast<std::size_t>(c) * NV;
    for (int k = 0; k < NV; ++k) r[k] -= src[k];
  }
}

void FiniteVolume::residual(const Eigen::VectorXd& U, Eigen::VectorXd& R) {
  if (U.size() != n_unknowns())
    throw std::invalid_argument("FiniteVolume::residual: U has " + std::to_string(U.size()) +
                                " entries, expected " + std::to_string(n_unknowns()));
  R.resize(n_unknowns());
  if (m_nv == 5)
    assemble<5>(U.data(), R.data(), true, U.data());
  else
    assemble<4>(U.data(), R.data(), true, U.data());
}

bool FiniteVolume::jacobian_vector(const Eigen::VectorXd& U, const Eigen::VectorXd& V,
                                   Eigen::VectorXd& JV) {
  if (U.size() != n_unknowns() || V.size() != n_unknowns())
    throw std::invalid_argument("FiniteVolume::jacobian_vector: U or V has the wrong size");
  if (m_num.limiter != Limiter::none) return false;
  JV.resize(n_unknowns());
  if (m_nv == 5)
    jacobian_vector_t<5>(U.data(), V.data(), JV.data());
  else
    jacobian_vector_t<4>(U.data(), V.data(), JV.data());
  return true;
}

template <int NV>
void FiniteVolume::jacobian_vector_t(const double* U, const double* V, double* JV) {
  constexpr int NG = NV + 1;
  check_ready();
  const int nc = m_mesh.n_cells(), nf = m_mesh.n_faces(), nif = m_mesh.n_interior_faces;
  const std::size_t ncv = static_cast<std::size_t>(nc) * NV;
  JvBuffers& b = m_jv;
  b.W.resize(ncv);
  b.dW.resize(ncv);
  b.qc.resize(static_cast<std::size_t>(nc) * NG);
  b.dqc.resize(b.qc.size());
  b.qb.resize(static_cast<std::size_t>(nf - nif) * NG);
  b.dqb.resize(b.qb.size());
  b.grad.resize(b.qc.size());
  b.dgrad.resize(b.qc.size());
  b.dflux.resize(static_cast<std::size_t>(nf) * NV);
  const auto cell_state = [&](int c) {
    State<D1, NV> u;
    for (int k = 0; k < NV; ++k) {
      const std::size_t i = static_cast<std::size_t>(c) * NV + k;
      u[k] = dual1(U[i], V[i]);
    }
    return u;
  };
  const auto store = [](const State<D1, NV>& w, const Gas& gas, double* q, double* dq) {
    for (int k = 0; k < NV; ++k) {
      q[k] = w[k].v;
      dq[k] = w[k].d[0];
    }
    const D1 T = temperature<D1>(w[0], w[3], gas);
    q[NV] = T.v;
    dq[NV] = T.d[0];
  };

  // Gradient fields of the primitive variables and T, and their directional derivatives (the
  // gradient operator is linear, so the derivative of a gradient is the gradient of the
  // derivatives).
#pragma omp parallel for schedule(static)
  for (int c = 0; c < nc; ++c) {
    const State<D1, NV> w = to_primitive<D1, NV>(cell_state(c), m_gas);
    for (int k = 0; k < NV; ++k) {
      b.W[static_cast<std::size_t>(c) * NV + k] = w[k].v;
      b.dW[static_cast<std::size_t>(c) * NV + k] = w[k].d[0];
    }
    store(w, m_gas, b.qc.data() + static_cast<std::size_t>(c) * NG,
          b.dqc.data() + static_cast<std::size_t>(c) * NG);
  }
#pragma omp parallel for schedule(static)
  for (int f = nif; f < nf; ++f) {
    const mesh::Face& fc = m_mesh.faces[f];
    const State<D1, NV> Ui = cell_state(fc.owner);
    State<D1, NV> Ub;
    m_bcs[fc.tag]->state(boundary_face(f), Ui, Ub);
    State<D1, NV> w = to_primitive<D1, NV>(Ub, m_gas);
    if (m_bcs[fc.tag]->ghost()) {
      const State<D1, NV> wi = to_primitive<D1, NV>(Ui, m_gas);
      for (int k = 0; k < NV; ++k) w[k] = 0.5 * (w[k] + wi[k]);
    }
    store(w, m_gas, b.qb.data() + static_cast<std::size_t>(f - nif) * NG,
          b.dqb.data() + static_cast<std::size_t>(f - nif) * NG);
  }
  m_lsq.compute(m_mesh, NG, b.qc.data(), b.qb.data(), b.grad.data());
  m_lsq.compute(m_mesh, NG, b.dqc.data(), b.dqb.data(), b.dgrad.data());
  if (m_quadratic_bgrad) {
    b.bgrad.resize(b.qb.size());
    b.dbgrad.resize(b.qb.size());
    m_bfg.compute(m_mesh, NG, b.qc.data(), b.qb.data(), b.bgrad.data());
    m_bfg.compute(m_mesh, NG, b.dqc.data(), b.dqb.data(), b.dbgrad.data());
    m_bfg.owner_gradients(m_mesh, NG, b.qc.data(), b.qb.data(), b.grad.data());
    m_bfg.owner_gradients(m_mesh, NG, b.dqc.data(), b.dqb.data(), b.dgrad.data());
  }

  const bool sa_first = m_num.sa_convection == SaConvection::first;
  const FaceCtx ctx{&m_gas, &m_visc, &m_flow.sa, m_num.flux, m_num.roe, m_flow.viscous()};
  const auto prim = [&](int c) {
    State<D1, NV> w;
    for (int k = 0; k < NV; ++k) {
      const std::size_t i = static_cast<std::size_t>(c) * NV + k;
      w[k] = dual1(b.W[i], b.dW[i]);
    }
    return w;
  };

#pragma omp parallel for schedule(static)
  for (int f = 0; f < nf; ++f) {
    const mesh::Face& fc = m_mesh.faces[f];
    const int L = fc.owner;
    const Vec2& xf = m_mesh.face_centroid[f];
    const Vec2& n = m_mesh.face_normal[f];
    const double len = m_mesh.face_length[f];
    const std::size_t oL = static_cast<std::size_t>(L);
    const Vec2* gL = b.grad.data() + oL * NG;
    const Vec2* dgL = b.dgrad.data() + oL * NG;
    double* out = b.dflux.data() + static_cast<std::size_t>(f) * NV;
    State<D1, NV> F;
    if (fc.neighbour >= 0) {
      const int Rc = fc.neighbour;
      const std::size_t oR = static_cast<std::size_t>(Rc);
      const Vec2* gR = b.grad.data() + oR * NG;
      const Vec2* dgR = b.dgrad.data() + oR * NG;
      const State<D1, NV> UL = to_conservative<D1, NV>(
          reconstruct_dual<NV>(b.W.data() + oL * NV, b.dW.data() + oL * NV, gL, dgL,
                               xf - m_mesh.cell_centroid[L], sa_first),
          m_gas);
      const State<D1, NV> UR = to_conservative<D1, NV>(
          reconstruct_dual<NV>(b.W.data() + oR * NV, b.dW.data() + oR * NV, gR, dgR,
                               xf - m_mesh.cell_centroid[Rc], sa_first),
          m_gas);
      const FaceMotion fm{n, m_face_speed[f] / len};
      F = m_num.flux == InviscidScheme::roe ? roe_flux_t<D1, NV>(UL, UR, fm, m_gas, m_num.roe)
                                            : hllc_flux_t<D1, NV>(UL, UR, fm, m_gas);
      if (ctx.viscous) {
        const DualGradients<D1> avg = dual_gradient_block(gL, dgL, gR, dgR, NV);
        const State<D1, NV> WL = prim(L), WR = prim(Rc);
        State<D1, NV> wf;
        for (int k = 0; k < NV; ++k) wf[k] = 0.5 * (WL[k] + WR[k]);
        const auto gq = face_gradient_t<D1, DualGradients<D1>>(
            avg, gradient_variables_t<D1, NV>(WL, m_gas), gradient_variables_t<D1, NV>(WR, m_gas),
            m_mesh.cell_centroid[Rc] - m_mesh.cell_centroid[L]);
        const State<D1, NV> Fv = viscous_flux_t<D1, NV>(wf, gq, n, m_gas, m_visc, m_flow.sa);
        for (int k = 0; k < NV; ++k) F[k] -= Fv[k];
      }
      for (int k = 0; k < NV; ++k) out[k] = F[k].d[0] * len;
    } else {
      const Vec2 d = xf - m_mesh.cell_centroid[L];
      const State<D1, NV> Uc = cell_state(L);
      const State<D1, NV> Uin = to_conservative<D1, NV>(
          reconstruct_dual<NV>(b.W.data() + oL * NV, b.dW.data() + oL * NV, gL, dgL, d, sa_first),
          m_gas);
      const int bi = f - nif;
      const bool quad = m_quadratic_bgrad && m_bfg.available(bi);
      DualGradients<D1> gfb;
      if (quad) {
        const std::size_t ob = static_cast<std::size_t>(bi) * NG;
        gfb = dual_gradient_block(b.bgrad.data() + ob, b.dbgrad.data() + ob, nullptr, nullptr, NV);
      }
      F = boundary_flux<D1, NV, DualGradients<D1>>(
          *m_bcs[fc.tag], boundary_face(f), Uin, Uc, false,
          dual_gradient_block(gL, dgL, nullptr, nullptr, NV), d, len, ctx, quad ? &gfb : nullptr);
      for (int k = 0; k < NV; ++k) out[k] = F[k].d[0];
    }
  }

  const auto sa_variant = m_flow.sa_variant;
#pragma omp parallel for schedule(static)
  for (int c = 0; c < nc; ++c) {
    double* r = JV + static_cast<std::size_t>(c) * NV;
    net_face_flux<NV>(m_mesh, c, b.dflux.data(), r);
    if constexpr (NV == 5) {
      const std::size_t o = static_cast<std::size_t>(c) * NG;
      const Vec2* g = b.grad.data() + o;
      const Vec2* dg = b.dgrad.data() + o;
      const auto dot = [&](int i, int j) {
        return dual1(g[i].dot(g[j]), dg[i].dot(g[j]) + g[i].dot(dg[j]));
      };
      SaSourceInputsT<D1> in;
      in.vorticity = abs(dual1(g[2][0] - g[1][1], dg[2][0] - dg[1][1]));
      in.wall_distance = m_wall_distance[c];
      in.grad_rho_dot_grad_nt = dot(0, 4);
      in.grad_nt_sq = dot(4, 4);
      const State<D1, NV> w = prim(c);
      const D1 mu = m_visc.mu<D1>(temperature<D1>(w[0], w[3], m_gas));
      const D1 q =
          sa_variant == SaVariant::ft2
              ? sa_source<SaWithFt2, D1, SaSourceInputsT<D1>>(w[0], w[4], mu, in, m_flow.sa)
              : sa_source<SaNoFt2, D1, SaSourceInputsT<D1>>(w[0], w[4], mu, in, m_flow.sa);
      r[4] -= q.d[0] * m_mesh.cell_area[c];
    }
  }
}

void FiniteVolume::residual_first_order(const Eigen::VectorXd& U, Eigen::VectorXd& R,
                                        const Eigen::VectorXd* U_gradients) {
  if (U.size() != n_unknowns() || (U_gradients && U_gradients->size() != n_unknowns()))
    throw std::invalid_argument("FiniteVolume::residual_first_order: wrong vector size");
  R.resize(n_unknowns());
  const double* ug = U_gradients ? U_gradients->data() : U.data();
  if (m_nv == 5)
    assemble<5>(U.data(), R.data(), false, ug);
  else
    assemble<4>(U.data(), R.data(), false, ug);
}

template <int NV>
void FiniteVolume::jacobian_t(const double* U, linalg::BlockSparseMatrix& J) {
  constexpr int NG = NV + 1;
  constexpr int B = NV * NV;
  check_ready();
  const int nc = m_mesh.n_cells(), nf = m_mesh.n_faces();
  prepare_gradients<NV>(U);
  m_jface.resize(static_cast<std::size_t>(nf) * 2 * B);
  const FaceCtx ctx{&m_gas, &m_visc, &m_flow.sa, m_num.flux, m_num.roe, m_flow.viscous()};

#pragma omp parallel for schedule(static)
  for (int f = 0; f < nf; ++f) {
    const mesh::Face& fc = m_mesh.faces[f];
    const int L = fc.owner;
    const Vec2& n = m_mesh.face_normal[f];
    const double len = m_mesh.face_length[f];
    const Vec2* gL = m_grad.data() + static_cast<std::size_t>(L) * NG;
    double* jl = m_jface.data() + static_cast<std::size_t>(f) * 2 * B;
    double* jr = jl + B;
    if (fc.neighbour >= 0) {
      const int Rc = fc.neighbour;
      const Vec2* gR = m_grad.data() + static_cast<std::size_t>(Rc) * NG;
      const Vec<NV> UL = Eigen::Map<const Vec<NV>>(U + static_cast<std::size_t>(L) * NV);
      const Vec<NV> UR = Eigen::Map<const Vec<NV>>(U + static_cast<std::size_t>(Rc) * NV);
      const FaceMotion fm{n, m_face_speed[f] / len};
      // The cells' primitives, computed by prepare_gradients above (the first NV of m_qc's NG).
      const Vec<NV> WL = Eigen::Map<const Vec<NV>>(m_qc.data() + static_cast<std::size_t>(L) * NG);
      const Vec<NV> WR = Eigen::Map<const Vec<NV>>(m_qc.data() + static_cast<std::size_t>(Rc) * NG);
      Vec<NV> F, Fv;
      Mat<NV> dL, dR, vL, vR;
      // Roe's Jacobians come in the primitive variables and take the viscous ones before the one
      // chain rule to U; HLLC's come in U.
      const bool roe = m_num.flux == InviscidScheme::roe;
      if (roe)
        roe_flux_primitive_jacobian<NV>(UL, UR, WL, WR, fm, m_gas, m_num.roe, F, dL, dR);
      else
        inviscid_flux_jacobian<NV>(m_num.flux, UL, UR, fm, m_gas, m_num.roe, F, dL, dR);
      if (ctx.viscous) {
        const Gradients avg = 0.5 * (gradient_block(gL, NV) + gradient_block(gR, NV));
        viscous_flux_compact_primitive_jacobian<NV>(
            WL, WR, avg, m_mesh.cell_centroid[Rc] - m_mesh.cell_centroid[L], n, m_gas, m_visc,
            m_flow.sa, Fv, vL, vR);
        dL -= roe ? vL : primitive_to_conservative_chain<NV>(vL, WL, m_gas);
        dR -= roe ? vR : primitive_to_conservative_chain<NV>(vR, WR, m_gas);
      }
      if (roe) {
        dL = primitive_to_conservative_chain<NV>(dL, WL, m_gas);
        dR = primitive_to_conservative_chain<NV>(dR, WR, m_gas);
      }
      for (int i = 0; i < NV; ++i)
        for (int k = 0; k < NV; ++k) {
          jl[i * NV + k] = dL(i, k) * len;
          jr[i * NV + k] = dR(i, k) * len;
        }
    } else {
      using D = Dual<NV>;
      State<D, NV> u;
      for (int k = 0; k < NV; ++k) u[k] = D::seed(U[static_cast<std::size_t>(L) * NV + k], k);
      const Vec2 d = m_mesh.face_centroid[f] - m_mesh.cell_centroid[L];
      const int bi = f - m_mesh.n_interior_faces;
      State<D, NV> F;
      if (m_quadratic_bgrad && m_bfg.available(bi) && ctx.viscous) {
        // The quadratic face gradient, linearised in the owner's value and the face's own
        // boundary value (the other stencil values are frozen, like the cell gradients here).
        const Gradients gf = gradient_block(m_bgrad.data() + static_cast<std::size_t>(bi) * NG, NV);
        const BoundaryFace bf = boundary_face(f);
        State<D, NV> ub;
        m_bcs[fc.tag]->state(bf, u, ub);
        const auto qc = gradient_variables_t<D, NV>(to_primitive<D, NV>(u, m_gas), m_gas);
        const auto qb = gradient_variables_t<D, NV>(to_primitive<D, NV>(ub, m_gas), m_gas);
        const int field[4] = {1, 2, NV, 4};
        DualGradients<D> frozen, lin;
        for (int j = 0; j < 4; ++j) {
          if (j == 3 && NV != 5) break;
          const Vec2& ac = m_bfg.owner_coefficient(bi, field[j]);
          const Vec2 ab = m_bfg.self_coefficient(bi, field[j]);
          const D dqc = qc[j] - qc[j].v, dqb = qb[j] - qb[j].v;
          for (int i = 0; i < 2; ++i) {
            frozen(i, j) = D(gf(i, j));
            lin(i, j) = D(gf(i, j)) + ac[i] * dqc + ab[i] * dqb;
          }
        }
        F = boundary_flux<D, NV, DualGradients<D>>(*m_bcs[fc.tag], bf, u, u, true, frozen, d, len,
                                                   ctx, &lin);
      } else {
        F = boundary_flux<D, NV>(*m_bcs[fc.tag], boundary_face(f), u, u, true,
                                 gradient_block(gL, NV), d, len, ctx);
      }
      for (int i = 0; i < NV; ++i)
        for (int k = 0; k < NV; ++k) jl[i * NV + k] = F[i].d[k];
    }
  }

  const auto sa_variant = m_flow.sa_variant;
#pragma omp parallel for schedule(static)
  for (int c = 0; c < nc; ++c) {
    for (int s = J.row_ptr()[c]; s < J.row_ptr()[c + 1]; ++s) std::fill_n(J.block(s), B, 0.0);
    double* diag = J.block(J.diag_slot(c));
    for (int s = m_mesh.cell_offsets[c]; s < m_mesh.cell_offsets[c + 1]; ++s) {
      const int f = m_mesh.cell_faces[s];
      const bool own = m_mesh.faces[f].owner == c;
      const double sign = own ? 1.0 : -1.0;
      const double* jl = m_jface.data() + static_cast<std::size_t>(f) * 2 * B;
      const double* jr = jl + B;
      const double* self = own ? jl : jr;
      for (int k = 0; k < B; ++k) diag[k] += sign * self[k];
      if (m_offdiag_slot[s] >= 0) {
        const double* other = own ? jr : jl;
        double* off = J.block(m_offdiag_slot[s]);
        for (int k = 0; k < B; ++k) off[k] += sign * other[k];
      }
    }
    if constexpr (NV == 5) {
      const Vec2* g = m_grad.data() + static_cast<std::size_t>(c) * NG;
      SaSourceInputs in;
      in.vorticity = std::abs(g[2][0] - g[1][1]);
      in.wall_distance = m_wall_distance[c];
      in.grad_rho_dot_grad_nt = g[0].dot(g[4]);
      in.grad_nt_sq = g[4].squaredNorm();
      const Vec<5> Uc = Eigen::Map<const Vec<5>>(U + static_cast<std::size_t>(c) * 5);
      double q;
      Vec<5> dq;
      sa_source_jacobian(Uc, in, m_gas, m_visc, m_flow.sa, sa_variant, q, dq);
      for (int k = 0; k < 5; ++k) diag[4 * 5 + k] -= dq[k] * m_mesh.cell_area[c];
    }
  }
}

void FiniteVolume::jacobian(const Eigen::VectorXd& U, linalg::BlockSparseMatrix& J) {
  if (U.size() != n_unknowns())
    throw std::invalid_argument("FiniteVolume::jacobian: U has " + std::to_string(U.size()) +
                                " entries, expected " + std::to_string(n_unknowns()));
  if (J.pattern_id() != m_pattern.pattern_id())
    throw std::invalid_argument(
        "FiniteVolume::jacobian: J does not have the pattern of pattern() (use a copy of it)");
  if (m_nv == 5)
    jacobian_t<5>(U.data(), J);
  else
    jacobian_t<4>(U.data(), J);
}

template <int NV>
void FiniteVolume::spectral_t(const double* U, std::vector<double>& lambda) {
  const int nc = m_mesh.n_cells(), nf = m_mesh.n_faces();
  lambda.resize(nc);
  const bool visc = m_flow.viscous();
  const double vfac = std::max(4.0 / 3.0, m_gas.gamma / m_gas.prandtl);
#pragma omp parallel for schedule(static)
  for (int f = 0; f < nf; ++f) {
    const mesh::Face& fc = m_mesh.faces[f];
    const double len = m_mesh.face_length[f];
    const Vec2& n = m_mesh.face_normal[f];
    const State<double, NV> wl =
        to_primitive<double, NV>(load<NV>(U + static_cast<std::size_t>(fc.owner) * NV), m_gas);
    State<double, NV> w = wl;
    Vec2 d;
    if (fc.neighbour >= 0) {
      const State<double, NV> wr = to_primitive<double, NV>(
          load<NV>(U + static_cast<std::size_t>(fc.neighbour) * NV), m_gas);
      for (int k = 0; k < NV; ++k) w[k] = 0.5 * (wl[k] + wr[k]);
      d = m_mesh.cell_centroid[fc.neighbour] - m_mesh.cell_centroid[fc.owner];
    } else {
      d = m_mesh.face_centroid[f] - m_mesh.cell_centroid[fc.owner];
    }
    const double vr = w[1] * n[0] + w[2] * n[1] - m_face_speed[f] / len;
    double lam = (std::abs(vr) + sound_speed(w[0], std::max(w[3], 0.0), m_gas)) * len;
    if (visc) {
      const double mu = m_visc.mu(temperature(w[0], w[3], m_gas));
      double mut = 0.0;
      if constexpr (NV == 5) mut = sa_eddy_viscosity(w[0], w[4], mu, m_flow.sa);
      lam += vfac * (mu + mut) / w[0] * len / d.norm();
    }
    m_face_lambda[f] = lam;
  }
#pragma omp parallel for schedule(static)
  for (int c = 0; c < nc; ++c) {
    double s = 0.0;
    for (int k = m_mesh.cell_offsets[c]; k < m_mesh.cell_offsets[c + 1]; ++k)
      s += m_face_lambda[m_mesh.cell_faces[k]];
    lambda[c] = s;
  }
}

void FiniteVolume::spectral_radius(const Eigen::VectorXd& U, std::vector<double>& lambda) {
  if (m_nv == 5)
    spectral_t<5>(U.data(), lambda);
  else
    spectral_t<4>(U.data(), lambda);
}

bool FiniteVolume::admissible(const Eigen::VectorXd& U, int* worst_cell) const {
  const int nc = n_cells();
  for (int c = 0; c < nc; ++c) {
    const double* u = U.data() + static_cast<std::size_t>(c) * m_nv;
    bool ok = true;
    for (int k = 0; k < m_nv; ++k) ok = ok && std::isfinite(u[k]);
    if (ok) {
      const double rho = u[0];
      const double p = (m_gas.gamma - 1.0) * (u[3] - 0.5 * (u[1] * u[1] + u[2] * u[2]) / rho);
      ok = rho > 0.0 && p > 0.0;
    }
    if (!ok) {
      if (worst_cell) *worst_cell = c;
      return false;
    }
  }
  return true;
}

std::string FiniteVolume::describe_cell(int cell) const {
  if (cell < 0 || cell >= n_cells()) return "cell " + std::to_string(cell);
  const Vec2& x = m_mesh.cell_centroid[cell];
  char buf[96];
  std::snprintf(buf, sizeof buf, "cell %d at (%.6g, %.6g)", cell, x.x(), x.y());
  return buf;
}

Eigen::VectorXd FiniteVolume::freestream_field() const {
  Eigen::VectorXd U(n_unknowns());
  Eigen::VectorXd u0 = m_nv == 5 ? Eigen::VectorXd(m_flow.freestream.conservative<5>())
                                 : Eigen::VectorXd(m_flow.freestream.conservative<4>());
  for (int c = 0; c < n_cells(); ++c) U.segment(static_cast<Eigen::Index>(c) * m_nv, m_nv) = u0;
  return U;
}

void FiniteVolume::to_primitive_field(const Eigen::VectorXd& U, Eigen::VectorXd& W) const {
  W.resize(U.size());
  for (int c = 0; c < n_cells(); ++c) {
    const Eigen::Index o = static_cast<Eigen::Index>(c) * m_nv;
    if (m_nv == 5)
      W.segment<5>(o) = primitive<5>(U.segment<5>(o), m_gas);
    else
      W.segment<4>(o) = primitive<4>(U.segment<4>(o), m_gas);
  }
}

void FiniteVolume::to_conservative_field(const Eigen::VectorXd& W, Eigen::VectorXd& U) const {
  U.resize(W.size());
  for (int c = 0; c < n_cells(); ++c) {
    const Eigen::Index o = static_cast<Eigen::Index>(c) * m_nv;
    if (m_nv == 5)
      U.segment<5>(o) = conservative<5>(W.segment<5>(o), m_gas);
    else
      U.segment<4>(o) = conservative<4>(W.segment<4>(o), m_gas);
  }
}

CellOutputs FiniteVolume::cell_outputs(const Eigen::VectorXd& U) const {
  const int nc = n_cells();
  CellOutputs o;
  o.pressure.resize(nc);
  o.mach.resize(nc);
  o.cp.resize(nc);
  o.temperature.resize(nc);
  o.mu_t.assign(nc, 0.0);
  const Freestream& fs = m_flow.freestream;
  const double q_inf = 0.5 * fs.rho * (fs.u * fs.u + fs.v * fs.v);
  Eigen::VectorXd W;
  to_primitive_field(U, W);
  for (int c = 0; c < nc; ++c) {
    const double* w = W.data() + static_cast<std::size_t>(c) * m_nv;
    o.pressure[c] = w[3];
    o.temperature[c] = temperature(w[0], w[3], m_gas);
    o.mach[c] = std::hypot(w[1], w[2]) / sound_speed(w[0], w[3], m_gas);
    o.cp[c] = (w[3] - fs.p) / q_inf;
    if (m_nv == 5)
      o.mu_t[c] = sa_eddy_viscosity(w[0], w[4], m_visc.mu(o.temperature[c]), m_flow.sa);
  }
  return o;
}

template <int NV>
WallOutputs FiniteVolume::wall_t(const double* U) {
  constexpr int NG = NV + 1;
  check_ready();
  prepare_gradients<NV>(U);
  const Freestream& fs = m_flow.freestream;
  const double q_inf = 0.5 * fs.rho * (fs.u * fs.u + fs.v * fs.v);
  const Vec2 e_inf = Vec2(fs.u, fs.v).normalized();
  WallOutputs o;
  for (int t = 0; t < m_mesh.n_tags(); ++t) {
    const BoundaryCondition& bc = *m_bcs[t];
    if (!bc.is_wall()) continue;
    for (int f = m_mesh.faces_begin(t); f < m_mesh.faces_end(t); ++f) {
      const int c = m_mesh.faces[f].owner;
      const BoundaryFace bf = boundary_face(f);
      const State<double, NV> Uc = load<NV>(U + static_cast<std::size_t>(c) * NV);
      State<double, NV> Ub;
      bc.state(bf, Uc, Ub);
      const State<double, NV> Wb = to_primitive<double, NV>(Ub, m_gas);
      const State<double, NV> Wc = to_primitive<double, NV>(Uc, m_gas);
      const Vec2 d = m_mesh.face_centroid[f] - m_mesh.cell_centroid[c];
      Vec2 tau = Vec2::Zero();
      double yplus = 0.0;
      if (m_flow.viscous() && bc.has_viscous_flux()) {
        const Gradients avg = gradient_block(m_grad.data() + static_cast<std::size_t>(c) * NG, NV);
        auto gq = face_gradient_t<double>(avg, gradient_variables_t<double, NV>(Wc, m_gas),
                                          gradient_variables_t<double, NV>(Wb, m_gas), d);
        const int b = f - m_mesh.n_interior_faces;
        if (m_quadratic_bgrad && m_bfg.available(b)) {
          const Gradients gf =
              gradient_block(m_bgrad.data() + static_cast<std::size_t>(b) * NG, NV);
          for (int j = 0; j < 4; ++j) gq[j] = {gf(0, j), gf(1, j)};
        }
        const State<double, NV> Fv =
            viscous_flux_t<double, NV>(Wb, gq, bf.n, m_gas, m_visc, m_flow.sa);
        tau = Vec2(Fv[1], Fv[2]);
        const double mu_w = m_visc.mu(temperature(Wb[0], Wb[3], m_gas));
        const double tau_t = (tau - tau.dot(bf.n) * bf.n).norm();
        const double y1 = std::abs(d.dot(bf.n));
        yplus = Wb[0] * std::sqrt(tau_t / Wb[0]) * y1 / mu_w;
      }
      o.face.push_back(f);
      o.tag.push_back(t);
      o.pressure.push_back(Wb[3]);
      o.cp.push_back((Wb[3] - fs.p) / q_inf);
      o.cf.push_back(-tau.dot(e_inf) / q_inf);
      o.y_plus.push_back(yplus);
      o.tau_n.push_back(tau);
    }
  }
  return o;
}

WallOutputs FiniteVolume::wall_outputs(const Eigen::VectorXd& U) {
  return m_nv == 5 ? wall_t<5>(U.data()) : wall_t<4>(U.data());
}

}  // namespace flow
