# East along the street at y = -90 of maps/demo/world.yaml at a steady 8 m/s from the start (the
# trucks of trucks.yaml keep their places around the car).
speed: 8
acceleration: 40
lateral_acceleration: 2.0
waypoints:
  - [-88, -90]
  - [88, -90]
