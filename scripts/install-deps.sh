#!/usr/bin/env bash
# Installs the Debian packages bluedart builds and tests with, if any is missing.
# Used by `make test` and CI; safe to run again (it does nothing when all are there).
# `--demo` (used by `make demo`) installs only what configuring and building the CLI needs.
set -euo pipefail

# Configure (every module's find_package / pkg_check_modules, node for the page's build rule)
# and the CLI's build.
packages=(
  build-essential cmake ninja-build pkg-config
  libeigen3-dev libgtest-dev libgmock-dev
  nlohmann-json3-dev libcpp-httplib-dev libtinygltf-dev libdraco-dev libhiredis-dev
  libstb-dev
  nodejs
)
if [[ ${1:-} != --demo ]]; then
  # The rest of the build, the tests and CI's checks: benchmarks, fuzzers and sanitizers
  # (clang), the format check, npm packages, the real components the tests start.
  packages+=(
    libbenchmark-dev
    clang libclang-rt-14-dev clang-format npm
    redis-server
    chromium
    nginx-light
  )
fi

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
