# Through the corridor of corridor.world.yaml: from the square before it to the one after it.
speed: 8
acceleration: 1.5
lateral_acceleration: 2.0
waypoints:
  - [-20, 0]
  - [230, 0]
