// World definition: the shipped default world, validation messages, overrides and the hash.
#include "patchwork/error.hpp"
#include "patchwork/world_params.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>

using namespace patchwork;

namespace {

std::string error_of(const std::function<void()>& f) {
    try {
        f();
    } catch (const Error& e) {
        return e.what();
    }
    return "";
}

} // namespace

TEST(WorldParams, ShippedDefaultWorldEqualsTheBuiltInDefaults) {
    const WorldParams file = load_world_file(PATCHWORK_SOURCE_DIR "/data-files/worlds/default.toml");
    EXPECT_EQ(to_canonical_toml(file), to_canonical_toml(WorldParams{}));
    EXPECT_NO_THROW(file.validate());
}

TEST(WorldParams, CanonicalTomlRoundTripsExactly) {
    WorldParams p;
    p.seed = 123456789012345;
    p.noise.gain = 0.1 + 0.2;  // not a short decimal
    p.sampling.mode = SamplingMode::Paper;
    const WorldParams q = parse_world_toml(to_canonical_toml(p), "canonical");
    EXPECT_EQ(to_canonical_toml(p), to_canonical_toml(q));
    EXPECT_EQ(q.noise.gain, p.noise.gain);
}

TEST(WorldParams, ValidationNamesTheKeyTheValueAndTheRange) {
    WorldParams p;
    p.tile.size_m = -5.0;
    const std::string msg = error_of([&] { p.validate(); });
    EXPECT_NE(msg.find("tile.size_m"), std::string::npos) << msg;
    EXPECT_NE(msg.find("-5"), std::string::npos) << msg;
    EXPECT_NE(msg.find("[16, 4096]"), std::string::npos) << msg;
}

TEST(WorldParams, ValidationRejectsNaNZeroSamplesAndBadChoices) {
    WorldParams nan;
    nan.noise.gain = std::nan("");
    EXPECT_NE(error_of([&] { nan.validate(); }).find("noise.gain"), std::string::npos);

    WorldParams zero;
    zero.tile.samples = 0;
    EXPECT_NE(error_of([&] { zero.validate(); }).find("tile.samples"), std::string::npos);

    WorldParams mode;
    mode.color.mode = static_cast<ColorMode>(7);  // only code can make one
    EXPECT_NE(error_of([&] { mode.validate(); }).find("color.mode"), std::string::npos);

    WorldParams order;
    order.biome.water_threshold = 0.7;
    order.biome.mountain_threshold = 0.5;
    EXPECT_NE(error_of([&] { order.validate(); }).find("biome.water_threshold"), std::string::npos);

    WorldParams mix;
    mix.sampling.mix_threshold = mix.sampling.mix_importance = mix.sampling.mix_random = 0.0;
    EXPECT_NE(error_of([&] { mix.validate(); }).find("sampling.mix"), std::string::npos);
}

TEST(WorldParams, UnknownKeysAndWrongTypesInTomlAreRejectedWithTheLine) {
    const std::string unknown = error_of([] { parse_world_toml("seed = 3\n[noise]\noctavez = 4\n", "w.toml"); });
    EXPECT_NE(unknown.find("w.toml:3"), std::string::npos) << unknown;
    EXPECT_NE(unknown.find("noise.octavez"), std::string::npos) << unknown;

    const std::string type = error_of([] { parse_world_toml("[tile]\nsamples = \"many\"\n", "w.toml"); });
    EXPECT_NE(type.find("tile.samples"), std::string::npos) << type;
    EXPECT_NE(type.find("integer"), std::string::npos) << type;

    const std::string syntax = error_of([] { parse_world_toml("seed = = 3\n", "w.toml"); });
    EXPECT_NE(syntax.find("w.toml:1"), std::string::npos) << syntax;

    EXPECT_NE(error_of([] { load_world_file("/nonexistent/world.toml"); }).find("/nonexistent/world.toml"), std::string::npos);
}

TEST(WorldParams, OverridesUseDottedKeysAndCheckTypes) {
    WorldParams p;
    apply_override(p, "noise.octaves=5");
    apply_override(p, "scale.y = 2.5");
    apply_override(p, "color.mode=height");
    EXPECT_EQ(p.noise.octaves, 5);
    EXPECT_EQ(p.scale.y, 2.5);
    EXPECT_EQ(p.color.mode, ColorMode::Height);
    EXPECT_NE(error_of([&] { apply_override(p, "noise.octaves=many"); }).find("integer"), std::string::npos);
    EXPECT_NE(error_of([&] { apply_override(p, "noise.nope=1"); }).find("unknown parameter"), std::string::npos);
    EXPECT_NE(error_of([&] { apply_override(p, "seed"); }).find("key=value"), std::string::npos);
}

// Modes are enums in code and names in files and on the command line: each name parses to its
// value and prints back as itself; an unknown name is refused with the parameter and the names.
TEST(WorldParams, ModesAreParsedOnceFromTheirNames) {
    WorldParams p;
    apply_override(p, "sampling.mode=paper");
    EXPECT_EQ(p.sampling.mode, SamplingMode::Paper);
    EXPECT_EQ(to_string(p.sampling.mode), "paper");
    EXPECT_EQ(to_string(ColorMode::Normal), "normal");
    EXPECT_NE(to_canonical_toml(p).find("sampling.mode = \"paper\""), std::string::npos);
    EXPECT_EQ(parse_world_toml(to_canonical_toml(p), "canonical").sampling.mode, SamplingMode::Paper);
    const std::string bad = error_of([&] { apply_override(p, "sampling.mode=magic"); });
    EXPECT_NE(bad.find("sampling.mode"), std::string::npos) << bad;
    EXPECT_NE(bad.find("\"adaptive\""), std::string::npos) << bad;
    EXPECT_EQ(p.sampling.mode, SamplingMode::Paper) << "a refused value changes nothing";
    const std::string toml = error_of([] { parse_world_toml("[color]\nmode = \"rainbow\"\n", "w.toml"); });
    EXPECT_NE(toml.find("w.toml:2"), std::string::npos) << toml;
    EXPECT_NE(toml.find("color.mode"), std::string::npos) << toml;
}

TEST(WorldParams, HashIsStableAndSeesEveryParameter) {
    const WorldParams a, b;
    EXPECT_EQ(params_hash(a), params_hash(b));
    int changed = 0, total = 0;
    WorldParams probe;
    visit_params(probe, [&](const ParamInfo& info, auto& field) {
        ++total;
        WorldParams q;
        std::string value;
        using T = std::decay_t<decltype(field)>;
        if constexpr (std::is_enum_v<T>) value = std::string(info.choices[(static_cast<size_t>(field) + 1) % info.choices.size()]);
        else value = std::to_string(field + 1);
        apply_override(q, std::string(info.key) + "=" + value);
        if (params_hash(q) != params_hash(a)) ++changed;
    });
    EXPECT_EQ(changed, total);
}

// −0 equals 0 but prints as "-0.0": read from TOML or --set it is 0, so the world and its hash
// are those of 0; set by code it is refused, saying why.
TEST(WorldParams, ANegativeZeroIsReadAsZeroAndRefusedWithItsReasonWhenSetByCode) {
    WorldParams zero;
    zero.sampling.max_error = 0.0;
    const WorldParams from_toml = parse_world_toml("[sampling]\nmax_error = -0.0\n", "negzero.toml");
    EXPECT_FALSE(std::signbit(from_toml.sampling.max_error));
    EXPECT_EQ(params_hash(from_toml), params_hash(zero));
    WorldParams from_set;
    apply_override(from_set, "sampling.max_error=-0");
    EXPECT_FALSE(std::signbit(from_set.sampling.max_error));
    EXPECT_EQ(params_hash(from_set), params_hash(zero));
    WorldParams p;
    p.sampling.max_error = -0.0;
    try {
        p.validate();
        ADD_FAILURE() << "a negative zero set by code was accepted";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("sampling.max_error is -0.0, a negative zero"), std::string::npos) << e.what();
    }
    EXPECT_NO_THROW(zero.validate());
}
