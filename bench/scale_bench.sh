#!/usr/bin/env bash
# Scan-sized jobs (issue 19), in one run: ARMADILLO midpoint-subdivided to 1.38M and 5.53M
# faces (bluedart_bench's name@F, binary PLY in the temp folder), N = 10k and 100k, through
# bluedart_bench (whole read + sample + write in a child process: per-stage ms, sample() in
# full Dijkstra passes over its M_sub, peak RSS right after sample(), bytes per M_sub vertex)
# at --threads 1 and 2, beside Open3D's Poisson-disk on the same PLY and count, and, when
# BEFORE names another build's bluedart_bench (e.g. main's), that build on the same jobs, so
# that before/after are measured on the same machine in the same run. Ends with the ratios.
#
# usage: bench/scale_bench.sh [--quick] [BUILD_DIR]     (BUILD_DIR default: build)
#   BEFORE=/path/to/old/bluedart_bench   the baseline build (optional; it runs with its own
#                                       default threads, as it has no --threads)
#   OPEN3D_PYTHON=/usr/bin/python3      a Python with open3d (Debian: python3-open3d)
#   JOBS="model@F:N1,N2 ..."              other jobs than the default ones
#   --quick: 1.38M faces at 10k and 100k only
# The CLI rows give CPU seconds (user + sys) beside wall time: on a loaded machine the CPU
# ratios are the steadier ones (the thread speedup can only be read from wall time).
# Machines here are shared: read the ratios; absolute figures are context.
set -u
quick=0
if [ "${1:-}" = "--quick" ]; then
  quick=1
  shift
fi
build=${1:-build}
here=$(cd "$(dirname "$0")" && pwd)
after="$build/bench/bluedart_bench"
python=${OPEN3D_PYTHON:-/usr/bin/python3}
[ -x "$after" ] || { echo "no $after: build the bluedart_bench target first" >&2; exit 1; }

if [ -n "${JOBS:-}" ]; then  # e.g. JOBS="armadillo.obj@5500000:100000 armadillo.obj@1380000:10000"
  jobs=()
  for job in $JOBS; do jobs+=("${job%%:*} ${job#*:}"); done
elif [ $quick = 1 ]; then
  jobs=("armadillo.obj@1380000 10000,100000")
else
  jobs=("armadillo.obj@1380000 10000,100000" "armadillo.obj@5500000 100000")
fi
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT

# 1. This build's per-stage table (bluedart_bench): threads 1 and 2.
for job in "${jobs[@]}"; do
  set -- $job
  "$after" --label after --models "$1" --counts "$2" --threads 1,2
done

# 2. Whole commands on the same PLY files, one after the other: this build's CLI at 1 and 2
# threads, the BEFORE build's CLI (its defaults), Open3D. Wall time and peak RSS of each
# process (/usr/bin/time), sample() time from the CLI's --json report.
cli="$build/client/bluedart"
run_cli() {  # label binary mesh count [options...] -> one table row
  local label=$1 binary=$2 mesh=$3 count=$4
  shift 4
  /usr/bin/time -f "%e %M %U %S" -o "$out/time" "$binary" sample "$mesh" -n "$count" \
    -o "$out/points.ply" --json "$@" > "$out/report.json" 2> /dev/null || {
    echo "| $label | $(basename "$mesh") | $count | failed | | | | |"
    return
  }
  read -r wall rss user sys < "$out/time"
  local sample_ms output
  sample_ms=$("$python" -c 'import json,sys; print(round(json.load(open(sys.argv[1]))["timings_ms"]["total"]))' "$out/report.json")
  output=$("$python" -c 'import json,sys; print(json.load(open(sys.argv[1]))["output_count"])' "$out/report.json")
  echo "| $label | $(basename "$mesh") | $count | $output | $sample_ms | $wall | $((rss / 1024)) | $(echo "$user + $sys" | bc) |"
}
echo
echo "| run | mesh | N | output | sample ms | whole s | peak RSS MB | CPU s |"
echo "|---|---|---|---|---|---|---|---|"
for job in "${jobs[@]}"; do
  set -- $job
  ply="${TMPDIR:-/tmp}/bluedart_bench_armadillo_${1#*@}.ply"
  for count in ${2//,/ }; do
    run_cli "after, 1 thread" "$cli" "$ply" "$count" --threads 1 | tee -a "$out/rows"
    run_cli "after, 2 threads" "$cli" "$ply" "$count" --threads 2 | tee -a "$out/rows"
    if [ -n "${BEFORE:-}" ] && [ -x "$BEFORE" ]; then
      run_cli "before" "$BEFORE" "$ply" "$count" | tee -a "$out/rows"
    fi
    if "$python" -c "import open3d" 2> /dev/null; then
      ms=$(/usr/bin/time -f "%e %M %U %S" -o "$out/time" "$python" "$here/open3d_poisson.py" "$ply" \
        "$count" "$out/o3d.xyz" 2> /dev/null)
      read -r wall rss user sys < "$out/time"
      echo "| open3d | $(basename "$ply") | $count | $count | $ms | $wall | $((rss / 1024)) | $(echo "$user + $sys" | bc) |" |
        tee -a "$out/rows"
    fi
  done
done

# 3. Ratios per job (sample ms; RSS of the whole process).
echo
echo "| mesh | N | 1 thread / 2 threads (sample) | after / before (sample) | after / before (CPU) | after / before (RSS) | Open3D / after (sample) | Open3D / after, 1 thread (CPU) |"
echo "|---|---|---|---|---|---|---|---|"
awk -F'|' '
  { run = $2; gsub(/^ +| +$/, "", run); key = $3 "|" $4; gsub(/ /, "", key)
    ms[run, key] = $6 + 0; rss[run, key] = $8 + 0; cpu[run, key] = $9 + 0; keys[key] = 1 }
  function ratio(a, b) { return (a > 0 && b > 0) ? sprintf("%.2f", a / b) : "-" }
  END {
    for (key in keys) {
      split(key, part, "|")
      two = "after, 2 threads"; one = "after, 1 thread"
      print "| " part[1] " | " part[2] " | " ratio(ms[one, key], ms[two, key]) \
        " | " ratio(ms[two, key], ms["before", key]) " | " ratio(cpu[two, key], cpu["before", key]) \
        " | " ratio(rss[two, key], rss["before", key]) " | " ratio(ms["open3d", key], ms[two, key]) \
        " | " ratio(cpu["open3d", key], cpu[one, key]) " |"
    }
  }' "$out/rows" | sort
