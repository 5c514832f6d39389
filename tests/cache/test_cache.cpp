// The tile cache: the stored form, refusals, resumable and sharded bakes, kill -9, corruption.
#include "patchwork/bake.hpp"
#include "patchwork/cached_tile.hpp"
#include "patchwork/build_tile.hpp"
#include "patchwork/error.hpp"
#include "patchwork/tile_cache.hpp"
#include "patchwork/tile_codec.hpp"

#include "support/test_support.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <map>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

using namespace patchwork;

namespace {

std::map<TileKey, std::vector<uint8_t>> rows_of(const std::string& path) {
    TileCache c = TileCache::open_existing(path, TileCache::Mode::ReadOnly);
    std::map<TileKey, std::vector<uint8_t>> rows;
    for (const TileKey& k : c.keys()) rows[k] = *c.get(k);
    return rows;
}

BakeOptions region(int64_t x0, int64_t x1, int64_t z0, int64_t z1) {
    BakeOptions o;
    o.region = {x0, x1, z0, z1};
    return o;
}

} // namespace

TEST(TileCache, ACacheOfAnotherWorldIsRefusedUnlessForcedNew) {
    test::TempDir dir;
    const std::string path = (dir.path() / "c.db").string();
    bake(path, test::small_world(1), region(0, 1, 0, 0));
    try {
        TileCache c(path, test::small_world(2), TileCache::Mode::ReadWrite);
        FAIL() << "opened a cache of another world";
    } catch (const Error& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find(hash_hex(params_hash(test::small_world(1)))), std::string::npos) << m;
        EXPECT_NE(m.find(hash_hex(params_hash(test::small_world(2)))), std::string::npos) << m;
    }
    TileCache fresh(path, test::small_world(2), TileCache::Mode::ReadWrite, true);
    EXPECT_EQ(fresh.count(), 0u);
    EXPECT_EQ(fresh.world_hash(), params_hash(test::small_world(2)));
    EXPECT_THROW(TileCache((dir.path() / "no" / "such" / "c.db").string(), test::small_world(), TileCache::Mode::ReadWrite), Error);
    std::ofstream((dir.path() / "text.db").string()) << "not a database";
    EXPECT_THROW(TileCache::open_existing((dir.path() / "text.db").string(), TileCache::Mode::ReadOnly), Error);
}

TEST(Bake, ARerunResumesAndShardsMergeIntoTheSameCacheAsOneBake) {
    test::TempDir dir;
    const WorldParams p = test::small_world();
    const std::string whole = (dir.path() / "whole.db").string();
    const BakeResult a = bake(whole, p, region(-3, 3, -2, 2));
    EXPECT_EQ(a.generated, 35u);
    const BakeResult again = bake(whole, p, region(-3, 3, -2, 2));
    EXPECT_EQ(again.generated, 0u);
    EXPECT_EQ(again.already, 35u);

    std::vector<std::string> shards;
    uint64_t sum = 0;
    for (uint32_t k = 0; k < 3; ++k) {
        shards.push_back((dir.path() / ("s" + std::to_string(k) + ".db")).string());
        BakeOptions o = region(-3, 3, -2, 2);
        o.shard_k = k, o.shard_n = 3, o.threads = 1;
        sum += bake(shards.back(), p, o).generated;
    }
    EXPECT_EQ(sum, 35u) << "the shards are disjoint and cover the region";
    std::string out;
    const std::string merged = (dir.path() / "merged.db").string();
    ASSERT_EQ(test::run_patchwork("cache merge '" + merged + "' '" + shards[0] + "' '" + shards[1] + "' '" + shards[2] + "'", out), 0) << out;
    EXPECT_EQ(rows_of(merged), rows_of(whole));
    // Caches of different worlds do not merge.
    const std::string other = (dir.path() / "other.db").string();
    bake(other, test::small_world(9), region(0, 0, 0, 0));
    EXPECT_EQ(test::run_patchwork("cache merge '" + (dir.path() / "new.db").string() + "' '" + whole + "' '" + other + "'", out), 1);
    EXPECT_NE(out.find("different world"), std::string::npos) << out;
    EXPECT_EQ(test::run_patchwork("cache merge '" + merged + "' '" + other + "'", out), 1);
    EXPECT_NE(out.find("was made for world"), std::string::npos) << out;
}

TEST(Bake, AKilledBakeLeavesOnlyWholeTilesAndARerunCompletesIt) {
    test::TempDir dir;
    const std::string path = (dir.path() / "killed.db").string(), clean = (dir.path() / "clean.db").string();
    const std::string args = "bake --region 0:15,0:15 --threads 1 --quiet --cache '" + path + "'";
    const pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
        ::execl("/bin/sh", "sh", "-c", (std::string("exec '") + PATCHWORK_BINARY + "' " + args + " >/dev/null 2>&1").c_str(), nullptr);
        ::_exit(127);
    }
    // Wait until some batches are committed, then kill -9 in the middle of the bake.
    uint64_t seen = 0;
    for (int k = 0; k < 400 && seen < 40; ++k) {
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
        try {
            seen = TileCache::open_existing(path, TileCache::Mode::ReadOnly).count();
        } catch (const Error&) {
        }
    }
    ::kill(pid, SIGKILL);
    int status = 0;
    ::waitpid(pid, &status, 0);
    ASSERT_TRUE(WIFSIGNALED(status)) << "the bake finished before it could be killed";
    const auto partial = rows_of(path);
    EXPECT_GT(partial.size(), 0u);
    EXPECT_LT(partial.size(), 256u);
    for (const auto& [c, bytes] : partial) EXPECT_NO_THROW(decode_tile(bytes)) << c.x << "," << c.z;
    std::string out;
    ASSERT_EQ(test::run_patchwork(args, out), 0) << out;
    bake(clean, WorldParams{}, region(0, 15, 0, 15));
    EXPECT_EQ(rows_of(path), rows_of(clean)) << "the resumed cache must equal an uninterrupted bake";
}

TEST(Bake, AFlippedByteIsReportedByVerifyAndRegeneratedOnLoad) {
    test::TempDir dir;
    const std::string path = (dir.path() / "c.db").string();
    const WorldParams p = test::small_world();
    bake(path, p, region(0, 2, 0, 1));
    {
        TileCache c(path, p, TileCache::Mode::ReadWrite);
        std::vector<uint8_t> row = *c.get(TileKey{0, 1, 1});
        row[row.size() / 2] ^= 0x20;
        c.put({{TileKey{0, 1, 1}, row}});
    }
    std::string out;
    EXPECT_EQ(test::run_patchwork("cache verify '" + path + "'", out), 1);
    EXPECT_NE(out.find("bad tile L0 (1, 1)"), std::string::npos) << out;
    EXPECT_NE(out.find("5 tiles good, 1 bad"), std::string::npos) << out;
    TileCache c(path, p, TileCache::Mode::ReadOnly);
    const Terrain terrain(p);
    std::string reported;
    bool from_cache = true;
    const Tile t = load_or_build(c.get(TileKey{0, 1, 1}), terrain, TileKey{0, 1, 1}, [&](const std::string& m) { reported = m; }, &from_cache);
    EXPECT_FALSE(from_cache);
    EXPECT_NE(reported.find("building it again"), std::string::npos) << reported;
    BuildContext ctx;
    EXPECT_EQ(t.canonical_encoding(), build_tile(terrain, TileCoord{1, 1}, ctx).canonical_encoding());
    load_or_build(c.get(TileKey{0, 0, 0}), terrain, TileKey{0, 0, 0}, {}, &from_cache);
    EXPECT_TRUE(from_cache);
    load_or_build(c.get(TileKey{0, 7, 7}), terrain, TileKey{0, 7, 7}, {}, &from_cache);
    EXPECT_FALSE(from_cache) << "a tile missing from the cache is built";
}

TEST(Bake, AnUnwritableTargetIsAClearError) {
    std::string out;
    EXPECT_EQ(test::run_patchwork("bake --region 0:0,0:0 --cache /nonexistent/dir/c.db", out), 1);
    EXPECT_NE(out.find("cannot write to cache '/nonexistent/dir/c.db': its directory '/nonexistent/dir' does not exist"), std::string::npos)
        << out;
    EXPECT_EQ(test::run_patchwork("bake --region 0:0,0:0 --cache /tmp/x.db --shard 3/2", out), 2);
    EXPECT_NE(out.find("--shard"), std::string::npos) << out;
}

TEST(Bake, AFullDiskIsAClearErrorAndKeepsWhatWasCommitted) {
    // A file-size limit stands in for a full disk: with SIGXFSZ ignored, writes past it fail
    // the way they fail on a full disk.
    test::TempDir dir;
    const std::string path = (dir.path() / "c.db").string();
    bake(path, WorldParams{}, region(0, 1, 0, 1));
    const auto before = rows_of(path);
    ASSERT_EQ(before.size(), 4u);
    const auto blocks = std::filesystem::file_size(path) / 512 + 64;
    const std::string cmd = "sh -c \"trap '' XFSZ; ulimit -f " + std::to_string(blocks) + "; exec '" + PATCHWORK_BINARY +
                            "' bake --region 0:9,0:9 --quiet --cache '" + path + "'\"";
    std::string out;
    EXPECT_EQ(test::run_command(cmd, out), 1) << out;
    EXPECT_NE(out.find("cannot write to cache"), std::string::npos) << out;
    const auto after = rows_of(path);
    for (const auto& [c, bytes] : before) {
        ASSERT_TRUE(after.count(c)) << "lost a committed tile";
        EXPECT_EQ(after.at(c), bytes);
    }
    for (const auto& [c, bytes] : after) EXPECT_NO_THROW(decode_tile(bytes));
}

// A tile that cannot be built (here: beyond the world's coordinate range, a region that only
// code can make: parse_region refuses it) stops the bake with a message naming it; before, the
// exception escaped a worker while the writer ran and the process aborted.
TEST(Bake, ATileThatCannotBeBuiltStopsTheBakeWithItsNameNotAnAbort) {
    test::TempDir dir;
    BakeOptions o;
    const int64_t far = max_tile_coord(0) + 1;
    o.region = {far, far + 1, 0, 0};
    try {
        bake((dir.path() / "far.db").string(), test::small_world(), o);
        FAIL() << "the bake should have stopped";
    } catch (const Error& e) {
        const std::string what = e.what();
        // Either of the two tiles may fail first (workers run in any order).
        EXPECT_TRUE(what.find("tile L0 (" + std::to_string(far) + ", 0)") != std::string::npos ||
                    what.find("tile L0 (" + std::to_string(far + 1) + ", 0)") != std::string::npos)
            << what;
        EXPECT_NE(what.find("outside the world"), std::string::npos) << what;
    }
}

TEST(Bake, ARegionTooLargeForOneBakeIsRefusedBeforeTheCacheIsMade) {
    test::TempDir dir;
    std::string out;
    const std::string db = (dir.path() / "big.db").string();
    EXPECT_EQ(test::run_patchwork("bake --quiet --region -20000:20000,-20000:20000 --cache '" + db + "'", out), 1) << out;
    EXPECT_NE(out.find("1600080001 tiles"), std::string::npos) << out;
    EXPECT_FALSE(std::filesystem::exists(db));
    EXPECT_EQ(test::run_patchwork("bake --quiet --region 0:9223372036854775807,0:0 --cache '" + db + "'", out), 2) << out;
    EXPECT_NE(out.find("outside the world"), std::string::npos) << out;
}

TEST(BakeRequest, EachBakeRecordsItsRequestAndCoverageNamesMissingShardsAndTiles) {
    test::TempDir dir;
    const WorldParams p = test::small_world();
    std::vector<std::string> shards;
    for (uint32_t k : {0u, 1u, 3u}) {
        shards.push_back((dir.path() / ("s" + std::to_string(k) + ".db")).string());
        BakeOptions o = region(-4, 3, -4, 3);
        o.level_max = 1;
        o.shard_k = k, o.shard_n = 4;
        bake(shards.back(), p, o);
    }
    std::vector<BakeRequest> requests;
    std::vector<TileKey> keys;
    for (const std::string& s : shards) {
        TileCache c = TileCache::open_existing(s, TileCache::Mode::ReadOnly);
        const auto r = c.requests();
        ASSERT_EQ(r.size(), 1u);
        EXPECT_EQ(r[0].region.x0, -4);
        EXPECT_EQ(r[0].level_max, 1);
        EXPECT_EQ(r[0].shard_n, 4u);
        requests.insert(requests.end(), r.begin(), r.end());
        for (const TileKey& k : c.keys()) keys.push_back(k);
    }
    std::sort(keys.begin(), keys.end());
    // Each shard alone is complete; together they lack shard 2, counted exactly.
    auto cov = coverage(requests, keys);
    ASSERT_EQ(cov.size(), 1u);
    EXPECT_EQ(cov[0].shards_missing, std::vector<uint32_t>{2});
    EXPECT_EQ(cov[0].tiles_missing, 0u);
    EXPECT_EQ(cov[0].tiles_expected + cov[0].tiles_in_missing_shards, 64u + 16u);
    uint64_t in_shard2 = 0;
    for (int level = 0; level <= 1; ++level)
        for (const TileKey& k : level_keys({-4, 3, -4, 3}, level)) in_shard2 += in_shard(k, 2, 4);
    EXPECT_EQ(cov[0].tiles_in_missing_shards, in_shard2);
    EXPECT_FALSE(cov[0].complete());
    EXPECT_NE(cov[0].describe().find("shards missing: 2"), std::string::npos) << cov[0].describe();
    // A shard that ran but lost tiles (a cancelled task) is named as incomplete.
    keys.erase(std::find_if(keys.begin(), keys.end(), [](const TileKey& k) { return in_shard(k, 1, 4); }));
    cov = coverage(requests, keys);
    EXPECT_EQ(cov[0].tiles_missing, 1u);
    EXPECT_EQ(cov[0].shards_incomplete, std::vector<uint32_t>{1});
    EXPECT_NE(cov[0].describe().find("1 tiles missing in shard 1"), std::string::npos) << cov[0].describe();
}

TEST(BakeRequest, MergeRequireCompleteRefusesAMissingShardAndAcceptsTheFullSet) {
    test::TempDir dir;
    const WorldParams p = test::small_world();
    std::vector<std::string> shards;
    for (uint32_t k = 0; k < 3; ++k) {
        shards.push_back((dir.path() / ("s" + std::to_string(k) + ".db")).string());
        BakeOptions o = region(-2, 2, -2, 2);
        o.shard_k = k, o.shard_n = 3;
        bake(shards.back(), p, o);
    }
    const std::string merged = (dir.path() / "merged.db").string();
    std::string out;
    EXPECT_EQ(test::run_patchwork("cache merge --require-complete '" + merged + "' '" + shards[0] + "' '" + shards[2] + "'", out), 1) << out;
    EXPECT_NE(out.find("shards missing: 1"), std::string::npos) << out;
    EXPECT_FALSE(std::filesystem::exists(merged)) << "a refused merge writes nothing";
    // Without the flag it merges and warns.
    EXPECT_EQ(test::run_patchwork("cache merge '" + merged + "' '" + shards[0] + "' '" + shards[2] + "'", out), 0) << out;
    EXPECT_NE(out.find("warning: the result is incomplete"), std::string::npos) << out;
    EXPECT_EQ(test::run_patchwork("cache verify '" + merged + "'", out), 1) << out;
    EXPECT_NE(out.find("tiles missing"), std::string::npos) << out;
    // Adding the missing shard completes it; the merged cache records every request.
    EXPECT_EQ(test::run_patchwork("cache merge --require-complete '" + merged + "' '" + shards[1] + "'", out), 0) << out;
    EXPECT_EQ(test::run_patchwork("cache verify '" + merged + "'", out), 0) << out;
    EXPECT_EQ(TileCache::open_existing(merged, TileCache::Mode::ReadOnly).requests().size(), 3u);
    EXPECT_FALSE(std::filesystem::exists(merged + "-wal")) << "a closed cache is one file";
}

TEST(Bake, BakeWithLevelsStoresEveryLevelAndCacheInfoCountsThem) {
    test::TempDir dir;
    const std::string db = (dir.path() / "w.db").string();
    std::string log;
    const std::string world = " --set tile.size_m=64 --set tile.samples=33";
    ASSERT_EQ(test::run_patchwork("bake --region 0:3,0:3 --levels 0:2 --cache '" + db + "' --quiet" + world, log), 0) << log;
    // 16 level-0 tiles, 4 level-1, 1 level-2.
    EXPECT_NE(log.find("baked 21 tiles"), std::string::npos) << log;
    ASSERT_EQ(test::run_patchwork("cache info '" + db + "'", log), 0) << log;
    EXPECT_NE(log.find("level 0        16 tiles"), std::string::npos) << log;
    EXPECT_NE(log.find("level 2        1 tiles"), std::string::npos) << log;
    ASSERT_EQ(test::run_patchwork("cache verify '" + db + "' --regenerate", log), 0) << log;
    EXPECT_NE(log.find("21 tiles good, 0 bad"), std::string::npos) << log;
    EXPECT_EQ(test::run_patchwork("bake --region 0:1,0:1 --levels 3:1 --cache '" + db + "'" + world, log), 2);
    EXPECT_NE(log.find("--levels"), std::string::npos) << log;
}

TEST(TileCache, ContentRowsAreCheckedAgainstTheirHashAndAFormatOneCacheGainsTheirTable) {
    test::TempDir dir;
    const std::string path = (dir.path() / "c.db").string();
    const WorldParams p = test::small_world();
    {
        TileCache c(path, p, TileCache::Mode::ReadWrite);
        c.put_contents({{TileKey{0, 1, 2}, "meshopt4", {1, 2, 3}}, {TileKey{0, 1, 2}, "meshopt4.gz", {4, 5}}});
        const std::vector<ContentRow> rows = c.get_contents(TileKey{0, 1, 2});
        ASSERT_EQ(rows.size(), 2u);
        EXPECT_EQ(rows[0].encoding, "meshopt4");
        EXPECT_EQ(rows[0].data, (std::vector<uint8_t>{1, 2, 3}));
        EXPECT_EQ(rows[0].hash, hash_bytes(rows[0].data.data(), 3));
        EXPECT_TRUE(c.get_contents(TileKey{0, 2, 2}).empty());
        EXPECT_EQ(c.content_count(), 2u);
        EXPECT_EQ(c.content_bytes(), 5u);
    }
    // A damaged row is refused, never returned.
    ASSERT_EQ(std::system(("sqlite3 '" + path + "' \"UPDATE contents SET data = x'010203ff' WHERE encoding = 'meshopt4'\"").c_str()), 0);
    {
        TileCache c(path, p, TileCache::Mode::ReadOnly);
        try {
            c.get_contents(TileKey{0, 1, 2});
            ADD_FAILURE() << "a row that does not match its hash was returned";
        } catch (const Error& e) {
            EXPECT_NE(std::string(e.what()).find("meshopt4 content row of tile L0 (1, 2) does not match its hash"), std::string::npos) << e.what();
        }
    }
    // A format-1 cache (before contents): read as one without content rows; a writer adds the table.
    ASSERT_EQ(std::system(("sqlite3 '" + path + "' \"DROP TABLE contents; UPDATE metadata SET value = '1' WHERE name = 'format_version'\"").c_str()), 0);
    {
        TileCache c(path, p, TileCache::Mode::ReadOnly);
        EXPECT_TRUE(c.get_contents(TileKey{0, 1, 2}).empty());
        EXPECT_EQ(c.content_count(), 0u);
        EXPECT_THROW(c.put_contents({{TileKey{0, 1, 2}, "meshopt4", {1}}}), Error);
    }
    {
        TileCache c(path, p, TileCache::Mode::ReadWrite);
        EXPECT_EQ(c.metadata("format_version"), "2");
        c.put_contents({{TileKey{0, 1, 2}, "meshopt4", {7}}});
        EXPECT_EQ(c.get_contents(TileKey{0, 1, 2}).size(), 1u);
    }
}

TEST(Bake, ContentRowsBakeVerifyAndMergeWhole) {
    test::TempDir dir;
    const std::string a = (dir.path() / "a.db").string(), b = (dir.path() / "b.db").string(), merged = (dir.path() / "m.db").string();
    std::string out;
    ASSERT_EQ(test::run_patchwork("bake --quiet --content --region 0:1,0:1 --cache '" + a + "' --seed 7", out), 0) << out;
    ASSERT_EQ(test::run_patchwork("bake --quiet --region 2:3,0:1 --cache '" + b + "' --seed 7", out), 0) << out;
    ASSERT_EQ(test::run_patchwork("cache verify --regenerate '" + a + "'", out), 0) << out;
    EXPECT_NE(out.find("4 tiles good, 0 bad, 8 content rows good, 0 bad"), std::string::npos) << out;
    ASSERT_EQ(test::run_patchwork("cache info '" + a + "'", out), 0) << out;
    EXPECT_NE(out.find("contents       8 rows"), std::string::npos) << out;
    EXPECT_NE(out.find("(meshopt4, meshopt4.gz)"), std::string::npos) << out;
    ASSERT_EQ(test::run_patchwork("cache merge '" + merged + "' '" + a + "' '" + b + "'", out), 0) << out;
    EXPECT_NE(out.find("merged 8 tiles and 8 content rows"), std::string::npos) << out;
    ASSERT_EQ(test::run_patchwork("cache verify --regenerate '" + merged + "'", out), 0) << out;
    // A damaged content row is found, and named.
    ASSERT_EQ(std::system(("sqlite3 '" + merged + "' \"UPDATE contents SET data = x'00', hash = 0 WHERE x = 1 AND z = 1 AND encoding = 'meshopt4'\"").c_str()), 0);
    ASSERT_EQ(test::run_patchwork("cache verify '" + merged + "'", out), 1) << out;
    EXPECT_NE(out.find("bad meshopt4 content row of tile L0 (1, 1)"), std::string::npos) << out;
}
