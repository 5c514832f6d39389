// A broken rule is reported as one RuleViolation: the URL it was seen at, the rule as the
// comment beside the check cites it, and what was observed against what the rule wants.
// The checks stop at the first one, so the message is all a reader needs to find the bug.

export class RuleViolation extends Error {
  constructor(url, rule, detail) {
    super(`${url}: ${rule}: ${detail}`);
    this.url = url;
    this.rule = rule;
    this.detail = detail;
  }
}

/// Throws a RuleViolation unless `condition` holds. `detail` may be a function, so that the
/// message (often a JSON dump) is only built when the rule is broken.
export function must(condition, url, rule, detail) {
  if (!condition) throw new RuleViolation(url, rule, typeof detail === 'function' ? detail() : detail);
}

export const isInteger = (v) => typeof v === 'number' && Number.isInteger(v);
export const isFiniteNumber = (v) => typeof v === 'number' && Number.isFinite(v);
export const isObject = (v) => v !== null && typeof v === 'object' && !Array.isArray(v);

/// Command-line options of the form `--name value` or `--flag`; the rest are positional.
export function parseArgs(argv, { flags = [] } = {}) {
  const options = {};
  const positional = [];
  for (let i = 0; i < argv.length; i++) {
    const a = argv[i];
    if (!a.startsWith('--')) { positional.push(a); continue; }
    const eq = a.indexOf('=');
    if (eq > 0) { options[a.slice(2, eq)] = a.slice(eq + 1); continue; }
    const name = a.slice(2);
    if (flags.includes(name)) { options[name] = true; continue; }
    if (i + 1 >= argv.length) throw new Error(`option --${name} needs a value`);
    options[name] = argv[++i];
  }
  return { options, positional };
}

/// A positive integer option, or `fallback` when absent; a bad value is a usage error.
export function intOption(options, name, fallback, min = 1) {
  if (options[name] === undefined) return fallback;
  const v = Number(options[name]);
  if (!Number.isInteger(v) || v < min) throw new Error(`--${name} wants an integer >= ${min}, got ${options[name]}`);
  return v;
}

/// A small deterministic PRNG (mulberry32), so that a failing run can be repeated with --seed.
export function seededRandom(seed) {
  let a = seed >>> 0;
  return () => {
    a = (a + 0x6d2b79f5) >>> 0;
    let t = a;
    t = Math.imul(t ^ (t >>> 15), t | 1);
    t ^= t + Math.imul(t ^ (t >>> 7), t | 61);
    return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
  };
}

/// Fisher-Yates shuffle in place with the given random source.
export function shuffle(items, random) {
  for (let i = items.length - 1; i > 0; i--) {
    const j = Math.floor(random() * (i + 1));
    [items[i], items[j]] = [items[j], items[i]];
  }
  return items;
}
