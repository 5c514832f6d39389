// serve_load: many concurrent HTTP clients against a running `patchwork serve`, for
// bench/serve_bench.sh. Each client keeps one keep-alive connection and asks for tile paths
// (one per line of --paths), retrying a 503 or 429 after a short pause as a client
// honouring Retry-After would; it times every answered request.
//
//   serve_load --port N --paths FILE [--clients 64] [--rounds R] [--split]
//
// Without --split every client asks for every path R times, starting at its own offset (so
// the same tile is asked for by many clients at once); with --split the paths are dealt out
// among the clients and each asked for once (every request a different tile: uncached
// generation). Prints one JSON object: requests, 200s, 503s, errors, seconds, tiles/s, the
// 200s' latency percentiles in ms, and the CPU the clients themselves used (on a small machine
// they compete with the server for it).
#include <httplib.h>

#include <sys/resource.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

int main(int argc, char** argv) {
    int port = 0, clients = 64, rounds = 1;
    bool split = false;
    std::string paths_file;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        const auto value = [&]() -> std::string {
            if (i + 1 >= argc) {
                std::fprintf(stderr, "serve_load: %s needs a value\n", a.c_str());
                std::exit(2);
            }
            return argv[++i];
        };
        if (a == "--port") port = std::atoi(value().c_str());
        else if (a == "--clients") clients = std::atoi(value().c_str());
        else if (a == "--rounds") rounds = std::atoi(value().c_str());
        else if (a == "--paths") paths_file = value();
        else if (a == "--split") split = true;
        else {
            std::fprintf(stderr, "usage: serve_load --port N --paths FILE [--clients 64] [--rounds R] [--split]\n");
            return 2;
        }
    }
    std::vector<std::string> paths;
    std::ifstream in(paths_file);
    for (std::string line; std::getline(in, line);)
        if (!line.empty()) paths.push_back(line);
    if (port <= 0 || clients <= 0 || rounds <= 0 || paths.empty()) {
        std::fprintf(stderr, "serve_load: need --port, --paths with at least one path, positive --clients and --rounds\n");
        return 2;
    }

    using Clock = std::chrono::steady_clock;
    std::atomic<long> ok{0}, busy{0}, errors{0};
    std::mutex m;
    std::vector<double> latencies_ms;
    const auto start = Clock::now();
    std::vector<std::thread> threads;
    for (int k = 0; k < clients; ++k)
        threads.emplace_back([&, k] {
            httplib::Client c("127.0.0.1", port);
            c.set_keep_alive(true);
            c.set_tcp_nodelay(true);
            c.set_read_timeout(120, 0);
            std::vector<std::string> mine;
            if (split) {
                for (size_t n = static_cast<size_t>(k); n < paths.size(); n += static_cast<size_t>(clients)) mine.push_back(paths[n]);
            } else {
                for (int r = 0; r < rounds; ++r)
                    for (size_t n = 0; n < paths.size(); ++n) mine.push_back(paths[(n + static_cast<size_t>(k) * 7) % paths.size()]);
            }
            std::vector<double> local;
            for (const std::string& p : mine)
                for (;;) {
                    const auto t0 = Clock::now();
                    auto res = c.Get(p);
                    if (!res || (res->status != 200 && res->status != 503 && res->status != 429)) {
                        ++errors;
                        break;
                    }
                    if (res->status == 503 || res->status == 429) {
                        ++busy;
                        std::this_thread::sleep_for(std::chrono::milliseconds(5));
                        continue;
                    }
                    local.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
                    ++ok;
                    break;
                }
            std::lock_guard lock(m);
            latencies_ms.insert(latencies_ms.end(), local.begin(), local.end());
        });
    for (std::thread& t : threads) t.join();
    const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
    std::sort(latencies_ms.begin(), latencies_ms.end());
    const auto pct = [&](double q) {
        return latencies_ms.empty() ? 0.0 : latencies_ms[std::min(latencies_ms.size() - 1, static_cast<size_t>(q * static_cast<double>(latencies_ms.size())))];
    };
    rusage usage{};
    getrusage(RUSAGE_SELF, &usage);
    const double cpu_s = static_cast<double>(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
                         1e-6 * static_cast<double>(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
    std::printf("{\"clients\": %d, \"requests\": %ld, \"ok\": %ld, \"retried_503_429\": %ld, \"errors\": %ld, \"seconds\": %.3f, "
                "\"tiles_per_s\": %.1f, \"p50_ms\": %.3f, \"p99_ms\": %.3f, \"max_ms\": %.3f, \"client_cpu_s\": %.2f}\n",
                clients, ok.load() + busy.load() + errors.load(), ok.load(), busy.load(), errors.load(), seconds,
                static_cast<double>(ok.load()) / seconds, pct(0.50), pct(0.99), latencies_ms.empty() ? 0.0 : latencies_ms.back(), cpu_s);
    return errors.load() ? 1 : 0;
}
