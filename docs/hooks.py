"""MkDocs hook: pages that live elsewhere in the repository join the site under their own paths.

``README.md`` becomes the home page (``index.md``); ``docs/architecture.md`` and the notebooks
(``notebooks/*.ipynb``) keep their paths relative to the repository root, and so do the files
that the README and the architecture page link to (the README's figures). A relative link in
any of them therefore resolves in the site exactly as it does on the repository, and nothing
is copied by hand.

The API page of the facade lists ``posemotion.__all__``, read statically by griffe, each name
linked to the page that documents it (the ``<!-- facade-names -->`` marker).

Notebooks are executed by mkdocs-jupyter (``execute: true`` in ``mkdocs.yml``); their figures
are written to a temporary folder (``POSEMOTION_FIGURES_DIR``), as in the test suite, so a
build leaves ``notebooks/figures/`` untouched.
"""

from __future__ import annotations

import os
import re
import tempfile
from pathlib import Path

import griffe
from mkdocs.plugins import event_priority
from mkdocs.structure.files import File, Files

ROOT = Path(__file__).resolve().parents[1]
# repository file -> its path in the site
PAGES = {"README.md": "index.md", "docs/architecture.md": "docs/architecture.md"}
NOTEBOOKS = "notebooks/*.ipynb"
# Markdown links and images with a relative target: [text](target) or ![alt](target "title")
FACADE_MARKER = "<!-- facade-names -->"
LINK = re.compile(r"!?\[[^\]]*\]\(\s*<?([^)\s>]+)>?(?:\s+\"[^\"]*\")?\s*\)")


def _linked_files(markdown: str, source: Path) -> list[Path]:
    """Existing repository files that ``markdown`` (the text of ``source``) links to relatively."""
    found = []
    for target in LINK.findall(markdown):
        if re.match(r"^[a-z][a-z0-9+.-]*:|^/|^#", target, re.IGNORECASE):
            continue  # absolute URL, site-absolute path or anchor
        path = (source.parent / target.split("#", 1)[0]).resolve()
        if path.is_file() and ROOT in path.parents:
            found.append(path)
    return found


def on_config(config):
    if "POSEMOTION_FIGURES_DIR" not in os.environ:
        os.environ["POSEMOTION_FIGURES_DIR"] = tempfile.mkdtemp(prefix="posemotion-docs-figures-")
    return config


@event_priority(100)  # before mkdocs-jupyter, which turns the .ipynb files into pages
def on_files(files: Files, config) -> Files:
    added = set()

    def add(path: Path, src_uri: str) -> None:
        if src_uri in added or files.get_file_from_path(src_uri) is not None:
            return
        added.add(src_uri)
        if path == ROOT / src_uri:  # an ordinary file of the repository root (mkdocs-jupyter needs one)
            files.append(File(src_uri, str(ROOT), config.site_dir, config.use_directory_urls))
        else:
            files.append(File.generated(config, src_uri, abs_src_path=str(path)))

    for repo_path, src_uri in PAGES.items():
        source = ROOT / repo_path
        add(source, src_uri)
        for linked in _linked_files(source.read_text(encoding="utf-8"), source):
            rel = linked.relative_to(ROOT).as_posix()
            add(linked, PAGES.get(rel, rel))
    for notebook in sorted(ROOT.glob(NOTEBOOKS)):
        add(notebook, notebook.relative_to(ROOT).as_posix())
    return files


def _facade_table() -> str:
    """A Markdown table of ``posemotion.__all__``: name, kind and a link to where it is documented."""
    pkg = griffe.load("posemotion", search_paths=[str(ROOT / "python")], allow_inspection=False)
    rows = ["| name | kind | documented as |", "| --- | --- | --- |"]
    for name in pkg.exports:
        path = pkg.imports.get(name, f"{pkg.path}.{name}")
        try:
            obj = pkg.modules_collection.get_member(path)
            kind = (obj.final_target if obj.is_alias else obj).kind.value
        except (KeyError, griffe.AliasResolutionError, griffe.CyclicAliasError):
            kind = ""
        ref = f'<autoref identifier="{path}" optional><code>{path}</code></autoref>'
        rows.append(f"| `{name}` | {kind} | {ref} |")
    return "\n".join(rows)


def on_page_markdown(markdown: str, page, config, files) -> str:
    if FACADE_MARKER in markdown:
        markdown = markdown.replace(FACADE_MARKER, _facade_table())
    return markdown
