# A single hop: from tag 5 to tag 6, one metre to the right, and hold there.
name: hop
tags: ../tag_tables/demo.yaml
waypoints:
  - {x: 1000, y: 1000, z: 1000, hold_s: 1}
  - {x: 2000, y: 1000, hold_s: 3}
