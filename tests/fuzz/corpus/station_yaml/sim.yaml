# The in-process simulated rig as a station file (the same as the built-in default station):
# simulated turntable and unit in virtual time.
station: sim
description: In-process simulated rig (virtual time)
turntable:
  type: simulated
unit:
  link: sim
site:
  latitude_deg: 40.0
  longitude_deg: 116.0
  height_m: 50.0
  table_zero_azimuth_deg: 0.0
limits:
  outer: {max_rate_dps: 60, max_accel_dps2: 100}
  middle: {max_rate_dps: 60, max_accel_dps2: 100}
  inner: {max_rate_dps: 60, max_accel_dps2: 100}
