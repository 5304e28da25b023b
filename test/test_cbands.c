/* SPDX-License-Identifier: MIT */
/*
** test_cbands.c -- issue 10: the complex band structure of one cell
** (shw_cell_cbands, shw_cell_imk) and material loss (mu -> mu (1 + i eta))
** in the graded plate and the pulses.  #included from test_shwave.c after
** test_graded.c and test_pulse.c (it uses their plate helpers).
*/

/* kl/pi folded into the reduced zone [0, 1], as re_kl_over_pi. */
static double cb_fold(double x)
{
  x = fmod(fabs(x), 2.0);
  return x > 1.0 ? 2.0 - x : x;
}

/* The flat plate (no stubs): the Bloch waves are the SH_n modes,
** k_n = sqrt(k^2 - (n pi / 2h)^2), real (travelling) or imaginary; with
** loss k = omega / (c sqrt(1 + i eta)). */
static void cb_test_flat(void)
{
  static const double fs[2] = {100e3, 400e3}, etas[2] = {0.0, 1e-2};
  shw_cell c;
  shw_bloch w[4];
  char err[SHW_ERRLEN];
  double worst_re = 0.0, worst_im = 0.0, worst_loss = 0.0;
  int i, n, rc = SHW_OK, par_ok = 1, e;
  shw_cell_default(&c);
  c.d_up = c.d_down = c.w_up = c.w_down = 0.0;
  for (i = 0; i < 2 && rc == SHW_OK; i++) {
    double k = 2 * PI * fs[i] / sqrt(c.mu / c.rho);
    if ((rc = shw_cell_cbands(&c, 0, 0.0, 1, &fs[i], 4, w, err)) != SHW_OK) break;
    for (n = 0; n < 4; n++) {  /* SH_n: the wave nearest its analytic k */
      double kc = n * PI / (2 * c.h), z = k * k - kc * kc, dbest = HUGE_VAL;
      int j, best = 0;
      for (j = 0; j < 4; j++) {
        double dr = z > 0 ? fabs(w[j].re_kl_over_pi - cb_fold(sqrt(z) * c.l / PI)) + w[j].im_k : relerr(w[j].im_k, sqrt(-z));
        if (dr < dbest) { dbest = dr; best = j; }
      }
      if (z > 0) worst_re = fmax(worst_re, dbest);
      else worst_im = fmax(worst_im, dbest);
      if (w[best].parity != (n % 2 ? 'A' : 'S')) par_ok = 0;
    }
  }
  check(rc == SHW_OK && worst_re < 1e-10 && worst_im < 1e-8 && par_ok, "cbands, flat plate: the SH_n wavenumbers, real and imaginary",
        "SH0-SH3 at 100 and 400 kHz: |d(kl/pi)| %.1e (travelling), rel. |d Im k| %.1e (evanescent), parities S/A", worst_re, worst_im);
  for (e = 1; e < 2 && rc == SHW_OK; e++) {
    double f = 100e3, k0 = 2 * PI * f / sqrt(c.mu / c.rho);
    cx k = grd_kloss(k0, etas[e]);
    if ((rc = shw_cell_cbands(&c, 0, etas[e], 1, &f, 1, w, err)) != SHW_OK) break;
    worst_loss = fmax(relerr(w[0].im_k, -k.im), fabs(w[0].re_kl_over_pi - cb_fold(k.re * c.l / PI)));
    check(worst_loss < 1e-10 && k.im < 0 && w[0].flux > 0.99, "cbands, lossy flat plate: SH0 has the analytic complex k = omega / (c sqrt(1 + i E))",
          "E = 0.01, 100 kHz: Im k = %.9g 1/m (analytic %.9g), flux %.6f", w[0].im_k, -k.im, w[0].flux);
  }
  if (rc != SHW_OK) check(0, "cbands, flat plate", "%s", err);
}

/* Every travelling wave of cbands is a root of the band solver at its k
** (two independent formulations: the graded plate's step matching and the
** paper's Bloch-Fourier matched system). */
static void cb_test_vs_bands(void)
{
  static const double fs[5] = {40e3, 90e3, 125e3, 175e3, 450e3};
  shw_cell c;
  shw_opts o;
  shw_bloch w[4];
  char err[SHW_ERRLEN];
  double worst = 0.0, worst80 = 0.0;
  int i, j, q, nprop = 0, rc = SHW_OK, ok = 1, N, nA = 0;
  shw_cell_default(&c);
  shw_opts_default(&o);
  o.fmax = 600e3;
  for (i = 0; i < 5 && rc == SHW_OK; i++) {
    o.fmax = 1.1 * fs[i];                       /* the roots near f only */
    if ((rc = shw_cell_cbands(&c, 0, 0.0, 1, &fs[i], 4, w, err)) != SHW_OK) break;
    for (j = 0; j < 4 && rc == SHW_OK; j++) {
      double rel[3], x, y, z;
      if (w[j].im_k != 0.0) continue;
      nprop++;
      nA += w[j].parity == 'A';
      for (N = 20, q = 0; q < 3; N *= 2, q++) {  /* the band solver at N = 20, 40, 80 */
        shw_root *r;
        int nr, t;
        double best = 1e300;
        o.N = N;
        if ((rc = shw_roots(&c, w[j].re_kl_over_pi, &o, &r, &nr, NULL, err)) != SHW_OK) break;
        for (t = 0; t < nr; t++)
          if (r[t].parity == w[j].parity && fabs(r[t].f - fs[i]) < fabs(best)) best = r[t].f - fs[i];
        free(r);
        rel[q] = best / fs[i];
      }
      if (rc != SHW_OK) break;
      x = rel[0]; y = rel[1]; z = rel[2];          /* Aitken: the band solver's N -> infinity */
      if (!(fabs(z) < fabs(y) && fabs(y) < fabs(x))) ok = 0;
      worst80 = fmax(worst80, fabs(z));
      worst = fmax(worst, fabs(z - (z - y) * (z - y) / ((z - y) - (y - x))));
      if (!(w[j].flux > 0.0)) ok = 0;
    }
  }
  check(rc == SHW_OK && nprop >= 6 && nA >= 1 && ok && worst80 < 1e-4 && worst < 3e-5,
        "cbands: every travelling Bloch wave is a root of the band solver at its k",
        "%d travelling waves (%d A) at 40-450 kHz: |f_roots(k) - f| / f shrinks with N, %.1e at N = 80, %.1e extrapolated (M0 = 32); "
        "all with flux > 0", nprop, nA, worst80, worst);
  if (rc != SHW_OK) printf("# %s\n", err);
}

/* Inside a gap, Im k of the least evanescent symmetric wave is the slope of
** ln |u| along a 40-cell stack computed by the graded solver; issue 4's
** one-mode model (shw_cell_decay) for comparison. */
static void cb_test_stack_slope(void)
{
  shw_stub st[40];
  shw_plate p;
  shw_cell c;
  shw_graded *g;
  char err[SHW_ERRLEN];
  double f = 146e3, imk = 0, imk1 = 0, slope = 0;
  int rc;
  periodic(st, 40, 0.002, 0.005, 0.01);
  plate_init(&p, st, 40);
  rc = shw_stub_cell(&p, 20, &c, err);
  if (rc == SHW_OK) rc = shw_cell_imk(&c, 0, 0.0, 1, &f, &imk, err);
  if (rc == SHW_OK) rc = shw_cell_decay(&c, 0, 1, &f, &imk1, NULL, err);
  if (rc == SHW_OK && (rc = shw_graded_solve(&p, f, 0, &g, err)) == SHW_OK) {
    slope = ln_u_slope(g, 0.01, 5, 25);  /* test_pulse.c */
    shw_graded_free(g);
  }
  check(rc == SHW_OK && relerr(imk, -slope) < 1e-4, "cbands: Im k in a gap equals the slope of ln|u| along a 40-cell graded stack",
        "146 kHz, Fig. 2(b) cells: Im k = %.6f 1/m, slope %.6f 1/m (rel. diff %.1e; one-mode model %.6f)", imk, -slope,
        relerr(imk, -slope), imk1);
}

/* With loss every forward wave decays and carries power forwards; the
** decay of the travelling wave grows linearly from 0 with eta. */
static void cb_test_loss_waves(void)
{
  shw_cell c;
  shw_bloch w[2][4];
  char err[SHW_ERRLEN];
  double f = 100e3, r1, r2;
  int j, rc, ok = 1;
  shw_cell_default(&c);
  rc = shw_cell_cbands(&c, 16, 1e-3, 1, &f, 4, w[0], err);
  if (rc == SHW_OK) rc = shw_cell_cbands(&c, 16, 1e-4, 1, &f, 4, w[1], err);
  for (j = 0; j < 4 && rc == SHW_OK; j++)
    if (!(w[0][j].im_k > 0 && w[0][j].flux >= 0 && w[1][j].im_k > 0)) ok = 0;
  r1 = rc == SHW_OK ? w[0][0].im_k / 1e-3 : 0;
  r2 = rc == SHW_OK ? w[1][0].im_k / 1e-4 : 0;
  check(rc == SHW_OK && ok && relerr(r1, r2) < 1e-3, "cbands with loss: forward waves decay and carry power forwards; Im k ~ E",
        "100 kHz travelling wave: Im k / E = %.6g (E = 1e-3), %.6g (E = 1e-4) 1/m", r1, r2);
}

/* Loss in the graded plate. */
static void cb_test_graded_loss(void)
{
  static const double fs[6] = {60e3, 80e3, 100e3, 120e3, 140e3, 170e3};
  shw_stub st[SHW_PRESET_NSTUBS], two[2];
  shw_plate p, q;
  char err[SHW_ERRLEN];
  double R0[6], T0[6], R1[6], T1[6], u0[12], u1[12], x1[2] = {0, 0}, x2[2] = {0.2, 0.5};
  double Amin = 1.0, lin = 0.0, Ra[6], Ta[6], Rb[6], Tb[6];
  int i, rc;
  shw_plate_preset(1, &p, st, NULL);
  /* eta = 0 takes the lossless code: the same bits */
  rc = shw_graded_sweep(&p, 16, 3, fs, 2, x1, x2, u0, R0, T0, err);
  if (rc == SHW_OK) rc = shw_graded_sweep_eta(&p, 0.0, 16, 3, fs, 2, x1, x2, u1, R1, T1, err);
  check(rc == SHW_OK && !memcmp(u0, u1, sizeof(double) * 6) && !memcmp(R0, R1, sizeof(double) * 3) && !memcmp(T0, T1, sizeof(double) * 3),
        "loss: eta = 0 gives the lossless results bit for bit", "case 1, 3 frequencies, M0 = 16");
  /* A >= 0, and A -> 0 linearly in eta */
  if (rc == SHW_OK) rc = shw_graded_sweep_eta(&p, 1e-2, -8, 6, fs, 0, NULL, NULL, NULL, R1, T1, err);
  for (i = 0; i < 6 && rc == SHW_OK; i++) Amin = fmin(Amin, 1.0 - R1[i] - T1[i]);
  if (rc == SHW_OK) rc = shw_graded_sweep_eta(&p, 1e-6, -8, 6, fs, 0, NULL, NULL, NULL, Ra, Ta, err);
  if (rc == SHW_OK) rc = shw_graded_sweep_eta(&p, 2e-6, -8, 6, fs, 0, NULL, NULL, NULL, Rb, Tb, err);
  for (i = 0; i < 6 && rc == SHW_OK; i++) {
    double a1 = 1.0 - Ra[i] - Ta[i], a2 = 1.0 - Rb[i] - Tb[i];
    Amin = fmin(Amin, a1);
    lin = fmax(lin, fabs(a2 / a1 - 2.0) / 2.0);
  }
  check(rc == SHW_OK && Amin > 0 && lin < 1e-3, "loss: the absorbed fraction A = 1 - R - T is >= 0 and -> 0 linearly in E",
        "case 1, 60-170 kHz, E = 1e-6, 2e-6, 1e-2: min A = %.3g, |A(2E) / A(E) / 2 - 1| <= %.1e", Amin, lin);
  /* two stubs of negligible height 0.4 m apart: a flat lossy plate between X_0 and X_last,
  ** A = 1 - exp(-2 |Im k| (X_last - X_0)), R = 0 */
  two[0].x = 0.0; two[1].x = 0.4;
  for (i = 0; i < 2; i++) { two[i].d_up = two[i].d_down = 1e-12; two[i].w_up = two[i].w_down = 0.002; }
  plate_init(&q, two, 2);
  if (rc == SHW_OK) rc = shw_graded_sweep_eta(&q, 1e-2, 16, 2, fs, 0, NULL, NULL, NULL, R1, T1, err);
  if (rc == SHW_OK) {
    double worst = 0.0, L = 0.4 + 0.002;
    for (i = 0; i < 2; i++) {
      cx k = grd_kloss(2 * PI * fs[i] / sqrt(q.mu / q.rho), 1e-2);
      worst = fmax(worst, relerr(1.0 - R1[i] - T1[i], 1.0 - exp(2 * k.im * L)) + fabs(R1[i]));
    }
    check(worst < 1e-6, "loss: R, T referred to the first and last stub edge; a flat stretch absorbs 1 - exp(-2 |Im k| L)",
          "E = 0.01, L = 0.402 m, 60 and 80 kHz: rel. error %.1e", worst);
  }
  /* the flat lossy plate: |u| decays as exp(Im k x2), Im k of SH0 with complex c */
  {
    shw_graded *g;
    plate_init(&q, NULL, 0);
    if (rc == SHW_OK && (rc = shw_graded_solve_eta(&q, 3e-3, 90e3, 16, &g, err)) == SHW_OK) {
      double worst = 0.0, xs[3] = {-0.3, 0.2, 0.7};
      cx k = grd_kloss(2 * PI * 90e3 / sqrt(q.mu / q.rho), 3e-3);
      for (i = 0; i < 3; i++) {
        double re, im;
        shw_graded_field(g, 0.001, xs[i], &re, &im, NULL);
        worst = fmax(worst, relerr(hypot(re, im), exp(k.im * xs[i])));
      }
      shw_graded_free(g);
      check(worst < 1e-12, "loss: the flat plate's SH0 decays with the analytic Im k of complex c",
            "E = 3e-3, 90 kHz, Im k = %.9g 1/m: max rel. error of |u| %.1e", k.im, worst);
    }
  }
  if (rc != SHW_OK) check(0, "loss in the graded plate", "%s", err);
}

/* A pulse through a lossy stack loses, frequency by frequency, the power A
** = 1 - R - T of the graded solver: from the spectra of the synthesized
** signals at a receiver before the stack (incident + reflected; the
** incident S e^{ik x_s} e^{-ik x} is known exactly) and one past it, R, T
** and A are formed as Part 13 defines them (at X_0, X_last) and compared. */
static void cb_test_pulse_loss(void)
{
  shw_stub st[10];
  shw_plate p;
  shw_pulse P;
  char err[SHW_ERRLEN];
  double eta = 1e-3, xrx[2] = {-0.03, 0.2}, x1[2] = {0.0, 0.0}, *u = NULL, X0, XL, H = 0.005;
  double worst_t = 0.0, worst_a = 0.0, Amin = 1.0, f3[3], R[3], T[3];
  cx *buf = NULL, *spec = NULL;
  int rc, i, r, jj[3];
  periodic(st, 10, 0.002, 0.002, 0.01);        /* stubs from x2 = X_0 = 0.004 to X_last = 0.096 */
  X0 = 0.004; XL = 0.096;
  plate_init(&p, st, 10);
  rc = shw_pulse_grid(&P, 80e3, 8, -0.05, 4e-4, err);
  if (rc == SHW_OK) {
    u = malloc(sizeof(double) * 2 * P.nt);
    buf = malloc(sizeof(cx) * P.nt);
    spec = malloc(sizeof(cx) * 6);
    if (!u || !buf || !spec) rc = SHW_ENOMEM;
  }
  if (rc == SHW_OK) rc = shw_pulse_run_eta(&p, eta, 16, &P, 2, x1, xrx, u, NULL, NULL, NULL, err);
  if (rc == SHW_OK) {
    for (i = 0; i < 3; i++) { jj[i] = P.j0 + P.nf / 2 + (i - 1) * (P.nf / 6); f3[i] = jj[i] / P.T; }
    rc = shw_graded_sweep_eta(&p, eta, 16, 3, f3, 0, NULL, NULL, NULL, R, T, err);
  }
  for (r = 0; r < 2 && rc == SHW_OK; r++) {    /* U(x_r) = A_j / (S e^{i k x_s}), A_j from bin j */
    for (i = 0; i < P.nt; i++) buf[i] = cx_make(u[(size_t)r * P.nt + i], 0.0);
    pls_fft(P.nt, buf, -1);                    /* bin j: (nt / T) A_j */
    for (i = 0; i < 3; i++) {
      cx k = grd_kloss(2 * PI * f3[i] / sqrt(p.mu / p.rho), eta);
      cx fac = cx_mul(pls_spectrum(P.f0, P.cycles, f3[i]), grd_expm(k, -P.x_source));
      spec[r * 3 + i] = cx_div(cx_scale(buf[jj[i] % P.nt], P.T / P.nt), fac);
    }
  }
  for (i = 0; i < 3 && rc == SHW_OK; i++) {
    cx k = grd_kloss(2 * PI * f3[i] / sqrt(p.mu / p.rho), eta), z = cx_mul(cx_make(1.0, eta), k);
    cx F0 = grd_expm(k, X0), Ginc = cx_sub(spec[i], grd_expm(k, xrx[0]));  /* reflected at x_u */
    cx G0 = cx_mul(Ginc, grd_expm(k, xrx[0] - X0));                       /* ... referred to X_0 */
    cx FL = cx_mul(spec[3 + i], grd_expm(k, XL - xrx[1]));                /* transmitted at X_last */
    double pin = z.re * H * (F0.re * F0.re + F0.im * F0.im);
    double Rp = (z.re * H * (G0.re * G0.re + G0.im * G0.im) + 2.0 * H * z.im * (G0.re * F0.im - G0.im * F0.re)) / pin;
    double Tp = z.re * H * (FL.re * FL.re + FL.im * FL.im) / pin, A = 1.0 - R[i] - T[i];
    worst_t = fmax(worst_t, relerr(Tp, T[i]));
    worst_a = fmax(worst_a, fabs((1.0 - Rp - Tp) - A));
    Amin = fmin(Amin, A);
  }
  /* the far receivers miss only the power of the evanescent near fields at X_0 and X_last (~E of
  ** it, absorbed just outside): A to ~1e-6 here */
  check(rc == SHW_OK && worst_t < 2e-5 && worst_a < 1e-5 && Amin > 1e-3,
        "loss: a pulse through a lossy stack loses, frequency by frequency, the A = 1 - R - T of graded",
        "10 cells, E = 1e-3, 80 kHz burst, 3 frequencies: A >= %.3g, |A_pulse - A| <= %.1e, T to %.1e", Amin, worst_a, worst_t);
  if (rc != SHW_OK && rc != SHW_ENOMEM) printf("# %s\n", err);
  free(u); free(buf); free(spec);
}

/* The commands: cbands (CSV columns, SVG, bad input), --eta. */
static void cb_test_cli(void)
{
  int rc;
  rc = run("cbands --fmin 140e3 --fmax 150e3 --df 10e3 --modes 2 --quiet --out test_cb.csv --svg test_cb.svg", "test_stdout.txt", "test_stderr.txt");
  check(rc == 0 && file_lines("test_cb.csv") == 5 && file_contains("test_cb.csv", "f_Hz,mode,re_kl_over_pi,im_k_per_m,parity,flux\n140000,1,") &&
            file_contains("test_cb.svg", "<svg"),
        "cbands: CSV f_Hz,mode,re_kl_over_pi,im_k_per_m,parity,flux, SVG", "exit %d, %d lines", rc, file_lines("test_cb.csv"));
  rc = run("cbands --case 2 --M0 4 --fmin 100e3 --fmax 110e3 --df 10e3 --quiet --out test_cb.csv --svg test_cb.svg", "test_stdout.txt", "test_stderr.txt");
  check(rc == 0 && file_lines("test_cb.csv") == 201 && file_contains("test_cb.csv", "x_m,f_Hz,im_k_per_m\n") && file_contains("test_cb.svg", "<svg"),
        "cbands --case 2: CSV x_m,f_Hz,im_k_per_m of every stub's cell, heat-map SVG", "exit %d", rc);
  remove("test_cb.csv");
  rc = run("bands --eta 1e-3 --out test_cb.csv", "test_stdout.txt", "test_stderr.txt");
  check(rc == 2 && file_contains("test_stderr.txt", "cbands") && file_size("test_cb.csv") < 0, "bands --eta is refused, naming cbands, no output",
        "exit %d", rc);
  rc = run("gaps --eta 1e-3 --out test_cb.csv", "test_stdout.txt", "test_stderr.txt");
  check(rc == 2 && file_contains("test_stderr.txt", "cbands") && file_size("test_cb.csv") < 0, "gaps --eta is refused, naming cbands, no output", "exit %d", rc);
  rc = run("roots --eta 1e-3", "test_stdout.txt", "test_stderr.txt");
  check(rc == 2 && file_contains("test_stderr.txt", "cbands") && file_size("test_stdout.txt") == 0, "roots --eta is refused, naming cbands", "exit %d", rc);
  rc = run("cbands --eta 2 --out test_cb.csv", "test_stdout.txt", "test_stderr.txt");
  check(rc == 2 && file_contains("test_stderr.txt", "--eta") && file_size("test_cb.csv") < 0, "cbands --eta 2: out of range, exit 2", "exit %d", rc);
  rc = run("cbands --modes 40 --out test_cb.csv", "test_stdout.txt", "test_stderr.txt");
  check(rc == 2 && file_contains("test_stderr.txt", "--modes") && file_size("test_cb.csv") < 0, "cbands --modes beyond the truncation: exit 2", "exit %d", rc);
  rc = run("graded --case 1 --fmin 100e3 --fmax 100e3 --receivers 0.3 --eta 1e-3 --quiet --out test_cb.csv", "test_stdout.txt", "test_stderr.txt");
  check(rc == 0 && file_contains("test_cb.csv", "f_Hz,u_at_0.3m,R,T,absorbed\n100000,"), "graded --eta: adds the column absorbed", "exit %d", rc);
  rc = run("graded --case 1 --fmin 90e3 --fmax 100e3 --df 10e3 --quiet --out test_cb1.csv", "test_stdout.txt", "test_stderr.txt");
  rc += run("graded --case 1 --fmin 90e3 --fmax 100e3 --df 10e3 --eta 0 --quiet --out test_cb.csv", "test_stdout.txt", "test_stderr.txt");
  check(rc == 0 && files_equal("test_cb.csv", "test_cb1.csv"), "graded --eta 0: today's output byte for byte", "exit %d", rc);
  remove("test_cb.csv"); remove("test_cb1.csv"); remove("test_cb.svg"); remove("test_stdout.txt"); remove("test_stderr.txt");
}

static void run_cbands_tests(void)
{
  cb_test_flat();
  cb_test_vs_bands();
  cb_test_stack_slope();
  cb_test_loss_waves();
  cb_test_graded_loss();
  cb_test_pulse_loss();
  cb_test_cli();
}
