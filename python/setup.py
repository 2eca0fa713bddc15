# SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
"""Builds the extension afdmesh._afdmesh with the project's CMake build (see pyproject.toml):
a build directory of its own, only the libraries and the module (no tests, examples,
benchmarks or deal.II), for the interpreter running pip."""

import os
import pathlib
import subprocess
import sys

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

HERE = pathlib.Path(__file__).resolve().parent
ROOT = HERE.parent


class CMakeBuild(build_ext):
    def build_extension(self, ext):
        build = pathlib.Path(self.build_temp).resolve() / "cmake"
        subprocess.run(["cmake", "-S", str(ROOT), "-B", str(build), "-DCMAKE_BUILD_TYPE=Release",
                        f"-DPython_EXECUTABLE={sys.executable}", "-DAFD_WITH_PYTHON=ON", "-DAFD_WITH_DEALII=OFF",
                        "-DAFD_BUILD_TESTS=OFF", "-DAFD_BUILD_EXAMPLES=OFF", "-DAFD_BUILD_BENCHMARKS=OFF"],
                       check=True)
        subprocess.run(["cmake", "--build", str(build), "--target", "afdmesh_python", "-j", str(os.cpu_count() or 1)],
                       check=True)
        built = next((build / "python" / "afdmesh").glob("_afdmesh*.so"))
        target = pathlib.Path(self.get_ext_fullpath(ext.name))
        target.parent.mkdir(parents=True, exist_ok=True)
        self.copy_file(str(built), str(target))


setup(ext_modules=[Extension("afdmesh._afdmesh", sources=[])], cmdclass={"build_ext": CMakeBuild})
