#!/usr/bin/env bash
# EKF benchmark (thesis section 5.5.1, the circle tracker) against filterpy's ExtendedKalmanFilter.
#
#   bash benches/ekf/run.sh
#
# Exports a seeded sequence (prior, F/u/Q per prediction, z/R per update, our estimates) with
# our Rust example, runs filterpy on the same numbers, fails unless every estimate agrees to
# 1e-9, and prints as its last line `ekf: ours <us/update> | peer <us/update> | ratio <peer/ours>`.
# EKF_DIR=DIR keeps the exported sequence in DIR instead of a temporary folder.
set -euo pipefail

FILTERPY_VERSION=2.0.0
NUMPY_VERSION=2.4.6
SCIPY_VERSION=1.17.1
MATPLOTLIB_VERSION=3.11.2

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
venv="$here/.venv"
py="$venv/bin/python"
bench=ekf
# shellcheck source=../common.sh
source "$here/../common.sh"

# The peer's environment: made once, remade when the pinned versions are not there.
make_venv "$venv"
pip_pinned "$venv" "filterpy==$FILTERPY_VERSION" "numpy==$NUMPY_VERSION" "scipy==$SCIPY_VERSION" \
    "matplotlib==$MATPLOTLIB_VERSION"
"$py" -c "from filterpy.kalman import ExtendedKalmanFilter" || fail "filterpy does not import from $venv"

dir="$(scratch_dir EKF_DIR)"
[ -n "${EKF_DIR:-}" ] || trap 'rm -rf "$dir"' EXIT

# Ours: the Rust example writes the sequence and times its own steps on it.
[ -f "$root/examples/bench_ekf.rs" ] || fail "the rust side is missing: examples/bench_ekf.rs does not exist"
ours="$(run_ours "$root" bench_ekf "$dir" us/update)"
[ -f "$dir/ekf.json" ] || fail "bench_ekf wrote no $dir/ekf.json"

# Peer: filterpy on the very same prior, motions, measurements and noise matrices.
echo "ekf: peer (filterpy $FILTERPY_VERSION, numpy $NUMPY_VERSION)"
"$py" "$here/peer.py" "$dir" | tee "$dir/peer.log" || fail "peer.py failed (see above: an estimate that disagrees fails it)"
peer="$(sed -n 's/^filterpy: *\([0-9.eE+-]*\).*/\1/p' "$dir/peer.log" | tail -n 1)"
[ -n "$peer" ] || fail "peer.py printed no 'filterpy: <us/update>' line"

# Both figures are median microseconds of one filter step (predict + update).
summary "$ours" "$peer" 2
