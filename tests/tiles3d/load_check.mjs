#!/usr/bin/env node
// Many clients at once against `patchwork serve`: the answers stay correct under load.
//
//   node load_check.mjs BASE_URL [--clients 64] [--requests-per-client 8] [--tiles-list FILE]
//        [--seed S] [--max-retries 60] [--timeout-s 120]
//
// Each client has its own keep-alive agent (one connection) and walks its own shuffle of one
// shared URL set, so the same tile is often requested by several clients at the same moment.
// The set is --tiles-list (one path or URL a line, relative to BASE_URL) or, by default,
// tileset.json, the root subtree and the tiles under the camera at every depth plus their
// neighbours at the two deepest depths. Asserted (layout: 200, or 503 + Retry-After when the
// generation queue is full):
//   - every response is 200 or 503; a 503 carries Retry-After, and is retried after it;
//   - no connection error, no truncated body (Content-Length, and the GLB / subtree header's
//     own length field);
//   - every 200 body of a URL is byte-identical (sha256) to the others and has the same ETag.
// Prints JSON: requests, 200s, 503s, tiles/s, p50/p99 latency of the 200s. Exit 1 on a
// violation (the first few are printed), 2 on a usage or setup error.

import http from 'node:http';
import fs from 'node:fs';
import { createHash } from 'node:crypto';
import { parseArgs, intOption, seededRandom, shuffle } from './rules.mjs';
import { ImplicitTree, rootBoxFrame } from './implicit_tiling.mjs';
import { yUpToZUp } from './glb_content.mjs';

const violations = [];
function violation(url, what) {
  violations.push({ url, what });
  if (violations.length <= 10) console.error(`VIOLATION ${url}: ${what}`);
}

/// One GET over `agent`; resolves { status, headers, body, ms, reused } or { error, reused }.
function get(url, agent, timeoutMs) {
  return new Promise((resolve) => {
    const t0 = performance.now();
    let responded = false;
    const req = http.get(url, { agent, timeout: timeoutMs }, (res) => {
      responded = true;
      const chunks = [];
      res.on('data', (c) => chunks.push(c));
      res.on('end', () => {
        if (!res.complete) resolve({ error: 'response ended before its body was complete', reused: req.reusedSocket });
        else resolve({ status: res.statusCode, headers: res.headers, body: Buffer.concat(chunks), ms: performance.now() - t0, reused: req.reusedSocket });
      });
      res.on('aborted', () => resolve({ error: 'response aborted', reused: req.reusedSocket, partial: true }));
      res.on('error', (e) => resolve({ error: `response error ${e.code ?? e.message}`, reused: req.reusedSocket, partial: true }));
    });
    req.on('timeout', () => { req.destroy(new Error(`no answer in ${timeoutMs} ms`)); });
    req.on('error', (e) => resolve({ error: `request error ${e.code ?? e.message}`, reused: req.reusedSocket, beforeResponse: !responded }));
  });
}

/// RFC 9110 10.2.3: Retry-After is delay-seconds or an HTTP-date; returns seconds or null.
function retryAfterSeconds(value) {
  if (value === undefined) return null;
  if (/^\d+$/.test(value.trim())) return Number(value.trim());
  const t = Date.parse(value);
  return Number.isNaN(t) ? null : Math.max(0, (t - Date.now()) / 1000);
}

/// A body's own idea of its length, for the formats we serve: the GLB header's length
/// (glTF 4.4.2) or 24 + JSON + binary lengths of a subtree (3D Tiles IT binary format).
function declaredLength(url, body) {
  if (url.endsWith('.glb') && body.length >= 12) return body.readUInt32LE(8);
  if (url.endsWith('.subtree') && body.length >= 24) return Number(24n + body.readBigUInt64LE(8) + body.readBigUInt64LE(16));
  return null;
}

async function defaultUrlSet(base, timeoutMs) {
  const tilesetUrl = new URL('tileset.json', base).href;
  const fetchBytes = async (url) => {
    for (let attempt = 0; ; attempt++) {
      const r = await fetch(url, { signal: AbortSignal.timeout(timeoutMs) });
      const bytes = new Uint8Array(await r.arrayBuffer());
      if (r.status !== 503 || attempt >= 30) return { status: r.status, bytes };
      await new Promise((res) => setTimeout(res, 1000)); // setup only: the checks proper come later
    }
  };
  const ts = await fetchBytes(tilesetUrl);
  if (ts.status !== 200) throw new Error(`GET ${tilesetUrl}: HTTP ${ts.status}`);
  const tileset = JSON.parse(new TextDecoder().decode(ts.bytes));
  const tree = new ImplicitTree(tilesetUrl, tileset, fetchBytes, { maxSubtrees: 64 });
  const frame = rootBoxFrame(tileset.root.boundingVolume.box);
  const cam = tileset.asset.extras?.patchwork?.camera?.position ?? [0, 0, 0];
  const s = frame.toNormalised(yUpToZUp(cam)).map((e) => Math.max(-1, Math.min(1, e)));
  const urls = [tilesetUrl, tree.subtreeUrl(0, 0, 0)];
  const deepest = tree.availableLevels - 1;
  for (let d = 1; d <= deepest; d++) {
    const n = 2 ** d;
    const cx = Math.min(n - 1, Math.floor(((s[0] + 1) / 2) * n));
    const cy = Math.min(n - 1, Math.floor(((s[1] + 1) / 2) * n));
    const ring = d >= deepest - 1 ? 1 : 0; // 3x3 at the two deepest depths
    for (let x = cx - ring; x <= cx + ring; x++) {
      for (let y = cy - ring; y <= cy + ring; y++) {
        const a = await tree.availability(d, x, y);
        if (a.content) urls.push(tree.contentUrl(d, x, y));
      }
    }
  }
  return urls;
}

async function main() {
  const { options, positional } = parseArgs(process.argv.slice(2));
  if (positional.length !== 1) throw new Error('usage: node load_check.mjs BASE_URL [--clients 64] [--requests-per-client 8] [--tiles-list FILE] [--seed S] [--max-retries 60] [--timeout-s 120]');
  const base = positional[0].endsWith('/') ? positional[0] : `${positional[0]}/`;
  const clients = intOption(options, 'clients', 64);
  const perClient = intOption(options, 'requests-per-client', 8);
  const maxRetries = intOption(options, 'max-retries', 60, 0);
  const timeoutMs = intOption(options, 'timeout-s', 120) * 1000;
  const random = seededRandom(intOption(options, 'seed', 1, 0));

  const urls = options['tiles-list']
    ? fs.readFileSync(options['tiles-list'], 'utf8').split('\n').map((l) => l.trim()).filter(Boolean).map((l) => new URL(l, base).href)
    : await defaultUrlSet(base, timeoutMs);
  if (urls.length === 0) throw new Error('no URLs to request');

  const first = new Map(); // url -> { sha, etag, from }
  const latencies = [];
  const counts = { requests: 0, ok200: 0, busy503: 0, tiles200: 0, retriesAfter503: 0, reusedSocketRetries: 0 };

  async function client(id) {
    const agent = new http.Agent({ keepAlive: true, maxSockets: 1 });
    // Each client requests perClient URLs: a shuffled pass over the set, repeated as needed.
    const mine = [];
    while (mine.length < perClient) mine.push(...shuffle([...urls], random));
    for (const url of mine.slice(0, perClient)) {
      let busy = 0;
      let resets = 0;
      for (;;) {
        counts.requests++;
        const r = await get(url, agent, timeoutMs);
        if (r.error) {
          // A keep-alive connection the server closed while idle can race with the next
          // request; RFC 9112 9.3.1 lets a client retry an idempotent request once on a fresh
          // connection. Anything else (or twice) is a dropped connection.
          if (r.reused && r.beforeResponse && resets === 0) { resets++; counts.reusedSocketRetries++; continue; }
          violation(url, `client ${id}: ${r.error}${r.reused ? ' (on a reused connection)' : ''}`);
          break;
        }
        if (r.status === 503) {
          counts.busy503++;
          const wait = retryAfterSeconds(r.headers['retry-after']);
          if (wait === null) { violation(url, `503 without a valid Retry-After (layout: 503 + Retry-After: 1): ${JSON.stringify(r.headers['retry-after'])}`); break; }
          if (++busy > maxRetries) { violation(url, `still 503 after ${maxRetries} retries`); break; }
          counts.retriesAfter503++;
          await new Promise((res) => setTimeout(res, Math.min(wait, 10) * 1000 + random() * 100));
          continue;
        }
        if (r.status !== 200) { violation(url, `HTTP ${r.status} (only 200 and 503 are allowed): ${r.body.subarray(0, 100).toString('latin1')}`); break; }
        counts.ok200++;
        if (url.includes('/tiles/')) counts.tiles200++;
        latencies.push(r.ms);
        const cl = r.headers['content-length'];
        if (cl !== undefined && Number(cl) !== r.body.length) violation(url, `truncated: Content-Length ${cl}, received ${r.body.length}`);
        const own = declaredLength(url, r.body);
        if (own !== null && own !== r.body.length) violation(url, `truncated or padded: the body says ${own} bytes, received ${r.body.length}`);
        const sha = createHash('sha256').update(r.body).digest('hex');
        const etag = r.headers.etag;
        const seen = first.get(url);
        if (!seen) first.set(url, { sha, etag, from: id });
        else {
          if (seen.sha !== sha) violation(url, `client ${id} got different bytes (sha256 ${sha.slice(0, 16)}) than client ${seen.from} (${seen.sha.slice(0, 16)})`);
          if (seen.etag !== etag) violation(url, `client ${id} got ETag ${etag}, client ${seen.from} got ${seen.etag}`);
        }
        break;
      }
    }
    agent.destroy();
  }

  const t0 = performance.now();
  await Promise.all(Array.from({ length: clients }, (_, i) => client(i)));
  const seconds = (performance.now() - t0) / 1000;
  latencies.sort((a, b) => a - b);
  const pct = (p) => (latencies.length ? +latencies[Math.min(latencies.length - 1, Math.floor(p * latencies.length))].toFixed(1) : null);
  const summary = {
    base, clients, requestsPerClient: perClient, distinctUrls: urls.length,
    requests: counts.requests, ok200: counts.ok200, busy503: counts.busy503, retriesAfter503: counts.retriesAfter503,
    reusedSocketRetries: counts.reusedSocketRetries, seconds: +seconds.toFixed(2),
    tilesPerSecond: +(counts.tiles200 / seconds).toFixed(1), p50ms: pct(0.5), p99ms: pct(0.99),
    violations: violations.length, ok: violations.length === 0,
  };
  console.log(JSON.stringify(summary, null, 1));
  process.exit(violations.length === 0 ? 0 : 1);
}

main().catch((e) => {
  console.error(e.stack ?? String(e));
  process.exit(2);
});
