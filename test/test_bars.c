/* SPDX-License-Identifier: MIT */
/*
** test_bars.c -- calibrated error bars (issue 23), #included by
** test_shwave.c.
**
** The ladder: the 36 random cells of data/ladder/reference.csv (one- and
** two-sided, equal and unequal stubs, heights 0.05-0.8 l, widths 0.1-0.9 l,
** kl/pi from 0 to 1; made once by test/ladder_ref.sh from the corner-exact
** basis at nedge = 32, its own uncertainty |f(32) - f(24)| stated per root).
** Here both bases' --converge run on the same cells at their default
** settings and every root's err_Hz is compared with its actual error
** |f - f_ref|: at least 95% of the roots must lie inside their bars and none
** more than 3 times outside.  The corner-exact basis runs at its default
** tol 1e-7; the paper basis at tol 3e-4 with N <= 200, the most it reaches
** on these cells in a few seconds (its honest bars, Part 11, need N ~ 10^3
** for 1e-7 on cells whose widths have no common step).
*/

#define BARS_REF "data/ladder/reference.csv"
#define BARS_MAXROW 256
#define BARS_FMAX 250e3  /* the reference's fmax (test/ladder_ref.c) */

typedef struct bars_row {
  int cell, band;
  double K, d_up, w_up, d_down, w_down, f, unc;
  char parity;
} bars_row;

static int bars_read(bars_row *r, int max)
{
  FILE *fp = fopen(BARS_REF, "rb");
  char line[512];
  int n = 0;
  if (!fp) return -1;
  while (n < max && fgets(line, sizeof line, fp)) {
    bars_row *x = &r[n];
    if (line[0] == '#' || line[0] == 'c') continue;
    if (sscanf(line, "%d,%lf,%lf,%lf,%lf,%lf,%d,%c,%lf,%lf", &x->cell, &x->K, &x->d_up, &x->w_up, &x->d_down,
               &x->w_down, &x->band, &x->parity, &x->f, &x->unc) == 10) n++;
  }
  fclose(fp);
  return n;
}

/* Runs --converge of basis on every ladder cell and checks the bars. */
static void bars_ladder(int basis, double tol, int nmax, const char *name)
{
  static bars_row rows[BARS_MAXROW];
  int n = bars_read(rows, BARS_MAXROW), i = 0, roots = 0, inside = 0, cells = 0, failed = 0, unmatched = 0;
  double worst = 0.0, med[BARS_MAXROW];
  char why[200] = "", err[SHW_ERRLEN];
  while (i < n) {
    int j = i, q, nr = 0;
    shw_cell c;
    shw_opts o;
    shw_root *r = NULL;
    while (j < n && rows[j].cell == rows[i].cell) j++;
    shw_cell_default(&c);
    c.d_up = rows[i].d_up; c.w_up = rows[i].w_up; c.d_down = rows[i].d_down; c.w_down = rows[i].w_down;
    shw_opts_default(&o);
    o.basis = basis;
    o.fmax = BARS_FMAX;
    cells++;
    if (shw_roots_converged(&c, rows[i].K, &o, tol, nmax, &r, &nr, NULL, err) != SHW_OK) {
      failed++;
      snprintf(why, sizeof why, "cell %d: %.120s", rows[i].cell, err);
      i = j;
      continue;
    }
    for (; i < j; i++) {  /* the reference root of the same parity nearest to each */
      double best = HUGE_VAL, e = 0.0, act;
      for (q = 0; q < nr; q++)
        if (r[q].parity == rows[i].parity && fabs(r[q].f - rows[i].f) < best) { best = fabs(r[q].f - rows[i].f); e = r[q].err; }
      if (!(best <= 1e-3 * rows[i].f + 1.0)) { unmatched++; continue; }  /* a root moved across fmax */
      act = best > rows[i].unc ? best - rows[i].unc : 0.0;  /* the reference's own uncertainty in its favour */
      med[roots++] = e > 0.0 ? act / e : 0.0;
      if (act <= e) inside++;
      else if (act / e > worst) {
        worst = act / e;
        snprintf(why, sizeof why, "worst: cell %d band %d, error %.2g, err_Hz %.2g, reference %.10g", rows[i].cell, rows[i].band,
                 act, e, rows[i].f);
      }
    }
    free(r);
  }
  qsort(med, (size_t)roots, sizeof(double), grd_dbl_cmp);
  check(n >= 100 && cells >= 30 && failed == 0 && unmatched <= 2 && inside >= 0.95 * roots && worst <= 3.0, name,
        "%d cells, %d roots: %d inside their err_Hz (%.1f%%), worst %.2f times outside, median |error| / err_Hz %.2g %s",
        cells, roots, inside, roots ? 100.0 * inside / roots : 0.0, worst, roots ? med[roots / 2] : 0.0, why);
}


/* Loss on the corner-exact steps (issue 23 item 3): the absorbed fraction
** computed from the field (shw_graded_absorbed: the power dissipated in
** the plate and stubs) against 1 - R - T from the end fluxes, for both
** presets and both bases; and the default truncation against M0 = 64. */
static void bars_loss(void)
{
  enum { NF = 46, NRX = 2 };
  static const int M0s[2] = {0, 16};
  static const double etas[2] = {1e-3, 1e-2};
  double f[NF], R[NF], T[NF], A[NF], R2[NF], T2[NF], A2[NF], u[NF * NRX], u2[NF * NRX], x1[NRX] = {0, 0}, x2[NRX] = {0.2, 0.4};
  double worst[2] = {0, 0}, conv = 0.0;
  int cs, b, e, i, rc = SHW_OK, within = 0, total = 0;
  char err[SHW_ERRLEN] = "";
  for (i = 0; i < NF; i++) f[i] = 20e3 + 4e3 * i;
  for (cs = 1; cs <= 2; cs++) {
    shw_stub st[SHW_PRESET_NSTUBS];
    shw_plate p;
    shw_plate_preset(cs, &p, st, NULL);
    for (b = 0; b < 2 && rc == SHW_OK; b++)
      for (e = 0; e < 2 && rc == SHW_OK; e++) {
        rc = shw_graded_sweep_loss(&p, etas[e], M0s[b], NF, f, 0, NULL, NULL, NULL, R, T, A, err);
        for (i = 0; i < NF && rc == SHW_OK; i++) worst[b] = fmax(worst[b], fabs(A[i] - (1.0 - R[i] - T[i])));
      }
    if (rc == SHW_OK) rc = shw_graded_sweep_loss(&p, 1e-3, 0, NF, f, NRX, x1, x2, u, R, T, A, err);
    if (rc == SHW_OK) rc = shw_graded_sweep_loss(&p, 1e-3, SHW_GRADED_EDGE + 64, NF, f, NRX, x1, x2, u2, R2, T2, A2, err);
    for (i = 0; i < NF && rc == SHW_OK; i++) {
      double d[5];
      int q;
      d[0] = fabs(R[i] - R2[i]); d[1] = fabs(T[i] - T2[i]); d[2] = fabs(A[i] - A2[i]);
      d[3] = fabs(u[i * NRX] - u2[i * NRX]); d[4] = fabs(u[i * NRX + 1] - u2[i * NRX + 1]);
      for (q = 0; q < 5; q++) { total++; within += d[q] <= 1e-6; conv = fmax(conv, d[q]); }
    }
  }
  check(rc == SHW_OK && worst[0] <= 1e-8 && worst[1] <= 1e-8,
        "issue 23: with loss, the absorbed power from the field (plate and stubs) is 1 - R - T to 1e-8, both bases",
        "Cases 1 and 2, E = 1e-3 and 1e-2, 20-200 kHz: max |absorbed - (1 - R - T)| = %.2g (corner-exact), %.2g (cosine "
        "modes, M0 = 16) %s", worst[0], worst[1], rc == SHW_OK ? "" : err);
  check(rc == SHW_OK && within >= 0.99 * total,
        "issue 23: with loss, the corner-exact default is within 1e-6 of M0 = 64 at 99% of a 20-200 kHz sweep",
        "Cases 1 and 2, E = 1e-3, R, T, absorbed and |u| at 0.2, 0.4 m: %d of %d values within 1e-6 (%.1f%%), max %.2g",
        within, total, total ? 100.0 * within / total : 0.0, conv);
}

static void run_bars_tests(void)
{
  bars_ladder(SHW_BASIS_EDGE, 1e-7, 400, "issue 23: the corner-exact err_Hz (tol 1e-7) covers the actual error on the 36-cell ladder");
  bars_loss();
  bars_ladder(SHW_BASIS_PAPER, 3e-4, 200, "issue 23: the paper basis' err_Hz (tol 3e-4) covers the actual error on the 36-cell ladder");
}
