// Datasets: a reference and a query traverse plus where each frame is along
// the route. Positions come from frame numbers in the file names (Nordland,
// Corridor), from the row index, or from a CSV of name,x,y[,t] whose path
// length gives the along-track distance.
#include <advpr/descriptor.hpp>

#include "data/bag_traverse.hpp"

#pragma once
#include <cmath>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace advpr {

// One row of a positions CSV (name,x,y[,heading,t]); parsePositionCsv is the parser
// behind `positions.from: csv`, on text already read (fuzzed).
struct PositionRow {
  double x, y;
  double heading = std::nan("");  // radians from the x axis, where the file gives one
};

struct TraverseSpec {
  std::filesystem::path images;    // folder of images, or empty
  std::string glob = "*";          // file-name pattern inside `images`
  std::filesystem::path features;  // .npy/.csv feature file, or empty
  std::filesystem::path positions; // CSV name,x,y[,heading,t] when positions.from == csv
  std::string where;               // manifest location, for error messages
  // A ROS bag instead of `images` (data/bag_traverse.hpp): frames, poses and odometry on their topics.
  std::filesystem::path bag;
  std::string image_topic = BagSpec{}.image_topic, pose_topic = BagSpec{}.pose_topic, odometry_topic;
  double sync_tolerance = BagSpec{}.sync_tolerance;
  BagSpec bagSpec() const { return {bag, image_topic, pose_topic, odometry_topic, sync_tolerance}; }
  std::filesystem::path odometry;  // set by loadDataset for an unpacked bag: its odometry rows
};

struct DatasetSpec {
  std::string name;
  TraverseSpec reference, query;
  // A third traverse against the same map, held out from the loop, where
  // detectors train and thresholds are chosen (docs/detectors.md, "Held-out
  // protocol"); no images and no features: none, the query's calibration blocks are used.
  TraverseSpec calibration;
  bool hasCalibration() const {
    return !calibration.images.empty() || !calibration.features.empty() || !calibration.bag.empty();
  }
  std::string positions_from = "frame_number";  // frame_number | index | csv | bag (each bag's pose topic)
  std::string frame_pattern = "(\\d+)";         // regex; first group is the frame number
  double scale = 1.0;                           // units per frame number / index step
  std::string unit = "frames";                  // unit of along-track distance
  std::string unit_note;                        // what the unit means, shown beside it (Nordland: video frames)
  double tolerance = 1.0;                       // correct-match tolerance, in `unit`
  int stride = 1;                               // keep every stride-th frame
  std::uint64_t max_pixels = 50'000'000;        // per image, checked in its header before decoding
  std::filesystem::path unpack_dir;             // where bag traverses are unpacked (the manifest's cache_dir)
  std::string where;
};

struct Dataset {
  std::string name;
  Traverse reference, query;
  std::vector<double> reference_position;  // along-track distance of each reference frame
  std::vector<double> query_position;      // along-track distance of each query frame
  // What the query traverse's own odometer read at each frame (path length of
  // its recorded odometry, from 0), where it recorded one (a bag's odometry topic).
  std::vector<double> query_odometry;
  std::string unit;
  std::string unit_note;  // e.g. "original video frames, ten per image"; may be empty
  // "frames (original video frames, ten per image)" for headings and logs.
  std::string unitLabel() const { return unit_note.empty() ? unit : unit + " (" + unit_note + ")"; }
  double tolerance = 1.0;
  // Where each reference frame is in the plane (x, y[, heading]), where the
  // positions are 2-D (a CSV or a bag); empty for frame numbers and indices.
  std::vector<PositionRow> reference_xy;
  // Index of the reference nearest (along track) to each query: ground truth.
  std::vector<int> trueMatches() const;
};

Dataset loadDataset(const DatasetSpec& spec);
// `spec` with each bag traverse replaced by the folder traverse it unpacks to
// (frames, positions.csv, odometry.csv in spec.unpack_dir; unpacked once):
// what loadDataset reads, and what a run's inputs hash covers.
DatasetSpec withBagsUnpacked(const DatasetSpec& spec);
// The held-out calibration traverse (spec.calibration) as a dataset whose
// query it is: the same map and the same positions rule.
Dataset loadCalibrationDataset(const DatasetSpec& spec);

std::map<std::string, PositionRow> parsePositionCsv(const std::string& text, const std::filesystem::path& name);

// Frame names matching `glob` (*, ? wildcards) in `dir`, sorted.
std::vector<std::filesystem::path> listImages(const std::filesystem::path& dir, const std::string& glob,
                                             const std::string& where);

}  // namespace advpr
