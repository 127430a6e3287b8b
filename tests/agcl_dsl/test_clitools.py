"""run_command's exit codes as the interpreter reports them: a handled Ctrl-C ends `python -m` with 75."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from agcl_dsl.clitools import EXIT_INTERRUPTED

ROOT = Path(__file__).parents[2]

MODULE = """\
import argparse
import sys

from agcl_dsl.clitools import run_command


def run(args):
    {body}


parser = argparse.ArgumentParser()
parser.set_defaults(run=run)
if __name__ == "__main__":
    sys.exit(run_command("prog", parser, []))
"""

# where the KeyboardInterrupt is raised: plain code, and inside an exec of a string (dataclasses and
# namedtuple build methods so; a Ctrl-C during a lazy import lands there)
BODIES = {"plain": "raise KeyboardInterrupt", "inside exec": 'exec("raise KeyboardInterrupt")'}


@pytest.mark.parametrize("where", list(BODIES))
def test_a_handled_ctrl_c_ends_python_dash_m_with_75(tmp_path, where):
    (tmp_path / "interrupted_prog.py").write_text(MODULE.replace("{body}", BODIES[where]))
    env = {**os.environ, "PYTHONPATH": os.pathsep.join((str(tmp_path), str(ROOT)))}
    done = subprocess.run(
        [sys.executable, "-m", "interrupted_prog"], env=env, capture_output=True, text=True, timeout=120
    )
    assert (done.returncode, done.stderr.strip()) == (EXIT_INTERRUPTED, "prog: interrupted")
