// The server's network on loopback: connections that cost no thread, the deadlines that close
// slow and idle ones, the cap on open connections, pipelining, and the drain on stop. Every
// wait is bounded; the slowest test holds a few hundred sockets for about a second.
#include "support/test_support.hpp"
#include "serve/running_server.hpp"

#include <gtest/gtest.h>
#include <httplib.h>

#include <chrono>
#include <memory>
#include <thread>
#include <vector>

using namespace patchwork;
using test::RawConnection;
using test::RunningServer;

namespace {

const std::string kHealthz = "GET /healthz HTTP/1.1\r\nHost: t\r\n\r\n";

std::string get(const std::string& path, const std::string& extra = {}) {
    return "GET " + path + " HTTP/1.1\r\nHost: t\r\n" + extra + "\r\n";
}

} // namespace

TEST(ServeNetwork, HundredsOfSlowAndIdleClientsHoldNoThreadAndANormalClientIsAnsweredMeanwhile) {
    serve::ServerOptions o = test::server_options();
    o.network.head_timeout_s = 60;  // long: the slow clients must still be there when the normal one asks
    o.network.idle_timeout_s = 60;
    RunningServer s(test::small_world(), o);
    {
        // Warm: the server's threads all exist before counting.
        httplib::Client c("127.0.0.1", s.port);
        ASSERT_TRUE(c.Get(s.tile(6, 33, 31)));
    }
    const int threads_before = test::thread_count();
    constexpr int kEach = 300;
    std::vector<std::unique_ptr<RawConnection>> slow, idle;
    for (int k = 0; k < kEach; ++k) {
        slow.push_back(std::make_unique<RawConnection>(s.port));
        slow.back()->send("GET " + s.tile(6, 33, 31) + " HTTP/1.1\r\nHo");  // half a request, then silence
        idle.push_back(std::make_unique<RawConnection>(s.port));
        idle.back()->send(kHealthz);
    }
    for (auto& c : idle) ASSERT_EQ(test::status_of(c->read_response(10)), 200) << "each idle client was answered once";
    httplib::Client normal("127.0.0.1", s.port);
    normal.set_read_timeout(5, 0);  // the thread-per-connection server took 9.5 s with 128 slow clients
    for (const std::string& path : {std::string("/tileset.json"), s.tile(6, 33, 31), s.tile(6, 32, 31)}) {
        const auto r = normal.Get(path);
        ASSERT_TRUE(r) << path;
        EXPECT_EQ(r->status, 200) << path;
    }
    const auto m = normal.Get("/metrics");
    ASSERT_TRUE(m);
    const size_t at = m->body.find("\npatchwork_open_connections ");
    ASSERT_NE(at, std::string::npos);
    EXPECT_GE(std::stoi(m->body.substr(at + 28)), 2 * kEach + 1) << "every slow and idle connection is still held";
    EXPECT_LE(test::thread_count(), threads_before + 2) << "600 connections, no thread each";
}

TEST(ServeNetwork, AHeadLateForItsDeadlineGets408AndIdleOrSilentConnectionsAreClosed) {
    serve::ServerOptions o = test::server_options();
    o.network.head_timeout_s = 0.3;
    o.network.idle_timeout_s = 0.3;
    RunningServer s(test::small_world(), o);
    RawConnection half(s.port), idle(s.port), silent(s.port);
    half.send("GET /tileset.json HTTP/1.1\r\nHo");
    idle.send(kHealthz);
    EXPECT_EQ(test::status_of(idle.read_response(5)), 200);
    const std::string late = half.read_response(5);
    EXPECT_EQ(test::status_of(late), 408) << late;
    EXPECT_EQ(test::header_of(late, "Connection"), "close");
    EXPECT_TRUE(half.closed_within(5));
    EXPECT_TRUE(idle.closed_within(5)) << "a kept-alive connection with nothing to do is closed";
    EXPECT_EQ(silent.read_for(5), "") << "a connection that never sent a byte is closed without an answer";
}

TEST(ServeNetwork, PipelinedRequestsOnOneConnectionAreAllAnsweredInOrder) {
    RunningServer s(test::small_world(), test::server_options());
    RawConnection c(s.port);
    // A tile that is built (slow) ahead of answers made at once (fast): order still holds.
    c.send(get(s.tile(6, 34, 31)) + get("/tileset.json") + get("/healthz") + get(s.subtree(5, 16, 15)) + get("/nope"));
    const char* types[] = {"model/gltf-binary", "application/json", "text/plain; charset=utf-8", "application/octet-stream",
                           "text/plain; charset=utf-8"};
    const int statuses[] = {200, 200, 200, 200, 404};
    for (int k = 0; k < 5; ++k) {
        const std::string r = c.read_response(30);
        EXPECT_EQ(test::status_of(r), statuses[k]) << k << ": " << r.substr(0, 200);
        EXPECT_EQ(test::header_of(r, "Content-Type"), types[k]) << k;
    }
    EXPECT_EQ(test::body_of(c.read_response(0.2)), "") << "five requests, five answers";
}

TEST(ServeNetwork, PastTheConnectionCapANewConnectionWaitsUntilOneCloses) {
    serve::ServerOptions o = test::server_options();
    o.network.max_connections = 3;
    RunningServer s(test::small_world(), o);
    EXPECT_EQ(s.server.capacity(), 3u);
    std::vector<std::unique_ptr<RawConnection>> held;
    for (int k = 0; k < 3; ++k) {
        held.push_back(std::make_unique<RawConnection>(s.port));
        held.back()->send(kHealthz);
        ASSERT_EQ(test::status_of(held.back()->read_response(5)), 200);
    }
    RawConnection waiting(s.port);  // the kernel's backlog takes it; the server does not, yet
    waiting.send(kHealthz);
    EXPECT_EQ(waiting.read_response(0.5), "") << "a fourth connection is not served while three are open";
    held.pop_back();
    EXPECT_EQ(test::status_of(waiting.read_response(5)), 200) << "served once one closed";
}

TEST(ServeNetwork, StopAnswersTheRequestsAlreadyReadThenReturns) {
    serve::ServerOptions o = test::server_options();
    o.source.threads = 1;
    o.source.builds_per_client = 64;
    auto s = std::make_unique<RunningServer>(test::small_world(), o);
    RawConnection c(s->port);
    // Thirty builds on one thread: most are still waiting when the stop comes.
    std::string requests;
    for (uint64_t x = 0; x < 30; ++x) requests += get(s->tile(6, x, 40));
    c.send(requests);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    s->server.stop();
    for (int k = 0; k < 30; ++k) {
        const std::string r = c.read_response(60);
        ASSERT_EQ(test::status_of(r), 200) << k;
        EXPECT_EQ(test::header_of(r, "Connection"), k == 29 ? "close" : "keep-alive") << k;
    }
    EXPECT_TRUE(c.closed_within(5));
    const int port = s->port;
    s.reset();  // run() returned: the destructor joins its thread
    EXPECT_THROW(RawConnection again(port), std::runtime_error) << "nothing listens after the drain";
}
