#!/usr/bin/env bash
# Installs advpr's build and run dependencies from Debian packages.
set -euo pipefail
packages=(cmake g++ make pkg-config git libeigen3-dev libopencv-dev libboost-dev libboost-filesystem-dev
          libyaml-cpp-dev libfmt-dev libgtest-dev libgmock-dev libbenchmark-dev python3-matplotlib python3-numpy
          libtorch-dev python3-torch python3-torchvision python3-onnx python3-opencv libopenblas0-pthread
          clang-14 libclang-rt-14-dev nlohmann-json3-dev libopenmpi-dev openmpi-bin ccache slurm-wlm munge python3-pandas python3-yaml
          python3-dev pybind11-dev python3-sklearn libsqlite3-dev chromium python3-pip python3-venv python3-setuptools
          python3-wheel
          ros-core libroscpp-dev librosbag-dev pluginlib-dev libsensor-msgs-dev libnav-msgs-dev libgeometry-msgs-dev
          libstd-msgs-dev python3-rosbag python3-rostopic python3-sensor-msgs python3-nav-msgs python3-geometry-msgs
          python3-std-msgs)
# LibTorch is optional for the build (fgsm plugin) and python3-torch for tools/export; CI tests both.
# ccache (optional) keeps compiled objects between builds and CI runs (scripts/compiler-cache.sh).
# Open MPI is optional too (`mpirun -n N advpr run`); nlohmann-json writes and reads every JSON file.
# slurm-wlm + munge: tests/slurm_cluster.sh starts a one-node cluster on this machine (skipped without them).
# python3-pandas (+ python3-yaml): tools/load_results.py gives DataFrames; tests/load_results_check.py checks them.
# python3-dev + pybind11-dev: plugins written in Python and `import advpr` (docs/python.md; optional for the
# build); python3-sklearn: the scikit-learn example detector its test runs; python3-pip, -venv, -setuptools and
# -wheel: `pip install ./python` and its wheel, offline (tests/python_package.sh).
# ROS 1 (Debian's ros_comm 1.15): ros-core (rosmaster), libroscpp-dev and librosbag-dev (+ pluginlib-dev, whose
# headers rosbag/bag.h includes) build libadvpr_rosbag and advpr_ros; the message packages give their types in C++
# and Python; python3-rosbag and python3-rostopic: tools/make_test_bag.py, rosbag play/record in tests/ros_*.sh.
# libopenblas0-pthread: Debian's torch calls the system BLAS for Linear/matmul, and the
# netlib reference BLAS it gets otherwise is ~30x slower (a ViT forward: 33 s instead of ~2 s).
missing=()
for p in "${packages[@]}"; do dpkg -s "$p" >/dev/null 2>&1 || missing+=("$p"); done
if ((${#missing[@]})); then
  echo "installing: ${missing[*]}"
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO=sudo
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
