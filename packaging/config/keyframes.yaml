# Settings for localizing a sequence of keyframes (a SLAM run's saved scans, metres apart at irregular
# times) rather than every scan of a sensor. `ndtloc localize` needs none of it: scans without
# per-point times are not deskewed, and the localizer's decisions and its prediction's uncertainty
# hold at any spacing of the keyframes. This file only writes those defaults out.
#   ndtloc localize --config packaging/config/keyframes.yaml --map MAP.pcd --scans DIR ...
map:
  resolution: 1.0
filter:
  leaf: 1.0
  deskew: false        # keyframes are saved deskewed, without per-point times
