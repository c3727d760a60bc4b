#!/usr/bin/env bash
# The README's demo command: installs what is missing, builds, and runs the default scene in
# sph-server with sph-viewer attached. Without a display it runs the server headless and
# prints one status line a second (sphctl watch) instead.
# Usage: scripts/demo.sh [SCENE]     (SPH_DEMO_SECONDS=N stops after N seconds)
#
# The demo runs in real time: Position Based Fluids (pbf_macklin2013) at 1/60 s a step with the
# registry's 3 substeps of 3 constraint iterations, the solver made for interactive fluids, on
# the full dam_break (spacing 0.016 m, 31,250 particles) headless and at spacing 0.02 m (16,000)
# beside the viewer, whose Mesa llvmpipe renders on the same cores. bench/demo_realtime.sh on the
# quiet 2-core machine (load 0.8-3.3, 2026-12-22 02:50 UTC): 1.04-1.05x real time at 31k
# headless; beside the viewer (42 fps) it keeps pace at 16k (0.98-1.01x, paced). The cheaper
# 2 x 4 split runs faster (1.41x at 31k the day before) but lets particles
# climb the left wall late in the run (docs/pbf_macklin2013.md), so the demo keeps 3 x 3.
# SPH_DEMO_SOLVER and SPH_DEMO_SPACING override the choice (SPH_DEMO_SPACING=scene keeps
# the scene's own); the status line shows the x-realtime figure, and the server says so if it
# cannot keep up.
set -euo pipefail
cd "$(dirname "$0")/.."
scene=${1:-dam_break}
seconds=${SPH_DEMO_SECONDS:-0}
solver=${SPH_DEMO_SOLVER:-pbf_macklin2013}
physics=(--set "solver=$solver")
[ "$solver" = pbf_macklin2013 ] && physics+=(--set time_step=0.0166667)
# spacing_for HEADLESS_DEFAULT: the --set for the particle spacing, if any.
spacing_for() {
  local s=${SPH_DEMO_SPACING:-$1}
  [ "$solver" = pbf_macklin2013 ] || s=${SPH_DEMO_SPACING:-scene}
  [ "$s" = scene ] || echo "particle_spacing=$s"
}

scripts/install-deps.sh
cmake --preset release >/dev/null
cmake --build --preset release -j"$(nproc)" --target sph-server sphctl sph-viewer

bin=build/release
# Free ports, so a server already running on the defaults does not get in the way.
ports=$(/usr/bin/python3 -c 'import socket
s=[socket.socket() for _ in range(3)]
[x.bind(("127.0.0.1",0)) for x in s]
print(" ".join(str(x.getsockname()[1]) for x in s))')
read -r pf pe pc <<<"$ports"
frames=tcp://127.0.0.1:$pf events=tcp://127.0.0.1:$pe control=tcp://127.0.0.1:$pc

server_args=(--scene "$scene" "${physics[@]}" --frames "$frames" --events "$events" --control "$control")
limit=()
[ "$seconds" != 0 ] && limit=(timeout --foreground -s INT "$seconds")

if [ -z "${DISPLAY:-}${WAYLAND_DISPLAY:-}" ]; then
  # No display: the server alone, with its status line once a second (Ctrl-C stops it).
  spacing=$(spacing_for 0.016)
  [ -n "$spacing" ] && server_args+=(--set "$spacing")
  echo "no display: running sph-server headless (Ctrl-C to stop)"
  if [ -t 2 ]; then
    "${limit[@]}" "$bin/server/app/sph-server" "${server_args[@]}" || true
  else
    # Not on a terminal: print the status as lines, once a second, through sphctl.
    "$bin/server/app/sph-server" "${server_args[@]}" --log-level warn &
    server=$!
    trap 'kill $server 2>/dev/null; wait $server 2>/dev/null || true' EXIT
    "${limit[@]}" "$bin/tools/sphctl/sphctl" --control "$control" --events "$events" \
      --frames "$frames" watch --stats || true
  fi
  exit 0
fi

# With the viewer on the same cores: the coarser spacing measured to keep 1x.
spacing=$(spacing_for 0.02)
[ -n "$spacing" ] && server_args+=(--set "$spacing")
"$bin/server/app/sph-server" "${server_args[@]}" --log-level warn &
server=$!
trap 'kill $server 2>/dev/null; wait $server 2>/dev/null || true' EXIT
echo "sph-viewer on $frames (close the window or press Esc to stop)"
"${limit[@]}" "$bin/viewer/sph-viewer" --frames "$frames" --events "$events" \
  --control "$control" || true
