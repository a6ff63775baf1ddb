#!/usr/bin/env bash
# The verdicts of a soak run (scripts/soak.sh runs it at the end; run it again on a run's folder):
#   scripts/soak-report.sh OUT SECONDS SPEED MODE [latency|no-latency]
# OUT holds samples.csv, hz.json, estimate.tum and the processes' logs. Writes OUT/report.txt,
# prints it, and exits 1 when memory, open files or threads grew, a pose came late, a localization
# monitor raised an alarm on the clean drive, or (unless
# no-latency: then the latencies are reported, not judged) the latency of the last tenth is not
# that of the second.
set -euo pipefail
out=$1 seconds=$2 speed=$3 mode=$4 judge=${5:-latency}
minutes=$(awk -v s="$seconds" 'BEGIN { printf "%g", s / 60 }')
: >"$out/report.txt"
# The verdicts (POSIX awk and sort: Debian's awk is mawk).
median() { sort -n | awk '{ v[NR] = $1 } END { print v[int((NR + 1) / 2)] }'; }
p99() { sort -n | awk '{ v[NR] = $1 } END { print v[int(0.99 * (NR - 1)) + 1] }'; }
column() {  # PROCESS COLUMN FROM_FRACTION TO_FRACTION: the samples of one process within a part of the run
  awk -F, -v n="$1" -v c="$2" -v a="$3" -v b="$4" -v s="$seconds" 'NR > 1 && $2 == n && $1 >= a * s && $1 < b * s { print $c }' "$out/samples.csv"
}
flat=1
for n in $(tail -n +2 "$out/samples.csv" | cut -d, -f2 | sort -u); do
  # Peak against peak: a process handling large messages swings by several per cent between samples
  # (voxel_filter: 82-89 MB all through a 30-minute run), which is not growth.
  base=$(column "$n" 3 0.1 0.2 | sort -n | tail -1) last=$(column "$n" 3 0.9 2 | sort -n | tail -1)
  fd0=$(column "$n" 4 0.1 2 | head -1) fdmax=$(column "$n" 4 0.1 2 | sort -n | tail -1)
  th0=$(column "$n" 5 0.1 2 | head -1) thmax=$(column "$n" 5 0.1 2 | sort -n | tail -1)
  verdict=$(awk -v b="$base" -v l="$last" -v f0="$fd0" -v f="$fdmax" -v t0="$th0" -v t="$thmax" 'BEGIN {
    g = 100 * (l / b - 1); ok = g <= 2 && f <= f0 && t <= t0
    printf "rss %.1f MB -> %.1f MB (%+.2f %%), open files %d (max %d), threads %d (max %d): %s", b / 1024, l / 1024, g, f0, f, t0, t, ok ? "flat" : "GROWS" }')
  printf '%-16s %s\n' "$n" "$verdict" >>"$out/report.txt"
  [[ $verdict == *flat ]] || flat=0
done
# The gaps between poses as `topic hz` timed them, leaving out the period across each loop seam
# (where the poses' stamps go back: the recording starts again, the first scan of a loop waits for
# its first odometry); that one is reported beside.
max_gap=$(sed -n 's/.*"max_period_in_order_s":\([-0-9.e+]*\).*/\1/p' "$out/hz.json")
max_any=$(sed -n 's/.*"max_period_s":\([-0-9.e+]*\).*/\1/p' "$out/hz.json")
seams=$(sed -n 's/.*"stamps_went_back":\([0-9]*\).*/\1/p' "$out/hz.json")
[[ -n "$max_gap" ]] || max_gap=$max_any  # an older hz.json
poses=$(sed -n 's/.*"messages":\([0-9]*\).*/\1/p' "$out/hz.json")
limit=$(awk -v s="$speed" 'BEGIN { printf "%.3f", 0.2 / s }')  # two scan periods of the replay
gap_ok=$(awk -v g="${max_gap:-1e9}" -v n="${poses:-0}" -v l="$limit" 'BEGIN { print (n > 0 && g <= l) ? 1 : 0 }')
printf "/localized_pose: %s poses, longest gap %.3f s (at most %s): %s; with the %s loop seams' %.3f s\n" \
  "${poses:-0}" "${max_gap:-1e9}" "$limit" "$( ((gap_ok)) && echo ok || echo STALL)" "${seams:-0}" "${max_any:-0}" >>"$out/report.txt"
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
[[ $latency == *"the same" ]] && latency_ok=1 || latency_ok=0
if [[ $judge == no-latency ]]; then latency="${latency%: *}: not judged (--latency-unjudged)" latency_ok=1; fi
echo "$latency" >>"$out/report.txt"
# The localization monitors (README, "Diagnostics and monitors"): a clean drive raises no alarm.
# The daemon's report line; the nodes' pipeline runs no monitor of its own here.
monitors_ok=1
if line=$(grep -h "^diagnostics: " "$out"/*.log | tail -1); then
  alarms=$(sed -n 's/.*error ellipse \([0-9]*\) WARN, \([0-9]*\) ERROR.*pose instability \([0-9]*\) WARN, \([0-9]*\) ERROR.*/\1 \2 \3 \4/p' <<<"$line")
  read -r ew ee iw ie <<<"${alarms:-1 1 1 1}"
  ((ew + ee + iw + ie == 0)) || monitors_ok=0
  echo "monitors: ${line#diagnostics: }: $( ((monitors_ok)) && echo "no false alarm" || echo "FALSE ALARMS")" >>"$out/report.txt"
fi
jumps=$(cat "$out"/*.log | grep -c "the clock went back" || true)
echo "the capture looped: the clock went back $jumps times, the session started again each time" >>"$out/report.txt"
cat "$out/report.txt"
((flat && gap_ok && latency_ok && monitors_ok)) && echo "soak ($mode, $minutes min): OK" || { echo "soak ($mode, $minutes min): FAILED" >&2; exit 1; }
