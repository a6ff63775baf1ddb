# A flat of three rooms for planar LiDARs (the 2-D NDT's demo): 20 m x 12 m inside 0.2 m outer walls,
# 2.5 m high, a wall at x = 8 with a door at y 5..6 and one at y = 7 (east of it) with a door at
# x 13..14, furniture and two pillars. Flat floor: a scanner 0.3 m above it sees every wall and
# piece of furniture here.
name: indoor
seed: 3
ground: {slope: [0, 0], amplitude: 0, wavelength: 100, extent: [-5, -5, 25, 17]}
boxes:
  - {kind: wall, center: [10, -0.1], size: [20.4, 0.2, 2.5], yaw_deg: 0}
  - {kind: wall, center: [10, 12.1], size: [20.4, 0.2, 2.5], yaw_deg: 0}
  - {kind: wall, center: [-0.1, 6], size: [0.2, 12, 2.5], yaw_deg: 0}
  - {kind: wall, center: [20.1, 6], size: [0.2, 12, 2.5], yaw_deg: 0}
  - {kind: wall, center: [8, 2.5], size: [0.15, 5, 2.5], yaw_deg: 0}
  - {kind: wall, center: [8, 9], size: [0.15, 6, 2.5], yaw_deg: 0}
  - {kind: wall, center: [10.5, 7], size: [5, 0.15, 2.5], yaw_deg: 0}
  - {kind: wall, center: [17, 7], size: [6, 0.15, 2.5], yaw_deg: 0}
  - {kind: table, center: [3, 3], size: [1.6, 0.9, 0.75], yaw_deg: 0}
  - {kind: cabinet, center: [0.4, 10.5], size: [0.6, 2.0, 2.0], yaw_deg: 0}
  - {kind: sofa, center: [5, 11.4], size: [2.2, 0.9, 0.8], yaw_deg: 0}
  - {kind: desk, center: [12, 2], size: [1.4, 0.7, 0.75], yaw_deg: 15}
  - {kind: shelf, center: [19.7, 3], size: [0.4, 2.5, 2.0], yaw_deg: 0}
  - {kind: crate, center: [17, 10], size: [1, 1, 1], yaw_deg: 30}
  - {kind: bed, center: [11, 10.5], size: [2, 1.6, 0.5], yaw_deg: 0}
cylinders:
  - {kind: pillar, center: [14, 4], radius: 0.2, height: 2.5}
  - {kind: pillar, center: [4, 7], radius: 0.15, height: 2.5}
