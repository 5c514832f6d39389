// The abuse suite: every command run with malformed, out-of-range, overflowing, NaN/inf/-0, huge
// and hostile inputs (damaged world files, images and caches). Each case asserts the exit status
// (2: a bad command line, 1: bad input found at run time), that the message names what is wrong,
// that the process neither crashed, aborted nor hung (a 60 s limit), and that it left nothing
// behind: every file in the working directory is byte for byte as it was, and no file was added.
#include "support/test_support.hpp"

#include "patchwork/world_params.hpp"

#include <gtest/gtest.h>
#include <sqlite3.h>
#include <stb_image_write.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

namespace patchwork {
namespace {

namespace fs = std::filesystem;

struct Case {
    std::string args;     ///< shell-quoted arguments (after the binary)
    int exit;             ///< the expected exit status
    std::string message;  ///< a substring the output must contain
};

// ----------------------------------------------------------------------------------------------
// Fixtures: one directory of hostile inputs, made once for the whole suite.
// ----------------------------------------------------------------------------------------------

void write_file(const fs::path& p, const std::string& bytes) {
    std::ofstream out(p, std::ios::binary);
    out << bytes;
}

uint32_t crc32(const std::string& bytes) {
    uint32_t c = 0xffffffffu;
    for (unsigned char b : bytes) {
        c ^= b;
        for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xedb88320u & (0u - (c & 1u)));
    }
    return ~c;
}

std::string be32(uint32_t v) {
    return {static_cast<char>(v >> 24), static_cast<char>(v >> 16), static_cast<char>(v >> 8), static_cast<char>(v)};
}

std::string png_chunk(const std::string& type, const std::string& data) { return be32(static_cast<uint32_t>(data.size())) + type + data + be32(crc32(type + data)); }

// A PNG whose header claims width x height 16-bit grey pixels, followed by a little image data:
// a valid header that would need gigabytes to decode.
std::string png_claiming(uint32_t width, uint32_t height) {
    std::string ihdr = be32(width) + be32(height) + std::string("\x10\x00\x00\x00\x00", 5);
    const std::string idat = std::string("\x78\x9c\x63\x60\x00\x00\x00\x02\x00\x01", 10);  // zlib of a few zero bytes
    return std::string("\x89PNG\r\n\x1a\n", 8) + png_chunk("IHDR", ihdr) + png_chunk("IDAT", idat) + png_chunk("IEND", "");
}

void sql(const fs::path& db, const std::string& statement) {
    sqlite3* h = nullptr;
    ASSERT_EQ(sqlite3_open(db.c_str(), &h), SQLITE_OK);
    char* err = nullptr;
    const int rc = sqlite3_exec(h, statement.c_str(), nullptr, nullptr, &err);
    const std::string msg = err ? err : "";
    sqlite3_free(err);
    sqlite3_exec(h, "PRAGMA journal_mode=DELETE", nullptr, nullptr, nullptr);
    sqlite3_close(h);
    ASSERT_EQ(rc, SQLITE_OK) << statement << ": " << msg;
}

class Abuse : public ::testing::Test {
protected:
    static void SetUpTestSuite() {
        dir_ = new test::TempDir();
        const fs::path d = dir_->path();
        fs::create_directory(d / "adir");
        fs::create_directory(d / "outdir");
        fs::create_directory(d / "outdir" / "water.obj");  // a later rename of the export fails
        fs::create_directory(d / "outdir" / "heightfield.obj");
        write_file(d / "afile", "not a directory\n");
        write_file(d / "world.toml", "seed = 3\n[tile]\nsamples = 65\nsize_m = 64.0\n");
        write_file(d / "type.toml", "seed = \"three\"\n");
        write_file(d / "unknown.toml", "[noise]\nwobble = 2\n");
        write_file(d / "syntax.toml", "[noise\noctaves = 3\n");
        write_file(d / "nan.toml", "[sampling]\nmax_error = nan\n");
        write_file(d / "inf.toml", "[noise]\nlacunarity = inf\n");
        write_file(d / "bigint.toml", "seed = 99999999999999999999\n");
        write_file(d / "binary.toml", std::string("\x00\xff\xfe\x01seed\x00=", 10));
        write_file(d / "deep.toml", std::string(5000, '[') + "\n");
        write_file(d / "huge.toml", "# " + std::string(1 << 21, 'x') + "\n");
        write_file(d / "notpng.png", "this is not an image\n");
        write_file(d / "empty.png", "");
        write_file(d / "huge.png", png_claiming(20000, 20000));
        write_file(d / "wide.png", png_claiming(1u << 30, 2));
        write_file(d / "truncated.png", png_claiming(64, 64).substr(0, 40));
        // A small image whose IDAT chunk claims 1.5 GB (found by fuzzing: stb reserved it).
        write_file(d / "idat-claims.png", png_claiming(9, 9).substr(0, 33) + be32(1526726838u) + "IDAT" + std::string(40, '\x5a'));
        {
            const unsigned char one = 7;
            stbi_write_png((d / "tiny.png").c_str(), 1, 1, 1, &one, 1);
            std::vector<unsigned char> px(32 * 32);
            for (size_t k = 0; k < px.size(); ++k) px[k] = static_cast<unsigned char>(k * 37);
            stbi_write_png((d / "small.png").c_str(), 32, 32, 1, px.data(), 32);
        }
        write_file(d / "notdb.db", "hello, I am not a database\n");
        write_file(d / "empty.db", "");
        sql(d / "other.db", "CREATE TABLE t (a); INSERT INTO t VALUES (1)");

        // A good cache of a small world, then copies of it damaged one way each.
        std::string out;
        ASSERT_EQ(test::run_patchwork("bake --region 0:1,0:0 --cache '" + (d / "good.db").string() + "' --world '" +
                                          (d / "world.toml").string() + "' --quiet",
                                      out),
                  0)
            << out;
        ASSERT_EQ(test::run_patchwork("bake --region 0:1,0:0 --cache '" + (d / "other-world.db").string() + "' --world '" +
                                          (d / "world.toml").string() + "' --seed 4 --quiet",
                                      out),
                  0)
            << out;
        const std::vector<std::pair<std::string, std::string>> damaged = {
            {"meta-hash", "UPDATE metadata SET value = 'zz' WHERE name = 'world_hash'"},
            {"meta-hash-wrong", "UPDATE metadata SET value = '0123456789abcdef' WHERE name = 'world_hash'"},
            {"meta-null", "DELETE FROM metadata WHERE name = 'world'"},
            {"meta-world", "UPDATE metadata SET value = 'seed = -5' WHERE name = 'world'"},
            {"meta-world-syntax", "UPDATE metadata SET value = '[[[' WHERE name = 'world'"},
            {"meta-format", "UPDATE metadata SET value = '99' WHERE name = 'format_version'"},
            {"meta-generator", "UPDATE metadata SET value = 'abc' WHERE name = 'generator_version'"},
            {"meta-old-generator", "UPDATE metadata SET value = '1' WHERE name = 'generator_version'"},
            {"no-metadata", "DROP TABLE metadata"},
            {"no-tiles", "DROP TABLE tiles"},
            {"no-contents", "DROP TABLE contents"},
            {"key-text", "UPDATE tiles SET x = 'abc' WHERE x = 0"},
            {"key-level", "UPDATE tiles SET lod = 99 WHERE x = 0"},
            {"key-far", "UPDATE tiles SET x = 4611686018427387904 WHERE x = 0"},
            {"row-short", "UPDATE tiles SET data = x'00' WHERE x = 1"},
            {"row-text", "UPDATE tiles SET data = 'text' WHERE x = 1"},
            {"row-swapped", "UPDATE tiles SET x = 5 WHERE x = 1"},
            {"request-bad", "UPDATE requests SET shard_n = 0"},
            {"request-text", "UPDATE requests SET x0 = 'far'"},
        };
        for (const auto& [name, statement] : damaged) {
            fs::copy_file(d / "good.db", d / (name + ".db"));
            sql(d / (name + ".db"), statement);
        }
        // A row whose header claims 1 GiB from 16 bytes of payload, with a correct checksum of
        // those bytes: the size must be refused before anything is allocated.
        fs::copy_file(d / "good.db", d / "row-claims.db");
        {
            std::string row(56, '\0');
            const auto put = [&](size_t at, uint64_t v, int bytes) {
                for (int k = 0; k < bytes; ++k) row[at + k] = static_cast<char>(v >> (8 * k));
            };
            put(0, 0x43545750u, 4), put(4, 1, 4), put(8, kGeneratorVersion, 4), put(16, uint64_t{1} << 30, 8), put(24, 16, 8);
            std::string hex;
            for (unsigned char c : row) {
                char b[3];
                std::snprintf(b, sizeof b, "%02x", c);
                hex += b;
            }
            sql(d / "row-claims.db", "UPDATE tiles SET data = x'" + hex + "' WHERE x = 1");
        }
        // A cache left in WAL mode at rest (as caches written before the writer switched back):
        // reading it must still create nothing beside it.
        fs::copy_file(d / "good.db", d / "wal-at-rest.db");
        {
            sqlite3* h = nullptr;
            ASSERT_EQ(sqlite3_open((d / "wal-at-rest.db").c_str(), &h), SQLITE_OK);
            ASSERT_EQ(sqlite3_exec(h, "PRAGMA journal_mode=WAL", nullptr, nullptr, nullptr), SQLITE_OK);
            sqlite3_close(h);
            ASSERT_FALSE(fs::exists(d / "wal-at-rest.db-wal"));
        }
        // A shard set with one shard missing.
        for (int k : {0, 1, 3})
            ASSERT_EQ(test::run_patchwork("bake --region -2:1,-2:1 --shard " + std::to_string(k) + "/4 --cache '" +
                                              (d / ("shard-" + std::to_string(k) + ".db")).string() + "' --world '" +
                                              (d / "world.toml").string() + "' --quiet",
                                          out),
                      0)
                << out;
    }
    static void TearDownTestSuite() {
        delete dir_;
        dir_ = nullptr;
    }

    // Every file under the fixture directory with its size and modification time (to the
    // nanosecond), directories as "<dir>": any write shows.
    static std::map<std::string, std::string> snapshot() {
        std::map<std::string, std::string> files;
        for (const auto& e : fs::recursive_directory_iterator(dir_->path()))
            files[fs::relative(e.path(), dir_->path()).string()] =
                e.is_directory() ? "<dir>"
                                 : std::to_string(e.file_size()) + "@" + std::to_string(e.last_write_time().time_since_epoch().count());
        return files;
    }

    static void run_cases(const std::vector<Case>& cases, const char* binary = PATCHWORK_BINARY) {
        std::printf("abuse: %zu cases\n", cases.size());
        for (const Case& c : cases) {
            SCOPED_TRACE(c.args);
            const auto before = snapshot();
            std::string out;
            const auto start = std::chrono::steady_clock::now();
            const int rc = test::run_command("cd '" + dir_->path().string() + "' && timeout 60 '" + binary + "' " + c.args, out);
            EXPECT_NE(rc, 124) << "hung (killed after 60 s)";
            if (const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); s > 0.5)
                std::printf("abuse: %.1f s for %s\n", s, c.args.c_str());
            EXPECT_EQ(rc, c.exit) << out;
            EXPECT_NE(out.find(c.message), std::string::npos) << "expected '" << c.message << "' in: " << out;
            for (const char* crash : {"terminate called", "Assertion", "what():", "Segmentation", "Aborted", "AddressSanitizer", "runtime error"})
                EXPECT_EQ(out.find(crash), std::string::npos) << out;
            // One line of reason (and a usage hint for command-line errors), not a dump.
            EXPECT_LE(std::count(out.begin(), out.end(), '\n'), 12) << out;
            const auto after = snapshot();
            if (after != before) {
                for (const auto& [name, bytes] : after)
                    if (!before.count(name)) ADD_FAILURE() << "left behind: " << name;
                    else if (before.at(name) != bytes) ADD_FAILURE() << "changed: " << name;
                for (const auto& [name, bytes] : before)
                    if (!after.count(name)) ADD_FAILURE() << "removed: " << name;
            }
            if (::testing::Test::HasFailure()) return;  // one broken case is enough to read
        }
    }

    static test::TempDir* dir_;
};

test::TempDir* Abuse::dir_ = nullptr;

// Values every integer option must refuse, with the phrase the refusal contains.
const std::vector<std::string> kBadIntegers = {"''", "abc", "1.5", "0x10", "nan", "inf", "-inf", "1e3", "99999999999999999999",
                                               "-99999999999999999999", "' 1'", "1,", "--1"};
// Values every number option must refuse.
const std::vector<std::string> kBadNumbers = {"''", "abc", "nan", "-nan", "inf", "-inf", "1e309", "-1e309", "0x1p3", "1,5", "' 1'"};

// Cases for one option: every malformed value, exit 2, the message names the option.
void malformed(std::vector<Case>& cases, const std::string& command, const std::string& option, const std::vector<std::string>& values) {
    for (const std::string& v : values) cases.push_back({command + " --" + option + " " + v, 2, "--" + option});
}

TEST_F(Abuse, CommandLineStructure) {
    std::vector<Case> cases = {
        {"nosuchcommand", 2, "unknown command 'nosuchcommand'"},
        {"tile --x 0 --z 0 --frobnicate 1", 2, "unknown option '--frobnicate'"},
        {"tile --x 0 --z 0 stray", 2, "unexpected argument 'stray'"},
        {"tile --x 0 --z 0 --x 1", 2, "given twice"},
        {"tile --x", 2, "'--x' needs a value"},
        {"tile --x 0 --z 0 --json=yes", 2, "takes no value"},
        {"tile --x=0 --z=0 --level=13", 2, "--level"},
        {"tile --z 0", 2, "'tile' needs --x"},
        {"tile -- --x 0", 2, "unexpected argument '--'"},
        {"export --out o", 2, "needs --region"},
        {"export --region 0:0,0:0", 2, "needs --out"},
        {"export --region 0:0,0:0 --out o --format fbx", 2, "--format fbx"},
        {"export --region 0:0,0:0 --out o --fov 30", 2, "--fov applies to --view exports only"},
        {"export --region 0:0,0:0 --out o --format gltf --instancing cpu", 2, "--instancing cpu: expected gpu or nodes"},
        {"export --region 0:0,0:0 --out o --instancing nodes", 2, "--instancing applies to --format gltf only"},
        {"export --format 3dtiles --region 0:0,0:0 --out o --instancing nodes", 2, "--instancing applies to --format gltf only"},
        {"export --region 0:0,0:0 --out o --quantize", 2, "--quantize applies to --format gltf only"},
        {"export --format 3dtiles --region 0:0,0:0 --out o --quantize", 2, "--quantize applies to --format gltf only"},
        {"export --region 0:0,0:0 --out o --format gltf --quantize=yes", 2, "option '--quantize' takes no value"},
        {"bake --cache c.db", 2, "needs --region"},
        {"bake --region 0:0,0:0", 2, "needs --cache"},
        {"cache", 2, "expected a subcommand"},
        {"cache frob x.db", 2, "unknown subcommand 'frob'"},
        {"cache info", 2, "usage: patchwork cache info FILE"},
        {"cache info a.db b.db", 2, "usage: patchwork cache info FILE"},
        {"cache verify good.db --frob", 2, "unknown option '--frob'"},
        {"cache merge out.db", 2, "usage: patchwork cache merge"},
        {"cache merge good.db good.db", 2, "is both the output and an input"},
        {"cache info --require-complete good.db", 2, "unknown option"},
        {"render", 2, "needs --out"},
        {"render --out r.png --mode fancy", 2, "--mode"},
        {"render --out r.png --pixel-error 2", 2, "applies to far views only"},
        {"heightfield --image small.png", 2, "needs --out"},
        {"heightfield --image small.png --out o --color purple", 2, "--color"},
        {"mesh-image", 2, "needs --image"},
        {"bench --tiles 0", 2, "--tiles"},
        {"models --out", 2, "'--out' needs a value"},
    };
    // Very long and very many arguments.
    cases.push_back({"tile --x 0 --z 0 --set " + std::string(100000, 'k') + "=1", 1, "unknown parameter"});
    std::string many = "tile --x 0 --z 0";
    for (int k = 0; k < 2000; ++k) many += " --set seed=" + std::to_string(k);
    cases.push_back({many + " --frob", 2, "unknown option '--frob'"});
    run_cases(cases);
}

TEST_F(Abuse, IntegerAndNumberOptions) {
    std::vector<Case> cases;
    malformed(cases, "tile --z 0", "x", kBadIntegers);
    malformed(cases, "tile --x 0", "z", kBadIntegers);
    malformed(cases, "tile --x 0 --z 0", "level", kBadIntegers);
    cases.push_back({"tile --x 9223372036854775807 --z 0", 2, "--x 9223372036854775807: out of range"});
    cases.push_back({"tile --x -9223372036854775808 --z 0", 2, "out of range"});
    cases.push_back({"tile --x 0 --z 2251799813685247", 2, "--z 2251799813685247: out of range"});
    cases.push_back({"tile --x 0 --z 0 --level -1", 2, "--level -1: out of range"});
    cases.push_back({"tile --x 549755813888 --z 0 --level 12", 2, "--x 549755813888: out of range"});
    malformed(cases, "export --region 0:0,0:0 --out o", "threads", kBadIntegers);
    cases.push_back({"export --region 0:0,0:0 --out o --threads 0", 2, "--threads 0: out of range"});
    cases.push_back({"export --region 0:0,0:0 --out o --threads 100000", 2, "--threads 100000: out of range"});
    malformed(cases, "bake --region 0:0,0:0 --cache c.db", "threads", kBadIntegers);
    malformed(cases, "bench --quick", "tiles", kBadIntegers);
    malformed(cases, "bench --quick", "level", kBadIntegers);
    malformed(cases, "render --out r.png", "spp", kBadIntegers);
    malformed(cases, "render --out r.png", "bounces", kBadIntegers);
    malformed(cases, "render --out r.png", "fov", kBadIntegers);
    malformed(cases, "mesh-image --image small.png", "max-triangles", kBadIntegers);
    malformed(cases, "mesh-image --image small.png", "max-error", kBadNumbers);
    cases.push_back({"mesh-image --image small.png --max-error -0.5", 2, "--max-error"});
    cases.push_back({"mesh-image --image small.png --max-error 2", 2, "--max-error"});
    const std::string view = "export --view 0,500,0 --look-at 100,0,100 --per-tile --out o";
    malformed(cases, view, "fov", kBadNumbers);
    malformed(cases, view, "pixel-error", kBadNumbers);
    malformed(cases, view, "view-distance", kBadNumbers);
    for (const char* v : {"0", "-0", "-5", "1e300"}) {
        cases.push_back({view + " --view-distance " + std::string(v), 2, "--view-distance"});
        cases.push_back({view + " --pixel-error " + std::string(v), 2, "--pixel-error"});
        cases.push_back({view + " --fov " + std::string(v), 2, "--fov"});
    }
    const std::string far = "render --out r.png --camera 0,500,0 --look-at 100,0,100";
    malformed(cases, far, "view-distance", kBadNumbers);
    malformed(cases, far, "pixel-error", kBadNumbers);
    cases.push_back({"render --out r.png --mode pathtrace --size 8192x8192 --spp 100000", 2, "more than 2^30 samples"});
    run_cases(cases);
}

TEST_F(Abuse, VectorsSizesLevelsAndShards) {
    std::vector<Case> cases;
    const std::string view = "export --look-at 100,0,100 --per-tile --out o --view";
    for (const char* v : {"''", "1,2", "1,2,3,4", "a,b,c", "nan,0,0", "0,inf,0", "0,0,-inf", "1e309,0,0", "'1;2;3'", "1,,3", ",1,2,3"})
        cases.push_back({view + " " + v, 2, "--view"});
    cases.push_back({"export --view 1e300,500,0 --look-at 0,0,0 --per-tile --out o", 2, "--view: x and z must lie within"});
    cases.push_back({"export --view 0,500,0 --look-at 0,500,0 --per-tile --out o", 2, "--look-at must differ from --view"});
    cases.push_back({"export --view 0,-5000,0 --look-at 10,-5000,0 --per-tile --out o", 2, "below the ground"});
    cases.push_back({"render --out r.png --camera 0,500,0 --look-at 0,500,0", 2, "--look-at must differ"});
    cases.push_back({"render --out r.png --camera nan,1,1", 2, "--camera"});
    cases.push_back({"render --out r.png --camera 0,500,0 --look-at 1e300,0,0", 2, "--look-at: x and z must lie within"});
    for (const char* s : {"''", "x", "100", "100x", "x100", "7x7", "8193x100", "100x99999999999", "-100x100", "100x100x100", "1e3x1e3", "0x0"})
        cases.push_back({"render --out r.png --size " + std::string(s), 2, "--size"});
    for (const char* l : {"''", ":", "1:", ":1", "3:2", "-1:2", "0:13", "a:b", "0:2:4", "99999999999:1"})
        cases.push_back({"bake --region 0:0,0:0 --cache c.db --levels " + std::string(l), 2, "--levels"});
    for (const char* s : {"''", "1", "1/", "/4", "4/4", "5/4", "-1/4", "0/0", "a/b", "1/4/8", "0/99999999999"})
        cases.push_back({"bake --region 0:0,0:0 --cache c.db --shard " + std::string(s), 2, "--shard"});
    run_cases(cases);
}

TEST_F(Abuse, ServeAndTheTilesetExport) {
    std::vector<Case> cases;
    for (const char* option : {"port", "threads", "io-threads", "queue", "builds-per-client", "connections", "memory-mb", "root-level"})
        malformed(cases, "serve", option, kBadIntegers);
    cases.push_back({"serve --port 65536", 2, "--port 65536: out of range"});
    cases.push_back({"serve --port -1", 2, "--port"});
    cases.push_back({"serve --root-level 0", 2, "--root-level 0: out of range"});
    cases.push_back({"serve --root-level 14", 2, "--root-level 14: out of range"});
    cases.push_back({"serve --threads 0", 2, "--threads 0: out of range"});
    cases.push_back({"serve --queue 0", 2, "--queue 0: out of range"});
    cases.push_back({"serve --connections 0", 2, "--connections 0: out of range"});
    cases.push_back({"serve --builds-per-client 0", 2, "--builds-per-client 0: out of range"});
    cases.push_back({"serve --builds-per-client -3", 2, "--builds-per-client"});
    cases.push_back({"serve --io-threads 0", 2, "--io-threads 0: out of range"});
    for (const char* t : {"head-timeout", "idle-timeout"}) {
        cases.push_back({"serve --" + std::string(t) + " 0", 2, "--" + std::string(t) + " 0"});
        cases.push_back({"serve --" + std::string(t) + " -1", 2, "--" + std::string(t)});
        cases.push_back({"serve --" + std::string(t) + " nan", 2, "--" + std::string(t)});
    }
    for (const char* r : {"''", "1:0,0:0", "a:b,0:0", "0:0", "0:0,0:0,0:0"})
        cases.push_back({"serve --region " + std::string(r), 2, "--region"});
    cases.push_back({"serve --region 0:256,0:0", 2, "--region 0:256,0:0 leaves the tileset's root -256:255,-256:255"});
    for (const char* l : {"''", "3:2", "-1:2", "a:b", "0:13"})
        cases.push_back({"serve --levels " + std::string(l), 2, "--levels"});
    cases.push_back({"serve --levels 0:9", 2, "--levels 0:9 go beyond level 8"});
    cases.push_back({"serve --levels 0:4 --root-level 4", 2, "--levels 0:4 go beyond level 3"});
    cases.push_back({"serve --cache-only", 2, "--cache-only needs --cache"});
    cases.push_back({"serve --cache-only --cache no-such.db", 2, "--cache no-such.db: no such file"});
    cases.push_back({"serve --access-log no-such-dir/log.txt", 2, "--access-log"});
    cases.push_back({"serve --access-log .", 2, "--access-log"});
    for (const char* a : {"''", "localhost", "1.2.3", "1.2.3.4,", "::1,x", "10.0.0.1/8"})
        cases.push_back({"serve --trusted-proxy " + std::string(a), 2, "--trusted-proxy"});
    for (const char* g : {"''", "1", "1,", ",1", "a,b", "1,2,3,4", "nan,0", "0,inf", "1e400,0", "0,0,1e9", "0x10,0"})
        for (const char* cmd : {"serve", "export --format 3dtiles --region 0:0,0:0 --out o"})
            cases.push_back({std::string(cmd) + " --georeference " + g, 2, "--georeference"});
    cases.push_back({"serve --georeference 90.5,0", 2, "--georeference 90.5,0: the latitude must lie in [-90, 90] degrees"});
    cases.push_back({"serve --georeference -91,0", 2, "the latitude must lie in [-90, 90]"});
    cases.push_back({"serve --georeference 0,180.1", 2, "the longitude must lie in [-180, 180]"});
    cases.push_back({"serve --georeference 0,0,-20000", 2, "the height must lie in"});
    for (const char* c : {"''", "zstd", "MESHOPT", "meshopt,none"}) cases.push_back({"serve --compression " + std::string(c), 2, "--compression"});
    cases.push_back({"export --region 0:0,0:0 --out o --compression meshopt", 2, "--compression applies to --format gltf and 3dtiles only"});
    cases.push_back({"export --format gltf --region 0:0,0:0 --out o --georeference 1,2", 2, "--georeference applies to --format 3dtiles only"});
    cases.push_back({"export --format gltf --region 0:0,0:0 --out o --gzip", 2, "--gzip applies to --format 3dtiles only"});
    cases.push_back({"serve --frob", 2, "unknown option '--frob'"});
    cases.push_back({"serve --web-root no-such-dir", 1, "--web-root 'no-such-dir' is not a directory"});
    cases.push_back({"serve --web-root good.db", 1, "is not a directory"});
    cases.push_back({"serve --port 0 --bind 999.1.1.1", 1, "cannot listen on 999.1.1.1:0"});
    cases.push_back({"serve --port 0 --cache notdb.db", 1, "not a Patchwork tile cache"});
    cases.push_back({"serve --port 0 --cache good.db", 1, "good.db"});  // made for another world
    const std::string tiles = "export --format 3dtiles --region 0:0,0:0 --out o";
    cases.push_back({tiles + " --levels 0:9", 1, "levels 0:9 are not within 0:8"});
    cases.push_back({tiles + " --levels 0:3 --root-level 3", 1, "levels 0:3 are not within 0:2"});
    cases.push_back({"export --format 3dtiles --region 256:256,0:0 --out o", 1, "leaves the tileset's root -256:255,-256:255"});
    cases.push_back({"export --format 3dtiles --region 0:0,0:0 --out .", 1, "holds files but no export record"});
    cases.push_back({"export --format 3dtiles --region 0:0,0:0 --out good.db", 1, "'good.db' exists and is not a directory"});
    for (const char* k : {"3/3", "0/0", "1", "-1/2", "a/b", "1/2/3"}) cases.push_back({tiles + " --shard " + k, 2, "expected K/N with 0 <= K < N"});
    cases.push_back({"export --region 0:0,0:0 --out o --shard 0/2", 2, "--shard applies to --format 3dtiles only"});
    cases.push_back({tiles + " --from-cache nosuch.db", 1, "nosuch.db"});
    cases.push_back({tiles + " --from-cache notdb.db", 1, "not a Patchwork tile cache"});
    cases.push_back({tiles + " --regenerate 5", 2, "--regenerate applies to --verify only"});
    cases.push_back({"export --verify no-such-dir", 1, "'no-such-dir': no such directory"});
    cases.push_back({"export --verify .", 1, "holds no export record"});
    cases.push_back({"export --verify . --region 0:0,0:0", 2, "--region does not apply to --verify"});
    cases.push_back({"export --verify . --regenerate x", 2, "--regenerate x"});
    cases.push_back({"export --verify . --regenerate -1", 2, "--regenerate -1"});
    cases.push_back({tiles + " --per-tile", 2, "--per-tile does not apply to --format 3dtiles"});
    cases.push_back({tiles + " --root-level 14", 2, "--root-level 14: out of range"});
    malformed(cases, tiles, "root-level", kBadIntegers);
    for (const char* l : {"''", "3:2", "0:13", "a:b"}) cases.push_back({tiles + " --levels " + std::string(l), 2, "--levels"});
    cases.push_back({"export --region 0:0,0:0 --out o --levels 0:1", 2, "--levels applies to --format 3dtiles only"});
    cases.push_back({"export --region 0:0,0:0 --out o --no-viewer", 2, "--no-viewer applies to --format 3dtiles only"});
    run_cases(cases);
}

TEST_F(Abuse, Regions) {
    std::vector<Case> cases;
    const std::vector<std::string> bad = {"''",
                                          "0:0",
                                          "0,0",
                                          "0:0,0",
                                          "a:b,c:d",
                                          "1:0,0:0",
                                          "0:0,1:0",
                                          "0:0,0:0,0:0",
                                          "-2147483648:2147483647,0:0",
                                          "0:0,-2147483648:2147483647",
                                          "0:9223372036854775807,0:0",
                                          "-9223372036854775808:0,0:0",
                                          "0:99999999999999999999,0:0",
                                          "1125899906842624:1125899906842624,0:0",
                                          "0:0x10,0:0",
                                          "' 0:0,0:0'"};
    for (const std::string& r : bad) {
        cases.push_back({"export --out o --region " + r, 2, "--region"});
        cases.push_back({"bake --cache c.db --region " + r, 2, "--region"});
        cases.push_back({"render --out r.png --region " + r, 2, "--region"});
    }
    // Valid regions too large for the command: refused by size, before any work or allocation.
    cases.push_back({"export --out o --region 0:64,0:64", 1, "export writes at most 4096"});
    cases.push_back({"export --out o --region -1073741824:1073741823,-1073741824:1073741823", 1, "export writes at most"});
    cases.push_back({"render --out r.png --region 0:40,0:40", 1, "render takes at most 1024"});
    cases.push_back({"bake --cache c.db --region -1073741824:1073741823,-1073741824:1073741823", 1, "one bake makes at most"});
    cases.push_back({"bake --cache c.db --region 0:4095,0:4096", 1, "one bake makes at most"});
    run_cases(cases);
}

TEST_F(Abuse, WorldFilesAndOverrides) {
    std::vector<Case> cases = {
        {"tile --x 0 --z 0 --world adir", 1, "world file 'adir' is not a regular file"},
        {"tile --x 0 --z 0 --world missing.toml", 1, "cannot read world file 'missing.toml'"},
        {"tile --x 0 --z 0 --world type.toml", 1, "type.toml:1: seed must be an integer"},
        {"tile --x 0 --z 0 --world unknown.toml", 1, "unknown parameter 'noise.wobble'"},
        {"tile --x 0 --z 0 --world syntax.toml", 1, "syntax.toml:"},
        {"tile --x 0 --z 0 --world nan.toml", 1, "sampling.max_error"},
        {"tile --x 0 --z 0 --world inf.toml", 1, "noise.lacunarity"},
        {"tile --x 0 --z 0 --world bigint.toml", 1, "bigint.toml"},
        {"tile --x 0 --z 0 --world binary.toml", 1, "binary.toml"},
        {"tile --x 0 --z 0 --world deep.toml", 1, "deep.toml"},
        {"tile --x 0 --z 0 --world huge.toml", 1, "larger than 1 MiB"},
        {"tile --x 0 --z 0 --world good.db", 1, "good.db"},
        {"tile --x 0 --z 0 --seed -1", 2, "--seed -1: out of range"},
        {"tile --x 0 --z 0 --seed 9223372036854775808", 2, "--seed"},
        {"tile --x 0 --z 0 --seed abc", 2, "--seed abc: expected an integer"},
        {"tile --x 0 --z 0 --set seed", 1, "expected key=value"},
        {"tile --x 0 --z 0 --set =3", 1, "expected key=value"},
        {"tile --x 0 --z 0 --set nope=3", 1, "unknown parameter 'nope'"},
        {"tile --x 0 --z 0 --set seed=9223372036854775808", 1, "seed"},
        {"tile --x 0 --z 0 --set sampling.mode=magic", 1, "sampling.mode"},
        {"tile --x 0 --z 0 --set noise.lacunarity=", 1, "noise.lacunarity"},
        {"tile --x 0 --z 0 --set noise.lacunarity=inf", 1, "noise.lacunarity"},
        {"tile --x 0 --z 0 --set noise.lacunarity=1e999", 1, "noise.lacunarity"},
        {"tile --x 0 --z 0 --set noise.octaves=1e999", 1, "noise.octaves"},
        {"tile --x 0 --z 0 --set noise.octaves=", 1, "noise.octaves"},
    };
    // Every numeric parameter: NaN, infinities, values past each end of its range, junk, and
    // -0 where the range starts at 0.
    WorldParams defaults;
    visit_params(defaults, [&](const ParamInfo& info, const auto& value) {
        using T = std::decay_t<decltype(value)>;
        if constexpr (std::is_same_v<T, std::string>) {
            cases.push_back({"tile --x 0 --z 0 --set " + std::string(info.key) + "=not-a-choice", 1, std::string(info.key)});
        } else {
            const std::string key(info.key);
            std::vector<std::string> values = {"abc"};
            if constexpr (std::is_same_v<T, double>) {
                for (const char* v : {"nan", "-inf"}) values.push_back(v);
                values.push_back(std::to_string(info.min - 1.0 - std::abs(info.min)));
                if (info.max < 1e300) values.push_back(std::to_string(info.max * 2.0 + 1.0));
            } else {
                values.push_back("1.5");
                values.push_back(std::to_string(static_cast<int64_t>(info.min) - 1));
                if (info.max < 9e18) values.push_back(std::to_string(static_cast<int64_t>(info.max) + 1));
            }
            for (const std::string& v : values) cases.push_back({"tile --x 0 --z 0 --set " + key + "=" + v, 1, key});
        }
    });
    run_cases(cases);
}

TEST_F(Abuse, Images) {
    std::vector<Case> cases;
    for (const char* cmd : {"heightfield --out o --image", "mesh-image --image"}) {
        const std::string c(cmd);
        cases.push_back({c + " missing.png", 1, "cannot open image 'missing.png'"});
        cases.push_back({c + " adir", 1, "adir"});
        cases.push_back({c + " notpng.png", 1, "'notpng.png' is not a readable image"});
        cases.push_back({c + " empty.png", 1, "'empty.png' is not a readable image"});
        cases.push_back({c + " truncated.png", 1, "truncated.png"});
        cases.push_back({c + " tiny.png", 1, "is 1x1"});
        cases.push_back({c + " huge.png", 1, "is 20000x20000"});
        cases.push_back({c + " wide.png", 1, "wide.png"});
        cases.push_back({c + " idat-claims.png", 1, "PNG chunk IDAT claims 1526726838 bytes, 36 follow"});
        cases.push_back({c + " world.toml", 1, "'world.toml' is not a readable image: not a PNG file"});
    }
    for (const char* s : {"0,1,1", "-1,1,1", "1e308,1,1", "1,1e7,1", "1,1", "1,1,1,1", "nan,1,1", "1,inf,1", "a,b,c"})
        cases.push_back({"heightfield --image small.png --out o --scale " + std::string(s), 2, "--scale"});
    run_cases(cases);
}

TEST_F(Abuse, Outputs) {
    std::vector<Case> cases = {
        // A file where a directory must go, a directory under a file.
        {"export --region 0:0,0:0 --out afile --world world.toml", 1, "afile"},
        {"export --region 0:0,0:0 --out afile/sub --world world.toml", 1, "afile"},
        {"heightfield --image small.png --out afile", 1, "afile"},
        {"models --out afile", 1, "afile"},
        // One target of the set is a directory: refused before any file of it is renamed.
        {"export --region 0:0,0:0 --out outdir --world world.toml", 1, "outdir/heightfield.obj': it exists and is not a regular file"},
        {"heightfield --image small.png --out outdir", 1, "outdir/heightfield.obj': it exists and is not a regular file"},
        // A failure after the output directory was made leaves no directory behind.
        {"export --region 0:0,0:0 --out newdir/deeper --world world.toml --set tile.samples=2050", 1, "tile.samples"},
        {"render --out adir --region 0:0,0:0", 2, "--out adir: is a directory"},
        {"render --out nodir/r.png --region 0:0,0:0", 2, "no directory 'nodir'"},
        {"mesh-image --image small.png --out adir", 2, "--out adir: is a directory"},
        {"bench --quick --csv adir", 2, "--csv adir: is a directory"},
        {"bench --quick --plot nodir/p.png", 2, "--plot nodir/p.png: no directory 'nodir'"},
    };
    run_cases(cases);
}

TEST_F(Abuse, Caches) {
    std::vector<Case> cases;
    for (const char* sub : {"info", "verify"}) {
        const std::string c = std::string("cache ") + sub + " ";
        cases.push_back({c + "missing.db", 1, "cannot open cache 'missing.db': no such file"});
        cases.push_back({c + "adir", 1, "cannot open cache 'adir': not a regular file"});
        cases.push_back({c + "notdb.db", 1, "'notdb.db' is not a Patchwork tile cache (not an SQLite database)"});
        cases.push_back({c + "empty.db", 1, "'empty.db' is not a Patchwork tile cache"});
        cases.push_back({c + "other.db", 1, "'other.db' is not a Patchwork tile cache"});
        cases.push_back({c + "no-metadata.db", 1, "'no-metadata.db' is not a Patchwork tile cache"});
        cases.push_back({c + "meta-hash.db", 1, "cache 'meta-hash.db' has damaged metadata: world_hash 'zz'"});
        cases.push_back({c + "meta-hash-wrong.db", 1, "is not the hash of its stored world"});
        cases.push_back({c + "meta-null.db", 1, "cache 'meta-null.db' has damaged metadata: no stored world"});
        cases.push_back({c + "meta-world.db", 1, "its stored world is invalid: parameter seed = -5"});
        cases.push_back({c + "meta-world-syntax.db", 1, "its stored world is invalid"});
        cases.push_back({c + "meta-format.db", 1, "has format version '99'"});
        cases.push_back({c + "meta-generator.db", 1, "generator_version 'abc'"});
        cases.push_back({c + "request-bad.db", 1, "a request row has shard 0/0"});
        cases.push_back({c + "request-text.db", 1, "a request row holds 'far'"});
    }
    // A cache without one of its tables names the file and the table, in every command.
    for (const std::string c : {"cache info ", "cache verify ", "cache merge merged.db ", "bake --region 0:0,0:0 --cache ",
                                "serve --port 0 --cache ", "export --format 3dtiles --region 0:0,0:0 --out o --from-cache "}) {
        cases.push_back({c + "no-tiles.db", 1, "cache 'no-tiles.db' is damaged: it has no tiles table"});
        cases.push_back({c + "no-contents.db", 1, "cache 'no-contents.db' has damaged metadata: format version 2 without its contents table"});
    }
    cases.push_back({"cache verify key-text.db", 1, "tile row (lod 0, x 'abc', z 0): its key is not three integers"});
    cases.push_back({"cache verify key-level.db", 1, "its level is outside [0, 12]"});
    cases.push_back({"cache verify key-far.db", 1, "outside the world"});
    cases.push_back({"cache verify row-short.db", 1, "bad tile L0 (1, 0): corrupt tile: shorter than its header"});
    cases.push_back({"cache verify row-text.db", 1, "bad tile L0 (1, 0): corrupt tile"});
    cases.push_back({"cache verify row-swapped.db", 1, "the row holds tile L0 (1, 0)"});
    cases.push_back({"cache verify row-claims.db", 1, "claims 1073741824 uncompressed bytes from a payload of 16"});
    cases.push_back({"cache verify meta-old-generator.db", 1, "made by generator version 1"});
    // Merging: every input is checked before the output is touched; a new output appears only
    // when the merge succeeds.
    for (const char* in : {"notdb.db", "meta-world.db", "key-text.db", "row-short.db", "row-claims.db", "row-swapped.db", "request-text.db"})
        cases.push_back({std::string("cache merge merged.db good.db ") + in, 1, in});
    cases.push_back({"cache merge merged.db good.db other-world.db", 1, "different world parameters"});
    cases.push_back({"cache merge merged.db meta-old-generator.db", 1, "generator version 1"});
    cases.push_back({"cache merge --require-complete merged.db shard-0.db shard-1.db shard-3.db", 1, "shards missing: 2"});
    cases.push_back({"cache merge other-world.db good.db", 1, "was made for world"});
    cases.push_back({"cache merge notdb.db good.db", 1, "notdb.db"});
    // Baking into caches it must refuse: the file is not changed (not even switched to WAL).
    cases.push_back({"bake --region 0:1,0:0 --cache good.db --world world.toml --seed 9", 1, "was made for world"});
    cases.push_back({"bake --region 0:1,0:0 --cache meta-old-generator.db --world world.toml", 1, "generator version 1"});
    cases.push_back({"bake --region 0:1,0:0 --cache notdb.db", 1, "not an SQLite database"});
    cases.push_back({"bake --region 0:1,0:0 --cache other.db", 1, "not a Patchwork tile cache"});
    cases.push_back({"bake --region 0:1,0:0 --cache meta-world.db --world world.toml", 1, "its stored world is invalid"});
    cases.push_back({"bake --region 0:1,0:0 --cache adir", 1, "not a regular file"});
    cases.push_back({"bake --region 0:1,0:0 --cache afile/c.db", 1, "afile/c.db"});
    run_cases(cases);
    run_cases({{"--cache key-text.db --frames 1", 1, "key-text.db"}, {"--frames abc", 2, "--frames abc"}, {"--world adir", 1, "adir"}},
              PATCHWORK_VIEWER);
}

TEST_F(Abuse, ReadOnlyCommandsLeaveACacheAsItWas) {
    // Read-only commands on good caches succeed and change nothing: no -wal or -shm beside them.
    std::vector<Case> cases = {
        {"cache info good.db", 0, "requested      region 0:1,0:0 levels 0:0: 2 of 2 tiles, complete"},
        {"cache verify good.db", 0, "2 tiles good, 0 bad"},
        {"cache info shard-1.db", 0, "in 4 shards"},
        {"cache info wal-at-rest.db", 0, "2 of 2 tiles, complete"},
        {"cache verify wal-at-rest.db", 0, "2 tiles good, 0 bad"},
    };
    run_cases(cases);
}

} // namespace
} // namespace patchwork
