#include "app/scheduler_head_start.hpp"

#include <tbb/parallel_for.h>

namespace patchwork::cli {

SchedulerHeadStart::SchedulerHeadStart()
    : starter_([this] {
          // An exception must not leave the thread (that terminates the process); a start that
          // failed is retried, and reported, by the caller's first execute.
          try {
              arena_.initialize();
              // A body per core: the workers are created and woken now, not at the first call.
              const int slots = arena_.max_concurrency();
              arena_.execute([slots] { tbb::parallel_for(0, slots, [](int) {}); });
          } catch (...) {
          }
      }) {}

SchedulerHeadStart::~SchedulerHeadStart() {
    if (starter_.joinable()) starter_.join();
}

tbb::task_arena& SchedulerHeadStart::arena() {
    if (starter_.joinable()) starter_.join();
    return arena_;
}

} // namespace patchwork::cli
