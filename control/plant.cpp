#include "control/plant.hpp"

#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>
#include <stdexcept>

namespace control {

double LoopConfig::r_at(long k) const {
  double r = setpoint.empty() ? 0.0 : setpoint.front().second;
  for (const auto& [k0, v] : setpoint)
    if (k >= k0) r = v;
  return r;
}

PlantModel fopdt_model(double gain, double tau, double dead_time, double T) {
  PlantModel m;
  const double ratio = dead_time / T;
  int d = static_cast<int>(std::floor(ratio + 1e-12));
  double frac = ratio - d;
  if (frac < 1e-12) frac = 0.0;
  const double a = std::exp(-T / tau);
  const double a1f = std::pow(a, 1.0 - frac);
  // y_k = a y_{k-1} + K(1 - a^{1-f}) u_{k-1-d} + K(a^{1-f} - a) u_{k-2-d}
  m.den = {1.0, -a};
  m.num = {0.0, gain * (1.0 - a1f), gain * (a1f - a)};
  m.delay = d;
  return m;
}

namespace {

const std::vector<std::string> kTfKeys{"num", "den", "delay"};
const std::vector<std::string> kFopdtKeys{"gain", "time_constant", "dead_time", "sample_period"};
const std::vector<std::string> kSsKeys{"a", "b", "c", "d"};

Eigen::MatrixXd to_matrix(const std::vector<std::vector<double>>& r) {
  Eigen::MatrixXd M(static_cast<Eigen::Index>(r.size()),
                    r.empty() ? 0 : static_cast<Eigen::Index>(r[0].size()));
  for (std::size_t i = 0; i < r.size(); ++i)
    for (std::size_t j = 0; j < r[i].size(); ++j)
      M(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = r[i][j];
  return M;
}

PlantModel parse_model(Reader& r, double sample_period, bool allow_ss) {
  const std::string type =
      r.choice("type", {"tf", "fopdt", "ss"}, std::nullopt,
               "plant model: transfer function in z^-1, sampled FOPDT, or state space");
  PlantModel m;
  if (type == "tf") {
    r.reject(kFopdtKeys, "type = tf"), r.reject(kSsKeys, "type = tf");
    m.num = r.numbers("num", std::nullopt, Interval::any(),
                      "numerator b_0, b_1, ... in powers of z^-1", {}, 1);
    m.den = r.numbers("den", std::nullopt, Interval::any(),
                      "denominator 1, a_1, ... in powers of z^-1 (den[0] = 1)", {}, 1);
    if (m.den[0] != 1.0) r.fail("den", "den[0] must be 1", "1 as the first entry");
    m.delay =
        static_cast<int>(r.integer("delay", 0, Interval::closed(0, 1000), "input delay (samples)"));
  } else if (type == "fopdt") {
    r.reject(kTfKeys, "type = fopdt"), r.reject(kSsKeys, "type = fopdt");
    const double K = r.number("gain", std::nullopt, Interval::any(), "steady-state gain K");
    const double tau =
        r.number("time_constant", std::nullopt, Interval::positive(), "time constant (time units)");
    const double th =
        r.number("dead_time", 0.0, Interval::non_negative(), "dead time (time units)");
    const double T = r.number("sample_period", sample_period, Interval::positive(),
                              "sample period (time units); must equal control.sample_period");
    if (std::abs(T - sample_period) > 1e-12 * sample_period)
      r.fail("sample_period", "differs from control.sample_period", std::to_string(sample_period));
    if (K == 0.0) r.fail("gain", "must be non-zero", "non-zero number");
    m = fopdt_model(K, tau, th, T);
  } else {
    if (!allow_ss)
      r.fail("type", "a plant change is supported between tf and fopdt models only", "tf, fopdt");
    r.reject(kTfKeys, "type = ss"), r.reject(kFopdtKeys, "type = ss");
    m.state_space = true;
    m.A = to_matrix(r.rows("a", std::nullopt, 0, "state matrix A (rows)"));
    const Eigen::Index nx = m.A.rows();
    if (nx < 1 || m.A.cols() != nx) r.fail("a", "must be a non-empty square matrix", "n x n rows");
    m.B = to_matrix(r.rows("b", std::nullopt, 1, "input matrix B (n rows of 1)"));
    if (m.B.rows() != nx) r.fail("b", "must have as many rows as A", std::to_string(nx) + " rows");
    m.C = to_matrix(
        r.rows("c", std::nullopt, static_cast<std::size_t>(nx), "output matrix C (1 row of n)"));
    if (m.C.rows() != 1) r.fail("c", "must have exactly one row (SISO)", "1 row");
    m.D =
        to_matrix(r.rows("d", std::vector<std::vector<double>>{{0.0}}, 1, "feedthrough D (1 x 1)"));
    if (m.D.rows() != 1) r.fail("d", "must be 1 x 1", "[[value]]");
  }
  return m;
}

std::vector<std::pair<long, double>> parse_pairs(
    Reader& r, std::string_view key, std::optional<std::vector<std::vector<double>>> def,
    std::string_view doc) {
  const auto rows = r.rows(key, def, 2, doc);
  std::vector<std::pair<long, double>> out;
  for (const auto& row : rows) {
    if (row[0] < 0 || row[0] != std::floor(row[0]))
      r.fail(key, "step index must be a non-negative integer", "[k, value] with k >= 0");
    if (!out.empty() && row[0] <= static_cast<double>(out.back().first))
      r.fail(key, "step indices must increase", "increasing k");
    out.emplace_back(static_cast<long>(row[0]), row[1]);
  }
  return out;
}

}  // namespace

PlantConfig parse_plant_config(const toml::table* table, toml::table& resolved,
                               std::vector<KeyDoc>* docs, double sample_period) {
  Reader r(table, "plant", &resolved, docs);
  if (!table)
    r.fail("type", "the [plant] table is missing", "a [plant] table with type = tf, fopdt or ss");
  PlantConfig c;
  c.model = parse_model(r, sample_period, true);
  c.output_offset =
      r.number("output_offset", 0.0, Interval::any(), "constant added to the plant output");
  c.noise_std = r.number("noise_std", 0.0, Interval::non_negative(),
                         "standard deviation of white Gaussian measurement noise");
  c.seed = static_cast<std::uint64_t>(r.integer("seed", 1, Interval::non_negative(), "noise seed"));
  c.disturbances =
      parse_pairs(r, "disturbances", std::vector<std::vector<double>>{},
                  "output step disturbances [[k, dy], ...], each added from step k on");
  c.change_step = r.integer("change_step", -1, Interval::at_least(-1),
                            "step from which the plant is [plant.change] (-1 = never)");
  if (c.change_step >= 0) {
    if (c.model.state_space)
      r.fail("change_step", "a plant change needs type = tf or fopdt", "tf, fopdt");
    Reader ch =
        r.sub("change", "the plant after change_step (same keys as the model part of [plant])");
    c.changed = parse_model(ch, sample_period, false);
    ch.finish();
  } else if (r.has("change")) {
    r.fail("change", "[plant.change] needs change_step >= 0", "set plant.change_step");
  }
  r.finish();
  return c;
}

LoopConfig parse_loop_config(const toml::table* table, toml::table& resolved,
                             std::vector<KeyDoc>* docs) {
  Reader r(table, "loop", &resolved, docs);
  LoopConfig c;
  c.steps = r.integer("steps", std::nullopt, Interval::closed(1, 10000000),
                      "number of samples to simulate");
  c.setpoint = parse_pairs(r, "setpoint", std::nullopt,
                           "command [[k, r], ...]: r from step k until the next entry");
  if (c.setpoint.empty()) r.fail("setpoint", "needs at least one [k, r] entry", "[[0, r0], ...]");
  r.finish();
  return c;
}

CaseConfig parse_case(const toml::table& root, std::vector<KeyDoc>* docs) {
  CaseConfig c;
  auto table = [&](const char* key) -> const toml::table* {
    const toml::node* n = root.get(key);
    if (n && !n->is_table())
      throw ConfigError(key, n->source(), "expected a table", "[" + std::string(key) + "] table");
    return n ? n->as_table() : nullptr;
  };
  toml::table rc, rp, rl;
  c.control = parse_controller_config(table("control"), rc, docs);
  c.plant = parse_plant_config(table("plant"), rp, docs, c.control.sample_period);
  c.loop = parse_loop_config(table("loop"), rl, docs);
  c.resolved.insert_or_assign("control", std::move(rc));
  c.resolved.insert_or_assign("plant", std::move(rp));
  c.resolved.insert_or_assign("loop", std::move(rl));
  return c;
}

Plant::Plant(const PlantConfig& c, double u_init) : m_c(c), m_rng(c.seed) {
  const PlantModel& m = c.model;
  if (m.state_space) {
    const Eigen::Index nx = m.A.rows();
    const Eigen::MatrixXd IA = Eigen::MatrixXd::Identity(nx, nx) - m.A;
    m_x = Eigen::VectorXd::Zero(nx);
    if (u_init != 0.0) {
      Eigen::FullPivLU<Eigen::MatrixXd> lu(IA);
      if (!lu.isInvertible())
        throw std::invalid_argument("plant: no equilibrium at u_init (I - A singular)");
      m_x = lu.solve(m.B * u_init);
    }
  } else {
    double sa = 0.0, sb = 0.0;
    for (double a : m.den) sa += a;
    for (double b : m.num) sb += b;
    double yeq = 0.0;
    if (u_init != 0.0) {
      if (sa == 0.0) throw std::invalid_argument("plant: no equilibrium at u_init (pole at z = 1)");
      yeq = sb / sa * u_init;
    }
    m_y.assign(32, yeq);
  }
  m_u.assign(64, u_init);
}

double Plant::model_output(const PlantModel& m) const {
  if (m.state_space) return (m.C * m_x)(0) + m.D(0, 0) * m_u[0];
  double y = 0.0;
  for (std::size_t i = 1; i < m.den.size(); ++i) y -= m.den[i] * m_y[i - 1];
  for (std::size_t i = 0; i < m.num.size(); ++i)
    y += m.num[i] * m_u[static_cast<std::size_t>(m.delay) + i];
  return y;
}

double Plant::measure(double u_k) {
  const std::size_t need = std::max<std::size_t>(m_c.model.num.size(), m_c.changed.num.size()) +
                           static_cast<std::size_t>(std::max(m_c.model.delay, m_c.changed.delay)) +
                           1;
  if (m_u.size() < need) m_u.resize(need, m_u.back());
  const std::size_t needy = std::max(m_c.model.den.size(), m_c.changed.den.size()) + 1;
  if (!m_c.model.state_space && m_y.size() < needy) m_y.resize(needy, m_y.back());
  m_u.insert(m_u.begin(), u_k);
  m_u.pop_back();
  const bool changed = m_c.change_step >= 0 && m_k >= m_c.change_step;
  const double y = model_output(changed ? m_c.changed : m_c.model);
  if (!m_c.model.state_space) {
    m_y.insert(m_y.begin(), y);
    m_y.pop_back();
  }
  double meas = y + m_c.output_offset;
  for (const auto& [k0, dy] : m_c.disturbances)
    if (m_k >= k0) meas += dy;
  if (m_c.noise_std > 0.0) {
    // Box-Muller on the standard-defined mt19937_64 stream (portable, deterministic).
    const double u1 = (static_cast<double>(m_rng() >> 11) + 0.5) * 0x1.0p-53;
    const double u2 = static_cast<double>(m_rng() >> 11) * 0x1.0p-53;
    meas += m_c.noise_std * std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
  }
  return meas;
}

void Plant::advance() {
  if (m_c.model.state_space) m_x = m_c.model.A * m_x + m_c.model.B * m_u[0];
  ++m_k;
}

std::string loop_csv_header(const ControllerConfig& c) {
  const bool adaptive = c.type == ControllerType::pcac || c.type == ControllerType::pcaci;
  const int n = adaptive ? theta_size(c.n_hat, c.p, c.m) : 0;
  std::string s = "k,t,r,y,e,u,lambda";
  for (int i = 1; i <= n; ++i) {
    s += ",theta_";
    s += std::to_string(i);
  }
  s += ",qp_status,qp_iterations,event";
  return s;
}

std::string loop_csv_row(const LoopRow& r) {
  std::ostringstream s;
  s.precision(17);
  s << r.k << "," << r.t << "," << r.r << "," << r.y << "," << r.e << "," << r.u << "," << r.lambda;
  for (Eigen::Index i = 0; i < r.theta.size(); ++i) s << "," << r.theta[i];
  std::string event = r.event;
  for (char& ch : event) {
    if (ch == ',') ch = ';';
    if (ch == '"') ch = '\'';
    if (ch == '\n' || ch == '\r') ch = ' ';
  }
  s << "," << r.qp_status << "," << r.qp_iterations << "," << event;
  return s.str();
}

void run_loop(Plant& plant, Controller& ctl, const LoopConfig& loop, long first_k,
              const std::function<void(const LoopRow&)>& on_row, double& u_now, long stop_after) {
  const ControllerConfig& c = ctl.config();
  const int ell = c.horizon;
  long rows = 0;
  for (long k = first_k; k < loop.steps; ++k) {
    if (stop_after >= 0 && rows >= stop_after) return;
    const double y = plant.measure(u_now);
    Eigen::MatrixXd cmd(1, ell + 1);
    for (int j = 0; j <= ell; ++j) cmd(0, j) = loop.r_at(k + j);
    const Eigen::VectorXd next = ctl.update(Eigen::VectorXd::Constant(1, y), cmd);
    const Diagnostics& d = ctl.diagnostics();
    on_row({k, static_cast<double>(k) * c.sample_period, cmd(0, 0), y, cmd(0, 0) - y, u_now,
            d.lambda, d.theta, d.qp_status, d.qp_iterations, d.note});
    plant.advance();
    u_now = next(0);
    ++rows;
  }
}

}  // namespace control
