/* SPDX-License-Identifier: MIT */
/*
** ladder_ref.c -- the reference of the error-bar ladder (issue 23):
** data/ladder/reference.csv, made once by test/ladder_ref.sh.
**
** 36 cells drawn by a fixed linear congruential generator (no library
** random numbers: the same cells on every platform): heights d in
** [0.05, 0.8] l, widths w in [0.1, 0.9] l, one-sided (upper or lower stub
** only), two-sided symmetric and two-sided unequal, Bloch kl/pi from
** {0, 0.25, 0.5, 0.75, 1}; l = 10 mm, h = 2.5 mm, aluminium.  For each, every
** root below LADDER_FMAX of the corner-exact basis at its finest single
** level, nedge = 32 (32 + 16 functions per mouth, far beyond the default
** levels 6..12 at which --converge stops for tol 1e-7), with the change
** from nedge = 24 as the reference's own uncertainty.  The test
** (test/test_bars.c) runs the default --converge of both bases on the same
** cells and checks their err_Hz against |f - f_ref|.
**
** Columns: cell,kl_over_pi,d_up_m,w_up_m,d_down_m,w_down_m,band,parity,
** f_ref_Hz (%.17g), ref_unc_Hz (|f(32) - f(24)|).
*/
#define SHW_NO_MAIN
#include "../shwave.c"

#define LADDER_NCELL 36
#define LADDER_FMAX 250e3

static unsigned long lad_state = 20261222UL;
static double lad_unif(void)  /* in [0, 1): Numerical Recipes' ranqd1, 32 bits */
{
  lad_state = (1664525UL * lad_state + 1013904223UL) & 0xffffffffUL;
  return (double)lad_state / 4294967296.0;
}

static double lad_round(double x) { return floor(x * 1e4 + 0.5) / 1e4; }  /* 0.1 um: exact in the file */

int main(void)
{
  static const double ks[5] = {0.0, 0.25, 0.5, 0.75, 1.0};
  int i, j;
  char err[SHW_ERRLEN];
  printf("cell,kl_over_pi,d_up_m,w_up_m,d_down_m,w_down_m,band,parity,f_ref_Hz,ref_unc_Hz\n");
  for (i = 0; i < LADDER_NCELL; i++) {
    shw_cell c;
    shw_opts o;
    shw_root *r32 = NULL, *r24 = NULL;
    int n32, n24, kind = i % 4, band = 0;
    double K = ks[(int)(lad_unif() * 5.0)], d1 = lad_round((0.05 + 0.75 * lad_unif()) * 10.0) * 1e-3;
    double w1 = lad_round((0.1 + 0.8 * lad_unif()) * 10.0) * 1e-3;
    double d2 = lad_round((0.05 + 0.75 * lad_unif()) * 10.0) * 1e-3, w2 = lad_round((0.1 + 0.8 * lad_unif()) * 10.0) * 1e-3;
    char geo[128];
    shw_cell_default(&c);
    /* kind 0: upper stub only; 1: lower only; 2: symmetric; 3: unequal */
    c.d_up = kind == 1 ? 0.0 : d1;
    c.w_up = kind == 1 ? 0.0 : w1;
    c.d_down = kind == 0 ? 0.0 : kind == 2 ? d1 : d2;
    c.w_down = kind == 0 ? 0.0 : kind == 2 ? w1 : w2;
    if (kind == 1) { c.d_down = d1; c.w_down = w1; }
    /* the cell as the file states it (the test reads these digits back) */
    snprintf(geo, sizeof geo, "%.4g,%.4g,%.4g,%.4g", c.d_up, c.w_up, c.d_down, c.w_down);
    if (sscanf(geo, "%lf,%lf,%lf,%lf", &c.d_up, &c.w_up, &c.d_down, &c.w_down) != 4) return 1;
    shw_opts_default(&o);
    o.basis = SHW_BASIS_EDGE;
    o.fmax = 1.1 * LADDER_FMAX;
    o.nedge = 32;
    if (shw_roots(&c, K, &o, &r32, &n32, NULL, err) != SHW_OK) { fprintf(stderr, "cell %d: %s\n", i, err); return 1; }
    o.nedge = 24;
    if (shw_roots(&c, K, &o, &r24, &n24, NULL, err) != SHW_OK) { fprintf(stderr, "cell %d: %s\n", i, err); return 1; }
    if (n24 != n32) { fprintf(stderr, "cell %d: %d roots at nedge 32, %d at 24\n", i, n32, n24); return 1; }
    for (j = 0; j < n32; j++) {
      if (r32[j].parity != r24[j].parity) { fprintf(stderr, "cell %d: parities differ\n", i); return 1; }
      if (!(r32[j].f < LADDER_FMAX)) continue;
      printf("%d,%.2f,%s,%d,%c,%.17g,%.3g\n", i, K, geo, ++band,
             r32[j].parity, r32[j].f, fabs(r32[j].f - r24[j].f));
    }
    shw_free(r32);
    shw_free(r24);
  }
  return 0;
}
