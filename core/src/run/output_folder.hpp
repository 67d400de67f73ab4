// Internal to libadvpr_core: a run owns its output folder (issue 28). It
// refuses the filesystem root, the home folder and a folder holding files
// advpr did not write; holds the folder's lock from planning to its last
// write (one process alone, or the shards of one plan together: .advpr.lock,
// which also marks the folder as advpr's); and, when
// --force replaces a finished run, removes only the result files advpr writes.
#pragma once
#include <filesystem>
#include <string>
#include <vector>

namespace advpr {

// The folder is neither the filesystem root nor the home folder.
void checkOutputFolder(const std::filesystem::path& output);

// The names of the files a run writes in its folder (the report/ folder
// apart): its record and resolved manifest, and each study's result files.
std::vector<std::string> resultFileNames();
// --force: the finished run in `folder` goes -- its record, parts and result files, nothing else.
void clearResultFiles(const std::filesystem::path& folder);

class OutputClaim {
 public:
  // Claims `base_output` (created if missing). `shared`: this process is one
  // of several shards of the same plan, which hold the folder together; else
  // it holds it alone. `allow_foreign`: use a folder holding other files anyway.
  // `own`: folders the run itself names (its cache_dir), advpr's wherever they lie.
  OutputClaim(const std::filesystem::path& base_output, bool shared, bool allow_foreign,
              const std::vector<std::filesystem::path>& own = {});
  ~OutputClaim();
  OutputClaim(const OutputClaim&) = delete;
  OutputClaim& operator=(const OutputClaim&) = delete;

 private:
  int fd_ = -1;
};

}  // namespace advpr
