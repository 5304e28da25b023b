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

/* The general-cell rungs (issue 19's cells; test/ladder_gref.c): 24 cells
** of 2-4 stubs at random positions on either face, of the plate's
** material, epoxy or steel, in data/ladder/gcells_stubs.csv, and every root
** below 250 kHz of Part 12b at nedge = 32 in gcells_reference.csv.  The same
** rule as above for the roots of each cell that converged; the paper basis
** (Part 12's extrapolation, powers from each mouth's corner exponent) may
** refuse a cell honestly (it converges as slowly as N^-1.1 for steel), but
** at most a quarter of them. */
#define BARS_GSTUBS "data/ladder/gcells_stubs.csv"
#define BARS_GREF "data/ladder/gcells_reference.csv"
#define BARS_GCELLS 32

static int bars_gread(shw_gcell *g, int max)
{
  FILE *fp = fopen(BARS_GSTUBS, "rb");
  char line[512], face[16];
  int n = 0, i;
  if (!fp) return -1;
  for (i = 0; i < max; i++) {
    memset(&g[i], 0, sizeof g[i]);
    g[i].l = 0.01; g[i].h = 0.0025; g[i].mu = SHW_AL_MU; g[i].rho = SHW_AL_RHO;
  }
  while (fgets(line, sizeof line, fp)) {
    shw_cstub st;
    int cell;
    if (sscanf(line, "%d,%15[a-z],%lf,%lf,%lf,%lf,%lf", &cell, face, &st.x, &st.w, &st.d, &st.mu, &st.rho) != 7) continue;
    if (cell < 0 || cell >= max || g[cell].nstubs >= SHW_GCELL_MAXSTUBS) { n = -1; break; }
    st.face = strcmp(face, "up") == 0 ? SHW_FACE_UP : SHW_FACE_DOWN;
    g[cell].stubs[g[cell].nstubs++] = st;
    if (cell + 1 > n) n = cell + 1;
  }
  fclose(fp);
  return n;
}

static void bars_gladder(int basis, double tol, int nmax, const char *name)
{
  static shw_gcell g[BARS_GCELLS];
  static double K[BARS_GCELLS], f[BARS_MAXROW], unc[BARS_MAXROW], med[BARS_MAXROW];
  static int cellof[BARS_MAXROW];
  int nc = bars_gread(g, BARS_GCELLS), nr = 0, i, q, roots = 0, inside = 0, cells = 0, refused = 0, bad = 0, unmatched = 0;
  double worst = 0.0;
  char line[512], why[240] = "", err[SHW_ERRLEN];
  FILE *fp = fopen(BARS_GREF, "rb");
  while (fp && nr < BARS_MAXROW && fgets(line, sizeof line, fp)) {
    int c, band;
    double k;
    char par;
    if (sscanf(line, "%d,%lf,%d,%c,%lf,%lf", &c, &k, &band, &par, &f[nr], &unc[nr]) != 6 || c < 0 || c >= nc) continue;
    K[c] = k;
    cellof[nr++] = c;
  }
  if (fp) fclose(fp);
  for (i = 0; i < nc; i++) {
    shw_opts o;
    shw_root *r = NULL;
    int n = 0, j;
    if (shw_gcell_check(&g[i], err) != SHW_OK) { bad++; snprintf(why, sizeof why, "cell %d: %.160s", i, err); continue; }
    shw_opts_default(&o);
    o.basis = basis;
    o.fmax = BARS_FMAX;
    cells++;
    if (shw_gcell_roots_converged(&g[i], K[i], &o, tol, nmax, &r, &n, NULL, err) != SHW_OK) { refused++; continue; }
    for (j = 0; j < nr; j++) {  /* each reference root of this cell against the nearest root found */
      double best = HUGE_VAL, e = 0.0, act;
      if (cellof[j] != i) continue;
      for (q = 0; q < n; q++)
        if (fabs(r[q].f - f[j]) < best) { best = fabs(r[q].f - f[j]); e = r[q].err; }
      if (!(best <= 1e-3 * f[j] + 1.0)) { unmatched++; continue; }  /* a root moved across fmax */
      act = best > unc[j] ? best - unc[j] : 0.0;
      med[roots++] = e > 0.0 ? act / e : 0.0;
      if (act <= e) inside++;
      else if (act / e > worst) {
        worst = act / e;
        snprintf(why, sizeof why, "worst: cell %d, error %.2g, err_Hz %.2g, reference %.10g", i, act, e, f[j]);
      }
    }
    free(r);
  }
  qsort(med, (size_t)roots, sizeof(double), grd_dbl_cmp);
  check(nc >= 20 && nr >= 80 && bad == 0 && 4 * refused <= cells && unmatched <= 2 && inside >= 0.95 * roots && worst <= 3.0, name,
        "%d cells (%d refused: not converged by N = %d), %d roots: %d inside their err_Hz (%.1f%%), worst %.2f times outside, "
        "median |error| / err_Hz %.2g %s", cells, refused, nmax, roots, inside, roots ? 100.0 * inside / roots : 0.0, worst,
        roots ? med[roots / 2] : 0.0, why);
}

static void run_bars_tests(void)
{
  bars_ladder(SHW_BASIS_EDGE, 1e-7, 400, "issue 23: the corner-exact err_Hz (tol 1e-7) covers the actual error on the 36-cell ladder");
  bars_loss();
  bars_ladder(SHW_BASIS_PAPER, 3e-4, 200, "issue 23: the paper basis' err_Hz (tol 3e-4) covers the actual error on the 36-cell ladder");
  bars_gladder(SHW_BASIS_EDGE, 1e-7, 400, "issue 23: the corner-exact err_Hz (tol 1e-7) covers the actual error on 24 general cells (2-4 stubs, 3 materials)");
  bars_gladder(SHW_BASIS_PAPER, 1e-3, 100, "issue 23: the paper basis' err_Hz (tol 1e-3) covers the actual error on 24 general cells (2-4 stubs, 3 materials)");
}
