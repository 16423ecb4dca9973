#!/usr/bin/env bash
# `pip install .` as a user runs it (offline, Debian's pip/setuptools/wheel, no build isolation),
# into a fresh folder, reusing this build (OPSPACE_CMAKE_BUILD_DIR) so that nothing is compiled
# twice. The installed package must be self-contained: imported from outside both trees, it
# finds its library and its data folder inside itself, not in the build tree.
# Usage: pip_install.sh PYTHON BUILD_DIR SOURCE_DIR
set -euo pipefail
python=$1
build=$(cd "$2" && pwd)
src=$(cd "$3" && pwd)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "pip_install: $*" >&2; exit 1; }
unset OPSPACE_DATA_DIR
OPSPACE_CMAKE_BUILD_DIR="$build" "$python" -m pip install --no-build-isolation --no-deps --no-index --quiet \
  --target "$tmp/site" "$src" > "$tmp/pip.log" 2>&1 || { cat "$tmp/pip.log"; fail "pip install failed"; }
for f in opspace/__init__.py opspace/_opspace.pyi opspace/py.typed opspace/share/opspace/systems/robots.toml; do
  [ -e "$tmp/site/$f" ] || fail "not in the package: $f"
done
ls "$tmp"/site/opspace/_opspace*.so "$tmp"/site/opspace/lib/libopspace_integrators.so.* > /dev/null || fail "the module or its library is missing"
cd "$tmp"
PYTHONPATH="$tmp/site" "$python" -c "
import numpy, opspace
assert opspace.__file__.startswith('$tmp/site/'), opspace.__file__
m = opspace.Model.shipped('puma560')
assert m.source.startswith('$tmp/site/opspace/share/opspace/'), m.source
r = m.compute(numpy.array([0.3, -0.5, 0.8, 0.2, 0.7, -0.4]))
print('pip_install: Lambda[0, 0] =', r.Lambda[0, 0])
import os
if os.path.exists('$build/share/opspace/viewer/opspace-viewer.js'):  # the 3-D viewer's bundle travels with it
    v = opspace.view(m, numpy.zeros(6))
    assert 'class=\"opspace-scene\"' in v.html and len(v.html) > 100000, len(v.html)
" || fail "the pip-installed module does not import, find its data, compute or view"
if ldd "$tmp"/site/opspace/_opspace*.so | grep -F "$build" ; then fail "the pip-installed module loads a library of the build tree"; fi
echo "pip_install: self-contained package installed with pip and used from outside both trees"
