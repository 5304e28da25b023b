/* SPDX-License-Identifier: MIT */
/*
** example.c -- a program that uses shwave as an installed library: only
** <shwave.h> and libshwave (and libm), nothing from the source tree.
**
**   cc -std=c99 example.c $(pkg-config --cflags --libs shwave)
**   cc -std=c99 -I$PREFIX/include example.c -L$PREFIX/lib -lshwave -lm
**
** It prints the first roots of the paper's default cell (aluminium, l = 1 cm,
** 2h = 0.5 l, d = w = 0.2 l, N = 3) at k l / pi = 1, and exits 1 unless the
** first root is 132742.004641 Hz (as `shwave roots --k 1` prints it) to
** 1e-9 relative.  test/install_test.sh builds and runs it.
*/
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include <shwave.h>

int main(void)
{
  const double expected = 132742.004641; /* Hz, shwave roots --k 1 (N = 3) */
  shw_cell c;
  shw_opts o;
  shw_root *r = NULL;
  shw_info info;
  char err[SHW_ERRLEN];
  int n = 0, i, rc;
  double rel;

  shw_cell_default(&c);
  shw_opts_default(&o);
  rc = shw_roots(&c, 1.0, &o, &r, &n, &info, err);
  if (rc != SHW_OK) {
    fprintf(stderr, "example: shw_roots failed (status %d): %s\n", rc, err);
    return 1;
  }
  printf("shwave %s, default cell, kl/pi = 1, N = %d: %d roots below %g Hz\n", shw_version(), info.N, n, o.fmax);
  for (i = 0; i < n && i < 4; i++) printf("  %d  %.12g Hz  %c\n", i + 1, r[i].f, r[i].parity);
  if (n < 1) {
    fprintf(stderr, "example: no root found\n");
    free(r);
    return 1;
  }
  rel = fabs(r[0].f - expected) / expected;
  if (!(rel <= 1e-9)) {
    fprintf(stderr, "example: first root %.12g Hz differs from %.12g Hz by %.2g (relative), more than 1e-9\n",
            r[0].f, expected, rel);
    free(r);
    return 1;
  }
  printf("first root %.12g Hz = %.12g Hz to %.1e relative: ok\n", r[0].f, expected, rel);
  free(r);
  return 0;
}
