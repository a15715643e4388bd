# `hilt sim` behind real links: its Modbus TCP server on 127.0.0.1:1502 (hilt sim --modbus-port
# 1502) and the unit on a TCP serial stream (hilt sim --rins-tcp 4001).
station: sim-modbus
description: hilt sim over Modbus TCP and a TCP serial link
turntable:
  type: modbus_tcp
  host: 127.0.0.1
  port: 1502
  unit_id: 1
  timeout_ms: 500
  retries: 2
  map: TT-MB-1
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
