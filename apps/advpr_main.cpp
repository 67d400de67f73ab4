// The advpr command line: run / validate / plugins / report / generate-route.
#include <advpr/error.hpp>
#include <advpr/interrupt.hpp>
#include <advpr/large_buffers.hpp>

#include "base/strict_number.hpp"
#include "conformance/conformance.hpp"
#include "data/synthetic.hpp"
#include "db/results_db.hpp"
#include "db_command.hpp"
#include "help_text.hpp"
#include "mpi_session.hpp"
#include "plugin/registry.hpp"
#include "results/results.hpp"
#include "run/experiment.hpp"
#include "stream_command.hpp"

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

using advpr_cli::MpiSession;
using namespace advpr_cli;  // the help texts

namespace {

int checkPluginLibrary(const char* library) {
  advpr::Registry registry;
  // The installed plugins are known (not loaded) first: a plugin script needs its loader.
  registry.loadDirectory(advpr::installedFile(std::filesystem::path("lib") / "advpr" / "plugins"));
  registry.loadLibrary(library);
  const auto canonical = std::filesystem::canonical(library);
  int failures = 0, checked = 0;
  for (const auto* p : registry.from(canonical)) {
    ++checked;
    const std::string id = fmt::format("{} {}", advpr::toString(p->info.kind), p->info.name);
    if (auto missing = advpr::conformance::missingExampleFile(*p)) {
      std::cout << fmt::format("{}: skipped ({})\n", id, *missing);
      continue;
    }
    const auto violations = advpr::conformance::checkPlugin(*p);
    std::cout << fmt::format("{}: {}\n", id, violations.empty() ? "conforms" : "FAILS");
    for (const auto& v : violations) std::cout << "  - " << v << "\n";
    failures += !violations.empty();
  }
  std::cout << fmt::format("{}: {} plugin{} checked, {} failing\n", library, checked, checked == 1 ? "" : "s", failures);
  return failures ? 1 : 0;
}

bool wantsHelp(int argc, char** argv) {
  for (int i = 2; i < argc; ++i)
    if (!std::strcmp(argv[i], "--help") || !std::strcmp(argv[i], "-h")) return true;
  return false;
}

int listPlugins(const std::string& kind) {
  advpr::Registry registry;
  registry.loadDefault();
  const char* kinds[] = {"descriptor", "attack", "detector", "navigator", "defence", "matcher"};
  if (!kind.empty() && std::find(std::begin(kinds), std::end(kinds), kind) == std::end(kinds)) {
    std::cerr << fmt::format("advpr plugins: unknown kind '{}'; one of: descriptor, attack, detector, navigator, defence, matcher\n", kind);
    return 2;
  }
  const auto plugins = registry.all();
  if (plugins.empty()) {
    std::cout << "no plugins found; build them, or set ADVPR_PLUGIN_PATH\n";
    return 1;
  }
  for (const auto* p : plugins) {
    if (!kind.empty() && kind != advpr::toString(p->info.kind)) continue;
    std::cout << fmt::format("{:<10} {:<16} {}\n", advpr::toString(p->info.kind), p->info.name, p->info.summary);
    std::cout << fmt::format("           from {}\n", p->library.string());
    for (const auto& s : p->info.params) {
      std::string range;
      if (s.min || s.max)
        range = fmt::format(" in [{}, {}]", s.min ? fmt::format("{}", *s.min) : "-inf", s.max ? fmt::format("{}", *s.max) : "inf");
      if (!s.choices.empty()) {
        range = " one of {";
        for (std::size_t i = 0; i < s.choices.size(); ++i) range += (i ? ", " : "") + s.choices[i];
        range += "}";
      }
      std::cout << fmt::format("           - {} ({}, default {}{}): {}\n", s.name, advpr::toString(s.type),
                               advpr::toString(s.default_value), range, s.doc);
    }
  }
  return 0;
}

int generateRoute(int argc, char** argv) {
  if (argc < 3) {
    std::cerr << kGenerateHelp;
    return 2;
  }
  advpr::SyntheticRouteSpec spec;
  for (int i = 3; i < argc; ++i) {
    std::string arg = argv[i];
    // Whole numbers only ("frames=abc" was "unexpected error: stoi"), frames bounded so the panorama's width fits.
    auto whole = [&](const std::string& digits, unsigned long long most) {
      const auto value = advpr::strictWhole(digits, most);
      if (!value) advpr::fail("generate-route: '{}' needs a whole number from 0 to {}", arg, most);
      return *value;
    };
    if (arg.rfind("frames=", 0) == 0) spec.frames = static_cast<int>(whole(arg.substr(7), advpr::kMaxSyntheticFrames));
    else if (arg.rfind("seed=", 0) == 0) spec.seed = whole(arg.substr(5), UINT64_MAX);
    else advpr::fail("generate-route: unknown argument '{}' (expected frames=N or seed=S)", arg);
  }
  advpr::generateSyntheticRoute(argv[2], spec);
  std::cout << fmt::format("synthetic route of {} frames in {}\n", spec.frames, argv[2]);
  return 0;
}

// "K/N" (1 <= K <= N <= kMaxShards, digits only: "1/3x" and "3/3/3" are refused) -> shard K-1 of N.
advpr::ShardSpec parseShard(const std::string& text) {
  constexpr int kMaxShards = 999999;
  const auto slash = text.find('/');
  auto number = [](const std::string& digits) { return static_cast<int>(advpr::strictWhole(digits, kMaxShards).value_or(0)); };
  if (slash != std::string::npos) {
    const int k = number(text.substr(0, slash)), n = number(text.substr(slash + 1));
    if (k >= 1 && n >= 1 && k <= n) return {k - 1, n};
  }
  advpr::fail("--shard '{}': expected K/N, whole numbers with 1 <= K <= N <= {}, e.g. --shard 2/4", text, kMaxShards);
}

// "1:05:00" for 3900 s.
std::string hoursMinutesSeconds(double seconds) {
  const auto s = static_cast<long long>(std::ceil(seconds));
  return fmt::format("{}:{:02d}:{:02d}", s / 3600, s / 60 % 60, s % 60);
}

// advpr plan: the estimate, one line per shard, then slurm_time=.
int printPlan(const std::string& manifest, advpr::Registry& registry, const advpr::RunOptions& options, int shards) {
  const auto e = advpr::estimatePlan(manifest, registry, options.overrides, options.multirun, shards);
  std::cout << fmt::format("{}: {} run{}, {} work units, about {} of compute at one thread\n", manifest, e.runs,
                           e.runs == 1 ? "" : "s", e.units, hoursMinutesSeconds(e.seconds));
  double largest = 0;
  for (std::size_t k = 0; k < e.shard_seconds.size() && shards > 1; ++k)
    std::cout << fmt::format("  shard {}/{}: {} units, about {}\n", k + 1, shards, e.shard_units[k],
                             hoursMinutesSeconds(e.shard_seconds[k]));
  for (double s : e.shard_seconds) largest = std::max(largest, s);
  std::cout << fmt::format("slurm_time={}\n", hoursMinutesSeconds(std::max(600.0, 3 * largest)));
  return 0;
}

// advpr run | validate MANIFEST [key=value ...] [--force] [-m] [--shard K/N]
int runOrValidate(const std::string& command, int argc, char** argv, const MpiSession& mpi) {
  if (wantsHelp(argc, argv) || argc < 3) {
    std::cout << (command == "run" ? kRunHelp : command == "plan" ? kPlanHelp : kValidateHelp);
    return argc < 3 ? 2 : 0;
  }
  advpr::RunOptions options;
  bool shard_given = false;
  int shards = 1;
  std::optional<std::filesystem::path> database;  // run --db[=FILE]: add the finished runs
  for (int i = 3; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--force") options.force = true;
    else if (command == "run" && arg == "--db") database = advpr::db::defaultDatabase();
    else if (command == "run" && arg.rfind("--db=", 0) == 0) database = arg.substr(5);
    else if (arg == "-m" || arg == "--multirun") options.multirun = true;
    else if (arg == "--shard" || arg.rfind("--shard=", 0) == 0) {
      if (arg == "--shard" && i + 1 >= argc) advpr::fail("--shard needs K/N, e.g. --shard 2/4");
      options.shard = parseShard(arg == "--shard" ? argv[++i] : arg.substr(8));
      shard_given = true;
    } else if (command == "plan" && (arg == "--shards" || arg.rfind("--shards=", 0) == 0)) {
      if (arg == "--shards" && i + 1 >= argc) advpr::fail("--shards needs a number, e.g. --shards 8");
      const std::string n = arg == "--shards" ? std::string(argv[++i]) : arg.substr(9);
      shards = static_cast<int>(advpr::strictWhole(n, 999999).value_or(0));
      if (shards < 1) advpr::fail("--shards '{}': expected a number of shards of at least 1, e.g. --shards 8", n);
    } else options.overrides.push_back(arg);
  }
  if (mpi.active() && mpi.size() > 1) {
    if (shard_given) advpr::fail("--shard and mpirun both split the work: use one of them");
    options.shard = {mpi.rank(), mpi.size()};
    options.barrier = mpi.barrier();
  } else {
    MpiSession::refuseUnsupportedLaunch();
  }
  advpr::Registry registry;
  if (command == "plan") return printPlan(argv[2], registry, options, shards);
  if (command == "validate") {
    const int runs = advpr::validateManifestFile(argv[2], registry, options.overrides, options.multirun);
    std::cout << fmt::format("{}: valid ({} run{})\n", argv[2], runs, runs == 1 ? "" : "s");
    return 0;
  }
  options.log = &std::cerr;
  options.tables = &std::cout;  // the results on stdout, progress and logs on stderr
  const auto folders = advpr::runManifestFile(argv[2], registry, options);
  for (const auto& out : folders) std::cout << out.string() << "\n";
  // Every shard returns every run's folder; the merging process's records are the complete ones.
  if (database && (!mpi.active() || mpi.rank() == 0)) return advpr_cli::addToDatabase(*database, folders);
  return 0;
}

// advpr attack-grid MANIFEST OUT.png [query=N] [fraction=F] [key=value ...]
int attackGrid(int argc, char** argv) {
  if (wantsHelp(argc, argv) || argc < 4) return std::cout << kGridHelp, argc < 4 ? 2 : 0;
  int query = 0;
  double fraction = 0.4;
  std::vector<std::string> overrides;
  for (int i = 4; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg.rfind("query=", 0) == 0) {
      const auto n = advpr::strictWhole(arg.substr(6), INT_MAX);
      if (!n) advpr::fail("attack-grid: '{}' needs a query frame index, a whole number from 0", arg);
      query = static_cast<int>(*n);
    } else if (arg.rfind("fraction=", 0) == 0) {
      const auto f = advpr::strictDouble(arg.substr(9));
      if (!f || !(*f > 0 && *f <= 1)) advpr::fail("attack-grid: '{}' needs a share of the query in (0, 1]", arg);
      fraction = *f;
    } else {
      overrides.push_back(arg);
    }
  }
  advpr::Registry registry;
  advpr::writeAttackGrid(argv[2], registry, overrides, query, fraction, argv[3]);
  std::cout << argv[3] << "\n";
  return 0;
}

int dispatch(int argc, char** argv, const MpiSession& mpi) {
  if (argc < 2 || !std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h")) {
    std::cout << kUsage;
    return argc < 2 ? 2 : 0;
  }
  const std::string command = argv[1];
  advpr::installSignalHandlers();
  try {
    if (command == "run" || command == "validate" || command == "plan") return runOrValidate(command, argc, argv, mpi);
    if (command == "merge") {
      if (wantsHelp(argc, argv) || argc < 3) return std::cout << kMergeHelp, argc < 3 ? 2 : 0;
      const std::vector<std::filesystem::path> folders(argv + 3, argv + argc);
      for (const auto& out : advpr::mergeShards(argv[2], folders, &std::cerr)) std::cout << out.string() << "\n";
      return 0;
    }
    if (command == "train-detector") {
      if (wantsHelp(argc, argv) || argc < 3) return std::cout << kTrainHelp, argc < 3 ? 2 : 0;
      std::vector<std::string> overrides(argv + 3, argv + argc);
      advpr::Registry registry;
      for (const auto& f : advpr::trainDetectorsFromManifest(argv[2], registry, overrides, &std::cerr))
        std::cout << f.string() << "\n";
      return 0;
    }
    if (command == "check-plugin") {
      if (wantsHelp(argc, argv) || argc < 3) return std::cout << kCheckHelp, argc < 3 ? 2 : 0;
      return checkPluginLibrary(argv[2]);
    }
    if (command == "plugins") {
      if (wantsHelp(argc, argv)) return std::cout << kPluginsHelp, 0;
      return listPlugins(argc > 2 ? argv[2] : "");
    }
    if (command == "report") {
      if (wantsHelp(argc, argv) || argc < 3) return std::cout << kReportHelp, argc < 3 ? 2 : 0;
      return advpr::renderReport(argv[2], std::cerr) ? 0 : 1;
    }
    if (command == "attack-grid") return attackGrid(argc, argv);
    if (command == "stream") return advpr_cli::streamCommand(argc, argv);
    if (command == "db") return advpr_cli::dbCommand(argc, argv);
    if (command == "generate-route") {
      if (wantsHelp(argc, argv)) return std::cout << kGenerateHelp, 0;
      return generateRoute(argc, argv);
    }
    std::cerr << fmt::format("advpr: unknown command '{}'\n\n{}", command, kUsage);
    return 2;
  } catch (const advpr::Interrupted& e) {
    std::cerr << "\nadvpr: " << e.what() << "\n";
    return 128 + e.signal();
  } catch (const advpr::Error& e) {
    std::cerr << "advpr: error: " << e.what() << "\n";
    return 1;
  } catch (const std::filesystem::filesystem_error& e) {
    std::cerr << fmt::format("advpr: error: {} ('{}'); check that the path exists and is readable/writable\n",
                             e.code().message(), e.path1().string());
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "advpr: unexpected error: " << e.what() << "\n";
    return 1;
  }
}

}  // namespace

int main(int argc, char** argv) {
  // Reused memory instead of fresh pages for every trial's buffers (a page
  // fault is slow on virtual machines): advpr/large_buffers.hpp.
  advpr::keepFreedMemory();
  MpiSession mpi(argc, argv);
  const int status = dispatch(argc, argv, mpi);
  if (status != 0) mpi.abortAll(status);
  return status;
}
