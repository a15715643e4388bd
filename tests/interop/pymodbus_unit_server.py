#!/usr/bin/python3
"""A RINS-MB-1 unit written from the customer's ICD alone (rins-modbus.md) on pymodbus' Modbus
TCP server: hilt did not write it, so it checks hilt's reading of the ICD.

It makes RECORDS NAV records of its own at 200 Hz (the RINS-SER-1 NAV payload: counter, status,
attitude, velocity, position, encoders; the counter starts at START and wraps at 2^32) into a FIFO
of DEPTH records, and serves the register map: identity (0..13), FIFO state (100..104), the record
window (200..), the acknowledged counter (300-301), the record selection (310), the command block
(400..) and its handshake (450-451, set 10 ms after the write: the ICD allows up to 50 ms).

Prints its link spec (modbus-tcp:127.0.0.1:PORT?unit=1) on stdout when it serves. On SIGTERM it
writes REPORT (JSON: what it served, the commands it executed, how it was polled) and
REPORT.bin (the served NAV payloads in counter order) and exits 0.

Usage: pymodbus_unit_server.py REPORT [--records N] [--start C] [--depth D]
Where pymodbus cannot do what the ICD says, the choice is noted at the place (exceptions 1 and 3).
"""
import argparse
import asyncio
import json
import math
import random
import signal
import struct
import threading
import time

from pymodbus.datastore import ModbusServerContext
from pymodbus.interfaces import IModbusSlaveContext
from pymodbus.server.async_io import ModbusTcpServer

RATE_HZ = 200
NAV_REGS = 42  # 84-byte NAV payload
PER_WINDOW = (125 - 4) // NAV_REGS  # 2
WINDOW_REGS = 4 + PER_WINDOW * NAV_REGS  # 88
COMMAND_PARAMS = {0x10: 16, 0x11: 0, 0x12: 0, 0x13: 16, 0x14: 20}  # payload bytes per command id


def nav_payload(counter, k):
    """A plausible NAV payload of cycle k (the unit at rest at 40 N 116 E, the inner axis turning)."""
    inner = (k * 1000) % (1 << 26)
    return struct.pack("<IHHddddddddfII", counter, 0x0001, 0, (0.01 * k) % 360.0, 0.5, -0.25,
                       1e-4, -2e-4, 3e-5, 40.0 + 1e-9 * k, 116.0 - 1e-9 * k, 50.0, inner,
                       (k * 7) % (1 << 26))


def regs(payload):
    """Register k holds payload bytes 2k (high) and 2k+1 (low) (ICD, Byte order)."""
    return list(struct.unpack(">%dH" % (len(payload) // 2), payload))


def hi_lo(u32):
    return [(u32 >> 16) & 0xFFFF, u32 & 0xFFFF]


class Unit(IModbusSlaveContext):
    """The holding registers of RINS-MB-1 as a pymodbus slave context."""

    def __init__(self, records, start, depth):
        self.lock = threading.Lock()
        self.depth = depth
        self.fifo = []  # (counter, payload), oldest first
        self.next_counter = start
        self.overflow = 0
        self.boot_id = random.randint(1, 0xFFFF)
        self.ack = [0, 0]
        self.records_reg = 1
        self.last_seq, self.last_result = 0, 0
        self.served = []  # every payload made, in order
        self.commands = []  # executed: {"id", "sequence", "params"}
        self.requests = {"fc3": 0, "fc16": 0, "fc23": 0}
        self.acks_written = 0
        self.records = records

    # ---- the unit's side ----
    def produce(self):
        t0 = time.monotonic()
        for k in range(self.records):
            time.sleep(max(0.0, t0 + k / RATE_HZ - time.monotonic()))
            with self.lock:
                p = nav_payload(self.next_counter, k)
                self.served.append(p)
                if len(self.fifo) >= self.depth:
                    self.fifo.pop(0)
                    self.overflow = (self.overflow + 1) & 0xFFFF
                self.fifo.append((self.next_counter, p))
                self.next_counter = (self.next_counter + 1) & 0xFFFFFFFF

    # ---- pymodbus' interface; addresses are the protocol's (0-based) ----
    def reset(self):
        pass

    def validate(self, fx, address, count=1):
        end = address + count
        inside = lambda a, n: address >= a and end <= a + n
        readable = (inside(0, 14) or inside(100, 5) or inside(300, 2) or inside(310, 1)
                    or inside(450, 2) or (address == 200 and count <= WINDOW_REGS))
        # A read inside the window not starting at 200 should answer exception 3; pymodbus'
        # validate() can only refuse with exception 2, which the host also takes as an error.
        writable = (inside(300, 2) and count == 2) or inside(310, 1) or (
            address == 400 and 2 <= count <= 12)
        if fx == 3:
            return readable
        if fx == 16:
            return writable
        if fx == 23:  # pymodbus validates the write and the read range of FC 23 alike
            return readable or writable
        # Other function codes should answer exception 1; those pymodbus maps to holding
        # registers (6, 22) end here and answer exception 2.
        return False

    def getValues(self, fx, address, count=1):
        self.requests["fc%d" % fx] = self.requests.get("fc%d" % fx, 0) + 1
        with self.lock:
            image = {}
            ident = [0x0101, RATE_HZ, NAV_REGS, self.depth]
            ident += regs(b"PYMODBUS-UNIT-1".ljust(16, b"\0")) + [0x0203, self.boot_id]
            image.update(enumerate(ident))
            oldest = self.fifo[0][0] if self.fifo else self.next_counter
            status = struct.unpack_from("<H", self.fifo[-1][1], 4)[0] if self.fifo else 0
            image.update(zip(range(100, 105), hi_lo(oldest) + [len(self.fifo), self.overflow,
                                                               status]))
            window = self.fifo[:PER_WINDOW]
            w = hi_lo(oldest) + [len(window), self.overflow]
            for _, p in window:
                w += regs(p)
            w += [0] * (WINDOW_REGS - len(w))
            image.update(zip(range(200, 200 + WINDOW_REGS), w))
            image.update({300: self.ack[0], 301: self.ack[1], 310: self.records_reg,
                          450: self.last_seq, 451: self.last_result})
        return [image.get(a, 0) for a in range(address, address + count)]

    def setValues(self, fx, address, values):
        if fx == 16:
            self.requests["fc16"] += 1
        with self.lock:
            if address == 300:
                self.ack = list(values)
                self.acknowledge((values[0] << 16) | values[1])
            elif address == 310:
                self.records_reg = values[0] if values[0] == 1 else self.records_reg
            elif address == 400:
                self.command(values)

    def acknowledge(self, c):
        """Removes every record up to and including counter c (mod 2^32, within the FIFO)."""
        self.acks_written += 1
        if not self.fifo:
            return
        d = (c - self.fifo[0][0]) & 0xFFFFFFFF
        if d < len(self.fifo):
            del self.fifo[:d + 1]

    def command(self, values):
        ident, seq, params = values[0], values[1], values[2:]
        payload = b"".join(struct.pack(">H", r) for r in params)
        if ident not in COMMAND_PARAMS:
            result = 4
        elif len(payload) != COMMAND_PARAMS[ident]:
            result = 1
        else:
            result = 0
            self.commands.append({"id": ident, "sequence": seq, "params": payload.hex()})

        def done():  # the unit executes, then sets 450 to the sequence and 451 to the result
            with self.lock:
                self.last_seq, self.last_result = seq, result

        threading.Timer(0.01, done).start()

    def report(self):
        with self.lock:
            return {"served": len(self.served),
                    "first_counter": struct.unpack_from("<I", self.served[0])[0] if self.served else None,
                    "overflow": self.overflow, "fifo_left": len(self.fifo),
                    "boot_id": self.boot_id, "commands": self.commands,
                    "requests": self.requests, "acks_written": self.acks_written}


async def serve(unit):
    loop = asyncio.get_running_loop()
    server = ModbusTcpServer(ModbusServerContext(slaves={1: unit}, single=False),
                             address=("127.0.0.1", 0))
    task = asyncio.create_task(server.serve_forever())
    await server.serving
    port = server.server.sockets[0].getsockname()[1]
    print("modbus-tcp:127.0.0.1:%d?unit=1" % port, flush=True)
    stop = asyncio.Event()
    for s in (signal.SIGTERM, signal.SIGINT):
        loop.add_signal_handler(s, stop.set)
    threading.Thread(target=unit.produce, daemon=True).start()
    await stop.wait()
    await server.shutdown()
    task.cancel()


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("report")
    ap.add_argument("--records", type=int, default=1000)
    ap.add_argument("--start", type=lambda s: int(s, 0), default=0xFFFFFE00)
    ap.add_argument("--depth", type=int, default=4000)
    a = ap.parse_args()
    unit = Unit(a.records, a.start, a.depth)
    asyncio.run(serve(unit))
    with open(a.report + ".bin", "wb") as f:
        f.write(b"".join(unit.served))
    with open(a.report, "w") as f:
        json.dump(unit.report(), f)


if __name__ == "__main__":
    main()
