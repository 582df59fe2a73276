"""The package logs instead of printing; the command line decides what is shown."""

import ast
import logging
from pathlib import Path

import pytest

import posemotion as pm
from posemotion.app.cli import build_parser, main
from posemotion.app.logs import cli_logging, verbosity_level

PACKAGE = Path(pm.__file__).parent
#: The command line prints its results (tables, "wrote ...", one-line errors); nothing else may.
PRINTS_ALLOWED = {PACKAGE / "app" / "cli.py"}


def _prints(path: Path):
    tree = ast.parse(path.read_text(), str(path))
    return [
        n.lineno
        for n in ast.walk(tree)
        if isinstance(n, ast.Call) and isinstance(n.func, ast.Name) and n.func.id == "print"
    ]


def test_library_code_never_prints():
    offenders = {
        str(p.relative_to(PACKAGE)): _prints(p)
        for p in sorted(PACKAGE.rglob("*.py"))
        if p not in PRINTS_ALLOWED and _prints(p)
    }
    assert offenders == {}


def test_the_print_check_finds_a_print(tmp_path):
    f = tmp_path / "m.py"
    f.write_text("def f():\n    print('x')\n")
    assert _prints(f) == [2]


def test_the_package_logger_has_only_a_null_handler():
    logger = logging.getLogger("posemotion")
    assert any(isinstance(h, logging.NullHandler) for h in logger.handlers)
    assert not any(type(h) is logging.StreamHandler for h in logger.handlers)


@pytest.mark.parametrize(
    "verbose, quiet, level", [(0, False, logging.INFO), (1, False, logging.DEBUG), (2, True, logging.WARNING)]
)
def test_verbosity_level(verbose, quiet, level):
    assert verbosity_level(verbose, quiet) == level


def test_cli_logging_shows_records_at_its_level_and_restores_the_logger(capsys):
    logger = logging.getLogger("posemotion")
    before = (list(logger.handlers), logger.level, logger.propagate)
    child = logging.getLogger("posemotion.some.module")
    with cli_logging(logging.INFO):
        child.debug("hidden detail")
        child.info("a step")
        child.warning("a problem")
    child.info("after the block")
    err = capsys.readouterr().err.splitlines()
    assert err == ["a step", "posemotion: warning: a problem"]
    assert (list(logger.handlers), logger.level, logger.propagate) == before


def test_cli_logging_debug_names_the_logger(capsys):
    with cli_logging(logging.DEBUG):
        logging.getLogger("posemotion.pose.estimator").debug("stage timings")
    assert capsys.readouterr().err.strip() == "[posemotion.pose.estimator] stage timings"


def _demo_args(tmp_path):
    return ["demo", "--output", str(tmp_path), "--no-figures", "--rate", "50"]


def test_demo_command_steps_on_stderr_unless_quiet(tmp_path, capsys):
    assert main(["-v", *_demo_args(tmp_path / "a")]) == 0
    err = capsys.readouterr().err
    assert "[1/6]" in err and "done in" in err and "symmetry-aware" in err
    assert "[posemotion.pose.estimator] estimate:" in err  # DEBUG with -v
    assert main(["-q", *_demo_args(tmp_path / "b")]) == 0
    assert "[1/6]" not in capsys.readouterr().err


def test_the_subcommands_quiet_flag_means_warnings_only():
    args = build_parser().parse_args(["demo", "--quiet"])
    assert verbosity_level(args.verbose, args.quiet or args.quiet_command) == logging.WARNING
