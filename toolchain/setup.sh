#!/usr/bin/env bash
# Installs every Debian package that the build, the tools and the tests need.
# Idempotent: packages already present are skipped, so a second run costs a few seconds.
# Usage: toolchain/setup.sh            (needs root, or sudo on PATH)
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config git file
  libeigen3-dev catch2
  libompl-dev libyaml-cpp-dev nlohmann-json3-dev libcairo2-dev liboctomap-dev libbenchmark-dev
  can-utils user-mode-linux iproute2 kmod
  g++-aarch64-linux-gnu qemu-user
  clang-14 libclang-rt-14-dev lld-14
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#packages[@]} packages present"
  exit 0
fi

sudo_cmd=""
if [ "$(id -u)" -ne 0 ]; then sudo_cmd="sudo"; fi
echo "setup: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$sudo_cmd apt-get update -qq
$sudo_cmd apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
echo "setup: done"
