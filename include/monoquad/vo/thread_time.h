// CPU time of the calling thread: the VO's stage costs on a shared machine, without the time
// other processes run.
#pragma once

#include <ctime>

namespace monoquad {
namespace vo {

// [s] of the calling thread's CPU time since an arbitrary origin.
inline double threadCpuSeconds() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

}  // namespace vo
}  // namespace monoquad
