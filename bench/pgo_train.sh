#!/usr/bin/env bash
# The training run of the profile-guided host build (Makefile, PGO=1):
#   bench/pgo_train.sh GRIDTRACE GRIDTRACE-REFERENCE
# renders, with the instrumented programs, small frames of what the
# benchmarks and users run: the 10x10 in-process array, one
# node, a cubic array, the 68000 clock with statistics, supersampling, a
# triangle field seen obliquely (octree, fan tests), smooth patches, cones
# and spheres (a scene written here, after SPD rings), and the double
# reference build. Only scenes of this repository (CI has no SPD files).
# gcc then lays the code out for the paths these take (measured in
# docs/architecture.md, "The host's faster forms"). It changes no result:
# the same C, the same arithmetic (no -ffast-math), and the tests run on the
# optimised build. One thread, so the counts are the same every time.
set -eu
GT=$1
REF=$2
cd "$(dirname "$0")/.."
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
q="--quiet --max-depth 5 --threads 1"
python3 scenes/gen_heightfield.py 8000 "$T/field.nff" oblique
python3 scenes/gen_patch_sphere.py pp 3 "$T/patches.nff"
{
  echo "v"
  echo "from 0 -6 3"
  echo "at 0 0 0"
  echo "up 0 0 1"
  echo "angle 40"
  echo "hither 0.1"
  echo "resolution 64 64"
  echo "b 0.1 0.1 0.2"
  echo "l 4 -4 6"
  echo "l -4 -3 5"
  echo "f 0.8 0.3 0.2 0.7 0.3 20 0 0"
  for k in -2 -1 0 1 2; do echo "c $k 0 -1 0.3 $k 0 1 0.1"; done
  echo "f 0.9 0.9 0.9 0.1 0.5 30 0.6 1.5"
  for k in -2 -1 0 1 2; do echo "s $k 1.5 0 0.4"; done
  echo "f 0.5 0.5 0.5 0.8 0 1 0 0"
  printf 'p 4\n-8 -8 -1\n8 -8 -1\n8 8 -1\n-8 8 -1\n'
} >"$T/cones.nff"
big="--node-ram 67108864"
$GT render scenes/demo.nff -o "$T/a.png" --array 10x10 --size 128x128 $q
$GT render scenes/demo.nff -o "$T/a.png" --array 1x1 --size 96x96 $big $q
$GT render scenes/demo.nff -o "$T/a.png" --array 4x4x4 --size 48x48 $q
$GT render scenes/demo.nff -o "$T/a.png" --array 3x3 --size 48x48 --timing 68000 --stats "$T/s.json" $q
$GT render scenes/demo.nff -o "$T/a.png" --array 3x3 --size 32x32 --samples 4 $q
$GT render "$T/field.nff" -o "$T/a.png" --array 1x1 --size 128x128 $big $q
$GT render "$T/field.nff" -o "$T/a.png" --array 4x4 --size 64x64 $big $q
$GT render "$T/patches.nff" -o "$T/a.png" --array 3x3 --size 64x64 $q
$GT render "$T/cones.nff" -o "$T/a.png" --array 1x1 --size 64x64 $big $q
$GT render "$T/cones.nff" -o "$T/a.png" --array 10x10 --size 64x64 $q
$REF render scenes/demo.nff -o "$T/a.png" --array 1x1 --size 96x96 $big $q
$REF render scenes/demo.nff -o "$T/a.png" --array 10x10 --size 64x64 $q
$REF render "$T/field.nff" -o "$T/a.png" --array 1x1 --size 64x64 $big $q
$REF render "$T/cones.nff" -o "$T/a.png" --array 3x3 --size 48x48 $q
