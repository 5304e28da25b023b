/* SPDX-License-Identifier: MIT */
/*
** test_library.c -- tests of the library's housekeeping and adoption (issue
** 12): version macros, status texts, numbers in every locale, the time-of-
** flight group velocity shw_cg_tof, the code examples of shwave.h and
** README.md (test/examples.sh) and the byte-for-byte golden files
** (test/make_golden.sh --check).  #included by test_shwave.c, which
** provides check(), write_file() and the plate helpers of test_graded.c;
** run by make test.
*/
#include <locale.h>

/* Runs a shell script that prints "ok - ...", "skip - ..." or "FAIL - ..."
** lines, with SHWAVE set to the program under test; each ok or FAIL line
** becomes one check, skips are shown as notes.
** A script that prints nothing countable is one failure. */
static void lib_script_checks(const char *cmd, const char *what)
{
  char line[1024], full[1024];
  int counted = 0, rc;
  FILE *fp;
  snprintf(full, sizeof full, "SHWAVE='%s' %s > test_lib_script.txt 2> test_lib_script_err.txt", g_exe, cmd);
  rc = system(full);
  fp = fopen("test_lib_script.txt", "r");
  while (fp && fgets(line, sizeof line, fp)) {
    line[strcspn(line, "\n")] = '\0';
    if (strncmp(line, "ok - ", 5) == 0) { check(1, line + 5, "%s", ""); counted++; }
    else if (strncmp(line, "FAIL - ", 7) == 0) { check(0, line + 7, "%s (details: run %s)", what, cmd); counted++; }
    else if (strncmp(line, "skip - ", 7) == 0) printf("note: skipped: %s\n", line + 7);
  }
  if (fp) fclose(fp);
  if (!counted || (rc != 0 && n_fail == 0)) check(0, what, "%s: exit status %d, %d result lines", cmd, rc, counted);
  remove("test_lib_script.txt"); remove("test_lib_script_err.txt");
}

/* The version macros, the string and the library's shw_version agree; the
** status texts. */
static void test_lib_version(void)
{
  char v[64];
  snprintf(v, sizeof v, "%d.%d.%d", SHW_VERSION_MAJOR, SHW_VERSION_MINOR, SHW_VERSION_PATCH);
  check(strcmp(v, SHW_VERSION) == 0 && strcmp(shw_version(), SHW_VERSION) == 0 && SHW_RESULTS_GENERATION >= 1,
        "library: SHW_VERSION_MAJOR.MINOR.PATCH = SHW_VERSION = shw_version()", "%s, \"%s\", \"%s\", results generation %d", v,
        SHW_VERSION, shw_version(), SHW_RESULTS_GENERATION);
  shw_free(NULL);
  check(strcmp(shw_strerror(SHW_OK), "ok") == 0 && strcmp(shw_strerror(SHW_EINPUT), "invalid input") == 0 &&
            strcmp(shw_strerror(SHW_ENUMERIC), "numerical failure") == 0 &&
            strcmp(shw_strerror(SHW_ENOMEM), "out of memory") == 0 && strcmp(shw_strerror(1), "unknown status") == 0 &&
            strcmp(shw_strerror(-7), "unknown status") == 0,
        "library: shw_strerror names the four status codes, and no other", "%s / %s / %s / %s", shw_strerror(0),
        shw_strerror(2), shw_strerror(3), shw_strerror(4));
}

/* Numbers in the C locale and in a comma-decimal one: strtod_c reads them as
** the C locale's strtod does (value and end) in both, and shw_stubs_read
** reads a stub file the same.  Skips the comma part, with a note, when no
** such locale is installed. */
static void test_lib_locale(void)
{
  static const char *in[] = {"0.25", "-1.5e-3", "  7.", ".5", "1e300", "0x1.8p1", "inf", "-nan", "12,5", "3.25,4", "1.2.3",
                             "abc", "", "+0.0001e+2x", "2.5e-310", "1,"};
  static const char *comma[] = {"de_DE.UTF-8", "de_DE.utf8", "fr_FR.UTF-8", "fr_FR.utf8", "nl_NL.UTF-8", "ru_RU.UTF-8",
                                "es_ES.UTF-8", "it_IT.UTF-8", "pt_BR.UTF-8", "de_DE", "fr_FR"};
  enum { NIN = sizeof in / sizeof in[0] };
  double ref[NIN];
  size_t used[NIN];
  const char *loc = NULL;
  char *e, saved[128], err[SHW_ERRLEN];
  int i, same = 1, ns = 0, rc;
  shw_stub *st = NULL;
  const char *cur = setlocale(LC_NUMERIC, NULL);
  snprintf(saved, sizeof saved, "%s", cur ? cur : "C");
  setlocale(LC_NUMERIC, "C");
  for (i = 0; i < NIN; i++) {
    double x = strtod(in[i], &e), y;
    char *e2;
    ref[i] = x;
    used[i] = (size_t)(e - in[i]);
    y = strtod_c(in[i], &e2);
    if (!((x == y) || (x != x && y != y)) || e2 != e) same = 0;
  }
  check(same, "strtod_c in the C locale is strtod (16 inputs: hex, inf, nan, commas, trailing text)", "%s", "");
  for (i = 0; i < (int)(sizeof comma / sizeof comma[0]) && !loc; i++)
    if (setlocale(LC_NUMERIC, comma[i]) && strcmp(localeconv()->decimal_point, ",") == 0) loc = comma[i];
  if (!loc) {
    setlocale(LC_NUMERIC, saved);
    printf("note: skipped: numbers under a comma-decimal locale: none installed (locale -a; e.g. localedef -i de_DE -f UTF-8 de_DE.UTF-8)\n");
    return;
  }
  {
    double plain = strtod("0.25", NULL);  /* the locale is in force: plain strtod stops at '.' */
    same = plain == 0.0;
    for (i = 0; i < NIN; i++) {
      double y = strtod_c(in[i], &e);
      if (!((ref[i] == y) || (ref[i] != ref[i] && y != y)) || (size_t)(e - in[i]) != used[i]) same = 0;
    }
    write_file("test_lib_stubs.csv", "x_center_m,d_up_m,w_up_m,d_down_m,w_down_m\n0.005,0.0025,0.004,0.0015,0.0045\n"
                                     "1.5e-2,2e-3,5e-3,0,0\n");
    rc = shw_stubs_read("test_lib_stubs.csv", &st, &ns, err);
    same = same && rc == SHW_OK && ns == 2 && st[0].x == 0.005 && st[0].d_up == 0.0025 && st[0].w_up == 0.004 &&
           st[0].d_down == 0.0015 && st[0].w_down == 0.0045 && st[1].x == 1.5e-2 && st[1].w_up == 5e-3;
    check(same, "numbers in a comma-decimal locale: strtod_c reads as in C, a stub file reads the same",
          "LC_NUMERIC=%s (plain strtod(\"0.25\") = %g there), shw_stubs_read: %s", loc, plain, rc == SHW_OK ? "ok" : err);
    shw_free(st);
    remove("test_lib_stubs.csv");
  }
  setlocale(LC_NUMERIC, saved);
}

/* shw_cg_tof on a bare plate (stubs of zero height, so the SH0 wave is not
** dispersed): the envelope peak arrives at t0 + (x - x_s) / c with
** t0 = 5.2565 sigma, sigma = cycles / (4 f0), and the group velocity is c;
** and its bad input. */
static void test_lib_cg_tof(void)
{
  enum { NX = 8 };
  shw_stub st[NX];
  shw_plate p;
  shw_pulse P;
  double x[NX], cg[NX], tp[NX], f0 = 80e3, cyc = 10, xs = -0.05, c, sigma, t0, werr_t = 0, werr_c = 0;
  char err[SHW_ERRLEN];
  int i, rc;
  for (i = 0; i < NX; i++) {
    st[i].x = x[i] = 0.02 * i + 0.01;
    st[i].d_up = st[i].d_down = 0;
    st[i].w_up = st[i].w_down = 0.005;
  }
  plate_init(&p, st, NX);
  c = sqrt(p.mu / p.rho);
  sigma = cyc / (4 * f0);
  t0 = sqrt(2 * log(1e6)) * sigma;
  rc = shw_pulse_grid(&P, f0, cyc, xs, 4e-4, err);
  if (rc == SHW_OK) rc = shw_cg_tof(&p, 0, &P, NX, x, cg, tp, err);
  for (i = 0; rc == SHW_OK && i < NX; i++) {
    werr_t = fmax(werr_t, fabs(tp[i] - (t0 + (x[i] - xs) / c)) / (t0 + (x[i] - xs) / c));
    werr_c = fmax(werr_c, fabs(cg[i] - c) / c);
  }
  check(rc == SHW_OK && werr_t < 1e-3 && werr_c < 2e-3,
        "shw_cg_tof: bare plate, envelope peaks at t0 + (x - x_s)/c and c_g = c", "max rel. error: times %.1e, c_g %.1e %s",
        werr_t, werr_c, rc == SHW_OK ? "" : err);
  /* a point the wave does not reach by tmax has no time, nor do its neighbours' differences */
  x[NX - 1] = 1.0;  /* reached at t0 + 1.05 m / c = 0.50 ms, after tmax = 0.4 ms (and before the period 1.6 ms) */
  rc = shw_cg_tof(&p, 0, &P, NX, x, cg, tp, err);
  check(rc == SHW_OK && tp[NX - 1] == -1 && cg[NX - 1] == -1 && cg[NX - 2] == -1 && cg[NX - 3] > 0,
        "shw_cg_tof: a point beyond the wave's reach by tmax has no time and no c_g", "t = %g, c_g = %g, %g", tp[NX - 1],
        cg[NX - 1], cg[NX - 2]);
  x[NX - 1] = x[NX - 2];
  rc = shw_cg_tof(&p, 0, &P, NX, x, cg, NULL, err);
  {
    int rc1 = shw_cg_tof(&p, 0, &P, 1, x, cg, NULL, err);
    check(rc == SHW_EINPUT && rc1 == SHW_EINPUT, "shw_cg_tof: points not increasing, or fewer than two: SHW_EINPUT",
          "%d, %d: %s", rc, rc1, err);
  }
}

/* Issue 20 item 3, one set of defaults: shw_opts_default converges as the
** command line's --converge does (the corner-exact basis): its roots of
** the paper's cell at kl/pi = 1, tol 1e-9, are those of the golden file
** that `shwave roots --k 1 --converge --tol 1e-9` made (to their 12
** printed digits), and not the paper basis' extrapolation (which differs
** by ~1e-8 in the second root); shw_roots with the same options solves
** the paper's N = 3 (the --N default). */
static void test_lib_defaults(void)
{
  shw_cell c;
  shw_opts o, op;
  shw_root *r = NULL, *q = NULL;
  double fg[64], eg[64], worst = 1, worst_p = 0;
  char pg[64], err[SHW_ERRLEN] = "";
  int ng = read_converged("data/converged_fig2a_k1.csv", fg, eg, pg, 64), n = 0, np = 0, i, rc, rcp;
  shw_info info;
  shw_cell_default(&c);
  shw_opts_default(&o);
  op = o;
  op.basis = SHW_BASIS_PAPER;
  rc = shw_roots_converged(&c, 1.0, &o, 1e-9, SHW_CONVERGE_NMAX, &r, &n, &info, err);
  rcp = shw_roots_converged(&c, 1.0, &op, 1e-4, SHW_CONVERGE_NMAX, &q, &np, NULL, err);  /* honest paper-basis bars reach ~1e-4 (issue 23) */
  if (rc == SHW_OK && ng == n) {
    worst = 0;
    for (i = 0; i < n; i++) {
      if (r[i].parity != pg[i]) worst = 1;
      worst = fmax(worst, fabs(r[i].f - fg[i]) / fg[i]);
    }
  }
  for (i = 0; rcp == SHW_OK && rc == SHW_OK && i < n && i < np; i++) worst_p = fmax(worst_p, fabs(r[i].f - q[i].f) / r[i].f);
  check(rc == SHW_OK && rcp == SHW_OK && ng >= 8 && worst < 1e-11 && worst_p > 1e-9 && o.N == 3 && o.fmax == 500e3,
        "library defaults = command line's: shw_opts_default converges with the corner-exact basis, as --converge "
        "(data/converged_fig2a_k1.csv), not the paper basis' extrapolation",
        "%d roots (golden %d), max rel. difference %.2g (paper basis': %.2g away)", n, ng, worst, worst_p);
  shw_free(r); shw_free(q);
}

/* The in-process tests (fast; also run under valgrind by check-valgrind). */
static void test_library_api(void)
{
  test_lib_version();
  test_lib_defaults();
  test_lib_locale();
  test_lib_cg_tof();
}

/* The script checks: the examples and the golden files (about 6 s). */
static void test_library_scripts(void)
{
  lib_script_checks("./test/examples.sh", "test/examples.sh (the code examples of shwave.h and README.md)");
  lib_script_checks("./test/check_help.sh", "test/check_help.sh (shwave CMD --help against the flag table)");
  lib_script_checks("./test/make_golden.sh --check", "test/make_golden.sh --check (every file of data/, byte for byte)");
}
