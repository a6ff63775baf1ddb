// The calling thread below the matcher: background work (the re-localization search, the tile
// loader, the viewer) at nice 10, about a tenth of a core against one normal thread, so that no scan
// waits behind work that is not its own. Not SCHED_IDLE: on a machine others keep busy (a
// perception stack, a compile) an idle-class thread gets almost nothing and the work never ends.
#pragma once

namespace ndtloc {

inline constexpr int kBackgroundNice = 10;

// False when the system refused (the thread keeps its priority).
bool lower_this_thread_priority(int nice = kBackgroundNice);

}  // namespace ndtloc
