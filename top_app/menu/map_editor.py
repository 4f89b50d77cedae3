"""MAP_SETTINGS: the map sub-menu (load, create, add the robot's pose, order, save).

The editor is given a way to read the robot's base pose and a callback for every change rather
than the whole robot, so it can be driven without a simulator; the menu's callback rebuilds the
robot's map (``app.ctx.map``) so the next command drives to what was just edited.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

from top_app.menu.io import MenuIO
from top_app.menu.map_draft import MapDraft, MapEditError
from top_app.menu.parsing import BadValue, parse_point
from top_app.missions.loader import MissionError, load_map
from top_app.robot.types import Pose2D

MAP_MENU = """MAP_SETTINGS
  l  load a map file            e  create an empty map
  a  add the robot's current base pose as a waypoint
  w  list the waypoints         o  set the viewpoint order
  d  set the drop point         h  set the handover point
  t  set the start waypoint     s  save to a YAML file (maps/ format)
  b  back to the main menu (also an empty line)"""


class MapEditor:
    def __init__(
        self,
        io: MenuIO,
        draft: MapDraft,
        base_pose: Callable[[], Pose2D],
        on_change: Callable[[MapDraft], None],
    ) -> None:
        self.io, self.draft = io, draft
        self.base_pose, self.on_change = base_pose, on_change

    def loop(self) -> MapDraft:
        """Run the sub-menu until ``b``, an empty line or end of input; the final draft."""
        actions: dict[str, Callable[[], None]] = {
            "l": self.load,
            "e": self.create_empty,
            "a": self.add_current_pose,
            "w": self.list_waypoints,
            "o": self.set_order,
            "d": lambda: self._set_point("drop"),
            "h": lambda: self._set_point("handover"),
            "t": self.set_start,
            "s": self.save,
        }
        self.io.say(MAP_MENU)
        while True:
            key = self.io.read("map> ")
            if key is None or key in ("", "b"):
                return self.draft
            action = actions.get(key.lower())
            if action is None:
                self.io.say(f"unknown map command {key!r}")
                self.io.say(MAP_MENU)
                continue
            try:
                action()
            except BadValue as exc:
                self.io.say(f"  not done: {exc}")
            except Exception as exc:  # a bug in one command must not drop out of the sub-menu
                self.io.say(f"  not done: error: {type(exc).__name__}: {exc}")

    # -- the commands ------------------------------------------------------------------------
    def _changed(self, message: str) -> None:
        self.on_change(self.draft)
        self.io.say(f"  {message}")
        self.io.say(f"  map: {self.draft.summary()}")

    def load(self) -> None:
        name = self.io.read("  map file to load: ")
        if not name:
            self.io.say("  not loaded: no file given")
            return
        try:
            spec = load_map(Path(name))
        except MissionError as exc:
            self.io.say(f"  not loaded: {exc}")
            return
        self.draft = MapDraft.from_spec(spec, source=name)
        self._changed(f"loaded {name}")

    def create_empty(self) -> None:
        self.draft = MapDraft()
        self._changed("a new empty map (add waypoints, then set the viewpoint order)")

    def add_current_pose(self) -> None:
        pose = self.base_pose()
        name = self.io.read(
            f"  name for the pose x={pose.x:.3f} y={pose.y:.3f} yaw={pose.yaw:.3f} rad: "
        )
        if not name:
            self.io.say("  not added: no name given")
            return
        gaze_text = self.io.read("  gaze point x y z in the base frame (Enter: none): ")
        gaze = parse_point(gaze_text, "gaze point") if gaze_text else None
        replaced = name in self.draft.waypoints
        self.draft.add_waypoint(name, pose, gaze)
        self._changed(f"{'replaced' if replaced else 'added'} waypoint {name}")

    def list_waypoints(self) -> None:
        lines = self.draft.describe_waypoints()
        self.io.say("\n".join(f"  {line}" for line in lines) if lines else "  no waypoints yet")
        self.io.say(f"  map: {self.draft.summary()}")

    def set_order(self) -> None:
        known = ", ".join(self.draft.waypoints) or "none yet"
        text = self.io.read(f"  viewpoints in order, separated by spaces ({known}): ")
        names = (text or "").replace(",", " ").split()
        self.draft.set_viewpoints(names)
        self._changed(f"viewpoint order: {', '.join(names)}")

    def _set_point(self, which: str) -> None:
        text = self.io.read(f"  {which} point waypoint (Enter or '-': none): ")
        name = None if text in (None, "", "-") else text
        if which == "drop":
            self.draft.set_drop_point(name)
        else:
            self.draft.set_handover_point(name)
        self._changed(f"{which} point: {name or 'none'}")

    def set_start(self) -> None:
        name = self.io.read("  start waypoint: ") or ""
        self.draft.set_start(name)
        self._changed(f"start: {name}")

    def save(self) -> None:
        name = self.io.read("  save to (e.g. maps/my_map.yaml): ")
        if not name:
            self.io.say("  not saved: no file given")
            return
        path = Path(name)
        if path.is_dir():
            raise MapEditError(f"{name} is a folder; give a file name")
        self.draft.to_spec()  # refuse before asking about overwriting
        if path.exists():
            answer = self.io.read(f"  {name} exists; overwrite it? [y/N] ")
            if (answer or "").lower() not in ("y", "yes"):
                self.io.say("  not saved")
                return
        self.draft.save(path)
        try:
            again = load_map(path)
        except MissionError as exc:  # would be a bug in the writer: say so plainly
            raise MapEditError(f"saved, but it does not load again: {exc}") from None
        self.io.say(f"  saved {path} ({len(again.waypoints)} waypoints; it loads as a map)")
