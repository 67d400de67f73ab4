#include <advpr/error.hpp>
#include <advpr/results.hpp>
#include <advpr/interrupt.hpp>
#include <advpr/registry.hpp>

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <vector>

#include <csignal>
#include <cstdlib>

extern char** environ;

namespace advpr {

namespace fs = std::filesystem;

namespace {
fs::path reportScript() {
  if (const char* env = std::getenv("ADVPR_REPORT_SCRIPT")) return env;
  return installedFile(fs::path("share") / "advpr" / "tools" / "report.py");
}

std::string shellQuote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}
}  // namespace

bool renderReport(const fs::path& results_dir, std::ostream& log) {
  const fs::path script = reportScript();
  std::error_code ec;
  if (!fs::exists(script, ec)) {
    log << fmt::format("report: {} not found; reinstall advpr or set ADVPR_REPORT_SCRIPT\n", script.string());
    return false;
  }
  const char* python_env = std::getenv("ADVPR_PYTHON");
  const std::string python = python_env ? python_env : "/usr/bin/python3";
  const std::string command = fmt::format("{} {} {}", shellQuote(python), shellQuote(script.string()),
                                          shellQuote(results_dir.string()));
  // The renderer is a child advpr waits for: a SIGINT/SIGTERM sent to advpr
  // while it draws is passed on to it (system() ignored them: the run went on
  // and exited 0), and the run then stops as interrupted, its results complete.
  std::vector<std::string> args = {python, script.string(), results_dir.string()};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t child = -1;
  if (const int e = posix_spawnp(&child, python.c_str(), nullptr, nullptr, argv.data(), environ); e != 0) {
    log << fmt::format("report: cannot start '{}': {}; install python3 or set ADVPR_PYTHON\n", python, std::strerror(e));
    return false;
  }
  int rc = 0, forwarded = 0, waited = 0;
  for (;;) {
    const pid_t done = ::waitpid(child, &rc, WNOHANG);
    if (done == child) break;
    if (done < 0 && errno != EINTR) {
      log << fmt::format("report: lost the renderer of {} ({})\n", results_dir.string(), std::strerror(errno));
      return false;
    }
    if (const int s = interruptSignal(); s && !forwarded) ::kill(child, forwarded = s);
    if (forwarded && ++waited == 250) ::kill(child, SIGKILL);  // 5 s after the signal: it is not drawing any more
    ::usleep(20000);
  }
  if (rc == 0 && !forwarded) return true;
  const int code = WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  const int signal = forwarded ? forwarded : WIFSIGNALED(rc) ? WTERMSIG(rc) : code == 130 ? SIGINT : code == 143 ? SIGTERM : 0;
  if (signal == SIGINT || signal == SIGTERM) {
    noteInterrupt(signal);
    log << fmt::format("report: rendering {} was interrupted (its results are complete); the next run, or `advpr "
                       "report {}`, renders it\n", results_dir.string(), results_dir.string());
  } else if (code == 3) {
    log << "report: matplotlib is missing: install python3-matplotlib (apt-get install python3-matplotlib) or "
           "point ADVPR_PYTHON at a Python that has it\n";
  } else {
    log << fmt::format("report: '{}' failed (exit {}); its message is above\n", command, code);
  }
  return false;
}

}  // namespace advpr
