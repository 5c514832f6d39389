// The access log of `patchwork serve` (--access-log): one line a request,
//
//   2026-12-23T20:16:22.123Z 127.0.0.1 GET /tiles/9/256/255.glb 200 25611 1.234
//
// the time it was answered (UTC, milliseconds), the client (the connection's address, or the
// address a trusted proxy forwarded), the method, the path as sent, the status, the body bytes
// and the milliseconds from reading the request to answering it. Lines go to a buffer flushed
// every half second (and at the end), so logging costs the event loop a copy, not a write.
#pragma once

#include <condition_variable>
#include <cstdio>
#include <mutex>
#include <string>
#include <string_view>
#include <thread>

namespace patchwork::serve {

class AccessLog {
public:
    /// "-" logs to stdout; any other path is appended to (created if missing). Throws
    /// patchwork::Error naming the path when it cannot be opened for writing.
    explicit AccessLog(const std::string& path);
    ~AccessLog();
    AccessLog(const AccessLog&) = delete;
    AccessLog& operator=(const AccessLog&) = delete;

    void write(std::string_view client, std::string_view method, std::string_view target, int status, size_t bytes, double ms);

private:
    void flush_loop();
    FILE* file_ = nullptr;
    bool own_ = false;
    std::mutex mutex_;
    std::condition_variable wake_;
    std::string pending_;
    bool stopping_ = false;
    std::thread flusher_;
};

} // namespace patchwork::serve
