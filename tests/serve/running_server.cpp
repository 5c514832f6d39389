#include "serve/running_server.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <stdexcept>
#include <strings.h>

namespace patchwork::test {

namespace {

ImplicitTileset make_tileset(const Terrain& terrain, int root_level, const std::optional<TilesetCoverage>& coverage) {
    if (coverage) return ImplicitTileset(terrain, root_level, *coverage);
    return ImplicitTileset(terrain, root_level);
}

using Clock = std::chrono::steady_clock;

double left(Clock::time_point deadline) { return std::chrono::duration<double>(deadline - Clock::now()).count(); }

} // namespace

serve::ServerOptions server_options() {
    serve::ServerOptions o;
    o.network.port = 0;
    o.source.threads = 2;
    return o;
}

RunningServer::RunningServer(const WorldParams& p, const serve::ServerOptions& o, int root_level, const std::optional<TilesetCoverage>& coverage)
    : terrain(p), tileset(make_tileset(terrain, root_level, coverage)), server(tileset, terrain, o) {
    port = server.bind();
    thread = std::thread([this] { server.run(); });
}

RunningServer::~RunningServer() {
    server.stop();
    thread.join();
}

RawConnection::RawConnection(int port) {
    fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    if (fd_ < 0) throw std::runtime_error("socket() failed");
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(static_cast<uint16_t>(port));
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (::connect(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
        ::close(fd_);
        throw std::runtime_error("cannot connect to 127.0.0.1:" + std::to_string(port));
    }
    const int one = 1;
    ::setsockopt(fd_, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
}

RawConnection::~RawConnection() {
    if (fd_ >= 0) ::close(fd_);
}

void RawConnection::send(const std::string& bytes) {
    size_t sent = 0;
    while (sent < bytes.size()) {
        const ssize_t n = ::send(fd_, bytes.data() + sent, bytes.size() - sent, MSG_NOSIGNAL);
        if (n <= 0) return;  // the server closed: what it answered is still there to read
        sent += static_cast<size_t>(n);
    }
}

std::string RawConnection::read_for(double seconds) {
    const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
    std::string out = std::move(pending_);
    pending_.clear();
    char buf[65536];
    for (double l = left(deadline); l > 0; l = left(deadline)) {
        pollfd p{fd_, POLLIN, 0};
        if (::poll(&p, 1, static_cast<int>(l * 1000) + 1) <= 0) break;
        const ssize_t n = ::recv(fd_, buf, sizeof buf, 0);
        if (n <= 0) break;
        out.append(buf, static_cast<size_t>(n));
    }
    return out;
}

std::string RawConnection::read_response(double seconds, bool head_only) {
    const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
    std::string& in = pending_;
    char buf[65536];
    for (;;) {
        const size_t end = in.find("\r\n\r\n");
        if (end != std::string::npos) {
            const std::string head = in.substr(0, end + 4);
            const std::string length = header_of(head, "Content-Length");
            const size_t body = head_only || status_of(head) == 304 || length.empty() ? 0 : std::stoul(length);
            if (in.size() >= end + 4 + body) {
                std::string r = in.substr(0, end + 4 + body);
                in.erase(0, end + 4 + body);
                return r;
            }
        }
        const double l = left(deadline);
        if (l <= 0) return {};
        pollfd p{fd_, POLLIN, 0};
        if (::poll(&p, 1, static_cast<int>(l * 1000) + 1) <= 0) return {};
        const ssize_t n = ::recv(fd_, buf, sizeof buf, 0);
        if (n <= 0) return {};
        in.append(buf, static_cast<size_t>(n));
    }
}

bool RawConnection::closed_within(double seconds) {
    const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
    char buf[4096];
    for (double l = left(deadline); l > 0; l = left(deadline)) {
        pollfd p{fd_, POLLIN, 0};
        if (::poll(&p, 1, static_cast<int>(l * 1000) + 1) <= 0) return false;
        const ssize_t n = ::recv(fd_, buf, sizeof buf, 0);
        if (n <= 0) return true;
    }
    return false;
}

int status_of(const std::string& response) {
    if (response.rfind("HTTP/1.1 ", 0) != 0 || response.size() < 12) return 0;
    return std::stoi(response.substr(9, 3));
}

std::string header_of(const std::string& response, const std::string& name) {
    const size_t end = response.find("\r\n\r\n");
    size_t at = response.find("\r\n");
    while (at != std::string::npos && at < end) {
        const size_t next = response.find("\r\n", at + 2);
        const std::string line = response.substr(at + 2, next - at - 2);
        const size_t colon = line.find(':');
        if (colon == name.size() && ::strncasecmp(line.c_str(), name.c_str(), name.size()) == 0) {
            size_t v = colon + 1;
            while (v < line.size() && line[v] == ' ') ++v;
            return line.substr(v);
        }
        at = next;
    }
    return {};
}

std::string body_of(const std::string& response) {
    const size_t end = response.find("\r\n\r\n");
    return end == std::string::npos ? std::string() : response.substr(end + 4);
}

int thread_count() {
    std::ifstream in("/proc/self/status");
    for (std::string line; std::getline(in, line);)
        if (line.rfind("Threads:", 0) == 0) return std::stoi(line.substr(8));
    return -1;
}

} // namespace patchwork::test
