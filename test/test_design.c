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
  shw_cell_decay(&c, TD_M0, NF, f, imk, NULL, err);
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

static void run_design_tests(void)
{
  design_test_stop();
}
