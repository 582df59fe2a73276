#!/usr/bin/env bash
# Idempotent set-up: Debian packages (when missing), a virtual environment in .venv,
# and posemotion installed into it with its test extras. Safe to run again: it only
# does what is missing, and the C++ build directory is reused (incremental builds).
set -euo pipefail
cd "$(dirname "$0")/.."

SYSTEM_PACKAGES=(build-essential libopencv-dev libopencv-contrib-dev libeigen3-dev pybind11-dev
                 libpcl-dev libgtest-dev libnanoflann-dev python3-venv clang-format)
missing=()
for pkg in "${SYSTEM_PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed" || missing+=("$pkg")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing system packages: ${missing[*]}"
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

PYTHON=${PYTHON:-python3}
if [ ! -x .venv/bin/python ]; then
  echo "setup: creating virtual environment .venv"
  "$PYTHON" -m venv .venv
fi
# Debian's CMake configs of some packages predate CMake 4's minimum policy version.
export CMAKE_POLICY_VERSION_MINIMUM=3.5
export CMAKE_BUILD_PARALLEL_LEVEL=${CMAKE_BUILD_PARALLEL_LEVEL:-2}
.venv/bin/python -m pip install -qq --upgrade pip
echo "setup: building and installing posemotion into .venv"
.venv/bin/python -m pip install -qq ".[test,lint]"
