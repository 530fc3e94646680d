#!/usr/bin/env bash
# Command-line tests of the largesteps program: bad arguments get a clear message and exit 2;
# a run writes what it promises; two identical runs write identical files (timing columns aside).
set -u
program="$1"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
failures=0

expect_usage_error() {  # expected-text arguments...
  local expected="$1"
  shift
  "$program" "$@" >"$work/out" 2>"$work/err"
  local status=$?
  if [ "$status" -ne 2 ] || ! grep -qF -- "$expected" "$work/err"; then
    echo "FAIL: largesteps $* -> exit $status, stderr: $(cat "$work/err")"
    echo "      expected exit 2 and a message containing: $expected"
    failures=$((failures + 1))
  fi
}

expect_usage_error "unknown scene 'no-such-scene'" run no-such-scene
expect_usage_error "--res expects a whole number" run hanging-sheet --res -5
expect_usage_error "got 'abc'" run hanging-sheet --res abc
expect_usage_error "--fps expects a number" run hanging-sheet --fps fast
expect_usage_error "--frames expects a whole number" run hanging-sheet --frames 0
expect_usage_error "--stiffness-scale expects a number" run hanging-sheet --stiffness-scale nan
expect_usage_error "--integrator expects implicit or explicit" run hanging-sheet --integrator rk4
expect_usage_error "unknown argument '--colour'" run hanging-sheet --colour red
expect_usage_error "--out needs a value" run hanging-sheet --out
expect_usage_error "needs a SCENE" run
expect_usage_error "unknown command 'walk'" walk
expect_usage_error "--json needs a value" bench --json
expect_usage_error "takes one SCENE, got 'hanging-sheet' and 'free-fall'" run hanging-sheet free-fall
expect_usage_error "--res expects a whole number from 3 to 256" run hanging-sheet --res 1024
expect_usage_error "--threads expects a whole number from 0 to 256, got '-1'" run hanging-sheet --threads -1
expect_usage_error "--threads expects a whole number from 0 to 256, got 'all'" run hanging-sheet --threads all
expect_usage_error "--preconditioner expects block-jacobi or multigrid, got 'ilu'" run hanging-sheet --preconditioner ilu
expect_usage_error "--bend-model expects angle or quadratic, got 'cubic'" run hanging-sheet --bend-model cubic
expect_usage_error "--stopping expects residual or error, got 'energy'" run hanging-sheet --stopping energy
expect_usage_error "--preconditioner needs a value" run hanging-sheet --preconditioner
expect_usage_error "--paper-solver is not a bench flag" bench --paper-solver
expect_usage_error "--strain-bound expects a number" bench --strain-bound -1
expect_usage_error "unknown argument '--threads'" tolerance --threads 2
expect_usage_error "--work-clock expects A:I" run hanging-sheet --work-clock 0.5
expect_usage_error "--work-clock expects A:I" run hanging-sheet --work-clock 0:0
expect_usage_error "--work-clock expects A:I" profile hanging-sheet --work-clock -1:0.1
expect_usage_error "--work-clock expects A:I" budget --work-clock 0.5:0.1x
expect_usage_error "--work-clock is not a bench flag" bench --work-clock 0.5:0.1

# The tolerance study prints one row per solver setting and resolution (5 multigrid, 2 paper).
if ! "$program" tolerance --res 6 --frames 4 >"$work/tolerance" 2>"$work/err" ||
   [ "$(grep -c '^    6  ' "$work/tolerance")" -ne 7 ]; then
  echo "FAIL: largesteps tolerance --res 6 --frames 4: $(cat "$work/tolerance" "$work/err")"
  failures=$((failures + 1))
fi

# An output that cannot be written is an error with its own status (3), not a silent success.
expect_status() {  # status expected-text arguments...
  local status="$1" expected="$2"
  shift 2
  "$program" "$@" >"$work/out" 2>"$work/err"
  local got=$?
  if [ "$got" -ne "$status" ] || ! grep -qF -- "$expected" "$work/err"; then
    echo "FAIL: largesteps $* -> exit $got, stderr: $(cat "$work/err")"
    echo "      expected exit $status and a message containing: $expected"
    failures=$((failures + 1))
  fi
}
expect_status 3 "error" run hanging-sheet --res 4 --frames 1 --out /proc/largesteps-test
if [ -w /dev/full ]; then
  mkdir -p "$work/full"
  ln -s /dev/full "$work/full/stats.csv"
  expect_status 3 "cannot write" run hanging-sheet --res 4 --frames 2 --quiet --out "$work/full"
fi

# A run writes stats.csv with the promised columns, one row per frame, and one OBJ per frame.
run_sheet() {  # directory
  "$program" run hanging-sheet --res 8 --frames 5 --obj --no-render --quiet --out "$1"
}
if ! run_sheet "$work/a"; then
  echo "FAIL: a short hanging-sheet run exited non-zero"
  failures=$((failures + 1))
fi
header=$(head -n 1 "$work/a/stats.csv")
for column in frame time steps rejected cg_iterations max_strain ms_step; do
  if ! tr ',' '\n' <<<"$header" | grep -qx "$column"; then
    echo "FAIL: stats.csv has no column '$column' (header: $header)"
    failures=$((failures + 1))
  fi
done
rows=$(($(wc -l <"$work/a/stats.csv") - 1))
[ "$rows" -eq 5 ] || { echo "FAIL: stats.csv has $rows rows, expected 5"; failures=$((failures + 1)); }
for frame in 0001 0005; do
  [ -s "$work/a/frame_$frame.obj" ] || { echo "FAIL: frame_$frame.obj missing"; failures=$((failures + 1)); }
done

# The solver and thread flags give a good run.
if ! "$program" run hanging-sheet --res 8 --frames 3 --threads 2 --preconditioner block-jacobi \
    --quiet --out "$work/c" >"$work/out" 2>"$work/err"; then
  echo "FAIL: a run with --threads 2 --preconditioner block-jacobi exited non-zero: $(cat "$work/err")"
  failures=$((failures + 1))
fi
rows=$(($(wc -l <"$work/c/stats.csv") - 1))
[ "$rows" -eq 3 ] || { echo "FAIL: --threads 2 --preconditioner block-jacobi wrote $rows rows, expected 3"; failures=$((failures + 1)); }

# A shorter run into the same folder leaves no OBJ of the longer one behind.
"$program" run hanging-sheet --res 8 --frames 2 --obj --quiet --out "$work/a" >/dev/null
count=$(ls "$work"/a/frame_*.obj | wc -l)
[ "$count" -eq 2 ] || { echo "FAIL: $count OBJ files after a 2-frame run in a used folder"; failures=$((failures + 1)); }
run_sheet "$work/a" >/dev/null

# Determinism: the same inputs give the same stats.csv apart from its ms_ columns, and the same
# OBJ bytes.
run_sheet "$work/b" || { echo "FAIL: second run exited non-zero"; failures=$((failures + 1)); }
strip_timing() {
  awk -F, 'NR == 1 { for (i = 1; i <= NF; ++i) keep[i] = ($i !~ /^ms_/) }
           { line = ""; for (i = 1; i <= NF; ++i) if (keep[i]) line = line $i ","; print line }' "$1"
}
if ! diff <(strip_timing "$work/a/stats.csv") <(strip_timing "$work/b/stats.csv") >/dev/null; then
  echo "FAIL: two identical runs wrote different stats.csv (timing columns removed)"
  failures=$((failures + 1))
fi
for obj in "$work"/a/frame_*.obj; do
  if ! cmp -s "$obj" "$work/b/$(basename "$obj")"; then
    echo "FAIL: $(basename "$obj") differs between two identical runs"
    failures=$((failures + 1))
  fi
done

# Snapshots: a run resumed from the snapshot written after frame 3 writes the same last 3 rows of
# stats.csv (timing columns aside) and the same frame_0006.obj bytes as the run never interrupted.
snapshot_run() {  # directory flags...
  local directory="$1"
  shift
  "$program" run hanging-sheet --res 8 --frames 6 --no-render --obj --quiet --out "$directory" "$@"
}
snapshot_run "$work/s1" --snapshot-at 3 ||
  { echo "FAIL: a run with --snapshot-at 3 exited non-zero"; failures=$((failures + 1)); }
[ -s "$work/s1/snapshot_0003.lss" ] ||
  { echo "FAIL: --snapshot-at 3 wrote no snapshot_0003.lss"; failures=$((failures + 1)); }
snapshot_run "$work/s2" --resume "$work/s1/snapshot_0003.lss" ||
  { echo "FAIL: a run with --resume exited non-zero"; failures=$((failures + 1)); }
rows=$(($(wc -l <"$work/s2/stats.csv") - 1))
[ "$rows" -eq 3 ] || { echo "FAIL: the resumed run wrote $rows rows, expected 3"; failures=$((failures + 1)); }
if ! diff <(strip_timing "$work/s1/stats.csv" | tail -n 3) <(strip_timing "$work/s2/stats.csv" | tail -n 3) \
    >/dev/null; then
  echo "FAIL: the resumed run's stats.csv rows differ from the uninterrupted run's (timing columns removed)"
  failures=$((failures + 1))
fi
cmp -s "$work/s1/frame_0006.obj" "$work/s2/frame_0006.obj" ||
  { echo "FAIL: the resumed run's frame_0006.obj differs from the uninterrupted run's"; failures=$((failures + 1)); }
expect_usage_error "does not fit the scene: cloth 'sheet' has 64 particles, the scene's 81" \
  run hanging-sheet --res 9 --frames 6 --no-render --resume "$work/s1/snapshot_0003.lss" --out "$work/never"
expect_usage_error "--resume: snapshot $work/none.lss: cannot open the file" \
  run hanging-sheet --res 8 --no-render --resume "$work/none.lss" --out "$work/never"
expect_usage_error "--snapshot-at 9 is not a frame of this run (1 to 6)" \
  run hanging-sheet --res 8 --frames 6 --no-render --snapshot-at 9 --out "$work/never"
expect_usage_error "--snapshot-at expects a whole number" run hanging-sheet --snapshot-at soon
[ ! -e "$work/never" ] || { echo "FAIL: a refused snapshot run left output behind"; failures=$((failures + 1)); }

# Rendering: on by default, PNG frames and a contact sheet at --size; --no-render writes none.
expect_usage_error "--size expects WIDTHxHEIGHT, each 16 to 8192 pixels, got '10x10'" run hanging-sheet --size 10x10
expect_usage_error "--size expects WIDTHxHEIGHT" run hanging-sheet --size wide
if ! "$program" run hanging-sheet --res 8 --frames 3 --size 64x48 --quiet --out "$work/r"; then
  echo "FAIL: a rendered run exited non-zero"
  failures=$((failures + 1))
fi
for file in frame_0001.png frame_0003.png contact_sheet.png; do
  [ "$(head -c 4 "$work/r/$file" 2>/dev/null | tail -c 3)" = "PNG" ] ||
    { echo "FAIL: a rendered run wrote no $file"; failures=$((failures + 1)); }
done
[ ! -e "$work/r/frame_0004.png" ] || { echo "FAIL: a 3-frame run wrote frame_0004.png"; failures=$((failures + 1)); }
"$program" run hanging-sheet --res 8 --frames 2 --no-render --quiet --out "$work/n" >/dev/null
[ -z "$(ls "$work/n" | grep '\.png$')" ] || { echo "FAIL: --no-render wrote images"; failures=$((failures + 1)); }

# A scene file runs like a built-in scene; a bad one is refused with its file, key path and
# what was expected, exit 2, and nothing written.
source_dir=$(cd "$(dirname "$0")/.." && pwd)
if ! "$program" run "$source_dir/samples/scenes/files/hanging-sheet.json" --frames 2 --no-render \
    --quiet --out "$work/f"; then
  echo "FAIL: a run of samples/scenes/files/hanging-sheet.json exited non-zero"
  failures=$((failures + 1))
fi
[ "$(($(wc -l <"$work/f/stats.csv") - 1))" -eq 2 ] ||
  { echo "FAIL: the scene file run did not write 2 frames"; failures=$((failures + 1)); }
printf '{"cloths": [{"material": {"stretch": -3}}]}' >"$work/bad.json"
expect_usage_error "bad.json: cloths[0].material.stretch: expected" run "$work/bad.json" --out "$work/never"
[ ! -e "$work/never" ] || { echo "FAIL: a refused scene file left output behind"; failures=$((failures + 1)); }
printf '{"frames": 10, "colour": 3}' >"$work/unknown.json"
expect_usage_error "unknown.json: colour: expected" run "$work/unknown.json" --out "$work/never"
expect_usage_error "missing.json" run "$work/missing.json" --out "$work/never"
# Flags that shape built-in scenes are refused for a scene file, never silently ignored.
expect_usage_error "not for a scene file: --preconditioner" run "$source_dir/samples/scenes/files/hanging-sheet.json" --preconditioner block-jacobi --out "$work/never"
expect_usage_error "not for a scene file: --res, --tolerance" profile "$source_dir/samples/scenes/files/hanging-sheet.json" --res 8 --tolerance 0.1 --out "$work/never"

# --obj writes every cloth of a scene as its own object, the face indices counting over the
# whole file.
printf '{"frames": 1, "cloths": [{"name": "a", "mesh": {"resolution": 4}}, {"name": "b", "mesh": {"resolution": 5}, "pose": {"position": [0, 2, 0]}}]}' >"$work/two.json"
if "$program" run "$work/two.json" --obj --no-render --quiet --out "$work/two"; then
  obj="$work/two/frame_0001.obj"
  objects=$(grep -c '^o ' "$obj")
  vertices=$(grep -c '^v ' "$obj")
  largest=$(awk '$1 == "f" { for (i = 2; i <= 4; ++i) { split($i, k, "/"); if (k[1] > m) m = k[1] } } END { print m }' "$obj")
  if [ "$objects" -ne 2 ] || [ "$vertices" -ne 41 ] || [ "$largest" -ne 41 ]; then
    echo "FAIL: two cloths gave $objects objects, $vertices vertices, largest face index $largest (expected 2, 41, 41)"
    failures=$((failures + 1))
  fi
else
  echo "FAIL: a scene file with two cloths did not run"
  failures=$((failures + 1))
fi

# largesteps profile prints the percentiles of every stage and the worst frames, and writes
# stats.csv, the chart's data and (with gnuplot) the chart itself.
expect_usage_error "needs a SCENE" profile
expect_usage_error "unknown scene 'nowhere'" profile nowhere
expect_usage_error "--worst expects a whole number" profile hanging-sheet --worst many
if ! "$program" profile hanging-sheet --res 8 --frames 6 --worst 3 --out "$work/p" \
    >"$work/profile" 2>"$work/err"; then
  echo "FAIL: largesteps profile exited non-zero: $(cat "$work/err")"
  failures=$((failures + 1))
fi
for row in "frame CPU" "solve" "collide" "CG iterations"; do
  # Four numbers after the name: median, p95, p99, max.
  if ! grep -qE "^  $row +[0-9.]+ +[0-9.]+ +[0-9.]+ +[0-9.]+" "$work/profile"; then
    echo "FAIL: largesteps profile printed no percentile row '$row': $(cat "$work/profile")"
    failures=$((failures + 1))
  fi
done
[ "$(grep -c '^    frame ' "$work/profile")" -eq 3 ] ||
  { echo "FAIL: largesteps profile --worst 3 did not list 3 worst frames"; failures=$((failures + 1)); }
rows=$(($(wc -l <"$work/p/stats.csv") - 1))
[ "$rows" -eq 6 ] || { echo "FAIL: profile's stats.csv has $rows rows, expected 6"; failures=$((failures + 1)); }
data_rows=$(grep -vc '^#' "$work/p/frame_times.dat")
[ "$data_rows" -eq 6 ] || { echo "FAIL: frame_times.dat has $data_rows rows, expected 6"; failures=$((failures + 1)); }
if command -v gnuplot >/dev/null; then
  # A PNG: its 8-byte signature starts with 0x89 'PNG'.
  if [ "$(head -c 4 "$work/p/frame_times.png" 2>/dev/null | tail -c 3)" != "PNG" ]; then
    echo "FAIL: largesteps profile drew no frame_times.png although gnuplot is installed"
    failures=$((failures + 1))
  fi
fi

# Under a work clock the budget's model learns exactly what an attempt costs, and profile says
# what one step at the fewest iterations costs, and when that is more than the budget.
profile_budget() {  # budget expected-text
  if ! "$program" profile hanging-sheet --res 8 --frames 12 --budget "$1" --work-clock 0.5:0.1 \
      --no-chart --out "$work/pb" >"$work/profile_budget" 2>"$work/err"; then
    echo "FAIL: largesteps profile --budget $1 exited non-zero: $(cat "$work/err")"
    failures=$((failures + 1))
  elif ! grep -qF -- "$2" "$work/profile_budget"; then
    echo "FAIL: largesteps profile --budget $1 did not say: $2"
    echo "      it said: $(grep 'one step' "$work/profile_budget")"
    failures=$((failures + 1))
  fi
}
profile_budget 100 "one step at 3 CG iterations costs 0.800 ms by the budget's clock (fixed 0.500, 0.100 an iteration)"
if grep -qF "cannot be kept" "$work/profile_budget"; then
  echo "FAIL: largesteps profile --budget 100 said a 0.8 ms step cannot be kept"
  failures=$((failures + 1))
fi
profile_budget 0.5 "costs 0.800 ms by the budget's clock"
profile_budget 0.5 "more than the budget, which cannot be kept"

if [ "$failures" -ne 0 ]; then
  echo "$failures command-line checks failed"
  exit 1
fi
echo "all command-line checks passed"
