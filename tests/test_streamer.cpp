// TileStreamer: wanted-set order, hysteresis, cancellation, the LRU, bounded memory.
#include "patchwork/tile_streamer.hpp"

#include <gtest/gtest.h>

#include <condition_variable>
#include <mutex>
#include <set>
#include <thread>

using namespace patchwork;

namespace {

struct Counting {
    std::atomic<int> builds{0};
    std::shared_ptr<const int> operator()(TileCoord c) {
        ++builds;
        return std::make_shared<const int>(static_cast<int>(c.x * 1000 + c.z));
    }
};

StreamerOptions small_options() {
    StreamerOptions o;
    o.tile_size_m = 100.0;
    o.load_radius_m = 320.0;
    o.drop_margin_m = 150.0;
    o.max_in_flight = 64;
    o.lru_tiles = 16;
    o.threads = 2;
    return o;
}

// Runs updates until everything wanted is delivered.
size_t settle(TileStreamer<int>& s, glm::dvec3 cam, glm::dvec3 fwd, std::set<TileCoord>* resident = nullptr) {
    size_t delivered = 0;
    for (int round = 0; round < 200; ++round) {
        s.update(cam, fwd);
        s.wait_idle();
        TileStreamer<int>::Finished f;
        while (s.pop_finished(f)) {
            ++delivered;
            if (resident) resident->insert(f.coord);
        }
        if (resident)
            for (TileCoord c : s.take_dropped()) resident->erase(c);
        const StreamerStats st = s.stats();
        if (st.in_flight == 0 && st.ready == 0 && st.resident == st.wanted) break;
    }
    return delivered;
}

} // namespace

TEST(Streamer, TheWantedSetIsWithinTheRadiusNearestAndInViewFirst) {
    auto counting = std::make_shared<Counting>();
    TileStreamer<int> s(small_options(), [counting](TileCoord c) { return (*counting)(c); });
    s.update({50, 0, 50}, {1, 0, 0});
    const auto& w = s.wanted();
    ASSERT_FALSE(w.empty());
    EXPECT_EQ(w.front(), (TileCoord{0, 0})) << "the camera's own tile first";
    for (TileCoord c : w) EXPECT_LE(std::hypot((c.x + 0.5) * 100 - 50, (c.z + 0.5) * 100 - 50), 320.0);
    // Of two tiles at the same distance, the one ahead (+x) comes before the one behind.
    const auto pos = [&](TileCoord c) { return std::find(w.begin(), w.end(), c) - w.begin(); };
    EXPECT_LT(pos({2, 0}), pos({-2, 0}));
    EXPECT_LT(pos({1, 0}), pos({-1, 0}));
    s.wait_idle();
}

TEST(Streamer, HysteresisKeepsTilesUntilTheyAreBeyondTheMargin) {
    auto counting = std::make_shared<Counting>();
    TileStreamer<int> s(small_options(), [counting](TileCoord c) { return (*counting)(c); });
    std::set<TileCoord> resident;
    settle(s, {50, 0, 50}, {1, 0, 0}, &resident);
    ASSERT_TRUE(resident.count({-3, 0}));  // centre 300 m away
    // 100 m further: tile (-3, 0) is 400 m away, beyond the radius but inside the margin.
    settle(s, {150, 0, 50}, {1, 0, 0}, &resident);
    EXPECT_TRUE(resident.count({-3, 0})) << "dropped inside the hysteresis margin";
    // 300 m further: 600 m, beyond radius + margin.
    settle(s, {350, 0, 50}, {1, 0, 0}, &resident);
    EXPECT_FALSE(resident.count({-3, 0}));
    EXPECT_GT(s.stats().dropped, 0u);
}

TEST(Streamer, RequestsForTilesThatLeftBeforeStartingAreCancelled) {
    std::mutex m;
    std::condition_variable cv;
    bool open = false;
    std::atomic<int> built{0};
    StreamerOptions o = small_options();
    o.threads = 1;
    o.max_in_flight = 4;
    TileStreamer<int> s(o, [&](TileCoord c) {
        std::unique_lock<std::mutex> lock(m);
        cv.wait(lock, [&] { return open; });
        ++built;
        return std::make_shared<const int>(static_cast<int>(c.x));
    });
    s.update({50, 0, 50}, {1, 0, 0});  // four requests; the one worker blocks on the first
    EXPECT_EQ(s.stats().in_flight, 4u);
    s.update({100050, 0, 50}, {1, 0, 0});  // far away: all four leave the wanted set
    {
        std::lock_guard<std::mutex> lock(m);
        open = true;
    }
    cv.notify_all();
    s.wait_idle();
    const StreamerStats st = s.stats();
    EXPECT_GE(st.cancelled, 3u) << "queued requests must not be built";
    EXPECT_EQ(static_cast<uint64_t>(built.load()), st.generated) << "only the request already running was built";
    TileStreamer<int>::Finished f;
    while (s.pop_finished(f)) EXPECT_GT(f.coord.x, 900) << "a dropped tile must not be handed out";
}

TEST(Streamer, ATileThatComesBackIsTakenFromTheLruNotRebuilt) {
    auto counting = std::make_shared<Counting>();
    StreamerOptions o = small_options();
    o.lru_tiles = 100;  // room for everything dropped on the way out and back
    TileStreamer<int> s(o, [counting](TileCoord c) { return (*counting)(c); });
    settle(s, {50, 0, 50}, {1, 0, 0});
    const int first = counting->builds;
    settle(s, {650, 0, 50}, {1, 0, 0});  // (0, 0) is now 600 m away: dropped into the LRU
    const int second = counting->builds;
    settle(s, {50, 0, 50}, {1, 0, 0});  // and back
    EXPECT_GT(s.stats().from_cache, 0u);
    EXPECT_LT(counting->builds - second, first) << "returning tiles should mostly come from the LRU";
}

TEST(Streamer, MemoryStaysBoundedHoweverFarTheCameraGoes) {
    auto counting = std::make_shared<Counting>();
    TileStreamer<int> s(small_options(), [counting](TileCoord c) { return (*counting)(c); });
    std::set<TileCoord> resident;
    size_t peak = 0;
    for (int step = 0; step < 80; ++step) {  // 80 × 60 m = 48 tiles travelled
        settle(s, {50.0 + 60.0 * step, 0, 50.0 + 20.0 * step}, {3, 0, 1}, &resident);
        const StreamerStats st = s.stats();
        peak = std::max(peak, st.resident + st.cached + st.ready);
    }
    const StreamerStats st = s.stats();
    EXPECT_GT(st.generated, 200u);
    EXPECT_GT(st.dropped, 100u);
    // Resident: the disc of radius + margin (about 70 tiles of 100 m); plus the LRU's 16.
    EXPECT_LT(peak, 110u);
    EXPECT_EQ(resident.size(), st.resident);
}
