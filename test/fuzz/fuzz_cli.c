/* SPDX-License-Identifier: MIT */
/*
** fuzz_cli.c -- libFuzzer target for shwave's command-line parser.
**
** Build and run (from the top of the tree):  make fuzz   (or make fuzz-smoke)
**   clang -std=c99 -g -O1 -fsanitize=fuzzer,address,undefined \
**         -o build/fuzz/fuzz_cli test/fuzz/fuzz_cli.c -lm
**
** shwave.c is included whole (Books I-III), with its main() renamed so that
** libFuzzer's main is used, and the static functions of Part 18 are called
** directly: parse_args() and cli_cell(), then cli_kgrid() and the checks
** the commands run first (shw_cell_check, opts_check).  No command is run:
** nothing is computed and no file is written, so every input takes
** microseconds.
**
** The input is one command line:
**   - if it contains a NUL byte, the words are the NUL-separated pieces
**     (empty words included: `--out ""` is a valid argument line);
**   - otherwise the words are separated by runs of white space;
**   - at most FUZZ_MAXWORDS words are used.
** If the first word names a command (CMDS[] of shwave.c: roots, table,
** bands, gaps, sweep, mode, ...) it is the command, as in main(); otherwise
** the command is CMDS[first byte % NCMDS] and every word is an argument.
** main() rejects an unknown command before parse_args() is reached; build
** with -DFUZZ_RAW_COMMAND to pass the first word as the command whatever it
** is (see README: the empty command makes cmd_takes() loop forever).
**
** Besides the sanitizers, the target checks the parser's contract and
** aborts (a "crash" for libFuzzer) when it is broken:
**   - every status is SHW_OK or SHW_EINPUT;
**   - a failure leaves a non-empty message in err, NUL-terminated, on one
**     line unless an argument itself holds a newline;
**   - on success every flag that was set is taken by the command, and every
**     number is inside the range FLAGS[] gives for it (integers integral);
**   - a cell accepted by cli_cell() has w_up <= l and w_down <= l.
*/
#define main shwave_cli_main
#include "../../shwave.c"
#undef main

#include <stdint.h>

#define FUZZ_MAXWORDS 32
#define FUZZ_MAXLEN 4096

static void contract(int ok, const char *what, const char *err)
{
  if (ok) return;
  fprintf(stderr, "fuzz_cli: contract broken: %s (err = \"%s\")\n", what, err ? err : "(null)");
  abort();
}

static int is_space(unsigned char ch)
{
  return ch == ' ' || ch == '\t' || ch == '\n' || ch == '\v' || ch == '\f' || ch == '\r';
}

/* Checks a failed call: status and message. */
static void check_failure(int rc, const char *err, int args_have_newline)
{
  contract(rc == SHW_EINPUT, "a failure is not SHW_EINPUT", err);
  contract(memchr(err, '\0', SHW_ERRLEN) != NULL, "err is not NUL-terminated", "");
  contract(err[0] != '\0', "a failure without a message", err);
  contract(args_have_newline || strchr(err, '\n') == NULL, "a message of more than one line", err);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
  char *buf, *words[FUZZ_MAXWORDS], *argv[FUZZ_MAXWORDS + 3], err[SHW_ERRLEN];
  const char *cmd;
  int nw = 0, argc, first_arg = 0, i, rc, newline = 0, ic = 0;
  size_t p = 0;
  cli a;
  shw_cell c;
  shw_opts o;

  if (size > FUZZ_MAXLEN) size = FUZZ_MAXLEN;
  buf = malloc(size + 1);
  if (!buf) return 0;
  memcpy(buf, data, size);
  buf[size] = '\0';

  /* split into words */
  if (memchr(buf, '\0', size) != NULL) {
    while (p < size && nw < FUZZ_MAXWORDS) {
      words[nw++] = buf + p;
      p += strlen(buf + p) + 1;
    }
  } else {
    while (nw < FUZZ_MAXWORDS) {
      while (p < size && is_space((unsigned char)buf[p])) p++;
      if (p >= size) break;
      words[nw++] = buf + p;
      while (p < size && !is_space((unsigned char)buf[p])) p++;
      if (p < size) buf[p++] = '\0';
    }
  }
  for (i = 0; i < nw; i++)
    if (strchr(words[i], '\n')) newline = 1;

  /* the command */
#ifdef FUZZ_RAW_COMMAND
  if (nw == 0) { free(buf); return 0; }
  cmd = words[0];
  first_arg = 1;
#else
  for (ic = 0; ic < NCMDS && (nw == 0 || strcmp(words[0], CMDS[ic].name) != 0); ic++) ;
  if (ic < NCMDS) {
    cmd = CMDS[ic].name;
    first_arg = 1;
  } else {
    cmd = CMDS[(size ? (unsigned char)buf[0] : 0) % NCMDS].name;
    first_arg = 0;
  }
#endif
  (void)ic;

  argv[0] = (char *)"shwave";
  argv[1] = (char *)cmd;
  argc = 2;
  for (i = first_arg; i < nw; i++) argv[argc++] = words[i];
  argv[argc] = NULL;

  memset(&a, 0, sizeof a);
  a.cmd = cmd;
  err[0] = '\0';
  rc = parse_args(&a, argc, argv, err);
  if (rc != SHW_OK) {
    check_failure(rc, err, newline);
    free(buf);
    return 0;
  }
  for (i = 0; i < NFLAGS; i++) {
    const flagdef *fd = &FLAGS[i];
    if (!a.set[i]) continue;
    contract(cmd_takes(fd, cmd), "a flag set that the command does not take", fd->name);
    if (fd->kind == 'd' || fd->kind == 'i') {
      double x = a.v[i];
      contract(x >= fd->lo && x <= fd->hi && !(fd->lo_open && x == fd->lo), "a number out of its range", fd->name);
      contract(fd->kind != 'i' || x == floor(x), "an integer flag with a fraction", fd->name);
    } else if (fd->kind == 's') {
      contract(a.s[i] != NULL, "a text flag without its text", fd->name);
    }
  }

  err[0] = '\0';
  rc = cli_cell(&a, &c, &o, err);
  if (rc != SHW_OK) {
    check_failure(rc, err, newline);
    free(buf);
    return 0;
  }
  contract(c.w_up <= c.l && c.w_down <= c.l, "cli_cell accepted a stub wider than the period", "");
  {
    int kpts;
    double kmin, kmax;
    err[0] = '\0';
    rc = cli_kgrid(&a, &kpts, &kmin, &kmax, err);
    if (rc != SHW_OK) check_failure(rc, err, newline);
    else contract(kmin < kmax && kpts >= 2, "cli_kgrid accepted a bad k grid", "");
  }
  err[0] = '\0';
  rc = shw_cell_check(&c, err);
  if (rc != SHW_OK) check_failure(rc, err, newline);
  err[0] = '\0';
  rc = opts_check(&o, err);
  if (rc != SHW_OK) check_failure(rc, err, newline);
  (void)cli_K(&a);

  free(buf);
  return 0;
}
