"""Fixtures: the repository, the ``sss`` command line to compare against, small scenes."""

import json
import os
import signal
import subprocess
from pathlib import Path

import pytest

# A shell that starts the tests in the background (as CI does, beside another step) starts
# Python with SIGINT ignored, and then `_thread.interrupt_main()` does nothing: the Ctrl-C
# tests would wait for a run that never stops. Give SIGINT Python's own handler back.
signal.signal(signal.SIGINT, signal.default_int_handler)

REPO = Path(__file__).resolve().parents[3]
SCENES = REPO / "harness" / "scenes"

# A small scene (8 x 4 pixels, a shadow edge on a half-space) for quick renders.
SMALL_SCENE = """
[camera]
kind = "orthographic"
position = [0, 0, 10]
direction = [0, 0, -1]
up = [0, 1, 0]
width = 5
resolution = [8, 4]

[[light]]
kind = "point"
position = [70.71068, 0, 70.71068]
intensity = 10000

[[occluder]]
kind = "half_plane"
origin = [5, 0, 5]
normal = [0, 0, 1]
inward = [-1, 0, 0]

[surface]
kind = "halfspace"

[material]
sigma_a = 0.00990099
sigma_s = 0.990099

[render]
method = "hybrid"
spp = 16
seed = 1
"""


@pytest.fixture(scope="session")
def sss_bin():
    """The ``sss`` binary: $SSS_BIN if set (CI points it at the one `cargo test` built),
    else target/debug/sss, built here with cargo if need be."""
    given = os.environ.get("SSS_BIN")
    if given:
        path = Path(given)
        assert path.is_file(), f"SSS_BIN={given} is not a file"
        return path
    subprocess.run(
        ["cargo", "build", "-q", "-p", "sss-harness", "--bin", "sss"], cwd=REPO, check=True
    )
    return REPO / "target" / "debug" / "sss"


@pytest.fixture(scope="session")
def sss(sss_bin):
    """Runs ``sss ARGS…`` in the repository and returns its stdout (fails on an error)."""

    def run(*args):
        done = subprocess.run(
            [str(sss_bin), *map(str, args)], cwd=REPO, capture_output=True, text=True
        )
        assert done.returncode == 0, f"sss {' '.join(map(str, args))}: {done.stderr}"
        return done.stdout

    return run


@pytest.fixture(scope="session")
def sss_error(sss_bin):
    """Runs ``sss ARGS…``, expects exit code 2 and returns its one error line (without
    the ``error: `` in front)."""

    def run(*args):
        done = subprocess.run(
            [str(sss_bin), *map(str, args)], cwd=REPO, capture_output=True, text=True
        )
        assert done.returncode == 2, f"sss {' '.join(map(str, args))}: {done.stderr}"
        line = done.stderr.strip()
        assert line.startswith("error: "), line
        return line[len("error: ") :]

    return run


def without_seconds(d):
    """A result's JSON object without its wall-clock seconds (the only value that varies)."""
    if isinstance(d, list):
        return [without_seconds(x) for x in d]
    return {k: v for k, v in d.items() if k != "seconds"}


@pytest.fixture(scope="session")
def sss_json(sss):
    """``sss ARGS… --json`` parsed."""

    def run(*args):
        return json.loads(sss(*args, "--json"))

    return run


@pytest.fixture
def small_scene(tmp_path):
    """SMALL_SCENE as a file."""
    path = tmp_path / "small.toml"
    path.write_text(SMALL_SCENE)
    return path
