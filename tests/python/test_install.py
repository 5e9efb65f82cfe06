"""cmake --install puts a usable package under PREFIX/NLOCSM_PYTHON_INSTALL_DIR."""

import os
import subprocess
import sys
from pathlib import Path

import pytest

BUILD_DIR = os.environ.get("NLOCSM_BUILD_DIR")
CMAKE = os.environ.get("NLOCSM_CMAKE", "cmake")


@pytest.mark.skipif(not BUILD_DIR, reason="needs NLOCSM_BUILD_DIR (set by CTest)")
def test_install_component_python(tmp_path):
    prefix = tmp_path / "prefix"
    subprocess.run([CMAKE, "--install", BUILD_DIR, "--component", "python", "--prefix", str(prefix)],
                   check=True, capture_output=True, timeout=300)
    package = prefix / "lib/python3/dist-packages/nlocsm"
    names = sorted(p.name for p in package.iterdir())
    assert names[:1] == ["__init__.py"] and "_nlocsm.pyi" in names and "py.typed" in names
    assert any(n.startswith("_nlocsm.") and n.endswith(".so") for n in names), names
    # Imported from the install, not from the build tree on this process's PYTHONPATH.
    env = dict(os.environ, PYTHONPATH=str(package.parent))
    code = ("import nlocsm, numpy as np; print(nlocsm.__file__); "
            "g = nlocsm.Grid(np.full((20, 20), 0.1), 0.05); "
            "print(nlocsm.ScanMatcher(g).match(np.zeros((0, 2)), (0.5, 0.5, 0)).status)")
    out = subprocess.run([sys.executable, "-c", code], env=env, cwd=tmp_path, check=True,
                         capture_output=True, text=True, timeout=120).stdout.split()
    assert Path(out[0]).resolve() == (package / "__init__.py").resolve()
    assert out[1] == "no_points"
