#!/usr/bin/env bash
# Benchmark of the flight report (issue 14): times scripts/flight_report.py on a 60 s flight bag
# (target: under 20 s) and compares its ATE with evo's on the report's own TUM export (target:
# the same to 1 mm), evo installed from PyPI in a venv of the build folder.
#   bash scripts/bench_flight_report.sh [BAG]
# Without BAG it records, once, a 60 s square flight with the VO emulator into
# $MONOQUAD_BUILD_DIR/bench_report/square60.bag (the report reads the same topics with the real VO).
source "$(dirname "${BASH_SOURCE[0]}")/env.sh"
dir="$MONOQUAD_BUILD_DIR/bench_report"
mkdir -p "$dir"
bag="${1:-$dir/square60.bag}"
if [ ! -f "$bag" ]; then
  monoquad_build
  echo "recording a 60 s square flight into $bag (log: $dir/record.log)"
  roslaunch monoquad sim_flight.launch scenario:=square duration:=60 vo:=emulated bag:="$bag" \
    >"$dir/record.log" 2>&1 || { echo "recording failed, see $dir/record.log"; exit 1; }
fi
venv="$MONOQUAD_BUILD_DIR/venv_evo"
if [ ! -x "$venv/bin/evo_ape" ]; then
  echo "installing evo into $venv"
  /usr/bin/python3 -m venv "$venv" && "$venv/bin/pip" install --quiet evo >"$dir/pip.log" 2>&1 \
    || { echo "pip install evo failed, see $dir/pip.log"; exit 1; }
fi

out="$dir/report"
rm -rf "$out"
echo "=== bag: $bag ($(du -h "$bag" | cut -f1))"
start=$(date +%s.%N)
cpu_start=$(awk '{print $14 + $15 + $16 + $17}' /proc/$$/stat)
/usr/bin/python3 "$MONOQUAD_ROOT/scripts/flight_report.py" "$bag" "$out" --quiet
end=$(date +%s.%N)
cpu_end=$(awk '{print $14 + $15 + $16 + $17}' /proc/$$/stat)
ticks=$(getconf CLK_TCK)
read -r duration ate ate_none samples < <(/usr/bin/python3 -c "
import json, sys
r = json.load(open(sys.argv[1]))
m = r['metrics']
print(r['bag']['duration_s'], m['ate']['value'], m['ate_no_alignment']['value'], m['ate']['samples'])" "$out/metrics.json")
wall=$(echo "$end - $start" | bc)
cpu=$(echo "scale=2; ($cpu_end - $cpu_start) / $ticks" | bc)
printf "report of a %.1f s bag: %.2f s wall, %.2f s CPU (target: under 20 s), %.1fx faster than the flight; load average %s\n" \
  "$duration" "$wall" "$cpu" "$(echo "$duration / $wall" | bc -l)" "$(cut -d' ' -f1-3 /proc/loadavg)"

evo_rmse() {  # evo_ape's RMSE [m] of the translation part, at full precision (its table rounds to 1 um)
  rm -f "$out/evo.zip"
  "$venv/bin/evo_ape" tum "$out/truth.tum" "$out/estimate.tum" "$@" --save_results "$out/evo.zip" >/dev/null 2>&1
  /usr/bin/python3 -c "import json, sys, zipfile; print(json.loads(zipfile.ZipFile(sys.argv[1]).read('stats.json'))['rmse'])" \
    "$out/evo.zip" 2>/dev/null
}
evo_se3=$(evo_rmse -a)
evo_none=$(evo_rmse)
/usr/bin/python3 - "$ate" "$evo_se3" "$ate_none" "$evo_none" "$samples" <<'PY'
import sys
ate, evo, none, evo_none, n = (float(x) if x else float("nan") for x in sys.argv[1:])
for name, a, b, flag in (("SE(3)-aligned", ate, evo, "-a"), ("no alignment", none, evo_none, "")):
    d = abs(a - b)
    print(f"ATE {name}: metrics.json {1000 * a:.4f} mm, evo_ape {flag or '(no flag)'} {1000 * b:.4f} mm, "
          f"difference {1000 * d:.2g} mm ({'within' if d <= 1e-3 else 'NOT within'} 1 mm), {int(n)} samples")
PY
