/* SPDX-License-Identifier: MIT */
/*
** test_graded.c -- tests of Part 13 of shwave.c (the finite graded plate).
** #included by test_shwave.c, which provides check(); run by make test.
** The band solver of Book I (Parts 1-8b) serves as an independent reference.
*/

static double c_abs(cx a) { return hypot(a.re, a.im); }
static cx c_conj(cx a) { return cx_make(a.re, -a.im); }


/* ---------------------------------------------------------------------- */
/* Plates used by the tests                                               */
/* ---------------------------------------------------------------------- */

static void plate_init(shw_plate *p, const shw_stub *st, int n)
{
  p->h = 0.0025;
  p->mu = 26.32e9;
  p->rho = 2700.0;
  p->nstubs = n;
  p->stubs = st;
}

/* n identical stub pairs of height d and width w, period l, centres (j + 1/2) l. */
static void periodic(shw_stub *st, int n, double d, double w, double l)
{
  int j;
  for (j = 0; j < n; j++) {
    st[j].x = (j + 0.5) * l;
    st[j].d_up = st[j].d_down = d;
    st[j].w_up = st[j].w_down = w;
  }
}

/* The mirror image x2 -> -x2 of the stubs. */
static void mirror(const shw_stub *in, shw_stub *out, int n)
{
  int j;
  for (j = 0; j < n; j++) { out[j] = in[n - 1 - j]; out[j].x = -in[n - 1 - j].x; }
}

/* A structure without any symmetry: unequal faces, unequal widths, uneven spacing. */
static int asymmetric(shw_stub *st)
{
  static const double v[6][5] = {
    {0.000, 0.006, 0.004, 0.002, 0.007},
    {0.011, 0.001, 0.002, 0.004, 0.003},
    {0.020, 0.003, 0.006, 0.000, 0.000},
    {0.027, 0.000, 0.000, 0.005, 0.003},
    {0.033, 0.008, 0.003, 0.008, 0.003},
    {0.045, 0.002, 0.009, 0.006, 0.001}};
  int j;
  for (j = 0; j < 6; j++) {
    st[j].x = v[j][0]; st[j].d_up = v[j][1]; st[j].w_up = v[j][2];
    st[j].d_down = v[j][3]; st[j].w_down = v[j][4];
  }
  return 6;
}

/* Solves and returns R, T (and the solution if g is not NULL). */
static int solve_RT(const shw_plate *p, double f, int M0, double *R, double *T, shw_graded **g)
{
  shw_graded *s;
  char err[SHW_ERRLEN];
  int rc = shw_graded_solve(p, f, M0, &s, err);
  if (rc != SHW_OK) { printf("# solve failed: %s\n", err); *R = *T = -1.0; return rc; }
  shw_graded_RT(s, R, T);
  if (g) *g = s; else shw_graded_free(s);
  return SHW_OK;
}

static cx field(const shw_graded *g, double x1, double x2)
{
  double re = 0, im = 0;
  (void)shw_graded_field(g, x1, x2, &re, &im, NULL);
  return cx_make(re, im);
}

/* ---------------------------------------------------------------------- */
/* The pieces                                                             */
/* ---------------------------------------------------------------------- */

/* Gauss-Legendre (8 points on each of np panels) of the overlap integral. */
static double graded_overlap_quad(double as, double Hs, int n, double ab, double Hb, int m)
{
  static const double x[4] = {0.1834346424956498, 0.5255324099163290, 0.7966664774136267,
                              0.9602898564975363};
  static const double w[4] = {0.3626837833783620, 0.3137066458778873, 0.2223810344533745,
                              0.1012285362903763};
  int np = 200, i, j, s;
  double sum = 0.0, hp = Hs / np;
  for (i = 0; i < np; i++) {
    double c = as + (i + 0.5) * hp;
    for (j = 0; j < 4; j++)
      for (s = -1; s <= 1; s += 2) {
        double t = c + s * x[j] * 0.5 * hp;
        sum += w[j] * 0.5 * hp * cos(n * PI * (t - as) / Hs) * cos(m * PI * (t - ab) / Hb);
      }
  }
  return sum;
}

static void graded_test_overlap(void)
{
  /* (as, Hs) inside (ab, Hb): generic, shared lower wall, equal wavenumbers
  ** (Hb = 2 Hs: m = 2n), identical sections */
  static const double geo[5][4] = {{-0.0025, 0.005, -0.0105, 0.021}, {-0.0025, 0.005, -0.0025, 0.011},
                                   {-0.0025, 0.005, -0.0075, 0.010}, {-0.0025, 0.005, -0.0025, 0.005},
                                   {-0.0045, 0.009, -0.0050, 0.0100}};
  double worst = 0.0, worst_eq = 0.0;
  int gi, n, m;
  for (gi = 0; gi < 5; gi++)
    for (n = 0; n < 12; n++)
      for (m = 0; m < 30; m++) {
        double a = grd_overlap(geo[gi][0], geo[gi][1], n, geo[gi][2], geo[gi][3], m);
        double q = graded_overlap_quad(geo[gi][0], geo[gi][1], n, geo[gi][2], geo[gi][3], m);
        double e = fabs(a - q) / geo[gi][1];
        if (e > worst) worst = e;
        if (fabs(n / geo[gi][1] - m / geo[gi][3]) < 1e-9 / geo[gi][1] && e > worst_eq) worst_eq = e;
      }
  check(worst < 1e-13, "overlap integrals C_nm, closed form vs Gauss-Legendre quadrature",
        "max |error| / H_S = %.1e over 5 geometries, n < 12, m < 30", worst);
  check(worst_eq < 1e-13, "overlap integrals at equal wavenumbers (n pi/H_S = m pi/H_B)",
        "max |error| / H_S = %.1e", worst_eq);
}

static void test_flat(void)
{
  shw_plate p;
  shw_stub st[3];
  shw_graded *g = NULL;
  double R, T, worst = 0.0, f, k;
  int i, j, ok = 1;
  static const double x1s[4] = {-0.0025, 0.0, 0.001, 0.0025}, x2s[5] = {-1.0, -0.01, 0.0, 0.37, 5.0};
  plate_init(&p, NULL, 0);
  for (f = 20e3; f <= 400e3; f += 190e3) {
    solve_RT(&p, f, 0, &R, &T, &g);
    k = 2 * PI * f / sqrt(p.mu / p.rho);
    ok = ok && fabs(T - 1.0) < 1e-14 && R < 1e-28;
    for (i = 0; i < 4; i++)
      for (j = 0; j < 5; j++) {
        cx u = field(g, x1s[i], x2s[j]), e = grd_expm(cx_make(k, 0.0), x2s[j]);
        double d = c_abs(cx_sub(u, e));
        if (fabs(c_abs(u) - 1.0) > worst) worst = fabs(c_abs(u) - 1.0);
        if (d > worst) worst = d;
      }
    shw_graded_free(g);
  }
  check(ok, "flat plate (no stubs): T = 1, R = 0", "at 20, 210, 400 kHz");
  check(worst < 1e-13, "flat plate: u = exp(-i k x2), |u| = 1 everywhere on the plate", "max error %.1e", worst);
  /* stubs of zero height or width are absent */
  st[0].x = 0.01; st[0].d_up = 0.0; st[0].w_up = 0.004; st[0].d_down = 0.003; st[0].w_down = 0.0;
  st[1].x = 0.02; st[1].d_up = 0.0; st[1].w_up = 0.0; st[1].d_down = 0.0; st[1].w_down = 0.0;
  st[2].x = 0.02; st[2].d_up = 0.0; st[2].w_up = 0.0; st[2].d_down = 0.0; st[2].w_down = 0.0;
  plate_init(&p, st, 3);
  solve_RT(&p, 150e3, 0, &R, &T, &g);
  check(fabs(T - 1.0) < 1e-14 && R < 1e-28 && g->nseg == 2, "stubs of zero height or width are absent",
        "T - 1 = %.1e, R = %.1e, %d segments", T - 1.0, R, g->nseg);
  shw_graded_free(g);
}

static void test_energy(void)
{
  static const double fs[7] = {20e3, 64e3, 90e3, 120e3, 156e3, 176e3, 200e3};
  shw_stub st[SHW_PRESET_NSTUBS], a[6], stag[2];
  shw_plate p;
  double R, T, worst = 0.0;
  int c, i, n;
  for (c = 1; c <= 2; c++) {
    double wdef = 0.0;
    int bounds = 1, k;
    worst = 0.0;
    shw_plate_preset(c, &p, st, NULL);
    for (i = 0; i < 7; i++) {
      static const int M0s[2] = {16, 32};       /* the two truncations of the default */
      for (k = 0; k < 2; k++) {
        solve_RT(&p, fs[i], M0s[k], &R, &T, NULL);
        if (fabs(R + T - 1.0) > worst) worst = fabs(R + T - 1.0);
      }
      solve_RT(&p, fs[i], 0, &R, &T, NULL);
      if (fabs(R + T - 1.0) > wdef) wdef = fabs(R + T - 1.0);
      bounds = bounds && R >= 0.0 && T >= 0.0;
    }
    check(worst < 1e-10, c == 1 ? "energy: R + T = 1 for case 1 (M0 = 16 and 32)" : "energy: R + T = 1 for case 2 (M0 = 16 and 32)",
          "max |R + T - 1| = %.1e at 7 frequencies in 20-200 kHz", worst);
    /* the default is the edge basis (Part 13b): exact conservation, to rounding times the
    ** condition of its aperture systems (about 1e-11 at the thin stubs of case 2) */
    check(wdef < 1e-10 && bounds, c == 1 ? "case 1, default (edge basis): 0 <= R, T and R + T = 1" : "case 2, default (edge basis): 0 <= R, T and R + T = 1",
          "max |R + T - 1| = %.1e", wdef);
  }
  /* one asymmetric stub, up to 3 propagating modes in the plate (above 312 and 624 kHz) */
  worst = 0.0;
  a[0].x = 0.0; a[0].d_up = 0.006; a[0].w_up = 0.004; a[0].d_down = 0.002; a[0].w_down = 0.007;
  plate_init(&p, a, 1);
  for (i = 0; i < 6; i++) {
    double f = 50e3 + 140e3 * i;
    int M0s[3] = {7, 16, 32}, k;
    for (k = 0; k < 3; k++) {
      solve_RT(&p, f, M0s[k], &R, &T, NULL);
      if (fabs(R + T - 1.0) > worst) worst = fabs(R + T - 1.0);
    }
  }
  check(worst < 1e-10, "energy: R + T = 1 for one asymmetric stub",
        "max |R + T - 1| = %.1e, 50-750 kHz (1-3 propagating modes), M0 = 7, 16, 32", worst);
  /* the asymmetric structure, and a staggered pair (an upper part ending where a lower one starts) */
  worst = 0.0;
  n = asymmetric(a);
  plate_init(&p, a, n);
  for (i = 0; i < 10; i++) {
    solve_RT(&p, 40e3 + 90e3 * (i / 2), 16 * (1 + i % 2), &R, &T, NULL);
    if (fabs(R + T - 1.0) > worst) worst = fabs(R + T - 1.0);
  }
  stag[0].x = 0.002; stag[0].d_up = 0.004; stag[0].w_up = 0.004; stag[0].d_down = 0.0; stag[0].w_down = 0.0;
  stag[1].x = 0.006; stag[1].d_up = 0.0; stag[1].w_up = 0.0; stag[1].d_down = 0.003; stag[1].w_down = 0.004;
  plate_init(&p, stag, 2);
  {
    grd_model m;
    int s, zero = 0;
    grd_model_build(&m, &p, 16, 1, NULL);
    for (s = 0; s < m.nseg; s++)
      if (m.seg[s].hi == m.seg[s].lo) zero++;
    check(zero == 1, "staggered stubs: a zero-length intersection segment is inserted", "%d segments, %d of zero length", m.nseg, zero);
    grd_model_free(&m);
  }
  for (i = 0; i < 10; i++) {
    solve_RT(&p, 40e3 + 90e3 * (i / 2), 16 * (1 + i % 2), &R, &T, NULL);
    if (fabs(R + T - 1.0) > worst) worst = fabs(R + T - 1.0);
  }
  check(worst < 1e-10, "energy: R + T = 1 for an asymmetric structure and staggered stubs",
        "max |R + T - 1| = %.1e, 40-400 kHz, M0 = 16 and 32", worst);
}

/* Complex transmission coefficient t = u(0, X) exp(i k X) far to the right. */
static cx trans_coef(const shw_plate *p, double f)
{
  shw_graded *g = NULL;
  double R, T, X = 10.0, k = 2 * PI * f / sqrt(p->mu / p->rho);
  cx t;
  solve_RT(p, f, 0, &R, &T, &g);
  t = cx_mul(field(g, 0.0, X), c_conj(grd_expm(cx_make(k, 0.0), X)));
  shw_graded_free(g);
  return t;
}

static void test_reciprocity(void)
{
  shw_stub st[SHW_PRESET_NSTUBS], mr[SHW_PRESET_NSTUBS];
  shw_plate p, q;
  static const double f1[3] = {40e3, 65e3, 176e3}, f2[4] = {60e3, 150e3, 230e3, 300e3};
  double worst = 0.0;
  int i, n;
  shw_plate_preset(1, &p, st, NULL);
  mirror(st, mr, SHW_PRESET_NSTUBS);
  q = p;
  q.stubs = mr;
  for (i = 0; i < 3; i++) {
    cx a = trans_coef(&p, f1[i]), b = trans_coef(&q, f1[i]);
    double e = c_abs(cx_sub(a, b)) / c_abs(a);
    if (e > worst) worst = e;
  }
  check(worst < 1e-9, "reciprocity: case 1 and its mirror image x2 -> -x2 transmit alike",
        "max |t_fwd - t_bwd| / |t| = %.1e (complex t, 40, 65, 176 kHz)", worst);
  worst = 0.0;
  n = asymmetric(st);
  mirror(st, mr, n);
  plate_init(&p, st, n);
  plate_init(&q, mr, n);
  for (i = 0; i < 4; i++) {
    cx a = trans_coef(&p, f2[i]), b = trans_coef(&q, f2[i]);
    double e = c_abs(cx_sub(a, b)) / c_abs(a);
    if (e > worst) worst = e;
  }
  check(worst < 1e-9, "reciprocity: an asymmetric structure and its mirror image transmit alike",
        "max |t_fwd - t_bwd| / |t| = %.1e (60-300 kHz)", worst);
}

static void test_symmetry(void)
{
  shw_stub st[SHW_PRESET_NSTUBS];
  shw_plate p;
  grd_model me, mf;
  grd_lev le, lf;
  double odd = 0.0, amp = 0.0, diff = 0.0;
  int s, j, n;
  shw_plate_preset(1, &p, st, NULL);
  grd_model_build(&mf, &p, 12, 0, NULL);      /* full basis, m = 0, 1, 2, ... */
  grd_model_build(&me, &p, 12, 1, NULL);      /* even modes only */
  grd_lev_alloc(&lf, &mf);
  grd_lev_alloc(&le, &me);
  grd_solve_freq(&mf, 120e3, &lf, NULL);
  grd_solve_freq(&me, 120e3, &le, NULL);
  for (s = 0; s < mf.nseg; s++)
    for (j = 0; j < mf.seg[s].M; j++) {
      double a = c_abs(lf.F[mf.seg[s].off + j]) + c_abs(lf.G[mf.seg[s].off + j]);
      if (j % 2) { if (a > odd) odd = a; }
      else {
        int je = j / 2;
        if (a > amp) amp = a;
        if (je < me.seg[s].M) {
          double d = c_abs(cx_sub(lf.F[mf.seg[s].off + j], le.F[me.seg[s].off + je])) +
                     c_abs(cx_sub(lf.G[mf.seg[s].off + j], le.G[me.seg[s].off + je]));
          if (d > diff) diff = d;
        }
      }
    }
  check(me.stride == 2 && odd < 1e-13 * amp, "symmetric in x1 (case 1): no odd mode is excited",
        "max odd amplitude %.1e (even %.1e), full basis", odd, amp);
  check(diff < 1e-11 * amp, "symmetric in x1: the even-mode solve equals the full-basis solve",
        "max amplitude difference %.1e", diff);
  grd_lev_free(&lf); grd_lev_free(&le); grd_model_free(&mf); grd_model_free(&me);
  n = asymmetric(st);
  plate_init(&p, st, n);
  grd_model_build(&mf, &p, 12, 1, NULL);
  grd_lev_alloc(&lf, &mf);
  grd_solve_freq(&mf, 120e3, &lf, NULL);
  odd = 0.0;
  for (s = 0; s < mf.nseg; s++)
    for (j = 1; j < mf.seg[s].M; j += 2) {
      double a = c_abs(lf.F[mf.seg[s].off + j]);
      if (a > odd) odd = a;
    }
  check(mf.stride == 1 && odd > 1e-3, "asymmetric structure: odd modes are excited, full basis used",
        "max odd amplitude %.2g", odd);
  grd_lev_free(&lf); grd_model_free(&mf);
}

/* The cascade keeps only the modes that cross each segment; keeping all of
** them must give the same amplitudes. */
static void test_kcolumns(void)
{
  shw_stub st[SHW_PRESET_NSTUBS];
  shw_plate p;
  int c, s, j;
  for (c = 1; c <= 2; c++) {
    grd_model mk, ma;
    grd_lev lk, la;
    double diff = 0.0, amp = 0.0, f = c == 1 ? 120e3 : 70e3;
    int kmax = 0;
    shw_plate_preset(c, &p, st, NULL);
    grd_model_build(&mk, &p, 40, 1, NULL);
    grd_model_build(&ma, &p, 40, 1, NULL);
    ma.kall = 1;
    grd_lev_alloc(&lk, &mk);
    grd_lev_alloc(&la, &ma);
    grd_solve_freq(&mk, f, &lk, NULL);
    grd_solve_freq(&ma, f, &la, NULL);
    for (s = 1; s + 1 < mk.nseg; s++) if (mk.kept[s] > kmax) kmax = mk.kept[s];
    for (s = 0; s < mk.nseg; s++)
      for (j = 0; j < mk.seg[s].M; j++) {
        int o = mk.seg[s].off + j;
        amp = fmax(amp, c_abs(la.F[o]) + c_abs(la.G[o]));
        diff = fmax(diff, c_abs(cx_sub(lk.F[o], la.F[o])) + c_abs(cx_sub(lk.G[o], la.G[o])));
      }
    check(diff < 1e-12 * amp, c == 1 ? "cascade with K columns = cascade with all modes (case 1, 120 kHz)"
                                     : "cascade with K columns = cascade with all modes (case 2, 70 kHz)",
          "max amplitude difference %.1e (largest %.1e); K <= %d of up to %d modes", diff, amp, kmax, mk.mmax);
    grd_lev_free(&lk); grd_lev_free(&la); grd_model_free(&mk); grd_model_free(&ma);
  }
}

/* ---------------------------------------------------------------------- */
/* Many identical cells against the band solver                           */
/* ---------------------------------------------------------------------- */

#define NCELL 40

/* S-parity band edges of the d = w = 0.2 l cell from shw_roots: the gaps
** (lo[i], hi[i]) below fmax; returns their number. */
static int s_gaps(int N, double fmax, double *lo, double *hi)
{
  enum { NB = 8, NK = 21 };
  double bmin[NB], bmax[NB];
  int ik, i, nb = NB, ng = 0;
  shw_cell c;
  shw_opts o;
  char err[SHW_ERRLEN];
  shw_cell_default(&c);
  shw_opts_default(&o);
  o.N = N;
  o.fmax = fmax * 1.3;
  for (i = 0; i < NB; i++) { bmin[i] = 1e300; bmax[i] = -1e300; }
  for (ik = 0; ik < NK; ik++) {
    shw_root *r;
    int nr, ns = 0;
    if (shw_roots(&c, (double)ik / (NK - 1), &o, &r, &nr, NULL, err) != SHW_OK) { printf("# %s\n", err); return 0; }
    for (i = 0; i < nr; i++) {
      if (r[i].parity != 'S') continue;
      if (ns < NB) {
        if (r[i].f < bmin[ns]) bmin[ns] = r[i].f;
        if (r[i].f > bmax[ns]) bmax[ns] = r[i].f;
      }
      ns++;
    }
    if (ns < nb) nb = ns;
    free(r);
  }
  for (i = 0; i + 1 < nb; i++)
    if (bmin[i + 1] > bmax[i] && bmax[i] < fmax) {
      lo[ng] = bmax[i];
      hi[ng] = bmin[i + 1] < fmax ? bmin[i + 1] : fmax;
      ng++;
    }
  return ng;
}

/* cos(k l) of the Bloch waves from the solution in the middle of the cells:
** any combination u of the two Bloch waves exp(+-i k x2) satisfies
** u(x + 2l) + u(x) = 2 cos(k l) u(x + l) (the cell's transfer matrix has
** trace 2 cos kl), where the evanescent Bloch waves have died out.  Two
** estimates from consecutive cells, and the imaginary part, are returned. */
static void bloch_cos(const shw_graded *g, double l, double *c1, double *c2, double *im)
{
  cx u[4], q1, q2;
  int n;
  for (n = 0; n < 4; n++) u[n] = field(g, 0.0, (NCELL / 2 - 1 + n) * l);
  q1 = cx_div(cx_add(u[0], u[2]), cx_scale(u[1], 2.0));
  q2 = cx_div(cx_add(u[1], u[3]), cx_scale(u[2], 2.0));
  *c1 = q1.re;
  *c2 = q2.re;
  *im = fabs(q1.im) > fabs(q2.im) ? fabs(q1.im) : fabs(q2.im);
}

static void test_periodic(void)
{
  shw_stub st[NCELL];
  shw_plate p;
  double l = 0.01, lo[4] = {0, 0, 0, 0}, hi[4] = {0, 0, 0, 0}, R, T, f, worst_gap = 0.0, tmin = 1.0, tmax = 0.0;
  int ng, i, j, ok = 1;
  periodic(st, NCELL, 0.002, 0.002, l);
  plate_init(&p, st, NCELL);
  ng = s_gaps(20, 300e3, lo, hi);
  check(ng >= 2 && lo[0] > 130e3 && hi[0] < 162e3, "band solver: S-parity gaps of the d = w = 0.2 l cell below 300 kHz",
        "%d gaps: %.1f-%.1f kHz, %.1f-%.1f kHz (N = 20, 21 values of k)", ng, lo[0] / 1e3, hi[0] / 1e3,
        ng > 1 ? lo[1] / 1e3 : 0.0, ng > 1 ? hi[1] / 1e3 : 0.0);
  for (i = 0; i < ng; i++)
    for (j = 0; j < 5; j++) {
      f = lo[i] + (hi[i] - lo[i]) * (0.2 + 0.15 * j);
      solve_RT(&p, f, 0, &R, &T, NULL);
      if (T > worst_gap) worst_gap = T;
    }
  check(ng >= 1 && worst_gap < 1e-6, "40 cells: T tiny inside the band gaps",
        "max T = %.1e over the central 60%% of each gap", worst_gap);
  for (f = 20e3; f < 0.85 * lo[0]; f += 2e3) {
    solve_RT(&p, f, 0, &R, &T, NULL);
    if (T < tmin) tmin = T;
    if (T > tmax) tmax = T;
  }
  check(tmin > 0.85 && tmax > 0.999, "40 cells: T near 1, oscillating, in the first pass band",
        "T in [%.3f, %.5f] for 20 kHz to 0.85 x the first gap edge", tmin, tmax);
  {                                  /* Bloch k from the solution against the band solver */
    static const double fs[3] = {50e3, 100e3, 120e3};
    static const int Ns[3] = {20, 40, 80};
    double worst_c = 0.0, rel[3][3], ext = 0.0;
    shw_cell c;
    shw_opts o;
    char err[SHW_ERRLEN];
    shw_cell_default(&c);
    shw_opts_default(&o);
    o.fmax = 200e3;
    printf("# Bloch wavenumber of the 40-cell solution (M0 = default) vs roots of the band solver at that k\n");
    printf("#   f [kHz]   kl/pi          rel. diff N=20   N=40      N=80      extrapolated\n");
    for (i = 0; i < 3; i++) {
      shw_graded *g = NULL;
      double c1, c2, im, K, x, y, z;
      solve_RT(&p, fs[i], 0, &R, &T, &g);
      bloch_cos(g, l, &c1, &c2, &im);
      shw_graded_free(g);
      if (fabs(c1 - c2) > worst_c) worst_c = fabs(c1 - c2);
      if (im > worst_c) worst_c = im;
      K = acos(c1) / PI;
      for (j = 0; j < 3; j++) {
        shw_root *r;
        int nr, k;
        double best = 1e300;
        o.N = Ns[j];
        if (shw_roots(&c, K, &o, &r, &nr, NULL, err) != SHW_OK) { printf("# %s\n", err); ok = 0; continue; }
        for (k = 0; k < nr; k++)
          if (r[k].parity == 'S' && fabs(r[k].f - fs[i]) < fabs(best)) best = r[k].f - fs[i];
        rel[i][j] = best / fs[i];
        free(r);
      }
      /* Aitken extrapolation of the band solver's sequence N = 20, 40, 80 */
      x = rel[i][0]; y = rel[i][1]; z = rel[i][2];
      ext = (x - 2 * y + z) != 0.0 ? z - (z - y) * (z - y) / ((z - y) - (y - x)) : z;
      printf("#   %7.1f   %.9f   %+.2e      %+.2e  %+.2e  %+.2e\n", fs[i] / 1e3, K, x, y, z, ext);
      ok = ok && fabs(y) < 1e-4 && fabs(z) < fabs(y) && fabs(y) < fabs(x) && fabs(ext) < 1e-5;
    }
    check(worst_c < 1e-7, "40 cells: cos(kl) from consecutive cells agrees and is real in the pass band",
          "max deviation %.1e", worst_c);
    check(ok, "Bloch k of the finite structure is a root of the band solver (two formulations)",
          "|rel. diff| < 1e-4 at N = 40, shrinking with N, extrapolated < 1e-5");
  }
  {                                  /* in a gap the Bloch waves are evanescent: |cos kl| > 1 */
    shw_graded *g = NULL;
    double c1, c2, im;
    solve_RT(&p, 0.5 * (lo[0] + hi[0]), 0, &R, &T, &g);
    bloch_cos(g, l, &c1, &c2, &im);
    shw_graded_free(g);
    check(c1 < -1.0 && fabs(c1 - c2) < 1e-6, "40 cells: mid-gap Bloch waves are evanescent (cos kl < -1)",
          "cos kl = %.6f at %.1f kHz, |k''| l = %.3f", c1, 0.5e-3 * (lo[0] + hi[0]), acosh(-c1));
  }
}

/* ---------------------------------------------------------------------- */
/* Convergence and speed                                                  */
/* ---------------------------------------------------------------------- */

static void graded_test_convergence(void)
{
  static const double fs[3] = {60e3, 120e3, 190e3}, xs[2] = {0.2, 0.4};
  static const int Ms[4] = {8, 16, 32, 64};
  double u[3][2][4], ue[3][2][3], d1, d2, ratio_min = 1e9, ratio_max = 0.0, worst_def = 0.0;
  shw_stub st[SHW_PRESET_NSTUBS];
  shw_plate p;
  int i, j, k;
  shw_plate_preset(1, &p, st, NULL);
  for (i = 0; i < 3; i++)
    for (k = 0; k < 4; k++) {
      shw_graded *g = NULL;
      double R, T;
      solve_RT(&p, fs[i], Ms[k], &R, &T, &g);
      for (j = 0; j < 2; j++) u[i][j][k] = c_abs(field(g, 0.0, xs[j]));
      shw_graded_free(g);
    }
  for (i = 0; i < 3; i++)
    for (k = 0; k < 3; k++) {
      shw_graded *g = NULL;
      double R, T;
      solve_RT(&p, fs[i], -Ms[k], &R, &T, &g);
      for (j = 0; j < 2; j++) ue[i][j][k] = c_abs(field(g, 0.0, xs[j]));
      shw_graded_free(g);
    }
  printf("# convergence, case 1, |u(0, x2)|; M0 = modes in the bare plate, R(a,b) = Richardson from a and 2a\n");
  printf("#  f [kHz] x2 [m]   M0=8      M0=16     M0=32     M0=64     R(8,16)   R(16,32)  R(32,64)\n");
  for (i = 0; i < 3; i++)
    for (j = 0; j < 2; j++) {
      printf("#  %5.0f   %.1f    %.6f  %.6f  %.6f  %.6f  %.6f  %.6f  %.6f\n", fs[i] / 1e3, xs[j], u[i][j][0],
             u[i][j][1], u[i][j][2], u[i][j][3], ue[i][j][0], ue[i][j][1], ue[i][j][2]);
      d1 = fabs(u[i][j][2] - u[i][j][1]);
      d2 = fabs(u[i][j][3] - u[i][j][2]);
      if (d2 > 1e-9 * u[i][j][3]) {
        if (d1 / d2 < ratio_min) ratio_min = d1 / d2;
        if (d1 / d2 > ratio_max) ratio_max = d1 / d2;
      }
      d1 = fabs(ue[i][j][1] - ue[i][j][2]) / fmax(1.0, ue[i][j][2]);
      if (d1 > worst_def) worst_def = d1;
    }
  check(ratio_min > 2.5 && ratio_max < 6.0, "convergence in M0 is second order (the r^(2/3) corners)",
        "|u(32) - u(16)| / |u(64) - u(32)| in [%.2f, %.2f] (4 for order 2)", ratio_min, ratio_max);
  check(worst_def < 1e-3, "default (Richardson from M0 = 16, 32) against R(32,64) at these points",
        "max |difference| / max(1, |u|) = %.1e", worst_def);
}

static void graded_test_sweep(void)
{
  shw_stub st[SHW_PRESET_NSTUBS];
  shw_plate p;
  double f[181], R[181], T[181], x1[5] = {0, 0, 0, 0, 0}, x2[5] = {0.2, 0.4, 0.6, 0.8, 1.1}, u[181 * 5];
  double worst = 0.0;
  char err[SHW_ERRLEN];
  int i, rc;
  shw_plate_preset(1, &p, st, NULL);
  for (i = 0; i < 181; i++) f[i] = 20e3 + 1e3 * i;
  {
    double RR, TT;
    solve_RT(&p, 120e3, 0, &RR, &TT, NULL);
  }
  rc = shw_graded_sweep(&p, 0, 181, f, 5, x1, x2, u, R, T, err);
  for (i = 0; i < 181; i++)
    if (fabs(R[i] + T[i] - 1.0) > worst) worst = fabs(R[i] + T[i] - 1.0);
  check(rc == SHW_OK && worst < 1e-10, "sweep of case 1, 20-200 kHz in steps of 1 kHz, 5 receivers",
        "max |R + T - 1| = %.1e", worst);
  {                                  /* the sweep agrees with single solves */
    shw_graded *g = NULL;
    double RR, TT, d = 0.0;
    int r;
    solve_RT(&p, f[100], 0, &RR, &TT, &g);
    for (r = 0; r < 5; r++) d = fmax(d, fabs(c_abs(field(g, 0.0, x2[r])) - u[100 * 5 + r]));
    d = fmax(d, fabs(TT - T[100]));
    shw_graded_free(g);
    check(d == 0.0, "shw_graded_sweep gives the same numbers as shw_graded_solve", "max difference %.1e", d);
  }
}

/* ---------------------------------------------------------------------- */
/* Input: presets, the validator, the stub file                           */
/* ---------------------------------------------------------------------- */

static int contains(const char *s, const char *sub) { return strstr(s, sub) != NULL; }

static int write_file(const char *path, const char *text)
{
  FILE *f = fopen(path, "wb");
  if (!f) return 0;
  fputs(text, f);
  fclose(f);
  return 1;
}

static void test_input(void)
{
  const char *tmp = "test_graded_tmp.csv";
  shw_stub st[SHW_PRESET_NSTUBS], *rd = NULL, bad[2];
  shw_plate p;
  shw_graded *g = NULL;
  char err[SHW_ERRLEN];
  int rc, n = -1;
  double re, im;
  static const struct { const char *text, *want1, *want2; } cases[] = {
    {"x_center,d_up,w_up,d_down,w_down\n0,0.001,0.002,0.001,0.002\n", "line 1", "header"},
    {"x_center_m,d_up_m,w_up_m,d_down_m,w_down_m\n0,0.001,0.002,0.001,0.002\n0.01,0.002,0.002\n", "line 3", "truncated"},
    {"x_center_m,d_up_m,w_up_m,d_down_m,w_down_m\n0,abc,0.002,0.001,0.002\n", "line 2", "not a number"},
    {"x_center_m,d_up_m,w_up_m,d_down_m,w_down_m\n0,0.001,0.002,0.001,0.002\n\n0.01,-0.001,0.002,0.001,0.002\n", "line 4", "d_up"},
    {"x_center_m,d_up_m,w_up_m,d_down_m,w_down_m\n0,0.001,0.002,0.001,0.002,7\n", "line 2", "more than 5"},
    {"x_center_m,d_up_m,w_up_m,d_down_m,w_down_m\n0,0.001,0.002,0.001,0.002\n0.0015,0.001,0.002,0,0\n", "line 3", "line 2"},
    {"x_center_m,d_up_m,w_up_m,d_down_m,w_down_m\n0,0.001,0.002,0.001,0.002\n0.01,0.001,0.002x,0.001,0.002\n", "line 3", "malformed"},
    {"x_center_m,d_up_m,w_up_m,d_down_m,w_down_m\n0,nan,0.002,0.001,0.002\n", "line 2", "finite"},
    {"", "line 1", "empty"}};
  int i, ok = 1;
  /* presets */
  rc = shw_plate_preset(1, &p, st, err);
  check(rc == SHW_OK && p.nstubs == 100 && fabs(st[99].d_up - 0.008) < 1e-18 && st[99].w_down == 0.005 &&
            fabs(st[0].x - 0.005) < 1e-18 && fabs(st[49].d_down - 0.004) < 1e-18 && shw_plate_check(&p, err) == SHW_OK,
        "preset 1: 100 stubs, w = 0.5 l, d_j = 0.8 l j / 100", "");
  rc = shw_plate_preset(2, &p, st, err);
  check(rc == SHW_OK && fabs(st[99].w_up - 0.006) < 1e-18 && st[0].d_down == 0.005 && fabs(st[9].w_down - 0.0006) < 1e-18 &&
            shw_plate_check(&p, err) == SHW_OK,
        "preset 2: 100 stubs, d = 0.5 l, w_j = 0.6 l j / 100", "");
  rc = shw_plate_preset(3, &p, st, err);
  check(rc == SHW_EINPUT, "preset 3 is rejected", "%s", err);
  /* validator */
  shw_plate_preset(1, &p, st, NULL);
  st[41].x = st[40].x + 0.004;                 /* w = 0.005: overlaps stub 40 */
  rc = shw_plate_check(&p, err);
  check(rc == SHW_EINPUT && contains(err, "stubs[40]") && contains(err, "stubs[41]"), "overlapping stubs are rejected, naming both", "%s", err);
  shw_plate_preset(1, &p, st, NULL);
  st[7].w_down = -1e-3;
  rc = shw_plate_check(&p, err);
  check(rc == SHW_EINPUT && contains(err, "stubs[7]") && contains(err, "w_down"), "a negative size is rejected, naming the stub", "%s", err);
  shw_plate_preset(1, &p, st, NULL);
  p.h = 0.0;
  check(shw_plate_check(&p, err) == SHW_EINPUT && contains(err, "h "), "h = 0 is rejected", "%s", err);
  bad[0].x = 0.0; bad[0].d_up = 0.002; bad[0].w_up = 0.01; bad[0].d_down = 0.0; bad[0].w_down = 0.0;
  bad[1] = bad[0];
  bad[1].x = 0.01;                             /* touching (w = l) is allowed */
  plate_init(&p, bad, 2);
  rc = shw_plate_check(&p, err);
  check(rc == SHW_OK, "touching stubs (w = l) are accepted", "");
  bad[1].x = 0.0;
  bad[1].d_up = 0.0; bad[1].w_up = 0.0; bad[1].d_down = 0.003; bad[1].w_down = 0.004;
  check(shw_plate_check(&p, err) == SHW_OK, "an upper and a lower part at the same place do not overlap", "");
  /* solve and field arguments */
  shw_plate_preset(1, &p, st, NULL);
  check(shw_graded_solve(&p, -5.0, 0, &g, err) == SHW_EINPUT && contains(err, "f "), "f <= 0 is rejected", "%s", err);
  check(shw_graded_solve(&p, 1e5, 1000, &g, err) == SHW_EINPUT && contains(err, "M0"), "M0 too large is rejected", "%s", err);
  rc = shw_graded_solve(&p, 1e5, 6, &g, err);
  if (rc == SHW_OK) {
    int a = shw_graded_field(g, 0.0026, -0.1, &re, &im, err) == SHW_EINPUT;   /* above the bare plate */
    int b = shw_graded_field(g, 0.0100, 0.995, &re, &im, NULL) == SHW_OK;      /* in stub 100 */
    int c = shw_graded_field(g, 0.0110, 0.995, &re, &im, NULL) == SHW_EINPUT;  /* above it */
    int d = shw_graded_field(g, -0.0026, 0.9975, &re, &im, NULL) == SHW_OK;    /* on its wall */
    int e = shw_graded_field(g, -0.0026, 0.9976, &re, &im, NULL) == SHW_EINPUT;
    check(a && b && c && d && e, "u is evaluated in the plate and stubs, refused outside the solid", "%s", err);
    shw_graded_free(g);
  }
  /* the stub file */
  ok = write_file(tmp, "x_center_m,d_up_m,w_up_m,d_down_m,w_down_m\r\n0.005, 0.001 ,0.005,0.001,0.005\r\n\r\n"
                       "0.015,0.002,0.005,0.003,0.004\r\n0.025,0,0,0.004,0.006");
  rc = ok ? shw_stubs_read(tmp, &rd, &n, err) : -1;
  check(rc == SHW_OK && n == 3 && rd[1].d_down == 0.003 && rd[2].w_down == 0.006 && rd[0].d_up == 0.001,
        "stub file: a good file (CRLF, blanks, blank line, no final newline) is read", "%d stubs", n);
  if (rc == SHW_OK) {
    plate_init(&p, rd, n);
    check(shw_plate_check(&p, err) == SHW_OK, "stub file: the stubs read make a valid plate", "");
    free(rd);
  }
  for (i = 0; i < (int)(sizeof cases / sizeof cases[0]); i++) {
    rd = NULL;
    n = -1;
    err[0] = '\0';
    rc = write_file(tmp, cases[i].text) ? shw_stubs_read(tmp, &rd, &n, err) : -1;
    check(rc == SHW_EINPUT && rd == NULL && contains(err, cases[i].want1) && contains(err, cases[i].want2),
          "stub file: a bad file is rejected with the line number", "%s", err);
    if (rc == SHW_OK) free(rd);
  }
  rc = shw_stubs_read("no/such/dir/stubs.csv", &rd, &n, err);
  check(rc == SHW_EINPUT && contains(err, "cannot open"), "stub file: a missing file is reported", "%s", err);
  remove(tmp);
}

/* Stubs in any order give the same solution; a graded structure is
** continuous at the steps (to the truncation). */
static void test_order_and_continuity(void)
{
  shw_stub st[SHW_PRESET_NSTUBS], sh[SHW_PRESET_NSTUBS];
  shw_plate p, q;
  shw_graded *g1 = NULL, *g2 = NULL;
  double R, T, d = 0.0, jump[2];
  int i, k, M0s[2] = {8, 32};
  shw_plate_preset(1, &p, st, NULL);
  for (i = 0; i < SHW_PRESET_NSTUBS; i++) sh[i] = st[(i * 37) % SHW_PRESET_NSTUBS];
  q = p;
  q.stubs = sh;
  solve_RT(&p, 130e3, 0, &R, &T, &g1);
  solve_RT(&q, 130e3, 0, &R, &T, &g2);
  for (i = 0; i < 50; i++) {
    double x2 = -0.05 + 0.025 * i;
    d = fmax(d, c_abs(cx_sub(field(g1, 0.001, x2), field(g2, 0.001, x2))));
  }
  check(d == 0.0, "stubs given in any order give the same solution", "max |difference| = %.1e", d);
  shw_graded_free(g1);
  shw_graded_free(g2);
  for (k = 0; k < 2; k++) {                   /* rms jump over the plate's cross-section */
    double X = st[30].x - 0.5 * st[30].w_up, e = 1e-9, s2 = 0.0;
    solve_RT(&p, 90e3, M0s[k], &R, &T, &g1);
    for (i = 0; i <= 200; i++) {
      double x1 = -0.0025 + 0.000025 * i, dd = c_abs(cx_sub(field(g1, x1, X - e), field(g1, x1, X + e)));
      s2 += dd * dd;
    }
    jump[k] = sqrt(s2 / 201);
    shw_graded_free(g1);
  }
  check(jump[1] < 0.5 * jump[0] && jump[1] < 0.02, "displacement is continuous at a step (weakly), more so as M0 grows",
        "rms jump over the plate at x2 = %.4f m: %.1e (M0 = 8), %.1e (M0 = 32)", st[30].x - 0.5 * st[30].w_up,
        jump[0], jump[1]);
}

static void run_graded_tests(void)
{
  graded_test_overlap();
  test_flat();
  test_energy();
  test_reciprocity();
  test_symmetry();
  test_kcolumns();
  test_periodic();
  graded_test_convergence();
  graded_test_sweep();
  test_input();
  test_order_and_continuity();
}
