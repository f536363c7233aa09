#!/usr/bin/env bash
# Regenerates the shipped airfoil tables from XFOIL 6.99 (Debian package `xfoil`).
#
#   1. runs XFOIL headless (under xvfb-run: XFOIL with its graphics switched off dies with SIGFPE)
#      for every airfoil x Reynolds x Mach, sweeping alpha from 0 up to +ALPHA_MAX and, in a
#      separate XFOIL run, from -ALPHA_STEP down to -ALPHA_MAX; the raw polar files (PACC output)
#      are kept in airfoils/xfoil/<airfoil>/;
#   2. assembles each airfoil's polars into one vbm airfoil file with `vbm airfoil build`, which
#      drops (and reports) the requested points that XFOIL did not converge and the points whose
#      minimum Cp (CINC column) is below the sonic Cp, where the flow is locally supersonic and
#      XFOIL's Karman-Tsien correction no longer holds; it then extends every polar to
#      +/-180 deg with the Viterna-Corrigan / flat-plate post-stall model.
#      (M = 0.8 is not run: NACA 0012 is already supercritical there at alpha = 0.)
#
# Needs: xfoil, xvfb (xvfb-run), xfonts-base (XFOIL asks the X server for its fonts), cargo. CI does not run this: the generated files are committed.
set -euo pipefail
cd "$(dirname "$0")"

NCRIT=9          # e^N transition criterion (free transition)
PANELS=200       # panel nodes (PPAR N)
ITER=300         # viscous iteration limit per point
ALPHA_MAX=22     # sweep limit [deg]
ALPHA_STEP=0.5   # sweep step [deg]
REYNOLDS="1e5 5e5 1e6 5e6"
MACHS="0.0 0.3 0.5 0.6 0.7"
# NACA 4412 is for small propellers (the APC 10x7 SF of examples/apc10x7.json): chord
# Reynolds numbers of 5e4 to 2e5, tip Mach numbers below 0.25.
SMALL_REYNOLDS="5e4 1e5 2e5 4e5"
SMALL_MACHS="0.0"

run_sweep() { # naca-digits reynolds mach alpha-from alpha-to alpha-step output
  # XFOIL sometimes dies (SIGFPE) deep in stall; the polar file keeps every point converged
  # before that, and the points it never reached are reported as dropped by `vbm airfoil build`.
  local digits=$1 re=$2 mach=$3 from=$4 to=$5 step=$6 out=$7 work
  work=$(mktemp -d)
  cat > "$work/cmd" <<CMD
NACA $digits
PPAR
N $PANELS


OPER
VPAR
N $NCRIT

VISC $re
MACH $mach
ITER $ITER
CINC
PACC
polar.txt

ASEQ $from $to $step
PACC

QUIT
CMD
  if ! (cd "$work" && timeout 300 xvfb-run -a xfoil < cmd > log.txt 2>&1); then
    echo "  note: XFOIL stopped early ($(grep -c 'Convergence failed' "$work/log.txt" || true) boundary-layer failures logged); keeping the points it converged" >&2
  fi
  [ -f "$work/polar.txt" ] || { echo "XFOIL wrote no polar for NACA $digits Re=$re M=$mach" >&2; return 1; }
  mv "$work/polar.txt" "$out"
  rm -rf "$work"
}

for digits in ${AIRFOILS:-0012 23012 4412}; do
  name=naca$digits
  mkdir -p "xfoil/$name"
  polars=()
  reynolds=$REYNOLDS machs=$MACHS
  if [ "$digits" = 4412 ]; then reynolds=$SMALL_REYNOLDS machs=$SMALL_MACHS; fi
  for re in $reynolds; do
    for mach in $machs; do
      stem="xfoil/$name/re${re}_m${mach}"
      echo "XFOIL NACA $digits Re=$re M=$mach"
      run_sweep "$digits" "$re" "$mach" 0 "$ALPHA_MAX" "$ALPHA_STEP" "${stem}_up.pol"
      run_sweep "$digits" "$re" "$mach" "-$ALPHA_STEP" "-$ALPHA_MAX" "-$ALPHA_STEP" "${stem}_down.pol"
      polars+=("${stem}_up.pol" "${stem}_down.pol")
    done
  done
  [ "${XFOIL_ONLY:-0}" = 1 ] && continue
  cargo run --quiet --release -- airfoil build --name "NACA $digits" \
    --alpha-sweep "-$ALPHA_MAX:$ALPHA_MAX:$ALPHA_STEP" \
    --setting ncrit=$NCRIT --setting panels=$PANELS --setting iterations=$ITER \
    --setting "sweep=0 to +$ALPHA_MAX deg and -$ALPHA_STEP to -$ALPHA_MAX deg in separate runs, step $ALPHA_STEP deg" \
    --setting "transition=free (xtrf 1 1)" \
    --generator "airfoils/generate.sh" \
    --output "$name.json" "${polars[@]}"
done
