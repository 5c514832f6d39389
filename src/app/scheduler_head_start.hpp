// SchedulerHeadStart: oneTBB's scheduler started on a second thread while a command does its
// serial set-up (reading its input), so that the command's first parallel call finds it running.
//
// oneTBB starts on its first parallel call, on the calling thread and before any body runs: it
// looks for a threading server along the library path, sets up its allocator and creates its
// workers (1.0-1.5 ms on the development VMs); and a virtual CPU idle since the process started
// runs slowly for its first milliseconds there. Begun here, both happen on the other core while
// the caller decodes its image: `patchwork mesh-image` on ref-tile257 measured 0.8-5.8 ms shorter
// as a whole process, its meshing call 1.3-6.6 ms (the Zen 3 development VM).
//
//   SchedulerHeadStart head_start;               // the thread starts the arena
//   const Image img = read_input();              // serial work, in parallel with it
//   head_start.arena().execute([&] { ... });     // waits for the start, then runs in the arena
#pragma once

#include <tbb/task_arena.h>

#include <thread>

namespace patchwork::cli {

class SchedulerHeadStart {
public:
    /// Starts the thread that initialises the arena (one slot a core) and wakes its workers.
    SchedulerHeadStart();
    /// Waits for that thread, also where the work in between threw.
    ~SchedulerHeadStart();
    SchedulerHeadStart(const SchedulerHeadStart&) = delete;
    SchedulerHeadStart& operator=(const SchedulerHeadStart&) = delete;

    /// Waits for the start and returns the arena, for the command's parallel work (execute). If
    /// the start failed (out of memory), the arena initialises itself on the first execute,
    /// which reports the failure on the caller's thread.
    tbb::task_arena& arena();

private:
    tbb::task_arena arena_;
    std::thread starter_;
};

} // namespace patchwork::cli
