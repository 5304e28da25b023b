/* SPDX-License-Identifier: MIT */
/*
** test_design.c -- tests of the stop locations (shw_graded_stop, the
** paper's Fig. 8) and of the rainbow design (shw_design_*, issue 11).
** #included by test_shwave.c after test_pulse.c (it uses check(), run(),
** plate_init(), periodic(), read_column(), ...); run by make test.
*/

/* ---------------------------------------------------------------------- */
/* shw_graded_stop                                                        */
/* ---------------------------------------------------------------------- */

#define TD_M0 (-8)  /* Richardson from 8 and 16 modes: ample for stop locations to 1 mm, and cheap */
#define TD_M0_GN 8  /* the corner-exact steps with 8 modes: designs recovered from their own model's maps
                       (only consistency matters there), at a third of TD_M0's cost */

/* |u(x2, 0)| of p at f, by a solve of its own. */
static double td_absu(const shw_plate *p, double f, double x2)
{
  shw_graded *g;
  double re = 0.0, im = 0.0;
  char err[SHW_ERRLEN];
  if (shw_graded_solve(p, f, TD_M0, &g, err) != SHW_OK) return -1.0;
  shw_graded_field(g, 0.0, x2, &re, &im, NULL);
  shw_graded_free(g);
  return hypot(re, im);
}

static void design_test_stop(void)
{
  /* 30 equal stubs of the Case 1 cell at j = 50 (d = 4 mm, w = 5 mm): local
  ** first symmetric gap 93.9-175.8 kHz; 60 kHz passes, 110 and 130 kHz stop */
  enum { NS = 30, NF = 3 };
  shw_stub st[NS], sh[NS];
  shw_plate p, q;
  double f[NF] = {60e3, 110e3, 130e3}, xs[NF] = {0}, xp[NF] = {0}, ys[NF] = {0}, imk[NF] = {0}, dc = 0.01, worst = 0.0, shift = -0.3;
  char err[SHW_ERRLEN];
  shw_cell c;
  int j, rc, ok;
  periodic(st, NS, 0.004, 0.005, 0.01);
  plate_init(&p, st, NS);
  rc = shw_graded_stop(&p, TD_M0, NF, f, dc, xs, xp, err);
  check(rc == SHW_OK && xs[0] == -1.0 && xp[0] == -1.0 && xs[1] > 0 && xs[2] > 0,
        "shw_graded_stop: a pass-band frequency never stops (-1), gap frequencies do", "rc %d, x_stop %g %g %g", rc, xs[0],
        xs[1], xs[2]);
  /* the contract: |u| = delta_c at x_stop (to the linear interpolation over 0.5 mm), below it after */
  ok = rc == SHW_OK;
  for (j = 1; ok && j < NF; j++) {
    double k;
    worst = fmax(worst, fabs(td_absu(&p, f[j], xs[j]) / dc - 1.0));
    for (k = 0.001; k < 0.1; k += 0.0013) ok = ok && td_absu(&p, f[j], xs[j] + k) < dc;
  }
  check(ok && worst < 0.05, "shw_graded_stop: |u(x_stop, 0)| = delta_c, and below delta_c at 76 later points",
        "worst | |u| / delta_c - 1 | = %.3g", worst);
  /* against the uniform array's own decay: exp(-Im k (x - x0)) reaches
  ** delta_c at x0 + ln(1/dc) / Im k; the entrance field (|1 + r| ~ 1) and
  ** the in-cell modulation shift it by at most about a cell */
  shw_stub_cell(&p, NS / 2, &c, err);
  shw_cell_imk(&c, TD_M0 == 0 ? SHW_GRADED_M0 : abs(TD_M0), 0.0, NF, f, imk, err);  /* the model of x_stop_pred (issue 10) */
  ok = rc == SHW_OK;
  for (j = 1; j < NF; j++) {
    double x_an = log(1.0 / dc) / imk[j];
    ok = ok && fabs(xs[j] - x_an) < 0.012 && fabs(xp[j] - x_an) < 1e-9;
  }
  check(ok && xs[2] < xs[1], "shw_graded_stop: in a uniform array x_stop = ln(1/delta_c) / Im k to 12 mm, and x_stop_pred exactly",
        "x_stop %.4f %.4f m, ln(100)/Im k %.4f %.4f m, predicted %.4f %.4f m", xs[1], xs[2], log(1 / dc) / imk[1],
        log(1 / dc) / imk[2], xp[1], xp[2]);
  /* translation: the same plate 0.3 m upstream (across x2 = 0) stops 0.3 m earlier */
  for (j = 0; j < NS; j++) { sh[j] = st[j]; sh[j].x += shift; }
  plate_init(&q, sh, NS);
  rc = shw_graded_stop(&q, TD_M0, NF, f, dc, ys, NULL, err);
  check(rc == SHW_OK && ys[0] == -1.0 && fabs(ys[1] - xs[1] - shift) < 1e-6 && fabs(ys[2] - xs[2] - shift) < 1e-6,
        "shw_graded_stop: a plate moved by -0.3 m (stubs at x2 < 0) stops 0.3 m earlier", "shift %.9f %.9f m",
        ys[1] - xs[1], ys[2] - xs[2]);
  check(shw_graded_stop(&p, TD_M0, NF, f, 1.0, xs, NULL, err) == SHW_EINPUT && strstr(err, "delta_c"),
        "shw_graded_stop: delta_c = 1 is refused", "%s", err);
}

/* ---------------------------------------------------------------------- */
/* shw_design_run (issue 11)                                              */
/* ---------------------------------------------------------------------- */

static void design_test_pieces(void)
{
  double v[6] = {1, 3, 2, 4, 0.5, 5}, w[6], fe = 0.0, f2 = 0.0, g = 0.0;
  int c[6], rc, ng = 0;
  shw_design_opts o;
  dsg D;
  shw_gap *gp = NULL;
  shw_cell cell;
  char err[SHW_ERRLEN];
  /* the least-squares monotone fit of 1 3 2 4 0.5 5 pools (3, 2, 4, 0.5) into their mean 2.375 */
  dsg_isotonic(v, 6, w, c);
  check(v[0] == 1 && v[1] == 2.375 && v[4] == 2.375 && v[5] == 5,
        "design: pool-adjacent-violators gives the least-squares monotone fit", "%g %g %g %g %g %g", v[0], v[1], v[2], v[3], v[4], v[5]);
  /* the gap edge of the band-edge rule against shw_gaps' lower edge (the maximum of band 1 over k, a
  ** different path): below c / (4h) = 312 kHz every band is symmetric, so gap 1 is the symmetric one */
  shw_design_opts_default(&o);
  memset(&D, 0, sizeof D);
  D.o = &o;
  shw_opts_default(&D.bo);
  D.bo.N = o.N; D.bo.Ns = -1; D.bo.fmax = 400e3;
  rc = dsg_band_top(&D, 0.004, &fe, err);
  dsg_cell(&D, 0.004, &cell);
  if (rc == SHW_OK) rc = shw_gaps(&cell, &D.bo, 0.0, 1.0, 11, &gp, &ng, err);
  check(rc == SHW_OK && ng >= 1 && gp[0].band == 1 && relerr(fe, gp[0].lo) < 1e-7,
        "design: f_lo(d = 4 mm) at k = pi/l is shw_gaps' lower edge of gap 1 (N = 8)", "%.3f Hz vs %.3f Hz", fe,
        ng ? gp[0].lo : 0.0);
  free(gp);
  /* the inverse edge map: f_lo(f_lo^-1(100 kHz)) = 100 kHz */
  for (D.ntab = 0; D.ntab < DSG_NTAB; D.ntab++) {
    D.gtab[D.ntab] = 0.008 * D.ntab / (DSG_NTAB - 1.0);
    dsg_band_top(&D, D.gtab[D.ntab], &D.ftab[D.ntab], err);
  }
  rc = dsg_invert(&D, 100e3, &g, err);
  if (rc == SHW_OK) rc = dsg_band_top(&D, g, &f2, err);
  check(rc == SHW_OK && fabs(f2 - 100e3) < 1e-6 && g > 0.003 && g < 0.0035, "design: f_lo^-1 inverts the gap edge",
        "g = %.9f m, f_lo(g) = %.6f Hz", g, f2);
  {  /* the Gauss-Newton normal equations: the Cholesky solve of the 1-D Laplacian (tridiag -1 2 -1) with
     ** b = (1, 0, 0, 0, 1), whose solution is all ones; and a matrix that is not positive definite is refused */
    double A[25], b[5] = {1, 0, 0, 0, 1}, B[4] = {1, 2, 2, 1}, bb[2] = {1, 1}, e = 0.0;
    int i, j, ok;
    for (i = 0; i < 5; i++)
      for (j = 0; j < 5; j++) A[i * 5 + j] = i == j ? 2.0 : (abs(i - j) == 1 ? -1.0 : 0.0);
    ok = dsg_cholesky(A, b, 5);
    for (i = 0; i < 5; i++) e = fmax(e, fabs(b[i] - 1.0));
    check(ok && e < 1e-14 && !dsg_cholesky(B, bb, 2), "design: the Cholesky solve of the normal equations",
          "max |x - 1| = %.1e", e);
  }
}

/* The smooth residual of the Gauss-Newton polish, r = ln(|u(x_target)| / delta_c),
** vanishes where the simulated stop is the target: fed Case 1's own stop
** map, it is zero to rounding at every frequency (the quantity the polish
** drives to zero is the one whose last crossing of delta_c is x_stop). */
static void design_test_lnres(void)
{
  enum { NT = 16 };
  shw_stub pre[SHW_PRESET_NSTUBS];
  shw_plate p;
  shw_design_opts o;
  shw_design R;
  dsg D;
  double f[NT], x[NT], u[NT], r[NT], worst = 0.0;
  int use[NT], i, rc;
  char err[SHW_ERRLEN];
  shw_plate_preset(1, &p, pre, err);
  for (i = 0; i < NT; i++) { f[i] = 70e3 + 5e3 * i; use[i] = 1; }
  rc = shw_graded_stop(&p, TD_M0_GN, NT, f, 0.01, x, NULL, err);
  shw_design_opts_default(&o);
  memset(&D, 0, sizeof D);
  memset(&R, 0, sizeof R);
  R.nf = NT; R.f = f; R.x_target = x;
  D.o = &o; D.R = &R; D.use = use; D.nuse = NT; D.u_at = u;
  if (rc == SHW_OK) rc = stop_sampled(&p, 0.0, TD_M0_GN, NT, f, 0.01, NULL, x, u, err);
  if (rc == SHW_OK) dsg_lnres(&D, r);
  for (i = 0; rc == SHW_OK && i < NT; i++) worst = fmax(worst, fabs(r[i]));
  check(rc == SHW_OK && worst < 1e-9, "design: ln(|u(x_target)| / delta_c) = 0 at Case 1's own stop map",
        "max |r| = %.1e", worst);
}

/* Case 1 back from its own stop map (the check): the full 1 kHz
** map, 70-145 kHz, at the truncation TD_M0_GN (the default truncation: see
** README), with a tolerance of 0.2 mm: tighter than the corrections reach
** (0.99 mm), so the Gauss-Newton polish must do the rest (about 3.5 s). */
static void design_test_case1(void)
{
  enum { NT = 76 };
  shw_stub pre[SHW_PRESET_NSTUBS];
  shw_plate p;
  shw_design_opts o;
  shw_design *d = NULL;
  double f[NT], x[NT], xlo = 1e9, xhi = -1e9, worst = 0.0, wx = 0.0, wall = 0.0;
  char err[SHW_ERRLEN];
  int i, rc, ok = 1;
  shw_plate_preset(1, &p, pre, err);
  for (i = 0; i < NT; i++) f[i] = 70e3 + 1e3 * i;
  rc = shw_graded_stop(&p, TD_M0_GN, NT, f, 0.01, x, NULL, err);
  for (i = 0; i < NT; i++) { ok = ok && x[i] > 0; xlo = fmin(xlo, x[i]); xhi = fmax(xhi, x[i]); }
  check(rc == SHW_OK && ok && xhi > 0.9 && xlo < 0.25, "design: the target is Case 1's simulated stop map, 70-145 kHz every kHz",
        "x_stop from %.4f to %.4f m", xhi, xlo);
  shw_design_opts_default(&o);
  o.M0 = TD_M0_GN;
  o.tol = 0.2e-3;
  if (rc == SHW_OK) rc = shw_design_run(&o, NT, f, x, &d, err);
  ok = rc == SHW_OK && d->nstubs == SHW_PRESET_NSTUBS;
  for (i = 0; ok && i < d->nstubs; i++) {
    const shw_stub *s = &d->stubs[i];
    ok = s->x == pre[i].x && s->w_up == 0.005 && s->w_down == 0.005 && s->d_up == s->d_down;
    if (s->x >= xlo && s->x <= xhi && fabs(s->d_up - pre[i].d_up) > worst) { worst = fabs(s->d_up - pre[i].d_up); wx = s->x; }
    wall = fmax(wall, fabs(s->d_up - pre[i].d_up));
  }
  check(ok && worst < 0.02 * 0.008, "design: Case 1's map gives back d_j = 0.8 l j / 100 to 2% of 0.8 l where the stops are",
        "max |d - d_j| = %.5f mm (%.4f%% of 0.8 l) at x2 = %.3f m", 1e3 * worst, 100 * worst / 0.008, wx);
  check(ok && d->met && d->residual < 0.005 && d->residual_rule > 0.05,
        "design: Case 1's map met to 5 mm after corrections (the band-edge rule alone misses by the decay length)",
        "residual %.4f mm (band-edge rule %.1f mm), design %d", ok ? 1e3 * d->residual : -1.0, ok ? 1e3 * d->residual_rule : -1.0,
        ok ? d->iterations : -1);
  check(ok && d->met && d->residual <= o.tol && d->iterations > o.maxit && wall < 1e-4 * 0.008,
        "design: the Gauss-Newton polish meets 0.2 mm and brings all 100 heights back to 1e-4 of 0.8 l",
        "residual %.4f mm from design %d (after the %d corrections), max |d - d_j| = %.2e m over the plate",
        ok ? 1e3 * d->residual : -1.0, ok ? d->iterations : -1, o.maxit, wall);
  shw_design_free(d);
}

/* The linear target 80 kHz at 0.70 m to 120 kHz at 0.30 m (the issue's
** check), designed on the 21 points of --linear and checked at every 1 kHz
** between by a simulation of its own (truncation TD_M0). */
static void design_test_linear(void)
{
  enum { NT = 21, NC = 41 };
  shw_design_opts o;
  shw_design *d = NULL;
  shw_plate p;
  double f[NT], x[NT], fc[NC], xc[NC], worst = 0.0, fw = 0.0;
  char err[SHW_ERRLEN];
  int i, rc, mono = 1;
  for (i = 0; i < NT; i++) { f[i] = 80e3 + 2e3 * i; x[i] = 0.70 - 0.02 * i; }
  shw_design_opts_default(&o);
  o.M0 = TD_M0;
  rc = shw_design_run(&o, NT, f, x, &d, err);
  if (rc == SHW_OK) {
    plate_init(&p, d->stubs, d->nstubs);
    for (i = 0; i < NC; i++) fc[i] = 80e3 + 1e3 * i;
    rc = shw_graded_stop(&p, TD_M0, NC, fc, 0.01, xc, NULL, err);
    for (i = 0; rc == SHW_OK && i < NC; i++) {
      double m = xc[i] < 0 ? 1.0 : fabs(xc[i] - (0.70 - 0.01 * i));
      if (m > worst) { worst = m; fw = fc[i]; }
    }
    for (i = 1; i < d->nstubs; i++) mono = mono && d->stubs[i].d_up >= d->stubs[i - 1].d_up && d->stubs[i].d_up <= 0.008;
  }
  check(rc == SHW_OK && d->met && mono && worst < 0.005,
        "design: the linear map 80 kHz at 0.70 m to 120 kHz at 0.30 m is met to 5 mm at every kHz between, monotone heights <= 0.8 l",
        "max miss %.2f mm at %.0f Hz (design residual %.2f mm)", 1e3 * worst, fw, rc == SHW_OK ? 1e3 * d->residual : -1.0);
  shw_design_free(d);
}

/* Targets that cannot be met are reported (met = 0, why), not silently missed. */
static void design_test_impossible(void)
{
  shw_design_opts o;
  shw_design *d = NULL;
  double fa[2] = {165e3, 170e3}, xa[2] = {0.3, 0.2}, fb[2] = {50e3, 55e3}, xb[2] = {0.6, 0.5};
  double fr[3] = {90e3, 100e3, 110e3}, xr[3] = {0.4, 0.6, 0.3};
  char err[SHW_ERRLEN];
  int rc;
  shw_design_opts_default(&o);
  o.M0 = TD_M0;
  o.maxit = 2;
  rc = shw_design_run(&o, 2, fa, xa, &d, err);
  check(rc == SHW_OK && !d->met && strstr(d->why, "above every local gap edge") && fabs(d->f_edge_max - 156.11e3) < 20,
        "design: frequencies above c / (2l) = 156.1 kHz are reported as above every local gap", "%s", rc == SHW_OK ? d->why : err);
  shw_design_free(d);
  rc = shw_design_run(&o, 2, fb, xb, &d, err);
  check(rc == SHW_OK && !d->met && strstr(d->why, "below the gap edge of the largest stub"),
        "design: frequencies below f_lo(dmax) are reported", "%s", rc == SHW_OK ? d->why : err);
  shw_design_free(d);
  rc = shw_design_run(&o, 3, fr, xr, &d, err);
  check(rc == SHW_OK && !d->met && strstr(d->why, "non-monotone") && strstr(d->why, "100 kHz"),
        "design: a map whose x_stop rises with f is reported as needing non-monotone stubs", "%s", rc == SHW_OK ? d->why : err);
  shw_design_free(d);
  {  /* one unreachable point does not spoil the others: the reachable ones decide the best design */
    double fm[3] = {100e3, 110e3, 170e3}, xm[3] = {0.5, 0.42, 0.2};
    o.maxit = 8;
    rc = shw_design_run(&o, 3, fm, xm, &d, err);
    check(rc == SHW_OK && !d->met && strstr(d->why, "1 target frequency from 170 kHz up lies above") &&
              fabs(d->x_stop[0] - 0.5) < 0.005 && fabs(d->x_stop[1] - 0.42) < 0.005,
          "design: with one point above every gap the others are still met to 5 mm, and that point reported",
          "x_stop %.4f %.4f m; %s", rc == SHW_OK ? d->x_stop[0] : -1.0, rc == SHW_OK ? d->x_stop[1] : -1.0, rc == SHW_OK ? d->why : err);
    shw_design_free(d);
    o.maxit = 2;
  }
  xb[0] = 1.6; xb[1] = 1.5; fb[0] = 90e3; fb[1] = 100e3;
  rc = shw_design_run(&o, 2, fb, xb, &d, err);
  check(rc == SHW_OK && !d->met && strstr(d->why, "outside the stubs (0 to 1 m)"),
        "design: a stop wanted past the last stub (1.5 m of a 1 m array) is reported", "%s", rc == SHW_OK ? d->why : err);
  shw_design_free(d);
  fr[1] = 90e3;
  check(shw_design_run(&o, 3, fr, xr, &d, err) == SHW_EINPUT && strstr(err, "same f"),
        "design: two target points at one frequency are refused", "%s", err);
}

/* The design command: files, columns, the residual line, errors. */
static void design_test_cli(void)
{
  shw_stub *st = NULL;
  int rc, ns = 0;
  char err[SHW_ERRLEN];
  write_file("test_dt.csv", "f_Hz,x_stop_m\n170e3,0.2\n165e3,0.3\n");
  rc = run("design --target test_dt.csv --quiet --out test_do.csv --stubs-out test_ds.csv --svg test_dv.svg", "test_stdout.txt",
           "test_stderr.txt");
  check(rc == 0 && file_contains("test_do.csv", "f_Hz,x_target_m,x_stop_m,x_stop_pred_m\n165000,0.3,") && file_lines("test_do.csv") == 3 &&
            file_contains("test_stderr.txt", "residual max |x_stop - x_target|") &&
            file_contains("test_stderr.txt", "the target cannot be met: 2 target frequencies from 165 kHz up") &&
            file_contains("test_dv.svg", "</svg>") && file_contains("test_dv.svg", "predicted") && file_size("test_stdout.txt") == 0,
        "design --target: CSV f_Hz,x_target_m,x_stop_m,x_stop_pred_m in ascending f, SVG, residual and 'cannot be met' on stderr, exit 0",
        "exit %d", rc);
  rc = shw_stubs_read("test_ds.csv", &st, &ns, err);
  check(rc == SHW_OK && ns == 100 && st[0].x == 0.005 && st[99].x == 0.995 && st[99].w_up == 0.005 &&
            file_contains("test_ds.csv", "x_center_m,d_up_m,w_up_m,d_down_m,w_down_m\n"),
        "design --stubs-out: a stub file that graded --stubs reads, 100 stubs at (j - 1/2) l", "rc %d, %d stubs", rc, ns);
  free(st);
  remove("test_do.csv");
  rc = run("design --linear 80e3:0.7,120e3:0.3 --grade w --w 0.004 --out test_do.csv", "test_stdout.txt", "test_stderr.txt");
  check(rc == 2 && file_contains("test_stderr.txt", "--w") && file_size("test_do.csv") < 0 && file_size("test_stdout.txt") == 0,
        "design --grade w --w: exit 2 naming --w, nothing written", "exit %d", rc);
  rc = run("design --linear 80e3:0.7 --out test_do.csv", "test_stdout.txt", "test_stderr.txt");
  check(rc == 2 && file_contains("test_stderr.txt", "--linear") && file_size("test_do.csv") < 0,
        "design --linear with one point: exit 2 naming --linear", "exit %d", rc);
  write_file("test_dt.csv", "f_Hz,x_stop_m\n80e3,0.7\n90e3,zero\n");
  rc = run("design --target test_dt.csv --out test_do.csv", "test_stdout.txt", "test_stderr.txt");
  check(rc == 2 && file_contains("test_stderr.txt", "--target: line 3") && file_size("test_do.csv") < 0,
        "design --target with a malformed line: exit 2 naming the line", "exit %d", rc);
  rc = run("design --target test_dt.csv --linear 80e3:0.7,120e3:0.3 --out test_do.csv", "test_stdout.txt", "test_stderr.txt");
  check(rc == 2 && file_contains("test_stderr.txt", "one of --target") && file_size("test_do.csv") < 0,
        "design with both --target and --linear: exit 2", "exit %d", rc);
  remove("test_dt.csv"); remove("test_do.csv"); remove("test_ds.csv"); remove("test_dv.svg");
  remove("test_stdout.txt"); remove("test_stderr.txt");
}

static void run_design_tests(void)
{
  design_test_stop();
  design_test_pieces();
  design_test_lnres();
  design_test_case1();
  design_test_linear();
  design_test_impossible();
  design_test_cli();
}
