// SIGINT and SIGTERM as a flag that long-running commands poll, so they stop cleanly (flushing
// files, printing their summary) instead of dying mid-write.
#pragma once

#include <atomic>

namespace ndtloc::runtime {

std::atomic<bool>& stop_requested();
void install_stop_handlers();

}  // namespace ndtloc::runtime
