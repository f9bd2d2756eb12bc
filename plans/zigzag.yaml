# A zig-zag across the demo floor: row by row from y = 0 to y = 3000, alternating sides.
name: zigzag
tags: ../tag_tables/demo.yaml
waypoints:
  - {x: 0, y: 0, z: 1000, hold_s: 1}
  - {x: 3000, y: 0}
  - {x: 3000, y: 1000}
  - {x: 0, y: 1000}
  - {x: 0, y: 2000}
  - {x: 3000, y: 2000}
  - {x: 3000, y: 3000}
  - {x: 0, y: 3000, hold_s: 1}
