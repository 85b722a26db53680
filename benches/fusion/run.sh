#!/usr/bin/env bash
# Fusion benchmark (thesis chapter 4, p-SDF fusion) against Open3D's TSDF fusion.
#
#   bash benches/fusion/run.sh
#
# Exports depth frames with our Rust example, integrates the same frames with Open3D,
# and prints as its last line `fusion: ours <ms/frame> | peer <ms/frame> | ratio <peer/ours>`.
# FUSION_FRAMES_DIR=DIR keeps the exported frames in DIR instead of a temporary folder.
set -euo pipefail

OPEN3D_VERSION=0.20.0
NUMPY_VERSION=2.4.6

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
venv="$here/.venv"
py="$venv/bin/python"
bench=fusion
# shellcheck source=../common.sh
source "$here/../common.sh"

# The peer's environment: made once, remade when the pinned versions are not there.
make_venv "$venv"
pip_pinned "$venv" "open3d-cpu==$OPEN3D_VERSION" "numpy==$NUMPY_VERSION"
"$py" -c "import open3d" \
    || fail "open3d does not import; it needs these system libraries: apt-get install libgl1 libegl1 libusb-1.0-0 libudev1 libx11-6"

frames="$(scratch_dir FUSION_FRAMES_DIR)"
[ -n "${FUSION_FRAMES_DIR:-}" ] || trap 'rm -rf "$frames"' EXIT

# Ours: the Rust example writes the frames and times its own fusion of them.
if [ ! -f "$root/examples/bench_fusion.rs" ] && [ ! -f "$root/examples/bench_fusion/main.rs" ]; then
    fail "the rust side is missing: examples/bench_fusion.rs does not exist, so there are no frames to compare on
  (to try the peer alone: $py $here/make_test_frames.py DIR && $py $here/peer_open3d.py DIR)"
fi
ours="$(run_ours "$root" bench_fusion "$frames" ms/frame)"
[ -f "$frames/frames.json" ] || fail "bench_fusion wrote no $frames/frames.json"

# Peer: Open3D on the very same frames, volume and truncation.
echo "fusion: peer (open3d $OPEN3D_VERSION)"
"$py" "$here/peer_open3d.py" "$frames" | tee "$frames/peer.log" || fail "peer_open3d.py failed"
peer="$(sed -n 's/^open3d: *\([0-9.eE+-]*\).*/\1/p' "$frames/peer.log" | tail -n 1)"
[ -n "$peer" ] || fail "peer_open3d.py printed no 'open3d: <ms/frame>' line"

# Both figures are median ms per frame of integration alone.
summary "$ours" "$peer" 2
