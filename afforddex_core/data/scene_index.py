"""Reading a scene directory's index.json (written by `data rebuild` and `data support-scenes`)."""

from __future__ import annotations

import json
from pathlib import Path


def read_scene_index(root: str | Path) -> list[dict]:
    """The entries of ROOT/index.json, one a scene; FileNotFoundError when there is none, ValueError naming the file
    when it does not read as a list of scene entries (a hand edit, a copy cut short)."""
    path = Path(root, "index.json")
    if not path.is_file():
        raise FileNotFoundError(f"{root} has no index.json: rebuild the dataset first (`afforddex data rebuild`)")
    try:
        index = json.loads(path.read_text())
    except (json.JSONDecodeError, UnicodeDecodeError) as e:
        raise ValueError(f"{path} is not valid JSON ({e}); `afforddex data rebuild` writes it again") from e
    if not isinstance(index, list) or not all(isinstance(s, dict) and "scene" in s and "object" in s for s in index):
        raise ValueError(f"{path} is not a scene index (a list of entries with 'scene' and 'object'); "
                         "`afforddex data rebuild` writes it again")
    return index
