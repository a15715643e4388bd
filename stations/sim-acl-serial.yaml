# `hilt sim` as an ACUTROL3000 controller in ACL on a pseudo-terminal, the RS-232 link
# (hilt sim --tt-protocol acl --acl-pty --acl-pty-link /tmp/hilt-sim-acl --rins-tcp 4001).
station: sim-acl-serial
description: hilt sim in ACL over a serial line (pty) and a TCP serial link
turntable:
  type: acl_serial
  device: /tmp/hilt-sim-acl   # on a real station: /dev/serial/by-id/...
  baud: 9600                  # TM-9411: 9600 8N1, no flow control
  axes: {outer: 1, middle: 2, inner: 3}
  framing: prefixed
  terminator: crlf
  timeout_ms: 1000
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
