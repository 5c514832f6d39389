// WorldParams: everything that defines a world. A tile is a pure function of
// (WorldParams, kGeneratorVersion, TileCoord) (DESIGN.md §2).
//
// Every parameter has a dotted key (as in the TOML file and in `--set key=value`), a unit, a
// default and a valid range; `visit_params` below is the single list of them, and loading,
// validation, the canonical TOML text and the parameter hash are all driven from it, so a new
// parameter is added in exactly one place (plus its field).
//
// data-files/worlds/default.toml is the shipped default world; it holds the same values as the
// defaults here.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace patchwork {

/// Bumped whenever a change to the generator changes tile content for the same parameters.
inline constexpr uint32_t kGeneratorVersion = 2;  // 2: levels of detail (TileKey, nested borders)

/// How a tile's mesh vertices are chosen (sampling.mode; "adaptive" or "paper" in TOML and --set).
enum class SamplingMode : uint8_t {
    /// Greedy insertion until every sample is within sampling.max_error (a fraction of the
    /// world's height range) or sampling.max_triangles is reached; the border is chosen by the
    /// same rule along each edge.
    Adaptive,
    /// The paper's sampler: a budget of sampling.density × the interior samples split between
    /// threshold, importance and random sampling by the three mix weights.
    Paper,
};

/// How terrain triangles are coloured (color.mode; "terrain", "height" or "normal").
enum class ColorMode : uint8_t {
    Terrain,  ///< the paper's continuous height/slope colouring, farmland fields in their crops
    Height,   ///< grey by height: low is black, high is white
    Normal,   ///< grey by the surface normal: flat is white, steep is dark
};

struct WorldParams {
    int64_t seed = 1;  ///< world seed [0, 2^63-1]

    struct Tile {
        double size_m = 256.0;  ///< tile edge length [16, 4096] m
        int64_t samples = 257;  ///< samples per tile edge [9, 2049]; spacing = size_m/(samples-1)
    } tile;

    /// The paper's X, Y, Z scaling. X and Z stretch the terrain horizontally (every wavelength
    /// is multiplied by them); Y multiplies heights about the water level.
    struct Scale {
        double x = 1.0;  ///< [0.05, 20]
        double y = 1.0;  ///< [0.05, 20]
        double z = 1.0;  ///< [0.05, 20]
    } scale;

    /// The detail fBm (sum of gradient-noise octaves) that shapes hills and mountains.
    struct Noise {
        int64_t octaves = 8;          ///< [1, 16]
        double lacunarity = 2.0;      ///< wavelength divisor per octave [1.5, 3]
        double gain = 0.5;            ///< amplitude factor per octave [0.1, 0.9]
        double wavelength_m = 1024.0; ///< wavelength of the first octave [16, 100000] m
        double redistribution = 2.2;  ///< exponent applied to mountain noise [0.25, 8]
    } noise;

    /// The biome filter: a long-wavelength fBm in [0, 1]; below water_threshold is sea and
    /// lakes, above mountain_threshold mountains, rolling hills in between, blended over
    /// +-blend.
    struct Biome {
        double wavelength_m = 6144.0;    ///< [256, 1000000] m
        int64_t octaves = 3;             ///< [1, 8]
        double water_threshold = 0.40;   ///< [0, 1], below mountain_threshold
        double mountain_threshold = 0.60;///< [0, 1]
        double blend = 0.07;             ///< half-width of the biome transitions [0.005, 0.5]
    } biome;

    /// Heights of the biomes, in metres above the water level before scale.y.
    struct Terrain {
        double land_base_m = 2.0;        ///< lowest lowland above the water [0, 1000] m
        double hill_height_m = 40.0;     ///< relief of the rolling hills [0, 2000] m
        double mountain_height_m = 560.0;///< relief of the mountains [0, 10000] m
        double sea_depth_m = 30.0;       ///< depth of open water [0, 2000] m
    } terrain;

    struct Water {
        double level_m = 0.0;           ///< height of the water plane [-10000, 10000] m
        int64_t cells_per_tile = 16;    ///< water quads per tile edge [1, 256]
    } water;

    /// How the mesh's vertices are chosen (SamplingMode).
    struct Sampling {
        SamplingMode mode = SamplingMode::Adaptive;  ///< "adaptive" or "paper"
        double max_error = 0.0008;        ///< adaptive: vertical error bound, fraction of the world's height range [0, 1]
        int64_t max_triangles = 20000;    ///< adaptive: triangle budget per tile [2, 8388608]
        double density = 0.04;            ///< paper: fraction of interior samples kept [0.0005, 1]
        double threshold = 0.0015;        ///< normal change (1 - cos angle) that counts as a feature [0, 2]
        double mix_threshold = 0.55;      ///< share of the budget for threshold sampling [0, 1]
        double mix_importance = 0.30;     ///< share for importance sampling (low-change samples) [0, 1]
        double mix_random = 0.15;         ///< share for random sampling [0, 1]
    } sampling;

    /// The patchwork of fields: a Voronoi diagram over the world, one seed per cell of a
    /// jittered grid. A field is farmland when its seed lies on lowland above the shore and
    /// below max_height_m, on ground no steeper than max_gradient; farmland fields get a crop
    /// and crisp (constrained) boundaries.
    struct Fields {
        double cell_size_m = 100.0;  ///< grid cell, about one field across [8, 4096] m
        double jitter = 0.45;        ///< seed offset within its cell, fraction of the cell [0, 0.5]
        double shore_m = 1.2;        ///< farmland starts this high above the water [0, 1000] m (× scale.y)
        double max_height_m = 45.0;  ///< and ends this high above the water [0, 100000] m (× scale.y)
        double max_gradient = 0.22;  ///< steepest farmland, rise over run [0, 10]
    } fields;

    /// Things placed in the world: hedgerow trees along field boundaries, scattered trees,
    /// sheep in the pastures.
    struct Objects {
        double hedgerow_spacing_m = 7.0;   ///< between hedgerow trees [1, 1000] m
        double gate_chance = 0.12;         ///< chance that a run of six hedgerow trees is a gap [0, 1]
        double tree_cell_m = 16.0;         ///< one candidate scattered tree per cell of this size [2, 1000] m
        double forest_density = 0.6;       ///< share of candidates that grow where the forest mask is full [0, 1]
        double forest_wavelength_m = 700.0;///< size of copses and forests [50, 100000] m
        int64_t sheep_per_pasture = 9;     ///< largest flock in one pasture [0, 1000]
        double sheep_spacing_m = 2.5;      ///< least distance between two sheep, or a sheep and a tree [0.1, 100] m
        double sheep_clearance_m = 4.0;    ///< sheep keep this far inside their pasture's boundary [0, 100] m
        double clouds_per_tile = 0.6;      ///< clouds per tile on average [0, 2]
        double cloud_height_m = 230.0;     ///< clouds float around this height above the water [0, 100000] m
    } objects;

    /// Levels of detail (DESIGN.md §8): a level-L tile has its samples 2^L times wider apart.
    struct Lod {
        /// Factor by which the mesh error bound grows per level: the level-L bound is the
        /// level-0 bound (sampling.max_error × the height range) × error_growth^L. 2 keeps the
        /// bound proportional to the sample spacing, so a tile's error on screen stays about
        /// constant when tiles are chosen by distance. [1, 4], no unit.
        double error_growth = 2.0;
    } lod;

    /// Triangle colouring (ColorMapper).
    struct Color {
        ColorMode mode = ColorMode::Terrain;  ///< "terrain", "height" or "normal" (ColorMode)
        double snow_line_m = 260.0;    ///< height above the water where snow begins [0, 100000] m
        double beach_height_m = 1.5;   ///< sand up to this height above the water [0, 100] m
    } color;

    /// Throws patchwork::Error naming the first bad parameter, its value and its range.
    void validate() const;

    /// Spacing between grid samples in metres: tile.size_m / (tile.samples - 1).
    double sample_spacing_m() const { return tile.size_m / static_cast<double>(tile.samples - 1); }
};

/// Describes one parameter: its dotted key, unit, range and meaning. For a mode (an enum field)
/// `choices` lists its names in the enum's order, the name of value k at index k, and min/max
/// are unused.
struct ParamInfo {
    std::string_view key;
    std::string_view unit;
    std::string_view doc;
    double min = 0.0;
    double max = 0.0;
    std::vector<std::string_view> choices = {};
};

/// Calls f(const ParamInfo&, field&) for every parameter, in a fixed order (the canonical
/// order). field is int64_t&, double&, SamplingMode& or ColorMode& (const when P is const).
template <class P, class F>
void visit_params(P& p, F&& f) {
    f(ParamInfo{"seed", "", "world seed", 0.0, 9223372036854775807.0}, p.seed);
    f(ParamInfo{"tile.size_m", "m", "tile edge length", 16.0, 4096.0}, p.tile.size_m);
    f(ParamInfo{"tile.samples", "samples", "samples per tile edge", 9.0, 2049.0}, p.tile.samples);
    f(ParamInfo{"scale.x", "", "horizontal stretch along x", 0.05, 20.0}, p.scale.x);
    f(ParamInfo{"scale.y", "", "vertical scale of heights", 0.05, 20.0}, p.scale.y);
    f(ParamInfo{"scale.z", "", "horizontal stretch along z", 0.05, 20.0}, p.scale.z);
    f(ParamInfo{"noise.octaves", "", "octaves of the detail fBm", 1.0, 16.0}, p.noise.octaves);
    f(ParamInfo{"noise.lacunarity", "", "wavelength divisor per octave", 1.5, 3.0}, p.noise.lacunarity);
    f(ParamInfo{"noise.gain", "", "amplitude factor per octave", 0.1, 0.9}, p.noise.gain);
    f(ParamInfo{"noise.wavelength_m", "m", "wavelength of the first octave", 16.0, 100000.0}, p.noise.wavelength_m);
    f(ParamInfo{"noise.redistribution", "", "exponent pushing mid values to the extremes", 0.25, 8.0}, p.noise.redistribution);
    f(ParamInfo{"biome.wavelength_m", "m", "wavelength of the biome filter", 256.0, 1000000.0}, p.biome.wavelength_m);
    f(ParamInfo{"biome.octaves", "", "octaves of the biome filter", 1.0, 8.0}, p.biome.octaves);
    f(ParamInfo{"biome.water_threshold", "", "biome value below which there is water", 0.0, 1.0}, p.biome.water_threshold);
    f(ParamInfo{"biome.mountain_threshold", "", "biome value above which there are mountains", 0.0, 1.0}, p.biome.mountain_threshold);
    f(ParamInfo{"biome.blend", "", "half-width of biome transitions", 0.005, 0.5}, p.biome.blend);
    f(ParamInfo{"terrain.land_base_m", "m", "lowest lowland above the water", 0.0, 1000.0}, p.terrain.land_base_m);
    f(ParamInfo{"terrain.hill_height_m", "m", "relief of the rolling hills", 0.0, 2000.0}, p.terrain.hill_height_m);
    f(ParamInfo{"terrain.mountain_height_m", "m", "relief of the mountains", 0.0, 10000.0}, p.terrain.mountain_height_m);
    f(ParamInfo{"terrain.sea_depth_m", "m", "depth of open water", 0.0, 2000.0}, p.terrain.sea_depth_m);
    f(ParamInfo{"water.level_m", "m", "height of the water plane", -10000.0, 10000.0}, p.water.level_m);
    f(ParamInfo{"water.cells_per_tile", "", "water quads per tile edge", 1.0, 256.0}, p.water.cells_per_tile);
    f(ParamInfo{"sampling.mode", "", "mesh vertex selection", 0.0, 0.0, {"adaptive", "paper"}}, p.sampling.mode);
    f(ParamInfo{"sampling.max_error", "", "adaptive: error bound as a fraction of the world's height range", 0.0, 1.0}, p.sampling.max_error);
    f(ParamInfo{"sampling.max_triangles", "", "adaptive: triangle budget per tile", 2.0, 8388608.0}, p.sampling.max_triangles);
    f(ParamInfo{"sampling.density", "", "fraction of interior samples kept", 0.0005, 1.0}, p.sampling.density);
    f(ParamInfo{"sampling.threshold", "", "normal change (1 - cos) counted as a feature", 0.0, 2.0}, p.sampling.threshold);
    f(ParamInfo{"sampling.mix_threshold", "", "budget share of threshold sampling", 0.0, 1.0}, p.sampling.mix_threshold);
    f(ParamInfo{"sampling.mix_importance", "", "budget share of importance sampling", 0.0, 1.0}, p.sampling.mix_importance);
    f(ParamInfo{"sampling.mix_random", "", "budget share of random sampling", 0.0, 1.0}, p.sampling.mix_random);
    f(ParamInfo{"fields.cell_size_m", "m", "size of the field grid's cells", 8.0, 4096.0}, p.fields.cell_size_m);
    f(ParamInfo{"fields.jitter", "", "seed offset within its cell", 0.0, 0.5}, p.fields.jitter);
    f(ParamInfo{"fields.shore_m", "m", "farmland starts this high above the water", 0.0, 1000.0}, p.fields.shore_m);
    f(ParamInfo{"fields.max_height_m", "m", "farmland ends this high above the water", 0.0, 100000.0}, p.fields.max_height_m);
    f(ParamInfo{"fields.max_gradient", "", "steepest farmland (rise over run)", 0.0, 10.0}, p.fields.max_gradient);
    f(ParamInfo{"objects.hedgerow_spacing_m", "m", "distance between hedgerow trees", 1.0, 1000.0}, p.objects.hedgerow_spacing_m);
    f(ParamInfo{"objects.gate_chance", "", "chance that a run of hedgerow is a gap", 0.0, 1.0}, p.objects.gate_chance);
    f(ParamInfo{"objects.tree_cell_m", "m", "one candidate scattered tree per cell", 2.0, 1000.0}, p.objects.tree_cell_m);
    f(ParamInfo{"objects.forest_density", "", "share of candidate trees that grow in forest", 0.0, 1.0}, p.objects.forest_density);
    f(ParamInfo{"objects.forest_wavelength_m", "m", "size of copses and forests", 50.0, 100000.0}, p.objects.forest_wavelength_m);
    f(ParamInfo{"objects.sheep_per_pasture", "", "largest flock in one pasture", 0.0, 1000.0}, p.objects.sheep_per_pasture);
    f(ParamInfo{"objects.sheep_spacing_m", "m", "least distance between sheep, or sheep and trees", 0.1, 100.0}, p.objects.sheep_spacing_m);
    f(ParamInfo{"objects.sheep_clearance_m", "m", "sheep keep this far inside their pasture", 0.0, 100.0}, p.objects.sheep_clearance_m);
    f(ParamInfo{"objects.clouds_per_tile", "", "clouds per tile on average", 0.0, 2.0}, p.objects.clouds_per_tile);
    f(ParamInfo{"objects.cloud_height_m", "m", "height of the clouds above the water", 0.0, 100000.0}, p.objects.cloud_height_m);
    f(ParamInfo{"lod.error_growth", "", "factor by which the mesh error bound grows per level", 1.0, 4.0}, p.lod.error_growth);
    f(ParamInfo{"color.mode", "", "triangle colouring", 0.0, 0.0, {"terrain", "height", "normal"}}, p.color.mode);
    f(ParamInfo{"color.snow_line_m", "m", "height above the water where snow begins", 0.0, 100000.0}, p.color.snow_line_m);
    f(ParamInfo{"color.beach_height_m", "m", "sand up to this height above the water", 0.0, 100.0}, p.color.beach_height_m);
}

/// Calls f(const ParamInfo&, field&) for the parameter named `key` only; returns false when
/// there is no such parameter.
template <class F>
bool with_param(WorldParams& p, std::string_view key, F&& f) {
    bool found = false;
    visit_params(p, [&](const ParamInfo& info, auto& field) {
        if (found || info.key != key) return;
        found = true;
        f(info, field);
    });
    return found;
}

/// Loads a world file. Keys not present keep their defaults; unknown keys, wrong types and
/// unreadable or malformed files throw patchwork::Error naming the file, the key and the line.
/// Does not validate ranges (call validate() after applying overrides).
WorldParams load_world_file(const std::string& path);

/// The name of mode value `index` of the parameter `info` describes (info.choices[index]), or an
/// empty view for a value outside the enum.
inline std::string_view mode_name(const ParamInfo& info, size_t index) {
    return index < info.choices.size() ? info.choices[index] : std::string_view{};
}

/// "adaptive" / "paper", "terrain" / "height" / "normal": the names TOML and --set use.
std::string_view to_string(SamplingMode mode);
std::string_view to_string(ColorMode mode);

/// The mode named `name`; throws patchwork::Error naming the parameter and its names otherwise.
SamplingMode parse_sampling_mode(std::string_view name);
ColorMode parse_color_mode(std::string_view name);

/// Sets `out` to the mode named `name` among info.choices; false when it has no such name.
bool parse_mode_name(const ParamInfo& info, std::string_view name, SamplingMode& out);
bool parse_mode_name(const ParamInfo& info, std::string_view name, ColorMode& out);

/// Parses TOML text (for tests and embedded worlds); `source` names it in messages.
WorldParams parse_world_toml(std::string_view text, std::string_view source);

/// Applies one `key=value` override (`--set`). Throws patchwork::Error for an unknown key, a
/// missing '=', or a value of the wrong type.
void apply_override(WorldParams& params, std::string_view assignment);

/// The canonical TOML text of the parameters: every key in visit_params order, one
/// `key = value` line each, numbers in shortest round-trip form. Loading it gives back equal
/// parameters.
std::string to_canonical_toml(const WorldParams& params);

/// A stable 64-bit hash of the canonical TOML and the generator version: equal for equal
/// worlds on every machine, and different when any parameter differs.
uint64_t params_hash(const WorldParams& params);

} // namespace patchwork
