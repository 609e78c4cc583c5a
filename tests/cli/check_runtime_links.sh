#!/usr/bin/env bash
# The runtime must never link PCL, CGAL, OpenCV (or VTK, FLANN, Qhull, which PCL brings).
# CGAL is header-only: its marker is the absence of any CGAL_ library (libgmp arrives via
# HDF5 -> curl -> gnutls and says nothing).
set -u
bin="$1"
libs=$(ldd "$bin") || { echo "ldd failed on $bin"; exit 1; }
if printf '%s\n' "$libs" | grep -Ei 'libpcl|cgal|opencv|vtk|flann|qhull'; then
  echo "FAIL: $bin links a compiler-only library"
  exit 1
fi
echo "ok: $bin links $(printf '%s\n' "$libs" | wc -l) libraries, none of PCL, CGAL, OpenCV, VTK, FLANN"
