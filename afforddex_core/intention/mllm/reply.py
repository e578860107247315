"""Parsing and validating the MLLM's reply."""

from __future__ import annotations

import json
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator

Intention = Literal["use", "hold", "lift", "handover", "unknown"]
Direction = Literal["front", "back", "left", "right", "up", "down", "unknown"]
NAME_PATTERN = r"^[a-z][a-z' -]*$"


class ReplyError(ValueError):
    pass


class MllmReply(BaseModel):
    model_config = ConfigDict(extra="ignore")

    # an object or part name: words of letters, with spaces, hyphens or apostrophes between them
    category: str = Field(min_length=1, max_length=64, pattern=NAME_PATTERN)
    intention: Intention
    part: str = Field(min_length=1, max_length=64, pattern=NAME_PATTERN)
    direction: Direction
    reasoning: str = ""

    @field_validator("intention", "direction", mode="before")
    @classmethod
    def _lower(cls, value: object) -> object:
        if isinstance(value, str):
            value = value.strip().lower().replace(" ", "").replace("_", "")
            return {"handover": "handover", "none": "unknown", "": "unknown"}.get(value, value)
        return value

    @field_validator("category", "part", mode="before")
    @classmethod
    def _clean(cls, value: object) -> object:
        return value.strip().lower() if isinstance(value, str) else value


def extract_json(text: str) -> dict:
    """The first complete JSON object in the text (prose and code fences around it are ignored)."""
    decoder = json.JSONDecoder()
    for start in (i for i, c in enumerate(text) if c == "{"):
        try:
            value, _ = decoder.raw_decode(text, start)
        except json.JSONDecodeError:
            continue
        if isinstance(value, dict):
            return value
    raise ReplyError("the reply contains no JSON object")


def parse_reply(text: str | None) -> MllmReply:
    if not text:
        raise ReplyError("the reply is empty")
    data = extract_json(text)
    try:
        return MllmReply.model_validate(data)
    except ValidationError as err:
        problems = "; ".join(f"{'.'.join(str(p) for p in e['loc'])}: {e['msg']}" for e in err.errors())
        raise ReplyError(f"the JSON does not match the schema ({problems})") from err
