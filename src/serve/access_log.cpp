#include "serve/access_log.hpp"

#include "patchwork/error.hpp"

#include <cerrno>
#include <chrono>
#include <cstring>
#include <ctime>

namespace patchwork::serve {

namespace {

// A request target may hold anything a client sent: control bytes and spaces are escaped so that
// a line stays one line of space-separated fields.
void append_escaped(std::string& out, std::string_view s) {
    static const char hex[] = "0123456789ABCDEF";
    for (unsigned char c : s) {
        if (c <= 0x20 || c >= 0x7f || c == '"' || c == '\\') {
            out += '%';
            out += hex[c >> 4];
            out += hex[c & 15];
        } else {
            out += static_cast<char>(c);
        }
    }
}

} // namespace

AccessLog::AccessLog(const std::string& path) {
    if (path == "-") {
        file_ = stdout;
    } else {
        file_ = std::fopen(path.c_str(), "a");
        if (!file_) throw Error("cannot open the access log '" + path + "' for writing: " + std::strerror(errno));
        own_ = true;
    }
    flusher_ = std::thread([this] { flush_loop(); });
}

AccessLog::~AccessLog() {
    {
        std::lock_guard lock(mutex_);
        stopping_ = true;
        wake_.notify_one();
    }
    flusher_.join();
    if (own_) std::fclose(file_);
}

void AccessLog::write(std::string_view client, std::string_view method, std::string_view target, int status, size_t bytes, double ms) {
    const auto now = std::chrono::system_clock::now();
    const std::time_t t = std::chrono::system_clock::to_time_t(now);
    const auto milli = std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()).count() % 1000;
    std::tm utc{};
    gmtime_r(&t, &utc);
    char stamp[64];
    std::snprintf(stamp, sizeof stamp, "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", utc.tm_year + 1900, utc.tm_mon + 1, utc.tm_mday, utc.tm_hour,
                  utc.tm_min, utc.tm_sec, static_cast<int>(milli));
    std::string line = stamp;
    line += ' ';
    append_escaped(line, client);
    line += ' ';
    append_escaped(line, method);
    line += ' ';
    append_escaped(line, target);
    char tail[64];
    std::snprintf(tail, sizeof tail, " %d %zu %.3f\n", status, bytes, ms);
    line += tail;
    std::lock_guard lock(mutex_);
    pending_ += line;
}

void AccessLog::flush_loop() {
    std::unique_lock lock(mutex_);
    for (;;) {
        wake_.wait_for(lock, std::chrono::milliseconds(500), [&] { return stopping_; });
        std::string out;
        out.swap(pending_);
        const bool last = stopping_;
        lock.unlock();
        if (!out.empty()) {
            std::fwrite(out.data(), 1, out.size(), file_);
            std::fflush(file_);
        }
        if (last) return;
        lock.lock();
    }
}

} // namespace patchwork::serve
