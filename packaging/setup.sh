#!/usr/bin/env bash
# FES Cycle setup: installs every build, run and test dependency from Debian bookworm
# packages (non-interactive, idempotent), builds, and then either runs the main job or
# passes the whole test suite.
#
#   bash packaging/setup.sh run     # set up, build, run fescycle (--headless without a display)
#   bash packaging/setup.sh test    # set up, build with warnings as errors, run every test,
#                                   # then the sanitizer stage (ASan + UBSan unit tests, fuzzing)
#   bash packaging/setup.sh deps    # only install the Debian packages
set -euo pipefail

mode="${1:-run}"
shift || true
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$here"

packages=(
  build-essential cmake ninja-build pkg-config git
  libeigen3-dev libbullet-dev nlohmann-json3-dev libsqlite3-dev sqlite3
  qt6-base-dev qt6-charts-dev libqt6opengl6-dev qt6-svg-dev libqt6sql6-sqlite
  libfastrtps-dev libfastcdr-dev fastddsgen
  libgtest-dev libgmock-dev libbenchmark-dev
  clang-format xvfb xauth x11-utils fonts-dejavu-core
  clang libclang-rt-14-dev llvm
)

install_packages() {
  local missing=()
  for p in "${packages[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  if ((${#missing[@]} == 0)); then
    echo "setup: all ${#packages[@]} Debian packages already installed"
    return
  fi
  local sudo=()
  [[ $(id -u) -eq 0 ]] || sudo=(sudo)
  echo "setup: installing ${missing[*]}"
  "${sudo[@]}" env DEBIAN_FRONTEND=noninteractive apt-get update -qq
  "${sudo[@]}" env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends \
    "${missing[@]}" >/dev/null
}

build() {
  local preset="$1"
  cmake --preset "$preset" >/dev/null
  cmake --build --preset "$preset" -j "$(nproc)"
}

# The ten slowest tests of the last run (ctest's cost data: name, runs, seconds), so a
# suite that grows slow is seen in every run's log.
slowest_tests() {
  local cost="$1/Testing/Temporary/CTestCostData.txt"
  [[ -f "$cost" ]] || return 0
  echo "setup: the ten slowest tests (seconds):"
  awk '/^---/ { exit } NF == 3 { printf "%8.1f  %s\n", $3, $1 }' "$cost" | sort -rn | awk 'NR <= 10'
}

# ctest with its output also in $1 (a log), then a check of that log for skipped tests:
# GoogleTest reports every test of a suite whose SetUpTestSuite failed as skipped, and CTest
# counts a skip as a pass, so a skip fails the run here. The one deliberate skip is
# RealTimeThread's on a machine that does not permit SCHED_FIFO.
ctest_without_skips() {
  local log="$1"
  shift
  local status=0
  ctest "$@" 2>&1 | tee "$log" || status=1
  local skipped
  skipped=$(grep -E '^[[:space:]]+[0-9]+ - .+ \(Skipped\)$' "$log" | grep -v ' - RealTimeThread[.]' || true)
  if [[ -n "$skipped" ]]; then
    echo "setup: tests skipped (a failed SetUpTestSuite reads as a skip; none may be):"
    echo "$skipped"
    status=1
  fi
  return "$status"
}

# Every fuzz target (tests/fuzz) for FES_FUZZ_SECONDS each, three at a time (two rounds of
# six on the 2-core CI machine; each still fuzzes its full time), on a copy of its
# committed corpus in the build tree (the repository is not modified); prints the
# executions per target. A crash, a leak, a sanitizer report or a violated invariant
# fails: the input is kept in build/asan/fuzz-run/<target>/ and its log printed.
run_fuzzers() {
  local seconds="${FES_FUZZ_SECONDS:-60}"
  local run_dir=build/asan/fuzz-run
  rm -rf "$run_dir"
  local targets=()
  for dir in tests/fuzz/corpus/*/; do targets+=("$(basename "$dir")"); done
  local status=0
  for ((i = 0; i < ${#targets[@]}; i += 3)); do
    local pids=() names=()
    for name in "${targets[@]:i:3}"; do
      mkdir -p "$run_dir/$name/corpus"
      cp tests/fuzz/corpus/"$name"/* "$run_dir/$name/corpus/"
      ./build/asan/tests/fuzz/fuzz_"$name" -max_total_time="$seconds" -timeout=10 \
        -rss_limit_mb=2048 -print_final_stats=1 -artifact_prefix="$run_dir/$name/" \
        "$run_dir/$name/corpus" >"$run_dir/$name/log" 2>&1 &
      pids+=("$!")
      names+=("$name")
    done
    for j in "${!pids[@]}"; do
      local name="${names[$j]}" rc=0
      wait "${pids[$j]}" || rc=$?
      local runs
      runs=$(awk '/^stat::number_of_executed_units:/ { print $2 }' "$run_dir/$name/log")
      printf 'setup: fuzz %-22s %10s executions in %s s, exit %d\n' "$name" "${runs:-?}" \
        "$seconds" "$rc"
      if ((rc != 0)); then
        status=1
        tail -n 60 "$run_dir/$name/log"
      fi
    done
  done
  return "$status"
}

# The sanitizer stage: the asan preset (clang, AddressSanitizer + UBSan, -O1) builds the
# engine and devices unit tests and the libFuzzer targets only; the unit tests and the
# corpus replay run under the sanitizers (ctest --preset asan), then every fuzz target runs.
sanitizer_stage() {
  local start=$SECONDS
  echo "setup: sanitizer stage (AddressSanitizer + UBSan, clang)"
  # called as `sanitizer_stage || ...`, where set -e does not apply: fail explicitly
  cmake --preset asan >/dev/null || return 1
  cmake --build --preset asan -j "$(nproc)" || return 1
  local built=$SECONDS
  local status=0
  export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1:strict_string_checks=1}"
  export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
  ctest_without_skips build/asan/ctest.log --preset asan || status=1
  slowest_tests build/asan
  local tested=$SECONDS
  run_fuzzers || status=1
  echo "setup: sanitizer stage $((SECONDS - start)) s (build $((built - start)) s," \
    "unit tests $((tested - built)) s, fuzzing $((SECONDS - tested)) s)"
  return "$status"
}

case "$mode" in
  deps)
    install_packages
    ;;
  run)
    install_packages
    build release
    if [[ -n "${DISPLAY:-}${WAYLAND_DISPLAY:-}" ]]; then
      exec ./build/release/app/fescycle "$@"
    else
      exec ./build/release/app/fescycle --headless "$@"
    fi
    ;;
  test)
    install_packages
    build ci
    export QT_QPA_PLATFORM=offscreen
    status=0
    ctest_without_skips build/ci/ctest.log --preset ci "$@" || status=$?
    slowest_tests build/ci
    sanitizer_stage || status=1
    exit "$status"
    ;;
  *)
    echo "usage: bash packaging/setup.sh run|test|deps" >&2
    exit 2
    ;;
esac
