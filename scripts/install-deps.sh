#!/usr/bin/env bash
# Installs the Debian packages maherp needs that are missing; safe to run again and again.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config
  libeigen3-dev tao-pegtl-dev libfmt-dev nlohmann-json3-dev
  libgtest-dev libgmock-dev libbenchmark-dev libopencv-dev libpng-dev
  libtbb-dev zlib1g-dev  # what the static OpenCV archives linked into the tool refer to
  python3 neovim  # the language server's protocol test, and Neovim as a real LSP client in a test
  python3-pil  # scripts/make-doc-images.sh draws the editor figure from a real server session
  # the Python module (python/): headers, pybind11, NumPy, its tests and its offline pip build
  python3-dev pybind11-dev python3-numpy python3-pytest python3-setuptools python3-pip python3-wheel
  clang-format-14  # scripts/check-format.sh (.ci/run): the format of the lines changed
)
# The VS Code extension's grammar test runs on Node (its packages come from the npm registry);
# a Node already installed (any source) is used as it is.
if ! command -v npm >/dev/null; then packages+=(nodejs npm); fi
# Optional extras: clang and its sanitizer runtime build the fuzz targets.
if [[ "${MAHERP_WITH_FUZZ:-0}" == 1 ]]; then packages+=(clang-14 libclang-rt-14-dev); fi
# Training (maherp train): libtorch, and OpenBLAS, which Debian's libtorch then uses instead of the
# reference BLAS (about three times faster). About 0.9 GB installed; ./test.sh asks for it.
if [[ "${MAHERP_WITH_TRAINING:-0}" == 1 ]]; then packages+=(libtorch-dev libopenblas0-pthread); fi

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed'; then
    missing+=("$p")
  fi
done
((${#missing[@]} == 0)) && exit 0

echo "install-deps: installing ${missing[*]}" >&2
sudo=()
if [[ $(id -u) -ne 0 ]]; then
  command -v sudo >/dev/null || { echo "install-deps: need root (or sudo) to install ${missing[*]}" >&2; exit 1; }
  sudo=(sudo)
fi
export DEBIAN_FRONTEND=noninteractive
"${sudo[@]}" apt-get update -qq
"${sudo[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
