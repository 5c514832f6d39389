// The 3D Tiles 1.1 rules for a tileset whose root is an implicit quadtree: tileset.json, the
// binary subtree format and its availability bitstreams, and the implicit bounding volumes.
//
// Sections
//   1. Quadtree indexing         Morton order, bit indices, tile boxes (Implicit Tiling, App. A)
//   2. tileset.json              checkTilesetJson (core spec + schema) and checkPatchworkLayout
//   3. Binary subtree            parseSubtree: header, padding, buffers, bufferViews, availability
//   4. Availability invariants   checkSubtreeInvariants
//   5. Walking the tree          ImplicitTree: fetches only the subtrees a question needs
//
// "spec" below is the 3D Tiles 1.1 specification (CesiumGS/3d-tiles, specification/), cited
// by section: core = README.adoc, IT = ImplicitTiling/README.adoc, IT-A = its Appendix A
// (AVAILABILITY.adoc), schema = schema/*.schema.json, Metadata = Metadata/README.adoc.
// "layout" is Patchwork's own contract, /tmp/spec/tiles3d_layout.md (docs of `patchwork serve`).

import { must, isInteger, isFiniteNumber, isObject } from './rules.mjs';

// ---------------------------------------------------------------------------------------------
// 1. Quadtree indexing
// ---------------------------------------------------------------------------------------------

export const CHILDREN_PER_TILE = 4; // QUADTREE; this checker walks quadtrees only (layout)

/// Nodes in a subtree of `levels` levels: (N^levels - 1) / (N - 1)   (IT-A, bitstream lengths).
export const nodesInSubtree = (levels) => (CHILDREN_PER_TILE ** levels - 1) / (CHILDREN_PER_TILE - 1);
/// Child subtrees one level below the subtree's deepest level: N^levels   (IT-A).
export const childSubtreesOf = (levels) => CHILDREN_PER_TILE ** levels;
/// Nodes above local level `level`: (N^level - 1) / (N - 1)   (IT-A, availability offsets).
export const levelOffset = (level) => (CHILDREN_PER_TILE ** level - 1) / (CHILDREN_PER_TILE - 1);

/// Quadtree Morton index: the bits of x and y interleaved, x in the even bits
/// (IT-A: interleaveBits(0b11, 0b00) = 0b0101). Arithmetic instead of shifts so that indices
/// up to 2^52 (26 levels) stay exact.
export function morton(x, y) {
  let index = 0;
  let bit = 1;
  for (let i = 0; x > 0 || y > 0; i++) {
    index += (x % 2) * bit + (y % 2) * bit * 2;
    x = Math.floor(x / 2);
    y = Math.floor(y / 2);
    bit *= 4;
  }
  return index;
}

/// The inverse of morton(): [x, y].
export function demorton(index) {
  let x = 0, y = 0, bit = 1;
  while (index > 0) {
    x += (index % 2) * bit;
    y += (Math.floor(index / 2) % 2) * bit;
    index = Math.floor(index / 4);
    bit *= 2;
  }
  return [x, y];
}

/// Bit `i` of a bitstream: LSB-first within each byte (Metadata, Booleans).
export const bitAt = (bytes, i) => (bytes[Math.floor(i / 8)] >> (i % 8)) & 1;

/// The root box split into `xyz` components: center c and half axes u, v, w.
export function boxAxes(box) {
  return {
    c: [box[0], box[1], box[2]],
    u: [box[3], box[4], box[5]],
    v: [box[6], box[7], box[8]],
    w: [box[9], box[10], box[11]],
  };
}

const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
export const length3 = (a) => Math.sqrt(dot(a, a));

/// The box of implicit tile (d, x, y), computed directly from the root box and not by repeated
/// halving, as IT "Subdivision rules" (implementation note) asks: a quadtree halves the box
/// along its x and y axes and keeps z.
export function implicitTileBox(rootBox, d, x, y) {
  const { c, u, v, w } = boxAxes(rootBox);
  const n = 2 ** d;
  const fx = (2 * x + 1) / n - 1; // tile centre in the root's normalised [-1, 1] coordinates
  const fy = (2 * y + 1) / n - 1;
  const center = [0, 1, 2].map((k) => c[k] + u[k] * fx + v[k] * fy);
  return [...center, ...u.map((e) => e / n), ...v.map((e) => e / n), ...w];
}

/// Maps tileset-frame points into the root box's normalised coordinates, where the root box is
/// [-1, 1]^3 whatever its orientation. Solves [u v w] s = p - c with the cofactor inverse.
export function rootBoxFrame(rootBox) {
  const { c, u, v, w } = boxAxes(rootBox);
  const det = dot(u, cross(v, w));
  const rows = [cross(v, w), cross(w, u), cross(u, v)].map((r) => r.map((e) => e / det));
  return {
    toNormalised: (p) => {
      const q = [p[0] - c[0], p[1] - c[1], p[2] - c[2]];
      return rows.map((r) => dot(r, q));
    },
    axisLengths: [length3(u), length3(v), length3(w)],
  };
}

// ---------------------------------------------------------------------------------------------
// 2. tileset.json
// ---------------------------------------------------------------------------------------------

const TEMPLATE_EXPRESSION = /\{([^{}]*)\}/g;

/// Template URI rules (IT "Template URIs"; schema templateUri): it must contain {level}, {x}
/// and {y}; the only expressions allowed are {level}, {x}, {y}, and {z} for octrees only.
function checkTemplateUri(uri, scheme, url, what) {
  must(typeof uri === 'string' && uri.length > 0, url, `${what} is a string (schema)`, `got ${JSON.stringify(uri)}`);
  const found = [...uri.matchAll(TEMPLATE_EXPRESSION)].map((m) => m[1]);
  for (const name of ['level', 'x', 'y']) {
    must(found.includes(name), url, `IT Template URIs: ${what} must include {${name}}`, `uri ${uri}`);
  }
  if (scheme === 'OCTREE') must(found.includes('z'), url, `IT Template URIs: an OCTREE ${what} must include {z}`, `uri ${uri}`);
  for (const name of found) {
    const allowed = ['level', 'x', 'y'].includes(name) || (name === 'z' && scheme === 'OCTREE');
    must(allowed, url, `schema templateUri: only {level}, {x}, {y} (and {z} for OCTREE) are allowed in ${what}`, `found {${name}} in ${uri}`);
  }
  const stray = uri.replace(TEMPLATE_EXPRESSION, '');
  must(!/[{}]/.test(stray), url, `schema templateUri: ${what} braces only around expressions`, `uri ${uri}`);
}

/// Fills a template URI for tile (level, x, y).
export const expandTemplate = (uri, level, x, y) =>
  uri.replaceAll('{level}', String(level)).replaceAll('{x}', String(x)).replaceAll('{y}', String(y));

/// Checks a bounding volume box: 12 finite numbers (schema boundingVolume: minItems = maxItems
/// = 12) whose half axes span a volume. The spec calls indices 3..11 half-length vectors of an
/// oriented box (core "Box"); a zero or coplanar axis leaves no box to subdivide.
export function checkBox(box, url, where) {
  must(Array.isArray(box) && box.length === 12, url, `schema boundingVolume: ${where}.box has 12 numbers`, `got ${JSON.stringify(box)}`);
  must(box.every(isFiniteNumber), url, `schema boundingVolume: ${where}.box numbers are finite`, `got ${JSON.stringify(box)}`);
  const { u, v, w } = boxAxes(box);
  const lengths = [u, v, w].map(length3);
  must(lengths.every((l) => l > 0), url, `core Box: ${where}.box half axes have non-zero length`, `half-axis lengths ${lengths}`);
  const det = dot(u, cross(v, w));
  must(Math.abs(det) > 1e-9 * lengths[0] * lengths[1] * lengths[2], url,
    `core Box: ${where}.box half axes are linearly independent (non-degenerate box)`, `det [u v w] = ${det}`);
}

/// The 3D Tiles 1.1 rules for tileset.json with an implicit root. Returns the parsed tileset.
export function checkTilesetJson(bytes, url) {
  // core "JSON encoding": UTF-8 without BOM.
  must(!(bytes[0] === 0xef && bytes[1] === 0xbb && bytes[2] === 0xbf), url, 'core JSON encoding: UTF-8 without BOM', 'starts with EF BB BF');
  let tileset;
  try {
    tileset = JSON.parse(new TextDecoder('utf-8', { fatal: true }).decode(bytes));
  } catch (e) {
    must(false, url, 'core JSON encoding: tileset.json is UTF-8 JSON', String(e.message));
  }
  must(isObject(tileset), url, 'schema tileset: a JSON object', typeof tileset);
  // schema tileset: required asset, geometricError, root.
  for (const key of ['asset', 'geometricError', 'root']) must(key in tileset, url, `schema tileset: "${key}" is required`, 'missing');
  // schema asset: version is required. Implicit tiling is core only from 1.1 on (in 1.0 it was
  // the 3DTILES_implicit_tiling extension), so anything else is wrong for this tileset.
  must(isObject(tileset.asset) && tileset.asset.version === '1.1', url, 'core Tileset JSON: asset.version is "1.1"', `got ${JSON.stringify(tileset.asset?.version)}`);
  // schema tileset: geometricError is a number, minimum 0.
  must(isFiniteNumber(tileset.geometricError) && tileset.geometricError >= 0, url, 'schema tileset: geometricError is a number >= 0', `got ${tileset.geometricError}`);
  // core "Extensions": extensionsRequired is a subset of extensionsUsed.
  const used = tileset.extensionsUsed ?? [];
  for (const e of tileset.extensionsRequired ?? []) must(used.includes(e), url, 'core Extensions: extensionsRequired is a subset of extensionsUsed', `${e} not in extensionsUsed`);

  const root = tileset.root;
  must(isObject(root), url, 'schema tileset: root is a tile object', typeof root);
  // schema tile: boundingVolume and geometricError are required.
  must(isObject(root.boundingVolume), url, 'schema tile: root.boundingVolume is required', 'missing');
  must(isFiniteNumber(root.geometricError) && root.geometricError >= 0, url, 'schema tile: root.geometricError is a number >= 0', `got ${root.geometricError}`);
  // core Tileset JSON: the tileset's geometricError decides when the root renders and
  // root.geometricError when its children do; the HLOD tree only makes sense when the former
  // is not below the latter (core "Geometric error": the root has the largest error).
  must(tileset.geometricError >= root.geometricError, url, 'core Geometric error (HLOD): tileset.geometricError >= root.geometricError',
    `tileset ${tileset.geometricError} < root ${root.geometricError}`);
  // core Refinement: refine is required on the root tile, "ADD" or "REPLACE".
  must(root.refine === 'REPLACE' || root.refine === 'ADD', url, 'core Refinement: root.refine is "REPLACE" or "ADD" (required on the root)', `got ${JSON.stringify(root.refine)}`);
  // schema tile: transform, when present, is 16 numbers.
  if ('transform' in root) {
    must(Array.isArray(root.transform) && root.transform.length === 16 && root.transform.every(isFiniteNumber), url,
      'schema tile: root.transform is 16 finite numbers', JSON.stringify(root.transform));
  }
  // schema tile: content and contents are never both given.
  must(!('content' in root && 'contents' in root), url, 'schema tile: content and contents are exclusive', 'both present');

  const it = root.implicitTiling;
  must(isObject(it), url, 'layout: the root tile is the implicit root (root.implicitTiling)', 'no implicitTiling on root');
  // IT "Implicit Root Tile": children and metadata omitted, content without boundingVolume,
  // content.uri not an external tileset.
  must(!('children' in root), url, 'IT Implicit Root Tile: the tile must omit children', 'children present');
  must(!('metadata' in root), url, 'IT Implicit Root Tile: the tile must omit metadata', 'metadata present');
  const contents = root.contents ?? (root.content ? [root.content] : []);
  for (const content of contents) {
    must(isObject(content) && typeof content.uri === 'string', url, 'schema content: uri is required', JSON.stringify(content));
    must(!('boundingVolume' in content), url, 'IT Implicit Root Tile: content must omit boundingVolume', 'content.boundingVolume present');
    must(!/\.json$/i.test(content.uri), url, 'IT Implicit Root Tile: content.uri must not point to an external tileset', content.uri);
  }
  // IT Subdivision scheme: sphere volumes cannot be divided; this checker (and the layout)
  // uses a box.
  must(!('sphere' in root.boundingVolume), url, 'IT Subdivision scheme: sphere bounding volumes are disallowed', 'sphere');
  must('box' in root.boundingVolume, url, 'layout: the implicit root bounding volume is a box', Object.keys(root.boundingVolume).join(','));
  checkBox(root.boundingVolume.box, url, 'root.boundingVolume');

  // schema implicitTiling: required subdivisionScheme, subtreeLevels, availableLevels, subtrees.
  for (const key of ['subdivisionScheme', 'subtreeLevels', 'availableLevels', 'subtrees']) {
    must(key in it, url, `schema implicitTiling: "${key}" is required`, 'missing');
  }
  // IT Implicit Root Tile: subdivisionScheme is either QUADTREE or OCTREE.
  must(it.subdivisionScheme === 'QUADTREE' || it.subdivisionScheme === 'OCTREE', url,
    'IT: subdivisionScheme is QUADTREE or OCTREE', `got ${JSON.stringify(it.subdivisionScheme)}`);
  // schema implicitTiling: subtreeLevels and availableLevels are integers >= 1.
  must(isInteger(it.subtreeLevels) && it.subtreeLevels >= 1, url, 'schema implicitTiling: subtreeLevels is an integer >= 1', `got ${it.subtreeLevels}`);
  must(isInteger(it.availableLevels) && it.availableLevels >= 1, url, 'schema implicitTiling: availableLevels is an integer >= 1', `got ${it.availableLevels}`);
  must(isObject(it.subtrees), url, 'schema subtrees: implicitTiling.subtrees is an object with uri', JSON.stringify(it.subtrees));
  checkTemplateUri(it.subtrees.uri, it.subdivisionScheme, url, 'implicitTiling.subtrees.uri');
  for (const content of contents) checkTemplateUri(content.uri, it.subdivisionScheme, url, 'content.uri');
  return tileset;
}

/// Patchwork's own contract on top of the spec (layout): quadtree, REPLACE, the URL templates,
/// the square root box centred on the origin, and the asset.extras.patchwork block.
export function checkPatchworkLayout(tileset, url) {
  const root = tileset.root;
  const it = root.implicitTiling;
  const pw = tileset.asset.extras?.patchwork;
  must(isObject(pw), url, 'layout: asset.extras.patchwork is an object', 'missing');
  must(typeof pw.world_hash === 'string' && /^[0-9a-f]{16}$/i.test(pw.world_hash), url, 'layout: world_hash is 16 hex digits', JSON.stringify(pw.world_hash));
  must(isInteger(pw.generator_version), url, 'layout: generator_version is an integer', JSON.stringify(pw.generator_version));
  const K = pw.root_level;
  must(isInteger(K) && K >= 1 && K <= 13, url, 'layout: root_level K is an integer in 1..13', JSON.stringify(K));
  const S = pw.tile_size_m;
  must(isFiniteNumber(S) && S > 0, url, 'layout: tile_size_m > 0', JSON.stringify(S));
  for (const key of ['sea_level_m', 'height_min_m', 'height_max_m', 'view_distance_m']) {
    must(isFiniteNumber(pw[key]), url, `layout: ${key} is a finite number`, JSON.stringify(pw[key]));
  }
  must(pw.height_min_m <= pw.height_max_m, url, 'layout: height_min_m <= height_max_m', `${pw.height_min_m} > ${pw.height_max_m}`);
  must(pw.view_distance_m > 0, url, 'layout: view_distance_m > 0', String(pw.view_distance_m));
  const isVec3 = (a) => Array.isArray(a) && a.length === 3 && a.every(isFiniteNumber);
  must(isVec3(pw.sun_direction) && Math.abs(length3(pw.sun_direction) - 1) < 1e-3, url, 'layout: sun_direction is a unit 3-vector',
    JSON.stringify(pw.sun_direction));
  must(isObject(pw.camera) && isVec3(pw.camera.position) && isVec3(pw.camera.look_at), url, 'layout: camera.position and camera.look_at are 3-vectors',
    JSON.stringify(pw.camera));

  must(it.subdivisionScheme === 'QUADTREE', url, 'layout: subdivisionScheme QUADTREE', it.subdivisionScheme);
  must(root.refine === 'REPLACE', url, 'layout: refine REPLACE', root.refine);
  must(!('transform' in root), url, 'layout: no root transform', JSON.stringify(root.transform));
  must(root.content?.uri === 'tiles/{level}/{x}/{y}.glb', url, 'layout: content.uri is tiles/{level}/{x}/{y}.glb', JSON.stringify(root.content));
  must(it.subtrees.uri === 'subtrees/{level}/{x}/{y}.subtree', url, 'layout: subtrees.uri is subtrees/{level}/{x}/{y}.subtree', it.subtrees.uri);
  // Depth 0 is the world-less root and depth d is world level K - d, so depths 0..K exist.
  must(it.availableLevels === K + 1, url, 'layout: availableLevels = root_level + 1', `availableLevels ${it.availableLevels}, root_level ${K}`);
  const R = 2 ** (K - 1) * S;
  const b = root.boundingVolume.box;
  const expected = [0, 0, b[2], R, 0, 0, 0, R, 0, 0, 0, b[11]];
  must(b.every((e, i) => Math.abs(e - expected[i]) <= 1e-9 * R), url, 'layout: box is [0,0,cz, R,0,0, 0,R,0, 0,0,hz] with R = 2^(K-1)*S',
    `got ${JSON.stringify(b)}, R = ${R}`);
  // The box's z range is the world's height range (tileset z = world y, layout frames).
  const zLow = b[2] - Math.abs(b[11]);
  const zHigh = b[2] + Math.abs(b[11]);
  must(zLow <= pw.height_min_m + 1e-6 && zHigh >= pw.height_max_m - 1e-6, url,
    'layout: the box z range [cz-hz, cz+hz] contains [height_min_m, height_max_m]',
    `box z [${zLow}, ${zHigh}], heights [${pw.height_min_m}, ${pw.height_max_m}]`);
  return { K, S, R };
}

/// World tile (level L, x_w, z_w) of implicit tile (d, x, y), d >= 1 (layout).
export function implicitToWorld(K, d, x, y) {
  const half = 2 ** (d - 1);
  return { L: K - d, xw: x - half, zw: half - 1 - y };
}

/// Implicit tile (d, x, y) of world tile (L, x_w, z_w) (layout).
export function worldToImplicit(K, L, xw, zw) {
  const d = K - L;
  const half = 2 ** (d - 1);
  return { d, x: xw + half, y: half - 1 - zw };
}

// ---------------------------------------------------------------------------------------------
// 3. Binary subtree
// ---------------------------------------------------------------------------------------------

export const SUBTREE_MAGIC = 0x74627573; // "subt" read as a little-endian uint32 (IT binary format)
const roundUp8 = (n) => Math.ceil(n / 8) * 8;

/// An availability object, normalised: `constant` 0/1, or `bits` with its popcount.
function parseAvailability(json, name, elements, bufferViews, viewBytes, url) {
  must(isObject(json), url, `schema subtree: ${name} is an availability object`, JSON.stringify(json));
  // schema availability: oneOf required bitstream / required constant.
  const hasBits = 'bitstream' in json;
  const hasConst = 'constant' in json;
  must(hasBits !== hasConst, url, `schema availability: ${name} has exactly one of bitstream, constant`, JSON.stringify(json));
  let availability;
  if (hasConst) {
    // IT Availability: constant 1 = all available, 0 = all unavailable.
    must(json.constant === 0 || json.constant === 1, url, `IT Availability: ${name}.constant is 0 or 1`, JSON.stringify(json.constant));
    availability = { constant: json.constant, count: json.constant * elements };
  } else {
    must(isInteger(json.bitstream) && json.bitstream >= 0 && json.bitstream < bufferViews.length, url,
      `schema availability: ${name}.bitstream is a bufferView index`, `bitstream ${json.bitstream}, ${bufferViews.length} bufferViews`);
    const bits = viewBytes[json.bitstream];
    // Metadata Booleans: N booleans take ceil(N / 8) bytes; IT-A gives N per availability type.
    const want = Math.ceil(elements / 8);
    must(bits.length === want, url, `Metadata Booleans: ${name} bitstream is ceil(${elements}/8) = ${want} bytes`, `bufferView ${json.bitstream} is ${bits.length} bytes`);
    // Metadata Booleans: the unused bits of the last byte shall be 0.
    if (elements % 8 !== 0) {
      const spare = bits[want - 1] >> (elements % 8);
      must(spare === 0, url, `Metadata Booleans: ${name} unused bits of the last byte are 0`, `last byte 0x${bits[want - 1].toString(16)}`);
    }
    let count = 0;
    for (let i = 0; i < elements; i++) count += bitAt(bits, i);
    availability = { bits, count };
  }
  if ('availableCount' in json) {
    // schema availability: availableCount is how many 1 bits the bitstream has.
    must(isInteger(json.availableCount) && json.availableCount === availability.count, url,
      `schema availability: ${name}.availableCount equals the number of 1 bits`, `availableCount ${json.availableCount}, counted ${availability.count}`);
  }
  return availability;
}

/// Whether element `i` of a parsed availability is 1.
export const isAvailable = (a, i) => (a.bits ? bitAt(a.bits, i) === 1 : a.constant === 1);

/// Parses and checks one binary subtree file (IT "Subtree Binary Format", "Subtree JSON
/// Format"). `loadExternal(uri)` returns the bytes of an external buffer (relative to `url`).
/// Returns { json, tile, content: [...], child }.
export async function parseSubtree(bytes, url, { subtreeLevels, contentCount, loadExternal }) {
  // IT binary format: a 24-byte little-endian header: magic, version, jsonByteLength (uint64),
  // binaryByteLength (uint64).
  must(bytes.length >= 24, url, 'IT Subtree Binary Format: at least the 24-byte header', `${bytes.length} bytes`);
  const dv = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  const magic = dv.getUint32(0, true);
  must(magic === SUBTREE_MAGIC, url, 'IT Subtree Binary Format: magic 0x74627573 ("subt")', `got 0x${magic.toString(16)}`);
  const version = dv.getUint32(4, true);
  must(version === 1, url, 'IT Subtree Binary Format: version 1', `got ${version}`);
  const jsonLength = dv.getBigUint64(8, true);
  const binLength = dv.getBigUint64(16, true);
  must(BigInt(24) + jsonLength + binLength === BigInt(bytes.length), url,
    'IT Subtree Binary Format: 24 + jsonByteLength + binaryByteLength is the file size',
    `24 + ${jsonLength} + ${binLength} vs ${bytes.length} bytes`);
  const J = Number(jsonLength);
  const B = Number(binLength);
  // IT binary format: each chunk must be padded so that it ends on an 8-byte boundary; the
  // header is 24 bytes, so both lengths are multiples of 8.
  must(J % 8 === 0, url, 'IT Subtree Binary Format: the JSON chunk ends on an 8-byte boundary', `jsonByteLength ${J}`);
  must(B % 8 === 0, url, 'IT Subtree Binary Format: the binary chunk ends on an 8-byte boundary', `binaryByteLength ${B}`);
  const jsonBytes = bytes.subarray(24, 24 + J);
  const bin = bytes.subarray(24 + J);
  // IT binary format: the JSON chunk is padded with trailing spaces (0x20). Strip only spaces,
  // so that other padding (NULs, newlines) fails to parse and is reported.
  let end = jsonBytes.length;
  while (end > 0 && jsonBytes[end - 1] === 0x20) end--;
  must(!(jsonBytes[0] === 0xef && jsonBytes[1] === 0xbb && jsonBytes[2] === 0xbf), url, 'core JSON encoding: UTF-8 without BOM', 'subtree JSON starts with a BOM');
  let json;
  try {
    const text = new TextDecoder('utf-8', { fatal: true }).decode(jsonBytes.subarray(0, end));
    must(text.trimEnd() === text, url, 'IT Subtree Binary Format: the JSON chunk is padded with spaces (0x20) only', 'other whitespace before the padding');
    json = JSON.parse(text);
  } catch (e) {
    if (e.rule) throw e;
    must(false, url, 'IT Subtree Binary Format: JSON chunk is JSON padded with trailing spaces (0x20)', e.message);
  }
  must(isObject(json), url, 'schema subtree: the JSON chunk is an object', typeof json);

  // Buffers (IT "Buffers and Buffer Views"; schema buffer: byteLength integer >= 1). Only the
  // first buffer may omit uri, and then it is the binary chunk; data URIs are not allowed.
  const buffers = json.buffers ?? [];
  must(Array.isArray(buffers) && (!('buffers' in json) || buffers.length >= 1), url, 'schema subtree: buffers is a non-empty array', JSON.stringify(json.buffers));
  const bufferBytes = [];
  for (let i = 0; i < buffers.length; i++) {
    const b = buffers[i];
    must(isObject(b) && isInteger(b.byteLength) && b.byteLength >= 1, url, `schema buffer: buffers[${i}].byteLength is an integer >= 1`, JSON.stringify(b));
    if (!('uri' in b)) {
      must(i === 0, url, 'IT Buffers: only the first buffer may omit uri (the internal buffer)', `buffers[${i}] has no uri`);
      // IT binary format: binaryByteLength is the buffer's length including padding.
      must(B === roundUp8(b.byteLength), url, 'IT Subtree Binary Format: binaryByteLength is the internal buffer byteLength padded to 8',
        `binaryByteLength ${B}, buffers[0].byteLength ${b.byteLength}`);
      bufferBytes.push(bin.subarray(0, b.byteLength));
    } else {
      must(typeof b.uri === 'string' && !/^data:/i.test(b.uri), url, 'IT Buffers: data URIs are not allowed', String(b.uri).slice(0, 40));
      const external = await loadExternal(b.uri);
      must(external.length >= b.byteLength, url, `schema buffer: buffers[${i}] (${b.uri}) holds byteLength bytes`, `${external.length} < ${b.byteLength}`);
      bufferBytes.push(external.subarray(0, b.byteLength));
    }
  }
  if (!(buffers.length > 0 && !('uri' in buffers[0]))) {
    must(B === 0, url, 'IT Subtree Binary Format: binaryByteLength is 0 when there is no internal buffer', `binaryByteLength ${B}`);
  }
  // IT binary format: the binary chunk is padded with zeros.
  const used = buffers.length > 0 && !('uri' in buffers[0]) ? buffers[0].byteLength : 0;
  for (let i = used; i < B; i++) {
    must(bin[i] === 0, url, 'IT Subtree Binary Format: the binary chunk is padded with zeros (0x00)', `byte ${i} of the binary chunk is 0x${bin[i].toString(16)}`);
  }

  // Buffer views (schema bufferView: buffer, byteOffset >= 0, byteLength >= 1; IT: byteOffset
  // aligned to 8; the view lies inside its buffer).
  const views = json.bufferViews ?? [];
  must(Array.isArray(views) && (!('bufferViews' in json) || views.length >= 1), url, 'schema subtree: bufferViews is a non-empty array', JSON.stringify(json.bufferViews));
  const viewBytes = views.map((v, i) => {
    must(isObject(v) && isInteger(v.buffer) && v.buffer >= 0 && v.buffer < buffers.length, url, `schema bufferView: bufferViews[${i}].buffer is a buffer index`, JSON.stringify(v));
    must(isInteger(v.byteOffset) && v.byteOffset >= 0, url, `schema bufferView: bufferViews[${i}].byteOffset is an integer >= 0`, JSON.stringify(v));
    must(isInteger(v.byteLength) && v.byteLength >= 1, url, `schema bufferView: bufferViews[${i}].byteLength is an integer >= 1`, JSON.stringify(v));
    must(v.byteOffset % 8 === 0, url, `IT Buffers and Buffer Views: bufferViews[${i}].byteOffset is a multiple of 8`, `byteOffset ${v.byteOffset}`);
    must(v.byteOffset + v.byteLength <= buffers[v.buffer].byteLength, url, `IT Buffers and Buffer Views: bufferViews[${i}] lies inside buffers[${v.buffer}]`,
      `${v.byteOffset} + ${v.byteLength} > ${buffers[v.buffer].byteLength}`);
    return bufferBytes[v.buffer].subarray(v.byteOffset, v.byteOffset + v.byteLength);
  });

  // IT Availability: tileAvailability and childSubtreeAvailability must always be provided;
  // contentAvailability has one entry per content of the implicit root, and is omitted when
  // the root has no content.
  must('tileAvailability' in json, url, 'IT Availability: tileAvailability must be provided', 'missing');
  must('childSubtreeAvailability' in json, url, 'IT Availability: childSubtreeAvailability must be provided', 'missing');
  const nodes = nodesInSubtree(subtreeLevels);
  const tile = parseAvailability(json.tileAvailability, 'tileAvailability', nodes, views, viewBytes, url);
  // schema subtree: tileAvailability.constant 0 is disallowed (a subtree has an available tile).
  must(!(tile.constant === 0), url, 'schema subtree: tileAvailability.constant 0 is disallowed', 'constant 0');
  let content = [];
  if (contentCount === 0) {
    must(!('contentAvailability' in json), url, 'IT Availability: contentAvailability is omitted when the implicit root has no content', 'present');
  } else {
    must(Array.isArray(json.contentAvailability) && json.contentAvailability.length === contentCount, url,
      'IT Availability: contentAvailability has one element per content of the implicit root', `want ${contentCount}, got ${JSON.stringify(json.contentAvailability)}`);
    content = json.contentAvailability.map((a, i) => parseAvailability(a, `contentAvailability[${i}]`, nodes, views, viewBytes, url));
  }
  const child = parseAvailability(json.childSubtreeAvailability, 'childSubtreeAvailability', childSubtreesOf(subtreeLevels), views, viewBytes, url);
  return { json, tile, content, child };
}

// ---------------------------------------------------------------------------------------------
// 4. Availability invariants
// ---------------------------------------------------------------------------------------------

/// The spec's availability rules inside one subtree rooted at global (D, X, Y):
///  - IT Tile Availability: a subtree has at least one available tile, and a non-root tile is
///    available only if its parent is (so the subtree's root tile is always available);
///  - IT Content Availability: content available => its tile available;
///  - IT Child Subtree Availability: a child subtree's root is available, so its parent, a
///    tile of this subtree's deepest level, must be available too;
///  - implicitTiling.availableLevels ("how many levels there are in the tree with available
///    tiles"): no tile or child subtree at global level >= availableLevels.
export function checkSubtreeInvariants(st, D, subtreeLevels, availableLevels, url) {
  const N = CHILDREN_PER_TILE;
  must(st.tile.count >= 1, url, 'IT Tile Availability: a subtree must have at least one available tile', 'no available tile');
  must(isAvailable(st.tile, 0), url, 'IT Tile Availability: the subtree root is available (at least one tile, and parents of available tiles are available)',
    'root tile bit is 0');
  for (let level = 0; level < subtreeLevels; level++) {
    const first = levelOffset(level);
    const count = N ** level;
    for (let m = 0; m < count; m++) {
      const i = first + m;
      const tileOn = isAvailable(st.tile, i);
      if (tileOn && level > 0) {
        const parent = levelOffset(level - 1) + Math.floor(m / N);
        must(isAvailable(st.tile, parent), url, "IT Tile Availability: a non-root tile's parent is available",
          () => `local level ${level} morton ${m} (${demorton(m)}) available, parent bit ${parent} is 0`);
      }
      if (tileOn) {
        must(D + level < availableLevels, url, 'implicitTiling.availableLevels: no available tile at a level >= availableLevels',
          `tile at global level ${D + level} (local level ${level} of the subtree at level ${D}), availableLevels ${availableLevels} (levels 0..${availableLevels - 1})`);
      }
      st.content.forEach((c, k) => {
        if (isAvailable(c, i)) {
          must(tileOn, url, 'IT Content Availability: content available => its tile available',
            () => `contentAvailability[${k}] bit ${i} (local level ${level} morton ${m}) is 1, tile bit 0`);
        }
      });
    }
  }
  const deepest = levelOffset(subtreeLevels - 1);
  for (let j = 0; j < childSubtreesOf(subtreeLevels); j++) {
    if (!isAvailable(st.child, j)) continue;
    must(isAvailable(st.tile, deepest + Math.floor(j / N)), url,
      "IT Child Subtree Availability: a child subtree is available only below an available tile of the deepest level",
      () => `child subtree ${j} (${demorton(j)}) available, its parent tile bit ${deepest + Math.floor(j / N)} is 0`);
    must(D + subtreeLevels < availableLevels, url, 'implicitTiling.availableLevels: no child subtree rooted at a level >= availableLevels',
      `child subtree at global level ${D + subtreeLevels}, availableLevels ${availableLevels} (levels 0..${availableLevels - 1})`);
  }
}

// ---------------------------------------------------------------------------------------------
// 5. Walking the tree
// ---------------------------------------------------------------------------------------------

/// The implicit tree seen through the subtrees that questions about it need. Each subtree is
/// fetched once, parsed and checked (format and invariants) when first touched.
export class ImplicitTree {
  /// `fetchBytes(url)` resolves to { status, bytes }.
  constructor(tilesetUrl, tileset, fetchBytes, { maxSubtrees = 64 } = {}) {
    const root = tileset.root;
    this.baseUrl = tilesetUrl;
    this.subtreeLevels = root.implicitTiling.subtreeLevels;
    this.availableLevels = root.implicitTiling.availableLevels;
    this.subtreeTemplate = root.implicitTiling.subtrees.uri;
    this.contentTemplate = root.content?.uri ?? root.contents?.[0]?.uri;
    this.contentCount = root.contents?.length ?? (root.content ? 1 : 0);
    this.fetchBytes = fetchBytes;
    this.maxSubtrees = maxSubtrees;
    this.subtrees = new Map(); // "D/X/Y" -> Promise<parsed subtree | null>
  }

  subtreeUrl(D, X, Y) { return new URL(expandTemplate(this.subtreeTemplate, D, X, Y), this.baseUrl).href; }
  contentUrl(d, x, y) { return new URL(expandTemplate(this.contentTemplate, d, x, y), this.baseUrl).href; }
  get subtreesFetched() { return this.subtrees.size; }

  /// The subtree rooted at (D, X, Y), D a multiple of subtreeLevels, or null when its parent
  /// subtree marks it unavailable (then it must not be fetched: nothing says it exists).
  subtree(D, X, Y) {
    const key = `${D}/${X}/${Y}`;
    if (!this.subtrees.has(key)) this.subtrees.set(key, this.#loadSubtree(D, X, Y));
    return this.subtrees.get(key);
  }

  async #loadSubtree(D, X, Y) {
    const L = this.subtreeLevels;
    if (D > 0) {
      const parent = await this.subtree(D - L, Math.floor(X / 2 ** L), Math.floor(Y / 2 ** L));
      if (!parent) return null;
      const j = morton(X % 2 ** L, Y % 2 ** L);
      if (!isAvailable(parent.child, j)) return null;
    }
    if (this.subtrees.size > this.maxSubtrees) throw new Error(`more than --max-subtrees ${this.maxSubtrees} subtrees needed`);
    const url = this.subtreeUrl(D, X, Y);
    const res = await this.fetchBytes(url);
    // core URIs: all URIs shall be valid and resolvable; an available subtree is one.
    must(res.status === 200, url, 'core URIs: an available subtree resolves (HTTP 200)', `HTTP ${res.status}`);
    const st = await parseSubtree(res.bytes, url, {
      subtreeLevels: L,
      contentCount: this.contentCount,
      loadExternal: async (uri) => {
        const ext = new URL(uri, url).href;
        const r = await this.fetchBytes(ext);
        must(r.status === 200, ext, 'core URIs: an external subtree buffer resolves (HTTP 200)', `HTTP ${r.status}`);
        return r.bytes;
      },
    });
    checkSubtreeInvariants(st, D, L, this.availableLevels, url);
    st.url = url;
    st.root = { D, X, Y };
    return st;
  }

  /// { tile, content } availability of (d, x, y); unreachable tiles are unavailable.
  async availability(d, x, y) {
    if (d >= this.availableLevels || x < 0 || y < 0 || x >= 2 ** d || y >= 2 ** d) return { tile: false, content: false };
    const L = this.subtreeLevels;
    const D = Math.floor(d / L) * L;
    const l = d - D;
    const X = Math.floor(x / 2 ** l);
    const Y = Math.floor(y / 2 ** l);
    const st = await this.subtree(D, X, Y);
    if (!st) return { tile: false, content: false };
    const i = levelOffset(l) + morton(x - X * 2 ** l, y - Y * 2 ** l);
    return { tile: isAvailable(st.tile, i), content: st.content.length > 0 && isAvailable(st.content[0], i), subtree: st };
  }

  /// The available children of (d, x, y), in Morton order.
  async availableChildren(d, x, y) {
    const out = [];
    for (let c = 0; c < 4; c++) {
      const cx = 2 * x + (c & 1);
      const cy = 2 * y + (c >> 1);
      const a = await this.availability(d + 1, cx, cy);
      if (a.tile) out.push({ d: d + 1, x: cx, y: cy, content: a.content });
    }
    return out;
  }
}
