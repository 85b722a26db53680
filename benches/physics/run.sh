#!/usr/bin/env bash
# Physics step speed: our rigid-body world (backend::physics, on rapier) against PyBullet.
#
#   bash benches/physics/run.sh
#
# Exports two scenes (the radio's table with its parts; a pile of 30 objects dropped onto the
# table) with our Rust example, which times 1000 steps of 2 ms of each; builds the same bodies
# in PyBullet (DIRECT mode) with the same step, solver iterations, gravity, masses, friction and
# restitution and times as many steps; prints both per scene, how far PyBullet's bodies end
# from ours, and as its last line `physics: ours <us/step> | peer <us/step> | ratio <peer/ours>`.
# PHYSICS_DIR=DIR keeps the exported scenes in DIR instead of a temporary folder.
set -euo pipefail

PYBULLET_VERSION=3.2.7
# The pybullet wheel is built against numpy and does not import without it.
NUMPY_VERSION=2.4.6

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
venv="$here/.venv"
py="$venv/bin/python"
bench=physics
# shellcheck source=../common.sh
source "$here/../common.sh"

# The peer's environment: made once, remade when the pinned versions are not there.
make_venv "$venv"
pip_pinned "$venv" "pybullet==$PYBULLET_VERSION" "numpy==$NUMPY_VERSION"
"$py" -c "import pybullet" >/dev/null 2>&1 || fail "pybullet does not import from $venv"

dir="$(scratch_dir PHYSICS_DIR)"
[ -n "${PHYSICS_DIR:-}" ] || trap 'rm -rf "$dir"' EXIT

# Ours: the Rust example writes the scenes and times its own steps of them.
[ -f "$root/examples/bench_physics.rs" ] || fail "the rust side is missing: examples/bench_physics.rs does not exist"
ours="$(run_ours "$root" bench_physics "$dir" us/step)"
[ -f "$dir/physics.json" ] || fail "bench_physics wrote no $dir/physics.json"

# Peer: PyBullet on the very same bodies. pybullet prints its build time on import; drop it.
echo "physics: peer (pybullet $PYBULLET_VERSION, numpy $NUMPY_VERSION)"
"$py" "$here/peer.py" "$dir" 2>&1 | grep -v '^pybullet build time' | tee "$dir/peer.log" \
    || fail "peer.py failed (see above)"
peer="$(sed -n 's/^peer: *\([0-9.eE+-]*\).*/\1/p' "$dir/peer.log" | tail -n 1)"
[ -n "$peer" ] || fail "peer.py printed no 'peer: <us/step>' line"

# Per scene: the median us/step of each side, and how far PyBullet's dynamic bodies end from ours.
figure() { sed -n "s/^$1: .* median \([0-9.]*\) us\/step.*/\1/p" "$2" | tail -n 1; }
for scene in radio pile; do
    apart="$(sed -n "s/^$scene: .* stand \([0-9.]*\) mm (mean; max \([0-9.]*\)) from where ours stand.*/\1 mm (mean), \2 mm at most/p" "$dir/peer.log")"
    echo "physics: $scene: ours $(figure "$scene" "$dir/ours.log") | peer $(figure "$scene" "$dir/peer.log") us/step; PyBullet's bodies end $apart from ours"
done

# Both figures are the median microseconds of one step over the two scenes' 2000 steps.
summary "$ours" "$peer" 2
