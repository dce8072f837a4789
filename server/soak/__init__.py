"""Soak and fault test of the server: ``python -m server.soak`` (``npm run soak``), see docs/soak.md.

A supervisor starts ``python -m server`` on a free loopback port with a fresh data folder, runs
concurrent studio sessions against it (:mod:`server.soak.studio`) while it SIGKILLs and restarts the
server at seeded random moments, then stops it cleanly, starts it again and checks that everything
the server acknowledged is still there (:mod:`server.soak.verify`) and that the database passes
``PRAGMA integrity_check``. Standard library plus the server's own packages: it runs in the venv
``npm run app`` makes.
"""
