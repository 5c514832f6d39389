// AtomicFile: write a file under a temporary name and rename it into place, so a failed or
// interrupted write never leaves a half-written file under the real name (DESIGN.md §7).
//
// Several files that belong together are written in two phases: finish() every one of them
// (flush and check for write errors), then commit() every one (rename), or commit_all() them as
// one: all renamed or none. An AtomicFile
// destroyed before commit() removes its temporary file.
#pragma once

#include <filesystem>
#include <fstream>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace patchwork {

class AtomicFile {
public:
    /// Opens "<path>.tmp-<pid>" for binary writing; throws patchwork::Error if it cannot.
    explicit AtomicFile(std::string path);
    ~AtomicFile();
    AtomicFile(const AtomicFile&) = delete;
    AtomicFile& operator=(const AtomicFile&) = delete;

    std::ostream& stream() { return out_; }
    const std::string& path() const { return path_; }

    /// Flushes and closes the temporary file; throws patchwork::Error on any write error.
    void finish();
    /// Renames the finished temporary file to path(); throws patchwork::Error on failure.
    void commit();

    /// Finishes and commits files that belong together, all or none: a target that exists and
    /// is not a regular file is refused before anything is renamed, existing targets are moved
    /// aside first and put back if a later rename fails (then no file of the set has changed,
    /// and the temporaries are removed by the destructors). Throws patchwork::Error naming the
    /// file.
    static void commit_all(std::span<AtomicFile* const> files);

private:
    std::string path_;
    std::string temp_;
    std::ofstream out_;
    bool finished_ = false;
    bool committed_ = false;
};

/// Writes `bytes` to `path` under the temporary name "<path><temp_suffix>" and renames it into
/// place, so `path` holds the old bytes or the new, never part of them (a kill -9 can leave the
/// temporary behind; a writer that reuses the same suffix writes over it). No fsync: power loss
/// is out of scope. Throws patchwork::Error naming the file and the cause ("No space left on
/// device"), after removing the temporary. Each writer of a directory needs its own suffix.
void write_file_atomically(const std::filesystem::path& path, std::span<const uint8_t> bytes, const std::string& temp_suffix);

/// An output directory that exists only if the command succeeds: creates whatever part of `path`
/// is missing, and unless keep() was called, the destructor removes the directories it created
/// (if they are still empty: a failed command leaves nothing behind, never anyone else's files).
class OutputDirectory {
public:
    /// Throws patchwork::Error naming the directory when it cannot be created.
    explicit OutputDirectory(std::filesystem::path path);
    ~OutputDirectory();
    OutputDirectory(const OutputDirectory&) = delete;
    OutputDirectory& operator=(const OutputDirectory&) = delete;

    const std::filesystem::path& path() const { return path_; }
    /// Creates a subdirectory (removed with the rest unless kept).
    std::filesystem::path sub(const std::string& name);
    void keep() { kept_ = true; }

private:
    void create(const std::filesystem::path& p);
    std::filesystem::path path_;
    std::vector<std::filesystem::path> created_;  ///< outermost first
    bool kept_ = false;
};

} // namespace patchwork
