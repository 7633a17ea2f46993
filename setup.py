# SPDX-License-Identifier: MIT
# `pip install .` for the Python module bodyfit (README "Python"): builds the CMake target
# bodyfit_python (python/CMakeLists.txt) with the interpreter that runs pip, and puts the package
# python/bodyfit/, the extension and the assets it loads by default (assets/body_model, assets/lifter,
# assets/prior, found beside the extension: core/asset_paths.h) into the wheel. Nothing is
# downloaded: use `pip install --no-build-isolation --no-index .` in a venv made with
# --system-site-packages, so that Debian's setuptools, wheel and numpy are used.
# Extra CMake arguments: $CMAKE_ARGS (e.g. -DCMAKE_CXX_COMPILER_LAUNCHER=ccache); build jobs: $CMAKE_BUILD_PARALLEL_LEVEL.
import os
import pathlib
import re
import shlex
import shutil
import subprocess
import sys

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

ROOT = pathlib.Path(__file__).resolve().parent
VERSION = re.search(r"project\(bodyfit VERSION ([0-9.]+)", (ROOT / "CMakeLists.txt").read_text()).group(1)


class CMakeBuild(build_ext):
    def build_extension(self, ext):
        target = pathlib.Path(self.get_ext_fullpath(ext.name)).resolve()
        build = pathlib.Path(self.build_temp).resolve() / "cmake"
        subprocess.run(["cmake", "-S", str(ROOT), "-B", str(build), "-DCMAKE_BUILD_TYPE=Release",
                        f"-DPython3_EXECUTABLE={sys.executable}", "-DBODYFIT_PYTHON=ON", "-DBODYFIT_BUILD_TESTS=OFF",
                        "-DBODYFIT_BUILD_TOOLS=OFF", *shlex.split(os.environ.get("CMAKE_ARGS", ""))], check=True)
        jobs = os.environ.get("CMAKE_BUILD_PARALLEL_LEVEL", str(os.cpu_count() or 1))
        subprocess.run(["cmake", "--build", str(build), "--target", "bodyfit_python", "-j", jobs], check=True)
        built = sorted((build / "python" / "bodyfit").glob("_bodyfit*.so"))
        if len(built) != 1:
            sys.exit(f"setup.py: expected one _bodyfit*.so in {build / 'python' / 'bodyfit'}, found {len(built)}")
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(built[0], target)
        for folder in ("body_model", "prior", "lifter"):
            shutil.copytree(ROOT / "assets" / folder, target.parent / "assets" / folder, dirs_exist_ok=True)


setup(
    name="bodyfit",
    version=VERSION,
    description="Fit a 3D human body model to 2D keypoints (SMPLify-style), with Pose-NDF and GMM pose priors",
    license="MIT",
    packages=["bodyfit"],
    package_dir={"bodyfit": "python/bodyfit"},
    ext_modules=[Extension("bodyfit._bodyfit", sources=[])],
    cmdclass={"build_ext": CMakeBuild},
    options={"build": {"build_base": "build-python"}, "egg_info": {"egg_base": "build-python"}},
    python_requires=">=3.9",
    install_requires=["numpy"],
    zip_safe=False,
)
