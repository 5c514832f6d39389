#include "serve/http_listener.hpp"

#include "patchwork/error.hpp"

#include <boost/asio/bind_executor.hpp>
#include <boost/asio/executor_work_guard.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/strand.hpp>
#include <boost/asio/write.hpp>

#include <sys/resource.h>

#include <array>
#include <atomic>
#include <chrono>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

namespace patchwork::serve {

namespace asio = boost::asio;
using tcp = asio::ip::tcp;
using Clock = std::chrono::steady_clock;

namespace {

// Connections waiting to be accepted, at most (the kernel caps it at net.core.somaxconn).
constexpr int kListenBacklog = 1024;
// File descriptors kept for everything but connections: the cache, the log, the web root's reads.
constexpr rlim_t kReservedFiles = 64;
// Bytes one read takes, into its loop thread's buffer: a connection waits for bytes without a
// buffer of its own (10,000 idle connections would hold 160 MB of 16 KiB buffers), and what a
// read brings goes straight into its HttpConnection.
constexpr size_t kReadBytes = 64 * 1024;
thread_local std::array<char, kReadBytes> t_read_buffer;
// Pieces gathered into one write.
constexpr size_t kWritePieces = 64;

Clock::duration seconds(double s) { return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s)); }

class Connection;

} // namespace

struct HttpListener::State : std::enable_shared_from_this<State> {
    ListenerOptions opt;
    RequestHandler handler;
    RefusalHandler refused;
    asio::io_context io;
    asio::strand<asio::io_context::executor_type> accept_strand{io.get_executor()};
    tcp::acceptor acceptor{io};
    std::optional<asio::executor_work_guard<asio::io_context::executor_type>> work{io.get_executor()};
    asio::steady_timer retry_timer{io}, drain_timer{io};
    size_t capacity = 0;
    std::atomic<size_t> open{0};
    std::atomic<uint64_t> accepted{0};
    std::atomic<bool> stopping{false};
    bool accept_paused = false;  // accept_strand
    // The open connections, linked through themselves (two pointers each, not a map node), under
    // conns_mutex: drain() visits them.
    std::mutex conns_mutex;
    Connection* first_conn = nullptr;

    void accept();
    void link(Connection* c);
    void unlink(Connection* c);
    void on_closed(Connection* c);
    std::vector<std::shared_ptr<Connection>> open_conns();
    void drain();
};

namespace {

// One client's connection: its socket, its HttpConnection, its deadline. Every member runs on the
// socket's strand.
class Connection : public std::enable_shared_from_this<Connection> {
public:
    Connection(std::shared_ptr<HttpListener::State> state, tcp::socket socket, std::string client)
        : st_(std::move(state)), socket_(std::move(socket)), http_(st_->opt.limits), client_(std::move(client)), timer_(socket_.get_executor()),
          started_(Clock::now()) {}
    ~Connection() { st_->unlink(this); }  // closed or not (a loop stopped with connections open)

    Connection* prev = nullptr;  // State's list of open connections (conns_mutex)
    Connection* next = nullptr;
    bool linked = false;

    void start() {
        read();
        arm();
    }

    // stop(): no more requests; answers in progress still go out.
    void drain() {
        asio::post(socket_.get_executor(), [self = shared_from_this()] {
            self->http_.drain();
            self->finish_if_done();
            self->arm();
        });
    }

    // close() on the connection's own strand.
    void close_soon() {
        asio::post(socket_.get_executor(), [self = shared_from_this()] { self->close(); });
    }

    void close() {
        if (closed_) return;
        closed_ = true;
        boost::system::error_code ec;
        socket_.shutdown(tcp::socket::shutdown_both, ec);
        socket_.close(ec);
        timer_.cancel();
        st_->on_closed(this);
    }

private:
    // Waits until the socket has bytes, then reads them without blocking: a connection that
    // waits holds no buffer (kReadBytes).
    void read() {
        if (reading_ || closed_ || !http_.wants_input()) return;
        reading_ = true;
        socket_.async_wait(tcp::socket::wait_read, [self = shared_from_this()](const boost::system::error_code& ec) { self->on_readable(ec); });
    }

    void on_readable(boost::system::error_code ec) {
        reading_ = false;
        if (closed_) return;
        size_t n = 0;
        if (!ec) n = socket_.read_some(asio::buffer(t_read_buffer), ec);
        if (ec == asio::error::would_block || ec == asio::error::try_again) {
            read();  // woken without bytes after all: wait again
            return;
        }
        if (ec) {
            if (ec != asio::error::eof) return close();
            http_.end_of_input();
        } else {
            for (PendingRequest& r : http_.receive({t_read_buffer.data(), n})) dispatch(std::move(r));
            got_request_ = true;
        }
        flush();
        read();
        arm();
    }

    // The handler answers on any thread; the answer comes back to this strand.
    void dispatch(PendingRequest r) {
        st_->handler(r.request, client_, [self = shared_from_this(), slot = r.slot](HttpResponse response) {
            asio::post(self->socket_.get_executor(), [self, slot, response = std::move(response)]() mutable {
                if (self->closed_) return;
                self->http_.complete(slot, std::move(response));
                self->flush();
                self->read();
                self->arm();
            });
        });
    }

    void flush() {
        if (st_->refused)
            for (const int status : http_.take_refusals()) st_->refused(client_, status);
        for (OutputPiece& p : http_.take_output()) queue_.push_back(std::move(p));
        write();
    }

    void write() {
        if (writing_ || closed_) return;
        if (queue_.empty()) return finish_if_done();
        writing_ = true;
        write_started_ = Clock::now();
        std::vector<asio::const_buffer> pieces;
        for (size_t k = 0; k < queue_.size() && k < kWritePieces; ++k) pieces.emplace_back(queue_[k].bytes(), queue_[k].length());
        asio::async_write(socket_, pieces, [self = shared_from_this(), count = pieces.size()](const boost::system::error_code& ec, size_t) {
            self->writing_ = false;
            if (ec) return self->close();
            self->queue_.erase(self->queue_.begin(), self->queue_.begin() + static_cast<std::ptrdiff_t>(count));
            self->write();
            self->read();
            self->arm();
        });
    }

    // Everything answered and sent: close, after reading away a refused body for a while.
    void finish_if_done() {
        if (closed_ || !http_.finished() || writing_ || !queue_.empty()) return;
        if (http_.discarding()) {
            if (!lingering_) {
                lingering_ = true;
                linger_started_ = Clock::now();
                boost::system::error_code ec;
                socket_.shutdown(tcp::socket::shutdown_send, ec);
            }
            return read();
        }
        close();
    }

    // The deadline of the connection's state (header comment of http_listener.hpp).
    void arm() {
        if (closed_) return;
        const auto& o = st_->opt;
        const Clock::time_point now = Clock::now();
        const bool in_head = http_.in_head() || (!got_request_ && http_.idle());
        if (!in_head) head_started_.reset();
        else if (!head_started_) head_started_ = got_request_ ? now : started_;
        if (!http_.idle() || in_head) {
            idle_since_.reset();
        } else if (!idle_since_) {
            // Idle from now on: the buffers of the request it answered go back.
            idle_since_ = now;
            http_.release_memory();
            if (!writing_) std::vector<OutputPiece>().swap(queue_);
        }
        Clock::time_point deadline;
        if (writing_) deadline = write_started_ + seconds(o.send_timeout_s);
        else if (lingering_) deadline = linger_started_ + seconds(o.linger_s);
        else if (in_head) deadline = *head_started_ + seconds(o.head_timeout_s);
        else if (idle_since_) deadline = *idle_since_ + seconds(o.idle_timeout_s);
        else {
            if (armed_) timer_.cancel(), armed_ = false;
            return;
        }
        if (armed_ && deadline == armed_at_) return;
        armed_ = true, armed_at_ = deadline;
        timer_.expires_at(deadline);
        timer_.async_wait([self = shared_from_this(), deadline](const boost::system::error_code& ec) {
            if (ec || self->closed_ || !self->armed_ || self->armed_at_ != deadline) return;
            self->armed_ = false;
            self->on_deadline();
        });
    }

    void on_deadline() {
        if (writing_ || lingering_ || http_.idle() || !http_.wants_input()) return close();
        // A head that did not arrive in time: 408, then close.
        http_.time_out();
        flush();
        arm();
    }

    std::shared_ptr<HttpListener::State> st_;
    tcp::socket socket_;
    HttpConnection http_;
    std::string client_;
    asio::steady_timer timer_;
    std::vector<OutputPiece> queue_;  // to send, in order (few: a head and a body per answer)
    Clock::time_point started_, write_started_, linger_started_, armed_at_;
    std::optional<Clock::time_point> head_started_, idle_since_;
    bool reading_ = false, writing_ = false, closed_ = false, lingering_ = false, armed_ = false, got_request_ = false;
};

} // namespace

void HttpListener::State::accept() {
    if (stopping) return;
    if (open.load() >= capacity) {
        accept_paused = true;  // resumed by on_closed
        return;
    }
    // With one loop thread every handler runs on it: a strand per connection would only cost memory.
    const asio::any_io_executor executor = opt.threads > 1 ? asio::any_io_executor(asio::make_strand(io)) : asio::any_io_executor(io.get_executor());
    acceptor.async_accept(executor, asio::bind_executor(accept_strand, [self = shared_from_this()](const boost::system::error_code& ec,
                                                                                                                 tcp::socket socket) {
        if (ec == asio::error::operation_aborted || self->stopping) return;
        if (ec) {
            // Out of file descriptors or memory for a moment: try again shortly, not in a spin.
            self->retry_timer.expires_after(std::chrono::milliseconds(50));
            self->retry_timer.async_wait(asio::bind_executor(self->accept_strand, [self](const boost::system::error_code& e) {
                if (!e) self->accept();
            }));
            return;
        }
        boost::system::error_code e;
        socket.set_option(tcp::no_delay(true), e);  // an answer is a head and a body: no Nagle wait between them
        socket.non_blocking(true, e);               // read only when the socket says it has bytes (Connection::read)
        const auto remote = socket.remote_endpoint(e);
        // A v4 client of a dual-stack socket arrives as ::ffff:a.b.c.d: named by its v4 address.
        asio::ip::address a = remote.address();
        if (a.is_v6() && a.to_v6().is_v4_mapped()) a = asio::ip::make_address_v4(asio::ip::v4_mapped, a.to_v6());
        const std::string client = e ? std::string("?") : a.to_string();
        ++self->open;
        ++self->accepted;
        auto c = std::make_shared<Connection>(self, std::move(socket), client);
        self->link(c.get());
        c->start();
        self->accept();
    }));
}

void HttpListener::State::link(Connection* c) {
    std::lock_guard lock(conns_mutex);
    c->next = first_conn;
    if (first_conn) first_conn->prev = c;
    first_conn = c;
    c->linked = true;
}

void HttpListener::State::unlink(Connection* c) {
    std::lock_guard lock(conns_mutex);
    if (!c->linked) return;
    (c->prev ? c->prev->next : first_conn) = c->next;
    if (c->next) c->next->prev = c->prev;
    c->prev = c->next = nullptr;
    c->linked = false;
}

std::vector<std::shared_ptr<Connection>> HttpListener::State::open_conns() {
    std::vector<std::shared_ptr<Connection>> all;
    std::lock_guard lock(conns_mutex);
    for (Connection* c = first_conn; c; c = c->next)
        if (auto p = c->weak_from_this().lock()) all.push_back(std::move(p));
    return all;
}

void HttpListener::State::on_closed(Connection* c) {
    unlink(c);
    // The last connection of a drain: nothing is left to wait for.
    if (--open == 0 && stopping) asio::post(accept_strand, [self = shared_from_this()] { self->drain_timer.cancel(); });
    asio::post(accept_strand, [self = shared_from_this()] {
        if (self->accept_paused) {
            self->accept_paused = false;
            self->accept();
        }
    });
}

void HttpListener::State::drain() {
    boost::system::error_code ec;
    acceptor.close(ec);
    retry_timer.cancel();
    const std::vector<std::shared_ptr<Connection>> all = open_conns();
    for (auto& c : all) c->drain();
    work.reset();
    if (all.empty()) return;
    // What has not finished by the deadline is cut off.
    drain_timer.expires_after(seconds(opt.drain_s));
    drain_timer.async_wait(asio::bind_executor(accept_strand, [self = shared_from_this()](const boost::system::error_code& e) {
        if (e) return;
        for (auto& c : self->open_conns()) c->close_soon();
    }));
}

HttpListener::HttpListener(const ListenerOptions& options, RequestHandler handler, RefusalHandler refused)
    : s_(std::make_shared<State>()) {
    s_->opt = options;
    s_->handler = std::move(handler);
    s_->refused = std::move(refused);
}

HttpListener::~HttpListener() {
    s_->stopping = true;
    s_->io.stop();
}

int HttpListener::bind() {
    // The open-files limit up to its hard limit: every connection is a descriptor.
    rlimit files{};
    if (::getrlimit(RLIMIT_NOFILE, &files) == 0 && files.rlim_cur < files.rlim_max) {
        files.rlim_cur = files.rlim_max;
        ::setrlimit(RLIMIT_NOFILE, &files);
        ::getrlimit(RLIMIT_NOFILE, &files);
    }
    const rlim_t room = files.rlim_cur > kReservedFiles ? files.rlim_cur - kReservedFiles : 1;
    s_->capacity = std::min<size_t>(s_->opt.max_connections, room == RLIM_INFINITY ? s_->opt.max_connections : static_cast<size_t>(room));

    const std::string where = s_->opt.bind + ":" + std::to_string(s_->opt.port);
    boost::system::error_code ec;
    const auto address = asio::ip::make_address(s_->opt.bind, ec);
    if (ec) throw Error("cannot listen on " + where + ": '" + s_->opt.bind + "' is not an IP address");
    const tcp::endpoint endpoint(address, static_cast<unsigned short>(s_->opt.port));
    tcp::acceptor& a = s_->acceptor;
    a.open(endpoint.protocol(), ec);
    // SO_REUSEADDR only (no SO_REUSEPORT): a port another server holds is an error, not shared,
    // and a restart binds at once.
    if (!ec) a.set_option(tcp::acceptor::reuse_address(true), ec);
    if (!ec) a.bind(endpoint, ec);
    if (!ec) a.listen(kListenBacklog, ec);
    if (ec) throw Error("cannot listen on " + where + " (" + ec.message() + ": address in use, not this machine's, or a privileged port)");
    return a.local_endpoint().port();
}

size_t HttpListener::capacity() const { return s_->capacity; }

void HttpListener::run() {
    asio::post(s_->accept_strand, [s = s_] { s->accept(); });
    std::vector<std::thread> more;
    for (int k = 1; k < s_->opt.threads; ++k) more.emplace_back([s = s_] { s->io.run(); });
    s_->io.run();
    for (std::thread& t : more) t.join();
}

void HttpListener::stop() {
    if (s_->stopping.exchange(true)) return;
    asio::post(s_->accept_strand, [s = s_] { s->drain(); });
}

size_t HttpListener::open_connections() const { return s_->open.load(); }
uint64_t HttpListener::accepted() const { return s_->accepted.load(); }

} // namespace patchwork::serve
