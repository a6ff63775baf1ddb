# Settings for localizing a sequence of keyframes (a SLAM run's saved scans, ~1 m apart at irregular
# times) rather than every scan of a sensor: the constant-velocity prediction is rougher between
# keyframes, so a match may move further off it, and a deskewed, sparse scan scores a lower NVTL.
#   ndtloc localize --config packaging/config/keyframes.yaml --map MAP.pcd --scans DIR ...
map:
  resolution: 1.0
filter:
  leaf: 1.0
  deskew: false        # keyframes are saved deskewed, without per-point times
localizer:
  min_nvtl: 0.9        # right poses score 1.0-1.4 here (less at the map's end), wrong ones ~0.5
  max_jump: 3.0
  max_jump_deg: 10
