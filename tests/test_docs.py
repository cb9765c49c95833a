"""The repository's own documents: every section (§) and decision (D, Q) reference in the code, the
notebooks and the command line's help resolves to a heading or a decision of docs/physics.md, and
the README's links and commands point at things that exist."""

import json
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PHYSICS = (ROOT / "docs" / "physics.md").read_text()
HEADINGS = {m.group(1) for m in re.finditer(r"^#+\s*(\d+(?:\.\d+)*[a-z]?)\b", PHYSICS, re.M)}
DECISIONS = set(re.findall(r"^\| (D\d+) \|", PHYSICS, re.M)) | set(re.findall(r"^- (Q\d+)\.", PHYSICS, re.M))


def _sources():
    files = list((ROOT / "dem_asphalt").rglob("*.py")) + list((ROOT / "dem_asphalt").rglob("*.pyx"))
    files += list((ROOT / "dem_asphalt").rglob("*.pxi")) + list((ROOT / "notebooks").glob("*.ipynb"))
    files += [ROOT / "notebooks" / "build_notebooks.py", ROOT / "README.md"]
    files += list((ROOT / "benchmarks").glob("*.py")) + list((ROOT / "tests").glob("*.py"))
    return [p for p in files if p.name != "test_docs.py"]


def _help_texts():
    from dem_asphalt.__main__ import build_parser

    parser = build_parser()
    texts = [parser.format_help()]
    for action in parser._subparsers._group_actions:
        texts += [sub.format_help() for sub in action.choices.values()]
    return texts


def test_physics_doc_has_the_decisions_and_the_sections():
    assert {f"D{k}" for k in range(1, 21)} <= DECISIONS
    assert {str(k) for k in range(0, 13)} <= HEADINGS


def _text(path):
    """A file's text; a notebook's cell sources only (its images are base64 noise)."""
    if path.suffix == ".ipynb":
        return "\n".join("".join(c["source"]) for c in json.loads(path.read_text())["cells"])
    return path.read_text(errors="ignore")


@pytest.mark.parametrize("path", _sources(), ids=lambda p: str(p.relative_to(ROOT)))
def test_every_reference_resolves(path):
    text = _text(path)
    sections = set(re.findall(r"§\s*(\d+(?:\.\d+)*[a-z]?)", text))
    assert not sections - HEADINGS, f"§ without a heading in docs/physics.md: {sorted(sections - HEADINGS)}"
    decisions = set(re.findall(r"(?<![\w.-])([DQ]\d{1,2})(?![\w.])", text))
    assert not decisions - DECISIONS, f"decisions not in docs/physics.md: {sorted(decisions - DECISIONS)}"


def test_the_command_line_help_refers_to_existing_sections():
    for text in _help_texts():
        sections = set(re.findall(r"§\s*(\d+(?:\.\d+)*[a-z]?)", text))
        assert sections <= HEADINGS, sorted(sections - HEADINGS)


def test_readme_links_exist():
    readme = (ROOT / "README.md").read_text()
    for target in re.findall(r"\]\(([^)#:]+)\)", readme):
        assert (ROOT / target).exists(), f"README links to a missing {target}"


def test_readme_map_names_tests_and_functions_that_exist():
    readme = (ROOT / "README.md").read_text()
    for path, name in re.findall(r"`(test_\w+\.py)::(test_\w+)`", readme):
        assert f"def {name}(" in (ROOT / "tests" / path).read_text(), f"{path}::{name}"
    for path in re.findall(r"`(test_\w+\.py)`", readme):
        assert (ROOT / "tests" / path).exists(), path
    for kernel in re.findall(r"`_core/(_\w+\.pyx)`", readme):
        assert (ROOT / "dem_asphalt" / "_core" / kernel).exists(), kernel
