# Everything sets itself up: Debian libraries for headless VTK and OpenMP, a .venv, the package.
#   make demo   the paper-like scene: soft-shadow render + occlusion fields and heatmap, into out/
#   make test   the test suite (on a virtual X screen: the GUI tests open real windows)
#   make docs   the documentation site (Sphinx + PyData theme + sphinx-gallery, warnings as errors), into docs/_build/html
#   make bench  the benchmarks: occlusion on the shipped scenes, scale (meshes to 1.3M triangles), render, Dask, sun studies (installs the optional Embree peer)
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
# libegl1 + libgl1-mesa-dri: VTK's headless EGL render window; libgomp1: Numba's OpenMP threads;
# xvfb + xauth + the libxcb/xkb/dbus/fontconfig libraries: Qt's X11 platform, for the GUI tests on a virtual screen
SYSDEPS := libegl1 libgl1-mesa-dri libgomp1 xvfb xauth libxcb-icccm4 libxcb-keysyms1 libxcb-image0 \
  libxcb-render-util0 libxcb-shape0 libxcb-xkb1 libxcb-cursor0 libxkbcommon-x11-0 libdbus-1-3 libfontconfig1
# the test suite runs on a virtual X screen, so the GUI's Qt windows open for real
XVFB   := xvfb-run -a -s "-screen 0 1600x1200x24"
SUDO   := $(shell [ "$$(id -u)" = 0 ] || echo sudo)

.PHONY: demo test docs bench setup sysdeps clean

sysdeps:
	@dpkg -s $(SYSDEPS) >/dev/null 2>&1 || { $(SUDO) apt-get update -q && \
	  DEBIAN_FRONTEND=noninteractive $(SUDO) apt-get install -y -q --no-install-recommends $(SYSDEPS); }

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install -q --upgrade pip

$(VENV)/.stamp-dev: pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install -q -e '.[dev]'
	touch $@

$(VENV)/.stamp-docs: pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install -q -e '.[dev,docs]'
	touch $@

$(VENV)/.stamp-peers: pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install -q -e '.[dev,peers]'
	touch $@

setup: sysdeps $(VENV)/.stamp-dev

demo: setup
	$(BIN)/lbviz render data/scenes/paper_like.toml -o out/render.png --compare-exact
	$(BIN)/lbviz field data/scenes/paper_like.toml -o out/field.vtp

test: setup
	$(XVFB) $(BIN)/python -m pytest -q --durations=20

# the gallery's examples run during the build, rendering headless through VTK's EGL window
docs: sysdeps $(VENV)/.stamp-docs
	VTK_DEFAULT_OPENGL_WINDOW=vtkEGLRenderWindow MPLBACKEND=Agg $(BIN)/python -m sphinx -W --keep-going -b html docs docs/_build/html

bench: sysdeps $(VENV)/.stamp-peers
	$(BIN)/lbviz bench occlusion --scene data/scenes/paper_like.toml --scene data/scenes/sphere_on_plane.toml \
	  --scene data/scenes/airplane_on_plane.toml --ref-points 5000 -o out/bench_occlusion.md
	$(BIN)/lbviz bench scale -o out/bench_scale.md
	$(BIN)/lbviz bench render -o out/bench_render.md
	$(BIN)/lbviz bench distributed --points 200000 --repeats 3 -o out/bench_distributed.md
	$(BIN)/lbviz bench sun --repeats 3 -o out/bench_sun.md

clean:
	rm -rf out $(VENV) docs/_build docs/gallery docs/api/generated docs/_generated docs/sg_execution_times.rst
