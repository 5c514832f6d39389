// web/view_link.js on its own (no browser): a view written into a fragment reads back as the
// same view, and each kind of malformed fragment is an error that names what is wrong.
//   node view_link_check.mjs        exits 0 when every check holds, 1 naming the first that fails

import { formatViewLink, parseViewLink } from '../../web/view_link.js';

let failures = 0;
function check(ok, what) {
    if (!ok) {
        failures++;
        console.error(`FAIL: ${what}`);
    }
}

// Round trips, at centimetre and hundredth-of-a-degree precision.
for (const view of [
    { position: [128, 51.8, 128], headingDeg: 124.5, pitchDeg: -10, mode: 'fly' },
    { position: [-65535.25, 0.01, 99999.99], headingDeg: 0, pitchDeg: 89.9, mode: 'walk' },
    { position: [1e9, -1e9, 0], headingDeg: 359.99, pitchDeg: -89.9, mode: 'fly' },
]) {
    const fragment = formatViewLink(view);
    const back = parseViewLink(`#${fragment}`);
    check(back && back.view && JSON.stringify(back.view) === JSON.stringify(view), `${JSON.stringify(view)} -> ${fragment} -> ${JSON.stringify(back)}`);
}
// Headings wrap; -0 reads as 0; mode defaults to fly; a fragment without '#' reads the same.
check(parseViewLink('x=1&y=2&z=3&heading=-90&pitch=0').view.headingDeg === 270, 'heading -90 reads as 270');
check(parseViewLink('x=1&y=2&z=3&heading=720&pitch=0').view.headingDeg === 0, 'heading 720 reads as 0');
check(Object.is(parseViewLink('x=-0&y=2&z=3&heading=0&pitch=-0').view.position[0], 0), '-0 reads as 0');
check(parseViewLink('#x=1&y=2&z=3&heading=0&pitch=0').view.mode === 'fly', 'mode defaults to fly');
check(parseViewLink('') === null && parseViewLink('#') === null, 'an empty fragment is no view');

// Malformed: each error names the key and what is wrong with it.
for (const [fragment, named] of [
    ['x=1&y=abc&z=3&heading=0&pitch=0', "'y' is 'abc', not a number"],
    ['x=1&y=2&heading=0&pitch=0', "'z' is missing"],
    ['x=1&y=&z=3&heading=0&pitch=0', "'y' is '', not a number"],
    ['x=1&y=2&z=3&heading=0&pitch=95', "'pitch' is 95, outside"],
    ['x=1e10&y=2&z=3&heading=0&pitch=0', "'x' is 10000000000, outside"],
    ['x=1&y=2&z=3&heading=Infinity&pitch=0', "'heading' is 'Infinity', not a number"],
    ['x=1&y=2&z=3&heading=0&pitch=0&mode=swim', "'mode' is 'swim', not fly or walk"],
    ['x=1&y=2&z=3&heading=0&pitch=0&zoom=2', "unknown key 'zoom'"],
    ['x=1&x=2&y=2&z=3&heading=0&pitch=0', "'x' is given twice"],
    ['%E0%A4%A', "unknown key"],
]) {
    const parsed = parseViewLink(`#${fragment}`);
    check(parsed && typeof parsed.error === 'string' && parsed.error.includes(named),
          `#${fragment}: wanted an error naming "${named}", got ${JSON.stringify(parsed)}`);
}

if (failures) process.exit(1);
console.log('view links: every check holds');
