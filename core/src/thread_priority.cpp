#include "ndtloc/core/thread_priority.hpp"

#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

namespace ndtloc {

bool lower_this_thread_priority(int nice) {
  // On Linux a thread id names one thread to setpriority (POSIX would lower the whole process).
  return ::setpriority(PRIO_PROCESS, static_cast<id_t>(::syscall(SYS_gettid)), nice) == 0;
}

}  // namespace ndtloc
