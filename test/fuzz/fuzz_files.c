/* SPDX-License-Identifier: MIT */
/*
** fuzz_files.c -- libFuzzer target for shwave's two file readers (issue 14):
** the stub file of graded/pulse/cg (shw_stubs_read, Part 13) and the
** --overlay points of bands --svg (read_overlay, Part 18).
**
** Build and run (from the top of the tree):  make fuzz   (or make fuzz-smoke)
**
** shwave.c is included whole (main renamed).  Both readers take a path, so
** each input is written to one temporary file (made once with mkstemp) and
** read by both.  Besides the sanitizers, the target aborts (a "crash" for
** libFuzzer) when a reader breaks its contract:
**   - the status is SHW_OK, SHW_EINPUT or SHW_ENOMEM; a failure leaves a
**     NUL-terminated one-line message and nothing allocated;
**   - stubs: on SHW_OK, n >= 0, stubs == NULL iff n == 0, n at most the
**     number of lines, every value finite and inside the documented ranges
**     (|x| <= GRD_LMAX, 0 <= d, w <= GRD_LMAX, a non-zero width >= GRD_WMIN),
**     and the stubs make a valid plate (shw_plate_check, which also finds
**     overlaps);
**   - a NUL byte in a data line is always refused (it would hide the rest of
**     the line);
**   - overlay: on SHW_OK every point finite with |k| <= 1e6, |f| <= 1e15.
** No computing: thousands of inputs per second.
*/
#define main shwave_cli_main
#include "../../shwave.c"
#undef main

#include <stdint.h>

static char fz_path[64];

static void contract(int ok, const char *what, const char *err)
{
  if (ok) return;
  fprintf(stderr, "fuzz_files: contract broken: %s (err = \"%s\")\n", what, err ? err : "(null)");
  abort();
}

static void check_message(int rc, const char *err)
{
  contract(rc == SHW_EINPUT || rc == SHW_ENOMEM, "a failure is not SHW_EINPUT or SHW_ENOMEM", err);
  contract(memchr(err, '\0', SHW_ERRLEN) != NULL, "err is not NUL-terminated", "");
  contract(err[0] != '\0', "a failure without a message", err);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
  char err[SHW_ERRLEN];
  FILE *f;
  shw_stub *st = NULL;
  double *k = NULL, *fr = NULL;
  int n = -1, rc, i, lines = 1, nul_in_data = 0;
  size_t j, first_nl;
  if (fz_path[0] == '\0') {
    int fd;
    strcpy(fz_path, "/tmp/shwave-fuzz-files.XXXXXX");
    fd = mkstemp(fz_path);
    if (fd < 0) abort();
    close(fd);
  }
  f = fopen(fz_path, "wb");
  if (!f) abort();
  if (size) fwrite(data, 1, size, f);
  fclose(f);
  for (j = 0; j < size; j++) if (data[j] == '\n') lines++;
  for (first_nl = 0; first_nl < size && data[first_nl] != '\n'; first_nl++) {}
  for (j = first_nl; j < size; j++) if (data[j] == '\0') nul_in_data = 1;

  /* the stub file */
  err[0] = '\0';
  rc = shw_stubs_read(fz_path, &st, &n, err);
  if (rc != SHW_OK) {
    check_message(rc, err);
  } else {
    shw_plate p;
    shw_stub preset[SHW_PRESET_NSTUBS];
    contract(!nul_in_data, "a NUL byte in a data line was accepted", "");
    contract(n >= 0 && n <= lines && ((st == NULL) == (n == 0)), "stub count or pointer", "");
    for (i = 0; i < n; i++) {
      const shw_stub *s = &st[i];
      contract(fabs(s->x) <= GRD_LMAX, "x out of range", "");
      contract(s->d_up >= 0 && s->d_up <= GRD_LMAX && s->d_down >= 0 && s->d_down <= GRD_LMAX, "d out of range", "");
      contract(s->w_up >= 0 && s->w_up <= GRD_LMAX && s->w_down >= 0 && s->w_down <= GRD_LMAX, "w out of range", "");
      contract((s->w_up == 0 || s->w_up >= GRD_WMIN) && (s->w_down == 0 || s->w_down >= GRD_WMIN), "a width below GRD_WMIN", "");
    }
    shw_plate_preset(1, &p, preset, NULL);
    p.nstubs = n;
    p.stubs = st;
    err[0] = '\0';
    contract(shw_plate_check(&p, err) == SHW_OK, "the stubs read do not make a valid plate", err);
    free(st);
  }

  /* the overlay points */
  err[0] = '\0';
  n = -1;
  rc = read_overlay(fz_path, &k, &fr, &n, err);
  if (rc != SHW_OK) {
    check_message(rc, err);
  } else {
    contract(n >= 0 && n <= lines, "overlay point count", "");
    for (i = 0; i < n; i++)
      contract(fabs(k[i]) <= 1e6 && fabs(fr[i]) <= 1e15, "an overlay point not finite or out of range", "");
    free(k);
    free(fr);
  }
  return 0;
}
