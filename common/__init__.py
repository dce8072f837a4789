"""What the server, training and recognition tools all need, so none of them imports another's package.

Data formats and the files the server's data folder holds (face-data chunks, canonical-model sidecars,
the database's file name), MediaPipe's canonical mesh and blendshape names. Imports nothing from
``server``, ``training`` or ``recognition``.
"""
