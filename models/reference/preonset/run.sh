#!/usr/bin/env bash
# The noisy waves below onset that the stochastic Swift–Hohenberg model is
# held against: a rough layer (Bizon's law, μ = 0.5, β0 = 0.35) at the onset
# sweep's f* = 0.4 and depth h = 5.42σ, in a 100σ periodic box (60,000
# grains, about four wavelengths across), at a Γ below the measured onset
# Γc ≈ 2.35. The top-surface height is recorded every cycle at four phases;
# `shaken edmd preonset` picks the phase where the fluctuations are largest.
#
#   models/reference/preonset/run.sh GAMMA [CYCLES [INITIAL [FROM]]]
#
# CYCLES defaults to 60. INITIAL, if given (or `-` for none), is a run
# directory whose final particles start this run (a sweep continued in Γ,
# which skips the settling of a fresh layer). FROM is the first cycle measured
# (default 20: a fresh layer's waves take about 20 cycles to grow). The run
# goes to $RUNS/preonset/GAMMA (default RUNS=runs), resuming the state found
# there; the bundle (scene, provenance, pattern metrics and spectrum from
# `shaken edmd bundle`, and the rings, shells, autocorrelation and figures of
# `shaken edmd fluctuations`) is written to models/reference/preonset/G.GG
# (GAMMA to two decimals). SEED (default 2004) sets the run's seed: another
# seed is an independent run of the same Γ, run in $RUNS/preonset/GAMMA-sSEED
# and bundled in models/reference/preonset/G.GG/seed-SEED, which `shaken
# validate sh` combines with the Γ's other runs. BUNDLE, if set, names the
# bundle's directory instead (an experiment kept apart from those runs, e.g.
# below preonset/branches/, which `shaken validate sh` does not read), and
# RUN the run's directory.
# SHAKEN names the binary (default target/release/shaken), COMMIT the commit it
# was built from (default HEAD).
set -euo pipefail
cd "$(dirname "$0")/../../.."
gamma=${1:?usage: $0 GAMMA [CYCLES [INITIAL]]}
cycles=${2:-60}
initial=${3:--}
from=${4:-20}
shaken=${SHAKEN:-target/release/shaken}
seed=${SEED:-2004}
dir=${RUNS:-runs}/preonset/$gamma
bundle=models/reference/preonset/$(printf %.2f "$gamma")
if [ "$seed" != 2004 ]; then
  dir=$dir-s$seed
  bundle=$bundle/seed-$seed
fi
dir=${RUN:-$dir}
bundle=${BUNDLE:-$bundle}
mkdir -p "$(dirname "$dir")"
cat > "$dir.toml" <<SCENE
# Below onset, for the Swift–Hohenberg reference: Γ = $gamma, f* = 0.4, h = 5.42σ, μ = 0.5.
model = "edmd"

[drive]
gamma = $gamma
f_star = 0.4

[layer]
box = [100.0, 100.0]
particles = 60000
sides = "periodic"

[effects]
friction = { mu = 0.5, beta0 = 0.35 }
restitution = { e0 = 0.7, law = "bizon" }
polydispersity = { width = 0.01 }
contact_time = { tc = 1e-4 }

[run]
cycles = $cycles
seed = $seed

[observe]
height_field = { phases = [0.0, 0.25, 0.5, 0.75], cell = 1.0 }
SCENE
if [ -f "$dir/state.bin" ]; then
  "$shaken" -q edmd run "$dir.toml" --resume "$dir"
elif [ "$initial" != - ]; then
  "$shaken" -q edmd run "$dir.toml" --out "$dir" --initial "$initial"
else
  "$shaken" -q edmd run "$dir.toml" --out "$dir"
fi
"$shaken" -q edmd bundle "$dir" --to "$bundle" --tables-only --from-cycle "$from" \
  --commit "${COMMIT:-$(git rev-parse --short HEAD 2>/dev/null || echo unknown)}"
"$shaken" -q edmd fluctuations "$dir" --from-cycle "$from" --out "$bundle"
