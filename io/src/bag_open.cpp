// open_bag(): which container a path is (by magic bytes), and rosbag2 directories of split files.
#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>

#include <yaml-cpp/yaml.h>

#include "bag_readers.hpp"
#include "mcap_format.hpp"

namespace ndtloc::io {
namespace {

namespace fs = std::filesystem;

enum class Container { Mcap, Ros1, Sqlite, Unknown };

Container sniff(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw BagError(path + ": cannot open");
  char head[16] = {};
  in.read(head, sizeof head);
  if (std::memcmp(head, mcap::kMagic.data(), mcap::kMagic.size()) == 0) return Container::Mcap;
  if (std::memcmp(head, "#ROSBAG V2.0", 12) == 0) return Container::Ros1;
  if (std::memcmp(head, "SQLite format 3", 16) == 0) return Container::Sqlite;
  if (std::memcmp(head, "#ROSBAG V", 9) == 0) throw BagError(path + ": byte 0: a ROS 1 bag of another version than 2.0 (" + std::string(head, 12) + ")");
  return Container::Unknown;
}

// Several files of one recording (a split rosbag2 MCAP bag), one after the other; topics merged by name.
class SequenceReader final : public BagReader {
 public:
  explicit SequenceReader(std::vector<std::unique_ptr<BagReader>> parts) : parts_(std::move(parts)) {
    bool first = true;
    for (const auto& p : parts_) {
      const BagSummary& s = p->summary();
      if (summary_.storage.empty()) summary_.storage = s.storage;
      summary_.files.insert(summary_.files.end(), s.files.begin(), s.files.end());
      summary_.warnings.insert(summary_.warnings.end(), s.warnings.begin(), s.warnings.end());
      summary_.bytes += s.bytes;
      auto& map = topic_maps_.emplace_back();
      for (const BagTopic& t : s.topics) {
        int i = summary_.topic_index(t.name);
        if (i < 0) {
          i = static_cast<int>(summary_.topics.size());
          summary_.topics.push_back(t);
          summary_.topics.back().count = 0;
        }
        summary_.topics[static_cast<std::size_t>(i)].count += t.count;
        map.push_back(static_cast<std::uint32_t>(i));
      }
      summary_.messages += s.messages;
      if (s.messages > 0) {
        summary_.start_ns = first ? s.start_ns : std::min(summary_.start_ns, s.start_ns);
        summary_.end_ns = first ? s.end_ns : std::max(summary_.end_ns, s.end_ns);
        first = false;
      }
    }
  }
  const BagSummary& summary() const override { return summary_; }
  void set_topic_filter(const std::vector<std::string>& topics) override {
    for (auto& p : parts_) p->set_topic_filter(topics);
  }
  bool next(BagMessage& out) override {
    for (; current_ < parts_.size(); ++current_)
      if (parts_[current_]->next(out)) {
        out.topic = topic_maps_[current_][out.topic];
        return true;
      }
    return false;
  }

 private:
  std::vector<std::unique_ptr<BagReader>> parts_;
  std::vector<std::vector<std::uint32_t>> topic_maps_;
  BagSummary summary_;
  std::size_t current_ = 0;
};

std::unique_ptr<BagReader> open_files(const std::vector<std::string>& files, const std::string& what) {
  if (files.empty()) throw BagError(what + ": no recording files (.db3, .mcap, .bag) in it");
  const Container kind = sniff(files.front());
  for (const auto& f : files)
    if (sniff(f) != kind) throw BagError(what + ": files of different containers (" + files.front() + ", " + f + ")");
  switch (kind) {
    case Container::Sqlite: return open_sqlite_bag(files);
    case Container::Mcap:
    case Container::Ros1: {
      if (files.size() == 1) return kind == Container::Mcap ? open_mcap(files[0]) : open_ros1_bag(files[0]);
      std::vector<std::unique_ptr<BagReader>> parts;
      for (const auto& f : files) parts.push_back(kind == Container::Mcap ? open_mcap(f) : open_ros1_bag(f));
      return std::make_unique<SequenceReader>(std::move(parts));
    }
    case Container::Unknown: break;
  }
  throw BagError(files.front() + ": byte 0: not a recording ndtloc reads (no MCAP, ROS 1 bag v2.0 or SQLite magic)");
}

// The files of a rosbag2 directory: as metadata.yaml lists them, or every .db3/.mcap in name order.
std::vector<std::string> directory_files(const fs::path& dir) {
  std::vector<std::string> files;
  const fs::path meta = dir / "metadata.yaml";
  if (fs::exists(meta)) {
    try {
      const YAML::Node info = YAML::LoadFile(meta.string())["rosbag2_bagfile_information"];
      for (const auto& f : info["relative_file_paths"]) files.push_back((dir / f.as<std::string>()).string());
    } catch (const YAML::Exception& e) {
      throw BagError(meta.string() + ": " + e.what());
    }
    for (const auto& f : files)
      if (!fs::exists(f)) throw BagError(meta.string() + ": lists " + f + ", which is not there");
    if (!files.empty()) return files;
  }
  for (const auto& e : fs::directory_iterator(dir)) {
    const auto ext = e.path().extension();
    if (e.is_regular_file() && (ext == ".db3" || ext == ".mcap" || ext == ".bag")) files.push_back(e.path().string());
  }
  std::sort(files.begin(), files.end());
  return files;
}

}  // namespace

std::vector<bool> wanted_topics(const BagSummary& summary, const std::vector<std::string>& topics) {
  std::vector<bool> wanted(summary.topics.size());
  for (std::size_t i = 0; i < wanted.size(); ++i)
    wanted[i] = topics.empty() || std::find(topics.begin(), topics.end(), summary.topics[i].name) != topics.end();
  return wanted;
}

int BagSummary::topic_index(const std::string& name) const {
  for (std::size_t i = 0; i < topics.size(); ++i)
    if (topics[i].name == name) return static_cast<int>(i);
  return -1;
}

std::string ros2_type_name(const std::string& type) {
  const auto slash = type.find('/');
  if (slash == std::string::npos || type.find('/', slash + 1) != std::string::npos) return type;
  return type.substr(0, slash) + "/msg/" + type.substr(slash + 1);
}

std::unique_ptr<BagReader> open_bag(const std::string& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) return open_files(directory_files(path), path);
  if (!fs::exists(path, ec)) throw BagError(path + ": no such file or directory");
  return open_files({path}, path);
}

}  // namespace ndtloc::io
