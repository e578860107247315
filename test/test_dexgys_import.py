"""DexGYS-format records convert to AffordDex grasps; bad records are named, not fatal."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from afforddex_core.data.dexgys import DexGysError, convert, import_dexgys
from afforddex_core.geometry.rotations import quat_to_matrix


def _record(**change):
    grasp = [0.5, -0.25, 1.0, 0.0, 0.0, np.pi / 2] + [0.1 * k for k in range(22)]
    r = {"cate_id": "mug", "obj_id": "mug_17", "action_id": 1, "guidence": "use the mug by its handle",
         "seq_id": 3, "dex_grasp": grasp}
    r.update(change)
    return r


def test_a_record_converts():
    g = convert(_record())
    assert g.intention == "use" and g.category == "mug" and g.guidance.startswith("use the mug")
    assert np.allclose(g.translation, [0.11, -0.055, 0.22])
    assert np.allclose(quat_to_matrix(g.quat_wxyz), [[0, -1, 0], [1, 0, 0], [0, 0, 1]], atol=1e-9)
    assert len(g.joints) == 22 and g.joints[21] == pytest.approx(2.1)


@pytest.mark.parametrize("change, message", [({"dex_grasp": [0.0] * 27}, "28 finite"),
                                             ({"action_id": 7}, "action_id 7"),
                                             ({"guidence": None, "obj_id": None} | {"cate_id": 1}, None)])
def test_bad_records_are_named(change, message):
    if message is None:
        convert(_record(**change))  # odd but complete records still convert
        return
    with pytest.raises(DexGysError, match=message):
        convert(_record(**change), "r")


def test_file_import_keeps_good_records_and_lists_bad_ones(tmp_path):
    path = tmp_path / "dexgys.jsonl"
    bad = _record()
    del bad["dex_grasp"]
    path.write_text("\n".join(json.dumps(r) for r in (_record(), bad, _record(action_id=4))))
    grasps, problems = import_dexgys(path)
    assert [g.intention for g in grasps] == ["use", "handover"]
    assert len(problems) == 1 and "record 1" in problems[0] and "dex_grasp" in problems[0]
    out = tmp_path / "grasps.json"
    done = subprocess.run([sys.executable, "-m", "afforddex_ros.cli", "data", "import-dexgys", str(path), "--out",
                           str(out)], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert "wrote 2 grasps" in done.stdout and "skipped" in done.stderr
    assert json.loads(out.read_text())[1]["intentions"] == ["handover"]
