"""Run folders from Python: run a study spec or a scenario and load what they wrote.

A run folder holds one tidy CSV (samples.csv for a study, trajectory.csv for a simulation,
summary.csv for a study driver run) and manifest.json (inputs, seed, version). load_run reads
both: the table as a pandas.DataFrame when pandas is installed (Debian python3-pandas), else a
dict of numpy arrays, one per column.
"""
import csv
import json
import os
import tempfile
from dataclasses import dataclass, field
from typing import Any, Dict, Optional, Union

import numpy as np

from . import _opspace, _toml

_TABLES = ("samples.csv", "trajectory.csv", "summary.csv")


@dataclass
class Run:
    """A run folder read back: `data` (DataFrame or dict of arrays), `manifest` (dict), `folder`."""

    data: Any
    manifest: Dict[str, Any]
    folder: str
    table: str
    files: list = field(default_factory=list)
    result: Dict[str, Any] = field(default_factory=dict)


@dataclass
class ScenarioRun:
    """A simulated scenario: the trajectory's columns (DataFrame or dict of arrays), the manifest,
    whether the run completed (else `message` says why; the partial trajectory is kept)."""

    data: Any
    manifest: Dict[str, Any]
    completed: bool
    message: str
    t_end: float
    stats: Dict[str, Any]
    folder: Optional[str]


def _frame(columns: Dict[str, np.ndarray], as_frame: Optional[bool]):
    if as_frame is False:
        return columns
    try:
        import pandas
    except ImportError:
        if as_frame:
            raise
        return columns
    return pandas.DataFrame(columns)


def _read_table(path: str) -> Dict[str, np.ndarray]:
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    if not rows:
        raise _opspace.BadInput(f"{path}: the table is empty (no header)")
    header, body = rows[0], rows[1:]
    columns: Dict[str, np.ndarray] = {}
    for j, name in enumerate(header):
        cells = [r[j] if j < len(r) else "" for r in body]
        try:
            columns[name] = np.array([float(c) for c in cells], dtype=np.float64)
        except ValueError:
            columns[name] = np.array(cells, dtype=object)
    return columns


def load_run(folder: Union[str, os.PathLike], as_frame: Optional[bool] = None) -> Run:
    """Reads a run folder written by `opspace study run`, `opspace simulate`, run_study or simulate.

    as_frame: True for a pandas.DataFrame (an ImportError without pandas), False for a dict of
    numpy arrays, None (default) for a DataFrame when pandas is installed.
    """
    folder = os.fspath(folder)
    if not os.path.isdir(folder):
        raise _opspace.BadInput(f"{folder}: not a run folder (no such directory)")
    manifest_path = os.path.join(folder, "manifest.json")
    if not os.path.isfile(manifest_path):
        raise _opspace.BadInput(f"{folder}: not a run folder (no manifest.json)")
    with open(manifest_path) as f:
        try:
            manifest = json.load(f)
        except json.JSONDecodeError as e:
            raise _opspace.BadInput(f"{manifest_path}: not JSON ({e})") from None
    for table in _TABLES:
        path = os.path.join(folder, table)
        if os.path.isfile(path):
            break
    else:
        raise _opspace.BadInput(f"{folder}: no table in it (looked for {', '.join(_TABLES)})")
    return Run(data=_frame(_read_table(path), as_frame), manifest=manifest, folder=folder, table=table,
               files=sorted(os.listdir(folder)))


def _as_file(doc: Union[str, os.PathLike, dict], suffix: str, tmp: list) -> str:
    if isinstance(doc, dict):
        fd, path = tempfile.mkstemp(prefix="opspace-", suffix=suffix)
        with os.fdopen(fd, "w") as f:
            f.write(_toml.dumps(doc))
        tmp.append(path)
        return path
    return os.fspath(doc)


def run_study(spec: Union[str, os.PathLike, dict], out: Optional[str] = None, *, out_root: str = "notebooks-data",
              run_id: str = "", samples: int = 0, threads: int = 0, shard: str = "1/1", route: str = "kernel",
              plots: bool = False, quiet: bool = True, as_frame: Optional[bool] = None,
              max_samples: Optional[float] = None, max_output_bytes: Optional[float] = None) -> Run:
    """Runs a study spec as `opspace study run` does and loads its folder.

    spec: a shipped study name (builtin_studies()), a spec file, or the spec as a dict of tables
    (written to a temporary TOML file). out: the run folder (default out_root/<study>/<run id>).
    Resumes a folder a killed run left, as the command does. The study's own numbers are in
    .data; what the run did (samples computed, chunks resumed) in .result. max_samples and
    max_output_bytes raise the work bounds (defaults 1e9 samples, 8e9 bytes of samples.csv), as
    the command's --max-samples and --max-output-bytes do; a study beyond them is a BadInput.
    """
    tmp: list = []
    try:
        path = _as_file(spec, ".toml", tmp)
        result = _opspace._run_study(path, os.fspath(out) if out else "", os.fspath(out_root), run_id, samples,
                                     threads, shard, route, plots, quiet, max_samples, max_output_bytes)
    finally:
        for p in tmp:
            os.unlink(p)
    run = load_run(result["folder"], as_frame)
    run.result = result
    return run


def simulate(scenario: Union[str, os.PathLike, dict], out: Optional[str] = None, *, quiet: bool = True,
             as_frame: Optional[bool] = None, max_servo_ticks: Optional[float] = None,
             max_output_rows: Optional[float] = None, max_output_bytes: Optional[float] = None,
             **overrides) -> ScenarioRun:
    """Runs a scenario as `opspace simulate` does and returns its trajectory.

    scenario: a scenario file (studies/scenarios/*.toml) or the same thing as a dict of tables
    (URDF paths in it are best absolute, or shipped names). out: keep the run folder there
    (default: a temporary folder, removed). overrides: integrator, duration, estimate_mass_scale,
    tension_ki, split, decoupling, velocity_terms, parameter_rate, k_dextrous, k_limit, strategy,
    null_space (the command's options).
    max_servo_ticks, max_output_rows and max_output_bytes raise the work bounds (defaults 1e8
    ticks, 1e7 rows, 4e9 bytes), as the command's flags of those names do.
    """
    tmp: list = []
    try:
        path = _as_file(scenario, ".toml", tmp)
        r = _opspace._simulate_scenario(path, os.fspath(out) if out else "", overrides, quiet, max_servo_ticks,
                                        max_output_rows, max_output_bytes)
    finally:
        for p in tmp:
            os.unlink(p)
    return ScenarioRun(data=_frame(r["columns"], as_frame), manifest=json.loads(r["manifest"]), completed=r["completed"],
                       message=r["message"], t_end=r["t_end"], stats=r["stats"], folder=r["folder"])
