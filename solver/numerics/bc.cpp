#include "solver/numerics/bc.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "solver/physics/boundary.hpp"

namespace flow {

namespace {

/// Wall: no slip at the face grid velocity (physics wall_state_t), adiabatic. For Euler the
/// slip state u_b = u_i - (u_i.n - v_g.n) n (the one adapter kept here: boundary.hpp has no
/// slip-wall kernel).
class WallBc : public BoundaryConditionT<WallBc> {
 public:
  WallBc(const FlowConfig& f) : m_gas(f.freestream.gas), m_slip(!f.viscous()) {}
  std::string type() const override { return "wall"; }
  BoundaryFlux flux_kind() const override { return BoundaryFlux::physical; }
  bool is_wall() const override { return true; }
  bool adiabatic() const override { return true; }
  bool has_viscous_flux() const override { return !m_slip; }
  /// No-slip: the velocity (the wall's) and nu_tilde = 0; rho, p and T are extrapolated.
  std::uint32_t data_fields(int nv) const override {
    return m_slip ? 0u : (1u << 1) | (1u << 2) | (nv == 5 ? 1u << 4 : 0u);
  }

  template <class S, int NV>
  State<S, NV> state_t(const BoundaryFace& f, const State<S, NV>& Ui) const {
    if (!m_slip) return wall_state_t<S, NV>(Ui, f.wall_velocity, m_gas);
    State<S, NV> W = to_primitive<S, NV>(Ui, m_gas);
    const S vr = W[1] * f.n[0] + W[2] * f.n[1] - f.vgn;
    W[1] = W[1] - vr * f.n[0];
    W[2] = W[2] - vr * f.n[1];
    return to_conservative<S, NV>(W, m_gas);
  }

 private:
  Gas m_gas;
  bool m_slip;
};

/// Symmetry plane: mirror ghost (physics symmetry_state_t), no viscous flux.
class SymmetryBc : public BoundaryConditionT<SymmetryBc> {
 public:
  SymmetryBc(const FlowConfig&) {}
  std::string type() const override { return "symmetry"; }
  BoundaryFlux flux_kind() const override { return BoundaryFlux::riemann; }
  bool has_viscous_flux() const override { return false; }
  bool ghost() const override { return true; }

  template <class S, int NV>
  State<S, NV> state_t(const BoundaryFace& f, const State<S, NV>& Ui) const {
    return symmetry_state_t<S, NV>(Ui, f.n);
  }
};

/// Characteristic far field (physics farfield_state_t), optional point vortex.
class FarfieldBc : public BoundaryConditionT<FarfieldBc> {
 public:
  FarfieldBc(const FlowConfig& f, bool vortex, double relaxation)
      : m_fs(f.freestream), m_relaxation(relaxation) {
    m_pv.enabled = vortex;
  }
  std::string type() const override { return "farfield"; }
  BoundaryFlux flux_kind() const override { return BoundaryFlux::riemann; }
  /// The vortex's lift moves towards the measured one by the relaxation factor.
  void set_lift_coefficient(double cl) override { m_pv.cl += m_relaxation * (cl - m_pv.cl); }
  bool uses_lift_coefficient() const override { return m_pv.enabled; }

  template <class S, int NV>
  State<S, NV> state_t(const BoundaryFace& f, const State<S, NV>& Ui) const {
    const Vec<NV> Winf = farfield_primitive<NV>(m_fs, f.x, m_pv);
    return farfield_state_t<S, NV>(Ui, f.n, f.vgn, Winf, m_fs.gas);
  }

 private:
  Freestream m_fs;
  double m_relaxation = 1.0;
  PointVortex m_pv;
};

/// Subsonic inflow with total pressure, total temperature and flow direction.
class InflowBc : public BoundaryConditionT<InflowBc> {
 public:
  InflowBc(const FlowConfig& f, double p0_ratio, double t0_ratio, double angle_deg)
      : m_gas(f.freestream.gas) {
    m_in.total_pressure = p0_ratio * f.freestream.p;
    m_in.total_temperature = t0_ratio;
    m_in.direction = Vec2(std::cos(angle_deg * std::numbers::pi / 180.0),
                          std::sin(angle_deg * std::numbers::pi / 180.0));
    m_in.nu_tilde = f.freestream.nu_tilde;
  }
  std::string type() const override { return "inflow"; }
  BoundaryFlux flux_kind() const override { return BoundaryFlux::riemann; }

  template <class S, int NV>
  State<S, NV> state_t(const BoundaryFace&, const State<S, NV>& Ui) const {
    return inflow_state_t<S, NV>(Ui, m_in, m_gas);
  }

 private:
  Gas m_gas;
  InflowData m_in;
};

/// Subsonic outflow at a fixed static pressure (supersonic: extrapolation).
class OutflowBc : public BoundaryConditionT<OutflowBc> {
 public:
  OutflowBc(const FlowConfig& f, double p_ratio)
      : m_gas(f.freestream.gas), m_pb(p_ratio * f.freestream.p) {}
  std::string type() const override { return "outflow"; }
  BoundaryFlux flux_kind() const override { return BoundaryFlux::riemann; }

  template <class S, int NV>
  State<S, NV> state_t(const BoundaryFace& f, const State<S, NV>& Ui) const {
    return outflow_state_t<S, NV>(Ui, f.n, f.vgn, m_pb, m_gas);
  }

 private:
  Gas m_gas;
  double m_pb;
};

/// Exact state from code (manufactured solutions).
class DirichletBc : public BoundaryConditionT<DirichletBc> {
 public:
  DirichletBc(const FlowConfig& f) : m_gas(f.freestream.gas) {}
  std::string type() const override { return "dirichlet"; }
  BoundaryFlux flux_kind() const override { return BoundaryFlux::riemann; }
  void set_exact_state(ExactState w) override { m_exact = std::move(w); }
  bool ready() const override { return static_cast<bool>(m_exact); }
  std::uint32_t data_fields(int nv) const override { return (1u << (nv + 1)) - 1u; }

  template <class S, int NV>
  State<S, NV> state_t(const BoundaryFace& f, const State<S, NV>& /*Ui*/) const {
    if (!m_exact)
      throw std::logic_error(
          "dirichlet boundary condition used without an exact state (set_exact_state)");
    double w[5] = {0, 0, 0, 0, 0};
    m_exact(f.x[0], f.x[1], w);
    State<S, NV> W;
    for (int k = 0; k < NV; ++k) W[k] = S(w[k]);
    return to_conservative<S, NV>(W, m_gas);
  }

 private:
  Gas m_gas;
  ExactState m_exact;
};

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + v[i];
  return s;
}

}  // namespace

BcRegistry::BcRegistry() {
  add("wall", [](core::Section&, const FlowConfig& f) { return std::make_unique<WallBc>(f); });
  add("symmetry",
      [](core::Section&, const FlowConfig& f) { return std::make_unique<SymmetryBc>(f); });
  add("farfield", [](core::Section& s, const FlowConfig& f) {
    const bool pv = s.boolean("point_vortex", false,
                              "farfield: add the compressible point-vortex velocity of the "
                              "current lift (circulation CL/2 about x = 0.25)");
    const double w = s.number(
        "point_vortex_relaxation", 0.5, core::Range{0.0, 1.0, true, false},
        "farfield, point_vortex: the vortex's lift moves by this fraction of the difference to "
        "the lift of each accepted steady iterate (1 = take it whole; see "
        "docs/verification-steady.md section 3)");
    return std::make_unique<FarfieldBc>(f, pv, w);
  });
  add("inflow", [](core::Section& s, const FlowConfig& f) {
    const double p0 = s.number("total_pressure_ratio", std::nullopt, core::Range::positive(),
                               "inflow: total pressure over the freestream static pressure");
    const double t0 = s.number("total_temperature_ratio", std::nullopt, core::Range::positive(),
                               "inflow: total temperature over the freestream temperature");
    const double ang =
        s.number("flow_angle_deg", f.freestream.alpha_deg, core::Range::open(-90.0, 90.0),
                 "inflow: flow direction from the x axis, degrees (default: flow.alpha_deg)");
    return std::make_unique<InflowBc>(f, p0, t0, ang);
  });
  add("outflow", [](core::Section& s, const FlowConfig& f) {
    const double pr = s.number("pressure_ratio", 1.0, core::Range::positive(),
                               "outflow: static back pressure over the freestream pressure");
    return std::make_unique<OutflowBc>(f, pr);
  });
  add("dirichlet",
      [](core::Section&, const FlowConfig& f) { return std::make_unique<DirichletBc>(f); });
}

BcRegistry& BcRegistry::global() {
  static BcRegistry r;
  return r;
}

void BcRegistry::add(const std::string& type, BcFactory factory) {
  m_factories[type] = std::move(factory);
}

std::vector<std::string> BcRegistry::types() const {
  std::vector<std::string> v;
  for (const auto& [k, f] : m_factories) v.push_back(k);
  return v;
}

const BcFactory& BcRegistry::factory(const std::string& type) const {
  const auto it = m_factories.find(type);
  if (it == m_factories.end())
    throw std::out_of_range("unknown boundary condition type '" + type +
                            "'; allowed: " + join(types()));
  return it->second;
}

namespace {
std::unique_ptr<BoundaryCondition> parse_one(core::Section t, const FlowConfig& flow) {
  const auto& reg = BcRegistry::global();
  const std::string type =
      t.choice("type", reg.types(), std::nullopt, "Boundary condition type of this mesh tag");
  auto bc = reg.factory(type)(t, flow);
  t.finish();
  return bc;
}
}  // namespace

std::vector<std::unique_ptr<BoundaryCondition>> parse_boundary_conditions(
    core::Section bc, const std::vector<std::string>& mesh_tags, const FlowConfig& flow) {
  const std::vector<std::string> keys = bc.table_keys();
  const std::string listed = "mesh tags: " + join(mesh_tags);
  for (const auto& k : keys)
    if (std::find(mesh_tags.begin(), mesh_tags.end(), k) == mesh_tags.end())
      bc.fail(k, "the mesh has no boundary tag '" + k + "'", listed);
  for (const auto& t : mesh_tags)
    if (std::find(keys.begin(), keys.end(), t) == keys.end())
      bc.fail(t,
              "mesh boundary tag '" + t + "' has no [" +
                  (bc.path().empty() ? std::string("bc") : bc.path()) + "." + t + "] table",
              listed);
  std::vector<std::unique_ptr<BoundaryCondition>> out;
  out.reserve(mesh_tags.size());
  for (const auto& t : mesh_tags)
    out.push_back(parse_one(bc.sub(t, "Boundary condition of one mesh tag", "<tag>"), flow));
  bc.finish();
  return out;
}

std::unique_ptr<BoundaryCondition> make_boundary_condition(const std::string& toml_body,
                                                           const FlowConfig& flow) {
  core::Config cfg = core::Config::parse("[bc.tag]\n" + toml_body + "\n", "<boundary condition>");
  core::Section root = cfg.root();
  core::Section bc = root.sub("bc", "Boundary conditions, one table per mesh tag");
  return parse_one(bc.sub("tag", "Boundary condition of one mesh tag", "<tag>"), flow);
}

}  // namespace flow
