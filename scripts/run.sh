#!/usr/bin/env bash
# The main job: installs what is missing, builds, and flies the closed-loop simulation headless
# (hover, then the 2 m square; the real VO and the estimator chain), printing the figures.
# Extra arguments go to every sim_flight.launch run, e.g.: bash scripts/run.sh vo:=emulated
source "$(dirname "${BASH_SOURCE[0]}")/env.sh"
monoquad_build
out="$MONOQUAD_BUILD_DIR/flights"
mkdir -p "$out"
status=0
for scenario in hover square; do
  echo "=== sim_flight scenario:=$scenario $* ==="
  if ! roslaunch monoquad sim_flight.launch scenario:="$scenario" report:="$out/$scenario.yaml" \
       bag:="$out/$scenario.bag" "$@" >"$out/$scenario.log" 2>&1; then
    echo "roslaunch failed, see $out/$scenario.log"; status=1
  fi
  cat "$out/$scenario.yaml" 2>/dev/null || { echo "no report written, see $out/$scenario.log"; status=1; }
done
echo "bags and logs in $out (replay: roslaunch monoquad playback.launch bag:=$out/square.bag)"
# The square flight's report (docs/user_guide.md "Flight reports"): plots, metrics.json, report.html.
if ! /usr/bin/python3 "$MONOQUAD_ROOT/scripts/flight_report.py" "$out/square.bag" "$out/square_report"; then
  echo "no flight report written for $out/square.bag"; status=1
fi
exit $status
