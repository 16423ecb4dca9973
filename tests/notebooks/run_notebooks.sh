#!/usr/bin/env bash
# Executes the notebooks in notebooks-data/ headless (jupyter nbconvert) on fresh data: two
# built-in studies and a paper run in a temporary folder. Fails when a cell raises, or when a
# redrawn figure is missing. With PYTHON_MODULE_DIR (the build tree's python/ folder), also the
# notebooks that compute live through the Python module (python_*.ipynb), headless (no sliders).
# Usage: run_notebooks.sh OPSPACE_EXECUTABLE SOURCE_DIR [PYTHON_MODULE_DIR]
set -euo pipefail
opspace=$1
src=$2
module=${3:-}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$opspace" study run planar_2r_ellipses --out-root "$tmp/data" --quiet > /dev/null
"$opspace" study run theorem2_mass_ratio --samples 100 --out-root "$tmp/data" --quiet > /dev/null
"$opspace" paper --out-root "$tmp/data" --run-id nb --quiet > /dev/null
cd "$src/notebooks-data"
export OPSPACE_NOTEBOOK_DATA="$tmp/data" OPSPACE_NOTEBOOK_FIGURES="$tmp/figures" OPSPACE_REPO="$src" PYDEVD_DISABLE_FILE_VALIDATION=1
for nb in studies.ipynb paper.ipynb; do
  jupyter nbconvert --to notebook --execute --output "$tmp/out_$nb" "$nb"
done
for f in planar_2r_ellipses.png theorem2_mass_ratio.png paper_claims.png; do
  test -s "$tmp/figures/$f" || { echo "run_notebooks: $f was not redrawn" >&2; exit 1; }
done
if [ -n "$module" ]; then
  for nb in python_inertia.ipynb python_theorem2.ipynb python_controller.ipynb; do
    PYTHONPATH="$module" OPSPACE_NOTEBOOK_HEADLESS=1 jupyter nbconvert --to notebook --execute --output "$tmp/out_$nb" "$nb"
  done
  for f in python_planar_2r_ellipses.png python_panda_ellipsoids.png python_theorem2_margin_map.png \
           python_theorem2_mass_scale.png python_controller_run.png; do
    test -s "$tmp/figures/$f" || { echo "run_notebooks: $f was not drawn" >&2; exit 1; }
  done
  # The 3-D view (opspace.view), where the build made the viewer's bundle.
  if [ -f "$module/../share/opspace/viewer/opspace-viewer.js" ]; then
    test -s "$tmp/figures/python_panda_view.html" || { echo "run_notebooks: python_panda_view.html was not written" >&2; exit 1; }
  fi
  echo "run_notebooks: the three Python-module notebooks ran; figures drawn"
fi
echo "run_notebooks: both notebooks ran; figures redrawn"
