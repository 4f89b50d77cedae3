"""Motion planning from perception: the planning scene, whole-body IK, OMPL, ruckig (issue 5).

The scene is built only from what the robot perceived (floor, table box, voxels, storage box,
the held object); nothing here reads simulator truth or imports the simulator.
"""
