/* SPDX-License-Identifier: MIT */
/*
** test_shwave.c -- the test suite of shwave.
**
** It #includes shwave.c (with SHW_NO_MAIN), so it can test the internal
** pieces as well as the public API, and it runs the built ./shwave program
** for the command-line checks.  Every check prints one line, `ok` or
** `FAIL`, and the run ends with the line "N passed, M failed".
**
** Run from the top of the tree:  make test
*/
#define SHW_NO_MAIN
#include "../shwave.c"

#include <time.h>

static cx cx_sub(cx a, cx b) { return cx_make(a.re - b.re, a.im - b.im); }
static double cx_abs(cx a) { return hypot(a.re, a.im); }

static int n_pass = 0, n_fail = 0;
static const char *g_exe = "./shwave";

static void check(int ok, const char *name, const char *fmt, ...)
{
  va_list ap;
  printf("%s - %s", ok ? "ok" : "FAIL", name);
  if (fmt && *fmt) {
    printf(": ");
    va_start(ap, fmt);
    vprintf(fmt, ap);
    va_end(ap);
  }
  printf("\n");
  fflush(stdout);
  if (ok) n_pass++; else n_fail++;
}

static double relerr(double a, double b)
{
  double s = fabs(b) > 0 ? fabs(b) : 1.0;
  return fabs(a - b) / s;
}

static shw_cell cell_sym(double d, double w)
{
  shw_cell c;
  shw_cell_default(&c);
  c.d_up = c.d_down = d * c.l;
  c.w_up = c.w_down = w * c.l;
  return c;
}

static shw_cell cell_unequal(void)
{
  shw_cell c;
  shw_cell_default(&c);
  c.d_up = 0.3 * c.l; c.w_up = 0.4 * c.l;
  c.d_down = 0.1 * c.l; c.w_down = 0.7 * c.l;
  return c;
}

static shw_opts opts(int N, double fmax, int method)
{
  shw_opts o;
  shw_opts_default(&o);
  o.N = N;
  o.fmax = fmax;
  o.method = method;
  return o;
}

/* Roots as a plain malloc'ed list; aborts the suite on an API error. */
static shw_root *roots_or_die(const shw_cell *c, double K, const shw_opts *o, int *n)
{
  shw_root *r = NULL;
  char err[SHW_ERRLEN];
  int rc = shw_roots(c, K, o, &r, n, NULL, err);
  if (rc != SHW_OK) {
    printf("FAIL - shw_roots returned %d: %s\n", rc, err);
    n_fail++;
    *n = 0;
    return NULL;
  }
  return r;
}

/* Largest relative difference between two root lists of equal length and
** parity; returns -1 when the lengths or parities differ. */
static double list_diff(const shw_root *a, int na, const shw_root *b, int nb)
{
  int i;
  double m = 0.0;
  if (na != nb) return -1.0;
  for (i = 0; i < na; i++) {
    double e;
    if (a[i].parity != b[i].parity) return -1.0;
    e = (a[i].f == 0.0 && b[i].f == 0.0) ? 0.0 : relerr(a[i].f, b[i].f);
    if (e > m) m = e;
  }
  return m;
}

/* ---------------------------------------------------------------------- */
/* Linear algebra                                                         */
/* ---------------------------------------------------------------------- */

/* A = Q diag(lam) Q^H with Q = I - 2 v v^H / (v^H v), a Householder
** reflector: a Hermitian matrix with known eigenvalues. */
static void hermitian_with_eigs(int n, const double *lam, const cx *v, cx *A)
{
  int i, j, p;
  double vv = 0.0;
  cx *Q = malloc(sizeof(cx) * n * n);
  for (i = 0; i < n; i++) vv += v[i].re * v[i].re + v[i].im * v[i].im;
  for (i = 0; i < n; i++)
    for (j = 0; j < n; j++) {
      cx q = cx_scale(cx_mul(v[i], cx_conj(v[j])), -2.0 / vv);
      if (i == j) q.re += 1.0;
      Q[i * n + j] = q;
    }
  for (i = 0; i < n; i++)
    for (j = 0; j < n; j++) {
      cx s = cx_make(0, 0);
      for (p = 0; p < n; p++) s = cx_add(s, cx_scale(cx_mul(Q[i * n + p], cx_conj(Q[j * n + p])), lam[p]));
      A[i * n + j] = s;
    }
  free(Q);
}

static void test_linear_algebra(void)
{
  int n = 9, i, neg, zer, info, piv[9], want_neg = 0;
  double lam[9] = {3.0, -0.1, 2.5, -7.0, 0.01, -2.0, 0.5, -40.0, 11.0}, prod = 1.0, lg;
  cx v[9], A[81], B[81];
  rsy_det hd;
  clu_det ld;
  for (i = 0; i < n; i++) {
    v[i] = cx_make(cos(1.3 * i + 0.2), sin(0.7 * i * i + 1.0));
    if (lam[i] < 0) want_neg++;
    prod *= lam[i];
  }
  {  /* real symmetric: the same construction with a real reflector */
    cx vr[9], Ar[81];
    double S[81];
    for (i = 0; i < n; i++) vr[i] = cx_make(v[i].re + 0.3 * v[i].im, 0.0);
    hermitian_with_eigs(n, lam, vr, Ar);
    for (i = 0; i < n * n; i++) S[i] = Ar[i].re;
    rsy_inertia(n, S, &neg, &zer, &hd);
    lg = ldexp(hd.mant, hd.exp2);
    check(neg == want_neg && zer == 0 && relerr(lg, prod) < 1e-9,
          "Bunch-Kaufman: inertia and determinant of a symmetric matrix with known eigenvalues",
          "%d negative (want %d), det %.15g vs %.15g", neg, want_neg, lg, prod);
  }
  {  /* a zero diagonal forces a 2x2 pivot: [0 1; 1 0] (+) [-3]: eigenvalues 1, -1, -3 */
    double S[9] = {0, 1, 0, 1, 0, 0, 0, 0, -3};
    rsy_inertia(3, S, &neg, &zer, &hd);
    lg = ldexp(hd.mant, hd.exp2);
    check(neg == 2 && zer == 0 && relerr(lg, 3.0) < 1e-15, "Bunch-Kaufman 2x2 pivot on a zero diagonal",
          "%d negative (want 2), det %.15g (want 3)", neg, lg);
  }
  hermitian_with_eigs(n, lam, v, A);
  memcpy(B, A, sizeof A);
  info = clu_factor(n, B, piv, &ld);
  check(info == 0 && relerr(ldexp(ld.mant.re, ld.exp2), prod) < 1e-9 &&
            fabs(ldexp(ld.mant.im, ld.exp2)) < 1e-9 * fabs(prod),
        "LU determinant of the same matrix (real, equal to the product)", "%.15g%+.3gi",
        ldexp(ld.mant.re, ld.exp2), ldexp(ld.mant.im, ld.exp2));
  /* determinant of a 300 x 300 diagonal matrix of 1e5: 1e1500, no overflow */
  {
    int m = 300, p;
    cx *D = calloc((size_t)m * m, sizeof(cx));
    int *pv = malloc(sizeof(int) * m);
    for (p = 0; p < m; p++) D[p * m + p] = cx_make(p % 2 ? 1e5 : -1e5, 0);
    clu_factor(m, D, pv, &ld);
    lg = log10(cx_abs(ld.mant)) + ld.exp2 * log10(2.0);
    check(fabs(lg - 1500.0) < 1e-9 && ld.mant.re > 0, "LU determinant 1e1500 kept as mantissa and exponent",
          "log10|det| = %.12g", lg);
    free(D); free(pv);
  }
}

/* ---------------------------------------------------------------------- */
/* Eq. (13) without removable singularities                               */
/* ---------------------------------------------------------------------- */

/* M_n(k2) by composite Simpson quadrature of its definition. */
static cx overlap_quad(double k2, double w, int n)
{
  int i, m = 4000;
  double hstep = w / m, al = n * PI / w;
  cx s = cx_make(0, 0);
  for (i = 0; i <= m; i++) {
    double x = -0.5 * w + i * hstep, wt = (i == 0 || i == m) ? 1 : (i % 2 ? 4 : 2);
    double c = cos(al * (x + 0.5 * w));
    s = cx_add(s, cx_make(wt * c * cos(k2 * x), wt * c * sin(k2 * x)));
  }
  return cx_scale(s, hstep / 3.0);
}

static void test_overlap(void)
{
  double w = 0.002, worst = 0.0, worst_sing = 0.0;
  int n, j;
  for (n = 0; n <= 7; n++) {
    double al = n * PI / w;
    double k2s[6];
    k2s[0] = 0.0; k2s[1] = al; k2s[2] = -al; k2s[3] = al * (1 + 1e-9); k2s[4] = 1234.5; k2s[5] = -3 * al - 77.0;
    for (j = 0; j < 6; j++) {
      cx a = overlap_M(k2s[j], w, n), b = overlap_quad(k2s[j], w, n);
      double e = cx_abs(cx_sub(a, b)) / w;
      if (!(e == e)) e = 1e300;
      if (j <= 3) worst_sing = fmax(worst_sing, e); else worst = fmax(worst, e);
    }
  }
  check(worst_sing < 1e-9, "Eq. (13) at its removable singularities k2 = 0, +-alpha_n matches quadrature",
        "max |error|/w = %.2g", worst_sing);
  check(worst < 1e-9, "Eq. (13) away from the singularities matches quadrature", "max |error|/w = %.2g", worst);
}

/* ---------------------------------------------------------------------- */
/* Flat plate: Eq. (18)                                                   */
/* ---------------------------------------------------------------------- */

static void test_flat_plate(void)
{
  double Ks[4] = {0.3, 0.77, 1.0, 0.0};
  int variant, j;
  for (variant = 0; variant < 3; variant++) {
    shw_cell c = cell_sym(0.2, 0.2);
    const char *what = variant == 0 ? "d = 0" : variant == 1 ? "w = 0" : "upper d = 0, lower w = 0";
    if (variant == 0) c.d_up = c.d_down = 0;
    if (variant == 1) c.w_up = c.w_down = 0;
    if (variant == 2) { c.d_up = 0; c.w_down = 0; }
    for (j = 0; j < 4; j++) {
      int N = j == 3 ? 4 : 3, n1, n2, method;
      for (method = 0; method < 2; method++) {
        shw_opts o = opts(N, 900e3, method);
        shw_root *a, *b;
        char name[160];
        double e;
        char err[SHW_ERRLEN];
        if (method == SHW_METHOD_SCAN && j >= 2) continue; /* degenerate roots: scan cannot */
        a = roots_or_die(&c, Ks[j], &o, &n1);
        shw_flat_roots(&c, Ks[j], &o, &b, &n2, err);
        e = list_diff(a, n1, b, n2);
        snprintf(name, sizeof name, "flat plate (%s), kl/pi = %g, N = %d, %s: roots equal Eq. (18)", what,
                 Ks[j], N, method ? "scan" : "count");
        check(e >= 0 && e < 1e-10, name, "%d roots (Eq. 18: %d), max rel. error %.2g", n1, n2, e);
        free(a); free(b);
      }
    }
  }
}

/* ---------------------------------------------------------------------- */
/* The paper's Tables 1 and 2, N = 0 column                               */
/* ---------------------------------------------------------------------- */

static void test_tables_N0(void)
{
  /* the paper's printed N = 0 values (kHz), in ascending order; its N/A
  ** rows are modes that N = 0 does not have */
  static const double t1[] = {143.69005, 274.18965, 380.83717, 461.07257};
  static const double t2[] = {75.322933, 87.854641, 171.920735, 251.210169, 300.977971, 372.465527, 468.192291};
  int t;
  for (t = 0; t < 2; t++) {
    shw_cell c = t == 0 ? cell_sym(0.2, 0.2) : cell_sym(0.8, 0.5);
    const double *p = t == 0 ? t1 : t2;
    int np = t == 0 ? 4 : 7, n, i;
    double e = 0;
    shw_opts o = opts(0, 470e3, SHW_METHOD_COUNT);
    shw_root *r = roots_or_die(&c, 1.0, &o, &n);
    for (i = 0; i < n && i < np; i++) e = fmax(e, relerr(r[i].f / 1e3, p[i]));
    check(n == np && e < 2e-4, t == 0 ? "Table 1, N = 0: the paper's values, N/A entries absent"
                                      : "Table 2, N = 0: the paper's values, N/A entries absent",
          "%d roots below 470 kHz (paper: %d), max rel. difference %.2g", n, np, e);
    free(r);
  }
}

/* ---------------------------------------------------------------------- */
/* Convergence in N                                                       */
/* ---------------------------------------------------------------------- */

static void test_convergence(void)
{
  int t;
  for (t = 0; t < 2; t++) {
    shw_cell c = t == 0 ? cell_sym(0.2, 0.2) : cell_sym(0.8, 0.5);
    int Ns[3] = {10, 20, 40}, n[3], i, j, ok = 1;
    shw_root *r[3];
    double rate_min = 1e9, rate_max = -1e9;
    for (j = 0; j < 3; j++) {
      shw_opts o = opts(Ns[j], 500e3, SHW_METHOD_COUNT);
      r[j] = roots_or_die(&c, 1.0, &o, &n[j]);
      if (n[j] < 6) ok = 0;
    }
    for (i = 0; ok && i < 6; i++) {
      double d1 = fabs(r[1][i].f - r[0][i].f), d2 = fabs(r[2][i].f - r[1][i].f), p;
      if (r[0][i].parity != r[2][i].parity || !(d2 < 0.7 * d1) || d2 > 1e-3 * r[2][i].f) ok = 0;
      p = log(d1 / d2) / log(2.0);
      rate_min = fmin(rate_min, p);
      rate_max = fmax(rate_max, p);
    }
    check(ok && rate_min > 0.9, t == 0 ? "convergence in N, Table 1 cell (first six roots settle, N = 10, 20, 40)"
                                       : "convergence in N, Table 2 cell (first six roots settle, N = 10, 20, 40)",
          "observed order |f_2N - f_N| ~ N^-p, p in [%.2f, %.2f]", rate_min, rate_max);
    for (j = 0; j < 3; j++) free(r[j]);
  }
}

/* ---------------------------------------------------------------------- */
/* Stubs over the whole period (w = l)                                    */
/* ---------------------------------------------------------------------- */
/*
** With w = l the stub side walls of neighbouring cells touch: the cell is a
** plate of thickness H = 2h + d_up + d_down cut through its stub layers by
** traction-free slits at x2 = +-l/2.  A mode of the uniform thick plate
** whose x2-dependence is cos(2 j pi x2/l) (k = 0) or sin((2 j + 1) pi x2/l)
** (k = pi/l) has zero traction on the slits, so it is an exact mode of the
** slit plate, and it lies in the truncated basis (stub mode n = 2j or
** 2j+1 <= Ns): the solver must reproduce it to rounding.
*/
static void test_full_width(void)
{
  shw_cell c = cell_sym(0.2, 1.0);
  double H = 2 * c.h + c.d_up + c.d_down, cs = sqrt(c.mu / c.rho);
  int K, N = 4;
  c.d_down = 0.1 * c.l; /* an asymmetric slit plate */
  H = 2 * c.h + c.d_up + c.d_down;
  for (K = 0; K <= 1; K++) {
    shw_opts o = opts(N, 700e3, SHW_METHOD_COUNT);
    int n, i, j, m, found = 0, want = 0;
    double worst = 0;
    shw_root *r = roots_or_die(&c, (double)K, &o, &n);
    for (j = 0; 2 * j + K <= N; j++) {
      double k2 = (2 * j + K) * PI / c.l;
      for (m = 0;; m++) {
        double f = cs * sqrt(k2 * k2 + (m * PI / H) * (m * PI / H)) / (2 * PI), best = 1;
        if (f >= o.fmax) break;
        want++;
        for (i = 0; i < n; i++) best = fmin(best, f > 0 ? relerr(r[i].f, f) : fabs(r[i].f));
        if (best < 1e-10) found++;
        worst = fmax(worst, best);
      }
    }
    check(found == want && want > 3,
          K == 0 ? "w = l, kl/pi = 0: slit-compatible modes of the plate of thickness 2h + d_up + d_down are exact"
                 : "w = l, kl/pi = 1: slit-compatible modes of the plate of thickness 2h + d_up + d_down are exact",
          "%d of %d found, worst rel. error %.2g", found, want, worst);
    free(r);
  }
}

/* ---------------------------------------------------------------------- */
/* Poles are not roots                                                    */
/* ---------------------------------------------------------------------- */

static void test_poles(void)
{
  /* Table 1 cell, stub mode n = 0 has a clamped-base pole at q d = pi/2,
  ** f = c / (4 d); the strip has poles at k1 h = pi/2 (S) */
  shw_cell c = cell_sym(0.2, 0.2);
  double cs = sqrt(c.mu / c.rho), fpole = cs / (4 * c.d_up), K = 0.3;
  double fs[2], eps = 1e-7;
  shw_opts o = opts(3, 500e3, SHW_METHOD_COUNT);
  solver s;
  int i, n, nearest_ok = 1, sign_raw[2], sign_det[2];
  shw_root *r;
  char err[SHW_ERRLEN];
  fs[0] = fpole * (1 - eps);
  fs[1] = fpole * (1 + eps);
  solver_init(&s, &c, K, &o, err);
  for (i = 0; i < 2; i++) {
    int J0, neg, zer;
    rsy_det d;
    clu_det u;
    /* raw det(H), with the poles */
    int dim = real_symmetric_assemble(&s, 2 * PI * fs[i], BLOCK_S, &J0);
    rsy_inertia(dim, s.H, &neg, &zer, &d);
    sign_raw[i] = d.mant > 0 ? 1 : -1;
    u = unreduced_det(&s, 2 * PI * fs[i], BLOCK_S);
    sign_det[i] = u.mant.re > 0 ? 1 : -1;
  }
  check(sign_raw[0] != sign_raw[1], "the reduced determinant det(H) of Eq. (16) changes sign at a pole",
        "f_pole = c/(4d) = %.6g Hz", fpole);
  check(sign_det[0] == sign_det[1], "the unreduced determinant (C, D unknowns) does not change sign there", "");
  solver_free(&s);
  r = roots_or_die(&c, K, &o, &n);
  for (i = 0; i < n; i++)
    if (relerr(r[i].f, fpole) < 1e-6) nearest_ok = 0;
  check(nearest_ok && n > 0, "no root reported at the pole", "%d roots", n);
  free(r);
  /* scan method with a grid point exactly at the pole, and a pole-free det */
  o.method = SHW_METHOD_SCAN;
  o.df = fpole / 700.0;
  {
    shw_root *q;
    int nq;
    shw_opts oc = opts(3, 500e3, SHW_METHOD_COUNT);
    q = roots_or_die(&c, K, &o, &nq);
    r = roots_or_die(&c, K, &oc, &n);
    check(list_diff(q, nq, r, n) >= 0 && list_diff(q, nq, r, n) < 1e-11,
          "scan with a grid point on the pole finds the count method's roots", "%d vs %d roots", nq, n);
    free(q); free(r);
  }
  (void)err;
}

/* ---------------------------------------------------------------------- */
/* The determinant is real                                                */
/* ---------------------------------------------------------------------- */

static void test_det_real(void)
{
  shw_cell cs = cell_sym(0.6, 0.5), cu = cell_unequal();
  shw_opts o = opts(6, 500e3, SHW_METHOD_COUNT);
  double worst = 0.0;
  int i, b;
  char err[SHW_ERRLEN];
  for (i = 1; i < 200; i++) {
    double f = i * 2500.0 + 17.0, mr = 0.0, mi = 0.0;
    int e;
    for (b = 0; b < 3; b++) {
      shw_det(b == 0 ? &cu : &cs, 0.37, &o, f, b, &mr, &mi, &e, err);
      worst = fmax(worst, fabs(mi) / (fabs(mr) + fabs(mi)));
    }
  }
  check(worst < 1e-10, "the scaled determinant of Eqs. (12), (14) is real (Hermitian structure)",
        "max |Im|/|det| = %.2g over 597 evaluations", worst);
}

/* ---------------------------------------------------------------------- */
/* Independent formulations and symmetries                                */
/* ---------------------------------------------------------------------- */

static void test_count_vs_scan(void)
{
  struct { shw_cell c; double K; const char *name; } cases[4];
  int i;
  cases[0].c = cell_sym(0.2, 0.2); cases[0].K = 0.5; cases[0].name = "Fig. 2(a) cell, kl/pi = 0.5";
  cases[1].c = cell_sym(0.6, 0.5); cases[1].K = 0.25; cases[1].name = "Fig. 2(c) cell, kl/pi = 0.25";
  cases[2].c = cell_unequal(); cases[2].K = 0.5; cases[2].name = "unequal stubs, kl/pi = 0.5";
  cases[3].c = cell_unequal(); cases[3].c.d_down = 0; cases[3].K = 0.8; cases[3].name = "upper stub only, kl/pi = 0.8";
  for (i = 0; i < 4; i++) {
    shw_opts oc = opts(5, 500e3, SHW_METHOD_COUNT), os = opts(5, 500e3, SHW_METHOD_SCAN), oh;
    shw_root *a, *b, *h;
    int na, nb, nh;
    char name[160];
    double e1, e2;
    os.df = 500.0;
    oh = os;
    oh.df = 250.0;
    a = roots_or_die(&cases[i].c, cases[i].K, &oc, &na);
    b = roots_or_die(&cases[i].c, cases[i].K, &os, &nb);
    h = roots_or_die(&cases[i].c, cases[i].K, &oh, &nh);
    e1 = list_diff(a, na, b, nb);
    e2 = list_diff(b, nb, h, nh);
    snprintf(name, sizeof name, "%s: Hermitian count (Eq. 16) and LU scan (Eqs. 12, 14) agree", cases[i].name);
    check(e1 >= 0 && e1 < 1e-11, name, "%d roots, max rel. difference %.2g", na, e1);
    snprintf(name, sizeof name, "%s: halving the scan step changes no root", cases[i].name);
    check(e2 >= 0 && e2 < 1e-11, name, "%d vs %d roots", nb, nh);
    free(a); free(b); free(h);
  }
}

static void test_swap_and_parity(void)
{
  shw_cell c = cell_unequal(), sw = c, sy = cell_sym(0.6, 0.5);
  shw_opts o = opts(6, 500e3, SHW_METHOD_COUNT);
  shw_root *a, *b;
  int na, nb, i, okc = 1;
  double e;
  sw.d_up = c.d_down; sw.w_up = c.w_down; sw.d_down = c.d_up; sw.w_down = c.w_up;
  a = roots_or_die(&c, 0.6, &o, &na);
  b = roots_or_die(&sw, 0.6, &o, &nb);
  e = list_diff(a, na, b, nb);
  check(e >= 0 && e < 1e-11, "swapping the upper and lower stubs leaves the roots unchanged",
        "%d roots, max rel. difference %.2g", na, e);
  free(a); free(b);
  /* W-W: for a symmetric cell the whole problem's count is S + A */
  {
    solver s;
    char err[SHW_ERRLEN];
    solver_init(&s, &sy, 0.3, &o, err);
    for (i = 1; i <= 40; i++) {
      double om = 2 * PI * (12345.0 * i);
      int nf, ns, na2;
      ww_count(&s, om, BLOCK_FULL, &nf, NULL);
      ww_count(&s, om, BLOCK_S, &ns, NULL);
      ww_count(&s, om, BLOCK_A, &na2, NULL);
      if (nf != ns + na2) okc = 0;
    }
    solver_free(&s);
    check(okc, "symmetric cell: whole-problem count = symmetric + antisymmetric counts (40 frequencies)", "");
  }
}

static void test_k0_and_large_N(void)
{
  shw_cell c = cell_sym(0.2, 0.2);
  shw_opts o = opts(3, 500e3, SHW_METHOD_COUNT), os = opts(3, 500e3, SHW_METHOD_SCAN);
  shw_root *a, *b;
  int na, nb, i, finite = 1;
  double e;
  a = roots_or_die(&c, 0.0, &o, &na);
  b = roots_or_die(&c, 0.0, &os, &nb);
  e = list_diff(a, na, b, nb);
  check(na > 2 && a[0].f == 0.0 && a[0].parity == 'S' && e >= 0 && e < 1e-11,
        "k = 0: the rigid mode at f = 0, and count and scan agree", "%d roots", na);
  free(a); free(b);
  /* N = 200: finite, and within the N = 40 -> infinity trend */
  {
    shw_opts o40 = opts(40, 200e3, SHW_METHOD_COUNT), o200 = opts(200, 200e3, SHW_METHOD_COUNT);
    shw_cell cu = cell_unequal();
    a = roots_or_die(&c, 1.0, &o40, &na);
    b = roots_or_die(&c, 1.0, &o200, &nb);
    for (i = 0; i < nb; i++) if (!(b[i].f == b[i].f) || b[i].f <= 0) finite = 0;
    e = list_diff(a, na, b, nb);
    check(finite && nb == 2 && e >= 0 && e < 1e-3 && b[0].f < a[0].f,
          "N = 200 (symmetric cell): finite roots, converging below the N = 40 values", "%d roots, |f200/f40 - 1| <= %.2g",
          nb, e);
    free(a); free(b);
    o200.N = 120;
    o200.fmax = 150e3;
    a = roots_or_die(&cu, 0.5, &o200, &na);
    for (i = 0; i < na; i++) if (!(a[i].f == a[i].f) || a[i].f <= 0) finite = 0;
    check(finite && na >= 1, "N = 120 (unequal stubs, 482 x 482 Hermitian system): finite roots", "%d roots", na);
    free(a);
  }
}

/* ---------------------------------------------------------------------- */
/* Command line                                                           */
/* ---------------------------------------------------------------------- */

static int run(const char *args, const char *out, const char *errf)
{
  char cmd[1024];
  int rc;
  snprintf(cmd, sizeof cmd, "%s %s >%s 2>%s", g_exe, args, out, errf);
  rc = system(cmd);
  if (rc == -1) return -1;
  if (rc > 255) rc >>= 8; /* POSIX wait status */
  return rc;
}

static long file_size(const char *path)
{
  FILE *f = fopen(path, "rb");
  long n;
  if (!f) return -1;
  fseek(f, 0, SEEK_END);
  n = ftell(f);
  fclose(f);
  return n;
}

static int file_lines(const char *path)
{
  FILE *f = fopen(path, "rb");
  int c, n = 0;
  if (!f) return -1;
  while ((c = fgetc(f)) != EOF) if (c == '\n') n++;
  fclose(f);
  return n;
}

static int file_contains(const char *path, const char *s)
{
  char buf[4096];
  size_t n;
  FILE *f = fopen(path, "rb");
  if (!f) return 0;
  n = fread(buf, 1, sizeof buf - 1, f);
  fclose(f);
  buf[n] = '\0';
  return strstr(buf, s) != NULL;
}

/* A whole file, NUL-terminated, in a new buffer (NULL if unreadable). */
static char *slurp(const char *path)
{
  FILE *f = fopen(path, "rb");
  long n;
  char *b;
  if (!f) return NULL;
  fseek(f, 0, SEEK_END);
  n = ftell(f);
  rewind(f);
  b = n >= 0 ? malloc((size_t)n + 1) : NULL;
  if (b) b[fread(b, 1, (size_t)n, f)] = '\0';
  fclose(f);
  return b;
}

/* Issue 20 item 7: help per command.  `shwave --help` lists every command
** (test/check_help.sh checks each `shwave CMD --help`: its flags, defaults,
** widths and examples); the README's flag table and shwave.1's OPTIONS are
** the outputs of --help=markdown and --help=man, byte for byte (make docs
** regenerates them). */
static void test_cli_help(void)
{
  static const char *cmds[] = {"roots", "table", "bands", "gaps", "sweep", "mode", "convergence", "graded", "pulse", "cg",
                               "design", "cbands"};
  int ic, rc;
  const int ncmds = (int)(sizeof cmds / sizeof cmds[0]);
  rc = run("--help", "test_stdout.txt", "test_stderr.txt");
  {
    char *h = slurp("test_stdout.txt"), want[32];
    int miss = 0, w = 0;
    const char *p;
    for (ic = 0; h && ic < ncmds; ic++) {
      snprintf(want, sizeof want, "\n  %s ", cmds[ic]);
      if (!strstr(h, want)) miss++;
    }
    for (p = h; p && *p;) { size_t n = strcspn(p, "\n"); if (n > 100) w++; p += n + (p[n] != '\0'); }
    check(rc == 0 && h && miss == 0 && w == 0, "shwave --help: every command with its summary, lines <= 100 columns",
          "exit %d, %d commands missing, %d lines too wide", rc, miss, w);
    free(h);
  }
  {
    static const char *docs[2][3] = {{"--help=markdown", "README.md", "the README's flag table"},
                                     {"--help=man", "shwave.1", "shwave.1's OPTIONS"}};
    int d;
    for (d = 0; d < 2; d++) {
      char *gen, *doc;
      rc = run(docs[d][0], "test_stdout.txt", "test_stderr.txt");
      gen = slurp("test_stdout.txt");
      doc = slurp(docs[d][1]);
      check(rc == 0 && gen && doc && strlen(gen) > 5000 && strstr(doc, gen) != NULL,
            d == 0 ? "README.md's flag table is shwave --help=markdown, byte for byte (make docs)"
                   : "shwave.1's OPTIONS are shwave --help=man, byte for byte (make docs)",
            "%s: %ld bytes, %s %s", docs[d][0], gen ? (long)strlen(gen) : -1L, docs[d][2],
            doc && gen && strstr(doc, gen) ? "identical" : "differs: run make docs");
      free(gen); free(doc);
    }
  }
  remove("test_stdout.txt"); remove("test_stderr.txt");
}

static void test_cli_bad_input(void)
{
  static const struct { const char *args, *needle; } bad[] = {
    {"roots --d abc", "--d"},
    {"roots --d ''", "--d"},
    {"roots --d nan", "--d"},
    {"roots --d inf", "--d"},
    {"roots --d -0.001", "--d"},
    {"roots --h 0", "--h"},
    {"roots --l -1", "--l"},
    {"roots --w 0.02", "--w:"},  /* the flag typed, not --w-up (issue 20) */
    {"roots --w-down 0.011", "--w-down"},
    {"roots --N -1", "--N"},
    {"roots --N 2.5", "--N"},
    {"roots --N 100000", "--N"},
    {"roots --k 1.5", "--k"},
    {"roots --mu 0", "--mu"},
    {"roots --rho -3", "--rho"},
    {"roots --fmax 0", "--fmax"},
    {"roots --method newton", "--method"},
    {"roots --bogus 1", "--bogus"},
    {"roots --N", "--N"},
    {"roots --N 3 --N 4", "--N"},
    {"frobnicate", "frobnicate"},
    {"table --nmax 100", "--nmax"},
    {"roots --fmax 1e12", "--fmax"},
    {"roots --converge --N 5", "--converge"},
    {"roots --tol 1e-5", "--tol"},
    {"roots --nedge 4", "--nedge"},
    {"roots --basis edge --N 5", "--N"},
    {"roots --basis fourier", "--basis"},
    {"roots --basis edge --method scan", "--method"},
    {"roots --basis edge --nedge 33", "--nedge"},
    {"roots --converge --nlimit 100", "--nlimit"},
    {"table --basis edge --nmax 40", "--nmax"},
    {"bands --tol 1e-5", "--tol"},
    {"convergence --N 3", "--N"},
    {"convergence --band 999", "band"},
    {"bands --kpts 1", "--kpts"},
    {"bands --kmin 0.5 --kmax 0.2", "--kmin"},
    {"sweep --param q --from 0 --to 1 --steps 3", "--param"},
    {"sweep --param w --from 0 --to 0.02 --steps 3", "--to"},
    {"sweep --param w --from 0 --to 0.005 --steps 3 --shard 4/3", "--shard"},
    {"sweep --param w --from 0 --to 0.005", "--steps"},
    {"mode --k 0.5", "--band"},
    {"mode --k 0.5 --band 99", "--band"},
    {"bands --kpts 5 --svg test_out.svg --overlay /nonexistent-file.csv", "--overlay"},
    {"graded --case 3", "--case"},
    {"graded --fmin 1e3", "--case"},
    {"graded --case 1 --stubs x.csv", "--stubs"},
    {"graded --stubs /nonexistent-stubs.csv", "--stubs"},
    {"graded --case 1 --receivers 0.2,abc", "--receivers"},
    {"graded --case 1 --fmin 2e5 --fmax 1e5", "--fmax"},
    {"graded --case 1 --delta-c 0.5", "--delta-c"},
    {"graded --case 1 --M0 0", "--M0"},
    {"bands --kpts 3 --svg /nonexistent-dir/x.svg", "--svg"},
    {"sweep --param w --from 0.001 --to 0.002 --steps 2 --kpts 2 --svg /nonexistent-dir/x.svg", "--svg"},
  };
  int i, all = 1;
  char failed[256] = "";
  for (i = 0; i < (int)(sizeof bad / sizeof bad[0]); i++) {
    char args[512];
    int rc;
    remove("test_out.csv");
    snprintf(args, sizeof args, "%s --%s test_out.csv", bad[i].args, strncmp(bad[i].args, "mode", 4) == 0 ? "csv" : "out");
    if (strncmp(bad[i].args, "frobnicate", 10) == 0) snprintf(args, sizeof args, "%s", bad[i].args);
    rc = run(args, "test_stdout.txt", "test_stderr.txt");
    if (rc != 2 || file_size("test_stdout.txt") != 0 || file_lines("test_stderr.txt") != 1 ||
        !file_contains("test_stderr.txt", bad[i].needle) || file_size("test_out.csv") >= 0 ||
        file_size("test_out.csv.tmp~") >= 0) {
      all = 0;
      snprintf(failed, sizeof failed, "'%s' (exit %d)", bad[i].args, rc);
    }
  }
  check(all, "bad input: exit 2, one line on stderr naming the flag, nothing on stdout, no file",
        "%d cases%s%s", (int)(sizeof bad / sizeof bad[0]), failed[0] ? "; first failure " : "", failed);
  {  /* several outputs: one failing leaves none of them, and nothing on stdout */
    int rc;
    remove("test_out.csv");
    rc = run("mode --k 0.5 --band 2 --csv test_out.csv --svg /nonexistent-dir/x.svg", "test_stdout.txt", "test_stderr.txt");
    check(rc == 2 && file_size("test_out.csv") < 0 && file_size("test_out.csv.tmp~") < 0 && file_size("test_stdout.txt") == 0,
          "an unwritable second output (--svg) leaves no first output (--csv) and nothing on stdout", "exit %d", rc);
    rc = run("bands --kpts 3 --quiet --svg /nonexistent-dir/x.svg", "test_stdout.txt", "test_stderr.txt");
    check(rc == 2 && file_size("test_stdout.txt") == 0, "a failing --svg leaves nothing on stdout either (CSV to stdout)",
          "exit %d, %ld bytes on stdout", rc, file_size("test_stdout.txt"));
  }
  {
    int rc = run("roots --out /nonexistent-dir/x.csv", "test_stdout.txt", "test_stderr.txt");
    check(rc == 2 && file_contains("test_stderr.txt", "--out") && file_size("test_stdout.txt") == 0,
          "unwritable output path: exit 2 naming --out", "exit %d", rc);
  }
  {
    int rc = run("roots --k 1 --out test_out.csv", "test_stdout.txt", "test_stderr.txt");
    check(rc == 0 && file_lines("test_out.csv") == 9 && file_contains("test_out.csv", "band,f_Hz,parity\n1,132742.00"),
          "roots --out writes the CSV (header band,f_Hz,parity)", "exit %d, %d lines", rc, file_lines("test_out.csv"));
  }
  test_cli_help();
  remove("test_out.csv"); remove("test_stdout.txt"); remove("test_stderr.txt");
}

/* Compares two CSV files numerically cell by cell (relative tolerance tol),
** skipping '#' comment lines; returns the largest relative difference or
** -1 on a structural mismatch. */
static double csv_compare(const char *pa, const char *pb, double tol, char *why, size_t wl)
{
  FILE *fa = fopen(pa, "rb"), *fb = fopen(pb, "rb");
  char la[8192], lb[8192];
  double worst = 0.0;
  int line = 0;
  if (!fa || !fb) {
    snprintf(why, wl, "cannot open %s", !fa ? pa : pb);
    if (fa) fclose(fa);
    if (fb) fclose(fb);
    return -1;
  }
  for (;;) {
    char *ra, *rb, *pa2, *pb2;
    do ra = fgets(la, sizeof la, fa); while (ra && la[0] == '#');
    do rb = fgets(lb, sizeof lb, fb); while (rb && lb[0] == '#');
    line++;
    if (!ra || !rb) {
      if (ra || rb) { snprintf(why, wl, "line count differs at line %d", line); worst = -1; }
      break;
    }
    pa2 = la; pb2 = lb;
    for (;;) {
      char *ea, *eb;
      double x = strtod(pa2, &ea), y = strtod(pb2, &eb);
      if (ea == pa2 || eb == pb2) {  /* text cells must match exactly */
        size_t na = strcspn(pa2, ",\r\n"), nb = strcspn(pb2, ",\r\n");
        if (na != nb || strncmp(pa2, pb2, na) != 0) {
          snprintf(why, wl, "line %d: '%.*s' vs '%.*s'", line, (int)na, pa2, (int)nb, pb2);
          worst = -1;
          goto done;
        }
        ea = pa2 + na; eb = pb2 + nb;
      } else {
        double e = relerr(x, y);
        if (x == 0 && y == 0) e = 0;
        if (e > worst) worst = e;
        if (e > tol) { snprintf(why, wl, "line %d: %.12g vs %.12g", line, x, y); }
      }
      if (*ea != ',' || *eb != ',') {
        if ((*ea == ',') != (*eb == ',')) { snprintf(why, wl, "line %d: cell count", line); worst = -1; goto done; }
        break;
      }
      pa2 = ea + 1; pb2 = eb + 1;
    }
  }
done:
  fclose(fa);
  fclose(fb);
  return worst;
}

/* Each golden file in data/ records in its first line the command that made
** it ("# command: shwave ..."); rerun it and compare. */
static void test_golden(void)
{
  static const char *files[] = {"data/table1.csv", "data/table2.csv", "data/fig2a_bands.csv", "data/fig2b_bands.csv",
                                "data/fig2c_bands.csv"};
  int i;
  for (i = 0; i < (int)(sizeof files / sizeof files[0]); i++) {
    char line[1024], args[1024], name[256], why[256] = "";
    FILE *f = fopen(files[i], "rb");
    double e = -1;
    int rc = -1;
    if (f && fgets(line, sizeof line, f) && strncmp(line, "# command: shwave ", 18) == 0) {
      line[strcspn(line, "\r\n")] = '\0';
      snprintf(args, sizeof args, "%.900s --quiet --out test_golden.csv", line + 18);
      rc = run(args, "test_stdout.txt", "test_stderr.txt");
      if (rc == 0) e = csv_compare("test_golden.csv", files[i], 1e-9, why, sizeof why);
    } else {
      snprintf(why, sizeof why, "missing or without a '# command:' line");
    }
    if (f) fclose(f);
    snprintf(name, sizeof name, "golden file %s is reproduced (rel. 1e-9)", files[i]);
    check(rc == 0 && e >= 0 && e <= 1e-9, name, "exit %d, max rel. difference %.2g %s", rc, e, why);
  }
  remove("test_golden.csv"); remove("test_stdout.txt"); remove("test_stderr.txt");
}


/* ---------------------------------------------------------------------- */
/* Band structure: parity, mode shapes, gaps, sweeps (issue 3)            */
/* ---------------------------------------------------------------------- */

static void test_parity(void)
{
  shw_cell c = cell_sym(0.6, 0.5);
  shw_opts o = opts(4, 500e3, SHW_METHOD_COUNT);
  solver s;
  rootlist L = {0, 0, NULL};
  shw_root *r;
  int n, i, ok = 1, nS = 0, nA = 0;
  double e;
  char err[SHW_ERRLEN];
  r = roots_or_die(&c, 0.37, &o, &n);
  solver_init(&s, &c, 0.37, &o, err);
  roots_count_block(&s, BLOCK_FULL, 2 * PI * o.fmax, '-', &L, err);
  solver_free(&s);
  for (i = 0; i < L.n; i++) L.r[i].f /= 2 * PI;
  if (L.n != n) ok = 0;
  e = 0;
  for (i = 0; ok && i < n; i++) e = fmax(e, relerr(r[i].f, L.r[i].f));
  check(ok && e < 1e-11, "parity: the S and A half-problems together give the whole problem's roots",
        "%d roots, max rel. difference %.2g", n, e);
  /* each S (A) root's mode, computed from the whole problem, is even (odd) in x1 */
  ok = 1;
  for (i = 0; i < n; i++) {
    shw_mode *m;
    int j;
    double worst = 0, scale = 0;
    if (mode_new(&c, 0.37, &o, i + 1, BLOCK_FULL, &m, err) != SHW_OK) { ok = 0; break; }
    for (j = 0; j < 40; j++) {
      double x1 = c.h * (j % 8) / 8.0 + 0.3 * c.h / 8.0, x2 = -0.5 * c.l + c.l * j / 40.0, ra, ia, rb, ib;
      shw_mode_eval(m, x1, x2, &ra, &ia);
      shw_mode_eval(m, -x1, x2, &rb, &ib);
      if (r[i].parity == 'S') worst = fmax(worst, hypot(ra - rb, ia - ib));
      else worst = fmax(worst, hypot(ra + rb, ia + ib));
      scale = fmax(scale, hypot(ra, ia));
    }
    if (worst > 1e-6 * scale) ok = 0;
    if (r[i].parity == 'S') nS++; else nA++;
    shw_mode_free(m);
  }
  check(ok && nS > 2 && nA > 2, "parity: modes of S roots are even in x1, of A roots odd (from the whole problem)",
        "%d S and %d A roots", nS, nA);
  free(r); free(L.r);
}

/* L2 mismatch of displacement (over the stub base) and of traction (over
** the period) at the face x1 = +-h, relative to the field there. */
static void interface_residual(const shw_mode *m, int up, double *rd, double *rt)
{
  int j, np = 2000;
  double su = 0, sdu = 0, nu = 0, ndu = 0, x1 = up ? m->c.h : -m->c.h, w = up ? m->c.w_up : m->c.w_down;
  for (j = 0; j < np; j++) {
    double x2 = -0.5 * m->c.l + m->c.l * (j + 0.5) / np;
    cx u, du, us, dus;
    mode_plate(m, x1, x2, &u, &du);
    if (fabs(x2) < 0.5 * w) {
      mode_stub(m, up, x1, x2, &us, &dus);
      su += pow(cx_abs(cx_sub(u, us)), 2);
      nu += pow(cx_abs(us), 2);
    } else {
      dus = cx_make(0, 0);
    }
    sdu += pow(cx_abs(cx_sub(du, dus)), 2);
    ndu += pow(cx_abs(du), 2);
  }
  *rd = sqrt(su / nu);
  *rt = sqrt(sdu / ndu);
}

static void test_mode_continuity(void)
{
  int t;
  for (t = 0; t < 2; t++) {
    shw_cell c = t == 0 ? cell_sym(0.2, 0.2) : cell_unequal();
    int Ns[2] = {4, 24}, j, face, ok = 1;
    double rd[2][2], rt[2][2], bloch = 0;
    char err[SHW_ERRLEN], name[200];
    for (j = 0; j < 2; j++) {
      shw_opts o = opts(Ns[j], 500e3, SHW_METHOD_COUNT);
      shw_mode *m;
      int i;
      if (shw_mode_new(&c, 0.5, &o, 2, &m, err) != SHW_OK) { ok = 0; break; }
      for (face = 0; face < 2; face++) interface_residual(m, face == 0, &rd[j][face], &rt[j][face]);
      for (i = 0; i <= 10; i++) {  /* Bloch: u(x1, l/2) = exp(i k l) u(x1, -l/2) */
        cx a, b, da, db, e = cx_make(cos(m->k * c.l), sin(m->k * c.l));
        double x1 = -c.h + 2 * c.h * i / 10.0;
        mode_plate(m, x1, -0.5 * c.l, &a, &da);
        mode_plate(m, x1, 0.5 * c.l, &b, &db);
        bloch = fmax(bloch, cx_abs(cx_sub(b, cx_mul(e, a))) / cx_abs(b));
      }
      shw_mode_free(m);
    }
    for (face = 0; ok && face < 2; face++)
      if (!(rd[1][face] < 0.5 * rd[0][face] && rt[1][face] < 0.8 * rt[0][face] && rd[1][face] < 0.05)) ok = 0;
    snprintf(name, sizeof name, "mode shape (%s, band 2, kl/pi = 0.5): continuity residuals at x1 = +-h fall with N",
             t == 0 ? "Fig. 2(a) cell" : "unequal stubs");
    check(ok, name, "L2 mismatch N = 4 -> 24: displacement %.2g -> %.2g and %.2g -> %.2g, traction %.2g -> %.2g and %.2g -> %.2g (upper, lower face)",
          rd[0][0], rd[1][0], rd[0][1], rd[1][1], rt[0][0], rt[1][0], rt[0][1], rt[1][1]);
    snprintf(name, sizeof name, "mode shape (%s): Bloch-periodic, u(x2 + l) = exp(ikl) u(x2)",
             t == 0 ? "Fig. 2(a) cell" : "unequal stubs");
    check(bloch < 1e-11, name, "max rel. error %.2g", bloch);
  }
}

static void test_gaps(void)
{
  shw_cell c = cell_sym(0.2, 0.2), flat = cell_sym(0.0, 0.2);
  shw_opts o = opts(3, 500e3, SHW_METHOD_COUNT);
  shw_gap *G;
  int ng, j, b, n;
  double dense[2] = {-1, DBL_MAX};
  char err[SHW_ERRLEN];
  shw_gaps(&flat, &o, 0, 1, 21, &G, &ng, err);
  check(ng == 0, "gaps: the flat plate has none (its bands touch at k = 0 and pi/l)", "%d gaps", ng);
  free(G);
  flat = cell_sym(0.2, 0.0);
  shw_gaps(&flat, &o, 0, 1, 21, &G, &ng, err);
  check(ng == 0, "gaps: w = 0 (no stubs) has none", "%d gaps", ng);
  free(G);
  shw_gaps(&c, &o, 0, 1, 11, &G, &ng, err);
  /* brute force: bands 1 and 2 on 401 k points */
  for (j = 0; j <= 400; j++) {
    shw_root *r;
    r = roots_or_die(&c, j / 400.0, &o, &n);
    for (b = 0; b < 2 && n >= 2; b++) {
      if (b == 0) dense[0] = fmax(dense[0], r[0].f);
      else dense[1] = fmin(dense[1], r[1].f);
    }
    free(r);
  }
  check(ng == 5, "gaps: five absolute gaps below 500 kHz for the Fig. 2(a) cell, as the paper says", "%d gaps", ng);
  if (ng > 0) {
    /* the refined edges must be at least as extreme as any sample, and close to the samples */
    check(G[0].lo >= dense[0] && G[0].hi <= dense[1] && relerr(G[0].lo, dense[0]) < 1e-6 &&
              relerr(G[0].hi, dense[1]) < 1e-6 && G[0].band == 1,
          "gaps: the first gap's edges (11 k points, refined) contain and match a 401-point brute force",
          "%.9g-%.9g vs %.9g-%.9g Hz", G[0].lo, G[0].hi, dense[0], dense[1]);
    check(relerr(G[0].lo, 132.6e3) < 3e-3 && relerr(G[0].hi, 160.2e3) < 3e-3 &&
              fabs(0.5 * (G[0].lo + G[0].hi) * c.l / sqrt(c.mu / c.rho) - 0.47) < 0.005,
          "gaps: the first gap matches the paper's 132.6-160.2 kHz, centre f l/c = 0.47", "%.1f-%.1f kHz, f l/c = %.3f",
          G[0].lo / 1e3, G[0].hi / 1e3, 0.5 * (G[0].lo + G[0].hi) * c.l / sqrt(c.mu / c.rho));
  }
  free(G);
}

static int files_equal(const char *a, const char *b)
{
  FILE *fa = fopen(a, "rb"), *fb = fopen(b, "rb");
  int ca, cb, eq = fa && fb;
  while (eq) {
    ca = fgetc(fa); cb = fgetc(fb);
    if (ca != cb) eq = 0;
    if (ca == EOF || cb == EOF) break;
  }
  if (fa) fclose(fa);
  if (fb) fclose(fb);
  return eq;
}

/* Appends file src to dst, skipping its first line when skip_header. */
static void append_file(FILE *dst, const char *src, int skip_header)
{
  FILE *f = fopen(src, "rb");
  int c, first = 1;
  if (!f) return;
  while ((c = fgetc(f)) != EOF) {
    if (!(skip_header && first)) fputc(c, dst);
    if (c == '\n') first = 0;
  }
  fclose(f);
}

static void test_sweep_shards(void)
{
  const char *base = "sweep --param w --from 0.001 --to 0.009 --steps 7 --d 0.005 --kpts 11 --quiet";
  char args[512];
  int i, rc = 0;
  FILE *cat;
  snprintf(args, sizeof args, "%s --out test_sweep_all.csv", base);
  rc |= run(args, "test_stdout.txt", "test_stderr.txt");
  cat = fopen("test_sweep_cat.csv", "wb");
  for (i = 1; i <= 3; i++) {
    char part[64];
    snprintf(part, sizeof part, "test_sweep_%d.csv", i);
    snprintf(args, sizeof args, "%s --shard %d/3 --out %s", base, i, part);
    rc |= run(args, "test_stdout.txt", "test_stderr.txt");
    append_file(cat, part, i > 1);
    remove(part);
  }
  fclose(cat);
  check(rc == 0 && file_lines("test_sweep_all.csv") > 7 && files_equal("test_sweep_all.csv", "test_sweep_cat.csv"),
        "sweep: shards 1/3, 2/3, 3/3 concatenated (header once) are byte-identical to one run", "%d lines",
        file_lines("test_sweep_all.csv"));
  remove("test_sweep_all.csv"); remove("test_sweep_cat.csv");
}

/* The VTK legacy file of a mode: header, counts and values consistent. */
static void test_mode_files(void)
{
  int rc = run("mode --k 1 --band 2 --res 41 --vtk test_mode.vtk --csv test_mode.csv --svg test_mode.svg",
               "test_stdout.txt", "test_stderr.txt");
  FILE *f = fopen("test_mode.vtk", "rb");
  char line[512];
  int np = -1, nc = -1, nsz = -1, nct = -1, npd = -1, nsc = 0, ok = f != NULL, nvals = 0, bad = 0;
  double vmax = 0;
  while (f && fgets(line, sizeof line, f)) {
    double v;
    if (sscanf(line, "POINTS %d", &np) == 1) continue;
    if (sscanf(line, "CELLS %d %d", &nc, &nsz) == 2) continue;
    if (sscanf(line, "CELL_TYPES %d", &nct) == 1) continue;
    if (sscanf(line, "POINT_DATA %d", &npd) == 1) continue;
    if (strncmp(line, "SCALARS", 7) == 0) { nsc++; continue; }
    if (nsc > 0 && strncmp(line, "LOOKUP", 6) != 0 && sscanf(line, "%lf", &v) == 1) {
      nvals++;
      if (!(v == v) || fabs(v) > 1.0 + 1e-9) bad++;
      vmax = fmax(vmax, fabs(v));
    }
  }
  if (f) fclose(f);
  ok = ok && rc == 0 && np > 100 && nc > 50 && nsz == 5 * nc && nct == nc && npd == np && nsc == 3 &&
       nvals == 3 * np && bad == 0 && fabs(vmax - 1.0) < 1e-9;
  check(ok, "mode --vtk: a consistent VTK legacy unstructured grid, max |u| = 1, no NaN",
        "%d points, %d cells, %d values, max %.12g", np, nc, nvals, vmax);
  check(rc == 0 && file_contains("test_mode.csv", "x1_m,x2_m,re_u,im_u,abs_u\n") &&
            file_contains("test_mode.svg", "<svg") && file_contains("test_stdout.txt", "band,k,f_Hz,parity\n2,1,160451."),
        "mode --csv and --svg written; stdout names the band and frequency", "");
  remove("test_mode.vtk"); remove("test_mode.csv"); remove("test_mode.svg");
  remove("test_stdout.txt"); remove("test_stderr.txt");
}


/* ---------------------------------------------------------------------- */
/* Converged values (issue 6)                                             */
/* ---------------------------------------------------------------------- */

static void test_converged(void)
{
  char err[SHW_ERRLEN];
  shw_root *r = NULL, *q = NULL;
  int n = 0, nq = 0, i, rc, ok;
  shw_info info;
  /* flat plate: every truncation is exact, so is the limit, with err 0 */
  {
    shw_cell c = cell_sym(0.0, 0.2);
    shw_opts o = opts(3, 500e3, SHW_METHOD_COUNT), of = opts(200, 500e3, SHW_METHOD_COUNT);
    double e;
    o.basis = SHW_BASIS_PAPER;  /* the extrapolation in N of Part 11 (the default is the corner-exact basis) */
    rc = shw_roots_converged(&c, 0.3, &o, 1e-9, 400, &r, &n, &info, err);
    shw_flat_roots(&c, 0.3, &of, &q, &nq, err);
    e = rc == SHW_OK ? list_diff(r, n, q, nq) : -1;
    for (i = 0, ok = rc == SHW_OK; ok && i < n; i++) if (r[i].err > 1e-9 * r[i].f) ok = 0;
    check(ok && e >= 0 && e < 1e-10, "--converge on the flat plate: Eq. (18), error estimates ~0",
          "%d roots, max rel. error %.2g", n, e);
    free(r); free(q);
  }
  /* the Table 1 cell: against an independent extrapolation from N = 40, 80, 160 */
  {
    shw_cell c = cell_sym(0.2, 0.2);
    shw_opts o = opts(3, 440e3, SHW_METHOD_COUNT);
    shw_root *L[3];
    int nl[3], Ns[3] = {40, 80, 160}, j;
    double worst = 0, worst_err = 0;
    o.basis = SHW_BASIS_PAPER;
    rc = shw_roots_converged(&c, 1.0, &o, 1e-4, 400, &r, &n, &info, err);  /* issue 23: honest bars, N <= 400 */
    for (j = 0; j < 3; j++) {
      shw_opts oj = opts(Ns[j], 460e3, SHW_METHOD_COUNT);
      L[j] = roots_or_die(&c, 1.0, &oj, &nl[j]);
    }
    ok = rc == SHW_OK && n == 6 && nl[0] >= 6 && nl[1] >= 6 && nl[2] >= 6;
    for (i = 0; ok && i < n; i++) {
      /* f = f_inf + a N^-4/3 + b N^-2 through the three points */
      double A[9], b[3], x[3];
      for (j = 0; j < 3; j++) {
        A[3 * j] = 1; A[3 * j + 1] = pow(Ns[j], -4.0 / 3.0); A[3 * j + 2] = pow(Ns[j], -2.0);
        b[j] = L[j][i].f;
      }
      small_lstsq(3, 3, A, b, x);
      worst = fmax(worst, relerr(r[i].f, x[0]));
      worst_err = fmax(worst_err, r[i].err / r[i].f);
    }
    check(ok && worst < 1e-5 && worst_err < 1e-4,
          "--converge (tol 1e-4), Table 1 cell: agrees with a separate extrapolation from N = 40, 80, 160",
          "%d roots up to N = %d, max rel. difference %.2g, max estimated rel. error %.2g", n, info.N, worst, worst_err);
    for (j = 0; j < 3; j++) free(L[j]);
    free(r);
  }
  rc = shw_roots_converged(&(shw_cell){0.01, 0.0025, 0.002, 0.002, 0.002, 0.002, 26.32e9, 2700}, 1.0,
                           &(shw_opts){3, -1, 500e3, 0, 0, SHW_BASIS_PAPER, 0}, 1e-12, 40, &r, &n, NULL, err);
  check(rc == SHW_ENUMERIC && strstr(err, "not converged") != NULL,
        "--converge that cannot reach tol by nmax fails with SHW_ENUMERIC and says so", "%s", err);
}


/* Complete root finding: close and degenerate roots (issue 6). */
static void test_close_roots(void)
{
  shw_cell c = cell_sym(0.8, 0.5);
  shw_opts oc = opts(3, 200e3, SHW_METHOD_COUNT), os = opts(3, 200e3, SHW_METHOD_SCAN);
  shw_root *a, *b;
  int na, nb, i, pair = 0;
  a = roots_or_die(&c, 1.0, &oc, &na);
  for (i = 0; i + 1 < na; i++)
    if (a[i].f > 170e3 && a[i + 1].f < 180e3 && a[i].parity == a[i + 1].parity) pair = 1;
  os.df = 5e3;  /* coarser than the pair's 2.5 kHz spacing */
  b = roots_or_die(&c, 1.0, &os, &nb);
  check(pair && nb == na - 2, "Table 2's close S pair (176.4 / 178.7 kHz): the count finds both, a 5 kHz scan loses both",
        "count %d roots, scan %d", na, nb);
  free(a); free(b);
  /* exactly degenerate: the flat plate at k = 0 has double roots (gamma = +-1, +-2), each reported twice */
  {
    shw_cell f = cell_sym(0.0, 0.2);
    shw_opts o = opts(3, 700e3, SHW_METHOD_COUNT);
    int n, doubles = 0;
    a = roots_or_die(&f, 0.0, &o, &n);
    for (i = 0; i + 1 < n; i++) if (a[i].f > 0 && relerr(a[i + 1].f, a[i].f) < 1e-13) doubles++;
    check(doubles >= 3, "flat plate, k = 0: each double root (gamma and -gamma) is reported twice", "%d doubles in %d roots",
          doubles, n);
    free(a);
  }
}


/* Reads a converged-roots CSV (band,f_Hz,parity,err_Hz, '#' comments);
** returns the number of rows (at most max). */
static int read_converged(const char *path, double *f, double *e, char *par, int max)
{
  FILE *fp = fopen(path, "rb");
  char line[256];
  int n = 0, b;
  if (!fp) return -1;
  while (n < max && fgets(line, sizeof line, fp))
    if (line[0] != '#' && sscanf(line, "%d,%lf,%c,%lf", &b, &f[n], &par[n], &e[n]) == 4) n++;
  fclose(fp);
  return n;
}

/* The converged golden files are reproduced within their error bars. */
static void test_golden_converged(void)
{
  static const char *cells[] = {"fig2a", "fig2b", "fig2c"}, *ks[] = {"0", "0.5", "1"};
  int i, j, all = 1, files = 0, rows = 0;
  double worst = 0;
  char why[256] = "";
  for (i = 0; i < 10; i++) {
    char path[128], line[512], args[640];
    double fg[64], eg[64], fn[64], en[64];
    char pg[64], pn[64];
    int ng, nn, rc;
    FILE *fp;
    if (i < 9) snprintf(path, sizeof path, "data/converged_%s_k%s.csv", cells[i % 3], ks[i / 3]);
    else snprintf(path, sizeof path, "data/converged_table2_k1.csv");
    fp = fopen(path, "rb");
    if (!fp || !fgets(line, sizeof line, fp) || strncmp(line, "# command: shwave ", 18) != 0) {
      all = 0;
      snprintf(why, sizeof why, "%s: missing or no command line", path);
      if (fp) fclose(fp);
      continue;
    }
    fclose(fp);
    line[strcspn(line, "\r\n")] = '\0';
    snprintf(args, sizeof args, "%s --quiet --out test_conv.csv", line + 18);
    rc = run(args, "test_stdout.txt", "test_stderr.txt");
    ng = read_converged(path, fg, eg, pg, 64);
    nn = read_converged("test_conv.csv", fn, en, pn, 64);
    files++;
    if (rc != 0 || ng != nn || ng < 5) {
      all = 0;
      snprintf(why, sizeof why, "%s: exit %d, %d vs %d rows", path, rc, nn, ng);
      continue;
    }
    for (j = 0; j < ng; j++) {
      double d = fabs(fn[j] - fg[j]), bar = eg[j] + en[j] + 1e-12 * fg[j];
      rows++;
      if (pn[j] != pg[j] || d > bar || eg[j] > 1e-7 * fg[j]) {
        all = 0;
        snprintf(why, sizeof why, "%s row %d: %.12g vs %.12g (+- %.3g)", path, j + 1, fn[j], fg[j], eg[j]);
      }
      if (bar > 0 && d / bar > worst) worst = d / bar;
    }
  }
  remove("test_conv.csv"); remove("test_stdout.txt"); remove("test_stderr.txt");
  check(all && files == 10, "golden converged values (Fig. 2 cells at kl/pi = 0, 0.5, 1; Table 2 cell) reproduced within their error bars",
        "%d files, %d roots, all err_Hz <= 1e-7 f, worst |difference| / error bar = %.2g %s", files, rows, worst, why);
}


/* ---------------------------------------------------------------------- */
/* Robustness: numerical edge cases and determinism (issue 7)             */
/* ---------------------------------------------------------------------- */

static int finite_num(double x) { return x == x && x <= DBL_MAX && x >= -DBL_MAX; }

static void test_numerical_faults(void)
{
  /* cells: tiny stubs, stubs over the whole period, the paper's, one tiny and one wide */
  double dw[4][4] = {{1e-9, 1e-9, 1e-9, 1e-9}, {0.2, 1.0, 0.3, 1.0}, {0.2, 0.2, 0.2, 0.2}, {1e-9, 0.3, 0.5, 1.0}};
  double Ks[3] = {0.0, 1.0, 0.5};
  int Nn[2] = {0, 3}, ci, ki, ni, cases = 0, bad = 0, dets = 0;
  char err[SHW_ERRLEN], where[200] = "";
  for (ci = 0; ci < 4; ci++)
    for (ki = 0; ki < 3; ki++)
      for (ni = 0; ni < 2; ni++) {
        shw_cell c;
        shw_opts o = opts(Nn[ni], 500e3, SHW_METHOD_COUNT);
        shw_root *r;
        int n, i, g, m, cnt, rc;
        double cs, k, fs[64];
        int nf = 0;
        shw_cell_default(&c);
        c.d_up = dw[ci][0] * c.l; c.w_up = dw[ci][1] * c.l; c.d_down = dw[ci][2] * c.l; c.w_down = dw[ci][3] * c.l;
        cs = sqrt(c.mu / c.rho);
        k = Ks[ki] * PI / c.l;
        rc = shw_roots(&c, Ks[ki], &o, &r, &n, NULL, err);
        cases++;
        if (rc != SHW_OK) { bad++; snprintf(where, sizeof where, "roots: %.150s", err); continue; }
        for (i = 0; i < n; i++) if (!finite_num(r[i].f)) { bad++; snprintf(where, sizeof where, "root %d not finite", i); }
        free(r);
        /* frequencies exactly at the cut-offs k1 = 0, q = 0 and at cos(q d) = 0 */
        for (g = -Nn[ni]; g <= Nn[ni] && nf < 60; g++) fs[nf++] = cs * fabs(k + 2 * PI * g / c.l) / (2 * PI);
        for (m = 0; m <= Nn[ni] && nf < 60; m++) {
          double al = m * PI / c.w_up;
          fs[nf++] = cs * al / (2 * PI);
          fs[nf++] = cs * sqrt(al * al + pow(PI / (2 * c.d_up), 2)) / (2 * PI);
        }
        for (i = 0; i < nf; i++) {
          double mr, mi;
          int e, b;
          if (!(fs[i] > 0 && fs[i] < 1e7)) continue;
          for (b = 0; b < (cell_symmetric(&c) ? 3 : 1); b++) {
            dets++;
            if (shw_det(&c, Ks[ki], &o, fs[i], b, &mr, &mi, &e, err) != SHW_OK || !finite_num(mr) || !finite_num(mi)) {
              bad++;
              snprintf(where, sizeof where, "det at %.6g Hz", fs[i]);
            }
          }
          if (shw_count(&c, Ks[ki], &o, fs[i], &cnt, err) != SHW_OK || cnt < 0) { bad++; snprintf(where, sizeof where, "count"); }
        }
      }
  check(bad == 0, "numerical edge cases: tiny (1e-9 l) and full-width stubs, k = 0 and pi/l, N = 0 and 3, f at cut-offs and poles: no NaN, no Inf",
        "%d cells x k x N, %d determinants at cut-offs%s%s", cases, dets, where[0] ? "; " : "", where);
}

static void test_determinism(void)
{
  static const char *cmds[] = {
    "roots --k 0.3 --out test_det_A.csv",
    "table --k 1 --nmax 2 --quiet --out test_det_A.csv",
    "bands --kpts 5 --quiet --out test_det_A.csv --svg test_det_A.svg",
    "gaps --kpts 5 --out test_det_A.csv",
    "sweep --param d --from 0 --to 0.004 --steps 3 --kpts 5 --quiet --out test_det_A.csv --svg test_det_A.svg",
    "mode --k 0.5 --band 2 --res 21 --vtk test_det_A.vtk --csv test_det_A.csv --svg test_det_A.svg",
    "roots --k 0.5 --converge --tol 1e-5 --quiet --out test_det_A.csv",
    "graded --case 1 --fmin 100e3 --fmax 110e3 --df 5e3 --quiet --out test_det_A.csv --svg test_det_A.svg",
  };
  int i, j, all = 1;
  char failed[640] = "";
  for (i = 0; i < (int)(sizeof cmds / sizeof cmds[0]); i++) {
    static const char *ext[] = {"csv", "svg", "vtk"};
    char args[512], *p;
    int rc1, rc2, same = 1;
    rc1 = run(cmds[i], "test_stdout.txt", "test_stderr.txt");
    for (j = 0; j < 3; j++) {
      char a[64], b[64];
      snprintf(a, sizeof a, "test_det_A.%s", ext[j]);
      snprintf(b, sizeof b, "test_det_B.%s", ext[j]);
      rename(a, b);
    }
    rename("test_stdout.txt", "test_stdout_B.txt");
    rc2 = run(cmds[i], "test_stdout.txt", "test_stderr.txt");
    for (j = 0; j < 3; j++) {
      char a[64], b[64];
      snprintf(a, sizeof a, "test_det_A.%s", ext[j]);
      snprintf(b, sizeof b, "test_det_B.%s", ext[j]);
      if (file_size(b) >= 0 && !files_equal(a, b)) same = 0;
      remove(a);
      remove(b);
    }
    if (!files_equal("test_stdout.txt", "test_stdout_B.txt")) same = 0;
    if (rc1 != 0 || rc2 != 0 || !same) {
      all = 0;
      snprintf(args, sizeof args, "%s", cmds[i]);
      p = strchr(args, ' ');
      if (p) *p = '\0';
      snprintf(failed, sizeof failed, "%s (exit %d, %d, %s)", args, rc1, rc2, same ? "same" : "different");
    }
  }
  remove("test_stdout.txt"); remove("test_stdout_B.txt"); remove("test_stderr.txt");
  check(all, "determinism: every subcommand run twice gives byte-identical files and stdout", "%d commands%s%s",
        (int)(sizeof cmds / sizeof cmds[0]), failed[0] ? "; failed: " : "", failed);
}


/* ---------------------------------------------------------------------- */
/* Independent check: the stored FreeFEM reference (test/fem/results)     */
/* ---------------------------------------------------------------------- */

/* Reads mode,f_Hz,err_Hz[,...] rows of a FreeFEM result file. */
static int read_fem(const char *path, double *f, double *e, int max)
{
  FILE *fp = fopen(path, "rb");
  char line[512];
  int n = 0, m;
  if (!fp) return -1;
  while (n < max && fgets(line, sizeof line, fp))
    if (sscanf(line, "%d,%lf,%lf", &m, &f[n], &e[n]) == 3) n++;
  fclose(fp);
  return n;
}

/* The six cells of test/fem/results (kl/pi, then d_up, w_up, d_down, w_down
** in units of l), shared by this test and test_edge_fem. */
typedef struct { const char *file; double K, dup, wup, ddn, wdn; } fem_case;
static const fem_case fem_cases[] = {
  {"test/fem/results/b_table1_K1.csv", 1.0, 0.2, 0.2, 0.2, 0.2},
  {"test/fem/results/c_table2_K1.csv", 1.0, 0.8, 0.5, 0.8, 0.5},
  {"test/fem/results/d_fig2a_K0.csv", 0.0, 0.2, 0.2, 0.2, 0.2},
  {"test/fem/results/d_fig2a_K0.5.csv", 0.5, 0.2, 0.2, 0.2, 0.2},
  {"test/fem/results/e_fig2c_K0.5.csv", 0.5, 0.6, 0.5, 0.6, 0.5},
  {"test/fem/results/f_unequal_K0.5.csv", 0.5, 0.3, 0.4, 0.1, 0.7},
};
#define FEM_NCASES ((int)(sizeof fem_cases / sizeof fem_cases[0]))

static void test_fem_reference(void)
{
  const fem_case *cases = fem_cases;
  int i, j, all = 1, modes = 0;
  double worst = 0, worst_rel = 0;
  char why[256] = "", err[SHW_ERRLEN];
  for (i = 0; i < FEM_NCASES; i++) {
    double f[16], e[16];
    int nf = read_fem(cases[i].file, f, e, 16), n, rc;
    shw_cell c;
    shw_opts o = opts(3, 500e3, SHW_METHOD_COUNT);
    shw_root *r;
    shw_cell_default(&c);
    c.d_up = cases[i].dup * c.l; c.w_up = cases[i].wup * c.l; c.d_down = cases[i].ddn * c.l; c.w_down = cases[i].wdn * c.l;
    o.basis = SHW_BASIS_PAPER;  /* the extrapolation in N; test_edge_fem checks the corner-exact basis */
    rc = shw_roots_converged(&c, cases[i].K, &o, 1e-4, 400, &r, &n, NULL, err);  /* the paper basis: honest bars (issue 23) */
    if (nf < 5 || rc != SHW_OK) {
      all = 0;
      snprintf(why, sizeof why, "%s: %d FEM rows, rc %d", cases[i].file, nf, rc);
      if (rc == SHW_OK) free(r);
      continue;
    }
    for (j = 0; j < nf && j < n; j++) {
      double d = fabs(r[j].f - f[j]), bar = e[j] + r[j].err + 1e-12 * f[j];
      modes++;
      if (d > bar) { all = 0; snprintf(why, sizeof why, "%s mode %d: %.9g vs FEM %.9g +- %.2g", cases[i].file, j + 1, r[j].f, f[j], e[j]); }
      if (bar > 0 && d / bar > worst) worst = d / bar;
      if (f[j] > 0 && d / f[j] > worst_rel) worst_rel = d / f[j];
    }
    free(r);
  }
  check(all && modes > 30, "--converge --basis paper (tol 1e-4) agrees with the FreeFEM P2 reference (mesh-extrapolated) within both error bars",
        "%d modes in 6 cells (incl. unequal stubs), max |difference| = %.2g relative, %.2g of the combined error bar %s",
        modes, worst_rel, worst, why);
}


/* The local Bloch group velocity against the flat plate's analytic SH
** dispersion: cg = c sqrt(1 - (m c / (4 h f))^2) for SH_m (issue 5). */
static void test_bloch_cg(void)
{
  shw_cell c = cell_sym(0.0, 0.2);
  shw_opts o = opts(3, 600e3, SHW_METHOD_COUNT);
  double cs = sqrt(c.mu / c.rho), worst = 0, K, cg;
  int i, n = 0, ok = 1, band;
  char err[SHW_ERRLEN];
  struct { double f; char par; int m; } cases[] = {
    {80e3, 'S', 0}, {200e3, 'S', 0}, {330e3, 'A', 1}, {450e3, 'A', 1}, {560e3, 'A', 1}, {580e3, 'S', 0},
  };
  for (i = 0; i < FEM_NCASES; i++) {
    double fc = cases[i].m * cs / (4 * c.h), want = cs * sqrt(1 - pow(fc / cases[i].f, 2));
    if (shw_bloch_cg(&c, &o, cases[i].f, cases[i].par, &K, &cg, &band, err) != SHW_OK || K < 0) { ok = 0; continue; }
    worst = fmax(worst, relerr(cg, want));
    n++;
  }
  /* SH2 (S, cut-off c/(2h) = 624.4 kHz): with N = 0 the folded SH0 branches are absent and SH0 of
  ** order 0 ends at c/(2l) = 156 kHz, so at 630 kHz the lowest S band is SH2 */
  {
    shw_opts o0 = opts(0, 700e3, SHW_METHOD_COUNT);
    double fc = 2 * cs / (4 * c.h), want = cs * sqrt(1 - pow(fc / 630e3, 2));
    if (shw_bloch_cg(&c, &o0, 630e3, 'S', &K, &cg, &band, err) != SHW_OK || K < 0) ok = 0;
    else { worst = fmax(worst, relerr(cg, want)); n++; }
  }
  check(ok && n == 7 && worst < 1e-8, "local Bloch group velocity: flat plate SH0, SH1 and SH2 against c sqrt(1 - (f_c/f)^2)",
        "%d frequencies, max rel. error %.2g", n, worst);
  /* inside a gap: Fig. 2(a) cell at 146 kHz (first gap 132.7-160.5 kHz) */
  c = cell_sym(0.2, 0.2);
  o.fmax = 500e3;
  shw_bloch_cg(&c, &o, 146e3, 0, &K, &cg, &band, err);
  check(K == -1.0 && cg == 0.0 && band == 0, "local Bloch group velocity: none inside a gap (Fig. 2(a), 146 kHz)", "K %g", K);
  /* slower than c below the gap, and consistent with the band's slope */
  shw_bloch_cg(&c, &o, 120e3, 0, &K, &cg, &band, err);
  {
    double f1, f2;
    shw_band_freq(&c, K + 1e-3, &o, 1, &f2, NULL, err);
    shw_band_freq(&c, K - 1e-3, &o, 1, &f1, NULL, err);
    check(band == 1 && cg > 0 && cg < cs && relerr(cg, 2 * c.l * (f2 - f1) / 2e-3) < 1e-5,
          "local Bloch group velocity: Fig. 2(a) at 120 kHz below c and equal to the band slope", "cg = %.6g m/s, K = %.6f", cg, K);
  }
}

#include "test_graded.c"
#include "test_edge_graded.c"
#include "test_pulse.c"
#include "test_hostile.c"
#include "test_edge.c"
#include "test_slit.c"
#include "test_gcell_edge.c"
#include "test_design.c"
#include "test_library.c"
#include "test_book.c"
#include "test_book_rest.c"
#include "test_cbands.c"
#include "test_topo.c"
#include "test_interface.c"
#include "test_rainbow.c"
#include "test_perf.c"
#include "test_bars.c"
#include "test_gcell.c"

/* The graded command line: outputs, columns, errors (issue 4). */
static void test_graded_cli(void)
{
  int rc;
  rc = run("graded --case 2 --fmin 50e3 --fmax 60e3 --df 5e3 --quiet --out test_g.csv", "test_stdout.txt", "test_stderr.txt");
  check(rc == 0 && file_lines("test_g.csv") == 4 && file_contains("test_g.csv", "f_Hz,A,B,C,D,E,R,T\n50000,"),
        "graded --case 2: CSV f_Hz,A,B,C,D,E,R,T, one row per frequency", "exit %d, %d lines", rc, file_lines("test_g.csv"));
  rc = run("graded --case 1 --fmin 80e3 --fmax 80e3 --receivers 0.1,0.45 --quiet --out test_g.csv", "test_stdout.txt",
           "test_stderr.txt");
  check(rc == 0 && file_contains("test_g.csv", "f_Hz,u_at_0.1m,u_at_0.45m,R,T\n80000,"),
        "graded --receivers: columns named u_at_<x>m", "exit %d", rc);
  rc = run("graded --case 1 --fmin 80e3 --fmax 90e3 --df 10e3 --stop test_g.csv --quiet", "test_stdout.txt", "test_stderr.txt");
  check(rc == 0 && file_contains("test_g.csv", "f_Hz,x_stop_m,x_stop_pred_m\n80000,0."), "graded --stop: CSV f_Hz,x_stop_m", "exit %d", rc);
  rc = run("graded --case 1 --field 120e3 --csv test_g.csv --vtk test_g.vtk --svg test_g.svg", "test_stdout.txt", "test_stderr.txt");
  check(rc == 0 && file_contains("test_g.csv", "x_m,abs_u,re_u,im_u\n") && file_contains("test_g.vtk", "UNSTRUCTURED_GRID") &&
            file_contains("test_g.svg", "<svg"),
        "graded --field: mid-plane CSV, VTK and SVG", "exit %d", rc);
  /* a stub file: two stubs, the second overlapping the first */
  write_file("test_stubs.csv", "x_center_m,d_up_m,w_up_m,d_down_m,w_down_m\n0.01,0.002,0.005,0.002,0.005\n0.013,0.002,0.005,0,0\n");
  rc = run("graded --stubs test_stubs.csv --quiet --out test_g2.csv", "test_stdout.txt", "test_stderr.txt");
  check(rc == 2 && file_contains("test_stderr.txt", "--stubs") && file_size("test_g2.csv") < 0,
        "graded --stubs with overlapping stubs: exit 2 naming --stubs, no output", "exit %d", rc);
  write_file("test_stubs.csv", "x_center_m,d_up_m,w_up_m,d_down_m,w_down_m\n0.01,0.002,0.005,0.002,0.005\n0.03,0.002,oops,0,0\n");
  rc = run("graded --stubs test_stubs.csv --quiet --out test_g2.csv", "test_stdout.txt", "test_stderr.txt");
  check(rc == 2 && file_contains("test_stderr.txt", "line 3") && file_size("test_g2.csv") < 0,
        "graded --stubs with a malformed line: exit 2 naming the line", "exit %d", rc);
  write_file("test_stubs.csv", "x_center_m,d_up_m,w_up_m,d_down_m,w_down_m\n0.01,0.002,0.005,0.002,0.005\n0.03,0.001,0.004,0,0\n");
  rc = run("graded --stubs test_stubs.csv --fmin 100e3 --fmax 100e3 --quiet --out test_g2.csv", "test_stdout.txt", "test_stderr.txt");
  check(rc == 0 && file_lines("test_g2.csv") == 2, "graded --stubs: a valid two-stub file", "exit %d", rc);
  remove("test_g.csv"); remove("test_g2.csv"); remove("test_g.vtk"); remove("test_g.svg"); remove("test_stubs.csv");
  remove("test_stdout.txt"); remove("test_stderr.txt");
}


int main(int argc, char **argv)
{
  clock_t t0 = clock();
  if (argc > 1) g_exe = argv[1];
  test_linear_algebra();
  test_overlap();
  run_edge_tests();
  run_slit_tests();
  run_gcell_edge_tests();
  test_flat_plate();
  test_tables_N0();
  test_convergence();
  test_full_width();
  test_poles();
  test_det_real();
  test_count_vs_scan();
  test_swap_and_parity();
  test_k0_and_large_N();
  test_parity();
  test_mode_continuity();
  test_gaps();
  test_close_roots();
  test_bloch_cg();
  test_converged();
  test_cli_bad_input();
  test_sweep_shards();
  test_mode_files();
  run_pulse_tests();
  run_graded_tests();
  test_edge_graded();
  test_graded_cli();
  test_hostile();
  run_design_tests();
  run_book_tests();
  run_book_rest_tests();
  run_cbands_tests();
  run_topo_tests();
  run_interface_tests();
  run_rainbow_tests();
  run_perf_tests();
  run_bars_tests();
  run_gcell_tests();
  test_numerical_faults();
  test_determinism();
  test_golden();
  test_golden_converged();
  test_fem_reference();
  test_library_api();
  test_library_scripts();
  fprintf(stderr, "(test CPU time %.1f s)\n", (double)(clock() - t0) / CLOCKS_PER_SEC);
  printf("%d passed, %d failed\n", n_pass, n_fail);
  return n_fail ? 1 : 0;
}
