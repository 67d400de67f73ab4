// Internal to libadvpr_core: a manifest section as one table of fields. Each
// field says its key once, with how it is read (the struct's current value
// as the default, bounds checked, the location in errors) and how it is
// written into the resolved manifest, so reading and writing a section
// cannot drift apart. A field may be a section of its own: the tables nest
// as the manifest does (dataset.positions, scenario.odometry, ...).
#pragma once
#include "config/yaml_reader.hpp"

#include <advpr/enum_names.hpp>

#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <type_traits>
#include <vector>

namespace advpr {

template <typename S>
struct Field {
  std::string key;
  std::function<void(YamlReader& r, const std::string& key, S& s)> parse;
  // Writes the value; empty: the key is not part of a resolved run.
  std::function<void(YAML::Emitter& out, const S& s)> emit;
  // Is the key written for this value? Empty: always.
  std::function<bool(const S& s)> written;
};

template <typename S>
struct Section {
  std::vector<Field<S>> fields;
  bool flow = false;                                       // written on one line
  std::string S::*where = nullptr;                         // set to the section's location, when given
  std::function<void(YamlReader& r, S& s)> check;          // checks across fields, after reading them all
};

// Reads every field of `table` from `r` into `s` (strictly: finish() rejects unread keys).
template <typename S>
void parseInto(YamlReader& r, const Section<S>& table, S& s) {
  if (table.where) s.*table.where = r.where();
  for (const auto& f : table.fields) f.parse(r, f.key, s);
  if (table.check) table.check(r, s);
  r.finish();
}

template <typename S>
void emitSection(YAML::Emitter& out, const Section<S>& table, const S& s) {
  if (table.flow) out << YAML::Flow;
  out << YAML::BeginMap;
  for (const auto& f : table.fields) {
    if (!f.emit || (f.written && !f.written(s))) continue;
    out << YAML::Key << f.key << YAML::Value;
    f.emit(out, s);
  }
  out << YAML::EndMap;
}

// Numbers as their shortest round-trip text: 0.1, not yaml-cpp's 0.10000000000000001.
inline std::string shortest(double v) { return fmt::format("{}", v); }
inline void emitNumbers(YAML::Emitter& out, const std::vector<double>& values) {
  out << YAML::Flow << YAML::BeginSeq;
  for (double v : values) out << shortest(v);
  out << YAML::EndSeq;
}

// The builders: one per kind of value.
namespace field {

template <typename S>
Field<S> real(const char* key, double S::*m, double lo, double hi) {
  return {key, [m, lo, hi](YamlReader& r, const std::string& k, S& s) { s.*m = r.getDouble(k, s.*m, lo, hi); },
          [m](YAML::Emitter& out, const S& s) { out << shortest(s.*m); }};
}

template <typename S, typename I>
Field<S> integer(const char* key, I S::*m, std::int64_t lo, std::int64_t hi) {
  return {key,
          [m, lo, hi](YamlReader& r, const std::string& k, S& s) {
            s.*m = static_cast<I>(r.getInt(k, static_cast<std::int64_t>(s.*m), lo, hi));
          },
          [m](YAML::Emitter& out, const S& s) { out << s.*m; }};
}

template <typename S>
Field<S> text(const char* key, std::string S::*m) {
  return {key, [m](YamlReader& r, const std::string& k, S& s) { s.*m = r.getString(k, s.*m); },
          [m](YAML::Emitter& out, const S& s) { out << s.*m; }};
}

// A string that must be one of `choices`.
template <typename S>
Field<S> oneOf(const char* key, std::string S::*m, std::vector<std::string> choices) {
  return {key, [m, choices](YamlReader& r, const std::string& k, S& s) { s.*m = r.getChoice(k, s.*m, choices); },
          [m](YAML::Emitter& out, const S& s) { out << s.*m; }};
}

template <typename S>
Field<S> boolean(const char* key, bool S::*m) {
  return {key, [m](YamlReader& r, const std::string& k, S& s) { s.*m = r.getBool(k, s.*m); },
          [m](YAML::Emitter& out, const S& s) { out << s.*m; }};
}

// A bool written as one of two words (choices[0], choices[1]); `yes` is the one meaning true.
template <typename S>
Field<S> either(const char* key, bool S::*m, std::vector<std::string> choices, std::string yes) {
  const std::string no = choices.at(0) == yes ? choices.at(1) : choices.at(0);
  return {key,
          [m, choices, yes, no](YamlReader& r, const std::string& k, S& s) {
            s.*m = r.getChoice(k, s.*m ? yes : no, choices) == yes;
          },
          [m, yes, no](YAML::Emitter& out, const S& s) { out << (s.*m ? yes : no); }};
}

// An enum by its name table (advpr/enum_names.hpp).
template <typename S, typename E>
Field<S> named(const char* key, E S::*m) {
  return {key, [m](YamlReader& r, const std::string& k, S& s) { s.*m = r.getEnum(k, s.*m); },
          [m](YAML::Emitter& out, const S& s) { out << enumName(s.*m); }};
}

template <typename S>
Field<S> reals(const char* key, std::vector<double> S::*m, double lo, double hi) {
  return {key, [m, lo, hi](YamlReader& r, const std::string& k, S& s) { s.*m = r.getDoubleList(k, s.*m, lo, hi); },
          [m](YAML::Emitter& out, const S& s) { emitNumbers(out, s.*m); }};
}

// A mapping read into a member struct by its own table.
template <typename S, typename T>
Field<S> section(const char* key, T S::*m, const Section<T>& table) {
  return {key,
          [m, &table](YamlReader& r, const std::string& k, S& s) {
            YamlReader child = r.child(k);
            parseInto(child, table, s.*m);
          },
          [m, &table](YAML::Emitter& out, const S& s) { emitSection(out, table, s.*m); }};
}

// A mapping whose keys are more fields of the same struct (dataset.positions).
template <typename S>
Field<S> group(const char* key, const Section<S>& table) {
  return {key,
          [&table](YamlReader& r, const std::string& k, S& s) {
            YamlReader child = r.child(k);
            parseInto(child, table, s);
          },
          [&table](YAML::Emitter& out, const S& s) { emitSection(out, table, s); }};
}

}  // namespace field

}  // namespace advpr
