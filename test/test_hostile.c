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

static void test_hostile(void)
{
  const char *all = getenv("SHW_HOSTILE_ALL");
  char cmd[1024], line[1024], first[1024] = "";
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
