"""Real-time position: camera model, tag fixes, odometry, the estimator, the seed's method, current data.

Modules: ``camera`` (pinhole model, exact floor projection), ``tagfix`` (pose from the circles
of the tags in one picture), ``odometry`` (navdata samples, raw dead reckoning), ``estimator``
(``PositionEstimator``: EKF over x, y, heading offset and odometry scale, late pictures,
outlier gate), ``seed`` (``SeedPositionCalculator``, the thesis's method, for comparison),
``current`` (``CurrentData``, the frozen snapshot the layers above read).
"""
