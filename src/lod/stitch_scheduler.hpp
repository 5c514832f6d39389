// StitchScheduler: keeps the drawn tiles' terrain stitched to their neighbours while the drawn
// set changes from frame to frame (DESIGN.md §8), with the stitching on worker threads.
//
//   drawn_tiles(cut, resident) ─► update(drawn, tile_of)   each drawn tile's neighbourhood; a job
//                                      │                    for each whose drawn mesh was stitched
//                                      ▼                    against another one and is not asked for
//                                 workers: stitch_terrain of the tile and the tiles touching it,
//                                      │    then prepare() (the viewer packs it for the GPU)
//                                      ▼
//                                 pop() ─► the caller draws it ─► accept()
//
// A tile's stitched mesh depends only on itself and the drawn tiles that touch it (lod_stitch.hpp),
// so a job stitches just those. A result whose tile's neighbourhood has changed again while it ran
// is dropped by pop (the job for the new neighbourhood is already asked for). A neighbourhood is
// worked out again only when the drawn set changes, which most frames it does not.
//
// One thread calls every member; the jobs read only what they were given. Destroying the
// scheduler waits for the jobs that are running.
#pragma once

#include "patchwork/tile.hpp"
#include "patchwork/tile_coord.hpp"
#include "patchwork/world_params.hpp"

#include <functional>
#include <memory>
#include <set>
#include <span>
#include <string>
#include <vector>

namespace patchwork {

/// The drawn tiles that touch tile `key` along an edge or at a corner, ascending: found by probes
/// just outside its sides at the quarter points (a finer neighbour covers half a side) and at its
/// corners, each probe taking the finest drawn tile that contains it. `drawn` must be disjoint.
std::vector<TileKey> touching_tiles(TileKey key, const std::set<TileKey>& drawn);

/// One finished job.
struct StitchedTerrain {
    TileKey key;
    std::vector<TileKey> around;           ///< the neighbourhood it was stitched against
    std::shared_ptr<const void> prepared;  ///< prepare's result; null when the job failed
    std::string error;                     ///< why the job failed (it is asked for again)
};

class StitchScheduler {
public:
    /// Gives the tile drawn at a key (every key update passes is one).
    using TileOf = std::function<std::shared_ptr<const Tile>(const TileKey&)>;
    /// Runs on a worker after each stitch: makes what the caller draws from the stitched mesh.
    using Prepare = std::function<std::shared_ptr<const void>(TileMesh&& stitched)>;

    /// `params` is copied: the jobs never read the caller's.
    StitchScheduler(const WorldParams& params, Prepare prepare);
    ~StitchScheduler();
    StitchScheduler(const StitchScheduler&) = delete;
    StitchScheduler& operator=(const StitchScheduler&) = delete;

    /// The drawn set of this frame (disjoint, any levels): starts a job for each tile whose
    /// accepted stitch and asked-for job are both for another neighbourhood than its current one.
    void update(std::span<const TileKey> drawn, const TileOf& tile_of);

    /// The next result whose tile is still drawn with the neighbourhood it was made for (or a
    /// failed job, with its error); false when there is none.
    bool pop(StitchedTerrain& out);

    /// The caller now draws `result`: its tile needs no job until its neighbourhood changes.
    void accept(const StitchedTerrain& result);

    /// The tile at `key` was dropped or drawn anew unstitched: its stitch is unknown again.
    void forget(TileKey key);

    /// Blocks until every job has finished (reproducible runs).
    void wait();

    /// The neighbourhood of a drawn tile as the last update worked it out (nullptr if not drawn).
    const std::vector<TileKey>* neighbourhood(TileKey key) const;

    size_t jobs_started() const;  ///< since the start

private:
    struct State;
    std::unique_ptr<State> s_;
};

} // namespace patchwork
