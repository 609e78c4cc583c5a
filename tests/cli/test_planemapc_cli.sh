#!/usr/bin/env bash
# planemapc as a user meets it: build, inspect, validate; one-line errors, non-zero exits and no
# output file on bad input.
set -u
bin="$1"; scenes="$2"
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
fails=0
check() { if eval "$2"; then echo "ok: $1"; else echo "FAIL: $1"; fails=$((fails + 1)); fi; }

"$scenes" platform -o "$dir" --density 250 -q
"$bin" build "$dir/platform.pcd" -o "$dir/p.pmap" > "$dir/build.log"; rc=$?
check "build succeeds" '[ $rc -eq 0 ] && [ -s "$dir/p.pmap" ]'
check "a line per stage" 'grep -q "^preanalyse " "$dir/build.log" && grep -q "^graph " "$dir/build.log"'
check "validate accepts the map" '"$bin" validate "$dir/p.pmap" >/dev/null'
"$bin" inspect "$dir/p.pmap" --json > "$dir/i.json"
check "inspect --json has the documented keys" 'for k in planes connections graph bytes area_m2 polygon_world offset normal resolution_m endpoints vertices edges total; do grep -q "\"$k\"" "$dir/i.json" || exit 1; done'
"$bin" build "$dir/platform.ply" -o "$dir/q.pmap" -q
check "PLY input works too" '[ -s "$dir/q.pmap" ]'
check "same input, same map bytes" '"$bin" build "$dir/platform.pcd" -o "$dir/p2.pmap" -q && cmp -s "$dir/p.pmap" "$dir/p2.pmap"'
mkdir "$dir/pics"
check "render writes a states and an ESDF picture per plane" '"$bin" render "$dir/p.pmap" -o "$dir/pics" >/dev/null && [ -s "$dir/pics/plane_00_states.png" ] && [ -s "$dir/pics/plane_00_esdf.png" ]'
for sub in build inspect validate render config explain keygen sign batch diff; do
  check "$sub --help" '"$bin" $sub --help | grep -qi usage'
  check "$sub --version" '"$bin" $sub --version | grep -q "^planemapc [0-9]"'
done
check "--version" '"$bin" --version | grep -q "^planemapc [0-9]"'
check "--version names the map format read and written" '"$bin" --version | grep -q "^map format: reads 1\.x (this build knows up to 1\.[0-9]*), writes 1\.[0-9]*$"'
check "render -o creates a missing folder" '"$bin" render "$dir/p.pmap" -o "$dir/new/pics" >/dev/null && [ -s "$dir/new/pics/plane_00_states.png" ]'
touch "$dir/afile"
err=$("$bin" render "$dir/p.pmap" -o "$dir/afile/pics" 2>&1 >/dev/null); rc=$?
check "render -o under a file: one line naming the folder" '[ $rc -ne 0 ] && [ $(printf "%s\n" "$err" | wc -l) -eq 1 ] && printf "%s" "$err" | grep -q "cannot create the output folder .*afile/pics"'

expect_error() {  # name, expected text, args...
  local name="$1" text="$2"; shift 2
  rm -f "$dir/out.pmap"
  err=$("$bin" "$@" 2>&1 >/dev/null); rc=$?
  check "$name: non-zero exit" '[ $rc -ne 0 ]'
  check "$name: one line" '[ $(printf "%s\n" "$err" | wc -l) -eq 1 ]'
  check "$name: names the cause ($text)" 'printf "%s" "$err" | grep -q -- "$text"'
  check "$name: no output file" '[ ! -e "$dir/out.pmap" ] && [ -z "$(ls "$dir" | grep "out.pmap.tmp")" ]'
}
expect_error "missing file" "no such file" build "$dir/nope.pcd" -o "$dir/out.pmap"
printf 'VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 0\nHEIGHT 1\nPOINTS 0\nDATA ascii\n' > "$dir/empty.pcd"
expect_error "empty cloud" "hold no points" build "$dir/empty.pcd" -o "$dir/out.pmap"
echo "1 2 3" > "$dir/cloud.las"
expect_error "unknown extension" "unknown cloud extension" build "$dir/cloud.las" -o "$dir/out.pmap"
head -c 5000 "$dir/platform.pcd" > "$dir/trunc.pcd"
expect_error "truncated PCD" "truncated" build "$dir/trunc.pcd" -o "$dir/out.pmap"
printf 'nan nan nan\nnan nan nan\n' > "$dir/nan.xyz"
expect_error "all points NaN" "NaN" build "$dir/nan.xyz" -o "$dir/out.pmap"
awk 'BEGIN { for (i = 0; i < 60; i++) for (j = 0; j < 40; j++) printf "%.3f 0 %.3f\n", i * 0.05, j * 0.05 }' > "$dir/wall.xyz"
expect_error "no traversable surface, with the parameter to try" "no traversable surface.*try --set classify.min_plane_area_m2=0.25" build "$dir/wall.xyz" -o "$dir/out.pmap"
awk 'BEGIN { for (i = 0; i < 8; i++) printf "%.3f %.3f 0\n", i * 0.01, i * 0.013 }' > "$dir/few.xyz"
expect_error "eight points: too few, and no parameter to try" "fewer than 21 points left after filtering$" build "$dir/few.xyz" -o "$dir/out.pmap"
expect_error "bad config value, with its default to try" "grid.resolution_m = -2 is outside.*try --set grid.resolution_m=0.1 (the default)" build "$dir/platform.pcd" -o "$dir/out.pmap" --set grid.resolution_m=-2
printf 'grid:\n  resolution_mm: 2\n' > "$dir/bad.yaml"
expect_error "bad config file, with the key meant" "grid.resolution_mm.*did you mean 'grid.resolution_m'" build "$dir/platform.pcd" -o "$dir/out.pmap" --config "$dir/bad.yaml"
expect_error "malformed --up" "gravity.up.*try --set gravity.up=auto" build "$dir/platform.pcd" -o "$dir/out.pmap" --up 0,0
expect_error "implausible --up" "60 deg" build "$dir/platform.pcd" -o "$dir/out.pmap" --up 1,0,0
"$bin" build "$dir/platform.pcd" -o "$dir/u.pmap" --up 0,0,1 > "$dir/up.log"
check "--up is used and said" 'grep -q "^level .*(given)" "$dir/up.log"'
expect_error "output folder missing" "does not exist" build "$dir/platform.pcd" -o "$dir/no/dir/out.pmap"
# explain: joined places exit 0; a robot that takes neither the ramp (12 deg) nor the stair
# (28 deg) gets exit 2 and the reason; bad points are one-line errors.
out=$("$bin" explain "$dir/p.pmap" --from 2,5,0 --to 14,4,1.6); rc=$?
check "explain: ground and platform are joined" '[ $rc -eq 0 ] && printf "%s" "$out" | grep -q "are joined"'
"$bin" build "$dir/platform.pcd" -o "$dir/flat.pmap" -q --set robot.max_slope_deg=10
out=$("$bin" explain "$dir/flat.pmap" --from 2,5,0 --to 14,4,1.6); rc=$?
check "explain: a 10 deg robot is told the ramp is too steep (exit 2)" '[ $rc -eq 2 ] && printf "%s" "$out" | head -1 | grep -q "too steep"'
"$bin" explain "$dir/flat.pmap" --from 2,5,0 --to 14,4,1.6 --json > "$dir/e.json"
check "explain --json has the documented keys" 'for k in from_plane to_plane joined summary start_side goal_side pairs planes connection reason where gap_m; do grep -q "\"$k\"" "$dir/e.json" || exit 1; done && grep -q "\"joined\": false" "$dir/e.json"'
expect_error "explain: malformed point" "is not x,y,z" explain "$dir/p.pmap" --from 2,5 --to 14,4,1.6
expect_error "explain: point on no plane" "on no plane" explain "$dir/p.pmap" --from 2,5,0 --to 14,4,9
# The output over an input (also by another name) is refused before anything is written.
cp "$dir/platform.pcd" "$dir/keep.pcd"
sum_before=$(sha256sum < "$dir/keep.pcd")
err=$("$bin" build "$dir/keep.pcd" -o "$dir/keep.pcd" 2>&1 >/dev/null); rc=$?
check "output = input: refused" '[ $rc -ne 0 ] && printf "%s" "$err" | grep -q "refusing to overwrite an input cloud"'
err=$("$bin" build "$dir/keep.pcd" -o "$dir/./keep.pcd" -q 2>&1 >/dev/null); rc=$?
check "output = input by another path: refused" '[ $rc -ne 0 ]'
ln -sf "$dir/keep.pcd" "$dir/link.pmap"
err=$("$bin" build "$dir/keep.pcd" -o "$dir/link.pmap" -q 2>&1 >/dev/null); rc=$?
check "output = a symlink to the input: refused" '[ $rc -ne 0 ]'
check "the input is untouched" '[ "$(sha256sum < "$dir/keep.pcd")" = "$sum_before" ] && [ -z "$(ls "$dir" | grep "keep.pcd.tmp")" ]'
printf 'not a map' > "$dir/junk.pmap"
err=$("$bin" validate "$dir/junk.pmap" 2>&1); rc=$?
check "validate refuses junk" '[ $rc -ne 0 ] && printf "%s" "$err" | grep -q "not an HDF5 file"'
err=$("$bin" render "$dir/junk.pmap" -o "$dir/pics" 2>&1); rc=$?
check "render refuses a bad map, not a picture of garbage" '[ $rc -ne 0 ] && printf "%s" "$err" | grep -q "not an HDF5 file"'
echo "planemapc CLI: $fails failure(s)"
[ $fails -eq 0 ]
