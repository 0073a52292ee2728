"""`cmake --install` puts the package where the interpreter finds it."""

import os
import subprocess
import sys
import sysconfig

import pytest

BUILD = os.environ.get("BIOTRACK_BUILD_DIR")
CMAKE = os.environ.get("BIOTRACK_CMAKE_COMMAND", "cmake")
SITE = os.environ.get("BIOTRACK_PYTHON_INSTALL_DIR")


@pytest.mark.skipif(not BUILD or not SITE, reason="needs ctest's build folder")
def test_the_installed_package_imports_and_runs(tmp_path):
    prefix = tmp_path / "prefix"
    r = subprocess.run([CMAKE, "--install", BUILD, "--prefix", str(prefix)], capture_output=True,
                       text=True)
    assert r.returncode == 0, r.stderr
    site = prefix / SITE
    assert (site / "biotrack" / "__init__.pyi").exists()
    env = dict(os.environ, PYTHONPATH=str(site))
    code = ("import biotrack, sys; "
            "run = biotrack.simulate({'simulation': {'duration': 1.0}}); "
            "print(biotrack.__file__, run.status)")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env,
                       cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    path, status = r.stdout.split()
    assert path.startswith(str(site)) and status == "ok"


@pytest.mark.skipif(sysconfig.get_default_scheme() != "posix_local", reason="Debian's python")
def test_the_install_folder_under_usr_local_is_on_debians_sys_path():
    assert SITE, "needs ctest's environment"
    assert os.path.join("/usr/local", SITE) in sys.path
