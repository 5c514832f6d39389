// One source, two ways: a static export's tile files are the bytes `serve` sends for those
// tiles, at the same paths, so a site can move between live and static behind one URL.
#include "serve/running_server.hpp"

#include "support/test_support.hpp"

#include <gtest/gtest.h>
#include <httplib.h>

#include <filesystem>
#include <fstream>

using namespace patchwork;
namespace fs = std::filesystem;

TEST(ServeStaticExport, EveryExportedTileIsTheBytesServeSendsAtTheSamePath) {
    test::TempDir dir;
    const fs::path world = dir.path() / "small.toml", out = dir.path() / "site";
    std::ofstream(world) << to_canonical_toml(test::small_world());
    for (const char* compression : {"meshopt", "none"}) {
        SCOPED_TRACE(compression);
        fs::remove_all(out);
        std::string log;
        ASSERT_EQ(test::run_patchwork(std::string("export --format 3dtiles --region -3:2,-2:1 --levels 0:2 --root-level 6 --no-viewer --quiet ") +
                                          "--compression " + compression + " --world '" + world.string() + "' --out '" + out.string() + "'",
                                      log),
                  0)
            << log;
        test::RunningServer s(test::small_world(), test::server_options(), 6);
        httplib::Client c("127.0.0.1", s.port);
        size_t tiles = 0;
        for (const auto& e : fs::recursive_directory_iterator(out / "tiles")) {
            if (!e.is_regular_file()) continue;
            const std::string path = "/" + fs::relative(e.path(), out).generic_string();
            std::ifstream in(e.path(), std::ios::binary);
            const std::string file((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
            const auto r = c.Get(path);
            ASSERT_TRUE(r) << path;
            ASSERT_EQ(r->status, 200) << path;
            EXPECT_TRUE(r->body == file) << path << ": serve sends " << r->body.size() << " bytes, the export holds " << file.size();
            ++tiles;
        }
        EXPECT_EQ(tiles, 24u + 8u + 4u);  // levels 0, 1 and 2 over the 6 x 4 region
    }
}
