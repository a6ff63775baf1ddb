#include "ndtloc/core/global_search.hpp"
#include "ndtloc/core/scan_matcher.hpp"

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <tuple>

#include "ndtloc/core/relocalization_search.hpp"
#include "ndtloc/core/trajectory.hpp"

namespace ndtloc {
namespace {

using Clock = std::chrono::steady_clock;
constexpr double kPi = 3.14159265358979323846;
constexpr std::size_t kBatch = 16;  // roots opened side by side against one frozen bound

double ms_since(Clock::time_point t) { return std::chrono::duration<double, std::milli>(Clock::now() - t).count(); }

// A node of the search: a yaw and a window of 2^level x 2^level translations from (tx, ty), in cells.
struct Node {
  std::uint32_t score = 0;  // the bound (a leaf's: its score), in field units summed over the points
  int level = 0, yaw = 0;
  int tx = 0, ty = 0;
};

// Deterministic order: higher score first, then the lower index.
bool before(const Node& a, const Node& b) {
  return std::tie(b.score, a.yaw, a.ty, a.tx) < std::tie(a.score, b.yaw, b.ty, b.tx);
}

// The best distinct leaves so far (best first): a leaf close to one held replaces it if better.
class Candidates {
 public:
  Candidates(std::size_t capacity, std::uint32_t floor, double ratio, double distinct_cells, int distinct_yaws, int yaws,
             bool circle)
      : capacity_(capacity), floor_(floor), ratio_(ratio), distinct2_(distinct_cells * distinct_cells),
        distinct_yaws_(distinct_yaws), yaws_(yaws), circle_(circle) {}

  // A node bounded by less than this can give nothing that would be kept: the floor, a share of the
  // best held, and once full the worst held.
  std::uint32_t threshold() const {
    if (list_.empty()) return floor_;
    const auto share = static_cast<std::uint32_t>(std::ceil(ratio_ * list_.front().score));
    return std::max({floor_, share, list_.size() < capacity_ ? 0u : list_.back().score + 1});
  }

  bool offer(const Node& leaf) {
    if (leaf.score < threshold()) return false;
    for (Node& held : list_)
      if (same(held, leaf)) {
        if (!before(leaf, held)) return false;
        held = leaf;
        std::sort(list_.begin(), list_.end(), before);
        trim();
        return true;
      }
    list_.insert(std::upper_bound(list_.begin(), list_.end(), leaf, before), leaf);
    if (list_.size() > capacity_) list_.pop_back();
    trim();
    return std::find_if(list_.begin(), list_.end(), [&](const Node& n) { return !before(n, leaf) && !before(leaf, n); }) !=
           list_.end();
  }
  const std::vector<Node>& list() const { return list_; }

 private:
  // A new best raises the share: those now below it go.
  void trim() {
    const auto share = static_cast<std::uint32_t>(std::ceil(ratio_ * list_.front().score));
    while (list_.back().score < share) list_.pop_back();
  }
  bool same(const Node& a, const Node& b) const {
    const double dx = a.tx - b.tx, dy = a.ty - b.ty;
    int dyaw = std::abs(a.yaw - b.yaw);
    if (circle_) dyaw = std::min(dyaw, yaws_ - dyaw);
    return dx * dx + dy * dy <= distinct2_ && dyaw <= distinct_yaws_;
  }
  std::size_t capacity_;
  std::uint32_t floor_;
  double ratio_;
  double distinct2_;
  int distinct_yaws_, yaws_;
  bool circle_;
  std::vector<Node> list_;
};

// The branch and bound over one scan's offsets.
struct Search {
  const ScoreGrid& grid;
  std::vector<std::vector<Eigen::Vector2i>> offsets;  // per yaw: each point's cell offset from the translation
  int tx_lo = 0, tx_hi = -1, ty_lo = 0, ty_hi = -1;   // translations searched, inclusive
  std::optional<Eigen::Vector2d> disk;                // its centre in cells, when the area is a disk
  double disk_radius = 0;

  std::uint32_t score(int level, int yaw, int tx, int ty) const {
    std::uint32_t s = 0;
    for (const Eigen::Vector2i& d : offsets[static_cast<std::size_t>(yaw)]) s += grid.at(level, d.x() + tx, d.y() + ty);
    return s;
  }
  // Whether the window holds a translation of the area.
  bool reaches(int level, int tx, int ty) const {
    const int size = 1 << level;
    if (tx > tx_hi || ty > ty_hi || tx + size - 1 < tx_lo || ty + size - 1 < ty_lo) return false;
    if (!disk) return true;
    const double cx = std::clamp(disk->x(), tx + 0.5, tx + size - 0.5), cy = std::clamp(disk->y(), ty + 0.5, ty + size - 0.5);
    return std::hypot(cx - disk->x(), cy - disk->y()) <= disk_radius;
  }
  // Depth first, the better child first; leaves go to `local` and, when kept, to `found`.
  void open(const Node& node, Candidates& local, std::vector<Node>& found, std::size_t& evaluated) const {
    if (node.level == 0) {
      if (local.offer(node)) found.push_back(node);
      return;
    }
    const int level = node.level - 1, h = 1 << level;
    Node children[4];
    int n = 0;
    for (const int dy : {0, h})
      for (const int dx : {0, h}) {
        const int tx = node.tx + dx, ty = node.ty + dy;
        if (!reaches(level, tx, ty)) continue;
        Node c{score(level, node.yaw, tx, ty), level, node.yaw, tx, ty};
        ++evaluated;
        if (c.score >= local.threshold()) children[n++] = c;
      }
    for (int i = 1; i < n; ++i)  // four at most: an insertion sort
      for (int k = i; k > 0 && before(children[k], children[k - 1]); --k) std::swap(children[k], children[k - 1]);
    for (int i = 0; i < n; ++i)
      if (children[i].score >= local.threshold()) open(children[i], local, found, evaluated);
  }
};

}  // namespace

GlobalSearchResult global_search(const ScoreGrid& grid, const NdtPyramid& maps, const NdtRegistration& ndt,
                                 std::span<const Eigen::Vector3f> points, const GlobalSearchPrior& prior,
                                 const GlobalSearchOptions& options) {
  const auto start = Clock::now();
  const auto out_of_time = [&] { return options.budget_ms > 0 && ms_since(start) > options.budget_ms; };
  GlobalSearchResult out;
  const auto finish = [&](std::string reason) {
    out.reason = std::move(reason);
    out.time_ms = ms_since(start);
    return out;
  };
  if (grid.empty()) return finish("the map has no upright structure to search on");
  if (maps.empty()) return finish("no NDT map to refine on");
  if (points.empty()) return finish("the scan is empty");

  // The scan levelled (gravity along -z), and its band.
  Eigen::Matrix3d level = Eigen::Matrix3d::Identity();
  if (prior.up && prior.up->allFinite() && prior.up->norm() > 0)
    level = Eigen::Quaterniond::FromTwoVectors(*prior.up, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  std::vector<Eigen::Vector3f> levelled(points.size());
  const Eigen::Matrix3f level_f = level.cast<float>();
  for (std::size_t i = 0; i < points.size(); ++i) levelled[i] = level_f * points[i];
  const double cell = grid.cell();
  const ScanBand band = scan_band(levelled, grid.options().band, cell, options.max_range, options.max_points);
  out.scan_points = band.points.size();
  if (band.points.size() < 10) return finish("the scan has too few upright points (walls, poles, trunks) to search with");

  // Headings: one cell of movement at the farthest point per step.
  const double step = options.yaw_step_deg > 0 ? options.yaw_step_deg * kPi / 180 : std::max(1e-3, options.yaw_cells * cell / std::max(band.reach, cell));
  const bool circle = !prior.yaw || prior.yaw_tolerance >= kPi;
  std::vector<double> yaws;
  if (circle) {
    const int n = static_cast<int>(std::ceil(2 * kPi / step));
    for (int j = 0; j < n; ++j) yaws.push_back(-kPi + 2 * kPi * j / n);
  } else {
    const int half = static_cast<int>(std::ceil(prior.yaw_tolerance / step));
    for (int j = -half; j <= half; ++j) yaws.push_back(*prior.yaw + j * step);
  }
  out.yaws = static_cast<int>(yaws.size());

  Search search{grid, {}, 0, grid.width() - 1, 0, grid.height() - 1, std::nullopt, 0};
  if (prior.center) {
    const Eigen::Vector2d c = (*prior.center - grid.origin()) / cell - Eigen::Vector2d::Constant(0.5);
    const double r = std::max(prior.radius, 0.0) / cell;
    search.tx_lo = std::max(0, static_cast<int>(std::floor(c.x() - r)));
    search.ty_lo = std::max(0, static_cast<int>(std::floor(c.y() - r)));
    search.tx_hi = std::min(grid.width() - 1, static_cast<int>(std::ceil(c.x() + r)));
    search.ty_hi = std::min(grid.height() - 1, static_cast<int>(std::ceil(c.y() + r)));
    search.disk = c, search.disk_radius = r + 0.5;
    if (search.tx_lo > search.tx_hi || search.ty_lo > search.ty_hi) return finish("the search area lies outside the map");
  }
  search.offsets.resize(yaws.size());
  for (std::size_t j = 0; j < yaws.size(); ++j) {
    const Eigen::Rotation2Df r(static_cast<float>(yaws[j]));
    auto& o = search.offsets[j];
    o.reserve(band.points.size());
    for (const Eigen::Vector2f& p : band.points) {
      const Eigen::Vector2f q = r * p / static_cast<float>(cell);
      o.emplace_back(static_cast<int>(std::floor(q.x() + 0.5f)), static_cast<int>(std::floor(q.y() + 0.5f)));
    }
  }

  tbb::task_arena arena(options.threads > 0 ? options.threads : tbb::task_arena::automatic);
  const int top = grid.levels() - 1, size = 1 << top;
  const auto floor = static_cast<std::uint32_t>(std::ceil(options.min_score * 255.0 * static_cast<double>(band.points.size())));
  const double distinct_cells = options.distinct_m / cell;
  const int distinct_yaws = static_cast<int>(options.distinct_deg * kPi / 180 / step);
  const auto candidates = static_cast<std::size_t>(std::max(1, options.candidates));
  Candidates held(candidates, floor, options.candidate_ratio, distinct_cells, distinct_yaws, out.yaws, circle);

  // The roots: every yaw and every top-level window of the area, scored (per yaw in parallel).
  std::vector<std::vector<Node>> per_yaw(yaws.size());
  std::vector<std::size_t> root_evaluations(yaws.size(), 0);
  arena.execute([&] {
    tbb::parallel_for(std::size_t{0}, yaws.size(), [&](std::size_t j) {
      for (int ty = search.ty_lo; ty <= search.ty_hi; ty += size)
        for (int tx = search.tx_lo; tx <= search.tx_hi; tx += size) {
          if (!search.reaches(top, tx, ty)) continue;
          const Node n{search.score(top, static_cast<int>(j), tx, ty), top, static_cast<int>(j), tx, ty};
          ++root_evaluations[j];
          if (n.score >= floor) per_yaw[j].push_back(n);
        }
    });
  });
  std::vector<Node> roots;
  for (std::size_t j = 0; j < yaws.size(); ++j) {
    roots.insert(roots.end(), per_yaw[j].begin(), per_yaw[j].end());
    out.evaluated += root_evaluations[j];
  }
  per_yaw = {};
  std::sort(roots.begin(), roots.end(), before);

  // Best first, in batches: each root of a batch is opened against the candidates held when the
  // batch began (so the result does not depend on which thread finishes first), then the leaves
  // each kept are offered to the held ones in root order.
  std::vector<std::vector<Node>> found(kBatch);
  std::vector<std::size_t> evaluated(kBatch);
  for (std::size_t b = 0; b < roots.size(); b += kBatch) {
    if (roots[b].score < held.threshold()) break;  // sorted: no later root can do better
    if (out_of_time()) {
      out.complete = false;
      break;
    }
    const std::size_t n = std::min(kBatch, roots.size() - b);
    arena.execute([&] {
      tbb::parallel_for(std::size_t{0}, n, [&](std::size_t i) {
        found[i].clear();
        evaluated[i] = 0;
        Candidates local = held;
        if (roots[b + i].score >= local.threshold()) search.open(roots[b + i], local, found[i], evaluated[i]);
      });
    });
    for (std::size_t i = 0; i < n; ++i) {
      for (const Node& leaf : found[i]) held.offer(leaf);
      out.evaluated += evaluated[i];
    }
  }
  if (held.list().empty()) return finish("no pose explains enough of the scan's upright points");

  // Each candidate refined with NDT from its coarse pose, levelled (base_link's attitude is `level`
  // then turned by the yaw), at the map's ground height.
  std::vector<GlobalHypothesis> refined;
  for (const Node& c : held.list()) {
    if (refined.size() >= 2 && out_of_time()) {
      out.complete = false;
      break;
    }
    GlobalHypothesis h;
    const Eigen::Vector2d xy = grid.origin() + (Eigen::Vector2d(c.tx, c.ty) + Eigen::Vector2d::Constant(0.5)) * cell;
    const std::optional<double> ground = grid.ground(xy);
    const double z = ground && std::isfinite(band.ground) ? *ground - band.ground : (ground ? *ground : 0.0);
    h.coarse.linear() = Eigen::AngleAxisd(yaws[static_cast<std::size_t>(c.yaw)], Eigen::Vector3d::UnitZ()).toRotationMatrix() * level;
    h.coarse.translation() = Eigen::Vector3d(xy.x(), xy.y(), z);
    h.score = c.score / (255.0 * static_cast<double>(band.points.size()));
    h.match = align_coarse_to_fine(ndt, maps, points, h.coarse);
    h.pose = usable(h.match) ? h.match.pose : h.coarse;
    refined.push_back(std::move(h));
  }
  // Ranked by NVTL (a refinement that failed last); two that ended at one pose are one.
  const auto rank = [](const GlobalHypothesis& h) { return usable(h.match) ? h.match.nvtl : -1.0; };
  std::stable_sort(refined.begin(), refined.end(), [&](const auto& a, const auto& b) { return rank(a) > rank(b); });
  for (GlobalHypothesis& h : refined) {
    const bool duplicate = std::any_of(out.hypotheses.begin(), out.hypotheses.end(), [&](const GlobalHypothesis& k) {
      return (k.pose.translation() - h.pose.translation()).head<2>().norm() <= options.distinct_m &&
             std::abs(angle_difference(yaw_of(k.pose), yaw_of(h.pose))) <= options.distinct_deg * kPi / 180;
    });
    if (!duplicate) out.hypotheses.push_back(std::move(h));
  }

  const GlobalHypothesis& best = out.hypotheses.front();
  if (out.hypotheses.size() > 1 && rank(out.hypotheses[1]) > 0 && rank(best) > 0)
    out.ambiguity = rank(out.hypotheses[1]) / rank(best);
  if (!usable(best.match)) return finish("the best pose's NDT refinement failed: " + std::string(to_string(best.match.reason)));
  if (!(best.match.fit >= options.min_fit) || (options.min_nvtl > 0 && !(best.match.nvtl >= options.min_nvtl))) {
    char why[192];
    std::snprintf(why, sizeof why,
                  "the best pose fits %.2f of the map's own points (NVTL %.2f), below %.2f; the runner-up scores %.0f%% of its NVTL",
                  best.match.fit, best.match.nvtl, options.min_fit, 100 * out.ambiguity);
    return finish(why);
  }
  if (options.min_contrast > 0) ScanMatcher(ndt, maps).rate_contrast(points, out.hypotheses.front().match);
  if (!(best.match.sharpness >= options.min_sharpness) || (options.min_contrast > 0 && !(best.match.contrast >= options.min_contrast))) {
    char why[128];
    std::snprintf(why, sizeof why, "the best pose is not pinned down: sharpness %.2f (at least %.2f), contrast %.2f (%.2f)",
                  best.match.sharpness, options.min_sharpness, best.match.contrast, options.min_contrast);
    return finish(why);
  }
  if (out.ambiguity > options.max_ambiguity) {
    char why[128];
    std::snprintf(why, sizeof why, "ambiguous: a pose %.1f m away scores %.0f%% of the best's NVTL",
                  (out.hypotheses[1].pose.translation() - best.pose.translation()).norm(), 100 * out.ambiguity);
    return finish(why);
  }
  out.accepted = true;
  return finish("");
}

}  // namespace ndtloc
