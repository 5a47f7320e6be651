#!/usr/bin/env bash
# Installs the Debian packages bluedart builds and tests with, if any is missing.
# Used by `make demo`, `make test` and CI; safe to run again (it does nothing when all are there).
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config
  libeigen3-dev libgtest-dev libgmock-dev libbenchmark-dev
  nlohmann-json3-dev libcpp-httplib-dev libtinygltf-dev libdraco-dev
  clang libclang-rt-14-dev nodejs npm
  redis-server libhiredis-dev
  chromium
  nginx-light
)

missing=()
for package in "${packages[@]}"; do
  # nodejs builds that bundle npm (NodeSource) conflict with Debian's npm package: a working
  # command is as good as the package.
  if [[ $package == npm || $package == nodejs ]] && command -v "${package/nodejs/node}" >/dev/null; then
    continue
  fi
  if ! dpkg-query -W -f='${Status}' "$package" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$package")
  fi
done

if ((${#missing[@]} == 0)); then
  exit 0
fi

echo "install-deps: installing ${missing[*]}" >&2
sudo=""
if [[ $(id -u) -ne 0 ]]; then
  sudo="sudo"
fi
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -qq
$sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
