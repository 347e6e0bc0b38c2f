#!/usr/bin/env bash
# Installs the Debian packages blobcast needs, only those that are missing.
# Called by `make render` / `make test`; safe to run again.
set -euo pipefail
packages=(
  build-essential cmake pkg-config
  pocl-opencl-icd ocl-icd-opencl-dev opencl-headers clinfo
  libopenimageio-dev openimageio-tools
  # the writers of the default outputs, linked directly (OpenImageIO only on demand: a fast start)
  libpng-dev libopenexr-dev
  libglfw3-dev libglm-dev libgl-dev xvfb xauth
  # blobcast view: GLFW's native header (GLX interop) needs Xrandr's; Mesa's llvmpipe under Xvfb
  libxrandr-dev libgl1-mesa-dri
  libceres-dev nlohmann-json3-dev libgtest-dev zlib1g-dev
  # make test's fuzz build (build-fuzz): clang and its libFuzzer/ASan/UBSan runtimes;
  # the sanitizer build (build-asan) uses gcc's libasan/libubsan (build-essential)
  clang libclang-rt-14-dev
  # `blobcast bench scale`'s peer: POV-Ray's blob primitive (8 s, non-interactive)
  povray
  # the Python package (python/, docs/python.md): its bindings, and numpy + pytest for its tests
  pybind11-dev python3-dev python3-venv python3-numpy python3-pytest
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && exit 0
echo "install-deps: installing ${missing[*]}"
sudo_cmd=()
[ "$(id -u)" -eq 0 ] || sudo_cmd=(sudo)
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -q
"${sudo_cmd[@]}" apt-get install -y -q --no-install-recommends "${missing[@]}"
