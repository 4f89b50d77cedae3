"""Simulation world pieces: objects, their textures and the catalog the tasks pick from."""
