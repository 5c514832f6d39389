#include "serve/http_connection.hpp"

#include <boost/beast/http/empty_body.hpp>
#include <boost/beast/http/error.hpp>
#include <boost/beast/http/parser.hpp>

#include <algorithm>

namespace patchwork::serve {

namespace http = boost::beast::http;

struct HttpConnection::Parser {
    http::request_parser<http::empty_body> p;
};

HttpConnection::HttpConnection(const HttpLimits& limits) : limits_(limits) {}
HttpConnection::~HttpConnection() = default;

std::vector<PendingRequest> HttpConnection::receive(std::span<const char> bytes) {
    if (closing_) {
        // Reading and dropping the rest of a refused request (the lingering close).
        discard_left_ -= std::min(discard_left_, bytes.size());
        return {};
    }
    input_.append(bytes.data(), bytes.size());
    std::vector<PendingRequest> out;
    while (!closing_ && slots_.size() < limits_.pipeline_depth && !input_.empty()) {
        if (!parser_) {
            parser_ = std::make_unique<Parser>();
            parser_->p.header_limit(static_cast<std::uint32_t>(limits_.head_bytes));
        }
        boost::beast::error_code ec;
        const size_t used = parser_->p.put(boost::asio::buffer(input_.data(), input_.size()), ec);
        input_.erase(0, used);
        if (ec == http::error::need_more) {
            // Beast checks its header limit only on a complete head; a head still growing past
            // it is refused here, so a client cannot make the buffer grow without end.
            if (input_.size() > limits_.head_bytes) refuse(431, "the request's head is larger than " + std::to_string(limits_.head_bytes) + " bytes");
            break;
        }
        if (ec == http::error::header_limit) {
            refuse(431, "the request's head is larger than " + std::to_string(limits_.head_bytes) + " bytes");
            break;
        }
        if (ec) {
            // Malformed framing: where the next request would start is unknown (RFC 9112 §6.3).
            refuse(400, ec == http::error::bad_content_length ? "malformed Content-Length" : "malformed request: " + ec.message());
            break;
        }
        if (!parser_->p.is_header_done()) break;
        const auto& m = parser_->p.get();
        PendingRequest r;
        r.slot = next_slot_++;
        r.request.method = std::string(m.method_string());
        r.request.target = std::string(m.target());
        r.request.version = static_cast<int>(m.version());
        for (const auto& f : m) r.request.headers.emplace_back(std::string(f.name_string()), std::string(f.value()));
        Slot slot{r.slot, r.request.method == "HEAD", m.keep_alive(), std::nullopt};
        const bool body = parser_->p.chunked() || parser_->p.content_length().value_or(0) > 0;
        const bool unframed = !parser_->p.chunked() && r.request.header_count("Transfer-Encoding") > 0;
        parser_.reset();
        if (unframed) {
            // A coding other than chunked last leaves the body's end unknown (RFC 9112 §6.3).
            refuse(400, "malformed request: Transfer-Encoding must end with chunked");
            break;
        }
        if (r.request.version >= 11 && r.request.header_count("Host") == 0) {
            --next_slot_;  // the refusal takes its slot
            refuse(400, "an HTTP/1.1 request must name its Host");
            break;
        }
        if (body) {
            // Nothing here takes a body: answer, then close while reading the body away.
            slot.keep_alive = false;
            closing_ = true, discard_left_ = limits_.discard_bytes;
            discard_left_ -= std::min(discard_left_, input_.size());
            input_.clear();
        }
        slots_.push_back(slot);
        out.push_back(std::move(r));
    }
    return out;
}

void HttpConnection::refuse(int status, const std::string& reason) {
    refusals_.push_back(status);
    Slot slot{next_slot_++, false, false, HttpResponse::plain(status, reason)};
    slots_.push_back(std::move(slot));
    closing_ = true;
    discard_left_ = limits_.discard_bytes;
    input_.clear();
    parser_.reset();
}

void HttpConnection::complete(uint64_t slot, HttpResponse response) {
    for (Slot& s : slots_)
        if (s.number == slot) {
            s.response = std::move(response);
            return;
        }
    // A slot dropped when the connection closed before it (an earlier answer closed it).
}

std::vector<OutputPiece> HttpConnection::take_output() {
    size_t sent = 0;
    while (sent < slots_.size() && slots_[sent].response) {
        Slot s = std::move(slots_[sent++]);
        HttpResponse& r = *s.response;
        const bool keep_alive = s.keep_alive && !r.close;
        output_.push_back({response_head(r, keep_alive), nullptr, nullptr, 0});
        const bool body = !s.head_only && r.status != 204 && r.status != 304 && r.size() > 0;
        if (body) {
            if (r.body_owner) output_.push_back({{}, r.body_owner, r.body_data, r.body_size});
            else output_.push_back({std::move(r.text), nullptr, nullptr, 0});
        }
        if (!keep_alive) {
            // Nothing after a closing answer is sent; requests read after it are dropped.
            closing_ = true;
            slots_.clear();
        }
    }
    slots_.erase(slots_.begin(), slots_.begin() + static_cast<std::ptrdiff_t>(std::min(sent, slots_.size())));
    return std::exchange(output_, {});
}

bool HttpConnection::wants_input() const {
    return !input_closed_ && (closing_ ? discard_left_ > 0 : slots_.size() < limits_.pipeline_depth);
}

bool HttpConnection::finished() const { return (closing_ || input_closed_) && slots_.empty() && output_.empty(); }

bool HttpConnection::in_head() const { return !closing_ && !input_.empty() && slots_.size() < limits_.pipeline_depth; }

bool HttpConnection::idle() const { return !closing_ && input_.empty() && slots_.empty() && output_.empty(); }

void HttpConnection::release_memory() {
    if (!idle()) return;
    std::string().swap(input_);
    std::vector<Slot>().swap(slots_);
    std::vector<OutputPiece>().swap(output_);
    std::vector<int>().swap(refusals_);
}

void HttpConnection::drain() {
    if (closing_) return;
    closing_ = true;
    discard_left_ = 0;
    input_.clear();
    parser_.reset();
    // The last answer owed closes the connection; those before it go out as they are.
    if (!slots_.empty()) slots_.back().keep_alive = false;
}

void HttpConnection::time_out() {
    if (closing_) return;
    refuse(408, "the request's head did not arrive in time");
}

} // namespace patchwork::serve
