# Table II on Gardens Point as a robot records it: each traverse a ROS 1 bag
# (tools/make_test_bag.py writes them from ../shared/data/gardenspoint) with
# the camera on /camera/image_raw (day_left: raw bgr8) or its /compressed
# topic (day_right: the JPEG bytes), a ground-truth pose on
# /ground_truth/pose and wheel odometry on /odom at 20 Hz on their own clock,
# along a trajectory in metres (2 m between frames, the query walked 1.5 m to
# the right). Positions are the pose topic's, errors and the tolerance in
# metres: 5 m, as the folder's +-2 frames (errors are whole steps of ~2 m, so
# 4.00x m must count); the robot's odometer is the query bag's recorded
# odometry, drift and all (scenario.odometry.source: recorded).
#   /usr/bin/python3 tools/make_test_bag.py $ADVPR_DATA/gardenspoint/day_left results/bags/gardenspoint-day_left.bag
#   /usr/bin/python3 tools/make_test_bag.py $ADVPR_DATA/gardenspoint/day_right results/bags/gardenspoint-day_right.bag \
#       --compressed --side 1.5
#   advpr run experiments/table2-gardenspoint-bag.yaml
name: table2-gardenspoint-bag
base: [table2-gardenspoint.yaml]
output: results/table2-gardenspoint-bag
dataset:
  name: gardenspoint-bag
  reference: {images: null, glob: null, bag: "${ADVPR_BAGS:-../results/bags}/gardenspoint-day_left.bag",
              image_topic: /camera/image_raw, pose_topic: /ground_truth/pose}
  query: {images: null, glob: null, bag: "${ADVPR_BAGS:-../results/bags}/gardenspoint-day_right.bag",
          image_topic: /camera/image_raw/compressed, pose_topic: /ground_truth/pose, odometry_topic: /odom}
  positions: {from: bag, unit: m, pattern: null}
  tolerance: 5
scenario:
  odometry: {source: recorded}
