"""Size limits on files users hand us (bags, meshes, cloud files): refused with a clear error before any
parsing, so that a wrong or hostile file cannot exhaust memory or disk."""

from __future__ import annotations

from pathlib import Path

MAX_BAG_BYTES = 32 * 2**30  # a rosbag2 bag (folder or .mcap/.db3): an hour of wrist depth at 15 Hz fits
MAX_MESH_BYTES = 256 * 2**20  # a user object mesh
MAX_MESH_FACES = 2_000_000
MAX_CLOUD_FILE_BYTES = 2 * 2**30  # .npy / .npz / .ply / .pcd scene clouds (10 million points fit well)
MAX_PLAN_BYTES = 200 * 2**20  # viewer plan files: 4096 points and 256 grasps take well under 1 MB
MAX_CHECKPOINT_BYTES = 2 * 2**30  # model checkpoints (the shipped ones are 0.3-2 MB)


class InputTooLarge(ValueError):
    pass


def path_size(path: Path) -> int:
    """Bytes of a file, or of every file under a folder."""
    path = Path(path)
    if path.is_dir():
        return sum(p.stat().st_size for p in path.rglob("*") if p.is_file())
    return path.stat().st_size


def check_size(path: Path, limit: int, what: str, error: type[ValueError] = InputTooLarge) -> int:
    """The size of `path`; raises `error` (the caller's own error type, or InputTooLarge) beyond `limit`."""
    size = path_size(path)
    if size > limit:
        raise error(f"{path} is {size / 2**20:.1f} MB; a {what} may be at most {limit / 2**20:.0f} MB")
    return size
