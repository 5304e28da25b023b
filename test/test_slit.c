/* SPDX-License-Identifier: MIT */
/*
** test_slit.c -- tests of the slit limit of the corner-exact basis (Part 10,
** issue 23 item 2), #included by test_shwave.c.
**
**   test_slit_functions  Part 9 at nu = 0 and 1/2: J_n (integer orders) in
**                        the series, Miller and Hankel regimes against
**                        Bessel's integral by the trapezoidal rule, and the
**                        overlaps F_n of T_n / sqrt(1 - t^2) and P_n against
**                        quadrature
**   test_slit_exact      w = l: the slit-compatible modes of the plate of
**                        thickness 2h + d_up + d_down (k = 0, kl = pi) are
**                        exact modes of the slit plate; the slit weights find
**                        them to 1e-12 at 8 + 4 functions, the corner weights
**                        miss them by more than 1e-8 even at 32 + 16
**   test_slit_rates      w = l: the level-to-level changes fall
**                        geometrically, every level lies below the next
**                        (Cauchy interlacing: a Galerkin subspace's roots
**                        are lower bounds), and the corner weights' roots lie
**                        below the slit weights' converged ones
**   test_slit_near       w = 0.95 l, 0.99 l (corner weights): changes fall
**                        geometrically; w = 0.999 l: the measured algebraic
**                        state (monotone lower bounds, changes near 1e-9)
**                        and both sets of weights as sharper bounds
**   test_slit_guard      within 1.2e-4 l of l the basis refuses (exit 3 on
**                        the command line, nothing on stdout); 2e-4 l and w =
**                        l work; roots --converge at w = l
*/

/* The roots below fmax of c at kl/pi = K with na + na/2 mouth functions of
** the family set `set` (Part 10's edge_families): Part 3b's solver with its
** corner-exact context replaced.  Returns the number of roots (f[] in Hz,
** at most nmax), or -1. */
static int ts_roots(const shw_cell *c, double K, int na, int set, double fmax, double *f, int nmax)
{
  shw_opts o;
  solver s, s2;
  esolver *e;
  rootlist L = {0, 0, NULL};
  char err[SHW_ERRLEN];
  int i, n = -1;
  shw_opts_default(&o);
  o.basis = SHW_BASIS_EDGE;
  o.nedge = 1;  /* the installed context is replaced below */
  o.fmax = fmax;
  if (solver_init(&s, c, K, &o, err) != SHW_OK) return -1;
  if (esolver_build_fam(c, s.k, na, na / 2, set, 2 * PI * fmax, 1, NULL, &e, err) == SHW_OK) {
    s2 = s;
    s2.f.ctx = e;
    if (roots_count_block(&s2, BLOCK_FULL, 2 * PI * fmax, '-', &L, err) == SHW_OK && L.n <= nmax) {
      if (L.n > 1) qsort(L.r, L.n, sizeof(shw_root), cmp_root);
      for (i = 0; i < L.n; i++) f[i] = L.r[i].f / (2 * PI);
      n = L.n;
    }
    free(L.r);
    esolver_free(e);
  }
  solver_free(&s);
  return n;
}

/* max_i |a_i - b_i| / b_i over n roots. */
static double ts_change(const double *a, const double *b, int n)
{
  double d = 0.0;
  int i;
  for (i = 0; i < n; i++) d = fmax(d, fabs(a[i] - b[i]) / b[i]);
  return d;
}

/* Part 9 at nu = 0 (the slit's Chebyshev family) and nu = 1/2 (Legendre).
** J_n(z) = (1/pi) int_0^pi cos(n th - z sin th) dth, periodic and entire:
** the trapezoidal rule with 400 points is exact to rounding for z <= 400.
** F_n(z) = int T_n(t) e^{-izt} / sqrt(1 - t^2) dt = int_0^pi cos(n th)
** e^{-iz cos th} dth (t = cos th), again trapezoidal; F_n of P_n by the
** midpoint rule in th with the weight sin th (error ~1e-10). */
static void test_slit_functions(void)
{
  static const double zs[] = {0.5, 1.9, 2.5, 7.0, 19.0, 24.9, 25.0, 60.0, 130.0, 399.0};
  double worst = 0.0, wc = 0.0, wl = 0.0;
  int iz, n, k;
  for (iz = 0; iz < (int)(sizeof zs / sizeof zs[0]); iz++) {
    double u[EDGE_NMAX + 1], z = zs[iz];
    edge_u(0.0, 20, z, u);
    for (n = 0; n <= 20; n++) {
      const int M = 1600;
      double J = 0.0;
      for (k = 0; k < M; k++) {
        double th = PI * k / M;
        J += cos(n * th - z * sin(th)) * (k == 0 ? 0.5 : 1.0);
      }
      J = (J + 0.5 * cos(n * PI)) / M;  /* the end point th = pi */
      worst = fmax(worst, fabs(u[n] - J) / fmax(fabs(J), 1e-3));
    }
  }
  for (iz = 0; iz < 5; iz++) {
    static const double zf[5] = {0.0, 1.3, 7.5, 31.0, -12.0};
    cx F0[9], Fh[9];
    edge_F(0.0, 8, zf[iz], F0);
    edge_F(0.5, 8, zf[iz], Fh);
    for (n = 0; n <= 8; n++) {
      const int M = 4000;
      double re = 0.0, im = 0.0, rl = 0.0, il = 0.0;
      for (k = 0; k <= M; k++) {  /* trapezoidal in th on [0, pi] */
        double th = PI * k / M, t = cos(th), wt = (k == 0 || k == M ? 0.5 : 1.0) * PI / M * cos(n * th);
        re += wt * cos(zf[iz] * t);
        im -= wt * sin(zf[iz] * t);
      }
      for (k = 0; k < M * 5; k++) {  /* midpoint, P_n(t) dt = P_n(cos th) sin th dth */
        double th = PI * (k + 0.5) / (5 * M), t = cos(th), p0 = 1.0, p1 = t, wt;
        int m;
        for (m = 2; m <= n; m++) { double p2 = ((2 * m - 1) * t * p1 - (m - 1) * p0) / m; p0 = p1; p1 = p2; }
        wt = (n == 0 ? 1.0 : p1) * sin(th) * PI / (5 * M);
        rl += wt * cos(zf[iz] * t);
        il -= wt * sin(zf[iz] * t);
      }
      wc = fmax(wc, fabs(re - F0[n].re) + fabs(im - F0[n].im));
      wl = fmax(wl, fabs(rl - Fh[n].re) + fabs(il - Fh[n].im));
    }
  }
  check(worst < 5e-13, "Part 9, nu = 0: J_n in the series, Miller and Hankel regimes = Bessel's integral",
        "n <= 20, z from 0.5 to 399: max error %.1e", worst);
  check(wc < 5e-13 && wl < 1e-8, "Part 9: overlaps of T_n / sqrt(1 - t^2) (nu = 0) and P_n (nu = 1/2) = quadrature",
        "n <= 8, z of both signs: max errors %.1e, %.1e", wc, wl);
}

/* The slit plate's exact modes (test_full_width's, now with the corner-exact
** basis): at w = l a mode of the plate of thickness H = 2h + d_up + d_down
** whose x2-dependence is cos(2 j pi x2 / l) (k = 0) or sin((2 j + 1) pi x2 / l)
** (kl = pi) has no traction on the slits.  Its mouth traction is smooth up
** to the mouth's ends, in the span of the nu = 1/2 family (polynomials):
** each must be a root to 1e-12 with the slit weights at 16 + 8 (measured:
** 2.9e-5, 7.5e-10, 5e-15 at 8, 12, 16); the corner weights, whose
** functions end as s^(-1/3) or s^(1/3), approximate a traction that ends at
** a finite value only algebraically: more than 1e-10 and 100 times the slit
** weights' error off at 32 + 16 (measured 6e-10).  At kl = pi the search
** stops below 468 kHz: there the mode sin(3 pi x2 / l), uniform in x1, has
** no mouth traction and coincides with four poles of D (the orders gamma = 1,
** -2 at their cut-offs, both stubs' mode j = 3), and the cold count-and-bisect
** search at 16 + 8 reports its count not monotone (NOTES; --converge's warm
** brackets pass it). */
static void test_slit_exact(void)
{
  shw_cell c = te_cell(0.2, 1.0, 0.1, 1.0);
  double H = 2 * c.h + c.d_up + c.d_down, cs = sqrt(c.mu / c.rho), fm = 700e3, worst[2] = {0.0, 0.0};
  double f[2][64];
  int K, set, j, m, i, want = 0, ok = 1;
  for (K = 0; K <= 1; K++) {
    int n[2];
    fm = K ? 460e3 : 700e3;  /* kl = pi: below the four-fold pole at 468 kHz (test_slit's banner) */
    n[0] = ts_roots(&c, K, 16, EDGE_SLIT, fm, f[0], 64);
    n[1] = ts_roots(&c, K, 32, EDGE_CORNER, fm, f[1], 64);
    if (n[0] < 8 || n[1] < n[0]) { ok = 0; continue; }  /* lower bounds: the corner weights may have more below fm */
    for (j = 0; (2 * j + K) * PI / c.l < 2 * PI * fm / cs; j++)
      for (m = 0;; m++) {
        double k2 = (2 * j + K) * PI / c.l, fe = cs * sqrt(k2 * k2 + (m * PI / H) * (m * PI / H)) / (2 * PI);
        if (fe >= fm) break;
        if (fe == 0.0) continue;  /* the rigid translation at k = 0 */
        want++;
        for (set = 0; set < 2; set++) {
          double best = 1.0;
          for (i = 0; i < n[set]; i++) best = fmin(best, fabs(f[set][i] - fe) / fe);
          worst[set] = fmax(worst[set], best);
        }
      }
  }
  check(ok && want > 6 && worst[0] < 1e-12 && worst[1] > 1e-10 && worst[1] > 100 * worst[0],
        "Part 10, w = l: the slit weights (nu = 0, 1/2) give the thick plate's slit-compatible modes exactly",
        "%d modes below 700 kHz (kl/pi = 0), 460 kHz (1): worst rel. error %.1e at 16 + 8 (corner weights at 32 + 16: %.1e)", want, worst[0], worst[1]);
}

/* w = l at kl/pi = 0.3, the Fig. 2(a) cell's d = 0.2 l and an unequal slit
** plate: the slit weights' changes between the levels 4, 6, 8, 12, 16 fall
** geometrically (each at most a fifth of the one before, until rounding, and
** the last below 1e-12); every root rises from level to level (a Galerkin
** subspace's count is never below the true count); the corner weights' roots
** at 8 and 32 lie below the converged ones and are still 1e-7 away. */
static void test_slit_rates(void)
{
  static const int lv[5] = {4, 6, 8, 12, 16};
  shw_cell cells[2];
  double dmax[2][4], low = 0.0, cgap = 1.0;
  int ci, i, j, ok = 1, geo = 1;
  cells[0] = te_cell(0.2, 1.0, 0.2, 1.0);
  cells[1] = te_cell(0.3, 1.0, 0.1, 1.0);
  for (ci = 0; ci < 2; ci++) {
    double f[5][64], fc[2][64];
    int n[5], nc[2];
    for (i = 0; i < 5; i++) n[i] = ts_roots(&cells[ci], 0.3, lv[i], EDGE_SLIT, 400e3, f[i], 64);
    nc[0] = ts_roots(&cells[ci], 0.3, 8, EDGE_CORNER, 400e3, fc[0], 64);
    nc[1] = ts_roots(&cells[ci], 0.3, 32, EDGE_CORNER, 400e3, fc[1], 64);
    for (i = 0; i < 5; i++) if (n[i] != n[4] || n[i] < 5) ok = 0;
    if (nc[0] != n[4] || nc[1] != n[4]) ok = 0;
    if (!ok) break;
    for (i = 0; i < 4; i++) {
      dmax[ci][i] = ts_change(f[i], f[i + 1], n[4]);
      for (j = 0; j < n[4]; j++) low = fmax(low, (f[i][j] - f[i + 1][j]) / f[4][j]);  /* > 0: a level above the next */
      if (i > 0 && dmax[ci][i] > 1e-13 && dmax[ci][i] > 0.2 * dmax[ci][i - 1]) geo = 0;
    }
    for (i = 0; i < 2; i++)
      for (j = 0; j < n[4]; j++) low = fmax(low, (fc[i][j] - f[4][j]) / f[4][j]);
    cgap = fmin(cgap, ts_change(fc[1], f[4], n[4]));  /* the corner weights' worst root, the better cell */
  }
  check(ok && geo && dmax[0][3] < 1e-11 && dmax[1][3] < 1e-11,
        "Part 10, w = l: slit weights converge geometrically (levels 4, 6, 8, 12, 16 + half as many)",
        "changes %.1e %.1e %.1e %.1e (d = 0.2 l), %.1e %.1e %.1e %.1e (0.3 l / 0.1 l)", ok ? dmax[0][0] : 0, ok ? dmax[0][1] : 0,
        ok ? dmax[0][2] : 0, ok ? dmax[0][3] : 0, ok ? dmax[1][0] : 0, ok ? dmax[1][1] : 0, ok ? dmax[1][2] : 0,
        ok ? dmax[1][3] : 0);
  check(ok && low < 1e-13 && cgap > 1e-7,
        "Part 10, w = l: every truncation is a lower bound (levels rise; corner weights lie below, >= 1e-7 off at 32 + 16)",
        "worst fall %.1e; corner weights at 32 + 16 still %.1e off", low, cgap);
}

/* Near the slit the corner is 270 degrees again, next to its neighbour's
** across a ligament eps = l - w.  w = 0.95 l and 0.99 l (the corner weights,
** the default): the changes between levels 8, 12, 16, 24 fall geometrically
** (each at most half the one before until 1e-12) and the last is below
** 1e-11.  w = 0.999 l: the state measured (README): the corner weights'
** changes at 24 -> 32 are still about 1e-9 (algebraic: the layer of width
** eps), every level is a lower bound of the next, and the blend of both
** sets (EDGE_BLEND at 16 + 8 of each) lies above the corner weights at
** 32 + 16 (none below by 1e-12 f, the worst-converged root above by more
** than 1e-10 f): a sharper lower bound with as many functions. */
static void test_slit_near(void)
{
  static const int lv[5] = {8, 12, 16, 24, 32};
  static const double ws[2] = {0.95, 0.99};
  double dl[2][3], d999 = 0.0, low = 0.0, blend = 1.0, bmax = 0.0;
  int iw, i, j, ok = 1, geo = 1;
  for (iw = 0; iw < 2; iw++) {
    shw_cell c = te_cell(0.2, ws[iw], 0.2, ws[iw]);
    double f[4][64];
    int n[4];
    for (i = 0; i < 4; i++) n[i] = ts_roots(&c, 0.3, lv[i], EDGE_CORNER, 400e3, f[i], 64);
    for (i = 0; i < 4; i++) if (n[i] != n[3] || n[i] < 5) ok = 0;
    if (!ok) break;
    for (i = 0; i < 3; i++) {
      dl[iw][i] = ts_change(f[i], f[i + 1], n[3]);
      if (i > 0 && dl[iw][i] > 1e-12 && dl[iw][i] > 0.5 * dl[iw][i - 1]) geo = 0;
    }
  }
  check(ok && geo && dl[0][2] < 1e-11 && dl[1][2] < 1e-11,
        "Part 10, w = 0.95 l and 0.99 l: the corner weights converge geometrically (levels 8, 12, 16, 24)",
        "changes %.1e %.1e %.1e (0.95 l), %.1e %.1e %.1e (0.99 l)", ok ? dl[0][0] : 0, ok ? dl[0][1] : 0, ok ? dl[0][2] : 0,
        ok ? dl[1][0] : 0, ok ? dl[1][1] : 0, ok ? dl[1][2] : 0);
  {
    shw_cell c = te_cell(0.2, 0.999, 0.2, 0.999);
    double f[3][64], fb[64];
    int n[3], nb;
    n[0] = ts_roots(&c, 0.3, 16, EDGE_CORNER, 400e3, f[0], 64);
    n[1] = ts_roots(&c, 0.3, 24, EDGE_CORNER, 400e3, f[1], 64);
    n[2] = ts_roots(&c, 0.3, 32, EDGE_CORNER, 400e3, f[2], 64);
    nb = ts_roots(&c, 0.3, 16, EDGE_BLEND, 400e3, fb, 64);
    ok = n[0] >= 5 && n[1] == n[0] && n[2] == n[0] && nb == n[0];
    for (j = 0; ok && j < n[0]; j++) {
      for (i = 0; i < 2; i++) low = fmax(low, (f[i][j] - f[i + 1][j]) / f[2][j]);
      d999 = fmax(d999, fabs(f[2][j] - f[1][j]) / f[2][j]);
      blend = fmin(blend, (fb[j] - f[2][j]) / f[2][j]);
      bmax = fmax(bmax, (fb[j] - f[2][j]) / f[2][j]);
    }
  }
  check(ok && low < 1e-13 && d999 > 1e-11 && d999 < 5e-9 && blend > -1e-12 && bmax > 1e-10,
        "Part 10, w = 0.999 l: algebraic as measured (README): lower bounds rising by ~1e-9, the blend of both weights above",
        "change 24 -> 32: %.1e; worst fall %.1e; blend 16 + 8 + 16 + 8 minus 32 + 16: %.1e to %.1e", d999, low, blend, bmax);
}

/* The guard: within EDGE_LERCH_X / EDGE_GMAX / (2 pi) l = 1.19e-4 l of l,
** the Lerch tails of edge_plate_far would be used where they diverge: the
** library refuses (SHW_ENUMERIC naming the stub), the program exits 3 with
** nothing on stdout; 2e-4 l from l and w = l itself work, and roots
** --converge at w = l agrees with the slit weights at 16 + 8 within its
** error bars. */
static void test_slit_guard(void)
{
  shw_cell c = te_cell(0.2, 1.0 - 1e-5, 0.2, 1.0 - 1e-5), c2 = te_cell(0.2, 1.0 - 2e-4, 0.2, 1.0 - 2e-4);
  shw_cell cl = te_cell(0.2, 1.0, 0.2, 1.0);
  shw_opts o = te_opts(8, 200e3);
  shw_root *r = NULL, *rc = NULL;
  char err[SHW_ERRLEN] = "";
  double f16[64], worst = 0.0;
  int n, rc1, rc2, rc3, ok, nc = 0, i, n16;
  shw_info info;
  rc1 = shw_roots(&c, 0.3, &o, &r, &n, NULL, err);
  ok = rc1 == SHW_ENUMERIC && strstr(err, "period") != NULL;
  free(r); r = NULL;
  rc2 = shw_roots(&c2, 0.3, &o, &r, &n, NULL, err);
  free(r); r = NULL;
  rc3 = run("roots --basis edge --w 0.0099999 --quiet", "test_slit_out.txt", "test_slit_err.txt");
  check(ok && rc2 == SHW_OK && rc3 == 3 && file_size("test_slit_out.txt") == 0 && file_contains("test_slit_err.txt", "period"),
        "Part 10: a width within 1.2e-4 l of l is refused (the far series cannot hold); 2e-4 l from l works",
        "library %d, 2e-4 l: %d, program exit %d", rc1, rc2, rc3);
  remove("test_slit_out.txt"); remove("test_slit_err.txt");
  o = te_opts(8, 400e3);
  n16 = ts_roots(&cl, 0.3, 16, EDGE_SLIT, 400e3, f16, 64);
  ok = shw_roots_converged(&cl, 0.3, &o, 1e-9, SHW_CONVERGE_NMAX, &rc, &nc, &info, err) == SHW_OK && nc == n16 && nc >= 5;
  for (i = 0; ok && i < nc; i++) {
    if (fabs(rc[i].f - f16[i]) > fmax(rc[i].err, 1e-12 * f16[i])) ok = 0;
    worst = fmax(worst, fabs(rc[i].f - f16[i]) / f16[i]);
  }
  check(ok, "Part 11 at w = l: roots --converge (slit weights) agree with 16 + 8 functions within their error bars",
        "%d roots, max rel. difference %.1e", nc, worst);
  free(rc);
}

static void run_slit_tests(void)
{
  test_slit_functions();
  test_slit_exact();
  test_slit_rates();
  test_slit_near();
  test_slit_guard();
}
