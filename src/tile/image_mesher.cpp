#include "tile/image_mesher.hpp"

#include "tile/border_chain.hpp"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <vector>

namespace patchwork {

namespace {

// One block of the image: samples [c0, c1] × [r0, r1], sharing its outer rows and columns with
// its neighbours.
struct Block {
    int c0, c1, r0, r1;
    int bx, by;  // its column and row in the layout
    GreedyMeshResult mesh;
};

// The closed border chain of a block, counter-clockwise in (column, row), in block-local
// samples. Each side is chosen by the 1-D greedy rule from that side's profile alone, so the
// two blocks sharing a side choose the same points.
std::vector<glm::ivec2> block_chain(const GridView& g, const Block& b, double max_error) {
    const int w = b.c1 - b.c0, h = b.r1 - b.r0;
    std::vector<float> profile;
    std::vector<int> bottom, right, top, left;
    EdgeSampleScratch scratch;
    const auto side = [&](int n, auto sample, std::vector<int>& picks) {
        profile.resize(static_cast<size_t>(n) + 1);
        for (int k = 0; k <= n; ++k) profile[k] = sample(k);
        greedy_edge_samples(profile, max_error, scratch, picks);
    };
    side(w, [&](int k) { return g.at(b.c0 + k, b.r0); }, bottom);
    side(h, [&](int k) { return g.at(b.c1, b.r0 + k); }, right);
    side(w, [&](int k) { return g.at(b.c0 + k, b.r1); }, top);
    side(h, [&](int k) { return g.at(b.c0, b.r0 + k); }, left);
    std::vector<glm::ivec2> chain;
    chain.reserve(bottom.size() + right.size() + top.size() + left.size());
    walk_border_chain(w, h, bottom, right, top, left, [&](int i, int j) { chain.emplace_back(i, j); });
    return chain;
}

} // namespace

ImageMesh mesh_image(const GridView& g, double max_error, uint64_t max_triangles) {
    const auto start = std::chrono::steady_clock::now();
    const int w = g.width, h = g.height;

    // The layout depends on the image size only, never on the thread count, so the mesh is
    // the same on every machine.
    const int nbx = std::max(1, (w - 1 + kImageBlockCells - 1) / kImageBlockCells);
    const int nby = std::max(1, (h - 1 + kImageBlockCells - 1) / kImageBlockCells);
    std::vector<Block> blocks;
    for (int by = 0; by < nby; ++by)
        for (int bx = 0; bx < nbx; ++bx)
            blocks.push_back({bx * (w - 1) / nbx, (bx + 1) * (w - 1) / nbx, by * (h - 1) / nby, (by + 1) * (h - 1) / nby, bx, by, {}});

    const double total_cells = static_cast<double>(w - 1) * (h - 1);
    // Blocks differ a lot in cost (flat ground against mountains): one rough block can be a
    // quarter of the image's work. They are meshed largest first, each thread taking the next
    // block when it is free (longest-processing-time-first), so the last block to finish is a
    // small one. The size estimate is the block's border chain: its sides' 1-D greedy points,
    // which follow the same roughness as its interior. Only the order of the work depends on
    // it, never a block's mesh.
    std::vector<std::vector<glm::ivec2>> chains(blocks.size());
    tbb::parallel_for(tbb::blocked_range<size_t>(0, blocks.size()), [&](const tbb::blocked_range<size_t>& range) {
        for (size_t k = range.begin(); k != range.end(); ++k) chains[k] = block_chain(g, blocks[k], max_error);
    });
    std::vector<uint32_t> order(blocks.size());
    for (size_t k = 0; k < order.size(); ++k) order[k] = static_cast<uint32_t>(k);
    std::stable_sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) { return chains[a].size() > chains[b].size(); });
    std::atomic<size_t> next{0};
    // The mesher's buffers, one set per worker thread for this call, reused from block to block.
    tbb::enumerable_thread_specific<GreedyMeshScratch> scratch;
    // One task per block; each meshes whichever block is next in that order.
    tbb::parallel_for(size_t{0}, blocks.size(), [&](size_t) {
        const size_t k = order[next.fetch_add(1, std::memory_order_relaxed)];
        Block& b = blocks[k];
        GreedyMeshOptions opt;
        opt.max_error = max_error;
        opt.canonical_order = false;  // an STL needs no canonical order
        // A budget is shared by area.
        const double share = static_cast<double>(b.c1 - b.c0) * (b.r1 - b.r0) / total_cells;
        opt.max_triangles = max_triangles ? std::max<uint64_t>(2, static_cast<uint64_t>(static_cast<double>(max_triangles) * share)) : 0;
        const GridView sub{b.c1 - b.c0 + 1, b.r1 - b.r0 + 1, g.data + static_cast<size_t>(b.r0) * g.stride + b.c0, g.stride};
        greedy_mesh(sub, chains[k], opt, scratch.local(), b.mesh);
    }, tbb::simple_partitioner());

    // Weld: vertices on block sides are shared; interior vertices belong to one block. The
    // arrays are reserved at their final size (vertices: at most), not regrown: a large image's
    // are megabytes of fresh memory.
    ImageMesh m;
    size_t vertex_bound = 0, index_count = 0;
    for (const Block& b : blocks) vertex_bound += b.mesh.vertices.size(), index_count += b.mesh.indices.size();
    m.positions.reserve(vertex_bound);
    m.indices.reserve(index_count);
    // A shared vertex lies on a line between block rows (then it is found by that line and its
    // column, corners included) or on one between block columns (by that line and its row):
    // a slot per sample of those lines, where a hash map of them was a node allocation and a
    // cache miss each.
    constexpr uint32_t kUnset = UINT32_MAX;
    std::vector<uint32_t> on_row_line(static_cast<size_t>(nby + 1) * static_cast<size_t>(w), kUnset);
    std::vector<uint32_t> on_column_line(static_cast<size_t>(nbx + 1) * static_cast<size_t>(h), kUnset);
    std::vector<uint32_t> remap;
    for (const Block& b : blocks) {
        const int bw = b.c1 - b.c0, bh = b.r1 - b.r0;
        remap.resize(b.mesh.vertices.size());
        for (size_t k = 0; k < b.mesh.vertices.size(); ++k) {
            const glm::ivec2 s = b.mesh.vertices[k];
            const int x = b.c0 + s.x, y = b.r0 + s.y;
            const auto add = [&] {
                m.positions.emplace_back(static_cast<float>(x), static_cast<float>(h - 1 - y), g.at(x, y));
                return static_cast<uint32_t>(m.positions.size() - 1);
            };
            uint32_t* slot = nullptr;
            if (s.y == 0 || s.y == bh) slot = &on_row_line[static_cast<size_t>(b.by + (s.y == bh)) * w + x];
            else if (s.x == 0 || s.x == bw) slot = &on_column_line[static_cast<size_t>(b.bx + (s.x == bw)) * h + y];
            if (!slot) {
                remap[k] = add();
                continue;
            }
            if (*slot == kUnset) {
                *slot = add();
                m.border_vertices += x == 0 || y == 0 || x == w - 1 || y == h - 1;
            }
            remap[k] = *slot;
        }
        // Counter-clockwise in (column, row) turns clockwise once rows run down: swap two corners.
        for (size_t k = 0; k < b.mesh.indices.size(); k += 3) {
            m.indices.push_back(remap[b.mesh.indices[k]]);
            m.indices.push_back(remap[b.mesh.indices[k + 2]]);
            m.indices.push_back(remap[b.mesh.indices[k + 1]]);
        }
        m.budget_reached |= b.mesh.budget_reached;
    }
    m.mesh_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    return m;
}

} // namespace patchwork
