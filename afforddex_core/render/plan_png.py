"""A PNG of a plan: the cloud coloured by its affordance, and the best grasps as hand surface samples."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import torch  # noqa: E402

from afforddex_core.hand.model import HandModel  # noqa: E402

HAND_COLOURS = ("navy", "teal", "purple", "olive")


def plan_png(out: Path, points: np.ndarray, affordance: np.ndarray, hands: list[tuple[np.ndarray, np.ndarray,
             np.ndarray]], model: HandModel, title: str) -> Path:
    """Two views (front-left and above) of the cloud and up to four grasps (rotation, translation, joints)."""
    hand_pts = []
    with torch.no_grad():
        for r, t, q in hands[: len(HAND_COLOURS)]:
            pose = model.forward(torch.tensor(r[None], dtype=model.dtype), torch.tensor(t[None], dtype=model.dtype),
                                 torch.tensor(q[None], dtype=model.dtype))
            hand_pts.append(model.surface_points(pose)[0][0].numpy())
    fig = plt.figure(figsize=(10, 5))
    everything = np.concatenate([points, *hand_pts]) if hand_pts else points
    span = np.ptp(everything, axis=0).max() / 2
    centre = (everything.max(0) + everything.min(0)) / 2
    for k, (elev, azim) in enumerate(((30, -135), (80, -90))):
        ax = fig.add_subplot(1, 2, k + 1, projection="3d")
        sc = ax.scatter(*points.T, s=1.0, c=affordance, cmap="inferno", vmin=0, vmax=1)
        for pts, colour in zip(hand_pts, HAND_COLOURS, strict=False):
            ax.scatter(*pts.T, s=1.0, c=colour, alpha=0.5)
        ax.view_init(elev=elev, azim=azim)
        for set_lim, c in zip((ax.set_xlim, ax.set_ylim, ax.set_zlim), centre, strict=True):
            set_lim(c - span, c + span)
        ax.set_axis_off()
    fig.colorbar(sc, ax=fig.axes, shrink=0.6, label="affordance")
    fig.suptitle(title, fontsize=10)
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=90)
    plt.close(fig)
    return out
