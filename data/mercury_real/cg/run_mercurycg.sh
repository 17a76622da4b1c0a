#!/bin/sh
# MercuryCG on the real 3D MercuryDPM fixture, as kept in this folder (see data/README.md).
# Usage: run_mercurycg.sh /path/to/MercuryCG15   (run from data/mercury_real/cg)
set -e
CG=$1
work=$(mktemp -d)
cp ../spheres_3d/packing.data ../spheres_3d/packing.fstat "$work"
cd "$work"
grid="-x 1.75 4.25 -y 1.75 4.25 -z -0.5 7.5 -hx 0.25 -hy 0.25 -hz 1"
"$CG" packing -coordinates XYZ -function Gauss -w 0.25 $grid -o spheres_3d_gauss.stat
"$CG" packing -coordinates XYZ -function Lucy -w 0.5 $grid -o spheres_3d_lucy.stat
cd - > /dev/null
for f in spheres_3d_gauss spheres_3d_lucy; do gzip -9 -n -c "$work/$f.stat" > "$f.stat.gz"; done
rm -r "$work"
