# The demo drive through maps/demo/world.yaml: along the streets (centre lines at -90, -30, 30 and 90)
# around the town, then out across the open field in the south-east and back. About 1.1 km.
speed: 8            # m/s, cruising
acceleration: 1.5   # m/s^2
lateral_acceleration: 2.0
waypoints:
  - [-90, -88]
  - [-90, 88]
  - [-30, 88]
  - [-30, -28]
  - [88, -28]
  - [88, -140]
  - [40, -140]
  - [40, -90]
  - [-88, -90]
