"""Running a mission file: the simulated world, the robot's workers, the machine, the report."""
