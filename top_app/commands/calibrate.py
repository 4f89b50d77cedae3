"""``top calibrate-parts``: learn each steel part's single area on the work table again (seed
000's calibration: one part dropped onto a table again and again, its region measured), and
write what the robot knows of the parts to ``models/two_stage/parts.yaml``."""

from __future__ import annotations

import argparse

from top_app.commands.common import BadInput


def calibrate_parts(args: argparse.Namespace) -> int:
    if args.trials < 3:
        raise BadInput(f"--trials must be 3 or more, got {args.trials}")
    from top_app.experiments.single_areas import write_parts

    print(f"wrote {write_parts(trials=args.trials)}")
    return 0
