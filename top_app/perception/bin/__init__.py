"""Seeing into a bin: the pile's height map, its top layer cut into objects by topographical
slices (seed 003), their blobs, pick points scored by free space, and the highest first (seed
001). Everything works from a depth frame and the bin's pose, as the robot knows them."""
