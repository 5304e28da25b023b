/* SPDX-License-Identifier: MIT */
/*
** shwave.h -- public interface of shwave, shear-horizontal (SH) waves in a
** plate with periodic rectangular stubs, solved by the high-order waveguide
** modal method (Bloch-Fourier series in the plate, cosine modes in the stubs).
**
** Using shwave as a library
** -------------------------
** shwave is one translation unit.  Link the shared library (`make shared`:
** libshwave.so, soname libshwave.so.0) or the static one (`make lib`:
** libshwave.a), or compile shwave.c with SHW_NO_MAIN defined into your
** program.  With an installed copy: cc prog.c $(pkg-config --cflags --libs shwave).
** The example below is compiled and run by `make test` (test/examples.sh
** takes it from between the two marker lines):
**
** example begin
**     #include <stdio.h>
**     #include "shwave.h"
**     int main(void)
**     {
**       shw_cell c;  shw_opts o;  shw_root *r;  int n, i;  char err[SHW_ERRLEN];
**       shw_cell_default(&c);            // the paper's aluminium plate
**       shw_opts_default(&o);            // N = 3, f_max = 500 kHz
**       if (shw_roots(&c, 1.0, &o, &r, &n, NULL, err) != SHW_OK) { puts(err); return 1; }
**       for (i = 0; i < n; i++) printf("%.12g %c\n", r[i].f, r[i].parity);
**       shw_free(r);
**       return 0;
**     }
** example end
**
** Conventions: SI units throughout (m, Pa, kg/m^3, Hz).  The Bloch wavenumber
** is passed as K = k l / pi (K = 1 is the edge of the Brillouin zone).
** Every function returns a status code (SHW_OK or one of SHW_E*); on failure
** it writes a one-line message into err (at least SHW_ERRLEN bytes, may be
** NULL) and leaves its outputs unset.  No function prints or exits.
** Arrays that a function returns are released with shw_free (the library's
** own free, so that a program with another C runtime, or Python's ctypes,
** frees them correctly); opaque objects have their own *_free.
**
** Threads and reentrancy.  The library has no global or static mutable
** state: every function works only on its arguments and on memory it
** allocates itself (no locale change, no environment, no random numbers,
** no file other than the one shw_stubs_read is asked to read).  Calls on
** distinct objects may therefore run concurrently in any number of threads;
** objects passed as `const` (cells, plates, modes, solutions) may be shared
** by concurrent calls; an object being written by one call must not be used
** by another at the same time.  Numbers in stub files are parsed the same in
** every locale (the decimal separator is always '.'); the parser consults
** localeconv(), so it must not run while another thread calls setlocale
** (which C99 leaves unsafe anyway).  Numbers inside messages (err) are
** formatted by snprintf and so follow LC_NUMERIC.  No function casts away
** the const of an argument or keeps a cache in it.  The one part that is
** not reentrant is the command-line program's own code (shwave.c, Book
** III, Parts 17-18, outside the library): its table of pending output
** files is static.
*/
#ifndef SHWAVE_H
#define SHWAVE_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/* The version of this header, as a string and as numbers (semantic
** versioning: the major number changes with an incompatible change of the
** interface, and is the soname's, libshwave.so.MAJOR).  shw_version() gives
** the version of the library actually linked; a program can compare the two. */
#define SHW_VERSION "0.2.0"
#define SHW_VERSION_MAJOR 0
#define SHW_VERSION_MINOR 2
#define SHW_VERSION_PATCH 0
/* The generation of the numerical results: raised (and recorded in CHANGES)
** whenever a change of the code changes any number that the golden files of
** data/ hold, which are then regenerated (`make golden`).  It is written into
** each golden file together with SHW_VERSION. */
#define SHW_RESULTS_GENERATION 2
#define SHW_ERRLEN 256

/* Status codes.  The command-line program uses them as exit statuses. */
enum {
  SHW_OK = 0,
  SHW_EINPUT = 2,   /* invalid argument or input (a size out of range, ...) */
  SHW_ENUMERIC = 3, /* numerical failure: singular system, no convergence */
  SHW_ENOMEM = 4    /* out of memory */
};

/* Formulations (the unknowns matched at the stub mouths). */
enum {
  SHW_BASIS_PAPER = 0, /* the paper's: Bloch orders -N..N in the plate, cosine
                          modes 0..Ns in the stubs; converges as N^(-4/3) */
  SHW_BASIS_EDGE = 1,  /* corner-exact: the mouth tractions in weighted
                          Gegenbauer functions with the r^(-1/3) corner
                          behaviour, every series summed to convergence */
  SHW_BASIS_AUTO = 2   /* the default (shw_opts_default), the command line's
                          choice: the paper basis at a given truncation N,
                          the corner-exact one where the truncation is
                          chosen for you (shw_roots_converged, --converge) */
};

/* shw_roots_converged's tolerance and N limit of the command line's
** --converge (--tol, --nlimit). */
#define SHW_CONVERGE_TOL 1e-7
#define SHW_CONVERGE_NMAX 400

/* Root-finding methods. */
enum {
  SHW_METHOD_COUNT = 0, /* default: Wittrick-Williams eigenvalue count, then
                           bisection on the count and Brent polishing */
  SHW_METHOD_SCAN = 1   /* the paper's: frequency scan of the determinant for
                           sign changes, then bisection */
};

/* One unit cell of the periodic stubbed plate (the paper's Fig. 1).  The
** plate occupies -h <= x1 <= h; the upper stub h <= x1 <= h + d_up,
** |x2| <= w_up/2; the lower stub -h - d_down <= x1 <= -h, |x2| <= w_down/2.
** A stub with zero height or width is absent. */
typedef struct shw_cell {
  double l;      /* period along x2 [m], > 0 */
  double h;      /* half thickness of the plate [m], > 0 */
  double d_up;   /* height of the upper stub [m], >= 0 */
  double w_up;   /* width of the upper stub [m], 0 <= w_up <= l */
  double d_down; /* height of the lower stub [m], >= 0 */
  double w_down; /* width of the lower stub [m], 0 <= w_down <= l */
  double mu;     /* shear modulus [Pa], > 0 */
  double rho;    /* mass density [kg/m^3], > 0 */
} shw_cell;

/* Numerical options. */
typedef struct shw_opts {
  int N;         /* truncation: Bloch orders -N..N in the plate, >= 0 */
  int Ns;        /* stub modes 0..Ns; a negative value means Ns = N */
  double fmax;   /* roots are sought in [0, fmax) [Hz], > 0 */
  int method;    /* SHW_METHOD_COUNT or SHW_METHOD_SCAN */
  double df;     /* scan step [Hz] for SHW_METHOD_SCAN; <= 0: fmax/2000 */
  int basis;     /* SHW_BASIS_PAPER (N, Ns above), SHW_BASIS_EDGE (nedge below) or
                    SHW_BASIS_AUTO (the default: paper, but edge when converged) */
  int nedge;     /* SHW_BASIS_EDGE: mouth functions (1 - t^2)^(-1/3) C_n^(1/6)(t)
                    per stub mouth, n < nedge, plus nedge/2 of (1 - t^2)^(1/3)
                    C_n^(5/6)(t); <= 0: the default 8 (1 <= nedge <= 32) */
} shw_opts;

/* One eigenfrequency. */
typedef struct shw_root {
  double f;      /* frequency [Hz] */
  double err;    /* error estimate [Hz]: 0 for a root of the truncated model
                    (exact to rounding); from shw_roots_converged, the
                    estimated distance to the N -> infinity limit, at
                    least 1e-12 f */
  char parity;   /* 'S' symmetric or 'A' antisymmetric in x1 (mirror-
                    symmetric cells only), '-' otherwise */
} shw_root;

/* Statistics of one call of shw_roots (all optional to read). */
typedef struct shw_info {
  int nevals;    /* determinant or count evaluations */
  double df;     /* scan step used [Hz] (SHW_METHOD_SCAN), else 0 */
  int N;         /* the (largest) truncation used */
} shw_info;

/* Version string of the library, e.g. "0.2.0" (SHW_VERSION of the header it
** was built with). */
const char *shw_version(void);

/* shw_free: releases an array returned by any shw_ function (roots, gaps,
** stubs from shw_stubs_read); NULL is allowed.  Same as the C library's free
** of the library's own runtime. */
void shw_free(void *p);

/* shw_strerror: a static, constant one-line description of a status code
** ("ok", "invalid input", "numerical failure", "out of memory", or "unknown
** status" for any other value).  The message in err says more. */
const char *shw_strerror(int status);

/* Fills *c with the paper's cell: aluminium (mu = 26.32 GPa, rho = 2700
** kg/m^3), l = 0.01 m, 2h = 0.5 l, d = w = 0.2 l on both faces. */
void shw_cell_default(shw_cell *c);

/* Fills *o with the defaults, the command line's: N = 3, Ns = N, fmax =
** 500 kHz, count method, basis SHW_BASIS_AUTO (so shw_roots solves the
** paper's truncation N = 3 as `shwave roots`, and shw_roots_converged uses
** the corner-exact basis as `shwave roots --converge`). */
void shw_opts_default(shw_opts *o);

/* Checks a cell: returns SHW_OK, or SHW_EINPUT with a message naming the
** offending field and its allowed range. */
int shw_cell_check(const shw_cell *c, char *err);

/* shw_cell_symmetric: 1 if the cell is mirror-symmetric about x1 = 0 (no
** stub, or equal stubs on both faces; a stub with zero height or width is
** absent), so that its roots carry the parity 'S' or 'A'; else 0. */
int shw_cell_symmetric(const shw_cell *c);

/* shw_strtod: strtod as in the "C" locale, whatever the current one: the
** decimal separator is '.' (the reader of stub files, and of the program's
** numbers).  Same contract as strtod otherwise: leading white space, *end
** (may be NULL) after the last character used, errno = ERANGE on overflow. */
double shw_strtod(const char *s, char **end);

/* ---- General cells (issue 19): any stubs on either face, each of its own
** material.  The plate -h <= x1 <= h is of the cell's mu, rho; a stub of
** face SHW_FACE_UP occupies h <= x1 <= h + d, |x2 - x| <= w/2; one of face
** SHW_FACE_DOWN occupies -h - d <= x1 <= -h, |x2 - x| <= w/2.  x is measured
** from the cell's centre and every stub lies inside [-l/2, l/2]; stubs on one
** face neither overlap nor touch, inside the cell or across its boundary.
** The paper's cell is the general cell of (at most) one centred stub per
** face of the plate's material. */
#define SHW_GCELL_MAXSTUBS 64 /* stubs per cell, both faces together (16 before issue 25: a supercell of 8 dimer cells) */
enum { SHW_FACE_DOWN = -1, SHW_FACE_UP = 1 };

typedef struct shw_cstub {
  int face;      /* SHW_FACE_UP (on x1 = +h) or SHW_FACE_DOWN (on x1 = -h) */
  double x;      /* centre along x2, from the cell's centre [m] */
  double w;      /* width [m], > 0 */
  double d;      /* height [m], > 0 */
  double mu;     /* the stub's shear modulus [Pa], > 0 */
  double rho;    /* the stub's mass density [kg/m^3], > 0 */
} shw_cstub;

typedef struct shw_gcell {
  double l;      /* period along x2 [m], > 0 */
  double h;      /* half thickness of the plate [m], > 0 */
  double mu;     /* the plate's shear modulus [Pa], > 0 */
  double rho;    /* the plate's mass density [kg/m^3], > 0 */
  int nstubs;    /* 0 <= nstubs <= SHW_GCELL_MAXSTUBS */
  shw_cstub stubs[SHW_GCELL_MAXSTUBS];
} shw_gcell;

/* shw_gcell_check: SHW_OK, or SHW_EINPUT with a message naming the field
** (stubs[i].x, ...) and its allowed range: a non-finite or non-positive size
** or material, a face other than +-1, a stub reaching outside [-l/2, l/2],
** two stubs of one face that overlap or touch (closer than 1e-12 l), inside
** the cell or across its boundary (one ending at +l/2, one starting at
** -l/2: one stub of the periodic plate).  A single stub of width l is a
** cell, as the paper's w = l: its walls x2 = +-l/2 are traction-free, so it
** is the raised face cut by cracks of zero width (tips going as r^(1/2)). */
int shw_gcell_check(const shw_gcell *c, char *err);

/* shw_gcell_from_cell: the paper's cell *c as a general cell *g: its upper
** stub (if present: d_up > 0 and w_up > 0) then its lower one, centred, of
** the plate's material. */
void shw_gcell_from_cell(const shw_cell *c, shw_gcell *g);

/* shw_roots: every eigenfrequency below o->fmax of the cell at the Bloch
** wavenumber K = k l / pi (|K| <= 1), for truncation o->N.  On success
** *roots (out) is a malloc'ed array of *nroots entries in ascending order
** (free it with shw_free(); NULL when *nroots == 0); a degenerate root appears
** as many times as its multiplicity.  info (out, may be NULL) receives
** statistics.  Returns SHW_OK, SHW_EINPUT (bad cell or options),
** SHW_ENUMERIC (inconsistent eigenvalue count or a failed bracket) or
** SHW_ENOMEM. */
int shw_roots(const shw_cell *c, double K, const shw_opts *o,
              shw_root **roots, int *nroots, shw_info *info, char *err);

/* shw_count: the number of eigenfrequencies in [0, f) of the cell at K
** (Wittrick-Williams count; the zero-frequency rigid mode at K = 0 counts
** for every f > 0).  Returns a status code; *count is the result. */
int shw_count(const shw_cell *c, double K, const shw_opts *o, double f,
              int *count, char *err);

/* shw_det: the pole-free, scaled determinant of the paper's linear system,
** Eqs. (12) and (14) with the stub amplitudes C_n, D_m kept as unknowns, at
** frequency f, as mant * 2^exp2.  It is real for real K and f (its imaginary
** part is returned in *mant_im for checking and is zero up to rounding) and
** vanishes exactly at the eigenfrequencies; its sign is meaningful.
** block: 0 the whole problem, 1 the symmetric half-problem, 2 the
** antisymmetric half-problem (1 and 2 need a mirror-symmetric cell). */
int shw_det(const shw_cell *c, double K, const shw_opts *o, double f,
            int block, double *mant, double *mant_im, int *exp2, char *err);

/* The flat plate's exact eigenfrequencies, the paper's Eq. (18):
** f = c sqrt((k + 2 pi g / l)^2 + (m pi / 2h)^2) / (2 pi), |g| <= N, m >= 0,
** below fmax, ascending, with parity S for even m and A for odd m.  Same
** ownership rules as shw_roots. */
int shw_flat_roots(const shw_cell *c, double K, const shw_opts *o,
                   shw_root **roots, int *nroots, char *err);

/* shw_roots_converged: the roots below o->fmax extrapolated to N -> infinity,
** each with an error estimate in .err [Hz].  Truncations N = 20 .. nmax
** (multiples of a step that suits the stub widths, about 25% apart) are
** solved and fitted by f_inf + sum a_j N^(-p_j), p = 4/3, 2, 8/3, 10/3, on
** the last (up to) six levels; .err is the larger change of f_inf when
** each of the last two levels was added, and never below 1e-12 f (the
** rounding level of the fit: a root that does not move with N, exact for
** every truncation, reports err = 1e-12 f).  It stops when every change is
** <= tol * f.  With o->basis = SHW_BASIS_EDGE the levels are numbers of
** mouth functions instead and .err is the change from the level before,
** with the same 1e-12 f floor; SHW_BASIS_AUTO (the default) is the
** corner-exact basis here, as --converge's.  o->N and o->Ns are ignored.
** The command line's tol and nmax: SHW_CONVERGE_TOL, SHW_CONVERGE_NMAX.  Returns SHW_OK, SHW_EINPUT, SHW_ENOMEM, or SHW_ENUMERIC when
** tol is not reached by nmax (20 <= nmax <= 1000). */
int shw_roots_converged(const shw_cell *c, double K, const shw_opts *o,
                        double tol, int nmax, shw_root **roots, int *nroots,
                        shw_info *info, char *err);

/* ---- Band structure (the paper's Figs. 2-4) ---------------------------- */

/* shw_band_freq: the band-th eigenfrequency (1-based, ascending, all
** parities together) at K, found alone by bisection on the eigenvalue
** count; *parity (out, may be NULL) as in shw_root.  Returns SHW_OK,
** SHW_EINPUT (fewer than `band` roots below o->fmax) or SHW_ENUMERIC. */
int shw_band_freq(const shw_cell *c, double K, const shw_opts *o, int band,
                  double *f, char *parity, char *err);

/* An absolute band gap: no eigenfrequency at any k in (lo, hi). */
typedef struct shw_gap {
  double lo, hi; /* edges [Hz]: max over k of band `band`, min of band+1 */
  int band;      /* the gap lies between bands `band` and `band` + 1 */
  double lo_err, hi_err; /* shw_gaps_converged: the edges' error estimates [Hz] (shw_gaps: 0) */
} shw_gap;

/* shw_gaps: the absolute gaps whose lower edge is below o->fmax, from each
** band's maximum and minimum over kpts (>= 2) equally spaced K in
** [kmin, kmax]; each extremum is refined between its neighbouring grid
** points by Brent's search (golden sections and parabolas; across K = 0 or
** +-1 the bracket is mirrored, the bands being even there), so extrema
** inside the zone are found.
** Edges closer than 1e-7 relative are taken to touch.  *gaps (out) is
** malloc'ed (shw_free()), ascending.  Returns a status code. */
int shw_gaps(const shw_cell *c, const shw_opts *o, double kmin, double kmax,
             int kpts, shw_gap **gaps, int *ngaps, char *err);

/* A store of what the corner-exact solvers of one cell or of a family of
** cells share (issue 22): the functions' Hankel products (per level), each
** mouth's plate part (per l, h, k, width: not the stub height) and stub
** part (per width and height: not k).  Passed to the _kept calls below,
** it makes repeated calls cheaper and changes no number; it keeps at most
** 4096 pieces (the first ones) and grows to about 16 kB a piece.  One
** store per thread.  shw_keep_new returns NULL when out of memory (the
** calls then work without it). */
typedef struct shw_keep shw_keep;
shw_keep *shw_keep_new(void);
void shw_keep_free(shw_keep *keep);

/* shw_roots_kept: shw_roots (tol <= 0) or shw_roots_converged (tol > 0,
** nmax 400) with keep; shw_gaps_kept: shw_gaps (tol <= 0) or
** shw_gaps_converged (tol > 0) with keep.  A sweep over a cell dimension
** passes the same keep for every value. */
int shw_roots_kept(const shw_cell *c, double K, const shw_opts *o, double tol, shw_keep *keep,
                   shw_root **roots, int *nroots, char *err);
int shw_gaps_kept(const shw_cell *c, const shw_opts *o, double kmin, double kmax, int kpts, double tol,
                  shw_keep *keep, shw_gap **gaps, int *ngaps, char *err);

/* shw_gaps_converged: shw_gaps with converged edges (issue 22): every root
** of the kpts grid by shw_roots_converged (o->basis, to tol), the gaps
** from the bands' extremes over it, each extreme refined by shw_gaps'
** search at the truncation of o (its K only) and converged there; lo_err,
** hi_err are the converged roots' error estimates.  Returns a status code
** (those of shw_roots_converged, nmax 400). */
int shw_gaps_converged(const shw_cell *c, const shw_opts *o, double kmin, double kmax,
                       int kpts, double tol, shw_gap **gaps, int *ngaps, char *err);

/* A mode shape: the field of one eigenmode over the cell (opaque). */
typedef struct shw_mode shw_mode;

/* shw_mode_new: the mode of band `band` at K, from the null vector of the
** matched system (A, B and the stub amplitudes C, D), normalised so that
** max |u| = 1 on an 81 x 81 sampling grid of the cell with u real and
** positive there.  Free it with shw_mode_free.  Returns a status code. */
int shw_mode_new(const shw_cell *c, double K, const shw_opts *o, int band,
                 shw_mode **m, char *err);

/* u(x1, x2) of the mode for -l/2 <= x2 <= l/2 (Bloch: u(x2 + l) =
** exp(i k l) u(x2)).  Returns 1 inside the material (plate or stub), 0
** outside (and sets u = 0). */
int shw_mode_eval(const shw_mode *m, double x1, double x2, double *re, double *im);

/* shw_mode_eval_region: u(x1, x2) by the expansion of one region, 0 the
** plate, 1 the upper stub, 2 the lower one, wherever (x1, x2) lies (outside
** the region, the expansion's analytic continuation: for plots that fill a
** rectangle).  Returns 1, or 0 (and u = 0) if the cell has no such region. */
int shw_mode_eval_region(const shw_mode *m, int region, double x1, double x2, double *re, double *im);

/* shw_bloch_cg: the Bloch wave of the (infinite periodic) cell at the
** frequency f on the lowest band that reaches f among those of `parity`:
** 'S' or 'A' (a mirror-symmetric cell), or 0: the symmetric ones for a
** symmetric cell (those an incident SH0 wave excites), all bands for any
** other.  *K = k l / pi in [0, 1] and the group velocity (the energy speed)
** *cg = |d omega / d k| [m/s], from differences of the band frequency (each
** found to full precision by the eigenvalue count) with steps 1e-4 and
** 5e-5 in K, extrapolated (error ~1e-9).  *band (out, may be NULL) is that
** band's number among the bands of that parity.  When f lies in a gap of
** those bands *K = -1, *cg = 0, *band = 0 and the call returns SHW_OK.
** Needs 0 < f < o->fmax. */
int shw_bloch_cg(const shw_cell *c, const shw_opts *o, double f, char parity,
                 double *K, double *cg, int *band, char *err);

/* shw_bloch_cg_freqs: shw_bloch_cg at the nf frequencies f[] (K[i], cg[i],
** band[i] (may be NULL) for f[i]), the same numbers as nf calls; each
** band is sampled on the K grid once for all of them (issue 22). */
int shw_bloch_cg_freqs(const shw_cell *c, const shw_opts *o, int nf, const double *f, char parity,
                       double *K, double *cg, int *band, char *err);

double shw_mode_freq(const shw_mode *m);   /* its frequency [Hz] */
char shw_mode_parity(const shw_mode *m);   /* 'S', 'A' or '-' */
void shw_mode_free(shw_mode *m);

/* ---- General cells: the counterparts of the entry points above --------
** (issue 19; shwave.c Part 12).  Each takes a shw_gcell (checked with
** shw_gcell_check) where its counterpart takes a shw_cell and behaves the
** same: the same options, ownership rules and status codes.  A general
** cell is mirror-symmetric about x1 = 0 when every up stub has a down stub
** of the same x, w, d, mu, rho and vice versa (shw_gcell_symmetric); its
** roots then carry parities 'S' / 'A' and block 1 / 2 of shw_gcell_det
** exist, otherwise parity '-' and block 0 only.  o->basis =
** SHW_BASIS_EDGE uses the corner-exact basis of general cells (Part 12b);
** shw_gcell_det and shw_gcell_mode_new need SHW_BASIS_PAPER.  With one
** centred stub per face of the plate's material the results equal those
** of the shw_cell functions to rounding (~1e-13 relative). */
int shw_gcell_roots(const shw_gcell *c, double K, const shw_opts *o,
                    shw_root **roots, int *nroots, shw_info *info, char *err);
int shw_gcell_count(const shw_gcell *c, double K, const shw_opts *o, double f,
                    int *count, char *err);
int shw_gcell_det(const shw_gcell *c, double K, const shw_opts *o, double f,
                  int block, double *mant, double *mant_im, int *exp2, char *err);
/* As shw_roots_converged; in the paper basis the fitted powers are
** N^-p, p = 2 lambda, 2, 4 lambda, 2 + 2 lambda, lambda the smallest corner
** exponent of the cell's mouths (mu_s tan(lambda pi/2) + mu tan(lambda pi)
** = 0; 2/3 for a stub of the plate's material). */
int shw_gcell_roots_converged(const shw_gcell *c, double K, const shw_opts *o,
                              double tol, int nmax, shw_root **roots, int *nroots,
                              shw_info *info, char *err);
int shw_gcell_band_freq(const shw_gcell *c, double K, const shw_opts *o, int band,
                        double *f, char *parity, char *err);
int shw_gcell_gaps(const shw_gcell *c, const shw_opts *o, double kmin, double kmax,
                   int kpts, shw_gap **gaps, int *ngaps, char *err);
/* As shw_gaps_converged: the grid's roots by shw_gcell_roots_converged
** (o->basis; SHW_BASIS_AUTO is the corner-exact basis of Part 12b, whose
** bands are even about the zone ends), each extreme refined and converged. */
int shw_gcell_gaps_converged(const shw_gcell *c, const shw_opts *o, double kmin, double kmax,
                             int kpts, double tol, shw_gap **gaps, int *ngaps, char *err);
/* The mode of band `band` at K; evaluate it with shw_mode_eval (1 in the
** plate or any stub), free it with shw_mode_free. */
int shw_gcell_mode_new(const shw_gcell *c, double K, const shw_opts *o, int band,
                       shw_mode **m, char *err);
/* 1 if the cell is mirror-symmetric about x1 = 0 (see above), else 0. */
int shw_gcell_symmetric(const shw_gcell *c);

/* shw_gcell_read: the cell file at path into *c, with the plate l, h, mu,
** rho.  The file is CSV: a header face,x_center_m,width_m,height_m,
** optionally followed by ,mu_Pa,rho_kg_m3; then one stub per row, face up
** (on x1 = +h) or down (on x1 = -h), its centre from the cell's centre,
** width and height [m], and its material (absent or empty: the plate's mu,
** rho).  Lines starting with '#' and blank lines are skipped.  At most
** SHW_GCELL_MAXSTUBS stubs.  Returns SHW_OK, or SHW_EINPUT with a message
** naming the line: a bad header or field, a stub crossing the cell boundary
** [-l/2, l/2], two stubs of one face that overlap or touch (also across
** the cell boundary, as shw_gcell_check). */
int shw_gcell_read(const char *path, double l, double h, double mu, double rho,
                   shw_gcell *c, char *err);

/* ---- The finite graded plate (the paper's Section 4.1, Figs. 5-8) ------- */
/* Conventions: SI units; time factor exp(+i omega t); the incident wave is
** the SH0 mode u = exp(-i k x2), k = omega / c, of unit amplitude, coming
** from x2 = -infinity; the computed u is the total field (incident +
** scattered) relative to it, so |u| is the paper's |u| / |u_inc|. */

/* One stub pair, centred at x2 = x.  The upper part occupies
** h <= x1 <= h + d_up, |x2 - x| <= w_up / 2; the lower part
** -h - d_down <= x1 <= -h, |x2 - x| <= w_down / 2.  A part with zero height
** or zero width is absent. */
typedef struct shw_stub {
  double x;      /* centre along x2 [m], finite */
  double d_up;   /* height of the upper part [m], >= 0 */
  double w_up;   /* width of the upper part [m], >= 0 */
  double d_down; /* height of the lower part [m], >= 0 */
  double w_down; /* width of the lower part [m], >= 0 */
} shw_stub;

/* A plate -h <= x1 <= h, infinite along x2, carrying a finite list of stubs
** (any order; parts on the same face must not overlap, they may touch). */
typedef struct shw_plate {
  double h;               /* half thickness [m], > 0 */
  double mu;              /* shear modulus [Pa], > 0 */
  double rho;             /* mass density [kg/m^3], > 0 */
  int nstubs;             /* number of stubs, >= 0 */
  const shw_stub *stubs;  /* [nstubs], not owned */
} shw_plate;

/* The solution at one frequency (opaque): the mode amplitudes in every
** uniform segment of the plate. */
typedef struct shw_graded shw_graded;

#define SHW_PRESET_NSTUBS 100 /* stubs in each of the paper's presets */
#define SHW_GRADED_M0 16      /* default truncation (of the edge basis; the paper's: from 16 and 32) */
#define SHW_GRADED_M0MAX 400  /* largest number of modes in the bare plate */
#define SHW_GRADED_EDGE 1000000 /* M0 = SHW_GRADED_EDGE + n: the corner-exact basis at truncation n */

/* shw_plate_preset: the paper's graded plates (Section 4, Fig. 5):
** aluminium, l = 0.01 m, 2h = 0.5 l, 100 stub pairs centred at
** x2 = (j - 1/2) l, j = 1..100, equal on both faces;
**   which = 1: w = 0.5 l, d_j = 0.8 l j / 100  (graded height),
**   which = 2: d = 0.5 l, w_j = 0.6 l j / 100  (graded width).
** stubs (out) must have room for SHW_PRESET_NSTUBS entries; p->stubs
** points to it.  Returns SHW_OK or SHW_EINPUT (which not 1 or 2). */
int shw_plate_preset(int which, shw_plate *p, shw_stub *stubs, char *err);

/* shw_plate_check: SHW_OK, or SHW_EINPUT with a message naming the field,
** or the stub by its index (stubs[i]), and the offending value: a
** non-finite or negative size, two parts overlapping on the same face. */
int shw_plate_check(const shw_plate *p, char *err);

/* shw_stubs_read: reads a stub file, CSV with the header line
**     x_center_m,d_up_m,w_up_m,d_down_m,w_down_m
** and one stub per line (5 numbers; blank lines are skipped; CRLF is
** accepted).  *stubs (out) is a malloc'ed array of *nstubs entries in file
** order (free it with shw_free(); NULL when *nstubs == 0).  A malformed,
** truncated or overlong line, a non-finite or negative size, or two
** overlapping stubs give SHW_EINPUT with a message naming the line number;
** SHW_ENOMEM if out of memory. */
int shw_stubs_read(const char *path, shw_stub **stubs, int *nstubs, char *err);

/* shw_stubs_read_faces (issue 19): the stubs of a graded plate from a file
** in the per-face format of a cell file (shw_gcell_read: header
** face,x_center_m,width_m,height_m[,mu_Pa,rho_kg_m3], '#' comments), each
** row one stub anywhere on one face: an up stub becomes {x, d, w, 0, 0}, a
** down one {x, 0, 0, d, w}.  Stubs of one face may touch, not overlap (as in
** shw_stubs_read).  A row that gives a material is refused (SHW_EINPUT):
** the graded plate's stubs are of the plate's material.  Same ownership as
** shw_stubs_read. */
int shw_stubs_read_faces(const char *path, shw_stub **stubs, int *nstubs, char *err);
/* shw_plate_span: [*x0, *x1], the span of p's stubs along x2 from the first
** stub's left edge to the last one's right edge (0, 0 without stubs). */
void shw_plate_span(const shw_plate *p, double *x0, double *x1);

/* shw_plate_order: idx[0..p->nstubs) (out) the stubs' indices in order of
** their centres x along x2 (a stable sort: equal x keep file order). */
void shw_plate_order(const shw_plate *p, int *idx);

/* shw_graded_solve: the scattered field of the incident SH0 wave at
** frequency f [Hz] > 0, exact up to the truncation of the modal series.
** M0 is the number of modes in the bare plate; a segment of height H
** carries the modes m < ceil(M0 H / 2h) (only the even ones when the plate
** is symmetric about x1 = 0).  M0 also selects the formulation of the steps:
**   M0 = SHW_GRADED_EDGE + n, 1 <= n <= SHW_GRADED_M0MAX: the corner-exact
**            (edge) basis at truncation n: the traction on each step's
**            aperture in Gegenbauer functions with the r^(-1/3) corner
**            behaviour; converges fast (1e-6 at n = 16 for the presets);
**            R + T = 1 to rounding, no normalisation;
**   M0 = 0   the default, SHW_GRADED_EDGE + SHW_GRADED_M0;
** or the paper's matching of cosine modes, whose error falls as M0^-2:
**   M0 > 0   one truncation, M0 modes (M0 <= SHW_GRADED_M0MAX);
**   M0 < 0   Richardson extrapolation from |M0| and 2|M0| modes,
**            u = (4 u(2|M0|) - u(|M0|)) / 3; R and T from the end
**            amplitudes extrapolated alike (normalised to R + T = 1);
**            2|M0| must not exceed SHW_GRADED_M0MAX.  On success *out is a new
** solution (free it with shw_graded_free).  Returns SHW_OK, SHW_EINPUT,
** SHW_ENUMERIC (an exactly singular matching system) or SHW_ENOMEM. */
int shw_graded_solve(const shw_plate *p, double f, int M0, shw_graded **out, char *err);

/* shw_graded_field: the total displacement u = re + i im at (x1, x2), for
** any point of the solid (plate, stubs, semi-infinite ends).  Returns
** SHW_OK, or SHW_EINPUT for a point outside the solid. */
int shw_graded_field(const shw_graded *g, double x1, double x2, double *re, double *im,
                     char *err);

/* shw_graded_RT: the reflected and transmitted power fractions, summed over
** the propagating modes of the two flat ends (R + T = 1 to rounding: the
** truncated model conserves energy exactly). */
void shw_graded_RT(const shw_graded *g, double *R, double *T);

/* Frees a solution (NULL is allowed). */
void shw_graded_free(shw_graded *g);

/* shw_graded_sweep: solves at the nf frequencies f[] (Hz) and writes
** |u| at the nrx receivers (x1[r], x2[r]) into absu[i * nrx + r], and the
** power fractions into R[i], T[i] (each output may be NULL).  The geometry
** and the overlap integrals are prepared once.  Same returns as
** shw_graded_solve; a receiver outside the solid is SHW_EINPUT. */
int shw_graded_sweep(const shw_plate *p, int M0, int nf, const double *f, int nrx,
                     const double *x1, const double *x2, double *absu, double *R, double *T,
                     char *err);

/* shw_graded_stop: where each of the nf frequencies f[] [Hz] stops in the
** plate p (the paper's Fig. 8), simulated and predicted.  M0 is the
** truncation of shw_graded_solve.  0 < delta_c < 1 is the amplitude ratio
** that counts as stopped (the paper's 0.01).
**   x_stop[j] (out, may be NULL), simulated: |u(x2, 0)| / |u_inc| on the
**     mid-plane is sampled at x2 = xa + i step, step = 2h / 10, from
**     xa = 0 (or the multiple of step at or below the first stub edge when
**     that is negative) to 20 h past the last stub edge; x_stop is where it
**     falls below delta_c for good: the last crossing of delta_c, linearly
**     interpolated between samples (every later sample is below delta_c).
**     -1 when the last sample is still >= delta_c (the wave never stops);
**     xa when every sample is below delta_c.
**   x_stop_pred[j] (out, may be NULL), predicted: each stub's local cell
**     (shw_stub_cell) gives the decay rate Im k of its evanescent Bloch wave
**     (shw_cell_imk at truncation |M0|, 16 for M0 = 0; 0 in a pass band); exp(-int Im k dx2), integrated
**     from the entrance of the first cell over the cells (split at the
**     midpoints between neighbouring stubs), falls to delta_c at
**     x_stop_pred; -1 when it never does or p has fewer than two stubs.
** Returns SHW_OK, SHW_EINPUT (bad plate, delta_c or frequency), SHW_ENUMERIC
** or SHW_ENOMEM, as shw_graded_sweep. */
int shw_graded_stop(const shw_plate *p, int M0, int nf, const double *f, double delta_c,
                    double *x_stop, double *x_stop_pred, char *err);

/* shw_graded_stop_grid: the mid-plane samples of shw_graded_stop, x2 = *xa
** + i *step for i = 0..*nx-1 (*nx capped at 2e9: a caller refuses a grid
** that large before any work). */
void shw_graded_stop_grid(const shw_plate *p, double *xa, double *step, int *nx);

/* shw_graded_map (issue 25 item 3): the mid-plane map absu[j nx + i] =
** |u(0, x2_i)| / |u_inc| at frequency f[j] (j < nf) and x2_i = xa + i step,
** i < nx, the grid of shw_graded_stop_grid (absu holds nf nx values), for
** the plate of loss eta (0: none; see shw_graded_solve_eta) at truncation
** M0.  Returns SHW_OK, SHW_EINPUT, SHW_ENUMERIC or SHW_ENOMEM, as
** shw_graded_sweep. */
int shw_graded_map(const shw_plate *p, double eta, int M0, int nf, const double *f, double *absu, char *err);

/* ---- Loss (issue 10) ------------------------------------------------------ */
/* shw_graded_solve_eta, shw_graded_sweep_eta: the same as shw_graded_solve
** and shw_graded_sweep for a plate whose shear modulus is mu (1 + i eta)
** (loss factor eta in [0, 1]; eta = 0 gives the lossless results bit for
** bit).  k = omega / c is then complex (Im k < 0: the incident exp(-i k x2),
** of unit amplitude at x2 = 0, decays towards +x2) and R, T are referred to
** the first and the last stub edge X_0, X_last: T the power crossing X_last
** over the incident power at X_0, R the part of the incident power that
** does not cross X_0 (the reflected power less its interference with the
** incident wave, nonzero only with loss), so that A = 1 - R - T >= 0 is
** exactly the fraction absorbed between X_0 and X_last.  Both bases take
** loss (the corner-exact one, M0 = 0 or SHW_GRADED_EDGE + n, since issue 23). */
int shw_graded_solve_eta(const shw_plate *p, double eta, double f, int M0, shw_graded **out, char *err);
int shw_graded_sweep_eta(const shw_plate *p, double eta, int M0, int nf, const double *f, int nrx,
                         const double *x1, const double *x2, double *absu, double *R, double *T, char *err);
/* shw_graded_absorbed: the absorbed fraction of a solution, computed from
** the field, not from R and T: the power dissipated in the plate and the
** stubs between X_0 and X_last, (omega mu0 eta / 2) int |grad u|^2, over the
** incident power (0 for a lossless solution).  It equals 1 - R - T to
** rounding (the steps conserve the flux exactly); a test checks that.
** shw_graded_sweep_loss: shw_graded_sweep_eta with this fraction in A[nf]
** (may be NULL) as well. */
double shw_graded_absorbed(const shw_graded *g);
int shw_graded_sweep_loss(const shw_plate *p, double eta, int M0, int nf, const double *f, int nrx,
                          const double *x1, const double *x2, double *absu, double *R, double *T, double *A,
                          char *err);
/* shw_graded_stop_eta: shw_graded_stop of the lossy plate: x_stop from the
** lossy field, x_stop_pred from the lossy cells' Im k (shw_cell_imk, eta). */
int shw_graded_stop_eta(const shw_plate *p, double eta, int M0, int nf, const double *f, double delta_c,
                        double *x_stop, double *x_stop_pred, char *err);

/* ---- Pulses in time and local Bloch waves (Sections 4.2-4.3, Figs. 8-11) */
/* The incident signal is a Gaussian-modulated tone burst at the source x_s,
**   s(t) = exp(-(t - t0)^2 / (2 sigma^2)) sin(2 pi f0 (t - t0)),
**   sigma = cycles / (4 f0),  t0 = sqrt(2 ln 1e6) sigma = 5.2565 sigma,
** (envelope 1e-6 at t = 0), entering as the SH0 wave s(t - (x2 - x_s) / c).
** Its spectrum is below 1e-6 of its peak outside |f - f0| <= 3.35 f0 / cycles. */

/* shw_burst: s(t) [-] of the burst of centre frequency f0 [Hz]. */
double shw_burst(double f0, double cycles, double t);

/* The frequency and time grids of one Fourier synthesis. */
typedef struct shw_pulse {
  double f0, cycles, x_source, tmax; /* the burst, its source [m], the time wanted [s] */
  double T;      /* synthesis period [s] = 4 tmax: the response repeats with period T */
  int j0, nf;    /* frequencies solved: f = (j0 + i) / T, i = 0..nf-1 (the 1e-6 band) */
  int nt;        /* samples t_n = n dt, n = 0..nt-1, in [0, T) (a power of two) */
  double dt;     /* T / nt [s] */
} shw_pulse;

/* shw_pulse_grid: fills *P for the burst (f0 > 0, 4 <= cycles <= 100) from
** x_source, seen over [0, tmax] (tmax > 0).  Returns SHW_OK or SHW_EINPUT. */
int shw_pulse_grid(shw_pulse *P, double f0, double cycles, double x_source, double tmax, char *err);

/* shw_pulse_run: the total displacement of the plate p (truncation M0 as in
** shw_graded_solve) under the burst P, by Fourier synthesis of Part 13's
** exact solution, at the nrx points (x1[r], x2[r]): u [nrx * nt] (sample n
** of point r at r * nt + n), its time derivative ut and its envelope env
** (|analytic signal|), each over [0, T) and each may be NULL.  *late (may
** be NULL): the largest, over the points, rms of u over [3T/4, T) relative
** to its peak -- a bound on the wrap-around error on [0, tmax].  Same
** returns as shw_graded_sweep. */
int shw_pulse_run(const shw_plate *p, int M0, const shw_pulse *P, int nrx, const double *x1, const double *x2,
                  double *u, double *ut, double *env, double *late, char *err);

/* shw_pulse_snapshots: u at the npts points (x1[r], x2[r]) at the ntimes
** times t[q] (in [0, T)), into u[q * npts + r].  Same returns. */
int shw_pulse_snapshots(const shw_plate *p, int M0, const shw_pulse *P, int npts, const double *x1,
                        const double *x2, int ntimes, const double *t, double *u, char *err);

/* shw_stub_cell: the local periodic cell of stub i of p: the stub's sizes,
** the plate's h, mu, rho, and the period l = the distance to the nearest
** other stub centre.  SHW_EINPUT with fewer than two stubs. */
int shw_stub_cell(const shw_plate *p, int i, shw_cell *c, char *err);

/* shw_cell_decay: the decay rate Im k [1/m] of the least attenuated
** evanescent Bloch wave of the periodic cell c (its stubs centred) at the
** nf frequencies f[], 0 in a pass band, from the SH0 scattering of one
** stub (Part 13, truncation M0) and the one-mode transfer matrix of the
** cell: cos(K l) into coskl[i] (may be NULL), |cos K l| > 1 in a gap.
** Returns a status code. */
int shw_cell_decay(const shw_cell *c, int M0, int nf, const double *f, double *imk, double *coskl, char *err);

/* shw_cg_tof: the group velocity along the plate p by time of flight (the
** paper's Fig. 11, its second estimate): the burst P (from shw_pulse_grid)
** travels along p (truncation M0 as in shw_graded_solve); at each of the
** nx >= 2 points (0, x2[i]) of the mid-plane, x2 strictly increasing, the
** time of the first peak of the envelope of u above half its largest value
** on [0, P->tmax] is found (a parabola through the logarithms of three
** samples), and cg[i] = (x2[r] - x2[l]) / (t[r] - t[l]) [m/s], with
** l = i - 1 and r = i + 1 (one-sided at the two ends).  Where the envelope
** stays below 0.5 (half the incident's amplitude: the wave does not get
** there by tmax) that point has no time; cg[i] = -1 where a time it needs
** is missing or t[r] <= t[l].  tpeak[i] (may be NULL) receives the times
** [s], -1 where missing.  Returns SHW_OK, SHW_EINPUT (nx < 2, points not
** finite and increasing, or outside the solid), or those of shw_pulse_run. */
int shw_cg_tof(const shw_plate *p, int M0, const shw_pulse *P, int nx, const double *x2, double *cg,
               double *tpeak, char *err);

/* shw_pulse_run_eta, shw_pulse_snapshots_eta, shw_cg_tof_eta: the pulses
** of the lossy plate (the incident burst is s(t) at x_source and decays on
** its way, exp(i k x_s) with the complex k); eta = 0 is the lossless call. */
int shw_pulse_run_eta(const shw_plate *p, double eta, int M0, const shw_pulse *P, int nrx, const double *x1,
                      const double *x2, double *u, double *ut, double *env, double *late, char *err);
int shw_pulse_snapshots_eta(const shw_plate *p, double eta, int M0, const shw_pulse *P, int npts, const double *x1,
                            const double *x2, int ntimes, const double *t, double *u, char *err);
int shw_cg_tof_eta(const shw_plate *p, double eta, int M0, const shw_pulse *P, int nx, const double *x2, double *cg,
                   double *tpeak, char *err);

/* shw_cg_tof_many: shw_cg_tof_eta for the np bursts P[0..np-1] at once:
** cg[b nx + i] and tpeak[b nx + i] (may be NULL) for burst b, each the
** same numbers as its own call.  Bursts that share the period T (the same
** tmax) are swept together, every frequency of their grids f = j / T
** solved once for all of them (issue 22). */
int shw_cg_tof_many(const shw_plate *p, double eta, int M0, int np, const shw_pulse *P, int nx, const double *x2,
                    double *cg, double *tpeak, char *err);

/* ---- Rainbow design: a stub file from a wanted stop map (issue 11) ----- */
/* The designed plate: nstubs equal-on-both-faces stub pairs centred at
** x2 = (j - 1/2) l, j = 1..nstubs, of which one size is graded (the height
** d for grade 'd', the width w for grade 'w') and the other fixed. */
typedef struct shw_design_opts {
  char grade;     /* 'd': heights graded, widths fixed; 'w': widths graded, heights fixed */
  int nstubs;     /* number of stub pairs, in [2, 100000] (default 100) */
  double l;       /* stub pitch and local period [m] (0.01) */
  double fixed;   /* the fixed size [m], > 0: the width (grade 'd', <= l) or the height (0.005) */
  double gmax;    /* upper bound of the graded size [m]; 0: 0.8 l for d, l for w (0) */
  double h, mu, rho;  /* plate half thickness [m], shear modulus [Pa], density [kg/m^3] (aluminium, 2h = 0.5 l) */
  double delta_c; /* the amplitude ratio that counts as stopped, in (0, 1) (0.01) */
  int M0;         /* truncation of the exact simulations, as in shw_graded_solve (0) */
  int N;          /* truncation of the band solver for the local cells (8) */
  int maxit;      /* corrections after the band-edge rule, then Gauss-Newton steps, at most maxit of
                     each, in [0, 100] (8); 0: the band-edge rule alone */
  double tol;     /* the target counts as met when max |x_stop - x_target| <= tol [m]; 0: l / 2 (0) */
  void (*progress)(void *ctx, int iteration, double residual, double f_worst); /* may be NULL: called after
                     each simulated design (iteration 0 is the band-edge rule, then the corrections and
                     the Gauss-Newton designs; not the Jacobian's simulations) with its max miss [m] and
                     where [Hz], over the points inside [f_edge_min, f_edge_max] and the stubs (they decide
                     the best) */
  void *ctx;      /* passed to progress */
} shw_design_opts;

/* A design (free it with shw_design_free). */
typedef struct shw_design {
  int nstubs;
  shw_stub *stubs;      /* [nstubs] the designed stubs (a stub file, shw_stubs_read's format) */
  int nf;               /* target points, in ascending f: */
  double *f;            /* [nf] frequency [Hz] */
  double *x_target;     /* [nf] the wanted stop location [m] */
  double *x_stop;       /* [nf] the simulated stop (shw_graded_stop) of the design, -1: never stops */
  double *x_stop_pred;  /* [nf] the predicted stop (shw_graded_stop's x_stop_pred), -1: none */
  double residual;      /* max |x_stop - x_target| [m] (a point that never stops misses by its distance
                           to the end of the sampled plate) */
  double f_worst;       /* where the residual is [Hz] */
  double residual_rule; /* the same for the band-edge rule alone (iteration 0) [m] */
  int iterations;       /* the simulated design that is the result, counted as progress counts them
                           (0: the band-edge rule, then the corrections, then the Gauss-Newton designs) */
  double tol;           /* the tolerance used [m] */
  double gmax;          /* the largest graded size used: gmax, or less where f_lo stops falling [m] */
  double f_edge_max, f_edge_min; /* f_lo at size 0 and at gmax [Hz]: the frequencies a design can stop */
  int met;              /* 1: the target is met; 0: why says why not */
  char why[SHW_ERRLEN]; /* "" or one line: a frequency outside [f_edge_min, f_edge_max], an
                           x_target outside the stubs [0, nstubs l], a target that rises with f (it
                           needs a non-monotone profile), a residual > tol */
  int polish_start;     /* the count of the first Gauss-Newton design (iterations >= polish_start:
                           the result is one); 0: no Gauss-Newton step ran (the corrections met
                           tol).  Last in the struct: added after 0.2.0, the older fields keep their place */
} shw_design;

/* Fills *o with the defaults shown in shw_design_opts. */
void shw_design_opts_default(shw_design_opts *o);

/* shw_design_run: a monotone stub profile within [0, gmax] whose simulated
** stop map x_stop(f) (shw_graded_stop, delta_c) meets the target: nf >= 1
** points (f[i] [Hz], distinct, x_target[i] [m]) in any order.  Method: the
** band-edge rule (the local first symmetric gap's lower edge f_lo(g) of the
** band solver equals f at x_target), then up to maxit corrections, each
** moving the profile's anchor for f by the simulated miss, and, if the
** target is still missed by more than tol, up to maxit Gauss-Newton steps
** on a 12-knot profile that drive ln(|u(x_target)| / delta_c) to zero (see
** shwave.c, Part 15).  The cost: 1 + maxit simulations of the plate at the
** nf frequencies, plus 13 per Gauss-Newton step.  A target that cannot be met is not an error: the best design
** is returned with met = 0 and the reason in why.  On success *out is a new
** design.  Returns SHW_OK, SHW_EINPUT (bad options or target), SHW_ENUMERIC,
** SHW_ENOMEM. */
int shw_design_run(const shw_design_opts *o, int nf, const double *f, const double *x_target,
                   shw_design **out, char *err);

/* Frees a design (NULL is allowed). */
void shw_design_free(shw_design *d);

/* ---- Complex band structure and loss (issue 10) ----------------------- */
/* One Bloch wave of a periodic cell at a real frequency: u(x2 + l) =
** exp(-i k l) u(x2) (time factor exp(+i omega t)), a forward wave (it
** carries power, or decays, towards +x2). */
typedef struct shw_bloch {
  double re_kl_over_pi; /* |Re k| l / pi in [0, 1] (the k of shw_roots / bands) */
  double im_k;          /* its decay rate [1/m] >= 0: |u| falls as exp(-im_k x2); 0 travelling */
  double flux;          /* its power along +x2 over its modal power scale, in [0, 1] (0: an
                           evanescent wave of a lossless plate) */
  char parity;          /* 'S' even or 'A' odd in x1 (equal stubs on both faces), else '-' */
} shw_bloch;

/* shw_cell_cbands: the nw least evanescent forward Bloch waves of the cell
** c (its stubs centred, any heights/widths) at each of the nf frequencies
** f[] > 0, into w[i * nw + j] sorted by im_k, then re_kl_over_pi: the
** eigenvalues of the cell's multimodal transfer in M0 plate cosine modes
** (0: 32; the stubs get as many per unit height), from the generalized
** eigenproblem on the blocks of the cell's S-matrix (Part 13's step
** matching, no ill-conditioned inverse).  eta: shear loss factor, mu ->
** mu (1 + i eta), in [0, 1].  1 <= nw <= M0.  Returns a status code. */
int shw_cell_cbands(const shw_cell *c, int M0, double eta, int nf, const double *f, int nw, shw_bloch *w, char *err);

/* As shw_cell_cbands (complex bands at real frequencies, by the graded
** plate's segment model of one period): for a cell whose stubs are all of
** the plate's material (others: SHW_EINPUT), each stub a step of one face;
** parities S/A for a mirror-symmetric cell, '-' otherwise. */
int shw_gcell_cbands(const shw_gcell *c, int M0, double eta, int nf, const double *f,
                     int nw, shw_bloch *w, char *err);

/* shw_cell_imk: the decay rate im_k [1/m] of the least evanescent forward
** Bloch wave that an incident SH0 wave excites (the symmetric ones when
** the cell has equal stubs on both faces; all otherwise) at each f[i], from
** the same eigenproblem (0 in a lossless pass band).  It replaces
** shw_cell_decay's one-mode model for x_stop_pred. */
int shw_cell_imk(const shw_cell *c, int M0, double eta, int nf, const double *f, double *imk, char *err);

/* ---- Topology: Zak phases (issue 25) --------------------------------- */
/* Why a band has no Zak phase of its own (shw_zak_band.status). */
enum {
  SHW_ZAK_ISOLATED = 0,   /* it touches and crosses no other band: zak_over_pi is its Zak phase */
  SHW_ZAK_TOUCH = 1,      /* it touches band `other` at some k (relative separation <= 1e-7) */
  SHW_ZAK_CROSS = 2,      /* it crosses band `other` (of the other S/A parity in x1) */
  SHW_ZAK_UNRESOLVED = 3  /* its mode changes faster in k than the finest grid resolves */
};

typedef struct shw_zak_band {
  double zak_over_pi;   /* the Zak phase / pi in [0, 2), origin at the cell's centre (meaningful when status
                           is SHW_ZAK_ISOLATED; a mirror-symmetric cell gives 0 or 1 up to rounding) */
  double err;           /* its change between the last two k grids (/ pi) */
  int status, other;    /* SHW_ZAK_*, and the band (1-based) it touches or crosses */
  double f_min, f_max;  /* the band's lowest and highest frequency over the zone [Hz] */
  char parity0, parity1; /* '+' or '-': the mode's parity under x2 -> -x2 at k = 0 and at k = pi/l;
                           0 for a cell without that mirror (or a mode that has none: degenerate) */
} shw_zak_band;

typedef struct shw_zak_gap {
  int gap;                /* the gap lies between bands gap and gap + 1 (as shw_gaps' band) */
  double lo, hi;          /* its edges [Hz]: the highest of band gap, the lowest of band gap + 1 */
  double zak_sum_over_pi; /* the Berry phase of bands 1..gap together / pi, in [0, 2) */
  double err;             /* its change between the last two k grids (/ pi) */
  double sum_S_over_pi, sum_A_over_pi; /* in a cell symmetric in x1 (equal stubs on both faces) the S and A
                           bands are two separate chains: the sums of the S and of the A bands below the
                           gap (they add up to zak_sum_over_pi mod 2); -1 for other cells */
} shw_zak_gap;

typedef struct shw_zak {
  int nbands;
  shw_zak_band *band;     /* [nbands] bands 1..nbands */
  int ngaps;
  shw_zak_gap *gap;       /* [ngaps] every absolute gap below band nbands */
  int mirror;             /* 1: the cell is mirror-symmetric about x2 = 0 (the paper's cell always is) */
  int kpts;               /* k points on [0, pi/l] of the finest grid */
  int converged;          /* 1: every Zak phase and sum changed by < 1e-8 between the last two grids */
} shw_zak;

/* shw_cell_zak: the Zak phases of bands 1..nbands (1..200) of cell c and the
** Zak sums of the absolute gaps between them: the Berry phase across the
** zone of the cell-periodic part of each band's Bloch mode (rho-weighted
** over plate and stubs, origin at x2 = 0) as a gauge-invariant discrete
** Wilson loop, on kpts (3..SHW_ZAK_KPTS_MAX; 0: SHW_ZAK_KPTS) points of k in [0, pi/l] and their
** time-reversed images, the grid refined (2 kpts - 1, ...) until two grids
** agree to 1e-8 or 1025 points; a gap's sum is the phase of the loop's
** determinant over bands 1..gap.  The modes are those of shw_mode_new (the
** paper's basis, truncation o->N, o->Ns; the bands must stay below
** o->fmax).  On success *out is new: free it with shw_zak_free.  Returns a
** status code. */
#define SHW_ZAK_KPTS 17       /* shw_cell_zak's first grid when kpts = 0 */
#define SHW_ZAK_KPTS_MAX 513  /* the largest first grid (refined up to 2 * 513 - 1 points) */
int shw_cell_zak(const shw_cell *c, const shw_opts *o, int nbands, int kpts, shw_zak **out, char *err);
/* The same for a general cell (issue 19): mirror-symmetric about x2 = 0 when
** every stub has a partner at -x of the same face, size and material. */
int shw_gcell_zak(const shw_gcell *c, const shw_opts *o, int nbands, int kpts, shw_zak **out, char *err);
void shw_zak_free(shw_zak *z);

/* ---- Interface states (issue 25) ------------------------------------- */
/* One state bound to the joint of a plate of cells A (x2 < 0) and a plate of
** cells B (x2 > 0), joined at a cell boundary. */
typedef struct shw_istate {
  double f;             /* its frequency [Hz] (at truncation 2 M0) */
  double err;           /* its error estimate [Hz]: |f(2 M0) - f(M0)| plus the root's tolerance 1e-11 f */
  double gap_lo, gap_hi; /* the common gap of A and B that holds it [Hz] (edges in the segment model at M0) */
  int gap;              /* the gap lies between bands gap and gap + 1 of A (as shw_gap.band) */
  double decay_left;    /* Im k [1/m] of A's least evanescent wave at f: |u| ~ exp(decay_left x2) for x2 < 0 */
  double decay_right;   /* the same of B: |u| ~ exp(-decay_right x2) for x2 > 0 */
} shw_istate;

#define SHW_IFACE_M0 16       /* shw_gcell_interface's truncation when M0 = 0 */
#define SHW_IFACE_KPTS 17     /* k points of the gaps' band search */

/* shw_gcell_interface: every interface state of A joined to B (the same
** plate and period; stubs of the plate's material only: the complex bands'
** segment model, as shw_gcell_cbands) in every common absolute gap of A and
** B (shw_gcell_gaps with the options o, up to fmax) with fmin <= f <= fmax:
** the frequencies where A's Bloch waves decaying towards -x2 and B's
** decaying towards +x2 match at the joint (Part 16b), found complete by
** counting the eigenphases of the unitary W(f) = U_A^H U_B through 0 (they
** fall monotonically), each to 1e-11 relative at M0 (0: SHW_IFACE_M0; 2 M0
** <= SHW_GRADED_M0MAX) plate modes and again at 2 M0 for the error bar.
** The cell S-matrix comes from Part 13's cosine-mode steps (as
** shw_gcell_cbands), or with M0 = SHW_GRADED_EDGE + n from Part 13b's
** corner-exact ones at truncations n and 2 n (as shw_graded_solve's).
** *states (out) is malloc'ed (shw_free(); NULL if none), ascending within
** each gap.  Returns SHW_OK, SHW_EINPUT, SHW_ENUMERIC or SHW_ENOMEM. */
int shw_gcell_interface(const shw_gcell *A, const shw_gcell *B, const shw_opts *o, int M0, double fmin, double fmax,
                        shw_istate **states, int *nstates, char *err);

/* shw_gcell_interface_field: the field of the state at f (a frequency of
** shw_gcell_interface's list) at the cell boundaries x2 = j l,
** j = -ncell..ncell (0: the joint; 0 <= ncell <= SHW_IFACE_CELLMAX), at nx1
** (1..SHW_IFACE_NX1MAX) points equally spaced across the plate -h <= x1 <= h:
** u = re + i im at [(j + ncell) * nx1 + i], normalised to max |u| = 1 at the
** joint, with M0 plate modes (0: 2 SHW_IFACE_M0, the truncation of the
** listed f; SHW_GRADED_EDGE + n: the corner-exact steps at n).  It is W's eigenvector of the eigenvalue nearest 1 carried
** into both lattices; *resid = |1 - that eigenvalue| (near 0 at a state).
** Returns SHW_OK, SHW_EINPUT (f not in a common gap), SHW_ENUMERIC. */
#define SHW_IFACE_CELLMAX 100000
#define SHW_IFACE_NX1MAX 10000
int shw_gcell_interface_field(const shw_gcell *A, const shw_gcell *B, int M0, double f, int ncell, int nx1, double *re,
                              double *im, double *resid, char *err);

#ifdef __cplusplus
}
#endif

#endif /* SHWAVE_H */
