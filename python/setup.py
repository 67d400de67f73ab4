"""Builds the advpr wheel from advpr's CMake build (python/pyproject.toml).

The pure-Python package is python/advpr; its compiled kernel (advpr._advpr,
which links libadvpr_core and finds the plugins beside it) and _version.py
come from the CMake build: $ADVPR_BUILD_DIR, default <source>/build,
configured (Release) if it has no CMakeCache.txt and brought up to date with
`cmake --build` first. The module keeps its run path to that build's (or
installation's) lib/, so the installed package uses that kernel and its
plugins: keep the build, or build the wheel from an installed advpr's tree.
"""
import glob
import os
import re
import shutil
import subprocess

from setuptools import setup
from setuptools.command.build_py import build_py
from setuptools.dist import Distribution

HERE = os.path.dirname(os.path.abspath(__file__))
# The advpr source tree (its CMakeLists.txt gives the version): python/'s parent, or $ADVPR_SOURCE_DIR
# where python/ was copied out of it.
SOURCE = os.path.abspath(os.environ.get("ADVPR_SOURCE_DIR") or os.path.dirname(HERE))


def cmake_build_dir():
    return os.path.abspath(os.environ.get("ADVPR_BUILD_DIR") or os.path.join(SOURCE, "build"))


def project_version():
    with open(os.path.join(SOURCE, "CMakeLists.txt")) as f:
        match = re.search(r"project\(advpr VERSION ([0-9.]+)", f.read())
    if not match:
        raise SystemExit(f"setup.py: no 'project(advpr VERSION x.y.z)' in {SOURCE}/CMakeLists.txt")
    return match.group(1)


class BuildWithKernel(build_py):
    """build_py, then the compiled module and the stamped version from the CMake build."""

    def run(self):
        super().run()
        build = cmake_build_dir()
        if not os.path.exists(os.path.join(build, "CMakeCache.txt")):
            subprocess.check_call(["cmake", "-S", SOURCE, "-B", build, "-DCMAKE_BUILD_TYPE=Release"])
        subprocess.check_call(["cmake", "--build", build, "-j", str(os.cpu_count() or 2)])
        compiled = os.path.join(build, "lib", "advpr", "python", "advpr")
        modules = glob.glob(os.path.join(compiled, "_advpr*.so"))
        if not modules:
            raise SystemExit(f"setup.py: {compiled} has no _advpr module: advpr was configured without Python "
                             "(install python3-dev and pybind11-dev, then configure again)")
        target = os.path.join(self.build_lib, "advpr")
        for path in modules + [os.path.join(compiled, "_version.py")]:
            shutil.copy2(path, target)


class BinaryDistribution(Distribution):
    """A wheel for this interpreter and platform: it holds a compiled module."""

    def has_ext_modules(self):
        return True


setup(version=project_version(), cmdclass={"build_py": BuildWithKernel}, distclass=BinaryDistribution)
