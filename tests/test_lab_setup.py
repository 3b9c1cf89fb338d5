"""The set-up's JupyterLab renders MyST: jupyterlab-myst is installed, enabled and compatible.

``scripts/setup-env`` installs JupyterLab and jupyterlab-myst from
``requirements.lock`` (the package's ``lab`` extra for students).  A
JupyterLab too new for the extension lists it as "not compatible", and the
chapters' MyST markup then shows raw; this test catches that.  About 3 s.
"""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def test_jupyterlab_myst_is_enabled_and_compatible():
    pytest.importorskip("jupyterlab")
    jupyter = Path(sys.executable).with_name("jupyter")
    proc = subprocess.run([str(jupyter), "labextension", "list"], capture_output=True, text=True,
                          timeout=120)
    text = re.sub(r"\x1b\[[0-9;]*m", "", proc.stdout + proc.stderr)
    line = next((ln for ln in text.splitlines() if "jupyterlab-myst" in ln and " v" in ln), "")
    assert "enabled" in line and "OK" in line, text
    assert "is not compatible" not in text, text


def test_lock_pins_the_lab():
    lock = (ROOT / "requirements.lock").read_text(encoding="utf-8").lower()
    for name in ("jupyterlab==", "jupyterlab_myst==", "sphinx-exercise==", "pooch==", "otter-grader=="):
        assert re.search(rf"^{re.escape(name)}", lock, re.M), name
