/*
 * pngdiff - compare the pixels of two 8-bit RGB PNG files.
 *   pngdiff A.png B.png [DIFF.png]
 *                         prints "differing=N max=M psnr=P" and exits 0 if
 *                         the pixels are identical, 1 if they differ,
 *                         2 on unreadable input or different sizes.
 */
#include <math.h>
#include <png.h>
#include <stdio.h>
#include <stdlib.h>

static unsigned char *load(const char *path, unsigned *w, unsigned *h) {
  png_image img = {0};
  img.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&img, path)) {
    fprintf(stderr, "pngdiff: %s: %s\n", path, img.message);
    return NULL;
  }
  img.format = PNG_FORMAT_RGB;
  unsigned char *buf = malloc(PNG_IMAGE_SIZE(img));
  if (!buf || !png_image_finish_read(&img, NULL, buf, 0, NULL)) {
    fprintf(stderr, "pngdiff: %s: %s\n", path, img.message);
    free(buf);
    return NULL;
  }
  *w = img.width;
  *h = img.height;
  return buf;
}

int main(int argc, char **argv) {
  unsigned w1, h1, w2, h2;
  if (argc != 3 && argc != 4) {
    fprintf(stderr, "usage: pngdiff A.png B.png [DIFF.png]\n");
    return 2;
  }
  unsigned char *a = load(argv[1], &w1, &h1), *b = load(argv[2], &w2, &h2);
  if (!a || !b)
    return 2;
  if (w1 != w2 || h1 != h2) {
    fprintf(stderr, "pngdiff: sizes differ: %ux%u vs %ux%u\n", w1, h1, w2, h2);
    return 2;
  }
  size_t n = (size_t)w1 * h1 * 3, differing = 0;
  int maxd = 0;
  double se = 0;
  for (size_t i = 0; i < n; i++) {
    int d = abs(a[i] - b[i]);
    if (d) {
      differing++;
      if (d > maxd)
        maxd = d;
      se += (double)d * d;
    }
  }
  if (argc == 4) { /* amplified absolute difference, for a look */
    png_image img = {0};
    img.version = PNG_IMAGE_VERSION;
    img.width = w1;
    img.height = h1;
    img.format = PNG_FORMAT_RGB;
    unsigned char *d = malloc(n);
    for (size_t i = 0; d && i < n; i++) {
      int v = abs(a[i] - b[i]) * 8;
      d[i] = (unsigned char)(v > 255 ? 255 : v);
    }
    if (!d || !png_image_write_to_file(&img, argv[3], 0, d, 0, NULL))
      fprintf(stderr, "pngdiff: cannot write %s\n", argv[3]);
    free(d);
  }
  double mse = se / (double)n;
  if (mse == 0)
    printf("differing=0 max=0 psnr=inf\n");
  else
    printf("differing=%zu max=%d psnr=%.2f\n", differing, maxd, 10 * log10(255.0 * 255.0 / mse));
  free(a);
  free(b);
  return differing ? 1 : 0;
}
