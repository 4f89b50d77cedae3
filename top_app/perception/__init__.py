"""Perception: what the robot makes of its cameras (detector, localisation, table, obstacles, markers)."""
