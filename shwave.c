/* SPDX-License-Identifier: MIT */
/*
** shwave.c -- shear-horizontal waves in a plate with periodic stubs.
**
** A reference implementation of the high-order waveguide modal method of
** "Shear horizontal wave propagation in a periodic stubbed plate and its
** application in rainbow trapping" (the paper), in portable C99 with no
** dependency beyond the C library and libm.
**
** Build:   cc -std=c99 -O2 -o shwave shwave.c -lm       (or: make)
** Library: cc -std=c99 -O2 -DSHW_NO_MAIN -c shwave.c    (API in shwave.h)
**
** The file is three books, each opened and closed by a banner of '#':
** Book I is the paper's method alone, in the paper's order; Book II goes
** beyond the paper, each Part naming the step of Book I it extends; Book
** III is the program, a client of shwave.h.  Each Part is headed by a
** banner naming the equations it implements.  A teacher's path: read Book
** I, Parts 1-7, beside Sections 2-3 of the paper (Parts 8-8b are its
** entry points); skip Books II and III.  The reading map (lines per Part):
**
**   Book I, the paper (Parts 1-8b)
**   Part 1    209  The cell, the material, the options     (Section 3)
**   Part 2     69  The fields in the plate and the stubs   (Eqs. 2-7)
**   Part 3     44  The overlap integrals M_ng              (Eq. 13)
**   Part 3b   150  The solver object: one cell at one Bloch k, and the
**                  formulation whose roots Part 6 finds    (Eqs. 1-2)
**   Part 4    129  The matched system, its determinant     (Eqs. 8-12, 14)
**   Part 5    257  The reduced real symmetric system, its count (Eqs. 16-17)
**   Part 6    265  Root finding: count-and-bisect, scan-and-bisect
**   Part 7     44  The flat plate, every result's limit    (Eq. 18)
**   Part 8    191  The public entry points: roots, counts, determinants
**   Part 8b   699  Bands, gaps, mode shapes, group velocity (Figs. 2-4)
**   Book II, beyond the paper (Parts 9-16; the library ends with it)
**   Part 9    163  Corner-exact mouth functions: Bessel J_{n+nu}, their
**                  overlaps (Gegenbauer's integral; doc/corner.md)
**   Part 10  1379  The corner-exact formulation: compliances, their count,
**                  mode shapes; installed in Part 3b's solver (doc/corner.md)
**   Part 11   629  Converged values: extrapolation in N, error estimates
**   Part 12   798  General cells: any stubs on either face, each of its own
**                  material; the cell file                  (issue 19)
**   Part 12b 1059  Corner-exact general cells: many mouths and their phases,
**                  bimaterial corner exponents (issue 19)
**   Part 13  1613  The finite graded plate: modes, steps, S-matrix cascade
**                  (Figs. 5-8; derived in doc/graded.md)
**   Part 13b 1374  Its corner-exact steps (the default)
**   Part 14  1192  Pulses, local Bloch waves, complex bands, loss (Figs. 8-11)
**   Part 15   621  Rainbow design: a stub file from a wanted stop map
**   Part 16   782  Topology: Zak phases as Wilson loops, gap sums, mirror
**                  parities                                 (issue 25)
**   Part 16b  778  Interface states of two lattices: the decaying waves'
**                  Cayley unitaries, W's falling eigenphases (issue 25)
**   Book III, the program (Parts 17-18; omitted with -DSHW_NO_MAIN)
**   Part 17  1049  Output files: all-or-nothing commits, CSV, SVG, VTK
**   Part 18  3742  The command line: flags, commands, main
**
** Notation follows the paper: x1 across the plate (-h <= x1 <= h), x2 along
** it, period l; Bloch orders gamma = -N..N with k2 = k + 2 pi gamma / l and
** k1^2 = (omega/c)^2 - k2^2; stub modes n = 0..Ns with alpha_n = n pi / w and
** q_n^2 = (omega/c)^2 - alpha_n^2.  Where the paper's printed equations are
** wrong, the code follows the derivation and the README's errata say why.
*/
/* The program's one feature test (issue 20): SHW_POSIX is 1 on a POSIX system
** and 0 elsewhere (Windows); -DSHW_POSIX=0 forces the C99 fallback.
** Only Part 17's plat_ functions look at it (what POSIX adds there, and the
** fallback, is listed in their banner); the library is C99 only. */
#ifndef SHW_POSIX
#if !defined(SHW_NO_MAIN) && (defined(__unix__) || defined(__unix) || (defined(__APPLE__) && defined(__MACH__)))
#define SHW_POSIX 1
#else
#define SHW_POSIX 0
#endif
#endif
#if SHW_POSIX && !defined(_XOPEN_SOURCE)
#define _XOPEN_SOURCE 700 /* POSIX.1-2008 with realpath, for Part 17 */
#endif
#include <assert.h>
#include <errno.h>
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "shwave.h"

#define PI 3.14159265358979323846

/* The prelude: what both the library (Books I-II) and the program (Book
** III) use.  With -DSHW_PROGRAM_ONLY the file is the program alone, a
** client of shwave.h that sees nothing of the library but this prelude
** (make check-program links it against the library).  The limits and
** defaults below are the library's; the program quotes them in its checks
** and messages. */

/* The program's count of the work done (issue 20 item 5): the cost model's
** units of every build and eigenvalue count the run made, in nominal
** seconds, compared with the up-front estimate by make test (through
** SHWAVE_COST_REPORT).  The program is single-threaded; the library (built
** with SHW_NO_MAIN) counts nothing. */
#define WORK_CELL_RATE 1.7e10   /* = COST_CELL_RATE of Part 18 */
#define WORK_EDGE_RATE 8e8      /* = COST_EDGE_RATE of Part 18 */
#ifndef SHW_NO_MAIN
static double work_done;
#define WORK_ADD(x) (work_done += (x))
#else
#define WORK_ADD(x) ((void)(x))  /* evaluated and dropped (pure arithmetic) */
#endif
/* Nominal seconds of one eigenvalue count of order n (factorisation and assembly). */
static double work_eval(double n) { return (n * n * n / 3 + 20 * n * n + 8000) / WORK_CELL_RATE; }

/* The largest truncation accepted: the whole problem is then a dense
** 2(2N+1) + 2(N+1) = 6006 square complex matrix (577 MB). */
#define SHW_NMAX 1000

/* The most roots one call may return (Part 6): a guard against an fmax so
** high that the run would not end. */
#define SHW_MAXROOTS 100000

/* (Part 13) the frequencies a graded plate accepts, as 2 pi f h / c_s. */
#define GRD_KHMIN 1e-6        /* 2 pi f h / c_s below this: the long-wave limit, lost to rounding */
#define GRD_KHMAX 1e4         /* and above this: 10^4 plate modes propagate; no finite result is kept */

/* (Part 8b) shw_gaps looks for roots up to this multiple of fmax: a band
** that dips below fmax may rise above it elsewhere in the zone, and the gap
** above it is only known once the whole band is.  The margin is a choice,
** not a bound: a band wider than 0.5 fmax would be cut.  (The program's
** cost estimates quote it.) */
#define GAPS_FMAX_MARGIN 1.5

/* (Part 10) the orders and stub modes a corner-exact mode shape carries (the
** cost of mode's grid). */
#define EDGE_MODE_ORDERS 200
#define EDGE_MODE_STUB 120

/* (Part 14) the default truncation of the complex band structure. */
#define CB_M0 32              /* default truncation of cbands: modes in the bare plate */

/* (Part 15) the design's Gauss-Newton polish (its cost is one simulation per knot and step). */
#define DSG_KNOTS 12         /* knots of the Gauss-Newton profile: one per 9 l of the 100 stubs (a grading
                                smooth over a few decay lengths; Case 1's line is one of them) */
#define DSG_POLISH_STALL 2   /* ... as do 2 steps in a row that bring no better design (x_stop quantised) */

/* The default of Part 10: 8 mouth functions nu = 1/6 and 4 of nu = 5/6 per mouth
** (the unequal-stub cell of the tests to ~1e-9, the paper's to ~1e-10). */
#define EDGE_NA_DEFAULT 8

/* The paper's aluminium (Section 3): shear modulus [Pa] and density
** [kg/m^3].  One definition for every default cell of the library. */
#define SHW_AL_MU 26.32e9
#define SHW_AL_RHO 2700.0

/* Writes a formatted one-line message into err (SHW_ERRLEN bytes) if err is
** not NULL, and returns code. */
#include <stdarg.h>
static int fail(char *err, int code, const char *fmt, ...)
{
  va_list ap;
  if (err) {
    va_start(ap, fmt);
    vsnprintf(err, SHW_ERRLEN, fmt, ap);
    va_end(ap);
  }
  return code;
}

/* One number reader for flags and files (issue 24), in the prelude: the
** library's stub reader and the program both use it. */
#define NUM_MAXLEN 500 /* characters of one number */
#define NUM_OK 0
#define NUM_SYNTAX 1    /* not a number */
#define NUM_OVERFLOW 2  /* beyond +-DBL_MAX */
#define NUM_UNDERFLOW 3 /* not 0, yet below DBL_MIN in magnitude: it would read as 0 or lose its digits */

/* num_read: the number at s, [+-] digits [. [digits]] or [+-] . digits, then
** optionally an exponent e|E [+-] digits, read as in the "C" locale into *x,
** *end after it (the caller checks what follows: a separator or the end).
** Nothing else is a number: no leading blank, no hexadecimal, no inf or nan,
** no exponent without digits ("1e").  Every number of the command line
** (flags, lists; Book III) and of the input files (stubs: Part 13;
** overlay, target: Book III) is read here.  Returns NUM_OK, NUM_SYNTAX (*end = s), NUM_OVERFLOW or NUM_UNDERFLOW. */
static int num_read(const char *s, double *x, const char **end)
{
  const char *p = s;
  char buf[NUM_MAXLEN + 1];
  int digits = 0, nonzero = 0;
  size_t n;
  double v;
  *end = s;
  if (*p == '+' || *p == '-') p++;
  for (; *p >= '0' && *p <= '9'; p++, digits++) nonzero |= *p != '0';
  if (*p == '.')
    for (p++; *p >= '0' && *p <= '9'; p++, digits++) nonzero |= *p != '0';
  if (digits == 0) return NUM_SYNTAX;
  if (*p == 'e' || *p == 'E') {
    const char *q = p + 1;
    if (*q == '+' || *q == '-') q++;
    if (!(*q >= '0' && *q <= '9')) return NUM_SYNTAX;
    while (*q >= '0' && *q <= '9') q++;
    p = q;
  }
  n = (size_t)(p - s);
  if (n > NUM_MAXLEN) return NUM_SYNTAX;
  memcpy(buf, s, n);
  buf[n] = '\0';
  v = shw_strtod(buf, NULL);
  *end = p;
  if (v > DBL_MAX || v < -DBL_MAX) return NUM_OVERFLOW;
  if (nonzero && fabs(v) < DBL_MIN) return NUM_UNDERFLOW;
  *x = v;
  return NUM_OK;
}

/* Why num_read refused a number, for a message. */
static const char *num_why(int rc)
{
  return rc == NUM_OVERFLOW ? "too large" : rc == NUM_UNDERFLOW ? "too small to represent (it would read as 0)" : "not a number";
}

#ifndef SHW_PROGRAM_ONLY /* Books I-II, the library */

/* ###################################################################### */
/* Book I. The paper: the waveguide modal method of Sections 2-3,         */
/*         Parts 1-8b in the paper's order                                */
/* ###################################################################### */

#include "complex_lu.c" /* the complex LU and real symmetric inertia of Parts 4-5 */

/* ====================================================================== */
/* Part 1. The cell, the material and the options (the paper's Section 3) */
/* ====================================================================== */

const char *shw_version(void) { return SHW_VERSION; }

/* ---- Library housekeeping (issue 12): freeing, status texts ---------- */

void shw_free(void *p) { free(p); }

const char *shw_strerror(int status)
{
  switch (status) {
  case SHW_OK: return "ok";
  case SHW_EINPUT: return "invalid input";
  case SHW_ENUMERIC: return "numerical failure";
  case SHW_ENOMEM: return "out of memory";
  default: return "unknown status";
  }
}

/* ---- Numbers in every locale (issue 12) ------------------------------ */
/* strtod reads the decimal separator of the current LC_NUMERIC locale: a
** program that called setlocale(LC_NUMERIC, "de_DE.UTF-8") would read
** "0.25" as 0.  C99 has no per-thread or per-call locale, so strtod_c
** converts a copy of the number in which the one '.' is replaced by the
** locale's separator, and maps the end pointer back. */
#include <locale.h>
#define STRTOD_C_MAX 500 /* characters of one number copied; longer ones end there */

/* strtod_c: strtod as in the "C" locale, whatever the current locale: the
** decimal separator is '.', and the locale's own separator (',' in many)
** is not part of a number.  Same contract as strtod otherwise (leading
** white space, hex, inf, nan, *end after the last character used, errno
** ERANGE).  A number longer than STRTOD_C_MAX characters ends there. */
static double strtod_c(const char *s, char **end)
{
  const char *dp = localeconv()->decimal_point;
  char buf[STRTOD_C_MAX + 16], *e;
  size_t ld = dp ? strlen(dp) : 0, n = 0, i = 0, dot = (size_t)-1, used;
  double x;
  if (ld == 0 || ld > 8 || (ld == 1 && dp[0] == '.')) return strtod(s, end);  /* the "C" separator */
  while (n < STRTOD_C_MAX && (s[i] == ' ' || (s[i] >= '\t' && s[i] <= '\r'))) buf[n++] = s[i++];
  for (; s[i] && n < STRTOD_C_MAX; i++) {
    char ch = s[i];
    int ok = (ch >= '0' && ch <= '9') || (ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') || ch == '+' ||
             ch == '-' || ch == '_' || ch == '(' || ch == ')';
    if (ch == '.' && dot == (size_t)-1) {
      dot = n;
      memcpy(buf + n, dp, ld);
      n += ld;
      continue;
    }
    if (!ok) break;
    buf[n++] = ch;
  }
  buf[n] = '\0';
  x = strtod(buf, &e);
  used = (size_t)(e - buf);
  if (dot != (size_t)-1 && used > dot) used = used < dot + ld ? dot : used - (ld - 1);  /* back to the '.' */
  if (end) *end = (char *)(s + used);
  return x;
}

double shw_strtod(const char *s, char **end) { return strtod_c(s, end); }

void shw_cell_default(shw_cell *c)
{
  c->l = 0.01;
  c->h = 0.25 * c->l;            /* 2h = 0.5 l */
  c->d_up = c->d_down = 0.2 * c->l;
  c->w_up = c->w_down = 0.2 * c->l;
  c->mu = SHW_AL_MU;             /* aluminium, Section 3 */
  c->rho = SHW_AL_RHO;
}

void shw_opts_default(shw_opts *o)
{
  o->N = 3;
  o->Ns = -1;
  o->fmax = 500e3;
  o->method = SHW_METHOD_COUNT;
  o->df = 0.0;
  o->basis = SHW_BASIS_AUTO;  /* paper at a given N; corner-exact in shw_roots_converged */
  o->nedge = 0;
}

static int finite_pos(double x) { return x > 0.0 && x <= DBL_MAX; }
static int finite_nonneg(double x) { return x >= 0.0 && x <= DBL_MAX; }

int shw_cell_check(const shw_cell *c, char *err)
{
  if (!finite_pos(c->l)) return fail(err, SHW_EINPUT, "l must be a finite number > 0 [m]");
  if (!finite_pos(c->h)) return fail(err, SHW_EINPUT, "h must be a finite number > 0 [m]");
  if (!finite_nonneg(c->d_up)) return fail(err, SHW_EINPUT, "d_up must be a finite number >= 0 [m]");
  if (!finite_nonneg(c->d_down)) return fail(err, SHW_EINPUT, "d_down must be a finite number >= 0 [m]");
  if (!(c->w_up >= 0.0 && c->w_up <= c->l))
    return fail(err, SHW_EINPUT, "w_up must be in [0, l] = [0, %g] m", c->l);
  if (!(c->w_down >= 0.0 && c->w_down <= c->l))
    return fail(err, SHW_EINPUT, "w_down must be in [0, l] = [0, %g] m", c->l);
  if (!finite_pos(c->mu)) return fail(err, SHW_EINPUT, "mu must be a finite number > 0 [Pa]");
  if (!finite_pos(c->rho)) return fail(err, SHW_EINPUT, "rho must be a finite number > 0 [kg/m^3]");
  return SHW_OK;
}

static int opts_check(const shw_opts *o, char *err)
{
  if (o->N < 0 || o->N > SHW_NMAX)
    return fail(err, SHW_EINPUT, "N must be an integer in [0, %d]", SHW_NMAX);
  if (o->Ns > SHW_NMAX)
    return fail(err, SHW_EINPUT, "Ns must be an integer in [0, %d]", SHW_NMAX);
  if (!finite_pos(o->fmax)) return fail(err, SHW_EINPUT, "fmax must be a finite number > 0 [Hz]");
  if (o->method != SHW_METHOD_COUNT && o->method != SHW_METHOD_SCAN)
    return fail(err, SHW_EINPUT, "method must be count or scan");
  if (!(o->df <= DBL_MAX)) return fail(err, SHW_EINPUT, "df must be a finite number [Hz]");
  if (o->basis != SHW_BASIS_PAPER && o->basis != SHW_BASIS_EDGE && o->basis != SHW_BASIS_AUTO)
    return fail(err, SHW_EINPUT, "basis must be paper, edge or auto");
  if (o->nedge > 32) return fail(err, SHW_EINPUT, "nedge must be an integer in [1, 32] (or <= 0: the default 8)");
  if (o->basis == SHW_BASIS_EDGE && o->method == SHW_METHOD_SCAN)
    return fail(err, SHW_EINPUT, "method scan goes with the paper's basis only");
  return SHW_OK;
}

/* Two stubs a, b of one face of cell c (each inside [-l/2, l/2]): 1 if
** they overlap or touch inside the cell, 2 if they touch across its
** boundary (a stub ending at +l/2 and one starting at -l/2 are, in the
** periodic plate, one stub), 0 if a slit wider than GCELL_TOUCH l parts
** them both ways round the period.  (A single stub of width l touches its
** own images and is kept, as the paper's cell allows w = l: its walls are
** traction-free, so it is the raised face cut by cracks of zero width at
** x2 = +-l/2, not a thicker plate; two stubs touching are the same crack.) */
#define GCELL_TOUCH 1e-12
static int gcell_touch(const shw_gcell *c, const shw_cstub *a, const shw_cstub *b)
{
  double dx = fabs(a->x - b->x), half = 0.5 * (a->w + b->w), eps = GCELL_TOUCH * c->l;
  if (a->face != b->face) return 0;
  if (dx - half <= eps) return 1;
  if (c->l - dx - half <= eps) return 2;
  return 0;
}

/* shw_gcell_check (issue 19): the general cell's contract of shwave.h. */
int shw_gcell_check(const shw_gcell *c, char *err)
{
  int i, j;
  if (!finite_pos(c->l)) return fail(err, SHW_EINPUT, "l must be a finite number > 0 [m]");
  if (!finite_pos(c->h)) return fail(err, SHW_EINPUT, "h must be a finite number > 0 [m]");
  if (!finite_pos(c->mu)) return fail(err, SHW_EINPUT, "mu must be a finite number > 0 [Pa]");
  if (!finite_pos(c->rho)) return fail(err, SHW_EINPUT, "rho must be a finite number > 0 [kg/m^3]");
  if (c->nstubs < 0 || c->nstubs > SHW_GCELL_MAXSTUBS)
    return fail(err, SHW_EINPUT, "nstubs must be in [0, %d]", SHW_GCELL_MAXSTUBS);
  for (i = 0; i < c->nstubs; i++) {
    const shw_cstub *s = &c->stubs[i];
    if (s->face != SHW_FACE_UP && s->face != SHW_FACE_DOWN)
      return fail(err, SHW_EINPUT, "stubs[%d].face must be %d (up) or %d (down)", i, SHW_FACE_UP, SHW_FACE_DOWN);
    if (!finite_pos(s->w)) return fail(err, SHW_EINPUT, "stubs[%d].w must be a finite number > 0 [m]", i);
    if (!finite_pos(s->d)) return fail(err, SHW_EINPUT, "stubs[%d].d must be a finite number > 0 [m]", i);
    if (!finite_pos(s->mu)) return fail(err, SHW_EINPUT, "stubs[%d].mu must be a finite number > 0 [Pa]", i);
    if (!finite_pos(s->rho)) return fail(err, SHW_EINPUT, "stubs[%d].rho must be a finite number > 0 [kg/m^3]", i);
    if (!(s->x - 0.5 * s->w >= -0.5 * c->l && s->x + 0.5 * s->w <= 0.5 * c->l))
      return fail(err, SHW_EINPUT, "stubs[%d] must lie inside [-l/2, l/2] = [%g, %g] m (x - w/2 = %g, x + w/2 = %g)", i,
                  -0.5 * c->l, 0.5 * c->l, s->x - 0.5 * s->w, s->x + 0.5 * s->w);
  }
  for (i = 0; i < c->nstubs; i++)
    for (j = 0; j < i; j++) {
      const shw_cstub *a = &c->stubs[i], *b = &c->stubs[j];
      int t = gcell_touch(c, a, b);
      if (t == 1)
        return fail(err, SHW_EINPUT, "stubs[%d] and stubs[%d] overlap or touch on the %s face", j, i,
                    a->face == SHW_FACE_UP ? "up" : "down");
      if (t == 2)
        return fail(err, SHW_EINPUT, "stubs[%d] and stubs[%d] touch across the cell boundary x = +-l/2 on the %s face "
                    "(one stub in the periodic plate: shift every x so that no stub reaches +-l/2)", j, i,
                    a->face == SHW_FACE_UP ? "up" : "down");
    }
  return SHW_OK;
}

/* shw_gcell_from_cell (issue 19): the paper's cell as a general cell. */
void shw_gcell_from_cell(const shw_cell *c, shw_gcell *g)
{
  memset(g, 0, sizeof *g);
  g->l = c->l;
  g->h = c->h;
  g->mu = c->mu;
  g->rho = c->rho;
  if (c->d_up > 0.0 && c->w_up > 0.0) {
    shw_cstub *s = &g->stubs[g->nstubs++];
    s->face = SHW_FACE_UP, s->x = 0.0, s->w = c->w_up, s->d = c->d_up, s->mu = c->mu, s->rho = c->rho;
  }
  if (c->d_down > 0.0 && c->w_down > 0.0) {
    shw_cstub *s = &g->stubs[g->nstubs++];
    s->face = SHW_FACE_DOWN, s->x = 0.0, s->w = c->w_down, s->d = c->d_down, s->mu = c->mu, s->rho = c->rho;
  }
}

/* A stub is present when it has both a height and a width. */
static int stub_present(double d, double w) { return d > 0.0 && w > 0.0; }

/* The cell is mirror-symmetric about the mid-plane x1 = 0. */
static int cell_symmetric(const shw_cell *c)
{
  int up = stub_present(c->d_up, c->w_up), dn = stub_present(c->d_down, c->w_down);
  if (!up && !dn) return 1;
  return up && dn && c->d_up == c->d_down && c->w_up == c->w_down;
}

int shw_cell_symmetric(const shw_cell *c) { return cell_symmetric(c); }

/* ====================================================================== */
/* Part 2. The fields in the plate and the stubs (Eqs. 2-7)               */
/* ====================================================================== */
/*
** Plate, Eq. (2): u = sum_g [A_g cos(k1 x1) + B_g sin(k1 x1)] exp(i k2 x2),
** with k1^2 = (omega/c)^2 - k2^2 from the wave equation, Eq. (1), and the
** traction T31 = mu du/dx1 of Eq. (3).
** The paper's basis fails twice: sin(k1 x1) vanishes identically at the
** cut-off k1 = 0 (a spurious singular system), and for evanescent orders
** (k1 = i kappa) cos and sin grow like cosh(kappa h) and overflow at large
** N.  We use instead, for each order, the pair of entire functions of
** z = k1^2
**     C(x1) = cos(k1 x1),   S(x1) = sin(k1 x1) / k1   (S = x1 at z = 0),
** which are real for real z, so u = a C + b S with a = A, b = k1 B.  For
** evanescent orders both columns are scaled by exp(-kappa h), a positive,
** continuous factor that leaves the roots alone and keeps every entry O(1).
**
** On the faces x1 = +-h:  u(+-h) = a C(h) +- b S(h),
**                          u'(+-h) = -+ a z S(h) + b C(h).
**
** Stubs, Eqs. (4)-(5): the paper's e^{iq(.)} + e^{-iq(.)} is 2 cos q(.):
**     u_up = sum_n C_n cos(q_n (h + d_up - x1)) cos(alpha_n (x2 + w_up/2)),
** traction-free on the top and the side walls.  At the base x1 = h the mode
** has value cos(q d) and slope q sin(q d) (evanescent modes, q = i kappa,
** are scaled by 1/cosh(kappa d): value 1, slope -kappa tanh(kappa d)).
** The lower stub is the mirror image: value cos(q d), slope -q sin(q d) at
** x1 = -h.
*/

/* Face values of one plate order, scaled.  z = k1^2 [1/m^2]; returns
** C(h), S(h) [m] and z S(h) [1/m] times exp(-kappa h) when z < 0. */
static void plate_face(double z, double h, double *C, double *S, double *zS)
{
  if (z > 0.0) {
    double k1 = sqrt(z), x = k1 * h;
    *C = cos(x);          /* Eq. (2) at x1 = h: cos(k1 h) */
    *S = sin(x) / k1;      /* Eq. (2), sin(k1 h) / k1: erratum 8 */
    *zS = k1 * sin(x);     /* Eq. (3): -d/dx1 cos(k1 x1) at x1 = h */
  } else if (z == 0.0) {
    *C = 1.0;
    *S = h;
    *zS = 0.0;
  } else {
    double kap = sqrt(-z), em = expm1(-2.0 * kap * h); /* e^{-2 kappa h} - 1 */
    *C = 1.0 + 0.5 * em;                  /* (1 + e^{-2 kappa h}) / 2 */
    *S = -em / (2.0 * kap);               /* (1 - e^{-2 kappa h}) / (2 kappa) */
    *zS = z * (*S);
  }
}

/* Base value and slope of one stub mode, scaled.  q2 = q^2 [1/m^2], d the
** stub height; value cos(q d), slope q sin(q d) (1 and -kappa tanh(kappa d)
** for evanescent modes). */
static void stub_base(double q2, double d, double *val, double *slope)
{
  if (q2 > 0.0) {
    double q = sqrt(q2);
    *val = cos(q * d);        /* Eq. (4) at x1 = h (and Eq. (5) at x1 = -h), over 2 C_n */
    *slope = q * sin(q * d);  /* Eq. (6): the stub's T31 / (mu 2 C_n) at its base */
  } else if (q2 == 0.0) {
    *val = 1.0;
    *slope = 0.0;
  } else {
    double kap = sqrt(-q2);
    *val = 1.0;
    *slope = -kap * tanh(kap * d);
  }
}

/* ====================================================================== */
/* Part 3. The overlap integrals (Eq. 13)                                 */
/* ====================================================================== */
/*
** M_n(k2) = int_{-w/2}^{w/2} exp(i k2 x2) cos(alpha_n (x2 + w/2)) dx2.
** The paper's closed form 2 k2 sin(k2 w/2) / (k2^2 - alpha_n^2) (n even) and
** 2 i k2 cos(k2 w/2) / (k2^2 - alpha_n^2) (n odd) is 0/0 at k2 = +-alpha_n
** (and at k2 = 0 for n = 0), which occurs at k = 0.  Splitting the cosine
** into exponentials gives the same integral without any removable
** singularity:
**     M_n = (w/2) [ i^n sinc(x+) + (-i)^n sinc(x-) ],  x+- = (k2 +- alpha_n) w/2,
** so M_n is real for even n and imaginary for odd n.  sin(x+-) is taken
** from sin and cos of k2 w/2 (exact where the paper's numerator vanishes),
** except near x+- = 0, where sin(x)/x is evaluated directly.
*/
static double sinc_shift(double a, double x, int n, int plus)
{
  double s;
  if (fabs(x) < 0.5) return x == 0.0 ? 1.0 : sin(x) / x;
  /* sin(a +- n pi/2) without rounding n pi/2 */
  switch (n & 3) {
  case 0: s = sin(a); break;
  case 1: s = plus ? cos(a) : -cos(a); break;
  case 2: s = -sin(a); break;
  default: s = plus ? -cos(a) : cos(a); break;
  }
  return s / x;
}

/* Eq. (13) (and its twin for the lower stub after Eq. (14b), which the
** text leaves unnumbered: Eq. (15) by position) for one order k2, width w
** and stub mode n, in the sinc form of the banner (erratum 7). */
static cx overlap_M(double k2, double w, int n)
{
  double a = 0.5 * k2 * w, hn = 0.5 * n * PI;
  double sp = sinc_shift(a, a + hn, n, 1), sm = sinc_shift(a, a - hn, n, 0);
  double sgn = ((n / 2) & 1) ? -1.0 : 1.0;
  if ((n & 1) == 0) return cx_make(0.5 * w * sgn * (sp + sm), 0.0);
  return cx_make(0.0, 0.5 * w * sgn * (sp - sm));
}

/* The norm of a stub mode: int cos^2(alpha_n (x2 + w/2)) dx2 = (1 + delta_0n) w/2. */
static double stub_norm(int n, double w) { return n == 0 ? w : 0.5 * w; }

/* ====================================================================== */
/* Part 3b. The solver object: one cell at one Bloch wavenumber           */
/* ====================================================================== */

enum { BLOCK_FULL = 0, BLOCK_S = 1, BLOCK_A = 2 };

/* A formulation: the functions of omega whose roots are the eigenfrequencies
** (Part 6 finds them), and the mode shape at a root.  solver_init installs
** the paper's (Parts 4-5, ctx = the solver itself); a formulation of Book II
** may replace it (formulation_install).  Each takes its own ctx first:
**   count(ctx, om, block, &count, &nzero)  *count = the eigenfrequencies of
**       `block` in (0, om) plus those at zero frequency, *nzero (if not
**       NULL) those at om itself: the Wittrick-Williams count of Part 5;
**   det(ctx, om, block, &J)  a determinant that changes sign at each simple
**       root between its poles, and *J, the count its poles contribute;
**   det_free(ctx, om, block)  a determinant without poles (Part 4's), or
**       NULL: Part 6 then bisects on the count where det has a pole;
**   mode(ctx, m, om, err)  fills the mode m (its k2, a, b, C, D and
**       sizes, Part 8b's representation) at the root om; SHW_OK or an error code;
**   free(ctx)  releases ctx (NULL: nothing to release). */
typedef struct formulation {
  void *ctx;
  void (*count)(void *ctx, double om, int block, int *count, int *nzero);
  rsy_det (*det)(void *ctx, double om, int block, int *J);
  clu_det (*det_free)(void *ctx, double om, int block);
  int (*mode)(void *ctx, shw_mode *m, double om, char *err);
  void (*free)(void *ctx);
} formulation;

typedef struct solver {
  shw_cell c;
  int N, ng, ns;     /* ng = 2N+1 Bloch orders, ns = Ns+1 stub modes */
  double k;          /* Bloch wavenumber [1/m] */
  double cs;         /* shear wave speed sqrt(mu/rho) [m/s] */
  int up, dn, sym;   /* upper / lower stub present; mirror-symmetric cell */
  double *k2;        /* [ng] k + 2 pi gamma / l */
  cx *Mu, *Md;       /* [ns*ng] Eq. (13), row n, column gamma */
  double *mu_r, *md_r; /* [ns*ng] the same as real numbers: M = i^(n mod 2) m */
  double *X;         /* [ng*ng] work: X_up or X_down of Eq. (17) */
  double *H;         /* [(2ng)^2] work: the real symmetric H of Part 5 */
  cx *A;             /* work matrix for the largest system */
  int *piv;
  long nevals;       /* determinant and count evaluations */
  formulation f;     /* what Part 6 finds the roots of: the paper's (Parts 4-5) or another */
  double worder;     /* the order of its counts' matrices, for the work count (0: the paper's 2 ng) */
  double wextra;     /* and each count's assembly beyond work_eval [s] */
} solver;

/* The paper's formulation (Parts 4-5 and 8b). */
static formulation paper_formulation(solver *s);
/* Book II (Part 10): installs the formulation that the options ask for in place of the paper's. */
static int formulation_install(solver *s, const shw_cell *c, const shw_opts *o, shw_keep *keep, char *err);

static void solver_free(solver *s)
{
  WORK_ADD(s->nevals * (work_eval(s->worder > 0 ? s->worder : 2.0 * s->ng) + s->wextra));
  free(s->k2); free(s->Mu); free(s->Md); free(s->mu_r); free(s->md_r); free(s->X); free(s->H);
  free(s->A); free(s->piv);
  if (s->f.free) s->f.free(s->f.ctx);
  memset(s, 0, sizeof *s);
}

/* Size of the unreduced system (Part 4) of a block. */
static int unreduced_dim(const solver *s, int block)
{
  if (block == BLOCK_FULL) return 2 * s->ng + (s->up ? s->ns : 0) + (s->dn ? s->ns : 0);
  return s->ng + (s->up ? s->ns : 0);
}

/* solver_init: precompute everything that depends on the cell and k but not
** on the frequency.  Returns SHW_OK, SHW_EINPUT or SHW_ENOMEM.
** solver_init_keep: the same, taking from keep (may be NULL) what an
** earlier solver built that this one needs too (Part 10; issue 22). */
static int solver_init_keep(solver *s, const shw_cell *c, double K, const shw_opts *o, shw_keep *keep, char *err)
{
  int g, n, rc, nmax;
  memset(s, 0, sizeof *s);
  if ((rc = shw_cell_check(c, err)) != SHW_OK) return rc;
  if ((rc = opts_check(o, err)) != SHW_OK) return rc;
  if (!(fabs(K) <= 1.0)) return fail(err, SHW_EINPUT, "K = k l / pi must be in [-1, 1]");
  s->c = *c;
  s->N = o->N;
  s->ng = 2 * o->N + 1;
  s->ns = (o->Ns < 0 ? o->N : o->Ns) + 1;
  s->k = K * PI / c->l;
  s->cs = sqrt(c->mu / c->rho);  /* c_SH0 of Eq. (1) */
  s->up = stub_present(c->d_up, c->w_up);
  s->dn = stub_present(c->d_down, c->w_down);
  s->sym = cell_symmetric(c);
  nmax = unreduced_dim(s, BLOCK_FULL);
  s->k2 = malloc(sizeof(double) * s->ng);
  s->Mu = malloc(sizeof(cx) * s->ns * s->ng);
  s->Md = malloc(sizeof(cx) * s->ns * s->ng);
  s->mu_r = malloc(sizeof(double) * s->ns * s->ng);
  s->md_r = malloc(sizeof(double) * s->ns * s->ng);
  s->X = malloc(sizeof(double) * (size_t)s->ng * s->ng);
  s->H = malloc(sizeof(double) * (size_t)4 * s->ng * s->ng);
  s->A = malloc(sizeof(cx) * (size_t)nmax * nmax);
  s->piv = malloc(sizeof(int) * nmax);
  if (!s->k2 || !s->Mu || !s->Md || !s->mu_r || !s->md_r || !s->X || !s->H || !s->A || !s->piv) {
    solver_free(s);
    return fail(err, SHW_ENOMEM, "out of memory for N = %d", o->N);
  }
  s->f = paper_formulation(s);
  if ((rc = formulation_install(s, c, o, keep, err)) != SHW_OK) {  /* Book II: Part 10 */
    solver_free(s);
    return rc;
  }
  assert(s->f.count && s->f.det && s->f.mode);  /* a formulation's contract (det_free and free may be NULL) */
  for (g = 0; g < s->ng; g++) s->k2[g] = s->k + 2.0 * PI * (g - s->N) / c->l; /* Eq. (2): k2 = k + 2 pi gamma / l, gamma = g - N; l, not L: erratum 3 */
  for (n = 0; n < s->ns; n++)
    for (g = 0; g < s->ng; g++) {
      s->Mu[n * s->ng + g] = s->up ? overlap_M(s->k2[g], c->w_up, n) : cx_make(0, 0);   /* Eq. (13) */
      s->Md[n * s->ng + g] = s->dn ? overlap_M(s->k2[g], c->w_down, n) : cx_make(0, 0); /* Eq. (15); the cos that Eq. (11b) lacks: erratum 4 */
      s->mu_r[n * s->ng + g] = (n & 1) ? s->Mu[n * s->ng + g].im : s->Mu[n * s->ng + g].re;
      s->md_r[n * s->ng + g] = (n & 1) ? s->Md[n * s->ng + g].im : s->Md[n * s->ng + g].re;
    }
  return SHW_OK;
}

static int solver_init(solver *s, const shw_cell *c, double K, const shw_opts *o, char *err)
{
  return solver_init_keep(s, c, K, o, NULL, err);
}

/* A cell of either kind for the machinery shared by Parts 6-11: the
** paper's (c, with keep: what its solver may reuse, may be NULL), or a
** general one (g, Part 12) with the function that opens its solver
** (open: Part 12's gsolver_init, which installs its formulation in s->f);
** exactly one of c, g is not NULL. */
typedef struct cellref {
  const shw_cell *c;
  const shw_gcell *g;
  int (*open)(solver *s, const shw_gcell *g, double K, const shw_opts *o, char *err);
  shw_keep *keep;
} cellref;
static cellref cellref_kept(const shw_cell *c, shw_keep *keep)
{
  cellref r;
  r.c = c; r.g = NULL; r.open = NULL; r.keep = keep;
  return r;
}
static cellref cellref_paper(const shw_cell *c) { return cellref_kept(c, NULL); }

/* solver_open: solver_init_keep for the paper's cell, cr.open for a general one. */
static int solver_open(solver *s, cellref cr, double K, const shw_opts *o, char *err)
{
  return cr.g ? cr.open(s, cr.g, K, o, err) : solver_init_keep(s, cr.c, K, o, cr.keep, err);
}

/* ====================================================================== */
/* Part 4. The matched system and its determinant (Eqs. 8-12, 14)         */
/* ====================================================================== */
/*
** Matching at x1 = h (Eq. 8) and projecting -- traction on exp(-i k2 x2)
** over one period [-l/2, l/2] (the paper writes -l to l), displacement on
** the stub modes over the stub width -- gives, per Bloch order gamma and
** stub mode n (Eqs. 12a, 12b with the factor 2 of Eq. 4 absorbed in C_n):
**
**   l u'_g(h)        - sum_n conj(M_ng) q_n sin(q_n d) C_n = 0     (12b)
**   N_n cos(q_n d) C_n - sum_g M_ng u_g(h)                  = 0     (12a)
**
** with N_n = (1 + delta_0n) w/2, and at x1 = -h (Eqs. 9, 14)
**
**   l u'_g(-h)       + sum_m conj(M_mg) p_m sin(p_m d) D_m = 0     (14b)
**   N_m cos(p_m d) D_m - sum_g M_mg u_g(-h)                 = 0     (14a)
**
** Keeping C_n and D_m as unknowns, instead of eliminating them as the paper
** does in Eq. (16), leaves no tan(q d) and so no poles: the determinant of
** this system is an entire function of the frequency that vanishes exactly
** at the eigenfrequencies.  Its columns are a_g, b_g (Part 2), C_n, D_m; the
** traction rows are divided by l (1/h + kappa_g) and the displacement rows
** by N_n, positive factors that only balance the entries.
**
** For a mirror-symmetric cell the symmetric half-problem (u even in x1:
** b = 0, D = C) keeps only the columns a_g, C_n and the rows at x1 = h; the
** antisymmetric one (a = 0, D = -C) the columns b_g, C_n.
**
** For real k and omega the determinant is real: it equals a positive factor
** times prod_n N_n cos(q_n d) times the determinant of the Hermitian matrix
** of Part 5 times det [C S; C -S] (a Schur complement), all real.
*/

/* Assembles the unreduced matrix of `block` at angular frequency om into
** s->A (row-major, dimension returned).  BLOCK_FULL, before the row scales
** (traction rows times rs_g = 1 / (l (1/h + kappa_g)), displacement rows
** divided by N_n), with C_g, S_g, zS_g = plate_face(k1_g^2) and val_n,
** slope_n = stub_base(q_n^2) (p_m, val_m, slope_m for the lower stub):
**
**            columns:  a_g (ng)       b_g (ng)      C_n (ns)               D_m (ns)
**   rows g  (12b):    -l zS_g d_gg'   l C_g d_gg'   -conj(M_ng) slope_n    0
**   rows g  (14b):    +l zS_g d_gg'   l C_g d_gg'   0                      +conj(M_mg) slope_m
**   rows n  (12a):    -M_ng C_g       -M_ng S_g     N_n val_n d_nn'        0
**   rows m  (14a):    -M_mg C_g       +M_mg S_g     0                      N_m val_m d_mm'
**
** (12b): l u'_g(h) = sum_n conj(M_ng) q_n sin(q_n d) C_n, the traction
** continuity Eq. (8a) projected (our copy's (8a) reads T31^(l) = T31^(l):
** the superscripts I, II are damaged into l; the plate's traction equals
** the stub's on the mouth, zero beside it), i.e. Eq. (10a) on
** exp(-i k2 x2); (12a):
** the displacement continuity Eq. (8b) projected, i.e. Eq. (10b) on the
** stub modes; (14b), (14a) the same at x1 = -h from Eqs. (9a), (9b),
** Eq. (11a), Eq. (11b).  BLOCK_S keeps columns a, C and rows (12b), (12a);
** BLOCK_A columns b, C and the same rows. */
static int unreduced_assemble(solver *s, double om, int block)
{
  const shw_cell *c = &s->c;
  int ng = s->ng, ns = s->ns, n = unreduced_dim(s, block);
  int g, m, nplate = (block == BLOCK_FULL) ? 2 * ng : ng;
  int colC = nplate, colD = nplate + (s->up ? ns : 0);
  int rowDn = ng, rowCu = (block == BLOCK_FULL) ? 2 * ng : ng;
  int rowCd = rowCu + (s->up ? ns : 0);
  double k0sq = (om / s->cs) * (om / s->cs);  /* (omega/c)^2 [1/m^2] */
  cx *A = s->A;
  memset(A, 0, sizeof(cx) * (size_t)n * n);
  for (g = 0; g < ng; g++) {
    double z = k0sq - s->k2[g] * s->k2[g], C, S, zS, kap = z < 0 ? sqrt(-z) : 0.0;
    double rs = 1.0 / (c->l * (1.0 / c->h + kap));
    int ca = (block == BLOCK_A) ? -1 : g;                        /* column of a_g */
    int cb = (block == BLOCK_FULL) ? ng + g : (block == BLOCK_A ? g : -1); /* of b_g */
    plate_face(z, c->h, &C, &S, &zS);
    /* traction rows: l u'(h) (upper), l u'(-h) (lower) */
    if (ca >= 0) A[g * n + ca] = cx_make(-c->l * zS * rs, 0.0);  /* Eq. (12b): l, one period -l/2..l/2 (not -l..l): erratum 2 */
    if (cb >= 0) A[g * n + cb] = cx_make(c->l * C * rs, 0.0);    /* Eq. (12b) */
    if (block == BLOCK_FULL) {
      A[(rowDn + g) * n + ca] = cx_make(c->l * zS * rs, 0.0);    /* Eq. (14b), garbled in our copy: erratum 5 */
      A[(rowDn + g) * n + cb] = cx_make(c->l * C * rs, 0.0);     /* Eq. (14b) */
    }
    /* displacement rows: - M_ng u_g(+-h) */
    for (m = 0; m < ns; m++) {
      if (s->up) {
        cx M = cx_scale(s->Mu[m * ng + g], -1.0 / stub_norm(m, c->w_up));
        if (ca >= 0) A[(rowCu + m) * n + ca] = cx_scale(M, C);  /* Eq. (12a) */
        if (cb >= 0) A[(rowCu + m) * n + cb] = cx_scale(M, S);  /* Eq. (12a) */
      }
      if (s->dn && block == BLOCK_FULL) {
        cx M = cx_scale(s->Md[m * ng + g], -1.0 / stub_norm(m, c->w_down));
        A[(rowCd + m) * n + ca] = cx_scale(M, C);   /* Eq. (14a) */
        A[(rowCd + m) * n + cb] = cx_scale(M, -S);  /* Eq. (14a): u(-h) = a C - b S */
      }
    }
    /* stub columns in the traction rows */
    for (m = 0; m < ns; m++) {
      if (s->up) {
        double al = m * PI / c->w_up, val, slope;
        stub_base(k0sq - al * al, c->d_up, &val, &slope);
        A[g * n + colC + m] = cx_scale(cx_conj(s->Mu[m * ng + g]), -slope * rs);  /* Eq. (12b), Eq. (6) */
      }
      if (s->dn && block == BLOCK_FULL) {
        double al = m * PI / c->w_down, val, slope;
        stub_base(k0sq - al * al, c->d_down, &val, &slope);
        A[(rowDn + g) * n + colD + m] = cx_scale(cx_conj(s->Md[m * ng + g]), slope * rs);  /* Eq. (14b), Eq. (7) */
      }
    }
  }
  for (m = 0; m < ns; m++) {  /* N_n cos(q d) C_n / N_n */
    if (s->up) {
      double al = m * PI / c->w_up, val, slope;
      stub_base(k0sq - al * al, c->d_up, &val, &slope);
      A[(rowCu + m) * n + colC + m] = cx_make(val, 0.0);  /* Eq. (12a), Eq. (4) */
    }
    if (s->dn && block == BLOCK_FULL) {
      double al = m * PI / c->w_down, val, slope;
      stub_base(k0sq - al * al, c->d_down, &val, &slope);
      A[(rowCd + m) * n + colD + m] = cx_make(val, 0.0);  /* Eq. (14a), Eq. (5) */
    }
  }
  return n;
}

/* The determinant of the unreduced system at om, by complex LU. */
static clu_det unreduced_det(solver *s, double om, int block)
{
  clu_det d;
  int n = unreduced_assemble(s, om, block);
  (void)clu_factor(n, s->A, s->piv, &d);
  return d;
}

/* ====================================================================== */
/* Part 5. The reduced system, real symmetric, and its eigenvalue count  */
/*         (Eqs. 16-17)                                                   */
/* ====================================================================== */
/*
** The bridge from Part 4 to the paper's Eq. (16).  Eq. (12a) gives
** C_n = sum_g' M_ng' U+_g' / (N_n cos(q_n d)), U+_g = u_g(h) = a C(h) + b S(h);
** put into Eq. (12b): l u'_g(h) = sum_g' X_up_gg' U+_g'.  At x1 = -h the
** plate's outward normal is -x1, and Eqs. (14a), (14b) give likewise
** l (-u'_g(-h)) = sum_g' X_down_gg' U-_g', U-_g = a C(h) - b S(h).  The
** faces fix the strip: a = Us / C(h), b = Ua / S(h) with Us = (U+ + U-)/2,
** Ua = (U+ - U-)/2, so [u'(h); -u'(-h)] = K_g [U+; U-] with
**     K_g = (1/2) [pS + pA, pS - pA; pS - pA, pS + pA]
** (the strip's dynamic stiffness: outward face slope per face value).  In
** the paper's A = a, B = b / k1, Eq. (16a) reads X_up U+ - l u'(h) = 0 and
** Eq. (16b) l (-u'(-h)) - X_down U- = 0: the rows of l K_g U - X U = 0 with
** the first negated.  With U+ = Us + Ua, U- = Us - Ua, the sum and the
** difference of the two rows are twice the rows of H below: the factor 1/2.
**
** Eliminating C_n and D_m from Part 4 gives the paper's Eq. (16), with
**   X_up_{g g'} = sum_n q_n tan(q_n d_up) conj(M_ng) M_ng' / N_n       (17)
** and X_down built the same way from the lower stub (the paper's Eq. (17)
** prints conj(M_mg') conj(M_mg) for X_down: an erratum).  In the face
** displacements U+ = u(h), U- = u(-h) Eq. (16) is
**     l K_g [U+; U-] - diag(X_up, X_down) [U+; U-] = 0,
** with K_g the 2x2 dynamic stiffness of the plate strip of order g.  In the
** symmetric / antisymmetric face combinations Us = (U+ + U-)/2,
** Ua = (U+ - U-)/2 the strip decouples and, after dividing by 2,
**
**   H = [ l pS - (Xu + Xd)/2     -(Xu - Xd)/2     ]
**       [ -(Xu - Xd)/2           l pA - (Xu + Xd)/2 ],
**
**   pS = -k1 tan(k1 h) = -z S(h)/C(h),   pA = k1 cot(k1 h) = C(h)/S(h),
**
** a Hermitian matrix -- in fact real symmetric, since M_ng = i^(n mod 2)
** m_ng with m real makes conj(M_ng) M_ng' = m_ng m_ng' -- that is the dynamic
** stiffness of the cell: U^H H U is its Lagrangian (strain minus kinetic
** energy) per period, and H decreases monotonically with omega between its
** poles.  For a symmetric cell Xu = Xd and H splits into H_S = l pS - X and
** H_A = l pA - X.
**
** Wittrick-Williams (derived in doc/count.md, section 2): the number of
** eigenfrequencies below omega is
**     J(omega) = J0(omega) + s{H(omega)},
** s{H} the number of negative eigenvalues of H (Sylvester inertia of its
** L D L^T factors) and J0 the number of eigenfrequencies below omega of the
** pieces with their faces clamped (U = 0): the strips (pS has poles at
** k1 h = (j + 1/2) pi, pA at k1 h = j pi, j >= 1) and the stub modes with a
** clamped base (q d = (j + 1/2) pi), all known in closed form.
**
** det(H) has poles at those clamped frequencies, where it changes sign
** without a root: a root is polished on det(H) only where the clamped
** count J0 is the same at both ends of its bracket (no pole inside; see
** polish_root), otherwise on the pole-free determinant of Part 4.
**
** Eq. (16) as printed, in A_g, B_g with cos / sin and complex k1, is not
** assembled here: test_book_eq16 (test/test_book.c) builds it literally and
** finds its determinant vanishing at this Part's roots (and, with the
** printed X_down, not vanishing: erratum 1).
*/

/* A count of one piece saturates here (issue 14): above SHW_MAXROOTS, so a
** saturated count is always refused as too many roots, and small enough that
** the sum over every piece of a cell (at most 2(2 SHW_NMAX + 1) strips and
** 2(SHW_NMAX + 1) stub modes, 6006 terms) stays far below INT_MAX. */
#define SHW_COUNT_CAP 200000

/* a + b of two counts (>= 0), saturated at SHW_COUNT_SUMCAP: a sum of
** saturated pieces, however many (the corner-exact count of Part 10 sums
** 2 G1 + 1 strips and J1 + 1 stub modes per mouth, unbounded at a high
** fmax), stays an int far below INT_MAX and far above SHW_MAXROOTS, so it
** is refused as too many roots, never wrapped (issue 24). */
#define SHW_COUNT_SUMCAP 500000000
static int count_add(int a, int b) { return a > SHW_COUNT_SUMCAP - b ? SHW_COUNT_SUMCAP : a + b; }

/* #{j >= 0 : (j + 1/2) pi < x}: clamped frequencies of a quarter-wave piece
** (SHW_COUNT_CAP at most). */
static int count_quarter(double x)
{
  double y = x / PI - 0.5;
  return y > SHW_COUNT_CAP ? SHW_COUNT_CAP : y > 0.0 ? (int)ceil(y) : 0;
}
/* #{j >= 1 : j pi < x}: clamped frequencies of a half-wave piece
** (SHW_COUNT_CAP at most). */
static int count_half(double x)
{
  double y = x / PI;
  return y > SHW_COUNT_CAP ? SHW_COUNT_CAP : y > 1.0 ? (int)ceil(y) - 1 : 0;
}

/* Plate strip of one order: the face stiffnesses pS, pA [1/m] and the
** clamped counts nS, nA below omega. */
static void strip_terms(double z, double h, double *pS, double *pA, int *nS, int *nA)
{
  *nS = *nA = 0;
  if (z > 0.0) {
    double k1 = sqrt(z), x = k1 * h, t = tan(x);
    *pS = -k1 * t;   /* Eq. (2), Eq. (3): u' / u at x1 = h of cos(k1 x1) */
    *pA = k1 / t;    /* Eq. (2), Eq. (3): u' / u at x1 = h of sin(k1 x1) */
    *nS = count_quarter(x);
    *nA = count_half(x);
  } else if (z == 0.0) {
    *pS = 0.0;
    *pA = 1.0 / h;
  } else {
    double kap = sqrt(-z), t = tanh(kap * h);
    *pS = kap * t;
    *pA = kap / t;
  }
}

/* Stub mode: t = q tan(q d) [1/m] of Eq. (17) and the number of
** clamped-base frequencies below omega. */
static void stub_terms(double q2, double d, double *t, int *nc)
{
  *nc = 0;
  if (q2 > 0.0) {
    double q = sqrt(q2);
    *t = q * tan(q * d);   /* Eq. (17): q_n tan(q_n d), from Eq. (4), Eq. (6) */
    *nc = count_quarter(q * d);
  } else if (q2 == 0.0) {
    *t = 0.0;
  } else {
    double kap = sqrt(-q2);
    *t = -kap * tanh(kap * d);
  }
}

/* X of Eq. (17) for one stub into s->X (ng x ng, real symmetric) at
** k0sq = (omega/c)^2:
** X_gg' = sum_n t_n conj(M_ng) M_ng' / N_n = sum_n t_n m_ng m_ng' / N_n,
** since M_ng = i^(n mod 2) m_ng with m real (Part 3).  Adds the clamped
** counts of the stub modes to *J0. */
static void stub_X(solver *s, const double *m, double w, double d, double k0sq, int *J0)
{
  int n, g, gp, ng = s->ng;
  double *X = s->X;
  memset(X, 0, sizeof(double) * (size_t)ng * ng);
  for (n = 0; n < s->ns; n++) {
    double al = n * PI / w, t;
    int nc;
    const double *mn = m + (size_t)n * ng;
    stub_terms(k0sq - al * al, d, &t, &nc);
    *J0 = count_add(*J0, nc);
    t /= stub_norm(n, w);
    if (t == 0.0) continue;
    for (g = 0; g < ng; g++) {
      double a = t * mn[g];
      if (a == 0.0) continue;
      for (gp = g; gp < ng; gp++) X[g * ng + gp] += a * mn[gp];  /* Eq. (17), X_down corrected: erratum 1 */
    }
  }
  for (g = 0; g < ng; g++)
    for (gp = 0; gp < g; gp++) X[g * ng + gp] = X[gp * ng + g];
}

/* Adds coef * X (s->X) to the ng x ng block of H (dimension n) at (r0, c0). */
static void add_X(const solver *s, double *H, int n, int r0, int c0, double coef)
{
  int g, gp, ng = s->ng;
  for (g = 0; g < ng; g++)
    for (gp = 0; gp < ng; gp++) H[(r0 + g) * n + c0 + gp] += coef * s->X[g * ng + gp];
}

/* Assembles H of `block` at om into s->H; returns its dimension.  *J0 (out)
** is the clamped count. */
static int real_symmetric_assemble(solver *s, double om, int block, int *J0)
{
  const shw_cell *c = &s->c;
  int ng = s->ng, n = (block == BLOCK_FULL) ? 2 * ng : ng, g;
  double k0sq = (om / s->cs) * (om / s->cs);  /* (omega/c)^2 [1/m^2] */
  double *H = s->H;
  memset(H, 0, sizeof(double) * (size_t)n * n);
  *J0 = 0;
  for (g = 0; g < ng; g++) {
    double pS, pA;
    int nS, nA;
    strip_terms(k0sq - s->k2[g] * s->k2[g], c->h, &pS, &pA, &nS, &nA);
    if (block == BLOCK_FULL) {
      H[g * n + g] = c->l * pS;                /* Eq. (16): (16b) - (16a), halved */
      H[(ng + g) * n + ng + g] = c->l * pA;    /* Eq. (16): -(16a) - (16b), halved */
      *J0 = count_add(*J0, count_add(nS, nA));
    } else if (block == BLOCK_S) {
      H[g * n + g] = c->l * pS;
      *J0 = count_add(*J0, nS);
    } else {
      H[g * n + g] = c->l * pA;
      *J0 = count_add(*J0, nA);
    }
  }
  if (block == BLOCK_FULL) {
    /* the four blocks of -(Xu + Xd)/2 and -(Xu - Xd)/2 */
    int r, q;
    if (s->up) {
      stub_X(s, s->mu_r, c->w_up, c->d_up, k0sq, J0);
      for (r = 0; r < 2; r++)
        for (q = 0; q < 2; q++) add_X(s, H, n, r * ng, q * ng, -0.5);  /* X_up of Eq. (16a) */
    }
    if (s->dn) {
      stub_X(s, s->md_r, c->w_down, c->d_down, k0sq, J0);
      for (r = 0; r < 2; r++)
        for (q = 0; q < 2; q++) add_X(s, H, n, r * ng, q * ng, r == q ? -0.5 : 0.5);  /* X_down of Eq. (16b) */
    }
  } else if (s->up) {
    stub_X(s, s->mu_r, c->w_up, c->d_up, k0sq, J0);
    add_X(s, H, n, 0, 0, -1.0);
  }
  return n;
}

/* The paper's count (a formulation's count, ctx the solver): one
** Wittrick-Williams evaluation, *count (out) = number of eigenfrequencies of
** `block` in (0, om), plus those at zero frequency; *nzero (out, may be NULL)
** = the exactly zero pivots (eigenfrequencies at om itself). */
static void paper_count(void *ctx, double om, int block, int *count, int *nzero)
{
  solver *s = ctx;
  int J0, neg = 0, zer = 0, n;
  n = real_symmetric_assemble(s, om, block, &J0);
  (void)rsy_inertia(n, s->H, &neg, &zer, NULL);
  assert(n <= 2 * s->ng && J0 >= 0 && neg >= 0 && zer >= 0 && neg + zer <= n);  /* the inertia of an n x n H */
  *count = J0 + neg;
  if (nzero) *nzero = zer;
}

/* The paper's det (ctx the solver): det(H) at om, with its poles, and the
** clamped count J0 there. */
static rsy_det paper_det(void *ctx, double om, int block, int *J0)
{
  solver *s = ctx;
  int neg, zer, n;
  rsy_det d;
  n = real_symmetric_assemble(s, om, block, J0);
  (void)rsy_inertia(n, s->H, &neg, &zer, &d);
  return d;
}

/* The paper's pole-free determinant (ctx the solver): Part 4's. */
static clu_det paper_det_free(void *ctx, double om, int block) { return unreduced_det(ctx, om, block); }

/* The null vector of Part 4's system as the mode shape (Part 8b). */
static int paper_mode(void *ctx, shw_mode *m, double om, char *err);

/* The paper's formulation of the solver s: this Part's count and
** det, Part 4's pole-free determinant, Part 8b's mode shapes. */
static formulation paper_formulation(solver *s)
{
  formulation f;
  f.ctx = s;
  f.count = paper_count;
  f.det = paper_det;
  f.det_free = paper_det_free;
  f.mode = paper_mode;
  f.free = NULL;
  return f;
}

/* ====================================================================== */
/* Part 6. Root finding                                                   */
/* ====================================================================== */
/*
** Two methods, both per block (the symmetric and antisymmetric half-problems
** of a mirror-symmetric cell are solved separately, which also separates
** crossing bands of different parity):
**
** count (default; doc/count.md, section 5): J(omega) of Part 5 counts the
**   roots below omega exactly, so none can be missed or counted twice.
**   The interval [0, omega_max) is bisected on the count until each piece
**   holds one root; the root is then
**   polished by Brent's method (polish_root) on det(H) of Part 5 when the
**   clamped count J0 shows no pole in the piece, else on the pole-free
**   determinant of Part 4; either changes sign exactly once there.  Roots that stay together down to the last bit
**   are degenerate and reported once for each unit of multiplicity.
**
** scan (the paper's): the unreduced determinant of Part 4 is sampled on a
**   grid of step df; each sign change is bisected to full precision.  Two
**   roots within one step, or a double root, are lost: kept for comparison
**   and teaching.
**
** Roots at exactly zero frequency (the rigid translation at k = 0) are
** detected by an exactly singular matrix at omega = 0.
*/

/* The three evaluations of the solver's formulation s->f (Part 3b) that
** the root finders make, each counted in s->nevals: the count J(om), the
** determinant with poles, and the pole-free one (only if s->f has one). */
static void ww_count(solver *s, double om, int block, int *count, int *nzero)
{
  s->f.count(s->f.ctx, om, block, count, nzero);
  s->nevals++;
}

static rsy_det form_det(solver *s, double om, int block, int *J)
{
  s->nevals++;
  return s->f.det(s->f.ctx, om, block, J);
}

static clu_det form_det_free(solver *s, double om, int block)
{
  s->nevals++;
  return s->f.det_free(s->f.ctx, om, block);
}

typedef struct rootlist { int n, cap; shw_root *r; } rootlist;

static int rootlist_push(rootlist *L, double f, char parity)
{
  if (L->n == L->cap) {
    int cap = L->cap ? 2 * L->cap : 16;
    shw_root *r = realloc(L->r, sizeof(shw_root) * cap);
    if (!r) return SHW_ENOMEM;
    L->r = r;
    L->cap = cap;
  }
  L->r[L->n].f = f;
  L->r[L->n].err = 0.0;
  L->r[L->n].parity = parity;
  L->n++;
  return SHW_OK;
}

/* The determinant as a double, scaled by 2^-e0 and clamped to +-DBL_MAX. */
static double det_value(double mant, int exp2, int e0)
{
  int e = exp2 - e0;
  if (mant == 0.0) return 0.0;
  if (e > 1000) return mant > 0 ? DBL_MAX : -DBL_MAX;
  if (e < -1000) return mant > 0 ? DBL_MIN : -DBL_MIN;
  return ldexp(mant, e);
}

/* Brent's zero finder over [a, b] on the determinant of `block` -- det(H)
** of Part 5 when useH (only where no pole lies in [a, b]), else the
** pole-free determinant of Part 4 -- whose values fa, fb (scaled by 2^-e0)
** have opposite signs.  Stops when the bracket is below 4 eps |x| + tol_abs. */
static double brent_det(solver *s, int block, int useH, double a, double b, double fa, double fb,
                        int e0, double tol_abs)
{
  double c = a, fc = fa, d = b - a, e = d;
  int it;
  for (it = 0; it < 200; it++) {
    double tol, m, p, q, r, ss;
    clu_det dt;
    if ((fb > 0 && fc > 0) || (fb < 0 && fc < 0)) { c = a; fc = fa; d = e = b - a; }
    if (fabs(fc) < fabs(fb)) { a = b; b = c; c = a; fa = fb; fb = fc; fc = fa; }
    tol = 2.0 * DBL_EPSILON * fabs(b) + 0.5 * tol_abs;
    m = 0.5 * (c - b);
    if (fabs(m) <= tol || fb == 0.0) return b;
    if (fabs(e) >= tol && fabs(fa) > fabs(fb)) {
      ss = fb / fa;
      if (a == c) { p = 2.0 * m * ss; q = 1.0 - ss; }
      else {
        q = fa / fc; r = fb / fc;
        p = ss * (2.0 * m * q * (q - r) - (b - a) * (r - 1.0));
        q = (q - 1.0) * (r - 1.0) * (ss - 1.0);
      }
      if (p > 0) q = -q; else p = -p;
      if (2.0 * p < 3.0 * m * q - fabs(tol * q) && p < fabs(0.5 * e * q)) { e = d; d = p / q; }
      else { d = m; e = m; }
    } else { d = m; e = m; }
    a = b; fa = fb;
    b += (fabs(d) > tol) ? d : (m > 0 ? tol : -tol);
    if (useH) {
      int J0;
      rsy_det h = form_det(s, b, block, &J0);
      fb = det_value(h.mant, h.exp2, e0);
    } else {
      dt = form_det_free(s, b, block);
      fb = det_value(dt.mant.re, dt.exp2, e0);
    }
  }
  return b;
}

/* polish_root: the single root of `block` in [a, b] (the eigenvalue count
** rises by exactly one across it) to full precision in *root.  det(H) is
** used when the clamped count J0 is the same at both ends (no pole in
** between: det(H) then changes sign only at the root), the pole-free
** determinant of Part 4 otherwise -- but only when use_unreduced, since
** det(H) is cheaper and a few more bisections on the count usually push
** the poles out of the bracket.  Returns 1 with *root set, 0 if no
** determinant changes sign (the caller then bisects on the count), -1 if a
** pole is inside and !use_unreduced. */
static int polish_root(solver *s, int block, double a, double b, double tol_abs, int use_unreduced, double *root)
{
  int Ja, Jb;
  rsy_det ha = form_det(s, a, block, &Ja), hb = form_det(s, b, block, &Jb);
  clu_det da, db;
  double fa, fb;
  if (Ja == Jb && ha.mant != 0.0 && hb.mant != 0.0 && (ha.mant < 0) != (hb.mant < 0)) {
    fa = det_value(ha.mant, ha.exp2, hb.exp2);
    fb = det_value(hb.mant, hb.exp2, hb.exp2);
    *root = brent_det(s, block, 1, a, b, fa, fb, hb.exp2, tol_abs);
    return 1;
  }
  if (Ja != Jb && !use_unreduced) return -1;
  if (!s->f.det_free) return 0;  /* no pole-free determinant (Part 10's formulation): bisect on the count */
  da = form_det_free(s, a, block);
  db = form_det_free(s, b, block);
  fa = det_value(da.mant.re, da.exp2, db.exp2);
  fb = det_value(db.mant.re, db.exp2, db.exp2);
  if ((fa < 0 && fb > 0) || (fa > 0 && fb < 0)) {
    *root = brent_det(s, block, 0, a, b, fa, fb, db.exp2, tol_abs);
    return 1;
  }
  if (fa == 0.0 && a > 0.0) { *root = a; return 1; }
  if (fb == 0.0) { *root = b; return 1; }
  return 0;
}

/* The stopping width for an interval near om. */
static double width_tol(double om, double tol_abs) { return 4.0 * DBL_EPSILON * om + tol_abs; }

typedef struct { double a, b; int na, nb, extra; } ivl;

/* Bisections past isolation allowed to move poles out of a root's bracket. */
#define SHW_POLE_SPLITS 10

/* Count method for one block: appends the roots in [0, om_max) to L (as
** angular frequencies).  Returns SHW_OK, SHW_ENUMERIC or SHW_ENOMEM. */
static int roots_count_block(solver *s, int block, double om_max, char parity, rootlist *L,
                             char *err)
{
  double tol_abs = 1e-15 * om_max;
  int ntop, z0, i, rc, sp = 0, cap = 64;
  ivl *stack;
  ww_count(s, 0.0, block, &i, &z0);
  for (i = 0; i < z0; i++)
    if ((rc = rootlist_push(L, 0.0, parity)) != SHW_OK) return fail(err, rc, "out of memory");
  ww_count(s, om_max, block, &ntop, NULL);
  if (ntop < z0) return fail(err, SHW_ENUMERIC, "inconsistent eigenvalue count at f = 0");
  if (ntop > SHW_MAXROOTS)
    return fail(err, SHW_EINPUT, "fmax = %g Hz: more than %d roots below it (lower fmax)", om_max / (2 * PI), SHW_MAXROOTS);
  stack = malloc(sizeof(ivl) * cap);
  if (!stack) return fail(err, SHW_ENOMEM, "out of memory");
  stack[sp].a = 0.0; stack[sp].b = om_max; stack[sp].na = z0; stack[sp].nb = ntop; stack[sp].extra = 0; sp++;
  while (sp > 0) {
    ivl v = stack[--sp];
    int m = v.nb - v.na;
    if (m <= 0) continue;
    if (v.b - v.a <= width_tol(v.b, tol_abs)) {      /* degenerate: m equal roots */
      for (i = 0; i < m; i++)
        if ((rc = rootlist_push(L, 0.5 * (v.a + v.b), parity)) != SHW_OK) goto oom;
      continue;
    }
    if (m == 1) {
      double r;
      if (polish_root(s, block, v.a, v.b, tol_abs, v.extra >= SHW_POLE_SPLITS, &r) == 1) {
        if ((rc = rootlist_push(L, r, parity)) != SHW_OK) goto oom;
        continue;
      }
      v.extra++; /* a pole inside, or no sign change seen: bisect on the count */
    }
    {
      double mid = 0.5 * (v.a + v.b);
      int nm;
      ww_count(s, mid, block, &nm, NULL);
      if (nm < v.na || nm > v.nb) {
        free(stack);
        return fail(err, SHW_ENUMERIC,
                    "eigenvalue count not monotone near f = %.6g Hz (N too large for double precision?)",
                    mid / (2 * PI));
      }
      if (sp + 2 > cap) {
        ivl *ns = realloc(stack, sizeof(ivl) * cap * 2);
        if (!ns) goto oom;
        stack = ns;
        cap *= 2;
      }
      /* push the right half first so that the left one is done first */
      stack[sp].a = mid; stack[sp].b = v.b; stack[sp].na = nm; stack[sp].nb = v.nb; stack[sp].extra = v.extra; sp++;
      stack[sp].a = v.a; stack[sp].b = mid; stack[sp].na = v.na; stack[sp].nb = nm; stack[sp].extra = v.extra; sp++;
    }
  }
  free(stack);
  return SHW_OK;
oom:
  free(stack);
  return fail(err, SHW_ENOMEM, "out of memory");
}

/* The sign of the real part of the unreduced determinant (0 when zero). */
static int det_sign(solver *s, double om, int block)
{
  clu_det d = form_det_free(s, om, block);
  return (d.mant.re > 0) - (d.mant.re < 0);
}

/* Scan method for one block: the paper's scan-and-bisect on the unreduced
** determinant with step dom. */
static int roots_scan_block(solver *s, int block, double om_max, double dom, char parity,
                            rootlist *L, char *err)
{
  double tol_abs = 1e-15 * om_max, a = 0.0;
  int sa = det_sign(s, 0.0, block), rc;
  long i, nstep = (long)ceil(om_max / dom);
  if (sa == 0 && (rc = rootlist_push(L, 0.0, parity)) != SHW_OK)
    return fail(err, rc, "out of memory");
  for (i = 1; i <= nstep; i++) {
    double b = (i == nstep) ? om_max : i * dom;
    int sb = det_sign(s, b, block);
    if (sb == 0 && b < om_max) {
      if ((rc = rootlist_push(L, b, parity)) != SHW_OK) return fail(err, rc, "out of memory");
    } else if (sa != 0 && sb != 0 && sa != sb) {
      double lo = a, hi = b;
      int slo = sa;
      while (hi - lo > width_tol(hi, tol_abs)) {
        double mid = 0.5 * (lo + hi);
        int sm = det_sign(s, mid, block);
        if (sm == 0) { lo = hi = mid; break; }
        if (sm == slo) lo = mid; else hi = mid;
      }
      if ((rc = rootlist_push(L, 0.5 * (lo + hi), parity)) != SHW_OK)
        return fail(err, rc, "out of memory");
    }
    a = b;
    sa = sb;
  }
  return SHW_OK;
}

/* ====================================================================== */
/* Part 7. The flat plate (Eq. 18)                                        */
/* ====================================================================== */
/*
** Without stubs X = 0 and each order decouples: k1 sin(2 k1 h) = 0, so
** k1 = m pi / (2h), m = 0, 1, 2, ..., i.e. (omega/c)^2 = k2^2 + (m pi/2h)^2,
** the paper's Eq. (18) written for the frequency.
*/

static int cmp_root(const void *pa, const void *pb)
{
  const shw_root *a = pa, *b = pb;
  if (a->f < b->f) return -1;
  if (a->f > b->f) return 1;
  return (a->parity > b->parity) - (a->parity < b->parity);
}

int shw_flat_roots(const shw_cell *c, double K, const shw_opts *o, shw_root **roots,
                   int *nroots, char *err)
{
  rootlist L = {0, 0, NULL};
  int g, m, rc;
  double cs, k;
  if ((rc = shw_cell_check(c, err)) != SHW_OK) return rc;
  if ((rc = opts_check(o, err)) != SHW_OK) return rc;
  cs = sqrt(c->mu / c->rho);
  k = K * PI / c->l;
  for (g = -o->N; g <= o->N; g++) {
    double k2 = k + 2.0 * PI * g / c->l;
    for (m = 0;; m++) {
      double km = m * PI / (2.0 * c->h), f = cs * sqrt(k2 * k2 + km * km) / (2.0 * PI); /* Eq. (18) */
      if (f >= o->fmax) break;
      if (rootlist_push(&L, f, (m & 1) ? 'A' : 'S') != SHW_OK) {
        free(L.r);
        return fail(err, SHW_ENOMEM, "out of memory");
      }
    }
  }
  if (L.n > 1) qsort(L.r, L.n, sizeof(shw_root), cmp_root);
  *roots = L.r;
  *nroots = L.n;
  return SHW_OK;
}

/* ====================================================================== */
/* Part 8. The public entry points                                        */
/* ====================================================================== */
/*
** What a user of shwave.h calls for one cell at one k: shw_roots (every
** root below fmax, by Part 6's count or scan method, block by block with
** the parity of a mirror-symmetric cell; roots_guided does the same warm,
** from guesses bracketed first, for Part 11's levels), shw_count (the count
** J alone) and shw_det (Part 4's pole-free determinant, for tests).  Each
** builds the solver of Part 3b, asks and frees it.
*/

static int roots_warm(solver *s, int block, double om_max, char parity, const double *g, int ng, double rel,
                      rootlist *L, char *err);

/* The count method for one block, through the guesses of its parity first. */
static int roots_block_guided(solver *s, int block, double om_max, char parity, const shw_root *guess, int nguess,
                              double rel, rootlist *L, char *err)
{
  if (guess && nguess > 0) {
    double *g = malloc(sizeof(double) * nguess);
    int i, n = 0, r;
    if (!g) return fail(err, SHW_ENOMEM, "out of memory");
    for (i = 0; i < nguess; i++)
      if (guess[i].parity == parity && 2.0 * PI * guess[i].f < om_max) g[n++] = 2.0 * PI * guess[i].f;
    r = roots_warm(s, block, om_max, parity, g, n, rel, L, err);
    free(g);
    if (r != 0) return r > 0 ? SHW_OK : SHW_ENOMEM;
  }
  return roots_count_block(s, block, om_max, parity, L, err);
}

/* roots_warm: the roots of `block` in [0, om_max) when they lie one each in
** brackets [g (1 - rel), g (1 + rel)] around the guesses g[0..ng-1]
** (ascending, angular frequencies; e.g. the roots of a coarser truncation):
** accepted only if the count is exactly i at the bottom and i + 1 at the top
** of bracket i and ng at om_max -- then no root is missed or doubled, as
** between brackets the count does not change.  Returns 1 with the roots
** appended to L, 0 when the guesses do not fit (L unchanged: the caller
** falls back on roots_count_block), or -1 with err set. */
static int roots_warm(solver *s, int block, double om_max, char parity, const double *g, int ng, double rel,
                      rootlist *L, char *err)
{
  int i, c0, z0, ctop, n0 = L->n;
  ww_count(s, 0.0, block, &c0, &z0);
  ww_count(s, om_max, block, &ctop, NULL);
  if (ctop != ng) return 0;
  for (i = 0; i < ng; i++) {
    double a = g[i] * (1.0 - rel), b = g[i] * (1.0 + rel), r;
    int ca, cb, ok;
    if (g[i] == 0.0) {  /* a root at zero frequency: the count's own */
      if (i >= z0) { L->n = n0; return 0; }
      if (rootlist_push(L, 0.0, parity) != SHW_OK) return fail(err, SHW_ENOMEM, "out of memory"), -1;
      continue;
    }
    if (b >= om_max || (i + 1 < ng && b >= g[i + 1] * (1.0 - rel))) { L->n = n0; return 0; }
    ww_count(s, a, block, &ca, NULL);
    ww_count(s, b, block, &cb, NULL);
    ok = ca == i && cb == i + 1 && polish_root(s, block, a, b, 1e-15 * om_max, 1, &r) == 1;
    if (!ok) { L->n = n0; return 0; }
    if (rootlist_push(L, r, parity) != SHW_OK) return fail(err, SHW_ENOMEM, "out of memory"), -1;
  }
  return 1;
}

/* roots_guided: shw_roots, with guesses (previous roots in Hz with their
** parities, may be NULL) tried first for each block through roots_warm. */
static int roots_guided(cellref cr, double K, const shw_opts *o, const shw_root *guess, int nguess,
                        double rel, shw_root **roots, int *nroots, shw_info *info, char *err);

int shw_roots(const shw_cell *c, double K, const shw_opts *o, shw_root **roots, int *nroots,
              shw_info *info, char *err)
{
  return roots_guided(cellref_paper(c), K, o, NULL, 0, 0.0, roots, nroots, info, err);
}

static int roots_guided(cellref cr, double K, const shw_opts *o, const shw_root *guess, int nguess,
                        double rel, shw_root **roots, int *nroots, shw_info *info, char *err)
{
  solver s;
  rootlist L = {0, 0, NULL};
  int rc, i;
  double om_max, dom = 0.0;
  if ((rc = solver_open(&s, cr, K, o, err)) != SHW_OK) return rc;
  om_max = 2.0 * PI * o->fmax;
  if (o->method == SHW_METHOD_SCAN) {
    double df = o->df > 0.0 ? o->df : o->fmax / 2000.0;
    dom = 2.0 * PI * df;
    if (o->fmax / df > 1e8) {
      solver_free(&s);
      return fail(err, SHW_EINPUT, "df must be at least fmax/1e8 = %g Hz", o->fmax / 1e8);
    }
  }
  if (s.sym) {
    int blocks[2] = {BLOCK_S, BLOCK_A};
    char par[2] = {'S', 'A'};
    for (i = 0; i < 2 && rc == SHW_OK; i++)
      rc = (o->method == SHW_METHOD_SCAN)
               ? roots_scan_block(&s, blocks[i], om_max, dom, par[i], &L, err)
               : roots_block_guided(&s, blocks[i], om_max, par[i], guess, nguess, rel, &L, err);
  } else {
    rc = (o->method == SHW_METHOD_SCAN)
             ? roots_scan_block(&s, BLOCK_FULL, om_max, dom, '-', &L, err)
             : roots_block_guided(&s, BLOCK_FULL, om_max, '-', guess, nguess, rel, &L, err);
  }
  if (rc != SHW_OK) {
    free(L.r);
    solver_free(&s);
    return rc;
  }
  for (i = 0; i < L.n; i++) {
    L.r[i].f /= 2.0 * PI;
    if (!(L.r[i].f >= 0.0 && L.r[i].f < o->fmax)) {  /* never print a NaN */
      double bad = L.r[i].f;
      free(L.r);
      solver_free(&s);
      return fail(err, SHW_ENUMERIC, "root finder produced f = %g Hz outside [0, fmax)", bad);
    }
  }
  if (L.n > 1) qsort(L.r, L.n, sizeof(shw_root), cmp_root);
  if (info) {
    info->nevals = (int)s.nevals;
    info->df = dom / (2.0 * PI);
    info->N = o->N;
  }
  solver_free(&s);
  *roots = L.r;
  *nroots = L.n;
  return SHW_OK;
}

/* count_of: shw_count for a cell of either kind. */
static int count_of(cellref cr, double K, const shw_opts *o, double f, int *count, char *err)
{
  solver s;
  int rc, n, z;
  if ((rc = solver_open(&s, cr, K, o, err)) != SHW_OK) return rc;
  if (!(f >= 0.0 && f <= DBL_MAX)) {
    solver_free(&s);
    return fail(err, SHW_EINPUT, "f must be a finite number >= 0 [Hz]");
  }
  if (f == 0.0) {
    *count = 0;
  } else if (s.sym) {
    ww_count(&s, 2 * PI * f, BLOCK_S, &n, NULL);
    ww_count(&s, 2 * PI * f, BLOCK_A, &z, NULL);
    *count = n + z;
  } else {
    ww_count(&s, 2 * PI * f, BLOCK_FULL, &n, NULL);
    *count = n;
  }
  solver_free(&s);
  return SHW_OK;
}

int shw_count(const shw_cell *c, double K, const shw_opts *o, double f, int *count, char *err)
{
  return count_of(cellref_paper(c), K, o, f, count, err);
}

/* det_of: shw_det for a cell of either kind (a general cell's through its
** formulation's pole-free determinant, Part 12). */
static int det_of(cellref cr, double K, const shw_opts *o, double f, int block, double *mant, double *mant_im,
                  int *exp2, char *err)
{
  solver s;
  clu_det d;
  int rc;
  if ((rc = solver_open(&s, cr, K, o, err)) != SHW_OK) return rc;
  if (block < 0 || block > 2 || (block != BLOCK_FULL && !s.sym)) {
    solver_free(&s);
    return fail(err, SHW_EINPUT, "block must be 0, or 1 or 2 for a mirror-symmetric cell");
  }
  if (cr.g && !s.f.det_free) {
    solver_free(&s);
    return fail(err, SHW_EINPUT, "the matched determinant needs the paper basis (SHW_BASIS_PAPER)");
  }
  d = cr.g ? form_det_free(&s, 2.0 * PI * f, block) : unreduced_det(&s, 2.0 * PI * f, block);
  *mant = d.mant.re;
  if (mant_im) *mant_im = d.mant.im;
  *exp2 = d.exp2;
  solver_free(&s);
  return SHW_OK;
}

int shw_det(const shw_cell *c, double K, const shw_opts *o, double f, int block,
            double *mant, double *mant_im, int *exp2, char *err)
{
  return det_of(cellref_paper(c), K, o, f, block, mant, mant_im, exp2, err);
}

/* ====================================================================== */
/* Part 8b. Band structure: one band at a time, band gaps, mode shapes    */
/*          (the paper's Figs. 2-4)                                       */
/* ====================================================================== */

/* The blocks of a cell: S and A for a mirror-symmetric cell, else FULL.  */
static int cell_blocks(const solver *s, int *blocks, char *par)
{
  if (s->sym) {
    blocks[0] = BLOCK_S; par[0] = 'S';
    blocks[1] = BLOCK_A; par[1] = 'A';
    return 2;
  }
  blocks[0] = BLOCK_FULL; par[0] = '-';
  return 1;
}

/* Counts over all blocks at om; cnt[b] (out) per block, returns the sum. */
static int total_count(solver *s, double om, const int *blocks, int nb, int *cnt, int *zer)
{
  int b, t = 0;
  for (b = 0; b < nb; b++) {
    ww_count(s, om, blocks[b], &cnt[b], zer ? &zer[b] : NULL);
    t = count_add(t, cnt[b]);
  }
  return t;
}

/* solver_nth_root: the band-th eigenfrequency (1-based, ascending over all
** blocks, or over block number `only` of cell_blocks() alone when
** only >= 0) below om_hi, as an angular frequency in *om, with its parity.
** Isolated by bisection on the eigenvalue count, polished by Brent
** (polish_root: on det(H) when no pole is in the bracket, else on the
** matched determinant of its block).  Returns SHW_OK, SHW_EINPUT when fewer
** than `band` roots lie below om_hi, or SHW_ENUMERIC. */
static int solver_nth_root(solver *s, int band, double om_hi, int only, double *om, char *parity, char *err)
{
  int blocks[2], cl[2], ch[2], cm[2], z0[2], nb, b, tl, th;
  char par[2];
  double lo = 0.0, hi = om_hi, tol_abs = 1e-15 * om_hi;
  nb = cell_blocks(s, blocks, par);
  if (only >= 0 && only < nb) {  /* one block alone */
    blocks[0] = blocks[only];
    par[0] = par[only];
    nb = 1;
  }
  (void)total_count(s, 0.0, blocks, nb, cl, z0);
  tl = 0;
  for (b = 0; b < nb; b++) { cl[b] = z0[b]; tl += z0[b]; } /* roots at f = 0 */
  if (band <= tl) {           /* a root at exactly zero frequency */
    for (b = 0; b < nb && band > z0[b]; b++) band -= z0[b];
    *om = 0.0;
    *parity = par[b < nb ? b : 0];
    return SHW_OK;
  }
  th = total_count(s, hi, blocks, nb, ch, NULL);
  if (th > SHW_MAXROOTS)  /* issue 14: counts saturate (SHW_COUNT_CAP) far above this */
    return fail(err, SHW_EINPUT, "fmax = %g Hz: more than %d roots below it (lower --fmax)", om_hi / (2 * PI), SHW_MAXROOTS);
  if (th < band)
    return fail(err, SHW_EINPUT, "band %d: only %d roots below fmax = %g Hz", band, th, om_hi / (2 * PI));
  while (th - tl > 1 && hi - lo > width_tol(hi, tol_abs)) {
    double mid = 0.5 * (lo + hi);
    int tm = total_count(s, mid, blocks, nb, cm, NULL);
    if (tm < tl || tm > th)
      return fail(err, SHW_ENUMERIC, "eigenvalue count not monotone near f = %.6g Hz", mid / (2 * PI));
    if (tm >= band) { hi = mid; th = tm; memcpy(ch, cm, sizeof cm); }
    else { lo = mid; tl = tm; memcpy(cl, cm, sizeof cm); }
  }
  if (th - tl > 1) {          /* degenerate: assign parities in block order */
    int j = band - tl;
    for (b = 0; b < nb && j > ch[b] - cl[b]; b++) j -= ch[b] - cl[b];
    *om = 0.5 * (lo + hi);
    *parity = par[b < nb ? b : nb - 1];
    return SHW_OK;
  }
  for (b = 0; b < nb && ch[b] == cl[b]; b++) ;
  if (b == nb) return fail(err, SHW_ENUMERIC, "lost the bracket of band %d", band);
  *parity = par[b];
  {  /* polish; bisect on the count to move poles out of the bracket, or when no sign change is seen */
    int c0 = cl[b], extra = 0, r;
    while ((r = polish_root(s, blocks[b], lo, hi, tol_abs, extra >= SHW_POLE_SPLITS, om)) != 1 &&
           hi - lo > width_tol(hi, tol_abs)) {
      double mid = 0.5 * (lo + hi);
      int cmid;
      ww_count(s, mid, blocks[b], &cmid, NULL);
      if (cmid > c0) hi = mid; else lo = mid;
      extra++;
    }
    if (r != 1) *om = 0.5 * (lo + hi);
  }
  return SHW_OK;
}

/* band_freq_of: shw_band_freq for a cell of either kind. */
static int band_freq_of(cellref cr, double K, const shw_opts *o, int band, double *f, char *parity, char *err)
{
  solver s;
  int rc;
  double om;
  char p;
  if (band < 1) return fail(err, SHW_EINPUT, "band must be >= 1");
  if ((rc = solver_open(&s, cr, K, o, err)) != SHW_OK) return rc;
  rc = solver_nth_root(&s, band, 2.0 * PI * o->fmax, -1, &om, &p, err);
  solver_free(&s);
  if (rc != SHW_OK) return rc;
  *f = om / (2.0 * PI);
  if (parity) *parity = p;
  return SHW_OK;
}

int shw_band_freq(const shw_cell *c, double K, const shw_opts *o, int band, double *f, char *parity,
                  char *err)
{
  return band_freq_of(cellref_paper(c), K, o, band, f, parity, err);
}

/* Band i's frequency at K, or a status code.  K beyond the zone's ends
** +-1 is folded back (f(1 + x) = f(1 - x): bands are even about the zone
** ends, by time reversal and periodicity). */
static int band_at(cellref c, double K, const shw_opts *o, int band, double *f, char *err)
{
  if (K > 1.0) K = 2.0 - K;
  else if (K < -1.0) K = -2.0 - K;
  return band_freq_of(c, K, o, band, f, NULL, err);
}

/* Brent's search (golden sections and parabolas through the last three
** points) for the extremum of band i over K in [ka, kb] (sgn = +1
** maximum, -1 minimum) to BAND_EXT_KTOL in K, starting from the grid's best
** value fbest; returns the best frequency seen in *fext.  (Until issue 22
** this was 40 golden sections, 42 band solves an edge; Brent's takes about
** a quarter of them for the same edge: at a smooth extremum the frequency
** moves as (dK)^2, so a K within 1e-8 gives the edge within 1e-16 f''
** -- test_perf_band_extremum measures the difference, below 1e-11 f.) */
#define BAND_EXT_KTOL 1e-8
#define BAND_EXT_MAXIT 60
static int band_extremum(cellref c, const shw_opts *o, int band, double ka, double kb, int sgn,
                         double fbest, double *fext, double *kext, char *err)
{
  const double cg = 0.3819660112501051;  /* 2 - the golden ratio */
  double x, w, v, fx, fw, fv, d = 0.0, e = 0.0, best = fbest;
  int it, rc;
  if (kext) *kext = -2.0;                /* the start's (not known here) unless bettered */
  x = w = v = ka + cg * (kb - ka);
  if ((rc = band_at(c, x, o, band, &fx, err)) != SHW_OK) return rc;
  if (sgn * fx > sgn * best) { best = fx; if (kext) *kext = x; }
  fx = -sgn * fx;                        /* minimised */
  fw = fv = fx;
  for (it = 0; it < BAND_EXT_MAXIT; it++) {
    double xm = 0.5 * (ka + kb), tol1 = BAND_EXT_KTOL, tol2 = 2.0 * tol1, u, fu;
    if (fabs(x - xm) <= tol2 - 0.5 * (kb - ka)) break;
    if (fabs(e) > tol1) {                /* a parabola through x, w, v */
      double r = (x - w) * (fx - fv), q = (x - v) * (fx - fw), p = (x - v) * q - (x - w) * r, et;
      q = 2.0 * (q - r);
      if (q > 0.0) p = -p;
      q = fabs(q);
      et = e;
      e = d;
      if (fabs(p) >= fabs(0.5 * q * et) || p <= q * (ka - x) || p >= q * (kb - x)) {
        e = x >= xm ? ka - x : kb - x;   /* not acceptable: a golden section */
        d = cg * e;
      } else {
        d = p / q;
        u = x + d;
        if (u - ka < tol2 || kb - u < tol2) d = xm >= x ? tol1 : -tol1;
      }
    } else {
      e = x >= xm ? ka - x : kb - x;
      d = cg * e;
    }
    u = fabs(d) >= tol1 ? x + d : x + (d >= 0 ? tol1 : -tol1);
    if ((rc = band_at(c, u, o, band, &fu, err)) != SHW_OK) return rc;
    if (sgn * fu > sgn * best) { best = fu; if (kext) *kext = u; }
    fu = -sgn * fu;
    if (fu <= fx) {
      if (u >= x) ka = x; else kb = x;
      v = w; fv = fw; w = x; fw = fx; x = u; fx = fu;
    } else {
      if (u < x) ka = u; else kb = u;
      if (fu <= fw || w == x) { v = w; fv = fw; w = u; fw = fu; }
      else if (fu <= fv || v == x || v == w) { v = u; fv = fu; }
    }
  }
  *fext = best;
  return SHW_OK;
}

/* The relative width below which two band extrema (a gap's limits) are taken to touch. */
#define SHW_GAP_MIN 1e-7

/* GAPS_FMAX_MARGIN (the prelude): shw_gaps' search beyond fmax. */

/* An end of an extremum's bracket: K, clipped to the grid's end `end`
** (side -1: lower, +1: upper) unless that end is a zone end (K l / pi = 0
** or +-1), about which every band is even: there the bracket reaches
** across it (band_at folds it back), so that an extremum at the zone end
** lies inside its bracket, where Brent's parabolas find it at once. */
/* K is a zone end, K l / pi = 0 or +-1: there every band of the
** corner-exact formulation (which sums every Bloch order) is even in K, so
** an extreme of the grid at K is a stationary point and is taken as the
** edge (Brent's search across it finds the same value to rounding).  Not
** so the paper's truncation (orders -N..N about gamma = 0 break the
** periodicity in k): its N = 3 band 1 of Fig. 2(a) peaks 0.017 Hz inside
** the zone end, so its edges are always refined. */
static int gaps_zone_end(double K) { return K == 0.0 || fabs(K) == 1.0; }

static double gaps_kend(double end, double K, int side)
{
  int zone = end == 0.0 || fabs(end) == 1.0;
  if (side < 0) return K < end && !zone ? end : K;
  return K > end && !zone ? end : K;
}

/* The gap above band i is closed when the number of symmetric ('S') roots
** among bands 1..i differs between two of the grid's K (r[j]: kpts root
** lists, bands ascending): a gap would separate bands i and i + 1 by a
** curve in (K, f) that no root meets, and the number of S roots below it
** could not change with K (each block's roots move continuously with K).
** So band i touches band i + 1 somewhere, an S band crossing an A band,
** and no search is needed (it would find a kink, Brent's slowest case).
** 0 when not known: a cell without parities ('-'), or the same numbers.
** gaps_parity_sep: the same over the K where bands i and i + 1 are more
** than sep f apart (sep > 0: roots known to sep/2, whose order there is
** then that of the exact ones); gaps_parity_closed: over every K. */
static int gaps_parity_sep(shw_root *const *r, int kpts, int i, double sep)
{
  int j, b, n0 = -1;
  for (j = 0; j < kpts; j++) {
    int nS = 0;
    if (sep > 0.0 && !(r[j][i].f - r[j][i - 1].f > sep * r[j][i].f)) continue;  /* parities not settled here */
    for (b = 0; b < i; b++) {
      if (r[j][b].parity == '-') return 0;
      nS += r[j][b].parity == 'S';
    }
    if (n0 < 0) n0 = nS;
    else if (nS != n0) return 1;
  }
  return 0;
}

static int gaps_parity_closed(shw_root *const *r, int kpts, int i)
{
  return gaps_parity_sep(r, kpts, i, 0.0);
}

/* gaps_of: shw_gaps for a cell of either kind. */
static int gaps_of(cellref c, const shw_opts *o, double kmin, double kmax, int kpts, shw_gap **gaps, int *ngaps,
                   char *err)
{
  shw_opts oe = *o;
  shw_root **r = NULL;
  int *n = NULL, j, i, nbmin = 1 << 30, rc = SHW_OK, ng = 0, cap = 0;
  shw_gap *G = NULL;
  if (kpts < 2 || kpts > 100000) return fail(err, SHW_EINPUT, "kpts must be in [2, 100000]");
  if (!(kmin >= -1.0 && kmax <= 1.0 && kmin < kmax)) return fail(err, SHW_EINPUT, "need -1 <= kmin < kmax <= 1");
  oe.fmax = GAPS_FMAX_MARGIN * o->fmax;  /* so that the band above the last gap is whole */
  r = calloc(kpts, sizeof *r);
  n = calloc(kpts, sizeof *n);
  if (!r || !n) { free(r); free(n); return fail(err, SHW_ENOMEM, "out of memory"); }
  for (j = 0; j < kpts && rc == SHW_OK; j++) {
    rc = roots_guided(c, kmin + (kmax - kmin) * j / (kpts - 1.0), &oe, NULL, 0, 0.0, &r[j], &n[j], NULL, err);
    if (rc == SHW_OK && n[j] < nbmin) nbmin = n[j];
  }
  for (i = 1; rc == SHW_OK && i < nbmin; i++) {  /* gap above band i? */
    double fmaxi = -1.0, fmini = DBL_MAX;
    int jmax = 0, jmin = 0;
    for (j = 0; j < kpts; j++) {
      if (r[j][i - 1].f > fmaxi) { fmaxi = r[j][i - 1].f; jmax = j; }
      if (r[j][i].f < fmini) { fmini = r[j][i].f; jmin = j; }
    }
    if (fmaxi >= o->fmax || fmini - fmaxi <= SHW_GAP_MIN * (fmini + fmaxi) || gaps_parity_closed(r, kpts, i)) continue;
    {  /* refine both edges between the neighbouring grid points; an extreme at a zone end is taken there */
      double dk = (kmax - kmin) / (kpts - 1.0), lo = fmaxi, hi = fmini;
      double ka = kmin + (kmax - kmin) * jmax / (kpts - 1.0), kb = kmin + (kmax - kmin) * jmin / (kpts - 1.0);  /* the grid's K */
      int even = o->basis == SHW_BASIS_EDGE;  /* its bands are even about the zone ends; the paper's truncated ones are not */
      if (!(even && gaps_zone_end(ka)))
        rc = band_extremum(c, &oe, i, gaps_kend(kmin, ka - dk, -1), gaps_kend(kmax, ka + dk, +1), +1, fmaxi, &lo, NULL, err);
      if (rc == SHW_OK && !(even && gaps_zone_end(kb)))
        rc = band_extremum(c, &oe, i + 1, gaps_kend(kmin, kb - dk, -1), gaps_kend(kmax, kb + dk, +1), -1, fmini, &hi, NULL, err);
      if (rc != SHW_OK) break;
      if (hi - lo <= SHW_GAP_MIN * (hi + lo)) continue;
      if (ng == cap) {
        shw_gap *t = realloc(G, sizeof(shw_gap) * (cap ? 2 * cap : 8));
        if (!t) { rc = fail(err, SHW_ENOMEM, "out of memory"); break; }
        G = t;
        cap = cap ? 2 * cap : 8;
      }
      G[ng].lo = lo; G[ng].hi = hi; G[ng].band = i;
      G[ng].lo_err = G[ng].hi_err = 0.0;
      ng++;
    }
  }
  for (j = 0; j < kpts; j++) free(r[j]);
  free(r); free(n);
  if (rc != SHW_OK) { free(G); return rc; }
  *gaps = G;
  *ngaps = ng;
  return SHW_OK;
}

int shw_gaps(const shw_cell *c, const shw_opts *o, double kmin, double kmax, int kpts, shw_gap **gaps,
             int *ngaps, char *err)
{
  return gaps_of(cellref_paper(c), o, kmin, kmax, kpts, gaps, ngaps, err);
}

/* ---------------------------------------------------------------------- */
/* Mode shapes: the null vector of the matched system                     */
/* ---------------------------------------------------------------------- */

struct shw_mode {
  shw_cell c;
  double k, om, cs;
  int N, ng, ns, up, dn, block;
  char parity;
  double f;
  double *k2;
  cx *a, *b, *C, *D;  /* a_g, b_g (scaled basis of Part 2), C_n, D_m */
  cx phase;           /* normalisation factor applied to every value */
  shw_gcell *g;       /* a general cell's mode (Part 12): its cell, or NULL */
  cx *Cg;             /* its stub amplitudes C_jn [nstubs][ns] */
  int (*eval)(const shw_mode *m, double x1, double x2, double *re, double *im); /* its shw_mode_eval, or NULL */
};

void shw_mode_free(shw_mode *m)
{
  if (!m) return;
  free(m->k2); free(m->a); free(m->b); free(m->C); free(m->D);
  free(m->g); free(m->Cg);
  free(m);
}

/* Plate basis functions of one order at x1, with the scaling of Part 2:
** C(x1), S(x1) and their x1-derivatives. */
static void plate_basis(double z, double h, double x1, double *C, double *S, double *dC, double *dS)
{
  if (z > 0.0) {
    double k1 = sqrt(z);
    *C = cos(k1 * x1); *S = sin(k1 * x1) / k1;      /* Eq. (2) */
    *dC = -k1 * sin(k1 * x1); *dS = cos(k1 * x1);   /* Eq. (3) over mu */
  } else if (z == 0.0) {
    *C = 1.0; *S = x1; *dC = 0.0; *dS = 1.0;
  } else {  /* cosh, sinh/kappa times exp(-kappa h), without overflow */
    double kap = sqrt(-z), ep = exp(kap * (x1 - h)), em = exp(-kap * (x1 + h));
    *C = 0.5 * (ep + em); *S = 0.5 * (ep - em) / kap;
    *dC = 0.5 * kap * (ep - em); *dS = 0.5 * (ep + em);
  }
}

/* Stub mode profile along x1 at distance s = (top - x1) from the free top,
** scaled as in Part 2 (divided by cosh(kappa d) when evanescent), and its
** derivative with respect to s. */
static void stub_profile(double q2, double d, double s, double *v, double *dv)
{
  if (q2 > 0.0) {
    double q = sqrt(q2);
    *v = cos(q * s); *dv = -q * sin(q * s);  /* Eq. (4), Eq. (5); Eq. (6), Eq. (7) over mu */
  } else if (q2 == 0.0) {
    *v = 1.0; *dv = 0.0;
  } else {
    double kap = sqrt(-q2), e = exp(-kap * (d - s)), den = 1.0 + exp(-2.0 * kap * d);
    double e2 = exp(-2.0 * kap * s);
    *v = e * (1.0 + e2) / den; *dv = kap * e * (1.0 - e2) / den;
  }
}

/* The plate field and its x1-derivative at (x1, x2), unnormalised. */
static void mode_plate(const shw_mode *m, double x1, double x2, cx *u, cx *du1)
{
  int g;
  double k0sq = (m->om / m->cs) * (m->om / m->cs);
  *u = cx_make(0, 0);
  *du1 = cx_make(0, 0);
  for (g = 0; g < m->ng; g++) {
    double C, S, dC, dS;
    cx e = cx_make(cos(m->k2[g] * x2), sin(m->k2[g] * x2)), v, dv;
    plate_basis(k0sq - m->k2[g] * m->k2[g], m->c.h, x1, &C, &S, &dC, &dS);
    v = cx_add(cx_scale(m->a[g], C), cx_scale(m->b[g], S));
    dv = cx_add(cx_scale(m->a[g], dC), cx_scale(m->b[g], dS));
    *u = cx_add(*u, cx_mul(v, e));
    *du1 = cx_add(*du1, cx_mul(dv, e));
  }
}

/* The stub field (upper if up, else lower) and its x1-derivative at
** (x1, x2), unnormalised; zero when that stub is absent. */
static void mode_stub(const shw_mode *m, int up, double x1, double x2, cx *u, cx *du1)
{
  int n;
  double w = up ? m->c.w_up : m->c.w_down, d = up ? m->c.d_up : m->c.d_down;
  double k0sq = (m->om / m->cs) * (m->om / m->cs), s = up ? m->c.h + d - x1 : m->c.h + d + x1;
  const cx *A = up ? m->C : m->D;
  *u = cx_make(0, 0);
  *du1 = cx_make(0, 0);
  if (!(up ? m->up : m->dn)) return;
  for (n = 0; n < m->ns; n++) {
    double al = n * PI / w, v, dv, cw = cos(al * (x2 + 0.5 * w));
    stub_profile(k0sq - al * al, d, s, &v, &dv);
    *u = cx_add(*u, cx_scale(A[n], v * cw));
    *du1 = cx_add(*du1, cx_scale(A[n], (up ? -dv : dv) * cw));  /* ds/dx1 = -1 (up, Eq. (6)), +1 (down, Eq. (7)) */
  }
}

/* Which region holds (x1, x2): 0 plate, 1 upper stub, 2 lower stub, -1 none
** (x2 is taken in the cell, -l/2 <= x2 <= l/2). */
static int mode_region(const shw_mode *m, double x1, double x2)
{
  const shw_cell *c = &m->c;
  if (fabs(x1) <= c->h) return 0;
  if (m->up && x1 > c->h && x1 <= c->h + c->d_up && fabs(x2) <= 0.5 * c->w_up) return 1;
  if (m->dn && x1 < -c->h && x1 >= -c->h - c->d_down && fabs(x2) <= 0.5 * c->w_down) return 2;
  return -1;
}

/* The mode's displacement u(x1, x2) (the phase-normalised field) by the
** expansion of region reg (0 the plate, 1 the upper stub, 2 the lower one,
** as mode_region numbers them), wherever (x1, x2) lies: inside that region
** the field, outside it the expansion's analytic continuation. */
static void mode_eval_region(const shw_mode *m, int reg, double x1, double x2, double *re, double *im)
{
  cx u, du;
  if (reg == 0) mode_plate(m, x1, x2, &u, &du);
  else mode_stub(m, reg == 1, x1, x2, &u, &du);
  u = cx_mul(u, m->phase);
  *re = u.re;
  *im = u.im;
}

int shw_mode_eval_region(const shw_mode *m, int region, double x1, double x2, double *re, double *im)
{
  if (region < 0 || region > 2 || (region == 1 && !m->up) || (region == 2 && !m->dn)) {
    *re = *im = 0.0;
    return 0;
  }
  mode_eval_region(m, region, x1, x2, re, im);
  return 1;
}

int shw_mode_eval(const shw_mode *m, double x1, double x2, double *re, double *im)
{
  int reg;
  if (m->eval) return m->eval(m, x1, x2, re, im);  /* a general cell's (Part 12) */
  reg = mode_region(m, x1, x2);
  if (reg < 0) { *re = *im = 0.0; return 0; }
  mode_eval_region(m, reg, x1, x2, re, im);
  return 1;
}

double shw_mode_freq(const shw_mode *m) { return m->f; }
char shw_mode_parity(const shw_mode *m) { return m->parity; }

/* null_vector: the null vector x[n] of the (singular) n x n matrix A by
** inverse iteration: A factored in place (piv), an exactly zero pivot made
** tiny, two solves from x = 1, each scaled to max |x_i| = 1.  SHW_OK, or
** SHW_ENUMERIC if a solve gives no finite vector. */
static int null_vector(int n, cx *A, int *piv, cx *x, char *err)
{
  int i, it;
  clu_factor(n, A, piv, NULL);
  for (i = 0; i < n; i++) {  /* an exactly singular pivot becomes tiny */
    cx *d = &A[i * n + i];
    if (d->re == 0.0 && d->im == 0.0) d->re = DBL_EPSILON;
  }
  for (i = 0; i < n; i++) x[i] = cx_make(1.0, 0.0);
  for (it = 0; it < 2; it++) {
    double nrm = 0.0;
    clu_solve(n, 1, A, piv, x);
    for (i = 0; i < n; i++) nrm = fmax(nrm, cx_abs1(x[i]));
    if (!(nrm > 0.0 && nrm <= DBL_MAX))
      return fail(err, SHW_ENUMERIC, "mode shape: the null vector could not be computed");
    for (i = 0; i < n; i++) x[i] = cx_scale(x[i], 1.0 / nrm);
  }
  return SHW_OK;
}

/* paper_mode: the mode's fields at its root om (the paper's formulation's
** mode, ctx the solver): the null vector of Part 4's matched system of
** block m->block by inverse iteration, unpacked into m->k2, a, b, C, D
** (sizes m->ng, m->ns).  SHW_OK, SHW_ENOMEM or SHW_ENUMERIC; what it
** allocated belongs to m either way. */
static int paper_mode(void *ctx, shw_mode *m, double om, char *err)
{
  solver *s = ctx;
  int n, i, g, rc;
  cx *x;
  m->k2 = malloc(sizeof(double) * s->ng);
  m->a = calloc(s->ng, sizeof(cx)); m->b = calloc(s->ng, sizeof(cx));
  m->C = calloc(s->ns, sizeof(cx)); m->D = calloc(s->ns, sizeof(cx));
  n = unreduced_dim(s, m->block);
  x = malloc(sizeof(cx) * n);
  if (!m->k2 || !m->a || !m->b || !m->C || !m->D || !x) {
    free(x);
    return fail(err, SHW_ENOMEM, "out of memory");
  }
  memcpy(m->k2, s->k2, sizeof(double) * s->ng);
  n = unreduced_assemble(s, om, m->block);  /* the (singular) matched system at the root */
  if ((rc = null_vector(n, s->A, s->piv, x, err)) != SHW_OK) {
    free(x);
    return rc;
  }
  /* unpack: columns [a | b | C | D] as in unreduced_assemble */
  {
    int ng = s->ng, col = 0;
    if (m->block != BLOCK_A) for (g = 0; g < ng; g++) m->a[g] = x[col++];
    if (m->block != BLOCK_S) for (g = 0; g < ng; g++) m->b[g] = x[col++];
    if (s->up) for (i = 0; i < s->ns; i++) m->C[i] = x[col++];
    if (m->block == BLOCK_FULL && s->dn) for (i = 0; i < s->ns; i++) m->D[i] = x[col++];
    if (m->block == BLOCK_S && s->dn) for (i = 0; i < s->ns; i++) m->D[i] = m->C[i];
    if (m->block == BLOCK_A && s->dn) for (i = 0; i < s->ns; i++) m->D[i] = cx_scale(m->C[i], -1.0);
  }
  free(x);
  return SHW_OK;
}

/* mode_new: shw_mode_new with the block of the null vector forced to
** `force` (BLOCK_FULL for a symmetric cell, to check parity in the tests),
** or chosen by the root's parity when force < 0. */
static int mode_new(const shw_cell *c, double K, const shw_opts *o, int band, int force, shw_mode **out, char *err)
{
  solver s;
  shw_mode *m;
  int rc, i, blocks[2], nb;
  char par[2], p;
  double om, best = 0.0;
  cx ubest = cx_make(1, 0);
  if (band < 1) return fail(err, SHW_EINPUT, "band must be >= 1");
  if ((rc = solver_init(&s, c, K, o, err)) != SHW_OK) return rc;
  if ((rc = solver_nth_root(&s, band, 2.0 * PI * o->fmax, -1, &om, &p, err)) != SHW_OK) {
    solver_free(&s);
    return rc;
  }
  nb = cell_blocks(&s, blocks, par);
  m = calloc(1, sizeof *m);
  if (!m) { solver_free(&s); return fail(err, SHW_ENOMEM, "out of memory"); }
  m->c = *c; m->k = s.k; m->om = om; m->cs = s.cs; m->N = s.N; m->ng = s.ng; m->ns = s.ns;
  m->up = s.up; m->dn = s.dn; m->parity = p; m->f = om / (2 * PI);
  m->block = blocks[0];
  for (i = 0; i < nb; i++) if (par[i] == p) m->block = blocks[i];
  if (force >= 0) m->block = force;
  rc = s.f.mode(s.f.ctx, m, om, err);
  solver_free(&s);
  if (rc != SHW_OK) { shw_mode_free(m); return rc; }
  /* normalise: max |u| = 1 on a fixed sampling grid, real and positive there */
  m->phase = cx_make(1, 0);
  {
    int i1, i2, n1 = 81, n2 = 81;
    double top = c->h + (m->up ? c->d_up : 0), bot = -c->h - (m->dn ? c->d_down : 0);
    for (i1 = 0; i1 < n1; i1++)
      for (i2 = 0; i2 < n2; i2++) {
        double x1 = bot + (top - bot) * i1 / (n1 - 1.0), x2 = -0.5 * c->l + c->l * i2 / (n2 - 1.0), re, im;
        if (shw_mode_eval(m, x1, x2, &re, &im) && hypot(re, im) > best) {
          best = hypot(re, im);
          ubest = cx_make(re, im);
        }
      }
  }
  if (!(best > 0.0)) { shw_mode_free(m); return fail(err, SHW_ENUMERIC, "mode shape vanishes"); }
  m->phase = cx_scale(cx_conj(ubest), 1.0 / (best * best));
  *out = m;
  return SHW_OK;
}

int shw_mode_new(const shw_cell *c, double K, const shw_opts *o, int band, shw_mode **out, char *err)
{
  return mode_new(c, K, o, band, -1, out, err);
}

/* ---------------------------------------------------------------------- */
/* The local Bloch wave at one frequency: k and the group velocity        */
/* ---------------------------------------------------------------------- */

/* The j-th band of block `only` (-1: all bands) at K, in Hz; DBL_MAX when
** band j lies above o->fmax there. */
static int sband_at(const shw_cell *c, const shw_opts *o, int only, int j, double K, double *f, char *err)
{
  solver s;
  int rc;
  double om;
  char p;
  if ((rc = solver_init(&s, c, K, o, err)) != SHW_OK) return rc;
  rc = solver_nth_root(&s, j, 2.0 * PI * o->fmax, only, &om, &p, err);
  solver_free(&s);
  *f = om / (2.0 * PI);
  if (rc == SHW_EINPUT) { *f = DBL_MAX; rc = SHW_OK; }
  return rc;
}

/* shw_bloch_cg samples each band at CG_NK points in K = 0..1 (16 steps of
** 1/16: the first sign change of f_j(K) - f on this grid brackets the
** crossing; two crossings within one step would be seen as none), and
** differentiates with steps CG_DK and CG_DK / 2 in K, extrapolated: a
** truncation error O(CG_DK^4) against a rounding error ~ (root precision)
** / CG_DK, together below the 1e-8 that test_bloch_cg asks of c_g. */
#define CG_NK 17
#define CG_DK 1e-4

/* The crossing of band j (grid fk over K = i / (CG_NK - 1)) with f, refined
** by bisection in K, and the group velocity there into *K, *cg (see
** shw_bloch_cg); *K = -1 when band j does not cross f on the grid. */
static int bloch_cg_band(const shw_cell *c, const shw_opts *o, int only, int j, const double *fk, double f, double *K,
                         double *cg, char *err)
{
  enum { NK = CG_NK };
  double a, b, fa, fb, fmid = 0, h = CG_DK;
  int i, it, rc;
  *K = -1.0;
  for (i = 0; i + 1 < NK; i++)
    if ((fk[i] - f) * (fk[i + 1] - f) <= 0) break;
  if (i + 1 == NK) return SHW_OK;  /* band j lies below f everywhere on the grid */
  /* bisection in K on f_j(K) - f: the band is smooth between grid points */
  a = i / (NK - 1.0); b = (i + 1) / (NK - 1.0); fa = fk[i] - f; fb = fk[i + 1] - f;
  for (it = 0; it < 200 && b - a > 1e-13; it++) {
    double m = (fa == fb) ? 0.5 * (a + b) : a - fa * (b - a) / (fb - fa);  /* regula falsi, safeguarded */
    if (!(m > a + 0.01 * (b - a) && m < b - 0.01 * (b - a))) m = 0.5 * (a + b);
    if ((rc = sband_at(c, o, only, j, m, &fmid, err)) != SHW_OK) return rc;
    fmid -= f;
    if (fmid == 0) { a = b = m; break; }
    if ((fmid < 0) == (fa < 0)) { a = m; fa = fmid; } else { b = m; fb = fmid; }
  }
  *K = 0.5 * (a + b);
  {  /* d f / dK by differences of step h and h/2, extrapolated (error O(h^4)) */
    double d1, d2, fp, fm, fp2, fm2;
    if (*K + h <= 1.0 && *K - h >= 0.0) {
      if ((rc = sband_at(c, o, only, j, *K + h, &fp, err)) || (rc = sband_at(c, o, only, j, *K - h, &fm, err)) ||
          (rc = sband_at(c, o, only, j, *K + h / 2, &fp2, err)) || (rc = sband_at(c, o, only, j, *K - h / 2, &fm2, err)))
        return rc;
      d1 = (fp - fm) / (2 * h);
      d2 = (fp2 - fm2) / h;
    } else {  /* at a zone end: one-sided second-order differences */
      double s = (*K + h > 1.0) ? -1.0 : 1.0, f0 = f, f1, f2, g1, g2;
      if ((rc = sband_at(c, o, only, j, *K + s * h, &f1, err)) || (rc = sband_at(c, o, only, j, *K + 2 * s * h, &f2, err)) ||
          (rc = sband_at(c, o, only, j, *K + s * h / 2, &g1, err)) || (rc = sband_at(c, o, only, j, *K + s * h, &g2, err)))
        return rc;
      d1 = s * (-3 * f0 + 4 * f1 - f2) / (2 * h);
      d2 = s * (-3 * f0 + 4 * g1 - g2) / h;
    }
    /* cg = |d omega / dk| = 2 pi |df/dK| (dK/dk) = 2 l |df/dK| */
    *cg = 2.0 * c->l * fabs(4.0 * d2 - d1) / 3.0;
  }
  return SHW_OK;
}

int shw_bloch_cg_freqs(const shw_cell *c, const shw_opts *o, int nf, const double *f, char parity, double *K,
                       double *cg, int *band, char *err)
{
  enum { NK = CG_NK };
  double fk[NK];
  int j, i, q, rc, only, sym, left;
  char *done;
  shw_opts oe;
  if (!c || !o || nf < 0 || (nf > 0 && (!f || !K || !cg))) return fail(err, SHW_EINPUT, "no cell, options, frequencies or outputs");
  sym = cell_symmetric(c);
  oe = *o;
  if (parity == 'S' || parity == 'A') {
    if (!sym) return fail(err, SHW_EINPUT, "parity S or A needs a mirror-symmetric cell");
    only = parity == 'S' ? 0 : 1;
  } else if (parity == 0 || parity == '-') {
    only = sym ? 0 : -1;
  } else {
    return fail(err, SHW_EINPUT, "parity must be 'S', 'A', '-' or 0");
  }
  for (q = 0; q < nf; q++) {
    K[q] = -1.0;
    cg[q] = 0.0;
    if (band) band[q] = 0;
  }
  for (q = 0; q < nf; q++)
    if (!(f[q] > 0 && f[q] < o->fmax)) return fail(err, SHW_EINPUT, "f must be in (0, fmax)");
  if (nf == 0) return SHW_OK;
  if (!(done = calloc((size_t)nf, 1))) return fail(err, SHW_ENOMEM, "out of memory");
  oe.fmax = 1.25 * o->fmax;  /* bands that reach f may leave [0, fmax) elsewhere in the zone */
  o = &oe;
  rc = SHW_OK;
  for (j = 1, left = nf; j <= 1000 && left > 0 && rc == SHW_OK; j++) {
    double lo = DBL_MAX;
    for (i = 0; i < NK; i++) {  /* band j on the grid, once for every frequency */
      if ((rc = sband_at(c, o, only, j, i / (NK - 1.0), &fk[i], err)) != SHW_OK) break;
      if (fk[i] < lo) lo = fk[i];
    }
    for (q = 0; q < nf && rc == SHW_OK; q++) {
      if (done[q]) continue;
      if (lo > f[q]) { done[q] = 1; left--; continue; }  /* this band and all above start above f: a gap */
      if ((rc = bloch_cg_band(c, o, only, j, fk, f[q], &K[q], &cg[q], err)) != SHW_OK) break;
      if (K[q] < 0) { cg[q] = 0.0; continue; }          /* band j lies below f everywhere on the grid */
      if (band) band[q] = j;
      done[q] = 1;
      left--;
    }
  }
  free(done);
  return rc;
}

int shw_bloch_cg(const shw_cell *c, const shw_opts *o, double f, char parity, double *K, double *cg, int *band,
                 char *err)
{
  return shw_bloch_cg_freqs(c, o, 1, &f, parity, K, cg, band, err);
}

/* ###################################################################### */
/* End of Book I (the paper)                                              */
/* ###################################################################### */

/* ###################################################################### */
/* Book II. Beyond the paper: the corner-exact basis, converged values,   */
/*          the graded plate, pulses, complex bands, design (Parts 9-16)  */
/* ###################################################################### */

/* ====================================================================== */
/* Part 9. Overlaps of the corner-exact mouth functions (Gegenbauer's     */
/*          integral; fractional-order Bessel functions)                  */
/* ====================================================================== */
/*
** The corner-exact formulation (Part 10; derived in doc/corner.md) expands
** the traction on a stub's mouth, t = 2 x2 / w in [-1, 1], in
**     psi_n(t) = (1 - t^2)^(nu - 1/2) C_n^nu(t),   nu = 1/6 or 5/6,
** (C_n^nu the Gegenbauer polynomials).  nu = 1/6 gives the weight
** (1 - t^2)^(-1/3): the traction r^(-1/3) at a 270-degree corner of
** anti-plane shear (u ~ r^(2/3) sin(2 theta / 3)); nu = 5/6 gives
** (1 - t^2)^(+1/3), the next term r^(1/3) of the corner expansion (at
** w = l, a slit, Part 10 uses nu = 1/2 and the limit nu = 0: Legendre and
** Chebyshev, the crack tip's).  Their overlaps with every plane wave follow
** from Gegenbauer's integral (DLMF 18.17.17; Watson, Bessel functions, 3.32):
**
**   F_n(z) = int_{-1}^{1} psi_n(t) e^{-i z t} dt
**          = c_n (-i)^n u_n(z),   u_n(z) = J_{n+nu}(z) / z^nu,
**   c_n    = pi 2^(1-nu) Gamma(n + 2 nu) / (n! Gamma(nu)),
**
** for z >= 0, and F_n(-z) = conj F_n(z) (psi_n is real).  u_n is entire in
** z (u_n(0) = 2^-nu / Gamma(1 + nu) for n = 0, 0 otherwise) and decays as
** z^(-1/2 - nu): the overlaps fall algebraically, which is what Part 10's
** tail sums exploit.
**
** J_mu(z), mu = n + nu, is computed three ways, each where it is accurate
** to a few units of the last place:
**   z <= 2: the power series (terms fall at once, no cancellation);
**   z >= zA(mu) = max(25, mu^2/2 + 10): Hankel's asymptotic expansion,
**     J_mu = sqrt(2/(pi z)) Re(e^{i chi} sum_k i^k a_k(mu) z^-k),
**     chi = z - (mu/2 + 1/4) pi, a_k = prod_{j<=k} (4 mu^2 - (2j-1)^2) / (k! 8^k)
**     (DLMF 10.17.3), summed until a term is below 1e-17;
**   otherwise: Miller's backward recurrence J_{mu-1} = (2 mu / z) J_mu -
**     J_{mu+1} from an order far above z, normalised by
**     (z/2)^nu = sum_k (nu + 2k) Gamma(nu + k) / k! J_{nu+2k}(z) (DLMF 10.23.15).
*/

#define EDGE_HANKEL_TERMS 60   /* most terms of Hankel's expansion (it stops far earlier) */
#define EDGE_NMAX 64           /* highest degree n of a mouth function */
/* Miller's starting order stays below this: z < hankel_from(EDGE_NMAX + 1) = 2122 there. */
#define EDGE_MILLER_MAX 4096

/* zA(mu): where Hankel's expansion reaches double precision for order mu. */
static double hankel_from(double mu) { return fmax(25.0, 0.5 * mu * mu + 10.0); }

/* a_k(mu) of Hankel's expansion for k = 0..kmax-1 into a[]; returns the
** number of terms needed at z (the first below 1e-17 ends the series). */
static int hankel_coef(double mu, double z, double *a, int kmax)
{
  double m4 = 4.0 * mu * mu, zk = 1.0;
  int k;
  a[0] = 1.0;
  for (k = 1; k < kmax; k++) {
    a[k] = a[k - 1] * (m4 - (2.0 * k - 1.0) * (2.0 * k - 1.0)) / (8.0 * k);
    zk /= z;
    if (fabs(a[k]) * zk < 1e-17) return k + 1;
  }
  return kmax;
}

/* J_mu(z) for z >= hankel_from(mu), by Hankel's expansion. */
static double bessel_hankel(double mu, double z)
{
  double a[EDGE_HANKEL_TERMS], P = 0.0, Q = 0.0, zk = 1.0, chi;
  int k, n = hankel_coef(mu, z, a, EDGE_HANKEL_TERMS);
  for (k = 0; k < n; k++, zk /= z) {  /* P + i Q = sum i^k a_k z^-k */
    double t = a[k] * zk;
    switch (k & 3) {
    case 0: P += t; break;
    case 1: Q += t; break;
    case 2: P -= t; break;
    default: Q -= t; break;
    }
  }
  chi = z - (0.5 * mu + 0.25) * PI;
  return sqrt(2.0 / (PI * z)) * (P * cos(chi) - Q * sin(chi));
}

/* edge_u: u[n] = J_{n+nu}(z) / z^nu for n = 0..nmax (<= EDGE_NMAX), 0 <= nu < 1, z >= 0
** (nu = 0: the integer orders J_n of the slit family, Part 10). */
static void edge_u(double nu, int nmax, double z, double *u)
{
  int n;
  if (z <= 2.0) {  /* power series: u_n = (z/2)^n 2^-nu sum_k (-z^2/4)^k / (k! Gamma(n+nu+k+1)) */
    double q = -0.25 * z * z, zn = pow(2.0, -nu);
    for (n = 0; n <= nmax; n++, zn *= 0.5 * z) {
      double t = 1.0 / tgamma(n + nu + 1.0), s = t;
      int k;
      for (k = 1; k < 60 && fabs(t) > 1e-18 * fabs(s); k++) {
        t *= q / (k * (n + nu + k));
        s += t;
      }
      u[n] = zn * s;
    }
    return;
  }
  {
    double zpow = pow(z, -nu);
    int nmiller = -1;
    for (n = nmax; n >= 0; n--)  /* orders high enough for Hankel, the rest by recurrence */
      if (z >= hankel_from(n + nu)) u[n] = bessel_hankel(n + nu, z) * zpow;
      else { nmiller = n; break; }
    if (nmiller >= 0) {
      int M = (int)ceil(fmax((double)nmiller, z) + 11.0 * cbrt(z) + 20.0), m;
      double jp1 = 0.0, j = 1e-300, sum = 0.0, r;
      /* r_k = Gamma(nu + k) / k! for the normalisation, k = M/2 down to 0: go up once */
      double rk[EDGE_MILLER_MAX / 2 + 2], keep[EDGE_NMAX + 1];
      rk[0] = nu == 0.0 ? 1.0 : tgamma(nu);  /* nu = 0: 1 = J_0 + 2 sum_k J_2k, rk[0] unused */
      for (m = 1; m <= M / 2 + 1; m++) rk[m] = m == 1 && nu == 0.0 ? 1.0 : rk[m - 1] * (nu + m - 1.0) / m;
      for (m = M; m >= 0; m--) {  /* j = J_{nu+m} (unnormalised) */
        if (m <= nmiller) keep[m] = j;
        if (m == 0 && nu == 0.0) sum += j;  /* the limit nu Gamma(nu) = 1 */
        else if ((m & 1) == 0) sum += (nu + m) * rk[m / 2] * j;
        if (m > 0) {
          double jm1 = 2.0 * (nu + m) / z * j - jp1;
          jp1 = j;
          j = jm1;
          if (fabs(j) > 1e250) {  /* rescale everything kept so far */
            int i;
            j *= 1e-250; jp1 *= 1e-250; sum *= 1e-250;
            for (i = m; i <= nmiller; i++) keep[i] *= 1e-250;
          }
        }
      }
      r = pow(0.5 * z, nu) / sum * zpow;
      for (n = 0; n <= nmiller; n++) u[n] = keep[n] * r;
    }
  }
}

/* The constant c_n of Gegenbauer's integral.  tgamma, not lgamma: lgamma
** writes the global signgam, a data race when threads call the library
** (found by make check-threads); n <= EDGE_NMAX keeps tgamma far from
** overflow (Gamma(66 + 2) ~ 1e94).  nu = 0 is the Chebyshev limit: there
** psi_n = (1 - t^2)^(-1/2) T_n(t) (C_n^nu / nu -> (2/n) T_n) and
** int psi_n e^{-izt} dt = pi (-i)^n J_n(z), so c_n = pi. */
static double edge_c(double nu, int n)
{
  if (nu == 0.0) return PI;  /* (S3): the slit's Chebyshev family */
  return PI * pow(2.0, 1.0 - nu) * tgamma(n + 2.0 * nu) / (tgamma(n + 1.0) * tgamma(nu));
}

/* edge_F: F[n] = int_{-1}^{1} (1 - t^2)^(nu - 1/2) C_n^nu(t) e^{-i z t} dt for
** n = 0..nmax, any real z, 0 < nu < 1 (nmax <= EDGE_NMAX); for nu = 0 the
** same with T_n in place of C_n^nu (edge_c). */
static void edge_F(double nu, int nmax, double z, cx *F)
{
  double u[EDGE_NMAX + 1], cn = edge_c(nu, 0);
  int n;
  edge_u(nu, nmax, fabs(z), u);
  for (n = 0; n <= nmax; n++, cn = nu == 0.0 ? PI : cn * ((n - 1 + 2.0 * nu) / n)) {  /* c_{n+1} = c_n (n + 2 nu) / (n + 1) */
    double v = cn * u[n];
    cx p;
    switch (n & 3) {  /* (-i)^n */
    case 0: p = cx_make(v, 0.0); break;
    case 1: p = cx_make(0.0, -v); break;
    case 2: p = cx_make(-v, 0.0); break;
    default: p = cx_make(0.0, v); break;
    }
    F[n] = z < 0.0 ? cx_conj(p) : p;
  }
}

/* ====================================================================== */
/* Part 10. The corner-exact formulation: mouth tractions, compliances    */
/*          and their eigenvalue count                                    */
/* ====================================================================== */
/*
** Derived step by step in doc/corner.md (sections 1-9).
**
** Why another formulation.  The paper's unknowns (Bloch orders in the
** plate, cosine modes in the stubs) are smooth, but the field is not: at
** each of the stubs' re-entrant corners (270 degrees) u ~ r^(2/3), and
** the traction across the mouth ~ r^(-1/3).  Truncated smooth series then
** converge only as N^(-4/3) (Part 11).  Here the unknown is that traction
** itself, expanded in functions that carry the corner behaviour (Part 9);
** a handful of them gives the roots to 1e-9.
**
** Unknowns.  On the upper mouth (x1 = h, |x2| < w_up/2) g_up = du/dx1, on
** the lower mouth g_dn = -du/dx1 at x1 = -h (the plate's outward normal
** derivatives; zero on the rest of the faces), each
**     g = sum_i c_i i^(n_i) psi_i(2 x2 / w),   i = 1..nf (Part 9),
** family nu = 1/6 (n = 0..na-1) then nu = 5/6 (n = 0..nb-1); at w = l
** nu = 1/2 then 0 (the slit, (S1)-(S4) below).  The factor
** i^n makes every matrix below real (as M = i^n m does in Part 3).
**
** Plate (Eq. (2), Eq. (3) with Neumann data; order gamma, k_g = k + 2 pi gamma / l,
** k1^2 = (omega/c)^2 - k_g^2).  With G_g = (1/l) int g e^{-i k_g x2} dx2,
**     u(+h) = sum_g e^{i k_g x2} [ (P+Q)/2 G_up + (P-Q)/2 G_dn ],
**     u(-h) = sum_g e^{i k_g x2} [ (P-Q)/2 G_up + (P+Q)/2 G_dn ],
**     P = -cot(k1 h)/k1,  Q = tan(k1 h)/k1   (coth(kappa h)/kappa and
**     tanh(kappa h)/kappa for evanescent orders, k1 = i kappa):
** P is the compliance of the strip's symmetric motion cos(k1 x1), Q of
** the antisymmetric sin(k1 x1).
**
** Stub (Eq. (4), Eq. (5); modes phi_j = cos(alpha_j (x2 + w/2)), alpha_j = j pi / w,
** q_j^2 = (omega/c)^2 - alpha_j^2, N_j = int phi_j^2): traction
** continuity at the mouth fixes C_j q_j sin(q_j d) N_j = int g phi_j, so
**     u_stub(mouth) = sum_j phi_j T_j / N_j int g phi_j,  T_j = cot(q_j d)/q_j.
**
** Galerkin.  u_plate = u_stub on each mouth (Eq. (8b), Eq. (9b); the
** traction conditions Eq. (8a), Eq. (9a) hold by construction), tested with the same
** functions, gives D(omega) c = 0 with the real symmetric
**     D = (1/l) sum_g f_g f_g^T [P, Q blocks] + sum_j (-T_j / N_j) s_j s_j^T,
**     f_i(g) = int psi_i e^{-i k_g x2} i^(n_i) = (w/2) c_n sgn(k_g)^n u_n(|k_g| w/2),
**     s_i(j) = int psi_i phi_j i^(n_i) = (w/2) c_n u_n(j pi/2) [j = n mod 2]
** (Part 9's Gegenbauer integral; the i^n and the cosine's phase combine
** to +1).  D is the sum of the compliances of the plate and of the stubs
** seen from the mouths: a dynamic flexibility.  Its size is nf per mouth.
** Blocks: a mirror-symmetric cell splits into g_dn = +g_up (P alone) and
** g_dn = -g_up (Q alone), each of size nf; otherwise both mouths with
** (P+Q)/2 on the diagonal blocks and (P-Q)/2 between them.
**
** Count (the dual of Part 5's Wittrick-Williams; doc/count.md, section 3).
** Each term of D is a
** positive multiple of a fixed rank-one matrix times a function (P, Q,
** -T_j) that increases with omega between its poles, so every eigenvalue of
** D increases between poles: it crosses zero upwards at an eigenfrequency,
** and at a pole (a free mode of a piece: the plate strip with traction-free
** faces, Eq. 18, or a stub with a traction-free base) one eigenvalue goes
** to +infinity and returns from -infinity.  Hence
**     J(omega) = Jfree(omega) - s{D(omega)},
** s{D} the number of negative (or zero) eigenvalues, Jfree the number of
** free frequencies below omega, all in closed form: P has poles at
** k1 h = j pi (j >= 0; j = 0 is the order's cut-off), Q at (j + 1/2) pi,
** -T_j at q_j d = j' pi (j' >= 0).  At omega -> 0+ the only poles are the
** zero-frequency ones (each stub's uniform motion; at k = 0 also the
** plate's), whose rank-one terms coincide in direction at k = 0: there the
** formula counts the rigid translation for every omega > 0, as Part 5 does
** (tested against Part 5 on many cells).  Jfree counts only the poles of
** the orders and modes summed exactly (below); the far ones have none.
** A term near its pole borders D instead of entering it (edge_assemble:
** s{D} from the inertia of a finite matrix, Haynsworth), so that a root
** at a pole -- w = l/2 at k = 0 has one at f = c/l for every d -- is an
** ordinary zero crossing, not a contest of rounding errors.
**
** The series.  Orders |gamma| <= G1 and modes j <= J1 are summed exactly at
** each frequency; G1, J1 are the first with kappa h, kappa d >= EDGE_DEEP
** (coth = tanh = 1 to rounding) and omega/c <= EDGE_RHO |k_g|.  Beyond them
**     1/kappa = sum_p C_p (omega/c)^(2p) |k|^(-2p-1),  C_p = (2p)! / (4^p p!^2),
** so the far part is sum_p C_p (omega/c)^(2p) T_p with frequency-free
** matrices T_p, computed once per k: directly up to G2 (J2), where
** Hankel's expansion holds for every function, and beyond by the product of
** two Hankel expansions (Part 9),
**     J_a J_b (z) = (1/(pi z)) [ Re(e^{i(b-a)pi/2} A_a conj A_b)
**                               + Re(e^{i(2z - (a+b+1)pi/2)} A_a A_b) ],
** expanded in powers z^-q: the non-oscillating part sums to Hurwitz zeta
** functions and the oscillating part (e^{i 2z} = e^{i k w} E^gamma,
** E = e^{2 pi i w / l}) to Lerch sums (edge_lerch), both in closed form; for
** the stubs e^{i 2z} = (-1)^j is constant on each parity.  This is Kummer's
** method: what is summed numerically falls fast, what falls slowly is summed
** analytically.
*/

#define EDGE_NF_MAX 48     /* functions per mouth */
#define EDGE_NFAM 4        /* weight families at most (edge_families) */
#define EDGE_NCLS (EDGE_NFAM * (EDGE_NFAM + 1) / 2) /* pair classes fam_i <= fam_j (edge_pair_class) */
#define EDGE_P 12          /* powers of (omega/c)^2 kept: EDGE_RHO^(2 EDGE_P) < 1e-16 */
#define EDGE_RHO 0.2       /* far orders have omega/c <= EDGE_RHO |k_g| */
#define EDGE_DEEP 18.5     /* and kappa h >= EDGE_DEEP: e^(-2 kappa h) < 1e-16 */
#define EDGE_QMAX 48       /* terms of a product of two Hankel series */
#define EDGE_GMAX 400000   /* most Bloch orders (and stub modes) summed directly */
#define EDGE_HUGE 1e250    /* a compliance at its pole (from below; the count borders it) */
#define EDGE_NEAR 1e6      /* a compliance beyond EDGE_NEAR times its piece's size (h, d) is near its pole */
#define EDGE_NBORDER 16    /* the most terms near their poles that one count borders */

/* One mouth (stub) of the cell. */
typedef struct edge_mouth {
  int on;            /* the stub is present */
  double w, d;       /* its width and height [m] */
  int J1;            /* stub modes j <= J1 summed exactly at each frequency */
  int nr;            /* independent combinations of the functions kept (edge_reduce) */
  double *fp;        /* [(2 G1 + 1) nr] f_i(gamma), row gamma + G1 */
  double *sp;        /* [(J1 + 1) nr] s_i(j), row j */
  double *Tu, *Ts;   /* [EDGE_P nr nr] the far plate and stub sums T_p */
  double *B;         /* [nf nr] the kept combinations (columns), for mode shapes */
} edge_mouth;

typedef struct esolver {
  shw_cell c;
  double k, cs;      /* Bloch wavenumber [1/m], shear speed [m/s] */
  int na, nb, nf;    /* functions per mouth: na of each primary family, nb of each secondary, in all */
  int set;           /* the families (edge_families): EDGE_CORNER, EDGE_SLIT or EDGE_BLEND */
  int nfam;          /* families, each fcnt[f] functions of nu = fnu[f], degrees 0.., in this order */
  double fnu[EDGE_NFAM];
  int fcnt[EDGE_NFAM];
  int fam[EDGE_NF_MAX];                     /* each function's family */
  double nu[EDGE_NF_MAX], cn[EDGE_NF_MAX];  /* each function's nu and c_n */
  int deg[EDGE_NF_MAX];                     /* and its degree n */
  int G1;            /* orders |gamma| <= G1 summed exactly at each frequency */
  double *kg;        /* [2 G1 + 1] k_g */
  edge_mouth m[2];   /* 0: upper stub, 1: lower stub */
  double *D;         /* work: [(2 nf + EDGE_NBORDER)^2], D or its bordered M (edge_assemble) */
  int nbord;         /* the terms moved into the border by the last assembly */
  double bv[EDGE_NBORDER][2 * EDGE_NF_MAX];  /* their scaled vectors sqrt(c0) v */
  double bd[EDGE_NBORDER];                   /* and diagonal entries -c0 / c */
  const double *hnon; /* [nf nf EDGE_QMAX] the Hankel products of each pair i <= j (edge_hankel_table) */
  const cx *hosc;    /* [nf nf EDGE_QMAX] */
  double *hown;      /* the table's storage when this solver owns it (no shw_keep), else NULL */
} esolver;

static void esolver_free(esolver *e)
{
  int i;
  if (!e) return;
  for (i = 0; i < 2; i++) { free(e->m[i].fp); free(e->m[i].sp); free(e->m[i].Tu); free(e->m[i].Ts); free(e->m[i].B); }
  free(e->kg); free(e->D); free(e->hown);
  free(e);
}

/* The functions' values c_n u_n at |z| for one mouth, family by family. */
static void edge_values(const esolver *e, double z, double *val)
{
  double u[EDGE_NMAX + 1];
  int f, i, off = 0;
  for (f = 0; f < e->nfam; off += e->fcnt[f++]) {
    if (e->fcnt[f] == 0) continue;
    edge_u(e->fnu[f], e->fcnt[f] - 1, fabs(z), u);
    for (i = 0; i < e->fcnt[f]; i++) val[off + i] = e->cn[off + i] * u[i];
  }
}

/* f_i(gamma) of Part 10 at k_g for a mouth of width w into f[nf]: the
** Gegenbauer integral F_n(k_g w / 2) of Part 9 times i^n (real) and w/2
** (Eq. (13) with psi_i in place of the stub's cosine). */
static void edge_plate_row(const esolver *e, double kg, double w, double *f)
{
  cx Fa[EDGE_NF_MAX];
  int i, fm, off = 0;
  for (fm = 0; fm < e->nfam; off += e->fcnt[fm++])
    if (e->fcnt[fm] > 0) edge_F(e->fnu[fm], e->fcnt[fm] - 1, 0.5 * kg * w, Fa + off);
  for (i = 0; i < e->nf; i++) {
    cx F = Fa[i];
    int n = e->deg[i];
    double v = (n & 3) == 0 ? F.re : (n & 3) == 1 ? -F.im : (n & 3) == 2 ? -F.re : F.im;  /* Re(i^n F) */
    f[i] = 0.5 * w * v;
  }
}

/* s_i(j) of Part 10 for a mouth of width w into s[nf]. */
static void edge_stub_row(const esolver *e, int j, double w, double *s)
{
  int i;
  edge_values(e, 0.5 * j * PI, s);
  for (i = 0; i < e->nf; i++) s[i] *= ((j - e->deg[i]) & 1) ? 0.0 : 0.5 * w;
}

/* A row of nf overlaps projected on a mouth's kept combinations: out = B^T in. */
static void edge_project(const esolver *e, const edge_mouth *mo, const double *in, double *out)
{
  int i, r;
  for (r = 0; r < mo->nr; r++) {
    double acc = 0.0;
    for (i = 0; i < e->nf; i++) acc += mo->B[i * mo->nr + r] * in[i];
    out[r] = acc;
  }
}

/* C_p = (2p)! / (4^p p!^2), the coefficients of 1/sqrt(1 - x) = sum C_p x^p. */
static double edge_Cp(int p)
{
  double c = 1.0;
  int i;
  for (i = 1; i <= p; i++) c *= (2.0 * i - 1.0) / (2.0 * i);
  return c;
}

/* The Hurwitz zeta function zeta(s, a) = sum_{m >= 0} (m + a)^-s for s > 1,
** a >= 10, by Euler-Maclaurin after ten terms (error below 1e-17 relative). */
static double edge_hurwitz(double s, double a)
{
  static const double B2j[8] = {1.0 / 6, -1.0 / 30, 1.0 / 42, -1.0 / 30, 5.0 / 66, -691.0 / 2730, 7.0 / 6,
                                -3617.0 / 510};
  double sum = 0.0, x = a + 10.0, fact = 1.0, rise = s, xp;
  int m, j;
  for (m = 0; m < 10; m++) sum += pow(a + m, -s);
  sum += pow(x, 1.0 - s) / (s - 1.0) + 0.5 * pow(x, -s);
  xp = pow(x, -s - 1.0);                                  /* x^(-s-2j+1) for j = 1 */
  for (j = 1; j <= 8; j++) {
    fact *= (2.0 * j - 1.0) * (2.0 * j);                  /* (2j)! */
    sum += B2j[j - 1] / fact * rise * xp;
    rise *= (s + 2.0 * j - 1.0) * (s + 2.0 * j);          /* s (s+1) ... (s+2j) */
    xp /= x * x;
  }
  return sum;
}

/* The Lerch sum sum_{m >= 0} E^m (m + x)^-s for |E| = 1, E != 1, from
** 1/Gamma(s) int t^(s-1) e^{-x t} / (1 - E e^{-t}) dt and the expansion
** 1/(1 - E e^{-t}) = sum_r b_r t^r: sum_r b_r (s)_r x^(-s-r).  b[] (nb
** terms) from edge_lerch_coef.  The terms fall like (s + r) / (x |arg E|):
** the callers keep x |arg E| >= EDGE_LERCH_X. */
#define EDGE_LERCH_R 64
#define EDGE_LERCH_X 300.0
static cx edge_lerch(const cx *b, double s, double x)
{
  cx sum = cx_make(0.0, 0.0);
  double coef = pow(x, -s);  /* (s)_r x^(-s-r) */
  int r;
  for (r = 0; r < EDGE_LERCH_R; r++) {
    cx t;
    if (r > 0) coef *= (s + r - 1.0) / x;
    t = cx_scale(b[r], coef);
    sum = cx_add(sum, t);
    if (cx_abs1(t) < 1e-18 * cx_abs1(sum)) break;
  }
  return sum;
}

/* b_0 = 1/(1 - E), b_r = E/(1 - E) sum_{k=1}^r (-1)^k b_{r-k} / k!:
** (1 - E e^{-t}) sum_r b_r t^r = 1 order by order. */
static void edge_lerch_coef(cx E, cx *b)
{
  cx one_m = cx_make(1.0 - E.re, -E.im), q = cx_div(E, one_m);
  int r, k;
  b[0] = cx_div(cx_make(1.0, 0.0), one_m);
  for (r = 1; r < EDGE_LERCH_R; r++) {
    cx acc = cx_make(0.0, 0.0);
    double f = 1.0;
    for (k = 1; k <= r; k++) {
      f /= k;
      acc = cx_add(acc, cx_scale(b[r - k], (k & 1) ? -f : f));
    }
    b[r] = cx_mul(q, acc);
  }
}

/* The coefficients of the product of two Hankel series (orders a, b) in
** powers z^-q, q = 0..nq-1: non[q] (real) and osc[q] (complex) with
** J_a J_b (z) = (1/(pi z)) sum_q z^-q [ non[q] + Re(e^{i 2z} osc[q]) ]:
** non[q] = Re(e^{i (b-a) pi/2} sum_{k+m=q} i^(k-m) a_k b_m),
** osc[q] = e^{-i (a+b+1) pi/2} i^q sum_{k+m=q} a_k b_m. */
static void edge_hankel_product(double a, double b, int nq, double *non, cx *osc)
{
  double ca[EDGE_QMAX], cb[EDGE_QMAX];
  int q, k;
  ca[0] = cb[0] = 1.0;
  for (k = 1; k < nq; k++) {
    ca[k] = ca[k - 1] * (4.0 * a * a - (2.0 * k - 1.0) * (2.0 * k - 1.0)) / (8.0 * k);
    cb[k] = cb[k - 1] * (4.0 * b * b - (2.0 * k - 1.0) * (2.0 * k - 1.0)) / (8.0 * k);
  }
  for (q = 0; q < nq; q++) {
    double br = 0.0, bi = 0.0, dsum = 0.0, ph = 0.5 * PI * (b - a), th;
    for (k = 0; k <= q; k++) {
      int e = ((2 * k - q) % 4 + 4) % 4;  /* i^(k - (q - k)) */
      double t = ca[k] * cb[q - k];
      if (e == 0) br += t; else if (e == 1) bi += t; else if (e == 2) br -= t; else bi -= t;
      dsum += t;
    }
    non[q] = cos(ph) * br - sin(ph) * bi;
    th = -0.5 * PI * (a + b + 1.0) + 0.5 * PI * q;
    osc[q] = cx_make(dsum * cos(th), dsum * sin(th));
  }
}

/* The class of the family pair f <= g: 0 .. EDGE_NCLS-1 in the order
** (0,0), (0,1), .., (0,EDGE_NFAM-1), (1,1), .. */
static int edge_fam_class(int f, int g)
{
  return f * EDGE_NFAM - f * (f - 1) / 2 + (g - f);
}

/* The class of a pair i <= j of functions by their families (fam_i <=
** fam_j); nu_i + nu_j is edge_nusum's. */
static int edge_pair_class(const esolver *e, int i, int j)
{
  return edge_fam_class(e->fam[i], e->fam[j]);
}

/* nu_i + nu_j of each class (nusum[EDGE_NCLS]) and whether a pair of e's
** functions has it (used[]): for the corner families 1/3, 1, 5/3, for the
** slit's 0, 1/2, 1 (exact in binary: 2 fl(1/6) = fl(1/3), fl(1/6) + fl(5/6) = 1). */
static void edge_nusum(const esolver *e, double *nusum, int *used)
{
  int f, g;
  for (f = 0; f < EDGE_NCLS; f++) { nusum[f] = 0.0; used[f] = 0; }
  for (f = 0; f < e->nfam; f++)
    for (g = f; g < e->nfam; g++) {
      nusum[edge_fam_class(f, g)] = f == g ? 2.0 * e->fnu[f] : e->fnu[f] + e->fnu[g];
      used[edge_fam_class(f, g)] = e->fcnt[f] > 0 && e->fcnt[g] > 0;
    }
}

/* The far plate sums of one mouth beyond order G2, added into Tu:
** Tu_p[i][j] += (1/l) sum_{|gamma| > G2} f_i f_j |k_g|^(-2p-1), from the
** product of the Hankel expansions (powers z^-t, z = |k_g| w / 2): the
** non-oscillating parts are Hurwitz zeta sums over gamma > G2 of
** (gamma +- a)^-s, a = k l / (2 pi), the oscillating ones Lerch sums with
** E = e^{2 pi i w / l}.  Every (s, class) is computed once. */
static void edge_plate_far(esolver *e, edge_mouth *mo, int G2, int nq)
{
  enum { NM = EDGE_QMAX + 2 * EDGE_P };
  const double l = e->c.l, w = mo->w, a = e->k * l / (2.0 * PI), th = 2.0 * PI * w / l;
  double dist = fabs(th - 2.0 * PI * floor(th / (2.0 * PI) + 0.5)), nE = fmod((G2 + 1.0) * (w / l), 1.0);
  int periodic = dist < 1e-9;   /* w = l: e^{i 2z} = e^{i k w} for every order */
  int nf = e->nf, i, j, p, q, cls, m;
  cx E = cx_make(cos(th), sin(th)), Ekw = cx_make(cos(e->k * w), sin(e->k * w));
  cx En0 = cx_make(cos(2.0 * PI * nE), sin(2.0 * PI * nE)), b[EDGE_LERCH_R];
  double nusum[EDGE_NCLS], Zp[EDGE_NCLS][NM], Zm[EDGE_NCLS][NM], ps[EDGE_NCLS][NM], pt[EDGE_NCLS][EDGE_QMAX];
  cx Lp[EDGE_NCLS][NM], Lm[EDGE_NCLS][NM];
  int used[EDGE_NCLS];
  edge_nusum(e, nusum, used);
  if (!periodic) edge_lerch_coef(E, b);
  for (cls = 0; cls < EDGE_NCLS; cls++)
    for (q = 0; q < nq && used[cls]; q++) pt[cls][q] = pow(0.5 * w, -(1.0 + q + nusum[cls]));  /* (w/2)^-t */
  for (cls = 0; cls < EDGE_NCLS; cls++)
    for (m = 0; m < nq + 2 * EDGE_P && used[cls]; m++) {  /* s = 2 + nu_i + nu_j + q + 2p, m = q + 2p */
      double s = 2.0 + nusum[cls] + m;
      ps[cls][m] = pow(l / (2.0 * PI), s);
      Zp[cls][m] = edge_hurwitz(s, G2 + 1.0 + a);
      Zm[cls][m] = edge_hurwitz(s, G2 + 1.0 - a);
      if (periodic) {
        Lp[cls][m] = cx_scale(Ekw, Zp[cls][m]);
        Lm[cls][m] = cx_scale(cx_conj(Ekw), Zm[cls][m]);
      } else {
        Lp[cls][m] = cx_mul(cx_mul(Ekw, En0), edge_lerch(b, s, G2 + 1.0 + a));
        Lm[cls][m] = cx_mul(cx_mul(cx_conj(Ekw), En0), edge_lerch(b, s, G2 + 1.0 - a));
      }
    }
  for (i = 0; i < nf; i++)
    for (j = i; j < nf; j++) {
      double sg = ((e->deg[i] + e->deg[j]) & 1) ? -1.0 : 1.0;
      double pre = 0.25 * w * w * e->cn[i] * e->cn[j] / (PI * l);
      const double *non = e->hnon + (size_t)(i * nf + j) * EDGE_QMAX;
      const cx *osc = e->hosc + (size_t)(i * nf + j) * EDGE_QMAX;
      cls = edge_pair_class(e, i, j);
      for (p = 0; p < EDGE_P; p++) {
        double tot = 0.0;
        for (q = 0; q < nq; q++) {  /* z^-t |k|^(-2p-1) with t = 1 + q + nu_i + nu_j, s = t + 2p + 1 */
          double scale = pre * pt[cls][q] * ps[cls][q + 2 * p];
          cx o = cx_mul(osc[q], cx_add(Lp[cls][q + 2 * p], cx_scale(Lm[cls][q + 2 * p], sg)));
          tot += scale * (non[q] * (Zp[cls][q + 2 * p] + sg * Zm[cls][q + 2 * p]) + o.re);
        }
        mo->Tu[(p * nf + i) * nf + j] += tot;
      }
    }
}

/* The far stub sums of one mouth beyond mode J2, added into Ts:
** Ts_p[i][j] += sum_{j' > J2} s_i s_j / N_j' alpha_j'^(-2p-1); on each parity
** of j' the Hankel product has e^{i 2z} = (-1)^j' fixed, so every power is a
** Hurwitz zeta sum over j' = j0 + 2r. */
static void edge_stub_far(esolver *e, edge_mouth *mo, int J2, int nq)
{
  enum { NM = EDGE_QMAX + 2 * EDGE_P };
  const double w = mo->w;
  int nf = e->nf, i, j, p, q, cls, par, m;
  double nusum[EDGE_NCLS], Z[2][EDGE_NCLS][NM], pt[EDGE_NCLS][EDGE_QMAX], pa[EDGE_P];  /* zeta * 2^-s; (pi/2)^-t; (pi/w)^(-2p-1) */
  int used[EDGE_NCLS];
  edge_nusum(e, nusum, used);
  for (par = 0; par < 2; par++)
    for (cls = 0; cls < EDGE_NCLS; cls++)
      for (m = 0; m < nq + 2 * EDGE_P && used[cls]; m++) {
        double s = 2.0 + nusum[cls] + m;
        int r0 = (J2 + 1 - par + 1) / 2;                  /* first r with par + 2r > J2 */
        Z[par][cls][m] = pow(2.0, -s) * edge_hurwitz(s, r0 + 0.5 * par);
      }
  for (cls = 0; cls < EDGE_NCLS; cls++)
    for (q = 0; q < nq && used[cls]; q++) pt[cls][q] = pow(0.5 * PI, -(1.0 + q + nusum[cls]));
  for (p = 0; p < EDGE_P; p++) pa[p] = pow(PI / w, -2.0 * p - 1.0);
  for (i = 0; i < nf; i++)
    for (j = i; j < nf; j++) {
      int j0 = e->deg[i] & 1;
      const double *non = e->hnon + (size_t)(i * nf + j) * EDGE_QMAX;
      const cx *osc = e->hosc + (size_t)(i * nf + j) * EDGE_QMAX;
      if (((e->deg[i] - e->deg[j]) & 1) != 0) continue;   /* no mode overlaps both */
      cls = edge_pair_class(e, i, j);
      for (p = 0; p < EDGE_P; p++) {
        double tot = 0.0;
        for (q = 0; q < nq; q++) {  /* j'^-(t + 2p + 1), t = 1 + q + nu_i + nu_j */
          double v = non[q] + (j0 ? -osc[q].re : osc[q].re);
          tot += v * pt[cls][q] * Z[j0][cls][q + 2 * p];
        }
        mo->Ts[(p * nf + i) * nf + j] += 0.5 * w * e->cn[i] * e->cn[j] / PI * pa[p] * tot;
      }
    }
}

/* Cyclic Jacobi: the eigenvalues lam[n] and eigenvectors (columns of V,
** n x n row-major) of the real symmetric n x n matrix A (overwritten).
** Sweeps until the off-diagonal part is below 1e-32 of the whole, at most
** 60; a sweep that leaves A and V unchanged to the bit ends it too (every
** later sweep would repeat it: the same bits as the 60). */
static void edge_jacobi(int n, double *A, double *lam, double *V)
{
  int i, j, p, q, sweep, moved = 1;
  for (i = 0; i < n; i++)
    for (j = 0; j < n; j++) V[i * n + j] = i == j;
  for (sweep = 0; sweep < 60 && moved; sweep++) {
    double off = 0.0, tot = 0.0;
    for (p = 0; p < n; p++)
      for (q = 0; q < n; q++) { tot += A[p * n + q] * A[p * n + q]; if (p != q) off += A[p * n + q] * A[p * n + q]; }
    if (off <= 1e-32 * tot) break;
    moved = 0;
    for (p = 0; p < n - 1; p++)
      for (q = p + 1; q < n; q++) {
        double apq = A[p * n + q], th, t, cs, sn;
        if (apq == 0.0) continue;
        th = (A[q * n + q] - A[p * n + p]) / (2.0 * apq);
        t = (th >= 0 ? 1.0 : -1.0) / (fabs(th) + sqrt(th * th + 1.0));
        cs = 1.0 / sqrt(t * t + 1.0);
        sn = t * cs;
        for (i = 0; i < n; i++) {   /* A <- A J (columns p, q) */
          double aip = A[i * n + p], aiq = A[i * n + q];
          A[i * n + p] = cs * aip - sn * aiq;
          A[i * n + q] = sn * aip + cs * aiq;
          moved |= A[i * n + p] != aip || A[i * n + q] != aiq;
        }
        for (i = 0; i < n; i++) {   /* A <- J^T A (rows p, q) */
          double api = A[p * n + i], aqi = A[q * n + i];
          A[p * n + i] = cs * api - sn * aqi;
          A[q * n + i] = sn * api + cs * aqi;
          moved |= A[p * n + i] != api || A[q * n + i] != aqi;
        }
        for (i = 0; i < n; i++) {   /* V <- V J */
          double vip = V[i * n + p], viq = V[i * n + q];
          V[i * n + p] = cs * vip - sn * viq;
          V[i * n + q] = sn * vip + cs * viq;
          moved |= V[i * n + p] != vip || V[i * n + q] != viq;
        }
      }
  }
  for (i = 0; i < n; i++) lam[i] = A[i * n + i];
}

/* edge_reduce: replaces the nf functions of a mouth by the nr combinations
** that are independent to working precision: the eigenvectors of the
** diagonally scaled Gram matrix (1/l) sum_g f f^T / sqrt(k_g^2 + (pi/l)^2)
** (an H^(-1/2) norm of the traction: T_0 and the near orders) whose
** eigenvalues exceed EDGE_DEP times the largest, each scaled to unit norm.  A congruence with a
** frequency-free matrix: it changes neither the roots nor the count, but
** the two weight families become nearly dependent as they grow, and
** without it rounding would decide the inertia.  Rewrites fp, sp, Tu, Ts
** with stride nr.  Returns SHW_OK or SHW_ENOMEM. */
#define EDGE_DEP 1e-14  /* relative eigenvalue below which a combination counts as dependent */
static int edge_reduce(esolver *e, edge_mouth *mo, char *err)
{
  int nf = e->nf, nr = 0, i, j, r, t, p, nrow;
  double *M = malloc(sizeof(double) * nf * nf), *V = malloc(sizeof(double) * nf * nf);
  double *B = malloc(sizeof(double) * nf * nf), lam[EDGE_NF_MAX], sc[EDGE_NF_MAX], lmax = 0.0;
  double *fp = NULL, *sp = NULL, *Tu = NULL, *Ts = NULL;
  if (!M || !V || !B) goto oom;
  for (i = 0; i < nf * nf; i++) M[i] = mo->Tu[i];
  for (t = 0; t <= 2 * e->G1; t++) {  /* the near orders with 1/|k| softened at k = 0 */
    const double *f = mo->fp + t * nf;
    double wt = 1.0 / (e->c.l * hypot(e->kg[t], PI / e->c.l));
    for (i = 0; i < nf; i++)
      for (j = 0; j < nf; j++) M[i * nf + j] += wt * f[i] * f[j];
  }
  for (i = 0; i < nf; i++) sc[i] = 1.0 / sqrt(M[i * nf + i]);
  for (i = 0; i < nf; i++)
    for (j = 0; j < nf; j++) M[i * nf + j] *= sc[i] * sc[j];
  edge_jacobi(nf, M, lam, V);
  for (i = 0; i < nf; i++) lmax = fmax(lmax, lam[i]);
  for (r = 0; r < nf; r++)           /* B (nf x nr): the kept columns */
    if (lam[r] > EDGE_DEP * lmax) {
      for (i = 0; i < nf; i++) B[i * nf + nr] = sc[i] * V[i * nf + r] / sqrt(lam[r]);
      nr++;
    }
  fp = calloc((size_t)(2 * e->G1 + 1) * nr, sizeof(double));
  sp = calloc((size_t)(mo->J1 + 1) * nr, sizeof(double));
  Tu = calloc((size_t)EDGE_P * nr * nr, sizeof(double));
  Ts = calloc((size_t)EDGE_P * nr * nr, sizeof(double));
  if (!fp || !sp || !Tu || !Ts) goto oom;
  for (t = 0; t < 2; t++) {          /* rows: f' = B^T f */
    const double *src = t ? mo->sp : mo->fp;
    double *dst = t ? sp : fp;
    nrow = t ? mo->J1 + 1 : 2 * e->G1 + 1;
    for (j = 0; j < nrow; j++)
      for (r = 0; r < nr; r++) {
        double acc = 0.0;
        for (i = 0; i < nf; i++) acc += B[i * nf + r] * src[j * nf + i];
        dst[j * nr + r] = acc;
      }
  }
  for (t = 0; t < 2; t++)            /* T' = B^T T B */
    for (p = 0; p < EDGE_P; p++) {
      const double *T = (t ? mo->Ts : mo->Tu) + (size_t)p * nf * nf;
      double *dst = (t ? Ts : Tu) + (size_t)p * nr * nr;
      for (i = 0; i < nf; i++)       /* M = T B (nf x nr) */
        for (r = 0; r < nr; r++) {
          double acc = 0.0;
          for (j = 0; j < nf; j++) acc += T[i * nf + j] * B[j * nf + r];
          M[i * nf + r] = acc;
        }
      for (r = 0; r < nr; r++)
        for (j = 0; j < nr; j++) {
          double acc = 0.0;
          for (i = 0; i < nf; i++) acc += B[i * nf + r] * M[i * nf + j];
          dst[r * nr + j] = acc;
        }
    }
  free(mo->fp); free(mo->sp); free(mo->Tu); free(mo->Ts);
  mo->fp = fp; mo->sp = sp; mo->Tu = Tu; mo->Ts = Ts; mo->nr = nr;
  for (i = 0; i < nf; i++)           /* B compacted to stride nr */
    for (r = 0; r < nr; r++) B[i * nr + r] = B[i * nf + r];
  mo->B = B;
  free(M); free(V);
  return SHW_OK;
oom:
  free(M); free(V); free(B); free(fp); free(sp); free(Tu); free(Ts);
  return fail(err, SHW_ENOMEM, "out of memory");
}

/* The stub half of edge_reduce for a mouth whose plate half is done
** (mo->B [nf nr], mo->nr, and the reduced fp, Tu, as edge_reduce left them
** for the same plate part): sp and Ts (stride nf) rewritten with stride nr
** by the same sums as edge_reduce's.  Returns SHW_OK or SHW_ENOMEM. */
static int edge_reduce_stub(esolver *e, edge_mouth *mo, char *err)
{
  int nf = e->nf, nr = mo->nr, i, j, r, p;
  const double *B = mo->B;
  double *M = malloc(sizeof(double) * nf * nf), *sp = calloc((size_t)(mo->J1 + 1) * nr, sizeof(double));
  double *Ts = calloc((size_t)EDGE_P * nr * nr, sizeof(double));
  if (!M || !sp || !Ts) { free(M); free(sp); free(Ts); return fail(err, SHW_ENOMEM, "out of memory"); }
  for (j = 0; j <= mo->J1; j++)      /* rows: s' = B^T s */
    for (r = 0; r < nr; r++) {
      double acc = 0.0;
      for (i = 0; i < nf; i++) acc += B[i * nr + r] * mo->sp[j * nf + i];
      sp[j * nr + r] = acc;
    }
  for (p = 0; p < EDGE_P; p++) {     /* T' = B^T T B */
    const double *T = mo->Ts + (size_t)p * nf * nf;
    double *dst = Ts + (size_t)p * nr * nr;
    for (i = 0; i < nf; i++)
      for (r = 0; r < nr; r++) {
        double acc = 0.0;
        for (j = 0; j < nf; j++) acc += T[i * nf + j] * B[j * nr + r];
        M[i * nf + r] = acc;
      }
    for (r = 0; r < nr; r++)
      for (j = 0; j < nr; j++) {
        double acc = 0.0;
        for (i = 0; i < nf; i++) acc += B[i * nr + r] * M[i * nf + j];
        dst[r * nr + j] = acc;
      }
  }
  free(mo->sp); free(mo->Ts);
  mo->sp = sp; mo->Ts = Ts;
  free(M);
  return SHW_OK;
}

/* The first integer n >= 0 with n * step >= need (a size of a series). */
static int edge_first(double need, double step)
{
  double n = ceil(need / step);
  return n < 0 ? 0 : (n > EDGE_GMAX ? EDGE_GMAX : (int)n);
}

/* ---- What the builds keep (issue 22) ---------------------------------
** esolver_build's pieces depend on fewer things than the whole:
**   the Hankel products of each pair of functions: on the level (na, nb) only;
**   a mouth's plate part (f_i(gamma) of the near orders, T_p of the plate):
**     on l, h, k, the mouth's width w, omega_max and the level -- not on
**     the stub heights, so a sweep in d (Fig. 3) builds it once per k;
**   a mouth's stub part (s_i(j) of the near modes, T_p of the stub): on w,
**     its height d, omega_max and the level -- not on k, l or h, so it is
**     built once per cell for all k, and once for both mouths of equal stubs;
** only edge_reduce (the congruence that makes the functions independent)
** joins the plate and stub parts.  A shw_keep holds these pieces (before
** edge_reduce) under their exact keys: a build that finds one copies it,
** so the numbers are those of a build from scratch, bit for bit.  A sweep
** over h or l keeps the stub parts, one over w only the Hankel products.
** It keeps the first KEEP_MAX pieces it is given (a sweep's grid k points
** come first; the refinements' K, never asked for again, find it full). */
#define KEEP_MAX 4096
enum { KEEP_HANKEL = 0, KEEP_PLATE = 1, KEEP_STUB = 2, KEEP_REDUCED = 3 };
#define KEEP_NKEY 9

typedef struct keep_part {
  int kind, n, nr;             /* n: rows (the plate's 2 G1 + 1, the stub's J1 + 1); nr: KEEP_REDUCED's */
  double key[KEEP_NKEY];
  double *rows, *T, *B;        /* fp or sp [n nf], Tu or Ts [EDGE_P nf nf]; Hankel: non, osc; KEEP_REDUCED:
                                  edge_reduce's fp [n nr], Tu [EDGE_P nr nr] and B [nf nr] */
} keep_part;

struct shw_keep {
  int n, cap;
  keep_part *p;
};

shw_keep *shw_keep_new(void) { return calloc(1, sizeof(shw_keep)); }

void shw_keep_free(shw_keep *k)
{
  int i;
  if (!k) return;
  for (i = 0; i < k->n; i++) { free(k->p[i].rows); free(k->p[i].T); free(k->p[i].B); }
  free(k->p);
  free(k);
}

/* The piece of `kind` with exactly this key, or NULL. */
static const keep_part *keep_find(const shw_keep *k, int kind, const double *key)
{
  int i, j;
  if (!k) return NULL;
  for (i = 0; i < k->n; i++) {
    if (k->p[i].kind != kind) continue;
    for (j = 0; j < KEEP_NKEY && k->p[i].key[j] == key[j]; j++) ;
    if (j == KEEP_NKEY) return &k->p[i];
  }
  return NULL;
}

/* Keeps copies of rows[nr] and T[nt] under (kind, key) while there is
** room; quietly keeps nothing when full or out of memory (the next build
** recomputes: only time is lost). */
static void keep_add(shw_keep *k, int kind, const double *key, int n, const double *rows, size_t nr, const double *T,
                     size_t nt)
{
  keep_part *p;
  if (!k || k->n >= KEEP_MAX) return;
  if (k->n == k->cap) {
    int cap = k->cap ? 2 * k->cap : 64;
    keep_part *t = realloc(k->p, sizeof *t * (size_t)cap);
    if (!t) return;
    k->p = t;
    k->cap = cap;
  }
  p = &k->p[k->n];
  p->B = NULL;
  p->nr = 0;
  p->rows = malloc(sizeof(double) * (nr ? nr : 1));
  p->T = malloc(sizeof(double) * (nt ? nt : 1));
  if (!p->rows || !p->T) { free(p->rows); free(p->T); return; }
  memcpy(p->rows, rows, sizeof(double) * nr);
  memcpy(p->T, T, sizeof(double) * nt);
  memcpy(p->key, key, sizeof p->key);
  p->kind = kind;
  p->n = n;
  k->n++;
}

/* The Hankel products of every pair i <= j of e's functions (Part 9's
** expansions, EDGE_QMAX terms) into e->hnon, e->hosc: from keep, or
** computed (and kept).  Returns SHW_OK or SHW_ENOMEM. */
static int edge_hankel_table(esolver *e, shw_keep *keep)
{
  double key[KEEP_NKEY] = {0};
  const keep_part *kp;
  size_t nn = (size_t)e->nf * e->nf * EDGE_QMAX;
  int i, j;
  key[0] = e->na; key[1] = e->nb; key[2] = e->set;
  if ((kp = keep_find(keep, KEEP_HANKEL, key)) != NULL) {
    e->hnon = kp->rows;
    e->hosc = (const cx *)(const void *)kp->T;
    return SHW_OK;
  }
  if (!(e->hown = malloc(sizeof(double) * 3 * nn))) return SHW_ENOMEM;
  for (i = 0; i < e->nf; i++)
    for (j = i; j < e->nf; j++)
      edge_hankel_product(e->deg[i] + e->nu[i], e->deg[j] + e->nu[j], EDGE_QMAX, e->hown + (size_t)(i * e->nf + j) * EDGE_QMAX,
                          (cx *)(void *)(e->hown + nn) + (size_t)(i * e->nf + j) * EDGE_QMAX);
  e->hnon = e->hown;
  e->hosc = (const cx *)(const void *)(e->hown + nn);
  if (keep) {
    keep_add(keep, KEEP_HANKEL, key, 0, e->hown, nn, e->hown + nn, 2 * nn);
    if ((kp = keep_find(keep, KEEP_HANKEL, key)) != NULL) {  /* point into the kept copy, free ours */
      e->hnon = kp->rows;
      e->hosc = (const cx *)(const void *)kp->T;
      free(e->hown);
      e->hown = NULL;
    }
  }
  return SHW_OK;
}

/* The plate part of mouth mo (width mo->w) of e: fp for the near orders and
** Tu (middle orders G1 < |gamma| <= G2 directly, beyond by edge_plate_far,
** symmetric), before edge_reduce.  Returns SHW_OK or SHW_ENOMEM. */
static int edge_plate_part(esolver *e, edge_mouth *mo, double zneed, int far_scale)
{
  const shw_cell *c = &e->c;
  const double k = e->k, w = mo->w, th = 2.0 * PI * w / c->l, dist = fabs(th - 2.0 * PI * floor(th / (2.0 * PI) + 0.5));
  double row[EDGE_NF_MAX];
  int nf = e->nf, G2, g, r, p, i, q;
  G2 = edge_first(2.0 * zneed / w + fabs(k), 2.0 * PI / c->l);
  if (dist >= 1e-9) G2 = G2 > edge_first(EDGE_LERCH_X / dist, 1.0) ? G2 : edge_first(EDGE_LERCH_X / dist, 1.0);
  if (G2 < e->G1 + 10) G2 = e->G1 + 10;
  G2 *= far_scale;                 /* > 1 only in the tests: the far sums must not move */
  mo->fp = malloc(sizeof(double) * (2 * e->G1 + 1) * nf);
  mo->Tu = calloc((size_t)EDGE_P * nf * nf, sizeof(double));
  if (!mo->fp || !mo->Tu) return SHW_ENOMEM;
  for (g = -e->G1; g <= e->G1; g++) edge_plate_row(e, e->kg[g + e->G1], w, mo->fp + (g + e->G1) * nf);
  for (g = e->G1 + 1; g <= G2; g++)  /* the middle range, directly */
    for (r = -1; r <= 1; r += 2) {
      double kk = k + 2.0 * PI * r * g / c->l, ak = fabs(kk), ip = 1.0 / (c->l * ak), ik2 = 1.0 / (ak * ak);
      edge_plate_row(e, kk, w, row);
      for (p = 0; p < EDGE_P; p++, ip *= ik2)
        for (i = 0; i < nf; i++)
          for (q = i; q < nf; q++) mo->Tu[(p * nf + i) * nf + q] += ip * row[i] * row[q];
    }
  edge_plate_far(e, mo, G2, EDGE_QMAX);
  WORK_ADD((2.0 * G2 + 1) * (40.0 * nf + 6.0 * nf * nf) / WORK_EDGE_RATE);
  for (p = 0; p < EDGE_P; p++)  /* symmetric: fill the lower triangle */
    for (i = 0; i < nf; i++)
      for (q = 0; q < i; q++) mo->Tu[(p * nf + i) * nf + q] = mo->Tu[(p * nf + q) * nf + i];
  return SHW_OK;
}

/* The stub part of mouth mo (width mo->w, height mo->d, J1 set): sp for
** the near modes and Ts (middle modes J1 < j <= J2 directly, beyond by
** edge_stub_far, symmetric), before edge_reduce.  SHW_OK or SHW_ENOMEM. */
static int edge_stub_part(esolver *e, edge_mouth *mo, double zneed, int far_scale)
{
  const double w = mo->w;
  double row[EDGE_NF_MAX];
  int nf = e->nf, J2, j, p, i, q;
  J2 = edge_first(zneed, 0.5 * PI);
  if (J2 < mo->J1 + 20) J2 = mo->J1 + 20;
  J2 *= far_scale;
  mo->sp = malloc(sizeof(double) * (mo->J1 + 1) * nf);
  mo->Ts = calloc((size_t)EDGE_P * nf * nf, sizeof(double));
  if (!mo->sp || !mo->Ts) return SHW_ENOMEM;
  for (j = 0; j <= mo->J1; j++) edge_stub_row(e, j, w, mo->sp + j * nf);
  for (j = mo->J1 + 1; j <= J2; j++) {  /* the middle range, directly */
    double al = j * PI / w, ip = 1.0 / (stub_norm(j, w) * al), ia2 = 1.0 / (al * al);
    edge_stub_row(e, j, w, row);
    for (p = 0; p < EDGE_P; p++, ip *= ia2)
      for (i = 0; i < nf; i++)
        for (q = i; q < nf; q++) mo->Ts[(p * nf + i) * nf + q] += ip * row[i] * row[q];
  }
  edge_stub_far(e, mo, J2, EDGE_QMAX);
  WORK_ADD((J2 + 1.0) * (40.0 * nf + 6.0 * nf * nf) / WORK_EDGE_RATE);
  for (p = 0; p < EDGE_P; p++)
    for (i = 0; i < nf; i++)
      for (q = 0; q < i; q++) mo->Ts[(p * nf + i) * nf + q] = mo->Ts[(p * nf + q) * nf + i];
  return SHW_OK;
}

/* One part of a mouth from keep (copied into *rows, *T) or built by `make`
** (and kept).  Returns SHW_OK or SHW_ENOMEM. */
static int edge_part(esolver *e, edge_mouth *mo, shw_keep *keep, int kind, const double *key, int nrow, double zneed,
                     int far_scale)
{
  const keep_part *kp = keep_find(keep, kind, key);
  size_t nt = (size_t)EDGE_P * e->nf * e->nf, nr = (size_t)nrow * e->nf;
  double **rows = kind == KEEP_PLATE ? &mo->fp : &mo->sp, **T = kind == KEEP_PLATE ? &mo->Tu : &mo->Ts;
  int rc;
  if (kp) {
    *rows = malloc(sizeof(double) * nr);
    *T = malloc(sizeof(double) * nt);
    if (!*rows || !*T) return SHW_ENOMEM;
    memcpy(*rows, kp->rows, sizeof(double) * nr);
    memcpy(*T, kp->T, sizeof(double) * nt);
    return SHW_OK;
  }
  rc = kind == KEEP_PLATE ? edge_plate_part(e, mo, zneed, far_scale) : edge_stub_part(e, mo, zneed, far_scale);
  if (rc == SHW_OK) keep_add(keep, kind, key, nrow, *rows, nr, *T, nt);
  return rc;
}

/* A mouth's reduced parts: the plate half of edge_reduce (B and the
** reduced fp, Tu: plate-only, the Gram matrix being the plate's) from keep
** when it has them for this plate part, then the stub half; otherwise the
** raw parts (edge_part) and the whole edge_reduce, its plate half kept.
** Returns SHW_OK or SHW_ENOMEM. */
static int edge_mouth_parts(esolver *e, edge_mouth *mo, shw_keep *keep, const double *kplate, const double *kstub,
                            double zneed, int far_scale, char *err)
{
  const keep_part *kr = keep_find(keep, KEEP_REDUCED, kplate);
  int nf = e->nf, nrow = 2 * e->G1 + 1;
  if (kr) {
    int nr = kr->nr;
    mo->nr = nr;
    mo->fp = malloc(sizeof(double) * (size_t)nrow * nr);
    mo->Tu = malloc(sizeof(double) * (size_t)EDGE_P * nr * nr);
    mo->B = malloc(sizeof(double) * (size_t)nf * nr);
    if (!mo->fp || !mo->Tu || !mo->B) return SHW_ENOMEM;
    memcpy(mo->fp, kr->rows, sizeof(double) * (size_t)nrow * nr);
    memcpy(mo->Tu, kr->T, sizeof(double) * (size_t)EDGE_P * nr * nr);
    memcpy(mo->B, kr->B, sizeof(double) * (size_t)nf * nr);
    if (edge_part(e, mo, keep, KEEP_STUB, kstub, mo->J1 + 1, zneed, far_scale) != SHW_OK) return SHW_ENOMEM;
    return edge_reduce_stub(e, mo, err);
  }
  if (edge_part(e, mo, keep, KEEP_PLATE, kplate, nrow, zneed, far_scale) != SHW_OK ||
      edge_part(e, mo, keep, KEEP_STUB, kstub, mo->J1 + 1, zneed, far_scale) != SHW_OK || edge_reduce(e, mo, err) != SHW_OK)
    return SHW_ENOMEM;
  if (keep && keep->n < KEEP_MAX) {
    keep_add(keep, KEEP_REDUCED, kplate, nrow, mo->fp, (size_t)nrow * mo->nr, mo->Tu, (size_t)EDGE_P * mo->nr * mo->nr);
    if (keep->n > 0 && keep->p[keep->n - 1].kind == KEEP_REDUCED && !keep->p[keep->n - 1].B) {
      keep_part *p = &keep->p[keep->n - 1];
      if ((p->B = malloc(sizeof(double) * (size_t)nf * mo->nr)) != NULL) {
        memcpy(p->B, mo->B, sizeof(double) * (size_t)nf * mo->nr);
        p->nr = mo->nr;
      } else {
        p->kind = -1;                /* incomplete: never found */
      }
    }
  }
  return SHW_OK;
}

/* ---- The slit limit (issue 23; doc/corner.md, section 11) -------------
** At w = l the stubs of neighbouring cells touch: their side walls meet in
** a traction-free slit from the mouth's end (x1 = h, x2 = l/2) to the stub
** tops, and the mouth's corner is a crack tip, not a 270-degree corner.
** About the tip (r, theta; theta = 0 and 2 pi the two faces of the slit)
** u = r^lambda cos(lambda theta) with u_theta = 0 on both faces:
**     sin(2 pi lambda) = 0,   lambda = 1/2, 1, 3/2, 2, ...             (S1)
** The mouth crosses the tip at theta = pi/2 and 3 pi/2, where the
** traction (1/r) du/dtheta = -lambda r^(lambda-1) sin(lambda theta) is
** nonzero for every lambda except 2, 4, ...: with s = 1 - |t| the mouth
** traction goes as
**     g ~ s^(-1/2), s^0, s^(1/2), s^(3/2), s^2, s^(5/2), ...             (S2)
** half-integer and integer powers, where the corner (lambda = 2n/3) has
** -1/3, 1/3, 2/3, 4/3, ... (lambda = 2 has zero mouth traction).  (S2) is
** the span of two of Part 9's families,
**     nu = 0:   (1 - t^2)^(-1/2) T_n(t),  F_n = pi (-i)^n J_n(z)  (s^(-1/2 + m)),
**     nu = 1/2: P_n(t),  F_n = sqrt(2 pi) (-i)^n J_{n+1/2}(z) / z^(1/2)  (s^m),   (S3)
** the first Gegenbauer's integral's limit nu -> 0 (C_n^nu / nu -> (2/n) T_n,
** c_n -> pi; edge_c, edge_u), the second nu = 1/2 itself (C_n^(1/2) = P_n).
** The counts: na = nedge of P_n first, nb = nedge/2 of T_n: the slit
** plate's traction is mostly its smooth part (at 12 functions (T, P) =
** (8, 4) gives 5.1e-8, (6, 6) 1.6e-7, (4, 8) 8.6e-9 at w = l).          (S4)
** Everything else of Part 10 is unchanged: the overlaps are Part 9's with
** these nu, and the far sums' exponents s = 2 + nu_i + nu_j + m (edge_nusum)
** are 2, 5/2, 3 (+ m) instead of 7/3, 3, 11/3 (+ m); at w = l the plate's
** Lerch sums are Hurwitz sums (E = 1, edge_plate_far's periodic case).
** Either family set gives a Galerkin method on the same D(omega), and by
** Cauchy's interlacing a subspace can only lose negative eigenvalues of D,
** so each truncated count is >= the true one: every truncated root lies
** below its true value and rises with the space (nested families).
**
** Near the slit (w < l) the corner is 270 degrees again, at distance
** eps = l - w from its neighbour's across the ligament: the traction is the
** crack's (S2) for eps << s and the corner's for s << eps, a layer neither
** set resolves with polynomials of bounded degree.  Measured (test_slit.c,
** README): the corner set converges geometrically at w = 0.95 l and 0.99 l,
** only algebraically at 0.999 l; EDGE_BLEND (both sets, 2 (na + nb)
** functions) is 13 times better per function there but still algebraic, and
** 10 times worse at 0.99 l, so the switch is at w = l: slit weights there, the corner's
** below.  Within 1.2e-4 l of l the far series cannot hold and the basis
** refuses (edge_width_check). */
enum { EDGE_CORNER = 0, EDGE_SLIT = 1, EDGE_BLEND = 2 };  /* the family sets of edge_families */

/* The families of e's functions for `set` (e->na, e->nb set): EDGE_CORNER
** na of nu = 1/6 and nb of 5/6 (the 270-degree corner), EDGE_SLIT na of
** nu = 1/2 (P_n) and nb of nu = 0 (T_n / sqrt(1 - t^2): the crack tip; the
** smooth family first, measured best, (S4)), EDGE_BLEND both, 2 (na + nb)
** in all; fills set, nfam, fnu, fcnt and each function's nu, deg, fam. */
static void edge_families(esolver *e, int set)
{
  static const double nus[4] = {1.0 / 6.0, 5.0 / 6.0, 0.5, 0.0};  /* (G6) at mu_a = mu; (S3) in (S4)'s order */
  int f, n, i = 0, first = set == EDGE_SLIT ? 2 : 0;
  e->set = set;
  e->nfam = set == EDGE_BLEND ? 4 : 2;
  for (f = 0; f < e->nfam; f++) {
    e->fnu[f] = nus[first + f];
    e->fcnt[f] = (f & 1) ? e->nb : e->na;
    for (n = 0; n < e->fcnt[f]; n++, i++) {
      e->nu[i] = e->fnu[f];
      e->deg[i] = n;
      e->fam[i] = f;
    }
  }
}

/* The distance of 2 pi w / l from the nearest multiple of 2 pi: |arg E| of
** edge_plate_far, below 1e-9 a mouth as wide as the period (E = 1). */
static double edge_arg_dist(double w, double l)
{
  double th = 2.0 * PI * w / l;
  return fabs(th - 2.0 * PI * floor(th / (2.0 * PI) + 0.5));
}

/* 1 when every present mouth of c is a slit (w = l, to edge_plate_far's
** 1e-9 in 2 pi w / l): then both families are the crack tip's, nu = 1/2
** and 0; else (0) the 270-degree corner's, nu = 1/6 and 5/6. */
static int edge_slit(const shw_cell *c)
{
  int mi, any = 0;
  for (mi = 0; mi < 2; mi++) {
    double w = mi ? c->w_down : c->w_up, d = mi ? c->d_down : c->d_up;
    if (!stub_present(d, w)) continue;
    if (w < 0.5 * c->l || edge_arg_dist(w, c->l) >= 1e-9) return 0;  /* (S2) holds only at w = l */
    any = 1;
  }
  return any;
}

/* Where Part 10's far series cannot hold, SHW_ENUMERIC with a message naming
** the stub (Part 12b's gedge_G2 refuses the same): a mouth so narrow that
** Hankel's expansion (zneed) needs orders beyond EDGE_GMAX, or a width within
** EDGE_LERCH_X / EDGE_GMAX / (2 pi) l (1.2e-4 l) of a multiple of l without
** being one to 1e-9 / (2 pi) (edge_plate_far's Lerch sums would not converge).
** SHW_OK otherwise. */
static int edge_width_check(const shw_cell *c, double k, double zneed, char *err)
{
  int mi;
  for (mi = 0; mi < 2; mi++) {
    double w = mi ? c->w_down : c->w_up, d = mi ? c->d_down : c->d_up;
    double dist = edge_arg_dist(w, c->l), lim = EDGE_LERCH_X / EDGE_GMAX / (2.0 * PI) * c->l;
    const char *face = mi ? "w_down" : "w_up";
    if (!stub_present(d, w)) continue;
    if ((2.0 * zneed / w + fabs(k)) / (2.0 * PI / c->l) > EDGE_GMAX)
      return fail(err, SHW_ENUMERIC, "%s = %g m: too narrow for the corner-exact basis (the far series need w >= %.3g m; use "
                  "the paper basis)", face, w, 2.0 * zneed / (EDGE_GMAX * 2.0 * PI / c->l - fabs(k)));
    if (dist >= 1e-9 && EDGE_LERCH_X / dist > EDGE_GMAX)
      return fail(err, SHW_ENUMERIC, "%s = %.17g m: %.3g m from the period l; the corner-exact basis needs w = l or l - w >= "
                  "%.3g m (use the paper basis)", face, w, dist * c->l / (2.0 * PI), lim);
  }
  return SHW_OK;
}

/* esolver_new: everything of the corner-exact formulation that does not
** depend on the frequency, for the cell c at k [1/m], na functions nu = 1/6
** and nb functions nu = 5/6 per mouth (at w = l, edge_slit: nu = 1/2 and 0;
** 1 <= na, 0 <= nb, na + nb <= EDGE_NF_MAX), and frequencies up to om_max
** [rad/s].  *out (out) is new.  Returns SHW_OK, SHW_EINPUT, SHW_ENOMEM, or
** SHW_ENUMERIC where the far series cannot hold (edge_width_check).
** esolver_build_fam takes the family set (edge_families) as given;
** esolver_build is the same with
** the directly summed far ranges (G2, J2) stretched by far_scale, and the
** pieces that keep (may be NULL) holds taken from it (and what it lacks
** added to it). */
static int esolver_build_fam(const shw_cell *c, double k, int na, int nb, int set, double om_max, int far_scale,
                             shw_keep *keep, esolver **out, char *err)
{
  esolver *e;
  double W = om_max / sqrt(c->mu / c->rho), zneed;
  int i, g, mi, nf = (set == EDGE_BLEND ? 2 : 1) * (na + nb), rc;
  if (na < 1 || nb < 0 || nf > EDGE_NF_MAX || na > EDGE_NMAX + 1 || nb > EDGE_NMAX + 1)
    return fail(err, SHW_EINPUT, "mouth functions: need 1 <= na, 0 <= nb, %s <= %d", set == EDGE_BLEND ? "2 (na + nb)" : "na + nb",
                EDGE_NF_MAX);
  zneed = hankel_from((na > nb ? na : nb) + 1.0);  /* Hankel holds for every function beyond */
  if ((rc = edge_width_check(c, k, zneed, err)) != SHW_OK) return rc;
  e = calloc(1, sizeof *e);
  if (!e) return fail(err, SHW_ENOMEM, "out of memory");
  e->c = *c;
  e->k = k;
  e->cs = sqrt(c->mu / c->rho);
  e->na = na; e->nb = nb; e->nf = nf;
  edge_families(e, set);
  for (i = 0; i < nf; i++) e->cn[i] = edge_c(e->nu[i], e->deg[i]);
  /* orders summed exactly: kappa h >= EDGE_DEEP and omega/c <= EDGE_RHO |k_g| */
  e->G1 = 1 + edge_first(fmax(W / EDGE_RHO, sqrt(W * W + pow(EDGE_DEEP / c->h, 2))) + fabs(k), 2.0 * PI / c->l);
  e->kg = malloc(sizeof(double) * (2 * e->G1 + 1));
  e->D = malloc(sizeof(double) * (2 * nf + EDGE_NBORDER) * (2 * nf + EDGE_NBORDER));
  if (!e->kg || !e->D || edge_hankel_table(e, keep) != SHW_OK) { esolver_free(e); return fail(err, SHW_ENOMEM, "out of memory"); }
  for (g = -e->G1; g <= e->G1; g++) e->kg[g + e->G1] = k + 2.0 * PI * g / c->l;
  WORK_ADD((300.0 * nf * nf * nf + 2e5) / WORK_EDGE_RATE);
  for (mi = 0; mi < 2; mi++) {
    edge_mouth *mo = &e->m[mi];
    double w = mi ? c->w_down : c->w_up, d = mi ? c->d_down : c->d_up;
    double kplate[KEEP_NKEY] = {0}, kstub[KEEP_NKEY] = {0};
    mo->on = stub_present(d, w);
    if (!mo->on) continue;
    mo->w = w; mo->d = d;
    mo->J1 = 1 + edge_first(fmax(W / EDGE_RHO, sqrt(W * W + pow(EDGE_DEEP / d, 2))), PI / w);
    kplate[0] = c->l; kplate[1] = c->h; kplate[2] = k; kplate[3] = w; kplate[4] = W; kplate[5] = na; kplate[6] = nb;
    kplate[7] = far_scale; kplate[8] = e->set;
    kstub[0] = w; kstub[1] = d; kstub[2] = W; kstub[3] = na; kstub[4] = nb; kstub[5] = far_scale; kstub[6] = e->set;
    if (edge_mouth_parts(e, mo, keep, kplate, kstub, zneed, far_scale, err) != SHW_OK) {
      esolver_free(e);
      return fail(err, SHW_ENOMEM, "out of memory");
    }
  }
  *out = e;
  return SHW_OK;
}

static int esolver_build(const shw_cell *c, double k, int na, int nb, double om_max, int far_scale, shw_keep *keep,
                         esolver **out, char *err)
{
  return esolver_build_fam(c, k, na, nb, edge_slit(c) ? EDGE_SLIT : EDGE_CORNER, om_max, far_scale, keep, out, err);
}

static int esolver_new(const shw_cell *c, double k, int na, int nb, double om_max, shw_keep *keep, esolver **out, char *err)
{
  return esolver_build(c, k, na, nb, om_max, 1, keep, out, err);
}

/* The plate strip's compliances of one order at z = k1^2: (P+Q)/2 into *pp,
** (P-Q)/2 into *pm (both only when pp is not NULL: the FULL block's), P
** and Q, and the free counts nP, nQ below omega. */
static void edge_strip(double z, double h, double *P, double *Q, double *pp, double *pm, int *nP, int *nQ)
{
  *nP = *nQ = 0;
  if (z > 0.0) {
    double k1 = sqrt(z), x = k1 * h, s2;
    *P = -cos(x) / (k1 * sin(x));      /* Eq. (2), Eq. (3): u / u' at x1 = h of cos(k1 x1) */
    *Q = sin(x) / (k1 * cos(x));       /* Eq. (2), Eq. (3): u / u' at x1 = h of sin(k1 x1) */
    if (pp) {
      s2 = sin(2.0 * x);
      *pp = -cos(2.0 * x) / (k1 * s2); /* (tan x - cot x) / 2 = -cot 2x */
      *pm = -1.0 / (k1 * s2);          /* -(tan x + cot x) / 2 = -1 / sin 2x */
    }
    *nP = count_half(x) + 1;           /* k1 h = j pi, j >= 0 (j = 0: the cut-off) */
    *nQ = count_quarter(x);            /* k1 h = (j + 1/2) pi */
  } else if (z == 0.0) {               /* at the cut-off itself: P's pole, from below */
    *P = EDGE_HUGE;
    if (pp) *pp = *pm = EDGE_HUGE;
    *Q = h;
  } else {
    double kap = sqrt(-z), x = kap * h, t = tanh(x);
    *P = 1.0 / (kap * t);
    *Q = t / kap;
    if (pp) {
      *pp = 1.0 / (kap * tanh(2.0 * x)); /* (coth x + tanh x) / 2 = coth 2x */
      *pm = 1.0 / (kap * sinh(2.0 * x)); /* (coth x - tanh x) / 2 = 1 / sinh 2x */
    }
  }
}

/* The stub's compliance -T_j = -cot(q d)/q at q2 = q^2 and its free count. */
static double edge_stub_comp(double q2, double d, int *nc)
{
  *nc = 0;
  if (q2 > 0.0) {
    double q = sqrt(q2), x = q * d;
    *nc = count_half(x) + 1;           /* q d = j' pi, j' >= 0 */
    return -cos(x) / (q * sin(x));     /* Eq. (4), Eq. (6): -u / u' at the base, reciprocal of Eq. (17)'s q tan(q d) */
  }
  if (q2 == 0.0) return EDGE_HUGE;
  {
    double kap = sqrt(-q2);
    return 1.0 / (kap * tanh(kap * d));
  }
}

/* Adds coef * a b^T (a: na entries, b: nb) to the block of D at (r0, c0),
** leading dimension ld; only its upper triangle (j >= i) when upper. */
static void edge_rank1(double *D, int ld, int r0, int c0, int na, int nb, double coef, const double *a,
                       const double *b, int upper)
{
  int i, j;
  for (i = 0; i < na; i++) {
    double ai = coef * a[i];
    if (ai == 0.0) continue;
    for (j = upper ? i : 0; j < nb; j++) D[(r0 + i) * ld + c0 + j] += ai * b[j];
  }
}

/* Adds sum_p C_p W2^p T_p (each nf x nf) to the block of D at (r0, r0);
** T_p is of the order of K1^(-2p) T_0, K1 the first far wavenumber, so the
** powers stop once (W2 / K1^2)^p is below 1e-17. */
static void edge_far_add(double *D, int ld, int r0, int nf, const double *T, double W2, double K1)
{
  double f = 1.0, x = W2 / (K1 * K1), xp = 1.0;
  int p, i, j;
  for (p = 0; p < EDGE_P && (p == 0 || xp > 1e-17); p++, f *= W2, xp *= x) {
    double cp = edge_Cp(p) * f;
    const double *Tp = T + (size_t)p * nf * nf;
    for (i = 0; i < nf; i++)
      for (j = i; j < nf; j++) D[(r0 + i) * ld + r0 + j] += cp * Tp[i * nf + j];  /* upper triangle */
  }
}

/* Moves the term c v v^T of D (v: n entries) into the border of the
** count's matrix (edge_assemble): row sqrt(c0) v and diagonal -c0 / c, c0 >
** 0 the term's coefficient at its piece's natural size (a congruence
** scaling: it balances the row and changes no inertia); *J counts the term
** when c > 0 (Haynsworth, see edge_assemble).  Returns 0 (nothing done)
** when the border is full. */
static int edge_border_push(esolver *e, int n, double c, double c0, const double *v, int *J)
{
  double sq = sqrt(c0);
  int i;
  if (e->nbord == EDGE_NBORDER) return 0;
  for (i = 0; i < n; i++) e->bv[e->nbord][i] = sq * v[i];
  e->bd[e->nbord++] = -c0 / c;   /* -0 at the pole itself: c = EDGE_HUGE, from below */
  if (c > 0.0) *J = count_add(*J, 1);
  return 1;
}

/* The plate term of one order (compliances P, Q; pp as edge_assemble
** chose it) into the border when near its pole, for the count: one mouth
** (nmo = 1), c = pp / l on f_a; two (FULL), P (fa; fb)(fa; fb)^T / 2l or
** Q (fa; -fb)(fa; -fb)^T / 2l, whichever is near, the other added to D.
** Returns 1 when bordered, else 0 (the caller adds the term to D). */
static int edge_plate_border(esolver *e, int n, int nmo, const int *off, const int *nr, const double *const *f,
                             double P, double Q, double pp, int *J)
{
  const double l = e->c.l, h = e->c.h;
  double v[2 * EDGE_NF_MAX] = {0}, far;
  int i, useP;
  if (nmo == 1) {
    if (!(fabs(pp) > EDGE_NEAR * h)) return 0;
    for (i = 0; i < nr[0]; i++) v[off[0] + i] = f[0][i];
    return edge_border_push(e, n, pp / l, h / l, v, J);
  }
  if (!(fabs(P) > EDGE_NEAR * h) && !(fabs(Q) > EDGE_NEAR * h)) return 0;
  useP = fabs(P) > EDGE_NEAR * h;
  for (i = 0; i < nr[0]; i++) v[off[0] + i] = f[0][i];
  for (i = 0; i < nr[1]; i++) v[off[1] + i] = useP ? f[1][i] : -f[1][i];
  if (!edge_border_push(e, n, (useP ? P : Q) / (2.0 * l), h / (2.0 * l), v, J)) return 0;
  far = (useP ? Q : P) / (2.0 * l);  /* the other, (fa; -+fb)(fa; -+fb)^T, into D */
  edge_rank1(e->D, n, off[0], off[0], nr[0], nr[0], far, f[0], f[0], 1);
  edge_rank1(e->D, n, off[1], off[1], nr[1], nr[1], far, f[1], f[1], 1);
  edge_rank1(e->D, n, off[0], off[1], nr[0], nr[1], useP ? -far : far, f[0], f[1], 0);
  return 1;
}

/* The bordered matrix M = [D, B; B^T, diag(bd)] of order n + nbord in
** e->D, from D (order n, full storage) and the border; returns n + nbord. */
static int edge_border_matrix(esolver *e, int n)
{
  int nt = n + e->nbord, i, b, q;
  double *D = e->D;
  for (i = n - 1; i >= 0; i--) memmove(D + (size_t)i * nt, D + (size_t)i * n, sizeof(double) * n);  /* ld n -> nt */
  for (b = 0; b < e->nbord; b++) {
    for (i = 0; i < n; i++) D[(size_t)i * nt + n + b] = D[(size_t)(n + b) * nt + i] = e->bv[b][i];
    for (q = 0; q < e->nbord; q++) D[(size_t)(n + b) * nt + n + q] = q == b ? e->bd[b] : 0.0;
  }
  return nt;
}

/* edge_assemble: D(omega) of `block` into e->D (returns its dimension) and
** the free count Jfree (out).  block: BLOCK_S / BLOCK_A use the upper mouth
** (mirror-symmetric cell), BLOCK_FULL every present mouth.  With border
** (the count), every term c v v^T of the orders and modes summed exactly
** whose compliance is near its pole (beyond EDGE_NEAR times h or d) borders
** D instead: M = [D', B; B^T, -diag(1/c)] (scaled rows, edge_border_push),
** D' the rest.  D is M's Schur complement, so by Haynsworth's inertia
** additivity s{D} = s{M} - #{bordered c > 0}: the returned Jfree includes
** #{c > 0} and Jfree - s{M} is the count, with M finite and smooth through
** the pole (-1/c passes 0) where D has entries of 1/(omega - omega_pole).
** Without it a root at a pole -- a free mode of the plate and of a stub at
** once, with no traction on the mouths (w = l/2 at k = 0, f = c/l) --
** leaves the count to rounding: the bisection on it closes in on the root
** and the pole together.  M's eigenvalues rise with omega as D's (-1/c
** rises).  The determinant and the mode shape (border = 0) keep D. */
static int edge_assemble(esolver *e, double om, int block, int border, int *Jfree)
{
  const shw_cell *c = &e->c;
  int mouths[2], nmo = 0, mi, n = 0, g, j, off[2], nr[2];
  double W2 = (om / e->cs) * (om / e->cs), *D = e->D;
  *Jfree = 0;
  e->nbord = 0;
  if (block == BLOCK_FULL) { for (mi = 0; mi < 2; mi++) if (e->m[mi].on) mouths[nmo++] = mi; }
  else if (e->m[0].on) mouths[nmo++] = 0;
  for (mi = 0; mi < nmo; mi++) { off[mi] = n; nr[mi] = e->m[mouths[mi]].nr; n += nr[mi]; }
  memset(D, 0, sizeof(double) * (size_t)n * n);
  for (g = 0; g <= 2 * e->G1; g++) {           /* the orders summed exactly */
    double P, Q, pp, pm;
    const double *fr[2];
    int nP, nQ, a, b;
    edge_strip(W2 - e->kg[g] * e->kg[g], c->h, &P, &Q, block == BLOCK_FULL ? &pp : NULL, &pm, &nP, &nQ);
    if (block == BLOCK_S) { *Jfree = count_add(*Jfree, nP); pp = P; }
    else if (block == BLOCK_A) { *Jfree = count_add(*Jfree, nQ); pp = Q; }
    else *Jfree = count_add(*Jfree, count_add(nP, nQ));
    for (a = 0; a < nmo; a++) fr[a] = e->m[mouths[a]].fp + g * nr[a];
    if (border && nmo > 0 && edge_plate_border(e, n, nmo, off, nr, fr, P, Q, pp, Jfree)) continue;
    for (a = 0; a < nmo; a++)
      for (b = a; b < nmo; b++)  /* the upper triangle; mirrored below */
        edge_rank1(D, n, off[a], off[b], nr[a], nr[b], (a == b ? pp : pm) / c->l, fr[a], fr[b], a == b); /* Eq. (8b), Eq. (9b): plate side */
  }
  for (mi = 0; mi < nmo; mi++) {
    const edge_mouth *mo = &e->m[mouths[mi]];
    edge_far_add(D, n, off[mi], nr[mi], mo->Tu, W2, 2.0 * PI * (e->G1 + 1) / c->l - fabs(e->k));  /* 1/kappa */
    for (j = 0; j <= mo->J1; j++) {                /* the stub modes summed exactly */
      double al = j * PI / mo->w, t, v[2 * EDGE_NF_MAX] = {0};
      const double *sj = mo->sp + j * nr[mi];
      int nc, i;
      t = edge_stub_comp(W2 - al * al, mo->d, &nc);
      *Jfree = count_add(*Jfree, nc);
      if (border && fabs(t) > EDGE_NEAR * mo->d) {
        for (i = 0; i < nr[mi]; i++) v[off[mi] + i] = sj[i];
        if (edge_border_push(e, n, t / stub_norm(j, mo->w), mo->d / stub_norm(j, mo->w), v, Jfree)) continue;
      }
      edge_rank1(D, n, off[mi], off[mi], nr[mi], nr[mi], t / stub_norm(j, mo->w), sj, sj, 1);  /* Eq. (8b), Eq. (9b): stub side */
    }
    edge_far_add(D, n, off[mi], nr[mi], mo->Ts, W2, (mo->J1 + 1) * PI / mo->w);   /* far modes */
  }
  for (g = 0; g < n; g++)  /* D is symmetric: the lower triangle from the upper */
    for (j = 0; j < g; j++) D[g * n + j] = D[j * n + g];
  return e->nbord > 0 ? edge_border_matrix(e, n) : n;
}

/* The count J(omega) = Jfree - s{D} of `block` (roots in (0, omega)) and
** *nzero (may be NULL) the exactly zero pivots.  At omega = 0: the roots at
** zero frequency (the rigid translation at k = 0, symmetric in x1). */
static void edge_count(esolver *e, double om, int block, int *count, int *nzero)
{
  int Jf, neg = 0, zer = 0, n;
  if (om == 0.0) {
    *count = (e->k == 0.0 && block != BLOCK_A) ? 1 : 0;
    if (nzero) *nzero = *count;
    return;
  }
  n = edge_assemble(e, om, block, 1, &Jf);
  if (n > 0) (void)rsy_inertia(n, e->D, &neg, &zer, NULL);
  *count = Jf - neg - zer;
  if (nzero) *nzero = zer;
}

/* det D(omega) of `block` (with its poles) and the free count there. */
static rsy_det edge_det(esolver *e, double om, int block, int *Jfree)
{
  int neg, zer, n = edge_assemble(e, om, block, 0, Jfree);
  rsy_det d;
  d.mant = 1.0;
  d.exp2 = 0;
  if (n > 0) (void)rsy_inertia(n, e->D, &neg, &zer, &d);
  return d;
}

/* EDGE_MODE_ORDERS, EDGE_MODE_STUB (the prelude): what a corner-exact mode shape carries. */

/* edge_mode's plate orders: a_g, b_g of m from the Neumann data of both
** faces, G_g = (1/l) sum_r c_r f_r(g) on each mouth (x the null vector, the
** mouths mouths[0..nmo)), W2 = (om/c)^2. */
static void edge_mode_plate(const esolver *e, shw_mode *m, double W2, const int *mouths, int nmo, const cx *x)
{
  const shw_cell *c = &e->c;
  double row[EDGE_NF_MAX], proj[EDGE_NF_MAX];
  int g, i, mi;
  for (g = 0; g < m->ng; g++) {  /* plate orders from the Neumann data of both faces */
    double G[2] = {0.0, 0.0}, C, S, dC, dS, Gs, Ga;
    int off = 0;
    for (mi = 0; mi < nmo; mi++) {
      const edge_mouth *mo = &e->m[mouths[mi]];
      double acc = 0.0;
      edge_plate_row(e, m->k2[g], mo->w, row);
      edge_project(e, mo, row, proj);
      for (i = 0; i < mo->nr; i++) acc += x[off + i].re * proj[i];
      G[mouths[mi]] = acc / c->l;
      off += mo->nr;
    }
    if (m->block == BLOCK_S) G[1] = G[0];
    if (m->block == BLOCK_A) G[1] = -G[0];
    Gs = 0.5 * (G[0] + G[1]);
    Ga = 0.5 * (G[0] - G[1]);
    plate_basis(W2 - m->k2[g] * m->k2[g], c->h, c->h, &C, &S, &dC, &dS);
    m->a[g] = cx_make(dC != 0.0 ? Gs / dC : 0.0, 0.0);  /* a C'(h) = G_s */
    m->b[g] = cx_make(dS != 0.0 ? Ga / dS : 0.0, 0.0);  /* b S'(h) = G_a */
  }
}

/* edge_mode's stub modes: C_j, D_j of m from int g phi_j = phase_j sum_r
** c_r s_r(j) (Part 10), each fixing its mode's base slope. */
static void edge_mode_stubs(const esolver *e, shw_mode *m, double W2, const int *mouths, int nmo, const cx *x)
{
  double row[EDGE_NF_MAX], proj[EDGE_NF_MAX];
  int off = 0, ns = m->ns, i, j, mi;
  for (mi = 0; mi < nmo; mi++) {
    const edge_mouth *mo = &e->m[mouths[mi]];
    cx *amp = mouths[mi] == 0 ? m->C : m->D;
    for (j = 0; j < ns; j++) {
      double acc = 0.0, al = j * PI / mo->w, v, dv;
      cx gj;
      edge_stub_row(e, j, mo->w, row);
      edge_project(e, mo, row, proj);
      for (i = 0; i < mo->nr; i++) acc += x[off + i].re * proj[i];
      if (j & 1) gj = cx_make(0.0, ((j - 1) / 2 & 1) ? acc : -acc);  /* -i (-1)^((j-1)/2) */
      else gj = cx_make((j / 2 & 1) ? -acc : acc, 0.0);                 /* (-1)^(j/2) */
      stub_profile(W2 - al * al, mo->d, mo->d, &v, &dv);
      amp[j] = dv != 0.0 ? cx_scale(gj, -1.0 / (stub_norm(j, mo->w) * dv)) : cx_make(0.0, 0.0);
    }
    off += mo->nr;
  }
  if (m->block == BLOCK_S && e->m[1].on) for (j = 0; j < ns; j++) m->D[j] = m->C[j];
  if (m->block == BLOCK_A && e->m[1].on) for (j = 0; j < ns; j++) m->D[j] = cx_scale(m->C[j], -1.0);
}

/* edge_mode: the field of Part 10's eigenvector at its root om, written
** in Part 2's representation so that mode_plate and mode_stub evaluate it:
** the null vector c of D(om) (two steps of inverse iteration) gives the
** mouth tractions; their Bloch coefficients G_g = (1/l) sum_r c_r f_r(g)
** fix each plate order by its Neumann data (a = G_s / C'(h),
** b = G_a / S'(h), G_s, G_a the half sum and difference of the two faces),
** and their stub projections int g phi_j fix each stub mode (its base
** slope).  |gamma| <= EDGE_MODE_ORDERS and j < EDGE_MODE_STUB are kept: the
** frequency is Part 10's, the field near the corners a truncated series. */
static int edge_mode(esolver *e, shw_mode *m, double om, char *err)
{
  const shw_cell *c = &e->c;
  int mouths[2], nmo = 0, n, i, g, mi, J0, rc;
  int N = EDGE_MODE_ORDERS, ng = 2 * N + 1, ns = EDGE_MODE_STUB;
  double W2 = (om / e->cs) * (om / e->cs);
  cx *A = NULL, *x = NULL;
  int *piv = NULL;
  if (m->block == BLOCK_FULL) { for (mi = 0; mi < 2; mi++) if (e->m[mi].on) mouths[nmo++] = mi; }
  else if (e->m[0].on) mouths[nmo++] = 0;
  n = edge_assemble(e, om, m->block, 0, &J0);
  m->N = N; m->ng = ng; m->ns = ns;
  m->k2 = malloc(sizeof(double) * ng);
  m->a = calloc(ng, sizeof(cx)); m->b = calloc(ng, sizeof(cx));
  m->C = calloc(ns, sizeof(cx)); m->D = calloc(ns, sizeof(cx));
  A = malloc(sizeof(cx) * (n > 0 ? n * n : 1));
  x = malloc(sizeof(cx) * (n > 0 ? n : 1));
  piv = malloc(sizeof(int) * (n > 0 ? n : 1));
  if (!m->k2 || !m->a || !m->b || !m->C || !m->D || !A || !x || !piv) {
    free(A); free(x); free(piv);
    return fail(err, SHW_ENOMEM, "out of memory");
  }
  for (g = 0; g < ng; g++) m->k2[g] = e->k + 2.0 * PI * (g - N) / c->l;
  if (n == 0) {  /* no stubs: the flat plate's mode is not a mouth problem */
    free(A); free(x); free(piv);
    return fail(err, SHW_EINPUT, "mode shapes of the plate without stubs need the paper basis (SHW_BASIS_PAPER)");
  }
  for (i = 0; i < n * n; i++) A[i] = cx_make(e->D[i], 0.0);
  if ((rc = null_vector(n, A, piv, x, err)) == SHW_OK) {  /* Part 8b's inverse iteration, on D(om) */
    edge_mode_plate(e, m, W2, mouths, nmo, x);
    edge_mode_stubs(e, m, W2, mouths, nmo, x);
  }
  free(A); free(x); free(piv);
  return rc;
}

/* The corner-exact formulation as Part 3b's formulation (ctx an
** esolver): Part 6 finds its roots on edge_count and edge_det; it has no pole-free
** determinant, so Part 6 bisects on the count where edge_det has a pole. */
static void edge_form_count(void *ctx, double om, int block, int *count, int *nzero)
{
  edge_count(ctx, om, block, count, nzero);
}
static rsy_det edge_form_det(void *ctx, double om, int block, int *J) { return edge_det(ctx, om, block, J); }
static int edge_form_mode(void *ctx, shw_mode *m, double om, char *err) { return edge_mode(ctx, m, om, err); }
static void edge_form_free(void *ctx) { esolver_free(ctx); }

/* formulation_install (the hook of solver_init, Part 3b): with o->basis =
** SHW_BASIS_EDGE, replaces the paper's formulation of s (cell c, Bloch k
** s->k) by the corner-exact one with o->nedge mouth functions of each
** family nu = 1/6 (half as many of nu = 5/6; at w = l 1/2 and 0) up to o->fmax; otherwise
** leaves it.  SHW_OK, or esolver_new's error (s->f then unchanged). */
static int formulation_install(solver *s, const shw_cell *c, const shw_opts *o, shw_keep *keep, char *err)
{
  esolver *e = NULL;
  int rc, na = o->nedge > 0 ? o->nedge : EDGE_NA_DEFAULT, nb = na / 2;
  if (o->basis != SHW_BASIS_EDGE) return SHW_OK;
  if ((rc = esolver_new(c, s->k, na, nb, 2.0 * PI * o->fmax, keep, &e, err)) != SHW_OK) return rc;
  s->f.ctx = e;
  s->f.count = edge_form_count;
  s->f.det = edge_form_det;
  s->f.det_free = NULL;
  s->f.mode = edge_form_mode;
  s->f.free = edge_form_free;
  {  /* the work count: the order of D and, per count, the assembly of its near rows */
    int i, nf = na + nb;
    double near = 0;
    for (i = 0; i < 2; i++)
      if (e->m[i].on) near += 2 * e->G1 + 1 + e->m[i].J1;
    s->worder = (s->sym ? 1.0 : 2.0) * nf;
    s->wextra = 2.0 * near * nf * nf / WORK_CELL_RATE;
  }
  return SHW_OK;
}

/* ====================================================================== */
/* Part 11. Converged values: extrapolation in N                          */
/* ====================================================================== */
/*
** The truncated roots converge algebraically, limited by the field's
** singularity r^(2/3) at the stubs' re-entrant corners (270 degrees for
** anti-plane shear): f(N) = f_inf + a1 N^(-4/3) + a2 N^(-2) + a3 N^(-8/3)
** + a4 N^(-10/3) + ...  (measured: the local order -d log|df| / d log N
** tends to 4/3).  The error also carries a part that oscillates with the
** phase pi N w / l of the plate's highest Bloch order at the stub edges;
** it vanishes when N w / (2 l) is an integer for every stub, so the levels
** N are taken as multiples of the smallest such step s (s = 10 for
** w = 0.2 l, 4 for w = 0.5 l).
**
** At each new level the last n = min(6, levels - 1) levels are fitted by
** least squares with the first n - 2 powers above.  The error estimate of
** a root is the largest of (a) the changes of its extrapolated value when
** each of the two newest levels was added (the same fit on the n levels
** before) and (b) the error of the newest level N itself, estimated from
** its change since the level N' before with the slowest order the corners
** allow,
**     |f(N) - f(N')| / ((N / N')^(4/3) - 1)
** (the tail of a sequence converging as N^(-4/3)).  (a) alone was
** optimistic (issue 23): on 36 random cells (test/test_bars.c) 25% of the
** fitted roots lay outside it, up to 112 times, because the oscillating
** part of the error (widths without a common step) and modes whose N^(-4/3)
** term vanishes (order 2 observed) fool the fit; with (b) the fit is
** trusted only as far as the last level, and 97% of the roots at every
** level from the fifth on lie inside, the worst 2.4 times outside.
** Levels are added (about 25% apart) until every estimate is below tol
** times its frequency.
*/

/* Householder least squares: minimise |A x - b| for the m x n (m >= n)
** row-major A; overwrites A and b, x (out) has n entries. */
static void small_lstsq(int m, int n, double *A, double *b, double *x)
{
  int i, j, k;
  for (k = 0; k < n; k++) {
    double nrm = 0, alpha, vtv = 0;
    for (i = k; i < m; i++) nrm += A[i * n + k] * A[i * n + k];
    nrm = sqrt(nrm);
    alpha = A[k * n + k] > 0 ? -nrm : nrm;
    A[k * n + k] -= alpha;                /* v = column k below the diagonal, minus alpha e_k */
    for (i = k; i < m; i++) vtv += A[i * n + k] * A[i * n + k];
    if (vtv > 0) {
      for (j = k + 1; j < n; j++) {
        double s = 0;
        for (i = k; i < m; i++) s += A[i * n + k] * A[i * n + j];
        s *= 2.0 / vtv;
        for (i = k; i < m; i++) A[i * n + j] -= s * A[i * n + k];
      }
      {
        double s = 0;
        for (i = k; i < m; i++) s += A[i * n + k] * b[i];
        s *= 2.0 / vtv;
        for (i = k; i < m; i++) b[i] -= s * A[i * n + k];
      }
    }
    A[k * n + k] = alpha;                 /* R(k,k) */
  }
  for (k = n - 1; k >= 0; k--) {
    double s = b[k];
    for (j = k + 1; j < n; j++) s -= A[k * n + j] * x[j];
    x[k] = s / A[k * n + k];
  }
}

#define CONV_NFIT 6                       /* levels in one fit */
#define CONV_NEXP 4                       /* powers fitted besides f_inf */
/* The smallest error reported, relative to f: the fit amplifies the rounding
** of each level's roots (~1e-15) to ~1e-14, so a smaller change between fits
** (or, for converged_edge, between levels) says only that the root no longer
** moves (a flat-plate mode the stubs do not see, or a root converged to
** rounding); its estimate would be rounding noise that changes with any
** reordering of the arithmetic.  1e-12 f is a defined bound instead. */
#define CONV_ERR_FLOOR 1e-12
static const double conv_exps[CONV_NEXP] = {4.0 / 3.0, 2.0, 8.0 / 3.0, 10.0 / 3.0};
#define CONV_PMIN (4.0 / 3.0)             /* the slowest order of the truncated roots (the corners') */

/* f_inf from the values f[0..nfit-1] at truncations N[...], fitted with
** the first nfit - 2 powers of exps (conv_exps for the paper's cells;
** least squares, one spare). */
static double conv_extrapolate(int nfit, const int *N, const double *f, const double *exps)
{
  double A[CONV_NFIT * (CONV_NEXP + 1)], b[CONV_NFIT], x[CONV_NEXP + 1], Nl = N[nfit - 1];
  int i, j, ne = nfit - 2;
  for (i = 0; i < nfit; i++) {
    A[i * (ne + 1)] = 1.0;
    for (j = 0; j < ne; j++) A[i * (ne + 1) + j + 1] = pow(N[i] / Nl, -exps[j]);
    b[i] = f[i];
  }
  small_lstsq(nfit, ne + 1, A, b, x);
  return x[0];
}

/* The step s of the levels: the smallest s <= 40 with s w / (2 l) an
** integer for every present stub (the nw widths w[], period l), else 8. */
static int conv_step_w(const double *w, int nw, double l)
{
  int s, i;
  for (s = 1; s <= 40; s++) {
    int ok = 1;
    for (i = 0; i < nw; i++) {
      double x = s * w[i] / (2.0 * l);
      if (fabs(x - floor(x + 0.5)) > 1e-9 * s) ok = 0;
    }
    if (ok) return s;
  }
  return 8;
}

/* conv_step_w of the present stubs of either kind of cell.  A general
** cell's stub edges lie at x +- w/2, so the phases that must be whole
** turns are N (x +- w/2) / l: conv_step_w of the widths 2 (x +- w/2)
** (for a centred stub the paper's s w / (2 l)). */
static int conv_step(cellref cr)
{
  double w[2 * SHW_GCELL_MAXSTUBS];
  int nw = 0, i;
  if (cr.g) {
    for (i = 0; i < cr.g->nstubs; i++) {
      w[nw++] = 2.0 * (cr.g->stubs[i].x - 0.5 * cr.g->stubs[i].w);
      w[nw++] = 2.0 * (cr.g->stubs[i].x + 0.5 * cr.g->stubs[i].w);
    }
    return conv_step_w(w, nw, cr.g->l);
  }
  if (stub_present(cr.c->d_up, cr.c->w_up)) w[nw++] = cr.c->w_up;
  if (stub_present(cr.c->d_down, cr.c->w_down)) w[nw++] = cr.c->w_down;
  return conv_step_w(w, nw, cr.c->l);
}

/* The f of the rank-th root of the given parity at one level, or -1. */
static double level_root(const shw_root *r, int n, char parity, int rank)
{
  int q, cnt = 0;
  for (q = 0; q < n; q++)
    if (r[q].parity == parity && cnt++ == rank) return r[q].f;
  return -1.0;
}

/* Extrapolates the rank-th root of `parity` from the nfit levels that end
** at level `last`; -1 when a level lacks it. */
static double conv_root(shw_root **R, const int *nr, const int *Nl, int nfit, int last, char parity, int rank,
                        const double *exps)
{
  double f[CONV_NFIT];
  int j;
  for (j = 0; j < nfit; j++) {
    f[j] = level_root(R[last - nfit + 1 + j], nr[last - nfit + 1 + j], parity, rank);
    if (f[j] < 0) return -1.0;
  }
  return f[nfit - 1] == 0.0 ? 0.0 : conv_extrapolate(nfit, &Nl[last - nfit + 1], f, exps);
}

/* The levels of Part 10's mouth functions (nu = 1/6, or 1/2 at w = l; half as many of 5/6, or 0). */
static const int edge_levels[] = {6, 8, 12, 16, 24, 32};
#define EDGE_WARM 1e-6  /* relative half-width of the warm brackets (levels differ by less from 6 on) */
#define EDGE_NLEV ((int)(sizeof edge_levels / sizeof edge_levels[0]))

/* converged_edge: shw_roots_converged with the corner-exact formulation.
** Its roots converge faster than any power of the number of functions on
** the paper's cells and about as nf^-8 on unequal stubs (README), so no
** extrapolation is needed: the functions are raised level by level
** (edge_levels) and each root's error estimate is its change from the
** level before, an upper bound of the error of the newer level while the
** convergence is this fast.  Stops when every estimate is <= tol f. */
static int converged_edge(cellref c, double K, const shw_opts *o, double tol, const shw_root *lev0, int nlev0,
                          shw_root **roots, int *nroots, shw_info *info, char *err)
{
  shw_root *prev = NULL, *cur = NULL;
  int nprev = 0, ncur = 0, lev, i, rc = SHW_OK, evals = 0, done = 0;
  double worst = 0.0;
  shw_opts oe = *o;
  rootlist L = {0, 0, NULL};
  oe.fmax = 1.05 * o->fmax;  /* roots move with the level: keep those near fmax */
  oe.method = SHW_METHOD_COUNT;
  oe.basis = SHW_BASIS_EDGE;  /* also for SHW_BASIS_AUTO */
  for (lev = 0; lev < EDGE_NLEV && !done; lev++) {
    shw_info in;
    oe.nedge = edge_levels[lev];  /* the previous level's roots bracket the new ones: 2-3 counts each */
    if (lev == 0 && lev0) {       /* given: this call's own first level (converged_from) */
      if (!(cur = malloc(sizeof(shw_root) * (nlev0 > 0 ? nlev0 : 1)))) { rc = fail(err, SHW_ENOMEM, "out of memory"); goto out; }
      memcpy(cur, lev0, sizeof(shw_root) * nlev0);
      ncur = nlev0;
      in.nevals = 0;
    } else if ((rc = roots_guided(c, K, &oe, prev, nprev, EDGE_WARM, &cur, &ncur, &in, err)) != SHW_OK) goto out;
    evals += in.nevals;
    if (lev > 0) {
      L.n = 0;
      done = 1;
      worst = 0.0;
      for (i = 0; i < ncur; i++) {
        char p = cur[i].parity;
        int k, rank = 0;
        double before, e;
        for (k = 0; k < i; k++) if (cur[k].parity == p) rank++;
        before = level_root(prev, nprev, p, rank);
        if (before < 0) {  /* a root entering below 1.05 fmax */
          if (cur[i].f < o->fmax) done = 0;
          continue;
        }
        if (!(cur[i].f < o->fmax)) continue;
        e = fabs(cur[i].f - before);
        if (e > tol * cur[i].f) done = 0;
        if (cur[i].f > 0 && e / cur[i].f > worst) worst = e / cur[i].f;
        if (rootlist_push(&L, cur[i].f, p) != SHW_OK) { rc = fail(err, SHW_ENOMEM, "out of memory"); goto out; }
        L.r[L.n - 1].err = e > CONV_ERR_FLOOR * cur[i].f ? e : CONV_ERR_FLOOR * cur[i].f;  /* a defined bound, as in Part 11 */
      }
    }
    free(prev);
    prev = cur; nprev = ncur;
    cur = NULL;
  }
  if (!done) {
    rc = fail(err, SHW_ENUMERIC, "not converged to tol = %g with %d mouth functions (worst estimated relative "
                                 "error %.2g): raise tol", tol, edge_levels[EDGE_NLEV - 1], worst);
    goto out;
  }
  if (L.n > 1) qsort(L.r, L.n, sizeof(shw_root), cmp_root);
  *roots = L.r;
  *nroots = L.n;
  L.r = NULL;
  if (info) { info->nevals = evals; info->df = 0; info->N = oe.nedge; }
out:
  free(L.r); free(prev); free(cur);
  return rc;
}

/* The levels of shw_roots_converged (README, "The paper basis'
** extrapolation"): N from CONV_N_START, where the fitted powers N^(-4/3),
** N^(-2), ... already describe the error, each level's target
** CONV_N_GROWTH times the last (levels ~25% apart, rounded up to the
** step of conv_step). */
#define CONV_N_START 20.0
#define CONV_N_GROWTH 1.25

static int gcell_conv_exps(const shw_gcell *g, double *exps);

/* The error estimate of converged_of's extrapolated root `now` (the
** rank-th of parity p; lev levels R, nr, Nl): its change from the fit
** without the newest level (before) and from the one before that (before2,
** < 0: none), the newest level's own error (issue 23; see the banner), and
** for a general cell of two materials (fw >= 0: the newest level's root)
** half the extrapolation's step (gcell_conv_exps). */
static double conv_root_err(shw_root *const *R, const int *nr, const int *Nl, int lev, char p, int rank, double now,
                            double before, double before2, double fw)
{
  double e = fabs(now - before);
  double fN = level_root(R[lev - 1], nr[lev - 1], p, rank), fP = level_root(R[lev - 2], nr[lev - 2], p, rank);
  double t = fabs(fN - fP) / (pow((double)Nl[lev - 1] / Nl[lev - 2], CONV_PMIN) - 1.0);
  if (before2 >= 0 && fabs(before - before2) > e) e = fabs(before - before2);
  if (fP >= 0 && t > e) e = t;
  if (fw >= 0 && 0.5 * fabs(now - fw) > e) e = 0.5 * fabs(now - fw);
  return e;
}

/* converged_of: shw_roots_converged for a cell of either kind (a general
** cell's powers from its corner exponents: gcell_conv_exps, Part 12). */
static int converged_of(cellref c, double K, const shw_opts *o, double tol, int nmax, shw_root **roots, int *nroots,
                        shw_info *info, char *err)
{
  enum { MAXLEV = 64 };
  int lev = 0, Nl[MAXLEV], nr[MAXLEV], i, j, rc, s, done = 0, evals = 0, nfit = 0;
  shw_root *R[MAXLEV];
  double target = CONV_N_START, worst = 0, gexps[CONV_NEXP];
  int wide = 0;  /* a general cell of two materials: estimates widened (gcell_conv_exps) */
  const double *exps = conv_exps;
  shw_opts oe = *o;
  rootlist L = {0, 0, NULL};
  if (!(tol > 0 && tol < 1)) return fail(err, SHW_EINPUT, "tol must be in (0, 1)");
  if (nmax < 20 || nmax > SHW_NMAX) return fail(err, SHW_EINPUT, "nmax must be in [20, %d]", SHW_NMAX);
  if ((rc = c.g ? shw_gcell_check(c.g, err) : shw_cell_check(c.c, err)) != SHW_OK) return rc;
  if ((rc = opts_check(o, err)) != SHW_OK) return rc;
  if (o->basis != SHW_BASIS_PAPER) return converged_edge(c, K, o, tol, NULL, 0, roots, nroots, info, err);  /* edge, auto */
  if (c.g) { wide = gcell_conv_exps(c.g, gexps); exps = gexps; }
  s = conv_step(c);
  oe.fmax = 1.05 * o->fmax;  /* roots fall with N: keep those that will end below fmax */
  oe.Ns = -1;
  oe.method = SHW_METHOD_COUNT;
  while (!done) {
    int N = s * (int)ceil(target / s - 1e-9);
    shw_info in;
    target *= CONV_N_GROWTH;
    if (lev > 0 && N <= Nl[lev - 1]) continue;
    if (N > nmax || lev == MAXLEV) break;
    oe.N = N;
    if ((rc = roots_guided(c, K, &oe, NULL, 0, 0.0, &R[lev], &nr[lev], &in, err)) != SHW_OK) goto out;
    evals += in.nevals;
    Nl[lev++] = N;
    if (lev < 4) continue;
    nfit = lev - 1 < CONV_NFIT ? lev - 1 : CONV_NFIT;
    /* every root of the newest level below fmax: extrapolated with and without it */
    L.n = 0;
    done = 1;
    worst = 0;
    for (i = 0; i < nr[lev - 1]; i++) {
      char p = R[lev - 1][i].parity;
      int k, rank = 0;
      double now, before, before2 = -1.0, e;
      for (k = 0; k < i; k++) if (R[lev - 1][k].parity == p) rank++;
      now = conv_root(R, nr, Nl, nfit, lev - 1, p, rank, exps);
      before = conv_root(R, nr, Nl, nfit, lev - 2, p, rank, exps);
      if (lev - 2 >= nfit) before2 = conv_root(R, nr, Nl, nfit, lev - 3, p, rank, exps);
      if (now < 0 || before < 0) {  /* a root entering below 1.05 fmax */
        if (R[lev - 1][i].f < o->fmax) done = 0;
        continue;
      }
      if (!(now < o->fmax)) continue;
      e = conv_root_err(R, nr, Nl, lev, p, rank, now, before, before2, wide ? R[lev - 1][i].f : -1.0);
      if (e > tol * now) done = 0;
      if (now > 0 && e / now > worst) worst = e / now;
      if (rootlist_push(&L, now, p) != SHW_OK) { rc = fail(err, SHW_ENOMEM, "out of memory"); goto out; }
      L.r[L.n - 1].err = e > CONV_ERR_FLOOR * now ? e : CONV_ERR_FLOOR * now;
    }
  }
  if (!done && lev < 4) {
    rc = fail(err, SHW_ENUMERIC, "not converged: the N limit nmax = %d allows %d truncation levels, the extrapolation needs 4",
              nmax, lev);
    goto out;
  }
  if (!done) {
    rc = fail(err, SHW_ENUMERIC, "not converged to tol = %g by N = %d (worst estimated relative error %.2g): "
                                 "raise the N limit nmax or tol", tol, Nl[lev - 1], worst);
    goto out;
  }
  if (L.n > 1) qsort(L.r, L.n, sizeof(shw_root), cmp_root);
  *roots = L.r;
  *nroots = L.n;
  L.r = NULL;
  if (info) { info->nevals = evals; info->df = 0; info->N = Nl[lev - 1]; }
out:
  free(L.r);
  for (j = 0; j < lev; j++) free(R[j]);
  return rc;
}

int shw_roots_converged(const shw_cell *c, double K, const shw_opts *o, double tol, int nmax, shw_root **roots,
                        int *nroots, shw_info *info, char *err)
{
  return converged_of(cellref_paper(c), K, o, tol, nmax, roots, nroots, info, err);
}

/* converged_of with the corner-exact basis given its first level's roots
** lev0 (nlev0): those roots_guided returns for o at nedge = edge_levels[0],
** fmax 1.05 o->fmax, the count method and no guesses (converged_lev0):
** the same numbers as converged_of, one level fewer to solve. */
static int converged_from(cellref c, double K, const shw_opts *o, double tol, const shw_root *lev0, int nlev0,
                          shw_root **roots, int *nroots, char *err)
{
  int rc;
  if (!(tol > 0 && tol < 1)) return fail(err, SHW_EINPUT, "tol must be in (0, 1)");
  if ((rc = c.g ? shw_gcell_check(c.g, err) : shw_cell_check(c.c, err)) != SHW_OK) return rc;
  if ((rc = opts_check(o, err)) != SHW_OK) return rc;
  return converged_edge(c, K, o, tol, lev0, nlev0, roots, nroots, NULL, err);
}

/* The first level of converged_edge for o at K (as converged_from takes it). */
static int converged_lev0(cellref c, double K, const shw_opts *o, shw_root **roots, int *nroots, char *err)
{
  shw_opts oe = *o;
  oe.fmax = 1.05 * o->fmax;
  oe.method = SHW_METHOD_COUNT;
  oe.basis = SHW_BASIS_EDGE;
  oe.nedge = edge_levels[0];
  return roots_guided(c, K, &oe, NULL, 0, 0.0, roots, nroots, NULL, err);
}

int shw_roots_kept(const shw_cell *c, double K, const shw_opts *o, double tol, shw_keep *keep, shw_root **roots,
                   int *nroots, char *err)
{
  if (tol > 0.0) return converged_of(cellref_kept(c, keep), K, o, tol, SHW_CONVERGE_NMAX, roots, nroots, NULL, err);
  return roots_guided(cellref_kept(c, keep), K, o, NULL, 0, 0.0, roots, nroots, NULL, err);
}

/* ---------------------------------------------------------------------- */
/* Converged band gaps (issue 22)                                          */
/* ---------------------------------------------------------------------- */
/*
** A gap edge is an extreme over k of one band.  The converged roots of
** every grid point give each band's extreme point K_j; Brent's search
** of Part 8b at the truncation of the options (cheap, and its K is all that
** is used) refines K, and the band is converged there (a general cell
** of Part 12 alike: gaps_conv_of takes a cell of either kind).  At a smooth
** extremum the frequency moves as (dK)^2, so the K of a truncated model
** gives the converged edge to within (dK)^2 f'' -- far below tol -- and
** the edge's error estimate is that of the converged root.  With the
** corner-exact basis an extreme at a zone end (K = 0 or +-1, grid points)
** is taken there, with the grid's converged value: its bands are even
** about it (gaps_zone_end).
*/

/* The band-th root (1-based) of the converged roots at K (folded into
** [-1, 1] as in band_at), *f, with its error estimate *e. */
static int conv_band_at(cellref c, double K, const shw_opts *o, double tol, int band, double *f, double *e, char *err)
{
  shw_root *r = NULL;
  int n, rc;
  if (K > 1.0) K = 2.0 - K;
  else if (K < -1.0) K = -2.0 - K;
  if ((rc = converged_of(c, K, o, tol, SHW_CONVERGE_NMAX, &r, &n, NULL, err)) != SHW_OK) return rc;
  if (band > n) { free(r); return fail(err, SHW_ENUMERIC, "band %d not found at K = %g when converged", band, K); }
  *f = r[band - 1].f;
  *e = r[band - 1].err;
  free(r);
  return SHW_OK;
}

/* One converged edge: the extreme (sgn = +1: maximum) of `band` over the
** grid's converged roots R[j] (n[j] each, kpts points from kmin to kmax;
** NULL where not converged),
** refined as described above, into *f and its error estimate *e.  o: the
** options of the search (fmax with the margin of shw_gaps). */
static int conv_edge(cellref c, const shw_opts *o, double tol, shw_root **R, int kpts, double kmin, double kmax,
                     int band, int sgn, double *f, double *e, char *err)
{
  double dk = (kmax - kmin) / (kpts - 1.0), fs, ks, kj, fk = 0.0, ek = 0.0;
  int j, jb = 0, rc;
  while (!R[jb]) jb++;                   /* the converged points (gaps_conv_grid) */
  for (j = jb + 1; j < kpts; j++)
    if (R[j] && sgn * R[j][band - 1].f > sgn * R[jb][band - 1].f) jb = j;
  *f = R[jb][band - 1].f;
  *e = R[jb][band - 1].err;
  kj = kmin + (kmax - kmin) * jb / (kpts - 1.0);  /* the grid's K */
  if (o->basis == SHW_BASIS_EDGE && gaps_zone_end(kj)) return SHW_OK;  /* a zone end: stationary (even bands) */
  rc = band_extremum(c, o, band, gaps_kend(kmin, kj - dk, -1), gaps_kend(kmax, kj + dk, +1), sgn,
                     sgn > 0 ? -DBL_MAX : DBL_MAX, &fs, &ks, err);
  if (rc != SHW_OK) return rc;
  if (fabs(ks - kj) <= 10.0 * BAND_EXT_KTOL || (fabs(kj) == 1.0 && fabs(fabs(ks) - 1.0) <= 10.0 * BAND_EXT_KTOL))
    return SHW_OK;                       /* the grid point itself (or its mirror): its converged value */
  if ((rc = conv_band_at(c, ks, o, tol, band, &fk, &ek, err)) != SHW_OK) return rc;
  if (sgn * fk > sgn * *f) { *f = fk; *e = ek; }
  return SHW_OK;
}

/* The frequency up to which the converged gaps need the roots (o: the
** options of the search, at the truncation of the options, fmax with the
** margin of shw_gaps).  A gap below fgap lies above one of the B bands
** whose minimum on the grid is below fgap, B = the most roots below
** fgap (1 + 1e-3) at a grid point, so bands 1..B+1 are needed: they lie
** below the first F = fgap 1.05^m with B+1 roots below it at every grid
** point (eigenvalue counts only, at the truncation of the options; with the
** corner-exact basis its roots are within ~1e-6 of the converged ones).
** *fneed (out) = 1.02 F, usually far below the margin's 1.5 fgap: the
** highest roots are those that converge slowest.  o->fmax when no F
** below it will do, or with the paper basis (its truncated bands are far
** from its converged ones).  *nneed (out): B+1 (0 with o->fmax). */
#define GAPS_NEED_STEPS 12
static int gaps_conv_need(cellref c, const shw_opts *o, double fgap, double kmin, double kmax, int kpts,
                          double *fneed, int *nneed, char *err)
{
  int j, m, rc = SHW_OK, B = 0, mall = 0, blocks[2], cnt[2];
  *fneed = o->fmax;
  *nneed = 0;
  if (o->basis != SHW_BASIS_EDGE) return SHW_OK;
  for (j = 0; j < kpts && rc == SHW_OK; j++) {  /* B */
    solver s;
    char par[2];
    if ((rc = solver_open(&s, c, kmin + (kmax - kmin) * j / (kpts - 1.0), o, err)) != SHW_OK) break;
    m = total_count(&s, 2.0 * PI * fgap * (1.0 + 1e-3), blocks, cell_blocks(&s, blocks, par), cnt, NULL);
    if (m > B) B = m;
    solver_free(&s);
  }
  for (j = 0; j < kpts && rc == SHW_OK; j++) {  /* the first m with B + 1 roots below F at every K */
    solver s;
    char par[2];
    int nb;
    if ((rc = solver_open(&s, c, kmin + (kmax - kmin) * j / (kpts - 1.0), o, err)) != SHW_OK) break;
    nb = cell_blocks(&s, blocks, par);
    while (mall < GAPS_NEED_STEPS && total_count(&s, 2.0 * PI * fgap * pow(1.05, mall), blocks, nb, cnt, NULL) < B + 1) mall++;
    solver_free(&s);
  }
  if (rc == SHW_OK && mall < GAPS_NEED_STEPS && 1.02 * fgap * pow(1.05, mall) < o->fmax) {
    *fneed = 1.02 * fgap * pow(1.05, mall);
    *nneed = B + 1;
  }
  return rc;
}

/* Whether truncated roots T (known to GAPS_CAND / 4 of the converged ones,
** every K) leave room for a gap above band i below fgap: band i's grid
** maximum below fgap (1 + GAPS_CAND), band i + 1's minimum not below it by
** more than GAPS_CAND, and no S/A crossing (gaps_parity_sep). */
#define GAPS_CAND 1e-4
static int gaps_potential(shw_root *const *T, int kpts, int i, double fgap)
{
  double mx = 0.0, mn = DBL_MAX;
  int j;
  for (j = 0; j < kpts; j++) { mx = fmax(mx, T[j][i - 1].f); mn = fmin(mn, T[j][i].f); }
  return mx < fgap * (1.0 + GAPS_CAND) && mn - mx > -GAPS_CAND * (mn + mx) && !gaps_parity_sep(T, kpts, i, GAPS_CAND);
}

/* The candidates for the converged gaps' edges (gaps_conv_grid): cand[j] = 1
** where, for a gap above band i < nb that T allows (gaps_potential), band
** i's truncated value T[j] is within GAPS_CAND of its grid maximum or band
** i + 1's of its minimum. */
static void gaps_candidates(shw_root *const *T, int kpts, int nb, double fgap, char *cand)
{
  int j, i;
  for (i = 1; i < nb; i++) {
    double mx = 0.0, mn = DBL_MAX;
    if (!gaps_potential(T, kpts, i, fgap)) continue;
    for (j = 0; j < kpts; j++) { mx = fmax(mx, T[j][i - 1].f); mn = fmin(mn, T[j][i].f); }
    for (j = 0; j < kpts; j++)
      if (T[j][i - 1].f >= mx * (1.0 - GAPS_CAND) || T[j][i].f <= mn * (1.0 + GAPS_CAND)) cand[j] = 1;
  }
}

/* The roots of the kpts grid points for gaps_conv_keep.  With need: T[j]
** (nt[j] each), every K's roots at the truncation of the options up to the
** frequency gaps_conv_need finds, and the converged r[j] (n[j] each) only
** at the candidates for the extremes of the needed bands (gaps_candidates,
** NULL elsewhere): with the corner-exact basis the truncated roots lie
** within ~1e-6 of the converged ones, so a band's converged grid extreme
** is among them (checked: a candidate's needed root that moved by more
** than GAPS_CAND / 4 has every K converged).  Without need, with the paper
** basis or no bound: T[j] NULL and every K converged up to oe->fmax, as
** when a converged point lacks a needed band.  need = 2 (the tests): as
** need = 1, but every K converged.  SHW_OK or an error. */
static int gaps_conv_grid(cellref c, const shw_opts *oe, double fmax, double tol, double kmin, double kmax,
                          int kpts, int need, shw_root **T, int *nt, shw_root **r, int *n, char *err)
{
  shw_opts og = *oe;
  char *cand = calloc(kpts, 1);
  int j, b, rc = SHW_OK, nneed = 0, all = 1, pass;
  if (!cand) return fail(err, SHW_ENOMEM, "out of memory");
  for (j = 0; j < kpts; j++) { T[j] = r[j] = NULL; nt[j] = n[j] = 0; }
  if (need) rc = gaps_conv_need(c, oe, fmax, kmin, kmax, kpts, &og.fmax, &nneed, err);
  for (j = 0; j < kpts && rc == SHW_OK && nneed > 0; j++) {
    rc = converged_lev0(c, kmin + (kmax - kmin) * j / (kpts - 1.0), &og, &T[j], &nt[j], err);
    if (rc == SHW_OK && nt[j] < nneed) nneed = 0;      /* a needed band beyond: every K */
  }
  if (rc == SHW_OK && nneed > 0) { all = need == 2; gaps_candidates(T, kpts, nneed, fmax, cand); }
  else for (j = 0; j < kpts; j++) { free(T[j]); T[j] = NULL; }
  for (pass = 0; rc == SHW_OK && pass < 3; pass++) {
    int redo = 0;
    for (j = 0; j < kpts && rc == SHW_OK; j++) {
      if (r[j] || (!all && !cand[j])) continue;
      rc = T[j] ? converged_from(c, kmin + (kmax - kmin) * j / (kpts - 1.0), &og, tol, T[j], nt[j], &r[j], &n[j], err)
                : converged_of(c, kmin + (kmax - kmin) * j / (kpts - 1.0), &og, tol, SHW_CONVERGE_NMAX, &r[j], &n[j],
                               NULL, err);
      if (rc == SHW_OK && n[j] < nneed) redo = 2;        /* a needed band left the frequency */
      for (b = 0; rc == SHW_OK && redo == 0 && !all && b < nneed; b++)
        if (fabs(r[j][b].f - T[j][b].f) > 0.25 * GAPS_CAND * T[j][b].f) redo = 1;
    }
    if (rc != SHW_OK || !redo) break;
    all = 1;                     /* every K; with the margin's frequency when a band left */
    if (redo == 2 && og.fmax != oe->fmax) {
      og.fmax = oe->fmax;
      nneed = 0;
      for (j = 0; j < kpts; j++) { free(r[j]); r[j] = NULL; free(T[j]); T[j] = NULL; }
    }
  }
  free(cand);
  return rc;
}

/* shw_gaps_converged for a cell of either kind (the paper's with the
** pieces of its keep, may be NULL; a general one: shw_gcell_gaps_converged). */
static int gaps_conv_of(cellref c, const shw_opts *o, double kmin, double kmax, int kpts, double tol,
                        shw_gap **gaps, int *ngaps, char *err)
{
  shw_opts oe;
  shw_root **r = NULL, **T = NULL;
  int *n = NULL, *nt = NULL, j, i, nbmin = 1 << 30, rc = SHW_OK, ng = 0, cap = 0;
  shw_gap *G = NULL;
  if (!(c.c || c.g) || !o || !gaps || !ngaps) return fail(err, SHW_EINPUT, "no cell, options or outputs");
  if (kpts < 2 || kpts > 100000) return fail(err, SHW_EINPUT, "kpts must be in [2, 100000]");
  if (!(kmin >= -1.0 && kmax <= 1.0 && kmin < kmax)) return fail(err, SHW_EINPUT, "need -1 <= kmin < kmax <= 1");
  oe = *o;
  oe.fmax = GAPS_FMAX_MARGIN * o->fmax;  /* so that the band above the last gap is whole */
  if (oe.basis == SHW_BASIS_AUTO) oe.basis = SHW_BASIS_EDGE;  /* converged by it: its K searches too */
  r = calloc(kpts, sizeof *r);
  n = calloc(kpts, sizeof *n);
  T = calloc(kpts, sizeof *T);
  nt = calloc(kpts, sizeof *nt);
  if (!r || !n || !T || !nt) { free(r); free(n); free(T); free(nt); return fail(err, SHW_ENOMEM, "out of memory"); }
  rc = gaps_conv_grid(c, &oe, o->fmax, tol, kmin, kmax, kpts, 1, T, nt, r, n, err);
  for (j = 0; j < kpts && rc == SHW_OK; j++) if (r[j] && n[j] < nbmin) nbmin = n[j];
  for (i = 1; rc == SHW_OK && i < nbmin; i++) {  /* gap above band i? */
    double fmaxi = -1.0, fmini = DBL_MAX, lo, hi, elo, ehi;
    for (j = 0; j < kpts; j++) {
      if (!r[j]) continue;
      if (r[j][i - 1].f > fmaxi) fmaxi = r[j][i - 1].f;
      if (r[j][i].f < fmini) fmini = r[j][i].f;
    }
    if (fmaxi >= o->fmax || fmini - fmaxi <= SHW_GAP_MIN * (fmini + fmaxi)) continue;
    if (T[0] ? !gaps_potential(T, kpts, i, o->fmax) : gaps_parity_closed(r, kpts, i)) continue;
    if ((rc = conv_edge(c, &oe, tol, r, kpts, kmin, kmax, i, +1, &lo, &elo, err)) != SHW_OK ||
        (rc = conv_edge(c, &oe, tol, r, kpts, kmin, kmax, i + 1, -1, &hi, &ehi, err)) != SHW_OK)
      break;
    if (hi - lo <= SHW_GAP_MIN * (hi + lo)) continue;
    if (ng == cap) {
      shw_gap *t = realloc(G, sizeof(shw_gap) * (cap ? 2 * cap : 8));
      if (!t) { rc = fail(err, SHW_ENOMEM, "out of memory"); break; }
      G = t;
      cap = cap ? 2 * cap : 8;
    }
    G[ng].lo = lo; G[ng].hi = hi; G[ng].band = i; G[ng].lo_err = elo; G[ng].hi_err = ehi;
    ng++;
  }
  for (j = 0; j < kpts; j++) { free(r[j]); free(T[j]); }
  free(r); free(n); free(T); free(nt);
  if (rc != SHW_OK) { free(G); return rc; }
  *gaps = G;
  *ngaps = ng;
  return SHW_OK;
}

int shw_gaps_converged(const shw_cell *c, const shw_opts *o, double kmin, double kmax, int kpts, double tol,
                       shw_gap **gaps, int *ngaps, char *err)
{
  shw_keep *keep = shw_keep_new();
  int rc = c ? gaps_conv_of(cellref_kept(c, keep), o, kmin, kmax, kpts, tol, gaps, ngaps, err)
             : fail(err, SHW_EINPUT, "no cell, options or outputs");
  shw_keep_free(keep);
  return rc;
}

int shw_gaps_kept(const shw_cell *c, const shw_opts *o, double kmin, double kmax, int kpts, double tol, shw_keep *keep,
                  shw_gap **gaps, int *ngaps, char *err)
{
  if (tol > 0.0) {
    if (!c) return fail(err, SHW_EINPUT, "no cell, options or outputs");
    return gaps_conv_of(cellref_kept(c, keep), o, kmin, kmax, kpts, tol, gaps, ngaps, err);
  }
  return gaps_of(cellref_kept(c, keep), o, kmin, kmax, kpts, gaps, ngaps, err);
}

/* ====================================================================== */
/* Part 12. General cells: any stubs on either face, each of its own      */
/*          material, in the paper's basis (issue 19)                     */
/* ====================================================================== */
/*
** The cell.  The plate -h <= x1 <= h (mu, rho), and stubs j = 1..J: a stub
** of face up occupies h <= x1 <= h + d_j, |x2 - x_j| <= w_j / 2, one of face
** down -h - d_j <= x1 <= -h; each has its own mu_j, rho_j.  The paper's cell
** is J <= 2 with x_j = 0 and mu_j = mu, rho_j = rho.
**
** Fields.  The plate as in Part 2 (Bloch orders g, k2_g = k + 2 pi g / l,
** the entire pair C, S).  In stub j the cosine modes of its own width and
** speed c_j = sqrt(mu_j / rho_j):
**   u_j = sum_n C_jn cos(q_jn s) cos(alpha_jn (x2 - x_j + w_j / 2)),       (G1)
**   alpha_jn = n pi / w_j,   q_jn^2 = omega^2 rho_j / mu_j - alpha_jn^2,
** s the distance from the stub's free end (s = h + d_j - x1 up, h + d_j + x1
** down): traction-free on the end and on the side walls.
**
** Overlaps.  Shifting x2 by x_j moves Part 3's centred integral:
**   M_jng = int_{x_j - w_j/2}^{x_j + w_j/2} e^{i k2_g x2} cos(alpha_jn (x2 - x_j + w_j/2)) dx2
**         = e^{i k2_g x_j} M_n(k2_g, w_j) = e^{i k2_g x_j} i^n m_n(k2_g, w_j),     (G2)
** m real (Part 3).  The phases are what couples mouths at different x_j.
**
** Matching on the mouth of stub j (on face x1 = +-h): the displacement is
** continuous, and so is the traction, mu du/dx1 in the plate = mu_j du/dx1
** in the stub; elsewhere on the face the plate is traction-free.
** Projecting the traction on e^{-i k2_g x2} over the period and the
** displacement on each stub mode (as Part 4, Eqs. 12a-b, 14a-b):
**   l u'_g(+h)  = sum_{j up}   r_j sum_n conj(M_jng) q_jn sin(q_jn d_j) C_jn      (G3a)
**   l u'_g(-h)  = -sum_{j dn}  r_j sum_n conj(M_jng) q_jn sin(q_jn d_j) C_jn     (G3b)
**   N_jn cos(q_jn d_j) C_jn = sum_g M_jng u_g(+-h)                              (G3c)
** with r_j = mu_j / mu and N_jn = (1 + delta_0n) w_j / 2.  Kept as unknowns
** (a_g, b_g, C_jn) this is the matched system; its determinant is entire in
** omega (no tan), and it is real for real k, omega: eliminating C (a real
** diagonal block) leaves a Schur complement (l K - X) R, R real, X the
** Hermitian matrix below -- so det = real factors times det(l K - X).
** Rows and columns are scaled as in Part 4 (traction rows by
** 1 / (l (1/h + kappa_g)), displacement rows by 1 / N_jn).
**
** Reduced system.  Eliminating C_jn from (G3c) into (G3a-b) gives, for each
** face, l u'(+h) = X_up U+ and -l u'(-h) = X_dn U- with
**   X_face,gg' = sum_{j on face} r_j sum_n [q_jn tan(q_jn d_j) / N_jn]
**                m_n(k2_g, w_j) m_n(k2_g', w_j) e^{i (k2_g' - k2_g) x_j},          (G4)
** (the i^n cancel in conj(M_jng) M_jng'), complex Hermitian; with one stub
** per face at x = 0 it is the paper's real Eq. (17).  The strip's face
** stiffness is Part 5's, so the cell's dynamic stiffness is Part 5's H
**   H = [ l pS - (Xu + Xd)/2     -(Xu - Xd)/2     ]
**       [ -(Xu - Xd)/2           l pA - (Xu + Xd)/2 ],                          (G5)
** now complex Hermitian: U^H H U is the Lagrangian per period over mu (each
** stub's energy carries its r_j), and H decreases with omega between poles
** (each term r_j q tan(q d) increases), so Wittrick-Williams holds as
** in Part 5:
**   J(omega) = J0(omega) + s{H(omega)},                                       (G6)
** J0 the clamped counts of the strips (Part 5) and of every stub's modes
** with a clamped base (q_jn d_j = (i + 1/2) pi, with the stub's own speed),
** s{H} the negative eigenvalues of H, by Sylvester's law from a Hermitian
** L D L^H (chm_inertia of complex_lu.c; the embedding [Re -Im; Im Re],
** whose inertia is twice H's, would do too, at eight times the work, but
** its determinant |det H|^2 has lost the sign the polish needs).  Equal
** roots (a glide cell's pairs at k l = pi) are two eigenvalues of H
** crossing zero together: the count rises by two, and Part 6 reports the
** root twice.
**
** Blocks.  When the cell is mirror-symmetric about x1 = 0 (every up stub
** has a down stub of the same x, w, d, mu, rho and vice versa), Xu = Xd and
** H splits into H_S = l pS - X_up, H_A = l pA - X_up: the up face's stubs
** alone, as Part 5 does.  Otherwise the full H.
**
** Convergence.  The series converge as N^(-2 lambda), lambda the corner
** exponent of the bimaterial 270-degree corner at the mouth's ends: u ~
** r^lambda cos(lambda theta) in the stub (quarter plane, free wall at
** theta = 0) and r^lambda cos(lambda (3 pi/2 - theta)) in the plate (half
** plane, free face at theta = 3 pi / 2), displacement and traction
** continuous across the mouth theta = pi / 2:
**   mu_j tan(lambda pi / 2) + mu tan(lambda pi) = 0,                          (G7)
** lambda = 2/3 for mu_j = mu, -> 1 for a soft stub, -> 1/2 for a rigid one.
** The extrapolation of Part 11 fits N^-p with p = 2 lambda, 2, 4 lambda,
** 2 + 2 lambda (4/3, 2, 8/3, 10/3 for the paper's cells) for the smallest
** lambda of the cell (gcell_conv_exps).
**
** The orders at the zone edge.  Orders -N..N are the paper's; at k l = pi
** they map under time reversal (k2 -> -k2: g -> -g - 1) onto -N-1..N-1, not
** onto themselves.  A glide cell's bands stick together in pairs at
** k l = pi because of glide and time reversal together, so with -N..N its
** pairs split by the truncation error (1e-6 relative at N = 40).  At
** K = k l / pi = +1 (-1) a cell that is not mirror-symmetric about x2 = 0
** therefore takes the 2N + 2 orders -N-1..N (-N..N+1), a set time reversal
** keeps: the pairs are then equal to rounding at every N.  A cell with that
** mirror (the paper's) keeps -N..N, so that its roots equal Part 5's.
*/

struct gesolver;  /* Part 12b: the corner-exact formulation of a general cell */
static int gesolver_new(const shw_gcell *c, double k, int na, int nb, double om_max, struct gesolver **out, char *err);
static void gesolver_free(struct gesolver *e);
static void gedge_count(struct gesolver *e, double om, int block, int *count, int *nzero);
static rsy_det gedge_det(struct gesolver *e, double om, int block, int *Jfree);
static int gedge_mode(struct gesolver *e, double om, int block, int N, int ns, cx *a, cx *b, cx *amp, char *err);

struct gsolver {
  shw_gcell c;
  int N, ng, ns;       /* Bloch orders -N..N (ng = 2N + 1), stub modes 0..ns-1 per stub */
  int nst, sym;        /* stubs; mirror-symmetric about x1 = 0 */
  int g0;              /* the first order: k2_q = k + 2 pi (q + g0) / l */
  int half[SHW_GCELL_MAXSTUBS]; /* sym: the up stubs (blocks S, A); else every stub */
  int nhalf;
  int partner[SHW_GCELL_MAXSTUBS]; /* sym: each stub's mirror image */
  double k, cs;        /* Bloch wavenumber [1/m], the plate's shear speed [m/s] */
  double *k2;          /* [ng] */
  double *m;           /* [nst][ns][ng] the real centred overlaps m_n(k2_g, w_j) of (G2) */
  cx *M;               /* [nst][ns][ng] M_jng of (G2) */
  double *Y;           /* [ng*ng] work: one stub's real sum of (G4) */
  double *pf;          /* [3 ng] work: C(h), S(h) of each order and its traction row's scale */
  cx *X, *H, *A;       /* work: X of (G4), H of (G5), the matched system */
  int *piv;
  struct gesolver *edge; /* o->basis == SHW_BASIS_EDGE: Part 12b instead */
};

static void gsolver_free(struct gsolver *g)
{
  if (!g) return;
  free(g->k2); free(g->pf); free(g->m); free(g->M); free(g->Y); free(g->X); free(g->H); free(g->A); free(g->piv);
  gesolver_free(g->edge);
  free(g);
}

/* The stubs a and b are mirror images of each other through x1 = 0. */
static int gcell_mirror(const shw_cstub *a, const shw_cstub *b)
{
  return a->face == -b->face && a->x == b->x && a->w == b->w && a->d == b->d && a->mu == b->mu && a->rho == b->rho;
}

/* 1 if the cell is mirror-symmetric about x1 = 0; partner[j] (out) the
** mirror image of stub j then. */
static int gcell_symmetric(const shw_gcell *c, int *partner)
{
  int i, j;
  for (i = 0; i < c->nstubs; i++) {
    for (j = 0; j < c->nstubs && !gcell_mirror(&c->stubs[i], &c->stubs[j]); j++) ;
    if (j == c->nstubs) return 0;
    if (partner) partner[i] = j;
  }
  return 1;
}

/* 1 if the cell is mirror-symmetric about x2 = 0: each stub has one of
** the same face, w, d, mu, rho at -x. */
static int gcell_x2_symmetric(const shw_gcell *c)
{
  int i, j;
  for (i = 0; i < c->nstubs; i++) {
    const shw_cstub *a = &c->stubs[i];
    for (j = 0; j < c->nstubs; j++) {
      const shw_cstub *b = &c->stubs[j];
      if (a->face == b->face && a->x == -b->x && a->w == b->w && a->d == b->d && a->mu == b->mu && a->rho == b->rho) break;
    }
    if (j == c->nstubs) return 0;
  }
  return 1;
}

/* Order of the matched system of `block`: plate columns and the stubs'. */
static int gcell_udim(const struct gsolver *g, int block)
{
  int nst = block == BLOCK_FULL ? g->nst : g->nhalf;
  return (block == BLOCK_FULL ? 2 : 1) * g->ng + nst * g->ns;
}

/* gsolver_init: the solver s for the general cell c at K = k l / pi, with
** every frequency-independent quantity ((G2)) precomputed; s->f the general cell's formulation and
** s->sym the cell's mirror symmetry.  Returns SHW_OK, SHW_EINPUT, SHW_ENOMEM. */
static void gcell_count(void *ctx, double om, int block, int *count, int *nzero);
static rsy_det gcell_hdet(void *ctx, double om, int block, int *J0);
static clu_det gcell_udet(void *ctx, double om, int block);
static void gsolver_release(void *ctx) { gsolver_free(ctx); }

static int gsolver_init(solver *s, const shw_gcell *c, double K, const shw_opts *o, char *err)
{
  struct gsolver *g;
  int rc, j, n, q, nmax;
  memset(s, 0, sizeof *s);
  if ((rc = shw_gcell_check(c, err)) != SHW_OK) return rc;
  if ((rc = opts_check(o, err)) != SHW_OK) return rc;
  if (!(fabs(K) <= 1.0)) return fail(err, SHW_EINPUT, "K = k l / pi must be in [-1, 1]");
  g = calloc(1, sizeof *g);
  if (!g) return fail(err, SHW_ENOMEM, "out of memory");
  s->f.ctx = g;  /* the general cell's formulation (Book I's hook, Part 3b) */
  s->f.count = gcell_count;
  s->f.det = gcell_hdet;
  s->f.det_free = gcell_udet;
  s->f.mode = NULL;  /* shw_gcell_mode_new fills its own (gmode_fill) */
  s->f.free = gsolver_release;
  g->c = *c;
  g->N = o->N;
  g->ng = 2 * o->N + 1;
  g->g0 = -o->N;
  if (fabs(K) == 1.0 && !gcell_x2_symmetric(c)) {  /* the zone edge: orders time reversal keeps (banner) */
    g->ng = 2 * o->N + 2;
    g->g0 = K > 0 ? -o->N - 1 : -o->N;
  }
  g->ns = (o->Ns < 0 ? o->N : o->Ns) + 1;
  g->nst = c->nstubs;
  g->k = K * PI / c->l;
  g->cs = sqrt(c->mu / c->rho);
  g->sym = gcell_symmetric(c, g->partner);
  for (j = 0; j < g->nst; j++)
    if (!g->sym || c->stubs[j].face == SHW_FACE_UP) g->half[g->nhalf++] = j;
  s->sym = g->sym;
  s->k = g->k;
  s->cs = g->cs;
  s->N = g->N; s->ng = g->ng; s->ns = g->ns;
  nmax = gcell_udim(g, BLOCK_FULL);
  g->k2 = malloc(sizeof(double) * g->ng);
  g->pf = malloc(sizeof(double) * 3 * g->ng);
  g->m = malloc(sizeof(double) * (size_t)(g->nst ? g->nst : 1) * g->ns * g->ng);
  g->M = malloc(sizeof(cx) * (size_t)(g->nst ? g->nst : 1) * g->ns * g->ng);
  g->Y = malloc(sizeof(double) * (size_t)g->ng * g->ng);
  g->X = malloc(sizeof(cx) * (size_t)g->ng * g->ng);
  g->H = malloc(sizeof(cx) * (size_t)4 * g->ng * g->ng);
  g->A = malloc(sizeof(cx) * (size_t)nmax * nmax);
  g->piv = malloc(sizeof(int) * nmax);
  if (!g->k2 || !g->pf || !g->m || !g->M || !g->Y || !g->X || !g->H || !g->A || !g->piv) {
    solver_free(s);
    return fail(err, SHW_ENOMEM, "out of memory for N = %d", o->N);
  }
  if (o->basis == SHW_BASIS_EDGE) {  /* Part 12b replaces (G3)-(G5) */
    int na = o->nedge > 0 ? o->nedge : EDGE_NA_DEFAULT;
    if ((rc = gesolver_new(c, g->k, na, na / 2, 2.0 * PI * o->fmax, &g->edge, err)) != SHW_OK) {
      solver_free(s);
      return rc;
    }
    s->f.det_free = NULL;  /* Part 12b has no pole-free determinant: Part 6 bisects on the count */
  }
  for (q = 0; q < g->ng; q++) g->k2[q] = g->k + 2.0 * PI * (q + g->g0) / c->l;  /* Eq. (2) */
  for (j = 0; j < g->nst; j++) {
    const shw_cstub *st = &c->stubs[j];
    for (q = 0; q < g->ng; q++) {
      double ph = g->k2[q] * st->x;
      cx e = cx_make(cos(ph), sin(ph));  /* e^{i k2 x_j} of (G2) */
      for (n = 0; n < g->ns; n++) {
        size_t at = ((size_t)j * g->ns + n) * g->ng + q;
        cx M0 = overlap_M(g->k2[q], st->w, n);  /* Eq. (13), centred */
        g->m[at] = (n & 1) ? M0.im : M0.re;
        g->M[at] = cx_mul(e, M0);               /* (G2) */
      }
    }
  }
  return SHW_OK;
}


/* X of (G4) for the stubs list[0..nl-1] (those of one face) into g->X at
** k0sq = (omega / c)^2 of the plate; adds their clamped-base counts to *J0. */
static void gcell_X(struct gsolver *g, const int *list, int nl, double om, int *J0)
{
  int i, n, a, b, ng = g->ng;
  for (a = 0; a < ng * ng; a++) g->X[a] = cx_make(0.0, 0.0);
  for (i = 0; i < nl; i++) {
    const shw_cstub *st = &g->c.stubs[list[i]];
    double ks = om * om * st->rho / st->mu, r = st->mu / g->c.mu;  /* (omega / c_j)^2, r_j */
    double *Y = g->Y;
    memset(Y, 0, sizeof(double) * (size_t)ng * ng);
    for (n = 0; n < g->ns; n++) {
      double al = n * PI / st->w, t;
      int nc;
      const double *mn = g->m + ((size_t)list[i] * g->ns + n) * ng;
      stub_terms(ks - al * al, st->d, &t, &nc);  /* q_jn tan(q_jn d_j) of (G4) */
      *J0 += nc;                                  /* (G6): the stub's clamped base */
      t /= stub_norm(n, st->w);
      if (t == 0.0) continue;
      for (a = 0; a < ng; a++) {
        double v = t * mn[a];
        if (v == 0.0) continue;
        for (b = a; b < ng; b++) Y[a * ng + b] += v * mn[b];  /* (G4): the sum over n */
      }
    }
    for (a = 0; a < ng; a++)
      for (b = a; b < ng; b++) {
        double ph = (g->k2[b] - g->k2[a]) * st->x, y = r * Y[a * ng + b];
        cx e = st->x == 0.0 ? cx_make(1.0, 0.0) : cx_make(cos(ph), sin(ph));  /* e^{i (k2_g' - k2_g) x_j} of (G4) */
        g->X[a * ng + b] = cx_add(g->X[a * ng + b], cx_scale(e, y));
      }
  }
  for (a = 0; a < ng; a++)
    for (b = 0; b < a; b++) g->X[a * ng + b] = cx_conj(g->X[b * ng + a]);
}

/* Adds coef * g->X to the ng x ng block of g->H (order n) at (r0, c0). */
static void gcell_addX(struct gsolver *g, int n, int r0, int c0, double coef)
{
  int a, b, ng = g->ng;
  for (a = 0; a < ng; a++)
    for (b = 0; b < ng; b++) {
      cx *h = &g->H[(r0 + a) * n + c0 + b];
      h->re += coef * g->X[a * ng + b].re;
      h->im += coef * g->X[a * ng + b].im;
    }
}

/* H of (G5) for `block` at om into g->H; returns its order, *J0 (out) the
** clamped count of (G6). */
static int gcell_hassemble(struct gsolver *g, double om, int block, int *J0)
{
  const shw_gcell *c = &g->c;
  int ng = g->ng, n = block == BLOCK_FULL ? 2 * ng : ng, q, j, r, t;
  int up[SHW_GCELL_MAXSTUBS], dn[SHW_GCELL_MAXSTUBS], nup = 0, ndn = 0;
  double k0sq = (om / g->cs) * (om / g->cs);
  for (q = 0; q < n * n; q++) g->H[q] = cx_make(0.0, 0.0);
  *J0 = 0;
  for (q = 0; q < ng; q++) {
    double pS, pA;
    int nS, nA;
    strip_terms(k0sq - g->k2[q] * g->k2[q], c->h, &pS, &pA, &nS, &nA);  /* Part 5 */
    if (block == BLOCK_FULL) {
      g->H[q * n + q].re = c->l * pS;              /* (G5) */
      g->H[(ng + q) * n + ng + q].re = c->l * pA;  /* (G5) */
      *J0 += nS + nA;
    } else {
      g->H[q * n + q].re = c->l * (block == BLOCK_S ? pS : pA);
      *J0 += block == BLOCK_S ? nS : nA;
    }
  }
  if (block != BLOCK_FULL) {  /* mirror-symmetric: H_S, H_A = l p - X_up */
    if (g->nhalf > 0) {
      gcell_X(g, g->half, g->nhalf, om, J0);
      gcell_addX(g, n, 0, 0, -1.0);
    }
    return n;
  }
  for (j = 0; j < g->nst; j++) {
    if (c->stubs[j].face == SHW_FACE_UP) up[nup++] = j;
    else dn[ndn++] = j;
  }
  if (nup > 0) {
    gcell_X(g, up, nup, om, J0);
    for (r = 0; r < 2; r++)
      for (t = 0; t < 2; t++) gcell_addX(g, n, r * ng, t * ng, -0.5);  /* (G5): -(Xu + Xd)/2, -(Xu - Xd)/2 */
  }
  if (ndn > 0) {
    gcell_X(g, dn, ndn, om, J0);
    for (r = 0; r < 2; r++)
      for (t = 0; t < 2; t++) gcell_addX(g, n, r * ng, t * ng, r == t ? -0.5 : 0.5);  /* (G5) */
  }
  return n;
}

/* (G6): *count the eigenfrequencies of `block` in (0, om) (and at 0), *nzero
** (may be NULL) the exactly zero pivots at om. */
static void gcell_count(void *ctx, double om, int block, int *count, int *nzero)
{
  struct gsolver *g = ctx;
  int J0, neg = 0, zer = 0, n;
  if (g->edge) { gedge_count(g->edge, om, block, count, nzero); return; }
  n = gcell_hassemble(g, om, block, &J0);
  (void)chm_inertia(n, g->H, &neg, &zer, NULL);
  *count = J0 + neg;  /* (G6) */
  if (nzero) *nzero = zer;
}

/* det H of (G5) at om (real, with the poles of X) and the clamped count J0. */
static rsy_det gcell_hdet(void *ctx, double om, int block, int *J0)
{
  struct gsolver *g = ctx;
  int neg, zer, n;
  rsy_det d;
  if (g->edge) return gedge_det(g->edge, om, block, J0);
  n = gcell_hassemble(g, om, block, J0);
  (void)chm_inertia(n, g->H, &neg, &zer, &d);
  return d;
}

/* The matched system (G3) of `block` at om into g->A (row-major); returns
** its order.  Columns a_g (not in block A), b_g (not in block S), then
** C_jn of each stub of the block; rows the traction (G3a) at +h, (G3b) at
** -h (block FULL only), then (G3c) of each stub of the block. */
static int gcell_uassemble(struct gsolver *g, double om, int block)
{
  const shw_gcell *c = &g->c;
  int ng = g->ng, ns = g->ns, n = gcell_udim(g, block), nplate = block == BLOCK_FULL ? 2 * ng : ng;
  int nst = block == BLOCK_FULL ? g->nst : g->nhalf, q, i, p;
  double k0sq = (om / g->cs) * (om / g->cs);
  cx *A = g->A;
  for (q = 0; q < n * n; q++) A[q] = cx_make(0.0, 0.0);
  for (q = 0; q < ng; q++) {  /* the plate columns of the traction rows */
    double z = k0sq - g->k2[q] * g->k2[q], C, S, zS, kap = z < 0 ? sqrt(-z) : 0.0;
    double rs = 1.0 / (c->l * (1.0 / c->h + kap));  /* the row scale of Part 4 */
    int ca = block == BLOCK_A ? -1 : q, cb = block == BLOCK_FULL ? ng + q : (block == BLOCK_A ? q : -1);
    plate_face(z, c->h, &C, &S, &zS);
    g->pf[3 * q] = C; g->pf[3 * q + 1] = S; g->pf[3 * q + 2] = rs;
    if (ca >= 0) A[q * n + ca] = cx_make(-c->l * zS * rs, 0.0);  /* (G3a): l u'(h) */
    if (cb >= 0) A[q * n + cb] = cx_make(c->l * C * rs, 0.0);
    if (block == BLOCK_FULL) {
      A[(ng + q) * n + ca] = cx_make(c->l * zS * rs, 0.0);       /* (G3b): l u'(-h) */
      A[(ng + q) * n + cb] = cx_make(c->l * C * rs, 0.0);
    }
  }
  for (i = 0; i < nst; i++) {
    int j = block == BLOCK_FULL ? i : g->half[i];
    const shw_cstub *st = &c->stubs[j];
    int up = st->face == SHW_FACE_UP, r0 = (up || block != BLOCK_FULL) ? 0 : ng, col = nplate + i * ns;
    double ks = om * om * st->rho / st->mu, r = st->mu / c->mu;
    for (p = 0; p < ns; p++) {
      double al = p * PI / st->w, val, slope, sn = (up ? -1.0 : 1.0) * r, nn = -1.0 / stub_norm(p, st->w);
      const cx *Mp = g->M + ((size_t)j * ns + p) * ng;
      int rd = nplate + i * ns + p;
      stub_base(ks - al * al, st->d, &val, &slope);
      A[rd * n + col + p] = cx_make(val, 0.0);  /* (G3c): N cos(q d) C / N */
      for (q = 0; q < ng; q++) {
        double C = g->pf[3 * q], S = g->pf[3 * q + 1];
        int ca = block == BLOCK_A ? -1 : q, cb = block == BLOCK_FULL ? ng + q : (block == BLOCK_A ? q : -1);
        cx M = cx_scale(Mp[q], nn);
        A[(r0 + q) * n + col + p] = cx_scale(cx_conj(Mp[q]), sn * slope * g->pf[3 * q + 2]);  /* (G3a), (G3b) */
        if (ca >= 0) A[rd * n + ca] = cx_scale(M, C);                /* (G3c): u(+-h) = a C +- b S */
        if (cb >= 0) A[rd * n + cb] = cx_scale(M, up ? S : -S);
      }
    }
  }
  return n;
}

/* The determinant of the matched system (G3) at om, by complex LU. */
static clu_det gcell_udet(void *ctx, double om, int block)
{
  struct gsolver *g = ctx;
  clu_det d;
  int n = gcell_uassemble(g, om, block);
  (void)clu_factor(n, g->A, g->piv, &d);
  return d;
}

/* lambda of (G7) for the modulus ratio r = mu_j / mu: the root in (0, 1)
** of r tan(lambda pi / 2) + tan(lambda pi) = 0, by bisection on
** r sin(x) cos(2x) + cos(x) sin(2x) (x = lambda pi / 2, both cosines
** multiplied through), which is positive at x -> 0+ and changes sign once
** in (pi/4, pi/2) for every r > 0. */
static double gcell_corner_lambda(double r)
{
  double a = 0.25 * PI, b = 0.5 * PI;
  int it;
  for (it = 0; it < 200 && b - a > 1e-15; it++) {
    double x = 0.5 * (a + b), f = r * sin(x) * cos(2 * x) + cos(x) * sin(2 * x);
    if (f > 0) a = x; else b = x;
  }
  return (a + b) / PI;
}

/* The extrapolation powers of Part 11 for cell g: 2 lambda, 2, 4 lambda,
** 2 + 2 lambda (ascending, parted by at least 0.05 so that the fit stays
** regular) for the smallest lambda of its stubs (G7); the paper's 4/3, 2,
** 8/3, 10/3 when every stub is of the plate's material.  Returns 1 when a
** stub is of another material: the coefficient of N^(-2 lambda) is then
** small against that of N^-2 (lambda = 0.89, 2 lambda = 1.78, for an epoxy
** stub), the two powers are hard to tell apart on the levels, and the
** extrapolation missed FreeFEM by 5 of its own error estimates -- so
** converged_of widens each estimate to half the distance of f_inf from the
** last level (gcell_conv_exps' caller). */
static int gcell_conv_exps(const shw_gcell *g, double *exps)
{
  double lam = 1.0, e[4], t;
  int i, j, same = 1;
  for (i = 0; i < g->nstubs; i++)
    if (g->stubs[i].mu != g->mu) same = 0;
  if (same) { for (i = 0; i < CONV_NEXP; i++) exps[i] = conv_exps[i]; return 0; }
  for (i = 0; i < g->nstubs; i++) {
    double li = gcell_corner_lambda(g->stubs[i].mu / g->mu);
    if (li < lam) lam = li;
  }
  e[0] = 2 * lam; e[1] = 2.0; e[2] = 4 * lam; e[3] = 2 + 2 * lam;
  for (i = 0; i < 4; i++)
    for (j = i + 1; j < 4; j++)
      if (e[j] < e[i]) { t = e[i]; e[i] = e[j]; e[j] = t; }
  for (i = 1; i < 4; i++)  /* equal powers make the fit singular: part them */
    if (e[i] - e[i - 1] < 0.05) e[i] = e[i - 1] + 0.05;
  for (i = 0; i < CONV_NEXP; i++) exps[i] = e[i];
  return 1;
}

/* ---- The public entry points of a general cell (shwave.h) ------------- */

static cellref cellref_general(const shw_gcell *g)
{
  cellref r;
  r.c = NULL; r.g = g; r.open = gsolver_init; r.keep = NULL;
  return r;
}

int shw_gcell_roots(const shw_gcell *c, double K, const shw_opts *o, shw_root **roots, int *nroots, shw_info *info,
                    char *err)
{
  return roots_guided(cellref_general(c), K, o, NULL, 0, 0.0, roots, nroots, info, err);
}

int shw_gcell_count(const shw_gcell *c, double K, const shw_opts *o, double f, int *count, char *err)
{
  return count_of(cellref_general(c), K, o, f, count, err);
}

int shw_gcell_det(const shw_gcell *c, double K, const shw_opts *o, double f, int block, double *mant, double *mant_im,
                  int *exp2, char *err)
{
  return det_of(cellref_general(c), K, o, f, block, mant, mant_im, exp2, err);
}

int shw_gcell_roots_converged(const shw_gcell *c, double K, const shw_opts *o, double tol, int nmax, shw_root **roots,
                              int *nroots, shw_info *info, char *err)
{
  return converged_of(cellref_general(c), K, o, tol, nmax, roots, nroots, info, err);
}

int shw_gcell_band_freq(const shw_gcell *c, double K, const shw_opts *o, int band, double *f, char *parity, char *err)
{
  return band_freq_of(cellref_general(c), K, o, band, f, parity, err);
}

int shw_gcell_gaps(const shw_gcell *c, const shw_opts *o, double kmin, double kmax, int kpts, shw_gap **gaps,
                   int *ngaps, char *err)
{
  return gaps_of(cellref_general(c), o, kmin, kmax, kpts, gaps, ngaps, err);
}

int shw_gcell_gaps_converged(const shw_gcell *c, const shw_opts *o, double kmin, double kmax, int kpts, double tol,
                             shw_gap **gaps, int *ngaps, char *err)
{
  if (!c) return fail(err, SHW_EINPUT, "no cell, options or outputs");
  return gaps_conv_of(cellref_general(c), o, kmin, kmax, kpts, tol, gaps, ngaps, err);
}

int shw_gcell_symmetric(const shw_gcell *c) { return gcell_symmetric(c, NULL); }

/* ---- Mode shapes of a general cell ------------------------------------ */

/* The region of (x1, x2) in the general cell of m: 0 the plate, 1 + j stub
** j, -1 outside the material (x2 taken in the cell). */
static int gmode_region(const shw_mode *m, double x1, double x2)
{
  const shw_gcell *c = m->g;
  int j;
  if (fabs(x1) <= c->h) return 0;
  for (j = 0; j < c->nstubs; j++) {
    const shw_cstub *st = &c->stubs[j];
    double y = st->face == SHW_FACE_UP ? x1 - c->h : -x1 - c->h;
    if (y > 0 && y <= st->d && fabs(x2 - st->x) <= 0.5 * st->w) return 1 + j;
  }
  return -1;
}

/* u at (x1, x2) of a general cell's mode m (phase-normalised); 1 inside the
** material, 0 outside (u = 0). */
static int gmode_eval(const shw_mode *m, double x1, double x2, double *re, double *im)
{
  int reg = gmode_region(m, x1, x2), n;
  cx u = cx_make(0, 0), du;
  if (reg < 0) { *re = *im = 0.0; return 0; }
  if (reg == 0) mode_plate(m, x1, x2, &u, &du);
  else {
    const shw_cstub *st = &m->g->stubs[reg - 1];
    double ks = m->om * m->om * st->rho / st->mu, s = m->g->h + st->d - st->face * x1;  /* (G1): s from the free end */
    for (n = 0; n < m->ns; n++) {
      double al = n * PI / st->w, v, dv, cw = cos(al * (x2 - st->x + 0.5 * st->w));
      stub_profile(ks - al * al, st->d, s, &v, &dv);
      u = cx_add(u, cx_scale(m->Cg[(reg - 1) * m->ns + n], v * cw));  /* (G1) */
    }
  }
  u = cx_mul(u, m->phase);
  *re = u.re;
  *im = u.im;
  return 1;
}

/* gmode_fill: the field of the block's null vector of (G3) at om into m. */
static int gmode_fill(solver *s, shw_mode *m, double om, char *err)
{
  struct gsolver *g = s->f.ctx;
  int n = gcell_uassemble(g, om, m->block), i, it, q, col = 0, ns = g->ns;
  cx *x = malloc(sizeof(cx) * n);
  if (!x) return fail(err, SHW_ENOMEM, "out of memory");
  clu_factor(n, g->A, g->piv, NULL);
  for (i = 0; i < n; i++) {  /* an exactly singular pivot becomes tiny */
    cx *d = &g->A[i * n + i];
    if (d->re == 0.0 && d->im == 0.0) d->re = DBL_EPSILON;
  }
  for (i = 0; i < n; i++) x[i] = cx_make(1.0, 0.0);
  for (it = 0; it < 2; it++) {  /* inverse iteration: two solves */
    double nrm = 0.0;
    clu_solve(n, 1, g->A, g->piv, x);
    for (i = 0; i < n; i++) nrm = fmax(nrm, cx_abs1(x[i]));
    if (!(nrm > 0.0 && nrm <= DBL_MAX)) { free(x); return fail(err, SHW_ENUMERIC, "mode shape: the null vector could not be computed"); }
    for (i = 0; i < n; i++) x[i] = cx_scale(x[i], 1.0 / nrm);
  }
  if (m->block != BLOCK_A) for (q = 0; q < g->ng; q++) m->a[q] = x[col++];
  if (m->block != BLOCK_S) for (q = 0; q < g->ng; q++) m->b[q] = x[col++];
  if (m->block == BLOCK_FULL) {
    for (i = 0; i < g->nst * ns; i++) m->Cg[i] = x[col++];
  } else {
    for (i = 0; i < g->nhalf; i++)
      for (q = 0; q < ns; q++) m->Cg[g->half[i] * ns + q] = x[col + i * ns + q];
    for (i = 0; i < g->nst; i++)  /* the down stubs: their mirror images', times -1 in block A */
      if (g->c.stubs[i].face == SHW_FACE_DOWN)
        for (q = 0; q < ns; q++)
          m->Cg[i * ns + q] = cx_scale(m->Cg[g->partner[i] * ns + q], m->block == BLOCK_A ? -1.0 : 1.0);
  }
  free(x);
  return SHW_OK;
}

/* The sizes of a general cell's corner-exact mode (those of Part 10's edge_mode). */
#define GMODE_EDGE_N 200
#define GMODE_EDGE_NS 120

int shw_gcell_mode_new(const shw_gcell *c, double K, const shw_opts *o, int band, shw_mode **out, char *err)
{
  solver s;
  shw_mode *m;
  int rc, i, blocks[2], nb, i1, i2, edge, N, ng, ns;
  char par[2], p;
  double om, best = 0.0, top = c->h, bot = -c->h;
  cx ubest = cx_make(1, 0);
  if (band < 1) return fail(err, SHW_EINPUT, "band must be >= 1");
  if ((rc = gsolver_init(&s, c, K, o, err)) != SHW_OK) return rc;
  edge = !s.f.det_free;  /* the corner-exact basis: Part 12b's gedge_mode, in Part 10's edge_mode's sizes */
  N = edge ? GMODE_EDGE_N : s.N;
  ng = 2 * N + 1;
  ns = edge ? GMODE_EDGE_NS : s.ns;
  if ((rc = solver_nth_root(&s, band, 2.0 * PI * o->fmax, -1, &om, &p, err)) != SHW_OK) { solver_free(&s); return rc; }
  nb = cell_blocks(&s, blocks, par);
  m = calloc(1, sizeof *m);
  if (!m) { solver_free(&s); return fail(err, SHW_ENOMEM, "out of memory"); }
  m->g = malloc(sizeof *m->g);
  m->k2 = malloc(sizeof(double) * ng);
  m->a = calloc(ng, sizeof(cx)); m->b = calloc(ng, sizeof(cx));
  m->Cg = calloc((size_t)(c->nstubs ? c->nstubs : 1) * ns, sizeof(cx));
  if (!m->g || !m->k2 || !m->a || !m->b || !m->Cg) { shw_mode_free(m); solver_free(&s); return fail(err, SHW_ENOMEM, "out of memory"); }
  *m->g = *c;
  m->eval = gmode_eval;
  m->c.l = c->l; m->c.h = c->h; m->c.mu = c->mu; m->c.rho = c->rho;
  m->k = s.k; m->om = om; m->cs = s.cs; m->N = N; m->ng = ng; m->ns = ns;
  m->parity = p; m->f = om / (2 * PI);
  m->block = blocks[0];
  for (i = 0; i < nb; i++) if (par[i] == p) m->block = blocks[i];
  if (edge) {
    for (i = 0; i < ng; i++) m->k2[i] = s.k + 2.0 * PI * (i - N) / c->l;  /* Eq. (2), orders -N..N */
    rc = gedge_mode(((struct gsolver *)s.f.ctx)->edge, om, m->block, N, ns, m->a, m->b, m->Cg, err);
  } else {
    memcpy(m->k2, ((struct gsolver *)s.f.ctx)->k2, sizeof(double) * ng);
    rc = gmode_fill(&s, m, om, err);
  }
  solver_free(&s);
  if (rc != SHW_OK) { shw_mode_free(m); return rc; }
  for (i = 0; i < c->nstubs; i++) {
    if (c->stubs[i].face == SHW_FACE_UP) top = fmax(top, c->h + c->stubs[i].d);
    else bot = fmin(bot, -c->h - c->stubs[i].d);
  }
  m->phase = cx_make(1, 0);  /* max |u| = 1 on an 81 x 81 grid, real and positive there (as shw_mode_new) */
  for (i1 = 0; i1 < 81; i1++)
    for (i2 = 0; i2 < 81; i2++) {
      double x1 = bot + (top - bot) * i1 / 80.0, x2 = -0.5 * c->l + c->l * i2 / 80.0, re, im;
      if (gmode_eval(m, x1, x2, &re, &im) && hypot(re, im) > best) { best = hypot(re, im); ubest = cx_make(re, im); }
    }
  if (!(best > 0.0)) { shw_mode_free(m); return fail(err, SHW_ENUMERIC, "mode shape vanishes"); }
  m->phase = cx_scale(cx_conj(ubest), 1.0 / (best * best));
  *out = m;
  return SHW_OK;
}

/* ---- The cell file ----------------------------------------------------- */
/*
** CSV, header face,x_center_m,width_m,height_m optionally followed by
** mu_Pa,rho_kg_m3; '#' lines and blank lines are skipped; face is up or
** down; an absent or empty material field is the plate's.
*/
#define GCELL_LINEMAX 1024
/* The ranges of a stub in the file: those of the flags --d, --mu, --rho (Part 18). */
#define GCELL_DMAX 1e3      /* height_m <= 1 km */
#define GCELL_MU_MIN 1.0    /* mu_Pa in [1, 1e13] Pa */
#define GCELL_MU_MAX 1e13
#define GCELL_RHO_MIN 1e-3  /* rho_kg_m3 in [1e-3, 1e6] kg/m^3 */
#define GCELL_RHO_MAX 1e6

/* gcell_parse_row: one data line into *st (material mu, rho, unchecked,
** where both fields are empty or absent); ncol 4 or 6 the header's columns; every
** number read by num_read (no hexadecimal, inf, nan, underflow).  SHW_OK or
** SHW_EINPUT naming the line and field. */
static int gcell_parse_row(char *line, int lineno, int ncol, double mu, double rho, shw_cstub *st, char *err)
{
  static const char *name[6] = {"face", "x_center_m", "width_m", "height_m", "mu_Pa", "rho_kg_m3"};
  const char *p = line, *end;
  double v[6];
  int k, nmat = 0, nr;
  for (k = 0; k < 6; k++) {
    while (*p == ' ' || *p == '\t') p++;
    if (k >= ncol || (k >= 4 && (*p == '\0' || *p == ','))) {  /* absent or empty material: the plate's */
      v[k] = k == 4 ? mu : rho;
    } else if (k == 0) {
      size_t n = strcspn(p, ", \t");
      if (n == 2 && strncmp(p, "up", 2) == 0) st->face = SHW_FACE_UP;
      else if (n == 4 && strncmp(p, "down", 4) == 0) st->face = SHW_FACE_DOWN;
      else return fail(err, SHW_EINPUT, "line %d: face must be up or down", lineno);
      p += n;
    } else {
      if ((nr = num_read(p, &v[k], &end)) != NUM_OK)
        return fail(err, SHW_EINPUT, "line %d: field %d (%s) is %s", lineno, k + 1, name[k], num_why(nr));
      p = end;
      nmat += k >= 4;
    }
    while (*p == ' ' || *p == '\t') p++;
    if (k + 1 < ncol) {
      if (*p == ',') p++;
      else if (k + 1 >= 4 && *p == '\0') ;  /* the material fields may be left off the row */
      else return fail(err, SHW_EINPUT, "line %d: %s", lineno, *p ? "malformed field" : "truncated: fewer fields than the header");
    } else if (k + 1 == ncol && *p != '\0') {
      return fail(err, SHW_EINPUT, "line %d: more fields than the header", lineno);
    }
  }
  st->x = v[1]; st->w = v[2]; st->d = v[3]; st->mu = v[4]; st->rho = v[5];
  if (nmat == 1)
    return fail(err, SHW_EINPUT, "line %d: give both mu_Pa and rho_kg_m3, or leave both empty (the plate's material)", lineno);
  if (!(st->w > 0 && st->w <= DBL_MAX)) return fail(err, SHW_EINPUT, "line %d: width_m must be a finite number > 0 [m]", lineno);
  if (!(st->d > 0 && st->d <= GCELL_DMAX))
    return fail(err, SHW_EINPUT, "line %d: height_m must be a number in (0, %g] [m]", lineno, GCELL_DMAX);
  if (nmat == 0) return SHW_OK;  /* the caller's material (the plate's; Part 13: a mark) */
  if (!(st->mu >= GCELL_MU_MIN && st->mu <= GCELL_MU_MAX))
    return fail(err, SHW_EINPUT, "line %d: mu_Pa must be a number in [%g, %g] [Pa]", lineno, GCELL_MU_MIN, GCELL_MU_MAX);
  if (!(st->rho >= GCELL_RHO_MIN && st->rho <= GCELL_RHO_MAX))
    return fail(err, SHW_EINPUT, "line %d: rho_kg_m3 must be a number in [%g, %g] [kg/m^3]", lineno, GCELL_RHO_MIN, GCELL_RHO_MAX);
  return SHW_OK;
}

static size_t grd_getline(FILE *fp, char *buf, size_t size, int *nul);  /* Part 13 */
static void grd_chomp(char *s);

/* gcell_read_rows: the stubs of a per-face file (any number up to cap)
** into st[] (*n of them; lines[] their line numbers), material mu, rho
** where empty.  Returns SHW_OK or SHW_EINPUT naming the line. */
static int gcell_read_rows(const char *path, double mu, double rho, shw_cstub *st, int *lines, int cap, int *n, char *err)
{
  char line[GCELL_LINEMAX + 2];
  int lineno = 0, ncol = 0, nul, rc = SHW_OK;
  size_t len;
  FILE *fp;
  *n = 0;
  errno = 0;
  if (!(fp = fopen(path, "r")))
    return fail(err, SHW_EINPUT, "cannot open the cell file: %s", errno ? strerror(errno) : "fopen failed");
  while ((len = grd_getline(fp, line, sizeof line, &nul)) > 0) {
    char *t = line;
    lineno++;
    if (nul) { rc = fail(err, SHW_EINPUT, "line %d: a NUL byte (not a text file?)", lineno); break; }
    if (len == GCELL_LINEMAX + 1 && line[len - 1] != '\n') {
      rc = fail(err, SHW_EINPUT, "line %d: longer than %d characters", lineno, GCELL_LINEMAX);
      break;
    }
    grd_chomp(line);
    if (lineno == 1 && (unsigned char)t[0] == 0xEF && (unsigned char)t[1] == 0xBB && (unsigned char)t[2] == 0xBF) t += 3;
    t += strspn(t, " \t");
    if (*t == '#' || *t == '\0') continue;
    if (ncol == 0) {
      if (strcmp(t, "face,x_center_m,width_m,height_m") == 0) ncol = 4;
      else if (strcmp(t, "face,x_center_m,width_m,height_m,mu_Pa,rho_kg_m3") == 0) ncol = 6;
      else { rc = fail(err, SHW_EINPUT, "line %d: the header must be face,x_center_m,width_m,height_m[,mu_Pa,rho_kg_m3]", lineno); break; }
      continue;
    }
    if (*n == cap) { rc = fail(err, SHW_EINPUT, "line %d: more than %d stubs", lineno, cap); break; }
    if ((rc = gcell_parse_row(t, lineno, ncol, mu, rho, &st[*n], err)) != SHW_OK) break;
    if (lines) lines[*n] = lineno;
    (*n)++;
  }
  if (rc == SHW_OK && ferror(fp)) rc = fail(err, SHW_EINPUT, "read error in %s after line %d", path, lineno);
  if (rc == SHW_OK && ncol == 0)
    rc = fail(err, SHW_EINPUT, "line %d: no header face,x_center_m,width_m,height_m[,mu_Pa,rho_kg_m3]", lineno + 1);
  fclose(fp);
  return rc;
}

int shw_gcell_read(const char *path, double l, double h, double mu, double rho, shw_gcell *c, char *err)
{
  int lines[SHW_GCELL_MAXSTUBS], n, rc, i, j;
  memset(c, 0, sizeof *c);
  c->l = l; c->h = h; c->mu = mu; c->rho = rho;
  if ((rc = gcell_read_rows(path, mu, rho, c->stubs, lines, SHW_GCELL_MAXSTUBS, &n, err)) != SHW_OK) return rc;
  c->nstubs = n;
  for (i = 0; i < n; i++) {  /* the file's own words for shw_gcell_check's refusals */
    const shw_cstub *s = &c->stubs[i];
    if (!(s->x - 0.5 * s->w >= -0.5 * l && s->x + 0.5 * s->w <= 0.5 * l))
      return fail(err, SHW_EINPUT, "line %d: the stub [%g, %g] m crosses the cell boundary: it must lie inside [-l/2, l/2] = [%g, %g] m",
                  lines[i], s->x - 0.5 * s->w, s->x + 0.5 * s->w, -0.5 * l, 0.5 * l);
    for (j = 0; j < i; j++) {
      int t = gcell_touch(c, s, &c->stubs[j]);
      if (t == 1)
        return fail(err, SHW_EINPUT, "line %d: the stub overlaps or touches the stub of line %d on the %s face", lines[i],
                    lines[j], s->face == SHW_FACE_UP ? "up" : "down");
      if (t == 2)
        return fail(err, SHW_EINPUT, "line %d: the stub touches the stub of line %d across the cell boundary x = +-l/2 on the "
                    "%s face (one stub in the periodic plate: shift every x_center_m so that no stub reaches +-l/2)",
                    lines[i], lines[j], s->face == SHW_FACE_UP ? "up" : "down");
    }
  }
  return shw_gcell_check(c, err);
}

/* ====================================================================== */
/* Part 12b. Corner-exact general cells: several mouths, each stub of its */
/*           own material (issue 19)                                      */
/* ====================================================================== */
/* This Part carries Part 10's mouth-traction formulation (the corner-exact basis, Part 9's
** functions) for a general cell (shw_gcell): stubs a = 1..nm on either
** face, at x_a, of width w_a, height d_a and material mu_a, rho_a, on the
** plate of mu, rho.  Part 12 calls it through gesolver_new,
** gesolver_free, gedge_count, gedge_det and gedge_mode (the interface
** agreed between the two Parts).
**
** Unknowns.  On mouth a (face s_a = +1 up, -1 down) the plate's outward
** normal derivative g_a (du/dx1 at x1 = h, -du/dx1 at x1 = -h),
**     g_a = sum_i c_ai i^(n_i) psi_i(2 (x2 - x_a) /
** w_a), Part 9's functions with the mouth's own exponents nu (G4-G6 below).
**
** Plate.  Per order, G_face = (1/l) sum_{a on that face} int g_a e^{-i k_g x2}
** = (1/l) sum_a e^{-i k_g x_a} sum_i c_ai f_ai(g), f_ai Part 10's real
** overlap of the centred mouth; u(+h), u(-h) as in Part 10.  Tested on
** mouth a with conj(i^n psi_ai):
**     D_ab += (1/l) sum_g C_ab(g) e^{i k_g (x_a - x_b)} f_a(g) f_b(g)^T,     (G1)
**     C_ab = (P+Q)/2 (a, b on one face), (P-Q)/2 (on opposite faces),
** a complex Hermitian matrix, real on its diagonal blocks (and everywhere
** when every x_a = 0: the paper's cell, where D is Part 10's).
**
** Stub.  Displacement and traction mu du/dx1 = mu_a du_a/dx1 are continuous
** at the mouth: the stub sees the normal derivative (mu / mu_a) g_a, so
**     D_aa += (mu / mu_a) sum_j (-T_j / N_j) s_j s_j^T,                    (G2)
**     T_j = cot(q_j d_a) / q_j,   q_j^2 = omega^2 rho_a / mu_a - (j pi / w_a)^2.
**
** Count.  Per order, (G1) is P/2 v_S v_S^H + Q/2 v_A v_A^H, v_S the mouths'
** phased overlaps and v_A the same times s_a; each term of (G2) is a
** positive multiple of s s^T.  P, Q and -T_j increase with omega between
** their poles (Part 10), so
**     J(omega) = Jfree(omega) - s{D(omega)}                                (G3)
** holds as in Part 10, s{D} by the Hermitian Bunch-Kaufman inertia
** (chm_inertia), Jfree the poles of P, Q (orders |gamma| <= G1) and of each
** stub's -T_j (j <= J1_a, its own q_j).  At omega -> 0+ the nm stubs'
** uniform poles and (at k = 0) the plate's lie in the nm-dimensional span of
** the mouths' n = 0 functions: (G3) counts the rigid translation, as Part 10.
** A term near its pole borders D, as in Part 10 (gedge_plate_border,
** gedge_stub_border: a root on a pole stays an ordinary zero).
**
** The bimaterial corner.  Near a corner of mouth a (polar r, theta about it;
** theta = 0 on the free plate face, the plate 0 < theta < pi, the stub
** pi < theta < 3 pi / 2, its free side wall at 3 pi / 2), u = r^lambda
** Theta(theta) with Theta'' + lambda^2 Theta = 0 and Theta' = 0 on both free
** faces: Theta = A cos(lambda theta) (plate), B cos(lambda (3 pi/2 - theta))
** (stub).  Continuity of u and of mu (1/r) du/dtheta at theta = pi,
**     A cos(lambda pi) = B cos(lambda pi / 2),
**     -mu A sin(lambda pi) = mu_a B sin(lambda pi / 2),
** has a solution where mu_a cos(lambda pi) sin(lambda pi/2) + mu sin(lambda pi)
** cos(lambda pi/2) = 0 (bisected in test_gcell_edge.c), i.e.
**     mu tan(lambda pi) + mu_a tan(lambda pi / 2) = 0.                     (G4)
** With t = tan(lambda pi / 2), tan(lambda pi) = 2t / (1 - t^2): t = 0
** (lambda = 0, 2, ...: smooth) or
**     t^2 = 1 + 2 mu / mu_a,   lambda_1 = (2/pi) atan sqrt(1 + 2 mu / mu_a),
**     lambda_2 = 2 - lambda_1,                                            (G5)
** and (G4) has period 2 in lambda.  mu_a = mu: 2/3 and 4/3; a rigid stub
** (mu_a -> inf): 1/2 and 3/2 (a crack tip); a vanishing one (mu_a -> 0): 1
** and 1 (a straight free face).  The traction across the mouth goes as
** r^(lambda - 1) = (1 - t^2)^(nu - 1/2) with nu = lambda - 1/2:
**     nu_1 = lambda_1 - 1/2 in (0, 1/2),   nu_2 = 3/2 - lambda_1 = 1 - nu_1, 
** (G6) Part 10's 1/6 and 5/6 for mu_a = mu.  The weights times polynomials hold
** the terms r^(lambda_1 - 1 + m) and r^(lambda_2 - 1 + m), among them the
** corner's next exponents lambda + 2 and the wave equation's k^2 r^(lambda+2).
**
** The far series with phases.  Beyond G1 the coupling (G1) of one face is
** 1/kappa and that of opposite faces e^(-2 kappa h)-small (EDGE_DEEP), so
** only same-face pairs (a, b) have a far part, with Delta = x_a - x_b:
**     T_p^ab = (1/l) sum_{|gamma| > G1} e^{i k_g Delta} f_a f_b^T |k_g|^(-2p-1),
** summed directly up to G2 and beyond by the product of two Hankel
** expansions (Part 9) of the different arguments z_a = |k| w_a/2, z_b = |k| w_b/2:
**     J_m(z_a) J_m'(z_b) = (1/(pi sqrt(z_a z_b))) Re(e^{i|k| s+} X + e^{i|k| s-} Y),    (G7)
**     s+- = (w_a +- w_b)/2,  X = e^{-i(m+m'+1) pi/2} A_m(z_a) A_m'(z_b),
**     Y = e^{-i(m-m') pi/2} A_m(z_a) conj A_m'(z_b),   A_m = sum_k i^k a_k(m) z^-k,
** each a power series in 1/|k|.  With e^{i k Delta}, the orders gamma > G2
** (|k| = k) and gamma < -G2 (|k| = -k, sgn(k)^(n + n')) give, for Z = X or Y,
**     sum_{gamma > G2}  e^{i k Delta} Re(Z e^{i|k| s}) |k|^-s' = [Z L+(Delta + s) + conj Z L+(Delta - s)] / 2,
**     sum_{gamma < -G2} ...                                     = [Z L-(Delta - s) + conj Z L-(Delta + s)] / 2,   (G8)
**     L+-(theta) = (l/2pi)^s' e^{i k theta} E^(+-(G2 + 1)) sum_{m >= 0} E^(+-m) (m + G2 + 1 +- a)^-s',
** E = e^{2 pi i theta / l}, a = k l / (2 pi): Lerch sums (edge_lerch) at the
** four distances theta = Delta +- s+- between the two mouths' corners, Hurwitz
** zeta sums where E = 1 (a mouth with itself; w = l).  Part 10's sums are
** the case a = b.  The stub series are Part 10's with each mouth's nu.
*/

#define GEDGE_COUNT_MAX 1000000000L /* a count saturates here: above SHW_MAXROOTS, below INT_MAX */

/* One mouth (stub) of a general cell. */
typedef struct gedge_mouth {
  int face;          /* SHW_FACE_UP or SHW_FACE_DOWN */
  int partner;       /* its mirror image on the other face (a mirror-symmetric cell), or -1 */
  int twin;          /* the first mouth of the same w, d, mu_a, rho_a (itself if none): the same
                        matrices, computed once */
  double x, w, d;    /* centre, width and height [m] */
  double rmu;        /* mu / mu_a: the stub's normal derivative per unit g, (G2) */
  double slow2;      /* rho_a / mu_a [s^2/m^2]: omega^2 slow2 = the stub's (omega/c)^2 */
  double lam;        /* the first corner exponent lambda_1, (G5) */
  int nf;            /* functions: na of nu_1 (degrees 0..na-1), then nb of nu_2 */
  double nu[EDGE_NF_MAX], cn[EDGE_NF_MAX];
  int deg[EDGE_NF_MAX];
  int J1;            /* stub modes j <= J1 summed exactly at each frequency */
  int nr;            /* independent combinations kept (gedge_reduce) */
  double *fp;        /* [(2 G1 + 1) nr] f_i(gamma) of the centred mouth, row gamma + G1 */
  double *sp;        /* [(J1 + 1) nr] s_i(j), row j */
  double *Ts;        /* [EDGE_P nr nr] the far stub sums */
  double *B;         /* [nf nr] the kept combinations (columns) */
  double *cph, *sph; /* [2 G1 + 1] cos(k_g x), sin(k_g x) */
} gedge_mouth;

typedef struct gesolver {
  shw_gcell c;
  double k, cs;      /* Bloch wavenumber [1/m], the plate's shear speed [m/s] */
  int na, nb, nm;    /* functions per mouth of nu_1, nu_2; mouths */
  int G1;            /* orders |gamma| <= G1 summed exactly at each frequency */
  double *kg;        /* [2 G1 + 1] k_g */
  gedge_mouth m[SHW_GCELL_MAXSTUBS];
  cx *Tu[SHW_GCELL_MAXSTUBS * SHW_GCELL_MAXSTUBS]; /* [EDGE_P nr_a nr_b] far plate sums of the
                                                       same-face pair a <= b at a nm + b, else NULL */
  int psrc[SHW_GCELL_MAXSTUBS * SHW_GCELL_MAXSTUBS]; /* the first pair of the same twins and x_a - x_b */
  int sym;           /* mirror-symmetric about x1 = 0: every mouth has a partner */
  cx *D;             /* work: [(nm nf + EDGE_NBORDER)^2], D or its bordered M (gedge_assemble) */
  int nbord;         /* the terms the last assembly moved into the border (Part 10's edge_assemble) */
  cx *bv;            /* [EDGE_NBORDER nm nf] their scaled vectors sqrt(c0) v */
  double bd[EDGE_NBORDER];  /* and diagonal entries -c0 / c */
} gesolver;

/* (G5): lambda_1 of a stub of modulus mu_ratio * mu on the plate (mu_ratio > 0). */
static double gedge_lambda(double mu_ratio)
{
  return 2.0 / PI * atan(sqrt(1.0 + 2.0 / mu_ratio));  /* (G5) */
}

static void gesolver_free(gesolver *e)
{
  int a;
  if (!e) return;
  for (a = 0; a < SHW_GCELL_MAXSTUBS; a++) {
    gedge_mouth *mo = &e->m[a];
    free(mo->fp); free(mo->sp); free(mo->Ts); free(mo->B); free(mo->cph); free(mo->sph);
  }
  for (a = 0; a < SHW_GCELL_MAXSTUBS * SHW_GCELL_MAXSTUBS; a++) free(e->Tu[a]);
  free(e->kg); free(e->D); free(e->bv);
  free(e);
}

/* The values c_n u_n(|z|) of a mouth's functions at z into val[nf]. */
static void gedge_values(const gedge_mouth *mo, int na, double z, double *val)
{
  double ua[EDGE_NMAX + 1], ub[EDGE_NMAX + 1];
  int i;
  edge_u(mo->nu[0], na - 1, fabs(z), ua);
  if (mo->nf > na) edge_u(mo->nu[na], mo->nf - na - 1, fabs(z), ub);
  for (i = 0; i < mo->nf; i++) val[i] = mo->cn[i] * (i < na ? ua[i] : ub[i - na]);
}

/* f_i(gamma) of the centred mouth at k_g into f[nf] (Part 10's edge_plate_row with the mouth's nu). */
static void gedge_plate_row(const gedge_mouth *mo, int na, double kg, double *f)
{
  cx Fa[EDGE_NMAX + 1], Fb[EDGE_NMAX + 1];
  int i;
  edge_F(mo->nu[0], na - 1, 0.5 * kg * mo->w, Fa);
  if (mo->nf > na) edge_F(mo->nu[na], mo->nf - na - 1, 0.5 * kg * mo->w, Fb);
  for (i = 0; i < mo->nf; i++) {
    cx F = i < na ? Fa[i] : Fb[i - na];
    int n = mo->deg[i];
    double v = (n & 3) == 0 ? F.re : (n & 3) == 1 ? -F.im : (n & 3) == 2 ? -F.re : F.im;  /* Re(i^n F) */
    f[i] = 0.5 * mo->w * v;
  }
}

/* s_i(j) of the mouth into s[nf] (Part 10's edge_stub_row with the mouth's nu). */
static void gedge_stub_row(const gedge_mouth *mo, int na, int j, double *s)
{
  int i;
  gedge_values(mo, na, 0.5 * j * PI, s);
  for (i = 0; i < mo->nf; i++) s[i] *= ((j - mo->deg[i]) & 1) ? 0.0 : 0.5 * mo->w;
}

/* out[r] = sum_i B[i][r] in[i]: a row of overlaps on the kept combinations. */
static void gedge_project(const gedge_mouth *mo, const double *in, double *out)
{
  int i, r;
  for (r = 0; r < mo->nr; r++) {
    double acc = 0.0;
    for (i = 0; i < mo->nf; i++) acc += mo->B[i * mo->nr + r] * in[i];
    out[r] = acc;
  }
}

/* The coefficients of (G7) in powers kh^-q, kh = |k| l / (2 pi), of orders
** m1, m2 with r1 = l / (pi w_a), r2 = l / (pi w_b) (z_a = kh / r1): X[q], Y[q]. */
static void gedge_hankel2(double m1, double m2, double r1, double r2, int nq, cx *X, cx *Y)
{
  double c1[EDGE_QMAX], c2[EDGE_QMAX], py = -0.5 * PI * (m1 - m2);
  int q, k;
  c1[0] = c2[0] = 1.0;
  for (k = 1; k < nq; k++) {
    c1[k] = c1[k - 1] * (4.0 * m1 * m1 - (2.0 * k - 1.0) * (2.0 * k - 1.0)) / (8.0 * k) * r1;
    c2[k] = c2[k - 1] * (4.0 * m2 * m2 - (2.0 * k - 1.0) * (2.0 * k - 1.0)) / (8.0 * k) * r2;
  }
  for (q = 0; q < nq; q++) {
    double sx = 0.0, yr = 0.0, yi = 0.0, th = -0.5 * PI * (m1 + m2 + 1.0) + 0.5 * PI * q;
    for (k = 0; k <= q; k++) {
      int e = ((2 * k - q) % 4 + 4) % 4;  /* i^(k - (q - k)) */
      double t = c1[k] * c2[q - k];
      sx += t;
      if (e == 0) yr += t; else if (e == 1) yi += t; else if (e == 2) yr -= t; else yi -= t;
    }
    X[q] = cx_make(sx * cos(th), sx * sin(th));                          /* (G7): e^{-i(m+m'+1)pi/2} i^q */
    Y[q] = cx_make(cos(py) * yr - sin(py) * yi, cos(py) * yi + sin(py) * yr); /* (G7): e^{-i(m-m')pi/2} */
  }
}

/* The far plate sums of the same-face pair (a, b) beyond order G2, (G8),
** added into Tu (nf_a x nf_b; only j >= i when a == b). */
static void gedge_plate_far(gesolver *e, int a, int b, int G2, int nq)
{
  enum { NM = EDGE_QMAX + 2 * EDGE_P };
  const gedge_mouth *ma = &e->m[a], *mb = &e->m[b];
  const double l = e->c.l, ak = e->k * l / (2.0 * PI), Dl = ma->x - mb->x;
  const double sig[2] = {0.5 * (ma->w + mb->w), 0.5 * (ma->w - mb->w)};
  const double ra = l / (PI * ma->w), rb = l / (PI * mb->w);
  int na = e->na, ch, pm, cls, m, i, j, p, q, nfa = ma->nf, nfb = mb->nf;
  double nus[4], pl[EDGE_P];
  cx Lp[2][2][4][NM], Lm[2][2][4][NM];  /* [channel][theta = Delta +- s][class][m] (37 kB) */
  cx *T = e->Tu[a * e->nm + b];
  for (cls = 0; cls < 4; cls++) nus[cls] = ma->nu[(cls >> 1) ? na : 0] + mb->nu[(cls & 1) ? na : 0];
  for (p = 0; p < EDGE_P; p++) pl[p] = pow(l / (2.0 * PI), 2.0 * p + 1.0);
  for (ch = 0; ch < 2; ch++)
    for (pm = 0; pm < 2; pm++) {
      double th = Dl + (pm ? -sig[ch] : sig[ch]), fr = th / l, arg = 2.0 * PI * (fr - floor(fr + 0.5));
      double nE = fmod((G2 + 1.0) * fr, 1.0), dist = fabs(arg);
      int periodic = dist < 1e-9;
      cx E = cx_make(cos(arg), sin(arg)), EN = cx_make(cos(2.0 * PI * nE), sin(2.0 * PI * nE));
      cx ekt = cx_make(cos(e->k * th), sin(e->k * th)), bl[EDGE_LERCH_R];
      if (!periodic) edge_lerch_coef(E, bl);
      for (cls = 0; cls < 4; cls++)
        for (m = 0; m < nq + 2 * EDGE_P; m++) {
          double s = 2.0 + nus[cls] + m;
          if (periodic) {
            Lp[ch][pm][cls][m] = cx_scale(ekt, edge_hurwitz(s, G2 + 1.0 + ak));
            Lm[ch][pm][cls][m] = cx_scale(ekt, edge_hurwitz(s, G2 + 1.0 - ak));
          } else {
            Lp[ch][pm][cls][m] = cx_mul(ekt, cx_mul(EN, edge_lerch(bl, s, G2 + 1.0 + ak)));            /* (G8): L+ */
            Lm[ch][pm][cls][m] = cx_mul(ekt, cx_conj(cx_mul(EN, edge_lerch(bl, s, G2 + 1.0 - ak))));  /* (G8): L- */
          }
        }
    }
  for (ch = 0; ch < 2; ch++)  /* in place: Lp[ch][0] + sg Lm[ch][1] and Lp[ch][1] + sg Lm[ch][0], sg = +-1 */
    for (cls = 0; cls < 4; cls++)
      for (m = 0; m < nq + 2 * EDGE_P; m++) {
        cx p0 = Lp[ch][0][cls][m], p1 = Lp[ch][1][cls][m], m0 = Lm[ch][0][cls][m], m1 = Lm[ch][1][cls][m];
        Lp[ch][0][cls][m] = cx_add(p0, m1);                /* Z,      sg = +1 */
        Lp[ch][1][cls][m] = cx_add(p1, m0);                /* conj Z, sg = +1 */
        Lm[ch][0][cls][m] = cx_add(p0, cx_scale(m1, -1.0)); /* Z,      sg = -1 */
        Lm[ch][1][cls][m] = cx_add(p1, cx_scale(m0, -1.0)); /* conj Z, sg = -1 */
      }
  for (i = 0; i < nfa; i++)
    for (j = (a == b ? i : 0); j < nfb; j++) {
      double mu1 = ma->deg[i] + ma->nu[i], mu2 = mb->deg[j] + mb->nu[j];
      cx(*S)[2][4][NM] = ((ma->deg[i] + mb->deg[j]) & 1) ? Lm : Lp;  /* by sgn(k)^(n + n') */
      double pre = 0.25 * ma->w * mb->w * ma->cn[i] * mb->cn[j] / (PI * l) * pow(PI * ma->w / l, -ma->nu[i] - 0.5) *
                   pow(PI * mb->w / l, -mb->nu[j] - 0.5);
      cx X[EDGE_QMAX], Y[EDGE_QMAX];
      cls = 2 * (i >= na) + (j >= na);
      gedge_hankel2(mu1, mu2, ra, rb, nq, X, Y);
      for (p = 0; p < EDGE_P; p++) {
        cx tot = cx_make(0.0, 0.0);
        for (q = 0; q < nq; q++)
          for (ch = 0; ch < 2; ch++) {  /* (G8): Z L+(D+s) + conj Z L+(D-s) + sg (Z L-(D-s) + conj Z L-(D+s)) */
            cx Z = ch ? Y[q] : X[q], Zc = cx_conj(Z);
            tot = cx_add(tot, cx_add(cx_mul(Z, S[ch][0][cls][q + 2 * p]), cx_mul(Zc, S[ch][1][cls][q + 2 * p])));
          }
        tot = cx_scale(tot, 0.5 * pre * pl[p]);
        T[((size_t)p * nfa + i) * nfb + j] = cx_add(T[((size_t)p * nfa + i) * nfb + j], tot);
      }
    }
}

/* The far stub sums of a mouth beyond mode J2 into its Ts (only j >=
** i): Part 10's edge_stub_far with the mouth's own nu. */
static void gedge_stub_far(gedge_mouth *mo, int na, int J2, int nq)
{
  enum { NM = EDGE_QMAX + 2 * EDGE_P };
  const double w = mo->w;
  int nf = mo->nf, i, j, p, q, cls, par, m;
  double Z[2][4][NM], nus[4], pa[EDGE_P];
  for (cls = 0; cls < 4; cls++) nus[cls] = mo->nu[(cls >> 1) ? na : 0] + mo->nu[(cls & 1) ? na : 0];
  for (par = 0; par < 2; par++)
    for (cls = 0; cls < 4; cls++)
      for (m = 0; m < nq + 2 * EDGE_P; m++) {
        double s = 2.0 + nus[cls] + m;
        int r0 = (J2 + 1 - par + 1) / 2;  /* the first r with par + 2r > J2 */
        Z[par][cls][m] = pow(2.0, -s) * edge_hurwitz(s, r0 + 0.5 * par);
      }
  for (p = 0; p < EDGE_P; p++) pa[p] = pow(PI / w, -2.0 * p - 1.0);
  for (i = 0; i < nf; i++)
    for (j = i; j < nf; j++) {
      double mu1 = mo->deg[i] + mo->nu[i], mu2 = mo->deg[j] + mo->nu[j], non[EDGE_QMAX];
      int j0 = mo->deg[i] & 1;
      cx osc[EDGE_QMAX];
      if (((mo->deg[i] - mo->deg[j]) & 1) != 0) continue;  /* no mode overlaps both */
      cls = 2 * (i >= na) + (j >= na);
      edge_hankel_product(mu1, mu2, nq, non, osc);
      for (p = 0; p < EDGE_P; p++) {
        double tot = 0.0;
        for (q = 0; q < nq; q++) {
          double v = non[q] + (j0 ? -osc[q].re : osc[q].re);
          tot += v * pow(0.5 * PI, -(1.0 + q + nus[cls])) * Z[j0][cls][q + 2 * p];
        }
        mo->Ts[(p * nf + i) * nf + j] += 0.5 * w * mo->cn[i] * mo->cn[j] / PI * pa[p] * tot;
      }
    }
}

/* gedge_reduce: Part 10's edge_reduce for mouth a (the Gram matrix of its
** own far plate sum and near orders); rewrites fp, sp, Ts with stride nr
** and sets B.  The pair sums Tu are transformed afterwards (gedge_reduce_pairs). */
static int gedge_reduce(gesolver *e, int a, char *err)
{
  gedge_mouth *mo = &e->m[a];
  int nf = mo->nf, nr = 0, i, j, r, t, p, nrow;
  double *M = malloc(sizeof(double) * nf * nf), *V = malloc(sizeof(double) * nf * nf);
  double *B = malloc(sizeof(double) * nf * nf), lam[EDGE_NF_MAX], sc[EDGE_NF_MAX], lmax = 0.0;
  double *fp = NULL, *sp = NULL, *Ts = NULL;
  const cx *T0 = e->Tu[a * e->nm + a];
  if (!M || !V || !B) goto oom;
  for (i = 0; i < nf; i++)
    for (j = 0; j < nf; j++) M[i * nf + j] = T0[i * nf + j].re;
  for (t = 0; t <= 2 * e->G1; t++) {
    const double *f = mo->fp + t * nf;
    double wt = 1.0 / (e->c.l * hypot(e->kg[t], PI / e->c.l));
    for (i = 0; i < nf; i++)
      for (j = 0; j < nf; j++) M[i * nf + j] += wt * f[i] * f[j];
  }
  for (i = 0; i < nf; i++) sc[i] = 1.0 / sqrt(M[i * nf + i]);
  for (i = 0; i < nf; i++)
    for (j = 0; j < nf; j++) M[i * nf + j] *= sc[i] * sc[j];
  edge_jacobi(nf, M, lam, V);
  for (i = 0; i < nf; i++) lmax = fmax(lmax, lam[i]);
  for (r = 0; r < nf; r++)
    if (lam[r] > EDGE_DEP * lmax) {
      for (i = 0; i < nf; i++) B[i * nf + nr] = sc[i] * V[i * nf + r] / sqrt(lam[r]);
      nr++;
    }
  fp = calloc((size_t)(2 * e->G1 + 1) * nr, sizeof(double));
  sp = calloc((size_t)(mo->J1 + 1) * nr, sizeof(double));
  Ts = calloc((size_t)EDGE_P * nr * nr, sizeof(double));
  if (!fp || !sp || !Ts) goto oom;
  for (t = 0; t < 2; t++) {
    const double *src = t ? mo->sp : mo->fp;
    double *dst = t ? sp : fp;
    nrow = t ? mo->J1 + 1 : 2 * e->G1 + 1;
    for (j = 0; j < nrow; j++)
      for (r = 0; r < nr; r++) {
        double acc = 0.0;
        for (i = 0; i < nf; i++) acc += B[i * nf + r] * src[j * nf + i];
        dst[j * nr + r] = acc;
      }
  }
  for (p = 0; p < EDGE_P; p++) {
    const double *T = mo->Ts + (size_t)p * nf * nf;
    double *dst = Ts + (size_t)p * nr * nr;
    for (i = 0; i < nf; i++)
      for (r = 0; r < nr; r++) {
        double acc = 0.0;
        for (j = 0; j < nf; j++) acc += T[i * nf + j] * B[j * nf + r];
        M[i * nf + r] = acc;
      }
    for (r = 0; r < nr; r++)
      for (j = 0; j < nr; j++) {
        double acc = 0.0;
        for (i = 0; i < nf; i++) acc += B[i * nf + r] * M[i * nf + j];
        dst[r * nr + j] = acc;
      }
  }
  free(mo->fp); free(mo->sp); free(mo->Ts);
  mo->fp = fp; mo->sp = sp; mo->Ts = Ts; mo->nr = nr;
  for (i = 0; i < nf; i++)
    for (r = 0; r < nr; r++) B[i * nr + r] = B[i * nf + r];
  mo->B = B;
  free(M); free(V);
  return SHW_OK;
oom:
  free(M); free(V); free(B); free(fp); free(sp); free(Ts);
  return fail(err, SHW_ENOMEM, "out of memory");
}

/* T' = B_a^T T B_b for every pair sum (after gedge_reduce of every mouth). */
static int gedge_reduce_pairs(gesolver *e, char *err)
{
  int a, b, p, i, j, r, s;
  for (a = 0; a < e->nm; a++)
    for (b = a; b < e->nm; b++) {
      const gedge_mouth *ma = &e->m[a], *mb = &e->m[b];
      cx *T = e->Tu[a * e->nm + b], *R, *M;
      if (!T || e->psrc[a * e->nm + b] != a * e->nm + b) continue;
      R = calloc((size_t)EDGE_P * ma->nr * mb->nr, sizeof(cx));
      M = malloc(sizeof(cx) * (size_t)ma->nf * mb->nr);
      if (!R || !M) { free(R); free(M); return fail(err, SHW_ENOMEM, "out of memory"); }
      for (p = 0; p < EDGE_P; p++) {
        const cx *Tp = T + (size_t)p * ma->nf * mb->nf;
        cx *Rp = R + (size_t)p * ma->nr * mb->nr;
        for (i = 0; i < ma->nf; i++)      /* M = T B_b */
          for (s = 0; s < mb->nr; s++) {
            cx acc = cx_make(0.0, 0.0);
            for (j = 0; j < mb->nf; j++) acc = cx_add(acc, cx_scale(Tp[i * mb->nf + j], mb->B[j * mb->nr + s]));
            M[i * mb->nr + s] = acc;
          }
        for (r = 0; r < ma->nr; r++)      /* R = B_a^T M */
          for (s = 0; s < mb->nr; s++) {
            cx acc = cx_make(0.0, 0.0);
            for (i = 0; i < ma->nf; i++) acc = cx_add(acc, cx_scale(M[i * mb->nr + s], ma->B[i * ma->nr + r]));
            Rp[r * mb->nr + s] = acc;
          }
      }
      free(M);
      free(T);
      e->Tu[a * e->nm + b] = R;
    }
  for (a = 0; a < e->nm; a++)          /* the copies */
    for (b = a; b < e->nm; b++) {
      int src = e->psrc[a * e->nm + b];
      if (e->Tu[a * e->nm + b] && src != a * e->nm + b)
        memcpy(e->Tu[a * e->nm + b], e->Tu[src], sizeof(cx) * (size_t)EDGE_P * e->m[a].nr * e->m[b].nr);
    }
  return SHW_OK;
}

/* A twin's reduced rows, stub sums and combinations: copies of its first
** mouth's (after gedge_reduce of the first ones). */
static int gedge_copy_twins(gesolver *e, char *err)
{
  int a;
  for (a = 0; a < e->nm; a++) {
    gedge_mouth *mo = &e->m[a];
    const gedge_mouth *src = &e->m[mo->twin];
    size_t nfp = (size_t)(2 * e->G1 + 1) * src->nr, nsp = (size_t)(src->J1 + 1) * src->nr;
    size_t nts = (size_t)EDGE_P * src->nr * src->nr, nb = (size_t)src->nf * src->nr;
    if (mo->twin == a) continue;
    free(mo->fp); free(mo->sp); free(mo->Ts);
    mo->fp = malloc(sizeof(double) * nfp);
    mo->sp = malloc(sizeof(double) * nsp);
    mo->Ts = malloc(sizeof(double) * nts);
    mo->B = malloc(sizeof(double) * nb);
    if (!mo->fp || !mo->sp || !mo->Ts || !mo->B) return fail(err, SHW_ENOMEM, "out of memory");
    memcpy(mo->fp, src->fp, sizeof(double) * nfp);
    memcpy(mo->sp, src->sp, sizeof(double) * nsp);
    memcpy(mo->Ts, src->Ts, sizeof(double) * nts);
    memcpy(mo->B, src->B, sizeof(double) * nb);
    mo->nr = src->nr;
  }
  return SHW_OK;
}

/* The corner distances' part of G2 for the same-face pair (a, b): the
** first order at which every Lerch sum of (G8) converges (x |arg E| >=
** EDGE_LERCH_X), or -1 (with *near the corners' distance modulo l [m])
** when that order is beyond EDGE_GMAX: two corners closer than
** EDGE_LERCH_X / EDGE_GMAX / (2 pi) l (1.2e-4 l) without coinciding. */
static int gedge_G2_pair(const gesolver *e, int a, int b, double *near)
{
  const gedge_mouth *ma = &e->m[a], *mb = &e->m[b];
  double sig[2] = {0.5 * (ma->w + mb->w), 0.5 * (ma->w - mb->w)};
  int ch, pm, G2 = 0;
  for (ch = 0; ch < 2; ch++)
    for (pm = 0; pm < 2; pm++) {
      double th = ma->x - mb->x + (pm ? -sig[ch] : sig[ch]), fr = th / e->c.l;
      double dist = fabs(2.0 * PI * (fr - floor(fr + 0.5))), need = dist >= 1e-9 ? EDGE_LERCH_X / dist : 0.0;
      if (need > EDGE_GMAX) { *near = dist * e->c.l / (2.0 * PI); return -1; }
      if (edge_first(need, 1.0) > G2) G2 = edge_first(need, 1.0);
    }
  return G2;
}

/* Mouth a's own data: exponents, functions, J1, near rows and phases, and
** its stub sums (middle range directly to J2, beyond by gedge_stub_far). */
static int gedge_mouth_init(gesolver *e, int a, double om_max, double lam_force, double zneed, int far_scale,
                            char *err)
{
  const shw_cstub *st = &e->c.stubs[a];
  gedge_mouth *mo = &e->m[a];
  int na = e->na, nf = e->na + e->nb, i, j, g, p, q, J2;
  double Ws, nu1, row[EDGE_NF_MAX];
  mo->face = st->face; mo->x = st->x; mo->w = st->w; mo->d = st->d;
  mo->rmu = e->c.mu / st->mu;
  mo->slow2 = st->rho / st->mu;
  mo->lam = lam_force > 0.0 ? lam_force : gedge_lambda(st->mu / e->c.mu);
  nu1 = mo->lam - 0.5;  /* (G6) */
  if (!(nu1 > 1e-9 && nu1 < 0.5))
    return fail(err, SHW_EINPUT, "stubs[%d].mu / mu = %g: the corner exponent leaves (1/2, 1)", a, st->mu / e->c.mu);
  mo->nf = nf;
  for (i = 0; i < nf; i++) {
    mo->nu[i] = i < na ? nu1 : 1.0 - nu1;  /* (G6): nu_1, nu_2 = 1 - nu_1 */
    mo->deg[i] = i < na ? i : i - na;
    mo->cn[i] = edge_c(mo->nu[i], mo->deg[i]);
  }
  Ws = om_max * sqrt(mo->slow2);
  mo->J1 = 1 + edge_first(fmax(Ws / EDGE_RHO, sqrt(Ws * Ws + pow(EDGE_DEEP / mo->d, 2))), PI / mo->w);
  mo->fp = malloc(sizeof(double) * (size_t)(2 * e->G1 + 1) * nf);
  mo->sp = malloc(sizeof(double) * (size_t)(mo->J1 + 1) * nf);
  mo->Ts = calloc((size_t)EDGE_P * nf * nf, sizeof(double));
  mo->cph = malloc(sizeof(double) * (2 * e->G1 + 1));
  mo->sph = malloc(sizeof(double) * (2 * e->G1 + 1));
  if (!mo->fp || !mo->sp || !mo->Ts || !mo->cph || !mo->sph) return fail(err, SHW_ENOMEM, "out of memory");
  for (g = 0; g <= 2 * e->G1; g++) {
    mo->cph[g] = cos(e->kg[g] * mo->x);
    mo->sph[g] = sin(e->kg[g] * mo->x);
  }
  if (mo->twin != a) return SHW_OK;  /* its rows and sums are its twin's (gedge_copy_twins) */
  for (g = 0; g <= 2 * e->G1; g++) gedge_plate_row(mo, na, e->kg[g], mo->fp + (size_t)g * nf);
  for (j = 0; j <= mo->J1; j++) gedge_stub_row(mo, na, j, mo->sp + (size_t)j * nf);
  J2 = edge_first(zneed, 0.5 * PI);
  if (J2 < mo->J1 + 20) J2 = mo->J1 + 20;
  J2 *= far_scale;
  for (j = mo->J1 + 1; j <= J2; j++) {
    double al = j * PI / mo->w, ip = 1.0 / (stub_norm(j, mo->w) * al), ia2 = 1.0 / (al * al);
    gedge_stub_row(mo, na, j, row);
    for (p = 0; p < EDGE_P; p++, ip *= ia2)
      for (i = 0; i < nf; i++)
        for (q = i; q < nf; q++) mo->Ts[(p * nf + i) * nf + q] += ip * row[i] * row[q];
  }
  gedge_stub_far(mo, na, J2, EDGE_QMAX);
  for (p = 0; p < EDGE_P; p++)
    for (i = 0; i < nf; i++)
      for (q = 0; q < i; q++) mo->Ts[(p * nf + i) * nf + q] = mo->Ts[(p * nf + q) * nf + i];
  return SHW_OK;
}

/* The middle range G1 < |gamma| <= G2 of every same-face pair, directly. */
static int gedge_plate_middle(gesolver *e, int G2, char *err)
{
  int nm = e->nm, nf = e->na + e->nb, g, r, a, b, p, i, j;
  double *rows = malloc(sizeof(double) * (size_t)(nm > 0 ? nm : 1) * nf);
  if (!rows) return fail(err, SHW_ENOMEM, "out of memory");
  for (g = e->G1 + 1; g <= G2; g++)
    for (r = -1; r <= 1; r += 2) {
      double kk = e->k + 2.0 * PI * r * g / e->c.l, ak = fabs(kk), ik2 = 1.0 / (ak * ak);
      for (a = 0; a < nm; a++)
        if (e->m[a].twin == a) gedge_plate_row(&e->m[a], e->na, kk, rows + (size_t)a * nf);
        else memcpy(rows + (size_t)a * nf, rows + (size_t)e->m[a].twin * nf, sizeof(double) * nf);
      for (a = 0; a < nm; a++)
        for (b = a; b < nm; b++) {
          cx *T = e->Tu[a * nm + b];
          const double *fa = rows + (size_t)a * nf, *fb = rows + (size_t)b * nf;
          double ph = kk * (e->m[a].x - e->m[b].x), cp = cos(ph), spn = sin(ph), ip = 1.0 / (e->c.l * ak);
          if (!T || e->psrc[a * nm + b] != a * nm + b) continue;
          for (p = 0; p < EDGE_P; p++, ip *= ik2) {
            cx *Tp = T + (size_t)p * nf * nf;
            for (i = 0; i < nf; i++) {
              double fi = ip * fa[i];
              if (a == b) {
                for (j = i; j < nf; j++) Tp[i * nf + j].re += fi * fb[j];
              } else {
                double fc = fi * cp, fs = fi * spn;
                for (j = 0; j < nf; j++) { Tp[i * nf + j].re += fc * fb[j]; Tp[i * nf + j].im += fs * fb[j]; }
              }
            }
          }
        }
    }
  free(rows);
  return SHW_OK;
}

/* gedge_twins: each stub's twin, the first stub of the same w, d, mu and
** rho, whose rows, stub sums and reduction it shares. */
static void gedge_twins(gesolver *e)
{
  const shw_gcell *c = &e->c;
  int a, b;
  for (a = 0; a < e->nm; a++) {
    const shw_cstub *s = &c->stubs[a];
    for (b = 0; b <= a; b++) {
      const shw_cstub *t = &c->stubs[b];
      if (t->w == s->w && t->d == s->d && t->mu == s->mu && t->rho == s->rho) break;
    }
    e->m[a].twin = b;
  }
}

/* gedge_partners: each stub's mirror partner across x1 = 0 (the same x, w,
** d, mu, rho on the other face, or -1); e->sym = 1 when every stub has one. */
static void gedge_partners(gesolver *e)
{
  const shw_gcell *c = &e->c;
  int a, b;
  e->sym = 1;                        /* mirror pairs: same x, w, d, mu, rho on opposite faces */
  for (a = 0; a < e->nm; a++) {
    const shw_cstub *s = &c->stubs[a];
    e->m[a].partner = -1;
    for (b = 0; b < e->nm; b++) {
      const shw_cstub *t = &c->stubs[b];
      if (t->face == -s->face && t->x == s->x && t->w == s->w && t->d == s->d && t->mu == s->mu && t->rho == s->rho)
        e->m[a].partner = b;
    }
    if (e->m[a].partner < 0) e->sym = 0;
  }
}

/* gedge_G2: the last Bloch order *G2 summed directly before the far series:
** Hankel's expansion holds for every mouth and every Lerch sum converges
** (zneed: Hankel's threshold for the functions kept).  SHW_ENUMERIC, with a
** message naming the stubs, where the far series cannot hold (a stub too
** narrow, or corners too close modulo l without meeting); e is not freed. */
static int gedge_G2(gesolver *e, double zneed, int *G2out, char *err)
{
  const shw_gcell *c = &e->c;
  double k = e->k;
  int a, b, G2;
  G2 = e->G1 + 10;                   /* G2: Hankel for every mouth, every Lerch sum convergent */
  for (a = 0; a < e->nm; a++) {
    double need = (2.0 * zneed / e->m[a].w + fabs(k)) / (2.0 * PI / c->l), near = 0.0;
    if (need > EDGE_GMAX) {
      return fail(err, SHW_ENUMERIC, "stubs[%d].w = %g m: too narrow for the corner-exact basis (the far series need w >= %.3g m; "
                  "use the paper basis)", a, c->stubs[a].w, 2.0 * zneed / (EDGE_GMAX * 2.0 * PI / c->l - fabs(k)));
    }
    if (edge_first(need, 1.0) > G2) G2 = edge_first(need, 1.0);
    for (b = a; b < e->nm; b++) {
      int g2 = e->m[a].face == e->m[b].face ? gedge_G2_pair(e, a, b, &near) : 0;
      if (g2 < 0) {
        double lim = EDGE_LERCH_X / EDGE_GMAX / (2.0 * PI) * c->l;
        if (a == b)
          return fail(err, SHW_ENUMERIC, "stubs[%d]: its width is %.3g m from a multiple of the period l; the corner-exact "
                      "basis needs 0 or at least %.3g m (use the paper basis)", a, near, lim);
        return fail(err, SHW_ENUMERIC, "stubs[%d] and stubs[%d]: corners %.3g m apart across the cell (modulo l); the corner-exact "
                    "basis needs 0 or at least %.3g m (use the paper basis)", a, b, near, lim);
      }
      if (g2 > G2) G2 = g2;
    }
  }
  *G2out = G2;
  return SHW_OK;
}

/* gedge_far_alloc: the far plate sums T_p of every pair of stubs on one face,
** each pair pointing (psrc) to the first pair of the same twins and the same
** separation, whose sums it shares.  SHW_ENOMEM; e is not freed. */
static int gedge_far_alloc(gesolver *e, char *err)
{
  int a, b, nf = e->na + e->nb;
  for (a = 0; a < e->nm; a++)
    for (b = a; b < e->nm; b++)
      if (e->m[a].face == e->m[b].face) {
        int a2, b2, src = a * e->nm + b;
        for (a2 = 0; a2 < e->nm && src == a * e->nm + b; a2++)  /* the first pair of the same twins and Delta */
          for (b2 = a2; b2 < e->nm; b2++)
            if (a2 * e->nm + b2 < a * e->nm + b && e->Tu[a2 * e->nm + b2] && e->m[a2].twin == e->m[a].twin &&
                e->m[b2].twin == e->m[b].twin && e->m[a2].x - e->m[b2].x == e->m[a].x - e->m[b].x) {
              src = a2 * e->nm + b2;
              break;
            }
        e->psrc[a * e->nm + b] = src;
        e->Tu[a * e->nm + b] = calloc((size_t)EDGE_P * nf * nf, sizeof(cx));
        if (!e->Tu[a * e->nm + b]) return fail(err, SHW_ENOMEM, "out of memory");
      }
  return SHW_OK;
}

/* gedge_far_all: the far plate sums of every pair that owns its own
** (psrc), from G2 + 1 on; a mouth's own sums are real symmetric. */
static void gedge_far_all(gesolver *e, int G2)
{
  int a, b, i, j, p, nf = e->na + e->nb;
  for (a = 0; a < e->nm; a++)
    for (b = a; b < e->nm; b++)
      if (e->Tu[a * e->nm + b] && e->psrc[a * e->nm + b] == a * e->nm + b) {
        cx *T = e->Tu[a * e->nm + b];
        gedge_plate_far(e, a, b, G2, EDGE_QMAX);
        if (a == b)                  /* real symmetric: the lower triangle, no imaginary part */
          for (p = 0; p < EDGE_P; p++)
            for (i = 0; i < nf; i++)
              for (j = 0; j <= i; j++) {
                cx *u = &T[((size_t)p * nf + j) * nf + i];
                u->im = 0.0;
                T[((size_t)p * nf + i) * nf + j] = *u;
              }
      }
}

/* gesolver_build: gesolver_new with the directly summed far ranges
** stretched by far_scale (> 1 only in the tests) and, when lam_force > 0,
** that lambda_1 for every mouth in place of (G5) (the tests' wrong weights). */
static int gesolver_build(const shw_gcell *c, double k, int na, int nb, double om_max, int far_scale,
                          double lam_force, gesolver **out, char *err)
{
  gesolver *e;
  double W, zneed;
  int a, g, nf = na + nb, G2 = 0, rc;
  *out = NULL;
  if ((rc = shw_gcell_check(c, err)) != SHW_OK) return rc;
  if (na < 1 || nb < 0 || nf > EDGE_NF_MAX || na > EDGE_NMAX + 1 || nb > EDGE_NMAX + 1)
    return fail(err, SHW_EINPUT, "mouth functions: need 1 <= na, 0 <= nb, na + nb <= %d", EDGE_NF_MAX);
  if (!finite_pos(om_max)) return fail(err, SHW_EINPUT, "om_max must be a finite number > 0 [rad/s]");
  e = calloc(1, sizeof *e);
  if (!e) return fail(err, SHW_ENOMEM, "out of memory");
  e->c = *c;
  e->k = k;
  e->cs = sqrt(c->mu / c->rho);
  e->na = na; e->nb = nb; e->nm = c->nstubs;
  W = om_max / e->cs;
  e->G1 = 1 + edge_first(fmax(W / EDGE_RHO, sqrt(W * W + pow(EDGE_DEEP / c->h, 2))) + fabs(k), 2.0 * PI / c->l);
  e->kg = malloc(sizeof(double) * (2 * e->G1 + 1));
  e->D = malloc(sizeof(cx) * (size_t)(e->nm * nf + EDGE_NBORDER) * (e->nm * nf + EDGE_NBORDER));
  e->bv = malloc(sizeof(cx) * (size_t)EDGE_NBORDER * (e->nm * nf > 0 ? e->nm * nf : 1));
  if (!e->kg || !e->D || !e->bv) { gesolver_free(e); return fail(err, SHW_ENOMEM, "out of memory"); }
  for (g = -e->G1; g <= e->G1; g++) e->kg[g + e->G1] = k + 2.0 * PI * g / c->l;
  zneed = hankel_from((na > nb ? na : nb) + 1.0);  /* Hankel holds for every function beyond */
  gedge_twins(e);
  for (a = 0; a < e->nm; a++)
    if ((rc = gedge_mouth_init(e, a, om_max, lam_force, zneed, far_scale, err)) != SHW_OK) { gesolver_free(e); return rc; }
  gedge_partners(e);
  if ((rc = gedge_G2(e, zneed, &G2, err)) != SHW_OK) { gesolver_free(e); return rc; }
  G2 *= far_scale;
  if ((rc = gedge_far_alloc(e, err)) != SHW_OK) { gesolver_free(e); return rc; }
  if ((rc = gedge_plate_middle(e, G2, err)) != SHW_OK) { gesolver_free(e); return rc; }
  gedge_far_all(e, G2);
  for (a = 0; a < e->nm; a++)
    if (e->m[a].twin == a && (rc = gedge_reduce(e, a, err)) != SHW_OK) { gesolver_free(e); return rc; }
  if ((rc = gedge_copy_twins(e, err)) != SHW_OK || (rc = gedge_reduce_pairs(e, err)) != SHW_OK) {
    gesolver_free(e);
    return rc;
  }
  *out = e;
  return SHW_OK;
}

/* gesolver_new (called by Part 12): everything of the corner-exact formulation of
** the general cell c at k [1/m] (|k| <= pi / l) that does not depend on the
** frequency; na functions of nu_1 and nb of nu_2 per mouth (1 <= na, 0 <= nb,
** na + nb <= EDGE_NF_MAX); valid for omega < om_max [rad/s].  *out (out) is
** new (NULL on failure).  Returns SHW_OK, SHW_EINPUT or SHW_ENOMEM. */
static int gesolver_new(const shw_gcell *c, double k, int na, int nb, double om_max, gesolver **out, char *err)
{
  return gesolver_build(c, k, na, nb, om_max, 1, 0.0, out, err);
}

/* The mouths of `block` into list (every mouth for BLOCK_FULL, the upper
** ones for BLOCK_S / BLOCK_A, which are defined only for a mirror-symmetric
** cell, e->sym: the lower mouth of each pair is then its partner's image
** with g = +g (S) or -g (A)); returns their number. */
static int gedge_block_mouths(const gesolver *e, int block, int *list)
{
  int a, n = 0;
  for (a = 0; a < e->nm; a++)
    if (block == BLOCK_FULL || e->m[a].face == SHW_FACE_UP) list[n++] = a;
  return n;
}

/* Adds sum_p C_p W2^p T_p (nra x nrb, complex) to the block of D at
** (r0, c0), leading dimension ld; powers stop when (W2 / K1^2)^p < 1e-17
** (Part 10's edge_far_add).  Only j >= i when upper. */
static void gedge_far_add(cx *D, int ld, int r0, int c0, int nra, int nrb, const cx *T, double W2, double K1,
                          int upper)
{
  double f = 1.0, x = W2 / (K1 * K1), xp = 1.0;
  int p, i, j;
  for (p = 0; p < EDGE_P && (p == 0 || xp > 1e-17); p++, f *= W2, xp *= x) {
    double cp = edge_Cp(p) * f;
    const cx *Tp = T + (size_t)p * nra * nrb;
    for (i = 0; i < nra; i++)
      for (j = upper ? i : 0; j < nrb; j++) {
        cx *d = &D[(r0 + i) * ld + c0 + j];
        d->re += cp * Tp[i * nrb + j].re;
        d->im += cp * Tp[i * nrb + j].im;
      }
  }
}

/* As Part 10's edge_border_push for a general cell: c v v^H (v: n entries)
** into the border, *J counting it when c > 0; 0 when the border is full. */
static int gedge_border_push(gesolver *e, int n, double c, double c0, const cx *v, long long *J)
{
  double sq = sqrt(c0);
  int i;
  if (e->nbord == EDGE_NBORDER) return 0;
  for (i = 0; i < n; i++) e->bv[(size_t)e->nbord * n + i] = cx_scale(v[i], sq);
  e->bd[e->nbord++] = -c0 / c;
  if (c > 0.0) *J += 1;
  return 1;
}

/* As Part 10's edge_plate_border for the mouths list[0..nmo) of a general
** cell (offsets off): order g's term, P/2l (U + V)(U + V)^H + Q/2l (U - V)(U - V)^H
** with U, V the sums of e^{i k_g x_a} f_a over the upper and the lower
** mouths (BLOCK_S, BLOCK_A and one face alone: pp/l U U^H), into the
** border when near its pole, the other half into D (upper triangle).
** Returns 1 when bordered, else 0. */
static int gedge_plate_border(gesolver *e, int n, int nmo, const int *list, const int *off, int g, double P, double Q,
                              double pp, long long *J)
{
  const double h = e->c.h, l = e->c.l;
  cx *v = e->D + (size_t)n * n, *w = v + n;   /* scratch beyond D's n x n (room for the border) */
  int a, i, j, nup = 0, ndn = 0, useP;
  double c, c0, far;
  for (i = 0; i < n; i++) v[i] = w[i] = cx_make(0.0, 0.0);
  for (a = 0; a < nmo; a++) {
    const gedge_mouth *mo = &e->m[list[a]];
    const double *f = mo->fp + (size_t)g * mo->nr;
    double sg = mo->face == SHW_FACE_UP ? 1.0 : -1.0;
    if (sg > 0) nup++; else ndn++;
    for (i = 0; i < mo->nr; i++) {
      v[off[a] + i] = cx_make(mo->cph[g] * f[i], mo->sph[g] * f[i]);  /* U + V */
      w[off[a] + i] = cx_scale(v[off[a] + i], sg);                     /* U - V */
    }
  }
  if (nup == 0 || ndn == 0) {
    if (!(fabs(pp) > EDGE_NEAR * h)) return 0;
    return gedge_border_push(e, n, pp / l, h / l, v, J);
  }
  if (!(fabs(P) > EDGE_NEAR * h) && !(fabs(Q) > EDGE_NEAR * h)) return 0;
  useP = fabs(P) > EDGE_NEAR * h;
  c = (useP ? P : Q) / (2.0 * l);
  c0 = h / (2.0 * l);
  far = (useP ? Q : P) / (2.0 * l);
  if (!useP) { cx *t = v; v = w; w = t; }
  for (i = 0; i < n; i++)                      /* the other half, far w w^H, into D */
    for (j = i; j < n; j++) {
      cx t = cx_mul(w[i], cx_conj(w[j]));
      e->D[(size_t)i * n + j].re += far * t.re;
      e->D[(size_t)i * n + j].im += far * t.im;
    }
  return gedge_border_push(e, n, c, c0, v, J);
}

/* Stub mode j of mouth mo (its rows at off) into the border: ct s s^T. */
static int gedge_stub_border(gesolver *e, int n, int off, const gedge_mouth *mo, int j, double ct, long long *J)
{
  cx *v = e->D + (size_t)n * n;               /* scratch beyond D's n x n (room for the border) */
  const double *s = mo->sp + (size_t)j * mo->nr;
  int i;
  for (i = 0; i < n; i++) v[i] = cx_make(0.0, 0.0);
  for (i = 0; i < mo->nr; i++) v[off + i] = cx_make(s[i], 0.0);
  return gedge_border_push(e, n, ct, mo->rmu * mo->d / stub_norm(j, mo->w), v, J);
}

/* The bordered M = [D, B; B^H, diag(bd)] of order n + nbord in e->D; returns it. */
static int gedge_border_matrix(gesolver *e, int n)
{
  int nt = n + e->nbord, i, b, q;
  cx *D = e->D;
  for (i = n - 1; i >= 0; i--) memmove(D + (size_t)i * nt, D + (size_t)i * n, sizeof(cx) * n);
  for (b = 0; b < e->nbord; b++) {
    for (i = 0; i < n; i++) {
      D[(size_t)i * nt + n + b] = e->bv[(size_t)b * n + i];
      D[(size_t)(n + b) * nt + i] = cx_conj(e->bv[(size_t)b * n + i]);
    }
    for (q = 0; q < e->nbord; q++) D[(size_t)(n + b) * nt + n + q] = cx_make(q == b ? e->bd[b] : 0.0, 0.0);
  }
  return nt;
}

/* gedge_assemble: D(omega) of `block`, (G1) and (G2), into e->D (returns
** its dimension) and the free count Jfree (out, a wide type: up to
** (2 G1 + 1) + sum (J1 + 1) terms of at most SHW_COUNT_CAP each).  With
** border (the count), the terms near their poles border D as in Part 10's
** edge_assemble (Jfree then includes the bordered c > 0). */
static int gedge_assemble(gesolver *e, double om, int block, int border, long long *Jfree)
{
  int list[SHW_GCELL_MAXSTUBS], off[SHW_GCELL_MAXSTUBS], nmo, n = 0, g, a, b, i, j;
  double W2 = (om / e->cs) * (om / e->cs), l = e->c.l;
  cx *D = e->D;
  *Jfree = 0;
  e->nbord = 0;
  nmo = gedge_block_mouths(e, block, list);
  for (a = 0; a < nmo; a++) { off[a] = n; n += e->m[list[a]].nr; }
  if (n > 0) memset(D, 0, sizeof(cx) * (size_t)n * n);
  for (g = 0; g <= 2 * e->G1; g++) {           /* the orders summed exactly */
    double P, Q, pp, pm;
    int nP, nQ;
    edge_strip(W2 - e->kg[g] * e->kg[g], e->c.h, &P, &Q, &pp, &pm, &nP, &nQ);
    if (block == BLOCK_S) { *Jfree += nP; pp = pm = P; }
    else if (block == BLOCK_A) { *Jfree += nQ; pp = pm = Q; }
    else *Jfree += nP + nQ;
    if (border && nmo > 0 && gedge_plate_border(e, n, nmo, list, off, g, P, Q, pp, Jfree)) continue;
    for (a = 0; a < nmo; a++)
      for (b = a; b < nmo; b++) {
        const gedge_mouth *ma = &e->m[list[a]], *mb = &e->m[list[b]];
        const double *fa = ma->fp + (size_t)g * ma->nr, *fb = mb->fp + (size_t)g * mb->nr;
        double coef = (ma->face == mb->face ? pp : pm) / l;  /* (G1): (P+Q)/2 or (P-Q)/2 */
        if (a == b) {
          for (i = 0; i < ma->nr; i++) {
            double ci = coef * fa[i];
            if (ci == 0.0) continue;
            for (j = i; j < mb->nr; j++) D[(off[a] + i) * n + off[b] + j].re += ci * fb[j];
          }
        } else {  /* e^{i k_g (x_a - x_b)} */
          double cp = ma->cph[g] * mb->cph[g] + ma->sph[g] * mb->sph[g], sn = ma->sph[g] * mb->cph[g] - ma->cph[g] * mb->sph[g];
          for (i = 0; i < ma->nr; i++) {
            double cr = coef * fa[i] * cp, ci = coef * fa[i] * sn;
            cx *row = D + (off[a] + i) * n + off[b];
            for (j = 0; j < mb->nr; j++) { row[j].re += cr * fb[j]; row[j].im += ci * fb[j]; }
          }
        }
      }
  }
  for (a = 0; a < nmo; a++) {
    const gedge_mouth *mo = &e->m[list[a]];
    double W2s = om * om * mo->slow2;
    for (b = a; b < nmo; b++) {                  /* the far orders of same-face pairs */
      const cx *T = e->Tu[list[a] * e->nm + list[b]];
      if (T)
        gedge_far_add(D, n, off[a], off[b], mo->nr, e->m[list[b]].nr, T, W2, 2.0 * PI * (e->G1 + 1) / l - fabs(e->k),
                      a == b);
    }
    for (j = 0; j <= mo->J1; j++) {              /* the stub modes summed exactly, (G2) */
      double al = j * PI / mo->w, t, ct;
      int nc;
      const double *s = mo->sp + (size_t)j * mo->nr;
      t = edge_stub_comp(W2s - al * al, mo->d, &nc);
      *Jfree += nc;
      ct = mo->rmu * t / stub_norm(j, mo->w);  /* (G2): (mu / mu_a) (-T_j / N_j) */
      if (border && fabs(t) > EDGE_NEAR * mo->d && gedge_stub_border(e, n, off[a], mo, j, ct, Jfree)) continue;
      for (i = 0; i < mo->nr; i++) {
        double ci = ct * s[i];
        if (ci == 0.0) continue;
        for (b = i; b < mo->nr; b++) D[(off[a] + i) * n + off[a] + b].re += ci * s[b];
      }
    }
    {                                            /* the far modes, (G2) */
      const double *Ts = mo->Ts;
      double f = mo->rmu, x = W2s / pow((mo->J1 + 1) * PI / mo->w, 2), xp = 1.0;
      int p;
      for (p = 0; p < EDGE_P && (p == 0 || xp > 1e-17); p++, f *= W2s, xp *= x) {
        double cp = edge_Cp(p) * f;
        for (i = 0; i < mo->nr; i++)
          for (b = i; b < mo->nr; b++) D[(off[a] + i) * n + off[a] + b].re += cp * Ts[((size_t)p * mo->nr + i) * mo->nr + b];
      }
    }
  }
  for (i = 0; i < n; i++) {                      /* Hermitian: the lower triangle from the upper */
    D[i * n + i].im = 0.0;
    for (j = 0; j < i; j++) D[i * n + j] = cx_conj(D[j * n + i]);
  }
  return e->nbord > 0 ? gedge_border_matrix(e, n) : n;
}

/* A wide count as an int, saturated at GEDGE_COUNT_MAX (then refused as too many roots). */
static int gedge_clamp(long long v) { return v > GEDGE_COUNT_MAX ? (int)GEDGE_COUNT_MAX : (int)v; }

/* gedge_count (called by Part 12): *count = the eigenvalues of `block` in (0, om)
** plus those at zero frequency, (G3); *nzero (may be NULL) the exactly zero
** pivots (eigenvalues at om). */
static void gedge_count(gesolver *e, double om, int block, int *count, int *nzero)
{
  long long Jf;
  int neg = 0, zer = 0, n;
  if (om == 0.0) {
    *count = (e->k == 0.0 && block != BLOCK_A) ? 1 : 0;
    if (nzero) *nzero = *count;
    return;
  }
  n = gedge_assemble(e, om, block, 1, &Jf);
  if (n > 0) (void)chm_inertia(n, e->D, &neg, &zer, NULL);
  *count = gedge_clamp(Jf - neg - zer);  /* (G3) */
  if (nzero) *nzero = zer;
}

/* gedge_det (called by Part 12): det D(om) of `block` (real; with its poles) and
** the free count there. */
static rsy_det gedge_det(gesolver *e, double om, int block, int *Jfree)
{
  long long Jf;
  int neg, zer, n = gedge_assemble(e, om, block, 0, &Jf);
  rsy_det d;
  d.mant = 1.0;
  d.exp2 = 0;
  if (n > 0) (void)chm_inertia(n, e->D, &neg, &zer, &d);
  *Jfree = gedge_clamp(Jf);
  return d;
}

/* gedge_mode (called by Part 12): the field of the root om of `block` in Part 2's
** representation, as edge_mode does for Part 10: the null vector c of
** D(om) (two steps of inverse iteration) gives the mouth tractions; the
** plate's orders g - N, g = 0..2N, from their Neumann data on both faces,
** G_face = (1/l) sum_a e^{-i k_g x_a} sum_r c_ar f_ar(g), a C'(h) = (G_up +
** G_dn)/2, b S'(h) = (G_up - G_dn)/2 (plate_basis); stub i's modes j < ns from
** the base slope, amp_j v_j'(d) N_j = -(mu / mu_i) int g phi_j (stub_profile
** with the stub's q_j).  a, b: 2N+1 entries; amp: nstubs * ns, stub-major.
** Returns SHW_OK, SHW_EINPUT (no stubs), SHW_ENUMERIC or SHW_ENOMEM. */
static int gedge_mode(gesolver *e, double om, int block, int N, int ns, cx *a, cx *b, cx *amp, char *err)
{
  int list[SHW_GCELL_MAXSTUBS], off[SHW_GCELL_MAXSTUBS], nmo, n = 0, i, it, g, j, q;
  double W2 = (om / e->cs) * (om / e->cs), row[EDGE_NF_MAX], proj[EDGE_NF_MAX];
  long long J0;
  cx *A, *x;
  int *piv;
  nmo = gedge_block_mouths(e, block, list);
  for (q = 0; q < nmo; q++) { off[q] = n; n += e->m[list[q]].nr; }
  for (g = 0; g < 2 * N + 1; g++) a[g] = b[g] = cx_make(0.0, 0.0);
  for (i = 0; i < e->nm * ns; i++) amp[i] = cx_make(0.0, 0.0);
  if (n == 0) return fail(err, SHW_EINPUT, "mode shapes of the plate without stubs need the paper basis (SHW_BASIS_PAPER)");
  (void)gedge_assemble(e, om, block, 0, &J0);
  A = malloc(sizeof(cx) * (size_t)n * n);
  x = malloc(sizeof(cx) * n);
  piv = malloc(sizeof(int) * n);
  if (!A || !x || !piv) { free(A); free(x); free(piv); return fail(err, SHW_ENOMEM, "out of memory"); }
  memcpy(A, e->D, sizeof(cx) * (size_t)n * n);
  clu_factor(n, A, piv, NULL);
  for (i = 0; i < n; i++) {  /* an exactly singular pivot becomes tiny */
    cx *d = &A[i * n + i];
    if (d->re == 0.0 && d->im == 0.0) d->re = DBL_EPSILON;
  }
  for (i = 0; i < n; i++) x[i] = cx_make(1.0, 0.0);
  for (it = 0; it < 2; it++) {
    double nrm = 0.0;
    clu_solve(n, 1, A, piv, x);
    for (i = 0; i < n; i++) nrm = fmax(nrm, cx_abs1(x[i]));
    if (!(nrm > 0.0 && nrm <= DBL_MAX)) {
      free(A); free(x); free(piv);
      return fail(err, SHW_ENUMERIC, "mode shape: the null vector could not be computed");
    }
    for (i = 0; i < n; i++) x[i] = cx_scale(x[i], 1.0 / nrm);
  }
  for (g = 0; g < 2 * N + 1; g++) {  /* the plate's orders from the Neumann data of both faces */
    double kk = e->k + 2.0 * PI * (g - N) / e->c.l, C, S, dC, dS;
    cx G[2] = {{0.0, 0.0}, {0.0, 0.0}}, Gs, Ga;
    for (q = 0; q < nmo; q++) {
      const gedge_mouth *mo = &e->m[list[q]];
      cx acc = cx_make(0.0, 0.0);
      gedge_plate_row(mo, e->na, kk, row);
      gedge_project(mo, row, proj);
      for (i = 0; i < mo->nr; i++) acc = cx_add(acc, cx_scale(x[off[q] + i], proj[i]));
      acc = cx_mul(acc, cx_make(cos(kk * mo->x) / e->c.l, -sin(kk * mo->x) / e->c.l));  /* e^{-i k_g x_a} / l */
      G[mo->face == SHW_FACE_UP ? 0 : 1] = cx_add(G[mo->face == SHW_FACE_UP ? 0 : 1], acc);
    }
    if (block == BLOCK_S) G[1] = G[0];
    if (block == BLOCK_A) G[1] = cx_scale(G[0], -1.0);
    Gs = cx_scale(cx_add(G[0], G[1]), 0.5);
    Ga = cx_scale(cx_add(G[0], cx_scale(G[1], -1.0)), 0.5);
    plate_basis(W2 - kk * kk, e->c.h, e->c.h, &C, &S, &dC, &dS);
    a[g] = dC != 0.0 ? cx_scale(Gs, 1.0 / dC) : cx_make(0.0, 0.0);  /* a C'(h) = G_s */
    b[g] = dS != 0.0 ? cx_scale(Ga, 1.0 / dS) : cx_make(0.0, 0.0);  /* b S'(h) = G_a */
  }
  for (q = 0; q < nmo; q++) {        /* each stub's modes from int g phi_j */
    const gedge_mouth *mo = &e->m[list[q]];
    double W2s = om * om * mo->slow2;
    cx *am = amp + (size_t)list[q] * ns;
    for (j = 0; j < ns; j++) {
      double al = j * PI / mo->w, v, dv;
      cx acc = cx_make(0.0, 0.0), gj;
      gedge_stub_row(mo, e->na, j, row);
      gedge_project(mo, row, proj);
      for (i = 0; i < mo->nr; i++) acc = cx_add(acc, cx_scale(x[off[q] + i], proj[i]));
      if (j & 1) gj = cx_mul(acc, cx_make(0.0, ((j - 1) / 2 & 1) ? 1.0 : -1.0));  /* -i (-1)^((j-1)/2) */
      else gj = cx_scale(acc, (j / 2 & 1) ? -1.0 : 1.0);                          /* (-1)^(j/2) */
      stub_profile(W2s - al * al, mo->d, mo->d, &v, &dv);
      am[j] = dv != 0.0 ? cx_scale(gj, -mo->rmu / (stub_norm(j, mo->w) * dv)) : cx_make(0.0, 0.0);
    }
    if (block != BLOCK_FULL && mo->partner >= 0)  /* the mirror image: +-, by the block's parity */
      for (j = 0; j < ns; j++) amp[(size_t)mo->partner * ns + j] = cx_scale(am[j], block == BLOCK_S ? 1.0 : -1.0);
  }
  free(A); free(x); free(piv);
  return SHW_OK;
}

/* ====================================================================== */
/* Part 13. The finite graded plate: scattering by the waveguide modal    */
/*          method (Section 4.1, Figs. 5-8)                               */
/* ====================================================================== */
/*
** The paper computes the graded plates of Section 4 with a commercial FEM
** code and PMLs.  Here the same problem is solved by the modal method,
** exact up to the truncation of each cross-section's cosine series, with
** outgoing waves at both ends by construction (no PML).  doc/graded.md
** writes the derivation below out step by step, with the functions.
**
** Geometry.  Along x2 the plate with its stubs is a sequence of uniform
** segments s = 0..nseg-1; segment s has the cross-section a_s <= x1 <= b_s
** (H_s = b_s - a_s), with a = -h - D_lo, b = h + D_hi, D_lo and D_hi the
** heights of the lower and upper stub parts over it (0 where there is
** none).  Segments 0 and nseg-1 are the semi-infinite flat ends.
**
** Modes (time factor exp(+i omega t), k = omega / c: in Parts 13 and 13b k is
** the plate's SH0 wavenumber, not Book I's Bloch k; Part 14, which has
** both, calls this one k0).  In segment s
**   u = sum_m [F_m e^{-i beta_m (x2 - xl)} + G_m e^{+i beta_m (x2 - xr)}] phi_m(x1),
**   phi_m = cos(m pi (x1 - a) / H),  m = 0..M_s-1,
**   beta_m = sqrt(k^2 - (m pi/H)^2) >= 0 (propagating) or
**           -i sqrt((m pi/H)^2 - k^2) (evanescent),
** so F travels (or decays) towards +x2 and G towards -x2, and neither term
** grows inside the segment [xl, xr].  Every phi_m is traction-free on
** x1 = a and x1 = b.  The ends use xl = xr = the end's only interface.
** The incident wave is exp(-i k x2): F_0 = exp(-i k xr) in segment 0.
** M_s = ceil(M0 H_s / 2h): the same x1 resolution everywhere.
**
** One step (interface X between two segments).  Both cross-sections
** contain the plate; one of them, S (small), lies inside the other, B
** (big): the exposed part of B's wall, B \ S, is traction-free.  With a_m,
** b_m the amplitudes of the waves meeting at X that travel towards +x2 and
** -x2 (each referred to X), u = sum (a + b) phi and u,2 = sum -i beta (a - b) phi.
**   displacement, on S, projected on the modes phi^S_n of S:
**     N^S_n (a^S_n + b^S_n) = sum_m C_nm (a^B_m + b^B_m)
**   traction, on B (zero on B \ S), projected on the modes phi^B_m of B:
**     N^B_m beta^B_m (a^B_m - b^B_m) = sum_n C_nm beta^S_n (a^S_n - b^S_n)
** with N_m = int phi_m^2 = H (m = 0) or H/2, and the overlap
**     C_nm = int_S phi^S_n phi^B_m dx1      (closed form in grd_overlap),
** the same projections as the paper's Eqs. (12) and (14).  These are
** M_S + M_B equations.  Writing them with the waves that arrive at the
** step (in) and leave it (out) on each side, and Q = (N^S)^-1 C,
** P = (N^B beta^B)^-1 C^T beta^S, both orientations give the same
**     s_in + s_out = Q (b_in + b_out),   b_out - b_in = P (s_in - s_out),
** solved by W = (I + Q P)^-1 (size M_S):
**     s_out = r_SS s_in + t_SB b_in,     b_out = t_BS s_in + r_BB b_in,
**     r_SS = I - 2 W,  t_SB = 2 W Q,  t_BS = 2 P W,  r_BB = I - t_BS Q.
** r_BB is never formed as a matrix where I - t_BS Q is cheaper.  The
** truncated step conserves power exactly: int_B conj(u) u,2 =
** int_S conj(u) u,2 follows from the two projections, so R + T = 1 at every
** truncation (a check on the algebra, not on the convergence).
**
** The cascade (stable with evanescent modes, unlike transfer matrices:
** only the bounded factors E = diag(exp(-i beta L)) appear).  Backward
** sweep, from the right end: R_s is the reflection matrix seen by F_s at
** the left end of segment s (R_{nseg-1} = 0).  At interface i, with
** (R11, T12; T21, R22) the step's S-matrix in left/right order,
**     F_{i+1} = X_i a,   X_i = (I - R22 R_{i+1})^-1 T21,
**     G_i = Rint_i a,    Rint_i = R11 + T12 R_{i+1} X_i,
**     R_i = E_i Rint_i E_i,
** a = E_i F_i the forward wave arriving at the interface: the Redheffer
** star product of the step with everything to its right.  Forward sweep:
** from the incident F_0, a, then G_i and F_{i+1} in turn.  Only the kept_s
** modes of a segment that survive its length (exp(-kappa L) >= GRD_EPS)
** couple its two ends, so R_s is kept_s x kept_s and X_i, Rint_i have kept_i
** columns (see grd_solve_freq); kept does not grow with M0.
**
** Symmetry.  When every cross-section is symmetric about x1 = 0 (stubs
** equal on both faces, as in the paper) the odd modes are not excited by
** SH0 and decouple exactly; only m = 0, 2, 4, ... are kept (stride 2).
**
** Power.  The time-averaged flux of mode m along x2 is
** (omega mu / 2) Re(beta_m) N_m |amplitude|^2; R and T are the sums over
** the propagating modes of the two ends divided by the incident flux.
*/

#define GRD_NSTUBMAX 10000000 /* stubs accepted in one plate */
#define GRD_TOL 1e-12         /* relative tolerance for coincident edges */
#define GRD_LINEMAX 1024      /* longest line of a stub file */
#define GRD_LMAX 1e3          /* issue 14: |x|, d, w and h at most 1 km: edges then carry absolute errors
                                 below 1e-12 m and coincide within GRD_TOL (4e-9 m) */
#define GRD_WMIN 1e-6         /* a stub width that is not 0 is at least 1 um, far above that tolerance */
/* GRD_KHMIN, GRD_KHMAX: the frequencies accepted (the prelude) */

/* One stub part on one face, [lo, hi] along x2, height d, stub index. */
typedef struct grd_part { double lo, hi, d; int idx; } grd_part;

/* One uniform segment. */
typedef struct grd_seg {
  double lo, hi;  /* extent along x2 [m]; -HUGE_VAL / HUGE_VAL at the ends */
  double xl, xr;  /* reference points of F and G [m] */
  double a, b;    /* cross-section a <= x1 <= b [m] */
  int M;          /* number of modes */
  int off;        /* offset of its modes in the mode arrays */
} grd_seg;

/* One distinct step between a small and a big cross-section.  Only the
** columns of its S-matrix for the incoming modes that reach it are formed:
** kept_s from the small side, kept_b from the big side. */
typedef struct grd_step {
  int ss, sb;     /* a segment with the small / big cross-section */
  int ms, mb;     /* their numbers of modes */
  double *Q;      /* [ms*mb] C_nm / N^S_n */
  double *Ct;     /* [mb*ms] C_nm / N^B_m (row m, column n) */
  int kept_s, kept_b; /* per frequency: columns formed (modes kept, see kept below) */
  size_t cap;     /* entries allocated in each of the four below */
  cx *rSS, *tBS;  /* [ms*kept_s], [mb*kept_s]: response to waves arriving in S */
  cx *tSB, *rBB;  /* [ms*kept_b], [mb*kept_b]: response to waves arriving in B */
} grd_step;

/* The prepared geometry at one truncation: everything that does not depend
** on frequency, and the workspace of one frequency. */
typedef struct grd_model {
  double h, cs;   /* half thickness, shear speed */
  int M0, nseg, nstep, mtot, mmax;
  int stride;     /* 1: modes m = 0, 1, 2, ...; 2: m = 0, 2, 4, ... only */
  int kall;       /* 1: keep every mode in the cascade (kept_s = M_s; for testing) */
  double eps;     /* modes with exp(-kappa L) >= eps couple a segment's ends (GRD_EPS) */
  grd_seg *seg;   /* [nseg] */
  int *istep;     /* [nseg-1] the step of interface i */
  int *lsmall;    /* [nseg-1] 1 if the left segment is the small one */
  grd_step *step; /* [nstep] */
  int *kept;      /* [nseg] per frequency: modes kept, those that reach the next interface
                     (kept_l, kept_r, kept_s, kept_b: those of the left, right, small, big side) */
  size_t *xoff, *roff; /* [nseg-1] offsets of X_i and Rint_i in X, Rint */
  size_t capx, capr; /* entries allocated in X, Rint */
  cx *X, *Rint;   /* the cascade matrices of every interface (per frequency) */
  cx *wk1, *wk2, *wk3, *wk4; /* [2*mmax*mmax] work (wk: not w, the stub width) */
  cx *ev;         /* [mmax] work */
  int *piv;       /* [mmax] */
  double eta;     /* shear loss factor (issue 10): mu -> mu (1 + i eta); 0: lossless */
} grd_model;

/* The amplitudes at one truncation. */
typedef struct grd_lev {
  int M0, stride, mtot;
  grd_seg *seg;   /* [nseg] */
  cx *beta, *F, *G; /* [mtot] */
  double R, T;
  double xtail;   /* Part 13b with loss: int |grad u|^2 of the modes beyond each segment's M (edg_tail) */
} grd_lev;

struct shw_graded {
  double f, k, h;
  double R, T;    /* the power fractions (of the extrapolated amplitudes if nlev = 2) */
  double eta;     /* the loss factor it was solved with (0: lossless) */
  int nseg;
  int nlev;       /* 1: one truncation; 2: extrapolated from M0 and 2 M0 */
  grd_lev lev[2];
};

/* ---------------------------------------------------------------------- */
/* Small helpers                                                          */
/* ---------------------------------------------------------------------- */

static double grd_sinc(double x) { return x == 0.0 ? 1.0 : sin(x) / x; }

/* exp(-i beta d) for complex beta. */
static cx grd_expm(cx beta, double d)
{
  double r = exp(beta.im * d);
  return cx_make(r * cos(beta.re * d), -r * sin(beta.re * d));
}

/* beta_m of a cross-section of height H at wavenumber k: sqrt(k^2 - kc^2),
** real >= 0 or -i times a positive number.  Exactly at a cut-off the modal
** amplitudes are undefined (forward and backward waves coincide); beta is
** then moved to k * 1e-8, which changes u by O(1e-8). */
static cx grd_beta(double k, int m, double H)
{
  double kc = m * PI / H, z = (k - kc) * (k + kc), zmin = 1e-16 * k * k;
  if (fabs(z) < zmin) z = zmin;
  return z > 0.0 ? cx_make(sqrt(z), 0.0) : cx_make(0.0, -sqrt(-z));
}

/* ---- Loss (issue 10): mu -> mu (1 + i eta) -------------------------- */
/* With the loss factor eta > 0 the shear speed is c sqrt(1 + i eta), so
** k = omega / (c sqrt(1 + i eta)) has Re k > 0 and Im k < 0: the incident
** exp(-i k x2) decays towards +x2.  Then
**   beta_m = sqrt(k^2 - (m pi / H)^2),  the principal root:
** Im(k^2) < 0 gives Re beta_m > 0 and Im beta_m < 0 for every m, so F (G)
** decays in its own direction of travel, +x2 (-x2), and eta -> 0 gives
** back grd_beta's branches (real >= 0, or -i kappa).  eta = 0 never takes
** these paths: the lossless results are those of grd_beta, bit for bit. */

/* The principal square root (Re >= 0; its Im has the sign of Im z). */
static cx grd_csqrt(cx z)
{
  double r = hypot(z.re, z.im), t;
  if (r == 0.0) return cx_make(0.0, 0.0);
  if (z.re >= 0.0) {
    t = sqrt(0.5 * (r + z.re));
    return cx_make(t, 0.5 * z.im / t);
  }
  t = sqrt(0.5 * (r - z.re));
  return cx_make(0.5 * fabs(z.im) / t, z.im < 0.0 ? -t : t);
}

/* k = k0 / sqrt(1 + i eta) (k0 = omega / c of the lossless plate). */
static cx grd_kloss(double k0, double eta) { return cx_div(cx_make(k0, 0.0), grd_csqrt(cx_make(1.0, eta))); }

/* beta_m of a lossy cross-section of height H at the complex k. */
static cx grd_beta_loss(cx k, int m, double H)
{
  double kc = m * PI / H;
  cx k2 = cx_mul(k, k);
  return grd_csqrt(cx_make(k2.re - kc * kc, k2.im));
}

/* The mode norm int_a^b cos^2(m pi (x1 - a) / H) dx1. */
static double grd_norm(int m, double H) { return m == 0 ? H : 0.5 * H; }

/* grd_overlap: C_nm = int_{as}^{as+Hs} cos(n pi (x - as)/Hs) cos(m pi (x - ab)/Hb) dx
** for [as, as + Hs] inside [ab, ab + Hb].  The product of cosines is split
** into cos(p x + q) with p = kn -+ km and integrated about the midpoint xc:
**   int cos(p x + q) = Hs cos(p xc + q) sinc(p Hs / 2),
** which has no 0/0 where kn = km (equal wavenumbers) or n = m = 0. */
static double grd_overlap(double as, double Hs, int n, double ab, double Hb, int m)
{
  double kn = n * PI / Hs, km = m * PI / Hb, xc = as + 0.5 * Hs;
  double half_n = 0.5 * n * PI, phase_m = km * (xc - ab);
  return 0.5 * Hs * (cos(half_n - phase_m) * grd_sinc(0.5 * (kn - km) * Hs) +
                     cos(half_n + phase_m) * grd_sinc(0.5 * (kn + km) * Hs));
}

/* C = alpha A B, or C += alpha A B if acc: A is m x k, B k x n, C m x n,
** complex, row-major with row strides lda, ldb, ldc; C must not overlap A
** or B.  Four rows of B are combined per pass over a row of C, which
** quarters the loads and stores of C (this loop is most of the run time). */
static void grd_gemm(int m, int k, int n, double alpha, const cx *A, int lda, const cx *B, int ldb,
                     cx *C, int ldc, int acc)
{
  int i, p, j;
  for (i = 0; i < m; i++) {
    cx *restrict c = C + (size_t)i * ldc;
    const cx *a = A + (size_t)i * lda;
    if (!acc) memset(c, 0, sizeof(cx) * (size_t)n);
    for (p = 0; p + 3 < k; p += 4) {
      double r0 = alpha * a[p].re, i0 = alpha * a[p].im, r1 = alpha * a[p + 1].re, i1 = alpha * a[p + 1].im;
      double r2 = alpha * a[p + 2].re, i2 = alpha * a[p + 2].im, r3 = alpha * a[p + 3].re, i3 = alpha * a[p + 3].im;
      const cx *restrict b0 = B + (size_t)p * ldb, *restrict b1 = b0 + ldb;
      const cx *restrict b2 = b1 + ldb, *restrict b3 = b2 + ldb;
      for (j = 0; j < n; j++) {
        c[j].re += r0 * b0[j].re - i0 * b0[j].im + r1 * b1[j].re - i1 * b1[j].im
                 + r2 * b2[j].re - i2 * b2[j].im + r3 * b3[j].re - i3 * b3[j].im;
        c[j].im += r0 * b0[j].im + i0 * b0[j].re + r1 * b1[j].im + i1 * b1[j].re
                 + r2 * b2[j].im + i2 * b2[j].re + r3 * b3[j].im + i3 * b3[j].re;
      }
    }
    for (; p < k; p++) {
      double ar = alpha * a[p].re, ai = alpha * a[p].im;
      const cx *restrict b = B + (size_t)p * ldb;
      for (j = 0; j < n; j++) {
        c[j].re += ar * b[j].re - ai * b[j].im;
        c[j].im += ar * b[j].im + ai * b[j].re;
      }
    }
  }
}

/* The same with A real. */
static void grd_gemm_r(int m, int k, int n, double alpha, const double *A, int lda, const cx *B,
                       int ldb, cx *C, int ldc, int acc)
{
  int i, p, j;
  for (i = 0; i < m; i++) {
    cx *c = C + (size_t)i * ldc;
    if (!acc) memset(c, 0, sizeof(cx) * (size_t)n);
    for (p = 0; p < k; p++) {
      double ar = alpha * A[(size_t)i * lda + p];
      const cx *b = B + (size_t)p * ldb;
      if (ar == 0.0) continue;
      for (j = 0; j < n; j++) {
        c[j].re += ar * b[j].re;
        c[j].im += ar * b[j].im;
      }
    }
  }
}

/* C = A B with B real: A is m x k (complex), B k x n (real), C m x n. */
static void grd_gemm_cr(int m, int k, int n, const cx *A, int lda, const double *B, int ldb, cx *C,
                        int ldc)
{
  int i, p, j;
  for (i = 0; i < m; i++) {
    cx *restrict c = C + (size_t)i * ldc;
    memset(c, 0, sizeof(cx) * (size_t)n);
    for (p = 0; p < k; p++) {
      double ar = A[(size_t)i * lda + p].re, ai = A[(size_t)i * lda + p].im;
      const double *restrict b = B + (size_t)p * ldb;
      for (j = 0; j < n; j++) {
        c[j].re += ar * b[j];
        c[j].im += ai * b[j];
      }
    }
  }
}

/* y = A x: A is m x n with row stride lda. */
static void grd_gemv(int m, int n, const cx *A, int lda, const cx *x, cx *y)
{
  int i, j;
  for (i = 0; i < m; i++) {
    double re = 0.0, im = 0.0;
    const cx *a = A + (size_t)i * lda;
    for (j = 0; j < n; j++) {
      re += a[j].re * x[j].re - a[j].im * x[j].im;
      im += a[j].re * x[j].im + a[j].im * x[j].re;
    }
    y[i] = cx_make(re, im);
  }
}

/* Copies the m x n block A (stride lda) to C (stride ldc), times alpha. */
static void grd_copy(int m, int n, double alpha, const cx *A, int lda, cx *C, int ldc)
{
  int i, j;
  for (i = 0; i < m; i++)
    for (j = 0; j < n; j++) C[(size_t)i * ldc + j] = cx_scale(A[(size_t)i * lda + j], alpha);
}

/* ---------------------------------------------------------------------- */
/* The plate and its stubs: presets, checks, the stub file                */
/* ---------------------------------------------------------------------- */

/* The paper's graded plates (Section 4, Fig. 5): stubs every l = 1 cm on a
** plate 2h = 0.5 l thick (the Fig. 2 cells'), both faces alike; Case 1 grows
** d linearly to 0.8 l at w = 0.5 l, Case 2 grows w to 0.6 l at d = 0.5 l. */
#define PRESET_L 0.01      /* the period l [m] */
#define PRESET_H_L 0.25    /* h / l */
#define PRESET_FIXED_L 0.5 /* the size that does not grow (w in Case 1, d in Case 2) / l */
#define PRESET_DMAX_L 0.8  /* Case 1: the last stub's d / l */
#define PRESET_WMAX_L 0.6  /* Case 2: the last stub's w / l */

int shw_plate_preset(int which, shw_plate *p, shw_stub *stubs, char *err)
{
  const double l = PRESET_L;
  int j;
  if (which != 1 && which != 2) return fail(err, SHW_EINPUT, "preset must be 1 or 2, not %d", which);
  p->h = PRESET_H_L * l;         /* 2h = 0.5 l */
  p->mu = SHW_AL_MU;             /* aluminium */
  p->rho = SHW_AL_RHO;
  p->nstubs = SHW_PRESET_NSTUBS;
  p->stubs = stubs;
  for (j = 1; j <= SHW_PRESET_NSTUBS; j++) {
    shw_stub *s = &stubs[j - 1];
    s->x = (j - 0.5) * l;        /* stub j centred in the j-th period */
    if (which == 1) { s->w_up = PRESET_FIXED_L * l; s->d_up = PRESET_DMAX_L * l * j / SHW_PRESET_NSTUBS; }
    else { s->d_up = PRESET_FIXED_L * l; s->w_up = PRESET_WMAX_L * l * j / SHW_PRESET_NSTUBS; }
    s->d_down = s->d_up;
    s->w_down = s->w_up;
  }
  return SHW_OK;
}

static int grd_part_cmp(const void *pa, const void *pb)
{
  const grd_part *a = pa, *b = pb;
  if (a->lo != b->lo) return a->lo < b->lo ? -1 : 1;
  return (a->idx > b->idx) - (a->idx < b->idx);
}

static int grd_dbl_cmp(const void *pa, const void *pb)
{
  double a = *(const double *)pa, b = *(const double *)pb;
  return (a > b) - (a < b);
}

/* Collects the present parts of one face (up = 1: upper) sorted along x2;
** returns their number.  parts has room for n entries. */
static int grd_parts(const shw_stub *st, int n, int up, grd_part *parts)
{
  int i, np = 0;
  for (i = 0; i < n; i++) {
    double d = up ? st[i].d_up : st[i].d_down, w = up ? st[i].w_up : st[i].w_down;
    if (d > 0.0 && w > 0.0) {
      parts[np].lo = st[i].x - 0.5 * w;
      parts[np].hi = st[i].x + 0.5 * w;
      parts[np].d = d;
      parts[np].idx = i;
      np++;
    }
  }
  qsort(parts, np, sizeof(grd_part), grd_part_cmp);
  return np;
}

/* Two parts overlap when one starts before the other ends, beyond rounding
** (touching parts, e.g. w = l, are allowed). */
static int grd_overlaps(const grd_part *a, const grd_part *b)
{
  double tol = GRD_TOL * (fabs(a->hi) + fabs(b->lo) + (a->hi - a->lo) + (b->hi - b->lo));
  return a->hi > b->lo + tol;
}

/* Finds two overlapping parts on one face: returns 1 and their stub
** indices (*i < *j in sorted order) and the face, or 0 if there are none,
** or -1 if out of memory.  The stubs' sizes must be valid. */
static int grd_find_overlap(const shw_stub *st, int n, int *i, int *j, const char **face)
{
  grd_part *parts;
  int up, k, np;
  if (n < 2) return 0;
  parts = malloc(sizeof(grd_part) * (size_t)n);
  if (!parts) return -1;
  for (up = 1; up >= 0; up--) {
    np = grd_parts(st, n, up, parts);
    for (k = 1; k < np; k++) {
      if (grd_overlaps(&parts[k - 1], &parts[k])) {
        *i = parts[k - 1].idx;
        *j = parts[k].idx;
        *face = up ? "upper" : "lower";
        free(parts);
        return 1;
      }
    }
  }
  free(parts);
  return 0;
}

/* Checks the sizes of one stub: SHW_OK or SHW_EINPUT naming the field;
** `who` names the stub in the message ("stubs[3]", "line 5"). */
static int grd_stub_check(const shw_stub *s, const char *who, char *err)
{
  const char *name[5] = {"x", "d_up", "w_up", "d_down", "w_down"};
  double v[5];
  int k;
  v[0] = s->x; v[1] = s->d_up; v[2] = s->w_up; v[3] = s->d_down; v[4] = s->w_down;
  if (!(fabs(v[0]) <= GRD_LMAX))
    return fail(err, SHW_EINPUT, "%s: x = %g must be a finite number in [-%g, %g] [m]", who, v[0], GRD_LMAX, GRD_LMAX);
  for (k = 1; k < 5; k++)
    if (!(v[k] >= 0.0 && v[k] <= GRD_LMAX))
      return fail(err, SHW_EINPUT, "%s: %s = %g must be a finite number in [0, %g] [m]", who, name[k], v[k], GRD_LMAX);
  for (k = 2; k < 5; k += 2)
    if (v[k] > 0.0 && v[k] < GRD_WMIN)
      return fail(err, SHW_EINPUT, "%s: %s = %g must be 0 (no stub) or at least %g [m]", who, name[k], v[k], GRD_WMIN);
  return SHW_OK;
}

int shw_plate_check(const shw_plate *p, char *err)
{
  int i, j, rc;
  const char *face;
  char who[32];
  if (!p) return fail(err, SHW_EINPUT, "no plate");
  if (!(finite_pos(p->h) && p->h <= GRD_LMAX)) return fail(err, SHW_EINPUT, "h must be a number in (0, %g] [m]", GRD_LMAX);
  if (!finite_pos(p->mu)) return fail(err, SHW_EINPUT, "mu must be a finite number > 0 [Pa]");
  if (!finite_pos(p->rho)) return fail(err, SHW_EINPUT, "rho must be a finite number > 0 [kg/m^3]");
  if (p->nstubs < 0 || p->nstubs > GRD_NSTUBMAX)
    return fail(err, SHW_EINPUT, "nstubs must be in [0, %d]", GRD_NSTUBMAX);
  if (p->nstubs > 0 && !p->stubs) return fail(err, SHW_EINPUT, "nstubs > 0 but no stubs");
  for (i = 0; i < p->nstubs; i++) {
    sprintf(who, "stubs[%d]", i);
    if ((rc = grd_stub_check(&p->stubs[i], who, err)) != SHW_OK) return rc;
  }
  rc = grd_find_overlap(p->stubs, p->nstubs, &i, &j, &face);
  if (rc < 0) return fail(err, SHW_ENOMEM, "out of memory");
  if (rc > 0) {
    const shw_stub *a = &p->stubs[i], *b = &p->stubs[j];
    double wa = face[0] == 'u' ? a->w_up : a->w_down, wb = face[0] == 'u' ? b->w_up : b->w_down;
    return fail(err, SHW_EINPUT,
                "stubs[%d] (x = %g m, w = %g m) and stubs[%d] (x = %g m, w = %g m) overlap on the %s face",
                i, a->x, wa, j, b->x, wb, face);
  }
  return SHW_OK;
}

/* Parses one data line of a stub file into *s; returns SHW_OK or
** SHW_EINPUT with a message naming the line. */
static int grd_parse_line(char *line, int lineno, shw_stub *s, char *err)
{
  static const char *name[5] = {"x_center_m", "d_up_m", "w_up_m", "d_down_m", "w_down_m"};
  double v[5];
  char *p = line, who[32];
  const char *end;
  int k, rc;
  for (k = 0; k < 5; k++) {
    while (*p == ' ' || *p == '\t') p++;
    if (*p == '\0') {
      if (k == 0) return fail(err, SHW_EINPUT, "line %d: empty", lineno);
      return fail(err, SHW_EINPUT, "line %d: truncated: %d of 5 fields (missing %s)", lineno, k, name[k]);
    }
    if ((rc = num_read(p, &v[k], &end)) != NUM_OK)
      return fail(err, SHW_EINPUT, "line %d: field %d (%s) is %s", lineno, k + 1, name[k], num_why(rc));
    p = (char *)end;
    while (*p == ' ' || *p == '\t') p++;
    if (k < 4) {
      if (*p == '\0')
        return fail(err, SHW_EINPUT, "line %d: truncated: %d of 5 fields (missing %s)", lineno, k + 1,
                    name[k + 1]);
      if (*p != ',')
        return fail(err, SHW_EINPUT, "line %d: field %d (%s) is malformed", lineno, k + 1, name[k]);
      p++;
    } else if (*p == ',') {
      return fail(err, SHW_EINPUT, "line %d: more than 5 fields", lineno);
    } else if (*p != '\0') {
      return fail(err, SHW_EINPUT, "line %d: field 5 (w_down_m) is malformed", lineno);
    }
  }
  s->x = v[0]; s->d_up = v[1]; s->w_up = v[2]; s->d_down = v[3]; s->w_down = v[4];
  sprintf(who, "line %d", lineno);
  return grd_stub_check(s, who, err);
}

/* Removes trailing CR, LF, blanks. */
static void grd_chomp(char *s)
{
  size_t n = strlen(s);
  while (n > 0 && (s[n - 1] == '\n' || s[n - 1] == '\r' || s[n - 1] == ' ' || s[n - 1] == '\t'))
    s[--n] = '\0';
}

/* Reads one line, with its '\n', into buf (size bytes, NUL-terminated);
** *nul (out) = 1 if the line holds a NUL byte.  Returns the number of
** bytes read (size - 1 without a '\n': the line is longer), 0 at the end. */
static size_t grd_getline(FILE *fp, char *buf, size_t size, int *nul)
{
  size_t n = 0;
  int c;
  *nul = 0;
  while (n + 1 < size && (c = getc(fp)) != EOF) {
    if (c == '\0') *nul = 1;
    buf[n++] = (char)c;
    if (c == '\n') break;
  }
  buf[n] = '\0';
  return n;
}

int shw_stubs_read(const char *path, shw_stub **stubs, int *nstubs, char *err)
{
  static const char *header = "x_center_m,d_up_m,w_up_m,d_down_m,w_down_m";
  char line[GRD_LINEMAX + 2];
  shw_stub *st = NULL;
  int *lines = NULL, n = 0, cap = 0, lineno = 0, rc = SHW_OK, i, j;
  const char *face;
  size_t len;
  int nul;
  FILE *fp;
  errno = 0;
  fp = fopen(path, "r");
  if (!fp) return fail(err, SHW_EINPUT, "cannot open the stub file %s: %s", path, errno ? strerror(errno) : "fopen failed");
  while ((len = grd_getline(fp, line, sizeof line, &nul)) > 0) {
    lineno++;
    if (nul) {  /* strtod would stop at it and hide the rest of the line */
      rc = fail(err, SHW_EINPUT, "line %d: a NUL byte (not a text file?)", lineno);
      goto done;
    }
    if (len == GRD_LINEMAX + 1 && line[len - 1] != '\n') {
      rc = fail(err, SHW_EINPUT, "line %d: longer than %d characters", lineno, GRD_LINEMAX);
      goto done;
    }
    grd_chomp(line);
    if (lineno == 1) {
      char *h = line;
      if ((unsigned char)h[0] == 0xEF && (unsigned char)h[1] == 0xBB && (unsigned char)h[2] == 0xBF)
        h += 3;                                   /* UTF-8 byte-order mark */
      if (strcmp(h, header) != 0) {
        rc = fail(err, SHW_EINPUT, "line 1: the header must be %s", header);
        goto done;
      }
      continue;
    }
    if (line[strspn(line, " \t")] == '\0') continue;  /* blank line */
    if (n == cap) {
      int nc = cap ? 2 * cap : 128;
      shw_stub *ns;
      int *nl;
      if (nc > GRD_NSTUBMAX) { rc = fail(err, SHW_EINPUT, "more than %d stubs", GRD_NSTUBMAX); goto done; }
      ns = realloc(st, sizeof(shw_stub) * (size_t)nc);
      if (!ns) { rc = fail(err, SHW_ENOMEM, "out of memory"); goto done; }
      st = ns;
      nl = realloc(lines, sizeof(int) * (size_t)nc);
      if (!nl) { rc = fail(err, SHW_ENOMEM, "out of memory"); goto done; }
      lines = nl;
      cap = nc;
    }
    if ((rc = grd_parse_line(line, lineno, &st[n], err)) != SHW_OK) goto done;
    lines[n++] = lineno;
  }
  if (ferror(fp)) {  /* e.g. a directory: fopen succeeds, reading fails */
    rc = fail(err, SHW_EINPUT, "cannot read the stub file %s after line %d: %s", path, lineno, errno ? strerror(errno) : "read error");
    goto done;
  }
  if (lineno == 0) { rc = fail(err, SHW_EINPUT, "line 1: empty file, expected the header %s", header); goto done; }
  rc = grd_find_overlap(st, n, &i, &j, &face);
  if (rc < 0) { rc = fail(err, SHW_ENOMEM, "out of memory"); goto done; }
  if (rc > 0) {
    int la = lines[i] > lines[j] ? lines[i] : lines[j], lb = lines[i] > lines[j] ? lines[j] : lines[i];
    rc = fail(err, SHW_EINPUT, "line %d: the stub overlaps the stub of line %d on the %s face", la, lb,
              face);
    goto done;
  }
done:
  fclose(fp);
  free(lines);
  if (rc != SHW_OK) { free(st); return rc; }
  if (n == 0) { free(st); st = NULL; }
  *stubs = st;
  *nstubs = n;
  return SHW_OK;
}

/* shw_stubs_read_faces (issue 19): the per-face format of a cell file
** (Part 12: face,x_center_m,width_m,height_m[,mu_Pa,rho_kg_m3], '#'
** comments), each row one stub anywhere on one face, as the stubs of a
** graded plate: an up stub is {x, d, w, 0, 0}, a down one {x, 0, 0, d, w},
** so that the segments' breakpoints come from both faces (Part 13 builds
** its piecewise-constant heights face by face).  A stub of another
** material than the plate's needs layered cross-section modes in the
** steps, which Part 13 does not have: a row with a material is refused. */
int shw_stubs_read_faces(const char *path, shw_stub **stubs, int *nstubs, char *err)
{
  char line[GCELL_LINEMAX + 2];
  shw_stub *st = NULL;
  int *lines = NULL, n = 0, cap = 0, lineno = 0, ncol = 0, nul, rc = SHW_OK, i, j;
  const char *face;
  size_t len;
  FILE *fp = fopen(path, "r");
  if (!fp) return fail(err, SHW_EINPUT, "cannot open the stub file %s", path);
  while ((len = grd_getline(fp, line, sizeof line, &nul)) > 0) {
    char *t = line;
    shw_cstub cs;
    lineno++;
    if (nul) { rc = fail(err, SHW_EINPUT, "line %d: a NUL byte (not a text file?)", lineno); goto done; }
    if (len == GCELL_LINEMAX + 1 && line[len - 1] != '\n') {
      rc = fail(err, SHW_EINPUT, "line %d: longer than %d characters", lineno, GCELL_LINEMAX);
      goto done;
    }
    grd_chomp(line);
    if (lineno == 1 && (unsigned char)t[0] == 0xEF && (unsigned char)t[1] == 0xBB && (unsigned char)t[2] == 0xBF) t += 3;
    t += strspn(t, " \t");
    if (*t == '#' || *t == '\0') continue;
    if (ncol == 0) {
      if (strcmp(t, "face,x_center_m,width_m,height_m") == 0) ncol = 4;
      else if (strcmp(t, "face,x_center_m,width_m,height_m,mu_Pa,rho_kg_m3") == 0) ncol = 6;
      else { rc = fail(err, SHW_EINPUT, "line %d: the header must be face,x_center_m,width_m,height_m[,mu_Pa,rho_kg_m3]", lineno); goto done; }
      continue;
    }
    if ((rc = gcell_parse_row(t, lineno, ncol, DBL_MAX, DBL_MAX, &cs, err)) != SHW_OK) goto done;
    if (cs.mu != DBL_MAX || cs.rho != DBL_MAX) {  /* DBL_MAX: the field was empty, the plate's material */
      rc = fail(err, SHW_EINPUT, "line %d: a stub of its own material (mu_Pa, rho_kg_m3) is not supported in the graded plate "
                "(its steps would need layered cross-section modes): leave both fields empty for the plate's material", lineno);
      goto done;
    }
    if (n == cap) {
      int nc = cap ? 2 * cap : 128;
      shw_stub *ns;
      int *nl;
      if (nc > GRD_NSTUBMAX) { rc = fail(err, SHW_EINPUT, "more than %d stubs", GRD_NSTUBMAX); goto done; }
      if (!(ns = realloc(st, sizeof(shw_stub) * (size_t)nc))) { rc = fail(err, SHW_ENOMEM, "out of memory"); goto done; }
      st = ns;
      if (!(nl = realloc(lines, sizeof(int) * (size_t)nc))) { rc = fail(err, SHW_ENOMEM, "out of memory"); goto done; }
      lines = nl;
      cap = nc;
    }
    st[n].x = cs.x;
    st[n].d_up = cs.face == SHW_FACE_UP ? cs.d : 0.0;
    st[n].w_up = cs.face == SHW_FACE_UP ? cs.w : 0.0;
    st[n].d_down = cs.face == SHW_FACE_DOWN ? cs.d : 0.0;
    st[n].w_down = cs.face == SHW_FACE_DOWN ? cs.w : 0.0;
    {
      char who[32];
      sprintf(who, "line %d", lineno);
      if ((rc = grd_stub_check(&st[n], who, err)) != SHW_OK) goto done;
    }
    lines[n++] = lineno;
  }
  if (ferror(fp)) { rc = fail(err, SHW_EINPUT, "read error in %s after line %d", path, lineno); goto done; }
  if (ncol == 0) { rc = fail(err, SHW_EINPUT, "line %d: no header face,x_center_m,width_m,height_m[,mu_Pa,rho_kg_m3]", lineno + 1); goto done; }
  rc = grd_find_overlap(st, n, &i, &j, &face);
  if (rc < 0) { rc = fail(err, SHW_ENOMEM, "out of memory"); goto done; }
  if (rc > 0) {
    int la = lines[i] > lines[j] ? lines[i] : lines[j], lb = lines[i] > lines[j] ? lines[j] : lines[i];
    rc = fail(err, SHW_EINPUT, "line %d: the stub overlaps the stub of line %d on the %s face", la, lb, face);
    goto done;
  }
done:
  fclose(fp);
  free(lines);
  if (rc != SHW_OK) { free(st); return rc; }
  if (n == 0) { free(st); st = NULL; }
  *stubs = st;
  *nstubs = n;
  return SHW_OK;
}

/* ---------------------------------------------------------------------- */
/* The segments and the steps (frequency independent)                     */
/* ---------------------------------------------------------------------- */

/* Makes *p hold at least n entries (*cap of them are allocated). */
static int grd_grow(cx **p, size_t *cap, size_t n)
{
  cx *q;
  if (n <= *cap) return SHW_OK;
  q = realloc(*p, sizeof(cx) * (n + n / 4 + 16));
  if (!q) return SHW_ENOMEM;
  *p = q;
  *cap = n + n / 4 + 16;
  return SHW_OK;
}

/* Makes each of the four S-matrix blocks of st hold at least n entries. */
static int grd_step_reserve(grd_step *st, size_t n)
{
  size_t c = n + n / 4 + 16;
  cx **blk[4];
  int b;
  if (n <= st->cap) return SHW_OK;
  blk[0] = &st->rSS; blk[1] = &st->tBS; blk[2] = &st->tSB; blk[3] = &st->rBB;
  for (b = 0; b < 4; b++) {
    cx *q = realloc(*blk[b], sizeof(cx) * c);
    if (!q) return SHW_ENOMEM;
    *blk[b] = q;
  }
  st->cap = c;
  return SHW_OK;
}

static void grd_model_free(grd_model *m)
{
  int i;
  if (m->step)
    for (i = 0; i < m->nstep; i++) {
      free(m->step[i].Q); free(m->step[i].Ct);
      free(m->step[i].rSS); free(m->step[i].tBS); free(m->step[i].tSB); free(m->step[i].rBB);
    }
  free(m->seg); free(m->istep); free(m->lsmall); free(m->step); free(m->kept);
  free(m->xoff); free(m->roff); free(m->X); free(m->Rint);
  free(m->wk1); free(m->wk2); free(m->wk3); free(m->wk4); free(m->ev); free(m->piv);
  memset(m, 0, sizeof *m);
}

/* Cross-section a inside b. */
static int grd_inside(const grd_seg *a, const grd_seg *b) { return a->a >= b->a && a->b <= b->b; }

/* Sort key of an interface: the small and the big cross-sections. */
typedef struct grd_key { double k[4]; int i; } grd_key;

static int grd_key_cmp(const void *pa, const void *pb)
{
  const grd_key *a = pa, *b = pb;
  int t;
  for (t = 0; t < 4; t++)
    if (a->k[t] != b->k[t]) return a->k[t] < b->k[t] ? -1 : 1;
  return (a->i > b->i) - (a->i < b->i);
}

static int grd_key_eq(const grd_key *a, const grd_key *b)
{
  return a->k[0] == b->k[0] && a->k[1] == b->k[1] && a->k[2] == b->k[2] && a->k[3] == b->k[3];
}

/* Builds the list of uniform segments of the plate: between consecutive
** edges of stub parts the cross-section is constant; equal neighbours are
** merged; where neither of two neighbours contains the other (an upper
** part ending where a lower one starts) a segment of zero length with their
** intersection is put between them.  A plate without stubs gets one
** trivial interface at x2 = 0.  *segp (out) is malloc'ed. */
static int grd_segments(const shw_plate *p, grd_seg **segp, int *nsegp, char *err)
{
  int n = p->nstubs, nup, ndn, nb = 0, i, ns, iu = 0, id = 0, nout;
  grd_part *up = NULL, *dn = NULL;
  double *bp = NULL, *Dup = NULL, *Ddn = NULL, *lo = NULL;
  grd_seg *seg = NULL;
  int rc = SHW_ENOMEM;
  up = malloc(sizeof(grd_part) * (size_t)(n + 1));
  dn = malloc(sizeof(grd_part) * (size_t)(n + 1));
  bp = malloc(sizeof(double) * (size_t)(4 * n + 1));
  if (!up || !dn || !bp) goto out;
  nup = grd_parts(p->stubs, n, 1, up);
  ndn = grd_parts(p->stubs, n, 0, dn);
  for (i = 0; i < nup; i++) { bp[nb++] = up[i].lo; bp[nb++] = up[i].hi; }
  for (i = 0; i < ndn; i++) { bp[nb++] = dn[i].lo; bp[nb++] = dn[i].hi; }
  qsort(bp, nb, sizeof(double), grd_dbl_cmp);
  {                                  /* merge edges that coincide to rounding */
    int k = 0;
    for (i = 0; i < nb; i++)
      if (k == 0 || bp[i] - bp[k - 1] > GRD_TOL * (fabs(bp[i]) + p->h)) bp[k++] = bp[i];
    nb = k;
  }
  /* nb + 1 intervals: (-inf, bp0), (bp0, bp1), ..., (bp_{nb-1}, inf) */
  Dup = malloc(sizeof(double) * (size_t)(nb + 1));
  Ddn = malloc(sizeof(double) * (size_t)(nb + 1));
  lo = malloc(sizeof(double) * (size_t)(nb + 1));
  if (!Dup || !Ddn || !lo) goto out;
  for (i = 0; i <= nb; i++) {
    lo[i] = i == 0 ? -HUGE_VAL : bp[i - 1];
    Dup[i] = Ddn[i] = 0.0;
    if (i > 0 && i < nb) {
      double mid = 0.5 * (bp[i - 1] + bp[i]);
      while (iu < nup && up[iu].hi < mid) iu++;
      if (iu < nup && up[iu].lo <= mid) Dup[i] = up[iu].d;
      while (id < ndn && dn[id].hi < mid) id++;
      if (id < ndn && dn[id].lo <= mid) Ddn[i] = dn[id].d;
    }
  }
  /* merge equal neighbours: ns intervals remain */
  ns = 0;
  for (i = 0; i <= nb; i++) {
    if (ns > 0 && Dup[i] == Dup[ns - 1] && Ddn[i] == Ddn[ns - 1]) continue;
    Dup[ns] = Dup[i]; Ddn[ns] = Ddn[i]; lo[ns] = lo[i];
    ns++;
  }
  /* at most 2 ns segments after inserting intersections, and 2 if flat */
  seg = malloc(sizeof(grd_seg) * (size_t)(2 * ns + 2));
  if (!seg) goto out;
  nout = 0;
  for (i = 0; i < ns; i++) {
    grd_seg s;
    s.lo = lo[i];
    s.hi = i + 1 < ns ? lo[i + 1] : HUGE_VAL;
    s.a = -p->h - Ddn[i];
    s.b = p->h + Dup[i];
    if (nout > 0 && !grd_inside(&seg[nout - 1], &s) && !grd_inside(&s, &seg[nout - 1])) {
      grd_seg c = s;                  /* zero-length intersection */
      c.lo = c.hi = s.lo;
      c.a = seg[nout - 1].a > s.a ? seg[nout - 1].a : s.a;
      c.b = seg[nout - 1].b < s.b ? seg[nout - 1].b : s.b;
      seg[nout++] = c;
    }
    seg[nout++] = s;
  }
  if (nout == 1) {                    /* no stubs: a trivial interface at 0 */
    seg[0].hi = 0.0;
    seg[1] = seg[0];
    seg[1].lo = 0.0;
    seg[1].hi = HUGE_VAL;
    nout = 2;
  }
  *segp = seg;
  *nsegp = nout;
  seg = NULL;
  rc = SHW_OK;
out:
  free(up); free(dn); free(bp); free(Dup); free(Ddn); free(lo); free(seg);
  return rc == SHW_OK ? SHW_OK : fail(err, rc, "out of memory for %d stubs", n);
}

/* grd_model_build's second step: the interfaces' steps, one per distinct
** pair of cross-sections (small S inside big B, whichever side is which),
** with their overlap matrices Q = C / N_S and Ct = C^T / N_B.  SHW_OK or
** SHW_ENOMEM. */
static int grd_model_steps(grd_model *m)
{
  int i, nif = m->nseg - 1;
  grd_key *keys;
  m->istep = malloc(sizeof(int) * (size_t)nif);
  m->lsmall = malloc(sizeof(int) * (size_t)nif);
  m->xoff = malloc(sizeof(size_t) * (size_t)nif);
  m->roff = malloc(sizeof(size_t) * (size_t)nif);
  m->kept = malloc(sizeof(int) * (size_t)m->nseg);
  keys = malloc(sizeof(grd_key) * (size_t)nif);
  if (!m->istep || !m->lsmall || !m->xoff || !m->roff || !m->kept || !keys) { free(keys); return SHW_ENOMEM; }
  for (i = 0; i < nif; i++) {
    const grd_seg *L = &m->seg[i], *Rs = &m->seg[i + 1], *S, *B;
    m->lsmall[i] = grd_inside(L, Rs);
    S = m->lsmall[i] ? L : Rs;
    B = m->lsmall[i] ? Rs : L;
    keys[i].k[0] = S->a; keys[i].k[1] = S->b; keys[i].k[2] = B->a; keys[i].k[3] = B->b;
    keys[i].i = i;
  }
  qsort(keys, nif, sizeof(grd_key), grd_key_cmp);
  for (i = 0; i < nif; i++) {
    if (i == 0 || !grd_key_eq(&keys[i], &keys[i - 1])) m->nstep++;
    m->istep[keys[i].i] = m->nstep - 1;
  }
  free(keys);
  m->step = calloc((size_t)m->nstep, sizeof(grd_step));
  if (!m->step) return SHW_ENOMEM;
  for (i = 0; i < nif; i++) {
    grd_step *st = &m->step[m->istep[i]];
    const grd_seg *S, *B;
    double Hs, Hb;
    int n, k;
    if (st->Q) continue;
    st->ss = m->lsmall[i] ? i : i + 1;
    st->sb = m->lsmall[i] ? i + 1 : i;
    st->ms = m->seg[st->ss].M;
    st->mb = m->seg[st->sb].M;
    st->Q = malloc(sizeof(double) * (size_t)st->ms * st->mb);
    st->Ct = malloc(sizeof(double) * (size_t)st->ms * st->mb);
    if (!st->Q || !st->Ct) return SHW_ENOMEM;
    S = &m->seg[st->ss];
    B = &m->seg[st->sb];
    Hs = S->b - S->a;
    Hb = B->b - B->a;
    for (n = 0; n < st->ms; n++)
      for (k = 0; k < st->mb; k++) {
        int mn = m->stride * n, mk = m->stride * k;
        double c = grd_overlap(S->a, Hs, mn, B->a, Hb, mk);
        st->Q[n * st->mb + k] = c / grd_norm(mn, Hs);
        st->Ct[k * st->ms + n] = c / grd_norm(mk, Hb);
      }
  }
  assert(m->nstep <= nif && (nif == 0 || m->nstep >= 1));  /* a step per interface at most */
  return SHW_OK;
}

/* grd_model_build: prepares the segments, their modes, the distinct steps
** with their overlap integrals, and the workspace, for M0 modes in the
** bare plate.  allow_even: keep only the even modes m = 0, 2, 4, ... when
** every cross-section is symmetric about x1 = 0 (the odd ones are then not
** excited by SH0 and decouple exactly).  Returns SHW_OK, SHW_EINPUT or
** SHW_ENOMEM (with m freed). */
static int grd_model_build(grd_model *m, const shw_plate *p, int M0, int allow_even, char *err)
{
  int rc, s;
  memset(m, 0, sizeof *m);
  if ((rc = shw_plate_check(p, err)) != SHW_OK) return rc;
  if (M0 < 1 || M0 > SHW_GRADED_M0MAX)
    return fail(err, SHW_EINPUT, "M0 must be in [1, %d]", SHW_GRADED_M0MAX);
  m->h = p->h;
  m->cs = sqrt(p->mu / p->rho);
  m->M0 = M0;
  m->eps = 0.0;    /* GRD_EPS, set in grd_solve_freq */
  if ((rc = grd_segments(p, &m->seg, &m->nseg, err)) != SHW_OK) return rc;
  m->stride = allow_even ? 2 : 1;
  for (s = 0; s < m->nseg; s++)
    if (m->seg[s].a != -m->seg[s].b) m->stride = 1;
  for (s = 0; s < m->nseg; s++) {
    grd_seg *g = &m->seg[s];
    double H = g->b - g->a, q = M0 * H / (2.0 * p->h);
    if (!(q <= 1e5)) {
      grd_model_free(m);
      return fail(err, SHW_EINPUT, "a stub is too tall: %g m is more than 1e5 / M0 plate thicknesses", H);
    }
    g->M = (int)ceil(q - 1e-9);                /* modes m = 0 .. M-1 of the full basis */
    if (g->M < 1) g->M = 1;
    if (m->stride == 2) g->M = (g->M + 1) / 2; /* the even ones of them */
    g->off = m->mtot;
    m->mtot += g->M;
    if (g->M > m->mmax) m->mmax = g->M;
    g->xl = (s == 0) ? g->hi : g->lo;
    g->xr = (s == m->nseg - 1) ? g->lo : g->hi;
  }
  if (grd_model_steps(m) != SHW_OK) goto oom;
  {
    size_t mm = 2 * (size_t)m->mmax * m->mmax;
    m->wk1 = malloc(sizeof(cx) * mm);
    m->wk2 = malloc(sizeof(cx) * mm);
    m->wk3 = malloc(sizeof(cx) * mm);
    m->wk4 = malloc(sizeof(cx) * mm);
    m->ev = malloc(sizeof(cx) * (size_t)m->mmax);
    m->piv = malloc(sizeof(int) * (size_t)m->mmax);
    if (!m->wk1 || !m->wk2 || !m->wk3 || !m->wk4 || !m->ev || !m->piv) goto oom;
  }
  return SHW_OK;
oom:
  grd_model_free(m);
  return fail(err, SHW_ENOMEM, "out of memory for M0 = %d", M0);
}

/* ---------------------------------------------------------------------- */
/* One frequency: the steps, the backward and the forward sweeps           */
/* ---------------------------------------------------------------------- */
/*
** Only the modes that reach the next interface matter to the cascade:
** across a segment of length L mode m is multiplied by |exp(-i beta L)| =
** exp(-kappa_m L), and the kept_s modes with exp(-kappa L) >= GRD_EPS are kept
** in R_s (all of them in a segment of zero length).  The others are below
** rounding when they arrive, so R_s is kept_s x kept_s, X_i and Rint_i have kept_i
** columns, and each step needs only the kept columns of its S-matrix for the
** waves that arrive at it; its outgoing amplitudes are still all formed, so
** the field near each step keeps every mode.  kept_s does not grow with M0
** (about 11 H / L modes of the full basis), so the cost per step is O(M_S^2 M_B):
** forming Q P and the LU of I + Q P.
*/

#define GRD_EPS 1e-15

/* The step matrices at this frequency, columns kept_s (waves arriving in S)
** and kept_b (arriving in B): P = (N^B beta^B)^-1 C^T beta^S, W = (I + Q P)^-1,
**   r_SS = I - 2 W,  t_BS = 2 P W,  t_SB = 2 W Q,  r_BB = I - 2 P W Q. */
static int grd_step_freq(grd_model *m, grd_step *st, const cx *beta, char *err)
{
  int ms = st->ms, mb = st->mb, kept_s = st->kept_s, kept_b = st->kept_b, nr = kept_s + kept_b, i, j;
  const cx *bs = beta + m->seg[st->ss].off, *bb = beta + m->seg[st->sb].off;
  cx *QB = m->wk1, *A = m->wk2, *V = m->wk3, *PV = m->wk4, *ib = m->ev;
  /* P = diag(1/beta_B) Ct diag(beta_S) with Ct real: Q P = (Q diag(1/beta_B)) Ct diag(beta_S) */
  for (i = 0; i < mb; i++)                     /* beta is real or imaginary (complex with loss) */
    ib[i] = bb[i].im == 0.0 ? cx_make(1.0 / bb[i].re, 0.0)
          : bb[i].re == 0.0 ? cx_make(0.0, -1.0 / bb[i].im) : cx_div(cx_make(1.0, 0.0), bb[i]);
  for (i = 0; i < ms; i++)
    for (j = 0; j < mb; j++) QB[i * mb + j] = cx_scale(ib[j], st->Q[i * mb + j]);
  grd_gemm_cr(ms, mb, ms, QB, mb, st->Ct, ms, A, ms);
  for (i = 0; i < ms; i++) {
    for (j = 0; j < ms; j++) A[i * ms + j] = cx_mul(A[i * ms + j], bs[j]);
    A[i * ms + i].re += 1.0;                   /* A = I + Q P */
  }
  if (clu_factor(ms, A, m->piv, NULL) != 0)
    return fail(err, SHW_ENUMERIC, "singular step matrix (I + Q P) at x2 = %g m", m->seg[st->sb].lo);
  for (i = 0; i < ms; i++) {                   /* V = [I(:, 1:kept_s)  Q(:, 1:kept_b)] */
    for (j = 0; j < kept_s; j++) V[i * nr + j] = cx_make(i == j ? 1.0 : 0.0, 0.0);
    for (j = 0; j < kept_b; j++) V[i * nr + kept_s + j] = cx_make(st->Q[i * mb + j], 0.0);
  }
  clu_solve(ms, nr, A, m->piv, V);          /* V = W [I Q] */
  for (i = 0; i < ms; i++) {
    for (j = 0; j < kept_s; j++) st->rSS[i * kept_s + j] = cx_make((i == j) - 2.0 * V[i * nr + j].re, -2.0 * V[i * nr + j].im);
    for (j = 0; j < kept_b; j++) st->tSB[i * kept_b + j] = cx_scale(V[i * nr + kept_s + j], 2.0);
    for (j = 0; j < nr; j++) V[i * nr + j] = cx_mul(V[i * nr + j], bs[i]);  /* diag(beta_S) V */
  }
  grd_gemm_r(mb, ms, nr, 1.0, st->Ct, ms, V, nr, PV, nr, 0);  /* Ct diag(beta_S) W [I Q] */
  for (i = 0; i < mb; i++) {
    cx s2 = cx_scale(ib[i], 2.0);                /* 2 P W [I Q] = 2 diag(1/beta_B) (...) */
    for (j = 0; j < kept_s; j++) st->tBS[i * kept_s + j] = cx_mul(s2, PV[i * nr + j]);
    for (j = 0; j < kept_b; j++) {
      cx t = cx_mul(s2, PV[i * nr + kept_s + j]);
      st->rBB[i * kept_b + j] = cx_make((i == j) - t.re, -t.im);
    }
  }
  return SHW_OK;
}

/* grd_RT_loss: R and T of a lossy plate (issue 10) from the amplitudes of
** lev (or, with b, of (4 b - lev) / 3, the extrapolated ones), referred to
** the first and the last interface X_0, X_last.  The flux through a cross-
** section is (omega mu / 2) Re(i int conj(u) u,2 dx1) with mu = mu0 (1 + i eta);
** in modal form, with z_m = (1 + i eta) beta_m and amplitudes referred to x2,
**   P = (omega mu0 / 2) sum_m N_m Re(z_m conj(F_m + G_m) (F_m - G_m)).
** Different m do not mix (orthogonal cosines), but with loss F_0 and G_0
** do: Re(z conj(F + G)(F - G)) = Re z (|F|^2 - |G|^2) - 2 Im z Im(conj(G) F).
** So, P_inc = Re(z_0) N_0 |F_0|^2 at X_0,
**   T = sum_m Re(z_m) N_m |F_m|^2 / P_inc (last segment, at X_last),
**   R = [sum_m Re(z_m) N_m |G_m|^2 + 2 N_0 Im(z_0) Im(conj(G_0) F_0)] / P_inc
** (segment 0, at X_0): R is the part of the incident power that does not
** pass X_0, and 1 - R - T is exactly the power absorbed between X_0 and
** X_last (the step matching conserves the flux exactly, Part 13).  Every
** mode counts: with loss an evanescent wave carries power too. */
static void grd_RT_loss(const grd_lev *lev, const grd_lev *b, int nseg, double eta, double *R, double *T)
{
  const grd_seg *s0 = &lev->seg[0], *s1 = &lev->seg[nseg - 1];
  double H = s0->b - s0->a, pin, pr = 0.0, pt = 0.0;
  cx z0 = cx_mul(cx_make(1.0, eta), lev->beta[s0->off]), F0 = lev->F[s0->off], G0 = lev->G[s0->off];
  int j;
  if (b) G0 = cx_make((4.0 * b->G[b->seg[0].off].re - G0.re) / 3.0, (4.0 * b->G[b->seg[0].off].im - G0.im) / 3.0);
  pin = z0.re * grd_norm(0, H) * (F0.re * F0.re + F0.im * F0.im);
  for (j = 0; j < s0->M; j++) {
    cx z = cx_mul(cx_make(1.0, eta), lev->beta[s0->off + j]), G = lev->G[s0->off + j];
    if (b) G = cx_make((4.0 * b->G[b->seg[0].off + j].re - G.re) / 3.0, (4.0 * b->G[b->seg[0].off + j].im - G.im) / 3.0);
    pr += z.re * grd_norm(lev->stride * j, H) * (G.re * G.re + G.im * G.im);
  }
  pr += 2.0 * grd_norm(0, H) * z0.im * (G0.re * F0.im - G0.im * F0.re);   /* Im(conj(G0) F0) */
  for (j = 0; j < s1->M; j++) {
    cx z = cx_mul(cx_make(1.0, eta), lev->beta[s1->off + j]), F = lev->F[s1->off + j];
    if (b) F = cx_make((4.0 * b->F[b->seg[nseg - 1].off + j].re - F.re) / 3.0, (4.0 * b->F[b->seg[nseg - 1].off + j].im - F.im) / 3.0);
    pt += z.re * grd_norm(lev->stride * j, H) * (F.re * F.re + F.im * F.im);
  }
  *R = pr / pin;
  *T = pt / pin;
}

/* The absorbed fraction from the field (issue 23): the power dissipated
** between X_0 and X_last, over the incident power,
**   A = eta int |grad u|^2 dx1 dx2 / P_inc,   P_inc = Re(z_0) N_0 |F_0|^2
** (the dissipation density of mu = mu0 (1 + i eta) is (omega mu0 / 2) eta
** |grad u|^2, and the flux of grd_RT_loss carries the same omega mu0 / 2).
** In a segment u = sum_m u_m(x2) phi_m(x1) with u_m = F e^{-i beta s}
** + G e^{i beta (s - L)}, s = x2 - xl in [0, L]; the modes do not mix
** (int phi_m phi_n = N_m delta_mn, int phi_m' phi_n' = kappa_m^2 N_m delta_mn), so
**   int |grad u|^2 = sum_m N_m int_0^L (|u_m'|^2 + kappa_m^2 |u_m|^2) ds
**     = sum_m N_m [ (|beta|^2 + kappa^2)(|F|^2 + |G|^2) I1
**                   + 2 (kappa^2 - |beta|^2) Re(conj(F) G) I2 ],
**   I1 = int e^{2 Im(beta) s} ds = expm1(2 Im(beta) L) / (2 Im beta),
**   I2 = e^{-i beta L} int e^{2 i Re(beta) s} ds = L e^{Im(beta) L} sinc(Re(beta) L),
** (grd_mode_diss: one mode of a segment of length L), summed over every
** segment between the end segments (plate and stubs
** alike: a segment's cross-section holds both), plus, for the corner-exact
** steps, the modes beyond each segment's M that their aperture tractions
** excite (lev->xtail, edg_tail).  Nothing of the fluxes enters: with the
** steps' exact flux balance this is 1 - R - T. */
static double grd_mode_diss(cx b, cx F, cx G, double kap, double N, double L)
{
  double b2 = b.re * b.re + b.im * b.im;
  double I1 = b.im != 0.0 ? expm1(2.0 * b.im * L) / (2.0 * b.im) : L, I2 = L * exp(b.im * L) * grd_sinc(b.re * L);
  double ff = F.re * F.re + F.im * F.im + G.re * G.re + G.im * G.im, fg = F.re * G.re + F.im * G.im;  /* Re(conj(F) G) */
  return N * ((b2 + kap * kap) * ff * I1 + 2.0 * (kap * kap - b2) * fg * I2);
}

static double grd_absorbed_lev(const grd_lev *lev, int nseg, double eta)
{
  const grd_seg *s0 = &lev->seg[0];
  cx z0 = cx_mul(cx_make(1.0, eta), lev->beta[s0->off]), F0 = lev->F[s0->off];
  double pin = z0.re * grd_norm(0, s0->b - s0->a) * (F0.re * F0.re + F0.im * F0.im), sum = 0.0;
  int s, j;
  for (s = 1; s + 1 < nseg; s++) {
    const grd_seg *sg = &lev->seg[s];
    double H = sg->b - sg->a, L = sg->xr - sg->xl;
    if (!(L > 0.0)) continue;
    for (j = 0; j < sg->M; j++)
      sum += grd_mode_diss(lev->beta[sg->off + j], lev->F[sg->off + j], lev->G[sg->off + j], lev->stride * j * PI / H,
                           grd_norm(lev->stride * j, H), L);
  }
  return eta * (sum + lev->xtail) / pin;
}

/* The lossless power fractions of a solved level: lev->R, lev->T = the
** flux Re(beta_m) N_m |amplitude|^2 of the propagating modes leaving the
** first segment s0 (G) and the last s1 (F), over the incident SH0 flux pin
** (= k 2h); mode m is stride j. */
static void grd_RT(grd_lev *lev, const grd_seg *s0, const grd_seg *s1, int stride, double pin)
{
  double pr = 0.0, pt = 0.0;
  int j;
  for (j = 0; j < s0->M; j++) {
    cx b = lev->beta[s0->off + j], G = lev->G[s0->off + j];
    if (b.re > 0.0) pr += b.re * grd_norm(stride * j, s0->b - s0->a) * (G.re * G.re + G.im * G.im);
  }
  for (j = 0; j < s1->M; j++) {
    cx b = lev->beta[s1->off + j], F = lev->F[s1->off + j];
    if (b.re > 0.0) pt += b.re * grd_norm(stride * j, s1->b - s1->a) * (F.re * F.re + F.im * F.im);
  }
  lev->R = pr / pin;
  lev->T = pt / pin;
}

/* One interface of the cascade, its S-matrix blocks as the cascade reads
** them from left to right: R11 (reflection on the left, Ml rows, leading
** dimension l11), T21 (left to right, Mr rows, l11), R22 (reflection on the
** right, Mr rows, l22), T12 (right to left, Ml rows, l22). */
typedef struct grd_iface { const cx *R11, *T21, *R22, *T12; int l11, l22; } grd_iface;

/* The chain of interfaces that grd_cascade solves, the same for both step
** models (Parts 13 and 13b): n interfaces between the segments cseg[0..n]
** of seg[] (NULL: the segments 0..n), modes kept[s] of segment s reaching
** the next interface, blocks(ctx, i, &f) the blocks of interface i; X, Rint
** (at xoff[i], roff[i]) the per-interface matrices, Rc, A, RY, ev, piv work
** of the model, mtot the modes of all segments. */
typedef struct grd_chain {
  int n, mtot;
  const grd_seg *seg;
  const int *cseg, *kept;
  void (*blocks)(const void *ctx, int i, grd_iface *f);
  const void *ctx;
  cx *X, *Rint, *Rc, *A, *RY, *ev;
  const size_t *xoff, *roff;
  int *piv;
} grd_chain;

/* grd_cascade: the amplitudes lev->F, lev->G of the incident wave
** exp(-i kc x2) (unit amplitude at x2 = 0) through the chain c, by the
** S-matrix cascade of this Part's banner: a backward sweep from the right
** end builds, at each interface, the reflection R of everything to its
** right and the transfer X of the waves arriving from the left (Rint the
** interface's reflection with R behind it); a forward sweep then carries
** the amplitudes through.  lev->beta must hold every segment's
** wavenumbers.  Returns SHW_OK or SHW_ENUMERIC (a singular I - R22 R). */
static int grd_cascade(const grd_chain *c, cx kc, grd_lev *lev, char *err)
{
  int ci, j;
  for (ci = c->n - 1; ci >= 0; ci--) {  /* backward sweep */
    grd_iface f;
    int il = c->cseg ? c->cseg[ci] : ci, ir = c->cseg ? c->cseg[ci + 1] : ci + 1;
    int Ml = c->seg[il].M, Mr = c->seg[ir].M, kept_l = c->kept[il], kept_r = c->kept[ir];
    cx *X = c->X + c->xoff[ci], *Ri = c->Rint + c->roff[ci];
    c->blocks(c->ctx, ci, &f);
    grd_copy(Mr, kept_l, 1.0, f.T21, f.l11, X, kept_l);
    grd_copy(Ml, kept_l, 1.0, f.R11, f.l11, Ri, kept_l);
    if (kept_r > 0) {
      cx *A = c->A, *RY = c->RY;
      grd_gemm(kept_r, kept_r, kept_r, -1.0, f.R22, f.l22, c->Rc, kept_r, A, kept_r, 0);       /* A = I - R22(top) R */
      for (j = 0; j < kept_r; j++) A[j * kept_r + j].re += 1.0;
      if (clu_factor(kept_r, A, c->piv, NULL) != 0)
        return fail(err, SHW_ENUMERIC, "singular cascade matrix at x2 = %g m", c->seg[il].hi);
      clu_solve(kept_r, kept_l, A, c->piv, X);                           /* X(top) = A^-1 T21(top) */
      grd_gemm(kept_r, kept_r, kept_l, 1.0, c->Rc, kept_r, X, kept_l, RY, kept_l, 0);          /* RY = R X(top) */
      grd_gemm(Mr - kept_r, kept_r, kept_l, 1.0, f.R22 + (size_t)kept_r * f.l22, f.l22, RY, kept_l, X + (size_t)kept_r * kept_l, kept_l, 1);
      grd_gemm(Ml, kept_r, kept_l, 1.0, f.T12, f.l22, RY, kept_l, Ri, kept_l, 1);       /* Rint = R11 + T12 R X */
    }
    if (ci >= 1) {                      /* R_i = E Rint E at the left end of segment il */
      const grd_seg *sg = &c->seg[il];
      double L = sg->hi - sg->lo;
      int p, q;
      for (p = 0; p < kept_l; p++) c->ev[p] = grd_expm(lev->beta[sg->off + p], L);
      for (p = 0; p < kept_l; p++)
        for (q = 0; q < kept_l; q++) c->Rc[p * kept_l + q] = cx_mul(cx_mul(c->ev[p], Ri[p * kept_l + q]), c->ev[q]);
    }
  }
  memset(lev->F, 0, sizeof(cx) * (size_t)c->mtot);  /* forward sweep */
  memset(lev->G, 0, sizeof(cx) * (size_t)c->mtot);
  lev->F[0] = grd_expm(kc, c->seg[0].xr);   /* exp(-i k X_0) */
  for (ci = 0; ci < c->n; ci++) {
    int il = c->cseg ? c->cseg[ci] : ci, ir = c->cseg ? c->cseg[ci + 1] : ci + 1;
    const grd_seg *sg = &c->seg[il];
    int kept_l = c->kept[il], p;
    double L = (ci == 0) ? 0.0 : sg->hi - sg->lo;
    for (p = 0; p < kept_l; p++) c->ev[p] = cx_mul(grd_expm(lev->beta[sg->off + p], L), lev->F[sg->off + p]);
    grd_gemv(sg->M, kept_l, c->Rint + c->roff[ci], kept_l, c->ev, lev->G + sg->off);
    grd_gemv(c->seg[ir].M, kept_l, c->X + c->xoff[ci], kept_l, c->ev, lev->F + c->seg[ir].off);
  }
  return SHW_OK;
}

/* The blocks of interface i of Part 13's model: its step's, small side
** first or second as the interface faces. */
static void grd_blocks(const void *ctx, int i, grd_iface *f)
{
  const grd_model *m = ctx;
  const grd_step *st = &m->step[m->istep[i]];
  if (m->lsmall[i]) { f->R11 = st->rSS; f->T21 = st->tBS; f->l11 = st->kept_s; f->R22 = st->rBB; f->T12 = st->tSB; f->l22 = st->kept_b; }
  else { f->R11 = st->rBB; f->T21 = st->tSB; f->l11 = st->kept_b; f->R22 = st->rSS; f->T12 = st->tBS; f->l22 = st->kept_s; }
}

/* grd_solve_freq: the amplitudes at frequency f into lev (allocated for m).
** Returns SHW_OK, SHW_EINPUT or SHW_ENUMERIC. */
static int grd_solve_freq(grd_model *m, double f, grd_lev *lev, char *err)
{
  int s, i, j, rc, nif = m->nseg - 1;
  double k, lneps = log(m->eps > 0.0 ? m->eps : GRD_EPS);
  cx *Rc = m->wk4;   /* R_{i+1}: kept_{i+1} x kept_{i+1}, row stride kept_{i+1} */
  cx kc;            /* k, complex with loss */
  if (!(f > 0.0 && f <= DBL_MAX)) return fail(err, SHW_EINPUT, "f must be a finite number > 0 [Hz]");
  k = 2.0 * PI * f / m->cs;
  if (!(k * m->h >= GRD_KHMIN && k * m->h <= GRD_KHMAX))
    return fail(err, SHW_EINPUT, "f = %g Hz: 2 pi f h / c_s = %g is outside [%g, %g]", f, k * m->h, GRD_KHMIN, GRD_KHMAX);
  kc = m->eta > 0.0 ? grd_kloss(k, m->eta) : cx_make(k, 0.0);
  for (s = 0; s < m->nseg; s++) {
    const grd_seg *sg = &m->seg[s];
    double L = sg->hi - sg->lo;
    for (j = 0; j < sg->M; j++)
      lev->beta[sg->off + j] = m->eta > 0.0 ? grd_beta_loss(kc, m->stride * j, sg->b - sg->a)
                                            : grd_beta(k, m->stride * j, sg->b - sg->a);
    if (s == 0) m->kept[s] = 1;                   /* only the incident wave arrives */
    else if (s == nif) m->kept[s] = 0;            /* nothing comes back from +infinity */
    else if (L == 0.0 || m->kall) m->kept[s] = sg->M;
    else {
      for (j = 0; j < sg->M && lev->beta[sg->off + j].im * L >= lneps; j++) {}
      m->kept[s] = j;
    }
  }
  for (i = 0; i < m->nstep; i++) m->step[i].kept_s = m->step[i].kept_b = 0;
  for (i = 0; i < nif; i++) {
    grd_step *st = &m->step[m->istep[i]];
    int ks = m->lsmall[i] ? m->kept[i] : m->kept[i + 1], kb = m->lsmall[i] ? m->kept[i + 1] : m->kept[i];
    if (ks > st->kept_s) st->kept_s = ks;
    if (kb > st->kept_b) st->kept_b = kb;
  }
  {                                  /* storage for this frequency's kept */
    size_t nx = 0, nr = 0;
    for (i = 0; i < m->nstep; i++) {
      grd_step *st = &m->step[i];
      size_t n = (size_t)(st->ms > st->mb ? st->ms : st->mb) * (st->kept_s > st->kept_b ? st->kept_s : st->kept_b);
      if (grd_step_reserve(st, n) != SHW_OK) return fail(err, SHW_ENOMEM, "out of memory");
    }
    for (i = 0; i < nif; i++) {
      m->xoff[i] = nx;
      m->roff[i] = nr;
      nx += (size_t)m->seg[i + 1].M * m->kept[i];
      nr += (size_t)m->seg[i].M * m->kept[i];
    }
    if (grd_grow(&m->X, &m->capx, nx) || grd_grow(&m->Rint, &m->capr, nr))
      return fail(err, SHW_ENOMEM, "out of memory");
  }
  for (i = 0; i < m->nstep; i++)
    if ((rc = grd_step_freq(m, &m->step[i], lev->beta, err)) != SHW_OK) return rc;
  {
    grd_chain c;
    c.n = nif; c.mtot = m->mtot; c.seg = m->seg; c.cseg = NULL; c.kept = m->kept;
    c.blocks = grd_blocks; c.ctx = m;
    c.X = m->X; c.Rint = m->Rint; c.xoff = m->xoff; c.roff = m->roff;
    c.Rc = Rc; c.A = m->wk2; c.RY = m->wk3; c.ev = m->ev; c.piv = m->piv;
    if ((rc = grd_cascade(&c, kc, lev, err)) != SHW_OK) return rc;
  }
  if (m->eta > 0.0) {                /* with loss: R, T referred to X_0 and X_last */
    grd_RT_loss(lev, NULL, m->nseg, m->eta, &lev->R, &lev->T);
    return SHW_OK;
  }
  grd_RT(lev, &m->seg[0], &m->seg[nif], m->stride, k * 2.0 * m->h);  /* power fractions */
  return SHW_OK;
}

/* ---------------------------------------------------------------------- */
/* Solutions and the public entry points                                  */
/* ---------------------------------------------------------------------- */
/*
** Truncation and extrapolation.  Because of the re-entrant corners at each
** step (u ~ r^(2/3)), the amplitudes converge algebraically, as M0^-2.  A
** negative M0 asks for Richardson extrapolation from |M0| and 2|M0|: the
** field is u = (4 u(2|M0|) - u(|M0|)) / 3, and R and T are the powers of
** the end amplitudes extrapolated alike, normalised to R + T = 1 (so that
** they stay in [0, 1] even where a sharp resonance defeats the
** extrapolation).  M0 = 0 is the default, -SHW_GRADED_M0.
*/

static void grd_lev_free(grd_lev *l)
{
  free(l->seg); free(l->beta); free(l->F); free(l->G);
  memset(l, 0, sizeof *l);
}

static int grd_lev_alloc(grd_lev *l, const grd_model *m)
{
  memset(l, 0, sizeof *l);
  l->M0 = m->M0;
  l->stride = m->stride;
  l->mtot = m->mtot;
  l->seg = malloc(sizeof(grd_seg) * (size_t)m->nseg);
  l->beta = malloc(sizeof(cx) * (size_t)m->mtot);
  l->F = malloc(sizeof(cx) * (size_t)m->mtot);
  l->G = malloc(sizeof(cx) * (size_t)m->mtot);
  if (!l->seg || !l->beta || !l->F || !l->G) { grd_lev_free(l); return SHW_ENOMEM; }
  memcpy(l->seg, m->seg, sizeof(grd_seg) * (size_t)m->nseg);
  return SHW_OK;
}

void shw_graded_free(shw_graded *g)
{
  if (!g) return;
  grd_lev_free(&g->lev[0]);
  grd_lev_free(&g->lev[1]);
  free(g);
}

/* The truncations asked for by M0: *nlev levels, M[0] (and M[1] = 2 M[0]). */
static int grd_levels(int M0, int *M, int *nlev, char *err)
{
  if (M0 == 0) M0 = -SHW_GRADED_M0;
  if (M0 > SHW_GRADED_M0MAX || -2 * M0 > SHW_GRADED_M0MAX)
    return fail(err, SHW_EINPUT, "M0 must be in [%d, %d] (0: the default, < 0: extrapolated)",
                -SHW_GRADED_M0MAX / 2, SHW_GRADED_M0MAX);
  M[0] = M0 > 0 ? M0 : -M0;
  M[1] = 2 * M[0];
  *nlev = M0 > 0 ? 1 : 2;
  return SHW_OK;
}

/* A solution object with its models (one per level) built for p. */
static int grd_prepare(const shw_plate *p, int M0, grd_model *mod, shw_graded **out, char *err)
{
  int M[2], nlev = 1, l, rc;
  shw_graded *g;
  if ((rc = grd_levels(M0, M, &nlev, err)) != SHW_OK) return rc;
  g = calloc(1, sizeof *g);
  if (!g) return fail(err, SHW_ENOMEM, "out of memory");
  g->nlev = nlev;
  g->h = p ? p->h : 0.0;
  for (l = 0; l < nlev; l++) {
    if ((rc = grd_model_build(&mod[l], p, M[l], 1, err)) != SHW_OK) break;
    if ((rc = grd_lev_alloc(&g->lev[l], &mod[l])) != SHW_OK) {
      grd_model_free(&mod[l]);
      rc = fail(err, rc, "out of memory");
      break;
    }
    g->nseg = mod[l].nseg;
  }
  if (rc != SHW_OK) {
    while (--l >= 0) grd_model_free(&mod[l]);
    shw_graded_free(g);
    return rc;
  }
  *out = g;
  return SHW_OK;
}

/* Solves every level of g at f. */
static int grd_solve_all(grd_model *mod, shw_graded *g, double f, char *err)
{
  int l, rc;
  for (l = 0; l < g->nlev; l++)
    if ((rc = grd_solve_freq(&mod[l], f, &g->lev[l], err)) != SHW_OK) return rc;
  g->f = f;
  g->k = 2.0 * PI * f / mod[0].cs;
  g->eta = mod[0].eta;
  g->R = g->lev[0].R;
  g->T = g->lev[0].T;
  if (g->nlev == 2 && mod[0].eta > 0.0) {  /* with loss (issue 10) */
    /* R, T of the extrapolated amplitudes, scaled to R + T = 1 - A with
    ** A extrapolated alike from the two levels' exact absorbed fractions */
    double a0 = 1.0 - g->lev[0].R - g->lev[0].T, a1 = 1.0 - g->lev[1].R - g->lev[1].T, A = (4.0 * a1 - a0) / 3.0, R, T;
    if (A < 0.0) A = 0.0;
    grd_RT_loss(&g->lev[0], &g->lev[1], g->nseg, mod[0].eta, &R, &T);
    if (R + T > 0.0) { g->R = R * (1.0 - A) / (R + T); g->T = T * (1.0 - A) / (R + T); }
  } else if (g->nlev == 2) {           /* powers of the extrapolated end amplitudes */
    const grd_lev *a = &g->lev[0], *b = &g->lev[1];
    const grd_seg *s0 = &a->seg[0], *s1 = &a->seg[g->nseg - 1];
    const grd_seg *t0 = &b->seg[0], *t1 = &b->seg[g->nseg - 1];
    double pr = 0.0, pt = 0.0, H = s0->b - s0->a;
    int j;
    for (j = 0; j < s0->M; j++) {
      cx be = a->beta[s0->off + j], A = a->G[s0->off + j], B = b->G[t0->off + j];
      cx e = cx_make((4.0 * B.re - A.re) / 3.0, (4.0 * B.im - A.im) / 3.0);
      if (be.re > 0.0) pr += be.re * grd_norm(a->stride * j, H) * (e.re * e.re + e.im * e.im);
    }
    for (j = 0; j < s1->M; j++) {
      cx be = a->beta[s1->off + j], A = a->F[s1->off + j], B = b->F[t1->off + j];
      cx e = cx_make((4.0 * B.re - A.re) / 3.0, (4.0 * B.im - A.im) / 3.0);
      if (be.re > 0.0) pt += be.re * grd_norm(a->stride * j, H) * (e.re * e.re + e.im * e.im);
    }
    /* the extrapolated amplitudes conserve power only to the truncation
    ** error squared; R + T = 1 is restored by normalising */
    if (pr + pt > 0.0) { g->R = pr / (pr + pt); g->T = pt / (pr + pt); }
  }
  return SHW_OK;
}

/* The edge basis (Part 13b) behind the same entry points. */
static int edg_wanted(int M0, int *n);
static int edg_solve(const shw_plate *p, double eta, double f, int n, shw_graded **out, char *err);

int shw_graded_solve(const shw_plate *p, double f, int M0, shw_graded **out, char *err)
{
  grd_model mod[2];
  shw_graded *g;
  int rc, l;
  if (edg_wanted(M0, &l)) return edg_solve(p, 0.0, f, l, out, err);
  if (!(f > 0.0 && f <= DBL_MAX)) return fail(err, SHW_EINPUT, "f must be a finite number > 0 [Hz]");
  if ((rc = grd_prepare(p, M0, mod, &g, err)) != SHW_OK) return rc;
  rc = grd_solve_all(mod, g, f, err);
  for (l = 0; l < g->nlev; l++) grd_model_free(&mod[l]);
  if (rc != SHW_OK) { shw_graded_free(g); return rc; }
  *out = g;
  return SHW_OK;
}

/* The segment of lev holding (x1, x2), or -1 when the point is outside the
** solid.  At an interface the segment whose cross-section holds x1 is
** chosen. */
static int grd_find(const grd_lev *lev, int nseg, double x1, double x2)
{
  int lo = 0, hi = nseg - 1, s;
  double tx = GRD_TOL * (fabs(x2) + lev->seg[0].b - lev->seg[0].a);  /* rounding of the edges */
  if (!(fabs(x1) <= DBL_MAX) || !(fabs(x2) <= DBL_MAX)) return -1;
  while (lo < hi) {                    /* the last s with seg[s].lo <= x2 (+ tx) */
    int mid = (lo + hi + 1) / 2;
    if (lev->seg[mid].lo <= x2 + tx) lo = mid; else hi = mid - 1;
  }
  for (s = lo; s >= 0; s--) {
    const grd_seg *sg = &lev->seg[s];
    double tol = GRD_TOL * (sg->b - sg->a);
    if (sg->hi < x2 - tx) break;
    if (x1 >= sg->a - tol && x1 <= sg->b + tol) return s;
  }
  return -1;
}

/* u at (x1, x2) in segment s of lev. */
static cx grd_field_lev(const grd_lev *lev, int s, double x1, double x2)
{
  const grd_seg *sg = &lev->seg[s];
  double H = sg->b - sg->a, ur = 0.0, ui = 0.0;
  int m;
  for (m = 0; m < sg->M; m++) {
    cx F = lev->F[sg->off + m], G = lev->G[sg->off + m], b = lev->beta[sg->off + m], t;
    double c = cos(lev->stride * m * PI * (x1 - sg->a) / H);
    t = cx_make(0.0, 0.0);
    if (F.re != 0.0 || F.im != 0.0) t = cx_mul(F, grd_expm(b, x2 - sg->xl));
    if (G.re != 0.0 || G.im != 0.0) t = cx_add(t, cx_mul(G, grd_expm(b, sg->xr - x2)));
    ur += c * t.re;
    ui += c * t.im;
  }
  return cx_make(ur, ui);
}

int shw_graded_field(const shw_graded *g, double x1, double x2, double *re, double *im, char *err)
{
  int s = grd_find(&g->lev[0], g->nseg, x1, x2);
  cx u;
  if (s < 0) return fail(err, SHW_EINPUT, "the point (x1, x2) = (%g, %g) m is outside the solid", x1, x2);
  u = grd_field_lev(&g->lev[0], s, x1, x2);
  if (g->nlev == 2) {
    cx u2 = grd_field_lev(&g->lev[1], s, x1, x2);
    u = cx_make((4.0 * u2.re - u.re) / 3.0, (4.0 * u2.im - u.im) / 3.0);
  }
  *re = u.re;
  *im = u.im;
  return SHW_OK;
}

void shw_graded_RT(const shw_graded *g, double *R, double *T)
{
  *R = g->R;
  *T = g->T;
}

double shw_graded_absorbed(const shw_graded *g)
{
  double a0;
  if (!(g->eta > 0.0)) return 0.0;
  a0 = grd_absorbed_lev(&g->lev[0], g->nseg, g->eta);
  if (g->nlev == 2) {                  /* extrapolated as grd_solve_all extrapolates 1 - R - T */
    double A = (4.0 * grd_absorbed_lev(&g->lev[1], g->nseg, g->eta) - a0) / 3.0;
    return A > 0.0 ? A : 0.0;
  }
  return a0;
}

/* What a sweep does with the solution at frequency i (0..nf-1): a visitor
** returning a status code (anything but SHW_OK stops the sweep). */
typedef int (*grd_visit)(void *ctx, int i, const shw_graded *g, char *err);

static int edg_sweep(const shw_plate *p, double eta, int n, double eps, int nf, const double *f, int nrx,
                     const double *x1, const double *x2, grd_visit visit, void *ctx, char *err);

/* grd_sweep: solves p at the nf frequencies f[] with the geometry prepared
** once, checks that the nrx points (x1[r], x2[r]) lie in the solid, and
** calls visit(ctx, i, g, err) after each solve.  eps > 0 replaces GRD_EPS
** (the weakest evanescent coupling kept across a segment): a relative
** error of about eps in exchange for smaller cascade matrices.  eta: the
** shear loss factor (issue 10), 0 lossless.  Same returns as
** shw_graded_sweep. */
static int grd_sweep_eta(const shw_plate *p, double eta, int M0, double eps, int nf, const double *f, int nrx,
                         const double *x1, const double *x2, grd_visit visit, void *ctx, char *err)
{
  grd_model mod[2];
  shw_graded *g;
  int rc = SHW_OK, i, r, l;
  if (!(eta >= 0.0 && eta <= 1.0)) return fail(err, SHW_EINPUT, "eta must be a number in [0, 1]");
  if (edg_wanted(M0, &l)) return edg_sweep(p, eta, l, eps, nf, f, nrx, x1, x2, visit, ctx, err);  /* with loss too */
  if (nf < 0 || nrx < 0 || (nf > 0 && !f) || (nrx > 0 && (!x1 || !x2)))
    return fail(err, SHW_EINPUT, "bad frequency or receiver list");
  if ((rc = grd_prepare(p, M0, mod, &g, err)) != SHW_OK) return rc;
  for (l = 0; l < g->nlev; l++) mod[l].eta = eta;
  if (eps > 0.0)
    for (l = 0; l < g->nlev; l++) mod[l].eps = eps;
  for (r = 0; r < nrx; r++)
    if (grd_find(&g->lev[0], g->nseg, x1[r], x2[r]) < 0) {
      rc = fail(err, SHW_EINPUT, "receiver %d at (x1, x2) = (%g, %g) m is outside the solid", r,
                x1[r], x2[r]);
      goto out;
    }
  for (i = 0; i < nf; i++) {
    if (!(f[i] > 0.0 && f[i] <= DBL_MAX)) {
      rc = fail(err, SHW_EINPUT, "f[%d] = %g must be a finite number > 0 [Hz]", i, f[i]);
      goto out;
    }
    if ((rc = grd_solve_all(mod, g, f[i], err)) != SHW_OK) goto out;
    if ((rc = visit(ctx, i, g, err)) != SHW_OK) goto out;
  }
out:
  for (l = 0; l < g->nlev; l++) grd_model_free(&mod[l]);
  shw_graded_free(g);
  return rc;
}

/* grd_sweep: grd_sweep_eta of the lossless plate. */
static int grd_sweep(const shw_plate *p, int M0, double eps, int nf, const double *f, int nrx, const double *x1,
                     const double *x2, grd_visit visit, void *ctx, char *err)
{
  return grd_sweep_eta(p, 0.0, M0, eps, nf, f, nrx, x1, x2, visit, ctx, err);
}

/* The outputs of shw_graded_sweep. */
typedef struct grd_sweep_out {
  int nrx;
  const double *x1, *x2;
  double *absu, *R, *T, *A;
} grd_sweep_out;

static int grd_visit_abs(void *ctx, int i, const shw_graded *g, char *err)
{
  grd_sweep_out *o = ctx;
  int r;
  (void)err;
  if (o->R) o->R[i] = g->R;
  if (o->T) o->T[i] = g->T;
  if (o->A) o->A[i] = shw_graded_absorbed(g);
  if (o->absu)
    for (r = 0; r < o->nrx; r++) {
      double re, im;
      (void)shw_graded_field(g, o->x1[r], o->x2[r], &re, &im, NULL);
      o->absu[(size_t)i * o->nrx + r] = hypot(re, im);
    }
  return SHW_OK;
}

int shw_graded_sweep(const shw_plate *p, int M0, int nf, const double *f, int nrx,
                     const double *x1, const double *x2, double *absu, double *R, double *T,
                     char *err)
{
  grd_sweep_out o;
  o.nrx = nrx; o.x1 = x1; o.x2 = x2; o.absu = absu; o.R = R; o.T = T; o.A = NULL;
  return grd_sweep(p, M0, 0.0, nf, f, nrx, x1, x2, grd_visit_abs, &o, err);
}

int shw_graded_sweep_eta(const shw_plate *p, double eta, int M0, int nf, const double *f, int nrx,
                         const double *x1, const double *x2, double *absu, double *R, double *T, char *err)
{
  grd_sweep_out o;
  o.nrx = nrx; o.x1 = x1; o.x2 = x2; o.absu = absu; o.R = R; o.T = T; o.A = NULL;
  return grd_sweep_eta(p, eta, M0, 0.0, nf, f, nrx, x1, x2, grd_visit_abs, &o, err);
}

int shw_graded_sweep_loss(const shw_plate *p, double eta, int M0, int nf, const double *f, int nrx,
                          const double *x1, const double *x2, double *absu, double *R, double *T, double *A, char *err)
{
  grd_sweep_out o;
  o.nrx = nrx; o.x1 = x1; o.x2 = x2; o.absu = absu; o.R = R; o.T = T; o.A = A;
  return grd_sweep_eta(p, eta, M0, 0.0, nf, f, nrx, x1, x2, grd_visit_abs, &o, err);
}

int shw_graded_solve_eta(const shw_plate *p, double eta, double f, int M0, shw_graded **out, char *err)
{
  grd_model mod[2];
  shw_graded *g;
  int rc, l;
  if (!(f > 0.0 && f <= DBL_MAX)) return fail(err, SHW_EINPUT, "f must be a finite number > 0 [Hz]");
  if (!(eta >= 0.0 && eta <= 1.0)) return fail(err, SHW_EINPUT, "eta must be a number in [0, 1]");
  if (eta == 0.0) return shw_graded_solve(p, f, M0, out, err);
  if (edg_wanted(M0, &l)) return edg_solve(p, eta, f, l, out, err);  /* the corner-exact steps with loss */
  if ((rc = grd_prepare(p, M0, mod, &g, err)) != SHW_OK) return rc;
  for (l = 0; l < g->nlev; l++) mod[l].eta = eta;
  rc = grd_solve_all(mod, g, f, err);
  for (l = 0; l < g->nlev; l++) grd_model_free(&mod[l]);
  if (rc != SHW_OK) { shw_graded_free(g); return rc; }
  *out = g;
  return SHW_OK;
}

/* ====================================================================== */
/* Part 13b. Corner-exact steps: the aperture-traction (edge) basis       */
/*           (issue 15, part 2)                                           */
/* ====================================================================== */
/*
** Why.  At a step the displacement is r^(2/3) near each re-entrant corner,
** so the cosine modes of Part 13 converge as M0^-2.  Here the unknown of
** each interface is the traction g(x1) = u,2 on its aperture S (the
** cross-section common to both sides; u,2 = 0 on the rest of either side's
** wall), expanded in functions that carry the corner behaviour.
**
** Geometry of an interface X between a left cross-section [aL, bL] and a
** right one [aR, bR] (nested or not; no zero-length segment is needed):
** S = [sa, sb] = [max(aL, aR), min(bL, bR)].  An end of S where the two
** walls differ is a 270-degree corner, g ~ r^(-1/3); an end where they
** coincide is a straight Neumann wall, across which the problem is
** reflected evenly.  With t the aperture coordinate,
**   both ends corners:  t = (x1 - c) / hw, c = (sa + sb)/2, hw = (sb - sa)/2;
**   one corner:         c = the wall, hw = sb - sa (the aperture and its
**                       mirror image), only even functions, overlaps halved;
** the functions are the two families (Gegenbauer weights)
**   psi_n  = (1 - t^2)^(-1/3) C_n^(1/6)(t)   (the r^(-1/3) term),
**   psi'_n = (1 - t^2)^(+1/3) C_n^(5/6)(t)   (the r^(+1/3) term),
** only even n when the problem is even in t (stride 2, or one corner).
**
** Each side's response.  With the waves a_m arriving at X and b_m leaving
** it (referred to X) in the modes phi_m = cos(m pi (x1 - a)/H) of a side,
** the traction projected on phi_m gives, on the left side,
**   -i beta_m N_m (a_m - b_m) = G_m,   G_m = int_S phi_m g   =>  b_m = a_m + D_m G_m,
** and on the right side b_m = a_m - D_m G_m, D_m = 1 / (i beta_m N_m).
** Displacement continuity on S tested with every aperture function q:
**   Z c = 2 (P^R a^R - P^L a^L),   Z = sum over both sides and ALL m of
**   P_qm P_q'm D_m,   P_qm = int_S psi_q phi_m dx1,   g = sum c_q psi_q.
** Z is complex symmetric; for real wavenumbers the evanescent terms are
** real, so the computed interface conserves power exactly (R + T = 1 to
** rounding at any truncation).  The S-matrix in the cascade modes follows:
**   R11 = I + D^L P^L^T Y_L,  T21 = -D^R P^R^T Y_L,
**   T12 = D^L P^L^T Y_R,      R22 = I - D^R P^R^T Y_R,
**   Y = Z^-1 [-2 P^L(:, kept_L)  2 P^R(:, kept_R)],
** with every outgoing mode m < M formed (for the field) although only the
** kept modes that reach the next interface enter the cascade of Part 13.
**
** The overlaps (Gegenbauer's integral, edge_F of Part 9): with
** kappa = m pi / H and z = kappa hw,
**   P_qm = fac hw Re[ e^{i kappa (c - a)} (-1)^n F_n^nu(z) ],
**   F_n^nu(z) = int (1 - t^2)^(nu - 1/2) C_n^nu(t) e^{-i z t} dt,
** fac = 1, or 1/2 for a reflected aperture.  They fall as m^-(nu + 1/2).
**
** The series over m (Kummer).  For evanescent m >= 1, D_m = 1/(kappa_m N_m)
** = (2/(m pi)) (1 - q^2)^-1/2, q = k H / (m pi): its k^0, k^2, k^4, k^6
** coefficients are summed over the tail j >= jz once per geometry (T0, T2),
** and the terms jz <= j < jk(k) (q > 1/8) are corrected to their exact
** value at each frequency, so Z is exact to q^8 of the tail.  T0's terms
** fall as m^-(2 + nu + nu'): its partial sums are averaged with Hann weights
** over EDG_NW windows (which removes their part oscillating with the
** corners' phases) placed where the overlaps are asymptotic, and fitted with
** S_inf - sum_i c_i x^-(1 + nu + nu' + i) (edg_side_build).
**
** Thin segments.  A segment whose modes beyond the truncation still reach
** its other end (exp(-kappa_M L) >= eps) is solved with the steps at both of
** its ends as one interface of the cascade: with e = exp(-i beta L) its
** displacement at the left end is sum D [-(1 + e^2) G1 + 2 e G2] / (1 - e^2) phi,
** at the right end sum D [-2 e G1 + (1 + e^2) G2] / (1 - e^2) phi, for every
** mode (e falls below rounding beyond m pi L / H = EDG_LN_COUPLE, after
** about 12.5 H / L modes); the two apertures' coefficients are solved
** together.
**
** Loss (issue 23).  With mu -> mu (1 + i eta) the wavenumber k = k0 /
** sqrt(1 + i eta) is complex (m->kc): beta_m takes Part 13's principal
** branch (edg_beta), D = 1 / (i beta N) is complex, the tails' series in k^2
** take the complex k^2, and the thin segments use their general formulas.
** Z stays complex symmetric and the Galerkin interface still conserves the
** flux (int conj(g) (u_L - u_R) = 0), but now an evanescent mode carries
** power: the modes j >= M that the apertures excite, left out of the
** cascade's amplitudes, add their power through X_0 and X_last to R, T and
** their dissipation to the absorbed power (edg_tail), summed exactly to
** EDG_JTAIL modes past the stored overlaps, beyond by the sides' own
** Kummer sums.
**
** The projections are those of the paper's Eqs. (12) and (14) (displacement
** on the aperture, traction on each side's whole wall), with the traction
** as the unknown.  M0 sets the field's modes (as in Part 13), the numbers of
** aperture functions (edg_counts) and the weakest coupling kept, 10^-M0.
*/

#define EDG_NUA (1.0 / 6.0)  /* weight exponent -1/3 = nu - 1/2: the r^(-1/3) traction */
#define EDG_NUB (5.0 / 6.0)  /* weight exponent +1/3: the next term of the corner expansion */
#define EDG_NFMAX 48         /* aperture functions of one interface */
#define EDG_J1 32            /* the tail T0 is fitted from windows of J1 terms each, J1 at least this */
#define EDG_NW 4             /* windows (the fit has EDG_NW - 1 powers) */
#define EDG_J1MAX 8192       /* ... and at most this (a corner within 1e-4 H of a wall: the fit then sees a wall) */
#define EDG_JTHMAX 65536     /* modes coupling the ends of a thin segment, at most (L > 2e-4 H) */
#define EDG_ZFAC 2.0         /* ... with J1 at least where z = EDG_ZFAC (nmax + 1)^2 */
#define EDG_ZDIST 60.0       /* ... and where kappa = m pi / H resolves the corners' distances to the walls */
#define EDG_JMARGIN 8        /* exact terms of Z beyond m = 8 k H / pi (every propagating mode) */
#define EDG_JCORR 1024       /* most terms corrected at one frequency (q <= 1/8 for k H up to about 400) */
#define EDG_NAMAX 24         /* most functions of the first family (more are ill-conditioned) */
#define EDG_NBMAX 3          /* most of the second: with 5, R + T - 1 reaches 6e-9 (case 1, 176 kHz) */
#define EDG_NK 4             /* powers k^0, k^2, k^4, k^6 of the tail: the rest is q^8 < 1e-7 of it */
#define EDG_JTAIL 64        /* with loss: modes beyond the stored overlaps summed exactly in the absorbed power */
#define EDG_LN_COUPLE 39.2   /* ln(1e17), rounded up: a mode with exp(-m pi L / H) below 1e-17 no longer couples the
                                two ends of a thin segment (below rounding) */

/* The aperture of one interface and its functions. */
typedef struct edg_ap {
  double c, hw, fac;      /* centre and half width of t, 1 or 1/2 (reflected) */
  int nf;                 /* functions q = 0..nf-1 */
  double nu[EDG_NFMAX];   /* family of function q: EDG_NUA or EDG_NUB */
  int n[EDG_NFMAX];       /* its Gegenbauer degree */
} edg_ap;

/* One side of an interface: a cross-section with the overlaps of its modes
** with the aperture functions and the tails of its impedance. */
typedef struct edg_side {
  double a, H;            /* cross-section a <= x1 <= a + H */
  edg_ap ap;
  int stride, jn, jz;     /* modes m = stride j; P stored for j < jn; Z exact for j < jz */
  double *P;              /* [nf * jn] P[q * jn + j] */
  int jt;                 /* ... and Pt[q * (jt - jn) + j - jn] for jn <= j < jt (the absorbed power's sums) */
  double *Pt;
  double *T0;             /* [nf * nf] the tail j >= jz of sum P P A */
  double *T2;             /* [(EDG_NK - 1) nf * nf] the tails of the powers k^2, k^4, ... of D (Kummer) */
  double zk;              /* the wavenumber of D and Zs below (valid when D is not NULL) */
  cx *Bt;                 /* with loss: [jt] the modes' beta at zk (edg_tail) */
  cx *D, *Zs;             /* [jn], [nf * nf] at zk: the modes' 1 / (i beta N) and the side's impedance
                             (edg_side_at; the types sharing the side share them, frequency by frequency) */
} edg_side;

/* One distinct interface of the cascade, its S-matrix: a step between
** two segments, or (comp) a thin segment with the steps at its two ends. */
typedef struct edg_type {
  int ident;              /* 1: equal cross-sections, S = identity */
  int comp;               /* 1: left | thin middle segment | right */
  int sl, sr, sm1, sm2;   /* sides: left, right; comp: the middle's at its left and right ends */
  int segl, segr, segm;   /* segments with these cross-sections (segm: comp only) */
  double L;               /* comp: length of the middle segment */
  int jth;                /* comp: middle modes j < jth couple its two ends */
  int kept_l, kept_r;     /* per frequency: columns formed (modes kept on the left, right) */
  size_t cap, capm;       /* entries allocated in each block, in FB and GB */
  cx *R11, *T21, *T12, *R22; /* [Ml*kept_l], [Mr*kept_l], [Ml*kept_r], [Mr*kept_r] */
  cx *FB, *GB;            /* comp: [Mm*(kept_l+kept_r)] the middle's amplitudes F, G from [a_l; a_r] */
  cx *Yc;                 /* with loss: [nf*(kept_l+kept_r)] the aperture coefficients c from [a_l; a_r] */
  size_t capy;
} edg_type;

typedef struct edg_model {
  double h, cs, eps;
  double eta;             /* shear loss factor (issue 23): mu (1 + i eta); 0 lossless */
  cx kc;                  /* per frequency: the wavenumber, complex with loss (grd_kloss) */
  int M0, nseg, stride, mtot, mmax, nside, ntype, jmax, nfmax, ncs;
  grd_seg *seg;           /* [nseg], no segment of zero length */
  int *cseg;              /* [ncs] the segments of the cascade (all but the thin ones) */
  int *ctype;             /* [ncs-1] the type of the cascade's interface ci */
  edg_side *side;
  edg_type *type;
  int *kept;              /* [nseg] per frequency: modes kept (as in grd_model) */
  size_t *xoff, *roff, capx, capr;
  cx *X, *Rint;
  cx *wk1, *wk2, *wk3, *ev, *wj; /* work */
  int *piv;
} edg_model;

/* The aperture functions at truncation M0: na of the first family and nb
** of the second (counting only the parities kept). */
#define EDG_NA0 3      /* functions of the first family below M0 = EDG_M0STEP, */
#define EDG_NB0 1      /* ... and of the second */
#define EDG_M0STEP 16  /* one more of each per 16 plate modes: --M0 refines the apertures with the field */
static void edg_counts(int M0, int *na, int *nb)
{
  *na = EDG_NA0 + M0 / EDG_M0STEP;
  *nb = EDG_NB0 + M0 / EDG_M0STEP;
  if (*nb > EDG_NBMAX) *nb = EDG_NBMAX;
  if (*na + *nb > EDG_NFMAX) { *na = EDG_NFMAX / 2; *nb = EDG_NFMAX - *na; }
}

/* Sets up the aperture between cross-sections L and R; returns 0 when they
** are equal (no aperture: the identity). even: the problem is even about
** the centre of a two-corner aperture. */
static int edg_ap_setup(const grd_seg *L, const grd_seg *R, int M0, int even, int extra, edg_ap *ap)
{
  double sa = fmax(L->a, R->a), sb = fmin(L->b, R->b), tol = GRD_TOL * (sb - sa);
  int lowc = fabs(L->a - R->a) > tol, upc = fabs(L->b - R->b) > tol, na, nb, fam, n, q = 0;
  if (!lowc && !upc) return 0;
  if (lowc && upc) { ap->c = 0.5 * (sa + sb); ap->hw = 0.5 * (sb - sa); ap->fac = 1.0; }
  else { ap->c = lowc ? sb : sa; ap->hw = sb - sa; ap->fac = 0.5; even = 1; }
  edg_counts(M0, &na, &nb);
  na += extra;
  if (na > EDG_NAMAX) na = EDG_NAMAX;
  for (fam = 0; fam < 2; fam++)
    for (n = 0; n < (fam ? nb : na) * (even ? 2 : 1); n += even ? 2 : 1) {
      ap->nu[q] = fam ? EDG_NUB : EDG_NUA;
      ap->n[q++] = n;
    }
  ap->nf = q;
  return 1;
}

/* out[q] = P_qm for mode m of the cross-section [a, a + H]; F is work for
** 4 EDG_NFMAX entries (degrees n < 2 EDG_NFMAX of each family). */
static void edg_overlaps(const edg_ap *ap, double a, double H, int m, double *out, cx *F)
{
  double kap = m * PI / H, z = kap * ap->hw, ph = kap * (ap->c - a);
  cx e = cx_make(cos(ph), sin(ph));
  int q, fam, nmax[2] = {-1, -1};
  for (q = 0; q < ap->nf; q++) {
    fam = ap->nu[q] != EDG_NUA;
    if (ap->n[q] > nmax[fam]) nmax[fam] = ap->n[q];
  }
  if (nmax[0] >= 0) edge_F(EDG_NUA, nmax[0], z, F);
  if (nmax[1] >= 0) edge_F(EDG_NUB, nmax[1], z, F + 2 * EDG_NFMAX);
  for (q = 0; q < ap->nf; q++) {
    cx Fn = F[(ap->nu[q] != EDG_NUA) * 2 * EDG_NFMAX + ap->n[q]];
    double s = (ap->n[q] % 2) ? -1.0 : 1.0;
    out[q] = ap->fac * ap->hw * s * (e.re * Fn.re - e.im * Fn.im);
  }
}

/* Solves the n x n system A x = b (row-major, n <= EDG_NW) in place by
** Gaussian elimination with partial pivoting; b becomes x. */
static void edg_small_solve(int n, double *A, double *b)
{
  int i, j, k;
  for (k = 0; k < n; k++) {
    int p = k;
    for (i = k + 1; i < n; i++) if (fabs(A[i * n + k]) > fabs(A[p * n + k])) p = i;
    if (p != k) {
      double t;
      for (j = 0; j < n; j++) { t = A[k * n + j]; A[k * n + j] = A[p * n + j]; A[p * n + j] = t; }
      t = b[k]; b[k] = b[p]; b[p] = t;
    }
    for (i = k + 1; i < n; i++) {
      double f = A[i * n + k] / A[k * n + k];
      for (j = k; j < n; j++) A[i * n + j] -= f * A[k * n + j];
      b[i] -= f * b[k];
    }
  }
  for (k = n - 1; k >= 0; k--) {
    for (j = k + 1; j < n; j++) b[k] -= A[k * n + j] * b[j];
    b[k] /= A[k * n + k];
  }
}

/* Builds the overlaps and the tails of side sd (a, H, ap, stride, jn, jz
** set).  T0: the partial sums S(t) of its first t terms are averaged with
** Hann weights over EDG_NW windows of terms [J1 (1 + c), J1 (2 + c)], which
** suppresses their oscillating part (the corners' phases), and the averages
** are fitted with S_inf - sum_i c_i x^-(p1 + i), i < EDG_NW - 1, averaged
** alike (x = m + stride/2, p1 = 1 + nu + nu').  J1 is where the overlaps are
** asymptotic: z = m pi hw / H is EDG_ZFAC (nmax + 1)^2 (Hankel's regime for
** degree nmax), and m pi dist / H is EDG_ZDIST for the distance dist of an
** end of t's interval to a wall of this side (a corner near a wall).
** Returns SHW_OK or SHW_ENOMEM. */
static int edg_side_build(edg_side *sd)
{
  int nf = sd->ap.nf, J1, jt, j, q, r, c, e, i, nmax = 0;
  size_t n2 = (size_t)nf * nf;
  double *o = malloc(sizeof(double) * EDG_NFMAX), *S = malloc(sizeof(double) * (EDG_NW + 1) * n2);
  cx *F = malloc(sizeof(cx) * 4 * EDG_NFMAX);
  double W[EDG_NW], X[EDG_NW][3][EDG_NW - 1];   /* [window][exponent class][power] */
  for (q = 0; q < nf; q++) if (sd->ap.n[q] > nmax) nmax = sd->ap.n[q];
  {
    double jz1 = EDG_ZFAC * (nmax + 1.0) * (nmax + 1.0) * sd->H / (PI * sd->ap.hw * sd->stride), dmin = HUGE_VAL;
    double ends[2], walls[2];
    int i1, i2;
    ends[0] = sd->ap.c - sd->ap.hw; ends[1] = sd->ap.c + sd->ap.hw;
    walls[0] = sd->a; walls[1] = sd->a + sd->H;
    for (i1 = 0; i1 < 2; i1++)
      for (i2 = 0; i2 < 2; i2++) {
        double dd = fabs(ends[i1] - walls[i2]);
        if (dd > GRD_TOL * sd->H && dd < dmin) dmin = dd;
      }
    if (dmin < HUGE_VAL) jz1 = fmax(jz1, EDG_ZDIST * sd->H / (PI * dmin * sd->stride));
    J1 = jz1 > EDG_J1 ? (jz1 < EDG_J1MAX ? (int)ceil(jz1) : EDG_J1MAX) : EDG_J1;
  }
  jt = sd->jz + (EDG_NW + 1) * J1;
  if (jt < sd->jn) jt = sd->jn;
  sd->P = malloc(sizeof(double) * (size_t)nf * sd->jn);
  sd->jt = jt < sd->jn + EDG_JTAIL ? jt : sd->jn + EDG_JTAIL;
  sd->Pt = malloc(sizeof(double) * ((size_t)nf * (sd->jt - sd->jn) + 1));
  sd->T0 = calloc(n2, sizeof(double));
  sd->T2 = calloc((EDG_NK - 1) * n2, sizeof(double));
  if (!o || !S || !F || !sd->P || !sd->Pt || !sd->T0 || !sd->T2) { free(o); free(S); free(F); return SHW_ENOMEM; }
  memset(S, 0, sizeof(double) * (EDG_NW + 1) * n2);  /* the running sum, then the window averages */
  memset(X, 0, sizeof X);
  memset(W, 0, sizeof W);
  for (j = 0; j < jt; j++) {
    int m = sd->stride * j, t = j - sd->jz + 1;
    edg_overlaps(&sd->ap, sd->a, sd->H, m, o, F);
    if (j < sd->jn)
      for (q = 0; q < nf; q++) sd->P[(size_t)q * sd->jn + j] = o[q];
    else if (j < sd->jt)
      for (q = 0; q < nf; q++) sd->Pt[(size_t)q * (sd->jt - sd->jn) + j - sd->jn] = o[q];
    if (t < 1) continue;
    {
      /* D = (2 / (m pi)) (1 - q^2)^-1/2, q = k H / (m pi): A = 2 / (m pi), then the
      ** coefficients of k^2, k^4, ...: A binom(2i, i) / 4^i (H / (m pi))^(2i) */
      double A = 2.0 / (m * PI), B[EDG_NK], g = sd->H / (m * PI);
      int ik;
      B[0] = A;
      for (ik = 1; ik < EDG_NK; ik++) B[ik] = B[ik - 1] * g * g * (2.0 * ik - 1.0) / (2.0 * ik);
      for (q = 0; q < nf; q++)
        for (r = 0; r < nf; r++) {
          double pp = o[q] * o[r];
          S[q * nf + r] += pp * A;
          for (ik = 1; ik < EDG_NK; ik++) sd->T2[(size_t)(ik - 1) * n2 + q * nf + r] += pp * B[ik];
        }
    }
    c = t / J1 - 1;                            /* window c: t in [J1 (1 + c), J1 (2 + c)] */
    if (c >= 0 && c < EDG_NW && t > J1 * (1 + c)) {
      double w = sin(PI * (t - J1 * (1 + c)) / J1), x = m + 0.5 * sd->stride;
      w *= w;
      W[c] += w;
      for (q = 0; q < (int)n2; q++) S[(size_t)(c + 1) * n2 + q] += w * S[q];
      for (e = 0; e < 3; e++)
        for (i = 0; i < EDG_NW - 1; i++) X[c][e][i] += w * pow(x, -(1.0 + 2.0 * EDG_NUA + e * (EDG_NUB - EDG_NUA) + i));
    }
  }
  for (q = 0; q < nf; q++)           /* the fit, one entry at a time */
    for (r = q; r < nf; r++) {
      double A[EDG_NW * EDG_NW], b[EDG_NW];
      e = (sd->ap.nu[q] != EDG_NUA) + (sd->ap.nu[r] != EDG_NUA);
      for (c = 0; c < EDG_NW; c++) {
        A[c * EDG_NW] = 1.0;
        for (i = 0; i < EDG_NW - 1; i++) A[c * EDG_NW + 1 + i] = -X[c][e][i] / W[c];
        b[c] = S[(size_t)(c + 1) * n2 + q * nf + r] / W[c];
      }
      edg_small_solve(EDG_NW, A, b);
      sd->T0[q * nf + r] = sd->T0[r * nf + q] = b[0];
    }
  free(o); free(S); free(F);
  return SHW_OK;
}

/* jk(k): the terms of side sd's impedance summed exactly at wavenumber k,
** beyond which q = k H / (m pi) <= 1/8 (the k^2 series of the tails holds). */
static int edg_jk(const edg_side *sd, double k)
{
  int j = (int)ceil(8.0 * k * sd->H / PI / sd->stride) + EDG_JMARGIN;
  return j > sd->jz ? j : sd->jz;
}

static void edg_model_free(edg_model *m)
{
  int i;
  if (m->side)
    for (i = 0; i < m->nside; i++) { free(m->side[i].P); free(m->side[i].Pt); free(m->side[i].Bt); free(m->side[i].T0); free(m->side[i].T2); free(m->side[i].D); free(m->side[i].Zs); }
  if (m->type)
    for (i = 0; i < m->ntype; i++) {
      edg_type *t = &m->type[i];
      free(t->R11); free(t->T21); free(t->T12); free(t->R22); free(t->FB); free(t->GB); free(t->Yc);
    }
  free(m->seg); free(m->cseg); free(m->ctype); free(m->side); free(m->type); free(m->kept);
  free(m->xoff); free(m->roff); free(m->X); free(m->Rint);
  free(m->wk1); free(m->wk2); free(m->wk3); free(m->ev); free(m->wj); free(m->piv);
  memset(m, 0, sizeof *m);
}

/* The side (cross-section sg, aperture ap) with overlaps stored for at
** least jneed modes, in m's list: found (rebuilt if it stores fewer) or
** added.  Returns its index, or -1 if out of memory. */
static int edg_side_get(edg_model *m, const grd_seg *sg, const edg_ap *ap, double kmax, int jneed)
{
  double H = sg->b - sg->a;
  int i, jz;
  edg_side *sd = NULL;
  for (i = 0; i < m->nside; i++) {
    edg_side *o = &m->side[i];
    if (o->a == sg->a && o->H == H && o->ap.c == ap->c && o->ap.hw == ap->hw && o->ap.fac == ap->fac && o->ap.nf == ap->nf) {
      if (o->jn >= jneed) return i;
      sd = o;                                  /* too few overlaps stored: build again */
      free(sd->P); free(sd->Pt); free(sd->Bt); free(sd->T0); free(sd->T2); free(sd->D); free(sd->Zs);
      break;
    }
  }
  if (!sd) sd = &m->side[i = m->nside++];
  memset(sd, 0, sizeof *sd);
  sd->a = sg->a;
  sd->H = H;
  sd->ap = *ap;
  sd->stride = m->stride;
  /* the tails start at jz (independent of frequency, so that a sweep and a
  ** single solve agree to the last bit); up to jk(k) >= jz the terms are
  ** corrected at each frequency (edg_addZ), and overlaps are stored to jk(kmax) */
  sd->jz = sg->M > EDG_JMARGIN ? sg->M : EDG_JMARGIN;
  jz = edg_jk(sd, kmax);
  sd->jn = jz > jneed ? jz : jneed;
  if (edg_side_build(sd) != SHW_OK) return -1;
  return i;
}

/* The key of a cascade interface: cross-sections left, middle (or 0 0),
** right, and the middle's length (or -1). */
typedef struct edg_key { double k[7]; int i; } edg_key;

static int edg_key_cmp(const void *pa, const void *pb)
{
  const edg_key *a = pa, *b = pb;
  int t;
  for (t = 0; t < 7; t++)
    if (a->k[t] != b->k[t]) return a->k[t] < b->k[t] ? -1 : 1;
  return (a->i > b->i) - (a->i < b->i);
}

/* edg_model_build's first step: the segments of p (zero-length ones and
** slivers dropped) with their modes for truncation M0 and offsets; kmax the
** largest wavenumber.  SHW_OK, or grd_segments' error, or SHW_EINPUT for a
** stub too tall. */
static int edg_model_segments(edg_model *m, const shw_plate *p, int M0, double kmax, char *err)
{
  int rc, s, ns;
  if ((rc = grd_segments(p, &m->seg, &ns, err)) != SHW_OK) return rc;
  m->nseg = 0;
  m->stride = m->stride == 1 ? 1 : 2;          /* preset 1 (edg_model_build_all): every mode, even or odd */
  for (s = 0; s < ns; s++)
    if (m->seg[s].a != -m->seg[s].b) m->stride = 1;
  for (s = 0; s < ns; s++) {                   /* drop the zero-length intersections, and slivers */
    const grd_seg *g = &m->seg[s];             /* (L < 2e-4 H: more than EDG_JTHMAX modes would couple their ends) */
    if (s == 0 || s == ns - 1 || (g->hi - g->lo) * PI * EDG_JTHMAX * m->stride > EDG_LN_COUPLE * (g->b - g->a))
      m->seg[m->nseg++] = *g;
  }
  for (s = 0; s < m->nseg; s++) {
    grd_seg *g = &m->seg[s];
    double H = g->b - g->a, q = M0 * H / (2.0 * p->h);
    if (!(q <= 1e5) || !(kmax * H <= 1e5))
      return fail(err, SHW_EINPUT, "a stub is too tall: %g m is more than 1e5 / M0 plate thicknesses (or wavelengths)", H);
    g->M = (int)ceil(q - 1e-9);
    if (g->M < 1) g->M = 1;
    if (m->stride == 2) g->M = (g->M + 1) / 2;
    g->off = m->mtot;
    m->mtot += g->M;
    if (g->M > m->mmax) m->mmax = g->M;
    g->xl = (s == 0) ? g->hi : g->lo;
    g->xr = (s == m->nseg - 1) ? g->lo : g->hi;
  }
  return SHW_OK;
}

/* edg_model_build's second step: the segments of the cascade, m->cseg[0..
** ncs), all but the isolated thin ones (mode M still reaches the other end,
** exp(-kappa_M L) >= e^lneps), and the per-interface arrays.  SHW_OK or
** SHW_ENOMEM. */
static int edg_model_chain(edg_model *m, double lneps)
{
  int s, *thin = calloc((size_t)m->nseg, sizeof(int));
  m->cseg = malloc(sizeof(int) * (size_t)m->nseg);
  if (!thin || !m->cseg) { free(thin); return SHW_ENOMEM; }
  for (s = 1; s + 1 < m->nseg; s++) {          /* thin: mode M still reaches the other end */
    const grd_seg *g = &m->seg[s];
    double H = g->b - g->a, kc = m->stride * g->M * PI / H;
    thin[s] = -kc * (g->hi - g->lo) >= lneps;
  }
  for (s = 1; s + 1 < m->nseg; s++)            /* only isolated ones (a rule symmetric in x2) */
    if (thin[s] && (thin[s - 1] || thin[s + 1])) thin[s] = 2;
  for (s = 1; s + 1 < m->nseg; s++) thin[s] = thin[s] == 1;
  for (s = 0; s < m->nseg; s++)
    if (!thin[s]) m->cseg[m->ncs++] = s;
  free(thin);
  m->ctype = malloc(sizeof(int) * (size_t)(m->ncs - 1));
  m->xoff = malloc(sizeof(size_t) * (size_t)(m->ncs - 1));
  m->roff = malloc(sizeof(size_t) * (size_t)(m->ncs - 1));
  m->kept = malloc(sizeof(int) * (size_t)m->nseg);
  return m->ctype && m->xoff && m->roff && m->kept ? SHW_OK : SHW_ENOMEM;
}

/* edg_model_build's third step: the interfaces of the chain sorted by their
** key (the cross-sections on both sides and the thin one between), equal
** keys sharing one type: m->ctype, m->ntype.  SHW_OK or SHW_ENOMEM. */
static int edg_model_types(edg_model *m)
{
  int ci, s;
  edg_key *keys = malloc(sizeof(edg_key) * (size_t)(m->ncs - 1));
  if (!keys) return SHW_ENOMEM;
  for (ci = 0; ci + 1 < m->ncs; ci++) {
    const grd_seg *L = &m->seg[m->cseg[ci]], *R = &m->seg[m->cseg[ci + 1]];
    int comp = m->cseg[ci + 1] == m->cseg[ci] + 2;
    const grd_seg *B = comp ? &m->seg[m->cseg[ci] + 1] : NULL;
    keys[ci].k[0] = L->a; keys[ci].k[1] = L->b;
    keys[ci].k[2] = comp ? B->a : 0.0; keys[ci].k[3] = comp ? B->b : 0.0;
    keys[ci].k[4] = R->a; keys[ci].k[5] = R->b;
    keys[ci].k[6] = comp ? B->hi - B->lo : -1.0;
    keys[ci].i = ci;
  }
  qsort(keys, m->ncs - 1, sizeof(edg_key), edg_key_cmp);
  for (ci = 0; ci + 1 < m->ncs; ci++) {      /* equal keys (all but the index) share a type */
    int same = ci > 0;
    for (s = 0; same && s < 7; s++) same = keys[ci - 1].k[s] == keys[ci].k[s];
    if (!same) m->ntype++;
    m->ctype[keys[ci].i] = m->ntype - 1;
  }
  free(keys);
  return SHW_OK;
}

/* edg_model_build's fourth step: each type's apertures and sides (shared
** between types through edg_side_get), for truncation M0 up to kmax.
** SHW_OK or SHW_ENOMEM. */
static int edg_model_sides(edg_model *m, int M0, double kmax)
{
  int i, ci;
  m->type = calloc((size_t)m->ntype, sizeof(edg_type));
  m->side = calloc(4 * (size_t)m->ntype, sizeof(edg_side));
  if (!m->type || !m->side) return SHW_ENOMEM;
  for (i = 0; i < m->ntype; i++) m->type[i].segl = -1;
  for (ci = 0; ci + 1 < m->ncs; ci++) {
    edg_type *t = &m->type[m->ctype[ci]];
    edg_ap ap, ap2;
    int il = m->cseg[ci], ir = m->cseg[ci + 1];
    if (t->segl >= 0) continue;
    t->segl = il;
    t->segr = ir;
    memset(&ap, 0, sizeof ap);
    memset(&ap2, 0, sizeof ap2);
    if (ir == il + 2) {                        /* left | thin | right */
      const grd_seg *B = &m->seg[il + 1];
      double H = B->b - B->a;
      t->comp = 1;
      t->segm = il + 1;
      t->L = B->hi - B->lo;
      /* modes with exp(-m pi L / H) >= 1e-17 couple the two ends (all below rounding beyond) */
      t->jth = EDG_LN_COUPLE * H / (PI * t->L * m->stride) < EDG_JTHMAX ? (int)ceil(EDG_LN_COUPLE * H / (PI * t->L * m->stride)) + 2
                                                                        : EDG_JTHMAX;
      if (t->jth < B->M) t->jth = B->M;
      edg_ap_setup(&m->seg[il], B, M0, m->stride == 2, M0 / 2, &ap);
      edg_ap_setup(B, &m->seg[ir], M0, m->stride == 2, M0 / 2, &ap2);
      if (ap.nf + ap2.nf > m->nfmax) m->nfmax = ap.nf + ap2.nf;
      if ((t->sl = edg_side_get(m, &m->seg[il], &ap, kmax, 0)) < 0) return SHW_ENOMEM;
      if ((t->sm1 = edg_side_get(m, B, &ap, kmax, t->jth)) < 0) return SHW_ENOMEM;
      if ((t->sm2 = edg_side_get(m, B, &ap2, kmax, t->jth)) < 0) return SHW_ENOMEM;
      if ((t->sr = edg_side_get(m, &m->seg[ir], &ap2, kmax, 0)) < 0) return SHW_ENOMEM;
      continue;
    }
    t->ident = !edg_ap_setup(&m->seg[il], &m->seg[ir], M0, m->stride == 2, 0, &ap);
    if (t->ident) continue;
    if (ap.nf > m->nfmax) m->nfmax = ap.nf;
    if ((t->sl = edg_side_get(m, &m->seg[il], &ap, kmax, 0)) < 0) return SHW_ENOMEM;
    if ((t->sr = edg_side_get(m, &m->seg[ir], &ap, kmax, 0)) < 0) return SHW_ENOMEM;
  }
  for (i = 0; i < m->nside; i++)
    if (m->side[i].jn > m->jmax) m->jmax = m->side[i].jn;
  return SHW_OK;
}

/* edg_model_build: the segments (zero-length ones removed), the thin ones
** (segments whose modes beyond the truncation still couple their two ends,
** exp(-kappa_M L) >= eps: they are solved with the steps at both of their
** ends as one interface), the distinct interfaces with their apertures and
** sides, for truncation M0 and frequencies up to fmax.  Same returns as
** grd_model_build. */
static int edg_model_build_all(edg_model *m, const shw_plate *p, int M0, double fmax, double eps, int all, char *err);
static int edg_model_build(edg_model *m, const shw_plate *p, int M0, double fmax, double eps, char *err)
{
  return edg_model_build_all(m, p, M0, fmax, eps, 0, err);
}

/* edg_model_build_all: edg_model_build; all = 1 keeps the odd modes of a
** plate symmetric in x1 too (stride 1: Part 16b's cell S-matrices). */
static int edg_model_build_all(edg_model *m, const shw_plate *p, int M0, double fmax, double eps, int all, char *err)
{
  int rc;
  double kmax;
  memset(m, 0, sizeof *m);
  m->stride = all ? 1 : 2;
  if ((rc = shw_plate_check(p, err)) != SHW_OK) return rc;
  if (M0 < 1 || M0 > SHW_GRADED_M0MAX) return fail(err, SHW_EINPUT, "M0 must be in [1, %d]", SHW_GRADED_M0MAX);
  m->h = p->h;
  m->cs = sqrt(p->mu / p->rho);
  m->M0 = M0;
  /* the weakest evanescent coupling kept in the cascade: 10^-M0, at least GRD_EPS (and eps) */
  m->eps = pow(10.0, -M0);
  if (m->eps < GRD_EPS) m->eps = GRD_EPS;
  if (m->eps < eps) m->eps = eps;
  kmax = 2.0 * PI * fmax / m->cs;
  if ((rc = edg_model_segments(m, p, M0, kmax, err)) != SHW_OK) {
    edg_model_free(m);
    return rc;
  }
  if (edg_model_chain(m, log(m->eps)) != SHW_OK || edg_model_types(m) != SHW_OK || edg_model_sides(m, M0, kmax) != SHW_OK)
    goto oom;
  assert(m->ncs >= 1 && m->ncs <= m->nseg && m->ntype <= m->ncs - 1);  /* the chain keeps both ends; a type per interface at most */
  {
    size_t nw = (size_t)(m->nfmax + 1) * (2 * m->mmax + 2 + m->nfmax), nk = (size_t)m->mmax * m->mmax + 1;
    m->wk1 = malloc(sizeof(cx) * (nw > nk ? nw : nk));
    m->wk2 = malloc(sizeof(cx) * (nw > nk ? nw : nk));
    m->wk3 = malloc(sizeof(cx) * (nw > nk ? nw : nk));
    m->ev = malloc(sizeof(cx) * (size_t)(4 * m->mmax + 4));
    m->wj = malloc(sizeof(cx) * (size_t)(2 * m->jmax + 2));
    m->piv = malloc(sizeof(int) * (size_t)(m->mmax + m->nfmax + 1));
    if (!m->wk1 || !m->wk2 || !m->wk3 || !m->ev || !m->wj || !m->piv) goto oom;
  }
  return SHW_OK;
oom:
  edg_model_free(m);
  return fail(err, SHW_ENOMEM, "out of memory for M0 = %d", M0);
}

/* beta_m of a cross-section of height H for m's wavenumber: Part 13's
** grd_beta at real k, grd_beta_loss at the complex m->kc with loss. */
static cx edg_beta(const edg_model *m, double k, int mm, double H)
{
  return m->eta > 0.0 ? grd_beta_loss(m->kc, mm, H) : grd_beta(k, mm, H);
}

/* D[j] = 1 / (i beta_j N_j) for the modes j < n of a cross-section of
** height H at wavenumber k (beta as in Part 13; with loss, edg_beta). */
static void edg_D(const edg_model *m, double k, int stride, double H, int n, cx *D, cx *B)
{
  int j;
  if (m->eta > 0.0) {
    for (j = 0; j < n; j++) {                   /* 1 / (i beta N) = (-Im beta - i Re beta) / (|beta|^2 N) */
      cx b = edg_beta(m, k, stride * j, H);
      double s = 1.0 / ((b.re * b.re + b.im * b.im) * grd_norm(stride * j, H));
      B[j] = b;
      D[j] = cx_make(-b.im * s, -b.re * s);
    }
    return;
  }
  for (j = 0; j < n; j++) {
    cx b = grd_beta(k, stride * j, H);          /* 1 / (i beta) = (-Im beta - i Re beta) / |beta|^2 */
    double s = 1.0 / ((b.re * b.re + b.im * b.im) * grd_norm(stride * j, H));
    D[j] = cx_make(-b.im * s, -b.re * s);
  }
}

/* The side's D[j] = 1 / (i beta_j N_j) (j < jn) and impedance Zs at
** wavenumber k, computed once per k (the types that share the side reuse
** them): Zs_qr = sum over ALL modes of P_qj P_rj D_j, the modes j < jz
** exactly, the rest as the tails' series in k^2, whose exact value replaces
** it for jz <= j < jk(k).  Returns 0, or SHW_ENOMEM. */
static int edg_side_at(const edg_model *m, edg_side *sd, double k)
{
  int nf = sd->ap.nf, q, r, j, jk = edg_jk(sd, k);
  cx dc[EDG_JCORR], k2c = cx_make(0.0, 0.0);
  const cx *D;
  if (sd->D && sd->zk == k) return 0;
  if (!sd->D) {
    sd->D = malloc(sizeof(cx) * (size_t)(sd->jt > sd->jn ? sd->jt : sd->jn));
    sd->Zs = malloc(sizeof(cx) * (size_t)nf * nf);
    sd->Bt = m->eta > 0.0 ? malloc(sizeof(cx) * (size_t)sd->jt) : NULL;
    if (!sd->D || !sd->Zs || (m->eta > 0.0 && !sd->Bt)) {
      free(sd->D); free(sd->Zs); free(sd->Bt);
      sd->D = sd->Zs = sd->Bt = NULL;
      return SHW_ENOMEM;
    }
  }
  edg_D(m, k, m->stride, sd->H, m->eta > 0.0 ? sd->jt : sd->jn, sd->D, sd->Bt);  /* with loss to jt (edg_tail) */
  D = sd->D;
  if (jk > sd->jz + EDG_JCORR) jk = sd->jz + EDG_JCORR;
  if (m->eta > 0.0) k2c = cx_mul(m->kc, m->kc);
  for (j = sd->jz; j < jk; j++) {              /* D_j minus its series A + k^2 B + ... */
    double mm = sd->stride * j, A = 2.0 / (mm * PI), g = sd->H / (mm * PI), t = A, sum = A;
    int ik;
    if (m->eta > 0.0) {                        /* the same series in the complex k^2 */
      cx tc = cx_make(A, 0.0), sc = tc;
      for (ik = 1; ik < EDG_NK; ik++) {
        tc = cx_mul(tc, cx_scale(k2c, g * g * (2.0 * ik - 1.0) / (2.0 * ik)));
        sc = cx_add(sc, tc);
      }
      dc[j - sd->jz] = cx_make(D[j].re - sc.re, D[j].im - sc.im);
      continue;
    }
    for (ik = 1; ik < EDG_NK; ik++) {
      t *= k * k * g * g * (2.0 * ik - 1.0) / (2.0 * ik);
      sum += t;
    }
    dc[j - sd->jz] = cx_make(D[j].re - sum, D[j].im);
  }
  for (q = 0; q < nf; q++) {
    const double *pq = sd->P + (size_t)q * sd->jn;
    for (r = q; r < nf; r++) {
      const double *pr = sd->P + (size_t)r * sd->jn;
      double re = sd->T0[q * nf + r], im = 0.0, k2i = 1.0;
      int ik;
      if (m->eta > 0.0) {                      /* the tails' powers of the complex k^2 */
        cx kp = cx_make(1.0, 0.0);
        for (ik = 1; ik < EDG_NK; ik++) {
          double tv = sd->T2[(size_t)(ik - 1) * nf * nf + q * nf + r];
          kp = cx_mul(kp, k2c);
          re += kp.re * tv;
          im += kp.im * tv;
        }
      } else
      for (ik = 1; ik < EDG_NK; ik++) {
        k2i *= k * k;
        re += k2i * sd->T2[(size_t)(ik - 1) * nf * nf + q * nf + r];
      }
      for (j = 0; j < sd->jz; j++) {
        double pp = pq[j] * pr[j];
        re += pp * D[j].re;
        im += pp * D[j].im;
      }
      for (j = sd->jz; j < jk; j++) {
        double pp = pq[j] * pr[j];
        re += pp * dc[j - sd->jz].re;  /* issue 14: dc - jz would point outside dc (UBSan) */
        im += pp * dc[j - sd->jz].im;
      }
      sd->Zs[q * nf + r] = cx_make(re, im);
    }
  }
  sd->zk = k;
  return 0;
}

/* Adds w times the side's impedance at its zk (edg_side_at) to Z (nf x nf,
** row stride ld). */
static void edg_addZ(const edg_side *sd, cx *Z, int ld, double w)
{
  int nf = sd->ap.nf, q, r;
  for (q = 0; q < nf; q++)
    for (r = q; r < nf; r++) {
      double re = sd->Zs[q * nf + r].re, im = sd->Zs[q * nf + r].im;
      re *= w;
      im *= w;
      Z[q * ld + r].re += re; Z[q * ld + r].im += im;
      if (r != q) { Z[r * ld + q].re += re; Z[r * ld + q].im += im; }
    }
}

/* Adds X_qr = sum_{j < n} P1_qj P2_rj w_j to Z (nf1 x nf2, row stride ld)
** and, when Zt is not NULL, its transpose X^T to Zt (nf2 x nf1, stride ld).
** X is symmetric when s1 == s2: then each pair (q, r) is summed once.  The
** products P1_qj P2_rj commute exactly, so the mirrored entries are the
** bits a separate sum would give (the half and the transpose cost nothing
** in the results: the outputs stay the same bytes). */
#define EDG_XCOLS 4  /* edg_addX sums 4 entries side by side: independent chains, the same order in each */

static void edg_addX(const edg_side *s1, const edg_side *s2, int n, const cx *w, cx *Z, cx *Zt, int ld)
{
  int q, r, j, c, nc, sym = s1 == s2 && !Zt;
  for (q = 0; q < s1->ap.nf; q++) {
    const double *p1 = s1->P + (size_t)q * s1->jn;
    for (r = sym ? q : 0; r < s2->ap.nf; r += nc) {
      const double *p2[EDG_XCOLS];
      double re[EDG_XCOLS] = {0}, im[EDG_XCOLS] = {0};
      nc = s2->ap.nf - r < EDG_XCOLS ? s2->ap.nf - r : EDG_XCOLS;
      for (c = 0; c < nc; c++) p2[c] = s2->P + (size_t)(r + c) * s2->jn;
      if (nc == EDG_XCOLS)
        for (j = 0; j < n; j++) {
          double pp0 = p1[j] * p2[0][j], pp1 = p1[j] * p2[1][j], pp2 = p1[j] * p2[2][j], pp3 = p1[j] * p2[3][j];
          re[0] += pp0 * w[j].re; im[0] += pp0 * w[j].im;
          re[1] += pp1 * w[j].re; im[1] += pp1 * w[j].im;
          re[2] += pp2 * w[j].re; im[2] += pp2 * w[j].im;
          re[3] += pp3 * w[j].re; im[3] += pp3 * w[j].im;
        }
      else
        for (c = 0; c < nc; c++)
          for (j = 0; j < n; j++) {
            double pp = p1[j] * p2[c][j];
            re[c] += pp * w[j].re;
            im[c] += pp * w[j].im;
          }
      for (c = 0; c < nc; c++) {
        int rc = r + c;
        Z[q * ld + rc].re += re[c];
        Z[q * ld + rc].im += im[c];
        if (sym && rc != q) { Z[rc * ld + q].re += re[c]; Z[rc * ld + q].im += im[c]; }
        if (Zt) { Zt[rc * ld + q].re += re[c]; Zt[rc * ld + q].im += im[c]; }
      }
    }
  }
}

/* Makes the blocks of t hold at least n entries each, FB and GB nm. */
static int edg_type_reserve(edg_type *t, size_t n, size_t nm)
{
  size_t c = n + n / 4 + 16;
  cx **blk[4];
  int b;
  if (nm > t->capm) {
    cx *q = realloc(t->FB, sizeof(cx) * nm), *r;
    if (!q) return SHW_ENOMEM;
    t->FB = q;
    r = realloc(t->GB, sizeof(cx) * nm);
    if (!r) return SHW_ENOMEM;
    t->GB = r;
    t->capm = nm;
  }
  if (n <= t->cap) return SHW_OK;
  blk[0] = &t->R11; blk[1] = &t->T21; blk[2] = &t->T12; blk[3] = &t->R22;
  for (b = 0; b < 4; b++) {
    cx *q = realloc(*blk[b], sizeof(cx) * c);
    if (!q) return SHW_ENOMEM;
    *blk[b] = q;
  }
  t->cap = c;
  return SHW_OK;
}

/* u[j] = sum_q P_q,i Y[(q0 + q) * nr + j], j < nr: the projection G_i of
** the traction on mode i of side sd for each right-hand side. */
static void edg_project(const edg_side *sd, int i, const cx *Y, int q0, int nr, cx *u)
{
  int q, j;
  for (j = 0; j < nr; j++) u[j] = cx_make(0.0, 0.0);
  for (q = 0; q < sd->ap.nf; q++) {
    double pq = sd->P[(size_t)q * sd->jn + i];
    const cx *y = Y + (size_t)(q0 + q) * nr;
    for (j = 0; j < nr; j++) { u[j].re += pq * y[j].re; u[j].im += pq * y[j].im; }
  }
}

/* The aperture impedance Z (nf x nf, zeroed) of a type t with a thin middle
** whose two ends have the same aperture (t->sm1 == t->sm2): with c1 = p + q,
** c2 = p - q the middle's blocks become 2 D tanh(i beta L / 2) (p) and
** 2 D coth(i beta L / 2) (q), uncoupled: no cancellation between large terms
** when L is small.  DM the middle's D, nf1 the left aperture's functions. */
static void edg_Z_thin_sym(edg_model *m, const edg_type *t, double k, const cx *DM, cx *Z, int nf, int nf1)
{
  edg_side *sl = &m->side[t->sl], *sr = &m->side[t->sr], *s1 = &m->side[t->sm1];
  cx *wp = m->wj, *wq = m->wj + t->jth, *Zpq = Z + nf1, *Zqp = Z + (size_t)nf1 * nf, *Zqq = Zqp + nf1;
  int j;
  edg_addZ(sl, Z, nf, 1.0);
  edg_addZ(sr, Z, nf, 1.0);
  edg_addZ(s1, Z, nf, 2.0);
  edg_addZ(sl, Zqq, nf, 1.0);
  edg_addZ(sr, Zqq, nf, 1.0);
  edg_addZ(s1, Zqq, nf, 2.0);
  edg_addZ(sl, Zpq, nf, 1.0);
  edg_addZ(sr, Zpq, nf, -1.0);
  edg_addZ(sl, Zqp, nf, 1.0);
  edg_addZ(sr, Zqp, nf, -1.0);
  for (j = 0; j < t->jth; j++) {             /* 2 D (tanh - 1) = -4 D e / (1 + e), 2 D (coth - 1) = 4 D e / (1 - e) */
    cx b = edg_beta(m, k, m->stride * j, s1->H), e = grd_expm(b, t->L), de = cx_scale(cx_mul(DM[j], e), 4.0);
    if (b.im == 0.0) {                       /* propagating: 2 D tanh = 2 tan(beta L/2) / (beta N), real */
      double bn = b.re * grd_norm(m->stride * j, s1->H), x = 0.5 * b.re * t->L;
      wp[j] = cx_make(2.0 * tan(x) / bn - 2.0 * DM[j].re, -2.0 * DM[j].im);
      wq[j] = cx_make(-2.0 / (tan(x) * bn) - 2.0 * DM[j].re, -2.0 * DM[j].im);
      continue;
    }
    wp[j] = cx_div(cx_make(-de.re, -de.im), cx_make(1.0 + e.re, e.im));
    wq[j] = cx_div(de, cx_make(1.0 - e.re, -e.im));
  }
  edg_addX(s1, s1, t->jth, wp, Z, NULL, nf);
  edg_addX(s1, s1, t->jth, wq, Zqq, NULL, nf);
}

/* The aperture impedance Z (zeroed) of a type t without a thin middle, or
** with one whose ends differ: the middle segment of length L, with e =
** exp(-i beta L), has at its left end the displacement
** sum D [-(1 + e^2) G1 + 2 e G2] / (1 - e^2) phi, at its right end
** sum D [-2 e G1 + (1 + e^2) G2] / (1 - e^2) phi. */
static void edg_Z_general(edg_model *m, const edg_type *t, double k, const cx *DM, cx *Z, int nf, int nf1)
{
  edg_side *sl = &m->side[t->sl], *sr = &m->side[t->sr], *s1, *s2;
  cx *wc = m->wj, *wx = m->wj + t->jth;
  int j;
  edg_addZ(sl, Z, nf, 1.0);
  edg_addZ(sr, Z + (t->comp ? (size_t)nf1 * nf + nf1 : 0), nf, 1.0);
  if (!t->comp) return;
  s1 = &m->side[t->sm1];
  s2 = &m->side[t->sm2];
  edg_addZ(s1, Z, nf, 1.0);
  edg_addZ(s2, Z + (size_t)nf1 * nf + nf1, nf, 1.0);
  for (j = 0; j < t->jth; j++) {
    cx b = edg_beta(m, k, m->stride * j, s1->H), e = grd_expm(b, t->L), e2 = cx_mul(e, e);
    cx den = cx_make(1.0 - e2.re, -e2.im);
    if (b.im == 0.0) {                       /* propagating: D coth = -cot(beta L)/(beta N), -D csch = 1/(beta N sin(beta L)) */
      double bn = b.re * grd_norm(m->stride * j, s1->H), x = b.re * t->L;
      wc[j] = cx_make(-1.0 / (tan(x) * bn) - DM[j].re, -DM[j].im);
      wx[j] = cx_make(1.0 / (sin(x) * bn), 0.0);
      continue;
    }
    wc[j] = cx_div(cx_scale(cx_mul(DM[j], e2), 2.0), den);  /* coth - 1 */
    wx[j] = cx_div(cx_scale(cx_mul(DM[j], e), -2.0), den);
  }
  edg_addX(s1, s1, t->jth, wc, Z, NULL, nf);
  edg_addX(s2, s2, t->jth, wc, Z + (size_t)nf1 * nf + nf1, NULL, nf);
  edg_addX(s1, s2, t->jth, wx, Z + nf1, Z + (size_t)nf1 * nf, nf);  /* and its transpose, the (s2, s1) block */
}

/* The aperture tractions Y (nf x nr) of type t for every arriving wave:
** Z c = 2 (P^R a^R - P^L a^L) with Z factored in place (m->piv); with
** sym, in the p, q combinations of edg_Z_thin_sym.  nf1 the left
** aperture's functions. */
static void edg_tractions(edg_model *m, const edg_type *t, const cx *Z, cx *Y, int nf, int nf1, int sym)
{
  const edg_side *sl = &m->side[t->sl], *sr = &m->side[t->sr];
  int kept_l = t->kept_l, kept_r = t->kept_r, nr = kept_l + kept_r, q, j;
  for (q = 0; q < nf; q++) {
    for (j = 0; j < nr; j++) Y[q * nr + j] = cx_make(0.0, 0.0);
    if (q < nf1) for (j = 0; j < kept_l; j++) Y[q * nr + j] = cx_make(-2.0 * sl->P[(size_t)q * sl->jn + j], 0.0);
    if (q >= nf - sr->ap.nf)
      for (j = 0; j < kept_r; j++) Y[q * nr + kept_l + j] = cx_make(2.0 * sr->P[(size_t)(q - (nf - sr->ap.nf)) * sr->jn + j], 0.0);
  }
  if (sym)                                     /* T^T b: rows p = b1 + b2, q = b1 - b2 */
    for (q = 0; q < nf1; q++)
      for (j = 0; j < nr; j++) {
        cx b1 = Y[q * nr + j], b2 = Y[(q + nf1) * nr + j];
        Y[q * nr + j] = cx_add(b1, b2);
        Y[(q + nf1) * nr + j] = cx_make(b1.re - b2.re, b1.im - b2.im);
      }
  clu_solve(nf, nr, Z, m->piv, Y);             /* Z c = 2 (P^R a^R - P^L a^L): displacement, cf. Eq. (12) */
  if (sym)                                     /* c1 = p + q, c2 = p - q */
    for (q = 0; q < nf1; q++)
      for (j = 0; j < nr; j++) {
        cx pp = Y[q * nr + j], qq = Y[(q + nf1) * nr + j];
        Y[q * nr + j] = cx_add(pp, qq);
        Y[(q + nf1) * nr + j] = cx_make(pp.re - qq.re, pp.im - qq.im);
      }
}

/* The blocks R11, T12 (left side: b = a + D G, traction, cf. Eq. (14)),
** T21, R22 (right side: b = a - D G) of type t from its tractions Y, and
** for a thin middle its amplitudes FB, GB (F = D (e G2 - G1)/(1 - e^2),
** G = D (G2 - e G1)/(1 - e^2)); DM the middle's D. */
static void edg_type_blocks(edg_model *m, edg_type *t, double k, const cx *DM, const cx *Y, int nf, int nf1)
{
  const edg_side *sl = &m->side[t->sl], *sr = &m->side[t->sr];
  int Ml = m->seg[t->segl].M, Mr = m->seg[t->segr].M, kept_l = t->kept_l, kept_r = t->kept_r, nr = kept_l + kept_r, i, j;
  cx *u = m->ev;
  for (i = 0; i < Ml; i++) {                   /* left side: b = a + D G (traction, cf. Eq. (14)) */
    edg_project(sl, i, Y, 0, nr, u);
    for (j = 0; j < kept_l; j++) { cx v = cx_mul(sl->D[i], u[j]); t->R11[i * kept_l + j] = cx_make((i == j) + v.re, v.im); }
    for (j = 0; j < kept_r; j++) t->T12[i * kept_r + j] = cx_mul(sl->D[i], u[kept_l + j]);
  }
  for (i = 0; i < Mr; i++) {                   /* right side: b = a - D G */
    edg_project(sr, i, Y, nf - sr->ap.nf, nr, u);
    for (j = 0; j < kept_l; j++) { cx v = cx_mul(sr->D[i], u[j]); t->T21[i * kept_l + j] = cx_make(-v.re, -v.im); }
    for (j = 0; j < kept_r; j++) { cx v = cx_mul(sr->D[i], u[kept_l + j]); t->R22[i * kept_r + j] = cx_make((i == j) - v.re, -v.im); }
  }
  if (t->comp) {                               /* the middle: F = D (e G2 - G1)/(1 - e^2), G = D (G2 - e G1)/(1 - e^2) */
    edg_side *s1 = &m->side[t->sm1], *s2 = &m->side[t->sm2];
    int Mm = m->seg[t->segm].M;
    cx *u2 = u + nr;
    for (i = 0; i < Mm; i++) {
      cx e = grd_expm(edg_beta(m, k, m->stride * i, s1->H), t->L), e2 = cx_mul(e, e);
      cx f = cx_div(DM[i], cx_make(1.0 - e2.re, -e2.im));
      edg_project(s1, i, Y, 0, nr, u);
      edg_project(s2, i, Y, nf1, nr, u2);
      for (j = 0; j < nr; j++) {
        cx eg2 = cx_mul(e, u2[j]), eg1 = cx_mul(e, u[j]);
        t->FB[i * nr + j] = cx_mul(f, cx_make(eg2.re - u[j].re, eg2.im - u[j].im));
        t->GB[i * nr + j] = cx_mul(f, cx_make(u2[j].re - eg1.re, u2[j].im - eg1.im));
      }
    }
  }
}

/* The S-matrix of interface type t at wavenumber k, columns t->kept_l (waves
** arriving from the left) and t->kept_r (from the right), every outgoing mode
** m < M of both sides (see the block comment); for a thin middle segment
** also its amplitudes FB, GB. */
static int edg_type_freq(edg_model *m, edg_type *t, double k, char *err)
{
  const grd_seg *L = &m->seg[t->segl];
  int Ml = L->M, kept_l = t->kept_l, kept_r = t->kept_r, i, j, nf, nf1, sym;
  cx *Z = m->wk1, *Y = m->wk2;
  edg_side *sl, *sr;
  const cx *DM = NULL;
  if (t->ident) {
    for (i = 0; i < Ml; i++)
      for (j = 0; j < kept_l; j++) { t->R11[i * kept_l + j] = cx_make(0.0, 0.0); t->T21[i * kept_l + j] = cx_make(i == j, 0.0); }
    for (i = 0; i < Ml; i++)
      for (j = 0; j < kept_r; j++) { t->R22[i * kept_r + j] = cx_make(0.0, 0.0); t->T12[i * kept_r + j] = cx_make(i == j, 0.0); }
    return SHW_OK;
  }
  sl = &m->side[t->sl];
  sr = &m->side[t->sr];
  nf1 = sl->ap.nf;
  nf = t->comp ? nf1 + sr->ap.nf : nf1;
  assert(nf <= m->nfmax && kept_l + kept_r <= 2 * m->mmax);  /* the work arrays' sizes (edg_model_build) */
  if (edg_side_at(m, sl, k) || edg_side_at(m, sr, k)) return fail(err, SHW_ENOMEM, "out of memory");
  if (t->comp) {  /* the thin middle's modes: both its sides are of its cross-section, so either side's D
                  ** is the middle's (the longer one reaches further) */
    edg_side *s1 = &m->side[t->sm1], *s2 = &m->side[t->sm2];
    if (edg_side_at(m, s1, k) || edg_side_at(m, s2, k)) return fail(err, SHW_ENOMEM, "out of memory");
    DM = s1->jn >= s2->jn ? s1->D : s2->D;
  }
  memset(Z, 0, sizeof(cx) * (size_t)nf * nf);
  sym = t->comp && t->sm1 == t->sm2;
  if (sym) edg_Z_thin_sym(m, t, k, DM, Z, nf, nf1);
  else edg_Z_general(m, t, k, DM, Z, nf, nf1);
  if (clu_factor(nf, Z, m->piv, NULL) != 0)
    return fail(err, SHW_ENUMERIC, "singular aperture impedance at x2 = %g m", L->hi);
  edg_tractions(m, t, Z, Y, nf, nf1, sym);
  if (m->eta > 0.0) {                          /* kept for the absorbed power (edg_tail) */
    size_t ny = (size_t)nf * (kept_l + kept_r) + 1;
    if (ny > t->capy) {
      cx *y = realloc(t->Yc, sizeof(cx) * ny);
      if (!y) return fail(err, SHW_ENOMEM, "out of memory");
      t->Yc = y;
      t->capy = ny;
    }
    memcpy(t->Yc, Y, sizeof(cx) * (size_t)nf * (kept_l + kept_r));
  }
  edg_type_blocks(m, t, k, DM, Y, nf, nf1);
  return SHW_OK;
}

/* The blocks of interface i of the cascade of this Part: its type's. */
static void edg_blocks(const void *ctx, int i, grd_iface *f)
{
  const edg_model *m = ctx;
  const edg_type *t = &m->type[m->ctype[i]];
  f->R11 = t->R11; f->T21 = t->T21; f->l11 = t->kept_l; f->R22 = t->R22; f->T12 = t->T12; f->l22 = t->kept_r;
}

/* P_qj of side sd for j < sd->jt (P, then Pt). */
static double edg_P(const edg_side *sd, int q, int j)
{
  return j < sd->jn ? sd->P[(size_t)q * sd->jn + j] : sd->Pt[(size_t)q * (sd->jt - sd->jn) + j - sd->jn];
}

/* G[j - j0] = sum_q P_qj c_q for the modes j0 <= j < j1 <= jt of side sd. */
static void edg_Gm(const edg_side *sd, const cx *c, int j0, int j1, cx *G)
{
  int q, j;
  for (j = j0; j < j1; j++) G[j - j0] = cx_make(0.0, 0.0);
  for (q = 0; q < sd->ap.nf; q++)
    for (j = j0; j < j1; j++) {
      double pq = edg_P(sd, q, j);
      G[j - j0].re += pq * c[q].re;
      G[j - j0].im += pq * c[q].im;
    }
}

/* D_j = 1 / (i beta_j N_j) of side sd at m's wavenumber, j < jt (with
** loss edg_side_at forms them to jt). */
static cx edg_Dj(const edg_model *m, const edg_side *sd, double k, int j)
{
  (void)m; (void)k;
  return sd->D[j];
}

/* c^H Re(Zs - sum_{j < j0} P P D) c of side sd: the leading term of
** int |grad u|^2 of the modes j >= j0 that the traction c excites (each
** decaying from the aperture into the side: N |D|^2 (|beta|^2 + kappa^2) /
** (2 |Im beta|) -> Re D as kappa grows), the far tail by the side's own
** Kummer sums. */
static double edg_far(const edg_model *m, const edg_side *sd, double k, const cx *c, int j0)
{
  int nf = sd->ap.nf, q, r, j;
  double sum = 0.0;
  for (q = 0; q < nf; q++)                     /* c^H Re(Zs) c */
    for (r = q; r < nf; r++)
      sum += (r == q ? 1.0 : 2.0) * sd->Zs[q * nf + r].re * (c[q].re * c[r].re + c[q].im * c[r].im);
  for (j = 0; j < j0; j++) {                   /* less sum_j Re(D_j) |G_j|^2, G_j = sum_q P_qj c_q */
    double gr = 0.0, gi = 0.0;
    for (q = 0; q < nf; q++) { double pq = edg_P(sd, q, j); gr += pq * c[q].re; gi += pq * c[q].im; }
    sum -= edg_Dj(m, sd, k, j).re * (gr * gr + gi * gi);
  }
  return sum;
}

/* edg_tail's first step: each aperture's traction coefficients c (nfm per
** interface) from the waves arriving at it (t->Yc times them). */
static void edg_tail_c(edg_model *m, const grd_lev *lev, cx *c, int nfm)
{
  int ci, p, q, ncs = m->ncs;
  for (ci = 0; ci + 1 < ncs; ci++) {           /* each aperture's c from the waves arriving at it */
    const edg_type *t = &m->type[m->ctype[ci]];
    const grd_seg *sl = &m->seg[m->cseg[ci]], *sr = &m->seg[m->cseg[ci + 1]];
    int nr = t->kept_l + t->kept_r, nf;
    cx *v = m->ev, *cc = c + (size_t)ci * nfm;
    if (t->ident) continue;
    nf = m->side[t->sl].ap.nf + (t->comp ? m->side[t->sr].ap.nf : 0);
    for (p = 0; p < nr; p++) v[p] = cx_make(0.0, 0.0);
    for (p = 0; p < m->kept[m->cseg[ci]]; p++)
      v[p] = cx_mul(grd_expm(lev->beta[sl->off + p], ci == 0 ? 0.0 : sl->hi - sl->lo), lev->F[sl->off + p]);
    for (p = 0; p < m->kept[m->cseg[ci + 1]]; p++)
      v[t->kept_l + p] = cx_mul(grd_expm(lev->beta[sr->off + p], sr->hi - sr->lo), lev->G[sr->off + p]);
    for (q = 0; q < nf; q++) {
      cx a = cx_make(0.0, 0.0);
      for (p = 0; p < nr; p++) a = cx_add(a, cx_mul(t->Yc[(size_t)q * nr + p], v[p]));
      cc[q] = a;
    }
  }
}

/* edg_tail's dissipation in the cascade's interior segments, modes j >= M,
** added to *sum. */
static void edg_tail_interior(edg_model *m, double k, const cx *c, int nfm, cx *G1, cx *G2, double *sum)
{
  int ci, ncs = m->ncs;
  for (ci = 1; ci + 1 < ncs; ci++) {           /* the cascade's interior segments */
    const edg_type *tl = &m->type[m->ctype[ci - 1]], *tr = &m->type[m->ctype[ci]];
    const grd_seg *sg = &m->seg[m->cseg[ci]];
    const edg_side *a = tl->ident ? NULL : &m->side[tl->sr], *b = tr->ident ? NULL : &m->side[tr->sl];
    const cx *ca = c + (size_t)(ci - 1) * nfm, *cb = c + (size_t)ci * nfm;
    double H = sg->b - sg->a, L = sg->hi - sg->lo;
    int j, j1;
    if (!a && !b) continue;
    if (a && tl->comp) ca += m->side[tl->sl].ap.nf;  /* the right end's functions follow the left end's */
    j1 = a && b ? (a->jt < b->jt ? a->jt : b->jt) : a ? a->jt : b->jt;
    if (a) edg_Gm(a, ca, sg->M, j1, G1);
    if (b) edg_Gm(b, cb, sg->M, j1, G2);
    for (j = sg->M; j < j1; j++) {
      cx D = edg_Dj(m, a ? a : b, k, j);
      cx F = a ? cx_mul(D, G1[j - sg->M]) : cx_make(0.0, 0.0), Gb = b ? cx_mul(D, G2[j - sg->M]) : cx_make(0.0, 0.0);
      *sum += grd_mode_diss((a ? a : b)->Bt[j], cx_make(-F.re, -F.im), Gb, m->stride * j * PI / H, grd_norm(m->stride * j, H), L);
    }
    if (a) *sum += edg_far(m, a, k, ca, j1);
    if (b) *sum += edg_far(m, b, k, cb, j1);
  }
}

/* edg_tail's power of the end segments' modes j >= M through X_0 and
** X_last, added to lev->R and lev->T. */
static void edg_tail_ends(edg_model *m, double k, grd_lev *lev, const cx *c, int nfm, cx *G1)
{
  int ncs = m->ncs;
  {                                            /* the end segments' modes j >= M: power through X_0, X_last */
    const grd_seg *s0 = &m->seg[0], *s1 = &m->seg[m->nseg - 1];
    cx z0 = cx_mul(cx_make(1.0, m->eta), lev->beta[s0->off]), F0 = lev->F[s0->off];
    double pin = z0.re * grd_norm(0, s0->b - s0->a) * (F0.re * F0.re + F0.im * F0.im), fl[2] = {0.0, 0.0};
    int e;
    for (e = 0; e < 2; e++) {
      const edg_type *t = &m->type[m->ctype[e ? ncs - 2 : 0]];
      const edg_side *sd;
      const grd_seg *sg = e ? s1 : s0;
      const cx *ce = c + (size_t)(e ? ncs - 2 : 0) * nfm;
      double H = sg->b - sg->a;
      int j;
      if (t->ident) continue;
      sd = &m->side[e ? t->sr : t->sl];
      if (e && t->comp) ce += m->side[t->sl].ap.nf;
      edg_Gm(sd, ce, sg->M, sd->jt, G1);
      for (j = sg->M; j < sd->jt; j++) {
        cx z = cx_mul(cx_make(1.0, m->eta), sd->Bt[j]), a = cx_mul(edg_Dj(m, sd, k, j), G1[j - sg->M]);
        fl[e] += z.re * grd_norm(m->stride * j, H) * (a.re * a.re + a.im * a.im);
      }
      fl[e] += m->eta * edg_far(m, sd, k, ce, sd->jt);
    }
    lev->R += fl[0] / pin;
    lev->T += fl[1] / pin;
  }
}

/* edg_tail's dissipation in the thin segments, modes j >= M up to jth,
** added to *sum. */
static void edg_tail_thin(edg_model *m, double k, const cx *c, int nfm, cx *G1, cx *G2, double *sum)
{
  int ci, ncs = m->ncs;
  for (ci = 0; ci + 1 < ncs; ci++) {           /* thin segments */
    const edg_type *t = &m->type[m->ctype[ci]];
    const edg_side *s1, *s2;
    const grd_seg *sg;
    const cx *c1 = c + (size_t)ci * nfm, *c2;
    double H, L;
    int j;
    if (!t->comp) continue;
    s1 = &m->side[t->sm1];
    s2 = &m->side[t->sm2];
    c2 = c1 + m->side[t->sl].ap.nf;
    sg = &m->seg[t->segm];
    H = sg->b - sg->a;
    L = sg->hi - sg->lo;
    edg_Gm(s1, c1, sg->M, t->jth, G1);
    edg_Gm(s2, c2, sg->M, t->jth, G2);
    for (j = sg->M; j < t->jth; j++) {         /* A = D (e G2 - G1)/(1 - e^2), B = D (G2 - e G1)/(1 - e^2) */
      cx bj = s1->Bt[j], e = grd_expm(bj, L), e2 = cx_mul(e, e);
      cx f = cx_div(edg_Dj(m, s1, k, j), cx_make(1.0 - e2.re, -e2.im)), g1 = G1[j - sg->M], g2 = G2[j - sg->M];
      cx eg2 = cx_mul(e, g2), eg1 = cx_mul(e, g1);
      cx A = cx_mul(f, cx_make(eg2.re - g1.re, eg2.im - g1.im)), B = cx_mul(f, cx_make(g2.re - eg1.re, g2.im - eg1.im));
      *sum += grd_mode_diss(bj, A, B, m->stride * j * PI / H, grd_norm(m->stride * j, H), L);
    }
    *sum += edg_far(m, s1, k, c1, t->jth) + edg_far(m, s2, k, c2, t->jth);
  }
}

/* int |grad u|^2 of the modes that the solved cascade leaves out of lev
** (issue 23, the absorbed power with loss): in each segment the modes
** j >= M that the tractions c = Y [a_l; a_r] of the apertures at its ends
** excite, F_j = -D_j G_j(left aperture), G_j = D_j G_j(right aperture)
** (the responses b = a -+ D G of Part 13b with nothing arriving), exactly
** (grd_mode_diss) up to the modes whose overlaps are stored, then by
** edg_far; in a thin segment the modes j >= M of its amplitudes A, B
** likewise up to jth (where its two ends decouple).  The same modes in
** the end segments carry power through X_0 and X_last (with loss an
** evanescent wave does): Re(z_j) N_j |amplitude|^2 (grd_RT_loss), the far
** tail eta edg_far, is added to R and T.  Returns SHW_OK or SHW_ENOMEM;
** the sum goes to lev->xtail. */
static int edg_tail(edg_model *m, double k, grd_lev *lev)
{
  int p, ncs = m->ncs, nfm = m->nfmax + 1, jm = 1;
  cx *c, *G1, *G2;
  double sum = 0.0;
  for (p = 0; p < m->nside; p++) if (m->side[p].jt + 1 > jm) jm = m->side[p].jt + 1;
  c = malloc(sizeof(cx) * (size_t)ncs * nfm);
  G1 = malloc(sizeof(cx) * 2 * (size_t)jm);
  if (!c || !G1) { free(c); free(G1); return SHW_ENOMEM; }
  G2 = G1 + jm;
  edg_tail_c(m, lev, c, nfm);
  edg_tail_interior(m, k, c, nfm, G1, G2, &sum);
  edg_tail_ends(m, k, lev, c, nfm, G1);
  edg_tail_thin(m, k, c, nfm, G1, G2, &sum);
  free(c);
  free(G1);
  lev->xtail = sum;
  return SHW_OK;
}

/* edg_solve_freq: the amplitudes at frequency f into lev (allocated for
** m's segments): the interfaces of this basis in Part 13's cascade over the
** segments m->cseg, then the thin segments' amplitudes.  Returns SHW_OK,
** SHW_EINPUT, SHW_ENUMERIC or SHW_ENOMEM. */
static int edg_solve_freq(edg_model *m, double f, grd_lev *lev, char *err)
{
  int s, i, j, rc, ci, ncs = m->ncs, last = m->nseg - 1;
  double k, lneps = log(m->eps > 0.0 ? m->eps : GRD_EPS);
  cx *Rc = m->wk3;
  if (!(f > 0.0 && f <= DBL_MAX)) return fail(err, SHW_EINPUT, "f must be a finite number > 0 [Hz]");
  k = 2.0 * PI * f / m->cs;
  if (!(k * m->h >= GRD_KHMIN && k * m->h <= GRD_KHMAX))  /* issue 14, as in grd_solve_freq */
    return fail(err, SHW_EINPUT, "f = %g Hz: 2 pi f h / c_s = %g is outside [%g, %g]", f, k * m->h, GRD_KHMIN, GRD_KHMAX);
  m->kc = m->eta > 0.0 ? grd_kloss(k, m->eta) : cx_make(k, 0.0);
  for (s = 0; s < m->nseg; s++) {
    const grd_seg *sg = &m->seg[s];
    double L = sg->hi - sg->lo;
    for (j = 0; j < sg->M; j++) lev->beta[sg->off + j] = edg_beta(m, k, m->stride * j, sg->b - sg->a);
    if (s == 0) m->kept[s] = 1;
    else if (s == last) m->kept[s] = 0;
    else {
      for (j = 0; j < sg->M && lev->beta[sg->off + j].im * L >= lneps; j++) {}
      m->kept[s] = j;
    }
  }
  for (i = 0; i < m->ntype; i++) m->type[i].kept_l = m->type[i].kept_r = 0;
  for (ci = 0; ci + 1 < ncs; ci++) {
    edg_type *t = &m->type[m->ctype[ci]];
    if (m->kept[m->cseg[ci]] > t->kept_l) t->kept_l = m->kept[m->cseg[ci]];
    if (m->kept[m->cseg[ci + 1]] > t->kept_r) t->kept_r = m->kept[m->cseg[ci + 1]];
  }
  {
    size_t nx = 0, nr = 0;
    for (i = 0; i < m->ntype; i++) {
      edg_type *t = &m->type[i];
      int Mx = m->seg[t->segl].M > m->seg[t->segr].M ? m->seg[t->segl].M : m->seg[t->segr].M;
      size_t nm = t->comp ? (size_t)m->seg[t->segm].M * (t->kept_l + t->kept_r) + 1 : 0;
      if (edg_type_reserve(t, (size_t)Mx * (t->kept_l > t->kept_r ? t->kept_l : t->kept_r) + 1, nm) != SHW_OK)
        return fail(err, SHW_ENOMEM, "out of memory");
    }
    for (ci = 0; ci + 1 < ncs; ci++) {
      m->xoff[ci] = nx;
      m->roff[ci] = nr;
      nx += (size_t)m->seg[m->cseg[ci + 1]].M * m->kept[m->cseg[ci]];
      nr += (size_t)m->seg[m->cseg[ci]].M * m->kept[m->cseg[ci]];
    }
    if (grd_grow(&m->X, &m->capx, nx) || grd_grow(&m->Rint, &m->capr, nr))
      return fail(err, SHW_ENOMEM, "out of memory");
  }
  for (i = 0; i < m->ntype; i++)
    if ((rc = edg_type_freq(m, &m->type[i], k, err)) != SHW_OK) return rc;
  {  /* Part 13's cascade over the segments m->cseg */
    grd_chain c;
    c.n = ncs - 1; c.mtot = m->mtot; c.seg = m->seg; c.cseg = m->cseg; c.kept = m->kept;
    c.blocks = edg_blocks; c.ctx = m;
    c.X = m->X; c.Rint = m->Rint; c.xoff = m->xoff; c.roff = m->roff;
    c.Rc = Rc; c.A = m->wk1; c.RY = m->wk2; c.ev = m->ev; c.piv = m->piv;
    if ((rc = grd_cascade(&c, m->kc, lev, err)) != SHW_OK) return rc;
  }
  /* the thin segments, from the waves arriving at their two ends */
  for (ci = 0; ci + 1 < ncs; ci++) {
    const edg_type *t = &m->type[m->ctype[ci]];
    const grd_seg *sl = &m->seg[m->cseg[ci]], *sr = &m->seg[m->cseg[ci + 1]], *sm;
    int nr = t->kept_l + t->kept_r, p;
    cx *v = m->ev;
    if (!t->comp) continue;
    sm = &m->seg[m->cseg[ci] + 1];
    for (p = 0; p < nr; p++) v[p] = cx_make(0.0, 0.0);
    for (p = 0; p < m->kept[m->cseg[ci]]; p++)
      v[p] = cx_mul(grd_expm(lev->beta[sl->off + p], ci == 0 ? 0.0 : sl->hi - sl->lo), lev->F[sl->off + p]);
    for (p = 0; p < m->kept[m->cseg[ci + 1]]; p++)
      v[t->kept_l + p] = cx_mul(grd_expm(lev->beta[sr->off + p], sr->hi - sr->lo), lev->G[sr->off + p]);
    grd_gemv(sm->M, nr, t->FB, nr, v, lev->F + sm->off);
    grd_gemv(sm->M, nr, t->GB, nr, v, lev->G + sm->off);
  }
  if (m->eta > 0.0) {                /* with loss, as in Part 13, and the modes beyond M (edg_tail) */
    grd_RT_loss(lev, NULL, m->nseg, m->eta, &lev->R, &lev->T);
    if (edg_tail(m, k, lev) != SHW_OK) return fail(err, SHW_ENOMEM, "out of memory");
  } else grd_RT(lev, &m->seg[0], &m->seg[last], m->stride, k * 2.0 * m->h);  /* power fractions, as in Part 13 */
  if (!(fabs(lev->R) <= DBL_MAX && fabs(lev->T) <= DBL_MAX))
    return fail(err, SHW_ENUMERIC, "the edge basis gave no finite R, T at f = %g Hz", f);
  return SHW_OK;
}

/* ---------------------------------------------------------------------- */
/* The edge basis behind the public entry points of Part 13               */
/* ---------------------------------------------------------------------- */

/* The basis asked for by M0 (see shw_graded_solve): 1 and the truncation
** *n for the edge basis (M0 = 0 or SHW_GRADED_EDGE + n), 0 for the paper's. */
static int edg_wanted(int M0, int *n)
{
  if (M0 == 0) { *n = SHW_GRADED_M0; return 1; }
  if (M0 > SHW_GRADED_EDGE / 2) { *n = M0 - SHW_GRADED_EDGE; return 1; }
  return 0;
}

/* A solution object with one level for the model m. */
static int edg_graded_new(const edg_model *m, shw_graded **out)
{
  shw_graded *g = calloc(1, sizeof *g);
  grd_lev *l;
  if (!g) return SHW_ENOMEM;
  g->nlev = 1;
  g->h = m->h;
  g->nseg = m->nseg;
  l = &g->lev[0];
  l->M0 = m->M0;
  l->stride = m->stride;
  l->mtot = m->mtot;
  l->seg = malloc(sizeof(grd_seg) * (size_t)m->nseg);
  l->beta = malloc(sizeof(cx) * (size_t)m->mtot);
  l->F = malloc(sizeof(cx) * (size_t)m->mtot);
  l->G = malloc(sizeof(cx) * (size_t)m->mtot);
  if (!l->seg || !l->beta || !l->F || !l->G) { shw_graded_free(g); return SHW_ENOMEM; }
  memcpy(l->seg, m->seg, sizeof(grd_seg) * (size_t)m->nseg);
  *out = g;
  return SHW_OK;
}

/* edg_sweep: grd_sweep_eta with the edge basis at truncation n. */
static int edg_sweep(const shw_plate *p, double eta, int n, double eps, int nf, const double *f, int nrx,
                     const double *x1, const double *x2, grd_visit visit, void *ctx, char *err)
{
  edg_model m;
  shw_graded *g = NULL;
  double fmax = 0.0;
  int rc, i, r;
  if (nf < 0 || nrx < 0 || (nf > 0 && !f) || (nrx > 0 && (!x1 || !x2)))
    return fail(err, SHW_EINPUT, "bad frequency or receiver list");
  if (n < 1 || n > SHW_GRADED_M0MAX)
    return fail(err, SHW_EINPUT, "M0 must be in [1, %d] (edge basis: SHW_GRADED_EDGE + M0)", SHW_GRADED_M0MAX);
  for (i = 0; i < nf; i++) {
    if (!(f[i] > 0.0 && f[i] <= DBL_MAX)) return fail(err, SHW_EINPUT, "f[%d] = %g must be a finite number > 0 [Hz]", i, f[i]);
    if (f[i] > fmax) fmax = f[i];
  }
  if ((rc = edg_model_build(&m, p, n, fmax, eps, err)) != SHW_OK) return rc;
  m.eta = eta;
  if (edg_graded_new(&m, &g) != SHW_OK) { edg_model_free(&m); return fail(err, SHW_ENOMEM, "out of memory"); }
  for (r = 0; r < nrx; r++)
    if (grd_find(&g->lev[0], g->nseg, x1[r], x2[r]) < 0) {
      rc = fail(err, SHW_EINPUT, "receiver %d at (x1, x2) = (%g, %g) m is outside the solid", r, x1[r], x2[r]);
      goto out;
    }
  for (i = 0; i < nf; i++) {
    if ((rc = edg_solve_freq(&m, f[i], &g->lev[0], err)) != SHW_OK) goto out;
    g->f = f[i];
    g->k = 2.0 * PI * f[i] / m.cs;
    g->eta = eta;
    g->R = g->lev[0].R;
    g->T = g->lev[0].T;
    if (visit && (rc = visit(ctx, i, g, err)) != SHW_OK) goto out;
  }
out:
  edg_model_free(&m);
  shw_graded_free(g);
  return rc;
}

/* edg_solve: shw_graded_solve_eta with the edge basis at truncation n. */
static int edg_solve(const shw_plate *p, double eta, double f, int n, shw_graded **out, char *err)
{
  edg_model m;
  shw_graded *g = NULL;
  int rc;
  if (!(f > 0.0 && f <= DBL_MAX)) return fail(err, SHW_EINPUT, "f must be a finite number > 0 [Hz]");
  if (n < 1 || n > SHW_GRADED_M0MAX)
    return fail(err, SHW_EINPUT, "M0 must be in [1, %d] (edge basis: SHW_GRADED_EDGE + M0)", SHW_GRADED_M0MAX);
  if ((rc = edg_model_build(&m, p, n, f, 0.0, err)) != SHW_OK) return rc;
  m.eta = eta;
  if (edg_graded_new(&m, &g) != SHW_OK) { edg_model_free(&m); return fail(err, SHW_ENOMEM, "out of memory"); }
  rc = edg_solve_freq(&m, f, &g->lev[0], err);
  g->k = 2.0 * PI * f / m.cs;
  edg_model_free(&m);
  if (rc != SHW_OK) { shw_graded_free(g); return rc; }
  g->f = f;
  g->eta = eta;
  g->R = g->lev[0].R;
  g->T = g->lev[0].T;
  *out = g;
  return SHW_OK;
}

/* ====================================================================== */
/* Part 14. Pulses in time, and the local Bloch waves of a graded plate   */
/*          (Sections 4.2-4.3, Figs. 8-11)                                */
/* ====================================================================== */
/*
** The incident signal: a Gaussian-modulated tone burst at the source x_s,
**   s(t) = exp(-(t - t0)^2 / (2 sigma^2)) sin(2 pi f0 (t - t0)),
**   sigma = cycles / (4 f0)      (the burst's +-2 sigma hold `cycles` periods),
**   t0 = Z sigma,  Z = sqrt(2 ln 1e6) = 5.2565  (the envelope is 1e-6 at t = 0).
** Its spectrum S(omega) = int s(t) exp(-i omega t) dt is
**   S = exp(-i omega t0) sigma sqrt(2 pi) / (2i) [g(omega - omega0) - g(omega + omega0)],
**   g(nu) = exp(-sigma^2 nu^2 / 2),
** which is below 1e-6 of its peak outside |f - f0| <= a = Z / (2 pi sigma)
** = 3.35 f0 / cycles: that band is solved, the rest neglected.  cycles >= 4
** keeps f0 - a >= 0.16 f0 > 0.
**
** Synthesis.  The incident SH0 wave is s(t - (x2 - x_s) / c).  At each omega
** it is S(omega) exp(+i k x_s) times Part 13's unit wave exp(-i k x2) (time
** factor exp(+i omega t)), so the total field is
**   u(x, t) = (1/pi) Re int_0^inf S exp(i k x_s) U(x, omega) exp(i omega t) d omega,
** U the solution of Part 13.  On the grid f_j = j / T (j = j0..j1 covering the
** band) the sum
**   u_T(t) = (2/T) Re sum_j A_j exp(i omega_j t),   A_j = S exp(i k x_s) U,
** is the T-periodic repetition of u: u_T(t) = sum_m u(t + m T).  On
** [0, tmax] its error is the response after T (u(t + T), ...) and the 1e-6
** tail of the burst before t = 0 (u(t - T)).  No energy is lost and every
** wave leaves through the open ends, so the response decays; with
** T = PLS_TFACTOR tmax what wraps onto [0, tmax] is the response at times
** >= (PLS_TFACTOR) tmax, long after the pulse has gone (a sharp resonance of
** the stubs rings longer: that is what the measurement below is for).  It is
** measured: `late` is the rms of u_T over the last quarter of the period,
** [3T/4, T), relative to its peak; it bounds what wraps onto [0, tmax].
** Samples t_n = n T / nt (nt a power of two, >= 8 per period of the highest
** frequency) come from one inverse FFT per receiver, A_j in bin j mod nt;
** the analytic signal z = (2/T) sum_j A_j exp(i omega_j t) gives u = Re z,
** the envelope |z|, and u_t = Re of the same sum with i omega_j A_j.
*/

#define PLS_Z 5.25652177290612      /* sqrt(2 ln 1e6): the 1e-6 tails in time and frequency */
#define PLS_TFACTOR 4.0             /* synthesis period T = PLS_TFACTOR tmax */
#define PLS_NFMAX 1000000           /* frequencies in one synthesis */
#define PLS_NTMAX (1 << 24)         /* samples in one period */
#define PLS_NT0 16                  /* ... at least (a power of 2, doubled as needed: the FFT's length) */
#define PLS_SAMPLES 8.0             /* samples per period of the band's highest frequency, at least (4x Nyquist) */
#define PLS_EPS 1e-10               /* evanescent coupling kept (Part 13's GRD_EPS is 1e-15): a
                                       relative error ~1e-10, far below the 1e-6 tails, 2.5x faster */

double shw_burst(double f0, double cycles, double t)
{
  double sg = cycles / (4.0 * f0), tau = t - PLS_Z * sg;
  return exp(-tau * tau / (2.0 * sg * sg)) * sin(2.0 * PI * f0 * tau);
}

/* S(2 pi f) of the burst (see above). */
static cx pls_spectrum(double f0, double cycles, double f)
{
  double sg = cycles / (4.0 * f0), w = 2.0 * PI * f, w0 = 2.0 * PI * f0, t0 = PLS_Z * sg;
  double g = sg * sqrt(2.0 * PI) * 0.5 * (exp(-0.5 * sg * sg * (w - w0) * (w - w0)) - exp(-0.5 * sg * sg * (w + w0) * (w + w0)));
  /* g / i * exp(-i w t0) = -i g (cos - i sin) */
  return cx_make(-g * sin(w * t0), -g * cos(w * t0));
}

int shw_pulse_grid(shw_pulse *P, double f0, double cycles, double x_source, double tmax, char *err)
{
  double sg, a, T, n;
  int nt = PLS_NT0;
  if (!(f0 > 0.0 && f0 <= 1e15)) return fail(err, SHW_EINPUT, "f0 must be a number in (0, 1e15] [Hz]");
  if (!(cycles >= 4.0 && cycles <= 100.0)) return fail(err, SHW_EINPUT, "cycles must be a number in [4, 100]");
  if (!(tmax > 0.0 && tmax <= 1e6)) return fail(err, SHW_EINPUT, "tmax must be a number in (0, 1e6] [s]");
  if (!(fabs(x_source) <= 1e6)) return fail(err, SHW_EINPUT, "x_source must be a number in [-1e6, 1e6] [m]");
  sg = cycles / (4.0 * f0);
  a = PLS_Z / (2.0 * PI * sg);
  T = PLS_TFACTOR * tmax;
  P->f0 = f0; P->cycles = cycles; P->x_source = x_source; P->tmax = tmax; P->T = T;
  n = floor((f0 + a) * T) - ceil((f0 - a) * T) + 1;
  if (n > PLS_NFMAX) return fail(err, SHW_EINPUT, "tmax = %g s gives %.0f frequencies, more than %d", tmax, n, PLS_NFMAX);
  P->j0 = (int)ceil((f0 - a) * T);
  if (P->j0 < 1) P->j0 = 1;
  P->nf = (int)floor((f0 + a) * T) - P->j0 + 1;
  if (P->nf < 1) return fail(err, SHW_EINPUT, "tmax = %g s is too short for the burst's band", tmax);
  while (nt < PLS_NTMAX && nt < PLS_SAMPLES * (f0 + a) * T) nt *= 2;
  if (nt < PLS_SAMPLES * (f0 + a) * T) return fail(err, SHW_EINPUT, "tmax * f0 is too large (more than %d samples)", PLS_NTMAX);
  P->nt = nt;
  P->dt = T / nt;
  return SHW_OK;
}

/* In-place complex FFT of length n (a power of two):
** a_k <- sum_j a_j exp(sign 2 pi i j k / n), sign = +1 or -1, unscaled. */
static void pls_fft(int n, cx *a, int sign)
{
  int i, j, len;
  for (i = 1, j = 0; i < n; i++) {             /* bit-reversal permutation */
    int bit = n >> 1;
    for (; j & bit; bit >>= 1) j ^= bit;
    j ^= bit;
    if (i < j) { cx t = a[i]; a[i] = a[j]; a[j] = t; }
  }
  for (len = 2; len <= n; len <<= 1) {         /* butterflies; each twiddle computed directly */
    int h = len / 2, k;
    for (k = 0; k < h; k++) {
      double ang = sign * 2.0 * PI * k / len;
      cx w = cx_make(cos(ang), sin(ang));
      for (i = k; i < n; i += len) {
        cx u = a[i], v = cx_mul(a[i + h], w);
        a[i] = cx_add(u, v);
        a[i + h] = cx_make(u.re - v.re, u.im - v.im);
      }
    }
  }
}

/* The spectra A_j = S exp(i k x_s) U(x_r) of one sweep for np bursts that
** share the period T (so that their grids f = j / T share every frequency
** they have in common: each is solved once), or the snapshots accumulated
** from them (np = 1). */
typedef struct pls_ctx {
  const shw_pulse *P; /* [np] */
  int np;
  const int *jf;      /* [nf of the sweep] the grid index j of each frequency solved */
  double cs;
  int nrx;
  const double *x1, *x2;
  cx **A;             /* [np][nrx * P[b].nf] A[b][r * nf_b + i], or NULL */
  cx *U;              /* [nrx] work: the field at the receivers */
  int ntimes;         /* snapshots: u[k * nrx + r] += (2/T) Re(A exp(i omega t_k)) */
  const double *t;
  double *u;
  double eta;         /* shear loss factor (issue 10) */
} pls_ctx;

static int pls_visit(void *vctx, int i, const shw_graded *g, char *err)
{
  pls_ctx *c = vctx;
  int r, q, b, j = c->jf[i];
  (void)err;
  for (r = 0; r < c->nrx; r++) {
    double re, im;
    (void)shw_graded_field(g, c->x1[r], c->x2[r], &re, &im, NULL);
    c->U[r] = cx_make(re, im);
  }
  for (b = 0; b < c->np; b++) {
    const shw_pulse *P = &c->P[b];
    double f = (double)j / P->T, k = 2.0 * PI * f / c->cs;
    cx fac;
    if (j < P->j0 || j >= P->j0 + P->nf) continue;  /* outside this burst's band */
    fac = cx_mul(pls_spectrum(P->f0, P->cycles, f), cx_make(cos(k * P->x_source), sin(k * P->x_source)));
    if (c->eta > 0.0)                  /* exp(i k x_s) with the complex k of a lossy plate (issue 10) */
      fac = cx_mul(pls_spectrum(P->f0, P->cycles, f), grd_expm(grd_kloss(k, c->eta), -P->x_source));
    for (r = 0; r < c->nrx; r++) {
      cx A = cx_mul(fac, c->U[r]);
      if (c->A) c->A[b][(size_t)r * P->nf + (j - P->j0)] = A;
      for (q = 0; q < c->ntimes; q++) {
        double ph = 2.0 * PI * f * c->t[q];
        c->u[(size_t)q * c->nrx + r] += 2.0 / P->T * (A.re * cos(ph) - A.im * sin(ph));
      }
    }
  }
  return SHW_OK;
}

/* pls_sweep: one frequency sweep of p for the np bursts P[] (which share
** P[0].T), every grid index j = j0 .. j0 + nf - 1 of any of them solved
** once, in ascending order; c (in/out) holds everything else of the
** visitor.  A burst's spectra are those of a sweep of its own grid alone:
** a frequency's solution does not depend on the other frequencies of the
** sweep.  Returns the status of grd_sweep_eta. */
static int pls_sweep(const shw_plate *p, double eta, int M0, pls_ctx *c, char *err)
{
  int b, j, n = 0, jlo = 1, jhi = 0, have = 0, rc;
  double *f;
  int *jf;
  for (b = 0; b < c->np; b++) {
    if (c->P[b].T != c->P[0].T) return fail(err, SHW_EINPUT, "the bursts of one sweep need the same period T");
    if (c->P[b].nf < 1) continue;               /* no frequencies: nothing of it is solved */
    if (!have || c->P[b].j0 < jlo) jlo = c->P[b].j0;
    if (!have || c->P[b].j0 + c->P[b].nf - 1 > jhi) jhi = c->P[b].j0 + c->P[b].nf - 1;
    have = 1;
  }
  f = malloc(sizeof(double) * (size_t)(jhi - jlo + 2));
  jf = malloc(sizeof(int) * (size_t)(jhi - jlo + 2));
  c->U = malloc(sizeof(cx) * (size_t)(c->nrx > 0 ? c->nrx : 1));
  if (!f || !jf || !c->U) { free(f); free(jf); free(c->U); c->U = NULL; return fail(err, SHW_ENOMEM, "out of memory"); }
  for (j = jlo; j <= jhi; j++)
    for (b = 0; b < c->np; b++)
      if (j >= c->P[b].j0 && j < c->P[b].j0 + c->P[b].nf) {
        f[n] = (double)j / c->P[b].T;
        jf[n++] = j;
        break;
      }
  c->jf = jf;
  c->eta = eta;
  rc = grd_sweep_eta(p, eta, M0, PLS_EPS, n, f, c->nrx, c->x1, c->x2, pls_visit, c, err);
  free(f); free(jf); free(c->U);
  c->U = NULL;
  c->jf = NULL;
  return rc;
}

/* pls_synth: u (and its envelope, u_t) at the receivers from the spectra
** A (nrx * P->nf) by one inverse FFT each into buf[P->nt], and the
** wrap-around measure `late` (see above); any output may be NULL. */
static void pls_synth(const shw_pulse *P, int nrx, const cx *Asp, cx *buf, double *u, double *ut, double *env, double *late)
{
  int i, r, nt = P->nt;
  if (late) *late = 0.0;
  for (r = 0; r < nrx; r++) {
    int pass;
    for (pass = 0; pass < 2; pass++) {          /* 0: u and its envelope, 1: u_t */
      double s = 2.0 / P->T, peak = 0.0, tail = 0.0;
      if (pass == 1 && !ut) break;
      memset(buf, 0, sizeof(cx) * (size_t)nt);
      for (i = 0; i < P->nf; i++) {
        cx A = Asp[(size_t)r * P->nf + i];
        int b = (P->j0 + i) % nt;
        if (pass == 1) A = cx_scale(cx_make(-A.im, A.re), 2.0 * PI * ((P->j0 + i) / P->T));  /* i omega A */
        buf[b] = cx_add(buf[b], A);
      }
      pls_fft(nt, buf, +1);
      for (i = 0; i < nt; i++) {
        double v = s * buf[i].re;
        if (pass == 0) {
          if (u) u[(size_t)r * nt + i] = v;
          if (env) env[(size_t)r * nt + i] = s * hypot(buf[i].re, buf[i].im);
          peak = fmax(peak, fabs(v));
          if (i >= nt - nt / 4) tail += v * v;
        } else {
          ut[(size_t)r * nt + i] = v;
        }
      }
      if (pass == 0 && late && peak > 0.0) {
        double lr = sqrt(tail / (nt / 4)) / peak;
        if (lr > *late) *late = lr;
      }
    }
  }
}

int shw_pulse_run_eta(const shw_plate *p, double eta, int M0, const shw_pulse *P, int nrx, const double *x1,
                      const double *x2, double *u, double *ut, double *env, double *late, char *err)
{
  pls_ctx c;
  cx *buf, *A;
  int rc;
  if (nrx < 0 || (nrx > 0 && (!x1 || !x2))) return fail(err, SHW_EINPUT, "bad receiver list");
  memset(&c, 0, sizeof c);
  c.P = P; c.np = 1; c.nrx = nrx; c.x1 = x1; c.x2 = x2;
  c.cs = p ? sqrt(p->mu / p->rho) : 1.0;
  A = malloc(sizeof(cx) * (size_t)P->nf * (nrx > 0 ? nrx : 1));
  buf = malloc(sizeof(cx) * (size_t)P->nt);
  if (!A || !buf) { free(A); free(buf); return fail(err, SHW_ENOMEM, "out of memory"); }
  c.A = &A;
  rc = pls_sweep(p, eta, M0, &c, err);
  if (late) *late = 0.0;
  if (rc == SHW_OK) pls_synth(P, nrx, A, buf, u, ut, env, late);
  free(A); free(buf);
  return rc;
}

int shw_pulse_run(const shw_plate *p, int M0, const shw_pulse *P, int nrx, const double *x1, const double *x2,
                  double *u, double *ut, double *env, double *late, char *err)
{
  return shw_pulse_run_eta(p, 0.0, M0, P, nrx, x1, x2, u, ut, env, late, err);
}

int shw_pulse_snapshots_eta(const shw_plate *p, double eta, int M0, const shw_pulse *P, int npts, const double *x1,
                            const double *x2, int ntimes, const double *t, double *u, char *err)
{
  pls_ctx c;
  int i;
  if (npts < 0 || ntimes < 0 || (npts > 0 && (!x1 || !x2)) || (ntimes > 0 && (!t || !u)))
    return fail(err, SHW_EINPUT, "bad point or time list");
  memset(&c, 0, sizeof c);
  c.P = P; c.np = 1; c.nrx = npts; c.x1 = x1; c.x2 = x2; c.ntimes = ntimes; c.t = t; c.u = u;
  c.cs = p ? sqrt(p->mu / p->rho) : 1.0;
  for (i = 0; i < npts * ntimes; i++) u[i] = 0.0;
  return pls_sweep(p, eta, M0, &c, err);
}

int shw_pulse_snapshots(const shw_plate *p, int M0, const shw_pulse *P, int npts, const double *x1,
                        const double *x2, int ntimes, const double *t, double *u, char *err)
{
  return shw_pulse_snapshots_eta(p, 0.0, M0, P, npts, x1, x2, ntimes, t, u, err);
}

/* ---------------------------------------------------------------------- */
/* The local periodic cell of a stub, and its evanescent Bloch wave       */
/* ---------------------------------------------------------------------- */
/*
** Each stub of a graded plate is taken as one cell of its own periodic
** plate: its sizes, period l = the distance to the nearest other stub.
** Inside a gap of that plate the Bloch wave is evanescent, u(x2 + l) =
** lambda u(x2) with |lambda| = exp(-Im k l), k the Bloch wavenumber (as in
** Book I).  Im k comes from the stub's scattering of SH0 alone (Part 13,
** one stub centred at x2 = 0 in the infinite plate; k0 = omega / c is SH0's
** wavenumber): u = e^{-i k0 x} + r e^{i k0 x} upstream, t e^{-i k0 x}
** downstream (r is the same from both sides: a stub is mirror-symmetric in
** x2).  The one-mode transfer matrix of the cell [-l/2, l/2] then gives
**   cos(k l) = [e^{-i k0 l} (t^2 - r^2) + e^{i k0 l}] / (2 t)     (real),
** and in a gap, |cos k l| > 1, Im k = acosh |cos k l| / l.  It is exact but
** for the evanescent (m >= 1) modes that reach a neighbouring stub: their
** coupling across the flat gap between stubs, exp(-kappa_2 gap), is 2e-3 for
** the presets' 5 mm gaps at 100 kHz.
*/

int shw_stub_cell(const shw_plate *p, int i, shw_cell *c, char *err)
{
  int j;
  double l = HUGE_VAL;
  const shw_stub *s;
  if (!p || i < 0 || i >= p->nstubs) return fail(err, SHW_EINPUT, "stub index out of range");
  if (p->nstubs < 2) return fail(err, SHW_EINPUT, "a local cell needs at least two stubs (its period is their spacing)");
  s = &p->stubs[i];
  for (j = 0; j < p->nstubs; j++)
    if (j != i && fabs(p->stubs[j].x - s->x) < l) l = fabs(p->stubs[j].x - s->x);
  if (!(l > 0.0)) return fail(err, SHW_EINPUT, "stubs[%d] has a neighbour at the same x (no period)", i);
  shw_cell_default(c);
  c->l = l;
  c->h = p->h; c->mu = p->mu; c->rho = p->rho;
  c->d_up = s->w_up > 0 ? s->d_up : 0.0;
  c->w_up = s->d_up > 0 ? s->w_up : 0.0;
  c->d_down = s->w_down > 0 ? s->d_down : 0.0;
  c->w_down = s->d_down > 0 ? s->w_down : 0.0;
  if (c->w_up > l || c->w_down > l) return fail(err, SHW_EINPUT, "stubs[%d] is wider than its spacing %g m", i, l);
  return SHW_OK;
}

typedef struct dec_ctx { double xr, l, cs; const double *f; double *imk, *coskl; } dec_ctx;

static int dec_visit(void *vctx, int i, const shw_graded *g, char *err)
{
  dec_ctx *c = vctx;
  double k0 = 2.0 * PI * c->f[i] / c->cs, re, im, cos_kl;  /* k0: SH0's wavenumber; cos_kl: of the Bloch k */
  cx e = cx_make(cos(k0 * c->xr), sin(k0 * c->xr)), ul, ur, r, t, ek0l = cx_make(cos(k0 * c->l), sin(k0 * c->l)), num;
  (void)err;
  (void)shw_graded_field(g, 0.0, -c->xr, &re, &im, NULL);
  ul = cx_make(re, im);
  (void)shw_graded_field(g, 0.0, c->xr, &re, &im, NULL);
  ur = cx_make(re, im);
  r = cx_mul(cx_make(ul.re - e.re, ul.im - e.im), e);   /* (u(-X) - e^{i k0 X}) e^{i k0 X} */
  t = cx_mul(ur, e);                                     /* u(X) e^{i k0 X} */
  num = cx_mul(cx_conj(ek0l), cx_make(cx_mul(t, t).re - cx_mul(r, r).re, cx_mul(t, t).im - cx_mul(r, r).im));
  num = cx_add(num, ek0l);
  cos_kl = cx_div(num, cx_scale(t, 2.0)).re;
  if (c->coskl) c->coskl[i] = cos_kl;
  c->imk[i] = fabs(cos_kl) > 1.0 ? acosh(fabs(cos_kl)) / c->l : 0.0;
  return SHW_OK;
}

int shw_cell_decay(const shw_cell *c, int M0, int nf, const double *f, double *imk, double *coskl, char *err)
{
  shw_stub st;
  shw_plate p;
  dec_ctx d;
  double x1[2] = {0.0, 0.0}, x2[2];
  int rc;
  if ((rc = shw_cell_check(c, err)) != SHW_OK) return rc;
  if (nf < 0 || (nf > 0 && (!f || !imk))) return fail(err, SHW_EINPUT, "bad frequency list");
  st.x = 0.0; st.d_up = c->d_up; st.w_up = c->w_up; st.d_down = c->d_down; st.w_down = c->w_down;
  p.h = c->h; p.mu = c->mu; p.rho = c->rho; p.nstubs = 1; p.stubs = &st;
  d.xr = 0.5 * fmax(c->w_up, c->w_down) + 20.0 * c->h;  /* evanescent modes gone: exp(-10 pi) */
  d.l = c->l; d.cs = sqrt(c->mu / c->rho); d.f = f; d.imk = imk; d.coskl = coskl;
  x2[0] = -d.xr; x2[1] = d.xr;
  return grd_sweep(&p, M0, 0.0, nf, f, 2, x1, x2, dec_visit, &d, err);
}

/* ---- Time of flight along a graded plate (issue 12; Fig. 11) --------- */

/* The time of the first envelope peak above half the largest at one point
** (parabola through the logs of three samples), or -1 when the envelope
** never exceeds `floor` (the wave does not get there) within [0, n dt). */
static double env_peak(const double *e, int n, double dt, double floor_)
{
  double emax = 0;
  int i;
  for (i = 0; i < n; i++) emax = fmax(emax, e[i]);
  if (emax < floor_) return -1.0;
  for (i = 1; i + 1 < n; i++)
    if (e[i] >= 0.5 * emax && e[i] >= e[i - 1] && e[i] > e[i + 1]) {
      double a = log(e[i - 1]), b = log(e[i]), c = log(e[i + 1]), den = a - 2 * b + c;
      return (i + (den < 0 ? 0.5 * (a - c) / den : 0.0)) * dt;
    }
  return -1.0;
}

#define TOF_FLOOR 0.5 /* envelope a point must reach: half the incident's unit amplitude */

int shw_cg_tof_many(const shw_plate *p, double eta, int M0, int np, const shw_pulse *P, int nx, const double *x2,
                    double *cg, double *tpeak, char *err)
{
  pls_ctx c;
  double *env = NULL, *tp = NULL, *zr = NULL;
  cx **A = NULL, *buf = NULL;
  int i, b, nkeep, rc = SHW_OK, ntmax = 0, one;
  if (!p || !P || !x2 || !cg || np < 1) return fail(err, SHW_EINPUT, "no plate, pulse, points or output");
  if (nx < 2) return fail(err, SHW_EINPUT, "nx = %d: the time of flight needs at least two points", nx);
  for (i = 0; i < nx; i++)
    if (!(x2[i] >= -DBL_MAX && x2[i] <= DBL_MAX) || (i > 0 && !(x2[i] > x2[i - 1])))
      return fail(err, SHW_EINPUT, "x2[%d] = %g: the points must be finite and strictly increasing", i, x2[i]);
  for (b = 0; b < np; b++) {
    if (!(P[b].nt > 0 && P[b].dt > 0 && P[b].tmax > 0 && P[b].nf >= 1))
      return fail(err, SHW_EINPUT, "the pulse grid is not set (shw_pulse_grid)");
    if (P[b].nt > ntmax) ntmax = P[b].nt;
  }
  one = 1;                                       /* one sweep for all when they share T */
  for (b = 1; b < np; b++) one = one && P[b].T == P[0].T;
  env = malloc(sizeof(double) * (size_t)nx * ntmax);
  tp = malloc(sizeof(double) * nx);
  zr = calloc(nx, sizeof(double));
  A = calloc((size_t)np, sizeof *A);
  buf = malloc(sizeof(cx) * (size_t)ntmax);
  if (!env || !tp || !zr || !A || !buf) { rc = fail(err, SHW_ENOMEM, "out of memory"); goto done; }
  for (b = 0; b < np; b++)
    if (!(A[b] = malloc(sizeof(cx) * (size_t)P[b].nf * nx))) { rc = fail(err, SHW_ENOMEM, "out of memory"); goto done; }
  memset(&c, 0, sizeof c);
  c.nrx = nx; c.x1 = zr; c.x2 = x2;
  c.cs = sqrt(p->mu / p->rho);
  for (b = 0; b < np && rc == SHW_OK; b += c.np) {  /* the spectra: one sweep, or one per burst */
    c.P = P + b; c.np = one ? np : 1; c.A = A + b;
    rc = pls_sweep(p, eta, M0, &c, err);
  }
  for (b = 0; b < np && rc == SHW_OK; b++) {
    double *cgb = cg + (size_t)b * nx;
    pls_synth(&P[b], nx, A[b], buf, NULL, NULL, env, NULL);
    nkeep = (int)floor(P[b].tmax / P[b].dt) + 1;
    if (nkeep > P[b].nt) nkeep = P[b].nt;
    for (i = 0; i < nx; i++) tp[i] = env_peak(env + (size_t)i * P[b].nt, nkeep, P[b].dt, TOF_FLOOR);
    for (i = 0; i < nx; i++) {  /* centred differences, one-sided at the ends */
      int l = i > 0 ? i - 1 : i, r = i + 1 < nx ? i + 1 : i;
      double dt = tp[r] - tp[l];
      cgb[i] = (tp[l] >= 0 && tp[r] >= 0 && tp[i] >= 0 && dt > 0) ? (x2[r] - x2[l]) / dt : -1.0;
    }
    if (tpeak) memcpy(tpeak + (size_t)b * nx, tp, sizeof(double) * nx);
  }
done:
  for (b = 0; A && b < np; b++) free(A[b]);
  free(A); free(buf); free(env); free(tp); free(zr);
  return rc;
}

int shw_cg_tof_eta(const shw_plate *p, double eta, int M0, const shw_pulse *P, int nx, const double *x2, double *cg,
                   double *tpeak, char *err)
{
  return shw_cg_tof_many(p, eta, M0, 1, P, nx, x2, cg, tpeak, err);
}

int shw_cg_tof(const shw_plate *p, int M0, const shw_pulse *P, int nx, const double *x2, double *cg,
               double *tpeak, char *err)
{
  return shw_cg_tof_eta(p, 0.0, M0, P, nx, x2, cg, tpeak, err);
}

/* ---------------------------------------------------------------------- */
/* Complex band structure of one cell, with loss (issue 10)               */
/* ---------------------------------------------------------------------- */
/*
** Every Bloch wave of the periodic cell at a real frequency, evanescent ones
** included, from Part 13's multimodal scattering of one cell.
**
** The cell's S-matrix.  The cell [-l/2, l/2] (its stubs centred at 0)
** is Part 13's plate with that one stub, cut at x2 = +-l/2 in the flat plate.
** In the plate's M modes, with a (b) the amplitudes of the waves towards
** +x2 (-x2) at the left boundary x2 = -l/2 and a', b' at the right one,
**   b = S11 a + S12 b',   a' = S21 a + S22 b'.
** It is built by Redheffer star products from the left: the full S-matrix of
** every step (grd_step_freq with all columns), the bounded propagators
** E = diag(exp(-i beta L)) of the segments between them, and of the flat
** parts X_0 + l/2, l/2 - X_last at the ends.  For a left part A and a step
** B meeting with amplitudes (towards +x2) alpha, (towards -x2) gamma:
**   alpha = D (A21 a + A22 B12 b'),  D = (I - A22 B11)^-1,
**   S21 = B21 Y1,  S22 = B22 + B21 Y2,  S11 = A11 + A12 B11 Y1,
**   S12 = A12 (B12 + B11 Y2),  [Y1 Y2] = D [A21  A22 B12];
** only I - A22 B11 is inverted, which is well conditioned (A22, B11 are
** reflections, bounded by 1 in a passive guide; the weak transmissions of
** the evanescent modes, ~ exp(-kappa L), are never inverted).
**
** The Bloch waves.  A Bloch wave has a' = lambda a, b' = lambda b, lambda =
** exp(-i k l) (time factor exp(+i omega t)); the two equations above give
** the generalized eigenproblem of the S-matrix blocks (CAMFR's GEV form)
**   [S21  0; S11 -I] x = lambda [I -S22; 0 -S12] x,    x = (a; b),     (G)
** whose matrices are bounded.  It is solved as a standard eigenproblem by
** the shift-and-invert transform, exact for any sigma that is not an
** eigenvalue:
**   C = (A - sigma B)^-1 B,   C x = nu x,   lambda = sigma + 1 / nu,
** with |sigma| ~ 1 off the real axis and off the unit circle (gaps put
** lambda on the real axis, pass bands on the circle): the waves of
** interest (|lambda| ~ 1) have |nu| ~ 1, the strongly evanescent ones
** cluster at nu ~ 0 (lambda -> infinity) and nu ~ -1/sigma (lambda -> 0),
** harmlessly.  A - sigma B is LU-factorised with pivoting; a pivot ratio
** below CB_RCOND (sigma next to an eigenvalue) moves to the next sigma.
** C is reduced to Hessenberg form and then to its Schur form T = Z^H C Z by
** single-shift QR (Wilkinson shifts, Givens rotations); eigenvectors are
** Z times those of T (back substitution).
**
** Forward and backward.  The eigenvalues come in pairs, lambda and about
** 1 / lambda.  A wave is forward (towards +x2) when
**   p + d > 0,   d = -ln |lambda|  (its decay towards +x2 over one cell),
**   p = sum_m N_m Re(z_m conj(a_m + b_m)(a_m - b_m)) / sum_m N_m |z_m| (|a_m|^2 + |b_m|^2),
** z_m = (1 + i eta) beta_m: p in [-1, 1] is its power along +x2 (Part 13's
** flux, per unit of its modal power scale).  In a lossless plate a wave
** with |lambda| != 1 carries no power (P(x + l) = |lambda|^2 P(x) = P(x)),
** so exactly one of p and d is nonzero and the other is rounding; with
** loss they have the same sign (a wave is absorbed where it goes).  No
** tolerance on |lambda| = 1 is used.  A forward wave is reported as
** |Re k| l / pi in [0, 1] (the `bands` k), Im k = d / l >= 0 its decay
** rate [1/m] (exactly 0 for a lossless wave with |p| > |d|: a travelling
** one), p, and its parity in x1 (a cell with equal stubs on both faces:
** the even (S) or odd (A) plate modes carry it; '-' otherwise).
*/

#define CB_RCOND 1e-11        /* smallest pivot ratio of A - sigma B accepted before moving sigma */
#define CB_ITMAX 60           /* QR iterations per eigenvalue before giving up */
#define CB_EXC_EVERY 10       /* every 10th QR iteration uses an exceptional shift, */
#define CB_EXC_SHIFT 0.75     /* ... 0.75 |subdiagonal| past the corner (LAPACK's zlahqr's): breaks a cycle */
#define CB_VBIG 1e100         /* an eigenvector's back-substitution is rescaled before it overflows, */
#define CB_VSMALL 1e-100      /* ... by this factor */
/* CB_M0: the default truncation (the prelude) */
#define CB_DEFL 1e-6          /* a subdiagonal below eps CB_DEFL ||C|| is dropped: the strongly evanescent
                                 waves cluster at nu ~ 0, where a purely relative test never deflates */

/* Rotation c (real), s (complex) with [c s; -conj(s) c] (f; g) = (r; 0). */
static void cb_givens(cx f, cx g, double *c, cx *s)
{
  double af = hypot(f.re, f.im), ag = hypot(g.re, g.im), nrm;
  if (ag == 0.0) { *c = 1.0; *s = cx_make(0.0, 0.0); return; }
  if (af == 0.0) { *c = 0.0; *s = cx_make(1.0, 0.0); return; }
  nrm = hypot(af, ag);
  *c = af / nrm;
  *s = cx_scale(cx_mul(cx_make(f.re / af, f.im / af), cx_conj(g)), 1.0 / nrm);
}

/* Rows p, p+1 of the n x n H, columns j0..n-1, times the rotation. */
static void cb_rot_rows(int n, cx *H, int p, int j0, double c, cx s)
{
  int j;
  for (j = j0; j < n; j++) {
    cx x = H[p * n + j], y = H[(p + 1) * n + j];
    H[p * n + j] = cx_add(cx_scale(x, c), cx_mul(s, y));
    H[(p + 1) * n + j] = cx_add(cx_scale(cx_mul(cx_conj(s), x), -1.0), cx_scale(y, c));
  }
}

/* Columns p, p+1 of the n x n H, rows 0..i1, times the rotation's adjoint. */
static void cb_rot_cols(int n, cx *H, int p, int i1, double c, cx s)
{
  int i;
  for (i = 0; i <= i1; i++) {
    cx x = H[i * n + p], y = H[i * n + p + 1];
    H[i * n + p] = cx_add(cx_scale(x, c), cx_mul(cx_conj(s), y));
    H[i * n + p + 1] = cx_add(cx_scale(cx_mul(s, x), -1.0), cx_scale(y, c));
  }
}

/* cb_eig: the eigenvalues w[n] of the complex n x n H, overwritten by its
** Schur form T = Z^H H Z (Z [n x n] out, unitary).  SHW_OK or SHW_ENUMERIC
** (no convergence). */
static int cb_eig(int n, cx *H, cx *w, cx *Z, char *err)
{
  int i, k, l, ihi, iter = 0;
  double nrm = 0.0, c;
  cx s;
  for (i = 0; i < n * n; i++) { Z[i] = cx_make(0.0, 0.0); nrm = fmax(nrm, cx_abs1(H[i])); }
  for (i = 0; i < n; i++) Z[i * n + i] = cx_make(1.0, 0.0);
  if (nrm == 0.0) nrm = 1.0;
  for (k = 0; k + 2 < n; k++)                  /* Hessenberg form by rotations */
    for (i = n - 1; i >= k + 2; i--) {
      if (H[i * n + k].re == 0.0 && H[i * n + k].im == 0.0) continue;
      cb_givens(H[(i - 1) * n + k], H[i * n + k], &c, &s);
      cb_rot_rows(n, H, i - 1, k, c, s);
      H[i * n + k] = cx_make(0.0, 0.0);
      cb_rot_cols(n, H, i - 1, n - 1, c, s);
      cb_rot_cols(n, Z, i - 1, n - 1, c, s);
    }
  ihi = n - 1;
  while (ihi >= 1) {                           /* shifted QR on the active block l..ihi */
    cx mu, f, g;
    for (l = ihi; l > 0; l--) {
      double sc = cx_abs1(H[(l - 1) * n + l - 1]) + cx_abs1(H[l * n + l]);
      sc = fmax(sc, CB_DEFL * nrm);            /* relative, or negligible against ||C|| */
      if (cx_abs1(H[l * n + l - 1]) <= DBL_EPSILON * sc) { H[l * n + l - 1] = cx_make(0.0, 0.0); break; }
    }
    if (l == ihi) { ihi--; iter = 0; continue; }
    if (++iter > CB_ITMAX) return fail(err, SHW_ENUMERIC, "the Bloch eigenvalues did not converge (QR)");
    if (iter % CB_EXC_EVERY == 0) {            /* exceptional shift */
      mu = cx_add(H[ihi * n + ihi], cx_make(CB_EXC_SHIFT * cx_abs1(H[ihi * n + ihi - 1]), 0.0));
    } else {                                   /* Wilkinson: the eigenvalue of the trailing 2 x 2 nearer to its end */
      cx a = H[(ihi - 1) * n + ihi - 1], b = H[(ihi - 1) * n + ihi], cc = H[ihi * n + ihi - 1], d = H[ihi * n + ihi];
      cx hd = cx_scale(cx_make(a.re - d.re, a.im - d.im), 0.5), disc = grd_csqrt(cx_add(cx_mul(hd, hd), cx_mul(b, cc)));
      cx m1 = cx_add(cx_scale(cx_add(a, d), 0.5), disc), m2 = cx_make(0.5 * (a.re + d.re) - disc.re, 0.5 * (a.im + d.im) - disc.im);
      mu = cx_abs1(cx_make(m1.re - d.re, m1.im - d.im)) < cx_abs1(cx_make(m2.re - d.re, m2.im - d.im)) ? m1 : m2;
    }
    f = cx_make(H[l * n + l].re - mu.re, H[l * n + l].im - mu.im);
    g = H[(l + 1) * n + l];
    for (k = l; k < ihi; k++) {                /* chase the bulge */
      if (k > l) { f = H[k * n + k - 1]; g = H[(k + 1) * n + k - 1]; }
      cb_givens(f, g, &c, &s);
      cb_rot_rows(n, H, k, k > l ? k - 1 : k, c, s);
      if (k > l) H[(k + 1) * n + k - 1] = cx_make(0.0, 0.0);
      cb_rot_cols(n, H, k, k + 2 < ihi ? k + 2 : ihi, c, s);
      cb_rot_cols(n, Z, k, n - 1, c, s);
    }
  }
  for (i = 0; i < n; i++) w[i] = H[i * n + i];
  return SHW_OK;
}

/* cb_eigvec: the eigenvector x [n] (unit 2-norm) of eigenvalue k of the
** Schur form T, Z of cb_eig: back substitution in T, then Z v (v [n] work).
** Near-equal diagonal entries get the divisor eps ||T|| (as LAPACK's ztrevc),
** and the vector is rescaled before it could overflow. */
static void cb_eigvec(int n, const cx *T, const cx *Z, int k, cx *v, cx *x)
{
  int i, j;
  double nrm = 0.0, big = 1.0, s2 = 0.0, smin;
  for (i = 0; i < n * n; i++) nrm = fmax(nrm, cx_abs1(T[i]));
  smin = DBL_EPSILON * (nrm > 0.0 ? nrm : 1.0);
  for (i = 0; i < n; i++) v[i] = cx_make(i == k ? 1.0 : 0.0, 0.0);
  for (i = k - 1; i >= 0; i--) {
    cx sum = cx_make(0.0, 0.0), den = cx_make(T[i * n + i].re - T[k * n + k].re, T[i * n + i].im - T[k * n + k].im);
    for (j = i + 1; j <= k; j++) sum = cx_add(sum, cx_mul(T[i * n + j], v[j]));
    if (cx_abs1(den) < smin) den = cx_make(smin, 0.0);
    v[i] = cx_scale(cx_div(sum, den), -1.0);
    big = fmax(big, cx_abs1(v[i]));
    if (big > CB_VBIG) {
      for (j = i; j <= k; j++) v[j] = cx_scale(v[j], CB_VSMALL);
      big *= CB_VSMALL;
    }
  }
  for (i = 0; i < n; i++) {
    cx t = cx_make(0.0, 0.0);
    for (j = 0; j <= k; j++) t = cx_add(t, cx_mul(Z[i * n + j], v[j]));
    x[i] = t;
    s2 += t.re * t.re + t.im * t.im;
  }
  s2 = s2 > 0.0 ? 1.0 / sqrt(s2) : 1.0;
  for (i = 0; i < n; i++) x[i] = cx_scale(x[i], s2);
}

/* A two-port S-matrix: nl modes at the left port, nr at the right. */
typedef struct cb_smat { int nl, nr; cx *R11, *T12, *T21, *R22; } cb_smat;

/* S <- S star B, B the step (nr modes left, nn right) with blocks b11
** [nr x nr], b12 [nr x nn], b21 [nn x nr], b22 [nn x nn] (row strides
** l11 .. l22).  The blocks of S are reallocated for the new right port. */
static int cb_star(cb_smat *S, int nn, const cx *b11, int l11, const cx *b12, int l12, const cx *b21, int l21,
                   const cx *b22, int l22, char *err)
{
  int nl = S->nl, nr = S->nr, nc = nl + nn, i, rc = SHW_OK;
  size_t mx = (size_t)nr * (size_t)(nl > nn ? nl : nn);   /* W: B11 Y1 [nr x nl], then B12 + B11 Y2 [nr x nn] */
  cx *D = malloc(sizeof(cx) * (size_t)nr * nr), *Y = malloc(sizeof(cx) * (size_t)nr * nc), *W = malloc(sizeof(cx) * mx);
  cx *T21 = malloc(sizeof(cx) * (size_t)nn * nl), *R22 = malloc(sizeof(cx) * (size_t)nn * nn);
  cx *T12 = malloc(sizeof(cx) * (size_t)nl * nn);
  int *piv = malloc(sizeof(int) * (size_t)nr);
  if (!D || !Y || !W || !T21 || !R22 || !T12 || !piv) { rc = fail(err, SHW_ENOMEM, "out of memory"); goto out; }
  grd_gemm(nr, nr, nr, -1.0, S->R22, nr, b11, l11, D, nr, 0);          /* D = I - A22 B11 */
  for (i = 0; i < nr; i++) D[i * nr + i].re += 1.0;
  if (clu_factor(nr, D, piv, NULL) != 0) { rc = fail(err, SHW_ENUMERIC, "singular cascade matrix in the cell"); goto out; }
  grd_copy(nr, nl, 1.0, S->T21, nl, Y, nc);                           /* Y = [A21  A22 B12] */
  grd_gemm(nr, nr, nn, 1.0, S->R22, nr, b12, l12, Y + nl, nc, 0);
  clu_solve(nr, nc, D, piv, Y);
  grd_gemm(nn, nr, nl, 1.0, b21, l21, Y, nc, T21, nl, 0);              /* S21 = B21 Y1 */
  grd_copy(nn, nn, 1.0, b22, l22, R22, nn);                             /* S22 = B22 + B21 Y2 */
  grd_gemm(nn, nr, nn, 1.0, b21, l21, Y + nl, nc, R22, nn, 1);
  grd_gemm(nr, nr, nl, 1.0, b11, l11, Y, nc, W, nl, 0);                /* S11 = A11 + A12 B11 Y1 */
  grd_gemm(nl, nr, nl, 1.0, S->T12, nr, W, nl, S->R11, nl, 1);
  grd_copy(nr, nn, 1.0, b12, l12, W, nn);                               /* S12 = A12 (B12 + B11 Y2) */
  grd_gemm(nr, nr, nn, 1.0, b11, l11, Y + nl, nc, W, nn, 1);
  grd_gemm(nl, nr, nn, 1.0, S->T12, nr, W, nn, T12, nn, 0);
  free(S->T21); free(S->R22); free(S->T12);
  S->T21 = T21; S->R22 = R22; S->T12 = T12; S->nr = nn;
  T21 = R22 = T12 = NULL;
out:
  free(D); free(Y); free(W); free(T21); free(R22); free(T12); free(piv);
  return rc;
}

/* The right port of S moved by L along a segment whose modes have beta. */
static void cb_propagate(cb_smat *S, const cx *beta, double L)
{
  int p, q, nl = S->nl, nr = S->nr;
  for (p = 0; p < nr; p++) {
    cx e = grd_expm(beta[p], L);
    for (q = 0; q < nr; q++) {
      S->R22[p * nr + q] = cx_mul(S->R22[p * nr + q], e);
      S->R22[q * nr + p] = cx_mul(S->R22[q * nr + p], e);
    }
    for (q = 0; q < nl; q++) {
      S->T21[p * nl + q] = cx_mul(S->T21[p * nl + q], e);
      S->T12[q * nr + p] = cx_mul(S->T12[q * nr + p], e);
    }
  }
}

/* The lossless or lossy beta of mode j of segment s, at SH0's wavenumber
** k0 = omega / c of the lossless plate or kc of the lossy one (not the
** Bloch k that these functions seek). */
static cx cb_beta(const grd_model *m, int s, int j, double k0, cx kc)
{
  double H = m->seg[s].b - m->seg[s].a;
  return m->eta > 0.0 ? grd_beta_loss(kc, m->stride * j, H) : grd_beta(k0, m->stride * j, H);
}

static void cb_ends(cb_smat *S, const cx *b0, double La, const cx *b1, double Lb);

/* The S-matrix of the cell of period l (m: its one-stub plate) at f, with
** the ports at x2 = -l/2 and l/2; beta [m->mtot] (out). */
static int cb_cell_smat(grd_model *m, double l, double f, cb_smat *S, cx *beta, char *err)
{
  int i, j, s, rc, nif = m->nseg - 1, n0 = m->seg[0].M;
  double k0 = 2.0 * PI * f / m->cs;  /* SH0's omega / c */
  cx kc = m->eta > 0.0 ? grd_kloss(k0, m->eta) : cx_make(k0, 0.0);
  for (s = 0; s < m->nseg; s++)
    for (j = 0; j < m->seg[s].M; j++) beta[m->seg[s].off + j] = cb_beta(m, s, j, k0, kc);
  for (i = 0; i < m->nstep; i++) {
    grd_step *st = &m->step[i];
    size_t mx = (size_t)(st->ms > st->mb ? st->ms : st->mb);
    st->kept_s = st->ms;
    st->kept_b = st->mb;
    if (grd_step_reserve(st, mx * mx) != SHW_OK) return fail(err, SHW_ENOMEM, "out of memory");
    if ((rc = grd_step_freq(m, st, beta, err)) != SHW_OK) return rc;
  }
  {                                            /* start: the first step itself */
    const grd_step *st = &m->step[m->istep[0]];
    int sm = m->lsmall[0], n1 = m->seg[1].M;
    S->nl = n0;
    S->nr = n1;
    S->R11 = malloc(sizeof(cx) * (size_t)n0 * n0); S->R22 = malloc(sizeof(cx) * (size_t)n1 * n1);
    S->T12 = malloc(sizeof(cx) * (size_t)n0 * n1); S->T21 = malloc(sizeof(cx) * (size_t)n1 * n0);
    if (!S->R11 || !S->R22 || !S->T12 || !S->T21) return fail(err, SHW_ENOMEM, "out of memory");
    grd_copy(n0, n0, 1.0, sm ? st->rSS : st->rBB, sm ? st->kept_s : st->kept_b, S->R11, n0);
    grd_copy(n0, n1, 1.0, sm ? st->tSB : st->tBS, sm ? st->kept_b : st->kept_s, S->T12, n1);
    grd_copy(n1, n0, 1.0, sm ? st->tBS : st->tSB, sm ? st->kept_s : st->kept_b, S->T21, n0);
    grd_copy(n1, n1, 1.0, sm ? st->rBB : st->rSS, sm ? st->kept_b : st->kept_s, S->R22, n1);
  }
  for (i = 1; i < nif; i++) {
    const grd_step *st = &m->step[m->istep[i]];
    cb_propagate(S, beta + m->seg[i].off, m->seg[i].hi - m->seg[i].lo);
    if (m->lsmall[i]) rc = cb_star(S, st->mb, st->rSS, st->kept_s, st->tSB, st->kept_b, st->tBS, st->kept_s, st->rBB, st->kept_b, err);
    else rc = cb_star(S, st->ms, st->rBB, st->kept_b, st->tBS, st->kept_s, st->tSB, st->kept_b, st->rSS, st->kept_s, err);
    if (rc != SHW_OK) return rc;
  }
  cb_ends(S, beta + m->seg[0].off, m->seg[0].hi + 0.5 * l, beta + m->seg[nif].off, 0.5 * l - m->seg[nif].lo);
  return SHW_OK;
}

/* The ports of S moved out by La (left, modes beta b0) and Lb (right, b1)
** along the flat plate. */
static void cb_ends(cb_smat *S, const cx *b0, double La, const cx *b1, double Lb)
{
  {
    int p, q, n0 = S->nl, n1 = S->nr;
    for (p = 0; p < n0; p++)
      for (q = 0; q < n0; q++) S->R11[p * n0 + q] = cx_mul(S->R11[p * n0 + q], cx_mul(grd_expm(b0[p], La), grd_expm(b0[q], La)));
    for (p = 0; p < n1; p++)
      for (q = 0; q < n1; q++) S->R22[p * n1 + q] = cx_mul(S->R22[p * n1 + q], cx_mul(grd_expm(b1[p], Lb), grd_expm(b1[q], Lb)));
    for (p = 0; p < n1; p++)
      for (q = 0; q < n0; q++) {
        S->T21[p * n0 + q] = cx_mul(S->T21[p * n0 + q], cx_mul(grd_expm(b1[p], Lb), grd_expm(b0[q], La)));
        S->T12[q * n1 + p] = cx_mul(S->T12[q * n1 + p], cx_mul(grd_expm(b0[q], La), grd_expm(b1[p], Lb)));
      }
  }
}

static void cb_smat_free(cb_smat *S) { free(S->R11); free(S->T12); free(S->T21); free(S->R22); memset(S, 0, sizeof *S); }

/* One forward wave before sorting. */
typedef struct cb_wave { double re, im, flux; char parity; } cb_wave;

static int cb_wave_cmp(const void *pa, const void *pb)
{
  const cb_wave *a = pa, *b = pb;
  if (a->im != b->im) return a->im < b->im ? -1 : 1;
  if (a->re != b->re) return a->re < b->re ? -1 : 1;
  return (a->parity > b->parity) - (a->parity < b->parity);
}

/* Candidates in the order of |d| = |ln |lambda||, then index. */
typedef struct cb_cand { double ad; int j; } cb_cand;

static int cb_cand_cmp(const void *pa, const void *pb)
{
  const cb_cand *a = pa, *b = pb;
  if (a->ad != b->ad) return a->ad < b->ad ? -1 : 1;
  return (a->j > b->j) - (a->j < b->j);
}

/* cb_pencil: C [n x n] = (A - sigma B)^-1 B (n = 2 n0), the shift-and-invert
** transform of the Bloch pencil (G) on the blocks of the cell S-matrix S
** (n0 modes at each port), with *sigma the first of three shifts whose
** pivot ratio is at least CB_RCOND; A, B [n x n] and piv [n] are work.
** Returns SHW_OK or SHW_ENUMERIC (every shift next to an eigenvalue). */
static int cb_pencil(const cb_smat *S, int n0, double f, cx *A, cx *B, cx *C, int *piv, cx *sigma, char *err)
{
  static const double sig_r[3] = {0.7, 0.6, 1.4}, sig_a[3] = {2.0, -1.1, 0.5};  /* |sigma|, arg sigma */
  int n = 2 * n0, i, j, t;
  for (i = 0; i < n * n; i++) B[i] = cx_make(0.0, 0.0);      /* B = [I -S22; 0 -S12] */
  for (i = 0; i < n0; i++) {
    B[i * n + i] = cx_make(1.0, 0.0);
    for (j = 0; j < n0; j++) {
      B[i * n + n0 + j] = cx_scale(S->R22[i * n0 + j], -1.0);
      B[(n0 + i) * n + n0 + j] = cx_scale(S->T12[i * n0 + j], -1.0);
    }
  }
  for (t = 0; t < 3; t++) {                    /* C = (A - sigma B)^-1 B, A = [S21 0; S11 -I] */
    double pmin = HUGE_VAL, pmax = 0.0;
    *sigma = cx_make(sig_r[t] * cos(sig_a[t]), sig_r[t] * sin(sig_a[t]));
    for (i = 0; i < n0; i++)
      for (j = 0; j < n0; j++) {
        A[i * n + j] = S->T21[i * n0 + j];
        A[i * n + n0 + j] = cx_make(0.0, 0.0);
        A[(n0 + i) * n + j] = S->R11[i * n0 + j];
        A[(n0 + i) * n + n0 + j] = cx_make(i == j ? -1.0 : 0.0, 0.0);
      }
    for (i = 0; i < n * n; i++)
      A[i] = cx_make(A[i].re - (sigma->re * B[i].re - sigma->im * B[i].im), A[i].im - (sigma->re * B[i].im + sigma->im * B[i].re));
    if (clu_factor(n, A, piv, NULL) != 0) continue;
    for (i = 0; i < n; i++) { double a = hypot(A[i * n + i].re, A[i * n + i].im); pmin = fmin(pmin, a); pmax = fmax(pmax, a); }
    if (pmin >= CB_RCOND * pmax) break;
  }
  if (t == 3) return fail(err, SHW_ENUMERIC, "singular Bloch pencil at f = %g Hz", f);
  memcpy(C, B, sizeof(cx) * (size_t)n * n);
  clu_solve(n, n, A, piv, C);
  return SHW_OK;
}

/* The want least evanescent forward Bloch waves of the cell (model m,
** period l) at f, sorted by decay (then Re k): *nw (out, <= want) of them
** into w [want].  The eigenvalues are visited by increasing |ln |lambda||
** and only their eigenvectors formed, until want forward ones are found.
** sym: the cell has equal stubs on both faces (parity defined). */
static int cb_waves(grd_model *m, double l, int sym, double f, int want, cb_wave *w, int *nw, char *err)
{
  int n0 = m->seg[0].M, n = 2 * n0, i, j, rc, *piv = NULL;
  cb_smat S;
  cx *beta = malloc(sizeof(cx) * (size_t)m->mtot), *A = malloc(sizeof(cx) * (size_t)n * n), *B = malloc(sizeof(cx) * (size_t)n * n);
  cx *C = malloc(sizeof(cx) * (size_t)n * n), *V = malloc(sizeof(cx) * (size_t)n), *Z = malloc(sizeof(cx) * (size_t)n * n);
  cx *ev = malloc(sizeof(cx) * (size_t)n), *v = malloc(sizeof(cx) * (size_t)n), sigma = cx_make(0.0, 0.0);
  cb_cand *cand = malloc(sizeof(cb_cand) * (size_t)n);
  int nc = 0, q;
  memset(&S, 0, sizeof S);
  piv = malloc(sizeof(int) * (size_t)n);
  *nw = 0;
  if (!beta || !A || !B || !C || !V || !Z || !ev || !v || !piv || !cand) { rc = fail(err, SHW_ENOMEM, "out of memory"); goto out; }
  if ((rc = cb_cell_smat(m, l, f, &S, beta, err)) != SHW_OK) goto out;
  if ((rc = cb_pencil(&S, n0, f, A, B, C, piv, &sigma, err)) != SHW_OK) goto out;
  if ((rc = cb_eig(n, C, ev, Z, err)) != SHW_OK) goto out;
  for (j = 0; j < n; j++) {
    cx lam;
    if (ev[j].re == 0.0 && ev[j].im == 0.0) continue;       /* lambda = infinity: backward */
    lam = cx_add(sigma, cx_div(cx_make(1.0, 0.0), ev[j]));
    cand[nc].ad = fabs(log(hypot(lam.re, lam.im)));
    cand[nc++].j = j;
  }
  qsort(cand, nc, sizeof(cb_cand), cb_cand_cmp);
  for (q = 0; q < nc && *nw < want; q++) {
    double d, p = 0.0, sc = 0.0, we = 0.0, wo = 0.0, H = m->seg[0].b - m->seg[0].a;
    cx lam;
    j = cand[q].j;
    lam = cx_add(sigma, cx_div(cx_make(1.0, 0.0), ev[j]));
    d = -log(hypot(lam.re, lam.im));
    cb_eigvec(n, C, Z, j, v, V);
    for (i = 0; i < n0; i++) {
      cx a = V[i], b = V[n0 + i], z = cx_mul(cx_make(1.0, m->eta), beta[m->seg[0].off + i]);
      cx u = cx_add(a, b), du = cx_make(a.re - b.re, a.im - b.im);
      double N = grd_norm(m->stride * i, H), e2 = a.re * a.re + a.im * a.im + b.re * b.re + b.im * b.im;
      p += N * cx_mul(z, cx_mul(cx_conj(u), du)).re;
      sc += N * hypot(z.re, z.im) * e2;
      if ((m->stride * i) % 2 == 0) we += e2; else wo += e2;
    }
    p = sc > 0.0 ? p / sc : 0.0;
    if (!(p + d > 0.0)) continue;                             /* backward (or NaN) */
    w[*nw].re = fabs(atan2(lam.im, lam.re)) / PI;
    w[*nw].im = (m->eta == 0.0 && fabs(p) > fabs(d)) ? 0.0 : d / l;
    w[*nw].flux = p;
    w[*nw].parity = m->stride == 2 ? 'S' : !sym ? '-' : we >= wo ? 'S' : 'A';
    ++*nw;
  }
  qsort(w, *nw, sizeof(cb_wave), cb_wave_cmp);
out:
  cb_smat_free(&S);
  free(beta); free(A); free(B); free(C); free(V); free(Z); free(ev); free(v); free(piv); free(cand);
  return rc;
}

/* The one-stub plate of cell c, modelled with M0 plate modes. */
static int cb_model(const shw_cell *c, int M0, double eta, int even, grd_model *m, char *err)
{
  shw_stub st;
  shw_plate p;
  int rc;
  if ((rc = shw_cell_check(c, err)) != SHW_OK) return rc;
  if (!(eta >= 0.0 && eta <= 1.0)) return fail(err, SHW_EINPUT, "eta must be a number in [0, 1]");
  st.x = 0.0; st.d_up = c->d_up; st.w_up = c->w_up; st.d_down = c->d_down; st.w_down = c->w_down;
  p.h = c->h; p.mu = c->mu; p.rho = c->rho; p.nstubs = 1; p.stubs = &st;
  if ((rc = grd_model_build(m, &p, M0, even, err)) != SHW_OK) return rc;
  m->eta = eta;
  return SHW_OK;
}

static int cb_symmetric(const shw_cell *c)
{
  int up = stub_present(c->d_up, c->w_up), dn = stub_present(c->d_down, c->w_down);
  return up == dn && (!up || (c->d_up == c->d_down && c->w_up == c->w_down));
}

/* The segment model of a general cell (Part 12) of stubs of the plate's
** material: each stub as a graded-plate stub of one face (as
** shw_stubs_read_faces), the breakpoints from both faces.  A stub of
** another material is refused (the steps have no layered cross-sections). */
static int gcb_plate(const shw_gcell *g, shw_stub *st, shw_plate *p, char *err);
static int gcb_model(const shw_gcell *g, int M0, double eta, grd_model *m, char *err)
{
  shw_stub st[SHW_GCELL_MAXSTUBS];
  shw_plate p;
  int rc;
  if ((rc = shw_gcell_check(g, err)) != SHW_OK) return rc;
  if (!(eta >= 0.0 && eta <= 1.0)) return fail(err, SHW_EINPUT, "eta must be a number in [0, 1]");
  if ((rc = gcb_plate(g, st, &p, err)) != SHW_OK) return rc;
  if ((rc = grd_model_build(m, &p, M0, 0, err)) != SHW_OK) return rc;
  m->eta = eta;
  return SHW_OK;
}

/* gcb_plate: the graded plate p of general cell g's stubs (st
** [SHW_GCELL_MAXSTUBS], out; p points at it), as gcb_model. */
static int gcb_plate(const shw_gcell *g, shw_stub *st, shw_plate *p, char *err)
{
  int i;
  if (g->nstubs == 0) return fail(err, SHW_EINPUT, "the complex bands of a general cell need at least one stub");
  for (i = 0; i < g->nstubs; i++) {
    const shw_cstub *c = &g->stubs[i];
    if (c->mu != g->mu || c->rho != g->rho)
      return fail(err, SHW_EINPUT, "stubs[%d] is of its own material: the complex bands' segment model has stubs of the plate's "
                  "material only (layered cross-sections are not implemented)", i);
    st[i].x = c->x;
    st[i].d_up = c->face == SHW_FACE_UP ? c->d : 0.0; st[i].w_up = c->face == SHW_FACE_UP ? c->w : 0.0;
    st[i].d_down = c->face == SHW_FACE_DOWN ? c->d : 0.0; st[i].w_down = c->face == SHW_FACE_DOWN ? c->w : 0.0;
  }
  p->h = g->h; p->mu = g->mu; p->rho = g->rho; p->nstubs = g->nstubs; p->stubs = st;
  return SHW_OK;
}

static int cb_run(grd_model *m, double l, int sym, int nf, const double *f, int nw, shw_bloch *w, char *err);

int shw_gcell_cbands(const shw_gcell *c, int M0, double eta, int nf, const double *f, int nw, shw_bloch *w, char *err)
{
  grd_model m;
  int rc;
  if (M0 == 0) M0 = CB_M0;
  if (M0 < 1 || M0 > SHW_GRADED_M0MAX) return fail(err, SHW_EINPUT, "M0 must be in [1, %d] (0: %d)", SHW_GRADED_M0MAX, CB_M0);
  if (nf < 0 || (nf > 0 && !f)) return fail(err, SHW_EINPUT, "bad frequency list");
  if (nw < 1 || nw > M0) return fail(err, SHW_EINPUT, "the number of waves must be in [1, M0 = %d]", M0);
  if ((rc = gcb_model(c, M0, eta, &m, err)) != SHW_OK) return rc;
  return cb_run(&m, c->l, gcell_symmetric(c, NULL), nf, f, nw, w, err);
}

int shw_cell_cbands(const shw_cell *c, int M0, double eta, int nf, const double *f, int nw, shw_bloch *w, char *err)
{
  grd_model m;
  int rc;
  if (M0 == 0) M0 = CB_M0;
  if (M0 < 1 || M0 > SHW_GRADED_M0MAX) return fail(err, SHW_EINPUT, "M0 must be in [1, %d] (0: %d)", SHW_GRADED_M0MAX, CB_M0);
  if (nf < 0 || (nf > 0 && !f)) return fail(err, SHW_EINPUT, "bad frequency list");
  if (nw < 1 || nw > M0) return fail(err, SHW_EINPUT, "the number of waves must be in [1, M0 = %d]", M0);
  if ((rc = cb_model(c, M0, eta, 0, &m, err)) != SHW_OK) return rc;
  return cb_run(&m, c->l, cb_symmetric(c), nf, f, nw, w, err);
}

/* cb_run: the nw least evanescent forward Bloch waves of the cell model m
** (period l; sym: mirror-symmetric about x1 = 0, parities S/A) at each of
** the nf frequencies f into w[nf * nw]; frees m.  Returns a status. */
static int cb_run(grd_model *m, double l, int sym, int nf, const double *f, int nw, shw_bloch *w, char *err)
{
  cb_wave *buf;
  int i, j, n, rc = SHW_OK;
  buf = malloc(sizeof(cb_wave) * (size_t)m->seg[0].M);
  if (!buf) { grd_model_free(m); return fail(err, SHW_ENOMEM, "out of memory"); }
  for (i = 0; i < nf && rc == SHW_OK; i++) {
    if (!(f[i] > 0.0 && f[i] <= DBL_MAX)) { rc = fail(err, SHW_EINPUT, "f[%d] = %g must be a finite number > 0 [Hz]", i, f[i]); break; }
    if ((rc = cb_waves(m, l, sym, f[i], nw, buf, &n, err)) != SHW_OK) break;
    if (n < nw) { rc = fail(err, SHW_ENUMERIC, "only %d forward Bloch waves found at f = %g Hz (asked for %d)", n, f[i], nw); break; }
    for (j = 0; j < nw; j++) {
      shw_bloch *b = &w[(size_t)i * nw + j];
      b->re_kl_over_pi = buf[j].re; b->im_k = buf[j].im; b->flux = buf[j].flux; b->parity = buf[j].parity;
    }
  }
  free(buf);
  grd_model_free(m);
  return rc;
}

int shw_cell_imk(const shw_cell *c, int M0, double eta, int nf, const double *f, double *imk, char *err)
{
  grd_model m;
  cb_wave *buf;
  int i, n, rc = SHW_OK, sym;
  if (M0 == 0) M0 = CB_M0;
  if (M0 < 1 || M0 > SHW_GRADED_M0MAX) return fail(err, SHW_EINPUT, "M0 must be in [1, %d] (0: %d)", SHW_GRADED_M0MAX, CB_M0);
  if (nf < 0 || (nf > 0 && (!f || !imk))) return fail(err, SHW_EINPUT, "bad frequency list");
  sym = cb_symmetric(c);
  if ((rc = cb_model(c, M0, eta, sym, &m, err)) != SHW_OK) return rc;   /* symmetric: the even modes only */
  buf = malloc(sizeof(cb_wave) * (size_t)m.seg[0].M);
  if (!buf) { grd_model_free(&m); return fail(err, SHW_ENOMEM, "out of memory"); }
  for (i = 0; i < nf && rc == SHW_OK; i++) {
    if (!(f[i] > 0.0 && f[i] <= DBL_MAX)) { rc = fail(err, SHW_EINPUT, "f[%d] = %g must be a finite number > 0 [Hz]", i, f[i]); break; }
    if ((rc = cb_waves(&m, c->l, sym, f[i], 1, buf, &n, err)) != SHW_OK) break;
    if (n < 1) { rc = fail(err, SHW_ENUMERIC, "no forward Bloch wave found at f = %g Hz", f[i]); break; }
    imk[i] = buf[0].im;
  }
  free(buf);
  grd_model_free(&m);
  return rc;
}

/* ---------------------------------------------------------------------- */
/* Stop locations (the paper's Fig. 8): simulated and predicted           */
/* ---------------------------------------------------------------------- */

#define STOP_STEP_PER_2H 10    /* mid-plane samples per plate thickness 2h */
#define STOP_TAIL_H 20.0       /* samples run 20 h past the last stub: evanescent modes down by exp(-10 pi) */

/* The order of the stubs along x2: idx[0..n-1]. */
static void stub_order(const shw_plate *p, int *idx)
{
  int i, j;
  for (i = 0; i < p->nstubs; i++) idx[i] = i;
  for (i = 1; i < p->nstubs; i++)  /* insertion sort: the files are nearly always sorted */
    for (j = i; j > 0 && p->stubs[idx[j - 1]].x > p->stubs[idx[j]].x; j--) { int t = idx[j]; idx[j] = idx[j - 1]; idx[j - 1] = t; }
}

/* stop_predict: the predicted stop locations (issue 4), the one model
** behind shw_graded_stop's x_stop_pred (swap it here to change the model): each stub's own periodic cell
** has, inside its local gap, an evanescent Bloch wave of decay rate Im k
** (since issue 10 the least evanescent symmetric wave of the cell's
** multimodal complex band structure, shw_cell_imk, truncation |M0| (16 by
** default), with the plate's loss eta; before, shw_cell_decay's one-mode
** model); integrated along x2 from the entrance (the first cell's
** left end) over the cells, which split the plate at the midpoints between
** neighbouring stubs, delta_pred(x) = exp(-int Im k dx) falls to dc at
** xpred[j] (-1: never; all -1 with fewer than two stubs). */
static int stop_predict(const shw_plate *p, double eta, int M0, int nf, const double *f, double dc, double *xpred, char *err)
{
  int n = p->nstubs, i, j, rc = SHW_OK, *idx, ne;
  if (!edg_wanted(M0, &ne)) ne = abs(M0);      /* the truncation of the cells: that of the plate */
  double *imk, *ca, *cb;
  for (j = 0; j < nf; j++) xpred[j] = -1.0;
  if (n < 2) return SHW_OK;
  idx = malloc(sizeof(int) * n);
  imk = malloc(sizeof(double) * (size_t)n * nf);
  ca = malloc(sizeof(double) * n);
  cb = malloc(sizeof(double) * n);
  if (!idx || !imk || !ca || !cb) { free(idx); free(imk); free(ca); free(cb); return fail(err, SHW_ENOMEM, "out of memory"); }
  stub_order(p, idx);
  for (i = 0; i < n && rc == SHW_OK; i++) {
    shw_cell c;
    if ((rc = shw_stub_cell(p, idx[i], &c, err)) != SHW_OK) break;
    rc = shw_cell_imk(&c, ne, eta, nf, f, imk + (size_t)i * nf, err);  /* issue 10 */
    ca[i] = i == 0 ? p->stubs[idx[0]].x - 0.5 * c.l : 0.5 * (p->stubs[idx[i - 1]].x + p->stubs[idx[i]].x);
    cb[i] = i + 1 == n ? p->stubs[idx[i]].x + 0.5 * c.l : 0.5 * (p->stubs[idx[i]].x + p->stubs[idx[i + 1]].x);
  }
  for (j = 0; rc == SHW_OK && j < nf; j++) {
    double target = log(1.0 / dc), acc = 0.0;
    for (i = 0; i < n; i++) {
      double kk = imk[(size_t)i * nf + j], len = cb[i] - ca[i];
      if (kk > 0 && acc + kk * len >= target) { xpred[j] = ca[i] + (target - acc) / kk; break; }
      acc += kk * len;
    }
  }
  free(idx); free(imk); free(ca); free(cb);
  return rc;
}

/* The span of the stubs along x2, [x_first_edge, x_last_edge]. */
static void stub_span(const shw_plate *p, double *x0, double *x1)
{
  int i;
  *x0 = 0.0;
  *x1 = 0.0;
  for (i = 0; i < p->nstubs; i++) {
    double w = fmax(p->stubs[i].w_up, p->stubs[i].w_down);
    if (i == 0 || p->stubs[i].x - 0.5 * w < *x0) *x0 = p->stubs[i].x - 0.5 * w;
    if (i == 0 || p->stubs[i].x + 0.5 * w > *x1) *x1 = p->stubs[i].x + 0.5 * w;
  }
}

/* The mid-plane sampling of shw_graded_stop: nx points xa + step i. */
static void stop_grid(const shw_plate *p, double *xa, double *step, int *nx)
{
  double lo, hi;
  stub_span(p, &lo, &hi);
  *step = 2 * p->h / STOP_STEP_PER_2H;
  *xa = lo < 0.0 ? *step * floor(lo / *step) : 0.0;
  {
    double n = floor((hi + STOP_TAIL_H * p->h - *xa) / *step) + 1;  /* issue 14: no int overflow (refused by the callers) */
    *nx = n < 2e9 ? (int)n : 2000000000;
  }
}

void shw_plate_span(const shw_plate *p, double *x0, double *x1) { stub_span(p, x0, x1); }
void shw_plate_order(const shw_plate *p, int *idx) { stub_order(p, idx); }
void shw_graded_stop_grid(const shw_plate *p, double *xa, double *step, int *nx) { stop_grid(p, xa, step, nx); }

/* The stop of one frequency from its samples dj[i] = |u(xs[i])| / |u_inc|,
** i = 0..nx-1 (nx >= 2, xs ascending): the last place where |u| falls
** through dc, linear between the samples; -1 when the last sample is still
** >= dc (it never stops), xs[0] when none is. */
static double stop_crossing(const double *xs, const double *dj, int nx, double dc)
{
  int i, last = -1;
  for (i = nx - 1; i >= 0; i--) if (dj[i] >= dc) { last = i; break; }
  if (last == nx - 1) return -1.0;
  if (last < 0) return xs[0];
  return xs[last] + (xs[last + 1] - xs[last]) * (dj[last] - dc) / (dj[last] - dj[last + 1]);
}

#define STOP_MAXPTS 10000000  /* mid-plane samples at most: 80 MB per frequency (a plate 2.5e6 h long) */

/* stop_sampled: the simulation behind shw_graded_stop_eta (the plate p
** already checked, 0 < dc < 1): x_stop[j] for each of the nf frequencies
** (x_stop may be NULL), and, when at is not NULL, u_at[j] = |u(at[j])| /
** |u_inc| on the mid-plane for frequency j, linear between the samples
** (at[j] clamped into the sampled span): the quantity whose last crossing
** of dc is x_stop.  Returns SHW_OK, SHW_EINPUT (too long a plate),
** SHW_ENUMERIC or SHW_ENOMEM. */
static int stop_sampled(const shw_plate *p, double eta, int M0, int nf, const double *f, double dc, double *x_stop,
                        const double *at, double *u_at, char *err)
{
  double xa, step, *xs, *z, *d;
  int nx, i, j, rc;
  stop_grid(p, &xa, &step, &nx);
  if (nx > STOP_MAXPTS) return fail(err, SHW_EINPUT, "the stubs span too long a plate for the stop sampling (%d points)", nx);
  xs = malloc(sizeof(double) * nx);
  z = calloc(nx, sizeof(double));
  d = malloc(sizeof(double) * (size_t)nx * (nf > 0 ? nf : 1));
  if (!xs || !z || !d) { free(xs); free(z); free(d); return fail(err, SHW_ENOMEM, "out of memory"); }
  for (i = 0; i < nx; i++) xs[i] = xa + step * i;
  rc = shw_graded_sweep_eta(p, eta, M0, nf, f, nx, z, xs, d, NULL, NULL, err);
  for (j = 0; rc == SHW_OK && j < nf; j++) {
    const double *dj = d + (size_t)j * nx;
    if (x_stop) x_stop[j] = stop_crossing(xs, dj, nx, dc);
    if (at) {
      double t = fmin(nx - 1.0, fmax(0.0, (at[j] - xa) / step));
      int k = t >= nx - 1.0 ? nx - 2 : (int)t;
      t -= k;
      u_at[j] = (1.0 - t) * dj[k] + t * dj[k + 1];
    }
  }
  free(xs); free(z); free(d);
  return rc;
}

int shw_graded_stop_eta(const shw_plate *p, double eta, int M0, int nf, const double *f, double delta_c, double *x_stop,
                        double *x_stop_pred, char *err)
{
  int rc;
  if (!p) return fail(err, SHW_EINPUT, "no plate");
  if ((rc = shw_plate_check(p, err)) != SHW_OK) return rc;
  if (!(delta_c > 0.0 && delta_c < 1.0)) return fail(err, SHW_EINPUT, "delta_c = %g must be in (0, 1)", delta_c);
  if (nf < 0 || (nf > 0 && !f)) return fail(err, SHW_EINPUT, "bad frequency list");
  rc = stop_sampled(p, eta, M0, nf, f, delta_c, x_stop, NULL, NULL, err);
  if (rc == SHW_OK && x_stop_pred) rc = stop_predict(p, eta, M0, nf, f, delta_c, x_stop_pred, err);
  return rc;
}

int shw_graded_stop(const shw_plate *p, int M0, int nf, const double *f, double delta_c, double *x_stop,
                    double *x_stop_pred, char *err)
{
  return shw_graded_stop_eta(p, 0.0, M0, nf, f, delta_c, x_stop, x_stop_pred, err);
}

/* shw_graded_map (issue 25 item 3): the map |u(0, x2)| / |u_inc| of the
** mid-plane over x2 and f, on shw_graded_stop's grid: absu[j nx + i] at
** x2 = xa + i step (shw_graded_stop_grid) and frequency f[j]: the picture
** in which a rainbow's stops and an interface's localised states show. */
int shw_graded_map(const shw_plate *p, double eta, int M0, int nf, const double *f, double *absu, char *err)
{
  double xa, step, *xs, *z;
  int nx, i, rc;
  if (!p) return fail(err, SHW_EINPUT, "no plate");
  if ((rc = shw_plate_check(p, err)) != SHW_OK) return rc;
  if (nf < 0 || (nf > 0 && (!f || !absu))) return fail(err, SHW_EINPUT, "bad frequency list");
  stop_grid(p, &xa, &step, &nx);
  if (nx > STOP_MAXPTS) return fail(err, SHW_EINPUT, "the stubs span too long a plate for the map (%d points)", nx);
  xs = malloc(sizeof(double) * nx);
  z = calloc(nx, sizeof(double));  /* x1 = 0: the mid-plane */
  if (!xs || !z) { free(xs); free(z); return fail(err, SHW_ENOMEM, "out of memory"); }
  for (i = 0; i < nx; i++) xs[i] = xa + step * i;
  rc = shw_graded_sweep_eta(p, eta, M0, nf, f, nx, z, xs, absu, NULL, NULL, err);  /* |u_inc| = 1 (Part 13) */
  free(xs); free(z);
  return rc;
}

/* ====================================================================== */
/* Part 15. Rainbow design: from a wanted stop map to a stub file         */
/*           (issue 11; the paper's Section 4.1, last paragraph)          */
/* ====================================================================== */
/*
** A frequency f entering a slowly graded plate travels in the first
** symmetric pass band until the local cell's band top f_lo(g) -- the top
** of symmetric band 1, at the zone boundary k = pi / l -- falls to f; the
** Bloch wave then turns evanescent and |u| decays to delta_c a decay length
** L(f) further on (that is x_stop, shw_graded_stop).  f_lo falls
** monotonically with the graded size g (the stub height d; the width w only
** up to about 0.65 l, where f_lo(w) turns), so a stop map that falls with f
** asks for a profile g(x2) that rises along the plate.  The design:
**   1. g_i = f_lo^-1(f_i) for each target point (f_i, x_i): bisection on
**      the band solver's f_lo (N = 8 by default), in a table of f_lo over
**      [0, gmax] cut where it stops falling;
**   2. anchors a_i = x_i (the band-top rule, the messages' "band-edge
**      rule": the stop is where the band top meets f); the profile is the piecewise-linear g(x2) through the
**      anchors (a_i, g_i), continued past the end anchors with the mean
**      slope, clamped into [0, gmax], taken at the stub centres (j - 1/2) l;
**   3. the exact simulation gives x_stop_i; each anchor moves by the miss,
**      a_i -= x_stop_i - x_i (x_stop ~ a_i + L(f_i), L varying slowly),
**      the misses averaged over +-5 l of x_i (x_stop feels the profile over
**      a decay length, and the stubs quantise it: |u| falls below delta_c
**      at preferred places in each cell), the a_i are made monotone
**      (pool-adjacent-violators: the least-squares monotone fit), and step 3
**      repeats.  A worse design sends the next step back from the best one
**      with half the length; three in a row end the search.
**   4. if the target is still missed by more than tol (the stubs quantise
**      x_stop: a target point on a jump of the map is a ridge that
**      step 3, which moves anchors by misses, cannot settle), the profile
**      becomes the piecewise-linear g(x2) through 12 knots over the
**      reachable targets, fitted to the best design, and Gauss-Newton
**      (Levenberg-Marquardt) steps on the knot values drive the smooth
**      residuals
**          r_i = ln(|u(x_target_i)| / delta_c)
**      to zero: r_i = 0 is x_stop_i = x_target_i when x_target_i is the
**      last crossing, and r is differentiable in the profile where x_stop
**      jumps.  Fed Case 1's own 1 kHz map, one step brings the 100 heights
**      back to 0.4 um (README, "Rainbow design").
** The best design seen (least max |x_stop - x_target|) is the result.
*/

#define DSG_NTAB 41          /* band-top table over [0, gmax]: 41 sizes (0.2 mm steps for gmax = 0.8 l) */
#define DSG_BISECT 40        /* bisection steps of f_lo^-1: the size to 1e-12 of a table step */
#define DSG_BAND_FMAX 4.0    /* band solver's fmax in units of c / (2 l): symmetric band 1 lies below c / (2 l) */
#define DSG_NOSTUB 1e-4      /* a graded size below 1e-4 l is no stub (a size the plate cannot resolve) */
#define DSG_FINE 0.2         /* iterations stop once the residual is within 0.2 tol */
#define DSG_STALL 3          /* ... or after 3 iterations without a better design */
#define DSG_SMOOTH 5.0       /* misses are averaged over +-5 l of x_target (triangular weights): about a
                                decay length, over which x_stop feels the profile; stubs quantise x_stop */
/* DSG_KNOTS: knots of the Gauss-Newton profile (the prelude) */
#define DSG_FD 1e-5          /* Jacobian step: 1e-5 gmax (0.08 um for d), far above the simulation's rounding
                                (1e-12) and below the 1e-3 gmax that moves a quantised stop */
#define DSG_LM_LAMBDA 1e-3   /* initial Levenberg-Marquardt damping, relative to diag(J^T J) */
#define DSG_LM_LAMBDA_MIN 1e-9 /* ... and its floor after successful steps (Gauss-Newton proper) */
#define DSG_LM_TRIES 4       /* tenfold damping increases before a step is given up */
#define DSG_LM_FLOOR 1e-12   /* + 1e-12 max diag(J^T J): a knot that no target feels stays put */
#define DSG_LM_MAXSTEP 0.05 /* a step moves no knot by more than 5% of gmax (the trust region) */
/* DSG_POLISH_STALL: the polish's stall count (the prelude) */
#define DSG_LM_STALL 1e-3    /* a step that lowers sum r^2 by less than 0.1% ends the polish */

void shw_design_opts_default(shw_design_opts *o)
{
  memset(o, 0, sizeof *o);
  o->grade = 'd';
  o->nstubs = SHW_PRESET_NSTUBS;
  o->l = 0.01;
  o->fixed = 0.005;
  o->gmax = 0.0;
  o->h = 0.0025;
  o->mu = 26.32e9;
  o->rho = 2700.0;
  o->delta_c = 0.01;
  o->M0 = 0;
  o->N = 8;
  o->maxit = 8;
  o->tol = 0.0;
}

/* The design being made. */
typedef struct dsg {
  const shw_design_opts *o;
  shw_opts bo;                       /* band solver options */
  double gmax, tol;                  /* the bounds in use */
  double gtab[DSG_NTAB], ftab[DSG_NTAB];
  int ntab;                          /* table entries where f_lo still falls */
  /* the target, in ascending f, and the simulations of the candidates */
  shw_design *R;                     /* the result being filled: f, x_target, nf; the best x_stop */
  const int *use;                    /* [nf] 1: a point the design can reach (it decides the best) */
  int nuse;
  shw_plate p;                       /* the candidate plate (its stubs: the candidate's) */
  double *u_at;                      /* [nf] |u(x_target)| / |u_inc| of the last simulation */
  shw_stub *best;                    /* [nstubs] the best design so far ... */
  double bestr;                      /* ... its max miss over the reachable points [m] */
  int it;                            /* simulations of designs so far (iteration 0: the band-top rule) */
} dsg;

/* The local periodic cell of graded size g. */
static void dsg_cell(const dsg *D, double g, shw_cell *c)
{
  const shw_design_opts *o = D->o;
  double d = o->grade == 'd' ? g : o->fixed, w = o->grade == 'd' ? o->fixed : g;
  if (g < DSG_NOSTUB * o->l) d = w = 0.0;
  shw_cell_default(c);
  c->l = o->l; c->h = o->h; c->mu = o->mu; c->rho = o->rho;
  c->d_up = c->d_down = d;
  c->w_up = c->w_down = w;
}

/* f_lo(g): the lower limit of the first symmetric gap of the cell of size g,
** the top of symmetric band 1, taken at k = pi / l (its maximum sits 1e-7
** inside the zone at N = 3, see NOTES: far below the design's tolerance). */
static int dsg_band_top(const dsg *D, double g, double *f, char *err)
{
  shw_cell c;
  int rc;
  dsg_cell(D, g, &c);
  if ((rc = sband_at(&c, &D->bo, 0, 1, 1.0, f, err)) != SHW_OK) return rc;
  if (*f == DBL_MAX) return fail(err, SHW_ENUMERIC, "symmetric band 1 not found below %g Hz", D->bo.fmax);
  return SHW_OK;
}

/* g = f_lo^-1(f) inside the table's monotone part (ftab[ntab-1] < f < ftab[0]). */
static int dsg_invert(const dsg *D, double f, double *g, char *err)
{
  int k = 0, it, rc;
  double a, b, fm;
  while (k + 2 < D->ntab && D->ftab[k + 1] > f) k++;
  a = D->gtab[k]; b = D->gtab[k + 1];
  for (it = 0; it < DSG_BISECT; it++) {
    double m = 0.5 * (a + b);
    if ((rc = dsg_band_top(D, m, &fm, err)) != SHW_OK) return rc;
    if (fm > f) a = m; else b = m;
  }
  *g = 0.5 * (a + b);
  return SHW_OK;
}

/* The profile through the anchors (A[k], G[k]), k = 0..n-1 with A and G
** ascending, at x: linear interpolation, the mean slope outside, clamped
** into [0, gmax]. */
static double dsg_profile(const double *A, const double *G, int n, double gmax, double l, double x)
{
  double g, s;
  int k;
  if (n == 0) return 0.0;
  s = (n > 1 && A[n - 1] > A[0]) ? (G[n - 1] - G[0]) / (A[n - 1] - A[0]) : G[0] / fmax(A[0], l);
  if (x <= A[0]) g = G[0] + s * (x - A[0]);
  else if (x >= A[n - 1]) g = G[n - 1] + s * (x - A[n - 1]);
  else {
    for (k = 0; k + 1 < n && A[k + 1] < x; k++) ;
    g = A[k + 1] > A[k] ? G[k] + (G[k + 1] - G[k]) * (x - A[k]) / (A[k + 1] - A[k]) : G[k + 1];
  }
  return fmin(gmax, fmax(0.0, g));
}

/* Pool-adjacent-violators: v[0..n-1] replaced by its least-squares
** non-decreasing fit (blocks of equal values).  w: n doubles of work, c: n ints. */
static void dsg_isotonic(double *v, int n, double *w, int *c)
{
  int nb = 0, i, j, k = 0;
  for (i = 0; i < n; i++) {
    w[nb] = v[i]; c[nb] = 1; nb++;
    while (nb > 1 && w[nb - 2] > w[nb - 1]) {
      w[nb - 2] = (w[nb - 2] * c[nb - 2] + w[nb - 1] * c[nb - 1]) / (c[nb - 2] + c[nb - 1]);
      c[nb - 2] += c[nb - 1];
      nb--;
    }
  }
  for (i = 0; i < nb; i++)
    for (j = 0; j < c[i]; j++) v[k++] = w[i];
}

/* The stubs of the profile through the anchors. */
static void dsg_stubs(const dsg *D, const double *A, const double *G, int n, shw_stub *st)
{
  const shw_design_opts *o = D->o;
  int j;
  for (j = 0; j < o->nstubs; j++) {
    double x = (j + 0.5) * o->l, g = dsg_profile(A, G, n, D->gmax, o->l, x);
    if (g < DSG_NOSTUB * o->l) g = 0.0;
    st[j].x = x;
    st[j].d_up = st[j].d_down = o->grade == 'd' ? g : (g > 0 ? o->fixed : 0.0);
    st[j].w_up = st[j].w_down = o->grade == 'd' ? (g > 0 ? o->fixed : 0.0) : g;
  }
}

static int dsg_check(const shw_design_opts *o, int nf, const double *f, const double *x, char *err)
{
  int i;
  if (!o) return fail(err, SHW_EINPUT, "no options");
  if (o->grade != 'd' && o->grade != 'w') return fail(err, SHW_EINPUT, "grade must be 'd' or 'w'");
  if (o->nstubs < 2 || o->nstubs > 100000) return fail(err, SHW_EINPUT, "nstubs = %d must be in [2, 100000]", o->nstubs);
  if (!(o->l > 0 && o->l < 1e6)) return fail(err, SHW_EINPUT, "l = %g must be in (0, 1e6) [m]", o->l);
  if (!(o->h > 0 && o->h < 1e6)) return fail(err, SHW_EINPUT, "h = %g must be in (0, 1e6) [m]", o->h);
  if (!(o->mu > 0 && o->rho > 0 && o->mu < 1e30 && o->rho < 1e30)) return fail(err, SHW_EINPUT, "mu and rho must be > 0");
  if (!(o->fixed > 0 && o->fixed < 1e6)) return fail(err, SHW_EINPUT, "the fixed size %g must be in (0, 1e6) [m]", o->fixed);
  if (o->grade == 'd' && o->fixed > o->l) return fail(err, SHW_EINPUT, "the fixed width %g m exceeds the period l = %g m", o->fixed, o->l);
  if (!(o->gmax >= 0 && o->gmax < 1e6)) return fail(err, SHW_EINPUT, "gmax = %g must be in [0, 1e6) [m]", o->gmax);
  if (o->grade == 'w' && o->gmax > o->l) return fail(err, SHW_EINPUT, "gmax = %g m: a width must not exceed the period l = %g m", o->gmax, o->l);
  if (!(o->delta_c > 0 && o->delta_c < 1)) return fail(err, SHW_EINPUT, "delta_c = %g must be in (0, 1)", o->delta_c);
  if (o->N < 0 || o->N > SHW_NMAX) return fail(err, SHW_EINPUT, "N = %d must be in [0, %d]", o->N, SHW_NMAX);
  if (o->maxit < 0 || o->maxit > 100) return fail(err, SHW_EINPUT, "maxit = %d must be in [0, 100]", o->maxit);
  if (!(o->tol >= 0 && o->tol < 1e6)) return fail(err, SHW_EINPUT, "tol = %g must be in [0, 1e6) [m]", o->tol);
  if (nf < 1 || nf > 100000 || !f || !x) return fail(err, SHW_EINPUT, "the target needs 1 to 100000 points");
  for (i = 0; i < nf; i++) {
    int j;
    if (!(f[i] > 0 && f[i] < 1e15)) return fail(err, SHW_EINPUT, "target point %d: f = %g Hz must be in (0, 1e15)", i + 1, f[i]);
    if (!(x[i] > -1e6 && x[i] < 1e6)) return fail(err, SHW_EINPUT, "target point %d: x_stop = %g m must be finite", i + 1, x[i]);
    for (j = 0; j < i; j++)
      if (f[j] == f[i]) return fail(err, SHW_EINPUT, "target points %d and %d have the same f = %g Hz", j + 1, i + 1, f[i]);
  }
  return SHW_OK;
}

void shw_design_free(shw_design *d)
{
  if (!d) return;
  free(d->stubs); free(d->f); free(d->x_target); free(d->x_stop); free(d->x_stop_pred);
  free(d);
}

/* The worst miss of xs against xt over the n points (those with mask[i]
** set, when mask is not NULL and sets any); *at its index.  A point that
** never stops (-1) misses by its distance to x_end. */
static double dsg_residual(const double *xs, const double *xt, int n, const int *mask, double x_end, int *at)
{
  double r = -1.0;
  int i, any = 0;
  *at = 0;
  for (i = 0; mask && i < n; i++) any |= mask[i];
  for (i = 0; i < n; i++) {
    double m = fabs((xs[i] < 0 ? x_end : xs[i]) - xt[i]);
    if (any && !mask[i]) continue;
    if (m > r) { r = m; *at = i; }
  }
  return r;
}

/* One design simulated: the candidate st by the exact simulation
** (stop_sampled: shw_graded_stop's grid and crossing), its x_stop into
** xs[nf] and |u(x_target)| into D->u_at; *x_end: the last sampled point.
** A design better than the best so far (a smaller max miss over the
** reachable points) becomes the best: D->best, R->x_stop, iterations,
** residual, f_worst; *better says if it did.  The progress callback hears
** of every design. */
static int dsg_try(dsg *D, shw_stub *st, double *xs, double *x_end, int *better, char *err)
{
  const shw_design_opts *o = D->o;
  shw_design *R = D->R;
  double xa, step, r;
  int nx, at, rc;
  D->p.stubs = st;
  if ((rc = shw_plate_check(&D->p, err)) != SHW_OK) return rc;
  stop_grid(&D->p, &xa, &step, &nx);
  *x_end = xa + step * (nx - 1);
  if ((rc = stop_sampled(&D->p, 0.0, o->M0, R->nf, R->f, o->delta_c, xs, R->x_target, D->u_at, err)) != SHW_OK) return rc;
  r = dsg_residual(xs, R->x_target, R->nf, D->use, *x_end, &at);  /* the points the design can reach decide */
  if (o->progress) o->progress(o->ctx, D->it, r, R->f[at]);
  if (D->it == 0) R->residual_rule = dsg_residual(xs, R->x_target, R->nf, NULL, *x_end, &at);
  *better = r < D->bestr;
  if (*better) {
    D->bestr = r;
    memcpy(D->best, st, sizeof(shw_stub) * o->nstubs);
    memcpy(R->x_stop, xs, sizeof(double) * R->nf);
    R->iterations = D->it;
    R->residual = dsg_residual(xs, R->x_target, R->nf, NULL, *x_end, &at);
    R->f_worst = R->f[at];
  }
  D->it++;
  return SHW_OK;
}

/* Step 3: the anchor corrections.  g[k], a[k] (k < nuse, ascending f): the
** sizes of the band-top rule and their anchors (a is changed).  Up to
** maxit corrections after the rule itself, each moving the anchors by the
** smoothed misses of the best design so far; the best design is in D. */
static int dsg_anchors(dsg *D, const double *g, double *a, shw_stub *st, char *err)
{
  const shw_design_opts *o = D->o;
  const shw_design *R = D->R;
  int n = D->nuse, nf = R->nf, i, k, q, pass, stall = 0, better, rc = SHW_OK;
  double om = 1.0, x_end, sw = DSG_SMOOTH * o->l;
  size_t na = (size_t)n + 2;  /* n anchors, or the two of the widest rainbow when there are none */
  double *A = malloc(sizeof(double) * na), *G = malloc(sizeof(double) * na), *work = malloc(sizeof(double) * na);
  double *miss = malloc(sizeof(double) * na), *xt = malloc(sizeof(double) * na), *abest = malloc(sizeof(double) * na);
  double *xs = malloc(sizeof(double) * nf);
  int *iw = malloc(sizeof(int) * na);
  if (!A || !G || !work || !miss || !xt || !abest || !xs || !iw) { rc = fail(err, SHW_ENOMEM, "out of memory"); goto done; }
  for (pass = 0; pass <= o->maxit; pass++) {
    if (n > 0) {
      for (k = 0; k < n; k++) work[k] = -a[k];  /* a_i non-increasing in f: -a non-decreasing */
      dsg_isotonic(work, n, A, iw);
      for (k = 0; k < n; k++) a[k] = fmin(2.0 * o->nstubs * o->l, fmax(-(double)o->nstubs * o->l, -work[k]));
      for (k = 0; k < n; k++) { A[k] = a[n - 1 - k]; G[k] = g[n - 1 - k]; }
      dsg_stubs(D, A, G, n, st);
    } else {  /* nothing to anchor: the widest rainbow the bounds allow */
      A[0] = 0.0; A[1] = o->nstubs * o->l; G[0] = 0.0; G[1] = R->gmax;
      dsg_stubs(D, A, G, 2, st);
    }
    if ((rc = dsg_try(D, st, xs, &x_end, &better, err)) != SHW_OK) goto done;
    if (better) {  /* a better design: its misses give the next step */
      stall = 0;
      om = 1.0;
      for (i = 0, k = 0; i < nf; i++)
        if (D->use[i]) { miss[k] = xs[i] < 0 ? fmax(x_end - R->x_target[i], o->l) : xs[i] - R->x_target[i]; xt[k] = R->x_target[i]; k++; }
      memcpy(abest, a, sizeof(double) * n);
    } else {  /* worse: back to the best, half the step */
      stall++;
      om *= 0.5;
    }
    if (D->bestr <= DSG_FINE * D->tol || stall >= DSG_STALL || n == 0) break;
    for (k = 0; k < n; k++) {  /* the miss, smoothed over +-DSG_SMOOTH l of x_target */
      double s = 0.0, ws = 0.0;
      for (q = 0; q < n; q++) {
        double wq = 1.0 - fabs(xt[q] - xt[k]) / sw;
        if (wq > 0) { s += wq * miss[q]; ws += wq; }
      }
      a[k] = abest[k] - om * s / ws;
    }
  }
done:
  free(A); free(G); free(work); free(miss); free(xt); free(abest); free(xs); free(iw);
  return rc;
}

/* Solves A x = b in place (b becomes x) for the n x n symmetric positive
** definite A (row-major; overwritten by its Cholesky factor).  Returns 0
** when A is not positive definite. */
static int dsg_cholesky(double *A, double *b, int n)
{
  int i, j, k;
  for (j = 0; j < n; j++) {
    double s = A[j * n + j];
    for (k = 0; k < j; k++) s -= A[j * n + k] * A[j * n + k];
    if (!(s > 0)) return 0;
    A[j * n + j] = sqrt(s);
    for (i = j + 1; i < n; i++) {
      double t = A[i * n + j];
      for (k = 0; k < j; k++) t -= A[i * n + k] * A[j * n + k];
      A[i * n + j] = t / A[j * n + j];
    }
  }
  for (i = 0; i < n; i++) {  /* L y = b, then L^T x = y */
    for (k = 0; k < i; k++) b[i] -= A[i * n + k] * b[k];
    b[i] /= A[i * n + i];
  }
  for (i = n - 1; i >= 0; i--) {
    for (k = i + 1; k < n; k++) b[i] -= A[k * n + i] * b[k];
    b[i] /= A[i * n + i];
  }
  return 1;
}

/* The knot values c[0..K-1] made admissible: non-decreasing along x2 (the
** least-squares monotone fit) and inside [0, gmax]. */
static void dsg_knots_clean(const dsg *D, double *c, int K)
{
  double w[DSG_KNOTS];
  int iw[DSG_KNOTS], k;
  dsg_isotonic(c, K, w, iw);
  for (k = 0; k < K; k++) c[k] = fmin(D->gmax, fmax(0.0, c[k]));
}

/* The residuals of the last simulation: r[k] = ln(|u(x_target)| / delta_c)
** at the k-th reachable point (zero exactly where x_stop = x_target, the
** last crossing); returns sum r^2. */
static double dsg_lnres(const dsg *D, double *r)
{
  double S = 0.0;
  int i, k;
  for (i = 0, k = 0; i < D->R->nf; i++)
    if (D->use[i]) { r[k] = log(fmax(D->u_at[i], DBL_MIN) / D->o->delta_c); S += r[k] * r[k]; k++; }
  return S;
}

/* The best design's graded sizes fitted, in least squares, by the
** piecewise-linear profile through the K knots X[] (hat functions). */
static void dsg_knots_fit(const dsg *D, const double *X, int K, double *c)
{
  const shw_design_opts *o = D->o;
  double A[DSG_KNOTS * DSG_KNOTS], hk = X[1] - X[0];
  int j, k;
  memset(A, 0, sizeof A);
  for (k = 0; k < K; k++) c[k] = 0.0;
  for (j = 0; j < o->nstubs; j++) {
    double s = (D->best[j].x - X[0]) / hk, t, g = o->grade == 'd' ? D->best[j].d_up : D->best[j].w_up;
    int i = (int)fmin(K - 2.0, fmax(0.0, floor(s)));
    if (s < 0.0 || s > K - 1.0) continue;  /* outside the knots the profile is their continuation */
    t = s - i;
    A[i * K + i] += (1 - t) * (1 - t); A[i * K + i + 1] += (1 - t) * t;
    A[(i + 1) * K + i] += (1 - t) * t; A[(i + 1) * K + i + 1] += t * t;
    c[i] += (1 - t) * g; c[i + 1] += t * g;
  }
  if (!dsg_cholesky(A, c, K))  /* a knot with no stub near (cannot happen for K <= nstubs): the nearest stub's size */
    for (k = 0; k < K; k++) {
      j = (int)fmin(o->nstubs - 1.0, fmax(0.0, floor(X[k] / o->l)));
      c[k] = o->grade == 'd' ? D->best[j].d_up : D->best[j].w_up;
    }
  dsg_knots_clean(D, c, K);
}

/* The Levenberg-Marquardt step b (K unknowns) for the residuals r[n] with
** Jacobian J[i * K + k]: (J^T J + lam diag(J^T J) + DSG_LM_FLOOR max diag)
** b = -J^T r.  Returns 0 when J vanishes or the system is not positive definite. */
static int dsg_lm_step(const double *J, const double *r, int n, int K, double lam, double *b)
{
  double A[DSG_KNOTS * DSG_KNOTS], dmax = 0.0;
  int i, k, q;
  for (k = 0; k < K; k++) {
    for (q = 0; q < K; q++) {
      double s = 0.0;
      for (i = 0; i < n; i++) s += J[(size_t)i * K + k] * J[(size_t)i * K + q];
      A[k * K + q] = s;
    }
    for (i = 0, b[k] = 0.0; i < n; i++) b[k] -= J[(size_t)i * K + k] * r[i];
    dmax = fmax(dmax, A[k * K + k]);
  }
  for (k = 0; k < K; k++) A[k * K + k] += lam * A[k * K + k] + DSG_LM_FLOOR * dmax;
  return dmax > 0 && dsg_cholesky(A, b, K);
}

/* Step 4: the Gauss-Newton polish (Levenberg-Marquardt), when the
** corrections leave the target missed by more than DSG_FINE tol.  The
** profile becomes the piecewise-linear g(x2) through K = DSG_KNOTS knots
** spread evenly over the stub centres, started from the best design, and
** the unknowns c_k (its values at the knots) are fitted to the smooth
** residuals r_i = ln(|u(x_target_i)| / delta_c) of dsg_lnres: zero at the
** target, differentiable in c (the Jacobian by forward differences of
** DSG_FD gmax, one simulation per knot), unlike x_stop, which the stubs
** quantise.  Each step solves (J^T J + lambda diag(J^T J)) dc = -J^T r,
** makes c admissible (monotone, inside the bounds) and is kept when sum r^2
** falls; otherwise lambda grows tenfold (DSG_LM_TRIES times at most).  At
** most maxit steps; the best design (by x_stop) is kept in D. */
static int dsg_polish(dsg *D, shw_stub *st, char *err)
{
  const shw_design_opts *o = D->o;
  const shw_design *R = D->R;
  int K = o->nstubs < DSG_KNOTS ? o->nstubs : DSG_KNOTS, n = D->nuse, nf = R->nf, i, k, q, pass, tries, better, stall = 0, rc = SHW_OK;
  double X[DSG_KNOTS] = {0}, c[DSG_KNOTS], cn[DSG_KNOTS], b[DSG_KNOTS], S, Sn, lam = DSG_LM_LAMBDA, x_end;
  double *J = malloc(sizeof(double) * (size_t)n * K), *r = malloc(sizeof(double) * n), *rn = malloc(sizeof(double) * n);
  double *xs = malloc(sizeof(double) * nf);
  if (!J || !r || !rn || !xs) { rc = fail(err, SHW_ENOMEM, "out of memory"); goto done; }
  {  /* the knots: over the reachable x_target, with room for the decay lengths before them */
    double x0 = HUGE_VAL, x1 = -HUGE_VAL;
    for (i = 0; i < nf; i++)
      if (D->use[i]) { x0 = fmin(x0, R->x_target[i]); x1 = fmax(x1, R->x_target[i]); }
    x0 = fmax(0.5 * o->l, x0 - 2.0 * DSG_SMOOTH * o->l);
    x1 = fmin((o->nstubs - 0.5) * o->l, x1 + DSG_SMOOTH * o->l);
    if (x1 - x0 < o->l) { x0 = fmax(0.5 * o->l, 0.5 * (x0 + x1 - o->l)); x1 = x0 + o->l; }
    K = (int)fmin(K, floor((x1 - x0) / o->l) + 1.0);   /* knots at least a period apart */
    for (k = 0; k < K; k++) X[k] = x0 + (x1 - x0) * k / (K - 1.0);
  }
  dsg_knots_fit(D, X, K, c);
  dsg_stubs(D, X, c, K, st);
  D->R->polish_start = D->it;
  if ((rc = dsg_try(D, st, xs, &x_end, &better, err)) != SHW_OK) goto done;
  S = dsg_lnres(D, r);
  for (pass = 0; pass < o->maxit && D->bestr > DSG_FINE * D->tol; pass++) {
    double S0 = S;
    for (q = 0; q < K; q++) {  /* the Jacobian, a knot at a time */
      double hq = c[q] + DSG_FD * D->gmax <= D->gmax ? DSG_FD * D->gmax : -DSG_FD * D->gmax;
      memcpy(cn, c, sizeof c);
      cn[q] += hq;
      dsg_stubs(D, X, cn, K, st);
      D->p.stubs = st;
      if ((rc = stop_sampled(&D->p, 0.0, o->M0, nf, R->f, o->delta_c, NULL, R->x_target, D->u_at, err)) != SHW_OK) goto done;
      dsg_lnres(D, rn);
      for (i = 0; i < n; i++) J[(size_t)i * K + q] = (rn[i] - r[i]) / hq;
    }
    for (tries = 0; tries < DSG_LM_TRIES; tries++) {  /* the damped step */
      double bmax;
      if (!dsg_lm_step(J, r, n, K, lam, b)) break;
      for (k = 0, bmax = 0.0; k < K; k++) bmax = fmax(bmax, fabs(b[k]));
      for (k = 0; k < K; k++) cn[k] = c[k] + b[k] * fmin(1.0, DSG_LM_MAXSTEP * D->gmax / bmax);  /* the trust region */
      dsg_knots_clean(D, cn, K);
      dsg_stubs(D, X, cn, K, st);
      if ((rc = dsg_try(D, st, xs, &x_end, &better, err)) != SHW_OK) goto done;
      Sn = dsg_lnres(D, rn);
      if (Sn < S) { memcpy(c, cn, sizeof c); memcpy(r, rn, sizeof(double) * n); S = Sn; lam = fmax(0.1 * lam, DSG_LM_LAMBDA_MIN); break; }
      lam *= 10.0;
    }
    stall = better ? 0 : stall + 1;
    if (tries == DSG_LM_TRIES || S > (1.0 - DSG_LM_STALL) * S0 || stall >= DSG_POLISH_STALL) break;  /* no step left that helps */
  }
done:
  free(J); free(r); free(rn); free(xs);
  return rc;
}

/* The verdict: R->met, and R->why naming the first reason the target is
** not met (see shw_design). */
static void dsg_verdict(const dsg *D, int n_above, int n_below, int outside, int rise)
{
  shw_design *R = D->R;
  const shw_design_opts *o = D->o;
  char *why = R->why;
  size_t nw = sizeof R->why;
  int i;
  why[0] = '\0';
  if (n_above > 0) {
    for (i = 0; i < R->nf && R->f[i] < D->ftab[0]; i++) ;
    snprintf(why, nw, "%d target frequenc%s from %.6g kHz up lie%s above every local gap edge (the first symmetric gap starts at most at %.6g kHz, with no stubs)",
             n_above, n_above == 1 ? "y" : "ies", R->f[i] / 1e3, n_above == 1 ? "s" : "", D->ftab[0] / 1e3);
  } else if (n_below > 0) {
    snprintf(why, nw, "%d target frequenc%s from %.6g kHz down lie%s below the gap edge of the largest stub allowed (%s = %.4g m: %.6g kHz)",
             n_below, n_below == 1 ? "y" : "ies", R->f[n_below - 1] / 1e3, n_below == 1 ? "s" : "", o->grade == 'd' ? "d" : "w", R->gmax, D->ftab[D->ntab - 1] / 1e3);
  } else if (outside >= 0) {
    snprintf(why, nw, "x_target = %.4g m at %.6g kHz lies outside the stubs (0 to %.4g m): more stubs (nstubs) or another target",
             R->x_target[outside], R->f[outside] / 1e3, o->nstubs * o->l);
  } else if (rise >= 0) {
    snprintf(why, nw, "x_stop rises with f from %.4g m at %.6g kHz to %.4g m at %.6g kHz: that needs a non-monotone profile",
             R->x_target[rise], R->f[rise] / 1e3, R->x_target[rise + 1], R->f[rise + 1] / 1e3);
  } else if (R->residual > D->tol) {
    snprintf(why, nw, "max |x_stop - x_target| = %.3g mm at %.6g kHz exceeds the tolerance %.3g mm",
             1e3 * R->residual, R->f_worst / 1e3, 1e3 * D->tol);
  }
  R->met = why[0] == '\0';
}

/* A new design R for the nf target points, sorted by f, with its arrays
** (stubs excepted); NULL when out of memory. */
static shw_design *dsg_new(int nf, const double *f, const double *x_target)
{
  shw_design *R = calloc(1, sizeof *R);
  int *ord = malloc(sizeof(int) * nf), i, k;
  if (R) {
    R->f = malloc(sizeof(double) * nf); R->x_target = malloc(sizeof(double) * nf);
    R->x_stop = malloc(sizeof(double) * nf); R->x_stop_pred = malloc(sizeof(double) * nf);
  }
  if (!R || !ord || !R->f || !R->x_target || !R->x_stop || !R->x_stop_pred) { shw_design_free(R); free(ord); return NULL; }
  for (i = 0; i < nf; i++) ord[i] = i;
  for (i = 1; i < nf; i++)
    for (k = i; k > 0 && f[ord[k - 1]] > f[ord[k]]; k--) { int t = ord[k]; ord[k] = ord[k - 1]; ord[k - 1] = t; }
  R->nf = nf;
  for (i = 0; i < nf; i++) { R->f[i] = f[ord[i]]; R->x_target[i] = x_target[ord[i]]; }
  free(ord);
  return R;
}

/* Step 1: the band-top table f_lo(g) over [0, gmax], cut where f_lo stops falling. */
static int dsg_table(dsg *D, char *err)
{
  int k, rc;
  for (k = 0; k < DSG_NTAB; k++) {
    D->gtab[k] = D->gmax * k / (DSG_NTAB - 1.0);
    if ((rc = dsg_band_top(D, D->gtab[k], &D->ftab[k], err)) != SHW_OK) return rc;
    if (k > 0 && !(D->ftab[k] < D->ftab[k - 1])) break;
  }
  D->ntab = k;
  if (D->ntab < 2) return fail(err, SHW_EINPUT, "the gap edge does not fall as the graded size grows from 0: nothing to grade");
  return SHW_OK;
}

int shw_design_run(const shw_design_opts *o, int nf, const double *f, const double *x_target, shw_design **out,
                   char *err)
{
  dsg D;
  shw_design *R = NULL;
  shw_stub *st = NULL;
  double *g = NULL, *a = NULL, cs;
  int *use = NULL, rc, i, nuse = 0, outside = -1, n_above = 0, n_below = 0, rise = -1;
  *out = NULL;
  if ((rc = dsg_check(o, nf, f, x_target, err)) != SHW_OK) return rc;
  memset(&D, 0, sizeof D);
  D.o = o;
  cs = sqrt(o->mu / o->rho);
  shw_opts_default(&D.bo);
  D.bo.N = o->N;
  D.bo.Ns = -1;
  D.bo.fmax = DSG_BAND_FMAX * cs / (2.0 * o->l);
  D.gmax = o->gmax > 0 ? o->gmax : (o->grade == 'd' ? 0.8 * o->l : o->l);
  D.tol = o->tol > 0 ? o->tol : 0.5 * o->l;
  D.bestr = HUGE_VAL;
  D.R = R = dsg_new(nf, f, x_target);
  st = malloc(sizeof(shw_stub) * o->nstubs);
  D.best = malloc(sizeof(shw_stub) * o->nstubs);
  g = malloc(sizeof(double) * nf); a = malloc(sizeof(double) * nf); D.u_at = malloc(sizeof(double) * nf);
  use = malloc(sizeof(int) * nf);
  if (!R || !st || !D.best || !g || !a || !D.u_at || !use) { rc = fail(err, SHW_ENOMEM, "out of memory"); goto done; }
  for (i = 0; i + 1 < nf && rise < 0; i++)
    if (R->x_target[i + 1] > R->x_target[i]) rise = i;
  /* 1. the band-top table and its inverse at the reachable points */
  if ((rc = dsg_table(&D, err)) != SHW_OK) goto done;
  R->gmax = D.gtab[D.ntab - 1];
  R->f_edge_max = D.ftab[0];
  R->f_edge_min = D.ftab[D.ntab - 1];
  for (i = 0; i < nf; i++) {
    use[i] = 0;
    if (R->f[i] >= D.ftab[0]) n_above++;
    else if (R->f[i] <= D.ftab[D.ntab - 1]) n_below++;
    else if (!(R->x_target[i] >= 0.0 && R->x_target[i] <= o->nstubs * o->l)) { if (outside < 0) outside = i; }
    else {
      if ((rc = dsg_invert(&D, R->f[i], &g[nuse], err)) != SHW_OK) goto done;
      a[nuse] = R->x_target[i];  /* 2. the band-top rule: the anchor at x_target */
      use[i] = 1;
      nuse++;
    }
  }
  D.use = use;
  D.nuse = nuse;
  D.p.h = o->h; D.p.mu = o->mu; D.p.rho = o->rho; D.p.nstubs = o->nstubs;
  /* 3. corrections by the exact simulation; 4. the Gauss-Newton polish where they fall short */
  if ((rc = dsg_anchors(&D, g, a, st, err)) != SHW_OK) goto done;
  if (nuse > 0 && o->maxit > 0 && D.bestr > D.tol && (rc = dsg_polish(&D, st, err)) != SHW_OK) goto done;
  R->stubs = D.best;
  D.best = NULL;
  R->nstubs = o->nstubs;
  D.p.stubs = R->stubs;
  if ((rc = stop_predict(&D.p, 0.0, o->M0, nf, R->f, o->delta_c, R->x_stop_pred, err)) != SHW_OK) goto done;
  R->tol = D.tol;
  dsg_verdict(&D, n_above, n_below, outside, rise);
  *out = R;
  R = NULL;
done:
  shw_design_free(R);
  free(st); free(D.best); free(g); free(a); free(D.u_at); free(use);
  return rc;
}

/* ====================================================================== */
/* Part 16. Topology: Zak phases of the bands (issue 25)                  */
/* ====================================================================== */
/*
** The Zak phase of an isolated band is the Berry phase of its Bloch mode
** across the zone,
**     gamma = i int_{-pi/l}^{pi/l} <u_k | d u_k / dk> dk,
**     u_k(x1, x2) = exp(-i k x2) psi_k(x1, x2),                       (Z1)
** psi_k the Bloch mode (psi_k(x2 + l) = exp(i k l) psi_k(x2)) and u_k its
** cell-periodic part, x2 measured from the cell's centre.  <.|.> is the
** product in which the modes of one k are orthogonal: SH waves solve
** -div(mu grad u) = omega^2 rho u, so <u|v> = int rho conj(u) v dA over the
** whole cell, plate and stubs.  gamma depends on the origin (it is 2 pi / l
** times the band's Wannier centre) and is defined mod 2 pi.
**
** The discrete Wilson loop.  On k points k_0 < ... < k_J around the zone
** the product of overlaps W = prod_j <u_j | u_{j+1}> (closed below) is
** unchanged by any phase (or, for a group of bands, any invertible mixing)
** of each u_j, since each u_j appears once as a bra and once as a ket, and
**     gamma = -arg W  (mod 2 pi),                                    (Z2)
** the Berry phase of the geodesic polygon through the u_j: it converges as
** O(dk^2) and is exact at any J where the bands are symmetric (below).  The
** phase of the determinant of the matrices <u^a_j | u^b_{j+1}> of bands
** a, b = 1..i is the Berry phase of the i bands together (a gap's Zak sum),
** defined even where bands below the gap cross.                     (Z3)
** In a cell symmetric in x1 the S and A modes are orthogonal, the matrices
** are block diagonal, and the S bands and the A bands are two separate
** chains with sums of their own (they add up to the gap's sum): an
** interface between two such lattices holds a state of the sector whose
** sums differ.
**
** Closing the loop.  psi_{k + 2 pi / l} is psi_k itself, so the cell-periodic
** parts differ: u_{k + G} = exp(-i G x2) u_k, G = 2 pi / l.  The last link
** is <u_J | exp(-i G x2) u_0> with k_J = k_0 + G.  In general the overlap of
** the cell-periodic parts of Bloch modes a, b with one factor exp(-i s G x2),
**     <u_a | e^{-i s G x2} u_b> = int rho e^{i q x2} conj(psi_a) psi_b dA,
**     q = k_a - k_b - s G,                                           (Z4)
** with the integer s nearest (k_a - k_b) / G: s = 0 between neighbours
** (q = -dk), s = 1 for the closing link (q = 0).
**
** Time reversal halves the work.  The cell is real and lossless, so
** psi_{-k} = conj(psi_k), u_{-k} = conj(u_k); the truncated problem keeps
** this exactly (the orders at -k are those at k negated, and Eq. (13)'s
** M_n(-k2) = conj(M_n(k2))).  With modes u_0 .. u_M on k_j = j pi / (M l)
** (k in [0, pi/l]) and their conjugates on [-pi/l, 0], the loop
** conj(u_M) -> .. -> conj(u_0) -> u_0 -> .. -> u_M -> conj(u_M) + G is
**     W = P^2 B_0 B_M,   P = prod_{j<M} <u_j | u_{j+1}>,
**     B_0 = <conj(u_0) | u_0> = int rho u_0^2 dA,
**     B_M = <u_M | e^{-iGx2} conj(u_M)> = int rho conj(psi_M)^2 dA,   (Z5)
** since <conj(u_{j+1}) | conj(u_j)> = <u_j | u_{j+1}>, the two ends being
** gauge links between a mode and its conjugate (matrices, determinants,
** for a group of bands: the transposed link matrices have the same
** determinant).
**
** Mirror cells.  If the cell is mirror-symmetric about x2 = 0 (each stub
** has a partner at -x, the same in size and material), the antiunitary
** Theta = (mirror x2 -> -x2) o (conjugation) maps the truncated space of each
** k onto itself (orders n -> -n, then -k2 -> k2).  In a gauge with
** Theta psi = psi every link of (Z5) is real, P^2 > 0, and B_0, B_M are
** real: W is real, gamma is exactly 0 or pi at any truncation and any
** J.  The parity of the mode at k = 0 and k = pi/l under x2 -> -x2,
**     p = <psi | psi(x1, -x2)> / <psi | psi>   (+-1),               (Z6)
** then gives the parity rule e^{i gamma} = p(0) p(pi/l) of an isolated band
** (B_0 has the sign of p(0), B_M of p(pi/l) in the continuum; the tests
** check it on the truncated modes).
**
** The overlaps in closed form along x2.  The mode of Part 8b is, in the
** plate, psi = sum_n [a_n C_n(x1) + b_n S_n(x1)] e^{i k2_n x2}, k2_n =
** k + n G (Part 2's C even and S odd in x1), and in a stub of width w
** centred at x_s, psi = sum_n A_n P_n(x1) cos(alpha_n (x2 - x_s + w/2)),
** alpha_n = n pi / w.  In (Z4) the plate's exponentials are orthogonal
** over the period: order n of a meets order n + s of b, and over
** [-h, h] the cross terms C S are odd, so
**     plate = 2 l rho sum_n int_0^h [conj(a_n C_n) a'_{n+s} C'_{n+s}
**                                    + conj(b_n S_n) b'_{n+s} S'_{n+s}] dx1.   (Z7)
** In a stub, cos cos = (cos alpha_{|n-m|} + cos alpha_{n+m}) / 2 and
** int e^{i q x2} cos(alpha_p (x2 - x_s + w/2)) dx2 = e^{i q x_s} M_p(q),
** Eq. (13)'s overlap at k2 = q (Part 3: no removable singularity), so
**     stub = rho_s sum_{n,m} int_0^d conj(A_n P_n) A'_m P'_m ds
**            * e^{i q x_s} (M_{|n-m|}(q) + M_{n+m}(q)) / 2,                  (Z8)
** which is (1 + delta_n0) w/2 delta_nm at q = 0 (the stub modes' norm).
** The x1 integrals (Z7), (Z8) are of products of cos / cosh profiles of two
** different frequencies and wavenumbers; they are done by Gauss-Legendre
** quadrature on [0, h] and on [0, d] with 12 + 1.5 r L nodes, r the
** largest rate of the profiles (the evanescent orders' kappa <= (2N+1) pi/l,
** the stub modes' (Ns pi / w), omega_max / c): n nodes integrate
** exp(2 r x) on a length L to (e r L / 2n)^(2n) / n^(3/2), below 1e-15 at
** that count (a test doubles it).
**
** Where the loop is not defined.  A band that touches its neighbour at some
** k (relative separation below SHW_GAP_MIN), or crosses it (in a cell
** symmetric in x1 a band's S/A parity then changes between neighbouring k:
** bands of opposite thickness symmetry cross freely), has no Zak phase of
** its own; a link whose normalised overlap stays below ZK_LINK_MIN on the
** finest grid marks a band whose character changes faster than the grid
** resolves.  The grid starts at kpts points on [0, pi/l] and is refined
** (2 kpts - 1, ...); as (Z2) errs by O(dk^2), each refinement gives the
** Richardson value v(dk/2) + (v(dk/2) - v(dk)) / 3, and the grids stop when
** every Zak phase and Zak sum changes by less than ZK_TOL (raw or
** Richardson values), up to ZK_KPTS_MAX points.
*/

#define ZK_KPTS SHW_ZAK_KPTS                /* default k points on [0, pi/l] (17) */
#define ZK_KPTS_MAX (2 * SHW_ZAK_KPTS_MAX - 1) /* the finest grid tried (1025) */
#define ZK_TOL 1e-8        /* zak / pi: converged when two successive grids (Richardson values) agree this well */
#define ZK_LINK_MIN 0.5    /* normalised link |<u_j|u_j+1>| / (|u_j| |u_j+1|) below which a band is unresolved */
#define ZK_NQ0 12          /* Gauss-Legendre nodes: ZK_NQ0 + ZK_NQ1 r L (banner) */
#define ZK_NQ1 1.5
#define ZK_NQMAX 4000      /* at most this many per interval */
#define ZK_BANDS_MAX 200   /* bands of one call */

/* One region of the cell beyond the plate: a stub, with its quadrature. */
typedef struct zk_stub {
  int up;              /* on x1 = +h (1) or -h (0) */
  double x, w, d, rho; /* centre [m], width, height, density */
  int partner;         /* the stub at -x of the same size and material (x2 mirror), or -1 */
  int nq, off;         /* nodes on [0, d], and their offset in the tab's stub samples (ns per node) */
  const double *xq, *wq;
} zk_stub;

/* The cell's geometry and quadrature, shared by every mode of one loop. */
typedef struct zk_geo {
  double l, h, rho;    /* period, half thickness, plate density */
  int N, ns;           /* plate orders -N..N, stub modes 0..ns-1 */
  int nq;              /* plate nodes on [0, h] */
  const double *xq, *wq;
  int nst, nsamp;      /* stubs; stub samples of a tab (sum of ns * nq) */
  zk_stub st[SHW_GCELL_MAXSTUBS];
  int mirror;          /* every stub has its partner: the cell is mirror-symmetric about x2 = 0 */
  double *buf;
} zk_geo;

/* One mode sampled for the overlaps: a_n C_n, b_n S_n at the plate nodes
** (orders n0 .. n0 + ng - 1, k2 = k + 2 pi n / l), A_n P_n at each stub's
** nodes. */
typedef struct zk_tab {
  double k, f;         /* Bloch wavenumber [1/m], frequency [Hz] */
  char par;            /* its S / A parity in x1 ('-' in a cell without that mirror) */
  int n0, ng;
  cx *pc, *ps;         /* [ng * nq] */
  cx *st;              /* [nsamp]: stub r, mode n, node i at st[off_r + n * nq_r + i] */
} zk_tab;

/* Gauss-Legendre nodes x[n] and weights w[n] on [0, L] (Newton's method on
** the Legendre recurrence; the nodes are symmetric, so half are computed). */
static void zk_gauss(int n, double L, double *x, double *w)
{
  int i, j, it;
  for (i = 0; i < (n + 1) / 2; i++) {
    double t = cos(PI * (i + 0.75) / (n + 0.5)), p0 = 1, p1 = 0, dp = 1;
    for (it = 0; it < 100; it++) {
      double dt;
      p0 = 1.0; p1 = 0.0;
      for (j = 1; j <= n; j++) {  /* P_j(t) = ((2j-1) t P_{j-1} - (j-1) P_{j-2}) / j */
        double p2 = p1;
        p1 = p0;
        p0 = ((2.0 * j - 1.0) * t * p1 - (j - 1.0) * p2) / j;
      }
      dp = n * (t * p0 - p1) / (t * t - 1.0);
      dt = p0 / dp;
      t -= dt;
      if (fabs(dt) < 1e-16) break;
    }
    x[i] = 0.5 * L * (1.0 - t);
    x[n - 1 - i] = 0.5 * L * (1.0 + t);
    w[i] = w[n - 1 - i] = L / ((1.0 - t * t) * dp * dp);
  }
}

/* Nodes for a length L and largest rate r [1/m] (banner). */
static int zk_nodes(double r, double L)
{
  double n = ZK_NQ0 + ceil(ZK_NQ1 * r * L);
  return n > ZK_NQMAX ? ZK_NQMAX : (int)n;
}

static void zk_geo_free(zk_geo *G) { free(G->buf); G->buf = NULL; }

/* zk_geo_init: the geometry of general cell *c for modes of truncation N
** (plate orders -N..N) and ns stub modes below f_hi [Hz]; the quadrature
** is scaled by qscale (1; the tests double it).  SHW_OK or SHW_ENOMEM. */
static int zk_geo_init(zk_geo *G, const shw_gcell *c, int N, int ns, double f_hi, double qscale, char *err)
{
  int r, p, tot;
  double cs = sqrt(c->mu / c->rho), rp = fmax(PI * (2 * N + 1) / c->l, 2 * PI * f_hi / cs), *q;
  memset(G, 0, sizeof *G);
  G->l = c->l; G->h = c->h; G->rho = c->rho; G->N = N; G->ns = ns; G->nst = c->nstubs;
  G->nq = (int)(qscale * zk_nodes(rp, c->h));
  tot = G->nq;
  G->mirror = 1;
  for (r = 0; r < c->nstubs; r++) {
    const shw_cstub *s = &c->stubs[r];
    zk_stub *z = &G->st[r];
    double rs = fmax(PI * (ns - 1) / s->w, 2 * PI * f_hi / sqrt(s->mu / s->rho));
    z->up = s->face == SHW_FACE_UP; z->x = s->x; z->w = s->w; z->d = s->d; z->rho = s->rho;
    z->nq = (int)(qscale * zk_nodes(rs, s->d));
    z->off = G->nsamp;
    G->nsamp += ns * z->nq;
    tot += z->nq;
    z->partner = -1;
    for (p = 0; p < c->nstubs; p++) {
      const shw_cstub *t = &c->stubs[p];
      if (t->face == s->face && t->x == -s->x && t->w == s->w && t->d == s->d && t->mu == s->mu && t->rho == s->rho)
        z->partner = p;
    }
    if (z->partner < 0) G->mirror = 0;
  }
  G->buf = malloc(sizeof(double) * 2 * (size_t)tot);
  if (!G->buf) return fail(err, SHW_ENOMEM, "out of memory");
  q = G->buf;
  zk_gauss(G->nq, c->h, q, q + G->nq);
  G->xq = q; G->wq = q + G->nq;
  q += 2 * G->nq;
  for (r = 0; r < c->nstubs; r++) {
    zk_stub *z = &G->st[r];
    zk_gauss(z->nq, z->d, q, q + z->nq);
    z->xq = q; z->wq = q + z->nq;
    q += 2 * z->nq;
  }
  return SHW_OK;
}

static void zk_tab_free(zk_tab *t)
{
  if (t) free(t->pc);
  if (t) memset(t, 0, sizeof *t);
}

/* Room for a tab of ng orders. */
static int zk_tab_alloc(const zk_geo *G, int ng, zk_tab *t, char *err)
{
  size_t np = (size_t)ng * G->nq;
  memset(t, 0, sizeof *t);
  t->pc = malloc(sizeof(cx) * (2 * np + (size_t)G->nsamp + 1));
  if (!t->pc) return fail(err, SHW_ENOMEM, "out of memory");
  t->ps = t->pc + np;
  t->st = t->ps + np;
  t->ng = ng;
  return SHW_OK;
}

/* zk_tab_from_mode: the samples of mode m of Part 8b (the paper's cell:
** its upper stub is geometry stub 0 when present, the lower one next, as
** shw_gcell_from_cell orders them) or of Part 12 (a general cell, m->g:
** its stubs in the cell's order, amplitudes m->Cg). */
static int zk_tab_from_mode(const zk_geo *G, const shw_mode *m, zk_tab *t, char *err)
{
  int g, i, n, r, rc;
  double k0sq = (m->om / m->cs) * (m->om / m->cs);
  if ((rc = zk_tab_alloc(G, m->ng, t, err)) != SHW_OK) return rc;
  t->k = m->k; t->f = m->f; t->par = m->parity;
  t->n0 = (int)floor((m->k2[0] - m->k) * G->l / (2.0 * PI) + 0.5);  /* -N, or -N-1 at a zone edge (Part 12) */
  for (g = 0; g < m->ng; g++)
    for (i = 0; i < G->nq; i++) {
      double C, S, dC, dS;
      plate_basis(k0sq - m->k2[g] * m->k2[g], G->h, G->xq[i], &C, &S, &dC, &dS);  /* Eq. (2) */
      t->pc[g * G->nq + i] = cx_scale(m->a[g], C);
      t->ps[g * G->nq + i] = cx_scale(m->b[g], S);
    }
  for (r = 0; r < G->nst; r++) {
    const zk_stub *z = &G->st[r];
    const cx *A = m->g ? m->Cg + (size_t)r * m->ns : z->up ? m->C : m->D;
    double ks = m->g ? m->om * m->om * m->g->stubs[r].rho / m->g->stubs[r].mu : k0sq;  /* the stub's (omega / c_s)^2 */
    for (n = 0; n < G->ns; n++) {
      double al = n * PI / z->w;
      for (i = 0; i < z->nq; i++) {
        double v, dv;
        stub_profile(ks - al * al, z->d, z->xq[i], &v, &dv);  /* Eq. (4), Eq. (5) */
        t->st[z->off + n * z->nq + i] = n < m->ns ? cx_scale(A[n], v) : cx_make(0.0, 0.0);
      }
    }
  }
  return SHW_OK;
}

/* zk_tab_turn: into *t the time-reversed mode conj(psi) (conj = 1) at -k,
** or the mirrored mode psi(x1, -x2) (conj = 0, a mirror cell), also at -k:
** order n becomes -n; a mirrored stub takes its partner's samples with the
** sign (-1)^n of cos(alpha_n (-x2 + w/2)). */
static int zk_tab_turn(const zk_geo *G, const zk_tab *s, int conj, zk_tab *t, char *err)
{
  int g, i, n, r, rc;
  if ((rc = zk_tab_alloc(G, s->ng, t, err)) != SHW_OK) return rc;
  t->k = -s->k; t->f = s->f; t->par = s->par; t->n0 = -(s->n0 + s->ng - 1);
  for (g = 0; g < s->ng; g++)
    for (i = 0; i < G->nq; i++) {
      cx c = s->pc[(s->ng - 1 - g) * G->nq + i], d = s->ps[(s->ng - 1 - g) * G->nq + i];
      t->pc[g * G->nq + i] = conj ? cx_conj(c) : c;
      t->ps[g * G->nq + i] = conj ? cx_conj(d) : d;
    }
  for (r = 0; r < G->nst; r++) {
    const zk_stub *z = &G->st[r];
    const zk_stub *zs = conj ? z : &G->st[z->partner];
    for (n = 0; n < G->ns; n++)
      for (i = 0; i < z->nq; i++) {
        cx v = s->st[zs->off + n * z->nq + i];
        t->st[z->off + n * z->nq + i] = conj ? cx_conj(v) : (n & 1) ? cx_scale(v, -1.0) : v;
      }
  }
  return SHW_OK;
}

/* The x2 factors of (Z8) at q for every stub: X[r ns^2 + n ns + m]. */
static void zk_xfactors(const zk_geo *G, double q, cx *X)
{
  int r, n, m, ns = G->ns;
  for (r = 0; r < G->nst; r++) {
    const zk_stub *z = &G->st[r];
    cx e = cx_make(cos(q * z->x), sin(q * z->x));
    for (n = 0; n < ns; n++)
      for (m = 0; m < ns; m++) {
        cx a = overlap_M(q, z->w, n > m ? n - m : m - n), b = overlap_M(q, z->w, n + m);  /* Eq. (13) at k2 = q */
        X[(size_t)r * ns * ns + n * ns + m] = cx_mul(e, cx_scale(cx_add(a, b), 0.5));       /* Eq. (Z8) */
      }
  }
}

/* The shift s and the q of (Z4) for the pair a, b. */
static int zk_shift(const zk_geo *G, const zk_tab *a, const zk_tab *b, double *q)
{
  double Gw = 2.0 * PI / G->l;
  int s = (int)floor((a->k - b->k) / Gw + 0.5);
  *q = a->k - b->k - s * Gw;
  return s;
}

/* zk_dot: <u_a | e^{-i s G x2} u_b> of (Z4), by (Z7) and (Z8); X: the
** factors zk_xfactors(q) of this pair's q. */
static cx zk_dot(const zk_geo *G, const zk_tab *a, const zk_tab *b, const cx *X)
{
  double q, pr = 0.0, pi = 0.0;
  int s = zk_shift(G, a, b, &q), ga, i, r, n, m, ns = G->ns;
  cx sum;
  for (ga = 0; ga < a->ng; ga++) {
    int gb = a->n0 + ga + s - b->n0;
    const cx *ac = a->pc + (size_t)ga * G->nq, *as = a->ps + (size_t)ga * G->nq, *bc, *bs;
    if (gb < 0 || gb >= b->ng) continue;
    bc = b->pc + (size_t)gb * G->nq; bs = b->ps + (size_t)gb * G->nq;
    for (i = 0; i < G->nq; i++) {  /* conj(x) y, summed */
      pr += G->wq[i] * (ac[i].re * bc[i].re + ac[i].im * bc[i].im + as[i].re * bs[i].re + as[i].im * bs[i].im);
      pi += G->wq[i] * (ac[i].re * bc[i].im - ac[i].im * bc[i].re + as[i].re * bs[i].im - as[i].im * bs[i].re);
    }
  }
  sum = cx_make(2.0 * G->l * G->rho * pr, 2.0 * G->l * G->rho * pi);  /* Eq. (Z7) */
  for (r = 0; r < G->nst; r++) {
    const zk_stub *z = &G->st[r];
    for (n = 0; n < ns; n++) {
      const cx *x = a->st + z->off + n * z->nq;
      for (m = 0; m < ns; m++) {
        const cx *y = b->st + z->off + m * z->nq;
        double sr = 0.0, si = 0.0;
        for (i = 0; i < z->nq; i++) {
          sr += z->wq[i] * (x[i].re * y[i].re + x[i].im * y[i].im);
          si += z->wq[i] * (x[i].re * y[i].im - x[i].im * y[i].re);
        }
        sum = cx_add(sum, cx_scale(cx_mul(cx_make(sr, si), X[(size_t)r * ns * ns + n * ns + m]), z->rho));  /* Eq. (Z8) */
      }
    }
  }
  return sum;
}

/* The matrix L[i * nb + j] = <u_a[i] | e^{-isGx2} u_b[j]> of two groups of
** nb modes, all pairs with one q (X: work [nst ns^2]). */
static void zk_link(const zk_geo *G, const zk_tab *a, const zk_tab *b, int nb, cx *X, cx *L)
{
  int i, j;
  double q;
  (void)zk_shift(G, a, b, &q);
  zk_xfactors(G, q, X);
  for (i = 0; i < nb; i++)
    for (j = 0; j < nb; j++) L[i * nb + j] = zk_dot(G, &a[i], &b[j], X);
}

/* The phase of the determinant of the leading i x i block of the nb x nb
** matrix L (work: W [i^2], piv [i]); 0 with *zero = 1 when it vanishes
** (bands i and i + 1 mix: no gap between them). */
static double zk_detarg(const cx *L, int nb, int i, cx *W, int *piv, int *zero)
{
  int r, c;
  clu_det d;
  for (r = 0; r < i; r++)
    for (c = 0; c < i; c++) W[r * i + c] = L[r * nb + c];
  (void)clu_factor(i, W, piv, &d);
  if (d.mant.re == 0.0 && d.mant.im == 0.0) { *zero = 1; return 0.0; }
  return atan2(d.mant.im, d.mant.re);
}

/* zk_detarg for the bands of thickness parity `par` ('S' or 'A') among the
** first i of the link matrix L between the groups a (rows) and b (columns):
** in a cell symmetric in x1 the S and A modes are orthogonal, so L is block
** diagonal and each sector has its own Berry phase.  *zero = 1 when the
** sector has a different number of bands on the two sides (no gap there) or
** its determinant vanishes. */
static double zk_detarg_sector(const cx *L, int nb, int i, const zk_tab *a, const zk_tab *b, char par, cx *W, int *piv,
                               int *zero)
{
  int r, c, nr = 0, nc = 0, rr[ZK_BANDS_MAX], cc[ZK_BANDS_MAX];
  clu_det d;
  for (r = 0; r < i; r++) if (a[r].par == par) rr[nr++] = r;
  for (c = 0; c < i; c++) if (b[c].par == par) cc[nc++] = c;
  if (nr != nc) { *zero = 1; return 0.0; }
  if (nr == 0) return 0.0;
  for (r = 0; r < nr; r++)
    for (c = 0; c < nc; c++) W[r * nr + c] = L[rr[r] * nb + cc[c]];
  (void)clu_factor(nr, W, piv, &d);
  if (d.mant.re == 0.0 && d.mant.im == 0.0) { *zero = 1; return 0.0; }
  return atan2(d.mant.im, d.mant.re);
}

/* The Zak phase / pi in [0, 2) from -arg W (Z2). */
static double zk_over_pi(double argW)
{
  double z = fmod(-argW / PI, 2.0);
  if (z < 0) z += 2.0;
  return z >= 2.0 || z == 0.0 ? 0.0 : z;  /* never -0 */
}

/* The distance of two phases / pi mod 2. */
static double zk_dist(double a, double b)
{
  double d = fmod(fabs(a - b), 2.0);
  return d > 1.0 ? 2.0 - d : d;
}

/* a - b mod 2 in (-1, 1], and x mod 2 in [0, 2) (phases / pi). */
static double zk_sdist(double a, double b)
{
  double d = fmod(a - b, 2.0);
  if (d > 1.0) d -= 2.0;
  if (d <= -1.0) d += 2.0;
  return d;
}
static double zk_wrap(double x)
{
  double z = fmod(x, 2.0);
  if (z < 0) z += 2.0;
  return z >= 2.0 ? 0.0 : z;
}

/* One evaluation of the loop (Z5) on the grid T[j * nb + b], j = 0..J-1
** (k_j = j pi / ((J-1) l)): zak[b] / pi of each band, zsum[i-1] / pi of
** bands 1..i (i = 1..nb; -1 where a determinant vanished), zsec[i - 1] and
** zsec[nb + i - 1] (zsec may be NULL) those of the S and of the A bands
** among them (-1: not a cell symmetric in x1, or no gap in that sector),
** linkmin[b] the smallest normalised link of band b, and p0[b], p1[b] the
** parities (Z6) at the two ends ('+', '-'; 0 when no mirror or |p| < 1/2). */
static int zk_loop(const zk_geo *G, const zk_tab *T, int J, int nb, double *zak, double *zsum, double *zsec, double *linkmin,
                   char *p0, char *p1, char *err)
{
  int j, b, i, rc = SHW_OK, *zero = calloc((size_t)3 * nb, sizeof(int)), *piv = malloc(sizeof(int) * (size_t)nb);
  double *ph = calloc((size_t)4 * nb, sizeof(double)), *phs = ph + nb, *phsec = ph + 2 * nb;
  double *nrm = malloc(sizeof(double) * (size_t)2 * nb);
  cx *L = malloc(sizeof(cx) * (size_t)nb * nb), *W = malloc(sizeof(cx) * (size_t)nb * nb);
  cx *X = malloc(sizeof(cx) * ((size_t)G->nst * G->ns * G->ns + 1));
  zk_tab *V = calloc((size_t)2 * nb, sizeof(zk_tab));  /* turned tabs of one end */
  if (!zero || !piv || !ph || !nrm || !L || !W || !X || !V) { rc = fail(err, SHW_ENOMEM, "out of memory"); goto out; }
  for (b = 0; b < nb; b++) linkmin[b] = 1.0;
  for (b = 0; b < nb; b++) {  /* norms of row 0 */
    zk_link(G, &T[b], &T[b], 1, X, L);
    nrm[b] = sqrt(fabs(L[0].re));
  }
  for (j = 0; j + 1 < J; j++) {  /* P of (Z5), twice */
    const zk_tab *A = T + (size_t)j * nb, *B = T + (size_t)(j + 1) * nb;
    zk_link(G, A, B, nb, X, L);
    for (b = 0; b < nb; b++) {
      cx s;
      zk_link(G, &B[b], &B[b], 1, X, &s);
      nrm[nb + b] = sqrt(fabs(s.re));
      ph[b] += 2.0 * atan2(L[b * nb + b].im, L[b * nb + b].re);
      linkmin[b] = fmin(linkmin[b], hypot(L[b * nb + b].re, L[b * nb + b].im) / (nrm[b] * nrm[nb + b]));
    }
    for (i = 1; i <= nb; i++) {
      phs[i - 1] += 2.0 * zk_detarg(L, nb, i, W, piv, &zero[i - 1]);
      phsec[i - 1] += 2.0 * zk_detarg_sector(L, nb, i, A, B, 'S', W, piv, &zero[nb + i - 1]);
      phsec[nb + i - 1] += 2.0 * zk_detarg_sector(L, nb, i, A, B, 'A', W, piv, &zero[2 * nb + i - 1]);
    }
    memcpy(nrm, nrm + nb, sizeof(double) * nb);
  }
  for (j = 0; j < 2 && rc == SHW_OK; j++) {  /* B_0 (j = 0) and B_M (j = 1) of (Z5), the parities (Z6) */
    const zk_tab *A = T + (size_t)(j == 0 ? 0 : J - 1) * nb;
    char *par = j == 0 ? p0 : p1;
    for (b = 0; b < nb && rc == SHW_OK; b++) rc = zk_tab_turn(G, &A[b], 1, &V[b], err);
    if (rc != SHW_OK) break;
    if (j == 0) zk_link(G, V, A, nb, X, L);  /* <conj(u_0) | u_0> */
    else zk_link(G, A, V, nb, X, L);         /* <u_M | e^{-iGx2} conj(u_M)> */
    for (b = 0; b < nb; b++) ph[b] += atan2(L[b * nb + b].im, L[b * nb + b].re);
    for (i = 1; i <= nb; i++) {
      const zk_tab *ra = j == 0 ? V : A, *cb = j == 0 ? A : V;
      phs[i - 1] += zk_detarg(L, nb, i, W, piv, &zero[i - 1]);
      phsec[i - 1] += zk_detarg_sector(L, nb, i, ra, cb, 'S', W, piv, &zero[nb + i - 1]);
      phsec[nb + i - 1] += zk_detarg_sector(L, nb, i, ra, cb, 'A', W, piv, &zero[2 * nb + i - 1]);
    }
    for (b = 0; b < nb; b++) zk_tab_free(&V[b]);
    for (b = 0; b < nb; b++) {
      par[b] = 0;
      if (G->mirror) {
        cx nn, pp;
        if ((rc = zk_tab_turn(G, &A[b], 0, &V[0], err)) != SHW_OK) break;
        zk_link(G, &A[b], &A[b], 1, X, &nn);
        zk_link(G, &A[b], &V[0], 1, X, &pp);  /* Eq. (Z6) */
        zk_tab_free(&V[0]);
        if (fabs(pp.re) > 0.5 * nn.re) par[b] = pp.re > 0 ? '+' : '-';
      }
    }
  }
  for (b = 0; b < nb; b++) zak[b] = zk_over_pi(ph[b]);
  for (i = 0; i < nb; i++) zsum[i] = zero[i] ? -1.0 : zk_over_pi(phs[i]);
  for (i = 0; zsec && i < 2 * nb; i++)  /* per sector: only in a cell symmetric in x1 */
    zsec[i] = zero[nb + i] || T[0].par == '-' ? -1.0 : zk_over_pi(phsec[i]);
out:
  if (V) for (b = 0; b < 2 * nb; b++) zk_tab_free(&V[b]);
  free(V); free(zero); free(piv); free(ph); free(nrm); free(L); free(W); free(X);
  return rc;
}

/* The modes of bands 1..nb at K into T[0..nb-1] with their frequencies and
** parities in fx[0..nb-1], px[0..nb-1], and band nb + 1's frequency and
** parity in fx[nb], px[nb] (for the touching test of band nb).  At the zone
** edge K = 1 a general cell without the x2 mirror takes 2N + 2 orders
** (Part 12's banner: so that glide pairs stay equal), not the -N..N of
** every K < 1: its modes there would end the loop with a jump in the
** truncation, and (Z2) would converge as O(dk) only.  The loop's last
** modes are therefore taken at K = 1 - ZK_EDGE (the closing link (Z4) of
** length 2 ZK_EDGE pi / l then crosses the zone edge), its frequencies and
** parities at K = 1 itself. */
#define ZK_EDGE 0x1p-40
static int zk_point(cellref c, const shw_opts *o, const zk_geo *G, double K, int nb, zk_tab *T, double *fx, char *px,
                    char *err)
{
  int b, rc = SHW_OK, edge = K == 1.0 && c.g && !G->mirror;
  double Km = edge ? 1.0 - ZK_EDGE : K;
  for (b = 0; b < nb && rc == SHW_OK; b++) {
    shw_mode *m = NULL;
    rc = c.g ? shw_gcell_mode_new(c.g, Km, o, b + 1, &m, err) : shw_mode_new(c.c, Km, o, b + 1, &m, err);
    if (rc == SHW_EINPUT && b > 0) {  /* fewer bands than asked below fmax at this k */
      char why[SHW_ERRLEN];
      memcpy(why, err, SHW_ERRLEN);
      return fail(err, rc, "%d bands need band %d below fmax at k l / pi = %g (raise fmax or ask for fewer bands): %.150s", nb, b + 1,
                  Km, why);
    }
    if (rc != SHW_OK) break;
    rc = zk_tab_from_mode(G, m, &T[b], err);
    fx[b] = m->f;
    px[b] = m->parity;
    shw_mode_free(m);
    if (rc == SHW_OK && edge) rc = band_freq_of(c, K, o, b + 1, &fx[b], &px[b], err);
  }
  if (rc == SHW_OK && (rc = band_freq_of(c, K, o, nb + 1, &fx[nb], &px[nb], err)) == SHW_EINPUT) {
    fx[nb] = DBL_MAX;  /* band nb + 1 lies above fmax here: it touches band nb nowhere near */
    px[nb] = 0;
    rc = SHW_OK;
  }
  return rc;
}

/* Whether bands b and b + 1 (0-based; b + 1 <= nb) of the grid (J points,
** nb + 1 frequencies and parities per point) touch (2: relative separation
** <= SHW_GAP_MIN at a point) or cross (1: their S/A parities swap between
** neighbouring points); 0 otherwise. */
static int zk_joined(int J, int nb, const double *fx, const char *px, int b)
{
  int j, n1 = nb + 1;
  for (j = 0; j < J; j++) {
    const double *f = fx + (size_t)j * n1;
    if (f[b + 1] - f[b] <= SHW_GAP_MIN * (f[b + 1] + f[b])) return 2;
  }
  for (j = 0; j + 1 < J; j++) {
    const char *p = px + (size_t)j * n1, *q = px + (size_t)(j + 1) * n1;
    if (p[b] != q[b] && p[b] == q[b + 1] && p[b + 1] == q[b]) return 1;
  }
  return 0;
}

/* The status of each band from the grid and the loop's smallest links. */
static void zk_status(int J, int nb, const double *fx, const char *px, const double *linkmin, shw_zak_band *B)
{
  int b;
  for (b = 0; b < nb; b++) { B[b].status = SHW_ZAK_ISOLATED; B[b].other = 0; }
  for (b = 0; b < nb; b++) {
    int t = zk_joined(J, nb, fx, px, b);
    if (!t) continue;
    if (B[b].status != SHW_ZAK_TOUCH) { B[b].status = t == 2 ? SHW_ZAK_TOUCH : SHW_ZAK_CROSS; B[b].other = b + 2; }
    if (b + 1 < nb) { B[b + 1].status = t == 2 ? SHW_ZAK_TOUCH : SHW_ZAK_CROSS; B[b + 1].other = b + 1; }
  }
  for (b = 0; b < nb; b++)
    if (B[b].status == SHW_ZAK_ISOLATED && linkmin[b] < ZK_LINK_MIN) B[b].status = SHW_ZAK_UNRESOLVED;
}

void shw_zak_free(shw_zak *z)
{
  if (!z) return;
  free(z->band);
  free(z->gap);
  free(z);
}

/* The grid of one loop: J points of nb modes (and nb + 1 frequencies). */
typedef struct zk_grid { int J, nb; zk_tab *T; double *fx; char *px; } zk_grid;

static void zk_grid_free(zk_grid *g)
{
  int i;
  if (g->T) for (i = 0; i < g->J * g->nb; i++) zk_tab_free(&g->T[i]);
  free(g->T); free(g->fx); free(g->px);
  memset(g, 0, sizeof *g);
}

/* zk_grid_fill: the grid of J points, reusing the points of *old (every
** other point of the new grid, J = 2 old->J - 1) when old is not NULL. */
static int zk_grid_fill(cellref c, const shw_opts *o, const zk_geo *G, int J, int nb, zk_grid *old, zk_grid *g, char *err)
{
  int j, rc = SHW_OK, n1 = nb + 1;
  g->J = J; g->nb = nb;
  g->T = calloc((size_t)J * nb, sizeof(zk_tab));
  g->fx = malloc(sizeof(double) * (size_t)J * n1);
  g->px = malloc((size_t)J * n1);
  if (!g->T || !g->fx || !g->px) return fail(err, SHW_ENOMEM, "out of memory");
  for (j = 0; j < J && rc == SHW_OK; j++) {
    if (old && j % 2 == 0) {  /* take over the old point j / 2 */
      memcpy(g->T + (size_t)j * nb, old->T + (size_t)(j / 2) * nb, sizeof(zk_tab) * nb);
      memset(old->T + (size_t)(j / 2) * nb, 0, sizeof(zk_tab) * nb);
      memcpy(g->fx + (size_t)j * n1, old->fx + (size_t)(j / 2) * n1, sizeof(double) * n1);
      memcpy(g->px + (size_t)j * n1, old->px + (size_t)(j / 2) * n1, n1);
      continue;
    }
    rc = zk_point(c, o, G, (double)j / (J - 1), nb, g->T + (size_t)j * nb, g->fx + (size_t)j * n1, g->px + (size_t)j * n1, err);
  }
  return rc;
}

/* The band's extremes over K in [0, 1]: the grid's, refined by the golden
** section of Part 8b (band_extremum) between the neighbours of the grid's
** best point. */
static int zk_extremes(cellref c, const shw_opts *o, const zk_grid *g, int b, double *fmin_, double *fmax_, char *err)
{
  int j, jlo = 0, jhi = 0, J = g->J, n1 = g->nb + 1, rc;
  double lo = DBL_MAX, hi = -1.0, dk = 1.0 / (J - 1);
  for (j = 0; j < J; j++) {
    double f = g->fx[(size_t)j * n1 + b];
    if (f < lo) { lo = f; jlo = j; }
    if (f > hi) { hi = f; jhi = j; }
  }
  double kx;
  if ((rc = band_extremum(c, o, b + 1, fmax(0.0, (jlo - 1) * dk), fmin(1.0, (jlo + 1) * dk), -1, lo, fmin_, &kx, err)) != SHW_OK)
    return rc;
  return band_extremum(c, o, b + 1, fmax(0.0, (jhi - 1) * dk), fmin(1.0, (jhi + 1) * dk), +1, hi, fmax_, &kx, err);
}

/* The largest change between the last two grids of the Zak sum of a gap
** that grid g (J points, nb bands) shows open, ch[nb + i] the change of
** gap i + 1's sum: those sums must agree too. */
static double zk_gap_change(const zk_grid *g, int J, int nb, const double *ch)
{
  double dmax = 0.0;
  int i, j;
  for (i = 0; i + 1 < nb; i++) {
    double top = -1.0, bot = DBL_MAX;
    for (j = 0; j < J; j++) {
      top = fmax(top, g->fx[(size_t)j * (nb + 1) + i]);
      bot = fmin(bot, g->fx[(size_t)j * (nb + 1) + i + 1]);
    }
    if (bot > top && !zk_joined(J, nb, g->fx, g->px, i)) dmax = fmax(dmax, ch[nb + i]);
  }
  return dmax;
}

/* Z's gap table from its bands' extremes: every absolute gap between bands
** i + 1 and i + 2 (i < nb - 1) with its Zak sum r[i] / pi, change ch[i] and
** the S and A sectors' sums sec[i], sec[nb + i].  SHW_ENUMERIC where the
** Wilson-loop determinant of an open gap vanished (r[i] < 0). */
static int zk_gaps_fill(shw_zak *Z, int nb, const double *r, const double *ch, const double *sec, char *err)
{
  int i;
  for (i = 0; i + 1 < nb; i++) {
    shw_zak_gap *G = &Z->gap[Z->ngaps];
    double lo = Z->band[i].f_max, hi = Z->band[i + 1].f_min;
    if (hi - lo <= SHW_GAP_MIN * (hi + lo)) continue;
    if (r[i] < 0.0) return fail(err, SHW_ENUMERIC, "the Wilson-loop determinant of gap %d vanished", i + 1);
    G->gap = i + 1;
    G->lo = lo;
    G->hi = hi;
    G->zak_sum_over_pi = r[i];
    G->err = ch[i];
    G->sum_S_over_pi = sec[i];  /* quantised or not, the finest grid's: a sector's sum is for cells symmetric in x1 */
    G->sum_A_over_pi = sec[nb + i];
    Z->ngaps++;
  }
  return SHW_OK;
}

/* zk_run: shw_cell_zak and shw_gcell_zak for the cell c (gc: the same
** cell as a general cell, for the geometry), checked by the caller. */
static int zk_run(cellref c, const shw_gcell *gc, const shw_opts *o, int nbands, int kpts, shw_zak **out, char *err)
{
  zk_geo G;
  zk_grid g0, g1;
  shw_zak *Z = NULL;
  int rc, b, q, nb = nbands, J = kpts > 0 ? kpts : ZK_KPTS, conv = 0, level = 0;
  double *w = NULL, *v0, *v1, *r0, *r1, *ch, *lmin, *sec;
  char *p0 = NULL, *p1;
  memset(&G, 0, sizeof G); memset(&g0, 0, sizeof g0); memset(&g1, 0, sizeof g1);
  *out = NULL;
  if ((rc = opts_check(o, err)) != SHW_OK) return rc;
  if (o->basis == SHW_BASIS_EDGE)  /* SHW_BASIS_AUTO is the paper's at a given truncation */
    return fail(err, SHW_EINPUT, "the Zak phases use the paper's basis (SHW_BASIS_PAPER): its modes are short series");
  if (nb < 1 || nb > ZK_BANDS_MAX) return fail(err, SHW_EINPUT, "nbands must be in [1, %d]", ZK_BANDS_MAX);
  if (J < 3 || 2 * J - 1 > ZK_KPTS_MAX) return fail(err, SHW_EINPUT, "kpts must be in [3, %d] (0: %d)", (ZK_KPTS_MAX + 1) / 2, ZK_KPTS);
  if ((rc = zk_geo_init(&G, gc, o->N, (o->Ns < 0 ? o->N : o->Ns) + 1, o->fmax, 1.0, err)) != SHW_OK) return rc;
  w = malloc(sizeof(double) * (size_t)13 * nb);  /* per band, then per group 1..i: v (zak or sum / pi) per grid, Richardson r, change */
  p0 = malloc((size_t)2 * nb);
  Z = calloc(1, sizeof *Z);
  if (Z) { Z->band = calloc((size_t)nb, sizeof(shw_zak_band)); Z->gap = calloc((size_t)nb, sizeof(shw_zak_gap)); }
  if (!w || !p0 || !Z || !Z->band || !Z->gap) { rc = fail(err, SHW_ENOMEM, "out of memory"); goto done; }
  v0 = w; v1 = w + 2 * nb; r0 = w + 4 * nb; r1 = w + 6 * nb; ch = w + 8 * nb; lmin = w + 10 * nb; sec = w + 11 * nb; p1 = p0 + nb;
  if ((rc = zk_grid_fill(c, o, &G, J, nb, NULL, &g0, err)) != SHW_OK) goto done;
  if ((rc = zk_loop(&G, g0.T, J, nb, v0, v0 + nb, sec, lmin, p0, p1, err)) != SHW_OK) goto done;
  while (!conv && 2 * J - 1 <= ZK_KPTS_MAX) {  /* refine until two grids agree (ZK_TOL) */
    double dmax = 0.0;
    if ((rc = zk_grid_fill(c, o, &G, 2 * J - 1, nb, &g0, &g1, err)) != SHW_OK) goto done;
    zk_grid_free(&g0);
    g0 = g1;
    memset(&g1, 0, sizeof g1);
    J = 2 * J - 1;
    level++;
    if ((rc = zk_loop(&G, g0.T, J, nb, v1, v1 + nb, sec, lmin, p0, p1, err)) != SHW_OK) goto done;
    zk_status(J, nb, g0.fx, g0.px, lmin, Z->band);
    for (q = 0; q < 2 * nb; q++) {  /* (Z2) errs by O(dk^2): Richardson, r = v(dk/2) + (v(dk/2) - v(dk)) / 3 */
      double d = zk_sdist(v1[q], v0[q]);
      if (v0[q] < 0.0 || v1[q] < 0.0) { r1[q] = -1.0; ch[q] = 1.0; continue; }  /* a vanished determinant */
      r1[q] = zk_wrap(v1[q] + d / 3.0);
      ch[q] = level > 1 && r0[q] >= 0.0 ? fmin(fabs(d), zk_dist(r1[q], r0[q])) : fabs(d);
    }
    conv = 1;
    for (b = 0; b < nb; b++) {
      if (Z->band[b].status == SHW_ZAK_ISOLATED) dmax = fmax(dmax, ch[b]);
      if (Z->band[b].status == SHW_ZAK_UNRESOLVED) conv = 0;
    }
    dmax = fmax(dmax, zk_gap_change(&g0, J, nb, ch));
    if (dmax >= ZK_TOL) conv = 0;
    memcpy(v0, v1, sizeof(double) * 2 * nb);
    memcpy(r0, r1, sizeof(double) * 2 * nb);
  }
  Z->nbands = nb;
  Z->kpts = J;
  Z->mirror = G.mirror;
  Z->converged = conv;
  for (b = 0; b < nb && rc == SHW_OK; b++) {
    shw_zak_band *B = &Z->band[b];
    B->zak_over_pi = r1[b];
    B->err = ch[b];
    B->parity0 = p0[b];
    B->parity1 = p1[b];
    rc = zk_extremes(c, o, &g0, b, &B->f_min, &B->f_max, err);
  }
  if (rc == SHW_OK) rc = zk_gaps_fill(Z, nb, r1 + nb, ch + nb, sec, err);
done:
  zk_grid_free(&g0); zk_grid_free(&g1); zk_geo_free(&G);
  free(w); free(p0);
  if (rc != SHW_OK) { shw_zak_free(Z); return rc; }
  *out = Z;
  return SHW_OK;
}

int shw_cell_zak(const shw_cell *c, const shw_opts *o, int nbands, int kpts, shw_zak **out, char *err)
{
  shw_gcell gc;
  int rc;
  *out = NULL;
  if ((rc = shw_cell_check(c, err)) != SHW_OK) return rc;
  shw_gcell_from_cell(c, &gc);
  return zk_run(cellref_paper(c), &gc, o, nbands, kpts, out, err);
}

int shw_gcell_zak(const shw_gcell *c, const shw_opts *o, int nbands, int kpts, shw_zak **out, char *err)
{
  int rc;
  *out = NULL;
  if ((rc = shw_gcell_check(c, err)) != SHW_OK) return rc;
  return zk_run(cellref_general(c), c, o, nbands, kpts, out, err);
}

/* ====================================================================== */
/* Part 16b. Interface states between two lattices (issue 25)             */
/* ====================================================================== */
/*
** A plate of cells A for x2 < 0 joined at a cell boundary to a plate of
** cells B for x2 > 0 (the same plate and period).  In a frequency range where
** neither lattice carries a wave (a common gap), a state bound to the joint
** is a field that is a sum of A's Bloch waves decaying towards -x2 on the
** left and of B's decaying towards +x2 on the right, with the displacement
** and the traction continuous at the joint.
**
** The waves at the joint.  A cell S-matrix (M plate modes at the ports
** x2 = -+l/2: Part 14's cb_cell_smat from Part 13's cosine-mode steps, or
** ifc_edge_smat from Part 13b's corner-exact ones, which carry the
** r^(-1/3) corner traction: the same cascade modes, amplitudes referred to
** each step, every mode of both sides formed, even and odd in x1) and its
** Bloch pencil (G) give, in a gap, 2M Bloch waves
** x = (a; b) (amplitudes towards +x2 and -x2 at a port) with lambda = e^{-ikl}
** off the unit circle: M of them with |lambda| < 1 decay towards +x2, M with
** |lambda| > 1 towards -x2 (a lossless gap: no wave has |ln|lambda|| below
** IFC_TAU, and the split is M, M, or the frequency is refused).  B's
** decaying waves span V_B (|lambda| < 1), A's span V_A (|lambda| > 1); each
** is the invariant subspace of the pencil's Schur form reordered so that
** its eigenvalues come first (ifc_swap), an orthonormal basis even where
** eigenvectors cluster (the strongly evanescent waves, lambda ~ 0 or ~ oo).
** At the port, mode m carries u_m = a_m + b_m and u,2_m = -i beta_m (a_m - b_m).
**
** The flux form and the Cayley transform.  For two fields at one real
** frequency J(x, y) = sum_m N_m (conj(u_m) u,2_m - conj(u,2_m) u_m) / (2i)
** (N_m = int phi_m^2) is the same at every cross-section (the step matching
** conserves it exactly at any truncation, Part 13), and it vanishes for two
** waves that both decay towards the same side: V_A and V_B are Lagrangian
** (J = 0 on them, dimension M).  With any fixed scales s_m > 0,
**   p_m = sqrt(N_m s_m) (u_m + i u,2_m / s_m),  q_m = sqrt(N_m s_m) (u_m - i u,2_m / s_m),  (I1)
** |p|^2 - |q|^2 = -4 J(x, x), so on a Lagrangian subspace ||p|| = ||q||: it is
** the graph q = U p of a unitary M x M matrix, U = Q P^-1 from any basis
** (P, Q its p and q rows; P is invertible since p = 0 forces q = 0 and x = 0).
** s_m = sqrt(k_r^2 + (m pi / 2h)^2), k_r = 2 pi fmax / c: O(1) entries for
** the propagating and the strongly evanescent modes alike (a decaying
** evanescent mode of B has u,2 ~ -kappa u, of A +kappa u: U ~ i and -i).
**
** The interface condition.  A state is a field in V_A and in V_B at once:
**   U_A p = U_B p for some p != 0   <=>   W(f) = U_A^H U_B has the eigenvalue 1.   (I2)
** (The matched system [V_A | -V_B] c = 0, 2M x 2M, is the same statement;
** W is unitary, so its eigenphases are the natural way to count.)
**
** Completeness.  With the displacement-to-traction maps u,2 = Lambda u on
** V_B and V_A, Green's identity over the half plates gives
** d(Lambda_B)/d(omega^2) = +int rho |u|^2 / mu > 0 and d(Lambda_A)/d(omega^2) < 0
** (the Weyl m-functions of the two half-lines); (I1) is the Cayley map
** U = (I - i Lambda~)(I + i Lambda~)^-1 (Lambda~ = Lambda / s scaled), whose
** eigenphases -2 atan(Lambda~) fall as Lambda~ rises.  So every eigenphase
** of W falls strictly as f rises, and the states in [f1, f2] are exactly the
** passes of an eigenphase downwards through 0.  Write psi_j in [0, 2 pi) for
** the eigenphases of W^H (rising) and Psi = sum psi_j.  Over a step in which
** arg det W^H rises by D in [0, pi/2) (D the principal value of Psi(f2) -
** Psi(f1) mod 2 pi; a step with D < 0 or D >= pi/2 is halved), each psi_j
** rises by less than pi/2 and
**   n(f1, f2) = (Psi(f1) + D - Psi(f2)) / (2 pi)                                  (I3)
** is the number of eigenphases that wrapped through 2 pi = 0: the number of
** states, an integer by construction (the computed value is checked to be
** one within IFC_INT).  A gap's scan starts from IFC_GRID steps; a step with
** one state is bisected on (I3) until the eigenphase g nearest 0 is the
** passing one at both ends (g < 0, then > 0, rising by at most D), and then
** polished to IFC_RTOL by Illinois' regula falsi on g, each new point kept
** on the side (I3) puts it.  Nothing is missed (every pass is counted),
** nothing is spurious (a count is a pass), and a monotonicity failure (D <
** -IFC_INT) is reported as numerical trouble, not skipped.
**
** The gaps and the error bar.  The common gaps come from the band solver
** (shw_gcell_gaps of both cells, options o); their edges in the segment
** model at truncation M0 are found by bisection on "every Bloch wave of both
** lattices off the unit circle", and the scan runs between them.  Each state
** is found at M0 and at 2 M0 (predicted from the M0 value by the secant of g,
** bracketed, polished; a state next to a gap edge that moves with the
** truncation is followed at its distance from that edge); f is the 2 M0 value
** and err = |f(2 M0) - f(M0)| + IFC_RTOL f (Part 13's steps converge as
** M0^-2: the dimer's states move by 4.3, 1.0 Hz from M0 = 16 to 32 to 64, so
** err bounds the 2 M0 error about 3 times over; with Part 13b's steps,
** M0 = SHW_GRADED_EDGE + n, the gap-1 state moves 0.28 Hz from 16 to 32 and
** 1.1e-4 Hz (7.7e-10 relative) from 32 to 64).  decay_left, decay_right are the least Im k
** of A's and of B's decaying waves at f: the state dies at least that fast.
*/

#define IFC_TAU 1e-9          /* a Bloch wave with |ln |lambda|| below this is on the unit circle: not a gap */
#define IFC_UNITARY 1e-6      /* U^H U = I to this, or the decaying waves are not Lagrangian: numerical trouble */
#define IFC_GRID 8            /* steps of a gap's first scan (halved where (I3) needs it) */
#define IFC_DMAX (0.5 * PI)   /* a scan step moves arg det W by less than this (I3) */
#define IFC_INT 1e-6          /* (I3) is an integer to this; D >= -IFC_INT (monotone) */
#define IFC_RTOL 1e-10        /* relative tolerance of a state's frequency */
#define IFC_ETOL 1e-6         /* relative tolerance of a gap edge in the segment model */
#define IFC_EDGE_STEP 1e-3     /* a gap's model edge is sought in steps of 1e-3 f beyond the band solver's, */
#define IFC_EDGE_STEPS 50      /* ... at most 50 of them (5%) */
#define IFC_PREDICT 4          /* brackets tried around a state's predicted place at 2 M0 */
#define IFC_MAXDEPTH 60       /* halvings of one scan step */
#define IFC_BAND 100          /* internal: a Bloch wave on the unit circle (f outside a common gap) */

/* One lattice at one truncation, with the work of its decaying subspace. */
typedef struct ifc_lat {
  grd_model m;                /* the cosine-mode steps (Part 13), or */
  edg_model e;                /* ... with edge: the corner-exact ones (Part 13b) */
  int edge;
  const grd_seg *port;        /* the flat plate at the ports (m's or e's segment 0) */
  int stride;                 /* plate modes m = stride j (1) */
  double cs;                  /* the plate's shear speed [m/s] */
  double l;
  int n0;                     /* plate modes at a port */
  cx *beta, *A, *B, *C, *Z, *ev;
  cx sigma;                   /* the pencil's shift (cb_pencil): lambda = sigma + 1 / nu */
  int *piv, *sel;
} ifc_lat;

/* Both lattices at one truncation and the work of W. */
typedef struct ifc_ctx {
  ifc_lat a, b;               /* A (left), B (right) */
  int n0;
  double *s;                  /* [n0] the scales of (I1) */
  cx *UA, *UB, *W, *Zw, *ew, *P, *Q;
  int *piv;
  int M0;                     /* the truncation (for messages) */
  int nevals;
} ifc_ctx;

static void ifc_lat_free(ifc_lat *L)
{
  if (L->m.seg) grd_model_free(&L->m);
  if (L->e.seg) edg_model_free(&L->e);
  free(L->beta); free(L->A); free(L->B); free(L->C); free(L->Z); free(L->ev); free(L->piv); free(L->sel);
  memset(L, 0, sizeof *L);
}

/* ifc_lat_new: the segment model of cell c at truncation M0 (M0 >
** SHW_GRADED_EDGE / 2: Part 13b's at M0 - SHW_GRADED_EDGE, for frequencies
** up to fmax) and its work. */
static int ifc_lat_new(const shw_gcell *c, int M0, double fmax, ifc_lat *L, char *err)
{
  int rc, n, mtot;
  size_t nn;
  memset(L, 0, sizeof *L);
  L->edge = M0 > SHW_GRADED_EDGE / 2;
  if (L->edge) {
    shw_stub st[SHW_GCELL_MAXSTUBS];
    shw_plate p;
    if ((rc = shw_gcell_check(c, err)) != SHW_OK || (rc = gcb_plate(c, st, &p, err)) != SHW_OK) return rc;
    if ((rc = edg_model_build_all(&L->e, &p, M0 - SHW_GRADED_EDGE, fmax, 0.0, 1, err)) != SHW_OK) { memset(&L->e, 0, sizeof L->e); return rc; }
    if (L->e.ncs < 2) { ifc_lat_free(L); return fail(err, SHW_EINPUT, "the cell has no step"); }
    L->port = &L->e.seg[0]; L->stride = L->e.stride; L->cs = L->e.cs; mtot = L->e.mtot;
  } else {
    if ((rc = gcb_model(c, M0, 0.0, &L->m, err)) != SHW_OK) { memset(&L->m, 0, sizeof L->m); return rc; }
    L->port = &L->m.seg[0]; L->stride = L->m.stride; L->cs = L->m.cs; mtot = L->m.mtot;
  }
  L->l = c->l;
  L->n0 = L->port->M;
  n = 2 * L->n0;
  nn = (size_t)n * n;
  L->beta = malloc(sizeof(cx) * (size_t)mtot);
  L->A = malloc(sizeof(cx) * nn); L->B = malloc(sizeof(cx) * nn); L->C = malloc(sizeof(cx) * nn); L->Z = malloc(sizeof(cx) * nn);
  L->ev = malloc(sizeof(cx) * (size_t)n);
  L->piv = malloc(sizeof(int) * (size_t)n); L->sel = malloc(sizeof(int) * (size_t)n);
  if (!L->beta || !L->A || !L->B || !L->C || !L->Z || !L->ev || !L->piv || !L->sel) {
    ifc_lat_free(L);
    return fail(err, SHW_ENOMEM, "out of memory");
  }
  return SHW_OK;
}

/* ifc_edge_smat: cb_cell_smat with Part 13b's interfaces: the S-matrix of
** the cell (m: its plate, every mode even and odd) at f, ports x2 = -+l/2,
** from every column of each interface type's blocks (kept = M), the
** segments of the chain m->cseg between them (a thin one is inside its
** interface) and the flat ends; beta [m->mtot] (out).  Lossless. */
static int ifc_edge_smat(edg_model *m, double l, double f, cb_smat *S, cx *beta, char *err)
{
  int s, j, i, ci, rc, ncs = m->ncs, last = m->nseg - 1, n0 = m->seg[0].M, n1;
  double k = 2.0 * PI * f / m->cs;
  const edg_type *t;
  m->kc = cx_make(k, 0.0);
  for (s = 0; s < m->nseg; s++)
    for (j = 0; j < m->seg[s].M; j++) beta[m->seg[s].off + j] = edg_beta(m, k, m->stride * j, m->seg[s].b - m->seg[s].a);
  for (ci = 0; ci + 1 < ncs; ci++) {
    edg_type *ty = &m->type[m->ctype[ci]];
    ty->kept_l = m->seg[ty->segl].M;
    ty->kept_r = m->seg[ty->segr].M;
  }
  for (i = 0; i < m->ntype; i++) {
    edg_type *ty = &m->type[i];
    int Mx = ty->kept_l > ty->kept_r ? ty->kept_l : ty->kept_r;
    size_t nm = ty->comp ? (size_t)m->seg[ty->segm].M * (ty->kept_l + ty->kept_r) + 1 : 0;
    if (edg_type_reserve(ty, (size_t)Mx * Mx + 1, nm) != SHW_OK) return fail(err, SHW_ENOMEM, "out of memory");
    if ((rc = edg_type_freq(m, ty, k, err)) != SHW_OK) return rc;
  }
  t = &m->type[m->ctype[0]];                   /* start: the first interface itself */
  n1 = t->kept_r;
  S->nl = n0;
  S->nr = n1;
  S->R11 = malloc(sizeof(cx) * (size_t)n0 * n0); S->R22 = malloc(sizeof(cx) * (size_t)n1 * n1);
  S->T12 = malloc(sizeof(cx) * (size_t)n0 * n1); S->T21 = malloc(sizeof(cx) * (size_t)n1 * n0);
  if (!S->R11 || !S->R22 || !S->T12 || !S->T21) return fail(err, SHW_ENOMEM, "out of memory");
  grd_copy(n0, n0, 1.0, t->R11, n0, S->R11, n0);
  grd_copy(n0, n1, 1.0, t->T12, n1, S->T12, n1);
  grd_copy(n1, n0, 1.0, t->T21, n0, S->T21, n0);
  grd_copy(n1, n1, 1.0, t->R22, n1, S->R22, n1);
  for (ci = 1; ci + 1 < ncs; ci++) {
    const grd_seg *sg = &m->seg[m->cseg[ci]];
    t = &m->type[m->ctype[ci]];
    cb_propagate(S, beta + sg->off, sg->hi - sg->lo);
    if ((rc = cb_star(S, t->kept_r, t->R11, t->kept_l, t->T12, t->kept_r, t->T21, t->kept_l, t->R22, t->kept_r, err)) != SHW_OK) return rc;
  }
  cb_ends(S, beta + m->seg[0].off, m->seg[0].hi + 0.5 * l, beta + m->seg[last].off, 0.5 * l - m->seg[last].lo);
  return SHW_OK;
}

/* ifc_swap: exchanges the diagonal entries k, k+1 of the upper triangular
** Schur form T [n x n] by one rotation (LAPACK's ztrexc), updating Z so that
** T = Z^H C Z still holds. */
static void ifc_swap(int n, cx *T, cx *Z, int k)
{
  double c;
  cx s, t11 = T[k * n + k], t22 = T[(k + 1) * n + k + 1];
  cb_givens(T[k * n + k + 1], cx_make(t22.re - t11.re, t22.im - t11.im), &c, &s);
  if (k + 2 < n) cb_rot_rows(n, T, k, k + 2, c, s);
  if (k > 0) cb_rot_cols(n, T, k, k - 1, c, s);
  T[k * n + k] = t22;
  T[(k + 1) * n + k + 1] = t11;
  cb_rot_cols(n, Z, k, n - 1, c, s);
}

/* ifc_cayley: U [n0 x n0] = Q P^-1 of (I1) from the basis Z(:, 0..n0-1) of
** lattice L's decaying subspace (row i of Z: a_i, row n0 + i: b_i).  P, Q,
** piv are work.  SHW_OK, or SHW_ENUMERIC (P singular, U not unitary). */
static int ifc_cayley(const ifc_lat *L, const double *s, cx *U, cx *P, cx *Q, int *piv, double f, char *err)
{
  int n0 = L->n0, n = 2 * n0, i, j, k;
  double H = L->port->b - L->port->a, dev = 0.0;
  for (i = 0; i < n0; i++) {
    cx beta = L->beta[L->port->off + i];
    double wgt = sqrt(grd_norm(L->stride * i, H) * s[i]);
    for (j = 0; j < n0; j++) {
      cx a = L->Z[i * n + j], b = L->Z[(n0 + i) * n + j];
      cx u = cx_add(a, b), t = cx_scale(cx_mul(beta, cx_make(a.re - b.re, a.im - b.im)), 1.0 / s[i]);  /* i u,2 / s = beta (a - b) / s */
      P[j * n0 + i] = cx_scale(cx_add(u, t), wgt);                                     /* (I1), transposed */
      Q[j * n0 + i] = cx_scale(cx_make(u.re - t.re, u.im - t.im), wgt);
    }
  }
  if (clu_factor(n0, P, piv, NULL) != 0) return fail(err, SHW_ENUMERIC, "singular Cayley transform at f = %.10g Hz", f);
  clu_solve(n0, n0, P, piv, Q);                 /* P^T U^T = Q^T */
  for (i = 0; i < n0; i++)
    for (j = 0; j < n0; j++) U[i * n0 + j] = Q[j * n0 + i];
  for (i = 0; i < n0; i++)                      /* U^H U = I */
    for (j = 0; j < n0; j++) {
      cx g = cx_make(i == j ? -1.0 : 0.0, 0.0);
      for (k = 0; k < n0; k++) g = cx_add(g, cx_mul(cx_conj(U[k * n0 + i]), U[k * n0 + j]));
      dev = fmax(dev, cx_abs1(g));
    }
  if (!(dev <= IFC_UNITARY))
    return fail(err, SHW_ENUMERIC, "the decaying Bloch waves at f = %.10g Hz are not isotropic for the flux (|U^H U - I| = %.2g)", f, dev);
  return SHW_OK;
}

/* ifc_side: U [n0 x n0] (I1) of lattice L's Bloch waves at f that decay
** towards +x2 (dir > 0: |lambda| < 1) or -x2 (dir < 0), and *decay the least
** Im k of them [1/m].  Returns SHW_OK, IFC_BAND (a wave within IFC_TAU of
** the unit circle), or SHW_ENUMERIC (not n0 waves each way, U not unitary). */
static int ifc_side(ifc_ctx *x, ifc_lat *L, double f, int dir, cx *U, double *decay, char *err)
{
  int n0 = L->n0, n = 2 * n0, j, k, p = 0, cnt = 0, rc;
  double dmin = HUGE_VAL;
  cx sigma = cx_make(0.0, 0.0);
  cb_smat S;
  memset(&S, 0, sizeof S);
  rc = L->edge ? ifc_edge_smat(&L->e, L->l, f, &S, L->beta, err) : cb_cell_smat(&L->m, L->l, f, &S, L->beta, err);
  if (rc == SHW_OK) rc = cb_pencil(&S, n0, f, L->A, L->B, L->C, L->piv, &sigma, err);
  L->sigma = sigma;
  cb_smat_free(&S);
  if (rc == SHW_OK) rc = cb_eig(n, L->C, L->ev, L->Z, err);    /* C <- its Schur form T */
  if (rc != SHW_OK) return rc;
  x->nevals++;
  for (j = 0; j < n; j++) {
    cx nu = L->C[j * n + j];
    double d = HUGE_VAL;                        /* -ln |lambda|, lambda = sigma + 1 / nu (nu = 0: lambda = oo) */
    if (nu.re != 0.0 || nu.im != 0.0) {
      cx lam = cx_add(sigma, cx_div(cx_make(1.0, 0.0), nu));
      d = -log(hypot(lam.re, lam.im));
    } else d = -HUGE_VAL;
    if (!(fabs(d) >= IFC_TAU)) return IFC_BAND;
    L->sel[j] = dir > 0 ? d > 0.0 : d < 0.0;
    if (L->sel[j]) { cnt++; dmin = fmin(dmin, fabs(d)); }
  }
  if (cnt != n0) return fail(err, SHW_ENUMERIC, "%d of the %d Bloch waves at f = %.10g Hz decay each way (expected %d)", cnt, n, f, n0);
  for (j = 0; j < n; j++)                       /* the selected eigenvalues first */
    if (L->sel[j]) {
      for (k = j; k > p; k--) { ifc_swap(n, L->C, L->Z, k - 1); L->sel[k - 1] = 1; L->sel[k] = 0; }
      p++;
    }
  *decay = dmin / L->l;
  return ifc_cayley(L, x->s, U, x->P, x->Q, x->piv, f, err);
}

/* ifc_eval: at f, Psi = sum of the eigenphases psi_j in [0, 2 pi) of W^H
** (I3), *near the signed eigenphase of W^H nearest 0 (in (-pi, pi]), and
** the decay rates of A (to the left) and B (to the right).  Returns SHW_OK,
** IFC_BAND or an error. */
static int ifc_eval(ifc_ctx *x, double f, double *Psi, double *near, double *dA, double *dB, char *err)
{
  int n0 = x->n0, i, j, k, rc;
  double sum = 0.0, best = HUGE_VAL, da, db;
  if ((rc = ifc_side(x, &x->a, f, -1, x->UA, &da, err)) != SHW_OK) return rc;
  if ((rc = ifc_side(x, &x->b, f, +1, x->UB, &db, err)) != SHW_OK) return rc;
  for (i = 0; i < n0; i++)                      /* W = U_A^H U_B (I2) */
    for (j = 0; j < n0; j++) {
      cx g = cx_make(0.0, 0.0);
      for (k = 0; k < n0; k++) g = cx_add(g, cx_mul(cx_conj(x->UA[k * n0 + i]), x->UB[k * n0 + j]));
      x->W[i * n0 + j] = g;
    }
  if ((rc = cb_eig(n0, x->W, x->ew, x->Zw, err)) != SHW_OK) return rc;
  for (j = 0; j < n0; j++) {
    double th = -atan2(x->ew[j].im, x->ew[j].re);   /* an eigenphase of W^H, in [-pi, pi] */
    if (fabs(th) < fabs(best)) best = th;
    sum += th < 0.0 ? th + 2.0 * PI : th;
  }
  *Psi = sum;
  if (near) *near = best;
  if (dA) *dA = da;
  if (dB) *dB = db;
  return SHW_OK;
}

/* (I3) over a step from Psi1 to Psi2: *D its rise (principal value) and the
** number of states; -1 when the step must be halved (D outside [-IFC_INT,
** IFC_DMAX)), -2 when (I3) is not an integer. */
static int ifc_count(double Psi1, double Psi2, double *D)
{
  double d = Psi2 - Psi1, c;
  d -= 2.0 * PI * floor(d / (2.0 * PI) + 0.5);
  *D = d;
  if (!(d >= -IFC_INT && d < IFC_DMAX)) return -1;
  c = (Psi1 + d - Psi2) / (2.0 * PI);
  if (fabs(c - floor(c + 0.5)) > IFC_INT) return -2;
  return (int)floor(c + 0.5);
}

static void ifc_ctx_free(ifc_ctx *x)
{
  ifc_lat_free(&x->a); ifc_lat_free(&x->b);
  free(x->s); free(x->UA); free(x->UB); free(x->W); free(x->Zw); free(x->ew); free(x->P); free(x->Q); free(x->piv);
  memset(x, 0, sizeof *x);
}

/* ifc_ctx_new: both lattices at truncation M0, the scales s_m of (I1) with
** k_r = 2 pi fref / c. */
static int ifc_ctx_new(const shw_gcell *A, const shw_gcell *B, int M0, double fref, ifc_ctx *x, char *err)
{
  int rc, i, n0;
  size_t nn;
  double kr, H;
  memset(x, 0, sizeof *x);
  if ((rc = ifc_lat_new(A, M0, fref, &x->a, err)) != SHW_OK) return rc;
  if ((rc = ifc_lat_new(B, M0, fref, &x->b, err)) != SHW_OK) { ifc_ctx_free(x); return rc; }
  if (x->a.n0 != x->b.n0 || x->a.stride != x->b.stride) { ifc_ctx_free(x); return fail(err, SHW_EINPUT, "the two cells' plates differ"); }
  n0 = x->n0 = x->a.n0;
  x->M0 = x->a.edge ? M0 - SHW_GRADED_EDGE : M0;
  nn = (size_t)n0 * n0;
  x->s = malloc(sizeof(double) * (size_t)n0);
  x->UA = malloc(sizeof(cx) * nn); x->UB = malloc(sizeof(cx) * nn); x->W = malloc(sizeof(cx) * nn); x->Zw = malloc(sizeof(cx) * nn);
  x->P = malloc(sizeof(cx) * nn); x->Q = malloc(sizeof(cx) * nn); x->ew = malloc(sizeof(cx) * (size_t)n0);
  x->piv = malloc(sizeof(int) * (size_t)n0);
  if (!x->s || !x->UA || !x->UB || !x->W || !x->Zw || !x->P || !x->Q || !x->ew || !x->piv) { ifc_ctx_free(x); return fail(err, SHW_ENOMEM, "out of memory"); }
  kr = 2.0 * PI * fref / x->a.cs;
  H = x->a.port->b - x->a.port->a;
  for (i = 0; i < n0; i++) { double al = x->a.stride * i * PI / H; x->s[i] = sqrt(kr * kr + al * al); }
  return SHW_OK;
}

/* The states found so far. */
typedef struct ifc_roots { double *f; int n, cap; } ifc_roots;

static int ifc_push(ifc_roots *r, double f, char *err)
{
  if (r->n == r->cap) {
    int cap = r->cap ? 2 * r->cap : 16;
    double *p = realloc(r->f, sizeof(double) * (size_t)cap);
    if (!p) return fail(err, SHW_ENOMEM, "out of memory");
    r->f = p; r->cap = cap;
  }
  r->f[r->n++] = f;
  return SHW_OK;
}

/* One end of a step: f, Psi of (I3), the signed eigenphase nearest 0. */
typedef struct ifc_pt { double f, Psi, g; } ifc_pt;

static int ifc_at(ifc_ctx *x, double f, ifc_pt *p, char *err)
{
  p->f = f;
  return ifc_eval(x, f, &p->Psi, &p->g, NULL, NULL, err);
}

/* ifc_polish: the one state of a step (p, q) (one pass by (I3), g(p) < 0 <
** g(q)) to IFC_RTOL: Illinois' regula falsi on the rising eigenphase g
** nearest 0, each new point placed by (I3) (one pass in [a, m] or none), not
** by the sign of g; a g whose sign disagrees with the count (another
** eigenphase nearer 0) makes that step a bisection. */
static int ifc_polish(ifc_ctx *x, ifc_pt p, ifc_pt q, double *root, char *err)
{
  int side = 0, it, rc, n;
  double ga = p.g, gb = q.g, c, D;
  for (it = 0; it < 200 && q.f - p.f > IFC_RTOL * q.f; it++) {
    ifc_pt m;
    c = ga < 0.0 && gb > 0.0 ? (p.f * gb - q.f * ga) / (gb - ga) : 0.5 * (p.f + q.f);
    if (!(c > p.f && c < q.f)) c = 0.5 * (p.f + q.f);
    if ((rc = ifc_at(x, c, &m, err)) != SHW_OK) return rc == IFC_BAND ? fail(err, SHW_ENUMERIC, "a band inside a common gap at f = %.10g Hz", c) : rc;
    if ((n = ifc_count(p.Psi, m.Psi, &D)) < 0 || n > 1) return fail(err, SHW_ENUMERIC, "the eigenphase count (I3) is inconsistent near %.10g Hz", c);
    if (n == 1) { q = m; gb = m.g > 0.0 ? m.g : 0.0; if (side > 0) ga *= 0.5; side = 1; }
    else { p = m; ga = m.g < 0.0 ? m.g : 0.0; if (side < 0) gb *= 0.5; side = -1; }
  }
  *root = ga < 0.0 && gb > 0.0 ? (p.f * gb - q.f * ga) / (gb - ga) : 0.5 * (p.f + q.f);
  if (!(*root >= p.f && *root <= q.f)) *root = 0.5 * (p.f + q.f);
  return SHW_OK;
}

/* ifc_scan: every state in the step (p, q] into r: (I3) counts them; a step
** with D out of range or more than one state is halved (depth <= IFC_MAXDEPTH),
** and so is one with one state until g, the eigenphase nearest 0, is the
** passing one at both ends (g(p) < 0 < g(q), g(q) - g(p) <= D); then polished. */
static int ifc_scan(ifc_ctx *x, ifc_pt p, ifc_pt q, int depth, ifc_roots *r, char *err)
{
  double D;
  int n = ifc_count(p.Psi, q.Psi, &D), rc, i;
  ifc_pt m;
  if (n == 0) return SHW_OK;
  if (n == -2) return fail(err, SHW_ENUMERIC, "the eigenphase count (I3) is not an integer in [%.10g, %.10g] Hz", p.f, q.f);
  if (n == 1 && p.g < 0.0 && q.g > 0.0 && q.g - p.g <= D + IFC_INT) {  /* g is the passing eigenphase at both ends */
    double f = 0.5 * (p.f + q.f);
    if ((rc = ifc_polish(x, p, q, &f, err)) != SHW_OK) return rc;
    return ifc_push(r, f, err);
  }
  if (depth >= IFC_MAXDEPTH) {
    if (n < 0) return fail(err, SHW_ENUMERIC, "the eigenphases of W do not fall monotonically near f = %.10g Hz", p.f);
    for (i = 0; i < n; i++)                     /* n states at one frequency (to rounding) */
      if ((rc = ifc_push(r, 0.5 * (p.f + q.f), err)) != SHW_OK) return rc;
    return SHW_OK;
  }
  if ((rc = ifc_at(x, 0.5 * (p.f + q.f), &m, err)) != SHW_OK)
    return rc == IFC_BAND ? fail(err, SHW_ENUMERIC, "a band inside a common gap at f = %.10g Hz", m.f) : rc;
  if ((rc = ifc_scan(x, p, m, depth + 1, r, err)) != SHW_OK) return rc;
  return ifc_scan(x, m, q, depth + 1, r, err);
}

/* ifc_edge: the edge of the models' common gap between fin (inside) and
** fout (outside), by bisection to IFC_ETOL; *edge the last inside point. */
static int ifc_edge(ifc_ctx *x, double fin, double fout, double *edge, char *err)
{
  while (fabs(fout - fin) > IFC_ETOL * fin) {
    ifc_pt m;
    int rc = ifc_at(x, 0.5 * (fin + fout), &m, err);
    if (rc == SHW_OK) fin = m.f;
    else if (rc == IFC_BAND) fout = m.f;
    else return rc;
  }
  *edge = fin;
  return SHW_OK;
}

/* ifc_one_edge: the models' gap edge on side (-1 lower, +1 upper) of the
** inside point fin, near the band solver's edge fo: from fo in steps of
** IFC_EDGE_STEP f outwards while inside (at most IFC_EDGE_STEPS: the band
** solver's edges are that close), or inwards to the first inside point (not
** past fin), then by bisection between the last inside and the first outside
** point. */
static int ifc_one_edge(ifc_ctx *x, double fin, double fo, int side, double *edge, char *err)
{
  int i, rc;
  ifc_pt o;
  if ((rc = ifc_at(x, fo, &o, err)) == IFC_BAND) {
    double fi = fin;
    for (i = 0; i < IFC_EDGE_STEPS; i++) {
      double ft = fo * (1.0 - side * IFC_EDGE_STEP);
      if ((ft - fin) * side <= 0.0) break;     /* past fin: bisect from fin */
      if ((rc = ifc_at(x, ft, &o, err)) == SHW_OK) { fi = ft; break; }
      if (rc != IFC_BAND) return rc;
      fo = ft;
    }
    return ifc_edge(x, fi, fo, edge, err);
  }
  for (i = 0; i < IFC_EDGE_STEPS && rc == SHW_OK; i++) {
    fin = fo;
    fo *= 1.0 + side * IFC_EDGE_STEP;
    rc = ifc_at(x, fo, &o, err);
  }
  if (rc != IFC_BAND)
    return rc == SHW_OK ? fail(err, SHW_ENUMERIC, "the segment model (M0 = %d) has no gap edge within 5%% of the band solver's, %.10g Hz "
                                "(they disagree: raise M0 or N)", x->M0, fo / pow(1.0 + side * IFC_EDGE_STEP, IFC_EDGE_STEPS)) : rc;
  return ifc_edge(x, fin, fo, edge, err);
}

/* ifc_gap_edges: the common gap [*e1, *e2] of the models around the band
** solver's common gap [g1, g2] (ifc_one_edge from g1 and g2); *ok = 0 when
** none of three points inside [g1, g2] is in the models' gap. */
static int ifc_gap_edges(ifc_ctx *x, double g1, double g2, int *ok, double *e1, double *e2, char *err)
{
  static const double at[3] = {0.5, 0.25, 0.75};
  int i, rc = IFC_BAND;
  ifc_pt m;
  *ok = 0;
  for (i = 0; i < 3 && rc == IFC_BAND; i++) rc = ifc_at(x, g1 + at[i] * (g2 - g1), &m, err);
  if (rc == IFC_BAND) return SHW_OK;
  if (rc != SHW_OK || (rc = ifc_one_edge(x, m.f, g1, -1, e1, err)) != SHW_OK || (rc = ifc_one_edge(x, m.f, g2, 1, e2, err)) != SHW_OK)
    return rc;
  *ok = 1;
  return SHW_OK;
}

/* ifc_bracket: the state nearest fc of context x, in a bracket around fc
** (clipped to [lo, hi]) widened by 4 until (I3) counts a state in it: *f,
** and SHW_OK; IFC_BAND if the bracket reaches a band first. */
static int ifc_bracket(ifc_ctx *x, double fc, double lo, double hi, double *f, char *err)
{
  double dl = 1e-5 * fc, best = HUGE_VAL;
  int it, rc = SHW_OK, i;
  ifc_roots r = {NULL, 0, 0};
  for (it = 0; it < 12; it++, dl *= 4.0) {
    ifc_pt p, q;
    if ((rc = ifc_at(x, fmax(fc - dl, lo), &p, err)) != SHW_OK || (rc = ifc_at(x, fmin(fc + dl, hi), &q, err)) != SHW_OK) break;
    if ((rc = ifc_scan(x, p, q, 0, &r, err)) != SHW_OK || r.n > 0) break;
  }
  if (rc == SHW_OK && r.n == 0) rc = fail(err, SHW_ENUMERIC, "the state at %.10g Hz is not found at the doubled truncation", fc);
  for (i = 0; i < r.n; i++)
    if (fabs(r.f[i] - fc) < fabs(best - fc)) best = r.f[i];
  free(r.f);
  *f = best;
  return rc;
}

/* ifc_predict: the state near fc of context x from the eigenphase nearest 0
** at fc and its slope (a secant over 1e-6 fc): a bracket of a quarter of
** the predicted move either side, widened by 4 (at most IFC_PREDICT times), each tried on
** (I3) and polished.  *f = 0 when no bracket holds exactly one state or
** one reaches a band. */
static int ifc_predict(ifc_ctx *x, double fc, double *f, char *err)
{
  ifc_pt c, d, p, q;
  double mv, dl;
  int it, rc;
  *f = 0.0;
  if ((rc = ifc_at(x, fc, &c, err)) != SHW_OK || (rc = ifc_at(x, fc * (1.0 + 1e-6), &d, err)) != SHW_OK)
    return rc == IFC_BAND ? SHW_OK : rc;
  if (!(d.g > c.g)) return SHW_OK;
  mv = -c.g * (d.f - c.f) / (d.g - c.g);
  dl = fmax(0.25 * fabs(mv), 1e-7 * fc);
  for (it = 0; it < IFC_PREDICT; it++, dl *= 4.0) {
    double D;
    if ((rc = ifc_at(x, fc + mv - dl, &p, err)) != SHW_OK || (rc = ifc_at(x, fc + mv + dl, &q, err)) != SHW_OK)
      return rc == IFC_BAND ? SHW_OK : rc;
    if (ifc_count(p.Psi, q.Psi, &D) == 1 && p.g < 0.0 && q.g > 0.0 && q.g - p.g <= D + IFC_INT) return ifc_polish(x, p, q, f, err);
  }
  return SHW_OK;
}

/* ifc_refine: the state f1 of the gap [e1, e2] (truncation M0) at the
** truncation of x (2 M0): predicted from the eigenphase's secant; failing
** that (a state next to an edge that moved with the truncation), the nearer
** edge at 2 M0, f1 moved with it, predicted again, and else the nearest
** state in a bracket around it inside the gap. */
static int ifc_refine(ifc_ctx *x, double f1, double e1, double e2, double *f2, char *err)
{
  double e, fc;
  int rc = ifc_predict(x, f1, f2, err), lower = f1 - e1 < e2 - f1;
  if (rc != SHW_OK || *f2 > 0.0) return rc;
  if ((rc = ifc_one_edge(x, 0.5 * (e1 + e2), lower ? e1 : e2, lower ? -1 : 1, &e, err)) != SHW_OK) return rc;
  fc = lower ? fmax(f1 + (e - e1), e) : fmin(f1 + (e - e2), e);
  if ((rc = ifc_predict(x, fc, f2, err)) != SHW_OK || *f2 > 0.0) return rc;
  return lower ? ifc_bracket(x, fc, e, HUGE_VAL, f2, err) : ifc_bracket(x, fc, 0.0, e, f2, err);
}

/* ifc_gap: the states of the common gap [g1, g2] (band solver) between
** f_lo and f_hi, at truncations M0 (x1) and 2 M0 (x2), appended to *st. */
static int ifc_gap(ifc_ctx *x1, ifc_ctx *x2, double g1, double g2, int gap, double f_lo, double f_hi, shw_istate **st, int *ns,
                   int *cap, char *err)
{
  int ok, rc, i;
  double e1, e2, lo, hi;
  ifc_pt p, q;
  ifc_roots r = {NULL, 0, 0};
  if ((rc = ifc_gap_edges(x1, g1, g2, &ok, &e1, &e2, err)) != SHW_OK || !ok) return rc;
  lo = fmax(e1, f_lo); hi = fmin(e2, f_hi);
  if (!(hi > lo)) return SHW_OK;
  if ((rc = ifc_at(x1, lo, &p, err)) != SHW_OK) goto band;
  for (i = 1; i <= IFC_GRID && rc == SHW_OK; i++, p = q) {
    if ((rc = ifc_at(x1, i == IFC_GRID ? hi : lo + (hi - lo) * i / IFC_GRID, &q, err)) != SHW_OK) goto band;
    rc = ifc_scan(x1, p, q, 0, &r, err);
  }
  for (i = 0; i < r.n && rc == SHW_OK; i++) {
    shw_istate *s;
    double f2 = r.f[i], P, dA = 0.0, dB = 0.0;
    if (*ns == *cap) {
      shw_istate *t = realloc(*st, sizeof(shw_istate) * (size_t)(*cap ? 2 * *cap : 8));
      if (!t) { rc = fail(err, SHW_ENOMEM, "out of memory"); break; }
      *st = t; *cap = *cap ? 2 * *cap : 8;
    }
    s = &(*st)[(*ns)++];
    rc = ifc_refine(x2, r.f[i], e1, e2, &f2, err);
    if (rc == SHW_OK) rc = ifc_eval(x2, f2, &P, NULL, &dA, &dB, err);
    s->err = fabs(f2 - r.f[i]) + IFC_RTOL * f2;   /* M0 against 2 M0 */
    s->f = f2; s->gap = gap; s->gap_lo = e1; s->gap_hi = e2;
    s->decay_left = dA; s->decay_right = dB;
  }
  free(r.f);
  return rc == IFC_BAND ? fail(err, SHW_ENUMERIC, "a band inside the common gap %.10g-%.10g Hz", e1, e2) : rc;
band:
  free(r.f);
  return rc == IFC_BAND ? fail(err, SHW_ENUMERIC, "a band inside the common gap %.10g-%.10g Hz", e1, e2) : rc;
}

/* The common absolute gaps of two gap lists, in ascending order. */
static int ifc_common(const shw_gap *ga, int na, const shw_gap *gb, int nb, shw_gap **out, int *n, char *err)
{
  int i, j;
  *n = 0;
  *out = malloc(sizeof(shw_gap) * (size_t)(na * nb + 1));
  if (!*out) return fail(err, SHW_ENOMEM, "out of memory");
  for (i = 0; i < na; i++)
    for (j = 0; j < nb; j++) {
      double lo = fmax(ga[i].lo, gb[j].lo), hi = fmin(ga[i].hi, gb[j].hi);
      if (hi > lo) { (*out)[*n] = ga[i]; (*out)[*n].lo = lo; (*out)[*n].hi = hi; ++*n; }
    }
  return SHW_OK;
}

int shw_gcell_interface(const shw_gcell *A, const shw_gcell *B, const shw_opts *o, int M0, double fmin, double fmax,
                        shw_istate **states, int *nstates, char *err)
{
  shw_opts oo;
  shw_gap *ga = NULL, *gb = NULL, *gc = NULL;
  int na = 0, nb = 0, nc = 0, i, rc, cap = 0, e0;
  ifc_ctx x1, x2;
  if (!states || !nstates || !A || !B || !o) return fail(err, SHW_EINPUT, "NULL argument");
  *states = NULL; *nstates = 0;
  memset(&x1, 0, sizeof x1); memset(&x2, 0, sizeof x2);
  if ((rc = shw_gcell_check(A, err)) != SHW_OK || (rc = shw_gcell_check(B, err)) != SHW_OK) return rc;
  if (A->l != B->l || A->h != B->h || A->mu != B->mu || A->rho != B->rho)
    return fail(err, SHW_EINPUT, "the two cells must have the same plate and period (l, h, mu, rho)");
  if (M0 == 0) M0 = SHW_IFACE_M0;
  e0 = M0 > SHW_GRADED_EDGE / 2 ? SHW_GRADED_EDGE : 0;   /* the corner-exact steps at truncation M0 - e0 */
  if (M0 - e0 < 1 || 2 * (M0 - e0) > SHW_GRADED_M0MAX)
    return fail(err, SHW_EINPUT, "M0 must be in [1, %d] (0: %d; SHW_GRADED_EDGE + n: corner-exact)", SHW_GRADED_M0MAX / 2, SHW_IFACE_M0);
  if (!(fmin >= 0.0 && fmax > fmin && fmax <= DBL_MAX)) return fail(err, SHW_EINPUT, "need 0 <= fmin < fmax, finite [Hz]");
  oo = *o;
  oo.fmax = fmax;
  rc = shw_gcell_gaps(A, &oo, 0.0, 1.0, SHW_IFACE_KPTS, &ga, &na, err);
  if (rc == SHW_OK) rc = shw_gcell_gaps(B, &oo, 0.0, 1.0, SHW_IFACE_KPTS, &gb, &nb, err);
  if (rc == SHW_OK) rc = ifc_common(ga, na, gb, nb, &gc, &nc, err);
  if (rc == SHW_OK && nc > 0) rc = ifc_ctx_new(A, B, M0, fmax, &x1, err);
  if (rc == SHW_OK && nc > 0) rc = ifc_ctx_new(A, B, 2 * M0 - e0, fmax, &x2, err);
  for (i = 0; i < nc && rc == SHW_OK; i++)
    if (gc[i].lo < fmax && gc[i].hi > fmin) rc = ifc_gap(&x1, &x2, gc[i].lo, gc[i].hi, gc[i].band, fmin, fmax, states, nstates, &cap, err);
  ifc_ctx_free(&x1); ifc_ctx_free(&x2);
  free(ga); free(gb); free(gc);
  if (rc != SHW_OK) { free(*states); *states = NULL; *nstates = 0; }
  return rc;
}

/* ---- The state's field (interface --field) ---------------------------- */
/* At a state, p is W's eigenvector of the eigenvalue nearest 1 (the
** distance |1 - w| says how near f is to a state); on each side the wave is
** x = Z1 y with P y = p (P of (I1), columns from Z1), and one cell moves y by
** the subspace's transfer K = sigma + T11^-1 (T11 its block of the reordered
** Schur form: lambda = sigma + 1 / nu): y_{j+1} = K_B y_j into B,
** y_{j-1} = K_A^-1 y_j = (sigma T11 + I)^-1 T11 y_j into A, each a
** triangular solve (no eigenvector is formed; the waves that decay fastest
** lose only rounding).  At the cell boundaries, in the flat plate,
** u(x1) = sum_m (a_m + b_m) cos(m pi (x1 + h) / 2h). */

/* ifc_wave: y [n0] (out) with P y = p for lattice L's decaying subspace (its
** Schur basis from the last ifc_side); P, piv work. */
static int ifc_wave(const ifc_lat *L, const double *s, const cx *pv, cx *y, cx *P, int *piv, char *err)
{
  int n0 = L->n0, n = 2 * n0, i, j;
  double H = L->port->b - L->port->a;
  for (i = 0; i < n0; i++) {
    cx beta = L->beta[L->port->off + i];
    double wgt = sqrt(grd_norm(L->stride * i, H) * s[i]);
    for (j = 0; j < n0; j++) {
      cx a = L->Z[i * n + j], b = L->Z[(n0 + i) * n + j];
      cx u = cx_add(a, b), t = cx_scale(cx_mul(beta, cx_make(a.re - b.re, a.im - b.im)), 1.0 / s[i]);
      P[i * n0 + j] = cx_scale(cx_add(u, t), wgt);
    }
    y[i] = pv[i];
  }
  if (clu_factor(n0, P, piv, NULL) != 0) return fail(err, SHW_ENUMERIC, "singular Cayley transform");
  clu_solve(n0, 1, P, piv, y);
  return SHW_OK;
}

/* One cell along lattice L's decaying subspace: y <- K y (dir > 0) or
** K^-1 y (dir < 0), K = sigma + T11^-1; t [n0] work. */
static void ifc_cell_step(const ifc_lat *L, int dir, cx *y, cx *t)
{
  int n0 = L->n0, n = 2 * n0, i, j;
  const cx *T = L->C;
  if (dir < 0)                                  /* t = T11 y, then (sigma T11 + I) y = t */
    for (i = 0; i < n0; i++) {
      cx sum = cx_make(0.0, 0.0);
      for (j = i; j < n0; j++) sum = cx_add(sum, cx_mul(T[i * n + j], y[j]));
      t[i] = sum;
    }
  for (i = n0 - 1; i >= 0; i--) {               /* back substitution */
    cx sum = dir < 0 ? t[i] : y[i], d;
    for (j = i + 1; j < n0; j++) {
      cx a = dir < 0 ? cx_mul(L->sigma, T[i * n + j]) : T[i * n + j];
      sum = cx_add(sum, cx_scale(cx_mul(a, t[j]), -1.0));
    }
    d = dir < 0 ? cx_add(cx_mul(L->sigma, T[i * n + i]), cx_make(1.0, 0.0)) : T[i * n + i];
    t[i] = cx_div(sum, d);
  }
  for (i = 0; i < n0; i++) y[i] = dir < 0 ? t[i] : cx_add(cx_mul(L->sigma, y[i]), t[i]);
}

/* u (re, im) at nx1 points across the plate from the amplitudes of L's
** subspace basis times y. */
static void ifc_profile(const ifc_lat *L, const cx *y, int nx1, double h, double *re, double *im)
{
  int n0 = L->n0, n = 2 * n0, i, m, j;
  for (i = 0; i < nx1; i++) { re[i] = 0.0; im[i] = 0.0; }
  for (m = 0; m < n0; m++) {
    cx am = cx_make(0.0, 0.0);
    for (j = 0; j < n0; j++) am = cx_add(am, cx_mul(cx_add(L->Z[m * n + j], L->Z[(n0 + m) * n + j]), y[j]));
    for (i = 0; i < nx1; i++) {
      double x1 = nx1 > 1 ? -h + 2.0 * h * i / (nx1 - 1) : 0.0, c = cos(L->stride * m * PI * (x1 + h) / (2.0 * h));
      re[i] += am.re * c; im[i] += am.im * c;
    }
  }
}

int shw_gcell_interface_field(const shw_gcell *A, const shw_gcell *B, int M0, double f, int ncell, int nx1, double *re, double *im,
                              double *resid, char *err)
{
  ifc_ctx x;
  int rc, j, k, n0, best = 0, side;
  double P, dev = HUGE_VAL, nrm = 0.0;
  cx *v = NULL, *pv = NULL, *y = NULL, *t = NULL;
  if (!re || !im || !resid || ncell < 0 || ncell > SHW_IFACE_CELLMAX || nx1 < 1 || nx1 > SHW_IFACE_NX1MAX)
    return fail(err, SHW_EINPUT, "need 0 <= ncell <= %d, 1 <= nx1 <= %d and the output arrays", SHW_IFACE_CELLMAX, SHW_IFACE_NX1MAX);
  if (!(f > 0.0 && f <= DBL_MAX)) return fail(err, SHW_EINPUT, "f must be a finite frequency > 0 [Hz]");
  if ((rc = shw_gcell_check(A, err)) != SHW_OK || (rc = shw_gcell_check(B, err)) != SHW_OK) return rc;
  if (A->l != B->l || A->h != B->h || A->mu != B->mu || A->rho != B->rho)
    return fail(err, SHW_EINPUT, "the two cells must have the same plate and period (l, h, mu, rho)");
  if (M0 == 0) M0 = 2 * SHW_IFACE_M0;
  j = M0 > SHW_GRADED_EDGE / 2 ? M0 - SHW_GRADED_EDGE : M0;   /* SHW_GRADED_EDGE + n: the corner-exact steps */
  if (j < 1 || j > SHW_GRADED_M0MAX) return fail(err, SHW_EINPUT, "M0 must be in [1, %d] (SHW_GRADED_EDGE + n: corner-exact)", SHW_GRADED_M0MAX);
  if ((rc = ifc_ctx_new(A, B, M0, f, &x, err)) != SHW_OK) return rc;
  n0 = x.n0;
  rc = ifc_eval(&x, f, &P, NULL, NULL, NULL, err);
  if (rc == IFC_BAND) rc = fail(err, SHW_EINPUT, "f = %.10g Hz is not in a common gap of the two cells", f);
  v = malloc(sizeof(cx) * (size_t)n0); pv = malloc(sizeof(cx) * (size_t)n0);
  y = malloc(sizeof(cx) * (size_t)n0); t = malloc(sizeof(cx) * (size_t)n0);
  if (rc == SHW_OK && (!v || !pv || !y || !t)) rc = fail(err, SHW_ENOMEM, "out of memory");
  for (k = 0; rc == SHW_OK && k < n0; k++) {    /* W's eigenvalue nearest 1, and its eigenvector p */
    double d = hypot(x.ew[k].re - 1.0, x.ew[k].im);
    if (d < dev) { dev = d; best = k; }
  }
  if (rc == SHW_OK) { cb_eigvec(n0, x.W, x.Zw, best, v, pv); *resid = dev; }
  for (side = -1; side <= 1 && rc == SHW_OK; side += 2) {  /* A: cells -1, -2, ...; B: 0 (the joint), 1, 2, ... */
    ifc_lat *L = side < 0 ? &x.a : &x.b;
    if ((rc = ifc_wave(L, x.s, pv, y, x.P, x.piv, err)) != SHW_OK) break;
    for (j = 0; j <= ncell; j++) {
      int row = ncell + side * j;
      if (side < 0 && j == 0) { ifc_cell_step(L, -1, y, t); continue; }  /* the joint is B's */
      ifc_profile(L, y, nx1, A->h, re + (size_t)row * nx1, im + (size_t)row * nx1);
      ifc_cell_step(L, side, y, t);
    }
  }
  for (k = 0; rc == SHW_OK && k < nx1; k++) nrm = fmax(nrm, hypot(re[(size_t)ncell * nx1 + k], im[(size_t)ncell * nx1 + k]));
  for (k = 0; rc == SHW_OK && k < (2 * ncell + 1) * nx1; k++) { re[k] /= nrm; im[k] /= nrm; }
  free(v); free(pv); free(y); free(t);
  ifc_ctx_free(&x);
  return rc;
}

/* ###################################################################### */
/* End of Book II (beyond the paper); the library ends here               */
/* ###################################################################### */
#endif /* SHW_PROGRAM_ONLY */

#ifndef SHW_NO_MAIN /* Book III makes the program; -DSHW_NO_MAIN leaves it out */

/* ###################################################################### */
/* Book III. The program: output files and the command line (Parts 17-18) */
/*           as a client of shwave.h                                      */
/* ###################################################################### */

/* ====================================================================== */
/* Part 17. Output files                                                  */
/* ====================================================================== */
/*
** The output path policy (issues 14, 24).  Every output of a command is
** staged before the work and committed together, only when the whole command
** has succeeded.  What a named path gets depends on what it is (plat_kind,
** symbolic links followed):
**   - nothing there, or a regular file that the process may write: staged --
**     written under a temporary name in the file's own directory
**     (PATH.<stamp>-<i>.tmp~, created exclusively) and renamed over the file
**     at the commit.  A symbolic link to a regular file is staged at the file
**     it leads to: the rename replaces that file, never the link;
**   - "-" (or no --out) is standard output, held in an anonymous tmpfile()
**     and copied to stdout at the commit, so that a failing command prints
**     nothing.  A path that is the same file as standard output (/dev/stdout,
**     or the file stdout was redirected to) counts as standard output; at
**     most one output of a command goes there;
**   - a character or block device (/dev/null, /dev/full, a terminal) is
**     written in place, never replaced (renaming over /dev/null as root would
**     replace the device); a FIFO or socket likewise, but only once;
**   - refused before any work: an empty name, a directory, a missing
**     directory, a read-only file, a symbolic link to nothing, standard
**     error (the messages go there), two outputs that are the same file
**     (same device and inode, or the same directory and name) and an output
**     that is an input (--stubs, --overlay, --target);
**   - every write, flush and close is checked (stdout's at the commit); a
**     failure makes the command fail naming the flag, and no staged file is
**     renamed.  A failure of rename() itself after an earlier one succeeded
**     (a file system full between two renames) cannot be undone: the message
**     names the flag whose file was not replaced.
** No directory is ever removed.  A catchable signal (SIGINT, SIGTERM, SIGHUP,
** SIGPIPE) removes the temporary files and ends the program by that signal,
** after the renames if it arrives during them; SIGXFSZ (a file size limit)
** is ignored, so that the write fails and is reported like a full disk.
*/
#include <errno.h>
#include <signal.h>
#include <time.h>
#if SHW_POSIX
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#endif

/* ---------------------------------------------------------------------- */
/* The platform: everything POSIX adds, behind SHW_POSIX (issue 20)       */
/* ---------------------------------------------------------------------- */
/*
** The only non-C99 calls of the program are in the plat_ functions below.
** With SHW_POSIX = 1 (the top of this file) they use:
**   plat_kind      lstat, stat, fstat, access, realpath: what a path is (nothing,
**                  a regular file, a directory, a device, a FIFO or socket, a
**                  link to nothing), whether it is stdout or stderr, whether it
**                  may be written, and the file a symbolic link leads to;
**   plat_same      stat: the same device and inode (for new files: the same
**                  directory and name);
**   plat_create    open(O_CREAT | O_EXCL): a temporary file nobody else has;
**   plat_rename    rename(), which replaces an existing file atomically;
**   plat_stamp     getpid(), for the temporary names;
**   plat_unlink    unlink(), which a signal handler may call;
**   plat_hold_std  fcntl, open, dup2: a closed descriptor 0-2 is held on
**                  /dev/null, so that no output file becomes "stdout".
** The C99 fallback (SHW_POSIX = 0: Windows, or -DSHW_POSIX=0) keeps the
** promise as far as C99 allows: outputs are still staged and renamed whole
** (rename() and remove() are C99); a path is a regular file if fopen opens it
** (refused unless "r+b" opens it too: a directory, a read-only file), one that
** fopen refuses other than with ENOENT is refused (a directory on Windows),
** the null device's name (NUL on Windows, /dev/null elsewhere) is a device,
** anything else a new file; the same file
** means the same name after lexical normalisation (./, //, x/..; on Windows
** \ as / and case folded), so a file named once relatively and once
** absolutely is not caught; creation checks first that nothing is there
** (not atomic); where rename() does not replace a file (Windows), the old one
** is removed first; the stamp comes from time() and clock(); closed descriptors
** are not detected (a closed stdout shows as a write error at the commit
** where the C library reports one); symbolic links and FIFOs are not told
** apart from files.
*/

#define PK_NONE 0     /* nothing there: a new file */
#define PK_FILE 1     /* a regular file */
#define PK_DIR 2      /* a directory */
#define PK_DEVICE 3   /* a character or block device: written in place, any number of times */
#define PK_STREAM 4   /* a FIFO or a socket: written in place, once */
#define PK_DANGLING 5 /* a symbolic link to nothing */

typedef struct pathinfo {
  int kind;     /* PK_ */
  int stdio;    /* 1: the same file as standard output, 2: as standard error, else 0 (never for a device) */
  int writable; /* an existing file this process may write */
  char *real;   /* malloc'ed, or NULL: the regular file a symbolic link leads to */
} pathinfo;

static int stdout_closed = 0; /* standard output was closed when shwave started (SHW_POSIX only) */

#if SHW_POSIX
/* What path is (*pi; pi->real to free).  Returns 0 or an errno value. */
static int plat_kind(const char *path, pathinfo *pi)
{
  struct stat ls, st, sd;
  memset(pi, 0, sizeof *pi);
  if (lstat(path, &ls) != 0) return errno == ENOENT ? 0 : errno;
  if (stat(path, &st) != 0) {
    if (errno == ENOENT && S_ISLNK(ls.st_mode)) pi->kind = PK_DANGLING;
    return pi->kind == PK_DANGLING ? 0 : errno;
  }
  pi->kind = S_ISREG(st.st_mode) ? PK_FILE : S_ISDIR(st.st_mode) ? PK_DIR
             : S_ISCHR(st.st_mode) || S_ISBLK(st.st_mode) ? PK_DEVICE : PK_STREAM;
  if (pi->kind != PK_DEVICE) {
    if (fstat(1, &sd) == 0 && sd.st_dev == st.st_dev && sd.st_ino == st.st_ino) pi->stdio = 1;
    else if (fstat(2, &sd) == 0 && sd.st_dev == st.st_dev && sd.st_ino == st.st_ino) pi->stdio = 2;
  }
  pi->writable = access(path, W_OK) == 0;
  if (S_ISLNK(ls.st_mode) && pi->kind == PK_FILE && !(pi->real = realpath(path, NULL))) return errno ? errno : ENOMEM;
  return 0;
}

/* 1 if the directory of path and that of q are one directory. */
static int plat_same_dir(const char *path, const char *q)
{
  char *d[2];
  const char *p[2];
  struct stat st[2];
  int k, ok = 1;
  p[0] = path; p[1] = q;
  for (k = 0; k < 2; k++) {
    const char *slash = strrchr(p[k], '/');
    size_t n = slash == NULL ? 1 : slash == p[k] ? 1 : (size_t)(slash - p[k]);
    d[k] = malloc(n + 1);
    if (d[k]) { if (slash) memcpy(d[k], p[k], n); else d[k][0] = '.'; d[k][n] = '\0'; }
  }
  for (k = 0; k < 2; k++) ok = ok && d[k] && stat(d[k], &st[k]) == 0;
  free(d[0]); free(d[1]);
  return ok && st[0].st_dev == st[1].st_dev && st[0].st_ino == st[1].st_ino;
}

/* 1 if paths a and b are one file (existing: the same device and inode;
** both new: the same directory and the same name). */
static int plat_same(const char *a, const char *b)
{
  struct stat sa, sb;
  int ea = stat(a, &sa) == 0, eb = stat(b, &sb) == 0;
  const char *ba = strrchr(a, '/'), *bb = strrchr(b, '/');
  if (ea || eb) return ea && eb && sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
  return strcmp(ba ? ba + 1 : a, bb ? bb + 1 : b) == 0 && plat_same_dir(a, b);
}

/* Creates the file tmp, which must not exist, for writing: *f.  Returns 0
** or an errno value (EEXIST: it exists). */
static int plat_create(const char *tmp, FILE **f)
{
  int fd = open(tmp, O_WRONLY | O_CREAT | O_EXCL, 0666), e;
  if (fd < 0) return errno;
  if ((*f = fdopen(fd, "wb")) != NULL) return 0;
  e = errno;
  close(fd);
  unlink(tmp);
  return e ? e : EIO;
}

/* Moves the finished temporary file tmp over target.  Returns 0 or -1. */
static int plat_rename(const char *tmp, const char *target) { return rename(tmp, target); }

static long plat_stamp(void) { return (long)getpid(); }
static void plat_unlink(const char *path) { (void)unlink(path); }

/* Holds each closed standard descriptor (0, 1, 2) open on /dev/null: the
** next file opened would take its number -- a temporary file would become
** "stdout", or messages would land in an output.  stdout_closed records
** that stdout was closed, so that writing to it fails with a message. */
static void plat_hold_std(void)
{
  int fd;
  for (fd = 0; fd < 3; fd++)
    if (fcntl(fd, F_GETFD) == -1 && errno == EBADF) {
      int nfd = open("/dev/null", fd == 0 ? O_RDONLY : O_WRONLY);
      if (fd == 1) stdout_closed = 1;
      if (nfd >= 0 && nfd != fd) { dup2(nfd, fd); close(nfd); }
    }
}
#else /* the C99 fallback */
#ifdef _WIN32
#define PLAT_NULLDEV "nul"
#define PLAT_FOLD 1 /* file names ignore case, and \ separates like / */
#else
#define PLAT_NULLDEV "/dev/null"
#define PLAT_FOLD 0
#endif

/* path lexically normalised into out (n bytes): separators '/', "." and
** empty components dropped, "x/.." folded; case folded where names ignore it. */
static void plat_norm(const char *path, char *out, size_t n)
{
  size_t o = 0, k;
  int abs = path[0] == '/' || (PLAT_FOLD && path[0] == '\\');
  if (abs && n > 1) out[o++] = '/';
  while (*path) {
    const char *c = path;
    size_t len;
    while (*c && *c != '/' && !(PLAT_FOLD && *c == '\\')) c++;
    len = (size_t)(c - path);
    if (len == 2 && path[0] == '.' && path[1] == '.' && o > (size_t)abs &&
        !(o - abs >= 2 && out[o - 1] == '.' && out[o - 2] == '.' && (o - abs == 2 || out[o - 3] == '/'))) {
      while (o > (size_t)abs && out[o - 1] != '/') o--;  /* x/.. : back over x */
      if (o > (size_t)abs) o--;
    } else if (len > 0 && !(len == 1 && path[0] == '.')) {
      if (o > (size_t)abs && o + 1 < n) out[o++] = '/';
      for (k = 0; k < len && o + 1 < n; k++) {
        char ch = path[k];
        out[o++] = PLAT_FOLD && ch >= 'A' && ch <= 'Z' ? (char)(ch - 'A' + 'a') : ch;
      }
    }
    path = *c ? c + 1 : c;
  }
  out[o < n ? o : n - 1] = '\0';
}

static int plat_kind(const char *path, pathinfo *pi)
{
  char nd[32];
  FILE *f;
  memset(pi, 0, sizeof *pi);
  plat_norm(path, nd, sizeof nd);
  if (strcmp(nd, PLAT_NULLDEV) == 0) { pi->kind = PK_DEVICE; return 0; }
  errno = 0;
  if (!(f = fopen(path, "rb"))) return errno == ENOENT || errno == 0 ? 0 : errno;  /* Windows: EACCES for a directory */
  fclose(f);
  pi->kind = PK_FILE;
  errno = 0;
  if (!(f = fopen(path, "r+b"))) return errno ? errno : EACCES;  /* a directory elsewhere: EISDIR */
  pi->writable = 1;
  fclose(f);
  return 0;
}

static int plat_same(const char *a, const char *b)
{
  char *na = malloc(strlen(a) + 2), *nb = malloc(strlen(b) + 2);
  int same = na && nb;
  if (same) {
    plat_norm(a, na, strlen(a) + 2);
    plat_norm(b, nb, strlen(b) + 2);
    same = strcmp(na, nb) == 0;
  }
  free(na); free(nb);
  return same;
}

static int plat_create(const char *tmp, FILE **f)
{
  if ((*f = fopen(tmp, "rb")) != NULL) { fclose(*f); *f = NULL; return EEXIST; }
  if ((*f = fopen(tmp, "wb")) != NULL) return 0;
  return errno ? errno : EINVAL;
}

/* C99 leaves rename() over an existing file to the platform, and Windows
** refuses it: the old file is then removed first (not atomic: a failure in
** between leaves the new data in tmp, which the message names). */
static int plat_rename(const char *tmp, const char *target)
{
  FILE *f;
  if (rename(tmp, target) == 0) return 0;
  if (!(f = fopen(target, "rb"))) return -1;
  fclose(f);
  return remove(target) == 0 ? rename(tmp, target) : -1;
}

static long plat_stamp(void) { return (long)(((unsigned long)time(NULL) ^ ((unsigned long)clock() << 12)) % 1000000UL); }
static void plat_unlink(const char *path) { (void)remove(path); }
static void plat_hold_std(void) {}
#endif /* SHW_POSIX */

/* ---------------------------------------------------------------------- */
/* Staging and committing the outputs                                     */
/* ---------------------------------------------------------------------- */

typedef struct outfile { FILE *f; } outfile;

#define MAXPENDING 32    /* outputs of one command: --out, --svg, ... and up to 12 --vtk-series files */
#define OUT_PATHMAX 4000 /* longest output path accepted (PATH_MAX is 4096 on Linux) */
static struct {
  FILE *f;
  char *path;       /* the name as given (NULL: standard output) */
  char *target;     /* the file written (staged or in place): path, or the file its link leads to */
  char *tmp;        /* the temporary file (NULL: stdout, or written in place) */
  const char *flag;
  int kind;         /* PK_ of target when staged */
  int done, reserved, handed;
} pending[MAXPENDING];
static int npending = 0;
static char *volatile tmp_live[MAXPENDING]; /* the temporary files a signal handler removes */
static volatile sig_atomic_t in_commit = 0, sig_deferred = 0;

/* Frees what out_stage allocated for pending[i] (not yet counted). */
static void out_unstage(int i)
{
  free(pending[i].path);
  if (pending[i].target != pending[i].path) free(pending[i].target);
  free(pending[i].tmp);
  pending[i].path = pending[i].target = pending[i].tmp = NULL;
}

/* out_stage for standard output, as pending[i] (set up by out_stage): a
** temporary file, copied to stdout at the commit.  Refused if another
** output goes to standard output.  Returns i or a negative status. */
static int out_stage_stdout(int i, const char *flag, char *err)
{
  int j;
  out_unstage(i);
  if (stdout_closed) return -fail(err, SHW_EINPUT, "%s: standard output is closed", flag);
  for (j = 0; j < npending; j++)
    if (pending[j].path == NULL) {
      if (strcmp(pending[j].flag, "stdout") == 0)
        return -fail(err, SHW_EINPUT, "%s: standard output receives this command's own summary line: give %s a file", flag, flag);
      if (strcmp(pending[j].flag, flag) == 0) return -fail(err, SHW_EINPUT, "%s: standard output is written twice", flag);
      if (pending[j].reserved == 2)
        return -fail(err, SHW_EINPUT, "%s: standard output already receives the CSV (no --out given): give %s a file", flag, flag);
      return -fail(err, SHW_EINPUT, "%s and %s both write to standard output: give one of them a file", pending[j].flag, flag);
    }
  pending[i].f = tmpfile();
  if (!pending[i].f) return -fail(err, SHW_EINPUT, "%s: cannot create a temporary file for standard output", flag);
  npending++;
  return i;
}

/* Stages one output: path (NULL or "-": stdout) for `flag`, by the policy
** above.  reserved: 1 staged by outputs_reserve() ahead of the command, 2
** the implicit stdout of a command without --out.  Returns the index in
** pending[] (>= 0) or a negative status with err set. */
static int out_stage(const char *path, const char *flag, int reserved, char *err)
{
  int i = npending, j, e, t;
  size_t n;
  pathinfo pi;
  if (npending == MAXPENDING) return -fail(err, SHW_EINPUT, "%s: too many output files", flag);
  memset(&pending[i], 0, sizeof pending[i]);
  pending[i].flag = flag;
  pending[i].reserved = reserved;
  if (path == NULL || strcmp(path, "-") == 0) return out_stage_stdout(i, flag, err);
  n = strlen(path);
  if (n == 0) return -fail(err, SHW_EINPUT, "%s: empty file name", flag);
  if (n > OUT_PATHMAX) return -fail(err, SHW_EINPUT, "%s: a file name longer than %d characters", flag, OUT_PATHMAX);
  if (path[n - 1] == '/') return -fail(err, SHW_EINPUT, "%s: '%.200s' names a directory, not a file", flag, path);
  if ((e = plat_kind(path, &pi)) != 0) return -fail(err, SHW_EINPUT, "%s: cannot write '%.200s': %s", flag, path, strerror(e));
  if (pi.stdio == 1) { free(pi.real); return out_stage_stdout(i, flag, err); }
  if (pi.stdio == 2 || pi.kind == PK_DIR || pi.kind == PK_DANGLING || (pi.kind == PK_FILE && !pi.writable)) {
    free(pi.real);
    return -fail(err, SHW_EINPUT, "%s: '%.200s' %s", flag, path,
                 pi.stdio == 2 ? "is standard error, where the messages go" : pi.kind == PK_DIR ? "is a directory"
                 : pi.kind == PK_DANGLING ? "is a symbolic link to a missing file (it is not replaced)"
                 : "is read-only (it is not replaced)");
  }
  pending[i].kind = pi.kind;
  pending[i].path = malloc(n + 1);
  if (pending[i].path) memcpy(pending[i].path, path, n + 1);
  pending[i].target = pi.real ? pi.real : pending[i].path;
  if (pending[i].target && pi.kind != PK_DEVICE)
    for (j = 0; j < npending; j++)
      if (pending[j].target && pending[j].kind != PK_DEVICE && plat_same(pending[j].target, pending[i].target)) {
        int same = strcmp(pending[j].flag, flag) == 0;
        out_unstage(i);
        if (same) return -fail(err, SHW_EINPUT, "%s: '%.200s' is written twice", flag, path);
        return -fail(err, SHW_EINPUT, "%s and %s name the same file '%.200s' (give each output its own file)", pending[j].flag, flag,
                     path);
      }
  if (pending[i].target && (pi.kind == PK_DEVICE || pi.kind == PK_STREAM)) {  /* in place: nothing to rename */
    if (!(pending[i].f = fopen(path, "wb"))) {
      e = errno;
      out_unstage(i);
      return -fail(err, SHW_EINPUT, "%s: cannot write '%.200s': %s", flag, path, strerror(e));
    }
    npending++;
    return i;
  }
  pending[i].tmp = pending[i].target ? malloc(strlen(pending[i].target) + 48) : NULL;
  if (!pending[i].tmp) { out_unstage(i); return -fail(err, SHW_ENOMEM, "out of memory"); }
  for (t = 0, e = EEXIST; t < 100 && e == EEXIST; t++) {  /* a free name: another shwave may stage the same file */
    sprintf(pending[i].tmp, "%s.%ld-%d.tmp~", pending[i].target, plat_stamp(), i + MAXPENDING * t);
    e = plat_create(pending[i].tmp, &pending[i].f);
  }
  if (e != 0) {
    out_unstage(i);
    return -fail(err, SHW_EINPUT, "%s: cannot write '%.200s': %s", flag, path, strerror(e));
  }
  tmp_live[i] = pending[i].tmp;
  npending++;
  return i;
}

/* 1 if the existing file at path (an input) is output i's file. */
static int out_is_input(int i, const char *path)
{
  return pending[i].target && pending[i].kind != PK_DEVICE && plat_same(pending[i].target, path);
}

/* Opens path (NULL or "-": stdout) for writing as the output of `flag`: the
** file outputs_reserve() staged for it, else a newly staged one.  Returns
** SHW_OK or a status with a message naming `flag`. */
static int out_open(outfile *o, const char *path, const char *flag, char *err)
{
  int i;
  o->f = NULL;
  for (i = 0; i < npending; i++)
    if (pending[i].reserved && !pending[i].handed && strcmp(pending[i].flag, flag) == 0 &&
        (pending[i].path == NULL || (path && strcmp(pending[i].path, path) == 0))) {
      pending[i].handed = 1;
      o->f = pending[i].f;
      return SHW_OK;
    }
  i = out_stage(path, flag, 0, err);
  if (i < 0) return -i;
  pending[i].handed = 1;
  o->f = pending[i].f;
  return SHW_OK;
}

/* Finishes writing one output: checks its writes, flushes and closes it
** (stdout's temporary file stays open for the commit; the rename waits for
** outputs_commit). */
static int out_close(outfile *o, const char *flag, char *err)
{
  int i, bad = 0, e = 0;
  if (!o->f) return SHW_OK;
  for (i = 0; i < npending; i++)
    if (pending[i].f == o->f) break;
  if (i == npending) { o->f = NULL; return fail(err, SHW_EINPUT, "%s: write error", flag); }
  if (fflush(o->f) != 0 || ferror(o->f)) { bad = 1; e = errno; }
  if (pending[i].path) {
    if (fclose(o->f) != 0 && !bad) { bad = 1; e = errno; }
    pending[i].f = NULL;
  }
  pending[i].done = 1;
  o->f = NULL;
  if (!bad) return SHW_OK;
  if (!pending[i].path) return fail(err, SHW_EINPUT, "%s: write error on standard output's temporary file", flag);
  return fail(err, SHW_EINPUT, "%s: write error on '%.200s': %s", flag, pending[i].path, e ? strerror(e) : "error");
}

/* Moves every pending output into place (ok: the command succeeded) or
** removes every temporary file.  Standard output is copied first (it is the
** one most likely to fail: a full disk, a closed pipe); nothing is renamed
** unless every output was finished and stdout was written whole.  Returns
** SHW_OK or a status with a message naming the flag. */
static int outputs_commit(int ok, char *err)
{
  int i, rc = SHW_OK;
  for (i = 0; i < npending && ok; i++)
    if (!pending[i].done && pending[i].path) {  /* a named output the command never wrote */
      rc = fail(err, SHW_EINPUT, "%s: this command writes nothing into '%.200s' with these flags", pending[i].flag,
                pending[i].path);
      ok = 0;
    }
  for (i = 0; i < npending && ok; i++) {
    char buf[8192];
    size_t n;
    if (pending[i].path || !pending[i].done) continue;
    rewind(pending[i].f);
    while ((n = fread(buf, 1, sizeof buf, pending[i].f)) > 0)
      if (fwrite(buf, 1, n, stdout) != n) break;
    if (ferror(pending[i].f) || fflush(stdout) != 0 || ferror(stdout)) {
      rc = fail(err, SHW_EINPUT, "%s: write error on standard output: %s", pending[i].flag, strerror(errno));
      ok = 0;
    }
  }
  in_commit = 1;  /* a signal now waits for the renames (all or nothing) */
  for (i = 0; i < npending; i++) {
    if (pending[i].f) { fclose(pending[i].f); pending[i].f = NULL; }
    if (pending[i].tmp) {
      if (ok && plat_rename(pending[i].tmp, pending[i].target) != 0) {
        rc = fail(err, SHW_EINPUT, "%s: cannot write '%.200s': %s", pending[i].flag, pending[i].path, strerror(errno));
        ok = 0;
      }
      if (!ok) remove(pending[i].tmp);  /* the temporary file only: never path, never a directory */
      tmp_live[i] = NULL;
    }
    out_unstage(i);
  }
  npending = 0;
  in_commit = 0;
  if (sig_deferred) { signal(sig_deferred, SIG_DFL); raise(sig_deferred); }
  return rc;
}

/* The handler of the catchable signals: removes the temporary files, then
** ends the program by the same signal (during the commit's renames: after
** them).  unlink is async-signal-safe in POSIX; the C99 fallback's remove()
** is the best C99 offers. */
static void on_signal(int sig)
{
  int i;
  if (in_commit) { sig_deferred = sig; signal(sig, on_signal); return; }
  for (i = 0; i < MAXPENDING; i++)
    if (tmp_live[i]) plat_unlink(tmp_live[i]);
  signal(sig, SIG_DFL);
  raise(sig);
}

/* Installs on_signal for SIGINT, SIGTERM, SIGHUP and SIGPIPE where defined
** (a signal the caller ignores, as under nohup, stays ignored; SIGPIPE keeps
** its silent exit), and ignores SIGXFSZ: past a file size limit the write
** fails (EFBIG) and is reported like any write error. */
static void signals_catch(void)
{
  static const int sigs[] = {
    SIGINT, SIGTERM,
#ifdef SIGHUP
    SIGHUP,
#endif
#ifdef SIGPIPE
    SIGPIPE,
#endif
  };
  size_t k;
  for (k = 0; k < sizeof sigs / sizeof sigs[0]; k++)
    if (signal(sigs[k], SIG_IGN) != SIG_IGN) signal(sigs[k], on_signal);
#ifdef SIGXFSZ
  signal(SIGXFSZ, SIG_IGN);
#endif
}

/* ---------------------------------------------------------------------- */
/* Messages on standard error: one writer (issue 24)                      */
/* ---------------------------------------------------------------------- */

#define MSG_MAX (2 * SHW_ERRLEN) /* characters of one message before escaping */
#define MSG_LATER 16             /* result lines held for the end of a command (zak: a note per band) */
static char msg_held[MSG_LATER][MSG_MAX];
static int msg_nheld = 0;

/* The formatted line into out (4 MSG_MAX + 2 bytes) with every control
** character written as \xHH -- a newline or an escape sequence echoed from
** a value can neither split a message nor drive the terminal -- and one
** newline at the end. */
static void msg_format(char *out, const char *fmt, va_list ap)
{
  char buf[MSG_MAX];
  const unsigned char *p;
  size_t o = 0;
  vsnprintf(buf, sizeof buf, fmt, ap);
  for (p = (const unsigned char *)buf; *p; p++) {
    if (*p < 0x20 || *p == 0x7f) o += (size_t)sprintf(out + o, "\\x%02x", *p);
    else out[o++] = (char)*p;
  }
  out[o++] = '\n';
  out[o] = '\0';
}

/* The one writer of the program's messages: one line on stderr, at once
** (progress, estimates, refusals). */
static void msg(const char *fmt, ...)
{
  char line[4 * MSG_MAX + 2];
  va_list ap;
  va_start(ap, fmt);
  msg_format(line, fmt, ap);
  va_end(ap);
  fputs(line, stderr);
}

/* A line of the result (a residual, a warning about the result): held, and
** written by msg_flush_held() only when the command succeeded and its
** outputs are committed, so that a refused or failed command prints its
** one line alone. */
static void msg_later(const char *fmt, ...)
{
  va_list ap;
  if (msg_nheld == MSG_LATER) return;
  va_start(ap, fmt);
  vsnprintf(msg_held[msg_nheld++], MSG_MAX, fmt, ap);
  va_end(ap);
}

static void msg_flush_held(void)
{
  int i;
  for (i = 0; i < msg_nheld; i++) msg("%s", msg_held[i]);
  msg_nheld = 0;
}

/* ---------------------------------------------------------------------- */
/* SVG pictures: a small plotter with axes, lines, markers and shading    */
/* ---------------------------------------------------------------------- */

/* The key of a plot (issue 20 item 8): its entries, drawn by svg_end where
** no data is -- in the right margin when the picture reserves one (keyw),
** else at the place of the plot area with the fewest occupied cells of a
** coarse grid that the drawing functions mark. */
#define SVG_OCC_NX 64
#define SVG_OCC_NY 48
#define SVG_KEYMAX 16
typedef struct svgkey {
  char shape;         /* 'S' line with a circle, 'A' with a triangle, 'o' a circle alone, '-' a line,
                         'G' a filled swatch, '+' a cross, ' ' text alone */
  char color[16];
  double opacity;     /* of a 'G' swatch: that of the data it labels */
  double width;       /* of a line: that of the data it labels [px] */
  char label[72];
} svgkey;
typedef struct svgstate {
  unsigned char occ[SVG_OCC_NY][SVG_OCC_NX];  /* 1: data drawn in that cell of the plot area */
  int nkey;
  svgkey key[SVG_KEYMAX];
  void (*bar)(double, char *, size_t);        /* a colour bar's colours for t in [0, 1], or NULL */
  double bar_v0, bar_v1;                      /* its values at t = 0 and 1 */
  int bar_ticks;
  char bar_caption[64];
} svgstate;

typedef struct svg {
  FILE *f;
  double W, H;           /* canvas [px] */
  double L, R, T, B;     /* plot area [px] */
  double x0, x1, y0, y1; /* data ranges */
  int panel;             /* 0: a whole picture; i > 0: panel i nested in one */
  double keyw;           /* right margin reserved for the key or a colour bar [px]; 0: none */
  svgstate *st;          /* occupancy and key (NULL if out of memory: the key goes top right) */
} svg;

static double svg_px(const svg *g, double x) { return g->L + (x - g->x0) / (g->x1 - g->x0) * (g->R - g->L); }
static double svg_py(const svg *g, double y) { return g->B - (y - g->y0) / (g->y1 - g->y0) * (g->B - g->T); }

/* Writes text with &, <, > escaped. */
static void svg_puts(FILE *f, const char *s)
{
  for (; *s; s++) {
    if (*s == '&') fputs("&amp;", f);
    else if (*s == '<') fputs("&lt;", f);
    else if (*s == '>') fputs("&gt;", f);
    else fputc(*s, f);
  }
}

static void svg_text(const svg *g, double px, double py, const char *anchor, double size, const char *s)
{
  fprintf(g->f, "<text x=\"%.1f\" y=\"%.1f\" text-anchor=\"%s\" font-size=\"%.0f\">", px, py, anchor, size);
  svg_puts(g->f, s);
  fputs("</text>\n", g->f);
}

/* A tick step of 1, 2 or 5 times a power of ten giving about n ticks. */
static double nice_step(double range, int n)
{
  double raw = range / n, p = pow(10.0, floor(log10(raw))), m = raw / p;
  return (m < 1.5 ? 1.0 : m < 3.5 ? 2.0 : m < 7.5 ? 5.0 : 10.0) * p;
}

/* Starts the plot area [x0, x1] x [y0, y1] with frame, ticks, labels and
** title; data drawn afterwards is clipped.  panel = 0: a whole W x H
** picture; panel = i > 0: the i-th W x H panel, nested at height yoff in a
** picture opened by svg_doc_begin (smaller margins, a title of one line). */
static void svg_begin_panel_key(svg *g, FILE *f, int panel, double yoff, double W, double H, double x0, double x1,
                                double y0, double y1, const char *title, const char *sub, const char *xlabel,
                                const char *ylabel, double keyw)
{
  double t, st;
  char buf[64];
  g->f = f; g->W = W; g->H = H; g->panel = panel; g->keyw = keyw;
  g->st = calloc(1, sizeof *g->st);
  g->L = 72; g->R = W - 24 - keyw; g->T = panel ? 26 : 58; g->B = H - (panel ? 38 : 56);
  g->x0 = x0; g->x1 = x1; g->y0 = y0; g->y1 = y1;
  if (panel)
    fprintf(f, "<svg x=\"0\" y=\"%.0f\" width=\"%.0f\" height=\"%.0f\" viewBox=\"0 0 %.0f %.0f\">\n", yoff, W, H, W, H);
  else
    fprintf(f, "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
               "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%.0f\" height=\"%.0f\" viewBox=\"0 0 %.0f %.0f\" "
               "font-family=\"Helvetica, Arial, sans-serif\">\n",
            W, H, W, H);
  fprintf(f, "<rect width=\"%.0f\" height=\"%.0f\" fill=\"white\"/>\n", W, H);
  fprintf(f, "<defs><clipPath id=\"plot%d\"><rect x=\"%.1f\" y=\"%.1f\" width=\"%.1f\" height=\"%.1f\"/></clipPath></defs>\n",
          panel, g->L, g->T, g->R - g->L, g->B - g->T);
  svg_text(g, 0.5 * (g->L + g->R), panel ? 18 : 22, "middle", panel ? 13 : 16, title);
  if (sub && !panel) svg_text(g, 0.5 * (g->L + g->R), 42, "middle", 12, sub);
  st = nice_step(x1 - x0, 6);
  for (t = ceil(x0 / st - 1e-9) * st; t <= x1 + 1e-9 * st; t += st) {
    double px = svg_px(g, t);
    fprintf(f, "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" stroke=\"#ddd\"/>\n", px, g->T, px, g->B);
    snprintf(buf, sizeof buf, "%g", fabs(t) < 1e-12 * st ? 0.0 : t);
    svg_text(g, px, g->B + 16, "middle", 12, buf);
  }
  st = nice_step(y1 - y0, panel ? 3 : 8);
  for (t = ceil(y0 / st - 1e-9) * st; t <= y1 + 1e-9 * st; t += st) {
    double py = svg_py(g, t);
    fprintf(f, "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" stroke=\"#ddd\"/>\n", g->L, py, g->R, py);
    snprintf(buf, sizeof buf, "%g", fabs(t) < 1e-12 * st ? 0.0 : t);
    svg_text(g, g->L - 6, py + 4, "end", 12, buf);
  }
  svg_text(g, 0.5 * (g->L + g->R), H - (panel ? 6 : 14), "middle", 13, xlabel);
  fprintf(f, "<text x=\"18\" y=\"%.1f\" text-anchor=\"middle\" font-size=\"13\" transform=\"rotate(-90 18 %.1f)\">",
          0.5 * (g->T + g->B), 0.5 * (g->T + g->B));
  svg_puts(f, ylabel);
  fprintf(f, "</text>\n<g clip-path=\"url(#plot%d)\">\n", panel);
}

static void svg_begin_panel(svg *g, FILE *f, int panel, double yoff, double W, double H, double x0, double x1,
                            double y0, double y1, const char *title, const char *sub, const char *xlabel,
                            const char *ylabel)
{
  svg_begin_panel_key(g, f, panel, yoff, W, H, x0, x1, y0, y1, title, sub, xlabel, ylabel, 0.0);
}

static void svg_begin(svg *g, FILE *f, double W, double H, double x0, double x1, double y0, double y1,
                      const char *title, const char *sub, const char *xlabel, const char *ylabel)
{
  svg_begin_panel(g, f, 0, 0, W, H, x0, x1, y0, y1, title, sub, xlabel, ylabel);
}

/* svg_begin with keyw px on the right reserved for the key or a colour bar
** (the plot area is that much narrower). */
static void svg_begin_key(svg *g, FILE *f, double W, double H, double x0, double x1, double y0, double y1,
                          const char *title, const char *sub, const char *xlabel, const char *ylabel, double keyw)
{
  svg_begin_panel_key(g, f, 0, 0, W, H, x0, x1, y0, y1, title, sub, xlabel, ylabel, keyw);
}

/* Marks the occupancy cells of the plot area within r px of (px, py). */
static void svg_mark(const svg *g, double px, double py, double r)
{
  double cw = (g->R - g->L) / SVG_OCC_NX, ch = (g->B - g->T) / SVG_OCC_NY;
  int i0, i1, j0, j1, i, j;
  if (!g->st || !(px + r >= g->L && px - r <= g->R && py + r >= g->T && py - r <= g->B)) return;
  i0 = (int)floor((px - r - g->L) / cw); i1 = (int)floor((px + r - g->L) / cw);
  j0 = (int)floor((py - r - g->T) / ch); j1 = (int)floor((py + r - g->T) / ch);
  for (j = j0 < 0 ? 0 : j0; j <= j1 && j < SVG_OCC_NY; j++)
    for (i = i0 < 0 ? 0 : i0; i <= i1 && i < SVG_OCC_NX; i++) g->st->occ[j][i] = 1;
}

/* Marks a segment between two pixel points, sampled finer than a cell. */
static void svg_mark_segment(const svg *g, double pa, double qa, double pb, double qb, double r)
{
  double cw = (g->R - g->L) / SVG_OCC_NX, ch = (g->B - g->T) / SVG_OCC_NY;
  double len = fmax(fabs(pb - pa) / cw, fabs(qb - qa) / ch);
  int n = len < 1e4 ? (int)ceil(2.0 * len) + 1 : 20000, k;
  for (k = 0; k <= n; k++) svg_mark(g, pa + (pb - pa) * k / n, qa + (qb - qa) * k / n, r);
}

/* Opens a W x H picture made of panels, with a title and a subtitle. */
static void svg_doc_begin(FILE *f, double W, double H, const char *title, const char *sub)
{
  fprintf(f, "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
             "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%.0f\" height=\"%.0f\" viewBox=\"0 0 %.0f %.0f\" "
             "font-family=\"Helvetica, Arial, sans-serif\">\n<rect width=\"%.0f\" height=\"%.0f\" fill=\"white\"/>\n",
          W, H, W, H, W, H);
  fprintf(f, "<text x=\"%.1f\" y=\"22\" text-anchor=\"middle\" font-size=\"16\">", 0.5 * W);
  svg_puts(f, title);
  fprintf(f, "</text>\n<text x=\"%.1f\" y=\"42\" text-anchor=\"middle\" font-size=\"12\">", 0.5 * W);
  svg_puts(f, sub);
  fputs("</text>\n", f);
}

/* One key entry at (px, py): its swatch drawn as the data are, then its label. */
static void svg_key_entry(const svg *g, const svgkey *k, double px, double py)
{
  if (k->shape == ' ') {  /* a line of text: the key's heading */
    svg_text(g, px - 6, py, "start", 12, k->label);
    return;
  }
  if (k->shape == '+') {
    fprintf(g->f, "<path d=\"M%.1f %.1fh9M%.1f %.1fv9\" stroke=\"%s\" stroke-width=\"1.3\"/>\n", px - 2.5, py - 4,
            px + 2, py - 8.5, k->color);
  } else if (k->shape == 'G') {
    fprintf(g->f, "<rect x=\"%.1f\" y=\"%.1f\" width=\"14\" height=\"10\" fill=\"%s\" fill-opacity=\"%.2f\"/>\n", px - 5,
            py - 9, k->color, k->opacity);
  } else {
    if (k->shape != 'o')
      fprintf(g->f, "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" stroke=\"%s\" stroke-width=\"%.1f\"/>\n", px - 6,
              py - 4, px + 10, py - 4, k->color, k->width);
    if (k->shape == 'S' || k->shape == 'o')
      fprintf(g->f, "<circle cx=\"%.1f\" cy=\"%.1f\" r=\"3\" fill=\"white\" stroke=\"%s\"/>\n", px + 2, py - 4, k->color);
    if (k->shape == 'A')
      fprintf(g->f, "<polygon points=\"%.1f,%.1f %.1f,%.1f %.1f,%.1f\" fill=\"white\" stroke=\"%s\"/>\n", px + 2,
              py - 7.5, px - 1.2, py - 1.5, px + 5.2, py - 1.5, k->color);
  }
  svg_text(g, px + 16, py, "start", 12, k->label);
}

/* The number of occupied cells under the box [px, px + w] x [py, py + h]
** of the plot area, with a margin of one cell. */
static int svg_occupied(const svg *g, double px, double py, double w, double h)
{
  double cw = (g->R - g->L) / SVG_OCC_NX, ch = (g->B - g->T) / SVG_OCC_NY;
  int i0 = (int)floor((px - g->L) / cw) - 1, i1 = (int)floor((px + w - g->L) / cw) + 1;
  int j0 = (int)floor((py - g->T) / ch) - 1, j1 = (int)floor((py + h - g->T) / ch) + 1, i, j, n = 0;
  for (j = j0 < 0 ? 0 : j0; j <= j1 && j < SVG_OCC_NY; j++)
    for (i = i0 < 0 ? 0 : i0; i <= i1 && i < SVG_OCC_NX; i++) n += g->st->occ[j][i];
  return n;
}

/* Draws the key: in the reserved right margin, else where no data is (the
** place with the fewest occupied cells, scanned from the top right; a white
** box under it in case some data is there). */
static void svg_draw_key(const svg *g)
{
  const svgstate *s = g->st;
  double w = 0, h, px, py, bx = 0, by = 0;
  int i, best = -1;
  if (!s || s->nkey == 0) return;
  for (i = 0; i < s->nkey; i++) w = fmax(w, 6.6 * (double)strlen(s->key[i].label));
  w += 34; h = 17.0 * s->nkey + 8;
  if (g->keyw > 0) { bx = g->R + 10; by = g->T; }
  else {
    double cw = (g->R - g->L) / SVG_OCC_NX, ch = (g->B - g->T) / SVG_OCC_NY;
    for (py = g->T + 4; py + h <= g->B - 4 + 1e-9; py += ch)
      for (px = g->R - 4 - w; px >= g->L + 4 - 1e-9; px -= cw) {
        int n = svg_occupied(g, px, py, w, h);
        if (best < 0 || n < best) { best = n; bx = px; by = py; }
        if (best == 0) break;
      }
    if (best < 0) { bx = g->R - 4 - w; by = g->T + 4; }
    fprintf(g->f, "<rect x=\"%.1f\" y=\"%.1f\" width=\"%.1f\" height=\"%.1f\" fill=\"white\" fill-opacity=\"0.9\" "
                  "stroke=\"#bbb\"/>\n", bx, by, w, h);
  }
  for (i = 0; i < s->nkey; i++) svg_key_entry(g, &s->key[i], bx + 12, by + 17.0 * (i + 1));
}

static void svg_draw_colorbar(const svg *g);

/* Closes the clipped data group, draws the frame, the key and the colour
** bar, ends the picture. */
static void svg_end(svg *g)
{
  fprintf(g->f, "</g>\n<rect x=\"%.1f\" y=\"%.1f\" width=\"%.1f\" height=\"%.1f\" fill=\"none\" stroke=\"black\"/>\n",
          g->L, g->T, g->R - g->L, g->B - g->T);
  svg_draw_key(g);
  svg_draw_colorbar(g);
  free(g->st);
  g->st = NULL;
  fputs("</svg>\n", g->f);  /* closes the picture, or the panel's nested svg */
}

/* A filled rectangle in data coordinates. */
static void svg_rect(const svg *g, double xa, double xb, double ya, double yb, const char *fill, double opacity)
{
  double pa = svg_px(g, xa), pb = svg_px(g, xb), qa = svg_py(g, ya), qb = svg_py(g, yb);
  if (opacity > 0.02 && strcmp(fill, "white") != 0 && strcmp(fill, "#ffffff") != 0) {  /* occupancy: the rectangle's cells */
    double cw = (g->R - g->L) / SVG_OCC_NX, ch = (g->B - g->T) / SVG_OCC_NY, p, q;
    for (q = fmin(qa, qb); q <= fmax(qa, qb) + 0.5 * ch; q += 0.5 * ch)
      for (p = fmin(pa, pb); p <= fmax(pa, pb) + 0.5 * cw; p += 0.5 * cw) svg_mark(g, fmin(p, fmax(pa, pb)), fmin(q, fmax(qa, qb)), 0.0);
  }
  fprintf(g->f, "<rect x=\"%.2f\" y=\"%.2f\" width=\"%.2f\" height=\"%.2f\" fill=\"%s\" fill-opacity=\"%.2f\"/>\n",
          fmin(pa, pb), fmin(qa, qb), fabs(pb - pa), fabs(qb - qa), fill, opacity);
}

/* A polyline through (x[i], y[i]) for the i with ok[i] (NULL: all),
** broken where ok is 0. */
static void svg_line(const svg *g, int n, const double *x, const double *y, const int *ok, const char *color,
                     double width)
{
  int i, open = 0;
  for (i = 0; i < n; i++) {
    if (ok && !ok[i]) {
      if (open) fprintf(g->f, "\" fill=\"none\" stroke=\"%s\" stroke-width=\"%.1f\"/>\n", color, width);
      open = 0;
      continue;
    }
    fprintf(g->f, open ? " %.2f,%.2f" : "<polyline points=\"%.2f,%.2f", svg_px(g, x[i]), svg_py(g, y[i]));
    if (open) svg_mark_segment(g, svg_px(g, x[i - 1]), svg_py(g, y[i - 1]), svg_px(g, x[i]), svg_py(g, y[i]), 1.0);
    else svg_mark(g, svg_px(g, x[i]), svg_py(g, y[i]), 1.0);
    open = 1;
  }
  if (open) fprintf(g->f, "\" fill=\"none\" stroke=\"%s\" stroke-width=\"%.1f\"/>\n", color, width);
}

/* A marker: 'S' open circle, 'A' open triangle, else a small dot. */
static void svg_marker(const svg *g, double x, double y, char shape, const char *color)
{
  double px = svg_px(g, x), py = svg_py(g, y);
  svg_mark(g, px, py, 3.5);
  if (shape == 'S')
    fprintf(g->f, "<circle cx=\"%.2f\" cy=\"%.2f\" r=\"3\" fill=\"none\" stroke=\"%s\"/>\n", px, py, color);
  else if (shape == 'A')
    fprintf(g->f, "<polygon points=\"%.2f,%.2f %.2f,%.2f %.2f,%.2f\" fill=\"none\" stroke=\"%s\"/>\n", px, py - 3.5,
            px - 3.2, py + 2.5, px + 3.2, py + 2.5, color);
  else
    fprintf(g->f, "<circle cx=\"%.2f\" cy=\"%.2f\" r=\"1.8\" fill=\"%s\"/>\n", px, py, color);
}

/* Key entry `row` (rows 0, 1, ... in order; svg_end draws them): a marker
** 'S' or 'A', a line '-', a cross '+', a filled swatch 'G' (opacity 0.6;
** svg_key_fill gives another) or ' ' a line of text. */
static void svg_key_add(const svg *g, int row, char shape, const char *color, double opacity, double width, const char *label)
{
  svgkey *k;
  if (!g->st || row < 0 || row >= SVG_KEYMAX) return;
  k = &g->st->key[row];
  k->shape = shape;
  k->opacity = opacity;
  k->width = width;
  snprintf(k->color, sizeof k->color, "%s", color);
  snprintf(k->label, sizeof k->label, "%s", label);
  if (row >= g->st->nkey) g->st->nkey = row + 1;
}

static void svg_key_fill(const svg *g, int row, char shape, const char *color, double opacity, const char *label)
{
  svg_key_add(g, row, shape, color, opacity, 1.5, label);
}

/* A line of the key as wide as the data's (width px). */
static void svg_key_line(const svg *g, int row, char shape, const char *color, double width, const char *label)
{
  svg_key_add(g, row, shape, color, 0.6, width, label);
}

static void svg_legend(const svg *g, int row, char shape, const char *color, const char *label)
{
  svg_key_add(g, row, shape, color, 0.6, 1.5, label);
}

/* A vertical colour bar in the reserved right margin (keyw >= 80), drawn
** by svg_end: colour(t) for t from 0 (bottom) to 1 (top), the values v0 and
** v1 at the ends and nticks - 2 ticks between, and a caption. */
static void svg_colorbar(const svg *g, void (*colour)(double, char *, size_t), double v0, double v1, int nticks,
                         const char *caption)
{
  if (!g->st) return;
  g->st->bar = colour;
  g->st->bar_v0 = v0; g->st->bar_v1 = v1; g->st->bar_ticks = nticks;
  snprintf(g->st->bar_caption, sizeof g->st->bar_caption, "%s", caption);
}

static void svg_draw_colorbar(const svg *g)
{
  const svgstate *s = g->st;
  double x = g->R + 14, top = g->T + 8, bot = g->B - 8, hh = (bot - top) / 64.0, v0, v1;
  char col[16], buf[32];
  int i, nticks;
  void (*colour)(double, char *, size_t);  /* the bar's colours */
  const char *caption;
  if (!s || !s->bar) return;
  colour = s->bar; v0 = s->bar_v0; v1 = s->bar_v1; nticks = s->bar_ticks; caption = s->bar_caption;
  fputs("<g shape-rendering=\"crispEdges\">\n", g->f);
  for (i = 0; i < 64; i++) {
    colour((i + 0.5) / 64.0, col, sizeof col);
    fprintf(g->f, "<rect x=\"%.1f\" y=\"%.2f\" width=\"14\" height=\"%.2f\" fill=\"%s\"/>\n", x, bot - (i + 1) * hh, hh + 0.05,
            col);
  }
  fputs("</g>\n", g->f);
  fprintf(g->f, "<rect x=\"%.1f\" y=\"%.1f\" width=\"14\" height=\"%.1f\" fill=\"none\" stroke=\"black\"/>\n", x, top,
          bot - top);
  {  /* ticks at round values, about nticks of them */
    double step = nice_step(v1 - v0, nticks > 1 ? nticks - 1 : 1), v;
    for (v = ceil(v0 / step - 1e-9) * step; v <= v1 + 1e-9 * step; v += step) {
      double y = bot - (v - v0) / (v1 - v0) * (bot - top);
      fprintf(g->f, "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" stroke=\"black\"/>\n", x + 14, y, x + 18, y);
      snprintf(buf, sizeof buf, "%g", fabs(v) < 1e-9 * step ? 0.0 : v);
      svg_text(g, x + 21, y + 4, "start", 11, buf);
    }
  }
  fprintf(g->f, "<text x=\"%.1f\" y=\"%.1f\" text-anchor=\"middle\" font-size=\"12\" transform=\"rotate(-90 %.1f %.1f)\">",
          g->W - 10, 0.5 * (top + bot), g->W - 10, 0.5 * (top + bot));
  svg_puts(g->f, caption);
  fputs("</text>\n", g->f);
}

/* A diverging colour for v in [-1, 1]: blue (-1), white (0), red (+1). */
static void diverging(double v, char *buf, size_t n)
{
  double t = v < -1 ? -1 : v > 1 ? 1 : v;
  int fade = (int)(255.0 - 215.0 * fabs(t) + 0.5);
  if (t < 0) snprintf(buf, n, "#%02x%02x%02x", fade, fade, 255);
  else snprintf(buf, n, "#%02x%02x%02x", 255, fade, fade);
}

/* diverging for t in [0, 1] (v = 2 t - 1), the mode map's colour bar. */
static void diverging01(double t, char *buf, size_t n) { diverging(2.0 * t - 1.0, buf, n); }

/* ---------------------------------------------------------------------- */
/* VTK legacy files (ParaView): the material cells of a rectangular grid  */
/* ---------------------------------------------------------------------- */

/* A VTK grid over a solid: points x = xa + dx i (i < nx) along x2 (VTK's x)
** and x1 = bot + (top - bot) iz / (nz - 1) (iz < nz, VTK's y);
** quadrilateral cells whose centre lies in the solid. */
typedef struct vtk_grid { double xa, dx, bot, top; int nx, nz; } vtk_grid;

static double vtk_x(const vtk_grid *v, int i) { return v->xa + v->dx * i; }
static double vtk_z(const vtk_grid *v, int iz) { return v->bot + (v->top - v->bot) * iz / (v->nz - 1.0); }

/* Writes a VTK legacy unstructured grid of the cells of v whose centre
** (x1, x2) satisfies inside(ctx, x1, x2), with nsc point scalars names[s]
** and values vals[s * nx * nz + iz * nx + i]. */
static void vtk_write(FILE *f, const char *title, const vtk_grid *v, int (*inside)(const void *, double, double),
                      const void *ctx, int nsc, const char *const *names, const double *vals)
{
  int nx = v->nx, nz = v->nz, nc = 0, pass, i, iz, sc;
  fprintf(f, "# vtk DataFile Version 3.0\n%s\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS %d double\n", title, nx * nz);
  for (iz = 0; iz < nz; iz++)
    for (i = 0; i < nx; i++) fprintf(f, "%.9g %.9g 0\n", vtk_x(v, i), vtk_z(v, iz));
  for (pass = 0; pass < 3; pass++) {
    if (pass == 1) fprintf(f, "CELLS %d %d\n", nc, 5 * nc);
    if (pass == 2) fprintf(f, "CELL_TYPES %d\n", nc);
    for (iz = 0; iz + 1 < nz; iz++)
      for (i = 0; i + 1 < nx; i++) {
        double zc = v->bot + (v->top - v->bot) * (iz + 0.5) / (nz - 1.0);
        if (!inside(ctx, zc, v->xa + v->dx * (i + 0.5))) continue;
        if (pass == 0) nc++;
        else if (pass == 1) fprintf(f, "4 %d %d %d %d\n", iz * nx + i, iz * nx + i + 1, (iz + 1) * nx + i + 1, (iz + 1) * nx + i);
        else fprintf(f, "9\n");
      }
  }
  fprintf(f, "POINT_DATA %d\n", nx * nz);
  for (sc = 0; sc < nsc; sc++) {
    fprintf(f, "SCALARS %s double 1\nLOOKUP_TABLE default\n", names[sc]);
    for (i = 0; i < nx * nz; i++) fprintf(f, "%.9g\n", vals[(size_t)sc * nx * nz + i]);
  }
}

/* inside() for vtk_write: the solid of a graded-plate solution. */
static int graded_inside(const void *g, double x1, double x2)
{
  double re, im;
  return shw_graded_field((const shw_graded *)g, x1, x2, &re, &im, NULL) == SHW_OK;
}

/* inside() for vtk_write: the cell of a mode shape. */
static int mode_inside(const void *m, double x1, double x2)
{
  double re, im;
  return shw_mode_eval((const shw_mode *)m, x1, x2, &re, &im);
}

/* A short description of a cell for titles and legends; the dimension
** named `swept` (a --param name, or NULL) is shown as "swept". */
/* The cell and truncation as a subtitle: "N = 3" (paper basis), "nedge = 8"
** (corner-exact), "converged" (o->nedge < 0 with the corner-exact basis). */
static void cell_text(const shw_cell *c, const shw_opts *o, const char *swept, char *buf, size_t n)
{
  char v[6][32], tr[48];
  const char *names[6] = {"d", "w", "d-up", "w-up", "d-down", "w-down"};
  double vals[6];
  int i, sym = c->d_up == c->d_down && c->w_up == c->w_down && (!swept || strchr(swept, '-') == NULL);
  vals[0] = vals[2] = c->d_up; vals[1] = vals[3] = c->w_up; vals[4] = c->d_down; vals[5] = c->w_down;
  for (i = 0; i < 6; i++) {
    int hit = swept && (strcmp(swept, names[i]) == 0 || (i >= 2 && strcmp(swept, names[(i & 1)]) == 0));
    if (hit) snprintf(v[i], sizeof v[i], "swept");
    else snprintf(v[i], sizeof v[i], "%.3g l", vals[i] / c->l);
  }
  if (o->basis != SHW_BASIS_EDGE) snprintf(tr, sizeof tr, "N = %d", o->N);
  else if (o->nedge < 0) snprintf(tr, sizeof tr, "converged (corner-exact basis)");
  else snprintf(tr, sizeof tr, "corner-exact basis, nedge = %d", o->nedge > 0 ? o->nedge : EDGE_NA_DEFAULT);
  if (sym)
    snprintf(buf, n, "d = %s, w = %s, 2h = %s%.3g l, l = %g m, %s", v[0], v[1],
             swept && strcmp(swept, "h") == 0 ? "swept, was " : "", 2 * c->h / c->l, c->l, tr);
  else
    snprintf(buf, n, "d_up = %s, w_up = %s, d_down = %s, w_down = %s, 2h = %.3g l, l = %g m, %s", v[2], v[3], v[4],
             v[5], 2 * c->h / c->l, c->l, tr);
}

/* ====================================================================== */
/* Part 18. The command line                                              */
/* ====================================================================== */

/* Every flag, with its unit, default and allowed range: the single source
** of --help, of the README's table and of the checks. */
enum {
  F_L, F_H, F_D, F_W, F_DUP, F_WUP, F_DDN, F_WDN, F_MU, F_RHO,
  F_N, F_NS, F_FMAX, F_METHOD, F_DF, F_BASIS, F_NEDGE,
  F_K, F_NMAX, F_NHIGH, F_KPTS, F_KMIN, F_KMAX, F_HUMAN,
  F_PARAM, F_FROM, F_TO, F_STEPS, F_SHARD, F_BAND, F_RES,
  F_CONVERGE, F_TOL, F_NLIMIT, F_OVERLAY,
  F_CASE, F_STUBS, F_FMIN, F_RECEIVERS, F_FIELD, F_STOP, F_DELTAC, F_MAP, F_M0,
  F_F0, F_CYCLES, F_XSRC, F_TMAX, F_SNAPSHOTS, F_VTKSERIES, F_FREQS,
  F_TARGET, F_LINEAR, F_GRADE, F_STUBSOUT, F_NSTUBS, F_DMAX,
  F_OUT, F_SVG, F_VTK, F_CSV, F_QUIET,
  F_ETA, F_MODES, F_MAXMEM, F_MAXTIME, F_CELL, F_BANDS, F_LEFT, F_RIGHT,
  NFLAGS
};

typedef struct flagdef {
  const char *name;  /* without the leading -- */
  char kind;         /* 'd' real, 'i' integer, 's' string, 'b' switch */
  double lo, hi;     /* allowed range */
  int lo_open;       /* 1: lo itself is not allowed */
  const char *unit, *dflt, *help;
  const char *cmds;  /* the commands that take it, space separated */
} flagdef;

#define GEO "roots table bands gaps sweep mode convergence zak"
#define GRADED "graded"
#define PLATE "graded pulse cg"
#define CBANDS "cbands"
#define IFACE "interface"
static const flagdef FLAGS[NFLAGS] = {
  {"l", 'd', 1e-9, 1e3, 0, "m", "0.01", "period of the stubs", GEO " design" " " CBANDS " " IFACE},
  {"h", 'd', 1e-9, 1e3, 0, "m", "0.0025", "half thickness of the plate (2h = 0.5 l)", GEO " " PLATE " " CBANDS " " IFACE},
  {"d", 'd', 0, 1e3, 0, "m", "0.002", "stub height, both faces (sets --d-up and --d-down)", GEO " design" " " CBANDS},
  {"w", 'd', 0, 1e3, 0, "m", "0.002", "stub width, both faces, <= l (sets --w-up and --w-down)", GEO " design" " " CBANDS},
  {"d-up", 'd', 0, 1e3, 0, "m", "0.002", "height of the upper stub (0: none)", GEO " " CBANDS},
  {"w-up", 'd', 0, 1e3, 0, "m", "0.002", "width of the upper stub, <= l (0: none)", GEO " " CBANDS},
  {"d-down", 'd', 0, 1e3, 0, "m", "0.002", "height of the lower stub (0: none)", GEO " " CBANDS},
  {"w-down", 'd', 0, 1e3, 0, "m", "0.002", "width of the lower stub, <= l (0: none)", GEO " " CBANDS},
  {"mu", 'd', 1, 1e13, 0, "Pa", "26.32e9", "shear modulus", GEO " " PLATE " " CBANDS " " IFACE},
  {"rho", 'd', 1e-3, 1e6, 0, "kg/m^3", "2700", "mass density", GEO " " PLATE " " CBANDS " " IFACE},
  {"N", 'i', 0, SHW_NMAX, 0, "-", "3", "truncation: Bloch orders -N..N, stub modes 0..N", "roots bands gaps sweep mode cg zak " IFACE},
  {"Ns", 'i', 0, SHW_NMAX, 0, "-", "N", "stub modes 0..Ns (default: the same as N)", GEO},
  {"fmax", 'd', 0, 1e15, 1, "Hz", "500e3", "roots are sought in [0, fmax)", GEO " " GRADED " " CBANDS " " IFACE},
  {"method", 's', 0, 0, 0, "-", "count", "root finder: count (Wittrick-Williams) or scan (the paper's)", "roots table bands"},
  {"df", 'd', 0, 1e15, 1, "Hz", "fmax/2000", "scan step of --method scan", "roots table bands " GRADED " " CBANDS},
  {"basis", 's', 0, 0, 0, "-", "paper", "paper (Bloch orders, stub modes: the paper's) or edge (corner-exact mouth functions)", GEO " " PLATE " " IFACE},
  {"nedge", 'i', 1, 32, 0, "-", "8", "--basis edge: mouth functions (1-t^2)^(-1/3) C_n^(1/6), n < nedge, and nedge/2 of (1-t^2)^(1/3) C_n^(5/6); w = l: (1-t^2)^(-1/2) T_n and P_n (the slit's)", GEO},
  {"k", 'd', -1, 1, 0, "-", "1", "Bloch wavenumber as k l / pi", "roots table mode convergence"},
  {"nmax", 'i', 0, 60, 0, "-", "6", "columns N = 0..nmax (--basis edge: nedge = 1..nmax)", "table"},
  {"nhigh", 'i', 0, SHW_NMAX, 0, "-", "none", "one more column at this high N (--basis edge: nedge)", "table"},
  {"kpts", 'i', 2, 100000, 0, "-", "51", "number of k points in [kmin, kmax]", "bands gaps sweep zak"},
  {"kmin", 'd', -1, 1, 0, "-", "0", "first k point, as k l / pi", "bands gaps sweep"},
  {"kmax", 'd', -1, 1, 0, "-", "1", "last k point, as k l / pi", "bands gaps sweep"},
  {"human", 'b', 0, 0, 0, "-", "off", "lines 'gap 1: 132.6-160.2 kHz (18.9%)' instead of CSV", "gaps"},
  {"param", 's', 0, 0, 0, "-", "-", "the swept dimension: d, w, d-up, w-up, d-down, w-down or h", "sweep"},
  {"from", 'd', 0, 1e3, 0, "m", "-", "first value of --param", "sweep"},
  {"to", 'd', 0, 1e3, 0, "m", "-", "last value of --param", "sweep"},
  {"steps", 'i', 1, 100000, 0, "-", "-", "number of values from --from to --to", "sweep"},
  {"shard", 's', 0, 0, 0, "-", "1/1", "i/n runs the i-th of n slices of the values", "sweep"},
  {"band", 'i', 1, 100000, 0, "-", "-", "band number, 1 = lowest", "mode convergence"},
  {"res", 'i', 8, 2000, 0, "-", "101", "grid points along the period", "mode"},
  {"converge", 'b', 0, 0, 0, "-", "off", "roots converged (edge basis; --basis paper: extrapolated to N -> infinity), with err_Hz; gaps, sweep: the gap edges, with lower_err_Hz,upper_err_Hz", "roots bands gaps sweep"},
  {"tol", 'd', 0, 0.1, 1, "-", "1e-7", "--converge: relative error target", "roots bands gaps sweep"},
  {"nlimit", 'i', 20, SHW_NMAX, 0, "-", "400", "--converge: largest N tried", "roots"},
  {"overlay", 's', 0, 0, 0, "-", "none", "with --svg: also plot the points of this CSV (header, then k,f_Hz per line, or a bands CSV)", "bands"},
  {"case", 'i', 1, 2, 0, "-", "-", "the paper's plate 1 (graded height) or 2 (graded width)", PLATE " " CBANDS},
  {"stubs", 's', 0, 0, 0, "-", "-", "stub file, CSV x_center_m,d_up_m,w_up_m,d_down_m,w_down_m", PLATE " " CBANDS},
  {"fmin", 'd', 0, 1e15, 1, "Hz", "20e3", "first frequency", GRADED " " CBANDS " " IFACE},
  {"receivers", 's', 0, 0, 0, "m", "0.2,...,1.1", "receiver positions x2 on the mid-plane, comma separated", "graded pulse"},
  {"field", 'd', 0, 1e15, 1, "Hz", "-", "write the field at this one frequency (--vtk, --csv, --svg)", GRADED " " IFACE},
  {"stop", 's', 0, 0, 0, "-", "-", "CSV f_Hz,x_stop_m,x_stop_pred_m of where each frequency stops (simulated, predicted)", GRADED},
  {"delta-c", 'd', 0, 1, 1, "-", "0.01", "the amplitude ratio that counts as stopped", GRADED " design"},
  {"map", 's', 0, 0, 0, "-", "-", "CSV f_Hz,x_m,abs_u of |u(0, x2)|/|u_inc| along the mid-plane at every frequency (--svg: the heat map)", GRADED},
  {"M0", 'i', 1, SHW_GRADED_M0MAX / 2, 0, "-", "16", "truncation, modes in the bare plate (larger is more accurate)", PLATE " " CBANDS " " IFACE},
  {"f0", 'd', 0, 1e15, 1, "Hz", "-", "centre frequency of the Gaussian tone burst", "pulse"},
  {"cycles", 'd', 4, 100, 0, "-", "5", "burst length: sigma = cycles / (4 f0)", "pulse cg"},
  {"x-source", 'd', -1e3, 1e3, 0, "m", "-1.0", "where the burst enters, its peak passing at t0 = 5.26 sigma", "pulse cg"},
  {"tmax", 'd', 0, 1, 1, "s", "-", "signal length", "pulse cg"},
  {"snapshots", 's', 0, 0, 0, "s", "none", "times t1,t2,...: --out gets x_m,u_at_<t>s,... instead", "pulse"},
  {"vtk-series", 's', 0, 0, 0, "-", "none", "PREFIX: the 2-D field at the --snapshots times, PREFIX_000.vtk ...", "pulse"},
  {"freqs", 's', 0, 0, 0, "Hz", "-", "frequencies f1,f2,... (comma separated)", "cg"},
  {"target", 's', 0, 0, 0, "-", "-", "the wanted stop map, CSV f_Hz,x_stop_m", "design"},
  {"linear", 's', 0, 0, 0, "Hz:m", "-", "F1:X1,F2:X2, the straight map from (F1, X1) to (F2, X2), a point per 2 l", "design"},
  {"grade", 's', 0, 0, 0, "-", "d", "the graded size, d (height; width --w fixed) or w (width; height --d fixed)", "design"},
  {"stubs-out", 's', 0, 0, 0, "-", "none", "the designed stub file, CSV x_center_m,d_up_m,w_up_m,d_down_m,w_down_m", "design"},
  {"n-stubs", 'i', 2, 100000, 0, "-", "100", "stub pairs, centred at (j - 1/2) l", "design"},
  {"dmax", 'd', 0, 1e3, 1, "m", "0.008", "largest graded size: 0.8 l for --grade d; for --grade w at most l (default l)", "design"},
  {"out", 's', 0, 0, 0, "-", "stdout", "output CSV file (written whole or not at all)", "roots table bands gaps sweep convergence zak " PLATE " design" " " CBANDS " " IFACE},
  {"svg", 's', 0, 0, 0, "-", "none", "also draw an SVG picture into this file", "bands sweep mode convergence " PLATE " design" " " CBANDS " " IFACE},
  {"vtk", 's', 0, 0, 0, "-", "none", "VTK legacy file of the field (ParaView)", "mode " GRADED " " IFACE},
  {"csv", 's', 0, 0, 0, "-", "none", "CSV grid of the field x1_m,x2_m,re_u,im_u,abs_u", "mode " GRADED " " IFACE},
  {"quiet", 'b', 0, 0, 0, "-", "off", "no progress messages on stderr", GEO " " PLATE " design" " " CBANDS " " IFACE},
  {"eta", 'd', 0, 1, 0, "-", "0", "shear loss factor E: mu -> mu (1 + i E)", PLATE " " CBANDS},
  {"modes", 'i', 1, SHW_GRADED_M0MAX, 0, "-", "4", "the M least evanescent forward Bloch waves per frequency", CBANDS},
  {"max-memory", 'd', 1, 1e7, 0, "MB", "2048", "refuse up front a run estimated to need more memory", GEO " " PLATE " design" " " CBANDS " " IFACE},
  {"max-time", 'd', 1, 1e7, 0, "s", "600", "refuse up front a run estimated to take longer (one core, see README)", GEO " " PLATE " design" " " CBANDS " " IFACE},
  {"cell", 's', 0, 0, 0, "-", "none", "a general cell instead of --d, --w, ...: CSV face,x_center_m,width_m,height_m[,mu_Pa,rho_kg_m3], one stub per row (README)", GEO " " CBANDS},
  {"bands", 'i', 1, 200, 0, "-", "6", "zak: the lowest n bands", "zak"},
  {"left", 's', 0, 0, 0, "-", "-", "the cells of the plate x2 < 0: a cell file (--cell's format; stubs of the plate's material)", IFACE},
  {"right", 's', 0, 0, 0, "-", "-", "the cells of the plate x2 > 0: a cell file (the same plate and period)", IFACE},
};

typedef struct cli {
  const char *cmd;
  int set[NFLAGS];
  double v[NFLAGS];
  const char *s[NFLAGS];
} cli;

static int cmd_takes(const flagdef *fd, const char *cmd)
{
  size_t n = strlen(cmd);
  const char *p = fd->cmds;
  if (n == 0) return 0;  /* strstr would find "" everywhere and never advance */
  while ((p = strstr(p, cmd)) != NULL) {
    if ((p == fd->cmds || p[-1] == ' ') && (p[n] == ' ' || p[n] == '\0')) return 1;
    p += n;
  }
  return 0;
}

static void range_text(const flagdef *fd, char *buf, size_t len)
{
  if (fd->kind == 'i') snprintf(buf, len, "an integer in [%g, %g]", fd->lo, fd->hi);
  else if (fd->lo_open) snprintf(buf, len, "a number in (%g, %g]", fd->lo, fd->hi);
  else snprintf(buf, len, "a number in [%g, %g]", fd->lo, fd->hi);
}


/* Converts and range-checks one flag value. */
static int parse_value(cli *a, int id, const char *txt, char *err)
{
  const flagdef *fd = &FLAGS[id];
  const char *end;
  char rng[96];
  double x = 0;
  int nr;
  a->set[id] = 1;
  a->s[id] = txt;
  if (fd->kind == 's' || fd->kind == 'b') return SHW_OK;
  range_text(fd, rng, sizeof rng);
  if ((nr = num_read(txt, &x, &end)) == NUM_UNDERFLOW)
    return fail(err, SHW_EINPUT, "--%s: '%s' is %s: must be %s [%s]", fd->name, txt, num_why(nr), rng, fd->unit);
  if (nr != NUM_OK || *end != '\0')
    return fail(err, SHW_EINPUT, "--%s: '%s' is not %s [%s]", fd->name, txt, rng, fd->unit);
  if (fd->kind == 'i' && x != floor(x))
    return fail(err, SHW_EINPUT, "--%s: '%s' is not %s", fd->name, txt, rng);
  if (x < fd->lo || x > fd->hi || (fd->lo_open && x == fd->lo))
    return fail(err, SHW_EINPUT, "--%s: %s is out of range: must be %s [%s]", fd->name, txt, rng,
                fd->unit);
  a->v[id] = x;
  return SHW_OK;
}

static int parse_args(cli *a, int argc, char **argv, char *err)
{
  int i, id;
  for (i = 2; i < argc; i++) {
    const char *arg = argv[i], *val = NULL, *eq;
    size_t len;
    if (strncmp(arg, "--", 2) != 0)
      return fail(err, SHW_EINPUT, "unexpected argument '%s' (flags start with --; see shwave %s --help)",
                  arg, a->cmd);
    arg += 2;
    eq = strchr(arg, '=');
    len = eq ? (size_t)(eq - arg) : strlen(arg);
    for (id = 0; id < NFLAGS; id++)
      if (strlen(FLAGS[id].name) == len && strncmp(FLAGS[id].name, arg, len) == 0) break;
    if (id == F_ETA && !cmd_takes(&FLAGS[id], a->cmd) && cmd_takes(&FLAGS[F_L], a->cmd))
      return fail(err, SHW_EINPUT, "--eta: '%s' finds real eigenfrequencies, which a lossy plate does not have; "
                  "use 'shwave cbands --eta E' for its complex Bloch wavenumbers at real frequencies", a->cmd);
    if (id == NFLAGS || !cmd_takes(&FLAGS[id], a->cmd))
      return fail(err, SHW_EINPUT, "unknown flag '--%.*s' for '%s' (see shwave %s --help)", (int)len,
                  arg, a->cmd, a->cmd);
    if (FLAGS[id].kind == 'b') {
      if (eq) return fail(err, SHW_EINPUT, "--%s takes no value", FLAGS[id].name);
      if (a->set[id]) return fail(err, SHW_EINPUT, "--%s given twice", FLAGS[id].name);
      a->set[id] = 1;
      continue;
    }
    if (eq) val = eq + 1;
    else if (i + 1 < argc) val = argv[++i];
    else return fail(err, SHW_EINPUT, "--%s needs a value", FLAGS[id].name);
    if (a->set[id]) return fail(err, SHW_EINPUT, "--%s given twice", FLAGS[id].name);
    if (parse_value(a, id, val, err) != SHW_OK) return SHW_EINPUT;
  }
  return SHW_OK;
}

/* The cell and options from the flags, with the cross-flag checks. */
static int cli_cell(const cli *a, shw_cell *c, shw_opts *o, char *err)
{
  shw_cell_default(c);
  shw_opts_default(o);
  if (a->set[F_L]) {  /* a new period rescales the default geometry */
    double s = a->v[F_L] / c->l;
    c->l = a->v[F_L]; c->h *= s; c->d_up *= s; c->d_down *= s; c->w_up *= s; c->w_down *= s;
  }
  if (a->set[F_H]) c->h = a->v[F_H];
  if (a->set[F_D]) c->d_up = c->d_down = a->v[F_D];
  if (a->set[F_W]) c->w_up = c->w_down = a->v[F_W];
  if (a->set[F_DUP]) c->d_up = a->v[F_DUP];
  if (a->set[F_WUP]) c->w_up = a->v[F_WUP];
  if (a->set[F_DDN]) c->d_down = a->v[F_DDN];
  if (a->set[F_WDN]) c->w_down = a->v[F_WDN];
  if (a->set[F_MU]) c->mu = a->v[F_MU];
  if (a->set[F_RHO]) c->rho = a->v[F_RHO];
  if (a->set[F_N]) o->N = (int)a->v[F_N];
  if (a->set[F_NS]) o->Ns = (int)a->v[F_NS];
  if (a->set[F_FMAX]) o->fmax = a->v[F_FMAX];
  if (a->set[F_DF]) o->df = a->v[F_DF];
  if (a->set[F_CONVERGE] && (a->set[F_N] || a->set[F_NS] || a->set[F_METHOD] || a->set[F_NEDGE]))
    return fail(err, SHW_EINPUT, "--converge chooses the truncation itself: drop --N, --Ns, --nedge and --method");
  if (a->set[F_BASIS] || a->set[F_CONVERGE]) {  /* --converge: the corner-exact basis unless told, as SHW_BASIS_AUTO */
    const char *b = a->set[F_BASIS] ? a->s[F_BASIS] : "edge";
    if (strcmp(b, "paper") == 0) o->basis = SHW_BASIS_PAPER;
    else if (strcmp(b, "edge") == 0) o->basis = SHW_BASIS_EDGE;
    else return fail(err, SHW_EINPUT, "--basis: '%s' is not one of: paper, edge", b);
  }
  if (a->set[F_NEDGE]) {
    if (o->basis != SHW_BASIS_EDGE) return fail(err, SHW_EINPUT, "--nedge goes with --basis edge");
    o->nedge = (int)a->v[F_NEDGE];
  }
  if (o->basis == SHW_BASIS_EDGE && (a->set[F_N] || a->set[F_NS]))
    return fail(err, SHW_EINPUT, "--N and --Ns are the paper basis' truncation: with --basis edge use --nedge");
  if (a->set[F_METHOD]) {
    if (strcmp(a->s[F_METHOD], "count") == 0) o->method = SHW_METHOD_COUNT;
    else if (strcmp(a->s[F_METHOD], "scan") == 0) o->method = SHW_METHOD_SCAN;
    else return fail(err, SHW_EINPUT, "--method: '%s' is not one of: count, scan", a->s[F_METHOD]);
  }
  if (a->set[F_DF] && o->method != SHW_METHOD_SCAN && cmd_takes(&FLAGS[F_METHOD], a->cmd))  /* issue 24: else ignored */
    return fail(err, SHW_EINPUT, "--df is the step of --method scan: the count method needs none");
  if (o->basis == SHW_BASIS_EDGE && o->method == SHW_METHOD_SCAN)
    return fail(err, SHW_EINPUT, "--method scan is the paper's determinant scan: it goes with --basis paper");
  if (c->w_up > c->l || c->w_down > c->l) {  /* name the flag the user typed: --w-up, --w-down, else --w */
    int up = c->w_up > c->l, id = a->set[up ? F_WUP : F_WDN] ? (up ? F_WUP : F_WDN) : F_W;
    return fail(err, SHW_EINPUT, "--%s: %g m exceeds the period --l = %g m (allowed: [0, l])", FLAGS[id].name,
                up ? c->w_up : c->w_down, c->l);
  }
  return SHW_OK;
}

/* ---------------------------------------------------------------------- */
/* --cell (issue 19): a general cell for the cell commands                */
/* ---------------------------------------------------------------------- */

/* The cell of a cell command: the paper's c, or (gen) the general g of --cell. */
typedef struct anycell { shw_cell c; shw_gcell g; int gen; } anycell;

/* cli_cell, then --cell FILE (with the plate of --l, --h, --mu, --rho) into
** ac->g; --cell and the paper cell's stub flags are refused together. */
static int cli_anycell(const cli *a, anycell *ac, shw_opts *o, char *err)
{
  static const int paper[] = {F_D, F_W, F_DUP, F_WUP, F_DDN, F_WDN};
  int rc, i;
  char tmp[SHW_ERRLEN];
  ac->gen = a->set[F_CELL];
  if (ac->gen && a->s[F_CELL][0] == '\0') return fail(err, SHW_EINPUT, "--cell needs a file name (it is empty)");
  if (ac->gen)
    for (i = 0; i < (int)(sizeof paper / sizeof paper[0]); i++)
      if (a->set[paper[i]])
        return fail(err, SHW_EINPUT, "--cell: the file gives the stubs: drop --%s (--cell does not go with --d, --w, --d-up, --w-up, --d-down, --w-down)",
                    FLAGS[paper[i]].name);
  if ((rc = cli_cell(a, &ac->c, o, err)) != SHW_OK) return rc;
  if (!ac->gen) return SHW_OK;
  if ((rc = shw_gcell_read(a->s[F_CELL], ac->c.l, ac->c.h, ac->c.mu, ac->c.rho, &ac->g, err)) != SHW_OK) {
    memcpy(tmp, err, SHW_ERRLEN);
    return fail(err, rc, "--cell: %s: %.200s", a->s[F_CELL], tmp);
  }
  return SHW_OK;
}

static int any_roots(const anycell *ac, double K, const shw_opts *o, shw_root **r, int *n, shw_info *info, char *err)
{
  return ac->gen ? shw_gcell_roots(&ac->g, K, o, r, n, info, err) : shw_roots(&ac->c, K, o, r, n, info, err);
}
static int any_converged(const anycell *ac, double K, const shw_opts *o, double tol, int nmax, shw_root **r, int *n, shw_info *info,
                         char *err)
{
  return ac->gen ? shw_gcell_roots_converged(&ac->g, K, o, tol, nmax, r, n, info, err)
                 : shw_roots_converged(&ac->c, K, o, tol, nmax, r, n, info, err);
}
static int any_gaps(const anycell *ac, const shw_opts *o, double kmin, double kmax, int kpts, shw_gap **G, int *ng, char *err)
{
  return ac->gen ? shw_gcell_gaps(&ac->g, o, kmin, kmax, kpts, G, ng, err) : shw_gaps(&ac->c, o, kmin, kmax, kpts, G, ng, err);
}
static int any_band_freq(const anycell *ac, double K, const shw_opts *o, int band, double *f, char *err)
{
  return ac->gen ? shw_gcell_band_freq(&ac->g, K, o, band, f, NULL, err) : shw_band_freq(&ac->c, K, o, band, f, NULL, err);
}
static int any_symmetric(const anycell *ac) { return ac->gen ? shw_gcell_symmetric(&ac->g) : shw_cell_symmetric(&ac->c); }

/* A picture's subtitle: cell_text, or for --cell the file, its stubs and the truncation. */
static void any_text(const cli *a, const anycell *ac, const shw_opts *o, char *buf, size_t n)
{
  char tr[48];
  int i, nup = 0;
  const char *f = a->s[F_CELL], *b;
  if (!ac->gen) { cell_text(&ac->c, o, NULL, buf, n); return; }
  for (b = f; *b; b++) if (*b == '/') f = b + 1;  /* the file's base name */
  for (i = 0; i < ac->g.nstubs; i++) nup += ac->g.stubs[i].face == SHW_FACE_UP;
  if (o->basis != SHW_BASIS_EDGE) snprintf(tr, sizeof tr, "N = %d", o->N);
  else if (o->nedge < 0) snprintf(tr, sizeof tr, "converged (corner-exact basis)");
  else snprintf(tr, sizeof tr, "corner-exact basis, nedge = %d", o->nedge > 0 ? o->nedge : EDGE_NA_DEFAULT);
  snprintf(buf, n, "cell %.60s: stubs %d up, %d down, 2h = %.3g l, l = %g m, %s", f, nup, ac->g.nstubs - nup, 2 * ac->g.h / ac->g.l,
           ac->g.l, tr);
}

/* The cost model's cell for ac: the paper's cell itself, or one of the same
** plate whose upper stub, as wide as the general cell's widest, has its
** stub area (cost_cell_roots uses the area only; the corner-exact build,
** cost_edge_build, a width and height inside the cell). */
static shw_cell any_cost_cell(const anycell *ac)
{
  shw_cell c = ac->c;
  double area = 0.0;
  int i;
  if (!ac->gen) return c;
  c.w_up = 0.0; c.w_down = c.d_down = 0.0;
  for (i = 0; i < ac->g.nstubs; i++) {
    area += ac->g.stubs[i].w * ac->g.stubs[i].d;
    c.w_up = fmax(c.w_up, ac->g.stubs[i].w);
  }
  c.d_up = c.w_up > 0.0 ? area / c.w_up : 0.0;
  return c;
}

/* ---------------------------------------------------------------------- */
/* Issue 14: physical ranges and grid sizes checked before the work       */
/* ---------------------------------------------------------------------- */

#define CLI_GRIDMAX 10000000.0 /* points of one output grid or table: a VTK file of 1e7 points is ~1 GB of text */

/* SHW_OK if f [Hz] gives 2 pi f h / c_s in [GRD_KHMIN, GRD_KHMAX] for plate
** p (a finite, meaningful result), else SHW_EINPUT naming flag and the
** allowed frequencies. */
static int plate_freq_ok(const shw_plate *p, double f, const char *flag, char *err)
{
  double cs = sqrt(p->mu / p->rho), kh = 2 * PI * f * p->h / cs;
  if (kh >= GRD_KHMIN && kh <= GRD_KHMAX) return SHW_OK;
  return fail(err, SHW_EINPUT, "%s: %g Hz gives 2 pi f h / c_s = %.3g for this plate (allowed [%g, %g]: f in [%.3g, %.3g] Hz)",
              flag, f, kh, GRD_KHMIN, GRD_KHMAX, GRD_KHMIN * cs / (2 * PI * p->h), GRD_KHMAX * cs / (2 * PI * p->h));
}

/* *n = floor(span / step + bias) + 1 points of a grid (the commands' own
** formula), refused naming flag unless 1 <= *n and *n * per <= CLI_GRIDMAX
** (per: values kept per point, e.g. the grid's other dimension). */
static int grid_size(double span, double step, double bias, double per, const char *flag, const char *what, int *n,
                     char *err)
{
  double x = floor(span / step + bias) + 1;
  if (!(x >= 1)) return fail(err, SHW_EINPUT, "%s: %s has no points", flag, what);
  if (!(x * per <= CLI_GRIDMAX))
    return fail(err, SHW_EINPUT, "%s: %s would have %.3g points, more than %.0f", flag, what, x * per, CLI_GRIDMAX);
  *n = (int)x;
  return SHW_OK;
}

/* ---------------------------------------------------------------------- */
/* Issue 14: cost bounds -- an estimate before the work, refused beyond   */
/* --max-memory / --max-time, announced on stderr when long               */
/* ---------------------------------------------------------------------- */

#define COST_MEM_DEFAULT 2048.0  /* MB: --max-memory */
#define COST_TIME_DEFAULT 600.0  /* s: --max-time */
#define COST_ANNOUNCE 10.0       /* s: estimates above this are printed on stderr (not with --quiet) */
/* Nominal rates of one core (2026 x86-64, -O2), calibrated on the issue's
** measurements: roots --N 1000 (480 s) and one 1 m tall stub per frequency
** (45 s); the estimates are meant to be right within a factor of ~3. */
#define COST_CELL_RATE WORK_CELL_RATE /* units n^3 / 3 of Bunch-Kaufman per second, n the order of H (Part 1) */
#define COST_GRADED_RATE 6e10    /* units (M_a + M_b)^3 per step and frequency per second (recalibrated for
                                    issue 20 on make bench's graded, pulse and cg runs: 5x the first value) */
#define COST_EVALS_PER_ROOT 24.0 /* eigenvalue counts per root: bisection, then the polish (measured: 15-20) */
#define COST_PULSE_FACTOR 0.25   /* a pulse's frequencies cost less (PLS_EPS keeps fewer couplings): pulse --tmax 1, 43 min */

/* Refuses (SHW_EINPUT, naming `driver`, the estimate and the limit flag)
** a run estimated to take `secs` seconds or `bytes` bytes beyond the
** limits; announces a long one on stderr.  what: a few words for the
** message. */
static int cost_gate(const cli *a, double secs, double bytes, const char *driver, const char *what, char *err)
{
  double mmax = a->set[F_MAXMEM] ? a->v[F_MAXMEM] : COST_MEM_DEFAULT;
  double tmax = a->set[F_MAXTIME] ? a->v[F_MAXTIME] : COST_TIME_DEFAULT;
  char upto[64] = "";
  if (a->set[F_FMAX] && strcmp(driver, "--fmax") != 0)  /* the number of roots, and so the cost, grows with --fmax */
    snprintf(upto, sizeof upto, " up to --fmax %g Hz", a->v[F_FMAX]);
  if (!(bytes <= mmax * 1e6))
    return fail(err, SHW_EINPUT, "%s: estimated %.3g MB of memory for %s%s, more than --max-memory %g MB (raise it to run anyway)",
                driver, bytes / 1e6, what, upto, mmax);
  if (!(secs <= tmax))
    return fail(err, SHW_EINPUT, "%s: estimated %.3g s (one core) for %s%s, more than --max-time %g s (raise it to run anyway)",
                driver, secs, what, upto, tmax);
  if (!a->set[F_QUIET] && secs > COST_ANNOUNCE)
    msg("shwave %s: %s: estimated %.0f s and %.0f MB", a->cmd, what, secs, bytes / 1e6);
  if (getenv("SHWAVE_COST_REPORT"))  /* make bench and make test compare the estimate with the run */
    msg("shwave %s: cost: estimated %.4g s, %.4g MB (%s)", a->cmd, secs, bytes / 1e6, what);
  return SHW_OK;
}

/* Estimated roots of a cell below fmax at one k: Weyl's law for the cell's
** cross-section A (plate and stubs), A omega^2 / (4 pi c^2), plus one. */
static double cost_cell_roots(const shw_cell *c, double fmax)
{
  double A = c->l * 2 * c->h + c->w_up * c->d_up + c->w_down * c->d_down, w = 2 * PI * fmax;
  return A * w * w / (4 * PI * (c->mu / c->rho)) + 1.0;
}

/* Seconds and bytes of `nsolve` root searches of cell c at truncation
** N (Ns) finding `roots` roots each (< 0: Weyl's estimate below fmax). */
static void cost_cell(const shw_cell *c, int N, int Ns, double fmax, double roots, double nsolve, double *secs, double *bytes)
{
  double n = 2.0 * (2 * N + 1), m = n + 2.0 * ((Ns < 0 ? N : Ns) + 1);
  if (roots < 0) roots = cost_cell_roots(c, fmax);
  if (roots > SHW_MAXROOTS) roots = 0;  /* the library refuses such an fmax after one count: that is the cost */
  *secs = nsolve * COST_EVALS_PER_ROOT * (roots + 1) * n * n * n / 3 / COST_CELL_RATE;
  *bytes = 16.0 * m * m + 8.0 * n * n + 1e6;  /* the complex matched system, H, and a margin */
}

/* Seconds of the determinant samples of --method scan in nsolve root
** searches (fmax / df complex LU factorisations of the matched system of
** order m, 8/3 m^3 real operations each, plus ~60 per root found); 0 for
** the count method. */
static double cost_scan(const shw_cell *c, const shw_opts *o, double nsolve)
{
  double m = 2.0 * (2 * o->N + 1) + 2.0 * ((o->Ns < 0 ? o->N : o->Ns) + 1), df = o->df > 0 ? o->df : o->fmax / 2000;
  double roots = cost_cell_roots(c, o->fmax);
  if (o->method != SHW_METHOD_SCAN) return 0.0;
  if (roots > SHW_MAXROOTS) roots = SHW_MAXROOTS;
  return nsolve * (o->fmax / df + 60 * roots) * 8.0 / 3.0 * m * m * m / COST_CELL_RATE;
}

/* ---- The cell commands' cost (issue 20 item 5): builds and counts -------
** A root search at one k is a build (the corner-exact basis: its series,
** cost_edge_build; the paper's: the overlaps, negligible) and eigenvalue
** counts of a matrix of order n, each cost_eval(n): the factorisation
** n^3/3 and the assembly (20 n^2 + 2000 units: what dominates at N = 3).
** A full search spends COST_EVALS_PER_ROOT counts per root; --converge
** raises the truncation level by level (cost_converged). */
#define COST_EDGE_RATE WORK_EDGE_RATE /* units of cost_edge_build per second (Part 1's work count) */
#define COST_GUIDED_EVALS 8.0    /* counts per root of a level warm-started from the last (converged_edge) */
#define COST_REFINE 8.0          /* band solves of Brent's search for one gap edge (band_extremum), on average */

static double cost_eval(double n) { return work_eval(n); }

/* Seconds of one build of the corner-exact solver of cell c with na
** functions nu = 1/6 (and na/2 of 5/6) up to fm [Hz]: the rows of its direct
** sums (esolver_build's G1, G2, J1, J2), each a row of Bessel functions
** and its rank-one terms, and the reduction.  *near (in/out) gains the
** rows that every count assembles (the near orders and modes). */
static double cost_edge_build(const shw_cell *c, double fm, int na, double *near)
{
  double nf = na + na / 2, W = 2 * PI * fm / sqrt(c->mu / c->rho), zneed = fmax(25.0, 0.5 * (na + 1.0) * (na + 1.0) + 10);
  double G1 = 1 + fmax(W / 0.2, sqrt(W * W + (18.5 / c->h) * (18.5 / c->h))) / (2 * PI / c->l), rows = 0;
  int i;
  for (i = 0; i < 2; i++) {
    double d = i ? c->d_down : c->d_up, w = i ? c->w_down : c->w_up, th, dist, G2, J1, J2;
    if (!(d > 0 && w > 0)) continue;
    th = 2 * PI * w / c->l;
    dist = fabs(th - 2 * PI * floor(th / (2 * PI) + 0.5));
    G2 = fmax(fmax(2 * zneed / w / (2 * PI / c->l), dist > 1e-9 ? 300.0 / dist : 0.0), G1 + 10);
    J1 = 1 + fmax(W / 0.2, sqrt(W * W + (18.5 / d) * (18.5 / d))) / (PI / w);
    J2 = fmax(zneed / (0.5 * PI), J1 + 20);
    rows += 2 * (fmin(G2, 4e5) - G1) + 2 * G1 + 1 + fmin(J2, 4e5) + 1;
    *near += 2 * G1 + 1 + fmin(J1, 4e5);
  }
  return (rows * (40 * nf + 6 * nf * nf) + 300 * nf * nf * nf + 2e5) / COST_EDGE_RATE;
}

/* Seconds and bytes of one k point of cell c with options o: a root search
** below fm [Hz] (all roots: nroot < 0; one band: nroot = its number), or with
** tol > 0 the converged roots (cost_converged's levels). */
static void cost_kpoint(const shw_cell *c, const shw_opts *o, double fm, double nroot, double tol, double *secs,
                        double *bytes)
{
  double R = (nroot < 0 ? cost_cell_roots(c, fm) : fmin(nroot, cost_cell_roots(c, fm))) + 1, s = 0;  /* a band above them: refused */
  if (R > SHW_MAXROOTS) R = SHW_MAXROOTS;  /* Weyl's estimate may be high: at most what is searched before a refusal */
  *bytes = 1e6;
  if (o->basis == SHW_BASIS_EDGE || (o->basis == SHW_BASIS_AUTO && tol > 0)) {  /* auto: edge when converged */
    static const int lev[] = {6, 8, 12, 16, 24, 32};
    int nl = tol <= 0 ? 1 : tol >= 1e-8 ? 2 : tol >= 1e-10 ? 3 : 6, j;
    for (j = 0; j < nl; j++) {
      int na = tol <= 0 ? (o->nedge > 0 ? o->nedge : 8) : lev[j];
      double n = (shw_cell_symmetric(c) ? 1.0 : 2.0) * (na + na / 2), near = 0, b = cost_edge_build(c, fm, na, &near);
      double ev = cost_eval(n) + 2.0 * near * (na + na / 2) * (na + na / 2) / COST_CELL_RATE;  /* + the assembly */
      s += b + (j == 0 ? COST_EVALS_PER_ROOT : COST_GUIDED_EVALS) * R * ev;
    }
  } else if (tol <= 0) {
    double n = 2.0 * (2 * o->N + 1), m = n + 2.0 * ((o->Ns < 0 ? o->N : o->Ns) + 1);
    s = COST_EVALS_PER_ROOT * R * cost_eval(n);
    *bytes = 16.0 * m * m + 8.0 * n * n + 1e6;
  } else {  /* the paper basis' levels N = 20 * 1.25^j up to about 120 (tol / 1e-4)^-0.38 (measured on Fig. 2(a):
               N = 50 at tol 1e-3, 120 at 1e-4, past 370 at 1e-5), at most SHW_CONVERGE_NMAX */
    double Nf = fmin(120.0 * pow(tol / 1e-4, -0.38), SHW_CONVERGE_NMAX), N;
    for (N = 20; N <= Nf; N *= 1.25) {
      double n = 2.0 * (2 * N + 1), m = 2 * n;
      s += 1.4 * COST_EVALS_PER_ROOT * R * cost_eval(n);  /* the levels search wider brackets (measured) */
      *bytes = fmax(*bytes, 16.0 * m * m + 8.0 * n * n + 1e6);
    }
  }
  *secs = s;
}

/* Seconds and bytes of shw_gaps (tol <= 0) or shw_gaps_converged over kpts
** points: the grid's k points, and Brent's search for each gap edge (about
** one gap above every second band below fmax). */
static void cost_gaps(const shw_cell *c, const shw_opts *o, double kpts, double tol, double *secs, double *bytes)
{
  double fs = GAPS_FMAX_MARGIN * o->fmax, s1, b1, s2, b2, edges = cost_cell_roots(c, o->fmax);
  shw_opts ob = *o;
  if (edges > SHW_MAXROOTS) edges = 0;
  cost_kpoint(c, o, fs, -1, tol, &s1, &b1);
  if (tol > 0 && ob.basis != SHW_BASIS_PAPER) { ob.basis = SHW_BASIS_EDGE; ob.nedge = 8; }  /* its K searches */
  cost_kpoint(c, &ob, fs, 0.5 * cost_cell_roots(c, fs), 0, &s2, &b2);  /* one band's search: half the roots */
  *secs = kpts * s1 + edges * (COST_REFINE * s2 + (tol > 0 ? s1 : 0));
  *bytes = fmax(b1, b2) + kpts * cost_cell_roots(c, fs) * sizeof(shw_root);
}

/* Seconds and bytes of nf frequencies of plate p with --M0 (0: 16; the
** corner-exact basis SHW_GRADED_EDGE + n counted like n), both levels M0 and 2 M0: every stub makes two steps coupling M = M0 H / (2h)
** modes of its cross-section (height H) with the bare plate's M0. */
static void cost_plate(const shw_plate *p, int M0, double nf, double *secs, double *bytes)
{
  double m0 = M0 >= SHW_GRADED_EDGE ? (double)(M0 - SHW_GRADED_EDGE) : M0 != 0 ? fabs((double)M0) : SHW_GRADED_M0;
  double units = 0.0, mmax = 0.0, msum = 0.0;
  int i, lev;
  for (lev = 1; lev <= 2; lev++) {
    double mb = m0 * lev;
    for (i = 0; i < p->nstubs; i++) {
      const shw_stub *s = &p->stubs[i];
      double H = 2 * p->h + (s->w_up > 0 ? s->d_up : 0) + (s->w_down > 0 ? s->d_down : 0), M = mb * H / (2 * p->h);
      units += 2 * (M + mb) * (M + mb) * (M + mb);
      if (lev == 2) { mmax = fmax(mmax, M + mb); msum += M * M; }
    }
  }
  *secs = nf * units / COST_GRADED_RATE;
  *bytes = 16.0 * (2 * mmax * mmax + msum) + 1e6;
}

static double cli_K(const cli *a) { return a->set[F_K] ? a->v[F_K] : 1.0; }

/* ---- Help per command (issue 20): FLAGS[] and the two tables below are
** the single source of `shwave --help`, `shwave CMD --help`, the README's
** flag table (`shwave --help=markdown`) and the man page's OPTIONS
** (`shwave --help=man`); make test compares the last two with README.md
** and shwave.1. ---------------------------------------------------------- */

/* A flag's default and meaning for some of its commands, where they are not
** FLAGS[]'s.  help NULL: those commands take the flag only to refuse it
** with a reason, and their help does not list it. */
typedef struct flagvar {
  int id;
  const char *cmds, *dflt, *help;
} flagvar;
static const flagvar FLAGVARS[] = {
  {F_D, "design", "0.005", "the fixed stub height of --grade w"},
  {F_W, "design", "0.005", "the fixed stub width of --grade d, <= l"},
  {F_N, "cg", "8", "truncation of the local cells' band solver: Bloch orders -N..N"},
  {F_N, IFACE, "8", "truncation of the band solver that finds the common gaps: Bloch orders -N..N"},
  {F_FMIN, IFACE, "-", "lowest frequency of a state (none: from 0)"},
  {F_FMAX, IFACE, "500e3", "states are sought in the common gaps below fmax"},
  {F_FIELD, IFACE, "-", "the field of the state at this frequency (an f_Hz of the list) at the cell boundaries (--csv, --svg)"},
  {F_CSV, IFACE, "none", "with --field: CSV x1_m,x2_m,re_u,im_u,abs_u at the cell boundaries x2 = j l, |j| <= 20"},
  {F_SVG, IFACE, "none", "with --field: the largest |u| across the plate at each cell boundary, on a log scale"},
  {F_VTK, IFACE, "none", "with --field: VTK legacy file of the same points (the plate between them drawn as quadrilaterals)"},
  {F_M0, IFACE, "16", "truncation: M0 plate modes at the joint, and 2 M0 for the error bar"},
  {F_NS, "convergence", NULL, NULL},
  {F_FMAX, "graded cbands", "200e3", "last frequency"},
  {F_FMAX, "convergence", "2e6", "the band is sought in [0, fmax)"},
  {F_DF, "graded cbands", "1e3", "frequency step"},
  {F_BASIS, "roots bands", "paper", "paper (the paper's Bloch orders and stub modes) or edge (corner-exact mouth "
                                    "functions); with --converge: edge"},
  {F_BASIS, PLATE, "edge", "edge (corner-exact steps) or paper (cosine modes, extrapolated from M0 and 2 M0)"},
  {F_BASIS, IFACE, "edge", "the cell S-matrix's steps: edge (corner-exact, Part 13b) or paper (cosine modes, Part 13)"},
  {F_BASIS, "convergence", NULL, NULL},
  {F_NEDGE, "convergence table", NULL, NULL},  /* table --basis edge: the columns are nedge = 1..nmax */
  {F_NEDGE, "zak", NULL, NULL},                /* zak uses the paper's basis only */
  {F_KPTS, "zak", "17", "k points of the first grid in [0, 1], 3..513, refined (2 K - 1) until the phases agree"},
  {F_BAND, "convergence", "1", "band number, 1 = lowest"},
  {F_CASE, CBANDS, "-", "the paper's plate 1 or 2: Im k of each of its stubs' own cells"},
  {F_STUBS, CBANDS, "-", "a stub file (graded's): Im k of each stub's own cell"},
  {F_M0, CBANDS, "16", "truncation: 2 M0 plate modes (32 by default)"},
  {F_CYCLES, "cg", "10", "burst length of the time-of-flight runs: sigma = cycles / (4 f0)"},
  {F_XSRC, "cg", "-0.2", "where the time-of-flight bursts enter"},
  {F_TMAX, "cg", "1.5e-3", "signal length of the time-of-flight runs"},
  {F_OUT, "design", "-", "output CSV file, needed (written whole or not at all)"},
  {F_VTK, GRADED, "none", "with --field: VTK legacy file of the field (ParaView)"},
  {F_CSV, GRADED, "none", "with --field: the mid-plane field, CSV x_m,abs_u,re_u,im_u"},
  {F_ETA, GRADED, "0", "shear loss factor E: mu -> mu (1 + i E); adds the column absorbed, the power dissipated (= 1 - R - T)"},
};
#define NFLAGVARS ((int)(sizeof FLAGVARS / sizeof FLAGVARS[0]))

/* Every command: its synopsis, a one-line summary (shwave --help), what it
** writes (shwave CMD --help) and two or three examples (check-readme runs
** them). */
typedef struct cmdhelp {
  const char *name, *usage, *summary, *text, *examples[3];
} cmdhelp;
static const cmdhelp CMDHELP[] = {
  {"roots", "[geometry] [--k K] [--N N | --converge]", "eigenfrequencies at one Bloch wavenumber",
   "Every eigenfrequency in [0, fmax) at k l / pi = --k, ascending: CSV band,f_Hz,parity. With --converge every "
   "root is converged (corner-exact basis; --basis paper: extrapolated to N -> infinity) with an error estimate: "
   "CSV band,f_Hz,parity,err_Hz.",
   {"shwave roots --k 1", "shwave roots --k 0.5 --d-up 0.003 --w-up 0.004 --d-down 0 --N 20 --out one_stub.csv",
    "shwave roots --k 1 --converge --tol 1e-9"}},
  {"table", "[geometry] [--k K] [--nmax 6] [--nhigh M]", "the paper's Tables 1 and 2 layout, in kHz",
   "The roots at --k for the truncations N = 0..nmax (and one more column at --nhigh), aligned by mode: CSV "
   "mode,N0,N1,... in kHz; an empty field where a truncation has no matching root. --basis edge: columns "
   "nedge = 1..nmax.",
   {"shwave table --k 1 --d 0.008 --w 0.005 --nmax 6", "shwave table --k 1 --nmax 6 --nhigh 40 --out table1.csv",
    "shwave table --k 1 --basis edge --nmax 12"}},
  {"bands", "[geometry] [--kpts 51] [--kmin 0] [--kmax 1] [--converge] [--svg FILE]", "band structure over k (Fig. 2)",
   "The roots at --kpts equally spaced k l / pi in [kmin, kmax]: CSV k,band,f_Hz,parity, bands ascending at each k; "
   "--svg draws the band diagram (circles S, triangles A, gaps shaded).",
   {"shwave bands --kpts 51 --out fig2a.csv --svg fig2a.svg", "shwave bands --kpts 51 --d 0.006 --w 0.005 --out fig2c.csv",
    "shwave bands --converge --kpts 11 --out converged.csv --svg converged.svg"}},
  {"gaps", "[geometry] [--kpts 51] [--human]", "absolute band gaps",
   "Each band's extremes over the k grid, refined between grid points; the absolute gaps between them: CSV "
   "lower_Hz,upper_Hz,width_Hz,gap_midgap_ratio, or with --human lines 'gap 1: 132.6-160.2 kHz (18.9%), between "
   "bands 1 and 2'.",
   {"shwave gaps --human", "shwave gaps --kpts 51 --d 0.006 --w 0.005 --out gaps.csv"}},
  {"sweep", "--param P --from A --to B --steps S [geometry] [--kpts 51] [--shard i/n] [--svg FILE]",
   "gap edges against one dimension (Figs. 3, 4)",
   "The absolute gaps at --steps values of --param from --from to --to: CSV param_m,gap,lower_Hz,upper_Hz (gap = i "
   "lies between bands i and i+1); --svg draws them. --shard i/n computes the i-th of n contiguous slices; the "
   "shards concatenated in order, header once, are byte-identical to one run.",
   {"shwave sweep --param w --from 0 --to 0.01 --steps 21 --d 0.005 --out fig4.csv --svg fig4.svg",
    "shwave sweep --param d --from 0 --to 0.008 --steps 81 --w 0.005 --shard 3/8 --out part3.csv"}},
  {"mode", "--band n [geometry] [--k K] [--res 101] [--vtk FILE] [--csv FILE] [--svg FILE]",
   "mode shape of one band at one k",
   "The mode shape of band --band at --k, normalised to max |u| = 1: standard output CSV band,k,f_Hz,parity; --vtk "
   "(ParaView), --csv x1_m,x2_m,re_u,im_u,abs_u and --svg (a map with a colour bar) write the field.",
   {"shwave mode --k 1 --band 1 --vtk mode.vtk --svg mode.svg", "shwave mode --k 0.5 --band 3 --res 51 --csv mode.csv"}},
  {"convergence", "[geometry] [--k K] [--band 1] [--svg FILE]", "one band's error against the number of unknowns",
   "The error of band --band at --k for the paper's basis (N = 1..128) and the corner-exact basis (nedge = 1..16), "
   "against the corner-exact value at nedge = 24: CSV basis,truncation,unknowns,f_Hz,rel_error; --svg draws it on "
   "log-log axes.",
   {"shwave convergence --k 1 --band 1 --out convergence.csv --svg convergence.svg",
    "shwave convergence --k 0.5 --band 2 --d 0.006 --w 0.005"}},
  {"graded", "(--case 1|2 | --stubs FILE) [--fmin F] [--fmax F] [--df F] [--field F] [--stop FILE] [--map FILE] [--svg FILE]",
   "the finite graded plate (Figs. 6-8)",
   "The response from --fmin to --fmax in steps of --df: CSV f_Hz,A,B,C,D,E,R,T, |u|/|u_inc| on the mid-plane at "
   "the receivers (--receivers: u_at_<x>m columns) and the reflected and transmitted power fractions. --field F: "
   "the field at the one frequency F (--vtk, --csv, --svg). --stop FILE: CSV f_Hz,x_stop_m,x_stop_pred_m, where "
   "each frequency stops (simulated, predicted). --map FILE: CSV f_Hz,x_m,abs_u, |u|/|u_inc| along the mid-plane at every "
   "frequency (--svg: the heat map; a rainbow's stops, an interface's localised states).",
   {"shwave graded --case 1 --fmin 50e3 --fmax 150e3 --df 5e3 --out response.csv --svg response.svg",
    "shwave graded --case 2 --field 120e3 --svg field.svg --csv field.csv",
    "shwave graded --case 1 --fmin 100e3 --fmax 200e3 --df 10e3 --stop stop.csv --out response.csv"}},
  {"pulse", "(--case 1|2 | --stubs FILE) --f0 F --tmax T [--cycles 5] [--x-source -1] [--snapshots t1,...]",
   "a Gaussian tone burst through the graded plate (Figs. 9-10)",
   "The burst s(t) = exp(-(t - t0)^2 / (2 sigma^2)) sin(2 pi f0 (t - t0)), sigma = cycles / (4 f0), t0 = 5.2565 "
   "sigma, entering as SH0 at x2 = --x-source, by Fourier synthesis over [f0 - 3.35 f0 / cycles, f0 + 3.35 f0 / "
   "cycles] with period 4 tmax: CSV t_s,incident,u_at_<x>m,... (u on the mid-plane at the receivers). "
   "--snapshots t1,...: --out gets x_m,u_at_<t>s,... instead; --vtk-series P the 2-D field.",
   {"shwave pulse --case 1 --f0 150e3 --tmax 1e-3 --out pulse.csv --svg pulse.svg",
    "shwave pulse --case 2 --f0 100e3 --tmax 1e-3 --snapshots 2e-4,4e-4 --out snapshots.csv"}},
  {"cg", "(--case 1|2 | --stubs FILE) --freqs f1,f2,... [--N 8]", "group velocity along the graded plate (Fig. 11)",
   "One row per stub and --freqs value: CSV x_m,f_Hz,cg_local_mps,cg_tof_mps, the local cell's Bloch group "
   "velocity and dx/dt of the envelope peak of a burst between neighbouring stubs (empty: in a gap, or stopped).",
   {"shwave cg --case 1 --freqs 100e3,150e3 --out cg.csv --svg cg.svg", "shwave cg --case 2 --freqs 120e3 --out cg2.csv"}},
  {"design", "(--target FILE | --linear F1:X1,F2:X2) [--grade d|w] [--n-stubs 100] [--stubs-out FILE]",
   "a rainbow: the stub profile from a wanted stop map",
   "The stub profile whose frequencies stop where --target or --linear wants (the local gap-edge rule, then "
   "corrections by the exact simulation): CSV f_Hz,x_target_m,x_stop_m,x_stop_pred_m, --stubs-out FILE (a graded "
   "--stubs file), --svg; the residual on stderr.",
   {"shwave design --linear 80e3:0.70,120e3:0.30 --out design.csv --stubs-out stubs.csv --svg design.svg",
    "shwave design --grade w --d 0.005 --dmax 0.006 --linear 90e3:0.7,110e3:0.3 --out design_w.csv"}},
  {"cbands", "[geometry] [--fmin F] [--fmax F] [--df F] [--modes 4] [--eta E] | (--case 1|2 | --stubs FILE)",
   "complex band structure of a cell at real frequencies",
   "The --modes least evanescent forward Bloch waves of one cell at each frequency from --fmin to --fmax: CSV "
   "f_Hz,mode,re_kl_over_pi,im_k_per_m,parity,flux (evanescent ones too; --eta: with loss), --svg Re k and Im k. "
   "With --case or --stubs: CSV x_m,f_Hz,im_k_per_m of every stub's own cell, --svg the heat map Im k(f, x2).",
   {"shwave cbands --fmin 100e3 --fmax 200e3 --df 2e3 --out cbands.csv --svg cbands.svg",
    "shwave cbands --case 1 --df 5e3 --out imk.csv --svg imk.svg",
    "shwave cbands --eta 0.01 --fmin 120e3 --fmax 180e3 --df 5e3 --modes 2"}},
  {"zak", "[geometry] [--bands 6] [--kpts 17]", "Zak phases of the bands and the Zak sums of the gaps",
   "The Zak phase (the Berry phase across the zone, origin at the cell's centre) of each of the lowest --bands "
   "bands: CSV band,zak_over_pi,f_min_Hz,f_max_Hz,parity_k0,parity_k1, then gap,lower_Hz,upper_Hz,"
   "zak_sum_over_pi_mod2 of every gap below the last band. A cell mirror-symmetric about x2 = 0 gets exactly 0 or 1 "
   "and the parities of its modes at k = 0 and pi/l; a band that touches or crosses its neighbour gets an empty "
   "phase and a note on stderr.",
   {"shwave zak --out zak.csv", "shwave zak --cell data/cells/dimer.csv --bands 6 --out dimer.csv"}},
  {"interface", "--left FILE --right FILE [--fmin F1] [--fmax F2] [--M0 16] [--basis edge|paper] [--field F --csv|--vtk|--svg FILE]",
   "interface states between two lattices",
   "Every state bound to the joint of a plate of --left cells (x2 < 0) and a plate of --right cells (x2 > 0), "
   "joined at a cell boundary, in every common gap of the two below --fmax: CSV f_Hz,err_Hz,gap_lower_Hz,"
   "gap_upper_Hz,decay_left_per_m,decay_right_per_m (err_Hz: the state at M0 against 2 M0 plate modes; the decay "
   "rates Im k of each side's least evanescent Bloch wave). The cell S-matrix is cascaded from corner-exact steps "
   "(--basis edge, graded's; --M0 32 for about 1e-9) or from cosine-mode ones (paper, cbands'). Complete: the eigenphases of the unitary W(f) = U_A^H U_B "
   "of the two sides' decaying waves fall monotonically, and every pass through 0 is a state. The cell files share "
   "the plate (--l, --h, --mu, --rho); stubs of another material are refused. --field F: the field of the state at F "
   "(at 2 M0) at the cell boundaries within 20 cells of the joint (--csv, --vtk, --svg).",
   {"shwave interface --left data/cells/dimer.csv --right data/cells/dimer_far.csv --fmax 350e3 --out states.csv",
    "shwave interface --left data/cells/dimer.csv --right data/cells/dimer.csv --fmax 350e3",
    "shwave interface --left data/cells/dimer.csv --right data/cells/dimer_far.csv --field 138917.811073 --svg state.svg"}},
};
#define NCMDHELP ((int)(sizeof CMDHELP / sizeof CMDHELP[0]))
#define HELP_WIDTH 100

/* The variant of flag id for command cmd, or NULL (FLAGS[]'s own). */
static const flagvar *flag_var(int id, const char *cmd)
{
  int i;
  for (i = 0; cmd && i < NFLAGVARS; i++) {
    flagdef probe;
    probe.cmds = FLAGVARS[i].cmds;
    if (FLAGVARS[i].id == id && cmd_takes(&probe, cmd)) return &FLAGVARS[i];
  }
  return NULL;
}

/* 1 if command cmd lists flag id in its help (takes it, not only to refuse it). */
static int flag_listed(int id, const char *cmd)
{
  const flagvar *v = flag_var(id, cmd);
  return cmd_takes(&FLAGS[id], cmd) && !(v && !v->help);
}

/* The allowed values of a flag, as --help shows them. */
static void allowed_text(const flagdef *fd, char *buf, size_t len)
{
  if (fd->kind == 'd' || fd->kind == 'i') range_text(fd, buf, len);
  else snprintf(buf, len, fd->kind == 'b' ? "switch" : "text");
}

/* Writes text from column col on, words wrapped at HELP_WIDTH, continued
** lines indented by indent; ends the line.  A '\001' is a space that does
** not break. */
static void help_wrap(FILE *fp, const char *text, int col, int indent)
{
  const char *p = text;
  int first = 1;
  while (*p == ' ') p++;
  while (*p) {
    size_t w = strcspn(p, " ");
    if (!first && col + 1 + (int)w > HELP_WIDTH) { fprintf(fp, "\n%*s", indent, ""); col = indent; }
    else if (!first) { fputc(' ', fp); col++; }
    for (; w > 0; w--, p++, col++) fputc(*p == '\001' ? ' ' : *p, fp);  /* \001: a space that does not break */
    first = 0;
    while (*p == ' ') p++;
  }
  fputc('\n', fp);
}

/* A space-separated command list as "a, b, c". */
static void cmds_text(const char *cmds, char *buf, size_t len)
{
  size_t o = 0;
  for (; *cmds && o + 3 < len; cmds++) {
    if (*cmds == ' ') { buf[o++] = ','; buf[o++] = ' '; }
    else buf[o++] = *cmds;
  }
  buf[o] = '\0';
}

/* The commands that take flag id with FLAGS[]'s own default and meaning. */
static void flag_plain_cmds(int id, char *buf, size_t len)
{
  int i;
  buf[0] = '\0';
  for (i = 0; i < NCMDHELP; i++)
    if (cmd_takes(&FLAGS[id], CMDHELP[i].name) && !flag_var(id, CMDHELP[i].name) && strlen(buf) + 16 < len)
      snprintf(buf + strlen(buf), len - strlen(buf), "%s%s", buf[0] ? ", " : "", CMDHELP[i].name);
}

/* `shwave --help`: the commands; `shwave CMD --help`: CMD's own flags with
** its own defaults, and its examples. */
static void print_help(const char *cmd)
{
  int i, ic = -1;
  char rng[96], line[512];
  for (i = 0; cmd && i < NCMDHELP; i++)
    if (strcmp(CMDHELP[i].name, cmd) == 0) ic = i;
  if (ic < 0) {
    printf("shwave %s -- SH waves in a plate with periodic stubs\n\n", SHW_VERSION);
    printf("usage: shwave COMMAND [--flag value ...]    (--flag=value also works)\n"
           "       shwave COMMAND --help                (its flags, defaults and examples)\n"
           "       shwave --help | --version\n\ncommands:\n");
    for (i = 0; i < NCMDHELP; i++) {
      printf("  %-13s", CMDHELP[i].name);
      help_wrap(stdout, CMDHELP[i].summary, 15, 15);
    }
    printf("\nThe default cell is the paper's: aluminium, l = 0.01 m, 2h = 0.5 l, stubs d = w = 0.2 l on both\n"
           "faces. SI units throughout; a new --l rescales the default geometry. Every flag of every command:\n"
           "shwave --help=markdown (the README's table) or --help=man (the manual's OPTIONS).\n");
  } else {
    const cmdhelp *h = &CMDHELP[ic];
    printf("shwave %s %s -- %s\n\n", SHW_VERSION, h->name, h->summary);
    snprintf(line, sizeof line, "usage: shwave %s %s", h->name, h->usage);
    help_wrap(stdout, line, 0, 6);
    printf("\n");
    help_wrap(stdout, h->text, 0, 0);
    printf("\nflags (SI units; a new --l rescales the default geometry):\n");
    for (i = 0; i < NFLAGS; i++) {
      const flagdef *fd = &FLAGS[i];
      const flagvar *v = flag_var(i, h->name);
      int col;
      if (!flag_listed(i, h->name)) continue;
      allowed_text(fd, rng, sizeof rng);
      for (col = 0; rng[col]; col++) if (rng[col] == ' ') rng[col] = '\001';  /* the range is not broken */
      col = printf("  --%-10s %-6s default %-10s ", fd->name, fd->unit, v ? v->dflt : fd->dflt);
      snprintf(line, sizeof line, "%s%s%s", v ? v->help : fd->help, fd->kind == 's' ? "" : "; ", fd->kind == 's' ? "" : rng);
      help_wrap(stdout, line, col, 41);
    }
    printf("\nexamples:\n");
    for (i = 0; i < 3 && h->examples[i]; i++) {
      printf("  ");
      help_wrap(stdout, h->examples[i], 2, 6);
    }
  }
  printf("\nexit status: 0 success, 2 bad input, 3 numerical failure, 4 out of memory\n");
}

/* Writes s for troff: '-' as \-, '\' as \e, a leading '.' or '\'' guarded. */
static void man_text(FILE *fp, const char *s)
{
  if (*s == '.' || *s == '\'') fputs("\\&", fp);
  for (; *s; s++) {
    if (*s == '-') fputs("\\-", fp);
    else if (*s == '\\') fputs("\\e", fp);
    else fputc(*s, fp);
  }
}

/* `shwave --help=man`: the OPTIONS entries of shwave.1, one per flag;
** `--help=markdown`: the README's flag table. */
static void print_help_doc(int man)
{
  int i, j;
  char rng[96], plain[512], vc[128];
  if (!man) printf("| flag | unit | default | allowed | commands | meaning |\n|---|---|---|---|---|---|\n");
  for (i = 0; i < NFLAGS; i++) {
    const flagdef *fd = &FLAGS[i];
    allowed_text(fd, rng, sizeof rng);
    flag_plain_cmds(i, plain, sizeof plain);
    if (man) {
      const char *meta = fd->unit[0] != '-' ? fd->unit : fd->kind == 'i' ? "n" : fd->kind == 'd' ? "x" : "text";
      printf(".TP\n");
      if (fd->kind == 'b') { printf(".B \\-\\-"); man_text(stdout, fd->name); printf("\n"); }
      else { printf(".BI \\-\\-"); man_text(stdout, fd->name); printf(" \" "); man_text(stdout, meta); printf("\"\n"); }
      if (plain[0]) {
        printf("\\fB"); man_text(stdout, plain); printf("\\fP: ");
        man_text(stdout, fd->help); printf("; default "); man_text(stdout, fd->dflt); printf(".\n");
      }
      for (j = 0; j < NFLAGVARS; j++)
        if (FLAGVARS[j].id == i && FLAGVARS[j].help) {
          cmds_text(FLAGVARS[j].cmds, vc, sizeof vc);
          printf("\\fB"); man_text(stdout, vc); printf("\\fP: ");
          man_text(stdout, FLAGVARS[j].help); printf("; default "); man_text(stdout, FLAGVARS[j].dflt); printf(".\n");
        }
      if (fd->kind != 's') { printf("Allowed: "); man_text(stdout, rng); printf(".\n"); }
    } else {
      printf("| `--%s` | %s | %s | %s | %s | ", fd->name, fd->unit, fd->dflt, rng, plain[0] ? plain : "-");
      printf("%s", fd->help);
      for (j = 0; j < NFLAGVARS; j++)
        if (FLAGVARS[j].id == i && FLAGVARS[j].help) {
          cmds_text(FLAGVARS[j].cmds, vc, sizeof vc);
          printf("<br>%s: %s (default %s)", vc, FLAGVARS[j].help, FLAGVARS[j].dflt);
        }
      printf(" |\n");
    }
  }
}


/* ---- Library messages in the command line's words (issue 12) ---------- */
#include <ctype.h>
/* The library names its parameters (fmax, nmax, tol); the command line
** names its flags.  Replaces each whole-word `param` in err by `flag`
** (e.g. "nmax" by "--nlimit"), as far as SHW_ERRLEN allows. */
static void cli_param_to_flag(char *err, const char *param, const char *flag)
{
  char out[SHW_ERRLEN];
  size_t n = strlen(param), o = 0;
  const char *p = err;
  if (!err) return;
  while (*p && o + 1 < sizeof out) {
    int word = strncmp(p, param, n) == 0 && (p == err || !(isalnum((unsigned char)p[-1]) || p[-1] == '_' || p[-1] == '-')) &&
               !(isalnum((unsigned char)p[n]) || p[n] == '_');
    if (word && o + strlen(flag) + 1 < sizeof out) {
      memcpy(out + o, flag, strlen(flag));
      o += strlen(flag);
      p += n;
    } else
      out[o++] = *p++;
  }
  out[o] = '\0';
  memcpy(err, out, o + 1);
}

/* roots: CSV band,f_Hz,parity at one k. */
static int cmd_roots(const cli *a, char *err)
{
  anycell ac;
  shw_cell c;
  shw_opts o;
  shw_root *r;
  shw_info info;
  outfile of;
  int n, i, rc;
  if ((rc = cli_anycell(a, &ac, &o, err)) != SHW_OK) return rc;
  c = any_cost_cell(&ac);
  if (a->set[F_CONVERGE]) {
    if (a->set[F_N] || a->set[F_NS] || a->set[F_METHOD] || a->set[F_NEDGE])
      return fail(err, SHW_EINPUT, "--converge chooses the truncation itself: drop --N, --Ns, --nedge and --method");
    if (a->set[F_NLIMIT] && o.basis == SHW_BASIS_EDGE)
      return fail(err, SHW_EINPUT, "--nlimit is the paper basis' N limit: it goes with --basis paper");
    {  /* the levels that tol needs (estimated), at most up to --nlimit's */
      double secs, bytes, tol = a->set[F_TOL] ? a->v[F_TOL] : 1e-7;
      cost_kpoint(&c, &o, 1.05 * o.fmax, -1, tol, &secs, &bytes);
      if (a->set[F_NLIMIT]) {
        double s1, b1;
        cost_cell(&c, (int)a->v[F_NLIMIT], -1, o.fmax, -1, 1, &s1, &b1);
        secs = fmin(secs, 3 * s1);
        bytes = fmin(bytes, b1);
      }
      if ((rc = cost_gate(a, secs, bytes, a->set[F_TOL] ? "--tol" : "--converge", "the levels of --converge", err)) != SHW_OK) return rc;
    }
    rc = any_converged(&ac, cli_K(a), &o, a->set[F_TOL] ? a->v[F_TOL] : SHW_CONVERGE_TOL,
                       a->set[F_NLIMIT] ? (int)a->v[F_NLIMIT] : SHW_CONVERGE_NMAX, &r, &n, &info, err);
    if (rc != SHW_OK) { cli_param_to_flag(err, "nmax", "--nlimit"); cli_param_to_flag(err, "tol", "--tol"); }
  } else {
    if (a->set[F_TOL] || a->set[F_NLIMIT]) return fail(err, SHW_EINPUT, "--tol and --nlimit need --converge");
    {
      double secs, bytes;
      cost_kpoint(&c, &o, o.fmax, -1, 0, &secs, &bytes);
      secs += cost_scan(&c, &o, 1);
      if ((rc = cost_gate(a, secs, bytes, o.method == SHW_METHOD_SCAN ? "--df" : o.basis == SHW_BASIS_EDGE ? "--fmax" : "--N",
                          "the root search", err)) != SHW_OK)
        return rc;
    }
    rc = any_roots(&ac, cli_K(a), &o, &r, &n, &info, err);
  }
  if (rc != SHW_OK) return rc;
  if ((rc = out_open(&of, a->s[F_OUT], "--out", err)) != SHW_OK) { free(r); return rc; }
  if (a->set[F_CONVERGE]) {
    fprintf(of.f, "band,f_Hz,parity,err_Hz\n");
    for (i = 0; i < n; i++) fprintf(of.f, "%d,%.12g,%c,%.3g\n", i + 1, r[i].f, r[i].parity, r[i].err);
    if (a->set[F_QUIET]) ;
    else if (o.basis == SHW_BASIS_EDGE)
      msg_later("shwave roots: converged with %d + %d mouth functions per stub", info.N, info.N / 2);
    else msg_later("shwave roots: extrapolated from N = 20 .. %d", info.N);
  } else {
    fprintf(of.f, "band,f_Hz,parity\n");
    for (i = 0; i < n; i++) fprintf(of.f, "%d,%.12g,%c\n", i + 1, r[i].f, r[i].parity);
  }
  free(r);
  if (!a->set[F_QUIET] && o.method == SHW_METHOD_SCAN)
    msg_later("shwave: scan step df = %.6g Hz, %d determinant evaluations", info.df, info.nevals);
  return out_close(&of, "--out", err);
}

/* Relative mismatch of two frequencies, for aligning table columns. */
static double rel_gap(double x, double y)
{
  double s = fabs(x) + fabs(y);
  return s > 0 ? fabs(x - y) / s : 0.0;
}

/* Assigns the n roots r (ascending) to distinct rows of the reference
** column ref (m >= n roots, ascending), keeping the order and minimising the
** summed relative mismatch, with parities forced to agree.  row[i] (out) is
** the row of root i.  Returns SHW_OK or SHW_ENOMEM. */
static int align_column(const shw_root *r, int n, const shw_root *ref, int m, int *row)
{
  double *D = malloc(sizeof(double) * (n + 1) * (m + 1));
  int i, p;
  if (!D) return SHW_ENOMEM;
  for (p = 0; p <= m; p++) D[p] = 0.0;
  for (i = 1; i <= n; i++) {
    D[i * (m + 1)] = DBL_MAX;
    for (p = 1; p <= m; p++) {
      double skip = D[i * (m + 1) + p - 1], take = D[(i - 1) * (m + 1) + p - 1];
      if (take < DBL_MAX)
        take += rel_gap(r[i - 1].f, ref[p - 1].f) + (r[i - 1].parity != ref[p - 1].parity ? 1e3 : 0.0);
      D[i * (m + 1) + p] = skip < take ? skip : take;
    }
  }
  for (i = n, p = m; i > 0; p--) { /* trace back */
    if (D[i * (m + 1) + p] == D[i * (m + 1) + p - 1] && p > i) continue;
    row[i - 1] = p - 1;
    i--;
  }
  free(D);
  return SHW_OK;
}

/* table: the cost of the ncol columns (truncations Ncol) of cell c under
** the gate.  Returns a status naming --nhigh or --nmax. */
static int table_cost_ok(const cli *a, const shw_cell *c, const shw_opts *o, const int *Ncol, int ncol, char *err)
{
  double secs = 0, bytes = 0, s1, b1;
  int j;
  for (j = 0; j < ncol; j++) {
    shw_opts oj = *o;
    if (o->basis == SHW_BASIS_EDGE) oj.nedge = Ncol[j];
    else { oj.N = Ncol[j]; oj.Ns = a->set[F_NS] ? o->Ns : -1; }
    cost_kpoint(c, &oj, o->fmax, -1, 0, &s1, &b1);
    secs += s1 + cost_scan(c, &oj, 1);
    bytes = fmax(bytes, b1);
  }
  return cost_gate(a, secs, bytes, a->set[F_NHIGH] ? "--nhigh" : "--nmax", "the table's columns", err);
}

/* table --out: CSV mode,N<n>... (E<n>... for the edge basis) in kHz, nrow
** rows; column j's root q goes to row rows[j][q] (none: an empty cell).
** Returns a status. */
static int table_write(const cli *a, int edge, int ncol, const int *Ncol, shw_root *const *r, const int *nr, int *const *rows,
                       int nrow, char *err)
{
  outfile of;
  int i, j, q, rc;
  if ((rc = out_open(&of, a->s[F_OUT], "--out", err)) != SHW_OK) return rc;
  fprintf(of.f, "mode");
  for (j = 0; j < ncol; j++) fprintf(of.f, edge ? ",E%d" : ",N%d", Ncol[j]);
  fprintf(of.f, "\n");
  for (i = 0; i < nrow; i++) {
    fprintf(of.f, "%d", i + 1);
    for (j = 0; j < ncol; j++) {
      fputc(',', of.f);
      for (q = 0; q < nr[j]; q++)
        if (rows[j][q] == i) { fprintf(of.f, "%.12g", r[j][q].f / 1e3); break; }
    }
    fprintf(of.f, "\n");
  }
  return out_close(&of, "--out", err);
}

/* table: the paper's Table 1/2 layout, CSV mode,N0,...,Nnmax[,Nhigh] (kHz),
** rows aligned on the column with the most roots. */
static int cmd_table(const cli *a, char *err)
{
  anycell ac;
  shw_cell c;
  shw_opts o;
  int nmax = a->set[F_NMAX] ? (int)a->v[F_NMAX] : 6, ncol, j, rc = SHW_OK, ref = 0, nrow;
  int Ncol[64], nr[64] = {0}, *rows[64];
  shw_root *r[64];
  int edge;
  if ((rc = cli_anycell(a, &ac, &o, err)) != SHW_OK) return rc;
  c = any_cost_cell(&ac);
  edge = o.basis == SHW_BASIS_EDGE;  /* columns: nedge = 1..nmax (and --nhigh) instead of N */
  if (edge && a->set[F_NEDGE]) return fail(err, SHW_EINPUT, "table --basis edge: the columns are nedge = 1..--nmax; drop --nedge");
  if (edge && (nmax > 32 || (a->set[F_NHIGH] && (a->v[F_NHIGH] < 1 || a->v[F_NHIGH] > 32))))
    return fail(err, SHW_EINPUT, "table --basis edge: --nmax and --nhigh count mouth functions, in [1, 32]");
  ncol = edge ? (nmax > 0 ? nmax : 1) : nmax + 1;
  for (j = 0; j < ncol; j++) Ncol[j] = edge ? j + 1 : j;
  if (a->set[F_NHIGH]) Ncol[ncol++] = (int)a->v[F_NHIGH];
  for (j = 0; j < ncol; j++) { r[j] = NULL; rows[j] = NULL; nr[j] = 0; }
  if ((rc = table_cost_ok(a, &c, &o, Ncol, ncol, err)) != SHW_OK) return rc;
  for (j = 0; j < ncol && rc == SHW_OK; j++) {
    shw_opts oj = o;
    if (edge) oj.nedge = Ncol[j];
    else oj.N = Ncol[j];
    if (a->set[F_NS]) oj.Ns = o.Ns;
    if (!a->set[F_QUIET]) msg("shwave table: %s = %d", edge ? "nedge" : "N", Ncol[j]);
    rc = any_roots(&ac, cli_K(a), &oj, &r[j], &nr[j], NULL, err);
  }
  for (j = 0; j < ncol && rc == SHW_OK; j++)
    if (nr[j] > nr[ref] || (nr[j] == nr[ref] && Ncol[j] > Ncol[ref])) ref = j;
  nrow = (rc == SHW_OK) ? nr[ref] : 0;
  for (j = 0; j < ncol && rc == SHW_OK; j++) {
    rows[j] = malloc(sizeof(int) * (nr[j] + 1));
    if (!rows[j] || align_column(r[j], nr[j], r[ref], nrow, rows[j]) != SHW_OK)
      rc = fail(err, SHW_ENOMEM, "out of memory");
  }
  if (rc == SHW_OK) rc = table_write(a, edge, ncol, Ncol, r, nr, rows, nrow, err);
  for (j = 0; j < ncol; j++) { free(r[j]); free(rows[j]); }
  return rc;
}

/* Progress on stderr every tenth of the work (not with --quiet). */
static void progress(const cli *a, const char *what, int done, int total)
{
  if (a->set[F_QUIET] || total < 10) return;
  if (done == total || (done * 10) / total != ((done - 1) * 10) / total)
    msg("shwave %s: %d/%d", what, done, total);
}

static int cli_kgrid(const cli *a, int *kpts, double *kmin, double *kmax, char *err)
{
  *kpts = a->set[F_KPTS] ? (int)a->v[F_KPTS] : 51;
  *kmin = a->set[F_KMIN] ? a->v[F_KMIN] : 0.0;
  *kmax = a->set[F_KMAX] ? a->v[F_KMAX] : 1.0;
  if (!(*kmin < *kmax)) return fail(err, SHW_EINPUT, "--kmin must be below --kmax (got %g, %g)", *kmin, *kmax);
  return SHW_OK;
}

static const char *parity_color(char p) { return p == 'S' ? "#1f5fbf" : p == 'A' ? "#c0392b" : "#222222"; }

/* The program's own line reading (the library's stub file reader has its
** like in Part 13).  cli_chomp removes trailing CR, LF, blanks. */
static void cli_chomp(char *s)
{
  size_t n = strlen(s);
  while (n > 0 && (s[n - 1] == '\n' || s[n - 1] == '\r' || s[n - 1] == ' ' || s[n - 1] == '\t'))
    s[--n] = '\0';
}

/* cli_getline: one line, with its '\n', into buf (size bytes, NUL-terminated);
** *nul (out) = 1 if the line holds a NUL byte.  Returns the number of
** bytes read (size - 1 without a '\n': the line is longer), 0 at the end. */
static size_t cli_getline(FILE *fp, char *buf, size_t size, int *nul)
{
  size_t n = 0;
  int c;
  *nul = 0;
  while (n + 1 < size && (c = getc(fp)) != EOF) {
    if (c == '\0') *nul = 1;
    buf[n++] = (char)c;
    if (c == '\n') break;
  }
  buf[n] = '\0';
  return n;
}

/* Reads the points of --overlay: a header line, then k,f_Hz (more columns
** are ignored).  *pk, *pf (out) are malloc'ed.  Returns a status code with
** a message naming the flag and the line. */
static int read_overlay(const char *path, double **pk, double **pf, int *np, char *err)
{
  FILE *f = (errno = 0, fopen(path, "rb"));
  char line[1024];
  int n = 0, cap = 0, ln = 0, nul, bands_csv = 0, header = 1;
  size_t len;
  double *k = NULL, *fr = NULL;
  if (!f) return fail(err, SHW_EINPUT, "--overlay: cannot read '%s': %s", path, errno ? strerror(errno) : "fopen failed");
  while ((len = cli_getline(f, line, sizeof line, &nul)) > 0) {
    const char *e1, *e2, *q;
    double x = 0, y = 0, band;
    int bad;
    ln++;
    if (nul || (len == sizeof line - 1 && line[len - 1] != '\n')) {
      fclose(f); free(k); free(fr);
      return fail(err, SHW_EINPUT, "--overlay: %s line %d: %s", path, ln, nul ? "a NUL byte (not a text file?)" : "longer than 1022 characters");
    }
    if (line[0] == '#' || line[strspn(line, " \t\r\n")] == '\0') continue;
    if (header) {  /* the first other line; "k,band,f_Hz...": the output of bands itself */
      bands_csv = strncmp(line, "k,band,f_Hz", 11) == 0;
      header = 0;
      continue;
    }
    for (q = line; *q == ' ' || *q == '\t'; q++) ;
    bad = num_read(q, &x, &e1) != NUM_OK;
    if (!bad && bands_csv && *e1 == ',') {  /* skip the band column */
      bad = num_read(e1 + 1, &band, &e2) != NUM_OK;
      e1 = e2;
    }
    if (bad || *e1 != ',') { fclose(f); free(k); free(fr); return fail(err, SHW_EINPUT, "--overlay: %s line %d: expected k,f_Hz", path, ln); }
    for (q = e1 + 1; *q == ' ' || *q == '\t'; q++) ;
    if (num_read(q, &y, &e2) != NUM_OK || fabs(x) > 1e6 || fabs(y) > 1e15 || (*e2 != ',' && *e2 != '\r' && *e2 != '\n' && *e2 != '\0')) {
      fclose(f); free(k); free(fr);
      return fail(err, SHW_EINPUT, "--overlay: %s line %d: expected k,f_Hz", path, ln);
    }
    if (n == cap) {
      double *nk = realloc(k, sizeof(double) * (cap ? 2 * cap : 64)), *nf;
      if (!nk) { fclose(f); free(k); free(fr); return fail(err, SHW_ENOMEM, "out of memory"); }
      k = nk;
      nf = realloc(fr, sizeof(double) * (cap ? 2 * cap : 64));
      if (!nf) { fclose(f); free(k); free(fr); return fail(err, SHW_ENOMEM, "out of memory"); }
      fr = nf;
      cap = cap ? 2 * cap : 64;
    }
    k[n] = x; fr[n] = y; n++;
  }
  if (ferror(f)) {  /* e.g. a directory: fopen succeeds, reading fails */
    fclose(f); free(k); free(fr);
    return fail(err, SHW_EINPUT, "--overlay: cannot read '%s': %s", path, strerror(errno));
  }
  fclose(f);
  *pk = k; *pf = fr; *np = n;
  return SHW_OK;
}

/* The bands of a band diagram into g: for each parity (S and A when np = 2,
** '-' otherwise) a line joining its i-th root r[j][.] across the kpts
** values of k (n[j] roots at k_j), with a marker at each; x, y, ok are work
** of kpts entries. */
static void bands_svg_lines(svg *g, int np, int kpts, double kmin, double kmax, shw_root **r, const int *n, double *x, double *y,
                            int *ok)
{
  static const char pars[2] = {'S', 'A'};
  int p, i, j;
  for (p = 0; p < np; p++) {
    char par = np == 2 ? pars[p] : '-';
    for (i = 0;; i++) {  /* the i-th root of parity par at each k */
      int any = 0;
      for (j = 0; j < kpts; j++) {
        int q, cnt = 0;
        ok[j] = 0;
        x[j] = kmin + (kmax - kmin) * j / (kpts - 1.0);
        for (q = 0; q < n[j]; q++)
          if (r[j][q].parity == par && cnt++ == i) { y[j] = r[j][q].f / 1e3; ok[j] = 1; any = 1; break; }
      }
      if (!any) break;
      svg_line(g, kpts, x, y, ok, parity_color(par), 1.4);
      for (j = 0; j < kpts; j++) if (ok[j]) svg_marker(g, x[j], y[j], par, parity_color(par));
    }
  }
}

/* Two roots of a general cell this close (relative) are drawn as an equal
** pair in its band diagram (a glide cell's are equal to ~1e-13). */
#define SHW_PAIR_REL 1e-9
#define PAIR_COLOR "#e67e22"

/* The band diagram (the paper's Fig. 2): lines joining the j-th root of
** each parity across k, S circles and A triangles, gaps shaded; the
** --overlay points (e.g. a finite-element solution) as black crosses. */
static int bands_svg(const cli *a, const anycell *c, const shw_opts *o, int kpts, double kmin, double kmax,
                     shw_root **r, const int *n, shw_keep *keep, char *err)
{
  outfile of;
  svg g;
  shw_gap *G = NULL;
  int ng = 0, rc, i, np = any_symmetric(c) ? 2 : 1;
  char sub[256], buf[96];
  double *x = malloc(sizeof(double) * kpts), *y = malloc(sizeof(double) * kpts);
  int *ok = malloc(sizeof(int) * kpts);
  double *ok_k = NULL, *ok_f = NULL;
  int nov = 0, npair = 0;
  if (!x || !y || !ok) { free(x); free(y); free(ok); return fail(err, SHW_ENOMEM, "out of memory"); }
  if (a->set[F_OVERLAY] && (rc = read_overlay(a->s[F_OVERLAY], &ok_k, &ok_f, &nov, err)) != SHW_OK) {
    free(x); free(y); free(ok);
    return rc;
  }
  rc = c->gen ? any_gaps(c, o, kmin, kmax, kpts, &G, &ng, err) : shw_gaps_kept(&c->c, o, kmin, kmax, kpts, 0.0, keep, &G, &ng, err);
  if (rc == SHW_OK) rc = out_open(&of, a->s[F_SVG], "--svg", err);
  if (rc != SHW_OK) { free(x); free(y); free(ok); free(G); free(ok_k); free(ok_f); return rc; }
  {
    shw_opts ot = *o;
    if (a->set[F_CONVERGE]) ot.nedge = -1;
    any_text(a, c, &ot, sub, sizeof sub);
  }
  svg_begin_key(&g, of.f, 790, 520, kmin, kmax, 0.0, o->fmax / 1e3, "SH waves in a periodic stubbed plate: band structure",
                sub, "k l / pi", "frequency f [kHz]", 150);  /* the key beside the plot: bands fill it */
  for (i = 0; i < ng; i++) svg_rect(&g, kmin, kmax, G[i].lo / 1e3, fmin(G[i].hi, o->fmax) / 1e3, "#ffd966", 0.6);
  bands_svg_lines(&g, np, kpts, kmin, kmax, r, n, x, y, ok);
  if (c->gen) {  /* a general cell: mark the roots that come in equal pairs (a glide cell's at kl = pi) */
    int j, q;
    for (j = 0; j < kpts; j++)
      for (q = 0; q + 1 < n[j]; q++)
        if (r[j][q].f > 0 && r[j][q + 1].f - r[j][q].f <= SHW_PAIR_REL * r[j][q + 1].f) {
          double kx = kmin + (kmax - kmin) * j / (kpts - 1.0);
          fprintf(g.f, "<circle cx=\"%.2f\" cy=\"%.2f\" r=\"5\" fill=\"none\" stroke=\"%s\" stroke-width=\"1.6\"/>\n",
                  svg_px(&g, kx), svg_py(&g, r[j][q].f / 1e3), PAIR_COLOR);
          npair++;
          q++;
        }
  }
  for (i = 0; i < nov; i++) {
    double px = svg_px(&g, ok_k[i]), py = svg_py(&g, ok_f[i] / 1e3);
    fprintf(g.f, "<path d=\"M%.2f %.2fh9M%.2f %.2fv9\" stroke=\"black\" stroke-width=\"1.3\"/>\n", px - 4.5, py,
            px, py - 4.5);
  }
  if (np == 2) {
    svg_key_line(&g, 0, 'S', parity_color('S'), 1.4, "symmetric (S)");  /* as bands_svg_lines draws them */
    svg_key_line(&g, 1, 'A', parity_color('A'), 1.4, "antisymmetric (A)");
  } else {
    svg_key_line(&g, 0, '-', parity_color('-'), 1.4, "bands");
  }
  if (ng > 0) {
    snprintf(buf, sizeof buf, "band gap (%d)", ng);
    svg_key_fill(&g, np, 'G', "#ffd966", 0.6, buf);  /* as the gaps are drawn */
  }
  if (npair > 0) {
    snprintf(buf, sizeof buf, "equal pair (%d)", npair);
    svg_legend(&g, np + (ng > 0), 'S', PAIR_COLOR, buf);
  }
  if (nov > 0) svg_legend(&g, np + (ng > 0) + (npair > 0), '+', "black", "overlay points");
  svg_end(&g);
  free(x); free(y); free(ok); free(G); free(ok_k); free(ok_f);
  return out_close(&of, "--svg", err);
}

/* bands: CSV k,band,f_Hz,parity over kpts values of k l / pi. */
static int cmd_bands(const cli *a, char *err)
{
  anycell ac;
  shw_cell c;
  shw_opts o;
  shw_keep *keep;
  shw_root **r;
  int *n, kpts, j, i, rc;
  double kmin, kmax;
  outfile of;
  if ((rc = cli_anycell(a, &ac, &o, err)) != SHW_OK) return rc;
  c = any_cost_cell(&ac);
  if ((rc = cli_kgrid(a, &kpts, &kmin, &kmax, err)) != SHW_OK) return rc;
  if (a->set[F_OVERLAY] && !a->set[F_SVG]) return fail(err, SHW_EINPUT, "--overlay needs --svg (it adds points to the picture)");
  {
    double secs, bytes;
    double tol = a->set[F_CONVERGE] ? (a->set[F_TOL] ? a->v[F_TOL] : 1e-7) : 0, s1, b1;
    cost_kpoint(&c, &o, a->set[F_CONVERGE] ? 1.05 * o.fmax : o.fmax, -1, tol, &secs, &bytes);
    secs *= kpts;
    bytes += kpts * (cost_cell_roots(&c, o.fmax) + 1) * 64.0;  /* the roots, and the CSV's lines */
    if (a->set[F_SVG]) {
      shw_opts og = o;
      if (a->set[F_CONVERGE] && og.basis == SHW_BASIS_EDGE) og.nedge = 8;
      cost_gaps(&c, &og, kpts, 0, &s1, &b1);
      secs += s1;
    }
    secs += cost_scan(&c, &o, kpts);
    if ((rc = cost_gate(a, secs, bytes, "--kpts", "the band structure", err)) != SHW_OK) return rc;
  }
  if (a->set[F_OVERLAY]) {  /* read it once before the work, so that a bad file costs nothing */
    double *k0 = NULL, *f0 = NULL;
    int n0;
    if ((rc = read_overlay(a->s[F_OVERLAY], &k0, &f0, &n0, err)) != SHW_OK) return rc;
    free(k0); free(f0);
  }
  r = calloc(kpts, sizeof *r);
  n = calloc(kpts, sizeof *n);
  if (!r || !n) { free(r); free(n); return fail(err, SHW_ENOMEM, "out of memory"); }
  if (a->set[F_CONVERGE] && (a->set[F_N] || a->set[F_NS] || a->set[F_METHOD] || a->set[F_NEDGE])) {
    free(r); free(n);
    return fail(err, SHW_EINPUT, "--converge chooses the truncation itself: drop --N, --Ns, --nedge and --method");
  }
  if (a->set[F_TOL] && !a->set[F_CONVERGE]) { free(r); free(n); return fail(err, SHW_EINPUT, "--tol needs --converge"); }
  keep = shw_keep_new();  /* what the k points (and the picture's gaps) share; NULL: the same numbers, slower */
  for (j = 0; j < kpts && rc == SHW_OK; j++) {
    double K = kmin + (kmax - kmin) * j / (kpts - 1.0);
    if (ac.gen && a->set[F_CONVERGE])  /* every root to tol, with its error estimate */
      rc = any_converged(&ac, K, &o, a->set[F_TOL] ? a->v[F_TOL] : SHW_CONVERGE_TOL, SHW_CONVERGE_NMAX, &r[j], &n[j], NULL, err);
    else if (ac.gen) rc = any_roots(&ac, K, &o, &r[j], &n[j], NULL, err);
    else  /* --converge: every root to tol, with its error estimate */
      rc = shw_roots_kept(&ac.c, K, &o, a->set[F_CONVERGE] ? (a->set[F_TOL] ? a->v[F_TOL] : SHW_CONVERGE_TOL) : 0.0, keep, &r[j], &n[j],
                          err);
    progress(a, "bands", j + 1, kpts);
  }
  if (rc == SHW_OK && (rc = out_open(&of, a->s[F_OUT], "--out", err)) == SHW_OK) {
    fprintf(of.f, a->set[F_CONVERGE] ? "k,band,f_Hz,parity,err_Hz\n" : "k,band,f_Hz,parity\n");
    for (j = 0; j < kpts; j++)
      for (i = 0; i < n[j]; i++) {
        fprintf(of.f, "%.12g,%d,%.12g,%c", kmin + (kmax - kmin) * j / (kpts - 1.0), i + 1, r[j][i].f, r[j][i].parity);
        if (a->set[F_CONVERGE]) fprintf(of.f, ",%.3g", r[j][i].err);
        fputc('\n', of.f);
      }
    rc = out_close(&of, "--out", err);
  }
  if (rc == SHW_OK && a->set[F_SVG]) rc = bands_svg(a, &ac, &o, kpts, kmin, kmax, r, n, keep, err);
  for (j = 0; j < kpts; j++) free(r[j]);
  free(r); free(n);
  shw_keep_free(keep);
  return rc;
}

/* gaps: CSV lower_Hz,upper_Hz,width_Hz,gap_midgap_ratio, or --human lines. */
static int cmd_gaps(const cli *a, char *err)
{
  anycell ac;
  shw_cell c;
  shw_opts o;
  shw_gap *G;
  int ng, kpts, i, rc;
  double kmin, kmax;
  outfile of;
  if ((rc = cli_anycell(a, &ac, &o, err)) != SHW_OK) return rc;
  c = any_cost_cell(&ac);
  if ((rc = cli_kgrid(a, &kpts, &kmin, &kmax, err)) != SHW_OK) return rc;
  {
    double secs, bytes;
    cost_gaps(&c, &o, kpts, a->set[F_CONVERGE] ? (a->set[F_TOL] ? a->v[F_TOL] : 1e-7) : 0, &secs, &bytes);
    if ((rc = cost_gate(a, secs, bytes, "--kpts", "the band gaps", err)) != SHW_OK) return rc;
  }
  if (a->set[F_TOL] && !a->set[F_CONVERGE]) return fail(err, SHW_EINPUT, "--tol needs --converge");
  {
    double tol = a->set[F_CONVERGE] ? (a->set[F_TOL] ? a->v[F_TOL] : 1e-7) : 0.0;
    if (ac.gen) rc = tol > 0.0 ? shw_gcell_gaps_converged(&ac.g, &o, kmin, kmax, kpts, tol, &G, &ng, err)
                               : any_gaps(&ac, &o, kmin, kmax, kpts, &G, &ng, err);
    else {  /* one keep: what the k points share is built once */
      shw_keep *keep = shw_keep_new();
      rc = shw_gaps_kept(&ac.c, &o, kmin, kmax, kpts, tol, keep, &G, &ng, err);
      shw_keep_free(keep);
    }
  }
  if (rc != SHW_OK) return rc;
  if ((rc = out_open(&of, a->s[F_OUT], "--out", err)) != SHW_OK) { free(G); return rc; }
  if (!a->set[F_HUMAN])
    fprintf(of.f, a->set[F_CONVERGE] ? "lower_Hz,upper_Hz,width_Hz,gap_midgap_ratio,lower_err_Hz,upper_err_Hz\n"
                                     : "lower_Hz,upper_Hz,width_Hz,gap_midgap_ratio\n");
  for (i = 0; i < ng; i++) {
    double w = G[i].hi - G[i].lo, mid = 0.5 * (G[i].hi + G[i].lo);
    if (a->set[F_HUMAN]) {
      fprintf(of.f, "gap %d: %.1f-%.1f kHz (%.1f%%), between bands %d and %d", i + 1, G[i].lo / 1e3, G[i].hi / 1e3,
              100 * w / mid, G[i].band, G[i].band + 1);
      if (a->set[F_CONVERGE]) fprintf(of.f, ", edges within %.2g and %.2g Hz", G[i].lo_err, G[i].hi_err);
      fputc('\n', of.f);
    } else {
      fprintf(of.f, "%.12g,%.12g,%.12g,%.12g", G[i].lo, G[i].hi, w, w / mid);
      if (a->set[F_CONVERGE]) fprintf(of.f, ",%.3g,%.3g", G[i].lo_err, G[i].hi_err);
      fputc('\n', of.f);
    }
  }
  if (a->set[F_HUMAN] && ng == 0) fprintf(of.f, "no band gap below %g kHz\n", o.fmax / 1e3);
  free(G);
  return out_close(&of, "--out", err);
}

/* Reads the decimal digits at *p (no sign, no blanks, at most 9 digits)
** into *v and advances *p; 0 if there are none or too many. */
static int parse_small_count(const char **p, long *v)
{
  const char *s = *p;
  long x = 0;
  int nd = 0;
  while (*s >= '0' && *s <= '9') {
    if (++nd > 9) return 0;
    x = 10 * x + (*s - '0');
    s++;
  }
  if (nd == 0) return 0;
  *v = x;
  *p = s;
  return 1;
}

/* Sets the swept dimension of a cell. */
static void set_param(shw_cell *c, const char *p, double v)
{
  if (strcmp(p, "d") == 0) c->d_up = c->d_down = v;
  else if (strcmp(p, "w") == 0) c->w_up = c->w_down = v;
  else if (strcmp(p, "d-up") == 0) c->d_up = v;
  else if (strcmp(p, "w-up") == 0) c->w_up = v;
  else if (strcmp(p, "d-down") == 0) c->d_down = v;
  else if (strcmp(p, "w-down") == 0) c->w_down = v;
  else c->h = v;
}

/* The plan of one sweep: the dimension p swept over S values from A to B,
** of which this shard computes the values j0 <= j < j1 (npi of them). */
typedef struct {
  const char *p;
  double A, B;
  int S, j0, j1, npi;
} sweep_plan;

/* sweep: --param, --from, --to, --steps and --shard into *s, both ends
** giving valid cells (c with the swept dimension set).  Returns a status
** naming the flag. */
static int sweep_parse(const cli *a, const shw_cell *c, sweep_plan *s, char *err)
{
  static const char *params[] = {"d", "w", "d-up", "w-up", "d-down", "w-down", "h"};
  shw_cell ct;
  int i, si = 1, sn = 1;
  if (!a->set[F_PARAM] || !a->set[F_FROM] || !a->set[F_TO] || !a->set[F_STEPS])
    return fail(err, SHW_EINPUT, "--param, --from, --to and --steps are required");
  s->p = a->s[F_PARAM];
  for (i = 0; i < 7 && strcmp(s->p, params[i]) != 0; i++) ;
  if (i == 7) return fail(err, SHW_EINPUT, "--param: '%s' is not one of: d, w, d-up, w-up, d-down, w-down, h", s->p);
  {  /* issue 24: a flag the sweep overrides would be ignored */
    static const int over[7][3] = {{F_D, F_DUP, F_DDN}, {F_W, F_WUP, F_WDN}, {F_DUP, F_DUP, F_DUP}, {F_WUP, F_WUP, F_WUP},
                                   {F_DDN, F_DDN, F_DDN}, {F_WDN, F_WDN, F_WDN}, {F_H, F_H, F_H}};
    int k;
    for (k = 0; k < 3; k++)
      if (a->set[over[i][k]])
        return fail(err, SHW_EINPUT, "--%s: sweep --param %s sets it (from --from to --to): drop --%s", FLAGS[over[i][k]].name, s->p,
                    FLAGS[over[i][k]].name);
  }
  s->A = a->v[F_FROM]; s->B = a->v[F_TO]; s->S = (int)a->v[F_STEPS];
  if (a->set[F_SHARD]) {
    const char *q = a->s[F_SHARD];
    long li, ln;
    if (!parse_small_count(&q, &li) || *q++ != '/' || !parse_small_count(&q, &ln) || *q != '\0' || ln < 1 || li < 1 ||
        li > ln || ln > s->S)
      return fail(err, SHW_EINPUT, "--shard: '%.100s' must be i/n with 1 <= i <= n <= --steps (%d)", a->s[F_SHARD], s->S);
    si = (int)li;
    sn = (int)ln;
  }
  for (i = 0; i < 2; i++) {  /* both ends must give valid cells */
    ct = *c;
    set_param(&ct, s->p, i ? s->B : s->A);
    if (strcmp(s->p, "h") == 0 && ct.h <= 0) return fail(err, SHW_EINPUT, "--%s: h must be > 0", i ? "to" : "from");
    if (shw_cell_check(&ct, err) != SHW_OK) {
      char tmp[SHW_ERRLEN];
      memcpy(tmp, err, SHW_ERRLEN);
      return fail(err, SHW_EINPUT, "--%s: %s", i ? "to" : "from", tmp);
    }
  }
  s->j0 = (int)(((long)(si - 1) * s->S) / sn);
  s->j1 = (int)(((long)si * s->S) / sn);
  s->npi = s->j1 - s->j0;
  return SHW_OK;
}

/* sweep: the cost of the larger of the two end cells, npi kpts band
** searches, under the gate.  Returns a status naming --steps. */
static int sweep_cost_ok(const cli *a, const shw_cell *c, const shw_opts *o, const sweep_plan *s, int kpts, char *err)
{
  shw_cell ct;
  double secs = 0, bytes = 0, s1, b1;
  int i;
  for (i = 0; i < 2; i++) {  /* the larger cell of the two ends */
    ct = *c;
    set_param(&ct, s->p, i ? s->B : s->A);
    cost_gaps(&ct, o, kpts, a->set[F_CONVERGE] ? (a->set[F_TOL] ? a->v[F_TOL] : 1e-7) : 0, &s1, &b1);
    s1 *= s->npi;
    b1 += s->npi * 8.0 * 64;  /* the gaps kept for the CSV and SVG */
    secs += 0.5 * s1;          /* the mean of the two ends (the roots grow with the cell's area) */
    bytes = fmax(bytes, b1);
  }
  return cost_gate(a, secs, bytes, "--steps", "the sweep", err);
}

/* sweep --svg: the gaps G[j][0..ng[j]) at the swept values pv[j] as bars
** against pv / l, coloured by the gap's number.  Returns a status. */
static int sweep_svg(const cli *a, const shw_cell *c, const shw_opts *o, const sweep_plan *s, const double *pv, shw_gap *const *G,
                     const int *ng, char *err)
{
  static const char *pal[] = {"#4e79a7", "#f28e2b", "#59a14f", "#e15759", "#b07aa1", "#76b7b2", "#edc948", "#9c755f"};
  outfile of;
  svg g;
  char title[128], xl[64], sub[256];
  int i, j, rc, npi = s->npi, maxband = 0;
  double dx = (npi > 1 ? (pv[npi - 1] - pv[0]) / (npi - 1) : (s->B - s->A) / fmax(1.0, s->S - 1.0)) / c->l, x0, x1;
  if (dx == 0) dx = 0.01;
  x0 = pv[0] / c->l - 0.5 * dx;
  x1 = pv[npi - 1] / c->l + 0.5 * dx;
  if ((rc = out_open(&of, a->s[F_SVG], "--svg", err)) != SHW_OK) return rc;
  snprintf(title, sizeof title, "Absolute band gaps against %s", s->p);
  snprintf(xl, sizeof xl, "%s / l", s->p);
  {
    shw_opts ot = *o;
    if (a->set[F_CONVERGE]) ot.nedge = -1;  /* "converged", as bands' */
    cell_text(c, &ot, s->p, sub, sizeof sub);
  }
  svg_begin_key(&g, of.f, 790, 520, x0, x1, 0.0, o->fmax / 1e3, title, sub, xl, "frequency f [kHz]", 150);
  fputs("<g shape-rendering=\"crispEdges\">\n", g.f);
  for (j = 0; j < npi; j++)
    for (i = 0; i < ng[j]; i++) {
      svg_rect(&g, pv[j] / c->l - 0.5 * dx, pv[j] / c->l + 0.5 * dx, G[j][i].lo / 1e3, fmin(G[j][i].hi, o->fmax) / 1e3,
               pal[(G[j][i].band - 1) % 8], 0.85);
      if (G[j][i].band > maxband) maxband = G[j][i].band;
    }
  fputs("</g>\n", g.f);
  svg_key_fill(&g, 0, ' ', "black", 0, "gap n: between");  /* the key: a colour per gap number, mod 8 */
  svg_key_fill(&g, 1, ' ', "black", 0, "bands n and n + 1");
  for (i = 0; i < 8 && i < maxband; i++) {
    char lab[72];
    int len = snprintf(lab, sizeof lab, "%s %d", i + 8 < maxband ? "gaps" : "gap", i + 1), b;
    for (b = i + 9; b <= maxband && len < 48; b += 8) len += snprintf(lab + len, sizeof lab - len, ", %d", b);
    svg_key_fill(&g, i + 2, 'G', pal[i], 0.85, lab);
  }
  svg_end(&g);
  return out_close(&of, "--svg", err);
}

/* sweep: CSV param_m,gap,lower_Hz,upper_Hz, the gap edges against one
** dimension (the paper's Figs. 3 and 4).  gap = i: between bands i, i+1.
** Parses (sweep_parse), checks the cost, computes each value's gaps by the
** library's shw_gaps, writes the CSV and --svg (sweep_svg). */
static int cmd_sweep(const cli *a, char *err)
{
  shw_cell c, ct;
  shw_opts o;
  shw_keep *keep = NULL;
  sweep_plan s;
  int kpts, j, rc, i;
  double kmin, kmax, *pv = NULL;
  shw_gap **G = NULL;
  int *ng = NULL;
  outfile of;
  memset(&s, 0, sizeof s);  /* set by sweep_parse (gcc cannot see it) */
  if (a->set[F_CELL])
    return fail(err, SHW_EINPUT, "--cell: sweep varies one dimension of the paper's cell (--param); a general cell has none: "
                                 "run gaps --cell once per cell file instead");
  if ((rc = cli_cell(a, &c, &o, err)) != SHW_OK) return rc;
  if ((rc = cli_kgrid(a, &kpts, &kmin, &kmax, err)) != SHW_OK) return rc;
  if ((rc = sweep_parse(a, &c, &s, err)) != SHW_OK) return rc;
  if (a->set[F_TOL] && !a->set[F_CONVERGE]) return fail(err, SHW_EINPUT, "--tol needs --converge");
  if ((rc = sweep_cost_ok(a, &c, &o, &s, kpts, err)) != SHW_OK) return rc;
  G = calloc(s.npi, sizeof *G);
  ng = calloc(s.npi, sizeof *ng);
  pv = calloc(s.npi, sizeof *pv);
  keep = shw_keep_new();
  if (!G || !ng || !pv) { rc = fail(err, SHW_ENOMEM, "out of memory"); goto done; }
  for (j = s.j0; j < s.j1 && rc == SHW_OK; j++) {
    ct = c;
    pv[j - s.j0] = s.S > 1 ? s.A + (s.B - s.A) * j / (s.S - 1.0) : s.A;
    set_param(&ct, s.p, pv[j - s.j0]);
    /* one keep for every value: what does not depend on the swept dimension is built once */
    rc = shw_gaps_kept(&ct, &o, kmin, kmax, kpts, a->set[F_CONVERGE] ? (a->set[F_TOL] ? a->v[F_TOL] : 1e-7) : 0.0, keep,
                       &G[j - s.j0], &ng[j - s.j0], err);
    progress(a, "sweep", j - s.j0 + 1, s.npi);
  }
  if (rc != SHW_OK) goto done;
  if ((rc = out_open(&of, a->s[F_OUT], "--out", err)) != SHW_OK) goto done;
  fprintf(of.f, a->set[F_CONVERGE] ? "param_m,gap,lower_Hz,upper_Hz,lower_err_Hz,upper_err_Hz\n" : "param_m,gap,lower_Hz,upper_Hz\n");
  for (j = 0; j < s.npi; j++)
    for (i = 0; i < ng[j]; i++) {
      fprintf(of.f, "%.12g,%d,%.12g,%.12g", pv[j], G[j][i].band, G[j][i].lo, G[j][i].hi);
      if (a->set[F_CONVERGE]) fprintf(of.f, ",%.3g,%.3g", G[j][i].lo_err, G[j][i].hi_err);
      fputc('\n', of.f);
    }
  if ((rc = out_close(&of, "--out", err)) != SHW_OK) goto done;
  if (a->set[F_SVG]) rc = sweep_svg(a, &c, &o, &s, pv, G, ng, err);
done:
  for (j = 0; G && j < s.npi; j++) free(G[j]);
  free(G); free(ng); free(pv);
  shw_keep_free(keep);
  return rc;
}

/* The sampling grid of mode: n2 columns x2 = -l/2 + dx i2 across the cell,
** n1 rows x1 = bot + dy i1 from the lowest to the highest point of the solid. */
typedef struct {
  double bot, top, dx, dy;
  int n1, n2;
} mode_grid;

/* mode --csv: CSV x1_m,x2_m,re_u,im_u,abs_u of the mode m at the grid points
** inside the solid.  Returns a status. */
static int mode_csv(const cli *a, const shw_mode *m, const shw_cell *c, const mode_grid *gr, char *err)
{
  outfile of;
  int i1, i2, rc;
  if ((rc = out_open(&of, a->s[F_CSV], "--csv", err)) != SHW_OK) return rc;
  fprintf(of.f, "x1_m,x2_m,re_u,im_u,abs_u\n");
  for (i1 = 0; i1 < gr->n1; i1++)
    for (i2 = 0; i2 < gr->n2; i2++) {
      double x1 = gr->bot + gr->dy * i1, x2 = -0.5 * c->l + gr->dx * i2, re, im;
      if (shw_mode_eval(m, x1, x2, &re, &im)) fprintf(of.f, "%.9g,%.9g,%.9g,%.9g,%.9g\n", x1, x2, re, im, hypot(re, im));
    }
  return out_close(&of, "--csv", err);
}

/* mode --vtk: re_u, im_u, abs_u of the mode m on the grid; a point on the
** border of a material cell that shw_mode_eval leaves out takes the
** continuation of the nearest region's expansion (mode_eval_region).  The
** header names band and K.  Returns a status. */
static int mode_vtk(const cli *a, const shw_mode *m, const shw_cell *c, const mode_grid *gr, int band, double K, char *err)
{
  static const char *const vn[3] = {"re_u", "im_u", "abs_u"};
  outfile of;
  vtk_grid vg;
  char head[200];
  int i1, i2, rc, n1 = gr->n1, n2 = gr->n2;
  double *vals = malloc(sizeof(double) * 3 * (size_t)n1 * n2);
  if (!vals) return fail(err, SHW_ENOMEM, "out of memory");
  vg.xa = -0.5 * c->l; vg.dx = gr->dx; vg.bot = gr->bot; vg.top = gr->top; vg.nx = n2; vg.nz = n1;
  for (i1 = 0; i1 < n1; i1++)
    for (i2 = 0; i2 < n2; i2++) {
      double re, im, x1 = vtk_z(&vg, i1), x2 = vtk_x(&vg, i2);
      size_t q = (size_t)i1 * n2 + i2;
      if (!shw_mode_eval(m, x1, x2, &re, &im) &&  /* outside: the nearest region's expansion continued */
          !shw_mode_eval_region(m, x1 > c->h ? 1 : x1 < -c->h ? 2 : 0, x1, x2, &re, &im))
        (void)shw_mode_eval_region(m, 0, x1, x2, &re, &im);
      vals[q] = re;
      vals[(size_t)n1 * n2 + q] = im;
      vals[2 * (size_t)n1 * n2 + q] = hypot(re, im);
    }
  snprintf(head, sizeof head, "shwave %s mode: band %d, kl/pi = %.6g, f = %.9g Hz, parity %c", SHW_VERSION, band, K,
           shw_mode_freq(m), shw_mode_parity(m));
  if ((rc = out_open(&of, a->s[F_VTK], "--vtk", err)) == SHW_OK) {
    vtk_write(of.f, head, &vg, mode_inside, m, 3, vn, vals);
    rc = out_close(&of, "--vtk", err);
  }
  free(vals);
  return rc;
}

/* mode --svg: Re u of the mode m as a colour map over the cell (options o
** in the subtitle).  Returns a status. */
static int mode_svg(const cli *a, const shw_mode *m, const anycell *ac, const shw_opts *o, const mode_grid *gr, int band, double K,
                    char *err)
{
  const shw_cell *c = &ac->c;
  outfile of;
  svg g;
  char title[160], sub[256], col[16];
  double W = 720, KW = 80, sc, l = c->l, dx = gr->dx, dy = gr->dy;
  int i1, i2, rc;
  if ((rc = out_open(&of, a->s[F_SVG], "--svg", err)) != SHW_OK) return rc;
  snprintf(title, sizeof title, "Mode shape Re u: band %d, kl/pi = %.4g, f = %.2f kHz (%c)", band, K, shw_mode_freq(m) / 1e3,
           shw_mode_parity(m));
  any_text(a, ac, o, sub, sizeof sub);
  sc = (W - 96 - KW) / l;
  svg_begin_key(&g, of.f, W, (gr->top - gr->bot) * sc + 114, -0.5 * l / l, 0.5 * l / l, gr->bot / l, gr->top / l, title, sub,
                "x2 / l", "x1 / l", KW);
  fputs("<g shape-rendering=\"crispEdges\">\n", g.f);
  for (i1 = 0; i1 + 1 < gr->n1; i1++)
    for (i2 = 0; i2 + 1 < gr->n2; i2++) {
      double re, im, x1 = gr->bot + dy * (i1 + 0.5), x2 = -0.5 * l + dx * (i2 + 0.5);
      if (!shw_mode_eval(m, x1, x2, &re, &im)) continue;
      diverging(re, col, sizeof col);
      svg_rect(&g, (x2 - 0.5 * dx) / l, (x2 + 0.5 * dx) / l, (x1 - 0.5 * dy) / l, (x1 + 0.5 * dy) / l, col, 1.0);
    }
  fputs("</g>\n", g.f);
  svg_colorbar(&g, diverging01, -1.0, 1.0, 5, "Re u / max |u|");
  svg_end(&g);
  return out_close(&of, "--svg", err);
}

/* mode: the mode shape of one band at one k, as VTK, CSV and SVG; the line
** band,k,f_Hz,parity on stdout.  Returns a status; main commits the files. */
static int cmd_mode(const cli *a, char *err)
{
  anycell ac;
  shw_cell c;
  shw_opts o;
  shw_mode *m;
  mode_grid gr;
  int rc, band, i;
  double K = cli_K(a), secs, bytes;
  outfile of;
  if ((rc = cli_anycell(a, &ac, &o, err)) != SHW_OK) return rc;
  c = ac.c;
  if (!a->set[F_BAND]) return fail(err, SHW_EINPUT, "--band is required (an integer >= 1)");
  band = (int)a->v[F_BAND];
  gr.n2 = a->set[F_RES] ? (int)a->v[F_RES] : 101;
  gr.top = c.h + (c.d_up > 0.0 && c.w_up > 0.0 ? c.d_up : 0);  /* a stub with a height and a width */
  gr.bot = -c.h - (c.d_down > 0.0 && c.w_down > 0.0 ? c.d_down : 0);
  if (ac.gen) {  /* the tallest stub of each face */
    gr.top = c.h; gr.bot = -c.h;
    for (i = 0; i < ac.g.nstubs; i++) {
      if (ac.g.stubs[i].face == SHW_FACE_UP) gr.top = fmax(gr.top, c.h + ac.g.stubs[i].d);
      else gr.bot = fmin(gr.bot, -c.h - ac.g.stubs[i].d);
    }
    c = any_cost_cell(&ac);
  }
  if ((rc = grid_size(gr.top - gr.bot, c.l / (gr.n2 - 1), 0.5, gr.n2, "--res",
                      "the mode's grid (the cell's height at the step l / (res - 1))", &gr.n1, err)) != SHW_OK)
    return rc;
  cost_kpoint(&c, &o, o.fmax, band, 0, &secs, &bytes);
  {  /* the field on the grid: each point sums the plate's and the stubs' terms; the files hold every point */
    double pts = (double)gr.n1 * gr.n2, terms = o.basis == SHW_BASIS_EDGE ? 2.0 * EDGE_MODE_ORDERS + EDGE_MODE_STUB
                                                                      : 2.0 * (2 * o.N + 1) + (o.N + 1);
    double per = (a->set[F_CSV] ? 1 : 0) + (a->set[F_VTK] ? 1 : 0) + (a->set[F_SVG] ? 1 : 0);
    secs += pts * per * terms * 60.0 / COST_CELL_RATE * 10.0;
    bytes += pts * (a->set[F_VTK] ? 48.0 : 0) + pts * 16.0;  /* the VTK's points, cells and values kept; one row */
  }
  if ((rc = cost_gate(a, secs, bytes, a->set[F_RES] ? "--res" : "--band", "the mode and its grid", err)) != SHW_OK) return rc;
  if ((rc = ac.gen ? shw_gcell_mode_new(&ac.g, K, &o, band, &m, err) : shw_mode_new(&c, K, &o, band, &m, err)) != SHW_OK) {
    if (rc == SHW_EINPUT && strncmp(err, "fmax", 4) != 0) {  /* name the flag (a refused fmax names --fmax itself) */
      char tmp[SHW_ERRLEN];
      memcpy(tmp, err, SHW_ERRLEN);
      fail(err, rc, "--band: %.200s", tmp);
    }
    return rc;
  }
  gr.dx = c.l / (gr.n2 - 1);
  if (gr.n1 < 3) gr.n1 = 3;
  gr.dy = (gr.top - gr.bot) / (gr.n1 - 1);
  if (a->set[F_CSV] && (rc = mode_csv(a, m, &c, &gr, err)) != SHW_OK) goto done;
  if (a->set[F_VTK] && (rc = mode_vtk(a, m, &c, &gr, band, K, err)) != SHW_OK) goto done;
  if (a->set[F_SVG] && (rc = mode_svg(a, m, &ac, &o, &gr, band, K, err)) != SHW_OK) goto done;
  if ((rc = out_open(&of, NULL, "stdout", err)) != SHW_OK) goto done;
  fprintf(of.f, "band,k,f_Hz,parity\n%d,%.12g,%.12g,%c\n", band, K, shw_mode_freq(m), shw_mode_parity(m));
  rc = out_close(&of, "stdout", err);
done:
  shw_mode_free(m);
  return rc;
}

/* ---------------------------------------------------------------------- */
/* graded: the finite graded plate (Figs. 6-8)                            */
/* ---------------------------------------------------------------------- */

#define MAXRX 64

/* The plate of --case or --stubs, with --h, --mu, --rho.  *owned (out) is
** the stub array to free (NULL for a preset). */
/* The M0 argument of Parts 13-14 for --basis and --M0: the edge basis
** (default) at truncation M0, or the paper's extrapolated from M0, 2 M0. */
static int cli_M0(const cli *a, int *M0, char *err)
{
  int n = a->set[F_M0] ? (int)a->v[F_M0] : SHW_GRADED_M0;
  if (!a->set[F_BASIS] || strcmp(a->s[F_BASIS], "edge") == 0) *M0 = SHW_GRADED_EDGE + n;
  else if (strcmp(a->s[F_BASIS], "paper") == 0) *M0 = -n;
  else return fail(err, SHW_EINPUT, "--basis: '%s' is not one of: edge, paper", a->s[F_BASIS]);
  return SHW_OK;
}

/* 1 if the first line of the stub file at path that is neither blank nor a
** '#' comment starts with "face," (the per-face format), else 0. */
static int grd_is_faces(const char *path)
{
  char line[1026];  /* a stub file's longest line (1024 characters), its '\n' and NUL */
  int nul, r = 0;
  FILE *fp = fopen(path, "r");
  if (!fp) return 0;
  while (cli_getline(fp, line, sizeof line, &nul) > 0) {
    char *t = line;
    if ((unsigned char)t[0] == 0xEF && (unsigned char)t[1] == 0xBB && (unsigned char)t[2] == 0xBF) t += 3;
    t += strspn(t, " \t\r\n");
    if (*t == '#' || *t == '\0') continue;
    r = strncmp(t, "face,", 5) == 0;
    break;
  }
  fclose(fp);
  return r;
}

static int cli_plate(const cli *a, shw_plate *p, shw_stub *preset, shw_stub **owned, char *err)
{
  int rc;
  char tmp[SHW_ERRLEN];
  *owned = NULL;
  if (a->set[F_CASE] == a->set[F_STUBS])
    return fail(err, SHW_EINPUT, "%s needs exactly one of --case 1|2 and --stubs FILE", a->cmd);
  if (a->set[F_CASE]) {
    if ((rc = shw_plate_preset((int)a->v[F_CASE], p, preset, err)) != SHW_OK) return rc;
  } else {
    shw_stub *st;
    int n, faces = grd_is_faces(a->s[F_STUBS]);
    if (faces && strcmp(a->cmd, "graded") != 0 && strcmp(a->cmd, "pulse") != 0)
      return fail(err, SHW_EINPUT, "--stubs: %s does not take the per-face format (face,x_center_m,...): it needs each stub's "
                  "own cell (one stub per face at one x); use the 5-column format x_center_m,d_up_m,w_up_m,d_down_m,w_down_m", a->cmd);
    if ((rc = faces ? shw_stubs_read_faces(a->s[F_STUBS], &st, &n, err) : shw_stubs_read(a->s[F_STUBS], &st, &n, err)) != SHW_OK) {
      memcpy(tmp, err, SHW_ERRLEN);
      return fail(err, rc, "--stubs: %.200s", tmp);
    }
    shw_plate_preset(1, p, preset, NULL);  /* the paper's plate and material */
    p->nstubs = n;
    p->stubs = st;
    *owned = st;
  }
  if (a->set[F_H]) p->h = a->v[F_H];
  if (a->set[F_MU]) p->mu = a->v[F_MU];
  if (a->set[F_RHO]) p->rho = a->v[F_RHO];
  if ((rc = shw_plate_check(p, err)) != SHW_OK) {
    memcpy(tmp, err, SHW_ERRLEN);
    free(*owned);
    *owned = NULL;
    return fail(err, rc, "%s: %.200s", a->set[F_CASE] ? "--case" : "--stubs", tmp);
  }
  return SHW_OK;
}

/* The receivers: --receivers x,x,... on the mid-plane, or the paper's A-E. */
static int cli_receivers(const cli *a, double *x, char names[][32], int *n, char *err)
{
  static const double paper[5] = {0.2, 0.4, 0.6, 0.8, 1.1};
  int i;
  if (!a->set[F_RECEIVERS]) {
    for (i = 0; i < 5; i++) { x[i] = paper[i]; names[i][0] = (char)('A' + i); names[i][1] = '\0'; }
    *n = 5;
    return SHW_OK;
  }
  {
    const char *p = a->s[F_RECEIVERS];
    *n = 0;
    for (;;) {
      const char *end;
      double v = 0;
      if (num_read(p, &v, &end) != NUM_OK || fabs(v) > 1e3 || (*end != ',' && *end != '\0'))
        return fail(err, SHW_EINPUT, "--receivers: '%.200s' is not a comma-separated list of positions x2 in [-1000, 1000] [m]",
                    a->s[F_RECEIVERS]);
      if (*n == MAXRX) return fail(err, SHW_EINPUT, "--receivers: at most %d positions", MAXRX);
      x[*n] = v;
      snprintf(names[*n], 32, "u_at_%gm", v);
      (*n)++;
      if (*end == '\0') break;
      p = end + 1;
    }
  }
  return SHW_OK;
}

/* The frequencies fmin, fmin + df, ..., <= fmax (--fmin, --df, --fmax). */
static int cli_freqs(const cli *a, double **f, int *nf, char *err)
{
  double f0 = a->set[F_FMIN] ? a->v[F_FMIN] : 20e3, f1 = a->set[F_FMAX] ? a->v[F_FMAX] : 200e3;
  double df = a->set[F_DF] ? a->v[F_DF] : 1e3, n;
  int i;
  if (f1 < f0) return fail(err, SHW_EINPUT, "--fmax (%g Hz) must not be below --fmin (%g Hz)", f1, f0);
  n = floor((f1 - f0) / df * (1 + 1e-12)) + 1;
  if (n > 1e6) return fail(err, SHW_EINPUT, "--df: %g Hz gives %.0f frequencies, more than 1e6", df, n);
  *nf = (int)n;
  *f = malloc(sizeof(double) * *nf);
  if (!*f) return fail(err, SHW_ENOMEM, "out of memory");
  for (i = 0; i < *nf; i++) (*f)[i] = f0 + df * i;
  return SHW_OK;
}

/* Draws the stubs' outline along the top of a picture (heights scaled to
** the top tenth of the y range). */
static void svg_stub_profile(const svg *g, const shw_plate *p)
{
  int i;
  double dmax = 0;
  for (i = 0; i < p->nstubs; i++) dmax = fmax(dmax, fmax(p->stubs[i].d_up, p->stubs[i].d_down));
  if (dmax <= 0) return;
  for (i = 0; i < p->nstubs; i++) {
    const shw_stub *s = &p->stubs[i];
    double w = fmax(s->w_up, s->w_down), d = fmax(s->d_up, s->d_down), ytop = g->y1, span = 0.1 * (g->y1 - g->y0);
    svg_rect(g, s->x - 0.5 * w, s->x + 0.5 * w, ytop - span * d / dmax, ytop, "#999999", 0.7);
  }
}

/* Where the field of grid point (z, x) is taken: 1 and *ze = z inside the
** solid; a corner point of a material cell that falls just outside it takes
** the value at the nearest plate point (1, *ze clamped); 0 (none) when
** even that is outside. */
static int vtk_source(const shw_graded *g, const shw_plate *p, double z, double x, double *ze)
{
  double re, im;
  *ze = z;
  if (shw_graded_field(g, z, x, &re, &im, NULL) == SHW_OK) return 1;
  *ze = fmax(-p->h, fmin(p->h, z));
  return shw_graded_field(g, *ze, x, &re, &im, NULL) == SHW_OK;
}

/* The solid's height range: *top is the plate's upper face h or the top of
** its tallest upper stub, *bot the lower face -h or the bottom of its
** deepest lower stub. */
static void plate_extent(const shw_plate *p, double *top, double *bot)
{
  int i;
  *top = p->h;
  *bot = -p->h;
  for (i = 0; i < p->nstubs; i++) {
    *top = fmax(*top, p->h + (p->stubs[i].w_up > 0 ? p->stubs[i].d_up : 0));
    *bot = fmin(*bot, -p->h - (p->stubs[i].w_down > 0 ? p->stubs[i].d_down : 0));
  }
}

/* The grid of graded --field: x2 = xa + dx i (i < nx) from xa to xb on the
** mid-plane, and nz rows from bot to top for the VTK grid. */
typedef struct {
  double xa, xb, dx, top, bot;
  int nx, nz;
} field_win;

/* graded: the flag combinations (which flags go with --field, --stop, --out).
** Returns SHW_OK or SHW_EINPUT naming the flag. */
static int graded_flags_ok(const cli *a, char *err)
{
  if (a->set[F_FIELD] && a->set[F_STOP]) return fail(err, SHW_EINPUT, "--field and --stop do not go together");
  if (a->set[F_MAP] && (a->set[F_FIELD] || a->set[F_STOP] || a->set[F_OUT] || a->set[F_RECEIVERS]))  /* one --svg, one picture */
    return fail(err, SHW_EINPUT, "--map goes alone: not with --%s", a->set[F_FIELD] ? "field" : a->set[F_STOP] ? "stop"
                : a->set[F_OUT] ? "out" : "receivers");
  if (a->set[F_DELTAC] && !a->set[F_STOP]) return fail(err, SHW_EINPUT, "--delta-c needs --stop");
  if (a->set[F_STOP] && !a->set[F_OUT] && a->set[F_RECEIVERS])  /* issue 24: it would be ignored */
    return fail(err, SHW_EINPUT, "--receivers: graded --stop writes no receiver columns (they go with the response, --out)");
  if (!a->set[F_FIELD] && (a->set[F_CSV] || a->set[F_VTK]))
    return fail(err, SHW_EINPUT, "--%s needs --field (the field at one frequency)", a->set[F_CSV] ? "csv" : "vtk");
  if (a->set[F_FIELD] && (a->set[F_FMIN] || a->set[F_FMAX] || a->set[F_DF] || a->set[F_RECEIVERS]))
    return fail(err, SHW_EINPUT, "--%s is not used with --field (one frequency, the whole field)",
                a->set[F_FMIN] ? "fmin" : a->set[F_FMAX] ? "fmax" : a->set[F_DF] ? "df" : "receivers");
  return SHW_OK;
}

/* graded --field --csv: CSV x_m,abs_u,re_u,im_u of the solved field g on the
** mid-plane x1 = 0 at the nx points of w.  Returns a status. */
static int graded_field_csv(const cli *a, const shw_graded *g, const field_win *w, char *err)
{
  outfile of;
  int i, rc;
  if ((rc = out_open(&of, a->s[F_CSV], "--csv", err)) != SHW_OK) return rc;
  fprintf(of.f, "x_m,abs_u,re_u,im_u\n");
  for (i = 0; i < w->nx; i++) {
    double re, im, x = w->xa + w->dx * i;
    shw_graded_field(g, 0.0, x, &re, &im, NULL);
    fprintf(of.f, "%.9g,%.9g,%.9g,%.9g\n", x, hypot(re, im), re, im);
  }
  return out_close(&of, "--csv", err);
}

/* graded --field --vtk: re_u, im_u, abs_u of the solved field g on the nx by
** nz grid of w (points just outside the solid take their nearest plate value,
** vtk_source).  Returns a status. */
static int graded_field_vtk(const cli *a, const shw_graded *g, const shw_plate *p, const field_win *w, char *err)
{
  static const char *const vn[3] = {"re_u", "im_u", "abs_u"};
  outfile of;
  vtk_grid vg;
  double *vals;
  char head[160];
  int i, iz, rc, nx = w->nx, nz = w->nz;
  if ((rc = out_open(&of, a->s[F_VTK], "--vtk", err)) != SHW_OK) return rc;
  if (!(vals = malloc(sizeof(double) * 3 * (size_t)nx * nz))) return fail(err, SHW_ENOMEM, "out of memory");
  vg.xa = w->xa; vg.dx = w->dx; vg.nx = nx; vg.bot = w->bot; vg.top = w->top; vg.nz = nz;
  for (iz = 0; iz < nz; iz++)
    for (i = 0; i < nx; i++) {
      double re = 0.0, im = 0.0, ze;
      size_t q = (size_t)iz * nx + i;
      if (vtk_source(g, p, vtk_z(&vg, iz), vtk_x(&vg, i), &ze)) shw_graded_field(g, ze, vtk_x(&vg, i), &re, &im, NULL);
      vals[q] = re; vals[(size_t)nx * nz + q] = im; vals[2 * (size_t)nx * nz + q] = hypot(re, im);
    }
  snprintf(head, sizeof head, "shwave %s graded plate field at f = %.9g Hz (|u| / |u_inc|)", SHW_VERSION, a->v[F_FIELD]);
  vtk_write(of.f, head, &vg, graded_inside, g, 3, vn, vals);
  free(vals);
  return out_close(&of, "--vtk", err);
}

/* graded --field --svg: |u| and Re u of the solved field g along the
** mid-plane x1 = 0 over w, with the stubs' outline.  Returns a status. */
static int graded_field_svg(const cli *a, const shw_graded *g, const shw_plate *p, const field_win *w, const char *title,
                            char *err)
{
  outfile of;
  svg gsv;
  double *xs, *ys, *rs, umax = 0;
  char sub[160];
  int i, rc, nx = w->nx;
  if ((rc = out_open(&of, a->s[F_SVG], "--svg", err)) != SHW_OK) return rc;
  xs = malloc(sizeof(double) * nx); ys = malloc(sizeof(double) * nx); rs = malloc(sizeof(double) * nx);
  if (!xs || !ys || !rs) { free(xs); free(ys); free(rs); return fail(err, SHW_ENOMEM, "out of memory"); }
  for (i = 0; i < nx; i++) {
    double re, im;
    xs[i] = w->xa + w->dx * i;
    shw_graded_field(g, 0.0, xs[i], &re, &im, NULL);
    ys[i] = hypot(re, im);
    rs[i] = re;
    umax = fmax(umax, ys[i]);
  }
  snprintf(sub, sizeof sub, "f = %.4g kHz: |u| / |u_inc| (line) and Re u (thin) on the mid-plane x1 = 0; stubs in grey",
           a->v[F_FIELD] / 1e3);
  svg_begin(&gsv, of.f, 760, 420, w->xa, w->xb, -1.1 * umax, 1.25 * umax, title, sub, "x2 [m]", "u / u_inc");
  svg_stub_profile(&gsv, p);
  svg_line(&gsv, nx, xs, rs, NULL, "#9ecae1", 0.8);
  svg_line(&gsv, nx, xs, ys, NULL, "#08519c", 1.6);
  svg_end(&gsv);
  free(xs); free(ys); free(rs);
  return out_close(&of, "--svg", err);
}

/* graded --field: the field at one frequency (Fig. 7).  Checks the flags, the
** grid and the cost, solves once (shw_graded_solve_eta) and writes --csv,
** --vtk and --svg in that order, stopping at the first failure.  Returns a
** status. */
static int graded_field(const cli *a, const shw_plate *p, double eta, int M0, const char *title, char *err)
{
  shw_graded *g;
  field_win w;
  double lo, hi, secs, bytes;
  int rc;
  if (a->set[F_OUT]) return fail(err, SHW_EINPUT, "--out is not used with --field: give --vtk, --csv or --svg");
  if ((rc = plate_freq_ok(p, a->v[F_FIELD], "--field", err)) != SHW_OK) return rc;
  shw_plate_span(p, &lo, &hi);
  w.xa = lo - 0.1 * (hi - lo + 0.1);
  w.xb = hi + 0.1 * (hi - lo + 0.1);
  plate_extent(p, &w.top, &w.bot);
  w.dx = 2 * p->h / 10;  /* 10 points across the plate */
  if ((rc = grid_size(w.xb - w.xa, w.dx, 0.0, 1, "--field", "the mid-plane line (10 points per plate thickness)", &w.nx, err)) != SHW_OK ||
      (rc = grid_size(w.top - w.bot, w.dx, 0.5, a->set[F_VTK] ? w.nx : 1, "--field", "the VTK grid (10 points per plate thickness)",
                      &w.nz, err)) != SHW_OK)
    return rc;
  cost_plate(p, M0, 1, &secs, &bytes);
  if ((rc = cost_gate(a, secs, bytes, a->set[F_CASE] ? "--M0" : "--stubs", "the field at one frequency", err)) != SHW_OK) return rc;
  if ((rc = shw_graded_solve_eta(p, eta, a->v[F_FIELD], M0, &g, err)) != SHW_OK) return rc;
  if (a->set[F_CSV]) rc = graded_field_csv(a, g, &w, err);
  if (a->set[F_VTK] && rc == SHW_OK) rc = graded_field_vtk(a, g, p, &w, err);
  if (a->set[F_SVG] && rc == SHW_OK) rc = graded_field_svg(a, g, p, &w, title, err);
  shw_graded_free(g);
  return rc;
}

/* graded sweep (--out, --stop): the first and last of the nf frequencies f
** inside the plate's range, and the cost of the sweep under the gate.
** Returns a status naming the flag. */
static int graded_sweep_ok(const cli *a, const shw_plate *p, int M0, const double *f, int nf, char *err)
{
  double secs, bytes;
  int rc;
  if ((rc = plate_freq_ok(p, f[0], a->set[F_FMIN] ? "--fmin" : "--fmax", err)) != SHW_OK ||
      (rc = plate_freq_ok(p, f[nf - 1], a->set[F_FMAX] ? "--fmax" : "--fmin", err)) != SHW_OK)
    return rc;
  cost_plate(p, M0, nf * (a->set[F_STOP] && a->set[F_OUT] ? 2.0 : 1.0), &secs, &bytes);
  return cost_gate(a, secs, bytes, a->set[F_DF] ? "--df" : a->set[F_M0] ? "--M0" : a->set[F_CASE] ? "--case" : "--stubs",
                   "the frequency sweep", err);
}

/* graded --stop --svg: the simulated stop locations xstop (circles) and the
** predicted xpred (line) against frequency; a negative entry is "none".
** Returns a status. */
static int graded_stop_svg(const cli *a, const shw_plate *p, int nf, const double *f, const double *xstop, const double *xpred,
                           double dc, const char *title, char *err)
{
  outfile of;
  svg gsv;
  char sub[128];
  double lo, hi, *fk;
  int j, rc, *ok;
  shw_plate_span(p, &lo, &hi);
  if ((rc = out_open(&of, a->s[F_SVG], "--svg", err)) != SHW_OK) return rc;
  fk = malloc(sizeof(double) * nf);
  ok = malloc(sizeof(int) * nf);
  if (!fk || !ok) { free(fk); free(ok); return fail(err, SHW_ENOMEM, "out of memory"); }
  snprintf(sub, sizeof sub, "x_stop: beyond it |u(x2, 0)| / |u_inc| < %g (circles); line: predicted from the local gaps", dc);
  svg_begin(&gsv, of.f, 640, 480, f[0] / 1e3, f[nf - 1] / 1e3 + (nf == 1), 0, hi * 1.05, title, sub, "frequency f [kHz]",
            "stop location x_stop [m]");
  for (j = 0; j < nf; j++)
    if (xstop[j] >= 0) svg_marker(&gsv, f[j] / 1e3, xstop[j], 'S', "#1f5fbf");
  for (j = 0; j < nf; j++) { fk[j] = f[j] / 1e3; ok[j] = xpred[j] >= 0; }
  svg_line(&gsv, nf, fk, xpred, ok, "#c0392b", 1.5);
  svg_legend(&gsv, 0, 'o', "#1f5fbf", "simulated");
  svg_legend(&gsv, 1, '-', "#c0392b", "predicted (local Im k)");
  svg_end(&gsv);
  free(fk); free(ok);
  return out_close(&of, "--svg", err);
}

/* graded --stop: where each of the nf frequencies f stops (Fig. 8), by the
** library's shw_graded_stop_eta; CSV f_Hz,x_stop_m,x_stop_pred_m (empty
** where none) and the --svg picture.  Returns a status. */
static int graded_stop(const cli *a, const shw_plate *p, double eta, int M0, const double *f, int nf, const char *title,
                       char *err)
{
  outfile of;
  double *xstop, *xpred, dc = a->set[F_DELTAC] ? a->v[F_DELTAC] : 0.01, xa, step;
  int j, rc, nx;
  shw_graded_stop_grid(p, &xa, &step, &nx);  /* issue 14: the sampling of shw_graded_stop, times the frequencies, checked before the work */
  if ((double)nx * nf > CLI_GRIDMAX)
    return fail(err, SHW_EINPUT, "--stop: the scan along the plate (%d points) times %d frequencies is more than %.0f values", nx, nf,
                CLI_GRIDMAX);
  xstop = malloc(sizeof(double) * nf);
  xpred = malloc(sizeof(double) * nf);
  if (!xstop || !xpred) { free(xstop); free(xpred); return fail(err, SHW_ENOMEM, "out of memory"); }
  if (!a->set[F_QUIET]) msg("shwave graded: %d frequencies, %d points along the plate", nf, nx);
  rc = shw_graded_stop_eta(p, eta, M0, nf, f, dc, xstop, xpred, err);
  if (rc == SHW_OK && (rc = out_open(&of, a->s[F_STOP], "--stop", err)) == SHW_OK) {
    fprintf(of.f, "f_Hz,x_stop_m,x_stop_pred_m\n");
    for (j = 0; j < nf; j++) {
      fprintf(of.f, "%.9g,", f[j]);
      if (xstop[j] >= 0) fprintf(of.f, "%.6g", xstop[j]);
      fprintf(of.f, ",");
      if (xpred[j] >= 0) fprintf(of.f, "%.6g", xpred[j]);
      fprintf(of.f, "\n");
    }
    rc = out_close(&of, "--stop", err);
  }
  if (rc == SHW_OK && a->set[F_SVG]) rc = graded_stop_svg(a, p, nf, f, xstop, xpred, dc, title, err);
  free(xstop); free(xpred);
  return rc;
}

#define MAP_SVG_COLS 240  /* graded --map --svg: columns of the heat map at most (each the largest |u| it covers) */

static void heat_colour(double t, char *buf, size_t n);  /* with cbands, below */

/* graded --map --svg: the heat map of absu[j nx + i] = |u(0, xa + i step)| /
** |u_inc| at f[j], x2 across, f up, in at most MAP_SVG_COLS columns, with a
** colour bar.  Returns a status. */
static int graded_map_svg(const cli *a, int nf, const double *f, double xa, double step, int nx, const double *absu,
                          const char *title, char *err)
{
  outfile of;
  svg g;
  char t[240], col[16];
  double df = nf > 1 ? f[1] - f[0] : 1e3, top = 0.0, xb = xa + step * (nx - 1);
  int i, j, rc, nc = nx < MAP_SVG_COLS ? nx : MAP_SVG_COLS;
  for (i = 0; i < nf * nx; i++) top = fmax(top, absu[i]);
  if (!(top > 0)) top = 1.0;
  if ((rc = out_open(&of, a->s[F_SVG], "--svg", err)) != SHW_OK) return rc;
  snprintf(t, sizeof t, "%s: |u| along the mid-plane at every frequency", title);
  svg_begin_key(&g, of.f, 850, 520, xa, xb, (f[0] - 0.5 * df) / 1e3, (f[nf - 1] + 0.5 * df) / 1e3, t,
                "colour: |u(x1 = 0, x2)| / |u_inc| (the incident SH0 wave enters at the left)", "x2 [m]", "frequency f [kHz]", 90);
  for (j = 0; j < nf; j++)
    for (i = 0; i < nc; i++) {
      int k0 = (int)((double)nx * i / nc), k1 = (int)((double)nx * (i + 1) / nc), k;
      double v = 0.0;
      for (k = k0; k < k1; k++) v = fmax(v, absu[(size_t)j * nx + k]);
      heat_colour(v / top, col, sizeof col);
      svg_rect(&g, xa + (xb - xa) * i / nc, xa + (xb - xa) * (i + 1) / nc, (f[j] - 0.5 * df) / 1e3, (f[j] + 0.5 * df) / 1e3,
               col, 1.0);
    }
  svg_colorbar(&g, heat_colour, 0.0, top, 5, "|u| / |u_inc| [-]");
  svg_end(&g);
  return out_close(&of, "--svg", err);
}

/* graded --map: |u(0, x2)| / |u_inc| on shw_graded_stop's grid at each of
** the nf frequencies f, by the library's shw_graded_map; CSV f_Hz,x_m,abs_u
** and the --svg heat map.  Returns a status. */
static int graded_map(const cli *a, const shw_plate *p, double eta, int M0, const double *f, int nf, const char *title,
                      char *err)
{
  outfile of;
  double *absu, xa, step;
  int i, j, rc, nx;
  shw_graded_stop_grid(p, &xa, &step, &nx);  /* the grid, times the frequencies, checked before the work */
  if ((double)nx * nf > CLI_GRIDMAX)
    return fail(err, SHW_EINPUT, "--map: the scan along the plate (%d points) times %d frequencies is more than %.0f values", nx, nf,
                CLI_GRIDMAX);
  if (!(absu = malloc(sizeof(double) * (size_t)nx * nf))) return fail(err, SHW_ENOMEM, "out of memory");
  if (!a->set[F_QUIET]) msg("shwave graded: %d frequencies, %d points along the plate", nf, nx);
  rc = shw_graded_map(p, eta, M0, nf, f, absu, err);
  if (rc == SHW_OK && (rc = out_open(&of, a->s[F_MAP], "--map", err)) == SHW_OK) {
    fprintf(of.f, "f_Hz,x_m,abs_u\n");
    for (j = 0; j < nf; j++)
      for (i = 0; i < nx; i++) fprintf(of.f, "%.9g,%.9g,%.6g\n", f[j], xa + step * i, absu[(size_t)j * nx + i]);
    rc = out_close(&of, "--map", err);
  }
  if (rc == SHW_OK && a->set[F_SVG]) rc = graded_map_svg(a, nf, f, xa, step, nx, absu, title, err);
  free(absu);
  return rc;
}

/* The response of a graded sweep at nrx receivers: |u| at receiver i and
** frequency j in absu[j nrx + i], the power fractions R[j], T[j]; eta > 0
** adds the absorbed A = 1 - R - T. */
typedef struct {
  const double *f, *absu, *R, *T, *xr;
  const char (*names)[32];
  int nf, nrx;
  double eta;
} graded_resp;

/* graded --out --svg: one panel of |u| against frequency per receiver
** (at most 12), like the paper's Fig. 6; with loss, R, T, A on top.
** Returns a status. */
static int graded_response_svg(const cli *a, const graded_resp *r, const char *title, char *err)
{
  static const char *pal[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f"};
  static const char *const rta[3] = {"R (reflected)", "T (transmitted)", "A (absorbed)"};
  static const char *const rtc[3] = {"#1f5fbf", "#2ca02c", "#c0392b"};
  const double *f = r->f;
  outfile of;
  double *ys, *xs, PH = 150;
  int i, j, q, rc, nf = r->nf, nrx = r->nrx, np = r->nrx < 12 ? r->nrx : 12, lossy = r->eta > 0.0;
  double KW = lossy ? 130 : 0;  /* the power fractions' key beside their panel; every panel as wide */
  if ((rc = out_open(&of, a->s[F_SVG], "--svg", err)) != SHW_OK) return rc;
  ys = malloc(sizeof(double) * nf);
  xs = malloc(sizeof(double) * nf);
  if (!ys || !xs) { free(ys); free(xs); return fail(err, SHW_ENOMEM, "out of memory"); }
  svg_doc_begin(of.f, 700 + KW, 56 + PH * (np + lossy), title, "|u| / |u_inc| on the mid-plane x1 = 0 against frequency, one panel per receiver");
  if (lossy) {  /* issue 10: R, T and the absorbed A = 1 - R - T on top */
    svg gsv;
    char lab[160];
    snprintf(lab, sizeof lab, "power fractions with loss E = %g", r->eta);
    svg_begin_panel_key(&gsv, of.f, np + 1, 50, 700 + KW, PH, f[0] / 1e3, f[nf - 1] / 1e3 + (nf == 1), 0, 1.05, lab, NULL, "",
                        "fraction", KW);
    for (q = 0; q < 3; q++) {
      for (j = 0; j < nf; j++) { xs[j] = f[j] / 1e3; ys[j] = q == 0 ? r->R[j] : q == 1 ? r->T[j] : 1.0 - r->R[j] - r->T[j]; }
      svg_line(&gsv, nf, xs, ys, NULL, rtc[q], 1.3);
      svg_key_line(&gsv, q, '-', rtc[q], 1.3, rta[q]);
    }
    svg_end(&gsv);
  }
  for (i = 0; i < np; i++) {
    svg gsv;
    char lab[160];
    double umax = 0;
    for (j = 0; j < nf; j++) { xs[j] = f[j] / 1e3; ys[j] = r->absu[(size_t)j * nrx + i]; umax = fmax(umax, ys[j]); }
    snprintf(lab, sizeof lab, "%s: x2 = %g m (max %.3g)", r->names[i], r->xr[i], umax);
    svg_begin_panel_key(&gsv, of.f, i + 1, 50 + PH * (i + lossy), 700 + KW, PH, f[0] / 1e3, f[nf - 1] / 1e3 + (nf == 1), 0,
                        umax > 0 ? 1.05 * umax : 1, lab, NULL, i + 1 == np ? "frequency f [kHz]" : "", "|u|", KW);
    svg_line(&gsv, nf, xs, ys, NULL, pal[i % 8], 1.3);
    svg_end(&gsv);
  }
  fputs("</svg>\n", of.f);
  free(ys); free(xs);
  return out_close(&of, "--svg", err);
}

/* graded --out: the response at the receivers (Fig. 6) over the nf
** frequencies f, by the library's shw_graded_sweep_eta; CSV f_Hz,<one
** column per receiver>,R,T[,absorbed] and (without --stop) the --svg panels.
** Returns a status. */
static int graded_response(const cli *a, const shw_plate *p, double eta, int M0, const double *f, int nf, const char *title,
                           char *err)
{
  double xr[MAXRX], x1r[MAXRX], *absu, *R, *T, *A;
  char names[MAXRX][32];
  outfile of;
  int rc, i, j, nrx = 0;
  if ((rc = cli_receivers(a, xr, names, &nrx, err)) != SHW_OK) return rc;
  for (i = 0; i < nrx; i++) x1r[i] = 0.0;
  absu = malloc(sizeof(double) * (size_t)nf * nrx);
  R = malloc(sizeof(double) * nf);
  T = malloc(sizeof(double) * nf);
  A = malloc(sizeof(double) * nf);
  if (!absu || !R || !T || !A) { rc = fail(err, SHW_ENOMEM, "out of memory"); goto done; }
  if (!a->set[F_QUIET]) msg("shwave graded: %d frequencies, %d receivers", nf, nrx);
  if ((rc = shw_graded_sweep_loss(p, eta, M0, nf, f, nrx, x1r, xr, absu, R, T, A, err)) != SHW_OK) {
    if (rc == SHW_EINPUT && strstr(err, "receiver")) {
      char tmp[SHW_ERRLEN];
      memcpy(tmp, err, SHW_ERRLEN);
      fail(err, rc, "--receivers: %.200s", tmp);
    }
    goto done;
  }
  if ((rc = out_open(&of, a->s[F_OUT], "--out", err)) != SHW_OK) goto done;
  fprintf(of.f, "f_Hz");
  for (i = 0; i < nrx; i++) fprintf(of.f, ",%s", names[i]);
  fprintf(of.f, eta > 0.0 ? ",R,T,absorbed\n" : ",R,T\n");  /* issue 20 item 4: unique names */
  for (j = 0; j < nf; j++) {
    fprintf(of.f, "%.9g", f[j]);
    for (i = 0; i < nrx; i++) fprintf(of.f, ",%.9g", absu[(size_t)j * nrx + i]);
    if (eta > 0.0) fprintf(of.f, ",%.9g,%.9g,%.9g\n", R[j], T[j], A[j]);  /* dissipated, from the field */
    else fprintf(of.f, ",%.9g,%.9g\n", R[j], T[j]);
  }
  if ((rc = out_close(&of, "--out", err)) != SHW_OK) goto done;
  if (a->set[F_SVG] && !a->set[F_STOP]) {
    graded_resp r;
    r.f = f; r.absu = absu; r.R = R; r.T = T; r.xr = xr; r.names = (const char (*)[32])names;
    r.nf = nf; r.nrx = nrx; r.eta = eta;
    rc = graded_response_svg(a, &r, title, err);
  }
done:
  free(absu); free(R); free(T); free(A);
  return rc;
}

/* graded: the finite graded plate (Figs. 6-8).  Parses the plate (--case or
** --stubs), then one of: --field (graded_field), or a sweep over frequency
** with --stop (graded_stop) and/or --out (graded_response).  Returns a
** status; the output files are committed by main. */
static int lists_ok(const cli *a, char *err); /* with pulse's lists, below */

static int cmd_graded(const cli *a, char *err)
{
  shw_stub preset[SHW_PRESET_NSTUBS], *owned = NULL;
  shw_plate p;
  double *f = NULL;
  double eta = a->set[F_ETA] ? a->v[F_ETA] : 0.0;  /* issue 10: loss; 0 is the lossless run, byte for byte */
  char title[160];
  int rc, nf = 0, M0 = 0;
  if ((rc = cli_M0(a, &M0, err)) != SHW_OK) return rc;
  if ((rc = cli_plate(a, &p, preset, &owned, err)) != SHW_OK) return rc;
  if ((rc = graded_flags_ok(a, err)) != SHW_OK || (rc = lists_ok(a, err)) != SHW_OK) goto done;
  snprintf(title, sizeof title, "%s", a->set[F_CASE] ? (a->v[F_CASE] == 1 ? "Case 1: graded stub height" : "Case 2: graded stub width")
                                                     : "graded plate");
  if (a->set[F_FIELD]) { rc = graded_field(a, &p, eta, M0, title, err); goto done; }
  if ((rc = cli_freqs(a, &f, &nf, err)) != SHW_OK || (rc = graded_sweep_ok(a, &p, M0, f, nf, err)) != SHW_OK) goto done;
  if (a->set[F_MAP]) { rc = graded_map(a, &p, eta, M0, f, nf, title, err); goto done; }
  if (a->set[F_STOP] && ((rc = graded_stop(a, &p, eta, M0, f, nf, title, err)) != SHW_OK || !a->set[F_OUT])) goto done;
  rc = graded_response(a, &p, eta, M0, f, nf, title, err);
done:
  free(owned); free(f);
  return rc;
}

/* ---------------------------------------------------------------------- */
/* pulse and cg: pulses in time (Figs. 9-11)                              */
/* ---------------------------------------------------------------------- */

#define MAXSNAP 12   /* --snapshots times (each may have a --vtk-series file) */
#define MAXFREQS 64  /* --freqs values */
#define PULSE_LATE_WARN 1e-4  /* rms of the last quarter period over the peak above which the wrap-around is warned of */

/* A comma-separated list of numbers of flag id into x[<= max], each in [lo, hi]. */
static int cli_list(const cli *a, int id, double *x, int max, double lo, double hi, int *n, char *err)
{
  const char *p = a->s[id];
  *n = 0;
  for (;;) {
    const char *end;
    double v = 0;
    if (num_read(p, &v, &end) != NUM_OK || !(v >= lo && v <= hi) || (*end != ',' && *end != '\0'))
      return fail(err, SHW_EINPUT, "--%s: '%s' is not a comma-separated list of numbers in [%g, %g] [%s]", FLAGS[id].name,
                  a->s[id], lo, hi, FLAGS[id].unit);
    if (*n == max) return fail(err, SHW_EINPUT, "--%s: at most %d values", FLAGS[id].name, max);
    x[(*n)++] = v;
    if (*end == '\0') break;
    p = end + 1;
  }
  return SHW_OK;
}

/* The lists --receivers and --snapshots (pulse: times up to --tmax) checked
** before any estimate or progress line (issue 24: a refusal is the only
** line); the commands read them again where they use them. */
static int lists_ok(const cli *a, char *err)
{
  double x[MAXRX > MAXSNAP ? MAXRX : MAXSNAP];
  char names[MAXRX][32];
  int n, rc = SHW_OK;
  if (a->set[F_RECEIVERS]) rc = cli_receivers(a, x, names, &n, err);
  if (rc == SHW_OK && a->set[F_SNAPSHOTS] && a->set[F_TMAX]) rc = cli_list(a, F_SNAPSHOTS, x, MAXSNAP, 0.0, a->v[F_TMAX], &n, err);
  return rc;
}

/* pulse: the flags that must or must not come together.  Returns SHW_OK or
** SHW_EINPUT naming the flag. */
static int pulse_flags_ok(const cli *a, char *err)
{
  if (!a->set[F_F0]) return fail(err, SHW_EINPUT, "--f0 is required: the centre frequency of the burst [Hz]");
  if (!a->set[F_TMAX]) return fail(err, SHW_EINPUT, "--tmax is required: the length of the signal [s]");
  if (a->set[F_VTKSERIES] && !a->set[F_SNAPSHOTS]) return fail(err, SHW_EINPUT, "--vtk-series needs --snapshots (its times)");
  if (a->set[F_SNAPSHOTS] && a->set[F_RECEIVERS]) return fail(err, SHW_EINPUT, "--snapshots and --receivers do not go together");
  return SHW_OK;
}

/* pulse: the synthesis grid *P of a cyc-cycle burst at --f0 from xsrc
** (shw_pulse_grid), its band inside the plate's frequency range, and its
** cost under the gate.  Returns a status naming the flag. */
static int pulse_grid_ok(const cli *a, const shw_plate *p, int M0, double cyc, double xsrc, shw_pulse *P, char *err)
{
  double secs, bytes;
  int rc;
  if ((rc = shw_pulse_grid(P, a->v[F_F0], cyc, xsrc, a->v[F_TMAX], err)) != SHW_OK) {
    char tmp[SHW_ERRLEN];
    memcpy(tmp, err, SHW_ERRLEN);
    return fail(err, rc, "--tmax (with --f0 %g Hz, --cycles %g): %.200s", a->v[F_F0], cyc, tmp);
  }
  if ((rc = plate_freq_ok(p, P->j0 / P->T, "--f0 (the lowest frequency of its band)", err)) != SHW_OK ||
      (rc = plate_freq_ok(p, (P->j0 + P->nf - 1) / P->T, "--f0 (the highest frequency of its band)", err)) != SHW_OK)
    return rc;
  cost_plate(p, M0, (double)P->nf * (a->set[F_VTKSERIES] ? 2.0 : 1.0) * COST_PULSE_FACTOR, &secs, &bytes);
  return cost_gate(a, secs, bytes, "--tmax", "the Fourier synthesis", err);
}

/* The run of one pulse command: the plate, its loss eta, the plate's modes
** M0, the synthesis grid P of a cyc-cycle burst from x2 = xsrc, the pictures'
** title. */
typedef struct {
  const shw_plate *p;
  const shw_pulse *P;
  double eta, cyc, xsrc;
  int M0;
  const char *title;
} pulse_run;

/* pulse --snapshots --svg: one panel per time ts[j] of u[j n + i] on the
** mid-plane at x2 = xs[i] (i < n), from xa to xb.  Returns a status. */
static int pulse_snapshots_svg(const cli *a, const pulse_run *r, int n, const double *xs, double xa, double xb, int nts,
                               const double *ts, const double *u, char *err)
{
  outfile of;
  double PH = 150, umax = 0;
  int i, j, rc;
  for (i = 0; i < n * nts; i++) umax = fmax(umax, fabs(u[i]));
  if ((rc = out_open(&of, a->s[F_SVG], "--svg", err)) != SHW_OK) return rc;
  svg_doc_begin(of.f, 760, 56 + PH * nts, r->title, "u on the mid-plane x1 = 0 along the plate, one panel per time; stubs in grey");
  for (j = 0; j < nts; j++) {
    svg gsv;
    char lab[160];
    snprintf(lab, sizeof lab, "t = %g ms", ts[j] * 1e3);
    svg_begin_panel(&gsv, of.f, j + 1, 50 + PH * j, 760, PH, xa, xb, -1.1 * umax, 1.3 * umax, lab, NULL,
                    j + 1 == nts ? "x2 [m]" : "", "u / u_inc");
    svg_stub_profile(&gsv, r->p);
    svg_line(&gsv, n, xs, u + (size_t)j * n, NULL, "#08519c", 1.0);
    svg_end(&gsv);
  }
  fputs("</svg>\n", of.f);
  return out_close(&of, "--svg", err);
}

/* pulse --vtk-series P: the 2-D field u at each time ts[j] as the VTK file
** P_<j>.vtk on a grid of 4 points per plate thickness (points just outside
** the solid take their nearest plate value).  Returns a status. */
static int pulse_vtk_series(const cli *a, const pulse_run *r, int nts, const double *ts, char *err)
{
  static const char *const vn[1] = {"u"};
  const shw_plate *p = r->p;
  shw_graded *g = NULL;
  outfile of;
  vtk_grid vg;
  double lo, hi, top, bot, *ze = NULL, *xe = NULL, *ue = NULL, *vals = NULL;
  int i, j, rc, np = 0, nq, iz, *src = NULL;
  shw_plate_span(p, &lo, &hi);
  plate_extent(p, &top, &bot);
  vg.dx = 2 * p->h / 4;  /* 4 cells across the plate: the field at nf frequencies is costly */
  vg.xa = lo - 0.1 * (hi - lo + 0.1);
  if ((rc = grid_size(hi + 0.1 * (hi - lo + 0.1) - vg.xa, vg.dx, 0.0, 1, "--vtk-series", "the VTK grid's length", &vg.nx, err)) !=
          SHW_OK ||
      (rc = grid_size(top - bot, vg.dx, 0.5, vg.nx, "--vtk-series", "the VTK grid (4 points per plate thickness)", &vg.nz, err)) !=
          SHW_OK)
    return rc;
  vg.bot = bot; vg.top = top;
  nq = vg.nx * vg.nz;
  if ((rc = shw_graded_solve(p, r->P->f0, 4, &g, err)) != SHW_OK) return rc;  /* for the geometry only */
  ze = malloc(sizeof(double) * nq); xe = malloc(sizeof(double) * nq); src = malloc(sizeof(int) * nq);
  vals = malloc(sizeof(double) * nq);
  if (!ze || !xe || !src || !vals) rc = fail(err, SHW_ENOMEM, "out of memory");
  for (iz = 0; rc == SHW_OK && iz < vg.nz; iz++)
    for (i = 0; i < vg.nx; i++) {
      double z;
      src[iz * vg.nx + i] = -1;
      if (vtk_source(g, p, vtk_z(&vg, iz), vtk_x(&vg, i), &z)) { ze[np] = z; xe[np] = vtk_x(&vg, i); src[iz * vg.nx + i] = np++; }
    }
  if (rc == SHW_OK && !(ue = malloc(sizeof(double) * (size_t)(np > 0 ? np : 1) * nts))) rc = fail(err, SHW_ENOMEM, "out of memory");
  if (rc == SHW_OK && !a->set[F_QUIET]) msg("shwave pulse: --vtk-series: %d points, %d times", np, nts);
  if (rc == SHW_OK) rc = shw_pulse_snapshots_eta(p, r->eta, r->M0, r->P, np, ze, xe, nts, ts, ue, err);
  for (j = 0; rc == SHW_OK && j < nts; j++) {
    char path[1100], head[160];
    snprintf(path, sizeof path, "%.1000s_%03d.vtk", a->s[F_VTKSERIES], j);
    for (i = 0; i < nq; i++) vals[i] = src[i] < 0 ? 0.0 : ue[(size_t)j * np + src[i]];
    if ((rc = out_open(&of, path, "--vtk-series", err)) != SHW_OK) break;
    snprintf(head, sizeof head, "shwave %s pulse at t = %.9g s: u / u_inc (f0 = %.9g Hz, %g cycles)", SHW_VERSION, ts[j], r->P->f0,
             r->cyc);
    vtk_write(of.f, head, &vg, graded_inside, g, 1, vn, vals);
    rc = out_close(&of, "--vtk-series", err);
  }
  shw_graded_free(g);
  free(ze); free(xe); free(src); free(vals); free(ue);
  return rc;
}

/* pulse --snapshots: u along the mid-plane at the nts times ts (Fig. 10),
** by the library's shw_pulse_snapshots_eta, 5 points per plate thickness;
** CSV x_m,u_at_<t>s,..., then --svg and --vtk-series.  Returns a status. */
static int pulse_snapshots(const cli *a, const pulse_run *r, int nts, const double *ts, char *err)
{
  outfile of;
  double lo, hi, xa, xb, dx = 2 * r->p->h / 5, *xs = NULL, *zs = NULL, *u = NULL;
  int i, j, n, rc;
  shw_plate_span(r->p, &lo, &hi);
  xa = fmin(r->xsrc, lo) - 0.05;
  xb = hi + 0.1;
  if ((rc = grid_size(xb - xa, dx, 0.0, nts, "--snapshots", "the mid-plane line (5 points per plate thickness) times the times", &n,
                      err)) != SHW_OK)
    return rc;
  xs = malloc(sizeof(double) * n);
  zs = calloc(n, sizeof(double));
  u = malloc(sizeof(double) * (size_t)n * nts);
  if (!xs || !zs || !u) { rc = fail(err, SHW_ENOMEM, "out of memory"); goto done; }
  for (i = 0; i < n; i++) xs[i] = xa + dx * i;
  if ((rc = shw_pulse_snapshots_eta(r->p, r->eta, r->M0, r->P, n, zs, xs, nts, ts, u, err)) != SHW_OK) goto done;
  if ((rc = out_open(&of, a->s[F_OUT], "--out", err)) != SHW_OK) goto done;
  fprintf(of.f, "x_m");
  for (j = 0; j < nts; j++) fprintf(of.f, ",u_at_%gs", ts[j]);
  fprintf(of.f, "\n");
  for (i = 0; i < n; i++) {
    fprintf(of.f, "%.9g", xs[i]);
    for (j = 0; j < nts; j++) fprintf(of.f, ",%.9g", u[(size_t)j * n + i]);
    fprintf(of.f, "\n");
  }
  if ((rc = out_close(&of, "--out", err)) != SHW_OK) goto done;
  if (a->set[F_SVG]) rc = pulse_snapshots_svg(a, r, n, xs, xa, xb, nts, ts, u, err);
  if (rc == SHW_OK && a->set[F_VTKSERIES]) rc = pulse_vtk_series(a, r, nts, ts, err);  /* the 2-D field at the same times */
done:
  free(u); free(xs); free(zs);
  return rc;
}

/* pulse --svg (receivers): the incident burst, then one panel per receiver
** xr[i] of u[i P.nt + j] at t = j dt (j < n; at most 4000 points a panel).
** Returns a status. */
static int pulse_receivers_svg(const cli *a, const pulse_run *r, int nrx, const double *xr, int n, const double *u, char *err)
{
  static const char *pal[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f"};
  const shw_pulse *P = r->P;
  outfile of;
  double PH = 140, *tt, *yy;
  int i, j, rc, np = nrx < 11 ? nrx + 1 : 12, m = 0, step = n / 4000 + 1;
  if ((rc = out_open(&of, a->s[F_SVG], "--svg", err)) != SHW_OK) return rc;
  tt = malloc(sizeof(double) * n);
  yy = malloc(sizeof(double) * n);
  if (!tt || !yy) { free(tt); free(yy); return fail(err, SHW_ENOMEM, "out of memory"); }
  svg_doc_begin(of.f, 760, 56 + PH * np, r->title, "incident signal at the source, then u on the mid-plane x1 = 0 at each receiver");
  for (i = 0; i < np; i++) {
    svg gsv;
    char lab[160];
    double ymax = 0;
    for (j = 0, m = 0; j < n; j += step, m++) {
      tt[m] = j * P->dt * 1e3;
      yy[m] = i == 0 ? shw_burst(P->f0, r->cyc, j * P->dt) : u[(size_t)(i - 1) * P->nt + j];
      ymax = fmax(ymax, fabs(yy[m]));
    }
    if (i == 0) snprintf(lab, sizeof lab, "incident at x2 = %g m", r->xsrc);
    else snprintf(lab, sizeof lab, "x2 = %g m (max |u| %.3g)", xr[i - 1], ymax);
    svg_begin_panel(&gsv, of.f, i + 1, 50 + PH * i, 760, PH, 0, P->tmax * 1e3, ymax > 0 ? -1.1 * ymax : -1, ymax > 0 ? 1.1 * ymax : 1,
                    lab, NULL, i + 1 == np ? "time t [ms]" : "", "u");
    svg_line(&gsv, m, tt, yy, NULL, pal[i % 8], 0.8);
    svg_end(&gsv);
  }
  fputs("</svg>\n", of.f);
  free(tt); free(yy);
  return out_close(&of, "--svg", err);
}

/* pulse (receivers): the signals u(t) on the mid-plane at the receivers
** (Fig. 9), by the library's shw_pulse_run_eta, with the wrap-around
** measure on stderr; CSV t_s,incident,u_at_<x>m,... up to tmax, and --svg.
** Returns a status. */
static int pulse_receivers(const cli *a, const pulse_run *r, char *err)
{
  const shw_pulse *P = r->P;
  double xr[MAXRX], x1r[MAXRX], *u, late = 0.0;
  char names[MAXRX][32];
  outfile of;
  int i, j, n, rc, nrx = 0;
  if ((rc = cli_receivers(a, xr, names, &nrx, err)) != SHW_OK) return rc;
  for (i = 0; i < nrx; i++) { x1r[i] = 0.0; snprintf(names[i], 32, "u_at_%gm", xr[i]); }
  if (!(u = malloc(sizeof(double) * (size_t)nrx * P->nt))) return fail(err, SHW_ENOMEM, "out of memory");
  if ((rc = shw_pulse_run_eta(r->p, r->eta, r->M0, P, nrx, x1r, xr, u, NULL, NULL, &late, err)) != SHW_OK) {
    if (rc == SHW_EINPUT && strstr(err, "receiver")) {
      char tmp[SHW_ERRLEN];
      memcpy(tmp, err, SHW_ERRLEN);
      fail(err, rc, "--receivers: %.200s", tmp);
    }
    goto done;
  }
  if (!a->set[F_QUIET] && late <= PULSE_LATE_WARN)
    msg_later("shwave pulse: rms over the last quarter of the period %.1e of the peak (bounds the wrap-around)", late);
  if (late > PULSE_LATE_WARN)
    msg_later("shwave pulse: warning: the response has not decayed within the synthesis period %g s "
                    "(rms over its last quarter %.2g of the peak): the signal may carry wrap-around of that size; "
                    "a longer --tmax helps", P->T, late);
  n = (int)floor(P->tmax / P->dt * (1 + 1e-12)) + 1;  /* the samples in [0, tmax], tmax itself included despite rounding */
  if ((rc = out_open(&of, a->s[F_OUT], "--out", err)) != SHW_OK) goto done;
  fprintf(of.f, "t_s,incident");
  for (i = 0; i < nrx; i++) fprintf(of.f, ",%s", names[i]);
  fprintf(of.f, "\n");
  for (j = 0; j < n; j++) {
    double t = j * P->dt;
    fprintf(of.f, "%.9g,%.9g", t, shw_burst(P->f0, r->cyc, t));
    for (i = 0; i < nrx; i++) fprintf(of.f, ",%.9g", u[(size_t)i * P->nt + j]);
    fprintf(of.f, "\n");
  }
  if ((rc = out_close(&of, "--out", err)) != SHW_OK) goto done;
  if (a->set[F_SVG]) rc = pulse_receivers_svg(a, r, nrx, xr, n, u, err);
done:
  free(u);
  return rc;
}

/* pulse: a Gaussian tone burst through the graded plate (Figs. 9-10).
** Parses the flags and the plate, checks the synthesis grid, then writes
** either --snapshots (pulse_snapshots) or the receivers' signals
** (pulse_receivers).  Returns a status; main commits the files. */
static int cmd_pulse(const cli *a, char *err)
{
  shw_stub preset[SHW_PRESET_NSTUBS], *owned = NULL;
  shw_plate p;
  shw_pulse P;
  pulse_run r;
  double ts[MAXSNAP];
  double xsrc = a->set[F_XSRC] ? a->v[F_XSRC] : -1.0, cyc = a->set[F_CYCLES] ? a->v[F_CYCLES] : 5.0;
  double eta = a->set[F_ETA] ? a->v[F_ETA] : 0.0;  /* issue 10: loss */
  char title[200];
  int rc, nts = 0, M0 = 0;
  if ((rc = pulse_flags_ok(a, err)) != SHW_OK || (rc = lists_ok(a, err)) != SHW_OK) return rc;
  if ((rc = cli_M0(a, &M0, err)) != SHW_OK) return rc;
  if ((rc = cli_plate(a, &p, preset, &owned, err)) != SHW_OK) return rc;
  if ((rc = pulse_grid_ok(a, &p, M0, cyc, xsrc, &P, err)) != SHW_OK) goto done;
  snprintf(title, sizeof title, "%s: %g-cycle Gaussian burst at %g kHz from x2 = %g m",
           a->set[F_CASE] ? (a->v[F_CASE] == 1 ? "Case 1" : "Case 2") : "graded plate", cyc, P.f0 / 1e3, xsrc);
  if (a->set[F_SNAPSHOTS] && (rc = cli_list(a, F_SNAPSHOTS, ts, MAXSNAP, 0.0, P.tmax, &nts, err)) != SHW_OK) goto done;
  if (!a->set[F_QUIET])
    msg("shwave pulse: %d frequencies %.6g-%.6g kHz (df = %g Hz, period %g s), %d samples", P.nf,
            P.j0 / P.T / 1e3, (P.j0 + P.nf - 1) / P.T / 1e3, 1.0 / P.T, P.T, P.nt);
  r.p = &p; r.P = &P; r.eta = eta; r.cyc = cyc; r.xsrc = xsrc; r.M0 = M0; r.title = title;
  rc = a->set[F_SNAPSHOTS] ? pulse_snapshots(a, &r, nts, ts, err) : pulse_receivers(a, &r, err);
done:
  free(owned);
  return rc;
}

/* The run of one cg command: the plate p (ns stubs), its loss eta and modes
** M0, the nfq frequencies fq, and the cyc-cycle bursts from x2 = xsrc over
** tmax that measure the time of flight. */
typedef struct {
  const shw_plate *p;
  const double *fq;
  double cyc, xsrc, tmax, eta;
  int nfq, ns, M0;
} cg_run;

/* cg: every frequency inside the plate's range and with a valid burst
** (shw_pulse_grid), then the cost of the bursts and of the local cells'
** band searches (options o) under the gate.  Returns a status naming
** --freqs. */
static int cg_check(const cli *a, const cg_run *r, const shw_opts *o, char *err)
{
  shw_pulse P;
  double secs = 0, bytes, s1, nft = 0;
  int i, j, rc;
  for (j = 0; j < r->nfq; j++) {
    if ((rc = plate_freq_ok(r->p, r->fq[j], "--freqs", err)) != SHW_OK) return rc;
    if ((rc = shw_pulse_grid(&P, r->fq[j], r->cyc, r->xsrc, r->tmax, err)) != SHW_OK) {  /* name the frequency, not only tmax */
      char tmp[SHW_ERRLEN];
      memcpy(tmp, err, SHW_ERRLEN);
      return fail(err, rc, "--freqs: %g Hz (a %g-cycle burst in --tmax = %g s): %.150s", r->fq[j], r->cyc, r->tmax, tmp);
    }
  }
  for (j = 0; j < r->nfq; j++) {
    (void)shw_pulse_grid(&P, r->fq[j], r->cyc, r->xsrc, r->tmax, NULL);  /* checked above */
    nft += P.nf;
  }
  cost_plate(r->p, r->M0, nft * COST_PULSE_FACTOR, &secs, &bytes);
  for (i = 0; i < r->ns; i++) {  /* the local cells */
    shw_cell c;
    double b1;
    if (shw_stub_cell(r->p, i, &c, NULL) != SHW_OK) continue;
    cost_cell(&c, o->N, -1, o->fmax, -1, 2.0 * r->nfq, &s1, &b1);
    secs += s1;
  }
  return cost_gate(a, secs, bytes, "--freqs", "the group velocities", err);
}

/* Two cells with every size and material the same. */
static int cell_same(const shw_cell *a, const shw_cell *b)
{
  return a->l == b->l && a->h == b->h && a->d_up == b->d_up && a->w_up == b->w_up && a->d_down == b->d_down &&
         a->w_down == b->w_down && a->mu == b->mu && a->rho == b->rho;
}

/* cg (a): the Bloch group velocity of each stub's own cell (stubs in the
** order idx) at each frequency, by the library's shw_stub_cell and
** shw_bloch_cg_freqs (options o; the band grid once for all frequencies,
** and a cell equal to the previous stub's not solved again): cgl[j ns + i],
** -1 where no wave propagates.  Returns a status. */
static int cg_local(const cli *a, const cg_run *r, const shw_opts *o, const int *idx, double *cgl, char *err)
{
  int i, j, rc, ns = r->ns;
  double K[MAXFREQS], cg[MAXFREQS];
  shw_cell prev = {0, 0, 0, 0, 0, 0, 0, 0};
  for (i = 0; i < ns; i++) {
    shw_cell c;
    if ((rc = shw_stub_cell(r->p, idx[i], &c, err)) != SHW_OK) return rc;
    if (i == 0 || !cell_same(&c, &prev))
      if ((rc = shw_bloch_cg_freqs(&c, o, r->nfq, r->fq, 0, K, cg, NULL, err)) != SHW_OK) return rc;
    prev = c;
    for (j = 0; j < r->nfq; j++) cgl[(size_t)j * ns + i] = K[j] < 0 ? -1.0 : cg[j];
    if (!a->set[F_QUIET] && (i + 1) % 20 == 0) msg("shwave cg: local cells %d/%d", i + 1, ns);
  }
  return SHW_OK;
}

/* cg (b): the time of flight of the envelope peak of a narrow-band burst at
** each frequency between the stubs at xr (the library's shw_cg_tof_many:
** the bursts share tmax, so one sweep serves them all): cgt[j ns + i], -1
** where stopped.  Returns a status. */
static int cg_tof(const cli *a, const cg_run *r, const double *xr, double *cgt, char *err)
{
  shw_pulse P[MAXFREQS];
  int j, rc;
  for (j = 0; j < r->nfq; j++) {
    if ((rc = shw_pulse_grid(&P[j], r->fq[j], r->cyc, r->xsrc, r->tmax, err)) != SHW_OK) return rc;
    if (!a->set[F_QUIET]) msg("shwave cg: %g Hz: a %g-cycle burst, %d frequencies", r->fq[j], r->cyc, P[j].nf);
  }
  /* issue 10: the bursts feel the loss; cg_local is the lossless band's */
  return shw_cg_tof_many(r->p, r->eta, r->M0, r->nfq, P, r->ns, xr, cgt, NULL, err);
}

/* cg --svg: per frequency, the local group velocities cgl (line) and the
** time-of-flight ones cgt (dots) against the stub positions xr, up to
** ymax.  Returns a status. */
static int cg_svg(const cli *a, const cg_run *r, const double *xr, const double *cgl, const double *cgt, double ymax, char *err)
{
  static const char *pal[] = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f"};
  outfile of;
  svg gsv;
  char title[160];
  int i, j, rc, ns = r->ns, *ok;
  if ((rc = out_open(&of, a->s[F_SVG], "--svg", err)) != SHW_OK) return rc;
  if (!(ok = malloc(sizeof(int) * ns))) return fail(err, SHW_ENOMEM, "out of memory");
  snprintf(title, sizeof title, "%s: group velocity along the plate",
           a->set[F_CASE] ? (a->v[F_CASE] == 1 ? "Case 1" : "Case 2") : "graded plate");
  svg_begin(&gsv, of.f, 700, 460, xr[0] - 0.02, xr[ns - 1] + 0.02, 0, 1.1 * ymax, title,
            "lines: local Bloch group velocity of each stub's cell; dots: time of flight of the envelope peak",
            "x2 [m]", "group velocity c_g [m/s]");
  for (j = 0; j < r->nfq; j++) {
    char lab[160];
    for (i = 0; i < ns; i++) ok[i] = cgl[(size_t)j * ns + i] >= 0;
    svg_line(&gsv, ns, xr, cgl + (size_t)j * ns, ok, pal[j % 8], 1.5);
    for (i = 0; i < ns; i++)
      if (cgt[(size_t)j * ns + i] >= 0) svg_marker(&gsv, xr[i], cgt[(size_t)j * ns + i], '.', pal[j % 8]);
    snprintf(lab, sizeof lab, "%g kHz", r->fq[j] / 1e3);
    if (j < 12) svg_legend(&gsv, j, '-', pal[j % 8], lab);
  }
  svg_end(&gsv);
  free(ok);
  return out_close(&of, "--svg", err);
}

/* cg: group velocity along the plate (Fig. 11).  Parses the flags and the
** plate, checks (cg_check), computes the local (cg_local) and the
** time-of-flight (cg_tof) velocities, writes the CSV
** x_m,f_Hz,cg_local_mps,cg_tof_mps (empty where none) and --svg.  Returns
** a status; main commits the files. */
static int cmd_cg(const cli *a, char *err)
{
  shw_stub preset[SHW_PRESET_NSTUBS], *owned = NULL;
  shw_plate p;
  cg_run r;
  double fq[MAXFREQS], *cgl = NULL, *cgt = NULL, *xr = NULL, fhi = 0, ymax = 0;
  int rc, nfq = 0, ns, i, j, *idx = NULL, M0 = 0;
  shw_opts o;
  outfile of;
  if (!a->set[F_FREQS]) return fail(err, SHW_EINPUT, "--freqs is required: the frequencies f1,f2,... [Hz]");
  if ((rc = cli_list(a, F_FREQS, fq, MAXFREQS, 1e-300, 1e15, &nfq, err)) != SHW_OK) return rc;
  if ((rc = cli_M0(a, &M0, err)) != SHW_OK) return rc;
  if ((rc = cli_plate(a, &p, preset, &owned, err)) != SHW_OK) return rc;
  ns = p.nstubs;
  if (ns < 2) { rc = fail(err, SHW_EINPUT, "cg needs at least two stubs (a local cell's period is their spacing)"); goto done; }
  r.p = &p; r.fq = fq; r.nfq = nfq; r.ns = ns; r.M0 = M0;
  r.xsrc = a->set[F_XSRC] ? a->v[F_XSRC] : -0.2;
  r.cyc = a->set[F_CYCLES] ? a->v[F_CYCLES] : 10.0;
  r.tmax = a->set[F_TMAX] ? a->v[F_TMAX] : 1.5e-3;
  r.eta = a->set[F_ETA] ? a->v[F_ETA] : 0.0;  /* issue 10: loss */
  shw_opts_default(&o);
  o.N = a->set[F_N] ? (int)a->v[F_N] : 8;
  for (j = 0; j < nfq; j++) fhi = fmax(fhi, fq[j]);
  o.fmax = 1.5 * fhi;
  if ((rc = cg_check(a, &r, &o, err)) != SHW_OK) goto done;
  idx = malloc(sizeof(int) * ns);
  cgl = malloc(sizeof(double) * (size_t)ns * nfq);
  cgt = malloc(sizeof(double) * (size_t)ns * nfq);
  xr = malloc(sizeof(double) * ns);
  if (!idx || !cgl || !cgt || !xr) { rc = fail(err, SHW_ENOMEM, "out of memory"); goto done; }
  shw_plate_order(&p, idx);
  for (i = 0; i < ns; i++) xr[i] = p.stubs[idx[i]].x;
  if ((rc = cg_local(a, &r, &o, idx, cgl, err)) != SHW_OK || (rc = cg_tof(a, &r, xr, cgt, err)) != SHW_OK) goto done;
  if ((rc = out_open(&of, a->s[F_OUT], "--out", err)) != SHW_OK) goto done;
  fprintf(of.f, "x_m,f_Hz,cg_local_mps,cg_tof_mps\n");
  for (j = 0; j < nfq; j++)
    for (i = 0; i < ns; i++) {
      double l = cgl[(size_t)j * ns + i], t = cgt[(size_t)j * ns + i];
      fprintf(of.f, "%.9g,%.9g,", xr[i], fq[j]);
      if (l >= 0) fprintf(of.f, "%.9g", l);
      fprintf(of.f, ",");
      if (t >= 0) fprintf(of.f, "%.6g", t);
      fprintf(of.f, "\n");
      ymax = fmax(ymax, fmax(l, t));
    }
  if ((rc = out_close(&of, "--out", err)) != SHW_OK) goto done;
  if (a->set[F_SVG]) rc = cg_svg(a, &r, xr, cgl, cgt, ymax, err);
done:
  free(owned); free(idx); free(cgl); free(cgt); free(xr);
  return rc;
}

/* ---------------------------------------------------------------------- */
/* cbands: complex band structure of one cell, or of a plate's local cells */
/* ---------------------------------------------------------------------- */

/* A sequential colour for t in [0, 1]: white, orange, red, dark red. */
static void heat_colour(double t, char *buf, size_t n)
{
  static const double st[4][3] = {{255, 255, 255}, {253, 174, 97}, {215, 25, 28}, {90, 0, 10}};
  double u = (t < 0 ? 0 : t > 1 ? 1 : t) * 3.0, r;
  int i = u >= 3.0 ? 2 : (int)u, c[3], q;
  r = u - i;
  for (q = 0; q < 3; q++) c[q] = (int)(st[i][q] + r * (st[i + 1][q] - st[i][q]) + 0.5);
  snprintf(buf, n, "#%02x%02x%02x", c[0], c[1], c[2]);
}

/* cbands --case/--stubs --svg: the heat map of imk[i nf + j] (Im k of stub
** i's cell, at x2 = xs[i], frequency f[j]) up to kmax, white in the pass
** bands, with a colour key.  Returns a status. */
static int cbands_plate_svg(const cli *a, double eta, int ns, const double *xs, int nf, const double *f, const double *imk,
                            double kmax, char *err)
{
  outfile of;
  svg g;
  char title[160], sub[200], col[16];
  double df = nf > 1 ? f[1] - f[0] : 1e3, top = kmax > 0 ? kmax : 1.0;
  int i, j, rc;
  if ((rc = out_open(&of, a->s[F_SVG], "--svg", err)) != SHW_OK) return rc;
  snprintf(title, sizeof title, "%s: where each frequency dies (complex band map of the local cells)",
           a->set[F_CASE] ? (a->v[F_CASE] == 1 ? "Case 1" : "Case 2") : "graded plate");
  snprintf(sub, sizeof sub, "colour: Im k [1/m] of the least evanescent symmetric Bloch wave of each stub's cell (white: pass band%s)",
           eta > 0 ? ", loss included" : "");
  svg_begin_key(&g, of.f, 850, 520, xs[0] - 0.5 * (xs[1] - xs[0]), xs[ns - 1] + 0.5 * (xs[ns - 1] - xs[ns - 2]),
                (f[0] - 0.5 * df) / 1e3, (f[nf - 1] + 0.5 * df) / 1e3, title, sub, "x2 [m] (stub centre)", "frequency f [kHz]", 90);
  for (i = 0; i < ns; i++) {
    double xa = i == 0 ? xs[0] - 0.5 * (xs[1] - xs[0]) : 0.5 * (xs[i - 1] + xs[i]);
    double xb = i + 1 == ns ? xs[i] + 0.5 * (xs[i] - xs[i - 1]) : 0.5 * (xs[i] + xs[i + 1]);
    for (j = 0; j < nf; j++) {
      double v = imk[(size_t)i * nf + j];
      if (!(v > 0)) continue;
      heat_colour(v / top, col, sizeof col);
      svg_rect(&g, xa, xb, (f[j] - 0.5 * df) / 1e3, (f[j] + 0.5 * df) / 1e3, col, 1.0);
    }
  }
  svg_colorbar(&g, heat_colour, 0.0, top, 5, "Im k [1/m]");
  svg_end(&g);
  return out_close(&of, "--svg", err);
}

/* cbands --case / --stubs: Im k(f, x2) of the least evanescent symmetric
** wave of every stub's own cell (CSV x_m,f_Hz,im_k_per_m; SVG heat map). */
/* Seconds and bytes of the complex bands of cell c (truncation M0 modes of
** the bare plate, 0: CB_M0) at nf frequencies: per frequency the
** eigenproblem of order 2 M0 (~40 (2 M0)^3 units: the Schur form) and the
** cell's steps, (M0 + M)^3, M the modes of its tallest cross-section;
** calibrated (0.3 (M0 + M)^3, x9) on make bench's cbands runs. */
static void cost_cbands(const shw_cell *c, int M0, double nf, double *secs, double *bytes)
{
  double m0 = M0 ? M0 : CB_M0, H = 2 * c->h + (c->w_up > 0 ? c->d_up : 0) + (c->w_down > 0 ? c->d_down : 0);
  double M = m0 * H / (2 * c->h), n = 2 * m0;
  *secs = nf * (40.0 * n * n * n + 0.3 * (m0 + M) * (m0 + M) * (m0 + M)) / COST_GRADED_RATE * 9.0;
  *bytes = 16.0 * (12 * n * n + 4 * (m0 + M) * (m0 + M)) + 1e6;
}

static int cbands_plate(const cli *a, int M0, double eta, char *err)
{
  shw_stub preset[SHW_PRESET_NSTUBS], *owned = NULL;
  shw_plate p;
  double *f = NULL, *imk = NULL, *xs = NULL, kmax = 0.0;
  int rc, nf = 0, ns, i, j, *idx = NULL;
  outfile of;
  if ((rc = cli_plate(a, &p, preset, &owned, err)) != SHW_OK) return rc;
  if ((rc = cli_freqs(a, &f, &nf, err)) != SHW_OK) goto done;
  ns = p.nstubs;
  if (ns < 2) { rc = fail(err, SHW_EINPUT, "cbands --case/--stubs needs at least two stubs (a cell's period is their spacing)"); goto done; }
  idx = malloc(sizeof(int) * ns);
  xs = malloc(sizeof(double) * ns);
  imk = malloc(sizeof(double) * (size_t)ns * nf);
  if (!idx || !xs || !imk) { rc = fail(err, SHW_ENOMEM, "out of memory"); goto done; }
  shw_plate_order(&p, idx);
  {  /* every local cell's bands, under the gate */
    double secs = 0, bytes = 0, s1, b1;
    for (i = 0; i < ns; i++) {
      shw_cell c;
      if (shw_stub_cell(&p, idx[i], &c, NULL) != SHW_OK) continue;
      cost_cbands(&c, M0, nf, &s1, &b1);
      secs += s1;
      bytes = fmax(bytes, b1);
    }
    if ((rc = cost_gate(a, secs, bytes + (double)ns * nf * 40, a->set[F_M0] ? "--M0" : "--df", "the local cells' complex bands", err)) != SHW_OK)
      goto done;
  }
  for (i = 0; i < ns; i++) {
    shw_cell c;
    xs[i] = p.stubs[idx[i]].x;
    if ((rc = shw_stub_cell(&p, idx[i], &c, err)) != SHW_OK) goto done;
    if ((rc = shw_cell_imk(&c, M0, eta, nf, f, imk + (size_t)i * nf, err)) != SHW_OK) goto done;
    if (!a->set[F_QUIET] && (i + 1) % 25 == 0) msg("shwave cbands: local cells %d/%d", i + 1, ns);
  }
  if ((rc = out_open(&of, a->s[F_OUT], "--out", err)) != SHW_OK) goto done;
  fprintf(of.f, "x_m,f_Hz,im_k_per_m\n");
  for (i = 0; i < ns; i++)
    for (j = 0; j < nf; j++) {
      double v = imk[(size_t)i * nf + j];
      fprintf(of.f, "%.9g,%.9g,%.6g\n", xs[i], f[j], v);
      kmax = fmax(kmax, v);
    }
  if ((rc = out_close(&of, "--out", err)) != SHW_OK) goto done;
  if (a->set[F_SVG]) rc = cbands_plate_svg(a, eta, ns, xs, nf, f, imk, kmax, err);
done:
  free(owned); free(f); free(imk); free(xs); free(idx);
  return rc;
}

/* cbands --svg (one cell c): Re k l / pi and Im k (up to kimax) of the nw
** waves w[i nw + j] at each of the nf frequencies f, side by side; filled
** markers: travelling (flux > 1/2).  Returns a status. */
static int cbands_cell_svg(const cli *a, const shw_cell *c, double eta, int nf, const double *f, int nw, const shw_bloch *w,
                           double kimax, char *err)
{
  outfile of;
  svg g;
  char sub[200];
  double PW = 430, fa = f[0] / 1e3, fb = f[nf - 1] / 1e3 + (nf == 1);
  int pnl, i, j, rc;
  if ((rc = out_open(&of, a->s[F_SVG], "--svg", err)) != SHW_OK) return rc;
  snprintf(sub, sizeof sub, "the %d least evanescent forward Bloch waves: circles S, triangles A, dots no parity; filled: travelling%s",
           nw, eta > 0 ? " (loss E included)" : "");
  svg_doc_begin(of.f, 2 * PW, 520, "complex band structure of one cell", sub);
  for (pnl = 0; pnl < 2; pnl++) {
    fprintf(of.f, "<g transform=\"translate(%.0f,0)\">\n", pnl * PW);
    svg_begin_panel(&g, of.f, pnl + 1, 50, PW, 470, 0.0, pnl == 0 ? 1.0 : (kimax > 0 ? 1.05 * kimax : 1.0), fa, fb,
                    pnl == 0 ? "Re k: phase per cell" : "Im k: decay rate", NULL, pnl == 0 ? "Re k l / pi" : "Im k [1/m]",
                    "frequency f [kHz]");
    for (i = 0; i < nf; i++)
      for (j = 0; j < nw; j++) {
        const shw_bloch *b = &w[(size_t)i * nw + j];
        char shape = b->parity == 'S' ? 'S' : b->parity == 'A' ? 'A' : '.';
        if (pnl == 0 && b->im_k * c->l > PI) continue;  /* Re k of waves dying within a cell says little */
        svg_marker(&g, pnl == 0 ? b->re_kl_over_pi : b->im_k, f[i] / 1e3, b->flux > 0.5 ? '.' : shape, parity_color(b->parity));
      }
    svg_end(&g);
    fputs("</g>\n", of.f);
  }
  fputs("</svg>\n", of.f);
  return out_close(&of, "--svg", err);
}

/* cbands: CSV f_Hz,mode,re_kl_over_pi,im_k_per_m,parity,flux of the --modes
** least evanescent forward Bloch waves of one cell; --svg: Re k and Im k
** side by side.  With --case or --stubs: the plate's local cells. */
static int cmd_cbands(const cli *a, char *err)
{
  anycell ac;
  shw_cell c;
  shw_opts o;
  shw_bloch *w = NULL;
  double *f = NULL, eta = a->set[F_ETA] ? a->v[F_ETA] : 0.0, kimax = 0.0;
  int rc, nf = 0, nw = a->set[F_MODES] ? (int)a->v[F_MODES] : 4, i, j, M0 = a->set[F_M0] ? 2 * (int)a->v[F_M0] : 0;
  outfile of;
  if (a->set[F_CELL] && (a->set[F_CASE] || a->set[F_STUBS]))
    return fail(err, SHW_EINPUT, "--cell does not go with --case/--stubs (one cell, or the plate's cells)");
  if (a->set[F_CASE] || a->set[F_STUBS]) {
    static const int geo[] = {F_L, F_D, F_W, F_DUP, F_WUP, F_DDN, F_WDN, F_MODES};
    for (i = 0; i < (int)(sizeof geo / sizeof geo[0]); i++)
      if (a->set[geo[i]])
        return fail(err, SHW_EINPUT, "--%s does not go with --case/--stubs (the plate's stubs give the cells)", FLAGS[geo[i]].name);
    return cbands_plate(a, M0, eta, err);
  }
  if ((rc = cli_anycell(a, &ac, &o, err)) != SHW_OK) return rc;
  c = ac.c;
  for (i = 0; ac.gen && i < ac.g.nstubs; i++)
    if (ac.g.stubs[i].mu != ac.g.mu || ac.g.stubs[i].rho != ac.g.rho)
      return fail(err, SHW_EINPUT, "--cell: the stub of row %d is of its own material: cbands' segment model has stubs of the plate's "
                  "material only (layered cross-sections are not implemented); bands --cell takes it", i + 1);
  if (nw > (M0 ? M0 : CB_M0)) return fail(err, SHW_EINPUT, "--modes: %d is more than the %d plate modes of the truncation (--M0 %d)", nw, M0 ? M0 : CB_M0, (M0 ? M0 : CB_M0) / 2);
  if ((rc = cli_freqs(a, &f, &nf, err)) != SHW_OK) return rc;
  {
    double secs, bytes;
    cost_cbands(&c, M0, nf, &secs, &bytes);
    if ((rc = cost_gate(a, secs, bytes + (double)nf * nw * sizeof(shw_bloch), a->set[F_M0] ? "--M0" : "--df",
                        "the complex bands", err)) != SHW_OK) {
      free(f);
      return rc;
    }
  }
  w = malloc(sizeof(shw_bloch) * (size_t)nf * nw);
  if (!w) { free(f); return fail(err, SHW_ENOMEM, "out of memory"); }
  if (!a->set[F_QUIET]) msg("shwave cbands: %d frequencies, %d waves each", nf, nw);
  rc = ac.gen ? shw_gcell_cbands(&ac.g, M0, eta, nf, f, nw, w, err) : shw_cell_cbands(&c, M0, eta, nf, f, nw, w, err);
  if (rc != SHW_OK) {
    if (ac.gen && rc == SHW_EINPUT) {  /* name the flag */
      char tmp[SHW_ERRLEN];
      memcpy(tmp, err, SHW_ERRLEN);
      fail(err, rc, "--cell: %.200s", tmp);
    }
    goto done;
  }
  if ((rc = out_open(&of, a->s[F_OUT], "--out", err)) != SHW_OK) goto done;
  fprintf(of.f, "f_Hz,mode,re_kl_over_pi,im_k_per_m,parity,flux\n");
  for (i = 0; i < nf; i++)
    for (j = 0; j < nw; j++) {
      const shw_bloch *b = &w[(size_t)i * nw + j];
      double fl = fabs(b->flux) < 5e-7 ? 0.0 : b->flux;  /* no "-0.000000" for the rounding of a zero flux */
      fprintf(of.f, "%.9g,%d,%.9f,%.9g,%c,%.6f\n", f[i], j + 1, b->re_kl_over_pi, b->im_k, b->parity, fl);
      kimax = fmax(kimax, b->im_k);
    }
  if ((rc = out_close(&of, "--out", err)) != SHW_OK) goto done;
  if (a->set[F_SVG]) rc = cbands_cell_svg(a, &c, eta, nf, f, nw, w, kimax, err);
done:
  free(f); free(w);
  return rc;
}

/* ---------------------------------------------------------------------- */
/* design: a stub file from a wanted stop map (issue 11)                  */
/* ---------------------------------------------------------------------- */

#define DESIGN_MAXPTS 10000  /* target points (--target lines) */
#define DESIGN_LINEAR_DX 2.0 /* --linear: one target point per 2 l of x_stop */

/* --target FILE: CSV f_Hz,x_stop_m into malloc'ed f[], x[] (n points). */
static int read_target(const char *path, double **f, double **x, int *n, char *err)
{
  FILE *fp = (errno = 0, fopen(path, "rb"));
  char line[512];
  int lineno = 0;
  *f = *x = NULL;
  *n = 0;
  if (!fp) return fail(err, SHW_EINPUT, "--target: cannot read '%s': %s", path, errno ? strerror(errno) : "fopen failed");
  *f = malloc(sizeof(double) * DESIGN_MAXPTS);
  *x = malloc(sizeof(double) * DESIGN_MAXPTS);
  if (!*f || !*x) { fclose(fp); free(*f); free(*x); *f = *x = NULL; return fail(err, SHW_ENOMEM, "out of memory"); }
  while (fgets(line, sizeof line, fp)) {
    const char *p = line, *e;
    double a = 0, b = 0;
    lineno++;
    if (!strchr(line, '\n') && !feof(fp)) { fclose(fp); return fail(err, SHW_EINPUT, "--target: line %d is too long", lineno); }
    cli_chomp(line);
    if (lineno == 1) {
      if (strcmp(line, "f_Hz,x_stop_m") != 0) { fclose(fp); return fail(err, SHW_EINPUT, "--target: line 1 must be the header f_Hz,x_stop_m"); }
      continue;
    }
    if (line[0] == '\0') continue;
    while (*p == ' ' || *p == '\t') p++;
    if (num_read(p, &a, &e) != NUM_OK || *e != ',') { fclose(fp); return fail(err, SHW_EINPUT, "--target: line %d: expected f_Hz,x_stop_m", lineno); }
    for (p = e + 1; *p == ' ' || *p == '\t'; p++) ;
    if (num_read(p, &b, &e) != NUM_OK || *e != '\0') { fclose(fp); return fail(err, SHW_EINPUT, "--target: line %d: expected f_Hz,x_stop_m", lineno); }
    if (!(a > 0 && a < 1e15) || !(b > -1e6 && b < 1e6)) {
      fclose(fp);
      return fail(err, SHW_EINPUT, "--target: line %d: f must be in (0, 1e15) Hz and x_stop in (-1e6, 1e6) m", lineno);
    }
    if (*n == DESIGN_MAXPTS) { fclose(fp); return fail(err, SHW_EINPUT, "--target: more than %d points", DESIGN_MAXPTS); }
    (*f)[*n] = a; (*x)[*n] = b; (*n)++;
  }
  if (ferror(fp)) {  /* e.g. a directory: fopen succeeds, reading fails */
    int e = errno;
    fclose(fp);
    return fail(err, SHW_EINPUT, "--target: cannot read '%s': %s", path, e ? strerror(e) : "read error");
  }
  fclose(fp);
  if (*n == 0) return fail(err, SHW_EINPUT, "--target: '%s' has no target points", path);
  return SHW_OK;
}

/* --linear F1:X1,F2:X2: points every DESIGN_LINEAR_DX l of x_stop (at least 2). */
static int linear_target(const char *s, double l, double **f, double **x, int *n, char *err)
{
  double v[4] = {0, 0, 0, 0}, f1, x1, f2, x2, m;
  static const char sep[4] = {':', ',', ':', '\0'};
  const char *p = s;
  int i, ok = 1;
  *f = *x = NULL;
  for (i = 0; i < 4 && ok; i++, p++) ok = num_read(p, &v[i], &p) == NUM_OK && *p == sep[i];
  f1 = v[0]; x1 = v[1]; f2 = v[2]; x2 = v[3];
  if (!ok || !(f1 > 0 && f1 < 1e15) || !(f2 > 0 && f2 < 1e15) ||
      !(fabs(x1) < 1e6 && fabs(x2) < 1e6) || f1 == f2)
    return fail(err, SHW_EINPUT, "--linear: '%s' is not F1:X1,F2:X2 (two distinct frequencies in (0, 1e15) Hz, positions in m)", s);
  m = ceil(fabs(x2 - x1) / (DESIGN_LINEAR_DX * l) - 1e-9) + 1;
  *n = m < 2 ? 2 : m > 1000 ? 1000 : (int)m;
  *f = malloc(sizeof(double) * *n);
  *x = malloc(sizeof(double) * *n);
  if (!*f || !*x) { free(*f); free(*x); *f = *x = NULL; return fail(err, SHW_ENOMEM, "out of memory"); }
  for (i = 0; i < *n; i++) {
    double t = i / (*n - 1.0);
    (*f)[i] = f1 + (f2 - f1) * t;
    (*x)[i] = x1 + (x2 - x1) * t;
  }
  return SHW_OK;
}

static void design_progress(void *ctx, int it, double r, double fw)
{
  (void)ctx;
  if (it == 0) msg("shwave design: band-edge rule: max |x_stop - x_target| = %.2f mm (at %.6g kHz)", 1e3 * r, fw / 1e3);
  else msg("shwave design: correction %d: max |x_stop - x_target| = %.2f mm (at %.6g kHz)", it, 1e3 * r, fw / 1e3);
}

/* The stop maps (target, achieved, predicted) over the profile; SHW_OK or SHW_ENOMEM. */
static int design_svg(FILE *fp, const shw_design *d, char grade, char *err)
{
  svg g;
  double f0 = d->f[0] / 1e3, f1 = d->f[d->nf - 1] / 1e3, xmax = 0.0, gmax = 0.0, span = (d->nstubs + 0.5) * (d->stubs[1].x - d->stubs[0].x);
  double *fk = malloc(sizeof(double) * d->nf), *xs = malloc(sizeof(double) * d->nstubs), *gs = malloc(sizeof(double) * d->nstubs);
  int *ok = malloc(sizeof(int) * d->nf), j;
  char sub[200];
  if (!fk || !xs || !gs || !ok) { free(fk); free(xs); free(gs); free(ok); return fail(err, SHW_ENOMEM, "out of memory"); }
  if (f1 <= f0) { f0 -= 1; f1 += 1; }
  for (j = 0; j < d->nf; j++) {
    fk[j] = d->f[j] / 1e3;
    xmax = fmax(xmax, fmax(d->x_target[j], fmax(d->x_stop[j], d->x_stop_pred[j])));
  }
  for (j = 0; j < d->nstubs; j++) {
    xs[j] = d->stubs[j].x;
    gs[j] = 1e3 * (grade == 'd' ? d->stubs[j].d_up : d->stubs[j].w_up);
    gmax = fmax(gmax, gs[j]);
  }
  snprintf(sub, sizeof sub, "max |x_stop - x_target| = %.2f mm at %.6g kHz (band-edge rule alone: %.1f mm)%s", 1e3 * d->residual,
           d->f_worst / 1e3, 1e3 * d->residual_rule, d->met ? "" : ": the target is not met");
  svg_doc_begin(fp, 700, 56 + 420 + 250, "Rainbow design: stop map and stub profile", sub);
  svg_begin_panel(&g, fp, 1, 50, 700, 420, f0, f1, 0.0, 1.08 * fmax(xmax, 1e-3), "stop map: where each frequency stops", NULL,
                  "frequency f [kHz]", "x_stop [m]");
  svg_line(&g, d->nf, fk, d->x_target, NULL, "#999999", 3.0);
  for (j = 0; j < d->nf; j++) ok[j] = d->x_stop_pred[j] >= 0;
  svg_line(&g, d->nf, fk, d->x_stop_pred, ok, "#c0392b", 1.3);
  for (j = 0; j < d->nf; j++)
    if (d->x_stop[j] >= 0) svg_marker(&g, fk[j], d->x_stop[j], 'S', "#1f5fbf");
  svg_key_line(&g, 0, '-', "#999999", 3.0, "target");
  svg_legend(&g, 1, 'o', "#1f5fbf", "achieved (simulated)");
  svg_key_line(&g, 2, '-', "#c0392b", 1.3, "predicted (local Im k)");
  svg_end(&g);
  svg_begin_panel(&g, fp, 2, 50 + 420, 700, 250, 0.0, span, 0.0, 1.1 * fmax(gmax, 1e-3),
                  grade == 'd' ? "the profile: stub height d (width fixed)" : "the profile: stub width w (height fixed)", NULL,
                  "stub centre x2 [m]", grade == 'd' ? "d [mm]" : "w [mm]");
  svg_line(&g, d->nstubs, xs, gs, NULL, "#2ca02c", 1.5);
  for (j = 0; j < d->nstubs; j++) svg_marker(&g, xs[j], gs[j], '.', "#2ca02c");
  svg_end(&g);
  fputs("</svg>\n", fp);
  free(fk); free(xs); free(gs); free(ok);
  return SHW_OK;
}

/* The design options from the flags (a new --l rescales the defaults);
** SHW_OK or SHW_EINPUT naming the flag. */
static int design_opts(const cli *a, shw_design_opts *o, char *err)
{
  double s;
  shw_design_opts_default(o);
  if (a->set[F_GRADE]) {
    if (strcmp(a->s[F_GRADE], "d") == 0) o->grade = 'd';
    else if (strcmp(a->s[F_GRADE], "w") == 0) o->grade = 'w';
    else return fail(err, SHW_EINPUT, "--grade: '%s' is not one of: d, w", a->s[F_GRADE]);
  }
  s = a->set[F_L] ? a->v[F_L] / o->l : 1.0;  /* a new --l rescales the default geometry */
  o->l *= s; o->h *= s; o->fixed *= s;
  if (o->grade == 'd' && a->set[F_D]) return fail(err, SHW_EINPUT, "--d: --grade d designs the heights; give the fixed width with --w");
  if (o->grade == 'w' && a->set[F_W]) return fail(err, SHW_EINPUT, "--w: --grade w designs the widths; give the fixed height with --d");
  if (o->grade == 'd' && a->set[F_W]) o->fixed = a->v[F_W];
  if (o->grade == 'w' && a->set[F_D]) o->fixed = a->v[F_D];
  if (!(o->fixed > 0)) return fail(err, SHW_EINPUT, "--%s: the fixed %s must be > 0 m", o->grade == 'd' ? "w" : "d", o->grade == 'd' ? "width" : "height");
  if (o->grade == 'd' && o->fixed > o->l) return fail(err, SHW_EINPUT, "--w: %g m exceeds the period --l = %g m (allowed: (0, l])", o->fixed, o->l);
  if (a->set[F_DMAX]) o->gmax = a->v[F_DMAX];
  if (o->grade == 'w' && o->gmax > o->l) return fail(err, SHW_EINPUT, "--dmax: with --grade w it bounds the width: %g m exceeds --l = %g m", o->gmax, o->l);
  if (a->set[F_NSTUBS]) o->nstubs = (int)a->v[F_NSTUBS];
  if (a->set[F_DELTAC]) o->delta_c = a->v[F_DELTAC];
  if (!(o->delta_c < 1.0)) return fail(err, SHW_EINPUT, "--delta-c: 1 is not allowed for design (must be in (0, 1))");
  if (!a->set[F_QUIET]) o->progress = design_progress;
  return SHW_OK;
}

/* The simulations of a design at most, as the cost gates count them: the
** band-edge rule and maxit corrections, then the knot fit and the
** Gauss-Newton steps until DSG_POLISH_STALL bring nothing (each: a
** Jacobian of DSG_KNOTS simulations and one trial). */
static double dsg_simulations(int maxit)
{
  int steps = maxit < DSG_POLISH_STALL + 1 ? maxit : DSG_POLISH_STALL + 1;
  return 1.0 + maxit + (maxit > 0 ? 1.0 + steps * (DSG_KNOTS + 1.0) : 0.0);
}

/* issue 14: the cost of the design's n-point simulations, on the typical
** rainbow: sizes rising linearly from 0 to the largest graded size (the
** cost model bounds the corner-exact steps: README, "The promise under hostile input");
** SHW_OK or the gate's refusal. */
static int design_cost(const cli *a, const shw_design_opts *o, int n, char *err)
{
  shw_plate pe;
  shw_stub *se = malloc(sizeof(shw_stub) * (size_t)o->nstubs);
  double secs, bytes, g = o->gmax > 0 ? o->gmax : (o->grade == 'd' ? 0.8 * o->l : o->l);
  int j;
  if (!se) return fail(err, SHW_ENOMEM, "out of memory");
  for (j = 0; j < o->nstubs; j++) {
    double gj = g * (j + 1.0) / o->nstubs;
    se[j].x = (j + 0.5) * o->l;
    se[j].d_up = se[j].d_down = o->grade == 'd' ? gj : o->fixed;
    se[j].w_up = se[j].w_down = o->grade == 'd' ? o->fixed : gj;
  }
  pe.h = o->h; pe.mu = o->mu; pe.rho = o->rho; pe.nstubs = o->nstubs; pe.stubs = se;
  cost_plate(&pe, o->M0, 0.4 * n * dsg_simulations(o->maxit), &secs, &bytes);  /* the polish stops early: ~0.4 of the bound */
  free(se);
  return cost_gate(a, secs, bytes, "--n-stubs", "the design's simulations", err);
}

/* The design's files: --out (the stop maps), --stubs-out, --svg. */
static int design_write(const cli *a, const shw_design *d, char grade, char *err)
{
  outfile of;
  int j, rc;
  if ((rc = out_open(&of, a->s[F_OUT], "--out", err)) != SHW_OK) return rc;
  fprintf(of.f, "f_Hz,x_target_m,x_stop_m,x_stop_pred_m\n");
  for (j = 0; j < d->nf; j++) {
    fprintf(of.f, "%.9g,%.6g,", d->f[j], d->x_target[j]);
    if (d->x_stop[j] >= 0) fprintf(of.f, "%.6g", d->x_stop[j]);
    fprintf(of.f, ",");
    if (d->x_stop_pred[j] >= 0) fprintf(of.f, "%.6g", d->x_stop_pred[j]);
    fprintf(of.f, "\n");
  }
  if ((rc = out_close(&of, "--out", err)) != SHW_OK) return rc;
  if (a->set[F_STUBSOUT]) {
    if ((rc = out_open(&of, a->s[F_STUBSOUT], "--stubs-out", err)) != SHW_OK) return rc;
    fprintf(of.f, "x_center_m,d_up_m,w_up_m,d_down_m,w_down_m\n");
    for (j = 0; j < d->nstubs; j++)
      fprintf(of.f, "%.9g,%.9g,%.9g,%.9g,%.9g\n", d->stubs[j].x, d->stubs[j].d_up, d->stubs[j].w_up, d->stubs[j].d_down,
              d->stubs[j].w_down);
    if ((rc = out_close(&of, "--stubs-out", err)) != SHW_OK) return rc;
  }
  if (a->set[F_SVG]) {
    if ((rc = out_open(&of, a->s[F_SVG], "--svg", err)) != SHW_OK) return rc;
    if ((rc = design_svg(of.f, d, grade, err)) != SHW_OK) return rc;
    if ((rc = out_close(&of, "--svg", err)) != SHW_OK) return rc;
  }
  return SHW_OK;
}

static int cmd_design(const cli *a, char *err)
{
  shw_design_opts o;
  shw_design *d = NULL;
  double *f = NULL, *x = NULL;
  int n = 0, rc;
  if (a->set[F_TARGET] == a->set[F_LINEAR]) return fail(err, SHW_EINPUT, "give one of --target FILE or --linear F1:X1,F2:X2");
  if (!a->set[F_OUT]) return fail(err, SHW_EINPUT, "--out FILE is needed (CSV f_Hz,x_target_m,x_stop_m,x_stop_pred_m)");
  if ((rc = design_opts(a, &o, err)) != SHW_OK) return rc;
  rc = a->set[F_TARGET] ? read_target(a->s[F_TARGET], &f, &x, &n, err) : linear_target(a->s[F_LINEAR], o.l, &f, &x, &n, err);
  if (rc != SHW_OK || (rc = design_cost(a, &o, n, err)) != SHW_OK) goto done;
  if (!a->set[F_QUIET])
    msg("shwave design: %d target frequencies, %d stubs, grading %s", n, o.nstubs, o.grade == 'd' ? "the height d" : "the width w");
  if ((rc = shw_design_run(&o, n, f, x, &d, err)) != SHW_OK) goto done;
  if ((rc = design_write(a, d, o.grade, err)) != SHW_OK) goto done;
  /* the result, also with --quiet */
  msg_later("shwave design: residual max |x_stop - x_target| = %.2f mm at %.6g kHz over %d target frequenc%s "
                  "(band-edge rule alone: %.2f mm; design of correction %d%s)",
          1e3 * d->residual, d->f_worst / 1e3, d->nf, d->nf == 1 ? "y" : "ies", 1e3 * d->residual_rule, d->iterations,
          d->polish_start > 0 && d->iterations >= d->polish_start ? ", from the Gauss-Newton polish" : "");
  if (!d->met) {
    cli_param_to_flag(d->why, "nstubs", "--n-stubs");  /* the library names its parameter */
    msg_later("shwave design: the target cannot be met: %s", d->why);
  }
done:
  shw_design_free(d);
  free(f); free(x);
  return rc;
}

/* convergence: the error of one band at one k against the number of
** unknowns, for the paper's basis (N = 1..128: H has 2(2N+1) rows) and the
** corner-exact one (nedge = 1..16: 2 (nedge + nedge/2) functions for the two
** mouths), each against the corner-exact value at nedge = 24.  CSV
** basis,truncation,unknowns,f_Hz,rel_error, and a log-log SVG. */
static int cmd_convergence(const cli *a, char *err)
{
  static const int Np[] = {1, 2, 3, 4, 6, 8, 12, 16, 24, 32, 48, 64, 96, 128};
  enum { NP = sizeof Np / sizeof Np[0], NE = 16, NT = NP + NE };
  anycell ac;
  shw_cell c;
  shw_opts o;
  double f[NT], x[NT], y[NT], fref, K = cli_K(a);
  int band = a->set[F_BAND] ? (int)a->v[F_BAND] : 1, i, rc, unk[NT], tr[NT];
  outfile of;
  if (a->set[F_N] || a->set[F_NS] || a->set[F_BASIS] || a->set[F_NEDGE] || a->set[F_METHOD])
    return fail(err, SHW_EINPUT, "convergence runs both bases itself: drop --N, --Ns, --basis, --nedge and --method");
  if ((rc = cli_anycell(a, &ac, &o, err)) != SHW_OK) return rc;
  c = ac.c;
  if (K == 0 && band == 1)  /* issue 24: 0 / 0 would be printed as -nan */
    return fail(err, SHW_EINPUT, "%s: band 1 at k = 0 is the rigid translation at 0 Hz, whose relative error is undefined "
                "(use --band 2 or more, or --k != 0)", a->set[F_BAND] ? "--band" : "--k");
  if (!a->set[F_FMAX]) o.fmax = 2e6;
  o.basis = SHW_BASIS_EDGE;
  o.nedge = 24;
  {  /* the band's search at every truncation of both bases, and the reference */
    double secs = 0, bytes = 0, s1, b1;
    shw_cell cc = any_cost_cell(&ac);
    for (i = 0; i <= NT; i++) {
      shw_opts oi = o;
      if (i < NP) { oi.basis = SHW_BASIS_PAPER; oi.N = Np[i]; oi.Ns = -1; }
      else if (i < NT) oi.nedge = i - NP + 1;
      cost_kpoint(&cc, &oi, o.fmax, band, 0, &s1, &b1);
      secs += s1;
      bytes = fmax(bytes, b1);
    }
    if ((rc = cost_gate(a, secs, bytes, a->set[F_BAND] ? "--band" : "--fmax", "the convergence study", err)) != SHW_OK) return rc;
  }
  if ((rc = any_band_freq(&ac, K, &o, band, &fref, err)) != SHW_OK) return rc;
  if (!(fref > 0)) return fail(err, SHW_ENUMERIC, "band %d: the reference frequency is %g Hz (no relative error)", band, fref);
  for (i = 0; i < NT && rc == SHW_OK; i++) {
    shw_opts oi = o;
    if (i < NP) { oi.basis = SHW_BASIS_PAPER; oi.N = Np[i]; oi.Ns = -1; tr[i] = Np[i]; unk[i] = 2 * (2 * Np[i] + 1); }
    else { oi.nedge = i - NP + 1; tr[i] = oi.nedge; unk[i] = 2 * (oi.nedge + oi.nedge / 2); }
    rc = any_band_freq(&ac, K, &oi, band, &f[i], err);
    progress(a, "convergence", i + 1, NT);
  }
  if (rc != SHW_OK) return rc;
  if ((rc = out_open(&of, a->s[F_OUT], "--out", err)) != SHW_OK) return rc;
  fprintf(of.f, "basis,truncation,unknowns,f_Hz,rel_error\n");
  for (i = 0; i < NT; i++)
    fprintf(of.f, "%s,%d,%d,%.12g,%.3g\n", i < NP ? "paper" : "edge", tr[i], unk[i], f[i], fabs(f[i] - fref) / fref);
  if ((rc = out_close(&of, "--out", err)) != SHW_OK) return rc;
  if (!a->set[F_SVG]) return SHW_OK;
  if ((rc = out_open(&of, a->s[F_SVG], "--svg", err)) == SHW_OK) {
    svg g;
    char sub[200];
    for (i = 0; i < NT; i++) {
      x[i] = log10((double)unk[i]);
      y[i] = log10(fmax(fabs(f[i] - fref) / fref, 1e-16));  /* 1e-16: the rounding floor */
    }
    if (ac.gen) {
      char t[160];
      any_text(a, &ac, &o, t, sizeof t);
      snprintf(sub, sizeof sub, "band %d at kl/pi = %g, %.120s; ref. %.10g Hz", band, K, t, fref);
    } else
      snprintf(sub, sizeof sub, "band %d at kl/pi = %g, d = %g l, w = %g l (upper), d = %g l, w = %g l (lower); ref. %.10g Hz",
               band, K, c.d_up / c.l, c.w_up / c.l, c.d_down / c.l, c.w_down / c.l, fref);
    svg_begin(&g, of.f, 760, 480, 0.0, 2.8, -16.5, 0.0, "Convergence: the paper's basis and the corner-exact basis", sub,
              "log10(unknowns)", "log10(relative error of the frequency)");
    svg_line(&g, NP, x, y, NULL, "#c0392b", 1.5);
    for (i = 0; i < NP; i++) svg_marker(&g, x[i], y[i], 'A', "#c0392b");
    svg_line(&g, NE, x + NP, y + NP, NULL, "#1f5fbf", 1.5);
    for (i = NP; i < NT; i++) svg_marker(&g, x[i], y[i], 'S', "#1f5fbf");
    svg_legend(&g, 0, 'A', "#c0392b", "paper: N = 1..128");
    svg_legend(&g, 1, 'S', "#1f5fbf", "edge: nedge = 1..16");
    svg_end(&g);
    rc = out_close(&of, "--svg", err);
  }
  return rc;
}

/* A Zak phase / pi for the CSV: exactly 0 or 1 for a mirror cell (within
** ZAK_QUANT, else *bad = 1), otherwise to 9 decimals. */
#define ZAK_QUANT 1e-6
static void zak_text(double z, int mirror, char *buf, size_t len, int *bad)
{
  double r = floor(z + 0.5);
  if (mirror) {
    if (fabs(z - r) > ZAK_QUANT) *bad = 1;
    snprintf(buf, len, "%d", (int)fmod(r, 2.0));
  } else
    snprintf(buf, len, "%.9f", fabs(z - 2.0) < 5e-10 ? 0.0 : z);
}

/* zak: CSV band,zak_over_pi,f_min_Hz,f_max_Hz,parity_k0,parity_k1, a blank
** line, then gap,lower_Hz,upper_Hz,zak_sum_over_pi_mod2 (Part 16); a note
** on stderr for each band without a Zak phase of its own. */
static int cmd_zak(const cli *a, char *err)
{
  static const char *why[] = {"", "touches", "crosses", "changes faster in k than 1025 points resolve, near"};
  anycell ac;
  shw_cell c;
  shw_opts o;
  shw_zak *Z = NULL;
  int rc, b, nb = a->set[F_BANDS] ? (int)a->v[F_BANDS] : 6, kpts = a->set[F_KPTS] ? (int)a->v[F_KPTS] : 0, bad = 0;
  char t[64];
  outfile of;
  if ((rc = cli_anycell(a, &ac, &o, err)) != SHW_OK) return rc;
  c = any_cost_cell(&ac);
  if (o.basis == SHW_BASIS_EDGE) return fail(err, SHW_EINPUT, "--basis edge: zak uses the paper's basis (its modes are short series)");
  if (a->set[F_KPTS] && (kpts < 3 || kpts > SHW_ZAK_KPTS_MAX))
    return fail(err, SHW_EINPUT, "--kpts: %d is out of range: zak takes 3..%d", kpts, SHW_ZAK_KPTS_MAX);
  {
    double secs, bytes;
    cost_cell(&c, o.N, o.Ns, o.fmax, -1, 2.0 * (nb + 1) * (2 * (kpts ? kpts : SHW_ZAK_KPTS) - 1), &secs, &bytes);
    if ((rc = cost_gate(a, secs, bytes, "--bands", "the Zak phases", err)) != SHW_OK) return rc;
  }
  rc = ac.gen ? shw_gcell_zak(&ac.g, &o, nb, kpts, &Z, err) : shw_cell_zak(&ac.c, &o, nb, kpts, &Z, err);
  if (rc != SHW_OK) return rc;
  for (b = 0; b < nb; b++) {
    const shw_zak_band *B = &Z->band[b];
    if (B->status != SHW_ZAK_ISOLATED)
      msg_later("shwave zak: band %d %s band %d: no Zak phase of its own (the gap sums above both are defined)", b + 1,
              why[B->status], B->other);
    else if (Z->mirror) zak_text(B->zak_over_pi, 1, t, sizeof t, &bad);
  }
  for (b = 0; b < Z->ngaps; b++) if (Z->mirror) zak_text(Z->gap[b].zak_sum_over_pi, 1, t, sizeof t, &bad);
  if (bad) { shw_zak_free(Z); return fail(err, SHW_ENUMERIC, "a mirror cell's Zak phase came out more than %g from 0 or 1 (pi)", ZAK_QUANT); }
  if (!Z->converged) {
    double emax = 0.0;
    for (b = 0; b < nb; b++) if (Z->band[b].status == SHW_ZAK_ISOLATED) emax = fmax(emax, Z->band[b].err);
    for (b = 0; b < Z->ngaps; b++) emax = fmax(emax, Z->gap[b].err);
    if (emax > ZAK_QUANT) {
      rc = fail(err, SHW_ENUMERIC, "the Zak phases did not converge in k: change %.2g (pi) at %d points", emax, Z->kpts);
      shw_zak_free(Z);
      return rc;
    }
  }
  if ((rc = out_open(&of, a->s[F_OUT], "--out", err)) == SHW_OK) {
    fprintf(of.f, "band,zak_over_pi,f_min_Hz,f_max_Hz,parity_k0,parity_k1\n");
    for (b = 0; b < nb; b++) {
      const shw_zak_band *B = &Z->band[b];
      t[0] = 0;
      if (B->status == SHW_ZAK_ISOLATED) zak_text(B->zak_over_pi, Z->mirror, t, sizeof t, &bad);
      fprintf(of.f, "%d,%s,%.12g,%.12g,", b + 1, t, B->f_min, B->f_max);
      if (B->parity0) fputc(B->parity0, of.f);
      fputc(',', of.f);
      if (B->parity1) fputc(B->parity1, of.f);
      fputc('\n', of.f);
    }
    fprintf(of.f, "\ngap,lower_Hz,upper_Hz,zak_sum_over_pi_mod2\n");
    for (b = 0; b < Z->ngaps; b++) {
      zak_text(Z->gap[b].zak_sum_over_pi, Z->mirror, t, sizeof t, &bad);
      fprintf(of.f, "%d,%.12g,%.12g,%s\n", Z->gap[b].gap, Z->gap[b].lo, Z->gap[b].hi, t);
    }
    rc = out_close(&of, "--out", err);
  }
  shw_zak_free(Z);
  return rc;
}

/* One cell file of interface (--left or --right, flag id) with the plate
** of c: read, and refused unless its stubs are of the plate's material. */
static int iface_cell(const cli *a, int id, const shw_cell *c, shw_gcell *g, char *err)
{
  char tmp[SHW_ERRLEN];
  int rc, i;
  if (!a->set[id]) return fail(err, SHW_EINPUT, "interface needs --left FILE and --right FILE (cell files, --cell's format)");
  if ((rc = shw_gcell_read(a->s[id], c->l, c->h, c->mu, c->rho, g, err)) != SHW_OK) {
    memcpy(tmp, err, SHW_ERRLEN);
    return fail(err, rc, "--%s: %s: %.200s", FLAGS[id].name, a->s[id], tmp);
  }
  if (g->nstubs == 0) return fail(err, SHW_EINPUT, "--%s: %.200s has no stub (a flat plate has no gap)", FLAGS[id].name, a->s[id]);
  for (i = 0; i < g->nstubs; i++)
    if (g->stubs[i].mu != g->mu || g->stubs[i].rho != g->rho)
      return fail(err, SHW_EINPUT, "--%s: stub %d of %.200s is of its own material: interface takes stubs of the plate's material only "
                  "(the complex bands' segment model has no layered cross-sections)", FLAGS[id].name, i + 1, a->s[id]);
  return SHW_OK;
}

/* The cost of interface, up front: both cells' gaps (cost_gaps), and per
** gap of the segment model ~60 evaluations at M0 and ~20 at 2 M0, an
** evaluation of both lattices 1.4 ms at M0 = 16 with 8 stubs (the dimer
** pair, measured), as M0^3 and the stubs. */
static int iface_cost(const cli *a, const shw_cell *c, const shw_opts *o, const shw_gcell *A, const shw_gcell *B, int M0, char *err)
{
  anycell ac;
  double secs = 0.0, bytes = 0.0, s1, b1, t1, ngap;
  int k;
  for (k = 0; k < 2; k++) {
    shw_cell cc;
    ac.c = *c; ac.g = k ? *B : *A; ac.gen = 1;
    cc = any_cost_cell(&ac);
    cost_gaps(&cc, o, SHW_IFACE_KPTS, 0, &s1, &b1);
    secs += s1; bytes = fmax(bytes, b1);
    if (k == 0) ngap = cost_cell_roots(&cc, o->fmax);
  }
  t1 = 1.4e-3 * pow(M0 / 16.0, 3.0) * (A->nstubs + B->nstubs) / 8.0;
  secs += ngap * (60.0 * t1 + 20.0 * 8.0 * t1);
  bytes += 40.0 * pow(4.0 * M0, 2.0) * 16.0 * (A->nstubs + B->nstubs);  /* the pencils and the cascade's blocks */
  return cost_gate(a, secs, bytes, "--fmax", "the interface states", err);
}

#define IFACE_FCELLS 20   /* interface --field: cell boundaries each side of the joint */
#define IFACE_FNX1 21     /* ... and points across the plate */

/* inside() for vtk_write: the plate, everywhere between the cell boundaries. */
static int iface_inside(const void *ctx, double x1, double x2) { (void)ctx; (void)x1; (void)x2; return 1; }

/* interface --field F: the state's field at the cell boundaries into --csv
** (x1_m,x2_m,re_u,im_u,abs_u), --vtk (the same points) and --svg (log10 of
** the largest |u| across the plate against x2); a note when F is not a
** state (|1 - w| > 1e-6). */
static int iface_field(const cli *a, const shw_gcell *A, const shw_gcell *B, int M0, char *err)
{
  enum { NR = 2 * IFACE_FCELLS + 1 };
  double re[NR * IFACE_FNX1], im[NR * IFACE_FNX1], x2[NR], lu[NR], res;
  int rc, j, i;
  outfile of;
  if (!a->set[F_CSV] && !a->set[F_SVG] && !a->set[F_VTK]) return fail(err, SHW_EINPUT, "--field: name its output, --csv, --vtk or --svg FILE");
  if ((rc = shw_gcell_interface_field(A, B, M0 > SHW_GRADED_EDGE / 2 ? 2 * M0 - SHW_GRADED_EDGE : 2 * M0, a->v[F_FIELD], IFACE_FCELLS, IFACE_FNX1, re, im, &res, err)) != SHW_OK) {
    char tmp[SHW_ERRLEN];
    memcpy(tmp, err, SHW_ERRLEN);
    return rc == SHW_EINPUT ? fail(err, rc, "--field: %.200s", tmp) : rc;
  }
  if (res > 1e-6)
    msg_later("shwave interface: --field %.10g Hz is not a state (W's eigenvalue nearest 1 is %.2g away): the field is that eigenvector's", a->v[F_FIELD], res);
  for (j = 0; j < NR; j++) {
    double mx = 0.0;
    for (i = 0; i < IFACE_FNX1; i++) mx = fmax(mx, hypot(re[j * IFACE_FNX1 + i], im[j * IFACE_FNX1 + i]));
    x2[j] = (j - IFACE_FCELLS) * A->l;
    lu[j] = log10(fmax(mx, 1e-300));
  }
  if (a->set[F_CSV] && (rc = out_open(&of, a->s[F_CSV], "--csv", err)) == SHW_OK) {
    fprintf(of.f, "x1_m,x2_m,re_u,im_u,abs_u\n");
    for (j = 0; j < NR; j++)
      for (i = 0; i < IFACE_FNX1; i++) {
        double r = re[j * IFACE_FNX1 + i], m = im[j * IFACE_FNX1 + i];
        fprintf(of.f, "%.9g,%.9g,%.9g,%.9g,%.9g\n", -A->h + 2.0 * A->h * i / (IFACE_FNX1 - 1), x2[j], r, m, hypot(r, m));
      }
    rc = out_close(&of, "--csv", err);
  }
  if (rc == SHW_OK && a->set[F_VTK] && (rc = out_open(&of, a->s[F_VTK], "--vtk", err)) == SHW_OK) {
    static const char *const names[3] = {"abs_u", "re_u", "im_u"};
    static double vals[3 * NR * IFACE_FNX1];
    vtk_grid v;
    v.xa = x2[0]; v.dx = A->l; v.bot = -A->h; v.top = A->h; v.nx = NR; v.nz = IFACE_FNX1;
    for (j = 0; j < NR; j++)
      for (i = 0; i < IFACE_FNX1; i++) {
        double r = re[j * IFACE_FNX1 + i], m = im[j * IFACE_FNX1 + i];
        vals[i * NR + j] = hypot(r, m); vals[NR * IFACE_FNX1 + i * NR + j] = r; vals[2 * NR * IFACE_FNX1 + i * NR + j] = m;
      }
    vtk_write(of.f, "shwave interface state field at the cell boundaries", &v, iface_inside, NULL, 3, names, vals);
    rc = out_close(&of, "--vtk", err);
  }
  if (rc == SHW_OK && a->set[F_SVG] && (rc = out_open(&of, a->s[F_SVG], "--svg", err)) == SHW_OK) {
    svg g;
    char sub[200];
    double lo = lu[0];
    for (j = 1; j < NR; j++) lo = fmin(lo, lu[j]);
    snprintf(sub, sizeof sub, "--left %.60s | --right %.60s, joint at x2 = 0, %d plate modes", a->s[F_LEFT], a->s[F_RIGHT], 2 * M0);
    svg_begin(&g, of.f, 760, 420, x2[0], x2[NR - 1], floor(lo) - 0.5, 0.5, "Interface state: its field at the cell boundaries", sub,
              "x2 [m]", "log10 of the largest |u| across the plate (1 at the joint)");
    svg_line(&g, NR, x2, lu, NULL, "#1f5fbf", 1.5);
    for (j = 0; j < NR; j++) svg_marker(&g, x2[j], lu[j], 'o', "#1f5fbf");
    svg_end(&g);
    rc = out_close(&of, "--svg", err);
  }
  return rc;
}

/* interface: CSV f_Hz,err_Hz,gap_lower_Hz,gap_upper_Hz,decay_left_per_m,
** decay_right_per_m of every state at the joint of --left and --right
** (Part 16b), one line per state, ascending. */
static int cmd_interface(const cli *a, char *err)
{
  shw_cell c;
  shw_opts o;
  shw_gcell A, B;
  shw_istate *st = NULL;
  int rc, n = 0, i, M0 = a->set[F_M0] ? (int)a->v[F_M0] : SHW_IFACE_M0, edge = !a->set[F_BASIS] || strcmp(a->s[F_BASIS], "edge") == 0;
  double fmin = a->set[F_FMIN] ? a->v[F_FMIN] : 0.0;
  outfile of;
  if (a->set[F_BASIS] && !edge && strcmp(a->s[F_BASIS], "paper") != 0)
    return fail(err, SHW_EINPUT, "--basis: '%s' is not one of: edge, paper", a->s[F_BASIS]);
  if (a->set[F_BASIS] && (a->set[F_N] || a->set[F_NS] || a->set[F_NEDGE]))
    return fail(err, SHW_EINPUT, "--basis: interface's is the steps' of its cell S-matrix; the band solver's --N goes without it");
  if ((rc = cli_cell(a, &c, &o, err)) != SHW_OK) return rc;
  if (a->set[F_BASIS]) { shw_opts d; shw_opts_default(&d); o.basis = d.basis; }  /* --basis is the steps' (below), not the gaps' band solver's */
  if (!a->set[F_N]) o.N = 8;
  if (!a->set[F_FMAX]) o.fmax = 500e3;
  if (fmin >= o.fmax) return fail(err, SHW_EINPUT, "--fmin: %g Hz must be below --fmax = %g Hz", fmin, o.fmax);
  if ((rc = iface_cell(a, F_LEFT, &c, &A, err)) != SHW_OK || (rc = iface_cell(a, F_RIGHT, &c, &B, err)) != SHW_OK) return rc;
  if (!a->set[F_FIELD] && (a->set[F_CSV] || a->set[F_SVG] || a->set[F_VTK]))
    return fail(err, SHW_EINPUT, "--csv, --vtk and --svg go with --field F (the state's field)");
  if (edge) M0 += SHW_GRADED_EDGE;     /* the corner-exact steps (Part 13b), as graded's SHW_GRADED_EDGE + n */
  if (a->set[F_FIELD] && !a->set[F_OUT]) return iface_field(a, &A, &B, M0, err);
  if ((rc = iface_cost(a, &c, &o, &A, &B, edge ? M0 - SHW_GRADED_EDGE : M0, err)) != SHW_OK) return rc;
  if ((rc = shw_gcell_interface(&A, &B, &o, M0, fmin, o.fmax, &st, &n, err)) != SHW_OK) return rc;
  if (!a->set[F_QUIET]) msg("shwave interface: %d state%s in [%g, %g] Hz", n, n == 1 ? "" : "s", fmin, o.fmax);
  if ((rc = out_open(&of, a->s[F_OUT], "--out", err)) == SHW_OK) {
    fprintf(of.f, "f_Hz,err_Hz,gap_lower_Hz,gap_upper_Hz,decay_left_per_m,decay_right_per_m\n");
    for (i = 0; i < n; i++)
      fprintf(of.f, "%.12g,%.3g,%.7g,%.7g,%.8g,%.8g\n", st[i].f, st[i].err, st[i].gap_lo, st[i].gap_hi, st[i].decay_left,
              st[i].decay_right);
    rc = out_close(&of, "--out", err);
  }
  free(st);
  if (rc == SHW_OK && a->set[F_FIELD]) rc = iface_field(a, &A, &B, M0, err);
  return rc;
}

/* ---------------------------------------------------------------------- */
/* Issue 14: every named output staged before the command runs            */
/* ---------------------------------------------------------------------- */

#define VTKSERIES_PREFIXMAX 1000 /* --vtk-series: longest PREFIX (PREFIX_000.vtk must fit OUT_PATHMAX) */

/* 1 if command a writes its --out CSV to standard output (no --out given):
** every command that takes --out, except design (--out is required), graded
** --field (no CSV) and graded --stop without --out (the stop map is its
** output). */
static int implicit_stdout(const cli *a)
{
  if (a->set[F_OUT] || !cmd_takes(&FLAGS[F_OUT], a->cmd)) return 0;
  if (strcmp(a->cmd, "design") == 0) return 0;  /* it needs --out */
  if (strcmp(a->cmd, "interface") == 0 && a->set[F_FIELD]) return 0;  /* the field's files are its output */
  return !(strcmp(a->cmd, "graded") == 0 && (a->set[F_FIELD] || a->set[F_STOP]));
}

/* An input file (--stubs, --overlay, --target) must be a regular file: a
** FIFO with no writer would block, a device would be read for ever.
** Returns SHW_OK (also for a missing file: the reader names it) or a
** refusal naming flag. */
static int input_regular(const char *path, const char *flag, char *err)
{
  pathinfo pi;
  int e = plat_kind(path, &pi);
  free(pi.real);
  if (e != 0) return fail(err, SHW_EINPUT, "%s: cannot read '%.200s': %s", flag, path, strerror(e));
  if (pi.kind == PK_DEVICE || pi.kind == PK_STREAM)
    return fail(err, SHW_EINPUT, "%s: '%.200s' is not a regular file (a device, FIFO or socket)", flag, path);
  if (pi.kind == PK_DIR) return fail(err, SHW_EINPUT, "%s: cannot read '%.200s': Is a directory", flag, path);
  return SHW_OK;
}

/* Stages the file of every output flag that is set, and the standard
** output of a command without --out (out_stage: an unwritable, duplicate or
** directory output, or a second one on stdout, is refused here, before any
** work); --vtk-series stages one file per --snapshots time.  Refuses an
** input that is not a regular file, and an output that is an input file
** (--stubs, --overlay, --target).  Returns SHW_OK or a status with a
** message naming the flag. */
static int outputs_reserve(const cli *a, char *err)
{
  static const struct { int id; const char *flag; } outs[] = {
    {F_OUT, "--out"}, {F_SVG, "--svg"}, {F_VTK, "--vtk"}, {F_CSV, "--csv"}, {F_STOP, "--stop"}, {F_STUBSOUT, "--stubs-out"},
  };
  static const int ins[] = {F_STUBS, F_OVERLAY, F_TARGET, F_CELL, F_LEFT, F_RIGHT};
  static const char *const inname[] = {"--stubs", "--overlay", "--target", "--cell", "--left", "--right"};
  int k, i, rc;
  for (k = 0; k < (int)(sizeof ins / sizeof ins[0]); k++)
    if (a->set[ins[k]] && (rc = input_regular(a->s[ins[k]], inname[k], err)) != SHW_OK) return rc;
  if (implicit_stdout(a) && (i = out_stage(NULL, "--out", 2, err)) < 0) return -i;
  if (strcmp(a->cmd, "mode") == 0 && (i = out_stage(NULL, "stdout", 2, err)) < 0) return -i;  /* mode's summary line */
  for (k = 0; k < (int)(sizeof outs / sizeof outs[0]); k++)
    if (a->set[outs[k].id] && (i = out_stage(a->s[outs[k].id], outs[k].flag, 1, err)) < 0) return -i;
  if (a->set[F_VTKSERIES]) {
    char path[VTKSERIES_PREFIXMAX + 16];
    const char *p;
    size_t n = strlen(a->s[F_VTKSERIES]);
    int nt = 1;
    if (n == 0) return fail(err, SHW_EINPUT, "--vtk-series: empty PREFIX (the files are PREFIX_000.vtk, ...)");
    if (n > VTKSERIES_PREFIXMAX)
      return fail(err, SHW_EINPUT, "--vtk-series: PREFIX is longer than %d characters", VTKSERIES_PREFIXMAX);
    if (strcmp(a->s[F_VTKSERIES], "-") == 0) return fail(err, SHW_EINPUT, "--vtk-series: PREFIX '-' is not a file name");
    for (p = a->set[F_SNAPSHOTS] ? a->s[F_SNAPSHOTS] : ""; *p; p++) nt += *p == ',';
    for (k = 0; k < nt && k < MAXSNAP; k++) {  /* more times are refused by the command */
      sprintf(path, "%s_%03d.vtk", a->s[F_VTKSERIES], k);
      if ((i = out_stage(path, "--vtk-series", 1, err)) < 0) return -i;
    }
  }
  for (k = 0; k < (int)(sizeof ins / sizeof ins[0]); k++)
    for (i = 0; a->set[ins[k]] && i < npending; i++)
      if (out_is_input(i, a->s[ins[k]]))
        return fail(err, SHW_EINPUT, "%s and --%s name the same file '%.200s' (an output would replace its input)",
                    pending[i].flag, FLAGS[ins[k]].name, a->s[ins[k]]);
  return SHW_OK;
}

/* After --help or --version: a write error on stdout (a full disk, a closed
** descriptor) is exit status 2 with a message. */
static int stdout_finish(void)
{
  if (stdout_closed || fflush(stdout) != 0 || ferror(stdout)) {
    msg("shwave: write error on standard output%s", stdout_closed ? " (it is closed)" : "");
    return SHW_EINPUT;
  }
  return 0;
}

static const struct { const char *name; int (*run)(const cli *, char *); } CMDS[] = {
  {"roots", cmd_roots}, {"table", cmd_table}, {"bands", cmd_bands},
  {"gaps", cmd_gaps},   {"sweep", cmd_sweep}, {"mode", cmd_mode}, {"convergence", cmd_convergence},
  {"graded", cmd_graded}, {"pulse", cmd_pulse}, {"cg", cmd_cg},
  {"design", cmd_design},
  {"cbands", cmd_cbands},
  {"zak", cmd_zak},
  {"interface", cmd_interface},
};
#define NCMDS ((int)(sizeof CMDS / sizeof CMDS[0]))

int main(int argc, char **argv)
{
  cli a;
  char err[SHW_ERRLEN];
  int rc, ic;
  memset(&a, 0, sizeof a);
  err[0] = '\0';
  plat_hold_std();
  signals_catch();
  if (argc < 2) {
    msg("shwave: missing command (try: shwave --help)");
    return SHW_EINPUT;
  }
  a.cmd = argv[1];
  if (strcmp(a.cmd, "--help") == 0 || strcmp(a.cmd, "-h") == 0 || strcmp(a.cmd, "help") == 0) {
    print_help(argc >= 3 ? argv[2] : NULL);  /* shwave help CMD: as shwave CMD --help */
    return stdout_finish();
  }
  if (strcmp(a.cmd, "--help=man") == 0 || strcmp(a.cmd, "--help=markdown") == 0) {
    print_help_doc(strcmp(a.cmd, "--help=man") == 0);
    return stdout_finish();
  }
  if (strcmp(a.cmd, "--version") == 0) {
    printf("shwave %s\n", SHW_VERSION);
    return stdout_finish();
  }
  for (ic = 0; ic < NCMDS && strcmp(a.cmd, CMDS[ic].name) != 0; ic++) ;
  if (ic == NCMDS) {
    msg("shwave: unknown command '%s' (allowed: roots, table, bands, gaps, sweep, mode, convergence, graded, pulse, cg, design, cbands, zak, interface; try shwave --help)",
            a.cmd);
    return SHW_EINPUT;
  }
  if (argc >= 3 && (strcmp(argv[2], "--help") == 0 || strcmp(argv[2], "-h") == 0)) {
    print_help(a.cmd);
    return stdout_finish();
  }
  rc = parse_args(&a, argc, argv, err);
  if (rc == SHW_OK) rc = outputs_reserve(&a, err);
  if (rc == SHW_OK) rc = CMDS[ic].run(&a, err);
  if (rc == SHW_OK && getenv("SHWAVE_COST_REPORT"))  /* the work the run did, beside cost_gate's estimate */
    fprintf(stderr, "shwave %s: cost: counted %.4g s\n", a.cmd, work_done);
  if (rc == SHW_OK) rc = outputs_commit(1, err);
  else (void)outputs_commit(0, NULL);
  if (rc == SHW_OK) msg_flush_held();
  if (rc != SHW_OK) {
    if (cmd_takes(&FLAGS[F_FMAX], a.cmd)) cli_param_to_flag(err, "fmax", "--fmax");  /* the library's fmax is the flag's value (or its default: issue 14, name the flag) */
    if (a.set[F_BASIS]) cli_param_to_flag(err, "SHW_BASIS_PAPER", "--basis paper");
    msg("shwave %s: %s", a.cmd, err[0] ? err : "failed");
    return rc;
  }
  return 0;
}

/* ###################################################################### */
/* End of Book III (the program)                                          */
/* ###################################################################### */
#endif /* SHW_NO_MAIN */
