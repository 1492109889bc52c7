"""The studies' result files: rows kept across runs, one JSON list per study."""

from __future__ import annotations

import json
import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def code_commit() -> str:
    """The commit of the code a study row was measured with ("+" when pulph/ differs)."""

    def git(*args):
        return subprocess.run(["git", *args], cwd=ROOT, capture_output=True,
                              text=True).stdout.strip()

    return git("rev-parse", "--short", "HEAD") + ("+" if git("status", "--porcelain",
                                                              "pulph") else "")


def commit_of(checkout: Path) -> str:
    """The short commit of another checkout (a study's --before), stored in its rows
    instead of the checkout's path, which means nothing outside this machine."""
    return subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=checkout,
                          capture_output=True, text=True).stdout.strip()


def merged(out: Path, new: list[dict], key) -> list[dict]:
    """The rows stored in ``out``.json that no row of ``new`` replaces (same ``key(row)``),
    followed by ``new``. Read again before each write, so that two runs of a study at once
    keep each other's rows."""
    path = out.with_suffix(".json")
    old = json.loads(path.read_text()) if path.exists() else []
    have = {key(r) for r in new}
    return [r for r in old if key(r) not in have] + list(new)
