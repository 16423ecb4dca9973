#!/usr/bin/env bash
# The build-time description of the commit (cmake/OpspaceGitDescribe.cmake), on a scratch git
# repository: it names the commit at HEAD, turns "-dirty" when a tracked file changes, follows a
# new commit (a configure-time value would not), and leaves the generated file untouched when
# nothing changed (so an unchanged tree relinks nothing). Outside a git checkout: "unknown".
set -euo pipefail
script="$1"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
gen() { cmake -DGIT_EXECUTABLE="$(command -v git)" -DSOURCE_DIR="$1" -DOUT="$work/out.cpp" -P "$script"; }
describe() { sed -n 's/.*return "\(.*\)";.*/\1/p' "$work/out.cpp"; }

repo="$work/repo"
mkdir "$repo" && cd "$repo"
git init -q
echo one > file.txt
git add file.txt
git -c user.name=t -c user.email=t@t commit -q -m one
first=$(git rev-parse --short HEAD)
gen "$repo"
[ "$(describe)" = "$first" ] || fail "expected $first, got $(describe)"
stamp=$(stat -c %y "$work/out.cpp")
sleep 1
gen "$repo"
[ "$(stat -c %y "$work/out.cpp")" = "$stamp" ] || fail "an unchanged tree rewrote the generated file"
echo two > file.txt
gen "$repo"
[ "$(describe)" = "$first-dirty" ] || fail "expected $first-dirty, got $(describe)"
git -c user.name=t -c user.email=t@t commit -q -am two
second=$(git rev-parse --short HEAD)
gen "$repo"
[ "$(describe)" = "$second" ] || fail "after a new commit expected $second, got $(describe)"
[ "$second" != "$first" ] || fail "the two commits have one name"
plain="$work/plain"
mkdir "$plain"
gen "$plain"
[ "$(describe)" = "unknown" ] || fail "outside a checkout expected unknown, got $(describe)"
echo "ok: $first -> $first-dirty -> $second; unknown outside a checkout"
