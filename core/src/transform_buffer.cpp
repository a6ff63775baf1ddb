#include "ndtloc/core/transform_buffer.hpp"

#include <algorithm>
#include <cstdio>
#include <utility>

#include "ndtloc/core/pose.hpp"

namespace ndtloc {
namespace {

void say(std::string* error, std::string what) {
  if (error) *error = std::move(what);
}

std::string seconds(double t) {
  char b[32];
  std::snprintf(b, sizeof b, "%.6f", t);
  return b;
}

}  // namespace

TransformBuffer::TransformBuffer(TransformBufferOptions options) : options_(options) {}

const TransformBuffer::Frame* TransformBuffer::find(std::string_view frame) const {
  const auto it = frames_.find(frame);
  return it == frames_.end() ? nullptr : &it->second;
}

bool TransformBuffer::has_frame(std::string_view frame) const {
  if (find(frame)) return true;
  return std::any_of(frames_.begin(), frames_.end(), [&](const auto& f) { return f.second.parent == frame; });
}

std::deque<TransformBuffer::Stamped>::const_iterator TransformBuffer::at_or_after(const std::deque<Stamped>& history,
                                                                                   double stamp) {
  return std::lower_bound(history.begin(), history.end(), stamp, [](const Stamped& s, double t) { return s.stamp < t; });
}

bool TransformBuffer::set(std::string_view parent, std::string_view child, double stamp,
                          const Eigen::Isometry3d& parent_from_child, bool is_static, std::string* error) {
  if (parent.empty() || child.empty()) {
    say(error, "a transform with an empty frame name (parent '" + std::string(parent) + "', child '" +
                   std::string(child) + "')");
    return false;
  }
  if (parent == child) {
    say(error, "a transform of '" + std::string(child) + "' to itself");
    return false;
  }
  if (!parent_from_child.matrix().allFinite()) {
    say(error, "a transform " + std::string(parent) + " -> " + std::string(child) + " that is not finite");
    return false;
  }
  // The child may not be an ancestor of its new parent: that would close a loop.
  for (std::string_view up = parent; const Frame* f = find(up); up = f->parent)
    if (f->parent == child) {
      say(error, std::string(parent) + " -> " + std::string(child) + " would close a loop (" + std::string(child) +
                     " is an ancestor of " + std::string(parent) + ")");
      return false;
    }
  auto it = frames_.find(child);
  if (it == frames_.end()) it = frames_.emplace(std::string(child), Frame{}).first;
  Frame& f = it->second;
  if (f.parent != parent || f.is_static != is_static) f.history.clear();  // a new edge: its own history
  f.parent = std::string(parent);
  f.is_static = is_static;
  if (is_static) {
    f.history.assign(1, {stamp, parent_from_child});
    return true;
  }
  auto& h = f.history;
  // Older than the history kept: the clock went back (a recording looped, sim time restarted) and
  // the edge starts again, as tf2 clears its buffer on a jump back; else it would be forgotten at once.
  if (!h.empty() && stamp < h.back().stamp - options_.history_s) h.clear();
  const auto at = h.begin() + (at_or_after(h, stamp) - h.cbegin());
  if (at != h.end() && at->stamp == stamp)
    at->transform = parent_from_child;
  else
    h.insert(at, {stamp, parent_from_child});
  while (h.size() > 1 && h.front().stamp < h.back().stamp - options_.history_s) h.pop_front();
  return true;
}

std::vector<const std::string*> TransformBuffer::chain(const std::string& frame) const {
  std::vector<const std::string*> out{&frame};
  while (const Frame* f = find(*out.back())) out.push_back(&f->parent);
  return out;
}

std::optional<Eigen::Isometry3d> TransformBuffer::edge(const std::string& child, const Frame& f, double stamp,
                                                       std::string* error) const {
  const auto& h = f.history;
  if (f.is_static) return h.front().transform;
  if (stamp > h.back().stamp) {
    if (stamp - h.back().stamp <= options_.extrapolation_s) return h.back().transform;
    say(error, "extrapolation into the future: " + f.parent + " -> " + child + " is known until " +
                   seconds(h.back().stamp) + ", asked for " + seconds(stamp));
    return std::nullopt;
  }
  if (stamp < h.front().stamp) {
    say(error, "extrapolation into the past: " + f.parent + " -> " + child + " is known from " +
                   seconds(h.front().stamp) + ", asked for " + seconds(stamp));
    return std::nullopt;
  }
  const auto after = at_or_after(h, stamp);
  if (after->stamp == stamp) return after->transform;
  const auto before = after - 1;
  return interpolate(before->transform, after->transform, (stamp - before->stamp) / (after->stamp - before->stamp));
}

std::optional<Eigen::Isometry3d> TransformBuffer::lookup(std::string_view target, std::string_view source,
                                                         double stamp, std::string* error) const {
  for (const std::string_view frame : {target, source})
    if (!has_frame(frame)) {
      say(error, "unknown frame '" + std::string(frame) + "'");
      return std::nullopt;
    }
  const std::string target_name(target), source_name(source);
  const auto up_from_source = chain(source_name), up_from_target = chain(target_name);
  // The common ancestor: the first frame above the source that is also above the target.
  std::size_t s = 0, t = 0;
  for (; s < up_from_source.size(); ++s) {
    const auto hit = std::find_if(up_from_target.begin(), up_from_target.end(),
                                  [&](const std::string* f) { return *f == *up_from_source[s]; });
    if (hit != up_from_target.end()) {
      t = static_cast<std::size_t>(hit - up_from_target.begin());
      break;
    }
  }
  if (s == up_from_source.size()) {
    say(error, "'" + target_name + "' and '" + source_name + "' are not connected (their roots are '" +
                   *up_from_target.back() + "' and '" + *up_from_source.back() + "')");
    return std::nullopt;
  }
  // Time 0: the newest time every moving edge of the chain knows.
  if (stamp == 0) {
    double latest = 0;
    bool any = false;
    for (const auto& [up, n] : {std::pair{&up_from_source, s}, std::pair{&up_from_target, t}})
      for (std::size_t i = 0; i < n; ++i) {
        const Frame& f = *find(*(*up)[i]);
        if (f.is_static) continue;
        latest = any ? std::min(latest, f.history.back().stamp) : f.history.back().stamp;
        any = true;
      }
    stamp = latest;
  }
  // ancestor <- frame, multiplying the edges from the frame upwards.
  auto to_ancestor = [&](const std::vector<const std::string*>& up, std::size_t n) -> std::optional<Eigen::Isometry3d> {
    Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
    for (std::size_t i = 0; i < n; ++i) {
      const auto e = edge(*up[i], *find(*up[i]), stamp, error);
      if (!e) return std::nullopt;
      out = *e * out;
    }
    return out;
  };
  const auto ancestor_from_source = to_ancestor(up_from_source, s);
  if (!ancestor_from_source) return std::nullopt;
  const auto ancestor_from_target = to_ancestor(up_from_target, t);
  if (!ancestor_from_target) return std::nullopt;
  return ancestor_from_target->inverse() * *ancestor_from_source;
}

}  // namespace ndtloc
