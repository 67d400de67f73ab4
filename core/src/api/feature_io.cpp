#include <advpr/atomic_file.hpp>
#include <advpr/error.hpp>
#include <advpr/feature_io.hpp>
#include <advpr/large_buffers.hpp>

#include "base/strict_number.hpp"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cctype>
#include <cmath>
#include <cstring>
#include <memory>
#include <type_traits>
#include <regex>
#include <sstream>

namespace advpr {

namespace fs = std::filesystem;

namespace {
template <typename T>
void fillFrom(FeatureMatrix& m, const char* data, bool fortran) {
  const Eigen::Index rows = m.rows(), cols = m.cols();
  if (std::is_same_v<T, float> && !fortran) {  // the cache's own layout: one copy
    std::memcpy(m.data(), data, sizeof(float) * static_cast<std::size_t>(m.size()));
    return;
  }
  for (Eigen::Index r = 0; r < rows; ++r)
    for (Eigen::Index c = 0; c < cols; ++c) {
      T v;
      std::memcpy(&v, data + sizeof(T) * (fortran ? c * rows + r : r * cols + c), sizeof(T));
      m(r, c) = static_cast<float>(v);
    }
}
}  // namespace

namespace {
// A whole file mapped read-only (pages populated up front), or null where it
// cannot be (then the caller reads it, and readFile names what is wrong).
// Cache files are replaced by rename, so a mapping never sees one change.
struct Mapping {
  void* at = nullptr;
  std::size_t size = 0;
  ~Mapping() { ::munmap(at, size); }
  std::string_view bytes() const { return {static_cast<const char*>(at), size}; }
};
std::shared_ptr<const Mapping> mapFile(const fs::path& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  struct stat st {};
  if (fd < 0 || ::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode) || st.st_size == 0) {
    if (fd >= 0) ::close(fd);
    return nullptr;
  }
  const auto size = static_cast<std::size_t>(st.st_size);
  void* at = ::mmap(nullptr, size, PROT_READ, MAP_PRIVATE | MAP_POPULATE, fd, 0);
  ::close(fd);
  if (at == MAP_FAILED) return nullptr;
  auto mapping = std::make_shared<Mapping>();
  mapping->at = at;
  mapping->size = size;
  return mapping;
}
}  // namespace

FeatureMatrix readNpy(const fs::path& path) {
  // Parsed straight from the page cache: no read buffer, one copy.
  const auto mapping = mapFile(path);
  return mapping ? parseNpy(mapping->bytes(), path) : parseNpy(readFile(path), path);
}

ReadOnlyMatrix::ReadOnlyMatrix(FeatureMatrix owned) {
  auto storage = std::make_shared<const FeatureMatrix>(std::move(owned));
  data_ = storage->data();
  rows_ = storage->rows();
  cols_ = storage->cols();
  storage_ = std::move(storage);
}

ReadOnlyMatrix mapNpy(const fs::path& path) {
  const auto mapping = mapFile(path);
  if (!mapping) return ReadOnlyMatrix(parseNpy(readFile(path), path));
  const NpyLayout layout = parseNpyHeader(mapping->bytes(), path);
  if (layout.item != 4 || layout.fortran || layout.data_offset % alignof(float) != 0)
    return ReadOnlyMatrix(parseNpy(mapping->bytes(), path));
  ReadOnlyMatrix out;
  out.data_ = reinterpret_cast<const float*>(mapping->bytes().data() + layout.data_offset);
  out.rows_ = layout.rows;
  out.cols_ = layout.cols;
  out.storage_ = mapping;
  return out;
}

namespace {

struct NpyHeader {
  std::string descr;
  bool fortran_order = false;
  std::vector<long long> shape;
};

// NumPy's header is a Python dict literal that numpy.lib.format reads with
// ast.literal_eval: the keys 'descr', 'fortran_order' and 'shape' exactly, in
// any order, with any whitespace, either quote and optional trailing commas.
// This reads that grammar (not a pattern search, which took
// 'fortran_order':True without a space for False and read the array transposed).
class NpyHeaderReader {
 public:
  NpyHeaderReader(std::string_view text, const fs::path& path) : text_(text), path_(path) {}

  NpyHeader read() {
    NpyHeader h;
    bool descr = false, fortran = false, shape = false;
    expect('{', "a '{'");
    while (!take('}')) {
      const std::string key = quoted();
      expect(':', "':' after a key");
      if (key == "descr") {
        if (peek() == '[') bad("a structured dtype (a list of fields); features must be one float32 or float64 array");
        h.descr = quoted(), descr = true;
      } else if (key == "fortran_order") {
        h.fortran_order = boolean(), fortran = true;
      } else if (key == "shape") {
        h.shape = tuple(), shape = true;
      } else {
        bad(fmt::format("the key '{}' (NumPy writes and reads only 'descr', 'fortran_order' and 'shape')", key));
      }
      if (!take(',')) {
        expect('}', "',' or '}'");
        break;
      }
    }
    skipSpace();
    if (pos_ != text_.size()) bad("text after the closing '}'");
    if (!descr || !fortran || !shape) bad("a dict without 'descr', 'fortran_order' and 'shape'");
    return h;
  }

 private:
  [[noreturn]] void bad(const std::string& what) const {
    fail("'{}': its .npy header is not NumPy's: {} (at character {} of \"{}\"); re-save it with numpy.save",
         path_.string(), what, pos_, std::string(text_.substr(0, 120)));
  }
  void skipSpace() {
    while (pos_ < text_.size() && std::isspace(static_cast<unsigned char>(text_[pos_]))) ++pos_;
  }
  char peek() {
    skipSpace();
    return pos_ < text_.size() ? text_[pos_] : '\0';
  }
  bool take(char c) {
    if (peek() != c) return false;
    ++pos_;
    return true;
  }
  void expect(char c, const char* what) {
    if (!take(c)) bad(fmt::format("expected {}", what));
  }
  std::string quoted() {
    const char quote = peek();
    if (quote != '\'' && quote != '"') bad("expected a quoted string");
    const std::size_t start = ++pos_;
    while (pos_ < text_.size() && text_[pos_] != quote) ++pos_;
    if (pos_ >= text_.size()) bad("an unterminated string");
    return std::string(text_.substr(start, pos_++ - start));
  }
  bool boolean() {
    skipSpace();
    for (const auto& [word, value] : {std::pair<std::string_view, bool>{"True", true}, {"False", false}})
      if (text_.substr(pos_, word.size()) == word) {
        pos_ += word.size();
        return value;
      }
    bad("expected True or False");
  }
  std::vector<long long> tuple() {
    std::vector<long long> out;
    expect('(', "a '(' opening the shape");
    while (!take(')')) {
      skipSpace();
      const std::size_t start = pos_;
      while (pos_ < text_.size() && std::isdigit(static_cast<unsigned char>(text_[pos_]))) ++pos_;
      const std::string digits(text_.substr(start, pos_ - start));
      if (digits.empty() || digits.size() > 12)
        bad(fmt::format("a shape entry '{}' that is not a whole number of sensible size", digits));
      out.push_back(std::stoll(digits));
      if (!take(',')) {
        expect(')', "',' or ')' in the shape");
        break;
      }
    }
    return out;
  }

  std::string_view text_;
  const fs::path& path_;
  std::size_t pos_ = 0;
};

}  // namespace

NpyLayout parseNpyHeader(std::string_view bytes, const fs::path& path) {
  if (bytes.size() < 10 || bytes.compare(0, 6, "\x93NUMPY") != 0)
    fail("'{}' is not a NumPy .npy file (bad magic); save features with numpy.save", path.string());
  const int major = static_cast<unsigned char>(bytes[6]);
  std::size_t header_len, offset;
  if (major == 1) {
    header_len = static_cast<unsigned char>(bytes[8]) | (static_cast<unsigned char>(bytes[9]) << 8);
    offset = 10;
  } else {
    if (bytes.size() < 12) fail("'{}': truncated .npy header", path.string());
    header_len = 0;
    for (int i = 0; i < 4; ++i) header_len |= std::size_t(static_cast<unsigned char>(bytes[8 + i])) << (8 * i);
    offset = 12;
  }
  if (offset + header_len > bytes.size()) fail("'{}': truncated .npy header", path.string());
  const NpyHeader parsed = NpyHeaderReader(bytes.substr(offset, header_len), path).read();
  const std::string& descr = parsed.descr;
  const bool fortran = parsed.fortran_order;
  const std::vector<long long>& shape = parsed.shape;
  if (shape.size() != 2)
    fail("'{}' holds a {}-D array; features must be 2-D (frames x dimensions): reshape to (N, D)",
         path.string(), shape.size());
  std::size_t item;
  if (descr.find('O') != std::string::npos)
    fail("'{}' has object dtype ('{}': pickled Python objects); advpr reads numbers only: save a float array "
         "(numpy.save(path, numpy.asarray(x, dtype=numpy.float32)))", path.string(), descr);
  if (descr == "<f4") item = 4;
  else if (descr == "<f8") item = 8;
  else
    fail("'{}' has dtype '{}'; features must be little-endian float32 or float64 "
         "(array.astype('float32'))", path.string(), descr);
  const std::size_t data_offset = offset + header_len;
  if (shape[0] == 0 || shape[1] == 0)
    fail("'{}' holds an empty ({}, {}) array: a traverse needs at least one frame of at least one dimension",
         path.string(), shape[0], shape[1]);
  // Both factors are below 10^12, so the product fits; compare without overflow.
  const long double need_bytes = static_cast<long double>(shape[0]) * shape[1] * item;
  if (need_bytes > static_cast<long double>(bytes.size() - data_offset))
    fail("'{}' is truncated: shape ({}, {}) needs {:.0f} bytes of data, found {}", path.string(), shape[0], shape[1],
         static_cast<double>(need_bytes), bytes.size() - data_offset);
  return {static_cast<Eigen::Index>(shape[0]), static_cast<Eigen::Index>(shape[1]), item, fortran, data_offset};
}

FeatureMatrix parseNpy(std::string_view bytes, const fs::path& path) {
  const NpyLayout layout = parseNpyHeader(bytes, path);
  FeatureMatrix out(layout.rows, layout.cols);
  prefault(out.data(), sizeof(float) * static_cast<std::size_t>(out.size()));  // before the copy writes it
  if (layout.item == 4) fillFrom<float>(out, bytes.data() + layout.data_offset, layout.fortran);
  else fillFrom<double>(out, bytes.data() + layout.data_offset, layout.fortran);
  return out;
}

void writeNpy(const fs::path& path, const Eigen::Ref<const FeatureMatrix>& m) {
  std::string header = fmt::format("{{'descr': '<f4', 'fortran_order': False, 'shape': ({}, {}), }}",
                                   m.rows(), m.cols());
  const std::size_t total = 10 + header.size() + 1;
  header.append((64 - total % 64) % 64, ' ');
  header += '\n';
  std::string bytes = "\x93NUMPY";
  bytes += '\x01';
  bytes += '\x00';
  bytes += static_cast<char>(header.size() & 0xff);
  bytes += static_cast<char>(header.size() >> 8);
  bytes += header;
  bytes.reserve(bytes.size() + sizeof(float) * static_cast<std::size_t>(m.size()));
  for (Eigen::Index r = 0; r < m.rows(); ++r)  // a Ref's rows may be strided
    bytes.append(reinterpret_cast<const char*>(m.row(r).data()), sizeof(float) * m.cols());
  writeFileAtomic(path, bytes);
}

FeatureMatrix readFeatureCsv(const fs::path& path) { return parseFeatureCsv(readFile(path), path); }

FeatureMatrix parseFeatureCsv(const std::string& text, const fs::path& path) {
  std::stringstream in(withoutBom(text));
  std::vector<std::vector<float>> rows;
  std::string line;
  for (int line_no = 1; std::getline(in, line); ++line_no) {
    if (line.empty() || line[0] == '#') continue;
    std::vector<float> row;
    std::stringstream cells(line);
    bool numeric = true;
    std::string bad;
    for (std::string cell; std::getline(cells, cell, ',');) {
      const auto v = strictFloat(cell);
      if (!v && numeric) numeric = false, bad = cell;
      row.push_back(v.value_or(0.f));
    }
    if (!numeric) {
      if (rows.empty() && line_no == 1) continue;  // header line
      fail("{}:{}: '{}' is not a number (a feature CSV holds numbers only, one row per frame)", path.string(),
           line_no, bad);
    }
    if (!rows.empty() && row.size() != rows.front().size())
      fail("{}:{}: row has {} values, earlier rows have {}", path.string(), line_no, row.size(),
           rows.front().size());
    rows.push_back(std::move(row));
  }
  if (rows.empty()) fail("'{}' holds no feature rows: a traverse needs at least one frame", path.string());
  FeatureMatrix out(rows.size(), rows.front().size());
  for (std::size_t r = 0; r < rows.size(); ++r)
    for (std::size_t c = 0; c < rows[r].size(); ++c) out(r, c) = rows[r][c];
  return out;
}

FeatureMatrix readFeatureFile(const fs::path& path) {
  const auto ext = path.extension();
  if (ext == ".npy") return readNpy(path);
  if (ext == ".csv") return readFeatureCsv(path);
  fail("feature file '{}' must end in .npy or .csv", path.string());
}

void checkFinite(const FeatureMatrix& m, const std::string& what) {
  for (Eigen::Index r = 0; r < m.rows(); ++r)
    for (Eigen::Index c = 0; c < m.cols(); ++c)
      if (!std::isfinite(m(r, c)))
        fail("{}: non-finite value {} at row {} column {}; clean the features (NaN/Inf) or fix "
             "the descriptor",
             what, m(r, c), r, c);
}

}  // namespace advpr
