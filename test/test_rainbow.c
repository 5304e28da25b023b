/* SPDX-License-Identifier: MIT */
/*
** test_rainbow.c -- tests of graded --map and the topological rainbow
** (issue 25 item 3), #included by test_shwave.c after test_interface.c (it
** uses test_topo.c's zkt_dimer).
**
**   test_rb_map_field    shw_graded_map against shw_graded_solve and
**                        shw_graded_field, point by point on its grid (the
**                        same solution, two ways to reach it)
**   test_rb_localise     data/plates/topo_rainbow.csv (three dimer modules, stub
**                        heights 1, 2, 3 mm): for the 2 and 3 mm modules the
**                        Part 16b interface state of the infinite A|B pair
**                        (shw_gcell_interface, independent of the plate) is
**                        where the finite plate's |u| at that module's joint
**                        peaks, and at that frequency |u| is largest inside
**                        that module, at its joint; the two peaks lie in
**                        different modules.  The finite modules' peaks sit
**                        within 0.5 kHz of the infinite pair's states
**                        (measured: +0.10 and -0.20 kHz; the B|A joints'
**                        states, the nearest others, are >= 3.5 kHz away)
**   test_rb_cli          graded --map: the CSV and its values, the SVG's
**                        colour bar and units, the refusals (exit 2, the
**                        flag named, nothing written)
*/

#define RB_L 0.01   /* the dimer's period [m] */
#define RB_M 8      /* cells of each cut per module in data/plates/topo_rainbow.csv */

/* 1 when the whole file at path holds s (file_contains reads its first 4 kB). */
static int rb_has(const char *path, const char *s)
{
  char *t = slurp(path);
  int r = t && strstr(t, s) != NULL;
  free(t);
  return r;
}

/* The plate of data/plates/topo_rainbow.csv (stubs malloc'ed into *stubs). */
static int rb_plate(shw_plate *p, shw_stub **stubs, char *err)
{
  shw_cell c;
  int ns = 0, rc = shw_stubs_read_faces("data/plates/topo_rainbow.csv", stubs, &ns, err);
  shw_cell_default(&c);
  p->h = c.h; p->mu = c.mu; p->rho = c.rho; p->nstubs = ns; p->stubs = *stubs;
  return rc;
}

static void test_rb_map_field(void)
{
  shw_plate p;
  shw_stub *stubs = NULL;
  shw_graded *g = NULL;
  char err[SHW_ERRLEN];
  double f[2] = {134.0e3, 143.25e3}, *absu = NULL, xa, step, worst = 0.0;
  int nx, j, i, rc, npts = 0;
  rc = rb_plate(&p, &stubs, err);
  shw_graded_stop_grid(&p, &xa, &step, &nx);
  absu = malloc(sizeof(double) * 2 * (size_t)nx);
  if (rc == SHW_OK && absu) rc = shw_graded_map(&p, 0.0, 16, 2, f, absu, err);
  for (j = 0; rc == SHW_OK && j < 2; j++) {
    if ((rc = shw_graded_solve(&p, f[j], 16, &g, err)) != SHW_OK) break;
    for (i = 0; i < nx; i += 37) {
      double re, im;
      if ((rc = shw_graded_field(g, 0.0, xa + step * i, &re, &im, err)) != SHW_OK) break;
      worst = fmax(worst, fabs(absu[(size_t)j * nx + i] - hypot(re, im)) / fmax(1e-3, hypot(re, im)));
      npts++;
    }
    shw_graded_free(g);
    g = NULL;
  }
  check(rc == SHW_OK && npts > 50 && worst < 1e-12 && nx > 1000 && fabs(step - 2 * p.h / 10) < 1e-15,
        "graded map: |u(0, x2)| / |u_inc| of shw_graded_map equals shw_graded_field's on its grid (step 2h/10)",
        "rc %d (%s), %d points of %d, worst relative difference %.3g", rc, rc == SHW_OK ? "" : err, npts, nx, worst);
  free(absu); free(stubs);
}

static void test_rb_localise(void)
{
  shw_plate p;
  shw_stub *stubs = NULL;
  shw_opts o = opts(12, 350e3, SHW_METHOD_COUNT);
  char err[SHW_ERRLEN];
  double d[2] = {0.002, 0.003}, fi[2] = {0, 0}, fpk[2] = {0, 0}, xpk[2] = {0, 0}, upk[2] = {0, 0}, uoff[2] = {0, 0};
  double xa, step, *absu = NULL, f[61];
  int nx, k, j, i, rc, ok = 1;
  rc = rb_plate(&p, &stubs, err);
  shw_graded_stop_grid(&p, &xa, &step, &nx);
  absu = malloc(sizeof(double) * 61 * (size_t)nx);
  if (rc != SHW_OK || !absu) { check(0, "topological rainbow: the plate", "%s", err); free(stubs); free(absu); return; }
  for (k = 0; k < 2 && ok; k++) {  /* module k + 1 of the file: height d[k], its A|B joint at x_k */
    shw_gcell A = zkt_dimer(0.0015, 0.001, d[k]), B = zkt_dimer(0.0035, 0.001, d[k]);
    shw_istate *st = NULL;
    double xk = (2 * RB_M * (k + 1) + RB_M) * RB_L, best = -1.0;
    int ns = 0, ik = (int)floor((xk - xa) / step + 0.5), jb = 0, ib = 0;
    rc = shw_gcell_interface(&A, &B, &o, 16, 120e3, 160e3, &st, &ns, err);
    ok = rc == SHW_OK && ns == 1;
    if (ok) fi[k] = st[0].f;
    free(st);
    for (j = 0; ok && j < 61; j++) f[j] = fi[k] + 50.0 * (j - 30);  /* +-1.5 kHz in 50 Hz steps */
    ok = ok && shw_graded_map(&p, 0.0, 16, 61, f, absu, err) == SHW_OK;
    for (j = 0; ok && j < 61; j++)
      if (absu[(size_t)j * nx + ik] > best) { best = absu[(size_t)j * nx + ik]; jb = j; }
    for (i = 0; ok && i < nx; i++)
      if (absu[(size_t)jb * nx + i] > absu[(size_t)jb * nx + ib]) ib = i;
    fpk[k] = f[jb]; xpk[k] = xa + step * ib; upk[k] = best;
    uoff[k] = fmax(absu[ik], absu[(size_t)60 * nx + ik]);  /* 1.5 kHz off the state */
  }
  check(ok && fabs(fpk[0] - fi[0]) < 500.0 && fabs(fpk[1] - fi[1]) < 500.0 && fabs(xpk[0] - 0.24) < 2 * RB_L &&
            fabs(xpk[1] - 0.40) < 2 * RB_L && upk[0] > 2.5 * uoff[0] && upk[1] > 2.5 * uoff[1] && fi[0] - fi[1] > 5e3,
        "topological rainbow: each module's A|B state (the infinite pair's, Part 16b) is where the finite plate's |u| peaks, "
        "inside its own module, at its joint (8 + 8 cells: within 0.5 kHz, the neighbouring B|A states being 3.5 kHz away or more)",
        "rc %d %s; states %.1f, %.1f Hz; peaks at %.1f, %.1f Hz, x2 = %.4f, %.4f m (joints 0.24, 0.40 m); |u| %.2f, %.2f, "
        "1.5 kHz off %.2f, %.2f",
        rc, ok ? "" : err, fi[0], fi[1], fpk[0], fpk[1], xpk[0], xpk[1], upk[0], upk[1], uoff[0], uoff[1]);
  free(absu); free(stubs);
}

static void test_rb_cli(void)
{
  shw_plate p;
  shw_stub *stubs = NULL;
  char err[SHW_ERRLEN], line[128];
  double f = 143.25e3, *absu = NULL, xa, step, worst = 1.0;
  int rc, nx, nl, nread = 0;
  FILE *fp;
  rc = run("graded --stubs data/plates/topo_rainbow.csv --fmin 143e3 --fmax 143.5e3 --df 0.25e3 --quiet --map test_rb.csv --svg test_rb.svg",
           "test_stdout.txt", "test_stderr.txt");
  (void)rb_plate(&p, &stubs, err);
  shw_graded_stop_grid(&p, &xa, &step, &nx);
  nl = file_lines("test_rb.csv");
  absu = malloc(sizeof(double) * (size_t)nx);
  if (absu && shw_graded_map(&p, 0.0, 0, 1, &f, absu, err) == SHW_OK && (fp = fopen("test_rb.csv", "r")) != NULL) {
    int i;
    worst = 0.0;
    while (fgets(line, sizeof line, fp)) {  /* the rows of 143.25 kHz against the library's, at the CSV's 6 digits */
      double fr, x, u;
      if (sscanf(line, "%lf,%lf,%lf", &fr, &x, &u) != 3 || fr != f) continue;
      i = (int)floor((x - xa) / step + 0.5);
      if (i < 0 || i >= nx || fabs(x - (xa + step * i)) > 1e-12) { worst = 1.0; break; }
      worst = fmax(worst, fabs(u - absu[i]) / fmax(1e-6, absu[i]));
      nread++;
    }
    fclose(fp);
  }
  check(rc == 0 && file_size("test_stdout.txt") == 0 && file_contains("test_rb.csv", "f_Hz,x_m,abs_u\n") && nl == 1 + 3 * nx &&
            nread == nx && worst < 1e-5 && rb_has("test_rb.svg", "|u| / |u_inc| [-]") && rb_has("test_rb.svg", "x2 [m]") &&
            rb_has("test_rb.svg", "frequency f [kHz]"),
        "graded --map: CSV f_Hz,x_m,abs_u on the stop grid (the library's values), --svg the heat map with its colour bar and units",
        "exit %d, %d lines (want %d), %d rows of 143.25 kHz, worst %.3g", rc, nl, 1 + 3 * nx, nread, worst);
  remove("test_rb.csv"); remove("test_rb.svg");
  rc = run("graded --stubs data/plates/topo_rainbow.csv --fmin 143e3 --fmax 143.5e3 --df 0.25e3 --map test_rb.csv --out test_rb_o.csv",
           "test_stdout.txt", "test_stderr.txt");
  check(rc == 2 && file_size("test_rb.csv") < 0 && file_size("test_rb_o.csv") < 0 && file_size("test_stdout.txt") == 0 &&
            file_contains("test_stderr.txt", "--map"),
        "graded --map with --out: exit 2 naming --map, nothing written", "exit %d", rc);
  rc = run("graded --case 1 --fmin 50e3 --fmax 60e3 --df 1 --map test_rb.csv", "test_stdout.txt", "test_stderr.txt");
  check(rc == 2 && file_size("test_rb.csv") < 0 && file_contains("test_stderr.txt", "--map") + file_contains("test_stderr.txt", "--df") > 0,
        "graded --map over too many points: exit 2 naming the flag, nothing written", "exit %d", rc);
  remove("test_rb.csv"); remove("test_rb_o.csv"); remove("test_stdout.txt"); remove("test_stderr.txt");
  free(absu); free(stubs);
}

static void run_rainbow_tests(void)
{
  test_rb_map_field();
  test_rb_localise();
  test_rb_cli();
}
