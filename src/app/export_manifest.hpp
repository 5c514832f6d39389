// The manifests of a static 3D Tiles export: DIR/manifests/shard-K-of-N.txt, one per shard,
// each the list of files that shard's runs wrote, one line a file, appended once the file has
// been renamed into place:
//
//   # patchwork 3dtiles export manifest, shard 2/4
//   9c1f0e4a7b3d2e11 12087 tiles/f7d35d52578bfc82-g2-r9-meshopt4/9/3/17.glb
//   ...
//   # complete
//
// (the content's hash_bytes in hex, its size in bytes, its path). A file renamed but not yet
// listed when a run was killed is written again by the next run, with the same bytes. A last
// line cut short by a kill is dropped when the manifest is read or appended to again.
#pragma once

#include "cli/option_values.hpp"

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace patchwork::cli {

/// "manifests/shard-K-of-N.txt" under `dir`.
std::filesystem::path manifest_path(const std::filesystem::path& dir, Shard shard);

/// The manifest one shard appends to. Not shared: one run of a shard at a time.
class ShardManifest {
public:
    /// Opens (creating) the shard's manifest for appending; throws patchwork::Error naming it.
    ShardManifest(const std::filesystem::path& dir, Shard shard);
    ~ShardManifest();
    ShardManifest(const ShardManifest&) = delete;
    ShardManifest& operator=(const ShardManifest&) = delete;

    /// Lists a file (buffered; written by flush(), at the latest every 256 files or 0.5 s).
    void add(std::string_view path, uint64_t hash, uint64_t size);
    /// Writes what add() buffered; throws patchwork::Error naming the manifest and the cause.
    void flush();
    /// Flushes and marks the shard complete.
    void complete();

private:
    std::filesystem::path path_;
    int fd_ = -1;
    std::string pending_;
    size_t pending_lines_ = 0;
    std::chrono::steady_clock::time_point last_flush_ = std::chrono::steady_clock::now();
};

/// What a shard's manifest says of itself.
struct ShardState {
    Shard shard;
    uint64_t files = 0;
    bool complete = false;
};

/// Every manifest of a directory, read for lookups by path.
class ManifestIndex {
public:
    struct Entry {
        uint64_t path_hash = 0;  ///< hash_bytes of the path
        uint64_t hash = 0;       ///< of the content
        uint64_t size = 0;
        bool conflict = false;   ///< recorded again with other contents (a bug or a tampered manifest)
    };

    /// Reads DIR/manifests/shard-*.txt (none: an empty index). Throws patchwork::Error naming
    /// a manifest that cannot be read or a line that is not a manifest line.
    static ManifestIndex read(const std::filesystem::path& dir);

    /// The entry recorded for `path`, or null.
    const Entry* find(std::string_view path) const;
    size_t size() const { return entries_.size(); }
    const std::vector<ShardState>& shards() const { return shards_; }

    static uint64_t path_hash(std::string_view path);

private:
    std::vector<Entry> entries_;  // sorted by path_hash
    std::vector<ShardState> shards_;
};

} // namespace patchwork::cli
