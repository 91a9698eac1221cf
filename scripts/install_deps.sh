#!/usr/bin/env bash
# Installs every build and run dependency of the project from Debian packages.
# Idempotent: packages already present are skipped; apt-get runs only if
# something is missing. Nothing is downloaded from anywhere but Debian's
# package registry.
#
#   scripts/install_deps.sh            all dependencies (deal.II included)
#   scripts/install_deps.sh --no-dealii  everything but deal.II (UMAT-only users)
set -euo pipefail

with_dealii=1
for arg in "$@"; do
  case "$arg" in
    --no-dealii) with_dealii=0 ;;
    -h|--help) sed -n 2,9p "$0"; exit 0 ;;
    *) echo "install_deps.sh: unknown option '$arg' (allowed: --no-dealii)" >&2; exit 2 ;;
  esac
done

packages=(
  build-essential cmake pkg-config gfortran
  libeigen3-dev          # material/, calibration/: small dense linear algebra
  libgsl-dev             # calibration/: nonlinear least squares; material/ reference ODE solutions
  libgtest-dev libgmock-dev googletest   # tests/
  libbenchmark-dev       # benchmarks
  nlohmann-json3-dev     # calibration file, parameter files
  libcli11-dev           # command-line parsing
  gnuplot-nox            # PNG figures (pngcairo terminal)
  python3                # calibration/analysis/regenerate_default.sh (its manifest test), docs/dem_studies scripts
  git                    # the version string names the commit (git describe); its test
)
if [ "$with_dealii" = 1 ]; then
  packages+=(libdeal.ii-dev openmpi-bin)   # fe_demo/: deal.II 9.4 with MPI, p4est, PETSc, Trilinos
fi

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install_deps: all ${#packages[@]} packages already installed"
  exit 0
fi

echo "install_deps: installing ${#missing[@]} missing packages: ${missing[*]}"
SUDO=""
if [ "$(id -u)" != 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update
$SUDO apt-get install -y --no-install-recommends "${missing[@]}"
echo "install_deps: done"
