#!/usr/bin/python3
"""The operator panel's measurements (docs/panel.md), on loopback against a real `hilt serve`:

1. first page load in headless Chromium (navigation start to load end: HTML, CSS, JS, the session
   and the first WebSocket state), median of N fresh loads; aim < 300 ms;
2. the delay from an engine event to the browser: the page keeps Date.now() - event_ms of every
   state it receives (window.hiltDelays; event_ms is the wall time of the oldest engine event the
   message carries) during a paced simulated run; median and 95th percentile; aim < 250 ms;
3. a simulated run (acceptance, unpaced virtual time: about 2 h of rig time as fast as the machine
   computes, so the viewers compete with it for the CPU) with 0 and with 50 read-only viewers (50
   WebSocket clients reading every state): the run's wall time (db start..end) and the CPU of the
   hilt serve process; aim within 10 %. The viewers run in a process of their own at nice 19: on a
   station they are other machines, here they would otherwise take the run's CPU on 2 cores.

Usage: bench/panel_bench.py build/default/harness/hilt [--loads 10] [--repeats 3]
                            [--procedure acceptance] [--time-scale 0]
Needs chromium, chromedriver and python3-selenium (scripts/dev setup). Not part of ctest."""
import argparse
import base64
import http.client
import json
import os
import shutil
import socket
import sqlite3
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from datetime import datetime

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests", "browser"))
from ws_viewer import Viewer  # noqa: E402
import panel_browser_test as pbt  # noqa: E402  (its Serve, browser and eventually helpers)


def cpu_seconds(pid):
    with open(f"/proc/{pid}/stat") as f:
        fields = f.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


class ApiClient:
    """A script's use of the API: session cookie, CSRF token, JSON POSTs."""

    def __init__(self, port):
        self.port = port
        self.cookie = ""
        self.csrf = ""
        status, headers, body = self.call("GET", "/api/session")
        self.cookie = headers.get("Set-Cookie", "").split(";")[0]
        self.csrf = json.loads(body)["csrf"]

    def call(self, method, path, body=None):
        c = http.client.HTTPConnection("127.0.0.1", self.port, timeout=30)
        headers = {"Host": f"127.0.0.1:{self.port}", "Cookie": self.cookie}
        if body is not None:
            headers.update({"Content-Type": "application/json", "X-Hilt-CSRF": self.csrf,
                            "Origin": f"http://127.0.0.1:{self.port}"})
        c.request(method, path, body=None if body is None else json.dumps(body), headers=headers)
        r = c.getresponse()
        data = r.read()
        c.close()
        return r.status, dict(r.getheaders()), data


def run_once(viewers, procedure, time_scale):
    tmp = tempfile.mkdtemp(prefix="hilt-panel-bench-")
    try:
        s = pbt.Serve(tmp, "--sim-time-scale", str(time_scale))
        api = ApiClient(s.port)
        status, _, body = api.call("POST", "/api/control", {"action": "take"})
        assert status == 200, body
        host = None
        if viewers:
            host = subprocess.Popen([sys.executable, os.path.abspath(__file__), "--host-viewers",
                                     str(s.port), str(viewers)], stdin=subprocess.PIPE,
                                    stdout=subprocess.PIPE, text=True)
            assert host.stdout.readline().strip() == "ready"
        cpu0 = cpu_seconds(s.proc.pid)
        status, _, body = api.call("POST", "/api/runs", {"serial": "SN-BENCH", "operator": "bench",
                                                         "procedure": procedure})
        assert status == 202, body
        pbt.eventually("the run to end", lambda: not json.loads(api.call("GET", "/api/state")[2])["running"], 600, 0.05)
        cpu = cpu_seconds(s.proc.pid) - cpu0
        db = sqlite3.connect(f"file:{s.db}?mode=ro", uri=True)
        start, end, st = db.execute("SELECT start_utc, end_utc, status FROM runs").fetchone()
        wall = (datetime.fromisoformat(end.rstrip("Z")) - datetime.fromisoformat(start.rstrip("Z"))).total_seconds()
        received = 0
        if host:
            host.stdin.close()
            received = int(host.stdout.readline().strip() or 0)
            host.wait(30)
        s.stop()
        return wall, cpu, st, received
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def page_and_delay(hilt, loads):
    tmp = tempfile.mkdtemp(prefix="hilt-panel-bench-")
    try:
        s = pbt.Serve(tmp, "--sim-time-scale", "50")
        d = pbt.browser(tmp, "bench")
        try:
            times = []
            for _ in range(loads):
                d.get("about:blank")
                d.get(s.url)
                pbt.eventually("the page live", lambda: pbt.testid(d, "link").text == "live", 20, 0.01)
                t = d.execute_script("const n = performance.getEntriesByType('navigation')[0];"
                                     "return [n.loadEventEnd - n.startTime, performance.now()];")
                times.append(t)
            pbt.eventually("control", lambda: "controls" in pbt.testid(d, "control").text, 20)
            pbt.testid(d, "operator").send_keys("bench")
            from selenium.webdriver.support.ui import Select
            Select(pbt.testid(d, "procedure")).select_by_value("ci-acceptance")
            pbt.testid(d, "serial").send_keys("SN-DELAY\n")
            pbt.eventually("the verdict", lambda: any(w in pbt.testid(d, "verdict").text for w in ("PASS", "FAIL")), 300, 0.2)
            delays = d.execute_script("return window.hiltDelays;")
        finally:
            d.quit()
            s.stop()
        return times, delays
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def host_viewers(port, count):
    """The viewers' process: `count` WebSocket clients; prints "ready", then, when stdin closes, the
    fewest states any of them received."""
    os.nice(19)
    clients = []
    for _ in range(count):
        v = Viewer(port, ApiClient(port).cookie)
        v.start()
        clients.append(v)
    time.sleep(0.5)  # their first states
    print("ready", flush=True)
    sys.stdin.read()
    print(min(v.messages for v in clients), flush=True)


def main():
    if len(sys.argv) == 4 and sys.argv[1] == "--host-viewers":
        host_viewers(int(sys.argv[2]), int(sys.argv[3]))
        return
    ap = argparse.ArgumentParser()
    ap.add_argument("hilt")
    ap.add_argument("--loads", type=int, default=10)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--procedure", default="acceptance")
    ap.add_argument("--time-scale", type=float, default=0)
    ap.add_argument("--no-browser", action="store_true", help="only the viewers' part")
    args = ap.parse_args()
    pbt.HILT = os.path.abspath(args.hilt)
    missing = pbt.missing_tools()
    if missing:
        sys.exit("needs " + ", ".join(missing))

    if not args.no_browser:
        browser_part(args)
    viewers_part(args)


def browser_part(args):
    times, delays = page_and_delay(args.hilt, args.loads)
    load = [t[0] for t in times]
    live = [t[1] for t in times]
    print(f"first page load (navigation to load event), {len(load)} loads: median {statistics.median(load):.0f} ms, "
          f"max {max(load):.0f} ms; to the live WebSocket state: median {statistics.median(live):.0f} ms")
    delays.sort()
    print(f"engine event -> browser, {len(delays)} states during a run at 50x: median "
          f"{statistics.median(delays):.0f} ms, p95 {delays[int(0.95 * (len(delays) - 1))]:.0f} ms, "
          f"max {delays[-1]:.0f} ms")



def viewers_part(args):
    rows = {0: [], 50: []}
    for _ in range(args.repeats):
        for viewers in (0, 50):
            rows[viewers].append(run_once(viewers, args.procedure, args.time_scale))
    for viewers, runs in rows.items():
        walls = [r[0] for r in runs]
        cpus = [r[1] for r in runs]
        print(f"{args.procedure} at time scale {args.time_scale:g} with {viewers:2d} viewers: wall {statistics.median(walls):.2f} s "
              f"({', '.join(f'{w:.2f}' for w in walls)}), CPU {statistics.median(cpus):.2f} s "
              f"({', '.join(f'{c:.2f}' for c in cpus)}), status {runs[0][2]}, states per viewer >= {min(r[3] for r in runs)}")
    w0 = statistics.median(r[0] for r in rows[0])
    w50 = statistics.median(r[0] for r in rows[50])
    c0 = statistics.median(r[1] for r in rows[0])
    c50 = statistics.median(r[1] for r in rows[50])
    print(f"50 viewers vs none: wall {100 * (w50 / w0 - 1):+.1f} %, CPU {100 * (c50 / c0 - 1):+.1f} %")


if __name__ == "__main__":
    main()
