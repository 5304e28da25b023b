/* SPDX-License-Identifier: MIT */
/*
** test_gcell.c -- issue 19: general cells (shwave.c Part 12): any stubs on
** either face, each of its own material, in the paper's basis.  #included
** from test_shwave.c (it uses check, relerr, opts, run, read_fem).
**
** The checks: the paper's cell written as a general cell gives the paper's
** roots; exact symmetries of the truncated problem (translation, x1 and x2
** mirrors); a glide cell's equal pairs at kl = pi; the count against the
** sign changes of the matched determinant on a fine scan; a soft-stub
** cell's local-resonance gap; the bimaterial corner exponent; mode shapes;
** the cell file and the command line; FreeFEM references of four cells.
*/

/* A general cell of the paper's plate (aluminium, l = 0.01 m, 2h = 0.5 l)
** with the given stubs; a stub's mu, rho of 0 take the plate's. */
static shw_gcell gc_make(int n, const shw_cstub *st)
{
  shw_cell c;
  shw_gcell g;
  int i;
  shw_cell_default(&c);
  c.d_up = c.d_down = 0.0;
  shw_gcell_from_cell(&c, &g);
  g.nstubs = n;
  for (i = 0; i < n; i++) {
    g.stubs[i] = st[i];
    if (g.stubs[i].mu == 0) g.stubs[i].mu = g.mu;
    if (g.stubs[i].rho == 0) g.stubs[i].rho = g.rho;
  }
  return g;
}

/* The largest relative difference of two root lists (-1 when their
** lengths differ or, if par, a parity differs). */
static double gc_roots_diff(const shw_root *a, int na, const shw_root *b, int nb, int par)
{
  double w = 0;
  int i;
  if (na != nb) return -1;
  for (i = 0; i < na; i++) {
    double s = fmax(a[i].f, 1.0);
    if (par && a[i].parity != b[i].parity) return -1;
    w = fmax(w, fabs(a[i].f - b[i].f) / s);
  }
  return w;
}

/* The paper's cells as general cells: the same roots as Parts 4-6. */
static void gc_test_paper(void)
{
  static const double Ks[3] = {0.0, 0.37, 1.0};
  static const int Ns[2] = {3, 14};
  shw_cell cells[3];
  int ic, ik, in, ok = 1, runs = 0, roots = 0;
  double worst = 0;
  char err[SHW_ERRLEN], why[200] = "";
  cells[0] = cell_sym(0.2, 0.2);
  cells[1] = cell_unequal();
  cells[2] = cell_sym(0.8, 0.5);
  cells[2].d_down = 0.0;  /* one stub only */
  for (ic = 0; ic < 3; ic++)
    for (ik = 0; ik < 3; ik++)
      for (in = 0; in < 2; in++) {
        shw_gcell g;
        shw_opts o = opts(Ns[in], 500e3, SHW_METHOD_COUNT);
        shw_root *a = NULL, *b = NULL;
        int na = 0, nb = 0;
        double d;
        shw_gcell_from_cell(&cells[ic], &g);
        if (shw_roots(&cells[ic], Ks[ik], &o, &a, &na, NULL, err) != SHW_OK ||
            shw_gcell_roots(&g, Ks[ik], &o, &b, &nb, NULL, err) != SHW_OK) { ok = 0; snprintf(why, sizeof why, "%.150s", err); continue; }
        d = gc_roots_diff(a, na, b, nb, 1);
        if (d < 0 || d > 1e-12) { ok = 0; snprintf(why, sizeof why, "cell %d K %g N %d: %d vs %d roots, diff %.3g", ic, Ks[ik], Ns[in], na, nb, d); }
        else worst = fmax(worst, d);
        runs++;
        roots += na;
        free(a); free(b);
      }
  check(ok && runs == 18 && roots > 100, "general cell: the paper's cells (equal, unequal, one stub) as general cells give Part 6's roots and parities",
        "%d runs (kl/pi = 0, 0.37, 1; N = 3, 14), %d roots, max rel. difference %.2g %s", runs, roots, worst, why);
  {  /* the matched determinant: the same sign and value (its own scaling) */
    shw_gcell g;
    shw_opts o = opts(6, 500e3, SHW_METHOD_COUNT);
    double m1 = 0, m2 = 0, i1 = 0, i2 = 0, wr = 0, wi = 0;
    int e1 = 0, e2 = 0, j, okd = 1;
    shw_gcell_from_cell(&cells[1], &g);
    for (j = 1; j < 40; j++) {
      double f = 12.5e3 * j;
      shw_det(&cells[1], 0.37, &o, f, 0, &m1, &i1, &e1, err);
      shw_gcell_det(&g, 0.37, &o, f, 0, &m2, &i2, &e2, err);
      if ((m1 > 0) != (m2 > 0) || e1 != e2) okd = 0;
      wr = fmax(wr, fabs(m1 - m2) / fabs(m1));
      wi = fmax(wi, fabs(i2) / fabs(m2));
    }
    check(okd && wr < 1e-10 && wi < 1e-10, "general cell: the matched determinant of the unequal paper cell, real, equal to shw_det",
          "39 frequencies, rel. difference %.2g, |Im| / |Re| <= %.2g", wr, wi);
  }
}

/* Exact symmetries of the truncated problem: moving every stub by the same
** dx, swapping the faces (x1 -> -x1), mirroring x -> -x (x2 -> -x2 with time
** reversal).  An irregular three-stub cell of three materials. */
static void gc_test_symmetries(void)
{
  shw_cstub st[3] = {
    {SHW_FACE_UP, -0.0025, 0.002, 0.003, 80e9, 7850}, {SHW_FACE_UP, 0.002, 0.001, 0.002, 0, 0},
    {SHW_FACE_DOWN, 0.001, 0.003, 0.0015, 1.59e9, 1180}};
  shw_gcell g = gc_make(3, st), t = g, f = g, m = g;
  shw_opts o = opts(12, 500e3, SHW_METHOD_COUNT);
  shw_root *r0, *r1, *r2, *r3;
  int n0, n1, n2, n3, i, rc;
  char err[SHW_ERRLEN];
  double d1, d2, d3;
  for (i = 0; i < 3; i++) {
    t.stubs[i].x += 0.0009;
    f.stubs[i].face = -f.stubs[i].face;
    m.stubs[i].x = -m.stubs[i].x;
  }
  rc = shw_gcell_roots(&g, 0.37, &o, &r0, &n0, NULL, err) | shw_gcell_roots(&t, 0.37, &o, &r1, &n1, NULL, err) |
       shw_gcell_roots(&f, 0.37, &o, &r2, &n2, NULL, err) | shw_gcell_roots(&m, 0.37, &o, &r3, &n3, NULL, err);
  if (rc != SHW_OK) { check(0, "general cell: symmetries", "%s", err); return; }
  d1 = gc_roots_diff(r0, n0, r1, n1, 1);
  d2 = gc_roots_diff(r0, n0, r2, n2, 1);
  d3 = gc_roots_diff(r0, n0, r3, n3, 1);
  check(n0 > 8 && d1 >= 0 && d1 < 1e-11 && d2 >= 0 && d2 < 1e-12 && d3 >= 0 && d3 < 1e-12,
        "general cell: an irregular cell of three materials is unchanged by a shift, by swapping faces and by x2 -> -x2",
        "%d roots at kl/pi = 0.37, N = 12; max rel. differences %.2g, %.2g, %.2g", n0, d1, d2, d3);
  free(r0); free(r1); free(r2); free(r3);
}

/* A glide cell (the lower stub half a period from the upper one): its
** bands stick together in equal pairs at kl = pi, and are distinct inside
** the zone. */
static void gc_test_glide(void)
{
  shw_cstub st[2] = {{SHW_FACE_UP, -0.0025, 0.002, 0.002, 0, 0}, {SHW_FACE_DOWN, 0.0025, 0.002, 0.002, 0, 0}};
  shw_gcell g = gc_make(2, st);
  static const int Ns[3] = {4, 12, 30};
  int in, i, ok = 1, pairs = 0, cnt_ok = 1;
  double worst = 0, split = 1.0;
  char err[SHW_ERRLEN], why[160] = "";
  for (in = 0; in < 3; in++) {
    shw_opts o = opts(Ns[in], 500e3, SHW_METHOD_COUNT);
    shw_root *r;
    int n;
    if (shw_gcell_roots(&g, 1.0, &o, &r, &n, NULL, err) != SHW_OK) { ok = 0; snprintf(why, sizeof why, "%.150s", err); continue; }
    if (n % 2 != 0 || n < 6) { ok = 0; snprintf(why, sizeof why, "N = %d: %d roots, not pairs", Ns[in], n); }
    for (i = 0; i + 1 < n; i += 2) {
      double d = (r[i + 1].f - r[i].f) / r[i + 1].f;
      int c_lo, c_hi;
      worst = fmax(worst, d);
      pairs++;
      if (i + 2 < n) split = fmin(split, (r[i + 2].f - r[i + 1].f) / r[i + 2].f);
      /* the count rises by two across the pair, counted with its multiplicity */
      shw_gcell_count(&g, 1.0, &o, r[i].f * (1 - 1e-7), &c_lo, err);
      shw_gcell_count(&g, 1.0, &o, r[i + 1].f * (1 + 1e-7), &c_hi, err);
      if (c_lo != i || c_hi != i + 2) cnt_ok = 0;
    }
    free(r);
  }
  check(ok && cnt_ok && worst < 1e-10 && split > 1e-3, "general cell: a glide cell's bands are equal pairs at kl = pi, each counted twice",
        "%d pairs at N = 4, 12, 30: max rel. splitting %.2g (distinct pairs >= %.2g apart) %s", pairs, worst, split, why);
  {  /* inside the zone the pairs part */
    shw_opts o = opts(12, 500e3, SHW_METHOD_COUNT);
    shw_root *r;
    int n;
    double m = 1.0;
    if (shw_gcell_roots(&g, 0.8, &o, &r, &n, NULL, err) == SHW_OK) {
      for (i = 0; i + 1 < n; i++) m = fmin(m, (r[i + 1].f - r[i].f) / r[i + 1].f);
      free(r);
    }
    check(m > 1e-3, "general cell: a glide cell's bands are distinct at kl/pi = 0.8", "smallest rel. spacing %.3g", m);
  }
  {  /* converged (the corner-exact basis to 1e-10): still equal pairs */
    shw_opts o = opts(3, 500e3, SHW_METHOD_COUNT);
    shw_root *r = NULL;
    int n = 0, okc;
    double sp = 0, bar = 0, sep = 1.0;
    okc = shw_gcell_roots_converged(&g, 1.0, &o, 1e-10, 400, &r, &n, NULL, err) == SHW_OK && n >= 8 && n % 2 == 0;
    for (i = 0; okc && i + 1 < n; i += 2) {
      sp = fmax(sp, fabs(r[i + 1].f - r[i].f) / r[i].f);
      bar = fmax(bar, r[i].err / r[i].f);
      if (i + 2 < n) sep = fmin(sep, (r[i + 2].f - r[i + 1].f) / r[i + 2].f);
    }
    check(okc && sp < 1e-10 && bar <= 1e-10 && sep > 1e-3,
          "general cell: a glide cell's converged roots at kl = pi (corner-exact, --tol 1e-10) are equal pairs to 1e-10",
          "%d roots below 500 kHz (%d pairs): max rel. splitting %.2g, rel. error bars <= %.2g, pairs >= %.2g apart %s", n, n / 2,
          sp, bar, sep, okc ? "" : err);
    free(r);
  }
}

/* The count is complete: on a fine scan of the matched determinant (an
** entire function, real) every sign change is one root, and the count
** rises by one across it and nowhere else; the roots lie in the brackets. */
static void gc_test_count_scan(void)
{
  shw_cstub st[4] = {
    {SHW_FACE_UP, -0.0015, 0.001, 0.0025, 0, 0}, {SHW_FACE_UP, 0.0015, 0.001, 0.004, 1.59e9, 1180},
    {SHW_FACE_DOWN, 0.0005, 0.003, 0.0015, 80e9, 7850}, {SHW_FACE_DOWN, -0.003, 0.001, 0.001, 0, 0}};
  shw_gcell g = gc_make(4, st);
  shw_opts o = opts(8, 500e3, SHW_METHOD_COUNT);
  shw_root *r;
  int n, j, rc, changes = 0, mono = 1, steps = 4000, cprev = 0, cnt, inside = 1, q = 0;
  double mprev = 0, m, mi;
  int e;
  char err[SHW_ERRLEN];
  if ((rc = shw_gcell_roots(&g, 0.61, &o, &r, &n, NULL, err)) != SHW_OK) { check(0, "general cell: count and scan", "%s", err); return; }
  for (j = 1; j <= steps; j++) {
    double f = o.fmax * j / steps;
    shw_gcell_det(&g, 0.61, &o, f, 0, &m, &mi, &e, err);
    shw_gcell_count(&g, 0.61, &o, f, &cnt, err);
    if (j > 1 && (m > 0) != (mprev > 0)) {
      changes++;
      if (cnt != cprev + 1) mono = 0;  /* one sign change: one root */
      while (q < n && r[q].f < f - o.fmax / steps) q++;
      if (!(q < n && r[q].f >= f - o.fmax / steps && r[q].f <= f)) inside = 0;
    } else if (j > 1 && cnt != cprev) {
      mono = 0;  /* the count moved without a sign change */
    }
    mprev = m;
    cprev = cnt;
  }
  check(mono && inside && changes == n && cnt == n && n >= 10,
        "general cell: the count of a four-stub cell of three materials rises exactly at the matched determinant's sign changes",
        "%d steps to 500 kHz at kl/pi = 0.61, N = 8: %d sign changes, %d roots, count %d at fmax", steps, changes, n, cnt);
  free(r);
}

/* Soft stubs: a local-resonance gap near the stubs' quarter-wave frequency
** c_s / (4 d), below the first Bragg gap c / (2 l), its edges converging
** in N. */
static void gc_test_soft(void)
{
  shw_cstub st[2] = {{SHW_FACE_UP, 0.0, 0.004, 0.004, 1.59e9, 1180}, {SHW_FACE_DOWN, 0.0, 0.004, 0.004, 1.59e9, 1180}};
  shw_gcell g = gc_make(2, st);
  static const int Ns[3] = {10, 20, 40};
  double lo[3], hi[3], fq = sqrt(1.59e9 / 1180) / (4 * 0.004), fb = sqrt(g.mu / g.rho) / (2 * g.l), bragg = 0;
  int in, ok = 1;
  char err[SHW_ERRLEN];
  for (in = 0; in < 3; in++) {
    shw_opts o = opts(Ns[in], 200e3, SHW_METHOD_COUNT);
    shw_gap *G;
    int ng, i;
    lo[in] = hi[in] = 0;
    if (shw_gcell_gaps(&g, &o, 0.0, 1.0, 21, &G, &ng, err) != SHW_OK || ng < 2) { ok = 0; continue; }
    lo[in] = G[0].lo;
    hi[in] = G[ng > 1 && G[1].lo - G[0].hi < 1e3 ? 1 : 0].hi;  /* the flat A resonance band splits the gap in two */
    for (i = 0; i < ng; i++) if (G[i].lo > 120e3) { bragg = G[i].lo; break; }
    free(G);
  }
  check(ok && lo[2] < fq && hi[2] > fq && hi[2] < 0.6 * fb && bragg > 0.9 * fb && bragg < fb &&
            fabs(lo[2] - lo[1]) < fabs(lo[1] - lo[0]) && fabs(hi[2] - hi[1]) < fabs(hi[1] - hi[0]) &&
            fabs(lo[2] - lo[1]) < 1e-3 * lo[2] && fabs(hi[2] - hi[1]) < 1e-3 * hi[2],
        "general cell: epoxy stubs open a local-resonance gap around c_s/(4d), below the first Bragg gap, edges converging in N",
        "gap %.5g-%.5g kHz (N = 40; N = 10: %.5g-%.5g, 20: %.5g-%.5g) around c_s/(4d) = %.4g kHz; Bragg gap from %.5g kHz (c/(2l) = %.4g)",
        lo[2] / 1e3, hi[2] / 1e3, lo[0] / 1e3, hi[0] / 1e3, lo[1] / 1e3, hi[1] / 1e3, fq / 1e3, bragg / 1e3, fb / 1e3);
  {  /* the edges at kl/pi = 1 (lower) and 0 (upper) by --converge */
    shw_opts o = opts(3, 100e3, SHW_METHOD_COUNT);
    shw_root *r;
    int n, rc;
    o.basis = SHW_BASIS_PAPER;
    rc = shw_gcell_roots_converged(&g, 1.0, &o, 1e-5, 400, &r, &n, NULL, err);
    check(rc == SHW_OK && n >= 2 && fabs(r[0].f - lo[2]) < 1e-3 * lo[2] && r[0].err <= 1e-5 * r[0].f,
          "general cell: the soft cell's lower gap edge extrapolated in N (powers from its corner exponent)",
          "%.9g Hz +- %.2g (N = 40: %.9g)", rc == SHW_OK ? r[0].f : 0, rc == SHW_OK ? r[0].err : 0, lo[2]);
    if (rc == SHW_OK) free(r);
  }
}

/* Converged gap edges of general cells (shw_gcell_gaps_converged, the
** corner-exact basis by default): the soft cell's local-resonance gaps
** against the paper basis' extrapolated roots at the zone ends (an
** independent basis) within both error bars; a glide cell's gap whose upper
** edge is a band minimum inside the zone, against a parabola through
** converged roots about it; the dimer's gaps empty (the count at mid-gap is
** the band number on a fine k grid); tol 1e-7 against 1e-9 within the bars. */
static int gc_gaps_conv(const shw_gcell *g, double fmax, double tol, int basis, shw_gap **G, int *ng, char *err)
{
  shw_opts o = opts(3, fmax, SHW_METHOD_COUNT);
  o.basis = basis;
  return shw_gcell_gaps_converged(g, &o, 0.0, 1.0, 11, tol, G, ng, err);
}

static void gc_test_gaps_converged(void)
{
  shw_cstub soft[2] = {{SHW_FACE_UP, 0.0, 0.004, 0.004, 1.59e9, 1180}, {SHW_FACE_DOWN, 0.0, 0.004, 0.004, 1.59e9, 1180}};
  shw_cstub glide[2] = {{SHW_FACE_UP, -0.0025, 0.002, 0.002, 0, 0}, {SHW_FACE_DOWN, 0.0025, 0.002, 0.002, 0, 0}};
  shw_cstub dimer[4] = {{SHW_FACE_UP, -0.0015, 0.001, 0.0025, 0, 0}, {SHW_FACE_UP, 0.0015, 0.001, 0.0025, 0, 0},
                        {SHW_FACE_DOWN, -0.0015, 0.001, 0.0025, 0, 0}, {SHW_FACE_DOWN, 0.0015, 0.001, 0.0025, 0, 0}};
  shw_gcell gs = gc_make(2, soft), gg = gc_make(2, glide), gd = gc_make(4, dimer);
  shw_gap *G = NULL, *G7 = NULL;
  int ng = 0, ng7 = 0, rc, i, j;
  char err[SHW_ERRLEN];
  {  /* soft: edges at the zone ends, against the paper basis */
    shw_opts op = opts(3, 100e3, SHW_METHOD_COUNT);
    shw_root *r0 = NULL, *r1 = NULL;
    int n0 = 0, n1 = 0, ok;
    double worst = 0, bars = 0, relerr = 0;
    op.basis = SHW_BASIS_PAPER;
    rc = gc_gaps_conv(&gs, 200e3, 1e-9, SHW_BASIS_AUTO, &G, &ng, err);
    if (rc == SHW_OK) rc = shw_gcell_roots_converged(&gs, 0.0, &op, 1e-6, 400, &r0, &n0, NULL, err);
    if (rc == SHW_OK) rc = shw_gcell_roots_converged(&gs, 1.0, &op, 1e-6, 400, &r1, &n1, NULL, err);
    ok = rc == SHW_OK && ng >= 3 && G[1].hi < 100e3 && G[2].lo > 120e3 && n0 >= 3 && n1 >= 2;
    if (ok) {  /* gap 1: band 1's maximum at kl = pi to band 2's minimum at 0; gap 2: band 2's maximum at pi to band 3's minimum at 0 */
      const double e[4] = {G[0].lo, G[0].hi, G[1].lo, G[1].hi}, ee[4] = {G[0].lo_err, G[0].hi_err, G[1].lo_err, G[1].hi_err};
      const shw_root *p[4] = {&r1[0], &r0[1], &r1[1], &r0[2]};
      for (i = 0; i < 4; i++) {
        double d = fabs(e[i] - p[i]->f);
        worst = fmax(worst, d);
        bars = fmax(bars, d / (ee[i] + p[i]->err));
        relerr = fmax(relerr, ee[i] / e[i]);
        if (!(d <= ee[i] + p[i]->err) || !(ee[i] > 0) || ee[i] > 1e-9 * e[i]) ok = 0;
      }
      ok = ok && G[0].lo < sqrt(1.59e9 / 1180) / (4 * 0.004) && G[1].hi > sqrt(1.59e9 / 1180) / (4 * 0.004);
    }
    check(ok, "general cell: the soft cell's converged gap edges (corner-exact) equal the paper basis' extrapolated roots at the zone ends",
          "%d gaps below 200 kHz, the local-resonance ones %.10g-%.10g, %.10g-%.10g Hz (est. rel. errors <= %.2g); max |difference| %.3g Hz = %.2f of both bars %s",
          ng, ng > 0 ? G[0].lo : 0, ng > 0 ? G[0].hi : 0, ng > 1 ? G[1].lo : 0, ng > 1 ? G[1].hi : 0, relerr, worst, bars,
          rc == SHW_OK ? "" : err);
    free(r0); free(r1);
    if (rc == SHW_OK && gc_gaps_conv(&gs, 200e3, 1e-7, SHW_BASIS_AUTO, &G7, &ng7, err) == SHW_OK) {
      int okt = ng7 == ng;
      double w = 0;
      for (i = 0; okt && i < ng; i++) {
        w = fmax(w, fmax(fabs(G7[i].lo - G[i].lo) / G7[i].lo_err, fabs(G7[i].hi - G[i].hi) / G7[i].hi_err));
        if (G7[i].band != G[i].band) okt = 0;
      }
      check(okt && w <= 1.0, "general cell: the soft cell's gap edges at --tol 1e-7 lie within their bars of those at 1e-9",
            "%d gaps, max |difference| / bar %.3g", ng7, w);
      free(G7);
    } else check(0, "general cell: the soft cell's gap edges at --tol 1e-7", "%s", err);
    free(G);
    G = NULL;
  }
  {  /* glide: gap 1's upper edge is band 3's minimum inside the zone (near kl/pi = 0.86) */
    shw_opts oe = opts(3, 330e3, SHW_METHOD_COUNT);
    double fK[21], kb = 0, fb = 1e300, a2 = 0, kmin_, fmin_ = 0, d = 1e300, h = 0.02, k0 = 0.6;
    int ok = 0, jb = 0, pass;
    rc = gc_gaps_conv(&gg, 330e3, 1e-9, SHW_BASIS_AUTO, &G, &ng, err);
    if (rc == SHW_OK && ng >= 1 && G[0].band == 2) {
      ok = 1;
      for (pass = 0; pass < 2 && ok; pass++) {  /* band 3 on 0.6 <= kl/pi <= 1 by 0.02, then about its least sample by 0.002 */
        for (j = 0; j <= 20 && ok; j++) {
          shw_root *r = NULL;
          int n = 0;
          double K = fmin(k0 + h * j, 1.0);
          if (shw_gcell_roots_converged(&gg, K, &oe, 1e-10, 400, &r, &n, NULL, err) != SHW_OK || n < 3) { ok = 0; break; }
          fK[j] = r[2].f;
          if (fK[j] < fb) { fb = fK[j]; jb = j; kb = K; }
          free(r);
        }
        ok = ok && jb > 0 && jb < 20;
        if (pass == 0) { k0 = kb - 0.02; h = 0.002; fb = 1e300; }
      }
      if (ok) {  /* the parabola through the least sample and its neighbours */
        a2 = 0.5 * (fK[jb + 1] - 2 * fK[jb] + fK[jb - 1]) / (h * h);
        kmin_ = kb - 0.25 * (fK[jb + 1] - fK[jb - 1]) / h / a2;
        fmin_ = fK[jb] - a2 * (kmin_ - kb) * (kmin_ - kb);
        d = fabs(G[0].hi - fmin_);
        ok = a2 > 0 && G[0].hi <= fb + G[0].hi_err && d < 1e-8 * fmin_ && G[0].hi_err <= 1e-9 * G[0].hi;
      }
    }
    check(ok, "general cell: a glide cell's converged gap edge at a band minimum inside the zone (Brent's K, converged there)",
          "gap 1 %.10g-%.10g Hz (+- %.2g, %.2g); band 3's minimum by a parabola through converged roots at kl/pi = %.3f +- 0.002: "
          "%.10g Hz, |difference| %.2g Hz %s", ng > 0 ? G[0].lo : 0, ng > 0 ? G[0].hi : 0, ng > 0 ? G[0].lo_err : 0,
          ng > 0 ? G[0].hi_err : 0, kb, fmin_, d, rc == SHW_OK ? "" : err);
    free(G);
    G = NULL;
  }
  {  /* dimer: every converged gap is empty on a fine k grid, and its edges are touched */
    shw_opts oe = opts(3, 500e3, SHW_METHOD_COUNT);
    int ok, cnt, lo_hit, hi_hit, empty = 1, touched = 1;
    oe.basis = SHW_BASIS_EDGE;
    rc = gc_gaps_conv(&gd, 500e3, 1e-9, SHW_BASIS_AUTO, &G, &ng, err);
    ok = rc == SHW_OK && ng >= 5;
    for (i = 0; ok && i < ng; i++) {
      lo_hit = hi_hit = 0;
      for (j = 0; j <= 50; j++) {
        double K = j / 50.0;
        shw_gcell_count(&gd, K, &oe, 0.5 * (G[i].lo + G[i].hi), &cnt, err);
        if (cnt != G[i].band) empty = 0;
        shw_gcell_count(&gd, K, &oe, G[i].lo * (1 - 1e-6), &cnt, err);
        if (cnt < G[i].band) lo_hit = 1;  /* band `band` reaches the lower edge somewhere */
        shw_gcell_count(&gd, K, &oe, G[i].hi * (1 + 1e-6), &cnt, err);
        if (cnt > G[i].band) hi_hit = 1;
      }
      if (!lo_hit || !hi_hit) touched = 0;
    }
    check(ok && empty && touched, "general cell: the dimer's converged gaps are empty at 51 k and their bands come within 1e-6 of both edges",
          "%d gaps below 500 kHz, the first %.10g-%.10g Hz (+- %.2g, %.2g) %s", ng, ng > 0 ? G[0].lo : 0, ng > 0 ? G[0].hi : 0,
          ng > 0 ? G[0].lo_err : 0, ng > 0 ? G[0].hi_err : 0, rc == SHW_OK ? "" : err);
    free(G);
  }
}

/* Stubs of one face touching across the cell boundary (one ending at +l/2,
** the next starting at -l/2) are one stub of the periodic plate, refused
** as stubs touching inside the cell are (shw_gcell_check); a slit between
** them, stubs of the two faces at the boundary, and a single stub of
** width l (the paper's w = l) are cells. */
static void gc_test_boundary(void)
{
  static const struct { int n; shw_cstub st[3]; int ok; const char *want; } cases[] = {
    {2, {{SHW_FACE_UP, -0.0045, 0.001, 0.002, 0, 0}, {SHW_FACE_UP, 0.0045, 0.001, 0.002, 0, 0}}, 0, "across the cell boundary"},
    {2, {{SHW_FACE_DOWN, 0.004, 0.002, 0.002, 0, 0}, {SHW_FACE_DOWN, -0.0045, 0.001, 0.001, 1.59e9, 1180}}, 0, "across the cell boundary"},
    {3, {{SHW_FACE_UP, 0.0035, 0.003, 0.002, 0, 0}, {SHW_FACE_DOWN, 0, 0.002, 0.002, 0, 0}, {SHW_FACE_UP, -0.0049, 0.0002, 0.003, 0, 0}},
     0, "stubs[0] and stubs[2] touch across"},
    {2, {{SHW_FACE_UP, 0, 0.01, 0.002, 0, 0}, {SHW_FACE_UP, 0.003, 0.001, 0.002, 0, 0}}, 0, "overlap or touch"},
    {2, {{SHW_FACE_UP, -0.0045, 0.001, 0.002, 0, 0}, {SHW_FACE_UP, 0.0045, 0.00099999, 0.002, 0, 0}}, 1, ""},  /* a slit of 1e-6 l */
    {2, {{SHW_FACE_UP, -0.0045, 0.001, 0.002, 0, 0}, {SHW_FACE_DOWN, 0.0045, 0.001, 0.002, 0, 0}}, 1, ""},    /* two faces */
    {1, {{SHW_FACE_UP, 0, 0.01, 0.002, 0, 0}}, 1, ""},                                                        /* w = l */
  };
  int i, ok = 1;
  char err[SHW_ERRLEN], why[300] = "";
  for (i = 0; i < (int)(sizeof cases / sizeof cases[0]); i++) {
    shw_gcell g = gc_make(cases[i].n, cases[i].st);
    int rc;
    err[0] = '\0';
    rc = shw_gcell_check(&g, err);
    if ((rc == SHW_OK) != cases[i].ok || (!cases[i].ok && (rc != SHW_EINPUT || !strstr(err, cases[i].want)))) {
      ok = 0;
      snprintf(why, sizeof why, "case %d: status %d '%.200s'", i, rc, err);
    }
  }
  check(ok, "general cell: stubs of one face touching across the cell boundary are refused (one stub of the periodic plate), a slit, two faces and w = l are not",
        "%d cells %s", (int)(sizeof cases / sizeof cases[0]), why);
  {  /* the single stub of width l is the paper's cell of w_up = l (traction-free walls: cracks at +-l/2), in both bases */
    shw_cell c;
    shw_gcell g;
    shw_opts o = opts(10, 300e3, SHW_METHOD_COUNT);
    shw_root *a = NULL, *b = NULL;
    int na = 0, nb = 0, ib, okb = 1;
    double d = 0, worst = 0;
    shw_cell_default(&c);
    c.d_up = 0.002; c.w_up = c.l; c.d_down = c.w_down = 0.0;
    shw_gcell_from_cell(&c, &g);
    double dedge = 0;
    for (ib = 0; ib < 2; ib++) {  /* the corner-exact basis: the paper cell has the slit's functions (Part 10, exact at
                                     nedge 8), Part 12b the corner's, algebraic at w = l: 1.3e-6 at nedge 32 */
      shw_opts og = o;
      o.basis = og.basis = ib ? SHW_BASIS_EDGE : SHW_BASIS_PAPER;
      if (ib) og.nedge = 32;
      if (shw_roots(&c, 0.5, &o, &a, &na, NULL, err) != SHW_OK || shw_gcell_roots(&g, 0.5, &og, &b, &nb, NULL, err) != SHW_OK) okb = 0;
      else if ((d = gc_roots_diff(a, na, b, nb, 0)) < 0 || d > (ib ? 5e-6 : 1e-12) || na < 3) okb = 0;
      if (ib) dedge = d; else worst = d;
      free(a); free(b);
      a = b = NULL;
    }
    check(okb, "general cell: a single stub of width l gives the paper cell's roots (w_up = l): paper basis to 1e-12, corner-exact within Part 12b's corner functions at nedge 32",
          "%d roots at kl/pi = 0.5 below 300 kHz, max rel. difference %.2g (paper basis), %.2g (corner-exact: the slit's functions "
          "against Part 12b's corner functions)", na, worst, dedge);
  }
}

/* The corner-exact basis' error estimates are honest: the irregular
** three-material cell's roots converged to 1e-6 lie within their err of the
** same roots converged to 1e-11 (another level of mouth functions). */
static void gc_test_edge_bars(void)
{
  shw_cstub st[3] = {
    {SHW_FACE_UP, -0.0025, 0.002, 0.003, 80e9, 7850}, {SHW_FACE_UP, 0.002, 0.001, 0.002, 0, 0},
    {SHW_FACE_DOWN, 0.001, 0.003, 0.0015, 1.59e9, 1180}};
  shw_gcell g = gc_make(3, st);
  shw_opts o = opts(3, 500e3, SHW_METHOD_COUNT);
  shw_root *a = NULL, *b = NULL;
  int na = 0, nb = 0, i, ok;
  double worst = 0, moved = 0;
  char err[SHW_ERRLEN];
  ok = shw_gcell_roots_converged(&g, 0.3, &o, 1e-6, 400, &a, &na, NULL, err) == SHW_OK &&
       shw_gcell_roots_converged(&g, 0.3, &o, 1e-11, 400, &b, &nb, NULL, err) == SHW_OK && na == nb && na >= 8;
  for (i = 0; ok && i < na; i++) {
    double d = fabs(a[i].f - b[i].f);
    if (!(d <= a[i].err) || !(b[i].err <= 1e-11 * b[i].f)) ok = 0;
    worst = fmax(worst, d / a[i].err);
    moved = fmax(moved, d / b[i].f);
  }
  check(ok && moved > 0, "general cell: the corner-exact error bars are honest: an irregular cell's roots to 1e-6 lie within their err of those to 1e-11",
        "%d roots at kl/pi = 0.3: max |f(1e-6) - f(1e-11)| = %.2g relative, %.2g of the 1e-6 bars", na, moved, worst);
  free(a); free(b);
}

/* The bimaterial corner exponent: mu_s tan(lambda pi/2) + mu tan(lambda pi) = 0. */
static void gc_test_corner(void)
{
  static const double rs[5] = {1e-3, 0.06, 1.0, 3.04, 1e3};
  double worst = 0, l1 = gcell_corner_lambda(1.0), prev = 2.0;
  int i, mono = 1;
  for (i = 0; i < 5; i++) {
    double lam = gcell_corner_lambda(rs[i]), res = rs[i] * tan(lam * PI / 2) + tan(lam * PI);
    double scale = rs[i] * fabs(tan(lam * PI / 2)) + fabs(tan(lam * PI)) + 1.0;
    worst = fmax(worst, fabs(res) / scale);
    if (!(lam < prev && lam > 0.5 && lam < 1.0)) mono = 0;
    prev = lam;
  }
  check(fabs(l1 - 2.0 / 3.0) < 1e-14 && worst < 1e-12 && mono && gcell_corner_lambda(1e-6) > 0.999 && gcell_corner_lambda(1e6) < 0.501,
        "general cell: the corner exponent of the bimaterial 270-degree corner solves its equation, 2/3 for one material",
        "lambda(1) - 2/3 = %.2g, residual %.2g, falling from 1 (soft) to 1/2 (rigid): %.4f .. %.4f", l1 - 2.0 / 3.0, worst,
        gcell_corner_lambda(1e-6), gcell_corner_lambda(1e6));
}

/* Mode shapes: the paper cell's general mode equals shw_mode_new's; the
** displacement is continuous across each mouth of a three-material cell. */
static void gc_test_modes(void)
{
  shw_cell c = cell_unequal();
  shw_gcell g;
  shw_opts o = opts(10, 500e3, SHW_METHOD_COUNT);
  shw_mode *a, *b;
  char err[SHW_ERRLEN];
  double worst = 0, jump = 0;
  int i, j, rc;
  shw_gcell_from_cell(&c, &g);
  rc = shw_mode_new(&c, 0.37, &o, 3, &a, err) | shw_gcell_mode_new(&g, 0.37, &o, 3, &b, err);
  if (rc != SHW_OK) { check(0, "general cell: mode shapes", "%s", err); return; }
  for (i = 0; i <= 20; i++)
    for (j = 0; j <= 20; j++) {
      double x1 = -c.h - c.d_down + (2 * c.h + c.d_up + c.d_down) * i / 20.0, x2 = -0.5 * c.l + c.l * j / 20.0, r1, i1, r2, i2;
      int in1 = shw_mode_eval(a, x1, x2, &r1, &i1), in2 = shw_mode_eval(b, x1, x2, &r2, &i2);
      if (in1 != in2) worst = 1;
      else worst = fmax(worst, hypot(r1 - r2, i1 - i2));
    }
  check(worst < 1e-8 && shw_mode_freq(a) == shw_mode_freq(b), "general cell: the unequal paper cell's mode shape equals shw_mode_new's",
        "band 3 at kl/pi = 0.37, N = 10: max |u difference| %.2g (max |u| = 1)", worst);
  shw_mode_free(a); shw_mode_free(b);
  {
    shw_cstub st[3] = {
      {SHW_FACE_UP, -0.0025, 0.002, 0.003, 80e9, 7850}, {SHW_FACE_UP, 0.002, 0.001, 0.002, 0, 0},
      {SHW_FACE_DOWN, 0.001, 0.003, 0.0015, 1.59e9, 1180}};
    shw_gcell gi = gc_make(3, st);
    shw_opts o2 = opts(30, 500e3, SHW_METHOD_COUNT);
    if (shw_gcell_mode_new(&gi, 0.3, &o2, 2, &b, err) != SHW_OK) { check(0, "general cell: mouth continuity", "%s", err); return; }
    for (i = 0; i < 3; i++)
      for (j = 1; j < 8; j++) {  /* points across each mouth, away from its corners */
        const shw_cstub *s = &gi.stubs[i];
        double x2 = s->x - 0.5 * s->w + s->w * j / 8.0, y = s->face * gi.h, e = 1e-9 * gi.l, r1, i1, r2, i2;
        shw_mode_eval(b, y - s->face * e, x2, &r1, &i1);  /* the plate */
        shw_mode_eval(b, y + s->face * e, x2, &r2, &i2);  /* the stub */
        jump = fmax(jump, hypot(r1 - r2, i1 - i2));
      }
    check(jump < 2e-2, "general cell: a three-material cell's mode is continuous across its mouths",
          "band 2 at kl/pi = 0.3, N = 30: max |u(plate) - u(stub)| = %.2g (max |u| = 1; the series' truncation)", jump);
    shw_mode_free(b);
  }
}

/* Writes text into path. */
static void gc_write(const char *path, const char *text)
{
  FILE *f = fopen(path, "wb");
  if (f) { fputs(text, f); fclose(f); }
}

/* The cell file and --cell: the reader's refusals (exit 2, one line, no
** output file), the paper's cell as a file byte for byte as --d/--w. */
static void gc_test_cli(void)
{
  static const struct { const char *text, *extra, *want; } bad[] = {
    {"face,x_center_m,width_m,height_m\nup,0,0.004,0.002\nup,0.003,0.002,0.002\n", "", "overlaps or touches"},
    {"face,x_center_m,width_m,height_m\nup,-0.002,0.002,0.002\nup,0.0,0.002,0.002\n", "", "overlaps or touches"},
    {"face,x_center_m,width_m,height_m\nup,0.0045,0.002,0.002\n", "", "crosses the cell boundary"},
    {"face,x_center_m,width_m,height_m\nup,-0.0045,0.001,0.002\nup,0.0045,0.001,0.002\n", "", "across the cell boundary"},
    {"face,x_center_m,width_m,height_m\ndown,0.004,0.002,0.002\nup,0,0.002,0.002\ndown,-0.0035,0.003,0.001\n", "",
     "across the cell boundary"},
    {"face,x_center_m,width_m,height_m\nside,0,0.002,0.002\n", "", "face must be up or down"},
    {"x,w,d\nup,0,0.002,0.002\n", "", "the header must be"},
    {"face,x_center_m,width_m,height_m\nup,0,0.002\n", "", "truncated"},
    {"face,x_center_m,width_m,height_m\nup,0,0.002,-1\n", "", "height_m must be"},
    {"face,x_center_m,width_m,height_m,mu_Pa,rho_kg_m3\nup,0,0.002,0.002,abc,1\n", "", "not a number"},
    {"face,x_center_m,width_m,height_m\nup,0,0.002,0.002\n", "--d 0.002", "drop --d"},
    {"face,x_center_m,width_m,height_m\nup,0,0.002,0.002\n", "--w-down 0.002", "drop --w-down"},
  };
  static const char *cmds[3] = {"roots", "bands --kpts 3", "gaps --kpts 3"};
  char args[512], line[600];
  int i, ok = 1, rc;
  for (i = 0; i < (int)(sizeof bad / sizeof bad[0]); i++) {
    FILE *f;
    gc_write("test_gc_bad.csv", bad[i].text);
    remove("test_gc_out.csv");
    snprintf(args, sizeof args, "%s --cell test_gc_bad.csv %s --out test_gc_out.csv", cmds[i % 3], bad[i].extra);
    rc = run(args, "test_gc_stdout.txt", "test_gc_stderr.txt");
    f = fopen("test_gc_stderr.txt", "rb");
    line[0] = '\0';
    if (f) { if (!fgets(line, sizeof line, f)) line[0] = '\0'; fclose(f); }
    if (rc != 2 || !strstr(line, bad[i].want) || !strstr(line, "--cell") || file_size("test_gc_out.csv") >= 0 ||
        file_size("test_gc_stdout.txt") != 0) {
      ok = 0;
      printf("# case %d: exit %d, stderr '%s'\n", i, rc, line);
    }
  }
  rc = run("sweep --cell data/cells/paper.csv --param d --from 0 --to 0.004 --steps 3", "test_gc_stdout.txt", "test_gc_stderr.txt");
  if (rc != 2 || file_size("test_gc_stdout.txt") != 0) ok = 0;
  rc = run("cbands --cell data/cells/soft.csv --fmin 1e5 --fmax 1e5", "test_gc_stdout.txt", "test_gc_stderr.txt");
  if (rc != 2 || file_size("test_gc_stdout.txt") != 0 || file_lines("test_gc_stderr.txt") != 1) ok = 0;
  check(ok, "--cell: bad cell files and flag clashes refused (exit 2, one line naming --cell, nothing written); sweep refuses --cell, cbands a stub of another material", NULL);
  {  /* the paper's cell as a file: the same bytes as --d/--w */
    static const char *same[][2] = {
      {"roots --cell data/cells/paper.csv --N 9 --k 0.3", "roots --N 9 --k 0.3"},
      {"bands --cell data/cells/paper.csv --kpts 5", "bands --kpts 5"},
      {"gaps --cell data/cells/paper.csv --kpts 11", "gaps --kpts 11"},
      {"table --cell data/cells/paper.csv --nmax 4", "table --nmax 4"},
      {"roots --cell data/cells/paper.csv --basis paper --converge --tol 1e-4 --fmax 300e3", "roots --basis paper --converge --tol 1e-4 --fmax 300e3"},
      {"roots --cell data/cells/paper.csv --basis edge --k 0.3", "roots --basis edge --k 0.3"},
      {"roots --cell data/cells/paper.csv --converge --tol 1e-9 --k 1", "roots --converge --tol 1e-9 --k 1"},
      {"gaps --cell data/cells/paper.csv --converge --kpts 11", "gaps --converge --kpts 11"},
    };
    int okb = 1;
    for (i = 0; i < (int)(sizeof same / sizeof same[0]); i++) {
      int r1 = run(same[i][0], "test_gc_a.txt", "test_gc_stderr.txt"), r2 = run(same[i][1], "test_gc_b.txt", "test_gc_stderr.txt");
      FILE *fa = fopen("test_gc_a.txt", "rb"), *fb = fopen("test_gc_b.txt", "rb");
      int ca = 0, cb = 0, eq = fa && fb && r1 == 0 && r2 == 0;
      while (eq && (ca = getc(fa)) == (cb = getc(fb)) && ca != EOF) ;
      if (!eq || ca != cb) { okb = 0; printf("# differs: %s\n", same[i][0]); }
      if (fa) fclose(fa);
      if (fb) fclose(fb);
    }
    check(okb, "--cell: the paper's cell as a cell file gives the bytes of --d/--w in both bases (roots, bands, gaps, table; roots and gaps --converge)", NULL);
  }
  rc = run("mode --cell data/cells/irregular.csv --N 8 --band 2 --k 0.3 --csv test_gc_mode.csv", "test_gc_stdout.txt", "test_gc_stderr.txt");
  check(rc == 0 && file_lines("test_gc_mode.csv") > 1000, "mode --cell: the mode shape of an irregular cell as CSV", "exit %d, %d lines", rc,
        file_lines("test_gc_mode.csv"));
  remove("test_gc_bad.csv"); remove("test_gc_out.csv"); remove("test_gc_stdout.txt"); remove("test_gc_stderr.txt");
  remove("test_gc_a.txt"); remove("test_gc_b.txt"); remove("test_gc_mode.csv");
}

/* The FreeFEM references of test/fem/results/gcell_*.csv (gcell.edp,
** mesh-extrapolated by gcell_fem.sh) against --converge in the paper basis,
** within both error bars: the two cells whose mesh study converges at the
** order 4 it should (dimer, soft); the glide and irregular cells' FEM
** levels are not monotone (NOTES), so their results are kept, not tested. */
static void gc_test_fem(void)
{
  static const struct { const char *fem, *cell; double K; int paper; } cases[] = {
    {"test/fem/results/gcell_dimer_K0.5.csv", "data/cells/dimer.csv", 0.5, 1},
    {"test/fem/results/gcell_soft_K1.csv", "data/cells/soft.csv", 1.0, 1},
    {"test/fem/results/gcell_glide_K0.6.csv", "data/cells/glide.csv", 0.6, 0},
    {"test/fem/results/gcell_irregular_K0.3.csv", "data/cells/irregular.csv", 0.3, 0},
  };
  int i, j, ib, ok = 1, modes[2] = {0, 0};
  double worst[2] = {0, 0}, worst_rel[2] = {0, 0};
  char err[SHW_ERRLEN], why[256] = "";
  for (i = 0; i < (int)(sizeof cases / sizeof cases[0]); i++)
    for (ib = 0; ib < 2; ib++) {  /* ib 0: the paper basis extrapolated to 1e-4; 1: the corner-exact basis to 1e-9 */
      double f[16], e[16];
      int nf = read_fem(cases[i].fem, f, e, 16), n, rc;
      shw_cell c;
      shw_gcell g;
      shw_opts o = opts(3, 500e3, SHW_METHOD_COUNT);
      shw_root *r;
      if (ib == 0 && !cases[i].paper) continue;  /* the paper basis off the mirror: tens of seconds */
      shw_cell_default(&c);
      if ((rc = shw_gcell_read(cases[i].cell, c.l, c.h, c.mu, c.rho, &g, err)) == SHW_OK) {
        o.basis = ib ? SHW_BASIS_EDGE : SHW_BASIS_PAPER;
        rc = shw_gcell_roots_converged(&g, cases[i].K, &o, ib ? 1e-9 : 1e-4, 400, &r, &n, NULL, err);
      }
      if (nf < 5 || rc != SHW_OK) {
        ok = 0;
        snprintf(why, sizeof why, "%s: %d FEM rows, rc %d %.120s", cases[i].fem, nf, rc, rc ? err : "");
        if (rc == SHW_OK) free(r);
        continue;
      }
      for (j = 0; j < nf && j < n; j++) {
        double d = fabs(r[j].f - f[j]), bar = e[j] + r[j].err + 1e-12 * f[j];
        modes[ib]++;
        if (d > bar) { ok = 0; snprintf(why, sizeof why, "%s mode %d: %.9g vs FEM %.9g +- %.2g", cases[i].fem, j + 1, r[j].f, f[j], e[j]); }
        if (bar > 0 && d / bar > worst[ib]) worst[ib] = d / bar;
        if (f[j] > 0 && d / f[j] > worst_rel[ib]) worst_rel[ib] = d / f[j];
      }
      free(r);
    }
  check(ok && modes[0] >= 14 && modes[1] >= 28,
        "general cell: --converge (both bases) agrees with FreeFEM (gcell.edp, mesh-extrapolated) within both error bars",
        "paper basis: %d modes of a dimer (kl/pi = 0.5) and an epoxy-stub cell (kl/pi = 1), max |difference| %.2g relative, "
        "%.2g of the bars; corner-exact: %d modes of those, a glide (0.6) and an irregular three-material cell (0.3), %.2g "
        "relative, %.2g of the bars %s", modes[0], worst_rel[0], worst[0], modes[1], worst_rel[1], worst[1], why);
}

/* The graded plate's per-face --stubs format: a chain of identical cells
** in it gives the 5-column file's bytes; a glide chain conserves energy;
** cg, cbands and stubs of another material refuse it. */
static void gc_test_graded_faces(void)
{
  FILE *f5 = fopen("test_gc_five.csv", "wb"), *ff = fopen("test_gc_faces.csv", "wb"), *fg = fopen("test_gc_glide.csv", "wb");
  int j, rc1, rc2, rc3, same = 0, n = 0, ok = 1;
  double worst_rt = 0, worst_te = 0;
  if (!f5 || !ff || !fg) { if (f5) fclose(f5); if (ff) fclose(ff); if (fg) fclose(fg); check(0, "graded per-face stubs", "cannot write"); return; }
  fprintf(f5, "x_center_m,d_up_m,w_up_m,d_down_m,w_down_m\n");
  fprintf(ff, "# the same chain, one row per stub\nface,x_center_m,width_m,height_m\n");
  fprintf(fg, "face,x_center_m,width_m,height_m\n");
  for (j = 1; j <= 20; j++) {
    fprintf(f5, "%.6f,0.002,0.002,0.002,0.002\n", (j - 0.5) * 0.01);
    fprintf(ff, "up,%.6f,0.002,0.002\ndown,%.6f,0.002,0.002\n", (j - 0.5) * 0.01, (j - 0.5) * 0.01);
    fprintf(fg, "up,%.6f,0.002,0.002\ndown,%.6f,0.002,0.002\n", (j - 0.5) * 0.01, j * 0.01);
  }
  fclose(f5); fclose(ff); fclose(fg);
  rc1 = run("graded --stubs test_gc_five.csv --fmin 50e3 --fmax 200e3 --df 10e3 --quiet --out test_gc_a.csv", "test_gc_stdout.txt", "test_gc_stderr.txt");
  rc2 = run("graded --stubs test_gc_faces.csv --fmin 50e3 --fmax 200e3 --df 10e3 --quiet --out test_gc_b.csv", "test_gc_stdout.txt", "test_gc_stderr.txt");
  rc3 = run("graded --stubs test_gc_glide.csv --fmin 50e3 --fmax 200e3 --df 10e3 --quiet --out test_gc_c.csv", "test_gc_stdout.txt", "test_gc_stderr.txt");
  {
    FILE *a = fopen("test_gc_a.csv", "rb"), *b = fopen("test_gc_b.csv", "rb");
    int ca = 0, cb = 0;
    if (a && b) {
      while ((ca = getc(a)) == (cb = getc(b)) && ca != EOF) continue;
      same = ca == cb;
    }
    if (a) fclose(a);
    if (b) fclose(b);
  }
  {
    FILE *c = fopen("test_gc_c.csv", "rb");
    char line[512];
    if (c) {
      while (fgets(line, sizeof line, c)) {
        double fr, A, B, C, D, E, R, T;
        if (sscanf(line, "%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf", &fr, &A, &B, &C, &D, &E, &R, &T) != 8) continue;
        worst_rt = fmax(worst_rt, fabs(R + T - 1));
        worst_te = fmax(worst_te, fabs(T - E * E));
        n++;
      }
      fclose(c);
    }
  }
  check(rc1 == 0 && rc2 == 0 && same, "graded --stubs per-face: a chain of 20 paper cells gives the bytes of the 5-column file", "exit %d, %d", rc1, rc2);
  check(rc3 == 0 && n == 16 && worst_rt < 1e-8 && worst_te < 1e-8, "graded --stubs per-face: a glide chain (lower stubs half a period on) conserves energy, T = |u_E|^2",
        "%d frequencies: max |R + T - 1| = %.2g, max |T - |u_E|^2| = %.2g", n, worst_rt, worst_te);
  {  /* the glide chain in the 5-column format (a row per stub, the other face empty): the same plate, the same bytes */
    FILE *g5 = fopen("test_gc_five.csv", "wb"), *a, *b;
    int ca = 0, cb = 0, rc4 = -1, same2 = 0;
    if (g5) {
      fprintf(g5, "x_center_m,d_up_m,w_up_m,d_down_m,w_down_m\n");
      for (j = 1; j <= 20; j++) fprintf(g5, "%.6f,0.002,0.002,0,0\n%.6f,0,0,0.002,0.002\n", (j - 0.5) * 0.01, j * 0.01);
      fclose(g5);
      rc4 = run("graded --stubs test_gc_five.csv --fmin 50e3 --fmax 200e3 --df 10e3 --quiet --out test_gc_a.csv", "test_gc_stdout.txt",
                "test_gc_stderr.txt");
    }
    a = fopen("test_gc_a.csv", "rb");
    b = fopen("test_gc_c.csv", "rb");
    if (a && b && rc4 == 0) { while ((ca = getc(a)) == (cb = getc(b)) && ca != EOF) continue; same2 = ca == cb; }
    if (a) fclose(a);
    if (b) fclose(b);
    check(rc3 == 0 && rc4 == 0 && same2, "graded --stubs per-face: the glide chain gives the bytes of its 5-column file (one face per row)",
          "exit %d, %d", rc3, rc4);
  }
  gc_write("test_gc_mat.csv", "face,x_center_m,width_m,height_m,mu_Pa,rho_kg_m3\nup,0.005,0.002,0.002,1e9,1000\n");
  remove("test_gc_out.csv");
  if (run("cg --stubs test_gc_faces.csv --freqs 80e3 --out test_gc_out.csv", "test_gc_stdout.txt", "test_gc_stderr.txt") != 2) ok = 0;
  if (run("cbands --stubs test_gc_faces.csv --out test_gc_out.csv", "test_gc_stdout.txt", "test_gc_stderr.txt") != 2) ok = 0;
  if (run("graded --stubs test_gc_mat.csv --out test_gc_out.csv", "test_gc_stdout.txt", "test_gc_stderr.txt") != 2) ok = 0;
  if (run("pulse --stubs test_gc_mat.csv --f0 80e3 --receivers 0.1 --tmax 2e-4 --out test_gc_out.csv", "test_gc_stdout.txt", "test_gc_stderr.txt") != 2) ok = 0;
  check(ok && file_size("test_gc_out.csv") < 0, "graded --stubs per-face: cg and cbands refuse it, graded and pulse refuse stubs of another material (exit 2, nothing written)", NULL);
  remove("test_gc_five.csv"); remove("test_gc_faces.csv"); remove("test_gc_glide.csv"); remove("test_gc_mat.csv");
  remove("test_gc_a.csv"); remove("test_gc_b.csv"); remove("test_gc_c.csv"); remove("test_gc_out.csv");
  remove("test_gc_stdout.txt"); remove("test_gc_stderr.txt");
}

/* An independent formulation: the segment model of the graded plate
** (shw_gcell_cbands, mode matching along x2) at the glide cell's converged
** roots at kl/pi = 0.6 finds a travelling Bloch wave whose k l / pi tends
** to 0.6 as its truncation M0 doubles. */
static void gc_test_cbands(void)
{
  shw_cstub st[2] = {{SHW_FACE_UP, -0.0025, 0.002, 0.002, 0, 0}, {SHW_FACE_DOWN, 0.0025, 0.002, 0.002, 0, 0}};
  shw_gcell g = gc_make(2, st);
  shw_opts o = opts(3, 280e3, SHW_METHOD_COUNT);
  shw_root *r;
  int n, i, q, lev, ok = 1;
  double dK[3][4], f[4];
  char err[SHW_ERRLEN];
  o.basis = SHW_BASIS_PAPER;
  if (shw_gcell_roots_converged(&g, 0.6, &o, 1e-4, 400, &r, &n, NULL, err) != SHW_OK || n < 4) { check(0, "general cell: segment model", "%s", err); return; }
  for (i = 0; i < 4; i++) f[i] = r[i].f;
  free(r);
  for (lev = 0; lev < 3; lev++) {
    shw_bloch w[4 * 4];
    if (shw_gcell_cbands(&g, 16 << lev, 0.0, 4, f, 4, w, err) != SHW_OK) { ok = 0; break; }
    for (i = 0; i < 4; i++) {
      dK[lev][i] = 1.0;
      for (q = 0; q < 4; q++)
        if (w[i * 4 + q].im_k < 1e-6 && fabs(w[i * 4 + q].re_kl_over_pi - 0.6) < fabs(dK[lev][i])) dK[lev][i] = w[i * 4 + q].re_kl_over_pi - 0.6;
    }
  }
  for (i = 0; ok && i < 4; i++)
    if (!(fabs(dK[2][i]) < fabs(dK[1][i]) && fabs(dK[1][i]) < fabs(dK[0][i]) && fabs(dK[2][i]) < 2e-3)) ok = 0;
  check(ok, "general cell: the segment model (shw_gcell_cbands) at a glide cell's converged roots finds k l / pi -> 0.6 as M0 doubles",
        "4 roots at kl/pi = 0.6: |k l / pi - 0.6| at M0 = 16, 32, 64: %.2g, %.2g, %.2g (root 1), %.2g, %.2g, %.2g (root 4)",
        fabs(dK[0][0]), fabs(dK[1][0]), fabs(dK[2][0]), fabs(dK[0][3]), fabs(dK[1][3]), fabs(dK[2][3]));
}

static void run_gcell_tests(void)
{
  gc_test_paper();
  gc_test_symmetries();
  gc_test_glide();
  gc_test_count_scan();
  gc_test_soft();
  gc_test_gaps_converged();
  gc_test_boundary();
  gc_test_edge_bars();
  gc_test_corner();
  gc_test_modes();
  gc_test_cli();
  gc_test_graded_faces();
  gc_test_cbands();
  gc_test_fem();
}
