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

static void run_perf_tests(void)
{
  test_perf_cg_tof_many();
  test_perf_bloch_cg_freqs();
}
