#include <advpr/atomic_file.hpp>
#include <advpr/error.hpp>
#include <advpr/feature_io.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace fs = std::filesystem;

namespace {
fs::path tmp(const std::string& name) { return fs::temp_directory_path() / ("advpr-io-" + name); }
}  // namespace

TEST(FeatureIo, NpyRoundTrip) {
  advpr::FeatureMatrix m(3, 4);
  m << 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12.5;
  advpr::writeNpy(tmp("a.npy"), m);
  EXPECT_EQ(advpr::readNpy(tmp("a.npy")), m);
  // Mapped instead of read: the same values, still there after the file is replaced.
  const advpr::ReadOnlyMatrix mapped = advpr::mapNpy(tmp("a.npy"));
  advpr::writeNpy(tmp("a.npy"), advpr::FeatureMatrix::Zero(2, 2));
  EXPECT_EQ(advpr::FeatureMatrix(mapped.view()), m);
  EXPECT_EQ(mapped.row(2)[3], 12.5f);
}

TEST(FeatureIo, ReadsFloat64AndFortranOrderNpy) {
  // numpy.save(np.array([[1., 2.], [3., 4.], [5., 6.]], order='F')) by hand.
  std::string header = "{'descr': '<f8', 'fortran_order': True, 'shape': (3, 2), }";
  header.append(64 - (10 + header.size() + 1) % 64, ' ');
  header += '\n';
  std::string bytes = std::string("\x93NUMPY\x01\x00", 8) + char(header.size()) + char(0) + header;
  for (double v : {1.0, 3.0, 5.0, 2.0, 4.0, 6.0}) bytes.append(reinterpret_cast<const char*>(&v), 8);
  advpr::writeFileAtomic(tmp("f.npy"), bytes);
  const auto m = advpr::readNpy(tmp("f.npy"));
  ASSERT_EQ(m.rows(), 3);
  EXPECT_FLOAT_EQ(m(0, 1), 2.0f);
  EXPECT_FLOAT_EQ(m(2, 0), 5.0f);
  EXPECT_EQ(advpr::FeatureMatrix(advpr::mapNpy(tmp("f.npy")).view()), m);  // converted, not mapped
}

namespace {
// A version-1 .npy of the float64 values `column_major` (3 x 2, stored in
// Fortran order) under `header`, padded as numpy.save pads it.
std::string npyWithHeader(std::string header, const std::vector<double>& values) {
  header.append(64 - (10 + header.size() + 1) % 64, ' ');
  header += '\n';
  std::string bytes = std::string("\x93NUMPY\x01\x00", 8) + char(header.size()) + char(0) + header;
  for (double v : values) bytes.append(reinterpret_cast<const char*>(&v), 8);
  return bytes;
}
}  // namespace

// Headers NumPy writes or reads (numpy.lib.format parses them with
// ast.literal_eval): any spacing, key order, quotes and trailing commas. The
// compact 'fortran_order':True was read as C order before (issue 28).
TEST(FeatureIo, NpyHeadersFollowNumPysGrammar) {
  const std::vector<double> fortran_values{1.0, 3.0, 5.0, 2.0, 4.0, 6.0};
  for (const std::string header : {
           "{'descr': '<f8', 'fortran_order': True, 'shape': (3, 2), }",  // what numpy.save writes
           "{'descr':'<f8','fortran_order':True,'shape':(3,2)}",         // compact
           "{'shape': (3, 2), 'fortran_order': True, 'descr': '<f8'}",  // any key order
           "{\"descr\": \"<f8\", \"fortran_order\": True, \"shape\": (3, 2,),}",
           "{ 'descr' :\t'<f8' ,\n 'fortran_order' : True , 'shape' : ( 3 , 2 ) , }"}) {
    advpr::writeFileAtomic(tmp("g.npy"), npyWithHeader(header, fortran_values));
    const auto m = advpr::readNpy(tmp("g.npy"));
    ASSERT_EQ(m.rows(), 3) << header;
    EXPECT_FLOAT_EQ(m(0, 1), 2.0f) << header;
    EXPECT_FLOAT_EQ(m(2, 0), 5.0f) << header;
  }
  const std::vector<double> c_values{1.0, 2.0, 3.0, 4.0, 5.0, 6.0};
  advpr::writeFileAtomic(tmp("c.npy"), npyWithHeader("{'descr':'<f8','fortran_order':False,'shape':(3,2)}", c_values));
  EXPECT_FLOAT_EQ(advpr::readNpy(tmp("c.npy"))(0, 1), 2.0f);
  // Refused, each naming what is wrong.
  const std::vector<std::pair<std::string, std::string>> refused{
      {"{'descr': '|O', 'fortran_order': False, 'shape': (3, 2), }", "object dtype"},
      {"{'descr': [('a', '<f4')], 'fortran_order': False, 'shape': (3, 2), }", "structured dtype"},
      {"{'descr': '<f8', 'fortran_order': Yes, 'shape': (3, 2), }", "True or False"},
      {"{'descr': '<f8', 'fortran_order': False, 'shape': (3, 2), 'extra': 1}", "the key 'extra'"},
      {"{'descr': '<f8', 'shape': (3, 2)}", "without 'descr', 'fortran_order' and 'shape'"},
      {"{'descr': '<f8', 'fortran_order': False, 'shape': (3, 2x), }", "in the shape"},
      {"{'descr': '<f8', 'fortran_order': False, 'shape': (3, 2), } trailing", "after the closing"}};
  for (const auto& [header, expected] : refused) {
    advpr::writeFileAtomic(tmp("r.npy"), npyWithHeader(header, c_values));
    try {
      advpr::readNpy(tmp("r.npy"));
      ADD_FAILURE() << "accepted: " << header;
    } catch (const advpr::Error& e) {
      EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
    }
  }
}

TEST(FeatureIo, CsvCellsAreWholeNumbers) {
  EXPECT_EQ(advpr::parseFeatureCsv("1, 2.5 ,3e-2\n4,5,6\n", "ok.csv")(0, 1), 2.5f);
  for (const char* bad : {"1.23abc", "1,,", "0x"}) {
    try {
      advpr::parseFeatureCsv(std::string("1,2,3\n") + bad + ",2,3\n", "bad.csv");
      ADD_FAILURE() << bad << " accepted";
    } catch (const advpr::Error& e) {
      EXPECT_NE(std::string(e.what()).find("bad.csv:2: '"), std::string::npos) << e.what();
    }
  }
}

TEST(FeatureIo, BadFilesGiveClearErrors) {
  advpr::writeFileAtomic(tmp("bad.npy"), "not numpy at all");
  try {
    advpr::readNpy(tmp("bad.npy"));
    FAIL();
  } catch (const advpr::Error& e) {
    EXPECT_NE(std::string(e.what()).find("not a NumPy .npy file"), std::string::npos);
  }
  EXPECT_THROW(advpr::readFeatureFile(tmp("x.txt")), advpr::Error);
  EXPECT_THROW(advpr::readNpy(tmp("missing.npy")), advpr::Error);
  EXPECT_THROW(advpr::mapNpy(tmp("bad.npy")), advpr::Error);
  EXPECT_THROW(advpr::mapNpy(tmp("missing.npy")), advpr::Error);
}

TEST(FeatureIo, CsvWithHeaderAndRaggedRows) {
  advpr::writeFileAtomic(tmp("a.csv"), "f0,f1\n1,2\n3,4\n");
  const auto m = advpr::readFeatureCsv(tmp("a.csv"));
  EXPECT_EQ(m.rows(), 2);
  EXPECT_FLOAT_EQ(m(1, 1), 4.0f);
  advpr::writeFileAtomic(tmp("r.csv"), "1,2\n3\n");
  EXPECT_THROW(advpr::readFeatureCsv(tmp("r.csv")), advpr::Error);
}

TEST(FeatureIo, NonFiniteFeaturesAreNamed) {
  advpr::FeatureMatrix m = advpr::FeatureMatrix::Zero(2, 3);
  m(1, 2) = NAN;
  try {
    advpr::checkFinite(m, "descriptor 'x' on the query traverse");
    FAIL();
  } catch (const advpr::Error& e) {
    EXPECT_NE(std::string(e.what()).find("row 1 column 2"), std::string::npos) << e.what();
  }
}

// readFile reads a file in one piece, and files that do not tell their size
// (/proc) in chunks; an empty file is empty.
TEST(FeatureIo, ReadFileWithAndWithoutAKnownSize) {
  const auto dir = std::filesystem::temp_directory_path() / "advpr_readfile_test";
  std::filesystem::create_directories(dir);
  std::string big(3 * 65536 + 17, 'x');
  big[12345] = '\0';
  advpr::writeFileAtomic(dir / "big.bin", big);
  EXPECT_EQ(advpr::readFile(dir / "big.bin"), big);
  advpr::writeFileAtomic(dir / "empty.bin", "");
  EXPECT_EQ(advpr::readFile(dir / "empty.bin"), "");
  const std::string status = advpr::readFile("/proc/self/status");
  EXPECT_NE(status.find("Name:"), std::string::npos);
  // A folder where a file was expected (a cache or feature path) is named, as
  // readNpy names it too; it used to escape as "basic_string::_M_replace_aux".
  for (auto read : {+[](const std::filesystem::path& p) { advpr::readFile(p); },
                    +[](const std::filesystem::path& p) { advpr::readNpy(p); },
                    +[](const std::filesystem::path& p) { advpr::mapNpy(p); }}) {
    try {
      read(dir);
      ADD_FAILURE() << "reading a folder succeeded";
    } catch (const advpr::Error& e) {
      EXPECT_NE(std::string(e.what()).find("is a folder"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(dir.string()), std::string::npos) << e.what();
    }
  }
  std::filesystem::remove_all(dir);
}
