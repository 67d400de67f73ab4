// Internal: ROS 1 messages as advpr reads them -- a pose from any of the
// three usual pose types, a raw image as 8-bit BGR or grey -- for the bag
// unpacker (data/rosbag_module.cpp) and the ROS node (apps/ros). Only targets
// built with Debian's ROS packages include it.
#pragma once
#include "data/pose_track.hpp"

#include <advpr/error.hpp>

#include <geometry_msgs/Pose.h>
#include <ros/time.h>
#include <sensor_msgs/Image.h>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <string>

namespace advpr {

inline double yawOf(const geometry_msgs::Quaternion& q) {
  return std::atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z));
}

inline PoseSample sampleOf(const ros::Time& stamp, const geometry_msgs::Pose& p) {
  return {stamp.toSec(), p.position.x, p.position.y, yawOf(p.orientation)};
}

// A raw image as 8-bit BGR (or grey), or an error naming the encoding.
inline cv::Mat rawImage(const sensor_msgs::Image& img, const std::string& where) {
  const std::string& e = img.encoding;
  const int channels = e == "mono8" ? 1 : (e == "bgr8" || e == "rgb8") ? 3 : (e == "bgra8" || e == "rgba8") ? 4 : 0;
  if (channels == 0)
    fail("{}: image encoding '{}' is not one advpr reads (mono8, bgr8, rgb8, bgra8, rgba8)", where, e);
  if (img.step < img.width * static_cast<unsigned>(channels) || img.data.size() < std::size_t(img.step) * img.height)
    fail("{}: a {}x{} {} image with step {} holds {} bytes; the message is damaged", where, img.width, img.height, e,
         img.step, img.data.size());
  const cv::Mat view(static_cast<int>(img.height), static_cast<int>(img.width), CV_8UC(channels),
                     const_cast<std::uint8_t*>(img.data.data()), img.step);
  cv::Mat out;
  if (e == "rgb8") cv::cvtColor(view, out, cv::COLOR_RGB2BGR);
  else if (e == "rgba8") cv::cvtColor(view, out, cv::COLOR_RGBA2BGR);
  else if (e == "bgra8") cv::cvtColor(view, out, cv::COLOR_BGRA2BGR);
  else out = view.clone();
  return out;
}

}  // namespace advpr
