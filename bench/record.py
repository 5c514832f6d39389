#!/usr/bin/env python3
"""Measures the generator's figures on this machine and records them in bench/results/MACHINE.csv.

usage: bench/record.py MACHINE [--build build] [--runs 3]

Runs `build/patchwork bench` RUNS times (alternating nothing: one binary) and
`build/bench/patchwork_bench` once, and writes their figures as rows of bench/results/MACHINE.csv
(the schema of scripts/perf-table.py): the values of the bench runs as ranges over the runs, the
Google Benchmark rows as measured. Rows of the file whose command this script runs are replaced;
every other row (the server's, the viewer's, CI's, entered from their own commands) is kept. The
machine row is written from /proc/cpuinfo and the compiler when the file is new. Then run
scripts/perf-table.py to put the table into docs/performance.md.
"""
import argparse
import csv
import io
import json
import os
import pathlib
import platform
import subprocess
import sys
import tempfile

ROOT = pathlib.Path(__file__).resolve().parent.parent
BENCH = "build/patchwork bench"
GBENCH = "build/bench/patchwork_bench"

# Google Benchmark rows kept: name in the JSON -> (figure, unit, scale from its time unit to unit).
GOOGLE = {
    "BM_WholeTile/0/repeats:5_median": ("whole tile, adaptive mesher, 16 tiles from lowland to mountains (BM_WholeTile/0)", "ms"),
    "BM_WholeTile/1/repeats:5_median": ("whole tile, the paper's sampler (BM_WholeTile/1)", "ms"),
    "BM_StageHeights": ("heights stage (BM_StageHeights)", "ms"),
    "BM_StageFields": ("fields stage (BM_StageFields)", "ms"),
    "BM_StageBorder": ("border stage of tile (1, 2), a side on a level-1 line (BM_StageBorder)", "ms"),
    "BM_StageMeshAdaptive": ("adaptive mesh stage, 16 tiles (BM_StageMeshAdaptive)", "ms"),
    "BM_StageScatter": ("scatter stage (BM_StageScatter)", "ms"),
    "BM_StageWater": ("water stage (BM_StageWater)", "ms"),
    "BM_WholeTileLevel/0": ("level-0 tile (BM_WholeTileLevel/0)", "ms"),
    "BM_WholeTileLevel/2": ("level-2 tile (BM_WholeTileLevel/2)", "ms"),
    "BM_WholeTileLevel/4": ("level-4 tile (BM_WholeTileLevel/4)", "ms"),
    "BM_WholeTileLevel/6": ("level-6 tile (BM_WholeTileLevel/6)", "ms"),
    "BM_WholeTileLevel/8": ("level-8 tile (BM_WholeTileLevel/8)", "ms"),
    "BM_WholeTileLevel/12": ("level-12 tile (BM_WholeTileLevel/12)", "ms"),
    "BM_WholeTileSpread/iterations:291": ("level-0 tiles spread over the world (BM_WholeTileSpread)", "ms"),
    "BM_SelectHorizonCut": ("selecting the cut of a view to the horizon, warm (BM_SelectHorizonCut)", "us"),
    "BM_StitchHorizonCut": ("stitching a whole cut of 88 tiles (BM_StitchHorizonCut)", "ms"),
    "BM_GenerateAllThreads/8/real_time": ("generation, all threads, 8×8 tiles (BM_GenerateAllThreads/8)", "ms"),
    "BM_GenerateAllThreads/16/real_time": ("generation, all threads, 16×16 tiles (BM_GenerateAllThreads/16)", "ms"),
    "BM_BakeAllThreads/8/real_time": ("bake, all threads, 8×8 tiles (BM_BakeAllThreads/8)", "ms"),
    "BM_BakeAllThreads/16/real_time": ("bake, all threads, 16×16 tiles (BM_BakeAllThreads/16)", "ms"),
    "BM_BakeOneThread/16/real_time": ("bake, one worker, 16×16 tiles (BM_BakeOneThread/16)", "ms"),
    "BM_EncodeOneThread": ("encoding a tile for the cache, one thread (BM_EncodeOneThread)", "ms"),
    "BM_TileGlbOneThread/0": ("a tile's binary glTF, uncompressed, one thread (BM_TileGlbOneThread/0)", "ms"),
    "BM_TileGlbOneThread/1": ("a tile's binary glTF, meshopt, one thread (BM_TileGlbOneThread/1)", "ms"),
    "BM_TileGlbOneThread/2": ("a mountain tile's binary glTF, uncompressed, one thread (BM_TileGlbOneThread/2)", "ms"),
    "BM_TileGlbOneThread/3": ("a mountain tile's binary glTF, meshopt, one thread (BM_TileGlbOneThread/3)", "ms"),
    "BM_ServedTileOneThread/0": ("a tile built and made GLB, uncompressed, one thread (BM_ServedTileOneThread/0)", "ms"),
    "BM_ServedTileOneThread/1": ("a tile built and made GLB, meshopt, one thread (BM_ServedTileOneThread/1)", "ms"),
    "BM_ServedTileOneThread/2": ("a mountain tile built and made GLB, uncompressed, one thread (BM_ServedTileOneThread/2)", "ms"),
    "BM_ServedTileOneThread/3": ("a mountain tile built and made GLB, meshopt, one thread (BM_ServedTileOneThread/3)", "ms"),
    "BM_ReadDecodeOneThread": ("read and decode from a warm cache, one thread (BM_ReadDecodeOneThread)", "ms"),
    "BM_FbmBatchOurs": ("our batch fBm, 8 octaves over 259×259 (BM_FbmBatchOurs)", "ms"),
    "BM_FbmGlmSimplex": ("glm::simplex fBm, the same octaves and grid (BM_FbmGlmSimplex)", "ms"),
}
for k in range(6):
    GOOGLE[f"BM_MeshImage/{k}/repeats:5/manual_time_median"] = (
        f"mesh-image, warm, two threads, {'ref-tile257' if k < 4 else 'ref-world1025'}, "
        f"e = {['0.01', '0.005', '0.002', '0.001', '0.005', '0.001'][k]} (BM_MeshImage/{k})", "ms")

SCALE = {("ns", "ms"): 1e-6, ("us", "ms"): 1e-3, ("ms", "ms"): 1.0, ("ns", "us"): 1e-3, ("us", "us"): 1.0, ("ms", "us"): 1e3}


def fmt(v):
    """A figure to three significant digits, as the tables give them."""
    return f"{v:.3g}" if abs(v) < 1000 else f"{v:.0f}"


def span(values):
    lo, hi = min(values), max(values)
    return fmt(lo) if fmt(lo) == fmt(hi) else f"{fmt(lo)}–{fmt(hi)}"


def bench_runs(build, runs):
    """patchwork bench's CSV rows of each run: {(section, name): value}."""
    out = []
    for _ in range(runs):
        with tempfile.TemporaryDirectory() as d:
            path = os.path.join(d, "bench.csv")
            subprocess.run([f"{build}/patchwork", "bench", "--csv", path], check=True, stdout=subprocess.DEVNULL)
            with open(path, newline="") as f:
                out.append({(r["section"], r["name"]): float(r["value"]) for r in csv.DictReader(f)})
    return out


def bench_rows(runs):
    get = lambda section, name: [r[(section, name)] for r in runs]
    ratio = lambda a, b: [x / y for x, y in zip(a, b)]
    median, p95 = get("tile", "median"), get("tile", "p95")
    single, all_ = get("throughput", "single_thread"), get("throughput", "all_threads")
    return [
        ("tile median, 32 default level-0 tiles, one thread", span(median), "ms"),
        ("heights stage median, the same tiles", span(get("stage", "heights")), "ms"),
        ("mesh stage median, the same tiles", span(get("stage", "mesh")), "ms"),
        ("p95 tile against the tile median", span(ratio(p95, median)), "×"),
        ("the process's first tile against the warm median", span(get("tile", "first_cold_over_warm_median")), "×"),
        ("tiles/s, one thread", span(single), "tiles/s"),
        ("tiles/s, all threads", span(all_), "tiles/s"),
        ("all threads against one thread", span(ratio(all_, single)), "×"),
        ("triangles per tile", span(get("tile", "triangles")), "triangles"),
    ]


def google_rows(build):
    with tempfile.TemporaryDirectory() as d:
        path = os.path.join(d, "g.json")
        subprocess.run([f"{build}/bench/patchwork_bench", f"--benchmark_out={path}", "--benchmark_out_format=json"], check=True,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        with open(path) as f:
            data = json.load(f)
    rows = []
    ms = {b["name"]: b["real_time"] * SCALE[(b["time_unit"], "ms")] for b in data["benchmarks"] if "real_time" in b}
    for size in (16, 8):
        g, k = ms.get(f"BM_GenerateAllThreads/{size}/real_time"), ms.get(f"BM_BakeAllThreads/{size}/real_time")
        if g and k:
            rows.append((f"bake's tiles/s against plain generation's, {size}×{size} tiles, all threads", f"{100 * g / k:.0f}", "%",
                         f"BM_BakeAllThreads/{size}"))
    one, two = ms.get("BM_BakeOneThread/16/real_time"), ms.get("BM_BakeAllThreads/16/real_time")
    if one and two:
        rows.append(("bake, 16×16 tiles, all threads against one worker", f"{one / two:.2f}", "×", "BM_BakeOneThread/16"))
    for b in data["benchmarks"]:
        if b["name"] not in GOOGLE:
            continue
        figure, unit = GOOGLE[b["name"]]
        rows.append((figure, fmt(b["real_time"] * SCALE[(b["time_unit"], unit)]), "µs" if unit == "us" else unit, b["name"]))
        if b["name"] == "BM_MeshImage/5/repeats:5/manual_time_median":
            tri = [x["tri_vs_hmm"] for x in data["benchmarks"] if x["name"].startswith("BM_MeshImage/") and x["name"].endswith("_median")]
            rows.append(("mesh-image triangles against hmm's at the same bound, all six rows", span(tri), "×", b["name"]))
        if b["name"] == "BM_WholeTile/0/repeats:5_median":
            rows.append(("allocations per warm tile (allocs/tile of BM_WholeTile/0)", fmt(b["allocs/tile"]), "allocations", b["name"]))
    return rows


def machine_description():
    info = {}
    with open("/proc/cpuinfo") as f:
        for line in f:
            if ":" in line:
                k, v = (s.strip() for s in line.split(":", 1))
                info.setdefault(k, v)
    flags = info.get("flags", "").split()
    simd = "AVX-512" if "avx512f" in flags else "AVX2, no AVX-512" if "avx2" in flags else "SSE2"
    ghz = float(info.get("bogomips", "0")) / 2000.0
    cores = os.cpu_count()
    mem = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES") / 2**30
    gcc = subprocess.run(["g++", "-dumpfullversion"], capture_output=True, text=True).stdout.strip()
    return (f"{cores} cores of an {info.get('model name', 'unknown CPU')} (family {info.get('cpu family')}, model "
            f"{info.get('model')}) at {ghz:.1f} GHz in a VM; {simd}; {mem:.0f} GiB; {platform.freedesktop_os_release().get('PRETTY_NAME', 'Linux')}, "
            f"g++ {gcc}, Release build.")


def main():
    ap = argparse.ArgumentParser(description="Measures and records this machine's generator figures.")
    ap.add_argument("machine")
    ap.add_argument("--build", default="build")
    ap.add_argument("--runs", type=int, default=3)
    a = ap.parse_args()
    path = ROOT / "bench" / "results" / f"{a.machine}.csv"
    kept, description = [], None
    if path.exists():
        with path.open(newline="") as f:
            rows = list(csv.reader(f))
        description = rows[1][1]
        kept = [r for r in rows[2:] if len(r) == 4 and r[3] != BENCH and not r[3].startswith(GBENCH)]
    new = [(f, v, u, BENCH) for f, v, u in bench_rows(bench_runs(a.build, a.runs))]
    new += [(f, v, u, f"{GBENCH} --benchmark_filter='^{name.split('/')[0]}'") for f, v, u, name in google_rows(a.build)]
    out = io.StringIO()
    w = csv.writer(out, lineterminator="\n")
    w.writerow(["figure", "value", "unit", "command"])
    w.writerow(["machine", description or machine_description(), "", ""])
    w.writerows(new + kept)
    path.write_text(out.getvalue(), encoding="utf-8")
    print(f"record: {len(new)} figures measured, {len(kept)} kept, in {path.relative_to(ROOT)}")


if __name__ == "__main__":
    sys.exit(main())
