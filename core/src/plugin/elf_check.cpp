#include "plugin/elf_check.hpp"

#include <advpr/error.hpp>

#include <boost/dll/runtime_symbol_info.hpp>

#include <elf.h>

#include <cerrno>
#include <cstring>
#include <fstream>

namespace advpr {

namespace fs = std::filesystem;

namespace {
Elf64_Half machineOf(const std::string& file) {
  std::ifstream in(file, std::ios::binary);
  Elf64_Ehdr header{};
  in.read(reinterpret_cast<char*>(&header), sizeof header);
  return in && std::memcmp(header.e_ident, ELFMAG, SELFMAG) == 0 ? header.e_machine : Elf64_Half{EM_NONE};
}

std::string machineName(Elf64_Half machine) {
  switch (machine) {
    case EM_X86_64: return "x86-64";
    case EM_AARCH64: return "aarch64 (64-bit ARM)";
    case EM_386: return "i386";
    case EM_ARM: return "32-bit ARM";
    case EM_RISCV: return "RISC-V";
    case EM_PPC64: return "POWER (ppc64)";
    case EM_S390: return "s390x";
    default: return fmt::format("ELF machine {}", machine);
  }
}

}  // namespace

void checkElfFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  Elf64_Ehdr header{};
  in.read(reinterpret_cast<char*>(&header), sizeof header);
  std::error_code ec;
  const auto size = fs::file_size(path, ec);
  auto bad = [&](const char* why) {
    fail("cannot load plugin library '{}': {} -- the file is truncated or not a shared library; rebuild it against "
         "this advpr, or remove it from the plugin path",
         path.string(), why);
  };
  if (!std::ifstream(path, std::ios::binary)) {
    fail("cannot load plugin library '{}': it cannot be read ({}); check its permissions, or remove it from the "
         "plugin path", path.string(), std::strerror(errno));
  }
  if (!in || ec || std::memcmp(header.e_ident, ELFMAG, SELFMAG) != 0) bad("it has no ELF header");
  if (header.e_ident[EI_CLASS] != ELFCLASS64 || header.e_type != ET_DYN) bad("it is not a 64-bit shared object");
  // The machine this advpr was built for: a library of another architecture fails dlopen with an errno
  // that names something else ("Bad file descriptor").
  static const Elf64_Half own = machineOf(boost::dll::this_line_location().string());  // read once per process
  if (own != EM_NONE && header.e_machine != own)
    fail("cannot load plugin library '{}': it is built for {}, this advpr runs on {}; build it on (or for) this "
         "machine, or remove it from the plugin path",
         path.string(), machineName(header.e_machine), machineName(own));
  const auto end = [&](std::uint64_t offset, std::uint64_t count, std::uint64_t entry) {
    return offset + count * entry;
  };
  if (end(header.e_phoff, header.e_phnum, header.e_phentsize) > size ||
      end(header.e_shoff, header.e_shnum, header.e_shentsize) > size)
    bad("its program or section headers lie past the end of the file");
  for (int i = 0; i < header.e_phnum; ++i) {
    Elf64_Phdr ph{};
    in.seekg(static_cast<std::streamoff>(header.e_phoff + static_cast<std::uint64_t>(i) * header.e_phentsize));
    in.read(reinterpret_cast<char*>(&ph), sizeof ph);
    if (!in || ph.p_offset + ph.p_filesz > size) bad("a segment lies past the end of the file");
  }
}

}  // namespace advpr
