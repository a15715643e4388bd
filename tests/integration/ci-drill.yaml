# ci-acceptance up to its estimate (no compensation and verification scheme): the drill matrices'
# cells that must survive a drill and pass, at half the rig time. Its steps, scheme and limits are
# ci-acceptance's (procedures/files/ci-acceptance.yaml), so a drill mid-scheme (150 s of rig time)
# lands in the same scheme; full ci-acceptance runs stay on every transport elsewhere.
procedure: ci-drill
version: "1.0"
description: ci-acceptance's scheme and estimate, for the fault-drill matrices.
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
