"""Every document the project cites exists: a path under docs/ (or any other of the repository's
files named with a folder) written in code, comments or prose, and every relative link of a
Markdown file."""
from __future__ import annotations

import re
import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
# a cited file: a folder of the repository, then a name with an extension of a text document
CITED = re.compile(r"(?<![\w./-])((?:docs|fsw|sil|tools|cli|node|targets|examples|scripts|tests|gsscommon)"
                   r"/[\w./-]*\.(?:md|h|c|py|toml|sh|lcm|txt))\b")
THIRD_PARTY_HASH = re.compile(r"^[0-9a-f]{64}\s")  # scripts/bootstrap.sh's SHA-256 list of the fetched files
LINK = re.compile(r"\]\(([^)#\s]+)(?:#[^)]*)?\)")


def tracked() -> list[Path]:
    out = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True, check=True).stdout
    return [ROOT / p for p in out.splitlines()
            if Path(p).suffix in (".md", ".c", ".h", ".py", ".sh", ".toml", ".lcm", ".txt", "") and (ROOT / p).is_file()]


def test_every_cited_file_exists():
    missing = []
    for path in tracked():
        try:
            text = path.read_text()
        except UnicodeDecodeError:
            continue
        for line in text.splitlines():
            if "cJSON" in line or THIRD_PARTY_HASH.match(line):  # a path inside the fetched Unity's tree
                continue
            for m in CITED.finditer(line):
                cited = m.group(1).rstrip(".")
                if "NAME" in cited:  # a placeholder
                    continue
                if not (ROOT / cited).exists():
                    missing.append(f"{path.relative_to(ROOT)}: {cited}")
    assert not missing, "cited but not in the repository:\n" + "\n".join(missing)


def test_every_relative_markdown_link_resolves():
    missing = []
    for path in tracked():
        if path.suffix != ".md":
            continue
        for m in LINK.finditer(path.read_text()):
            target = m.group(1)
            if re.match(r"^[a-z]+:", target):  # http:, mailto: ...
                continue
            if not (path.parent / target).exists():
                missing.append(f"{path.relative_to(ROOT)}: {target}")
    assert not missing, "links to files the repository lacks:\n" + "\n".join(missing)


def test_the_check_can_fail(tmp_path):
    """The pattern finds a citation of a missing document (so an empty result means something)."""
    missing = "docs/" + "no_such_guide.md"  # built, so that this file cites no missing document
    text = f"see {missing} and fsw/src/gss_flight.c"
    found = [m.group(1) for m in CITED.finditer(text)]
    assert found == [missing, "fsw/src/gss_flight.c"]
    assert not (ROOT / missing).exists()
