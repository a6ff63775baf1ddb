#!/usr/bin/env bash
# A soak: the daemon on the demo drive looped for MINUTES (the capture plays again from its start
# each time it ends: its clock goes back and the session starts again), or with --nodes the node
# pipeline (pointcloud_map_loader, voxel_filter, ndt_scanmatcher; lidar_driver looping). Every 5 s
# (2 s in a run under 10 minutes) it samples each process's resident memory, open files and threads; `ndtloc topic hz` times the
# arrivals of /localized_pose; every scan's latency comes from the estimate's TUM.
# It passes (exit 0) when, after the first tenth of the run (the warm-up):
#   - resident memory grows by at most 2 % (the last tenth's largest sample against the second
#     tenth's median), open files and threads not at all;
#   - no gap between two poses is longer than two scan periods (0.2 s at --speed 1);
#   - the latency p99 of the last tenth of the scans is within 25 % (or 2 ms) of the second tenth's.
# Figures and verdicts in OUT/report.txt; the samples in OUT/samples.csv.
#   scripts/soak.sh [MINUTES] [--nodes] [--speed X] [--data DIR] [--bin DIR] [--out DIR]
# MINUTES 30; --speed 1 (times real time); --data build/demo (map.pcd and drive/ as
# scripts/demo-data.sh makes them); --bin: built binaries (else it installs, builds and simulates as
# demo.sh does); --out build/soak/daemon or build/soak/nodes. DDS on ROS_DOMAIN_ID, loopback only.
set -euo pipefail
cd "$(dirname "$0")/.."
minutes=30 mode=daemon speed=1 data=build/demo bin= out=
while [[ $# -gt 0 ]]; do
  case "$1" in
    --nodes) mode=nodes ;;
    --speed) speed=$2; shift ;;
    --data) data=$2; shift ;;
    --bin) bin=$2; shift ;;
    --out) out=$2; shift ;;
    [0-9]*) minutes=$1 ;;
    *) echo "soak.sh: unknown argument $1" >&2; exit 2 ;;
  esac
  shift
done
if [[ -z "$bin" ]]; then
  scripts/install-deps.sh
  cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
  cmake --build build -j "$(nproc)" --target ndtloc lidar_driver voxel_filter ndt_scanmatcher pointcloud_map_loader
  scripts/demo-data.sh
  bin=build/bin
fi
bin=$(realpath "$bin") data=$(realpath "$data") out=${out:-build/soak/$mode}
rm -rf "$out" && mkdir -p "$out" && out=$(realpath "$out")
seconds=$(awk -v m="$minutes" 'BEGIN { printf "%d", m * 60 }')
export ROS_LOCALHOST_ONLY=1 ROS_DOMAIN_ID=${ROS_DOMAIN_ID:-0}

pids=()
cleanup() { [[ ${#pids[@]} -gt 0 ]] && kill -INT "${pids[@]}" 2>/dev/null || true; wait 2>/dev/null || true; }
trap cleanup EXIT
if [[ $mode == daemon ]]; then
  # The demo's configuration with the capture looped and the start taken from the ground truth at
  # each pass (a search would be a gap in the poses by design, at every loop).
  sed -e "s#\.\./\.\./build/demo#$data#g" -e "s#^  speed: .*#  speed: $speed\n  loop: true#" \
      -e "s#^initial_pose: .*#initial_pose: ground_truth#" -e "s#^  trajectory: .*#  trajectory: $out/estimate.tum#" \
      -e "s#^  report_json: .*#  report_json: $out/report.json#" -e '/^viewer:/,$d' maps/demo/config.yaml >"$out/config.yaml"
  "$bin/ndtloc" run --quiet --config "$out/config.yaml" >"$out/daemon.log" 2>&1 & pids+=($!)
else
  sed -e "s#\.\./\.\./build/demo#$data#g" -e "s#^    speed: .*#    speed: $speed\n    loop: true#" \
      -e "s#trajectory: [^}]*#trajectory: $out/estimate.tum#" maps/demo/nodes.param.yaml >"$out/nodes.param.yaml"
  for node in pointcloud_map_loader voxel_filter ndt_scanmatcher; do
    "$bin/$node" --params-file "$out/nodes.param.yaml" >"$out/$node.log" 2>&1 & pids+=($!)
  done
  sleep 3
  "$bin/lidar_driver" --params-file "$out/nodes.param.yaml" >"$out/lidar_driver.log" 2>&1 & pids+=($!)
fi
sleep 1  # each started process has become its program
names=()
for p in "${pids[@]}"; do names+=("$(cat /proc/"$p"/comm)"); done

# /localized_pose timed from a little after the start to a little before the end.
"$bin/ndtloc" topic hz /localized_pose --type geometry_msgs/msg/PoseWithCovarianceStamped \
  --duration "$((seconds > 20 ? seconds - 10 : seconds))" --json >"$out/hz.json" 2>"$out/hz.log" & hz=$!
tty=0; [[ -t 1 ]] && tty=1
echo "t,process,rss_kb,open_files,threads" >"$out/samples.csv"
every=$((seconds >= 600 ? 5 : 2))
start=$SECONDS
while ((SECONDS - start < seconds)); do
  for i in "${!pids[@]}"; do
    p=${pids[$i]}
    if [[ ! -d /proc/$p ]]; then echo "soak: ${names[$i]} ($p) ended early; see $out" >&2; exit 1; fi
    rss=$(awk '/^VmRSS/ { print $2 }' /proc/"$p"/status) threads=$(awk '/^Threads/ { print $2 }' /proc/"$p"/status)
    files=$(find /proc/"$p"/fd -mindepth 1 -maxdepth 1 2>/dev/null | wc -l)
    echo "$((SECONDS - start)),${names[$i]},$rss,$files,$threads" >>"$out/samples.csv"
  done
  ((tty)) && printf '\rsoak (%s): %d of %d s' "$mode" "$((SECONDS - start))" "$seconds"
  sleep "$every"
done
((tty)) && printf '\n'
wait "$hz" || true
cleanup
pids=()
trap - EXIT

# The verdicts (POSIX awk and sort: Debian's awk is mawk).
median() { sort -n | awk '{ v[NR] = $1 } END { print v[int((NR + 1) / 2)] }'; }
p99() { sort -n | awk '{ v[NR] = $1 } END { print v[int(0.99 * (NR - 1)) + 1] }'; }
column() {  # PROCESS COLUMN FROM_FRACTION TO_FRACTION: the samples of one process within a part of the run
  awk -F, -v n="$1" -v c="$2" -v a="$3" -v b="$4" -v s="$seconds" 'NR > 1 && $2 == n && $1 >= a * s && $1 < b * s { print $c }' "$out/samples.csv"
}
flat=1
for n in $(tail -n +2 "$out/samples.csv" | cut -d, -f2 | sort -u); do
  base=$(column "$n" 3 0.1 0.2 | median) last=$(column "$n" 3 0.9 2 | sort -n | tail -1)
  fd0=$(column "$n" 4 0.1 2 | head -1) fdmax=$(column "$n" 4 0.1 2 | sort -n | tail -1)
  th0=$(column "$n" 5 0.1 2 | head -1) thmax=$(column "$n" 5 0.1 2 | sort -n | tail -1)
  verdict=$(awk -v b="$base" -v l="$last" -v f0="$fd0" -v f="$fdmax" -v t0="$th0" -v t="$thmax" 'BEGIN {
    g = 100 * (l / b - 1); ok = g <= 2 && f <= f0 && t <= t0
    printf "rss %.1f MB -> %.1f MB (%+.2f %%), open files %d (max %d), threads %d (max %d): %s", b / 1024, l / 1024, g, f0, f, t0, t, ok ? "flat" : "GROWS" }')
  printf '%-16s %s\n' "$n" "$verdict" >>"$out/report.txt"
  [[ $verdict == *flat ]] || flat=0
done
max_gap=$(sed -n 's/.*"max_period_s":\([-0-9.e+]*\).*/\1/p' "$out/hz.json")
poses=$(sed -n 's/.*"messages":\([0-9]*\).*/\1/p' "$out/hz.json")
limit=$(awk -v s="$speed" 'BEGIN { printf "%.3f", 0.2 / s }')  # two scan periods of the replay
gap_ok=$(awk -v g="${max_gap:-1e9}" -v n="${poses:-0}" -v l="$limit" 'BEGIN { print (n > 0 && g <= l) ? 1 : 0 }')
printf "/localized_pose: %s poses, longest gap %.3f s (at most %s): %s\n" "${poses:-0}" "${max_gap:-1e9}" "$limit" \
  "$( ((gap_ok)) && echo ok || echo STALL)" >>"$out/report.txt"
# Latency (the TUM's ninth column): the second tenth of the scans against the last, leaving out the
# scan before and the scan after each loop (the recording's odometry ends before its last scan,
# which then waits odometry_wait_ms for it; a live stream has no end).
grep -v '^#' "$out/estimate.tum" | awk '{ t[NR] = $1; l[NR] = $9 } END {
  for (i = 2; i <= NR; ++i) if (t[i] < t[i - 1] - 1) seam[i] = seam[i - 1] = 1
  for (i = 1; i <= NR; ++i) if (!seam[i]) print l[i] }' >"$out/latency.txt"
scans=$(wc -l <"$out/latency.txt")
tenth() { awk -v a="$1" -v b="$2" -v n="$scans" 'NR > a * n && NR <= b * n' "$out/latency.txt"; }
early=$(tenth 0.1 0.2 | p99) late=$(tenth 0.9 1 | p99)
latency=$(awk -v a="${early:-0}" -v b="${late:-1e9}" -v n="$scans" 'BEGIN {
  ok = n >= 20 && (b <= 1.25 * a || b <= a + 2)
  printf "latency p99: %.2f ms in the second tenth of %d scans (loop seams left out), %.2f ms in the last: %s", a, n, b, ok ? "the same" : "SLOWER" }')
echo "$latency" >>"$out/report.txt"
[[ $latency == *"the same" ]] && latency_ok=1 || latency_ok=0
jumps=$(cat "$out"/*.log | grep -c "the clock went back" || true)
echo "the capture looped: the clock went back $jumps times, the session started again each time" >>"$out/report.txt"
cat "$out/report.txt"
((flat && gap_ok && latency_ok)) && echo "soak ($mode, $minutes min): OK" || { echo "soak ($mode, $minutes min): FAILED" >&2; exit 1; }
