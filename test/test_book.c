/* SPDX-License-Identifier: MIT */
/*
** test_book.c -- issue 13: shwave.c read beside the paper.
**
** #included from test_shwave.c (after shwave.c, so the static solver is
** visible); run_book_tests() is called from its main().
**
**   test_book_eq16     Eq. (16a, b) assembled literally in the paper's
**                      unknowns A_g, B_g (cos / sin basis, complex k1 for
**                      evanescent orders, X_down corrected: erratum 1) has
**                      a vanishing determinant at the count method's roots,
**                      and a bisection of it gives those roots back;
**   test_book_worked   Table 1, N = 0, mode 1 followed by hand through
**                      the functions of Parts 2-5 (the README's worked
**                      number prints these lines);
**   test_book_map      the README's paper-to-code map and the equation
**                      tags of shwave.c name the same equations.
*/

/* ---- Eq. (16) in the paper's own terms ------------------------------- */

/* k1 = sqrt(z) as the paper writes it: real for z >= 0, i sqrt(-z) else. */
static cx tb_sqrt(double z) { return z >= 0.0 ? cx_make(sqrt(z), 0.0) : cx_make(0.0, sqrt(-z)); }
/* cos(k x), sin(k x) for k real or purely imaginary (k = i kappa:
** cos = cosh(kappa x), sin = i sinh(kappa x)). */
static cx tb_cos(cx k, double x) { return k.im == 0.0 ? cx_make(cos(k.re * x), 0.0) : cx_make(cosh(k.im * x), 0.0); }
static cx tb_sin(cx k, double x) { return k.im == 0.0 ? cx_make(sin(k.re * x), 0.0) : cx_make(0.0, sinh(k.im * x)); }

/* M_ng of Eq. (13) from its definition, by composite Simpson's rule
** (independent of overlap_M and of the closed form, which is 0/0 where
** k2 = alpha_n: erratum 7).  The integrand is entire and the rule's error
** falls as TB_SIMPSON^-4: ~1e-13 relative for the cells below. */
#define TB_SIMPSON 4000
static cx tb_overlap(double k2, double w, int n)
{
  double hh = w / TB_SIMPSON, al = n * PI / w, re = 0.0, im = 0.0;
  int i;
  for (i = 0; i <= TB_SIMPSON; i++) {
    double x = -0.5 * w + i * hh, c = cos(al * (x + 0.5 * w)), wt = (i == 0 || i == TB_SIMPSON) ? 1.0 : (i & 1) ? 4.0 : 2.0;
    re += wt * cos(k2 * x) * c;
    im += wt * sin(k2 * x) * c;
  }
  return cx_make(re * hh / 3.0, im * hh / 3.0);
}

typedef struct {
  shw_cell c;
  int N, ng, ns;
  double k;
  cx *Mu, *Md;       /* [ns][ng] */
  cx *A;             /* [2ng]^2 */
  int *piv;
} tb_eq16;

static int tb_init(tb_eq16 *t, const shw_cell *c, double K, int N)
{
  int g, n;
  t->c = *c;
  t->N = N;
  t->ng = 2 * N + 1;
  t->ns = N + 1;       /* "the same truncation order N is used in Eqs. (2), (4) and (5)" */
  t->k = K * PI / c->l;
  t->Mu = malloc(sizeof(cx) * t->ns * t->ng);
  t->Md = malloc(sizeof(cx) * t->ns * t->ng);
  t->A = malloc(sizeof(cx) * 4 * t->ng * t->ng);
  t->piv = malloc(sizeof(int) * 2 * t->ng);
  if (!t->Mu || !t->Md || !t->A || !t->piv) return 0;
  for (n = 0; n < t->ns; n++)
    for (g = 0; g < t->ng; g++) {
      double k2 = t->k + 2.0 * PI * (g - N) / c->l;
      t->Mu[n * t->ng + g] = tb_overlap(k2, c->w_up, n);
      t->Md[n * t->ng + g] = tb_overlap(k2, c->w_down, n);
    }
  return 1;
}

static void tb_free(tb_eq16 *t) { free(t->Mu); free(t->Md); free(t->A); free(t->piv); }

/* X of Eq. (17) for one stub at (omega/c)^2 = k0sq into X[ng][ng]:
** sum_n q_n tan(q_n d) 2 conj(M_ng) M_ng' / ((delta_0n + 1) w), or, when
** printed, the paper's printed X_down with conj(M_ng') conj(M_ng). */
static void tb_X(const tb_eq16 *t, const cx *M, double w, double d, double k0sq, int printed, cx *X)
{
  int n, g, gp, ng = t->ng;
  for (g = 0; g < ng * ng; g++) X[g] = cx_make(0.0, 0.0);
  for (n = 0; n < t->ns; n++) {
    double al = n * PI / w;
    cx q = tb_sqrt(k0sq - al * al), qt = cx_mul(q, cx_div(tb_sin(q, d), tb_cos(q, d)));
    qt = cx_scale(qt, 2.0 / ((n == 0 ? 2.0 : 1.0) * w));
    for (g = 0; g < ng; g++)
      for (gp = 0; gp < ng; gp++) {
        cx mm = printed ? cx_mul(cx_conj(M[n * ng + gp]), cx_conj(M[n * ng + g])) : cx_mul(cx_conj(M[n * ng + g]), M[n * ng + gp]);
        X[g * ng + gp] = cx_add(X[g * ng + gp], cx_mul(qt, mm));
      }
  }
}

/* det of Eq. (16a, b) at frequency f [Hz]: rows (16a) gamma, then (16b)
** gamma; columns A_gamma', then B_gamma'.  A stub that is absent has
** X = 0. */
static clu_det tb_det16(tb_eq16 *t, double f, int printed_Xdown)
{
  const shw_cell *c = &t->c;
  int ng = t->ng, n2 = 2 * ng, g, gp;
  double om = 2.0 * PI * f, cs = sqrt(c->mu / c->rho), k0sq = (om / cs) * (om / cs);
  cx *Xu = malloc(sizeof(cx) * ng * ng), *Xd = malloc(sizeof(cx) * ng * ng), k1[64], co[64], si[64];
  clu_det d;
  for (g = 0; g < ng; g++) {
    double k2 = t->k + 2.0 * PI * (g - t->N) / c->l;
    k1[g] = tb_sqrt(k0sq - k2 * k2);  /* below Eq. (2) */
    co[g] = tb_cos(k1[g], c->h);
    si[g] = tb_sin(k1[g], c->h);
  }
  tb_X(t, t->Mu, c->w_up, c->d_up, k0sq, 0, Xu);
  tb_X(t, t->Md, c->w_down, c->d_down, k0sq, printed_Xdown, Xd);
  if (!stub_present(c->d_up, c->w_up)) for (g = 0; g < ng * ng; g++) Xu[g] = cx_make(0, 0);
  if (!stub_present(c->d_down, c->w_down)) for (g = 0; g < ng * ng; g++) Xd[g] = cx_make(0, 0);
  for (g = 0; g < ng; g++)
    for (gp = 0; gp < ng; gp++) {
      cx a16a = cx_mul(Xu[g * ng + gp], co[gp]), b16a = cx_mul(Xu[g * ng + gp], si[gp]);
      cx a16b = cx_scale(cx_mul(Xd[g * ng + gp], co[gp]), -1.0), b16b = cx_mul(Xd[g * ng + gp], si[gp]);
      if (g == gp) {
        cx kl = cx_scale(k1[g], c->l);
        a16a = cx_add(a16a, cx_mul(kl, si[g]));               /* + k1 l sin(k1 h) */
        b16a = cx_sub(b16a, cx_mul(kl, co[g]));               /* - k1 l cos(k1 h) */
        a16b = cx_sub(a16b, cx_mul(kl, si[g]));               /* - k1 l sin(k1 h) */
        b16b = cx_sub(b16b, cx_mul(kl, co[g]));               /* - k1 l cos(k1 h) */
      }
      t->A[g * n2 + gp] = a16a;
      t->A[g * n2 + ng + gp] = b16a;
      t->A[(ng + g) * n2 + gp] = a16b;
      t->A[(ng + g) * n2 + ng + gp] = b16b;
    }
  free(Xu); free(Xd);
  (void)clu_factor(n2, t->A, t->piv, &d);
  return d;
}

/* log2 |det| (-inf for an exactly zero determinant). */
static double tb_log2abs(clu_det d) { double a = cx_abs(d.mant); return a > 0 ? log2(a) + d.exp2 : -HUGE_VAL; }

/* Re(det(f) conj(ph)) scaled by 2^-e0: the determinant turned by a fixed
** phase ph, real across a bracket free of cut-offs (det is then a fixed
** phase times a real function); *imrel (may be NULL) gets |Im| / |det|. */
static double tb_turned(tb_eq16 *t, double f, cx ph, int e0, double *imrel)
{
  clu_det d = tb_det16(t, f, 0);
  cx z = cx_mul(d.mant, cx_conj(ph));
  if (imrel) *imrel = cx_abs(z) > 0 ? fabs(z.im) / cx_abs(z) : 0.0;
  return ldexp(z.re, d.exp2 - e0);
}

/* One cell: every simple root of the count method (N = 3) below fmax.
** Reports the worst |det(root)| / min |det(root (1 +- TB_REL))|, the worst
** relative distance of the bisected root of det(16) from the count's, the
** worst |Im| / |det| of the turned determinant, and how many roots the
** printed X_down leaves with a ratio above 1e-3. */
#define TB_REL 1e-4
static void tb_cell(const char *name, const shw_cell *c, double K, int *ok, double *ratio, double *dist, double *imw,
                    int *nroots, int *nprinted_off)
{
  shw_opts o;
  shw_root *r = NULL;
  int nr = 0, i, it;
  tb_eq16 t;
  char err[SHW_ERRLEN];
  shw_opts_default(&o);
  o.N = 3;
  *ok = 0; *ratio = 0; *dist = 0; *imw = 0; *nroots = 0; *nprinted_off = 0;
  if (!tb_init(&t, c, K, o.N) || shw_roots(c, K, &o, &r, &nr, NULL, err) != SHW_OK) { tb_free(&t); free(r); return; }
  *ok = 1;
  for (i = 0; i < nr; i++) {
    double f = r[i].f, a = f * (1 - TB_REL), b = f * (1 + TB_REL), l0, la, lb, fa, fb, im;
    cx ph;
    clu_det da;
    if (f <= 0 || (i > 0 && r[i - 1].f > a) || (i + 1 < nr && r[i + 1].f < b)) continue;  /* simple, isolated roots */
    l0 = tb_log2abs(tb_det16(&t, f, 0));
    la = tb_log2abs(da = tb_det16(&t, a, 0));
    lb = tb_log2abs(tb_det16(&t, b, 0));
    *ratio = fmax(*ratio, exp2(l0 - fmin(la, lb)));
    if (exp2(tb_log2abs(tb_det16(&t, f, 1)) - fmin(tb_log2abs(tb_det16(&t, a, 1)), tb_log2abs(tb_det16(&t, b, 1)))) > 1e-3)
      (*nprinted_off)++;
    /* bisection of the turned det(16) on [a, b] */
    ph = cx_scale(da.mant, 1.0 / cx_abs(da.mant));
    fa = tb_turned(&t, a, ph, da.exp2, &im);
    fb = tb_turned(&t, b, ph, da.exp2, &im);
    *imw = fmax(*imw, im);
    if (!((fa < 0) != (fb < 0))) { *ok = 0; continue; }
    for (it = 0; it < 60; it++) {
      double m = 0.5 * (a + b), fm = tb_turned(&t, m, ph, da.exp2, NULL);
      if ((fm < 0) == (fa < 0)) { a = m; fa = fm; } else b = m;
    }
    *dist = fmax(*dist, fabs(0.5 * (a + b) - f) / f);
    (*nroots)++;
  }
  (void)name;
  tb_free(&t);
  free(r);
}

static void test_book_eq16(void)
{
  shw_cell c1 = cell_sym(0.2, 0.2), c2 = cell_unequal();
  int ok1, ok2, n1, n2, p1, p2;
  double r1, r2, d1, d2, i1, i2;
  tb_cell("Table 1", &c1, 1.0, &ok1, &r1, &d1, &i1, &n1, &p1);
  tb_cell("unequal", &c2, 0.5, &ok2, &r2, &d2, &i2, &n2, &p2);
  check(ok1 && n1 >= 6 && r1 < 1e-6 && d1 < 1e-10 && i1 < 1e-8,
        "book: Eq. (16) assembled literally (A, B, cos/sin, complex k1) vanishes at the count's roots, Table 1 cell, kl = pi, N = 3",
        "%d roots, |det(f)|/|det(f(1+-1e-4))| <= %.1e, bisection of det(16) within %.1e of each root, |Im|/|det| <= %.1e", n1, r1,
        d1, i1);
  check(ok2 && n2 >= 6 && r2 < 1e-6 && d2 < 1e-10 && i2 < 1e-8,
        "book: Eq. (16) literally, unequal cell, kl = pi/2, N = 3 (X_down corrected: erratum 1)",
        "%d roots, ratio <= %.1e, bisection within %.1e, |Im|/|det| <= %.1e", n2, r2, d2, i2);
  check(p1 + p2 > 0, "book: the printed X_down of Eq. (17) does not vanish at those roots (the test can fail)",
        "%d of %d roots off with the printed form (Table 1 cell %d, unequal %d)", p1 + p2, n1 + n2, p1, p2);
}

/* ---- The worked number: Table 1, N = 0, mode 1 ----------------------- */

/* H_S of Part 5 for N = 0 (one order, one stub mode) at f, by hand from
** the functions of Parts 2-5; prints the steps when verbose. */
static double tb_worked_H(const shw_cell *c, double f, int verbose, double *mag)
{
  double cs = sqrt(c->mu / c->rho), k = PI / c->l, om = 2 * PI * f, k0sq = (om / cs) * (om / cs);
  double z = k0sq - k * k, pS, pA, t, X, H;
  int nS, nA, nc;
  cx M = overlap_M(k, c->w_up, 0);
  strip_terms(z, c->h, &pS, &pA, &nS, &nA);
  stub_terms(k0sq, c->d_up, &t, &nc);
  X = t * M.re * M.re / stub_norm(0, c->w_up);
  H = c->l * pS - X;
  if (mag) *mag = fabs(c->l * pS) + fabs(X);
  if (verbose) {
    printf("# worked: c = sqrt(mu/rho) = %.4f m/s; k = k2_0 = pi/l = %.6f 1/m\n", cs, k);
    printf("# worked: f = %.6f Hz: omega/c = %.6f 1/m, k1^2 = (omega/c)^2 - k^2 = %.4f 1/m^2\n", f, om / cs, z);
    if (z < 0)
      printf("# worked: strip_terms: k1 = i kappa, kappa h = %.9f; pS = kappa tanh(kappa h) = %.6f 1/m (clamped count %d)\n",
             sqrt(-z) * c->h, pS, nS);
    else
      printf("# worked: strip_terms: k1 h = %.9f; pS = -k1 tan(k1 h) = %.6f 1/m (clamped count %d)\n", sqrt(z) * c->h, pS, nS);
    printf("# worked: overlap_M: M_00 = 2 sin(k w/2)/k = %.9e m; N_0 = w = %.4g m\n", M.re, stub_norm(0, c->w_up));
    printf("# worked: stub_terms: q_0 d = %.9f, q_0 tan(q_0 d) = %.6f 1/m (clamped count %d)\n", sqrt(k0sq) * c->d_up, t, nc);
    printf("# worked: stub_X: X = q tan(q d) M_00^2 / N_0 = %.9f; l pS = %.9f; H_S = l pS - X = %.3e\n", X, c->l * pS, H);
  }
  return H;
}

static void test_book_worked(void)
{
  shw_cell c = cell_sym(0.2, 0.2);
  shw_opts o;
  shw_root *r = NULL;
  int nr = 0, it, cnt_lo = -1, cnt_hi = -1;
  char err[SHW_ERRLEN];
  double f, a, b, ha, hb, scale, h0;
  shw_opts_default(&o);
  o.N = 0;
  if (shw_roots(&c, 1.0, &o, &r, &nr, NULL, err) != SHW_OK || nr < 1) {
    check(0, "book: worked number", "%s", err);
    return;
  }
  f = r[0].f;
  (void)shw_count(&c, 1.0, &o, 0.999 * f, &cnt_lo, err);
  (void)shw_count(&c, 1.0, &o, 1.001 * f, &cnt_hi, err);
  /* the scalar H_S of the walk-through, bisected on its own */
  a = 0.99 * f; b = 1.01 * f; ha = tb_worked_H(&c, a, 0, NULL); hb = tb_worked_H(&c, b, 0, NULL);
  for (it = 0; it < 60 && (ha < 0) != (hb < 0); it++) {
    double m = 0.5 * (a + b), hm = tb_worked_H(&c, m, 0, NULL);
    if ((hm < 0) == (ha < 0)) { a = m; ha = hm; } else b = m;
  }
  h0 = tb_worked_H(&c, f, 1, &scale);
  printf("# worked: count below 0.999 f = %d, below 1.001 f = %d; shw_roots: mode 1 = %.6f Hz (%c)\n", cnt_lo, cnt_hi, f,
         r[0].parity);
  check(r[0].parity == 'S' && fabs(f - 143699.5) < 1.0 && cnt_lo == 0 && cnt_hi == 1 &&
            fabs(0.5 * (a + b) - f) < 1e-9 * f && fabs(h0) < 1e-9 * scale,
        "book: worked number Table 1, N = 0, mode 1 (S) = 143.700 kHz by hand through strip_terms, overlap_M, stub_terms",
        "by hand %.6f Hz, shw_roots %.6f Hz, H_S(root) / (|l pS| + |X|) = %.1e", 0.5 * (a + b), f, h0 / scale);
  free(r);
}

/* ---- The README map and the code's tags name the same equations ------ */

/* Reads a whole file into a malloc'ed string (NULL if it cannot). */
static char *tb_slurp(const char *path)
{
  FILE *f = fopen(path, "rb");
  long n;
  char *s;
  if (!f) return NULL;
  fseek(f, 0, SEEK_END);
  n = ftell(f);
  fseek(f, 0, SEEK_SET);
  s = malloc(n + 1);
  if (s && fread(s, 1, n, f) != (size_t)n) { free(s); s = NULL; }
  if (s) s[n] = 0;
  fclose(f);
  return s;
}

/* The equation tags "Eq. (12b)" in text[0..len) into tags (each "12b",
** at most ntmax of TB_TAGLEN), without repeats; returns how many. */
#define TB_TAGLEN 8
static int tb_tags(const char *text, size_t len, char tags[][TB_TAGLEN], int ntmax)
{
  int nt = 0, i;
  const char *p = text, *end = text + len;
  while (p < end && (p = strstr(p, "Eq. (")) != NULL && p < end) {
    const char *q = p + 5;
    char tag[TB_TAGLEN];
    int k = 0;
    while (q < end && *q >= '0' && *q <= '9' && k < 3) tag[k++] = *q++;
    if (k > 0 && q < end && (*q == 'a' || *q == 'b')) tag[k++] = *q++;
    p += 5;
    if (k == 0 || q >= end || *q != ')') continue;
    tag[k] = 0;
    for (i = 0; i < nt && strcmp(tags[i], tag) != 0; i++) {}
    if (i == nt && nt < ntmax) strcpy(tags[nt++], tag);
  }
  return nt;
}

static void test_book_map(void)
{
  char *code = tb_slurp("shwave.c"), *readme = tb_slurp("README.md"), ct[64][TB_TAGLEN], mt[64][TB_TAGLEN];
  char miss_map[256] = "", miss_code[256] = "";
  const char *m0, *m1;
  int nc = 0, nm = 0, i, j, bad = 0;
  if (!code || !readme || !(m0 = strstr(readme, "\n## From the paper to the code"))) {
    check(0, "book: README map against the code's tags", "cannot read shwave.c / README.md or find the map");
    free(code); free(readme);
    return;
  }
  m1 = strstr(m0 + 1, "\n## ");
  if (!m1) m1 = m0 + strlen(m0);
  nc = tb_tags(code, strlen(code), ct, 64);
  nm = tb_tags(m0, (size_t)(m1 - m0), mt, 64);
  for (i = 0; i < nc; i++) {
    for (j = 0; j < nm && strcmp(ct[i], mt[j]) != 0; j++) {}
    if (j == nm) { bad++; if (strlen(miss_map) < 200) { strcat(miss_map, " "); strcat(miss_map, ct[i]); } }
  }
  for (j = 0; j < nm; j++) {
    for (i = 0; i < nc && strcmp(ct[i], mt[j]) != 0; i++) {}
    if (i == nc) { bad++; if (strlen(miss_code) < 200) { strcat(miss_code, " "); strcat(miss_code, mt[j]); } }
  }
  check(bad == 0 && nc >= 20, "book: every Eq. tag of shwave.c is in the README map and every map tag is in shwave.c",
        "%d tags in the code, %d in the map; not in the map:%s; not in the code:%s", nc, nm, miss_map[0] ? miss_map : " -",
        miss_code[0] ? miss_code : " -");
  free(code);
  free(readme);
}

static void run_book_tests(void)
{
  test_book_eq16();
  test_book_worked();
  test_book_map();
}
