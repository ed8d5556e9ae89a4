#pragma once
/// Time-to-finish estimate of a time-accurate run's progress line.
///
/// The mean wall time per step over the whole run so far overstates the remaining time for
/// long after an impulsive start (its first step alone can take as long as a hundred developed
/// ones: 21.8 s against 0.2-0.4 s on the OpenFOAM peer's mesh), so the estimate uses the
/// mean over the last `window` steps: remaining steps x (wall_n - wall_{n-k}) / k, with
/// k = min(window, steps recorded so far). Until a second step is recorded the first one's
/// wall time (measured from the run's start, recorded at step `first` with wall 0) is used.
#include <deque>
#include <utility>

namespace app {

class EtaEstimator {
 public:
  /// window: steps averaged (>= 1; clamped to 1 below).
  explicit EtaEstimator(int window = 50);
  /// Records that step `step` ended at wall time `wall` (seconds since the run's start). Steps
  /// are recorded in increasing order; the first call gives the origin (usually the start step,
  /// wall 0).
  void add(long step, double wall);
  /// Seconds left for `remaining` steps at the recent rate; 0 without two records or when
  /// remaining <= 0.
  double eta(long remaining) const;
  /// Mean wall time per step over the window (0 without two records).
  double seconds_per_step() const;

 private:
  int m_window;
  std::deque<std::pair<long, double>> m_rec;
};

}  // namespace app
