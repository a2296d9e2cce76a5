"""examples/python/ray_scoring.py on a local Ray: the parquet file equals the in-process
score_grasps row for row."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq

import forceflow as ff
from conftest import HANDS, REPO

SCRIPT = REPO / "examples" / "python" / "ray_scoring.py"
HAND = str(HANDS / "paper_hand.urdf")


def test_ray_scoring_equals_in_process(tmp_path: Path) -> None:
    hand = ff.Hand.from_urdf(HAND)
    specs = ["sphere:0.2", "tsuzumi:0.1", "cylinder:0.15,0.5"]
    objects = [ff.dataset.parse_object(s) for s in specs]
    data = ff.dataset.make_dataset(hand, objects, 3000, seed=5, torques=ff.paper_torques(), tilt=0.01)
    data["angles"][7, 0] = np.nan  # a bad row stays a code in its row
    np.savez(tmp_path / "grasps.npz", **data)
    out = tmp_path / "results.parquet"
    args = [sys.executable, str(SCRIPT), "--hand", HAND]
    for s in specs:
        args += ["--object", s]
    args += ["--input", str(tmp_path / "grasps.npz"), "--out", str(out), "--batch-size", "700"]
    run = subprocess.run(args, capture_output=True, text=True, timeout=600, check=False)
    assert run.returncode == 0, run.stderr[-3000:]
    table = pq.read_table(out).to_pydict()
    ref = ff.score_grasps(hand, objects, data["object_index"], data["poses"], data["angles"], data["torques"])
    cols = ff.dataset.columns(ref)
    expected = ["status"] + [f"{k}_{a}" for k in ("slides", "min_min", "max_max") for a in "xyz"] + ["contacts"]
    assert list(table) == expected
    for k in expected:
        np.testing.assert_array_equal(np.asarray(table[k]), cols[k], err_msg=k)
    assert table["status"][7] == ff.STATUS["error"]
    assert len(set(table["status"])) >= 2


def test_ray_scoring_generates_a_dataset(tmp_path: Path) -> None:
    out = tmp_path / "gen.parquet"
    args = [sys.executable, str(SCRIPT), "--hand", str(HANDS / "bh8_class.urdf"), "--object", "sphere:0.035",
            "--object", "cylinder:0.03,0.12", "--grasps", "500", "--objects", "3", "--seed", "2", "--out", str(out)]
    run = subprocess.run(args, capture_output=True, text=True, timeout=600, check=False)
    assert run.returncode == 0, run.stderr[-3000:]
    t = pq.read_table(out)
    assert t.num_rows == 500 and "status" in t.column_names
    # A bad flag is an argparse error, not a traceback.
    bad = subprocess.run([sys.executable, str(SCRIPT), "--hand", HAND], capture_output=True, text=True, check=False)
    assert bad.returncode == 2 and "required" in bad.stderr
