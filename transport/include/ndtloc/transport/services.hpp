// ROS 2 services over DDS as rmw_fastrtps carries them, so rclcpp clients and servers on Fast DDS
// talk to ours: a service /s is a request topic rq/sRequest and a reply topic rr/sReply (services
// QoS), typed pkg::srv::dds_::Name_Request_ and _Response_. A client writes its request with the GUID
// of its reply reader as the related sample identity; the server answers with the request's own
// identity (writer GUID replaced by that reader GUID when given) as the reply's related identity,
// and a client takes the replies whose related identity names its reader (or its request writer,
// what older servers put) with the sequence number of its request.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <thread>
#include <utility>

#include "ndtloc/transport/names.hpp"
#include "ndtloc/transport/participant.hpp"
#include "ndtloc/transport/qos.hpp"

namespace ndtloc::transport {

// Serves one service. Requests are answered in order on a thread of the server's own (the
// middleware's threads never wait for a handler); `handler` fills the response. A request that
// finds `max_pending` requests waiting is refused (counted, not answered: the client times out).
template <class Request, class Response>
class ServiceServer {
 public:
  using Handler = std::function<void(const Request&, Response&)>;

  ServiceServer(Participant& participant, std::string_view service, Handler handler, std::size_t max_pending = 16)
      : handler_(std::move(handler)), max_pending_(max_pending) {
    const ServiceTopics t = dds_service_topics(participant.resolve(service));
    replies_ = participant.writer<Response>("dds:" + t.reply, Qos::services());
    requests_ = participant.reader<Request>("dds:" + t.request, Qos::services(),
                                            [this](const Request& r, const ReceiveInfo& info) { on_request(r, info); });
    worker_ = std::thread([this] { serve(); });
  }
  ~ServiceServer() {
    requests_ = {};  // no more requests arrive
    {
      std::lock_guard lock(mutex_);
      stop_ = true;
    }
    wake_.notify_all();
    worker_.join();
  }
  ServiceServer(const ServiceServer&) = delete;
  ServiceServer& operator=(const ServiceServer&) = delete;

  std::uint64_t served() const {
    std::lock_guard lock(mutex_);
    return served_;
  }
  std::uint64_t refused() const {
    std::lock_guard lock(mutex_);
    return refused_;
  }
  std::size_t clients() const { return requests_.matched(); }

 private:
  struct Pending {
    Request request;
    SampleId reply_to;
  };

  void on_request(const Request& request, const ReceiveInfo& info) {
    // rmw_fastrtps: the reply goes to the reader named by the related identity when there is one.
    SampleId reply_to = info.sample;
    if (info.related.known()) reply_to.writer_guid = info.related.writer_guid;
    {
      std::lock_guard lock(mutex_);
      if (pending_.size() >= max_pending_) {
        ++refused_;
        return;
      }
      pending_.push_back({request, reply_to});
    }
    wake_.notify_one();
  }

  void serve() {
    Response response;
    for (;;) {
      std::unique_lock lock(mutex_);
      wake_.wait(lock, [&] { return stop_ || !pending_.empty(); });
      if (stop_) return;
      Pending p = std::move(pending_.front());
      pending_.pop_front();
      lock.unlock();
      response = Response();
      handler_(p.request, response);
      // A client's reply reader may be matched a moment after its request arrived.
      replies_.wait_for_reader(p.reply_to.writer_guid, std::chrono::seconds(1));
      const bool sent = replies_.write(response, p.reply_to).has_value();
      lock.lock();
      ++(sent ? served_ : refused_);
    }
  }

  Handler handler_;
  std::size_t max_pending_;
  Writer<Response> replies_;
  Reader<Request> requests_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<Pending> pending_;
  bool stop_ = false;
  std::uint64_t served_ = 0, refused_ = 0;
  std::thread worker_;
};

// Calls one service; calls may come from several threads at once.
template <class Request, class Response>
class ServiceClient {
 public:
  ServiceClient(Participant& participant, std::string_view service) : service_(participant.resolve(service)) {
    const ServiceTopics t = dds_service_topics(service_);
    replies_ = participant.reader<Response>("dds:" + t.reply, Qos::services(),
                                            [this](const Response& r, const ReceiveInfo& info) { on_reply(r, info); });
    requests_ = participant.writer<Request>("dds:" + t.request, Qos::services());
  }
  ServiceClient(const ServiceClient&) = delete;
  ServiceClient& operator=(const ServiceClient&) = delete;

  const std::string& service() const { return service_; }
  // A server matched both ways.
  bool ready() const { return requests_.matched() > 0 && replies_.matched() > 0; }
  bool wait_for_service(std::chrono::milliseconds timeout) const {
    const auto until = std::chrono::steady_clock::now() + timeout;
    while (!ready()) {
      if (std::chrono::steady_clock::now() >= until) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return true;
  }

  // The server's response, or nullopt when it could not be sent, none came within `timeout` or the
  // client was cancelled.
  std::optional<Response> call(const Request& request, std::chrono::milliseconds timeout) {
    std::unique_lock lock(mutex_);
    if (cancelled_) return std::nullopt;
    const std::optional<SampleId> sent = requests_.write(request, SampleId{replies_.guid(), 0});
    if (!sent) return std::nullopt;
    auto& slot = waiting_[sent->sequence];
    const bool answered = wake_.wait_for(lock, timeout, [&] { return slot.has_value() || cancelled_; }) && slot;
    std::optional<Response> out;
    if (answered) out = std::move(slot);
    waiting_.erase(sent->sequence);
    return out;
  }
  // Calls waiting now and later return at once, unanswered (a client shutting down).
  void cancel() {
    {
      std::lock_guard lock(mutex_);
      cancelled_ = true;
    }
    wake_.notify_all();
  }

 private:
  void on_reply(const Response& response, const ReceiveInfo& info) {
    if (info.related.writer_guid != replies_.guid() && info.related.writer_guid != requests_.guid()) return;
    {
      std::lock_guard lock(mutex_);
      const auto it = waiting_.find(info.related.sequence);
      if (it == waiting_.end()) return;  // timed out before, or another client's
      it->second = response;
    }
    wake_.notify_all();
  }

  std::string service_;
  std::mutex mutex_;
  std::condition_variable wake_;
  std::map<std::int64_t, std::optional<Response>> waiting_;  // by request sequence number
  bool cancelled_ = false;
  Reader<Response> replies_;
  Writer<Request> requests_;
};

}  // namespace ndtloc::transport
