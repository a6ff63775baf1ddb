// The bounded hand-over between the receive thread and the matcher: the receiver never waits on
// matching when the source is live (a full queue drops its oldest scan, counted), and waits for room
// when the source can be paused (an as-fast-as-possible replay loses nothing).
#pragma once

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <mutex>
#include <optional>

namespace ndtloc::runtime {

template <class T>
class BoundedQueue {
 public:
  explicit BoundedQueue(std::size_t capacity, bool drop_oldest) : capacity_(capacity), drop_oldest_(drop_oldest) {}

  // Returns how many items were dropped to make room (0 or 1).
  std::size_t push(T item) {
    std::unique_lock lock(mutex_);
    std::size_t dropped = 0;
    if (drop_oldest_) {
      if (items_.size() >= capacity_) items_.pop_front(), dropped = 1;
    } else {
      room_.wait(lock, [&] { return items_.size() < capacity_ || closed_; });
    }
    items_.push_back(std::move(item));
    high_water_ = std::max(high_water_, items_.size());
    ready_.notify_one();
    return dropped;
  }
  // The oldest item; nullopt on timeout, or when closed and empty.
  std::optional<T> pop(std::chrono::milliseconds timeout) {
    std::unique_lock lock(mutex_);
    if (!ready_.wait_for(lock, timeout, [&] { return !items_.empty() || closed_; }) || items_.empty()) return std::nullopt;
    T item = std::move(items_.front());
    items_.pop_front();
    room_.notify_one();
    return item;
  }
  // No more items will come; a waiting push returns at once.
  void close() {
    std::lock_guard lock(mutex_);
    closed_ = true;
    ready_.notify_all();
    room_.notify_all();
  }
  bool closed_and_empty() const {
    std::lock_guard lock(mutex_);
    return closed_ && items_.empty();
  }
  bool closed() const {
    std::lock_guard lock(mutex_);
    return closed_;
  }
  // The most items it ever held at once: never more than the capacity.
  std::size_t high_water() const {
    std::lock_guard lock(mutex_);
    return high_water_;
  }

 private:
  std::size_t capacity_;
  bool drop_oldest_;
  mutable std::mutex mutex_;
  std::condition_variable ready_, room_;
  std::deque<T> items_;
  std::size_t high_water_ = 0;
  bool closed_ = false;
};

}  // namespace ndtloc::runtime
