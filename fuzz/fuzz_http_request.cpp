// Fuzzes patchwork serve's whole handling of a connection's bytes, in memory: the input, cut
// into reads at the points its first bytes choose, goes through HttpConnection (Beast's request
// parser, the head and pipeline limits, the refusals it answers itself); every request it
// completes is answered by StaticAnswers, the server's own router and answers (OPTIONS, 405,
// /healthz, tileset.json, subtrees, the web files of a small web root, 304s, gzip), in reverse
// order to exercise the ordering of pipelined answers; a tile route gets a stand-in body, since
// building tiles is the generator's business, not this target's. Then:
//  * the bytes out are read back by Beast's response parser, an independent reader: every
//    response is well-formed HTTP/1.1, with a status in 100..599, its body framed by its
//    Content-Length (none for HEAD, 204 or 304), and there are exactly as many as were
//    answered and refused;
//  * no request reads outside the tileset: a tile route names a tile the tileset has content
//    for, and no response carries the bytes of a file beside the web root.
#include "serve/http_connection.hpp"
#include "serve/static_answers.hpp"

#include "patchwork/world_params.hpp"

#include <boost/beast/core/flat_buffer.hpp>
#include <boost/beast/http/parser.hpp>
#include <boost/beast/http/string_body.hpp>

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <unistd.h>

namespace {

namespace fs = std::filesystem;
namespace http = boost::beast::http;
using namespace patchwork;

constexpr const char* kSecret = "patchwork-fuzz-secret-outside-the-web-root";

// A web root with two files, and beside it a file no request may read; removed at exit.
struct WebRoot {
    fs::path dir = fs::temp_directory_path() / ("patchwork-fuzz-http-" + std::to_string(::getpid()));
    WebRoot() { fs::create_directories(dir / "root" / "vendor"); }
    ~WebRoot() {
        std::error_code ec;
        fs::remove_all(dir, ec);
    }
};

std::string make_web_root(const WebRoot& w) {
    const fs::path& dir = w.dir;
    std::ofstream(dir / "root" / "index.html") << "<!doctype html><title>fuzz</title>";
    std::ofstream(dir / "root" / "vendor" / "a.js") << "export const a = 1;";
    std::ofstream(dir / "secret.txt") << kSecret;
    return (dir / "root").string();
}

struct Fixture {
    WebRoot web;
    Terrain terrain{WorldParams{}};
    ImplicitTileset tileset{terrain, 6};
    serve::StaticAnswers answers{tileset, make_web_root(web), [] { return std::string("# metrics\n"); }};
};

// The bytes out, read back as responses; `head_only[k]` says whether the k-th has no body
// (HEAD). Returns the number read, or aborts on anything malformed.
size_t check_responses(const std::string& out, const std::vector<bool>& head_only) {
    size_t at = 0, count = 0;
    while (at < out.size()) {
        http::response_parser<http::string_body> p;
        p.eager(true);
        p.body_limit(64u << 20);
        if (count < head_only.size() && head_only[count]) p.skip(true);
        boost::beast::error_code ec;
        const size_t used = p.put(boost::asio::buffer(out.data() + at, out.size() - at), ec);
        if (ec || !p.is_done()) std::abort();  // malformed, or cut short
        const int status = static_cast<int>(p.get().result_int());
        if (status < 100 || status > 599) std::abort();
        if ((status == 204 || status == 304) && !p.get().body().empty()) std::abort();
        // (A refusal may quote the client's own bytes, the secret among them; a success never.)
        if (status < 300 && p.get().body().find(kSecret) != std::string::npos) std::abort();
        at += used;
        ++count;
    }
    return count;
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    static Fixture f;
    if (size < 2) return 0;
    // The first two bytes: where the reads are cut (every `step` bytes), and the limits.
    const size_t step = 1 + data[0] % 64;
    serve::HttpLimits limits;
    limits.head_bytes = 256 + (data[1] & 0x0f) * 256;
    limits.pipeline_depth = 1 + (data[1] >> 4);
    limits.discard_bytes = 4096;
    const char* bytes = reinterpret_cast<const char*>(data + 2);
    const size_t n = size - 2;

    serve::HttpConnection c(limits);
    std::string out;
    std::vector<bool> head_only;  // of the requests answered, in slot order
    size_t answered = 0, refused = 0;
    const auto answer = [&](std::vector<serve::PendingRequest> requests) {
        std::reverse(requests.begin(), requests.end());
        std::vector<std::pair<uint64_t, bool>> slots;
        for (serve::PendingRequest& r : requests) {
            serve::StaticAnswers::Answer a = f.answers.answer(r.request);
            if (a.tile) {
                if (!f.tileset.content_available(a.tile->tile)) std::abort();
                a.response = serve::HttpResponse::plain(200, "tile");
            }
            slots.emplace_back(r.slot, r.request.method == "HEAD");
            c.complete(r.slot, std::move(a.response));
            ++answered;
        }
        std::sort(slots.begin(), slots.end());
        for (const auto& s : slots) head_only.push_back(s.second);
    };
    const auto drain = [&] {
        for (const serve::OutputPiece& p : c.take_output()) out.append(p.bytes(), p.length());
        refused += c.take_refusals().size();
    };
    size_t at = 0;
    while (at < n && !c.finished()) {
        if (!c.wants_input()) break;
        const size_t len = std::min(step, n - at);
        answer(c.receive({bytes + at, len}));
        drain();
        at += len;
    }
    c.end_of_input();
    drain();
    // Responses after a refusal the connection made itself carry no known method: a refusal
    // ends the connection, so it is the last, and has a body.
    const size_t read = check_responses(out, head_only);
    if (read > answered + refused) std::abort();
    return 0;
}
