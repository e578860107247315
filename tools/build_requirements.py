"""Print the [build-system] requires of a pyproject.toml, one quoted argument each."""

import re
import shlex
import sys

try:
    import tomllib
except ImportError:  # Python 3.10: the list is simple enough to read directly
    tomllib = None

with open(sys.argv[1], "rb") as f:
    raw = f.read()
if tomllib is not None:
    requires = tomllib.loads(raw.decode())["build-system"]["requires"]
else:
    block = re.search(r"requires\s*=\s*\[(.*?)\]", raw.decode(), re.S).group(1)
    requires = re.findall(r'"([^"]+)"', block)
print(" ".join(shlex.quote(r) for r in requires))
