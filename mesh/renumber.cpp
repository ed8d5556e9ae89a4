#include "mesh/renumber.hpp"

#include <algorithm>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <unordered_map>

namespace mesh {

namespace {

/// Cell adjacency in CSR form (neighbours of cell c: adj[ptr[c]..ptr[c+1])).
struct Adjacency {
  std::vector<int> ptr, adj;
  int degree(int c) const { return ptr[c + 1] - ptr[c]; }
};

Adjacency cell_adjacency(const Mesh2D& m) {
  const int nc = m.n_cells();
  Adjacency a;
  a.ptr.assign(nc + 1, 0);
  for (int f = 0; f < m.n_interior_faces; ++f) {
    ++a.ptr[m.faces[f].owner + 1];
    ++a.ptr[m.faces[f].neighbour + 1];
  }
  for (int c = 0; c < nc; ++c) a.ptr[c + 1] += a.ptr[c];
  a.adj.resize(a.ptr[nc]);
  std::vector<int> next(a.ptr.begin(), a.ptr.end() - 1);
  for (int f = 0; f < m.n_interior_faces; ++f) {
    a.adj[next[m.faces[f].owner]++] = m.faces[f].neighbour;
    a.adj[next[m.faces[f].neighbour]++] = m.faces[f].owner;
  }
  return a;
}

/// Breadth-first levels from `start` within its component; returns the cells of the last level
/// and the number of levels. `level` is scratch (size n_cells, -1 where unvisited on entry and on
/// exit).
std::vector<int> last_level(const Adjacency& a, int start, std::vector<int>& level, int& depth) {
  std::vector<int> queue{start}, touched{start};
  level[start] = 0;
  for (std::size_t q = 0; q < queue.size(); ++q) {
    const int c = queue[q];
    for (int s = a.ptr[c]; s < a.ptr[c + 1]; ++s)
      if (level[a.adj[s]] < 0) {
        level[a.adj[s]] = level[c] + 1;
        queue.push_back(a.adj[s]);
        touched.push_back(a.adj[s]);
      }
  }
  depth = level[queue.back()];
  std::vector<int> last;
  for (int c : queue)
    if (level[c] == depth) last.push_back(c);
  for (int c : touched) level[c] = -1;
  return last;
}

/// George & Liu's pseudo-peripheral cell of the component of `start`.
int pseudo_peripheral(const Adjacency& a, int start, std::vector<int>& level) {
  int depth = 0;
  int cell = start;
  std::vector<int> last = last_level(a, cell, level, depth);
  for (int pass = 0; pass < 16; ++pass) {
    // The lowest-degree cell of the last level (ties: lowest index).
    int best = last.front();
    for (int c : last)
      if (a.degree(c) < a.degree(best) || (a.degree(c) == a.degree(best) && c < best)) best = c;
    int d = 0;
    std::vector<int> l = last_level(a, best, level, d);
    if (d <= depth) break;
    depth = d;
    cell = best;
    last = std::move(l);
  }
  return cell;
}

}  // namespace

std::vector<int> reverse_cuthill_mckee(const Mesh2D& m) {
  const int nc = m.n_cells();
  const Adjacency a = cell_adjacency(m);
  std::vector<int> order;
  order.reserve(nc);
  std::vector<char> placed(nc, 0);
  std::vector<int> level(nc, -1), nb;
  for (int seed = 0; seed < nc; ++seed) {
    if (placed[seed]) continue;
    const int start = pseudo_peripheral(a, seed, level);
    std::size_t head = order.size();
    order.push_back(start);
    placed[start] = 1;
    for (; head < order.size(); ++head) {
      const int c = order[head];
      nb.clear();
      for (int s = a.ptr[c]; s < a.ptr[c + 1]; ++s)
        if (!placed[a.adj[s]]) {
          placed[a.adj[s]] = 1;
          nb.push_back(a.adj[s]);
        }
      std::sort(nb.begin(), nb.end(), [&](int x, int y) {
        return a.degree(x) != a.degree(y) ? a.degree(x) < a.degree(y) : x < y;
      });
      order.insert(order.end(), nb.begin(), nb.end());
    }
  }
  std::reverse(order.begin(), order.end());
  return order;
}

Mesh2D renumber_cells(const Mesh2D& m, const std::vector<int>& order) {
  const int nc = m.n_cells();
  if (static_cast<int>(order.size()) != nc)
    throw std::invalid_argument("renumber_cells: the order has " + std::to_string(order.size()) +
                                " entries for " + std::to_string(nc) + " cells");
  std::vector<char> seen(nc, 0);
  for (int c : order) {
    if (c < 0 || c >= nc || seen[c])
      throw std::invalid_argument("renumber_cells: the order is not a permutation of the cells");
    seen[c] = 1;
  }
  MeshInput in;
  in.nodes = m.nodes;
  in.tags = m.tags;
  in.cell_nodes.reserve(m.cell_nodes.size());
  for (int c : order) {
    for (int s = m.cell_offsets[c]; s < m.cell_offsets[c + 1]; ++s)
      in.cell_nodes.push_back(m.cell_nodes[s]);
    in.cell_offsets.push_back(static_cast<int>(in.cell_nodes.size()));
  }
  for (int f = m.n_interior_faces; f < m.n_faces(); ++f)
    in.add_boundary_edge(m.faces[f].n0, m.faces[f].n1, m.faces[f].tag);
  Mesh2D r = Mesh2D::build(std::move(in));

  // Boundary faces within each tag back in the original sequence.
  std::unordered_map<std::uint64_t, int> old_position;
  old_position.reserve(2 * static_cast<std::size_t>(m.n_faces() - m.n_interior_faces));
  for (int f = m.n_interior_faces; f < m.n_faces(); ++f)
    old_position[edge_key(m.faces[f].n0, m.faces[f].n1)] = f;
  std::vector<int> to_new(r.n_faces());
  for (int f = 0; f < r.n_faces(); ++f) to_new[f] = f;
  std::vector<Face> faces = r.faces;
  for (int t = 0; t < r.n_tags(); ++t) {
    std::vector<int> range;
    for (int f = r.faces_begin(t); f < r.faces_end(t); ++f) range.push_back(f);
    std::vector<int> sorted = range;
    std::sort(sorted.begin(), sorted.end(), [&](int x, int y) {
      return old_position.at(edge_key(r.faces[x].n0, r.faces[x].n1)) <
             old_position.at(edge_key(r.faces[y].n0, r.faces[y].n1));
    });
    for (std::size_t k = 0; k < range.size(); ++k) {
      faces[range[k]] = r.faces[sorted[k]];
      to_new[sorted[k]] = range[k];
    }
  }
  r.faces = std::move(faces);
  for (int& f : r.cell_faces) f = to_new[f];
  r.update_geometry();
  return r;
}

long long adjacency_spread(const Mesh2D& m) {
  long long s = 0;
  for (int f = 0; f < m.n_interior_faces; ++f)
    s += std::abs(m.faces[f].owner - m.faces[f].neighbour);
  return s;
}

}  // namespace mesh
