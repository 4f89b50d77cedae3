"""Perception: what the robot makes of its cameras.

The detector and localisation, the table plane, the obstacle map and the storage-box marker.
Nothing here imports the simulator: it works on the robot interface's sensor data only.
"""
