// The 3D Tiles 1.1 rules for a tileset whose root is an implicit quadtree: tileset.json, the
// binary subtree format and its availability bitstreams, and the implicit bounding volumes.
//
// Sections
//   1. Quadtree indexing         Morton order, bit indices, tile boxes (Implicit Tiling, App. A)
//   2. tileset.json              checkTilesetJson (core spec + schema) and checkPatchworkLayout
//   3. Binary subtree            parseSubtree: header, padding, buffers, bufferViews, availability
//   3b. Metadata                 checkMetadataSchema, the property tables, TILE_BOUNDING_BOX rows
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

/// Maps tileset-frame points into a box's normalised coordinates, where the box is [-1, 1]^3
/// whatever its orientation. Solves [u v w] s = p - c with the cofactor inverse.
export function boxFrame(box) {
  const { c, u, v, w } = boxAxes(box);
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
/// The root box's frame (boxFrame of the implicit root): implicit tile (d, x, y) covers
/// [2x/2^d - 1, 2(x+1)/2^d - 1] x [2y/2^d - 1, 2(y+1)/2^d - 1] x [-1, 1] in it.
export const rootBoxFrame = boxFrame;

/// The 8 corners c +- u +- v +- w of a box.
export function boxCorners(box) {
  const { c, u, v, w } = boxAxes(box);
  const out = [];
  for (let i = 0; i < 8; i++) {
    const su = i & 1 ? 1 : -1, sv = i & 2 ? 1 : -1, sw = i & 4 ? 1 : -1;
    out.push([0, 1, 2].map((k) => c[k] + su * u[k] + sv * v[k] + sw * w[k]));
  }
  return out;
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
  // schema tileset: schema and schemaUri are exclusive ("When this is defined, then schemaUri
  // shall be undefined").
  must(!('schema' in tileset && 'schemaUri' in tileset), url, 'schema tileset: schema and schemaUri are not both defined', 'both present');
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
  // layout: a root transform exactly when the tileset is georeferenced (asset.extras.patchwork
  // says where), the east-north-up frame of that point: orthonormal, at the ellipsoid's radius.
  must('georeference' in pw, url, 'layout: asset.extras.patchwork.georeference is present (null, or where the root sits)', 'missing');
  if (pw.georeference === null) {
    must(!('transform' in root), url, 'layout: no root transform without a georeference', JSON.stringify(root.transform));
  } else {
    const g = pw.georeference;
    must(isObject(g) && isFiniteNumber(g.latitude_deg) && isFiniteNumber(g.longitude_deg) && isFiniteNumber(g.height_m), url,
      'layout: georeference has latitude_deg, longitude_deg and height_m', JSON.stringify(g));
    const m = root.transform;
    must(Array.isArray(m) && m.length === 16 && m.every(isFiniteNumber), url, 'core: the root transform is 16 numbers', JSON.stringify(m));
    for (let a = 0; a < 3; a++) {
      for (let b = 0; b < 3; b++) {
        const dot = [0, 1, 2].reduce((s, k) => s + m[4 * a + k] * m[4 * b + k], 0);
        must(Math.abs(dot - (a === b ? 1 : 0)) < 1e-9, url, 'layout: the root transform turns the frame without scaling it (east-north-up)', `columns ${a}, ${b}: ${dot}`);
      }
    }
    const r = Math.hypot(m[12], m[13], m[14]);
    must(r > 6356752 - 12000 && r < 6378137 + 120000, url, 'layout: the root transform places the origin on the Earth (WGS84 radius)', `${r} m from the Earth's centre`);
  }
  // layout: URLs name their bytes: world hash, generator version, root level, then the
  // encoding (content) or what is available (subtrees).
  const id = `${pw.world_hash}-g${pw.generator_version}-r${K}`;
  const content = new RegExp(`^tiles/${id}-(meshopt|none)\\d+/\\{level\\}/\\{x\\}/\\{y\\}\\.glb$`);
  const subtrees = new RegExp(`^subtrees/${id}-(all|[0-9a-f]{16})/\\{level\\}/\\{x\\}/\\{y\\}\\.subtree$`);
  must(content.test(root.content?.uri ?? ''), url, `layout: content.uri is tiles/${id}-<encoding>/{level}/{x}/{y}.glb`, JSON.stringify(root.content));
  must(subtrees.test(it.subtrees.uri ?? ''), url, `layout: subtrees.uri is subtrees/${id}-<availability>/{level}/{x}/{y}.subtree`, it.subtrees.uri);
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
///
/// `schema` (the tileset's metadata schema, or null when it has none) turns on the checks of
/// `propertyTables`, `tileMetadata` and `contentMetadata` (section 3b) and the decoding of a
/// TILE_BOUNDING_BOX; leave it undefined to skip them (callers that only read availability).
/// The result then also has `metadata` (see parseSubtreeMetadata).
export async function parseSubtree(bytes, url, { subtreeLevels, contentCount, loadExternal, schema }) {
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
  const metadata = schema === undefined ? null : parseSubtreeMetadata(json, { schema, views, viewBytes, tile, content, nodes, contentCount }, url);
  return { json, tile, content, child, metadata };
}

// ---------------------------------------------------------------------------------------------
// 3b. Metadata: the tileset's schema and the subtrees' property tables
// ---------------------------------------------------------------------------------------------
//
// "Metadata" is specification/Metadata/README.adoc (3D Metadata Specification), "PropertyTable"
// its ReferenceImplementation/PropertyTable/README.adoc, "Semantics" Metadata/Semantics/README.adoc,
// "schema X" the JSON schema schema/Schema/*.schema.json and schema/PropertyTable/*.schema.json.

const IDENTIFIER = /^[a-zA-Z_][a-zA-Z0-9_]*$/;
/// Metadata "Component Type": bytes per component.
export const COMPONENT_SIZES = { INT8: 1, UINT8: 1, INT16: 2, UINT16: 2, INT32: 4, UINT32: 4, INT64: 8, UINT64: 8, FLOAT32: 4, FLOAT64: 8 };
/// Metadata "Type": components per element of the numeric types.
const TYPE_COMPONENTS = { SCALAR: 1, VEC2: 2, VEC3: 3, VEC4: 4, MAT2: 4, MAT3: 9, MAT4: 16 };
const ALL_TYPES = [...Object.keys(TYPE_COMPONENTS), 'STRING', 'BOOLEAN', 'ENUM'];
const FLOAT_TYPES = ['FLOAT32', 'FLOAT64'];
const INTEGER_TYPES = Object.keys(COMPONENT_SIZES).filter((t) => !FLOAT_TYPES.includes(t));
const OFFSET_TYPES = ['UINT8', 'UINT16', 'UINT32', 'UINT64'];

/// The datatypes each tile semantic may assume (Semantics, "Tile Semantics" table; a row
/// without "Array" is not an array).
export const TILE_SEMANTIC_TYPES = {
  TILE_BOUNDING_BOX: { type: 'SCALAR', componentTypes: FLOAT_TYPES, array: true, count: 12 },
  TILE_BOUNDING_REGION: { type: 'SCALAR', componentTypes: ['FLOAT64'], array: true, count: 6 },
  TILE_BOUNDING_SPHERE: { type: 'SCALAR', componentTypes: FLOAT_TYPES, array: true, count: 4 },
  TILE_BOUNDING_S2_CELL: { type: 'SCALAR', componentTypes: ['UINT64'], array: false },
  TILE_MINIMUM_HEIGHT: { type: 'SCALAR', componentTypes: FLOAT_TYPES, array: false },
  TILE_MAXIMUM_HEIGHT: { type: 'SCALAR', componentTypes: FLOAT_TYPES, array: false },
  TILE_HORIZON_OCCLUSION_POINT: { type: 'VEC3', componentTypes: FLOAT_TYPES, array: false },
  TILE_GEOMETRIC_ERROR: { type: 'SCALAR', componentTypes: FLOAT_TYPES, array: false },
  TILE_REFINE: { type: 'SCALAR', componentTypes: ['UINT8'], array: false },
  TILE_TRANSFORM: { type: 'MAT4', componentTypes: FLOAT_TYPES, array: false },
};

const describeType = (p) => `${p.type}${p.componentType ? ` ${p.componentType}` : ''}${p.array ? ` array${p.count !== undefined ? ` count ${p.count}` : ' (variable length)'}` : ''}`;

/// Checks a metadata schema (tileset.json `schema`, or the file `schemaUri` names) as far as the
/// subtrees' property tables need it: identifiers, the classes and their properties' types, and
/// that a property with a tile semantic has the datatype the semantic requires.
export function checkMetadataSchema(schema, url) {
  must(isObject(schema), url, 'schema tileset.schema: the metadata schema is an object', typeof schema);
  // schema schema: id is required and an identifier.
  must(typeof schema.id === 'string' && IDENTIFIER.test(schema.id), url, 'schema schema: schema.id is required and matches ^[a-zA-Z_][a-zA-Z0-9_]*$', JSON.stringify(schema.id));
  const enums = schema.enums ?? {};
  if ('enums' in schema) must(isObject(enums) && Object.keys(enums).length >= 1, url, 'schema schema: enums is a non-empty object', JSON.stringify(schema.enums));
  for (const [id, e] of Object.entries(enums)) {
    must(IDENTIFIER.test(id), url, 'schema schema: enum IDs match ^[a-zA-Z_][a-zA-Z0-9_]*$', JSON.stringify(id));
    // schema enum: values required, at least one; valueType an integer type (default UINT16).
    must(isObject(e) && Array.isArray(e.values) && e.values.length >= 1, url, `schema enum: schema.enums.${id}.values is a non-empty array`, JSON.stringify(e));
    must(e.valueType === undefined || INTEGER_TYPES.includes(e.valueType), url, `schema enum: schema.enums.${id}.valueType is an integer component type`, JSON.stringify(e.valueType));
  }
  const classes = schema.classes ?? {};
  if ('classes' in schema) must(isObject(classes) && Object.keys(classes).length >= 1, url, 'schema schema: classes is a non-empty object', JSON.stringify(schema.classes));
  for (const [classId, cls] of Object.entries(classes)) {
    must(IDENTIFIER.test(classId), url, 'schema schema: class IDs match ^[a-zA-Z_][a-zA-Z0-9_]*$', JSON.stringify(classId));
    must(isObject(cls), url, `schema class: schema.classes.${classId} is an object`, JSON.stringify(cls));
    const props = cls.properties ?? {};
    if ('properties' in cls) must(isObject(props) && Object.keys(props).length >= 1, url, `schema class: schema.classes.${classId}.properties is a non-empty object`, JSON.stringify(cls.properties));
    const semantics = new Map();
    for (const [id, p] of Object.entries(props)) {
      const where = `schema.classes.${classId}.properties.${id}`;
      must(IDENTIFIER.test(id), url, 'schema class: property IDs match ^[a-zA-Z_][a-zA-Z0-9_]*$', JSON.stringify(id));
      must(isObject(p), url, `schema class.property: ${where} is an object`, JSON.stringify(p));
      // schema class.property: type is required; Metadata "Property": one of the listed types.
      must(ALL_TYPES.includes(p.type), url, `Metadata Type: ${where}.type is one of ${ALL_TYPES.join(', ')}`, JSON.stringify(p.type));
      const numeric = p.type in TYPE_COMPONENTS;
      // schema class.property: componentType is required for SCALAR, VECN and MATN, and
      // disallowed for the other types; enumType is required for ENUM and disallowed otherwise.
      if (numeric) {
        must(p.componentType in COMPONENT_SIZES, url, `schema class.property: ${where}.componentType is required for ${p.type} and one of ${Object.keys(COMPONENT_SIZES).join(', ')}`, JSON.stringify(p.componentType));
      } else {
        must(!('componentType' in p), url, `schema class.property: ${where}.componentType is disallowed for ${p.type}`, JSON.stringify(p.componentType));
      }
      if (p.type === 'ENUM') {
        must(typeof p.enumType === 'string' && Object.hasOwn(enums, p.enumType), url, `schema class.property: ${where}.enumType is required for ENUM and names an enum in schema.enums`, JSON.stringify(p.enumType));
      } else {
        must(!('enumType' in p), url, `schema class.property: ${where}.enumType is disallowed when type is not ENUM`, JSON.stringify(p.enumType));
      }
      must(p.array === undefined || typeof p.array === 'boolean', url, `schema class.property: ${where}.array is a boolean`, JSON.stringify(p.array));
      if ('count' in p) {
        // schema class.property: count may only be defined when array is true; Metadata
        // "Arrays": a fixed-length array's count is >= 2.
        must(p.array === true, url, `schema class.property: ${where}.count may only be defined when array is true`, `array ${JSON.stringify(p.array)}`);
        must(isInteger(p.count) && p.count >= 2, url, `Metadata Arrays: ${where}.count of a fixed-length array is an integer >= 2`, JSON.stringify(p.count));
      }
      if (p.normalized !== undefined) {
        // schema class.property: normalized only applies to integer component types.
        must(typeof p.normalized === 'boolean' && (!p.normalized || (numeric && INTEGER_TYPES.includes(p.componentType))), url,
          `schema class.property: ${where}.normalized is only true for integer component types`, `normalized ${JSON.stringify(p.normalized)}, ${describeType(p)}`);
      }
      // schema class.property: noData and default shall not be defined if required is true.
      if (p.required === true) must(!('noData' in p) && !('default' in p), url, `schema class.property: ${where} is required, so it defines neither noData nor default`, JSON.stringify(p));
      if ('semantic' in p) {
        must(typeof p.semantic === 'string' && p.semantic.length >= 1, url, `schema class.property: ${where}.semantic is a non-empty string`, JSON.stringify(p.semantic));
        // schema class.property: "The semantic cannot be used by other properties in the class."
        must(!semantics.has(p.semantic), url, `schema class.property: semantic ${p.semantic} is used by one property of class ${classId} only`, `${semantics.get(p.semantic)} and ${id}`);
        semantics.set(p.semantic, id);
        const want = TILE_SEMANTIC_TYPES[p.semantic];
        if (want) {
          const ok = p.type === want.type && want.componentTypes.includes(p.componentType) && (p.array === true) === want.array &&
            (want.count === undefined || p.count === want.count) && !p.normalized;
          must(ok, url, `Semantics (Tile Semantics): ${p.semantic} is ${want.type} ${want.componentTypes.join(' or ')}${want.array ? `, array, count ${want.count}` : ', not an array'}`,
            `${where} is ${describeType(p)}${p.normalized ? ' normalized' : ''}`);
        }
      }
    }
  }
  return schema;
}

/// The byte size of one component of a property's values (Metadata "Component Type"; an ENUM is
/// stored as its enum's valueType, default UINT16; a BOOLEAN is a bit: 0 here).
function valueComponentSize(schema, cp) {
  if (cp.type === 'ENUM') return COMPONENT_SIZES[schema.enums[cp.enumType].valueType ?? 'UINT16'];
  if (cp.type in TYPE_COMPONENTS) return COMPONENT_SIZES[cp.componentType];
  return cp.type === 'STRING' ? 1 : 0;
}

/// One property table of a subtree (schema propertyTable, PropertyTable): its class in the
/// schema and its count. checkPropertyTableProperties does the rest.
function checkPropertyTableHeader(t, i, schema, url) {
  const where = `propertyTables[${i}]`;
  must(isObject(t), url, `schema propertyTable: ${where} is an object`, JSON.stringify(t));
  // schema propertyTable: class is required and "shall be a class ID declared in the classes
  // dictionary" of the tileset's schema (core Metadata: subtrees refer to the root tileset schema).
  must(schema !== null, url, `schema propertyTable: ${where}.class is a class of the tileset schema`, 'tileset.json has neither schema nor schemaUri');
  must(typeof t.class === 'string' && isObject(schema.classes) && Object.hasOwn(schema.classes, t.class), url,
    `schema propertyTable: ${where}.class is a class ID declared in the schema's classes`, `class ${JSON.stringify(t.class)}, classes ${JSON.stringify(Object.keys(schema.classes ?? {}))}`);
  // schema propertyTable: count is required, an integer >= 1.
  must(isInteger(t.count) && t.count >= 1, url, `schema propertyTable: ${where}.count is an integer >= 1`, JSON.stringify(t.count));
  return t;
}

/// The properties of property table `i` (PropertyTable, Metadata "Binary Table Format"): each
/// one a property of the class, its buffer views, their alignment and sizes.
function checkPropertyTableProperties(t, i, schema, views, url) {
  const where = `propertyTables[${i}]`;
  const classProps = schema.classes[t.class].properties ?? {};
  const props = t.properties ?? {};
  if ('properties' in t) must(isObject(props) && Object.keys(props).length >= 1, url, `schema propertyTable: ${where}.properties is a non-empty object`, JSON.stringify(t.properties));
  // PropertyTable: "class properties that are marked required: true in the schema shall not be omitted".
  for (const [id, cp] of Object.entries(classProps)) {
    if (cp.required === true) must(Object.hasOwn(props, id), url, `PropertyTable: ${where} includes the required property ${id} of class ${t.class}`, 'omitted');
  }
  for (const [id, tp] of Object.entries(props)) {
    const at = `${where}.properties.${id}`;
    // schema propertyTable: each key is a property ID of the class.
    must(Object.hasOwn(classProps, id), url, `schema propertyTable: each key of ${where}.properties is a property of class ${t.class}`, `${id} is not`);
    must(isObject(tp), url, `schema propertyTable.property: ${at} is an object`, JSON.stringify(tp));
    const cp = classProps[id];
    const variable = cp.array === true && cp.count === undefined;
    const viewIndex = (key, required, why) => {
      if (!(key in tp)) {
        must(!required, url, `PropertyTable: ${at}.${key} is required ${why}`, 'missing');
        return null;
      }
      must(isInteger(tp[key]) && tp[key] >= 0 && tp[key] < views.length, url, `schema propertyTable.property: ${at}.${key} is a bufferView index`,
        `${key} ${JSON.stringify(tp[key])}, ${views.length} bufferViews`);
      return tp[key];
    };
    // PropertyTable: every property defines values; STRING defines stringOffsets, a
    // variable-length array arrayOffsets.
    const values = viewIndex('values', true, '(every property)');
    const arrayOffsets = viewIndex('arrayOffsets', variable, 'for a variable-length array');
    const stringOffsets = viewIndex('stringOffsets', cp.type === 'STRING', 'for STRING properties');
    for (const key of ['arrayOffsetType', 'stringOffsetType']) {
      must(tp[key] === undefined || OFFSET_TYPES.includes(tp[key]), url, `PropertyTable: ${at}.${key} is one of ${OFFSET_TYPES.join(', ')}`, JSON.stringify(tp[key]));
    }
    // PropertyTable: each values bufferView byteOffset is a multiple of the component size
    // (IT's 8-byte alignment of every bufferView, checked above, already implies it).
    const size = valueComponentSize(schema, cp);
    if (size > 1) must(views[values].byteOffset % size === 0, url, `PropertyTable: ${at} values (bufferView ${values}) byteOffset is a multiple of its component size ${size}`, `byteOffset ${views[values].byteOffset}`);
    // Metadata Binary Table Format: values are tightly packed with no padding between them
    // (and IT Buffers and Buffer Views: a bufferView's byteLength does not include padding), so
    // fixed-size elements take exactly count x elements x components x size bytes; a
    // fixed-length array is count elements packed tightly (Metadata "Fixed-Length Arrays");
    // BOOLEANs are bits, ceil(n / 8) bytes (Metadata "Booleans").
    const perRow = cp.array === true ? cp.count : 1;
    if (!variable && cp.type !== 'STRING') {
      const want = cp.type === 'BOOLEAN'
        ? Math.ceil((t.count * perRow) / 8)
        : t.count * perRow * (cp.type === 'ENUM' ? 1 : TYPE_COMPONENTS[cp.type]) * size;
      must(views[values].byteLength === want, url,
        `Metadata Binary Table Format: ${at} values (bufferView ${values}) hold count x ${cp.type === 'BOOLEAN' ? 'bits' : 'elements'} tightly packed`,
        () => `${describeType(cp)}, count ${t.count}: want ${cp.type === 'BOOLEAN' ? `ceil(${t.count} x ${perRow} / 8)` : `${t.count} x ${perRow} x ${cp.type === 'ENUM' ? 1 : TYPE_COMPONENTS[cp.type]} x ${size}`} = ${want} bytes, bufferView ${values} byteLength is ${views[values].byteLength}`);
    }
    // Metadata Variable-Length Arrays / Strings: N arrays (N strings) have N + 1 offsets.
    const offsetsLength = (index, type, n, what) => {
      const s = COMPONENT_SIZES[type ?? 'UINT32'];
      must(views[index].byteLength === (n + 1) * s, url, `Metadata ${what}: ${at} has count + 1 offsets of ${type ?? 'UINT32'}`,
        `bufferView ${index} is ${views[index].byteLength} bytes, want (${n} + 1) x ${s}`);
      must(views[index].byteOffset % s === 0, url, `PropertyTable: ${at} offsets bufferView ${index} byteOffset is a multiple of ${s}`, `byteOffset ${views[index].byteOffset}`);
    };
    if (arrayOffsets !== null) offsetsLength(arrayOffsets, tp.arrayOffsetType, t.count, 'Variable-Length Arrays');
    if (stringOffsets !== null && cp.array !== true) offsetsLength(stringOffsets, tp.stringOffsetType, t.count, 'Strings');
  }
  return t;
}

/// The rows of a fixed-length FLOAT32/FLOAT64 SCALAR array property, as numbers after offset and
/// scale (Metadata "Offset and Scale": value = offset + scale x stored, per component; a
/// property table's own offset/scale override the class's). A row equal to noData is missing:
/// it becomes `default` when the class gives one, else null (Semantics, Tile: missing values
/// fall back to the implicitly computed tile properties).
function decodeFixedFloatArrays(table, id, cp, viewBytes, url) {
  const tp = table.properties[id];
  const n = cp.count;
  const offset = tp.offset ?? cp.offset;
  const scale = tp.scale ?? cp.scale;
  const min = tp.min ?? cp.min;
  const max = tp.max ?? cp.max;
  // Metadata "Property Values Structure": for a SCALAR array of fixed length count, offset,
  // scale, min, max, noData and default are arrays of count numbers.
  for (const [name, v] of [['offset', offset], ['scale', scale], ['min', min], ['max', max], ['noData', cp.noData], ['default', cp.default]]) {
    if (v !== undefined) must(Array.isArray(v) && v.length === n && v.every(isFiniteNumber), url, `Metadata Property Values Structure: ${name} of ${id} (SCALAR array, count ${n}) is ${n} numbers`, JSON.stringify(v));
  }
  const bytes = viewBytes[tp.values];
  const dv = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  const f64 = cp.componentType === 'FLOAT64';
  const noData = cp.noData && (f64 ? cp.noData : cp.noData.map(Math.fround));
  const rows = [];
  for (let r = 0; r < table.count; r++) {
    const raw = [];
    for (let k = 0; k < n; k++) {
      const o = (r * n + k) * (f64 ? 8 : 4);
      raw.push(f64 ? dv.getFloat64(o, true) : dv.getFloat32(o, true)); // Metadata: little-endian
    }
    if (noData && raw.every((e, k) => e === noData[k])) {
      rows.push(cp.default ? [...cp.default] : null);
      continue;
    }
    const value = raw.map((e, k) => (offset?.[k] ?? 0) + (scale?.[k] ?? 1) * e);
    // Metadata "Minimum and Maximum Values": values outside [min, max] are not allowed.
    value.forEach((e, k) => {
      must((min === undefined || e >= min[k]) && (max === undefined || e <= max[k]), url, `Metadata Minimum and Maximum Values: ${id} values lie in [min, max]`,
        () => `row ${r} component ${k} is ${e}, min ${min?.[k]}, max ${max?.[k]}`);
    });
    rows.push(value);
  }
  return rows;
}

/// The metadata of one subtree (IT "Metadata", "Tile Metadata", "Content Metadata"). Returns
/// { tables, tileRows, tileSemantics, tileBoxes, tileBoxComponentType }: tileRows maps a tile's
/// bit index to its row of the tileMetadata table (-1: unavailable), tileBoxes[row] is its
/// TILE_BOUNDING_BOX (12 numbers, or null when missing), or tileBoxes is null without one.
function parseSubtreeMetadata(json, { schema, views, viewBytes, tile, content, nodes, contentCount }, url) {
  const out = { tables: [], tileRows: null, tileSemantics: [], tileBoxes: null, tileBoxProperty: null, tileBoxComponentType: null };
  if ('propertyTables' in json) {
    must(Array.isArray(json.propertyTables) && json.propertyTables.length >= 1, url, 'schema subtree: propertyTables is a non-empty array', JSON.stringify(json.propertyTables));
    json.propertyTables.forEach((t, i) => out.tables.push(checkPropertyTableHeader(t, i, schema, url)));
  }
  const tableAt = (value, what) => {
    // schema subtree: tileMetadata / contentMetadata[i] is the index of a property table.
    must(isInteger(value) && value >= 0 && value < out.tables.length, url, `schema subtree: ${what} is an index into propertyTables`,
      `${what} ${JSON.stringify(value)}, ${out.tables.length} property tables`);
    return out.tables[value];
  };
  if ('tileMetadata' in json) {
    const table = tableAt(json.tileMetadata, 'tileMetadata');
    // IT Tile Metadata: metadata exists only for available tiles, tightly packed, and each
    // available tile shall have a value, so the table has one row per available tile.
    must(table.count === tile.count, url, 'IT Tile Metadata: the tileMetadata table has one row per available tile (count = the 1 bits of tileAvailability)',
      `count ${table.count}, ${tile.count} available tiles`);
  }
  if ('contentMetadata' in json) {
    // IT Metadata: contentMetadata is omitted when the implicit root has no content, else it
    // has one element per content; IT Content Metadata: one row per available content.
    must(contentCount > 0, url, 'IT Metadata: contentMetadata is omitted when the implicit root tile has no content', 'present');
    must(Array.isArray(json.contentMetadata) && json.contentMetadata.length === contentCount, url, 'IT Metadata: contentMetadata has one element per content of the implicit root',
      `want ${contentCount}, got ${JSON.stringify(json.contentMetadata)}`);
    json.contentMetadata.forEach((v, k) => {
      const table = tableAt(v, `contentMetadata[${k}]`);
      must(table.count === content[k].count, url, `IT Content Metadata: contentMetadata[${k}] has one row per available content (count = the 1 bits of contentAvailability[${k}])`,
        `count ${table.count}, ${content[k].count} available contents`);
    });
  }
  out.tables.forEach((t, i) => checkPropertyTableProperties(t, i, schema, views, url));
  if ('tileMetadata' in json) {
    const table = out.tables[json.tileMetadata];
    // IT Tile Metadata: rows follow increasing tile index in the Availability Ordering (level
    // by level, Morton order within a level): a tile's row is the number of available tiles
    // before it.
    out.tileRows = new Int32Array(nodes).fill(-1);
    let row = 0;
    for (let i = 0; i < nodes; i++) if (isAvailable(tile, i)) out.tileRows[i] = row++;
    const classProps = schema.classes[table.class].properties ?? {};
    for (const [id, cp] of Object.entries(classProps)) {
      if (!Object.hasOwn(table.properties ?? {}, id) || cp.semantic === undefined) continue;
      out.tileSemantics.push({ property: id, semantic: cp.semantic });
      if (cp.semantic !== 'TILE_BOUNDING_BOX') continue;
      out.tileBoxProperty = id;
      out.tileBoxComponentType = cp.componentType;
      out.tileBoxes = decodeFixedFloatArrays(table, id, cp, viewBytes, url);
      // Semantics: TILE_BOUNDING_BOX is "equivalent to tile.boundingVolume.box" (core Box).
      out.tileBoxes.forEach((box, r) => { if (box) checkBox(box, url, `tile metadata row ${r} ${id} (TILE_BOUNDING_BOX)`); });
    }
  }
  return out;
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
  /// `fetchBytes(url)` resolves to { status, bytes }. `schema`: the tileset's metadata schema
  /// (null when it has none) to check the subtrees' metadata against; undefined skips that.
  constructor(tilesetUrl, tileset, fetchBytes, { maxSubtrees = 64, schema } = {}) {
    const root = tileset.root;
    this.baseUrl = tilesetUrl;
    this.rootBox = root.boundingVolume.box;
    this.schema = schema;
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
      schema: this.schema,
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
    return { tile: isAvailable(st.tile, i), content: st.content.length > 0 && isAvailable(st.content[0], i), subtree: st, index: i };
  }

  /// The bounding volume of available tile (d, x, y) as a client takes it: the tile's
  /// TILE_BOUNDING_BOX from its subtree's tile metadata when there is one (IT Tile Metadata and
  /// Subdivision Rules: tile metadata overrides the computed boundingVolume; Semantics, Tile:
  /// TILE_* values take precedence over values derived from subdivision, and a missing value
  /// falls back to them), else the implicit box (IT Subdivision Rules). Null if unavailable.
  /// Returns { box, implicit, source: 'TILE_BOUNDING_BOX' | 'implicit', url, row, componentType }.
  async tileVolume(d, x, y) {
    const a = await this.availability(d, x, y);
    if (!a.tile) return null;
    const implicit = d === 0 ? [...this.rootBox] : implicitTileBox(this.rootBox, d, x, y);
    const md = a.subtree.metadata;
    const row = md?.tileRows ? md.tileRows[a.index] : -1;
    const box = md?.tileBoxes && row >= 0 ? md.tileBoxes[row] : null;
    if (box) return { box, implicit, source: 'TILE_BOUNDING_BOX', url: a.subtree.url, row, componentType: md.tileBoxComponentType };
    return { box: implicit, implicit, source: 'implicit', url: a.subtree.url, row };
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
