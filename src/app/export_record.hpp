// What a static 3D Tiles export is, as it records itself in DIR/manifests/export.json: the
// world (its canonical TOML and hash), the generator version, the root level, the region and
// levels, the tiles' encoding, the georeference, whether .gz siblings are written, and the
// files every shard writes alike (tileset.json and the web viewer) with their hashes. Two runs
// with equal records write the same files, so a directory holding one record is continued by
// any run with the same record (whatever its shard count) and refused by any other.
#pragma once

#include "cli/option_values.hpp"

#include "tiles3d/georeference.hpp"
#include "patchwork/region.hpp"

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace patchwork::cli {

/// A file of the export that is not a tile or a subtree, with its content hash (hash_bytes).
struct RecordedFile {
    std::string path;  ///< relative to the export's directory, '/'-separated
    uint64_t hash = 0;
    uint64_t size = 0;
    friend bool operator==(const RecordedFile&, const RecordedFile&) = default;
};

/// The whole file at `path`, or nullopt when it cannot be opened or read. (The export's files,
/// manifests and record are read whole: the largest, a shard's manifest, is about 100 bytes a
/// file it lists.)
std::optional<std::string> read_whole_file(const std::filesystem::path& path);

struct ExportRecord {
    std::string world_toml;  ///< to_canonical_toml of the world
    uint64_t world_hash = 0; ///< params_hash
    uint32_t generator = 0;  ///< kGeneratorVersion
    int root_level = 0;
    TileRegion region;       ///< level-0 tiles
    LevelRange levels;
    std::string encoding;    ///< the tiles' encoding_name ("meshopt4")
    std::optional<Georeference> georeference;
    bool gzip = false;       ///< .gz siblings of tileset.json and the subtrees
    std::vector<RecordedFile> shared;  ///< tileset.json (and .gz), the web viewer's files; sorted by path

    /// The record as JSON (keys sorted, one per line): equal records, equal bytes.
    std::string json() const;
    /// Reads json(); throws patchwork::Error naming `source` and what is wrong.
    static ExportRecord parse(const std::string& text, const std::string& source);
    /// parse() of the file at `path`; throws patchwork::Error naming it when it cannot be read.
    static ExportRecord read(const std::filesystem::path& path);
    /// What differs between this record (`here`) and `other` (`there`), one phrase each
    /// ("levels 0:2 here, 0:3 there"); empty when the records are equal.
    std::vector<std::string> differences(const ExportRecord& other) const;
};

} // namespace patchwork::cli
