"""Mimic's local server: serves the built web app and the JSON API under /api."""

# Kept in step with package.json's "version" by hand: the server is not an installed package, so
# there is no distribution metadata to read it from.
__version__ = "0.1.0"
