#!/bin/sh
# Installs the Debian 12 packages bodyfit needs, only those that are missing.
# Works as root or through sudo. Prints what it installs. Nothing else is downloaded.
# --fuzz: also the optional fuzzing toolchain (clang and its libFuzzer runtime), for `make fuzz`.
set -eu

PACKAGES="build-essential cmake pkg-config libeigen3-dev libceres-dev libgoogle-glog-dev \
libopencv-dev nlohmann-json3-dev libtinygltf-dev libcli11-dev libzip-dev zlib1g-dev \
libgtest-dev libgmock-dev libbenchmark-dev libjpeg-dev libpng-dev libtiff-dev libwebp-dev libexif-dev \
python3-dev pybind11-dev python3-pybind11 python3-numpy python3-pytest \
libjs-three chromium"
# libjs-three: three.js r111, compiled into `bodyfit view`'s page when the build is configured.
# chromium: only for the tests (app/view_cli_test opens that page headless; about 550 MB).
if [ "${1:-}" = "--fuzz" ]; then
  PACKAGES="clang-14 libclang-rt-14-dev"
fi

missing=""
for p in $PACKAGES; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing="$missing $p"
  fi
done

if [ -z "$missing" ]; then
  echo "install-deps: all Debian packages present"
  exit 0
fi

echo "install-deps: installing:$missing"
if [ "$(id -u)" -eq 0 ]; then
  SUDO=""
elif command -v sudo >/dev/null 2>&1; then
  SUDO="sudo"
else
  echo "install-deps: need root or sudo to install:$missing" >&2
  exit 1
fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
# shellcheck disable=SC2086
$SUDO apt-get install -y -qq --no-install-recommends $missing
