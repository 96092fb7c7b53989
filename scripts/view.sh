#!/usr/bin/env bash
# The interactive viewer in the browser (docs/viewer.md): installs what is missing (Debian packages
# through setup.sh; trame, trame-vuetify, trame-rca and the volrender module into a venv in the
# build folder, the module built by pip through pyproject.toml so it matches the venv's NumPy),
# then serves and prints the URL on a line of its own. Ctrl-C stops it.
#   scripts/view.sh [volume options] [render options] [--port N] [--host ADDR] [--open] [--out-dir DIR]
#   VOLRENDER_VIEW_SETUP_ONLY=1: install and build, do not serve (the test pass's set-up)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${VOLRENDER_BUILD:-$root/build}
venv=$build/viewer-venv
"$root/scripts/setup.sh" >&2
if [[ ! -x "$venv/bin/python" ]]; then
  echo "view: creating $venv" >&2
  /usr/bin/python3 -m venv "$venv" >&2
fi
# The module's build requirements (pyproject.toml's) live in the venv and pip builds without
# isolation, so the CMake build in the venv keeps its paths and a rebuild is incremental (an
# isolated build's fresh pybind11 path recompiles the module's sources every time).
if ! "$venv/bin/python" -c "import scikit_build_core, pybind11" 2>/dev/null; then
  "$venv/bin/pip" install -q --disable-pip-version-check scikit-build-core==0.10.7 pybind11==2.13.6 >&2
fi
# Rebuilt when a source of the module is newer than the last install.
stamp=$venv/.volrender-installed
if [[ ! -f "$stamp" ]] || [[ -n "$(find "$root/python/volrender" "$root/python"/*.cpp "$root/python"/*.h \
      "$root/python/CMakeLists.txt" "$root/host" "$root/kernels" "$root/CMakeLists.txt" "$root/pyproject.toml" \
      -newer "$stamp" -type f -print -quit)" ]]; then
  echo "view: building the volrender module into $venv (pip install .[view])" >&2
  # Every core: scikit-build-core's Makefile build runs one job otherwise.
  export CMAKE_BUILD_PARALLEL_LEVEL=${CMAKE_BUILD_PARALLEL_LEVEL:-$(nproc)}
  # The core's objects from ccache where scripts/build.sh compiled them already (same sources,
  # flags and relative object paths; only the module's two sources, with the venv's pybind11,
  # compile anew). Read by CMake on the venv build folder's first configure.
  if [[ -z "${CMAKE_CXX_COMPILER_LAUNCHER+x}" ]] && command -v ccache >/dev/null; then
    export CMAKE_CXX_COMPILER_LAUNCHER=ccache
  fi
  "$venv/bin/pip" install -q --disable-pip-version-check --no-build-isolation \
    --config-settings=build-dir="$venv/skbuild" "$root[view]" >&2
  touch "$stamp"
fi
[[ -n "${VOLRENDER_VIEW_SETUP_ONLY:-}" ]] && exit 0
export POCL_CACHE_DIR=${POCL_CACHE_DIR:-$build/pocl-cache}
exec "$venv/bin/volrender-view" "$@"
