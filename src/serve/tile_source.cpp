#include "serve/tile_source.hpp"

#include "serve/http_message.hpp"
#include "tiles3d/gzip.hpp"

#include "patchwork/build_tile.hpp"
#include "patchwork/cached_tile.hpp"
#include "patchwork/error.hpp"
#include "patchwork/tile_cache.hpp"
#include "patchwork/tile_codec.hpp"
#include "patchwork/tile_glb.hpp"

#include <algorithm>
#include <chrono>
#include <cinttypes>
#include <cstdio>
#include <filesystem>

namespace patchwork::serve {

TileSource::TileSource(const Terrain& terrain, const TileSourceOptions& options) : terrain_(terrain), options_(options) {
    options_.threads = std::max(1, options_.threads);
    options_.readers = std::max(1, options_.readers);
    if (options_.cache_only && options_.cache_path.empty()) throw Error("serving only what a cache holds needs a cache (--cache)");
    if (!options_.cache_path.empty()) {
        // Serving only what a cache holds reads it and never writes: it must exist. A cache that
        // cannot be written (a read-only mount, its permissions) is served as it is, and what
        // is built is not written back.
        std::optional<std::string> read_only_why;
        std::error_code ec;
        if (!options_.cache_only && std::filesystem::exists(options_.cache_path, ec))
            read_only_why = TileCache::why_not_writable(options_.cache_path);
        write_back_ = !options_.cache_only && !read_only_why;
        cache_ = std::make_unique<TileCache>(options_.cache_path, terrain.params(),
                                             write_back_ ? TileCache::Mode::ReadWrite : TileCache::Mode::ReadOnly);
        if (read_only_why)
            std::fprintf(stderr, "serve: cache '%s' cannot be written (%s): serving what it holds, without writing new tiles back\n",
                         options_.cache_path.c_str(), read_only_why->c_str());
        for (int k = 0; k < options_.readers; ++k) readers_.emplace_back([this] { read(); });
    }
    if (!options_.cache_only) {
        for (int k = 0; k < options_.threads; ++k) workers_.emplace_back([this] { work(); });
        background_ = std::thread([this] { background(); });
    }
}

TileSource::~TileSource() { stop(); }

ContentPtr TileSource::content_of(const Tile& tile, TileCompression compression) const {
    auto c = std::make_shared<TileContent>();
    TileGlbOptions o;
    if (options_.content_options) o = options_.content_options(tile.key.level, compression);
    else o.compression = compression;
    c->glb = tile_glb(tile, o);
    // The ETag is the hash of these bytes: it names them and no others, whatever changed
    // them (the tile, the options, the encoding).
    c->etag = entity_tag(c->glb.data(), c->glb.size());
    return c;
}

void TileSource::get(ContentKey key, const std::string& client, TileDone done) {
    if (ContentPtr c = from_memory(key)) {
        ++from_memory_;
        return done({TileOutcome::Ready, std::move(c), {}});
    }
    if (!cache_) return build_later(key, client, std::move(done));
    {
        std::lock_guard lock(queue_mutex_);
        if (!stopping_ && reads_.size() < options_.queue_capacity) {
            reads_.push_back({key, client, std::move(done)});
            reads_ready_.notify_one();
            return;
        }
    }
    ++busy_;
    done({TileOutcome::Busy, nullptr, {}});
}

// A reader: the request answered from the cache off the event loop (read_cache), or sent on
// to the generation queue.
void TileSource::read() {
    for (;;) {
        Read r;
        {
            std::unique_lock lock(queue_mutex_);
            reads_ready_.wait(lock, [&] { return stopping_ || !reads_.empty(); });
            if (stopping_) return;
            r = std::move(reads_.front());
            reads_.pop_front();
        }
        if (std::optional<TileResult> answer = read_cache(r.key)) {
            r.done(std::move(*answer));
        } else if (options_.cache_only) {
            ++missing_;
            r.done({TileOutcome::Missing, nullptr, {}});
        } else {
            build_later(r.key, r.client, std::move(r.done));
        }
    }
}

// The content row of the tile's encoding, as it is; else its tile row, decoded and written as
// GLB (and that written back as a content row); nullopt when the cache holds neither (a
// damaged row counts as none, and is rebuilt and written over unless serving only the cache).
std::optional<TileResult> TileSource::read_cache(const ContentKey& key) {
    const std::string encoding = encoding_name(key.compression), gzipped = encoding + ".gz";
    std::vector<ContentRow> contents;
    std::optional<std::vector<uint8_t>> row;
    try {
        std::lock_guard lock(cache_mutex_);
        try {
            contents = cache_->get_contents(key.tile);
        } catch (const Error& e) {
            ++corrupt_;
            std::fprintf(stderr, "serve: %s; %s\n", e.what(), options_.cache_only ? "not serving it" : "making it again");
            contents.clear();
        }
        if (std::none_of(contents.begin(), contents.end(), [&](const ContentRow& c) { return c.encoding == encoding; }))
            row = cache_->get(key.tile);
    } catch (const Error& e) {
        ++failed_;
        return TileResult{TileOutcome::Failed, nullptr, e.what()};
    }
    auto c = std::make_shared<TileContent>();
    for (ContentRow& r : contents) {
        // The stored hash was checked against the bytes: it is their ETag as it is.
        if (r.encoding == encoding) c->etag = entity_tag_of_hash(r.hash), c->glb = std::move(r.data);
        else if (r.encoding == gzipped) c->gzip_etag = entity_tag_of_hash(r.hash), c->gzip = std::move(r.data);
    }
    if (!c->etag.empty()) {
        if (c->gzip_etag.empty()) c->gzip.clear();
        remember(key, c);
        if (c->gzip.empty() && !options_.cache_only) gzip_later(key, c);
        ++from_cache_;
        return TileResult{TileOutcome::Ready, std::move(c), {}};
    }
    if (!row) return std::nullopt;
    std::string why;
    const std::optional<Tile> tile = decode_cached_tile(*row, key.tile, &why);
    if (!tile) {
        ++corrupt_;
        std::fprintf(stderr, "serve: the cache row of %s is damaged (%s); %s\n", describe(key.tile).c_str(), why.c_str(),
                     options_.cache_only ? "not serving it" : "building it again");
        return std::nullopt;
    }
    ContentPtr made = content_of(*tile, key.compression);
    remember(key, made);
    ++from_cache_tile_;
    if (!options_.cache_only) {
        write_later(std::nullopt, StoredContent{key.tile, encoding, made->glb});
        gzip_later(key, made);
    }
    return TileResult{TileOutcome::Ready, std::move(made), {}};
}

void TileSource::build_later(const ContentKey& key, const std::string& client, TileDone done) {
    TileOutcome refused = TileOutcome::Ready;
    {
        std::lock_guard lock(queue_mutex_);
        if (stopping_) {
            refused = TileOutcome::Failed;
        } else if (auto it = jobs_.find(key); it != jobs_.end()) {
            it->second->waiters.push_back(std::move(done));  // joins the build in progress: no extra work
            return;
        } else if (client_builds_[client] >= options_.builds_per_client) {
            refused = TileOutcome::TooMany;
        } else if (waiting_.size() >= options_.queue_capacity) {
            refused = TileOutcome::Busy;
        } else {
            auto job = std::make_shared<Job>();
            job->client = client;
            job->waiters.push_back(std::move(done));
            jobs_.emplace(key, std::move(job));
            ++client_builds_[client];
            waiting_.push_back(key);
            queue_ready_.notify_one();
            return;
        }
        if (client_builds_[client] == 0) client_builds_.erase(client);
    }
    if (refused == TileOutcome::TooMany) ++too_many_;
    else if (refused == TileOutcome::Busy) ++busy_;
    done({refused, nullptr, refused == TileOutcome::Failed ? "the server is stopping" : ""});
}

ContentPtr TileSource::from_memory(const ContentKey& key) {
    std::lock_guard lock(memory_mutex_);
    const auto it = lru_index_.find(key);
    if (it == lru_index_.end()) return nullptr;
    lru_.splice(lru_.begin(), lru_, it->second);
    return it->second->second;
}

void TileSource::remember(const ContentKey& key, const ContentPtr& content, bool replace) {
    const auto size = [](const ContentPtr& c) { return c->glb.size() + c->gzip.size(); };
    if (size(content) > options_.memory_bytes) return;
    std::lock_guard lock(memory_mutex_);
    if (const auto it = lru_index_.find(key); it != lru_index_.end()) {
        if (!replace) return;
        // The gzipped answer beside the plain one: only if the entry is still there.
        memory_used_ -= size(it->second->second);
        it->second->second = content;
        memory_used_ += size(content);
    } else {
        if (replace) return;
        lru_.emplace_front(key, content);
        lru_index_.emplace(key, lru_.begin());
        memory_used_ += size(content);
    }
    while (memory_used_ > options_.memory_bytes) {
        memory_used_ -= size(lru_.back().second);
        lru_index_.erase(lru_.back().first);
        lru_.pop_back();
    }
}

void TileSource::work() {
    for (;;) {
        ContentKey key;
        {
            std::unique_lock lock(queue_mutex_);
            queue_ready_.wait(lock, [&] { return stopping_ || !waiting_.empty(); });
            if (stopping_) return;
            key = waiting_.front();
            waiting_.pop_front();
        }
        build(key);
    }
}

void TileSource::build(const ContentKey& key) {
    TileResult result;
    const auto start = std::chrono::steady_clock::now();
    try {
        BuildContext ctx;
        const Tile tile = build_tile(terrain_, key.tile, ctx);
        result = {TileOutcome::Ready, content_of(tile, key.compression), {}};
        remember(key, result.content);
        if (cache_)
            write_later(std::pair(key.tile, encode_tile(tile)), StoredContent{key.tile, encoding_name(key.compression), result.content->glb});
        gzip_later(key, result.content);
        ++generated_;
        const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        std::lock_guard lock(histogram_mutex_);
        const size_t bucket = static_cast<size_t>(std::lower_bound(kBuildSecondsBuckets.begin(), kBuildSecondsBuckets.end(), s) -
                                                  kBuildSecondsBuckets.begin());
        ++build_buckets_[bucket];
        build_seconds_ += s;
    } catch (const std::exception& e) {
        ++failed_;
        result = {TileOutcome::Failed, nullptr, e.what()};
    }
    std::shared_ptr<Job> job;
    {
        std::lock_guard lock(queue_mutex_);
        const auto it = jobs_.find(key);
        job = it->second;
        jobs_.erase(it);
        if (--client_builds_[job->client] == 0) client_builds_.erase(job->client);
    }
    for (TileDone& d : job->waiters) d(result);
}

void TileSource::write_later(std::optional<std::pair<TileKey, std::vector<uint8_t>>> tile_row, std::optional<StoredContent> content_row) {
    if (!write_back_) return;
    std::lock_guard lock(writes_mutex_);
    if (writer_stopping_) return;
    if (tile_row) writes_.push_back(std::move(*tile_row));
    if (content_row) content_writes_.push_back(std::move(*content_row));
    writes_ready_.notify_one();
}

void TileSource::gzip_later(const ContentKey& key, const ContentPtr& content) {
    // At most this much waits to be gzipped; past it a tile stays plain (until read again).
    constexpr size_t kMaxWaiting = 64u << 20;
    // Kept nowhere (no memory cache, no cache file): not worth zlib's time, nor the memory the
    // wait would hold.
    if (options_.memory_bytes == 0 && !cache_) return;
    std::lock_guard lock(writes_mutex_);
    if (writer_stopping_ || !background_.joinable() || to_gzip_bytes_ + content->glb.size() > kMaxWaiting) return;
    to_gzip_bytes_ += content->glb.size();
    to_gzip_.emplace_back(key, content);
}

bool TileSource::idle() const {
    std::lock_guard lock(queue_mutex_);
    return jobs_.empty() && reads_.empty();
}

// The writes, in batches, and the gzipping, while the workers are idle.
void TileSource::background() {
    using namespace std::chrono_literals;
    for (;;) {
        bool last = false, pending = false;
        {
            std::unique_lock lock(writes_mutex_);
            // A batch is whatever arrived within half a second (or 64 rows): few transactions
            // while generating fast, and little lost if the process is killed. With tiles to
            // gzip, it looks again every 20 ms for a moment when nothing is being built.
            writes_ready_.wait_for(lock, to_gzip_.empty() ? 500ms : 20ms,
                                   [&] { return writer_stopping_ || writes_.size() + content_writes_.size() >= 64; });
            last = writer_stopping_;
            pending = !to_gzip_.empty();
        }
        if (pending && !last && idle()) gzip_while_idle();
        if (cache_ && write_back_) write_batch();
        if (last) return;
    }
}

void TileSource::gzip_while_idle() {
    for (int k = 0; k < 64 && idle(); ++k) {
        std::pair<ContentKey, ContentPtr> item;
        {
            std::lock_guard lock(writes_mutex_);
            if (to_gzip_.empty() || writer_stopping_) return;
            item = std::move(to_gzip_.front());
            to_gzip_.pop_front();
            to_gzip_bytes_ -= item.second->glb.size();
        }
        auto c = std::make_shared<TileContent>(*item.second);
        c->gzip = gzip_compressed(c->glb);
        c->gzip_etag = entity_tag(c->gzip.data(), c->gzip.size());
        remember(item.first, c, true);
        if (cache_) write_later(std::nullopt, StoredContent{item.first.tile, encoding_name(item.first.compression) + ".gz", c->gzip});
    }
}

void TileSource::write_batch() {
    std::vector<std::pair<TileKey, std::vector<uint8_t>>> rows;
    std::vector<StoredContent> contents;
    {
        std::lock_guard lock(writes_mutex_);
        rows.swap(writes_);
        contents.swap(content_writes_);
    }
    if (rows.empty() && contents.empty()) return;
    try {
        // Tile rows and their content rows in one transaction: all of a batch or none.
        std::lock_guard lock(cache_mutex_);
        cache_->begin();
        try {
            cache_->put(rows);
            cache_->put_contents(contents);
            cache_->commit();
        } catch (...) {
            cache_->rollback();
            throw;
        }
        written_ += rows.size() + contents.size();
        if (write_failure_reported_)
            std::fprintf(stderr, "serve: writing back to the cache again; %" PRIu64 " rows were not written meanwhile\n", unwritten_);
        write_failure_reported_ = false;
        unwritten_ = 0;
    } catch (const Error& e) {
        // Serving goes on from memory and generation; the cache keeps what it had. Said when the
        // write-back starts failing and when it works again, at most once a minute: on a nearly
        // full disk a small batch fits now and then between failing ones.
        const auto now = std::chrono::steady_clock::now();
        if (!write_failure_reported_ && (!last_failure_report_ || now - *last_failure_report_ > std::chrono::minutes(1))) {
            std::fprintf(stderr, "serve: cannot write back to the cache (%s); serving on, without writing tiles back until it can\n",
                         e.what());
            write_failure_reported_ = true;
            last_failure_report_ = now;
        }
        unwritten_ += rows.size() + contents.size();
        not_written_ += rows.size() + contents.size();
    }
}

void TileSource::stop() {
    {
        std::lock_guard lock(queue_mutex_);
        if (stopping_ && workers_.empty() && readers_.empty()) return;
        stopping_ = true;
        queue_ready_.notify_all();
        reads_ready_.notify_all();
    }
    for (std::thread& t : readers_) t.join();
    readers_.clear();
    for (std::thread& t : workers_) t.join();
    workers_.clear();
    // Whoever still waits for a tile that was never read or started hears why.
    std::deque<Read> reads;
    std::vector<std::shared_ptr<Job>> jobs;
    {
        std::lock_guard lock(queue_mutex_);
        reads.swap(reads_);
        for (const ContentKey& key : waiting_) jobs.push_back(jobs_.at(key));
        waiting_.clear();
        jobs_.clear();
        client_builds_.clear();
    }
    for (Read& r : reads) r.done({TileOutcome::Failed, nullptr, "the server is stopping"});
    for (auto& job : jobs)
        for (TileDone& d : job->waiters) d({TileOutcome::Failed, nullptr, "the server is stopping"});
    if (background_.joinable()) {
        {
            std::lock_guard lock(writes_mutex_);
            writer_stopping_ = true;
            to_gzip_.clear();
            to_gzip_bytes_ = 0;
            writes_ready_.notify_one();
        }
        background_.join();
    }
    std::lock_guard lock(cache_mutex_);
    cache_.reset();
}

TileSourceStats TileSource::stats() const {
    TileSourceStats s{from_memory_.load(), from_cache_.load(), from_cache_tile_.load(), generated_.load(), busy_.load(), too_many_.load(),
                      missing_.load(), failed_.load(), corrupt_.load(), written_.load(), not_written_.load()};
    {
        std::lock_guard lock(queue_mutex_);
        s.queued = waiting_.size() + reads_.size();
    }
    std::lock_guard lock(histogram_mutex_);
    s.build_buckets = build_buckets_;
    s.build_seconds = build_seconds_;
    return s;
}

} // namespace patchwork::serve
