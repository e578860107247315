"""The offline parser's vocabulary (data/vocabulary.yaml) as lookup tables."""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache
from importlib import resources

import yaml

from afforddex_core.intention.tokens import tokenize

Phrase = tuple[str, ...]
INTENTION_PRIORITY: tuple[str, ...] = ("handover", "use", "lift", "hold")


def _phrase(text: str) -> Phrase:
    """Words of a vocabulary phrase; "*" (any 1-3 words) is kept."""
    return tuple(w for chunk in text.split("*") for w in [*tokenize(chunk), "*"])[:-1]


@dataclass(frozen=True)
class Lexicon:
    intention_cues: list[tuple[str, Phrase]]  # (intention, phrase), longest phrases first
    patient_verbs: list[Phrase]
    instrument_prepositions: frozenset[str]
    part_prepositions: frozenset[str]
    direction_from: dict[Phrase, str]  # words after "from" -> viewer direction
    direction_standalone: dict[str, str]
    direction_phrases: dict[Phrase, str]
    parts: dict[Phrase, str]  # synonym -> canonical part
    category_parts: dict[str, dict[Phrase, str]]
    categories: dict[Phrase, str]  # synonym -> canonical category
    generic_nouns: frozenset[str]
    location_nouns: frozenset[str]
    pronouns: frozenset[str]
    adjectives: frozenset[str]
    determiners: frozenset[str]
    stopwords: frozenset[str]
    prototypes: dict[str, list[str]]
    known_words: frozenset[str] = field(default=frozenset())

    def category_words(self) -> set[str]:
        return {w for p in self.categories for w in p}

    def part_words(self) -> set[str]:
        return {w for p in self.parts for w in p} | {w for m in self.category_parts.values() for p in m for w in p}


def _longest_first(items):
    return sorted(items, key=lambda kv: -len(kv[0]) if isinstance(kv, tuple) else -len(kv))


@lru_cache(maxsize=1)
def lexicon() -> Lexicon:
    raw = yaml.safe_load(resources.files("afforddex_core.intention").joinpath("data/vocabulary.yaml").read_text())
    cues = [(intent, _phrase(p)) for intent, spec in raw["intentions"].items() for p in spec["phrases"]]
    cues.sort(key=lambda c: -len(c[1]))
    direction_from, standalone, phrases = {}, {}, {}
    for name, spec in raw["directions"].items():
        direction_from.update({_phrase(p): name for p in spec.get("from", [])})
        standalone.update({w: name for w in spec.get("standalone", [])})
        phrases.update({_phrase(p): name for p in spec.get("phrases", [])})
    parts = {(_phrase(name)): name for name in raw["parts"]}
    for name, synonyms in raw["parts"].items():
        parts.update({_phrase(s): name for s in synonyms})
    category_parts = {c: {_phrase(k): v for k, v in m.items()} for c, m in raw["category_parts"].items()}
    categories = {}
    for name, synonyms in raw["categories"].items():
        categories[_phrase(name)] = name
        categories.update({_phrase(s): name for s in synonyms})
    sets = {k: frozenset(raw[k]) for k in ("generic_nouns", "location_nouns", "pronouns", "adjectives",
                                              "determiners", "stopwords")}
    lex = Lexicon(
        intention_cues=cues,
        patient_verbs=sorted((_phrase(p) for p in raw["patient_verbs"]), key=len, reverse=True),
        instrument_prepositions=frozenset(raw["instrument_prepositions"]),
        part_prepositions=frozenset(raw["part_prepositions"]),
        direction_from=direction_from, direction_standalone=standalone, direction_phrases=phrases,
        parts=parts, category_parts=category_parts, categories=categories,
        prototypes={k: list(v) for k, v in raw["prototypes"].items()},
        **sets,
    )
    known = set().union(*sets.values(), lex.category_words(), lex.part_words(),
                        {w for _, p in cues for w in p}, {w for p in direction_from for w in p}, standalone,
                        {"i", "we", "want", "need", "like", "would", "could", "can", "please", "robot", "am",
                         "is", "are", "to", "me", "let", "us", "help", "if", "so", "not", "do", "hey", "kindly"})
    object.__setattr__(lex, "known_words", frozenset(known))
    return lex
