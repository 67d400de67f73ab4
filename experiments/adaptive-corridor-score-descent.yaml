# Attackers that know the detector (issue 39; docs/results.md): Corridor
# in the loop, the real detectors against the statistics-preserving attack
# as a white box: a wrong fix at least 10 frames from the robot's pose +
# odometry, pushed from the nearest wrong place, then gradient descent on the
# deployed detector's own score through the attacker's replica of it
# (score_descent: 10 steps on 32 coordinates each; no probe of the robot).
name: adaptive-corridor-score-descent
base: [common/adaptive-corridor.yaml]
output: results/adaptive-corridor-score-descent
attacks:
  list:
    - {plugin: score_descent, name: descent-white-box, threat_model: white_box}
