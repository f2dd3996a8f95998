#!/usr/bin/env bash
# Instructions per fmi2DoStep on the standard transient (callgrind, stable on a
# shared machine): one pass of T seconds at step H minus initialization alone,
# divided by the number of steps. Usage: bash fmu-src/engine/benches/callgrind.sh [--fmi3] [--fixed] [H T]...
# (default: 0.01 100 and 0.001 100; --fmi3: through the exported FMI 3.0 functions,
# else the FMI 2 core as fmi2DoStep drives it; --fixed: the fixed-cost solver mode). Needs valgrind and a built bench binary
# (`cargo bench -p wastegate-engine --bench fmu_step --no-run`).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../../.." && pwd)"
BIN=$(ls -t "$ROOT"/target/release/deps/fmu_step-* | grep -v '\.d$' | head -1)
abi=()
while [[ ${1:-} == --fmi3 || ${1:-} == --fixed ]]; do abi+=("$1"); shift; done
count() {
    valgrind --tool=callgrind --callgrind-out-file=/dev/null "$BIN" --single "$1" "$2" "${abi[@]}" 2>&1 \
        | sed -n 's/.*Collected : \([0-9]*\).*/\1/p'
}
args=("$@")
[[ ${#args[@]} -eq 0 ]] && args=(0.01 100 0.001 100)
base=$(count 0.01 0)
for ((k = 0; k < ${#args[@]}; k += 2)); do
    h=${args[k]}; t=${args[k + 1]}
    total=$(count "$h" "$t")
    python3 -c "n = round($t / $h); print(f'h = $h s, {n} DoSteps: {($total - $base) / n:.0f} instructions per DoStep')"
done
