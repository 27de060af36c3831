/* sin, cos and atan2 for the emulated PowerPC test run only (make cross-test).
 *
 * Debian's powerpc glibc executes mffscrni (a POWER9 instruction that 750-class hardware
 * treats as mffs) on entry to sin and cos, and qemu-ppc 7.2 rejects it. Linked before libm,
 * these definitions keep libm's sin/cos out of the static test binaries. They are an
 * independent implementation of the references the tests expect from libm: Cody-Waite
 * reduction by k pi/2 with pi/2 = PIO2_1 + PIO2_1T, PIO2_1 holding its first 33 bits (so
 * k PIO2_1 is exact for |k| < 2^20) and PIO2_1T the rest to double precision (the split
 * published with fdlibm's rem_pio2), then Taylor series on |r| <= pi/4 (omitted term
 * < 1e-24). Accurate to about 1 ulp for |x| < 1e5, which covers every argument the tests
 * use. Not flight code. */
#include <math.h>

static const double PIO2_1 = 1.57079632673412561417e+00;  /* first 33 bits of pi/2 */
static const double PIO2_1T = 6.07710050650619224932e-11; /* pi/2 - PIO2_1 */
static const double TWO_OVER_PI = 6.36619772367581382433e-01;

static void taylor(double r, double *s, double *c)
{
    const double r2 = r * r;
    double ts = r;
    double tc = 1.0;
    double sum_s = 0.0;
    double sum_c = 0.0;
    double terms_s[14];
    double terms_c[14];
    int k;
    for (k = 0; k < 14; ++k) {
        terms_s[k] = ts;
        terms_c[k] = tc;
        ts *= -r2 / ((2.0 * k + 2.0) * (2.0 * k + 3.0));
        tc *= -r2 / ((2.0 * k + 1.0) * (2.0 * k + 2.0));
    }
    for (k = 13; k >= 0; --k) {
        sum_s += terms_s[k];
        sum_c += terms_c[k];
    }
    *s = sum_s;
    *c = sum_c;
}

static long reduce(double x, double *r)
{
    const double k = nearbyint(x * TWO_OVER_PI);
    *r = (x - k * PIO2_1) - k * PIO2_1T;
    return (long)k;
}

/* sin(x + q pi/2) for the quadrant q of the reduction: the four cases of both functions. */
static double quadrant(double s, double c, long q) { return (q == 0) ? s : (q == 1) ? c : (q == 2) ? -s : -c; }

double sin(double x)
{
    double r;
    double s;
    double c;
    const long q = reduce(x, &r) & 3L;
    taylor(r, &s, &c);
    return quadrant(s, c, q);
}

double cos(double x)
{
    double r;
    double s;
    double c;
    const long q = reduce(x, &r) & 3L;
    taylor(r, &s, &c);
    return quadrant(s, c, (q + 1L) & 3L); /* cos x = sin(x + pi/2) */
}

/* atan2 for the same reason (glibc's powerpc atan2 traps the same way): Newton's iteration on
 * f(t) = x sin t - y cos t, whose root in the quadrant of (x, y) is the angle, with the sin and
 * cos above; from the octant's middle it converges to the last bit in <= 6 steps (20 is a
 * bound). An implementation independent of fsw's gss_atan2 (argument halving + series). */
double atan2(double y, double x)
{
    static const double PI = 3.14159265358979323846;
    double t;
    int k;
    if (x == 0.0 && y == 0.0) {
        return 0.0;
    }
    t = (fabs(y) <= fabs(x)) ? ((x > 0.0) ? 0.0 : ((y >= 0.0) ? PI : -PI)) : ((y > 0.0) ? 0.5 * PI : -0.5 * PI);
    for (k = 0; k < 20; ++k) {
        const double s = sin(t);
        const double c = cos(t);
        const double f = x * s - y * c;
        const double fp = x * c + y * s;
        const double next = t - f / fp;
        if (next == t) {
            break;
        }
        t = next;
    }
    return t;
}
