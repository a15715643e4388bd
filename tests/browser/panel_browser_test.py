#!/usr/bin/env python3
"""The operator's panel (`hilt serve`, docs/panel.md) in a real browser: Selenium drives headless
Chromium against hilt serve on the simulated rig. Run by ctest (label `browser`), one test case per
ctest entry: panel_browser_test.py PanelBrowserTest.test_NAME. Exits 77 (ctest: skipped) when
chromium, chromedriver or python3-selenium is absent; scripts/dev setup installs them.

HILT_EXE: the hilt executable (set by ctest)."""
import http.client
import itertools
import json
import os
import shutil
import socket
import sqlite3
import struct
import subprocess
import sys
import tempfile
import time
import unittest
import zlib

CHROMIUM = shutil.which("chromium") or "/usr/bin/chromium"
CHROMEDRIVER = shutil.which("chromedriver") or "/usr/bin/chromedriver"
try:
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service
    from selenium.webdriver.common.by import By
    from selenium.webdriver.common.keys import Keys
    from selenium.webdriver.support.ui import Select, WebDriverWait
    HAVE_SELENIUM = True
except ImportError:
    HAVE_SELENIUM = False

HILT = os.environ.get("HILT_EXE", "")
PASS_GREEN = (0x2E, 0x7D, 0x32)  # .verdict.pass in panel.css
FAIL_RED = (0xC6, 0x28, 0x28)  # .verdict.fail


def missing_tools():
    missing = [name for name, path in (("chromium", CHROMIUM), ("chromedriver", CHROMEDRIVER))
               if not os.path.exists(path)]
    if not HAVE_SELENIUM:
        missing.append("python3-selenium")
    return missing


def eventually(what, predicate, timeout_s=60.0, poll_s=0.1):
    """Polls predicate until it returns a true value (returned) or the deadline (AssertionError)."""
    deadline = time.monotonic() + timeout_s
    last = None
    while time.monotonic() < deadline:
        try:
            last = predicate()
            if last:
                return last
        except Exception as e:  # an element not there yet
            last = e
        time.sleep(poll_s)
    raise AssertionError(f"timed out after {timeout_s} s waiting for {what} (last: {last!r})")


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def decode_png(data):
    """(width, height, RGB bytes, 3 per pixel, row after row) of an 8-bit RGB or RGBA PNG (what
    Chromium writes). The common filters (none, sub, up) are undone a row at a time in C (bytes
    slicing, itertools.accumulate, one big-integer addition): a screenshot in well under a second."""
    assert data[:8] == b"\x89PNG\r\n\x1a\n", "not a PNG"
    pos, idat, width = 8, b"", 0
    while pos < len(data):
        length, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + length]
        if kind == b"IHDR":
            width, height, depth, color, _, _, interlace = struct.unpack(">IIBBBBB", body)
            assert depth == 8 and color in (2, 6) and interlace == 0, "unexpected PNG format"
            bpp = 3 if color == 2 else 4
        elif kind == b"IDAT":
            idat += body
        pos += 12 + length
    raw = zlib.decompress(idat)
    stride = width * bpp
    low = int.from_bytes(b"\x7f" * stride, "big")
    high = int.from_bytes(b"\x80" * stride, "big")
    image, prev = bytearray(), bytearray(stride)
    for y in range(height):
        f, line = raw[y * (stride + 1)], bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        if f == 1:  # sub: a running sum of each channel
            for k in range(bpp):
                line[k::bpp] = bytes(map((255).__and__, itertools.accumulate(line[k::bpp])))
        elif f == 2:  # up: bytewise sum with the row above, no carry between bytes
            x, p = int.from_bytes(line, "big"), int.from_bytes(prev, "big")
            line = bytearray((((x & low) + (p & low)) ^ ((x ^ p) & high)).to_bytes(stride, "big"))
        elif f == 3:  # average
            for i in range(stride):
                a = line[i - bpp] if i >= bpp else 0
                line[i] = (line[i] + (a + prev[i]) // 2) & 255
        elif f == 4:  # Paeth
            for i in range(stride):
                if i >= bpp:
                    a, c = line[i - bpp], prev[i - bpp]
                else:
                    a = c = 0
                b = prev[i]
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        if bpp == 4:
            rgb = bytearray(width * 3)
            for k in range(3):
                rgb[k::3] = line[k::4]
            image += rgb
        else:
            image += line
        prev = line
    return width, height, bytes(image)


def pixel_counts(png, colour):
    """(non-white pixels, pixels of `colour` within 6 per channel): each channel mapped to one bit
    per pixel by a translation table, the bits of the three channels combined as integers."""
    _, _, image = decode_png(png)
    not_white = bytes(0 if v == 255 else 1 for v in range(256))
    non_white, near = 0, -1
    for k in range(3):
        plane = image[k::3]
        non_white |= int.from_bytes(plane.translate(not_white), "big")
        close = bytes(1 if abs(v - colour[k]) <= 6 else 0 for v in range(256))
        near &= int.from_bytes(plane.translate(close), "big")
    return non_white.bit_count(), max(near, 0).bit_count()


class Serve:
    """hilt serve on 127.0.0.1 (a free port) with its own database; the URL it prints."""

    def __init__(self, tmp, *args, name="hilt.db"):
        self.db = os.path.join(tmp, name)
        self.log = open(os.path.join(tmp, "serve.log"), "ab")
        self.proc = subprocess.Popen([HILT, "serve", "--bind", "127.0.0.1:0", "--db", self.db, *args],
                                     stdout=subprocess.PIPE, stderr=self.log, text=True, cwd=tmp)
        self.printed = []
        self.url = None
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline:
            line = self.proc.stdout.readline()
            if not line:
                break
            self.printed.append(line.rstrip("\n"))
            if line.startswith("http://"):
                self.url = line.strip()
                break
        assert self.url, f"hilt serve printed no URL: {self.printed}"
        self.base = self.url.split("?")[0].rstrip("/")
        self.port = int(self.base.rsplit(":", 1)[1])

    def stop(self):
        if self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(timeout=30)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        self.proc.stdout.close()
        self.log.close()
        return self.proc.returncode

    def request(self, method, path, body=None, headers=None):
        c = http.client.HTTPConnection("127.0.0.1", self.port, timeout=10)
        c.request(method, path, body=body, headers=headers or {})
        r = c.getresponse()
        data = r.read()
        c.close()
        return r.status, dict(r.getheaders()), data


def browser(tmp, name):
    options = webdriver.ChromeOptions()
    options.binary_location = CHROMIUM
    for flag in ("--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                 "--disable-background-networking", "--disable-component-update", "--disable-sync",
                 "--window-size=1280,1400", f"--user-data-dir={os.path.join(tmp, 'profile-' + name)}"):
        options.add_argument(flag)
    return webdriver.Chrome(service=Service(CHROMEDRIVER), options=options)


class SharedBrowser:
    """One Chromium for the first browser of every case, as starting one costs seconds. Each case
    gets it without cookies (the panel's token and client are cookies of 127.0.0.1, whatever the
    port) and leaves it on a blank page, which closes its WebSocket before hilt serve stops; the
    origins differ by port, so nothing else carries over. Second browsers, and one a case closes,
    are their own."""
    driver = None
    profile = None

    @classmethod
    def get(cls):
        if cls.driver is None:
            cls.profile = tempfile.mkdtemp(prefix="hilt-browser-shared-")
            cls.driver = browser(cls.profile, "shared")
        cls.driver.execute_cdp_cmd("Network.clearBrowserCookies", {})
        return cls.driver

    @classmethod
    def release(cls):
        cls.driver.get("about:blank")


def tearDownModule():
    if SharedBrowser.driver is not None:
        SharedBrowser.driver.quit()
        shutil.rmtree(SharedBrowser.profile, ignore_errors=True)


def testid(driver, name):
    return driver.find_element(By.CSS_SELECTOR, f'[data-testid="{name}"]')


def hilt_show(db, run):
    out = subprocess.run([HILT, "show", str(run), "--json", "--db", db], capture_output=True, text=True,
                         check=True)
    return json.loads(out.stdout)


class PanelBrowserTest(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.mkdtemp(prefix="hilt-browser-")
        self.cleanups = []

    def tearDown(self):
        for fn in reversed(self.cleanups):
            try:
                fn()
            except Exception:
                pass
        shutil.rmtree(self.tmp, ignore_errors=True)

    def serve(self, *args, **kw):
        s = Serve(self.tmp, *args, **kw)
        self.cleanups.append(s.stop)
        return s

    def start_sim(self, modbus, *args):
        """hilt sim with its table on Modbus TCP port `modbus` (and `args`), once that port answers."""
        sim_log = open(os.path.join(self.tmp, "sim.log"), "ab")
        sim = subprocess.Popen([HILT, "sim", "--modbus-port", str(modbus), *args],
                               stdout=subprocess.DEVNULL, stderr=sim_log)
        self.cleanups.append(lambda: (sim.terminate(), sim.wait(10), sim_log.close()))
        eventually("hilt sim's Modbus server",
                   lambda: socket.create_connection(("127.0.0.1", modbus), 1).close() or True, 20)

    def abort_while_turning(self, d):
        """Abort (and confirm) once the panel shows the outer axis turning."""
        def outer_rate():
            for line in testid(d, "axes").text.splitlines():
                if line.startswith("outer "):
                    return abs(float(line.split()[2]))
            return 0.0
        eventually("the outer axis turning", lambda: outer_rate() > 2.0, 60, 0.05)
        testid(d, "abort").click()
        eventually("the confirmation", lambda: testid(d, "abort-dialog").is_displayed(), 10)
        testid(d, "abort-confirm").click()

    def expect_table_stopped(self, modbus):
        """The rig itself, read by a Modbus client hilt did not write: every axis at rest, remote
        control off."""
        from pymodbus.client import ModbusTcpClient
        c = ModbusTcpClient("127.0.0.1", port=modbus, timeout=2)
        self.assertTrue(c.connect())
        self.cleanups.append(c.close)

        def read(addr, n):
            try:
                return c.read_holding_registers(addr, n, slave=1).registers
            except TypeError:
                return c.read_holding_registers(addr, n, unit=1).registers

        def stopped():
            status = read(0, 1)[0]
            rates = [struct.unpack(">f", struct.pack(">HH", *read(100 + 20 * k + 12, 2)))[0] for k in range(3)]
            return (status & (1 << 5)) == 0 and (status & (1 << 2)) == 0 and all(abs(r) < 1e-3 for r in rates)
        eventually("the table stopped and disabled", stopped, 10)

    def open(self, url, name="a", own=False):
        """A browser on `url` once its page is live: the shared one for "a" unless `own`."""
        if name == "a" and not own:
            d = SharedBrowser.get()
            self.cleanups.append(SharedBrowser.release)
        else:
            d = browser(self.tmp, name)
            self.cleanups.append(d.quit)
        d.get(url)
        eventually("the page's live link", lambda: testid(d, "link").text == "live", 20)
        return d

    def start_run(self, d, serial, operator, procedure="ci-acceptance"):
        eventually("control of the station",
                   lambda: "controls" in testid(d, "control").text, 20)
        testid(d, "operator").clear()
        testid(d, "operator").send_keys(operator)
        Select(testid(d, "procedure")).select_by_value(procedure)
        # A barcode scanner types the serial number and presses Enter.
        testid(d, "serial").send_keys(serial + Keys.ENTER)

    def sim_station(self, name, procedure):
        """A station file for the in-process simulated rig that allows only `procedure`."""
        station = os.path.join(self.tmp, name + ".yaml")
        with open(station, "w") as f:
            f.write(f"""station: {name}
turntable: {{type: simulated}}
unit: {{link: sim}}
site: {{latitude_deg: 40.0, longitude_deg: 116.0, height_m: 50.0, table_zero_azimuth_deg: 0.0}}
limits:
  outer: {{max_rate_dps: 60, max_accel_dps2: 100}}
  middle: {{max_rate_dps: 60, max_accel_dps2: 100}}
  inner: {{max_rate_dps: 60, max_accel_dps2: 100}}
procedures: {{allowed: ["{procedure}"]}}
""")
        return station

    def verdict(self, d, words, timeout_s=90):
        """The verdict's word once it is one of `words` (its first line: the rest names the unit)."""
        return eventually(f"the verdict {words}",
                          lambda: next((w for w in words if w == testid(d, "verdict").text.split("\n")[0]), None),
                          timeout_s, 0.2)

    # serial -> Start -> live progress updating -> PASS -> history -> report; db row = hilt show.
    def test_pass_flow(self):
        # 400x: ci-acceptance (about 900 s of rig time) in about 2.3 s, its steps seen changing.
        s = self.serve("--sim-time-scale", "400")
        d = self.open(s.url)
        self.start_run(d, "SN-1001", "Ann Operator")
        texts = set()

        def progressing():
            texts.add(testid(d, "steps").text + "|" + testid(d, "progress-text").text)
            return len(texts) >= 4
        eventually("the steps and progress to change while the run is on", progressing, 60, 0.05)
        live_png = d.get_screenshot_as_png()
        self.assertEqual(self.verdict(d, ["PASS", "FAIL"]), "PASS", testid(d, "verdict").text)
        verdict_png = d.get_screenshot_as_png()
        if os.environ.get("HILT_SCREENSHOTS"):
            for name, png in (("live", live_png), ("verdict", verdict_png)):
                with open(os.path.join(os.environ["HILT_SCREENSHOTS"], f"panel-{name}.png"), "wb") as f:
                    f.write(png)
        non_white, _ = pixel_counts(live_png, PASS_GREEN)
        self.assertGreater(non_white, 50000, "the live page is blank")
        _, green = pixel_counts(verdict_png, PASS_GREEN)
        self.assertGreater(green, 20000, "the PASS banner is not green")
        steps = testid(d, "steps").text
        self.assertNotIn("running", steps)
        self.assertIn("passed", steps)

        run_id = int(testid(d, "run-title").text.split(" ")[0])
        row = eventually("the run in the history",
                         lambda: d.find_element(By.CSS_SELECTOR, f'[data-testid="history"] tr[data-run="{run_id}"]'))
        self.assertIn("SN-1001", row.text)
        self.assertIn("passed", row.text)
        self.assertIn("Ann Operator", row.text)

        # The database row, as hilt show prints it, is what the panel shows.
        shown = hilt_show(s.db, run_id)
        self.assertEqual(shown["status"], "passed")
        self.assertEqual(shown["unit"], "SN-1001")
        self.assertEqual(shown["operator"], "Ann Operator")
        self.assertEqual(shown["procedure"], "ci-acceptance")
        db = sqlite3.connect(f"file:{s.db}?mode=ro", uri=True)
        status, operator = db.execute("SELECT status, operator FROM runs WHERE id = ?", (run_id,)).fetchone()
        self.assertEqual((status, operator), ("passed", "Ann Operator"))
        events = db.execute("SELECT kind, actor, client FROM run_events WHERE run_id = ?", (run_id,)).fetchall()
        self.assertEqual(events[0][:2], ("start", "Ann Operator"))
        self.assertIn("127.0.0.1:", events[0][2])
        api = json.loads(s.request("GET", f"/api/runs/{run_id}",
                                   headers={"Host": f"127.0.0.1:{s.port}"})[2])
        self.assertEqual(api, shown)  # the API's record is hilt show's

        # The report opens.
        link = testid(d, "report-link")
        self.assertTrue(link.is_displayed())
        d.get(link.get_attribute("href"))
        eventually("the report page", lambda: "SN-1001" in d.find_element(By.TAG_NAME, "body").text, 20)
        self.assertIn("PASS", d.find_element(By.TAG_NAME, "body").text)

    # Abort mid-run, while the table turns: it stops (read back from the rig's own Modbus server by
    # pymodbus, software hilt did not write), the run is recorded aborted with the operator's name.
    # The station's table zero is 270 deg from the rig's, so going to East-North-Up is a 90 deg turn
    # of the outer axis (4.5 s at 20 deg/s, 1.5 s of wall time at hilt sim's 3x: the abort lands in
    # it, and the run stands 2.5 s shorter than at 1x).
    def test_abort_stops_the_table(self):
        modbus, rins = free_port(), free_port()
        self.start_sim(modbus, "--rins-tcp", str(rins), "--time-scale", "3")
        station = os.path.join(self.tmp, "station.yaml")
        with open(station, "w") as f:
            f.write(f"""station: sim-modbus-browser
description: hilt sim behind real links, for the browser test
turntable: {{type: modbus_tcp, host: 127.0.0.1, port: {modbus}, unit_id: 1, timeout_ms: 500, retries: 2, map: TT-MB-1}}
unit: {{link: "tcp:127.0.0.1:{rins}"}}
site: {{latitude_deg: 40.0, longitude_deg: 116.0, height_m: 50.0, table_zero_azimuth_deg: 270.0}}
limits:
  outer: {{max_rate_dps: 60, max_accel_dps2: 100}}
  middle: {{max_rate_dps: 60, max_accel_dps2: 100}}
  inner: {{max_rate_dps: 60, max_accel_dps2: 100}}
procedures: {{allowed: [ci-acceptance, acceptance], default: ci-acceptance}}
""")
        s = self.serve("--station", station)
        d = self.open(s.url)
        self.start_run(d, "SN-3003", "Bea Night")
        self.abort_while_turning(d)
        self.assertEqual(self.verdict(d, ["ABORTED", "PASS", "FAIL"], 60), "ABORTED")
        self.assertIn("Bea Night", testid(d, "verdict").text)

        self.expect_table_stopped(modbus)

        db = sqlite3.connect(f"file:{s.db}?mode=ro", uri=True)
        run_id, status, reason = db.execute("SELECT id, status, reason FROM runs").fetchone()
        self.assertEqual(status, "aborted")
        self.assertIn("Bea Night", reason)
        kinds = db.execute("SELECT kind, actor FROM run_events WHERE run_id = ? ORDER BY id", (run_id,)).fetchall()
        self.assertEqual(kinds, [("start", "Bea Night"), ("abort", "Bea Night")])
        self.assertEqual(hilt_show(s.db, run_id)["status"], "aborted")

    # A failing unit: FAIL with the failing limit.
    def test_failing_unit(self):
        s = self.serve("--sim-encoder-delay", "3e-3")
        d = self.open(s.url)
        self.start_run(d, "SN-2002", "Cy")
        self.assertEqual(self.verdict(d, ["PASS", "FAIL"]), "FAIL")
        failing = testid(d, "failing").text
        self.assertIn("dt_ge_s", failing)
        self.assertIn("|x| <= 0.002", failing)
        _, red = pixel_counts(d.get_screenshot_as_png(), FAIL_RED)
        self.assertGreater(red, 20000, "the FAIL banner is not red")

    # A second browser is read-only; validation at the field; input stays data; GET changes nothing;
    # the token, Host and Origin checks refuse what they must.
    def test_viewers_and_security(self):
        s = self.serve("--require-token")
        self.assertTrue(any("access token" in line for line in s.printed), s.printed)
        token_file = os.path.join(self.tmp, "hilt.panel-token")
        self.assertEqual(os.stat(token_file).st_mode & 0o777, 0o600)
        host = {"Host": f"127.0.0.1:{s.port}"}
        # Without the token: refused, page, API and WebSocket.
        for path in ("/", "/api/state", "/api/session", "/panel.js"):
            self.assertEqual(s.request("GET", path, headers=host)[0], 401, path)
        ws = {**host, "Upgrade": "websocket", "Connection": "Upgrade", "Sec-WebSocket-Version": "13",
              "Sec-WebSocket-Key": "dGhlIHNhbXBsZSBub25jZQ==", "Origin": f"http://127.0.0.1:{s.port}"}
        self.assertEqual(s.request("GET", "/ws", headers=ws)[0], 401)
        token = s.url.split("token=")[1]
        auth = {**host, "Authorization": "Bearer " + token}
        self.assertEqual(s.request("GET", "/api/state", headers=auth)[0], 200)
        self.assertEqual(s.request("GET", "/api/state", headers={**auth, "Host": "evil.example"})[0], 421)

        a = self.open(s.url, "a")  # the printed URL: the token becomes a cookie
        self.assertNotIn("token", a.current_url)
        eventually("control for the first browser", lambda: "controls" in testid(a, "control").text, 20)
        b = self.open(s.base + "/?token=" + token, "b")
        eventually("the second browser a viewer", lambda: "Viewer" in testid(b, "control").text, 20)
        self.assertFalse(testid(b, "start").is_enabled())
        # Even a POST the viewer's page makes with its own CSRF token is refused.
        refused = b.execute_async_script("""
            const done = arguments[arguments.length - 1];
            fetch('/api/session').then(r => r.json()).then(s => fetch('/api/runs', {method: 'POST',
              headers: {'Content-Type': 'application/json', 'X-Hilt-CSRF': s.csrf},
              body: JSON.stringify({serial: 'SN-B', operator: 'Bob', procedure: 'ci-acceptance'})}))
              .then(r => done(r.status));""")
        self.assertEqual(refused, 403)
        # A foreign Origin on the WebSocket, a POST without CSRF, oversized and GETs: refused.
        cookie = "hilt_token=" + token
        self.assertEqual(s.request("GET", "/ws", headers={**ws, "Cookie": cookie, "Origin": "http://evil.example"})[0], 403)
        self.assertEqual(s.request("POST", "/api/runs", body=json.dumps({"serial": "X", "operator": "Y"}),
                                   headers={**auth, "Content-Type": "application/json"})[0], 403)
        self.assertEqual(s.request("POST", "/api/runs", body="x" * 20000,
                                   headers={**auth, "Content-Type": "application/json"})[0], 413)
        for path in ("/api/runs?serial=SN-GET&operator=G&procedure=ci-acceptance", "/api/abort",
                     "/api/control?action=takeover", "/api/prompt?id=1&answer=continue", "/?start=1"):
            self.assertIn(s.request("GET", path, headers=auth)[0], (200, 404), path)
        state = json.loads(s.request("GET", "/api/state", headers=auth)[2])
        self.assertIsNone(state["run"])  # no GET started anything
        self.assertTrue(state["control"]["held"])
        db = sqlite3.connect(f"file:{s.db}?mode=ro", uri=True)
        self.assertEqual(db.execute("SELECT COUNT(*) FROM runs").fetchone()[0], 0)

        # Validation at the field; what an operator types is shown as text, never as HTML.
        testid(a, "operator").send_keys("<b>Dee</b>")
        testid(a, "serial").send_keys("SN <1>" + Keys.ENTER)
        eventually("the serial number refused at its field",
                   lambda: "only letters" in testid(a, "serial-error").text, 10)
        # 65 characters (past the field's maxlength, as a script could send them).
        a.execute_script("arguments[0].value = arguments[1]", testid(a, "serial"), "S" * 65)
        testid(a, "serial").send_keys(Keys.ENTER)
        eventually("an oversized serial refused", lambda: "at most 64" in testid(a, "serial-error").text, 10)
        self.assertEqual(db.execute("SELECT COUNT(*) FROM runs").fetchone()[0], 0)
        testid(a, "serial").clear()
        Select(testid(a, "procedure")).select_by_value("ci-acceptance")
        testid(a, "serial").send_keys("SN-DATA-1" + Keys.ENTER)
        self.assertIn(self.verdict(a, ["PASS", "FAIL"]), ("PASS", "FAIL"))
        self.assertIn("operator <b>Dee</b>", testid(a, "verdict").text)
        self.assertEqual(a.find_elements(By.CSS_SELECTOR, '[data-testid="verdict"] b'), [])
        # The viewer saw it live too, and takes over explicitly.
        self.assertIn("SN-DATA-1", testid(b, "verdict").text)
        testid(b, "take-over").click()
        testid(b, "takeover-confirm").click()
        eventually("the take-over", lambda: "controls" in testid(b, "control").text, 10)
        eventually("the first browser a viewer", lambda: "Viewer" in testid(a, "control").text, 10)

    # A procedure's operator prompt is a dialog in the controlling browser; closing that browser does
    # not stop the run; a browser opened later sees it live, takes over and answers.
    def test_prompt_and_reopen(self):
        procedure = os.path.join(self.tmp, "mount-check.yaml")
        with open(procedure, "w") as f:
            f.write('procedure: mount-check\nversion: "1"\nsteps:\n'
                    '  - prompt: {message: "Unit mounted and cabled?"}\n  - wait: {duration_s: 5}\n')
        station = self.sim_station("sim-prompt", procedure)
        s = self.serve("--station", station)
        a = self.open(s.url, "a", own=True)  # closed below
        self.start_run(a, "SN-5005", "Fay", procedure)
        eventually("the prompt dialog", lambda: testid(a, "prompt").is_displayed(), 30)
        self.assertEqual(testid(a, "prompt-message").text, "Unit mounted and cabled?")
        a.quit()  # the browser goes; the run waits for its answer
        self.cleanups.remove(a.quit)  # (a second quit waits out the driver's connection retries)
        c = self.open(s.url)  # the shared Chromium, its cookies cleared: a browser new to the panel
        eventually("a viewer of the run", lambda: "Viewer" in testid(c, "control").text, 20)
        self.assertEqual(testid(c, "verdict").text.split("\n")[0], "RUNNING")
        self.assertFalse(testid(c, "prompt").is_displayed())  # a viewer answers nothing
        testid(c, "operator").send_keys("Gus")  # who answers
        testid(c, "take-over").click()
        testid(c, "takeover-confirm").click()
        eventually("the prompt in the new controller", lambda: testid(c, "prompt").is_displayed(), 20)
        testid(c, "prompt-continue").click()
        self.assertEqual(self.verdict(c, ["PASS", "FAIL", "ABORTED", "ERROR"], 60), "PASS")
        db = sqlite3.connect(f"file:{s.db}?mode=ro", uri=True)
        events = db.execute("SELECT kind, actor, detail FROM run_events ORDER BY id").fetchall()
        self.assertEqual(events, [("start", "Fay", ""), ("prompt", "Gus", '"Unit mounted and cabled?": continue')])

    # A pass inside a marginal band: the banner says PASS in the marginal colour, with the
    # measurement that was marginal under it; the record says the same.
    def test_marginal_pass(self):
        procedure = os.path.join(self.tmp, "line-check.yaml")
        with open(procedure, "w") as f:
            f.write('procedure: line-check\nversion: "1"\nsteps:\n'
                    '  - attitude: {enu: true, settle_s: 1}\n'
                    '  - nav_reset: {settle_s: 2}\n'
                    '  - scheme: {name: scheme, inner_rates_dps: [6, 12], cycles: 1, rest_s: 2}\n'
                    '  - estimate:\n      name: estimate\n      limits:\n'
                    '        - {measurement: dt_ge_s, max_abs: 2.0e-3, marginal_max_abs: 1.0e-4}\n')
        station = self.sim_station("sim-marginal", procedure)
        s = self.serve("--station", station, "--sim-time-scale", "400")
        d = self.open(s.url)
        self.start_run(d, "SN-6006", "Hal", procedure)
        self.assertEqual(self.verdict(d, ["PASS", "FAIL", "ABORTED", "ERROR"], 90), "PASS")
        banner = testid(d, "verdict")
        self.assertIn("marginal", banner.get_attribute("class").split())
        marginal = testid(d, "verdict-marginal")
        eventually("the marginal line", lambda: marginal.is_displayed(), 10)
        self.assertEqual(marginal.text, "marginal: dt_ge_s")
        # Its own colour: neither the pass green nor the fail red.
        colour = d.execute_script(
            "return getComputedStyle(arguments[0]).backgroundColor", banner)
        self.assertEqual(colour, "rgb(249, 168, 37)")
        db = sqlite3.connect(f"file:{s.db}?mode=ro", uri=True)
        run_id, status = db.execute("SELECT id, status FROM runs").fetchone()
        self.assertEqual(status, "passed")
        shown = hilt_show(s.db, run_id)
        self.assertEqual(shown["marginal"], True)

    # A batch: three units on one table, one serial field each (a scanner's Enter moves to the next
    # field, the last one's starts), one Start, a verdict tile per socket, and history grouping the
    # three runs under their batch. Socket C's encoder is late beyond dt_ge's 2 ms limit.
    def test_batch_of_three(self):
        # 400x: the batch's ci-acceptance (about 800 s of rig time) in about 2 s, watched live.
        s = self.serve("--sim-units", "3", "--sim-encoder-delay", "3.5e-4,2.0e-4,3e-3",
                       "--sim-time-scale", "400")
        d = self.open(s.url)
        eventually("control of the station", lambda: "controls" in testid(d, "control").text, 20)
        testid(d, "operator").clear()
        testid(d, "operator").send_keys("Ida Batch")
        Select(testid(d, "procedure")).select_by_value("ci-acceptance")
        testid(d, "serial").click()
        for serial, next_field in (("BA-1", "serial-B"), ("BA-2", "serial-C"), ("BA-3", None)):
            d.switch_to.active_element.send_keys(serial + Keys.ENTER)
            if next_field:
                self.assertEqual(d.switch_to.active_element.get_attribute("data-testid"), next_field)
        tiles = {k: testid(d, "verdict" + ("" if k == "A" else "-" + k)) for k in "ABC"}

        def live():  # every socket's tile RUNNING and a step of its own running
            return all(d.find_element(By.ID, "verdict-text" + sfx).text == "RUNNING" and
                       ": running" in testid(d, "steps" + sfx).text for sfx in ("", "-B", "-C"))
        eventually("three runs live, each with its steps", live, 30, 0.05)

        def words():
            got = {k: d.find_element(By.ID, "verdict-text" + ("" if k == "A" else "-" + k)).text
                   for k in "ABC"}
            return got if all(w in ("PASS", "FAIL", "ABORTED", "ERROR") for w in got.values()) else None
        self.assertEqual(eventually("three verdict tiles", words, 90, 0.2),
                         {"A": "PASS", "B": "PASS", "C": "FAIL"})
        if os.environ.get("HILT_SCREENSHOTS"):
            with open(os.path.join(os.environ["HILT_SCREENSHOTS"], "panel-batch.png"), "wb") as f:
                f.write(d.get_screenshot_as_png())
        for k, unit in (("A", "BA-1"), ("B", "BA-2"), ("C", "BA-3")):
            self.assertIn(unit, tiles[k].text)
            self.assertIn(k, tiles[k].text.split("\n")[0])  # the tile names its socket
        self.assertIn("fail", tiles["C"].get_attribute("class").split())
        self.assertIn("dt_ge_s", testid(d, "failing-C").text)
        self.assertIn("passed", testid(d, "steps-B").text)
        # Readable across the room: three tiles side by side, each its verdict's colour.
        xs = [tiles[k].rect["x"] for k in "ABC"]
        self.assertTrue(xs[0] < xs[1] < xs[2], xs)
        colours = [d.execute_script("return getComputedStyle(arguments[0]).backgroundColor", tiles[k])
                   for k in "ABC"]
        self.assertEqual(colours, ["rgb(46, 125, 50)", "rgb(46, 125, 50)", "rgb(198, 40, 40)"])

        db = sqlite3.connect(f"file:{s.db}?mode=ro", uri=True)
        runs = db.execute("SELECT id, batch_uuid, socket, status FROM runs ORDER BY socket").fetchall()
        self.assertEqual([(r[2], r[3]) for r in runs], [("A", "passed"), ("B", "passed"), ("C", "failed")])
        batch = runs[0][1]
        self.assertEqual({r[1] for r in runs}, {batch})
        group = eventually("the batch in the history", lambda: d.find_element(
            By.CSS_SELECTOR, f'[data-testid="history"] tr[data-testid="history-batch"][data-batch="{batch}"]'))
        self.assertIn(f"batch {batch[:13]} · sockets A, B, C", group.text)
        rows = d.find_elements(By.CSS_SELECTOR, f'[data-testid="history"] tr[data-run][data-batch="{batch}"]')
        self.assertEqual([int(r.get_attribute("data-run")) for r in rows], [r[0] for r in runs])
        self.assertEqual([r.text.split()[1] for r in rows], ["A", "B", "C"])
        for row, unit in zip(rows, ("BA-1", "BA-2", "BA-3")):
            self.assertIn(unit, row.text)
            self.assertIn("Ida Batch", row.text)
        self.assertEqual(hilt_show(s.db, runs[2][0])["batch_uuid"], batch)

    # One Abort ends the whole batch, against `hilt sim --units 2` behind real links (a Modbus TCP
    # table, each unit's stream on its own TCP port): both runs aborted, the table read back stopped
    # and disabled by pymodbus. The station's table zero is 270 deg from the rig's: a 90 deg turn.
    def test_batch_abort_over_real_links(self):
        modbus, rins_a, rins_b = free_port(), free_port(), free_port()
        self.start_sim(modbus, "--units", "2", "--rins-tcp", f"{rins_a},{rins_b}", "--time-scale", "1")
        station = os.path.join(self.tmp, "station.yaml")
        with open(station, "w") as f:
            f.write(f"""station: sim-batch-browser
turntable: {{type: modbus_tcp, host: 127.0.0.1, port: {modbus}, unit_id: 1, timeout_ms: 500, retries: 2, map: TT-MB-1}}
units:
  - {{socket: A, link: "tcp:127.0.0.1:{rins_a}"}}
  - {{socket: B, link: "tcp:127.0.0.1:{rins_b}"}}
site: {{latitude_deg: 40.0, longitude_deg: 116.0, height_m: 50.0, table_zero_azimuth_deg: 270.0}}
limits:
  outer: {{max_rate_dps: 60, max_accel_dps2: 100}}
  middle: {{max_rate_dps: 60, max_accel_dps2: 100}}
  inner: {{max_rate_dps: 60, max_accel_dps2: 100}}
procedures: {{allowed: [ci-acceptance], default: ci-acceptance}}
""")
        s = self.serve("--station", station)
        d = self.open(s.url)
        eventually("control of the station", lambda: "controls" in testid(d, "control").text, 20)
        testid(d, "operator").send_keys("Jo Night")
        testid(d, "serial").send_keys("BR-1" + Keys.ENTER)
        d.switch_to.active_element.send_keys("BR-2" + Keys.ENTER)

        self.abort_while_turning(d)

        def words():
            got = [d.find_element(By.ID, "verdict-text" + sfx).text for sfx in ("", "-B")]
            return got if all(w not in ("RUNNING", "STARTING") for w in got) else None
        self.assertEqual(eventually("both tiles' verdicts", words, 60, 0.1), ["ABORTED", "ABORTED"])

        self.expect_table_stopped(modbus)

        db = sqlite3.connect(f"file:{s.db}?mode=ro", uri=True)
        runs = db.execute("SELECT id, socket, status, reason, batch_uuid FROM runs ORDER BY socket").fetchall()
        self.assertEqual([(r[1], r[2]) for r in runs], [("A", "aborted"), ("B", "aborted")])
        self.assertEqual(len({r[4] for r in runs}), 1)
        for run_id, _, _, reason, _ in runs:
            self.assertIn("Jo Night", reason)
            kinds = db.execute("SELECT kind, actor FROM run_events WHERE run_id = ? ORDER BY id", (run_id,)).fetchall()
            self.assertEqual(kinds, [("start", "Jo Night"), ("abort", "Jo Night")])

    # Restarting after a crash: the run left running is interrupted, and shown.
    def test_restart_after_crash_shows_interrupted(self):
        s = self.serve("--sim-time-scale", "20")
        d = self.open(s.url)
        self.start_run(d, "SN-4004", "Eve")
        eventually("the run on", lambda: "RUNNING" in testid(d, "verdict").text, 30)
        s.proc.kill()  # a crash: nothing of hilt serve runs after this
        s.proc.wait()
        s2 = self.serve()
        d.get(s2.url)
        self.assertEqual(self.verdict(d, ["INTERRUPTED", "PASS", "FAIL"], 30), "INTERRUPTED")
        self.assertIn("SN-4004", testid(d, "verdict").text)


if __name__ == "__main__":
    missing = missing_tools()
    if missing:
        print("SKIPPED: the browser tests need " + ", ".join(missing) + " (scripts/dev setup installs them)")
        sys.exit(77)
    if not HILT or not os.access(HILT, os.X_OK):
        print("HILT_EXE must name the hilt executable")
        sys.exit(2)
    unittest.main()
