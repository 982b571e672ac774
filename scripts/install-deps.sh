#!/usr/bin/env bash
# Installs everything the project needs on Debian 12: Debian's own packages, then the official
# `bpy` wheels of scripts/blender-versions.txt from PyPI (Debian lacks them), each in its own
# virtual environment under the cache folder, which later runs reuse.
#   IBL_CACHE_DIR   the cache folder (default ~/.cache/prefiltered-ibl)
set -euo pipefail
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
# ffmpeg: the turntable video of `ibl render --turntable`.
# Mesa (libgl1-mesa-dri, libegl-mesa0): EEVEE renders on the CPU through llvmpipe and
# surfaceless EGL, with no window and no GPU (tests/addon/blender_eevee_checks.py).
# clang and libclang-rt-14-dev (only recommended by clang, so named): libFuzzer and the
# sanitizers for scripts/fuzz.sh (CI fuzzes each harness briefly).
PACKAGES=(
  cmake ninja-build g++ pkg-config git ccache
  libopenimageio-dev openimageio-tools libopenexr-dev libimath-dev libtbb-dev
  libgtest-dev libgmock-dev libbenchmark-dev libcli11-dev nlohmann-json3-dev
  python3-numpy python3-openimageio python3-matplotlib
  blender blender-data povray xvfb xauth ffmpeg
  python3-venv python3-requests python3-zstandard cython3
  libgl1-mesa-dri libegl1 libegl-mesa0 libgbm1
  clang libclang-rt-14-dev
)
missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "installing: ${missing[*]}"
  $SUDO apt-get update -q
  $SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
else
  echo "all dependencies are installed"
fi

# --- bpy wheels ------------------------------------------------------------------------------
# One environment a version: $IBL_CACHE_DIR/bpy-VERSION. It sees Debian's site-packages
# (OpenImageIO, requests, zstandard, cython), so from PyPI come only bpy and, where Debian's
# numpy 1.24 is too old for it (4.5+ ask for >=1.26,<2), numpy 1.26. An environment counts as
# made only when `import bpy` reports the version asked for; one that does not is made anew, so a
# broken cache can never pass for a good one. A version that cannot be installed is reported
# here and its reason kept in bpy-VERSION.failed, which its tests print when they fail (they
# never skip); the other versions are still installed.
cache="${IBL_CACHE_DIR:-${XDG_CACHE_HOME:-$HOME/.cache}/prefiltered-ibl}"
mkdir -p "$cache"
check_bpy() {  # VENV VERSION: the environment imports bpy of that version
  "$1/bin/python" -c "import sys, bpy; sys.exit(bpy.app.version_string.split()[0] != '$2')" \
    </dev/null >/dev/null 2>&1
}
failed=()
while read -r version source _depth; do
  case "$version" in ''|'#'*) continue ;; esac
  [ "$source" = pypi ] || continue
  venv="$cache/bpy-$version"
  if [ -f "$venv/.made" ] && check_bpy "$venv" "$version"; then
    echo "bpy $version: $venv"
    continue
  fi
  echo "bpy $version: making $venv"
  rm -rf "$venv" "$venv.failed"
  log="$cache/bpy-$version.log"
  # </dev/null: nothing in here may read the versions file the loop reads
  if ! { /usr/bin/python3 -m venv --system-site-packages "$venv" &&
         "$venv/bin/python" -m pip install -q --disable-pip-version-check \
           "bpy==$version" "numpy>=1.26,<2"; } </dev/null >"$log" 2>&1; then
    { echo "pip could not install bpy $version into $venv:"; tail -n 20 "$log"; } >"$venv.failed"
  elif ! check_bpy "$venv" "$version"; then
    echo "bpy $version is installed in $venv but \`import bpy\` fails or reports another version" >"$venv.failed"
  else
    touch "$venv/.made"
    continue
  fi
  rm -rf "$venv"  # half made: never mistaken for an environment
  cat "$venv.failed" >&2
  failed+=("$version")
done < "$(dirname "$0")/blender-versions.txt"
if [ ${#failed[@]} -gt 0 ]; then
  echo "install-deps: bpy ${failed[*]} could not be installed; their tests will fail with the reason" >&2
fi
