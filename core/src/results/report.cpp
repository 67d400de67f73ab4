#include <advpr/error.hpp>
#include <advpr/results.hpp>
#include <advpr/interrupt.hpp>
#include <advpr/registry.hpp>

#include <sys/wait.h>

#include <csignal>
#include <cstdlib>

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
  const char* python = std::getenv("ADVPR_PYTHON");
  const std::string command = fmt::format("{} {} {}", shellQuote(python ? python : "/usr/bin/python3"),
                                          shellQuote(script.string()), shellQuote(results_dir.string()));
  const int rc = std::system(command.c_str());
  if (rc == 0) return true;
  // system() ignores SIGINT/SIGTERM in this process while the child runs; the
  // child exits 130/143 from its own handler (or dies by the signal).
  const int code = WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  const int signal = WIFSIGNALED(rc) ? WTERMSIG(rc) : code == 130 ? SIGINT : code == 143 ? SIGTERM : 0;
  if (signal == SIGINT || signal == SIGTERM) {
    noteInterrupt(signal);
    log << fmt::format("report: rendering {} was interrupted; the next run (or `advpr report {}`) rebuilds it\n",
                       results_dir.string(), results_dir.string());
  } else if (code == 3) {
    log << "report: matplotlib is missing: install python3-matplotlib (apt-get install python3-matplotlib) or "
           "point ADVPR_PYTHON at a Python that has it\n";
  } else {
    log << fmt::format("report: '{}' failed (exit {}); its message is above\n", command, code);
  }
  return false;
}

}  // namespace advpr
