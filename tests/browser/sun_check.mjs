// Renders scene.glb in three.js (tests/browser/sun.html) in headless chromium at three
// settings and prints one JSON line each: three.js's defaults (no tone mapping), and AgX and
// Linear tone mapping at the exposure docs/export.md recommends (1/683: three.js takes the glTF
// sun's lux without Blender's 683 lm/W). Exits 1 when the recommended settings clip or darken
// the terrain, or when the defaults do not clip it (then the advice of docs/export.md is stale).
//   node sun_check.mjs URL   (a directory served over HTTP holding sun.html, scene.glb and three/)
import { chromium } from 'playwright-core';

const base = process.argv[2];
const browser = await chromium.launch({ executablePath: '/usr/bin/chromium',
  args: ['--use-gl=swiftshader', '--enable-unsafe-swiftshader', '--ignore-gpu-blocklist'] });
const figures = {};
for (const [name, query] of [['defaults', ''], ['agx', '?tm=agx&exp=' + 1 / 683], ['linear', '?tm=linear&exp=' + 1 / 683]]) {
  const page = await browser.newPage();
  await page.goto(`${base}/sun.html${query}`);
  await page.waitForFunction(() => window.result, null, { timeout: 120000 });
  figures[name] = await page.evaluate(() => window.result);
  console.log(`three.js ${name}: ${JSON.stringify(figures[name])}`);
  await page.close();
}
await browser.close();
const problems = [];
for (const name of ['agx', 'linear']) {
  const f = figures[name];
  if (f.error) problems.push(`${name}: ${f.error}`);
  else {
    if (f.clipped_share > 0.02) problems.push(`${name}: ${(100 * f.clipped_share).toFixed(1)}% of the terrain clipped`);
    if (f.black_share > 0.02 || f.mean_display_value < 0.15) problems.push(`${name}: the terrain is dark (mean ${f.mean_display_value.toFixed(2)})`);
  }
}
if (!(figures.defaults.clipped_share > 0.5)) problems.push('at three.js defaults the terrain no longer clips: revisit docs/export.md');
for (const p of problems) console.error(`sun_check: ${p}`);
process.exit(problems.length ? 1 : 0);
