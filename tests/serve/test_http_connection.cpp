// HttpConnection (serve/http_connection.hpp) driven from memory: bytes in, requests out, answers
// in, bytes out, with no socket — the framing rules, the limits and the order of answers.
#include "serve/http_connection.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

using namespace patchwork::serve;

namespace {

std::vector<PendingRequest> feed(HttpConnection& c, const std::string& bytes) { return c.receive({bytes.data(), bytes.size()}); }

std::string output(HttpConnection& c) {
    std::string out;
    for (const OutputPiece& p : c.take_output()) out.append(p.bytes(), p.length());
    return out;
}

HttpResponse text(const std::string& body) {
    HttpResponse r;
    r.text = body;
    r.set("Content-Type", "text/plain");
    return r;
}

// The status codes of the responses in `out`, in order: each head, then its Content-Length of
// body (none after a 304, or where the next response follows at once: a HEAD's answer).
std::vector<int> statuses(const std::string& out) {
    std::vector<int> s;
    size_t at = 0;
    while (at < out.size()) {
        const size_t end = out.find("\r\n\r\n", at);
        if (out.compare(at, 9, "HTTP/1.1 ") != 0 || end == std::string::npos) break;
        const std::string head = out.substr(at, end - at);
        s.push_back(std::stoi(head.substr(9, 3)));
        at = end + 4;
        const size_t cl = head.find("Content-Length: ");
        const size_t length = cl == std::string::npos ? 0 : std::stoul(head.substr(cl + 16));
        if (s.back() != 304 && out.compare(at, 9, "HTTP/1.1 ") != 0) at += length;
    }
    return s;
}

const std::string kGet = "GET /a HTTP/1.1\r\nHost: x\r\n\r\n";

} // namespace

TEST(HttpConnection, PipelinedRequestsAreAnsweredInTheirOrderWhateverOrderTheyAreAnsweredIn) {
    HttpConnection c(HttpLimits{});
    const auto reqs = feed(c, "GET /1 HTTP/1.1\r\nHost: x\r\n\r\nGET /2 HTTP/1.1\r\nHost: x\r\n\r\nGET /3 HTTP/1.1\r\nHost: x\r\n\r\n");
    ASSERT_EQ(reqs.size(), 3u);
    EXPECT_EQ(reqs[0].request.target, "/1");
    EXPECT_EQ(reqs[2].request.target, "/3");
    c.complete(reqs[2].slot, text("three"));
    EXPECT_EQ(output(c), "") << "the third waits for the first two";
    c.complete(reqs[0].slot, text("one"));
    const std::string first = output(c);
    EXPECT_NE(first.find("one"), std::string::npos);
    EXPECT_EQ(first.find("three"), std::string::npos);
    c.complete(reqs[1].slot, text("two"));
    const std::string rest = output(c);
    ASSERT_NE(rest.find("two"), std::string::npos);
    ASSERT_NE(rest.find("three"), std::string::npos);
    EXPECT_LT(rest.find("two"), rest.find("three"));
    EXPECT_FALSE(c.finished()) << "keep-alive: the connection stays open";
    EXPECT_TRUE(c.idle());
}

TEST(HttpConnection, ARequestSplitAcrossReadsIsOneRequestAndBytesAfterItStartTheNext) {
    HttpConnection c(HttpLimits{});
    EXPECT_TRUE(feed(c, "GET /a HT").empty());
    EXPECT_TRUE(c.in_head()) << "the head deadline runs";
    auto r = feed(c, "TP/1.1\r\nHost: x\r\n\r\nGET /b");
    ASSERT_EQ(r.size(), 1u);
    EXPECT_EQ(r[0].request.target, "/a");
    EXPECT_EQ(r[0].request.header("host"), "x") << "headers by any case";
    r = feed(c, " HTTP/1.1\r\nHost: x\r\n\r\n");
    ASSERT_EQ(r.size(), 1u);
    EXPECT_EQ(r[0].request.target, "/b");
}

TEST(HttpConnection, AHeadLargerThanTheCapIsRefusedWith431AndTheConnectionCloses) {
    HttpLimits limits;
    limits.head_bytes = 1024;
    {
        HttpConnection c(limits);
        EXPECT_TRUE(feed(c, "GET / HTTP/1.1\r\nHost: x\r\nX-Big: " + std::string(2000, 'a') + "\r\n\r\n").empty());
        EXPECT_EQ(statuses(output(c)), std::vector<int>{431});
        EXPECT_TRUE(c.finished() || c.discarding());
        EXPECT_FALSE(c.in_head());
    }
    {
        // A head that never ends is refused once it passes the cap, not buffered without end.
        HttpConnection c(limits);
        feed(c, "GET / HTTP/1.1\r\nHost: x\r\n");
        for (int k = 0; k < 40 && c.wants_input() && !c.discarding(); ++k) feed(c, "X-Drip: " + std::string(64, 'b') + "\r\n");
        EXPECT_EQ(statuses(output(c)), std::vector<int>{431});
    }
}

TEST(HttpConnection, MalformedFramingIsRefusedWith400AndNothingAfterItIsRead) {
    for (const std::string& bad : {
             std::string("GET / HTTP/1.1\r\nHost: x\r\nContent-Length: abc\r\n\r\n"),
             std::string("GET / HTTP/1.1\r\nHost: x\r\nContent-Length: 5\r\nContent-Length: 6\r\n\r\nhello"),
             std::string("GET / HTTP/1.1\r\nHost: x\r\nContent-Length: -1\r\n\r\n"),
             std::string("GET / HTTP/1.1\r\nHost: x\r\nTransfer-Encoding: gzip\r\n\r\n"),
             std::string("GET / HTTP/1.1\r\nHost: x\r\nTransfer-Encoding: chunked\r\nContent-Length: 3\r\n\r\n"),
             std::string("GET / HTTP/1.1\r\nHost: x\r\nContent-Length: 99999999999999999999999\r\n\r\n"),
             std::string("NOT HTTP AT ALL\r\n\r\n"),
             std::string("GET / HTTP/1.1\r\nHost x\r\n\r\n"),
             std::string("GET / HTTP/1.1\r\n\r\n"),  // HTTP/1.1 without Host
         }) {
        SCOPED_TRACE(bad);
        HttpConnection c(HttpLimits{});
        const auto reqs = feed(c, bad + kGet);
        EXPECT_TRUE(reqs.empty()) << "the request after a malformed one is never read";
        const std::string out = output(c);
        EXPECT_EQ(statuses(out), std::vector<int>{400}) << out;
        EXPECT_NE(out.find("Connection: close"), std::string::npos);
        EXPECT_FALSE(c.in_head());
    }
}

TEST(HttpConnection, ARequestWithABodyIsAnsweredThenTheConnectionClosesAfterReadingTheBodyAway) {
    HttpConnection c(HttpLimits{});
    const auto reqs = feed(c, "POST /tileset.json HTTP/1.1\r\nHost: x\r\nContent-Length: 10\r\n\r\n01234");
    ASSERT_EQ(reqs.size(), 1u);
    EXPECT_EQ(reqs[0].request.method, "POST");
    EXPECT_TRUE(feed(c, "56789" + kGet).empty()) << "the body and anything after it are dropped";
    HttpResponse refused = HttpResponse::plain(405, "no");
    refused.set("Allow", "GET, HEAD, OPTIONS");
    c.complete(reqs[0].slot, std::move(refused));
    const std::string out = output(c);
    EXPECT_EQ(statuses(out), std::vector<int>{405});
    EXPECT_NE(out.find("Connection: close"), std::string::npos);
    EXPECT_TRUE(c.finished());
    EXPECT_TRUE(c.discarding()) << "a lingering close: the client reads the answer before the connection ends";
}

TEST(HttpConnection, HeadAnd304AnswersCarryNoBodyButHeadStatesItsLength) {
    HttpConnection c(HttpLimits{});
    const auto reqs = feed(c, "HEAD /a HTTP/1.1\r\nHost: x\r\n\r\nGET /b HTTP/1.1\r\nHost: x\r\n\r\n");
    ASSERT_EQ(reqs.size(), 2u);
    c.complete(reqs[0].slot, text("twelve bytes"));
    HttpResponse nm;
    nm.status = 304;
    nm.set("ETag", "\"e\"");
    c.complete(reqs[1].slot, std::move(nm));
    const std::string out = output(c);
    EXPECT_EQ(statuses(out), (std::vector<int>{200, 304}));
    EXPECT_NE(out.find("Content-Length: 12"), std::string::npos);
    EXPECT_EQ(out.find("twelve bytes"), std::string::npos);
}

TEST(HttpConnection, ConnectionCloseAndHttp10WithoutKeepAliveCloseAfterTheirAnswer) {
    for (const std::string& req : {std::string("GET / HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n"), std::string("GET / HTTP/1.0\r\n\r\n")}) {
        SCOPED_TRACE(req);
        HttpConnection c(HttpLimits{});
        const auto reqs = feed(c, req + kGet);
        ASSERT_GE(reqs.size(), 1u);
        for (const PendingRequest& r : reqs) c.complete(r.slot, text("x"));
        const std::string out = output(c);
        EXPECT_EQ(statuses(out).size(), 1u) << "nothing after the closing answer: " << out;
        EXPECT_NE(out.find("Connection: close"), std::string::npos);
        EXPECT_TRUE(c.finished());
    }
    HttpConnection keep(HttpLimits{});
    const auto r = feed(keep, "GET / HTTP/1.0\r\nConnection: keep-alive\r\n\r\n");
    ASSERT_EQ(r.size(), 1u);
    keep.complete(r[0].slot, text("x"));
    EXPECT_NE(output(keep).find("Connection: keep-alive"), std::string::npos);
    EXPECT_FALSE(keep.finished());
}

TEST(HttpConnection, PastThePipelineDepthItStopsReadingUntilAnswersGoOut) {
    HttpLimits limits;
    limits.pipeline_depth = 4;
    HttpConnection c(limits);
    std::string many;
    for (int k = 0; k < 10; ++k) many += kGet;
    auto reqs = feed(c, many);
    EXPECT_EQ(reqs.size(), 4u);
    EXPECT_FALSE(c.wants_input());
    EXPECT_FALSE(c.in_head()) << "a client waiting for answers is not slow";
    for (const PendingRequest& r : reqs) c.complete(r.slot, text("x"));
    EXPECT_EQ(statuses(output(c)).size(), 4u);
    EXPECT_TRUE(c.wants_input());
    reqs = feed(c, "");
    EXPECT_EQ(reqs.size(), 4u) << "the requests already received are parsed once there is room";
}

TEST(HttpConnection, AHeadThatMissesItsDeadlineIsAnswered408AndTheConnectionCloses) {
    HttpConnection c(HttpLimits{});
    feed(c, "GET /slow HTTP/1.1\r\nHo");
    c.time_out();
    EXPECT_EQ(statuses(output(c)), std::vector<int>{408});
    EXPECT_TRUE(c.finished() || c.discarding());
}

TEST(HttpConnection, DrainingAnswersWhatWasReadThenCloses) {
    HttpConnection c(HttpLimits{});
    const auto reqs = feed(c, kGet + kGet);
    ASSERT_EQ(reqs.size(), 2u);
    c.drain();
    EXPECT_FALSE(c.wants_input());
    EXPECT_FALSE(c.finished()) << "two answers are owed";
    c.complete(reqs[0].slot, text("a"));
    c.complete(reqs[1].slot, text("b"));
    const std::string out = output(c);
    EXPECT_EQ(statuses(out).size(), 2u);
    EXPECT_NE(out.find("Connection: close"), std::string::npos);
    EXPECT_TRUE(c.finished());
}
