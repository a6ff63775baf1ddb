#include "ndtloc/drivers/scan_decoder.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace ndtloc::drivers {

ScanDecoder::ScanDecoder(ScanDecoderOptions options) : options_(std::move(options)), assembler_(options_.cut_azimuth) {
  if (options_.sensor == "ouster" || !options_.metadata.empty()) {
    if (options_.metadata.empty()) throw std::runtime_error("an Ouster source needs its metadata JSON");
    ouster_ = std::make_unique<OusterDecoder>(read_ouster_metadata(options_.metadata));
  } else if (options_.sensor != "auto" && !parse_velodyne_model(options_.sensor)) {
    throw std::runtime_error("sensor '" + options_.sensor + "': not a model ndtloc decodes");
  }
}

ScanDecoder::~ScanDecoder() = default;

std::uint16_t ScanDecoder::lidar_port() const { return ouster_ ? ouster_->metadata().udp_port_lidar : 2368; }

void ScanDecoder::add(std::span<const std::byte> payload, std::int64_t capture_ns, std::vector<SensorScan>& done) {
  ++packets_;
  if (ouster_) {
    frames_.clear();
    const auto e = ouster_->add(payload, frames_);
    if (e != OusterPacketError::kNone) ++skipped_[std::string(to_string(e))];
    for (auto& f : frames_) {
      emit(f, done);
      ouster_->recycle(std::move(f));
    }
    return;
  }
  const auto info = VelodyneDecoder::info(payload);
  if (!info) {
    ++skipped_[std::string(to_string(PacketError::kWrongSize))];
    return;
  }
  if (!velodyne_) {
    const auto model = velodyne_model_for(options_.sensor, info->product_id);
    if (!model) {
      ++skipped_["unknown_product_id"];
      return;
    }
    velodyne_ = std::make_unique<VelodyneDecoder>(
        *model, velodyne_calibration_for(*model, options_.calibration), ReturnSelection::Strongest);
  }
  points_.clear();
  const double hour = velodyne_hour_base(static_cast<double>(capture_ns) * 1e-9, info->top_of_hour_us);
  const auto e = velodyne_->decode(payload, hour, points_);
  if (e != PacketError::kNone) {
    ++skipped_[std::string(to_string(e))];
    return;
  }
  scans_.clear();
  assembler_.add(points_, scans_);
  for (const auto& s : scans_) emit(s, done);
}

void ScanDecoder::reserve(SensorScan& s, std::size_t n) const {
  s.base_frame = options_.to_base.has_value();
  s.points.reserve(n);
  s.dt.reserve(n);
  if (options_.point_fields) s.intensity.reserve(n), s.ring.reserve(n);
}

void ScanDecoder::append(SensorScan& s, const Eigen::Vector3f& p, float dt, float intensity, std::uint16_t ring) const {
  if (options_.to_base) {
    Eigen::Vector3f moved;
    if (!options_.to_base->apply(p, moved)) return;
    s.points.push_back(moved);
  } else {
    s.points.push_back(p);
  }
  s.dt.push_back(dt);
  if (options_.point_fields) s.intensity.push_back(intensity), s.ring.push_back(ring);
}

void ScanDecoder::emit(const Scan& scan, std::vector<SensorScan>& done) {
  if (scan.partial || scan.points.empty()) return;  // a stream's first, cut-short rotation
  SensorScan& s = done.emplace_back();
  s.start = scan.start, s.end = scan.end;
  reserve(s, scan.points.size());
  for (const auto& p : scan.points) {
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z) || p.distance <= 0) continue;
    append(s, {p.x, p.y, p.z}, static_cast<float>(p.stamp - scan.end), p.intensity, p.ring);
  }
  s.sequence = sequence_++;
  s.completed = std::chrono::steady_clock::now();
}

void ScanDecoder::emit(const OusterFrame& f, std::vector<SensorScan>& done) {
  if (f.columns_received < f.width / 2) return;  // too little of a frame to match
  SensorScan& s = done.emplace_back();
  std::uint64_t first = 0, last = 0;
  for (const std::uint64_t t : f.timestamp)
    if (t) first = first ? std::min(first, t) : t, last = std::max(last, t);
  s.start = static_cast<double>(first) * 1e-9, s.end = static_cast<double>(last) * 1e-9;
  reserve(s, f.width * f.height);
  for (std::size_t u = 0; u < f.height; ++u)
    for (std::size_t v = 0; v < f.width; ++v) {
      const std::uint32_t r = f.range[u * f.width + v];
      if (r == 0 || f.timestamp[v] == 0) continue;
      const auto p = ouster_->xyz(u, v, r);
      append(s, {static_cast<float>(p[0]), static_cast<float>(p[1]), static_cast<float>(p[2])},
             static_cast<float>(static_cast<double>(static_cast<std::int64_t>(f.timestamp[v] - last)) * 1e-9),
             f.signal.empty() ? 0.0f : static_cast<float>(f.signal[u * f.width + v]), static_cast<std::uint16_t>(u));
    }
  s.sequence = sequence_++;
  s.completed = std::chrono::steady_clock::now();
}

std::optional<SensorScan> ScanDecoder::flush() {
  std::vector<SensorScan> done;
  if (ouster_) {
    if (auto f = ouster_->flush()) emit(*f, done);
  } else if (auto s = assembler_.flush()) {
    // The end of a capture: keep the last rotation if it is most of one.
    if (s->end - s->start > 0.05) {
      s->partial = false;
      emit(*s, done);
    }
  }
  if (done.empty()) return std::nullopt;
  return std::move(done.front());
}

}  // namespace ndtloc::drivers
