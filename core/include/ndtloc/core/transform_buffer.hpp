// A tree of coordinate frames over time, as tf2's BufferCore keeps it: each frame has one parent and
// a short history of parent <- child transforms (or one static transform, valid at every time);
// a lookup chains the edges between two frames through their common ancestor, each interpolated at
// the requested time (linear translation, slerp rotation). Times are seconds; 0 asks for the latest
// time every edge of the chain has. Not synchronized: one owner, or a lock around it.
#pragma once

#include <deque>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Geometry>

namespace ndtloc {

struct TransformBufferOptions {
  double history_s = 10.0;    // older transforms of a frame are forgotten (tf2's cache time)
  double extrapolation_s = 0; // a lookup may go this far beyond a frame's newest transform
};

class TransformBuffer {
 public:
  explicit TransformBuffer(TransformBufferOptions options = {});

  // parent <- child at `stamp` (the child's origin and axes in the parent). A static transform is
  // valid at every time and replaces the frame's history. A frame may change parent (its history
  // restarts, as in tf2); a transform that would close a loop, or names no frame, is refused with
  // the reason in `error`.
  bool set(std::string_view parent, std::string_view child, double stamp, const Eigen::Isometry3d& parent_from_child,
           bool is_static, std::string* error = nullptr);

  // target <- source at `stamp`: a point in `source` to `target`. Empty, with the reason in `error`
  // (an unknown frame, frames in trees of their own, a time outside an edge's history).
  std::optional<Eigen::Isometry3d> lookup(std::string_view target, std::string_view source, double stamp,
                                          std::string* error = nullptr) const;

  bool has_frame(std::string_view frame) const;

 private:
  struct Stamped {
    double stamp;
    Eigen::Isometry3d transform;
  };
  struct Frame {
    std::string parent;
    bool is_static = false;
    std::deque<Stamped> history;  // by stamp; one entry when static
  };
  const Frame* find(std::string_view frame) const;
  // The first entry of a history at or after `stamp`.
  static std::deque<Stamped>::const_iterator at_or_after(const std::deque<Stamped>& history, double stamp);
  // The chain from `frame` up to its root, as child frame names (frame first).
  std::vector<const std::string*> chain(const std::string& frame) const;
  std::optional<Eigen::Isometry3d> edge(const std::string& child, const Frame& f, double stamp, std::string* error) const;

  TransformBufferOptions options_;
  std::map<std::string, Frame, std::less<>> frames_;  // by child frame
};

}  // namespace ndtloc
