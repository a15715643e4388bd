# A station with the reference three-axis table (ICD TT-MB-1) over Modbus TCP, its register map
# written out in full: copy this file and edit the map for another maker's controller.
station: lab3-table1
description: Lab 3, reference three-axis table, Modbus TCP
turntable:
  type: modbus_tcp            # sim | modbus_tcp | modbus_rtu | acl_tcp | acl_serial
  host: 192.168.10.20
  port: 502
  unit_id: 1
  timeout_ms: 500             # response timeout of one request
  retries: 2                  # further attempts, each after a flush or reconnect
  map:                        # or "map: TT-MB-1" for the built-in map
    name: TT-MB-1
    word_order: ABCD          # ABCD | CDAB | BADC | DCBA (32-bit values over two registers)
    position_range: 0_360     # 0_360 | pm180: how the controller reports positions
    heartbeat_period_ms: 200  # the host writes the heartbeat at least this often (<= 200)
    registers:                # holding registers, 0-based addresses
      status: 0
      fault_code: 1
      heartbeat: 2
      command: 3
      axis_count: 4
      firmware_version: 5
    status_bits:              # bit numbers in the status register (-1: the controller has none)
      ready: 0
      all_in_position: 1
      any_moving: 2
      fault: 3
      emergency_stop: 4
      remote_enabled: 5
    axis_status_bits:
      in_position: 0
      moving: 1
      limit: 2
      fault: 3
    commands:                 # values written to the command register
      enable: 1
      disable: 2
      stop_all: 3
      clear_fault: 4
      execute: 5
    modes:                    # values of an axis mode register
      position: 0
      rate: 1
    fault_codes:
      0: none
      1: axis following error
      2: axis limit
      3: emergency stop
      4: over-speed
      5: amplifier fault
      7: watchdog expired
    axes:                     # TT-MB-1 geometry: outer (azimuth), middle (pitch), inner (roll)
      outer:
        sign: 1               # register angle = sign * geometric angle + offset_deg
        offset_deg: 0
        mode: 100
        target_position: {address: 102, type: f32}
        target_rate: {address: 104, type: f32}
        max_rate: {address: 106, type: f32}
        accel: {address: 108, type: f32}
        actual_position: {address: 110, type: f32}
        actual_rate: {address: 112, type: f32}
        status: 114
      middle:
        sign: 1
        offset_deg: 0
        mode: 120
        target_position: {address: 122, type: f32}
        target_rate: {address: 124, type: f32}
        max_rate: {address: 126, type: f32}
        accel: {address: 128, type: f32}
        actual_position: {address: 130, type: f32}
        actual_rate: {address: 132, type: f32}
        status: 134
      inner:
        sign: 1
        offset_deg: 0
        mode: 140
        target_position: {address: 142, type: f32}
        target_rate: {address: 144, type: f32}
        max_rate: {address: 146, type: f32}
        accel: {address: 148, type: f32}
        actual_position: {address: 150, type: f32}
        actual_rate: {address: 152, type: f32}
        status: 154
unit:
  link: serial:/dev/ttyUSB0?baud=460800
site:
  latitude_deg: 45.0703
  longitude_deg: 7.6869
  height_m: 239.0
  table_zero_azimuth_deg: 12.35   # measured at installation, from north towards east
limits:                           # station limits: may be tighter than the table's
  outer: {max_rate_dps: 60, max_accel_dps2: 100}
  middle: {max_rate_dps: 30, max_accel_dps2: 50}
  inner: {max_rate_dps: 60, max_accel_dps2: 100}
