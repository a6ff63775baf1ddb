// The fusion filter as a whole, robot_localization's FilterBase and measurement queue: measurements
// wait in a queue until the filter's clock passes their stamp, are fused in stamp order (predict to
// the stamp, correct), and a measurement older than the estimate is fused at its own stamp by
// rewinding to the history's state before it and replaying what came after (`smooth_lagged_data`,
// `history_length`). No I/O: inputs arrive as Measurements in the filter's frames (inputs.hpp).
//
// Bounded: the queue and the history have fixed capacities, allocated once; nothing grows with
// running time. Every measurement that is not fused is counted by input and reason.
#pragma once

#include <cstdint>
#include <deque>
#include <string>
#include <vector>

#include "ndtloc/core/fusion/kalman_filter.hpp"

namespace ndtloc::fusion {

// robot_localization's default process noise (per second), for configurations that give none.
StateMatrix default_process_noise();

struct EstimatorOptions {
  FilterType type = FilterType::Ekf;
  UkfParameters ukf;
  StateMatrix process_noise = default_process_noise();
  bool dynamic_process_noise = false;  // `dynamic_process_noise_covariance`
  StateMatrix initial_covariance = StateMatrix::Identity() * 1e-9;  // `initial_estimate_covariance`
  StateVector initial_state = StateVector::Zero();  // `initial_state`: what the first measurement does not set
  bool two_d_mode = false;
  double sensor_timeout_s = 1.0 / 30;  // with no measurement for this long, predict to the clock
  bool smooth_lagged_data = false;
  double history_length_s = 0;         // how far back a late measurement can be fused
  // A queued stamp further ahead of the clock than this is refused (counted as a bad stamp); nearer
  // ones wait for the clock. Generous: under sim time /clock may lag the data by its tick (a bag at
  // 40x with /clock at 40 Hz: 1 s).
  double future_tolerance_s = 5.0;
  bool reset_on_time_jump = false;     // the clock going backwards resets (else: refused until it catches up)
  std::size_t queue_capacity = 1024;
  std::size_t history_capacity = 4096;
};

// Per input. `used` counts fused measurements (late ones included), the rest those that were not.
struct InputCounters {
  std::uint64_t used = 0;
  std::uint64_t rejected = 0;    // outside the Mahalanobis gate
  std::uint64_t late = 0;        // older than the estimate: fused by rewinding (counted in `used` too)
  std::uint64_t too_old = 0;     // older than the history (or late with smoothing off): dropped
  std::uint64_t bad_stamp = 0;   // zero, not finite, or in the future
  std::uint64_t invalid = 0;     // NaN/Inf covariance, a covariance that is not positive definite, no finite value
  std::uint64_t overflow = 0;    // the queue was full
  std::uint64_t not_fused() const { return rejected + too_old + bad_stamp + invalid + overflow; }
};

class StateEstimator {
 public:
  StateEstimator(EstimatorOptions options, int inputs);

  // Queues a measurement until integrate() passes its stamp.
  void enqueue(const Measurement& m);
  // Fuses the queued measurements stamped at or before `now` (seconds, the filter's clock), in stamp
  // order; then, if no measurement came for sensor_timeout_s, predicts to `now`. True when the
  // estimate changed.
  bool integrate(double now);

  bool initialized() const { return initialized_; }
  const FilterState& state() const { return state_; }
  // The estimate carried forward to `stamp` (not changing the filter); the estimate itself for an
  // earlier stamp.
  FilterState predicted(double stamp) const;

  // Starts over (no estimate; the queue and history cleared; counters kept).
  void reset();
  // Sets the estimate (robot_localization's set_pose): the history before it is forgotten.
  void set_state(const FilterState& s);

  const std::vector<InputCounters>& counters() const { return counters_; }
  std::uint64_t time_jumps() const { return time_jumps_; }
  const EstimatorOptions& options() const { return options_; }

 private:
  struct Queued {
    Measurement m;
    std::uint64_t order;
  };
  struct HistoryEntry {
    Measurement m;
    FilterState after;
  };
  void fuse(const Measurement& m, double now);
  // Predict to m's stamp and correct; true if fused.
  bool apply(const Measurement& m, bool count);
  void predict_to(FilterState& s, double stamp) const;
  void remember(const Measurement& m);

  EstimatorOptions options_;
  UkfWeights weights_;
  FilterState state_;
  bool initialized_ = false;
  double last_clock_ = 0;
  std::vector<Queued> queue_;  // a heap by (stamp, arrival)
  std::uint64_t arrivals_ = 0;
  std::deque<HistoryEntry> history_;
  std::vector<Measurement> replay_;  // scratch for a rewind
  std::vector<InputCounters> counters_;
  std::uint64_t time_jumps_ = 0;
};

}  // namespace ndtloc::fusion
