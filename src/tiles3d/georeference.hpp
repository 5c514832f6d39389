// A place on the globe for the world (3D Tiles' root transform): the world's origin at a
// latitude, longitude and height on the WGS84 ellipsoid, its x to the east, its −z to the north
// and its y up. That is the tileset frame (x, −z, y) turned into the east-north-up frame of the
// point, so a globe client (CesiumJS, Cesium for Unreal and Unity) draws the tiles there with
// no code of its own. Output only: the transform is computed with libm's sin and cos, which is
// allowed because no tile content depends on it (DESIGN.md §2).
#pragma once

#include <array>

namespace patchwork {

struct Georeference {
    double latitude_deg = 0.0;   ///< [-90, 90], WGS84
    double longitude_deg = 0.0;  ///< [-180, 180]
    double height_m = 0.0;       ///< above the ellipsoid
};

/// The column-major 4×4 matrix taking the tileset frame to Earth-centred, Earth-fixed metres
/// (ECEF, WGS84): the east-north-up frame at `g`.
std::array<double, 16> east_north_up_to_ecef(const Georeference& g);

} // namespace patchwork
