// Offscreen renders: every mode shows what the paper's figure shows; the path tracer converges.
#include "patchwork/region.hpp"
#include "pathtrace/scene_render.hpp"

#include "support/test_support.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <set>

using namespace patchwork;

namespace {

const RenderScene& scene() {
    static const std::vector<Tile> tiles = build_tiles(WorldParams{}, TileRegion{-6, -2, -2, 2}.coords(), 0);
    static const RenderScene s(tiles, TileRegion{-6, -2, -2, 2});
    return s;
}

RenderImage render(RenderMode mode, int spp = 4, int w = 160, int h = 90) {
    RenderOptions o;
    o.mode = mode;
    o.width = w, o.height = h, o.spp = spp;
    return scene().render(scene().default_camera(), o);
}

double luminance(const RenderImage& img, size_t k) {
    return 0.2126 * img.rgb[3 * k] + 0.7152 * img.rgb[3 * k + 1] + 0.0722 * img.rgb[3 * k + 2];
}

double spread(const RenderImage& img) {
    double lo = 255, hi = 0;
    for (size_t k = 0; k < img.hit_height.size(); ++k) lo = std::min(lo, luminance(img, k)), hi = std::max(hi, luminance(img, k));
    return hi - lo;
}

} // namespace

TEST(Render, EveryModeMakesANonBlankImage) {
    for (RenderMode m : {RenderMode::Normal, RenderMode::Height, RenderMode::Flat, RenderMode::Wire, RenderMode::Fields, RenderMode::Trees,
                         RenderMode::Sheep, RenderMode::Final, RenderMode::Pathtrace})
        EXPECT_GT(spread(render(m)), 40.0) << "mode " << static_cast<int>(m);
}

TEST(Render, HeightModeIsBrighterWhereTheTerrainIsHigher) {
    const RenderImage img = render(RenderMode::Height);
    // Correlation of grey level and hit height over the pixels that hit something.
    double n = 0, sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0;
    for (size_t k = 0; k < img.hit_height.size(); ++k) {
        if (std::isnan(img.hit_height[k])) continue;
        const double x = img.hit_height[k], y = luminance(img, k);
        n += 1, sx += x, sy += y, sxx += x * x, syy += y * y, sxy += x * y;
    }
    ASSERT_GT(n, 1000);
    const double r = (n * sxy - sx * sy) / std::sqrt((n * sxx - sx * sx) * (n * syy - sy * sy));
    EXPECT_GT(r, 0.8);
}

TEST(Render, NormalModeIsDarkOnSteepGround) {
    // The default view of this region looks at mountains: some pixels must be dark, most light.
    const RenderImage img = render(RenderMode::Normal);
    int dark = 0, light = 0;
    for (size_t k = 0; k < img.hit_height.size(); ++k) {
        if (std::isnan(img.hit_height[k])) continue;
        const double l = luminance(img, k);
        dark += l < 100, light += l > 200;
    }
    EXPECT_GT(dark, 50);
    EXPECT_GT(light, dark);
}

TEST(Render, FieldsModeShowsAPatchworkOfManyColours) {
    const RenderImage img = render(RenderMode::Fields, 1, 320, 180);
    std::set<uint32_t> colours;
    for (size_t k = 0; k < img.hit_height.size(); ++k)
        colours.insert((img.rgb[3 * k] >> 3) << 10 | (img.rgb[3 * k + 1] >> 3) << 5 | (img.rgb[3 * k + 2] >> 3));
    EXPECT_GT(colours.size(), 40u);
}

TEST(Render, ThePathTracerConverges) {
    const RenderImage a = render(RenderMode::Pathtrace, 4), b = render(RenderMode::Pathtrace, 16), c = render(RenderMode::Pathtrace, 64);
    const auto diff = [](const RenderImage& x, const RenderImage& y) {
        double d = 0;
        for (size_t k = 0; k < x.rgb.size(); ++k) d += std::abs(static_cast<int>(x.rgb[k]) - static_cast<int>(y.rgb[k]));
        return d / static_cast<double>(x.rgb.size());
    };
    EXPECT_LT(diff(b, c), diff(a, b)) << "16 → 64 spp must change the image less than 4 → 16";
    EXPECT_GT(diff(a, b), 0.0);
}

TEST(Render, TheCommandWritesAPngAndRejectsBadModes) {
    test::TempDir dir;
    std::string out;
    const std::string png = (dir.path() / "r.png").string();
    ASSERT_EQ(test::run_patchwork("render --mode wire --size 64x48 --region 0:1,0:1 --out '" + png + "'", out), 0) << out;
    EXPECT_TRUE(std::filesystem::exists(png));
    EXPECT_EQ(test::run_patchwork("render --mode cubist --out '" + png + "'", out), 2);
    EXPECT_NE(out.find("cubist"), std::string::npos) << out;
    EXPECT_EQ(test::run_patchwork("render --size 12 --out '" + png + "'", out), 2);
}

// Straight down is a common aerial shot: no roll is defined there, and the renderer picks
// north as the image's up instead of tripping over a zero-length cross product.
TEST(Render, ACameraStraightAboveItsTargetRendersAndACameraOnItsTargetIsRefused) {
    test::TempDir dir;
    std::string out;
    const std::string png = (dir.path() / "down.png").string();
    EXPECT_EQ(test::run_patchwork("render --region 0:1,0:1 --mode flat --size 64x64 --camera 128,400,128 --look-at 128,0,128 --out '" + png + "'", out), 0) << out;
    EXPECT_TRUE(std::filesystem::exists(png));
    EXPECT_EQ(test::run_patchwork("render --region 0:1,0:1 --size 64x64 --camera 128,400,128 --look-at 128,400,128 --out '" + png + "x'", out), 2) << out;
    EXPECT_NE(out.find("--look-at"), std::string::npos) << out;
    // The far view (no --region) takes a straight-down camera too.
    EXPECT_EQ(test::run_patchwork("render --mode flat --size 64x64 --camera 0,3000,0 --look-at 0,0,0 --pixel-error 8 --out '" + png + "'", out), 0) << out;
}
