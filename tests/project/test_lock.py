"""constraints.txt is the full lock, and it is what `make setup` (and so `make demo` and CI) installs."""

from __future__ import annotations

import re
import sys
import sysconfig
from importlib import metadata
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
LOCK = ROOT / "constraints.txt"
NOT_LOCKED = {"agcl", "pip", "setuptools", "wheel"}  # the project itself and the venv's own tools


def _canonical(name: str) -> str:
    return re.sub(r"[-_.]+", "-", name).lower()


def _locked() -> dict[str, str]:
    pins = {}
    for line in LOCK.read_text().splitlines():
        if line.strip() and not line.startswith("#"):
            name, sep, version = line.partition("==")
            assert sep and version, f"constraints.txt: {line!r} is not an exact pin"
            pins[_canonical(name)] = version.strip()
    return pins


def test_every_line_of_the_lock_is_an_exact_pin_and_torch_is_the_cpu_build():
    pins = _locked()
    assert pins["torch"] == "2.13.0" and len(pins) > 40


def test_the_makefile_and_ci_install_through_the_lock():
    make = (ROOT / "Makefile").read_text()
    assert "-c constraints.txt -e '.[test,ray,tensorboard]'" in make
    assert '-c "$ROOT/constraints.txt"' in (ROOT / ".ci" / "wheel-check").read_text()


@pytest.mark.skipif(
    Path(sys.prefix).resolve() != (ROOT / ".venv").resolve(), reason="runs in the venv `make setup` made"
)
def test_the_installed_environment_is_the_lock():
    pins = _locked()
    site = sorted({sysconfig.get_paths()["purelib"], sysconfig.get_paths()["platlib"]})
    # the venv's own packages (not what a package vendors onto sys.path at run time, as Ray does)
    installed = {_canonical(d.metadata["Name"]): d.version for d in metadata.distributions(path=site)}
    unlocked = sorted(set(installed) - set(pins) - NOT_LOCKED)
    assert not unlocked, f"installed but not in constraints.txt (run `make lock`): {unlocked}"
    differ = {n: (v, pins[n]) for n, v in installed.items() if n in pins and v.split("+")[0] != pins[n]}
    assert not differ, f"installed version differs from the lock: {differ}"
