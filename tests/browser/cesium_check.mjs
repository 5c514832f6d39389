// CesiumJS in headless Chromium opens a georeferenced tileset of `patchwork serve` with no
// placement code (cesium.html), and this checks that it shows the world where it belongs:
//
//   node cesium_check.mjs PAGE_URL SCREENSHOT.png [--min-levels N] [--timeout-s S] [--chromium PATH] [--again]
//
//   1. Nothing fails: no console error, no page error, no failed request, no HTTP status >= 400
//      (a 503 is the server's back-pressure, which CesiumJS retries), and no tile Cesium
//      reports failed.
//   2. Tiles of at least N world levels (default 3) loaded, and Cesium's allTilesLoaded fired.
//   3. Sky above land, on the screenshot: the top 15% is nearly one colour (Cesium's sky) and
//      the lower 40% is not that colour nor the bare globe's black: the tiles are there, on the
//      globe, under the camera.
//
// Also reported: the bytes the view took (tileset.json, subtrees, tiles: the bodies as they
// travelled). With --again the page is opened a second time in a fresh browser context after the
// server has had five idle seconds (it gzips what it served), and that view's bytes are reported
// too (bench/serve_bench.sh's figure). Prints one JSON line with the figures; exits 0 when every
// check holds, 1 otherwise, 2 for bad arguments.

import { chromium } from 'playwright-core';
import { writeFileSync } from 'node:fs';

function usage(message) {
    console.error(`cesium_check: ${message}`);
    console.error('usage: node cesium_check.mjs PAGE_URL SCREENSHOT.png [--min-levels N] [--timeout-s S] [--chromium PATH]');
    process.exit(2);
}

const options = { minLevels: 3, timeoutS: 150, chromium: '/usr/bin/chromium', again: false };
const positional = [];
for (let i = 2; i < process.argv.length; i++) {
    const arg = process.argv[i];
    const value = () => (i + 1 < process.argv.length ? process.argv[++i] : usage(`${arg} needs a value`));
    if (arg === '--min-levels') options.minLevels = Number(value());
    else if (arg === '--timeout-s') options.timeoutS = Number(value());
    else if (arg === '--chromium') options.chromium = value();
    else if (arg === '--again') options.again = true;
    else if (arg.startsWith('--')) usage(`unknown option ${arg}`);
    else positional.push(arg);
}
if (positional.length !== 2) usage('needs PAGE_URL and SCREENSHOT.png');
const [pageUrl, screenshot] = positional;

const summary = { url: pageUrl, screenshot, ok: false };
const problems = [];
let busy = 0;
const start = Date.now();

function finish(reason) {
    Object.assign(summary, { ok: !reason, reason: reason || 'every check holds', problems: problems.slice(0, 20), busyResponses: busy, wallMs: Date.now() - start });
    console.log(JSON.stringify(summary));
    return reason ? 1 : 0;
}

// Mean colour, per-channel standard deviation and the share of pixels within `tolerance` of
// `colour` over the rows [top, bottom) of an RGBA image.
function band(pixels, width, top, bottom, colour, tolerance) {
    const sum = [0, 0, 0], sumSq = [0, 0, 0];
    let n = 0, near = 0;
    for (let y = top; y < bottom; y++)
        for (let x = 0; x < width; x++) {
            const i = 4 * (y * width + x);
            const p = [pixels[i], pixels[i + 1], pixels[i + 2]];
            for (let c = 0; c < 3; c++) sum[c] += p[c], sumSq[c] += p[c] * p[c];
            if (colour && Math.hypot(p[0] - colour[0], p[1] - colour[1], p[2] - colour[2]) <= tolerance) near++;
            n++;
        }
    const mean = sum.map((s) => s / n);
    const std = sumSq.map((s, c) => Math.sqrt(Math.max(0, s / n - mean[c] ** 2)));
    return { mean: mean.map((v) => Math.round(v)), std: std.map((v) => Math.round(v)), near: Math.round((100 * near) / n) / 100 };
}

// Counts the bytes of a page's tileset requests by kind, as they came over the wire (the body,
// compressed when the server compressed it: Playwright's responseBodySize).
function countBytes(page) {
    const out = { tileset: 0, subtrees: 0, tiles: 0, tileRequests: 0 };
    page.on('requestfinished', async (request) => {
        const url = new URL(request.url()).pathname;
        const kind = /\/tileset\.json$/.test(url) ? 'tileset' : /\/subtrees\//.test(url) ? 'subtrees' : /\/tiles\/.*\.glb/.test(url) ? 'tiles' : null;
        if (!kind) return;
        try {
            out[kind] += (await request.sizes()).responseBodySize;
            if (kind === 'tiles') out.tileRequests++;
        } catch {
            // the page closed first
        }
    });
    return out;
}

async function run(browser) {
    const page = await (await browser.newContext({ viewport: { width: 1280, height: 720 } })).newPage();
    const bytes = countBytes(page);
    page.on('console', (m) => {
        if (m.type() === 'error' && !/status of 503\b/.test(m.text())) problems.push(`console error: ${m.text()}`);
    });
    page.on('pageerror', (e) => problems.push(`page error: ${e.message}`));
    page.on('requestfailed', (r) => {
        if (r.failure()?.errorText !== 'net::ERR_ABORTED') problems.push(`request failed: ${r.url()} (${r.failure()?.errorText})`);
    });
    page.on('response', (r) => {
        if (r.status() === 503) busy++;
        else if (r.status() >= 400) problems.push(`HTTP ${r.status()}: ${r.url()}`);
    });
    const response = await page.goto(pageUrl, { waitUntil: 'load', timeout: options.timeoutS * 1000 });
    if (!response?.ok()) return finish(`the page did not load (HTTP ${response?.status() ?? 'none'})`);

    // Until Cesium has every tile the view needs and nothing more arrives over two seconds
    // (refinement comes in rounds), something fails, or time runs out.
    let s = null, steady = 0, last = -1;
    for (;;) {
        s = await page.evaluate(() => window.cesiumCheck?.status() ?? null);
        if (problems.length || s?.errors.length || s?.failed.length) break;
        steady = s?.allLoaded && s.tilesLoaded === last ? steady + 1 : 0;
        last = s?.tilesLoaded ?? -1;
        if (steady >= 4 && s.levels.length >= options.minLevels) break;
        if (Date.now() - start > options.timeoutS * 1000) break;
        await new Promise((r) => setTimeout(r, 500));
    }
    await new Promise((r) => setTimeout(r, 1000));  // a frame or two after the last tile
    writeFileSync(screenshot, await page.screenshot({ type: 'png' }));
    summary.bytes = { ...bytes };
    Object.assign(summary, { tilesLoaded: s?.tilesLoaded ?? 0, levels: s?.levels ?? [], allTilesLoaded: s?.allLoaded ?? false });
    if (!s) return finish('the page never set window.cesiumCheck');
    if (problems.length) return finish(`the browser reported a failure: ${problems[0]}`);
    if (s.errors.length) return finish(`the page failed: ${s.errors[0]}`);
    if (s.failed.length) return finish(`CesiumJS failed a tile: ${s.failed[0]}`);
    if (!s.allLoaded) return finish(`allTilesLoaded did not fire within ${options.timeoutS} s (${s.tilesLoaded} tiles loaded)`);
    if (s.levels.length < options.minLevels) return finish(`tiles of ${s.levels.length} levels (${s.levels}), fewer than ${options.minLevels}`);

    const { width, height, pixels } = await page.evaluate(() => {
        const c = document.querySelector('#view canvas');
        const copy = document.createElement('canvas');
        copy.width = c.width, copy.height = c.height;
        const g = copy.getContext('2d');
        g.drawImage(c, 0, 0);
        return { width: c.width, height: c.height, pixels: Array.from(g.getImageData(0, 0, c.width, c.height).data) };
    });
    const skyBand = band(pixels, width, 0, Math.floor(0.15 * height), null, 0);
    const sky = band(pixels, width, 0, Math.floor(0.15 * height), skyBand.mean, 40);
    const land = band(pixels, width, Math.floor(0.6 * height), height, skyBand.mean, 40);
    const black = band(pixels, width, Math.floor(0.6 * height), height, [0, 0, 0], 30);
    Object.assign(summary, { sky, land: { ...land, globeBlack: black.near } });
    if (sky.near < 0.9) return finish(`the top of the view is not one sky colour (${Math.round(100 * sky.near)}% near its mean ${sky.mean})`);
    if (land.near > 0.2) return finish(`the lower view is sky-coloured (${Math.round(100 * land.near)}%): no land under the camera`);
    if (black.near > 0.2) return finish(`the lower view is the bare globe (${Math.round(100 * black.near)}% black): the tiles are not where the camera looks`);
    if (options.again) summary.bytesAgain = await viewAgain(browser);
    return finish('');
}

// The same view in a fresh context (no browser cache), once the server has idled.
async function viewAgain(browser) {
    await new Promise((r) => setTimeout(r, 5000));
    const page = await (await browser.newContext({ viewport: { width: 1280, height: 720 } })).newPage();
    const bytes = countBytes(page);
    await page.goto(pageUrl, { waitUntil: 'load', timeout: options.timeoutS * 1000 });
    const t0 = Date.now();
    let steady = 0, last = -1;
    while (Date.now() - t0 < options.timeoutS * 1000 && steady < 4) {
        const s = await page.evaluate(() => window.cesiumCheck?.status() ?? null);
        steady = s?.allLoaded && s.tilesLoaded === last ? steady + 1 : 0;
        last = s?.tilesLoaded ?? -1;
        await new Promise((r) => setTimeout(r, 500));
    }
    return { ...bytes };
}

const browser = await chromium.launch({
    executablePath: options.chromium,
    args: ['--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--ignore-gpu-blocklist'],
});
let code = 1;
try {
    code = await run(browser);
} catch (e) {
    code = finish(`the check threw: ${e.message}`);
} finally {
    await browser.close();
}
process.exit(code);
