#include <advpr/atomic_file.hpp>
#include <advpr/error.hpp>
#include <advpr/feature_io.hpp>

#include "data/dataset.hpp"

#include <gtest/gtest.h>

#include <filesystem>

#include <sys/stat.h>

namespace fs = std::filesystem;

namespace {

const fs::path kShared = ADVPR_SHARED_DIR;

advpr::DatasetSpec imageSpec(const fs::path& ref, const fs::path& query, const std::string& glob,
                             const std::string& pattern) {
  advpr::DatasetSpec s;
  s.reference.images = ref;
  s.reference.glob = glob;
  s.query.images = query;
  s.query.glob = glob;
  s.frame_pattern = pattern;
  return s;
}

TEST(Dataset, LoadsCorridorWithFrameCorrespondence) {
  const fs::path dir = kShared / "data" / "corridor";
  if (!fs::exists(dir)) GTEST_SKIP() << "../shared/data/corridor is absent: skipping the real-data test";
  const auto d = advpr::loadDataset(imageSpec(dir / "ref", dir / "query", "*.jpg", "(\\d+)"));
  EXPECT_EQ(d.reference.size(), 111u);
  EXPECT_EQ(d.query.size(), 111u);
  EXPECT_DOUBLE_EQ(d.query_position[57], 57.0);
  EXPECT_EQ(d.trueMatches()[57], 57);
}

TEST(Dataset, LoadsNordlandFrameNumbers) {
  const fs::path dir = kShared / "data" / "nordland64";
  if (!fs::exists(dir)) GTEST_SKIP() << "../shared/data/nordland64 is absent: skipping the real-data test";
  auto spec = imageSpec(dir / "summer", dir / "winter", "*.png", "images-(\\d+)");
  spec.stride = 3;
  const auto d = advpr::loadDataset(spec);
  EXPECT_EQ(d.reference.size(), 1192u);
  EXPECT_DOUBLE_EQ(d.reference_position[0], 10.0);
  EXPECT_DOUBLE_EQ(d.reference_position[1], 40.0) << "distances are original frame numbers";
}

// Three frames of features per traverse in `dir`, positions from r.csv / q.csv
// (written by the caller), and the dataset spec that reads them.
advpr::DatasetSpec csvPositionsDataset(const fs::path& dir, const std::string& reference_csv) {
  fs::create_directories(dir);
  advpr::FeatureMatrix f = advpr::FeatureMatrix::Zero(3, 2);
  advpr::writeNpy(dir / "r.npy", f);
  advpr::writeNpy(dir / "q.npy", f);
  advpr::writeFileAtomic(dir / "r.csv", reference_csv);
  advpr::DatasetSpec s;
  s.reference = {"", "*", dir / "r.npy", dir / "r.csv", "ref"};
  s.query = {"", "*", dir / "q.npy", dir / "q.csv", "query"};
  s.positions_from = "csv";
  return s;
}

TEST(Dataset, PositionsFromCsvUsePathLength) {
  const fs::path dir = fs::temp_directory_path() / "advpr-dataset-csv";
  advpr::DatasetSpec s = csvPositionsDataset(dir, "name,x,y\n0,0,0\n1,3,4\n2,3,10\n");
  advpr::writeFileAtomic(dir / "q.csv", "name,x,y\n0,0,1\n1,3,9\n2,3,4.5\n");
  s.unit = "m";
  const auto d = advpr::loadDataset(s);
  EXPECT_EQ(d.reference_position, (std::vector<double>{0, 5, 11}));
  EXPECT_EQ(d.query_position, (std::vector<double>{0, 11, 5}));
  advpr::writeFileAtomic(dir / "q.csv", "name,x,y\n0,0,1\n");
  EXPECT_THROW(advpr::loadDataset(s), advpr::Error) << "a frame without a position row";
}

// Issue 14: positions that would give silently wrong numbers are errors, and
// a spreadsheet's byte-order mark is simply skipped.
TEST(Dataset, PositionCsvRejectsNonFiniteAndDuplicateRowsAndSkipsABom) {
  const fs::path dir = fs::temp_directory_path() / "advpr-dataset-csv-strict";
  const advpr::DatasetSpec s = csvPositionsDataset(dir, "\xEF\xBB\xBFname,x,y\r\n0,0,0\r\n1,3,4\r\n2,3,10\r\n");
  auto errorWith = [&](const std::string& q) {
    advpr::writeFileAtomic(dir / "q.csv", q);
    try {
      advpr::loadDataset(s);
    } catch (const advpr::Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(errorWith("name,x,y\n0,0,1\n1,3,9\n2,3,4.5\n"), "") << "BOM and CRLF in the reference file";
  for (const char* bad : {"nan", "inf", "-inf"}) {
    const auto e = errorWith(std::string("name,x,y\n0,0,1\n1,") + bad + ",9\n2,3,4.5\n");
    EXPECT_NE(e.find("q.csv:3: x and y must be finite"), std::string::npos) << bad << ": " << e;
  }
  const auto e = errorWith("name,x,y\n0,0,1\n1,3,9\n1,3,4.5\n2,3,4.5\n");
  EXPECT_NE(e.find("q.csv:4: frame '1' is listed twice (first on line 3)"), std::string::npos) << e;
  // Trailing garbage is not a number (stod read "0abc" as 0: issue 28).
  for (const char* bad : {"0abc", "1.5x", "", "3 4", "0x5", "-0X1p3"}) {
    const auto g = errorWith(std::string("name,x,y\n0,0,1\n1,") + bad + ",9\n2,3,4.5\n");
    EXPECT_NE(g.find("q.csv:3: x and y must be numbers"), std::string::npos) << bad << ": " << g;
  }
  EXPECT_EQ(errorWith("name,x,y\n0, 0 ,1\n1,3,9\n2,3,4.5\n"), "") << "spaces around a number";
}

TEST(Dataset, MissingFoldersAndBadPatternsAreClearErrors) {
  try {
    advpr::loadDataset(imageSpec("/no/such/dir", "/no/such/dir", "*.png", "(\\d+)"));
    FAIL();
  } catch (const advpr::Error& e) {
    EXPECT_NE(std::string(e.what()).find("image folder '/no/such/dir' does not exist"), std::string::npos) << e.what();
  }
  advpr::DatasetSpec both;
  both.reference = {"/tmp", "*", "/tmp/x.npy", "", "dataset.reference"};
  EXPECT_THROW(advpr::loadDataset(both), advpr::Error);
}

}  // namespace

TEST(Dataset, MissingOrBrokenImagesNameTheFile) {
  const fs::path dir = fs::temp_directory_path() / "advpr-broken-image";
  fs::create_directories(dir);
  advpr::writeFileAtomic(dir / "0001.png", "this is not a png");
  for (const fs::path& p : {dir / "0001.png", dir / "0002.png"}) {
    try {
      advpr::readImage(p);
      FAIL() << p;
    } catch (const advpr::Error& e) {
      EXPECT_NE(std::string(e.what()).find(p.string()), std::string::npos) << e.what();
    }
  }
}

TEST(Dataset, AFrameThatIsNoRegularFileOrSharesANumberIsRefusedByName) {
  // Issue 41, finding 7: a link loop, a dangling link or a FIFO was dropped (29 of 30 frames used), and two
  // files with one frame number, or a number past 2^53, were accepted.
  const fs::path dir = fs::temp_directory_path() / "advpr-odd-frames";
  fs::remove_all(dir);
  fs::create_directories(dir / "ref");
  for (const char* name : {"frame-1.png", "frame-2.png", "frame-3.png"}) advpr::writeFileAtomic(dir / "ref" / name, "x");
  const auto errorOf = [&](const fs::path& query) {
    try {
      advpr::loadDataset(imageSpec(dir / "ref", query, "*.png", "frame-(\\d+)"));
    } catch (const advpr::Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  auto folder = [&](const std::string& name) {
    fs::create_directories(dir / name);
    for (const char* f : {"frame-1.png", "frame-2.png"}) advpr::writeFileAtomic(dir / name / f, "x");
    return dir / name;
  };
  fs::create_symlink("frame-9.png", folder("loop") / "frame-9.png");  // a link to itself
  EXPECT_NE(errorOf(dir / "loop").find("is a dangling or looping link"), std::string::npos) << errorOf(dir / "loop");
  fs::create_symlink(dir / "nowhere.png", folder("dangling") / "frame-3.png");
  EXPECT_NE(errorOf(dir / "dangling").find("frame-3.png' matches '*.png' but is a dangling"), std::string::npos);
  ASSERT_EQ(::mkfifo((folder("fifo") / "frame-3.png").c_str(), 0600), 0);
  EXPECT_NE(errorOf(dir / "fifo").find("but is a FIFO"), std::string::npos) << errorOf(dir / "fifo");
  fs::create_directories(folder("subfolder") / "frame-3.png");  // a folder named like a frame was skipped
  EXPECT_NE(errorOf(dir / "subfolder").find("frame-3.png' matches '*.png' but is a folder, not a file"),
            std::string::npos) << errorOf(dir / "subfolder");
  advpr::writeFileAtomic(folder("twins") / "frame-01.png", "x");
  EXPECT_NE(errorOf(dir / "twins").find("frames 'frame-01' and 'frame-1' both have frame number 1"), std::string::npos) << errorOf(dir / "twins");
  advpr::writeFileAtomic(folder("huge") / "frame-99999999999999999999.png", "x");
  EXPECT_NE(errorOf(dir / "huge").find("is too large to be a position"), std::string::npos) << errorOf(dir / "huge");
  EXPECT_EQ(errorOf(folder("plain")), "");
  fs::remove_all(dir);
}

TEST(Dataset, FeatureFileRowsMustMatchFrames) {
  const fs::path dir = fs::temp_directory_path() / "advpr-rows";
  fs::create_directories(dir);
  advpr::writeNpy(dir / "r.npy", advpr::FeatureMatrix::Zero(4, 3));
  advpr::writeNpy(dir / "q.npy", advpr::FeatureMatrix::Zero(4, 3));
  advpr::writeFileAtomic(dir / "r.csv", "name,x,y\n0,0,0\n1,1,0\n2,2,0\n");  // 3 positions for 4 rows
  advpr::DatasetSpec s;
  s.reference = {"", "*", dir / "r.npy", dir / "r.csv", "dataset.reference"};
  s.query = {"", "*", dir / "q.npy", dir / "r.csv", "dataset.query"};
  s.positions_from = "csv";
  try {
    advpr::loadDataset(s);
    FAIL();
  } catch (const advpr::Error& e) {
    EXPECT_NE(std::string(e.what()).find("frame '3' has no row"), std::string::npos) << e.what();
  }
}

// Issue 43: the VPR-datasets layout, positions in the names (@UTM_east@UTM_north@...@heading@...@.jpg):
// along-track positions are the path length in metres, headings in radians; a name out of the layout is named.
TEST(Dataset, PositionsFromUtmFileNames) {
  const fs::path dir = fs::temp_directory_path() / "advpr-utm-names";
  fs::remove_all(dir);
  fs::create_directories(dir / "db");
  fs::create_directories(dir / "q");
  const char* db[] = {"@0500000.00@4000000.00@10@S@0@0@p@t@90@0@0@0@0@@", "@0500003.00@4000004.00@10@S@0@0@p@t@@0@0@0@0@@",
                      "@0500003.00@4000014.00@10@S@0@0@p@t@0@0@0@0@0@@"};
  for (const char* name : db) advpr::writeFileAtomic(dir / "db" / (std::string(name) + ".jpg"), "x");
  advpr::writeFileAtomic(dir / "q" / "@0500003.50@4000013.00@10@S@@.jpg", "x");
  advpr::DatasetSpec s = imageSpec(dir / "db", dir / "q", "*.jpg", "");
  s.positions_from = "utm";
  s.unit = "m";
  const advpr::Dataset d = advpr::loadDataset(s);
  EXPECT_EQ(d.reference_position, (std::vector<double>{0.0, 5.0, 15.0}));
  EXPECT_EQ(d.query_position, (std::vector<double>{15.0}));  // nearest reference: the third
  ASSERT_EQ(d.reference_xy.size(), 3u);
  EXPECT_NEAR(d.reference_xy[0].heading, M_PI / 2, 1e-12);
  EXPECT_TRUE(std::isnan(d.reference_xy[1].heading)) << "an empty heading field is no heading";
  advpr::writeFileAtomic(dir / "q" / "frame-7.jpg", "x");
  try {
    advpr::loadDataset(s);
    FAIL() << "a name out of the layout was read";
  } catch (const advpr::Error& e) {
    EXPECT_NE(std::string(e.what()).find("frame-7.jpg' is not named in the @UTM_east@UTM_north@...@ layout"),
              std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

// Issue 43: a header names the columns -- `file` (a file name, frames known by stem) or `name`, and a heading in
// radians; without a header the columns are name,x,y and the rest is left alone.
TEST(Dataset, PositionCsvHeaderNamesFileAndHeadingColumns) {
  auto rows = advpr::parsePositionCsv("file,x,y,heading,t\nimg.0001.png,1,2,0.5,10\n", "p.csv");
  ASSERT_EQ(rows.count("img.0001"), 1u);
  EXPECT_EQ(rows["img.0001"].heading, 0.5);
  rows = advpr::parsePositionCsv("name,x,y\nimg.0001,1,2\n", "p.csv");
  EXPECT_EQ(rows.count("img.0001"), 1u) << "a name keeps its dots";
  EXPECT_TRUE(std::isnan(rows["img.0001"].heading));
  rows = advpr::parsePositionCsv("a,1,2,99\n", "p.csv");
  EXPECT_TRUE(std::isnan(rows["a"].heading)) << "no header: the fourth column is no heading";
  try {
    advpr::parsePositionCsv("name,x,y,heading\na,1,2,north\n", "p.csv");
    FAIL() << "a heading that is no number";
  } catch (const advpr::Error& e) {
    EXPECT_NE(std::string(e.what()).find("p.csv:2: the heading must be a finite number"), std::string::npos) << e.what();
  }
}
