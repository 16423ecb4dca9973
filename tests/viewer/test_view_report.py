"""The paper report embeds its 3-D views (docs/viewer.md): `opspace paper`'s report.html, loaded
in headless Chromium, shows four views (the Panda's ellipsoids as the elbow stretches, a
macro/mini and the mini alone, the two Pandas' augmented object, the dual-arm carry run) with
no console error; the run's view plays to its last frame; each view draws something."""

import os
import subprocess

import pytest

import browser

OPSPACE = os.environ.get("OPSPACE_CLI", "build/studies/opspace")


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    d = tmp_path_factory.mktemp("paper")
    r = subprocess.run([OPSPACE, "paper", "--quiet", "--out", str(d / "p")], capture_output=True, text=True, timeout=900)
    assert r.returncode == 0, r.stderr
    return d, str(d / "p" / "report.html")


def test_the_report_shows_its_four_views_without_errors(report):
    d, html = report
    st, dom = browser.status(html)
    assert st["ready"] == 1 and st["errors"] == [], st["errors"]
    titles = [v["title"] for v in st["views"]]
    assert len(titles) == 4, titles
    assert any("Panda" in t and "elbow" in t for t in titles)
    assert any("macro/mini and the mini alone" in t for t in titles)
    assert any("augmented object" in t for t in titles)
    assert any(t.startswith("run dual_planar_carry") for t in titles)
    scenes = browser.scenes(html)
    assert [s["title"] for s in scenes] == titles
    run = next(v for v in st["views"] if v["title"].startswith("run "))
    assert run["frames"] > 100
    # The planar carry's Lambda_+ and Lambda_i: flat (no mass off the plane), never an infinite
    # mass there, in every frame.
    carry = next(s for s in scenes if s["title"].startswith("run "))
    ellipsoids = [o for f in carry["frames"] for o in f["overlays"] if o["type"] == "ellipsoid"]
    assert len(ellipsoids) >= 3 * len(carry["frames"])
    for e in ellipsoids:
        assert e["values"][2] == 0 and not any(e["infinite"]), e


def test_the_embedded_run_plays_to_its_end(report):
    d, html = report
    # The play option drives the first view; a page of the run's scene alone is the report's own
    # bundle and scene, cut out.
    text = open(html, encoding="utf-8").read()
    scenes = browser.scenes(html)
    k = next(i for i, s in enumerate(scenes) if s["title"].startswith("run "))
    start = 0
    for _ in range(k + 1):
        start = text.index('<div class="opspace-view">', start + 1)
    end = text.index("</script>", text.index('class="opspace-scene">', start)) + len("</script>")
    bundle = text[text.rindex("<script>"):]
    alone = str(d / "run_alone.html")
    with open(alone, "w", encoding="utf-8") as f:
        f.write("<!doctype html><html><head><meta charset='utf-8'></head><body>" + text[start:end] + bundle)
    st, _ = browser.status(alone, play=True, speed=50, test="flat")
    assert st["errors"] == []
    v = st["views"][0]
    assert v.get("played") is True and v["frame"] == v["frames"] - 1, v
    mask = browser.magenta(browser.crop(browser.screenshot(alone, str(d / "run.png"), frame="last", test="flat"), v["canvas"]))
    assert mask.sum() > 500, "the run's last frame draws nothing"
