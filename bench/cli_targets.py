#!/usr/bin/python3
"""The whole-process targets of docs/performance.md, as a user's CI script sees them: each command run 5 times,
the median wall time and the largest peak RSS (wait4's ru_maxrss) printed next to the target.

  1. hilt run acceptance-1.0 --yes        <= 3 s wall
  2. hilt analyze CAPTURE_2H --json       <= 0.2 s wall, <= 128 MB peak
  3. hilt decode --json, 7 MB and 131 MB  peak RSS about equal (constant memory)

The captures are those of the first run (capture.rins, about 2 h, and capture-verify.rins, about
7 min). Wall times depend on the machine's load: the load average is printed with them.

Usage: bench/cli_targets.py build/default/harness/hilt [--runs 5]
Not part of ctest (about 30 s)."""
import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time

MB = 1024 * 1024


def measure(cmd, cwd):
    """Wall seconds, CPU seconds (user + sys) and peak RSS in bytes of one run of cmd."""
    start = time.monotonic()
    with open(os.devnull, "wb") as null:
        p = subprocess.Popen(cmd, cwd=cwd, stdout=null, stderr=null)
        _, status, usage = os.wait4(p.pid, 0)
    wall = time.monotonic() - start
    if os.waitstatus_to_exitcode(status) != 0:
        sys.exit(f"{' '.join(cmd)} failed (exit {os.waitstatus_to_exitcode(status)})")
    return wall, usage.ru_utime + usage.ru_stime, usage.ru_maxrss * 1024


def repeat(cmd, cwd, runs, setup=None):
    results = []
    for _ in range(runs):
        if setup:
            setup()
        results.append(measure(cmd, cwd))
    wall = statistics.median(r[0] for r in results)
    cpu = statistics.median(r[1] for r in results)
    rss = max(r[2] for r in results)
    return wall, cpu, rss


def row(what, figure, target, ok):
    print(f"{what:<44} {figure:>22}  {target:<18} {'ok' if ok else 'MISS'}")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("hilt")
    ap.add_argument("--runs", type=int, default=5)
    args = ap.parse_args()
    hilt = os.path.abspath(args.hilt)
    with tempfile.TemporaryDirectory(prefix="hilt_cli_targets_") as tmp:
        db = os.path.join(tmp, "bench.db")

        print(f"load average {os.getloadavg()[0]:.2f} (1 min) before; {args.runs} runs each, "
              "median wall and CPU, largest peak RSS")
        # Kept: the last run's captures are the analyze and decode inputs.
        run_cmd = [hilt, "run", "acceptance-1.0", "--yes", "--db", db]
        wall, cpu, rss = repeat(run_cmd, tmp, args.runs, setup=lambda: subprocess.run(
            ["rm", "-rf", db, os.path.join(tmp, "bench-runs")], check=True))
        row("1. hilt run acceptance-1.0", f"{wall:.2f} s ({cpu:.2f} CPU, {rss / MB:.0f} MB)",
            "<= 3 s wall", wall <= 3.0)

        run_dir = os.path.join(tmp, "bench-runs", "run-1")
        capture = os.path.join(run_dir, "capture.rins")
        verify = os.path.join(run_dir, "capture-verify.rins")
        wall, cpu, rss = repeat([hilt, "analyze", capture, "--json"], tmp, args.runs)
        size = os.path.getsize(capture) / 1e6
        row(f"2. hilt analyze ({size:.0f} MB capture) wall", f"{wall:.3f} s ({cpu:.3f} CPU)",
            "<= 0.2 s wall", wall <= 0.2)
        row("   hilt analyze peak RSS", f"{rss / MB:.0f} MB", "<= 128 MB", rss <= 128 * MB)

        peaks = []
        for path in (verify, capture):
            wall, cpu, rss = repeat([hilt, "decode", path, "--json"], tmp, args.runs)
            peaks.append(rss)
            row(f"3. hilt decode --json ({os.path.getsize(path) / 1e6:.0f} MB)",
                f"{wall:.3f} s, {rss / MB:.1f} MB", "", True)
        ratio = peaks[1] / peaks[0]
        row("   peak RSS 131 MB / 7 MB capture", f"{ratio:.2f}", "~1 (<= 1.1)", ratio <= 1.1)
        print(f"load average {os.getloadavg()[0]:.2f} (1 min) after")


if __name__ == "__main__":
    main()
