#include "ndtloc/core/fusion/state_estimator.hpp"

#include <algorithm>
#include <cmath>

#include "ndtloc/core/fusion/motion_model.hpp"

namespace ndtloc::fusion {
namespace {

// Earliest stamp on top; equal stamps in arrival order.
bool later(const auto& a, const auto& b) {
  return a.m.stamp != b.m.stamp ? a.m.stamp > b.m.stamp : a.order > b.order;
}

// robot_localization's two_d_mode: z, roll, pitch and their rates and z acceleration measured as 0.
Measurement forced_two_d(Measurement m) {
  for (int i : {kZ, kRoll, kPitch, kVz, kVroll, kVpitch, kAz}) {
    m.z(i) = 0;
    m.R.row(i).setZero();
    m.R.col(i).setZero();
    m.R(i, i) = 1e-6;
    m.mask[i] = true;
  }
  return m;
}

}  // namespace

StateMatrix default_process_noise() {
  StateVector d;
  d << 0.05, 0.05, 0.06, 0.03, 0.03, 0.06, 0.025, 0.025, 0.04, 0.01, 0.01, 0.02, 0.01, 0.01, 0.015;
  return d.asDiagonal();
}

StateEstimator::StateEstimator(EstimatorOptions options, int inputs)
    : options_(std::move(options)), weights_(UkfWeights::from(options_.ukf)), counters_(std::max(inputs, 1)) {
  queue_.reserve(options_.queue_capacity);
  replay_.reserve(options_.history_capacity);
  reset();
}

void StateEstimator::reset() {
  state_ = FilterState{};
  state_.x = options_.initial_state;
  state_.P = options_.initial_covariance;
  initialized_ = false;
  queue_.clear();
  history_.clear();
}

void StateEstimator::set_state(const FilterState& s) {
  state_ = s;
  initialized_ = true;
  history_.clear();
}

void StateEstimator::enqueue(const Measurement& m) {
  InputCounters& c = counters_.at(static_cast<std::size_t>(m.source));
  if (!(m.stamp > 0) || !std::isfinite(m.stamp)) {
    ++c.bad_stamp;
    return;
  }
  if (queue_.size() >= options_.queue_capacity) {
    ++c.overflow;
    return;
  }
  queue_.push_back({m, arrivals_++});
  std::push_heap(queue_.begin(), queue_.end(), [](const Queued& a, const Queued& b) { return later(a, b); });
}

bool StateEstimator::integrate(double now) {
  if (initialized_ && now + 1e-9 < last_clock_) {
    ++time_jumps_;
    if (options_.reset_on_time_jump) reset();
  }
  last_clock_ = std::max(last_clock_, now);
  if (options_.reset_on_time_jump) last_clock_ = now;

  const auto cmp = [](const Queued& a, const Queued& b) { return later(a, b); };
  bool changed = false;
  while (!queue_.empty() && queue_.front().m.stamp <= now) {
    std::pop_heap(queue_.begin(), queue_.end(), cmp);
    // Fuse from the queue's storage, then drop it: no copy of the measurement.
    fuse(queue_.back().m, now);
    queue_.pop_back();
    changed = true;
  }
  // Measurements ahead of the clock beyond the tolerance will never be due in time: refuse them now.
  while (!queue_.empty() && queue_.front().m.stamp > now + options_.future_tolerance_s && now > 0) {
    std::pop_heap(queue_.begin(), queue_.end(), cmp);
    ++counters_.at(static_cast<std::size_t>(queue_.back().m.source)).bad_stamp;
    queue_.pop_back();
  }
  if (initialized_ && now - state_.stamp >= options_.sensor_timeout_s) {
    predict_to(state_, now);
    changed = true;
  }
  return changed;
}

void StateEstimator::predict_to(FilterState& s, double stamp) const {
  const double dt = stamp - s.stamp;
  if (!(dt > 0)) return;
  const StateMatrix q =
      options_.dynamic_process_noise ? velocity_scaled_noise(options_.process_noise, s.x) : options_.process_noise;
  if (options_.type == FilterType::Ukf)
    ukf_predict(s, dt, q, weights_);
  else
    ekf_predict(s, dt, q);
  s.stamp = stamp;
}

FilterState StateEstimator::predicted(double stamp) const {
  FilterState s = state_;
  predict_to(s, stamp);
  return s;
}

void StateEstimator::remember(const Measurement& m) {
  if (!options_.smooth_lagged_data) return;
  if (history_.size() >= options_.history_capacity) history_.pop_front();
  history_.push_back({m, state_});
  while (!history_.empty() && history_.front().after.stamp < state_.stamp - options_.history_length_s)
    history_.pop_front();
}

bool StateEstimator::apply(const Measurement& m, bool count) {
  InputCounters& c = counters_.at(static_cast<std::size_t>(m.source));
  const Measurement& fused = options_.two_d_mode ? forced_two_d(m) : m;
  if (!initialized_) {
    // The first measurement sets what it measures (robot_localization's initialization).
    bool any = false;
    for (int i = 0; i < kStateSize; ++i) {
      if (!fused.mask[i] || !std::isfinite(fused.z(i))) continue;
      any = true;
      state_.x(i) = fused.z(i);
      for (int j = 0; j < kStateSize; ++j)
        if (fused.mask[j] && std::isfinite(fused.z(j)) && std::isfinite(fused.R(i, j))) state_.P(i, j) = fused.R(i, j);
    }
    if (!any) {
      if (count) ++c.invalid;
      return false;
    }
    wrap_angles(state_.x);
    state_.stamp = m.stamp;
    initialized_ = true;
    if (count) ++c.used;
    remember(m);
    return true;
  }
  FilterState next = state_;
  predict_to(next, m.stamp);
  const CorrectResult r =
      options_.type == FilterType::Ukf ? ukf_correct(next, fused, weights_) : ekf_correct(next, fused);
  if (r == CorrectResult::Invalid || r == CorrectResult::Empty) {
    if (count) ++c.invalid;
    return false;
  }
  // A rejected measurement still moves the estimate to its stamp, as robot_localization predicts
  // before it gates.
  state_ = next;
  if (r == CorrectResult::Rejected) {
    if (count) ++c.rejected;
  } else if (count) {
    ++c.used;
  }
  remember(m);
  return r == CorrectResult::Fused;
}

void StateEstimator::fuse(const Measurement& m, double now) {
  InputCounters& c = counters_.at(static_cast<std::size_t>(m.source));
  if (!(m.stamp > 0) || !std::isfinite(m.stamp) || m.stamp > now + options_.future_tolerance_s) {
    ++c.bad_stamp;
    return;
  }
  if (!initialized_ || m.stamp >= state_.stamp) {
    apply(m, true);
    return;
  }
  // Late: rewind to the last state at or before its stamp, fuse it, replay the rest.
  auto it = std::upper_bound(history_.begin(), history_.end(), m.stamp,
                             [](double t, const HistoryEntry& e) { return t < e.after.stamp; });
  if (!options_.smooth_lagged_data || it == history_.begin()) {
    ++c.too_old;
    return;
  }
  ++c.late;
  state_ = std::prev(it)->after;
  replay_.clear();
  for (auto r = it; r != history_.end(); ++r) replay_.push_back(r->m);
  history_.erase(it, history_.end());
  apply(m, true);
  for (const Measurement& r : replay_) apply(r, false);
}

}  // namespace ndtloc::fusion
