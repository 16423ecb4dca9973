"""Writing a figure as <stem>.png and <stem>.svg without leaving a half-written file: each is
drawn under a temporary name in the same folder, then renamed (the plot scripts of this folder
import it; they are run by path, so their folder is on sys.path)."""

import os

import matplotlib.pyplot as plt


def save_figure(fig, folder, stem, dpi=110, tight=True):
    """Saves `fig` as folder/stem.png (at `dpi`) and folder/stem.svg, then closes it."""
    for ext in ("png", "svg"):
        final = os.path.join(folder, stem + "." + ext)
        tmp = os.path.join(folder, "." + stem + ".tmp." + ext)
        fig.savefig(tmp, dpi=dpi if ext == "png" else None, format=ext, bbox_inches="tight" if tight else None)
        os.replace(tmp, final)
    plt.close(fig)
