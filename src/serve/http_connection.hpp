// HttpConnection: one HTTP/1.1 connection as a state machine, without a socket. Bytes from the
// client go in (receive); requests come out, each with a slot number; the caller answers each
// slot (complete), in any order, from its own thread; the bytes to send come out in request
// order (take_output), each response as soon as it and every one before it are answered. The
// socket layer (http_listener.hpp) drives it from the network, and tests and the fuzz target
// drive it from memory.
//
//   receive(bytes) ─► parser (Boost.Beast, head only) ─► requests[slot] ─► caller's handler
//                                                                               │
//   take_output() ◄── responses in slot order ◄── complete(slot, response) ◄────┘
//
// Rules, each refusing with a one-line reason and closing the connection (RFC 9112):
//  * a head larger than HttpLimits::head_bytes: 431;
//  * malformed framing (a bad, negative or repeated Content-Length, a line that is not HTTP): 400;
//  * an HTTP/1.1 request without Host: 400;
//  * a request with a body (the server takes none: only GET, HEAD and OPTIONS are answered):
//    the caller's answer, then close; the body is read and dropped meanwhile (up to
//    HttpLimits::discard_bytes), so the client reads the answer before the connection ends
//    (RFC 9112 §9.6, a lingering close).
// Pipelined requests are parsed while earlier ones wait, up to HttpLimits::pipeline_depth
// unanswered; past it the connection stops taking bytes until answers go out (wants_input).
// Not thread-safe: one thread (the connection's strand) calls every member.
#pragma once

#include "serve/http_message.hpp"

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

namespace patchwork::serve {

struct HttpLimits {
    size_t head_bytes = 16 * 1024;       ///< a request's line and headers, at most
    size_t pipeline_depth = 32;          ///< requests read ahead of their answers, at most
    size_t discard_bytes = 4u << 20;     ///< a refused body read and dropped before closing, at most
};

/// One piece of the bytes to send: text of the connection's own, or shared body bytes.
struct OutputPiece {
    std::string text;                     ///< a response's head, or a body the handler made
    std::shared_ptr<const void> owner;    ///< keeps `data` alive (empty: the piece is `text`)
    const uint8_t* data = nullptr;
    size_t size = 0;
    const char* bytes() const { return owner ? reinterpret_cast<const char*>(data) : text.data(); }
    size_t length() const { return owner ? size : text.size(); }
};

/// A request read in full, waiting for its answer.
struct PendingRequest {
    uint64_t slot = 0;
    HttpRequest request;
};

class HttpConnection {
public:
    explicit HttpConnection(const HttpLimits& limits);
    ~HttpConnection();
    HttpConnection(const HttpConnection&) = delete;
    HttpConnection& operator=(const HttpConnection&) = delete;

    /// Takes bytes from the client; returns the requests they completed, in order. A request the
    /// connection refuses itself (framing, limits) gets its answer queued here instead.
    std::vector<PendingRequest> receive(std::span<const char> bytes);
    /// The client closed its side: no more requests will come.
    void end_of_input() { input_closed_ = true; }

    /// Answers request `slot` (from receive). A response of a request with a body, or marked
    /// close, or after which the client asked to close, closes the connection once sent.
    void complete(uint64_t slot, HttpResponse response);

    /// The bytes ready to send, in order (each response as soon as all before it are answered).
    std::vector<OutputPiece> take_output();

    /// Whether it takes more bytes now (false while too many answers wait, or once closing).
    bool wants_input() const;
    /// Whether everything is answered and sent and nothing more will be read: close the socket
    /// (after dropping the rest of a refused body, when `discarding`).
    bool finished() const;
    /// Reading and dropping a refused body before closing (the lingering close).
    bool discarding() const { return closing_ && discard_left_ > 0 && !input_closed_; }
    /// Whether a request has begun (bytes of it read) and its head is not complete: the head
    /// deadline runs.
    bool in_head() const;
    /// Whether nothing is in progress: no request begun, none waiting, nothing to send: the
    /// idle deadline runs.
    bool idle() const;

    /// The statuses of the refusals the connection answered itself (framing, limits, deadline)
    /// since the last call: the server counts and logs them, as it does the requests it answers.
    std::vector<int> take_refusals() { return std::exchange(refusals_, {}); }

    /// Gives back the memory an idle connection holds (what its last request grew), so that
    /// thousands of kept-alive connections cost little.
    void release_memory();

    /// Answers the request whose head is being read with 408 and closes (its deadline passed).
    void time_out();
    /// The server is stopping: no more requests are read; those read are answered, then close.
    void drain();

private:
    struct Slot {
        uint64_t number;
        bool head_only = false;    // HEAD: send the head without the body
        bool keep_alive = true;
        std::optional<HttpResponse> response;
    };
    void refuse(int status, const std::string& reason);
    void parse();
    bool take_head();

    HttpLimits limits_;
    struct Parser;
    std::unique_ptr<Parser> parser_;
    std::string input_;                 // bytes received and not yet parsed
    std::vector<Slot> slots_;           // answered or not, in request order (at most pipeline_depth)
    std::vector<OutputPiece> output_;   // ready to send
    std::vector<int> refusals_;         // statuses of refusals not yet taken
    uint64_t next_slot_ = 0;
    bool closing_ = false;              // no more requests: close once the slots are sent
    bool input_closed_ = false;
    size_t discard_left_ = 0;
};

} // namespace patchwork::serve
