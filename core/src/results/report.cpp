#include <advpr/error.hpp>
#include <advpr/interrupt.hpp>

#include "plugin/registry.hpp"
#include "results/results.hpp"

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

PythonToolRun runPythonTool(const fs::path& script, const std::vector<std::string>& arguments) {
  PythonToolRun run;
  const char* python_env = std::getenv("ADVPR_PYTHON");
  const std::string python = python_env ? python_env : "/usr/bin/python3";
  std::vector<std::string> args = {python, script.string()};
  args.insert(args.end(), arguments.begin(), arguments.end());
  for (const auto& a : args) run.command += (run.command.empty() ? "" : " ") + shellQuote(a);
  // A child advpr waits for: a SIGINT/SIGTERM sent to advpr while it works is
  // passed on to it (system() ignored them: a run went on and exited 0).
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t child = -1;
  if (const int e = posix_spawnp(&child, python.c_str(), nullptr, nullptr, argv.data(), environ); e != 0) {
    run.error = fmt::format("cannot start '{}': {}; install python3 or set ADVPR_PYTHON", python, std::strerror(e));
    return run;
  }
  run.started = true;
  int rc = 0, waited = 0;
  for (;;) {
    const pid_t done = ::waitpid(child, &rc, WNOHANG);
    if (done == child) break;
    if (done < 0 && errno != EINTR) {
      run.error = fmt::format("lost '{}' ({})", run.command, std::strerror(errno));
      return run;
    }
    if (const int s = interruptSignal(); s && !run.signal) ::kill(child, run.signal = s);
    if (run.signal && ++waited == 250) ::kill(child, SIGKILL);  // 5 s after the signal: it is not working any more
    ::usleep(20000);
  }
  run.exit_code = WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  // The child may have had the signal itself (Ctrl-C reaches the whole process group) and exited 130/143.
  if (!run.signal)
    run.signal = WIFSIGNALED(rc) ? WTERMSIG(rc) : run.exit_code == 130 ? SIGINT : run.exit_code == 143 ? SIGTERM : 0;
  return run;
}

bool renderReport(const fs::path& results_dir, std::ostream& log) {
  const fs::path script = reportScript();
  std::error_code ec;
  if (!fs::exists(script, ec)) {
    log << fmt::format("report: {} not found; reinstall advpr or set ADVPR_REPORT_SCRIPT\n", script.string());
    return false;
  }
  const PythonToolRun run = runPythonTool(script, {results_dir.string()});
  if (!run.error.empty()) {
    log << "report: " << run.error << "\n";
    return false;
  }
  if (run.exit_code == 0 && !run.signal) return true;
  if (run.signal == SIGINT || run.signal == SIGTERM) {
    noteInterrupt(run.signal);
    log << fmt::format("report: rendering {} was interrupted (its results are complete); the next run, or `advpr "
                       "report {}`, renders it\n", results_dir.string(), results_dir.string());
  } else if (run.exit_code == 3) {
    log << "report: matplotlib is missing: install python3-matplotlib (apt-get install python3-matplotlib) or "
           "point ADVPR_PYTHON at a Python that has it\n";
  } else {
    log << fmt::format("report: '{}' failed (exit {}); its message is above\n", run.command, run.exit_code);
  }
  return false;
}

}  // namespace advpr
