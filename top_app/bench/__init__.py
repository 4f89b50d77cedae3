"""``top bench``: speed targets measured side by side in one run."""
