// A link to a view: the camera in the page URL's fragment, so that a copied link opens the same
// view. The fragment is URL query syntax:
//
//   #x=1234.50&y=87.20&z=-310.00&heading=135.00&pitch=-12.50&mode=fly
//
// x, y, z: the eye in world metres (x east, y up, z south: tileset.json's extras frame);
// heading: degrees clockwise from north (the world's -z) towards east, any finite value (taken
// mod 360); pitch: degrees above the horizon, -89.9 .. 89.9; mode: fly or walk (fly when left
// out). Anything else in the fragment is an error, reported, never thrown: the page then opens
// its default view.

/** The farthest a link may place the eye [Units: metres] (the generator's doubles hold cm there). */
const MAX_COORDINATE_M = 1e9;
export const MAX_PITCH_DEG = 89.9;
const KEYS = ['x', 'y', 'z', 'heading', 'pitch', 'mode'];

/**
 * The view in `hash` (location.hash, with or without its '#'): { view } with view =
 * { position: [x, y, z], headingDeg, pitchDeg, mode }, { error } saying what is wrong, or null for
 * an empty fragment.
 */
export function parseViewLink(hash) {
    const text = String(hash ?? '').replace(/^#/, '');
    if (text === '') return null;
    let params;
    try {
        params = new URLSearchParams(text);
    } catch (error) {
        return { error: `the fragment is not key=value pairs (${error.message})` };
    }
    for (const key of params.keys()) {
        if (!KEYS.includes(key)) return { error: `unknown key '${key.slice(0, 32)}' (the view's keys: ${KEYS.join(', ')})` };
        if (params.getAll(key).length > 1) return { error: `'${key}' is given twice` };
    }
    const number = (key, lo, hi) => {
        const raw = params.get(key);
        if (raw === null) throw new Error(`'${key}' is missing`);
        const value = raw.trim() === '' ? NaN : Number(raw);
        if (!Number.isFinite(value)) throw new Error(`'${key}' is '${raw.slice(0, 32)}', not a number`);
        if (value < lo || value > hi) throw new Error(`'${key}' is ${value}, outside ${lo} .. ${hi}`);
        return value + 0;  // -0 reads as 0
    };
    try {
        const position = ['x', 'y', 'z'].map(key => number(key, -MAX_COORDINATE_M, MAX_COORDINATE_M));
        const headingDeg = ((number('heading', -Infinity, Infinity) % 360) + 360) % 360;
        const pitchDeg = number('pitch', -MAX_PITCH_DEG, MAX_PITCH_DEG);
        const mode = params.get('mode') ?? 'fly';
        if (mode !== 'fly' && mode !== 'walk') throw new Error(`'mode' is '${mode.slice(0, 32)}', not fly or walk`);
        return { view: { position, headingDeg, pitchDeg, mode } };
    } catch (error) {
        return { error: error.message };
    }
}

/** The fragment (without '#') for a view of the form parseViewLink gives. */
export function formatViewLink({ position, headingDeg, pitchDeg, mode }) {
    const [x, y, z] = position.map(v => v.toFixed(2));
    const heading = (((headingDeg % 360) + 360) % 360).toFixed(2);
    return `x=${x}&y=${y}&z=${z}&heading=${heading}&pitch=${pitchDeg.toFixed(2)}&mode=${mode}`;
}
