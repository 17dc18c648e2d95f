"""The docs are self-contained: no file points outside the repository, and every relative
link, image and file path named in the README, in docs/*.md and in the sources exists.

Checked: Markdown links and images ``[text](path)`` / ``![alt](path)`` (relative to the page),
paths in backticks that start with a top-level folder of the repository (relative to the
root; globs such as ``tests/reference_*.py`` must match a file), and every ``docs/….md`` or
``docs/….png`` named anywhere in the sources.
"""

from __future__ import annotations

import re
import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent

# The folders (and top-level files) whose text is checked; binary files are skipped.
SCANNED = ("python", "docs", "src", "tests", "benches", "scripts", "examples")
TOP_FILES = ("README.md", "Cargo.toml", "pyproject.toml")
BINARY = {".so", ".pyd", ".dll", ".png", ".npz", ".npy", ".pyc", ".nc", ".pdf", ".jpg"}
SKIP_DIRS = {"__pycache__", ".hypothesis", ".pytest_cache", "target", ".venv"}

# Written in two parts so that this file does not match itself.
OUTSIDE = "../" + "shared"
# Documents that live outside the repository and must not be cited by file name.
OUTSIDE_NAMES = ("DESIGN" + ".md", "EMS_VEHICLE" + ".md", "curved_spec" + ".md")

# Lines of the Rust core still citing an outside document, until the core's docs are
# updated (file, cited name); each entry must still be found, so that it is removed once fixed.
PENDING: set[tuple[str, str]] = set()

TOP_DIRS = ("src/", "python/", "docs/", "tests/", "benches/", "scripts/", "examples/")
LINK = re.compile(r"!?\[[^\]]*\]\(\s*<?([^)\s>]+)>?(?:\s+\"[^\"]*\")?\s*\)")
CODE_PATH = re.compile(r"`((?:" + "|".join(re.escape(d) for d in TOP_DIRS) + r")[^`\s]*)`")
DOCS_FILE = re.compile(r"\bdocs/[A-Za-z0-9_./-]+\.(?:md|png)\b")


def _tracked() -> set[str] | None:
    """The files git tracks (a checkout's repository), or None outside a git checkout."""
    git = shutil.which("git")
    if git is None or not (ROOT / ".git").exists():
        return None
    out = subprocess.run(
        [git, "ls-files", "-z"], cwd=ROOT, capture_output=True, check=False, timeout=60
    )
    if out.returncode != 0:
        return None
    return set(out.stdout.decode("utf-8", errors="replace").split("\0")) - {""}


def _text_files() -> list[Path]:
    """The repository's text files in the scanned folders: tracked by git when in a
    checkout (work in progress that is not added yet is not part of the repository)."""
    tracked = _tracked()
    files = [ROOT / name for name in TOP_FILES if (ROOT / name).is_file()]
    for folder in SCANNED:
        for path in sorted((ROOT / folder).rglob("*")):
            rel = path.relative_to(ROOT)
            if tracked is not None and rel.as_posix() not in tracked:
                continue
            if path.is_file() and path.suffix not in BINARY and not SKIP_DIRS & set(rel.parts):
                files.append(path)
    return files


def _read(path: Path) -> str:
    return path.read_bytes().decode("utf-8", errors="replace")


def _pages() -> list[Path]:
    return [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]


def _exists(target: str, base: Path) -> bool:
    """Whether ``target`` (a path, maybe a glob, maybe ending in /) names something under
    ``base``."""
    target = target.rstrip("/").rstrip(".,;:")
    if any(ch in target for ch in "*?["):
        return any(base.glob(target))
    return (base / target).exists()


def test_the_scan_sees_the_repository():
    files = {p.relative_to(ROOT).as_posix() for p in _text_files()}
    for expected in ("README.md", "src/lib.rs", "python/maglev/plot.py", "docs/model.md"):
        assert expected in files
    assert "python/maglev/_maglev.abi3.so" not in files  # binary: skipped


def test_no_file_points_outside_the_repository():
    offenders, pending = [], set()
    for path in _text_files():
        rel = path.relative_to(ROOT).as_posix()
        for n, line in enumerate(_read(path).splitlines(), start=1):
            if OUTSIDE in line:
                offenders.append(f"{rel}:{n}: {line.strip()}")
            for name in OUTSIDE_NAMES:
                if name in line:
                    if (rel, name) in PENDING:
                        pending.add((rel, name))
                    else:
                        offenders.append(f"{rel}:{n}: {line.strip()}")
    assert not offenders, "references outside the repository:\n" + "\n".join(offenders)
    fixed = PENDING - pending
    assert not fixed, f"fixed: remove {sorted(fixed)} from PENDING in tests/test_docs.py"


@pytest.mark.parametrize("page", _pages(), ids=lambda p: p.relative_to(ROOT).as_posix())
def test_every_relative_link_and_image_exists(page):
    text = _read(page)
    missing = []
    for target in LINK.findall(text):
        if re.match(r"^[a-z][a-z0-9+.-]*:", target) or target.startswith("#"):
            continue  # a URL or an anchor on the same page
        path = target.split("#", 1)[0]
        if path and not _exists(path, page.parent):
            missing.append(target)
    for target in CODE_PATH.findall(text):
        if not _exists(target, ROOT):
            missing.append(f"`{target}`")
    assert not missing, f"{page.name}: missing {missing}"


def test_every_docs_file_named_in_the_sources_exists():
    missing = []
    for path in _text_files():
        rel = path.relative_to(ROOT).as_posix()
        for name in DOCS_FILE.findall(_read(path)):
            if not (ROOT / name).is_file():
                missing.append(f"{rel}: {name}")
    assert not missing, "docs files named but missing:\n" + "\n".join(sorted(set(missing)))


def test_the_checks_would_catch_a_missing_path(tmp_path):
    page = tmp_path / "page.md"
    page.write_text("see [there](missing.md), ![fig](fig.png) and [web](https://x.org)\n")
    (tmp_path / "fig.png").write_bytes(b"")
    targets = [t for t in LINK.findall(page.read_text()) if not t.startswith("https:")]
    assert targets == ["missing.md", "fig.png"]
    assert not _exists("missing.md", tmp_path) and _exists("fig.png", tmp_path)
    assert CODE_PATH.findall("run `tests/reference_*.py` and `maglev.plot`") == [
        "tests/reference_*.py"
    ]
    assert _exists("tests/reference_*.py", ROOT) and not _exists("tests/nothing_*.py", ROOT)
