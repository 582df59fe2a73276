"""Griffe extension: the reStructuredText bits of the docstrings, rendered as Markdown.

* Cross-reference roles (``:func:`name```, ``:class:`~posemotion.pose.PoseEstimator```, ...)
  become optional mkdocs-autorefs references to the object they name, resolved in the
  docstring's own scope; a name that the site does not render stays a plain code span.
* A paragraph ending in ``::`` introduces an indented literal block, which Markdown already
  renders as code: the ``::`` becomes ``:`` (or goes, when it stands alone), as in Sphinx.
* Doctest lines (``>>>``, ``...``) become a fenced ``pycon`` block instead of a quotation.
"""

from __future__ import annotations

import html
import re

import griffe

ROLE = re.compile(r":(?:py:)?(?:func|meth|class|mod|attr|data|exc|obj):`(~?)([\w.]+)`")
LITERAL_MARKER = re.compile(r"(\S?)([ \t]*)::$", re.MULTILINE)
DOCTEST = re.compile(r"^(?:>>>|\.\.\.)(?: |$)")


def _target(obj: griffe.Object, name: str) -> str:
    """The full path that ``name`` means inside ``obj``, canonical where griffe can tell."""
    head, _, rest = name.partition(".")
    try:
        path = obj.resolve(head)
    except griffe.NameResolutionError:
        return name
    if rest:
        path = f"{path}.{rest}"
    try:
        found = obj.modules_collection.get_member(path)
        return found.final_target.path if found.is_alias else found.path
    except (KeyError, griffe.AliasResolutionError, griffe.CyclicAliasError):
        return path


def _literal_marker(match: re.Match) -> str:
    char, space = match.groups()
    if not char:
        return ""  # "::" alone on its line
    return f"{char}:" if not space else char  # "word::" -> "word:", "word ::" -> "word"


def _fence_doctests(text: str) -> str:
    out: list[str] = []
    in_block = False
    for line in text.split("\n"):
        is_doctest = bool(DOCTEST.match(line))
        if is_doctest and not in_block:
            out.append("```pycon")
        elif not is_doctest and in_block:
            out.append("```")
        in_block = is_doctest
        out.append(line)
    if in_block:
        out.append("```")
    return "\n".join(out)


def _rewrite(obj: griffe.Object) -> None:
    docstring = obj.docstring
    if docstring is None:
        return

    def link(match: re.Match) -> str:
        tilde, name = match.groups()
        shown = name.rsplit(".", 1)[-1] if tilde else name
        target = html.escape(_target(obj, name), quote=True)
        return f'<autoref identifier="{target}" optional><code>{html.escape(shown)}</code></autoref>'

    text = ROLE.sub(link, docstring.value)
    text = LITERAL_MARKER.sub(_literal_marker, text)
    if ">>>" in text:
        text = _fence_doctests(text)
    docstring.value = text


class RestToMarkdown(griffe.Extension):
    def on_package(self, *, pkg: griffe.Module, **kwargs) -> None:
        stack: list[griffe.Object] = [pkg]
        while stack:
            obj = stack.pop()
            _rewrite(obj)
            stack.extend(member for member in obj.members.values() if not member.is_alias)
