// `ndtloc decode`: LiDAR packets of a capture -> one PCD (or CSV) per assembled rotation.
#include <cstdio>
#include <filesystem>
#include <limits>
#include <fstream>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "commands.hpp"
#include "json.hpp"
#include "ndtloc/core/point_cloud.hpp"
#include "ndtloc/drivers/ouster.hpp"
#include "ndtloc/drivers/scan_assembler.hpp"
#include "ndtloc/drivers/velodyne.hpp"
#include "ndtloc/io/pcap.hpp"
#include "ndtloc/io/pcd.hpp"

namespace ndtloc::tools {
namespace {

struct DecodeArgs {
  std::string pcap, sensor = "auto", calibration, metadata, returns = "dual", out, format = "pcd", azimuth = "per-firing";
  bool destagger = false;
  double cut = 0.0;
  int port = 2368;
  bool json = false;
};

// What a decode run reports, as text or as the --json object.
struct DecodeSummary {
  std::string pcap, sensor = "none", return_mode = "strongest", profile;
  std::size_t packets = 0;
  std::vector<std::size_t> points_per_frame;
  std::map<std::string, std::size_t> skipped;
};

void print_summary(const DecodeSummary& s, bool json) {
  if (json) {
    Json j;
    j.begin_object().field("frames", s.points_per_frame.size()).key("points_per_frame").begin_array();
    for (auto n : s.points_per_frame) j.value(n);
    j.end_array().field("packets", s.packets).key("skipped_packets").begin_object();
    for (const auto& [reason, n] : s.skipped) j.field(reason, n);
    j.end_object().field("sensor", s.sensor);
    if (!s.profile.empty()) j.field("profile", s.profile);
    j.field("return_mode", s.return_mode).end_object();
    std::printf("%s\n", j.str().c_str());
    return;
  }
  std::printf("%s: %zu packets, sensor %s%s%s, %s return, %zu frames\n", s.pcap.c_str(), s.packets, s.sensor.c_str(),
              s.profile.empty() ? "" : " ", s.profile.c_str(), s.return_mode.c_str(), s.points_per_frame.size());
  for (std::size_t i = 0; i < s.points_per_frame.size(); ++i)
    std::printf("  frame %zu: %zu points\n", i, s.points_per_frame[i]);
  for (const auto& [reason, n] : s.skipped) std::printf("  skipped %zu packets: %s\n", n, reason.c_str());
}

PointCloud to_cloud(const drivers::Scan& scan) {
  PointCloud c({{"x", ScalarType::Float32, 1},
                {"y", ScalarType::Float32, 1},
                {"z", ScalarType::Float32, 1},
                {"intensity", ScalarType::Float32, 1},
                {"ring", ScalarType::UInt16, 1},
                {"time", ScalarType::Float32, 1}},
               scan.points.size());
  auto x = c.column<float>("x"), y = c.column<float>("y"), z = c.column<float>("z"), in = c.column<float>("intensity");
  auto ring = c.column<std::uint16_t>("ring");
  auto t = c.column<float>("time");
  for (std::size_t i = 0; i < scan.points.size(); ++i) {
    const auto& p = scan.points[i];
    x[i] = p.x, y[i] = p.y, z[i] = p.z, in[i] = p.intensity, ring[i] = p.ring;
    t[i] = static_cast<float>(p.stamp - scan.start);
  }
  return c;
}

void write_csv(const std::string& path, const drivers::Scan& scan) {
  std::ofstream f(path);
  if (!f) throw std::runtime_error(path + ": cannot open for writing");
  f << "x,y,z,intensity,ring,time\n";
  char line[160];
  for (const auto& p : scan.points) {
    std::snprintf(line, sizeof line, "%.6g,%.6g,%.6g,%g,%u,%.9g\n", p.x, p.y, p.z, p.intensity, p.ring,
                  p.stamp - scan.start);
    f << line;
  }
}

// An organized cloud (height = pixels per column, width = columns), zero ranges as NaN points.
PointCloud ouster_cloud(const drivers::OusterDecoder& dec, const drivers::OusterFrame& f, bool destagger) {
  const std::size_t h = f.height, w = f.width;
  PointCloud c({{"x", ScalarType::Float32, 1},
                {"y", ScalarType::Float32, 1},
                {"z", ScalarType::Float32, 1},
                {"intensity", ScalarType::Float32, 1},
                {"ring", ScalarType::UInt16, 1},
                {"time", ScalarType::Float32, 1},
                {"range", ScalarType::UInt32, 1},
                {"reflectivity", ScalarType::UInt16, 1},
                {"signal", ScalarType::UInt16, 1},
                {"near_ir", ScalarType::UInt16, 1}},
               w, h);
  auto x = c.column<float>("x"), y = c.column<float>("y"), z = c.column<float>("z"), in = c.column<float>("intensity");
  auto ring = c.column<std::uint16_t>("ring"), refl = c.column<std::uint16_t>("reflectivity");
  auto sig = c.column<std::uint16_t>("signal"), nir = c.column<std::uint16_t>("near_ir");
  auto t = c.column<float>("time");
  auto range = c.column<std::uint32_t>("range");
  std::uint64_t t0 = 0;
  for (std::size_t v = 0; v < w; ++v)
    if (f.timestamp[v] != 0 && (t0 == 0 || f.timestamp[v] < t0)) t0 = f.timestamp[v];
  for (std::size_t u = 0; u < h; ++u)
    for (std::size_t v = 0; v < w; ++v) {
      const std::size_t src = u * w + v;
      const std::size_t dst = u * w + (destagger ? dec.metadata().destaggered_column(u, v) : v);
      const std::uint32_t r = f.range[src];
      const auto p = dec.xyz(u, v, r);
      const float nan = std::numeric_limits<float>::quiet_NaN();
      x[dst] = r ? static_cast<float>(p[0]) : nan;
      y[dst] = r ? static_cast<float>(p[1]) : nan;
      z[dst] = r ? static_cast<float>(p[2]) : nan;
      in[dst] = f.signal[src];
      ring[dst] = static_cast<std::uint16_t>(u);
      t[dst] = f.timestamp[v] ? static_cast<float>(static_cast<double>(f.timestamp[v] - t0) * 1e-9) : 0.f;
      range[dst] = r;
      refl[dst] = f.reflectivity[src];
      sig[dst] = f.signal[src];
      nir[dst] = f.near_ir[src];
    }
  return c;
}

void run_ouster(const DecodeArgs& a) {
  const auto meta = drivers::read_ouster_metadata(a.metadata);
  drivers::OusterDecoder dec(meta);
  io::PcapReader pcap(a.pcap);
  pcap.set_port_filter({a.port == 2368 ? meta.udp_port_lidar : static_cast<std::uint16_t>(a.port)});
  DecodeSummary summary;
  summary.pcap = a.pcap;
  summary.sensor = "ouster";
  summary.profile = meta.unsupported_profile.empty() ? std::string(to_string(meta.profile)) : meta.unsupported_profile;
  summary.return_mode = meta.profile == drivers::OusterProfile::Rng19Rfl8Sig16Nir16Dual ? "dual" : "strongest";
  std::vector<drivers::OusterFrame> frames;
  if (!a.out.empty()) std::filesystem::create_directories(a.out);
  auto emit = [&](drivers::OusterFrame& f) {
    const PointCloud cloud = ouster_cloud(dec, f, a.destagger);
    if (!a.out.empty()) {
      char name[64];
      std::snprintf(name, sizeof name, "frame_%06zu.pcd", summary.points_per_frame.size());
      io::write_pcd((std::filesystem::path(a.out) / name).string(), cloud, io::PcdData::Binary);
    }
    summary.points_per_frame.push_back(cloud.size() - count_non_finite(cloud));  // points with a return
    dec.recycle(std::move(f));
  };
  io::UdpDatagram d;
  while (pcap.next(d)) {
    ++summary.packets;
    frames.clear();
    const auto e = dec.add(d.payload, frames);
    if (e != drivers::OusterPacketError::kNone) ++summary.skipped[std::string(to_string(e))];
    for (auto& f : frames) emit(f);
  }
  if (auto f = dec.flush()) emit(*f);
  print_summary(summary, a.json);
}

void run_decode(const DecodeArgs& a) {
  if (a.sensor == "ouster" || !a.metadata.empty()) {
    if (a.metadata.empty()) throw std::runtime_error("--sensor ouster needs --metadata M.json");
    if (a.format != "pcd") throw std::runtime_error("Ouster frames are written as organized PCD only");
    return run_ouster(a);
  }
  io::PcapReader pcap(a.pcap);
  pcap.set_port_filter({static_cast<std::uint16_t>(a.port)});
  const auto returns = drivers::parse_return_selection(a.returns);
  std::unique_ptr<drivers::VelodyneDecoder> decoder;
  drivers::ScanAssembler assembler(a.cut);
  std::vector<drivers::Scan> scans;
  std::vector<drivers::LidarPoint> points;
  DecodeSummary summary;
  summary.pcap = a.pcap;
  if (!a.out.empty()) std::filesystem::create_directories(a.out);
  auto emit = [&](drivers::Scan& scan) {
    if (!a.out.empty()) {
      char name[64];
      std::snprintf(name, sizeof name, "frame_%06zu.%s", summary.points_per_frame.size(), a.format.c_str());
      const std::string path = (std::filesystem::path(a.out) / name).string();
      if (a.format == "csv")
        write_csv(path, scan);
      else
        io::write_pcd(path, to_cloud(scan), io::PcdData::Binary);
    }
    summary.points_per_frame.push_back(scan.points.size());
  };

  io::UdpDatagram d;
  while (pcap.next(d)) {
    ++summary.packets;
    const auto info = drivers::VelodyneDecoder::info(d.payload);
    if (!info) {
      ++summary.skipped[std::string(to_string(drivers::PacketError::kWrongSize))];
      continue;
    }
    if (!decoder) {
      const auto model = drivers::velodyne_model_for(a.sensor, info->product_id);
      if (!model) {
        char id[8];
        std::snprintf(id, sizeof id, "0x%02x", info->product_id);
        throw std::runtime_error(a.pcap + ": product id " + id + " is not a model ndtloc decodes; name it with --sensor");
      }
      decoder = std::make_unique<drivers::VelodyneDecoder>(
          *model, drivers::velodyne_calibration_for(*model, a.calibration), *returns,
          a.azimuth == "nebula" ? drivers::AzimuthModel::Nebula : drivers::AzimuthModel::PerFiring);
    }
    points.clear();
    const double hour = drivers::velodyne_hour_base(static_cast<double>(d.stamp_ns) * 1e-9, info->top_of_hour_us);
    const auto error = decoder->decode(d.payload, hour, points);
    if (error != drivers::PacketError::kNone) {
      ++summary.skipped[std::string(to_string(error))];
      continue;
    }
    scans.clear();
    assembler.add(points, scans);
    for (auto& s : scans) emit(s);
  }
  if (auto last = assembler.flush()) emit(*last);
  if (decoder) {
    summary.sensor = std::string(to_string(decoder->model()));
    summary.return_mode = std::string(decoder->return_mode());
  }
  print_summary(summary, a.json);
}

}  // namespace

void add_decode_command(CLI::App& app) {
  auto a = std::make_shared<DecodeArgs>();
  CLI::App* cmd = app.add_subcommand("decode", "Decode LiDAR packets of a capture into one cloud per rotation");
  cmd->add_option("--pcap", a->pcap, "capture (pcap or pcapng)")->required();
  cmd->add_option("--sensor", a->sensor, "model, or auto from the packets")
      ->check(CLI::IsMember({"auto", "vlp16", "vlp16hires", "vlp32c", "hdl32e", "hdl64e_s2", "hdl64e_s3", "vls128", "ouster"}));
  cmd->add_option("--metadata", a->metadata, "Ouster sensor metadata JSON");
  cmd->add_flag("--destagger", a->destagger, "Ouster: destagger the organized frames");
  cmd->add_option("--calibration", a->calibration, "calibration: YAML (ROS velodyne / nebula) or VeloView XML");
  cmd->add_option("--return", a->returns, "which echoes of dual-return packets")
      ->check(CLI::IsMember({"strongest", "last", "dual"}));
  cmd->add_option("--cut", a->cut, "azimuth (degrees) where a rotation ends");
  cmd->add_option("--azimuth", a->azimuth, "per-firing (the sensor's truth) or nebula (to reproduce its clouds)")
      ->check(CLI::IsMember({"per-firing", "nebula"}));
  cmd->add_option("--port", a->port, "UDP data port (default 2368, Ouster 7502)");
  cmd->add_option("--out", a->out, "directory for frame_NNNNNN files");
  cmd->add_option("--format", a->format, "file format")->check(CLI::IsMember({"pcd", "csv"}));
  cmd->add_flag("--json", a->json, "print a JSON summary");
  cmd->callback([a] { run_decode(*a); });
}

}  // namespace ndtloc::tools
