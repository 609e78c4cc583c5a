#!/usr/bin/env bash
# The include rules of docs/architecture.md, checked on the sources:
# - libsodium is included by crypto/src alone (planemap::crypto, docs/signing.md);
# - common/ includes the C++ and POSIX headers, Eigen, HDF5, its own headers and, in its
#   sources only, planemap::crypto's: no PCL, CGAL, OpenCV, YAML, JSON;
# - the runtime library includes no compiler header (its link line: check_runtime_links.sh).
set -u
src="$1"
fails=0
say_fail() { echo "FAIL: $1"; fails=$((fails + 1)); }

hits=$(grep -rlE '#include *[<"]sodium' "$src"/common "$src"/compiler "$src"/runtime/src "$src"/runtime/include \
         "$src"/runtime/tools "$src"/runtime/python "$src"/maps "$src"/tests "$src"/crypto/include 2>/dev/null)
[ -z "$hits" ] || say_fail "sodium.h outside crypto/src: $hits"

hits=$(grep -rhoE '#include *<[^>]+>' "$src"/common | sed -E 's/#include *<([^>]+)>/\1/' | sort -u |
       grep -vE '^(Eigen/.*|hdf5\.h|H5Cpp\.h|fcntl\.h|unistd\.h|signal\.h|sys/(types|stat)\.h|[a-z_]+)$')
[ -z "$hits" ] || say_fail "common/ includes a library beyond Eigen and HDF5: $hits"

hits=$(grep -rlE '#include *"planemap/crypto/' "$src"/common/include 2>/dev/null)
[ -z "$hits" ] || say_fail "a public header of common includes planemap::crypto (it is linked privately): $hits"

hits=$(grep -rlE '#include *"planemap/compiler/|pcl/|CGAL/|opencv2/' "$src"/runtime/src "$src"/runtime/include 2>/dev/null)
[ -z "$hits" ] || say_fail "the runtime library includes compiler code: $hits"

[ $fails -eq 0 ] && echo "ok: libsodium only in crypto/src; common includes Eigen, HDF5 and planemap::crypto (privately); the runtime no compiler header"
[ $fails -eq 0 ]
