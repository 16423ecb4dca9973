"""opspace.view and opspace.view_run (docs/viewer.md): the page is the one `opspace view` writes
for the same robot and configuration (the same scene, byte for byte), it displays inline in
Jupyter through _repr_html_, and bad arguments are BadInput naming the argument."""
import html
import json
import re
from pathlib import Path

import numpy as np
import pytest

import opspace
from conftest import run_cli

Q = np.array([0.3, -0.4, 0.2, -2.0, 0.1, 1.9, 0.6])

try:  # without the viewer's bundle (no Node.js or npm ci at build time) there is nothing to test
    opspace.view(opspace.Model.shipped("planar_2r"), np.zeros(2))
except opspace.IoError as e:
    pytest.skip(str(e), allow_module_level=True)


def scene_of(page):
    m = re.search(r'<script type="application/json" class="opspace-scene">(.*?)</script>', page, re.S)
    return json.loads(m.group(1).replace("<\\/", "</"))


def test_view_is_the_commands_page_and_displays_inline(tmp_path):
    model = opspace.Model.shipped("panda")
    v = opspace.view(model, Q)
    out = tmp_path / "cli.html"
    run_cli("view", "panda", "--tip", model.points[0].link, "--q", ",".join(repr(x) for x in Q), "--out", out)
    ours, theirs = scene_of(v.html), scene_of(out.read_text())
    # The same links, poses and ellipsoids (the titles differ: the command names the tip).
    assert ours["links"] == theirs["links"] and ours["camera"] == theirs["camera"]
    assert ours["frames"][0]["poses"] == theirs["frames"][0]["poses"]
    assert ours["frames"][0]["overlays"] == theirs["frames"][0]["overlays"]
    shown = v._repr_html_()
    assert shown.startswith("<iframe srcdoc=") and html.unescape(shown.split('srcdoc="', 1)[1].split('" style=')[0]) == v.html
    saved = v.save(tmp_path / "v.html")
    assert open(saved, encoding="utf-8").read() == v.html
    bare = opspace.view(model, Q, points=False)
    assert not any(o["type"] == "ellipsoid" for o in scene_of(bare.html)["frames"][0]["overlays"])


def test_view_run_plays_a_simulation_run(tmp_path):
    scenario = Path(__file__).resolve().parents[2] / "studies" / "scenarios" / "puma_joint_pd.toml"
    run = opspace.simulate(str(scenario), out=str(tmp_path / "run"), duration=0.05, as_frame=False)
    v = opspace.view_run(tmp_path / "run")
    s = scene_of(v.html)
    assert len(s["frames"]) == len(run.data["t"]) and s["timed"] is True
    assert any(p["title"] == "joint torques" for p in s["plots"])


@pytest.mark.parametrize("kwargs, words", [
    (dict(size=(10, 10)), "size"),
    (dict(size="big"), "size"),
    (dict(ellipsoid_scale=-1.0), "ellipsoid_scale"),
    (dict(ellipsoid_scale=float("nan")), "ellipsoid_scale"),
    (dict(eta=0.0), "eta"),
    (dict(package_path="=x"), "package_path"),
])
def test_bad_arguments_are_bad_input_naming_them(kwargs, words):
    model = opspace.Model.shipped("panda")
    with pytest.raises(opspace.BadInput, match=words):
        opspace.view(model, Q, **kwargs)


def test_bad_q_model_and_folder():
    model = opspace.Model.shipped("panda")
    with pytest.raises(opspace.BadInput, match="q"):
        opspace.view(model, [1.0, 2.0])
    with pytest.raises(opspace.BadInput, match="q"):
        opspace.view(model, np.full(7, np.nan))
    with pytest.raises(opspace.BadInput, match="opspace.Model"):
        opspace.view("panda", Q)
    with pytest.raises(opspace.BadInput, match="does not exist"):
        opspace.view_run("/nonexistent/run")
    with pytest.raises(opspace.BadInput, match="max_frames"):
        opspace.view_run("/nonexistent/run", max_frames=2.5)
