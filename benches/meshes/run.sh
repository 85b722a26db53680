#!/usr/bin/env bash
# Meshes as robotics projects ship them: pybullet's lego.obj, duck.obj and bunny.obj, fetched
# with its wheel (pip, into this folder's own venv; never in a test), each given to
# `skillasm grasp-unknown` as it is. Prints per mesh what was mended, the grasp and its verdict
# on physics, and as its last line `meshes: accepted N of 3`.
#
#   bash benches/meshes/run.sh
set -euo pipefail

PYBULLET_VERSION=3.2.7
NUMPY_VERSION=2.4.6

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
venv="$here/.venv"
py="$venv/bin/python"
bench=meshes
# shellcheck source=../common.sh
source "$here/../common.sh"

make_venv "$venv"
pip_pinned "$venv" "pybullet==$PYBULLET_VERSION" "numpy==$NUMPY_VERSION"
data="$("$py" -c 'import pybullet_data; print(pybullet_data.getDataPath())' 2>/dev/null)" \
    || fail "pybullet_data does not import from $venv"

(cd "$root" && cargo build --release --quiet) || fail "cargo build --release failed"
accepted=0
for mesh in lego/lego.obj duck.obj bunny.obj; do
    echo "meshes: $mesh"
    set +e
    out="$("$root/target/release/skillasm" grasp-unknown --object "$data/$mesh" 2>&1)"
    code=$?
    set -e
    echo "$out" | grep -E '^warning|^error|grasp:|physics' | sed 's/^/  /'
    # 0: a grasp that held on physics; 2: a grasp found that did not hold. Either way the mesh
    # was taken as a solid; 1 is a refusal.
    if [ "$code" -ne 1 ]; then accepted=$((accepted + 1)); fi
done
echo "meshes: accepted $accepted of 3"
