// The browser viewer's figures on a warm `patchwork serve` (headless Chromium, SwiftShader):
//   1. far view: page start to the first full far view, each load in a fresh browser context
//      (nothing cached), after one load that warms the server;
//   2. frame time walking (the ground under the eye followed, ground.js) against moving the same
//      way at the same speed with the ground off (?ground=off: the eye keeps its height, which
//      is flying level at walking speed), 10 s each from the same linked view, real key events;
//   3. the same for flying level at run speed 80 m over the start point (Shift+W, pitch 0: the
//      ground is asked for every frame and never lifts the eye), with and without the ground;
//   4. flying at run speed down towards the sea and skimming it (the browser test's flight):
//      the ground tiles fetched and the frames that waited for one.
// Frame time is the interval between animation frames while moving (what the user sees): the
// mean over the run, and the median and p99 of the intervals (on SwiftShader they fall on
// multiples of the 16.7 ms display tick, so the median jumps between them; the mean does not).
// Each pair runs twice, alternating, to show the spread.
//   node bench/web_walk.mjs SERVER_URL [--loads N] [--seconds S]
// Prints one JSON object. bench/web_walk.sh starts the server and runs this.

import { chromium } from '../tests/browser/node_modules/playwright-core/index.mjs';

const args = process.argv.slice(2);
const server = args[0];
const option = (name, fallback) => {
    const i = args.indexOf(name);
    return i >= 0 ? Number(args[i + 1]) : fallback;
};
const loads = option('--loads', 3);
const seconds = option('--seconds', 10);
if (!server) {
    console.error('usage: node bench/web_walk.mjs SERVER_URL [--loads N] [--seconds S]');
    process.exit(2);
}

const percentile = (values, q) => {
    const v = [...values].sort((a, b) => a - b);
    return v.length ? v[Math.min(v.length - 1, Math.max(0, Math.ceil(q * v.length) - 1))] : null;
};
const round = v => (v === null ? null : Math.round(v * 10) / 10);

async function farView(browser) {
    const context = await browser.newContext({ viewport: { width: 1280, height: 720 } });
    const page = await context.newPage();
    await page.goto(server, { waitUntil: 'load' });
    await page.waitForFunction(() => window.patchworkViewer?.stats().firstFarViewMs !== null, null, { timeout: 60_000 });
    const ms = await page.evaluate(() => window.patchworkViewer.stats().firstFarViewMs);
    await context.close();
    return ms;
}

// Opens `query#fragment`, waits for the far view, holds `keys` for `seconds` after `before`
// (keys pressed once), and returns the frame intervals while moving.
async function move(browser, query, fragment, before, keys) {
    const context = await browser.newContext({ viewport: { width: 1280, height: 720 } });
    const page = await context.newPage();
    await page.goto(`${server}${query}#${fragment}`, { waitUntil: 'load' });
    await page.waitForFunction(() => window.patchworkViewer?.stats().firstFarViewMs !== null, null, { timeout: 60_000 });
    for (const key of before) await page.keyboard.press(key);
    const from = await page.evaluate(() => performance.now());
    for (const key of keys) await page.keyboard.down(key);
    await new Promise(resolve => setTimeout(resolve, seconds * 1000));
    for (const key of keys) await page.keyboard.up(key);
    const track = (await page.evaluate(() => window.patchworkViewer.controls.track())).filter(p => p.t >= from);
    const stats = await page.evaluate(() => window.patchworkViewer.stats());
    await context.close();
    const intervals = track.slice(1).map((p, i) => p.t - track[i].t);
    let distance = 0;
    for (let i = 1; i < track.length; i++) distance += Math.hypot(track[i].x - track[i - 1].x, track[i].z - track[i - 1].z);
    return {
        frames: track.length, frame_ms_mean: round(track.length > 1 ? (track.at(-1).t - track[0].t) / (track.length - 1) : null),
        frame_ms_median: round(percentile(intervals, 0.5)), frame_ms_p99: round(percentile(intervals, 0.99)),
        distance_m: Math.round(distance), ground_tiles: stats.groundTiles, waits: stats.groundWaits,
    };
}

const browser = await chromium.launch({
    executablePath: '/usr/bin/chromium',
    headless: true,
    args: ['--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--ignore-gpu-blocklist'],
});
try {
    const tileset = await (await fetch(new URL('tileset.json', server))).json();
    const [sx, , sz] = tileset.asset.extras.patchwork.camera.position;
    const ground = (await (await fetch(new URL(`height?at=${sx},${sz}`, server))).json()).ground_m[0];
    const view = (y, pitch = -10) => `x=${sx}&y=${y.toFixed(2)}&z=${sz}&heading=124.5&pitch=${pitch}&mode=fly`;

    await farView(browser);  // warms the server: every tile of the far view built and kept
    const far = [];
    for (let k = 0; k < loads; k++) far.push(await farView(browser));

    // Two rounds of each pair, alternating: the ground on, then off.
    const pair = async (keysBefore, keys, view) => {
        const rounds = [];
        for (let k = 0; k < 2; k++) {
            rounds.push({ ground: await move(browser, '', view, keysBefore, keys), ground_off: await move(browser, '?ground=off', view, keysBefore, keys) });
        }
        return { rounds, mean_ratio: rounds.map(r => round(r.ground.frame_ms_mean / r.ground_off.frame_ms_mean * 100) / 100) };
    };
    const walking = await pair(['KeyF'], ['KeyW'], view(ground + 1.7));
    const flyLevel = await pair([], ['ShiftLeft', 'KeyW'], view(ground + 80, 0));
    const skim = await move(browser, '', view(ground + 80), [], ['ShiftLeft', 'KeyW']);
    console.log(JSON.stringify({
        far_view_ms: far, far_view_ms_median: percentile(far, 0.5),
        walking_against_level_ground_off: walking,
        fly_level_run_against_ground_off: flyLevel,
        fly_down_and_skim_run: skim,
    }, null, 1));
} finally {
    await browser.close();
}
