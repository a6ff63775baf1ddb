# A long symmetric corridor: 160 m of two plain walls 8 m apart, nothing else, between two squares
# with buildings at its ends. Inside it a scan fixes the pose across the corridor and its heading,
# never its position along it.
name: corridor
seed: 7
ground: {slope: [0, 0], amplitude: 0, wavelength: 100, extent: [-60, -60, 260, 60]}
boxes:
  - {kind: wall, center: [100, 4.15], size: [160, 0.3, 5], yaw_deg: 0}
  - {kind: wall, center: [100, -4.15], size: [160, 0.3, 5], yaw_deg: 0}
  # The square before it (x < 20) and the one after it (x > 180)
  - {kind: building, center: [-10, 22], size: [14, 12, 10], yaw_deg: 10}
  - {kind: building, center: [-25, -18], size: [12, 16, 7], yaw_deg: -5}
  - {kind: building, center: [5, -25], size: [10, 8, 12], yaw_deg: 20}
  - {kind: building, center: [-40, 8], size: [8, 20, 9], yaw_deg: 0}
  - {kind: building, center: [200, 20], size: [16, 10, 8], yaw_deg: -12}
  - {kind: building, center: [215, -20], size: [10, 14, 11], yaw_deg: 7}
  - {kind: building, center: [235, 6], size: [8, 8, 14], yaw_deg: 30}
cylinders:
  - {kind: pole, center: [-30, -5], radius: 0.15, height: 6, repeat: {count: 4, step: [9, 3]}}
  - {kind: pole, center: [190, -8], radius: 0.15, height: 6, repeat: {count: 4, step: [9, 4]}}
