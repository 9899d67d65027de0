"""Shared fixtures: the repository, the `maglev` binary the Python results are compared with."""

import json
import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


def _binary() -> pathlib.Path:
    if os.environ.get("MAGLEV_BIN"):
        return pathlib.Path(os.environ["MAGLEV_BIN"])
    target = pathlib.Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
    if not target.is_absolute():
        target = ROOT / target
    return target / "release" / "maglev"


@pytest.fixture(scope="session")
def root() -> pathlib.Path:
    return ROOT


@pytest.fixture(scope="session")
def cli():
    """Run the `maglev` binary (built by `cargo build --release`, or $MAGLEV_BIN) in a folder."""
    exe = _binary()
    if not exe.is_file():
        pytest.fail(f"the maglev binary is not at {exe}: run `cargo build --release` first (scripts/test does)")

    def run(args, cwd, ok=(0,)):
        p = subprocess.run([str(exe), *args], cwd=cwd, capture_output=True, text=True)
        assert p.returncode in ok, f"maglev {' '.join(args)} exited {p.returncode}:\n{p.stderr}"
        return p

    return run


def read_json(path):
    with open(path, encoding="utf-8") as f:
        return json.load(f)
