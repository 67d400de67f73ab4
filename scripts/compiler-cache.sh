# Sourced by build.sh, sanitize.sh and fuzz.sh: ccache (Debian's) as the
# compiler launcher when it is installed. Paths are hashed relative to the
# checkout, so a fresh clone elsewhere reuses the objects of an earlier one
# (CI keeps ~/.cache/ccache where the machine keeps it); the commit hash is a
# definition of one file (core/CMakeLists.txt), so a new commit misses once.
launcher=()
if command -v ccache >/dev/null 2>&1 && [ "${ADVPR_NO_CCACHE:-0}" != 1 ]; then
  export CCACHE_BASEDIR="$PWD" CCACHE_NOHASHDIR=true CCACHE_COMPILERCHECK=content
  export CCACHE_MAXSIZE=${CCACHE_MAXSIZE:-6G}
  launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
fi
