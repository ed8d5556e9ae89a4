/// Quality-guarded smoothing (see smooth.hpp). The triangle minimum angle is
/// min_i atan2(|e_prev x e_next|, e_prev . e_next); areas by the shoelace formula.
#include "mesh/smooth.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <unordered_map>
#include <vector>

namespace mesh {

namespace {

double cross(const Vec2& a, const Vec2& b) {
  return a.x() * b.y() - a.y() * b.x();
}

}  // namespace

int smooth_free_nodes(MeshInput& in, int first_free, const SmoothParams& p) {
  const int nn = static_cast<int>(in.nodes.size());
  const int nc = static_cast<int>(in.cell_offsets.size()) - 1;
  if (first_free >= nn || nc <= 0) return 0;
  auto size = [&](int c) { return in.cell_offsets[c + 1] - in.cell_offsets[c]; };
  auto node = [&](int c, int i) { return in.cell_nodes[in.cell_offsets[c] + i]; };
  auto area = [&](int c) {
    const int k = size(c);
    double a = 0.0;
    for (int i = 0; i < k; ++i) a += cross(in.nodes[node(c, i)], in.nodes[node(c, (i + 1) % k)]);
    return 0.5 * a;
  };
  auto min_angle = [&](int c) {
    double m = 180.0;
    for (int i = 0; i < 3; ++i) {
      const Vec2& q = in.nodes[node(c, i)];
      const Vec2 e0 = in.nodes[node(c, (i + 2) % 3)] - q, e1 = in.nodes[node(c, (i + 1) % 3)] - q;
      m = std::min(m, std::atan2(std::abs(cross(e0, e1)), e0.dot(e1)) * 180.0 / std::numbers::pi);
    }
    return m;
  };
  // Neighbour across each edge of each triangle (-1 on the boundary), stars of the free nodes.
  std::unordered_map<std::int64_t, std::array<int, 2>> edges;
  auto key = [](int a, int b) {
    return static_cast<std::int64_t>(std::min(a, b)) << 32 |
           static_cast<std::uint32_t>(std::max(a, b));
  };
  for (int c = 0; c < nc; ++c) {
    for (int i = 0, k = size(c); i < k; ++i) {
      auto [it, fresh] =
          edges.try_emplace(key(node(c, i), node(c, (i + 1) % k)), std::array{c, -1});
      if (!fresh) it->second[1] = c;
    }
  }
  std::vector<std::array<int, 3>> nbr(nc, {-1, -1, -1});
  std::vector<std::vector<int>> star(nn - first_free);
  std::vector<char> free_ok(nn - first_free, 1);
  for (int c = 0; c < nc; ++c) {
    const int k = size(c);
    for (int i = 0; i < k; ++i) {
      const int v = node(c, i);
      if (v >= first_free) {
        star[v - first_free].push_back(c);
        if (k != 3) free_ok[v - first_free] = 0;
      }
      if (k == 3) {
        const auto& e = edges.at(key(v, node(c, (i + 1) % 3)));
        nbr[c][i] = e[0] == c ? e[1] : e[0];
      }
    }
  }
  for (const auto& [k, e] : edges) {  // boundary nodes stay fixed
    if (e[1] >= 0) continue;
    for (int v : {static_cast<int>(k >> 32), static_cast<int>(k & 0xffffffff)}) {
      if (v >= first_free) free_ok[v - first_free] = 0;
    }
  }
  std::vector<double> a(nc);
  for (int c = 0; c < nc; ++c) a[c] = area(c);
  // Local worst value of node v at its current position (areas of its star refreshed).
  auto local = [&](int v) {
    double q = std::numeric_limits<double>::infinity();
    for (int c : star[v - first_free]) {
      a[c] = area(c);
      if (!(a[c] > 0.0)) return -1.0;
    }
    for (int c : star[v - first_free]) {
      q = std::min(q, min_angle(c) / p.min_angle);
      for (int i = 0; i < 3; ++i) {
        const int d = nbr[c][i];
        if (d < 0) continue;
        const double r = a[c] > a[d] ? a[c] / a[d] : a[d] / a[c];
        q = std::min(q, (size(d) == 3 ? p.max_ratio : p.max_jump) / r);
      }
    }
    return q;
  };
  auto ring_centroid = [&](int v) {
    Vec2 s = Vec2::Zero();
    int k = 0;
    for (int c : star[v - first_free]) {
      for (int i = 0; i < 3; ++i) {
        if (node(c, i) != v) s += in.nodes[node(c, i)], ++k;
      }
    }
    return Vec2(s / k);
  };
  auto try_move = [&](int v, const Vec2& to, double& q0, bool strict) {
    const Vec2 from = in.nodes[v];
    in.nodes[v] = to;
    const double q = local(v);
    if ((strict ? q > q0 : q >= q0) && q > 0.0) {
      q0 = q;
      return true;
    }
    in.nodes[v] = from;
    local(v);  // restores the areas
    return false;
  };
  int moves = 0;
  for (int sweep = 0; sweep < p.sweeps; ++sweep) {
    for (int v = first_free; v < nn; ++v) {
      if (!free_ok[v - first_free] || star[v - first_free].empty()) continue;
      double q0 = local(v);
      if (try_move(v, ring_centroid(v), q0, false)) ++moves;
    }
  }
  for (int sweep = 0; sweep < p.search_sweeps; ++sweep) {
    for (int v = first_free; v < nn; ++v) {
      if (!free_ok[v - first_free] || star[v - first_free].empty()) continue;
      double q0 = local(v);
      if (q0 >= 1.0) continue;
      double h = std::numeric_limits<double>::infinity();
      for (int c : star[v - first_free]) {
        for (int i = 0; i < 3; ++i) {
          h = std::min(h, (in.nodes[node(c, i)] - in.nodes[node(c, (i + 1) % 3)]).norm());
        }
      }
      h *= 0.25;
      for (int it = 0; it < 12 && q0 < 1.0; ++it) {
        bool moved = false;
        for (int d = 0; d < 8 && !moved; ++d) {
          const double t = d * std::numbers::pi / 4.0;
          moved = try_move(v, in.nodes[v] + h * Vec2(std::cos(t), std::sin(t)), q0, true);
        }
        if (moved) {
          ++moves;
        } else {
          h *= 0.5;
        }
      }
    }
  }
  return moves;
}

}  // namespace mesh
