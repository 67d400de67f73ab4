// libadvpr_rosbag: the only part of advpr linked against Debian's ROS 1
// libraries (rosbag_storage and the message types), loaded by the kernel the
// first time a manifest names a bag (data/bag_traverse.cpp), so that no other
// run pays for loading them and advpr builds without them.
#include "data/bag_traverse.hpp"
#include "base/progress.hpp"
#include "data/ros_messages.hpp"

#include <advpr/atomic_file.hpp>
#include <advpr/error.hpp>
#include <advpr/hash.hpp>
#include <advpr/image_io.hpp>
#include <advpr/interrupt.hpp>

#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <nav_msgs/Odometry.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/CompressedImage.h>
#include <sensor_msgs/Image.h>


#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <unistd.h>
#include <vector>

namespace advpr {

namespace fs = std::filesystem;

namespace {

// The pose of a message on a pose or odometry topic, whichever of the three usual types it is.
bool poseSample(const rosbag::MessageInstance& m, PoseSample& out) {
  if (auto s = m.instantiate<geometry_msgs::PoseStamped>()) return out = sampleOf(s->header.stamp, s->pose), true;
  if (auto s = m.instantiate<geometry_msgs::PoseWithCovarianceStamped>())
    return out = sampleOf(s->header.stamp, s->pose.pose), true;
  if (auto s = m.instantiate<nav_msgs::Odometry>()) return out = sampleOf(s->header.stamp, s->pose.pose), true;
  return false;
}

struct Recorded {
  std::vector<std::string> frames;  // file names, in stamp order
  std::vector<double> stamps;
  std::vector<PoseSample> poses, odometry;
};

// Writes frame k of the image topic into `dir`; returns its file name.
std::string writeFrame(const rosbag::MessageInstance& m, const fs::path& dir, std::size_t k, double& stamp,
                       const std::string& where) {
  const std::string base = fmt::format("frame-{:06d}", k);
  if (auto img = m.instantiate<sensor_msgs::Image>()) {
    stamp = img->header.stamp.toSec();
    const cv::Mat bgr = rawImage(*img, fmt::format("{}: message {} on {}", where, k, m.getTopic()));
    writeImage(dir / (base + ".png"), bgr);
    return base + ".png";
  }
  if (auto c = m.instantiate<sensor_msgs::CompressedImage>()) {
    stamp = c->header.stamp.toSec();
    const bool png = c->format.find("png") != std::string::npos;
    const std::string name = base + (png ? ".png" : ".jpg");
    writeFileAtomic(dir / name, std::string(c->data.begin(), c->data.end()));  // the camera's bytes, not re-encoded
    return name;
  }
  fail("{}: topic '{}' carries {}, not sensor_msgs/Image or sensor_msgs/CompressedImage", where, m.getTopic(),
       m.getDataType());
}

Recorded readBag(const BagSpec& spec, const fs::path& dir, const std::string& where) {
  Recorded r;
  rosbag::Bag bag;
  try {
    bag.open(spec.bag.string(), rosbag::bagmode::Read);
  } catch (const rosbag::BagException& e) {
    fail("{}: cannot read ROS bag '{}': {}", where, spec.bag.string(), e.what());
  }
  if (spec.image_topic == spec.pose_topic || spec.image_topic == spec.odometry_topic || spec.pose_topic == spec.odometry_topic)
    fail("{}: image_topic '{}', pose_topic '{}' and odometry_topic '{}' must be three different topics of the bag",
         where, spec.image_topic, spec.pose_topic, spec.odometry_topic);
  std::vector<std::string> topics{spec.image_topic, spec.pose_topic};
  if (!spec.odometry_topic.empty()) topics.push_back(spec.odometry_topic);
  rosbag::View view(bag, rosbag::TopicQuery(topics));
  // Once per bag, but a robot's bag may hold gigabytes: progress, and a safe point for SIGINT/SIGTERM.
  ProgressBar progress(&std::cerr, fmt::format("unpacking {}", spec.bag.filename().string()));
  const std::size_t total = view.size();
  std::size_t done = 0;
  for (const rosbag::MessageInstance& m : view) {
    progress(done++, total);
    PoseSample s{};
    if (m.getTopic() == spec.image_topic) {
      double stamp = 0;
      r.frames.push_back(writeFrame(m, dir, r.frames.size(), stamp, where));
      r.stamps.push_back(stamp);
    } else if (!poseSample(m, s)) {
      fail("{}: topic '{}' carries {}, not a pose (geometry_msgs/PoseStamped, PoseWithCovarianceStamped or "
           "nav_msgs/Odometry)", where, m.getTopic(), m.getDataType());
    } else {
      (m.getTopic() == spec.pose_topic ? r.poses : r.odometry).push_back(s);
    }
  }
  progress(total, total);
  for (const auto& [topic, count] : {std::pair{spec.image_topic, r.frames.size()}, {spec.pose_topic, r.poses.size()}})
    if (count == 0) fail("{}: ROS bag '{}' has no message on '{}'; `rosbag info` lists its topics", where,
                         spec.bag.string(), topic);
  if (!spec.odometry_topic.empty() && r.odometry.empty())
    fail("{}: ROS bag '{}' has no message on odometry topic '{}'", where, spec.bag.string(), spec.odometry_topic);
  return r;
}

void writeRows(const fs::path& file, const Recorded& r, std::vector<PoseSample>& samples, double tolerance,
               const std::string& where, const std::string& topic) {
  std::stable_sort(samples.begin(), samples.end(), [](const PoseSample& a, const PoseSample& b) { return a.t < b.t; });
  std::string csv = "name,x,y,heading,t\n";
  for (std::size_t k = 0; k < r.frames.size(); ++k) {
    const PoseSample s = poseAt(samples, r.stamps[k], tolerance, fmt::format("{}: frame {} ({})", where, k, topic));
    csv += fmt::format("{},{:.17g},{:.17g},{:.17g},{:.9f}\n", fs::path(r.frames[k]).stem().string(), s.x, s.y,
                       s.heading, s.t);
  }
  writeFileAtomic(file, csv);
}

std::string unpackKey(const BagSpec& spec, const std::string& where) {
  std::error_code ec;
  const auto size = fs::file_size(spec.bag, ec);
  if (ec) fail("{}: ROS bag '{}' does not exist or cannot be read", where, spec.bag.string());
  const auto time = fs::last_write_time(spec.bag, ec).time_since_epoch().count();
  return Hasher()
      .add(fs::absolute(spec.bag).string()).add(std::to_string(size)).add(std::to_string(time))
      .add(spec.image_topic).add(spec.pose_topic).add(spec.odometry_topic).add(fmt::format("{}", spec.sync_tolerance))
      .hex().substr(0, 20);
}

}  // namespace

UnpackedBag unpackBagHere(const BagSpec& spec, const fs::path& cache_dir, const std::string& where) {
  const fs::path dir = cache_dir / "bags" / (spec.bag.stem().string() + "-" + unpackKey(spec, where));
  UnpackedBag out{dir, "frame-*", dir / "positions.csv", spec.odometry_topic.empty() ? fs::path() : dir / "odometry.csv"};
  std::error_code ec;
  if (fs::is_regular_file(dir / "complete", ec)) return out;
  // Unpacked into a folder of its own, then renamed: a run never sees half a traverse, and of two
  // runs unpacking one bag at once the second's rename finds the first's folder and keeps it.
  const fs::path tmp = fs::path(dir.string() + fmt::format(".tmp-{}", ::getpid()));
  fs::remove_all(tmp, ec);
  ensureDirectory(tmp, "the unpacked ROS bag");
  Recorded r = readBag(spec, tmp, where);
  if (!std::is_sorted(r.stamps.begin(), r.stamps.end()))
    fail("{}: ROS bag '{}': the image messages' header stamps go backwards; advpr takes frames in stamp order and "
         "needs them recorded so", where, spec.bag.string());
  writeRows(tmp / "positions.csv", r, r.poses, spec.sync_tolerance, where, spec.pose_topic);
  if (!spec.odometry_topic.empty())
    writeRows(tmp / "odometry.csv", r, r.odometry, spec.sync_tolerance, where, spec.odometry_topic);
  writeFileAtomic(tmp / "complete", fmt::format("{}\n{} frames\n", spec.bag.string(), r.frames.size()));
  fs::rename(tmp, dir, ec);
  if (ec) {
    fs::remove_all(tmp, ec);
    if (!fs::is_regular_file(dir / "complete", ec)) fail("{}: cannot unpack ROS bag '{}' into {}", where,
                                                         spec.bag.string(), dir.string());
  }
  return out;
}

}  // namespace advpr

// The entry point the kernel finds by name; an advpr::Error's text comes back in `error`.
extern "C" __attribute__((visibility("default"))) int advpr_unpack_bag(const advpr::BagSpec* spec,
                                                                       const std::filesystem::path* cache_dir,
                                                                       const std::string* where,
                                                                       advpr::UnpackedBag* out, std::string* error) {
  try {
    *out = advpr::unpackBagHere(*spec, *cache_dir, *where);
    return 0;
  } catch (const advpr::Interrupted&) {
    throw;  // a signal stops the run as anywhere else (the kernel and this module share one runtime)
  } catch (const std::exception& e) {
    *error = e.what();
    return 1;
  }
}
