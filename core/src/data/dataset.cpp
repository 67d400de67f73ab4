#include <advpr/atomic_file.hpp>
#include <advpr/error.hpp>
#include <advpr/feature_io.hpp>
#include <advpr/parallel.hpp>

#include "base/file_kind.hpp"
#include "base/strict_number.hpp"
#include "data/dataset.hpp"

#include <dirent.h>
#include <fnmatch.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <map>
#include <optional>
#include <regex>
#include <sstream>
#include <tuple>

namespace advpr {

namespace fs = std::filesystem;

std::vector<fs::path> listImages(const fs::path& dir, const std::string& glob, const std::string& where) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec))
    fail("{}: image folder '{}' does not exist; fix the path (relative paths are relative to the "
         "manifest) or set ADVPR_DATA",
         where, dir.string());
  // readdir, not directory_iterator: no path object per entry (Nordland's
  // folders hold 3,576 frames each).
  std::vector<std::string> names;
  DIR* folder = ::opendir(dir.c_str());
  if (!folder)
    fail("{}: cannot list image folder '{}': {}; make it readable (chmod) or point the manifest elsewhere", where,
         dir.string(), std::strerror(errno));
  std::string refused;  // a matching name that is no regular file: a traverse with a frame silently missing
  while (const dirent* entry = ::readdir(folder)) {
    if (fnmatch(glob.c_str(), entry->d_name, 0) != 0) continue;
    bool regular = entry->d_type == DT_REG;
    if (entry->d_type == DT_UNKNOWN || entry->d_type == DT_LNK) regular = fs::is_regular_file(dir / entry->d_name, ec);
    if (regular) names.push_back(entry->d_name);
    // "." and ".." match a leading '*'; any other folder whose name matches the glob (frame-00999.png/) is no frame.
    else if (std::strcmp(entry->d_name, ".") != 0 && std::strcmp(entry->d_name, "..") != 0 && refused.empty())
      refused = entry->d_name;
  }
  ::closedir(folder);
  if (!refused.empty()) {
    const fs::path bad = dir / refused;
    fail("{}: '{}' matches '{}' but {}; a traverse's frames are regular files -- replace it with the image, or "
         "move it out of the folder (one frame dropped would shift every position after it)", where, bad.string(),
         glob, notARegularFile(bad));
  }
  // One folder: ordering the names is ordering the paths, without comparing
  // path objects component by component (a third of listing 3,576 frames).
  std::sort(names.begin(), names.end());
  if (names.empty()) fail("{}: no file in '{}' matches '{}'", where, dir.string(), glob);
  std::vector<fs::path> out;
  out.reserve(names.size());
  for (const auto& name : names) out.push_back(dir / name);
  return out;
}

namespace {

}  // namespace

std::map<std::string, PositionRow> parsePositionCsv(const std::string& text, const fs::path& path) {
  std::stringstream in(withoutBom(text));
  std::map<std::string, PositionRow> rows;
  std::map<std::string, int> first_line;
  std::ptrdiff_t heading_column = PTRDIFF_MAX;  // only a header names one
  bool file_column = false;                     // a header's `file` (with extension) instead of `name`
  std::string line;
  for (int line_no = 1; std::getline(in, line); ++line_no) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string cell; std::getline(ss, cell, ',');) cells.push_back(cell);
    if (line_no == 1 && cells.size() >= 1 && (cells[0] == "name" || cells[0] == "file")) {
      heading_column = std::find(cells.begin(), cells.end(), "heading") - cells.begin();
      file_column = cells[0] == "file";
      continue;
    }
    if (cells.size() < 3)
      fail("{}:{}: expected name,x,y[,heading,t], got '{}'", path.string(), line_no, line);
    const auto x = strictDouble(cells[1]), y = strictDouble(cells[2]);
    if (!x || !y) fail("{}:{}: x and y must be numbers, got '{}'", path.string(), line_no, line);
    PositionRow row{*x, *y};
    if (!std::isfinite(row.x) || !std::isfinite(row.y))
      fail("{}:{}: x and y must be finite numbers, got '{}'; fix or drop the row", path.string(), line_no, line);
    if (heading_column < static_cast<std::ptrdiff_t>(cells.size())) {
      const auto heading = strictDouble(cells[static_cast<std::size_t>(heading_column)]);
      if (!heading || !std::isfinite(*heading))
        fail("{}:{}: the heading must be a finite number (radians), got '{}'", path.string(), line_no, line);
      row.heading = *heading;
    }
    // A `file` column names the image with its extension (Image000.jpg); frames are known by stem.
    const std::string name = file_column ? fs::path(cells[0]).stem().string() : cells[0];
    if (auto [it, fresh] = first_line.emplace(name, line_no); !fresh)
      fail("{}:{}: frame '{}' is listed twice (first on line {}); keep one row per frame", path.string(), line_no,
           name, it->second);
    rows[name] = row;
  }
  return rows;
}

namespace {

// A bag traverse as the folder traverse it unpacks to (its frames, positions and odometry in the cache).
void unpackBagTraverse(TraverseSpec& t, const DatasetSpec& spec) {
  if (t.bag.empty()) return;
  if (!t.images.empty() || !t.features.empty())
    fail("{}: give one of 'images', 'features' or 'bag', not two", t.where);
  if (spec.unpack_dir.empty()) fail("internal: {}: a bag traverse without an unpack folder (cache_dir)", t.where);
  const UnpackedBag unpacked = unpackBag(t.bagSpec(), spec.unpack_dir, t.where);
  t.images = unpacked.images;
  t.glob = unpacked.glob;
  t.positions = unpacked.positions;
  t.odometry = unpacked.odometry;
}

Traverse makeTraverse(const std::string& role, const TraverseSpec& spec) {
  Traverse t;
  t.role = role;
  if (!spec.images.empty() == !spec.features.empty())
    fail("{}: give exactly one of 'images' (a folder), 'features' (a .npy/.csv file) or 'bag' (a ROS bag)", spec.where);
  if (!spec.images.empty()) {
    t.images = listImages(spec.images, spec.glob, spec.where);
    t.names.reserve(t.images.size());
    for (const auto& p : t.images) t.names.push_back(p.stem().string());
  } else {
    std::error_code ec;
    if (!fs::is_regular_file(spec.features, ec))
      fail("{}: feature file '{}' does not exist", spec.where, spec.features.string());
    t.features = spec.features;
  }
  return t;
}

// Feature-file traverses have no file names: rows are named by index.
void nameRowsByIndex(Traverse& t, std::size_t rows) {
  for (std::size_t i = 0; i < rows; ++i) t.names.push_back(std::to_string(i));
}

void applyStride(Traverse& t, int stride) {
  if (stride <= 1) return;
  Traverse kept = t;
  kept.names.clear();
  kept.images.clear();
  for (std::size_t i = 0; i < t.names.size(); i += stride) {
    kept.names.push_back(t.names[i]);
    if (!t.images.empty()) kept.images.push_back(t.images[i]);
  }
  t = std::move(kept);
}

std::vector<double> framePositions(const Traverse& t, const DatasetSpec& spec, const std::string& where) {
  std::regex pattern;
  try {
    pattern = std::regex(spec.frame_pattern);
  } catch (const std::regex_error& e) {
    fail("{}: positions.pattern '{}' is not a valid regular expression ({})", spec.where,
         spec.frame_pattern, e.what());
  }
  std::vector<double> out;
  std::map<double, std::string> first;  // frame number -> the first name that had it
  for (const auto& name : t.names) {
    std::smatch m;
    if (!std::regex_search(name, m, pattern) || m.size() < 2)
      fail("{}: frame name '{}' does not match positions.pattern '{}' (its first group must be "
           "the frame number)",
           where, name, spec.frame_pattern);
    const auto number = strictDouble(m[1].str());
    if (!number)
      fail("{}: frame name '{}': positions.pattern '{}' captures '{}', not a number (its first group must be the "
           "frame number, e.g. frame-(\\d+))", where, name, spec.frame_pattern, m[1].str());
    // Beyond 2^53 two frame numbers can read as one double (an overflowing number became a huge position).
    if (!std::isfinite(*number) || std::abs(*number) > 9007199254740992.0)
      fail("{}: frame name '{}': frame number '{}' is too large to be a position; at most 2^53", where, name,
           m[1].str());
    out.push_back(*number * spec.scale);
    if (const auto twin = first.emplace(*number, name); !twin.second)
      fail("{}: frames '{}' and '{}' both have frame number {} (positions.pattern '{}'); one place per frame -- "
           "rename or remove one", where, twin.first->second, name, m[1].str(), spec.frame_pattern);
  }
  return out;
}

std::vector<double> pathLength(const std::vector<PositionRow>& xy) {
  std::vector<double> s(xy.size(), 0.0);
  for (std::size_t i = 1; i < xy.size(); ++i)
    s[i] = s[i - 1] + std::hypot(xy[i].x - xy[i - 1].x, xy[i].y - xy[i - 1].y);
  return s;
}

std::vector<PositionRow> lookupRows(const Traverse& t, const TraverseSpec& spec, const fs::path& file) {
  if (file.empty())
    fail("{}: positions.from is csv but this traverse has no 'positions' file", spec.where);
  auto rows = parsePositionCsv(readFile(file), file);
  std::vector<PositionRow> out;
  for (const auto& name : t.names) {
    auto it = rows.find(name);
    if (it == rows.end())
      fail("{}: frame '{}' has no row in positions file '{}'; every frame needs name,x,y",
           spec.where, name, file.string());
    out.push_back(it->second);
  }
  return out;
}

// The VPR-datasets layout (gmberton's VPR-datasets-downloader): a frame's
// position in its name, @UTM_east@UTM_north@zone@letter@lat@lon@pano@tile@heading@...@.jpg
// (the heading in degrees, where the name gives one).
std::vector<PositionRow> utmRows(const Traverse& t, const TraverseSpec& spec) {
  std::vector<PositionRow> out;
  for (std::size_t i = 0; i < t.names.size(); ++i) {
    const std::string file = t.images.empty() ? t.names[i] : t.images[i].string();
    std::vector<std::string> fields;
    std::stringstream ss(t.names[i]);
    for (std::string f; std::getline(ss, f, '@');) fields.push_back(f);
    const auto east = fields.size() > 2 && fields[0].empty() ? strictDouble(fields[1]) : std::nullopt;
    const auto north = fields.size() > 2 && fields[0].empty() ? strictDouble(fields[2]) : std::nullopt;
    if (!east || !north || !std::isfinite(*east) || !std::isfinite(*north))
      fail("{}: '{}' is not named in the @UTM_east@UTM_north@...@ layout (positions.from: utm), e.g. "
           "@0543256.96@4178906.85@10@S@...@.jpg; rename it, or give the positions as a CSV", spec.where, file);
    PositionRow row{*east, *north};
    if (fields.size() > 9 && !fields[9].empty()) {
      const auto degrees = strictDouble(fields[9]);
      if (!degrees || !std::isfinite(*degrees))
        fail("{}: '{}': the heading field (the 9th after @) is '{}', not a number of degrees", spec.where, file,
             fields[9]);
      row.heading = *degrees * M_PI / 180.0;
    }
    out.push_back(row);
  }
  return out;
}

}  // namespace

std::vector<int> Dataset::trueMatches() const {
  std::vector<int> out;
  for (double q : query_position) {
    int best = 0;
    for (std::size_t r = 1; r < reference_position.size(); ++r)
      if (std::abs(reference_position[r] - q) < std::abs(reference_position[best] - q)) best = static_cast<int>(r);
    out.push_back(best);
  }
  return out;
}

Dataset loadCalibrationDataset(const DatasetSpec& spec) {
  DatasetSpec held_out = spec;
  held_out.query = spec.calibration;
  return loadDataset(held_out);
}

// Positions in the plane (a CSV, or each bag's pose topic): the along-track
// position is the path length along the reference trajectory, and a query is
// where its nearest reference point is along it.
void planePositions(Dataset& d, const DatasetSpec& spec) {
  if (spec.positions_from == "bag")
    for (const TraverseSpec* t : {&spec.reference, &spec.query})
      if (t->bag.empty()) fail("{}: positions.from is bag, but this traverse is no bag; give it `bag: FILE.bag`, or "
                               "its positions as a CSV (positions.from: csv)", t->where);
  const bool utm = spec.positions_from == "utm";
  d.reference_xy = utm ? utmRows(d.reference, spec.reference) : lookupRows(d.reference, spec.reference, spec.reference.positions);
  const auto query_xy = utm ? utmRows(d.query, spec.query) : lookupRows(d.query, spec.query, spec.query.positions);
  d.reference_position = pathLength(d.reference_xy);
  for (const auto& q : query_xy) {
    std::size_t best = 0;
    double best_d = INFINITY;
    for (std::size_t r = 0; r < d.reference_xy.size(); ++r) {
      const double dist = std::hypot(d.reference_xy[r].x - q.x, d.reference_xy[r].y - q.y);
      if (dist < best_d) best_d = dist, best = r;
    }
    d.query_position.push_back(d.reference_position[best]);
  }
}

DatasetSpec withBagsUnpacked(const DatasetSpec& given) {
  DatasetSpec spec = given;
  for (TraverseSpec* t : {&spec.reference, &spec.query, &spec.calibration}) unpackBagTraverse(*t, spec);
  return spec;
}

Dataset loadDataset(const DatasetSpec& given) {
  const DatasetSpec spec = withBagsUnpacked(given);
  Dataset d;
  d.name = spec.name;
  d.unit = spec.unit;
  d.unit_note = spec.unit_note;
  d.tolerance = spec.tolerance;
  // The two folders are listed side by side (3,576 frames each on Nordland);
  // the reference's error, if both fail, is the one reported.
  std::tie(d.reference, d.query) = sideBySide([&] { return makeTraverse("reference", spec.reference); },
                                              [&] { return makeTraverse("query", spec.query); });
  // Feature-file traverses: the row count names the frames.
  for (auto* t : {&d.reference, &d.query})
    if (t->names.empty()) {
      if (spec.stride > 1)
        fail("{}: stride applies to image traverses only; subsample the feature file instead", spec.where);
      nameRowsByIndex(*t, static_cast<std::size_t>(readFeatureFile(t->features).rows()));
    }
  applyStride(d.reference, spec.stride);
  applyStride(d.query, spec.stride);

  if (spec.positions_from == "frame_number") {
    d.reference_position = framePositions(d.reference, spec, spec.reference.where);
    d.query_position = framePositions(d.query, spec, spec.query.where);
  } else if (spec.positions_from == "index") {
    for (std::size_t i = 0; i < d.reference.size(); ++i) d.reference_position.push_back(i * spec.scale * spec.stride);
    for (std::size_t i = 0; i < d.query.size(); ++i) d.query_position.push_back(i * spec.scale * spec.stride);
  } else if (spec.positions_from == "csv" || spec.positions_from == "bag" || spec.positions_from == "utm") {
    planePositions(d, spec);
  } else {
    fail("{}: positions.from '{}' is not one of: frame_number, index, csv, bag, utm", spec.where, spec.positions_from);
  }
  // The query's own odometer, where it recorded one: the path length of its odometry poses.
  if (!spec.query.odometry.empty()) d.query_odometry = pathLength(lookupRows(d.query, spec.query, spec.query.odometry));
  return d;
}

}  // namespace advpr
