"""Data access: every SQL statement the server runs, one module per resource (table or family of tables).

The convention: API handlers (``server/api``), the job runner, the startup sweeps and take recovery
call these functions and never write SQL themselves; the schema is in ``server/db.py``'s
migrations. A function takes the connection first, returns rows (``sqlite3.Row``), ids or plain
values, and returns None for a row that does not exist (the caller decides whether that is a 404).
Nothing here opens a transaction: the caller wraps the writes that must land together in
``db.transaction``. Files are not touched here either; they are written before the row that names
them and removed after it is gone.

The reads that training shares with the server (capture sessions and their frames) are in
:mod:`common.face_data`, so training never imports the server. (Not named ``data``: .gitignore
ignores every ``data/`` folder, the data folder's default name.)
"""
