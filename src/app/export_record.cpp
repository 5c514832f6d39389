#include "app/export_record.hpp"

#include "patchwork/error.hpp"
#include "patchwork/hash.hpp"

#include <nlohmann/json.hpp>

#include <charconv>
#include <fstream>

namespace patchwork::cli {

namespace {

constexpr const char* kKind = "patchwork 3dtiles export";
constexpr int kRecordVersion = 1;

std::string levels_text(const LevelRange& l) { return std::to_string(l.min) + ":" + std::to_string(l.max); }

std::string georeference_text(const std::optional<Georeference>& g) {
    if (!g) return "none";
    nlohmann::json j = {g->latitude_deg, g->longitude_deg, g->height_m};
    return j.dump();
}

uint64_t parse_hex(const std::string& text, const std::string& what) {
    uint64_t v = 0;
    const auto r = std::from_chars(text.data(), text.data() + text.size(), v, 16);
    if (text.size() != 16 || r.ec != std::errc() || r.ptr != text.data() + text.size())
        throw Error(what + " '" + text.substr(0, 40) + "' is not 16 hex digits");
    return v;
}

} // namespace

std::optional<std::string> read_whole_file(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) return std::nullopt;
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (in.bad()) return std::nullopt;
    return text;
}

ExportRecord ExportRecord::read(const std::filesystem::path& path) {
    const std::optional<std::string> text = read_whole_file(path);
    if (!text) throw Error("cannot read the export record '" + path.string() + "'");
    return parse(*text, path.string());
}

std::string ExportRecord::json() const {
    nlohmann::json j;
    j["kind"] = kKind;
    j["version"] = kRecordVersion;
    j["world"] = {{"toml", world_toml}, {"hash", hash_hex(world_hash)}};
    j["generator"] = generator;
    j["root_level"] = root_level;
    j["region"] = to_string(region);
    j["levels"] = levels_text(levels);
    j["encoding"] = encoding;
    j["georeference"] = georeference ? nlohmann::json{georeference->latitude_deg, georeference->longitude_deg, georeference->height_m}
                                     : nlohmann::json(nullptr);
    j["gzip"] = gzip;
    nlohmann::json files = nlohmann::json::array();
    for (const RecordedFile& f : shared) files.push_back({{"path", f.path}, {"hash", hash_hex(f.hash)}, {"size", f.size}});
    j["shared_files"] = std::move(files);
    return j.dump(1) + "\n";
}

ExportRecord ExportRecord::parse(const std::string& text, const std::string& source) {
    ExportRecord r;
    try {
        const nlohmann::json j = nlohmann::json::parse(text);
        if (j.at("kind").get<std::string>() != kKind) throw Error("it is not a Patchwork export record");
        if (j.at("version").get<int>() != kRecordVersion)
            throw Error("record version " + j.at("version").dump() + " (this Patchwork reads " + std::to_string(kRecordVersion) + ")");
        r.world_toml = j.at("world").at("toml").get<std::string>();
        r.world_hash = parse_hex(j.at("world").at("hash").get<std::string>(), "world hash");
        r.generator = j.at("generator").get<uint32_t>();
        r.root_level = j.at("root_level").get<int>();
        r.region = parse_region(j.at("region").get<std::string>());
        r.levels = parse_levels(j.at("levels").get<std::string>());
        r.encoding = j.at("encoding").get<std::string>();
        if (const nlohmann::json& g = j.at("georeference"); !g.is_null())
            r.georeference = Georeference{g.at(0).get<double>(), g.at(1).get<double>(), g.at(2).get<double>()};
        r.gzip = j.at("gzip").get<bool>();
        for (const nlohmann::json& f : j.at("shared_files"))
            r.shared.push_back({f.at("path").get<std::string>(), parse_hex(f.at("hash").get<std::string>(), "file hash"),
                                f.at("size").get<uint64_t>()});
    } catch (const nlohmann::json::exception& e) {
        throw Error(source + ": not a valid export record: " + e.what());
    } catch (const std::exception& e) {
        throw Error(source + ": not a valid export record: " + e.what());
    }
    return r;
}

std::vector<std::string> ExportRecord::differences(const ExportRecord& o) const {
    std::vector<std::string> d;
    const auto differ = [&](const std::string& what, const std::string& here, const std::string& there) {
        if (here != there) d.push_back(what + " " + here + " here, " + there + " there");
    };
    differ("the world", hash_hex(world_hash), hash_hex(o.world_hash));
    if (world_hash == o.world_hash && world_toml != o.world_toml) d.push_back("the world's parameters");
    differ("generator version", std::to_string(generator), std::to_string(o.generator));
    differ("root level", std::to_string(root_level), std::to_string(o.root_level));
    differ("region", to_string(region), to_string(o.region));
    differ("levels", levels_text(levels), levels_text(o.levels));
    differ("tile encoding", encoding, o.encoding);
    differ("georeference", georeference_text(georeference), georeference_text(o.georeference));
    differ("gzip siblings", gzip ? "on" : "off", o.gzip ? "on" : "off");
    if (shared != o.shared) {
        // tileset.json follows from the rest; what else differs is the web viewer (another
        // build of Patchwork, or --no-viewer on one side).
        size_t viewer_here = 0, viewer_there = 0;
        for (const RecordedFile& f : shared) viewer_here += f.path.rfind("tileset.json", 0) != 0;
        for (const RecordedFile& f : o.shared) viewer_there += f.path.rfind("tileset.json", 0) != 0;
        if (d.empty() || viewer_here != viewer_there)
            d.push_back("the web viewer's files (" + std::to_string(viewer_here) + " here, " + std::to_string(viewer_there) +
                        " there, or other bytes)");
    }
    return d;
}

} // namespace patchwork::cli
