/// Layer extrusion.
///
/// Column i starts at loop point P_i and follows the direction d_i: the normalised sum of the
/// outward normals of the two adjacent edges, smoothed over neighbours and scaled by
/// 1 / cos(phi_i / 2) (phi_i the turning angle, clamped at 2) so that the layer has the nominal
/// thickness normal to both edges. Node k of column i sits at P_i + H_k^i d_i with
///   H_k^i = h_1 (r_i^k - 1) / (r_i - 1),  r_i = min(r, (h_t^i / h_1)^(1 / (N - 1))),
/// h_t^i = outer_ratio x (tangential spacing of the outer edge at column i), found by a few
/// fixed-point passes, then smoothed in log r so that the thickness varies gently. Convex corners
/// with phi > fan_angle get ceil(phi / fan_step) + 1 rays rotating from one edge normal to the
/// other (a fan: triangles at the corner, quads above). Geometric growth with ratio r has
/// spacings h_1 r^k; the distributions along curves use the equivalent linear size ramp
/// h(d) = h_0 + (r - 1) d, which gives the same growth per cell. The column tops (the layer edge)
/// are smoothed by Taubin lambda|mu passes and the columns bend towards them away from the wall
/// (see the comment at `column`).
#include "mesh/boundary_layer.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>

namespace mesh {

namespace {

double cross(const Vec2& a, const Vec2& b) {
  return a.x() * b.y() - a.y() * b.x();
}

Vec2 right_normal(const Vec2& d) {
  return Vec2(d.y(), -d.x()).normalized();
}

Vec2 rotate(const Vec2& v, double a) {
  return {std::cos(a) * v.x() - std::sin(a) * v.y(), std::sin(a) * v.x() + std::cos(a) * v.y()};
}

}  // namespace

std::vector<double> distribute_by_size(const std::vector<double>& s, const std::vector<double>& h,
                                       int min_cells) {
  const std::size_t m = s.size();
  if (m < 2 || h.size() != m) throw std::invalid_argument("distribute_by_size: bad samples");
  std::vector<double> integ(m, 0.0);
  for (std::size_t i = 1; i < m; ++i) {
    integ[i] = integ[i - 1] + 0.5 * (s[i] - s[i - 1]) * (1.0 / h[i] + 1.0 / h[i - 1]);
  }
  const int n = std::max(min_cells, static_cast<int>(std::lround(integ.back())));
  std::vector<double> out(n + 1);
  out[0] = s.front();
  out[n] = s.back();
  std::size_t j = 1;
  for (int k = 1; k < n; ++k) {
    const double target = integ.back() * k / n;
    while (j < m - 1 && integ[j] < target) ++j;
    const double w = (target - integ[j - 1]) / std::max(integ[j] - integ[j - 1], 1e-300);
    out[k] = s[j - 1] + w * (s[j] - s[j - 1]);
  }
  return out;
}

std::vector<double> curve_parameters(const std::function<Vec2(double)>& curve, double t0, double t1,
                                     const std::function<double(const Vec2&)>& size,
                                     int min_cells) {
  const int m = 2000;
  std::vector<double> t(m + 1), s(m + 1, 0.0), h(m + 1);
  Vec2 prev = curve(t0);
  for (int i = 0; i <= m; ++i) {
    t[i] = t0 + (t1 - t0) * i / m;
    const Vec2 q = curve(t[i]);
    if (i > 0) s[i] = s[i - 1] + (q - prev).norm();
    h[i] = size(q);
    prev = q;
  }
  const std::vector<double> pos = distribute_by_size(s, h, min_cells);
  std::vector<double> out(pos.size());
  std::size_t j = 1;
  for (std::size_t k = 0; k < pos.size(); ++k) {
    while (j < static_cast<std::size_t>(m) && s[j] < pos[k]) ++j;
    const double w = (pos[k] - s[j - 1]) / std::max(s[j] - s[j - 1], 1e-300);
    out[k] = t[j - 1] + std::clamp(w, 0.0, 1.0) * (t[j] - t[j - 1]);
  }
  out.front() = t0;
  out.back() = t1;
  return out;
}

std::vector<double> two_sided_distribution(double length, double h0, double h1, double growth,
                                           double hmax) {
  const int m = 2000;
  std::vector<double> s(m + 1), h(m + 1);
  const double g = growth - 1.0;
  for (int i = 0; i <= m; ++i) {
    s[i] = length * i / m;
    h[i] = std::min({hmax, h0 + g * s[i], h1 + g * (length - s[i])});
  }
  std::vector<double> out = distribute_by_size(s, h, 2);
  for (double& v : out) v /= length;
  return out;
}

LayerMesh extrude_layers(const std::vector<Vec2>& loop, const LayerParams& p) {
  const int n = static_cast<int>(loop.size());
  if (n < 3) throw std::invalid_argument("extrude_layers: a loop needs at least 3 points");
  if (p.layers < 1 || !(p.first_height > 0.0) || !(p.growth >= 1.0)) {
    throw std::invalid_argument("extrude_layers: need layers >= 1, first_height > 0, growth >= 1");
  }
  const double deg = std::numbers::pi / 180.0;
  std::vector<Vec2> en(n);  // outward normal of edge i -> i+1
  for (int i = 0; i < n; ++i) {
    const Vec2 d = loop[(i + 1) % n] - loop[i];
    if (d.norm() < 1e-14) {
      std::ostringstream o;
      o << "extrude_layers: repeated loop point " << i << " at (" << loop[i].x() << ", "
        << loop[i].y() << ")";
      throw std::runtime_error(o.str());
    }
    en[i] = right_normal(d);
  }
  // Rays: owner loop point, direction (unit), length factor; fans flagged.
  struct Ray {
    int base;
    Vec2 dir;
    double factor;
    bool fan;
  };
  std::vector<Ray> rays;
  std::vector<int> first_ray(n);
  LayerMesh out;
  for (int i = 0; i < n; ++i) {
    const Vec2& a = en[(i + n - 1) % n];
    const Vec2& b = en[i];
    // A convex corner of a counter-clockwise loop turns left: the normal rotates positively.
    const double phi = std::atan2(cross(a, b), a.dot(b));
    first_ray[i] = static_cast<int>(rays.size());
    if (phi > p.fan_angle_deg * deg) {
      const int k = static_cast<int>(std::ceil(phi / (p.fan_step_deg * deg)));
      for (int j = 0; j <= k; ++j) rays.push_back({i, rotate(a, phi * j / k), 1.0, true});
      ++out.n_fans;
    } else {
      rays.push_back({i, (a + b).normalized(), 1.0, false});
    }
  }
  const int nr = static_cast<int>(rays.size());
  // Smooth the single-ray directions (fans and their neighbours' fan rays stay fixed).
  // Local directions (used at the wall) and spread directions (used at the layer edge): the
  // spread directions are relaxed only where neighbouring rays differ by more than max_turn, so
  // the turn of a corner is shared by several columns and the layer edge spacing stays graded.
  std::vector<Vec2> spread(nr);
  for (int r = 0; r < nr; ++r) spread[r] = rays[r].dir;
  const double max_turn = p.max_turn_deg * deg;
  auto turn = [&](int a, int b) {
    return std::abs(std::atan2(cross(spread[a], spread[b]), spread[a].dot(spread[b])));
  };
  for (int it = 0; it < 4000; ++it) {
    std::vector<char> active(nr, 0);
    bool any = false;
    for (int r = 0; r < nr; ++r) {
      const int s = (r + 1) % nr;
      if (turn(r, s) > max_turn) {
        for (int d = -2; d <= 3; ++d) active[((r + d) % nr + nr) % nr] = 1;
        any = true;
      }
    }
    if (!any) break;
    std::vector<Vec2> nd = spread;
    for (int r = 0; r < nr; ++r) {
      if (!active[r] || rays[r].fan) continue;
      nd[r] = (0.5 * spread[r] + 0.25 * (spread[(r + nr - 1) % nr] + spread[(r + 1) % nr]))
                  .normalized();
    }
    spread = nd;
  }
  for (int it = 0; it < 3; ++it) {  // light smoothing of the local directions
    std::vector<Vec2> nd(nr);
    for (int r = 0; r < nr; ++r) {
      nd[r] = rays[r].dir;
      if (rays[r].fan) continue;
      const Vec2 s =
          0.5 * rays[r].dir + 0.25 * (rays[(r + nr - 1) % nr].dir + rays[(r + 1) % nr].dir);
      nd[r] = s.normalized();
    }
    for (int r = 0; r < nr; ++r) rays[r].dir = nd[r];
  }
  for (auto& r : rays) {
    if (r.fan) continue;
    const double c = std::min(r.dir.dot(en[(r.base + n - 1) % n]), r.dir.dot(en[r.base]));
    r.factor = 1.0 / std::max(c, 0.5);
  }
  std::vector<double> spread_factor(nr);
  for (int r = 0; r < nr; ++r) {
    const int b = rays[r].base;
    const double c = std::min(spread[r].dot(en[(b + n - 1) % n]), spread[r].dot(en[b]));
    spread_factor[r] = 1.0 / std::max(c, 0.5);
  }

  const int N = p.layers;
  std::vector<double> ratio(nr, p.growth);
  auto heights = [&](double r, std::vector<double>& H) {
    H.assign(N + 1, 0.0);
    double h = p.first_height;
    for (int k = 1; k <= N; ++k) {
      H[k] = H[k - 1] + h;
      h *= r;
    }
  };
  // Position of node k (height H_k of H_N) of ray r: the direction and length factor blend from
  // the local ray at the wall to the spread ray at the layer edge with weight (H_k / H_N)^2.
  auto position = [&](int r, const std::vector<double>& H, int k) {
    const double w = H[N] > 0.0 ? H[k] / H[N] : 0.0;
    const Vec2 d = ((1.0 - w) * rays[r].dir + w * spread[r]).normalized();
    const double f = (1.0 - w) * rays[r].factor + w * spread_factor[r];
    return Vec2(loop[rays[r].base] + H[k] * f * d);
  };
  auto thickness = [&](double r) {
    return r > 1.0 + 1e-12 ? p.first_height * (std::pow(r, N) - 1.0) / (r - 1.0)
                           : p.first_height * N;
  };
  auto ratio_for = [&](double t) {  // growth ratio giving thickness t (bisection on r)
    double lo = 1.0, hi = p.growth;
    if (t <= thickness(lo)) return lo;
    if (t >= thickness(hi)) return hi;
    for (int it = 0; it < 60; ++it) {
      const double mid = 0.5 * (lo + hi);
      (thickness(mid) < t ? lo : hi) = mid;
    }
    return 0.5 * (lo + hi);
  };
  // Column tops, then a smoothing of the layer edge (Taubin lambda|mu passes on the tops, so the
  // edge neither shrinks nor notches): the segment lengths of the layer edge vary gradually and
  // it has no kinks, which the triangles beyond need (they cannot split its segments). A column
  // runs from its wall point along the local ray and bends towards its top,
  //   X_k = P + (1 - w) H_k f d + w^2 (Q - P),  w = H_k / H_N,
  // so the wall-normal structure near the wall is unchanged. A move that would make a cell
  // non-convex is not made.
  std::vector<std::vector<double>> Hc(nr);
  std::vector<Vec2> Q(nr);
  auto column = [&](int r, int k, const Vec2& q) {
    const std::vector<double>& h = Hc[r];
    const double w = h[N] > 0.0 ? h[k] / h[N] : 0.0;
    const Vec2& base = loop[rays[r].base];
    return Vec2(base + (1.0 - w) * h[k] * rays[r].factor * rays[r].dir + w * w * (q - base));
  };
  auto convex_between = [&](int r, const Vec2& qr, int s, const Vec2& qs) {
    for (int k = 1; k <= N; ++k) {
      const Vec2 a = k == 1 ? loop[rays[r].base] : column(r, k - 1, qr);
      const Vec2 b = k == 1 ? loop[rays[s].base] : column(s, k - 1, qs);
      const Vec2 c = column(s, k, qs), d = column(r, k, qr);
      std::array<Vec2, 4> v{a, d, c, b};
      const int m = rays[r].base == rays[s].base && k == 1 ? 3 : 4;
      for (int j = 0; j < m; ++j) {
        const Vec2 e0 = v[(j + 1) % m] - v[j], e1 = v[(j + 2) % m] - v[(j + 1) % m];
        if (cross(e0, e1) <= 0.0) return false;
      }
    }
    return true;
  };
  auto place_tops = [&] {
    for (int r = 0; r < nr; ++r) {
      heights(ratio[r], Hc[r]);
      Q[r] = position(r, Hc[r], N);
    }
    for (int it = 0; it < 2 * p.edge_smoothing; ++it) {
      const double lambda = it % 2 == 0 ? 0.5 : -0.53;
      std::vector<Vec2> nq = Q;
      for (int r = 0; r < nr; ++r) {
        const Vec2 mid = 0.5 * (Q[(r + nr - 1) % nr] + Q[(r + 1) % nr]);
        nq[r] = Q[r] + lambda * (mid - Q[r]);
      }
      for (int r = 0; r < nr; ++r) {  // each move checked against the current neighbours
        const int a = (r + nr - 1) % nr, b = (r + 1) % nr;
        if (convex_between(a, Q[a], r, nq[r]) && convex_between(r, nq[r], b, Q[b])) Q[r] = nq[r];
      }
    }
  };
  for (int pass = 0; pass < 6 && N > 1; ++pass) {
    place_tops();
    std::vector<double> lr(nr);
    for (int r = 0; r < nr; ++r) {
      const double sp =
          0.5 * ((Q[r] - Q[(r + nr - 1) % nr]).norm() + (Q[(r + 1) % nr] - Q[r]).norm());
      // The bent column stretches its last cell by |X_N - X_{N-1}| / (H_N - H_{N-1}).
      const double nominal = Hc[r][N] - Hc[r][N - 1];
      const double stretch = (column(r, N, Q[r]) - column(r, N - 1, Q[r])).norm() / nominal;
      const double target = std::max(p.outer_ratio * sp / std::max(stretch, 1e-3), p.first_height);
      lr[r] = std::log(std::clamp(std::pow(target / p.first_height, 1.0 / (N - 1)), 1.0, p.growth));
    }
    for (int it = 0; it < 10; ++it) {  // gentle thickness variation along the loop
      std::vector<double> s(nr);
      for (int r = 0; r < nr; ++r) {
        s[r] = std::min(lr[r], 0.5 * lr[r] + 0.25 * (lr[(r + nr - 1) % nr] + lr[(r + 1) % nr]));
      }
      lr = s;
    }
    // Lipschitz bound on the thickness along the loop, T_r <= T_s + slope |P_r - P_s| (sweeps in
    // both directions), so the layer edge has no notches where the layer thins.
    std::vector<double> t(nr);
    for (int r = 0; r < nr; ++r) t[r] = thickness(std::exp(lr[r]));
    for (int sweep = 0; sweep < 4; ++sweep) {
      for (int k = 1; k < 2 * nr; ++k) {
        const int r = k % nr, q = (k - 1) % nr;
        const double d = (loop[rays[r].base] - loop[rays[q].base]).norm();
        t[r] = std::min(t[r], t[q] + p.thickness_slope * d);
      }
      for (int k = 2 * nr - 2; k >= 0; --k) {
        const int r = k % nr, q = (k + 1) % nr;
        const double d = (loop[rays[r].base] - loop[rays[q].base]).norm();
        t[r] = std::min(t[r], t[q] + p.thickness_slope * d);
      }
    }
    for (int r = 0; r < nr; ++r) ratio[r] = ratio_for(t[r]);
  }

  place_tops();
  // Nodes: loop points, then the columns (node k of ray r at index col[r] + k - 1).
  out.nodes = loop;
  std::vector<int> col(nr);
  for (int r = 0; r < nr; ++r) {
    col[r] = static_cast<int>(out.nodes.size());
    for (int k = 1; k <= N; ++k) out.nodes.push_back(column(r, k, Q[r]));
    out.outer.push_back(col[r] + N - 1);
    out.outer_height.push_back((column(r, N, Q[r]) - column(r, N - 1, Q[r])).norm());
  }
  auto node = [&](int r, int k) { return k == 0 ? rays[r].base : col[r] + k - 1; };
  auto fail = [&](int r, const char* what) {
    const Vec2& q = loop[rays[r].base];
    std::ostringstream o;
    o << "boundary layer: " << what << " cell next to loop point " << rays[r].base << " at ("
      << q.x() << ", " << q.y() << "); reduce the layer count/thickness or refine the surface";
    throw std::runtime_error(o.str());
  };
  for (int r = 0; r < nr; ++r) {
    const int s = (r + 1) % nr;
    for (int k = 1; k <= N; ++k) {
      // Travel along the loop then outward is clockwise: list the cell counter-clockwise.
      const int a = node(r, k - 1), b = node(s, k - 1), c = node(s, k), d = node(r, k);
      std::array<int, 4> cell =
          a == b ? std::array<int, 4>{a, d, c, -1} : std::array<int, 4>{a, d, c, b};
      const int m = cell[3] < 0 ? 3 : 4;
      double area = 0.0;
      for (int j = 0; j < m; ++j) {
        const Vec2& u = out.nodes[cell[j]];
        const Vec2& v = out.nodes[cell[(j + 1) % m]];
        const Vec2& w = out.nodes[cell[(j + 2) % m]];
        area += cross(u, v);
        if (cross(v - u, w - v) <= 0.0) fail(r, m == 3 ? "an inverted" : "a non-convex");
      }
      if (!(0.5 * area > 0.0)) fail(r, "a zero-area");
      out.cells.push_back(cell);
    }
  }
  return out;
}

}  // namespace mesh
