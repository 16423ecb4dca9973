"""`opspace view --run` of the two-Panda carry (a closed chain under the augmented-object
controller), played in headless Chromium (docs/viewer.md).

Played to its end at 50x, the page must stop on the last frame and draw the robot as the frame
that shows the run's last row directly; every link origin of that row, and the object's
recorded position (its free joint's coordinates in trajectory.csv), must project onto
link pixels by this folder's own camera model; and the last frame must differ from the first.
"""

import csv
import json
import os
import subprocess

import numpy as np
import pytest

import browser

OPSPACE = os.environ.get("OPSPACE_CLI", "build/studies/opspace")
SCENARIOS = os.environ.get("OPSPACE_SCENARIOS", os.path.join(os.path.dirname(__file__), "..", "..", "studies", "scenarios"))


def run(*args, check=True):
    r = subprocess.run([OPSPACE, *args], capture_output=True, text=True, timeout=600)
    if check and r.returncode != 0:
        raise AssertionError("opspace %s: exit %d\n%s" % (" ".join(args), r.returncode, r.stderr))
    return r


@pytest.fixture(scope="module")
def carry(tmp_path_factory):
    d = tmp_path_factory.mktemp("run")
    folder = d / "carry"
    run("simulate", os.path.join(SCENARIOS, "panda_pair_carry.toml"), "--duration", "0.4", "--out", str(folder), "--quiet")
    html = str(d / "carry.html")
    r = run("view", "--run", str(folder), "--out", html)
    assert "frames" in r.stdout
    with open(folder / "trajectory.csv") as f:
        rows = list(csv.DictReader(f))
    return d, folder, html, rows


def link_pixels_hit(scene, frame, mask, cam, points=()):
    misses = []
    for k, pose in enumerate(list(scene["frames"][frame]["poses"])):
        if not scene["links"][k]["shapes"]:  # a bare frame (the world joining the arms) is not drawn
            continue
        u, v = cam.pixel(pose[9:12])
        if 2 <= u < cam.w - 2 and 2 <= v < cam.h - 2 and not mask[int(v) - 2:int(v) + 3, int(u) - 2:int(u) + 3].any():
            misses.append((scene["links"][k]["name"], u, v))
    for p in points:
        u, v = cam.pixel(p)
        if not mask[int(v) - 2:int(v) + 3, int(u) - 2:int(u) + 3].any():
            misses.append(("point", u, v))
    return misses


def test_the_run_page_has_its_frames_plots_and_no_errors(carry):
    d, folder, html, rows = carry
    st, dom = browser.status(html)
    assert st["ready"] == 1 and st["errors"] == [], st
    scene = browser.scenes(html)[0]
    assert len(scene["frames"]) == len(rows)
    assert abs(scene["frames"][-1]["t"] - float(rows[-1]["t"])) < 1e-12
    titles = [p["title"] for p in scene["plots"]]
    assert "internal tension" in titles and "constraint error" in titles, titles
    assert dom.count('class="opspace-plot"') == len(titles)
    assert "Play" in dom


def test_played_to_the_end_it_shows_the_runs_last_configuration(carry):
    d, folder, html, rows = carry
    scene = browser.scenes(html)[0]
    last = len(scene["frames"]) - 1
    st, _ = browser.status(html, play=True, speed=50, test="flat")
    assert st["errors"] == [], st["errors"]
    view = st["views"][0]
    assert view.get("played") is True and view["frame"] == last, view
    played = browser.magenta(browser.crop(browser.screenshot(html, str(d / "played.png"), play=True, speed=50, test="flat"), view["canvas"]))
    direct = browser.magenta(browser.crop(browser.screenshot(html, str(d / "last.png"), frame="last", test="flat"), view["canvas"]))
    first = browser.magenta(browser.crop(browser.screenshot(html, str(d / "first.png"), frame=0, test="flat"), view["canvas"]))
    assert browser.iou(played, direct) > 0.995
    cam = browser.Camera(scene["camera"], view["width"], view["height"])
    # The object's position as the simulator recorded it (its free joint's x, y, z in trajectory.csv).
    cols = ("q_object_free/x", "q_object_free/y", "q_object_free/z")
    x_last = [float(rows[-1][c]) for c in cols]
    assert link_pixels_hit(scene, last, played, cam, [x_last]) == []
    # The run moved the object: the first frame's drawing is another one.
    x_first = [float(rows[0][c]) for c in cols]
    moved = np.linalg.norm(np.subtract(cam.pixel(x_last), cam.pixel(x_first)))
    assert moved > 3, "the object moved %.1f pixels: the test cannot tell the frames apart" % moved
    assert (played != first).sum() > 50


def test_the_check_fails_when_the_animation_stops_early(carry):
    # A wrong player that stops one third of the way: the same checks must fail.
    d, folder, html, rows = carry
    scene = browser.scenes(html)[0]
    early = len(scene["frames"]) // 3
    st, _ = browser.status(html, frame=early, test="flat")
    view = st["views"][0]
    shown = browser.magenta(browser.crop(browser.screenshot(html, str(d / "early.png"), frame=early, test="flat"), view["canvas"]))
    direct = browser.magenta(browser.crop(browser.screenshot(html, str(d / "last2.png"), frame="last", test="flat"), view["canvas"]))
    assert browser.iou(shown, direct) < 0.995


def test_a_run_folder_without_its_manifest_is_bad_input_and_writes_nothing(carry, tmp_path):
    d, folder, html, rows = carry
    broken = tmp_path / "broken"
    broken.mkdir()
    (broken / "trajectory.csv").write_text((folder / "trajectory.csv").read_text())
    out = tmp_path / "x.html"
    r = run("view", "--run", str(broken), "--out", str(out), check=False)
    assert r.returncode == 2 and "has no manifest.json" in r.stderr and not out.exists(), r.stderr
    m = json.loads((folder / "manifest.json").read_text())
    m["study"] = "panda_lambda_eigenvalues"
    (broken / "manifest.json").write_text(json.dumps(m))
    r = run("view", "--run", str(broken), "--out", str(out), check=False)
    assert r.returncode == 2 and "not a simulation run" in r.stderr and not out.exists(), r.stderr


def test_a_force_run_draws_the_commanded_and_measured_forces_where_the_controller_brings_them_together(tmp_path):
    # panda_press_slide: force control along z pressing a table. The arrows are the force the
    # effector applies: F_d, and minus the sensor's contact force in the base frame. Once pressing,
    # the force loop brings them together, so a wrong sign or frame in either would show here.
    folder = tmp_path / "press"
    run("simulate", os.path.join(SCENARIOS, "panda_press_slide.toml"), "--duration", "1.2", "--out", str(folder), "--quiet")
    html = str(tmp_path / "press.html")
    run("view", "--run", str(folder), "--out", html)
    scene = browser.scenes(html)[0]
    last = scene["frames"][-1]
    arrows = {o["label"]: np.array(o["vector"]) for o in last["overlays"] if o["type"] == "arrow"}
    assert set(arrows) >= {"measured force", "commanded force"}, arrows.keys()
    f_d, f_m = arrows["commanded force"], arrows["measured force"]
    assert f_d[2] < 0 and abs(f_d[0]) < 1e-12 and abs(f_d[1]) < 1e-12  # pressing down
    # z is the force-controlled axis (force_axes = "fz"); x and y carry the slide's friction.
    assert abs(f_m[2] - f_d[2]) < 0.05 * abs(f_d[2]), (f_m, f_d)
    assert any(o["type"] == "sphere" and o["colour"] == "#202020" for o in last["overlays"])  # contact points
    assert any(s["type"] == "box" for s in scene["static"])  # the table
    st, _ = browser.status(html)
    assert st["errors"] == []
