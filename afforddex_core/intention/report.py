"""Running the intention backends over a corpus and printing the per-slot table."""

from __future__ import annotations

from collections.abc import Callable

from afforddex_core.intention.corpus import SLOTS, LabelledCommand
from afforddex_core.intention.evaluate import Report, evaluate
from afforddex_core.intention.scenes import render_scene


def evaluate_offline(corpus: list[LabelledCommand], parser=None) -> Report:
    from afforddex_core.intention.offline import OfflineParser

    parser = parser or OfflineParser()
    parser.parse("I am thirsty")  # load the text encoder before timing
    return evaluate("rule", lambda item: parser.parse(item.command), corpus, sees_image=False)


def evaluate_mllm(corpus: list[LabelledCommand], parser, progress: Callable[[int, int], None] | None = None) -> Report:
    """The MLLM sees the rendered scene (and its camera pose) where a command has one."""
    images = {spec: render_scene(spec) for spec in {c.scene for c in corpus if c.scene}}
    done = [0]

    def parse(item: LabelledCommand):
        done[0] += 1
        if progress:
            progress(done[0], len(corpus))
        scene = images.get(item.scene)
        # directions are scored in the viewer's words, so the pose only feeds the world label
        return parser.parse(item.command, scene.world_from_camera if scene else None, scene.rgb if scene else None)

    return evaluate("mllm", parse, corpus, sees_image=True)


def format_report(report: Report) -> list[str]:
    lines = [f"backend {report.backend}: {len(report.times_ms)} commands, median parse {report.median_ms:.1f} ms"
             + (f", answered by {report.sources}" if report.sources else "")]
    lines.append(f"  {'slot':<10} {'accuracy':>9} {'correct/stated':>15} {'invented/unstated':>18}")
    for slot in SLOTS:
        s = report.slots[slot]
        lines.append(f"  {slot:<10} {100 * s.accuracy:>8.1f}% {s.correct:>7}/{s.stated:<7} {s.invented:>9}/{s.unstated:<8}")
    return lines
