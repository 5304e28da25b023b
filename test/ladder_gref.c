/* SPDX-License-Identifier: MIT */
/*
** ladder_gref.c -- the general-cell rungs of the error-bar ladder (issue 23
** item 1, "and the general cells where they exist"; issue 19):
** data/ladder/gcells_stubs.csv and data/ladder/gcells_reference.csv, made
** once by test/ladder_ref.sh.
**
** 24 cells drawn by a fixed linear congruential generator (the same cells on
** every platform): 2 to 4 stubs, each on a random face at a random position,
** widths in [0.1, 0.35] l, heights in [0.05, 0.6] l, of the plate's material
** (60%), epoxy (20%: mu = 1.59 GPa, rho = 1180 kg/m^3) or steel (20%: 80 GPa,
** 7850 kg/m^3); two stubs of one face at least 0.05 l apart, across the cell
** boundary too; Bloch kl/pi from {0, 0.25, 0.5, 0.75, 1}; l = 10 mm, h =
** 2.5 mm, an aluminium plate.  For each, every root below LADDER_FMAX of the
** general cell's corner-exact basis (Part 12b) at nedge = 32, with the change
** from nedge = 24 as the reference's own uncertainty.  test/test_bars.c runs
** both bases' --converge on the same cells and checks their err_Hz.
**
** gcells_stubs.csv: cell,face,x_center_m,width_m,height_m,mu_Pa,rho_kg_m3
** (the cell-file format of --cell with a cell number in front);
** gcells_reference.csv: cell,kl_over_pi,band,parity,f_ref_Hz (%.17g),
** ref_unc_Hz.  Usage: ladder_gref STUBS_FILE > REFERENCE_FILE.
*/
#define SHW_NO_MAIN
#include "../shwave.c"

#define LADDER_NCELL 24
#define LADDER_FMAX 250e3
#define LADDER_GAP 0.05  /* the least distance between two stubs of one face, / l */

static unsigned long lad_state = 20261223UL;
static double lad_unif(void)  /* in [0, 1): Numerical Recipes' ranqd1, 32 bits */
{
  lad_state = (1664525UL * lad_state + 1013904223UL) & 0xffffffffUL;
  return (double)lad_state / 4294967296.0;
}

/* 1 if stub s keeps LADDER_GAP l from every stub of its face before it,
** across the cell boundary as well (the cell repeats with period l). */
static int lad_clear(const shw_gcell *g, int s)
{
  const shw_cstub *a = &g->stubs[s];
  int i;
  for (i = 0; i < s; i++) {
    const shw_cstub *b = &g->stubs[i];
    double dx = fabs(a->x - b->x), gap;
    if (b->face != a->face) continue;
    gap = fmin(dx, g->l - dx) - 0.5 * (a->w + b->w);
    if (gap < LADDER_GAP * g->l) return 0;
  }
  return 1;
}

/* Draws cell i into *g (its stubs' digits as the file states them). */
static int lad_cell(shw_gcell *g)
{
  int s, t;
  memset(g, 0, sizeof *g);
  g->l = 0.01; g->h = 0.0025; g->mu = SHW_AL_MU; g->rho = SHW_AL_RHO;
  g->nstubs = 2 + (int)(lad_unif() * 3.0);
  for (s = 0; s < g->nstubs; s++) {
    shw_cstub *c = &g->stubs[s];
    double m = lad_unif();
    c->face = lad_unif() < 0.5 ? SHW_FACE_UP : SHW_FACE_DOWN;
    c->w = floor((0.1 + 0.25 * lad_unif()) * 1e3 + 0.5) * 1e-5;   /* 0.001 l steps */
    c->d = floor((0.05 + 0.55 * lad_unif()) * 1e3 + 0.5) * 1e-5;
    if (m < 0.6) { c->mu = g->mu; c->rho = g->rho; }
    else if (m < 0.8) { c->mu = 1.59e9; c->rho = 1180.0; }
    else { c->mu = 80e9; c->rho = 7850.0; }
    for (t = 0; t < 200; t++) {
      double span = g->l - c->w;
      c->x = floor((-0.5 * span + span * lad_unif()) * 1e5 + 0.5) * 1e-5;
      if (fabs(c->x) + 0.5 * c->w <= 0.5 * g->l && lad_clear(g, s)) break;
    }
    if (t == 200) { g->nstubs = s; break; }  /* no room left on that face: fewer stubs */
  }
  return g->nstubs >= 1;
}

int main(int argc, char **argv)
{
  static const double ks[5] = {0.0, 0.25, 0.5, 0.75, 1.0};
  FILE *fs;
  int i, j, s;
  char err[SHW_ERRLEN];
  if (argc != 2 || !(fs = fopen(argv[1], "w"))) { fprintf(stderr, "usage: ladder_gref STUBS_FILE > REFERENCE_FILE\n"); return 2; }
  fprintf(fs, "cell,face,x_center_m,width_m,height_m,mu_Pa,rho_kg_m3\n");
  printf("cell,kl_over_pi,band,parity,f_ref_Hz,ref_unc_Hz\n");
  for (i = 0; i < LADDER_NCELL; i++) {
    shw_gcell g;
    shw_opts o;
    shw_root *r32 = NULL, *r24 = NULL;
    int n32, n24, band = 0;
    double K = ks[(int)(lad_unif() * 5.0)];
    if (!lad_cell(&g) || shw_gcell_check(&g, err) != SHW_OK) { fprintf(stderr, "cell %d: %s\n", i, err); return 1; }
    for (s = 0; s < g.nstubs; s++)
      fprintf(fs, "%d,%s,%.5g,%.5g,%.5g,%.4g,%.4g\n", i, g.stubs[s].face == SHW_FACE_UP ? "up" : "down", g.stubs[s].x,
              g.stubs[s].w, g.stubs[s].d, g.stubs[s].mu, g.stubs[s].rho);
    shw_opts_default(&o);
    o.basis = SHW_BASIS_EDGE;
    o.fmax = 1.1 * LADDER_FMAX;
    o.nedge = 32;
    if (shw_gcell_roots(&g, K, &o, &r32, &n32, NULL, err) != SHW_OK) { fprintf(stderr, "cell %d: %s\n", i, err); return 1; }
    o.nedge = 24;
    if (shw_gcell_roots(&g, K, &o, &r24, &n24, NULL, err) != SHW_OK) { fprintf(stderr, "cell %d: %s\n", i, err); return 1; }
    if (n24 != n32) { fprintf(stderr, "cell %d: %d roots at nedge 32, %d at 24\n", i, n32, n24); return 1; }
    for (j = 0; j < n32; j++) {
      if (!(r32[j].f < LADDER_FMAX)) continue;
      printf("%d,%.2f,%d,%c,%.17g,%.3g\n", i, K, ++band, r32[j].parity, r32[j].f, fabs(r32[j].f - r24[j].f));
    }
    shw_free(r32);
    shw_free(r24);
  }
  return fclose(fs) == 0 ? 0 : 1;
}
