#!/usr/bin/env python3
"""Batches of any size in constant memory: total time and peak RSS of `dhik ik --targets` on 1e5,
1e6 and 1e7 random reachable puma560 targets, CSV and JSON Lines out. With --baseline BINARY, the
same for another dhik (an older build) on the CSV rows up to --baseline-max targets, the two
alternating run by run, so that their ratio is measured under the same load.

    /usr/bin/python3 bench/bench_batch.py [--build build] [--baseline OLD/dhik] [--sizes 1e5 1e6 1e7]
"""
import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time


def run(cmd):
    """(seconds, peak RSS in MB) of one run, from /usr/bin/time."""
    t0 = time.monotonic()
    p = subprocess.run(["/usr/bin/time", "-f", "%M"] + cmd, stdout=subprocess.DEVNULL,
                       stderr=subprocess.PIPE, text=True)
    seconds = time.monotonic() - t0
    if p.returncode not in (0, 1):
        sys.exit(f"bench_batch: {' '.join(cmd)} failed ({p.returncode}): {p.stderr[-500:]}")
    return seconds, int(p.stderr.strip().splitlines()[-1]) / 1024.0


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--build", default=os.environ.get("DHIK_BUILD_DIR", "build"))
    ap.add_argument("--baseline", help="another dhik binary to compare with")
    ap.add_argument("--baseline-max", type=float, default=1e6)
    ap.add_argument("--sizes", nargs="+", type=float, default=[1e5, 1e6, 1e7])
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--threads", type=int, default=0)
    a = ap.parse_args()
    dhik = os.path.join(a.build, "dhik")
    make = os.path.join(a.build, "bench", "make_targets")
    cpu = next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name")), "?")
    print(f"date: {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}; machine: {cpu}, {os.cpu_count()} cores")
    print(f"dhik: {dhik}; threads: {a.threads or 'all cores'}; median of {a.runs} runs")
    print(f"{'binary':<9} {'targets':>9} {'format':<6} {'seconds':>8} {'peak RSS MB':>12} {'targets/s':>10}")
    with tempfile.TemporaryDirectory(prefix="dhik-bench-batch.") as work:
        for n in (int(s) for s in a.sizes):
            targets = os.path.join(work, "targets.csv")
            with open(targets, "w") as f:
                subprocess.run([make, "puma560", str(n), "--seed", "1"], stdout=f, check=True)
            for fmt in ("csv", "jsonl"):
                out = os.path.join(work, "out." + fmt)
                bins = [("this", dhik)]
                if a.baseline and fmt == "csv" and n <= a.baseline_max:
                    bins.append(("baseline", a.baseline))
                times = {name: [] for name, _ in bins}
                for _ in range(a.runs):
                    for name, b in bins:
                        cmd = [b, "ik", "puma560", "--targets", targets, "--out", out]
                        if a.threads:
                            cmd += ["--threads", str(a.threads)]
                        times[name].append(run(cmd))
                        os.remove(out)
                for name, _ in bins:
                    s = statistics.median(t for t, _ in times[name])
                    m = statistics.median(r for _, r in times[name])
                    print(f"{name:<9} {n:>9} {fmt:<6} {s:>8.2f} {m:>12.1f} {n / s:>10.0f}", flush=True)
                if len(bins) == 2:
                    ratio = statistics.median(t for t, _ in times["baseline"]) / statistics.median(
                        t for t, _ in times["this"])
                    print(f"{'':<9} {'':>9} {'':<6} throughput this/baseline: {ratio:.3f}", flush=True)
            os.remove(targets)


if __name__ == "__main__":
    main()
