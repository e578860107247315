"""Find the package's shared files (launch/, params/) in a source tree or an install."""

from __future__ import annotations

import os
import sys
from pathlib import Path

PACKAGE = "afforddex"


def share_dir() -> Path:
    """The folder holding package.xml, launch/ and params/.

    Order: the source tree this module runs from (editable installs), the
    install prefix this module lives under (pip or colcon), sys.prefix, and
    AMENT_PREFIX_PATH.
    """
    here = Path(__file__).resolve()
    candidates = [here.parents[1]]
    lib = next((p for p in here.parents if p.name == "lib"), None)  # <prefix>/lib/pythonX.Y/site-packages
    if lib is not None:
        candidates.append(lib.parent / "share" / PACKAGE)
    candidates.append(Path(sys.prefix) / "share" / PACKAGE)
    for prefix in filter(None, os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep)):
        candidates.append(Path(prefix) / "share" / PACKAGE)
    for c in candidates:
        if (c / "package.xml").is_file() and (c / "launch").is_dir():
            return c
    raise FileNotFoundError(f"cannot find the {PACKAGE} share folder; looked in {[str(c) for c in candidates]}")


def share_path(relative: str) -> Path:
    path = share_dir() / relative
    if not path.exists():
        raise FileNotFoundError(f"{relative} is not in {share_dir()}")
    return path
