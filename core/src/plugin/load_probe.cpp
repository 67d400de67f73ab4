#include "plugin/load_probe.hpp"

#include <advpr/error.hpp>
#include <advpr/process.hpp>

#include <fmt/format.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstdlib>
#include <sstream>
#include <utility>
#include <vector>

namespace advpr {

namespace fs = std::filesystem;

namespace {

bool underMpi() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMI_RANK", "PMIX_RANK", "MPI_LOCALRANKID"})
    if (std::getenv(v)) return true;
  return false;
}

std::string signalName(int sig) {
  switch (sig) {
    case SIGSEGV: return "SIGSEGV";
    case SIGBUS: return "SIGBUS";
    case SIGABRT: return "SIGABRT (an abort, or an exception no one caught)";
    case SIGFPE: return "SIGFPE";
    case SIGILL: return "SIGILL";
    default: return fmt::format("signal {}", sig);
  }
}

// The child: libraries [first, end) in order, each line of progress written
// before the step it names ("L i", "S stage", "D i"), so the parent knows
// where a child that died was.
[[noreturn]] void probeChild(const std::vector<fs::path>& libraries, std::size_t first, const ProbeLoad& load, int out) {
  for (int sig : {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT}) std::signal(sig, SIG_DFL);  // die, report nothing
  const auto say = [out](const std::string& line) { (void)!write(out, (line + "\n").data(), line.size() + 1); };
  const auto threw = [&](std::string what) {  // the library's own code threw: it is left out
    for (char& c : what)
      if (c == '\n') c = ' ';
    say("X threw '" + what + "'");
  };
  for (std::size_t i = first; i < libraries.size(); ++i) {
    say(fmt::format("L {}", i));
    try {
      load(libraries[i], [&](const char* stage) { say(std::string("S ") + stage); });
    } catch (const PluginCodeThrew& e) {  // a static constructor's exception, through the loader
      threw(e.cause());
    } catch (const Error&) {
      // An ordinary error: advpr reports it when it loads the library itself.
    } catch (const std::exception& e) {
      threw(e.what());
    } catch (...) {
      say("X threw something that is not an exception");
    }
    say(fmt::format("D {}", i));
  }
  _exit(0);
}

std::string stageOr(const std::string& stage) {
  return stage.empty() ? "its static constructors (while the loader mapped it)" : stage;
}

struct ChildEnd {
  std::vector<std::pair<std::size_t, std::string>> threw;  // libraries whose own code threw, and how
  bool crashed = false;
  int signal = 0;  // 0: it exited (status) instead
  int status = 0;
  std::size_t library = 0;  // the one it died in
  std::string stage;
};

ChildEnd runChild(const std::vector<fs::path>& libraries, std::size_t first, const ProbeLoad& load, bool& probed) {
  ChildEnd end;
  int fds[2];
  if (pipe(fds) != 0) return end;
  const pid_t pid = fork();
  if (pid < 0) {
    close(fds[0]);
    close(fds[1]);
    return end;
  }
  if (pid == 0) {
    adoptForkedChild();
    close(fds[0]);
    probeChild(libraries, first, load, fds[1]);
  }
  probed = true;
  close(fds[1]);
  std::string text;
  char buffer[512];
  for (ssize_t n; (n = read(fds[0], buffer, sizeof buffer)) != 0;) {
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) break;
    text.append(buffer, static_cast<std::size_t>(n));
  }
  close(fds[0]);
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  std::size_t library = first;
  bool finished = true;  // the last library begun was also done
  std::string stage;
  std::istringstream lines(text);
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("L ", 0) == 0) library = std::stoul(line.substr(2)), stage.clear(), finished = false;
    else if (line.rfind("S ", 0) == 0) stage = line.substr(2);
    else if (line.rfind("X ", 0) == 0) end.threw.emplace_back(library, line.substr(2) + " in " + stageOr(stage));
    else if (line.rfind("D ", 0) == 0) finished = true;
  }
  // Ended inside a library's load -- by a signal, or by an exit of its code's
  // own (a sanitizer's report, exit() in a static constructor): that library did it.
  if (finished && !WIFSIGNALED(status)) return end;
  end.crashed = true;
  end.signal = WIFSIGNALED(status) ? WTERMSIG(status) : 0;
  end.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  end.library = library;
  end.stage = stageOr(stage);
  return end;
}

}  // namespace

std::vector<std::string> crashesWhileLoading(const std::vector<fs::path>& libraries, const ProbeLoad& load) {
  std::vector<std::string> why(libraries.size());
  if (underMpi()) return why;
  for (std::size_t first = 0; first < libraries.size();) {
    bool probed = false;
    const ChildEnd end = runChild(libraries, first, load, probed);
    for (const auto& [library, how] : end.threw) why[library] = how + " when advpr first read it (in a child process)";
    if (!probed || !end.crashed) break;
    why[end.library] = end.signal ? fmt::format("crashed with {} in {} when advpr first read it (in a child process)",
                                                signalName(end.signal), end.stage)
                                  : fmt::format("ended the process (exit status {}) in {} when advpr first read it "
                                                "(in a child process)", end.status, end.stage);
    first = end.library + 1;
  }
  return why;
}

}  // namespace advpr
