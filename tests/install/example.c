/*
 * example.c - a program built against an installed libgridtrace through
 * pkg-config, as a user of the library would build one (tests/integration/
 * test_install.sh builds and runs it). It uses the three parts the library
 * offers: the wire codec (a ray packet in, a COBS/CRC frame out and back),
 * the fixed-point kernels (a ray against a sphere in array units) and the
 * integer square root. It prints what it computed so the test can check it.
 */
#include <stdio.h>
#include <string.h>
#include <gridtrace/gt_frame.h>
#include <gridtrace/gt_geom.h>
#include <gridtrace/gt_isqrt.h>
#include <gridtrace/gt_wire.h>

static int packet_round_trip(void) {
  gt_ray_packet ray = {0};
  ray.kind = GT_RAY_PRIMARY;
  ray.depth = 1;
  ray.px = 17;
  ray.py = 42;
  ray.origin[0] = ray.origin[1] = ray.origin[2] = 32768;
  ray.dir[2] = 16384;
  ray.intensity[0] = ray.intensity[1] = ray.intensity[2] = 255;
  uint8_t bytes[GT_RAY_PACKET_BYTES], frame[64], back[64];
  if (gt_ray_encode(&ray, bytes) != GT_RAY_PACKET_BYTES)
    return -1;
  int n = gt_frame_encode(bytes, sizeof bytes, frame, sizeof frame);
  if (n <= 0)
    return -1;
  gt_frame_decoder d;
  gt_frame_decoder_init(&d, back, sizeof back);
  int got = 0;
  for (int i = 0; i < n && got <= 0; i++)
    got = gt_frame_feed(&d, frame[i]);
  gt_ray_packet again;
  if (got != GT_RAY_PACKET_BYTES || gt_ray_decode(back, (size_t)got, &again) != GT_OK)
    return -1;
  printf("packet %d bytes, frame %d bytes, pixel %u,%u\n", GT_RAY_PACKET_BYTES, n, again.px,
         again.py);
  return memcmp(&ray, &again, sizeof ray) == 0 ? 0 : -1;
}

static int sphere_hit(void) {
  /* a ray from the middle of the front face straight into the cube, and a
   * sphere of radius 8192 centred 32768 units further in: it is hit at
   * z = 32768 - 8192, t = 24576 array units */
  gt_ray r;
  memset(&r, 0, sizeof r);
  r.kind = GT_RAY_PRIMARY;
  r.depth = 1;
  r.origin[0] = r.origin[1] = 32768;
  r.origin[2] = 0;
  r.dir[2] = 16384;
  gt_surface s;
  memset(&s, 0, sizeof s);
  s.kind = GT_SURF_SPHERE;
  s.center[0] = s.center[1] = s.center[2] = 32768;
  s.radius = 8192;
  gt_tval t;
  if (!gt_hit_sphere(&r, &s, GT_T_EPS, &t))
    return -1;
  printf("sphere hit at t=%ld\n", (long)t);
  return 0;
}

int main(void) {
  if (packet_round_trip() != 0) {
    fprintf(stderr, "example: ray packet did not survive the frame round trip\n");
    return 1;
  }
  if (sphere_hit() != 0) {
    fprintf(stderr, "example: the ray missed the sphere\n");
    return 1;
  }
  printf("isqrt32(1000000)=%u\n", (unsigned)gt_isqrt32(1000000u));
  return 0;
}
