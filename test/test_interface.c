/* SPDX-License-Identifier: MIT */
/*
** test_interface.c -- tests of Part 16b (interface states between two
** lattices; issue 25 part 2), #included by test_shwave.c after test_topo.c
** (it uses its zkt_dimer).
**
**   test_ifc_monotone    the theorem behind the count: across the dimer's
**                        gap 1 the eigenphases of W = U_A^H U_B (their sum)
**                        fall strictly at every one of 64 steps, U_A and U_B
**                        are unitary to 1e-10, and the sum jumps by 2 pi
**                        exactly once (one state)
**   test_ifc_plate       against a finite plate (graded, the per-face stub
**                        format, the same cosine-mode steps at the same
**                        truncation): n cells of one dimer cut then n of the
**                        other; the peak of |u| at the joint moves to the
**                        interface frequency as n grows, the distance falling
**                        like exp(-2 n l Im k)
**   test_ifc_supercell   against the corner-exact band solver of a general
**                        cell of n A + n B cells (Part 12b, an independent
**                        formulation): two bands in the bulk gap, their width
**                        falling like exp(-n l Im k), their k = 0 pair's
**                        mean within the interface state's error bar
**   test_ifc_edge        the corner-exact steps (Part 13b): the gap-1 state
**                        to 1e-9 between truncations 32 and 64, at the
**                        cosine-mode steps' M0 extrapolation
**   test_ifc_edge_plate  ... and a finite plate of 10 + 10 cells with
**                        corner-exact steps: the resonance below the state by
**                        the cosine-mode pair's tunnelling shift (0.98 Hz)
**   test_ifc_topology    the two dimer cuts: states exactly in the gaps whose
**                        S- or A-sector Zak sums differ (1, 3, 5), none in
**                        gap 4; B|A gives A|B's states (its mirror image);
**                        A|A and B|B have none
**   test_ifc_random      robustness (issue 25 part 3): 8 + 8 cells with
**                        every stub height off by a random 1%: the joint's
**                        resonance moves by far less than the gap's width / 10
**   test_ifc_field       the state's field: W's eigenvalue 1 at the state,
**                        both sides' mode amplitudes equal at the joint, |u|
**                        falling by exp(-l Im k) per cell, even in x1; the
**                        --field files and refusals
**   test_ifc_cli         interface --out: the CSV, the refusals (exit 2, the
**                        flag named, nothing written)
*/

/* The mirror image of a cell (x2 -> -x2). */
static shw_gcell ifc_mirror(shw_gcell g)
{
  int i;
  for (i = 0; i < g.nstubs; i++) g.stubs[i].x = -g.stubs[i].x;
  return g;
}

static void test_ifc_monotone(void)
{
  shw_gcell A = zkt_dimer(0.0015, 0.001, 0.0025), B = zkt_dimer(0.0035, 0.001, 0.0025);
  ifc_ctx x;
  char err[SHW_ERRLEN];
  const int NS = 64;
  double prev = 0.0, fall = HUGE_VAL, rise_max = 0.0, jumps = 0.0, lo = 131700.0, hi = 148600.0, dev = 0.0;
  int i, k, rc, bad = 0;
  rc = ifc_ctx_new(&A, &B, 16, 350e3, &x, err);
  for (i = 0; i <= NS && rc == SHW_OK; i++) {
    double f = lo + (hi - lo) * i / NS, P, D;
    if ((rc = ifc_eval(&x, f, &P, NULL, NULL, NULL, err)) != SHW_OK) break;
    for (k = 0; k < 2; k++) {  /* U^H U = I */
      const cx *U = k ? x.UB : x.UA;
      int n0 = x.n0, a, b, q;
      for (a = 0; a < n0; a++)
        for (b = 0; b < n0; b++) {
          cx g = cx_make(a == b ? -1.0 : 0.0, 0.0);
          for (q = 0; q < n0; q++) g = cx_add(g, cx_mul(cx_conj(U[q * n0 + a]), U[q * n0 + b]));
          dev = fmax(dev, cx_abs1(g));
        }
    }
    if (i > 0) {
      int n = ifc_count(prev, P, &D);
      rise_max = fmax(rise_max, D);
      fall = fmin(fall, D);
      if (n < 0) bad++;
      else jumps += n;
    }
    prev = P;
  }
  ifc_ctx_free(&x);
  check(rc == SHW_OK && bad == 0 && fall > 0.0 && rise_max < IFC_DMAX && jumps == 1.0 && dev < 1e-10,
        "interface: across the dimer's gap 1 the eigenphases of W^H rise strictly (W's fall), U unitary, one pass through 0",
        "%s smallest step rise %.3g rad, largest %.3g, passes %g, bad steps %d, |U^H U - I| %.2g", rc == SHW_OK ? "" : err, fall, rise_max,
        jumps, bad, dev);
}

/* Writes the per-face stub file of n cells of A then n of B (cells [j l, (j + 1) l], j = 0..2n-1). */
static int ifc_chain(const char *path, const shw_gcell *A, const shw_gcell *B, int n)
{
  FILE *f = fopen(path, "w");
  int j, i;
  if (!f) return 0;
  fprintf(f, "face,x_center_m,width_m,height_m\n");
  for (j = 0; j < 2 * n; j++) {
    const shw_gcell *g = j < n ? A : B;
    for (i = 0; i < g->nstubs; i++)
      fprintf(f, "%s,%.17g,%.17g,%.17g\n", g->stubs[i].face == SHW_FACE_UP ? "up" : "down", (j + 0.5) * g->l + g->stubs[i].x, g->stubs[i].w,
              g->stubs[i].d);
  }
  return fclose(f) == 0;
}

/* The frequency of the largest |u| at (0, x2) of plate p near fc: 41 points over fc -+ span, then golden sections to 1e-4 Hz. */
static int ifc_peak(const shw_plate *p, int M0, double x2, double fc, double span, double *fpk, double *upk, char *err)
{
  double f[41], u[41], x1 = 0.0, a, b, c, d, uc, ud;
  const double g = 0.5 * (sqrt(5.0) - 1.0);
  int i, best = 0, rc;
  for (i = 0; i < 41; i++) f[i] = fc - span + 2.0 * span * i / 40;
  if ((rc = shw_graded_sweep(p, M0, 41, f, 1, &x1, &x2, u, NULL, NULL, err)) != SHW_OK) return rc;
  for (i = 1; i < 41; i++) if (u[i] > u[best]) best = i;
  if (best == 0 || best == 40) return fail(err, SHW_ENUMERIC, "no peak inside %g -+ %g Hz", fc, span);
  a = f[best - 1]; b = f[best + 1];
  c = b - g * (b - a); d = a + g * (b - a);
  if ((rc = shw_graded_sweep(p, M0, 1, &c, 1, &x1, &x2, &uc, NULL, NULL, err)) != SHW_OK) return rc;
  if ((rc = shw_graded_sweep(p, M0, 1, &d, 1, &x1, &x2, &ud, NULL, NULL, err)) != SHW_OK) return rc;
  while (b - a > 1e-4) {
    if (uc > ud) { b = d; d = c; ud = uc; c = b - g * (b - a); rc = shw_graded_sweep(p, M0, 1, &c, 1, &x1, &x2, &uc, NULL, NULL, err); }
    else { a = c; c = d; uc = ud; d = a + g * (b - a); rc = shw_graded_sweep(p, M0, 1, &d, 1, &x1, &x2, &ud, NULL, NULL, err); }
    if (rc != SHW_OK) return rc;
  }
  *fpk = 0.5 * (a + b);
  *upk = fmax(uc, ud);
  return SHW_OK;
}

static void test_ifc_plate(void)
{
  shw_gcell A = zkt_dimer(0.0015, 0.001, 0.0025), B = zkt_dimer(0.0035, 0.001, 0.0025);
  shw_opts o = opts(12, 350e3, SHW_METHOD_COUNT);
  shw_istate *st = NULL;
  char err[SHW_ERRLEN];
  double fi = 0.0, kap = 0.0, dist[4] = {0, 0, 0, 0}, fp[4] = {0, 0, 0, 0}, up[4] = {0, 0, 0, 0};
  int ns = 0, rc, t, ok = 1;
  rc = shw_gcell_interface(&A, &B, &o, 16, 100e3, 150e3, &st, &ns, err);
  if (rc != SHW_OK || ns != 1) { check(0, "interface: the dimer's gap-1 state against a finite plate", "rc %d, %d states: %s", rc, ns, err); free(st); return; }
  fi = st[0].f; kap = st[0].decay_left;
  for (t = 0; t < 4 && ok; t++) {
    int n = 4 + 2 * t, nst = 0;
    shw_stub *stubs = NULL;
    shw_plate p;
    ok = ifc_chain("test_ifc_chain.csv", &A, &B, n) && shw_stubs_read_faces("test_ifc_chain.csv", &stubs, &nst, err) == SHW_OK;
    p.h = A.h; p.mu = A.mu; p.rho = A.rho; p.nstubs = nst; p.stubs = stubs;
    ok = ok && ifc_peak(&p, 32, n * A.l, fi, 1500.0, &fp[t], &up[t], err) == SHW_OK;
    dist[t] = fabs(fp[t] - fi);
    free(stubs);
  }
  remove("test_ifc_chain.csv");
  check(ok && dist[1] < dist[0] * exp(-4.0 * A.l * kap) && dist[2] < dist[1] * exp(-4.0 * A.l * kap) &&
            dist[3] < dist[2] * exp(-4.0 * A.l * kap) && dist[3] < 2.0 && dist[3] < st[0].err && fabs(up[3] / up[2] / exp(2.0 * A.l * kap) - 1.0) < 0.05,
        "interface: n + n cells of the two dimer cuts (graded, per-face stubs): the peak of |u| at the joint converges to the state, "
        "at least like exp(-2 n l Im k), and |u| grows like exp(n l Im k)",
        "state %.4f Hz (err %.2g, Im k %.4f /m); peaks at n = 4, 6, 8, 10: %.4f, %.4f, %.4f, %.4f Hz (distances %.4g, %.4g, %.4g, %.4g; "
        "exp(-4 l Im k) = %.3f), |u| %.2f, %.2f, %.2f, %.2f (exp(2 l Im k) = %.3f)",
        fi, st[0].err, kap, fp[0], fp[1], fp[2], fp[3], dist[0], dist[1], dist[2], dist[3], exp(-4.0 * A.l * kap), up[0], up[1], up[2], up[3],
        exp(2.0 * A.l * kap));
  free(st);
}

/* The corner-exact steps (Part 13b, M0 = SHW_GRADED_EDGE + n) against the
** cosine-mode ones (Part 13, M0^-2): the gap-1 state of the two dimer cuts
** at n = 32 (levels 32, 64) within 1e-9 between its truncations, at n = 16
** within its own error bar of that, and both within the cosine modes'
** Richardson extrapolation (4 f(64) - f(32)) / 3, which is good to about
** a third of its last step. */
static void test_ifc_edge(void)
{
  shw_gcell A = zkt_dimer(0.0015, 0.001, 0.0025), B = zkt_dimer(0.0035, 0.001, 0.0025);
  shw_opts o = opts(12, 350e3, SHW_METHOD_COUNT);
  shw_istate *s[4] = {NULL, NULL, NULL, NULL};
  int M0[4] = {16, 32, SHW_GRADED_EDGE + 16, SHW_GRADED_EDGE + 32}, ns[4] = {0, 0, 0, 0}, t, ok = 1;
  double f[4] = {0, 0, 0, 0}, e[4] = {0, 0, 0, 0}, fx = 0.0, step = 0.0, d64 = 0.0;
  char err[SHW_ERRLEN] = "";
  for (t = 0; t < 4 && ok; t++) {
    ok = shw_gcell_interface(&A, &B, &o, M0[t], 130e3, 150e3, &s[t], &ns[t], err) == SHW_OK && ns[t] == 1;
    if (ok) { f[t] = s[t][0].f; e[t] = s[t][0].err; }
  }
  if (ok) {
    step = f[1] - f[0];                        /* f(64) - f(32) of the cosine modes (each run's f is its 2 M0 value) */
    fx = f[1] + step / 3.0;                    /* (4 f(64) - f(32)) / 3 */
    d64 = e[3] - 1e-10 * f[3];                 /* |f(64) - f(32)| of the corner-exact steps (err less IFC_RTOL f) */
  }
  check(ok && d64 < 1e-9 * f[3] && fabs(f[2] - f[3]) < e[2] && fabs(f[3] - fx) < fabs(step) / 3.0 && fabs(f[3] - fx) < e[1] &&
            e[3] < 1e-3 * e[1],
        "interface, corner-exact steps: the dimer's gap-1 state to 1e-9 between truncations 32 and 64, inside the 16 -> 32 error bar, "
        "and at the cosine-mode steps' M0 extrapolation",
        "%s corner-exact %.6f (err %.3g), %.6f (err %.3g; |f(64) - f(32)| / f = %.2g); cosine modes %.4f, %.4f (err %.3g, %.3g), "
        "extrapolated %.4f (step / 3 = %.3g)", ok ? "" : err, f[2], e[2], f[3], e[3], f[3] > 0 ? d64 / f[3] : -1.0, f[0], f[1], e[0], e[1], fx,
        fabs(step) / 3.0);
  for (t = 0; t < 4; t++) free(s[t]);
}

/* The finite plate of 10 + 10 cells with corner-exact steps (graded's
** default, SHW_GRADED_EDGE + 32) against the corner-exact state: the
** resonance sits below the state by the same tunnelling shift as the
** cosine-mode plate's below the cosine-mode state (physics, not truncation). */
static void test_ifc_edge_plate(void)
{
  shw_gcell A = zkt_dimer(0.0015, 0.001, 0.0025), B = zkt_dimer(0.0035, 0.001, 0.0025);
  shw_opts o = opts(12, 350e3, SHW_METHOD_COUNT);
  shw_istate *se = NULL, *sp = NULL;
  shw_stub *stubs = NULL;
  shw_plate p;
  char err[SHW_ERRLEN] = "";
  double fe = 0.0, fp = 0.0, pe = 0.0, pp = 0.0, ue = 0.0, up = 0.0;
  int ne = 0, np = 0, nst = 0, ok;
  ok = shw_gcell_interface(&A, &B, &o, SHW_GRADED_EDGE + 16, 130e3, 150e3, &se, &ne, err) == SHW_OK && ne == 1 &&
       shw_gcell_interface(&A, &B, &o, 16, 130e3, 150e3, &sp, &np, err) == SHW_OK && np == 1;
  ok = ok && ifc_chain("test_ifc_chain.csv", &A, &B, 10) && shw_stubs_read_faces("test_ifc_chain.csv", &stubs, &nst, err) == SHW_OK;
  remove("test_ifc_chain.csv");
  if (ok) {
    fe = se[0].f; fp = sp[0].f;
    p.h = A.h; p.mu = A.mu; p.rho = A.rho; p.nstubs = nst; p.stubs = stubs;
    ok = ifc_peak(&p, SHW_GRADED_EDGE + 32, 10 * A.l, fe, 1500.0, &pe, &ue, err) == SHW_OK &&
         ifc_peak(&p, 32, 10 * A.l, fp, 1500.0, &pp, &up, err) == SHW_OK;
  }
  check(ok && fabs(pe - fe) < 2.0 && fabs((pe - fe) - (pp - fp)) < 0.05 && fabs(pe - fe) < se[0].err + 1.0,
        "interface, corner-exact steps against a finite plate of 10 + 10 cells with corner-exact steps: the same tunnelling shift as the "
        "cosine-mode pair",
        "%s state %.4f Hz, peak %.4f (shift %.4f); cosine modes: state %.4f, peak %.4f (shift %.4f)", ok ? "" : err, fe, pe, pe - fe, fp, pp,
        pp - fp);
  free(stubs); free(se); free(sp);
}

/* A general cell of n cells of A then n of B (period 2 n l, centred). */
static shw_gcell ifc_super(const shw_gcell *A, const shw_gcell *B, int n)
{
  shw_gcell g = *A;
  int j, i;
  g.l = 2 * n * A->l;
  g.nstubs = 0;
  for (j = 0; j < 2 * n; j++) {
    const shw_gcell *c = j < n ? A : B;
    for (i = 0; i < c->nstubs; i++) {
      g.stubs[g.nstubs] = c->stubs[i];
      g.stubs[g.nstubs++].x = (j + 0.5) * A->l - 0.5 * g.l + c->stubs[i].x;
    }
  }
  return g;
}

static void test_ifc_supercell(void)
{
  shw_gcell A = zkt_dimer(0.0012, 0.002, 0.004), B = zkt_dimer(0.0038, 0.002, 0.004), S;
  shw_opts o = opts(12, 200e3, SHW_METHOD_COUNT), oe;
  shw_istate *st = NULL;
  char err[SHW_ERRLEN];
  double width[3] = {0, 0, 0}, mean[3] = {0, 0, 0}, lo, hi, fr[4];
  int ns = 0, rc, t, K, ok = 1, cnt[3][2];
  rc = shw_gcell_interface(&A, &B, &o, 16, 0.0, 200e3, &st, &ns, err);
  if (rc != SHW_OK || ns != 1) { check(0, "interface: a supercell of the two cuts", "rc %d, %d states: %s", rc, ns, err); free(st); return; }
  lo = st[0].gap_lo; hi = st[0].gap_hi;
  shw_opts_default(&oe);
  oe.basis = SHW_BASIS_EDGE; oe.nedge = 4; oe.fmax = hi;  /* nedge 4: these roots to 3e-9 of nedge 8 */
  for (t = 0; t < 3 && ok; t++) {
    double wlo = HUGE_VAL, whi = 0.0;
    S = ifc_super(&A, &B, 3 + t);
    for (K = 0; K < 2 && ok; K++) {
      shw_root *r = NULL;
      int nr = 0, i;
      ok = shw_gcell_roots(&S, K, &oe, &r, &nr, NULL, err) == SHW_OK;
      cnt[t][K] = 0;
      for (i = 0; ok && i < nr; i++)
        if (r[i].f > lo) {
          if (cnt[t][K] < 2) fr[2 * K + cnt[t][K]] = r[i].f;
          cnt[t][K]++;
          wlo = fmin(wlo, r[i].f); whi = fmax(whi, r[i].f);
        }
      ok = ok && cnt[t][K] == 2;
      shw_free(r);
    }
    width[t] = whi - wlo;
    mean[t] = 0.5 * (fr[0] + fr[1]);
  }
  check(ok && width[1] < width[0] * exp(-0.8 * A.l * st[0].decay_left) && width[2] < width[1] * exp(-0.8 * A.l * st[0].decay_left) &&
            width[2] < 0.1 * (hi - lo) && fabs(mean[2] - st[0].f) < st[0].err && fabs(mean[1] - st[0].f) < st[0].err,
        "interface: n + n cells as one general cell (corner-exact band solver): two bands in the bulk gap, flat like exp(-n l Im k), at the state",
        "%s state %.4f Hz (err %.3g, Im k %.4f /m, gap %.0f-%.0f Hz); n = 3, 4, 5: %d, %d, %d bands in the gap at k = 0 and %d, %d, %d at pi/L, "
        "widths %.1f, %.1f, %.1f Hz (exp(-l Im k) = %.3f), k = 0 means %.4f, %.4f, %.4f Hz", ok ? "" : err, st[0].f, st[0].err, st[0].decay_left,
        lo, hi, cnt[0][0], cnt[1][0], cnt[2][0], cnt[0][1], cnt[1][1], cnt[2][1], width[0], width[1], width[2], exp(-A.l * st[0].decay_left),
        mean[0], mean[1], mean[2]);
  free(st);
}

/* The gaps (between bands g and g + 1) of the states in st. */
static int ifc_has_gap(const shw_istate *st, int n, int g)
{
  int i, c = 0;
  for (i = 0; i < n; i++) c += st[i].gap == g;
  return c;
}

static void test_ifc_topology(void)
{
  shw_gcell A = zkt_dimer(0.0015, 0.001, 0.0025), B = zkt_dimer(0.0035, 0.001, 0.0025), Am = ifc_mirror(A), Bm = ifc_mirror(B);
  shw_opts o = opts(12, 350e3, SHW_METHOD_COUNT), oz = opts(6, 500e3, SHW_METHOD_COUNT);
  shw_istate *ab = NULL, *ba = NULL, *aa = NULL, *bb = NULL;
  shw_zak *za = NULL, *zb = NULL;
  char err[SHW_ERRLEN];
  int nab = 0, nba = 0, naa = -1, nbb = -1, rc, i, g, agree = 1, ngap = 0;
  double dmax = 0.0;
  rc = shw_gcell_interface(&A, &B, &o, 16, 0.0, 340e3, &ab, &nab, err);
  if (rc == SHW_OK) rc = shw_gcell_interface(&Bm, &Am, &o, 16, 0.0, 340e3, &ba, &nba, err);  /* the mirror image of A|B */
  if (rc == SHW_OK) rc = shw_gcell_interface(&A, &A, &o, 16, 0.0, 340e3, &aa, &naa, err);
  if (rc == SHW_OK) rc = shw_gcell_interface(&B, &B, &o, 16, 0.0, 340e3, &bb, &nbb, err);
  if (rc == SHW_OK) rc = shw_gcell_zak(&A, &oz, 6, 0, &za, err);
  if (rc == SHW_OK) rc = shw_gcell_zak(&B, &oz, 6, 0, &zb, err);
  if (rc != SHW_OK) { check(0, "interface: topology of the two dimer cuts", "%s", err); goto out; }
  for (g = 0; g < za->ngaps && g < zb->ngaps; g++) {  /* a state exactly where a sector's sums differ (mod 2) */
    const shw_zak_gap *a = &za->gap[g], *b = &zb->gap[g];
    int differ = zk_dist(a->sum_S_over_pi, b->sum_S_over_pi) > 0.5 || zk_dist(a->sum_A_over_pi, b->sum_A_over_pi) > 0.5;
    if (a->hi > 340e3) continue;
    ngap++;
    if (ifc_has_gap(ab, nab, a->gap) != differ) agree = 0;
    printf("# gap %d (%.0f-%.0f Hz): S sums %g, %g; A sums %g, %g; states %d\n", a->gap, a->lo, a->hi, a->sum_S_over_pi, b->sum_S_over_pi,
           a->sum_A_over_pi, b->sum_A_over_pi, ifc_has_gap(ab, nab, a->gap));
  }
  for (i = 0; i < nab && i < nba; i++) dmax = fmax(dmax, fabs(ab[i].f - ba[i].f) / ab[i].f);
  check(agree && ngap == 4 && nab == 3 && ifc_has_gap(ab, nab, 1) == 1 && ifc_has_gap(ab, nab, 3) == 1 && ifc_has_gap(ab, nab, 5) == 1 &&
            nba == nab && dmax < 1e-9 && naa == 0 && nbb == 0,
        "interface: the two dimer cuts hold one state in each gap whose S- or A-sector Zak sums differ (1, 3, 5), none in gap 4; "
        "the mirror image B|A the same; A|A and B|B none",
        "%d states in %d gaps (%.4f, %.4f, %.4f kHz); mirror image %d states, largest difference %.2g; A|A %d, B|B %d", nab, ngap,
        nab > 0 ? ab[0].f / 1e3 : 0.0, nab > 1 ? ab[1].f / 1e3 : 0.0, nab > 2 ? ab[2].f / 1e3 : 0.0, nba, dmax, naa, nbb);
out:
  free(ab); free(ba); free(aa); free(bb);
  shw_zak_free(za); shw_zak_free(zb);
}

static void test_ifc_cli(void)
{
  int rc, bad = 0;
  double f = 0.0, e = 0.0, lo = 0.0, hi = 0.0, dl = 0.0, dr = 0.0;
  FILE *fp;
  char line[512];
  rc = run("interface --left data/cells/dimer.csv --right data/cells/dimer_far.csv --fmin 130e3 --fmax 150e3 --quiet --out test_ifc.csv",
           "test_stdout.txt", "test_stderr.txt");
  if ((fp = fopen("test_ifc.csv", "r")) != NULL) {
    if (!fgets(line, sizeof line, fp) || strcmp(line, "f_Hz,err_Hz,gap_lower_Hz,gap_upper_Hz,decay_left_per_m,decay_right_per_m\n") != 0) bad = 1;
    if (!fgets(line, sizeof line, fp) || sscanf(line, "%lf,%lf,%lf,%lf,%lf,%lf", &f, &e, &lo, &hi, &dl, &dr) != 6) bad = 1;
    if (fgets(line, sizeof line, fp)) bad = 1;
    fclose(fp);
  } else bad = 1;
  check(rc == 0 && !bad && file_size("test_stdout.txt") == 0 && fabs(f - 138917.81) < 0.01 && e > 0.0 && e < 1.0 && lo < f && f < hi &&
            fabs(dl - 20.51) < 0.01 && dr == dl,
        "interface --out: CSV f_Hz,err_Hz,gap_lower_Hz,gap_upper_Hz,decay_left_per_m,decay_right_per_m, the dimer's gap-1 state",
        "exit %d, %.4f Hz (err %g) in %.0f-%.0f Hz, decay %g, %g /m", rc, f, e, lo, hi, dl, dr);
  remove("test_ifc.csv");
  rc = run("interface --left data/cells/dimer.csv --out test_ifc.csv", "test_stdout.txt", "test_stderr.txt");
  check(rc == 2 && file_size("test_ifc.csv") < 0 && file_contains("test_stderr.txt", "--right") && file_size("test_stdout.txt") == 0,
        "interface without --right: exit 2 naming it, nothing written", "exit %d", rc);
  rc = run("interface --left data/cells/irregular.csv --right data/cells/dimer.csv --out test_ifc.csv", "test_stdout.txt", "test_stderr.txt");
  check(rc == 2 && file_size("test_ifc.csv") < 0 && file_contains("test_stderr.txt", "--left: stub 1") && file_contains("test_stderr.txt", "own material"),
        "interface --left with a stub of its own material: exit 2 naming --left, nothing written", "exit %d", rc);
  rc = run("interface --left data/cells/dimer.csv --right test_no_such_cell.csv --out test_ifc.csv", "test_stdout.txt", "test_stderr.txt");
  check(rc == 2 && file_size("test_ifc.csv") < 0 && file_contains("test_stderr.txt", "--right"),
        "interface --right with a missing file: exit 2 naming --right, nothing written", "exit %d", rc);
  rc = run("interface --left data/cells/dimer.csv --right data/cells/dimer_far.csv --fmin 200e3 --fmax 150e3 --out test_ifc.csv", "test_stdout.txt",
           "test_stderr.txt");
  check(rc == 2 && file_size("test_ifc.csv") < 0 && file_contains("test_stderr.txt", "--fmin"),
        "interface --fmin above --fmax: exit 2 naming --fmin, nothing written", "exit %d", rc);
  remove("test_ifc.csv"); remove("test_stdout.txt"); remove("test_stderr.txt");
}

/* Robustness (issue 25 part 3): 8 + 8 dimer cells with every stub height
** off by a random 1% (uniform in -+1%, the same for the up and down stub at
** one x, so the plate stays symmetric in x1; three draws of a fixed generator):
** the joint's resonance moves by much less than the gap's width / 10. */
static void test_ifc_random(void)
{
  shw_gcell A = zkt_dimer(0.0015, 0.001, 0.0025), B = zkt_dimer(0.0035, 0.001, 0.0025);
  char err[SHW_ERRLEN];
  double f0 = 0.0, u0 = 0.0, worst = 0.0, umin = HUGE_VAL, width = 0.0, fac[2] = {1.0, 1.0};
  unsigned long seed = 12345;
  int draw, ok = 1, i;
  shw_opts o = opts(12, 150e3, SHW_METHOD_COUNT);
  shw_istate *st = NULL;
  int ns = 0;
  ok = shw_gcell_interface(&A, &B, &o, 16, 100e3, 150e3, &st, &ns, err) == SHW_OK && ns == 1;
  if (ok) width = st[0].gap_hi - st[0].gap_lo;
  for (draw = 0; draw <= 3 && ok; draw++) {  /* draw 0: the exact heights */
    int nst = 0;
    shw_stub *stubs = NULL;
    shw_plate p;
    double f = 0.0, u = 0.0;
    ok = ifc_chain("test_ifc_chain.csv", &A, &B, 8) && shw_stubs_read_faces("test_ifc_chain.csv", &stubs, &nst, err) == SHW_OK;
    for (i = 0; ok && draw > 0 && i < nst; i++) {  /* rows of a cell: up -x, up +x, down -x, down +x; the up and down stub at one x share r */
      double r;
      if (i % 4 < 2) {
        seed = seed * 1103515245UL + 12345UL;
        fac[i % 2] = 1.0 + 0.02 * ((double)((seed >> 16) & 0x7fff) / 32767.0 - 0.5);
      }
      r = fac[i % 2];
      stubs[i].d_up *= r; stubs[i].d_down *= r;
    }
    p.h = A.h; p.mu = A.mu; p.rho = A.rho; p.nstubs = nst; p.stubs = stubs;
    ok = ok && ifc_peak(&p, 32, 8 * A.l, ns ? st[0].f : 0.0, 1500.0, &f, &u, err) == SHW_OK;
    if (draw == 0) { f0 = f; u0 = u; }
    else { worst = fmax(worst, fabs(f - f0)); umin = fmin(umin, u); }
    free(stubs);
  }
  remove("test_ifc_chain.csv");
  check(ok && worst < 0.1 * width && worst < 0.01 * width && umin > 0.5 * u0,
        "interface: 8 + 8 dimer cells with 1% random stub heights keep the joint's resonance within 1% of the gap's width",
        "%s exact %.2f Hz (|u| %.2f); three random draws: largest shift %.1f Hz, gap width %.0f Hz (/10: %.0f Hz), smallest peak |u| %.2f",
        ok ? "" : err, f0, u0, worst, width, 0.1 * width, umin);
  free(st);
}

/* The state's field (interface --field): W's eigenvector at the listed
** state is 1 to 1e-9; carried into each side it gives the same amplitudes
** (a; b) of every mode at the joint (displacement and traction continuous);
** far from the joint |u| falls by exp(-l Im k) per cell on both sides; the
** gap-1 state is even in x1. */
static void test_ifc_field(void)
{
  shw_gcell A = zkt_dimer(0.0015, 0.001, 0.0025), B = zkt_dimer(0.0035, 0.001, 0.0025);
  shw_opts o = opts(12, 150e3, SHW_METHOD_COUNT);
  shw_istate *st = NULL;
  char err[SHW_ERRLEN];
  enum { NC = 20, NX = 21 };
  double re[(2 * NC + 1) * NX], im[(2 * NC + 1) * NX], res = 1.0, P, ratio[2] = {0, 0}, sym = 0.0, jump = HUGE_VAL, big = 0.0;
  int ns = 0, rc, i, k, n0;
  ifc_ctx x;
  cx *v = NULL, *pv = NULL, *yA = NULL, *yB = NULL;
  rc = shw_gcell_interface(&A, &B, &o, 16, 100e3, 150e3, &st, &ns, err);
  if (rc == SHW_OK && ns == 1) rc = shw_gcell_interface_field(&A, &B, 32, st[0].f, NC, NX, re, im, &res, err);
  for (k = 0; rc == SHW_OK && k < 2; k++) {  /* the largest |u| at boundaries 15 and 16 cells from the joint */
    double m15 = 0.0, m16 = 0.0;
    int r15 = k ? NC + 15 : NC - 15, r16 = k ? NC + 16 : NC - 16;
    for (i = 0; i < NX; i++) { m15 = fmax(m15, hypot(re[r15 * NX + i], im[r15 * NX + i])); m16 = fmax(m16, hypot(re[r16 * NX + i], im[r16 * NX + i])); }
    ratio[k] = m16 / m15;
  }
  for (i = 0; rc == SHW_OK && i < (2 * NC + 1) * NX; i++) {  /* even in x1 */
    int row = i / NX, col = i % NX, mir = row * NX + (NX - 1 - col);
    sym = fmax(sym, hypot(re[i] - re[mir], im[i] - im[mir]));
  }
  if (rc == SHW_OK && (rc = ifc_ctx_new(&A, &B, 32, st[0].f, &x, err)) == SHW_OK) {  /* the two sides' amplitudes at the joint */
    n0 = x.n0;
    v = malloc(sizeof(cx) * n0); pv = malloc(sizeof(cx) * n0); yA = malloc(sizeof(cx) * n0); yB = malloc(sizeof(cx) * n0);
    rc = ifc_eval(&x, st[0].f, &P, NULL, NULL, NULL, err);
    if (rc == SHW_OK) {
      int best = 0;
      for (k = 1; k < n0; k++) if (hypot(x.ew[k].re - 1, x.ew[k].im) < hypot(x.ew[best].re - 1, x.ew[best].im)) best = k;
      cb_eigvec(n0, x.W, x.Zw, best, v, pv);
      rc = ifc_wave(&x.a, x.s, pv, yA, x.P, x.piv, err);
      if (rc == SHW_OK) rc = ifc_wave(&x.b, x.s, pv, yB, x.P, x.piv, err);
    }
    for (i = 0, jump = 0.0; rc == SHW_OK && i < 2 * n0; i++) {
      cx xa = cx_make(0, 0), xb = cx_make(0, 0);
      for (k = 0; k < n0; k++) { xa = cx_add(xa, cx_mul(x.a.Z[i * 2 * n0 + k], yA[k])); xb = cx_add(xb, cx_mul(x.b.Z[i * 2 * n0 + k], yB[k])); }
      jump = fmax(jump, hypot(xa.re - xb.re, xa.im - xb.im));
      big = fmax(big, hypot(xb.re, xb.im));
    }
    free(v); free(pv); free(yA); free(yB);
    ifc_ctx_free(&x);
  }
  check(rc == SHW_OK && ns == 1 && res < 1e-9 && jump < 1e-8 * big && fabs(ratio[0] / exp(-A.l * st[0].decay_left) - 1) < 1e-6 &&
            fabs(ratio[1] / exp(-A.l * st[0].decay_right) - 1) < 1e-6 && sym < 1e-9,
        "interface --field: W's eigenvalue 1 at the state, the same mode amplitudes from both sides at the joint, |u| falling by exp(-l Im k) per cell, even in x1",
        "%s |1 - w| %.2g, |x_A - x_B| / |x_B| %.2g; per cell 15 -> 16: left %.9f, right %.9f, exp(-l Im k) %.9f; |u(x1) - u(-x1)| %.2g", rc == SHW_OK ? "" : err,
        res, big > 0 ? jump / big : -1.0, ratio[0], ratio[1], ns ? exp(-A.l * st[0].decay_left) : 0.0, sym);
  free(st);
  rc = run("interface --left data/cells/dimer.csv --right data/cells/dimer_far.csv --field 138917.811073 --csv test_ifc_f.csv --svg test_ifc_f.svg "
           "--vtk test_ifc_f.vtk", "test_stdout.txt", "test_stderr.txt");
  check(rc == 0 && file_lines("test_ifc_f.csv") == 1 + 41 * 21 && file_contains("test_ifc_f.csv", "x1_m,x2_m,re_u,im_u,abs_u\n") &&
            file_contains("test_ifc_f.svg", "<svg") && file_contains("test_ifc_f.vtk", "UNSTRUCTURED_GRID\nPOINTS 861 double") &&
            file_size("test_stdout.txt") == 0,
        "interface --field --csv --svg --vtk: the state's field at 41 cell boundaries, 21 points across", "exit %d, %d lines", rc,
        file_lines("test_ifc_f.csv"));
  remove("test_ifc_f.csv"); remove("test_ifc_f.svg"); remove("test_ifc_f.vtk");
  rc = run("interface --left data/cells/dimer.csv --right data/cells/dimer_far.csv --field 100e3 --csv test_ifc_f.csv", "test_stdout.txt", "test_stderr.txt");
  check(rc == 2 && file_size("test_ifc_f.csv") < 0 && file_contains("test_stderr.txt", "--field"),
        "interface --field outside every common gap: exit 2 naming --field, nothing written", "exit %d", rc);
  rc = run("interface --left data/cells/dimer.csv --right data/cells/dimer_far.csv --csv test_ifc_f.csv", "test_stdout.txt", "test_stderr.txt");
  check(rc == 2 && file_size("test_ifc_f.csv") < 0 && file_contains("test_stderr.txt", "--field"),
        "interface --csv without --field: exit 2 naming --field, nothing written", "exit %d", rc);
  remove("test_ifc_f.csv"); remove("test_stdout.txt"); remove("test_stderr.txt");
}

static void run_interface_tests(void)
{
  test_ifc_monotone();
  test_ifc_plate();
  test_ifc_edge();
  test_ifc_edge_plate();
  test_ifc_supercell();
  test_ifc_topology();
  test_ifc_random();
  test_ifc_field();
  test_ifc_cli();
}
