"""Every notebook in notebooks/ executes without error and saves its figures.

The figures go to a temporary folder (POSEMOTION_FIGURES_DIR), so that a test run leaves the
committed notebooks/figures/ untouched."""

from pathlib import Path

import pytest

NOTEBOOKS = sorted((Path(__file__).resolve().parents[3] / "notebooks").glob("*.ipynb"))


@pytest.mark.skipif(not NOTEBOOKS, reason="no notebooks yet")
@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
def test_notebook_executes(path, tmp_path, monkeypatch):
    nbformat = pytest.importorskip("nbformat")
    nbclient = pytest.importorskip("nbclient")
    monkeypatch.setenv("MPLBACKEND", "Agg")
    figures = tmp_path / "figures"
    monkeypatch.setenv("POSEMOTION_FIGURES_DIR", str(figures))
    nb = nbformat.read(path, as_version=4)
    client = nbclient.NotebookClient(
        nb, timeout=600, kernel_name="python3", resources={"metadata": {"path": str(path.parent)}}
    )
    client.execute()
    saved = sorted(p.name for p in figures.glob("*.png"))
    assert saved, f"{path.name} saved no figure"
    committed = {p.name for p in (path.parent / "figures").glob("*.png")}
    assert set(saved) <= committed, (
        f"{path.name} saved figures that are not in notebooks/figures: {set(saved) - committed}"
    )
