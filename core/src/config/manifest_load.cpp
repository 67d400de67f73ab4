// Loading a manifest: its base files merged under it, strict YAML checks
// (duplicate keys, unterminated quotes), key=value overrides, ${VAR} expansion.
#include <advpr/atomic_file.hpp>
#include <advpr/interrupt.hpp>

#include "config/manifest.hpp"

#include "base/file_kind.hpp"
#include "config/manifest_sections.hpp"
#include "config/manifest_yaml.hpp"
#include "config/yaml_reader.hpp"

#include <cstdlib>
#include <regex>

namespace advpr {

namespace fs = std::filesystem;

std::string expandEnv(const std::string& text, const std::string& where) {
  static const std::regex var(R"(\$\{([A-Za-z_][A-Za-z0-9_]*)(:-([^}]*))?\})");
  std::string out;
  auto begin = std::sregex_iterator(text.begin(), text.end(), var);
  std::size_t last = 0;
  for (auto it = begin; it != std::sregex_iterator(); ++it) {
    const auto& m = *it;
    out += text.substr(last, m.position() - last);
    const char* value = std::getenv(m[1].str().c_str());
    if (!(value && *value) && !m[2].matched)  // it read as "" (an image folder '/reference')
      fail("{}{}'{}' uses ${{{}}}, which is not set; export {}=..., or give it a default: ${{{}:-...}}",
           where, where.empty() ? "" : ": ", text, m[1].str(), m[1].str(), m[1].str());
    out += (value && *value) ? std::string(value) : m[3].str();
    last = m.position() + m.length();
  }
  return out + text.substr(last);
}

namespace {

// A manifest is a few hundred values; these bound what a hostile or broken
// file costs before its error (a "billion laughs" of aliases repeating lists
// of lists, a generated 25 MB list). Raise them with the environment variables.
std::size_t limitFromEnv(const char* name, std::size_t fallback) {
  const char* v = std::getenv(name);
  if (!v || !*v) return fallback;
  const std::string text(v);
  if (text.find_first_not_of("0123456789") != std::string::npos || text.size() > 15)
    fail("{}='{}' must be a whole number", name, text);
  return static_cast<std::size_t>(std::stoull(text));
}
std::size_t maxManifestBytes() { return limitFromEnv("ADVPR_MAX_MANIFEST_BYTES", 4u << 20); }
std::size_t maxManifestValues() { return limitFromEnv("ADVPR_MAX_MANIFEST_VALUES", 200000); }

// The first byte that is not UTF-8 (a Latin-1 "é" passed validate, then the
// record's JSON failed with "invalid UTF-8 byte"), as line and column; none: valid.
void checkUtf8(const std::string& text, const std::string& where) {
  int line = 1, column = 1;
  for (std::size_t i = 0; i < text.size();) {
    const auto c = static_cast<unsigned char>(text[i]);
    const int extra = c < 0x80 ? 0 : (c >> 5) == 0x6 ? 1 : (c >> 4) == 0xE ? 2 : (c >> 3) == 0x1E ? 3 : -1;
    bool ok = extra >= 0 && i + static_cast<std::size_t>(extra) < text.size() + (extra == 0 ? 1 : 0);
    for (int k = 1; ok && k <= extra; ++k) ok = (static_cast<unsigned char>(text[i + k]) >> 6) == 0x2;
    if (ok && extra == 1) ok = c >= 0xC2;  // no overlong two-byte forms
    if (!ok)
      fail("{}:{}:{}: byte 0x{:02X} is not UTF-8 (save the file as UTF-8; a Latin-1 or Windows-1252 text editor "
           "writes such bytes for accented letters)", where, line, column, c);
    if (c == '\n') ++line, column = 1;
    else ++column;
    i += static_cast<std::size_t>(extra) + 1;
  }
}

// Rebinds `cur` to the child `part` (a key, a list index, or the `name` of a
// list item), creating mappings as needed.
YAML::Node descend(YAML::Node cur, const std::string& part, const std::string& override_text) {
  if (cur.IsSequence()) {
    for (std::size_t i = 0; i < cur.size(); ++i)
      if (std::to_string(i) == part || (cur[i].IsMap() && cur[i]["name"] && cur[i]["name"].Scalar() == part))
        return cur[i];
    fail("override '{}': no list item '{}' (use an index or an item's name)", override_text, part);
  }
  if (cur.IsScalar()) fail("override '{}': '{}' is inside a scalar value", override_text, part);
  return cur[part];
}

// Where yaml-cpp is lenient, a manifest must not be: a key written twice in
// one mapping (yaml-cpp keeps the first) and a quoted string never closed
// (yaml-cpp reads to the end of the file) are errors.
struct StrictWalk {
  const std::string& text;
  const fs::path& file;
  std::vector<YAML::Node> ancestors;
  std::size_t values = 0, limit = maxManifestValues();
};

void checkStrictYaml(const YAML::Node& node, StrictWalk& walk) {
  const std::string& text = walk.text;
  const fs::path& file = walk.file;
  std::vector<YAML::Node>& ancestors = walk.ancestors;
  // Every value counted as often as aliases repeat it: what later walks (merging, parsing) will visit.
  if (++walk.values > walk.limit)
    fail("{}: holds more than {} values once its YAML aliases are expanded (a manifest has a few hundred; aliases "
         "repeating lists of lists grow exponentially); set ADVPR_MAX_MANIFEST_VALUES to allow more",
         file.string(), walk.limit);
  if (walk.values % 4096 == 0) checkInterrupt();  // SIGINT/SIGTERM honoured while a large file is checked
  if (node.IsMap() || node.IsSequence()) {
    // An alias can point at a mapping that contains it: a cycle every later
    // walk (merging, parsing) would follow forever.
    for (const auto& a : ancestors)
      if (a.is(node))
        fail("{}:{}: a YAML alias refers to a mapping or list that contains it (a cycle); copy the values instead",
             file.string(), node.Mark().line + 1);
    if (ancestors.size() >= 64) fail("{}:{}: the YAML nests more than 64 levels deep", file.string(), node.Mark().line + 1);
  }
  struct Push {
    std::vector<YAML::Node>& stack;
    Push(std::vector<YAML::Node>& s, const YAML::Node& n) : stack(s) { stack.push_back(n); }
    ~Push() { stack.pop_back(); }
  } push(ancestors, node);
  if (node.IsMap()) {
    std::map<std::string, int> seen;
    for (const auto& kv : node) {
      const int line = kv.first.Mark().line + 1;
      if (!kv.first.IsScalar() || kv.first.Scalar().empty())
        fail("{}:{}: a mapping key is empty or not a plain name; write `name: value`", file.string(), line);
      const std::string key = kv.first.Scalar();
      if (auto [it, fresh] = seen.emplace(key, line); !fresh)
        fail("{}:{}: key '{}' appears twice in one mapping (first on line {}); keep one", file.string(), line, key,
             it->second);
      checkStrictYaml(kv.first, walk);
      checkStrictYaml(kv.second, walk);
    }
  } else if (node.IsSequence()) {
    for (const auto& item : node) checkStrictYaml(item, walk);
  } else if (node.IsScalar() && node.Tag() == "!") {
    // A quoted scalar: its closing quote must exist before the end of the file.
    const auto at = static_cast<std::size_t>(std::max(0, node.Mark().pos));
    if (at >= text.size() || (text[at] != '"' && text[at] != '\'')) return;
    const char quote = text[at];
    for (std::size_t i = at + 1; i < text.size(); ++i) {
      if (quote == '"' && text[i] == '\\') {
        ++i;
      } else if (text[i] == quote) {
        if (quote == '\'' && i + 1 < text.size() && text[i + 1] == '\'') ++i;  // '' is an escaped quote
        else return;
      }
    }
    fail("{}:{}: a quoted string opened here is never closed; add the closing {}", file.string(),
         node.Mark().line + 1, quote);
  }
}

void applyOverride(YAML::Node& root, const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0)
    fail("override '{}' must look like key.path=value (e.g. trials=10)", text);
  const std::string path = text.substr(0, eq);
  // `trials=` parsed as null and the default stood in (100 trials; output= wrote to results/<name>).
  if (text.find_first_not_of(" \t", eq + 1) == std::string::npos)
    fail("override '{}' gives '{}' no value; write {}=VALUE, or leave the override out to keep the manifest's", text,
         path, path);
  YAML::Node value;
  try {
    value = YAML::Load(text.substr(eq + 1));
  } catch (const YAML::Exception& e) {
    fail("override '{}': value is not valid YAML ({})", text, e.msg);
  }
  const std::string value_text = text.substr(eq + 1);
  checkUtf8(value_text, "command-line override '" + path + "'");
  const fs::path where = "command-line override '" + text + "'";
  StrictWalk walk{value_text, where, {}};
  checkStrictYaml(value, walk);
  addYamlSource(value, text, {}, true);
  std::vector<std::string> parts;
  std::stringstream ss(path);
  for (std::string part; std::getline(ss, part, '.');) parts.push_back(part);
  YAML::Node cur = root;
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    YAML::Node next = descend(cur, parts[i], text);
    cur.reset(next);
  }
  if (cur.IsSequence()) {
    YAML::Node item = descend(cur, parts.back(), text);
    item = value;
  } else {
    cur[parts.back()] = value;
  }
}

// `over` laid on `base`: mappings merge key by key, anything else replaces.
// Values are shared, not cloned, so each keeps its source (file and line) for
// error messages and for resolving the relative paths it holds.
YAML::Node deepMerge(const YAML::Node& base, const YAML::Node& over) {
  if (!base.IsMap() || !over.IsMap()) return over;
  YAML::Node out(YAML::NodeType::Map);
  for (const auto& kv : base) out[kv.first.Scalar()] = kv.second;
  for (const auto& kv : over) {
    const std::string key = kv.first.Scalar();
    const YAML::Node& merged = out;
    out[key] = merged[key].IsDefined() ? deepMerge(merged[key], kv.second) : kv.second;
  }
  return out;
}

// yaml-cpp recurses once per level of nesting and reports a file nested
// thousands deep as "bad file": refuse it first, naming where it went too deep.
constexpr int kMaxNesting = 64;
void checkNesting(const std::string& text, const fs::path& file) {
  int flow = 0, line = 1, column = 0;
  char quote = 0;
  bool comment = false;
  for (char ch : text) {
    ++column;
    if (ch == '\n') {
      ++line, column = 0, comment = false;
      if (quote == '\'') quote = 0;  // (a multi-line single-quoted scalar is rare in manifests; a miss costs nothing)
      continue;
    }
    if (comment) continue;
    if (quote) {
      if (ch == quote) quote = 0;
      continue;
    }
    if (ch == '"' || ch == '\'') quote = ch;
    else if (ch == '#') comment = true;
    else if (ch == '[' || ch == '{') {
      if (++flow > kMaxNesting)
        fail("{}:{}:{}: nested more than {} levels deep ('[' and '{{'); a manifest needs a handful -- is this the "
             "file you meant?", file.string(), line, column, kMaxNesting);
    } else if ((ch == ']' || ch == '}') && flow > 0) {
      --flow;
    }
  }
  // Block nesting: an indentation of more than kMaxNesting levels of two spaces.
  std::size_t start = 0;
  for (int n = 1; start < text.size(); ++n) {
    const std::size_t end = text.find('\n', start);
    const std::size_t indent = text.find_first_not_of(' ', start) - start;
    if (indent > 2 * static_cast<std::size_t>(kMaxNesting) && indent < (end == std::string::npos ? text.size() : end) - start)
      fail("{}:{}: indented {} spaces, more than {} levels of nesting; a manifest needs a handful -- is this the file "
           "you meant?", file.string(), n, indent, kMaxNesting);
    if (end == std::string::npos) break;
    start = end + 1;
  }
}

YAML::Node loadYamlFile(const fs::path& file, int depth) {
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) fail("manifest '{}' {}", file.string(), notARegularFile(file));
  if (depth > 8) fail("{}: 'base' manifests nest more than 8 deep (a cycle?)", file.string());
  YAML::Node root;
  try {
    const std::size_t size = fs::file_size(file, ec), limit = maxManifestBytes();
    if (!ec && size > limit)
      fail("{}: {} bytes, more than a manifest's limit of {} (a manifest is a few kilobytes; put large lists "
           "in a data file); set ADVPR_MAX_MANIFEST_BYTES to allow more", file.string(), size, limit);
    const std::string text = readFile(file);
    checkUtf8(text, file.string());
    checkNesting(text, file);
    checkInterrupt();
    root = YAML::Load(text);
    StrictWalk walk{text, file, {}};
    checkStrictYaml(root, walk);
  } catch (const YAML::Exception& e) {
    fail("{}:{}:{}: YAML syntax error: {}", file.string(), e.mark.line + 1, e.mark.column + 1, e.msg);
  }
  if (!root.IsMap()) fail("{}: a manifest must be a YAML mapping (key: value lines)", file.string());
  addYamlSource(root, file.string(), file.has_parent_path() ? file.parent_path() : fs::path("."), false);
  if (YAML::Node bases = static_cast<const YAML::Node&>(root)["base"]) {
    // Shared settings: the base files' keys (later bases win), then this file's.
    // A relative path resolves against the folder of the file that wrote it.
    std::vector<std::string> list;
    if (bases.IsScalar()) list.push_back(bases.Scalar());
    else if (bases.IsSequence())
      for (const auto& b : bases) {
        if (!b.IsScalar()) fail("{}: each 'base' entry must be a file name", locationOf(b, file));
        list.push_back(b.Scalar());
      }
    else fail("{}: 'base' must be a file name or a list of them", locationOf(bases, file));
    YAML::Node merged(YAML::NodeType::Map);
    for (const auto& b : list) merged = deepMerge(merged, loadYamlFile(resolvePath(b, file.parent_path()), depth + 1));
    root.remove("base");
    root = deepMerge(merged, root);
  }
  return root;
}

}  // namespace

YAML::Node loadManifestYaml(const fs::path& file, const std::vector<std::string>& overrides) {
  clearYamlSources();
  YAML::Node root = loadYamlFile(file, 0);
  for (const auto& o : overrides) applyOverride(root, o);
  return root;
}

}  // namespace advpr
