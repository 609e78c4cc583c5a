#!/usr/bin/env bash
# planemapc batch as a CI job meets it: a manifest of two small scenes and a broken scan
# compiled once, then kept; the broken scan fails alone; storey checks; shards that partition
# the entries and merge back; JUnit that parses; one-line errors before anything is compiled.
set -u
bin="$1"; scenes="$2"
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
fails=0
check() { if eval "$2"; then echo "ok: $1"; else echo "FAIL: $1"; fails=$((fails + 1)); fi; }
# js FILE EXPR: EXPR evaluated on the JSON summary d, e.g. js s.json 'd["counts"]["compiled"]'.
js() { python3 -c 'import json, sys; d = json.load(open(sys.argv[1])); print(eval(sys.argv[2], {"d": d}))' "$1" "$2"; }
names() { js "$1" '" ".join(sorted(e["name"] for e in d["entries"]))'; }
# junit_ok FILE CASES FAILURES: well-formed XML, CASES test cases each with a time, FAILURES failures.
junit_ok() {
  python3 - "$@" <<'EOF'
import sys, xml.dom.minidom
doc = xml.dom.minidom.parse(sys.argv[1])
cases = doc.getElementsByTagName("testcase")
assert len(cases) == int(sys.argv[2]), len(cases)
for c in cases:
    assert c.getAttribute("name") and float(c.getAttribute("time")) >= 0
failures = doc.getElementsByTagName("failure")
assert len(failures) == int(sys.argv[3]), len(failures)
assert all(f.getAttribute("message") for f in failures)
EOF
}
cd "$dir" || exit 1

mkdir scans
"$scenes" platform -o scans --density 100 -q
"$scenes" planes -o scans --density 100 -q
head -c 5000 scans/platform.pcd > scans/broken.pcd
cat > ci.yaml <<'EOF'
output_dir: maps
checks: [storey 0 reaches storey 1]
entries:
  - name: platform
    input: scans/platform.pcd
  - name: planes
    input: scans/planes.pcd
  - name: broken
    input: scans/broken.pcd
EOF

"$bin" batch "$dir/ci.yaml" -j 2 --json run1.json --junit run1.xml > run1.log; rc=$?
check "first run: exit 3 (an entry got no map)" '[ $rc -eq 3 ]'
check "first run: two compiled, one failed" '[ "$(js run1.json "d[\"counts\"][\"compiled\"], d[\"counts\"][\"failed\"]")" = "(2, 1)" ]'
check "the failed entry names its cause" '[ "$(js run1.json "[e[\"error\"] for e in d[\"entries\"] if e[\"name\"] == \"broken\"][0]")" != "" ] && grep -q "truncated" run1.json'
check "the other entries still compiled" '[ -s maps/platform.pmap ] && [ -s maps/planes.pmap ] && "$bin" validate maps/planes.pmap > /dev/null'
check "no map and no temporary file for the failed entry" '[ ! -e maps/broken.pmap ] && [ -z "$(ls maps | grep -v "\.pmap$")" ]'
check "checks passed on the compiled maps" '[ "$(js run1.json "d[\"counts\"][\"checks_failed\"]")" = 0 ] && grep -q "plane [0-9]* to plane [0-9]*" run1.json'
check "a line per entry as it finishes" '[ $(grep -c "^\[[0-9]/3\] " run1.log) -eq 3 ] && grep -q "^\[[0-9]/3\] FAILED  *broken: .*truncated" run1.log'
check "JUnit: well-formed, 3 test cases, 1 failure" 'junit_ok run1.xml 3 1'
"$bin" build scans/platform.pcd -o built.pmap -q
check "a map compiled -j 2 is the bytes planemapc build writes" 'cmp -s built.pmap maps/platform.pmap'
check "JUnit: the failure carries the cause" 'grep -q "<failure type=\"compile\" message=\"[^\"]*truncated" run1.xml'

sum_before=$(cat maps/*.pmap | sha256sum)
touch scans/platform.pcd  # a newer file with the same bytes
"$bin" batch "$dir/ci.yaml" -j 2 --json run2.json --junit run2.xml > run2.log; rc=$?
check "second run: compiles nothing, the maps are up to date" '[ "$(js run2.json "d[\"counts\"][\"compiled\"], d[\"counts\"][\"up_to_date\"]")" = "(0, 2)" ]'
check "second run: the broken entry fails again (exit 3)" '[ $rc -eq 3 ] && [ "$(js run2.json "d[\"counts\"][\"failed\"]")" = 1 ]'
check "second run: the maps are untouched" '[ "$(cat maps/*.pmap | sha256sum)" = "$sum_before" ]'
check "second run: checks evaluated on the kept maps" '[ "$(js run2.json "sum(len(e[\"checks\"]) for e in d[\"entries\"])")" = 2 ]'

grep -v "broken" ci.yaml > ok.yaml
"$bin" batch ok.yaml --json ok.json --junit ok.xml > ok.log; rc=$?
check "every map there and every check passed: exit 0" '[ $rc -eq 0 ] && junit_ok ok.xml 2 0'
out=$("$bin" batch ok.yaml --json q.json --junit q.xml -q); rc=$?
check "--quiet prints nothing on success" '[ $rc -eq 0 ] && [ -z "$out" ]'
"$bin" batch ok.yaml --check "storey 0 reaches storey 5" --json c.json --junit c.xml > c.log; rc=$?
check "a check naming a storey the map lacks fails: exit 2" '[ $rc -eq 2 ] && grep -q "the map has 2 storeys" c.json && junit_ok c.xml 2 2'
check "... and the maps were kept" '[ "$(js c.json "d[\"counts\"][\"up_to_date\"]")" = 2 ]'
sum_before=$(cat ok.yaml maps/*.pmap | sha256sum)
err=$("$bin" batch ok.yaml --json ok.yaml --junit o2.xml 2>&1); rc=$?
check "a summary over the manifest is refused (exit 1), naming it" '[ $rc -eq 1 ] && echo "$err" | grep -q "ok.yaml"'
err=$("$bin" batch ok.yaml --json j2.json --junit maps/planes.pmap 2>&1); rc=$?
check "a summary over an entry's map is refused (exit 1), naming the entry" '[ $rc -eq 1 ] && echo "$err" | grep -q "entry .planes."'
check "... and nothing was overwritten" '[ "$(cat ok.yaml maps/*.pmap | sha256sum)" = "$sum_before" ] && [ ! -e o2.xml ] && [ ! -e j2.json ]'
err=$("$bin" batch ok.yaml --json h.json --junit h.xml --set grid.resolutoin_m=0.2 2>&1); rc=$?
check "a misspelt --set names the key meant and a value to try (exit 1)" '[ $rc -eq 1 ] && echo "$err" | grep -q "did you mean .grid.resolution_m.? e.g. --set grid.resolution_m="'
# A robot that climbs no more than 10 deg takes neither the platform's ramp nor its stair.
cat > steep.yaml <<'EOF'
output_dir: steep
set: [robot.max_slope_deg=10]
entries:
  - {name: platform, input: scans/platform.pcd, checks: [storey 0 reaches storey 1]}
EOF
"$bin" batch steep.yaml --json steep.json --junit steep.xml > steep.log; rc=$?
check "a storey the graph no longer reaches fails its check: exit 2" '[ $rc -eq 2 ] && grep -q "CHECK FAILED platform: .*does not reach storey 1" steep.log'
check "... the JUnit failure is a check failure" 'junit_ok steep.xml 1 1 && grep -q "<failure type=\"check\" message=\"check &apos;storey 0 reaches storey 1&apos; failed" steep.xml'
"$bin" batch steep.yaml --set robot.max_slope_deg=30 --json steep2.json --junit steep2.xml > /dev/null; rc=$?
check "another config recompiles (--set wins over the manifest's)" '[ $rc -eq 0 ] && [ "$(js steep2.json "d[\"entries\"][0][\"reason\"]")" = "the config changed" ]'

# Shards: every entry in exactly one, merged back into the whole.
"$bin" batch ci.yaml --shard 1/2 --json s1.json --junit s1.xml > /dev/null; rc1=$?
"$bin" batch ci.yaml --shard 2/2 --json s2.json --junit s2.xml > /dev/null; rc2=$?
both=$( (names s1.json; names s2.json) | tr " " "\n" | sort)
check "shards 1/2 and 2/2 partition the entries: each entry in one" '[ -n "$both" ] && [ "$(printf "%s\n" "$both" | tr "\n" " ")" = "$(names run1.json) " ] && [ -z "$(printf "%s\n" "$both" | uniq -d)" ]'
check "shards: the sorted entries in turn (broken, platform | planes)" '[ "$(names s1.json)" = "broken platform" ] && [ "$(names s2.json)" = "planes" ]'
check "shards: each exit code its own (3: broken is in 1/2; 0)" '[ $rc1 -eq 3 ] && [ $rc2 -eq 0 ]'
"$bin" batch merge s1.json s2.json --json merged.json --junit merged.xml > merge.log; rc=$?
check "merge: the same entries as the whole batch, the whole's exit code" '[ $rc -eq 3 ] && [ "$(names merged.json)" = "$(names run1.json)" ] && junit_ok merged.xml 3 1'
err=$("$bin" batch merge s1.json --json m1.json --junit m1.xml 2>&1 >/dev/null); rc=$?
check "merge: a missing shard is refused" '[ $rc -eq 1 ] && printf "%s" "$err" | grep -q "shard 2/2 is missing"'
err=$("$bin" batch merge s1.json s2.json --json s1.json 2>&1 >/dev/null); rc=$?
check "merge: refuses to overwrite a shard summary" '[ $rc -eq 1 ] && printf "%s" "$err" | grep -q "is the summary .*s1.json.* to merge: refusing to overwrite it"'

# A folder of scans: an entry per scan, named by its stem.
err=$("$bin" batch scans -o maps 2>&1 >/dev/null); rc=$?
check "folder: two scans of one name (platform.pcd, platform.ply) are refused" '[ $rc -eq 1 ] && printf "%s" "$err" | grep -q "two entries are named"'
rm scans/*.ply
"$bin" batch scans -o maps --json f.json --junit f.xml > /dev/null; rc=$?
check "folder: the manifest's maps are up to date" '[ $rc -eq 3 ] && [ "$(js f.json "d[\"counts\"][\"up_to_date\"]")" = 2 ] && [ "$(names f.json)" = "broken planes platform" ]'

expect_error() {  # name, expected text, args...
  local name="$1" text="$2"; shift 2
  rm -f e.json e.xml
  err=$("$bin" "$@" --json e.json --junit e.xml 2>&1 >/dev/null); rc=$?
  check "$name: exit 1" '[ $rc -eq 1 ]'
  check "$name: one line" '[ $(printf "%s\n" "$err" | wc -l) -eq 1 ]'
  check "$name: names the cause ($text)" 'printf "%s" "$err" | grep -q -- "$text"'
  check "$name: no summary written" '[ ! -e e.json ] && [ ! -e e.xml ]'
}
printf 'entries:\n  - {name: a, input: a.pcd, ouput: a.pmap}\n' > typo.yaml
expect_error "unknown manifest key" "typo.yaml: entry 1 has an unknown key 'ouput'" batch typo.yaml
expect_error "missing manifest" "cannot read 'nope.yaml'" batch nope.yaml
expect_error "bad shard" "--shard '3/2' is not I/N" batch ci.yaml --shard 3/2
expect_error "misspelt check" "check 'storey zero reaches storey 1' is not" batch ok.yaml --check "storey zero reaches storey 1"
expect_error "bad --set" "grid.resolution_mm" batch ok.yaml --set grid.resolution_mm=1 --output-dir never
check "batch --help" '"$bin" batch --help | grep -q -- "--shard"'
check "batch merge --help" '"$bin" batch merge --help | grep -qi usage'
check "batch --version" '"$bin" batch --version | grep -q "^planemapc [0-9]"'
[ $fails -eq 0 ]
