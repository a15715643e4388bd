# A fixture of four sockets on one table (docs/batch.md), against `hilt sim` behind real links:
#   hilt sim --units 4 --modbus-port 1502 --rins-tcp 4001,4002,4003,4004 \
#            --unit-modbus-port -,-,-,1503
# The table's Modbus TCP server on 127.0.0.1:1502; sockets A-C read their units' serial streams
# over TCP, socket D its unit over Modbus TCP (ICD RINS-MB-1). One run per unit, one batch:
#   hilt run --station stations/sim-batch.yaml --unit SN-A --unit SN-B --unit SN-C --unit SN-D
station: sim-batch
description: hilt sim, four units on one table (three serial streams over TCP, one Modbus TCP)
turntable:
  type: modbus_tcp
  host: 127.0.0.1
  port: 1502
  unit_id: 1
  timeout_ms: 500
  retries: 2
  map: TT-MB-1
units:
  - {socket: A, link: 'tcp:127.0.0.1:4001'}
  - {socket: B, link: 'tcp:127.0.0.1:4002'}
  - {socket: C, link: 'tcp:127.0.0.1:4003'}
  - {socket: D, link: 'modbus-tcp:127.0.0.1:1503?unit=1'}
site:
  latitude_deg: 40.0
  longitude_deg: 116.0
  height_m: 50.0
  table_zero_azimuth_deg: 0.0
limits:
  outer: {max_rate_dps: 60, max_accel_dps2: 100}
  middle: {max_rate_dps: 60, max_accel_dps2: 100}
  inner: {max_rate_dps: 60, max_accel_dps2: 100}
