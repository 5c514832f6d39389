#!/usr/bin/env python3
"""A soak of `patchwork serve`: many clients asking for random tiles across levels for a long
time, against one server with a small memory cache (so it fills early and then evicts).

    python3 bench/soak_serve.py [--build build] [--seconds 600] [--clients 64] [--memory-mb 16]

Every client keeps one keep-alive connection and asks, as fast as it is answered, for a tile
drawn at random from the central 16 x 16 tiles of each level 0..8 (1,620 tiles: far more
than the memory cache holds, so tiles are built, evicted and built again the whole time). All
clients come from one address, so the per-client build cap is raised out of the way. Every
10 s window reports requests, 200s, 503s and the 200s' p50 and p99; the server's resident
memory is sampled every second.

Fails (exit 1) on any answer other than 200 or 503 (503 is the queue's backpressure) or any
connection error; on a p99 that drifts (the last window's above twice the median window's); or
on resident memory growing more than 10% from the end of the first quarter of the run (by then
the memory cache is full) to the end. Under AddressSanitizer the memory is reported, not judged:
its quarantine keeps freed memory. Prints one JSON object with the figures.
"""
import argparse
import http.client
import json
import os
import random
import statistics
import subprocess
import sys
import threading

from running_serve import RunningServe
import time


def rss_mib(pid):
    try:
        with open(f"/proc/{pid}/status") as f:
            for line in f:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1]) / 1024.0
    except OSError:
        pass
    return None


def percentile(values, q):
    if not values:
        return None
    values = sorted(values)
    return values[min(len(values) - 1, int(q * len(values)))]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--build", default="build")
    ap.add_argument("--seconds", type=float, default=600.0)
    ap.add_argument("--clients", type=int, default=64)
    ap.add_argument("--memory-mb", type=int, default=16)
    ap.add_argument("--window", type=float, default=10.0)
    args = ap.parse_args()

    server = RunningServe(args.build, ["--threads", "2", "--memory-mb", str(args.memory_mb), "--builds-per-client", "100000",
                                       "--queue", "256"], "soak")
    port = server.port
    conn = http.client.HTTPConnection("127.0.0.1", port, timeout=30)
    conn.request("GET", "/tileset.json")
    tileset = json.loads(conn.getresponse().read())
    conn.close()
    template = tileset["root"]["content"]["uri"]
    root_level = tileset["root"]["implicitTiling"]["availableLevels"] - 1
    paths = []
    for depth in range(root_level - 8, root_level + 1):  # levels 8 .. 0
        n = 1 << depth
        lo, hi = max(0, n // 2 - 8), min(n, n // 2 + 8)
        for x in range(lo, hi):
            for y in range(lo, hi):
                paths.append("/" + template.replace("{level}", str(depth)).replace("{x}", str(x)).replace("{y}", str(y)))

    start = time.time()
    stop_at = start + args.seconds
    lock = threading.Lock()
    samples = []   # (time since start, status, latency ms)
    errors = []

    def client(seed):
        rng = random.Random(seed)
        c = http.client.HTTPConnection("127.0.0.1", port, timeout=30)
        while time.time() < stop_at:
            path = rng.choice(paths)
            t0 = time.time()
            try:
                c.request("GET", path)
                r = c.getresponse()
                r.read()
                status = r.status
            except (OSError, http.client.HTTPException) as e:
                with lock:
                    errors.append(f"{path}: {e!r}")
                c.close()
                c = http.client.HTTPConnection("127.0.0.1", port, timeout=30)
                continue
            t1 = time.time()
            with lock:
                samples.append((t1 - start, status, (t1 - t0) * 1000.0))
            if status not in (200, 503):
                with lock:
                    errors.append(f"{path}: status {status}")
            if status == 503:
                time.sleep(0.05)  # as a client honouring Retry-After would, sooner
        c.close()

    rss = []  # (time since start, MiB)
    threads = [threading.Thread(target=client, args=(k,)) for k in range(args.clients)]
    for t in threads:
        t.start()
    while time.time() < stop_at:
        r = rss_mib(server.pid)
        if r is not None:
            rss.append((time.time() - start, r))
        time.sleep(1.0)
    for t in threads:
        t.join()
    # A sanitized build loads libasan: its quarantine keeps freed memory, so RSS is not judged.
    ldd = subprocess.run(["ldd", os.path.join(args.build, "patchwork-serve")], capture_output=True, text=True).stdout
    sanitized = "libasan" in ldd
    server.stop()

    windows = []
    w = 0.0
    while w < args.seconds - 1e-9:
        inside = [s for s in samples if w <= s[0] < w + args.window]
        ok = [s[2] for s in inside if s[1] == 200]
        windows.append({"from_s": round(w, 1), "requests": len(inside), "ok": len(ok),
                        "busy": sum(1 for s in inside if s[1] == 503),
                        "p50_ms": round(percentile(ok, 0.5), 2) if ok else None,
                        "p99_ms": round(percentile(ok, 0.99), 2) if ok else None})
        w += args.window
    p99s = [x["p99_ms"] for x in windows[1:] if x["p99_ms"] is not None]
    quarter = [r for t, r in rss if t >= args.seconds / 4]
    rss_quarter, rss_end = (quarter[0], rss[-1][1]) if quarter and rss else (None, None)
    growth = (rss_end / rss_quarter - 1.0) if rss_quarter else None
    result = {
        "seconds": args.seconds, "clients": args.clients, "memory_mb": args.memory_mb, "distinct_tiles": len(paths),
        "requests": len(samples), "ok": sum(1 for s in samples if s[1] == 200), "busy": sum(1 for s in samples if s[1] == 503),
        "errors": len(errors), "first_errors": errors[:5],
        "p99_ms_median_window": round(statistics.median(p99s), 2) if p99s else None,
        "p99_ms_last_window": windows[-1]["p99_ms"] if windows else None,
        "rss_mib_quarter": round(rss_quarter, 1) if rss_quarter else None, "rss_mib_end": round(rss_end, 1) if rss_end else None,
        "rss_growth_after_quarter": round(growth, 3) if growth is not None else None,
        "rss_judged": not sanitized, "windows": windows,
    }
    failures = []
    if errors:
        failures.append(f"{len(errors)} answers other than 200 or 503, or connection errors (first: {errors[0]})")
    if not result["ok"]:
        failures.append("no tile was answered")
    if p99s and windows[-1]["p99_ms"] is not None and windows[-1]["p99_ms"] > 2.0 * statistics.median(p99s):
        failures.append(f"p99 drifted: the last window's {windows[-1]['p99_ms']} ms against a median window's {statistics.median(p99s)} ms")
    if not sanitized and growth is not None and growth > 0.10:
        failures.append(f"resident memory grew {100 * growth:.1f}% after the first quarter ({rss_quarter:.1f} -> {rss_end:.1f} MiB)")
    result["failures"] = failures
    print(json.dumps(result, indent=1))
    sys.exit(1 if failures else 0)


if __name__ == "__main__":
    main()
