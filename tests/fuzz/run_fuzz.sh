#!/usr/bin/env bash
# The scene-parser fuzzer (issue 18): builds tests/fuzz/project with clang (libFuzzer, ASan, UBSan)
# and runs it for FUZZ_SECONDS (default 600) on a seed corpus of every shipped scene and
# tests/fuzz/corpus. No crash, no hang (10 s per input), no sanitizer report, no exception other
# than scene::SceneError, and every parsed scene round-trips through to_toml.
#   bash tests/fuzz/run_fuzz.sh WORKDIR
# A finding is left in WORKDIR/artifacts/; copy it into tests/fuzz/regressions/, where
# Fuzz.RegressionInputsAreRefusedOrRoundTrip runs it in every build.
# Without clang++ and libFuzzer (Debian: clang, libclang-rt-14-dev) it is skipped (exit 77),
# unless CRACKLE_REQUIRE_FUZZ=1 (.ci/test), when it fails.
set -euo pipefail
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
work=$1
seconds=${FUZZ_SECONDS:-600}
if ! command -v clang++ >/dev/null || ! ls /usr/lib/llvm-*/lib/clang/*/lib/linux/libclang_rt.fuzzer-x86_64.a >/dev/null 2>&1; then
  msg="no clang++ with libFuzzer (apt-get install clang libclang-rt-14-dev)"
  if [ "${CRACKLE_REQUIRE_FUZZ:-0}" = 1 ]; then echo "fuzz: $msg" >&2; exit 1; fi
  echo "fuzz skipped: $msg"
  exit 77
fi
rm -rf "$work/corpus" "$work/artifacts"
mkdir -p "$work/corpus" "$work/artifacts"
CXX=clang++ cmake -S "$ROOT/tests/fuzz/project" -B "$work/build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo > "$work/configure.log"
cmake --build "$work/build" > "$work/build.log"
while IFS= read -r -d '' f; do
  cp "$f" "$work/corpus/$(echo "${f#"$ROOT"/}" | tr / _)"
done < <(find "$ROOT/scenes" "$ROOT/tests/fuzz/corpus" "$ROOT/tests/fuzz/regressions" -type f ! -name '.*' -print0)
echo "fuzz: $(ls "$work/corpus" | wc -l) seed inputs, $seconds s"
set +e
"$work/build/fuzz_scene" -max_total_time="$seconds" -timeout=10 -error_exitcode=3 -timeout_exitcode=4 -rss_limit_mb=2048 -print_final_stats=1 \
  -artifact_prefix="$work/artifacts/" "$work/corpus" > "$work/fuzz.log" 2>&1
rc=$?
set -e
grep -E "^Done|stat::number_of_executed_units|stat::peak_rss_mb" "$work/fuzz.log" || true
if [ $rc -ne 0 ] || [ -n "$(ls -A "$work/artifacts")" ]; then
  grep -E "fuzz_scene:|ERROR|SUMMARY" "$work/fuzz.log" | head -20
  echo "fuzz: FAILED (exit $rc); inputs in $work/artifacts/: copy them into tests/fuzz/regressions/" >&2
  exit 1
fi
echo "fuzz: no crash, hang or sanitizer report in $seconds s"
