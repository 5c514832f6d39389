// Opens the web viewer in headless Chromium and checks that it really shows the world:
//
//   node browser_check.mjs URL SCREENSHOT.png [--min-levels N] [--timeout-s S] [--chromium PATH]
//                          [--ground-url SERVER]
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
//   4. With --ground-url (a `patchwork serve` of the same world, whose /height answers the ground
//      from the world's height function, independently of the tiles), driving real key events:
//      a. from the start camera, Shift+W held for 10 s: the eye is at least 2 m above the ground
//         at every frame of the path (where the tileset has ground: inside its region), and it
//         got somewhere;
//      b. a link with a camera in its fragment opens at that camera;
//      c. F, then W held for 2 s: the eye is 1.7 ± 0.3 m over the ground under it;
//      d. 5 colours every loaded tile's terrain by its level (the native viewer's palette), 1
//         brings the final colours back;
//      e. touch (a touch screen, events through the DevTools protocol): one finger turns the
//         view, two fingers spreading move it forward, the walk button walks;
//      f. a malformed fragment opens the default view, says so in the overlay, and logs no
//         console error (check 1 holds throughout).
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
    console.error('usage: node browser_check.mjs URL SCREENSHOT.png [--min-levels N] [--timeout-s S] [--chromium PATH] [--ground-url SERVER]');
    process.exit(2);
}

function parseArguments(argv) {
    const options = { minLevels: 3, timeoutS: 90, chromium: '/usr/bin/chromium', groundUrl: null };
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
        else if (arg === '--ground-url') options.groundUrl = value();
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

/** Counts what `page` reports failing into `problems` (check 1). */
function watch(page) {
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
}

async function run(browser) {
    const context = await browser.newContext({ viewport: { width: 1280, height: 720 } });
    const page = await context.newPage();

    watch(page);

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
    if (options.groundUrl) {
        const failure = await groundChecks(context, page, browser);
        if (failure) return finish(failure);
        if (problems.length > 0) return finish(`the browser reported a failure: ${problems[0]}`);
    }
    return finish('');
}

// ---------------------------------------------------------------------------------------------
// The ground holds the eye (check 4)

const FLY_CLEARANCE_M = 2;
const WALK_EYE_M = 1.7;
const WALK_TOLERANCE_M = 0.3;

/** The ground under each [x, z] from the server's /height (world metres), in batches. */
async function groundUnder(points) {
    const heights = [];
    for (let i = 0; i < points.length; i += 1000) {
        const at = points.slice(i, i + 1000).map(([x, z]) => `${x.toFixed(3)},${z.toFixed(3)}`).join(';');
        const response = await fetch(new URL(`height?at=${encodeURIComponent(at)}`, options.groundUrl));
        if (!response.ok) throw new Error(`/height answered ${response.status}: ${await response.text()}`);
        heights.push(...(await response.json()).ground_m);
    }
    return heights;
}

const viewerStats = page => page.evaluate(() => window.patchworkViewer.stats());

/** Waits until `predicate(stats)` holds (polling every 100 ms), or throws after `seconds`. */
async function waitFor(page, predicate, seconds, what) {
    const until = Date.now() + seconds * 1000;
    for (;;) {
        const stats = await page.evaluate(() => window.patchworkViewer?.stats() ?? null);
        if (stats && predicate(stats)) return stats;
        if (Date.now() > until) throw new Error(`timed out after ${seconds} s waiting for ${what}`);
        await new Promise(resolve => setTimeout(resolve, 100));
    }
}

/** Holds `keys` for `seconds`, real key events; returns the eye's track over that time. */
async function hold(page, keys, seconds) {
    const from = await page.evaluate(() => performance.now());
    for (const key of keys) await page.keyboard.down(key);
    await new Promise(resolve => setTimeout(resolve, seconds * 1000));
    for (const key of [...keys].reverse()) await page.keyboard.up(key);
    return (await page.evaluate(() => window.patchworkViewer.controls.track())).filter(p => p.t >= from);
}

/** Check 4e on its own touch-screen page at `url`; a failure's reason, or ''. */
async function touchChecks(browser, url, figures) {
    const context = await browser.newContext({ viewport: { width: 1280, height: 720 }, hasTouch: true });
    const page = await context.newPage();
    watch(page);
    const cdp = await context.newCDPSession(page);
    const touch = (type, points) => cdp.send('Input.dispatchTouchEvent', { type, touchPoints: points.map(([x, y], id) => ({ x, y, id })) });
    const frame = () => page.evaluate(() => new Promise(resolve => requestAnimationFrame(() => requestAnimationFrame(resolve))));
    try {
        await page.goto(url, { waitUntil: 'load' });
        const before = (await waitFor(page, s => s.view.position[0] !== 0, 30, 'the linked view')).view;
        // One finger, 100 px to the left: the view turns left (the heading falls).
        await touch('touchStart', [[700, 400]]);
        for (let k = 1; k <= 10; k++) await touch('touchMove', [[700 - 10 * k, 400]]);
        await touch('touchEnd', []);
        await frame();
        const turned = (await viewerStats(page)).view;
        const turn = ((turned.headingDeg - before.headingDeg + 540) % 360) - 180;
        figures.touchTurnDeg = Math.round(turn * 10) / 10;
        if (!(turn < -5)) return `a one-finger drag to the left turned the heading by ${turn.toFixed(1)}°, not to the left`;
        // Two fingers spreading 200 px: forward, along the view.
        await touch('touchStart', [[600, 400], [680, 400]]);
        for (let k = 1; k <= 10; k++) await touch('touchMove', [[600 - 10 * k, 400], [680 + 10 * k, 400]]);
        await touch('touchEnd', []);
        await frame();
        const moved = (await viewerStats(page)).view;
        const h = (turned.headingDeg * Math.PI) / 180;
        const forward = (moved.position[0] - turned.position[0]) * Math.sin(h) - (moved.position[2] - turned.position[2]) * Math.cos(h);
        figures.touchForwardM = Math.round(forward * 10) / 10;
        if (!(forward > 5)) return `spreading two fingers moved the camera ${forward.toFixed(1)} m forward`;
        // The walk button.
        await page.tap('#walk-button');
        if (!(await viewerStats(page)).walking) return 'tapping the walk button did not walk';
        return '';
    } finally {
        await context.close();
    }
}

async function groundChecks(context, page, browser) {
    const figures = {};
    summary.ground = figures;
    try {
        const tileset = await page.evaluate(async () => (await fetch('tileset.json')).json());
        const extras = tileset.asset.extras.patchwork;
        const region = extras.region;
        const tileSize = extras.tile_size_m;
        const inRegion = ([x, z]) => !region || (x >= region.x0 * tileSize && x < (region.x1 + 1) * tileSize &&
                                                 z >= region.z0 * tileSize && z < (region.z1 + 1) * tileSize);

        // a. Hold Shift+W from the start camera, which looks down towards the sea.
        const waitsBefore = (await viewerStats(page)).groundWaits;
        const track = await hold(page, ['ShiftLeft', 'KeyW'], 10);
        const waits = (await viewerStats(page)).groundWaits - waitsBefore;
        if (track.length < 10) return `holding W moved the camera in only ${track.length} frames`;
        const inside = track.filter(p => inRegion([p.x, p.z]));
        const grounds = await groundUnder(inside.map(p => [p.x, p.z]));
        const clearances = inside.map((p, i) => p.y - grounds[i]);
        let length = 0;
        for (let i = 1; i < track.length; i++) length += Math.hypot(track[i].x - track[i - 1].x, track[i].z - track[i - 1].z);
        const lowest = clearances.reduce((m, c, i) => (c < m.c ? { c, i } : m), { c: Infinity, i: -1 });
        Object.assign(figures, {
            flyFrames: track.length, flyFramesChecked: inside.length, flyFramesWaitingForGround: waits, flyDistanceM: Math.round(length),
            flyMinClearanceM: Math.round(lowest.c * 100) / 100,
            flyEnd: [track.at(-1).x, track.at(-1).y, track.at(-1).z].map(v => Math.round(v)),
        });
        if (inside.length < track.length / 2) return `only ${inside.length} of ${track.length} frames of the flight were over the tileset's region`;
        if (lowest.c < FLY_CLEARANCE_M) {
            const p = inside[lowest.i];
            return `flying, the eye came ${lowest.c.toFixed(2)} m over the ground (under ${FLY_CLEARANCE_M} m) at ` +
                   `(${p.x.toFixed(1)}, ${p.y.toFixed(1)}, ${p.z.toFixed(1)}), ground ${grounds[lowest.i].toFixed(2)} m`;
        }
        if (length < 300) return `in 10 s at run speed the camera went only ${length.toFixed(0)} m (it waits while the ground is unknown)`;

        // b. A link's camera: 30 m over the start point, looking south-east and down.
        const [sx, , sz] = extras.camera.position;
        const [startGround] = await groundUnder([[sx, sz]]);
        const linked = { position: [sx, startGround + 30, sz], headingDeg: 124.5, pitchDeg: -10 };
        const fragment = `x=${sx}&y=${linked.position[1].toFixed(2)}&z=${sz}&heading=${linked.headingDeg}&pitch=${linked.pitchDeg}&mode=fly`;
        const base = page.url().replace(/#.*$/, '');
        const linkPage = await context.newPage();
        watch(linkPage);
        await linkPage.goto(`${base}#${fragment}`, { waitUntil: 'load' });
        const opened = await waitFor(linkPage, s => s.view.position[0] === sx && s.view.position[2] === sz, 30, 'the linked view');
        const v = opened.view;
        figures.linkOpened = { position: v.position.map(c => Math.round(c * 100) / 100), headingDeg: v.headingDeg, pitchDeg: v.pitchDeg };
        if (Math.abs(v.position[1] - linked.position[1]) > 0.01 || Math.abs(v.headingDeg - linked.headingDeg) > 0.01 ||
            Math.abs(v.pitchDeg - linked.pitchDeg) > 0.01 || v.mode !== 'fly') {
            return `the link's camera ${fragment} opened as ${JSON.stringify(v)}`;
        }

        // c. Walk: F, then W for 2 s.
        await linkPage.keyboard.press('KeyF');
        const walk = await hold(linkPage, ['KeyW'], 2);
        if (walk.length === 0 || !walk.at(-1).walking) return 'after F and W the camera did not walk';
        const end = walk.at(-1);
        const [endGround] = await groundUnder([[end.x, end.z]]);
        const eye = end.y - endGround;
        Object.assign(figures, { walkFrames: walk.length, walkEyeM: Math.round(eye * 100) / 100,
                                 walkDistanceM: Math.round(Math.hypot(end.x - walk[0].x, end.z - walk[0].z) * 10) / 10 });
        if (Math.abs(eye - WALK_EYE_M) > WALK_TOLERANCE_M) {
            return `walking, the eye is ${eye.toFixed(2)} m over the ground after 2 s (wanted ${WALK_EYE_M} ± ${WALK_TOLERANCE_M})`;
        }
        const walkFragment = await linkPage.evaluate(() => location.hash);
        if (!/mode=walk/.test(walkFragment)) return `the fragment does not follow the walking camera: ${walkFragment}`;

        // d. Tiles coloured by level, and back.
        await linkPage.keyboard.press('Digit5');
        const levelColours = await linkPage.evaluate(() => window.patchworkViewer.levelColours());
        const painted = await linkPage.evaluate(() => window.patchworkViewer.terrainColours());
        const wrong = painted.filter(({ level, colour }) => colour !== levelColours[level % 6]);
        figures.levelsTerrains = painted.length;
        if (painted.length === 0 || wrong.length > 0) {
            return `with 5, ${wrong.length} of ${painted.length} terrains are not their level's colour (${JSON.stringify(wrong[0])})`;
        }
        await linkPage.keyboard.press('Digit1');
        const final = await linkPage.evaluate(() => window.patchworkViewer.terrainColours());
        if (final.some(({ colour }) => colour !== '')) return 'with 1, some terrain keeps its level colour';
        await linkPage.close();

        // e. Touch.
        const touchFailure = await touchChecks(browser, `${base}#${fragment}`, figures);
        if (touchFailure) return touchFailure;

        // f. A malformed fragment: the default view, a line in the overlay, no console error.
        const badPage = await context.newPage();
        watch(badPage);
        await badPage.goto(`${base}#x=12&y=not-a-number&z=3&heading=0&pitch=0`, { waitUntil: 'load' });
        const bad = await waitFor(badPage, s => s.linkMessage !== '', 30, 'the overlay to report the malformed link');
        // The overlay is redrawn four times a second.
        await badPage.waitForFunction(() => document.getElementById('figures').textContent.includes('link ignored'), null,
                                      { timeout: 5000 }).catch(() => {});
        const overlay = await badPage.evaluate(() => document.getElementById('figures').textContent);
        figures.malformedLink = bad.linkMessage;
        const start = extras.camera.position;
        if (bad.view.position.some((c, i) => Math.abs(c - start[i]) > 1e-6)) {
            return `with a malformed fragment the camera is at ${bad.view.position}, not the start camera ${start}`;
        }
        if (!overlay.includes('link ignored')) return `the overlay does not mention the malformed link: ${overlay}`;
        await badPage.close();
        return '';
    } catch (error) {
        return `the ground checks failed: ${error.message.split('\n')[0]}`;
    }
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
