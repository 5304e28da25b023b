/* SPDX-License-Identifier: MIT */
/*
** test_hostile.c -- issue 14: the hostile-input set (test/hostile.sh with
** test/hostile_cases.txt) run against the program under test.  #included
** from test_shwave.c; uses its check() and g_exe.
**
** make test runs a fast subset (every HOSTILE_EVERY_FAST-th case, and every
** case of the "(always)" sections: the reproducers); with the
** environment variable SHW_HOSTILE_ALL set (test/check_sanitize.sh sets it,
** so make check-ci runs it under ASan + UBSan) it runs every case.
*/

#define HOSTILE_EVERY_FAST 10 /* make test: about 140 of the cases, ~5 s */
#define HOSTILE_MIN_CASES 300 /* issue 14: at least 300 command lines in the whole set */

/* The number of case lines (not comments, not blank) in the case file. */
static int hostile_count_cases(const char *path)
{
  FILE *f = fopen(path, "r");
  char line[4096];
  int n = 0;
  if (!f) return -1;
  while (fgets(line, sizeof line, f))
    if (line[0] != '#' && line[0] != '\n' && strstr(line, " | ")) n++;
  fclose(f);
  return n;
}

/* Library-level regressions of issue 14's classes 2, 3 and 5: the counts
** saturate instead of overflowing, an fmax with too many roots is refused
** (not a numerical failure), graded frequencies outside the meaningful range
** and stub files with NUL bytes or far-away stubs are refused. */
static void test_hostile_library(void)
{
  char err[SHW_ERRLEN];
  shw_cell c = cell_sym(0.2, 0.2);
  shw_opts o = opts(3, 1e15, SHW_METHOD_COUNT);
  shw_root *r = NULL;
  shw_plate p;
  shw_stub preset[SHW_PRESET_NSTUBS], *st = NULL;
  shw_graded *g = NULL;
  double f = 0;
  int n = -1, rc1, rc2, rc3, rc4;
  check(count_quarter(1e300) == SHW_COUNT_CAP && count_half(1e300) == SHW_COUNT_CAP && count_quarter(NAN) == 0 &&
            count_quarter(3 * PI) == 3 && count_half(3 * PI) == 2 && count_half(3.5 * PI) == 3,
        "counts of one piece: exact below the cap, saturated (not overflowed) above, 0 for NaN", "%d %d", count_quarter(1e300),
        count_half(3.5 * PI));
  rc1 = shw_roots(&c, 1.0, &o, &r, &n, NULL, err);
  free(r);
  rc2 = shw_band_freq(&c, 1.0, &o, 1, &f, NULL, err);
  check(rc1 == SHW_EINPUT && rc2 == SHW_EINPUT && strstr(err, "fmax") != NULL,
        "fmax = 1e15 Hz (millions of roots): refused as input for roots and for one band, no inconsistent count", "rc %d, %d: %s",
        rc1, rc2, err);
  shw_plate_preset(1, &p, preset, NULL);
  rc1 = shw_graded_solve(&p, 1e-200, 0, &g, err);
  if (rc1 == SHW_OK) shw_graded_free(g);
  rc2 = shw_graded_solve(&p, 1e15, 0, &g, err);
  if (rc2 == SHW_OK) shw_graded_free(g);
  check(rc1 == SHW_EINPUT && rc2 == SHW_EINPUT, "graded plate: 2 pi f h / c_s outside [1e-6, 1e4] is refused (no NaN)",
        "rc %d, %d", rc1, rc2);
  {
    FILE *fp = fopen("test_h_stubs.csv", "wb");
    static const char nul[] = "x_center_m,d_up_m,w_up_m,d_down_m,w_down_m\n0.01,0.002,0.005,0.002,0.005\n0.03,0.001\0,junk,0,0\n";
    if (fp) { fwrite(nul, 1, sizeof nul - 1, fp); fclose(fp); }
  }
  rc1 = shw_stubs_read("test_h_stubs.csv", &st, &n, err);
  if (rc1 == SHW_OK) free(st);
  check(rc1 == SHW_EINPUT && strstr(err, "line 3") && strstr(err, "NUL"), "stub file: a NUL byte inside a line is refused naming the line",
        "%s", err);
  write_file("test_h_stubs.csv", "x_center_m,d_up_m,w_up_m,d_down_m,w_down_m\n1e16,0.002,0.005,0.002,0.005\n1e16,0.002,0.005,0.002,0.005\n");
  rc2 = shw_stubs_read("test_h_stubs.csv", &st, &n, err);
  if (rc2 == SHW_OK) free(st);
  write_file("test_h_stubs.csv", "x_center_m,d_up_m,w_up_m,d_down_m,w_down_m\n0.01,0.002,1e308,0.002,0.005\n");
  rc3 = shw_stubs_read("test_h_stubs.csv", &st, &n, err);
  if (rc3 == SHW_OK) free(st);
  write_file("test_h_stubs.csv", "x_center_m,d_up_m,w_up_m,d_down_m,w_down_m\n1000,1000,1000,0,1e-6\n");
  rc4 = shw_stubs_read("test_h_stubs.csv", &st, &n, err);
  if (rc4 == SHW_OK) free(st);
  check(rc2 == SHW_EINPUT && rc3 == SHW_EINPUT && rc4 == SHW_OK && n == 1,
        "stub file: stubs at x = 1e16 and a width of 1e308 refused; the range's corners (1000 m, 1e-6 m) accepted", "rc %d %d %d",
        rc2, rc3, rc4);
  remove("test_h_stubs.csv");
}

static void test_hostile(void)
{
  const char *all = getenv("SHW_HOSTILE_ALL");
  char cmd[1024], line[1024], first[1024] = "";
  test_hostile_library();
  int rc, ncase = -1, nbroken = -1, total = hostile_count_cases("test/hostile_cases.txt");
  FILE *f;
  check(total >= HOSTILE_MIN_CASES, "hostile set: at least 300 command lines in test/hostile_cases.txt", "%d cases", total);
  snprintf(cmd, sizeof cmd, "HOSTILE_EVERY=%d test/hostile.sh '%s' test/hostile_cases.txt > test_hostile.txt 2>&1",
           all ? 1 : HOSTILE_EVERY_FAST, g_exe);
  rc = system(cmd);
  f = fopen("test_hostile.txt", "r");
  while (f && fgets(line, sizeof line, f)) {
    if (strncmp(line, "BROKEN", 6) == 0 && first[0] == '\0') memcpy(first, line, sizeof first);
    if (strncmp(line, "hostile: ", 9) == 0) (void)sscanf(line, "hostile: %d cases, %d broken", &ncase, &nbroken);
  }
  if (f) fclose(f);
  first[strcspn(first, "\n")] = '\0';
  check(rc == 0 && ncase > 0 && nbroken == 0 && (!all || ncase == total),
        all ? "hostile set (all of it): every command line keeps the promise (exit code, one line naming the flag, "
              "empty stdout, no file created or changed, no NaN/Inf)"
            : "hostile set (fast subset; SHW_HOSTILE_ALL=1 for all): every command line keeps the promise (exit code, "
              "one line naming the flag, empty stdout, no file created or changed, no NaN/Inf)",
        "%d of %d cases run, %d broken%s%s", ncase, total, nbroken, first[0] ? "; first: " : "", first);
  if (nbroken == 0) remove("test_hostile.txt");
}
