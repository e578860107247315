"""A hand config can point at an external URDF or MJCF (with meshes) instead of a built-in model."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import torch
import trimesh
import yaml

from afforddex_core.hand.config import CONFIG_DIR, HandConfigError, load_hand_config
from afforddex_core.hand.model import HandModel
from afforddex_core.robots.leap_hand import LEAP_RIGHT
from afforddex_core.robots.mjcf import to_mjcf
from afforddex_core.robots.urdf import to_urdf

F64 = torch.float64


def leap_files_with_a_mesh(tmp: Path) -> tuple[Path, Path]:
    """Generated LEAP URDF and MJCF whose palm is a mesh file (like the official URDF's STL links)."""
    palm = trimesh.util.concatenate([trimesh.creation.box(extents=2 * np.array(g.size), transform=g.pose.matrix)
                                     for g in LEAP_RIGHT.link("palm").geoms])
    palm.export(tmp / "palm.stl")
    urdf = to_urdf(LEAP_RIGHT)
    start = urdf.index('<link name="palm">')
    end = urdf.index("</link>", start)
    urdf = urdf[:start] + ('<link name="palm"><visual><geometry><mesh filename="palm.stl"/></geometry></visual>'
                           '<collision><geometry><mesh filename="palm.stl"/></geometry></collision>') + urdf[end:]
    (tmp / "leap.urdf").write_text(urdf)
    mjcf = to_mjcf(LEAP_RIGHT).replace('<compiler angle="radian" autolimits="true"/>',
                                       '<compiler angle="radian" autolimits="true"/><asset>'
                                       '<mesh name="palm_mesh" file="palm.stl"/></asset>')
    body = mjcf.index('<body name="palm"')
    first_geom = mjcf.index("<geom", body)
    mjcf = mjcf[:first_geom] + '<geom type="mesh" mesh="palm_mesh"/>\n' + mjcf[first_geom:]
    (tmp / "leap.xml").write_text(mjcf)
    return tmp / "leap.urdf", tmp / "leap.xml"


def external_config(tmp: Path, kind: str, model_file: Path) -> Path:
    data = yaml.safe_load((CONFIG_DIR / "leap_right.yaml").read_text())
    data["name"] = f"leap_{kind}"
    data["model"] = {kind: model_file.name}
    path = tmp / f"leap_{kind}.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


@pytest.mark.parametrize("kind", ["urdf", "mjcf"])
def test_external_model_matches_the_builtin(tmp_path, kind):
    urdf, mjcf = leap_files_with_a_mesh(tmp_path)
    ext = HandModel(external_config(tmp_path, kind, urdf if kind == "urdf" else mjcf), dtype=F64)
    ref = HandModel("leap", dtype=F64)
    q = ref.lower + (ref.upper - ref.lower) * torch.rand(50, 16, generator=torch.Generator().manual_seed(1),
                                                         dtype=F64)
    eye, zero = torch.eye(3, dtype=F64).expand(50, 3, 3), torch.zeros(50, 3, dtype=F64)
    a, b = ext.fingertips(ext.forward(eye, zero, q)), ref.fingertips(ref.forward(eye, zero, q))
    assert (a - b).abs().max() < 1e-6
    assert any(s.mesh is not None for s in ext.shapes), "the palm should come in as a mesh"
    pts, _, link = ext.surface_points(ext.forward(eye[:1], zero[:1], q[:1]))
    assert pts.shape == (1, 2048, 3)
    palm_pts = pts[0, link == ext.link_names.index("palm")]
    lo, hi = palm_pts.min(0).values, palm_pts.max(0).values
    assert torch.all(lo > torch.tensor([-0.11, -0.10, -0.04])) and torch.all(hi < torch.tensor([0.01, 0.03, 0.02]))


def test_bad_configs_are_refused(tmp_path):
    data = yaml.safe_load((CONFIG_DIR / "leap_right.yaml").read_text())
    data["model"] = {"urdf": "missing.urdf"}
    (tmp_path / "a.yaml").write_text(yaml.safe_dump(data))
    with pytest.raises(HandConfigError, match="does not exist"):
        load_hand_config(tmp_path / "a.yaml")
    data = yaml.safe_load((CONFIG_DIR / "leap_right.yaml").read_text())
    data["joints"] = data["joints"][:-1]
    (tmp_path / "b.yaml").write_text(yaml.safe_dump(data))
    with pytest.raises(HandConfigError, match=r"pose '\w+' has 16 values for 15 joints"):
        load_hand_config(tmp_path / "b.yaml")
    data["poses"] = {}
    (tmp_path / "c.yaml").write_text(yaml.safe_dump(data))
    with pytest.raises(HandConfigError, match="config joints"):
        HandModel(tmp_path / "c.yaml")
    (tmp_path / "d.yaml").write_text("name: [unclosed")
    with pytest.raises(HandConfigError, match="not valid YAML"):
        load_hand_config(tmp_path / "d.yaml")
