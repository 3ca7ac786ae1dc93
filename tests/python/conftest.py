"""Shared pieces of the Python package's tests: the command line next to
it (for round trips) and one short outer-spall simulation."""

import json
import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]

# A short record of the paper's Fig. 12 case with a 1 × 0.1 mm outer-race
# spall at 15,000 r/min: 0.06 s hold 6 cage periods (FTF ≈ 100 Hz), enough
# for the envelope spectrum to resolve BPFO.
SPALL = {
    "defect.race": "outer",
    "defect.angle_deg": 100,
    "simulation.settle_s": 0.02,
    "simulation.duration_s": 0.06,
}


def cli_path() -> pathlib.Path:
    p = pathlib.Path(os.environ.get("BALLPASS_BIN", ROOT / "target" / "release" / "ballpass"))
    if not p.exists():
        pytest.fail(f"the command line is needed for the round trips: {p} is missing (cargo build --release, or set BALLPASS_BIN)")
    return p


def cli(*args, check=True):
    """Runs `ballpass ARGS`; returns the completed process."""
    r = subprocess.run([str(cli_path()), *map(str, args)], capture_output=True, text=True, cwd=ROOT)
    if check and r.returncode != 0:
        raise AssertionError(f"ballpass {' '.join(map(str, args))} failed ({r.returncode}): {r.stderr}")
    return r


def cli_json(*args):
    return json.loads(cli(*args, "--json").stdout)


def sets(d):
    """A set dict as the command line's --set flags."""
    out = []
    for k, v in d.items():
        out += ["--set", f"{k}={json.dumps(v) if isinstance(v, str) else v}"]
    return out


@pytest.fixture(scope="session")
def spall():
    import ballpass

    return ballpass.simulate(set=SPALL, backend="cpu")
