// TileStreamer: wanted-set order, hysteresis, cancellation, the LRU, bounded memory; explicit
// wanted lists at any level, and tiles kept while they are drawn.
#include "lod/tile_streamer.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>

using namespace patchwork;

namespace {

struct Counting {
    std::atomic<int> builds{0};
    std::shared_ptr<const int> operator()(TileKey k) {
        ++builds;
        return std::make_shared<const int>(static_cast<int>(k.level * 1000000 + k.x * 1000 + k.z));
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
size_t settle(TileStreamer<int>& s, glm::dvec3 cam, glm::dvec3 fwd, std::set<TileKey>* resident = nullptr) {
    size_t delivered = 0;
    for (int round = 0; round < 200; ++round) {
        s.update(cam, fwd);
        s.wait_idle();
        TileStreamer<int>::Finished f;
        while (s.pop_finished(f)) {
            ++delivered;
            if (resident) resident->insert(f.key);
        }
        if (resident)
            for (TileKey k : s.take_dropped()) resident->erase(k);
        const StreamerStats st = s.stats();
        if (st.in_flight == 0 && st.ready == 0 && st.resident == st.wanted) break;
    }
    return delivered;
}

// The same for an explicit wanted list and keep list.
void settle_list(TileStreamer<int>& s, const std::vector<TileKey>& wanted, const std::vector<TileKey>& keep, std::set<TileKey>& resident) {
    for (int round = 0; round < 200; ++round) {
        s.update(wanted, keep);
        s.wait_idle();
        TileStreamer<int>::Finished f;
        while (s.pop_finished(f)) resident.insert(f.key);
        for (TileKey k : s.take_dropped()) resident.erase(k);
        const StreamerStats st = s.stats();
        if (st.in_flight == 0 && st.ready == 0 && std::all_of(wanted.begin(), wanted.end(), [&](TileKey k) { return s.resident(k); })) break;
    }
}

// A latch that holds back builds until opened.
struct Gate {
    std::mutex m;
    std::condition_variable cv;
    bool open = false;
    void wait() {
        std::unique_lock<std::mutex> lock(m);
        cv.wait(lock, [&] { return open; });
    }
    void release() {
        {
            std::lock_guard<std::mutex> lock(m);
            open = true;
        }
        cv.notify_all();
    }
};

} // namespace

TEST(Streamer, TheWantedSetIsWithinTheRadiusNearestAndInViewFirst) {
    auto counting = std::make_shared<Counting>();
    TileStreamer<int> s(small_options(), [counting](TileKey k) { return (*counting)(k); });
    s.update({50, 0, 50}, {1, 0, 0});
    const auto& w = s.wanted();
    ASSERT_FALSE(w.empty());
    EXPECT_EQ(w.front(), (TileKey{0, 0, 0})) << "the camera's own tile first";
    for (TileKey c : w) {
        EXPECT_EQ(c.level, 0);
        EXPECT_LE(std::hypot((c.x + 0.5) * 100 - 50, (c.z + 0.5) * 100 - 50), 320.0);
    }
    // Of two tiles at the same distance, the one ahead (+x) comes before the one behind.
    const auto pos = [&](TileKey c) { return std::find(w.begin(), w.end(), c) - w.begin(); };
    EXPECT_LT(pos({0, 2, 0}), pos({0, -2, 0}));
    EXPECT_LT(pos({0, 1, 0}), pos({0, -1, 0}));
    s.wait_idle();
}

TEST(Streamer, HysteresisKeepsTilesUntilTheyAreBeyondTheMargin) {
    auto counting = std::make_shared<Counting>();
    TileStreamer<int> s(small_options(), [counting](TileKey k) { return (*counting)(k); });
    std::set<TileKey> resident;
    settle(s, {50, 0, 50}, {1, 0, 0}, &resident);
    ASSERT_TRUE(resident.count({0, -3, 0}));  // centre 300 m away
    // 100 m further: tile (-3, 0) is 400 m away, beyond the radius but inside the margin.
    settle(s, {150, 0, 50}, {1, 0, 0}, &resident);
    EXPECT_TRUE(resident.count({0, -3, 0})) << "dropped inside the hysteresis margin";
    // 300 m further: 600 m, beyond radius + margin.
    settle(s, {350, 0, 50}, {1, 0, 0}, &resident);
    EXPECT_FALSE(resident.count({0, -3, 0}));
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
    TileStreamer<int> s(o, [&](TileKey c) {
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
    while (s.pop_finished(f)) EXPECT_GT(f.key.x, 900) << "a dropped tile must not be handed out";
}

TEST(Streamer, ATileThatComesBackIsTakenFromTheLruNotRebuilt) {
    auto counting = std::make_shared<Counting>();
    StreamerOptions o = small_options();
    o.lru_tiles = 100;  // room for everything dropped on the way out and back
    TileStreamer<int> s(o, [counting](TileKey k) { return (*counting)(k); });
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
    TileStreamer<int> s(small_options(), [counting](TileKey k) { return (*counting)(k); });
    std::set<TileKey> resident;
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

TEST(Streamer, AnExplicitWantedListAtMixedLevelsIsRequestedInItsOrder) {
    Gate gate;
    std::mutex built_lock;
    std::vector<TileKey> built;
    StreamerOptions o = small_options();
    o.threads = 1;
    o.max_in_flight = 2;
    TileStreamer<int> s(o, [&](TileKey k) {
        gate.wait();
        {
            std::lock_guard<std::mutex> lock(built_lock);
            built.push_back(k);
        }
        return std::make_shared<const int>(k.level * 1000000 + static_cast<int>(k.x * 1000 + k.z));
    });
    const std::vector<TileKey> list{{3, 0, 0}, {0, 5, 5}, {1, -2, 3}, {0, 5, 5}, {kMaxLevel, 0, 0}, {0, 0, 0}, {2, 1, -1}};
    const std::vector<TileKey> unique{{3, 0, 0}, {0, 5, 5}, {1, -2, 3}, {kMaxLevel, 0, 0}, {0, 0, 0}, {2, 1, -1}};
    s.update(list);
    EXPECT_EQ(s.wanted(), unique) << "the list as given, repeats dropped";
    EXPECT_EQ(s.stats().wanted, unique.size());
    EXPECT_EQ(s.stats().in_flight, 2u);
    gate.release();
    s.wait_idle();
    EXPECT_EQ(std::set<TileKey>(built.begin(), built.end()), (std::set<TileKey>{unique[0], unique[1]})) << "the first two requests start first";
    std::set<TileKey> resident;
    settle_list(s, list, {}, resident);
    EXPECT_EQ(resident, std::set<TileKey>(unique.begin(), unique.end()));
    for (TileKey k : unique) EXPECT_TRUE(s.resident(k));
    EXPECT_EQ(s.stats().generated, unique.size()) << "each key built once";
    // Each payload came from its own key, level included.
    s.update(std::vector<TileKey>{});
    s.update(list);  // all back from the LRU
    TileStreamer<int>::Finished f;
    size_t back = 0;
    while (s.pop_finished(f)) {
        EXPECT_EQ(*f.payload, f.key.level * 1000000 + static_cast<int>(f.key.x * 1000 + f.key.z));
        ++back;
    }
    EXPECT_EQ(back, unique.size());
    EXPECT_EQ(s.stats().from_cache, unique.size());
}

TEST(Streamer, TilesThatLeaveTheWantedListAreDroppedUnlessKept) {
    auto counting = std::make_shared<Counting>();
    TileStreamer<int> s(small_options(), [counting](TileKey k) { return (*counting)(k); });
    const TileKey a{0, 0, 0}, b{1, 4, 4}, c{4, -1, 0};
    std::set<TileKey> resident;
    settle_list(s, {a, b, c}, {}, resident);
    ASSERT_EQ(resident.size(), 3u);
    s.update(std::vector<TileKey>{a}, std::vector<TileKey>{b});
    EXPECT_EQ(s.take_dropped(), std::vector<TileKey>{c});
    EXPECT_TRUE(s.resident(b)) << "kept";
    EXPECT_FALSE(s.resident(c));
    EXPECT_EQ(s.stats().resident, 2u);
    EXPECT_EQ(s.wanted(), std::vector<TileKey>{a}) << "keep does not make a tile wanted";
    s.update(std::vector<TileKey>{a});
    EXPECT_EQ(s.take_dropped(), std::vector<TileKey>{b});
    // Keep starts nothing: a kept tile that is not resident stays absent.
    s.update(std::vector<TileKey>{a}, std::vector<TileKey>{{0, 9, 9}});
    s.wait_idle();
    EXPECT_FALSE(s.resident({0, 9, 9}));
    EXPECT_EQ(s.stats().in_flight, 0u);
}

TEST(Streamer, AKeptParentIsNotDroppedUntilItsChildrenAreResident) {
    // The viewer's loop: want the cut, keep what is drawn; the parent is drawn (and so kept)
    // until all four children are resident. One child is held back on the workers.
    const TileKey parent{3, 1, -1};
    const std::vector<TileKey> children{parent.child(0), parent.child(1), parent.child(2), parent.child(3)};
    Gate gate;
    StreamerOptions o = small_options();
    o.threads = 2;
    TileStreamer<int> s(o, [&](TileKey k) {
        if (k == children[3]) gate.wait();
        return std::make_shared<const int>(k.level);
    });
    struct Opener {  // a failed assertion must not leave a worker waiting: the destructor joins it
        Gate& gate;
        ~Opener() { gate.release(); }
    } opener{gate};
    std::set<TileKey> resident;
    settle_list(s, {parent}, {}, resident);
    ASSERT_TRUE(s.resident(parent));

    // Zoom in: the children are wanted; the parent is drawn while any child is missing.
    const auto drawn = [&] {
        const bool all = std::all_of(children.begin(), children.end(), [&](TileKey k) { return s.resident(k); });
        return all ? children : std::vector<TileKey>{parent};
    };
    for (int round = 0; round < 400 && std::count_if(children.begin(), children.end(), [&](TileKey k) { return s.resident(k); }) < 3; ++round) {
        s.update(children, drawn());
        TileStreamer<int>::Finished f;
        while (s.pop_finished(f)) resident.insert(f.key);
        for (TileKey k : s.take_dropped()) resident.erase(k);
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    ASSERT_TRUE(s.resident(children[0]) && s.resident(children[1]) && s.resident(children[2]));
    ASSERT_FALSE(s.resident(children[3]));
    s.update(children, drawn());
    EXPECT_TRUE(s.take_dropped().empty()) << "nothing is dropped while the parent is drawn";
    EXPECT_TRUE(s.resident(parent)) << "three children of four: the parent stays";

    // The last child arrives: the children are drawn, the parent is no longer kept.
    gate.release();
    s.wait_idle();
    s.update(children, drawn());
    TileStreamer<int>::Finished f;
    while (s.pop_finished(f)) resident.insert(f.key);
    ASSERT_TRUE(s.resident(children[3]));
    EXPECT_TRUE(s.resident(parent)) << "still drawn until this frame's drawn set is known";
    s.update(children, drawn());
    EXPECT_EQ(s.take_dropped(), std::vector<TileKey>{parent});
    EXPECT_FALSE(s.resident(parent));
}

// A build that throws must not take the process down (an exception escaping a worker would
// terminate it) nor leave its tile stuck: it is counted, reported, and asked for again.
TEST(TileStreamer, AFailingBuildIsReportedAndRetriedNotFatal) {
    std::atomic<int> calls{0};
    TileStreamer<int> s(small_options(), [&](TileKey k) -> std::shared_ptr<const int> {
        if (k.x == 1 && calls++ < 2) throw std::runtime_error("disk on fire");
        return std::make_shared<const int>(static_cast<int>(k.x));
    });
    const std::vector<TileKey> wanted = {{0, 0, 0}, {0, 1, 0}};
    std::set<TileKey> got;
    for (int round = 0; round < 20 && got.size() < 2; ++round) {
        s.update(wanted, {});
        s.wait_idle();
        TileStreamer<int>::Finished f;
        while (s.pop_finished(f)) got.insert(f.key);
    }
    EXPECT_EQ(got.size(), 2u) << "the failed tile is built once its builder stops failing";
    EXPECT_EQ(s.stats().failed, 2u);
    EXPECT_NE(s.last_error().find("tile L0 (1, 0): disk on fire"), std::string::npos) << s.last_error();
}
