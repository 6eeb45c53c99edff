"""Scenes: one target mesh plus obstacle meshes, in metres, Z up (see ``scene.py``, ``build.py``, ``obstacles.py``)."""
