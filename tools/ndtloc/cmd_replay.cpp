// `ndtloc replay`: send a capture's UDP datagrams to loopback, paced by their capture times.
#include <cstdio>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "commands.hpp"
#include "ndtloc/drivers/udp.hpp"
#include "ndtloc/io/pcap.hpp"

namespace ndtloc::tools {
namespace {

struct ReplayArgs {
  std::string pcap, to = "127.0.0.1";
  std::vector<int> ports;
  double speed = 1.0;
  int loop = 1;
};

void run_replay(const ReplayArgs& a) {
  std::size_t sent = 0, refused = 0;
  for (int round = 0; round < std::max(1, a.loop); ++round) {
    io::PcapReader pcap(a.pcap);
    std::vector<std::uint16_t> ports(a.ports.begin(), a.ports.end());
    pcap.set_port_filter(ports);
    std::map<std::uint16_t, std::unique_ptr<drivers::UdpSender>> senders;  // one per destination port
    drivers::ReplayClock clock(a.speed);
    io::UdpDatagram d;
    while (pcap.next(d)) {
      auto& s = senders[d.dst_port];
      if (!s) s = std::make_unique<drivers::UdpSender>(a.to, d.dst_port);
      clock.wait(d.stamp_ns);
      if (s->send(d.payload.data(), d.payload.size()))
        ++sent;
      else
        ++refused;
    }
  }
  std::fprintf(stderr, "%s: %zu datagrams sent to %s, %zu refused by the kernel\n", a.pcap.c_str(), sent, a.to.c_str(),
               refused);
}

}  // namespace

void add_replay_command(CLI::App& app) {
  auto a = std::make_shared<ReplayArgs>();
  CLI::App* cmd = app.add_subcommand("replay", "Send a capture's UDP datagrams to loopback at its own pace");
  cmd->add_option("--pcap", a->pcap, "capture (pcap or pcapng)")->required();
  cmd->add_option("--to", a->to, "destination, loopback only (127.0.0.0/8)");
  cmd->add_option("--port", a->ports, "only these destination ports (repeatable; default all)");
  cmd->add_option("--speed", a->speed, "factor of real time; 0 = as fast as possible")->check(CLI::NonNegativeNumber);
  cmd->add_option("--loop", a->loop, "play the capture this many times")->check(CLI::PositiveNumber);
  cmd->callback([a] { run_replay(*a); });
}

}  // namespace ndtloc::tools
