"""The 3-D viewer from Python and Jupyter (docs/viewer.md).

    import opspace
    model = opspace.Model.shipped("panda")
    v = opspace.view(model, q)            # in a notebook cell: the view, inline
    v.save("panda.html")                  # the same self-contained page `opspace view` writes
    opspace.view_run("notebooks-data/panda_pair_carry/<run-id>")

A View displays inline through IPython's rich display (_repr_html_: the page in an iframe's
srcdoc, so several views in one notebook do not share state). The page needs no network.
"""
import html as _html
import os as _os

from . import _opspace


class View:
    """One page of the viewer: `html` (the whole self-contained page) and `notices` (meshes that
    fell back to capsules, and the like)."""

    def __init__(self, page, notices, height):
        self.html = page
        self.notices = list(notices)
        self._height = height

    def save(self, path):
        """Writes the page to `path` (a .html file that opens offline); returns the path."""
        path = _os.fspath(path)
        folder = _os.path.dirname(path) or "."
        if not _os.path.isdir(folder):
            raise _opspace.BadInput("View.save: the folder '%s' does not exist" % folder)
        tmp = path + ".partial"
        with open(tmp, "w", encoding="utf-8") as f:
            f.write(self.html)
        _os.replace(tmp, path)
        return path

    def _repr_html_(self):
        return ('<iframe srcdoc="%s" style="width:100%%;height:%dpx;border:0" '
                'sandbox="allow-scripts allow-downloads"></iframe>' % (_html.escape(self.html, quote=True), self._height))

    def __repr__(self):
        return "<opspace.View: %d KiB page%s>" % (len(self.html) // 1024, ", notices: %s" % self.notices if self.notices else "")


def _options(package_path, frames, ellipsoid_scale, rotational_scale, rotational, eta, size):
    if isinstance(package_path, (str, bytes, _os.PathLike)):
        package_path = [package_path]
    paths = [_os.path.expanduser(_os.fspath(p)) for p in (package_path or [])]
    try:
        width, height = (int(size[0]), int(size[1]))
    except (TypeError, ValueError, IndexError):
        raise _opspace.BadInput("size: expected (width, height) in pixels, got %r" % (size,)) from None
    if not (64 <= width <= 8192 and 64 <= height <= 8192):
        raise _opspace.BadInput("size: width and height must be in [64, 8192] pixels, got %r" % (size,))
    for name, value in (("ellipsoid_scale", ellipsoid_scale), ("rotational_scale", rotational_scale), ("eta", eta)):
        if isinstance(value, bool) or not isinstance(value, (int, float)) or value != value or abs(value) == float("inf"):
            raise _opspace.BadInput("%s: expected a finite number, got %r" % (name, value))
        if value < 0 or (name == "eta" and value == 0):
            raise _opspace.BadInput("%s: must be %s, got %r" % (name, "positive" if name == "eta" else ">= 0 (0: chosen)", value))
    for p in paths:
        if not p or p.startswith("=") or p.endswith("="):
            raise _opspace.BadInput("package_path: expected 'NAME=DIR' or 'DIR', got %r" % p)
    return paths, bool(frames), float(ellipsoid_scale), float(rotational_scale), bool(rotational), float(eta), width, height


def view(model, q, *, points=True, title="", package_path=None, frames=False, ellipsoid_scale=0.0,
         rotational_scale=0.0, rotational=True, eta=0.05, size=(720, 480)):
    """The robot of `model` at q, with each of its operational points' translational (and, with
    rotation rows, rotational) inertia ellipsoids, the singular direction and D_s marked.
    ellipsoid_scale (m/sqrt(kg)) and rotational_scale: 0 lets the scene choose; package_path:
    where package://NAME meshes are ("NAME=DIR" or "DIR", or a list of them)."""
    if not isinstance(model, _opspace.Model):
        raise _opspace.BadInput("view: model must be an opspace.Model, got %s" % type(model).__name__)
    o = _options(package_path, frames, ellipsoid_scale, rotational_scale, rotational, eta, size)
    page, notices = _opspace._view_html(model, q, bool(points), str(title), *o)
    return View(page, notices, o[-1] + 140)


def view_run(folder, *, package_path=None, frames=False, ellipsoid_scale=0.0, rotational_scale=0.0,
             rotational=True, eta=0.05, size=(720, 480), max_frames=600):
    """A simulation run folder (`opspace simulate` or opspace.simulate wrote it) as an animation
    with play/pause/scrub and speed, the recorded point's ellipsoid and forces, and the run's
    time plots beside the view."""
    o = _options(package_path, frames, ellipsoid_scale, rotational_scale, rotational, eta, size)
    if isinstance(max_frames, bool) or not isinstance(max_frames, int):
        raise _opspace.BadInput("max_frames: expected an integer, got %r" % (max_frames,))
    page, notices = _opspace._view_run_html(_os.fspath(folder), *o, max_frames)
    return View(page, notices, o[-1] + 200)
