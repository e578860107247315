"""The category's name masked in the AFM's sentences: in training, in the planner, and nowhere else."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from afforddex_core.affordance.category_mask import mask_category
from afforddex_core.planner import GraspPlanner
from afforddex_core.planner_benchmark import mug_cloud


@pytest.mark.parametrize("sentence, category, masked", [
    ("use the kettle by contacting the handle", "kettle", "use the object by contacting the handle"),
    ("lift the toy robot from the left by contacting the head", "toy robot",
     "lift the object from the left by contacting the head"),
    ("Hold The Mug from above", "mug", "hold the object from above"),
    ("hold the mugs", "mug", "hold the mugs"),  # whole words only
    ("hold the mug", "unknown", "hold the mug"),
    ("hold the object", None, "hold the object"),
    ("use the spoon", "mug", "use the spoon"),  # the sentence does not name the category
])
def test_mask_category(sentence, category, masked):
    assert mask_category(sentence, category).lower() == masked.lower()


class _Recorder:
    """The minilm encoder, remembering every sentence it encodes."""

    def __init__(self) -> None:
        from afforddex_core.text import get_text_encoder

        self.inner, self.seen = get_text_encoder("minilm"), []

    def encode(self, sentences):
        self.seen += list(sentences)
        return self.inner.encode(sentences)


@pytest.mark.parametrize("masked", [False, True])
def test_the_planner_masks_the_category_for_a_masked_afm_only(masked):
    recorder = _Recorder()
    planner = GraspPlanner(text_encoder=recorder)
    planner.afm.cfg = dataclasses.replace(planner.afm.cfg, mask_category=masked)
    result = planner.plan(mug_cloud(2048, 0), command="use the mug by its handle", num_grasps=2)
    assert result.success, result.message
    assert result.instruction.sentence == "use the mug by contacting the handle"  # what the user is shown
    afm_sentence, gfm_sentence = recorder.seen[0], recorder.seen[-1]
    assert afm_sentence == ("use the object by contacting the handle" if masked else result.instruction.sentence)
    assert gfm_sentence == result.instruction.sentence  # the GFM was trained on the full sentences
    assert np.isfinite(result.affordance).all()


def test_the_shipped_afm_was_trained_on_masked_sentences():
    from afforddex_core.model_files import load_model, shipped_dir

    afm = load_model(shipped_dir() / "afm.pt")[0]
    assert afm.cfg.mask_category and afm.cfg.normals
    assert afm.sentence_for("lift the teapot from the left by contacting the handle", "teapot") == \
        "lift the object from the left by contacting the handle"
