#!/usr/bin/python3
"""Writes a ROS 1 bag from a folder of frames, as a robot would have recorded
them: the images on a camera topic (raw bgr8 or JPEG-compressed), a ground
truth pose (geometry_msgs/PoseStamped) and wheel odometry (nav_msgs/Odometry)
at 20 Hz on their own clocks, along a trajectory in metres.

The trajectory: frame k is `spacing` metres of path after frame k-1 (so the
arc length at frame k is k * spacing, exactly, whatever the curve), heading
turning as 0.6 sin(k / 25); `--side` shifts it sideways (the right side of a
path). The odometry integrates the true motion with a scale error (`--drift`)
and per-step noise (`--jitter`, seeded), as a wheel odometer drifts.

Run with Debian's Python (python3-rosbag, python3-sensor-msgs, ...):
  /usr/bin/python3 tools/make_test_bag.py FOLDER OUT.bag [--glob '*.jpg'] [--compressed]
"""
import argparse
import fnmatch
import math
import os
import random

import cv2
import numpy as np
import rosbag
import rospy
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import Odometry
from sensor_msgs.msg import CompressedImage, Image


def trajectory(frames, spacing, side):
    """(x, y, heading) of every frame; consecutive frames `spacing` m apart."""
    out, x, y = [], 0.0, 0.0
    for k in range(frames):
        heading = 0.6 * math.sin(k / 25.0)
        if k:
            x, y = x + spacing * math.cos(heading), y + spacing * math.sin(heading)
        out.append((x, y, heading))
    return [(px - side * math.sin(h), py + side * math.cos(h), h) for px, py, h in out]


def quaternion(yaw):
    return 0.0, 0.0, math.sin(yaw / 2.0), math.cos(yaw / 2.0)


def at(points, t):
    """Linear interpolation of the trajectory at time t (frames at whole seconds / rate)."""
    i = min(int(math.floor(t)), len(points) - 2)
    a, b, f = points[i], points[i + 1], t - i
    return tuple(a[j] + f * (b[j] - a[j]) for j in range(3))


def write_camera(bag, a, names, topic):
    """Every frame on the camera topic, stamped at capture (k / rate seconds after the start)."""
    for k, name in enumerate(names):
        stamp = rospy.Time.from_sec(a.start + k / a.rate)
        path = os.path.join(a.folder, name)
        if a.compressed:
            msg = CompressedImage(format="jpeg" if name.lower().endswith((".jpg", ".jpeg")) else "png",
                                  data=open(path, "rb").read())
        else:
            img = cv2.imread(path, cv2.IMREAD_COLOR)
            msg = Image(height=img.shape[0], width=img.shape[1], encoding="bgr8", is_bigendian=0,
                        step=img.shape[1] * 3, data=img.tobytes())
        msg.header.stamp, msg.header.frame_id, msg.header.seq = stamp, "camera", k
        bag.write(topic, msg, stamp)


def write_poses(bag, a, points):
    """Ground truth and odometry at 20 Hz, on a clock 13 ms off the camera's; the odometer
    integrates the motion with a scale error (once) and per-step noise."""
    rng = random.Random(a.seed)
    scale = 1.0 + rng.gauss(0.0, a.drift)
    ox = oy = 0.0
    prev, t, end = None, 0.013, (len(points) - 1) / a.rate
    while t <= end + 0.1:
        x, y, h = at(points, min(t * a.rate, len(points) - 1.0))
        stamp = rospy.Time.from_sec(a.start + t)
        pose = PoseStamped()
        pose.header.stamp, pose.header.frame_id = stamp, "map"
        pose.pose.position.x, pose.pose.position.y = x, y
        (pose.pose.orientation.x, pose.pose.orientation.y, pose.pose.orientation.z,
         pose.pose.orientation.w) = quaternion(h)
        bag.write(a.pose_topic, pose, stamp)
        if prev is not None:
            step = math.hypot(x - prev[0], y - prev[1]) * (scale + rng.gauss(0.0, a.jitter))
            ox, oy = ox + step * math.cos(h), oy + step * math.sin(h)
        prev = (x, y)
        odom = Odometry()
        odom.header.stamp, odom.header.frame_id, odom.child_frame_id = stamp, "odom", "base_link"
        odom.pose.pose.position.x, odom.pose.pose.position.y = ox, oy
        (odom.pose.pose.orientation.x, odom.pose.pose.orientation.y, odom.pose.pose.orientation.z,
         odom.pose.pose.orientation.w) = quaternion(h)
        bag.write(a.odometry_topic, odom, stamp)
        t += 0.05


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("folder"), p.add_argument("out")
    p.add_argument("--glob", default="*.jpg")
    p.add_argument("--compressed", action="store_true", help="sensor_msgs/CompressedImage with the files' own bytes")
    p.add_argument("--spacing", type=float, default=2.0, help="metres of path between frames")
    p.add_argument("--side", type=float, default=0.0, help="sideways offset of the whole path, metres")
    p.add_argument("--rate", type=float, default=2.0, help="frames per second")
    p.add_argument("--drift", type=float, default=0.03, help="odometry scale error")
    p.add_argument("--jitter", type=float, default=0.05, help="odometry per-step noise (share of the step)")
    p.add_argument("--seed", type=int, default=7)
    p.add_argument("--start", type=float, default=1000.0, help="bag time of the first frame, seconds")
    p.add_argument("--image-topic", default="/camera/image_raw")
    p.add_argument("--pose-topic", default="/ground_truth/pose")
    p.add_argument("--odometry-topic", default="/odom")
    a = p.parse_args()
    names = sorted(n for n in os.listdir(a.folder) if fnmatch.fnmatch(n, a.glob))
    if len(names) < 2:
        raise SystemExit(f"{a.folder}: fewer than two files match {a.glob}")
    image_topic = a.image_topic + ("/compressed" if a.compressed else "")
    with rosbag.Bag(a.out, "w") as bag:
        write_camera(bag, a, names, image_topic)
        write_poses(bag, a, trajectory(len(names), a.spacing, a.side))
    print(f"{a.out}: {len(names)} frames on {image_topic}, poses on {a.pose_topic}, odometry on {a.odometry_topic}")


if __name__ == "__main__":
    main()
