# The demo world: a town of about 300 m x 300 m for `ndtloc sim map` and `ndtloc sim drive`.
# Units: metres and degrees. Every item stands on the ground (its base at the ground height under
# its centre, plus `lift`); `repeat: {count: N, step: [dx, dy]}` makes a row of N copies.
#
# Layout: a grid of streets every 60 m (x and y = -90, -30, 30, 90) with 4 m pavements, kerbs, poles
# and street trees; blocks of buildings of varied footprints and heights between them; parked cars;
# a few moving cars that are not in the map; and in the south-east a long featureless stretch - an
# open field crossed by a road with nothing but the ground and two low kerbs, where localization
# has only the ground to go on.
name: demo town
seed: 20261212
# Where the town lies on the earth (WGS84): the map frame is east-north-up at this point. Simulated
# drives write GNSS fixes from it, and `sim map` writes it beside the map (MAP.datum.yaml).
datum: {latitude: 48.137154, longitude: 11.576124, altitude: 519.0}
ground: {slope: [0.012, -0.006], amplitude: 0.35, wavelength: 90, extent: [-150, -150, 150, 150]}

boxes:
  # --- North-west block (x -90..-30, y 30..90): offices ---------------------------------------------
  - {kind: building, center: [-76, 76], size: [18, 16, 21], yaw_deg: 0}
  - {kind: building, center: [-48, 78], size: [20, 12, 12], yaw_deg: 3}
  - {kind: building, center: [-74, 45], size: [16, 18, 9], yaw_deg: -2}
  - {kind: building, center: [-46, 46], size: [14, 14, 30], yaw_deg: 0}
  - {kind: wall, center: [-60, 61], size: [40, 0.3, 2.2], yaw_deg: 0}
  # --- North block (x -30..30, y 30..90): houses in rows ---------------------------------------------
  - {kind: building, center: [-20, 80], size: [9, 10, 7], yaw_deg: 0, repeat: {count: 4, step: [13, 0]}}
  - {kind: building, center: [-20, 62], size: [9, 10, 8], yaw_deg: 0, repeat: {count: 4, step: [13, 0]}}
  - {kind: building, center: [-18, 42], size: [11, 8, 6], yaw_deg: 8, repeat: {count: 3, step: [17, 0]}}
  # --- North-east block (x 30..90, y 30..90): a hall and a car park ---------------------------------
  - {kind: building, center: [60, 72], size: [44, 24, 11], yaw_deg: 0}
  - {kind: car, center: [42, 44], size: [4.4, 1.8, 1.5], yaw_deg: 90, repeat: {count: 8, step: [3.2, 0]}}
  - {kind: car, center: [44, 52], size: [4.4, 1.8, 1.4], yaw_deg: 90, repeat: {count: 6, step: [3.2, 0]}}
  - {kind: wall, center: [60, 34], size: [48, 0.25, 1.2], yaw_deg: 0}
  # --- West block (x -90..-30, y -30..30): apartments ------------------------------------------------
  - {kind: building, center: [-75, 15], size: [20, 14, 18], yaw_deg: 0}
  - {kind: building, center: [-45, 15], size: [16, 14, 24], yaw_deg: 0}
  - {kind: building, center: [-75, -15], size: [22, 12, 15], yaw_deg: 0}
  - {kind: building, center: [-47, -17], size: [12, 18, 12], yaw_deg: -5}
  # --- Centre block (x -30..30, y -30..30): a square with a tower and kiosks -------------------------
  - {kind: building, center: [0, 12], size: [16, 16, 42], yaw_deg: 15}
  - {kind: building, center: [-16, -16], size: [5, 4, 3], yaw_deg: 0, repeat: {count: 3, step: [16, 0]}}
  - {kind: wall, center: [0, -26], size: [30, 0.4, 1.0], yaw_deg: 0}
  # --- East block (x 30..90, y -30..30): warehouses with a loading wall --------------------------
  - {kind: building, center: [55, 14], size: [40, 20, 9], yaw_deg: 0}
  - {kind: building, center: [72, -15], size: [26, 16, 7], yaw_deg: 0}
  - {kind: wall, center: [44, -20], size: [0.3, 18, 3], yaw_deg: 0}
  # --- South-west block (x -90..-30, y -90..-30): school and yard ------------------------------------
  - {kind: building, center: [-70, -50], size: [30, 12, 10], yaw_deg: 0}
  - {kind: building, center: [-42, -70], size: [12, 30, 8], yaw_deg: 0}
  - {kind: wall, center: [-65, -85], size: [40, 0.3, 2], yaw_deg: 0}
  # --- South block (x -30..30, y -90..-30): mixed ------------------------------------------------
  - {kind: building, center: [-15, -45], size: [14, 10, 14], yaw_deg: 0}
  - {kind: building, center: [12, -48], size: [18, 12, 6], yaw_deg: -10}
  - {kind: building, center: [-10, -75], size: [20, 14, 9], yaw_deg: 5}
  - {kind: building, center: [15, -76], size: [10, 10, 19], yaw_deg: 0}
  # --- Kerbs along the streets (0.15 m high, 4 m from the centre lines) -------------------------------
  - {kind: kerb, center: [0, -86], size: [300, 0.3, 0.15], yaw_deg: 0, repeat: {count: 4, step: [0, 60]}}
  - {kind: kerb, center: [0, -94], size: [300, 0.3, 0.15], yaw_deg: 0, repeat: {count: 4, step: [0, 60]}}
  - {kind: kerb, center: [-86, 0], size: [0.3, 300, 0.15], yaw_deg: 0, repeat: {count: 3, step: [60, 0]}}
  - {kind: kerb, center: [-94, 0], size: [0.3, 300, 0.15], yaw_deg: 0, repeat: {count: 3, step: [60, 0]}}
  # --- Parked cars along the streets --------------------------------------------------------------
  - {kind: car, center: [-70, -32.5], size: [4.5, 1.8, 1.5], yaw_deg: 0, repeat: {count: 6, step: [8, 0]}}
  - {kind: car, center: [-70, 27.5], size: [4.3, 1.8, 1.6], yaw_deg: 0, repeat: {count: 5, step: [11, 0]}}
  - {kind: car, center: [-27.5, 50], size: [1.8, 4.5, 1.5], yaw_deg: 0, repeat: {count: 4, step: [0, 9]}}
  # --- Signs (panels on poles; the poles are in cylinders) -----------------------------------------
  - {kind: sign, center: [-84, -84], size: [0.1, 0.8, 0.8], lift: 2.2, yaw_deg: 0, repeat: {count: 4, step: [60, 0]}}
  - {kind: sign, center: [-84, 36], size: [0.1, 0.8, 0.8], lift: 2.2, yaw_deg: 0, repeat: {count: 3, step: [60, 0]}}
  # --- Moving cars (not in the map; drives see them) -------------------------------------------------
  # (velocity in m/s; each drives to and fro over `travel` metres of its street)
  - {kind: car, center: [-40, -88], size: [4.5, 1.8, 1.5], yaw_deg: 0, moving: true, velocity: [8, 0], travel: 80}
  - {kind: car, center: [32, -28], size: [1.8, 4.5, 1.5], yaw_deg: 0, moving: true, velocity: [0, 6], travel: 50}
  - {kind: car, center: [-88, 60], size: [1.8, 4.5, 1.5], yaw_deg: 0, moving: true, velocity: [0, -7], travel: 100}
  # The south-east (x 30..150, y -150..-30) is the open field: no boxes at all.

cylinders:
  # Street lights every 20 m along the streets, and trunks of the street trees.
  - {kind: pole, center: [-140, -85], radius: 0.12, height: 7, repeat: {count: 9, step: [20, 0]}}
  - {kind: pole, center: [-140, -25], radius: 0.12, height: 7, repeat: {count: 15, step: [20, 0]}}
  - {kind: pole, center: [-140, 35], radius: 0.12, height: 7, repeat: {count: 15, step: [20, 0]}}
  - {kind: pole, center: [-85, -140], radius: 0.12, height: 7, repeat: {count: 15, step: [0, 20]}}
  - {kind: pole, center: [-25, -20], radius: 0.12, height: 7, repeat: {count: 9, step: [0, 20]}}
  - {kind: pole, center: [35, -20], radius: 0.12, height: 7, repeat: {count: 9, step: [0, 20]}}
  - {kind: pole, center: [-84, -84], radius: 0.06, height: 3, repeat: {count: 4, step: [60, 0]}}
  - {kind: pole, center: [-84, 36], radius: 0.06, height: 3, repeat: {count: 3, step: [60, 0]}}
  - {kind: trunk, center: [-130, 95], radius: 0.25, height: 3, repeat: {count: 14, step: [20, 0]}}
  - {kind: trunk, center: [-95, -130], radius: 0.25, height: 3, repeat: {count: 5, step: [0, 20]}}

crowns:
  - {center: [-130, 95], radius: 2.8, base: 2.5, top: 8.5, density: 1.2, repeat: {count: 14, step: [20, 0]}}
  - {center: [-95, -130], radius: 2.5, base: 2.5, top: 7.5, density: 1.5, repeat: {count: 5, step: [0, 20]}}
  - {center: [8, -8], radius: 3.5, base: 2.5, top: 10, density: 1.0}
  - {center: [-8, -8], radius: 3.0, base: 2.5, top: 9, density: 1.2}
