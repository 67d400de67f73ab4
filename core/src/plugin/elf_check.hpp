// Internal to libadvpr_core: a plugin library checked before dlopen.
#pragma once
#include <filesystem>

namespace advpr {

// A shared library's ELF header and the tables it points to must lie inside
// the file, and it must be built for this machine; otherwise the dynamic
// loader maps past its end (SIGBUS) or fails with an errno that says nothing
// ("Bad file descriptor"). Fails naming the file and the fix.
void checkElfFile(const std::filesystem::path& path);

}  // namespace advpr
