// Internal: a traverse recorded as a ROS 1 bag (dataset.reference/query:
// {bag: FILE, image_topic, pose_topic, odometry_topic}), unpacked once into
// the cache as the frames and position rows a folder traverse has: every
// image message a frame (raw images as PNG, compressed ones as their own
// bytes, so the pixels are the camera's), its pose and odometry interpolated
// at the image's header stamp between the two nearest messages, each within
// `sync_tolerance` seconds. Read with Debian's librosbag (rosbag_storage) in
// a module of its own (data/rosbag_module.cpp); an advpr built without it says so.
#pragma once
#include <filesystem>
#include <string>

namespace advpr {

struct BagSpec {
  std::filesystem::path bag;
  std::string image_topic = "/camera/image_raw";  // sensor_msgs/Image or CompressedImage
  std::string pose_topic = "/ground_truth/pose";  // PoseStamped, PoseWithCovarianceStamped or Odometry
  std::string odometry_topic;                     // nav_msgs/Odometry; empty: none recorded
  double sync_tolerance = 0.1;                    // seconds between an image and the messages around it
};

// The unpacked traverse: frames (glob "frame-*"), positions.csv
// (name,x,y,heading,t from the pose topic) and, with an odometry topic,
// odometry.csv (the same columns from the odometer).
struct UnpackedBag {
  std::filesystem::path images;
  std::string glob = "frame-*";
  std::filesystem::path positions, odometry;
};

// Unpacks `spec` under cache_dir/bags/ (once per bag file, size, time and
// topics; concurrent runs share the result); `where` names the manifest key.
UnpackedBag unpackBag(const BagSpec& spec, const std::filesystem::path& cache_dir, const std::string& where);

}  // namespace advpr
