#!/usr/bin/env bash
# DMP benchmark (thesis section 5.4.1, eq. 5.1-5.6) against movement-primitives' DMP.
#
#   bash benches/dmp/run.sh
#
# Our Rust example learns the approach reference, rolls it out with a goal change and times its
# steps; the peer learns the same reference with the same gains, basis, dt and goal change,
# checks that the trajectories agree (README.md states the tolerances), times its own steps, and
# the last line is `dmp: ours <us/step> | peer <us/step> | ratio <peer/ours>`.
# DMP_EXPORT_DIR=DIR keeps the exported data in DIR instead of a temporary folder.
set -euo pipefail

MOVEMENT_PRIMITIVES_VERSION=0.9.1
NUMPY_VERSION=2.4.6
SCIPY_VERSION=1.17.1
PYTRANSFORM3D_VERSION=3.18.0

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
venv="$here/.venv"
py="$venv/bin/python"
bench=dmp
# shellcheck source=../common.sh
source "$here/../common.sh"

# The peer's environment: made once, remade when the pinned versions are not there.
make_venv "$venv"
pinned="import importlib.metadata as m, sys; sys.exit(not (m.version('movement-primitives') == '$MOVEMENT_PRIMITIVES_VERSION' \
and m.version('numpy') == '$NUMPY_VERSION' and m.version('scipy') == '$SCIPY_VERSION' \
and m.version('pytransform3d') == '$PYTRANSFORM3D_VERSION'))"
if ! "$py" -c "$pinned" 2>/dev/null; then
    echo "dmp: installing movement-primitives==$MOVEMENT_PRIMITIVES_VERSION numpy==$NUMPY_VERSION scipy==$SCIPY_VERSION into $venv"
    "$venv/bin/pip" install --quiet --disable-pip-version-check \
        "movement-primitives==$MOVEMENT_PRIMITIVES_VERSION" "numpy==$NUMPY_VERSION" "scipy==$SCIPY_VERSION" \
        || fail "pip could not install movement-primitives==$MOVEMENT_PRIMITIVES_VERSION"
    # movement_primitives.dmp imports pytransform3d.rotations (for its CartesianDMP) on import;
    # pytransform3d's own requirements (matplotlib, lxml) are for plotting and URDFs, unused here.
    "$venv/bin/pip" install --quiet --disable-pip-version-check --no-deps "pytransform3d==$PYTRANSFORM3D_VERSION" \
        || fail "pip could not install pytransform3d==$PYTRANSFORM3D_VERSION"
fi
"$py" -c "from movement_primitives.dmp import DMP" || fail "movement_primitives.dmp does not import"

data="$(scratch_dir DMP_EXPORT_DIR)"
[ -n "${DMP_EXPORT_DIR:-}" ] || trap 'rm -rf "$data"' EXIT

# Ours: the Rust example writes the reference, gains, goal change and rollouts, and times its steps.
[ -f "$root/examples/bench_dmp.rs" ] || fail "the rust side is missing: examples/bench_dmp.rs does not exist"
ours="$(run_ours "$root" bench_dmp "$data" us/step)"
[ -f "$data/dmp.json" ] || fail "bench_dmp wrote no $data/dmp.json"

# Peer: movement-primitives on the very same reference, gains, basis, dt and goal change.
echo "dmp: peer (movement-primitives $MOVEMENT_PRIMITIVES_VERSION)"
"$py" "$here/peer.py" "$data" | tee "$data/peer.log" || fail "peer.py failed (see above)"
peer="$(sed -n 's/^peer: *\([0-9.eE+-]*\)$/\1/p' "$data/peer.log" | tail -n 1)"
[ -n "$peer" ] || fail "peer.py printed no 'peer: <us/step>' line"

# Both figures are median microseconds per step of the 3-D position DMP.
summary "$ours" "$peer" 1
