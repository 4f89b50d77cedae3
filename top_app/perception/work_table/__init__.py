"""Seed 000's work table: released parts' regions from a before/after pair, counted by area."""
