# Builds the extension maherp._maherp with the project's own CMake (no network, no build
# dependency beyond setuptools, CMake and a compiler) and installs it beside the package's
# pure-Python part, stubs and py.typed marker.
#
#   pip install --no-build-isolation ./python               # into the current environment
#   pip install --no-build-isolation --target DIR ./python  # into DIR
#
# MAHERP_PYTHON_BUILD_DIR: the CMake build folder to use (default python/build/cmake); an already
# configured one (e.g. build/dev) is only built, not configured again.
import glob
import os
import shutil
import subprocess
import sys

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

here = os.path.dirname(os.path.abspath(__file__))


def require(module, what, debian):
    """Stops with a clear message when the interpreter lacks a package the build needs (with
    --no-build-isolation, pip installs neither the build requirements nor the dependencies)."""
    try:
        __import__(module)
    except ImportError:
        sys.exit(f"maherp: {sys.executable} has no '{module}' module, which {what}: install it "
                 f"(apt-get install {debian}, or {sys.executable} -m pip install {module}) and "
                 "run pip again")


# pip builds a wheel, and its metadata through the wheel command; this setuptools needs the `wheel`
# package for both (without it: "invalid command 'bdist_wheel'").
if {"bdist_wheel", "dist_info", "editable_wheel"} & set(sys.argv[1:]):
    require("wheel", "pip needs to build the package", "python3-wheel")

root = os.path.dirname(here)


class cmake_build_ext(build_ext):
    def build_extension(self, ext):
        require("numpy", "the module's functions take and return", "python3-numpy")
        build_dir = os.environ.get("MAHERP_PYTHON_BUILD_DIR") or os.path.join(here, "build", "cmake")
        build_dir = os.path.abspath(build_dir)
        if not os.path.exists(os.path.join(build_dir, "CMakeCache.txt")):
            configure = [
                "cmake", "-S", root, "-B", build_dir,
                "-DCMAKE_BUILD_TYPE=Release",
                "-DMAHERP_BUILD_PYTHON=ON",
                "-DMAHERP_BUILD_TESTS=OFF",
                "-DMAHERP_BUILD_CLI=OFF",
                "-DMAHERP_BUILD_SIM=OFF",
                "-DMAHERP_BUILD_TRAINING=OFF",
                "-DPython3_EXECUTABLE=" + sys.executable,
            ]
            if shutil.which("ninja"):
                configure += ["-G", "Ninja"]
            if shutil.which("ccache"):
                configure.append("-DCMAKE_CXX_COMPILER_LAUNCHER=ccache")
            subprocess.check_call(configure)
        jobs = os.environ.get("CMAKE_BUILD_PARALLEL_LEVEL") or str(os.cpu_count() or 2)
        subprocess.check_call(["cmake", "--build", build_dir, "--target", "maherp_python", "-j", jobs])
        built = glob.glob(os.path.join(build_dir, "python", "maherp", "_maherp*.so"))
        if len(built) != 1:
            raise RuntimeError(f"expected one built extension in {build_dir}/python/maherp, found {built}")
        target = self.get_ext_fullpath(ext.name)
        os.makedirs(os.path.dirname(target), exist_ok=True)
        shutil.copyfile(built[0], target)


setup(
    packages=["maherp"],
    package_data={"maherp": ["*.pyi", "py.typed"]},
    ext_modules=[Extension("maherp._maherp", sources=[])],
    cmdclass={"build_ext": cmake_build_ext},
    zip_safe=False,
)
