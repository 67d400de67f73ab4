// The one table of plugin kinds: each PluginKind with its name (plugin.hpp's
// enum names) and its interface, the base class a plugin of that kind
// derives from (as ROS class_loader takes the base class for the kind).
// Code that does something per kind -- build an entry, run its conformance
// checks, bind a Python script -- asks withPluginInterface() for the
// interface and overloads on it, so a new kind is one line here and a
// compile error wherever it is not handled yet.
#pragma once
#include <advpr/attack.hpp>
#include <advpr/defence.hpp>
#include <advpr/descriptor.hpp>
#include <advpr/detector.hpp>
#include <advpr/error.hpp>
#include <advpr/navigator.hpp>
#include <advpr/place_matcher.hpp>
#include <advpr/plugin.hpp>

#include <type_traits>

namespace advpr {

template <typename Interface>
struct InterfaceTag {
  using type = Interface;
};

// f(InterfaceTag<I>{}) for the interface I of `kind`; every branch returns the same type.
template <typename F>
decltype(auto) withPluginInterface(PluginKind kind, F&& f) {
  switch (kind) {
    case PluginKind::Descriptor: return f(InterfaceTag<Descriptor>{});
    case PluginKind::Attack: return f(InterfaceTag<Attack>{});
    case PluginKind::Detector: return f(InterfaceTag<Detector>{});
    case PluginKind::Navigator: return f(InterfaceTag<Navigator>{});
    case PluginKind::Defence: return f(InterfaceTag<Defence>{});
    case PluginKind::Matcher: return f(InterfaceTag<PlaceMatcher>{});
  }
  fail("internal: plugin kind {} is not in advpr/plugin_kinds.hpp", static_cast<int>(kind));
}

// Each interface names its own kind (registrar.add<T>() reads it); the table agrees.
static_assert(Descriptor::kPluginKind == PluginKind::Descriptor && Attack::kPluginKind == PluginKind::Attack &&
              Detector::kPluginKind == PluginKind::Detector && Navigator::kPluginKind == PluginKind::Navigator &&
              Defence::kPluginKind == PluginKind::Defence && PlaceMatcher::kPluginKind == PluginKind::Matcher &&
              kLastPluginKind == PluginKind::Matcher);

// For an `if constexpr` chain over interfaces whose last branch must not be reached.
template <typename>
inline constexpr bool kNoSuchInterface = false;

}  // namespace advpr
