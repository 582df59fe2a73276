# The two commands of the README:
#   make demo   set up (system packages, .venv, posemotion) and run the main job
#   make test   set up and run every test: C++ (ctest), Python (pytest), notebooks
# `make lint` checks the style (ruff, clang-format) and the types (mypy on the package, its
# stub and the examples); `make format` applies the style.
# Both are idempotent. `make sanitize` runs the C++ tests under ASan + UBSan, `make fuzz` the
# libFuzzer targets of the file readers (tests/fuzz) for FUZZ_SECONDS each.
# `make docs` builds the API documentation site into docs/_build (mkdocs.yml).
SHELL := /bin/bash
JOBS ?= 2
export CMAKE_POLICY_VERSION_MINIMUM := 3.5
export CMAKE_BUILD_PARALLEL_LEVEL := $(JOBS)
CMAKE_TEST_FLAGS := -DPOSEMOTION_BUILD_TESTS=ON -DPOSEMOTION_BUILD_PYTHON=OFF

.PHONY: setup demo test test-cpp test-python check-install lint format docs sanitize fuzz wheel clean

PY_SOURCES := python tests examples notebooks scripts docs
# The C++ sources under clang-format (.clang-format at the root; Debian's clang-format 14).
CXX_SOURCES = $(shell git ls-files 'cpp/*.cpp' 'cpp/*.hpp' 'python/bindings/*.cpp' 'python/bindings/*.hpp' \
  'tests/cpp/*.cpp' 'tests/cpp/*.hpp' 'tests/benchmarks/*.cpp' 'tests/fuzz/*.cpp' 'tests/fuzz/*.hpp')

setup:
	./scripts/setup.sh

demo: setup
	.venv/bin/posemotion demo --output demo-output

test: setup test-cpp test-python

test-cpp:
	cmake -S . -B build/cpp -DCMAKE_BUILD_TYPE=Release $(CMAKE_TEST_FLAGS)
	cmake --build build/cpp -j $(JOBS)
	ctest --test-dir build/cpp --output-on-failure -j $(JOBS)

test-python:
	.venv/bin/python -m pytest tests/python

# a plain install outside the repository: the demo with the newest NumPy, a test subset with NumPy 1.26
check-install: setup
	./scripts/check_install.sh

# ruff (lint + format) and clang-format, as configured in pyproject.toml and .clang-format
lint: setup
	.venv/bin/ruff check $(PY_SOURCES)
	.venv/bin/ruff format --check $(PY_SOURCES)
	clang-format --dry-run --Werror $(CXX_SOURCES)
	.venv/bin/mypy

format: setup
	.venv/bin/ruff check --fix $(PY_SOURCES)
	.venv/bin/ruff format $(PY_SOURCES)
	clang-format -i $(CXX_SOURCES)

# The docs extra of pyproject.toml (without reinstalling posemotion), then the site: the API
# reference from the docstrings and _core.pyi (read statically), the README, docs/architecture.md
# and the notebooks, executed with the installed package. Warnings are errors (--strict).
DOCS_REQUIREMENTS = .venv/bin/python -c 'import tomllib; \
  print(*tomllib.load(open("pyproject.toml", "rb"))["project"]["optional-dependencies"]["docs"], sep="\n")'

docs: setup
	.venv/bin/python -m pip install -qq -r <($(DOCS_REQUIREMENTS))
	NO_MKDOCS_2_WARNING=1 .venv/bin/mkdocs build --strict

sanitize:
	cmake -S . -B build/asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DPOSEMOTION_SANITIZE=ON $(CMAKE_TEST_FLAGS)
	cmake --build build/asan -j $(JOBS)
	ASAN_OPTIONS=detect_leaks=0:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
	  ctest --test-dir build/asan --output-on-failure -j $(JOBS)

# libFuzzer targets of the readers (clang, ASan, UBSan) over tests/fuzz/corpus, FUZZ_SECONDS each
FUZZ_SECONDS ?= 30
fuzz:
	JOBS=$(JOBS) ./scripts/fuzz.sh $(FUZZ_SECONDS)

wheel:
	mkdir -p dist && time .venv/bin/python -m pip wheel . -w dist --no-deps

clean:
	rm -rf build dist demo-output docs/_build
