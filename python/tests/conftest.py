"""Shared fixtures: the command-line route (OPSPACE_CLI, the `opspace` executable of the same
build) that the module's numbers are checked against, and seeded configurations."""
import json
import os
import subprocess

import numpy as np
import pytest

import opspace


def _cli() -> str:
    path = os.environ.get("OPSPACE_CLI")
    if not path or not os.path.isfile(path):
        pytest.fail("OPSPACE_CLI must name the opspace executable of this build (ctest sets it)")
    return path


@pytest.fixture(scope="session")
def cli():
    return _cli()


def run_cli(*args, check=True):
    """Runs the opspace command; returns the CompletedProcess (stdout, stderr as text)."""
    p = subprocess.run([_cli(), *map(str, args)], capture_output=True, text=True)
    if check and p.returncode != 0:
        raise AssertionError(f"opspace {' '.join(map(str, args))} failed ({p.returncode}): {p.stderr}")
    return p


def cli_json(*args):
    return json.loads(run_cli(*args, "--json").stdout)


def numbers(v):
    return ",".join(repr(float(x)) for x in v)


def configurations(model, count, seed):
    """Seeded configurations within the limits (+-pi where unlimited), the limits themselves, and
    q = 0 (a folded or stretched pose for most arms)."""
    rng = np.random.default_rng(seed)
    lo = np.where(np.isfinite(model.lower_limits), model.lower_limits, -np.pi)
    hi = np.where(np.isfinite(model.upper_limits), model.upper_limits, np.pi)
    qs = [rng.uniform(lo, hi) for _ in range(count)]
    qs += [lo.copy(), hi.copy(), np.zeros(model.nq)]
    return qs
