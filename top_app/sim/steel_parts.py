"""The shiny steel parts of the two-stage picking (seeds 000 and 002): a hex nut and an M5 bolt.

Both are ferromagnetic (an electromagnet holds them) and specular (the depth camera mostly
returns nothing or a wrong depth on them: what defeats picking them from a pile's depth). Sizes
are the standards': seed 002's M5 cylinder-head bolt is ISO 4762 M5 x 20; seed 000's wheel nuts
weigh 35 to 40 g, which an ISO 4032 M16 nut (24 mm across flats, 34 g) matches. Their magnet
shares are the face of seed 002's 25 mm magnet their flattest side covers.
"""

from __future__ import annotations

import math

from top_app.sim.object_type import ObjectType, _entry, _extent_mm, _part

MAGNET_FACE_AREA_MM2 = math.pi * 12.5**2
#: a nut's sleep threshold: in a pile of sixty the hulls' contacts kept them jittering over
#: the default 0.05 for good, each physics step 6 ms
NUT_SLEEP = 0.3
#: steel on a hard top bounces: dropped 10 cm in a cluster, nuts with none landed in one
#: heap (seed 000's released nuts lie apart); 0.4 of it times a table's 0.5 (at 0.6 they
#: bounced out of the work area)
STEEL_RESTITUTION = 0.4
NUT_ACROSS_FLATS_MM, NUT_HEIGHT_MM, NUT_BORE_MM = 24.0, 14.8, 16.0
NUT_PARTS = (
    _part(
        "hex",
        (2 * NUT_ACROSS_FLATS_MM / math.sqrt(3), NUT_ACROSS_FLATS_MM, NUT_HEIGHT_MM),
        bore_mm=NUT_BORE_MM,
    ),
)
#: the nut's ring (a hexagon less its bore) over the magnet's face
NUT_RING_MM2 = math.sqrt(3) / 2 * NUT_ACROSS_FLATS_MM**2 - math.pi * (NUT_BORE_MM / 2) ** 2
BOLT_HEAD_D_MM, BOLT_HEAD_H_MM, BOLT_SHANK_D_MM, BOLT_SHANK_L_MM = 8.5, 5.0, 5.0, 20.0
BOLT_PARTS = (
    _part("cylinder", (BOLT_HEAD_D_MM, BOLT_HEAD_D_MM, BOLT_HEAD_H_MM)),  # head at the origin
    _part(
        "cylinder",
        (BOLT_SHANK_D_MM, BOLT_SHANK_D_MM, BOLT_SHANK_L_MM),
        (0.0, 0.0, -(BOLT_HEAD_H_MM + BOLT_SHANK_L_MM) / 2),  # the shank below it (-z)
    ),
)
BOLT_HEAD_SHARE = math.pi * (BOLT_HEAD_D_MM / 2) ** 2 / MAGNET_FACE_AREA_MM2

STEEL_PARTS: tuple[ObjectType, ...] = (
    _entry(
        "nut",
        _extent_mm(NUT_PARTS),
        0.034,
        "hex",
        "nut.urdf",
        "flat",
        "either 24 mm hex face: a ring 4 to 6 mm wide around the 16 mm bore",
        (("front", "nut"),),
        None,
        parts=NUT_PARTS,
        magnet_share=round(NUT_RING_MM2 / MAGNET_FACE_AREA_MM2, 4),
        flat_on_magnet=True,
        sleep_threshold=NUT_SLEEP,
        shiny=True,
        lateral_friction=0.4,
        rolling_friction=0.001,
        restitution=STEEL_RESTITUTION,
        notes="ISO 4032 M16 steel hex nut (seed 000's 35-40 g wheel nuts): 24 mm across "
        "flats, 14.8 mm high, corners on the body x axis, its bore along z; collision is the "
        "solid hexagonal prism",
    ),
    _entry(
        "bolt",
        _extent_mm(BOLT_PARTS),
        0.0044,
        "cylinder",
        "bolt.urdf",
        "flat",
        "the head's flat 8.5 mm top in principle; narrower than the 18 mm cup, no seal",
        (("front", "bolt"),),
        None,
        parts=BOLT_PARTS,
        magnet_share=round(BOLT_HEAD_SHARE, 4),
        hang_top_m=BOLT_HEAD_H_MM / 2000,
        links_by_part=True,
        placed_on_side=True,
        shiny=True,
        lateral_friction=0.4,
        rolling_friction=0.002,
        restitution=STEEL_RESTITUTION,
        notes="ISO 4762 M5 x 20 steel cylinder-head bolt (seed 002): an 8.5 x 5 mm head and a "
        "5 x 20 mm shank along -z; origin at the HEAD's centre (the bounding box's is 10 mm "
        "below it); the shank is a link of its own, so the centre of mass is the solid's, "
        "7.3 mm down the shank; on its side it rests on head and shank end and rolls in a "
        "circle; placed on a table it lies so, its axis along the yaw, the head at +x",
    ),
)
