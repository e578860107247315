"""MllmParser: the paper's MLLM pre-understanding over an OpenAI-compatible chat API, falling
back to the offline parser on timeout, HTTP errors or unusable replies."""

from __future__ import annotations

import logging
import os
from dataclasses import dataclass

import numpy as np

from afforddex_core.intention.directions import view_to_world
from afforddex_core.intention.instruction import UNKNOWN, Instruction
from afforddex_core.intention.lexicon import lexicon
from afforddex_core.intention.mllm.prompt import SYSTEM_PROMPT, repair_prompt, user_prompt
from afforddex_core.intention.mllm.reply import MllmReply, ReplyError, parse_reply
from afforddex_core.intention.mllm.visual_prompt import draw_arrows, png_data_url
from afforddex_core.intention.offline import OfflineParser
from afforddex_core.intention.sentence import compose_sentence
from afforddex_core.intention.tokens import tokenize
from afforddex_core.intention.validation import check_command

log = logging.getLogger("afforddex.intention.mllm")
MLLM_CONFIDENCE = 0.9
_CLIENT_LOGGERS = ("openai", "httpx", "httpcore", "httpx2", "httpcore2")


@dataclass(frozen=True)
class MllmConfig:
    base_url: str = "https://api.openai.com/v1"
    model: str = "gpt-4o"
    timeout_s: float = 20.0
    api_key_env: str = "OPENAI_API_KEY"  # the key is read from this variable only, never logged
    max_tokens: int = 600
    temperature: float = 0.0


class _Redact(logging.Filter):
    """Removes a secret from every record of the client libraries' loggers."""

    def __init__(self, secret: str) -> None:
        super().__init__()
        self.secret = secret

    def filter(self, record: logging.LogRecord) -> bool:
        message = record.getMessage()
        if self.secret and self.secret in message:
            record.msg, record.args = message.replace(self.secret, "***"), ()
        return True


class _Fallback(Exception):
    pass


class MllmParser:
    source = "mllm"

    def __init__(self, config: MllmConfig = MllmConfig(), fallback: OfflineParser | None = None) -> None:
        import openai

        self.config = config
        self.fallback = fallback or OfflineParser()
        key = os.environ.get(config.api_key_env, "")
        # local servers (vLLM, Ollama) take any key; the client needs a non-empty one
        self._client = openai.OpenAI(base_url=config.base_url, api_key=key or "no-key",
                                     timeout=config.timeout_s, max_retries=0)
        self._openai = openai
        if key:
            for name in _CLIENT_LOGGERS + (log.name,):
                logging.getLogger(name).addFilter(_Redact(key))

    def parse(self, command: str, world_from_camera: np.ndarray | None = None,
              image: np.ndarray | None = None) -> Instruction:
        text = check_command(command)  # bad input never reaches the server
        messages = [{"role": "system", "content": SYSTEM_PROMPT}, {"role": "user", "content": self._content(text, image)}]
        try:
            reply = self._ask(messages)
        except _Fallback as why:
            log.warning("MLLM backend fell back to the offline parser: %s", why)
            result = self.fallback.parse(text, world_from_camera)
            result.note = f"mllm fallback: {why}" + (f"; {result.note}" if result.note else "")
            return result
        return self._instruction(reply, world_from_camera)

    # ---- the exchange -------------------------------------------------------------------------
    def _content(self, command: str, image: np.ndarray | None) -> list[dict]:
        content: list[dict] = [{"type": "text", "text": user_prompt(command, image is not None)}]
        if image is not None:
            content.append({"type": "image_url", "image_url": {"url": png_data_url(draw_arrows(image))}})
        return content

    def _ask(self, messages: list[dict]) -> MllmReply:
        text = self._complete(messages)
        try:
            return parse_reply(text)
        except ReplyError as first:
            log.info("MLLM reply unusable (%s); asking once more", first)
            messages = messages + [{"role": "assistant", "content": text or ""},
                                   {"role": "user", "content": repair_prompt(str(first))}]
            try:
                return parse_reply(self._complete(messages))
            except ReplyError as second:
                raise _Fallback(f"invalid reply after one retry: {second}") from second

    def _complete(self, messages: list[dict]) -> str | None:
        oa = self._openai
        try:
            response = self._client.chat.completions.create(
                model=self.config.model, messages=messages, temperature=self.config.temperature,
                max_tokens=self.config.max_tokens)
        except oa.APITimeoutError as err:
            raise _Fallback(f"timeout after {self.config.timeout_s:g} s") from err
        except oa.AuthenticationError as err:
            raise _Fallback(f"authentication failed (HTTP 401); check ${self.config.api_key_env}") from err
        except oa.APIStatusError as err:
            raise _Fallback(f"server error (HTTP {err.status_code})") from err
        except oa.APIConnectionError as err:
            raise _Fallback(f"cannot reach {self.config.base_url}") from err
        except oa.OpenAIError as err:
            raise _Fallback(f"client error: {type(err).__name__}") from err
        choices = getattr(response, "choices", None)
        if not choices or getattr(choices[0], "message", None) is None:
            return None
        content = choices[0].message.content
        return content if isinstance(content, str) else None

    # ---- the result ---------------------------------------------------------------------------
    def _instruction(self, reply: MllmReply, world_from_camera: np.ndarray | None) -> Instruction:
        category = _canonical(reply.category, lexicon().categories)
        part = _canonical(reply.part, lexicon().parts, category_specific=lexicon().category_parts.get(category, {}))
        view = "" if reply.direction == UNKNOWN else reply.direction
        label, vector = view_to_world(view, world_from_camera) if view else ("", np.zeros(3))
        slots = {"category": category, "intention": reply.intention, "part": part, "direction": view}
        conf = {k: (MLLM_CONFIDENCE if v not in (UNKNOWN, "") else 0.0) for k, v in slots.items()}
        return Instruction(
            category=category, intention=reply.intention, part=part, direction=label, direction_view=view,
            direction_world=tuple(float(x) for x in vector),
            sentence=compose_sentence(category, reply.intention, part, label),
            confidence=round(float(np.mean(list(conf.values()))), 3), source="mllm", slot_confidence=conf,
            note=f"reasoning: {reply.reasoning[:300]}" if reply.reasoning else "",
        )


def _canonical(value: str, table: dict, category_specific: dict | None = None) -> str:
    """Dataset names for what the model said ("coffee mug" -> mug); anything else as said."""
    if value in (UNKNOWN, "", "none", "n/a"):
        return UNKNOWN
    words = tuple(tokenize(value))
    for mapping in (category_specific or {}, table):
        for i in range(len(words)):
            if words[i:] in mapping:
                return mapping[words[i:]]
    return " ".join(words) or UNKNOWN
