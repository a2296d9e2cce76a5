"""Shared fixtures: the repository, and the Rust crate's command-line tools as references."""

from __future__ import annotations

import json
import os
import subprocess
from pathlib import Path
from typing import Any, Optional

import pytest

REPO = Path(__file__).resolve().parents[2]
DATA = REPO / "examples" / "data"
HANDS = DATA / "hands"


def _tools_dir() -> Path:
    d = os.environ.get("FORCEFLOW_EXAMPLES")
    if d:
        return Path(d)
    return REPO / "target" / "debug" / "examples"


def tool(name: str, *args: str, stdin: Optional[str] = None) -> subprocess.CompletedProcess[str]:
    """Runs the Rust example `name` (built by the README's test command's `cargo test`, or
    here on demand) and returns the finished process."""
    exe = _tools_dir() / name
    if not exe.exists():
        subprocess.run(
            ["cargo", "build", "--quiet", "--example", name],
            cwd=REPO,
            check=True,
        )
        exe = REPO / "target" / "debug" / "examples" / name
    return subprocess.run(
        [str(exe), *args], input=stdin, capture_output=True, text=True, cwd=REPO, check=False
    )


def tool_json(name: str, *args: str, stdin: Optional[str] = None) -> Any:
    out = tool(name, *args, stdin=stdin)
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout)


@pytest.fixture(scope="session")
def repo() -> Path:
    return REPO
