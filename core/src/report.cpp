#include <advpr/error.hpp>
#include <advpr/experiment.hpp>
#include <advpr/registry.hpp>

#include <cstdlib>

namespace advpr {

namespace fs = std::filesystem;

namespace {
fs::path reportScript() {
  if (const char* env = std::getenv("ADVPR_REPORT_SCRIPT")) return env;
  return (executableDir() / ".." / "share" / "advpr" / "tools" / "report.py").lexically_normal();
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
  if (rc != 0) {
    log << fmt::format("report: '{}' failed (exit {}); install python3-matplotlib (apt-get install "
                       "python3-matplotlib) or set ADVPR_PYTHON\n",
                       command, rc);
    return false;
  }
  return true;
}

}  // namespace advpr
