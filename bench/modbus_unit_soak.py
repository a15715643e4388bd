#!/usr/bin/python3
"""Soak of the Modbus unit link (docs/rins-link.md): `hilt sim --unit-modbus-port 0
--time-scale 1` and `hilt capture --link modbus-tcp:...` for N minutes of wall time, then the
records captured against wall time x 200 Hz, loss, duplicates, failed polls and hilt capture's CPU
(user + sys, from the child's rusage) as % of one core against the 2 % target. Exit 1 when a
record was lost or duplicated (or the capture failed), 0 otherwise.

Usage: bench/modbus_unit_soak.py [--minutes 10] [--hilt build/default/harness/hilt] [--keep DIR]
"""
import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time

NAV_HZ = 200
CPU_TARGET_PCT = 2.0


def nav_counters(path):
    """Counters of the NAV frames of a capture, in file order (RINS-SER-1: AA 55 id len ... crc)."""
    data = open(path, "rb").read()
    out, i = [], 0
    while i + 6 <= len(data):
        if data[i] != 0xAA or data[i + 1] != 0x55:
            i += 1
            continue
        ident, length = data[i + 2], data[i + 3]
        if ident == 0x01 and length == 84:
            out.append(int.from_bytes(data[i + 4:i + 8], "little"))
        i += 6 + length
    return out


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--minutes", type=float, default=10.0)
    ap.add_argument("--hilt", default=os.path.join(here, "..", "build", "default", "harness", "hilt"))
    ap.add_argument("--keep", help="write the capture and sidecar here (default: a temp dir)")
    a = ap.parse_args()
    work = a.keep or tempfile.mkdtemp(prefix="hilt-mb-soak-")
    os.makedirs(work, exist_ok=True)
    out = os.path.join(work, "soak.rins")
    if os.path.exists(out):
        os.remove(out)

    sim = subprocess.Popen([a.hilt, "sim", "--unit-modbus-port", "0", "--time-scale", "1"],
                           stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
    try:
        sim.stdout.readline()  # the serial stream's pty
        spec = sim.stdout.readline().strip()  # modbus-tcp:127.0.0.1:PORT?unit=1
        if not spec.startswith("modbus-tcp:"):
            print("hilt sim printed no Modbus link spec:", spec, file=sys.stderr)
            return 2
        duration_s = a.minutes * 60
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        start = time.monotonic()
        cap = subprocess.run([a.hilt, "capture", "--link", spec, "--out", out,
                              "--duration", str(duration_s)],
                             stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        wall = time.monotonic() - start
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
    finally:
        sim.terminate()
        sim.wait(10)
    load = os.getloadavg()
    if cap.returncode != 0:
        print("hilt capture failed:", cap.stderr.strip().splitlines()[-1:], file=sys.stderr)
        return 1
    side = json.load(open(os.path.splitext(out)[0] + ".json"))
    ls, frames = side["link_stats"], side["stats"]["frames"]
    counters = nav_counters(out)
    records = len(counters)
    duplicates = records - len(set(counters))
    span = counters[-1] - counters[0] + 1 if counters else 0
    user, sys_ = after.ru_utime - before.ru_utime, after.ru_stime - before.ru_stime
    cpu_pct = 100.0 * (user + sys_) / wall
    expected = side["duration_s"] * NAV_HZ
    lost = ls["records_lost"] + (span - records + duplicates)
    print(f"soak: {a.minutes:g} min of hilt capture over Modbus TCP at --time-scale 1 ({wall:.1f} s wall)")
    print(f"  records captured   {records}  (wall time x {NAV_HZ} Hz: {expected:.0f}; "
          f"{records - expected:+.0f} = the FIFO's backlog at the start)")
    print(f"  counters           {counters[0] if counters else '-'}..{counters[-1] if counters else '-'}"
          f", span {span}, counter gaps {frames['counter_gaps']}")
    print(f"  loss               {lost}  (FIFO overflow {ls['records_lost']}, counter jumps "
          f"{ls['counter_jumps']}, restarts {ls['restarts']})")
    print(f"  duplicates         {duplicates}")
    print(f"  polls              {ls['polls']} ({ls['polls'] / wall:.0f}/s), full windows "
          f"{ls['full_windows']}, failed polls {ls['failed_polls']}, reconnects {ls['reconnects']}")
    print(f"  hilt capture CPU   {user:.2f} s user + {sys_:.2f} s sys = {cpu_pct:.2f} % of one core "
          f"(target <= {CPU_TARGET_PCT:g} %: {'met' if cpu_pct <= CPU_TARGET_PCT else 'NOT met'})")
    print(f"  load average       {load[0]:.2f} {load[1]:.2f} {load[2]:.2f} (1/5/15 min, "
          f"{os.cpu_count()} cores)")
    print(f"  files              {out}")
    return 1 if lost > 0 or duplicates > 0 else 0


if __name__ == "__main__":
    sys.exit(main())
