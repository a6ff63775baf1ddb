#include "ndtloc/viewer/send_queue.hpp"

#include <algorithm>

namespace ndtloc::viewer {

bool SendQueue::push(Outgoing message, bool droppable) {
  if (droppable) {
    auto [it, inserted] = latest_.try_emplace(message.subscription, message);
    if (!inserted) {
      it->second = std::move(message);
      ++replaced_;
    }
    return true;
  }
  if (ordered_.size() >= max_ordered_) return false;
  ordered_.push_back(std::move(message));
  return true;
}

std::optional<Outgoing> SendQueue::pop() {
  if (!ordered_.empty()) {
    Outgoing m = std::move(ordered_.front());
    ordered_.pop_front();
    return m;
  }
  if (latest_.empty()) return std::nullopt;
  auto it = latest_.upper_bound(last_latest_);
  if (it == latest_.end()) it = latest_.begin();
  Outgoing m = std::move(it->second);
  last_latest_ = it->first;
  latest_.erase(it);
  return m;
}

void SendQueue::forget(std::uint32_t subscription) {
  latest_.erase(subscription);
  ordered_.erase(std::remove_if(ordered_.begin(), ordered_.end(),
                                [&](const Outgoing& m) { return m.kind == Outgoing::Kind::Data && m.subscription == subscription; }),
                 ordered_.end());
}

}  // namespace ndtloc::viewer
