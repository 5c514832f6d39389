// A minimal HTTP/1.1 client over a raw TCP socket. fetch() and http.request() clean up request
// targets before sending them (fetch resolves "..", "%2e%2e" and absolute forms, as the WHATWG
// URL parser requires), so they cannot send the hostile targets a server must refuse; this one
// sends the request bytes exactly as written.

import net from 'node:net';

/// Sends `requestText` (the whole request, head and body) to host:port and resolves to the
/// parsed response(s): { responses: [{ status, reason, version, headers, body }], raw, closed,
/// truncated }. Reads until the server closes, `expect` responses are complete, or
/// `timeoutMs` passes. `headRequests` marks which of the pipelined requests were HEAD (their
/// responses have no body, RFC 9110 9.3.2).
export function rawExchange(host, port, requestText, { expect = 1, headRequests = [], timeoutMs = 30000 } = {}) {
  return new Promise((resolve) => {
    const socket = net.connect({ host, port });
    const chunks = [];
    let settled = false;
    const finish = (why) => {
      if (settled) return;
      settled = true;
      socket.destroy();
      const raw = Buffer.concat(chunks);
      const parsed = parseResponses(raw, expect, headRequests, why !== 'parsed');
      resolve({ ...parsed, raw, ended: why });
    };
    const timer = setTimeout(() => finish('timeout'), timeoutMs);
    socket.on('connect', () => socket.write(requestText));
    socket.on('data', (d) => {
      chunks.push(d);
      const p = parseResponses(Buffer.concat(chunks), expect, headRequests, false);
      if (p.responses.length >= expect && !p.truncated) { clearTimeout(timer); finish('parsed'); }
    });
    socket.on('end', () => { clearTimeout(timer); finish('closed'); });
    socket.on('error', (e) => { clearTimeout(timer); finish(`error ${e.code ?? e.message}`); });
  });
}

/// Parses up to `expect` consecutive responses from `buf`. `atEnd`: the connection is over, so
/// a body without Content-Length or chunking ends here.
function parseResponses(buf, expect, headRequests, atEnd) {
  const responses = [];
  let offset = 0;
  while (responses.length < expect && offset < buf.length) {
    const headEnd = buf.indexOf('\r\n\r\n', offset, 'latin1');
    if (headEnd < 0) return { responses, truncated: true, consumed: offset };
    const head = buf.subarray(offset, headEnd).toString('latin1').split('\r\n');
    const m = /^(HTTP\/\d\.\d) (\d{3}) ?(.*)$/.exec(head[0]);
    if (!m) return { responses, truncated: false, garbage: head[0], consumed: offset };
    const headers = {};
    for (const line of head.slice(1)) {
      const colon = line.indexOf(':');
      if (colon <= 0) continue;
      const name = line.slice(0, colon).trim().toLowerCase();
      const value = line.slice(colon + 1).trim();
      headers[name] = name in headers ? `${headers[name]}, ${value}` : value;
    }
    const status = Number(m[2]);
    let bodyStart = headEnd + 4;
    let body;
    const noBody = headRequests[responses.length] || status === 204 || status === 304 || (status >= 100 && status < 200);
    if (noBody) {
      body = Buffer.alloc(0);
    } else if (/chunked/i.test(headers['transfer-encoding'] ?? '')) {
      const parts = [];
      let p = bodyStart;
      for (;;) {
        const lineEnd = buf.indexOf('\r\n', p, 'latin1');
        if (lineEnd < 0) return { responses, truncated: true, consumed: offset };
        const size = parseInt(buf.subarray(p, lineEnd).toString('latin1'), 16);
        if (!Number.isFinite(size)) return { responses, truncated: false, garbage: 'bad chunk size', consumed: offset };
        p = lineEnd + 2;
        if (size === 0) {
          const trailerEnd = buf.indexOf('\r\n', p, 'latin1');
          if (trailerEnd < 0) return { responses, truncated: true, consumed: offset };
          p = trailerEnd + 2;
          break;
        }
        if (p + size + 2 > buf.length) return { responses, truncated: true, consumed: offset };
        parts.push(buf.subarray(p, p + size));
        p += size + 2;
      }
      body = Buffer.concat(parts);
      bodyStart = p;
    } else if (headers['content-length'] !== undefined) {
      const n = Number(headers['content-length']);
      if (bodyStart + n > buf.length) return { responses, truncated: true, consumed: offset };
      body = buf.subarray(bodyStart, bodyStart + n);
      bodyStart += n;
    } else {
      if (!atEnd) return { responses, truncated: true, consumed: offset };
      body = buf.subarray(bodyStart);
      bodyStart = buf.length;
    }
    responses.push({ version: m[1], status, reason: m[3], headers, body });
    offset = bodyStart;
  }
  return { responses, truncated: false, consumed: offset };
}

/// One request with `Connection: close`; resolves to { status, headers, body, ended, raw }
/// (status null when no response came back), and `trailing`: bytes after the first response.
export async function rawRequest(host, port, method, target, { headers = {}, body = '', timeoutMs = 30000, hostHeader = true, version = 'HTTP/1.1', untilClose = false } = {}) {
  const lines = [`${method} ${target} ${version}`];
  if (hostHeader) lines.push(`Host: ${host}:${port}`);
  for (const [k, v] of Object.entries(headers)) lines.push(`${k}: ${v}`);
  if (body.length > 0) lines.push(`Content-Length: ${Buffer.byteLength(body)}`);
  lines.push('Connection: close');
  const text = `${lines.join('\r\n')}\r\n\r\n${body}`;
  // untilClose: wait for the server to close instead of stopping at the first complete
  // response, so that bytes after it (a HEAD that leaks a body) show up as `trailing`.
  const r = await rawExchange(host, port, text, { expect: untilClose ? Infinity : 1, headRequests: [method === 'HEAD'], timeoutMs });
  const res = r.responses[0];
  const trailing = r.raw.length - (r.consumed ?? 0);
  return res ? { ...res, ended: r.ended, trailing, raw: r.raw } : { status: null, headers: {}, body: Buffer.alloc(0), ended: r.ended, trailing, raw: r.raw };
}
