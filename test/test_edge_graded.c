/* SPDX-License-Identifier: MIT */
/*
** test_edge_graded.c -- tests of Part 13b of shwave.c: the corner-exact
** (edge) basis at the steps of the graded plate (issue 15, part 2).
** #included by test_shwave.c after test_graded.c (it uses its helpers
** plate_init, periodic, asymmetric, solve_RT, field); run by make test.
*/

/* The solution in the edge basis at truncation n. */
static shw_graded *eg_solve(const shw_plate *p, double f, int n)
{
  shw_graded *g = NULL;
  char err[SHW_ERRLEN];
  if (shw_graded_solve(p, f, SHW_GRADED_EDGE + n, &g, err) != SHW_OK) printf("# edge solve failed: %s\n", err);
  return g;
}

/* max over R, T and |u(0, x2[r])| of |a - b| between two solutions. */
static double eg_diff(const shw_graded *a, const shw_graded *b, int nx, const double *x2)
{
  double Ra, Ta, Rb, Tb, d;
  int r;
  shw_graded_RT(a, &Ra, &Ta);
  shw_graded_RT(b, &Rb, &Tb);
  d = fmax(fabs(Ra - Rb), fabs(Ta - Tb));
  for (r = 0; r < nx; r++) d = fmax(d, fabs(c_abs(field(a, 0.0, x2[r])) - c_abs(field(b, 0.0, x2[r]))));
  return d;
}

/* A flat plate: the incident wave passes untouched. */
static void eg_flat(void)
{
  shw_plate p;
  shw_graded *g;
  double R, T, worst = 0.0, k = 2 * PI * 100e3 / sqrt(26.32e9 / 2700.0);
  int i;
  plate_init(&p, NULL, 0);
  g = eg_solve(&p, 100e3, 16);
  shw_graded_RT(g, &R, &T);
  for (i = -3; i <= 3; i++) {
    double x = 0.01 * i;
    cx u = field(g, 0.0017, x), e = grd_expm(cx_make(k, 0.0), x);
    worst = fmax(worst, c_abs(cx_sub(u, e)));
  }
  shw_graded_free(g);
  {                                  /* a stub 1e-9 l tall barely scatters (no overflow, no NaN) */
    shw_stub t[1];
    double Rt, Tt, du;
    memset(t, 0, sizeof t);
    t[0].d_up = 1e-11; t[0].w_up = 0.01;
    plate_init(&p, t, 1);
    g = eg_solve(&p, 100e3, 16);
    shw_graded_RT(g, &Rt, &Tt);
    du = fabs(c_abs(field(g, 0.0, 0.02)) - 1.0);
    shw_graded_free(g);
    check(Rt >= 0.0 && Rt < 1e-12 && fabs(Rt + Tt - 1.0) < 1e-12 && du < 1e-6,
          "edge basis: a stub 1e-9 l tall leaves the wave almost untouched", "R = %.1e, R + T - 1 = %.1e, ||u| - 1| = %.1e",
          Rt, Rt + Tt - 1.0, du);
  }
  check(worst < 1e-13 && R == 0.0 && fabs(T - 1.0) < 1e-14, "edge basis: a flat plate leaves u = exp(-i k x2)",
        "max |u - exp(-i k x2)| = %.1e, R = %.1e, T - 1 = %.1e", worst, R, T - 1.0);
}

/* Single stubs against the paper's basis extrapolated from M0 = 64 and 128
** (an independent formulation; its own error is a few 1e-8 here). */
static void eg_single(void)
{
  static const char *name[3] = {"a stub pair", "a one-sided stub", "staggered parts (no zero-length segment)"};
  double x2[2] = {-0.02, 0.02}, worst = 0.0, wrt = 0.0;
  int c;
  for (c = 0; c < 3; c++) {
    shw_stub st[2];
    shw_plate p;
    shw_graded *a, *b = NULL;
    double R, T;
    int n = 1;
    memset(st, 0, sizeof st);
    st[0].x = 0.0; st[0].d_up = 0.004; st[0].w_up = 0.005;
    if (c == 0) { st[0].d_down = 0.004; st[0].w_down = 0.005; }
    if (c == 2) { st[1].x = 0.005; st[1].d_down = 0.003; st[1].w_down = 0.005; n = 2; }
    plate_init(&p, st, n);
    a = eg_solve(&p, 100e3, 16);
    if (solve_RT(&p, 100e3, -64, &R, &T, &b) != SHW_OK || !a) { worst = HUGE_VAL; continue; }
    worst = fmax(worst, eg_diff(a, b, 2, x2));
    shw_graded_RT(a, &R, &T);
    wrt = fmax(wrt, fabs(R + T - 1.0));
    printf("# edge vs paper (extrapolated 64, 128) at 100 kHz, %s: max difference %.1e\n", name[c], eg_diff(a, b, 2, x2));
    shw_graded_free(a);
    shw_graded_free(b);
  }
  check(worst < 2e-7, "edge basis: single stubs agree with the paper's basis extrapolated from M0 = 64, 128",
        "max |difference| in R, T, |u| = %.1e (pair, one-sided, staggered; 100 kHz)", worst);
  check(wrt < 1e-13, "edge basis: R + T = 1 to rounding for single stubs", "max |R + T - 1| = %.1e", wrt);
}

/* The presets at their sharp resonances, and a thin stub: the default
** truncation against a far-refined one. */
static void eg_converged(void)
{
  shw_stub st[SHW_PRESET_NSTUBS];
  shw_plate p;
  double x2[5] = {0.2, 0.4, 0.6, 0.8, 1.1}, worst = 0.0;
  static const double fr[2] = {176e3, 151e3};
  int c;
  for (c = 1; c <= 2; c++) {
    shw_graded *a, *b;
    double d;
    shw_plate_preset(c, &p, st, NULL);
    a = eg_solve(&p, fr[c - 1], 16);
    b = eg_solve(&p, fr[c - 1], 48);
    d = eg_diff(a, b, 5, x2);
    printf("# case %d at %.0f kHz: M0 = 16 against M0 = 48, max difference in R, T, |u| at A-E %.1e\n", c, fr[c - 1] / 1e3, d);
    worst = fmax(worst, d);
    shw_graded_free(a);
    shw_graded_free(b);
  }
  check(worst < 1e-6, "edge basis: the sharp resonances (case 1 at 176 kHz, case 2 at 151 kHz) converged to 1e-6",
        "max |u(M0 = 16) - u(M0 = 48)| and R, T: %.1e", worst);
  {                                  /* a thin stub: solved with both its steps as one interface */
    shw_stub t[1];
    edg_model m;
    shw_graded *a, *b;
    double xs[2] = {-0.01, 0.01}, d;
    int i, ncomp = 0;
    memset(t, 0, sizeof t);
    t[0].d_up = t[0].d_down = 0.004;
    t[0].w_up = t[0].w_down = 0.0001;
    plate_init(&p, t, 1);
    if (edg_model_build(&m, &p, 16, 150e3, 0.0, NULL) == SHW_OK) {
      for (i = 0; i < m.ntype; i++) ncomp += m.type[i].comp;
      edg_model_free(&m);
    }
    a = eg_solve(&p, 150e3, 16);
    b = eg_solve(&p, 150e3, 48);
    d = eg_diff(a, b, 2, xs);
    shw_graded_free(a);
    shw_graded_free(b);
    check(ncomp == 1 && d < 1e-6, "edge basis: a thin stub (w = h / 12.5) is one interface and converges",
          "%d composite interface(s); M0 = 16 against 48: max difference %.1e", ncomp, d);
  }
}

/* Sweeps of both presets: R + T = 1 and T = |u_E|^2 (E lies past the last
** stub, where only SH0 propagates) without any normalisation. */
static void eg_sweeps(void)
{
  shw_stub st[SHW_PRESET_NSTUBS];
  shw_plate p;
  double f[93], R[93], T[93], u[93], x1 = 0.0, x2 = 1.1, wrt = 0.0, wue = 0.0;
  char err[SHW_ERRLEN];
  int c, i, n = 0, rc = SHW_OK;
  for (i = 0; i < 91; i++) f[n++] = 20e3 + 2e3 * i;
  f[n++] = 151e3;
  f[n++] = 175e3;
  for (c = 1; c <= 2 && rc == SHW_OK; c++) {
    shw_plate_preset(c, &p, st, NULL);
    rc = shw_graded_sweep(&p, SHW_GRADED_EDGE + 8, n, f, 1, &x1, &x2, u, R, T, err);
    for (i = 0; rc == SHW_OK && i < n; i++) {
      wrt = fmax(wrt, fabs(R[i] + T[i] - 1.0));
      wue = fmax(wue, fabs(T[i] - u[i] * u[i]));
    }
  }
  check(rc == SHW_OK && wrt < 1e-10, "edge basis: R + T = 1 over both presets' sweeps, no normalisation",
        "max |R + T - 1| = %.1e (M0 = 8, 93 frequencies in 20-200 kHz each)", wrt);
  check(rc == SHW_OK && wue < 1e-8, "edge basis: T = |u_E|^2 at every frequency of both presets",
        "max |T - |u(0, 1.1 m)|^2| = %.1e", wue);
}

/* The mirror image x1 -> -x1 (upper and lower parts swapped) of an
** asymmetric structure gives the same R, T and mid-plane |u|. */
static void eg_updown(void)
{
  shw_stub a[6], b[6];
  shw_plate p, q;
  double x2[3] = {-0.01, 0.02, 0.06}, worst = 0.0;
  int i, n = asymmetric(a);
  for (i = 0; i < n; i++) {
    b[i] = a[i];
    b[i].d_up = a[i].d_down; b[i].w_up = a[i].w_down;
    b[i].d_down = a[i].d_up; b[i].w_down = a[i].w_up;
  }
  plate_init(&p, a, n);
  plate_init(&q, b, n);
  for (i = 0; i < 3; i++) {
    double f = 60e3 + 110e3 * i;
    shw_graded *ga = eg_solve(&p, f, 16), *gb = eg_solve(&q, f, 16);
    worst = fmax(worst, eg_diff(ga, gb, 3, x2));
    shw_graded_free(ga);
    shw_graded_free(gb);
  }
  check(worst < 1e-10, "edge basis: an asymmetric structure and its mirror image x1 -> -x1 agree",
        "max |difference| in R, T, |u(0, x2)| = %.1e (60, 170, 280 kHz)", worst);
}

/* Random plates (a fixed generator): 1-5 stubs of random parts, some
** touching, some 0.1-0.5 mm apart, random frequency in 20-620 kHz: every
** solve succeeds and conserves power (thin runs fall back to the truncated
** cascade: 4e-8 at worst here). */
static void eg_random(void)
{
  unsigned s = 12345u;
  double worst = 0.0;
  int it, fails = 0;
  for (it = 0; it < 24; it++) {
    shw_stub st[5];
    shw_plate p;
    shw_graded *g;
    double R, T, x = 0.0, f;
    int i, n = 1 + it % 5;
    for (i = 0; i < n; i++) {
      double r[5];
      int k;
      for (k = 0; k < 5; k++) { s = s * 1103515245u + 12345u; r[k] = ((s >> 8) & 0xffff) / 65536.0; }
      st[i].w_up = r[0] < 0.2 ? 0.0 : 0.0002 + 0.008 * r[1];
      st[i].d_up = r[2] > 0.1 ? 0.01 * r[2] : 0.0;
      st[i].w_down = r[3] < 0.3 ? 0.0 : 0.0001 + 0.009 * r[4];
      st[i].d_down = 0.006 * r[1] * r[4];
      x += 0.5 * fmax(st[i].w_up, st[i].w_down) + 0.0005 * (it % 3);
      st[i].x = x;
      x += 0.5 * fmax(st[i].w_up, st[i].w_down);
    }
    plate_init(&p, st, n);
    s = s * 1103515245u + 12345u;
    f = 20e3 + 600e3 * (((s >> 8) & 0xffff) / 65536.0);
    if (shw_graded_solve(&p, f, 0, &g, NULL) != SHW_OK) { fails++; continue; }
    shw_graded_RT(g, &R, &T);
    worst = fmax(worst, fabs(R + T - 1.0));
    if (!(fabs(R + T - 1.0) <= 1.0)) worst = HUGE_VAL;
    shw_graded_free(g);
  }
  check(fails == 0 && worst < 1e-7, "edge basis: 24 random plates (touching parts, slivers, thin runs) solve and conserve power",
        "%d failures, max |R + T - 1| = %.1e", fails, worst);
}

static void test_edge_graded(void)
{
  eg_random();
  eg_flat();
  eg_single();
  eg_converged();
  eg_sweeps();
  eg_updown();
}
