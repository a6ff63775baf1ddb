#!/usr/bin/env bash
# Fuzzes every parser of untrusted bytes with libFuzzer (clang, ASan + UBSan): PCD, pcap/pcapng,
# Velodyne packets (each model), Ouster packets and metadata JSON, recorded message blobs (ROS 1 and
# CDR), recordings (ROS 1 bag, rosbag2 .db3, MCAP), every DDS message type's CDR and PointCloud2
# conversion, and the text files users write (the daemon's YAML, ROS 2 parameter files, URDF,
# Velodyne calibration, trajectories, CSVs).
#   scripts/fuzz.sh [SECONDS] [HARNESS...]   each harness for SECONDS (default 60)
#   FUZZ_MAX_LEN=BYTES: the longest input tried (default 262144; fuzz_config, whose seeds are whole
#   configurations, runs ~150 executions a second at that and ~950 at 4096)
# Builds build-fuzz/ (only the harnesses and what they link), writes the seeds (build-fuzz/bin/
# fuzz_seeds, the repository's maps and configurations, ../shared/data when it is there) and keeps
# each harness's corpus in build-fuzz/corpus/<harness>/ between runs. A crash, a sanitizer report,
# an exception other than a refusal, a leak, more than 2 GB of memory or a single allocation over
# 1 GB is a finding: saved in build-fuzz/findings/<harness>/, and the script exits 1.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
shift || true

scripts/install-deps.sh --fuzz
CC=clang CXX=clang++ cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DNDTLOC_FUZZ=ON \
  -DNDTLOC_BUILD_TESTS=OFF -DNDTLOC_BUILD_BENCH=OFF >/dev/null
cmake --build build-fuzz -j "$(nproc)" --target fuzzers

corpus=build-fuzz/corpus
build-fuzz/bin/fuzz_seeds "$corpus"
# With a selector byte in front: the harness's choice of parser.
with_selector() {  # HARNESS SELECTOR FILE
  mkdir -p "$corpus/$1"
  { printf "\\x$(printf %02x "$2")"; cat "$3"; } >"$corpus/$1/$(basename "$3").$2"
}
cp maps/demo/scan.pcd maps/demo/block.pcd "$corpus/fuzz_pcd/"
shared=../shared/data
if [[ -d "$shared" ]]; then  # real files, where they are small enough to mutate
  find "$shared/pcd" -name '*.pcd' -size -200k -exec cp {} "$corpus/fuzz_pcd/" \; || true
  find "$shared" \( -name '*.pcap' -o -name '*.pcapng' \) -size -300k -exec cp {} "$corpus/fuzz_pcap/" \; || true
  find "$shared/bags" -type f \( -name '*.bag' -o -name '*.db3' -o -name '*.mcap' \) -size -300k -exec cp {} "$corpus/fuzz_bag/" \; || true
  while IFS= read -r f; do with_selector fuzz_ouster 240 "$f"; done < <(find "$shared/ouster" -name '*.json' ! -name '*digest*')
  while IFS= read -r f; do with_selector fuzz_config 4 "$f"; done < <(find "$shared/velodyne" -name '*.yaml' -size -100k)
  while IFS= read -r f; do with_selector fuzz_config 5 "$f"; done < <(find "$shared/velodyne" -name '*.xml' -size -100k)
fi

harnesses=("$@")
if [[ ${#harnesses[@]} -eq 0 ]]; then
  harnesses=(fuzz_pcd fuzz_pcap fuzz_velodyne fuzz_ouster fuzz_ros_messages fuzz_bag fuzz_config fuzz_cdr)
fi
failed=0
printf '%-18s %12s %10s %8s  %s\n' harness executions exec/s corpus result
for h in "${harnesses[@]}"; do
  mkdir -p "$corpus/$h" "build-fuzz/findings/$h"
  log="build-fuzz/findings/$h.log"
  set +e
  # A shallow allocation context and a smaller quarantine: fuzz_config (YAML, allocation-bound under
  # ASan) runs ~2.5x faster at a fifth of the memory; a finding is found again with full reports.
  ASAN_OPTIONS=detect_leaks=1:new_delete_type_mismatch=0:malloc_context_size=4:quarantine_size_mb=32:allocator_release_to_os_interval_ms=10000 \
    "build-fuzz/bin/$h" "$corpus/$h" -max_total_time="$seconds" -rss_limit_mb=2048 -malloc_limit_mb=1024 \
    -max_len="${FUZZ_MAX_LEN:-262144}" -timeout=10 -print_final_stats=1 -artifact_prefix="build-fuzz/findings/$h/" >"$log" 2>&1
  rc=$?
  set -e
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
  size=$(find "$corpus/$h" -type f | wc -l)
  if [[ $rc -eq 0 ]]; then result=ok; else result="FINDING (rc $rc): $log"; failed=1; fi
  printf '%-18s %12s %10s %8s  %s\n' "$h" "${runs:-?}" "${rate:-?}" "$size" "$result"
done
exit $failed
