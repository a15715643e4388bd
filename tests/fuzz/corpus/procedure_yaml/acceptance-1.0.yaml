# Production acceptance of a dual-axis RINS: both asynchronies measured at 1, 6 and 12 deg/s with the
# scheme's outer flips, compensated and verified. About 2 h of rig time. See docs/procedures.md.
procedure: acceptance
version: "1.0"
description: >-
  ENU, navigation reset, rotation scheme at 1, 6 and 12 deg/s (4 cycles, 180 deg flips at 30 deg/s),
  gyro-encoder and gyro-accelerometer asynchrony with the rate-linearity check, compensation and a
  verification scheme.
steps:
  - attitude:
      name: turntable to East-North-Up
      enu: true
      settle_s: 5
      tolerance_deg: 0.05
  - nav_reset:
      settle_s: 10
  - scheme:
      name: rotation scheme at 1, 6 and 12 deg/s
      inner_rates_dps: [1, 6, 12]
      cycles: 4
      outer_rate_dps: 30
      outer_angle_deg: 180
      rest_s: 10
  - estimate:
      name: estimate asynchronies
      limits:
        - {measurement: frame_loss_pct, high: 0.1}
        - {measurement: crc_error_pct, high: 0.01}
        - {measurement: dt_ge_s, max_abs: 2.0e-3}   # compensable range
        - {measurement: dt_ga_s, max_abs: 2.0e-3}   # compensable range
        - {measurement: linear, expected: true}
        - name: hysteresis_acceptable
          any_of:
            - {measurement: hysteresis_significant, expected: false}
            - {measurement: hysteresis_abs_deg, high: 1.0e-4}
        - {measurement: flips_consistent, expected: true}
  - compensate:
      name: compensate (SET_COMPENSATION)
  - verify:
      name: verify after compensation
      inner_rates_dps: [6, 12]
      cycles: 1
      outer_rate_dps: 30
      outer_angle_deg: 180
      rest_s: 10
      limits:
        - {measurement: frame_loss_pct, high: 0.1}
        - {measurement: crc_error_pct, high: 0.01}
        - {measurement: dt_ge_s, max_abs: 10.0e-6}
        - {measurement: dt_ga_s, max_abs: 20.0e-6}
  - attitude:
      name: back to East-North-Up
      enu: true
      settle_s: 2
