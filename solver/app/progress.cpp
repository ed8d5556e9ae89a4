#include "solver/app/progress.hpp"

#include <algorithm>

namespace app {

EtaEstimator::EtaEstimator(int window) : m_window(std::max(window, 1)) {}

void EtaEstimator::add(long step, double wall) {
  m_rec.emplace_back(step, wall);
  while (m_rec.size() > static_cast<std::size_t>(m_window) + 1) m_rec.pop_front();
}

double EtaEstimator::seconds_per_step() const {
  if (m_rec.size() < 2) return 0.0;
  const long steps = m_rec.back().first - m_rec.front().first;
  if (steps <= 0) return 0.0;
  return (m_rec.back().second - m_rec.front().second) / static_cast<double>(steps);
}

double EtaEstimator::eta(long remaining) const {
  if (remaining <= 0) return 0.0;
  return seconds_per_step() * static_cast<double>(remaining);
}

}  // namespace app
