// advpr_ros: the live pipeline of `advpr stream` as a ROS 1 node. It reads a
// camera topic (sensor_msgs/Image, or CompressedImage when the topic ends in
// /compressed) and an odometry topic (nav_msgs/Odometry), runs one
// descriptor and one method of a paradigm manifest on each frame against the
// map of its reference traverse, and publishes what the robot decided
// (docs/ros.md). A frame waits until odometry past its stamp has arrived, so
// the distance driven is read at the frame's stamp exactly as the bag
// unpacker reads it (data/pose_track.hpp): a bag played to the node and the
// same bag read by `advpr stream` give the same numbers.
#include "data/pose_track.hpp"
#include "data/ros_messages.hpp"
#include "live/live.hpp"
#include "live_step_json.hpp"

#include <advpr/error.hpp>

#include <geometry_msgs/PoseStamped.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <sensor_msgs/CompressedImage.h>
#include <std_msgs/Bool.h>
#include <std_msgs/Float64.h>
#include <std_msgs/String.h>

#include <opencv2/imgcodecs.hpp>

#include <chrono>
#include <cmath>
#include <deque>
#include <iostream>
#include <limits>
#include <vector>

namespace {

using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point t) { return std::chrono::duration<double, std::milli>(Clock::now() - t).count(); }

struct Frame {
  ros::Time stamp;
  cv::Mat image;
  std::string name;
  Clock::time_point arrived;  // when its message came in
  double decode_ms = 0;       // turning the message into an image
};

class AdvprNode {
 public:
  AdvprNode(ros::NodeHandle& node, ros::NodeHandle& params) : pipeline_(manifestOf(params), registry_, options(params)) {
    params.param<std::string>("odometry_topic", odometry_topic_, "odom");
    params.param("advance", advance_, 1.0);
    params.param("sync_tolerance", tolerance_, 0.1);
    const std::string image_topic = params.param<std::string>("image_topic", "image");
    constexpr int kQueue = 1000;  // frames are never dropped: a slow descriptor falls behind, it does not skip
    if (image_topic.size() > 11 && image_topic.compare(image_topic.size() - 11, 11, "/compressed") == 0)
      image_sub_ = node.subscribe(image_topic, kQueue, &AdvprNode::onCompressed, this);
    else
      image_sub_ = node.subscribe(image_topic, kQueue, &AdvprNode::onImage, this);
    if (!odometry_topic_.empty()) odometry_sub_ = node.subscribe(odometry_topic_, kQueue * 20, &AdvprNode::onOdometry, this);
    result_ = params.advertise<std_msgs::String>("result", kQueue);
    estimate_ = params.advertise<std_msgs::Float64>("estimate", kQueue);
    vpr_position_ = params.advertise<std_msgs::Float64>("vpr_position", kQueue);
    flagged_ = params.advertise<std_msgs::Bool>("flagged", kQueue);
    score_ = params.advertise<std_msgs::Float64>("score", kQueue);
    decision_ = params.advertise<std_msgs::String>("decision", kQueue);
    pose_ = params.advertise<geometry_msgs::PoseStamped>("pose", kQueue);
    vpr_pose_ = params.advertise<geometry_msgs::PoseStamped>("vpr_pose", kQueue);
    std::cerr << fmt::format("advpr_ros: ready -- descriptor {}, method {}, map of {} references ({}); images on {}, "
                             "odometry on {}\n", pipeline_.descriptorLabel(), pipeline_.methodName(),
                             pipeline_.referenceCount(), pipeline_.unit(), image_sub_.getTopic(),
                             odometry_topic_.empty() ? "(none: ~advance per frame)" : odometry_sub_.getTopic());
  }

 private:
  static std::string manifestOf(ros::NodeHandle& params) {
    std::string manifest;
    if (!params.getParam("manifest", manifest))
      advpr::fail("advpr_ros: the private parameter ~manifest (a paradigm manifest) is not set; "
                  "rosrun advpr advpr_ros _manifest:=experiments/live-gardenspoint.yaml");
    return manifest;
  }

  static advpr::LiveOptions options(ros::NodeHandle& params) {
    advpr::LiveOptions live;
    live.log = &std::cerr;
    params.getParam("descriptor", live.descriptor);
    params.getParam("method", live.method);
    params.getParam("overrides", live.overrides);  // key=value strings, as on advpr's command line
    return live;
  }

  // A callback's error ends the node with it (roscpp would not say which frame failed).
  template <typename F>
  void guarded(F&& f) {
    try {
      f();
    } catch (const std::exception& e) {
      std::cerr << "advpr_ros: error: " << e.what() << "\n";
      failed = true;
      ros::shutdown();
    }
  }

 public:
  static inline bool failed = false;

 private:

  void onImage(const sensor_msgs::ImageConstPtr& msg) {
    const auto now = Clock::now();
    guarded([&] {
      cv::Mat image = advpr::rawImage(*msg, "advpr_ros: " + image_sub_.getTopic());
      enqueue({msg->header.stamp, image, frameName(), now, msSince(now)});
    });
  }

  void onCompressed(const sensor_msgs::CompressedImageConstPtr& msg) {
    const auto now = Clock::now();
    guarded([&] {
      cv::Mat image = cv::imdecode(msg->data, cv::IMREAD_COLOR);
      if (image.empty()) advpr::fail("advpr_ros: a {}-byte '{}' message on {} does not decode", msg->data.size(),
                                     msg->format, image_sub_.getTopic());
      enqueue({msg->header.stamp, image, frameName(), now, msSince(now)});
    });
  }

  void onOdometry(const nav_msgs::OdometryConstPtr& msg) {
    guarded([&] {
      odometry_.push_back(advpr::sampleOf(msg->header.stamp, msg->pose.pose));
      if (odometry_.size() > 1 && odometry_[odometry_.size() - 2].t > odometry_.back().t)
        advpr::fail("advpr_ros: odometry stamps on {} go backwards ({:.3f} s after {:.3f} s)", odometry_sub_.getTopic(),
                    odometry_.back().t, odometry_[odometry_.size() - 2].t);
      drain();
    });
  }

  std::string frameName() { return std::to_string(frames_seen_++); }

  void enqueue(Frame frame) {
    pending_.push_back(std::move(frame));
    drain();
  }

  // Steps every waiting frame whose stamp the odometry has passed (all of them without an odometry topic).
  void drain() {
    while (!pending_.empty() && (odometry_topic_.empty() ||
                                 (!odometry_.empty() && odometry_.back().t >= pending_.front().stamp.toSec()))) {
      step(pending_.front());
      pending_.pop_front();
    }
    // Messages older than the next frame's bracket are no longer needed.
    const double oldest = pending_.empty() ? (odometry_.empty() ? 0 : odometry_.back().t) : pending_.front().stamp.toSec();
    std::size_t stale = 0;
    while (odometry_.size() - stale > 2 && odometry_[stale + 1].t < oldest) ++stale;
    odometry_.erase(odometry_.begin(), odometry_.begin() + static_cast<std::ptrdiff_t>(stale));
  }

  double driven(const Frame& frame) {
    if (odometry_topic_.empty()) return step_ == 0 ? 0.0 : advance_;
    const advpr::PoseSample at = advpr::poseAt(odometry_, frame.stamp.toSec(), tolerance_,
                                               fmt::format("advpr_ros: frame {} ({})", frame.name, odometry_topic_));
    const double d = step_ == 0 ? 0.0 : std::hypot(at.x - last_.x, at.y - last_.y);
    last_ = at;
    return d;
  }

  void step(const Frame& frame) {
    const auto start = Clock::now();
    const double wait_ms = std::chrono::duration<double, std::milli>(start - frame.arrived).count() - frame.decode_ms;
    const advpr::LiveStep s = pipeline_.step(frame.image, driven(frame));
    ++step_;
    auto json = advpr_cli::toJson(s, frame.name);
    json["stamp"] = frame.stamp.toSec();
    json["wait_ms"] = wait_ms;  // waiting for odometry past the frame's stamp
    json["decode_ms"] = frame.decode_ms;  // the message to an image (advpr stream reads a file instead)
    // The node's own time on the frame: decoding, reading the odometry, the pipeline (latency_ms) and publishing.
    json["node_ms"] = frame.decode_ms + msSince(start);
    publish(s, frame, json.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace));
  }

  void publish(const advpr::LiveStep& s, const Frame& frame, const std::string& line) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    std_msgs::String text;
    text.data = line;
    result_.publish(text);
    std_msgs::Float64 number;
    number.data = s.estimate ? *s.estimate : nan;  // NaN: the estimate is excluded (scenario.rejected_estimate)
    estimate_.publish(number);
    number.data = s.position;
    vpr_position_.publish(number);
    number.data = s.score ? *s.score : nan;
    score_.publish(number);
    std_msgs::Bool flag;
    flag.data = s.flagged;
    flagged_.publish(flag);
    text.data = s.state_name;
    decision_.publish(text);
    // The matched place (~vpr_pose) and the robot's estimate on the reference trajectory (~pose), where the map is 2-D.
    if (const auto place = pipeline_.referencePose(s.reference)) vpr_pose_.publish(poseMessage(*place, frame.stamp));
    if (s.estimate)
      if (const auto pose = pipeline_.poseAlongTrack(*s.estimate)) pose_.publish(poseMessage(*pose, frame.stamp));
  }

  static geometry_msgs::PoseStamped poseMessage(const advpr::PositionRow& at, const ros::Time& stamp) {
    geometry_msgs::PoseStamped p;
    p.header.stamp = stamp;
    p.header.frame_id = "map";
    p.pose.position.x = at.x;
    p.pose.position.y = at.y;
    const double h = std::isfinite(at.heading) ? at.heading : 0.0;  // no heading recorded: along x
    p.pose.orientation.z = std::sin(h / 2);
    p.pose.orientation.w = std::cos(h / 2);
    return p;
  }

  advpr::Registry registry_;
  advpr::LivePipeline pipeline_;
  std::string odometry_topic_;
  double advance_ = 1.0, tolerance_ = 0.1;
  ros::Subscriber image_sub_, odometry_sub_;
  ros::Publisher result_, estimate_, vpr_position_, flagged_, score_, decision_, pose_, vpr_pose_;
  std::deque<Frame> pending_;
  std::vector<advpr::PoseSample> odometry_;  // by stamp; those older than the next frame's bracket dropped
  advpr::PoseSample last_{};
  int step_ = 0, frames_seen_ = 0;
};

}  // namespace

int main(int argc, char** argv) {
  ros::init(argc, argv, "advpr_ros");
  ros::NodeHandle node, params("~");
  try {
    AdvprNode advpr_node(node, params);
    ros::spin();
  } catch (const std::exception& e) {
    std::cerr << "advpr_ros: error: " << e.what() << "\n";
    return 1;
  }
  return AdvprNode::failed ? 1 : 0;
}
