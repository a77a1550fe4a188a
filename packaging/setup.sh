#!/usr/bin/env bash
# FES Cycle setup: installs every build, run and test dependency from Debian bookworm
# packages (non-interactive, idempotent), builds, and then either runs the main job or
# passes the whole test suite.
#
#   bash packaging/setup.sh run     # set up, build, run fescycle (--headless without a display)
#   bash packaging/setup.sh test    # set up, build with warnings as errors, run every test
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
  awk '/^---/ { exit } NF == 3 { printf "%8.1f  %s\n", $3, $1 }' "$cost" | sort -rn | head -10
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
    ctest --preset ci "$@" || status=$?
    slowest_tests build/ci
    exit "$status"
    ;;
  *)
    echo "usage: bash packaging/setup.sh run|test|deps" >&2
    exit 2
    ;;
esac
