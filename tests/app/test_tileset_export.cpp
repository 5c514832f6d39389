// export --format 3dtiles at any size: shards into one directory, resuming a killed run, the
// directory's record refusing another export, --verify naming what is wrong, --from-cache.
#include "support/test_support.hpp"

#include "patchwork/world_params.hpp"

#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <thread>

using namespace patchwork;
namespace fs = std::filesystem;

namespace {

// A small world (64 m tiles) in a file, for the command line.
std::string world_file(const test::TempDir& dir) {
    const fs::path f = dir.path() / "small.toml";
    std::ofstream(f) << to_canonical_toml(test::small_world());
    return f.string();
}

std::string export_args(const std::string& world, const fs::path& out, const std::string& extra = "", const std::string& levels = "0:2",
                        const std::string& region = "-8:7,-8:7") {
    return "export --format 3dtiles --region " + region + " --levels " + levels + " --root-level 6 --quiet --world '" + world +
           "' --out '" + out.string() + "' " + extra;
}

std::string read(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// Every file under `dir` but the manifests, by relative path.
std::map<std::string, std::string> files_of(const fs::path& dir) {
    std::map<std::string, std::string> out;
    for (const auto& e : fs::recursive_directory_iterator(dir)) {
        const std::string rel = fs::relative(e.path(), dir).generic_string();
        if (e.is_regular_file() && rel.rfind("manifests/", 0) != 0) out[rel] = read(e.path());
    }
    return out;
}

// The files of `a` and `b` are the same paths with the same bytes.
void expect_same_files(const fs::path& a, const fs::path& b) {
    const std::map<std::string, std::string> fa = files_of(a), fb = files_of(b);
    ASSERT_GT(fa.size(), 100u);
    EXPECT_EQ(fa.size(), fb.size());
    for (const auto& [path, bytes] : fa) {
        const auto it = fb.find(path);
        if (it == fb.end()) ADD_FAILURE() << path << " is missing from " << b;
        else EXPECT_TRUE(it->second == bytes) << path << " differs";
    }
}

} // namespace

TEST(TilesetExport, ThreeShardsIntoOneDirectoryWriteTheFilesOfOneRunAndVerify) {
    test::TempDir dir;
    const std::string world = world_file(dir);
    std::string out;
    ASSERT_EQ(test::run_patchwork(export_args(world, dir.path() / "one"), out), 0) << out;
    for (int k = 0; k < 3; ++k) {
        ASSERT_EQ(test::run_patchwork(export_args(world, dir.path() / "sharded", "--shard " + std::to_string(k) + "/3"), out), 0) << out;
        EXPECT_NE(out.find("(shard " + std::to_string(k) + "/3)"), std::string::npos) << out;
    }
    expect_same_files(dir.path() / "one", dir.path() / "sharded");
    ASSERT_EQ(test::run_patchwork("export --verify '" + (dir.path() / "sharded").string() + "' --regenerate 10", out), 0) << out;
    EXPECT_NE(out.find("0 missing, 0 not in a manifest, 0 wrong, 0 stray; 10 tiles built again, 0 differ"), std::string::npos) << out;
    for (int k = 0; k < 3; ++k) EXPECT_NE(out.find("shard " + std::to_string(k) + "/3: "), std::string::npos) << out;
}

TEST(TilesetExport, AKilledExportRerunWithTheSameArgumentsCompletesToTheSameFiles) {
    test::TempDir dir;
    const std::string world = world_file(dir);
    const fs::path killed = dir.path() / "killed", manifest = killed / "manifests" / "shard-0-of-1.txt";
    std::string out;
    ASSERT_EQ(test::run_patchwork(export_args(world, dir.path() / "whole", "", "0:3"), out), 0) << out;
    // One thread, so the run is still going when the first files are listed; killed there.
    const std::string cmd = std::string(PATCHWORK_BINARY) + " " + export_args(world, killed, "--threads 1", "0:3");
    const pid_t pid = fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
        execl("/bin/sh", "sh", "-c", ("exec " + cmd + " >/dev/null 2>&1").c_str(), static_cast<char*>(nullptr));
        _exit(127);
    }
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (std::chrono::steady_clock::now() < deadline) {
        // Past the subtrees, some tiles listed.
        const std::string listed = read(manifest);
        if (std::count(listed.begin(), listed.end(), '\n') > 80 && listed.find(".glb") != std::string::npos) break;
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    kill(pid, SIGKILL);
    int status = 0;
    waitpid(pid, &status, 0);
    ASSERT_TRUE(WIFSIGNALED(status)) << "the export finished before it could be killed";
    ASSERT_FALSE(fs::exists(killed / "tileset.json")) << "tileset.json comes last";
    // Verify sees the run unfinished, and names what is missing.
    ASSERT_EQ(test::run_patchwork("export --verify '" + killed.string() + "'", out), 1) << out;
    EXPECT_NE(out.find("not complete"), std::string::npos) << out;
    EXPECT_NE(out.find("missing: "), std::string::npos) << out;

    ASSERT_EQ(test::run_patchwork(export_args(world, killed, "", "0:3"), out), 0) << out;
    EXPECT_EQ(out.find(" 0 of the "), std::string::npos) << "the rerun skipped nothing: " << out;
    expect_same_files(dir.path() / "whole", killed);
    ASSERT_EQ(test::run_patchwork("export --verify '" + killed.string() + "'", out), 0) << out;
}

TEST(TilesetExport, ADirectoryHoldingAnotherExportOrOtherFilesIsRefusedNamingWhatDiffers) {
    test::TempDir dir;
    const std::string world = world_file(dir);
    const fs::path d = dir.path() / "site";
    std::string out;
    ASSERT_EQ(test::run_patchwork(export_args(world, d), out), 0) << out;
    const std::map<std::string, std::string> before = files_of(d);
    // The same export again: continued, nothing left to do.
    ASSERT_EQ(test::run_patchwork(export_args(world, d), out), 0) << out;
    EXPECT_NE(out.find("exported 0 tiles"), std::string::npos) << out;
    const std::vector<std::pair<std::string, std::string>> others = {
        {export_args(world, d, "", "0:3"), "levels 0:3 here, 0:2 there"},
        {export_args(world, d, "", "0:2", "-8:8,-8:7"), "region -8:8,-8:7 here, -8:7,-8:7 there"},
        {export_args(world, d, "--compression none"), "tile encoding none4 here, meshopt4 there"},
        {export_args(world, d, "--georeference 46.5,7.9"), "georeference [46.5,7.9,0.0] here, none there"},
        {export_args(world, d, "--gzip"), "gzip siblings on here, off there"},
        {export_args(world, d, "--set seed=8"), "the world "},
    };
    for (const auto& [args, named] : others) {
        const std::string& extra = args;
        EXPECT_EQ(test::run_patchwork(args, out), 1) << extra << ": " << out;
        EXPECT_NE(out.find("holds another export"), std::string::npos) << extra << ": " << out;
        EXPECT_NE(out.find(named), std::string::npos) << extra << ": " << out;
    }
    EXPECT_TRUE(files_of(d) == before) << "a refused export changed the directory";
    // A directory of other files, and a file.
    fs::create_directories(dir.path() / "other");
    std::ofstream(dir.path() / "other" / "notes.txt") << "mine";
    EXPECT_EQ(test::run_patchwork(export_args(world, dir.path() / "other"), out), 1) << out;
    EXPECT_NE(out.find("holds files but no export record"), std::string::npos) << out;
    EXPECT_EQ(fs::directory_iterator(dir.path() / "other")->path().filename(), "notes.txt");
    EXPECT_EQ(test::run_patchwork(export_args(world, dir.path() / "other" / "notes.txt"), out), 1) << out;
    EXPECT_NE(out.find("is not a directory"), std::string::npos) << out;
}

TEST(TilesetExport, VerifyNamesMissingWrongUnlistedAndStrayFilesAndExitsOne) {
    test::TempDir dir;
    const std::string world = world_file(dir);
    const fs::path d = dir.path() / "site";
    std::string out;
    ASSERT_EQ(test::run_patchwork(export_args(world, d, "--gzip"), out), 0) << out;
    ASSERT_EQ(test::run_patchwork("export --verify '" + d.string() + "'", out), 0) << out;
    std::vector<fs::path> tiles;
    for (const auto& e : fs::recursive_directory_iterator(d / "tiles"))
        if (e.is_regular_file()) tiles.push_back(e.path());
    std::sort(tiles.begin(), tiles.end());
    ASSERT_GE(tiles.size(), 3u);
    const std::string rel0 = fs::relative(tiles[0], d).generic_string(), rel1 = fs::relative(tiles[1], d).generic_string();
    fs::remove(tiles[0]);
    {
        std::fstream f(tiles[1], std::ios::in | std::ios::out | std::ios::binary);
        f.seekp(100);
        f.put('\x5a');
    }
    std::ofstream(d / "tiles" / "left.glb.tmp-0-of-1") << "half";
    std::ofstream(d / "viewer.js", std::ios::app) << "// changed";
    // A tile renamed into place but not listed: its run was killed between the two.
    const fs::path manifest = d / "manifests" / "shard-0-of-1.txt";
    std::string text = read(manifest);
    const size_t at = text.find(fs::relative(tiles[2], d).generic_string());
    ASSERT_NE(at, std::string::npos);
    const size_t line = text.rfind('\n', at) + 1;
    text.erase(line, text.find('\n', at) + 1 - line);
    std::ofstream(manifest, std::ios::binary | std::ios::trunc) << text;

    EXPECT_EQ(test::run_patchwork("export --verify '" + d.string() + "'", out), 1) << out;
    EXPECT_NE(out.find("missing: " + rel0), std::string::npos) << out;
    EXPECT_NE(out.find("wrong: " + rel1), std::string::npos) << out;
    EXPECT_NE(out.find("not in any manifest"), std::string::npos) << out;
    EXPECT_NE(out.find("stray (no manifest or record lists it): tiles/left.glb.tmp-0-of-1"), std::string::npos) << out;
    EXPECT_NE(out.find("wrong: viewer.js"), std::string::npos) << out;
    EXPECT_NE(out.find("1 missing, 1 not in a manifest, 2 wrong, 1 stray"), std::string::npos) << out;

    // Rerun: the missing and unlisted tiles are written again; the damaged one, listed, is not
    // (verify found it; --regenerate all proves the rest right).
    ASSERT_EQ(test::run_patchwork(export_args(world, d, "--gzip"), out), 0) << out;
    EXPECT_NE(out.find("exported 2 tiles"), std::string::npos) << out;
    fs::remove(d / "tiles" / "left.glb.tmp-0-of-1");
    EXPECT_EQ(test::run_patchwork("export --verify '" + d.string() + "' --regenerate all", out), 1) << out;
    EXPECT_NE(out.find("0 missing, 0 not in a manifest, 1 wrong, 0 stray"), std::string::npos) << out;
    EXPECT_NE(out.find("built again, differs: " + rel1), std::string::npos) << out;
}

TEST(TilesetExport, FromCacheTakesTheBakedContentRowsAndWritesTheSameFiles) {
    test::TempDir dir;
    const std::string world = world_file(dir);
    const std::string cache = (dir.path() / "world.db").string();
    std::string out;
    ASSERT_EQ(test::run_patchwork("bake --region -8:7,-8:7 --levels 0:1 --content --quiet --world '" + world + "' --cache '" + cache + "'", out), 0)
        << out;
    ASSERT_EQ(test::run_patchwork(export_args(world, dir.path() / "built"), out), 0) << out;
    ASSERT_EQ(test::run_patchwork(export_args(world, dir.path() / "cached", "--from-cache '" + cache + "'"), out), 0) << out;
    // Levels 0 and 1 (256 + 64 tiles) from the cache, level 2 built.
    EXPECT_NE(out.find("320 from the cache"), std::string::npos) << out;
    expect_same_files(dir.path() / "built", dir.path() / "cached");
    // A cache of another world is refused before anything is written.
    EXPECT_EQ(test::run_patchwork(export_args(world, dir.path() / "other", "--set seed=9 --from-cache '" + cache + "'"), out), 1) << out;
    EXPECT_NE(out.find(cache), std::string::npos) << out;
    EXPECT_FALSE(fs::exists(dir.path() / "other"));
}

// A full disk: a small tmpfs of its own, in a user and mount namespace (as root, or where
// unprivileged namespaces are allowed), grown once the export has stopped.
TEST(TilesetExport, AFullDiskStopsTheExportNamingTheFileLeavesNoTemporaryAndARerunWithSpaceCompletesIt) {
    test::TempDir dir;
    const std::string world = world_file(dir);
    const fs::path disk = dir.path() / "disk", copy = dir.path() / "copy";
    fs::create_directories(disk);
    std::string out;
    if (test::run_command("unshare -rm true", out) != 0) GTEST_SKIP() << "no mount namespace here (unshare -rm): " << out;
    ASSERT_EQ(test::run_patchwork(export_args(world, dir.path() / "whole", "--no-viewer"), out), 0) << out;
    const std::string bin = PATCHWORK_BINARY, site = (disk / "site").string();
    const std::string script = "mount -t tmpfs -o size=256k tmpfs '" + disk.string() + "' || exit 99; '" + bin + "' " +
                               export_args(world, site, "--no-viewer") + "; echo \"first=\\$?\"; find '" + site +
                               "' -name '*.tmp-*' | wc -l | sed 's/^/temporaries=/'; mount -o remount,size=64m '" + disk.string() +
                               "' || exit 98; '" + bin + "' " + export_args(world, site, "--no-viewer") + "; echo \"second=\\$?\"; cp -r '" +
                               site + "' '" + copy.string() + "'";
    const int rc = test::run_command("unshare -rm sh -c \"" + script + "\"", out);
    if (rc == 99) GTEST_SKIP() << "this mount namespace cannot mount a tmpfs: " << out;
    ASSERT_EQ(rc, 0) << out;
    EXPECT_NE(out.find("first=1"), std::string::npos) << out;
    EXPECT_NE(out.find("No space left on device"), std::string::npos) << out;
    EXPECT_NE(out.find("cannot write '" + site + "/"), std::string::npos) << "the message names the file: " << out;
    EXPECT_NE(out.find("temporaries=0"), std::string::npos) << out;
    EXPECT_NE(out.find("second=0"), std::string::npos) << out;
    expect_same_files(dir.path() / "whole", copy);
}
