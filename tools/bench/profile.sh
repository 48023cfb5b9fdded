#!/usr/bin/env bash
# Where Sinew's whole-process time goes (the findings are in tools/bench/PROFILE.md).
#
#   cargo build --release
#   bash tools/bench/profile.sh [OUT_DIR]          # default: a temporary folder, kept and printed
#
# For `sinew model info` on gait2392, `sinew ik --setup` on the gait10dof18musc walk and
# `sinew run studies/brunnstrom.toml` on 1 and 2 threads (worker processes and --in-process):
#
# - instruction counts per function, user space (valgrind --tool=callgrind; this machine's VM
#   exposes no hardware counters to perf): OUT/<case>.callgrind and OUT/<case>.callgrind.txt
#   (callgrind_annotate, inclusive and self);
# - on-CPU time samples including the kernel (perf record -e cpu-clock, the short commands run
#   200 times in a loop): OUT/<case>.perf.txt (by shared object, then by symbol);
# - time blocked in fsync and the files written (strace -f -T): OUT/<case>.fsync.txt.
#
# Needs valgrind, perf (linux-perf) and strace. The release profile has no debug info, so
# functions inlined into their callers count as the caller (symbols are kept).
set -euo pipefail
cd "$(dirname "$0")/../.."
ROOT="$PWD"
BIN="${SINEW_BIN:-${CARGO_TARGET_DIR:-target}/release/sinew}"
BIN="$(realpath "$BIN")"
OUT="${1:-$(mktemp -d -t sinew_profile_XXXX)}"
mkdir -p "$OUT"
OUT="$(realpath "$OUT")"
LOOPS="${LOOPS:-200}"
for tool in valgrind callgrind_annotate perf strace; do
  command -v "$tool" >/dev/null || { echo "profile.sh: $tool not found" >&2; exit 1; }
done
G2392="$ROOT/tests/data/models/gait2392_so/subject01_simbody_adjusted_StaticOp.osim"
IKSETUP="$ROOT/tests/data/ik/gait10dof18musc/walk_Setup_IK.xml"
W="$OUT/work"
mkdir -p "$W"
# The Brunnstrom study with absolute paths, writing into $W/<case>/out.
study() {
  mkdir -p "$W/$1"
  sed -e "s#^output_dir = .*#output_dir = \"$W/$1/out\"#" -e "s#\"\.\./#\"$ROOT/#g" studies/brunnstrom.toml > "$W/$1/brunnstrom.toml"
  rm -rf "$W/$1/out"
  echo "$W/$1/brunnstrom.toml"
}
annotate() { # callgrind file -> text: totals, inclusive top 40, self top 40
  {
    echo "== inclusive"; callgrind_annotate --inclusive=yes --threshold=99 "$1" 2>/dev/null | sed -n '1,70p'
    echo; echo "== self"; callgrind_annotate --inclusive=no --threshold=99 "$1" 2>/dev/null | sed -n '1,70p'
  } > "$1.txt"
}
perf_report() { # perf data -> text
  {
    echo "== by command and shared object"; perf report -i "$1" --stdio --no-children --sort comm,dso 2>/dev/null | grep -v '^#' | grep -v '^$' | head -40
    echo; echo "== by symbol (self)"; perf report -i "$1" --stdio --no-children --sort dso,sym -g none 2>/dev/null | grep -v '^#' | grep -v '^$' | head -60
    echo; echo "== by symbol (children included)"; perf report -i "$1" --stdio --children --sort sym -g none 2>/dev/null | grep -v '^#' | grep -v '^$' | head -60
  } > "${1%.data}.txt"
}
fsync_report() { # strace -f -T log -> totals
  awk '
    /fsync\(|fdatasync\(/ { n++; if (match($0, /<[0-9.]+>$/)) s += substr($0, RSTART + 1, RLENGTH - 2) }
    /rename\(/ { r++ }
    END { printf "fsync/fdatasync calls %d, %.3f s blocked in them; renames (files written through a temporary) %d\n", n, s, r }
  ' "$1" > "${1%.strace}.fsync.txt"
}

echo "model info gait2392"
valgrind --tool=callgrind --callgrind-out-file="$OUT/model_info_gait2392.callgrind" "$BIN" model info "$G2392" > /dev/null 2> "$W/vg.log"
annotate "$OUT/model_info_gait2392.callgrind"
perf record -q -e cpu-clock -F 20000 -g -o "$OUT/model_info_gait2392.perf.data" -- \
  sh -c "for i in \$(seq $LOOPS); do '$BIN' model info '$G2392' > /dev/null; done" 2>/dev/null
perf_report "$OUT/model_info_gait2392.perf.data"
valgrind --tool=callgrind --callgrind-out-file="$OUT/version.callgrind" "$BIN" --version > /dev/null 2>&1
annotate "$OUT/version.callgrind"

echo "ik gait10dof18musc walk"
mkdir -p "$W/ik"
valgrind --tool=callgrind --callgrind-out-file="$OUT/ik_gait10.callgrind" "$BIN" ik --setup "$IKSETUP" --out "$W/ik/ik.mot" --results-dir "$W/ik" > /dev/null 2> "$W/vg.log"
annotate "$OUT/ik_gait10.callgrind"
perf record -q -e cpu-clock -F 20000 -g -o "$OUT/ik_gait10.perf.data" -- \
  sh -c "for i in \$(seq $LOOPS); do '$BIN' ik --setup '$IKSETUP' --out '$W/ik/ik.mot' --results-dir '$W/ik' 2> /dev/null; done" 2>/dev/null
perf_report "$OUT/ik_gait10.perf.data"
strace -f -T -o "$OUT/ik_gait10.strace" "$BIN" ik --setup "$IKSETUP" --out "$W/ik/ik.mot" --results-dir "$W/ik" 2> /dev/null
fsync_report "$OUT/ik_gait10.strace"

for t in 1 2; do
  for mode in isolated in-process; do
    c="brunnstrom_t${t}_$mode"
    echo "$c"
    flag=(); [ "$mode" = in-process ] && flag=(--in-process)
    s="$(study "$c")"
    # callgrind over the whole process tree (workers too), one file per process.
    valgrind --tool=callgrind --trace-children=yes --callgrind-out-file="$OUT/$c.%p.callgrind" \
      "$BIN" run "$s" --threads "$t" --skip-check "${flag[@]}" > /dev/null 2> "$W/vg.log"
    for f in "$OUT/$c".*.callgrind; do annotate "$f"; done
    s="$(study "$c")"
    perf record -q -e cpu-clock -F 4000 -g -o "$OUT/$c.perf.data" -- "$BIN" run "$s" --threads "$t" --skip-check "${flag[@]}" > /dev/null 2>&1
    perf_report "$OUT/$c.perf.data"
    s="$(study "$c")"
    strace -f -T -o "$OUT/$c.strace" "$BIN" run "$s" --threads "$t" --skip-check "${flag[@]}" > /dev/null 2>&1
    fsync_report "$OUT/$c.strace"
  done
done
rm -rf "$W"
echo "profiles in $OUT"
