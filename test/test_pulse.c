/* SPDX-License-Identifier: MIT */
/*
** test_pulse.c -- tests of Part 14 of shwave.c (pulses by Fourier synthesis,
** local Bloch waves of a graded plate) and of the pulse and cg commands and
** graded --stop's predicted column.  #included by test_shwave.c after
** test_graded.c (it uses check(), run(), plate_init(), periodic(), ...);
** run by make test.
*/

/* ---------------------------------------------------------------------- */
/* Helpers                                                                */
/* ---------------------------------------------------------------------- */

/* ds/dt of the burst, in closed form. */
static double burst_dot(double f0, double cycles, double t)
{
  double sg = cycles / (4.0 * f0), tau = t - PLS_Z * sg, w0 = 2.0 * PI * f0;
  return exp(-tau * tau / (2.0 * sg * sg)) * (w0 * cos(w0 * tau) - tau / (sg * sg) * sin(w0 * tau));
}

/* Reads column `col` (0-based) of a CSV file with a header into v[<= max]; returns the rows read. */
static int read_column(const char *path, int col, double *v, int max)
{
  FILE *f = fopen(path, "rb");
  char line[4096];
  int n = 0;
  if (!f) return -1;
  if (!fgets(line, sizeof line, f)) { fclose(f); return 0; }
  while (n < max && fgets(line, sizeof line, f)) {
    char *p = line;
    int c;
    for (c = 0; c < col && p; c++) { p = strchr(p, ','); if (p) p++; }
    v[n++] = (p && *p != ',' && *p != '\n') ? atof(p) : -1.0;
  }
  fclose(f);
  return n;
}

/* ---------------------------------------------------------------------- */
/* The pieces: burst, grid, FFT                                           */
/* ---------------------------------------------------------------------- */

static void pulse_test_pieces(void)
{
  shw_pulse P;
  char err[SHW_ERRLEN];
  cx a[64], b[64];
  double worst = 0.0, sg, a_hz, s0, smax = 0.0, t;
  int i, j, rc;
  /* the FFT against the direct sum */
  for (i = 0; i < 64; i++) a[i] = b[i] = cx_make(sin(1.3 * i * i + 0.2), cos(0.7 * i) - 0.1 * i);
  pls_fft(64, a, +1);
  for (j = 0; j < 64; j++) {
    double re = 0, im = 0;
    for (i = 0; i < 64; i++) {
      double ph = 2 * PI * (double)i * j / 64;
      re += b[i].re * cos(ph) - b[i].im * sin(ph);
      im += b[i].re * sin(ph) + b[i].im * cos(ph);
    }
    worst = fmax(worst, hypot(a[j].re - re, a[j].im - im));
  }
  check(worst < 1e-11, "pulse: radix-2 FFT equals the direct sum (n = 64)", "max |error| %.1e", worst);
  /* the grid: band [f0 - a, f0 + a] with a = sqrt(2 ln 1e6) / (2 pi sigma), T = 4 tmax */
  rc = shw_pulse_grid(&P, 80e3, 5, -1.0, 2e-3, err);
  sg = 5 / (4 * 80e3);
  a_hz = PLS_Z / (2 * PI * sg);
  check(rc == SHW_OK && P.T == 8e-3 && fabs(P.j0 / P.T - (80e3 - a_hz)) <= 1 / P.T &&
            fabs((P.j0 + P.nf - 1) / P.T - (80e3 + a_hz)) <= 1 / P.T && P.dt * 8 * (80e3 + a_hz) <= 1.0 &&
            (P.nt & (P.nt - 1)) == 0,
        "pulse: frequency grid covers the 1e-6 band with df = 1/(4 tmax), >= 8 samples per period",
        "%d frequencies %.1f-%.1f kHz, nt = %d", P.nf, P.j0 / P.T / 1e3, (P.j0 + P.nf - 1) / P.T / 1e3, P.nt);
  /* the neglected spectrum: |S| at the band edges is 1e-6 of the peak */
  s0 = hypot(pls_spectrum(80e3, 5, 80e3).re, pls_spectrum(80e3, 5, 80e3).im);
  check(relerr(hypot(pls_spectrum(80e3, 5, 80e3 + a_hz).re, pls_spectrum(80e3, 5, 80e3 + a_hz).im) / s0, 1e-6) < 1e-6 &&
            relerr(s0, sg * sqrt(2 * PI) / 2) < 1e-12,
        "pulse: |S(f0 +- a)| = 1e-6 |S(f0)|, |S(f0)| = sigma sqrt(2 pi) / 2", "");
  /* the burst starts near t = 0: envelope 1e-6 there */
  for (t = 0; t < 2e-4; t += 1e-7) smax = fmax(smax, fabs(shw_burst(80e3, 5, t)));
  check(fabs(shw_burst(80e3, 5, 0.0)) <= 1e-6 && smax > 0.97 && smax <= 1.0, "pulse: the burst is ~1e-6 at t = 0, its peak ~1",
        "s(0) = %.2g, peak %.4f", shw_burst(80e3, 5, 0.0), smax);
  check(shw_pulse_grid(&P, 80e3, 3.9, -1.0, 2e-3, err) == SHW_EINPUT && shw_pulse_grid(&P, 80e3, 5, -1.0, 0.0, err) == SHW_EINPUT &&
            shw_pulse_grid(&P, -1, 5, -1.0, 1e-3, err) == SHW_EINPUT,
        "pulse: grid rejects cycles < 4, tmax <= 0, f0 <= 0", "%s", err);
}

/* ---------------------------------------------------------------------- */
/* Flat plate: SH0 is not dispersive                                      */
/* ---------------------------------------------------------------------- */

static void pulse_test_flat(void)
{
  shw_plate p;
  shw_pulse P;
  char err[SHW_ERRLEN];
  double x1[3] = {0, 0, 0.001}, x2[3] = {-1.0, 0.4, 2.0}, *u, *ut, late = -1, worst = 0, worst_t = 0, c;
  int rc, r, i, n;
  plate_init(&p, NULL, 0);
  c = sqrt(p.mu / p.rho);
  shw_pulse_grid(&P, 80e3, 5, -1.0, 2e-3, err);
  u = malloc(sizeof(double) * 3 * P.nt);
  ut = malloc(sizeof(double) * 3 * P.nt);
  rc = shw_pulse_run(&p, 0, &P, 3, x1, x2, u, ut, NULL, &late, err);
  n = (int)(P.tmax / P.dt) + 1;
  for (r = 0; rc == SHW_OK && r < 3; r++)
    for (i = 0; i < n; i++) {
      double t = i * P.dt, d = (x2[r] - P.x_source) / c;
      worst = fmax(worst, fabs(u[r * P.nt + i] - shw_burst(80e3, 5, t - d)));
      worst_t = fmax(worst_t, fabs(ut[r * P.nt + i] - burst_dot(80e3, 5, t - d)) / (2 * PI * 80e3));
    }
  check(rc == SHW_OK && worst < 2e-6, "pulse: flat plate, u(x, t) = s(t - (x - x_s)/c) at 3 points (no dispersion)",
        "max |error| %.2g over [0, tmax]", worst);
  check(rc == SHW_OK && worst_t < 2e-6, "pulse: flat plate, u_t = s'(t - (x - x_s)/c)", "max |error| / omega0 %.2g", worst_t);
  check(rc == SHW_OK && late < 1e-5, "pulse: flat plate, nothing left at the end of the period (no wrap-around)", "late %.1e", late);
  free(u);
  free(ut);
}

/* ---------------------------------------------------------------------- */
/* Case 1: causality, energy                                              */
/* ---------------------------------------------------------------------- */

static void pulse_test_case1(void)
{
  shw_stub st[SHW_PRESET_NSTUBS];
  shw_plate p;
  shw_pulse P;
  char err[SHW_ERRLEN];
  double x1[3] = {0, 0, 0}, x2[3] = {-1.0, 0.4, 1.2}, *u, *ut, late = -1, c, ta, early = 0, ein = 0, er = 0, et = 0;
  int rc, i, n;
  shw_plate_preset(1, &p, st, NULL);
  c = sqrt(p.mu / p.rho);
  /* 10 cycles (a narrower band, fewer frequencies); 3 ms: the reflection from the stop point is back by then */
  shw_pulse_grid(&P, 80e3, 10, -1.0, 3e-3, err);
  u = malloc(sizeof(double) * 3 * P.nt);
  ut = malloc(sizeof(double) * 3 * P.nt);
  /* one truncation, M0 = 12: it conserves power exactly (the extrapolated field only to the
  ** square of its truncation error, 1e-4) */
  rc = shw_pulse_run(&p, 12, &P, 3, x1, x2, u, ut, NULL, &late, err);
  n = (int)(P.tmax / P.dt) + 1;
  /* causality: nothing reaches x = 0.4 before the SH0 travel time (the burst's envelope is 1e-6 there) */
  ta = (0.4 - P.x_source) / c;
  for (i = 0; rc == SHW_OK && i < n && i * P.dt <= ta; i++) early = fmax(early, fabs(u[P.nt + i]));
  check(rc == SHW_OK && early < 1e-5, "pulse: case 1, nothing arrives at x = 0.4 m before (x - x_s)/c",
        "max |u| before %.3g ms: %.1e", ta * 1e3, early);
  /* energy: the SH0 power through a cross-section is (2 h mu / c) u_t^2 at the mid-plane far from
  ** the stubs (only SH0 propagates below 624 kHz, the evanescent modes are gone 0.2 m away), so
  ** int s'^2 dt (incident) = int (u_t - s')^2 dt at x_s (reflected) + int u_t^2 dt at 1.2 m
  ** (transmitted), exactly per frequency (R + T = 1); the time integrals over [0, tmax] miss
  ** only what has not left by tmax (late) */
  for (i = 0; rc == SHW_OK && i < n; i++) {
    double sd = burst_dot(80e3, 10, i * P.dt), ur = ut[i] - sd, utr = ut[2 * P.nt + i];
    ein += sd * sd;
    er += ur * ur;
    et += utr * utr;
  }
  check(rc == SHW_OK && relerr(er + et, ein) < 1e-5 && er > 0.5 * ein,
        "pulse: case 1 at 80 kHz, incident energy = reflected + transmitted (time integrals of u_t^2)",
        "reflected %.6f, transmitted %.2e, sum - 1 = %.1e, late %.1e", er / ein, et / ein, (er + et) / ein - 1, late);
  free(u);
  free(ut);
}

/* ---------------------------------------------------------------------- */
/* The local cells: decay rate in a gap                                   */
/* ---------------------------------------------------------------------- */

/* The least-squares slope of ln |u| on the mid-plane of the solved plate g
** at x2 = j dx, j = j0..j1: minus the decay rate of an evanescent wave. */
static double ln_u_slope(const shw_graded *g, double dx, int j0, int j1)
{
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  int j, n = 0;
  for (j = j0; j <= j1; j++) {
    double re, im, x = j * dx, y;
    shw_graded_field(g, 0.0, x, &re, &im, NULL);
    y = log(hypot(re, im));
    sx += x; sy += y; sxx += x * x; sxy += x * y; n++;
  }
  return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}

static void pulse_test_decay(void)
{
  shw_stub st[40];
  shw_plate p;
  shw_cell c;
  shw_graded *g;
  char err[SHW_ERRLEN];
  double f[3] = {146e3, 100e3, 117e3}, imk[3], ckl[3], slope;
  int rc;
  /* a long stack of Fig. 2(b) cells (d = 0.2 l, w = 0.5 l; first gap 118.8-173.5 kHz) */
  periodic(st, 40, 0.002, 0.005, 0.01);
  plate_init(&p, st, 40);
  rc = shw_stub_cell(&p, 20, &c, err);
  check(rc == SHW_OK && relerr(c.l, 0.01) < 1e-12 && c.d_up == 0.002 && c.w_down == 0.005, "local cell of a stub: its sizes, period = spacing",
        "l = %g", c.l);
  rc = shw_cell_decay(&c, 0, 3, f, imk, ckl, err);
  check(rc == SHW_OK && imk[0] > 0 && fabs(ckl[0]) > 1 && imk[1] == 0 && fabs(ckl[1]) <= 1 && imk[2] == 0,
        "local decay rate: positive in the gap (146 kHz), zero in the pass bands (100, 117 kHz)",
        "Im k = %.4g, %.4g, %.4g 1/m; cos K l = %.4g, %.4g, %.4g", imk[0], imk[1], imk[2], ckl[0], ckl[1], ckl[2]);
  /* the slope of ln |u| along the stack, at the cell boundaries x = j l, j = 5..25 */
  if (shw_graded_solve(&p, 146e3, 0, &g, err) == SHW_OK) {
    slope = ln_u_slope(g, 0.01, 5, 25);
    check(relerr(-slope, imk[0]) < 5e-3, "local decay rate equals the slope of ln|u| along a 40-cell stack in the gap",
          "predicted %.6g, measured %.6g 1/m (rel. diff %.1e)", imk[0], -slope, relerr(-slope, imk[0]));
    shw_graded_free(g);
  }
  check(shw_stub_cell(&p, 40, &c, err) == SHW_EINPUT, "local cell: a stub index out of range is rejected", "%s", err);
}

/* ---------------------------------------------------------------------- */
/* The commands                                                           */
/* ---------------------------------------------------------------------- */

static void pulse_test_cli(void)
{
  static const struct { const char *args, *needle; } bad[] = {
    {"pulse --case 1 --tmax 2e-3 --out test_p.csv", "--f0"},
    {"pulse --case 1 --f0 80e3 --tmax 0 --out test_p.csv", "--tmax"},
    {"pulse --case 1 --f0 80e3 --tmax -1e-3 --out test_p.csv", "--tmax"},
    {"pulse --case 1 --f0 80e3 --out test_p.csv", "--tmax"},
    {"pulse --case 1 --f0 80e3 --tmax 2e-3 --cycles 3 --out test_p.csv", "--cycles"},
    {"pulse --case 1 --f0 80e3 --tmax 2e-3 --cycles 101 --out test_p.csv", "--cycles"},
    {"pulse --case 1 --f0 80e3 --tmax 2e-3 --snapshots 1e-3,x --out test_p.csv", "--snapshots"},
    {"pulse --case 1 --f0 80e3 --tmax 2e-3 --snapshots 3e-3 --out test_p.csv", "--snapshots"},
    {"pulse --case 1 --f0 80e3 --tmax 2e-3 --vtk-series test_p --out test_p.csv", "--vtk-series"},
    {"pulse --f0 80e3 --tmax 2e-3 --out test_p.csv", "--case"},
    {"pulse --case 1 --f0 80e3 --tmax 2e-3 --receivers 0.4,0.0040 --receivers 0.5 --out test_p.csv", "--receivers"},
    {"cg --case 1 --out test_p.csv", "--freqs"},
    {"cg --case 1 --freqs 80e3,-1 --out test_p.csv", "--freqs"},
  };
  double v[4200], w[4200], x[4200], c = sqrt(26.32e9 / 2700), worst = 0;
  int i, rc, n, m, ok;
  FILE *f;
  for (i = 0; i < (int)(sizeof bad / sizeof bad[0]); i++) {
    remove("test_p.csv");
    rc = run(bad[i].args, "test_stdout.txt", "test_stderr.txt");
    check(rc == 2 && file_contains("test_stderr.txt", bad[i].needle) && file_lines("test_stderr.txt") == 1 &&
              file_size("test_p.csv") < 0 && file_size("test_stdout.txt") == 0,
          "pulse/cg bad input: exit 2, one line naming the flag, no output", "%s -> exit %d", bad[i].args, rc);
  }
  /* a flat plate from a stub file with no stubs: the CSV against s(t - (x - x_s)/c) */
  f = fopen("test_flat.csv", "wb");
  fprintf(f, "x_center_m,d_up_m,w_up_m,d_down_m,w_down_m\n");
  fclose(f);
  rc = run("pulse --stubs test_flat.csv --f0 80e3 --receivers 0.4 --tmax 1e-3 --quiet --out test_p.csv --svg test_p.svg", "test_stdout.txt",
           "test_stderr.txt");
  n = read_column("test_p.csv", 0, x, 4200);
  m = read_column("test_p.csv", 2, v, 4200);
  read_column("test_p.csv", 1, w, 4200);
  ok = rc == 0 && n == m && n > 1000 && file_contains("test_p.csv", "t_s,incident,u_at_0.4m\n") && file_contains("test_p.svg", "<svg");
  for (i = 0; ok && i < n; i++) worst = fmax(worst, fmax(fabs(v[i] - shw_burst(80e3, 5, x[i] - 1.4 / c)), fabs(w[i] - shw_burst(80e3, 5, x[i]))));
  check(ok && worst < 3e-6, "pulse command: flat plate CSV t_s,incident,u_at_0.4m matches the delayed burst", "%d rows, max |error| %.1e",
        n, worst);
  /* snapshots and the VTK series (flat plate: cheap) */
  remove("test_p_000.vtk"); remove("test_p_001.vtk");
  rc = run("pulse --stubs test_flat.csv --f0 80e3 --tmax 1e-3 --snapshots 2e-4,5e-4 --vtk-series test_p --quiet --out test_p.csv --svg test_p.svg",
           "test_stdout.txt", "test_stderr.txt");
  n = read_column("test_p.csv", 0, x, 4200);
  read_column("test_p.csv", 2, v, 4200);
  worst = 0;
  for (i = 0; i < n; i++) worst = fmax(worst, fabs(v[i] - shw_burst(80e3, 5, 5e-4 - (x[i] + 1.0) / c)));
  check(rc == 0 && file_contains("test_p.csv", "x_m,u_at_0.0002s,u_at_0.0005s\n") && n > 100 && worst < 3e-6 &&
            file_contains("test_p_000.vtk", "UNSTRUCTURED_GRID") && file_contains("test_p_001.vtk", "SCALARS u double") &&
            file_contains("test_p.svg", "t = 0.2 ms"),
        "pulse --snapshots: CSV x_m,u_at_<t>s,..., one SVG panel per time, --vtk-series PREFIX_000.vtk ...",
        "exit %d, %d points, max |error| %.1e", rc, n, worst);
  /* determinism: the same bytes twice (case 1, a short run) */
  rc = run("pulse --case 1 --f0 100e3 --tmax 4e-4 --receivers 0.2 --quiet --out test_p.csv", "test_stdout.txt", "test_stderr.txt");
  m = run("pulse --case 1 --f0 100e3 --tmax 4e-4 --receivers 0.2 --quiet --out test_p2.csv", "test_stdout.txt", "test_stderr.txt");
  check(rc == 0 && m == 0 && files_equal("test_p.csv", "test_p2.csv") && file_size("test_p.csv") > 1000,
        "pulse: deterministic (the same bytes twice)", "");
  check(file_contains("test_stderr.txt", "warning"), "pulse: a too-short period is reported on stderr (wrap-around)", "");
  /* cg on a flat plate (stubs of zero height, spacing 0.01 m): c both ways */
  f = fopen("test_flat.csv", "wb");
  fprintf(f, "x_center_m,d_up_m,w_up_m,d_down_m,w_down_m\n");
  for (i = 0; i < 30; i++) fprintf(f, "%.3f,0,0.005,0,0.005\n", 0.005 + 0.01 * i);
  fclose(f);
  rc = run("cg --stubs test_flat.csv --freqs 80e3 --tmax 6e-4 --quiet --out test_p.csv --svg test_p.svg", "test_stdout.txt", "test_stderr.txt");
  n = read_column("test_p.csv", 2, v, 4200);
  m = read_column("test_p.csv", 3, w, 4200);
  worst = 0;
  ok = rc == 0 && n == 30 && m == 30 && file_contains("test_p.csv", "x_m,f_Hz,cg_local_mps,cg_tof_mps\n");
  for (i = 0; ok && i < n; i++) { ok = v[i] > 0 && w[i] > 0; worst = fmax(worst, relerr(v[i], c)); }
  check(ok && worst < 1e-7, "cg: flat plate, the local Bloch group velocity is c", "max rel. error %.1e", worst);
  worst = 0;
  for (i = 0; ok && i < m; i++) worst = fmax(worst, relerr(w[i], c));
  check(ok && worst < 2e-3, "cg: flat plate, the time-of-flight group velocity is c", "max rel. error %.1e", worst);
  /* Fig. 11's trend: along case 1 the group velocity falls where the stubs are taller */
  rc = run("cg --case 1 --freqs 80e3 --quiet --out test_p.csv", "test_stdout.txt", "test_stderr.txt");
  n = read_column("test_p.csv", 2, v, 4200);
  m = read_column("test_p.csv", 3, w, 4200);
  ok = rc == 0 && n == 100 && v[0] > v[30] && v[30] > v[50] && v[50] > v[60] && v[60] > 0 && v[99] < 0 &&
       w[0] > w[30] && w[30] > w[50] && w[99] < 0 && relerr(w[10], v[10]) < 5e-3 && relerr(w[30], v[30]) < 1e-2;
  check(ok, "cg: case 1 at 80 kHz, c_g falls along the plate, none past the stop; the two methods agree upstream",
        "local %.0f %.0f %.0f %.0f m/s, tof %.0f %.0f %.0f at x = 0.005, 0.305, 0.505, 0.605", v[0], v[30], v[50], v[60], w[0], w[30], w[50]);
  /* graded --stop: the predicted column, close to the simulated stop */
  rc = run("graded --case 1 --fmin 80e3 --fmax 120e3 --df 20e3 --stop test_p.csv --svg test_p.svg --quiet", "test_stdout.txt", "test_stderr.txt");
  n = read_column("test_p.csv", 1, v, 10);
  m = read_column("test_p.csv", 2, w, 10);
  ok = rc == 0 && n == 3 && m == 3 && file_contains("test_p.csv", "f_Hz,x_stop_m,x_stop_pred_m\n") && file_contains("test_p.svg", "predicted");
  for (i = 0; ok && i < 3; i++) ok = v[i] > 0 && w[i] > 0 && fabs(v[i] - w[i]) < 0.02;
  check(ok, "graded --stop: x_stop_pred_m from the local decay rates, within 2 cm of x_stop (case 1, 80-120 kHz)",
        "x_stop %.4f %.4f %.4f, predicted %.4f %.4f %.4f", v[0], v[1], v[2], w[0], w[1], w[2]);
  remove("test_p.csv"); remove("test_p2.csv"); remove("test_p.svg"); remove("test_flat.csv");
  remove("test_p_000.vtk"); remove("test_p_001.vtk"); remove("test_stdout.txt"); remove("test_stderr.txt");
}

static void run_pulse_tests(void)
{
  pulse_test_pieces();
  pulse_test_flat();
  pulse_test_case1();
  pulse_test_decay();
  pulse_test_cli();
}
