// The readers behind open_bag(), one per container.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "ndtloc/io/bag.hpp"

namespace ndtloc::io {

// Which of the summary's topics a filter keeps (an empty filter keeps all).
std::vector<bool> wanted_topics(const BagSummary& summary, const std::vector<std::string>& topics);

std::unique_ptr<BagReader> open_mcap(const std::string& path);
std::unique_ptr<BagReader> open_ros1_bag(const std::string& path);
// rosbag2 sqlite3 files of one bag, in order (the splits of a directory), with what metadata.yaml says.
std::unique_ptr<BagReader> open_sqlite_bag(const std::vector<std::string>& files);

}  // namespace ndtloc::io
