#!/usr/bin/env bash
# Runs every libFuzzer target of a fuzz build (tests/fuzz/CMakeLists.txt) on its seed corpus
# (the shipped files) with its dictionary.
#   tests/fuzz/run_fuzzers.sh BUILD_DIR RUNS [SECONDS] [TARGET...]
# RUNS executions per target (-runs); SECONDS, when > 0, also caps each target's time.
# New inputs go to $OPSPACE_FUZZ_CORPUS/<target> (default: a scratch folder, removed after),
# crashes to $OPSPACE_FUZZ_ARTIFACTS (default BUILD_DIR/fuzz-artifacts). Exits non-zero on
# the first finding, naming the target and the input that caused it.
set -euo pipefail
if [ $# -lt 2 ]; then echo "usage: $0 BUILD_DIR RUNS [SECONDS] [TARGET...]" >&2; exit 2; fi
build=$(cd "$1" && pwd)
runs=$2
seconds=${3:-0}
for n in "$runs" "$seconds"; do
  case $n in ''|*[!0-9]*) echo "run_fuzzers.sh: RUNS and SECONDS are whole numbers, got '$n'" >&2; exit 2 ;; esac
done
shift $(($# < 3 ? $# : 3))
src=$(cd "$(dirname "$0")/../.." && pwd)
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(fuzz_urdf fuzz_scenario fuzz_study_spec fuzz_cli)
artifacts=${OPSPACE_FUZZ_ARTIFACTS:-$build/fuzz-artifacts}
mkdir -p "$artifacts"
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
corpus_root=${OPSPACE_FUZZ_CORPUS:-$scratch}

for t in "${targets[@]}"; do
  case $t in
    fuzz_urdf) dict=urdf.dict seeds=("$src/systems/models" "$src/tests/data") ;;
    fuzz_scenario) dict=toml.dict seeds=("$src/studies/scenarios") ;;
    fuzz_study_spec) dict=toml.dict seeds=("$src/studies/specs") ;;
    fuzz_cli) dict=cli.dict seeds=("$src/tests/fuzz/corpus/cli") ;;
    *) echo "run_fuzzers.sh: unknown target '$t'" >&2; exit 2 ;;
  esac
  mkdir -p "$corpus_root/$t"
  limit=()
  [ "$seconds" -gt 0 ] && limit=(-max_total_time="$seconds")
  echo "== $t: $runs runs${limit:+, at most $seconds s}"
  # Run from the source tree: the CLI's seed arguments name shipped files by relative path.
  set +e
  (cd "$src" && "$build/tests/fuzz/$t" -runs="$runs" "${limit[@]}" -dict="$src/tests/fuzz/$dict" -timeout=60 \
     -rss_limit_mb=4096 -max_len=65536 -print_final_stats=1 -artifact_prefix="$artifacts/$t-" \
     "$corpus_root/$t" "${seeds[@]}") > "$scratch/$t.log" 2>&1
  rc=$?
  set -e
  grep -E "^Done|stat::number_of_executed_units|stat::average_exec_per_sec|stat::peak_rss_mb|finding|SUMMARY|ERROR: |Test unit written" "$scratch/$t.log" || true
  [ "$rc" -eq 0 ] || tail -60 "$scratch/$t.log" >&2
  if [ "$rc" -ne 0 ]; then
    echo "run_fuzzers.sh: $t found a problem (exit $rc); the input is in $artifacts" >&2
    exit 1
  fi
done
