#!/usr/bin/env bash
# planemap-plan as a user meets it: plan, --json, CSV/JSON trajectories at --rate; bad maps,
# bad poses and bad configs give one line and a non-zero exit, failed plans write nothing.
set -u
plan="$1"; planemapc="$2"; scenes="$3"; docs="$4"
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
fails=0
check() { if eval "$2"; then echo "ok: $1"; else echo "FAIL: $1"; fails=$((fails + 1)); fi; }

"$scenes" platform -o "$dir" -q
"$planemapc" build "$dir/platform.pcd" -o "$dir/p.pmap" -q
Q=(--start 27,10,0,3.14159 --goal 14,4,1.6,1.5708)   # the scene's onto_platform query

"$plan" "$dir/p.pmap" "${Q[@]}" -o "$dir/t.csv" > "$dir/plan.log"; rc=$?
check "plans onto the platform" '[ $rc -eq 0 ] && grep -q "^status: ok" "$dir/plan.log"'
check "prints timings, iterations, length and duration" 'grep -q "search .* ms" "$dir/plan.log" && grep -q "iterations" "$dir/plan.log" && grep -q "^trajectory: .* m in .* s" "$dir/plan.log"'
check "CSV header" 'head -1 "$dir/t.csv" | grep -q "^t,plane,x,y,z,yaw,pitch,roll,v,omega"'
dur=$(awk -F, 'END {print $1}' "$dir/t.csv")
rows=$(($(wc -l < "$dir/t.csv") - 1))
check "CSV at 20 Hz by default ($rows rows over $dur s)" 'awk -v r=$rows -v d=$dur "BEGIN {exit !(r >= d*20 && r <= d*20 + 2)}"'
check "the CSV ends at the goal" 'awk -F, "END {exit !((\$3-14)^2 + (\$4-4)^2 < 0.0004)}" "$dir/t.csv"'
"$plan" "$dir/p.pmap" "${Q[@]}" -o "$dir/t50.csv" --rate 50 > /dev/null
rows50=$(($(wc -l < "$dir/t50.csv") - 1))
check "--rate 50 gives 2.5 times the rows" '[ $rows50 -ge $((rows * 5 / 2 - 3)) ] && [ $rows50 -le $((rows * 5 / 2 + 3)) ]'
"$plan" "$dir/p.pmap" "${Q[@]}" --json -o "$dir/t.json" > "$dir/plan.json"
check "--json is one object with the documented keys" '[ $(wc -l < "$dir/plan.json") -eq 1 ] && for k in status message search_ms optimize_ms iterations length_m duration_s planes; do grep -q "\"$k\"" "$dir/plan.json" || exit 1; done'
check "--json status ok" 'grep -q "\"status\":\"ok\"" "$dir/plan.json"'
check "trajectory JSON has samples" 'grep -q "\"samples\"" "$dir/t.json" && grep -q "\"omega\"" "$dir/t.json"'
mkdir "$dir/pics"
check "render --trajectory writes the overview, the speed plot and the PLY exports" '"$planemapc" render "$dir/p.pmap" --trajectory "$dir/t.csv" -o "$dir/pics" > /dev/null && for f in overview.png speed.png planes.ply esdf.ply graph.ply trajectory.ply plane_00_states.png; do [ -s "$dir/pics/$f" ] || exit 1; done'
check "render reads the JSON trajectory too" '"$planemapc" render "$dir/p.pmap" --trajectory "$dir/t.json" -o "$dir/pics" > /dev/null'
mkdir "$dir/pics2"
printf 't,plane,x,y,z,yaw,v,omega\n0,0,1,1,0,0,0,0\n0.1,42,1,1,0,0,0,0\n' > "$dir/bad.csv"
err=$("$planemapc" render "$dir/p.pmap" --trajectory "$dir/bad.csv" -o "$dir/pics2" 2>&1 >/dev/null); rc=$?
check "a trajectory on a plane the map lacks: exit 1, one line naming it, no pictures" '[ $rc -ne 0 ] && [ $(printf "%s\n" "$err" | wc -l) -eq 1 ] && printf "%s" "$err" | grep -q "plane 42" && [ -z "$(ls "$dir/pics2")" ]'
check "--help" '"$plan" --help | grep -qi usage'
check "--version" '"$plan" --version | grep -q "^planemap-plan [0-9]"'
check "--version names the map format read" '"$plan" --version | grep -q "^map format: reads 1\.x (this build knows up to 1\.[0-9]*)$"'
check "docs/parameters-runtime.md has the table --markdown prints" '"$plan" --markdown > "$dir/table.md" && grep -qxFf "$dir/table.md" "$docs/parameters-runtime.md" && [ $(grep -cxFf "$dir/table.md" "$docs/parameters-runtime.md") -eq $(wc -l < "$dir/table.md") ]'
check "--print-config is YAML of every section" '"$plan" --print-config | grep -q "^optimizer:" && "$plan" --print-config | grep -q "^robot:"'

expect_error() {  # name, expected exit, expected text, args...
  local name="$1" want="$2" text="$3"; shift 3
  rm -f "$dir/out.csv"
  err=$("$plan" "$@" -o "$dir/out.csv" 2>&1 >/dev/null); rc=$?
  [ "$want" = 2 ] && err=$("$plan" "$@" -o "$dir/out.csv" 2>/dev/null | head -1)
  check "$name: exit $want" '[ $rc -eq $want ]'
  check "$name: names the cause ($text)" 'printf "%s" "$err" | grep -q -- "$text"'
  [ "$want" = 1 ] && check "$name: one line" '[ $(printf "%s\n" "$err" | wc -l) -eq 1 ]'
  check "$name: no trajectory file" '[ ! -e "$dir/out.csv" ] && [ -z "$(ls "$dir" | grep "out.csv.tmp")" ]'
}
expect_error "missing map" 1 "no such file" "$dir/nope.pmap" "${Q[@]}"
head -c 3000 "$dir/p.pmap" > "$dir/cut.pmap"
expect_error "truncated map" 1 "cut.pmap" "$dir/cut.pmap" "${Q[@]}"
expect_error "pose with three numbers" 1 "x,y,z,yaw" "$dir/p.pmap" --start 1,2,3 --goal 14,4,1.6,0
expect_error "pose with a word" 1 "is not a number" "$dir/p.pmap" --start 1,2,zero,0 --goal 14,4,1.6,0
expect_error "bad --set, with its default to try" 1 "robot.v_max_mps.*try --set robot.v_max_mps=1 (the default)" "$dir/p.pmap" "${Q[@]}" --set robot.v_max_mps=-3
expect_error "unknown --set key" 1 "unknown config key" "$dir/p.pmap" "${Q[@]}" --set robot.wings=2
expect_error "start off every plane" 2 "start_outside_map" "$dir/p.pmap" --start 500,500,0,0 --goal 14,4,1.6,0
expect_error "NaN start" 2 "invalid_input" "$dir/p.pmap" --start nan,10,0,0 --goal 14,4,1.6,0
expect_error "absurd sampling rate" 1 "rate" "$dir/p.pmap" "${Q[@]}" --rate 1e12
expect_error "start at 50 m/s" 2 "robot.v_max_mps" "$dir/p.pmap" "${Q[@]}" --start-v 50
expect_error "start in the divider wall" 2 "start_occupied" "$dir/p.pmap" --start 15,1,0,0 --goal 14,4,1.6,0
expect_error "deadline too short" 2 "timed_out" "$dir/p.pmap" "${Q[@]}" --deadline-ms 5
expect_error "misspelt --set key: the key meant" 1 "did you mean 'robot.v_max_mps'" "$dir/p.pmap" "${Q[@]}" --set robot.v_max_mp=2
hint=$("$plan" "$dir/p.pmap" --start 15,1,0,0 --goal 14,4,1.6,0 | grep "^hint:")
check "start in the wall: no hint (no parameter lets it in)" '[ -z "$hint" ]'
hint=$("$plan" "$dir/p.pmap" --start 15.35,10,0,0 --goal 14,4,1.6,1.5708 | sed -n "s/^hint: .*try --set //p")
check "start 0.19 m from the wall: the hint names robot.endpoint_clearance_fraction ($hint)" 'printf "%s" "$hint" | grep -q "^robot.endpoint_clearance_fraction=0\.[0-9]*$"'
check "... and with it the plan is ok" '"$plan" "$dir/p.pmap" --start 15.35,10,0,0 --goal 14,4,1.6,1.5708 --set "$hint" | grep -q "^status: ok"'
hint=$("$plan" "$dir/p.pmap" --start 27,10,0.9,3.14159 --goal 14,4,1.6,1.5708 | sed -n "s/^hint: .*try --set //p")
check "start 0.9 m above the floor: the hint names locate.above_tolerance_m ($hint)" 'printf "%s" "$hint" | grep -q "^locate.above_tolerance_m=1$"'
check "... and with it the plan is ok" '"$plan" "$dir/p.pmap" --start 27,10,0.9,3.14159 --goal 14,4,1.6,1.5708 --set "$hint" | grep -q "^status: ok"'
check "start at 50 m/s: the hint names robot.v_max_mps=50" '"$plan" "$dir/p.pmap" "${Q[@]}" --start-v 50 | grep -q "^hint: .*--set robot.v_max_mps=50$"'
check "start off every plane: no hint" '! "$plan" "$dir/p.pmap" --start 500,500,0,0 --goal 14,4,1.6,0 | grep -q "^hint:"'
hint=$("$plan" "$dir/p.pmap" "${Q[@]}" --deadline-ms 5 --json)
check "timed out: --json carries the hint" 'printf "%s" "$hint" | grep -q "\"hint\":\"try --deadline-ms 20\""'

# Signed maps (docs/signing.md): keygen on CI, sign after the build, --trusted-key on the robot.
"$planemapc" keygen "$dir/ci" > "$dir/keygen.log"; rc=$?
check "keygen writes the secret (mode 600) and the .pub" '[ $rc -eq 0 ] && [ "$(stat -c %a "$dir/ci")" = 600 ] && [ -s "$dir/ci.pub" ] && grep -q "^key [0-9a-f]\{16\}$" "$dir/keygen.log"'
err=$("$planemapc" keygen "$dir/ci" 2>&1); rc=$?
check "keygen never replaces a key without --force" '[ $rc -ne 0 ] && printf "%s" "$err" | grep -q -- "--force"'
"$planemapc" keygen "$dir/other" > /dev/null
cp "$dir/p.pmap" "$dir/s.pmap"
out=$("$planemapc" sign "$dir/s.pmap" --key "$dir/ci"); rc=$?
check "sign says which key signed" '[ $rc -eq 0 ] && printf "%s" "$out" | grep -q "s.pmap: signed by key $(sed -n "s/^key //p" "$dir/keygen.log")"'
check "the signed map plans with its key" '"$plan" "$dir/s.pmap" "${Q[@]}" --trusted-key "$dir/ci.pub" | grep -q "^status: ok"'
check "the signed map plans without a key" '"$plan" "$dir/s.pmap" "${Q[@]}" | grep -q "^status: ok"'
check "validate --trusted-key accepts it" '"$planemapc" validate "$dir/s.pmap" --trusted-key "$dir/ci.pub" | grep -q "signed by the trusted key"'
check "inspect names the signer" '"$planemapc" inspect "$dir/s.pmap" | grep -q "signed by key"'
expect_error "unsigned map with a trusted key" 1 "p.pmap: refused: not signed" "$dir/p.pmap" "${Q[@]}" --trusted-key "$dir/ci.pub"
cp "$dir/p.pmap" "$dir/o.pmap"
"$planemapc" sign "$dir/o.pmap" --key "$dir/other" > /dev/null
expect_error "map signed by another key" 1 "o.pmap: refused: signed by key [0-9a-f]*, not by the trusted key" "$dir/o.pmap" "${Q[@]}" --trusted-key "$dir/ci.pub"
cp "$dir/s.pmap" "$dir/t.pmap"
mid=$(( $(stat -c %s "$dir/t.pmap") / 2 ))
byte=$(od -An -tu1 -j $mid -N1 "$dir/t.pmap" | tr -d ' ')
printf "\\x$(printf %02x $(( byte ^ 1 )))" | dd of="$dir/t.pmap" bs=1 seek=$mid conv=notrunc 2>/dev/null
expect_error "a byte changed after signing" 1 "t.pmap: refused: its bytes changed after signing" "$dir/t.pmap" "${Q[@]}" --trusted-key "$dir/ci.pub"
head -c $(( $(stat -c %s "$dir/s.pmap") - 10 )) "$dir/s.pmap" > "$dir/cut2.pmap"
expect_error "truncated after signing" 1 "truncated or appended to" "$dir/cut2.pmap" "${Q[@]}" --trusted-key "$dir/ci.pub"
expect_error "a secret key given as the trusted key" 1 "this is a secret key" "$dir/s.pmap" "${Q[@]}" --trusted-key "$dir/ci"
err=$("$planemapc" sign "$dir/s.pmap" --key "$dir/ci.pub" 2>&1); rc=$?
check "sign with the public key: refused, saying so" '[ $rc -ne 0 ] && printf "%s" "$err" | grep -q "this is a public key"'
chmod 644 "$dir/ci"
err=$("$planemapc" sign "$dir/s.pmap" --key "$dir/ci" 2>&1); rc=$?
check "sign with a secret others may read: refused with the chmod to run" '[ $rc -ne 0 ] && printf "%s" "$err" | grep -q "chmod 600"'

[ $fails -eq 0 ] && echo "all planemap-plan CLI checks passed" || { echo "$fails planemap-plan CLI checks failed"; exit 1; }
