// patchwork::clouds: every cloud its own faceted shape (OpenVDB), and the sky's clouds to the
// horizon are the level-0 tiles' own.
#include "patchwork/build_tile.hpp"
#include "patchwork/cloud_model.hpp"
#include "patchwork/cloud_sky.hpp"
#include "patchwork/region.hpp"

#include "support/test_support.hpp"
#include "support/watertight.hpp"

#include <gtest/gtest.h>

#include <glm/geometric.hpp>

#include <algorithm>
#include <map>
#include <set>

using namespace patchwork;
using test::signed_volume;

TEST(CloudModel, CloudsAreFacetedOutwardAndEachOneIsDifferent) {
    const TileMesh a = make_cloud(1), b = make_cloud(2);
    ASSERT_GT(a.triangle_count(), 100u);
    ASSERT_GT(b.triangle_count(), 100u);
    EXPECT_GT(signed_volume(a), 1000.0);  // tens of metres across
    EXPECT_NE(a.triangle_count() * 7919 + a.positions.size(), b.triangle_count() * 7919 + b.positions.size());
    EXPECT_EQ(make_cloud(1).positions, a.positions) << "the same seed makes the same cloud";
}

// The viewer draws clouds to the horizon from the rule alone; they must be the very clouds the
// level-0 tiles carry (same place, size and shape), so nothing jumps when tiles change level.
TEST(CloudSky, TheSkysCloudsAreTheLevel0TilesClouds) {
    WorldParams p = test::small_world(6);
    p.objects.clouds_per_tile = 2.0;
    std::vector<TileCoord> coords;
    for (int64_t z = -3; z <= 3; ++z)
        for (int64_t x = -3; x <= 3; ++x) coords.push_back({x, z});
    const std::vector<Tile> tiles = build_tiles(p, coords, 0);
    const glm::dvec3 camera(0.5 * p.tile.size_m, p.water.level_m + p.objects.cloud_height_m, 0.5 * p.tile.size_m);
    const double distance = 2.5 * p.tile.size_m;  // well inside the 7×7 block
    struct Cloud {
        glm::dvec3 at;
        uint32_t shape;
    };
    std::vector<Cloud> from_tiles, from_sky;
    for (const Tile& t : tiles)
        for (const Instance& i : t.objects.items) {
            if (i.kind != ModelKind::Cloud) continue;
            EXPECT_LT(i.variant, kCloudShapes);
            const glm::dvec3 d(static_cast<double>(t.key.x) * t.size_m + i.position.x - camera.x, i.position.y - camera.y,
                               static_cast<double>(t.key.z) * t.size_m + i.position.z - camera.z);
            if (glm::length(d) <= distance) from_tiles.push_back({d, i.variant});
        }
    CloudSky sky(p, distance, 0.5 * distance);
    sky.update(camera, {1.0, 0.0, 0.0}, -1.0);  // the whole sphere
    for (uint32_t shape = 0; shape < kCloudShapes; ++shape)
        for (const auto* list : {&sky.near()[shape], &sky.far()[shape]})
            for (size_t k = 0; k < list->size(); k += 8) from_sky.push_back({{(*list)[k], (*list)[k + 1], (*list)[k + 2]}, shape});
    EXPECT_GT(from_tiles.size(), 10u);
    ASSERT_EQ(from_sky.size(), from_tiles.size());
    // Each tile cloud has a sky cloud of the same shape at the same place (to float rounding:
    // the sky's positions are relative to the camera).
    for (const Cloud& c : from_tiles) {
        const bool found = std::any_of(from_sky.begin(), from_sky.end(), [&](const Cloud& s) {
            return s.shape == c.shape && glm::length(s.at - c.at) < 0.005;
        });
        EXPECT_TRUE(found) << "a tile's cloud at " << c.at.x << ", " << c.at.y << ", " << c.at.z << " is not in the sky";
    }
}
