#!/usr/bin/env node
// Checks a Patchwork 3D Tiles tileset, served over HTTP, against the 3D Tiles 1.1 rules and
// Patchwork's layout (/tmp/spec/tiles3d_layout.md, the contract of `patchwork serve` and
// `export --format 3dtiles`).
//
//   node check_tileset.mjs BASE_URL [--levels N] [--max-tiles M] [--seed S] [--max-subtrees K]
//        [--expect-region X0:X1,Z0:Z1 --expect-levels A:B] [--tolerance-m T] [--instance-tolerance-m T] [--timeout-s T]
//        [--spec-only] [--keep-going]
//
// What it does, in order; it stops at the first broken rule (a failed request is one),
// printing the URL and the rule, and exits 1 (2 on a usage error):
//   1. tileset.json: the spec's rules for the tileset and its implicit root, then the layout's.
//   2. the root subtree, and every subtree the questions below need: binary format, buffers,
//      availability bitstreams, availability invariants (implicit_tiling.mjs).
//   3. content tiles at N depths (default 3): the tiles under the camera of
//      asset.extras.patchwork and tiles reached by random descents through availability.
//      For each: the GLB container rules, 0 errors from the Khronos validator, and that the
//      content lies inside the tile's bounding volume and inside its parent's (glb_content.mjs):
//      the TILE_BOUNDING_BOX of the subtree's tile metadata where there is one, else the
//      implicit box. Subtrees with tile metadata also get their property tables checked
//      against the tileset's schema, and (layout) every metadata box must enclose its tile's
//      implicit box.
//   4. with --expect-region/--expect-levels (the export's arguments): walks all of the
//      availability and compares it with the tiles the export was asked for.
// --keep-going records content-tile violations and goes on (exit status still 1), to show how
// widespread a problem is. Prints a JSON summary on stdout.
// --instance-tolerance-m T lets instanced models (trees, sheep) reach T metres past a volume
// that is an implicit box (an old server without tile metadata); a TILE_BOUNDING_BOX is
// always checked strictly, so the option has no effect on a tileset that carries them.

import { RuleViolation, must, parseArgs, intOption, seededRandom, shuffle } from './rules.mjs';
import {
  ImplicitTree, checkTilesetJson, checkPatchworkLayout, checkMetadataSchema, rootBoxFrame, boxFrame, boxCorners,
  implicitTileBox, implicitToWorld, worldToImplicit, levelOffset, demorton,
} from './implicit_tiling.mjs';
import { parseGlb, validateGlb, contentBoundsInTilesetFrame, decodeMeshoptViews, yUpToZUp } from './glb_content.mjs';

const USAGE = 'usage: node check_tileset.mjs BASE_URL [--levels N] [--max-tiles M] [--seed S] [--max-subtrees K] ' +
  '[--expect-region X0:X1,Z0:Z1 --expect-levels A:B] [--tolerance-m T] [--instance-tolerance-m T] [--timeout-s T] [--spec-only] [--keep-going]';

// IT "Tile Metadata": TILE_GEOMETRIC_ERROR overrides the implicitly computed geometric error.
// The layout promises GE_root / 2^d, so a subtree carrying it would contradict that for any
// client that reads tile metadata. TILE_BOUNDING_BOX overrides the implicit box (IT Tile
// Metadata) and is what content is checked against. The other tile semantics that change a
// tile's volume, placement or refinement are not understood here, so the checker stops (exit
// 2) rather than give a verdict it cannot back.
const GEOMETRIC_ERROR_SEMANTIC = 'TILE_GEOMETRIC_ERROR';
const BOX_SEMANTIC = 'TILE_BOUNDING_BOX';
const UNSUPPORTED_SEMANTICS = new Set(['TILE_BOUNDING_REGION', 'TILE_BOUNDING_SPHERE', 'TILE_BOUNDING_S2_CELL', 'TILE_MINIMUM_HEIGHT', 'TILE_MAXIMUM_HEIGHT', 'TILE_TRANSFORM', 'TILE_REFINE']);

async function main() {
  const { options, positional } = parseArgs(process.argv.slice(2), { flags: ['spec-only', 'keep-going'] });
  if (positional.length !== 1) throw new UsageError(USAGE);
  const base = positional[0].endsWith('/') ? positional[0] : `${positional[0]}/`;
  const levels = intOption(options, 'levels', 3);
  const maxTiles = intOption(options, 'max-tiles', 9);
  const seed = intOption(options, 'seed', 1, 0);
  const maxSubtrees = intOption(options, 'max-subtrees', 200);
  const toleranceM = options['tolerance-m'] !== undefined ? Number(options['tolerance-m']) : 0.01;
  // Instanced models (trees, sheep) may reach this much further past an implicit box: a tree
  // stands in the tile its trunk stands in, and near a border its canopy leans over the
  // neighbour's square, which an implicit tile's box (fixed by subdivision) cannot widen to
  // hold. A TILE_BOUNDING_BOX (tile metadata) can, so it gets no such allowance. Default 0.
  const instanceToleranceM = options['instance-tolerance-m'] !== undefined ? Number(options['instance-tolerance-m']) : 0;
  const timeoutMs = intOption(options, 'timeout-s', 120) * 1000;
  const specOnly = Boolean(options['spec-only']);
  const keepGoing = Boolean(options['keep-going']);
  const random = seededRandom(seed);

  const summary = {
    base, seed, subtrees: 0, tiles: [], tilesPerDepth: {}, geometricErrorPerDepth: {},
    validator: { warnings: 0, infos: 0, hints: 0, warningCodes: [] },
    // What the validator says of the meshopt form (it cannot decode EXT_meshopt_compression), and
    // of the uncompressed form of the same tiles, which must have no error and no warning.
    validatorCompressed: { tiles: 0, errors: 0, warnings: 0, infos: 0, codes: [] },
    validatorUncompressed: { tiles: 0, errors: 0, warnings: 0, infos: 0, codes: [] },
    tileMetadata: { subtreesWithBoxes: 0, subtreesWithout: 0, boxes: 0, halfAxisGrowthM: null },
    volumes: { TILE_BOUNDING_BOX: 0, implicit: 0 }, notes: [], violations: [],
  };
  const fetchBytes = async (url) => {
    for (let attempt = 0; ; attempt++) {
      let res;
      try {
        res = await fetch(url, { signal: AbortSignal.timeout(timeoutMs) });
      } catch (e) {
        throw new RuleViolation(url, 'HTTP: the request completes', `${e.name}: ${e.cause?.code ?? e.message}`);
      }
      const bytes = new Uint8Array(await res.arrayBuffer());
      // layout: 503 + Retry-After when the server's generation queue is full; that is an
      // answer to wait on, not a verdict on the tile.
      if (res.status === 503 && attempt < 30) {
        const retry = res.headers.get('retry-after');
        must(retry !== null && /^\d+$/.test(retry), url, 'layout: a 503 carries Retry-After', `Retry-After ${JSON.stringify(retry)}`);
        await new Promise((r) => setTimeout(r, Math.min(Number(retry), 10) * 1000));
        continue;
      }
      return { status: res.status, headers: res.headers, bytes };
    }
  };

  // 1. tileset.json
  const tilesetUrl = new URL('tileset.json', base).href;
  const tsRes = await fetchBytes(tilesetUrl);
  must(tsRes.status === 200, tilesetUrl, 'layout: tileset.json is served (HTTP 200)', `HTTP ${tsRes.status}`);
  const tileset = checkTilesetJson(tsRes.bytes, tilesetUrl);
  const world = specOnly ? null : checkPatchworkLayout(tileset, tilesetUrl);
  const rootBox = tileset.root.boundingVolume.box;
  const rootGE = tileset.root.geometricError;
  const schema = await loadSchema(tileset, tilesetUrl, fetchBytes);
  if (schema) checkMetadataSchema(schema, tileset.schemaUri ? new URL(tileset.schemaUri, tilesetUrl).href : tilesetUrl);

  // 2. the root subtree; the rest load on demand through the tree. Each subtree's property
  // tables are checked against the schema as it loads (implicit_tiling.mjs, section 3b).
  const tree = new ImplicitTree(tilesetUrl, tileset, fetchBytes, { maxSubtrees, schema });
  const rootSubtree = await tree.subtree(0, 0, 0);
  must(rootSubtree, tree.subtreeUrl(0, 0, 0), 'IT Subtrees: the root subtree exists', 'missing');
  const checkedSubtrees = new Set();
  const checkSubtreeMetadata = (st) => {
    if (checkedSubtrees.has(st.url)) return;
    checkedSubtrees.add(st.url);
    const md = st.metadata;
    for (const { property, semantic } of md.tileSemantics) {
      must(semantic !== GEOMETRIC_ERROR_SEMANTIC, st.url,
        'layout + IT Tile Metadata: no tile metadata overrides the implicit geometric error (GE_root / 2^d)',
        `property ${property} has semantic ${semantic}`);
      if (UNSUPPORTED_SEMANTICS.has(semantic)) throw new UsageError(`${st.url}: tile metadata ${property} (${semantic}) overrides tile properties this checker does not model; it knows ${BOX_SEMANTIC} and the implicit box`);
    }
    if (!md.tileBoxes) {
      summary.tileMetadata.subtreesWithout++;
      return;
    }
    summary.tileMetadata.subtreesWithBoxes++;
    summary.tileMetadata.boxes += md.tileBoxes.filter(Boolean).length;
    if (!specOnly) checkMetadataBoxesEncloseImplicit(st, tree, toleranceM, summary);
  };
  checkSubtreeMetadata(rootSubtree);
  if (!specOnly) {
    // layout: the implicit root (depth 0) is not a world tile; its content bit is 0.
    const root = await tree.availability(0, 0, 0);
    must(!root.content, rootSubtree.url, 'layout: the implicit root (depth 0) has no content (content bit 0)', 'content bit 1');
  }

  // 3. choose content tiles: the camera's column, then random descents.
  const candidates = new Map(); // depth -> Map(key -> {d,x,y,why})
  const addCandidate = (t, why) => {
    if (!candidates.has(t.d)) candidates.set(t.d, new Map());
    const key = `${t.x}/${t.y}`;
    if (!candidates.get(t.d).has(key)) candidates.get(t.d).set(key, { d: t.d, x: t.x, y: t.y, why });
  };
  const frame = rootBoxFrame(rootBox);
  const camera = tileset.asset.extras?.patchwork?.camera?.position;
  if (camera) {
    const s = frame.toNormalised(yUpToZUp(camera));
    if (Math.abs(s[0]) <= 1 && Math.abs(s[1]) <= 1) {
      for (let d = 1; d < tree.availableLevels; d++) {
        const n = 2 ** d;
        const x = Math.min(n - 1, Math.floor(((s[0] + 1) / 2) * n));
        const y = Math.min(n - 1, Math.floor(((s[1] + 1) / 2) * n));
        const a = await tree.availability(d, x, y);
        if (!a.tile) break;
        if (a.content) addCandidate({ d, x, y }, 'camera');
      }
    } else {
      summary.notes.push(`camera ${JSON.stringify(camera)} lies outside the root box; no camera tiles`);
    }
  }
  // An export's availability is small and exactly known: compare all of it with the request
  // (step 4 of the header), and let every content tile be a candidate.
  if (options['expect-region'] || options['expect-levels']) {
    if (!world) throw new UsageError('--expect-region needs the layout checks (drop --spec-only)');
    const expected = expectedExportTiles(options, world.K);
    const content = await compareExportAvailability(tree, expected, world.K, fetchBytes, summary);
    for (const t of content) addCandidate(t, 'export');
  }
  for (let descent = 0; descent < 6; descent++) {
    let t = { d: 0, x: 0, y: 0 };
    for (;;) {
      const children = await tree.availableChildren(t.d, t.x, t.y);
      if (children.length === 0) break;
      t = children[Math.floor(random() * children.length)];
      if (t.content) addCandidate(t, 'random');
    }
  }
  for (const st of await Promise.all([...tree.subtrees.values()])) if (st) checkSubtreeMetadata(st);

  const depths = [...candidates.keys()].sort((a, b) => a - b);
  must(depths.length > 0, tilesetUrl, 'layout: some tile has content', 'no content-available tile found by the camera column or random descents');
  const chosenDepths = spreadPick(depths, Math.min(levels, depths.length));
  if (chosenDepths.length < levels) summary.notes.push(`only ${depths.length} depths with content found; checked ${chosenDepths.join(',')}`);
  const perDepth = Math.max(1, Math.floor(maxTiles / chosenDepths.length));

  for (const d of chosenDepths) {
    const all = [...candidates.get(d).values()];
    const cameraFirst = [...all.filter((t) => t.why === 'camera'), ...shuffle(all.filter((t) => t.why !== 'camera'), random)];
    summary.geometricErrorPerDepth[d] = rootGE / 2 ** d; // IT Subdivision rules: each child halves its parent's
    for (const t of cameraFirst.slice(0, perDepth)) {
      try {
        await checkContentTile(tree, t, { world, toleranceM, instanceToleranceM, fetchBytes, summary, specOnly });
      } catch (e) {
        // --keep-going: record a tile's violation and go on to the next tile, to see how
        // widespread a problem is; the exit status is still 1.
        if (!(keepGoing && e instanceof RuleViolation)) throw e;
        summary.violations.push({ url: e.url, rule: e.rule, detail: e.detail });
        console.error(`VIOLATION ${e.message}`);
      }
      summary.tilesPerDepth[d] = (summary.tilesPerDepth[d] ?? 0) + 1;
    }
  }

  for (const st of await Promise.all([...tree.subtrees.values()])) if (st) checkSubtreeMetadata(st);
  summary.subtrees = (await Promise.all([...tree.subtrees.values()])).filter(Boolean).length;
  if (summary.tileMetadata.subtreesWithBoxes > 0 && summary.tileMetadata.subtreesWithout > 0) {
    summary.notes.push(`${summary.tileMetadata.subtreesWithout} of ${summary.subtrees} subtrees carry no ${BOX_SEMANTIC}; their tiles were checked against implicit boxes`);
  }
  summary.ok = summary.violations.length === 0;
  console.log(JSON.stringify(summary, null, 1));
  if (!summary.ok) process.exit(1);
}

/// `count` items of a sorted list, spread from its first to its last.
function spreadPick(sorted, count) {
  if (count >= sorted.length) return sorted;
  const out = new Set();
  for (let i = 0; i < count; i++) out.add(sorted[Math.round((i * (sorted.length - 1)) / Math.max(1, count - 1))]);
  return [...out];
}

async function loadSchema(tileset, url, fetchBytes) {
  if (tileset.schema) return tileset.schema;
  if (!tileset.schemaUri) return null;
  const schemaUrl = new URL(tileset.schemaUri, url).href;
  const r = await fetchBytes(schemaUrl);
  must(r.status === 200, schemaUrl, 'core URIs: schemaUri resolves', `HTTP ${r.status}`);
  return JSON.parse(new TextDecoder().decode(r.bytes));
}

/// layout: every TILE_BOUNDING_BOX of a subtree encloses the implicit box of its tile. Not a
/// spec rule (tile metadata may tighten a volume as well as widen it), but Patchwork's boxes
/// only widen the implicit box, so one that cuts into it is a bug. Also records how much the
/// half axes grew, for the summary.
function checkMetadataBoxesEncloseImplicit(st, tree, toleranceM, summary) {
  const md = st.metadata;
  const { D, X, Y } = st.root;
  const L = tree.subtreeLevels;
  const growth = summary.tileMetadata.halfAxisGrowthM ?? { min: [Infinity, Infinity, Infinity], max: [-Infinity, -Infinity, -Infinity] };
  for (let level = 0; level < L; level++) {
    for (let m = 0; m < 4 ** level; m++) {
      const i = levelOffset(level) + m;
      const row = md.tileRows[i];
      if (row < 0 || !md.tileBoxes[row]) continue;
      const [lx, ly] = demorton(m);
      const d = D + level, x = X * 2 ** level + lx, y = Y * 2 ** level + ly;
      const box = md.tileBoxes[row];
      const implicit = implicitTileBox(tree.rootBox, d, x, y);
      const frame = boxFrame(box);
      const slackM = toleranceM + floatSlackM(box, md.tileBoxComponentType);
      for (const p of boxCorners(implicit)) {
        const s = frame.toNormalised(p);
        for (let k = 0; k < 3; k++) {
          const overM = (Math.abs(s[k]) - 1) * frame.axisLengths[k];
          must(overM <= slackM, st.url, 'layout: a tile\'s TILE_BOUNDING_BOX encloses its implicit tile box',
            () => `tile ${d}/${x}/${y} (row ${row}): implicit box ${fmtBox(implicit)} leaves TILE_BOUNDING_BOX ${fmtBox(box)} along its ${'uvw'[k]} axis by ${overM.toFixed(3)} m`);
        }
      }
      const grow = [3, 6, 9].map((o) => Math.hypot(box[o], box[o + 1], box[o + 2]) - Math.hypot(implicit[o], implicit[o + 1], implicit[o + 2]));
      for (let k = 0; k < 3; k++) {
        growth.min[k] = Math.min(growth.min[k], +grow[k].toFixed(4));
        growth.max[k] = Math.max(growth.max[k], +grow[k].toFixed(4));
      }
    }
  }
  summary.tileMetadata.halfAxisGrowthM = growth;
}

const fmtBox = (b) => JSON.stringify(b.map((e) => +e.toFixed(3)));

/// How far a box stored as FLOAT32 may be off its exact value: 2 ulps of its largest coordinate.
function floatSlackM(box, componentType) {
  if (componentType !== 'FLOAT32') return 0;
  const extent = Math.max(...box.map(Math.abs));
  return extent * 2 ** -22;
}

/// core "Bounding volume spatial coherence": every part's tileset-frame min/max box lies inside
/// `volume.box` (in the box's own normalised frame, so any orientation works). The test uses
/// each primitive's POSITION min/max box (per instance for instanced nodes), exact for an
/// axis-aligned box such as the layout's and conservative for a rotated one.
function checkPartsInside(parts, volume, { url, rule, what, toleranceM, instanceToleranceM }) {
  const frame = boxFrame(volume.box);
  for (const part of parts) {
    // --instance-tolerance-m only where the volume is an implicit box (see main()).
    const partToleranceM = toleranceM + (part.instanced && volume.source === 'implicit' ? instanceToleranceM : 0);
    for (let c = 0; c < 8; c++) {
      const p = [c & 1 ? part.max[0] : part.min[0], c & 2 ? part.max[1] : part.min[1], c & 4 ? part.max[2] : part.min[2]];
      const s = frame.toNormalised(p);
      for (let k = 0; k < 3; k++) {
        const overM = (Math.abs(s[k]) - 1) * frame.axisLengths[k];
        must(overM <= partToleranceM, url, rule,
          () => `${part.label}: tileset-frame ${'xyz'[k]} extent [${part.min[k].toFixed(3)}, ${part.max[k].toFixed(3)}] leaves ${what} ` +
            `${fmtBox(volume.box)} (${volume.source === 'implicit' ? 'implicit tile box' : `TILE_BOUNDING_BOX, row ${volume.row} of ${volume.url}`}) ` +
            `along its ${'uvw'[k]} axis by ${overM.toFixed(3)} m (tolerance ${partToleranceM.toFixed(3)} m)`);
      }
    }
  }
}

/// One content tile: resolvable, a valid GLB, inside its tile's bounding volume and inside its
/// parent tile's bounding volume.
async function checkContentTile(tree, t, { world, toleranceM, instanceToleranceM, fetchBytes, summary, specOnly }) {
  const url = tree.contentUrl(t.d, t.x, t.y);
  const res = await fetchBytes(url);
  // IT Content Availability + core URIs: available content resolves.
  must(res.status === 200, url, 'IT Content Availability + core URIs: available content resolves (HTTP 200)', `HTTP ${res.status}`);
  const { json, bin } = parseGlb(res.bytes, url);
  const decoded = await decodeMeshoptViews(json, bin, url);

  const report = await validateGlb(res.bytes);
  must(report.errors === 0, url, 'Khronos glTF validator: 0 errors', () => `${report.errors} errors: ${report.messages.join(' | ')}`);
  // The same tile uncompressed, where the URL's encoding names it and the server has it (a
  // static export holds one encoding): no error and no warning from the validator.
  const compressed = /-meshopt\d+\//.test(url);
  if (compressed) {
    const tally = (t, r) => {
      t.tiles++, t.errors += r.errors, t.warnings += r.warnings, t.infos += r.infos;
      for (const c of r.codes) if (!t.codes.includes(c)) t.codes.push(c);
    };
    tally(summary.validatorCompressed, { ...report, codes: report.infoCodes });
    const plainUrl = url.replace(/-meshopt(\d+)\//, '-none$1/');
    const plain = await fetchBytes(plainUrl);
    if (plain.status === 200) {
      const r = await validateGlb(plain.bytes);
      must(r.errors === 0 && r.warnings === 0, plainUrl, 'Khronos glTF validator: the uncompressed form has 0 errors and 0 warnings',
        () => `${r.errors} errors, ${r.warnings} warnings: ${r.messages.join(' | ')}`);
      tally(summary.validatorUncompressed, { ...r, codes: r.infoCodes });
    }
  }
  summary.tiles.push({ url, depth: t.d, why: t.why, bytes: res.bytes.length, warnings: report.warnings, infos: report.infos });
  summary.validator.warnings += report.warnings;
  summary.validator.infos += report.infos;
  summary.validator.hints += report.hints;
  for (const c of report.warningCodes) if (!summary.validator.warningCodes.includes(c)) summary.validator.warningCodes.push(c);

  // core "Bounding volume spatial coherence": "each tile has a bounding volume completely
  // enclosing its content, and the content for child tiles are completely inside the parent's
  // bounding volume" (it adds that a child's volume need not lie inside its parent's, so that
  // is not checked). A tile's volume is its TILE_BOUNDING_BOX where its subtree gives one (IT
  // Tile Metadata overrides the implicit volume), else the subdivided root box (IT
  // Subdivision rules); ImplicitTree.tileVolume decides. Content is placed by its glTF node
  // transforms, then y-up -> z-up (core).
  // Tolerance: --tolerance-m plus 4 float32 ulps of the tile's size, since positions are
  // float32 offsets from the tile corner and an edge vertex may round outward by that much.
  const parts = contentBoundsInTilesetFrame(json, bin, url, decoded);
  const own = await tree.tileVolume(t.d, t.x, t.y);
  const tileSizeM = 2 * boxFrame(own.implicit).axisLengths[0];
  const tol = toleranceM + tileSizeM * 2 ** -21;
  summary.volumes[own.source]++;
  checkPartsInside(parts, own, {
    url, what: "the tile's bounding volume", toleranceM: tol + floatSlackM(own.box, own.componentType), instanceToleranceM,
    rule: `core Bounding volume spatial coherence: content lies inside its tile's bounding volume (${own.source === 'implicit' ? 'the implicit tile box' : 'its TILE_BOUNDING_BOX'})`,
  });
  if (t.d >= 1) {
    const parent = await tree.tileVolume(t.d - 1, Math.floor(t.x / 2), Math.floor(t.y / 2));
    // IT Tile Availability: an available tile's parent is available (checked per subtree).
    must(parent, url, "IT Tile Availability: a content tile's parent tile is available", `parent ${t.d - 1}/${Math.floor(t.x / 2)}/${Math.floor(t.y / 2)} unavailable`);
    checkPartsInside(parts, parent, {
      url, what: `the parent tile ${t.d - 1}/${Math.floor(t.x / 2)}/${Math.floor(t.y / 2)}'s bounding volume`, toleranceM: tol + floatSlackM(parent.box, parent.componentType), instanceToleranceM,
      rule: `core Bounding volume spatial coherence: a child tile's content lies inside its parent's bounding volume (${parent.source === 'implicit' ? 'the implicit tile box' : 'its TILE_BOUNDING_BOX'})`,
    });
  }

  if (!specOnly) {
    // layout: root node(s) carry translation = the tile's world corner (x_w*S*2^L, 0, z_w*S*2^L);
    // a quantized mesh's node (with a scale: KHR_mesh_quantization on the tile's grid) adds the
    // grid's floor to y, a whole number of its y steps.
    const { L, xw, zw } = implicitToWorld(world.K, t.d, t.x, t.y);
    const T = world.S * 2 ** L;
    const corner = [xw * T, 0, zw * T];
    for (const i of json.scenes?.[json.scene ?? 0]?.nodes ?? []) {
      const node = json.nodes[i];
      const tr = node.translation ?? [0, 0, 0];
      const y0 = node.scale ? tr[1] : 0;
      const onGrid = !node.scale || (Math.abs(node.scale[0] - T / 32768) < 1e-12 * T && Number.isInteger(y0 / node.scale[1]));
      must(!node.matrix && onGrid && [tr[0], tr[1] - y0, tr[2]].every((e, k) => Math.abs(e - corner[k]) <= 1e-6 * Math.max(1, T)), url,
        'layout: each scene root node has translation = the tile world corner (x_w*S*2^L, 0, z_w*S*2^L), plus a quantized mesh\'s grid floor',
        `node ${i} (${node.name ?? ''}) translation ${JSON.stringify(node.translation)} scale ${JSON.stringify(node.scale)} matrix ${JSON.stringify(node.matrix)}, ` +
        `want ${JSON.stringify(corner)} for world tile L${L} (${xw}, ${zw})`);
    }
    // layout: no lights in tile content.
    must(!(json.extensionsUsed ?? []).includes('KHR_lights_punctual'), url, 'layout: tile content has no lights', 'KHR_lights_punctual in extensionsUsed');
  }
}

/// The content tiles an export of --expect-region X0:X1,Z0:Z1 --expect-levels A:B must make
/// available (layout): every tile of a level in A..B that overlaps the level-0 region.
function expectedExportTiles(options, K) {
  const region = /^(-?\d+):(-?\d+),(-?\d+):(-?\d+)$/.exec(options['expect-region'] ?? '');
  const lv = /^(\d+):(\d+)$/.exec(options['expect-levels'] ?? '');
  if (!region || !lv) throw new UsageError('--expect-region X0:X1,Z0:Z1 and --expect-levels A:B go together');
  const [x0, x1, z0, z1] = region.slice(1).map(Number);
  const [a, b] = lv.slice(1).map(Number);
  const content = new Set();
  for (let L = a; L <= b; L++) {
    const span = 2 ** L;
    for (let xw = Math.floor(x0 / span); xw <= Math.floor(x1 / span); xw++) {
      for (let zw = Math.floor(z0 / span); zw <= Math.floor(z1 / span); zw++) {
        const t = worldToImplicit(K, L, xw, zw);
        content.add(`${t.d}/${t.x}/${t.y}`);
      }
    }
  }
  const tiles = new Set(['0/0/0']);
  for (const key of content) {
    let [d, x, y] = key.split('/').map(Number);
    for (; d >= 0; d--, x = Math.floor(x / 2), y = Math.floor(y / 2)) tiles.add(`${d}/${x}/${y}`);
  }
  return { content, tiles };
}

/// Walks every available tile and compares tile and content availability with the export's
/// request (layout: "only tiles of levels A..B overlapping the region, and their ancestors for
/// traversal, are available"); every available content file must resolve and be a GLB.
async function compareExportAvailability(tree, expected, K, fetchBytes, summary) {
  const seenTiles = new Set();
  const seenContent = new Set();
  const stack = [{ d: 0, x: 0, y: 0 }];
  while (stack.length > 0) {
    const t = stack.pop();
    const key = `${t.d}/${t.x}/${t.y}`;
    const a = await tree.availability(t.d, t.x, t.y);
    if (!a.tile) continue;
    seenTiles.add(key);
    if (a.content) seenContent.add(key);
    for (const c of await tree.availableChildren(t.d, t.x, t.y)) stack.push(c);
  }
  const describe = (key) => {
    const [d, x, y] = key.split('/').map(Number);
    if (d === 0) return `implicit ${key} (the root)`;
    const w = implicitToWorld(K, d, x, y);
    return `implicit ${key} = world level ${w.L} tile (${w.xw}, ${w.zw})`;
  };
  const where = tree.subtreeUrl(0, 0, 0);
  for (const key of expected.content) must(seenContent.has(key), where, 'layout (export): every requested tile has content available', () => `${describe(key)} has no content bit`);
  for (const key of seenContent) must(expected.content.has(key), where, 'layout (export): only requested tiles have content', () => `${describe(key)} has content but was not requested`);
  for (const key of expected.tiles) must(seenTiles.has(key), where, 'layout (export): requested tiles and their ancestors are available', () => `${describe(key)} is not available`);
  for (const key of seenTiles) must(expected.tiles.has(key), where, 'layout (export): only requested tiles and their ancestors are available', () => `${describe(key)} is available`);
  for (const key of seenContent) {
    const [d, x, y] = key.split('/').map(Number);
    const url = tree.contentUrl(d, x, y);
    const r = await fetchBytes(url);
    must(r.status === 200, url, 'IT Content Availability + core URIs: available content resolves (HTTP 200)', `HTTP ${r.status}`);
    parseGlb(r.bytes, url);
  }
  summary.export = { availableTiles: seenTiles.size, contentTiles: seenContent.size };
  return [...seenContent].map((key) => {
    const [d, x, y] = key.split('/').map(Number);
    return { d, x, y };
  });
}

class UsageError extends Error {}

main().catch((e) => {
  if (e instanceof RuleViolation) {
    console.log(JSON.stringify({ ok: false, url: e.url, rule: e.rule, detail: e.detail }, null, 1));
    console.error(`VIOLATION ${e.message}`);
    process.exit(1);
  }
  console.error(e instanceof UsageError ? e.message : (e.stack ?? String(e)));
  process.exit(2);
});
