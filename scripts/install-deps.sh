#!/usr/bin/env bash
# Installs every Debian package that sidewind's build, tests and demo need.
# Idempotent: quiet and quick when everything is already there.
set -euo pipefail
pkgs=(build-essential cmake pkg-config libfyaml-dev libassimp-dev libcmocka-dev
      libnlopt-dev coinor-libipopt-dev liblapack-dev libblas-dev libcgal-dev
      python3 python3-numpy python3-pytest python3-venv python3-pip # python/: the package, its tests
      prusa-slicer # tests/cli_export.sh: the exported parts must slice without repair
      libplplot-dev plplot-driver-cairo fonts-dejavu-core zlib1g-dev # report: plots (PLplot svg), renders
      chromium # tests/cli_report.sh: the page renders in headless Chromium
      valgrind # scripts/test.sh: the CLI tests once under memcheck
      libsqlite3-dev openmpi-bin libopenmpi-dev # study: results database (SQLite), cluster runs (MPI)
      clang libclang-rt-14-dev) # tests/fuzz: libFuzzer harnesses (scripts/fuzz.sh)
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && exit 0
echo "install-deps: installing ${missing[*]}" >&2
export DEBIAN_FRONTEND=noninteractive
SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO=sudo
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
