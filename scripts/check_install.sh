#!/usr/bin/env bash
# What a user gets from a plain install, checked outside the repository:
#  1. the wheel in a fresh venv with the newest NumPy: `posemotion demo` writes its outputs and
#     `pip check` is clean;
#  2. Pinocchio (PyPI `pin`) installed beside it is 3 or newer, keeps NumPy 2 and imports with
#     posemotion in one process; with example-robot-data too (the [arm] extra) the demo also
#     writes the Panda's joint trajectory and leaves the set-points as they were;
#  3. the same wheel with NumPy 1.26: a quick subset of the tests.
# Needs `make setup` first (the wheel is built with .venv, reusing its C++ build).
set -euo pipefail
cd "$(dirname "$0")/.."
repo=$(pwd)
export CMAKE_POLICY_VERSION_MINIMUM=3.5
export CMAKE_BUILD_PARALLEL_LEVEL=${CMAKE_BUILD_PARALLEL_LEVEL:-2}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

echo "check-install: building the wheel"
.venv/bin/python -m pip wheel -q . --no-deps -w "$work/dist"
wheel=$(ls "$work"/dist/posemotion-*.whl)

echo "check-install: fresh venv, newest NumPy, posemotion demo outside the repository"
python3 -m venv "$work/venv"
"$work/venv/bin/python" -m pip install -qq --upgrade pip
"$work/venv/bin/python" -m pip install -qq "$wheel"
"$work/venv/bin/python" -m pip check
"$work/venv/bin/python" -c "import numpy, posemotion; print('check-install: numpy', numpy.__version__, 'posemotion', posemotion.__version__)"
(cd "$work" && POSEMOTION_CACHE="$work/cache" "$work/venv/bin/posemotion" demo --output "$work/demo" --quiet)
for f in setpoints.csv pose.json detection.png setpoint_profiles.png; do
  test -s "$work/demo/$f" || { echo "check-install: the demo did not write $f" >&2; exit 1; }
done
test ! -e "$work/demo/joints.csv" || { echo "check-install: joints.csv without the [arm] extra" >&2; exit 1; }

echo "check-install: pip install pin beside it"
"$work/venv/bin/python" -m pip install -qq pin
"$work/venv/bin/python" -m pip check
"$work/venv/bin/python" - <<'PY'
import numpy, pinocchio, posemotion
major = int(pinocchio.__version__.split(".")[0])
assert major >= 3, f"pip chose Pinocchio {pinocchio.__version__}, expected 3 or newer"
assert numpy.__version__.split(".")[0] == "2", numpy.__version__
print("check-install: pinocchio", pinocchio.__version__, "numpy", numpy.__version__, "posemotion", posemotion.__version__)
PY

echo "check-install: the [arm] extra (pin, example-robot-data): the demo tracks its task with the Panda"
"$work/venv/bin/python" -m pip install -qq example-robot-data
"$work/venv/bin/python" -m pip check
(cd "$work" && POSEMOTION_CACHE="$work/cache" "$work/venv/bin/posemotion" demo --output "$work/demo-arm" --quiet)
for f in joints.csv joints.json joint_profiles.png; do
  test -s "$work/demo-arm/$f" || { echo "check-install: the demo with the [arm] extra did not write $f" >&2; exit 1; }
done
cmp "$work/demo/setpoints.csv" "$work/demo-arm/setpoints.csv" || { echo "check-install: the arm changed setpoints.csv" >&2; exit 1; }

echo "check-install: NumPy 1.26 with the same wheel, a quick subset of the tests"
python3 -m venv "$work/venv-numpy1"
"$work/venv-numpy1/bin/python" -m pip install -qq --upgrade pip
"$work/venv-numpy1/bin/python" -m pip install -qq "numpy>=1.26,<2" "$wheel" pytest
"$work/venv-numpy1/bin/python" -c "import numpy; assert numpy.__version__.startswith('1.'), numpy.__version__"
(cd "$work" && "$work/venv-numpy1/bin/python" -m pytest -q -p no:cacheprovider --rootdir "$repo" \
  "$repo/tests/python/geometry" "$repo/tests/python/motion/test_motion.py" "$repo/tests/python/linemod" \
  "$repo/tests/python/pose/test_pose_primitives.py" "$repo/tests/python/io")
echo "check-install: ok"
