"""Checks that a command can be parsed at all, with a reason a user can act on."""

from __future__ import annotations

import unicodedata

MAX_COMMAND_CHARS = 500
# characters of shells, code and markup, not of a spoken command: such text is refused, never interpreted
CODE_CHARACTERS = frozenset("`${}<>|;\\")


class CommandError(ValueError):
    """A command that cannot be parsed; `kind` is one of empty, too_long, binary, not_english,
    not_understood, code."""

    def __init__(self, kind: str, message: str) -> None:
        super().__init__(message)
        self.kind = kind


def check_command(command: object) -> str:
    """The command, stripped, or a CommandError saying why it cannot be parsed."""
    if not isinstance(command, str):
        raise CommandError("binary", f"the command must be text, got {type(command).__name__}")
    text = command.strip()
    if not text:
        raise CommandError("empty", "the command is empty")
    if len(text) > MAX_COMMAND_CHARS:
        raise CommandError("too_long", f"the command has {len(text)} characters; at most {MAX_COMMAND_CHARS} are accepted")
    bad = sum(1 for c in text if c == "\ufffd" or (unicodedata.category(c)[0] == "C" and c not in "\t\n\r"))
    if bad:
        raise CommandError("binary", f"the command contains {bad} control or undecodable characters (binary data?)")
    code = sorted({c for c in text if c in CODE_CHARACTERS} | ({"&&"} if "&&" in text else set()))
    if code:
        raise CommandError("code", f"the command contains {' '.join(code)}: characters of code or shell syntax, "
                                   "not of a spoken command")
    letters = [c for c in text if c.isalpha()]
    if not letters:
        raise CommandError("not_understood", "the command contains no words")
    latin = sum(1 for c in letters if "LATIN" in unicodedata.name(c, ""))
    if latin / len(letters) < 0.5:
        raise CommandError("not_english", "the command is not in the Latin alphabet; only English commands are understood")
    return text
