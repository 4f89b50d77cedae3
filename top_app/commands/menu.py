"""``top menu [--mission FILE] [--seed N]``: the thesis's terminal menu on a simulated robot.

Exit codes: 0 when the user quits (q, end of input, Ctrl-C at the prompt), 1 when SIGTERM or
SIGHUP ended it (the running command is stopped first), 2 for bad input (a mission that does
not load). The simulator is closed on every way out, errors included.
"""

from __future__ import annotations

import argparse
from pathlib import Path


def menu(args: argparse.Namespace) -> int:
    from top_app.commands.common import check_seed
    from top_app.commands.demo import DEMO_MISSION
    from top_app.menu.io import MenuIO
    from top_app.menu.loop import menu_loop
    from top_app.menu.session import MenuSession
    from top_app.mission_run.app import build_app
    from top_app.missions.loader import load_mission

    check_seed(args.seed)
    mission = load_mission(Path(args.mission) if args.mission else DEMO_MISSION)
    io = MenuIO()
    seed = mission.spec.seed if args.seed is None else args.seed
    io.say(f"starting the simulated robot: mission {mission.spec.name}, seed {seed} ...")
    app = build_app(mission, seed)
    try:
        return menu_loop(MenuSession.start(app, io))
    finally:
        app.close()
