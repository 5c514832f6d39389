#include "patchwork/atomic_file.hpp"

#include "patchwork/error.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <unistd.h>

namespace patchwork {

AtomicFile::AtomicFile(std::string path) : path_(std::move(path)) {
    temp_ = path_ + ".tmp-" + std::to_string(static_cast<long>(::getpid()));
    out_.open(temp_, std::ios::binary | std::ios::trunc);
    if (!out_) throw Error("cannot create '" + temp_ + "': " + std::strerror(errno));
}

AtomicFile::~AtomicFile() {
    if (committed_) return;
    if (out_.is_open()) out_.close();
    std::remove(temp_.c_str());
}

void AtomicFile::finish() {
    if (finished_) return;
    out_.flush();
    const bool ok = static_cast<bool>(out_);
    out_.close();
    if (!ok || out_.fail()) throw Error("cannot write '" + path_ + "' (disk full or not writable?)");
    finished_ = true;
}

void AtomicFile::commit() {
    finish();
    if (std::rename(temp_.c_str(), path_.c_str()) != 0)
        throw Error("cannot rename '" + temp_ + "' to '" + path_ + "': " + std::strerror(errno));
    committed_ = true;
}

} // namespace patchwork
