"""Tokenising commands: lower case, contractions expanded, punctuation kept as separators."""

from __future__ import annotations

import re

_CONTRACTIONS = {
    "it's": "it is", "i'm": "i am", "i'd": "i would", "i'll": "i will", "i've": "i have",
    "don't": "do not", "doesn't": "does not", "can't": "can not", "won't": "will not",
    "what's": "what is", "that's": "that is", "let's": "let us", "you're": "you are",
    "there's": "there is", "isn't": "is not",
}
_WORD = re.compile(r"[a-z0-9]+(?:['\-][a-z0-9]+)*|[,.;:!?]")
PUNCTUATION = frozenset(",.;:!?")


def tokenize(command: str) -> list[str]:
    text = command.lower().replace("\u2019", "'")
    for short, long in _CONTRACTIONS.items():
        text = re.sub(rf"\b{re.escape(short)}\b", long, text)
    text = re.sub(r"\bpair of\b", " ", text)
    return [",", *[t if t not in PUNCTUATION else "," for t in _WORD.findall(text)], ","][1:-1]


def lemmas(token: str) -> list[str]:
    """The token and plausible base forms (grabbing -> grab, passes -> pass, sliced -> slice)."""
    out = [token]
    if len(token) > 5 and token.endswith("ing"):
        base = token[:-3]
        out += [base, base + "e"] + ([base[:-1]] if len(base) > 2 and base[-1] == base[-2] else [])
    if len(token) > 4 and token.endswith("ed"):
        base = token[:-2]
        out += [base, base + "e"] + ([base[:-1]] if len(base) > 2 and base[-1] == base[-2] else [])
    if len(token) > 3 and token.endswith("es"):
        out.append(token[:-2])
    if len(token) > 3 and token.endswith("s") and not token.endswith("ss"):
        out.append(token[:-1])
    return out


def match_phrase(tokens: list[str], start: int, phrase: tuple[str, ...], use_lemmas: bool = False) -> int | None:
    """End index (exclusive) if `phrase` matches at `start`; "*" stands for 1-3 non-punctuation tokens."""
    words = matched_words(tokens, start, phrase, use_lemmas)
    return None if words is None else words[-1] + 1


def matched_words(tokens: list[str], start: int, phrase: tuple[str, ...], use_lemmas: bool = False) -> list[int] | None:
    """Indices of the tokens that match the phrase's words (not its "*" gaps), or None."""
    out: list[int] = []
    i = start
    for k, word in enumerate(phrase):
        if word == "*":
            nxt = phrase[k + 1] if k + 1 < len(phrase) else None
            if nxt is None:
                return None  # a trailing gap matches nothing in particular
            for j in range(i + 1, min(i + 4, len(tokens))):
                if any(t in PUNCTUATION for t in tokens[i:j]):
                    return None
                if _same(tokens[j], nxt, use_lemmas):
                    i = j
                    break
            else:
                return None
            continue
        if i >= len(tokens) or not _same(tokens[i], word, use_lemmas):
            return None
        out.append(i)
        i += 1
    return out


def _same(token: str, word: str, use_lemmas: bool) -> bool:
    return token == word or (use_lemmas and word in lemmas(token))
