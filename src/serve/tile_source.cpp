#include "serve/tile_source.hpp"

#include "patchwork/build_tile.hpp"
#include "patchwork/cached_tile.hpp"
#include "patchwork/error.hpp"
#include "patchwork/hash.hpp"
#include "patchwork/tile_cache.hpp"
#include "patchwork/tile_codec.hpp"
#include "patchwork/tile_glb.hpp"

#include <bit>
#include <chrono>
#include <cstdio>

namespace patchwork::serve {

TileSource::TileSource(const Terrain& terrain, const TileSourceOptions& options) : terrain_(terrain), options_(options) {
    if (options_.threads < 1) options_.threads = 1;
    if (!options_.cache_path.empty()) {
        cache_ = std::make_unique<TileCache>(options_.cache_path, terrain.params(), TileCache::Mode::ReadWrite);
        writer_ = std::thread([this] { write_back(); });
    }
    for (int k = 0; k < options_.threads; ++k) workers_.emplace_back([this] { work(); });
}

TileSource::~TileSource() { stop(); }

ContentPtr TileSource::content_of(const Tile& tile) const {
    auto c = std::make_shared<TileContent>();
    const TileGlbOptions o = options_.content_options ? options_.content_options(tile.key.level) : TileGlbOptions{};
    c->glb = tile_glb(tile, o);
    // The GLB is a function of the tile, the options it was written with and the encoding's
    // version: the ETag hashes all three, so it names these bytes and no others (a client that
    // kept an older encoding's bytes revalidates to the new ones, not to a 304).
    const uint64_t named[4] = {tile.content_hash(), std::bit_cast<uint64_t>(o.skirt_depth_m), std::bit_cast<uint64_t>(o.skirt_floor_m),
                               kTileGlbEncoding};
    c->etag = "\"" + hash_hex(hash_bytes(named, sizeof named)) + "\"";
    return c;
}

std::optional<ContentPtr> TileSource::get(TileKey key) {
    if (ContentPtr c = from_memory(key)) {
        ++from_memory_;
        return c;
    }
    if (cache_) {
        std::optional<std::vector<uint8_t>> row;
        {
            std::lock_guard lock(cache_mutex_);
            row = cache_->get(key);
        }
        // A damaged row is built again (and the new tile written over it), never served.
        std::string why;
        const std::optional<Tile> tile = row ? decode_cached_tile(*row, key, &why) : std::nullopt;
        if (!tile && row) {
            ++corrupt_;
            std::fprintf(stderr, "serve: the cache row of %s is damaged (%s); building it again\n", describe(key).c_str(), why.c_str());
        }
        if (tile) {
            ContentPtr c = content_of(*tile);
            remember(key, c);
            ++from_cache_;
            return c;
        }
    }
    std::shared_future<ContentPtr> future;
    {
        std::lock_guard lock(queue_mutex_);
        if (stopping_) throw Error("the server is stopping");
        if (auto it = jobs_.find(key); it != jobs_.end()) {
            future = it->second->future;
        } else {
            if (waiting_.size() >= options_.queue_capacity) {
                ++busy_;
                return std::nullopt;
            }
            auto job = std::make_shared<Job>();
            future = job->future;
            jobs_.emplace(key, std::move(job));
            waiting_.push_back(key);
            queue_ready_.notify_one();
        }
    }
    return future.get();  // rethrows the build's Error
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
    BuildContext ctx;
    for (;;) {
        TileKey key;
        std::shared_ptr<Job> job;
        {
            std::unique_lock lock(queue_mutex_);
            queue_ready_.wait(lock, [&] { return stopping_ || !waiting_.empty(); });
            if (stopping_) return;
            key = waiting_.front();
            waiting_.pop_front();
            job = jobs_.at(key);
        }
        try {
            const Tile tile = build_tile(terrain_, key, ctx);
            ContentPtr c = content_of(tile);
            remember(key, c);
            if (cache_) {
                std::vector<uint8_t> row = encode_tile(tile);
                std::lock_guard lock(writes_mutex_);
                writes_.emplace_back(key, std::move(row));
                writes_ready_.notify_one();
            }
            ++generated_;
            job->promise.set_value(std::move(c));
        } catch (...) {
            ++failed_;
            job->promise.set_exception(std::current_exception());
        }
        std::lock_guard lock(queue_mutex_);
        jobs_.erase(key);
    }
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
        if (stopping_ && workers_.empty()) return;
        stopping_ = true;
        queue_ready_.notify_all();
    }
    for (std::thread& t : workers_) t.join();
    workers_.clear();
    {
        // Whoever still waits for a tile that was never started hears why.
        std::lock_guard lock(queue_mutex_);
        for (const TileKey& key : waiting_)
            jobs_.at(key)->promise.set_exception(std::make_exception_ptr(Error("the server is stopping")));
        waiting_.clear();
        jobs_.clear();
    }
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
    return {from_memory_.load(), from_cache_.load(), generated_.load(), busy_.load(), failed_.load(), corrupt_.load(), written_.load()};
}

} // namespace patchwork::serve
