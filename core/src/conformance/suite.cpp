// The suite: each check in a child process, violations grouped, the kind's contract chosen.
#include <advpr/process.hpp>
#include <advpr/plugin_kinds.hpp>

#include "conformance/common.hpp"

#include "plugin/call_guard.hpp"

#include <iostream>

#include <sys/wait.h>
#include <unistd.h>

namespace advpr::conformance {

namespace {

// Runs `check` in a child process, so that a crash (a signal) or an escaping
// exception fails that check alone and the others still run.
Violations isolated(const LoadedPlugin& p, const char* check, const std::function<Violations()>& fn) {
  int fds[2];
  if (pipe(fds) != 0) return fn();  // no pipe: run in-process
  std::cout.flush();
  std::cerr.flush();
  const pid_t child = fork();
  if (child < 0) {
    close(fds[0]);
    close(fds[1]);
    return fn();
  }
  if (child == 0) {
    adoptForkedChild();  // advpr's own child: a Python plugin's calls here are advpr's
    close(fds[0]);
    // A fatal signal in the check names the plugin (the crash handlers print it) before the parent reports it.
    const std::string library = p.library.string();
    PluginCall call;
    call.kind = toString(p.info.kind);
    call.plugin = p.info.name.c_str();
    call.library = library.c_str();
    call.what = "conformance checks";
    PluginCallScope scope(call);
    std::string out;
    try {
      for (const auto& line : fn()) out += line + "\n";
    } catch (const std::exception& e) {
      out += fmt::format("{}: the {} check threw: {}\n", p.info.name, check, e.what());
    }
    for (std::size_t at = 0; at < out.size();) {
      const ssize_t n = write(fds[1], out.data() + at, out.size() - at);
      if (n <= 0) break;
      at += static_cast<std::size_t>(n);
    }
    close(fds[1]);
    _exit(0);
  }
  close(fds[1]);
  std::string text;
  char buf[4096];
  for (ssize_t n; (n = read(fds[0], buf, sizeof buf)) > 0;) text.append(buf, static_cast<std::size_t>(n));
  close(fds[0]);
  int status = 0;
  waitpid(child, &status, 0);
  Violations v;
  for (std::size_t begin = 0, end; (end = text.find('\n', begin)) != std::string::npos; begin = end + 1)
    v.push_back(text.substr(begin, end - begin));
  if (WIFSIGNALED(status))
    v.push_back(fmt::format("{}: the {} check crashed ({}) in {}", p.info.name, check, strsignal(WTERMSIG(status)),
                            p.library.string()));
  else if (WIFEXITED(status) && WEXITSTATUS(status) != 0)
    v.push_back(fmt::format("{}: the {} check exited with status {}", p.info.name, check, WEXITSTATUS(status)));
  return v;
}

// One line per violated property: messages that differ only in their numbers
// (the step, the pass) are one property, printed once with how often it held.
Violations grouped(const Violations& all) {
  std::vector<std::string> shapes;
  std::map<std::string, std::pair<std::string, int>> first_and_count;
  for (const auto& line : all) {
    std::string shape;
    for (std::size_t i = 0; i < line.size(); ++i) {
      if (!std::isdigit(static_cast<unsigned char>(line[i]))) shape += line[i];
      else if (shape.empty() || shape.back() != '#') shape += '#';
    }
    auto [it, added] = first_and_count.try_emplace(shape, line, 0);
    if (added) shapes.push_back(shape);
    ++it->second.second;
  }
  Violations out;
  for (const auto& shape : shapes) {
    const auto& [line, count] = first_and_count[shape];
    out.push_back(count == 1 ? line : fmt::format("{} -- {} times in all", line, count));
  }
  return out;
}

}  // namespace

Violations checkPlugin(const LoadedPlugin& p) {
  Violations v = isolated(p, "parameters", [&] { return checkParameters(p); });
  if (p.info.kind == PluginKind::Detector) {
    // Each of a detector's checks on its own: one that crashes in detect() is still checked for the rest.
    for (const auto& part : {isolated(p, "detector fit", [&] { return checkDetectorFit(p); }),
                             isolated(p, "detector clone-determinism", [&] { return checkDetectorClones(p); }),
                             isolated(p, "detector ground-truth", [&] { return checkDetectorLabel(p); })})
      v.insert(v.end(), part.begin(), part.end());
    return grouped(v);
  }
  const Violations kind = isolated(p, toString(p.info.kind), [&]() -> Violations {
    return withPluginInterface(p.info.kind, [&](auto tag) -> Violations {
      using Interface = typename decltype(tag)::type;
      if constexpr (std::is_same_v<Interface, Attack>) return checkAttack(p);
      else if constexpr (std::is_same_v<Interface, Detector>) return checkDetector(p);
      else if constexpr (std::is_same_v<Interface, Navigator>) return checkNavigator(p);
      else if constexpr (std::is_same_v<Interface, Descriptor>) return checkDescriptor(p);
      else if constexpr (std::is_same_v<Interface, Defence>) return checkDefence(p);
      else if constexpr (std::is_same_v<Interface, PlaceMatcher>) return checkMatcher(p);
      else static_assert(kNoSuchInterface<Interface>, "a plugin kind without conformance checks");
    });
  });
  v.insert(v.end(), kind.begin(), kind.end());
  return grouped(v);
}

}  // namespace advpr::conformance
