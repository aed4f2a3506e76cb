"""Applications built on :mod:`lightbuffer_viz`.

- :mod:`apps.gui` — the desktop analysis GUI (``lbviz gui [SCENE.toml]``), Qt via pyvistaqt / PySide6.
- :mod:`apps.teaching` — the step-by-step teaching demonstrations (``lbviz teach [STEP] -o DIR``).

The engine and the views live in :mod:`lightbuffer_viz`; these packages only
arrange them for people.
"""
