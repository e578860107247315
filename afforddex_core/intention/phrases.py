"""Noun phrases of a command and the role each plays (object, part, direction, patient, ...).

No part-of-speech tagger ships offline, so phrases are found the way a terse English
command is built: a determiner (or a part preposition such as "by") opens a phrase that
runs to the next stop word or punctuation; what comes before it decides its role.
"""

from __future__ import annotations

from dataclasses import dataclass

from afforddex_core.intention.lexicon import Lexicon, Phrase
from afforddex_core.intention.tokens import PUNCTUATION, lemmas, match_phrase

_MAX_PHRASE = 4
_CLAUSE_ENDS = frozenset({"is", "are", "was", "were"})
# Stop words that end a phrase even right after its determiner ("give that to me");
# others may be nouns there ("the can", "the side").
_STRICT_STOPS = frozenset({"by", "from", "with", "using", "to", "for", "of", "on", "in", "at", "near", "and",
                           "or", "but", "so", "then", "around", "over", "under", "into", "onto", "off", "up",
                           "down"})
# Words that turn a following part name into a place ("the side where its handle is").
_PLACE_CONTEXT = frozenset({"side", "where", "opposite", "away", "facing", "toward", "towards"})


@dataclass
class NounPhrase:
    start: int  # index of the first word after the determiner
    end: int  # exclusive
    words: Phrase
    opener: str  # the determiner or preposition that opened it ("" for a bare noun)
    before: tuple[str, ...]  # up to three tokens before the opener
    role: str = "object"  # object | instrument | part | direction | place | patient | generic

    @property
    def head(self) -> str:
        return self.words[-1] if self.words else ""


def find_phrases(tokens: list[str], lex: Lexicon) -> list[NounPhrase]:
    phrases: list[NounPhrase] = []
    i = 0
    while i < len(tokens):
        tok = tokens[i]
        nxt = tokens[i + 1] if i + 1 < len(tokens) else ","
        opens = tok in lex.determiners or (
            tok in lex.part_prepositions and nxt not in lex.determiners and nxt not in lex.stopwords
            and nxt not in PUNCTUATION and nxt not in lex.part_prepositions)
        if not opens:
            i += 1
            continue
        j = i + 1
        while j < len(tokens) and tokens[j] in lex.determiners:  # "by the its" is not English, "all the"
            j += 1
        k = j
        while k < len(tokens) and k - j < _MAX_PHRASE:
            t = tokens[k]
            first = k == j
            if t in PUNCTUATION or t in lex.determiners or t in _CLAUSE_ENDS:
                break
            if t in lex.stopwords and (not first or t in _STRICT_STOPS or t in lex.pronouns):
                break
            if not first and t in lex.direction_standalone:  # "the cup top-down"
                break
            k += 1
        before = tuple(tokens[max(0, i - 3):i])
        phrases.append(NounPhrase(j, k, tuple(tokens[j:k]), tok, before))
        i = max(k, i + 1)
    return phrases


def assign_roles(phrases: list[NounPhrase], tokens: list[str], lex: Lexicon) -> None:
    for p in phrases:
        prev = p.opener if p.opener not in lex.determiners else (p.before[-1] if p.before else "")
        if p.opener in lex.part_prepositions:
            prev = p.opener
        words = set(p.words)
        if not p.words or p.head in lex.pronouns:
            p.role = "generic"
        elif prev in lex.part_prepositions:
            p.role = "part"
        elif prev == "from" and _is_direction(p.words, lex):
            p.role = "direction"
        elif "side" in words or "end" in words:
            p.role = "place"
        elif prev in lex.instrument_prepositions and _names_part(p.words, lex) and not _names_category(p.words, lex):
            p.role = "part"  # "grab the mug using its handle"
        elif prev in lex.instrument_prepositions:
            p.role = "instrument"
        elif _is_quantity(tokens, p.end, lex):
            p.role = "patient"  # "a cup of tea" names the tea, not a cup
        elif p.head in lex.generic_nouns:
            p.role = "generic"
        elif p.head in lex.location_nouns or prev == "near" or _of_place(tokens, p.end, lex):
            p.role = "place"
        elif _names_part(p.words, lex) and not _names_category(p.words, lex):
            p.role = "part" if not _in_place_context(tokens, p, lex) else "place"
        elif _after_patient_verb(tokens, p, lex):
            p.role = "patient"


def _is_direction(words: Phrase, lex: Lexicon) -> bool:
    return words in lex.direction_from


def _names_part(words: Phrase, lex: Lexicon) -> bool:
    return any(words[i:] in lex.parts for i in range(len(words)))


def _names_category(words: Phrase, lex: Lexicon) -> bool:
    return any(words[i:] in lex.categories for i in range(len(words)))


def _is_quantity(tokens: list[str], end: int, lex: Lexicon) -> bool:
    return end + 1 < len(tokens) and tokens[end] == "of" and tokens[end + 1] not in lex.determiners \
        and tokens[end + 1] not in lex.pronouns


def _of_place(tokens: list[str], end: int, lex: Lexicon) -> bool:
    """"the edge of the table": a part of a place is a place."""
    rest = tokens[end:end + 3]
    return len(rest) >= 2 and rest[0] == "of" and rest[-1] in lex.location_nouns


def in_place_context(tokens: list[str], start: int, end: int) -> bool:
    window = tokens[max(0, start - 4):start]
    return bool(_PLACE_CONTEXT & set(window)) or (end < len(tokens) and tokens[end] == "side")


def _in_place_context(tokens: list[str], p: NounPhrase, lex: Lexicon) -> bool:
    return in_place_context(tokens, p.start, p.end)


def _after_patient_verb(tokens: list[str], p: NounPhrase, lex: Lexicon) -> bool:
    """The phrase is the direct object of a verb that works on it ("cut the paper")."""
    opener_at = p.start - 1
    while opener_at > 0 and tokens[opener_at] in lex.determiners:
        opener_at -= 1
    # allow one indirect object in between: "pour me some tea"
    for verb_end in (opener_at + 1, opener_at):
        if verb_end <= 0 or (verb_end == opener_at and tokens[opener_at] not in ("me", "us")):
            continue
        for verb in lex.patient_verbs:
            start = verb_end - len(verb)
            if start >= 0 and all(w in lemmas(t) for w, t in zip(verb, tokens[start:verb_end], strict=False)):
                return True
    return False


def bare_noun_spans(tokens: list[str], taken: set[int], table: dict[Phrase, str],
                    lex: Lexicon) -> list[tuple[int, int, str]]:
    """Vocabulary words outside any phrase, used as nouns in terse commands ("grab mug")."""
    spans: list[tuple[int, int, str]] = []
    i = 0
    while i < len(tokens):
        if i in taken:
            i += 1
            continue
        for phrase, name in sorted(table.items(), key=lambda kv: -len(kv[0])):
            end = match_phrase(tokens, i, phrase)
            if end is not None and not any(t in taken for t in range(i, end)):
                if _used_as_noun(tokens, i, end, lex):
                    spans.append((i, end, name))
                i = end - 1
                break
        i += 1
    return spans


def _used_as_noun(tokens: list[str], start: int, end: int, lex: Lexicon) -> bool:
    nxt = tokens[end] if end < len(tokens) else ","
    prev = tokens[start - 1] if start > 0 else ""
    if prev in ("to", "i", "we", "you", "us", "please"):
        return False  # "I need to hammer", "let us drill"
    if start == 0 and (nxt in lex.determiners or nxt in lex.pronouns or nxt == "some"):
        return False  # "hammer the nail", "drill a hole"
    return True
