"""``python -m runimpact download-data``: the command line around runimpact.data.download.

Offline: the figshare record is the local HTTP stand-in of
``tests/test_data_download.py`` (its ``server`` fixture), serving small
synthetic files in the published formats.
"""

from __future__ import annotations

import hashlib
import subprocess
import sys

from runimpact import data
from runimpact.__main__ import main

from test_data_download import server  # noqa: F401  (the fixture)


def test_download_data_into_dest(server, tmp_path, monkeypatch, capsys):  # noqa: F811
    monkeypatch.delenv(data.ENV_VAR, raising=False)
    dest = tmp_path / "rbds"
    assert main(["download-data", "--dest", str(dest), "--api", server.api]) == 0
    for name in data.BOOK_FILES:
        assert (dest / name).read_bytes() == server.files[name]
    assert (dest / "subjects.csv").is_file()
    assert data.load_forces(8, 3.5, path=dest).mass == 69.0      # the loader reads the download
    out = capsys.readouterr().out
    assert f"RBDS files in {dest.resolve()}" in out
    # A directory the library would not find by itself: the command says how to point it there.
    assert f"set {data.ENV_VAR}={dest.resolve()}" in out
    # Cached: a second run fetches nothing; with RUNIMPACT_DATA there, no hint is needed.
    server.requests.clear()
    monkeypatch.setenv(data.ENV_VAR, str(dest))
    assert main(["download-data", "--dest", str(dest), "--api", server.api]) == 0
    assert not [p for p in server.requests if p.startswith("/files/")]
    assert data.ENV_VAR not in capsys.readouterr().out


def test_download_data_default_directory(server, tmp_path, monkeypatch, capsys):  # noqa: F811
    monkeypatch.delenv(data.ENV_VAR, raising=False)
    monkeypatch.setenv(data.DOWNLOAD_ENV, str(tmp_path / "cache"))
    assert main(["download-data", "--api", server.api]) == 0
    cache = data.default_download_dir()
    assert cache == (tmp_path / "cache").resolve()
    assert all((cache / n).is_file() for n in data.BOOK_FILES)
    assert f"RBDS files in {cache}" in capsys.readouterr().out


def test_download_data_fails_with_a_message(server, tmp_path, capsys):  # noqa: F811
    server.md5["RBDS008runT35forces.txt"] = hashlib.md5(b"something else").hexdigest()
    assert main(["download-data", "--dest", str(tmp_path), "--api", server.api]) == 2
    err = capsys.readouterr().err
    msg = next(ln for ln in err.splitlines() if ln.startswith("runimpact download-data: error:"))
    assert "hash" in msg.lower() and "RBDS008runT35forces.txt" in err
    assert not (tmp_path / "RBDS008runT35forces.txt").exists()
    # No record at all (nothing listens on port 9): exit 2, and what to do instead.
    assert main(["download-data", "--dest", str(tmp_path / "x"), "--api", "http://127.0.0.1:9/v2"]) == 2
    assert "by hand" in capsys.readouterr().err


def test_download_data_is_a_command_of_the_module():
    r = subprocess.run([sys.executable, "-m", "runimpact", "download-data", "--help"],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert "--dest DIR" in r.stdout and "figshare" in r.stdout
