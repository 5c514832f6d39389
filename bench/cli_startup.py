#!/usr/bin/env python3
"""Whole-process figures of the command-line tool: what a user waits for.

usage: bench/cli_startup.py [--patchwork build/patchwork] [--hmm PATH_TO_HMM] [--data data-files/heightmaps] [--runs N]

Prints the median wall time of:
  - /bin/true (the cost of starting any process here) and `patchwork --help`;
  - `patchwork tile` for three tiles, with the tile's own build time (total_ms) taken off: the
    startup and teardown over its work;
  - `patchwork mesh-image --out FILE.stl` on the reference maps, against hmm doing the same
    (`hmm -z 1 -e E`, STL written), when --hmm names an hmm binary
    (github.com/fogleman/hmm, built with its own Makefile: `make release`): the whole
    process, and each program's own meshing time as it reports it (our mesh_ms, hmm's
    "triangulating... S s"), one cold call each, as the ratio of the two medians and as the
    median (and range) of the ratios of each run to the hmm run right after it.
Runs alternate between the programs so that drift on a shared machine hits both alike.
"""
import argparse
import json
import os
import statistics
import subprocess
import tempfile
import time


def wall_ms(cmd):
    start = time.perf_counter()
    r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    ms = (time.perf_counter() - start) * 1000.0
    if r.returncode != 0:
        raise SystemExit(f"cli_startup: {' '.join(cmd)} failed: {r.stderr.decode()[-300:]}")
    return ms, r.stdout.decode()


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--patchwork", default="build/patchwork")
    ap.add_argument("--hmm")
    ap.add_argument("--data", default=os.path.join(os.path.dirname(__file__), "..", "data-files", "heightmaps"))
    ap.add_argument("--runs", type=int, default=21)
    a = ap.parse_args()
    pw = a.patchwork
    tmp = tempfile.mkdtemp()

    t_true = statistics.median(wall_ms(["/bin/true"])[0] for _ in range(a.runs))
    t_help = statistics.median(wall_ms([pw, "--help"])[0] for _ in range(a.runs))
    print(f"/bin/true                 {t_true:7.1f} ms")
    print(f"patchwork --help          {t_help:7.1f} ms  ({t_help - t_true:.1f} ms over /bin/true)")

    over = []
    for k in range(a.runs):
        x, z = [(0, 0), (2, 21), (-3, 5)][k % 3]
        ms, out = wall_ms([pw, "tile", "--x", str(x), "--z", str(z), "--json"])
        over.append(ms - json.loads(out)["total_ms"])
    print(f"patchwork tile            {statistics.median(over):7.1f} ms over the tile's own build time")

    rows = [("ref-tile257.png", e) for e in ("0.01", "0.005", "0.002", "0.001")] + \
           [("ref-world1025.png", e) for e in ("0.005", "0.001")]
    for image, e in rows:
        path = os.path.join(a.data, image)
        if not os.path.exists(path):
            print(f"mesh-image: {path} missing, skipped")
            continue
        ours, theirs, cmd_ms, hmm_ms = [], [], [], []
        runs = a.runs if "257" in image else max(3, a.runs // 4)
        for _ in range(runs):
            ms, out = wall_ms([pw, "mesh-image", "--image", path, "--max-error", e, "--json",
                               "--out", os.path.join(tmp, "ours.stl")])
            ours.append(ms)
            cmd_ms.append(json.loads(out)["mesh_ms"])
            if a.hmm:
                ms, out = wall_ms([a.hmm, "-z", "1", "-e", e, path, os.path.join(tmp, "hmm.stl")])
                theirs.append(ms)
                for l in out.splitlines():
                    if l.startswith("triangulating..."):
                        hmm_ms.append(float(l.split()[-1].rstrip("s")) * 1000.0)
        line = f"mesh-image {image:18s} e={e:6s} {statistics.median(ours):7.1f} ms whole process " \
               f"(mesh_ms {statistics.median(cmd_ms):.1f})"
        if theirs:
            h = statistics.median(theirs)
            line += f"; hmm {h:7.1f} ms: {statistics.median(ours) / h:.2f}x"
        if hmm_ms:
            # Each of our runs against the hmm run right after it: on a machine whose speed
            # swings from minute to minute the pairs share a minute, the two medians need not.
            pairs = [o / h for o, h in zip(cmd_ms, hmm_ms)]
            line += f"; meshing {statistics.median(cmd_ms):.1f} ms against hmm's {statistics.median(hmm_ms):.1f}: " \
                    f"{statistics.median(cmd_ms) / statistics.median(hmm_ms):.2f}x (run by run: median " \
                    f"{statistics.median(pairs):.2f}x, {min(pairs):.2f}-{max(pairs):.2f}x)"
        print(line)


if __name__ == "__main__":
    main()
