#!/usr/bin/env bash
# Install maglev into .venv (if needed) and run the conveyor lift-off demo:
# prints a summary and the real-time factor, writes the figure to out/liftoff.png and says
# where it went.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/setup-env.sh"
FIGURE="$REPO_ROOT/out/liftoff.png"
echo "== maglev liftoff (the reference conveyor, 280 kg)" >&2
"$VENV/bin/maglev" liftoff --mass 280 --plot "$FIGURE"
echo "demo: open $FIGURE to see the gaps with their reference, the coil currents and the events"
