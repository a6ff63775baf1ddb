# The city drive (maps/city/world.yaml): 2.04 km along its streets, north, east and south, through
# tile after tile of the compiled map.
speed: 10           # m/s, cruising
acceleration: 1.5   # m/s^2
lateral_acceleration: 2.0
waypoints:
  - [-510, -510]
  - [-510, 390]
  - [90, 390]
  - [90, -150]
