"""The suite imports the application first, so its process-wide settings (OpenMP's spin
count, see ``top_app/__init__.py``) are in place before any test module imports torch."""

import top_app  # noqa: F401
