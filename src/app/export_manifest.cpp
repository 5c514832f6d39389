#include "app/export_manifest.hpp"

#include "app/export_record.hpp"

#include "patchwork/error.hpp"
#include "patchwork/hash.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <chrono>
#include <cstring>
#include <regex>

namespace patchwork::cli {

namespace fs = std::filesystem;

namespace {

constexpr const char* kHeader = "# patchwork 3dtiles export manifest, shard ";
constexpr const char* kComplete = "# complete";

std::string shard_text(Shard s) { return std::to_string(s.k) + "/" + std::to_string(s.n); }

// The length of `text` up to and including its last newline: a line after it was cut short.
size_t whole_lines(std::string_view text) {
    const size_t nl = text.rfind('\n');
    return nl == std::string_view::npos ? 0 : nl + 1;
}

} // namespace

fs::path manifest_path(const fs::path& dir, Shard shard) {
    return dir / "manifests" / ("shard-" + std::to_string(shard.k) + "-of-" + std::to_string(shard.n) + ".txt");
}

ShardManifest::ShardManifest(const fs::path& dir, Shard shard) : path_(manifest_path(dir, shard)) {
    std::error_code ec;
    fs::create_directories(path_.parent_path(), ec);
    if (ec) throw Error("cannot create '" + path_.parent_path().string() + "': " + ec.message());
    fd_ = ::open(path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0) throw Error("cannot open the manifest '" + path_.string() + "': " + std::strerror(errno));
    const std::string text = read_whole_file(path_).value_or(std::string());
    const size_t keep = whole_lines(text);
    std::string_view kept(text.data(), keep);
    // A rerun after the shard completed appends again: the mark is taken off, and put back
    // when this run completes.
    const std::string mark = std::string(kComplete) + "\n";
    size_t end = keep;
    while (kept.substr(0, end).ends_with(mark)) end -= mark.size();
    if (::ftruncate(fd_, static_cast<off_t>(end)) != 0 || ::lseek(fd_, 0, SEEK_END) < 0)
        throw Error("cannot append to the manifest '" + path_.string() + "': " + std::strerror(errno));
    if (end == 0) pending_ = std::string(kHeader) + shard_text(shard) + "\n";
    flush();
}

ShardManifest::~ShardManifest() {
    try {
        flush();
    } catch (const Error&) {
        // The run is already failing, or the lines are lost; either way the next run writes
        // those files again.
    }
    if (fd_ >= 0) ::close(fd_);
}

void ShardManifest::add(std::string_view path, uint64_t hash, uint64_t size) {
    pending_ += hash_hex(hash);
    pending_ += ' ';
    pending_ += std::to_string(size);
    pending_ += ' ';
    pending_ += path;
    pending_ += '\n';
    // At most 256 lines or half a second unlisted: what a kill loses is written again.
    if (++pending_lines_ >= 256 || std::chrono::steady_clock::now() - last_flush_ > std::chrono::milliseconds(500)) flush();
}

void ShardManifest::flush() {
    for (size_t done = 0; done < pending_.size();) {
        const ssize_t n = ::write(fd_, pending_.data() + done, pending_.size() - done);
        if (n < 0) {
            if (errno == EINTR) continue;
            const int e = errno;
            // What got out is a cut-short last line at worst, which the next reader drops.
            pending_.clear(), pending_lines_ = 0;
            throw Error("cannot write the manifest '" + path_.string() + "': " + std::strerror(e));
        }
        done += static_cast<size_t>(n);
    }
    pending_.clear();
    pending_lines_ = 0;
    last_flush_ = std::chrono::steady_clock::now();
}

void ShardManifest::complete() {
    pending_ += kComplete;
    pending_ += '\n';
    flush();
}

uint64_t ManifestIndex::path_hash(std::string_view path) { return hash_bytes(path.data(), path.size(), 0x6d616e6966657374ull); }

ManifestIndex ManifestIndex::read(const fs::path& dir) {
    ManifestIndex index;
    const fs::path manifests = dir / "manifests";
    std::error_code ec;
    if (!fs::is_directory(manifests, ec)) return index;
    std::vector<fs::path> files;
    static const std::regex name(R"(shard-([0-9]{1,9})-of-([0-9]{1,9})\.txt)");
    for (auto it = fs::directory_iterator(manifests, ec); !ec && it != fs::directory_iterator(); it.increment(ec)) {
        std::smatch m;
        const std::string n = it->path().filename().string();
        if (std::regex_match(n, m, name)) files.push_back(it->path());
    }
    if (ec) throw Error("cannot list '" + manifests.string() + "': " + ec.message());
    std::sort(files.begin(), files.end());
    for (const fs::path& file : files) {
        std::optional<std::string> read = read_whole_file(file);
        if (!read) throw Error("cannot read the manifest '" + file.string() + "'");
        std::string text = std::move(*read);
        text.resize(whole_lines(text));
        ShardState state;
        std::smatch m;
        const std::string n = file.filename().string();
        std::regex_match(n, m, name);
        state.shard.k = static_cast<uint32_t>(std::stoul(m[1])), state.shard.n = static_cast<uint32_t>(std::stoul(m[2]));
        size_t line_no = 0;
        for (size_t pos = 0; pos < text.size();) {
            const size_t nl = text.find('\n', pos);
            const std::string_view line(text.data() + pos, nl - pos);
            pos = nl + 1;
            ++line_no;
            if (line.starts_with("#")) {
                state.complete = line == kComplete;
                continue;
            }
            const auto bad = [&] { return Error(file.string() + ":" + std::to_string(line_no) + ": not a manifest line"); };
            if (line.size() < 20 || line[16] != ' ') throw bad();
            Entry e;
            if (std::from_chars(line.data(), line.data() + 16, e.hash, 16).ptr != line.data() + 16) throw bad();
            const size_t space = line.find(' ', 17);
            if (space == std::string_view::npos || space + 1 >= line.size()) throw bad();
            const auto r = std::from_chars(line.data() + 17, line.data() + space, e.size);
            if (r.ec != std::errc() || r.ptr != line.data() + space) throw bad();
            const std::string_view path = line.substr(space + 1);
            e.path_hash = path_hash(path);
            index.entries_.push_back(e);
            state.complete = false;
            ++state.files;
        }
        index.shards_.push_back(state);
    }
    std::stable_sort(index.entries_.begin(), index.entries_.end(), [](const Entry& a, const Entry& b) { return a.path_hash < b.path_hash; });
    // The same file listed twice with the same bytes (rewritten after a kill) is one entry.
    std::vector<Entry> unique;
    for (const Entry& e : index.entries_) {
        if (!unique.empty() && unique.back().path_hash == e.path_hash) {
            if (unique.back().hash != e.hash || unique.back().size != e.size) unique.back().conflict = true;
            continue;
        }
        unique.push_back(e);
    }
    index.entries_ = std::move(unique);
    return index;
}

const ManifestIndex::Entry* ManifestIndex::find(std::string_view path) const {
    const uint64_t h = path_hash(path);
    const auto it = std::lower_bound(entries_.begin(), entries_.end(), h, [](const Entry& e, uint64_t v) { return e.path_hash < v; });
    return it != entries_.end() && it->path_hash == h ? &*it : nullptr;
}

} // namespace patchwork::cli
