// ColorMapper: the colour of a triangle from its height and surface normal (the paper's
// ColorMapper class).
//
// Modes:
//  * terrain: the paper's continuous colouring: sand at the shore, lush grass in the lowland
//    drying towards the uplands, heath higher up, rock on steep slopes, snow above the snow
//    line (except on cliffs). Every transition is a smoothstep, so colours vary continuously.
//  * height: grey by height over the world's height range (high = white), the paper's Fig. 2.
//  * normal: grey by the normal's y (flat = white, steep = dark), the paper's Fig. 1.
#pragma once

#include "patchwork/terrain.hpp"
#include "patchwork/world_params.hpp"

#include <glm/vec3.hpp>
#include <glm/gtc/type_precision.hpp>

#include <string_view>

namespace patchwork {

class ColorMapper {
public:
    /// Heights in metres that place the colour bands.
    struct Bands {
        double water_level_m = 0.0;   ///< sand starts here
        double beach_height_m = 1.5;  ///< sand up to this height above the water
        double snow_line_m = 360.0;   ///< snow above this height above the water
        double min_height_m = 0.0;    ///< black in height mode
        double max_height_m = 1.0;    ///< white in height mode (> min_height_m)
    };

    ColorMapper(ColorMode mode, const Bands& bands) : mode_(mode), bands_(bands) {}

    /// The mapper of a world: its color.mode, colour bands and height range.
    static ColorMapper for_world(const WorldParams& params, const HeightRange& range);

    /// sRGB colour of a triangle whose centroid is at height_m with unit normal n (y up).
    glm::u8vec3 color(double height_m, const glm::vec3& n) const;

    ColorMode mode() const { return mode_; }

private:
    ColorMode mode_;
    Bands bands_;
};

} // namespace patchwork
