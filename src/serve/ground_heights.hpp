// GET /height?at=X,Z[;X,Z…]: the ground under world points, from the world's height function
// (a pure function of the world, so no tile is built or read). The ground is what the native
// viewer stands on — the terrain or the water surface, whichever is higher (trees and sheep are
// not ground) — and what the browser viewer's tests measure its camera against.
//
// Coordinates are world metres (x east, z south, as in tileset.json's extras), at most
// kMaxHeightPoints points a request, each within ±kMaxHeightCoordinateM. The answer is JSON:
//   {"ground_m": [g…], "terrain_m": [h…], "water_m": w}
// one value per point in the order asked, metres: h is the terrain's height (the seabed under
// the sea), w the water surface, g = max(h, w).
#pragma once

#include "serve/http_message.hpp"

#include "patchwork/terrain.hpp"

#include <cstddef>
#include <string_view>

namespace patchwork::serve {

inline constexpr size_t kMaxHeightPoints = 1024;
/// Farther out the generator's doubles lose their centimetres (terrain.hpp, sample_at_m).
inline constexpr double kMaxHeightCoordinateM = 1e9;

/// The answer to /height with the query string `query` (after the '?', not yet
/// percent-decoded): 200 with the JSON above, or 400 naming what is wrong with the query.
HttpResponse ground_heights(const Terrain& terrain, std::string_view query);

} // namespace patchwork::serve
