#!/usr/bin/env bash
# vbm inside Code_Saturne 6.0: builds libvbm, creates the case (box mesh, XML setup, user
# sources), runs it serial and on 2 MPI ranks with the propeller of rotor.json trimmed to its CT
# target, runs the same rotor on vbm's built-in solver, and compares. Exits non-zero on any
# failure or disagreement.
#
#   examples/code_saturne/run.sh [CELLS_PER_RADIUS [ITERATIONS]]     (default 4 and 200)
#
# Needs the Debian packages code-saturne-bin, code-saturne-data, code-saturne-include (and
# Open MPI). Work folder: $VBM_CS_WORK, default target/code_saturne (Code_Saturne rewrites its XML in place, so the
# case is created there, never in this tracked folder). VBM_CS_NO_ROTOR=1 also runs the case
# without the rotor to time what vbm adds. VBM_CS_CASE: another rotor case (default rotor.json
# here); VBM_CS_SERIAL_ONLY=1 skips the 2-rank run; VBM_CS_PLAIN=1 leaves Code_Saturne's
# hydrostatic-pressure setting (iphydr) off and VBM_CS_IMPLICIT=1 splits the rotor force with
# vbm's implicit coefficient (both the recipe's opposite: see SRC/cs_user_source_terms.c).
# The serial run is also made in two halves, the second restarted from the first's checkpoint
# (Code_Saturne's and vbm's state): it must end where the run made in one go ends
# (VBM_CS_NO_RESTART=1 skips it). A third serial run of 1.5 times the iterations is steered
# while it runs (VBM_CS_STEER in SRC/cs_user_source_terms.c: a new CT target at a third, an
# rpm trim of the fixed-pitch propeller to a thrust at two thirds; VBM_CS_NO_STEER=1 skips it).
# Then the same propeller as actuator lines in time (line.json: Code_Saturne's own time step,
# from the free stream), serial and on 2 ranks, against the built-in solver in time on the
# same grid (VBM_CS_NO_LINE=1 skips it).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
cells_per_radius="${1:-4}"
iterations="${2:-200}"
work="${VBM_CS_WORK:-$root/target/code_saturne}"

command -v code_saturne > /dev/null || { echo "code_saturne not found: apt-get install code-saturne-bin code-saturne-data code-saturne-include"; exit 1; }
export USER="${USER:-$(id -un)}"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1

echo "== building libvbm"
(cd "$root" && cargo build --release --lib -p vbm --quiet)
export VBM_INCLUDE="$root/include" VBM_LIB="$root/target/release"
export VBM_CONFIG="${VBM_CS_CASE:-$here/rotor.json}"

echo "== creating the case in $work"
rm -rf "$work"
mkdir -p "$work"
cd "$work"
code_saturne create -s study -c case > create.log
case_dir="$work/study/case"
# The rotor on vbm's built-in solver at the same resolution: its case file, and its grid as
# the Code_Saturne mesh.
/usr/bin/python3 - "$VBM_CONFIG" "$cells_per_radius" "$work/builtin.json" <<'PY'
import json, os, sys
case = json.load(open(sys.argv[1]))
base = os.path.dirname(os.path.abspath(sys.argv[1]))
for rotor in case["rotors"]:
    rotor["airfoils"] = {k: os.path.join(base, v) for k, v in rotor.get("airfoils", {}).items()}
case["flow"]["grid"]["cells_per_radius"] = float(sys.argv[2])
json.dump(case, open(sys.argv[3], "w"), indent=2)
PY
(cd "$root" && cargo run --release --quiet -- grid "$work/builtin.json") > "$work/grid.json"
/usr/bin/python3 "$here/make_mesh.py" "$work/grid.json" "$work/study/MESH/box.msh"
/usr/bin/python3 "$here/make_setup.py" "$VBM_CONFIG" "$iterations" "$case_dir/DATA/setup.xml"
cp "$here/DATA/cs_user_scripts.py" "$case_dir/DATA/"
cp "$here"/SRC/*.c "$case_dir/SRC/"

run() { # run ID NPROCS [SETUP]
  (cd "$case_dir/DATA" && code_saturne run --param "${3:-setup.xml}" --id "$1" --nprocs "$2" > "$work/run_$1.log" 2>&1) || {
    echo "Code_Saturne run $1 failed; see $work/run_$1.log and $case_dir/RESU/$1/"
    tail -30 "$work/run_$1.log"
    exit 1
  }
}

echo "== Code_Saturne, serial"
run serial 1
if [ "${VBM_CS_SERIAL_ONLY:-0}" != 1 ]; then
  echo "== Code_Saturne, 2 ranks"
  run mpi2 2
fi
if [ "${VBM_CS_NO_RESTART:-0}" != 1 ]; then
  echo "== Code_Saturne, serial, stopped half-way and restarted from its checkpoint"
  /usr/bin/python3 "$here/make_setup.py" "$VBM_CONFIG" "$((iterations / 2))" "$case_dir/DATA/setup_half.xml" > /dev/null
  run half 1 setup_half.xml
  /usr/bin/python3 "$here/make_setup.py" "$VBM_CONFIG" "$iterations" "$case_dir/DATA/setup_restart.xml" "$case_dir/RESU/half/checkpoint" > /dev/null
  run restarted 1 setup_restart.xml
fi
if [ "${VBM_CS_NO_STEER:-0}" != 1 ]; then
  echo "== Code_Saturne, serial, steered while it runs (a new CT target, then an rpm trim to a thrust)"
  /usr/bin/python3 "$here/make_setup.py" "$VBM_CONFIG" "$((iterations * 3 / 2))" "$case_dir/DATA/setup_steer.xml" > /dev/null
  VBM_CS_STEER=1 run steered 1 setup_steer.xml
fi
if [ "${VBM_CS_NO_ROTOR:-0}" = 1 ]; then
  echo "== Code_Saturne, serial, without the rotor"
  VBM_DISABLE=1 run norotor 1
fi

echo "== the same rotor on vbm's built-in solver (same grid)"
(cd "$root" && cargo run --release --quiet -- run "$work/builtin.json" --quiet -o "$work/builtin")

/usr/bin/python3 "$here/compare.py" "$VBM_CONFIG" "$case_dir/RESU" "$work/builtin/summary.json"

if [ "${VBM_CS_NO_LINE:-0}" != 1 ]; then
  echo "== the propeller as actuator lines in time (line.json): Code_Saturne serial and 2 ranks"
  line="$work/line"
  mkdir -p "$line"
  (cd "$line" && code_saturne create -s study -c case > create.log)
  case_dir="$line/study/case"
  export VBM_CONFIG="$here/line.json"
  steps=$(/usr/bin/python3 -c 'import json, sys; print(json.load(open(sys.argv[1]))["flow"]["time"]["steps"])' "$VBM_CONFIG")
  (cd "$root" && cargo run --release --quiet -- grid "$VBM_CONFIG") > "$line/grid.json"
  /usr/bin/python3 "$here/make_mesh.py" "$line/grid.json" "$line/study/MESH/box.msh"
  /usr/bin/python3 "$here/make_setup.py" "$VBM_CONFIG" "$steps" "$case_dir/DATA/setup.xml"
  cp "$here/DATA/cs_user_scripts.py" "$case_dir/DATA/"
  cp "$here"/SRC/*.c "$case_dir/SRC/"
  work="$line" run serial 1
  if [ "${VBM_CS_SERIAL_ONLY:-0}" != 1 ]; then
    work="$line" run mpi2 2
  fi
  echo "== the same lines on vbm's built-in solver in time (same grid, same time step)"
  (cd "$root" && cargo run --release --quiet -- run "$VBM_CONFIG" --quiet -o "$line/builtin")
  /usr/bin/python3 "$here/compare_line.py" "$VBM_CONFIG" "$case_dir/RESU" "$line/builtin/time_history.csv"
fi
