/* Pixel ownership (gt_pixel_home / gt_tile_start): every pixel has exactly
 * one home node, tiles partition the image, and the home of a pixel is the
 * node whose slice of the front face holds the pixel's centre. */
#include "gt_geom.h"
#include "gt_test.h"

static void test_tiles_partition_image(void) {
  for (unsigned n = 1; n < 600; n++)
    for (unsigned c = 1; c <= 255; c++) {
      GT_CHECK(gt_tile_start(0, n, c) == 0 && gt_tile_start(c, n, c) == n, "ends n=%u c=%u", n, c);
      for (unsigned k = 0; k < c; k++)
        GT_CHECK(gt_tile_start(k, n, c) <= gt_tile_start(k + 1, n, c), "order n=%u c=%u", n, c);
      for (unsigned p = 0; p < n; p++) {
        unsigned h = gt_pixel_home(p, n, c);
        GT_CHECK(h < c && gt_tile_start(h, n, c) <= p && p < gt_tile_start(h + 1, n, c),
                 "pixel %u of %u, %u cells: home %u", p, n, c, h);
      }
    }
}

static void test_home_holds_centre(void) {
  for (unsigned n = 1; n < 300; n++)
    for (unsigned c = 1; c <= 100; c++)
      for (unsigned p = 0; p < n; p++) {
        double centre = (p + 0.5) / n; /* on the front face, 0..1 */
        unsigned h = gt_pixel_home(p, n, c);
        GT_CHECK(centre >= (double)h / c && centre < (double)(h + 1) / c,
                 "pixel %u of %u: centre %.6f not in slice %u of %u", p, n, centre, h, c);
      }
}

/* The node finds a return's next hop (firmware/gt_node.c, return_hop) by
 * comparing the packet's pixel, or subpixel q of k per pixel, with its own
 * tile's bounds instead of dividing for the home: q < T0 k means the home
 * lies below this node on the axis, q >= T1 k above it. The same answer as
 * the home's coordinate against the node's, for every node of the axis. */
static void test_hop_by_tile_bounds(void) {
  static const unsigned ks[] = {1, 2, 3, 4, 7, 32};
  for (unsigned n = 1; n < 200; n++)
    for (unsigned c = 1; c <= 40; c++)
      for (unsigned x = 0; x < c; x++) {
        unsigned t0 = gt_tile_start(x, n, c), t1 = gt_tile_start(x + 1, n, c);
        for (unsigned ki = 0; ki < sizeof ks / sizeof ks[0]; ki++) {
          unsigned k = ks[ki];
          for (unsigned q = 0; q < n * k; q++) {
            unsigned h = gt_pixel_home(q / k, n, c);
            int want = h < x ? -1 : h > x ? 1 : 0;
            int got = q < t0 * k ? -1 : q >= t1 * k ? 1 : 0;
            GT_CHECK(got == want, "subpixel %u (k %u) of %u, node %u of %u: %d, home says %d", q, k,
                     n, x, c, got, want);
          }
        }
      }
}

int main(void) {
  GT_RUN(test_tiles_partition_image);
  GT_RUN(test_hop_by_tile_bounds);
  GT_RUN(test_home_holds_centre);
  GT_TEST_EXIT();
}
