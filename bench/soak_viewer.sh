#!/usr/bin/env bash
# The viewer flying its autopilot for a long while, headless (Xvfb, Mesa's llvmpipe here): a
# short run of the first tenth of the frames, then the whole run, each with its stats file
# (the long one with the viewer's memory samples, every 10 s). Reports the frame p99 of both
# (after the first full view), the peak of resident tiles, at the end of the first quarter, of
# the first half and at the end: the resident memory, the renderer's buffer bytes, the uploaded
# tiles' heap bytes and the rest; and the lowest and highest resident memory over the second
# half. SOAK_SAMPLES=FILE keeps every sample. Not in CI.
#   bench/soak_viewer.sh [BUILD_DIR] [SECONDS]     (default build, 600)
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
seconds=${2:-600}
viewer=$build/patchwork-viewer
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
xvfb=(xvfb-run -a -s "-screen 0 1280x720x24")

# Frames a second on this machine, from a short calibration run.
"${xvfb[@]}" "$viewer" --frames 120 --autopilot --stats-json "$work/calibrate.json" >/dev/null 2>&1
fps=$(python3 -c "import json; s = json.load(open('$work/calibrate.json')); print(s['frames'] / s['seconds'])")
frames=$(python3 -c "print(max(600, int($fps * $seconds)))")
echo "== $frames frames (about $seconds s at $(printf '%.1f' "$fps") frames/s), and the first $((frames / 10)) alone"
"${xvfb[@]}" "$viewer" --frames $((frames / 10)) --autopilot --stats-json "$work/short.json" >/dev/null 2>&1
"${xvfb[@]}" "$viewer" --frames "$frames" --autopilot --stats-json "$work/long.json" >/dev/null 2>&1
python3 - "$work/short.json" "$work/long.json" "${SOAK_SAMPLES:-}" <<'PY'
import json, sys
short, long_ = (json.load(open(p)) for p in sys.argv[1:3])
samples = long_["memory_samples"]
if sys.argv[3]:
    json.dump(samples, open(sys.argv[3], "w"), indent=0)
end = samples[-1]
at = lambda share: next(m for m in samples if m["s"] >= end["s"] * share)
quarter, half = at(0.25), at(0.5)
second_half = [m for m in samples if m["s"] >= half["s"]]
# What the resident memory holds besides the renderer's buffers (on llvmpipe, in this process)
# and the uploaded tiles' arrays: the allocator's free lists, the driver's own, the rest.
rest = lambda m: m["rss_mib"] - m["buffer_mib"] - m["tile_mib"]
three = lambda f: [round(f(m), 1) for m in (quarter, half, end)]
print(json.dumps({
    "frames": long_["frames"], "seconds": round(long_["seconds"], 1), "distance_km": round(long_["distance_m"] / 1000, 1),
    "frame_ms_p99_flying_first_tenth": short["frame_ms_p99_flying"], "frame_ms_p99_flying_whole": long_["frame_ms_p99_flying"],
    "frame_ms_median_flying_whole": long_["frame_ms_median_flying"],
    "peak_tiles_resident_first_tenth": short["peak_tiles_resident"], "peak_tiles_resident_whole": long_["peak_tiles_resident"],
    "at_quarter_half_end": {"rss_mib": three(lambda m: m["rss_mib"]), "buffer_mib": three(lambda m: m["buffer_mib"]),
                            "tile_mib": three(lambda m: m["tile_mib"]), "rest_mib": three(rest),
                            "resident_tiles": [m["resident"] for m in (quarter, half, end)]},
    "rss_mib_second_half": [round(min(m["rss_mib"] for m in second_half), 1), round(max(m["rss_mib"] for m in second_half), 1)],
    "peak_rss_mb": long_["peak_rss_mb"], "tiles_generated": long_["tiles_generated"], "tiles_failed": long_["tiles_failed"],
}, indent=1))
PY
