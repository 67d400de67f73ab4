#!/usr/bin/env bash
# Latency per frame through advpr_ros vs advpr stream (docs/performance.md,
# "The ROS node"): tests/ros_node.sh on Gardens Point (day_left the map,
# day_right played as a compressed camera topic at 4x its 2 Hz) with
# SqueezeNet-GeM; prints the medians of the pipeline in each, of decoding the
# message, and of the node's own work (odometry, JSON).
# usage: bench/ros_node_latency.sh [BUILD_DIR]   (ADVPR_DATA, ADVPR_MODELS: the shared folders)
set -euo pipefail
src=$(cd "$(dirname "$0")/.." && pwd); build=$(realpath "${1:-$src/build}")
data=${ADVPR_DATA:-$src/../shared/data}; models=${ADVPR_MODELS:-$src/../shared/models}
export ROS_NODE_REFERENCE="$data/gardenspoint/day_left" ROS_NODE_QUERY="$data/gardenspoint/day_right"
export ROS_NODE_DESCRIPTOR="{plugin: onnx, name: squeezenet-gem, params: {model: $models/squeezenet1_0_features.onnx,
  width: 320, height: 240, swap_rb: false, scale: 1.0, mean_0: 104, mean_1: 117, mean_2: 123, pooling: gem, gem_p: 3}}"
exec bash "$src/tests/ros_node.sh" "$build/bin/advpr" "$build/bin/advpr_ros" "$src"
