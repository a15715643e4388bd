# Lab characterisation: the stairs at many inner rates with more cycles, no compensation, and no
# verdict beyond data quality. About 5 h of rig time. See docs/procedures.md.
procedure: characterisation
version: "1.0"
description: >-
  Stairs at 1, 2, 4, 6, 8 and 12 deg/s with 6 cycles each and the scheme's outer flips; the
  asynchronies, hysteresis and linearity are recorded as data; only the link quality is judged.
steps:
  - prompt:
      message: Unit mounted, cabled and powered; table area clear?
  - attitude:
      name: turntable to East-North-Up
      enu: true
      settle_s: 10
  - nav_reset:
      settle_s: 30
  - scheme:
      name: rotation scheme at 1, 2, 4, 6, 8 and 12 deg/s
      inner_rates_dps: [1, 2, 4, 6, 8, 12]
      cycles: 6
      outer_rate_dps: 30
      outer_angle_deg: 180
      rest_s: 30
  - estimate:
      name: characterise asynchronies
      limits:
        - {measurement: frame_loss_pct, high: 0.1}
        - {measurement: crc_error_pct, high: 0.01}
  - attitude:
      name: back to East-North-Up
      enu: true
      settle_s: 2
