#!/usr/bin/env bash
# The build steps of the container image (the Dockerfile's builder stage runs exactly this), and
# a check CI runs on every build so the image recipe cannot drift from the code:
#   1. configure and build the two binaries (bluedart, bluedart-server) in Release,
#   2. install them into a staging prefix (what the runtime stage copies),
#   3. run the staged binaries (--version, --help) and check that every shared library they
#      load comes from a package listed in docker/runtime-packages.txt.
#
# usage: docker/build-steps.sh [--build-dir DIR] [--stage DIR] [--jobs N]
#   --build-dir DIR  build tree to use (default build-docker/); an existing configured tree
#                    (e.g. CI's build/) is reused as is, so the step is incremental and fast
#   --stage DIR      staging root (default DIR/stage); binaries land in STAGE/usr/local/bin
#   --jobs N         parallel build jobs (default 2)
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="$root/build-docker"
stage=""
jobs=2
while (($#)); do
  case "$1" in
    --build-dir) build_dir="$2"; shift 2 ;;
    --stage) stage="$2"; shift 2 ;;
    --jobs) jobs="$2"; shift 2 ;;
    -h|--help) sed -n '2,15p' "$0"; exit 0 ;;
    *) echo "build-steps: unknown argument '$1' (see --help)" >&2; exit 1 ;;
  esac
done
case "$build_dir" in /*) ;; *) build_dir="$root/$build_dir" ;; esac
stage="${stage:-$build_dir/stage}"
prefix=/usr/local

# The server embeds the page bundle and the API document, built by node from server/page.
if [[ ! -f "$root/server/page/node_modules/.package-lock.json" ]]; then
  npm ci --prefix "$root/server/page" --no-audit --no-fund --loglevel=error >/dev/null
fi
if [[ ! -f "$build_dir/CMakeCache.txt" ]]; then
  cmake -S "$root" -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=Release \
    -DBLUEDART_BUILD_TESTS=OFF -DBLUEDART_BUILD_BENCHMARKS=OFF \
    -DCMAKE_INSTALL_PREFIX="$prefix" >/dev/null
fi
cmake --build "$build_dir" --target bluedart bluedart-server -j "$jobs"
rm -rf "$stage"
DESTDIR="$stage" cmake --install "$build_dir" --prefix "$prefix" >/dev/null

bin="$stage$prefix/bin"
for program in bluedart bluedart-server; do
  if [[ ! -x "$bin/$program" ]]; then
    echo "build-steps: $bin/$program was not installed" >&2
    exit 1
  fi
done
"$bin/bluedart-server" --version
"$bin/bluedart" --version
"$bin/bluedart-server" --help >/dev/null

# Every shared library must come from a listed runtime package.
mapfile -t wanted < <(grep -v '^#' "$root/docker/runtime-packages.txt" | sed '/^$/d')
owner() {  # the Debian package owning a library path (merged-/usr aware)
  local path="$1" resolved
  resolved="$(readlink -f "$path")"
  for candidate in "$path" "$resolved" "${resolved#/usr}" "/usr${path#/usr}"; do
    if package="$(dpkg -S "$candidate" 2>/dev/null | head -1 | cut -d: -f1)" && [[ -n "$package" ]]; then
      echo "$package"
      return 0
    fi
  done
  return 1
}
missing=0
for program in bluedart bluedart-server; do
  while read -r library; do
    package="$(owner "$library")" || { echo "build-steps: no package owns $library" >&2; missing=1; continue; }
    if ! printf '%s\n' "${wanted[@]}" | grep -qx "$package"; then
      echo "build-steps: $program loads $library from package '$package': add it to docker/runtime-packages.txt" >&2
      missing=1
    fi
  done < <(ldd "$bin/$program" | awk '/=> \//{print $3}')
done
if ((missing)); then exit 1; fi
echo "build-steps: staged $bin/{bluedart,bluedart-server}; runtime packages complete"
