// Issue 14, "unclear errors": malformed inputs give an advpr::Error that names
// the file, the problem and the fix -- never bad_alloc, stoll, a raw OpenCV
// assertion or errno text.
#include <advpr/atomic_file.hpp>
#include <advpr/descriptor.hpp>
#include <advpr/error.hpp>
#include <advpr/feature_io.hpp>

#include "plugin/plugin_use.hpp"
#include "plugin/registry.hpp"
#include "run/experiment.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

namespace fs = std::filesystem;

namespace {

fs::path scratch() {
  const fs::path dir = fs::temp_directory_path() / "advpr-errors-test";
  fs::create_directories(dir);
  return dir;
}

template <typename F>
std::string errorOf(F&& f) {
  try {
    f();
  } catch (const advpr::Error& e) {
    return e.what();
  } catch (const std::exception& e) {
    return std::string("NOT AN advpr::Error: ") + e.what();
  }
  return "";
}

// A version-1 .npy file with this header dictionary and `data` bytes.
void writeRawNpy(const fs::path& path, const std::string& dict, const std::string& data) {
  std::string header = dict;
  header.append((64 - (10 + header.size() + 1) % 64) % 64, ' ');
  header += '\n';
  std::string bytes = "\x93NUMPY\x01";
  bytes += '\0';
  bytes += static_cast<char>(header.size() & 0xff);
  bytes += static_cast<char>(header.size() >> 8);
  advpr::writeFileAtomic(path, bytes + header + data);
}

TEST(Errors, MalformedNpyHeadersNameTheFile) {
  const fs::path f = scratch() / "bad.npy";
  const char* cases[][2] = {
      {"{'descr': '<f4', 'fortran_order': False, 'shape': (abc, 3), }", "not a whole number"},
      {"{'descr': '<f4', 'fortran_order': False, 'shape': (99999999999999999999, 2), }", "not a whole number"},
      {"{'descr': '<f4', 'fortran_order': False, 'shape': (900000000000, 900000000000), }", "is truncated"},
      {"{'descr': '<f4', 'fortran_order': False, 'shape': (0, 5), }", "empty (0, 5) array"},
      {"{'descr': '<i4', 'fortran_order': False, 'shape': (1, 1), }", "float32 or float64"},
      // Found by fuzzing: a 1-D shape read past the shape vector.
      {"{'descr': '<f8', 'fortran_order': True, 'shape': ( 3), }", "holds a 1-D array"},
  };
  for (const auto& c : cases) {
    writeRawNpy(f, c[0], std::string(16, '\0'));
    const auto e = errorOf([&] { advpr::readNpy(f); });
    EXPECT_NE(e.find(f.string()), std::string::npos) << c[0] << " -> " << e;
    EXPECT_NE(e.find(c[1]), std::string::npos) << c[0] << " -> " << e;
  }
  advpr::writeFileAtomic(scratch() / "empty.csv", "a,b\n");
  EXPECT_NE(errorOf([&] { advpr::readFeatureFile(scratch() / "empty.csv"); }).find("empty.csv' holds no feature rows"),
            std::string::npos);
}

std::uint32_t crc32(const std::string& bytes) {
  std::uint32_t c = 0xffffffffu;
  for (unsigned char b : bytes) {
    c ^= b;
    for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xedb88320u & (0u - (c & 1u)));
  }
  return ~c;
}

std::string be32(std::uint32_t v) {
  return {static_cast<char>(v >> 24), static_cast<char>(v >> 16), static_cast<char>(v >> 8), static_cast<char>(v)};
}

TEST(Errors, AGigapixelPngHeaderIsRefusedByName) {
  // A PNG whose header declares 60000 x 60000 pixels (3.6 gigapixels).
  const std::string ihdr = "IHDR" + be32(60000) + be32(60000) + std::string("\x08\x02\x00\x00\x00", 5);
  const std::string idat = "IDAT" + std::string("\x78\x9c\x03\x00\x00\x00\x00\x01", 8);
  const std::string png = std::string("\x89PNG\r\n\x1a\n", 8) + be32(13) + ihdr + be32(crc32(ihdr)) + be32(8) + idat +
                          be32(crc32(idat)) + be32(0) + "IEND" + be32(crc32("IEND"));
  const fs::path f = scratch() / "huge.png";
  advpr::writeFileAtomic(f, png);
  const auto e = errorOf([&] { advpr::readImage(f); });
  EXPECT_NE(e.find("huge.png"), std::string::npos) << e;
  EXPECT_NE(e.find("declares 60000x60000 = 3600000000 pixels, over the budget"), std::string::npos) << e;  // before decoding
  // Past a raised budget OpenCV's own limit (2^30 pixels) still refuses it by name.
  const advpr::ImagePixelBudget raised(4'000'000'000ULL);
  const auto opencv = errorOf([&] { advpr::readImage(f); });
  EXPECT_NE(opencv.find("resize or re-encode"), std::string::npos) << opencv;
}

TEST(Errors, ATruncatedPluginLibrarySaysSo) {
  const fs::path good = fs::path(ADVPR_FIXTURE_DIR) / "libduplicate_a.so";
  const fs::path cut = scratch() / "libtruncated.so";
  std::ifstream in(good, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), {});
  advpr::writeFileAtomic(cut, bytes.substr(0, 700));
  advpr::Registry registry;
  const auto e = errorOf([&] { registry.loadLibrary(cut); });
  EXPECT_NE(e.find("libtruncated.so"), std::string::npos) << e;
  EXPECT_NE(e.find("the file is truncated or not a shared library"), std::string::npos) << e;
}

// Issue 28: a library of another architecture was "Bad file descriptor"; one that cannot be read "no ELF header".
TEST(Errors, APluginLibraryOfAnotherArchitectureIsNamedAsSuch) {
  const fs::path good = fs::path(ADVPR_FIXTURE_DIR) / "libduplicate_a.so";
  std::ifstream in(good, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), {});
  bytes[18] = static_cast<char>(183);  // e_machine = EM_AARCH64, little-endian
  bytes[19] = 0;
  const fs::path arm = scratch() / "libarm64.so";
  advpr::writeFileAtomic(arm, bytes);
  advpr::Registry registry;
  const auto e = errorOf([&] { registry.loadLibrary(arm); });
  EXPECT_NE(e.find("libarm64.so': it is built for aarch64 (64-bit ARM), this advpr runs on x86-64"), std::string::npos)
      << e;
}

TEST(Errors, AnUnreadablePluginLibrarySaysWhy) {
  if (::geteuid() == 0) GTEST_SKIP() << "root reads any file: the permission case needs another user";
  const fs::path locked = scratch() / "liblocked.so";
  fs::copy_file(fs::path(ADVPR_FIXTURE_DIR) / "libduplicate_a.so", locked, fs::copy_options::overwrite_existing);
  fs::permissions(locked, fs::perms::none);
  advpr::Registry registry;
  const auto e = errorOf([&] { registry.loadLibrary(locked); });
  fs::permissions(locked, fs::perms::owner_all);
  EXPECT_NE(e.find("it cannot be read (Permission denied)"), std::string::npos) << e;
}

TEST(Errors, AnOutputPathThatIsAFileIsNamed) {
  const fs::path f = scratch() / "not-a-folder";
  advpr::writeFileAtomic(f, "x");
  const auto e = errorOf([&] { advpr::writeFileAtomic(f / "record.json", "{}"); });
  EXPECT_NE(e.find("not-a-folder' exists but is a file"), std::string::npos) << e;
}

// NaN features and a dimension mismatch name the file they came from.
TEST(Errors, BadFeatureFilesAreNamedInARun) {
  const fs::path dir = scratch() / "features";
  fs::create_directories(dir);
  advpr::FeatureMatrix ref = test_support::randomMatrix(6, 4, 1), query = test_support::randomMatrix(6, 4, 2);
  query(3, 2) = NAN;
  advpr::writeNpy(dir / "ref.npy", ref);
  advpr::writeNpy(dir / "query.npy", query);
  advpr::writeFileAtomic(dir / "m.yaml",
                         "name: bad-features\ntrials: 1\nreport: false\noutput: " + (dir / "out").string() +
                             "\ncache_dir: " + (dir / "cache").string() +
                             "\ndataset:\n  reference: {features: ref.npy}\n  query: {features: query.npy}\n"
                             "  positions: {from: index}\ndescriptors: [{plugin: precomputed}]\n"
                             "attacks: {list: [{plugin: flat}]}\nmethods: [{name: b, navigator: {plugin: fixed}}]\n");
  advpr::Registry registry;
  advpr::RunOptions options;
  auto e = errorOf([&] { advpr::runManifestFile(dir / "m.yaml", registry, options); });
  EXPECT_NE(e.find("query.npy"), std::string::npos) << e;
  EXPECT_NE(e.find("row 3 column 2"), std::string::npos) << e;
  advpr::writeNpy(dir / "query.npy", test_support::randomMatrix(6, 5, 2));
  e = errorOf([&] { advpr::runManifestFile(dir / "m.yaml", registry, options); });
  EXPECT_NE(e.find("query.npy"), std::string::npos) << e;
  EXPECT_NE(e.find("ref.npy' have 4"), std::string::npos) << "both files are named: " << e;
}

}  // namespace

namespace {
TEST(Errors, AMisspelledPluginNameGetsASuggestion) {
  advpr::Registry registry;
  registry.loadDefault();
  advpr::PluginUse use;
  use.plugin = "thumbnial";
  use.where = "m.yaml:3";
  const auto e = errorOf([&] { advpr::resolvePluginParams(registry, advpr::PluginKind::Descriptor, use); });
  EXPECT_NE(e.find("no descriptor plugin named 'thumbnial' is loaded; did you mean 'thumbnail'?"), std::string::npos)
      << e;
}
}  // namespace
