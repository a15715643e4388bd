#!/usr/bin/python3
"""Acceptance 1.0 against 1.1 on the simulated rig (docs/procedures.md, precision-targeted schemes): for each noise grade (the ICD's
random walks times 1, 3 and 10) and seed, `hilt run` of both versions; per grade and version the
verdicts, the rig time per unit (the steps' rig times, virtual time) and the estimate step's
standard errors of dt_ge and dt_ga (median over the seeds), and the targeted scheme's blocks.
This is the table of docs/procedures.md.

Usage: bench/acceptance_table.py build/default/harness/hilt [--seeds 20] [--grades 1,3,10]
Not part of ctest (about 10 min for 20 seeds on one core)."""
import argparse
import json
import os
import re
import statistics
import subprocess
import sys
import tempfile

ARW_DPSH, VRW_UG = 0.0005, 5.0  # the ICD grade (sim/world_config.hpp)
RIG_TIME = re.compile(r"\((?:(\d+):)?(\d+):(\d+) rig time\)")


def run(hilt, db, procedure, grade, seed):
    cmd = [hilt, "run", procedure, "--db", db, "--yes", f"--sim-seed={seed}",
           f"--sim-gyro-arw={ARW_DPSH * grade}", f"--sim-accel-vrw={VRW_UG * grade}"]
    p = subprocess.run(cmd, capture_output=True, text=True, cwd=os.path.dirname(db))
    rig_s = 0
    for m in RIG_TIME.finditer(p.stderr + p.stdout):
        h, mi, s = m.groups()
        rig_s += int(h or 0) * 3600 + int(mi) * 60 + int(s)
    runs = subprocess.run([hilt, "history", "--db", db, "--json"], capture_output=True, text=True)
    run_id = max(r["id"] for r in json.loads(runs.stdout))
    shown = json.loads(subprocess.run([hilt, "show", "--db", db, "--json", str(run_id)],
                                      capture_output=True, text=True).stdout)
    out = {"exit": p.returncode, "rig_s": rig_s, "blocks": None}
    for step in shown["steps"]:
        for m in step["measurements"]:
            if step["name"].startswith("estimate") and m["name"] in ("dt_ge_s", "dt_ga_s"):
                out[m["name"]] = m["std_error"]
            if m["name"] == "blocks":
                out["blocks"] = m["value"]
    return out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("hilt")
    ap.add_argument("--seeds", type=int, default=20)
    ap.add_argument("--grades", default="1,3,10")
    args = ap.parse_args()
    args.hilt = os.path.abspath(args.hilt)
    print("| grade | version | pass/runs | rig time per unit (median) | dt_ge stderr | "
          "dt_ga stderr | blocks (min..max) |")
    print("|---|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as d:
        for grade in [float(g) for g in args.grades.split(",")]:
            for procedure, version in (("acceptance-1.0", "1.0"), ("acceptance", "1.1")):
                rows = [run(args.hilt, f"{d}/hilt.db", procedure, grade, s)
                        for s in range(1, args.seeds + 1)]
                passed = sum(r["exit"] == 0 for r in rows)
                rig = statistics.median(r["rig_s"] for r in rows)
                ge = statistics.median(r["dt_ge_s"] for r in rows)
                ga = statistics.median(r["dt_ga_s"] for r in rows)
                blocks = [r["blocks"] for r in rows if r["blocks"] is not None]
                b = f"{min(blocks):.0f}..{max(blocks):.0f}" if blocks else "-"
                print(f"| {grade:g}x | {version} | {passed}/{len(rows)} | "
                      f"{rig // 3600:.0f} h {rig % 3600 / 60:.0f} min | {ge * 1e6:.2f} us | "
                      f"{ga * 1e6:.2f} us | {b} |", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
