#!/usr/bin/python3
"""A third-party RINS-MB-1 host (pymodbus) polling a unit by the ICD alone: FC 16 writes the
acknowledged counter (300-301), then FC 3 reads the record window (200..); the ICD allows the two
instead of one FC 23 (pymodbus 3.0's FC 23 client is broken on Debian 12). Decodes the records
itself (register k = payload bytes 2k, 2k+1; the RINS-SER-1 NAV layout) and checks:
  - the identity registers (revision 0x0101, 200 Hz, 42-register records, FIFO depth);
  - POLLS polls: every window starts just after the acknowledged counter, counters contiguous;
  - the NAV values plausible for the simulated site (LAT, LON, HEIGHT; status bit 0);
  - then it pauses PAUSE s (longer than the FIFO holds): the next window jumps by exactly the
    growth of the overflow count, close to PAUSE x 200 Hz x SCALE - depth records.
Prints one JSON line of what it saw; exit 0 when every check holds, 1 otherwise.

Usage: pymodbus_unit_poller.py PORT --polls N --pause S --scale X --lat D --lon D --height M
"""
import argparse
import json
import struct
import sys
import time

from pymodbus.client import ModbusTcpClient  # pymodbus 3.x (Debian 12: 3.0.0)

UNIT = 1
NAV = "<IHHddddddddfII"  # counter, status, reserved, heading, pitch, roll, ve, vn, vu, lat, lon, h, enc


def call(fn, *args):
    try:
        return fn(*args, slave=UNIT)
    except TypeError:  # pymodbus 2.x names it unit
        return fn(*args, unit=UNIT)


failures = []


def check(cond, what):
    if not cond:
        failures.append(what)
    return cond


def u32(hi, lo):
    return (hi << 16) | lo


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("port", type=int)
    ap.add_argument("--polls", type=int, default=300)
    ap.add_argument("--pause", type=float, default=2.0)
    ap.add_argument("--scale", type=float, default=1.0)
    ap.add_argument("--lat", type=float, default=40.0)
    ap.add_argument("--lon", type=float, default=116.0)
    ap.add_argument("--height", type=float, default=50.0)
    a = ap.parse_args()
    c = ModbusTcpClient("127.0.0.1", port=a.port, timeout=2)
    if not c.connect():
        print(json.dumps({"error": "cannot connect"}))
        return 1
    ident = call(c.read_holding_registers, 0, 14)
    if ident.isError():
        print(json.dumps({"error": "read 0..13: %s" % ident}))
        return 1
    r = ident.registers
    check(r[0] == 0x0101, "register 0 is ICD revision 0x0101")
    check(r[1] == 200, "register 1 is 200 Hz")
    check(r[2] == 42, "register 2: 42-register NAV records")
    size, depth = r[2], r[3]
    per_window = (125 - 4) // size
    count = 4 + per_window * size
    state = call(c.read_holding_registers, 100, 4).registers
    ack = (u32(state[0], state[1]) - 1) & 0xFFFFFFFF  # the oldest record is the first delivered

    def poll():
        w = call(c.write_registers, 300, [ack >> 16, ack & 0xFFFF])
        if w.isError():
            return None
        rr = call(c.read_holding_registers, 200, count)
        return None if rr.isError() else rr.registers

    counters, navs, failed, polls, breaks = [], [], 0, 0, 0
    overflow_at_start = None
    while polls < a.polls:
        w = poll()
        if w is None:
            failed += 1
            continue
        polls += 1
        first, n, overflow = u32(w[0], w[1]), w[2], w[3]
        if overflow_at_start is None:
            overflow_at_start = overflow
        if n == 0:
            time.sleep(per_window / 200.0 / a.scale / 2)
            continue
        if first != (ack + 1) & 0xFFFFFFFF:
            breaks += 1
        for i in range(n):
            regs = w[4 + i * size: 4 + (i + 1) * size]
            payload = struct.pack(">%dH" % size, *regs)
            nav = struct.unpack(NAV, payload[:84])
            check(nav[0] == (first + i) & 0xFFFFFFFF, "record counter is the window's + i")
            counters.append(nav[0])
            navs.append(nav)
        ack = (first + n - 1) & 0xFFFFFFFF
        if n < per_window:
            time.sleep(0.5 / 200.0 / a.scale)
    contiguous = all((b - a_) & 0xFFFFFFFF == 1 for a_, b in zip(counters, counters[1:]))
    check(breaks == 0 and contiguous, "counters contiguous over the polls")
    check(len(counters) > 0, "records received")
    lat = [n[9] for n in navs]
    lon = [n[10] for n in navs]
    hgt = [n[11] for n in navs]
    check(all(abs(x - a.lat) < 0.01 for x in lat), "latitude near %g deg" % a.lat)
    check(all(abs(x - a.lon) < 0.01 for x in lon), "longitude near %g deg" % a.lon)
    check(all(abs(x - a.height) < 10 for x in hgt), "height near %g m" % a.height)
    check(all(n[1] & 1 for n in navs), "status bit 0: navigation valid")
    check(all(n[12] < (1 << 26) and n[13] < (1 << 26) for n in navs), "encoders within 2^26")

    # The pause: acknowledged everything, then nothing for longer than the FIFO holds.
    w0 = poll()  # acknowledges the last record received
    if w0 is not None and w0[2] > 0:  # records that came meanwhile are taken too
        ack = (u32(w0[0], w0[1]) + w0[2] - 1) & 0xFFFFFFFF
        w0 = poll()
    overflow_before = w0[3] if w0 else None
    t0 = time.monotonic()
    time.sleep(a.pause)
    w1 = None
    while w1 is None:
        w1 = poll()
    paused = time.monotonic() - t0
    jump = (u32(w1[0], w1[1]) - ((ack + 1) & 0xFFFFFFFF)) & 0xFFFFFFFF
    grown = (w1[3] - overflow_before) & 0xFFFF if overflow_before is not None else None
    fifo = call(c.read_holding_registers, 102, 2).registers
    expected = paused * 200.0 * a.scale - depth
    check(grown == jump, "overflow count grew by exactly the counter jump")
    check(abs(jump - expected) <= 0.15 * expected + 4, "jump close to pause x rate - depth")
    check(fifo[0] >= depth - per_window, "the FIFO is full after the pause")
    c.close()
    print(json.dumps({"polls": polls, "failed_polls": failed, "records": len(counters),
                      "first": counters[0] if counters else None,
                      "last": counters[-1] if counters else None, "breaks": breaks,
                      "lat_min": min(lat, default=0), "lat_max": max(lat, default=0),
                      "depth": depth, "paused_s": paused, "jump": jump, "overflow_grown": grown,
                      "expected_lost": expected, "fifo_after": fifo[0], "failures": failures}))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
