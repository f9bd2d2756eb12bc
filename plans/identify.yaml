# An identification flight over the demo floor's middle tags (2 m x 2 m): short legs there and
# back, altitude steps, in a small area. The station's own steps and turns ('ardrone-gcs fly
# --excite') excite every channel 'ardrone-gcs identify' fits; this plan is where they are flown
# (the tags under it give the fixes that measure the odometry scale).
name: identify
tags: ../tag_tables/demo.yaml
waypoints:
  - {x: 2000, y: 2000, z: 1000, hold_s: 2}
  - {x: 3000, y: 2000}
  - {x: 2000, y: 2000, z: 1500}
  - {x: 2000, y: 3000}
  - {x: 2000, y: 2000, z: 1000, hold_s: 2}
