#pragma once
// Shared helpers of the linalg unit tests.
#include <Eigen/Core>
#include <array>
#include <random>
#include <vector>

namespace linalg_test {

/// Edges of an nx x ny structured grid (4-neighbour adjacency of cells).
inline std::vector<std::array<int, 2>> grid_edges(int nx, int ny) {
  std::vector<std::array<int, 2>> e;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const int c = j * nx + i;
      if (i + 1 < nx) e.push_back({c, c + 1});
      if (j + 1 < ny) e.push_back({c, c + nx});
    }
  return e;
}

/// Uniform random entries in [-1, 1), seeded.
inline Eigen::VectorXd random_vector(int n, unsigned seed) {
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::VectorXd v(n);
  for (int i = 0; i < n; ++i) v[i] = u(gen);
  return v;
}

}  // namespace linalg_test
