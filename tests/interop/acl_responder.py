#!/usr/bin/env python3
"""An ACUTROL3000 ACL responder written from the ICD's part B (the language) alone.

It is the second implementation hilt's ACL driver is tested against: a TCP server on
127.0.0.1 that parses ACL the way part B describes it (case-insensitive mnemonics, any leading
part of a mnemonic, compound messages with the parser staying at the node above the last
mnemonic, a leading ':' back to the root, queries with '?', the Read subsystem also without
'?'), answers every message once (B.3), and moves simulated axes with a profiler whose
"profile complete" bits (A<n>DYN 8/9) come before the feedback has settled (B.10).

Prints "PORT <n>" on stdout once it listens. Options pick each reading part B leaves open, so a
test can check the driver copes with all of them.
"""
import argparse
import json
import math
import socket
import struct
import sys
import threading
import time

TREE = {
    "UTILITY": {"LOCKOUT": {}, "FORMAT": {}},
    "STATUS": {"MSG": {}, "MSGCLR": {}, "CSR": {}, "STB": {}},
    "INTERLOCK": {"CLOSE": {}, "OPEN": {}, "RESET": {}},
    "MODE": {"OFF": {}, "POSITION": {}, "RATE": {}},
    "DEMAND": {"POSITION": {}, "RATE": {}},
    "READ": {"POSITION": {}, "RATE": {}},
    "LIMIT": {"ABSOLUTE": {}, "RATE": {}, "ACCELERATION": {}},
    "QUERY": {"SYSTEM": {}},
}


class AclError(Exception):
    def __init__(self, code, text):
        super().__init__(text)
        self.code = code
        self.text = text


# Ties the manual settles itself (B.2): ":L:A" is Limit:Acceleration.
PREFERRED = {"A": "ACCELERATION"}


def resolve(children, token):
    """The child a (possibly shortened) mnemonic names, per B.2's examples."""
    t = token.upper()
    if t in children:
        return t
    if PREFERRED.get(t) in children:
        return PREFERRED[t]
    hits = [name for name in children if name.startswith(t)]
    if len(hits) == 1:
        return hits[0]
    if not hits:
        raise AclError(-113, 'Undefined header "%s"' % token)
    raise AclError(-113, 'Ambiguous header "%s"' % token)


class Axis:
    def __init__(self, number, args):
        self.n = number
        self.mode = "O"  # O off, P position, R rate
        self.servoed = False
        self.faulted = False
        self.fault_text = ""
        self.pos = 0.0  # profiler position, unwrapped
        self.vel = 0.0  # profiler rate
        self.fb = 0.0  # feedback position (lags the profiler, rings down)
        self.fb_vel = 0.0
        self.pos_demand = 0.0
        self.rate_demand = 0.0
        self.abs_rate = args.abs_rate.get(number, 1000.0)
        self.abs_acc = args.abs_acc.get(number, 1000.0)
        self.limit_rate = {"P": self.abs_rate, "R": self.abs_rate}  # per profiler mode (B.9)
        self.limit_acc = {"P": self.abs_acc, "R": self.abs_acc}
        self.closed_at = None
        self.trip_after = args.trip.get(number)

    def profile_complete(self):
        if self.mode == "P":
            err = self.wrap_err(self.pos_demand - self.pos)
            return abs(err) < 1e-6 and abs(self.vel) < 1e-6
        if self.mode == "R":
            return abs(self.vel - self.rate_demand) < 1e-9
        return False

    @staticmethod
    def wrap_err(e):
        e = math.fmod(e, 360.0)
        if e > 180.0:
            e -= 360.0
        if e <= -180.0:
            e += 360.0
        return e

    def step(self, dt, now):
        if self.servoed and self.trip_after is not None and self.closed_at is not None:
            if now - self.closed_at >= self.trip_after:
                self.trip_after = None
                self.trip("Axis %d hardware interlock INTLK1 open: drive amplifier fault" % self.n)
        acc = self.limit_acc.get(self.mode, self.abs_acc)
        if not self.servoed:
            target_v = 0.0
            acc = acc * 4
        elif self.mode == "P":
            err = self.wrap_err(self.pos_demand - self.pos)
            vmax = self.limit_rate["P"]
            target_v = math.copysign(min(vmax, math.sqrt(2.0 * acc * abs(err))), err)
            if abs(err) < acc * dt * dt and abs(self.vel) < acc * dt * 2:
                self.pos += err
                self.vel = 0.0
                target_v = None
        elif self.mode == "R":
            target_v = max(-self.abs_rate, min(self.abs_rate, self.rate_demand))
        else:
            target_v = 0.0
        if target_v is not None:
            dv = max(-acc * dt, min(acc * dt, target_v - self.vel))
            self.vel += dv
            self.pos += self.vel * dt
        # feedback: a damped second-order follower of the profiler (ring-down after a move)
        w, zeta = 25.0, 0.35
        a = w * w * (self.pos - self.fb) + 2 * zeta * w * (self.vel - self.fb_vel)
        self.fb_vel += a * dt
        self.fb += self.fb_vel * dt

    def trip(self, text):
        self.faulted = True
        self.servoed = False
        self.fault_text = text
        STATE.errors.append(text)

    def dyn(self):
        bits = 0
        if self.mode == "P" and self.profile_complete():
            bits |= 1 << 8
        if self.mode == "R" and self.profile_complete():
            bits |= 1 << 9
        return bits

    def state_word(self):
        code = {"P": 0, "R": 1, "O": 6}[self.mode]
        bits = code
        if self.servoed:
            bits |= 1 << 4
        elif not self.faulted:
            bits |= 1 << 5
        if self.faulted:
            bits |= (1 << 7) | (1 << 8)
        return bits


class State:
    def __init__(self):
        self.lock = threading.Lock()
        self.errors = []
        self.lockout = False
        self.axes = {}
        self.t = 0.0
        self.last = time.monotonic()
        self.scale = 1.0


STATE = State()
ARGS = None


def advance():
    now = time.monotonic()
    elapsed = (now - STATE.last) * STATE.scale
    STATE.last = now
    dt = 0.001
    while elapsed > 0:
        h = min(dt, elapsed)
        STATE.t += h
        for ax in STATE.axes.values():
            ax.step(h, STATE.t)
        elapsed -= h


def fmt(x):
    return ("%." + str(ARGS.decimals) + "f") % x


def fmt_pos(x):
    x = math.fmod(x, 360.0)
    if ARGS.range == 360:
        if x < 0:
            x += 360.0
        if x >= 360.0:
            x -= 360.0
    else:
        if x > 180.0:
            x -= 360.0
        if x <= -180.0:
            x += 360.0
    return fmt(x)


def axis_arg(text):
    t = text.strip()
    if not t.isdigit() or int(t) not in STATE.axes:
        raise AclError(-222, "PARAMETER OUT OF RANGE: axis %s" % t)
    return STATE.axes[int(t)]


def number(text):
    try:
        return float(text.strip().replace(" ", ""))
    except ValueError:
        raise AclError(-104, 'Data type error "%s"' % text)


def need(args, n):
    if len(args) < n:
        raise AclError(-109, "Missing parameter")


MODE_WORDS = {"O": "Off", "P": "Position", "R": "Rate"}


def execute(path, query, args):
    """Runs one unit; returns its text (None for a command without data)."""
    key = ":".join(path)
    if key in ("READ:POSITION", "READ:RATE"):
        query = True  # the Read subsystem also answers without '?'
    if key == "UTILITY:LOCKOUT":
        if query:
            return "ON" if STATE.lockout else "OFF"
        need(args, 1)
        v = args[0].strip().upper()
        if v not in ("ON", "OFF"):
            raise AclError(-224, "Illegal parameter value")
        STATE.lockout = v == "ON"
        return None
    if key == "UTILITY:FORMAT":
        return "FLOAT" if query else None
    if key == "STATUS:MSG" and query:
        need(args, 1)
        if resolve({"QERROR": 0, "QFAULT": 0, "QCMMD": 0, "QDATA": 0, "QALL": 0},
                   args[0].strip()) not in ("QERROR", "QALL"):
            return ""
        if len(args) > 1 and args[1].strip().upper() == "ALL":
            out = ";".join(STATE.errors)
            STATE.errors.clear()
            return out
        return STATE.errors.pop(0) if STATE.errors else ""
    if key == "STATUS:MSGCLR" and not query:
        STATE.errors.clear()
        return None
    if key == "STATUS:STB" and query:
        return str(stb())
    if key == "STATUS:CSR" and query:
        need(args, 1)
        reg = args[0].strip().upper()
        value = csr(reg)
        if len(args) > 1:
            return str((value >> int(args[1])) & 1)
        return str(value)
    if key == "INTERLOCK" and query:
        need(args, 1)
        ax = axis_arg(args[0])
        return "Fault" if ax.faulted else ("Close" if ax.servoed else "Open")
    if key == "INTERLOCK:CLOSE" and not query:
        need(args, 1)
        ax = axis_arg(args[0])
        if ax.faulted:
            raise AclError(-200, "Axis %d is faulted: reset the interlock first" % ax.n)
        if not ax.servoed:
            ax.servoed = True
            ax.closed_at = STATE.t
            ax.pos_demand = ax.pos  # a stale demand does not make the axis jump on servo
            ax.rate_demand = 0.0
        return None
    if key == "INTERLOCK:OPEN" and not query:
        need(args, 1)
        axis_arg(args[0]).servoed = False
        return None
    if key == "INTERLOCK:RESET" and not query:
        if args and args[0].strip() and ARGS.strict_reset:
            raise AclError(-108, "Parameter not allowed: Interlock:Reset takes no axis")
        for ax in STATE.axes.values():
            if ax.faulted:
                ax.faulted = False
                ax.fault_text = ""
        return None
    if key == "MODE" and query:
        need(args, 1)
        m = axis_arg(args[0]).mode
        return MODE_WORDS[m] if ARGS.mode_reply == "word" else m
    if key == "MODE" and not query:
        need(args, 2)
        m = resolve({"OFF": 0, "POSITION": 0, "RATE": 0}, args[1].strip())[0]
        targets = STATE.axes.values() if args[0].strip().upper() == "ALL" else [axis_arg(args[0])]
        for ax in targets:
            set_mode(ax, m)
        return None
    if key in ("MODE:OFF", "MODE:POSITION", "MODE:RATE") and not query:
        need(args, 1)
        targets = STATE.axes.values() if args[0].strip().upper() == "ALL" else [axis_arg(args[0])]
        for ax in targets:
            set_mode(ax, path[1][0])
        return None
    if key == "DEMAND:POSITION":
        need(args, 1)
        ax = axis_arg(args[0])
        if query:
            return fmt_pos(ax.pos_demand)
        need(args, 2)
        ax.pos_demand = number(args[1].split(",")[0].replace("DEG", "").replace("deg", ""))
        return None
    if key == "DEMAND:RATE":
        need(args, 1)
        ax = axis_arg(args[0])
        if query:
            return fmt(ax.rate_demand)
        need(args, 2)
        ax.rate_demand = number(args[1].replace("DPS", "").replace("dps", ""))
        return None
    if key == "READ:POSITION":
        need(args, 1)
        return fmt_pos(axis_arg(args[0]).fb)
    if key == "READ:RATE":
        need(args, 1)
        return fmt(axis_arg(args[0]).fb_vel)
    if key == "LIMIT:ABSOLUTE" and query:
        need(args, 1)
        ax = axis_arg(args[0])
        return ",".join([fmt(ax.abs_rate), fmt(ax.abs_acc), fmt(10000.0), fmt(-180.0),
                         fmt(180.0), fmt(ax.abs_rate * 1.1)])
    if key in ("LIMIT:RATE", "LIMIT:ACCELERATION"):
        # legacy form, mode first: :LIM:RATE P,1,120.0 ; :LIM:ACC P,1,1500.0 (B.9)
        need(args, 2)
        m = args[0].strip().upper()[:1]
        if m not in ("P", "R", "O", "A", "S", "T"):
            raise AclError(-224, "Illegal mode %s" % args[0])
        ax = axis_arg(args[1])
        table = ax.limit_rate if key == "LIMIT:RATE" else ax.limit_acc
        if query:
            return fmt(table.get(m, 0.0))
        need(args, 3)
        v = number(args[2])
        cap = ax.abs_rate if key == "LIMIT:RATE" else ax.abs_acc
        if v <= 0 or v > cap:
            raise AclError(-222, "PARAMETER OUT OF RANGE: %s beyond the absolute limit %s"
                           % (fmt(v), fmt(cap)))
        table[m] = v
        return None
    if key == "QUERY:SYSTEM" and query:
        return ",".join([str(len(STATE.axes))] + [str(n) for n in sorted(STATE.axes)])
    raise AclError(-113, 'Undefined header "%s%s"' % (key, "?" if query else ""))


def set_mode(ax, m):
    if ax.mode != m:
        if m == "P":
            ax.pos_demand = ax.pos
        if m == "R":
            ax.rate_demand = 0.0
    ax.mode = m


def stb():
    bits = 0
    if any(ax.faulted for ax in STATE.axes.values()):
        bits |= 1
    if STATE.errors:
        bits |= 1 << 7
    if bits:
        bits |= 1 << 6
    return bits


def csr(reg):
    for n, ax in STATE.axes.items():
        p = "A%d" % n
        if reg == p + "DYN":
            return ax.dyn()
        if reg in (p + "STATE", p + "STATIC"):
            return ax.state_word()
        if reg == p + "INTLK":
            return (1 << 7) if ax.faulted else 0
    if reg == "SI":
        v = 0
        for n, ax in STATE.axes.items():
            if ax.faulted:
                v |= 1 << (2 + 2 * (n - 1))
        return v
    if reg in ("SUP", "SUP0"):
        v = 1 << 1
        if STATE.lockout:
            v |= 1 << 2
        if not STATE.errors:
            v |= 1 << 13
        return v
    if reg == "ACP":
        return sum(1 << n for n, ax in STATE.axes.items() if ax.faulted)
    raise AclError(-224, "Unknown register %s" % reg)


def run_message(msg):
    """One message (units split by ';'); returns (error code, reply text)."""
    node = []  # path of the node the parser stands at
    results = []
    for unit in msg.split(";"):
        unit = unit.strip()
        if not unit:
            continue  # a trailing ';' (B.2)
        if unit.startswith("*"):
            head = unit.split()[0].upper()
            if head == "*IDN?":
                results.append(ARGS.idn)
            elif head == "*STB?":
                results.append(str(stb()))
            elif head == "*CLS":
                STATE.errors.clear()
            else:
                raise AclError(-113, 'Undefined header "%s"' % head)
            continue
        parts = unit.split(None, 1)
        header = parts[0]
        data = parts[1] if len(parts) > 1 else ""
        if "," in header:
            raise AclError(-103, 'Invalid separator: comma between header and data in "%s"'
                           % unit)
        query = header.endswith("?")
        if query:
            header = header[:-1]
        absolute = header.startswith(":") or not node
        tokens = [t for t in header.lstrip(":").split(":")]
        if any(not t for t in tokens):
            raise AclError(-102, 'Syntax error in "%s"' % unit)
        start = [] if absolute else list(node)
        children = TREE
        for name in start:
            children = children[name]
        path = list(start)
        for t in tokens:
            if not children and path:
                raise AclError(-113, 'Undefined header "%s"' % unit)
            try:
                name = resolve(children, t)
            except AclError:
                if not absolute and path == start and start:
                    raise AclError(-113, 'Relative header "%s" outside the current subsystem'
                                   % unit)
                raise
            path.append(name)
            children = children[name]
        args = [a for a in data.split(",")] if data.strip() else []
        out = execute(path, query, args)
        node = path[:-1]
        if out is not None:
            results.append(out)
    return 0, ";".join(results) if results else "OK"


def reply_bytes(code, text):
    body = text.encode()
    if ARGS.framing == "prefixed":
        return struct.pack("<iI", code, len(body)) + body
    end = b"\r\n" if ARGS.line_end == "crlf" else b"\n"
    if code != 0:
        body = ("%d,%s" % (code, text)).encode()
    return body + end


def log(entry):
    if ARGS.log:
        with open(ARGS.log, "a") as f:
            f.write(json.dumps(entry) + "\n")


def serve_client(conn):
    buf = b""
    with conn:
        while True:
            try:
                chunk = conn.recv(4096)
            except OSError:
                return
            if not chunk:
                return
            buf += chunk
            while True:
                cut = [i for i in (buf.find(b"\n"), buf.find(b"\0")) if i >= 0]
                if not cut:
                    break
                i = min(cut)
                raw, buf = buf[:i], buf[i + 1:]
                msg = raw.decode(errors="replace").rstrip("\r").strip()
                if not msg:
                    continue
                with STATE.lock:
                    advance()
                    try:
                        code, text = run_message(msg)
                    except AclError as e:
                        code, text = e.code, e.text
                        STATE.errors.append('%d,"%s"' % (e.code, e.text))
                    log({"t": STATE.t, "msg": msg, "code": code, "reply": text})
                try:
                    conn.sendall(reply_bytes(code, text))
                except OSError:
                    return


def axis_values(text):
    out = {}
    for item in filter(None, text.split(",")):
        n, v = item.split(":")
        out[int(n)] = float(v)
    return out


def main():
    global ARGS
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--port", type=int, default=0)
    p.add_argument("--axes", type=int, default=3)
    p.add_argument("--framing", choices=["prefixed", "line"], default="prefixed")
    p.add_argument("--line-end", choices=["lf", "crlf"], default="lf")
    p.add_argument("--mode-reply", choices=["letter", "word"], default="letter")
    p.add_argument("--decimals", type=int, default=4)
    p.add_argument("--range", type=int, choices=[360, 180], default=180)
    p.add_argument("--abs-rate", type=axis_values, default={}, help="e.g. 1:400,2:300,3:500")
    p.add_argument("--abs-acc", type=axis_values, default={})
    p.add_argument("--trip", type=axis_values, default={},
                   help="axis:seconds after its interlock closed -> hardware interlock fault")
    p.add_argument("--time-scale", type=float, default=1.0)
    p.add_argument("--strict-reset", action="store_true",
                   help="answer an error to :Interlock:Reset with an axis (B.5 question 5)")
    p.add_argument("--foreign", action="store_true",
                   help="start as if another host drives the table: lockout on, axes servoed")
    p.add_argument("--idn", default="Acutronic R&D USA,Acutrol3000,4711,A8800-001-01.000-a")
    p.add_argument("--log", default="")
    ARGS = p.parse_args()
    STATE.scale = ARGS.time_scale
    for n in range(1, ARGS.axes + 1):
        STATE.axes[n] = Axis(n, ARGS)
    if ARGS.foreign:
        STATE.lockout = True
        for ax in STATE.axes.values():
            ax.servoed = True
            ax.mode = "P"
    srv = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    srv.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    srv.bind(("127.0.0.1", ARGS.port))
    srv.listen(4)
    print("PORT %d" % srv.getsockname()[1], flush=True)
    while True:
        conn, _ = srv.accept()
        threading.Thread(target=serve_client, args=(conn,), daemon=True).start()


if __name__ == "__main__":
    sys.exit(main())
