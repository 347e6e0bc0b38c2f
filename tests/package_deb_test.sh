#!/bin/sh
# ctest's package_deb: cpack builds the .deb from the build folder BUILD; unpacked anywhere, its
# blobcast prints the project's version, finds its modules (lib/blobcast) and renders PNG and,
# through the OpenEXR and OpenImageIO modules, EXR and TIFF.
set -eu
build=$1 source=$2 version=$3
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
(cd "$build" && cpack -G DEB -B "$work/pkg" >"$work/cpack.log" 2>&1) || { cat "$work/cpack.log"; exit 1; }
deb=$(ls "$work"/pkg/*.deb)
case $deb in *"blobcast_${version}_"*) ;; *) echo "package_deb: $deb is not version $version"; exit 1;; esac
dpkg-deb -I "$deb" | grep -q "Depends:.*libopencl" || { echo "package_deb: no OpenCL dependency"; dpkg-deb -I "$deb"; exit 1; }
dpkg-deb -x "$deb" "$work/root"
for f in usr/bin/blobcast usr/lib/blobcast/blobcast-fit.so usr/lib/blobcast/blobcast-oiio.so usr/lib/blobcast/blobcast-exr.so \
         usr/share/doc/blobcast/README.md usr/share/doc/blobcast/scene-format.md; do
  [ -f "$work/root/$f" ] || { echo "package_deb: $f is missing"; exit 1; }
done
if dpkg-deb -c "$deb" | grep -q "_blobcast"; then echo "package_deb: the Python module is in the .deb"; exit 1; fi
[ "$("$work/root/usr/bin/blobcast" --version)" = "blobcast $version" ] || { echo "package_deb: wrong --version"; exit 1; }
"$work/root/usr/bin/blobcast" render "$source/data/default.json" --width 24 --height 24 -o "$work/a.png" -o "$work/a.tif" -o "$work/a.exr" >/dev/null
[ -s "$work/a.png" ] && [ -s "$work/a.tif" ] && [ -s "$work/a.exr" ] || { echo "package_deb: the installed blobcast wrote nothing"; exit 1; }
"$work/root/usr/bin/blobcast" fit --help >/dev/null
echo "package_deb: $(basename "$deb") installs and renders"
