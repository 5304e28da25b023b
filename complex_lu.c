/* SPDX-License-Identifier: MIT */
/*
** complex_lu.c -- dense complex linear algebra for shwave, with no dependencies.
**
** This file is not compiled on its own: shwave.c #includes it, so that the
** whole program is one translation unit.  Everything here is static.
**
** It provides
**   - a small complex type `cx` and its arithmetic (C99's <complex.h> is
**     avoided on purpose: the struct is portable to every C compiler and makes
**     each operation visible to a reader);
**   - clu_factor(): LU factorisation with partial pivoting, A = P L U, of a
**     general complex matrix, returning det(A) as mantissa and power of two so
**     that it can neither overflow nor underflow (the LAPACK ZGETF2 scheme:
**     pivot search by |Re| + |Im|, status +k when U(k,k) is exactly zero);
**   - clu_solve(): forward and back substitution with those factors, for
**     one or many right-hand sides;
**   - rsy_inertia(): the Bunch-Kaufman symmetric-indefinite factorisation
**     P A P^T = L D L^T of a real symmetric matrix, which yields by
**     Sylvester's law of inertia the number of negative eigenvalues of A, and
**     det(A) as mantissa and exponent.  (The band problem's Hermitian matrix
**     is real symmetric: shwave.c, Part 5.)
**   - chm_inertia(): the same for a complex Hermitian matrix, P A P^T =
**     L D L^H with D of real 1x1 and Hermitian 2x2 blocks: the count of a
**     general cell, whose Hermitian matrix is complex (shwave.c, Part 12).
**
** Storage: row-major, element (i,j) of an n x n matrix at a[i*n + j].
*/

/* ====================================================================== */
/* Complex arithmetic                                                     */
/* ====================================================================== */

typedef struct { double re, im; } cx;

static cx cx_make(double re, double im) { cx z; z.re = re; z.im = im; return z; }
static cx cx_add(cx a, cx b) { return cx_make(a.re + b.re, a.im + b.im); }
static cx cx_mul(cx a, cx b)
{
  return cx_make(a.re * b.re - a.im * b.im, a.re * b.im + a.im * b.re);
}
static cx cx_conj(cx a) { return cx_make(a.re, -a.im); }
static cx cx_scale(cx a, double s) { return cx_make(a.re * s, a.im * s); }
/* |Re| + |Im|: the cheap modulus LAPACK uses for pivot search. */
static double cx_abs1(cx a) { return fabs(a.re) + fabs(a.im); }
/* a / b by Smith's algorithm (no overflow for large |b|). b != 0. */
static cx cx_div(cx a, cx b)
{
  double r, den;
  if (fabs(b.re) >= fabs(b.im)) {
    r = b.im / b.re;
    den = b.re + b.im * r;
    return cx_make((a.re + a.im * r) / den, (a.im - a.re * r) / den);
  }
  r = b.re / b.im;
  den = b.re * r + b.im;
  return cx_make((a.re * r + a.im) / den, (a.im * r - a.re) / den);
}

/* ====================================================================== */
/* Determinants that never overflow: value = mant * 2^exp2                */
/* ====================================================================== */

typedef struct { cx mant; int exp2; } clu_det;   /* complex: mant*2^exp2  */
typedef struct { double mant; int exp2; } rsy_det; /* real:  mant*2^exp2 */

/* Multiplies the complex determinant *d by z and renormalises so that
** 0.5 <= |mant|_1 < 2 (or mant == 0). */
static void clu_det_mul(clu_det *d, cx z)
{
  int e;
  double m;
  d->mant = cx_mul(d->mant, z);
  m = cx_abs1(d->mant);
  if (m == 0.0) { d->exp2 = 0; return; }
  (void)frexp(m, &e);
  d->mant = cx_scale(d->mant, ldexp(1.0, -e));
  d->exp2 += e;
}

/* Multiplies the real determinant *d by x and renormalises it. */
static void rsy_det_mul(rsy_det *d, double x)
{
  int e;
  d->mant *= x;
  if (d->mant == 0.0) { d->exp2 = 0; return; }
  d->mant = frexp(d->mant, &e);
  d->exp2 += e;
}

/* ====================================================================== */
/* LU factorisation with partial pivoting                                 */
/* ====================================================================== */

/*
** clu_factor: factor the n x n matrix a (row-major, overwritten) as
** P A = L U, L unit lower triangular (below the diagonal of a), U upper
** triangular (on and above it).  piv[k] (out, length n) is the row that was
** swapped with row k at step k.  *det (out, may be NULL) receives det(A).
** Returns 0 on success, -1 if n < 1 or a pointer is NULL, or k+1 > 0 if
** U(k,k) is exactly zero (the factorisation is completed all the same and
** *det is then zero).  Each column is scaled by one reciprocal of its pivot.
*/
static int clu_factor(int n, cx *a, int *piv, clu_det *det)
{
  int i, j, k, p, info = 0;
  clu_det dd;
  dd.mant = cx_make(1.0, 0.0);
  dd.exp2 = 0;
  if (n < 1 || a == NULL || piv == NULL) return -1;
  for (k = 0; k < n; k++) {
    double best = -1.0, pr, pi;
    cx pivot, inv;
    const cx *rk = a + (size_t)k * n;
    p = k;
    for (i = k; i < n; i++) {
      double v = cx_abs1(a[(size_t)i * n + k]);
      if (v > best) { best = v; p = i; }
    }
    piv[k] = p;
    if (p != k) {
      for (j = 0; j < n; j++) {
        cx t = a[(size_t)k * n + j]; a[(size_t)k * n + j] = a[(size_t)p * n + j]; a[(size_t)p * n + j] = t;
      }
      dd.mant = cx_scale(dd.mant, -1.0);  /* a row swap flips the sign */
    }
    pivot = a[(size_t)k * n + k];
    clu_det_mul(&dd, pivot);
    if (pivot.re == 0.0 && pivot.im == 0.0) {
      if (info == 0) info = k + 1;
      continue;
    }
    inv = cx_div(cx_make(1.0, 0.0), pivot);
    pr = inv.re;
    pi = inv.im;
    for (i = k + 1; i < n; i++) {
      cx *ri = a + (size_t)i * n;
      double lr = ri[k].re * pr - ri[k].im * pi, li = ri[k].re * pi + ri[k].im * pr;
      ri[k] = cx_make(lr, li);
      if (lr == 0.0 && li == 0.0) continue;
      for (j = k + 1; j < n; j++) {
        ri[j].re -= lr * rk[j].re - li * rk[j].im;
        ri[j].im -= lr * rk[j].im + li * rk[j].re;
      }
    }
  }
  if (det) *det = dd;
  return info;
}

/*
** clu_solve: solve A X = B in place for nrhs right-hand sides (B is n x nrhs,
** row-major, overwritten by X) with the factors and pivots from clu_factor.
** U must have no exact zero on its diagonal (clu_factor returned 0).
*/
static void clu_solve(int n, int nrhs, const cx *a, const int *piv, cx *b)
{
  int i, j, c;
  for (i = 0; i < n; i++) {          /* apply P: the swaps in order */
    if (piv[i] != i) {
      cx *r1 = b + (size_t)i * nrhs, *r2 = b + (size_t)piv[i] * nrhs;
      for (c = 0; c < nrhs; c++) { cx t = r1[c]; r1[c] = r2[c]; r2[c] = t; }
    }
  }
  for (i = 0; i < n; i++) {          /* L Y = P B */
    cx *bi = b + (size_t)i * nrhs;
    for (j = 0; j < i; j++) {
      double lr = a[(size_t)i * n + j].re, li = a[(size_t)i * n + j].im;
      const cx *bj = b + (size_t)j * nrhs;
      if (lr == 0.0 && li == 0.0) continue;
      for (c = 0; c < nrhs; c++) {
        bi[c].re -= lr * bj[c].re - li * bj[c].im;
        bi[c].im -= lr * bj[c].im + li * bj[c].re;
      }
    }
  }
  for (i = n - 1; i >= 0; i--) {     /* U X = Y */
    cx *bi = b + (size_t)i * nrhs, d;
    for (j = i + 1; j < n; j++) {
      double ur = a[(size_t)i * n + j].re, ui = a[(size_t)i * n + j].im;
      const cx *bj = b + (size_t)j * nrhs;
      if (ur == 0.0 && ui == 0.0) continue;
      for (c = 0; c < nrhs; c++) {
        bi[c].re -= ur * bj[c].re - ui * bj[c].im;
        bi[c].im -= ur * bj[c].im + ui * bj[c].re;
      }
    }
    d = cx_div(cx_make(1.0, 0.0), a[(size_t)i * n + i]);
    for (c = 0; c < nrhs; c++) bi[c] = cx_mul(bi[c], d);
  }
}

/* ====================================================================== */
/* Symmetric inertia by Bunch-Kaufman diagonal pivoting                   */
/* ====================================================================== */

/* Swaps row and column p with row and column q of the full n x n matrix a. */
static void rsy_swap(int n, double *a, int p, int q)
{
  int j;
  if (p == q) return;
  for (j = 0; j < n; j++) { double t = a[p * n + j]; a[p * n + j] = a[q * n + j]; a[q * n + j] = t; }
  for (j = 0; j < n; j++) { double t = a[j * n + p]; a[j * n + p] = a[j * n + q]; a[j * n + q] = t; }
}

/*
** rsy_inertia: for the n x n real symmetric matrix a (full storage, both
** triangles, overwritten), compute by Bunch-Kaufman pivoting P A P^T = L D L^T
** with D made of 1x1 and 2x2 blocks.  *nneg (out) is the number of negative
** eigenvalues of A and *nzero (out, may be NULL) the number of exactly zero
** pivots; *det (out, may be NULL) is det(A).
** Returns 0, or -1 if n < 1 or a pointer is NULL.
*/
static int rsy_inertia(int n, double *a, int *nneg, int *nzero, rsy_det *det)
{
  const double alpha = 0.6403882032022076; /* (1 + sqrt(17)) / 8 */
  int i, j, k = 0, neg = 0, zer = 0;
  rsy_det dd;
  dd.mant = 1.0;
  dd.exp2 = 0;
  if (n < 1 || a == NULL || nneg == NULL) return -1;
  while (k < n) {
    double absakk = fabs(a[k * n + k]), colmax = 0.0, rowmax;
    int imax = k, kstep = 1, kp = k;
    for (i = k + 1; i < n; i++) {
      double v = fabs(a[i * n + k]);
      if (v > colmax) { colmax = v; imax = i; }
    }
    if (absakk == 0.0 && colmax == 0.0) {  /* zero column: a zero eigenvalue */
      zer++;
      rsy_det_mul(&dd, 0.0);
      k++;
      continue;
    }
    if (absakk < alpha * colmax) {
      rowmax = 0.0;
      for (j = k; j < n; j++)
        if (j != imax && fabs(a[imax * n + j]) > rowmax) rowmax = fabs(a[imax * n + j]);
      if (absakk * rowmax >= alpha * colmax * colmax) {
        kp = k;
      } else if (fabs(a[imax * n + imax]) >= alpha * rowmax) {
        kp = imax;
      } else {
        kp = imax;
        kstep = 2;
      }
    }
    if (kstep == 1) {
      double d;
      rsy_swap(n, a, k, kp);
      d = a[k * n + k];
      if (d < 0.0) neg++;
      rsy_det_mul(&dd, d);
      for (i = k + 1; i < n; i++) {
        double lik = a[i * n + k] / d;
        if (lik == 0.0) continue;
        for (j = k + 1; j < n; j++) a[i * n + j] -= lik * a[k * n + j];
      }
    } else {
      /* 2x2 pivot block E = [e11 e12; e12 e22] on rows/cols k, k+1 */
      double e11, e22, e12, dete;
      rsy_swap(n, a, k + 1, kp);
      e11 = a[k * n + k];
      e22 = a[(k + 1) * n + k + 1];
      e12 = a[k * n + k + 1];
      dete = e11 * e22 - e12 * e12;
      if (dete < 0.0) neg++;
      else if (e11 + e22 < 0.0) neg += 2;
      rsy_det_mul(&dd, dete);
      /* A22 -= C E^{-1} C^T, E^{-1} = [e22 -e12; -e12 e11] / dete */
      for (i = k + 2; i < n; i++) {
        double ci1 = a[i * n + k], ci2 = a[i * n + k + 1];
        double r1 = (ci1 * e22 - ci2 * e12) / dete, r2 = (ci2 * e11 - ci1 * e12) / dete;
        for (j = k + 2; j < n; j++) a[i * n + j] -= r1 * a[k * n + j] + r2 * a[(k + 1) * n + j];
      }
    }
    k += kstep;
  }
  *nneg = neg;
  if (nzero) *nzero = zer;
  if (det) *det = dd;
  return 0;
}

/* Swaps row and column p with row and column q of the full n x n complex matrix a. */
static void chm_swap(int n, cx *a, int p, int q)
{
  int j;
  if (p == q) return;
  for (j = 0; j < n; j++) { cx t = a[p * n + j]; a[p * n + j] = a[q * n + j]; a[q * n + j] = t; }
  for (j = 0; j < n; j++) { cx t = a[j * n + p]; a[j * n + p] = a[j * n + q]; a[j * n + q] = t; }
}

/*
** chm_inertia: rsy_inertia for the n x n complex Hermitian matrix a (full
** storage, both triangles, overwritten; the imaginary parts of the diagonal
** are taken as zero): Bunch-Kaufman pivoting P A P^T = L D L^H, D of real
** 1x1 pivots d and Hermitian 2x2 blocks E = [e11 e12; conj(e12) e22] (e11,
** e22 real, det E = e11 e22 - |e12|^2 real).  *nneg (out) is the number of
** negative eigenvalues of A (Sylvester's law holds for congruence by any
** invertible complex L), *nzero (out, may be NULL) the exactly zero pivots,
** *det (out, may be NULL) det(A), which is real.  The pivot tests use |.|_1
** of the entries.  Returns 0, or -1 if n < 1 or a pointer is NULL.
*/
static int chm_inertia(int n, cx *a, int *nneg, int *nzero, rsy_det *det)
{
  const double alpha = 0.6403882032022076; /* (1 + sqrt(17)) / 8 */
  int i, j, k = 0, neg = 0, zer = 0;
  rsy_det dd;
  dd.mant = 1.0;
  dd.exp2 = 0;
  if (n < 1 || a == NULL || nneg == NULL) return -1;
  while (k < n) {
    double absakk = fabs(a[k * n + k].re), colmax = 0.0, rowmax;
    int imax = k, kstep = 1, kp = k;
    for (i = k + 1; i < n; i++) {
      double v = cx_abs1(a[i * n + k]);
      if (v > colmax) { colmax = v; imax = i; }
    }
    if (absakk == 0.0 && colmax == 0.0) {  /* zero column: a zero eigenvalue */
      zer++;
      rsy_det_mul(&dd, 0.0);
      k++;
      continue;
    }
    if (absakk < alpha * colmax) {
      rowmax = 0.0;
      for (j = k; j < n; j++)
        if (j != imax && cx_abs1(a[imax * n + j]) > rowmax) rowmax = cx_abs1(a[imax * n + j]);
      if (absakk * rowmax >= alpha * colmax * colmax) {
        kp = k;
      } else if (fabs(a[imax * n + imax].re) >= alpha * rowmax) {
        kp = imax;
      } else {
        kp = imax;
        kstep = 2;
      }
    }
    if (kstep == 1) {
      double d;
      chm_swap(n, a, k, kp);
      d = a[k * n + k].re;
      if (d < 0.0) neg++;
      rsy_det_mul(&dd, d);
      for (i = k + 1; i < n; i++) {  /* A22 -= a_ik conj(a_jk) / d = a_ik a_kj / d */
        cx lik = cx_scale(a[i * n + k], 1.0 / d);
        if (lik.re == 0.0 && lik.im == 0.0) continue;
        for (j = k + 1; j < n; j++) {
          cx t = cx_mul(lik, a[k * n + j]);
          a[i * n + j].re -= t.re;
          a[i * n + j].im -= t.im;
        }
      }
    } else {
      /* 2x2 pivot block E on rows/cols k, k+1; E^{-1} = [e22 -e12; -conj(e12) e11] / dete */
      double e11, e22, dete;
      cx e12;
      chm_swap(n, a, k + 1, kp);
      e11 = a[k * n + k].re;
      e22 = a[(k + 1) * n + k + 1].re;
      e12 = a[k * n + k + 1];
      dete = e11 * e22 - (e12.re * e12.re + e12.im * e12.im);
      if (dete < 0.0) neg++;
      else if (e11 + e22 < 0.0) neg += 2;
      rsy_det_mul(&dd, dete);
      for (i = k + 2; i < n; i++) {  /* A22 -= [c_i1 c_i2] E^{-1} [a_kj; a_k+1,j] */
        cx ci1 = a[i * n + k], ci2 = a[i * n + k + 1];
        cx r1 = cx_scale(cx_add(cx_scale(ci1, e22), cx_scale(cx_mul(ci2, cx_conj(e12)), -1.0)), 1.0 / dete);
        cx r2 = cx_scale(cx_add(cx_scale(ci2, e11), cx_scale(cx_mul(ci1, e12), -1.0)), 1.0 / dete);
        for (j = k + 2; j < n; j++) {
          cx t = cx_add(cx_mul(r1, a[k * n + j]), cx_mul(r2, a[(k + 1) * n + j]));
          a[i * n + j].re -= t.re;
          a[i * n + j].im -= t.im;
        }
      }
    }
    k += kstep;
  }
  *nneg = neg;
  if (nzero) *nzero = zer;
  if (det) *det = dd;
  return 0;
}
