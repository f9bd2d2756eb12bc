# Only the origin tag: what a pilot measures before a survey.
name: origin
tags:
  0: {x: 0, y: 0}
