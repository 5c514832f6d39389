// HttpListener: `patchwork serve`'s sockets, event-driven (Boost.Asio), so that an open connection
// costs a socket and a few kilobytes, never a thread. Each connection is an HttpConnection driven
// from the network, with deadlines that keep slow or silent clients from holding it:
//
//   the head deadline     a request's line and headers must arrive within head_timeout_s of its
//                         first byte (of the connection's start, for its first request): 408, close
//   the idle deadline     a kept-alive connection with nothing in progress closes after
//                         idle_timeout_s
//   the send deadline     an answer the client does not take within send_timeout_s: close
//   the linger            after refusing a request with a body, its bytes are read and dropped
//                         for up to linger_s before the connection closes
//
// At most max_connections are open (further ones wait in the kernel's listen backlog until one
// closes); the process's open-files limit is raised to its hard limit at start, and the capacity
// is what both allow. Requests go to the handler as they are read; it answers each once, from
// any thread, and answers go out in request order. stop() drains: no new connection or request
// is taken, answers in progress are sent (for up to drain_s), then run() returns.
#pragma once

#include "serve/http_connection.hpp"
#include "serve/http_message.hpp"

#include <cstddef>
#include <functional>
#include <memory>
#include <string>

namespace patchwork::serve {

struct ListenerOptions {
    std::string bind = "127.0.0.1";
    int port = 8080;                  ///< 0: any free port
    size_t max_connections = 16384;   ///< open at once, at most
    double head_timeout_s = 10.0;
    double idle_timeout_s = 30.0;
    double send_timeout_s = 30.0;
    double linger_s = 2.0;
    double drain_s = 10.0;            ///< stop(): how long answers in progress may take
    int threads = 1;                  ///< threads running the event loop
    HttpLimits limits;
};

/// Answers one request: call `respond` exactly once, on any thread, now or later.
using Respond = std::function<void(HttpResponse)>;
using RequestHandler = std::function<void(const HttpRequest& request, const std::string& client, Respond respond)>;
/// Told of each request the connection refused itself (400, 408, 431), on the loop's thread.
using RefusalHandler = std::function<void(const std::string& client, int status)>;

class HttpListener {
public:
    HttpListener(const ListenerOptions& options, RequestHandler handler, RefusalHandler refused = {});
    ~HttpListener();
    HttpListener(const HttpListener&) = delete;
    HttpListener& operator=(const HttpListener&) = delete;

    /// Binds and listens; returns the port (the chosen one for port 0). Throws patchwork::Error
    /// naming the address when it cannot (in use: a port another server holds is refused, not
    /// shared; not this machine's; privileged).
    int bind();
    /// How many connections it holds at most: max_connections, or fewer where the open-files
    /// limit (raised to its hard limit by bind) leaves less room.
    size_t capacity() const;
    /// Serves until stop() has drained; the calling thread is one of the loop's threads.
    void run();
    /// Drains and makes run() return. Safe from any thread, before or during run().
    void stop();

    size_t open_connections() const;
    uint64_t accepted() const;

    struct State;  // the event loop, the acceptor and the open connections (http_listener.cpp)

private:
    std::shared_ptr<State> s_;
};

} // namespace patchwork::serve
