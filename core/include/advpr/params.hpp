// Plugin parameters: each plugin declares ParamSpecs (type, default, range,
// choices, doc); the kernel validates manifest values against them before a
// plugin is constructed, so plugins receive only well-typed, in-range values.
#pragma once
#include <advpr/enum_names.hpp>
#include <cstdint>
#include <limits>
#include <type_traits>
#include <map>
#include <optional>
#include <string>
#include <variant>
#include <vector>

namespace advpr {

enum class ParamType { Bool, Int, Double, String };
using ParamValue = std::variant<bool, std::int64_t, double, std::string>;

const char* toString(ParamType type);
std::string toString(const ParamValue& value);

struct ParamSpec {
  std::string name;
  ParamType type = ParamType::Double;
  ParamValue default_value = 0.0;
  std::optional<double> min;  // inclusive, numeric types only
  std::optional<double> max;  // inclusive, numeric types only
  std::vector<std::string> choices;  // allowed values, String only
  std::string doc;
  bool is_path = false;  // String only: relative values resolve against the manifest's folder
};

// Convenience constructors used by plugins' spec tables.
ParamSpec doubleParam(std::string name, double def, std::optional<double> min,
                      std::optional<double> max, std::string doc);
ParamSpec intParam(std::string name, std::int64_t def, std::optional<double> min,
                   std::optional<double> max, std::string doc);
ParamSpec boolParam(std::string name, bool def, std::string doc);
ParamSpec stringParam(std::string name, std::string def, std::vector<std::string> choices,
                      std::string doc);
// A file path; in manifests, relative paths are relative to the manifest and ${VAR} expands.
ParamSpec pathParam(std::string name, std::string def, std::string doc);

// Why `value` does not satisfy `spec`, or nothing when it does.
std::optional<std::string> checkParam(const ParamSpec& spec, const ParamValue& value);

class Params {
 public:
  Params() = default;
  // Fills defaults, rejects unknown names and invalid values. `where` prefixes
  // every message (e.g. "experiments/x.yaml:12 attacks[0].params").
  static Params resolve(const std::vector<ParamSpec>& specs,
                        const std::map<std::string, ParamValue>& given, const std::string& where);

  bool getBool(const std::string& name) const;
  std::int64_t getInt(const std::string& name) const;
  double getDouble(const std::string& name) const;
  const std::string& getString(const std::string& name) const;
  // Typed access: p.get<int>("k"), p.get<float>("eps"), p.get<std::string>("mode").
  // An integer that does not fit T is an error, not a silent wrap.
  template <typename T>
  T get(const std::string& name) const {
    if constexpr (std::is_same_v<T, bool>) {
      return getBool(name);
    } else if constexpr (std::is_integral_v<T>) {
      const std::int64_t v = getInt(name);
      if (v < static_cast<std::int64_t>(std::numeric_limits<T>::min()) ||
          (v > 0 && static_cast<std::uint64_t>(v) > static_cast<std::uint64_t>(std::numeric_limits<T>::max())))
        outOfRange(name, v);
      return static_cast<T>(v);
    } else if constexpr (std::is_floating_point_v<T>) {
      return static_cast<T>(getDouble(name));
    } else {
      static_assert(std::is_same_v<T, std::string>, "Params::get<T>: T is bool, an integer, a floating type or std::string");
      return getString(name);
    }
  }
  const std::map<std::string, ParamValue>& values() const { return values_; }
  // Stable text used in cache keys and run records: name=value;...
  std::string canonical() const;

 private:
  const ParamValue& at(const std::string& name) const;
  [[noreturn]] static void outOfRange(const std::string& name, std::int64_t value);
  std::map<std::string, ParamValue> values_;
};

}  // namespace advpr

ADVPR_ENUM_NAMES(ParamType, {ParamType::Bool, "bool"}, {ParamType::Int, "int"}, {ParamType::Double, "double"},
                 {ParamType::String, "string"});
