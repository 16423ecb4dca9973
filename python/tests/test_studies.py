"""Studies from Python: run_study writes the run folder `opspace study run` writes; load_run
reads it as a DataFrame (or a dict of arrays) with its manifest."""
import csv
import os

import numpy as np
import pytest

import opspace
from conftest import run_cli


def test_run_study_is_the_command_line_run(tmp_path):
    run = opspace.run_study("planar_2r_ellipses", out=str(tmp_path / "py"))
    run_cli("study", "run", "planar_2r_ellipses", "--out", tmp_path / "cli", "--quiet")
    with open(tmp_path / "cli" / "samples.csv") as f:
        rows = list(csv.reader(f))
    assert list(run.data.columns) == rows[0] and len(run.data) == len(rows) - 1 == 225
    values = np.array(rows[1:], dtype=float)
    for j, name in enumerate(rows[0]):
        np.testing.assert_array_equal(run.data[name].to_numpy(), values[:, j], err_msg=name)
    assert run.manifest["study"] == "planar_2r_ellipses" and run.manifest["seed"] == 20261213
    assert run.result["samples"] == 225 and run.table == "samples.csv"
    # A rerun finds the folder complete; a dict of arrays without pandas' help.
    again = opspace.run_study("planar_2r_ellipses", out=str(tmp_path / "py"), as_frame=False)
    assert again.result["already_complete"] and isinstance(again.data, dict)
    np.testing.assert_array_equal(again.data["mass_anisotropy"], values[:, rows[0].index("mass_anisotropy")])


def test_a_spec_built_in_python(tmp_path):
    spec = {"study": {"name": "py_spec", "seed": 7, "chunk": 16},
            "system": {"type": "arm", "robot": "planar_2r", "tip": "tip", "task": "vx,vy"},
            "sweep": {"method": "random", "samples": 40},
            "record": {"quantities": ["tip_position", "singularity_measures"]}}
    run = opspace.run_study(spec, out=str(tmp_path / "s"))
    assert len(run.data) == 40 and "jacobian_measure" in run.data.columns
    with pytest.raises(opspace.BadInput, match="samples"):
        opspace.run_study({**spec, "sweep": {"method": "random", "samples": -3}}, out=str(tmp_path / "t"))


def test_load_run_bad_folders(tmp_path):
    with pytest.raises(opspace.BadInput, match="no such directory"):
        opspace.load_run(tmp_path / "nothing")
    (tmp_path / "empty").mkdir()
    with pytest.raises(opspace.BadInput, match="no manifest.json"):
        opspace.load_run(tmp_path / "empty")
    (tmp_path / "empty" / "manifest.json").write_text("{")
    with pytest.raises(opspace.BadInput, match="not JSON"):
        opspace.load_run(tmp_path / "empty")
    assert "planar_2r_ellipses" in opspace.builtin_studies()


def test_the_work_bounds_are_the_commands_and_raised_by_keywords(tmp_path):
    # planar_2r_ellipses has 225 samples: a bound of 100 refuses it before anything is written.
    with pytest.raises(opspace.BadInput, match=r"225 samples .* more than --max-samples = 100; give --max-samples \(Python: max_samples=\)"):
        opspace.run_study("planar_2r_ellipses", out=str(tmp_path / "r"), max_samples=100)
    assert not os.path.exists(tmp_path / "r")
    with pytest.raises(opspace.BadInput, match="samples.csv would be about"):
        opspace.run_study("planar_2r_ellipses", out=str(tmp_path / "r"), max_output_bytes=1000)
    with pytest.raises(opspace.BadInput, match=r"--max-samples must be a number in \[1, 1e15\]"):
        opspace.run_study("planar_2r_ellipses", out=str(tmp_path / "r"), max_samples=float("nan"))
    assert not os.path.exists(tmp_path / "r")
    run = opspace.run_study("planar_2r_ellipses", out=str(tmp_path / "r"), max_samples=225)
    assert len(run.data) == 225
    with pytest.raises(opspace.BadInput, match="max_samples: cannot use a str here"):
        opspace.run_study("planar_2r_ellipses", out=str(tmp_path / "s"), max_samples="many")
