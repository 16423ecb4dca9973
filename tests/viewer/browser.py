"""Headless Chromium for the viewer's tests (docs/viewer.md): load a page from disk, read what the
player reported (#opspace-status), take a screenshot, and predict pixels without three.js.

The prediction is this file's own camera model (a pinhole with the scene's position, target,
up and vertical field of view, as any perspective camera looking at a target) and ray casting
against an ellipsoid: it shares no code with the page.
"""

import json
import os
import re
import shutil
import subprocess
import tempfile

import numpy as np
from PIL import Image

CHROMIUM_FLAGS = [
    "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
    "--disable-background-networking", "--disable-component-update", "--disable-sync",
    "--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--hide-scrollbars",
    "--force-device-scale-factor=1",
]
WINDOW = (1200, 900)


def chromium():
    exe = shutil.which("chromium") or shutil.which("chromium-browser")
    if not exe:
        raise RuntimeError("chromium not found: bash .ci/install-deps installs Debian's chromium")
    return exe


def _run(args, timeout=120):
    with tempfile.TemporaryDirectory() as profile:
        cmd = [chromium(), *CHROMIUM_FLAGS, "--user-data-dir=" + profile,
               "--window-size=%d,%d" % WINDOW, "--virtual-time-budget=20000", *args]
        return subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)


def url(path, **hash_options):
    u = "file://" + os.path.abspath(path)
    if hash_options:
        u += "#" + "&".join(k if v is True else "%s=%s" % (k, v) for k, v in hash_options.items())
    return u


def status(path, **hash_options):
    """The page's DOM after load: the player's status JSON, and the DOM text."""
    r = _run(["--dump-dom", url(path, **hash_options)])
    m = re.search(r'<pre id="opspace-status"[^>]*>(.*?)</pre>', r.stdout, re.S)
    if not m:
        raise AssertionError("the page reported no status; chromium said:\n" + r.stderr[-3000:])
    text = m.group(1).replace("&quot;", '"').replace("&lt;", "<").replace("&gt;", ">").replace("&amp;", "&")
    return json.loads(text), r.stdout


def screenshot(path, out_png, **hash_options):
    """An RGB array of the viewport after load."""
    r = _run(["--screenshot=" + out_png, url(path, **hash_options)])
    if not os.path.exists(out_png):
        raise AssertionError("no screenshot; chromium said:\n" + r.stderr[-3000:])
    return np.asarray(Image.open(out_png).convert("RGB")).astype(int)


def scenes(html_path):
    """The scene JSON objects a page holds."""
    text = open(html_path, encoding="utf-8").read()
    found = re.findall(r'<script type="application/json" class="opspace-scene">(.*?)</script>', text, re.S)
    return [json.loads(s.replace("<\\/", "</")) for s in found]


def magenta(rgb):
    """The test colour (#ff00ff) in an RGB array, as a boolean mask."""
    return (rgb[..., 0] > 200) & (rgb[..., 1] < 90) & (rgb[..., 2] > 200)


def crop(rgb, rect):
    left, top = int(round(rect["left"])), int(round(rect["top"]))
    return rgb[top:top + int(rect["height"]), left:left + int(rect["width"])]


class Camera:
    """A pinhole camera from a scene's "camera" and its drawing size."""

    def __init__(self, cam, width, height):
        self.o = np.array(cam["position"], float)
        target = np.array(cam["target"], float)
        up = np.array(cam["up"], float)
        z = self.o - target
        z /= np.linalg.norm(z)
        x = np.cross(up, z)
        x /= np.linalg.norm(x)
        y = np.cross(z, x)
        self.R = np.vstack([x, y, z])  # world -> camera rows
        self.tan = np.tan(np.radians(cam["fov"]) / 2)
        self.w, self.h = width, height
        self.aspect = width / height

    def rays(self):
        """Unit directions (world) through every pixel centre, shape (h, w, 3)."""
        u = (np.arange(self.w) + 0.5) / self.w * 2 - 1
        v = 1 - (np.arange(self.h) + 0.5) / self.h * 2
        U, V = np.meshgrid(u, v)
        d = np.stack([U * self.tan * self.aspect, V * self.tan, -np.ones_like(U)], axis=-1)
        d = d @ self.R  # camera -> world: R^T d
        return d / np.linalg.norm(d, axis=-1, keepdims=True)

    def pixel(self, p):
        """The pixel (column, row) of a world point."""
        c = self.R @ (np.asarray(p, float) - self.o)
        ndc_x = c[0] / (-c[2]) / (self.tan * self.aspect)
        ndc_y = c[1] / (-c[2]) / self.tan
        return (ndc_x + 1) / 2 * self.w, (1 - ndc_y) / 2 * self.h


def ellipsoid_mask(camera, centre, axes, semi):
    """Pixels whose ray meets the ellipsoid {x: (x-c)^T M (x-c) <= 1}, M = U diag(1/semi^2) U^T
    with the columns of U the unit axes."""
    U = np.asarray(axes, float)
    M = U @ np.diag(1.0 / np.asarray(semi, float) ** 2) @ U.T
    d = camera.rays()
    oc = camera.o - np.asarray(centre, float)
    a = np.einsum("hwi,ij,hwj->hw", d, M, d)
    b = 2 * np.einsum("hwi,ij,j->hw", d, M, oc)
    c = oc @ M @ oc - 1
    return b * b - 4 * a * c >= 0


def iou(a, b):
    union = np.logical_or(a, b).sum()
    return np.logical_and(a, b).sum() / union if union else 1.0
