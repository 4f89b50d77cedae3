"""How well a look saw an object: in part (something hid the rest, or the image's border cut
it) or smeared along an oblique view. Either estimate is centimetres off, so the find leaves
it for another viewpoint while one is left, and the pick takes a close look at it."""

from __future__ import annotations

import numpy as np

from top_app.perception.localize import ObjectEstimate, nominal_size

BORDER_PX = 2
PARTLY_SEEN = 0.6  # of a top's known area: an estimate of less is of a part, the rest hidden
#: an estimate whose long side is this many times its class's was seen so obliquely that its
#: depth smeared along the view (wild seed 151 try 20: a card 1.2 m away at 6 degrees to a
#: tilted top, 17 cm long and 36 mm off, where the next viewpoint was half as far)
SMEARED = 1.5
#: a top seen over less than this share of its known area is checked by the pick's close look
#: (wild seed 223 try 1: a box behind a mustard bottle seen 74 %, 23 mm off, sealed off-centre
#: and lost on the lift three times)
SEEN_WHOLE = 0.85


def partly_seen(estimate: ObjectEstimate) -> bool:
    """Whether the estimate is of a part of the object: the top it spans is much smaller
    than its class's (something hides the rest, or the image's border cuts it)."""
    share = estimate.seen_share
    return share is not None and share < PARTLY_SEEN


def seen_in_part(estimate: ObjectEstimate) -> bool:
    """Whether the estimate spans noticeably less than its class's top (``SEEN_WHOLE``)."""
    share = estimate.seen_share
    return share is not None and share < SEEN_WHOLE


def partly_hidden(estimate: ObjectEstimate, mask: np.ndarray) -> bool:
    """Partly seen with the image's border clear of it: something stands in front."""
    return partly_seen(estimate) and not cut_by_border(mask)


def smeared(estimate: ObjectEstimate) -> bool:
    """Whether the estimate is stretched far past its class's size (see ``SMEARED``)."""
    size = nominal_size(estimate.label)
    return size is not None and float(max(estimate.extent)) > SMEARED * size


def cut_by_border(mask: np.ndarray, border: int = BORDER_PX) -> bool:
    """Whether the image's border cuts the mask: part of the object is outside the view."""
    return bool(
        mask[:border].any()
        or mask[-border:].any()
        or mask[:, :border].any()
        or mask[:, -border:].any()
    )
