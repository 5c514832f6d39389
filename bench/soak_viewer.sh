#!/usr/bin/env bash
# The viewer flying its autopilot for a long while, headless (Xvfb, Mesa's llvmpipe here): a
# short run of the first tenth of the frames, then the whole run, each with its stats file,
# while the long run's resident memory is sampled every second. Reports the frame p99 of both
# (after the first full view), the peak of resident tiles, and RSS at the end of the first
# quarter and at the end. Not in CI.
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
"${xvfb[@]}" "$viewer" --frames "$frames" --autopilot --stats-json "$work/long.json" >/dev/null 2>&1 &
runner=$!
: >"$work/rss.txt"
start=$SECONDS
while kill -0 "$runner" 2>/dev/null; do
  pid=$(pgrep -n -f "patchwork-viewer --frames $frames" || true)
  [ -n "$pid" ] && awk -v t=$((SECONDS - start)) '/^VmRSS:/ { print t, $2 / 1024 }' "/proc/$pid/status" 2>/dev/null >>"$work/rss.txt" || true
  sleep 1
done
wait "$runner"
python3 - "$work/short.json" "$work/long.json" "$work/rss.txt" <<'PY'
import json, sys
short, long_ = (json.load(open(p)) for p in sys.argv[1:3])
rss = [tuple(map(float, l.split())) for l in open(sys.argv[3]) if l.strip()]
end = rss[-1][0] if rss else 0
quarter = next((r for t, r in rss if t >= end / 4), None)
print(json.dumps({
    "frames": long_["frames"], "seconds": round(long_["seconds"], 1), "distance_km": round(long_["distance_m"] / 1000, 1),
    "frame_ms_p99_flying_first_tenth": short["frame_ms_p99_flying"], "frame_ms_p99_flying_whole": long_["frame_ms_p99_flying"],
    "frame_ms_median_flying_whole": long_["frame_ms_median_flying"],
    "peak_tiles_resident_first_tenth": short["peak_tiles_resident"], "peak_tiles_resident_whole": long_["peak_tiles_resident"],
    "rss_mib_quarter": round(quarter, 1) if quarter else None, "rss_mib_end": round(rss[-1][1], 1) if rss else None,
    "peak_rss_mb": long_["peak_rss_mb"], "tiles_generated": long_["tiles_generated"], "tiles_failed": long_["tiles_failed"],
}, indent=1))
PY
