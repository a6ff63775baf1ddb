# The demo route (maps/demo/route.yaml) driven three times round without stopping: the memory test's
# long drive (DaemonEndToEnd.PeakMemoryDoesNotGrowWithDriveLength). Its last waypoint is 3 m from
# its first, so each lap closes with a short turn.
speed: 8
acceleration: 1.5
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
  - [-90, -88]
  - [-90, 88]
  - [-30, 88]
  - [-30, -28]
  - [88, -28]
  - [88, -140]
  - [40, -140]
  - [40, -90]
  - [-88, -90]
  - [-90, -88]
  - [-90, 88]
  - [-30, 88]
  - [-30, -28]
  - [88, -28]
  - [88, -140]
  - [40, -140]
  - [40, -90]
  - [-88, -90]
