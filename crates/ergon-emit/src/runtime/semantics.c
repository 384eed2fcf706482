/* ---- The tape's scalar semantics (ergon-tape/src/semantics.rs) ---- */

/* x^n by binary exponentiation over the bits of |n|, low bit first, in the tape's order. */
static inline double e_powi(double x, int n) {
    unsigned e = n < 0 ? 0u - (unsigned)n : (unsigned)n;
    double square = x, product = 1.0;
    int have = 0;
    while (e != 0) {
        if (e & 1u) { product = have ? product * square : square; have = 1; }
        e >>= 1;
        if (e != 0) square = square * square;
    }
    return n < 0 ? 1.0 / product : product;
}
/* Fortran SIGN(a, b): |a| when b >= 0 (also b = -0), else -|a| (so -|a| for NaN). */
static inline double e_sign(double a, double b) { return b >= 0.0 ? fabs(a) : -fabs(a); }
/* IEEE 754-2019 minimum/maximum: NaN if either is NaN; -0 < +0. */
static inline double e_min(double a, double b) {
    if (isnan(a) || isnan(b)) return NAN;
    if (a == b) return signbit(a) ? a : b;
    return a < b ? a : b;
}
static inline double e_max(double a, double b) {
    if (isnan(a) || isnan(b)) return NAN;
    if (a == b) return signbit(a) ? b : a;
    return a > b ? a : b;
}
