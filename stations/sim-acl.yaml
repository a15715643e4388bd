# `hilt sim` as an ACUTROL3000 controller in ACL over TCP on 127.0.0.1:9878
# (hilt sim --tt-protocol acl --rins-tcp 4001) and the unit on a TCP serial link.
station: sim-acl
description: hilt sim in ACL over TCP and a TCP serial link
turntable:
  type: acl_tcp               # acl_tcp | acl_serial (also modbus_tcp, modbus_rtu, sim)
  host: 127.0.0.1
  port: 9878                  # TM-9384C; acutrol.py uses 9888
  axes: {outer: 1, middle: 2, inner: 3}   # a 2-axis table has no middle
  framing: prefixed           # prefixed (8-byte header) | line
  byte_order: little          # of the prefixed header
  trailer: none               # none | lf | crlf | nul after the counted text
  terminator: crlf            # crlf | lf after every command
  timeout_ms: 1000
  retries: 2
  interlock_reset: no_axis    # no_axis (the manual) | with_axis (acutrol.py)
  reset_faulted_on_enable: false
  profile_limits: legacy      # legacy (:Limit:Rate P,n,v) | axis_first | none
  window_deg: 0.002           # hilt's in-position window ...
  dwell_ms: 100               # ... held this long, with the profiler's done bit
  keeper: true                # a keeper process safes the table if hilt dies
unit:
  link: tcp:127.0.0.1:4001
site:
  latitude_deg: 40.0
  longitude_deg: 116.0
  height_m: 50.0
  table_zero_azimuth_deg: 0.0
limits:
  outer: {max_rate_dps: 60, max_accel_dps2: 100}
  middle: {max_rate_dps: 60, max_accel_dps2: 100}
  inner: {max_rate_dps: 60, max_accel_dps2: 100}
