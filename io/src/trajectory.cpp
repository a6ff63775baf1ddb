#include "ndtloc/io/trajectory.hpp"

#include <charconv>
#include <cmath>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <vector>

namespace ndtloc::io {
namespace {

std::vector<std::string_view> tokens(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == ',' || line[i] == '\r')) ++i;
    std::size_t j = i;
    while (j < line.size() && line[j] != ' ' && line[j] != '\t' && line[j] != ',' && line[j] != '\r') ++j;
    if (j > i) out.push_back(line.substr(i, j - i));
    i = j;
  }
  return out;
}

template <class Fail>
std::vector<double> parse_numbers(const std::vector<std::string_view>& cols, const Fail& fail) {
  std::vector<double> v(cols.size());
  for (std::size_t k = 0; k < cols.size(); ++k) {
    const auto [end, ec] = std::from_chars(cols[k].data(), cols[k].data() + cols[k].size(), v[k]);
    if (ec != std::errc() || end != cols[k].data() + cols[k].size())
      fail("column " + std::to_string(k + 1) + " '" + std::string(cols[k]) + "' is not a number");
  }
  return v;
}

// Every line with numbers, '#' comments and blank lines passed over: row(numbers, fail).
template <class Row>
void read_rows(const std::string& path, const Row& row) {
  std::ifstream in(path);
  if (!in) throw TrajectoryError(path + ": cannot open");
  std::string line;
  std::size_t number = 0;
  auto fail = [&](const std::string& why) { throw TrajectoryError(path + ":" + std::to_string(number) + ": " + why); };
  while (std::getline(in, line)) {
    ++number;
    if (const std::size_t hash = line.find('#'); hash != std::string::npos) line.resize(hash);
    const auto cols = tokens(line);
    if (!cols.empty()) row(parse_numbers(cols, fail), fail);
  }
}

}  // namespace

std::vector<double> read_times(const std::string& path) {
  std::vector<double> times;
  read_rows(path, [&](const std::vector<double>& v, const auto& fail) {
    if (v.size() != 1) fail(std::to_string(v.size()) + " columns, a time is one number (seconds)");
    if (!std::isfinite(v[0])) fail("the time is not finite");
    if (!times.empty() && v[0] < times.back()) fail("time comes before the previous line's");
    times.push_back(v[0]);
  });
  return times;
}

Trajectory read_kitti_poses(const std::string& path, std::span<const double> times) {
  Trajectory t;
  read_rows(path, [&](const std::vector<double>& v, const auto& fail) {
    if (v.size() != 12) fail(std::to_string(v.size()) + " columns, a KITTI pose is a 3x4 matrix of 12 numbers");
    Eigen::Matrix3d r;
    r << v[0], v[1], v[2], v[4], v[5], v[6], v[8], v[9], v[10];
    if (!r.allFinite() || std::abs(r.determinant() - 1.0) > 0.01) fail("the rotation is not a rotation (determinant " + std::to_string(r.determinant()) + ")");
    StampedPose s;
    const std::size_t i = t.poses.size();
    if (!times.empty() && i >= times.size()) fail("more poses than the " + std::to_string(times.size()) + " times");
    s.t = times.empty() ? static_cast<double>(i) : times[i];
    s.pose.linear() = Eigen::Quaterniond(r).normalized().toRotationMatrix();  // printed rotations are not quite orthonormal
    s.pose.translation() = Eigen::Vector3d(v[3], v[7], v[11]);
    t.poses.push_back(std::move(s));
  });
  if (!times.empty() && t.poses.size() != times.size())
    throw TrajectoryError(path + ": " + std::to_string(t.poses.size()) + " poses for " + std::to_string(times.size()) + " times");
  return t;
}

void write_kitti_poses(const std::string& poses_path, const std::string& times_path, const Trajectory& trajectory) {
  std::ofstream poses(poses_path), times(times_path);
  if (!poses) throw TrajectoryError(poses_path + ": cannot create");
  if (!times) throw TrajectoryError(times_path + ": cannot create");
  char line[512];
  for (const StampedPose& p : trajectory.poses) {
    const Eigen::Matrix<double, 3, 4> m = p.pose.matrix().topRows<3>();
    std::snprintf(line, sizeof line, "%.9f %.9f %.9f %.6f %.9f %.9f %.9f %.6f %.9f %.9f %.9f %.6f\n", m(0, 0), m(0, 1),
                  m(0, 2), m(0, 3), m(1, 0), m(1, 1), m(1, 2), m(1, 3), m(2, 0), m(2, 1), m(2, 2), m(2, 3));
    poses << line;
    std::snprintf(line, sizeof line, "%.9f\n", p.t);
    times << line;
  }
  poses.flush(), times.flush();
  if (!poses) throw TrajectoryError(poses_path + ": cannot write");
  if (!times) throw TrajectoryError(times_path + ": cannot write");
}

PoseFormat parse_pose_format(const std::string& name) {
  if (name == "tum") return PoseFormat::Tum;
  if (name == "kitti") return PoseFormat::Kitti;
  throw TrajectoryError("pose format '" + name + "': tum or kitti");
}

Trajectory read_poses(const std::string& path, PoseFormat format, const std::string& times_path) {
  if (format == PoseFormat::Tum) return read_tum(path);
  return read_kitti_poses(path, times_path.empty() ? std::vector<double>{} : read_times(times_path));
}

Trajectory read_tum(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw TrajectoryError(path + ": cannot open");
  Trajectory t;
  std::string line;
  std::size_t number = 0, columns = 0;
  bool named = false;
  auto fail = [&](const std::string& why) { throw TrajectoryError(path + ":" + std::to_string(number) + ": " + why); };
  while (std::getline(in, line)) {
    ++number;
    const std::size_t hash = line.find('#');
    if (hash != std::string::npos) {
      // "# t x y z qx qy qz qw a b": names the extra columns (once, before the first pose).
      const auto header = tokens(std::string_view(line).substr(hash + 1));
      if (!named && t.poses.empty() && header.size() >= 8 && header[0] == "t" && header[7] == "qw") {
        for (std::size_t k = 8; k < header.size(); ++k) t.extra_names.emplace_back(header[k]);
        named = true;
      }
      line.resize(hash);
    }
    const auto cols = tokens(line);
    if (cols.empty()) continue;
    if (cols.size() < 8) fail(std::to_string(cols.size()) + " columns, a pose needs 8 (t x y z qx qy qz qw)");
    if (columns == 0) {
      columns = cols.size();
      if (!named)
        for (std::size_t k = 8; k < columns; ++k) t.extra_names.push_back("column_" + std::to_string(k + 1));
      else if (t.extra_names.size() != columns - 8)
        fail(std::to_string(columns) + " columns, but the header names " + std::to_string(8 + t.extra_names.size()));
    } else if (cols.size() != columns) {
      fail(std::to_string(cols.size()) + " columns, the lines before have " + std::to_string(columns));
    }
    const std::vector<double> v = parse_numbers(cols, fail);
    Eigen::Quaterniond q(v[7], v[4], v[5], v[6]);
    if (!(q.norm() > 1e-9)) fail("the quaternion is zero");
    StampedPose s;
    s.t = v[0];
    if (!t.poses.empty() && s.t < t.poses.back().t)
      fail("time " + std::string(cols[0]) + " comes before the previous line's");
    s.pose.translation() = Eigen::Vector3d(v[1], v[2], v[3]);
    s.pose.linear() = q.normalized().toRotationMatrix();
    s.extra.assign(v.begin() + 8, v.end());
    t.poses.push_back(std::move(s));
  }
  return t;
}

namespace {

std::string header_line(const std::vector<std::string>& extra_names) {
  std::string h = "# t x y z qx qy qz qw";
  for (const auto& n : extra_names) h += ' ' + n;
  return h + '\n';
}

// One line into `buf` (no allocation): its length, or 0 when it did not fit.
std::size_t format_line(char* buf, std::size_t size, double t, const Eigen::Isometry3d& pose, std::span<const double> extra) {
  const Eigen::Quaterniond q(pose.linear());
  const Eigen::Vector3d p = pose.translation();
  int n = std::snprintf(buf, size, "%.9f %.6f %.6f %.6f %.9f %.9f %.9f %.9f", t, p.x(), p.y(), p.z(), q.x(), q.y(), q.z(),
                        q.w());
  for (double x : extra) {
    if (n < 0 || static_cast<std::size_t>(n) >= size) return 0;
    n += std::snprintf(buf + n, size - static_cast<std::size_t>(n), " %.6g", x);
  }
  if (n < 0 || static_cast<std::size_t>(n) + 1 >= size) return 0;
  buf[n++] = '\n';
  buf[n] = '\0';
  return static_cast<std::size_t>(n);
}

std::string pose_line(const StampedPose& s) {
  std::string line(64 + 32 * s.extra.size() + 160, '\0');
  line.resize(format_line(line.data(), line.size(), s.t, s.pose, s.extra));
  return line;
}

}  // namespace

void write_tum(const std::string& path, const Trajectory& t) {
  std::ofstream out(path);
  if (!out) throw TrajectoryError(path + ": cannot write");
  out << header_line(t.extra_names);
  for (const StampedPose& s : t.poses) out << pose_line(s);
  if (!out) throw TrajectoryError(path + ": write failed");
}

TumWriter::TumWriter(const std::string& path, std::vector<std::string> extra_names)
    : path_(path), header_(header_line(extra_names)) {
  file_ = std::fopen(path.c_str(), "w");
  if (!file_) throw TrajectoryError(path + ": cannot write: " + std::strerror(errno));
  header_written_ = put(header_.data(), header_.size());
}

TumWriter::~TumWriter() {
  if (file_) std::fclose(file_);
}

TumWriter::TumWriter(TumWriter&& o) noexcept
    : path_(std::move(o.path_)),
      header_(std::move(o.header_)),
      header_written_(o.header_written_),
      file_(o.file_),
      written_(o.written_),
      lost_(o.lost_),
      error_(o.error_) {
  o.file_ = nullptr;
}

TumWriter& TumWriter::operator=(TumWriter&& o) noexcept {
  if (this != &o) {
    if (file_) std::fclose(file_);
    path_ = std::move(o.path_), header_ = std::move(o.header_), header_written_ = o.header_written_;
    file_ = o.file_, written_ = o.written_, lost_ = o.lost_, error_ = o.error_;
    o.file_ = nullptr;
  }
  return *this;
}

// Flushed per line: a daemon stopped hard keeps every pose it reported. A failed write leaves the
// stream's error flag set, cleared so that the next line is tried again.
bool TumWriter::put(const char* text, std::size_t n) {
  if (std::fwrite(text, 1, n, file_) == n && std::fflush(file_) == 0) return true;
  error_ = errno;
  std::clearerr(file_);
  return false;
}

void TumWriter::write(const StampedPose& pose) { write(pose.t, pose.pose, pose.extra); }

void TumWriter::write(double t, const Eigen::Isometry3d& pose, std::span<const double> extra) {
  if (!try_write(t, pose, extra)) throw TrajectoryError(path_ + ": write failed: " + std::strerror(error_));
}

bool TumWriter::try_write(double t, const Eigen::Isometry3d& pose, std::span<const double> extra) {
  char line[1024];
  const std::size_t n = format_line(line, sizeof line, t, pose, extra);
  if (n == 0) throw TrajectoryError(path_ + ": a pose with " + std::to_string(extra.size()) + " extra columns is too long a line");
  if (!header_written_) header_written_ = put(header_.data(), header_.size());
  if (header_written_ && put(line, n)) {
    ++written_;
    return true;
  }
  ++lost_;
  return false;
}

}  // namespace ndtloc::io
