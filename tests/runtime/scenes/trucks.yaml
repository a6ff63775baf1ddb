# Boxes added to maps/demo/world.yaml for the occlusion scene: four trucks (12 m x 2.6 m, 4 m high;
# moving, so not in the map) driving east at the car's 8 m/s along y = -90, one on each side of it,
# one ahead and one behind. From the sensor they cover about 60 % of the horizon (124 deg on the
# left, 45 on the right, 25 ahead and 25 behind), the whole vertical field where they are; after
# 1 m downsampling a scan keeps ~1,400 points, against ~3,700 on the same drive without them.
  - {kind: truck, center: [-88, -86.8], size: [12, 2.6, 4], yaw_deg: 0, moving: true, velocity: [8, 0]}
  - {kind: truck, center: [-80, -93.2], size: [12, 2.6, 4], yaw_deg: 0, moving: true, velocity: [8, 0]}
  - {kind: truck, center: [-76.2, -90], size: [12, 2.6, 4], yaw_deg: 0, moving: true, velocity: [8, 0]}
  - {kind: truck, center: [-99.8, -90], size: [12, 2.6, 4], yaw_deg: 0, moving: true, velocity: [8, 0]}
