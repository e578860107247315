"""`afforddex data stats`: what a release holds, in numbers."""

from __future__ import annotations

from collections import Counter, defaultdict
from pathlib import Path

import numpy as np

from afforddex_core.data.builder.store import ReleaseStore
from afforddex_core.geometry.rotations import quat_to_matrix


def _rotation_spread_deg(quats: np.ndarray) -> float:
    """RMS angle (deg) of the rotations from their chordal mean."""
    mats = np.stack([quat_to_matrix(q) for q in quats])
    u, _, vt = np.linalg.svd(mats.mean(0))
    mean = u @ np.diag([1, 1, np.sign(np.linalg.det(u @ vt))]) @ vt
    cos = (np.einsum("nij,ij->n", mats, mean) - 1) / 2
    return float(np.degrees(np.sqrt(np.mean(np.arccos(np.clip(cos, -1, 1)) ** 2))))


def release_stats(root: Path) -> dict:
    store = ReleaseStore(root)
    manifest = store.manifest()
    objects = store.read_objects()
    grasps = [g for o in objects for g in o["grasps"]]
    per_category = Counter(o["object"]["category"] for o in objects)
    grasps_per_category = Counter(g["object"].rsplit("_", 1)[0] for g in grasps)
    groups: dict[tuple, list[dict]] = defaultdict(list)
    for g in grasps:
        groups[(g["object"], g["part"], g["direction"])].append(g)
    diversity = []
    for members in groups.values():
        if len(members) >= 2:
            diversity.append((100 * np.std([m["translation"] for m in members], axis=0).mean(),
                              _rotation_spread_deg(np.array([m["quat_wxyz"] for m in members])),
                              np.degrees(np.std([m["joints"] for m in members], axis=0).mean())))
    pen = np.array([g["penetration_m"] for g in grasps]) if grasps else np.zeros(0)
    held = np.array([g["held_count"] for g in grasps]) if grasps else np.zeros(0)
    part = np.array([g["part_fraction"] for g in grasps]) if grasps else np.zeros(0)
    return {
        "manifest": manifest, "objects": len(objects), "failures": store.failures(), "grasps": len(grasps),
        "objects_per_category": dict(per_category), "grasps_per_category": dict(grasps_per_category),
        "groups": len(groups), "seconds": sum(o.get("seconds", 0.0) for o in objects),
        "penetration_mm": np.percentile(1000 * pen, [50, 90, 100]).tolist() if len(pen) else [],
        "held_at_least_one": float((held >= 1).mean()) if len(held) else 0.0,
        "held_all_six": float((held == 6).mean()) if len(held) else 0.0,
        "held_histogram": np.bincount(held.astype(int), minlength=7).tolist() if len(held) else [],
        "contacts_on_part": float(part.mean()) if len(part) else 0.0,
        "diversity_median": np.median(np.array(diversity), axis=0).tolist() if diversity else [],
    }


def format_stats(s: dict) -> str:
    m = s["manifest"]
    lines = [f"release: hand {m['hand']}, seed {m['seed']}, {len(m['categories'])} categories x "
             f"{m['objects_per_category']} objects planned",
             f"objects made: {s['objects']}, failed: {len(s['failures'])}, grasps: {s['grasps']} in {s['groups']} "
             f"(object, part, direction) groups; synthesis time {s['seconds'] / 60:.1f} worker-minutes"]
    if s["grasps"]:
        p50, p90, pmax = s["penetration_mm"]
        lines += [f"penetration (mm): median {p50:.2f}, p90 {p90:.2f}, max {pmax:.2f}",
                  f"held in >= 1 of 6 gravity directions: {100 * s['held_at_least_one']:.1f} %; all six: "
                  f"{100 * s['held_all_six']:.1f} %; histogram 0..6: {s['held_histogram']}",
                  f"contacts on the group's part (mean share of touching pad points): "
                  f"{100 * s['contacts_on_part']:.1f} %"]
        if s["diversity_median"]:
            t, r, j = s["diversity_median"]
            lines.append(f"diversity per group (median over groups): translation std {t:.2f} cm, rotation spread "
                         f"{r:.1f} deg, joint std {j:.1f} deg")
    lines.append("per category (objects / grasps):")
    for c in sorted(set(s["objects_per_category"]) | set(s["grasps_per_category"])):
        lines.append(f"  {c:<16} {s['objects_per_category'].get(c, 0):>4} / {s['grasps_per_category'].get(c, 0):>6}")
    for f in s["failures"]:
        lines.append(f"  failed {f['object']}: {f['reason']}")
    return "\n".join(lines)
