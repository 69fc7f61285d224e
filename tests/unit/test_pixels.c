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

int main(void) {
  GT_RUN(test_tiles_partition_image);
  GT_RUN(test_home_holds_centre);
  GT_TEST_EXIT();
}
