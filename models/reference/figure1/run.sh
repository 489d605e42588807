#!/usr/bin/env bash
# Makes or extends the Figure-1 reference run of one case, then bundles it.
#
#   models/reference/figure1/run.sh CASE          # CASE: a b cd e f g h
#
# The run goes to $RUNS/figure1/CASE (default RUNS=runs, which git ignores):
# a fresh start from models/edmd-bizon-CASE.toml, or a resume of the state
# found there, up to the scene's run.cycles (150). It checkpoints every five
# minutes and on Ctrl-C, so calling this again after an interruption goes on
# where it stopped, with the events an uninterrupted run makes. The compact
# bundle (scene, provenance, metrics, spectrum, figures, final snapshot) is then
# written to models/reference/figure1/CASE. SHAKEN names the binary
# (default target/release/shaken).
set -euo pipefail
cd "$(dirname "$0")/../../.."
case=${1:?usage: $0 CASE (a b cd e f g h)}
scene=models/edmd-bizon-$case.toml
[ -f "$scene" ] || { echo "no scene $scene" >&2; exit 2; }
shaken=${SHAKEN:-target/release/shaken}
dir=${RUNS:-runs}/figure1/$case
if [ -f "$dir/state.bin" ]; then
  "$shaken" -q edmd run --resume "$dir"
else
  "$shaken" -q edmd run "$scene" --out "$dir"
fi
"$shaken" edmd bundle "$dir" --to "models/reference/figure1/$case" \
  --commit "$(git rev-parse --short HEAD 2>/dev/null || echo unknown)"
