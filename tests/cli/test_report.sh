#!/usr/bin/env bash
# planemapc report: one self-contained HTML file; in headless Chromium it loads without a
# console error and its canvas is drawn, not blank; a screenshot is kept. Bad inputs give one
# line and no file. Exit 77 (skipped) when Chromium is not installed.
set -u
planemapc="$1"; plan="$2"; scenes="$3"; shot="$4"
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
fails=0
check() { if eval "$2"; then echo "ok: $1"; else echo "FAIL: $1"; fails=$((fails + 1)); fi; }

"$scenes" platform -o "$dir" --density 150 -q
"$planemapc" build "$dir/platform.pcd" -o "$dir/p.pmap" -q --stats "$dir/stats.json"
check "build --stats writes the stage timings" 'grep -q "\"stages\"" "$dir/stats.json" && grep -q "\"preanalyse\"" "$dir/stats.json"'
"$plan" "$dir/p.pmap" --start 27,10,0,3.14159 --goal 14,4,1.6,1.5708 -o "$dir/t.json" > /dev/null
"$planemapc" report "$dir/p.pmap" --trajectory "$dir/t.json" --cloud "$dir/platform.pcd" --stats "$dir/stats.json" -o "$dir/r.html" > /dev/null; rc=$?
check "report writes one HTML file" '[ $rc -eq 0 ] && [ -s "$dir/r.html" ]'
check "self-contained: no script, link or image loaded from anywhere" '! grep -Eq "<(script|link|img)[^>]+(src|href)=" "$dir/r.html"'
check "three.js is inlined" 'grep -q "three.js r147" "$dir/r.html" && grep -q "OrbitControls" "$dir/r.html"'
check "has the summary, the stage timings and the speed profile" 'grep -q "<h2>Planes</h2>" "$dir/r.html" && grep -q "preanalyse" "$dir/r.html" && grep -q "id=\"speed\"" "$dir/r.html"'
check "report --help" '"$planemapc" report --help | grep -qi usage'

expect_error() {  # name, text, args...
  local name="$1" text="$2"; shift 2
  rm -f "$dir/bad.html"
  err=$("$planemapc" report "$@" -o "$dir/bad.html" 2>&1 >/dev/null); rc=$?
  check "$name: non-zero exit, one line naming the cause, no file" '[ $rc -ne 0 ] && [ $(printf "%s\n" "$err" | wc -l) -eq 1 ] && printf "%s" "$err" | grep -q -- "$text" && [ ! -e "$dir/bad.html" ]'
}
expect_error "missing map" "no such file" "$dir/none.pmap"
printf '{"samples": [{"t": 0, "plane": 9, "x": 0, "y": 0, "z": 0, "yaw": 0, "v": 0, "omega": 0}, {"t": 1, "plane": 0, "x": 0, "y": 0, "z": 0, "yaw": 0, "v": 0, "omega": 0}]}' > "$dir/bad.json"
expect_error "trajectory on a missing plane" "plane 9" "$dir/p.pmap" --trajectory "$dir/bad.json"
echo "not json" > "$dir/bad_stats.json"
expect_error "stats that are not JSON" "not JSON" "$dir/p.pmap" --stats "$dir/bad_stats.json"

browser=$(command -v chromium || command -v chromium-browser || true)
if [ -z "$browser" ]; then
  echo "SKIPPED the browser checks: chromium is not installed (scripts/setup-deps --with-browser installs it)"
  [ $fails -eq 0 ] && exit 77 || exit 1
fi
flags=(--headless --no-sandbox --disable-gpu --use-gl=angle --use-angle=swiftshader --enable-unsafe-swiftshader
       --window-size=1400,900 --virtual-time-budget=15000 --user-data-dir="$dir/chromium")
"$browser" "${flags[@]}" --dump-dom "file://$dir/r.html" > "$dir/dom.html" 2> "$dir/chromium.log"
body=$(grep -o '<body[^>]*>' "$dir/dom.html" | head -1)
echo "body after load: $body"
check "the page ran to the end (the self-check wrote its figures)" 'printf "%s" "$body" | grep -q "data-painted="'
check "no console error" 'printf "%s" "$body" | grep -q "data-errors=\"0\""'
painted=$(printf "%s" "$body" | sed -n 's/.*data-painted="\([0-9]*\)".*/\1/p')
check "the canvas is drawn, not blank ($painted sampled pixels painted)" '[ "${painted:-0}" -gt 5000 ]'
"$browser" "${flags[@]}" --screenshot="$shot" "file://$dir/r.html" > /dev/null 2>&1
check "a screenshot is written ($shot)" '[ $(stat -c %s "$shot" 2>/dev/null || echo 0) -gt 20000 ]'

[ $fails -eq 0 ] && echo "all report checks passed" || { echo "$fails report checks failed"; exit 1; }
