"""One rule decides who gets the close look: the pick's and the find's threshold agree."""

from __future__ import annotations

from dataclasses import replace

import pytest
from scripted import context

from actions.close_look import gets_close_look


@pytest.mark.parametrize(
    ("close_look_below_m", "looked_at"),
    [(0.04, {"coin"}), (0.12, {"coin", "card"}), (0.0, set())],
)
def test_what_the_pick_looks_at_closely_is_found_at_the_verified_threshold(
    close_look_below_m, looked_at
):
    ctx = context()
    ctx.tools.settings = replace(ctx.tools.settings, close_look_below_m=close_look_below_m)
    for label in ("coin", "card"):
        close = gets_close_look(label, close_look_below_m)
        assert close == (label in looked_at)
        s = ctx.tools.settings
        expected = s.verified_detection_threshold if close else s.detection_threshold
        assert ctx.threshold_for(label) == expected


def test_an_object_of_unknown_size_is_judged_by_what_was_seen():
    assert gets_close_look("washer", 0.04, seen_size=0.02)
    assert not gets_close_look("washer", 0.04, seen_size=0.06)
    assert not gets_close_look("washer", 0.04)  # nothing seen yet: no promise of a look
