"""Run an installed console script by name: `python -m afforddex_core.launch.entry NAME ARGS...`.

The launcher starts every node this way, with the launcher's own interpreter,
so nodes run in the same environment whatever PATH says.
"""

from __future__ import annotations

import sys
from importlib.metadata import entry_points


def find_console_script(name: str):
    matches = [ep for ep in entry_points(group="console_scripts") if ep.name == name]
    if not matches:
        raise LookupError(f"no installed console script named '{name}'")
    return matches[0]


def main() -> None:
    if len(sys.argv) < 2:
        sys.exit("usage: python -m afforddex_core.launch.entry CONSOLE_SCRIPT [ARGS...]")
    name = sys.argv[1]
    try:
        func = find_console_script(name).load()
    except LookupError as exc:
        sys.exit(str(exc))
    sys.argv = [name, *sys.argv[2:]]
    result = func()
    sys.exit(result if isinstance(result, int) else 0)


if __name__ == "__main__":
    main()
