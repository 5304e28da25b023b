/* SPDX-License-Identifier: MIT */
/*
** test_topo.c -- tests of Part 16 (topology: Zak phases; issue 25),
** #included by test_shwave.c.
**
**   test_zak_overlap     the closed-form overlaps (Z4), (Z7), (Z8) against a
**                        brute-force 2-D quadrature of the modes' fields
**                        (shw_mode_eval's own series), the time-reversed
**                        and the mirrored tabs included; the x1 quadrature
**                        unchanged when its nodes are doubled
**   test_zak_mirror      the paper's cells: every isolated band's Zak phase
**                        is 0 or 1 to 1e-10, and e^{i pi zak} equals the
**                        product of the mode's parities (Z6) at k = 0 and
**                        k = pi/l; a gap's sum equals the product over the
**                        bands below it; the same integers at N = 3, 6, 10
**   test_zak_shift       the origin moved by delta: every Zak phase moves
**                        by 2 delta / l exactly, at any k grid (the closing
**                        link e^{-iGx2} and the order shift s of (Z4)), and
**                        no phase depends on the modes' gauge
**   test_zak_touch       the flat plate: its folded SH0 bands touch at the
**                        zone's edges, so none has a Zak phase
**   test_zak_ssh         general cells: one dimer chain cut in two places
**                        (stubs at +-a, at +-(l/2 - a)): the same bands, every
**                        isolated band's Zak phase differs by 1 and a gap's
**                        sum by its index mod 2 (the SSH pair); the paper's
**                        cell as a general cell gives shw_cell_zak's phases
**   test_zak_general     a cell without any mirror (three stubs, steel and
**                        epoxy): converged in k (Richardson) to 1e-8, and
**                        the same chain with every stub moved by delta (an
**                        independent computation) gives phases moved by
**                        2 delta / l; a glide cell's stuck pairs touch, and
**                        its C2 symmetry keeps the gap sums 0 or 1
**   test_zak_plate       bulk-boundary correspondence on a finite plate: the
**                        two dimer cuts differ in gap 1's S-sector sum, and
**                        n cells of one then n of the other (graded
**                        --stubs) tunnel through gap 1 at one frequency with
**                        |u| at the joint rising with n (a state localised
**                        there) and a frequency converging with n; the
**                        uniform chain has no such peak
**   test_zak_cli         zak --out: the two tables, the notes, bad input
*/

/* <a|b> of the phase-normalised modes a, b at Bloch k_a, k_b with the
** factor e^{i q x2} (q = k_a - k_b - s G), b conjugated if conjb (the
** bilinear form int rho conj(psi_a) conj(psi_b)), by brute force: a tensor
** Gauss-Legendre grid of nx1 x nx2 nodes over the plate and over each stub,
** evaluating shw_mode_eval's series (mode_eval_region). */
static cx zkt_brute(const shw_mode *a, const shw_mode *b, double q, int conjb, int nx1, int nx2)
{
  const shw_cell *c = &a->c;
  double *x1 = malloc(sizeof(double) * nx1), *w1 = malloc(sizeof(double) * nx1);
  double *x2 = malloc(sizeof(double) * nx2), *w2 = malloc(sizeof(double) * nx2);
  cx sum = cx_make(0, 0);
  int reg, i, j;
  for (reg = 0; reg < 3; reg++) {
    double lo1, L1, lo2, L2;
    if (reg == 0) { lo1 = -c->h; L1 = 2 * c->h; lo2 = -0.5 * c->l; L2 = c->l; }
    else if (reg == 1) { if (!a->up) continue; lo1 = c->h; L1 = c->d_up; lo2 = -0.5 * c->w_up; L2 = c->w_up; }
    else { if (!a->dn) continue; lo1 = -c->h - c->d_down; L1 = c->d_down; lo2 = -0.5 * c->w_down; L2 = c->w_down; }
    zk_gauss(nx1, L1, x1, w1);
    zk_gauss(nx2, L2, x2, w2);
    for (i = 0; i < nx1; i++)
      for (j = 0; j < nx2; j++) {
        double ar, ai, br, bi, X1 = lo1 + x1[i], X2 = lo2 + x2[j];
        cx ua, ub, e = cx_make(cos(q * X2), sin(q * X2));
        mode_eval_region(a, reg, X1, X2, &ar, &ai);
        mode_eval_region(b, reg, X1, X2, &br, &bi);
        ua = cx_make(ar, ai); ub = cx_make(br, conjb ? -bi : bi);
        sum = cx_add(sum, cx_scale(cx_mul(e, cx_mul(cx_conj(ua), ub)), w1[i] * w2[j] * c->rho));
      }
  }
  free(x1); free(w1); free(x2); free(w2);
  return sum;
}

static void test_zak_overlap(void)
{
  shw_cell c = cell_unequal();  /* unequal stubs: no x1 symmetry, both stub types present */
  shw_opts o = opts(4, 500e3, SHW_METHOD_COUNT);
  shw_gcell gc;
  zk_geo G, G2;
  shw_mode *ma = NULL, *mb = NULL, *mz = NULL;
  zk_tab ta, tb, tz, tc, tm, ta2, tb2;
  char err[SHW_ERRLEN];
  double worst = 0.0, worstq = 0.0, q;
  cx *X = malloc(sizeof(cx) * 2 * 5 * 5), d, bf, ph;
  int rc;
  shw_gcell_from_cell(&c, &gc);
  rc = zk_geo_init(&G, &gc, o.N, o.N + 1, o.fmax, 1.0, err);
  rc |= zk_geo_init(&G2, &gc, o.N, o.N + 1, o.fmax, 2.0, err);
  rc |= shw_mode_new(&c, 0.30, &o, 3, &ma, err);
  rc |= shw_mode_new(&c, 0.36, &o, 3, &mb, err);
  rc |= shw_mode_new(&c, 1.0, &o, 2, &mz, err);
  if (rc != SHW_OK || !X) { check(0, "zak: overlaps against brute force", "setup failed: %s", err); free(X); return; }
  (void)zk_tab_from_mode(&G, ma, &ta, err); (void)zk_tab_from_mode(&G, mb, &tb, err); (void)zk_tab_from_mode(&G, mz, &tz, err);
  (void)zk_tab_from_mode(&G2, ma, &ta2, err); (void)zk_tab_from_mode(&G2, mb, &tb2, err);
  /* a neighbour link: q = k_a - k_b; the tabs carry no normalisation phase, shw_mode_eval does */
  zk_link(&G, &ta, &tb, 1, X, &d);
  (void)zk_shift(&G, &ta, &tb, &q);
  bf = zkt_brute(ma, mb, q, 0, 48, 160);
  ph = cx_mul(cx_conj(ma->phase), mb->phase);
  d = cx_mul(d, ph);
  worst = fmax(worst, cx_abs(cx_sub(d, bf)) / cx_abs(bf));
  {  /* the same with doubled x1 nodes */
    cx d2;
    zk_link(&G2, &ta2, &tb2, 1, X, &d2);
    d2 = cx_mul(d2, ph);
    worstq = cx_abs(cx_sub(d2, d)) / cx_abs(d);
  }
  /* the closing link <u_M | e^{-iGx2} conj(u_M)> = int rho conj(psi)^2: brute force of the bilinear form */
  (void)zk_tab_turn(&G, &tz, 1, &tc, err);
  zk_link(&G, &tz, &tc, 1, X, &d);
  bf = zkt_brute(mz, mz, 0.0, 1, 48, 160);
  worst = fmax(worst, cx_abs(cx_sub(cx_mul(d, cx_mul(cx_conj(mz->phase), cx_conj(mz->phase))), bf)) / cx_abs(bf));
  /* the mirror: |<psi | psi(x1, -x2)>| = <psi|psi> for a nondegenerate mode at the zone edge (a mirror cell) */
  (void)zk_tab_turn(&G, &tz, 0, &tm, err);
  {
    cx nn, pp;
    zk_link(&G, &tz, &tz, 1, X, &nn);
    zk_link(&G, &tz, &tm, 1, X, &pp);
    bf = zkt_brute(mz, mz, 0.0, 0, 48, 160);
    worst = fmax(worst, fabs(nn.re * cx_abs(mz->phase) * cx_abs(mz->phase) - bf.re) / bf.re);
    check(fabs(fabs(pp.re) / nn.re - 1.0) < 1e-3 && fabs(pp.im) < 1e-12 * nn.re,
          "zak: the mirror overlap (Z6) of a zone-edge mode is real and +-1 (N = 4: the orders -N..N at k = pi/l are not mirror-closed)",
          "p = %.6f %+.1e i", pp.re / nn.re, pp.im / nn.re);
  }
  check(worst < 1e-9, "zak: closed-form overlaps (Z4, Z7, Z8) against a brute-force 2-D quadrature of the modes' fields",
        "largest relative difference %.2e (neighbour link, closing bilinear link, norm)", worst);
  check(worstq < 1e-13, "zak: the x1 quadrature of the overlaps is converged (nodes doubled)", "relative change %.2e", worstq);
  zk_tab_free(&ta); zk_tab_free(&tb); zk_tab_free(&tz); zk_tab_free(&tc); zk_tab_free(&tm); zk_tab_free(&ta2); zk_tab_free(&tb2);
  shw_mode_free(ma); shw_mode_free(mb); shw_mode_free(mz);
  zk_geo_free(&G); zk_geo_free(&G2);
  free(X);
}

/* The Zak phases of cell c (6 bands) and their parity rule: the number of
** isolated bands checked into *nchk, the worst distance from an integer
** into *dq, the number of parity-rule failures returned. */
static int zkt_rule(const shw_cell *c, int N, int *nchk, double *dq, int *ints, char *err)
{
  shw_opts o = opts(N, 500e3, SHW_METHOD_COUNT);
  shw_zak *Z = NULL;
  int b, i, bad = 0, prod = 1;
  *nchk = 0;
  *dq = 0.0;
  if (ints) for (i = 0; i < 13; i++) ints[i] = -2;  /* bands and gaps the cell does not have: compared as -2 */
  if (shw_cell_zak(c, &o, 6, 0, &Z, err) != SHW_OK) return -1;
  for (b = 0; b < Z->nbands; b++) {
    const shw_zak_band *B = &Z->band[b];
    int p = (B->parity0 == '-' ? -1 : 1) * (B->parity1 == '-' ? -1 : 1), zi = (int)floor(B->zak_over_pi + 0.5) % 2;
    if (!B->parity0 || !B->parity1) bad++;
    if (ints) ints[b] = B->status == SHW_ZAK_ISOLATED ? zi : -1;
    if (B->status != SHW_ZAK_ISOLATED) continue;
    (*nchk)++;
    *dq = fmax(*dq, zk_dist(B->zak_over_pi, zi));
    if ((zi ? -1 : 1) != p) bad++;
  }
  for (i = 0; i < Z->ngaps; i++) {  /* a gap: the product over every band below it */
    const shw_zak_gap *g = &Z->gap[i];
    int zi = (int)floor(g->zak_sum_over_pi + 0.5) % 2;
    for (b = 0, prod = 1; b < g->gap; b++) prod *= (Z->band[b].parity0 == '-' ? -1 : 1) * (Z->band[b].parity1 == '-' ? -1 : 1);
    *dq = fmax(*dq, zk_dist(g->zak_sum_over_pi, zi));
    (*nchk)++;
    if ((zi ? -1 : 1) != prod) bad++;
    if (ints) ints[6 + i] = zi;
  }
  if (ints) ints[12] = Z->ngaps;
  shw_zak_free(Z);
  return bad;
}

static void test_zak_mirror(void)
{
  static const double dw[4][2] = {{0.2, 0.2}, {0.2, 0.5}, {0.6, 0.5}, {-1, -1}};
  char err[SHW_ERRLEN];
  int i, n, nall = 0, bad = 0, same = 1, N, ref[13], now[13];
  double dq, dqmax = 0.0;
  for (i = 0; i < 4; i++) {
    shw_cell c = dw[i][0] > 0 ? cell_sym(dw[i][0], dw[i][1]) : cell_unequal();
    int r = zkt_rule(&c, 3, &n, &dq, NULL, err);
    if (r < 0) { check(0, "zak: parity rule on the paper's cells", "cell %d: %s", i, err); return; }
    bad += r; nall += n; dqmax = fmax(dqmax, dq);
  }
  check(bad == 0 && nall >= 20 && dqmax < 1e-10,
        "zak: mirror cells (Figs. 2a-c, unequal stubs): isolated bands and gap sums are 0 or 1 and obey e^{i zak} = p(0) p(pi/l)",
        "%d phases checked, %d against the parity rule, largest distance from an integer %.1e", nall, bad, dqmax);
  {
    shw_cell c = cell_sym(0.2, 0.5);
    for (N = 3; N <= 10; N += N == 3 ? 3 : 4) {
      if (zkt_rule(&c, N, &n, &dq, N == 3 ? ref : now, err) < 0) { same = 0; break; }
      if (N > 3) for (i = 0; i < 13; i++) if (ref[i] != now[i]) same = 0;
    }
    check(same && ref[12] >= 3, "zak: the Zak phases and gap sums of Fig. 2b's cell are the same integers at N = 3, 6 and 10",
          "%d gaps; bands %d %d %d %d %d %d (-1: not isolated)", ref[12], ref[0], ref[1], ref[2], ref[3], ref[4], ref[5]);
  }
}

/* Moves the origin of every tab of the grid by delta: psi(x2 - delta), the
** plate's orders times e^{-i k2 delta}, the stubs' centres by delta (in G). */
static void zkt_shift(zk_geo *G, zk_tab *T, int nt, double delta)
{
  int t, g, i, r;
  for (t = 0; t < nt; t++)
    for (g = 0; g < T[t].ng; g++) {
      double k2 = T[t].k + 2.0 * PI * (T[t].n0 + g) / G->l;
      cx e = cx_make(cos(k2 * delta), -sin(k2 * delta));
      for (i = 0; i < G->nq; i++) {
        T[t].pc[g * G->nq + i] = cx_mul(T[t].pc[g * G->nq + i], e);
        T[t].ps[g * G->nq + i] = cx_mul(T[t].ps[g * G->nq + i], e);
      }
    }
  for (r = 0; r < G->nst; r++) G->st[r].x += delta;
}

/* Multiplies every tab by a phase of its own (a gauge change). */
static void zkt_gauge(const zk_geo *G, zk_tab *T, int nt)
{
  int t, i;
  for (t = 0; t < nt; t++) {
    cx e = cx_make(cos(1.7 * t + 0.3), sin(1.7 * t + 0.3));
    for (i = 0; i < 2 * T[t].ng * G->nq + G->nsamp; i++) T[t].pc[i] = cx_scale(cx_mul(T[t].pc[i], e), 1.0 + 0.1 * (t % 3));
  }
}

static void test_zak_shift(void)
{
  shw_cell c = cell_unequal();
  shw_opts o = opts(3, 500e3, SHW_METHOD_COUNT);
  shw_gcell gc;
  zk_geo G;
  zk_grid g;
  char err[SHW_ERRLEN], p0[6], p1[6];
  double z0[6], s0[6], z1[6], s1[6], z2[6], s2[6], lm[6], delta = 0.0013, worst = 0.0, worstg = 0.0;
  shw_zak_band B[6];
  int b, rc, nz = 0;
  memset(&g, 0, sizeof g);
  shw_gcell_from_cell(&c, &gc);
  rc = zk_geo_init(&G, &gc, o.N, o.N + 1, o.fmax, 1.0, err);
  if (rc == SHW_OK) rc = zk_grid_fill(cellref_paper(&c), &o, &G, 9, 6, NULL, &g, err);
  if (rc == SHW_OK) rc = zk_loop(&G, g.T, 9, 6, z0, s0, NULL, lm, p0, p1, err);
  if (rc == SHW_OK) { zkt_gauge(&G, g.T, 9 * 6); rc = zk_loop(&G, g.T, 9, 6, z2, s2, NULL, lm, p0, p1, err); }
  if (rc == SHW_OK) { zkt_shift(&G, g.T, 9 * 6, delta); rc = zk_loop(&G, g.T, 9, 6, z1, s1, NULL, lm, p0, p1, err); }
  if (rc != SHW_OK) { check(0, "zak: origin shift", "%s", err); zk_grid_free(&g); zk_geo_free(&G); return; }
  zk_status(9, 6, g.fx, g.px, lm, B);
  for (b = 0; b < 6; b++) {  /* the isolated bands, and the groups below a gap */
    if (B[b].status == SHW_ZAK_ISOLATED) {
      worst = fmax(worst, zk_dist(z1[b], z0[b] + 2.0 * delta / c.l));
      worstg = fmax(worstg, zk_dist(z2[b], z0[b]));
      nz++;
    }
    if (b < 5 && !zk_joined(9, 6, g.fx, g.px, b)) {
      worst = fmax(worst, zk_dist(s1[b], s0[b] + 2.0 * (b + 1) * delta / c.l));
      worstg = fmax(worstg, zk_dist(s2[b], s0[b]));
      nz++;
    }
  }
  check(worst < 1e-11 && nz >= 4, "zak: moving the origin by delta moves every Zak phase by 2 delta / l (and a gap's sum by 2 i delta / l) on a 9-point grid",
        "delta = 0.13 l, %d phases: largest miss %.1e (pi); band 1 %.6f -> %.6f", nz, worst, z0[0], z1[0]);
  check(worstg < 1e-11, "zak: the Wilson loop does not depend on the modes' gauge (a phase and a scale per mode)",
        "largest change %.1e (pi)", worstg);
  zk_grid_free(&g);
  zk_geo_free(&G);
}

static void test_zak_touch(void)
{
  shw_cell c = cell_sym(0.0, 0.0);
  shw_opts o = opts(3, 500e3, SHW_METHOD_COUNT);
  shw_zak *Z = NULL;
  char err[SHW_ERRLEN];
  int rc = shw_cell_zak(&c, &o, 3, 0, &Z, err), b, nt = 0;
  if (rc != SHW_OK) { check(0, "zak: the flat plate", "%s", err); return; }
  for (b = 0; b < 3; b++) nt += Z->band[b].status == SHW_ZAK_TOUCH;
  check(nt == 3 && Z->band[0].other == 2 && Z->ngaps == 0 && fabs(Z->band[0].f_max - sqrt(c.mu / c.rho) / (2 * c.l)) < 1e-6 * Z->band[0].f_max,
        "zak: the flat plate's folded SH0 bands touch at k = 0 and pi/l: no Zak phase, no gap", "%d of 3 touching, band 1 with %d, %d gaps",
        nt, Z->band[0].other, Z->ngaps);
  shw_zak_free(Z);
}

static void test_zak_cli(void)
{
  int rc = run("zak --out test_zak.csv", "test_stdout.txt", "test_stderr.txt");
  check(rc == 0 && file_lines("test_zak.csv") == 13 &&
            file_contains("test_zak.csv", "band,zak_over_pi,f_min_Hz,f_max_Hz,parity_k0,parity_k1\n1,0,0,132742.") &&
            file_contains("test_zak.csv", "\n2,,160451.") && file_contains("test_zak.csv", "\n4,1,319920.") &&
            file_contains("test_zak.csv", "\n\ngap,lower_Hz,upper_Hz,zak_sum_over_pi_mod2\n1,132742.021824,160451.438397,0\n3,") &&
            file_contains("test_stderr.txt", "band 2 crosses band 3"),
        "zak --out: the band table (band 1: 0, ++; bands 2-3 cross: empty; band 4: 1) and the gap table (gap 1 as `gaps`: sum 0)",
        "exit %d, %d lines", rc, file_lines("test_zak.csv"));
  remove("test_zak.csv");
  rc = run("zak --bands 0 --out test_zak.csv", "test_stdout.txt", "test_stderr.txt");
  check(rc == 2 && file_size("test_zak.csv") < 0 && file_contains("test_stderr.txt", "--bands"), "zak --bands 0: exit 2 naming the flag, no file",
        "exit %d", rc);
  rc = run("zak --basis edge --out test_zak.csv", "test_stdout.txt", "test_stderr.txt");
  check(rc == 2 && file_size("test_zak.csv") < 0, "zak --basis edge: refused (exit 2), no file", "exit %d", rc);
  rc = run("zak --kpts 600 --out test_zak.csv", "test_stdout.txt", "test_stderr.txt");
  check(rc == 2 && file_size("test_zak.csv") < 0 && file_contains("test_stderr.txt", "--kpts"), "zak --kpts 600: exit 2 naming the flag",
        "exit %d", rc);
  remove("test_zak.csv"); remove("test_stdout.txt"); remove("test_stderr.txt");
}

/* A dimer cell: two stubs per face at +-x (w, d), plate of shw_cell_default. */
static shw_gcell zkt_dimer(double x, double w, double d)
{
  shw_cell c;
  shw_gcell g;
  int i;
  shw_cell_default(&c);
  memset(&g, 0, sizeof g);
  g.l = c.l; g.h = c.h; g.mu = c.mu; g.rho = c.rho; g.nstubs = 4;
  for (i = 0; i < 4; i++) {
    g.stubs[i].face = i < 2 ? SHW_FACE_UP : SHW_FACE_DOWN;
    g.stubs[i].x = (i & 1) ? x : -x;
    g.stubs[i].w = w; g.stubs[i].d = d; g.stubs[i].mu = c.mu; g.stubs[i].rho = c.rho;
  }
  return g;
}

static void test_zak_ssh(void)
{
  shw_gcell A = zkt_dimer(0.0015, 0.001, 0.0025), B = zkt_dimer(0.0035, 0.001, 0.0025), P;
  shw_cell c = cell_sym(0.2, 0.5);
  shw_opts o = opts(3, 500e3, SHW_METHOD_COUNT);
  shw_zak *za = NULL, *zb = NULL, *zc = NULL, *zp = NULL;
  char err[SHW_ERRLEN];
  int rc, b, nb = 0, ng = 0, bad = 0, ndiff = 0, same = 1;
  double fe = 0.0;
  rc = shw_gcell_zak(&A, &o, 6, 0, &za, err);
  if (rc == SHW_OK) rc = shw_gcell_zak(&B, &o, 6, 0, &zb, err);
  if (rc == SHW_OK) rc = shw_cell_zak(&c, &o, 6, 0, &zc, err);
  shw_gcell_from_cell(&c, &P);
  if (rc == SHW_OK) rc = shw_gcell_zak(&P, &o, 6, 0, &zp, err);
  if (rc != SHW_OK) { check(0, "zak: the two cuts of a dimer chain", "%s", err); goto out; }
  for (b = 0; b < 6; b++) {
    const shw_zak_band *x = &za->band[b], *y = &zb->band[b];
    fe = fmax(fe, fabs(x->f_max - y->f_max) / y->f_max);
    if (x->status != y->status) bad++;
    if (x->status != SHW_ZAK_ISOLATED) continue;
    nb++;
    if (zk_dist(x->zak_over_pi, y->zak_over_pi + 1.0) > 1e-10) bad++;
  }
  if (za->ngaps != zb->ngaps) bad++;
  for (b = 0; b < za->ngaps && b < zb->ngaps; b++) {
    const shw_zak_gap *x = &za->gap[b], *y = &zb->gap[b];
    int dz = (int)floor(zk_dist(x->zak_sum_over_pi, y->zak_sum_over_pi) + 0.5);
    ng++;
    fe = fmax(fe, fabs(x->lo - y->lo) / y->lo);
    if (x->gap != y->gap || dz != x->gap % 2) bad++;
    ndiff += dz;
  }
  check(bad == 0 && nb >= 3 && ndiff >= 2 && fe < 1e-9 && za->mirror && zb->mirror,
        "zak: a dimer chain cut at its close pair and at its far pair: same bands, Zak phases differ by 1, gap sums by the gap's index mod 2",
        "%d bands, %d gaps (%d of them topologically distinct), band edges equal to %.1e", nb, ng, ndiff, fe);
  for (b = 0; b < 6; b++)
    if (zc->band[b].status != zp->band[b].status ||
        (zc->band[b].status == SHW_ZAK_ISOLATED && zk_dist(zc->band[b].zak_over_pi, zp->band[b].zak_over_pi) > 1e-9) ||
        zc->band[b].parity1 != zp->band[b].parity1 || fabs(zc->band[b].f_max - zp->band[b].f_max) > 1e-9 * zc->band[b].f_max)
      same = 0;
  check(same && zc->ngaps == zp->ngaps, "zak: the paper's cell as a general cell (Part 12) gives the phases, parities and band edges of Part 8b",
        "%d gaps each", zc->ngaps);
out:
  shw_zak_free(za); shw_zak_free(zb); shw_zak_free(zc); shw_zak_free(zp);
}

static void test_zak_general(void)
{
  static const double st[3][6] = {{1, -0.0025, 0.002, 0.003, 80e9, 7850}, {1, 0.002, 0.001, 0.002, 0, 0},
                                  {-1, 0.001, 0.003, 0.0015, 1.59e9, 1180}};
  shw_cell c0 = cell_sym(0.0, 0.0);
  shw_gcell g, gs, gl;
  shw_opts o = opts(3, 500e3, SHW_METHOD_COUNT);
  shw_zak *z = NULL, *zs = NULL, *zg = NULL;
  char err[SHW_ERRLEN];
  double delta = 0.0004, worst = 0.0, emax = 0.0, dq = 0.0;
  int i, rc, nz = 0, touch = 0;
  memset(&g, 0, sizeof g);
  g.l = c0.l; g.h = c0.h; g.mu = c0.mu; g.rho = c0.rho; g.nstubs = 3;
  for (i = 0; i < 3; i++) {
    g.stubs[i].face = (int)st[i][0]; g.stubs[i].x = st[i][1]; g.stubs[i].w = st[i][2]; g.stubs[i].d = st[i][3];
    g.stubs[i].mu = st[i][4] > 0 ? st[i][4] : c0.mu; g.stubs[i].rho = st[i][5] > 0 ? st[i][5] : c0.rho;
  }
  gs = g;
  for (i = 0; i < 3; i++) gs.stubs[i].x += delta;
  rc = shw_gcell_zak(&g, &o, 3, 0, &z, err);
  if (rc == SHW_OK) rc = shw_gcell_zak(&gs, &o, 3, 0, &zs, err);
  if (rc != SHW_OK) { check(0, "zak: a cell without a mirror", "%s", err); goto out; }
  for (i = 0; i < 3; i++) {
    if (z->band[i].status != SHW_ZAK_ISOLATED) continue;
    nz++;
    worst = fmax(worst, zk_dist(zs->band[i].zak_over_pi, z->band[i].zak_over_pi + 2 * delta / g.l));
    emax = fmax(emax, fmax(z->band[i].err, zs->band[i].err));
  }
  for (i = 0; i < z->ngaps; i++) {
    nz++;
    worst = fmax(worst, zk_dist(zs->gap[i].zak_sum_over_pi, z->gap[i].zak_sum_over_pi + 2 * z->gap[i].gap * delta / g.l));
    emax = fmax(emax, fmax(z->gap[i].err, zs->gap[i].err));
  }
  check(z->converged && zs->converged && !z->mirror && emax < 1e-8 && nz >= 4 && worst < 1e-7,
        "zak: three stubs of three materials, no mirror: converged in k to 1e-8, and the chain cut delta further on gives phases + 2 delta / l",
        "%d phases (band 1: %.9f, %d k points), largest miss %.1e (pi), change between the last grids %.1e", nz, z->band[0].zak_over_pi,
        z->kpts, worst, emax);
  gl = zkt_dimer(0.0025, 0.002, 0.002);  /* the glide cell of data/cells/glide.csv: up at -l/4, down at +l/4 */
  gl.nstubs = 2;
  gl.stubs[0].x = -0.0025; gl.stubs[1] = gl.stubs[0]; gl.stubs[1].face = SHW_FACE_DOWN; gl.stubs[1].x = 0.0025;
  if ((rc = shw_gcell_zak(&gl, &o, 4, 0, &zg, err)) != SHW_OK) { check(0, "zak: the glide cell", "%s", err); goto out; }
  for (i = 0; i < 4; i++) touch += zg->band[i].status == SHW_ZAK_TOUCH && zg->band[i].other == (i % 2 ? i : i + 2);
  for (i = 0; i < zg->ngaps; i++) dq = fmax(dq, zk_dist(zg->gap[i].zak_sum_over_pi, floor(zg->gap[i].zak_sum_over_pi + 0.5)));
  check(touch == 4 && zg->ngaps >= 1 && zg->gap[0].gap == 2 && dq < 1e-8 && !zg->mirror,
        "zak: a glide cell's bands touch in pairs at k = pi/l (no Zak phase each); its C2 symmetry keeps the pairs' sums 0 or 1",
        "%d of 4 bands touching their partner, %d gaps, sums within %.1e of an integer", touch, zg->ngaps, dq);
out:
  shw_zak_free(z); shw_zak_free(zs); shw_zak_free(zg);
}

/* Writes the 5-column stub file of n cells of the dimer chain cut at its
** close pair (stubs at +-a about each centre) followed by n cells cut at its
** far pair (at +-(l/2 - a); same = 1: n more close-pair cells). */
static void zkt_chain(const char *path, int n, int same)
{
  const double l = 0.01, a = 0.0015, w = 0.001, d = 0.0025;
  FILE *f = fopen(path, "w");
  int j;
  if (!f) return;
  fprintf(f, "x_center_m,d_up_m,w_up_m,d_down_m,w_down_m\n");
  for (j = 0; j < 2 * n; j++) {
    double c = (j + 0.5) * l, e = j < n || same ? a : 0.5 * l - a;
    fprintf(f, "%.6f,%g,%g,%g,%g\n%.6f,%g,%g,%g,%g\n", c - e, d, w, d, w, c + e, d, w, d, w);
  }
  fclose(f);
}

/* The largest |u| at the joint (column 2) of a graded CSV, its f and T. */
static double zkt_peak(const char *path, double *f, double *T)
{
  FILE *fp = fopen(path, "r");
  char line[512];
  double best = -1.0, x, u, R, t;
  if (!fp) return -1.0;
  if (!fgets(line, sizeof line, fp)) { fclose(fp); return -1.0; }
  while (fgets(line, sizeof line, fp))
    if (sscanf(line, "%lf,%lf,%lf,%lf", &x, &u, &R, &t) == 4 && u > best) { best = u; *f = x; *T = t; }
  fclose(fp);
  return best;
}

static void test_zak_plate(void)
{
  shw_gcell A = zkt_dimer(0.0015, 0.001, 0.0025), B = zkt_dimer(0.0035, 0.001, 0.0025);
  shw_opts o = opts(3, 500e3, SHW_METHOD_COUNT);
  shw_zak *za = NULL, *zb = NULL;
  char err[SHW_ERRLEN], cmd[256];
  double f8 = 0, f10 = 0, T8 = 0, T10 = 0, u8 = 0, u10 = 0, uu, fu = 0, Tu = 0, lo = 0, hi = 0;
  int rc = shw_gcell_zak(&A, &o, 2, 0, &za, err), n, ok = 1;
  if (rc == SHW_OK) rc = shw_gcell_zak(&B, &o, 2, 0, &zb, err);
  if (rc != SHW_OK || za->ngaps < 1 || zb->ngaps < 1) { check(0, "zak: a finite plate of the two dimer cuts", "%s", err); goto out; }
  lo = za->gap[0].lo; hi = za->gap[0].hi;
  check(za->gap[0].gap == 1 && zk_dist(za->gap[0].sum_S_over_pi, 0.0) < 1e-10 && zk_dist(zb->gap[0].sum_S_over_pi, 1.0) < 1e-10 &&
            za->gap[0].sum_A_over_pi == 0.0 && zb->gap[0].sum_A_over_pi == 0.0,
        "zak: the two dimer cuts' S-sector sums in gap 1 are 0 and 1 (the A sector has no band below it)",
        "gap 1 %.6g-%.6g Hz: S %g, %g; A %g, %g", lo, hi, za->gap[0].sum_S_over_pi, zb->gap[0].sum_S_over_pi, za->gap[0].sum_A_over_pi,
        zb->gap[0].sum_A_over_pi);
  for (n = 8; n <= 10; n += 2) {  /* coarse over the gap's inside, then 5 Hz around the peak */
    double f = 0, T = 0, *pf = n == 8 ? &f8 : &f10, *pT = n == 8 ? &T8 : &T10;
    zkt_chain("test_zak_chain.csv", n, 0);
    snprintf(cmd, sizeof cmd, "graded --stubs test_zak_chain.csv --fmin %.0f --fmax %.0f --df 250 --receivers %g --quiet --out test_zak_g.csv",
             lo + 1000, hi - 1000, n * 0.01);
    ok &= run(cmd, "test_stdout.txt", "test_stderr.txt") == 0 && zkt_peak("test_zak_g.csv", &f, &T) > 0;
    snprintf(cmd, sizeof cmd, "graded --stubs test_zak_chain.csv --fmin %.0f --fmax %.0f --df 5 --receivers %g --quiet --out test_zak_g.csv",
             f - 250, f + 250, n * 0.01);
    ok &= run(cmd, "test_stdout.txt", "test_stderr.txt") == 0;
    if (n == 8) u8 = zkt_peak("test_zak_g.csv", pf, pT); else u10 = zkt_peak("test_zak_g.csv", pf, pT);
  }
  zkt_chain("test_zak_chain.csv", 8, 1);
  snprintf(cmd, sizeof cmd, "graded --stubs test_zak_chain.csv --fmin %.0f --fmax %.0f --df 250 --receivers 0.08 --quiet --out test_zak_g.csv",
           lo + 2000, hi - 2000);
  ok &= run(cmd, "test_stdout.txt", "test_stderr.txt") == 0;
  uu = zkt_peak("test_zak_g.csv", &fu, &Tu);
  check(ok && u8 > 2.0 && u10 > 1.3 * u8 && T8 > 0.9 && f8 > lo + 0.1 * (hi - lo) && f8 < hi - 0.1 * (hi - lo) &&
            fabs(f10 - f8) < 1e-3 * (hi - lo) && uu < 1.0,
        "zak: 8 + 8 cells of the two cuts (graded --stubs) tunnel through gap 1 at an interface state; 16 cells of one cut do not",
        "peak |u| at the joint %.2f at %.0f Hz (T %.4f), 10 + 10 cells %.2f at %.0f Hz; uniform chain: largest |u| %.2f in the gap's inside",
        u8, f8, T8, u10, f10, uu);
  remove("test_zak_chain.csv"); remove("test_zak_g.csv"); remove("test_stdout.txt"); remove("test_stderr.txt");
out:
  shw_zak_free(za); shw_zak_free(zb);
}

static void run_topo_tests(void)
{
  test_zak_overlap();
  test_zak_mirror();
  test_zak_shift();
  test_zak_touch();
  test_zak_ssh();
  test_zak_general();
  test_zak_plate();
  test_zak_cli();
}
