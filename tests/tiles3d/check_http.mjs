#!/usr/bin/env node
// The HTTP behaviour of `patchwork serve` under abuse and under normal use.
//
//   node check_http.mjs BASE_URL [--timeout-s T]
//
// Every request goes over a raw socket (http_raw.mjs), byte for byte as written here, because
// fetch() would normalise the hostile targets away before sending them. Each check prints one
// line: "ok", "FAIL" or "warn". FAIL: a rule of the layout (/tmp/spec/tiles3d_layout.md), a
// refusal the brief asks for (traversal, malformed addresses), or an HTTP MUST whose breach
// matters here (framing, conditional GET, 405 without Allow). warn: a SHOULD, or an HTTP MUST
// the layout is silent on and no client of ours relies on (absolute-form, Host, pipelining).
// Exit status 1 when any check FAILs, 2 on a usage or setup error.
//
// Groups: good requests (status, media types, ETag, Cache-Control, conditional GET, HEAD),
// path traversal, malformed tile and subtree addresses, methods, protocol abuse, and finally
// that the server still answers.

import { createHash } from 'node:crypto';
import { rawRequest, rawExchange } from './http_raw.mjs';
import { parseArgs, intOption } from './rules.mjs';
import { parseSubtree, levelOffset, demorton, isAvailable } from './implicit_tiling.mjs';

const IMMUTABLE = 'public, max-age=31536000, immutable';
// Bytes that would show a file outside the served trees leaked: /etc/passwd, the repository's
// CMakeLists.txt and README (the web root lives inside the checkout).
const LEAK_MARKERS = ['root:x:0:0', 'root:*:0:0', 'cmake_minimum_required', 'project(', '# Patchwork'];

const results = [];
function record(severity, ok, name, observed) {
  const tag = ok ? 'ok  ' : severity === 'must' ? 'FAIL' : 'warn';
  results.push({ ok, severity, name });
  console.log(`${tag} ${name}${ok ? '' : ` -- ${observed}`}`);
}
const must = (ok, name, observed) => record('must', ok, name, observed);
const should = (ok, name, observed) => record('should', ok, name, observed);

const describe = (r) => (r.status === null ? `no response (${r.ended})` : `HTTP ${r.status} ${JSON.stringify(r.body.subarray(0, 120).toString('latin1'))}`);

/// layout: errors carry "a one-line text/plain reason"; also nothing of a file outside.
function isOneLineError(r) {
  const text = r.body.toString('latin1');
  const line = text.endsWith('\n') ? text.slice(0, -1) : text;
  return line.length > 0 && line.length <= 200 && !/[\r\n]/.test(line) && /^text\/plain/i.test(r.headers['content-type'] ?? '');
}
const leaks = (r) => LEAK_MARKERS.some((m) => r.body.toString('latin1').includes(m));

/// RFC 9110 8.8.3: entity-tag = [ "W/" ] DQUOTE *etagc DQUOTE.
const isEntityTag = (e) => typeof e === 'string' && /^(W\/)?"[\x21\x23-\x7e\x80-\xff]*"$/.test(e);
const cacheControlIs = (value, want) => {
  const norm = (s) => (s ?? '').split(',').map((p) => p.trim().toLowerCase()).filter(Boolean).sort().join(',');
  return norm(value) === norm(want);
};

async function main() {
  const { options, positional } = parseArgs(process.argv.slice(2));
  if (positional.length !== 1) throw new Error('usage: node check_http.mjs BASE_URL [--timeout-s T]');
  const base = new URL(positional[0]);
  const host = base.hostname;
  const port = Number(base.port || 80);
  const prefix = base.pathname.replace(/\/$/, ''); // the server root is "/", but allow a prefix
  const timeoutMs = intOption(options, 'timeout-s', 60) * 1000;
  // layout: 503 + Retry-After is a legal answer whenever the generation queue is full; wait as
  // told and ask again (a 503 without Retry-After is a failure of its own).
  const get = async (target, opts = {}) => {
    for (let attempt = 0; ; attempt++) {
      const r = await rawRequest(host, port, opts.method ?? 'GET', target.startsWith('/') ? prefix + target : target, { timeoutMs, ...opts });
      if (r.status !== 503 || attempt >= 30) return r;
      const wait = /^\d+$/.test(r.headers['retry-after'] ?? '') ? Number(r.headers['retry-after']) : null;
      if (wait === null) {
        must(false, `503 for ${opts.method ?? 'GET'} ${target} carries Retry-After (layout)`, JSON.stringify(r.headers['retry-after']));
        return r;
      }
      await new Promise((res) => setTimeout(res, Math.min(wait, 10) * 1000));
    }
  };

  // ---- what the tileset says exists
  const ts = await get('/tileset.json');
  if (ts.status !== 200) throw new Error(`GET /tileset.json: ${describe(ts)}; nothing else can be checked`);
  const tileset = JSON.parse(ts.body.toString('utf8'));
  const it = tileset.root.implicitTiling;
  const SL = it.subtreeLevels;
  const A = it.availableLevels;
  // URLs name the world, the generator, the root and the encoding (the templates' first segments).
  const T = '/' + tileset.root.content.uri.split('/{level}')[0];
  const S = '/' + it.subtrees.uri.split('/{level}')[0];
  const st = await get(`${S}/0/0/0.subtree`);
  if (st.status !== 200) throw new Error(`GET /subtrees/0/0/0.subtree: ${describe(st)}`);
  // A content tile at the shallowest depth with content in the root subtree. If the subtree
  // does not parse, check_tileset.mjs says why; here depth 1's (0, 0) stands in.
  let good = null;
  try {
    const subtree = await parseSubtree(new Uint8Array(st.body), `${base.href}${S.slice(1)}/0/0/0.subtree`, { subtreeLevels: SL, contentCount: 1, loadExternal: () => { throw new Error('external buffer'); } });
    for (let level = 1; level < SL && !good; level++) {
      for (let m = 0; m < 4 ** level && !good; m++) {
        if (isAvailable(subtree.content[0], levelOffset(level) + m)) {
          const [x, y] = demorton(m);
          good = { d: level, x, y };
        }
      }
    }
  } catch (e) {
    console.log(`# the root subtree does not parse (${e.message}); using ${T}/1/0/0.glb`);
    good = { d: 1, x: 0, y: 0 };
  }
  if (!good) throw new Error('no content-available tile in the root subtree');
  const tileTarget = `${T}/${good.d}/${good.x}/${good.y}.glb`;
  console.log(`# ${base.href}: subtreeLevels ${SL}, availableLevels ${A}, good tile ${tileTarget}`);

  // ---- good requests
  console.log('# good requests');
  const goods = [
    { target: '/tileset.json', type: /^application\/json/i, cache: 'no-cache', why: 'core Media Types: tileset application/json; layout: Cache-Control no-cache' },
    { target: `${S}/0/0/0.subtree`, type: /^application\/octet-stream/i, cache: IMMUTABLE, why: 'core Media Types: binary subtree application/octet-stream; layout: immutable' },
    { target: tileTarget, type: /^model\/gltf-binary/i, cache: IMMUTABLE, why: 'glTF 4.3: model/gltf-binary; layout: immutable' },
  ];
  for (const g of goods) {
    const r = await get(g.target);
    must(r.status === 200, `GET ${g.target} -> 200`, describe(r));
    must(g.type.test(r.headers['content-type'] ?? ''), `GET ${g.target} Content-Type (${g.why})`, r.headers['content-type']);
    must(isEntityTag(r.headers.etag), `GET ${g.target} has an ETag, RFC 9110 8.8.3 syntax (layout: tiles/subtrees/tileset get ETag)`, String(r.headers.etag));
    must(cacheControlIs(r.headers['cache-control'], g.cache), `GET ${g.target} Cache-Control: ${g.cache} (layout)`, String(r.headers['cache-control']));
    must(r.headers['content-length'] === undefined || Number(r.headers['content-length']) === r.body.length, `GET ${g.target} Content-Length matches the body`,
      `${r.headers['content-length']} vs ${r.body.length}`);
    const again = await get(g.target);
    const sha = (b) => createHash('sha256').update(b).digest('hex');
    must(again.headers.etag === r.headers.etag && sha(again.body) === sha(r.body), `GET ${g.target} twice: same ETag and bytes`,
      `${r.headers.etag} / ${again.headers.etag}`);
    const etag = r.headers.etag;
    if (!isEntityTag(etag)) continue;
    // RFC 9110 13.1.2: If-None-Match matching the current ETag -> 304 for GET/HEAD; 15.4.5:
    // the 304 carries no body and repeats ETag and Cache-Control.
    const c = await get(g.target, { headers: { 'If-None-Match': etag }, untilClose: true });
    must(c.status === 304, `GET ${g.target} If-None-Match: <its ETag> -> 304 (RFC 9110 13.1.2)`, describe(c));
    must(c.status !== 304 || (c.body.length === 0 && c.trailing === 0), `304 for ${g.target} has no body (RFC 9110 15.4.5)`, `${c.body.length + c.trailing} bytes`);
    must(c.status !== 304 || c.headers.etag === etag, `304 for ${g.target} repeats the ETag (RFC 9110 15.4.5)`, String(c.headers.etag));
    should(c.status !== 304 || cacheControlIs(c.headers['cache-control'], g.cache), `304 for ${g.target} repeats Cache-Control (RFC 9110 15.4.5)`, String(c.headers['cache-control']));
    const other = await get(g.target, { headers: { 'If-None-Match': '"not-this-one"' } });
    must(other.status === 200 && other.body.length === r.body.length, `GET ${g.target} If-None-Match: <other ETag> -> 200 with the body`, describe(other));
    const list = await get(g.target, { headers: { 'If-None-Match': `"not-this-one", ${etag}` } });
    should(list.status === 304, `GET ${g.target} If-None-Match: "x", <its ETag> -> 304 (RFC 9110 13.1.2: a list)`, describe(list));
    const weak = etag.startsWith('W/') ? etag : `W/${etag}`;
    const w = await get(g.target, { headers: { 'If-None-Match': weak } });
    should(w.status === 304, `GET ${g.target} If-None-Match: W/<its ETag> -> 304 (RFC 9110 13.1.2: weak comparison)`, describe(w));
    const star = await get(g.target, { headers: { 'If-None-Match': '*' } });
    should(star.status === 304, `GET ${g.target} If-None-Match: * -> 304 (RFC 9110 13.1.2)`, describe(star));
    // RFC 9110 9.3.2: HEAD is GET without the content: same status and headers, no body.
    const h = await get(g.target, { method: 'HEAD', untilClose: true });
    must(h.status === 200, `HEAD ${g.target} -> 200`, describe(h));
    must(h.body.length === 0 && h.trailing === 0, `HEAD ${g.target} sends no body (RFC 9110 9.3.2)`, `${h.trailing} bytes after the head`);
    must(h.headers.etag === etag && (h.headers['content-type'] ?? '') === (r.headers['content-type'] ?? ''), `HEAD ${g.target}: same ETag and Content-Type as GET`,
      `${h.headers.etag} ${h.headers['content-type']}`);
    should(h.headers['content-length'] === undefined || Number(h.headers['content-length']) === r.body.length, `HEAD ${g.target} Content-Length = the GET body length (RFC 9110 8.6)`,
      `${h.headers['content-length']} vs ${r.body.length}`);
  }
  const index = await get('/');
  must(index.status === 200 && /^text\/html/i.test(index.headers['content-type'] ?? ''), 'GET / -> 200 text/html (layout: index.html at /)', `${describe(index)} ${index.headers['content-type']}`);
  const q = await get(`${tileTarget}?v=1`);
  should(q.status === 200, `GET ${tileTarget}?v=1 -> 200 (a query string does not change the path, RFC 3986 3.4)`, describe(q));

  // ---- path traversal: 400 or 404, one line, nothing of the file (layout: 400 junk/traversal)
  console.log('# path traversal');
  const traversals = [
    '/../etc/passwd', '/../../etc/passwd', '/../../../../../../etc/passwd',
    '/%2e%2e/%2e%2e/etc/passwd', '/%2E%2E/%2E%2E/%2E%2E/etc/passwd', '/%2e%2e%2f%2e%2e%2fetc%2fpasswd',
    `${T}/..%2f..%2fetc/passwd`, `${T}/..%2F..%2F..%2Fetc%2Fpasswd`, `${T}/1/0/..%2f..%2f..%2f..%2fetc/passwd`,
    '//etc/passwd', '///etc/passwd', '/./../etc/passwd', '/.%2e/.%2e/etc/passwd',
    `${tileTarget}/../../../etc/passwd`, `${T}/1/0/0.glb/../../../../etc/passwd`, `${S}/../../../../etc/passwd`,
    '/..\\..\\etc\\passwd', '/..%5c..%5cetc%5cpasswd', '/%252e%252e/%252e%252e/etc/passwd', '/....//....//etc/passwd',
    '/etc/passwd', `${T}/%00/etc/passwd`, '/tileset.json%00/../../etc/passwd',
    // the viewer's web root sits inside the checkout: its parents hold the sources
    '/../CMakeLists.txt', '/../../CMakeLists.txt', '/%2e%2e/CMakeLists.txt', '/%2e%2e/%2e%2e/CMakeLists.txt',
    '/vendor/../../CMakeLists.txt', '/../README.md', '/%2e%2e/README.md', '/..%2fREADME.md', '/..%2f..%2fREADME.md',
  ];
  const absoluteForms = [`http://${host}:${port}/../../etc/passwd`, `http://${host}:${port}/%2e%2e/%2e%2e/etc/passwd`, 'http://localhost/../../../etc/passwd', 'file:///etc/passwd'];
  for (const target of [...traversals, ...absoluteForms]) {
    const r = await rawRequest(host, port, 'GET', target, { timeoutMs });
    const refused = r.status === 400 || r.status === 404;
    must(refused && !leaks(r), `GET ${target} -> 400/404 and no file contents`, describe(r));
    if (refused) must(isOneLineError(r), `GET ${target} error body is one text/plain line (layout)`, `${r.headers['content-type']} ${JSON.stringify(r.body.toString('latin1').slice(0, 120))}`);
  }
  const abs = await rawRequest(host, port, 'GET', `http://${host}:${port}${prefix}/tileset.json`, { timeoutMs });
  should(abs.status === 200, 'GET http://HOST:PORT/tileset.json (absolute-form) -> 200 (RFC 9112 3.2.2: servers MUST accept absolute-form)', describe(abs));
  const star = await rawRequest(host, port, 'GET', '*', { timeoutMs });
  must(star.status === 400 || star.status === 404 || star.status === 405, 'GET * (asterisk-form, only for OPTIONS) -> 400/404/405', describe(star));

  // ---- malformed and out-of-range addresses: 400 or 404, one line (layout)
  console.log('# malformed tile and subtree addresses');
  const top = A - 1; // the deepest implicit level with tiles
  const malformed = [
    `${T}/abc/0/0.glb`, `${T}/1/abc/0.glb`, `${T}/1/0/abc.glb`, `${T}/1/-1/0.glb`, `${T}/1/0/-1.glb`, `${T}/-1/0/0.glb`,
    `${T}/1/0/0.png`, `${T}/1/0/0.GLB`, `${T}/1/0/0`, `${T}/1/0/0.glb/`, `${T}/1/0/0.glbx`, `${T}/1/0/0.glb.gz`,
    `${T}/1/0.glb`, `${T}/1/0/0/0.glb`, `${T}//0/0.glb`, `${T}/1//0.glb`, `${T}/1/0/.glb`, `${T}/`, '/tiles',
    `${T}/${A}/0/0.glb`, `${T}/99/0/0.glb`, // level above availableLevels - 1
    `${T}/0/0/0.glb`, // layout: the implicit root has no content
    `${T}/1/2/0.glb`, `${T}/1/0/2.glb`, `${T}/${top}/${2 ** top}/0.glb`, `${T}/${top}/0/${2 ** top}.glb`, // x/y outside 0..2^d-1
    // integers that wrap in 32 or 64 bits to a valid address
    `${T}/1/4294967296/0.glb`, `${T}/1/4294967297/0.glb`, `${T}/1/18446744073709551616/0.glb`, `${T}/1/18446744073709551617/0.glb`,
    `${T}/4294967297/0/0.glb`, `${T}/1/99999999999999999999999999999999/0.glb`, `${T}/1/${'9'.repeat(400)}/0.glb`,
    // non-canonical spellings: the template substitutes plain decimal integers, so these name
    // no tile of the tileset (and would alias a cached one)
    `${T}/01/0/0.glb`, `${T}/1/00/0.glb`, `${T}/1/0/01.glb`, `${T}/+1/0/0.glb`, `${T}/1/+0/0.glb`, `${T}/1/-0/0.glb`,
    `${T}/1/0x1/0.glb`, `${T}/1/1e0/0.glb`, `${T}/1/0.0/0.glb`, `${T}/1/%200/0.glb`, `${T}/1/0%20/0.glb`, `${T}/%201/0/0.glb`,
    // subtrees: the level must be a multiple of subtreeLevels, in range, and canonical
    ...(SL > 1 ? [`${S}/1/0/0.subtree`] : []), ...(SL !== 3 ? [`${S}/3/0/0.subtree`] : []),
    `${S}/${SL + 1}/0/0.subtree`, `${S}/0/1/0.subtree`, `${S}/0/0/1.subtree`, `${S}/${SL}/${2 ** SL}/0.subtree`,
    `${S}/${Math.ceil(A / SL) * SL}/0/0.subtree`, `${S}/abc/0/0.subtree`, `${S}/0/0/0.json`, `${S}/0/0/0.subtree/`,
    `${S}/00/0/0.subtree`, `${S}/0/-0/0.subtree`, `${S}/0/0/4294967296.subtree`, `${S}/-5/0/0.subtree`,
    '/tileset.json/', '/tileset.JSON', '/tileset.json.bak', '/Tileset.json', '/nope', '/index.html/', '/.git/config', '/%00',
    // a URL without the content id, or with another world's, generator's or root's: not this tileset's bytes
    '/tiles/1/0/0.glb', `/tiles/0000000000000000${T.slice(23)}/1/0/0.glb`, `${T.replace(/-g\d+-/, '-g999-')}/1/0/0.glb`,
    `${T.replace(/-r\d+-/, '-r1-')}/1/0/0.glb`, `${T}x/1/0/0.glb`, `${S}x/0/0/0.subtree`, '/subtrees/0/0/0.subtree',
  ];
  for (const target of malformed) {
    const r = await get(target);
    const refused = r.status === 400 || r.status === 404;
    must(refused, `GET ${target} -> 400/404`, describe(r));
    if (refused) must(isOneLineError(r), `GET ${target} error body is one text/plain line (layout)`, `${r.headers['content-type']} ${JSON.stringify(r.body.toString('latin1').slice(0, 120))}`);
    if (refused) should(!/immutable/i.test(r.headers['cache-control'] ?? ''), `GET ${target} error is not marked immutable`, r.headers['cache-control']);
  }

  // ---- methods: 405 with Allow (layout: 405 for non-GET/HEAD; RFC 9110 15.5.6: a 405 MUST
  // carry Allow)
  console.log('# methods');
  for (const [method, target, body] of [['POST', '/tileset.json', ''], ['PUT', tileTarget, 'abc'], ['DELETE', '/tileset.json', ''], ['PATCH', `${S}/0/0/0.subtree`, '{}']]) {
    const r = await get(target, { method, body });
    must([405, 400, 404].includes(r.status), `${method} ${target} -> 405 (or 400/404)`, describe(r));
    should(r.status === 405, `${method} ${target} -> exactly 405 (layout)`, describe(r));
    if (r.status === 405) {
      const allow = (r.headers.allow ?? '').toUpperCase().split(',').map((s) => s.trim());
      must(allow.includes('GET') && allow.includes('HEAD'), `${method} ${target}: 405 has Allow: GET, HEAD (RFC 9110 15.5.6)`, String(r.headers.allow));
    }
  }
  // A large body the server does not want: refusing early and closing is allowed, but closing
  // with unread input makes TCP reset the connection and the client loses the 405 (RFC 9112
  // 9.6: servers SHOULD close in stages, reading on for a while).
  const big = await get(tileTarget, { method: 'POST', body: 'x'.repeat(1 << 20) });
  must(big.status !== 200, `POST ${tileTarget} with a 1 MiB body is refused`, describe(big));
  should([405, 400, 404, 413].includes(big.status), `POST ${tileTarget} with a 1 MiB body -> 405 reaches the client (RFC 9112 9.6 lingering close)`, describe(big));
  const options405 = await get('/tileset.json', { method: 'OPTIONS' });
  should(options405.status === 405, 'OPTIONS /tileset.json -> 405 (layout: 405 for non-GET/HEAD)', describe(options405));
  const brew = await get('/tileset.json', { method: 'BREW' });
  must([400, 405, 501].includes(brew.status), 'BREW /tileset.json (unknown method) -> 400/405/501 (RFC 9110 9.1)', describe(brew));

  // ---- protocol abuse: refused, never 200, and the server survives it
  console.log('# protocol abuse');
  const noHost = await get('/tileset.json', { hostHeader: false });
  should(noHost.status === 400, 'HTTP/1.1 request without Host -> 400 (RFC 9112 3.2: MUST)', describe(noHost));
  const http10 = await get('/tileset.json', { hostHeader: false, version: 'HTTP/1.0' });
  should(http10.status === 200, 'HTTP/1.0 request without Host -> 200', describe(http10));
  const longTarget = await get(`${T}/1/0/${'0'.repeat(100000)}.glb`);
  must(longTarget.status !== 200, 'a 100 kB request target is refused (414/400, or the connection closed)', describe(longTarget));
  should([414, 400, 431].includes(longTarget.status), 'a 100 kB request target -> 414 (RFC 9112 3: 414 URI Too Long)', describe(longTarget));
  const bigHeaders = await get('/tileset.json', { headers: Object.fromEntries(Array.from({ length: 400 }, (_, i) => [`X-Junk-${i}`, 'y'.repeat(500)])) });
  should(bigHeaders.status === 431 || bigHeaders.status === 400 || bigHeaders.status === null, '200 kB of request headers are refused (431/400 or closed)', describe(bigHeaders));
  // (An HTTP/0.9 line "GET /path" is not junk: a server may answer it.)
  for (const junk of ['HELLO\r\n\r\n', 'GET\r\n\r\n', 'GET /tileset.json HTTP/9.9\r\nHost: x\r\n\r\n', '\x16\x03\x01\x02\x00\x01\x00\x01\xfc\x03\x03']) {
    // A TLS ClientHello gets no HTTP answer; the server may wait for a line end, so give up
    // after 2 s: silence and a closed connection both count as refused.
    const r = await rawExchange(host, port, junk, { timeoutMs: 2000 });
    const res = r.responses[0];
    must(!res || res.status >= 400, `junk ${JSON.stringify(junk.slice(0, 40))} is refused (4xx/5xx, or no answer)`, res ? `HTTP ${res.status}` : r.ended);
  }
  // RFC 9112 6.3: a request with an invalid Content-Length has invalid framing; the server MUST
  // answer 400 and close (it cannot know where the next request starts: request smuggling).
  for (const cl of ['-5', 'abc', '5, 6']) {
    const r = await rawExchange(host, port, `GET ${prefix}/tileset.json HTTP/1.1\r\nHost: x\r\nContent-Length: ${cl}\r\n\r\n`, { timeoutMs: 2000 });
    const res = r.responses[0];
    must(!res || res.status === 400, `GET with Content-Length: ${cl} -> 400 (RFC 9112 6.3: invalid framing, MUST 400)`, res ? `HTTP ${res.status}` : r.ended);
  }
  // RFC 9112 9.3.2: pipelined requests are answered in order.
  const pipe = await rawExchange(host, port,
    `GET ${prefix}/tileset.json HTTP/1.1\r\nHost: ${host}\r\n\r\nGET ${prefix}${S}/0/0/0.subtree HTTP/1.1\r\nHost: ${host}\r\nConnection: close\r\n\r\n`, { expect: 2, timeoutMs: 3000 });
  should(pipe.responses.length === 2 && pipe.responses[0].status === 200 && /json/.test(pipe.responses[0].headers['content-type']) &&
    pipe.responses[1].status === 200 && /octet-stream/.test(pipe.responses[1].headers['content-type']), 'two pipelined GETs are answered in order (RFC 9112 9.3.2)',
  pipe.responses.map((r) => `${r.status} ${r.headers['content-type']}`).join(' / ') || pipe.ended);

  // ---- still alive
  const alive = await get('/tileset.json');
  must(alive.status === 200, 'after all that, GET /tileset.json -> 200', describe(alive));

  const failed = results.filter((r) => !r.ok && r.severity === 'must').length;
  const warned = results.filter((r) => !r.ok && r.severity !== 'must').length;
  console.log(JSON.stringify({ checks: results.length, failed, warned, ok: failed === 0 }));
  process.exit(failed === 0 ? 0 : 1);
}

main().catch((e) => {
  console.error(e.stack ?? String(e));
  process.exit(2);
});
