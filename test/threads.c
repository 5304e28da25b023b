/* SPDX-License-Identifier: MIT */
/*
** threads.c -- the library called from several threads at once (make
** check-threads, test/check_threads.sh; POSIX threads, so not part of the
** C99 suite).  Each of NJOB jobs computes roots (shw_roots, in the paper's
** basis or the corner-exact one), a band gap
** list (shw_gaps), a mode value (shw_mode_new/eval) and the graded plate's R, T
** (shw_graded_solve), first one after the other, then all jobs at once
** in NJOB threads sharing one const cell; the two runs must agree bit for
** bit.  Built with -fsanitize=thread where the compiler has it, so a data
** race is reported even when the numbers happen to agree.
*/
#include <pthread.h>
#include <stdio.h>
#include <string.h>
#include "shwave.h"

#define NJOB 4
#define MAXR 64

typedef struct job {
  int id, rc, n, ngap;
  double f[MAXR], gap[8], ure, uim, R, T;
  char err[SHW_ERRLEN];
} job;

static shw_cell g_cell; /* shared, read only, by every job */

static void *work(void *arg)
{
  job *j = arg;
  shw_opts o;
  shw_root *r = NULL;
  shw_gap *gp = NULL;
  shw_mode *m = NULL;
  shw_stub st[SHW_PRESET_NSTUBS];
  shw_plate p;
  shw_graded *g = NULL;
  int i;
  shw_opts_default(&o);
  o.N = 4 + j->id;
  if (j->id % 2) o.basis = SHW_BASIS_EDGE;  /* both formulations, Part 5 and Part 10 */
  if ((j->rc = shw_roots(&g_cell, 0.25 * j->id, &o, &r, &j->n, NULL, j->err)) != SHW_OK) return NULL;
  for (i = 0; i < j->n && i < MAXR; i++) j->f[i] = r[i].f;
  shw_free(r);
  o.fmax = 300e3;
  o.basis = SHW_BASIS_PAPER;
  if ((j->rc = shw_gaps(&g_cell, &o, 0, 1, 11, &gp, &j->ngap, j->err)) != SHW_OK) return NULL;
  for (i = 0; i < j->ngap && i < 4; i++) { j->gap[2 * i] = gp[i].lo; j->gap[2 * i + 1] = gp[i].hi; }
  shw_free(gp);
  if ((j->rc = shw_mode_new(&g_cell, 1.0, &o, 1 + j->id % 3, &m, j->err)) != SHW_OK) return NULL;
  shw_mode_eval(m, 0.001, 0.002, &j->ure, &j->uim);
  shw_mode_free(m);
  if ((j->rc = shw_plate_preset(1 + j->id % 2, &p, st, j->err)) != SHW_OK) return NULL;
  if ((j->rc = shw_graded_solve(&p, 60e3 + 10e3 * j->id, 0, &g, j->err)) != SHW_OK) return NULL;
  shw_graded_RT(g, &j->R, &j->T);
  shw_graded_free(g);
  return NULL;
}

int main(void)
{
  job seq[NJOB], par[NJOB];
  pthread_t t[NJOB];
  int i, same = 1;
  shw_cell_default(&g_cell);
  memset(seq, 0, sizeof seq);
  memset(par, 0, sizeof par);
  for (i = 0; i < NJOB; i++) { seq[i].id = par[i].id = i; work(&seq[i]); }
  for (i = 0; i < NJOB; i++)
    if (pthread_create(&t[i], NULL, work, &par[i]) != 0) { printf("FAIL - threads: pthread_create\n"); return 1; }
  for (i = 0; i < NJOB; i++) pthread_join(t[i], NULL);
  for (i = 0; i < NJOB; i++) {
    if (seq[i].rc != SHW_OK || par[i].rc != SHW_OK) {
      printf("FAIL - threads: job %d: %s / %s\n", i, seq[i].err, par[i].err);
      return 1;
    }
    memset(seq[i].err, 0, SHW_ERRLEN);
    memset(par[i].err, 0, SHW_ERRLEN);
    if (memcmp(&seq[i], &par[i], sizeof(job)) != 0) same = 0;
  }
  if (!same) { printf("FAIL - threads: concurrent results differ from sequential ones\n"); return 1; }
  printf("ok - threads: %d jobs (shw_roots, shw_gaps, shw_mode_*, shw_graded_*) in %d threads on one shared const cell = sequential, bit for bit", NJOB, NJOB);
  return 0;
}
