"""pip install --no-build-isolation .   (docs/python.md, "Install")

Builds the Python module with the project's CMake build and installs the package with what it
needs inside it: opspace/_opspace*.so, opspace/lib/libopspace_integrators.so (which finds the
data folder beside it) and opspace/share/opspace (shipped robots, specs, scenarios).

OPSPACE_CMAKE_BUILD_DIR=<an existing build folder> reuses that build (only the module is
built and installed from it); otherwise a fresh Release build is made under build/python-wheel
(the whole library: about as long as the README's build).
"""
import os
import subprocess
import sys
from pathlib import Path

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

SOURCE = Path(__file__).resolve().parent
STAGING = SOURCE / "build" / "python-wheel"


class CMakeBuild(build_ext):
    def run(self):
        build = os.environ.get("OPSPACE_CMAKE_BUILD_DIR")
        if build:
            build = Path(build).resolve()
            cache = build / "CMakeCache.txt"
            if not cache.is_file():
                sys.exit(f"OPSPACE_CMAKE_BUILD_DIR={build} is not a CMake build folder of opspace")
            # The module of that build is for its interpreter: refuse another one.
            for line in cache.read_text().splitlines():
                if line.startswith("Python_EXECUTABLE:"):
                    built_for = line.split("=", 1)[1]
                    if os.path.realpath(built_for) != os.path.realpath(sys.executable):
                        sys.exit(f"OPSPACE_CMAKE_BUILD_DIR={build} builds the module for {built_for}, "
                                 f"not for {sys.executable} (pip's interpreter)")
        else:
            build = STAGING / "cmake"
            subprocess.check_call(["cmake", "-S", str(SOURCE), "-B", str(build), "-DCMAKE_BUILD_TYPE=Release",
                                   "-DOPSPACE_BUILD_TESTS=OFF", "-DOPSPACE_BUILD_BENCHMARKS=OFF",
                                   "-DOPSPACE_BUILD_EXAMPLES=OFF", f"-DPython_EXECUTABLE={sys.executable}"])
        jobs = os.environ.get("CMAKE_BUILD_PARALLEL_LEVEL", "2")
        subprocess.check_call(["cmake", "--build", str(build), "-j", jobs, "--target", "opspace_python"])
        subprocess.check_call(["cmake", "--install", str(build), "--component", "python_wheel",
                               "--prefix", str(Path(self.build_lib).resolve())])


STAGING.mkdir(parents=True, exist_ok=True)
setup(
    name="opspace",
    version="0.2.0",
    description="Khatib's operational space framework on Simbody, verified (Python module)",
    license="see the repository",
    python_requires=">=3.8",
    install_requires=["numpy"],
    ext_modules=[Extension("opspace._opspace", sources=[])],
    cmdclass={"build_ext": CMakeBuild},
    zip_safe=False,
    options={"build": {"build_base": str(STAGING / "setuptools")}, "egg_info": {"egg_base": str(STAGING)}},
)
