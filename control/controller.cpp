#include "control/controller.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>

#include "control/predictor.hpp"

namespace control {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

Eigen::VectorXd vec1(double v) {
  return Eigen::VectorXd::Constant(1, v);
}
Eigen::MatrixXd mat1(double v) {
  return Eigen::MatrixXd::Constant(1, 1, v);
}

Eigen::VectorXd clip(const Eigen::VectorXd& v, const Eigen::VectorXd& lo,
                     const Eigen::VectorXd& hi) {
  return v.cwiseMax(lo).cwiseMin(hi);
}

struct Hasher {
  std::uint64_t h = 1469598103934665603ull;
  void bytes(const void* p, std::size_t n) {
    const auto* c = static_cast<const unsigned char*>(p);
    for (std::size_t i = 0; i < n; ++i) h = (h ^ c[i]) * 1099511628211ull;
  }
  void num(double v) { bytes(&v, sizeof v); }
  void num(std::int64_t v) { bytes(&v, sizeof v); }
  void mat(const Eigen::MatrixXd& m) {
    num(static_cast<std::int64_t>(m.rows()));
    num(static_cast<std::int64_t>(m.cols()));
    for (Eigen::Index i = 0; i < m.size(); ++i) num(m.data()[i]);
  }
};

void put(std::vector<double>& r, const Eigen::VectorXd& v) {
  r.insert(r.end(), v.data(), v.data() + v.size());
}
void get(const double*& r, Eigen::VectorXd& v) {
  for (Eigen::Index i = 0; i < v.size(); ++i) v[i] = *r++;
}

bool is_active(const ControllerConfig& c, std::int64_t k) {
  return static_cast<double>(k + 1) * c.sample_period >= c.start_time - 1e-9 * c.sample_period;
}

/// Shortest text that reads back as v (error messages).
std::string text(double v) {
  char buf[32];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, res.ptr);
}

/// "[lo, hi]" with the shortest texts (and -inf, inf).
std::string range_text(double lo, double hi) {
  return "[" + text(lo) + ", " + text(hi) + "]";
}

/// Row of c.schedule in force at sample j >= 1 (time j sample_period, with the tolerance of
/// is_active), or -1 for u_init (before start_time or before the first row).
std::ptrdiff_t schedule_row(const ControllerConfig& c, double j) {
  const double t = j * c.sample_period + 1e-9 * c.sample_period;
  if (t < c.start_time) return -1;
  const auto it = std::upper_bound(c.schedule.begin(), c.schedule.end(), t,
                                   [](double v, const ScheduleRow& r) { return v < r.t; });
  return (it - c.schedule.begin()) - 1;
}

const Eigen::VectorXd& schedule_input(const ControllerConfig& c, double j) {
  const std::ptrdiff_t i = schedule_row(c, j);
  return i < 0 ? c.u_init : c.schedule[static_cast<std::size_t>(i)].u;
}

/// Reads control.schedule (type = schedule) into c.schedule; c's limits are already set.
void parse_schedule(Reader& r, ControllerConfig& c) {
  const auto rows = r.rows("schedule", std::nullopt, 2,
                           "type = schedule: [t, u] rows, the input is u from time t on (t "
                           "strictly increasing, u within [u_min, u_max]); u_init before the first "
                           "row");
  if (rows.empty())
    r.fail("schedule", "needs at least one [t, u] row", "[[t0, u0], [t1, u1], ...]");
  const std::string range = range_text(c.u_min(0), c.u_max(0));
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const double t = rows[i][0], u = rows[i][1];
    if (i > 0 && !(t > rows[i - 1][0]))
      r.fail_at("schedule", i,
                "t = " + text(t) + " is not greater than t = " + text(rows[i - 1][0]) + " of row " +
                    std::to_string(i - 1),
                "times strictly increasing");
    if (u < c.u_min(0) || u > c.u_max(0))
      r.fail_at("schedule", i, "u = " + text(u) + " is outside [u_min, u_max]", range);
    c.schedule.push_back({t, vec1(u)});
  }
  // Move limits: the input changes only at the samples next to a row time or start_time, so
  // checking those samples (and their neighbours, against rounding) checks every sample.
  if ((c.du_min.array() == -kInf).all() && (c.du_max.array() == kInf).all()) return;
  std::vector<double> js{1.0, std::ceil(c.start_time / c.sample_period)};
  for (const auto& row : c.schedule) js.push_back(std::ceil(row.t / c.sample_period));
  const std::size_t n = js.size();
  for (std::size_t i = 0; i < n; ++i) js.push_back(js[i] - 1.0), js.push_back(js[i] + 1.0);
  std::sort(js.begin(), js.end());
  js.erase(std::unique(js.begin(), js.end()), js.end());
  Eigen::VectorXd prev = c.u_init;
  for (double j : js) {
    if (j < 1.0) continue;
    const Eigen::VectorXd& u = schedule_input(c, j);
    const Eigen::VectorXd du = u - prev;
    if ((du.array() < c.du_min.array()).any() || (du.array() > c.du_max.array()).any())
      r.fail_at("schedule", static_cast<std::size_t>(schedule_row(c, j)),
                "the input steps from " + text(prev(0)) + " to " + text(u(0)) +
                    " at t = " + text(j * c.sample_period) + ", a change of " + text(du(0)) +
                    " outside [du_min, du_max]",
                range_text(c.du_min(0), c.du_max(0)));
    prev = u;
  }
}

}  // namespace

ControllerConfig parse_controller_config(const toml::table* table, toml::table& resolved,
                                         std::vector<KeyDoc>* docs, const std::string& path) {
  Reader r(table, path, &resolved, docs);
  ControllerConfig c;
  const std::string type =
      r.choice("type", {"pcac", "pcaci", "pi", "schedule"}, "pcac",
               "controller: PCAC, PCAC with increment optimisation, PI, or an open-loop input "
               "schedule (plant step tests)");
  c.type = type == "pcac"    ? ControllerType::pcac
           : type == "pcaci" ? ControllerType::pcaci
           : type == "pi"    ? ControllerType::pi
                             : ControllerType::schedule;
  c.sample_period = r.number("sample_period", 1.0, Interval::positive(),
                             "time between controller samples (time units)");
  c.start_time = r.number("start_time", 0.0, Interval::non_negative(),
                          "first sample time whose input the controller sets; before it u = u_init "
                          "(identification runs)");
  const double u_init =
      r.number("u_init", 0.0, Interval::any(), "input before start_time and history before k = 0");
  const double u_min = r.number("u_min", -kInf, Interval::any_or_inf(), "lower input limit");
  const double u_max = r.number("u_max", kInf, Interval::any_or_inf(), "upper input limit");
  const double du_min =
      r.number("du_min", -kInf, Interval::any_or_inf(), "lower limit on u_{k+1} - u_k (<= 0)");
  const double du_max =
      r.number("du_max", kInf, Interval::any_or_inf(), "upper limit on u_{k+1} - u_k (>= 0)");
  const double y_min = r.number("y_min", -kInf, Interval::any_or_inf(),
                                "soft lower output constraint (slack weighted by s)");
  const double y_max = r.number("y_max", kInf, Interval::any_or_inf(),
                                "soft upper output constraint (slack weighted by s)");
  if (!(u_min < u_max)) r.fail("u_max", "must be greater than u_min", "> u_min");
  if (u_init < u_min || u_init > u_max)
    r.fail("u_init", "must lie within [u_min, u_max]", "[u_min, u_max]");
  if (du_min > 0 || du_min == kInf)
    r.fail("du_min", "must be <= 0 so that holding the input is allowed", "<= 0 or -inf");
  if (du_max < 0 || du_max == -kInf)
    r.fail("du_max", "must be >= 0 so that holding the input is allowed", ">= 0 or inf");
  if (!(y_min < y_max)) r.fail("y_max", "must be greater than y_min", "> y_min");
  c.u_init = vec1(u_init), c.u_min = vec1(u_min), c.u_max = vec1(u_max);
  c.du_min = vec1(du_min), c.du_max = vec1(du_max), c.y_min = vec1(y_min), c.y_max = vec1(y_max);
  if (c.type == ControllerType::schedule)
    parse_schedule(r, c);
  else
    r.reject({"schedule"}, "type = " + type);

  c.n_hat = static_cast<int>(
      r.integer("n_hat", 2, Interval::closed(1, 20), "model order of the identified ARX model"));
  c.horizon = static_cast<int>(
      r.integer("horizon", 20, Interval::closed(1, 500), "prediction horizon l (samples)"));
  c.q_bar =
      mat1(r.number("q_bar", 1.0, Interval::non_negative(), "output error weight on steps 1..l-1"));
  c.p_bar = mat1(
      r.number("p_bar", 1.0, Interval::non_negative(), "terminal output error weight on step l"));
  c.r = mat1(
      r.number("r", 1.0, Interval::positive(),
               "move-size weight R (PCAC: on u differences; PCACi: on increment differences)"));
  c.s = r.number("s", 1e4, Interval::positive(), "slack weight S of the soft output constraints");
  c.preview =
      r.boolean("preview", false, "future commands known over the horizon (else r_k is held)");
  c.y_offset_first_sample =
      r.choice("y_offset", {"first_sample", "none"}, "first_sample",
               "work on y - y_0 and r - y_0 (first_sample) or on y itself") == "first_sample";
  c.qp_max_iterations = static_cast<int>(
      r.integer("qp_max_iterations", 0, Interval::closed(0, 100000),
                "active-set changes allowed per QP; 0 = 3 (variables + constraints) + 10"));

  RlsOptions& o = c.rls;
  o.n = c.n_hat, o.p = c.p, o.m = c.m;
  o.p0 = r.number("p0", 1000.0, Interval::positive(), "initial RLS covariance P_0 = p0 I");
  const auto N = static_cast<std::size_t>(theta_size(c.n_hat, c.p, c.m));
  const auto th = r.numbers(
      "theta0", std::vector<double>{0.01, 0.01}, Interval::any(),
      "initial theta: [F value, G value] for every entry, or the full vector F_1..F_n, G_0..G_n; "
      "G must carry the sign of the plant gain",
      {2, N});
  o.theta0.resize(static_cast<Eigen::Index>(N));
  const std::size_t nF = static_cast<std::size_t>(c.n_hat * c.p * c.p);
  for (std::size_t i = 0; i < N; ++i)
    o.theta0[static_cast<Eigen::Index>(i)] = th.size() == N ? th[i] : (i < nF ? th[0] : th[1]);
  const std::string fg = r.choice(
      "forgetting", {"none", "constant", "vrf"}, "vrf",
      "RLS forgetting: none, constant rate (lambda) or variable rate (eta, tau_n, tau_d, g0)");
  o.forgetting = fg == "none"       ? Forgetting::none
                 : fg == "constant" ? Forgetting::constant
                                    : Forgetting::vrf;
  o.lambda = r.number("lambda", 0.99, Interval::left_open(0.0, 1.0),
                      "constant forgetting factor (forgetting = constant)");
  o.eta = r.number("eta", 0.1, Interval::non_negative(), "VRF gain eta (forgetting = vrf)");
  o.tau_n = static_cast<int>(
      r.integer("tau_n", 5, Interval::closed(1, 10000), "VRF short window (samples)"));
  o.tau_d = static_cast<int>(
      r.integer("tau_d", 25, Interval::closed(2, 100000), "VRF long window (samples), > tau_n"));
  if (o.tau_d <= o.tau_n) r.fail("tau_d", "must be greater than tau_n", "> tau_n");
  o.g0 = r.number("g0", 0.0, Interval::non_negative(), "VRF dead zone: lambda = 1 while g <= g0");
  o.p_max = r.number("p_max", 1e8, Interval::positive(),
                     "forgetting is suspended while trace(P)/N exceeds this (wind-up guard)");
  c.kp = r.number("kp", 0.0, Interval::any(),
                  "PI proportional gain per sample (sign of the plant gain)");
  c.ki =
      r.number("ki", 0.0, Interval::any(), "PI integral gain per sample (sign of the plant gain)");
  if (c.type == ControllerType::pi && c.kp == 0.0 && c.ki == 0.0)
    r.fail("ki", "type = pi needs a non-zero kp or ki", "non-zero number");
  r.finish();
  return c;
}

std::uint64_t config_hash(const ControllerConfig& c) {
  Hasher h;
  h.num(static_cast<std::int64_t>(c.type));
  h.num(c.sample_period), h.num(c.start_time);
  h.num(static_cast<std::int64_t>(c.p)), h.num(static_cast<std::int64_t>(c.m));
  for (const auto* v : {&c.u_init, &c.u_min, &c.u_max, &c.du_min, &c.du_max, &c.y_min, &c.y_max})
    h.mat(*v);
  h.num(static_cast<std::int64_t>(c.n_hat)), h.num(static_cast<std::int64_t>(c.horizon));
  h.mat(c.q_bar), h.mat(c.p_bar), h.mat(c.r), h.num(c.s);
  h.num(static_cast<std::int64_t>(c.preview)),
      h.num(static_cast<std::int64_t>(c.y_offset_first_sample));
  h.num(static_cast<std::int64_t>(c.qp_max_iterations));
  const RlsOptions& o = c.rls;
  h.num(o.p0), h.mat(o.theta0), h.num(static_cast<std::int64_t>(o.forgetting));
  h.num(o.lambda), h.num(o.eta), h.num(static_cast<std::int64_t>(o.tau_n));
  h.num(static_cast<std::int64_t>(o.tau_d)), h.num(o.g0), h.num(o.p_max);
  h.num(c.kp), h.num(c.ki);
  if (!c.schedule.empty()) {  // (the fingerprints of the other types stay as they were)
    h.num(static_cast<std::int64_t>(c.schedule.size()));
    for (const auto& row : c.schedule) h.num(row.t), h.mat(row.u);
  }
  return h.h;
}

namespace {

/// PCAC and PCACi (incremental = true).
class Pcac final : public Controller {
 public:
  Pcac(const ControllerConfig& c, bool incremental)
      : m_c(c), m_inc(incremental), m_hash(config_hash(c)), m_rls(c.rls) {
    m_u.assign(static_cast<std::size_t>(c.n_hat + 1), c.u_init);
    m_y.assign(static_cast<std::size_t>(c.n_hat), Eigen::VectorXd::Zero(c.p));
    m_y0 = Eigen::VectorXd::Zero(c.p);
    m_diag.theta = m_rls.theta();
  }

  Eigen::VectorXd update(const Eigen::VectorXd& y, const Eigen::MatrixXd& cmd) override {
    const int n = m_c.n_hat, p = m_c.p, m = m_c.m, ell = m_c.horizon;
    if (m_k == 0) {
      if (m_c.y_offset_first_sample) m_y0 = y;
      for (auto& v : m_y) v = y - m_y0;
    }
    const Eigen::VectorXd yt = y - m_y0;
    m_diag.note.clear();
    // 1. identification
    if (yt.allFinite()) {
      const Eigen::MatrixXd phi = Rls::regressor(m_y, m_u, n, p, m);
      m_rls.update(yt, phi);
      if (m_rls.last_update_skipped())
        m_diag.note = "RLS update skipped (ill-conditioned or non-finite); estimate kept";
    }
    m_y.insert(m_y.begin(), yt.allFinite() ? yt : m_y.front());
    m_y.pop_back();
    m_diag.theta = m_rls.theta();
    m_diag.lambda = m_rls.lambda();
    const Eigen::VectorXd uk = clip(m_u[0], m_c.u_min, m_c.u_max);
    Eigen::VectorXd next = m_c.u_init;
    if (!is_active(m_c, m_k)) {
      m_diag.qp_status = "inactive";
      m_diag.qp_iterations = 0;
    } else if (!yt.allFinite()) {
      next = uk;
      m_diag.qp_status = "held";
      m_diag.note +=
          std::string(m_diag.note.empty() ? "" : "; ") + "non-finite measurement; input held";
    } else {
      next = solve(uk, cmd);
    }
    next = clip(next, m_c.u_min, m_c.u_max);
    if (!next.allFinite()) next = uk;
    m_u.insert(m_u.begin(), next);
    m_u.pop_back();
    ++m_k;
    (void)ell;
    return next;
  }

  const Diagnostics& diagnostics() const override { return m_diag; }
  const ControllerConfig& config() const override { return m_c; }

  ControllerState save() const override {
    ControllerState s;
    s.config_hash = m_hash;
    s.ints.push_back(m_k);
    put(s.reals, m_y0);
    for (const auto& v : m_y) put(s.reals, v);
    for (const auto& v : m_u) put(s.reals, v);
    m_rls.save(s.reals, s.ints);
    return s;
  }

  void restore(const ControllerState& s) override {
    if (s.config_hash != m_hash)
      throw std::invalid_argument(
          "controller state was saved with a different [control] configuration");
    const double* r = s.reals.data();
    const std::int64_t* i = s.ints.data();
    m_k = *i++;
    get(r, m_y0);
    for (auto& v : m_y) get(r, v);
    for (auto& v : m_u) get(r, v);
    m_rls.restore(r, i);
    if (r != s.reals.data() + s.reals.size() || i != s.ints.data() + s.ints.size())
      throw std::invalid_argument("controller state has the wrong size");
    m_diag.theta = m_rls.theta();
    m_diag.lambda = m_rls.lambda();
  }

 private:
  Eigen::VectorXd solve(const Eigen::VectorXd& uk, const Eigen::MatrixXd& cmd) {
    const int n = m_c.n_hat, p = m_c.p, m = m_c.m, ell = m_c.horizon;
    const Eigen::Index nu = ell * m, ny = ell * p;
    const ArxModel mdl = ArxModel::from_theta(m_rls.theta(), n, p, m);
    Eigen::VectorXd ypast(n * p), upast(n * m);
    for (int i = 0; i < n; ++i) {
      ypast.segment(i * p, p) = m_y[static_cast<std::size_t>(n - 1 - i)];
      upast.segment(i * m, m) = m_u[static_cast<std::size_t>(n - 1 - i)];
    }
    upast.tail(m) = uk;
    const Prediction pr = predict(mdl, ypast, upast, ell);
    // Reference over the horizon.
    Eigen::VectorXd ref(ny);
    for (int i = 1; i <= ell; ++i) {
      const Eigen::Index col = m_c.preview ? std::min<Eigen::Index>(i, cmd.cols() - 1) : 0;
      ref.segment((i - 1) * p, p) = cmd.col(col) - m_y0;
    }
    // Decision variable x: U (PCAC) or V (PCACi); Y = Gx + Tx x.
    Eigen::MatrixXd Tx = pr.T;
    Eigen::VectorXd Gx = pr.Gamma;
    Eigen::MatrixXd Lb = Eigen::MatrixXd::Zero(nu, nu);
    for (int i = 0; i < ell; ++i)
      for (int j = 0; j <= i; ++j) Lb.block(i * m, j * m, m, m).setIdentity();
    Eigen::VectorXd prev = Eigen::VectorXd::Zero(nu);
    const Eigen::VectorXd ones_uk = uk.replicate(ell, 1);
    if (m_inc) {
      Tx = pr.T * Lb;
      Gx = pr.Gamma + pr.T * ones_uk;
      prev.head(m) = uk - clip(m_u[1], m_c.u_min, m_c.u_max);
    } else {
      prev.head(m) = uk;
    }
    Eigen::MatrixXd Q = Eigen::MatrixXd::Zero(ny, ny);
    for (int i = 0; i < ell; ++i)
      Q.block(i * p, i * p, p, p) = (i + 1 < ell) ? m_c.q_bar : m_c.p_bar;
    Eigen::MatrixXd D1 = Eigen::MatrixXd::Identity(nu, nu);
    Eigen::MatrixXd Rb = Eigen::MatrixXd::Zero(nu, nu);
    for (int i = 0; i < ell; ++i) {
      Rb.block(i * m, i * m, m, m) = m_c.r;
      if (i > 0) D1.block(i * m, (i - 1) * m, m, m) = -Eigen::MatrixXd::Identity(m, m);
    }
    const bool soft = (m_c.y_min.array() > -kInf).any() || (m_c.y_max.array() < kInf).any();
    const Eigen::Index ne = soft ? ny : 0, nw = nu + ne;
    QpProblem qp;
    qp.H = Eigen::MatrixXd::Zero(nw, nw);
    qp.f = Eigen::VectorXd::Zero(nw);
    const Eigen::MatrixXd QT = Q * Tx;
    qp.H.topLeftCorner(nu, nu) = 2.0 * (Tx.transpose() * QT + D1.transpose() * Rb * D1);
    qp.H.topLeftCorner(nu, nu) =
        0.5 * (qp.H.topLeftCorner(nu, nu) + qp.H.topLeftCorner(nu, nu).transpose()).eval();
    qp.f.head(nu) = 2.0 * (QT.transpose() * (Gx - ref) - D1.transpose() * (Rb * prev));
    if (soft) qp.H.bottomRightCorner(ne, ne) = 2.0 * m_c.s * Eigen::MatrixXd::Identity(ne, ne);
    qp.lb = Eigen::VectorXd::Constant(nw, -kInf);
    qp.ub = Eigen::VectorXd::Constant(nw, kInf);
    const Eigen::VectorXd umin = m_c.u_min.replicate(ell, 1), umax = m_c.u_max.replicate(ell, 1);
    const Eigen::VectorXd dmin = m_c.du_min.replicate(ell, 1), dmax = m_c.du_max.replicate(ell, 1);
    const Eigen::Index nrow = nu + (soft ? 2 * ny : 0);
    qp.A = Eigen::MatrixXd::Zero(nrow, nw);
    qp.a_lo = Eigen::VectorXd::Constant(nrow, -kInf);
    qp.a_hi = Eigen::VectorXd::Constant(nrow, kInf);
    if (m_inc) {
      qp.lb.head(nu) = dmin, qp.ub.head(nu) = dmax;
      qp.A.topLeftCorner(nu, nu) = Lb;
      qp.a_lo.head(nu) = umin - ones_uk, qp.a_hi.head(nu) = umax - ones_uk;
    } else {
      qp.lb.head(nu) = umin, qp.ub.head(nu) = umax;
      qp.A.topLeftCorner(nu, nu) = D1;
      qp.a_lo.head(nu) = dmin + prev, qp.a_hi.head(nu) = dmax + prev;
    }
    if (soft) {
      qp.lb.tail(ne).setZero();
      const Eigen::VectorXd ymax = (m_c.y_max - m_y0).replicate(ell, 1);
      const Eigen::VectorXd ymin = (m_c.y_min - m_y0).replicate(ell, 1);
      qp.A.block(nu, 0, ny, nu) = Tx;
      qp.A.block(nu, nu, ny, ny) = -Eigen::MatrixXd::Identity(ny, ny);
      qp.a_hi.segment(nu, ny) = ymax - Gx;
      qp.A.block(nu + ny, 0, ny, nu) = Tx;
      qp.A.block(nu + ny, nu, ny, ny) = Eigen::MatrixXd::Identity(ny, ny);
      qp.a_lo.segment(nu + ny, ny) = ymin - Gx;
    }
    QpOptions opt;
    opt.max_iterations = m_c.qp_max_iterations;
    const QpResult res = solve_qp(qp, opt);
    m_diag.qp_status = to_string(res.status);
    m_diag.qp_iterations = res.iterations;
    if (res.status != QpStatus::optimal || !res.x.allFinite()) {
      m_diag.note += std::string(m_diag.note.empty() ? "" : "; ") + "QP " +
                     std::string(to_string(res.status)) + ": " + res.message + "; input held";
      m_diag.predicted_y.resize(0);
      m_diag.planned_u.resize(0);
      return uk;
    }
    const Eigen::VectorXd x = res.x.head(nu);
    const Eigen::VectorXd U = m_inc ? Eigen::VectorXd(ones_uk + Lb * x) : x;
    m_diag.planned_u = U;
    m_diag.predicted_y = Gx + Tx * x + m_y0.replicate(ell, 1);
    return U.head(m);
  }

  ControllerConfig m_c;
  bool m_inc;
  std::uint64_t m_hash;
  Rls m_rls;
  std::int64_t m_k = 0;
  Eigen::VectorXd m_y0;
  std::vector<Eigen::VectorXd> m_y;  // y_{k-1} .. y_{k-n} (offset removed), newest first
  std::vector<Eigen::VectorXd> m_u;  // u_k .. u_{k-n}, newest first
  Diagnostics m_diag;
};

class Pi final : public Controller {
 public:
  explicit Pi(const ControllerConfig& c) : m_c(c), m_hash(config_hash(c)) {
    m_u = c.u_init;
    m_e = Eigen::VectorXd::Zero(c.p);
    m_diag.qp_status = "pi";
  }
  Eigen::VectorXd update(const Eigen::VectorXd& y, const Eigen::MatrixXd& cmd) override {
    const Eigen::VectorXd e = cmd.col(0) - y;
    Eigen::VectorXd next = m_c.u_init;
    m_diag.note.clear();
    if (is_active(m_c, m_k)) {
      if (!e.allFinite()) {
        next = m_u;
        m_diag.note = "non-finite measurement; input held";
      } else {
        const Eigen::VectorXd ep = m_was_active ? m_e : Eigen::VectorXd::Zero(e.size());
        const Eigen::VectorXd du = clip(m_c.kp * (e - ep) + m_c.ki * e, m_c.du_min, m_c.du_max);
        next = m_u + du;
      }
      m_was_active = 1;
    }
    next = clip(next, m_c.u_min, m_c.u_max);
    if (!next.allFinite()) next = clip(m_u, m_c.u_min, m_c.u_max);
    if (e.allFinite()) m_e = e;
    m_u = next;
    ++m_k;
    return next;
  }
  const Diagnostics& diagnostics() const override { return m_diag; }
  const ControllerConfig& config() const override { return m_c; }
  ControllerState save() const override {
    ControllerState s;
    s.config_hash = m_hash;
    s.ints = {m_k, m_was_active};
    put(s.reals, m_u);
    put(s.reals, m_e);
    return s;
  }
  void restore(const ControllerState& s) override {
    if (s.config_hash != m_hash)
      throw std::invalid_argument(
          "controller state was saved with a different [control] configuration");
    if (s.ints.size() != 2 || s.reals.size() != static_cast<std::size_t>(m_u.size() + m_e.size()))
      throw std::invalid_argument("controller state has the wrong size");
    m_k = s.ints[0], m_was_active = s.ints[1];
    const double* r = s.reals.data();
    get(r, m_u);
    get(r, m_e);
  }

 private:
  ControllerConfig m_c;
  std::uint64_t m_hash;
  std::int64_t m_k = 0, m_was_active = 0;
  Eigen::VectorXd m_u, m_e;
  Diagnostics m_diag;
};

/// Open-loop schedule: u_{k+1} = u(t_{k+1}); the measurement and the commands are ignored.
class Schedule final : public Controller {
 public:
  explicit Schedule(const ControllerConfig& c) : m_c(c), m_hash(config_hash(c)) {
    if (c.schedule.empty()) throw std::invalid_argument("type = schedule needs schedule rows");
    for (std::size_t i = 0; i < c.schedule.size(); ++i) {
      const ScheduleRow& row = c.schedule[i];
      if (!std::isfinite(row.t) || (i > 0 && !(row.t > c.schedule[i - 1].t)) ||
          row.u.size() != c.m || !row.u.allFinite() || (row.u.array() < c.u_min.array()).any() ||
          (row.u.array() > c.u_max.array()).any())
        throw std::invalid_argument("schedule row " + std::to_string(i) +
                                    ": t must be finite and increasing, u (m entries) within "
                                    "[u_min, u_max]");
    }
    m_diag.qp_status = "schedule";
  }
  Eigen::VectorXd update(const Eigen::VectorXd& /*y*/, const Eigen::MatrixXd& /*cmd*/) override {
    ++m_k;
    return schedule_input(m_c, static_cast<double>(m_k));
  }
  const Diagnostics& diagnostics() const override { return m_diag; }
  const ControllerConfig& config() const override { return m_c; }
  ControllerState save() const override {
    ControllerState s;
    s.config_hash = m_hash;
    s.ints = {m_k};
    return s;
  }
  void restore(const ControllerState& s) override {
    if (s.config_hash != m_hash)
      throw std::invalid_argument(
          "controller state was saved with a different [control] configuration");
    if (s.ints.size() != 1 || !s.reals.empty() || s.ints[0] < 0)
      throw std::invalid_argument("controller state has the wrong size");
    m_k = s.ints[0];
  }

 private:
  ControllerConfig m_c;
  std::uint64_t m_hash;
  std::int64_t m_k = 0;  // samples done: the next update is sample m_k
  Diagnostics m_diag;
};

}  // namespace

std::unique_ptr<Controller> make_controller(const ControllerConfig& c) {
  switch (c.type) {
    case ControllerType::pcac:
      return std::make_unique<Pcac>(c, false);
    case ControllerType::pcaci:
      return std::make_unique<Pcac>(c, true);
    case ControllerType::pi:
      return std::make_unique<Pi>(c);
    case ControllerType::schedule:
      return std::make_unique<Schedule>(c);
  }
  throw std::invalid_argument("unknown controller type");
}

}  // namespace control
