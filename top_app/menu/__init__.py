"""The terminal menu of the thesis (``top menu``): single states and the TOP machine, by hand.

``session`` keeps the menu's state (robot app, shared task run, map, settings), ``commands``
has one function per menu letter, ``runs`` and ``jobs`` execute states and workers through the
engine in a thread Ctrl-C can preempt, ``settings`` and ``map_editor`` are the two sub-menus,
``io`` is the line input and output that tests drive, ``loop`` ties them together.
"""
