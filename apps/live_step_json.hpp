// One frame of the live pipeline as the JSON object `advpr stream` writes per
// line and the ROS node (apps/ros/advpr_ros.cpp) publishes on ~result, so
// the two can be compared field by field.
#pragma once
#include "live/live.hpp"

#include <nlohmann/json.hpp>

#include <string>

namespace advpr_cli {

inline nlohmann::ordered_json toJson(const advpr::LiveStep& s, const std::string& name) {
  nlohmann::ordered_json j;
  j["frame"] = s.step;
  j["name"] = name;
  j["reference"] = s.reference;
  j["reference_name"] = s.reference_name;
  j["position"] = s.position;
  j["distance"] = s.distance;
  j["estimate"] = s.estimate ? nlohmann::ordered_json(*s.estimate) : nlohmann::ordered_json(nullptr);
  j["flagged"] = s.flagged;
  j["score"] = s.score ? nlohmann::ordered_json(*s.score) : nlohmann::ordered_json(nullptr);
  j["state"] = s.state_name;
  j["latency_ms"] = s.latency_ms;
  return j;
}

}  // namespace advpr_cli
