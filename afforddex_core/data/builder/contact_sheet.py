"""A contact sheet: scenes with their affordance heatmap and one grasp of the shown group, for people to
check that hands sit on the named part and come from the named direction."""

from __future__ import annotations

import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import torch  # noqa: E402

from afforddex_core.hand.model import HandModel  # noqa: E402


def contact_sheet(scene_files: list[Path], out: Path, columns: int = 4) -> Path:
    """One panel per scene: points coloured by the first group's affordance (grey shelf), the group's first
    grasp as its hand surface (blue), the view from the front-left above; the title names the group."""
    models: dict[str, HandModel] = {}
    rows = max(1, int(np.ceil(len(scene_files) / columns)))
    fig = plt.figure(figsize=(4 * columns, 4 * rows))
    for k, path in enumerate(scene_files):
        with np.load(path) as z:
            meta = json.loads(str(z["meta"]))
            pts, aff, label = z["points"], z["affordance"][0].astype(float), z["object_label"]
            grasp = int(np.flatnonzero(z["grasp_group"] == 0)[0])
            pose, joints = z["hand_pose"][grasp].astype(float), z["joints"][grasp]
        hand = meta.get("hand", "leap_right")
        model = models.setdefault(hand, HandModel(hand))
        hand_pose = model.forward(torch.tensor(pose[None, :3, :3], dtype=model.dtype),
                                  torch.tensor(pose[None, :3, 3], dtype=model.dtype),
                                  torch.tensor(joints[None], dtype=model.dtype))
        hand_pts = model.surface_points(hand_pose)[0][0].detach().numpy()
        ax = fig.add_subplot(rows, columns, k + 1, projection="3d")
        on = label == 0
        ax.scatter(*pts[~on].T, s=0.5, c="0.7")
        ax.scatter(*pts[on].T, s=1.0, c=aff[on], cmap="inferno", vmin=0, vmax=1)
        ax.scatter(*hand_pts.T, s=1.5, c="navy", alpha=0.6)
        g = meta["groups"][0]
        ax.set_title(f"{meta['object']}: {g['part']} from {g['direction']}", fontsize=9)
        ax.view_init(elev=30, azim=-135)  # from the front (-x) and the right (-y), above
        span = np.ptp(np.concatenate([pts, hand_pts]), axis=0).max() / 2
        centre = (pts.max(0) + pts.min(0)) / 2
        for set_lim, c in zip((ax.set_xlim, ax.set_ylim, ax.set_zlim), centre, strict=True):
            set_lim(c - span, c + span)
        ax.set_axis_off()
    fig.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=90)
    plt.close(fig)
    return out
