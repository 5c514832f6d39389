// The ground under the browser viewer's camera: the height of the terrain or the water surface
// (whichever is higher; trees and sheep are not ground) at a world point, read from the tiles'
// own meshes, so it is the ground as drawn and needs no server: it works the same on
// `patchwork serve` and on a static export.
//
// Where it comes from, finest first:
//   1. a tile 3d-tiles-renderer has loaded (kept by its load/dispose events, drawn or not);
//   2. a tile of the finest level fetched here for the purpose (an LRU of a few dozen), asked for
//      when the camera comes down towards a point no loaded tile of that level covers — the
//      tile under the camera need not be in view (looking up, say), nor loaded yet;
//   3. nothing yet (the first moment after opening): heightAt answers null and the caller holds
//      the camera where it is until the ground arrives. Outside the tileset's region there is
//      no ground at all (-Infinity).
// A tile of level L lies within its geometric error of the true surface (the tileset's rule:
// the root's error / 2^depth), so heightAt also says that margin: the ground is at most
// height + margin.
//
// Heights come from the tile's triangles projected on the ground plane (x, z), found through a
// grid of buckets built the first time a tile is asked about. Frames: glTF content is in world
// metres, y up (tileset.json's extras.frame), below its scene root, which carries
// 3d-tiles-renderer's tile and axis transforms; the meshes' own transforms (a quantized
// position's scale and offset, the node at the tile's corner) are applied here.

import * as THREE from 'three';

const GRID = 32;              // buckets per tile side
const FETCHED_TILES = 48;     // the LRU of tiles fetched for the ground
const FETCHES_AT_ONCE = 4;
const FETCH_WITHIN_M = 60;    // an eye this close above a coarse tile's bound wants the finest

/** Splits a content URI of the layout tiles/{content id}/{depth}/{x}/{y}.glb; null otherwise. */
export function implicitTileOf(uri) {
    const match = /(?:^|\/)tiles\/[^/]+\/(\d+)\/(\d+)\/(\d+)\.glb(?:$|[?#])/.exec(uri ?? '');
    return match ? { depth: Number(match[1]), x: Number(match[2]), y: Number(match[3]) } : null;
}

export class Ground {
    /**
     * @param {object} o
     * @param {(url: string, options?: object) => Promise<Response>} o.fetchData  fetch with the viewer's retries
     * @param {object} o.gltfLoader  a three.js GLTFLoader (with the meshopt decoder)
     * @param {(message: string) => void} o.onError
     */
    constructor({ fetchData, gltfLoader, onError }) {
        this.fetchData = fetchData;
        this.gltfLoader = gltfLoader;
        this.onError = onError;
        this.world = null;          // set by setWorld once tileset.json is read
        this.loaded = new Map();    // key -> entry, tiles 3d-tiles-renderer holds
        this.fetched = new Map();   // key -> entry, ours, in LRU order (oldest first)
        this.pending = new Set();   // keys being fetched
        this.missing = new Set();   // keys of tiles the tileset does not hold, or that failed to load
        this.queries = 0;
        this.fetches = 0;
    }

    /**
     * The tileset's layout: `extras` is asset.extras.patchwork, `root` tileset.json's root and
     * `tilesetUrl` where tileset.json was read (content URIs are relative to it).
     */
    setWorld(extras, root, tilesetUrl) {
        // Whatever was known belongs to the layout before: the caller adds the loaded tiles again.
        this.loaded.clear();
        this.fetched.clear();
        this.missing.clear();
        const K = Number(extras?.root_level);
        const S = Number(extras?.tile_size_m);
        const uri = root?.content?.uri;
        const rootError = Number(root?.geometricError);
        if (!Number.isInteger(K) || !(S > 0) || typeof uri !== 'string' || !Number.isFinite(rootError)) {
            this.world = null;  // not a Patchwork layout: no ground, the camera flies free
            return;
        }
        const region = extras.region;
        this.world = {
            rootLevel: K,
            tileSize: S,
            levelMin: Number.isInteger(extras.level_min) ? extras.level_min : 0,
            levelMax: Number.isInteger(extras.level_max) ? extras.level_max : K - 1,
            region: region && [region.x0, region.x1, region.z0, region.z1].every(Number.isInteger) ? region : null,
            // 3d-tiles-renderer resolves the template into a URL of its own, braces escaped.
            uriTemplate: uri.replace(/%7B(level|x|y)%7D/gi, '{$1}'),  // relative to tilesetUrl
            tilesetUrl,
            rootError,
            heightMax: Number(extras.height_max_m ?? 0),
        };
    }

    /** A tile 3d-tiles-renderer loaded (its load-model event). */
    addLoaded(tile, scene) {
        const t = implicitTileOf(tile.content?.uri);
        const key = t && this.keyOfImplicit(t);
        if (key) this.loaded.set(key.id, { key, scene, grid: null });
    }

    /** A tile 3d-tiles-renderer let go of (its dispose-model event). */
    removeLoaded(tile) {
        const t = implicitTileOf(tile.content?.uri);
        const key = t && this.keyOfImplicit(t);
        if (key) this.loaded.delete(key.id);
    }

    /** Whether the ground can lie above `y` anywhere: false high over the world's highest ground. */
    mayBeAbove(y) {
        return this.world !== null && y <= this.world.heightMax + this.world.rootError;
    }

    /**
     * The ground at world point (x, z) for an eye at height eyeY: { height, margin, level } in
     * metres (the ground lies at most margin above height) from the finest tile at hand;
     * height -Infinity where the tileset has no ground (outside its region, or its tile could
     * not be loaded); null while the ground there is not known yet. The finest tile is fetched
     * when none covers the point, or when a coarser one does and the eye is within
     * FETCH_WITHIN_M of its bound: flying high over coarse tiles fetches nothing.
     */
    heightAt(x, z, eyeY = -Infinity) {
        const w = this.world;
        if (!w) return { height: -Infinity, margin: 0, level: null };
        this.queries++;
        const finest = this.keyAt(w.levelMin, x, z);
        for (let level = w.levelMin; level <= w.levelMax; level++) {
            const key = level === w.levelMin ? finest : this.keyAt(level, x, z);
            const entry = this.loaded.get(key.id) ?? this.fetched.get(key.id);
            if (!entry) continue;
            if (level === w.levelMin && this.fetched.has(key.id)) {  // used: to the LRU's young end
                this.fetched.delete(key.id);
                this.fetched.set(key.id, entry);
            }
            const height = surfaceHeight(entry, x, z);
            if (height === null) continue;
            const margin = this.errorOf(level);
            if (level > w.levelMin && eyeY - (height + margin) < FETCH_WITHIN_M) this.request(finest);
            return { height, margin, level };
        }
        // The finest tile is here but has no ground at the point, or the tileset has none there.
        const none = { height: -Infinity, margin: 0, level: null };
        if (this.loaded.has(finest.id) || this.fetched.has(finest.id) || this.missing.has(finest.id)) return none;
        this.request(finest);
        return this.missing.has(finest.id) ? none : null;
    }

    figures() {
        return { loaded: this.loaded.size, fetched: this.fetched.size, pending: this.pending.size, queries: this.queries, fetches: this.fetches };
    }

    // ---- tiles and their keys

    errorOf(level) {
        return this.world.rootError / 2 ** (this.world.rootLevel - level);
    }

    keyAt(level, x, z) {
        const span = this.world.tileSize * 2 ** level;
        const kx = Math.floor(x / span);
        const kz = Math.floor(z / span);
        return { id: `${level}/${kx}/${kz}`, level, x: kx, z: kz, span };
    }

    // Implicit tile (d, x, y) is world tile (K - d, x - 2^(d-1), 2^(d-1) - 1 - y) (docs/serving.md).
    keyOfImplicit({ depth, x, y }) {
        if (!this.world || depth < 1) return null;
        const half = 2 ** (depth - 1);
        const level = this.world.rootLevel - depth;
        const kx = x - half;
        const kz = half - 1 - y;
        return { id: `${level}/${kx}/${kz}`, level, x: kx, z: kz, span: this.world.tileSize * 2 ** level };
    }

    // Whether the tileset holds key's tile: within its region (level-0 tiles) and levels.
    holds(key) {
        const w = this.world;
        if (key.level < w.levelMin || key.level > w.levelMax) return false;
        const depth = w.rootLevel - key.level;
        const half = 2 ** (depth - 1);
        if (key.x < -half || key.x >= half || key.z < -half || key.z >= half) return false;
        if (!w.region) return true;
        const n = 2 ** key.level;
        return key.x * n <= w.region.x1 && (key.x + 1) * n - 1 >= w.region.x0 && key.z * n <= w.region.z1 && (key.z + 1) * n - 1 >= w.region.z0;
    }

    urlOf(key) {
        const depth = this.world.rootLevel - key.level;
        const half = 2 ** (depth - 1);
        const uri = this.world.uriTemplate.replace('{level}', String(depth)).replace('{x}', String(key.x + half))
            .replace('{y}', String(half - 1 - key.z));
        const url = new URL(uri, this.world.tilesetUrl);
        url.pathname = url.pathname.replace(/\/{2,}/g, '/');
        return url.toString();
    }

    request(key) {
        if (this.pending.has(key.id) || this.missing.has(key.id) || this.loaded.has(key.id) || this.fetched.has(key.id)) return;
        if (this.pending.size >= FETCHES_AT_ONCE) return;
        if (this.missing.size > 4096) this.missing.clear();  // a long flight outside the region
        if (!this.holds(key)) {
            this.missing.add(key.id);
            return;
        }
        this.pending.add(key.id);
        this.fetches++;
        const world = this.world;
        this.load(key).then(scene => {
            if (this.world !== world) return;
            this.fetched.set(key.id, { key, scene, grid: null });
            while (this.fetched.size > FETCHED_TILES) this.fetched.delete(this.fetched.keys().next().value);
        }).catch(error => {
            this.missing.add(key.id);
            this.onError(`could not load the ground's tile ${key.id}: ${error?.message ?? error}`);
        }).finally(() => this.pending.delete(key.id));
    }

    async load(key) {
        const url = this.urlOf(key);
        const response = await this.fetchData(url);
        if (!response.ok) throw new Error(`HTTP ${response.status} for ${url}`);
        const gltf = await this.gltfLoader.parseAsync(await response.arrayBuffer(), url.replace(/[^/]*$/, ''));
        return gltf.scene;
    }
}

// ---- heights from a tile's triangles

// The ground meshes of a tile's scene (the terrain and water nodes; instanced trees and sheep
// left out) as world-space triangles bucketed on the tile's square.
function buildGrid(entry) {
    const { key, scene } = entry;
    const x0 = key.x * key.span;
    const z0 = key.z * key.span;
    const cell = key.span / GRID;
    const xs = [];
    const ys = [];
    const zs = [];
    const vertex = new THREE.Vector3();
    const local = new THREE.Matrix4();
    scene.traverse(object => {
        if (!object.isMesh || object.isInstancedMesh || (object.name !== 'terrain' && object.name !== 'water')) return;
        // The mesh's transform below the scene root (which holds 3d-tiles-renderer's own).
        local.identity();
        for (let o = object; o && o !== scene; o = o.parent) {
            if (o.matrixAutoUpdate) o.updateMatrix();
            local.premultiply(o.matrix);
        }
        const position = object.geometry.getAttribute('position');
        const index = object.geometry.index;
        const count = index ? index.count : position.count;
        for (let i = 0; i < count; i++) {
            vertex.fromBufferAttribute(position, index ? index.getX(i) : i).applyMatrix4(local);
            xs.push(vertex.x);
            ys.push(vertex.y);
            zs.push(vertex.z);
        }
    });
    // Buckets: each triangle in every cell its (x, z) bounds touch; skirts and other vertical
    // faces (no area on the ground plane) in none.
    const triangles = xs.length / 3;
    const cellsOf = [];
    const counts = new Uint32Array(GRID * GRID + 1);
    for (let t = 0; t < triangles; t++) {
        const a = 3 * t;
        const area = (xs[a + 1] - xs[a]) * (zs[a + 2] - zs[a]) - (xs[a + 2] - xs[a]) * (zs[a + 1] - zs[a]);
        if (Math.abs(area) < 1e-9 * key.span * key.span) {
            cellsOf.push(null);
            continue;
        }
        const cx0 = clampCell(Math.floor((Math.min(xs[a], xs[a + 1], xs[a + 2]) - x0) / cell));
        const cx1 = clampCell(Math.floor((Math.max(xs[a], xs[a + 1], xs[a + 2]) - x0) / cell));
        const cz0 = clampCell(Math.floor((Math.min(zs[a], zs[a + 1], zs[a + 2]) - z0) / cell));
        const cz1 = clampCell(Math.floor((Math.max(zs[a], zs[a + 1], zs[a + 2]) - z0) / cell));
        cellsOf.push([cx0, cx1, cz0, cz1]);
        for (let cz = cz0; cz <= cz1; cz++) for (let cx = cx0; cx <= cx1; cx++) counts[cz * GRID + cx + 1]++;
    }
    for (let c = 1; c <= GRID * GRID; c++) counts[c] += counts[c - 1];
    const fill = counts.slice(0, GRID * GRID);
    const items = new Uint32Array(counts[GRID * GRID]);
    cellsOf.forEach((cells, t) => {
        if (!cells) return;
        const [cx0, cx1, cz0, cz1] = cells;
        for (let cz = cz0; cz <= cz1; cz++) for (let cx = cx0; cx <= cx1; cx++) items[fill[cz * GRID + cx]++] = t;
    });
    return { x0, z0, cell, starts: counts, items, xs: Float64Array.from(xs), ys: Float64Array.from(ys), zs: Float64Array.from(zs) };
}

function clampCell(c) {
    return Math.max(0, Math.min(GRID - 1, c));
}

// The highest ground triangle over (x, z) in the tile, or null where none is (a hole, or a
// point outside the tile).
function surfaceHeight(entry, x, z) {
    entry.grid ??= buildGrid(entry);
    const g = entry.grid;
    const cx = Math.floor((x - g.x0) / g.cell);
    const cz = Math.floor((z - g.z0) / g.cell);
    if (cx < 0 || cx >= GRID || cz < 0 || cz >= GRID) return null;
    const c = cz * GRID + cx;
    let best = null;
    for (let i = g.starts[c]; i < g.starts[c + 1]; i++) {
        const a = 3 * g.items[i];
        // Barycentric coordinates on the ground plane, a small tolerance for points on an edge.
        const ax = g.xs[a], az = g.zs[a];
        const e1x = g.xs[a + 1] - ax, e1z = g.zs[a + 1] - az;
        const e2x = g.xs[a + 2] - ax, e2z = g.zs[a + 2] - az;
        const d = e1x * e2z - e2x * e1z;
        const px = x - ax, pz = z - az;
        const u = (px * e2z - e2x * pz) / d;
        const v = (e1x * pz - px * e1z) / d;
        const eps = 1e-7;
        if (u < -eps || v < -eps || u + v > 1 + eps) continue;
        const y = g.ys[a] + u * (g.ys[a + 1] - g.ys[a]) + v * (g.ys[a + 2] - g.ys[a]);
        if (best === null || y > best) best = y;
    }
    return best;
}
