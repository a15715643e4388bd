# CI-sized acceptance: the acceptance procedure's steps and limits with short schemes (about 10 min
# of rig time), for tests against `hilt sim` over real links. See docs/procedures.md.
procedure: ci-acceptance
version: "1.0"
description: Acceptance with one cycle at 6 and 12 deg/s, compensation and a verification of the same.
steps:
  - attitude:
      enu: true
      settle_s: 1
      tolerance_deg: 0.05
  - nav_reset:
      settle_s: 2
  - scheme:
      inner_rates_dps: [6, 12]
      cycles: 1
      outer_rate_dps: 30
      outer_angle_deg: 180
      rest_s: 2
  - estimate:
      limits:
        - {measurement: frame_loss_pct, high: 0.1}
        - {measurement: crc_error_pct, high: 0.01}
        - {measurement: dt_ge_s, max_abs: 2.0e-3}
        - {measurement: dt_ga_s, max_abs: 2.0e-3}
        - {measurement: linear, expected: true}
        - name: hysteresis_acceptable
          any_of:
            - {measurement: hysteresis_significant, expected: false}
            - {measurement: hysteresis_abs_deg, high: 1.0e-4}
        - {measurement: flips_consistent, expected: true}
  - compensate: {}
  - verify:
      inner_rates_dps: [6, 12]
      cycles: 1
      rest_s: 2
      limits:
        - {measurement: dt_ge_s, max_abs: 10.0e-6}
        - {measurement: dt_ga_s, max_abs: 40.0e-6}
