"""The chain-of-thought prompt, in the paper's order: category, intention, part, direction."""

from __future__ import annotations

from afforddex_core.intention.instruction import DIRECTIONS, INTENTIONS
from afforddex_core.intention.mllm.visual_prompt import legend_text

SYSTEM_PROMPT = (
    "You help a robot with a dexterous hand understand how a person wants an object grasped. "
    "Reason step by step, then answer with one JSON object and nothing else."
)

STEPS = (
    "Step 1, category: name the object the person means (one or two lower-case words, e.g. mug, knife, "
    "power drill). If the command does not say it, recognise it in the image.",
    f"Step 2, intention: what the person wants to do with it, one of {', '.join(INTENTIONS)} "
    "(use it for its purpose, hold it, lift it, hand it over to a person).",
    "Step 3, contact part: from the category and the intention, the part the hand should touch "
    "(e.g. the handle of a mug to drink; the blade of a knife when handing it over so the handle is free).",
    "Step 4, direction: the side from which the hand should approach, in the image's terms: left, right, "
    "up, down as the arrows show, front = from the side facing the camera, back = from the far side. "
    "Decide it from the command and, where the command refers to the scene, from the image.",
)

REPLY_FORMAT = (
    '{"reasoning": "<your steps, brief>", "category": "<object>", '
    f'"intention": "<{"|".join(INTENTIONS)}|unknown>", "part": "<part or unknown>", '
    f'"direction": "<{"|".join(DIRECTIONS)}|unknown>"}}'
)


def user_prompt(command: str, has_image: bool) -> str:
    lines = [f'Command: "{command}"']
    if has_image:
        lines.append(f"The image shows the scene from the robot's camera. {legend_text()}.")
    else:
        lines.append("No image is available; answer unknown for whatever the command does not tell.")
    lines += list(STEPS)
    lines.append("Answer unknown for any field you cannot tell; never guess.")
    lines.append(f"Reply with exactly this JSON shape: {REPLY_FORMAT}")
    return "\n".join(lines)


def repair_prompt(error: str) -> str:
    return (f"Your reply could not be used: {error}. Reply again with only the JSON object in the "
            f"shape {REPLY_FORMAT}.")
