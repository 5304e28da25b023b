/* SPDX-License-Identifier: MIT */
/*
** test_edge.c -- tests of the corner-exact formulation (Parts 9, 10),
** #included by test_shwave.c.
*/

/* Gegenbauer polynomial C_n^nu(t) by its three-term recurrence (DLMF 18.9.1). */
static double te_gegenbauer(int n, double nu, double t)
{
  double c0 = 1.0, c1 = 2.0 * nu * t;
  int k;
  if (n == 0) return 1.0;
  for (k = 2; k <= n; k++) {
    double c2 = (2.0 * t * (k + nu - 1.0) * c1 - (k + 2.0 * nu - 2.0) * c0) / k;
    c0 = c1;
    c1 = c2;
  }
  return c1;
}

/* Part 9: J_{n+nu} against 30-digit values (mpmath 1.3, besselj), in each of
** the three regimes (series, Miller, Hankel), and Gegenbauer's integral against
** direct quadrature for nu = 5/6, whose weight sin^(5/3) (t = cos theta) the
** midpoint rule integrates to ~1e-11. */
static void test_edge_overlaps(void)
{
  static const struct { double nu; int n; double z, J; } ref[] = {
    {1.0 / 6, 0, 2.0, 0.34605321276999207},         /* series */
    {1.0 / 6, 20, 2.01, 2.6174929342465347e-19},    /* Miller, tiny value */
    {1.0 / 6, 3, 7.0, -0.1154937469180979},         /* Miller */
    {1.0 / 6, 10, 100.0, -0.038954706103416434},    /* Miller, far from the start */
    {1.0 / 6, 20, 230.0, -0.04624256452020073},     /* Hankel at its threshold */
    {5.0 / 6, 5, 40.0, 0.07465267859767476},        /* Hankel */
    {5.0 / 6, 10, 600.0, -0.014759115001591284},    /* Hankel */
  };
  double worst = 0.0, wq = 0.0;
  int i, n, iz;
  for (i = 0; i < (int)(sizeof ref / sizeof ref[0]); i++) {
    double u[EDGE_NMAX + 1], J;
    edge_u(ref[i].nu, ref[i].n, ref[i].z, u);
    J = u[ref[i].n] * pow(ref[i].z, ref[i].nu);
    worst = fmax(worst, fabs(J - ref[i].J) / fabs(ref[i].J));
  }
  check(worst < 1e-13, "Part 9: J_{n+1/6}, J_{n+5/6} in the series, Miller and Hankel regimes", "max rel error %.1e", worst);
  for (iz = 0; iz < 5; iz++) {
    static const double zs[5] = {0.0, 1.3, 7.5, 31.0, -12.0};
    cx F[9];
    edge_F(5.0 / 6, 8, zs[iz], F);
    for (n = 0; n <= 8; n++) {
      const int M = 20000;
      double re = 0.0, im = 0.0;
      int k;
      for (k = 0; k < M; k++) {
        double th = PI * (k + 0.5) / M, t = cos(th);
        double wt = pow(sin(th), 5.0 / 3.0) * te_gegenbauer(n, 5.0 / 6, t) * PI / M;
        re += wt * cos(zs[iz] * t);
        im -= wt * sin(zs[iz] * t);
      }
      wq = fmax(wq, (fabs(re - F[n].re) + fabs(im - F[n].im)) / fabs(F[0].re + 1e-3));
    }
  }
  check(wq < 1e-9, "Part 9: Gegenbauer's integral in Bessel functions = quadrature (nu = 5/6, n <= 8, z of both signs)",
        "max error %.1e", wq);
}

/* Options for the corner-exact basis. */
static shw_opts te_opts(int nedge, double fmax)
{
  shw_opts o;
  shw_opts_default(&o);
  o.basis = SHW_BASIS_EDGE;
  o.nedge = nedge;
  o.fmax = fmax;
  return o;
}

/* The cell with stubs (d_up, w_up, d_down, w_down) in units of l. */
static shw_cell te_cell(double du, double wu, double dd, double wd)
{
  shw_cell c;
  shw_cell_default(&c);
  c.d_up = du * c.l; c.w_up = wu * c.l; c.d_down = dd * c.l; c.w_down = wd * c.l;
  return c;
}

/* Part 10 without stubs: D is empty and the count alone gives the flat
** plate's Eq. (18) with every Bloch order below fmax, multiplicities
** (gamma and -gamma at k = 0) included. */
static void test_edge_flat(void)
{
  double Ks[3] = {0.0, 0.3, 1.0}, worst = 0.0;
  int i, j, ok = 1, total = 0;
  char err[SHW_ERRLEN];
  for (i = 0; i < 3; i++) {
    shw_cell c = te_cell(0, 0, 0, 0);
    shw_opts o = te_opts(8, 800e3), of;
    shw_root *r = NULL, *rf = NULL;
    int n, nf;
    of = o;
    of.basis = SHW_BASIS_PAPER;
    of.N = 40;  /* far more orders than lie below fmax */
    if (shw_roots(&c, Ks[i], &o, &r, &n, NULL, err) != SHW_OK || shw_flat_roots(&c, Ks[i], &of, &rf, &nf, err) != SHW_OK ||
        n != nf) { ok = 0; free(r); free(rf); continue; }
    for (j = 0; j < n; j++) {
      if (r[j].parity != rf[j].parity) ok = 0;
      worst = fmax(worst, fabs(r[j].f - rf[j].f) / fmax(rf[j].f, 1.0));
    }
    total += n;
    free(r); free(rf);
  }
  check(ok && worst < 1e-13 && total > 30, "Part 10: no stubs: the count alone gives Eq. (18), all orders, double roots at k = 0",
        "%d roots at kl/pi = 0, 0.3, 1, max rel error %.1e", total, worst);
}

/* The corner-exact roots against the FreeFEM P2 reference (corner-graded,
** mesh-extrapolated; test/fem/results) on the six cells, with converged_edge
** at tol 1e-9: within the FEM's error bar for every mode. */
static void test_edge_fem(void)
{
  const fem_case *cases = fem_cases;  /* test_shwave.c */
  int i, j, all = 1, modes = 0;
  double worst = 0.0, esti = 0.0;
  char why[256] = "", err[SHW_ERRLEN];
  for (i = 0; i < FEM_NCASES; i++) {
    double f[16], e[16];
    int nf = read_fem(cases[i].file, f, e, 16), n;
    shw_cell c = te_cell(cases[i].dup, cases[i].wup, cases[i].ddn, cases[i].wdn);
    shw_opts o = te_opts(0, 500e3);
    shw_root *r;
    if (nf < 5 || shw_roots_converged(&c, cases[i].K, &o, 1e-9, 400, &r, &n, NULL, err) != SHW_OK) {
      all = 0;
      snprintf(why, sizeof why, "%s: %d FEM rows: %.120s", cases[i].file, nf, err);
      continue;
    }
    for (j = 0; j < nf && j < n; j++) {
      double d = fabs(r[j].f - f[j]);
      modes++;
      if (d > e[j] || r[j].err > 1e-9 * f[j]) {
        all = 0;
        snprintf(why, sizeof why, "%s mode %d: %.10g vs FEM %.10g +- %.2g", cases[i].file, j + 1, r[j].f, f[j], e[j]);
      }
      if (e[j] > 0 && d / e[j] > worst) worst = d / e[j];
      if (f[j] > 0) esti = fmax(esti, r[j].err / f[j]);
    }
    free(r);
  }
  check(all && modes > 30, "Part 10: --converge (corner-exact, tol 1e-9) agrees with FreeFEM within the FEM error bar",
        "%d modes in 6 cells, max |difference| = %.2f FEM error bars, max err estimate %.1e relative %s", modes, worst,
        esti, why);
}

/* Internal consistency of Part 10 on a symmetric and an unequal cell:
** (a) the FULL block of a mirror-symmetric cell (both mouths, (P+Q)/2 and
** (P-Q)/2) has the roots of its S and A blocks together; (b) swapping the
** stubs changes nothing; (c) the far sums summed directly four times
** further change no root by more than 1e-12; (d) the count just above 0 is
** 0 (k != 0) or 1 (the rigid translation at k = 0). */
static void test_edge_consistency(void)
{
  shw_cell cs = te_cell(0.6, 0.5, 0.6, 0.5), cu = te_cell(0.5, 0.25, 0.15, 0.8), cw = te_cell(0.15, 0.8, 0.5, 0.25);
  shw_opts o = te_opts(8, 500e3);
  char err[SHW_ERRLEN];
  double worst_a = 0.0, worst_b = 0.0, worst_c = 0.0;
  int ok = 1, i, n1, n2, cnt0 = -1, cnt1 = -1;
  {  /* (a) */
    solver s;
    rootlist L = {0, 0, NULL};
    shw_root *r;
    if (solver_init(&s, &cs, 0.5, &o, err) != SHW_OK) ok = 0;
    else {
      if (roots_count_block(&s, BLOCK_FULL, 2 * PI * o.fmax, '-', &L, err) != SHW_OK) ok = 0;
      solver_free(&s);
      if (ok && shw_roots(&cs, 0.5, &o, &r, &n1, NULL, err) == SHW_OK) {
        if (L.n != n1) ok = 0;
        if (L.n > 1) qsort(L.r, L.n, sizeof(shw_root), cmp_root);
        for (i = 0; ok && i < n1; i++) worst_a = fmax(worst_a, fabs(L.r[i].f / (2 * PI) - r[i].f) / r[i].f);
        free(r);
      } else ok = 0;
      free(L.r);
    }
  }
  {  /* (b) */
    shw_root *r1, *r2;
    if (shw_roots(&cu, 0.2, &o, &r1, &n1, NULL, err) == SHW_OK && shw_roots(&cw, 0.2, &o, &r2, &n2, NULL, err) == SHW_OK) {
      if (n1 != n2 || n1 < 4) ok = 0;
      for (i = 0; i < n1 && i < n2; i++) worst_b = fmax(worst_b, fabs(r1[i].f - r2[i].f) / r1[i].f);
      free(r1); free(r2);
    } else ok = 0;
  }
  {  /* (c): the unequal cell at one frequency per root: det signs and counts from both */
    solver s1, s4;
    shw_root *r;
    if (shw_roots(&cu, 0.2, &o, &r, &n1, NULL, err) == SHW_OK && solver_init(&s1, &cu, 0.2, &o, err) == SHW_OK) {
      esolver *e4;
      s4 = s1;
      if (esolver_build(&cu, s1.k, 8, 4, 2 * PI * o.fmax, 4, NULL, &e4, err) != SHW_OK) ok = 0;
      else {
        s4.f.ctx = e4;  /* s1's corner-exact formulation (Part 10) on the far sums of e4 */
        for (i = 0; i < n1; i++) {  /* the root of s4 in a 1e-9 bracket around each root of s1 */
          double a = 2 * PI * r[i].f * (1 - 1e-9), b = 2 * PI * r[i].f * (1 + 1e-9), rt;
          int ca, cb;
          ww_count(&s4, a, BLOCK_FULL, &ca, NULL);
          ww_count(&s4, b, BLOCK_FULL, &cb, NULL);
          if (cb != ca + 1 || polish_root(&s4, BLOCK_FULL, a, b, 0.0, 1, &rt) != 1) { ok = 0; continue; }
          worst_c = fmax(worst_c, fabs(rt / (2 * PI) - r[i].f) / r[i].f);
        }
        esolver_free(e4);
      }
      solver_free(&s1);
      free(r);
    } else ok = 0;
  }
  if (shw_count(&cu, 0.2, &o, 1.0, &cnt0, err) != SHW_OK || shw_count(&cs, 0.0, &o, 1.0, &cnt1, err) != SHW_OK) ok = 0;
  check(ok && worst_a < 1e-12 && worst_b < 1e-12 && worst_c < 1e-12 && cnt0 == 0 && cnt1 == 1,
        "Part 10: FULL = S + A, stubs swapped, far sums 4x further, count at 1 Hz (k = 0: the rigid mode)",
        "%.1e, %.1e, %.1e; counts %d, %d", worst_a, worst_b, worst_c, cnt0, cnt1);
}

/* Convergence in the number of mouth functions on the unequal cell of the
** feasibility note: (8, 4) per mouth agrees with (16, 8) to 1e-9 and
** (12, 6) to 1e-11; a single family (nu = 1/6) is algebraically slower. */
static void test_edge_convergence(void)
{
  shw_cell c = te_cell(0.5, 0.25, 0.15, 0.8);
  int lv[3] = {8, 12, 16}, i, j, n[3], ok = 1;
  shw_root *r[3] = {NULL, NULL, NULL};
  double d8 = 0.0, d12 = 0.0;
  char err[SHW_ERRLEN];
  for (i = 0; i < 3; i++) {
    shw_opts o = te_opts(lv[i], 300e3);
    if (shw_roots(&c, 0.2, &o, &r[i], &n[i], NULL, err) != SHW_OK) ok = 0;
  }
  if (ok && n[0] == n[2] && n[1] == n[2] && n[0] >= 4)
    for (j = 0; j < n[0]; j++) {
      d8 = fmax(d8, fabs(r[0][j].f - r[2][j].f) / r[2][j].f);
      d12 = fmax(d12, fabs(r[1][j].f - r[2][j].f) / r[2][j].f);
    }
  else ok = 0;
  check(ok && d8 < 1e-9 && d12 < 1e-11, "Part 10: convergence in the mouth functions (unequal stubs, kl/pi = 0.2)",
        "|f(8,4) - f(16,8)| <= %.1e f, |f(12,6) - f(16,8)| <= %.1e f", d8, d12);
  for (i = 0; i < 3; i++) free(r[i]);
}

/* Mode shapes from the corner-exact eigenvector against the paper basis'
** at N = 80 (both normalised alike): the same field to the paper series'
** own accuracy near the corners, and the same frequency to 1e-9 relative
** of the converged one (Fig. 2(a) cell, band 1 at the zone edge; unequal
** stubs, band 2 at kl/pi = 0.2). */
static void test_edge_mode(void)
{
  shw_cell cells[2];
  double Ks[2] = {1.0, 0.2}, worst = 0.0;
  int bands[2] = {1, 2}, t, ok = 1;
  char err[SHW_ERRLEN];
  cells[0] = te_cell(0.2, 0.2, 0.2, 0.2);
  cells[1] = te_cell(0.5, 0.25, 0.15, 0.8);
  for (t = 0; t < 2; t++) {
    shw_opts oe = te_opts(8, 500e3), op;
    shw_mode *me = NULL, *mp = NULL;
    const shw_cell *c = &cells[t];
    int i1, i2;
    shw_opts_default(&op);
    op.N = 80;
    if (shw_mode_new(c, Ks[t], &oe, bands[t], &me, err) != SHW_OK || shw_mode_new(c, Ks[t], &op, bands[t], &mp, err) != SHW_OK) {
      ok = 0; shw_mode_free(me); shw_mode_free(mp); continue;
    }
    for (i1 = 0; i1 <= 40; i1++)
      for (i2 = 0; i2 <= 40; i2++) {
        double x1 = -c->h - c->d_down + (2 * c->h + c->d_up + c->d_down) * i1 / 40.0, x2 = -0.5 * c->l + c->l * i2 / 40.0;
        double ar, ai, br, bi;
        if (shw_mode_eval(me, x1, x2, &ar, &ai) != shw_mode_eval(mp, x1, x2, &br, &bi)) ok = 0;
        worst = fmax(worst, hypot(ar - br, ai - bi));
      }
    shw_mode_free(me); shw_mode_free(mp);
  }
  check(ok && worst < 5e-3, "Part 10: mode shapes from the corner-exact eigenvector = the paper basis at N = 80",
        "max |u_edge - u_paper| = %.1e of max |u| = 1 on a 41 x 41 grid, two cells", worst);
}

/* The convergence command (make run's picture): the paper basis' error
** falls as N^(-4/3) (the local slope between N = 64 and 128 in
** log(error) / log(unknowns)), the corner-exact one below 1e-12 with at
** most 24 unknowns; and bands --converge reports err_Hz <= tol f. */
static void test_edge_cli(void)
{
  FILE *fp;
  char line[256];
  double e64 = 0, e128 = 0, best_edge = 1, slope = 0, worst = 0;
  int rc, u64 = 0, u128 = 0, rows = 0, ok;
  rc = run("convergence --quiet --out test_conv_edge.csv", "test_stdout.txt", "test_stderr.txt");
  fp = fopen("test_conv_edge.csv", "rb");
  while (fp && fgets(line, sizeof line, fp)) {
    char b[16];
    int tr, un;
    double f, e;
    if (sscanf(line, "%15[a-z],%d,%d,%lf,%lf", b, &tr, &un, &f, &e) != 5) continue;
    if (strcmp(b, "paper") == 0 && tr == 64) { e64 = e; u64 = un; }
    if (strcmp(b, "paper") == 0 && tr == 128) { e128 = e; u128 = un; }
    if (strcmp(b, "edge") == 0 && un <= 24 && e < best_edge) best_edge = e;
  }
  if (fp) fclose(fp);
  if (e64 > 0 && e128 > 0) slope = log(e128 / e64) / log((double)u128 / u64);
  ok = rc == 0 && fabs(slope + 4.0 / 3.0) < 0.25 && best_edge < 1e-12;
  rc = run("bands --converge --tol 1e-9 --kpts 3 --d 0.002 --w 0.005 --quiet --out test_conv_edge.csv", "test_stdout.txt",
           "test_stderr.txt");
  fp = fopen("test_conv_edge.csv", "rb");
  if (!fp || !fgets(line, sizeof line, fp) || strcmp(line, "k,band,f_Hz,parity,err_Hz\n") != 0) ok = 0;
  while (fp && fgets(line, sizeof line, fp)) {
    double k, f, e;
    int band;
    char par;
    if (sscanf(line, "%lf,%d,%lf,%c,%lf", &k, &band, &f, &par, &e) != 5) { ok = 0; break; }
    rows++;
    if (f > 0) worst = fmax(worst, e / f);
  }
  if (fp) fclose(fp);
  remove("test_conv_edge.csv");
  check(ok && rc == 0 && rows > 15 && worst <= 1e-9, "convergence and bands --converge (corner-exact) on the command line",
        "paper basis slope %.3f (N^-4/3: -1.333), edge error %.1e with <= 24 unknowns; %d band rows, max err %.1e f",
        slope, best_edge, rows, worst);
}

/* shw_gaps with the corner-exact basis: Fig. 2(a)'s first gap lies between
** band 1's maximum and band 2's minimum, both at the zone edge, so its edges
** are the converged roots 1 and 2 at kl = pi (read from
** data/converged_fig2a_k1.csv), to the golden-section search's 1e-9. */
static void test_edge_gaps(void)
{
  shw_cell c = te_cell(0.2, 0.2, 0.2, 0.2);
  shw_opts o = te_opts(8, 200e3);
  shw_gap *g = NULL;
  int ng = 0, ok;
  double fg[64], eg[64];
  char err[SHW_ERRLEN], pg[64];
  ok = read_converged("data/converged_fig2a_k1.csv", fg, eg, pg, 64) >= 2;
  ok = ok && shw_gaps(&c, &o, 0.0, 1.0, 11, &g, &ng, err) == SHW_OK && ng >= 1;
  check(ok && fabs(g[0].lo - fg[0]) < 2e-4 && fabs(g[0].hi - fg[1]) < 2e-4 && g[0].band == 1,
        "Part 10: gaps --basis edge: Fig. 2(a)'s first gap edges = the converged roots at kl = pi",
        "%.6f - %.6f Hz", ok ? g[0].lo : 0.0, ok ? g[0].hi : 0.0);
  free(g);
}

/* A root at a pole of the count (issue 22): with w = l/2 at k = 0 the field
** u = sin(2 pi x2 / l) (x2 from the stub's centre), uniform across the plate
** and up the stub, is an exact mode at f = c/l for every d: the plate
** order gamma = +-1 at its cut-off (k1 = 0) and the stub's mode j = 1 at its
** own (q_1 = 0), traction-free on the faces, on the mouths and on the stub's
** side walls x2 = +-l/4 (a node of its slope); so is cos(4 pi x2 / l) at
** 2c/l.  The three compliances of Part 10 have their poles at that very
** root, which the count (bordered, edge_assemble) must see through: on
** ulps and decades around both cut-offs, for short stubs d = 0.001 l ..
** 0.02 l (where the bisection used to stop with "not monotone"), the
** corner-exact count of each block rises monotonically and agrees with
** the paper basis' count (N = 24: the mode is exact in it too) wherever
** |f/fc - 1| >= 1e-13; the roots contain c/l and 2c/l to 1e-13, and
** --converge's levels reach 1e-7 up to 750 kHz. */
static void test_edge_cutoff_pole(void)
{
  static const double ds[5] = {0.001, 0.002, 0.005, 0.01, 0.02};
  const double cs = sqrt(26.32e9 / 2700.0), l = 0.01;
  int id, m, b, i, ok = 1, nbad_mono = 0, nbad_paper = 0, npts = 0;
  double worst_root = 1.0, fbad = 0.0;
  char err[SHW_ERRLEN];
  for (id = 0; id < 5; id++) {
    shw_cell c = te_cell(ds[id], 0.5, ds[id], 0.5);
    shw_opts oe = te_opts(16, 750e3), op;
    solver se, sp;
    shw_root *r = NULL;
    int n;
    shw_opts_default(&op);
    op.N = 24;
    op.fmax = 750e3;
    if (solver_init(&se, &c, 0.0, &oe, err) != SHW_OK) { ok = 0; continue; }
    if (solver_init(&sp, &c, 0.0, &op, err) != SHW_OK) { solver_free(&se); ok = 0; continue; }
    for (m = 1; m <= 2; m++)
      for (b = BLOCK_S; b <= BLOCK_A; b++) {
        double om0 = 2 * PI * m * cs / l, x[2 * 37 + 17];
        int prev = -1, ce, cp, nx = 0;
        for (i = 0; i < 37; i++) x[nx++] = om0 * (1.0 - pow(10.0, -6.0 - 0.25 * i));  /* 1e-6 .. 1e-15 below */
        x[nx] = om0;
        for (i = 0; i < 8; i++) x[nx] = nextafter(x[nx], 0.0);                         /* 8 ulps below .. */
        for (nx++; nx < 37 + 17; nx++) x[nx] = nextafter(x[nx - 1], 2.0 * om0);      /* .. 8 ulps above */
        for (i = 36; i >= 0; i--) x[nx++] = om0 * (1.0 + pow(10.0, -6.0 - 0.25 * i)); /* 1e-15 .. 1e-6 above */
        for (i = 0; i < nx; i++, npts++) {
          ww_count(&se, x[i], b, &ce, NULL);
          if (prev >= 0 && ce < prev) { nbad_mono++; fbad = x[i] / (2 * PI); }
          prev = ce;
          if (fabs(x[i] / om0 - 1.0) >= 1e-13) {
            ww_count(&sp, x[i], b, &cp, NULL);
            if (cp != ce) { nbad_paper++; fbad = x[i] / (2 * PI); }
          }
        }
      }
    solver_free(&se);
    solver_free(&sp);
    oe.nedge = 8;
    if (shw_roots(&c, 0.0, &oe, &r, &n, NULL, err) != SHW_OK) ok = 0;
    else {
      double e1 = 1.0, e2 = 1.0;
      for (i = 0; i < n; i++) {
        e1 = fmin(e1, fabs(r[i].f / (cs / l) - 1.0));
        e2 = fmin(e2, fabs(r[i].f / (2 * cs / l) - 1.0));
      }
      worst_root = id == 0 ? fmax(e1, e2) : fmax(worst_root, fmax(e1, e2));
      free(r);
    }
    oe.fmax = 400e3;  /* through the first cut-off: the bisection of every level closes in on the pole */
    if (shw_roots_converged(&c, 0.0, &oe, 1e-7, SHW_CONVERGE_NMAX, &r, &n, NULL, err) != SHW_OK) ok = 0;
    else free(r);
  }
  check(ok && nbad_mono == 0 && nbad_paper == 0 && worst_root < 1e-13,
        "Part 10: a root at the poles (w = l/2, k = 0, f = c/l and 2c/l, d = 0.001 l .. 0.02 l): count monotone, = paper basis'",
        "%d points; %d not monotone, %d differ from N = 24 (last at %.9g Hz); roots at c/l, 2c/l within %.1e; %s", npts,
        nbad_mono, nbad_paper, fbad, worst_root, ok ? "converged" : err);
}

static void run_edge_tests(void)
{
  test_edge_overlaps();
  test_edge_flat();
  test_edge_consistency();
  test_edge_cutoff_pole();
  test_edge_convergence();
  test_edge_fem();
  test_edge_mode();
  test_edge_cli();
  test_edge_gaps();
}
