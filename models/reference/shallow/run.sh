#!/usr/bin/env bash
# Makes or extends one strip run of the shallow-layer wavelength check, then
# bundles it.
#
#   models/reference/shallow/run.sh NAME F_STAR LX PARTICLES [GAMMA]
#   (the bundled ones: strip-f027 0.27 360 25920, strip-f033 0.33 300 21600,
#    strip-f038-g27 0.38 250 18000 2.7, strip-f038 0.38 250 18000,
#    strip-f038-g4 0.38 250 18000 4.0,
#    strip-f044 0.44 240 17280, strip-f055 0.55 200 14400,
#    strip-f066 0.66 160 11520)
#
# Figure-1 case b's scene (models/edmd-bizon-b.toml: Γ = 3, μ = 0.5, β0 = 0.35,
# Bizon's restitution law, ±1% polydispersity, seed 1998) in a periodic strip
# LX σ × 12σ holding 6 grains per σ² (h = 5.42σ, as in the 100σ box), at
# F_STAR and GAMMA (default 3), for 200 cycles, into $RUNS/shallow/NAME
# (default RUNS=runs), resuming whatever state it finds there; then `shaken edmd bundle` writes
# models/reference/shallow/NAME. SHAKEN names the binary (default
# target/release/shaken).
set -euo pipefail
cd "$(dirname "$0")/../../.."
name=${1:?usage: $0 NAME F_STAR LX PARTICLES [GAMMA]}
f_star=${2:?}
lx=${3:?}
n=${4:?}
gamma=${5:-3.0}
shaken=${SHAKEN:-target/release/shaken}
dir=${RUNS:-runs}/shallow/$name
if [ -f "$dir/state.bin" ]; then
  "$shaken" -q edmd run --resume "$dir"
else
  "$shaken" -q edmd run models/edmd-bizon-b.toml --out "$dir" \
    --set drive.gamma="$gamma" --set drive.f_star="$f_star" --set "layer.box=[$lx, 12.0]" \
    --set layer.particles="$n" --set run.cycles=200
fi
"$shaken" edmd bundle "$dir" --to "models/reference/shallow/$name" \
  --commit "$(git rev-parse --short HEAD 2>/dev/null || echo unknown)"
