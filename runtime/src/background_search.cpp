#include "background_search.hpp"

#include <cstdio>

#include "ndtloc/core/thread_priority.hpp"

namespace ndtloc::runtime {
namespace {


NdtOptions one_thread(NdtOptions o) {
  o.threads = 1;
  return o;
}

}  // namespace

BackgroundSearch::BackgroundSearch(const LocalizerOptions& options)
    : options_(options),
      ndt_(one_thread(options.ndt)),
      grid_(search_grid(options)),
      thread_([this] { loop(); }) {}

BackgroundSearch::~BackgroundSearch() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  wanted_.notify_all();
  thread_.join();
}

void BackgroundSearch::offer(std::uint64_t epoch, double stamp, const Eigen::Isometry3d& predicted,
                             std::span<const Eigen::Vector3f> points, std::shared_ptr<const NdtPyramid> maps) {
  Job job;
  job.epoch = epoch, job.stamp = stamp, job.predicted = predicted, job.maps = std::move(maps);
  hand_over(std::move(job), points);
}

void BackgroundSearch::offer_global(std::uint64_t epoch, double stamp, const Eigen::Isometry3d& predicted,
                                    std::span<const Eigen::Vector3f> points, std::shared_ptr<const NdtPyramid> maps,
                                    std::shared_ptr<const ScoreGrid> grid, const GlobalSearchPrior& prior,
                                    const GlobalSearchOptions& options) {
  Job job;
  job.epoch = epoch, job.stamp = stamp, job.predicted = predicted, job.maps = std::move(maps);
  job.grid = std::move(grid), job.prior = prior, job.options = options;
  job.options.threads = 1;
  hand_over(std::move(job), points);
}

void BackgroundSearch::hand_over(Job job, std::span<const Eigen::Vector3f> points) {
  {
    std::lock_guard lock(mutex_);
    if (waiting_) job.points = std::move(waiting_->points);  // reuse a buffer rather than allocate
    else job.points = std::move(spare_);
    job.points.assign(points.begin(), points.end());
    if (found_ && found_->epoch != job.epoch) found_.reset();
    waiting_ = std::move(job);
  }
  wanted_.notify_one();
}

std::optional<BackgroundSearch::GlobalReport> BackgroundSearch::take_report() {
  std::lock_guard lock(mutex_);
  std::optional<GlobalReport> out = std::move(report_);
  report_.reset();
  return out;
}

std::optional<BackgroundSearch::Found> BackgroundSearch::take(std::uint64_t epoch) {
  std::lock_guard lock(mutex_);
  std::optional<Found> out;
  if (found_ && found_->epoch == epoch) out = std::move(found_);
  found_.reset();
  return out;
}

void BackgroundSearch::cancel() {
  std::lock_guard lock(mutex_);
  if (waiting_) spare_ = std::move(waiting_->points);
  waiting_.reset();
  found_.reset();
  cancelled_ = true;
}

void BackgroundSearch::loop() {
  if (!lower_this_thread_priority())
    std::fprintf(stderr, "ndtloc: the re-localization search runs at normal priority (nice refused)\n");
  std::uint64_t epoch = 0;
  for (;;) {
    Job job;
    {
      std::unique_lock lock(mutex_);
      wanted_.wait(lock, [&] { return stopping_ || waiting_.has_value(); });
      if (stopping_) return;
      job = std::move(*waiting_);
      waiting_.reset();
      cancelled_ = false;
    }
    if (job.epoch != epoch) grid_.reset(), epoch = job.epoch;
    if (job.grid) {
      // A global query: the whole of it for this scan; the next is for a newer one.
      const GlobalSearchResult r = global_search(*job.grid, *job.maps, ndt_, job.points, job.prior, job.options);
      std::lock_guard lock(mutex_);
      report_ = GlobalReport{job.epoch, job.stamp, r.accepted, r.reason, r.time_ms,
                             r.accepted ? r.hypotheses.front().pose : Eigen::Isometry3d::Identity()};
      if (!cancelled_ && r.accepted && (!waiting_ || waiting_->epoch == job.epoch)) {
        found_ = Found{job.epoch, job.stamp, job.predicted, r.hypotheses.front().match, true};
        // Found: the scan waiting meanwhile needs no query of its own.
        waiting_.reset();
      }
      spare_ = std::move(job.points);
      continue;
    }
    // One budget's worth of starts around this scan's prediction, then the newest scan's.
    const ScanMatcher matcher(ndt_, *job.maps);
    const SearchOutcome out =
        grid_.run(matcher, job.points, job.predicted, options_.search_iterations, false,
                  [&](const NdtResult& m) { return search_convinces(matcher, job.points, m, options_); });
    std::lock_guard lock(mutex_);
    if (cancelled_) {
      spare_ = std::move(job.points);
      continue;
    }
    if (out.accepted && (!waiting_ || waiting_->epoch == job.epoch))
      found_ = Found{job.epoch, job.stamp, job.predicted, out.best};
    // Nothing newer handed over: search on around this one until something is, or until the
    // widest ring has been tried (then each new lost scan buys one more budget of it).
    if (!out.accepted && !waiting_ && !grid_.exhausted()) waiting_ = std::move(job);
    else spare_ = std::move(job.points);
  }
}

}  // namespace ndtloc::runtime
