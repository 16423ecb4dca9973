#!/usr/bin/env bash
# The installed package as a user meets it: `cmake --install` into a fresh prefix, then
#   * no source-tree or build-tree path is compiled into any installed binary;
#   * examples/ configured as a separate project with find_package(opspace REQUIRED), built,
#     and run from a folder outside both trees (data found beside the installed library);
#   * the installed `opspace` runs (--version, inspect) and OPSPACE_DATA_DIR overrides the data;
#   * one example built by hand with `pkg-config --cflags --libs opspace`.
# Usage: consume_installed_package.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$(cd "$1" && pwd)
src=$(cd "$2" && pwd)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "consume_installed_package: $*" >&2; exit 1; }
unset OPSPACE_DATA_DIR OPSPACE_SYSTEMS_DIR

prefix="$tmp/prefix"
cmake --install "$build" --prefix "$prefix" > "$tmp/install.log"
for f in include/opspace/opspace.hpp include/opspace/compute.hpp lib/cmake/opspace/opspaceConfig.cmake \
         lib/cmake/opspace/opspaceConfigVersion.cmake lib/pkgconfig/opspace.pc bin/opspace \
         share/opspace/systems/robots.toml share/opspace/systems/models/panda.urdf \
         share/opspace/studies/specs/theorem2_mass_ratio.toml share/opspace/studies/scenarios/puma_track_circle.toml \
         share/opspace/studies/plots/plot_study.py; do
  [ -e "$prefix/$f" ] || fail "not installed: $f"
done
if find "$prefix/include" -path '*/detail/*' | grep -q .; then fail "internal detail/ headers were installed"; fi
if grep -rlE 'nlohmann/json|tinyxml2\.h|toml\+\+' "$prefix/include"; then fail "a public header includes a third-party parser"; fi
for dir in "$src" "$build"; do
  if grep -rlaF "$dir/" "$prefix/bin" "$prefix/lib" --include='*' 2>/dev/null | grep -v '\.cmake$' | grep -q .; then
    grep -rlaF "$dir/" "$prefix/bin" "$prefix/lib" | grep -v '\.cmake$' >&2
    fail "an installed binary contains the path $dir"
  fi
done

# Every public header compiles on its own (self-contained), against the installed tree only.
cat > "$tmp/CMakeLists.txt" <<CM
cmake_minimum_required(VERSION 3.22)
project(headers LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(opspace 0.2 REQUIRED)
file(GLOB_RECURSE headers RELATIVE "$prefix/include" "$prefix/include/opspace/*.hpp")
set(sources "")
foreach(h \${headers})
  string(MAKE_C_IDENTIFIER "\${h}" id)
  file(WRITE "\${CMAKE_BINARY_DIR}/\${id}.cpp" "#include <\${h}>\n")
  list(APPEND sources "\${CMAKE_BINARY_DIR}/\${id}.cpp")
endforeach()
add_library(headers OBJECT \${sources})
target_link_libraries(headers PRIVATE opspace::opspace)
CM
cmake -S "$tmp" -B "$tmp/headers" -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_BUILD_TYPE=Release > "$tmp/headers.log" ||
  { cat "$tmp/headers.log"; fail "the header project did not configure"; }
cmake --build "$tmp/headers" -j2 > "$tmp/headers-build.log" 2>&1 || { tail -40 "$tmp/headers-build.log"; fail "a public header does not compile on its own"; }
# P1 travels with the target: a consumer's Release build (-DNDEBUG) gets -UNDEBUG after it.
grep -q -- '-DNDEBUG.*-UNDEBUG' "$tmp/headers/CMakeFiles/headers.dir/flags.make" || fail "-UNDEBUG does not follow -DNDEBUG"

ex="$tmp/examples"
cmake -S "$src/examples" -B "$ex" -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_BUILD_TYPE=Release > "$tmp/examples.log" ||
  { cat "$tmp/examples.log"; fail "examples/ did not configure against the installed package"; }
cmake --build "$ex" -j2 > "$tmp/examples-build.log" 2>&1 || { tail -40 "$tmp/examples-build.log"; fail "examples/ did not build"; }

mkdir "$tmp/elsewhere" && cd "$tmp/elsewhere"
"$ex/lambda_at_configuration" > out.txt || fail "lambda_at_configuration failed"
grep -q 'Lambda (eq. 17)' out.txt && grep -q 'route kernel' out.txt || { cat out.txt; fail "lambda_at_configuration printed no Lambda"; }
"$ex/theorem2_own_macro_mini" > out.txt || { cat out.txt; fail "theorem2_own_macro_mini failed"; }
"$ex/panda_controller_simulation" 0.5 > out.txt || { cat out.txt; fail "panda_controller_simulation failed"; }
"$ex/study_from_code" "$tmp/elsewhere/study" > out.txt || { cat out.txt; fail "study_from_code failed"; }
[ -s "$tmp/elsewhere/study/panda_effective_mass" ] || ls "$tmp/elsewhere/study"/*/samples.csv > /dev/null || fail "study_from_code wrote no samples"

"$prefix/bin/opspace" --version | grep -q 'opspace' || fail "opspace --version"
"$prefix/bin/opspace" inspect panda --tip panda_link8 --q 0,-0.785,0,-2.356,0,1.571,0.785 --json > out.json || fail "the installed opspace cannot inspect a shipped robot"
grep -q '"Lambda"' out.json || fail "inspect --json printed no Lambda"
# The 3-D viewer from the prefix (its bundle in share/opspace/viewer, when the build made it).
if [ -f "$build/share/opspace/viewer/opspace-viewer.js" ]; then
  [ -s "$prefix/share/opspace/viewer/opspace-viewer.js" ] || fail "not installed: share/opspace/viewer/opspace-viewer.js"
  "$prefix/bin/opspace" view panda --tip panda_link8 --out view.html > /dev/null || fail "the installed opspace cannot write a 3-D view"
  grep -q 'class="opspace-scene"' view.html || fail "the installed opspace wrote a view without its scene"
  grep -qF "$(head -c 200 "$prefix/share/opspace/viewer/opspace-viewer.js")" view.html || fail "the view does not inline the installed bundle"
fi
# OPSPACE_DATA_DIR: a user's own copy of the data, with one robot renamed.
cp -r "$prefix/share/opspace" "$tmp/mydata"
sed -i 's/^\[panda\]/[my_panda]/' "$tmp/mydata/systems/robots.toml"
OPSPACE_DATA_DIR="$tmp/mydata" "$prefix/bin/opspace" inspect my_panda --tip panda_link8 --q 0,-0.785,0,-2.356,0,1.571,0.785 --json > /dev/null || fail "OPSPACE_DATA_DIR was not used"
if OPSPACE_DATA_DIR="$tmp/nowhere" "$prefix/bin/opspace" inspect panda --tip panda_link8 --q 0,0,0,0,0,0,0 > err.txt 2>&1; then fail "a bad OPSPACE_DATA_DIR was accepted"; fi
grep -q 'OPSPACE_DATA_DIR' err.txt || { cat err.txt; fail "the error does not name OPSPACE_DATA_DIR"; }

# The Python module, imported from the prefix outside both trees (OPSPACE_PYTHON: the interpreter
# it was built for; OPSPACE_PYTHON_SITE: its install folder relative to the prefix).
if [ -n "${OPSPACE_PYTHON:-}" ]; then
  site="$prefix/$OPSPACE_PYTHON_SITE"
  [ -f "$site/opspace/__init__.py" ] && [ -f "$site/opspace/_opspace.pyi" ] || fail "the Python package was not installed into $site"
  PYTHONPATH="$site" "$OPSPACE_PYTHON" -c "
import numpy, opspace
assert opspace.__file__.startswith('$site'), opspace.__file__
r = opspace.Model.shipped('panda').compute(numpy.array([0, -0.785, 0, -2.356, 0, 1.571, 0.785]))
assert r.Lambda.shape == (6, 6)
print('python: Lambda[0, 0] =', r.Lambda[0, 0])
" > out.txt || { cat out.txt; fail "the installed Python module does not import or compute"; }
fi

# pkg-config: the first example by hand.
export PKG_CONFIG_PATH="$prefix/lib/pkgconfig"
# shellcheck disable=SC2046
g++ -std=c++17 -O1 $(pkg-config --cflags opspace) "$src/examples/lambda_at_configuration.cpp" -o "$tmp/lambda_pc" \
  $(pkg-config --libs opspace) -Wl,-rpath,"$prefix/lib" || fail "the pkg-config build failed"
"$tmp/lambda_pc" | grep -q 'Lambda (eq. 17)' || fail "the pkg-config build does not run"
echo "consume_installed_package: installed, examples built with find_package and pkg-config, all ran${OPSPACE_PYTHON:+; the Python module imported from the prefix}"
