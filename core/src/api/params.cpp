#include "base/did_you_mean.hpp"
#include <advpr/error.hpp>
#include <advpr/params.hpp>

#include <algorithm>
#include <cmath>

namespace advpr {

const char* toString(ParamType type) { return enumName(type); }

std::string toString(const ParamValue& value) {
  struct Visitor {
    std::string operator()(bool v) const { return v ? "true" : "false"; }
    std::string operator()(std::int64_t v) const { return std::to_string(v); }
    std::string operator()(double v) const { return fmt::format("{}", v); }
    std::string operator()(const std::string& v) const { return v; }
  };
  return std::visit(Visitor{}, value);
}

ParamSpec doubleParam(std::string name, double def, std::optional<double> min,
                      std::optional<double> max, std::string doc) {
  return {std::move(name), ParamType::Double, def, min, max, {}, std::move(doc)};
}
ParamSpec intParam(std::string name, std::int64_t def, std::optional<double> min,
                   std::optional<double> max, std::string doc) {
  return {std::move(name), ParamType::Int, def, min, max, {}, std::move(doc)};
}
ParamSpec boolParam(std::string name, bool def, std::string doc) {
  return {std::move(name), ParamType::Bool, def, {}, {}, {}, std::move(doc)};
}
ParamSpec stringParam(std::string name, std::string def, std::vector<std::string> choices,
                      std::string doc) {
  return {std::move(name), ParamType::String, std::move(def), {}, {}, std::move(choices),
          std::move(doc)};
}

ParamSpec pathParam(std::string name, std::string def, std::string doc) {
  ParamSpec spec = stringParam(std::move(name), std::move(def), {}, std::move(doc));
  spec.is_path = true;
  return spec;
}

namespace {
ParamType typeOf(const ParamValue& v) {
  switch (v.index()) {
    case 0: return ParamType::Bool;
    case 1: return ParamType::Int;
    case 2: return ParamType::Double;
    default: return ParamType::String;
  }
}

std::string rangeText(const ParamSpec& spec) {
  return fmt::format("[{}, {}]", spec.min ? fmt::format("{}", *spec.min) : "-inf",
                     spec.max ? fmt::format("{}", *spec.max) : "inf");
}
// "an integer", "a string" ("must be a integer" read badly).
std::string withArticle(const std::string& noun) {
  return (!noun.empty() && std::string("aeiou").find(noun[0]) != std::string::npos ? "an " : "a ") + noun;
}
}  // namespace

std::optional<std::string> checkParam(const ParamSpec& spec, const ParamValue& value) {
  ParamType got = typeOf(value);
  // An integer literal is a valid double.
  if (got != spec.type && !(spec.type == ParamType::Double && got == ParamType::Int))
    return fmt::format("parameter '{}' must be {}, got {} '{}'", spec.name, withArticle(toString(spec.type)),
                       toString(got), toString(value));
  if (spec.type == ParamType::Int || spec.type == ParamType::Double) {
    double x = got == ParamType::Int ? static_cast<double>(std::get<std::int64_t>(value))
                                     : std::get<double>(value);
    if (!std::isfinite(x)) return fmt::format("parameter '{}' must be finite, got {}", spec.name, x);
    if ((spec.min && x < *spec.min) || (spec.max && x > *spec.max))
      return fmt::format("parameter '{}' = {} is out of range {}", spec.name, x, rangeText(spec));
  }
  if (spec.type == ParamType::String && !spec.choices.empty()) {
    const auto& s = std::get<std::string>(value);
    if (std::find(spec.choices.begin(), spec.choices.end(), s) == spec.choices.end())
      return fmt::format("parameter '{}' = '{}' is not one of: {}", spec.name, s, fmt::join(spec.choices, ", "));
  }
  return std::nullopt;
}

Params Params::resolve(const std::vector<ParamSpec>& specs,
                       const std::map<std::string, ParamValue>& given, const std::string& where) {
  Params out;
  for (const auto& [name, value] : given) {
    const ParamSpec* spec = nullptr;
    for (const auto& s : specs)
      if (s.name == name) spec = &s;
    if (!spec) {
      std::vector<std::string> known;
      for (const auto& s : specs) known.push_back(s.name);
      fail("{}: unknown parameter '{}'{} (known: {})", where, name, didYouMean(name, known),
           known.empty() ? "none" : fmt::format("{}", fmt::join(known, ", ")));
    }
    if (auto problem = checkParam(*spec, value)) fail("{}: {}", where, *problem);
    // Store doubles as doubles even when written as integers.
    if (spec->type == ParamType::Double && value.index() == 1)
      out.values_[name] = static_cast<double>(std::get<std::int64_t>(value));
    else
      out.values_[name] = value;
  }
  for (const auto& s : specs)
    if (!out.values_.count(s.name)) out.values_[s.name] = s.default_value;
  return out;
}

const ParamValue& Params::at(const std::string& name) const {
  auto it = values_.find(name);
  if (it == values_.end()) fail("internal: parameter '{}' was not declared by this plugin", name);
  return it->second;
}

bool Params::getBool(const std::string& name) const { return std::get<bool>(at(name)); }
std::int64_t Params::getInt(const std::string& name) const {
  return std::get<std::int64_t>(at(name));
}
double Params::getDouble(const std::string& name) const {
  const auto& v = at(name);
  return v.index() == 1 ? static_cast<double>(std::get<std::int64_t>(v)) : std::get<double>(v);
}
const std::string& Params::getString(const std::string& name) const {
  return std::get<std::string>(at(name));
}

std::string Params::canonical() const {
  std::string out;
  for (const auto& [name, value] : values_)
    out += fmt::format("{}{}={}", out.empty() ? "" : ";", name, toString(value));
  return out;
}

void Params::outOfRange(const std::string& name, std::int64_t value) {
  fail("parameter '{}' = {} does not fit the plugin's integer type", name, value);
}

}  // namespace advpr
