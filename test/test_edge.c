/*
** test_edge.c -- tests of the corner-exact formulation (Parts 3b, 5b),
** #included by test_shwave.c.
*/

/* Gegenbauer polynomial C_n^nu(t) by its three-term recurrence (DLMF 18.9.1). */
static double te_gegenbauer(int n, double nu, double t)
{
  double c0 = 1.0, c1 = 2.0 * nu * t;
  int k;
  if (n == 0) return 1.0;
  for (k = 2; k <= n; k++) {
    double c2 = (2.0 * t * (k + nu - 1.0) * c1 - (k + 2.0 * nu - 2.0) * c0) / k;
    c0 = c1;
    c1 = c2;
  }
  return c1;
}

/* Part 3b: J_{n+nu} against 30-digit values (mpmath 1.3, besselj), in each of
** the three regimes (series, Miller, Hankel), and Gegenbauer's integral against
** direct quadrature for nu = 5/6, whose weight sin^(5/3) (t = cos theta) the
** midpoint rule integrates to ~1e-11. */
static void test_edge_overlaps(void)
{
  static const struct { double nu; int n; double z, J; } ref[] = {
    {1.0 / 6, 0, 2.0, 0.34605321276999207},         /* series */
    {1.0 / 6, 20, 2.01, 2.6174929342465347e-19},    /* Miller, tiny value */
    {1.0 / 6, 3, 7.0, -0.1154937469180979},         /* Miller */
    {1.0 / 6, 10, 100.0, -0.038954706103416434},    /* Miller, far from the start */
    {1.0 / 6, 20, 230.0, -0.04624256452020073},     /* Hankel at its threshold */
    {5.0 / 6, 5, 40.0, 0.07465267859767476},        /* Hankel */
    {5.0 / 6, 10, 600.0, -0.014759115001591284},    /* Hankel */
  };
  double worst = 0.0, wq = 0.0;
  int i, n, iz;
  for (i = 0; i < (int)(sizeof ref / sizeof ref[0]); i++) {
    double u[EDGE_NMAX + 1], J;
    edge_u(ref[i].nu, ref[i].n, ref[i].z, u);
    J = u[ref[i].n] * pow(ref[i].z, ref[i].nu);
    worst = fmax(worst, fabs(J - ref[i].J) / fabs(ref[i].J));
  }
  check(worst < 1e-13, "Part 3b: J_{n+1/6}, J_{n+5/6} in the series, Miller and Hankel regimes", "max rel error %.1e", worst);
  for (iz = 0; iz < 5; iz++) {
    static const double zs[5] = {0.0, 1.3, 7.5, 31.0, -12.0};
    cx F[9];
    edge_F(5.0 / 6, 8, zs[iz], F);
    for (n = 0; n <= 8; n++) {
      const int M = 20000;
      double re = 0.0, im = 0.0;
      int k;
      for (k = 0; k < M; k++) {
        double th = PI * (k + 0.5) / M, t = cos(th);
        double wt = pow(sin(th), 5.0 / 3.0) * te_gegenbauer(n, 5.0 / 6, t) * PI / M;
        re += wt * cos(zs[iz] * t);
        im -= wt * sin(zs[iz] * t);
      }
      wq = fmax(wq, (fabs(re - F[n].re) + fabs(im - F[n].im)) / fabs(F[0].re + 1e-3));
    }
  }
  check(wq < 1e-9, "Part 3b: Gegenbauer's integral in Bessel functions = quadrature (nu = 5/6, n <= 8, z of both signs)",
        "max error %.1e", wq);
}

static void run_edge_tests(void)
{
  test_edge_overlaps();
}
