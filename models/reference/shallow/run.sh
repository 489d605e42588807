#!/usr/bin/env bash
# Makes or extends one strip run of the shallow-layer wavelength check, then
# bundles it.
#
#   models/reference/shallow/run.sh NAME F_STAR LX PARTICLES [GAMMA [SEED [CYCLES]]]
#   (the bundled ones: strip-f027 0.27 360 25920, strip-f033 0.33 300 21600,
#    strip-f038-g27 0.38 250 18000 2.7, strip-f038 0.38 250 18000,
#    strip-f038-g4 0.38 250 18000 4.0,
#    strip-f044 0.44 240 17280, strip-f055 0.55 200 14400,
#    strip-f066 0.66 160 11520 (then resumed to 400 cycles),
#    strip-f066-g4 0.66 240 17280 4.0 1998 300,
#    strip-f066-g4-s2 0.66 240 17280 4.0 2025 300)
#
# Figure-1 case b's scene (models/edmd-bizon-b.toml: Γ = 3, μ = 0.5, β0 = 0.35,
# Bizon's restitution law, ±1% polydispersity) in a periodic strip LX σ × 12σ
# holding 6 grains per σ² (h = 5.42σ, as in the 100σ box), at F_STAR, GAMMA
# (default 3) and seed SEED (default 1998, the scene's), for CYCLES cycles
# (default 200), into $RUNS/shallow/NAME (default RUNS=runs). A run found
# there is resumed until it has CYCLES in all. Then `shaken edmd bundle` writes
# models/reference/shallow/NAME. SHAKEN names the binary (default
# target/release/shaken), COMMIT the commit it was built from (default HEAD).
set -euo pipefail
cd "$(dirname "$0")/../../.."
name=${1:?usage: $0 NAME F_STAR LX PARTICLES [GAMMA [SEED [CYCLES]]]}
f_star=${2:?}
lx=${3:?}
n=${4:?}
gamma=${5:-3.0}
seed=${6:-1998}
cycles=${7:-200}
shaken=${SHAKEN:-target/release/shaken}
commit=${COMMIT:-$(git rev-parse --short HEAD 2>/dev/null || echo unknown)}
dir=${RUNS:-runs}/shallow/$name
if [ -f "$dir/state.bin" ]; then
  # Cycles done: the largest next_cycle its finished segments record (none
  # when the first segment was interrupted: resume to the scene's cycles).
  done_cycles=$(cat "$dir"/run*.json 2>/dev/null |
    sed -n 's/.*"next_cycle": *\([0-9]*\).*/\1/p' | sort -n | tail -1)
  if [ -z "$done_cycles" ]; then
    "$shaken" -q edmd run --resume "$dir"
  elif [ "$done_cycles" -lt "$cycles" ]; then
    "$shaken" -q edmd run --resume "$dir" --cycles $((cycles - done_cycles))
  fi
else
  "$shaken" -q edmd run models/edmd-bizon-b.toml --out "$dir" \
    --set drive.gamma="$gamma" --set drive.f_star="$f_star" --set "layer.box=[$lx, 12.0]" \
    --set layer.particles="$n" --set run.seed="$seed" --set run.cycles="$cycles"
fi
"$shaken" edmd bundle "$dir" --to "models/reference/shallow/$name" --commit "$commit"
