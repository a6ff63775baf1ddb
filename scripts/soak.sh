#!/usr/bin/env bash
# A soak: the daemon on the demo drive looped for MINUTES (the capture plays again from its start
# each time it ends: its clock goes back and the session starts again), or with --nodes the node
# pipeline (pointcloud_map_loader, voxel_filter, ndt_scanmatcher; lidar_driver looping). Every 5 s
# (2 s in a run under 10 minutes) it samples each process's resident memory, open files and threads; `ndtloc topic hz` times the
# arrivals of /localized_pose; every scan's latency comes from the estimate's TUM.
# It passes (exit 0) when, after the first tenth of the run (the warm-up):
#   - resident memory grows by at most 2 % (the last tenth's largest sample against the second
#     tenth's largest), open files and threads not at all;
#   - no gap between two poses is longer than two scan periods (0.2 s at --speed 1), the period
#     across each loop seam (where the poses' stamps go back) left out and reported beside;
#   - the latency p99 of the last tenth of the scans is within 25 % (or 2 ms) of the second tenth's
#     (with --latency-unjudged it is reported only: a one-minute run on a shared VM has ~60 scans a
#     tenth, and the VM's speed drifts within a run more than that allows; CI's run uses it).
# Figures and verdicts in OUT/report.txt; the samples in OUT/samples.csv.
#   scripts/soak.sh [MINUTES] [--nodes] [--speed X] [--data DIR] [--bin DIR] [--out DIR] [--latency-unjudged]
# MINUTES 30; --speed 1 (times real time); --data build/demo (map.pcd and drive/ as
# scripts/demo-data.sh makes them); --bin: built binaries (else it installs, builds and simulates as
# demo.sh does); --out build/soak/daemon or build/soak/nodes. DDS on ROS_DOMAIN_ID, loopback only.
set -euo pipefail
cd "$(dirname "$0")/.."
minutes=30 mode=daemon speed=1 data=build/demo bin= out= judge=latency
while [[ $# -gt 0 ]]; do
  case "$1" in
    --nodes) mode=nodes ;;
    --speed) speed=$2; shift ;;
    --data) data=$2; shift ;;
    --bin) bin=$2; shift ;;
    --out) out=$2; shift ;;
    --latency-unjudged) judge=no-latency ;;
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
  # As a live sensor's graph runs: best effort (the demo replays reliably, losing nothing, and a
  # reliable history holds a backlog of clouds when the machine falls behind).
  sed -e "s#\.\./\.\./build/demo#$data#g" -e "s#^    speed: .*#    speed: $speed\n    loop: true#" \
      -e "s#trajectory: [^}]*#trajectory: $out/estimate.tum#" -e "s#reliable: true#reliable: false#" \
      maps/demo/nodes.param.yaml >"$out/nodes.param.yaml"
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

scripts/soak-report.sh "$out" "$seconds" "$speed" "$mode" "$judge"
