#!/usr/bin/env bash
# bench/sampling/pictures.sh - the sampling pictures of docs/sampling.md and
# the README, rendered on the simulated 10x10 array (the default):
#   docs/images/sampling-comb.png   Cook's comb at 16 samples per pixel:
#       one sample per pixel | the regular 4x4 grid | jittered 4x4 (box)
#   docs/images/sampling-fence.png  picket fences: one sample | regular 4x4 |
#       jittered 4x4, box | jittered 4x4, Mitchell-Netravali
#   docs/images/sampling-demo.png   the demo at 256x256, 16 jittered samples,
#       Mitchell-Netravali
#   docs/images/dof-demo.png        depth of field: the demo through a 200 mm
#       lens at f/0.4, focused on the mirror sphere | on the glass sphere
#       (16 samples, Mitchell-Netravali)
#   docs/images/fog-demo.png        Perlin's fog: the demo in clear air |
#       constant fog (scenes/fog.nff) | layered mist (scenes/mist.nff), 4 samples
#   docs/images/penumbra-demo.png   area lights: the demo's point lights |
#       a sphere and a panel (scenes/penumbra.nff), 16 samples
#   docs/images/gloss-demo.png      gloss and translucency: the demo | a
#       glossy floor and mirror sphere, a frosted pane (scenes/gloss.nff), 64 samples
#   docs/images/motion-demo.png     motion blur: scenes/motion.nff with its
#       'motion' lines taken out (every ball where it is when the shutter
#       opens) | as it is (16 samples)
set -eu
cd "$(dirname "$0")/../.."
make -s all >/dev/null
GT=build/gridtrace
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
python3 scenes/gen_comb.py scenes/comb.nff
python3 scenes/gen_comb.py --fence scenes/fence.nff
r() { $GT render "$1" -o "$T/$2.png" --quiet --array 10x10 "${@:3}"; }
r scenes/comb.nff c1
r scenes/comb.nff c16r --samples 16 --sampler regular
r scenes/comb.nff c16j --samples 16 --sampler jittered
python3 bench/sampling/pngs.py montage docs/images/sampling-comb.png 4 "$T/c1.png" "$T/c16r.png" \
  "$T/c16j.png"
r scenes/fence.nff f1
r scenes/fence.nff f16r --samples 16 --sampler regular
r scenes/fence.nff f16j --samples 16
r scenes/fence.nff f16m --samples 16 --filter mitchell
python3 bench/sampling/pngs.py montage docs/images/sampling-fence.png 3 "$T/f1.png" "$T/f16r.png" \
  "$T/f16j.png" "$T/f16m.png"
$GT render scenes/demo.nff -o docs/images/sampling-demo.png --quiet --size 256x256 --samples 16 \
  --filter mitchell
r scenes/demo.nff d_near --size 192x192 --samples 16 --filter mitchell --aperture 0.4 \
  --focal-length 200 --focus 6.2
r scenes/demo.nff d_far --size 192x192 --samples 16 --filter mitchell --aperture 0.4 \
  --focal-length 200 --focus 8.7
python3 bench/sampling/pngs.py montage docs/images/dof-demo.png 2 "$T/d_near.png" "$T/d_far.png"
r scenes/demo.nff g_clear --size 192x192 --samples 4
r scenes/fog.nff g_fog --size 192x192 --samples 4
r scenes/mist.nff g_mist --size 192x192 --samples 4
python3 bench/sampling/pngs.py montage docs/images/fog-demo.png 2 "$T/g_clear.png" "$T/g_fog.png" \
  "$T/g_mist.png"
r scenes/demo.nff a_point --size 192x192 --samples 16
r scenes/penumbra.nff a_area --size 192x192 --samples 16
python3 bench/sampling/pngs.py montage docs/images/penumbra-demo.png 2 "$T/a_point.png" \
  "$T/a_area.png"
r scenes/gloss.nff l_gloss --size 192x192 --samples 64
python3 bench/sampling/pngs.py montage docs/images/gloss-demo.png 2 "$T/a_point.png" \
  "$T/l_gloss.png"
sed '/^motion/d' scenes/motion.nff >"$T/still.nff"
r "$T/still.nff" m_still --size 192x192 --samples 16
r scenes/motion.nff m_moving --size 192x192 --samples 16
python3 bench/sampling/pngs.py montage docs/images/motion-demo.png 2 "$T/m_still.png" \
  "$T/m_moving.png"
