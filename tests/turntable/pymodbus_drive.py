#!/usr/bin/env python3
"""A third-party Modbus client (pymodbus) driving the simulated table by the documented TT-MB-1 map
only: identity, enable with heartbeat, a position move of the middle axis, exceptions, disable.
Usage: pymodbus_drive.py PORT TARGET_DEG. Exit 0 when every check holds; prints what it saw."""
import struct
import sys
import time

from pymodbus.client import ModbusTcpClient  # pymodbus 3.x (Debian 12: 3.0.0)

UNIT = 1


def call(fn, *args):
    try:
        return fn(*args, slave=UNIT)
    except TypeError:  # pymodbus 2.x names it unit
        return fn(*args, unit=UNIT)


def f32_words(value):  # ABCD: high word first
    hi, lo = struct.unpack(">HH", struct.pack(">f", value))
    return [hi, lo]


def words_f32(words):
    return struct.unpack(">f", struct.pack(">HH", *words))[0]


def check(cond, what):
    if not cond:
        print("FAIL:", what)
        sys.exit(1)


def main():
    port, target = int(sys.argv[1]), float(sys.argv[2])
    c = ModbusTcpClient("127.0.0.1", port=port, timeout=2)
    check(c.connect(), "connect")
    rr = call(c.read_holding_registers, 0, 6)
    check(not rr.isError(), "read 0..5")
    check(rr.registers[4] == 3, "number of axes is 3")
    check(rr.registers[0] & 1, "ready")
    beat = 1
    call(c.write_register, 2, beat)
    check(not call(c.write_register, 3, 1).isError(), "enable")
    base = 120  # middle axis
    check(not call(c.write_register, base, 0).isError(), "position mode")
    check(not call(c.write_registers, base + 2, f32_words(target)).isError(), "target position")
    check(not call(c.write_registers, base + 6, f32_words(50.0)).isError(), "max rate")
    check(not call(c.write_registers, base + 8, f32_words(100.0)).isError(), "acceleration")
    check(not call(c.write_register, 3, 5).isError(), "execute")
    deadline = time.time() + 5
    while time.time() < deadline:
        beat += 1
        call(c.write_register, 2, beat & 0xFFFF)
        st = call(c.read_holding_registers, base + 14, 1).registers[0]
        if st & 1:
            break
        time.sleep(0.05)
    check(st & 1, "middle axis in position")
    pos = words_f32(call(c.read_holding_registers, base + 10, 2).registers)
    print("middle axis at", pos)
    check(abs(pos - target) < 1e-3, "actual position is the target")
    bad = call(c.write_registers, base + 2, f32_words(400.0))
    check(bad.isError() and getattr(bad, "exception_code", None) == 3, "400 deg answers exception 3")
    unknown = call(c.read_holding_registers, 6, 1)
    check(unknown.isError() and getattr(unknown, "exception_code", None) == 2, "register 6 answers exception 2")
    check(not call(c.write_register, 3, 2).isError(), "disable")
    c.close()
    print("OK")


if __name__ == "__main__":
    main()
