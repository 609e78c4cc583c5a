#!/usr/bin/env bash
# The runtime carries its own Ipopt 3.14 (runtime/third_party/ipopt), linked in statically:
# it must not load any shared libipopt (Debian's 3.11 is libipopt.so.1), and it must not
# export Ipopt's own classes (they stay inside, so a user's Ipopt cannot clash with them).
set -u
lib="$1"
libs=$(ldd "$lib") || { echo "ldd failed on $lib"; exit 1; }
if printf '%s\n' "$libs" | grep -E 'libipopt'; then
  echo "FAIL: $lib loads a shared Ipopt"
  exit 1
fi
exported=$(nm -DC --defined-only "$lib" | grep -cE ' T Ipopt::(IpoptApplication|IpoptAlgorithm|TNLPAdapter)::')
if [[ "$exported" -ne 0 ]]; then
  echo "FAIL: $lib exports $exported of Ipopt's functions"
  exit 1
fi
echo "ok: $lib loads no shared Ipopt and exports none of its functions"
