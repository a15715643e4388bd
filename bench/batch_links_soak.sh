#!/bin/bash
# The batch links target of docs/performance.md: four units at 200 Hz (NAV + IMU frames) on four
# ptys at 921600 baud at once (`hilt sim --units 4`, one table), each read by its own
# `hilt capture` for SECONDS of wall time: 0 frames lost on every link, and hilt's CPU (the four
# captures together, user + sys from their rusage) <= 2 % of one core.
#
# Usage: bench/batch_links_soak.sh build/default/harness/hilt [SECONDS]   (default 600)
# Not part of ctest (it takes SECONDS of wall time, on a mostly idle machine).
set -euo pipefail

hilt=$(realpath "$1")
seconds=${2:-600}
dir=$(mktemp -d /tmp/hilt_batch_soak.XXXXXX)
sim_pid=
cleanup() {
  if [[ -n $sim_pid ]]; then kill "$sim_pid" 2>/dev/null || true; wait "$sim_pid" 2>/dev/null || true; fi
  rm -rf "$dir"
}
trap cleanup EXIT

"$hilt" sim --units 4 --rins-pty --pty-link "$dir/A,$dir/B,$dir/C,$dir/D" --imu-frames \
  --time-scale 1 --duration $((seconds + 30)) >"$dir/sim.log" 2>&1 &
sim_pid=$!
for _ in $(seq 100); do [[ -e $dir/D ]] && break; sleep 0.1; done
[[ -e $dir/D ]] || { cat "$dir/sim.log"; echo "hilt sim made no ptys" >&2; exit 1; }

echo "load average before: $(cut -d' ' -f1-3 /proc/loadavg)"
pids=()
for u in A B C D; do
  /usr/bin/time -f "%U %S %e %M" -o "$dir/time-$u" \
    "$hilt" capture --link "serial:$dir/$u?baud=921600" --out "$dir/$u.rins" \
    --duration "$seconds" >"$dir/capture-$u.log" 2>&1 &
  pids+=($!)
done
for p in "${pids[@]}"; do wait "$p"; done
echo "load average after:  $(cut -d' ' -f1-3 /proc/loadavg)"

for u in A B C D; do "$hilt" decode "$dir/$u.rins" --json >"$dir/decode-$u.json"; done
python3 - "$dir" "$seconds" <<'PY'
import json, sys
d, seconds = sys.argv[1], float(sys.argv[2])
cpu = wall_max = 0.0
ok = True
for u in "ABCD":
    user, sys_s, wall, rss_kb = map(float, open(f"{d}/time-{u}").read().split())
    f = json.load(open(f"{d}/decode-{u}.json"))["frames"]
    lost = f["counter_gaps"] + f["crc_errors"] + f["bytes_skipped"]
    complete = f["nav"] >= 200 * seconds - 2 and abs(f["imu"] - f["nav"]) <= 1
    ok = ok and lost == 0 and complete
    cpu += user + sys_s
    wall_max = max(wall_max, wall)
    print(f"unit {u}: NAV {f['nav']} IMU {f['imu']} (expected {200 * seconds:.0f}), lost {lost}, "
          f"{user + sys_s:.2f} s CPU, peak {rss_kb / 1024:.1f} MB")
pct = 100 * cpu / wall_max
print(f"{'CPU of one core, 4 captures':<34} {pct:>8.3f} %   <= 2 %   {'ok' if pct <= 2 else 'MISS'}")
print(f"{'frames lost on 4 links':<34} {'0' if ok else 'SOME':>8}     0        {'ok' if ok else 'MISS'}")
PY
