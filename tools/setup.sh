#!/usr/bin/env bash
# Set-up for palletlab on Debian 12: installs the missing packages of tools/debian-packages.txt,
# configures and builds, then runs the main job or the test suite.
#
#   tools/setup.sh run    install, build Release, run `palletlab run` on the built-in default
#   tools/setup.sh test   install, build Release, run the test suite (CI runs this)
#   tools/setup.sh check  `test`, then clang-tidy over every source and the whole suite again under
#                         AddressSanitizer + UndefinedBehaviorSanitizer: run it before you submit
#   tools/setup.sh build  install and build Release only
#
# Why `test` leaves clang-tidy and the sanitizer build to `check`: the suite must stay well under
# 30 minutes on 2 cores, build included. Measured on 2 cores (2026-12-25): the Release build and
# suite take about 25 minutes, clang-tidy over the 228 sources 22 minutes more, and the second
# (ASan + UBSan) build and its run about 35 more; CI had reached 66 of its 90 minutes.
#
# Idempotent and incremental: packages already installed are not touched, and the builds in
# build/release and build/asan rebuild only what changed. As root it calls apt-get directly,
# otherwise through sudo. With CI set (as in CI), compiler warnings are errors.
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
mode=${1:-}
case "$mode" in
  run | test | check | build) ;;
  *)
    echo "usage: tools/setup.sh run|test|check|build" >&2
    exit 2
    ;;
esac
jobs=$(nproc 2>/dev/null || echo 2)

log() { printf '== %s\n' "$*"; }

install_packages() {
  local missing=() package
  while read -r package; do
    [[ -z "$package" || "$package" == \#* ]] && continue
    if ! dpkg-query -W -f='${Status}' "$package" 2>/dev/null | grep -q "install ok installed"; then
      missing+=("$package")
    fi
  done <"$here/tools/debian-packages.txt"
  if ((${#missing[@]} == 0)); then
    log "all $(grep -cv '^\s*\(#\|$\)' "$here/tools/debian-packages.txt") Debian packages present"
    return
  fi
  local sudo=()
  if ((EUID != 0)); then
    command -v sudo >/dev/null || { echo "tools/setup.sh: need root or sudo to install: ${missing[*]}" >&2; exit 1; }
    sudo=(sudo)
  fi
  log "installing ${#missing[@]} Debian packages: ${missing[*]}"
  "${sudo[@]}" apt-get update -qq
  DEBIAN_FRONTEND=noninteractive "${sudo[@]}" apt-get install -y -qq "${missing[@]}"
}

# configure_and_build <build dir> <cmake args...>
configure_and_build() {
  local dir=$1
  shift
  local werror=OFF
  [[ -n "${CI:-}" ]] && werror=ON
  if [[ ! -f "$dir/build.ninja" ]]; then
    log "configuring $dir"
    cmake -S "$here" -B "$dir" -G Ninja -DPALLETLAB_WERROR=$werror "$@"
  else
    cmake "$dir" -DPALLETLAB_WERROR=$werror "$@" >/dev/null
  fi
  log "building $dir"
  cmake --build "$dir" -j "$jobs"
}

install_packages
configure_and_build "$here/build/release" -DCMAKE_BUILD_TYPE=Release

case "$mode" in
  build) ;;
  run)
    log "running the main job: build/release/tools/palletlab run"
    "$here/build/release/tools/palletlab" run --out "$here/palletlab-out"
    ;;
  test)
    log "testing the Release build (clang-tidy and the sanitizer build: tools/setup.sh check)"
    ctest --test-dir "$here/build/release" --output-on-failure -j "$jobs" -LE tidy
    ;;
  check)
    log "testing the Release build, clang-tidy included"
    ctest --test-dir "$here/build/release" --output-on-failure -j "$jobs"
    # -O1 -g1 (line tables: symbolised stack traces, no variable info) compiles in about half the
    # time of RelWithDebInfo's -O2 -g; the tests run somewhat slower, which costs far less than the
    # build saves.
    configure_and_build "$here/build/asan" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DPALLETLAB_SANITIZE=ON \
      -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" -DPALLETLAB_BUILD_BENCHMARKS=OFF
    log "testing under AddressSanitizer + UndefinedBehaviorSanitizer"
    # alloc_dealloc_mismatch=0 and tools/lsan.supp: Debian's OpenCV 4.6 ximgproc EdgeDrawing (the
    # peer detector of `palletlab primitives`) frees a new[] buffer with delete and leaks small
    # buffers inside libopencv_ximgproc; its bugs, not ours (ASan cannot scope the mismatch check
    # to one library, LeakSanitizer can scope its suppression).
    ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:alloc_dealloc_mismatch=0 \
      LSAN_OPTIONS="suppressions=$here/tools/lsan.supp" \
      UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
      ctest --test-dir "$here/build/asan" --output-on-failure -j "$jobs"
    ;;
esac
