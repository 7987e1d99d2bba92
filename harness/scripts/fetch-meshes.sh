#!/usr/bin/env bash
# Fetch the larger real meshes from Debian packages, without installing the packages:
#
#   glmark2-data   usr/share/glmark2/models/bunny.obj          (34,835 vertices, 69,666 triangles)
#   libcgal-demo   usr/share/doc/libcgal-dev/data.tar.gz
#                    -> data/meshes/armadillo.off              (26,002 vertices, 52,000 triangles)
#
# `apt-get download` fetches the .deb into a temporary folder, `dpkg-deb -x` unpacks it
# there, and the meshes are copied to out/meshes/ (git-ignored; never commit them). The
# package versions are printed so that they can be recorded in the README.
#
# Usage: harness/scripts/fetch-meshes.sh [OUT_DIR]   (default: <repo>/out/meshes)
# Needs apt-get (run `apt-get update` once first if the package lists are empty).
set -euo pipefail

repo="$(cd "$(dirname "$0")/../.." && pwd)"
out="${1:-$repo/out/meshes}"
mkdir -p "$out"
out="$(cd "$out" && pwd)"

tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
cd "$tmp"
# apt-get download runs its fetch as the unprivileged `_apt` user where one exists.
chmod 777 "$tmp"

fetch() { # package name -> path of the downloaded .deb
    apt-get download -q "$1" >&2
    ls "$tmp"/"$1"_*.deb
}

glmark_deb="$(fetch glmark2-data)"
dpkg-deb -x "$glmark_deb" "$tmp/glmark2"
cp "$tmp/glmark2/usr/share/glmark2/models/bunny.obj" "$out/bunny.obj"

cgal_deb="$(fetch libcgal-demo)"
dpkg-deb -x "$cgal_deb" "$tmp/cgal"
tar -xzf "$tmp/cgal/usr/share/doc/libcgal-dev/data.tar.gz" -C "$tmp/cgal" data/meshes/armadillo.off
cp "$tmp/cgal/data/meshes/armadillo.off" "$out/armadillo.off"

echo "glmark2-data $(dpkg-deb -f "$glmark_deb" Version): $out/bunny.obj"
echo "libcgal-demo $(dpkg-deb -f "$cgal_deb" Version): $out/armadillo.off"
