"""Tests of TOP's state-machine engine (top_app.engine), written tick by tick."""
