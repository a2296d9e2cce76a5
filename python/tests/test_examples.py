"""The README's Python tour runs as written, and mypy --strict accepts it and the examples."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

from conftest import REPO


def readme_tour() -> str:
    text = (REPO / "README.md").read_text()
    section = text.split("## Python", 1)[1].split("\n## ", 1)[0]
    blocks = re.findall(r"```python\n(.*?)```", section, flags=re.S)
    assert blocks, "the README's Python section has a python block"
    return "\n".join(blocks)


def test_readme_tour_runs(tmp_path: Path) -> None:
    # In a directory of its own that has the repository's examples/ (the tour's hand file),
    # as a user's checkout would.
    tour = tmp_path / "tour.py"
    tour.write_text(readme_tour())
    (tmp_path / "examples").symlink_to(REPO / "examples")
    run = subprocess.run([sys.executable, str(tour)], cwd=tmp_path, capture_output=True, text=True, check=False)
    assert run.returncode == 0, run.stderr
    assert "<svg" in (tmp_path / "diagram.svg").read_text()
    lines = run.stdout.splitlines()
    assert lines[0] == "['f0_j0', 'f0_j1', 'f1_j0', 'f1_j1', 'f2_j0', 'f2_j1']"


def test_mypy_strict_on_the_examples(tmp_path: Path) -> None:
    tour = tmp_path / "readme_tour.py"
    tour.write_text(readme_tour())
    files = sorted(str(p) for p in (REPO / "examples" / "python").glob("*.py")) + [str(tour)]
    run = subprocess.run(
        [sys.executable, "-m", "mypy", "--config-file", str(REPO / "python" / "mypy.ini"), *files],
        cwd=REPO, capture_output=True, text=True, check=False,
    )
    assert run.returncode == 0, run.stdout + run.stderr


def test_optimize_grasp_meets_its_comparison() -> None:
    # examples/python/optimize_grasp.py exits non-zero unless gradient ascent's best margin is
    # within 1 % of the dense grid's with at least 10x fewer evaluations.
    run = subprocess.run(
        [sys.executable, str(REPO / "examples" / "python" / "optimize_grasp.py")],
        capture_output=True, text=True, check=False,
    )
    assert run.returncode == 0, run.stdout + run.stderr
    rows = {line.split()[0]: line.split() for line in run.stdout.splitlines()[1:3]}
    grid_calls, grid_best = int(rows["dense"][2]), float(rows["dense"][3])
    ascent_calls, ascent_best = int(rows["gradient"][2]), float(rows["gradient"][3])
    assert grid_calls >= 10 * ascent_calls and ascent_best >= 0.99 * grid_best
