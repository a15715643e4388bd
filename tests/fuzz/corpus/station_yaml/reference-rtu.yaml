# The reference table over Modbus RTU (RS-485, TT-MB-1 defaults 19200 baud 8E1, unit 1).
station: lab3-table1-rtu
description: Lab 3, reference three-axis table, Modbus RTU over RS-485
turntable:
  type: modbus_rtu
  device: /dev/ttyUSB1
  baud: 19200
  parity: E
  data_bits: 8
  stop_bits: 1
  unit_id: 1
  timeout_ms: 500
  retries: 2
  map: TT-MB-1
unit:
  link: serial:/dev/ttyUSB0?baud=460800
site:
  latitude_deg: 45.0703
  longitude_deg: 7.6869
  height_m: 239.0
  table_zero_azimuth_deg: 12.35
limits:
  outer: {max_rate_dps: 60, max_accel_dps2: 100}
  middle: {max_rate_dps: 30, max_accel_dps2: 50}
  inner: {max_rate_dps: 60, max_accel_dps2: 100}
