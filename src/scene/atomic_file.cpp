#include "patchwork/atomic_file.hpp"

#include "patchwork/error.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <vector>
#include <fcntl.h>
#include <unistd.h>

namespace patchwork {

void write_file_atomically(const std::filesystem::path& path, std::span<const uint8_t> bytes, const std::string& temp_suffix) {
    const std::string temp = path.string() + temp_suffix;
    const int fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd < 0) throw Error("cannot create '" + temp + "': " + std::strerror(errno));
    const auto fail = [&](const char* what) {
        const int e = errno;
        ::close(fd);
        ::unlink(temp.c_str());
        throw Error(std::string("cannot ") + what + " '" + path.string() + "': " + std::strerror(e));
    };
    for (size_t done = 0; done < bytes.size();) {
        const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
        if (n < 0) {
            if (errno == EINTR) continue;
            fail("write");
        }
        done += static_cast<size_t>(n);
    }
    // close() reports what a network or quota file system kept back from write().
    if (::close(fd) != 0) {
        const int e = errno;
        ::unlink(temp.c_str());
        throw Error("cannot write '" + path.string() + "': " + std::strerror(e));
    }
    if (::rename(temp.c_str(), path.c_str()) != 0) {
        const int e = errno;
        ::unlink(temp.c_str());
        throw Error("cannot rename '" + temp + "' to '" + path.string() + "': " + std::strerror(e));
    }
}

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

void AtomicFile::commit_all(std::span<AtomicFile* const> files) {
    for (AtomicFile* f : files) f->finish();
    namespace fs = std::filesystem;
    for (AtomicFile* f : files) {
        std::error_code ec;
        const fs::file_status st = fs::symlink_status(f->path_, ec);
        if (fs::exists(st) && !fs::is_regular_file(st))
            throw Error("cannot write '" + f->path_ + "': it exists and is not a regular file");
    }
    // Existing targets are moved aside, so that a failed rename can put every one of them back.
    const std::string suffix = ".old-" + std::to_string(static_cast<long>(::getpid()));
    std::vector<AtomicFile*> moved_aside;
    const auto restore = [&] {
        for (AtomicFile* f : moved_aside) std::rename((f->path_ + suffix).c_str(), f->path_.c_str());
    };
    for (AtomicFile* f : files) {
        if (::access(f->path_.c_str(), F_OK) != 0) continue;
        if (std::rename(f->path_.c_str(), (f->path_ + suffix).c_str()) != 0) {
            const std::string why = std::strerror(errno);
            restore();
            throw Error("cannot replace '" + f->path_ + "': " + why);
        }
        moved_aside.push_back(f);
    }
    for (size_t k = 0; k < files.size(); ++k) {
        if (std::rename(files[k]->temp_.c_str(), files[k]->path_.c_str()) == 0) continue;
        const std::string why = std::strerror(errno);
        for (size_t j = 0; j < k; ++j) std::rename(files[j]->path_.c_str(), files[j]->temp_.c_str());
        restore();
        throw Error("cannot rename '" + files[k]->temp_ + "' to '" + files[k]->path_ + "': " + why + " (no file was changed)");
    }
    for (AtomicFile* f : files) f->committed_ = true;
    for (AtomicFile* f : moved_aside) std::remove((f->path_ + suffix).c_str());
}

OutputDirectory::OutputDirectory(std::filesystem::path path) : path_(std::move(path)) { create(path_); }

void OutputDirectory::create(const std::filesystem::path& p) {
    namespace fs = std::filesystem;
    std::vector<fs::path> missing;
    std::error_code ec;
    for (fs::path q = p; !q.empty() && !fs::exists(fs::symlink_status(q, ec)); q = q.parent_path()) {
        missing.push_back(q);
        if (q == q.parent_path()) break;
    }
    for (auto it = missing.rbegin(); it != missing.rend(); ++it) {
        if (!fs::create_directory(*it, ec) || ec)
            throw Error("cannot create output directory '" + it->string() + "': " + (ec ? ec.message() : "it exists"));
        created_.push_back(*it);
    }
    if (!fs::is_directory(p, ec)) throw Error("output directory '" + p.string() + "' is not a directory");
}

std::filesystem::path OutputDirectory::sub(const std::string& name) {
    const std::filesystem::path p = path_ / name;
    create(p);
    return p;
}

OutputDirectory::~OutputDirectory() {
    if (kept_) return;
    std::error_code ec;
    for (auto it = created_.rbegin(); it != created_.rend(); ++it)
        if (std::filesystem::is_empty(*it, ec) && !ec) std::filesystem::remove(*it, ec);
}

} // namespace patchwork
