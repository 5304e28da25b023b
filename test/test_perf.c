/* SPDX-License-Identifier: MIT */
/* test_perf.c -- issue 22: work shared between the outputs of one run must
** give the numbers each output gets alone, bit for bit, and the cost model
** of the command line must stay within 3x of the work the run does.
** #included by test_shwave.c (after test_graded.c: plate_init). */

/* shw_cg_tof_many: three overlapping bursts with the same tmax, swept
** together, give the times and velocities of three shw_cg_tof_eta calls
** exactly; bursts of different tmax (no common grid) likewise. */
static void test_perf_cg_tof_many(void)
{
  enum { NX = 6, NP = 3 };
  shw_stub st[NX];
  shw_plate p;
  shw_pulse P[NP];
  double x[NX], cg[NP * NX], tp[NP * NX], cg1[NX], tp1[NX], f0[NP] = {60e3, 80e3, 100e3}, tm[NP] = {4e-4, 4e-4, 3e-4};
  char err[SHW_ERRLEN];
  int i, b, pass, rc = SHW_OK, same = 1, nreach = 0, shared = 0;
  for (i = 0; i < NX; i++) {
    st[i].x = x[i] = 0.01 * i + 0.005;
    st[i].d_up = st[i].d_down = 0.001 + 0.0004 * i;
    st[i].w_up = st[i].w_down = 0.005;
  }
  plate_init(&p, st, NX);
  for (pass = 0; pass < 2; pass++) {  /* 0: one tmax (one sweep), 1: two tmax values */
    for (b = 0; b < NP && rc == SHW_OK; b++) rc = shw_pulse_grid(&P[b], f0[b], 10, -0.05, pass ? tm[b] : 4e-4, err);
    if (pass == 0 && rc == SHW_OK) shared = P[0].j0 + P[0].nf > P[1].j0 && P[1].j0 + P[1].nf > P[2].j0;
    if (rc == SHW_OK) rc = shw_cg_tof_many(&p, 0.0, 0, NP, P, NX, x, cg, tp, err);
    for (b = 0; b < NP && rc == SHW_OK; b++) {
      rc = shw_cg_tof_eta(&p, 0.0, 0, &P[b], NX, x, cg1, tp1, err);
      for (i = 0; rc == SHW_OK && i < NX; i++) {
        same = same && memcmp(&cg1[i], &cg[b * NX + i], sizeof(double)) == 0 &&
               memcmp(&tp1[i], &tp[b * NX + i], sizeof(double)) == 0;
        nreach += tp1[i] > 0;
      }
    }
  }
  check(rc == SHW_OK && same && shared && nreach > NX,
        "shw_cg_tof_many: overlapping bursts swept together give each burst's own times and c_g, bit for bit",
        "%s, bands overlap: %d, %d times found %s", same ? "identical" : "DIFFERENT", shared, nreach, rc == SHW_OK ? "" : err);
}

/* shw_bloch_cg_freqs: the band grid shared by several frequencies (two in
** band 1, one in a gap, one in band 2) gives what shw_bloch_cg gives for
** each alone. */
static void test_perf_bloch_cg_freqs(void)
{
  enum { NF = 5 };
  shw_cell c;
  shw_opts o;
  double f[NF] = {60e3, 100e3, 146e3, 200e3, 250e3}, K[NF], cg[NF], K1, cg1;
  int band[NF], b1, i, rc, same = 1, ngap = 0, nb2 = 0;
  char err[SHW_ERRLEN];
  shw_cell_default(&c);
  shw_opts_default(&o);
  o.N = 6;
  o.fmax = 400e3;
  rc = shw_bloch_cg_freqs(&c, &o, NF, f, 0, K, cg, band, err);
  for (i = 0; rc == SHW_OK && i < NF; i++) {
    rc = shw_bloch_cg(&c, &o, f[i], 0, &K1, &cg1, &b1, err);
    same = same && memcmp(&K1, &K[i], sizeof K1) == 0 && memcmp(&cg1, &cg[i], sizeof cg1) == 0 && b1 == band[i];
    ngap += K[i] < 0;
    nb2 += band[i] >= 2;
  }
  check(rc == SHW_OK && same && ngap >= 1 && nb2 >= 1,
        "shw_bloch_cg_freqs: one band grid for several frequencies, each the same as shw_bloch_cg alone",
        "%s, %d in a gap, %d above band 1 %s", same ? "identical" : "DIFFERENT", ngap, nb2, rc == SHW_OK ? "" : err);
}

/* The golden-section search that band_extremum replaced (40 sections,
** 42 band solves an edge), kept here as the reference. */
static int golden_extremum(const shw_cell *c, const shw_opts *o, int band, double ka, double kb, int sgn, double fbest,
                           double *fext, int *nev, char *err)
{
  const double gr = 0.6180339887498949;
  double x1 = kb - gr * (kb - ka), x2 = ka + gr * (kb - ka), f1, f2, best = fbest;
  int it, rc;
  if ((rc = band_at(cellref_paper(c), x1, o, band, &f1, err)) != SHW_OK) return rc;
  if ((rc = band_at(cellref_paper(c), x2, o, band, &f2, err)) != SHW_OK) return rc;
  *nev = 2;
  for (it = 0; it < 40 && kb - ka > 1e-9; it++) {
    if (sgn * f1 > sgn * f2) {
      kb = x2; x2 = x1; f2 = f1; x1 = kb - gr * (kb - ka);
      if ((rc = band_at(cellref_paper(c), x1, o, band, &f1, err)) != SHW_OK) return rc;
    } else {
      ka = x1; x1 = x2; f1 = f2; x2 = ka + gr * (kb - ka);
      if ((rc = band_at(cellref_paper(c), x2, o, band, &f2, err)) != SHW_OK) return rc;
    }
    (*nev)++;
    if (sgn * f1 > sgn * best) best = f1;
    if (sgn * f2 > sgn * best) best = f2;
  }
  *fext = best;
  return SHW_OK;
}

/* band_extremum (Brent's search, issue 22) against the golden sections it
** replaced, as shw_gaps uses them: the extreme grid point K_j of the
** bottoms and tops of bands 1-4 on a 21-point grid, refined over
** [K_j - dk, K_j + dk] (across a zone end: mirrored), for a symmetric and
** two unequal cells.  Smooth edges agree to 1e-12 of f (they move as
** (dK)^2); a kink, where a band's top touches the next band's bottom (an S
** and an A band crossing: a gap of zero width, which shw_gaps drops), to
** 1e-10 (there f moves as |dK| within Brent's 1e-8 in K). */
static void test_perf_band_extremum(void)
{
  static const double cells[3][4] = {{0.002, 0.002, 0.002, 0.002}, {0.003, 0.004, 0.001, 0.007}, {0.005, 0.0025, 0.0015, 0.008}};
  enum { NK = 21, NB = 4 };
  shw_opts o;
  double smooth = 0.0, kink = 0.0, dk = 1.0 / (NK - 1), fb[2][NB + 1], fg[2][NB + 1];
  int ci, band, sgn, rc = SHW_OK, ng = 0, ne = 0, nin = 0, nk = 0;
  char err[SHW_ERRLEN];
  shw_opts_default(&o);
  o.N = 3;
  for (ci = 0; rc == SHW_OK && ci < 3; ci++) {
    for (band = 1; rc == SHW_OK && band <= NB; band++)
      for (sgn = -1; rc == SHW_OK && sgn <= 1; sgn += 2) {
        shw_cell c;
        double fk, fbest = 0;
        int j, jb = 0, nev = 0, s = sgn > 0;
        shw_cell_default(&c);
        c.d_up = cells[ci][0]; c.w_up = cells[ci][1]; c.d_down = cells[ci][2]; c.w_down = cells[ci][3];
        for (j = 0; rc == SHW_OK && j < NK; j++) {
          rc = band_at(cellref_paper(&c), j * dk, &o, band, &fk, err);
          if (j == 0 || sgn * fk > sgn * fbest) { fbest = fk; jb = j; }
        }
        if (rc != SHW_OK) break;
        nin += jb > 0 && jb < NK - 1;
        rc = band_extremum(cellref_paper(&c), &o, band, gaps_kend(0.0, (jb - 1) * dk, -1), gaps_kend(1.0, (jb + 1) * dk, +1), sgn, fbest,
                           &fb[s][band], NULL, err);
        if (rc == SHW_OK)
          rc = golden_extremum(&c, &o, band, fmax(0.0, (jb - 1) * dk), fmin(1.0, (jb + 1) * dk), sgn, fbest, &fg[s][band], &nev, err);
        ng += nev;
        ne++;
      }
    for (band = 1; rc == SHW_OK && band <= NB; band++)
      for (sgn = 0; sgn < 2; sgn++) {
        int other = sgn ? band + 1 : band - 1;  /* the touching partner: the next band's bottom, the last one's top */
        double d = fg[sgn][band] > 0 ? fabs(fb[sgn][band] - fg[sgn][band]) / fg[sgn][band] : fabs(fb[sgn][band]);
        int touch = other >= 1 && other <= NB && fabs(fg[sgn][band] - fg[!sgn][other]) < 1e-8 * fg[sgn][band];
        if (touch) { kink = fmax(kink, d); nk++; }
        else smooth = fmax(smooth, d);
      }
  }
  check(rc == SHW_OK && smooth < 1e-12 && kink < 1e-10 && nin > 0,
        "band_extremum: Brent's search gives the golden sections' band edges (1e-12 smooth, 1e-10 at a crossing)",
        "max rel. difference %.1e smooth, %.1e at %d crossing edges, over %d edges (%d inside the zone; golden: %d solves) %s",
        smooth, kink, nk, ne, nin, ng, rc == SHW_OK ? "" : err);
}

/* The cost model (issue 20 item 5): the program's up-front estimate
** against the work it then counts (the same units: nominal seconds of its
** builds and eigenvalue counts, a deterministic count, not a clock) within
** 3x both ways, on cell commands of every kind: full searches in both
** bases, converged roots in both, band gaps, converged gaps, a sweep, the
** table and the convergence study.  (The clock is compared in make bench.) */
static void test_perf_cost_model(void)
{
  static const char *cmds[] = {
    "bands --kpts 51 --N 3 --d 0.002 --w 0.002 --quiet",
    "roots --k 0.5 --N 40 --quiet",
    "roots --k 1 --converge --tol 1e-9 --d 0.012 --w 0.009 --quiet",
    "roots --k 1 --converge --basis paper --tol 1e-4 --quiet",
    "gaps --kpts 51 --basis edge --quiet",
    "gaps --kpts 51 --quiet",
    "gaps --kpts 11 --converge --d-up 0.003 --w-up 0.004 --d-down 0.001 --w-down 0.007 --quiet",
    "bands --converge --kpts 21 --quiet",
    "sweep --param d --from 0.001 --to 0.008 --steps 8 --kpts 21 --w 0.005 --quiet",
    "table --k 1 --nmax 6 --nhigh 40 --quiet",
    "convergence --k 1 --band 1 --quiet",
  };
  double lo = 1e300, hi = 0;
  int i, ok = 1, n = (int)(sizeof cmds / sizeof cmds[0]);
  char worst[160] = "";
  for (i = 0; i < n; i++) {
    char args[512], line[512];
    double est = -1, cnt = -1;
    FILE *f;
    int rc;
#ifdef _WIN32
    snprintf(args, sizeof args, "set SHWAVE_COST_REPORT=1&& %s %s >test_cost_out.txt 2>test_cost_err.txt", g_exe, cmds[i]);
#else
    snprintf(args, sizeof args, "SHWAVE_COST_REPORT=1 %s %s >test_cost_out.txt 2>test_cost_err.txt", g_exe, cmds[i]);
#endif
    rc = system(args);
    if ((f = fopen("test_cost_err.txt", "r")) != NULL) {
      while (fgets(line, sizeof line, f)) {
        const char *p = strstr(line, "cost: estimated ");
        const char *q = strstr(line, "cost: counted ");
        if (p && est < 0) est = atof(p + 16);
        if (q) cnt = atof(q + 14);
      }
      fclose(f);
    }
    if (rc != 0 || !(est > 0) || !(cnt > 0)) { ok = 0; snprintf(worst, sizeof worst, "no estimate or count: %s", cmds[i]); continue; }
    if (est / cnt < lo) lo = est / cnt;
    if (est / cnt > hi) hi = est / cnt;
    if (est / cnt > 3 || est / cnt < 1.0 / 3) { ok = 0; snprintf(worst, sizeof worst, "%.3g / %.3g s: %s", est, cnt, cmds[i]); }
  }
  remove("test_cost_out.txt");
  remove("test_cost_err.txt");
  check(ok, "cost model: the up-front estimate within 3x of the work counted, both ways, on 11 cell commands",
        "estimate / count in [%.2f, %.2f] %s", lo, hi, worst);
}

/* shw_keep (issue 22): a sweep in d with one keep for every value (the
** plate parts and their reductions built once per k, the stub parts once
** per value) and converged gaps with a keep give the numbers of builds from
** scratch (keep NULL), bit for bit; and the keep is used. */
static void test_perf_keep(void)
{
  shw_keep *keep = shw_keep_new();
  shw_opts o;
  int j, i, rc = SHW_OK, same = 1, ng1 = 0, ng2 = 0, nkept = 0;
  char err[SHW_ERRLEN];
  shw_opts_default(&o);
  o.basis = SHW_BASIS_EDGE;
  for (j = 0; rc == SHW_OK && j < 3; j++) {
    shw_cell c;
    shw_gap *G1 = NULL, *G2 = NULL;
    shw_cell_default(&c);
    c.w_up = c.w_down = 0.005;
    c.d_up = c.d_down = 0.002 + 0.001 * j;
    rc = shw_gaps_kept(&c, &o, 0, 1, 11, j == 2 ? 1e-7 : 0.0, keep, &G1, &ng1, err);
    if (rc == SHW_OK) rc = j == 2 ? gaps_conv_of(cellref_paper(&c), &o, 0, 1, 11, 1e-7, &G2, &ng2, err) : gaps_of(cellref_paper(&c), &o, 0, 1, 11, &G2, &ng2, err);
    same = same && rc == SHW_OK && ng1 == ng2 && ng1 > 0;
    for (i = 0; same && i < ng1; i++)
      same = memcmp(&G1[i].lo, &G2[i].lo, sizeof(double)) == 0 && memcmp(&G1[i].hi, &G2[i].hi, sizeof(double)) == 0 &&
             memcmp(&G1[i].lo_err, &G2[i].lo_err, sizeof(double)) == 0 && memcmp(&G1[i].hi_err, &G2[i].hi_err, sizeof(double)) == 0;
    free(G1); free(G2);
  }
  for (i = 0; keep && i < keep->n; i++) nkept += keep->p[i].kind == KEEP_REDUCED;
  check(rc == SHW_OK && same && keep && nkept >= 11, "shw_keep: a sweep in d and converged gaps with one keep give the numbers of fresh builds, bit for bit",
        "%s, %d gaps at the last value, %d reduced plate parts kept %s", same ? "identical" : "DIFFERENT", ng1, nkept,
        rc == SHW_OK ? "" : err);
  shw_keep_free(keep);
}

/* The parity rule of the gap searches (gaps_parity_closed, issue 22): a
** gap above band i whose number of S roots among bands 1..i changes
** along the grid is closed without a search.  On the Fig. 3 cell (w = l/2)
** at five heights, N = 3, and at two with the corner-exact basis, every
** gap the rule closes has edges (by the searches it skips) that touch
** within SHW_GAP_MIN; and it closes some. */
static void test_perf_parity_closed(void)
{
  static const double ds[7] = {0.001, 0.002, 0.003, 0.005, 0.008, 0.003, 0.006};
  enum { NK = 21 };
  int ci, i, j, rc = SHW_OK, nclosed = 0, nopen = 0;
  double worst = 0.0;
  char err[SHW_ERRLEN];
  for (ci = 0; rc == SHW_OK && ci < 7; ci++) {
    shw_cell c;
    shw_opts o;
    shw_root *r[NK];
    int n[NK], nbmin = 1 << 30;
    shw_cell_default(&c);
    shw_opts_default(&o);
    c.w_up = c.w_down = 0.005;
    c.d_up = c.d_down = ds[ci];
    if (ci >= 5) o.basis = SHW_BASIS_EDGE;
    o.fmax = 500e3;
    for (j = 0; j < NK; j++) r[j] = NULL;
    for (j = 0; rc == SHW_OK && j < NK; j++) {
      rc = roots_guided(cellref_paper(&c), j / (NK - 1.0), &o, NULL, 0, 0.0, &r[j], &n[j], NULL, err);
      if (rc == SHW_OK && n[j] < nbmin) nbmin = n[j];
    }
    for (i = 1; rc == SHW_OK && i < nbmin; i++) {
      double lo, hi, fmaxi = -1.0, fmini = DBL_MAX;
      int jmax = 0, jmin = 0;
      if (!gaps_parity_closed(r, NK, i)) { nopen++; continue; }
      for (j = 0; j < NK; j++) {
        if (r[j][i - 1].f > fmaxi) { fmaxi = r[j][i - 1].f; jmax = j; }
        if (r[j][i].f < fmini) { fmini = r[j][i].f; jmin = j; }
      }
      rc = band_extremum(cellref_paper(&c), &o, i, gaps_kend(0.0, (jmax - 1.0) / (NK - 1), -1), gaps_kend(1.0, (jmax + 1.0) / (NK - 1), +1),
                         +1, fmaxi, &lo, NULL, err);
      if (rc == SHW_OK)
        rc = band_extremum(cellref_paper(&c), &o, i + 1, gaps_kend(0.0, (jmin - 1.0) / (NK - 1), -1),
                           gaps_kend(1.0, (jmin + 1.0) / (NK - 1), +1), -1, fmini, &hi, NULL, err);
      if (rc == SHW_OK) worst = fmax(worst, (hi - lo) / (SHW_GAP_MIN * (hi + lo)));
      nclosed++;
    }
    for (j = 0; j < NK; j++) free(r[j]);
  }
  check(rc == SHW_OK && nclosed > 0 && worst <= 1.0,
        "gaps: the parity rule closes only gaps whose searched edges touch (Fig. 3 cell, N = 3 and corner-exact)",
        "%d closed (searched: hi - lo <= %.2g of the allowed), %d others %s", nclosed, worst, nopen, rc == SHW_OK ? "" : err);
}

/* The converged gaps' grid (issue 22).  (a) The roots converged only up
** to the frequency the gaps need (gaps_conv_need: bands 1..B+1, B = the
** bands reaching below fmax) against those converged up to the margin's
** 1.5 fmax, as before: the same bands, each within the sum of the two
** error estimates and 4e-12 f, the rounding between levels (the levels
** differ: the highest roots, which converge slowest, no longer hold the
** rest back).  (b) Only the candidates for the gaps' edges are converged
** (gaps_candidates, from the first level's roots, which converged_from
** reuses: the bits of converged_of): against every K converged, the
** candidates' roots are the same bits, and each band's converged grid extreme of every gap the truncated
** roots allow lies at a candidate.  On the Fig. 3 cell at two heights. */
static void test_perf_gaps_need(void)
{
  static const double ds[2] = {0.001, 0.005};
  enum { NK = 11 };
  int ci, j, i, rc = SHW_OK, same = 1, bits = 1, ext = 1, nneed = 0, rows = 0, ncand = 0, nedges = 0;
  double worst = 0.0, fneed = 0.0, dmax = 0.0;
  char err[SHW_ERRLEN];
  for (ci = 0; rc == SHW_OK && ci < 2; ci++) {
    shw_cell c;
    shw_opts o;
    shw_root *ra[NK], *rb[NK], *rc2[NK], *ta[NK], *tb[NK], *tc[NK];
    int na[NK], nb[NK], nc[NK], nta[NK], ntb[NK], ntc[NK];
    shw_cell_default(&c);
    shw_opts_default(&o);
    c.w_up = c.w_down = 0.005;
    c.d_up = c.d_down = ds[ci];
    o.basis = SHW_BASIS_EDGE;
    o.fmax = GAPS_FMAX_MARGIN * 500e3;
    for (j = 0; j < NK; j++) ra[j] = rb[j] = rc2[j] = ta[j] = tb[j] = tc[j] = NULL;
    rc = gaps_conv_need(cellref_paper(&c), &o, 500e3, 0, 1, NK, &fneed, &nneed, err);
    if (rc == SHW_OK) rc = gaps_conv_grid(cellref_paper(&c), &o, 500e3, 1e-7, 0, 1, NK, 1, ta, nta, ra, na, err);
    if (rc == SHW_OK) rc = gaps_conv_grid(cellref_paper(&c), &o, 500e3, 1e-7, 0, 1, NK, 0, tb, ntb, rb, nb, err);
    if (rc == SHW_OK) rc = gaps_conv_grid(cellref_paper(&c), &o, 500e3, 1e-7, 0, 1, NK, 2, tc, ntc, rc2, nc, err);
    same = same && rc == SHW_OK && nneed > 0 && fneed < o.fmax && ta[0] && !tb[0] && tc[0];
    for (j = 0; same && j < NK; j++) {  /* (a) on every K */
      same = nc[j] >= nneed && nb[j] >= nneed;
      for (i = 0; same && i < nneed; i++) {
        double d = fabs(rc2[j][i].f - rb[j][i].f), bar = rc2[j][i].err + rb[j][i].err + 4e-12 * rb[j][i].f;  /* + the rounding between levels (NOTES: ~2e-12) */
        dmax = fmax(dmax, d / rb[j][i].f);
        same = rc2[j][i].parity == rb[j][i].parity;
        if (bar > 0) worst = fmax(worst, d / bar);
        rows++;
      }
      if (!ra[j]) { ncand++; continue; }  /* (b) */
      bits = bits && na[j] == nc[j];
      for (i = 0; bits && i < na[j]; i++)  /* field by field: the struct has padding */
        bits = memcmp(&ra[j][i].f, &rc2[j][i].f, sizeof(double)) == 0 && memcmp(&ra[j][i].err, &rc2[j][i].err, sizeof(double)) == 0 &&
               ra[j][i].parity == rc2[j][i].parity;
    }
    for (i = 1; same && i < nneed; i++) {
      double mx = -1.0, mn = DBL_MAX, mxa = -1.0, mna = DBL_MAX;
      if (!gaps_potential(ta, NK, i, 500e3)) continue;
      for (j = 0; j < NK; j++) {
        mx = fmax(mx, rc2[j][i - 1].f); mn = fmin(mn, rc2[j][i].f);
        if (ra[j]) { mxa = fmax(mxa, ra[j][i - 1].f); mna = fmin(mna, ra[j][i].f); }
      }
      ext = ext && mx == mxa && mn == mna;
      nedges += 2;
    }
    if (same) {  /* converged_from on converged_lev0's roots = converged_of, bit for bit (K = 0.3) */
      shw_opts og = o;
      shw_root *r0 = NULL, *r1 = NULL, *r2 = NULL;
      int n0, n1, n2;
      og.fmax = fneed;
      if (converged_lev0(cellref_paper(&c), 0.3, &og, &r0, &n0, err) != SHW_OK ||
          converged_from(cellref_paper(&c), 0.3, &og, 1e-7, r0, n0, &r1, &n1, err) != SHW_OK ||
          converged_of(cellref_paper(&c), 0.3, &og, 1e-7, SHW_CONVERGE_NMAX, &r2, &n2, NULL, err) != SHW_OK || n1 != n2)
        bits = 0;
      for (i = 0; bits && i < n1; i++)
        bits = memcmp(&r1[i].f, &r2[i].f, sizeof(double)) == 0 && memcmp(&r1[i].err, &r2[i].err, sizeof(double)) == 0;
      free(r0); free(r1); free(r2);
    }
    for (j = 0; j < NK; j++) { free(ra[j]); free(rb[j]); free(rc2[j]); free(ta[j]); free(tb[j]); free(tc[j]); }
  }
  check(rc == SHW_OK && same && bits && ext && rows > 0 && nedges > 0 && ncand > 0 && worst <= 1.0,
        "converged gaps: roots up to the needed frequency = up to the margin's (within their estimates); edge candidates exact",
        "%d roots, max |difference| %.1e f, / (sum of estimates + 4e-12 f) %.2f; needed %.0f of %.0f Hz; %d of %d K not "
        "candidates, their roots %s, %d edges %s %s", rows, dmax, worst, fneed, GAPS_FMAX_MARGIN * 500e3, ncand, 2 * NK,
        bits ? "the same bits" : "DIFFERENT", nedges, ext ? "at candidates" : "MISSED", rc == SHW_OK ? "" : err);
}

/* test_perf_gaps_need's (a) for a general cell (the soft-stub cell of
** data/cells, below 200 kHz): its roots converged only up to the needed
** frequency (every K: need = 2) against those up to the margin's, within
** the sum of their estimates and 4e-12 f. */
static void test_perf_gaps_need_gcell(void)
{
  enum { NK = 11 };
  shw_gcell g;
  shw_opts o;
  shw_root *ra[NK], *rb[NK], *ta[NK], *tb[NK];
  int na[NK], nb[NK], nta[NK], ntb[NK], j, i, rc, same = 1, rows = 0, nneed = 0;
  double worst = 0.0, fneed = 0.0;
  char err[SHW_ERRLEN];
  shw_opts_default(&o);
  o.basis = SHW_BASIS_EDGE;
  o.fmax = GAPS_FMAX_MARGIN * 200e3;
  for (j = 0; j < NK; j++) ra[j] = rb[j] = ta[j] = tb[j] = NULL;
  rc = shw_gcell_read("data/cells/soft.csv", 0.01, 0.0025, SHW_AL_MU, SHW_AL_RHO, &g, err);
  if (rc == SHW_OK) rc = gaps_conv_need(cellref_general(&g), &o, 200e3, 0, 1, NK, &fneed, &nneed, err);
  if (rc == SHW_OK) rc = gaps_conv_grid(cellref_general(&g), &o, 200e3, 1e-7, 0, 1, NK, 2, ta, nta, ra, na, err);
  if (rc == SHW_OK) rc = gaps_conv_grid(cellref_general(&g), &o, 200e3, 1e-7, 0, 1, NK, 0, tb, ntb, rb, nb, err);
  same = rc == SHW_OK && nneed > 0 && fneed < o.fmax;
  for (j = 0; same && j < NK; j++) {
    same = ra[j] && rb[j] && na[j] >= nneed && nb[j] >= nneed;
    for (i = 0; same && i < nneed; i++) {
      double d = fabs(ra[j][i].f - rb[j][i].f), bar = ra[j][i].err + rb[j][i].err + 4e-12 * rb[j][i].f;
      same = ra[j][i].parity == rb[j][i].parity;
      if (bar > 0) worst = fmax(worst, d / bar);
      rows++;
    }
  }
  for (j = 0; j < NK; j++) { free(ra[j]); free(rb[j]); free(ta[j]); free(tb[j]); }
  check(same && worst <= 1.0, "converged gaps of a general cell (soft stubs): roots up to the needed frequency = up to the margin's",
        "%d roots, max |difference| / (sum of estimates + 4e-12 f) %.2f; needed %.0f of %.0f Hz %s", rows, worst, fneed, o.fmax,
        rc == SHW_OK ? "" : err);
}

static void run_perf_tests(void)
{
  test_perf_gaps_need_gcell();
  test_perf_gaps_need();
  test_perf_parity_closed();
  test_perf_keep();
  test_perf_cost_model();
  test_perf_band_extremum();
  test_perf_cg_tof_many();
  test_perf_bloch_cg_freqs();
}
