"""The MLLM backend against a real OpenAI-compatible HTTP server on 127.0.0.1 (scripted replies)."""

from __future__ import annotations

import base64
import io
import json
import logging

import numpy as np
import pytest
from openai_server import ChatServer, Scripted
from PIL import Image

from afforddex_core.intention.mllm import MllmConfig, MllmParser
from afforddex_core.intention.offline import OfflineParser
from afforddex_core.intention.scenes import render_scene
from afforddex_core.intention.validation import CommandError

KEY = "sk-test-DO-NOT-LOG-4f1c9e"
GOOD = {"reasoning": "mug; drink means use; use a mug by its handle; handle is on the image's left",
        "category": "coffee mug", "intention": "use", "part": "handle", "direction": "left"}


@pytest.fixture(scope="module")
def offline():
    return OfflineParser()


@pytest.fixture
def server():
    s = ChatServer()
    yield s
    s.close()


@pytest.fixture
def parser(server, offline, monkeypatch):
    monkeypatch.setenv("AFFORDDEX_TEST_KEY", KEY)
    return MllmParser(MllmConfig(base_url=server.base_url, model="scripted-vlm", timeout_s=1.0,
                                 api_key_env="AFFORDDEX_TEST_KEY"), fallback=offline)


def test_good_reply_becomes_an_mllm_instruction(server, parser):
    server.replies.append(Scripted(json.dumps(GOOD)))
    ins = parser.parse("I want to drink", image=render_scene("mug@front").rgb)
    assert (ins.source, ins.category, ins.intention, ins.part, ins.direction_view) == ("mllm", "mug", "use", "handle", "left")
    assert ins.direction == "left" and ins.sentence == "use the mug from the left by contacting the handle"
    assert len(server.requests) == 1


def test_request_carries_the_image_with_arrows_and_the_cot_prompt(server, parser):
    server.replies.append(Scripted(json.dumps(GOOD)))
    scene = render_scene("mug@front")
    parser.parse("grab that by the handle", image=scene.rgb)
    req = server.requests[0]
    assert req["path"] == "/v1/chat/completions" and req["body"]["model"] == "scripted-vlm"
    headers = {k.lower(): v for k, v in req["headers"].items()}
    assert headers["authorization"] == f"Bearer {KEY}", "the key from the environment is sent"
    user = req["body"]["messages"][-1]["content"]
    text = next(c["text"] for c in user if c["type"] == "text")
    assert "grab that by the handle" in text
    steps = [text.index(f"Step {k}, {name}") for k, name in enumerate(["category", "intention", "contact part",
                                                                         "direction"], start=1)]
    assert steps == sorted(steps), "chain of thought in the paper's order"
    for colour in ("red", "green", "blue", "yellow"):
        assert f"the {colour} arrow points to" in text
    url = next(c["image_url"]["url"] for c in user if c["type"] == "image_url")
    assert url.startswith("data:image/png;base64,")
    sent = np.asarray(Image.open(io.BytesIO(base64.b64decode(url.split(",", 1)[1]))).convert("RGB"))
    assert sent.shape == scene.rgb.shape
    red = (sent[..., 0] > 200) & (sent[..., 1] < 70) & (sent[..., 2] < 70)
    assert red[:, : sent.shape[1] // 2].sum() > 200, "the red arrow is drawn on the left half"


def test_prose_around_the_json_is_accepted(server, parser):
    server.replies.append(Scripted("Let me think step by step.\n```json\n" + json.dumps(GOOD) + "\n```\nDone."))
    ins = parser.parse("I want to drink")
    assert ins.source == "mllm" and ins.part == "handle"


def test_invalid_json_is_retried_once_then_accepted(server, parser):
    server.replies += [Scripted("{category: mug, intention: use"), Scripted(json.dumps(GOOD))]
    ins = parser.parse("I want to drink")
    assert ins.source == "mllm" and len(server.requests) == 2
    repair = server.requests[1]["body"]["messages"][-1]["content"]
    assert "could not be used" in repair and "no JSON object" in repair


def test_invalid_json_twice_falls_back_with_the_reason(server, parser):
    server.replies += [Scripted("not json at all"), Scripted("still {not json")]
    ins = parser.parse("pick up the mug by its handle")
    assert ins.source == "rule" and "invalid reply after one retry" in ins.note
    assert (ins.category, ins.intention, ins.part) == ("mug", "lift", "handle")
    assert len(server.requests) == 2


def test_wrong_schema_falls_back(server, parser):
    wrong = {"object": "mug", "intention": "drink", "part": "handle", "direction": "sideways"}
    server.replies += [Scripted(json.dumps(wrong)), Scripted(json.dumps(wrong))]
    ins = parser.parse("hand me the knife")
    assert ins.source == "rule" and "does not match the schema" in ins.note
    assert (ins.intention, ins.part) == ("handover", "blade")


def test_timeout_falls_back(server, parser):
    server.replies.append(Scripted(json.dumps(GOOD), delay_s=2.5))
    ins = parser.parse("hand me the knife")
    assert ins.source == "rule" and "timeout after 1 s" in ins.note


@pytest.mark.parametrize("status, reason", [(500, "server error (HTTP 500)"), (401, "authentication failed (HTTP 401)")])
def test_http_errors_fall_back(server, parser, status, reason):
    server.replies.append(Scripted(status=status))
    ins = parser.parse("lift the bowl from above")
    assert ins.source == "rule" and reason in ins.note and ins.direction == "up"


def test_unreachable_server_falls_back(offline, monkeypatch):
    s = ChatServer()
    url = s.base_url
    s.close()
    ins = MllmParser(MllmConfig(base_url=url, timeout_s=1.0), fallback=offline).parse("grab the cup")
    assert ins.source == "rule" and "cannot reach" in ins.note


def test_bad_commands_never_reach_the_server(server, parser):
    for bad in ["", "x" * 10_000, "\x00\x01\x02\xff"]:
        with pytest.raises(CommandError):
            parser.parse(bad)
    assert server.requests == []


def test_the_key_never_appears_in_logs(server, parser, caplog):
    caplog.set_level(logging.DEBUG)
    for name in ("openai", "httpx", "httpcore", "afforddex"):
        logging.getLogger(name).setLevel(logging.DEBUG)
    server.replies += [Scripted(json.dumps(GOOD)), Scripted("junk"), Scripted("junk"), Scripted(status=401)]
    parser.parse("I want to drink")
    parser.parse("I want to drink")
    parser.parse("I want to drink")
    assert caplog.records, "the client libraries logged at DEBUG"
    assert all(KEY not in r.getMessage() for r in caplog.records)
    assert KEY not in caplog.text


def test_eval_sends_rendered_scenes_and_scores_image_only_slots(server, parser):
    from afforddex_core.intention.corpus import load_corpus
    from afforddex_core.intention.report import evaluate_mllm, format_report

    items = [c for c in load_corpus() if c.scene][:4] + [c for c in load_corpus() if not c.scene][:2]
    for item in items:  # an oracle server: the gold labels, in the viewer's words
        g = item.gold
        server.replies.append(Scripted(json.dumps({"category": g["category"], "intention": g["intention"],
                                                   "part": g["part"], "direction": g["direction"]})))
    report = evaluate_mllm(items, parser)
    assert all(s.accuracy == 1.0 for s in report.slots.values() if s.stated)
    assert report.sources == {"mllm": len(items)}
    with_image = [any(c["type"] == "image_url" for c in r["body"]["messages"][-1]["content"]) for r in server.requests]
    assert with_image == [bool(i.scene) for i in items]
    assert "backend mllm" in format_report(report)[0]
