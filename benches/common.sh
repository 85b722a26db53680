# Shared by the peer benchmarks under benches/ (sourced, not run). Each script sets `bench`
# (its name, the prefix of every message) before sourcing this file.
#
#   fail MESSAGE                     print `<bench>: error: MESSAGE` and exit 1
#   make_venv DIR                    create the venv DIR if it is not there
#   pip_pinned DIR NAME==VERSION...  install the pinned packages into the venv DIR unless
#                                    every one is there at its version
#   scratch_dir VAR                  the folder named by $VAR, else a temporary one removed on exit
#   run_ours ROOT EXAMPLE DIR UNIT   run `cargo run --release --example EXAMPLE -- --export DIR`,
#                                    echo the figure of its last `ours: X` line (UNIT for messages)
#   summary OURS PEER DECIMALS       the last line: `<bench>: ours X | peer Y | ratio R`

fail() {
    echo "$bench: error: $*" >&2
    exit 1
}

make_venv() {
    if [ ! -x "$1/bin/python" ]; then
        echo "$bench: creating $1" >&2
        python3 -m venv "$1" || fail "python3 -m venv failed (on Debian: apt-get install python3-venv)"
    fi
}

pip_pinned() {
    local venv="$1"
    shift
    local check="import importlib.metadata as m, sys; sys.exit(not all(m.version(n) == v for n, v in (p.split('==') for p in sys.argv[1:])))"
    if ! "$venv/bin/python" -c "$check" "$@" 2>/dev/null; then
        echo "$bench: installing $* into $venv" >&2
        "$venv/bin/pip" install --quiet --disable-pip-version-check "$@" || fail "pip could not install $*"
    fi
}

scratch_dir() {
    local named="${!1:-}"
    if [ -n "$named" ]; then
        mkdir -p "$named"
        echo "$named"
    else
        mktemp -d
    fi
}

run_ours() {
    local root="$1" example="$2" dir="$3" unit="$4"
    echo "$bench: ours (cargo run --release --example $example -- --export $dir)" >&2
    if ! (cd "$root" && cargo run --release --example "$example" -- --export "$dir") | tee "$dir/ours.log" >&2; then
        fail "cargo run --release --example $example failed"
    fi
    local ours
    ours="$(sed -n 's/^ours: *\([0-9.eE+-]*\).*/\1/p' "$dir/ours.log" | tail -n 1)"
    [ -n "$ours" ] || fail "$example printed no 'ours: <$unit>' line"
    echo "$ours"
}

summary() {
    awk -v name="$bench" -v ours="$1" -v peer="$2" -v digits="$3" 'BEGIN {
        if (ours + 0 <= 0) { print name ": error: ours is not a positive time: " ours > "/dev/stderr"; exit 1 }
        printf "%s: ours %s | peer %s | ratio %.*f\n", name, ours, peer, digits, peer / ours
    }'
}
