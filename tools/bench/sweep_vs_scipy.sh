#!/usr/bin/env bash
# Side by side in one run: a siloflow sweep of the default scene's orifice diameter against the
# SciPy peer (tools/bench/scipy_peer.py), per scene, in CPU time; and the peer's error in the
# discharge time against siloflow's. Not part of the test suite (it takes about a minute).
#
# Run: tools/bench/sweep_vs_scipy.sh [ROWS] [PEER_SCENES]   (defaults 1000000 and 200)
set -euo pipefail
cd "$(dirname "$0")/../.."
rows=${1:-1000000}
scenes=${2:-200}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

venv=target/bench-venv
if [ ! -x "$venv/bin/python" ]; then
    python3 -m venv "$venv"
    "$venv/bin/pip" install --quiet numpy scipy
fi
cargo build --release --quiet -p siloflow-cli
siloflow=target/release/siloflow

echo "machine: $(nproc) cores, $(uname -m), $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs)"
for format in csv jsonl parquet; do
    /usr/bin/time -f "%U %S %e %M" -o "$work/time" \
        "$siloflow" sweep --vary "orifice.diameter=0.004:0.012:$rows" --out "$work/s.$format" 2>/dev/null
    read -r user sys wall peak < "$work/time"
    cpu_us=$(python3 -c "print(f'{($user + $sys) / $rows * 1e6:.2f}')")
    echo "siloflow sweep, $rows rows, .$format: wall $wall s, CPU $cpu_us us per row, peak $((peak / 1024)) MB"
    echo "$format $cpu_us" >> "$work/cpu"
done
/usr/bin/time -f "%U %S" -o "$work/time" \
    "$venv/bin/python" tools/bench/scipy_peer.py 0.004 0.012 "$scenes" > "$work/peer.csv" 2>/dev/null
read -r user sys < "$work/time"
"$siloflow" sweep --vary "orifice.diameter=0.004:0.012:$scenes" --out "$work/ours.csv" 2>/dev/null
python3 - "$work" "$rows" "$scenes" "$user" "$sys" <<'PY'
import csv, sys
work, rows, scenes, user, sys_time = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), float(sys.argv[4]), float(sys.argv[5])
peer = list(csv.DictReader(open(f"{work}/peer.csv")))
ours = list(csv.DictReader(open(f"{work}/ours.csv")))
error = max(abs(float(p["discharge_time"]) / float(o["discharge_time"]) - 1) for p, o in zip(peer, ours))
# The peer's CPU per scene includes the interpreter's start and SciPy's import, once.
per_scene = (user + sys_time) / scenes
print(f"SciPy peer (solve_ivp RK45, rtol 1e-10), {scenes} scenes: CPU {per_scene * 1e3:.2f} ms per scene; "
      f"its discharge times differ from siloflow's by at most {error:.1e} (relative)")
for line in open(f"{work}/cpu"):
    format, cpu_us = line.split()
    print(f"per scene, siloflow (.{format}) is {per_scene / (float(cpu_us) * 1e-6):,.0f} times cheaper than the peer")
PY
