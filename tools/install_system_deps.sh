#!/usr/bin/env bash
# System libraries the bpy wheel links against (X11/GL client libs, Mesa EGL for Workbench/EEVEE headless).
# Idempotent: installs only what dpkg does not already have; does nothing where apt-get is missing.
set -euo pipefail
PKGS="libx11-6 libxrender1 libxi6 libxfixes3 libxext6 libxkbcommon0 libsm6 libice6 libxcb1 libgl1 libglx0
libglvnd0 libbsd0 libuuid1 libegl1 libegl-mesa0 libgl1-mesa-dri libxcb-dri3-0"
command -v apt-get >/dev/null 2>&1 || { echo "no apt-get: install the X11/GL/EGL client libraries bpy needs yourself"; exit 0; }
missing=""
for p in $PKGS; do dpkg -s "$p" >/dev/null 2>&1 || missing="$missing $p"; done
# Debian's own python3 needs python3-venv for `python3 -m venv` (pyenv and python.org builds have it)
"${PYTHON:-python3}" -c "import ensurepip" >/dev/null 2>&1 || missing="$missing python3-venv"
[ -z "$missing" ] && exit 0
SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  command -v sudo >/dev/null 2>&1 || { echo "need root (or sudo) to install:$missing" >&2; exit 1; }
  SUDO="sudo"
fi
echo "installing system libraries for bpy:$missing"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends $missing >/dev/null
