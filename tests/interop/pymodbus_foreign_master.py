#!/usr/bin/env python3
"""Another host driving a TT-MB-1 table: writes a changing heartbeat (register 2) every 100 ms,
as a host with remote control does (pymodbus, written from the ICD alone). Usage: PORT.
Prints "writing" once its first heartbeat is acknowledged; runs until killed."""
import sys
import time

from pymodbus.client import ModbusTcpClient  # pymodbus 3.x (Debian 12: 3.0.0)

c = ModbusTcpClient("127.0.0.1", port=int(sys.argv[1]), timeout=2)
assert c.connect(), "connect"
beat = 0
while True:
    beat = (beat + 1) % 65536
    try:
        rr = c.write_register(2, beat, slave=1)
    except TypeError:  # pymodbus 2.x names it unit
        rr = c.write_register(2, beat, unit=1)
    if beat == 1:
        print("writing" if not rr.isError() else "refused", flush=True)
    time.sleep(0.1)
