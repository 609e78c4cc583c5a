#!/usr/bin/env bash
# planemap-scenes as a user meets it: outputs, determinism, and one-line errors with no files left.
set -u
bin="$1"
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
fails=0
check() { if eval "$2"; then echo "ok: $1"; else echo "FAIL: $1"; fails=$((fails + 1)); fi; }

"$bin" planes -o "$dir" --density 20 --seed 7 -q
check "writes pcd, ply and truth" '[ -s "$dir/planes.pcd" ] && [ -s "$dir/planes.ply" ] && [ -s "$dir/planes.truth.json" ]'
check "pcd header is binary" 'head -c 400 "$dir/planes.pcd" | grep -q "^DATA binary$"'
mkdir "$dir/again"
"$bin" planes -o "$dir/again" --density 20 --seed 7 -q
check "same seed, same bytes" 'cmp -s "$dir/planes.pcd" "$dir/again/planes.pcd" && cmp -s "$dir/planes.ply" "$dir/again/planes.ply" && cmp -s "$dir/planes.truth.json" "$dir/again/planes.truth.json"'
check "--list names the scenes" '"$bin" --list | grep -q multilayer'
check "--help documents options" '"$bin" --help | grep -q -- "--density"'
check "--queries prints name start goal per query" '"$bin" multilayer --queries | grep -q "^low_to_high [-0-9.e]*,[-0-9.e]*,[-0-9.e]*,[-0-9.e]* [-0-9.e]*,[-0-9.e]*,[-0-9.e]*,[-0-9.e]*$"'
check "--version prints the version" '"$bin" --version | grep -q "^planemap-scenes [0-9]"'
check "--version says it reads and writes no map, and the format planemapc writes" '"$bin" --version | grep -q "^map format: none read or written (the maps planemapc [0-9.]* writes are 1\.[0-9]*)$"'

expect_error() {  # name, expected text, args...
  local name="$1" text="$2"; shift 2
  local out; out=$(mktemp -d)
  err=$("$bin" "$@" -o "$out" 2>&1 >/dev/null); rc=$?
  check "$name: non-zero exit" '[ $rc -ne 0 ]'
  check "$name: one line" '[ $(printf "%s\n" "$err" | wc -l) -eq 1 ]'
  check "$name: names the cause ($text)" 'printf "%s" "$err" | grep -q -- "$text"'
  check "$name: no file left" '[ -z "$(ls -A "$out")" ]'
  rm -rf "$out"
}
expect_error "unknown scene" "unknown scene 'castle'" castle
expect_error "negative density, with a value to try" "density.*e.g. --density [0-9]" planes --density -5
expect_error "negative noise, with a value to try" "noise.*e.g. --noise-m [0-9]" planes --noise-m -0.1
printf 'name: bad\nslabs: [{name: a, polygon: [[0,0],[1,0]], z_m: 0}]\n' > "$dir/bad.yaml"
expect_error "bad scene file" "polygon" --scene-file "$dir/bad.yaml"
err=$("$bin" planes -o /nonexistent/dir 2>&1 >/dev/null); rc=$?
check "unwritable output: non-zero exit and message" '[ $rc -ne 0 ] && printf "%s" "$err" | grep -q "does not exist"'
chmod 555 "$dir/again"
if [ "$(id -u)" -ne 0 ]; then
  err=$("$bin" planes -o "$dir/again" 2>&1 >/dev/null); rc=$?
  check "read-only output folder refused" '[ $rc -ne 0 ]'
fi
[ $fails -eq 0 ]
