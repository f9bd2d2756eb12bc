# A 2 m square over the demo floor: corners on tags 5, 7, 15, 13 (1000..3000 mm), back to the start.
name: square
tags: ../tag_tables/demo.yaml
waypoints:
  - {x: 1000, y: 1000, z: 1000, hold_s: 2}
  - {x: 3000, y: 1000}
  - {x: 3000, y: 3000}
  - {x: 1000, y: 3000}
  - {x: 1000, y: 1000, hold_s: 2}
