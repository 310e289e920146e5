"""Builds the `sacrwb` Python module with CMake for pip and `python3 -m build` (pyproject.toml).

The module is the CMake target `sacrwb_python` (python/CMakeLists.txt). It is built in the
folder SACRWB_BUILD_DIR names, by default `build` (the folder `bash scripts/build.sh` makes), so
that a tree already built installs in seconds; a folder not yet configured is configured as
scripts/build.sh does. The shipped models and configs go to PREFIX/share/sacrwb, where the
installed module looks for them (include/sacrwb/core/data_path.h).
"""

import os
import re
import shutil
import subprocess
import sysconfig

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

ROOT = os.path.dirname(os.path.abspath(__file__))


def project_version():
    """The version of CMakeLists.txt's project(), the one source of it."""
    with open(os.path.join(ROOT, "CMakeLists.txt"), encoding="utf-8") as f:
        match = re.search(r"project\(sacrwb VERSION ([0-9.]+)", f.read())
    if not match:
        raise RuntimeError("CMakeLists.txt: no project(sacrwb VERSION ...)")
    return match.group(1)


def data_files():
    """(PREFIX-relative folder, files) of models/ and configs/, under share/sacrwb."""
    out = []
    for top in ("models", "configs"):
        for folder, _, names in sorted(os.walk(os.path.join(ROOT, top))):
            files = [os.path.relpath(os.path.join(folder, n), ROOT) for n in sorted(names)]
            if files:
                out.append((os.path.join("share", "sacrwb", os.path.relpath(folder, ROOT)), files))
    return out


class CMakeBuild(build_ext):
    """Builds the module with CMake and copies it where setuptools packs it."""

    def build_extension(self, ext):
        build_dir = os.path.abspath(os.environ.get("SACRWB_BUILD_DIR", os.path.join(ROOT, "build")))
        if not os.path.exists(os.path.join(build_dir, "CMakeCache.txt")):
            generator = ["-G", "Ninja"] if shutil.which("ninja") else []
            subprocess.run(["cmake", "-S", ROOT, "-B", build_dir, *generator,
                            "-DCMAKE_BUILD_TYPE=Release", "-DSACRWB_PYTHON=ON"], check=True)
        jobs = os.environ.get("SACRWB_JOBS", "2")
        subprocess.run(["cmake", "--build", build_dir, "--parallel", jobs,
                        "--target", "sacrwb_python"], check=True)
        built = [n for n in os.listdir(os.path.join(build_dir, "python"))
                 if n.startswith("sacrwb.") and n.endswith(".so")]
        if len(built) != 1:
            raise RuntimeError(f"{build_dir}/python: expected one sacrwb*.so, found {built}")
        suffix = sysconfig.get_config_var("EXT_SUFFIX")
        if not built[0].endswith(suffix):
            raise RuntimeError(
                f"{build_dir}/python/{built[0]} is built for another Python than this {suffix}: "
                "install with Debian's /usr/bin/python3 (a venv made with /usr/bin/python3 -m "
                "venv --system-site-packages), or give another SACRWB_BUILD_DIR")
        target = self.get_ext_fullpath(ext.name)
        os.makedirs(os.path.dirname(target), exist_ok=True)
        shutil.copyfile(os.path.join(build_dir, "python", built[0]), target)


# setuptools' own scratch folders, inside the CMake build folder rather than beside it.
SCRATCH = os.path.join("build", "setuptools")
os.makedirs(os.path.join(ROOT, SCRATCH), exist_ok=True)

setup(
    version=project_version(),
    options={"build": {"build_base": SCRATCH}, "egg_info": {"egg_base": SCRATCH}},
    ext_modules=[Extension("sacrwb", sources=[])],
    cmdclass={"build_ext": CMakeBuild},
    data_files=data_files(),
)
