# A robot's drive through maps/indoor/world.yaml: along the west room, through the door at (8, 5.5)
# into the south-east room, through the door at (13.5, 7) into the north-east room. About 22 m.
speed: 1.0            # m/s
acceleration: 0.5     # m/s^2
lateral_acceleration: 0.5
corner_radius: 0.8    # m
waypoints:
  - [1.5, 1.5]
  - [6.5, 1.5]
  - [6.5, 5.5]
  - [13.5, 5.5]
  - [13.5, 9.0]
  - [16.0, 9.0]
