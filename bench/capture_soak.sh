#!/bin/bash
# The capture target of docs/performance.md: `hilt capture` from a pty at 921600 baud, full-rate NAV + IMU frames
# (200 Hz each, 29.6 kB/s), uses <= 1 % of one core and loses nothing over 10 minutes of wall
# time. The unit is `hilt sim` on a pty at --time-scale 1 (real time); the capture's CPU time comes
# from its own rusage (user + sys, via /usr/bin/time), loss from `hilt decode --json` of the file:
# no counter gap, no CRC error, no skipped byte, and the NAV frames the 10 minutes should hold.
#
# Usage: bench/capture_soak.sh build/default/harness/hilt [SECONDS]   (default 600)
# Not part of ctest (it takes SECONDS of wall time, on a mostly idle core).
set -euo pipefail

hilt=$(realpath "$1")
seconds=${2:-600}
dir=$(mktemp -d /tmp/hilt_capture_soak.XXXXXX)
sim_pid=
cleanup() {
  if [[ -n $sim_pid ]]; then kill "$sim_pid" 2>/dev/null || true; wait "$sim_pid" 2>/dev/null || true; fi
  rm -rf "$dir"
}
trap cleanup EXIT

# The unit runs a little longer than the capture so that the capture never sees it end.
"$hilt" sim --rins-pty --pty-link "$dir/unit" --imu-frames --time-scale 1 \
  --duration $((seconds + 30)) >"$dir/sim.log" 2>&1 &
sim_pid=$!
for _ in $(seq 100); do [[ -e $dir/unit ]] && break; sleep 0.1; done
[[ -e $dir/unit ]] || { cat "$dir/sim.log"; echo "hilt sim made no pty" >&2; exit 1; }

echo "load average before: $(cut -d' ' -f1-3 /proc/loadavg)"
/usr/bin/time -f "%U %S %e %M" -o "$dir/time" \
  "$hilt" capture --link "serial:$dir/unit?baud=921600" --out "$dir/soak.rins" \
  --duration "$seconds" >"$dir/capture.log" 2>&1
echo "load average after:  $(cut -d' ' -f1-3 /proc/loadavg)"

read -r user sys wall rss_kb <"$dir/time"
"$hilt" decode "$dir/soak.rins" --json >"$dir/decode.json"
python3 - "$dir/decode.json" "$user" "$sys" "$wall" "$rss_kb" "$seconds" <<'EOF'
import json, sys
stats = json.load(open(sys.argv[1]))
user, sys_s, wall, rss_kb, seconds = map(float, sys.argv[2:])
f = stats["frames"]
cpu_pct = 100 * (user + sys_s) / wall
expected = 200 * seconds
lost = f["counter_gaps"] + f["crc_errors"] + f["bytes_skipped"]
# At least the frames of the duration (the pty also holds what the unit sent before the capture
# opened it), and every NAV frame with its IMU frame (+-1 at the ends).
complete = f["nav"] >= expected - 2 and abs(f["imu"] - f["nav"]) <= 1
print(f"hilt capture, {wall:.0f} s wall: {user:.2f} s user + {sys_s:.2f} s sys, peak {rss_kb / 1024:.1f} MB")
print(f"{'CPU of one core':<34} {cpu_pct:>8.3f} %   <= 1 %   {'ok' if cpu_pct <= 1 else 'MISS'}")
print(f"{'NAV / IMU frames (expected)':<34} {f['nav']:>8} / {f['imu']} ({expected:.0f})")
print(f"{'gaps + CRC errors + skipped bytes':<34} {lost:>8}     0        {'ok' if lost == 0 and complete else 'MISS'}")
EOF
