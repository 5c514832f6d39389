// AtomicFile: write a file under a temporary name and rename it into place, so a failed or
// interrupted write never leaves a half-written file under the real name (DESIGN.md §7).
//
// Several files that belong together are written in two phases: finish() every one of them
// (flush and check for write errors), then commit() every one (rename). An AtomicFile
// destroyed before commit() removes its temporary file.
#pragma once

#include <fstream>
#include <string>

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

private:
    std::string path_;
    std::string temp_;
    std::ofstream out_;
    bool finished_ = false;
    bool committed_ = false;
};

} // namespace patchwork
