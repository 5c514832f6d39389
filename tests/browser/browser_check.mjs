// Opens the web viewer in headless Chromium and checks that it really shows the world:
//
//   node browser_check.mjs URL SCREENSHOT.png [--min-levels N] [--timeout-s S] [--chromium PATH]
//
//   1. Nothing fails: no console error, no uncaught page error, no failed request and no HTTP
//      status >= 400. Two are counted instead: a 503 is the server's documented back-pressure,
//      retried by the viewer (it fails the check only through a tile it finally cannot load),
//      and an aborted request is a download the viewer cancelled because the view moved on.
//   2. Levels of detail: window.patchworkViewer.stats() reports tiles of at least N distinct
//      world levels visible (default 3), and the far view is up (nothing loading any more).
//   3. Sky above land, on the screenshot: the top 15% of the image is the viewer's sky (each
//      pixel near its horizon-to-zenith gradient, little variation), and the lower 40% is not
//      (few sky-coloured pixels, a mean colour clearly away from the sky's).
//
// Prints one JSON line with every figure, and exits 0 when every check holds, 1 with the reason
// otherwise (2 for bad arguments). Chromium is Debian's (/usr/bin/chromium), driven through
// playwright-core without a downloaded browser; WebGL comes from SwiftShader, ANGLE's CPU
// renderer, since the test machines have no GPU.

import { chromium } from 'playwright-core';
import { writeFileSync } from 'node:fs';

// ---------------------------------------------------------------------------------------------
// Arguments

function usage(message) {
    console.error(`browser_check: ${message}`);
    console.error('usage: node browser_check.mjs URL SCREENSHOT.png [--min-levels N] [--timeout-s S] [--chromium PATH]');
    process.exit(2);
}

function parseArguments(argv) {
    const options = { minLevels: 3, timeoutS: 90, chromium: '/usr/bin/chromium' };
    const positional = [];
    for (let i = 0; i < argv.length; i++) {
        const arg = argv[i];
        const value = () => {
            if (i + 1 >= argv.length) usage(`${arg} needs a value`);
            return argv[++i];
        };
        if (arg === '--min-levels') options.minLevels = Number(value());
        else if (arg === '--timeout-s') options.timeoutS = Number(value());
        else if (arg === '--chromium') options.chromium = value();
        else if (arg.startsWith('--')) usage(`unknown option ${arg}`);
        else positional.push(arg);
    }
    if (positional.length !== 2) usage('needs URL and SCREENSHOT.png');
    if (!Number.isInteger(options.minLevels) || options.minLevels < 1) usage('--min-levels must be an integer >= 1');
    if (!(options.timeoutS > 0)) usage('--timeout-s must be a positive number');
    [options.url, options.screenshot] = positional;
    return options;
}

const options = parseArguments(process.argv.slice(2));

// ---------------------------------------------------------------------------------------------
// Checks on the screenshot

// How far (RGB distance, 0..255 per channel) a pixel may be from the sky gradient and still
// count as sky. The gradient itself spans ~150 units; the sun's glow and antialiased edges stay
// within this, fogged far land near the horizon may not, and fields, forest or water are far off.
const SKY_TOLERANCE = 36;

/** The distance from colour p to the segment from colour a to colour b (all [r, g, b]). */
function distanceToSegment(p, a, b) {
    const ab = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
    const ap = [p[0] - a[0], p[1] - a[1], p[2] - a[2]];
    const lengthSq = ab[0] ** 2 + ab[1] ** 2 + ab[2] ** 2;
    const t = lengthSq > 0 ? Math.max(0, Math.min(1, (ap[0] * ab[0] + ap[1] * ab[1] + ap[2] * ab[2]) / lengthSq)) : 0;
    return Math.hypot(ap[0] - t * ab[0], ap[1] - t * ab[1], ap[2] - t * ab[2]);
}

/**
 * Mean colour, per-channel standard deviation and the share of sky-coloured pixels of the rows
 * [rowStart, rowEnd), leaving out the rectangle `exclude` (the viewer's overlay).
 */
function bandFigures(pixels, width, rowStart, rowEnd, exclude, sky) {
    const sum = [0, 0, 0];
    const sumSq = [0, 0, 0];
    let count = 0;
    let skyLike = 0;
    for (let y = rowStart; y < rowEnd; y++) {
        for (let x = 0; x < width; x++) {
            if (exclude && x >= exclude.left && x < exclude.right && y >= exclude.top && y < exclude.bottom) continue;
            const i = 4 * (y * width + x);
            const p = [pixels[i], pixels[i + 1], pixels[i + 2]];
            for (let c = 0; c < 3; c++) {
                sum[c] += p[c];
                sumSq[c] += p[c] * p[c];
            }
            if (distanceToSegment(p, sky.horizon, sky.zenith) <= SKY_TOLERANCE) skyLike++;
            count++;
        }
    }
    const mean = sum.map(s => s / count);
    const std = sumSq.map((s, c) => Math.sqrt(Math.max(0, s / count - mean[c] ** 2)));
    const round = v => Math.round(v * 10) / 10;
    return { mean: mean.map(round), std: std.map(round), skyLikeFraction: round(skyLike / count * 100) / 100, pixels: count };
}

// ---------------------------------------------------------------------------------------------
// The run

const summary = { url: options.url, screenshot: options.screenshot, ok: false, reason: '' };
const problems = [];  // what the browser reported failing, in order
let busyResponses = 0;
let abortedRequests = 0;
const startMs = Date.now();

function finish(reason) {
    summary.reason = reason || 'every check holds';
    summary.ok = !reason;
    summary.problems = problems.slice(0, 20);
    summary.busyResponses = busyResponses;
    summary.abortedRequests = abortedRequests;
    summary.wallMs = Date.now() - startMs;
    console.log(JSON.stringify(summary));
    return summary.ok ? 0 : 1;
}

async function run(browser) {
    const context = await browser.newContext({ viewport: { width: 1280, height: 720 } });
    const page = await context.newPage();

    page.on('console', message => {
        if (message.type() !== 'error') return;
        // Chromium logs every non-OK response as a console error; a 503 is counted below instead.
        if (/^Failed to load resource: .* status of 503\b/.test(message.text())) return;
        problems.push(`console error: ${message.text()}`);
    });
    page.on('pageerror', error => problems.push(`page error: ${error.message}`));
    page.on('requestfailed', request => {
        const reason = request.failure()?.errorText ?? 'unknown';
        // 3d-tiles-renderer aborts downloads the view no longer needs: not a failure.
        if (reason === 'net::ERR_ABORTED') abortedRequests++;
        else problems.push(`request failed: ${request.url()} (${reason})`);
    });
    page.on('response', response => {
        if (response.status() === 503) busyResponses++;
        else if (response.status() >= 400) problems.push(`HTTP ${response.status()}: ${response.url()}`);
    });

    const deadline = startMs + options.timeoutS * 1000;
    summary.webgl = await page.evaluate(() => {
        const gl = document.createElement('canvas').getContext('webgl2');
        const info = gl?.getExtension('WEBGL_debug_renderer_info');
        return gl ? (info ? gl.getParameter(info.UNMASKED_RENDERER_WEBGL) : 'WebGL 2') : 'none';
    });
    const response = await page.goto(options.url, { waitUntil: 'load', timeout: options.timeoutS * 1000 });
    if (!response || !response.ok()) return finish(`the page did not load (HTTP ${response?.status() ?? 'none'})`);

    // Wait for the viewer, polling every half second, until the far view is up and has stayed
    // unchanged over two polls (the camera stands still, so a settled view is final: more levels
    // will not come later), something fails, or time runs out.
    let stats = null;
    let previous = null;
    for (;;) {
        stats = await page.evaluate(() => window.patchworkViewer?.stats() ?? null);
        if (problems.length > 0) break;
        const settled = stats && stats.firstFarViewMs !== null && stats.settled;
        if (settled && previous?.settled && previous.tilesLoaded === stats.tilesLoaded &&
            previous.tilesVisible === stats.tilesVisible) break;
        previous = stats;
        if (Date.now() >= deadline) break;
        await new Promise(resolve => setTimeout(resolve, 500));
    }

    Object.assign(summary, {
        tilesLoaded: stats?.tilesLoaded ?? 0,
        tilesVisible: stats?.tilesVisible ?? 0,
        levelsVisible: stats?.levelsVisible ?? [],
        levelsLoaded: stats?.levelsLoaded ?? [],
        firstFarViewMs: stats?.firstFarViewMs ?? null,
        viewerErrors: stats?.errors ?? [],
        waitedMs: Date.now() - startMs,
    });

    // A screenshot in every case: it is the first thing to look at when the check fails.
    const png = await page.screenshot({ type: 'png' });
    writeFileSync(options.screenshot, png);

    if (!stats) return finish('window.patchworkViewer never appeared (the viewer script did not start)');
    if (problems.length > 0) return finish(`the browser reported a failure: ${problems[0]}`);
    if (stats.errors.length > 0) return finish(`the viewer reported an error: ${stats.errors[0]}`);
    if (stats.firstFarViewMs === null || !stats.settled) {
        return finish(`the far view was not up within ${options.timeoutS} s (${stats.tilesLoaded} tiles loaded)`);
    }
    if (stats.levelsVisible.length < options.minLevels) {
        return finish(`tiles of ${stats.levelsVisible.length} levels visible (${stats.levelsVisible.join(', ')}), ` +
                      `fewer than --min-levels ${options.minLevels}`);
    }

    // Read the screenshot's pixels back through the browser's own PNG decoder.
    const sky = await page.evaluate(() => window.patchworkViewer.skyColours());
    const overlay = await page.evaluate(() => {
        const r = document.getElementById('overlay')?.getBoundingClientRect();
        return r ? { left: Math.floor(r.left), top: Math.floor(r.top), right: Math.ceil(r.right), bottom: Math.ceil(r.bottom) } : null;
    });
    const image = await page.evaluate(async dataUrl => {
        const img = new Image();
        img.src = dataUrl;
        await img.decode();
        const canvas = new OffscreenCanvas(img.width, img.height);
        const context = canvas.getContext('2d');
        context.drawImage(img, 0, 0);
        // RGBA bytes back as base64: a few MB of string instead of millions of JSON numbers.
        const rgba = context.getImageData(0, 0, img.width, img.height).data;
        let binary = '';
        for (let i = 0; i < rgba.length; i += 0x8000) binary += String.fromCharCode(...rgba.subarray(i, i + 0x8000));
        return { width: img.width, height: img.height, rgbaBase64: btoa(binary) };
    }, `data:image/png;base64,${png.toString('base64')}`);

    const { width, height } = image;
    const pixels = Buffer.from(image.rgbaBase64, 'base64');
    const top = bandFigures(pixels, width, 0, Math.round(0.15 * height), overlay, sky);
    const bottom = bandFigures(pixels, width, Math.round(0.60 * height), height, overlay, sky);
    const bottomMeanFromSky = distanceToSegment(bottom.mean, sky.horizon, sky.zenith);
    summary.sky = { colours: sky, ...top };
    summary.land = { ...bottom, meanDistanceFromSky: Math.round(bottomMeanFromSky) };

    // Sky: nearly every pixel on the gradient, and smooth (a gradient over 15% of the height
    // varies by a few tens; land or a broken clear colour breaks either figure).
    if (top.skyLikeFraction < 0.95) {
        return finish(`the top 15% is not sky: only ${Math.round(top.skyLikeFraction * 100)}% of it is sky-coloured (mean ${top.mean})`);
    }
    if (Math.max(...top.std) > 30) return finish(`the top 15% varies too much for sky (std ${top.std})`);
    // Land: mostly not sky-coloured, and its mean clearly off the gradient.
    if (bottom.skyLikeFraction > 0.25) {
        return finish(`the lower 40% looks like sky: ${Math.round(bottom.skyLikeFraction * 100)}% sky-coloured (mean ${bottom.mean})`);
    }
    if (bottomMeanFromSky < 40) return finish(`the lower 40%'s mean colour ${bottom.mean} is too close to the sky's`);
    return finish('');
}

let browser;
let exitCode = 1;
try {
    browser = await chromium.launch({
        executablePath: options.chromium,
        headless: true,
        // WebGL without a GPU: ANGLE on SwiftShader (Vulkan), which Chromium 137+ offers WebGL
        // only with --enable-unsafe-swiftshader (playwright-core 1.66 passes that itself; named
        // here so the check does not hang on its defaults), and no GPU blocklist in the way.
        // Chromium 156 gives "ANGLE (Google, Vulkan 1.3.0 (SwiftShader Device (Subzero)))".
        args: ['--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--ignore-gpu-blocklist'],
        timeout: 60_000,
    });
    exitCode = await run(browser);
} catch (error) {
    exitCode = finish(`the browser run failed: ${error.message.split('\n')[0]}`);
} finally {
    await browser?.close();
}
process.exit(exitCode);
