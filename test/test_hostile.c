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

#define HOSTILE_EVERY_FAST 10 /* make test: about 250 of the cases (the "(always)" sections whole) */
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

/* Issue 24, the program on a POSIX system: a catchable signal (SIGTERM,
** SIGHUP, SIGINT) during a run leaves no temporary file and no output, and
** ends the program by that signal; past a file size limit (ulimit -f:
** SIGXFSZ) the write fails with one line naming the flag and nothing is
** left; an output through a symbolic link replaces the file it leads to and
** keeps the link; /dev/stdout redirected to a file counts as standard output. */
static void test_hostile_posix(void)
{
  static const char *sigs[][2] = {{"TERM", "143"}, {"HUP", "129"}, {"INT", "130"}};
  char cmd[1024], got[64];
  int i, rc;
  FILE *f;
  for (i = 0; i < 3; i++) {
    /* a background job of sh ignores SIGINT: env --default-signal restores it (coreutils >= 8.31) */
    const char *reset = i == 2 ? "env --default-signal=INT " : "";
    if (i == 2 && system("env --default-signal=INT true > /dev/null 2>&1") != 0) {
      check(1, "signals: SIGINT (skipped: no env --default-signal)", "");
      continue;
    }
    remove("test_h_sig.csv");
    snprintf(cmd, sizeof cmd,
             "%s%s roots --N 300 --quiet --out test_h_sig.csv & p=$!; sleep 1; kill -%s $p; wait $p; echo $? > test_h_sig.txt; "
             "ls test_h_sig.csv* 2> /dev/null | wc -l >> test_h_sig.txt",
             reset, g_exe, sigs[i][0]);
    rc = system(cmd);
    got[0] = '\0';
    if ((f = fopen("test_h_sig.txt", "r")) != NULL) {
      size_t n = fread(got, 1, sizeof got - 1, f);
      got[n] = '\0';
      fclose(f);
    }
    for (rc = 0; got[rc]; rc++)
      if (got[rc] == '\n' || got[rc] == ' ') got[rc] = ' ';
    snprintf(cmd, sizeof cmd, "%s  0 ", sigs[i][1]);
    check(strncmp(got, cmd, strlen(sigs[i][1]) + 1) == 0 && strstr(got, " 0 ") != NULL,
          i == 0 ? "signals: SIGTERM during a run ends it by SIGTERM, leaving no temporary file and no output"
          : i == 1 ? "signals: SIGHUP during a run ends it by SIGHUP, leaving no temporary file and no output"
                   : "signals: SIGINT during a run ends it by SIGINT, leaving no temporary file and no output",
          "exit status, then files left: %s", got);
  }
  remove("test_h_sig.txt");
  remove("test_h_big.csv");
  snprintf(cmd, sizeof cmd, "(ulimit -f 4; exec %s bands --kpts 51 --quiet --out test_h_big.csv) > test_h_out.txt 2> test_h_err.txt",
           g_exe);
  rc = system(cmd);
  if (rc > 255) rc >>= 8;
  check(rc == 2 && file_lines("test_h_err.txt") == 1 && file_contains("test_h_err.txt", "--out") &&
            file_contains("test_h_err.txt", "File too large") && file_size("test_h_out.txt") == 0 &&
            system("ls test_h_big.csv* > /dev/null 2>&1") != 0,
        "ulimit -f (SIGXFSZ): exit 2, one line naming --out and the reason, no output and no temporary file", "exit %d", rc);
  write_file("test_h_real.csv", "precious\n");
  remove("test_h_link.csv");
  rc = system("ln -s test_h_real.csv test_h_link.csv");
  rc = run("roots --quiet --out test_h_link.csv", "test_h_out.txt", "test_h_err.txt");
  check(rc == 0 && system("test -L test_h_link.csv") == 0 && file_contains("test_h_real.csv", "band,f_Hz,parity\n"),
        "an output through a symbolic link replaces the file it leads to and keeps the link", "exit %d", rc);
  rc = run("roots --quiet --out /dev/stdout", "test_h_out.txt", "test_h_err.txt");
  check(rc == 0 && system("test -L /dev/stdout || test -c /dev/stdout") == 0 && file_contains("test_h_out.txt", "band,f_Hz,parity\n"),
        "--out /dev/stdout with stdout a file: written as standard output (the link /dev/stdout untouched)", "exit %d", rc);
  remove("test_h_link.csv"); remove("test_h_real.csv"); remove("test_h_out.txt"); remove("test_h_err.txt"); remove("test_h_big.csv");
}

static void test_hostile(void)
{
  const char *all = getenv("SHW_HOSTILE_ALL"), *ev = getenv("SHW_HOSTILE_EVERY");
  int every = ev && atoi(ev) > 1 ? atoi(ev) : 1;  /* with SHW_HOSTILE_ALL: every n-th case (check-ci's ASan run) */
  char cmd[1024], line[1024], first[1024] = "";
  test_hostile_library();
  test_hostile_posix();
  int rc, ncase = -1, nbroken = -1, total = hostile_count_cases("test/hostile_cases.txt");
  FILE *f;
  check(total >= HOSTILE_MIN_CASES, "hostile set: at least 300 command lines in test/hostile_cases.txt", "%d cases", total);
  snprintf(cmd, sizeof cmd, "HOSTILE_EVERY=%d test/hostile.sh '%s' test/hostile_cases.txt > test_hostile.txt 2>&1",
           all ? every : HOSTILE_EVERY_FAST, g_exe);
  rc = system(cmd);
  f = fopen("test_hostile.txt", "r");
  while (f && fgets(line, sizeof line, f)) {
    if (strncmp(line, "BROKEN", 6) == 0 && first[0] == '\0') memcpy(first, line, sizeof first);
    if (strncmp(line, "hostile: ", 9) == 0) (void)sscanf(line, "hostile: %d cases, %d broken", &ncase, &nbroken);
  }
  if (f) fclose(f);
  first[strcspn(first, "\n")] = '\0';
  check(rc == 0 && ncase > 0 && nbroken == 0 && (!all || every > 1 || ncase == total),
        all && every > 1 ? "hostile set (every n-th case, SHW_HOSTILE_EVERY, and every \"(always)\" section): every command line keeps "
                           "the promise (exit code, one line naming the flag, empty stdout, no file created or changed, no NaN/Inf)"
        : all ? "hostile set (all of it): every command line keeps the promise (exit code, one line naming the flag, "
              "empty stdout, no file created or changed, no NaN/Inf)"
            : "hostile set (fast subset; SHW_HOSTILE_ALL=1 for all): every command line keeps the promise (exit code, "
              "one line naming the flag, empty stdout, no file created or changed, no NaN/Inf)",
        "%d of %d cases run, %d broken%s%s", ncase, total, nbroken, first[0] ? "; first: " : "", first);
  if (nbroken == 0) remove("test_hostile.txt");
}
