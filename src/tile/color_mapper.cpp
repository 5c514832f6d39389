#include "tile/color_mapper.hpp"

#include "core/det_math.hpp"
#include "patchwork/error.hpp"

namespace patchwork {

namespace {

struct Rgb {
    double r, g, b;
};

Rgb mix(const Rgb& a, const Rgb& b, double t) { return {lerp(a.r, b.r, t), lerp(a.g, b.g, t), lerp(a.b, b.b, t)}; }

glm::u8vec3 to_u8(const Rgb& c) {
    auto q = [](double v) { return static_cast<uint8_t>(clamp01(v) * 255.0 + 0.5); };
    return {q(c.r), q(c.g), q(c.b)};
}

// A palette picked to read like the paper's renders: saturated greens, warm sand, grey rock.
constexpr Rgb kSeabed{0.52, 0.47, 0.34};
constexpr Rgb kSand{0.84, 0.77, 0.55};
constexpr Rgb kLushGrass{0.36, 0.60, 0.22};
constexpr Rgb kDryGrass{0.50, 0.58, 0.26};
constexpr Rgb kHeath{0.42, 0.42, 0.26};
constexpr Rgb kRock{0.47, 0.44, 0.40};
constexpr Rgb kDarkRock{0.36, 0.34, 0.32};
constexpr Rgb kSnow{0.95, 0.96, 0.98};

} // namespace

ColorMapper ColorMapper::for_world(const WorldParams& p, const HeightRange& range) {
    Bands b;
    b.water_level_m = p.water.level_m;
    b.beach_height_m = p.color.beach_height_m * p.scale.y;
    b.snow_line_m = p.color.snow_line_m * p.scale.y;
    b.min_height_m = range.min_m;
    b.max_height_m = range.max_m > range.min_m ? range.max_m : range.min_m + 1.0;
    return ColorMapper(p.color.mode, b);
}

glm::u8vec3 ColorMapper::color(double height_m, const glm::vec3& n) const {
    switch (mode_) {
    case ColorMode::Height: {
        const double t = clamp01((height_m - bands_.min_height_m) / (bands_.max_height_m - bands_.min_height_m));
        return to_u8({t, t, t});
    }
    case ColorMode::Normal: {
        // n.y = cos(slope): 1 on flat ground (white), 0.5 at 60 degrees and steeper (black).
        const double t = clamp01((static_cast<double>(n.y) - 0.5) / 0.5);
        return to_u8({t, t, t});
    }
    case ColorMode::Terrain: break;
    }
    const double rel = height_m - bands_.water_level_m;
    const double slope = 1.0 - static_cast<double>(n.y);  // 0 flat, ~0.3 at 45 degrees
    const double snow = bands_.snow_line_m > 0.0 ? bands_.snow_line_m : 1.0;
    const double beach = bands_.beach_height_m;

    // Lowland grass dries with height, then turns to heath on the upper slopes.
    Rgb c = mix(kLushGrass, kDryGrass, smoothstep(0.0, 0.3 * snow, rel));
    c = mix(c, kHeath, smoothstep(0.35 * snow, 0.7 * snow, rel));
    // Sand on the shore, seabed below the water.
    c = mix(kSand, c, smoothstep(beach, 2.0 * beach + 0.5, rel));
    c = mix(kSeabed, c, smoothstep(-2.0, 0.0, rel));
    // Rock on steep slopes, darker higher up.
    const Rgb rock = mix(kRock, kDarkRock, smoothstep(0.2 * snow, snow, rel));
    c = mix(c, rock, smoothstep(0.12, 0.28, slope));
    // Snow above the snow line, lower on gentle slopes, never on cliffs.
    const double snow_t = smoothstep(snow - 0.08 * snow, snow + 0.08 * snow, rel + 0.6 * snow * (0.2 - slope));
    c = mix(c, kSnow, snow_t * (1.0 - smoothstep(0.35, 0.55, slope)));
    return to_u8(c);
}

} // namespace patchwork
