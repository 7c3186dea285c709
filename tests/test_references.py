"""The project stands alone: every file its code and docs name is in the
repository, every `docs/theory.md §N` names a section that exists, and
nothing points at design notes the project does not ship."""

import re
import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
TEXT = (".rs", ".py", ".pyi", ".md", ".toml", ".txt", "")


def project_files() -> list[Path]:
    out = subprocess.run(
        ["git", "ls-files", "--cached", "--others", "--exclude-standard"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        check=True,
    ).stdout.split()
    files = [ROOT / p for p in out]
    return [p for p in files if p.is_file() and p.suffix in TEXT and p.stat().st_size < 2_000_000]


def read(p: Path) -> str:
    try:
        return p.read_text(encoding="utf-8")
    except UnicodeDecodeError:
        return ""


FORBIDDEN = re.compile(r"DESIGN\.md|\.\./shared|/work/shared")
PATH = re.compile(r"(?<![\w./-])((?:docs|tests|benches|scripts|examples|crates|python)/[\w./-]*\w)")
SECTION = re.compile(r"docs/theory\.md §(\d+)")


def test_nothing_names_the_design_notes():
    hits = [
        f"{p.relative_to(ROOT)}:{n}"
        for p in project_files()
        if p.name != "test_references.py"
        for n, line in enumerate(read(p).splitlines(), 1)
        if FORBIDDEN.search(line)
    ]
    assert not hits, hits


def bases(p: Path) -> list[Path]:
    """Where a path named in p may start: the repository, or (as Rust code
    names its files, `tests/common/panda.rs`) the crate that holds p."""
    crates = [d for d in p.parents if d.is_relative_to(ROOT) and (d / "Cargo.toml").is_file()]
    return [ROOT, *crates[:1]]


def test_every_named_path_exists():
    missing = []
    for p in project_files():
        if p.name == "test_references.py":
            continue
        for n, line in enumerate(read(p).splitlines(), 1):
            for m in PATH.finditer(line):
                name = m.group(1).rstrip(".")
                if any(ch in name for ch in "*{}") or "..." in name:
                    continue
                if not any((base / name).exists() for base in bases(p)):
                    missing.append(f"{p.relative_to(ROOT)}:{n}: {name}")
    assert not missing, missing


def test_every_cited_theory_section_exists():
    theory = read(ROOT / "docs" / "theory.md")
    sections = set(re.findall(r"^## (\d+)\.", theory, flags=re.M))
    bad = [
        f"{p.relative_to(ROOT)}:{n}: §{m}"
        for p in project_files()
        for n, line in enumerate(read(p).splitlines(), 1)
        for m in SECTION.findall(line)
        if m not in sections
    ]
    assert sections and not bad, bad
