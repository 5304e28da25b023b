/* SPDX-License-Identifier: MIT */
/*
** test_gcell_edge.c -- Part 12b (the corner-exact basis of general cells),
** #included by test_shwave.c: the bimaterial corner exponent against a
** bisection of the corner's determinant, the paper's cells against Part 10,
** dimers against the paper's cell of half the period (folded bands), glide
** cells' degenerate pairs at kl = pi, translation invariance, and the
** convergence of soft and hard stubs in nedge.
*/

/* The determinant of the matched angular solutions of the bimaterial corner
** (Part 12b, (G4) times cos(lambda pi) cos(lambda pi / 2)): plate A
** cos(lambda theta) on 0 < theta < pi, stub B cos(lambda (3pi/2 - theta)) on
** pi < theta < 3pi/2; rows: u and mu (1/r) du/dtheta continuous at theta = pi. */
static double gtest_corner_det(double lambda, double mu, double mu_s)
{
  double a11 = cos(lambda * PI), a12 = -cos(0.5 * lambda * PI);                  /* u: A a11 + B a12 = 0 */
  double a21 = -mu * lambda * sin(lambda * PI), a22 = -mu_s * lambda * sin(0.5 * lambda * PI); /* traction */
  return (a11 * a22 - a12 * a21) / -lambda;
}

/* The roots of the corner determinant in (0, 2) by a scan of 4000 steps and
** bisection; returns their number (at most 4 kept in r). */
static int gtest_corner_roots(double mu, double mu_s, double *r)
{
  int i, n = 0;
  double a = 1e-9, fa = gtest_corner_det(a, mu, mu_s);
  for (i = 1; i <= 4000; i++) {
    double b = 2.0 * i / 4000.0 - (i == 4000 ? 1e-9 : 0.0), fb = gtest_corner_det(b, mu, mu_s);
    if ((fa < 0) != (fb < 0)) {
      double lo = a, hi = b, flo = fa;
      int it;
      for (it = 0; it < 200 && hi - lo > 1e-16; it++) {
        double mid = 0.5 * (lo + hi), fm = gtest_corner_det(mid, mu, mu_s);
        if ((fm < 0) == (flo < 0)) lo = mid, flo = fm; else hi = mid;
      }
      if (n < 4) r[n] = 0.5 * (lo + hi);
      n++;
    }
    a = b;
    fa = fb;
  }
  return n;
}

static void test_gcell_corner_exponent(void)
{
  static const double ratio[] = {1.0, 1.5e9 / 26.32e9, 80e9 / 26.32e9, 1e-3, 1e3, 0.3, 7.0};
  double worst = 0.0, r[4];
  int i, nbad = 0;
  for (i = 0; i < (int)(sizeof ratio / sizeof ratio[0]); i++) {
    double lam = gedge_lambda(ratio[i]);
    int n = gtest_corner_roots(26.32e9, ratio[i] * 26.32e9, r);
    if (n != 2) { nbad++; continue; }
    worst = fmax(worst, fmax(fabs(r[0] - lam), fabs(r[1] - (2.0 - lam))));
  }
  check(nbad == 0 && worst < 1e-13, "gcell edge: corner exponents lambda_1, 2 - lambda_1 of (G5) = the two roots of the matched corner's determinant in (0, 2)",
        "max |difference| %.1e, %d ratios without exactly two roots", worst, nbad);
  check(fabs(gedge_lambda(1.0) - 2.0 / 3.0) < 1e-15 && fabs(gedge_lambda(1e12) - 0.5) < 1e-6 && fabs(gedge_lambda(1e-12) - 1.0) < 1e-6,
        "gcell edge: lambda_1 = 2/3 for mu_s = mu, -> 1/2 for a rigid stub, -> 1 for a vanishing one", "%.17g %.9g %.9g",
        gedge_lambda(1.0), gedge_lambda(1e12), gedge_lambda(1e-12));
}

/* Every root of `block` below om_max by bisection on gedge_count alone, to
** a bracket of 4 eps om; returns their number (at most nmax kept). */
static int gtest_roots(gesolver *e, int block, double om_max, double *out, int nmax)
{
  struct { double a, b; int na, nb; } st[256];
  int sp = 0, n = 0, c0, ctop, i;
  gedge_count(e, 0.0, block, &c0, NULL);
  for (i = 0; i < c0 && n < nmax; i++) out[n++] = 0.0;
  gedge_count(e, om_max, block, &ctop, NULL);
  st[sp].a = 0.0; st[sp].b = om_max; st[sp].na = c0; st[sp].nb = ctop; sp++;
  while (sp > 0) {
    double a = st[sp - 1].a, b = st[sp - 1].b, mid;
    int na = st[sp - 1].na, nb = st[sp - 1].nb, nm;
    sp--;
    if (nb <= na) continue;
    if (b - a <= 4.0 * DBL_EPSILON * b) {
      for (i = 0; i < nb - na; i++) if (n < nmax) out[n++] = 0.5 * (a + b);
      continue;
    }
    mid = 0.5 * (a + b);
    gedge_count(e, mid, block, &nm, NULL);
    if (nm < na || nm > nb || sp + 2 > 256) return -1;
    st[sp].a = mid; st[sp].b = b; st[sp].na = nm; st[sp].nb = nb; sp++;
    st[sp].a = a; st[sp].b = mid; st[sp].na = na; st[sp].nb = nm; sp++;
  }
  return n;
}

static int gtest_cmp(const void *a, const void *b)
{
  double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

/* The roots [Hz] of the general cell g at K = k l / pi below fmax, nedge
** functions (nedge/2 of the second family), FULL block; sorted.  -1 on failure. */
static int gtest_groots(const shw_gcell *g, double K, int nedge, double fmax, double *f, int nmax)
{
  gesolver *e = NULL;
  char err[SHW_ERRLEN];
  int n, i;
  if (gesolver_new(g, K * PI / g->l, nedge, nedge / 2, 2.0 * PI * fmax, &e, err) != SHW_OK) {
    printf("  gesolver_new: %s\n", err);
    return -1;
  }
  n = gtest_roots(e, BLOCK_FULL, 2.0 * PI * fmax, f, nmax);
  gesolver_free(e);
  if (n > nmax) n = nmax;
  for (i = 0; i < n; i++) f[i] /= 2.0 * PI;
  qsort(f, n > 0 ? n : 0, sizeof(double), gtest_cmp);
  return n;
}

/* Part 10's roots [Hz] of the paper's cell c (basis edge, nedge). */
static int gtest_proots(const shw_cell *c, double K, int nedge, double fmax, double *f, int nmax)
{
  shw_opts o;
  shw_root *r = NULL;
  char err[SHW_ERRLEN];
  int n, i;
  shw_opts_default(&o);
  o.basis = SHW_BASIS_EDGE;
  o.nedge = nedge;
  o.fmax = fmax;
  if (shw_roots(c, K, &o, &r, &n, NULL, err) != SHW_OK) { printf("  shw_roots: %s\n", err); return -1; }
  for (i = 0; i < n && i < nmax; i++) f[i] = r[i].f;
  free(r);
  return n < nmax ? n : nmax;
}

/* max relative difference of two sorted root lists (1 if their lengths differ) */
static double gtest_maxrel(const double *a, int na, const double *b, int nb)
{
  double m = 0.0;
  int i;
  if (na != nb || na < 0) return 1.0;
  for (i = 0; i < na; i++) m = fmax(m, fabs(a[i] - b[i]) / fmax(fabs(b[i]), 1.0));
  return m;
}

static shw_cstub gtest_stub(int face, double x, double w, double d, double mu, double rho)
{
  shw_cstub s;
  s.face = face; s.x = x; s.w = w; s.d = d; s.mu = mu; s.rho = rho;
  return s;
}

/* The paper's cells (symmetric, unequal, one-sided) as general cells: the
** count at many frequencies and every root equal to Part 10's. */
static void test_gcell_edge_paper(void)
{
  shw_cell cells[3];
  double worst = 0.0, fp[64], fg[64];
  int i, ik, nbad = 0, ntot = 0, cbad = 0, dbad = 0;
  static const double Ks[3] = {0.0, 0.37, 1.0};
  cells[0] = cell_sym(0.2, 0.2);
  cells[1] = cell_unequal();
  cells[2] = cell_sym(0.2, 0.5);
  cells[2].d_down = 0.0;
  for (i = 0; i < 3; i++)
    for (ik = 0; ik < 3; ik++) {
      shw_gcell g;
      int np, ng, j;
      shw_gcell_from_cell(&cells[i], &g);
      np = gtest_proots(&cells[i], Ks[ik], 8, 500e3, fp, 64);
      ng = gtest_groots(&g, Ks[ik], 8, 500e3, fg, 64);
      if (np != ng || np < 3) nbad++;
      else worst = fmax(worst, gtest_maxrel(fg, ng, fp, np));
      ntot += ng;
      {  /* the counts themselves, at 50 frequencies */
        esolver *pe = NULL;
        gesolver *ge = NULL;
        char err[SHW_ERRLEN];
        double kk = Ks[ik] * PI / cells[i].l;
        if (esolver_new(&cells[i], kk, 8, 4, 2.0 * PI * 500e3, NULL, &pe, err) == SHW_OK &&
            gesolver_new(&g, kk, 8, 4, 2.0 * PI * 500e3, &ge, err) == SHW_OK) {
          for (j = 1; j <= 50; j++) {
            int c1, c2;
            double om = 2.0 * PI * 500e3 * j / 50.3;
            int J1 = 0, J2 = 0;
            rsy_det d1, d2;
            edge_count(pe, om, BLOCK_FULL, &c1, NULL);
            gedge_count(ge, om, BLOCK_FULL, &c2, NULL);
            if (c1 != c2) cbad++;
            /* the same compliance matrix on the same mouth space: the same determinant and pole count */
            d1 = edge_det(pe, om, BLOCK_FULL, &J1);
            d2 = gedge_det(ge, om, BLOCK_FULL, &J2);
            if (J1 != J2 || !(fabs(d1.mant * ldexp(1.0, d1.exp2 - d2.exp2) - d2.mant) <= 1e-6 * fabs(d2.mant))) dbad++;
          }
        } else cbad++;
        esolver_free(pe);
        gesolver_free(ge);
      }
    }
  check(nbad == 0 && cbad == 0 && dbad == 0 && worst < 1e-12,
        "gcell edge: the paper's cells (symmetric, unequal, one-sided; kl/pi = 0, 0.37, 1) as general cells: Part 10's count, determinant and roots",
        "%d roots, max rel. difference %.1e, %d lists of another length, %d counts and %d determinants differ", ntot, worst, nbad,
        cbad, dbad);
}

/* A cell of two copies of a paper cell of period l/2 (a dimer of period l)
** has the half cell's roots at K/2 and K/2 - 1 (folded): the coupling of
** mouths half a period apart, on one face and on opposite faces, and the
** Lerch tails with their phases; shifted by x0 as a whole. */
static void test_gcell_edge_folded(void)
{
  shw_cell half = cell_unequal();
  shw_gcell g;
  double fh[128], fg[128], worst = 0.0, pair = 0.0;
  int ik, nbad = 0, ntot = 0, j;
  static const double Ks[3] = {0.0, 0.6, 1.0};
  double l;
  half.l = 0.005; half.h = 0.0025;
  half.d_up = 0.3 * half.l; half.w_up = 0.4 * half.l; half.d_down = 0.1 * half.l; half.w_down = 0.7 * half.l;
  l = 2.0 * half.l;
  memset(&g, 0, sizeof g);
  g.l = l; g.h = half.h; g.mu = half.mu; g.rho = half.rho; g.nstubs = 4;
  g.stubs[0] = gtest_stub(SHW_FACE_UP, 0.05 * l - 0.25 * l, half.w_up, half.d_up, half.mu, half.rho);
  g.stubs[1] = gtest_stub(SHW_FACE_UP, 0.05 * l + 0.25 * l, half.w_up, half.d_up, half.mu, half.rho);
  g.stubs[2] = gtest_stub(SHW_FACE_DOWN, 0.05 * l - 0.25 * l, half.w_down, half.d_down, half.mu, half.rho);
  g.stubs[3] = gtest_stub(SHW_FACE_DOWN, 0.05 * l + 0.25 * l, half.w_down, half.d_down, half.mu, half.rho);
  for (ik = 0; ik < 3; ik++) {
    int n1 = gtest_proots(&half, 0.5 * Ks[ik], 8, 400e3, fh, 64), n2, ng;
    n2 = n1 >= 0 ? gtest_proots(&half, 0.5 * Ks[ik] - 1.0, 8, 400e3, fh + n1, 64) : -1;
    ng = gtest_groots(&g, Ks[ik], 8, 400e3, fg, 128);
    if (n1 < 0 || n2 < 0) { nbad++; continue; }
    qsort(fh, n1 + n2, sizeof(double), gtest_cmp);
    if (ng != n1 + n2 || ng < 4) { nbad++; printf("  K %g: %d roots, folded %d + %d\n", Ks[ik], ng, n1, n2); continue; }
    worst = fmax(worst, gtest_maxrel(fg, ng, fh, n1 + n2));
    ntot += ng;
    if (Ks[ik] == 1.0)  /* K/2 = +-1/2: every root twice */
      for (j = 0; j + 1 < ng; j += 2) pair = fmax(pair, fabs(fg[j + 1] - fg[j]) / fg[j]);
  }
  check(nbad == 0 && worst < 1e-11 && pair < 1e-12,
        "gcell edge: a dimer (4 mouths, shifted by 0.05 l) = the half-period cell folded (K/2, K/2 - 1), pairs at kl = pi",
        "%d roots, max rel. difference %.1e, pairs split by %.1e, %d failures", ntot, worst, pair, nbad);
}

/* Glide cells (the lower stubs shifted by l/2): pairs of equal roots at
** kl = pi, none at kl/pi = 0.5.  An irregular cell has the same roots at k
** and -k (time reversal; the orders and the Lerch sums' offsets G2 + 1 +- a
** trade places). */
static void test_gcell_edge_glide(void)
{
  shw_gcell g;
  double f[128], f2[128], pair = 0.0, gap = 1.0, mirror;
  int n, n2, j, nodeg = 1;
  memset(&g, 0, sizeof g);
  g.l = 0.01; g.h = 0.0025; g.mu = SHW_AL_MU; g.rho = SHW_AL_RHO; g.nstubs = 2;
  g.stubs[0] = gtest_stub(SHW_FACE_UP, -0.25 * g.l, 0.3 * g.l, 0.25 * g.l, g.mu, g.rho);
  g.stubs[1] = gtest_stub(SHW_FACE_DOWN, 0.25 * g.l, 0.3 * g.l, 0.25 * g.l, g.mu, g.rho);
  n = gtest_groots(&g, 1.0, 8, 500e3, f, 128);
  for (j = 0; j + 1 < n; j += 2) {
    pair = fmax(pair, fabs(f[j + 1] - f[j]) / f[j]);
    if (j + 2 < n) gap = fmin(gap, (f[j + 2] - f[j + 1]) / f[j + 1]);
  }
  check(n >= 6 && n % 2 == 0 && pair < 1e-10 && gap > 1e-4, "gcell edge: glide cell at kl = pi: roots in degenerate pairs (to 1e-10 relative)",
        "%d roots, pairs split by %.1e, pairs apart by %.1e", n, pair, gap);
  n = gtest_groots(&g, 0.5, 8, 500e3, f, 128);
  for (j = 0; j + 1 < n; j++)
    if ((f[j + 1] - f[j]) / f[j] < 1e-6) nodeg = 0;
  check(n >= 6 && nodeg, "gcell edge: glide cell at kl/pi = 0.5: no degenerate pair", "%d roots", n);
  g.nstubs = 4;                       /* irregular: three up stubs, one down, two materials */
  g.stubs[0] = gtest_stub(SHW_FACE_UP, -0.3 * g.l, 0.15 * g.l, 0.25 * g.l, g.mu, g.rho);
  g.stubs[1] = gtest_stub(SHW_FACE_UP, -0.02 * g.l, 0.22 * g.l, 0.1 * g.l, 5e9, 1500.0);
  g.stubs[2] = gtest_stub(SHW_FACE_UP, 0.33 * g.l, 0.3 * g.l, 0.3 * g.l, g.mu, g.rho);
  g.stubs[3] = gtest_stub(SHW_FACE_DOWN, 0.12 * g.l, 0.5 * g.l, 0.2 * g.l, 5e9, 1500.0);
  n = gtest_groots(&g, 0.5, 8, 400e3, f, 128);
  n2 = gtest_groots(&g, -0.5, 8, 400e3, f2, 128);
  mirror = gtest_maxrel(f2, n2, f, n);
  check(n >= 6 && mirror < 1e-12, "gcell edge: an irregular cell (3 + 1 stubs, two materials) at kl/pi = 0.5 and -0.5: the same roots",
        "%d roots, max rel. difference %.1e", n, mirror);
}

/* Soft (epoxy) and hard (steel) stubs on aluminium: the roots converge in
** nedge with the bimaterial exponents, faster than with the weights of
** lambda = 2/3 (the wrong corner). */
static void test_gcell_edge_materials(void)
{
  static const double mat[2][2] = {{1.5e9, 1200.0}, {80e9, 7850.0}};
  static const char *name[2] = {"gcell edge: soft (epoxy) stubs converge in nedge, faster with the bimaterial exponents than with 2/3",
                                 "gcell edge: hard (steel) stubs converge in nedge, faster with the bimaterial exponents than with 2/3"};
  int im;
  for (im = 0; im < 2; im++) {
    shw_gcell g;
    gesolver *e = NULL;
    char err[SHW_ERRLEN];
    double ref[64], f[64], e8 = 0.0, e8w = 0.0, e12 = 0.0, fmax = 300e3;
    int nref, n, lev, ok = 1;
    static const int levels[3] = {8, 12, 16};
    memset(&g, 0, sizeof g);
    g.l = 0.01; g.h = 0.0025; g.mu = SHW_AL_MU; g.rho = SHW_AL_RHO; g.nstubs = 3;
    g.stubs[0] = gtest_stub(SHW_FACE_UP, -0.2 * g.l, 0.2 * g.l, 0.3 * g.l, mat[im][0], mat[im][1]);
    g.stubs[1] = gtest_stub(SHW_FACE_UP, 0.25 * g.l, 0.3 * g.l, 0.15 * g.l, mat[im][0], mat[im][1]);
    g.stubs[2] = gtest_stub(SHW_FACE_DOWN, 0.1 * g.l, 0.4 * g.l, 0.2 * g.l, mat[im][0], mat[im][1]);
    nref = gtest_groots(&g, 0.4, 24, fmax, ref, 64);
    for (lev = 0; lev < 3; lev++) {
      n = gtest_groots(&g, 0.4, levels[lev], fmax, f, 64);
      if (n != nref) { ok = 0; continue; }
      if (lev == 0) e8 = gtest_maxrel(f, n, ref, nref);
      if (lev == 1) e12 = gtest_maxrel(f, n, ref, nref);
    }
    if (gesolver_build(&g, 0.4 * PI / g.l, 8, 4, 2.0 * PI * fmax, 1, 2.0 / 3.0, &e, err) == SHW_OK) {
      n = gtest_roots(e, BLOCK_FULL, 2.0 * PI * fmax, f, 64);
      for (lev = 0; lev < n && lev < 64; lev++) f[lev] /= 2.0 * PI;
      if (n == nref) e8w = gtest_maxrel(f, n, ref, nref); else ok = 0;
    } else ok = 0;
    gesolver_free(e);
    check(ok && nref >= 4 && e12 < 1e-9 && e8 < e8w, name[im],
          "%d roots below %g kHz; max rel. change to nedge 24: nedge 8 %.1e, 12 %.1e; nedge 8 with lambda = 2/3: %.1e", nref,
          fmax / 1e3, e8, e12, e8w);
  }
}


/* Integrals over the plate's thickness of Part 2's scaled basis of one
** order (z = k1^2): IC = int C^2, IS = int S^2, IdC = int C'^2, IdS = int S'^2
** over -h <= x1 <= h (the cross terms C S, C' S' are odd and vanish). */
static void gtest_plate_int(double z, double h, double *IC, double *IS, double *IdC, double *IdS)
{
  if (z > 0.0) {
    double k = sqrt(z), s = sin(2.0 * k * h) / (2.0 * k);
    *IC = h + s; *IS = (h - s) / z; *IdC = z * (h - s); *IdS = h + s;
  } else if (z == 0.0) {
    *IC = 2.0 * h; *IS = 2.0 * h * h * h / 3.0; *IdC = 0.0; *IdS = 2.0 * h;
  } else {  /* cosh, sinh / kappa times e^{-kappa h} */
    double k = sqrt(-z), e2 = exp(-2.0 * k * h), q = (1.0 - e2 * e2) / (4.0 * k);
    *IC = h * e2 + q; *IS = (q - h * e2) / (k * k); *IdC = k * k * (q - h * e2); *IdS = h * e2 + q;
  }
}

/* int_0^d v^2 ds and int_0^d v'^2 ds of Part 2's scaled stub profile (q2 = q^2). */
static void gtest_stub_int(double q2, double d, double *Iv, double *Idv)
{
  if (q2 > 0.0) {
    double q = sqrt(q2), s = sin(2.0 * q * d) / (4.0 * q);
    *Iv = 0.5 * d + s; *Idv = q2 * (0.5 * d - s);
  } else if (q2 == 0.0) {
    *Iv = d; *Idv = 0.0;
  } else {  /* cosh(kappa s) / cosh(kappa d) */
    double k = sqrt(-q2), e2 = exp(-2.0 * k * d), sech2 = 4.0 * e2 / ((1.0 + e2) * (1.0 + e2)), t = tanh(k * d);
    *Iv = 0.5 * d * sech2 + t / (2.0 * k); *Idv = k * k * (t / (2.0 * k) - 0.5 * d * sech2);
  }
}

/* The Rayleigh quotient int mu |grad u|^2 / int rho |u|^2 of gedge_mode's
** field at om over one cell (the plate and every stub, each of its own mu,
** rho), from the orthogonality of e^{i k_g x2} over the period and of the
** stub modes over their widths. */
static double gtest_rayleigh(const gesolver *e, double om, int N, int ns, const cx *a, const cx *b, const cx *amp)
{
  const shw_gcell *c = &e->c;
  double W2 = om * om * c->rho / c->mu, num = 0.0, den = 0.0;
  int g, i, j;
  for (g = 0; g < 2 * N + 1; g++) {
    double kg = e->k + 2.0 * PI * (g - N) / c->l, IC, IS, IdC, IdS;
    double A2 = a[g].re * a[g].re + a[g].im * a[g].im, B2 = b[g].re * b[g].re + b[g].im * b[g].im;
    gtest_plate_int(W2 - kg * kg, c->h, &IC, &IS, &IdC, &IdS);
    num += c->mu * c->l * (A2 * (IdC + kg * kg * IC) + B2 * (IdS + kg * kg * IS));
    den += c->rho * c->l * (A2 * IC + B2 * IS);
  }
  for (i = 0; i < c->nstubs; i++) {
    const shw_cstub *s = &c->stubs[i];
    for (j = 0; j < ns; j++) {
      double al = j * PI / s->w, Iv, Idv, A2 = amp[i * ns + j].re * amp[i * ns + j].re + amp[i * ns + j].im * amp[i * ns + j].im;
      gtest_stub_int(om * om * s->rho / s->mu - al * al, s->d, &Iv, &Idv);
      num += s->mu * A2 * (stub_norm(j, s->w) * Idv + (j ? 0.5 * s->w : 0.0) * al * al * Iv);
      den += s->rho * A2 * stub_norm(j, s->w) * Iv;
    }
  }
  return num / den;
}

/* u at (x1, x2) from gedge_mode's coefficients: the plate's series for
** |x1| <= h, stub i's otherwise. */
static cx gtest_u(const gesolver *e, double om, int N, int ns, const cx *a, const cx *b, const cx *amp, int stub, double x1, double x2)
{
  const shw_gcell *c = &e->c;
  cx u = cx_make(0.0, 0.0);
  int g, j;
  if (stub < 0) {
    double W2 = om * om * c->rho / c->mu;
    for (g = 0; g < 2 * N + 1; g++) {
      double kg = e->k + 2.0 * PI * (g - N) / c->l, C, S, dC, dS;
      plate_basis(W2 - kg * kg, c->h, x1, &C, &S, &dC, &dS);
      u = cx_add(u, cx_mul(cx_add(cx_scale(a[g], C), cx_scale(b[g], S)), cx_make(cos(kg * x2), sin(kg * x2))));
    }
  } else {
    const shw_cstub *s = &c->stubs[stub];
    double sd = s->face == SHW_FACE_UP ? c->h + s->d - x1 : c->h + s->d + x1;
    for (j = 0; j < ns; j++) {
      double al = j * PI / s->w, v, dv;
      stub_profile(om * om * s->rho / s->mu - al * al, s->d, sd, &v, &dv);
      u = cx_add(u, cx_scale(amp[stub * ns + j], v * cos(al * (x2 - s->x + 0.5 * s->w))));
    }
  }
  return u;
}

/* gedge_mode: on the paper's cell the same field as Part 10's edge_mode; on
** an irregular cell of soft and hard stubs (complex D) a field continuous
** across every mouth whose Rayleigh quotient, with each region's own mu and
** rho, is the root it was computed at. */
static void test_gcell_edge_mode(void)
{
  enum { NM = 2000, NS = 1000 };
  static cx a[2 * NM + 1], b[2 * NM + 1], amp[4 * NS];
  char err[SHW_ERRLEN];
  double f[16], worst = 0.0, jump = 0.0;
  int n, r, i, g, ok = 1;
  {  /* the paper's cell: Part 10's coefficients */
    shw_cell cc = cell_unequal();
    shw_gcell gc;
    esolver *pe = NULL;
    gesolver *ge = NULL;
    shw_mode m;
    double k = 0.5 * PI / cc.l, dev = 0.0, scale = 0.0;
    shw_gcell_from_cell(&cc, &gc);
    memset(&m, 0, sizeof m);
    n = gtest_groots(&gc, 0.5, 8, 300e3, f, 16);
    if (n >= 2 && esolver_new(&cc, k, 8, 4, 2.0 * PI * 300e3, NULL, &pe, err) == SHW_OK &&
        gesolver_new(&gc, k, 8, 4, 2.0 * PI * 300e3, &ge, err) == SHW_OK) {
      m.block = BLOCK_FULL;
      if (edge_mode(pe, &m, 2.0 * PI * f[1], err) == SHW_OK &&
          gedge_mode(ge, 2.0 * PI * f[1], BLOCK_FULL, m.N, m.ns, a, b, amp, err) == SHW_OK) {
        for (g = 0; g < m.ng; g++) {
          dev = fmax(dev, fmax(cx_abs1(cx_sub(a[g], m.a[g])), cx_abs1(cx_sub(b[g], m.b[g]))));
          scale = fmax(scale, fmax(cx_abs1(m.a[g]), cx_abs1(m.b[g])));
        }
        for (i = 0; i < m.ns; i++) {
          dev = fmax(dev, fmax(cx_abs1(cx_sub(amp[i], m.C[i])), cx_abs1(cx_sub(amp[m.ns + i], m.D[i]))));
          scale = fmax(scale, fmax(cx_abs1(m.C[i]), cx_abs1(m.D[i])));
        }
      } else ok = 0;
    } else ok = 0;
    free(m.k2); free(m.a); free(m.b); free(m.C); free(m.D);
    esolver_free(pe);
    gesolver_free(ge);
    check(ok && scale > 0 && dev < 1e-9 * scale, "gcell edge: gedge_mode on the paper's unequal cell = Part 10's edge_mode (root 2, kl/pi = 0.5)",
          "max |difference| %.1e of max |coefficient| %.1e", dev, scale);
  }
  {  /* an irregular cell: soft and hard stubs, off centre */
    shw_gcell gc;
    gesolver *ge = NULL;
    memset(&gc, 0, sizeof gc);
    gc.l = 0.01; gc.h = 0.0025; gc.mu = SHW_AL_MU; gc.rho = SHW_AL_RHO; gc.nstubs = 3;
    gc.stubs[0] = gtest_stub(SHW_FACE_UP, 0.1 * gc.l, 0.4 * gc.l, 0.4 * gc.l, 1.5e9, 1200.0);
    gc.stubs[1] = gtest_stub(SHW_FACE_DOWN, -0.2 * gc.l, 0.3 * gc.l, 0.2 * gc.l, 80e9, 7850.0);
    gc.stubs[2] = gtest_stub(SHW_FACE_DOWN, 0.25 * gc.l, 0.2 * gc.l, 0.1 * gc.l, gc.mu, gc.rho);
    n = gtest_groots(&gc, 0.3, 12, 200e3, f, 16);
    ok = n >= 3 && gesolver_new(&gc, 0.3 * PI / gc.l, 12, 6, 2.0 * PI * 200e3, &ge, err) == SHW_OK;
    for (r = 0; ok && r < 3; r++) {
      double om = 2.0 * PI * f[r], umax = 0.0;
      if (gedge_mode(ge, om, BLOCK_FULL, NM, NS, a, b, amp, err) != SHW_OK) { ok = 0; break; }
      worst = fmax(worst, fabs(sqrt(gtest_rayleigh(ge, om, NM, NS, a, b, amp)) / om - 1.0));
      for (i = 0; i < 3; i++) {  /* u on the mouths: plate side against stub side, |t| <= 0.6 */
        const shw_cstub *s = &gc.stubs[i];
        double x1 = s->face * gc.h, t;
        for (t = -0.6; t < 0.61; t += 0.3) {
          cx up = gtest_u(ge, om, NM, NS, a, b, amp, -1, x1, s->x + 0.5 * t * s->w);
          cx us = gtest_u(ge, om, NM, NS, a, b, amp, i, x1, s->x + 0.5 * t * s->w);
          umax = fmax(umax, cx_abs1(up));
          jump = fmax(jump, cx_abs1(cx_sub(up, us)) / umax);
        }
      }
    }
    gesolver_free(ge);
    check(ok && worst < 1e-4 && jump < 1e-3,
          "gcell edge: gedge_mode of an irregular cell (epoxy, steel, aluminium stubs): Rayleigh quotient = root, u continuous on the mouths",
          "roots 1-3 at kl/pi = 0.3: max |omega_R / omega - 1| %.1e, max jump of u on a mouth %.1e of |u|", worst, jump);
  }
}

/* A mirror-symmetric general cell (mirror pairs of soft and of hard stubs,
** two per face): the roots of BLOCK_FULL = those of BLOCK_S and BLOCK_A
** together, the rigid translation at k = 0 in S only. */
static void test_gcell_edge_blocks(void)
{
  shw_gcell g;
  gesolver *e = NULL;
  char err[SHW_ERRLEN];
  double fs[128], fa[128], ff[128], worst = 0.0;
  int ik, nbad = 0, ntot = 0, zs = 0, za = 0;
  static const double Ks[2] = {0.0, 0.7};
  memset(&g, 0, sizeof g);
  g.l = 0.01; g.h = 0.0025; g.mu = SHW_AL_MU; g.rho = SHW_AL_RHO; g.nstubs = 4;
  g.stubs[0] = gtest_stub(SHW_FACE_UP, -0.2 * g.l, 0.3 * g.l, 0.3 * g.l, 1.5e9, 1200.0);
  g.stubs[1] = gtest_stub(SHW_FACE_DOWN, -0.2 * g.l, 0.3 * g.l, 0.3 * g.l, 1.5e9, 1200.0);
  g.stubs[2] = gtest_stub(SHW_FACE_UP, 0.25 * g.l, 0.2 * g.l, 0.1 * g.l, 80e9, 7850.0);
  g.stubs[3] = gtest_stub(SHW_FACE_DOWN, 0.25 * g.l, 0.2 * g.l, 0.1 * g.l, 80e9, 7850.0);
  for (ik = 0; ik < 2; ik++) {
    int ns, na, nf, i;
    if (gesolver_new(&g, Ks[ik] * PI / g.l, 8, 4, 2.0 * PI * 400e3, &e, err) != SHW_OK || !e->sym) { nbad++; gesolver_free(e); continue; }
    ns = gtest_roots(e, BLOCK_S, 2.0 * PI * 400e3, fs, 64);
    na = gtest_roots(e, BLOCK_A, 2.0 * PI * 400e3, fa, 64);
    nf = gtest_roots(e, BLOCK_FULL, 2.0 * PI * 400e3, ff, 128);
    gesolver_free(e);
    e = NULL;
    if (ns < 1 || na < 1 || nf != ns + na || nf > 128) { nbad++; continue; }
    for (i = 0; i < ns; i++) zs += fs[i] == 0.0;
    for (i = 0; i < na; i++) za += fa[i] == 0.0;
    memcpy(fs + ns, fa, sizeof(double) * na);
    qsort(fs, nf, sizeof(double), gtest_cmp);
    qsort(ff, nf, sizeof(double), gtest_cmp);
    worst = fmax(worst, gtest_maxrel(ff, nf, fs, nf));
    ntot += nf;
  }
  check(nbad == 0 && worst < 1e-12 && zs == 1 && za == 0,
        "gcell edge: a mirror-symmetric cell (soft and hard mirror pairs): BLOCK_FULL = BLOCK_S + BLOCK_A, the rigid translation in S",
        "%d roots at kl/pi = 0, 0.7, max rel. difference %.1e, zero roots S %d A %d, %d failures", ntot, worst, zs, za, nbad);
}

/* Soft stubs (epoxy, d = w = 0.4 l, on aluminium): a flat band of the
** stubs' quarter-wave resonance c_s / (4 d), with gaps below and above it
** below the plate's Bragg frequency c / (2 l) (local-resonance gaps); every
** edge (at kl = 0 or pi) converged in nedge. */
static void test_gcell_edge_local_resonance(void)
{
  shw_gcell g;
  double f[3][2][8], cs = sqrt(1.59e9 / 1180.0), fq, chg = 0.0, width, lo1, hi1, lo2, hi2;
  int ik, lev, ok = 1, j;
  static const double Ks[3] = {0.0, 0.5, 1.0};
  memset(&g, 0, sizeof g);
  g.l = 0.01; g.h = 0.0025; g.mu = SHW_AL_MU; g.rho = SHW_AL_RHO; g.nstubs = 2;
  g.stubs[0] = gtest_stub(SHW_FACE_UP, 0.0, 0.4 * g.l, 0.4 * g.l, 1.59e9, 1180.0);
  g.stubs[1] = gtest_stub(SHW_FACE_DOWN, 0.0, 0.4 * g.l, 0.4 * g.l, 1.59e9, 1180.0);
  fq = cs / (4.0 * g.stubs[0].d);
  for (ik = 0; ik < 3; ik++)
    for (lev = 0; lev < 2; lev++)
      if (gtest_groots(&g, Ks[ik], lev ? 12 : 8, 200e3, f[ik][lev], 8) < 3) ok = 0;
  for (ik = 0; ok && ik < 3; ik++)
    for (j = 0; j < 3; j++) chg = fmax(chg, fabs(f[ik][1][j] - f[ik][0][j]) / fmax(f[ik][1][j], 1.0));
  width = fabs(f[2][1][1] - f[0][1][1]) / f[0][1][1];               /* band 2 from kl = 0 to pi */
  lo1 = f[2][1][0]; hi1 = fmin(f[0][1][1], f[2][1][1]);             /* band 1's top, band 2's bottom */
  lo2 = fmax(f[0][1][1], f[2][1][1]); hi2 = fmin(f[0][1][2], f[2][1][2]);
  ok = ok && f[1][1][0] < lo1 && f[1][1][1] > hi1 && f[1][1][1] < lo2 && f[1][1][2] > hi2;  /* extremes at the ends */
  check(ok && width < 1e-3 && fabs(f[0][1][1] / fq - 1.0) < 0.05 && hi1 - lo1 > 1e3 && hi2 - lo2 > 1e3 && chg < 1e-10 &&
            hi2 < 0.5 * sqrt(g.mu / g.rho) / g.l,
        "gcell edge: epoxy stubs on aluminium: a flat band near the stubs' quarter-wave c_s / (4 d), gaps below and above it below c / (2 l), converged",
        "flat band %.2f-%.2f kHz (width %.1e, c_s/(4d) = %.2f kHz), gaps %.2f-%.2f and %.2f-%.2f kHz, nedge 8 -> 12 moves them by %.1e",
        fmin(f[0][1][1], f[2][1][1]) / 1e3, lo2 / 1e3, width, fq / 1e3, lo1 / 1e3, hi1 / 1e3, lo2 / 1e3, hi2 / 1e3, chg);
}

/* Against FreeFEM (test/fem/gcell.edp, P2 on four graded meshes,
** extrapolated; results/gcell_centred_*_K0.4.csv): centred epoxy and steel
** stubs d = w = 0.2 l on aluminium at kl/pi = 0.4, every root below 400 kHz
** within the FEM's error bar (nedge 16). */
static void test_gcell_edge_fem(void)
{
  static const char *file[2] = {"test/fem/results/gcell_centred_epoxy_K0.4.csv", "test/fem/results/gcell_centred_steel_K0.4.csv"};
  static const double mat[2][2] = {{1.5e9, 1200.0}, {80e9, 7850.0}};
  double worst = 0.0, worst_rel = 0.0;
  int im, j, modes = 0, ok = 1;
  for (im = 0; im < 2; im++) {
    shw_gcell g;
    double f[16], e[16], r[32];
    int nf = read_fem(file[im], f, e, 16), n;
    memset(&g, 0, sizeof g);
    g.l = 0.01; g.h = 0.0025; g.mu = SHW_AL_MU; g.rho = SHW_AL_RHO; g.nstubs = 2;
    g.stubs[0] = gtest_stub(SHW_FACE_UP, 0.0, 0.2 * g.l, 0.2 * g.l, mat[im][0], mat[im][1]);
    g.stubs[1] = gtest_stub(SHW_FACE_DOWN, 0.0, 0.2 * g.l, 0.2 * g.l, mat[im][0], mat[im][1]);
    n = gtest_groots(&g, 0.4, 16, 400e3, r, 32);
    if (nf < 5 || n != nf) { ok = 0; printf("  %s: %d FEM rows, %d roots\n", file[im], nf, n); continue; }
    for (j = 0; j < nf; j++) {
      double d = fabs(r[j] - f[j]);
      modes++;
      if (d > e[j]) ok = 0;
      worst = fmax(worst, d / e[j]);
      worst_rel = fmax(worst_rel, d / f[j]);
    }
  }
  check(ok && modes >= 12, "gcell edge: centred epoxy and steel stubs against FreeFEM (mesh-extrapolated P2): every root within the FEM's error bar",
        "%d modes, at most %.2f error bars, %.1e relative", modes, worst, worst_rel);
}

/* Corners the far series cannot separate: two stubs of one face almost
** touching across the cell boundary (valid cells: shw_gcell_check does not
** look across it), or a stub too narrow for Hankel's expansion, are
** refused with SHW_ENUMERIC and a message naming them; a gap of 1e-3 l works. */
static void test_gcell_edge_refused(void)
{
  shw_gcell g;
  gesolver *e = NULL;
  char err[SHW_ERRLEN] = "", err2[SHW_ERRLEN] = "";
  double f[64];
  int rc1, rc2, n;
  memset(&g, 0, sizeof g);
  g.l = 0.01; g.h = 0.0025; g.mu = SHW_AL_MU; g.rho = SHW_AL_RHO; g.nstubs = 2;
  g.stubs[0] = gtest_stub(SHW_FACE_UP, -0.5 * g.l + 0.1 * g.l + 1e-8 * g.l, 0.2 * g.l, 0.2 * g.l, g.mu, g.rho);
  g.stubs[1] = gtest_stub(SHW_FACE_UP, 0.5 * g.l - 0.15 * g.l - 1e-8 * g.l, 0.3 * g.l, 0.1 * g.l, g.mu, g.rho);
  rc1 = shw_gcell_check(&g, NULL) == SHW_OK ? gesolver_new(&g, 0.3 * PI / g.l, 8, 4, 2.0 * PI * 300e3, &e, err) : -1;
  gesolver_free(e);
  e = NULL;
  g.stubs[0].x += 5e-4 * g.l;
  g.stubs[1].x -= 5e-4 * g.l;
  n = gtest_groots(&g, 0.3, 8, 300e3, f, 64);
  g.nstubs = 1;
  g.stubs[0].w = 1e-7 * g.l;
  rc2 = gesolver_new(&g, 0.3 * PI / g.l, 8, 4, 2.0 * PI * 300e3, &e, err2);
  gesolver_free(e);
  check(rc1 == SHW_ENUMERIC && strstr(err, "stubs[0] and stubs[1]") && rc2 == SHW_ENUMERIC && strstr(err2, "stubs[0].w") && n >= 3,
        "gcell edge: corners 2e-10 m apart across the cell boundary, or a stub 1e-9 m wide: refused (SHW_ENUMERIC, named); a gap of 1e-5 m works",
        "rc %d \"%s\"; rc %d \"%s\"; %d roots with the gap", rc1, err, rc2, err2, n);
}

/* Part 12b's count at a root on its poles (Part 10's test_edge_cutoff_pole
** for general cells): centred w = l/2 stubs at k = 0 have the exact mode
** sin(2 pi x2 / l) at c/l and cos(4 pi x2 / l) at 2c/l whatever the
** heights: both faces equal (S, A and FULL blocks), one face alone (FULL,
** (P+Q)/2 on one vector) and unequal faces (FULL, P and Q on U +- V).  On
** ulps and decades around both cut-offs the count of every block rises
** monotonically, FULL = S + A for the symmetric cell, and bisection on
** the count finds c/l and 2c/l to 1e-13. */
static void test_gcell_edge_cutoff_pole(void)
{
  static const double dup[3] = {0.001, 0.002, 0.001}, ddn[3] = {0.001, 0.0, 0.003};
  const double cs = sqrt(SHW_AL_MU / SHW_AL_RHO);
  int ci, m, b, i, nbad = 0, nsum = 0, npts = 0, ok = 1;
  double worst = 1.0;
  char err[SHW_ERRLEN];
  for (ci = 0; ci < 3; ci++) {
    shw_gcell g;
    gesolver *e = NULL;
    double f[64];
    int n, j;
    memset(&g, 0, sizeof g);
    g.l = 0.01; g.h = 0.0025; g.mu = SHW_AL_MU; g.rho = SHW_AL_RHO;
    g.stubs[g.nstubs++] = gtest_stub(SHW_FACE_UP, 0.0, 0.5 * g.l, dup[ci] * g.l, SHW_AL_MU, SHW_AL_RHO);
    if (ddn[ci] > 0) g.stubs[g.nstubs++] = gtest_stub(SHW_FACE_DOWN, 0.0, 0.5 * g.l, ddn[ci] * g.l, SHW_AL_MU, SHW_AL_RHO);
    if (gesolver_new(&g, 0.0, 16, 8, 2.0 * PI * 700e3, &e, err) != SHW_OK) { ok = 0; continue; }
    for (m = 1; m <= 2; m++)
      for (b = BLOCK_FULL; b <= (e->sym ? BLOCK_A : BLOCK_FULL); b++) {
        double om0 = 2 * PI * m * cs / g.l, x[2 * 37 + 17];
        int prev = -1, cnt, nx = 0, cs_, ca;
        for (i = 0; i < 37; i++) x[nx++] = om0 * (1.0 - pow(10.0, -6.0 - 0.25 * i));
        x[nx] = om0;
        for (i = 0; i < 8; i++) x[nx] = nextafter(x[nx], 0.0);
        for (nx++; nx < 37 + 17; nx++) x[nx] = nextafter(x[nx - 1], 2.0 * om0);
        for (i = 36; i >= 0; i--) x[nx++] = om0 * (1.0 + pow(10.0, -6.0 - 0.25 * i));
        for (i = 0; i < nx; i++, npts++) {
          gedge_count(e, x[i], b, &cnt, NULL);
          if (prev >= 0 && cnt < prev) nbad++;
          prev = cnt;
          if (b == BLOCK_FULL && e->sym && fabs(x[i] / om0 - 1.0) >= 1e-13) {
            gedge_count(e, x[i], BLOCK_S, &cs_, NULL);
            gedge_count(e, x[i], BLOCK_A, &ca, NULL);
            if (cs_ + ca != cnt) nsum++;
          }
        }
      }
    n = gtest_roots(e, BLOCK_FULL, 2.0 * PI * 700e3, f, 64);
    gesolver_free(e);
    if (n < 0) { ok = 0; continue; }
    for (m = 1; m <= 2; m++) {
      double best = 1.0;
      for (j = 0; j < n; j++) best = fmin(best, fabs(f[j] / (2 * PI * m * cs / g.l) - 1.0));
      worst = ci == 0 && m == 1 ? best : fmax(worst, best);
    }
  }
  check(ok && nbad == 0 && nsum == 0 && worst < 1e-13,
        "gcell edge: a root at the poles (centred w = l/2 stubs, k = 0; equal, one-sided, unequal): count monotone, roots c/l, 2c/l",
        "%d points, %d not monotone, %d FULL != S + A; roots within %.1e %s", npts, nbad, nsum, worst, ok ? "" : err);
}

static void run_gcell_edge_tests(void)
{
  test_gcell_edge_cutoff_pole();
  test_gcell_corner_exponent();
  test_gcell_edge_paper();
  test_gcell_edge_folded();
  test_gcell_edge_glide();
  test_gcell_edge_blocks();
  test_gcell_edge_materials();
  test_gcell_edge_local_resonance();
  test_gcell_edge_fem();
  test_gcell_edge_refused();
  test_gcell_edge_mode();
}
