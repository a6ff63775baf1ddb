// The viewer's server on Boost.Beast (Debian's libboost-dev, header-only): HTTP and WebSocket on one
// port and one thread; async writes, so a client that does not read holds up nobody, and
// read_message_max, so an oversized frame closes its client instead of filling memory. The only
// file that includes Beast (its templates compile here once).
#include "ndtloc/viewer/viewer_server.hpp"

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <cstdio>
#include <map>
#include <mutex>
#include <set>
#include <stdexcept>
#include <string_view>
#include <thread>

#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/strand.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>

#include "ndtloc/viewer/foxglove.hpp"
#include "ndtloc/viewer/send_queue.hpp"
#include "ndtloc/viewer/web_files.hpp"

namespace ndtloc::viewer {

namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace net = boost::asio;
using tcp = net::ip::tcp;

namespace {

struct ChannelState {
  foxglove::Channel channel;
  bool droppable = false, latched = false;
  std::shared_ptr<const std::vector<std::byte>> last;  // latched: sent to new subscribers
  std::uint64_t last_stamp = 0;
};

std::shared_ptr<const std::vector<std::byte>> text_payload(const std::string& s) {
  const auto* b = reinterpret_cast<const std::byte*>(s.data());
  return std::make_shared<const std::vector<std::byte>>(b, b + s.size());
}

// Whether a comma-separated Sec-WebSocket-Protocol list offers ours.
bool offers_foxglove(std::string_view list) {
  while (!list.empty()) {
    const std::size_t comma = list.find(',');
    std::string_view item = list.substr(0, comma);
    while (!item.empty() && item.front() == ' ') item.remove_prefix(1);
    while (!item.empty() && item.back() == ' ') item.remove_suffix(1);
    if (item == foxglove::kSubprotocol) return true;
    if (comma == std::string_view::npos) break;
    list.remove_prefix(comma + 1);
  }
  return false;
}

struct WsSession;

// The server's state. Sessions and handlers hold a plain pointer to it: it outlives them (the io
// context, whose destruction ends them, is its member).
struct ServerCore {
  ViewerOptions options;
  net::io_context io{1};
  tcp::acceptor acceptor{io};
  std::thread thread;
  std::uint16_t port = 0;

  std::mutex mutex;  // channels (advertised from any thread) and the statistics
  std::vector<ChannelState> channels;
  ViewerStatistics stats;
  std::set<std::shared_ptr<WsSession>> sessions;  // the io thread's

  void log(const std::string& line) const {
    if (options.log) std::fprintf(stderr, "viewer: %s\n", line.c_str());
  }
  void count(std::uint64_t ViewerStatistics::*field) {
    std::lock_guard lock(mutex);
    ++(stats.*field);
  }
  void accept();
};

// One WebSocket client: its subscriptions and what it has yet to be sent; the io thread's.
struct WsSession : std::enable_shared_from_this<WsSession> {
  ServerCore* server;
  websocket::stream<beast::tcp_stream> ws;
  beast::flat_buffer in;
  SendQueue queue;
  std::map<std::uint32_t, std::uint32_t> subscriptions;  // id -> channel
  bool writing = false, closing = false, ended = false;
  Outgoing current;  // being written
  std::array<std::byte, foxglove::kMessageDataHeader> header{};
  std::array<std::byte, 9> time{};
  std::string peer;

  WsSession(ServerCore* s, tcp::socket socket) : server(s), ws(std::move(socket)), queue(server->options.max_ordered) {
    beast::error_code ec;
    const auto ep = beast::get_lowest_layer(ws).socket().remote_endpoint(ec);
    peer = ec ? "?" : ep.address().to_string() + ":" + std::to_string(ep.port());
  }

  void start(http::request<http::string_body> request) {
    ws.set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
    ws.set_option(websocket::stream_base::decorator([](websocket::response_type& r) {
      r.set(http::field::sec_websocket_protocol, beast::string_view(foxglove::kSubprotocol.data(), foxglove::kSubprotocol.size()));
      r.set(http::field::server, "ndtloc viewer");
    }));
    ws.read_message_max(server->options.max_client_message);
    ws.async_accept(request, [self = shared_from_this()](beast::error_code ec) {
      if (ec) return self->server->log("websocket handshake with " + self->peer + " failed: " + ec.message());
      self->opened();
    });
  }

  void opened() {
    server->sessions.insert(shared_from_this());
    std::vector<foxglove::Channel> channels;
    {
      std::lock_guard lock(server->mutex);
      ++server->stats.connections;
      server->stats.clients = server->sessions.size();
      for (const auto& c : server->channels) channels.push_back(c.channel);
    }
    const std::string caps[] = {"time"};
    send_text(foxglove::server_info(server->options.name, caps, std::to_string(reinterpret_cast<std::uintptr_t>(this))));
    if (!channels.empty()) send_text(foxglove::advertise(channels));
    read();
  }

  void send_text(const std::string& json) {
    enqueue(Outgoing{Outgoing::Kind::Text, 0, 0, text_payload(json)}, false);
  }
  void enqueue(Outgoing m, bool droppable) {
    if (closing) return;
    const std::uint64_t replaced = queue.replaced();
    const bool queued = queue.push(std::move(m), droppable);
    if (queue.replaced() > replaced) server->count(&ViewerStatistics::replaced);
    if (!queued) {
      server->count(&ViewerStatistics::closed_not_reading);
      server->log("closed " + peer + ": not reading (" + std::to_string(queue.ordered()) + " messages waiting)");
      close();
      return;
    }
    write();
  }

  void read() {
    ws.async_read(in, [self = shared_from_this()](beast::error_code ec, std::size_t) {
      if (ec) {
        if (ec == websocket::error::message_too_big)
          self->server->log("closed " + self->peer + ": a frame over " + std::to_string(self->server->options.max_client_message) + " bytes");
        else if (ec != websocket::error::closed && ec != net::error::operation_aborted && ec != net::error::eof)
          self->server->log("closed " + self->peer + ": " + ec.message());
        return self->gone();
      }
      self->received();
      self->read();
    });
  }

  void received() {
    const std::string text = beast::buffers_to_string(in.data());
    in.consume(in.size());
    if (!ws.got_text()) {
      server->count(&ViewerStatistics::bad_messages);
      server->log("ignored a binary frame from " + peer + " (client publishing is not offered)");
      return send_text(foxglove::status(foxglove::StatusLevel::Warning, "binary client messages are not supported"));
    }
    std::string error;
    const auto m = foxglove::parse_client_message(text, error);
    if (!m) {
      server->count(&ViewerStatistics::bad_messages);
      server->log("ignored a message from " + peer + ": " + error);
      return send_text(foxglove::status(foxglove::StatusLevel::Error, "ignored: " + error));
    }
    if (const auto* s = std::get_if<foxglove::Subscribe>(&*m)) return subscribe(*s);
    if (const auto* u = std::get_if<foxglove::Unsubscribe>(&*m)) {
      for (const std::uint32_t id : u->subscription_ids) subscriptions.erase(id), queue.forget(id);
      return;
    }
    server->count(&ViewerStatistics::bad_messages);
    const std::string op = std::get<foxglove::UnknownOp>(*m).op;
    server->log("ignored op '" + op + "' from " + peer);
    send_text(foxglove::status(foxglove::StatusLevel::Warning, "op '" + op + "' is not supported"));
  }

  void subscribe(const foxglove::Subscribe& s) {
    for (const auto& sub : s.subscriptions) {
      std::shared_ptr<const std::vector<std::byte>> last;
      std::uint64_t stamp = 0;
      bool droppable = false, known = false;
      {
        std::lock_guard lock(server->mutex);
        known = sub.channel_id < server->channels.size();
        if (known) {
          const ChannelState& c = server->channels[sub.channel_id];
          if (c.latched) last = c.last, stamp = c.last_stamp;
          droppable = c.droppable;
        }
      }
      if (!known || subscriptions.count(sub.id)) {
        server->count(&ViewerStatistics::bad_messages);
        send_text(foxglove::status(foxglove::StatusLevel::Error, "subscription " + std::to_string(sub.id) +
                                                                     ": no channel " + std::to_string(sub.channel_id) +
                                                                     " or the id is in use"));
        continue;
      }
      subscriptions[sub.id] = sub.channel_id;
      if (last) enqueue(Outgoing{Outgoing::Kind::Data, sub.id, stamp, std::move(last)}, droppable);
    }
  }

  // A message of `channel` for this client, if subscribed.
  void offer(std::uint32_t channel, const std::shared_ptr<const std::vector<std::byte>>& payload, std::uint64_t stamp,
             bool droppable) {
    for (const auto& [id, c] : subscriptions)
      if (c == channel) enqueue(Outgoing{Outgoing::Kind::Data, id, stamp, payload}, droppable);
  }

  void write() {
    if (writing || closing) return;
    auto next = queue.pop();
    if (!next) return;
    current = std::move(*next);
    writing = true;
    auto done = [self = shared_from_this()](beast::error_code ec, std::size_t) {
      self->writing = false;
      self->current.payload.reset();
      if (ec) return self->gone();
      self->server->count(&ViewerStatistics::messages_sent);
      self->write();
    };
    if (current.kind == Outgoing::Kind::Text) {
      ws.text(true);
      ws.async_write(net::buffer(current.payload->data(), current.payload->size()), std::move(done));
    } else if (current.kind == Outgoing::Kind::Time) {
      time = foxglove::time_frame(current.stamp_ns);
      ws.binary(true);
      ws.async_write(net::buffer(time), std::move(done));
    } else {
      header = foxglove::message_data_header(current.subscription, current.stamp_ns);
      ws.binary(true);
      const std::array<net::const_buffer, 2> buffers{net::buffer(header), net::buffer(current.payload->data(), current.payload->size())};
      ws.async_write(buffers, std::move(done));
    }
  }

  void close() {
    if (closing) return;
    closing = true;
    beast::error_code ec;
    beast::get_lowest_layer(ws).socket().shutdown(tcp::socket::shutdown_both, ec);
    beast::get_lowest_layer(ws).socket().close(ec);
    gone();
  }

  void gone() {
    if (ended) return;
    ended = true;
    server->sessions.erase(shared_from_this());
    std::lock_guard lock(server->mutex);
    server->stats.clients = server->sessions.size();
  }
};

// One HTTP connection: files, or the upgrade to a WebSocket client.
struct HttpSession : std::enable_shared_from_this<HttpSession> {
  ServerCore* server;
  beast::tcp_stream stream;
  beast::flat_buffer buffer;
  std::optional<http::request_parser<http::string_body>> parser;
  http::response<http::string_body> response;
  net::steady_timer timer;

  HttpSession(ServerCore* s, tcp::socket socket) : server(s), stream(std::move(socket)), timer(stream.get_executor()) {}

  void read() {
    parser.emplace();
    parser->header_limit(16 * 1024);
    parser->body_limit(64 * 1024);
    stream.expires_after(std::chrono::seconds(30));
    http::async_read(stream, buffer, *parser, [self = shared_from_this()](beast::error_code ec, std::size_t) {
      if (ec) {
        if (ec != http::error::end_of_stream && ec != net::error::operation_aborted && ec != beast::error::timeout)
          self->server->log("refused an HTTP request: " + ec.message());
        return;
      }
      self->handle(self->parser->release());
    });
  }

  void handle(http::request<http::string_body> req) {
    server->count(&ViewerStatistics::http_requests);
    if (websocket::is_upgrade(req)) {
      const auto offered = req[http::field::sec_websocket_protocol];
      if (!offers_foxglove(std::string_view(offered.data(), offered.size()))) {
        server->log("refused a WebSocket client that does not offer " + std::string(foxglove::kSubprotocol));
        return reply(req, http::status::bad_request, "text/plain",
                     "the WebSocket needs the subprotocol " + std::string(foxglove::kSubprotocol) + "\n", false);
      }
      stream.expires_never();
      std::make_shared<WsSession>(server, stream.release_socket())->start(std::move(req));
      return;
    }
    if (req.method() != http::verb::get && req.method() != http::verb::head)
      return reply(req, http::status::method_not_allowed, "text/plain", "GET only\n", req.keep_alive());
    const std::string_view target(req.target().data(), req.target().size());
    std::string_view path = target.substr(0, target.find('?'));
    if (path == "/") path = "/index.html";
    // /hold?ms=N answers after N ms (at most 60 s): a page that loads it delays its load event, so a
    // headless browser's --dump-dom and --screenshot see the page after data has come.
    if (path == "/hold") {
      const std::size_t at = target.find("ms=");
      const long ms = at == std::string_view::npos ? 0 : std::strtol(std::string(target.substr(at + 3)).c_str(), nullptr, 10);
      timer.expires_after(std::chrono::milliseconds(std::clamp(ms, 0L, 60000L)));
      timer.async_wait([self = shared_from_this(), req = std::move(req)](beast::error_code) {
        self->reply(req, http::status::no_content, "text/plain", "", req.keep_alive());
      });
      return;
    }
    for (const WebFile& f : web_files())
      if (f.path == path) return reply(req, http::status::ok, f.content_type, std::string(f.bytes), req.keep_alive());
    reply(req, http::status::not_found, "text/plain", "not found\n", req.keep_alive());
  }

  void reply(const http::request<http::string_body>& req, http::status status, std::string_view type, std::string body,
             bool keep_alive) {
    response = {};
    response.result(status);
    response.version(req.version());
    response.set(http::field::server, "ndtloc viewer");
    response.set(http::field::content_type, beast::string_view(type.data(), type.size()));
    response.set(http::field::cache_control, "no-store");
    response.keep_alive(keep_alive);
    if (req.method() != http::verb::head) response.body() = std::move(body);
    response.prepare_payload();
    http::async_write(stream, response, [self = shared_from_this(), keep_alive](beast::error_code ec, std::size_t) {
      if (ec || !keep_alive) {
        beast::error_code ignored;
        self->stream.socket().shutdown(tcp::socket::shutdown_send, ignored);
        return;
      }
      self->read();
    });
  }
};

void ServerCore::accept() {
  acceptor.async_accept(io, [this](beast::error_code ec, tcp::socket socket) {
    if (ec == net::error::operation_aborted || !acceptor.is_open()) return;
    if (!ec) std::make_shared<HttpSession>(this, std::move(socket))->read();
    accept();
  });
}

}  // namespace

struct ViewerServer::Impl : ServerCore {};

ViewerServer::ViewerServer(ViewerOptions options) : impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  s.options = std::move(options);
  const std::string& listen = s.options.listen;
  const std::size_t colon = listen.rfind(':');
  if (colon == std::string::npos) throw std::runtime_error("viewer.listen '" + listen + "': not HOST:PORT");
  try {
    const auto address = net::ip::make_address(listen.substr(0, colon));
    const int port = std::stoi(listen.substr(colon + 1));
    if (port < 0 || port > 65535) throw std::out_of_range("port");
    const tcp::endpoint at(address, static_cast<std::uint16_t>(port));
    s.acceptor.open(at.protocol());
    s.acceptor.set_option(net::socket_base::reuse_address(true));
    s.acceptor.bind(at);
    s.acceptor.listen(net::socket_base::max_listen_connections);
    s.port = s.acceptor.local_endpoint().port();
  } catch (const std::exception& e) {
    throw std::runtime_error("viewer.listen '" + listen + "': " + e.what());
  }
  s.accept();
  // At normal priority, unlike the bridge: it only moves bytes already encoded, and starved below a
  // busy machine its queues would fill and close clients that do read as not reading.
  s.thread = std::thread([&s] { s.io.run(); });
}

ViewerServer::~ViewerServer() {
  Impl& s = *impl_;
  net::post(s.io, [&s] {
    beast::error_code ec;
    s.acceptor.close(ec);
    auto sessions = s.sessions;  // close() erases
    for (const auto& session : sessions) session->close();
    s.io.stop();
  });
  s.thread.join();
}

std::uint32_t ViewerServer::advertise(const std::string& topic, const std::string& ros2_type, const std::string& definition,
                                      bool droppable, bool latched) {
  ChannelState c;
  {
    std::lock_guard lock(impl_->mutex);
    c.channel.id = static_cast<std::uint32_t>(impl_->channels.size());
    c.channel.topic = topic;
    c.channel.schema_name = ros2_type;
    c.channel.schema = definition;
    c.droppable = droppable, c.latched = latched;
    impl_->channels.push_back(c);
  }
  net::post(impl_->io, [s = impl_.get(), channel = c.channel] {
    const std::string text = foxglove::advertise(std::span<const foxglove::Channel>(&channel, 1));
    for (const auto& session : s->sessions) session->send_text(text);
  });
  return c.channel.id;
}

void ViewerServer::publish(std::uint32_t channel, std::shared_ptr<const std::vector<std::byte>> cdr, std::uint64_t stamp_ns) {
  bool droppable = false;
  {
    std::lock_guard lock(impl_->mutex);
    if (channel >= impl_->channels.size()) throw std::invalid_argument("viewer: publish on an unknown channel");
    ChannelState& c = impl_->channels[channel];
    if (c.latched) c.last = cdr, c.last_stamp = stamp_ns;
    droppable = c.droppable;
  }
  net::post(impl_->io, [s = impl_.get(), channel, cdr = std::move(cdr), stamp_ns, droppable] {
    auto sessions = s->sessions;  // a session may close while offered
    for (const auto& session : sessions) session->offer(channel, cdr, stamp_ns, droppable);
  });
}

void ViewerServer::publish_time(std::uint64_t stamp_ns) {
  net::post(impl_->io, [s = impl_.get(), stamp_ns] {
    auto sessions = s->sessions;
    // Time is latest-only too: a slow client needs only the last.
    for (const auto& session : sessions) session->enqueue(Outgoing{Outgoing::Kind::Time, 0xffffffffu, stamp_ns, nullptr}, true);
  });
}

std::uint16_t ViewerServer::port() const { return impl_->port; }

ViewerStatistics ViewerServer::statistics() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->stats;
}

}  // namespace ndtloc::viewer
