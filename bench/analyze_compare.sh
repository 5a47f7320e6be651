#!/usr/bin/env bash
# The whole `bluedart analyze MESH POINTS` command, one build against another, alternating in
# this script so that both see the same load: prints per variant the median wall time, CPU
# time (user + sys) and peak memory of ROUNDS runs, the ratios to the first variant, and how
# far each variant's JSON figures are from the first's (largest relative difference over
# every number but the timings; 0 = the same).
#
# usage: bench/analyze_compare.sh [-r ROUNDS] MESH POINTS 'NAME=BINARY [ANALYZE ARGS...]'...
#   e.g. bench/analyze_compare.sh builtin:torus pts.ply 'before=/tmp/before' \
#          'after-1=build/client/bluedart --threads 1' 'after=build/client/bluedart'
# (MESH may be builtin:NAME; pass --resolution R inside a variant's ARGS for builtins.)
set -euo pipefail

rounds=5
if [[ "${1:-}" == "-r" ]]; then
  rounds="$2"
  shift 2
fi
if [[ $# -lt 3 ]]; then
  sed -n '2,10p' "$0" >&2
  exit 1
fi
mesh="$1"
points="$2"
shift 2
variants=("$@")
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

for ((round = 0; round < rounds; ++round)); do
  for index in "${!variants[@]}"; do
    read -r -a command <<<"${variants[$index]#*=}"
    if ! /usr/bin/time -f "%e %U %S %M" -o "$work/time" "${command[0]}" analyze "$mesh" \
      "$points" "${command[@]:1}" --json "$work/out$index.json" 2>"$work/stderr"; then
      cat "$work/stderr" >&2
      exit 1
    fi
    echo "$(cat "$work/time")" >>"$work/times$index"
  done
done

python3 - "$work" "${variants[@]}" <<'EOF'
import json, statistics, sys
work, variants = sys.argv[1], sys.argv[2:]
def figures(path):
    data = json.load(open(path))
    for key in ("setup_ms", "analysis_ms"):
        data["report"].pop(key, None)
    return data
def numbers(data, out):
    if isinstance(data, dict):
        for key in sorted(data):
            numbers(data[key], out)
    elif isinstance(data, list):
        for value in data:
            numbers(value, out)
    elif isinstance(data, (int, float)) and not isinstance(data, bool):
        out.append(float(data))
    return out
def difference(a, b):
    x, y = numbers(a, []), numbers(b, [])
    if len(x) != len(y):
        return float("inf")
    return max((abs(p - q) / max(abs(p), abs(q), 1e-300) for p, q in zip(x, y) if p != q),
               default=0.0)
rows = []
for index, variant in enumerate(variants):
    times = [list(map(float, line.split())) for line in open(f"{work}/times{index}")]
    wall = statistics.median(t[0] for t in times)
    cpu = statistics.median(t[1] + t[2] for t in times)
    memory = statistics.median(t[3] for t in times) / 1024
    rows.append((variant.split("=", 1)[0], wall, cpu, memory))
first = figures(f"{work}/out0.json")
print(f"{'variant':12} {'wall s':>8} {'cpu s':>8} {'MB':>7} {'wall/first':>10} {'cpu/first':>10} "
      "max rel diff")
for index, (name, wall, cpu, memory) in enumerate(rows):
    drift = difference(first, figures(f"{work}/out{index}.json"))
    print(f"{name:12} {wall:8.2f} {cpu:8.2f} {memory:7.0f} {wall / rows[0][1]:10.2f} "
          f"{cpu / rows[0][2]:10.2f} {drift:.2g}")
EOF
