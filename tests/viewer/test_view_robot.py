"""`opspace view` of a robot, loaded in headless Chromium (docs/viewer.md).

The translational ellipsoid's pixels are predicted from `opspace inspect --json` (Lambda^-1's
force block, eigen-decomposed by numpy) and this folder's own camera model and ray casting, then
compared with the screenshot of the page in its ellipsoid test mode. Named wrong drawings (the
semi-axes 10 % long, an axis swapped, the centre 3 cm off) must fail the same comparison.
"""

import json
import os
import re
import subprocess

import numpy as np
import pytest

import browser

OPSPACE = os.environ.get("OPSPACE_CLI", "build/studies/opspace")
DATA = os.environ.get("OPSPACE_TEST_DATA", os.path.join(os.path.dirname(__file__), "..", "data"))
Q_PANDA = "0.3,-0.4,0.2,-2.0,0.1,1.9,0.6"
Q_NEAR_SINGULAR = "0,0.2,0,-0.08,0,1.9,0.6"  # the elbow almost stretched (q4 at its limit)


def run(*args, check=True):
    r = subprocess.run([OPSPACE, *args], capture_output=True, text=True, timeout=300)
    if check and r.returncode != 0:
        raise AssertionError("opspace %s: exit %d\n%s" % (" ".join(args), r.returncode, r.stderr))
    return r


def predicted_ellipsoid(q, scale):
    """Centre, axes and semi-axes from `opspace inspect --json` (another command, numpy's eigh)."""
    j = json.loads(run("inspect", "panda", "--tip", "panda_link8", "--q", q, "--json").stdout)
    block = np.array(j["Lambda_inv"])[:3, :3]
    mu, U = np.linalg.eigh(block)
    return np.array(j["x"]), U, scale * np.sqrt(1.0 / mu)


def scene_ellipsoid(scene):
    for o in scene["frames"][0]["overlays"]:
        if o["type"] == "ellipsoid" and o["kind"] == "translational":
            return o
    raise AssertionError("no translational ellipsoid in the scene")


def compare(html, png, centre, axes, semi):
    st, _ = browser.status(html, test="ellipsoid")
    assert st["errors"] == [], st["errors"]
    view = st["views"][0]
    rgb = browser.screenshot(html, png, test="ellipsoid")
    seen = browser.magenta(browser.crop(rgb, view["canvas"]))
    scene = browser.scenes(html)[0]
    cam = browser.Camera(scene["camera"], view["width"], view["height"])
    want = browser.ellipsoid_mask(cam, centre, axes, semi)
    return browser.iou(seen, want), seen.sum(), want.sum()


@pytest.fixture(scope="module")
def panda_page(tmp_path_factory):
    d = tmp_path_factory.mktemp("view")
    html = str(d / "panda.html")
    r = run("view", "panda", "--tip", "panda_link8", "--q", Q_PANDA, "--out", html)
    assert "wrote " + html in r.stdout
    return d, html


def test_the_page_loads_offline_without_console_errors_and_shows_the_panda(panda_page):
    d, html = panda_page
    text = open(html, encoding="utf-8").read()
    assert not re.search(r'(src|href)="(https?:)?//', text), "the page must not load anything from the network"
    st, dom = browser.status(html)
    assert st["ready"] == 1 and st["errors"] == [], st
    assert len(st["views"]) == 1 and st["views"][0]["links"] == len(browser.scenes(html)[0]["links"])
    assert "semi-axis s sqrt(m)" in dom  # the key
    rgb = browser.screenshot(html, str(d / "panda.png"))
    canvas = browser.crop(rgb, st["views"][0]["canvas"])
    assert canvas.shape[0] == 480 and canvas.shape[1] == 720
    # Something is drawn: the background is not all there is, and the ellipsoid's blue is.
    blue = (canvas[..., 2] > canvas[..., 0] + 40) & (canvas[..., 2] > 150)
    assert blue.sum() > 500, blue.sum()


def test_the_ellipsoid_covers_the_pixels_that_inspect_and_the_camera_predict(panda_page):
    d, html = panda_page
    scene = browser.scenes(html)[0]
    e = scene_ellipsoid(scene)
    centre, axes, semi = predicted_ellipsoid(Q_PANDA, e["scale"])
    score, seen, want = compare(html, str(d / "ellipsoid.png"), centre, axes, semi)
    assert want > 2000, "the ellipsoid is too small on screen to test: %d pixels" % want
    assert score > 0.99, "IoU %.4f (seen %d pixels, predicted %d)" % (score, seen, want)


@pytest.mark.parametrize("wrong", ["semi-axes 10 % long", "axes 0 and 2 swapped", "centre 3 cm off"])
def test_the_pixel_check_fails_on_a_wrong_drawing(panda_page, wrong):
    d, html = panda_page
    scene = browser.scenes(html)[0]
    e = scene_ellipsoid(scene)
    centre, axes, semi = predicted_ellipsoid(Q_PANDA, e["scale"])
    # The page itself, with its scene's ellipsoid drawn wrong in the named way.
    bad = json.loads(json.dumps(scene))
    be = scene_ellipsoid(bad)
    if wrong.startswith("semi"):
        be["semi"] = [1.1 * s for s in be["semi"]]
    elif wrong.startswith("axes"):
        be["semi"] = [be["semi"][2], be["semi"][1], be["semi"][0]]
    else:
        be["centre"] = [be["centre"][0] + 0.03, be["centre"][1], be["centre"][2]]
    text = open(html, encoding="utf-8").read()
    start = text.index('class="opspace-scene">') + len('class="opspace-scene">')
    end = text.index("</script>", start)
    bad_html = str(d / "wrong.html")
    with open(bad_html, "w", encoding="utf-8") as f:
        f.write(text[:start] + json.dumps(bad).replace("</", "<\\/") + text[end:])
    score, _, _ = compare(bad_html, str(d / "wrong.png"), centre, axes, semi)
    assert score < 0.95, "%s passed the check (IoU %.4f)" % (wrong, score)


def test_near_a_singularity_the_page_marks_d_s_and_the_singular_direction(tmp_path):
    html = str(tmp_path / "near.html")
    # sigma_min(J) = 0.0558 here: inside D_s for eta = 0.06, not for the default 0.05
    run("view", "panda", "--tip", "panda_link8", "--q", Q_NEAR_SINGULAR, "--eta", "0.06", "--out", html)
    scene = browser.scenes(html)[0]
    banner = scene["frames"][0].get("banner", "")
    assert "inside D_s" in banner and "singular direction" in banner, banner
    kinds = [o["type"] for o in scene["frames"][0]["overlays"]]
    assert "ring" in kinds and "arrow" in kinds
    st, dom = browser.status(html)
    assert st["errors"] == []
    assert "inside D_s" in dom  # the banner is on the page
    regular = str(tmp_path / "regular.html")
    run("view", "panda", "--tip", "panda_link8", "--q", Q_PANDA, "--out", regular)
    assert "banner" not in browser.scenes(regular)[0]["frames"][0]


def test_a_missing_mesh_falls_back_to_capsules_with_a_visible_notice(tmp_path):
    html = str(tmp_path / "mesh.html")
    r = run("view", os.path.join(DATA, "viewer", "missing_mesh.urdf"), "--out", html)
    assert "notice" in r.stderr and "missing_part.stl" in r.stderr
    st, dom = browser.status(html)
    assert st["errors"] == []
    assert any("missing_part.stl" in n and "capsules" in n for n in st["notices"]), st["notices"]
    assert 'class="opspace-notice"' in dom
    # The capsules are drawn: the link origins' pixels are link-coloured in the flat test mode.
    scene = browser.scenes(html)[0]
    view = st["views"][0]
    rgb = browser.crop(browser.screenshot(html, str(tmp_path / "mesh.png"), test="flat"), view["canvas"])
    mask = browser.magenta(rgb)
    cam = browser.Camera(scene["camera"], view["width"], view["height"])
    for pose in scene["frames"][0]["poses"]:
        u, v = cam.pixel(pose[9:12])
        assert mask[int(v) - 2:int(v) + 3, int(u) - 2:int(u) + 3].any(), (u, v)


def test_bad_input_writes_no_file(tmp_path):
    out = tmp_path / "x.html"
    for args, words in [(["view", "--out", str(out)], "give one of: a robot"),
                        (["view", "panda", "--tip", "nowhere", "--out", str(out)], "nowhere"),
                        (["view", "--run", str(tmp_path), "--out", str(out)], "has no manifest.json"),
                        (["view", "panda", "--size", "12", "--out", str(out)], "--size")]:
        r = run(*args, check=False)
        assert r.returncode == 2, (args, r.returncode, r.stderr)
        assert words in r.stderr, (words, r.stderr)
        assert not out.exists()


def test_stl_and_collada_meshes_found_by_package_path_are_drawn(tmp_path):
    html = str(tmp_path / "meshes.html")
    r = run("view", os.path.join(DATA, "viewer", "mesh_robot.urdf"), "--package-path", os.path.join(DATA, "viewer"),
            "--q", "0.3,-0.6", "--out", html)
    assert "notice" not in r.stderr, r.stderr
    scene = browser.scenes(html)[0]
    formats = sorted(s["format"] for link in scene["links"] for s in link["shapes"] if s["type"] == "mesh")
    assert formats == ["dae", "stl"], formats
    st, _ = browser.status(html)
    assert st["errors"] == [] and st["notices"] == [], st
    view = st["views"][0]
    mask = browser.magenta(browser.crop(browser.screenshot(html, str(tmp_path / "meshes.png"), test="flat"), view["canvas"]))
    cam = browser.Camera(scene["camera"], view["width"], view["height"])
    names = [link["name"] for link in scene["links"]]

    def world(link, p):
        pose = scene["frames"][0]["poses"][names.index(link)]
        R = np.array(pose[:9]).reshape(3, 3)
        return R @ np.array(p) + np.array(pose[9:12])

    # the cube's centre (the base's mesh, offset -0.05 in x and y, 0.1 m edges), the plate's
    # centre and a point near its corner (0.3 m square in the tool's x-y plane: a Z_UP file turned
    # to y-up, as three's loader does by itself, would put the plate in the x-z plane instead)
    for link, p in [("base", [0.0, 0.0, 0.05]), ("tool", [0.0, 0.0, 0.0]), ("tool", [0.11, 0.11, 0.0])]:
        u, v = cam.pixel(world(link, p))
        assert mask[int(v) - 1:int(v) + 2, int(u) - 1:int(u) + 2].all(), (link, p, u, v)
    u, v = cam.pixel(world("tool", [0.0, 0.0, 0.12]))  # where the plate would be if it were not turned back
    assert not mask[int(v) - 1:int(v) + 2, int(u) - 1:int(u) + 2].any(), (u, v)


def test_a_floating_base_robot_is_viewed_at_its_zero_configuration(tmp_path):
    urdf = tmp_path / "floating.urdf"
    urdf.write_text("""<robot name="floating">
  <link name="world"/>
  <link name="body"><inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><geometry><box size="0.2 0.1 0.05"/></geometry></visual></link>
  <joint name="free" type="floating"><parent link="world"/><child link="body"/></joint>
</robot>""")
    html = str(tmp_path / "floating.html")
    run("view", str(urdf), "--out", html)
    scene = browser.scenes(html)[0]
    assert scene["frames"][0]["poses"][1] == [1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0]


def test_the_png_button_saves_what_the_view_shows(panda_page, tmp_path):
    d, html = panda_page
    st, _ = browser.status(html, snapshot=True)
    png = st["views"][0]["png"]
    assert png["prefix"] == "data:image/png;base64," and png["bytes"] > 10000, png
