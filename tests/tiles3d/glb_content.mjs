// Tile content: the binary glTF container, the Khronos validator, and where the content's
// geometry lies in the tileset frame (glTF node transforms, EXT_mesh_gpu_instancing, then the
// glTF y-up to 3D Tiles z-up rotation).
//
// "glTF" is the glTF 2.0 specification (Khronos), cited by section; "EXT" is the
// EXT_mesh_gpu_instancing extension; "core" is the 3D Tiles 1.1 specification README.adoc;
// "MESHOPT" is EXT_meshopt_compression, whose buffer views are decoded with the decoder three.js
// ships (the web viewer's own, from web/node_modules).

import { createRequire } from 'node:module';
import { must, isObject } from './rules.mjs';

const GLB_MAGIC = 0x46546c67; // "glTF" (glTF 4.4.2)
const CHUNK_JSON = 0x4e4f534a; // "JSON" (glTF 4.4.3.1)
const CHUNK_BIN = 0x004e4942; // "BIN\0"

/// Parses a GLB and checks its container rules (glTF 4.4 "Binary glTF Layout"). Returns
/// { json, bin } with bin = the BIN chunk's bytes, or null.
export function parseGlb(bytes, url) {
  must(bytes.length >= 20, url, 'glTF 4.4.2: a GLB has a 12-byte header and a JSON chunk', `${bytes.length} bytes`);
  const dv = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  // glTF 4.4.2: magic 0x46546C67, version 2, length = the total length in bytes.
  must(dv.getUint32(0, true) === GLB_MAGIC, url, 'glTF 4.4.2: magic is 0x46546C67 ("glTF")', `got 0x${dv.getUint32(0, true).toString(16)}`);
  must(dv.getUint32(4, true) === 2, url, 'glTF 4.4.2: GLB version 2', `got ${dv.getUint32(4, true)}`);
  must(dv.getUint32(8, true) === bytes.length, url, 'glTF 4.4.2: header length equals the file size', `header ${dv.getUint32(8, true)}, body ${bytes.length}`);

  let json = null;
  let bin = null;
  let offset = 12;
  let index = 0;
  while (offset < bytes.length) {
    must(offset + 8 <= bytes.length, url, 'glTF 4.4.3: a chunk has an 8-byte header', `chunk ${index} header at ${offset} runs past ${bytes.length}`);
    const length = dv.getUint32(offset, true);
    const type = dv.getUint32(offset + 4, true);
    const start = offset + 8;
    // glTF 4.4.3: the start and the end of each chunk must be aligned to a 4-byte boundary.
    must(length % 4 === 0, url, 'glTF 4.4.3: each chunk ends on a 4-byte boundary', `chunk ${index} length ${length}`);
    must(start + length <= bytes.length, url, 'glTF 4.4.3: a chunk lies inside the file', `chunk ${index} ends at ${start + length} > ${bytes.length}`);
    const data = bytes.subarray(start, start + length);
    if (index === 0) {
      // glTF 4.4.3.1: the first chunk is JSON (exactly one).
      must(type === CHUNK_JSON, url, 'glTF 4.4.3.1: the first chunk is the JSON chunk', `type 0x${type.toString(16)}`);
      // glTF 4.4.3.2: the JSON chunk is padded with trailing spaces (0x20).
      let end = data.length;
      while (end > 0 && data[end - 1] === 0x20) end--;
      try {
        const text = new TextDecoder('utf-8', { fatal: true }).decode(data.subarray(0, end));
        json = JSON.parse(text);
      } catch (e) {
        must(false, url, 'glTF 4.4.3.2: the JSON chunk is UTF-8 JSON padded with spaces (0x20)', e.message);
      }
      must(isObject(json), url, 'glTF 4.4.3.2: the JSON chunk holds a glTF object', typeof json);
    } else if (type === CHUNK_BIN) {
      // glTF 4.4.3.1: BIN is the second chunk, zero or one of it.
      must(index === 1, url, 'glTF 4.4.3.1: at most one BIN chunk, and it is the second chunk', `BIN as chunk ${index}`);
      bin = data;
    } else {
      must(type !== CHUNK_JSON, url, 'glTF 4.4.3.1: exactly one JSON chunk', `JSON again as chunk ${index}`);
      // glTF 4.4.3.1: chunks of unknown types are ignored by clients, so they are allowed.
    }
    offset = start + length;
    index++;
  }
  must(offset === bytes.length, url, 'glTF 4.4: the chunks end exactly at the file length', `end ${offset}, length ${bytes.length}`);
  if (bin) {
    const b0 = json.buffers?.[0];
    // glTF 3.6.1.2 (GLB-stored buffer): the BIN chunk is buffers[0], which has no uri, and the
    // chunk may be up to 3 bytes longer than buffer.byteLength; 4.4.3.3: padded with zeros.
    must(isObject(b0) && !('uri' in b0), url, 'glTF 3.6.1.2: with a BIN chunk, buffers[0] has no uri', JSON.stringify(b0));
    must(b0.byteLength <= bin.length && bin.length - b0.byteLength <= 3, url,
      'glTF 3.6.1.2: the BIN chunk is buffers[0].byteLength bytes plus at most 3 bytes of padding', `chunk ${bin.length}, byteLength ${b0.byteLength}`);
    for (let i = b0.byteLength; i < bin.length; i++) {
      must(bin[i] === 0, url, 'glTF 4.4.3.3: the BIN chunk is padded with zeros', `padding byte ${i} is 0x${bin[i].toString(16)}`);
    }
  }
  return { json, bin };
}

/// The bytes of every buffer view that EXT_meshopt_compression stores compressed, decoded
/// (MESHOPT: mode, filter, count and byteStride from the extension, the data in buffers[0]);
/// null for the views stored plainly. For readAccessor and contentBoundsInTilesetFrame.
export async function decodeMeshoptViews(gltf, bin, url) {
  const views = gltf.bufferViews ?? [];
  if (!views.some((v) => v.extensions?.EXT_meshopt_compression)) return views.map(() => null);
  const { MeshoptDecoder } = await import('../../web/node_modules/three/examples/jsm/libs/meshopt_decoder.module.js');
  await MeshoptDecoder.ready;
  return views.map((v, i) => {
    const e = v.extensions?.EXT_meshopt_compression;
    if (!e) return null;
    // MESHOPT: the fallback buffer has no data; the extension's buffer holds the encoded bytes.
    must(e.buffer === 0 && bin, url, 'checker scope: meshopt data is in the GLB BIN chunk', JSON.stringify(e));
    must(e.count * e.byteStride === v.byteLength, url, 'MESHOPT: count x byteStride is the view\'s byteLength', `view ${i}: ${e.count} x ${e.byteStride} vs ${v.byteLength}`);
    const fallback = gltf.buffers?.[v.buffer];
    must(fallback?.extensions?.EXT_meshopt_compression?.fallback === true && !('uri' in fallback), url,
      'MESHOPT: the view reads from a fallback buffer without data', JSON.stringify(fallback));
    const out = new Uint8Array(e.count * e.byteStride);
    const source = bin.subarray(e.byteOffset ?? 0, (e.byteOffset ?? 0) + e.byteLength);
    try {
      MeshoptDecoder.decodeGltfBuffer(out, e.count, e.byteStride, source, e.mode, e.filter ?? 'NONE');
    } catch (err) {
      must(false, url, 'MESHOPT: every compressed view decodes', `view ${i} (${e.mode} ${e.filter ?? 'NONE'}): ${err.message}`);
    }
    return out;
  });
}

// ---------------------------------------------------------------------------------------------
// The Khronos validator, from the project's one install in tests/gltf/node_modules.
// ---------------------------------------------------------------------------------------------

let validatorModule = null;
export function loadValidator() {
  if (!validatorModule) validatorModule = createRequire(import.meta.url)('../gltf/node_modules/gltf-validator');
  return validatorModule;
}

/// Runs the Khronos glTF validator on the GLB bytes; returns its issue counts and the first
/// error messages.
export async function validateGlb(bytes) {
  const report = await loadValidator().validateBytes(new Uint8Array(bytes), { maxIssues: 50 });
  const i = report.issues;
  return {
    errors: i.numErrors,
    warnings: i.numWarnings,
    infos: i.numInfos,
    hints: i.numHints,
    messages: i.messages.filter((m) => m.severity <= 1).slice(0, 8).map((m) => `${m.severity === 0 ? 'error' : 'warning'} ${m.code} ${m.pointer ?? ''}: ${m.message}`),
    warningCodes: [...new Set(i.messages.filter((m) => m.severity === 1).map((m) => m.code))],
    infoCodes: [...new Set(i.messages.filter((m) => m.severity === 2).map((m) => m.code))],
  };
}

// ---------------------------------------------------------------------------------------------
// Reading accessors and placing the content.
// ---------------------------------------------------------------------------------------------

const COMPONENTS = { SCALAR: 1, VEC2: 2, VEC3: 3, VEC4: 4, MAT4: 16 };
// glTF 3.6.2.2 (accessor data types): component types and, for normalized integers, how they map to floats.
const COMPONENT_READERS = {
  5120: { size: 1, read: (dv, o) => dv.getInt8(o), norm: (v) => Math.max(v / 127, -1) },
  5121: { size: 1, read: (dv, o) => dv.getUint8(o), norm: (v) => v / 255 },
  5122: { size: 2, read: (dv, o) => dv.getInt16(o, true), norm: (v) => Math.max(v / 32767, -1) },
  5123: { size: 2, read: (dv, o) => dv.getUint16(o, true), norm: (v) => v / 65535 },
  5125: { size: 4, read: (dv, o) => dv.getUint32(o, true), norm: (v) => v },
  5126: { size: 4, read: (dv, o) => dv.getFloat32(o, true), norm: (v) => v },
};

/// The values of accessor `index` as an array of `count` arrays, read from the BIN chunk (or
/// from `decoded[view]`, a meshopt view decodeMeshoptViews decoded). Sparse accessors and
/// external buffers are out of this checker's scope and say so.
export function readAccessor(gltf, bin, index, url, decoded = []) {
  const a = gltf.accessors?.[index];
  must(isObject(a), url, 'glTF 3.6.2: an accessor index resolves', `accessor ${index}`);
  const n = COMPONENTS[a.type];
  const reader = COMPONENT_READERS[a.componentType];
  must(n && reader, url, 'glTF 3.6.2.2: accessor type and componentType are known', `${a.type} ${a.componentType}`);
  must(!a.sparse, url, 'checker scope: instance accessors are not sparse', `accessor ${index} is sparse`);
  const out = [];
  if (a.bufferView === undefined) {
    for (let i = 0; i < a.count; i++) out.push(new Array(n).fill(0)); // glTF 3.6.2.1: no bufferView = zeros
    return out;
  }
  const view = gltf.bufferViews?.[a.bufferView];
  const plain = decoded[a.bufferView];
  must(isObject(view) && (plain || (view.buffer === 0 && bin)), url, 'checker scope: accessor data is in the GLB BIN chunk', JSON.stringify(view));
  const data = plain ?? bin;
  const stride = view.byteStride ?? n * reader.size;
  const base = (plain ? 0 : view.byteOffset ?? 0) + (a.byteOffset ?? 0);
  const last = base + (a.count - 1) * stride + n * reader.size;
  must(last <= (plain ? 0 : view.byteOffset ?? 0) + view.byteLength && last <= data.length, url, 'glTF 3.6.2.4: accessor data fits its bufferView',
    `accessor ${index} ends at ${last}, view ends at ${(view.byteOffset ?? 0) + view.byteLength}`);
  const dv = new DataView(data.buffer, data.byteOffset, data.byteLength);
  for (let i = 0; i < a.count; i++) {
    const e = [];
    for (let k = 0; k < n; k++) {
      const v = reader.read(dv, base + i * stride + k * reader.size);
      e.push(a.normalized ? reader.norm(v) : v);
    }
    out.push(e);
  }
  return out;
}

// Column-major 4x4 matrices, as glTF stores them (glTF 3.5.3).
const IDENTITY = [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1];
function multiply(a, b) {
  const out = new Array(16).fill(0);
  for (let col = 0; col < 4; col++) {
    for (let row = 0; row < 4; row++) {
      let s = 0;
      for (let k = 0; k < 4; k++) s += a[k * 4 + row] * b[col * 4 + k];
      out[col * 4 + row] = s;
    }
  }
  return out;
}
/// T * R * S from translation, unit quaternion xyzw and scale (glTF 3.5.3, EXT "Transformation
/// Order": instances use the same order).
export function composeTrs(t = [0, 0, 0], q = [0, 0, 0, 1], s = [1, 1, 1]) {
  const [x, y, z, w] = q;
  const r = [
    1 - 2 * (y * y + z * z), 2 * (x * y + z * w), 2 * (x * z - y * w),
    2 * (x * y - z * w), 1 - 2 * (x * x + z * z), 2 * (y * z + x * w),
    2 * (x * z + y * w), 2 * (y * z - x * w), 1 - 2 * (x * x + y * y),
  ];
  return [
    r[0] * s[0], r[1] * s[0], r[2] * s[0], 0,
    r[3] * s[1], r[4] * s[1], r[5] * s[1], 0,
    r[6] * s[2], r[7] * s[2], r[8] * s[2], 0,
    t[0], t[1], t[2], 1,
  ];
}
const transformPoint = (m, p) => [0, 1, 2].map((r) => m[r] * p[0] + m[4 + r] * p[1] + m[8 + r] * p[2] + m[12 + r]);
const nodeMatrix = (node) => (node.matrix ? node.matrix : composeTrs(node.translation, node.rotation, node.scale));

/// core "y-up to z-up": glTF content is rotated about x by pi/2 at runtime,
/// i.e. (x, y, z) -> (x, -z, y).
export const yUpToZUp = (p) => [p[0], -p[2], p[1]];

/// Every drawn primitive's bounds in the tileset frame: the POSITION accessor's min/max box
/// corners, through (per instance, for EXT_mesh_gpu_instancing nodes) the instance transform,
/// the node's world transform, and the y-up to z-up rotation. Returns one entry per primitive
/// (per instanced node: the union over its instances), each { label, min, max }.
export function contentBoundsInTilesetFrame(gltf, bin, url, decoded = []) {
  const parts = [];
  const sceneIndex = gltf.scene ?? 0;
  const roots = gltf.scenes?.[sceneIndex]?.nodes ?? [];
  const visit = (nodeIndex, parentMatrix, depth) => {
    must(depth < 64, url, 'glTF 3.5.2: the node hierarchy is a forest (no cycles)', `depth ${depth} at node ${nodeIndex}`);
    const node = gltf.nodes?.[nodeIndex];
    must(isObject(node), url, 'glTF 3.5: a node index resolves', `node ${nodeIndex}`);
    const world = multiply(parentMatrix, nodeMatrix(node));
    if (node.mesh !== undefined) {
      const instancing = node.extensions?.EXT_mesh_gpu_instancing?.attributes;
      let instances = [IDENTITY];
      if (instancing) {
        // The pinned validator (2.0.0-dev.3.10) does not know EXT_mesh_gpu_instancing (it reports
        // UNSUPPORTED_EXTENSION and leaves these accessors unchecked), so the extension's own
        // table is checked here: TRANSLATION VEC3 float, ROTATION VEC4 float or normalized
        // byte/short, SCALE VEC3 float.
        const allowed = { TRANSLATION: ['VEC3', [5126]], ROTATION: ['VEC4', [5126, 5120, 5122]], SCALE: ['VEC3', [5126]] };
        for (const [name, [type, types]] of Object.entries(allowed)) {
          const a = instancing[name] !== undefined ? gltf.accessors?.[instancing[name]] : null;
          if (!a) continue;
          must(a.type === type && types.includes(a.componentType) && (a.componentType === 5126 || a.normalized === true), url,
            `EXT_mesh_gpu_instancing: ${name} is ${type} of ${types.join('/')}${name === 'ROTATION' ? ' (integers normalized)' : ''}`,
            `node ${nodeIndex}: ${a.type} ${a.componentType} normalized ${a.normalized}`);
        }
        const read = (name) => (instancing[name] !== undefined ? readAccessor(gltf, bin, instancing[name], url, decoded) : null);
        const t = read('TRANSLATION');
        const r = read('ROTATION');
        const s = read('SCALE');
        const counts = [t, r, s].filter(Boolean).map((x) => x.length);
        // EXT: all attribute accessors of a node have the same count.
        must(counts.every((c) => c === counts[0]), url, 'EXT_mesh_gpu_instancing: all instance attribute accessors have the same count', `counts ${counts}`);
        instances = [];
        for (let i = 0; i < (counts[0] ?? 0); i++) {
          const values = [...(t?.[i] ?? []), ...(r?.[i] ?? []), ...(s?.[i] ?? [])];
          must(values.every(Number.isFinite), url, 'EXT_mesh_gpu_instancing: instance transforms are finite', () => `node ${nodeIndex} instance ${i}: ${values}`);
          // A rotation quaternion is a unit quaternion (glTF 3.5.3 for nodes; the extension uses
          // the same TRS); a non-unit one would also scale and shear the instance. 1e-3 allows
          // for normalized-integer quantisation.
          if (r) must(Math.abs(Math.hypot(...r[i]) - 1) < 1e-3, url, 'EXT_mesh_gpu_instancing: ROTATION is a unit quaternion', () => `node ${nodeIndex} instance ${i}: ${r[i]}`);
          instances.push(composeTrs(t?.[i], r?.[i], s?.[i]));
        }
      }
      const mesh = gltf.meshes?.[node.mesh];
      must(isObject(mesh), url, 'glTF 3.7: a mesh index resolves', `mesh ${node.mesh}`);
      mesh.primitives.forEach((prim, pi) => {
        const posIndex = prim.attributes?.POSITION;
        if (posIndex === undefined) return;
        const acc = gltf.accessors[posIndex];
        // glTF 3.7.2.1: POSITION accessors must have min and max.
        must(Array.isArray(acc?.min) && Array.isArray(acc?.max), url, 'glTF 3.7.2.1: POSITION accessor has min and max', `accessor ${posIndex}`);
        const corners = [];
        for (let c = 0; c < 8; c++) corners.push([c & 1 ? acc.max[0] : acc.min[0], c & 2 ? acc.max[1] : acc.min[1], c & 4 ? acc.max[2] : acc.min[2]]);
        const min = [Infinity, Infinity, Infinity];
        const max = [-Infinity, -Infinity, -Infinity];
        for (const inst of instances) {
          const m = multiply(world, inst);
          for (const corner of corners) {
            const p = yUpToZUp(transformPoint(m, corner));
            for (let k = 0; k < 3; k++) { min[k] = Math.min(min[k], p[k]); max[k] = Math.max(max[k], p[k]); }
          }
        }
        if (instances.length > 0) {
          const what = instancing ? `${instances.length} instances of ` : '';
          parts.push({ label: `node ${nodeIndex} (${node.name ?? ''}) ${what}mesh ${node.mesh} (${mesh.name ?? ''}) primitive ${pi}`, min, max, instanced: !!instancing });
        }
      });
    }
    for (const child of node.children ?? []) visit(child, world, depth + 1);
  };
  for (const r of roots) visit(r, IDENTITY, 0);
  return parts;
}
