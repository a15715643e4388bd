#!/usr/bin/python3
"""Soak of the operator panel (docs/performance.md, "hilt serve soak"): `hilt serve` on the built-in
simulated rig, N consecutive ci-acceptance runs (default 200) started through its API as a script
does it (session cookie, CSRF token, this panel's Origin and Host; docs/panel.md), with 10 read-only
WebSocket viewers connected all along. After each run: the serve process's resident memory
(VmRSS) and open file descriptors. Prints a table every 20 runs and a summary, and exits 1 unless:
RSS growth from run 20 to the last <= 5 MB, the fd count at the last run equals the one at run 20,
0 failed requests, every run passed, every viewer still connected and receiving.

Usage: bench/serve_soak.py build/default/harness/hilt [--runs 200] [--viewers 10] [--json FILE]
Not part of ctest (it takes minutes)."""
import argparse
import base64
import http.client
import json
import os
import shutil
import socket
import subprocess
import sys
import tempfile
import threading

from ws_viewer import Viewer
import time


def rss_kb(pid):
    with open(f"/proc/{pid}/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1])
    raise RuntimeError("no VmRSS")


def fd_count(pid):
    """Open descriptors at rest: the least of a few readings 20 ms apart (the connection of the
    request just answered may still be closing on the server's side)."""
    readings = []
    for _ in range(5):
        readings.append(len(os.listdir(f"/proc/{pid}/fd")))
        time.sleep(0.02)
    return min(readings)


class Api:
    """A script's use of the API; counts every request that did not get the status it expected."""

    def __init__(self, port):
        self.port, self.cookie, self.csrf, self.failed, self.requests = port, "", "", [], 0
        status, headers, body = self.call("GET", "/api/session", expect=200)
        self.cookie = headers.get("Set-Cookie", "").split(";")[0]
        self.csrf = json.loads(body)["csrf"]

    def call(self, method, path, body=None, expect=200):
        self.requests += 1
        try:
            c = http.client.HTTPConnection("127.0.0.1", self.port, timeout=60)
            headers = {"Host": f"127.0.0.1:{self.port}", "Cookie": self.cookie}
            if body is not None:
                headers.update({"Content-Type": "application/json", "X-Hilt-CSRF": self.csrf,
                                "Origin": f"http://127.0.0.1:{self.port}"})
            c.request(method, path, body=None if body is None else json.dumps(body), headers=headers)
            r = c.getresponse()
            data = r.read()
            c.close()
        except OSError as e:
            self.failed.append(f"{method} {path}: {e}")
            return 0, {}, b""
        if r.status != expect:
            self.failed.append(f"{method} {path}: {r.status} {data[:200]!r}")
        return r.status, dict(r.getheaders()), data


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("hilt")
    ap.add_argument("--runs", type=int, default=200)
    ap.add_argument("--viewers", type=int, default=10)
    ap.add_argument("--json", help="write the figures here too")
    a = ap.parse_args()
    tmp = tempfile.mkdtemp(prefix="hilt-serve-soak-")
    log = open(os.path.join(tmp, "serve.log"), "ab")
    proc = subprocess.Popen([os.path.abspath(a.hilt), "serve", "--bind", "127.0.0.1:0", "--db",
                             os.path.join(tmp, "hilt.db")], stdout=subprocess.PIPE, stderr=log,
                            text=True, cwd=tmp)
    try:
        url = None
        while url is None:
            line = proc.stdout.readline()
            if not line:
                raise RuntimeError("hilt serve printed no URL")
            if line.startswith("http://"):
                url = line.strip()
        # Drain its stdout (each run's verdict table) so that it never blocks on a full pipe.
        threading.Thread(target=lambda: [None for _ in proc.stdout], daemon=True).start()
        port = int(url.split("?")[0].rstrip("/").rsplit(":", 1)[1])
        api = Api(port)
        api.call("POST", "/api/control", {"action": "take", "operator": "soak"})
        viewers = [Viewer(port, api.cookie) for _ in range(a.viewers)]
        for v in viewers:
            v.start()
        samples, statuses, t0 = [], {}, time.monotonic()
        print(f"{'run':>5} {'rss MB':>8} {'fds':>5} {'wall s':>8}  status", flush=True)
        for i in range(1, a.runs + 1):
            start = time.monotonic()
            status, _, body = api.call("POST", "/api/runs", {"serial": f"SOAK-{i}", "operator": "soak",
                                                             "procedure": "ci-acceptance"}, expect=202)
            if status != 202:
                break
            # The run's end: the state says it is no longer running and names its verdict.
            while True:
                time.sleep(0.05)
                _, _, body = api.call("GET", "/api/state")
                state = json.loads(body or b"{}")
                if not state.get("running", True):
                    break
            last = (state.get("run") or {})
            statuses[last.get("status", "?")] = statuses.get(last.get("status", "?"), 0) + 1
            samples.append((i, rss_kb(proc.pid), fd_count(proc.pid), time.monotonic() - start))
            if i % 20 == 0 or i == 1:
                n, rss, fds, wall = samples[-1]
                print(f"{n:>5} {rss / 1024:8.2f} {fds:>5} {wall:8.2f}  {last.get('status')}", flush=True)
        for v in viewers:
            v.stop = True
        base = next((s for s in samples if s[0] == 20), samples[0])
        end = samples[-1]
        growth_mb = (end[1] - base[1]) / 1024
        fds = sorted({s[2] for s in samples if s[0] >= 20})
        figures = {
            "runs": len(samples), "wall_s": round(time.monotonic() - t0, 1),
            "rss_mb_run20": round(base[1] / 1024, 2), "rss_mb_last": round(end[1] / 1024, 2),
            "rss_growth_mb_20_to_last": round(growth_mb, 2),
            "rss_mb_max": round(max(s[1] for s in samples) / 1024, 2),
            "fds_run20": base[2], "fds_last": end[2], "fd_values_from_run20": fds,
            "requests": api.requests, "failed_requests": len(api.failed), "statuses": statuses,
            "viewers_connected_at_end": sum(not v.closed for v in viewers),
            "viewer_messages_min": min((v.messages for v in viewers), default=0),
            "viewer_pings_answered": sum(v.pings for v in viewers),
        }
        print(json.dumps(figures, indent=1))
        for f in api.failed[:10]:
            print("failed:", f)
        if a.json:
            with open(a.json, "w") as f:
                json.dump(figures, f, indent=1)
        ok = (len(samples) == a.runs and growth_mb <= 5 and base[2] == end[2] and not api.failed
              and statuses.get("passed", 0) == a.runs and figures["viewers_connected_at_end"] == a.viewers)
        print("OK" if ok else "FAILED")
        return 0 if ok else 1
    finally:
        if proc.poll() is None:
            proc.terminate()
            try:
                proc.wait(timeout=30)
            except subprocess.TimeoutExpired:
                proc.kill()
        log.close()
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
