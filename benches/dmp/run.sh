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

fail() {
    echo "dmp: error: $*" >&2
    exit 1
}

# The peer's environment: made once, remade when the pinned versions are not there.
if [ ! -x "$py" ]; then
    echo "dmp: creating $venv"
    python3 -m venv "$venv" || fail "python3 -m venv failed (on Debian: apt-get install python3-venv)"
fi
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

if [ -n "${DMP_EXPORT_DIR:-}" ]; then
    data="$DMP_EXPORT_DIR"
    mkdir -p "$data"
else
    data="$(mktemp -d)"
    trap 'rm -rf "$data"' EXIT
fi

# Ours: the Rust example writes the reference, gains, goal change and rollouts, and times its steps.
[ -f "$root/examples/bench_dmp.rs" ] || fail "the rust side is missing: examples/bench_dmp.rs does not exist"
echo "dmp: ours (cargo run --release --example bench_dmp -- --export $data)"
if ! (cd "$root" && cargo run --release --example bench_dmp -- --export "$data") | tee "$data/ours.log"; then
    fail "cargo run --release --example bench_dmp failed"
fi
ours="$(sed -n 's/^ours: *\([0-9.eE+-]*\).*/\1/p' "$data/ours.log" | tail -n 1)"
[ -n "$ours" ] || fail "bench_dmp printed no 'ours: <us/step>' line"
[ -f "$data/dmp.json" ] || fail "bench_dmp wrote no $data/dmp.json"

# Peer: movement-primitives on the very same reference, gains, basis, dt and goal change.
echo "dmp: peer (movement-primitives $MOVEMENT_PRIMITIVES_VERSION)"
"$py" "$here/peer.py" "$data" | tee "$data/peer.log" || fail "peer.py failed (see above)"
peer="$(sed -n 's/^peer: *\([0-9.eE+-]*\)$/\1/p' "$data/peer.log" | tail -n 1)"
[ -n "$peer" ] || fail "peer.py printed no 'peer: <us/step>' line"

# Both figures are median microseconds per step of the 3-D position DMP.
awk -v ours="$ours" -v peer="$peer" 'BEGIN {
    if (ours + 0 <= 0) { print "dmp: error: ours is not a positive time: " ours > "/dev/stderr"; exit 1 }
    printf "dmp: ours %s | peer %s | ratio %.1f\n", ours, peer, peer / ours
}'
