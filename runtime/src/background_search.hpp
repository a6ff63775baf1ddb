// The re-localization search off the matching path: a thread of its own at low priority (nice 10:
// it runs mostly when the matcher does not), one NDT thread, spread over the lost scans it is handed. The
// matcher meanwhile reports the prediction for each lost scan, and takes a convincing match when
// one comes back (Localizer::relocalize). A scan handed over while a search runs replaces the one
// waiting, so the search always goes on around the newest prediction. A scan may instead be handed
// over for the global search (no pose yet, lost for long, a rough /initialpose): one query per scan,
// its accepted best handed back the same way (Localizer::place).
#pragma once

#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <span>
#include <string>
#include <thread>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "ndtloc/core/global_search.hpp"
#include "ndtloc/core/localizer.hpp"
#include "ndtloc/core/ndt_pyramid.hpp"
#include "ndtloc/core/ndt_registration.hpp"
#include "ndtloc/core/relocalization_search.hpp"

namespace ndtloc::runtime {

class BackgroundSearch {
 public:
  struct Found {
    std::uint64_t epoch = 0;  // the loss it belongs to (as handed over)
    double stamp = 0;         // of the scan it matched
    Eigen::Isometry3d predicted = Eigen::Isometry3d::Identity();  // that scan's prediction
    NdtResult match;
    bool global = false;      // found by the global search
  };
  // What the last global query said, for a person.
  struct GlobalReport {
    std::uint64_t epoch = 0;
    double stamp = 0;
    bool accepted = false;
    std::string reason;
    double time_ms = 0;
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();  // accepted: the best
  };

  explicit BackgroundSearch(const LocalizerOptions& options);
  ~BackgroundSearch();
  BackgroundSearch(const BackgroundSearch&) = delete;
  BackgroundSearch& operator=(const BackgroundSearch&) = delete;

  // A lost scan (its points as matched, in base_link) to search around `predicted`. A new `epoch`
  // (a new loss, map or initial pose) starts the grid afresh and drops what the old one found.
  void offer(std::uint64_t epoch, double stamp, const Eigen::Isometry3d& predicted,
             std::span<const Eigen::Vector3f> points, std::shared_ptr<const NdtPyramid> maps);
  // A scan to search for over the whole `grid` (or the prior's area) instead: replaces the waiting one.
  void offer_global(std::uint64_t epoch, double stamp, const Eigen::Isometry3d& predicted,
                    std::span<const Eigen::Vector3f> points, std::shared_ptr<const NdtPyramid> maps,
                    std::shared_ptr<const ScoreGrid> grid, const GlobalSearchPrior& prior,
                    const GlobalSearchOptions& options);
  // The last global query's report, once.
  std::optional<GlobalReport> take_report();
  // What the search found for `epoch`, once (nothing if it found nothing yet).
  std::optional<Found> take(std::uint64_t epoch);
  // No search wanted any more (tracking again, a new map or pose): the waiting scan and anything
  // found are dropped; a start already begun runs to its end unseen.
  void cancel();

 private:
  struct Job {
    std::uint64_t epoch = 0;
    double stamp = 0;
    Eigen::Isometry3d predicted = Eigen::Isometry3d::Identity();
    std::vector<Eigen::Vector3f> points;
    std::shared_ptr<const NdtPyramid> maps;
    std::shared_ptr<const ScoreGrid> grid;  // set: a global query
    GlobalSearchPrior prior;
    GlobalSearchOptions options;  // of a global query: as the session judges its area
  };
  void hand_over(Job job, std::span<const Eigen::Vector3f> points);
  void loop();

  LocalizerOptions options_;
  NdtRegistration ndt_;
  RelocalizationSearch grid_;
  std::mutex mutex_;
  std::condition_variable wanted_;
  std::optional<Job> waiting_;      // the newest scan handed over, not yet taken up
  std::vector<Eigen::Vector3f> spare_;  // the buffer of the last job, for the next offer
  std::optional<Found> found_;
  std::optional<GlobalReport> report_;
  bool stopping_ = false;
  bool cancelled_ = false;              // cancel() came while a job ran
  std::thread thread_;
};

}  // namespace ndtloc::runtime
