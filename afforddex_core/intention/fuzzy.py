"""Typo correction against a vocabulary (optimal-string-alignment edit distance)."""

from __future__ import annotations

from collections.abc import Iterable


def edit_distance(a: str, b: str) -> int:
    """Levenshtein distance where swapping two neighbouring letters costs one edit."""
    prev2: list[int] = []
    prev = list(range(len(b) + 1))
    for i in range(1, len(a) + 1):
        cur = [i] + [0] * len(b)
        for j in range(1, len(b) + 1):
            cost = 0 if a[i - 1] == b[j - 1] else 1
            cur[j] = min(prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + cost)
            if i > 1 and j > 1 and a[i - 1] == b[j - 2] and a[i - 2] == b[j - 1]:
                cur[j] = min(cur[j], prev2[j - 2] + 1)
        prev2, prev = prev, cur
    return prev[len(b)]


def allowed_edits(word: str) -> int:
    return 0 if len(word) < 4 else 1 if len(word) <= 8 else len(word) // 3


def nearest(word: str, vocabulary: Iterable[str]) -> list[str]:
    """All vocabulary words at the smallest edit distance within the allowed edits."""
    budget = allowed_edits(word)
    if budget == 0:
        return []
    best: list[str] = []
    best_d = budget + 1
    for candidate in vocabulary:
        if abs(len(candidate) - len(word)) > budget:
            continue
        d = edit_distance(word, candidate)
        if d < best_d:
            best, best_d = [candidate], d
        elif d == best_d:
            best.append(candidate)
    return best if best_d <= budget else []


def correct(word: str, vocabulary: Iterable[str], canonical: dict[str, str] | None = None) -> str | None:
    """The nearest vocabulary word (its canonical name if a mapping is given); None if none or
    if the nearest words disagree."""
    names = {canonical.get(w, w) if canonical else w for w in nearest(word, vocabulary)}
    return names.pop() if len(names) == 1 else None
