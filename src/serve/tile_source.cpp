#include "serve/tile_source.hpp"

#include "serve/http_message.hpp"

#include "patchwork/build_tile.hpp"
#include "patchwork/cached_tile.hpp"
#include "patchwork/error.hpp"
#include "patchwork/tile_cache.hpp"
#include "patchwork/tile_codec.hpp"
#include "patchwork/tile_glb.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>

namespace patchwork::serve {

TileSource::TileSource(const Terrain& terrain, const TileSourceOptions& options) : terrain_(terrain), options_(options) {
    options_.threads = std::max(1, options_.threads);
    options_.readers = std::max(1, options_.readers);
    if (options_.cache_only && options_.cache_path.empty()) throw Error("serving only what a cache holds needs a cache (--cache)");
    if (!options_.cache_path.empty()) {
        // Serving only what a cache holds reads it and never writes: it must exist.
        cache_ = std::make_unique<TileCache>(options_.cache_path, terrain.params(),
                                             options_.cache_only ? TileCache::Mode::ReadOnly : TileCache::Mode::ReadWrite);
        if (!options_.cache_only) writer_ = std::thread([this] { write_back(); });
        for (int k = 0; k < options_.readers; ++k) readers_.emplace_back([this] { read(); });
    }
    if (!options_.cache_only)
        for (int k = 0; k < options_.threads; ++k) workers_.emplace_back([this] { work(); });
}

TileSource::~TileSource() { stop(); }

ContentPtr TileSource::content_of(const Tile& tile) const {
    auto c = std::make_shared<TileContent>();
    const TileGlbOptions o = options_.content_options ? options_.content_options(tile.key.level) : TileGlbOptions{};
    c->glb = tile_glb(tile, o);
    // The ETag is the hash of these bytes: it names them and no others, whatever changed
    // them (the tile, the options, the encoding).
    c->etag = entity_tag(c->glb.data(), c->glb.size());
    return c;
}

void TileSource::get(TileKey key, const std::string& client, TileDone done) {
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

// A reader: the cache's row for the tile, decoded and made GLB off the event loop; a miss (or a
// damaged row, which is built again and written over) goes to the generation queue.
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
        std::optional<std::vector<uint8_t>> row;
        try {
            std::lock_guard lock(cache_mutex_);
            row = cache_->get(r.key);
        } catch (const Error& e) {
            ++failed_;
            r.done({TileOutcome::Failed, nullptr, e.what()});
            continue;
        }
        std::string why;
        const std::optional<Tile> tile = row ? decode_cached_tile(*row, r.key, &why) : std::nullopt;
        if (!tile && row) {
            ++corrupt_;
            std::fprintf(stderr, "serve: the cache row of %s is damaged (%s); %s\n", describe(r.key).c_str(), why.c_str(),
                         options_.cache_only ? "not serving it" : "building it again");
        }
        if (tile) {
            ContentPtr c = content_of(*tile);
            remember(r.key, c);
            ++from_cache_;
            r.done({TileOutcome::Ready, std::move(c), {}});
        } else if (options_.cache_only) {
            ++missing_;
            r.done({TileOutcome::Missing, nullptr, {}});
        } else {
            build_later(r.key, r.client, std::move(r.done));
        }
    }
}

void TileSource::build_later(TileKey key, const std::string& client, TileDone done) {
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

ContentPtr TileSource::from_memory(TileKey key) {
    std::lock_guard lock(memory_mutex_);
    const auto it = lru_index_.find(key);
    if (it == lru_index_.end()) return nullptr;
    lru_.splice(lru_.begin(), lru_, it->second);
    return it->second->second;
}

void TileSource::remember(TileKey key, const ContentPtr& content) {
    const size_t bytes = content->glb.size();
    if (bytes > options_.memory_bytes) return;
    std::lock_guard lock(memory_mutex_);
    if (lru_index_.count(key)) return;
    lru_.emplace_front(key, content);
    lru_index_.emplace(key, lru_.begin());
    memory_used_ += bytes;
    while (memory_used_ > options_.memory_bytes) {
        memory_used_ -= lru_.back().second->glb.size();
        lru_index_.erase(lru_.back().first);
        lru_.pop_back();
    }
}

void TileSource::work() {
    for (;;) {
        TileKey key;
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

void TileSource::build(TileKey key) {
    TileResult result;
    const auto start = std::chrono::steady_clock::now();
    try {
        BuildContext ctx;
        const Tile tile = build_tile(terrain_, key, ctx);
        result = {TileOutcome::Ready, content_of(tile), {}};
        remember(key, result.content);
        if (cache_) {
            std::vector<uint8_t> row = encode_tile(tile);
            std::lock_guard lock(writes_mutex_);
            writes_.emplace_back(key, std::move(row));
            writes_ready_.notify_one();
        }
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

void TileSource::write_back() {
    using namespace std::chrono_literals;
    for (;;) {
        std::vector<std::pair<TileKey, std::vector<uint8_t>>> batch;
        bool last = false;
        {
            std::unique_lock lock(writes_mutex_);
            // A batch is whatever arrived within half a second (or 64 tiles): few transactions
            // while generating fast, and little lost if the process is killed.
            writes_ready_.wait_for(lock, 500ms, [&] { return writer_stopping_ || writes_.size() >= 64; });
            batch.swap(writes_);
            last = writer_stopping_;
        }
        if (!batch.empty()) {
            try {
                std::lock_guard lock(cache_mutex_);
                cache_->put(batch);
                written_ += batch.size();
            } catch (const Error& e) {
                // Serving goes on from memory and generation; the cache keeps what it had.
                std::fprintf(stderr, "serve: could not write %zu tiles back to the cache: %s\n", batch.size(), e.what());
            }
        }
        if (last) return;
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
        for (const TileKey& key : waiting_) jobs.push_back(jobs_.at(key));
        waiting_.clear();
        jobs_.clear();
        client_builds_.clear();
    }
    for (Read& r : reads) r.done({TileOutcome::Failed, nullptr, "the server is stopping"});
    for (auto& job : jobs)
        for (TileDone& d : job->waiters) d({TileOutcome::Failed, nullptr, "the server is stopping"});
    if (writer_.joinable()) {
        {
            std::lock_guard lock(writes_mutex_);
            writer_stopping_ = true;
            writes_ready_.notify_one();
        }
        writer_.join();
    }
    std::lock_guard lock(cache_mutex_);
    cache_.reset();
}

TileSourceStats TileSource::stats() const {
    TileSourceStats s{from_memory_.load(), from_cache_.load(), generated_.load(), busy_.load(), too_many_.load(), missing_.load(),
                      failed_.load(), corrupt_.load(), written_.load()};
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
